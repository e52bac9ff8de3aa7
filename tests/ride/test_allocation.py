"""Paper A's upper level against independent computations and the paper's appendix."""

import numpy as np
import pytest

from chassiskit.ride.control import printed_upper_level as al


@pytest.fixture
def P(car):
    return al.parameter_vector(car, prediction_time_s=0.5)


def test_corner_forces_solve_the_body_equations(car, P, rng):
    for _ in range(20):
        r = rng.normal(0, 0.02, 8)
        acc, g, F = np.zeros(5), np.zeros(4), np.zeros(5)
        al.predicted_accelerations(r, P, acc)
        al.force_angles(r, g)
        al.corner_forces(acc, g, P, F)
        lhs = al.body_equations(g, P) @ F
        rhs = np.array([car.sprung_mass * acc[0], car.sprung_mass * acc[1], car.pitch_inertia * acc[2],
                        car.roll_inertia * acc[3], car.yaw_inertia * acc[4]])
        np.testing.assert_allclose(lhs, rhs, rtol=1e-9, atol=1e-9 * np.abs(rhs).max())


def test_body_equations_match_geometry(car, P):
    """Row by row, the moments of Eq. 15-19 equal those of forces at the corner points (conventions)."""
    g = np.array([0.3, -0.2, 0.5, 0.1])
    F = np.array([100.0, 200.0, -50.0, 80.0, 30.0])
    x = np.array([1.5, 1.5, -2.2, -2.2])
    y = np.array([0.76, -0.76, 0.76, -0.76])
    fz, fy = F[:4] * np.cos(g), F[:4] * np.sin(g)
    # body gets +fz, +fy at the corners and -F_p at the seat (x = l_4, y = -l_3)
    expect = [fz.sum() - F[4], fy.sum(), -(x * fz).sum() - 0.35 * (-F[4]), (y * fz).sum() + (-0.55) * (-F[4]), (x * fy).sum()]
    np.testing.assert_allclose(al.body_equations(g, P) @ F, expect, rtol=1e-12)


def test_appendix_closed_form_where_consistent(P):
    """Appendix lambda_ij / lambda (l = l_f + l_r) against the numerical inverse of Eq. 15-19.

    Reference: paper A appendix, transcribed from shared/seeds/000_*.txt. Entries (2,3), (2,4),
    (3,3), (3,4), (4,4) agree exactly; (1,3) and (1,4) agree up to the sign (a printed sign error
    in row 1); (1,1) does not agree (printed typo; not used).
    """
    lf, lr, l1, l2, l3, l4 = 1.5, 2.2, 0.76, 0.76, 0.55, 0.35
    ll = lf + lr
    for g in (np.array([0.4, -0.7, 1.1, 0.2]), np.array([-1.0, 0.3, 0.6, -0.5])):
        s1, s2, s3, s4 = np.sin(g)
        c1, c2, c3, c4 = np.cos(g)
        lam = (s1 * s3 * c2 * c4 * ll * (l3 - l2) + s1 * s4 * c2 * c3 * (l2 * (lr + l4) + l1 * (l4 - lf) - ll * l3)
               + s2 * s3 * c1 * c4 * (l2 * (lf - l4) - l1 * (lr + l4) - ll * l3) + s2 * s4 * c1 * c3 * ll * (l1 + l3))
        Ai = np.linalg.inv(al.body_equations(g, P))
        exact = {(1, 3): (s3 * c4 - s4 * c3) * s1 * (lr + l4), (2, 3): (s2 * c1 - s1 * c2) * s4 * (lf - l4),
                 (3, 3): (s1 * c2 - s2 * c1) * s3 * (lf - l4), (1, 2): (s3 * c4 * (l2 - l3) + s4 * c3 * (l1 + l3)) * s1,
                 (2, 2): s1 * s4 * c2 * (l2 - l3) + s2 * s4 * c1 * (l1 + l3)}
        for (i, j), v in exact.items():
            assert Ai[i, j] == pytest.approx(v / lam, rel=1e-10)
        flipped = {(0, 3): (s3 * c4 - s4 * c3) * s2 * (lr + l4), (0, 2): s2 * s3 * c4 * (l2 - l3) + s2 * s4 * c3 * (l1 + l3)}
        for (i, j), v in flipped.items():
            assert Ai[i, j] == pytest.approx(-v / lam, rel=1e-10)


def test_singular_falls_back_to_least_squares(P):
    g = np.zeros(4)  # all forces vertical: the lateral and yaw rows vanish
    acc = np.array([0.1, 0.0, 0.02, -0.01, 0.0])
    F = np.zeros(5)
    cond = al.corner_forces(acc, g, P, F)
    assert cond > 1e10 and np.all(np.isfinite(F))
    A = al.body_equations(g, P)
    b = np.array([730 * 0.1, 0, 1230 * 0.02, 1230 * -0.01, 0])
    np.testing.assert_allclose(A @ F, b, rtol=1e-9, atol=1e-9)  # the consistent rows are met exactly


def test_predicted_accelerations_signs(P):
    """Front lower than rear -> nose-down pitch (+); left higher -> roll +; front displaced left -> yaw +."""
    acc = np.zeros(5)
    al.predicted_accelerations(np.array([-0.01, -0.01, 0.01, 0.01, 0, 0, 0, 0.0]), P, acc)
    assert acc[2] > 0 and acc[0] == pytest.approx(0.0, abs=1e-15)
    al.predicted_accelerations(np.array([0.01, -0.01, 0.01, -0.01, 0, 0, 0, 0.0]), P, acc)
    assert acc[3] > 0
    al.predicted_accelerations(np.array([0, 0, 0, 0, 0.01, 0.01, -0.01, -0.01]), P, acc)
    assert acc[4] == pytest.approx(0.2 / 0.25 * np.arctan(0.04 / 7.4), rel=1e-12)
    # Eq. 59: 0.6/3 * mean(z_e) / t_s^2
    al.predicted_accelerations(np.array([0.04, 0, 0, 0, 0, 0, 0, 0.0]), P, acc)
    assert acc[0] == pytest.approx(0.2 * 0.01 / 0.25, rel=1e-12)


def test_twin_matches_compiled(P, rng):
    r = rng.normal(0, 0.02, 8)
    a, b = np.zeros(8), np.zeros(8)
    al.upper_level(r, P, a)
    al.upper_level_py(r, P, b)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)
