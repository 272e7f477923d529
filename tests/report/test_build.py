"""rl687.report.build: ``rl687 report`` refuses a bad request before any work."""

from __future__ import annotations

import pytest

from rl687.cli.commands import main as cli
from rl687.errors import ConfigError
from rl687.report import build


@pytest.mark.parametrize("workers", [0, -2, 1.5, "2"])
def test_main_refuses_a_bad_workers_naming_it_before_any_work(tmp_path, monkeypatch, workers):
    # no report.yml here: a refusal that named it would have read the plan first
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as err:
        build.main(overrides=[], build=False, cache=True, workers=workers)
    assert str(err.value) == f"--workers must be an integer >= 1; got {workers!r}"
    assert list(tmp_path.iterdir()) == []


def test_rl687_report_says_what_is_wrong_in_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert cli(["report", "--workers", "0"]) == 2
    err = capsys.readouterr().err
    assert err == "rl687 report: error: --workers must be an integer >= 1; got 0\n"
    assert cli(["report", "--workers", "1", "--no-build"]) == 2
    err = capsys.readouterr().err
    assert "report.yml not found in" in err and str(tmp_path.resolve()) in err


def test_a_cache_that_cannot_be_written_is_refused_before_any_notebook(tmp_path, monkeypatch):
    from checks import run_cli

    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    (tmp_path / "notebooks").mkdir()
    import nbformat

    nb = nbformat.v4.new_notebook(
        cells=[nbformat.v4.new_code_cell("x = 1", metadata={"tags": ["parameters"]})]
    )
    nbformat.write(nb, tmp_path / "notebooks" / "page.ipynb")
    (tmp_path / "report.yml").write_text(
        "executions:\n  - name: page\n    notebook: notebooks/page.ipynb\n", encoding="utf-8"
    )
    proc = run_cli(
        "report", "--no-build", cwd=tmp_path, env={"RL687_CACHE_DIR": str(blocker / "cache")}
    )
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("rl687 report: error: the results cache")
    assert "executing" not in proc.stdout and not (tmp_path / "book").exists()
