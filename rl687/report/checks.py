"""The checks of every execution's parameters, before any notebook runs (``rl687 report``).

A bad value (``--set runs=0``, a float where the notebook has a list) fails here
in a second, with the library's message, and not minutes later inside a kernel.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from rl687.errors import ConfigError
from rl687.report.plan import REPORT_FILE, Execution, notebook_parameters


def _check_comparison(p: dict[str, Any]) -> None:
    from rl687.report.pages.comparison import comparison_configs

    keys = ("envs", "sarsa", "actor_critic", "runs", "seed", "episodes", "last", "smooth")
    comparison_configs(**{k: p.get(k) for k in keys})


def _check_audit(p: dict[str, Any]) -> None:
    from rl687.report.pages.audit import check_budget
    from rl687.study import settings as study

    runs = p.get("runs")
    check_budget(
        runs=study.runs(p.get("study")) if runs is None else runs,
        more_runs=p.get("more_runs"),
        seed=p.get("seed"),
        episodes=p.get("episodes"),
        other_seed=p.get("other_seed"),
    )


def _check_algorithm(algo: str):
    def check(p: dict[str, Any]) -> None:
        from rl687.report.pages.common import check_page

        check_page(algo, p)

    return check


#: What checks the parameters of each notebook before it runs (by file name).
CHECKS: dict[str, Callable[[dict[str, Any]], None]] = {
    "sarsa.ipynb": _check_algorithm("sarsa"),
    "actor_critic.ipynb": _check_algorithm("actor-critic"),
    "audit.ipynb": _check_audit,
    "comparison.ipynb": _check_comparison,
}


def _same_kind(default: Any, value: Any) -> bool:
    """Whether an override may replace a default: the same kind of value (an int for a float)."""
    if default is None or value is None:
        return True
    if isinstance(default, bool) or isinstance(value, bool):
        return isinstance(default, bool) and isinstance(value, bool)
    if isinstance(default, float):
        return isinstance(value, int | float)
    return isinstance(value, type(default))


def check_executions(
    executions: list[Execution], root: Path, overrides: dict[str, Any] | None = None
) -> None:
    """Check every execution's parameters, as the notebook would, before any notebook runs.

    Each parameter must be of the kind of its default in the notebook, and the
    notebooks that run experiments check their settings through the library's
    configurations (`CHECKS`), so a bad value fails here, in a second, and not
    minutes later inside a kernel.

    Raises
    ------
    ConfigError
        One line: the ``--set`` key (or the execution) and what is allowed.
    """
    overrides = overrides or {}
    for e in executions:
        defaults = notebook_parameters(root / e.notebook)
        merged = {**defaults, **e.parameters}
        for key, value in e.parameters.items():
            if not _same_kind(defaults.get(key), value):
                where = f"--set {key}" if key in overrides else f"{e.name}: {key}"
                raise ConfigError(
                    f"{where} must be {type(defaults[key]).__name__} like the default "
                    f"{defaults[key]!r}; got {value!r}"
                )
        check = CHECKS.get(e.notebook.name)
        if check is None:
            continue
        try:
            check(merged)
        except ConfigError as err:
            named = [k for k in overrides if k in merged and str(err).startswith(k)]
            where = f"--set {named[0]}" if named else f"{REPORT_FILE}, execution {e.name}"
            raise ConfigError(f"{where}: {err}") from None
