"""The hierarchical scheme's acceptance grid (chassiskit.reproduce.wu2014.acceptance) on one short road.

Reference values: the chatter measure on signals whose spectrum is known (a pure tone below / above
200 Hz); the road row on wu2014, class D/A, 100 km/h, seed 4, 10 s, measured when the grid was written
(the full grid's figures are in the module docstring).
"""

from __future__ import annotations

import numpy as np
import pytest

from chassiskit.reproduce.wu2014 import acceptance as acc


def test_power_above_on_tones():
    dt = 1e-3
    t = np.arange(4000) * dt
    assert acc.power_above(np.sin(2 * np.pi * 50 * t), dt) == pytest.approx(0.0, abs=1e-20)
    assert acc.power_above(np.sin(2 * np.pi * 300 * t), dt) == pytest.approx(1.0, rel=1e-12)
    # equal amplitudes below and above: half the power above
    assert acc.power_above(np.sin(2 * np.pi * 50 * t) + np.sin(2 * np.pi * 300 * t), dt) == pytest.approx(0.5, rel=1e-9)
    assert acc.power_above(np.full(100, 3.0), dt) == 0.0


def test_one_road_passes():
    rows = acc.grid(speeds=(100.0,), seeds=(4,), strategies=("hinf",), duration_s=10.0)
    (r,) = rows
    assert r["passes"] and r["spectral_radius"] < 1.0
    assert 0.9 < r["worst_std_ratio"] <= acc.MAX_STD_RATIO and 0.5 < r["aw_ratio"] <= acc.MAX_AW_RATIO
    assert r["travel_exceed"] <= r["travel_exceed_centralized"] and r["tyre_exceed"] <= r["tyre_exceed_centralized"]
    assert r["chatter"] < 1e-3
    s = acc.summary(rows)
    assert s["all_pass"] and s["roads"] == 1 and s["worst_std_ratio"] == r["worst_std_ratio"]
