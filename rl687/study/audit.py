"""The audit: every checkable claim of the study, judged on runs and facts with intervals.

The claims are data, in ``claims.yml`` beside this module (its header documents
every field). This module reads them, checks them against the report's settings
and sweeps, measures what each part asks for (`rl687.analysis.measures`), puts a 95%
interval on it (`rl687.analysis.stats`) and turns the interval into a verdict:

- *holds* when the interval supports the claim,
- *does not hold* when it contradicts it,
- *partly* when the parts of a compound claim split (some hold, some do not),
- *undecided* when the interval allows both, and
- *inconsistent* when the study's own text disagrees with itself.

Judging the same claims on the study's 5 runs and on more runs shows which
verdicts rest on too few runs: a verdict that changes is a finding in itself.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd
import yaml

from rl687.analysis import measures, stats
from rl687.errors import ConfigError
from rl687.report.names import algo_label, env_short, param_text
from rl687.report.pages.common import figure_label
from rl687.study.settings import SETTING_KEYS

#: The claims file.
CLAIMS_FILE = Path(__file__).with_name("cmpsci687") / "claims.yml"

#: The verdicts, in the order the table counts them.
VERDICTS = ("holds", "partly", "undecided", "does not hold", "inconsistent")

#: How each verdict is shown (a sphinx-design badge).
BADGES = {
    "holds": "bdg-success",
    "partly": "bdg-warning",
    "undecided": "bdg-secondary",
    "does not hold": "bdg-danger",
    "inconsistent": "bdg-info",
}

#: The audit's settings: key -> (algorithm, environment id), the study's.
SETTINGS = SETTING_KEYS

#: The sweeps a claim may name, and the hyperparameters each one changes.
SWEEPS = {
    "alpha": ("alpha",),
    "n": ("n",),
    "order": ("order",),
    "alpha_pairs": ("alpha_w", "alpha_theta"),
}

_RULES = ("equals", "between", "at_least", "at_most", "best", "less", "greater")
_CLAIM_KEYS = {
    "id",
    "section",
    "says",
    "page",
    "figure",
    "parts",
    "readings",
    "judged",
    "why",
    "found",
}
_PART_KEYS = {"setting", "change", "sweep", "where", "measure", "args", "rule", "label", "fact"}
_READING_KEYS = {"label", "measure", "args", "rule", "fact"}
_SHARED_KEYS = {"measure", "args", "rule"}  # a claim may give these once for all its parts


# -- what is measured -----------------------------------------------------------------------


@dataclass(frozen=True)
class Measure:
    """A measure of `rl687.analysis.measures` as the audit uses it.

    Attributes
    ----------
    function : callable
        ``(returns, lengths, args) -> values``, one value per run.
    kind : str
        ``episode``, ``steps``, ``return``, ``difference``, ``spread``, ``fraction``
        or ``divergence``: what range the value has and how it is written.
    better : str
        ``higher`` or ``lower``: which way a sweep ranks it.
    text : str
        How it is written, formatted with its arguments.
    """

    function: Callable[[np.ndarray, np.ndarray, dict], np.ndarray]
    kind: str
    better: str
    text: str


MEASURES: dict[str, Measure] = {
    "first_reaching": Measure(
        lambda g, n, a: measures.first_reaching(g, a["target"]),
        "episode",
        "lower",
        "first episode with return ≥ {target:g}",
    ),
    "converged_episode": Measure(
        lambda g, n, a: measures.converged_episode(
            g, a["target"], window=a.get("window", 10), tolerance=a.get("tolerance", 0.0)
        ),
        "episode",
        "lower",
        "episode from which the {window}-episode mean stays ≥ {floor:g}",
    ),
    "settled_episode": Measure(
        lambda g, n, a: measures.settled_episode(g, a["target"]),
        "episode",
        "lower",
        "episode from which every return is ≥ {target:g}",
    ),
    "steps_to_reach": Measure(
        lambda g, n, a: measures.steps_to_reach(g, n, a["target"]),
        "steps",
        "lower",
        "actions taken until the first return ≥ {target:g}",
    ),
    "final_mean": Measure(
        lambda g, n, a: measures.final_mean(g, a["k"]),
        "return",
        "higher",
        "mean return of the last {k} episodes",
    ),
    "improvement": Measure(
        lambda g, n, a: measures.improvement(g, a["k"]),
        "difference",
        "higher",
        "mean return of the last {k} episodes minus that of the first {k}",
    ),
    "final_spread": Measure(
        lambda g, n, a: measures.final_spread(g, a["k"]),
        "spread",
        "lower",
        "standard deviation of the return within a run's last {k} episodes",
    ),
    "mean_return": Measure(
        lambda g, n, a: measures.mean_return(g),
        "return",
        "higher",
        "mean return over all episodes",
    ),
    "max_return": Measure(
        lambda g, n, a: measures.max_return(g),
        "return",
        "higher",
        "best single return of a run",
    ),
    "max_smoothed_return": Measure(
        lambda g, n, a: measures.max_smoothed_return(g, a["window"]),
        "return",
        "higher",
        "highest {window}-episode mean return of a run",
    ),
    "truncated_fraction": Measure(
        lambda g, n, a: measures.truncated_fraction(n, a["cap"]),
        "fraction",
        "lower",
        "fraction of episodes cut at the {cap}-step cap",
    ),
    "goal_fraction": Measure(
        lambda g, n, a: measures.goal_fraction(n, a["cap"]),
        "fraction",
        "higher",
        "fraction of episodes ending before the {cap}-step limit",
    ),
    "diverged": Measure(
        lambda g, n, a: measures.diverged(g), "divergence", "lower", "fraction of runs diverged"
    ),
}


# -- facts of the environments --------------------------------------------------------------


@cache
def _acrobot_rollouts(episodes: int = 5, seed: int = 0) -> tuple:
    """`_acrobot_steps`, run once per process and kept: several facts read the same steps."""
    return tuple(_acrobot_steps(episodes, seed))


def _acrobot_steps(episodes: int, seed: int):
    """Steps of a swinging policy on Acrobot-v1 (torque with the second joint's velocity).

    Pushing the actuated joint the way it already turns pumps energy into the
    chain; it reaches the goal in 65 to 122 steps on seeds 0 to 4.
    """
    env = gym.make("Acrobot-v1")
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        done = False
        while not done:
            action = 2 if obs[5] > 0 else 0
            state = np.array(env.unwrapped.state, dtype=float)
            obs, reward, terminated, truncated, _ = env.step(action)
            after = np.array(env.unwrapped.state, dtype=float)
            yield state, after, float(reward), bool(terminated), bool(truncated)
            done = terminated or truncated
    env.close()


@cache
def _cartpole_rollouts(episodes: int, seed: int = 0) -> tuple:
    """`_cartpole_steps`, run once per process and kept: several facts read the same steps."""
    return tuple(_cartpole_steps(episodes, seed))


def _cartpole_steps(episodes: int, seed: int):
    env = gym.make("CartPole-v1")
    rng = np.random.default_rng(seed)
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        done = False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(int(rng.integers(2)))
            yield obs, float(reward), bool(terminated), bool(truncated)
            done = terminated or truncated
    env.close()


def _acrobot_step_reward():
    rewards = {r for _, _, r, term, _ in _acrobot_rollouts() if not term}
    return _single(rewards), "every step of 5 episodes of a swinging policy that did not end one"


def _acrobot_terminal_reward():
    rewards = {r for _, _, r, term, _ in _acrobot_rollouts() if term}
    return _single(rewards), "the step into the goal, on 5 episodes of a swinging policy"


def _acrobot_goal_rule():
    ok = all(
        term == bool(-math.cos(s[0]) - math.cos(s[0] + s[1]) > 1.0)
        for _, s, _, term, _ in _acrobot_rollouts()
    )
    return float(
        ok
    ), "1 if on every step of 5 episodes the episode ended exactly when the height passed 1"


def _single(values: set) -> float:
    return float(next(iter(values))) if len(values) == 1 else math.nan


def _cartpole_step_reward():
    rewards = {r for _, r, term, _ in _cartpole_rollouts(20) if not term}
    return _single(
        rewards
    ), "every step that did not end an episode, 20 episodes of a random policy"


def _cartpole_terminal_reward():
    rewards = {r for _, r, term, _ in _cartpole_rollouts(20) if term}
    return _single(rewards), "the step that ended each of 20 episodes of a random policy"


def _cartpole_max(index: int):
    def read():
        top = max(abs(float(obs[index])) for obs, *_ in _cartpole_rollouts(1000))
        return top, "1000 episodes of a uniformly random policy (seed 0)"

    return read


def _acrobot_internal_state_size():
    env = gym.make("Acrobot-v1")
    env.reset(seed=0)
    size = float(len(env.unwrapped.state))
    env.close()
    return size, "the simulator's state vector (θ₁, θ₂, θ̇₁, θ̇₂)"


#: Facts of the environments: name -> () -> (value, how it was read).
FACTS: dict[str, Callable[[], tuple[float, str]]] = {
    "acrobot_observation_size": lambda: (
        float(gym.make("Acrobot-v1").observation_space.shape[0]),
        "Acrobot-v1's observation space",
    ),
    "acrobot_internal_state_size": _acrobot_internal_state_size,
    "acrobot_actions": lambda: (float(gym.make("Acrobot-v1").action_space.n), "its action space"),
    "acrobot_step_reward": _acrobot_step_reward,
    "acrobot_terminal_reward": _acrobot_terminal_reward,
    "acrobot_goal_rule": _acrobot_goal_rule,
    "acrobot_time_limit": lambda: (
        float(gym.spec("Acrobot-v1").max_episode_steps),
        "the registered time limit",
    ),
    "cartpole_step_reward": _cartpole_step_reward,
    "cartpole_terminal_reward": _cartpole_terminal_reward,
    "cartpole_angle_limit": lambda: (
        math.degrees(gym.make("CartPole-v1").unwrapped.theta_threshold_radians),
        "the environment's threshold, in degrees",
    ),
    "cartpole_position_limit": lambda: (
        float(gym.make("CartPole-v1").unwrapped.x_threshold),
        "the environment's threshold",
    ),
    "cartpole_time_limit": lambda: (
        float(gym.spec("CartPole-v1").max_episode_steps),
        "the registered time limit",
    ),
    "cartpole_x_bound": lambda: (
        float(gym.make("CartPole-v1").observation_space.high[0]),
        "the observation space",
    ),
    "cartpole_theta_bound": lambda: (
        float(gym.make("CartPole-v1").observation_space.high[2]),
        "the observation space",
    ),
    "cartpole_max_speed": _cartpole_max(1),
    "cartpole_max_angular_speed": _cartpole_max(3),
    "acrobot_order3_feature_ratio": lambda: (
        float((3 + 1) ** 6 / (1 + 1) ** 6),
        "(k + 1)^6 features for k = 3 and k = 1",
    ),
}


@cache
def fact(name: str) -> tuple[float, str]:
    """The value of the fact ``name`` and how it was read (computed once per process)."""
    return FACTS[name]()


# -- the claims -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Reading:
    """One way of reading a claim's sentence: the measure its parts are judged by."""

    label: str
    measure: str | None = None
    args: dict = field(default_factory=dict)
    rule: dict = field(default_factory=dict)
    fact: str | None = None


@dataclass(frozen=True)
class Part(Reading):
    """One thing a claim says: a rule on a measure of one setting, a sweep, or a fact."""

    setting: str | None = None
    change: dict = field(default_factory=dict)
    sweep: str | None = None
    where: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Claim:
    """A claim of the study: where it is, what it says, and how it is judged."""

    id: str
    section: str
    says: str
    parts: tuple[Part, ...] = ()
    readings: tuple[Reading, ...] = ()
    judged: int = 0
    why: str = ""
    found: str = ""
    page: str | None = None
    figure: str | None = None

    @property
    def textual(self) -> bool:
        """Whether the claim is the study's text against itself (verdict: inconsistent)."""
        return bool(self.found)

    def resolved(self, reading: int | None) -> list[Part]:
        """The parts with reading ``reading``'s measure, arguments and rule filled in."""
        if reading is None or not self.readings:
            return list(self.parts)
        r = self.readings[reading]
        out = []
        for p in self.parts:
            out.append(
                dataclasses.replace(
                    p,
                    measure=p.measure or r.measure,
                    args={**r.args, **p.args} if not p.measure else p.args,
                    rule=p.rule or r.rule,
                    fact=p.fact or r.fact,
                )
            )
        return out


def _mapping(value: Any, where: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"{where} must be a mapping; got {value!r}")
    return dict(value)


def _check_keys(entry: dict, allowed: set, where: str) -> None:
    extra = sorted(set(entry) - allowed)
    if extra:
        raise ConfigError(
            f"{where}: unknown key(s) {', '.join(extra)}; allowed: {', '.join(sorted(allowed))}"
        )


def _check_rule(rule: dict, where: str) -> None:
    names = [k for k in rule if k != "than"]
    pairwise = names and names[0] in ("less", "greater")
    if len(names) != 1 or names[0] not in _RULES or ("than" in rule) != bool(pairwise):
        raise ConfigError(f"{where}: rule must be one of {', '.join(_RULES)}; got {rule!r}")
    name, value = next(iter(rule.items()))
    if name == "between" and not (
        isinstance(value, list) and len(value) == 2 and value[0] <= value[1]
    ):
        raise ConfigError(f"{where}: between must be [low, high] with low <= high; got {value!r}")
    if name in ("less", "greater") and not (isinstance(value, list) and value):
        raise ConfigError(
            f"{where}: {name} must be a non-empty list of sweep values; got {value!r}"
        )


def load_claims(path: Path | str | None = None) -> list[Claim]:
    """Read and check the claims file.

    Raises
    ------
    ConfigError
        Naming the claim and the field that is wrong.
    """
    path = Path(path) if path is not None else CLAIMS_FILE
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    if not isinstance(data, dict) or not isinstance(data.get("claims"), list):
        raise ConfigError(f"{path} must be a mapping with a list 'claims'")
    claims: list[Claim] = []
    for i, entry in enumerate(data["claims"]):
        where = f"{path.name}, claim {i + 1}"
        if not isinstance(entry, dict):
            raise ConfigError(f"{where} must be a mapping")
        where = f"{path.name}, claim {entry.get('id', i + 1)}"
        _check_keys(entry, _CLAIM_KEYS | _SHARED_KEYS, where)
        for key in ("id", "section", "says"):
            if not isinstance(entry.get(key), str) or not entry[key]:
                raise ConfigError(f"{where}: {key} must be a non-empty string")
        if any(c.id == entry["id"] for c in claims):
            raise ConfigError(f"{where}: id {entry['id']!r} is used twice")
        shared = {k: entry[k] for k in _SHARED_KEYS if k in entry}
        readings = []
        for j, r in enumerate(entry.get("readings") or []):
            _check_keys(r, _READING_KEYS, f"{where}, reading {j + 1}")
            readings.append(
                Reading(
                    label=str(r.get("label", f"reading {j + 1}")),
                    measure=r.get("measure"),
                    args=_mapping(r.get("args"), f"{where}, reading {j + 1}, args"),
                    rule=_mapping(r.get("rule"), f"{where}, reading {j + 1}, rule"),
                    fact=r.get("fact"),
                )
            )
        parts = []
        for j, p in enumerate(entry.get("parts") or []):
            pw = f"{where}, part {j + 1}"
            _check_keys(p, _PART_KEYS, pw)
            p = {**shared, **p}
            parts.append(
                Part(
                    label=str(p.get("label", f"part {j + 1}")),
                    setting=p.get("setting"),
                    change=_mapping(p.get("change"), f"{pw}, change"),
                    sweep=p.get("sweep"),
                    where=_mapping(p.get("where"), f"{pw}, where"),
                    measure=p.get("measure"),
                    args=_mapping(p.get("args"), f"{pw}, args"),
                    rule=_mapping(p.get("rule"), f"{pw}, rule"),
                    fact=p.get("fact"),
                )
            )
        found = entry.get("found") or ""
        if bool(found) == bool(parts):
            raise ConfigError(
                f"{where}: give either parts (to judge) or found (the study against itself)"
            )
        judged = entry.get("judged", 0)
        if readings and not (isinstance(judged, int) and 0 <= judged < len(readings)):
            raise ConfigError(
                f"{where}: judged must be the index of a reading, 0..{len(readings) - 1}"
            )
        claim = Claim(
            id=entry["id"],
            section=entry["section"],
            says=entry["says"],
            parts=tuple(parts),
            readings=tuple(readings),
            judged=judged,
            why=" ".join(str(entry.get("why", "")).split()),
            found=" ".join(str(found).split()),
            page=entry.get("page"),
            figure=entry.get("figure"),
        )
        for k in range(max(1, len(readings))) if parts else []:
            for j, part in enumerate(claim.resolved(k if readings else None)):
                _check_part(
                    part, f"{where}, part {j + 1}" + (f", reading {k + 1}" if readings else "")
                )
        claims.append(claim)
    return claims


def _check_part(part: Part, where: str) -> None:
    if (part.fact is None) == (part.setting is None):
        raise ConfigError(f"{where}: a part needs exactly one of fact and setting")
    if part.fact is not None:
        if part.fact not in FACTS:
            raise ConfigError(
                f"{where}: unknown fact {part.fact!r}; known: {', '.join(sorted(FACTS))}"
            )
    else:
        if part.setting not in SETTINGS:
            raise ConfigError(
                f"{where}: unknown setting {part.setting!r}; known: {', '.join(SETTINGS)}"
            )
        if part.measure not in MEASURES:
            raise ConfigError(
                f"{where}: measure must be one of {', '.join(MEASURES)}; got {part.measure!r}"
            )
        if part.sweep is not None and part.sweep not in SWEEPS:
            raise ConfigError(
                f"{where}: sweep must be one of {', '.join(SWEEPS)}; got {part.sweep!r}"
            )
    _check_rule(part.rule, where)
    name = next(iter(part.rule))
    if (name in ("best", "less", "greater")) != (part.sweep is not None):
        raise ConfigError(f"{where}: the rules best, less and greater need a sweep, and only they")


# -- settings, sweeps and the runs they need ------------------------------------------------


def _as_change(sweep: str, value: Any) -> dict:
    names = SWEEPS[sweep]
    values = list(value) if len(names) > 1 else [value]
    if len(values) != len(names):
        raise ConfigError(f"a value of sweep {sweep} must give {', '.join(names)}; got {value!r}")
    return dict(zip(names, values, strict=True))


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def sweep_values(part: Part, sweeps: dict) -> list:
    """The values of the sweep a part names, as the page runs them, filtered by ``where``.

    Raises
    ------
    ConfigError
        If the page has no such sweep, or a value the rule names is not in it exactly.
    """
    have = (sweeps.get(part.setting) or {}).get(part.sweep)
    if not isinstance(have, list) or not have:
        raise ConfigError(
            f"claim part {part.label!r}: the page of {part.setting} has no sweep {part.sweep!r}"
        )
    values = [
        v for v in have if all(_as_change(part.sweep, v)[k] == x for k, x in part.where.items())
    ]
    name, named = next(iter(part.rule.items()))
    wanted = [named] if name == "best" else [*named, *part.rule.get("than", [])]
    for value in wanted:
        if not any(_same(value, v) for v in values):
            raise ConfigError(
                f"claim part {part.label!r} names {part.sweep} = {value!r}, which is not in the "
                f"sweep of {part.setting}{' where ' + str(part.where) if part.where else ''}: "
                f"{values!r}"
            )
    return values


def check_claims(claims: Iterable[Claim], settings: dict, sweeps: dict) -> None:
    """Check that every setting and sweep value the claims name is run by the report.

    Raises
    ------
    ConfigError
        Naming the claim and the missing setting; never substitutes a neighbour.
    """
    for claim in claims:
        for k in range(max(1, len(claim.readings))):
            for part in claim.resolved(k if claim.readings else None):
                if part.setting is None:
                    continue
                if part.setting not in settings:
                    raise ConfigError(f"claim {claim.id}: settings has no {part.setting!r}")
                if part.sweep is not None:
                    try:
                        sweep_values(part, sweeps)
                    except ConfigError as err:
                        raise ConfigError(f"claim {claim.id}: {err}") from None


def changes_of(part: Part, sweeps: dict) -> list[dict]:
    """The hyperparameter changes of every setting a part is judged on."""
    if part.sweep is None:
        return [dict(part.change)]
    return [{**part.change, **_as_change(part.sweep, v)} for v in sweep_values(part, sweeps)]


def needed(claims: Iterable[Claim], sweeps: dict) -> list[tuple[str, dict]]:
    """Every (setting, change) the claims are judged on, each once, in order."""
    out: list[tuple[str, dict]] = []
    for claim in claims:
        for k in range(max(1, len(claim.readings))):
            for part in claim.resolved(k if claim.readings else None):
                if part.setting is None:
                    continue
                for change in changes_of(part, sweeps):
                    if (part.setting, change) not in out:
                        out.append((part.setting, change))
    return out


# -- judging --------------------------------------------------------------------------------


@dataclass
class Finding:
    """A verdict and what it rests on, in words (numbers with intervals and runs)."""

    verdict: str
    text: str


def combine(verdicts: list[str]) -> str:
    """The verdict of a claim (or a rule over pairs) from the verdicts of its parts.

    Holds when every part holds; partly when some hold and some do not; does not
    hold when one does not and none holds; undecided otherwise.
    """
    if not verdicts:
        raise ValueError("combine needs at least one verdict")
    if all(v == "holds" for v in verdicts):
        return "holds"
    if "holds" in verdicts and ("does not hold" in verdicts or "partly" in verdicts):
        return "partly"
    if "partly" in verdicts:
        return "partly"
    if "does not hold" in verdicts:
        return "does not hold"
    return "undecided"


def scalar_verdict(interval: stats.Interval, rule: dict) -> str:
    """Judge an interval against a rule on one value (equals, between, at_least, at_most)."""
    name, value = next(iter(rule.items()))
    lo, hi = interval.low, interval.high
    if not (np.isfinite(interval.estimate)):
        return "does not hold"
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "undecided"
    if name == "equals":
        a = b = float(value)
    elif name == "between":
        a, b = float(value[0]), float(value[1])
    elif name == "at_least":
        a, b = float(value), math.inf
    elif name == "at_most":
        a, b = -math.inf, float(value)
    else:
        raise ValueError(f"{name} is not a rule on one value")
    close = 1e-9 * max(1.0, abs(a) if np.isfinite(a) else 1.0, abs(b) if np.isfinite(b) else 1.0)
    if lo >= a - close and hi <= b + close:
        return "holds"
    if hi < a - close or lo > b + close:
        return "does not hold"
    return "undecided"


def _bounds(kind: str, env_id: str, episodes: int) -> tuple[float, float] | None:
    lo, hi = measures.return_range(env_id)
    cap = gym.spec(env_id).max_episode_steps or math.inf
    return {
        "episode": (1.0, episodes + 1.0),
        "steps": (1.0, episodes * cap + 1.0),
        "return": (lo, hi),
        "difference": (lo - hi, hi - lo),
        "spread": (0.0, hi - lo),
        "fraction": (0.0, 1.0),
    }.get(kind)


def _fmt(x: float, kind: str) -> str:
    if not np.isfinite(x):
        return "–"
    digits = {"episode": 0, "steps": 0, "fraction": 2, "divergence": 2}.get(kind, 1)
    return f"{x:,.{digits}f}"


def interval_text(i: stats.Interval, kind: str) -> str:
    """``estimate [low, high]``, as the audit writes a number."""
    if i.n == 0 and i.method != "exact":
        return "diverged in every run"
    if i.method == "exact":
        return _fmt(i.estimate, kind)
    if not (np.isfinite(i.low) and np.isfinite(i.high)):
        return f"{_fmt(i.estimate, kind)} (no interval from {i.n} run{'s' * (i.n != 1)})"
    return f"{_fmt(i.estimate, kind)} [{_fmt(i.low, kind)}, {_fmt(i.high, kind)}]"


@dataclass
class Values:
    """One setting's per-run values of a measure, and their interval."""

    values: np.ndarray
    interval: stats.Interval
    note: str
    args: dict


def resolved_args(part: Part, episodes: int, env_id: str) -> dict:
    """A part's measure arguments with the defaults filled in.

    ``k: null`` becomes 10% of the episodes (at least 2); ``cap``, where a measure
    needs it, the environment's time limit; ``window`` 10 and ``tolerance`` 0.
    """
    args = dict(part.args)
    if "k" in args and args["k"] is None:
        args["k"] = max(2, episodes // 10)
    if part.measure in ("truncated_fraction", "goal_fraction") and "cap" not in args:
        args["cap"] = int(gym.spec(env_id).max_episode_steps)
    if part.measure == "converged_episode":
        args.setdefault("window", 10)
        args.setdefault("tolerance", 0.0)
    return args


def measure_setting(df: pd.DataFrame, part: Part, env_id: str) -> Values:
    """Measure one setting's runs as ``part`` asks; the interval is clipped to the value's range."""
    m = MEASURES[part.measure]
    g, n = measures.matrices(df)
    episodes = g.shape[1]
    args = resolved_args(part, episodes, env_id)
    values = np.asarray(m.function(g, n, args), dtype=float)
    notes = []
    if m.kind == "divergence":
        interval = stats.proportion_interval(int(values.sum()), len(values))
        when = measures.divergence_episode(g)
        when = when[np.isfinite(when)]
        if len(when):
            notes.append(
                f"diverged on episode {int(when.min())}"
                if when.min() == when.max()
                else f"diverged between episodes {int(when.min())} and {int(when.max())}"
            )
    else:
        finite = values[np.isfinite(values)]
        if len(finite) < len(values):
            notes.append(f"{len(values) - len(finite)} diverged run(s) left out")
        interval = stats.mean_interval(finite, bounds=_bounds(m.kind, env_id, episodes))
        if interval.clipped:
            notes.append("interval clipped to the possible range")
        if m.kind == "episode":
            never = measures.censored(values, episodes)
            if never:
                notes.append(f"{never} run(s) never got there, counted as episode {episodes + 1}")
    if "target" in args:
        args["floor"] = args["target"] - args.get("tolerance", 0.0)
    return Values(values, interval, "; ".join(notes), args)


def _text_of(part: Part, v: Values, runs: int) -> str:
    m = MEASURES[part.measure]
    note = f"; {v.note}" if v.note else ""
    text = m.text.format(**v.args)
    return f"{text}: {interval_text(v.interval, m.kind)} ({runs} runs{note})"


def _setting_name(change: dict, sweep: str) -> str:
    names = SWEEPS[sweep]
    vals = [change[k] for k in names]
    show = {k: param_text(k) for k in names}
    if len(names) == 1:
        return f"{show.get(names[0], names[0])} = {vals[0]:g}"
    return (
        "("
        + ", ".join(show.get(k, k) for k in names)
        + ") = ("
        + ", ".join(f"{x:g}" for x in vals)
        + ")"
    )


def _advantage(x: Values, y: Values, better: str) -> stats.Interval:
    """Interval of how much better x is than y (> 0: x better), by Welch's t."""
    a, b = x.values, y.values
    return (
        stats.difference_interval(a, b) if better == "higher" else stats.difference_interval(b, a)
    )


def _pair_verdict(adv: stats.Interval) -> str:
    if adv.method == "exact" and adv.estimate == 0:
        return "does not hold"
    if adv.low > 0:
        return "holds"
    if adv.high < 0:
        return "does not hold"
    return "undecided"


def rule_text(rule: dict) -> str:
    """What a scalar rule asks, in words: what the interval must do for the verdict to hold."""
    name, value = next(iter(rule.items()))
    if name == "equals":
        return f"the study says {value:g}"
    if name == "between":
        return f"holds if the interval lies within [{value[0]:g}, {value[1]:g}]"
    if name == "at_least":
        return f"holds if the interval lies at or above {value:g}"
    if name == "at_most":
        return f"holds if the interval lies at or below {value:g}"
    raise ValueError(f"{name} is not a rule on one value")


def judge_part(
    part: Part, fetch: Callable[[str, dict], pd.DataFrame], sweeps: dict, runs: int
) -> Finding:
    """Judge one part of a claim; ``fetch(setting, change)`` returns that setting's runs."""
    if part.fact is not None:
        value, how = fact(part.fact)
        interval = stats.Interval(value, value, value, 0, "exact")
        verdict = scalar_verdict(interval, part.rule)
        return Finding(verdict, f"{part.label}: {value:g} ({how}; exact); {rule_text(part.rule)}")
    env_id = SETTINGS[part.setting][1]
    m = MEASURES[part.measure]
    if part.sweep is None:
        v = measure_setting(fetch(part.setting, dict(part.change)), part, env_id)
        return Finding(
            scalar_verdict(v.interval, part.rule),
            f"{part.label}: {_text_of(part, v, runs)}; {rule_text(part.rule)}",
        )
    changes = changes_of(part, sweeps)
    found = {
        _setting_name(c, part.sweep): measure_setting(fetch(part.setting, c), part, env_id)
        for c in changes
    }
    name, named = next(iter(part.rule.items()))

    def label(value) -> str:
        return _setting_name(_as_change(part.sweep, value), part.sweep)

    def ok(v: Values) -> bool:
        return bool(np.isfinite(v.values).all())

    listing = "; ".join(f"{k}: {interval_text(v.interval, m.kind)}" for k, v in found.items())
    first = next(iter(found.values()))
    head = f"{part.label}, {m.text.format(**first.args)} ({runs} runs each): {listing}"
    pairs: list[tuple[str, str, str]] = []  # (verdict, x, y)
    if name == "best":
        x = label(named)
        others = [k for k in found if k != x]
        for y in others:
            if not ok(found[x]):
                pairs.append(("does not hold", x, y))
            elif not ok(found[y]):
                pairs.append(("holds", x, y))
            else:
                adv = _advantage(found[x], found[y], m.better)
                pairs.append((_pair_verdict(adv), x, y))
    else:
        firsts = [label(v) for v in named]
        seconds = [label(v) for v in part.rule["than"]]
        # less: the first list's values are lower; for a lower-is-better measure that is "better"
        direction = "lower" if name == "less" else "higher"
        for x in firsts:
            for y in seconds:
                adv = (
                    stats.difference_interval(found[y].values, found[x].values)
                    if direction == "lower"
                    else stats.difference_interval(found[x].values, found[y].values)
                )
                pairs.append((_pair_verdict(adv), x, y))
    if name == "best":
        # best is one statement, not one per rival: it fails on any rival it does not beat
        verdicts = {p[0] for p in pairs}
        verdict = (
            "does not hold"
            if "does not hold" in verdicts
            else "undecided"
            if "undecided" in verdicts
            else "holds"
        )
    else:
        verdict = combine([p[0] for p in pairs])
    beaten = [f"{y}" for v, x, y in pairs if v == "holds"]
    lost = [f"{y}" for v, x, y in pairs if v == "does not hold"]
    tied = [f"{y}" for v, x, y in pairs if v == "undecided"]
    if name == "best":
        why = []
        if beaten:
            why.append(f"better than {', '.join(beaten)}")
        if lost:
            why.append(f"not better than {', '.join(lost)}")
        if tied:
            why.append(f"not told apart from {', '.join(tied)}")
        tail = (
            f" — {label(named)} is " + "; ".join(why) + " (95% Welch intervals of the differences)"
        )
    else:
        word = "below" if name == "less" else "above"
        tail = " — " + "; ".join(f"{x} {word} {y}: {v}" for v, x, y in pairs)
    return Finding(verdict, head + tail)


@dataclass
class Judgement:
    """A claim's verdict at one number of runs, each reading's findings, and which one counts."""

    verdict: str
    readings: list[tuple[str, str, list[Finding]]]  # (label, verdict, findings)
    judged: int | None


def judge(
    claim: Claim, fetch: Callable[[str, dict], pd.DataFrame], sweeps: dict, runs: int
) -> Judgement:
    """Judge a claim on ``runs`` runs of each setting (``fetch`` gives them)."""
    if claim.textual:
        return Judgement("inconsistent", [], None)
    readings = []
    for k in range(max(1, len(claim.readings))):
        reading = k if claim.readings else None
        findings = [judge_part(p, fetch, sweeps, runs) for p in claim.resolved(reading)]
        label = claim.readings[k].label if claim.readings else ""
        readings.append((label, combine([f.verdict for f in findings]), findings))
    judged = claim.judged if claim.readings else 0
    return Judgement(readings[judged][1], readings, judged if claim.readings else None)


# -- the page -------------------------------------------------------------------------------


def badge(verdict: str) -> str:
    """A verdict as a coloured badge (MyST, sphinx-design)."""
    return f"{{{BADGES[verdict]}}}`{verdict}`"


def _figure_link(page: str, figure: str) -> str:
    """A link to a page's figure, named by its page and the study's figure number."""
    from rl687.study import settings as study

    algo, env_id = SETTINGS[page]
    number = study.page(algo, env_id)["figures"].get(figure)
    name = algo_label(algo)
    env = env_short(env_id)
    which = f"study fig. {number}" if number is not None else "not in the study"
    return f"{{ref}}`{name} · {env}, {which} <{figure_label(page, figure)}>`"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def table(
    claims: list[Claim],
    few: dict[str, Judgement],
    many: dict[str, Judgement],
    runs: tuple[int, int],
) -> str:
    """The verdict table (MyST Markdown): a row per claim, both verdicts, a link to its runs."""
    r1, r2 = runs
    lines = [
        f"| # | section | the study says | at {r1} runs | at {r2} runs | runs shown in |",
        "|---:|:---|:---|:---|:---|:---|",
    ]
    for i, c in enumerate(claims, 1):
        a, b = few[c.id].verdict, many[c.id].verdict
        flag = " **changed**" if a != b else ""
        where = _figure_link(c.page, c.figure) if c.page and c.figure else "–"
        lines.append(
            f"| [{i}](#audit-{c.id}) | {_cell(c.section)} | {_cell(c.says)} | {badge(a)} | "
            f"{badge(b)}{flag} | {where} |"
        )
    return "\n".join(lines)


def details(
    claims: list[Claim],
    few: dict[str, Judgement],
    many: dict[str, Judgement],
    runs: tuple[int, int],
) -> str:
    """Claim by claim: each reading, each part's numbers with intervals, at both run counts."""
    out = []
    for i, c in enumerate(claims, 1):
        out.append(f"(audit-{c.id})=")
        out.append(f"**{i}. {_cell(c.section)}:** *{_cell(c.says)}*\n")
        if c.textual:
            out.append(f"{badge('inconsistent')} {c.found}\n")
            continue
        measured = any(
            p.setting is not None
            for k in range(max(1, len(c.readings)))
            for p in c.resolved(k if c.readings else None)
        )
        shown = zip(runs, (few[c.id], many[c.id]), strict=True) if measured else [(0, few[c.id])]
        for runs_, j in shown:
            head = f"{runs_} runs" if measured else "exact, on the environment (no runs)"
            out.append(f"- **{head}:** {badge(j.verdict)}")
            for k, (label, verdict, findings) in enumerate(j.readings):
                indent = "  "
                if label:
                    judged = " (judged)" if k == j.judged else ""
                    out.append(f"{indent}- reading *{label}*{judged}: {badge(verdict)}")
                    indent = "    "
                for f in findings:
                    out.append(f"{indent}- {badge(f.verdict)} {f.text}")
        if c.why:
            out.append(f"\n*Read as:* {c.why}")
        out.append("")
    return "\n".join(out)


def counts(judgements: dict[str, Judgement]) -> dict[str, int]:
    """How many claims got each verdict."""
    tally = {v: 0 for v in VERDICTS}
    for j in judgements.values():
        tally[j.verdict] += 1
    return tally


# -- the runs -------------------------------------------------------------------------------


def check_budget(*, runs: Any, more_runs: Any, seed: Any, episodes: Any) -> None:
    """Check the audit page's parameters before any run starts.

    Raises
    ------
    ConfigError
        Naming the parameter and what it may be.
    """

    def whole(value: Any, low: int) -> bool:
        return isinstance(value, int) and not isinstance(value, bool) and value >= low

    if not whole(runs, 2):
        raise ConfigError(
            f"runs must be an integer >= 2 (an interval needs two runs); got {runs!r}"
        )
    if not whole(more_runs, runs):
        raise ConfigError(f"more_runs must be an integer >= runs ({runs}); got {more_runs!r}")
    if not whole(seed, 0):
        raise ConfigError(f"seed must be an integer >= 0; got {seed!r}")
    if episodes is not None and not whole(episodes, 1):
        raise ConfigError(f"episodes must be None or an integer >= 1; got {episodes!r}")


def config_of(key: str, settings: dict, change: dict, runs: int, seed: int):
    """The configuration of setting ``key`` with ``change``, ``runs`` runs and ``seed``."""
    from rl687.learning.algorithms import make_config

    algo, env_id = SETTINGS[key]
    return make_config(algo, env_id=env_id, runs=runs, seed=seed, **{**settings[key], **change})


def fetcher(configs: dict, results: dict, runs: int) -> Callable[[str, dict], pd.DataFrame]:
    """A ``fetch(setting, change)`` for `judge` over computed results, keyed as `needed` gives.

    ``configs`` and ``results`` map ``(setting, sorted change items)`` to a
    configuration and its runs (`rl687.running.experiment.compute`); ``fetch`` gives the
    first ``runs`` of them. Run r depends on (seed, r) alone, so the first 5 of 30
    runs are the 5 runs of the same setting: one computation serves both judgements.
    """
    from rl687.running.experiment import to_frame

    frames: dict = {}

    def fetch(key: str, change: dict) -> pd.DataFrame:
        k = (key, tuple(sorted(change.items())))
        if k not in frames:
            config = configs[k]
            if runs > config.runs:
                raise ValueError(f"runs must be at most the {config.runs} computed; got {runs}")
            frames[k] = to_frame(config.replace(runs=runs), results[k][:runs])
        return frames[k]

    return fetch
