"""LQR designed for a control period and latency (chassiskit.ride.control.sampled_lqr).

References: a scalar plant whose sampled cost and discrete Riccati solution are closed forms;
the cost of a trajectory integrated apart on a fine grid; the continuous LQR as the period
goes to 0; the closed loop built independently from the kernel law and the ZOH plant.
"""

import control
import numpy as np
import pytest
from scipy.linalg import expm

from chassiskit import vehicle
from chassiskit.ride import fullcar
from chassiskit.ride.control import hierarchical, lqr, sampled, sampled_lqr
from chassiskit.ride.control.laws import spectral_radius
from chassiskit.ride.control.registry import BUILDERS
from chassiskit.ride.quartercar import split


def test_scalar_plant_matches_the_closed_form_cost_and_riccati_solution():
    # x' = a x + b u, J = int q x^2 + r u^2 dt, u held over T: closed forms of Qd, Nd, Rd by integrating
    # x(s) = e^(a s) x0 + b (e^(a s) - 1) / a v, then the scalar DARE's positive root
    a, b, q, r, T = -1.3, 2.0, 4.0, 0.5, 0.1
    e1, e2 = (np.exp(a * T) - 1) / a, (np.exp(2 * a * T) - 1) / (2 * a)
    Qd = q * e2
    Nd = q * (b / a) * (e2 - e1)
    Rd = q * (b / a) ** 2 * (e2 - 2 * e1 + T) + r * T
    Ad, Bd = np.exp(a * T), b * e1
    c2, c1, c0 = Bd ** 2, Rd - Ad ** 2 * Rd - Qd * Bd ** 2 + 2 * Ad * Bd * Nd, -(Qd * Rd - Nd ** 2)
    P = (-c1 + np.sqrt(c1 ** 2 - 4 * c2 * c0)) / (2 * c2)
    K = (Bd * P * Ad + Nd) / (Rd + Bd ** 2 * P)

    d = sampled_lqr.design([[a]], [[b]], [[q]], [[r]], [[0.0]], T)
    assert d.Qd[0, 0] == pytest.approx(Qd, rel=1e-10)
    assert d.Nd[0, 0] == pytest.approx(Nd, rel=1e-10)
    assert d.Rd[0, 0] == pytest.approx(Rd, rel=1e-10)
    assert d.Ad[0, 0] == pytest.approx(Ad, rel=1e-12) and d.Bd[0, 0] == pytest.approx(Bd, rel=1e-12)
    assert d.Kx[0, 0] == pytest.approx(K, rel=1e-8)
    assert d.closed_loop_radius == pytest.approx(abs(Ad - Bd * K), rel=1e-8)


@pytest.mark.parametrize("period, latency", [(0.01, 0.0), (0.01, 0.004), (0.01, 0.01), (0.01, 0.023)])
def test_sampled_cost_is_the_integral_of_the_continuous_cost_over_the_delayed_loop(period, latency):
    rng = np.random.default_rng(3)
    n, m = 3, 2
    A = rng.normal(size=(n, n)) - 2 * np.eye(n)
    B = rng.normal(size=(n, m))
    L = rng.normal(size=(n + m, n + m))
    Qc = L @ L.T + 0.1 * np.eye(n + m)  # [[Q, N], [N', R]] positive definite
    Q, N, R = Qc[:n, :n], Qc[:n, n:], Qc[n:, n:]
    Ad, Bd, Qd, Rd, Nd, n_past = sampled_lqr.sampled_cost(A, B, Q, R, N, period, latency)
    K = 12
    u = rng.normal(size=(K, m))
    xi = np.concatenate([rng.normal(size=n), rng.normal(size=n_past * m)])
    # the discrete side: propagate the augmented state and sum its quadratic cost
    H = np.block([[Qd, Nd], [Nd.T, Rd]])
    J_d, z = 0.0, xi.copy()
    for k in range(K):
        v = np.concatenate([z, u[k]])
        J_d += v @ H @ v
        z = Ad @ z + Bd @ u[k]
    # the continuous side, apart: the force actually applied at time t, a fine exact step, Simpson's rule
    past = [xi[n + j * m: n + (j + 1) * m] for j in range(n_past)]  # u[-1], u[-2], ...
    cmd = lambda k: u[k] if k >= 0 else past[-k - 1]
    applied = lambda t: cmd(int(np.floor((t - latency) / period + 1e-9)))
    h = period / 400
    F = np.block([[A, B], [np.zeros((m, n + m))]])
    E_half, E_full = expm(F * h / 2)[:n], expm(F * h)[:n]
    x, J_c = xi[:n].copy(), 0.0
    for k in range(K):
        for j in range(400):
            f = applied(k * period + (j + 0.5) * h)  # constant on the sub-step (the grid meets every switch)
            xs = [x, E_half @ np.concatenate([x, f]), E_full @ np.concatenate([x, f])]
            g = [np.concatenate([s, f]) @ Qc @ np.concatenate([s, f]) for s in xs]
            J_c += h / 6 * (g[0] + 4 * g[1] + g[2])
            x = xs[2]
    assert J_d == pytest.approx(J_c, rel=1e-6)
    assert z[:n] == pytest.approx(x, rel=1e-9, abs=1e-12)


def test_sampled_plant_is_the_zoh_plant_with_the_delay():
    rng = np.random.default_rng(5)
    A, B = rng.normal(size=(4, 4)) - np.eye(4), rng.normal(size=(4, 2))
    Z = np.zeros((2, 2))
    for latency in (0.0, 0.003, 0.02, 0.027):
        Ad, Bd, *_ = sampled_lqr.sampled_cost(A, B, np.eye(4), np.eye(2), np.zeros((4, 2)), 0.01, latency)
        G = sampled.zoh_plant(control.ss(A, B, np.zeros((1, 4)), np.zeros((1, 2))), 0.01, 2, latency)
        assert Ad == pytest.approx(np.asarray(G.A), abs=1e-12)
        assert Bd == pytest.approx(np.asarray(G.B), abs=1e-12)


def test_short_period_gain_tends_to_the_continuous_gain():
    qc = split(vehicle.preset("wu2014"))[0][0]
    K = lqr.quarter_car_gain(qc)
    err = {T: np.max(np.abs(lqr.quarter_car_sampled(qc, T).Kx - K) / np.abs(K)) for T in (1e-4, 1e-5, 1e-6)}
    # first order in the period (the held input's cost), the tyre-deflection gain the most sensitive
    # (measured: 7.4 % at 0.1 ms, 74 % at 1 ms)
    assert err[1e-5] / err[1e-4] == pytest.approx(0.1, rel=0.02)
    assert err[1e-6] / err[1e-5] == pytest.approx(0.1, rel=0.02)
    assert err[1e-6] < 1e-3


@pytest.fixture(scope="module")
def car():
    return vehicle.preset("wu2014")


@pytest.mark.parametrize("period, latency", [(0.04, 0.0), (0.04, 0.04), (0.02, 0.02), (0.012, 0.005)])
def test_sampled_full_car_lqr_is_stable_where_the_continuous_gain_is_not(car, period, latency):
    model = fullcar.state_space(car)
    d = lqr.fullcar_sampled(car, period, latency)
    law = BUILDERS["lqr"](model, car, 0.001, {"control_period_s": period, "latency_s": latency})
    assert law.info["design"] == "sampled"
    # the kernel law closed on the ZOH plant (built apart) has the design's own closed-loop poles
    rho = spectral_radius(law, model, latency)
    assert rho == pytest.approx(d.closed_loop_radius, rel=1e-9)
    assert rho < 1.0
    if (period, latency) in ((0.04, 0.0), (0.02, 0.02)):
        # the continuous gain applied at these timings: unstable (measured 1.176 and 1.081)
        assert spectral_radius(lqr.law(car, period), model, latency) > 1.05


def test_auto_hierarchical_lqr_is_checked_under_the_upper_level(car):
    """Local LQRs made for 12 ms / 12 ms are not stable under the body upper level's warp gain 3
    (measured radius 1.013); design="auto" checks the law on the car and uses the continuous gains,
    which are (0.987)."""
    model = fullcar.state_space(car)
    opts = {"control_period_s": 0.012, "latency_s": 0.012, "strategy": "lqr"}
    sampled_law = BUILDERS["hierarchical"](model, car, 0.001, dict(opts, design="sampled"))
    assert spectral_radius(sampled_law, model, 0.012) == pytest.approx(1.013, abs=2e-3)
    auto = BUILDERS["hierarchical"](model, car, 0.001, dict(opts))
    assert "unstable on the car" in auto.info["design_note"]
    assert spectral_radius(auto, model, 0.012) == pytest.approx(0.987, abs=2e-3)


def test_sampled_local_lqr_runs_in_the_hierarchical_law(car):
    model = fullcar.state_space(car)
    opts = {"control_period_s": 0.02, "latency_s": 0.02, "strategy": "lqr", "upper_level": "off"}
    law = BUILDERS["hierarchical"](model, car, 0.001, opts)
    assert law.Ac.shape[0] == 8  # one past command per quarter car
    assert spectral_radius(law, model, 0.02) < 1.0
