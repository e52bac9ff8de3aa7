"""Tests of chassiskit.ride.control.hinf: verified H-infinity synthesis on the quarter car.

Plant: one corner of paper A (Table 1): sprung mass 730/4 = 182.5 kg, unsprung 40 kg,
k_s = 19000 N/m, c_s = 1300 N s/m, k_t = 175500 N/m; road velocity in; body acceleration
weighted 0.6, travel / 0.1 m, tyre deflection / 0.02 m, force / 2000 N out; travel and body
velocity measured with 1e-3 noise.

Reference values and their sources:
* invariant-point lower bound 0.6 sqrt(k_t m_u) / m_s = 8.7108 (closed form, derived in
  :func:`wheel_hop_invariant_bound`);
* closed-loop norms recomputed with python-control's ``lft`` and SLICOT AB13DD
  (``control.linfnorm``), independent of chassiskit's closed loop and norm code;
* Tustin / ZOH closed forms for a first-order controller.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from chassiskit.errors import InputError, SynthesisError
from chassiskit.ride.control.hinf import (
    closed_loop,
    discretize_controller,
    generalized_plant,
    quarter_car_generalized_plant,
    quarter_car_road_velocity_model,
    synthesize_hinf,
    wheel_hop_invariant_bound,
)
from chassiskit.ride.control.norms import hinf_norm

MS, MU, KS, CS, KT = 730.0 / 4, 40.0, 19000.0, 1300.0, 175500.0
W_ACC = 0.6
#: Closed form: W * sqrt(k_t m_u) / m_s (see wheel_hop_invariant_bound).
BOUND = W_ACC * np.sqrt(KT * MU) / MS
W1 = np.sqrt(KT / MU)


@pytest.fixture(scope="module")
def plant():
    return quarter_car_generalized_plant(MS, MU, KS, CS, KT, body_acc_weight=W_ACC)


@pytest.fixture(scope="module")
def raw_hinfsyn(plant):
    """What a user gets from python-control directly: (K, CL, gamma, rcond)."""
    return control.hinfsyn(plant, 2, 1)


@pytest.fixture(scope="module")
def design(plant):
    return synthesize_hinf(plant, 2, 1, name="quarter car (paper A)")


def independent_norm(plant, K):
    """Closed-loop norm via control.lft (positive feedback) and SLICOT AB13DD."""
    cl = plant.lft(K, 1, 2)
    assert np.max(np.linalg.eigvals(cl.A).real) < 0
    return control.linfnorm(cl, tol=1e-10)[0]


# ---------------------------------------------------------------------------- plant physics

def test_invariant_point_body_acceleration_is_independent_of_the_force():
    G = quarter_car_road_velocity_model(MS, MU, KS, CS, KT)
    H = G(1j * W1, squeeze=False)     # outputs x inputs [road_vel, force]
    # Closed form: body acc per road velocity at w1 = sqrt(k_t m_u) / m_s (= 14.518 1/s).
    assert abs(H[0, 0]) == pytest.approx(np.sqrt(KT * MU) / MS, rel=1e-9)
    # ...and the force-to-body-acceleration transfer has a zero there (same derivation).
    assert abs(H[0, 1]) == pytest.approx(0.0, abs=1e-12 / MS)
    # Static checks (closed form): a constant force f deflects the suspension by f / k_s.
    assert G(0, squeeze=False)[1, 1].real == pytest.approx(1.0 / KS, rel=1e-12)


def test_invariant_bound_closed_form_and_passive_car_respects_it(plant):
    bound, w1 = wheel_hop_invariant_bound(MS, MU, KT, W_ACC)
    assert bound == pytest.approx(8.7108, abs=5e-5)       # 0.6 * sqrt(175500 * 40) / 182.5
    assert bound == pytest.approx(BOUND, rel=1e-12)
    assert w1 == pytest.approx(W1, rel=1e-12)
    # Any stabilising controller obeys it, the passive car (K = 0, z from the road and noise)
    # included: its norm is above the bound.
    passive = control.ss(plant.A, plant.B[:, :3], plant.C[:4], plant.D[:4, :3])
    assert hinf_norm(passive)[0] >= BOUND * (1 - 1e-9)


def test_generalized_plant_meets_sb10_rank_assumptions(plant):
    assert (plant.nstates, plant.ninputs, plant.noutputs) == (4, 4, 6)
    D12, D21 = plant.D[:4, 3:], plant.D[4:, :3]
    assert np.linalg.matrix_rank(D12) == 1 and np.linalg.matrix_rank(D21) == 2
    # Force weight 1/2000 N and acceleration weight * 1/m_s appear in D12 (closed form).
    assert D12[:, 0] == pytest.approx([W_ACC / MS, 0.0, 0.0, 1.0 / 2000.0], rel=1e-12)


def test_generalized_plant_with_dynamic_weight_matches_hand_series():
    # A shaped comfort weight W(s) = 2 (s + 1)/(s + 20): z_acc(jw) must equal W(jw) times
    # the physical body-acceleration response (reference: python-control frequency responses).
    W = control.tf([2.0, 2.0], [1.0, 20.0])
    phys = quarter_car_road_velocity_model(MS, MU, KS, CS, KT)
    P = generalized_plant(phys, disturbance_inputs=["road_vel"], control_inputs=["force"],
                          performance_outputs=["body_acc"], performance_weights=[W],
                          control_weights=[1e-3], measurement_outputs=["susp_travel"],
                          sensor_noise=[1e-3])
    for w in (0.3, 9.0, W1):
        got = P(1j * w, squeeze=False)[0, 0]
        ref = W(1j * w) * phys(1j * w, squeeze=False)[0, 0]
        assert got == pytest.approx(ref, rel=1e-10)
    with pytest.raises(InputError, match="no output named"):
        generalized_plant(phys, disturbance_inputs=[0], control_inputs=[1],
                          performance_outputs=["nope"], performance_weights=[1.0],
                          control_weights=[1.0], measurement_outputs=[1], sensor_noise=[1e-3])


# ---------------------------------------------------------------------------- the failure

def test_raw_hinfsyn_reports_a_gamma_its_controller_does_not_achieve(plant, raw_hinfsyn):
    # Measured on this plant (python-control 0.10.2, slycot 0.7.1, OpenBLAS):
    # hinfsyn reports gamma = 3.1732, below the closed-form bound 8.7108 that no controller can
    # beat, while its controller's closed loop peaks at 154.6 at 66.08 rad/s, next to the
    # wheel-hop frequency 66.24 rad/s: a claimed gamma far below its own loop's norm. The exact
    # peak is not pinned: it comes from an ill-conditioned Riccati solution (rcond ~1e-13) and
    # moves with the noise scales, the measurements and SB10AD's starting gamma (110.6 from 1e6
    # instead of 1e100).
    K, CL, gam, rcond = raw_hinfsyn
    actual, w_peak = hinf_norm(CL)
    assert gam < BOUND                    # an impossible claim (closed-form bound)
    assert actual >= BOUND * (1 - 1e-9)   # the bound holds for its loop too
    assert actual > 10 * gam              # far above the claim
    assert w_peak == pytest.approx(W1, rel=0.02)
    # Independent cross-check of the measured norm (python-control lft + SLICOT AB13DD).
    assert actual == pytest.approx(independent_norm(plant, K), rel=1e-5)
    # slycot's X-Riccati condition estimate flags the trouble: ~1e-13.
    assert rcond[2] < 1e-10


def test_closed_loop_matches_python_control_lft_and_slycot(plant, raw_hinfsyn):
    K, CL, _, _ = raw_hinfsyn
    mine = closed_loop(plant, K, 2, 1)
    for other in (plant.lft(K, 1, 2), CL):      # python-control's LFT; SB10AD's own loop
        for w in (0.0, 3.0, 66.0, 500.0):
            assert mine(1j * w, squeeze=False) == pytest.approx(other(1j * w, squeeze=False),
                                                                rel=1e-7, abs=1e-9)


def test_closed_loop_handles_d22_like_python_control_lft():
    # Body acceleration measured: D22 = 1/m_s != 0. Any controller (here a seeded random
    # 3-state one with feedthrough) must give python-control's LFT (reference).
    phys = quarter_car_road_velocity_model(MS, MU, KS, CS, KT)
    P = generalized_plant(phys, disturbance_inputs=["road_vel"], control_inputs=["force"],
                          performance_outputs=["body_acc", "susp_travel"],
                          performance_weights=[W_ACC, 10.0], control_weights=[1 / 2000],
                          measurement_outputs=["susp_travel", "body_acc"],
                          sensor_noise=[1e-3, 1e-2])
    assert P.D[-1, -1] == pytest.approx(1.0 / MS, rel=1e-12)
    rng = np.random.default_rng(7)
    K = control.ss(-np.diag([3.0, 40.0, 300.0]), rng.standard_normal((3, 2)),
                   rng.standard_normal((1, 3)), 20.0 * rng.standard_normal((1, 2)))
    mine, ref = closed_loop(P, K, 2, 1), P.lft(K, 1, 2)
    for w in (0.5, 10.0, W1, 1e3):
        assert mine(1j * w, squeeze=False) == pytest.approx(ref(1j * w, squeeze=False), rel=1e-9)


# ---------------------------------------------------------------------------- verified synthesis

def test_verified_gamma_is_the_true_closed_loop_norm(plant, design):
    ref = independent_norm(plant, design.controller)
    assert design.gamma_verified == pytest.approx(ref, rel=1e-5)
    assert design.gamma_verified == pytest.approx(hinf_norm(closed_loop(plant, design.controller, 2, 1))[0],
                                                  rel=1e-9)
    assert design.norm.certified


def test_verified_gamma_sits_just_above_the_invariant_point_bound(design):
    # Closed-form lower bound 8.7108; measured optimum ~8.777 (within 1 % of it), reached at
    # the wheel-hop frequency.
    assert design.gamma_verified >= BOUND * (1 - 1e-9)
    assert design.gamma_verified <= BOUND * 1.02
    assert design.gamma_verified <= design.gamma_target * (1 + 1e-3)
    # Bisection bracket: (lower_gamma, gamma_target] no wider than gamma_tol = 1e-3.
    assert design.gamma_target / design.lower_gamma <= 1 + 1e-3
    assert design.peak_frequency == pytest.approx(W1, rel=0.05)


def test_design_records_the_raw_hinfsyn_failure_and_rejected_trials(design):
    assert design.gamma_reported < BOUND
    assert design.gamma_reported_actual > 10 * design.gamma_reported
    outcomes = {t.outcome for t in design.trials}
    # sb10fd also returns controllers below the optimum; verification rejects them.
    assert "norm above gamma" in outcomes and "verified" in outcomes
    rejected = [t for t in design.trials if t.outcome == "norm above gamma"]
    assert all(t.closed_loop_norm > t.gamma * (1 + 1e-3) for t in rejected)
    assert all(t.closed_loop_norm >= BOUND * (1 - 1e-9) for t in rejected)
    assert len(design.to_pandas()) == len(design.trials)


def test_quick_trials_verify_the_returned_design_in_full(plant, design):
    """quick_trials: each bisection trial decided by one Hamiltonian test at gamma (1 + tol); the design
    returned is measured in full all the same, and it is the full search's to the tolerance (same
    bracket rule). Reference norm: the independent closed-loop evaluation of this file."""
    quick = synthesize_hinf(plant, 2, 1, name="quarter car (quick)", compare_hinfsyn=False, quick_trials=True)
    assert quick.norm.certified and quick.norm.upper_bound <= quick.gamma_target * (1 + 1e-3)
    assert quick.gamma_verified == pytest.approx(independent_norm(plant, quick.controller), rel=1e-5)
    assert quick.gamma_verified == pytest.approx(design.gamma_verified, rel=2e-3)
    assert quick.gamma_target / quick.lower_gamma <= 1 + 1e-3
    # rejected trials carry a certified norm above their gamma, as in the full search
    rejected = [t for t in quick.trials if t.outcome == "norm above gamma"]
    assert rejected and all(t.closed_loop_norm > t.gamma * (1 + 1e-3) for t in rejected)
    assert all(t.closed_loop_norm >= BOUND * (1 - 1e-9) for t in rejected)


def test_stable_controller_option(plant, design):
    # Near the optimum the controller is unstable (measured: poles ~+180 and ~+700 rad/s);
    # with stable_controller=True the best stable one measures ~8.9 (bisection on this plant).
    assert np.max(design.controller_poles.real) > 0
    d = synthesize_hinf(plant, 2, 1, name="quarter car", stable_controller=True,
                        compare_hinfsyn=False)
    assert np.max(d.controller_poles.real) < 0
    assert design.gamma_verified <= d.gamma_verified <= BOUND * 1.05
    assert d.gamma_verified == pytest.approx(independent_norm(plant, d.controller), rel=1e-5)


# ---------------------------------------------------------------------------- failures

def test_gamma_below_the_bound_cannot_verify(plant):
    # gamma_max = 5 < 8.7108 (closed-form bound): every controller sb10fd returns must fail.
    with pytest.raises(SynthesisError) as err:
        synthesize_hinf(plant, 2, 1, name="quarter car test", gamma_max=5.0)
    msg = str(err.value)
    assert "plant 'quarter car test'" in msg
    assert "no verified design" in msg
    assert "norm above gamma" in msg or "slycot error" in msg


def test_unstabilisable_plant_raises_with_slycot_text():
    # An unstable mode (+1 rad/s) that u cannot reach: no controller stabilises it.
    A = np.array([[1.0, 0.0], [0.0, -1.0]])
    B = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])          # [w, noise, u]
    C = np.array([[1.0, 0.0], [0.0, 0.0], [1.0, 1.0]])       # [z1, z_u, y]
    D = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    P = control.ss(A, B, C, D)
    with pytest.raises(SynthesisError, match="plant 'unstabilisable'"):
        synthesize_hinf(P, 1, 1, name="unstabilisable", gamma_max=1e3, compare_hinfsyn=False)


def test_bad_arguments_raise_input_error(plant):
    with pytest.raises(InputError, match="n_meas"):
        synthesize_hinf(plant, 0, 1)
    with pytest.raises(InputError, match="sizes"):
        synthesize_hinf(plant, 4, 1)
    with pytest.raises(InputError, match="continuous"):
        synthesize_hinf(control.ss(plant.A, plant.B, plant.C, plant.D, 0.01), 2, 1)
    D = np.array(plant.D)
    D[:4, 3] = 0.0                                            # no penalty on the force
    with pytest.raises(InputError, match=r"D12 .* rank 0"):
        synthesize_hinf(control.ss(plant.A, plant.B, plant.C, D), 2, 1, name="no force weight")


# ---------------------------------------------------------------------------- discretization

def test_discretize_first_order_closed_forms():
    a, dt = 50.0, 2e-3
    K = control.ss([[-a]], [[1.0]], [[1.0]], [[0.0]])       # 1/(s + a)
    Ad, Bd, Cd, Dd = discretize_controller(K, dt)
    # Tustin closed form: K_d(z) = (dt/2)(z + 1) / ((1 + a dt/2) z - (1 - a dt/2)).
    assert Ad[0, 0] == pytest.approx((1 - a * dt / 2) / (1 + a * dt / 2), rel=1e-12)
    for w in (1.0, 100.0, 1000.0):
        z = np.exp(1j * w * dt)
        got = (Cd @ np.linalg.solve(z * np.eye(1) - Ad, Bd) + Dd)[0, 0]
        ref = (dt / 2) * (z + 1) / ((1 + a * dt / 2) * z - (1 - a * dt / 2))
        assert got == pytest.approx(ref, rel=1e-10)
    # ZOH closed form: pole exp(-a dt), DC gain 1/a kept.
    Ad, Bd, Cd, Dd = discretize_controller(K, dt, method="zoh")
    assert Ad[0, 0] == pytest.approx(np.exp(-a * dt), rel=1e-12)
    assert (Cd @ np.linalg.solve(np.eye(1) - Ad, Bd) + Dd)[0, 0] == pytest.approx(1 / a, rel=1e-10)


def test_discretize_prewarp_matches_at_the_prewarp_frequency(design):
    dt = 1e-3
    K = design.controller
    Ad, Bd, Cd, Dd = discretize_controller(K, dt, prewarp_frequency=W1)
    z = np.exp(1j * W1 * dt)
    got = Cd @ np.linalg.solve(z * np.eye(Ad.shape[0]) - Ad, Bd) + Dd
    assert got == pytest.approx(K(1j * W1, squeeze=False), rel=1e-8)
    # Tustin maps each pole s to (1 + s T/2)/(1 - s T/2) with T/2 = tan(w1 dt/2)/w1.
    half = np.tan(W1 * dt / 2) / W1
    s = design.controller_poles
    ref = np.sort_complex((1 + s * half) / (1 - s * half))
    assert np.sort_complex(np.linalg.eigvals(Ad)) == pytest.approx(ref, rel=1e-8)
    with pytest.raises(InputError, match="dt"):
        discretize_controller(K, 0.0)
