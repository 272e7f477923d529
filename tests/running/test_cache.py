"""The results cache loses nothing and misreads nothing: real files, real processes."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pandas as pd
import pytest

import rl687
from rl687.running import cache
from rl687.running.cache import CacheWarning
from rl687.running.compute import compute
from rl687.running.experiment import to_frame
from rl687.running.keys import expected_entry, run_key

SETTING = dict(env_id="CartPole-v1", alpha=0.01, order=1, n=2, episodes=6, runs=3)


@pytest.fixture
def cache_path(tmp_path, monkeypatch):
    path = tmp_path / "cache"
    monkeypatch.setenv("RL687_CACHE_DIR", str(path))
    return path


def _config():
    return rl687.make_config("sarsa", **SETTING)


def _entry(path, config, run):
    return path / f"{run_key(config, run)}.npz"


def _frame():
    return rl687.run("sarsa", workers=1, **SETTING)


def _recomputed_with_warning(path, damaged):
    """Run again: the result is the reference, with one warning naming the damaged file."""
    reference = rl687.run("sarsa", workers=1, cache=False, **SETTING)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        df = _frame()
    pd.testing.assert_frame_equal(df, reference)
    messages = [str(w.message) for w in caught if issubclass(w.category, CacheWarning)]
    assert len(messages) == 1 and str(damaged) in messages[0], messages
    # the bad entry was replaced by a valid one: a third run reads it, silently
    config = _config()
    assert cache.load(path, run_key(config, 0), expected_entry(config)) is not None
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        pd.testing.assert_frame_equal(_frame(), reference)
    return messages[0]


def test_each_run_is_one_entry_recording_its_key_and_checksum(cache_path):
    _frame()
    config = _config()
    files = sorted(cache_path.glob("*.npz"))
    assert files == sorted(_entry(cache_path, config, r) for r in range(3))
    with np.load(files[0], allow_pickle=False) as z:
        assert str(z["key"]) in {run_key(config, r) for r in range(3)}
        arrays = {k: z[k] for k in z.files if k not in ("key", "checksum")}
        assert str(z["checksum"]) == cache.checksum(arrays)
    assert not list(cache_path.glob(f"*{cache.TMP_SUFFIX}"))


def test_a_truncated_entry_is_reported_and_recomputed(cache_path):
    _frame()
    bad = _entry(cache_path, _config(), 0)
    os.truncate(bad, 1000)
    assert "cannot be read" in _recomputed_with_warning(cache_path, bad)


def test_a_flipped_byte_is_reported_and_recomputed(cache_path):
    _frame()
    bad = _entry(cache_path, _config(), 0)
    data = bytearray(bad.read_bytes())
    data[len(data) // 3] ^= 0xFF
    bad.write_bytes(bytes(data))
    _recomputed_with_warning(cache_path, bad)


def test_another_runs_entry_under_this_key_is_not_used(cache_path):
    _frame()
    config = _config()
    bad = _entry(cache_path, config, 0)
    shutil.copyfile(_entry(cache_path, config, 1), bad)
    assert "another key" in _recomputed_with_warning(cache_path, bad)


def test_a_valid_entry_of_the_wrong_shape_is_not_used(cache_path):
    _frame()
    config = _config()
    bad = _entry(cache_path, config, 0)
    with np.load(bad, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files if k not in ("key", "checksum")}
    arrays["returns"] = arrays["returns"][:-1]  # one episode short, checksum made to match
    np.savez(
        bad, key=np.array(run_key(config, 0)), checksum=np.array(cache.checksum(arrays)), **arrays
    )
    assert "has returns of float64[5]" in _recomputed_with_warning(cache_path, bad)


WRITER = textwrap.dedent(
    """
    import sys
    from pathlib import Path
    import numpy as np
    from rl687.running import cache
    from rl687.learning.episodes import Episodes
    run = Episodes(np.arange(50.0), np.arange(50), np.zeros(50, bool), {"w": np.ones((2, 16))})
    for _ in range(int(sys.argv[2])):
        assert cache.save(Path(sys.argv[1]), "k" * 24, run)
    """
)


def test_two_processes_writing_one_entry_leave_one_valid_entry(tmp_path):
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", WRITER, str(tmp_path), "150"], stderr=subprocess.PIPE
        )
        for _ in range(2)
    ]
    errors = [p.communicate()[1].decode() for p in procs]
    assert [p.returncode for p in procs] == [0, 0], errors
    assert [f.name for f in tmp_path.iterdir()] == ["k" * 24 + ".npz"]  # no temporary left
    got = cache.load(tmp_path, "k" * 24, cache.Expected(50, {"w": (2, 16)}))
    np.testing.assert_array_equal(got.returns, np.arange(50.0))


def test_two_identical_sweeps_at_once_both_succeed_with_the_same_result(tmp_path):
    env = dict(os.environ, RL687_CACHE_DIR=str(tmp_path / "cache"))
    args = [sys.executable, "-m", "rl687", "sweep", "--algo", "sarsa", "--env", "CartPole-v1"]
    args += ["--alpha", "0.01,0.02", "--episodes", "5", "--runs", "3", "--workers", "1"]
    procs = [
        subprocess.Popen(
            [*args, "--out", str(tmp_path / f"{k}.csv")], env=env, stderr=subprocess.PIPE
        )
        for k in range(2)
    ]
    errors = [p.communicate()[1].decode() for p in procs]
    assert [p.returncode for p in procs] == [0, 0], errors
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "0.csv"), pd.read_csv(tmp_path / "1.csv"))
    assert len(list((tmp_path / "cache").glob("*.npz"))) == 6


def test_the_steps_recorded_are_the_episode_lengths_of_every_entry(cache_path):
    assert cache.recorded_steps(cache_path) == 0  # no cache yet
    _frame()
    config = _config()
    runs = [cache.load(cache_path, run_key(config, r), expected_entry(config)) for r in range(3)]
    assert cache.recorded_steps(cache_path) == sum(int(run.lengths.sum()) for run in runs) > 0


def test_cache_info_and_clear_follow_rl687_cache_dir(tmp_path):
    env = dict(os.environ, RL687_CACHE_DIR=str(tmp_path / "elsewhere"))
    run = [sys.executable, "-m", "rl687", "run", "--algo", "sarsa", "--env", "CartPole-v1"]
    assert (
        subprocess.run(
            [*run, "--episodes", "2", "--runs", "2"], env=env, capture_output=True
        ).returncode
        == 0
    )
    info = subprocess.run(
        [sys.executable, "-m", "rl687", "cache", "info"], env=env, capture_output=True, text=True
    )
    assert str(tmp_path / "elsewhere") in info.stdout and "entries:  2 runs" in info.stdout
    clear = subprocess.run(
        [sys.executable, "-m", "rl687", "cache", "clear"], env=env, capture_output=True, text=True
    )
    assert clear.returncode == 0 and "removed 2 files" in clear.stdout
    assert not list((tmp_path / "elsewhere").glob("*.npz"))


def test_an_unwritable_cache_is_refused_before_any_work(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    env = dict(os.environ, RL687_CACHE_DIR=str(blocker / "cache"))
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "rl687",
            "run",
            "--algo",
            "sarsa",
            "--env",
            "CartPole-v1",
            "--episodes",
            "100000",
            "--runs",
            "50",
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert "the results cache" in proc.stderr and "RL687_CACHE_DIR" in proc.stderr
    assert "Traceback" not in proc.stderr and "runs done" not in proc.stderr


def test_a_run_that_cannot_be_cached_is_still_returned(cache_path, monkeypatch):
    import errno

    cache_path.mkdir()
    config = _config()
    replace = os.replace

    def disk_full(src, dst):  # the write of run 1 fails, the result does not
        if str(dst) == str(_entry(cache_path, config, 1)):
            raise OSError(errno.ENOSPC, "No space left on device")
        replace(src, dst)

    monkeypatch.setattr(cache.os, "replace", disk_full)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        runs = compute([config], workers=1)[0]
    messages = [str(w.message) for w in caught]
    assert any("1 run could not be cached: no space left on device" in m for m in messages)
    assert all(r is not None for r in runs)
    pd.testing.assert_frame_equal(
        to_frame(config, runs),
        rl687.run("sarsa", workers=1, cache=False, **SETTING),
    )


def test_the_cli_reports_a_bad_entry_in_one_line_and_succeeds(tmp_path):
    env = dict(os.environ, RL687_CACHE_DIR=str(tmp_path))
    run = [sys.executable, "-m", "rl687", "run", "--algo", "sarsa", "--env", "CartPole-v1"]
    run += ["--episodes", "3", "--runs", "2", "--out", str(tmp_path / "out.csv")]
    assert subprocess.run(run, env=env, capture_output=True).returncode == 0
    first = (tmp_path / "out.csv").read_bytes()
    bad = sorted(tmp_path.glob("*.npz"))[0]
    os.truncate(bad, 100)
    proc = subprocess.run(run, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    warned = [line for line in proc.stderr.splitlines() if "warning" in line]
    assert len(warned) == 1 and warned[0].startswith(f"rl687: warning: cache entry '{bad}'")
    assert "Traceback" not in proc.stderr
    assert (tmp_path / "out.csv").read_bytes() == first


def test_more_runs_of_a_setting_reuse_the_runs_already_cached(cache_path):
    few = rl687.make_config("sarsa", **SETTING)
    more = few.replace(runs=5)
    first = compute([few], workers=1)[0]
    stats: dict = {}
    again = compute([more], workers=1, stats=stats)[0]
    assert stats["cached"] == few.runs  # runs 0..2 read back, only 3 and 4 computed
    fresh = compute([more], workers=1, cache=False)[0]
    for a, b in zip(again, fresh, strict=True):
        assert np.array_equal(a.returns, b.returns, equal_nan=True)
    for a, b in zip(first, again[: few.runs], strict=True):
        assert np.array_equal(a.returns, b.returns, equal_nan=True)


def test_a_run_asked_for_twice_is_run_once_and_each_asker_gets_its_own_copy(cache_path):
    # a sweep's value that is the base setting's asks for the base setting's runs again
    base = rl687.make_config("sarsa", **SETTING)
    sweep = [base.replace(alpha=a) for a in (0.001, SETTING["alpha"])]
    more = base.replace(runs=5)
    stats: dict = {}
    out = compute([base, *sweep, more], workers=1, stats=stats)
    assert stats["lanes"] == 5 + base.runs  # runs 0..4 of the base, 0..2 of α = 0.001, once
    assert stats["runs"] == stats["saved"] == 5 + base.runs
    alone = compute([more], workers=1, cache=False)[0]
    for asked in (out[0], out[2], out[3][: base.runs]):
        for a, b in zip(asked, alone[: base.runs], strict=True):
            assert np.array_equal(a.returns, b.returns, equal_nan=True)
            assert np.array_equal(a.lengths, b.lengths)
            assert np.array_equal(a.weights["w"], b.weights["w"])
    assert out[0][0] is not out[2][0] and out[0][0].returns is not out[2][0].returns
    out[0][0].returns[:] = 0.0  # a caller's change to its copy reaches no other
    assert np.array_equal(out[2][0].returns, alone[0].returns, equal_nan=True)
    stats = {}
    cached = compute([base, base], workers=1, stats=stats)
    assert stats["runs"] == stats["cached"] == base.runs and stats["lanes"] == 0
    assert cached[0][1] is not cached[1][1]
    assert np.array_equal(cached[1][1].returns, alone[1].returns, equal_nan=True)


def test_an_entry_declaring_far_more_than_a_run_holds_is_rejected_before_decompressing(
    cache_path, monkeypatch
):
    import zipfile

    _frame()
    config = _config()
    bad = _entry(cache_path, config, 0)
    with np.load(bad, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files if k not in ("key", "checksum")}
    arrays["returns"] = np.zeros(100_000)  # 800 kB of zeros, a few kB compressed
    np.savez_compressed(
        bad, key=np.array(run_key(config, 0)), checksum=np.array(cache.checksum(arrays)), **arrays
    )
    read, decompressed = zipfile.ZipExtFile.read, []

    def counted(self, n=-1):
        data = read(self, n)
        decompressed.append(len(data))
        return data

    monkeypatch.setattr(zipfile.ZipExtFile, "read", counted)
    with pytest.warns(CacheWarning, match="declares returns of 800,128 bytes"):
        assert cache.load(cache_path, run_key(config, 0), expected_entry(config)) is None
    assert sum(decompressed) < 10_000  # its headers at most, not its 800 kB
    monkeypatch.setattr(zipfile.ZipExtFile, "read", read)
    cache._reported.clear()
    _recomputed_with_warning(cache_path, bad)


def test_a_directory_where_an_entry_should_be_is_reported_once_and_replaced(
    cache_path, monkeypatch
):
    config = _config()
    cache_path.mkdir()
    bad = _entry(cache_path, config, 0)
    (bad / "inside").mkdir(parents=True)
    (bad / "inside" / "file").write_text("not an entry")
    reference = rl687.run("sarsa", workers=1, cache=False, **SETTING)
    with pytest.warns(CacheWarning, match="is a directory"):
        pd.testing.assert_frame_equal(_frame(), reference)
    assert bad.is_file()  # the entry replaced it
    monkeypatch.setattr(cache, "_reported", set())  # as a new process: nothing said yet
    stats: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        compute([config], workers=1, stats=stats)
    assert stats["cached"] == 3
    assert not list(cache_path.glob(f"*{cache.TMP_SUFFIX}"))


def test_a_full_disk_is_one_warning_for_all_the_runs_not_cached(cache_path, monkeypatch):
    import errno

    cache_path.mkdir()
    made = cache.tempfile.mkstemp

    def full(*args, prefix=None, **kwargs):  # an entry's file cannot be made; the probe can
        if prefix is not None:
            raise OSError(errno.ENOSPC, "No space left on device")
        return made(*args, **kwargs)

    monkeypatch.setattr(cache.tempfile, "mkstemp", full)
    config = _config().replace(runs=6)
    stats: dict = {}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        runs = compute([config], workers=1, stats=stats)[0]
    assert [str(w.message) for w in caught] == [
        f"6 runs could not be cached: no space left on device at {str(cache_path)!r}; the "
        f"results are complete, the next run computes them again"
    ]
    assert stats["unwritten"] == 6 and stats["saved"] == 0
    assert all(r is not None for r in runs) and not list(cache_path.iterdir())


def test_clearing_a_cache_that_cannot_be_written_is_one_line(cache_path, monkeypatch, capsys):
    from rl687.cli.commands import main

    rl687.run("sarsa", workers=1, **SETTING)
    assert cache.entries(cache_path)

    def refuse(self, missing_ok=False):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(cache.Path, "unlink", refuse)
    assert main(["cache", "clear"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(
        f"rl687 cache: error: the results cache {str(cache_path)!r} cannot be cleared "
        f"(Permission denied); 0 of 3 files removed"
    ), err
