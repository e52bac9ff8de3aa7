"""The end-stop guard (chassiskit.ride.control.travel_guard): its closed form, that it leaves the linear
law untouched inside its threshold, that it keeps the travel within paper A's 0.1 m limit where the
linear hierarchical law did not, and that every path runs it alike (kernel, NumPy twin, batch,
generated law, C export).

Reference values: the force is the module's formula evaluated by hand; the travel figures are measured on
wu2014, class D/A, 100 km/h, seed 4, 60 s (without the guard the front-left travel goes to -0.110 m at
t = 47.6 s and beyond 0.1 m on 0.043 % of the corner-samples; the centralized design never).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from chassiskit.cli import main
from chassiskit.errors import InputError
from chassiskit.ride import fullcar
from chassiskit.ride.codegen import c as export_c, compiler, replay
from chassiskit.ride.engine import kernels as kernel
from chassiskit.ride import road as road_mod
from chassiskit.ride.batch import simulate_batch
from chassiskit.ride.control import hierarchical
from chassiskit.ride.law import TravelGuard, guard_arrays as arrays
from chassiskit.ride.simulation import simulate
from chassiskit.study.case import build_law
from chassiskit.vehicle import preset

DT = 0.001


@pytest.fixture(scope="module")
def setting():
    car = preset("wu2014")
    model = fullcar.state_space(car)
    return car, model, build_law("hierarchical", model, car, DT, {})


def _road(car, speed, duration, seed, cls="D"):
    spec = road_mod.RoadSpec(road_class=cls, lateral_class="A", speed_kmh=speed, duration_s=duration, dt_s=DT, seed=seed)
    return road_mod.generate(spec, car.wheelbase)


def test_force_closed_form():
    g = TravelGuard(threshold_m=0.09, stiffness_n_per_m=1e5, lead_s=0.02)
    # p = 0.095 -> 500 N down; p = -0.1 -> 1000 N up; p = 0.05 + 0.02 * 2.5 = 0.1 -> 1000 N down; inside: 0
    f = g.force(np.array([0.095, -0.1, 0.05, 0.08]), np.array([0.0, 0.0, 2.5, 0.0]))
    np.testing.assert_allclose(f, [-500.0, 1000.0, -1000.0, 0.0], rtol=1e-12, atol=1e-9)
    # the kernels' scalar form, on the same four cases (four guarded actuators, travel and velocity interleaved)
    meas = np.array([0.095, 0.0, -0.1, 0.0, 0.05, 2.5, 0.08, 0.0])
    gi, gp = arrays(g, [f"{s}_{c}" for c in range(1, 5) for s in ("susp_travel", "susp_vel")], 8)
    cmd = np.zeros(8)
    kernel.travel_guard(cmd, meas, gi, gp)
    np.testing.assert_allclose(cmd[:4], f, rtol=1e-12, atol=1e-9)
    assert np.all(cmd[4:] == 0.0)  # the lateral actuators are not guarded


@pytest.mark.parametrize("bad, field", [(dict(threshold_m=0.0), "threshold_m"), (dict(stiffness_n_per_m=-1.0), "stiffness_n_per_m"),
                                        (dict(lead_s=float("nan")), "lead_s"), (dict(corners=(0, 1)), "corners")])
def test_bad_parameters_name_the_field(bad, field):
    with pytest.raises(InputError, match=field):
        TravelGuard(**bad)


def test_auto_guards_the_robust_hinf_corners_only(setting):
    car, model, law = setting
    assert law.travel_guard == TravelGuard()
    assert law.info["travel_guard"]["corners"] == [1, 2, 3, 4]
    assert hierarchical.travel_guard("auto", "printed_equations", "robust", ("hinf",) * 8) is None  # the paper-literal variant
    assert hierarchical.travel_guard("auto", "body", "static_mass_share", ("hinf",) * 8) is None
    assert hierarchical.travel_guard("auto", "body", "robust", ("hinf", "skyhook") * 4).corners == (1, 3)
    assert hierarchical.travel_guard("off", "body", "robust", ("hinf",) * 8) is None
    with pytest.raises(InputError, match="travel_guard"):
        hierarchical.travel_guard("on", "body", "robust", ("hinf",) * 8)


def test_inside_the_threshold_the_law_is_unchanged_to_the_bit(setting):
    car, model, law = setting
    w = _road(car, 40.0, 5.0, 1)
    on, off = simulate(model, w, law), simulate(model, w, replace(law, travel_guard=None))
    meas = replay.recorded_measurements(model, w, law, on.u)
    m = list(law.measurements)
    p = np.column_stack([meas[:, m.index(f"susp_travel_{c}")] + 0.02 * meas[:, m.index(f"susp_vel_{c}")] for c in range(1, 5)])
    assert np.abs(p).max() < 0.09  # the guard never acts on this road ...
    assert np.array_equal(on.y, off.y) and np.array_equal(on.u, off.u)  # ... so nothing differs


def test_guard_keeps_travel_within_the_limit(setting):
    car, model, law = setting
    w = _road(car, 100.0, 60.0, 4)
    on = simulate(model, w, law, force_limit=2000.0).metrics().to_dict()["limits"]
    off = simulate(model, w, replace(law, travel_guard=None), force_limit=2000.0).metrics().to_dict()["limits"]
    assert off["susp_travel_exceed_frac"] == pytest.approx(4.33e-4, rel=0.05)  # measured without the guard
    assert on["susp_travel_exceed_frac"] == 0.0
    # what it costs: tyre deflection beyond its limit as often as without it (0.12603 vs 0.12605)
    assert on["tire_defl_exceed_frac"] == pytest.approx(off["tire_defl_exceed_frac"], abs=5e-4)


def test_every_path_runs_the_guard_alike(setting):
    """On a class F road the guard acts on many cycles: NumPy twin, batch and generated law agree with
    the compiled kernel, and the C export with the generated law."""
    car, model, law = setting
    w = _road(car, 60.0, 2.0, 2, cls="F")
    fast = simulate(model, w, law, force_limit=2000.0)
    meas = replay.recorded_measurements(model, w, law, fast.u)
    m = list(law.measurements)
    p = np.column_stack([meas[:, m.index(f"susp_travel_{c}")] + 0.02 * meas[:, m.index(f"susp_vel_{c}")] for c in range(1, 5)])
    assert np.mean(np.abs(p) > 0.09) > 0.01  # the guard is exercised
    twin = simulate(model, w, law, force_limit=2000.0, kernel="numpy")
    scale = np.abs(fast.u).max()
    np.testing.assert_allclose(twin.u, fast.u, rtol=0, atol=1e-9 * scale)  # the twin sums in NumPy's order
    batch = simulate_batch(model, [w, w], law, force_limit=2000.0)
    np.testing.assert_allclose(batch[0].u, fast.u, rtol=0, atol=1e-9 * scale)
    gen, _ = replay.python_commands(law, meas, 2000.0)
    assert replay.relative_difference(gen, fast.u) <= 1e-9
    if compiler.find_compiler() is not None:
        c, _ = compiler.run_c(export_c.c_code(law, precision="double", force_limit=2000.0), meas)
        assert replay.relative_difference(c, gen) <= 1e-12
        assert "end-stop guard" in export_c.c_code(law).readme


def test_cli_option(capsys):
    assert main(["ride", "simulate", "--road-class", "D", "--duration-s", "0.2", "--controller", "skyhook",
                 "--travel-guard", "off", "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--travel-guard" in err[0]
