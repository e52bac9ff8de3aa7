"""The well-posed upper level: the reference body (closed forms) and its composition with the local laws."""

import numpy as np
import pytest
from scipy.signal import dlsim

from chassiskit.ride import fullcar
from chassiskit.ride.control import laws, reference
from chassiskit.ride.control.laws import lti_law, static_law


def test_reference_body_heave_in_closed_form(symmetric_car):
    """Equal corner shares: heave is one mode, w = sqrt(4 k_ser / m_c), damping ratio exactly zeta."""
    car, zeta = symmetric_car, 0.7
    A, B, C = reference.reference_body(car, zeta)
    k_ser = car.susp_stiffness_z * car.tire_stiffness_z / (car.susp_stiffness_z + car.tire_stiffness_z)
    wn = np.sqrt(4 * k_ser / car.sprung_mass)
    lam = np.linalg.eigvals(A)
    want = wn * (-zeta + 1j * np.sqrt(1 - zeta ** 2))
    assert np.min(np.abs(lam - want)) < 1e-9 * wn


def test_reference_body_statics_and_kinematics(car):
    """A uniform 10 mm lift of all four wheels: the body rises 10 mm, no rotation; targets are velocities, 0 at rest.
    A pitch rate alone gives the corner targets -x_i * theta' (conventions: pitch nose-down)."""
    A, B, C = reference.reference_body(car)
    r = np.r_[np.full(4, 0.01), np.zeros(4)]
    x = np.linalg.solve(A, -B @ r)
    np.testing.assert_allclose(x[:5], [0.01, 0, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(C @ x, 0.0, atol=1e-15)
    q_dot = np.zeros(10)
    q_dot[5 + 2] = 0.1  # pitch rate
    np.testing.assert_allclose((C @ q_dot)[:4], -0.1 * np.array([1.5, 1.5, -2.2, -2.2]), rtol=1e-12)


def _composition_check(law, car, rng):
    """Independent: the local law run (dlsim) on m - S v*, with v* from dlsim of the reference alone."""
    comp = reference.with_reference(law, car, 0.7)
    assert comp.measurements == law.measurements + reference.ROAD
    n, nm = 400, len(law.measurements)
    m = rng.normal(size=(n, nm))
    w = rng.normal(size=(n, 8)) * 0.01
    Ar, Br, Cr = reference.discrete_reference(car, law.period_s, 0.7)
    _, v_star, _ = dlsim((Ar, Br, Cr, np.zeros((8, 8)), law.period_s), w)
    m_eff = m.copy()
    for t, sig in enumerate(reference.TRACKED):
        if sig in law.measurements:
            m_eff[:, law.measurements.index(sig)] -= v_star[:, t]
    ref = _run(law, m_eff)
    got = _run(comp, np.hstack([m, w]))
    np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())
    return comp


def _run(law, M):
    xc = np.zeros(law.Ac.shape[0])
    out = []
    for mk in M:
        out.append(law.Cc @ xc + law.Dc @ mk)
        xc = law.Ac @ xc + law.Bc @ mk
    return np.array(out)


def test_with_reference_static_law(car, rng):
    meas = ("body_z_vel_1", "susp_travel_1", "body_y_vel_3")
    law = static_law("s", meas, {(0, "body_z_vel_1"): -2000.0, (0, "susp_travel_1"): 5e3, (6, "body_y_vel_3"): -300.0}, 0.002)
    _composition_check(law, car, rng)


def test_with_reference_dynamic_law_keeps_the_local_poles(car, rng):
    meas = ("susp_travel_2", "body_z_vel_2")
    Ad = np.array([[0.9, 0.05], [-0.05, 0.9]])
    law = lti_law("d", meas, [1], Ad, rng.normal(size=(2, 2)), rng.normal(size=(1, 2)) * 100, np.array([[1e3, -2e3]]), 0.001)
    comp = _composition_check(law, car, rng)
    model = fullcar.state_space(car)
    Ar, _, _ = reference.discrete_reference(car, 0.001, 0.7)
    # block triangular: the closed loop's spectral radius is the local loop's or the reference's own
    want = max(laws.spectral_radius(law, model), np.abs(np.linalg.eigvals(Ar)).max())
    assert laws.spectral_radius(comp, model) == pytest.approx(want, rel=1e-9)
