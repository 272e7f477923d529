"""Where numba keeps compiled code: NUMBA_CACHE_DIR is followed; an unusable one is not fatal."""

from __future__ import annotations

import os
import subprocess
import sys

CODE = "import rl687, rl687.numerics.jit as j; print(j.CACHE_DIR); print(j.JIT['cache'])"


def _cache_dir_with(env):
    proc = subprocess.run(
        [sys.executable, "-c", CODE],
        capture_output=True,
        text=True,
        timeout=60,
        env=dict(os.environ, **env),
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.splitlines()


def test_numba_cache_dir_is_followed(tmp_path):
    where, cached = _cache_dir_with({"NUMBA_CACHE_DIR": str(tmp_path)})
    assert where.startswith(str(tmp_path / "rl687")) and cached == "True"


def test_an_unusable_numba_cache_dir_falls_back_to_a_writable_place(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    where, cached = _cache_dir_with({"NUMBA_CACHE_DIR": str(blocker)})
    assert where and not where.startswith(str(blocker)) and cached == "True"
    assert os.access(where, os.W_OK)
