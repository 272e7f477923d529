"""The ``rl687`` command: ``run``, ``sweep``, ``bench`` and ``report``.

Bad input is refused before any work with a message that names the parameter
and what is allowed, and exit status 2.
"""

from __future__ import annotations

import argparse
import sys
import time

import pandas as pd

from rl687.config import ConfigError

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
    p.add_argument("--out", help="write the per-episode results to this CSV file")
    p.add_argument("--no-cache", action="store_true", help="neither read nor write the cache")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: all)")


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


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``rl687`` and ``python -m rl687``."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command in ("run", "sweep"):
            return _run_or_sweep(args)
        if args.command == "bench":
            from rl687.bench import main as bench_main

            return bench_main(quick=args.quick, json_path=args.json, report=args.report)
        if args.pdf:
            if args.no_build:
                raise UsageError("--pdf prints the built book, so it cannot go with --no-build")
            from rl687.pdf import report_with_pdf

            return report_with_pdf(
                overrides=args.set, cache=not args.no_cache, workers=args.workers
            )
        from rl687.report import main as report_main

        return report_main(
            overrides=args.set,
            build=not args.no_build,
            cache=not args.no_cache,
            workers=args.workers,
        )
    except (ConfigError, UsageError) as err:
        print(f"rl687 {args.command}: error: {err}", file=sys.stderr)
        return 2


def _run_or_sweep(args) -> int:
    from rl687.experiment import compute, settings, to_frame

    many = args.command == "sweep"
    params = _params(args, many)
    configs = settings(args.algo, args.env_id, **params)  # validates everything first
    if args.out:
        try:
            open(args.out, "a").close()
        except OSError as err:
            raise UsageError(
                f"--out must be a writable file path; got {args.out!r} ({err})"
            ) from None
    start = time.perf_counter()
    results = compute(configs, workers=args.workers, cache=not args.no_cache)
    df = pd.concat(
        [to_frame(c, r) for c, r in zip(configs, results, strict=True)], ignore_index=True
    )
    elapsed = time.perf_counter() - start
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(summary(df).to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print(f"{len(df)} episodes, {int(df['length'].sum())} steps in {elapsed:.1f} s")
    if args.out:
        df.to_csv(args.out, index=False)
        print(f"wrote {args.out}")
    return 0
