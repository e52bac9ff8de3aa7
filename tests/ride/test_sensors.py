"""Production sensors: the accelerometer signals, the sensor sets, the sensor noise and how the
engine runs it, and the closed-loop check of laws on force-dependent measurements."""

import numpy as np
import pytest

from chassiskit.conventions import GLOSSARY
from chassiskit.errors import InputError
from chassiskit.ride import fullcar, sensors
from chassiskit.ride.control.laws import lti_law, spectral_radius, static_law
from chassiskit.ride.discretize import hold_matrices
from chassiskit.ride.road import RoadSpec, WheelInput
from chassiskit.ride.simulation import simulate
from chassiskit.study.case import Case, run_case
from chassiskit.vehicle import preset

CAR = preset("wu2014")
MODEL = fullcar.state_space(CAR)
N_DOF = len(fullcar.DOF)


@pytest.mark.parametrize("corner", [1, 2, 3, 4])
def test_accelerations_are_the_derivatives_of_the_velocities(corner):
    """``body_z_acc_i`` = d/dt ``body_z_vel_i`` and ``wheel_z_acc_i`` = d/dt ``zu_i_dot``: with
    ``v = c x``, ``dv/dt = c A x + c B [u; r]`` (the rows read from the velocity signals)."""
    for acc, vel in ((f"body_z_acc_{corner}", f"body_z_vel_{corner}"), (f"body_y_acc_{corner}", f"body_y_vel_{corner}"),
                     (f"wheel_z_acc_{corner}", f"zu_{corner}_dot")):
        (ca,), (da,) = MODEL.signal_rows([acc])
        (cv,), (dv,) = MODEL.signal_rows([vel])
        assert not np.any(dv)
        np.testing.assert_allclose(ca, cv @ MODEL.A, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(da, cv @ MODEL.B, rtol=1e-12, atol=1e-12)


def test_body_accelerometer_reads_a_force_as_rigid_body_motion():
    """A force F on fz_1 alone, the car at rest: the body point of corner 1 accelerates by
    F (1/m_c + x_1^2/I_y + y_1^2/I_x) (a rigid body's point mobility; x_1 = l_f, y_1 = l_1 on
    wu2014, pitch and roll signs cancelling in the squares), the wheel by -F/m_u."""
    (d,) = MODEL.signal_rows(["body_z_acc_1"])[1]
    (dw,) = MODEL.signal_rows(["wheel_z_acc_1"])[1]
    m, Ix, Iy = CAR.sprung_mass, CAR.roll_inertia, CAR.pitch_inertia
    x, y = CAR.corner_positions()
    x1, y1 = x[0], y[0]
    np.testing.assert_allclose(d[0], 1 / m + x1 ** 2 / Iy + y1 ** 2 / Ix, rtol=1e-9)
    np.testing.assert_allclose(dw[0], -1 / CAR.corner("unsprung_mass")[0], rtol=1e-9)


def test_sensor_sets_are_signals_of_the_model_in_the_glossary():
    for name in sensors.SENSOR_SETS:
        for lateral in (False, True):
            names = sensors.signals(name, lateral)
            assert len(set(names)) == len(names)
            MODEL.signal_rows(names)  # every one a signal of the model
    ecu = sensors.signals("ecu", lateral=False)
    assert len(ecu) == 12 and len(sensors.signals("ecu")) == 20
    for m in sensors.signals("ecu"):
        assert GLOSSARY[m].unit == ("m/s^2" if "_acc_" in m else "m")
    with pytest.raises(InputError) as e:
        sensors.signals("eccu")
    assert e.value.where == "sensors" and "ecu" in str(e.value)


def test_noise_levels_seed_and_stream():
    names = sensors.signals("ecu", lateral=False)
    N = sensors.measurement_noise(names, 40000, seed=7)
    std = N.std(axis=0)
    # 40000 samples: the std of a std estimate is 1/sqrt(2 n) = 0.35 %; 2 % is 5.6 of those
    np.testing.assert_allclose(std[:8], 0.05, rtol=0.02)
    np.testing.assert_allclose(std[8:], 0.2e-3, rtol=0.02)
    assert np.max(np.abs(np.corrcoef(N.T) - np.eye(12))) < 0.03  # independent sensors (4/sqrt(n) = 0.02)
    np.testing.assert_array_equal(N, sensors.measurement_noise(names, 40000, seed=7))
    assert not np.array_equal(N, sensors.measurement_noise(names, 40000, seed=8))
    with pytest.raises(InputError) as e:
        sensors.measurement_noise(["body_z_vel_1"], 10, 1)
    assert e.value.where == "sensor_noise"


def _ecu_law(period_s):
    """A dynamic law on the ECU signals: per corner, a first-order low-pass of the body acceleration
    (pole 0.9 per period) and a travel feedback; commands on fz_1..fz_4."""
    names = sensors.signals("ecu", lateral=False)
    Ad = 0.9 * np.eye(4)
    Bd = np.zeros((4, 12))
    Bd[np.arange(4), np.arange(4)] = 1.0
    Cd = -40.0 * np.eye(4)
    Dd = np.zeros((4, 12))
    Dd[np.arange(4), 8 + np.arange(4)] = -2000.0
    return lti_law("ecu_test", names, range(4), Ad, Bd, Cd, Dd, period_s)


def _reference_run(law, x0, n, dt, every, noise):
    """The closed loop stepped here directly (plant held over each step, no road): at each control
    instant ``m = Cm x + Dmu u_applied + noise``, then the law, then its command applied."""
    Cm, Dm = MODEL.signal_rows(law.measurements)
    Ad, Bu, _ = hold_matrices(MODEL.A, MODEL.B[:, :8], dt)
    x, xc, u = x0.copy(), np.zeros(law.Ac.shape[0]), np.zeros(8)
    U = np.zeros((n, 8))
    for k in range(n):
        if k % every == 0:
            m = Cm @ x + Dm[:, :8] @ u + noise[k // every]
            u = law.Cc @ xc + law.Dc @ m
            xc = law.Ac @ xc + law.Bc @ m
        U[k] = u
        x = Ad @ x + Bu @ u
    return U


@pytest.mark.parametrize("kernel", ["numba", "numpy"])
def test_noise_runs_as_if_added_to_the_measurements(kernel):
    dt, every, n = 1e-3, 2, 600
    law = _ecu_law(every * dt)
    t = np.arange(n) * dt
    road = WheelInput(t, np.zeros((n, 4)), np.zeros((n, 4)))
    x0 = np.zeros(2 * N_DOF)
    x0[0] = 0.01
    noise = sensors.measurement_noise(law.measurements, n // every, seed=3)
    res = simulate(MODEL, road, law, force_limit=np.inf, start=x0, kernel=kernel, measurement_noise=noise)
    ref = _reference_run(law, x0, n, dt, every, noise)
    np.testing.assert_allclose(res.inputs.T, ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(ref)))
    clean = simulate(MODEL, road, law, force_limit=np.inf, start=x0, kernel=kernel)
    assert np.max(np.abs(res.inputs.T - clean.inputs.T)) > 1.0  # the noise acts (0.2 mm at 2000 N/m alone is 0.4 N rms)
    zero = simulate(MODEL, road, law, force_limit=np.inf, start=x0, kernel=kernel,
                    measurement_noise=np.zeros_like(noise))
    np.testing.assert_array_equal(zero.inputs.T, clean.inputs.T)
    with pytest.raises(InputError) as e:
        simulate(MODEL, road, law, start=x0, kernel=kernel, measurement_noise=noise[:-1])
    assert e.value.where == "measurement_noise"


@pytest.mark.parametrize("latency_s", [0.0, 0.001, 0.002, 0.003])
def test_spectral_radius_with_accelerometers_is_the_growth_of_the_run(latency_s):
    """A law feeding the body accelerations back hard is unstable through the force it reads back
    (the accelerometer sees the force applied before the instant); the linear check's radius is the
    growth per period of the simulated run (the same kernel convention, measured independently)."""
    dt, every, n = 1e-3, 2, 3000
    meas = [f"body_z_acc_{i}" for i in range(1, 5)]
    law = static_law("acc", meas, {(i, m): -100.0 for i, m in enumerate(meas)}, every * dt)
    rho = spectral_radius(law, MODEL, latency_s)
    assert rho > 1.0
    x0 = np.zeros(2 * N_DOF)
    x0[0] = 1e-6
    t = np.arange(n) * dt
    res = simulate(MODEL, WheelInput(t, np.zeros((n, 4)), np.zeros((n, 4))), law, force_limit=np.inf,
                   latency_s=latency_s, start=x0)
    u = np.abs(res.inputs.T[:, 0])
    a, b = np.max(u[1000:1200]), np.max(u[2600:2800])
    # the growth read from window maxima of a growing oscillation (a second mode not quite gone) is good to
    # ~2e-4; reading the force of another instant (the command itself, or one period older) moves the
    # radius by 5-10 % (1.127 / 1.181 / 1.061 at 0 / 1 / 2 ms)
    np.testing.assert_allclose((b / a) ** (every / 1600), rho, rtol=1e-3)
    gentle = static_law("acc", meas, {(i, m): -20.0 for i, m in enumerate(meas)}, every * dt)
    assert spectral_radius(gentle, MODEL, latency_s) < 1.0


def test_case_sensors_and_noise_are_checked():
    with pytest.raises(InputError) as e:
        Case(CAR, "passive", sensors="ecu").law(MODEL, 1e-3)
    assert e.value.where == "sensors" and "its own signals" in str(e.value)
    with pytest.raises(InputError) as e:
        Case(CAR, "lqr", sensors="ecu").law(MODEL, 1e-3)
    assert e.value.where == "sensors" and "reads full" in str(e.value)
    assert Case(CAR, "lqr", sensors="full").law(MODEL, 1e-3)[0].measurements == sensors.signals("full")
    with pytest.raises(InputError) as e:
        Case(CAR, "lqr", sensors="ful")
    assert e.value.where == "sensors"
    spec = RoadSpec(road_class="C", speed_kmh=60.0, duration_s=0.5, seed=1)
    with pytest.raises(InputError) as e:  # the full state has no documented sensor noise
        run_case(Case(CAR, "lqr", road=spec, sensor_noise=True))
    assert e.value.where == "sensor_noise"


def test_cli_sensors(capsys):
    from chassiskit.cli import main

    code = main(["ride", "simulate", "--road-class", "C", "--duration-s", "0.5", "--controller", "hierarchical",
                 "--sensors", "ecu"])
    err = capsys.readouterr().err
    assert code == 2 and "--sensors" in err and len(err.strip().splitlines()) == 1
    code = main(["ride", "simulate", "--road-class", "C", "--duration-s", "0.5", "--controller", "lqr",
                 "--sensor-noise", "maybe"])
    err = capsys.readouterr().err
    assert code == 2 and "--sensor-noise" in err and "on or off" in err


def test_accelerometers_read_the_nonlinear_forces():
    """On a car with nonlinear elements (here tyre lift-off and bump stops), the elements' forces enter an
    accelerometer as they enter the accelerations at the CG: the body point's row is the CG's heave,
    pitch and roll rows combined as the point moves with them (its velocity row), the wheel's one over
    the unsprung mass in that corner's suspension and tyre forces only."""
    from dataclasses import replace

    car = replace(CAR, tire_lift_off=True, bump_stop_clearance_m=0.05, bump_stop_stiffness=2e5)
    model = fullcar.state_space(car)
    (cv,), _ = model.signal_rows(["body_z_vel_1"])
    rows = model.nonlinear_feedthrough(["body_z_acc", "body_pitch_acc", "body_roll_acc", "body_z_acc_1", "wheel_z_acc_1",
                                        "susp_travel_1"])
    coef = {d: cv[N_DOF + fullcar.DOF.index(d)] for d in ("zc", "pitch", "roll")}
    np.testing.assert_allclose(rows[3], coef["zc"] * rows[0] + coef["pitch"] * rows[1] + coef["roll"] * rows[2],
                               rtol=1e-12, atol=1e-15)
    assert np.any(rows[3] != 0)
    wheel = rows[4]
    mu = car.corner("unsprung_mass")[0]
    np.testing.assert_allclose(np.abs(wheel[[0, 4]]), 1.0 / mu, rtol=1e-12)
    assert not np.any(np.delete(wheel, [0, 4]))
    assert not np.any(rows[5])  # a travel reads no force
    assert not np.any(MODEL.nonlinear_feedthrough(["body_z_acc_1"]))  # the linear car has none
