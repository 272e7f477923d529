"""The ``rl687`` command: ``run``, ``sweep``, ``bench``, ``report`` and ``cache``.

Bad input is refused before any work with a message that names the parameter
and what is allowed, and exit status 2. Ctrl-C or SIGTERM stops with one line
saying what was kept, and exit status 130; a closed standard output ends
quietly.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
import warnings

import pandas as pd

from rl687.errors import ConfigError

#: Exit status after an interrupt (128 + SIGINT), as a shell reports it.
INTERRUPTED = 130

#: Command-line options of the hyperparameters: (flag, config field, type).
PARAMS = [
    ("--alpha", "alpha", float, "SARSA step size α"),
    ("--alpha-w", "alpha_w", float, "actor-critic critic step size α^w"),
    ("--alpha-theta", "alpha_theta", float, "actor-critic actor step size α^θ"),
    ("--sigma", "sigma", float, "softmax temperature σ (actor-critic)"),
    ("--order", "order", int, "Fourier basis order k"),
    ("--n", "n", int, "n of n-step SARSA"),
    ("--epsilon", "epsilon", float, "initial ε of ε-greedy (SARSA)"),
    ("--epsilon-decay", "epsilon_decay", float, "amount ε decreases every --decay-every episodes"),
    ("--decay-every", "decay_every", int, "episodes between decrements of ε"),
    ("--epsilon-min", "epsilon_min", float, "floor of ε"),
    ("--gamma", "gamma", float, "discount factor γ"),
    ("--features", "features", str, "fourier or onehot"),
    ("--episodes", "episodes", int, "episodes per run"),
    ("--runs", "runs", int, "runs (seeds) per setting"),
    ("--seed", "seed", int, "base seed"),
]
TYPE_NAMES = {float: "a number", int: "an integer", str: "a string"}


class UsageError(Exception):
    """A command-line value that cannot be parsed."""


def _parse(flag: str, text: str, typ, many: bool):
    parts = [p.strip() for p in text.split(",")] if many else [text.strip()]
    if not many and "," in text:
        raise UsageError(
            f"{flag} takes one value in 'rl687 run' (use 'rl687 sweep' for "
            f"comma-separated lists); got {text!r}"
        )
    values = []
    for p in parts:
        try:
            values.append(typ(p))
        except ValueError:
            raise UsageError(
                f"{flag} must be {TYPE_NAMES[typ]}"
                f"{' or a comma-separated list of them' if many else ''}; "
                f"got {text!r}"
            ) from None
    return values if many else values[0]


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--algo", required=True, help="sarsa or actor-critic")
    p.add_argument(
        "--env",
        required=True,
        dest="env_id",
        help="gymnasium id, e.g. CartPole-v1, Acrobot-v1, rl687/GridWorld687-v0",
    )
    for flag, _, _, help_text in PARAMS:
        p.add_argument(flag, help=help_text)
    p.add_argument(
        "--alpha-scaling", action="store_true", help="scale step sizes by 1/‖c‖ per Fourier feature"
    )
    p.add_argument(
        "--out",
        help="write the per-episode results here once complete: .csv, .csv.gz, .parquet "
        "(with pyarrow), or - for CSV on standard output",
    )
    p.add_argument("--no-cache", action="store_true", help="neither read nor write the cache")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: all)")
    _add_scheduler(p)


def _add_scheduler(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the lanes on this Dask scheduler (e.g. tcp://10.0.0.1:8786) instead of locally",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``rl687``."""
    parser = argparse.ArgumentParser(prog="rl687", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    _add_common(sub.add_parser("run", help="run one setting for --runs seeds"))
    _add_common(sub.add_parser("sweep", help="run every combination of comma-separated lists"))
    bench = sub.add_parser("bench", help="time the batched engine against the reference loop")
    bench.add_argument("--quick", action="store_true", help="a smaller workload, for a smoke test")
    bench.add_argument("--json", help="also write the measurements to this JSON file")
    bench.add_argument(
        "--report",
        action="store_true",
        help="also time (d): the report's experiments, cold, on 1 and on all cores",
    )
    report = sub.add_parser(
        "report", help="execute every notebook of report.yml and build the book"
    )
    report.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a notebook parameter in every execution that has it",
    )
    report.add_argument("--no-build", action="store_true", help="execute notebooks only")
    report.add_argument(
        "--pdf",
        action="store_true",
        help="also print the whole report to _build/pdf/rl687-report.pdf (needs chromium)",
    )
    report.add_argument("--no-cache", action="store_true", help="recompute every result")
    report.add_argument("--workers", type=int, default=None)
    _add_scheduler(report)
    cache = sub.add_parser("cache", help="the results cache: where it is, its size; clear it")
    cache.add_argument("action", choices=("info", "clear"))
    return parser


def _params(args, many: bool) -> dict:
    params = {}
    for flag, name, typ, _ in PARAMS:
        text = getattr(args, name)
        if text is not None:
            params[name] = _parse(flag, text, typ, many)
    if args.alpha_scaling:
        params["alpha_scaling"] = True
    return params


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """One row per setting: mean return of the first and last 10% of episodes, divergence."""
    keys = [c for c in df.columns if c not in ("run", "episode", "return", "length", "diverged")]
    varying = [k for k in keys if df[k].nunique(dropna=False) > 1] or ["algo", "env_id"]
    rows = []
    for values, g in df.groupby(varying, dropna=False, sort=False):
        episodes = g["episode"].max() + 1
        tenth = max(1, episodes // 10)
        rows.append(
            {
                **dict(
                    zip(varying, values if isinstance(values, tuple) else (values,), strict=True)
                ),
                "runs": g["run"].nunique(),
                f"first {tenth}": g.loc[g.episode < tenth, "return"].mean(),
                f"last {tenth}": g.loc[g.episode >= episodes - tenth, "return"].mean(),
                "best": g["return"].max(),
                "diverged runs": int(g.groupby("run")["diverged"].any().sum()),
                "steps": int(g["length"].sum()),
            }
        )
    return pd.DataFrame(rows)


def _interrupt(signum, frame):
    raise KeyboardInterrupt


_SHOW_WARNING = warnings.showwarning


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """The cache's warnings as one line each; any other as Python shows it."""
    from rl687.cache import CacheWarning

    if issubclass(category, CacheWarning):
        print(f"rl687: warning: {message}", file=sys.stderr)
    else:
        _SHOW_WARNING(message, category, filename, lineno, file, line)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``rl687`` and ``python -m rl687``."""
    parser = build_parser()
    args = parser.parse_args(argv)
    previous = signal.signal(signal.SIGTERM, _interrupt)
    show = warnings.showwarning
    warnings.showwarning = _show_warning
    stats: dict = {}
    try:
        return _dispatch(args, stats)
    except (ConfigError, UsageError) as err:
        print(f"rl687 {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"rl687 {args.command}: interrupted; {_kept(args, stats)}", file=sys.stderr)
        return INTERRUPTED
    except BrokenPipeError:
        # the reader went away (e.g. `| head`): say nothing, and let no flush at exit fail
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    finally:
        signal.signal(signal.SIGTERM, previous)
        warnings.showwarning = show


def _kept(args, stats: dict) -> str:
    """What an interrupted command kept, and how to go on."""
    if args.command not in ("run", "sweep"):
        return "run the same command again to go on"
    if "runs" not in stats:
        return "nothing had been computed yet"
    if args.no_cache:
        return "nothing was kept (--no-cache)"
    from rl687.cache import cache_dir

    done = stats["cached"] + stats["saved"]
    return (
        f"{done} of {stats['runs']} runs are in the cache ({cache_dir()}), "
        f"{stats['saved']} of them computed now; run the same command again to compute "
        f"only the other {stats['runs'] - done}"
    )


def _dispatch(args, stats: dict) -> int:
    if args.command in ("run", "sweep"):
        return _run_or_sweep(args, stats)
    if args.command == "cache":
        return _cache(args.action)
    if args.command == "bench":
        from rl687.bench import main as bench_main

        return bench_main(quick=args.quick, json_path=args.json, report=args.report)
    from rl687.report import main as report_main

    if args.scheduler:
        from rl687.distributed import SCHEDULER_ENV, connect

        connect(args.scheduler).close()  # refuse an address with no scheduler before any work
        os.environ[SCHEDULER_ENV] = args.scheduler  # the notebooks' kernels inherit it
    if args.pdf:
        if args.no_build:
            raise UsageError("--pdf prints the built book, so it cannot go with --no-build")
        from rl687.pdf import report_with_pdf

        return report_with_pdf(overrides=args.set, cache=not args.no_cache, workers=args.workers)
    return report_main(
        overrides=args.set,
        build=not args.no_build,
        cache=not args.no_cache,
        workers=args.workers,
    )


def _cache(action: str) -> int:
    from rl687 import cache

    directory = cache.cache_dir()
    if action == "clear":
        print(f"removed {cache.clear(directory)} files from {directory.resolve()}")
        return 0
    info = cache.info(directory)
    print(f"location: {info['location']} (set {cache.CACHE_ENV} to move it)")
    print(f"entries:  {info['entries']} runs")
    print(f"size:     {info['bytes'] / 2**20:.1f} MiB")
    return 0


def _run_or_sweep(args, stats: dict) -> int:
    from rl687.experiment import compute, settings, to_frame
    from rl687.output import check_out, write_out
    from rl687.progress import Progress

    many = args.command == "sweep"
    params = _params(args, many)
    configs = settings(args.algo, args.env_id, **params)  # validates everything first
    if args.out:
        check_out(args.out)
    client = None
    if args.scheduler:
        from rl687.distributed import connect

        client = connect(args.scheduler)
    start = time.perf_counter()
    try:
        results = compute(
            configs,
            workers=args.workers,
            cache=not args.no_cache,
            stats=stats,
            client=client,
            progress=Progress(),
        )
    finally:
        if client is not None:
            client.close()
    df = pd.concat(
        [to_frame(c, r) for c, r in zip(configs, results, strict=True)], ignore_index=True
    )
    elapsed = time.perf_counter() - start
    report = sys.stderr if args.out == "-" else sys.stdout  # keep stdout for the CSV
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        text = summary(df).to_string(index=False, float_format=lambda v: f"{v:.4g}")
        print(text, file=report)
    cached = (
        f", {stats['cached']} of {stats['runs']} runs from the cache" if stats["cached"] else ""
    )
    print(
        f"{len(df)} episodes, {int(df['length'].sum())} steps in {elapsed:.1f} s{cached}",
        file=report,
    )
    if args.out:
        try:
            write_out(df, args.out)
        except BrokenPipeError:
            raise
        except OSError as err:
            print(
                f"rl687 {args.command}: error: could not write --out {args.out!r} "
                f"({err.strerror or err}); the runs are kept in the cache",
                file=sys.stderr,
            )
            return 1
        if args.out != "-":
            print(f"wrote {args.out}", file=report)
    return 0
