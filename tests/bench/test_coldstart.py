"""The cold-start measurement compiles into the cache it is given, and a second process loads it;
the memory bound counts the bytes of a step."""

import os
from pathlib import Path

import numpy as np

import rl687
from rl687.bench import coldstart, membound

PYCACHE = Path(rl687.__file__).parent / "__pycache__"


def _files(directory):
    return sorted(
        os.path.relpath(os.path.join(d, f), directory)
        for d, _, names in os.walk(directory)
        for f in names
    )


def test_a_cold_process_fills_the_cache_it_is_given_and_a_warm_one_adds_nothing(tmp_path):
    stray_before = sorted(PYCACHE.glob("*.nbi"))
    cold = coldstart.first_result_seconds("sarsa", "rl687/GridWorld687-v0", str(tmp_path))
    after_cold = _files(tmp_path)
    assert sorted(PYCACHE.glob("*.nbi")) == stray_before, "compiled code kept outside the cache"
    assert any(f.endswith(".nbi") for f in after_cold), "nothing compiled into the given cache"
    assert all(f.startswith("rl687" + os.sep) for f in after_cold)
    warm = coldstart.first_result_seconds("sarsa", "rl687/GridWorld687-v0", str(tmp_path))
    assert _files(tmp_path) == after_cold, "the warm process compiled again"
    assert 0 < cold["result"] <= cold["engine"] and 0 < warm["result"] <= warm["engine"]


def test_a_step_moves_its_weights_twice_and_three_feature_vectors():
    # w and three rows of θ read and written (8 vectors), φ(S), φ(S') read, φ(S') written
    assert membound.bytes_per_step(4096, 3) == 8 * 4096 * (2 * 4 + 3)
    assert membound.bound_us(10, 1, 8 * 10 * 7 * 1e6) == 1.0


def test_bandwidth_is_the_bytes_read_and_written_over_the_time_taken():
    rate = membound.bandwidth(n_bytes=8 * 2**20, repeats=2)
    assert np.isfinite(rate) and 1e8 < rate < 1e13
