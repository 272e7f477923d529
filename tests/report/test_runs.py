"""rl687.report.runs: the runs each page declares are every run its notebook computes.

The report computes the planned runs of the pages before their notebooks; here that
plan, for the report's own executions at a few episodes, fills an empty results cache,
and then each page is made and its parts run, as its notebook runs them: not one run
more may be computed, which a result written to the cache would show.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402
from checks import ROOT  # noqa: E402

from rl687.report import checks, plan, runs  # noqa: E402
from rl687.running import cache  # noqa: E402

#: The report at a glance: a few episodes and runs of every setting.
SMALL = {"episodes": 4, "runs": 2, "more_runs": 3, "sensitivity_episodes": 2, "eval_episodes": 1}

#: The audit's episodes: its claims read windows of up to 100.
AUDIT_EPISODES = 120

ON = {"cache": True, "workers": 1}


def _entries(directory) -> int:
    return sum(1 for p in directory.rglob("*") if p.is_file())


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    directory = tmp_path_factory.mktemp("cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(cache.CACHE_ENV, str(directory))
        executions = plan.apply_overrides(plan.load_report(ROOT), SMALL, ROOT)
        for e in executions:  # the claims read windows of up to 100 episodes
            if e.name == "audit":
                e.parameters["episodes"] = AUDIT_EPISODES
            if e.name == "classic":  # its table's windows within the few episodes
                e.parameters.update(first=2, last=2)
        checked = checks.check_executions(executions, ROOT, SMALL)
        configs = runs.planned(executions, checked)
        done = runs.compute_planned(configs, ROOT, 1)
    assert done["runs"] == sum(c.runs for c in configs) and done["cached"] == 0
    return {"dir": directory, "checked": checked, "configs": configs}


def _made(planned, name: str, monkeypatch, *parts: str) -> None:
    """Make the page of execution ``name`` with the cache on, run ``parts``; no run computed."""
    monkeypatch.setenv(cache.CACHE_ENV, str(planned["dir"]))
    before = _entries(planned["dir"])
    page, args, params = planned["checked"][name]
    made = page(*args, params, engine=ON)
    for part in parts:
        getattr(made, part)()
    assert _entries(planned["dir"]) == before, f"{name} computed runs its plan did not hold"


def test_the_plan_holds_each_setting_once(planned) -> None:
    configs = planned["configs"]
    assert len(configs) == len(set(configs)) > 100
    assert {c.algo for c in configs} == {"sarsa", "actor-critic", "sarsa-lambda"}


@pytest.mark.parametrize("name", ["sarsa_cartpole", "ac_gridworld"])
def test_an_algorithm_page_computes_nothing_it_did_not_plan(planned, monkeypatch, name) -> None:
    page, args, params = planned["checked"][name]
    monkeypatch.setenv(cache.CACHE_ENV, str(planned["dir"]))
    before = _entries(planned["dir"])
    made = page(*args, params, claims={}, engine=ON)
    for section in ("base", *made.spec.sweeps):
        made.section(section)
    if made.spec.sensitivity:
        made.sensitivity()
    made.learned_policy()
    assert _entries(planned["dir"]) == before


@pytest.mark.parametrize("name", ["sarsa_lambda", "comparison", "explorer", "audit", "classic"])
def test_the_other_pages_compute_nothing_they_did_not_plan(planned, monkeypatch, name) -> None:
    parts = {
        "sarsa_lambda": ("lambda_zero_check",),
        "comparison": ("figures", "table"),
        "classic": ("setting", "curves", "table"),
    }.get(name, ())
    _made(planned, name, monkeypatch, *parts)
