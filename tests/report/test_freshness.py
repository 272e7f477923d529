"""rl687.report.freshness: a page is stale when an input it reads changed, and only then.

Each test copies the package, the notebooks and report.yml into a scratch root,
writes every execution's output as a successful execution would (a notebook with
its fingerprint in its metadata), edits one input and asks the report's own
freshness function which executions are stale. No notebook runs.
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import nbformat
import pytest
import yaml
from checks import ROOT

from rl687.report.freshness import (
    fingerprint,
    is_fresh,
    record_fingerprint,
    report_code,
    stale_reasons,
)
from rl687.report.plan import (
    apply_overrides,
    failed_path,
    load_report,
    notebook_parameters,
    parse_overrides,
)


@pytest.fixture
def scratch(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A copy of what the executions read, each execution's output written and fresh."""
    monkeypatch.delenv("RL687_GENERATED_DIR", raising=False)
    ignore = shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc")
    shutil.copytree(ROOT / "rl687", tmp_path / "rl687", ignore=ignore)
    shutil.copytree(ROOT / "notebooks", tmp_path / "notebooks", ignore=ignore)
    shutil.copyfile(ROOT / "report.yml", tmp_path / "report.yml")
    for e in load_report(tmp_path):
        out = e.output(tmp_path)
        out.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(nbformat.v4.new_notebook(), out)
        record_fingerprint(out, fingerprint(e, tmp_path))
    return tmp_path


def stale(root: Path, overrides: list[str] = ()) -> set[str]:
    executions = apply_overrides(load_report(root), parse_overrides(list(overrides)), root)
    return {e.name for e in executions if not is_fresh(e, root)}


def _names_of(notebook: str) -> set[str]:
    return {e.name for e in load_report(ROOT) if e.notebook.as_posix() == notebook}


def test_a_recorded_execution_is_fresh(scratch: Path) -> None:
    assert stale(scratch) == set()


def test_a_comment_in_the_command_line_re_executes_no_notebook(scratch: Path) -> None:
    commands = scratch / "rl687" / "cli" / "commands.py"
    assert commands.is_file()
    with commands.open("a", encoding="utf-8") as f:
        f.write("\n# a comment\n")
    assert stale(scratch) == set()


def test_newer_files_alone_re_execute_no_notebook(scratch: Path) -> None:
    later = time.time() + 3600
    for path in scratch.rglob("*"):
        if path.is_file() and "_generated" not in path.parts:
            os.utime(path, (later, later))
    assert stale(scratch) == set()


def test_an_edited_claim_re_executes_the_pages_that_read_the_claims_alone(scratch: Path) -> None:
    reads = {r for e in load_report(scratch) for r in e.reads}
    claims = scratch / next(r for r in sorted(reads) if Path(r).name == "claims.yml")
    data = yaml.safe_load(claims.read_text(encoding="utf-8"))
    data["claims"][0]["says"] += ", edited"
    claims.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")
    # the audit judges the claims; the explorer shows the audit's runs of the settings they name
    assert stale(scratch) == {"audit", "explorer"}
    (audit,) = [e for e in load_report(scratch) if e.name == "audit"]
    assert stale_reasons(audit, scratch) == [
        f"data file {claims.relative_to(scratch).as_posix()} changed"
    ]


def test_an_edited_notebook_re_executes_its_own_executions_only(scratch: Path) -> None:
    path = scratch / "notebooks" / "sarsa.ipynb"
    nb = nbformat.read(path, as_version=4)
    nb.cells.append(nbformat.v4.new_markdown_cell("One more sentence."))
    nbformat.write(nb, path)
    expected = _names_of("notebooks/sarsa.ipynb")
    assert len(expected) == 3
    assert stale(scratch) == expected


def test_edited_report_code_re_executes_the_pages_that_import_it(scratch: Path) -> None:
    with (scratch / "rl687" / "report" / "pages" / "gridworld.py").open("a") as f:
        f.write("\n# a comment\n")
    assert stale(scratch) == _names_of("notebooks/gridworld_dp.ipynb")
    with (scratch / "rl687" / "report" / "tables.py").open("a") as f:
        f.write("\n# a comment\n")
    assert _names_of("notebooks/sarsa.ipynb") <= stale(scratch)
    assert "audit" not in stale(scratch)  # the audit shows no table of rl687.report.tables


def test_an_override_re_executes_the_executions_it_changes(scratch: Path) -> None:
    with_more_runs = _names_of("notebooks/audit.ipynb") | _names_of("notebooks/explorer.ipynb")
    assert stale(scratch, ["more_runs=10"]) == with_more_runs
    assert stale(scratch, ["more_runs=30"]) == set()  # report.yml's own value
    with_gamma = {
        e.name for e in load_report(scratch) if "gamma" in notebook_parameters(scratch / e.notebook)
    }
    assert "gridworld_dp" in with_gamma and "audit" not in with_gamma
    assert stale(scratch, ["gamma=0.8"]) == with_gamma


def test_a_kept_failure_makes_its_page_stale(scratch: Path) -> None:
    (audit,) = [e for e in load_report(scratch) if e.name == "audit"]
    kept = failed_path(audit.output(scratch))
    kept.parent.mkdir(parents=True, exist_ok=True)
    kept.write_text("{}", encoding="utf-8")
    assert stale(scratch) == {"audit"}


def test_an_output_without_a_record_is_stale(scratch: Path) -> None:
    (page,) = [e for e in load_report(scratch) if e.name == "gridworld_dp"]
    nbformat.write(nbformat.v4.new_notebook(), page.output(scratch))
    assert stale_reasons(page, scratch) == ["no record of its inputs"]


def test_report_code_follows_imports_outside_the_result_code() -> None:
    package = ROOT / "rl687"
    files = {
        f.relative_to(ROOT).as_posix() for f in report_code(ROOT / "notebooks/audit.ipynb", package)
    }
    assert {"rl687/report/pages/audit.py", "rl687/study/judging.py", "rl687/errors.py"} <= files
    assert "rl687/__init__.py" in files  # every import of the package runs it
    assert not any(
        f.startswith(("rl687/learning/", "rl687/envs/", "rl687/numerics/")) for f in files
    )
    assert not any(f.startswith("rl687/cli/commands") for f in files)
    performance = report_code(ROOT / "notebooks/performance.ipynb", package)
    assert package / "bench" / "workloads.py" in performance


def test_a_missing_or_damaged_figure_csv_makes_its_page_stale(scratch: Path) -> None:
    from rl687.report.freshness import set_written

    (page, *_) = load_report(scratch)
    out = page.output(scratch)
    data = out.parent / "data" / "fig-x.csv"
    data.parent.mkdir(exist_ok=True)
    data.write_text("setting,episode,mean\na,0,1.5\na,1,2.5\n", encoding="utf-8")
    nb = nbformat.read(out, as_version=4)
    link = "{download}`Its data as CSV <data/fig-x.csv>`"
    nb.cells.append(
        nbformat.v4.new_code_cell(
            outputs=[nbformat.v4.new_output("display_data", {"text/markdown": link})]
        )
    )
    set_written(nb, out.parent)
    assert nb.metadata["rl687"]["written"].keys() == {"data/fig-x.csv"}
    nbformat.write(nb, out)
    assert stale_reasons(page, scratch) == []
    os.truncate(data, 20)  # cut short, as a full disk or a killed copy leaves it
    assert stale_reasons(page, scratch) == ["its data file data/fig-x.csv is not as it wrote it"]
    data.unlink()
    assert stale_reasons(page, scratch) == ["its data file data/fig-x.csv is gone"]
