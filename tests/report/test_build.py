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


def test_a_site_built_from_the_same_inputs_is_current_and_any_change_makes_it_stale(tmp_path):
    import os

    from rl687.report.book import record_inputs, site_is_current

    for name in ("_toc.yml", "_config.yml", "book/intro.md", "book/_generated/page.ipynb"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(name, encoding="utf-8")
    assert not site_is_current(tmp_path)  # never built
    (tmp_path / "_build" / "html").mkdir(parents=True)
    (tmp_path / "_build" / "html" / "index.html").write_text("", encoding="utf-8")
    record_inputs(tmp_path)
    assert site_is_current(tmp_path)
    assert not site_is_current(tmp_path, {"runs": 2})  # another banner: another site
    # the build's own record of its time, and a running execution's notebook, are not read
    (tmp_path / "book" / "_generated" / "report_timing.json").write_text("{}", encoding="utf-8")
    (tmp_path / "book" / "_generated" / ".partial").mkdir()
    (tmp_path / "book" / "_generated" / ".partial" / "x.ipynb").write_text("", encoding="utf-8")
    assert site_is_current(tmp_path)
    page = tmp_path / "book" / "_generated" / "page.ipynb"
    os.utime(page, ns=(page.stat().st_atime_ns, page.stat().st_mtime_ns + 1))
    assert not site_is_current(tmp_path)  # a page written again
    record_inputs(tmp_path)
    (tmp_path / "book" / "new.md").write_text("new", encoding="utf-8")
    assert not site_is_current(tmp_path)  # a new file
