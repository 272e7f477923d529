"""Sweeps on a real Dask cluster: two worker processes on loopback, started here."""

from __future__ import annotations

import os
import signal
import threading
import time

import pandas as pd
import pytest

import rl687

distributed = pytest.importorskip("distributed")

# Long enough that a worker killed once the cluster is busy dies mid-sweep, with the
# engine already compiled (as `make venv` leaves it): a few seconds of work in all.
SWEEP = dict(alpha=[0.001, 0.004, 0.016], episodes=400, runs=4, workers=2, cache=False)


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=50,
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


@pytest.fixture(scope="module")
def local():
    return rl687.sweep("sarsa", "Acrobot-v1", **SWEEP)


def test_a_sweep_on_the_cluster_equals_the_local_one(client, local):
    pd.testing.assert_frame_equal(rl687.sweep("sarsa", "Acrobot-v1", client=client, **SWEEP), local)


def test_a_worker_killed_mid_sweep_loses_nothing(client, local):
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]
    killed = {}

    def kill_once_busy():
        while not any(client.processing().values()):
            time.sleep(0.01)
        time.sleep(0.1)
        os.kill(victim, signal.SIGKILL)
        killed["at"] = time.monotonic()

    killer = threading.Thread(target=kill_once_busy, daemon=True)
    killer.start()
    df = rl687.sweep("sarsa", "Acrobot-v1", client=client, **SWEEP)
    finished = time.monotonic()
    killer.join(timeout=5)
    assert "at" in killed and killed["at"] < finished, "the worker was not killed mid-sweep"
    pd.testing.assert_frame_equal(df, local)
    client.wait_for_workers(2, timeout=60)  # the nanny brought a new worker up
    assert victim not in client.run(os.getpid).values()


def test_the_scheduler_option_refuses_an_address_with_no_scheduler(tmp_path):
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-m", "rl687", "sweep", "--algo", "sarsa", "--env", "CartPole-v1",
         "--episodes", "2", "--scheduler", "tcp://127.0.0.1:9"],
        capture_output=True, text=True, timeout=60,
        env=dict(os.environ, RL687_CACHE_DIR=str(tmp_path)),
    )  # fmt: skip
    assert proc.returncode == 2
    assert "scheduler must be the address of a running Dask scheduler" in proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize("address", ["not a url", "tcp://host", "tcp://h:0", "http//x:1"])
@pytest.mark.parametrize("command", ["sweep", "report"])
def test_a_malformed_scheduler_address_is_one_line_at_once(tmp_path, address, command):
    import subprocess
    import sys

    args = ["--algo", "sarsa", "--env", "CartPole-v1", "--episodes", "2"]
    started = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "rl687", command, *(args if command == "sweep" else []),
         "--scheduler", address],
        capture_output=True, text=True, timeout=60, cwd=tmp_path,
        env=dict(os.environ, RL687_CACHE_DIR=str(tmp_path)),
    )  # fmt: skip
    assert time.perf_counter() - started < 5
    assert proc.returncode == 2
    assert proc.stderr == (
        f"rl687 {command}: error: scheduler must be an address PROTOCOL://HOST:PORT of a Dask "
        f"scheduler, with PORT in 1..65535 (e.g. tcp://127.0.0.1:8786); got {address!r}\n"
    )


def test_well_formed_addresses_pass_the_form_check():
    from rl687.running.distributed import check_address

    for address in ("tcp://10.0.0.1:8786", "127.0.0.1:8786", "tls://[::1]:8786", "inproc://a/1/2"):
        check_address(address)


def test_rl687_sweep_scheduler_equals_the_local_command(client, tmp_path):
    import subprocess
    import sys

    args = [sys.executable, "-m", "rl687", "sweep", "--algo", "sarsa", "--env", "CartPole-v1",
            "--alpha", "0.01,0.02", "--episodes", "20", "--runs", "3"]  # fmt: skip
    address = client.scheduler.address
    env = dict(os.environ, RL687_CACHE_DIR=str(tmp_path / "a"))
    there = subprocess.run(
        [*args, "--scheduler", address, "--out", str(tmp_path / "a.csv")],
        capture_output=True, text=True, timeout=120, env=env,
    )  # fmt: skip
    assert there.returncode == 0, there.stderr
    env = dict(os.environ, RL687_CACHE_DIR=str(tmp_path / "b"))
    here = subprocess.run(
        [*args, "--workers", "1", "--out", str(tmp_path / "b.csv")],
        capture_output=True, text=True, timeout=120, env=env,
    )  # fmt: skip
    assert here.returncode == 0, here.stderr
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    assert len(list((tmp_path / "a").glob("*.npz"))) == 6  # cached on the client's side


def test_client_takes_the_address_of_a_scheduler(client, local):
    address = client.scheduler.address
    df = rl687.sweep("sarsa", "Acrobot-v1", client=address, **SWEEP)
    pd.testing.assert_frame_equal(df, local)


def test_a_scheduler_lost_mid_sweep_is_one_line_naming_it_and_the_runs_kept(tmp_path):
    import subprocess
    import sys

    file = tmp_path / "scheduler.json"
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
         "--port", "0", "--no-dashboard", "--scheduler-file", str(file)], **quiet,
    )  # fmt: skip
    worker = None
    try:
        deadline = time.monotonic() + 60
        while not file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        worker = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file", str(file),
             "--nthreads", "1", "--no-dashboard", "--no-nanny"], **quiet,
        )  # fmt: skip
        import json

        address = json.loads(file.read_text())["address"]
        cache = tmp_path / "cache"
        sweep = subprocess.Popen(
            [sys.executable, "-m", "rl687", "sweep", "--algo", "sarsa", "--env", "Acrobot-v1",
             "--episodes", "40", "--runs", "160", "--scheduler", address,
             "--out", str(tmp_path / "s.csv")],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env=dict(os.environ, RL687_CACHE_DIR=str(cache)),
        )  # fmt: skip
        while sweep.poll() is None and not any(cache.glob("*.npz")):
            time.sleep(0.05)
        scheduler.kill()  # mid-sweep: some runs are cached, others not yet
        _, stderr = sweep.communicate(timeout=120)
    finally:
        for p in (scheduler, worker):
            if p is not None and p.poll() is None:
                p.kill()
                p.wait()
    kept = len(list(cache.glob("*.npz")))
    assert 0 < kept < 160, stderr
    assert sweep.returncode == 1, stderr
    assert "Traceback" not in stderr and stderr.endswith("\n")
    [line] = [x for x in stderr.splitlines() if not x.startswith("rl687: ")]
    assert f"the scheduler at {address} was lost" in line
    assert f"{kept} of 160 runs are in the cache" in line
