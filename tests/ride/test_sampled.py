"""Designs for a control period and latency (chassiskit.ride.control.sampled).

References:

* the sampled plant with latency against an independent fine-step simulation of the continuous
  plant (``scipy.signal.lsim`` on a 0.1 ms grid with the command switching at ``kP + L``);
* the bilinear image of a discrete system has the same frequency response at ``w = (2/T) tan(omega T / 2)``
  (the map's definition, evaluated pointwise);
* a known optimum: the discrete plant that is the Tustin image of a continuous one has the same
  H-infinity optimum (the map is a bijection between stabilising controllers preserving the
  norm), so the sampled design of that plant must reach the continuous design's verified gamma;
* the paper-A periods: Tustin-discretised continuous designs are unstable at 40 ms (centralized)
  and 5-12 ms (hierarchical), the designs for the period are not (spectral radius measured on the
  full 14-DOF car, :func:`chassiskit.ride.control.laws.spectral_radius`, with the latency).
"""

import control
import numpy as np
import pytest
from scipy import signal

from chassiskit import vehicle
from chassiskit.errors import InputError
from chassiskit.ride import fullcar
from chassiskit.ride.control import body_allocation, centralized, hierarchical, sampled
from chassiskit.ride.control import quarter_car_designs as qcd
from chassiskit.ride.control.hinf import quarter_car_generalized_plant, synthesize_hinf
from chassiskit.ride.control.laws import spectral_radius
from chassiskit.ride.quartercar import split


@pytest.fixture(scope="module")
def car():
    return vehicle.preset("wu2014")


@pytest.mark.parametrize("period, latency", [(0.01, 0.0), (0.01, 0.004), (0.01, 0.01), (0.01, 0.023)])
def test_zoh_plant_with_latency_matches_a_fine_step_simulation(period, latency):
    # a damped oscillator driven by a held, delayed command u and a held disturbance w
    A = np.array([[0.0, 1.0], [-400.0, -8.0]])
    B = np.array([[0.0, 0.0], [1.0, 2.0]])  # [w, u]
    C = np.array([[1.0, 0.0], [0.0, 1.0]])
    D = np.array([[0.0, 0.5], [0.0, 0.0]])  # the first output sees the applied force directly
    Gd = sampled.zoh_plant(control.ss(A, B, C, D), period, 1, latency)
    rng = np.random.default_rng(3)
    n = 40
    w, u = rng.normal(size=n), rng.normal(size=n)
    # discrete: state [x, past commands]
    x = np.zeros(Gd.nstates)
    y_d = []
    for k in range(n):
        y_d.append(np.asarray(Gd.C) @ x + np.asarray(Gd.D) @ np.array([w[k], u[k]]))
        x = np.asarray(Gd.A) @ x + np.asarray(Gd.B) @ np.array([w[k], u[k]])
    # independent: fine grid, command k applied on [kP + L, (k+1)P + L)
    h = period / 100
    t = np.arange(0, n * period, h)
    k_w = np.minimum((t / period + 1e-9).astype(int), n - 1)
    k_u = np.floor((t - latency) / period + 1e-9).astype(int)
    u_t = np.where(k_u >= 0, u[np.clip(k_u, 0, n - 1)], 0.0)
    _, y, _ = signal.lsim((A, B, C, D), np.column_stack([w[k_w], u_t]), t, interp=False)
    idx = np.arange(n) * 100
    np.testing.assert_allclose(np.array(y_d), y[idx], rtol=1e-6, atol=1e-9)


def test_w_plane_has_the_discrete_frequency_response():
    rng = np.random.default_rng(0)
    Gd = control.ss(np.diag([0.5, -0.3, 0.9]) + 0.05 * rng.normal(size=(3, 3)), rng.normal(size=(3, 2)),
                    rng.normal(size=(2, 3)), rng.normal(size=(2, 2)), 0.02)
    Gw = sampled.w_plane(Gd)
    for om in (0.3, 10.0, 100.0, 150.0):
        z = np.exp(1j * om * 0.02)
        wv = 2 / 0.02 * np.tan(om * 0.02 / 2)
        np.testing.assert_allclose(Gw(1j * wv), Gd(z), rtol=1e-10, atol=1e-12)


def test_balanced_keeps_the_input_output_map_and_evens_the_scales():
    """TB01ID's diagonal similarity: the same frequency response (a similarity transform leaves it
    unchanged), with row and column norms of [A B; C 0] closer than for a badly scaled realization."""
    rng = np.random.default_rng(1)
    A = np.diag([-1.0, -20.0, -300.0]) + 0.1 * rng.normal(size=(3, 3))
    T = np.diag([1e-3, 1.0, 1e3])  # states in mm, m and km, say
    G = control.ss(np.linalg.solve(T, A @ T), np.linalg.solve(T, rng.normal(size=(3, 2))),
                   rng.normal(size=(2, 3)) @ T, rng.normal(size=(2, 2)))
    Gb = sampled.balanced(G)
    for w in (0.1, 5.0, 80.0, 2000.0):
        np.testing.assert_allclose(Gb(1j * w), G(1j * w), rtol=1e-10, atol=1e-12)
    def imbalance(S):  # max over states of |log10(row 1-norm / column 1-norm)| of [A B; C 0] (TB01ID's aim)
        A, B, C = (np.abs(np.asarray(M)) for M in (S.A, S.B, S.C))
        row = A.sum(axis=1) - np.diag(A) + B.sum(axis=1)
        col = A.sum(axis=0) - np.diag(A) + C.sum(axis=0)
        return float(np.max(np.abs(np.log10(row / col))))

    assert imbalance(G) > 2.0 and imbalance(Gb) < 1.0


def test_sampled_design_of_a_tustin_image_reaches_the_continuous_optimum():
    """Known optimum: the quarter car's verified continuous gamma (7.5 % above the invariant-point
    bound, tests/ride/test_hinf.py) is the optimum of its Tustin image too."""
    G = quarter_car_generalized_plant(217.0, 40.0, 19000.0, 1300.0, 175500.0)
    cont = synthesize_hinf(G, 2, 1, name="continuous", gamma_tol=1e-3, compare_hinfsyn=False)
    T = 0.012
    Gd = control.sample_system(G, T, method="bilinear")
    # the sampled design machinery on that discrete plant: the w-plane plant is G again
    Gw = sampled.w_plane(Gd)
    dw = synthesize_hinf(Gw, 2, 1, name="w-plane", gamma_tol=1e-3, compare_hinfsyn=False)
    assert dw.gamma_verified == pytest.approx(cont.gamma_verified, rel=2e-3)
    Kd = control.sample_system(dw.controller, T, method="bilinear")
    check = sampled.verify_discrete(Gd, Kd, 2, 1, dw.gamma_verified, rtol=1e-3)
    assert check.norm == pytest.approx(cont.gamma_verified, rel=2e-3)
    assert check.spectral_radius < 1


@pytest.mark.parametrize("period, latency", [(0.012, 0.0), (0.012, 0.012)])
def test_sampled_local_design_is_verified_in_discrete_time_and_robust(car, period, latency):
    vert, _ = split(car)
    qc = hierarchical.design_quarter_car(vert[0])
    d, _ = hierarchical.quarter_car_sampled_design_timed(qc, period, latency, mass_range_kg=qcd.sampled_mass_range(car, "z"))
    assert d.controller.dt == pytest.approx(period)
    assert d.check.spectral_radius < 1 and d.check.controller_radius < 1
    # its norm measured again, apart: the discrete loop on a 2000-point unit-circle grid
    Gd = sampled.zoh_plant(hierarchical.quarter_car_plant(qc), period, 1, latency)
    again = sampled.verify_discrete(Gd, d.controller, 3, 1, d.w_design.gamma_verified, n_grid=2000)
    assert again.norm == pytest.approx(d.gamma_verified, rel=1e-4)
    assert qcd.robust_margin(d.controller, qc, latency_s=latency, mass_range_kg=qcd.sampled_mass_range(car, "z")) < 0


def test_paper_periods_need_designs_for_the_period(car):
    model = fullcar.state_space(car)
    cont = centralized.law(car, 0.04)
    assert spectral_radius(cont, model) > 1.0  # the 1 ms design, Tustin at 40 ms: unstable
    samp = centralized.law(car, 0.04, design="sampled")
    assert samp.info["design"] == "sampled" and spectral_radius(samp, model) < 1.0
    h_cont = hierarchical.law(car, 0.012)
    assert spectral_radius(h_cont, model) > 1.0
    h = hierarchical.law(car, 0.012, design="sampled", latency_s=0.012)
    assert spectral_radius(h, model, latency_s=0.012) < 1.0
    # the latency enters the check (it is not the radius without it)
    assert abs(spectral_radius(h, model) - spectral_radius(h, model, latency_s=0.012)) > 1e-5


def test_unknown_design_mode_is_an_input_error(car):
    from chassiskit.study.case import build_law

    with pytest.raises(InputError, match="design"):
        build_law("hinf", fullcar.state_space(car), car, 0.001, {"design": "digital"})


@pytest.mark.parametrize("period, latency, first_yaw, warp", [(0.02, 0.0, 0.75, 2.0), (0.02, 0.02, 0.5, 3.0),
                                                             (0.04, 0.0, 0.5, 3.0), (0.04, 0.04, 0.25, 3.0)])
def test_long_periods_have_a_stable_hierarchical_design_under_the_upper_levels_gains(car, period, latency, first_yaw,
                                                                                    warp):
    """At 20-40 ms no lateral design is stable on the 43 kg yaw mode at full gain, and at 20 ms / 0
    no vertical one on the wheels alone (warp pattern) under warp gain 3: ``"auto"`` finds the first
    gain of each ladder for which the design (checked under the gains) exists, and the yaw gain
    used is at or below it. The judge is the full 14-DOF car's sampled closed loop, a model the
    quarter-car checks do not use."""
    from chassiskit.errors import SynthesisError

    model = fullcar.state_space(car)
    law = hierarchical.law(car, period, design="sampled", latency_s=latency)
    assert law.info["warp_gain"] == warp and law.info["yaw_gain"] <= first_yaw
    assert spectral_radius(law, model, latency_s=latency) < 1.0
    _, lat = split(car)
    opts = {"design": "sampled", "latency_s": latency}
    hierarchical.local_law(lat[0], "hinf", period, dict(opts, yaw_gain=first_yaw), car)
    prev = hierarchical.YAW_GAINS[hierarchical.YAW_GAINS.index(first_yaw) - 1]
    with pytest.raises(SynthesisError):  # the ladder's step above has no design
        hierarchical.local_law(lat[0], "hinf", period, dict(opts, yaw_gain=prev), car)


def test_auto_yaw_gain_quiets_the_yaw_mode_on_the_full_car(car):
    """12 ms / 12 ms (paper A's hierarchical period): the lateral design exists at yaw gain 1, but
    the quarter car on the 43 kg yaw mode responds least to the road at a lower gain, and the full
    car agrees: body yaw acceleration under the auto gain is below the passive car's, at gain 1 above
    it (measured, 20 s, seeds 1-2: 0.53-0.55 / 0.59-0.61 / 0.86-0.87 rad/s^2; on this 8 s road 0.527 / 0.540)."""
    from chassiskit.ride import road as _road
    from chassiskit.study.case import Case, run_case

    w = _road.generate(_road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60, duration_s=8, seed=1, dt_s=0.001),
                       car.wheelbase)
    yaw = lambda c, **o: run_case(Case(car, c, wheel_input=w, time_cycle=False, control_period_s=0.012,
                                       latency_s=0.012, controller_options=o))[1]["std"]["body_yaw_acc"]
    auto = hierarchical.law(car, 0.012, design="sampled", latency_s=0.012).info["yaw_gain"]
    assert auto < 0.5
    passive = run_case(Case(car, "passive", wheel_input=w, time_cycle=False))[1]["std"]["body_yaw_acc"]
    assert yaw("hierarchical") < passive < 0.8 * yaw("hierarchical", yaw_gain=1.0)


def test_yaw_gain_scales_the_yaw_pattern_only(car):
    T = body_allocation.allocation_matrix(car, yaw_gain=0.25)
    mass, V = qcd.modal_corner_masses(car, "y")  # yaw 43 kg, translation 191 kg, two body-free
    for k, g in zip(range(4), (0.25, 1.0, 1.0, 1.0)):
        np.testing.assert_allclose(T[4:, 4:] @ V[:, k], g * V[:, k], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(T[:4, :4], body_allocation.allocation_matrix(car)[:4, :4], atol=0)


def test_auto_design_replaces_a_continuous_design_its_discretisation_destabilises(car):
    """comfort_scale 0.8: the vertical local design (a pole at -2610 rad/s) is stable in continuous time
    and on every quarter car, but its Tustin image at 1 ms makes the full car unstable (measured radius
    1.205, a 250 Hz oscillation at the force limit). design="auto" checks the law on the car and designs
    for the period instead; design="continuous" keeps what was asked for."""
    from chassiskit.ride.control.registry import BUILDERS

    model = fullcar.state_space(car)
    opts = {"comfort_scale": 0.8}
    cont = BUILDERS["hierarchical"](model, car, 0.001, dict(opts, design="continuous"))
    assert spectral_radius(cont, model) == pytest.approx(1.2048, abs=2e-3)
    auto = BUILDERS["hierarchical"](model, car, 0.001, dict(opts))
    assert auto.info["design"] == "sampled" and "unstable on the car" in auto.info["design_note"]
    assert spectral_radius(auto, model) < 1.0
    # the default design is not touched: its continuous design is stable at 1 ms
    assert BUILDERS["hierarchical"](model, car, 0.001, {}).info["design"] == "continuous"
