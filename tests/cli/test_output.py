"""rl687.cli.output: --out picks the format from its extension, ``-`` is standard output, and
a bad one is refused before work."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from checks import RUN, run_cli

from rl687.cli.commands import main
from rl687.cli.output import parquet_engine


def test_the_extension_picks_the_format(tmp_path, cache_path):
    base = [*RUN, "--episodes", "4", "--runs", "2"]
    assert main([*base, "--out", str(tmp_path / "a.csv")]) == 0
    assert main([*base, "--out", str(tmp_path / "a.csv.gz")]) == 0
    with open(tmp_path / "a.csv.gz", "rb") as f:
        assert f.read(2) == b"\x1f\x8b"  # gzip
    plain = pd.read_csv(tmp_path / "a.csv")
    assert len(plain) == 8
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "a.csv.gz"), plain)
    code = main([*base, "--out", str(tmp_path / "a.parquet")])
    if parquet_engine() is None:
        assert code == 2 and not (tmp_path / "a.parquet").exists()
    else:
        assert code == 0
        pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "a.parquet"), plain)


@pytest.mark.parametrize("name", ["a.json", "a.parquet.txt", "a", "dir/"])
def test_an_unknown_or_unwritable_out_is_refused_before_work(tmp_path, cache_path, capsys, name):
    (tmp_path / "dir").mkdir()
    out = str(tmp_path / name)
    assert main([*RUN, "--episodes", "3", "--out", out]) == 2
    err = capsys.readouterr().err
    assert "--out must" in err and repr(out) in err
    assert not cache_path.exists() or not list(cache_path.glob("*.npz"))  # nothing was run
    assert not Path(out).is_file()


def test_parquet_without_an_engine_names_what_to_install(tmp_path, capsys):
    if parquet_engine() is not None:
        pytest.skip("a parquet engine is installed")
    assert main([*RUN, "--out", str(tmp_path / "a.parquet")]) == 2
    assert "pyarrow" in capsys.readouterr().err


def test_out_dash_writes_csv_to_standard_output(tmp_path):
    proc = run_cli(
        *RUN, "--episodes", "3", "--runs", "2", "--out", "-", env={"RL687_CACHE_DIR": str(tmp_path)}
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("algo,env_id,") and len(lines) == 1 + 6
    assert "episodes," in proc.stderr and not (tmp_path / "-").exists()


def test_a_closed_pipe_ends_quietly(tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-m", "rl687", *RUN, "--episodes", "60", "--runs", "20", "--out", "-"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=dict(os.environ, RL687_CACHE_DIR=str(tmp_path)),
    )
    assert proc.stdout.readline().startswith(b"algo,")
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=120)
    assert proc.returncode == 141
    assert "Traceback" not in err and "Error" not in err, err


def test_a_full_device_is_one_line_and_keeps_the_runs(tmp_path):
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            [sys.executable, "-m", "rl687", *RUN, "--episodes", "60", "--runs", "20", "--out", "-"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            env=dict(os.environ, RL687_CACHE_DIR=str(tmp_path)),
            timeout=120,
        )
    assert proc.returncode == 1
    assert "could not write --out '-'" in proc.stderr and "Traceback" not in proc.stderr
    assert "Exception ignored" not in proc.stderr
    assert len(list(tmp_path.glob("*.npz"))) == 20


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_an_empty_out_is_refused_in_one_line(command, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    args = [command, "--algo", "sarsa", "--env", "CartPole-v1", "--episodes", "2"]
    assert main([*args, "--runs", "1", "--out", ""]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"rl687 {command}: error: --out must be") and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []
