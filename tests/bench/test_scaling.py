"""rl687.bench.scaling: a row per point asked, each time positive and finite."""

from __future__ import annotations

import math

from rl687.bench.scaling import scaling_with_features, scaling_with_lanes


def _timed(row: dict, keys: tuple[str, ...]) -> bool:
    return all(math.isfinite(row[k]) and row[k] > 0 for k in keys)


def test_scaling_with_lanes_gives_a_row_per_lane_count_sharing_one_reference():
    rows = scaling_with_lanes(counts=(1, 3), episodes=1)
    assert [r["lanes"] for r in rows] == [1, 3]
    assert rows[0]["reference_us"] == rows[1]["reference_us"]
    assert all(_timed(r, ("reference_us", "engine_us", "floor_us")) for r in rows)


def test_scaling_with_features_counts_the_fourier_features_of_acrobot():
    rows = scaling_with_features(orders=(1,), lanes=2, episodes=1)
    assert [(r["order"], r["features"], r["lanes"]) for r in rows] == [(1, 64, 2)]
    assert _timed(rows[0], ("reference_us", "engine_us", "floor_us"))
