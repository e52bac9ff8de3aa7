"""Paper A's hierarchical scheme as built here: robust local designs, the body-equation upper level, the cycle's cost.

References: closed forms for the modal corner masses and the body-free force pattern (rigid-body
statics), the independent continuous-time closed loop for stability, the passive and centralized
runs on the same roads for performance (ratios to them: every acceleration std at most 1.05 x passive,
seat a_w at most 0.9 x passive).
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.signal import welch

from chassiskit.errors import InputError
from chassiskit.ride import fullcar, road
from chassiskit.ride.control import body_allocation, centralized, hierarchical, laws
from chassiskit.ride.control import quarter_car_designs as qcd
from chassiskit.ride.control.reference import corner_jacobians
from chassiskit.ride.quartercar import split
from chassiskit.ride.law import multiply_adds
from chassiskit.ride.simulation import simulate

VARIANT = "hinf,hinf,hinf,hinf,skyhook,skyhook,skyhook,skyhook"
ACC = ("seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc")


def test_modal_corner_masses_in_closed_form(symmetric_car):
    """l_f = l_r = a, l_1 = l_2 = b: heave m/4, pitch I_y/(4a^2), roll I_x/(4b^2), warp infinite."""
    car = symmetric_car
    a, b = car.cg_to_front_axle, car.cg_to_left_track
    mass, _ = qcd.modal_corner_masses(car, "z")
    want = sorted([car.sprung_mass / 4, car.pitch_inertia / (4 * a * a), car.roll_inertia / (4 * b * b)])
    np.testing.assert_allclose(mass[:3], want, rtol=1e-12)
    assert np.isinf(mass[3])


def test_wu2014_lateral_modal_mass_is_far_below_the_static_share(car):
    """The finding behind the paper-literal instability: 42.9 kg against 217 / 148 kg shares (I_z = 615)."""
    mass, _ = qcd.modal_corner_masses(car, "y")
    assert mass[0] == pytest.approx(42.915, abs=1e-3)
    assert np.isinf(mass[2]) and np.isinf(mass[3])


def test_body_free_patterns(car):
    """Warp (1, -1, -1, 1)/2 whatever the geometry; laterally two patterns; J^T N = 0 (no force, no moment)."""
    Jz, Jy = corner_jacobians(car)
    Nz = body_allocation.body_free_patterns(car, "z")
    assert Nz.shape == (4, 1)
    np.testing.assert_allclose(np.abs(Nz[:, 0]), 0.5, rtol=1e-12)
    assert Nz[0, 0] * Nz[1, 0] < 0 and Nz[0, 0] * Nz[3, 0] > 0
    Ny = body_allocation.body_free_patterns(car, "y")
    assert Ny.shape == (4, 2)
    np.testing.assert_allclose(Jz.T @ Nz, 0.0, atol=1e-12)
    np.testing.assert_allclose(Jy.T @ Ny, 0.0, atol=1e-12)


def test_allocation_scales_the_modal_patterns(car, rng):
    """T is diagonal in the corners' modal patterns: warp x warp_gain, pitch x pitch_gain, heave and
    roll unchanged; with the pitch gain 1 it changes no generalised body force (J^T T f = J^T f)."""
    T = body_allocation.allocation_matrix(car, warp_gain=2.3, warp_gain_y=1.7, pitch_gain=0.4)
    mass, V = qcd.modal_corner_masses(car, "z")  # pitch 84, heave 195, roll 532, warp
    for k, g in zip(range(4), (0.4, 1.0, 1.0, 2.3)):
        np.testing.assert_allclose(T[:4, :4] @ V[:, k], g * V[:, k], rtol=1e-12, atol=1e-12)
    p = body_allocation.pitch_pattern(car)
    assert abs(abs(p @ V[:, 0]) - 1.0) < 1e-12  # the pitch pattern is the lightest mode (84 kg) here
    # a pitch pattern: left and right alike (no roll), front and rear opposite
    assert p[0] == pytest.approx(p[1], abs=1e-12) and p[2] == pytest.approx(p[3], abs=1e-12) and p[0] * p[2] < 0
    Jz, Jy = corner_jacobians(car)
    T1 = body_allocation.allocation_matrix(car, warp_gain=2.3, warp_gain_y=1.7, pitch_gain=1.0)
    f = rng.normal(size=8)
    g = T1 @ f
    np.testing.assert_allclose(Jz.T @ g[:4], Jz.T @ f[:4], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(Jy.T @ g[4:], Jy.T @ f[4:], rtol=1e-12, atol=1e-12)
    warp = np.array([0.5, -0.5, -0.5, 0.5])
    np.testing.assert_allclose(T1[:4, :4] @ warp, 2.3 * warp, rtol=1e-12)


@pytest.mark.parametrize("strategy", ["hinf", VARIANT])
@pytest.mark.parametrize("yaw_inertia", [400.0, 615.0, 1500.0, 2500.0])
def test_default_hierarchical_is_stable_for_every_yaw_inertia(car, strategy, yaw_inertia):
    c = replace(car, yaw_inertia=yaw_inertia)
    rho = laws.spectral_radius(hierarchical.law(c, 0.001, strategy=strategy), fullcar.state_space(c))
    assert rho < 0.9995  # the passive car's own slowest mode gives 0.99962 at 1 ms: the law damps it


def test_robust_designs_are_stable_for_every_body_mass_and_the_warp_gain_margin(car):
    """One design per direction: the closed loop splits into quarter cars with the modal masses, so
    stability for every mass 15 kg..fixed covers every yaw inertia; the fixed-body loop also under
    1.5 x warp_gain, and every mass under the pitch gain (vertically) or the yaw gain (laterally) as well."""
    g, gp = hierarchical.WARP_GAINS[0], hierarchical.HierarchicalOptions.pitch_gain
    yg = hierarchical.law(car, 0.001).info["yaw_gain"]  # auto: 0.5 at 1 ms on wu2014
    for qc, d in hierarchical.designs(car):
        wg = g if qc.direction == "z" else hierarchical.HierarchicalOptions.warp_gain_y
        gains = (gp, 1.0) if qc.direction == "z" else (yg, 1.0)
        assert qcd.robust_margin(d.controller, qc, warp_gain=1.5 * wg, mode_gains=gains) < -1e-3, qc.direction
        assert np.linalg.eigvals(d.controller.A).real.max() < 0  # stable controllers
    (qz, dz), (qy, dy) = hierarchical.designs(car)
    assert (dz.controller.nstates, dy.controller.nstates) == (5, 5)  # the vertical one cut from 9 (reduced())


def test_paper_literal_scheme_is_unstable_and_the_margin_over_yaw_inertia(car):
    """Kept to measure it: local designs on the static shares (local_design='static_mass_share') destabilise the
    lateral loop for yaw inertias up to 1500 kg m^2 (wu2014: 615). Independent check: the continuous closed loop of the
    14-DOF car with the four continuous lateral paper-literal controllers has an eigenvalue with Re > 0."""
    model = fullcar.state_space(car)
    _, lat = split(car)
    n = model.A.shape[0]
    blocks = []
    for i, qc in enumerate(lat):
        K = hierarchical.quarter_car_design(qc, local_design="static_mass_share").controller
        Cm = model.signal_rows([hierarchical.signal(qc, "susp_travel"), hierarchical.signal(qc, "body_vel")])[0]
        blocks.append((K, Cm, 4 + i))
    nk = sum(K.nstates for K, _, _ in blocks)
    Acl = np.zeros((n + nk, n + nk))
    Acl[:n, :n] = model.A
    k = n
    for K, Cm, a in blocks:
        Bu = model.B[:, a:a + 1]
        Acl[:n, :n] += Bu @ K.D @ Cm
        Acl[:n, k:k + K.nstates] = Bu @ K.C
        Acl[k:k + K.nstates, :n] = K.B @ Cm
        Acl[k:k + K.nstates, k:k + K.nstates] = K.A
        k += K.nstates
    assert np.linalg.eigvals(Acl).real.max() > 1.0
    radius = {}
    for iz in (400.0, 615.0, 1500.0, 2500.0):
        c = replace(car, yaw_inertia=iz)
        law = hierarchical.law(c, 0.001, local_design="static_mass_share", upper_level="off")
        radius[iz] = laws.spectral_radius(law, fullcar.state_space(c))
    # unstable below m_c l_f l_r = 2409 kg m^2 (where the paper's own I_z^h = I_z - m_c l_f l_r turns positive)
    assert all(radius[iz] > 1.0 for iz in (400.0, 615.0, 1500.0)), radius
    assert radius[2500.0] < 1.0
    vert_only = hierarchical.law(car, 0.001, strategy="hinf,hinf,hinf,hinf,passive,passive,passive,passive",
                                 local_design="static_mass_share", upper_level="off")
    assert laws.spectral_radius(vert_only, model) < 1.0  # its vertical designs are fine


@pytest.mark.parametrize("option, new", [("upper_level", "printed_equations"), ("local_design", "static_mass_share")])
def test_the_old_value_paper_is_refused_with_its_new_name(car, option, new):
    with pytest.raises(InputError, match=f"'paper' is now called '{new}'") as e:
        hierarchical.law(car, 0.001, **{option: "paper"})
    assert e.value.where == option


def test_hierarchical_cheaper_than_centralized_in_multiply_adds(car):
    """The law's arithmetic per cycle (nonzeros, the allocation's: 16 vertical + 16 lateral, the auto yaw gain 0.5
    at 1 ms filling the lateral block), counted, not timed."""
    h = multiply_adds(hierarchical.law(car, 0.001))
    c = multiply_adds(centralized.law(car, 0.001))
    assert h / c < 0.3
    T = hierarchical.law(car, 0.001).allocation
    assert multiply_adds(hierarchical.law(car, 0.001, upper_level="off")) == h - np.count_nonzero(T) == h - 32


@pytest.fixture(scope="module")
def runs():
    """Passive, centralized and the two hierarchical mixes on one 30 s class D/A road at 60 km/h (seed 2)."""
    from chassiskit.vehicle import preset

    car = preset("wu2014")
    model = fullcar.state_space(car)
    w = road.generate(road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60, duration_s=30, seed=2), car.wheelbase)
    out = {"passive": simulate(model, w), "hinf": simulate(model, w, centralized.law(car, w.dt))}
    for name, opts in {"hier": {}, "variant": {"strategy": VARIANT}, "off": {"upper_level": "off"}}.items():
        out[name] = simulate(model, w, hierarchical.law(car, w.dt, **opts))
    return {k: (r, r.metrics().to_dict()) for k, r in out.items()}


SEEDS = range(1, 9)


@pytest.fixture(scope="module")
def seed_runs():
    """Metrics of passive, centralized and the two hierarchical mixes on 8 roads (seeds 1..8), each 30 s of
    class D/A at 60 km/h: one road decides nothing (seed to seed, a scheme's tyre-limit exceedance moves by 30 %)."""
    from chassiskit.vehicle import preset

    car = preset("wu2014")
    model = fullcar.state_space(car)
    laws_ = {"hinf": centralized.law(car, 0.001), "hier": hierarchical.law(car, 0.001),
             "variant": hierarchical.law(car, 0.001, strategy=VARIANT)}
    out = {k: [] for k in ("passive", *laws_)}
    for seed in SEEDS:
        w = road.generate(road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60, duration_s=30, seed=seed),
                          car.wheelbase)
        out["passive"].append(simulate(model, w).metrics().to_dict())
        for k, law in laws_.items():
            out[k].append(simulate(model, w, law).metrics().to_dict())
    return out


@pytest.mark.parametrize("name", ["hier", "variant"])
def test_hierarchical_meets_the_acceptance_on_roads(seed_runs, name):
    """Over 8 roads (paired by road): every acceleration std <= 1.05 x passive at the top of the mean's
    95 % interval (Student t, 7 degrees of freedom; one road's lateral ratio ranges 0.77-1.07 for the
    hierarchical law, its class A lateral input small), seat a_w <= 0.9 x passive on each road, the
    tyre-deflection limit exceeded no more often than with the centralized design on average, and the
    suspension travel limit never reached (no scheme reaches it on these roads: its fraction is 0)."""
    from scipy.stats import t as student_t

    p, c, m = seed_runs["passive"], seed_runs["hinf"], seed_runs[name]
    upper = lambda x: np.mean(x) + student_t.ppf(0.975, len(x) - 1) * np.std(x, ddof=1) / np.sqrt(len(x))  # noqa: E731
    for ch in ACC:
        r = [mm["std"][ch] / mp["std"][ch] for mp, mm in zip(p, m)]
        assert upper(r) <= 1.05, (ch, r)
    for mp, mm in zip(p, m):
        assert mm["iso2631"]["seat_z_aw"] <= 0.9 * mp["iso2631"]["seat_z_aw"]
        assert mm["limits"]["susp_travel_exceed_frac"] == 0.0
    d = [mm["limits"]["tire_defl_exceed_frac"] - mc["limits"]["tire_defl_exceed_frac"] for mm, mc in zip(m, c)]
    assert np.mean(d) <= 0.0, d


def test_hierarchical_forces_without_chatter(runs):
    """Each force_z's power above 200 Hz < 10 % of its total (seed 2's road)."""
    for name in ("hier", "variant"):
        res, _ = runs[name]
        for i in range(4):
            f, P = welch(res.u[:, i], fs=1 / res.dt, nperseg=4096)
            assert P[f > 200].sum() < 0.1 * P.sum(), (name, i)


def test_upper_level_ablation(runs):
    """The body-equation upper level (warp x3, pitch x0.5): road holding better than without it
    (fewer tyre-deflection exceedances) and no acceleration channel worse by more than 1 %; the
    pitch channel, the one it targets, lower."""
    _, on = runs["hier"]
    _, off = runs["off"]
    for ch in ACC:
        assert on["std"][ch] <= 1.01 * off["std"][ch], ch
    assert on["std"]["body_pitch_acc"] < off["std"]["body_pitch_acc"]
    assert on["limits"]["tire_defl_exceed_frac"] < 0.95 * off["limits"]["tire_defl_exceed_frac"]


def test_reduced_design_stays_verified(car):
    """The balanced truncation keeps the design verified: the reduced closed loop, formed here again,
    is stable with its norm (measured by the norm module, independently of the synthesis) within
    1e-4 of the full-order design's."""
    from chassiskit.ride.control.hinf import closed_loop, synthesize_hinf
    from chassiskit.ride.control.norms import hinf_norm_report

    qz = hierarchical.design_quarter_car(split(car)[0][0], "robust")
    G = qcd.robust_plant(qz)
    full = synthesize_hinf(G, 3, 1, gamma_tol=1e-3, stable_controller=True, compare_hinfsyn=False)
    red = qcd.reduced(full, G, qz)
    assert red.controller.nstates < full.controller.nstates
    cl = closed_loop(G, red.controller, 3, 1)
    assert np.linalg.eigvals(cl.A).real.max() < 0
    r = hinf_norm_report(cl)
    assert r.upper_bound <= full.gamma_verified * (1 + 1e-4)
    assert red.gamma_verified == pytest.approx(r.peak, rel=1e-9)


def test_reduction_by_the_quick_test_picks_what_full_measurements_pick(car, monkeypatch):
    """reduce_verified decides each order of its bisection by one Hamiltonian test at the limit and
    measures only the chosen one in full: the same design, bit for bit, as measuring every order in
    full (below_level made to answer "unsure" forces that); and when the full measurement of the
    chosen order refutes the quick test, the bisection runs again in full (a stubbed refutation)."""
    import dataclasses

    from chassiskit.ride.control import hinf
    from chassiskit.ride.control.hinf import synthesize_hinf

    qz = hierarchical.design_quarter_car(split(car)[0][0], "robust")
    G = qcd.robust_plant(qz)
    full = synthesize_hinf(G, 3, 1, gamma_tol=1e-3, stable_controller=True, compare_hinfsyn=False)
    quick = qcd.reduced(full, G, qz)
    calls = []
    real_report = hinf.hinf_norm_report
    monkeypatch.setattr(hinf, "below_level", lambda cl, level, **kw: ("unsure", float("nan")))
    monkeypatch.setattr(hinf, "hinf_norm_report", lambda cl, **kw: calls.append(1) or real_report(cl, **kw))
    slow = qcd.reduced(full, G, qz)
    assert len(calls) >= 2  # every order of the bisection measured in full
    for n in ("A", "B", "C", "D"):
        assert np.array_equal(np.asarray(getattr(quick.controller, n)), np.asarray(getattr(slow.controller, n)))
    assert quick.gamma_verified == slow.gamma_verified and quick.source == slow.source
    monkeypatch.undo()
    refuted = []

    def first_refuted(cl, **kw):  # the first full measurement (of the chosen order) proves it above the limit
        r = real_report(cl, **kw)
        if not refuted:
            refuted.append(1)
            return dataclasses.replace(r, upper_bound=np.inf)
        return r

    monkeypatch.setattr(hinf, "hinf_norm_report", first_refuted)
    again = qcd.reduced(full, G, qz)
    assert refuted and again.gamma_verified <= full.gamma_verified * (1 + 1e-4)
    assert again.controller.nstates <= full.controller.nstates


def test_centralized_design_reduced_by_the_same_rule(car):
    """Fair cycle costs: the centralized design is cut by the same rule (lowest order whose measured
    closed-loop norm stays within 1e-4 of the full design's), checked here by measuring again."""
    from chassiskit.ride.control.hinf import closed_loop
    from chassiskit.ride.control.norms import hinf_norm_report

    d = centralized.design(car)
    assert "balanced truncation" in d.source and d.controller.nstates < 34
    G = centralized.centralized_plant(car)
    r = hinf_norm_report(closed_loop(G, d.controller, 16, 8))
    assert r.peak == pytest.approx(d.gamma_verified, rel=1e-6)


def test_a_law_with_the_printed_upper_level_pickles(car):
    """Sweeps and Dask send laws between processes: its road feedforward's functions travel by name."""
    import pickle

    law = hierarchical.law(car, 0.001, strategy="passive", upper_level="printed_equations")
    back = pickle.loads(pickle.dumps(law))
    R = np.random.default_rng(0).normal(size=(5, 8)) * 0.01
    np.testing.assert_array_equal(back.feedforward.forces(R), law.feedforward.forces(R))
    np.testing.assert_allclose(back.feedforward.forces(R, compiled=False), law.feedforward.forces(R), rtol=1e-12, atol=1e-9)
    with pytest.raises(InputError, match="prediction_time_s"):
        hierarchical.law(car, 0.001, strategy="passive", upper_level="printed_equations", prediction_time_s=0.0)


def test_comfort_x3_design_for_1ms_on_a_heavier_design_body(car):
    """Comfort weight x3 at 1 ms: on the recipe's 300 kg no design for the period passes the body-mass
    check under any warp gain (a heavy body on its spring is left slowly unstable, |z| > 1 at 5000 kg),
    so the law is designed on the next mass of SAMPLED_DESIGN_MASSES_KG (500 kg), whose design passes
    the same check (sampled_margin < 0) and is stable on the full car (closed-loop spectral radius < 1,
    computed independently of the quarter-car check)."""
    qz = split(car)[0][0]
    gains = hierarchical._upper_gains(car, qz, {})
    mass_range = qcd.sampled_mass_range(car, "z")
    from chassiskit.errors import SynthesisError

    with pytest.raises(SynthesisError, match="acceptance check"):
        hierarchical.quarter_car_sampled_design_timed(hierarchical.design_quarter_car(qz), 0.001, 0.0, 0.6, "robust",
                                                      mass_range, 3.0, (1.0,) + gains[1:])
    law = hierarchical.law(car, 0.001, comfort_scale=3.0, design="sampled")
    assert law.info["design_mass_kg"]["z"] == 500.0 and law.info["warp_gain"] == 3.0
    d500, _ = hierarchical.quarter_car_sampled_design_timed(hierarchical.design_quarter_car(qz, "robust", 500.0), 0.001,
                                                            0.0, 0.6, "robust", mass_range, 3.0, gains)
    assert qcd.sampled_margin(d500.controller, hierarchical.design_quarter_car(qz, "robust", 500.0), 0.0, mass_range,
                              gains) < 0
    assert d500.check.spectral_radius < 1
    assert laws.spectral_radius(law, fullcar.state_space(car)) < 1.0
