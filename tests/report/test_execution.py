"""rl687.report.execution and rl687.report.build: what ``rl687 report`` executes and says.

A scratch repository with one small notebook (no experiment) is executed by the
report's own command function, as ``rl687 report --no-build`` would: it records
its inputs, executes nothing the second time, executes again when a data file it
reads changes, names a failed execution kept in ``.failed/``, and removes it once
the page executes successfully.
"""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import nbformat
import pytest

from rl687.report import build, execution
from rl687.report.execution import failures_notice, kept_failures
from rl687.report.freshness import METADATA_KEY, fingerprint
from rl687.report.plan import failed_path, load_report

pytestmark = pytest.mark.notebook

NOTEBOOK = [
    ("fail = False  # raise, to make a failed execution", ["parameters"]),
    (
        "from pathlib import Path\n"
        "if fail:\n"
        "    raise RuntimeError('this page fails')\n"
        "print(Path('data.yml').read_text())",
        [],
    ),
]

REPORT = """
executions:
  - name: page
    notebook: notebooks/page.ipynb
    reads: [data.yml]
"""


@pytest.fixture
def repo(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.delenv("RL687_GENERATED_DIR", raising=False)
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path / "cache"))
    (tmp_path / "notebooks").mkdir()
    cells = [nbformat.v4.new_code_cell(src, metadata={"tags": tags}) for src, tags in NOTEBOOK]
    nb = nbformat.v4.new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, tmp_path / "notebooks" / "page.ipynb")
    (tmp_path / "data.yml").write_text("first: 1\n", encoding="utf-8")
    (tmp_path / "report.yml").write_text(REPORT, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def report(capsys: pytest.CaptureFixture[str], *overrides: str) -> tuple[int, str]:
    """``rl687 report --no-build`` in the current directory: its status and its output."""
    status = build.main(overrides=list(overrides), build=False, cache=True, workers=1)
    out = capsys.readouterr()
    return status, out.out + out.err


def test_an_execution_records_its_inputs_and_runs_again_only_when_one_changed(
    repo: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status, said = report(capsys)
    assert status == 0, said
    assert "page: executing notebooks/page.ipynb (not executed yet)" in said
    (page,) = load_report(repo)
    recorded = nbformat.read(page.output(repo), as_version=4).metadata[METADATA_KEY]
    assert recorded["fingerprint"] == fingerprint(page, repo)
    assert recorded["fingerprint"]["data"].keys() == {"data.yml"}

    status, said = report(capsys)
    assert status == 0 and "page: up to date" in said and "executing" not in said

    (repo / "data.yml").write_text("first: 2\n", encoding="utf-8")
    status, said = report(capsys)
    assert status == 0 and "(data file data.yml changed)" in said
    shown = nbformat.read(page.output(repo), as_version=4).cells[1].outputs[0]["text"]
    assert shown.strip() == "first: 2"


def test_a_build_records_its_time_by_phase_and_a_build_with_nothing_to_do_keeps_it(
    repo: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import json

    status, said = report(capsys)
    assert status == 0, said
    timing = repo / "book" / "_generated" / "report_timing.json"
    record = json.loads(timing.read_text())
    phases = record["phase seconds"]
    assert set(phases) == {"plan", "runs", "notebooks", "book"}
    assert phases["notebooks"] > 0 and phases["book"] == 0  # --no-build: no book
    # the executions' time is the runs' and the notebooks', to the records' rounding
    assert abs(phases["runs"] + phases["notebooks"] - record["total seconds"]) <= 0.1
    # nothing stale: nothing run, and the record of the build that ran is kept
    status, said = report(capsys)
    assert status == 0 and "executing" not in said
    assert json.loads(timing.read_text()) == record


def test_a_failed_execution_is_named_and_removed_when_its_page_next_succeeds(
    repo: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert report(capsys)[0] == 0
    (page,) = load_report(repo)
    good = page.output(repo).read_bytes()

    status, said = report(capsys, "fail=true")
    assert status == 1
    assert "RuntimeError: this page fails" in said
    notice = (
        "1 failed execution kept in book/_generated/.failed/: page — rl687 report re-executes it"
    )
    assert notice in said
    assert kept_failures(repo) == ["page"] and failures_notice(repo) == notice
    assert failed_path(page.output(repo)).is_file()
    assert page.output(repo).read_bytes() == good, "the failure replaced the good notebook"

    # the good notebook's inputs did not change, but the page is executed again
    status, said = report(capsys)
    assert (
        status == 0 and "page: executing notebooks/page.ipynb (its last execution failed)" in said
    )
    assert kept_failures(repo) == [] and failures_notice(repo) is None
    assert "failed execution" not in said


SLOW = [
    ("tag = 1\nsleep = 0.0\npidfile = ''", ["parameters"]),
    (
        "import os, time\n"
        "if pidfile:\n"
        "    open(pidfile, 'w').write(str(os.getpid()))\n"
        "time.sleep(sleep)\n"
        "print('tag', tag)",
        [],
    ),
]


def _two_pages(root: Path, tag: int, sleep: float, pidfile: str = "") -> None:
    cells = [nbformat.v4.new_code_cell(src, metadata={"tags": tags}) for src, tags in SLOW]
    nb = nbformat.v4.new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    (root / "notebooks").mkdir(exist_ok=True)
    nbformat.write(nb, root / "notebooks" / "slow.ipynb")
    (root / "report.yml").write_text(
        "executions:\n"
        f"  - name: quick\n    notebook: notebooks/slow.ipynb\n    parameters: {{tag: {tag}}}\n"
        f"  - name: slow\n    notebook: notebooks/slow.ipynb\n"
        f"    parameters: {{tag: {tag}, sleep: {sleep}, pidfile: '{pidfile}'}}\n",
        encoding="utf-8",
    )


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_an_interrupted_report_stops_its_kernels_at_once_and_replaces_no_page_after(
    tmp_path: Path, signum: int
) -> None:
    import os
    import subprocess
    import sys
    import time

    import psutil

    env = dict(os.environ, RL687_CACHE_DIR=str(tmp_path / "cache"))
    env.pop("RL687_GENERATED_DIR", None)
    command = [sys.executable, "-m", "rl687", "report", "--no-build", "--workers", "2"]
    _two_pages(tmp_path, tag=1, sleep=0)
    before = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True)
    assert before.returncode == 0, before.stderr
    generated = tmp_path / "book" / "_generated"
    old = {p.name: p.read_bytes() for p in generated.glob("*.ipynb")}
    assert set(old) == {"quick.ipynb", "slow.ipynb"}

    pidfile = tmp_path / "kernel.pid"
    _two_pages(tmp_path, tag=2, sleep=120, pidfile=str(pidfile))
    # as from a terminal: a command started in the background of a shell script inherits
    # SIGINT ignored, and Python then keeps it ignored
    report = subprocess.Popen(
        command,
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 120
    while not pidfile.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(0.5)
    kernel = int(pidfile.read_text())
    report.send_signal(signum)
    sent = time.monotonic()
    try:
        out, err = report.communicate(timeout=20)
    finally:
        report.kill()
    stopped = time.monotonic() - sent
    assert report.returncode == 130, err
    assert stopped < 5, f"the report took {stopped:.1f} s to stop"
    assert not psutil.pid_exists(kernel) or psutil.Process(kernel).status() == "zombie"
    assert "Traceback" not in err and err.endswith("\n"), err
    # the slow page is as it was; the quick one as it was, or complete of this command
    assert (generated / "slow.ipynb").read_bytes() == old["slow.ipynb"]
    quick = (generated / "quick.ipynb").read_bytes()
    if quick != old["quick.ipynb"]:
        assert "tag 2" in nbformat.reads(quick.decode(), as_version=4).cells[-1].outputs[0]["text"]
    assert not list((generated / ".partial").glob("*.ipynb"))
    time.sleep(3)  # nothing left running replaces a page later
    assert (generated / "slow.ipynb").read_bytes() == old["slow.ipynb"]


def test_a_notebook_is_told_its_folder_and_the_environment_is_put_back(monkeypatch, tmp_path):
    import os

    monkeypatch.delenv(execution.GENERATED_ENV, raising=False)
    seen = []

    def fake(*args):
        seen.append(os.environ[execution.GENERATED_ENV])
        return "x", True, 0.0, ""

    monkeypatch.setattr(execution, "_execute", fake)
    out = tmp_path / "gen" / "x.ipynb"
    assert execution.execute_one("x", "x.ipynb", str(out), {}, {}, str(tmp_path))[1]
    assert seen == [str(out.parent)]
    # a worker runs one execution after another: none may write into the one before's folder
    assert execution.GENERATED_ENV not in os.environ


#: Every Python process started with this folder on its path (a kernel too) finds its
#: cache's disk full: an entry's file is made, its data cannot be written.
FULL_DISK = """
import errno, os, tempfile

_mkstemp = tempfile.mkstemp


def mkstemp(suffix=None, prefix=None, dir=None, text=False):
    full = os.environ.get("FULL_DISK_DIR")
    if full and dir is not None and str(dir).startswith(full) and prefix not in (None, "tmp"):
        raise OSError(errno.ENOSPC, "No space left on device")
    return _mkstemp(suffix, prefix, dir, text)


tempfile.mkstemp = mkstemp
"""

RUNS = [
    ("runs = 2", ["parameters"]),
    (
        "import warnings\n"
        "warnings.simplefilter('always')\n"
        "import rl687\n"
        "df = rl687.run('sarsa', 'rl687/GridWorld687-v0', episodes=2, runs=runs, seed=0,"
        " workers=1)\n"
        "print(len(df), 'episodes')",
        [],
    ),
]


def test_a_full_cache_disk_is_one_line_of_the_command_and_no_page_output(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    hooks = tmp_path / "hooks"
    hooks.mkdir()
    (hooks / "sitecustomize.py").write_text(FULL_DISK, encoding="utf-8")
    cache = tmp_path / "cache"
    monkeypatch.setenv("FULL_DISK_DIR", str(cache))
    monkeypatch.setenv(
        "PYTHONPATH", os.pathsep.join(filter(None, [str(hooks), os.environ.get("PYTHONPATH")]))
    )
    monkeypatch.setenv("RL687_CACHE_DIR", str(cache))
    monkeypatch.delenv("RL687_GENERATED_DIR", raising=False)
    (tmp_path / "notebooks").mkdir()
    cells = [nbformat.v4.new_code_cell(src, metadata={"tags": tags}) for src, tags in RUNS]
    nb = nbformat.v4.new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, tmp_path / "notebooks" / "runs.ipynb")
    (tmp_path / "report.yml").write_text(
        "executions:\n"
        "  - name: two\n    notebook: notebooks/runs.ipynb\n"
        "  - name: three\n    notebook: notebooks/runs.ipynb\n    parameters: {runs: 3}\n",
        encoding="utf-8",
    )
    monkeypatch.chdir(tmp_path)
    status = build.main(overrides=[], build=False, cache=True, workers=1)
    out = capsys.readouterr()
    assert status == 0, out.out + out.err
    said = [line for line in (out.out + out.err).splitlines() if "cache" in line]
    assert said == [
        f"rl687 report: warning: 5 runs could not be cached: no space left on device at "
        f"'{cache}'; the pages are complete, the next build computes them again"
    ], out.out + out.err
    for name in ("two", "three"):
        executed = nbformat.read(tmp_path / "book" / "_generated" / f"{name}.ipynb", as_version=4)
        outputs = json.dumps([c.get("outputs", []) for c in executed.cells])
        assert "episodes" in outputs
        assert "cache" not in outputs.lower() and "warning" not in outputs.lower(), outputs
    assert not list(cache.glob("*.npz"))


CSV_PAGE = [
    ("rows = 3", ["parameters"]),
    (
        "import os\n"
        "from pathlib import Path\n"
        "from IPython.display import Markdown, display\n"
        "data = Path(os.environ['RL687_GENERATED_DIR']) / 'data'\n"
        "data.mkdir(exist_ok=True)\n"
        "(data / 'fig-page.csv').write_text(''.join(f'{k},{k * k}\\n' for k in range(rows)))\n"
        "display(Markdown('{download}`Its data as CSV <data/fig-page.csv>`'))",
        [],
    ),
]


def test_a_damaged_figure_csv_is_noticed_and_written_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.delenv("RL687_GENERATED_DIR", raising=False)
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path / "cache"))
    (tmp_path / "notebooks").mkdir()
    cells = [nbformat.v4.new_code_cell(src, metadata={"tags": tags}) for src, tags in CSV_PAGE]
    nb = nbformat.v4.new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, tmp_path / "notebooks" / "page.ipynb")
    (tmp_path / "report.yml").write_text(
        "executions:\n  - name: page\n    notebook: notebooks/page.ipynb\n", encoding="utf-8"
    )
    monkeypatch.chdir(tmp_path)
    assert report(capsys)[0] == 0
    csv = tmp_path / "book" / "_generated" / "data" / "fig-page.csv"
    whole = csv.read_bytes()
    status, said = report(capsys)
    assert status == 0 and "page: up to date" in said
    os.truncate(csv, 5)
    status, said = report(capsys)
    assert status == 0, said
    assert "(its data file data/fig-page.csv is not as it wrote it)" in said
    assert csv.read_bytes() == whole
