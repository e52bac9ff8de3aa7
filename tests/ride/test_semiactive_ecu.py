"""Skyhook and groundhook on the production sensors: the velocities estimated inside the law by a
leaky integrator of the accelerometers (chassiskit.ride.control.semiactive)."""

import numpy as np
import pytest

from chassiskit.errors import InputError
from chassiskit.ride import fullcar, sensors
from chassiskit.ride.control import semiactive
from chassiskit.ride.control.registry import BUILDERS
from chassiskit.ride.road import RoadSpec
from chassiskit.study.case import Case, run_case
from chassiskit.vehicle import preset

CAR = preset("wu2014")
MODEL = fullcar.state_space(CAR)
DT = 1e-3
FC = 0.3
F_HZ = np.array([1.0, 2.0, 5.0, 10.0])


def test_estimate_response_is_the_high_pass_within_the_stated_error():
    """``H(e^(jwT)) jw`` against the continuous ``jw / (jw + w_c)`` (closed form; the discrete
    integrator's own error at 1 ms is below 1e-3 over 1-10 Hz), and the documented figures:
    at 1 Hz -4.2 % and +16.7 degrees, at 10 Hz under 0.1 % and 1.8 degrees (the trapezoid adds no half-sample lead)."""
    R = semiactive.estimate_response(F_HZ, FC, DT)
    jw = 2j * np.pi * F_HZ
    np.testing.assert_allclose(R, jw / (jw + 2 * np.pi * FC), rtol=0, atol=1e-3)
    mag, ph = np.abs(R), np.degrees(np.angle(R))
    np.testing.assert_allclose(mag[0], 1 / np.hypot(1, FC / 1.0), rtol=2e-3)  # 0.9578
    np.testing.assert_allclose(ph[0], np.degrees(np.arctan(FC / 1.0)), atol=0.1)  # 16.70
    assert np.all(mag >= 0.955) and np.all(mag <= 1.0) and np.all(ph <= 16.8) and ph[-1] <= 1.8


@pytest.mark.parametrize("law_name, acc, vel", [("skyhook", "body_z_acc_2", "body_z_vel_2"),
                                                 ("groundhook", "wheel_z_acc_3", "zu_3_dot")])
@pytest.mark.parametrize("f_hz", [1.0, 3.0, 10.0])
def test_law_estimates_the_velocity_of_a_sine(law_name, acc, vel, f_hz):
    """The law's matrices stepped on a sampled sine acceleration ``-A w sin(w t)`` (true velocity
    ``A cos(w t)``): after the start (10 s, the transient decays as exp(-w_c t), 6.6e-9) the command
    is ``c`` times the estimate ``Re(R A e^(jwt))`` with ``R`` the closed form above (to 1e-6), and
    the estimate is within ``|1 - R|`` of the true velocity (0.287 A at 1 Hz, 0.030 A at 10 Hz)."""
    law = BUILDERS[law_name](MODEL, CAR, DT, {"sensors": "ecu", "actuators": "vertical"})
    assert law.Ac.shape == (4, 4) and "_acc_" in law.measurements[0]
    assert all(m in sensors.signals("ecu", lateral=False) for m in law.measurements if "_acc_" in m)
    row = int(acc[-1]) - 1
    c = -2500.0 if law_name == "skyhook" else 1500.0
    w, A, n = 2 * np.pi * f_hz, 0.1, 12000
    t = np.arange(n) * DT
    j = law.measurements.index(acc)
    xc, u = np.zeros(4), np.empty(n)
    for k in range(n):
        m = np.zeros(len(law.measurements))
        m[j] = -A * w * np.sin(w * t[k])
        u[k] = (law.Cc @ xc + law.Dc @ m)[row]
        xc = law.Ac @ xc + law.Bc @ m
    R = complex(semiactive.estimate_response(f_hz, FC, DT))
    est = np.real(R * A * np.exp(1j * w * t))
    tail = slice(10000, None)
    np.testing.assert_allclose(u[tail] / c, est[tail], rtol=0, atol=1e-6 * A)
    err = np.max(np.abs(u[tail] / c - A * np.cos(w * t[tail])))
    assert err <= abs(1 - R) * A * 1.001
    assert abs(1 - R) <= (0.288 if f_hz == 1.0 else 0.1)


def test_without_ecu_the_laws_are_the_static_ones():
    """Leaving out ``sensors`` gives today's laws: no state, the velocity signals read directly."""
    for name, sig in (("skyhook", "body_z_vel_1"), ("groundhook", "zu_1_dot")):
        law = BUILDERS[name](MODEL, CAR, DT, {})
        assert law.Ac.shape == (0, 0) and sig in law.measurements
        assert BUILDERS[name](MODEL, CAR, DT, {"velocity_corner_hz": 1.0}).Ac.shape == (0, 0)


def test_groundhook_ecu_needs_vertical_actuators_and_corner_checked():
    with pytest.raises(InputError) as e:
        BUILDERS["groundhook"](MODEL, CAR, DT, {"sensors": "ecu"})
    assert e.value.where == "actuators"
    with pytest.raises(InputError) as e:
        BUILDERS["skyhook"](MODEL, CAR, DT, {"sensors": "ecu", "velocity_corner_hz": 0.0})
    assert "velocity_corner_hz" in str(e.value.where)
    lat = BUILDERS["skyhook"](MODEL, CAR, DT, {"sensors": "ecu"})  # all eight: the lateral accelerometers too
    assert lat.Ac.shape == (8, 8) and "body_y_acc_1" in lat.measurements


def _ratios(**kw):
    spec = RoadSpec(road_class="C", speed_kmh=90.0, duration_s=10.0, seed=1)
    out = {}
    for label, extra in (("own", {}), ("ecu", {"sensors": "ecu"}), ("noise", {"sensors": "ecu", "sensor_noise": True})):
        res, summary = run_case(Case(CAR, "skyhook", road=spec, actuators="vertical", **extra, **kw))
        out[label] = summary["iso2631"]["body_z_aw"], summary["iso2631"]["seat_z_aw"], summary["closed_loop_spectral_radius"]
    return out


def test_skyhook_on_ecu_sensors_matches_the_full_sensor_skyhook():
    """wu2014, class C at 90 km/h, 10 s, seed 1, four vertical dampers: body a_w on the estimated
    velocities (clean and with the documented sensor noise) within 3 % of skyhook on the true
    velocities (measured -0.03 %, -0.01 % with noise), and seat a_w within 8 % (measured +5.9 %: the
    estimate's low-frequency phase lead below 2 Hz, where the seat responds)."""
    s = _ratios()
    own = s["own"][0]
    for k in ("ecu", "noise"):
        assert abs(s[k][0] / own - 1) <= 0.03, (k, s[k], s["own"])
        assert s[k][1] / s["own"][1] <= 1.08 and s[k][2] < 1.0
    assert s["ecu"][0] != own  # the estimate is a different law


def test_groundhook_on_ecu_sensors_matches_the_full_sensor_groundhook():
    """The same road: groundhook's worst-corner tyre deflection rms and body a_w on the estimated
    wheel velocities within 3 % of groundhook on the true ones (measured +0.4 % and +0.8 %)."""
    spec = RoadSpec(road_class="C", speed_kmh=90.0, duration_s=10.0, seed=1)
    out = []
    for extra in ({}, {"sensors": "ecu", "sensor_noise": True}):
        _, b = run_case(Case(CAR, "groundhook", road=spec, actuators="vertical", **extra))
        out.append((b["iso2631"]["body_z_aw"], max(b["rms"][f"tire_defl_{i}"] for i in range(1, 5))))
    (aw0, td0), (aw1, td1) = out
    assert abs(aw1 / aw0 - 1) <= 0.03 and abs(td1 / td0 - 1) <= 0.03, out


@pytest.mark.parametrize("law_name", ["skyhook", "groundhook"])
def test_exported_c_equals_the_python_law_with_the_estimator(law_name):
    """The law with its estimator states exported to C (double) and driven with the measurements it
    saw in a simulation: the simulation's commands within 1e-9, the C law's within 1e-12 of the
    Python law's (as every exported law, tests/ride/test_export_c.py)."""
    from chassiskit.ride import road as _road
    from chassiskit.ride.codegen import c as export_c, compiler, replay
    from chassiskit.ride.simulation import simulate

    if compiler.find_compiler() is None:
        pytest.skip("no C compiler (cc or $CC) on the host: the C export cannot be compiled here")
    spec = _road.RoadSpec(road_class="D", speed_kmh=60.0, duration_s=1.5, dt_s=DT, seed=3)
    w = _road.generate(spec, CAR.wheelbase)
    law = BUILDERS[law_name](MODEL, CAR, DT, {"sensors": "ecu", "actuators": "vertical"})
    limit = 500.0
    res = simulate(MODEL, w, law, force_limit=limit)
    meas = replay.recorded_measurements(MODEL, w, law, res.u)
    p, ps = replay.python_commands(law, meas, limit)
    assert replay.relative_difference(p, res.u) <= 1e-9
    code = export_c.c_code(law, precision="double", force_limit=limit)
    assert compiler.compile_warnings(code) == ""
    c, cs = compiler.run_c(code, meas)
    assert replay.relative_difference(c, p) <= 1e-12 and np.array_equal(cs, ps)
    assert np.max(np.abs(p)) > 10.0  # the law acts
