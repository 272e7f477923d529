"""A fourth algorithm with a report page, added through the registry and its own folder alone.

``tests/report/toy_algorithm/`` is n-step SARSA under a new name: its configuration,
reference loop and lanes are SARSA's, its page's `PageSpec` its own. Its page
notebook runs as the report runs every page, from an execution entry of a
``report.yml`` in a scratch copy: nothing of the package is told of it.
"""

from __future__ import annotations

import importlib
import json
import os
import shutil
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import nbformat  # noqa: E402
import pytest  # noqa: E402
from checks import ROOT  # noqa: E402

from rl687.learning import algorithms as registry  # noqa: E402
from rl687.report import checks, execution, plan  # noqa: E402
from rl687.report.pages.algorithm import AlgorithmPage  # noqa: E402

pytestmark = pytest.mark.notebook

HERE = Path(__file__).resolve().parent
OFF = {"cache": False, "workers": 1}


@pytest.fixture(scope="module", autouse=True)
def toy():
    """The toy, registered for the tests of this module alone (the others see the package's)."""
    module = importlib.import_module("toy_algorithm")  # importing it registers it
    yield module
    registry.ALGORITHMS.pop(module.NAME, None)
    for name in [n for n in sys.modules if n.split(".")[0] == "toy_algorithm"]:
        del sys.modules[name]


def _defaults() -> dict:
    return plan.notebook_parameters(HERE / "toy_algorithm" / "toy.ipynb")


def test_the_toy_is_registered_with_its_page(toy) -> None:
    entry = registry.get(toy.NAME)
    assert entry.title == "toy SARSA" and entry.slug == "toy-sarsa"
    assert list(entry.page_spec.parameters) == list(_defaults())
    config = registry.make_config(toy.NAME, episodes=2)
    assert config.algo == "toy-sarsa" and type(config).__name__ == "ToySarsaConfig"
    page = AlgorithmPage(toy.NAME, _defaults(), claims={}, engine=OFF)
    assert page.title == "toy SARSA on CartPole-v1" and page.slug == "toy-sarsa-cartpole"
    assert [c.alpha for c in page.configs()] == [0.001, 0.001, 0.01]
    with pytest.raises(ValueError, match="section must be base or one of alpha"):
        page.section("n")
    with pytest.raises(ValueError, match="no parameter study"):
        page.sensitivity()


def _scratch(tmp_path: Path, parameters: dict) -> Path:
    (tmp_path / "notebooks").mkdir()
    shutil.copy(HERE / "toy_algorithm" / "toy.ipynb", tmp_path / "notebooks" / "toy.ipynb")
    entry = {"name": "toy_cartpole", "notebook": "notebooks/toy.ipynb", "parameters": parameters}
    (tmp_path / "report.yml").write_text(json.dumps({"executions": [entry]}), encoding="utf-8")
    return tmp_path


def _run(root: Path, monkeypatch, check: bool = True) -> list:
    # the kernel finds the toy's folder as the report's kernels find the package
    path = os.pathsep.join([str(HERE), str(ROOT), os.environ.get("PYTHONPATH", "")])
    monkeypatch.setenv("PYTHONPATH", path)
    monkeypatch.setenv("RL687_CACHE_DIR", str(root / ".cache"))
    executions = plan.load_report(root)
    if check:
        checks.check_executions(executions, root)
    return execution.execute(executions, root, workers=1, cache=False, force=True)


def _text(nb) -> str:
    return json.dumps([c.get("outputs", []) for c in nb.cells if c.cell_type == "code"])


def test_the_toys_page_notebook_runs_from_its_execution_entry(tmp_path, monkeypatch) -> None:
    root = _scratch(tmp_path, {"alphas": [0.01], "episodes": 3})
    assert _run(root, monkeypatch) == []
    nb = nbformat.read(root / "book" / "_generated" / "toy_cartpole.ipynb", as_version=4)
    text = _text(nb)
    for label in ("fig-toy-sarsa-cartpole-base-reward", "fig-toy-sarsa-cartpole-alpha-reward"):
        assert f":name: {label}" in text
    assert "The toy's final greedy policy of each run, on 1 test episodes" in text
    assert "toy SARSA on CartPole-v1" in text
    # one parameters cell on the page, holding the values the execution gave
    shown = [c for c in nb.cells if "remove-cell" not in c.metadata.get("tags", [])]
    params = [c for c in shown if "parameters" in c.metadata.get("tags", [])]
    assert len(params) == 1 and not any(
        "injected-parameters" in c.metadata.get("tags", []) for c in shown
    )
    assert "alphas = [0.01]  # step-size sweep ([] skips it)" in params[0].source
    assert "episodes = 3  # episodes per run" in params[0].source


def test_a_bad_parameter_fails_in_the_cell_right_after_the_parameters(
    tmp_path, monkeypatch
) -> None:
    root = _scratch(tmp_path, {"curves": ["regret"]})
    # rl687 report refuses it before any kernel starts, through the page's own check
    with pytest.raises(ValueError, match="toy_cartpole: curves must be a non-empty list"):
        _run(root, monkeypatch)
    # and the notebook, run all the same, stops in the cell that opens the page
    failures = _run(root, monkeypatch, check=False)
    assert [name for name, _ in failures] == ["toy_cartpole"]
    assert "curves must be a non-empty list" in failures[0][1]
    out = plan.failed_path(root / "book" / "_generated" / "toy_cartpole.ipynb")
    code = [c for c in nbformat.read(out, as_version=4).cells if c.cell_type == "code"]
    errors = [
        i for i, c in enumerate(code) if any(o.output_type == "error" for o in c.get("outputs", []))
    ]
    tags = [c.metadata.get("tags", []) for c in code]
    # the parameters, papermill's injected values, then the page: it fails there
    assert "parameters" in tags[0] and "injected-parameters" in tags[1] and errors == [2]
