"""The report's notebooks: stored clean, validated parameters, and outputs that reproduce.

The reproduction test re-executes every executed notebook of ``book/_generated/``
with nbval against a new results cache (``RL687_CACHE_DIR`` in a temporary
directory), which the report's planned runs fill first from nothing, in one batch,
so every number is computed again, and fails if the text of any cell's output
differs from the stored one (strict mode, not ``--nbval-lax``). The notebooks of
one test session share that new cache, so a run that two pages show is recomputed
once, not once per page.
The notebooks are first brought up to date with ``rl687 report --no-build``, which
executes only those whose output is missing or stale.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
import yaml
from checks import ROOT

from rl687.errors import ConfigError
from rl687.report.pages.common import engine_options
from rl687.report.plan import (
    apply_overrides,
    load_report,
    notebook_parameters,
    parse_overrides,
)

pytestmark = pytest.mark.notebook

BIN = Path(sys.executable).parent
GENERATED = ROOT / "book" / "_generated"
SANITIZE = ROOT / "nbval.cfg"
# A full-size cell runs many learning runs; nbval's default limit is 2000 s a cell.
CELL_TIMEOUT = 6 * 3600


def _report_names() -> list[str]:
    data = yaml.safe_load((ROOT / "report.yml").read_text(encoding="utf-8"))
    return [entry["name"] for entry in data["executions"]]


def _source_notebooks() -> list[Path]:
    return sorted((ROOT / "notebooks").glob("*.ipynb"))


# -- the source notebooks -------------------------------------------------------------------


@pytest.mark.parametrize("path", _source_notebooks(), ids=lambda p: p.name)
def test_source_notebook_is_clean(path: Path) -> None:
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    assert nb.metadata["kernelspec"]["name"] == "python3"
    tagged = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1, "exactly one cell must be tagged 'parameters'"
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [], f"stored with outputs: {cell.source[:60]!r}"
            assert cell.execution_count is None
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code[0] is tagged[0], "the parameters cell must be the first code cell"
    assert notebook_parameters(path), "the parameters cell defines no parameter"


def test_report_yml_is_valid_and_names_the_toc_pages() -> None:
    executions = load_report(ROOT)
    names = [e.name for e in executions]
    assert names == _report_names()
    for e in executions:
        assert (ROOT / e.notebook).is_file()
    expected = {
        "gridworld_dp",
        "sarsa_cartpole",
        "sarsa_acrobot",
        "sarsa_gridworld",
        "ac_cartpole",
        "ac_acrobot",
        "ac_gridworld",
        "comparison",
        "classic",
    }
    assert expected <= set(names)


# -- the report command ---------------------------------------------------------------------


def test_override_applies_only_where_the_parameter_exists() -> None:
    executions = load_report(ROOT)
    changed = apply_overrides(executions, parse_overrides(["runs=2", "alphas=[0.1]"]), ROOT)
    by_name = {e.name: e for e in changed}
    for e in changed:
        has_runs = "runs" in notebook_parameters(ROOT / e.notebook)
        assert (e.parameters.get("runs") == 2) == has_runs, e.name
    assert "runs" not in by_name["gridworld_dp"].parameters
    assert by_name["sarsa_cartpole"].parameters["alphas"] == [0.1]
    assert "alphas" not in by_name["ac_cartpole"].parameters


def test_unknown_override_is_an_error_naming_it() -> None:
    executions = load_report(ROOT)
    with pytest.raises(ConfigError, match="no_such_knob") as err:
        apply_overrides(executions, parse_overrides(["no_such_knob=1"]), ROOT)
    assert "alpha" in str(err.value) and "episodes" in str(err.value)
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        parse_overrides(["episodes"])


def test_report_command_refuses_an_unknown_override() -> None:
    result = subprocess.run(
        [str(BIN / "rl687"), "report", "--no-build", "--set", "no_such_knob=1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2
    assert "no_such_knob" in result.stderr


def test_bad_report_entry_is_a_clear_error(tmp_path: Path) -> None:
    (tmp_path / "notebooks").mkdir()
    for p in _source_notebooks():
        (tmp_path / "notebooks" / p.name).write_bytes(p.read_bytes())
    cases = {
        "executions: [{name: x, notebook: notebooks/missing.ipynb}]": "does not exist",
        "executions: [{name: X-1, notebook: notebooks/sarsa.ipynb}]": "name must be",
        "executions: [{name: x, notebook: notebooks/sarsa.ipynb, parameters: {alfa: 1}}]": "alfa",
        "executions: [{name: x, notebook: notebooks/sarsa.ipynb, colour: red}]": "colour",
        "executions: [{name: x, notebook: notebooks/sarsa.ipynb, after: [y]}]": "unknown",
        "executions: [{name: x, notebook: notebooks/sarsa.ipynb, reads: [no.yml]}]": "no file",
        "executions: [{name: x, notebook: notebooks/sarsa.ipynb, reads: no.yml}]": "reads must be",
        "runs: 5": "executions",
    }
    for text, message in cases.items():
        (tmp_path / "report.yml").write_text(text, encoding="utf-8")
        with pytest.raises(ConfigError, match=message):
            load_report(tmp_path)


def test_engine_options_follow_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("RL687_NO_CACHE", raising=False)
    monkeypatch.delenv("RL687_WORKERS", raising=False)
    assert engine_options() == {"cache": True, "workers": None}
    monkeypatch.setenv("RL687_NO_CACHE", "1")
    monkeypatch.setenv("RL687_WORKERS", "3")
    assert engine_options() == {"cache": False, "workers": 3}
    monkeypatch.setenv("RL687_WORKERS", "zero")
    with pytest.raises(ConfigError, match="RL687_WORKERS"):
        engine_options()


# -- a bad parameter stops a notebook with the library's message ------------------------------

BAD_PARAMETERS = [
    ("sarsa.ipynb", {"alpha": -1}, "alpha must be"),
    ("sarsa.ipynb", {"orders": [1, -2]}, "order must be"),
    ("sarsa.ipynb", {"curves": ["rewards"]}, "curves must be"),
    ("actor_critic.ipynb", {"alpha_w": 0}, "alpha_w must be"),
    ("gridworld_dp.ipynb", {"gamma": 1.0}, "gamma must be"),
    ("comparison.ipynb", {"runs": 0}, "runs must be"),
    ("classic.ipynb", {"algo": "actor-critic"}, "algo must be one of"),
]


@pytest.mark.parametrize(
    ("notebook", "parameters", "message"),
    BAD_PARAMETERS,
    ids=[f"{n}-{next(iter(p))}" for n, p, _ in BAD_PARAMETERS],
)
def test_bad_parameter_stops_the_notebook(
    tmp_path: Path, notebook: str, parameters: dict, message: str
) -> None:
    import papermill
    from papermill.exceptions import PapermillExecutionError

    with pytest.raises(PapermillExecutionError) as err:
        papermill.execute_notebook(
            str(ROOT / "notebooks" / notebook),
            str(tmp_path / notebook),
            parameters=parameters,
            kernel_name="python3",
            cwd=str(ROOT),
            progress_bar=False,
        )
    assert err.value.ename == "ConfigError"
    assert message in err.value.evalue


# -- every executed notebook reproduces --------------------------------------------------------


@pytest.fixture(scope="session")
def executed_notebooks() -> Path:
    """``book/_generated/`` with every notebook of report.yml executed and up to date."""
    result = subprocess.run(
        [str(BIN / "rl687"), "report", "--no-build"],
        cwd=ROOT,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        check=False,
    )
    if result.returncode != 0:
        pytest.fail(
            f"`rl687 report --no-build` failed ({result.returncode}):\n{result.stdout[-20000:]}",
            pytrace=False,
        )
    return GENERATED


@pytest.fixture(scope="session")
def fresh_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A new results cache for the re-executions, filled from nothing by the report's plan.

    Every run the report's pages read (`rl687.report.runs.planned`) is computed into an
    empty cache in one batch, on every worker, as ``rl687 report`` computes them; the
    notebooks then re-execute from it, so each number is computed again from nothing,
    once, whichever page shows it.
    """
    from rl687.report import checks, runs
    from rl687.running.cache import CACHE_ENV
    from rl687.running.compute import default_workers

    directory = tmp_path_factory.mktemp("rl687-cache")
    executions = load_report(ROOT)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(CACHE_ENV, str(directory))
        checked = checks.check_executions(executions, ROOT)
        done = runs.compute_planned(runs.planned(executions, checked), ROOT, default_workers())
    assert done["cached"] == 0, "the cache was not empty"
    return directory


@pytest.mark.parametrize("name", _report_names())
def test_executed_notebook_reproduces(
    executed_notebooks: Path, fresh_cache: Path, name: str
) -> None:
    path = executed_notebooks / f"{name}.ipynb"
    assert path.is_file(), f"{path} was not executed"
    env = {k: v for k, v in os.environ.items() if k != "RL687_NO_CACHE"}
    env["RL687_CACHE_DIR"] = str(fresh_cache)
    env["RL687_BOOK"] = "1"  # as `rl687 report` runs them: figures glued for the book
    command = [
        sys.executable,
        "-m",
        "pytest",
        "--nbval",
        str(path),
        "--nbval-sanitize-with",
        str(SANITIZE),
        "--nbval-current-env",
        "--nbval-cell-timeout",
        str(CELL_TIMEOUT),
        "-p",
        "no:cacheprovider",
        "-q",
        "--color=no",
    ]
    result = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, check=False)
    assert result.returncode == 0, (
        f"re-executing {path.name} from an empty cache changed its outputs:\n"
        f"{result.stdout[-20000:]}\n{result.stderr[-5000:]}"
    )


def test_a_bad_override_stops_before_any_notebook_runs(executed_notebooks: Path) -> None:
    import time

    before = {p: p.stat().st_mtime_ns for p in GENERATED.glob("*.ipynb")}
    assert before, "expected executed notebooks"
    for value in ("runs=abc", "runs=0", "episodes=-5", "more_runs=1"):
        start = time.perf_counter()
        result = subprocess.run(
            [str(BIN / "rl687"), "report", "--set", value],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=False,
        )
        seconds = time.perf_counter() - start
        key = value.split("=")[0]
        assert result.returncode == 2, result.stderr
        assert f"--set {key}" in result.stderr and len(result.stderr.strip().splitlines()) == 1
        assert "Traceback" not in result.stderr
        assert seconds < 20, f"{value} took {seconds:.0f} s to be refused"
    after = {p: p.stat().st_mtime_ns for p in GENERATED.glob("*.ipynb")}
    assert after == before, "a refused override touched the generated notebooks"


def test_a_failed_execution_keeps_the_good_notebook(tmp_path: Path) -> None:
    from rl687.report.execution import execute_one
    from rl687.report.plan import failed_path

    good = tmp_path / "page.ipynb"
    good.write_text("good", encoding="utf-8")
    name, ok, _, message = execute_one(
        "page",
        str(ROOT / "notebooks" / "gridworld_dp.ipynb"),
        str(good),
        {"gamma": 1.0},  # refused by the notebook itself
        {},
        str(ROOT),
    )
    assert not ok and "gamma" in message
    assert good.read_text(encoding="utf-8") == "good"
    assert failed_path(good).is_file()


def test_an_execution_keeps_the_cells_warnings_and_not_the_kernels_log(
    tmp_path: Path, capfd
) -> None:
    import nbformat

    from rl687.report.execution import execute_one

    notebook = tmp_path / "warns.ipynb"
    cell = "import warnings\nwarnings.warn('a warning of the cell')\nprint('done')"
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(cell)]), notebook)
    out = tmp_path / "out.ipynb"
    name, ok, _, message = execute_one("warns", str(notebook), str(out), {}, {}, str(tmp_path))
    assert ok, message
    outputs = "".join(o.get("text", "") for o in nbformat.read(out, as_version=4).cells[0].outputs)
    assert "a warning of the cell" in outputs and "done" in outputs
    assert "IPKernelApp" not in capfd.readouterr().err  # ipykernel's notice at every start
