"""How the report writes a setting: hyperparameters, algorithms, environments, intervals.

The one place the report's words for these are written. Tables, figures, page
text, the audit and the command line all name a setting the same way, e.g.
``α = 0.001, n = 8``, and write a mean with its 95% interval as ``m [low, high]``.
An algorithm's names (title, label, abbreviation, subject, slug) are fields of its
registry entry (`rl687.learning.algorithms.Algorithm`), its parameters' symbols the
metadata of its configuration's fields (`rl687.learning.algorithms.symbols`), and an
environment's names its declaration (`rl687.envs.specs`): all read here.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

from rl687.envs import specs
from rl687.learning import algorithms as registry

__all__ = [
    "algo_abbreviation",
    "algo_label",
    "algo_subject",
    "algo_title",
    "env_name",
    "env_short",
    "env_slug",
    "format_value",
    "mean_ci_text",
    "param_text",
    "setting_name",
    "symbols",
]


def symbols(text: str) -> str:
    """Write the fields named in braces in ``text`` with their symbols: ``{alpha}`` is ``α``."""
    return text.format_map({k: param_text(k) for k in re.findall(r"{(\w+)}", text)})


def _name(algo: str, kind: str) -> str:
    """The registry entry's name of ``kind`` for ``algo`` (``algo`` itself if unregistered)."""
    entry = registry.algorithms().get(algo)
    return getattr(entry, kind) if entry else algo


def algo_title(algo: str) -> str:
    """How headings and captions name an algorithm, e.g. ``one-step actor-critic``."""
    return _name(algo, "title")


def algo_label(algo: str) -> str:
    """How legends and tables name an algorithm, e.g. ``actor-critic`` (else ``algo`` itself)."""
    return _name(algo, "label")


def algo_abbreviation(algo: str) -> str:
    """How a table's narrow columns name an algorithm, e.g. ``AC``."""
    return _name(algo, "abbreviation")


def algo_subject(algo: str) -> str:
    """How a sentence names an algorithm as its subject, e.g. ``the actor-critic``."""
    return _name(algo, "subject")


def format_value(value) -> str:
    """Write a hyperparameter's value: a float in its shortest form (``0.001``), else ``str``."""
    if isinstance(value, float | np.floating):
        return f"{float(value):g}"
    return str(value)


def param_text(param: str) -> str:
    """Return how a hyperparameter is written, e.g. ``α`` for ``alpha``.

    Parameters
    ----------
    param : str
        A column name.

    Returns
    -------
    str
    """
    return registry.symbols().get(param, param)


def setting_name(keys: Sequence[str], values: Sequence) -> str:
    """Name a setting by its hyperparameter values, e.g. ``α = 0.001, n = 8``.

    Parameters
    ----------
    keys : sequence of str
        Column names (``alpha``, ``n``, ``algo``...).
    values : sequence
        Their values; an algorithm is named without ``algo =``.

    Returns
    -------
    str
    """
    parts = []
    for k, v in zip(keys, values, strict=True):
        if k == "algo":
            parts.append(algo_label(str(v)))
        elif k == "env_id":
            parts.append(str(v))
        else:
            parts.append(f"{param_text(k)} = {format_value(v)}")
    return ", ".join(parts)


def env_name(env_id: str) -> str:
    """How the text names an environment, its declaration's name: ``the 687-GridWorld``."""
    return specs.get(env_id).name


def env_short(env_id: str) -> str:
    """An environment's short name, ``GridWorld``; else its id up to the version, ``CartPole``."""
    return specs.get(env_id).short


def env_slug(env_id: str) -> str:
    """An environment's part of page and figure labels, ``cartpole``; else its id, lower case."""
    return specs.get(env_id).slug


def mean_ci_text(m: float, lo: float, hi: float, digits: int) -> str:
    """``m [lo, hi]``: a mean and its 95% interval (the mean alone if there is none)."""
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"
