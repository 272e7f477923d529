"""rl687.report.checks: every page's parameters checked, and its memory, before any kernel."""

from __future__ import annotations

import json
from pathlib import Path

import nbformat
import pytest
from checks import ROOT

import rl687
from rl687.report import checks
from rl687.report.pages.page import Page
from rl687.report.plan import apply_overrides, load_report, parse_overrides


def _check(*overrides: str) -> None:
    parsed = parse_overrides(list(overrides))
    executions = apply_overrides(load_report(ROOT), parsed, ROOT)
    checks.check_executions(executions, ROOT, parsed)


def test_the_reports_own_parameters_pass():
    _check()


@pytest.mark.parametrize(
    "override,says",
    [
        ("episodes=99999999999999999999", "<= 9223372036854775807"),
        ("runs=99999999999999999999", "<= 9223372036854775807"),
        ("seed=99999999999999999999", "<= 9223372036854775807"),
        ("episodes=1000000000000", "must be smaller: this request needs about"),
        ("runs=100000000000", "must be smaller: this request needs about"),
        ("lams=[0.5, 2]", "lam must be a number in [0, 1]"),
        ("lams=[0.5, 0.5]", "distinct"),
        ("alpha=-1", "alpha must be a finite number > 0"),
        ("alpha_scaling=1", "must be bool like the default False"),
        ("smooth=99999999999999999999", "smooth must be an integer"),
        ("eval_episodes=99999999999999999999", "eval_episodes must be an integer"),
        ("sensitivity_episodes=99999999999999999999", "sensitivity_episodes must be"),
        ("target=.inf", "target must be a finite number or None"),
        ("last=99999999999999999999", "last must be an integer"),
        ("more_runs=99999999999999999999", "more_runs must be an integer"),
        ("tol=.nan", "tol must be"),
        ("smooth=null", "smooth must be int like the default 10; got None"),
        ("scaling_episodes=1000000000000", "scaling_episodes must be an integer in [1, 10]"),
        ("scaling_episodes=100000", "scaling_episodes must be an integer in [1, 10]"),
        ("repeats=100000", "repeats must be an integer in [2, 20]"),
    ],
)
def test_a_bad_override_is_one_line_naming_its_key(override, says):
    key = override.split("=")[0]
    with pytest.raises(rl687.ConfigError) as err:
        _check(override)
    message = str(err.value)
    assert message.startswith(f"--set {key}") and "\n" not in message, message
    assert says in message


def test_every_page_notebook_opens_a_page_with_its_own_check():
    notebooks = sorted({e.notebook for e in load_report(ROOT)} | set(ROOT.glob("notebooks/*")))
    for path in notebooks:
        opened = checks.page_of(ROOT / path)
        assert opened is not None, f"{path} opens no page"
        page, _, _ = opened
        assert issubclass(page, Page) and page is not Page, path
        assert "check" in vars(page), f"{page.__name__} ({path}) has no check of its own"


def test_a_notebook_that_opens_no_page_has_its_parameters_kinds_checked(tmp_path: Path):
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell("x = 1", metadata={"tags": ["parameters"]}),
        nbformat.v4.new_code_cell("print(x)"),
    ]
    (tmp_path / "notebooks").mkdir()
    nbformat.write(nb, tmp_path / "notebooks" / "loose.ipynb")
    entry = {"name": "loose", "notebook": "notebooks/loose.ipynb"}
    (tmp_path / "report.yml").write_text(json.dumps({"executions": [entry]}), encoding="utf-8")
    assert checks.page_of(tmp_path / "notebooks" / "loose.ipynb") is None
    executions = load_report(tmp_path)
    checks.check_executions(executions, tmp_path)
    with pytest.raises(rl687.ConfigError, match="^--set x must be int like the default 1"):
        parsed = parse_overrides(["x=[1]"])
        checks.check_executions(apply_overrides(executions, parsed, tmp_path), tmp_path, parsed)


def test_a_page_opened_with_an_imported_name_is_checked_with_it():
    from rl687.report.pages.algorithm import AlgorithmPage

    toy = ROOT / "tests" / "report" / "toy_algorithm" / "toy.ipynb"
    import sys

    sys.path.insert(0, str(toy.parent.parent))
    try:
        page, args, kwargs = checks.page_of(toy)
    finally:
        sys.path.remove(str(toy.parent.parent))
        from rl687.learning import algorithms as registry

        registry.ALGORITHMS.pop("toy-sarsa", None)
        for name in [n for n in sys.modules if n.split(".")[0] == "toy_algorithm"]:
            del sys.modules[name]
    assert page is AlgorithmPage and args == ("toy-sarsa",) and kwargs == {"claims": {}}


@pytest.mark.notebook
def test_papermill_refuses_a_page_parameter_out_of_range_with_the_report_checks_line(tmp_path):
    import os
    import subprocess
    import sys

    with pytest.raises(rl687.ConfigError) as err:
        _check("scaling_episodes=100000")
    line = str(err.value).removeprefix("--set scaling_episodes: ")
    papermill = os.path.join(os.path.dirname(sys.executable), "papermill")
    proc = subprocess.run(
        [papermill, "notebooks/performance.ipynb", str(tmp_path / "out.ipynb")]
        + ["-p", "scaling_episodes", "100000"],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode != 0
    assert f"ConfigError: {line}\n" in proc.stdout + proc.stderr
