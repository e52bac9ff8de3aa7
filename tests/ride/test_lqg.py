"""LQG on the ECU sensors: the Kalman filter against closed forms and independent computations, the
controller against the separation principle, and the law on the full car."""

import numpy as np
import pytest
import scipy.linalg

from chassiskit.errors import InputError
from chassiskit.ride import fullcar, road, sensors
from chassiskit.ride.control import lqg
from chassiskit.ride.control.laws import spectral_radius
from chassiskit.ride.discretize import hold_matrices
from chassiskit.study.case import Case, run_case
from chassiskit.vehicle import preset

CAR = preset("wu2014")
MODEL = fullcar.state_space(CAR)


@pytest.mark.parametrize("a, q, r", [(0.9, 1.0, 1.0), (0.999, 1e-6, 2.5e-3), (1.0, 2.0, 0.5), (0.5, 0.0, 1.0)])
def test_scalar_kalman_filter_is_the_closed_form(a, q, r):
    """x+ = a x + w, y = x + v: the Riccati equation P = a^2 P - a^2 P^2 / (P + r) + q has the
    positive root P = (q + (a^2 - 1) r + sqrt((q + (a^2 - 1) r)^2 + 4 q r)) / 2, gain M = P / (P + r)."""
    b = q + (a * a - 1.0) * r
    P_ref = 0.5 * (b + np.sqrt(b * b + 4.0 * q * r))
    M, P = lqg.kalman_gain(np.array([[a]]), np.array([[1.0]]), np.array([[q]]), np.array([[r]]))
    np.testing.assert_allclose(P[0, 0], P_ref, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(M[0, 0], P_ref / (P_ref + r), rtol=1e-9, atol=1e-15)


def _quarter_car():
    """A quarter car (250 kg body, 35 kg wheel, 16 kN/m, 1.5 kN s/m, 160 kN/m tyre) with the road
    position as a state, r' = -w0 r + w; states (zs, zu, zs', zu', r); sensors: body and wheel
    accelerometers and the travel; the actuator between body and wheel."""
    ms, mu, k, c, kt = 250.0, 35.0, 16e3, 1.5e3, 160e3
    A = np.zeros((5, 5))
    A[0, 2] = A[1, 3] = 1.0
    A[2] = [-k / ms, k / ms, -c / ms, c / ms, 0.0]
    A[3] = [k / mu, -(k + kt) / mu, c / mu, -c / mu, kt / mu]
    A[4, 4] = -lqg.ROAD_CORNER_RAD_S
    Bu = np.array([[0.0], [0.0], [1 / ms], [-1 / mu], [0.0]])
    G = np.array([[0.0], [0.0], [0.0], [0.0], [1.0]])
    C = np.vstack([A[2], A[3], [1.0, -1.0, 0.0, 0.0, 0.0]])
    R = np.diag([0.05 ** 2, 0.05 ** 2, 0.2e-3 ** 2])
    W = np.array([[lqg.road_velocity_intensity("C", 72.0)]])
    return A, Bu, G, W, C, R


def test_van_loan_process_noise_is_the_integral():
    A, Bu, G, W, _, _ = _quarter_car()
    T = 2e-3
    Phi, Gam, Qd = lqg.sampled_model(A, Bu, G, W, T)
    s = np.linspace(0.0, T, 2001)  # Simpson's rule on the defining integral
    vals = np.array([scipy.linalg.expm(A * t) @ G @ W @ G.T @ scipy.linalg.expm(A * t).T for t in s])
    wts = np.ones(s.size)
    wts[1:-1:2], wts[2:-1:2] = 4.0, 2.0
    Q_ref = np.tensordot(wts, vals, axes=1) * (s[1] - s[0]) / 3.0
    np.testing.assert_allclose(Qd, Q_ref, rtol=1e-8, atol=1e-12 * np.max(np.abs(Q_ref)))
    np.testing.assert_allclose(Phi, scipy.linalg.expm(A * T), rtol=1e-12)
    np.testing.assert_allclose(Gam, hold_matrices(A, Bu, T)[1], rtol=1e-10, atol=1e-18)


def test_quarter_car_filter_is_optimal_and_its_covariance_is_measured():
    """The filter's predicted error covariance P: (1) the steady state of the error recursion with its own
    gain, a Lyapunov equation (P = (Phi - Phi M C) P (.)' + Qd + Phi M R M' Phi'); (2) any other gain gives a
    larger error (optimality); (3) the error of the filter run on a simulated quarter car has that
    covariance (Monte Carlo, 200000 steps)."""
    A, Bu, G, W, C, R = _quarter_car()
    T = 1e-3
    Phi, _, Qd = lqg.sampled_model(A, Bu, G, W, T)
    M, P = lqg.kalman_gain(Phi, C, Qd, R)

    def error_cov(Mx):
        L = Phi - Phi @ Mx @ C
        return scipy.linalg.solve_discrete_lyapunov(L, Qd + Phi @ Mx @ R @ Mx.T @ Phi.T)

    np.testing.assert_allclose(error_cov(M), P, rtol=1e-6, atol=1e-9 * np.max(np.abs(P)))
    rng = np.random.default_rng(11)
    for _ in range(5):
        dM = rng.standard_normal(M.shape) * 0.05 * np.abs(M).max(axis=0, keepdims=True)
        assert np.trace(error_cov(M + dM) - P) > 0
    n = 200_000
    Lq = np.linalg.cholesky(Qd + 1e-30 * np.eye(5))
    x, xp = np.zeros(5), np.zeros(5)
    errs = np.zeros((n, 5))
    v = rng.standard_normal((n, 3)) * np.sqrt(np.diag(R))
    w = rng.standard_normal((n, 5)) @ Lq.T
    for k in range(n):
        errs[k] = x - xp
        y = C @ x + v[k]
        xf = xp + M @ (y - C @ xp)
        xp = Phi @ xf
        x = Phi @ x + w[k]
    E = errs[20_000:]
    travel = E[:, 0] - E[:, 1]
    # 180000 correlated samples: the travel error decorrelates within ~50 steps, so ~3600 independent ones
    # and a variance good to ~2.4 %; 8 % is 3.3 of those
    np.testing.assert_allclose(np.var(travel), P[0, 0] + P[1, 1] - 2 * P[0, 1], rtol=0.08)


@pytest.mark.parametrize("actuators", ["vertical", "all"])
def test_lqg_closed_loop_is_the_regulator_and_the_filter(actuators):
    """Separation: the closed loop of the LQG law on the full car (built here from the law's matrices,
    the accelerometers reading the force applied before the instant) has exactly the regulator's
    eigenvalues, the filter's, and zeros (the previous command, known to the law)."""
    dt = 1e-3
    law = Case(CAR, "lqg", actuators=actuators).law(MODEL, dt)[0]
    used = [0, 1, 2, 3] if actuators == "vertical" else list(range(8))
    assert law.measurements == sensors.signals("ecu", lateral=actuators == "all")
    assert not np.any(law.Cc[4:]) if actuators == "vertical" else True
    Cm, Dm = MODEL.signal_rows(law.measurements)
    Ad, Bu, _ = hold_matrices(MODEL.A, MODEL.B[:, :8], dt)
    Bu, Dmu = Bu[:, used], Dm[:, used]
    Cc, Dc = law.Cc[used], law.Dc[used]
    nx, nc, nu = Ad.shape[0], law.Ac.shape[0], len(used)
    # z = [x, xc, ua]: m = Cm x + Dmu ua, u = Cc xc + Dc m
    Mx, Mu = Cm, Dmu
    U = np.hstack([Dc @ Mx, Cc, Dc @ Mu])
    top = np.hstack([Ad, np.zeros((nx, nc + nu))]) + Bu @ U
    mid = np.hstack([law.Bc @ Mx, law.Ac, law.Bc @ Mu])
    cl = np.vstack([top, mid, U])
    got = np.linalg.eigvals(cl)
    d = lqg.design(CAR, dt, **({} if actuators == "all" else {"actuators": actuators}))
    from chassiskit.ride.control.lqr import fullcar_sampled

    reg = fullcar_sampled(CAR, dt, 0.0, **({} if actuators == "all" else {"actuators": actuators}))
    want = np.concatenate([np.linalg.eigvals(reg.Ad - reg.Bd @ reg.Kx),
                           np.linalg.eigvals(d["Phi"] - d["Phi"] @ d["M"] @ d["C"]), np.zeros(nu)])
    assert got.size == want.size + nu
    # each expected eigenvalue is one of the closed loop's (the extra nu: the plant's unused past force, 0)
    dist = np.abs(got[None, :] - want[:, None]).min(axis=1)
    assert np.max(dist) < 1e-6
    rho = spectral_radius(law, MODEL)
    np.testing.assert_allclose(rho, np.max(np.abs(got)), rtol=1e-9)
    assert rho < 1.0


def test_lqg_on_a_road_with_noise():
    """On wu2014, class C at 90 km/h, 20 s, with sensor noise: body and seat a_w below passive at travel
    and tyre deflection within 1.1x passive (measured 0.960x / 0.824x, travel 0.92x)."""
    spec = road.RoadSpec(road_class="C", speed_kmh=90.0, duration_s=20.0, seed=1)
    _, passive = run_case(Case(CAR, "passive", road=spec))
    res, body = run_case(Case(CAR, "lqg", road=spec, actuators="vertical", sensor_noise=True))
    _, clean = run_case(Case(CAR, "lqg", road=spec, actuators="vertical"))
    ratio = lambda b, k: b["iso2631"][k] / passive["iso2631"][k]  # noqa: E731
    assert ratio(body, "body_z_aw") < 0.98 and ratio(body, "seat_z_aw") < 0.9
    for ch in ("susp_travel", "tire_defl"):
        worst = lambda b: max(b["rms"][f"{ch}_{i}"] for i in range(1, 5))  # noqa: E731
        assert worst(body) <= 1.1 * worst(passive)
    assert body["closed_loop_spectral_radius"] < 1.0
    assert body["iso2631"]["body_z_aw"] != clean["iso2631"]["body_z_aw"]  # the noise enters
    assert abs(body["iso2631"]["body_z_aw"] / clean["iso2631"]["body_z_aw"] - 1) < 0.01  # and costs little here
    assert np.all(res.inputs[4:] == 0.0)


def test_lqg_refuses_what_it_is_not_designed_for():
    with pytest.raises(InputError) as e:
        Case(CAR, "lqg", latency_s=0.001).law(MODEL, 1e-3)
    assert e.value.where == "latency_s"
    with pytest.raises(InputError) as e:
        Case(CAR, "lqg", sensors="full").law(MODEL, 1e-3)
    assert e.value.where == "sensors" and "reads ecu" in str(e.value)
    with pytest.raises(InputError) as e:
        Case(CAR, "lqg", controller_options={"road_class": "Z"})
    assert e.value.where == "controller_options.road_class"


def test_exported_c_equals_the_python_law_observer_inside():
    """The LQG law exported to C (double), driven with the measurements it saw in a simulation (class D,
    1.5 s, 300 N limit: it clips in part of the run), gives the Python law's commands within 1e-9 of the
    largest force (as tests/ride/test_export_c.py does for the other laws)."""
    from chassiskit.ride.codegen import c as export_c, compiler, replay

    if compiler.find_compiler() is None:
        pytest.skip("no C compiler (cc or $CC) on the host: the C export cannot be compiled here")
    dt, limit = 1e-3, 300.0
    law = Case(CAR, "lqg", actuators="vertical").law(MODEL, dt)[0]
    spec = road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60.0, duration_s=1.5, dt_s=dt, seed=3)
    w = road.generate(spec, CAR.wheelbase)
    from chassiskit.ride.simulation import simulate

    res = simulate(MODEL, w, law, force_limit=limit)
    meas = replay.recorded_measurements(MODEL, w, law, res.inputs.T)
    p, ps = replay.python_commands(law, meas, limit)
    assert replay.relative_difference(p, res.inputs.T) <= 1e-9  # the recorded measurements are what the law saw
    code = export_c.c_code(law, precision="double", force_limit=limit)
    c, cs = compiler.run_c(code, meas)
    assert replay.relative_difference(c, p) <= 1e-9
    assert np.array_equal(cs, ps) and 0.0 < np.mean(ps) < 1.0
    assert len(code.measurements) == 12
