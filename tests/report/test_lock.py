"""rl687.report.lock: one ``rl687 report`` at a time in a checkout; a killed one locks nothing."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from rl687.cli.commands import main as cli
from rl687.errors import ConfigError
from rl687.report.lock import LOCK_FILE, one_build

HOLD = """
import sys, time
from pathlib import Path
from rl687.report.lock import one_build
with one_build(Path(sys.argv[1]), "rl687 report --set runs=3"):
    print("holding", flush=True)
    time.sleep(120)
"""


@pytest.fixture
def checkout(tmp_path, monkeypatch):
    (tmp_path / "report.yml").write_text("executions: []\n", encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("RL687_GENERATED_DIR", raising=False)
    return tmp_path


def _holder(root):
    proc = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(root)], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == "holding"
    return proc


def test_a_second_build_refuses_in_one_line_naming_the_first(checkout, capsys):
    first = _holder(checkout)
    try:
        started = time.perf_counter()
        assert cli(["report", "--no-build"]) == 2
        assert time.perf_counter() - started < 5
        err = capsys.readouterr().err
        assert err.count("\n") == 1, err
        assert err.startswith("rl687 report: error: another build of this checkout is running")
        assert f"pid {first.pid}" in err and "rl687 report --set runs=3" in err
    finally:
        first.kill()
        first.wait()


def test_a_killed_build_leaves_no_lock_behind(checkout, capsys):
    first = _holder(checkout)
    os.kill(first.pid, signal.SIGKILL)
    first.wait()
    assert (checkout / LOCK_FILE).exists()  # the file stays; it locks nothing
    assert cli(["report", "--no-build"]) == 0, capsys.readouterr().err


def test_a_build_may_take_its_own_lock_again_and_releases_it(checkout):
    with one_build(checkout):
        with one_build(checkout):
            pass
        probe = subprocess.run(
            [sys.executable, "-c", HOLD.replace("time.sleep(120)", "pass"), str(checkout)],
            capture_output=True,
            text=True,
        )
        assert probe.returncode != 0 and "another build" in probe.stderr
    with one_build(checkout):  # released: taken again at once
        pass
    with pytest.raises(ConfigError, match="another build"):
        holder = _holder(checkout)
        try:
            with one_build(checkout):
                pass
        finally:
            holder.kill()
            holder.wait()
