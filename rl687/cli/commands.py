"""The ``rl687`` command: ``run``, ``sweep``, ``compile``, ``bench``, ``report`` and ``cache``.

The flags of ``run`` and ``sweep`` are generated from the registered algorithms'
configurations (`rl687.cli.flags`); the other commands' flags are written here.

Bad input is refused before any work with a message that names the parameter
and what is allowed, and exit status 2; a Dask scheduler lost mid-way is one line naming it
and the runs kept, and exit status 1. Ctrl-C or SIGTERM stops with one line
saying what was kept, and exit status 130; a closed standard output ends
quietly. Building the parser (and so ``--help``) loads neither gymnasium nor
numpy, pandas or numba: the configurations import them only to check a value.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import textwrap
import time
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

from rl687 import __version__
from rl687.cli.flags import (
    MAX_SETTINGS,
    STATE_SETTINGS,
    Flag,
    UsageError,
    add_config_flags,
    attach_dash_values,
    check_sweep_size,
    config_flags,
    params_of,
    value_options,
)
from rl687.errors import ConfigError
from rl687.running.distributed import SchedulerLost

if TYPE_CHECKING:
    import pandas as pd

#: Exit status after an interrupt (128 + SIGINT), as a shell reports it.
INTERRUPTED = 130

#: Exit status when the Dask scheduler of ``--scheduler`` is lost mid-way.
SCHEDULER_LOST = 1


class HelpFormatter(argparse.HelpFormatter):
    """argparse's help, wrapped at spaces only: names such as ``sarsa-lambda`` stay whole."""

    def _split_lines(self, text: str, width: int) -> list[str]:
        return textwrap.wrap(
            " ".join(text.split()), width, break_on_hyphens=False, break_long_words=False
        )

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        return "\n".join(indent + line for line in self._split_lines(text, width - len(indent)))


def _add_run_flags(p: argparse.ArgumentParser, flags: list[Flag], many: bool) -> None:
    """The flags of ``run`` (one value each) or of ``sweep`` (lists where marked)."""
    add_config_flags(p, flags, many)
    out = p.add_argument_group("output and execution")
    out.add_argument(
        "--out",
        help="write the per-episode results here once complete: .csv, .csv.gz, .parquet "
        "(with pyarrow), or - for CSV on standard output",
    )
    out.add_argument("--no-cache", action="store_true", help="neither read nor write the cache")
    out.add_argument("--workers", type=int, default=None, help="worker processes (default: all)")
    _add_scheduler(out)


def _add_scheduler(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the lanes on this Dask scheduler (e.g. tcp://10.0.0.1:8786) instead of locally",
    )


def build_parser(flags: list[Flag] | None = None) -> argparse.ArgumentParser:
    """The argument parser of ``rl687``; ``run`` and ``sweep`` take `config_flags`."""
    flags = config_flags() if flags is None else flags
    description = __doc__.splitlines()[0].replace("``", "")
    parser = argparse.ArgumentParser(
        prog="rl687", description=description, formatter_class=HelpFormatter
    )
    parser.add_argument("--version", action="version", version=f"rl687 {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser(
        "run",
        formatter_class=HelpFormatter,
        help="run one setting for --runs seeds",
        usage="rl687 run --algo ALGO --env ENV [flags]",
        description="Run one setting of an algorithm for --runs seeds: a summary on standard "
        "output, one row per episode in --out. Each flag takes one value; a flag of another "
        "algorithm's field is refused.",
    )
    _add_run_flags(run, flags, many=False)
    sweep = sub.add_parser(
        "sweep",
        formatter_class=HelpFormatter,
        help="run every combination of comma-separated lists",
        usage="rl687 sweep --algo ALGO --env ENV [flags]",
        description="Run every combination of the values given to the flags shown as NAME,... "
        "(comma-separated lists, e.g. --alpha 0.001,0.01 --n 1,2,4), each for --runs seeds, "
        "batched together. The other flags take one value.",
    )
    _add_run_flags(sweep, flags, many=True)
    sweep.add_argument(
        "--max-settings",
        type=int,
        default=MAX_SETTINGS,
        help=f"refuse a sweep of more settings than this (default {MAX_SETTINGS:,})",
    )
    sub.add_parser(
        "compile",
        help="compile the engine for every algorithm and environment of the study and of the "
        "report's pages, once",
    )
    bench = sub.add_parser(
        "bench",
        help="time the batched engine against the reference loop",
        formatter_class=HelpFormatter,
    )
    bench.add_argument("--quick", action="store_true", help="a smaller workload, for a smoke test")
    bench.add_argument("--json", help="also write the measurements to this JSON file")
    bench.add_argument(
        "--cold",
        action="store_true",
        help="first, seconds from a fresh process to a first result: no compile cache, then warm",
    )
    bench.add_argument(
        "--report",
        action="store_true",
        help="also time (d): the report's experiments, cold, at the study's runs on 1 and on "
        "all cores, then as report.yml builds them, against the floor and learning of the "
        "steps they took",
    )
    report = sub.add_parser(
        "report",
        formatter_class=HelpFormatter,
        help="execute every notebook of report.yml and build the book",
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
    cache = sub.add_parser(
        "cache",
        help="the results cache: where it is, its size; clear it",
        formatter_class=HelpFormatter,
    )
    cache.add_argument("action", choices=("info", "clear"))
    return parser


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """One row per setting: mean return of the first and last 10% of episodes, divergence."""
    import pandas as pd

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


def _line(text: str) -> None:
    """Write ``text`` and its newline to standard error in one write, which no interrupt splits."""
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


_SHOW_WARNING = warnings.showwarning


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """The cache's warnings as one line each; any other as Python shows it."""
    from rl687.running.cache import CacheWarning

    if issubclass(category, CacheWarning):
        _line(f"rl687: warning: {message}")
    else:
        _SHOW_WARNING(message, category, filename, lineno, file, line)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``rl687`` and ``python -m rl687``."""
    flags = config_flags()
    parser = build_parser(flags)
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(attach_dash_values(argv, value_options(flags)))
    previous = signal.signal(signal.SIGTERM, _interrupt)
    previous_int = signal.getsignal(signal.SIGINT)
    show = warnings.showwarning
    warnings.showwarning = _show_warning
    stats: dict = {}
    try:
        return _dispatch(args, flags, stats)
    except (ConfigError, UsageError) as err:
        _line(f"rl687 {args.command}: error: {err}")
        return 2
    except SchedulerLost as err:
        _line(f"rl687 {args.command}: error: {err}; {_kept(args, stats)}")
        return SCHEDULER_LOST
    except KeyboardInterrupt:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C: the line is written whole
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        _line(f"rl687 {args.command}: interrupted; {_kept(args, stats)}")
        return INTERRUPTED
    except BrokenPipeError:
        # the reader went away (e.g. `| head`): say nothing, and let no flush at exit fail
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    finally:
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, previous_int)
        warnings.showwarning = show


def _kept(args, stats: dict) -> str:
    """What an interrupted command kept, and how to go on."""
    if args.command not in ("run", "sweep"):
        return "run the same command again to go on"
    if "runs" not in stats:
        return "nothing had been computed yet"
    if args.no_cache:
        return "nothing was kept (--no-cache)"
    from rl687.running.cache import cache_dir

    done = stats["cached"] + stats["saved"]
    return (
        f"{done} of {stats['runs']} runs are in the cache ({cache_dir()}), "
        f"{stats['saved']} of them computed now; run the same command again to compute "
        f"only the other {stats['runs'] - done}"
    )


def _dispatch(args, flags: list[Flag], stats: dict) -> int:
    if args.command in ("run", "sweep"):
        return _run_or_sweep(args, flags, stats)
    if args.command == "cache":
        return _cache(args.action)
    if args.command == "compile":
        from rl687.running import warmup
        from rl687.study import settings as study

        configs = study.configs()
        warmup.compile_configs(configs + report_engines(Path.cwd(), configs))
        return 0
    if args.command == "bench":
        from rl687.bench.table import main as bench_main

        more = None
        if args.report:
            from rl687.report.cost import report_table as more
        return bench_main(quick=args.quick, json_path=args.json, cold=args.cold, more=more)
    from rl687.report.build import main as report_main

    if args.scheduler:
        from rl687.running.distributed import SCHEDULER_ENV, connect

        connect(args.scheduler).close()  # refuse an address with no scheduler before any work
        os.environ[SCHEDULER_ENV] = args.scheduler  # the notebooks' kernels inherit it
    if args.pdf:
        if args.no_build:
            raise UsageError("--pdf prints the built book, so it cannot go with --no-build")
        from rl687.report.pdf import report_with_pdf

        return report_with_pdf(overrides=args.set, cache=not args.no_cache, workers=args.workers)
    return report_main(
        overrides=args.set,
        build=not args.no_build,
        cache=not args.no_cache,
        workers=args.workers,
    )


def report_engines(root: Path, compiled: list) -> list:
    """A configuration of each engine the report's pages run but ``compiled`` has not: one episode.

    The pages of ``root``'s ``report.yml`` (none if there is none), as ``rl687 report``
    checks them and asks them for their runs (`rl687.report.runs.planned`); an engine is
    an algorithm, an environment, a kind of features and an observation, what decides
    the code numba compiles (`rl687.running.warmup`).
    """
    from rl687.report.checks import check_executions
    from rl687.report.plan import REPORT_FILE, load_report
    from rl687.report.runs import planned

    if not (root / REPORT_FILE).is_file():
        return []
    executions = load_report(root)

    def engine(c) -> tuple:
        return (c.algo, c.env_id, c.features, c.observation)

    seen = {engine(c) for c in compiled}
    out = []
    for config in planned(executions, check_executions(executions, root)):
        if engine(config) not in seen:
            seen.add(engine(config))
            out.append(config.replace(episodes=1, runs=1))
    return out


def _cache(action: str) -> int:
    from rl687.running import cache

    directory = cache.cache_dir()
    if action == "clear":
        print(f"removed {cache.clear(directory)} files from {directory.resolve()}")
        return 0
    info = cache.info(directory)
    print(f"location: {info['location']} (set {cache.CACHE_ENV} to move it)")
    print(f"entries:  {info['entries']} runs")
    print(f"size:     {info['bytes'] / 2**20:.1f} MiB")
    return 0


def _run_or_sweep(args, flags: list[Flag], stats: dict) -> int:
    import pandas as pd

    from rl687.cli.output import check_out, write_out
    from rl687.running.experiment import run_settings, settings
    from rl687.running.progress import Progress

    many = args.command == "sweep"
    params = params_of(args, flags, many)
    if many:  # counted and said, or refused, before a second is spent checking them
        n, shape = check_sweep_size(params, args.max_settings)
        if n >= STATE_SETTINGS:
            _line(f"rl687 sweep: {n:,} settings ({shape}); checking them ...")
    configs = settings(args.algo, args.env_id, **params)  # validates everything first
    if args.out is not None:  # an empty --out is refused, not taken as no --out
        check_out(args.out)
    client = None
    if args.scheduler:
        from rl687.running.distributed import connect

        client = connect(args.scheduler)
    start = time.perf_counter()
    try:
        df = run_settings(
            configs,
            workers=args.workers,
            cache=not args.no_cache,
            client=client,
            stats=stats,
            progress=Progress(),
        )
    finally:
        if client is not None:
            client.close()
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
    if args.out is not None:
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
