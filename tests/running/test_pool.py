"""Interrupts and a killed parent, with real subprocesses and signals."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pandas as pd
import psutil
import pytest

#: A sweep of some seconds on two workers, cut into many small chunks.
SWEEP = [
    "sweep", "--algo", "sarsa", "--env", "Acrobot-v1",
    "--alpha", "0.001,0.002,0.003,0.004,0.006,0.008,0.012,0.016",
    "--episodes", "60", "--runs", "8", "--workers", "2",
]  # fmt: skip
RUNS = 64


def _start(tmp_path, *extra):
    env = dict(os.environ, RL687_CACHE_DIR=str(tmp_path / "cache"))
    return subprocess.Popen(
        [sys.executable, "-m", "rl687", *SWEEP, *extra],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # as from a terminal: a shell's background job (a CI runner, nohup) ignores SIGINT,
        # and a process started with SIGINT ignored rightly keeps ignoring it
        preexec_fn=_default_sigint,
    )


def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _wait_for_entries(tmp_path, proc, at_least=1, timeout=60):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if len(list((tmp_path / "cache").glob("*.npz"))) >= at_least:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.02)
    raise AssertionError("no run was cached in time")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_sweep_keeps_its_finished_runs_and_resumes(tmp_path, sig):
    out = tmp_path / "out.csv"
    out.write_text("the previous results\n")
    proc = _start(tmp_path, "--out", str(out))
    _wait_for_entries(tmp_path, proc)
    workers = psutil.Process(proc.pid).children(recursive=True)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=15)
    assert proc.returncode == 130, stderr
    gone, alive = psutil.wait_procs(workers, timeout=5)
    assert not [p for p in alive if p.status() != psutil.STATUS_ZOMBIE]  # its workers ended too
    lines = [line for line in stderr.splitlines() if not line.startswith("rl687: ")]
    assert len(lines) == 1 and "interrupted;" in lines[0] and "again" in lines[0], stderr
    assert "Traceback" not in stderr
    assert out.read_text() == "the previous results\n"  # never a partial --out
    kept = len(list((tmp_path / "cache").glob("*.npz")))
    assert 1 <= kept < RUNS, "the interrupt came too late to test anything"
    assert f"{kept} of {RUNS} runs are in the cache" in lines[0]
    if sig == signal.SIGTERM:
        return  # resuming is the same after either signal

    again = _start(tmp_path, "--out", str(out))
    stdout, stderr = again.communicate(timeout=120)
    assert again.returncode == 0, stderr
    assert f"taken from the cache: {kept} of {RUNS} runs" in stderr
    assert f"{kept} of {RUNS} runs from the cache" in stdout

    reference = tmp_path / "reference.csv"
    whole = _start(tmp_path, "--no-cache", "--out", str(reference))
    assert whole.communicate(timeout=120)[0] and whole.returncode == 0
    pd.testing.assert_frame_equal(pd.read_csv(out), pd.read_csv(reference))


def test_a_killed_parent_leaves_no_worker(tmp_path):
    proc = _start(tmp_path)
    parent = psutil.Process(proc.pid)
    deadline = time.monotonic() + 60
    while len(parent.children()) < 2 and time.monotonic() < deadline:
        time.sleep(0.02)
    workers = parent.children(recursive=True)
    assert len(workers) >= 2, "the sweep never started its workers"
    proc.kill()
    proc.wait()
    gone, alive = psutil.wait_procs(workers, timeout=5)
    alive = [p for p in alive if p.status() != psutil.STATUS_ZOMBIE]
    assert not alive, f"workers left running: {[p.pid for p in alive]}"
