"""rl687.numerics.jit: where numba keeps compiled code (NUMBA_CACHE_DIR is followed, an unusable
one is not fatal), and a borrowed array is the same memory."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

from rl687.numerics.jit import borrowed, compiled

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


@compiled
def _fill_rows_borrowed(x):
    y = borrowed(x)
    for i in range(y.shape[0]):
        row = y[i]
        row[:] = i
    return y.shape[0]


def test_a_borrowed_array_is_the_same_memory():
    x = np.zeros((4, 3))
    assert _fill_rows_borrowed(x) == 4
    np.testing.assert_array_equal(x, np.repeat(np.arange(4.0), 3).reshape(4, 3))


def test_with_nowhere_writable_not_even_a_temporary_directory_nothing_is_cached(
    tmp_path, monkeypatch
):
    import tempfile

    from rl687.numerics import jit

    blocker = tmp_path / "a-file"  # nothing can be made under a file
    blocker.write_text("")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(blocker))
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    monkeypatch.setattr(jit, "_PACKAGE", blocker)

    def no_temporary_directory():
        raise FileNotFoundError(2, "No usable temporary directory found")

    monkeypatch.setattr(tempfile, "gettempdir", no_temporary_directory)
    assert jit._cache_dir() is None  # so the engine compiles in every process
