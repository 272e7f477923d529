"""What earlier computations measured, so that the next one is estimated from it.

A computation's time is its environment steps times the engine's cost of a step.
Before it starts neither is known: how long an episode lasts depends on how well the
agent learns, and the cost of a step on the machine. `rl687.running.tiers` bounds it
from above, every episode at its time limit and the engine at its slowest. What
this module keeps is what was seen instead, so that the estimate said at the start
is "about", not "up to":

- the episode lengths of the runs of the same setting already in the results cache
  (a request for more runs of a setting, say: `seen_steps`);
- for other settings of a batch group (algorithm, environment, features, order), the
  steps per episode its earlier computations took, and for the machine the seconds
  its engine took against what the cost model priced the same steps at: both in
  ``rates.json`` beside the results cache (`load`, `record`).

`estimate` prices each lane with the best of these it has, and says whether any
lane was left at the bound. None of it changes a number of a result.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

from rl687.running import tiers
from rl687.running.keys import dims

__all__ = ["RATES_FILE", "estimate", "group_of", "load", "record"]

#: The file of the rates, in the results cache's directory.
RATES_FILE = "rates.json"


def group_of(config) -> str:
    """A configuration's batch group as the rates file names it: algorithm|env|features|order."""
    return f"{config.algo}|{config.env_id}|{config.features}|{config.order}"


def load(directory: Path) -> dict:
    """The rates kept in ``directory``: ``{"groups": {group: {episodes, steps}}, "speed": ...}``.

    ``speed`` is ``{"seconds", "priced"}``: the engine's seconds of worker time against
    the cost model's for the same steps (`rl687.running.tiers.engine_step_seconds`).
    Empty where there is no file, or it cannot be read (then nothing is assumed).
    """
    try:
        data = json.loads((Path(directory) / RATES_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {"groups": {}, "speed": {}}
    if not isinstance(data, dict):
        return {"groups": {}, "speed": {}}
    groups = data.get("groups") if isinstance(data.get("groups"), dict) else {}
    speed = data.get("speed") if isinstance(data.get("speed"), dict) else {}
    return {"groups": groups, "speed": speed}


def record(directory: Path, computed: dict, speed: tuple[float, float] | None) -> None:
    """Add what a computation took to the rates in ``directory``; a write that fails is skipped.

    ``computed`` maps a group (`group_of`) to the ``(episodes, steps)`` it ran; ``speed``
    is ``(seconds, priced)``, the worker-seconds the engine took and what the cost model
    priced those steps at, or None where the time says nothing of the engine (it
    compiled meanwhile).
    """
    data = load(directory)
    for group, (episodes, steps) in computed.items():
        old = data["groups"].get(group, {})
        data["groups"][group] = {
            "episodes": int(old.get("episodes", 0)) + int(episodes),
            "steps": int(old.get("steps", 0)) + int(steps),
        }
    if speed is not None and speed[1] > 0:
        old = data["speed"]
        data["speed"] = {
            "seconds": float(old.get("seconds", 0.0)) + speed[0],
            "priced": float(old.get("priced", 0.0)) + speed[1],
        }
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{RATES_FILE}.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(data, f)
        os.replace(tmp, Path(directory) / RATES_FILE)
    except OSError:  # a full or read-only cache: the next estimate is only less sure
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)


def estimate(
    lanes: list[tuple], seen: dict[int, tuple[int, int]], rates: dict, workers: int
) -> tuple[float, bool]:
    """The seconds ``lanes`` of (config, run, index) take on ``workers``, and whether at most.

    A lane's steps are, in order of preference: the mean steps of the runs of its
    setting seen in the cache (``seen[index]`` is their number and steps); its
    episodes times its group's steps per episode in ``rates``; its episodes at the
    time limit (the bound, `rl687.running.tiers`). Its seconds are those steps at the
    cost model's price of a step, times the machine's measured over priced seconds
    where ``rates`` has them. The second value is True where some lane was left at
    the bound: the estimate is then "at most".
    """
    groups, speed = rates.get("groups", {}), rates.get("speed", {})
    priced = float(speed.get("priced", 0.0))
    factor = float(speed.get("seconds", 0.0)) / priced if priced > 0 else 1.0
    total, bounded = 0.0, False
    for config, _, i in lanes:
        n_features, n_actions = dims(config)
        runs, steps = seen.get(i, (0, 0))
        group = groups.get(group_of(config), {})
        step = tiers.engine_step_seconds(config, n_features, n_actions)
        if runs:
            total += steps / runs * step
        elif group.get("episodes"):
            total += config.episodes * group["steps"] / group["episodes"] * step
        else:  # nothing seen: the cost model's bound, every episode at its time limit
            total += tiers.engine_seconds(config, n_features, n_actions)
            bounded = True
    return (total * (factor if math.isfinite(factor) else 1.0) / max(workers, 1), bounded)
