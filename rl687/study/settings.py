"""A study's settings, sweeps, figure numbers and paragraphs, read from its folder.

A study is a folder of data files (the CMPSCI 687 study's is ``cmpsci687/`` beside
this module, the default of every function here):

``study.yml``
    for each algorithm on each environment: its key, its base setting, the sweeps
    around it, its target, curves and figure numbers;
``claims.yml``
    the claims the audit judges (`rl687.study.claims`);
``paragraphs.yml``
    what the study reports of each section of an algorithm's page, in its words.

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
    "STUDY_DIR",
    "configs",
    "folder_of",
    "page",
    "pages",
    "paragraphs",
    "runs",
    "setting_key",
    "setting_keys",
    "settings",
    "sweeps",
]

#: The folder of the CMPSCI 687 study, the default study.
STUDY_DIR = Path(__file__).with_name("cmpsci687")


def folder_of(folder: Path | str | None) -> Path:
    """The study folder ``folder``, or the CMPSCI 687 study's when it is None."""
    return STUDY_DIR if folder is None else Path(folder)


@cache
def _read(path: Path) -> Any:
    if not path.is_file():
        raise ConfigError(f"the study has no file {path}")
    return yaml.safe_load(path.read_text(encoding="utf-8")) or {}


def _load(folder: Path | str | None = None) -> dict:
    return _read(folder_of(folder).resolve() / "study.yml")


#: The key of ``study.yml`` that names the algorithms its comparison sets side by side;
#: every other key is an algorithm.
COMPARED = "compared"


def _algorithms(folder: Path | str | None = None) -> dict:
    return {k: v for k, v in _load(folder).items() if k != COMPARED}


def pages(folder: Path | str | None = None) -> list[tuple[str, str]]:
    """Every (algorithm, environment id) the study ran."""
    return [(algo, env) for algo, envs in _algorithms(folder).items() for env in envs]


def compared(folder: Path | str | None = None) -> tuple[str, str]:
    """The two algorithms the study compares, in its order (``compared`` in ``study.yml``).

    Raises
    ------
    ConfigError
        If the study names no such pair, or one of them it did not run.
    """
    pair = _load(folder).get(COMPARED)
    algos = _algorithms(folder)
    if not (isinstance(pair, list) and len(pair) == 2 and all(a in algos for a in pair)):
        raise ConfigError(
            f"study.yml: {COMPARED} must be a list of two of its algorithms "
            f"({', '.join(algos)}); got {pair!r}"
        )
    return pair[0], pair[1]


def page(algo: str, env_id: str, folder: Path | str | None = None) -> dict[str, Any]:
    """The study's page of ``algo`` on ``env_id``: setting, runs, sweeps, target, curves, figures.

    Raises
    ------
    ConfigError
        If the study did not run ``algo`` on ``env_id``.
    """
    data = _algorithms(folder)
    envs = data.get(algo)
    if envs is None:
        raise ConfigError(f"algo must be one of {', '.join(data)}; got {algo!r}")
    if env_id not in envs:
        raise ConfigError(
            f"the study has no setting of {algo} on {env_id!r}; it ran {', '.join(envs)}: "
            f"give every parameter for another environment"
        )
    out = copy.deepcopy(envs[env_id])
    out.setdefault("runs", 5)
    return out


def runs(folder: Path | str | None = None) -> int:
    """The study's independent runs per setting, the same for every setting (5)."""
    counts = {page(a, e, folder)["runs"] for a, e in pages(folder)}
    if len(counts) != 1:
        raise ConfigError(f"the study's settings must share one number of runs; got {counts}")
    return counts.pop()


def setting_keys(folder: Path | str | None = None) -> dict[str, tuple[str, str]]:
    """The short name (``key``) of each (algorithm, environment) the study ran.

    Raises
    ------
    ConfigError
        If a setting has no key, or two share one.
    """
    out: dict[str, tuple[str, str]] = {}
    for algo, env_id in pages(folder):
        key = page(algo, env_id, folder).get("key")
        if not isinstance(key, str) or not key:
            raise ConfigError(f"study.yml: {algo} on {env_id} needs a key (a short name)")
        if key in out:
            raise ConfigError(f"study.yml: the key {key!r} is used twice")
        out[key] = (algo, env_id)
    return out


def setting_key(algo: str, env_id: str, folder: Path | str | None = None) -> str:
    """The short name of a study setting, e.g. ``sarsa_cartpole``."""
    return next(k for k, v in setting_keys(folder).items() if v == (algo, env_id))


def settings(folder: Path | str | None = None) -> dict[str, dict[str, Any]]:
    """The study's base setting of every (algorithm, environment), by `setting_key`."""
    return {k: page(a, e, folder)["setting"] for k, (a, e) in setting_keys(folder).items()}


def configs(episodes: int = 1, folder: Path | str | None = None) -> list:
    """The study's base setting of every (algorithm, environment) as a configuration.

    With ``episodes`` episodes (one by default: what compiling the engine for each needs).
    """
    from rl687.learning.algorithms import make_config

    return [
        make_config(
            algo, env_id=env_id, **{**page(algo, env_id, folder)["setting"], "episodes": episodes}
        )
        for algo, env_id in pages(folder)
    ]


def sweeps(folder: Path | str | None = None) -> dict[str, dict[str, list]]:
    """The study's sweeps of every setting that it ran, by `setting_key` then sweep."""
    out = {}
    for key, (a, e) in setting_keys(folder).items():
        have = page(a, e, folder).get("sweeps") or {}
        out[key] = {name: values for name, values in have.items() if values}
    return out


def paragraphs(algo: str, folder: Path | str | None = None) -> dict[str, dict[str, str]]:
    """What the study reports of each section of ``algo``'s pages: environment -> section -> text.

    Read from the study's ``paragraphs.yml``; a study without the file, or without
    ``algo`` in it, reports nothing (an empty mapping).
    """
    path = folder_of(folder).resolve() / "paragraphs.yml"
    if not path.is_file():
        return {}
    return copy.deepcopy(_read(path).get(algo) or {})
