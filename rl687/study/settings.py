"""The study's settings, sweeps and figure numbers, read from ``study.yml``.

The one place where the study's choices are written: the report's pages take the
parameters they are not given from here (`page`), and the comparison and the audit
take every setting and sweep (`settings`, `sweeps`).
"""

from __future__ import annotations

import copy
from functools import cache
from pathlib import Path
from typing import Any

import yaml

from rl687.errors import ConfigError

__all__ = [
    "SETTING_KEYS",
    "STUDY_FILE",
    "configs",
    "page",
    "pages",
    "runs",
    "settings",
    "setting_key",
    "sweeps",
]

#: The file of the study's settings.
STUDY_FILE = Path(__file__).with_name("cmpsci687") / "study.yml"

#: The short name of each (algorithm, environment) the study ran.
SETTING_KEYS: dict[str, tuple[str, str]] = {
    "sarsa_cartpole": ("sarsa", "CartPole-v1"),
    "sarsa_acrobot": ("sarsa", "Acrobot-v1"),
    "sarsa_gridworld": ("sarsa", "rl687/GridWorld687-v0"),
    "ac_cartpole": ("actor-critic", "CartPole-v1"),
    "ac_acrobot": ("actor-critic", "Acrobot-v1"),
    "ac_gridworld": ("actor-critic", "rl687/GridWorld687-v0"),
    "sarsa_lambda_cartpole": ("sarsa-lambda", "CartPole-v1"),
    "sarsa_lambda_acrobot": ("sarsa-lambda", "Acrobot-v1"),
    "sarsa_lambda_gridworld": ("sarsa-lambda", "rl687/GridWorld687-v0"),
}


@cache
def _load() -> dict:
    return yaml.safe_load(STUDY_FILE.read_text(encoding="utf-8"))


def pages() -> list[tuple[str, str]]:
    """Every (algorithm, environment id) the study ran."""
    return [(algo, env) for algo, envs in _load().items() for env in envs]


def page(algo: str, env_id: str) -> dict[str, Any]:
    """The study's page of ``algo`` on ``env_id``: setting, runs, sweeps, target, curves, figures.

    Raises
    ------
    ConfigError
        If the study did not run ``algo`` on ``env_id``.
    """
    envs = _load().get(algo)
    if envs is None:
        raise ConfigError(f"algo must be one of {', '.join(_load())}; got {algo!r}")
    if env_id not in envs:
        raise ConfigError(
            f"the study has no setting of {algo} on {env_id!r}; it ran {', '.join(envs)}: "
            f"give every parameter for another environment"
        )
    out = copy.deepcopy(envs[env_id])
    out.setdefault("runs", 5)
    return out


def runs() -> int:
    """The study's independent runs per setting, the same for every setting (5)."""
    counts = {page(a, e)["runs"] for a, e in pages()}
    if len(counts) != 1:
        raise ConfigError(f"the study's settings must share one number of runs; got {counts}")
    return counts.pop()


def setting_key(algo: str, env_id: str) -> str:
    """The short name of a study setting, e.g. ``sarsa_cartpole``."""
    return next(k for k, v in SETTING_KEYS.items() if v == (algo, env_id))


def settings() -> dict[str, dict[str, Any]]:
    """The study's base setting of every (algorithm, environment), by `setting_key`."""
    return {setting_key(a, e): page(a, e)["setting"] for a, e in pages()}


def configs(episodes: int = 1) -> list:
    """The study's base setting of every (algorithm, environment) as a configuration.

    With ``episodes`` episodes (one by default: what compiling the engine for each needs).
    """
    from rl687.learning.algorithms import make_config

    return [
        make_config(algo, env_id=env_id, **{**page(algo, env_id)["setting"], "episodes": episodes})
        for algo, env_id in pages()
    ]


#: The audit's name of each sweep, and the page's.
_SWEEP_NAMES = {"alpha": "alphas", "n": "ns", "order": "orders", "alpha_pairs": "alpha_pairs"}


def sweeps() -> dict[str, dict[str, list]]:
    """The study's sweeps of every setting, by `setting_key` then hyperparameter."""
    out = {}
    for a, e in pages():
        have = page(a, e)["sweeps"]
        out[setting_key(a, e)] = {k: have[v] for k, v in _SWEEP_NAMES.items() if have.get(v)}
    return out
