"""Measured road profiles: the wheel inputs of a car driving over heights given against distance.

The reference is a conversion written here from the convention alone (chassiskit.conventions, road
profiles), point by point with ``bisect`` and the two-point line: time axis ``t_k = k dt`` up to
``T = (d_last - d_0 - L) / v``, rear wheels at ``d_0 + v t``, front wheels a wheelbase ahead.
"""

from __future__ import annotations

import bisect
import json
import math

import numpy as np
import pytest

from chassiskit.cli import main
from chassiskit.errors import InputError
from chassiskit.ride import profile as rp
from chassiskit.ride.road import WHEEL_INPUT_COLUMNS, read_wheel_input
from chassiskit.study.case import Case, run_case


def _profile(rng, n=2500, two_tracks=True):
    """Irregular spacing (2-9 cm), two tracks of a few waves, starting at 120 m (not 0)."""
    d = 120.0 + np.cumsum(np.r_[0.0, rng.uniform(0.02, 0.09, n - 1)])
    zl = 0.012 * np.sin(2 * np.pi * d / 6.0) + 0.004 * np.sin(2 * np.pi * d / 1.1)
    zr = 0.010 * np.sin(2 * np.pi * d / 5.0 + 0.7) + 0.003 * np.cos(2 * np.pi * d / 0.9)
    return d, zl, (zr if two_tracks else zl)


def _write_profile(path, d, zl, zr, one_track=False):
    if one_track:
        rows = [f"{a!r},{b!r}" for a, b in zip(d.tolist(), zl.tolist())]
        path.write_text("distance_m,z_m\n" + "\n".join(rows) + "\n")
    else:
        rows = [f"{a!r},{b!r},{c!r}" for a, b, c in zip(d.tolist(), zl.tolist(), zr.tolist())]
        path.write_text("distance_m,z_left_m,z_right_m\n" + "\n".join(rows) + "\n")


def _height(d: list, z: list, s: float) -> float:
    """The profile's height at ``s`` on the straight line through its two neighbouring points."""
    j = min(max(bisect.bisect_right(d, s), 1), len(d) - 1)
    d0, d1, z0, z1 = d[j - 1], d[j], z[j - 1], z[j]
    s = min(max(s, d[0]), d[-1])
    return z0 + (z1 - z0) * (s - d0) / (d1 - d0)


def _independent(d, zl, zr, wheelbase, speed_kmh, dt):
    """Rows ``t, zr_1..4, yr_1..4`` of the conversion the convention describes."""
    v = speed_kmh / 3.6
    duration = (d[-1] - d[0] - wheelbase) / v
    d, zl, zr = d.tolist(), zl.tolist(), zr.tolist()
    rows, k = [], 0
    while k * dt <= duration * (1 + 1e-12):
        t = k * dt
        rear, front = d[0] + v * t, d[0] + wheelbase + v * t
        rows.append([t, _height(d, zl, front), _height(d, zr, front), _height(d, zl, rear), _height(d, zr, rear),
                     0.0, 0.0, 0.0, 0.0])
        k += 1
    return np.array(rows), duration


def test_profile_run_equals_the_same_car_on_independently_converted_wheel_inputs(tmp_path, capsys, car, rng):
    """``ride simulate --road-profile P --speed-kmh 54 --dt-s 0.002`` gives the metrics of ``ride simulate --road W``,
    W the wheel inputs converted here (time axis, delay, interpolation), to 1e-9; the duration follows the
    convention (the last sample at or before (d_last - d_0 - L) / v)."""
    d, zl, zr = _profile(rng)
    prof = tmp_path / "profile.csv"
    _write_profile(prof, d, zl, zr)
    speed, dt = 54.0, 0.002
    rows, duration = _independent(d, zl, zr, car.wheelbase, speed, dt)
    wheels = tmp_path / "wheels.csv"
    wheels.write_text(",".join(WHEEL_INPUT_COLUMNS) + "\n" + "\n".join(",".join(repr(float(x)) for x in r) for r in rows) + "\n")

    got = read_wheel_input(wheels)
    mine = rp.profile_wheel_input(rp.read_profile(prof), car.wheelbase, speed, dt)
    assert mine.t.size == got.t.size == rows.shape[0]
    np.testing.assert_allclose(mine.t, got.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(mine.zr, got.zr, rtol=0, atol=1e-12)  # heights of ~1 cm: 1e-10 relative
    assert np.all(mine.yr == 0)

    bodies = []
    for road in (["--road-profile", prof, "--speed-kmh", "54", "--dt-s", "0.002"], ["--road", wheels]):
        out = tmp_path / "m.json"
        assert main(["ride", "simulate", *map(str, road), "--controller", "skyhook", "--json-out", str(out)]) == 0
        bodies.append(json.loads(out.read_text()))
    capsys.readouterr()
    a, b = bodies
    assert a["dt_s"] == b["dt_s"] == dt
    assert duration - dt < a["duration_s"] <= duration and a["duration_s"] == b["duration_s"]
    for group in ("std", "rms", "max_abs", "iso2631"):
        for k, v in b[group].items():
            assert a[group][k] == pytest.approx(v, rel=1e-9, abs=1e-15), (group, k)


def test_rear_wheels_see_the_front_ones_a_wheelbase_later(car, rng):
    """On a one-track profile (z_m): left and right alike, and the rear input at t equals the front one at
    t - L / v (here L / v a whole number of steps: L = 2.8 m at 50.4 km/h is 0.2 s, 100 steps)."""
    d, z, _ = _profile(rng, two_tracks=False)
    p = rp.RoadProfile(d, z, z)
    w = rp.profile_wheel_input(p, 2.8, 50.4, 0.002)
    assert np.array_equal(w.zr[:, 0], w.zr[:, 1]) and np.array_equal(w.zr[:, 2], w.zr[:, 3])
    np.testing.assert_allclose(w.zr[100:, 2], w.zr[:-100, 0], rtol=0, atol=1e-12)
    assert w.zr[0, 2] == z[0]  # the rear axle starts on the first point


def test_one_track_file_is_both_sides(tmp_path, rng):
    d, z, _ = _profile(rng, n=50, two_tracks=False)
    p = tmp_path / "p.csv"
    _write_profile(p, d, z, z, one_track=True)
    got = rp.read_profile(p)
    assert np.array_equal(got.z_left, z) and np.array_equal(got.z_right, z) and np.array_equal(got.distance, d)


def test_road_from_profile_writes_the_wheel_inputs(tmp_path, capsys, car, rng):
    d, zl, zr = _profile(rng, n=400)
    prof = tmp_path / "profile.csv"
    _write_profile(prof, d, zl, zr)
    out = tmp_path / "wheels.csv"
    assert main(["road", "from-profile", str(prof), "--speed-kmh", "36", "--out", str(out)]) == 0
    capsys.readouterr()
    rows, duration = _independent(d, zl, zr, car.wheelbase, 36.0, 0.001)
    w = read_wheel_input(out)
    np.testing.assert_allclose(w.t, rows[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(w.zr, rows[:, 1:5], rtol=1e-9, atol=1e-13)  # written with 10 significant digits


@pytest.mark.parametrize("text, match", [
    ("distance_m,z_m\n0,0\n1,0\n0.5,0\n", "line 4, column distance_m: distance not increasing"),
    ("distance_m,z_m\n0,0\n1,0\n1,0\n", "line 4, column distance_m: distance not increasing"),
    ("distance_m,z_m\n0,0\n1,1.5\n", "line 3, column z_m: 1.5 m is beyond \\+-1 m"),
    ("distance_m,z_left_m,z_right_m\n0,0,0\n1,0,-2\n", "line 3, column z_right_m: -2 m is beyond"),
    ("distance_m,z_m,z_left_m\n0,0,0\n", "line 1: give z_m .* not both"),
    ("distance_m,z_left_m\n0,0\n", "missing column.*z_right_m"),
    ("distance_m\n0\n", "missing column.*z_m"),
    ("distance,z_m\n0,0\n", "unknown column 'distance' \\(did you mean 'distance_m'"),
    ("t_s,zr_1\n0,0\n", "time-based wheel-input file"),
    ("distance_m,z_m\n0,0\n", "at least 2 data rows"),
    ("distance_m,z_m\n0,0\n1,1_0\n", "line 3, column z_m: not a number"),
])
def test_profile_file_errors(tmp_path, text, match):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(InputError, match=match) as e:
        rp.read_profile(p)
    assert "bad.csv" in str(e.value)


def test_a_profile_no_longer_than_the_wheelbase_is_refused(tmp_path):
    p = tmp_path / "short.csv"
    p.write_text("distance_m,z_m\n10,0\n12.5,0.01\n")
    with pytest.raises(InputError, match="2.5 m long, no longer than the wheelbase 3.7 m") as e:
        rp.profile_wheel_input(rp.read_profile(p), 3.7, 60.0)
    assert "short.csv" in str(e.value)
    with pytest.raises(InputError, match="less than one time step"):  # 1 mm beyond the wheelbase at 100 km/h: 36 us
        rp.profile_wheel_input(rp.RoadProfile(np.array([0.0, 3.701]), np.zeros(2), np.zeros(2)), 3.7, 100.0)
    with pytest.raises(InputError) as e:
        rp.profile_wheel_input(rp.RoadProfile(np.array([0.0, 100.0]), np.zeros(2), np.zeros(2)), 3.7, -5.0)
    assert e.value.where == "speed_kmh"


def test_a_wheel_input_file_refuses_a_profile_naming_the_option(tmp_path):
    p = tmp_path / "p.csv"
    p.write_text("distance_m,z_m\n0,0\n1,0\n")
    with pytest.raises(InputError, match="distance-based road profile.*--road-profile"):
        read_wheel_input(p)


def test_duration_is_the_convention_for_several_steps(rng):
    """(d_last - d_0 - L) / v, sampled at k dt <= T: for steps that divide it and steps that do not."""
    d = np.array([5.0, 8.0, 40.0, 105.0])
    p = rp.RoadProfile(d, np.zeros(4), np.zeros(4))
    for dt in (0.001, 0.002, 0.0007, 0.01):
        w = rp.profile_wheel_input(p, 4.0, 72.0, dt)  # (100 - 4) / 20 = 4.8 s
        assert w.t[-1] <= 4.8 + 1e-12 and 4.8 - w.t[-1] < dt and w.dt == pytest.approx(dt, rel=1e-12)
    assert math.isclose(rp.profile_wheel_input(p, 4.0, 72.0, 0.001).t[-1], 4.8, rel_tol=1e-12)


def test_track_coherence_of_a_generated_road_through_ride_simulate(tmp_path, capsys, car):
    """``ride simulate --track-coherence 0.7`` runs the case whose road has that coherence (as ``road generate``)."""
    from chassiskit.ride.road import RoadSpec

    out = tmp_path / "m.json"
    assert main(["ride", "simulate", "--road-class", "D", "--duration-s", "2", "--track-coherence", "0.7",
                 "--json-out", str(out)]) == 0
    capsys.readouterr()
    got = json.loads(out.read_text())
    want = run_case(Case(car, road=RoadSpec(road_class="D", duration_s=2.0, track_coherence=0.7)))[1]
    indep = run_case(Case(car, road=RoadSpec(road_class="D", duration_s=2.0)))[1]
    assert got["std"] == want["std"] and got["std"] != indep["std"]
