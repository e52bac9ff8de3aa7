"""Controllers on the full 14-DOF plant: stability, verified gamma, limits, comfort against passive."""

import numpy as np
import pytest

from chassiskit.errors import InputError
from chassiskit.ride import fullcar, road
from chassiskit.ride.codegen.compiler import find_compiler
from chassiskit.ride.control import centralized, hierarchical, laws
from chassiskit.ride.control.hinf import closed_loop
from chassiskit.ride.control.norms import sigma_max
from chassiskit.ride.simulation import simulate
from chassiskit.study.case import Case, run_case

SPEC = road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60, duration_s=20, dt_s=0.001, seed=1)


@pytest.fixture(scope="module")
def runs():
    from chassiskit.vehicle import preset

    car = preset("wu2014")
    w = road.generate(SPEC, car.wheelbase)
    out = {}
    for name in ("passive", "skyhook", "groundhook", "lqr", "hinf"):
        out[name] = run_case(Case(car, name, wheel_input=w, time_cycle=True))
    return out


def test_closed_loops_stable(runs):
    for name in ("lqr", "hinf"):
        assert runs[name][1]["closed_loop_spectral_radius"] < 1.0, name


def test_centralized_gamma_is_the_verified_norm(car):
    """The reported gamma equals the closed loop's peak from an independent dense sweep (sigma_max)."""
    d = centralized.design(car)
    G = centralized.centralized_plant(car)
    cl = closed_loop(G, d.controller, len(centralized.MEASUREMENTS), 8)
    assert np.max(np.linalg.eigvals(cl.A).real) < 0
    w = np.geomspace(0.1, 1e4, 4000)
    sweep = sigma_max(cl, w).max()
    assert sweep <= d.gamma_verified * (1 + 1e-6)  # a sweep can only miss the peak, never exceed it
    assert sweep == pytest.approx(d.gamma_verified, rel=5e-3)


@pytest.fixture(scope="module")
def seed_runs():
    """Passive, LQR and H-infinity metrics on 6 roads like SPEC's (seeds 1..6)."""
    from dataclasses import replace

    from chassiskit.vehicle import preset

    car = preset("wu2014")
    out = {k: [] for k in ("passive", "lqr", "hinf")}
    for seed in range(1, 7):
        w = road.generate(replace(SPEC, seed=seed), car.wheelbase)
        for name in out:
            out[name].append(run_case(Case(car, name, wheel_input=w))[1])
    return out


@pytest.mark.parametrize("name", ["lqr", "hinf"])
def test_active_beats_passive_without_breaking_limits(seed_runs, name):
    """On each of 6 roads: seat a_w below 0.85 x passive and each of seat vertical, body lateral, roll and yaw
    acceleration std lower; on average over the roads, each of those at least 3 % lower, but LQR's roll at
    least 2 % (its mean ratio 0.959 on these roads, 0.971 on the roads before the short-road synthesis;
    0.95-0.98 from road to road), the tyre limit exceeded no more often than passive (the mean difference,
    paired by road; one road's fraction moves by 0.1 % of time either way), and the suspension travel limit
    never reached."""
    ratios = {ch: [] for ch in ("seat_z_acc", "body_y_acc", "body_roll_acc", "body_yaw_acc")}
    for p, a in zip(seed_runs["passive"], seed_runs[name]):
        assert a["iso2631"]["seat_z_aw"] < 0.85 * p["iso2631"]["seat_z_aw"]
        for ch in ratios:
            ratios[ch].append(a["std"][ch] / p["std"][ch])
            assert ratios[ch][-1] < 1.0, ch
    for ch, r in ratios.items():
        assert np.mean(r) < (0.98 if (name, ch) == ("lqr", "body_roll_acc") else 0.97), (ch, r)
    d = [a["limits"]["tire_defl_exceed_frac"] - p["limits"]["tire_defl_exceed_frac"]
         for p, a in zip(seed_runs["passive"], seed_runs[name])]
    assert np.mean(d) <= 0.0, d
    assert all(a["limits"]["susp_travel_exceed_frac"] == 0.0 for a in seed_runs[name])  # never reached here


def test_heave_lqr_lowers_hinf_does_not(runs):
    """Body heave: the quadratic-cost LQR lowers it; the H-infinity design, bounded by the wheel-hop
    invariant point, does not (documented in chassiskit.ride.control.centralized)."""
    p = runs["passive"][1]
    assert runs["lqr"][1]["std"]["body_z_acc"] < 0.97 * p["std"]["body_z_acc"]
    assert runs["lqr"][1]["iso2631"]["body_z_aw"] < p["iso2631"]["body_z_aw"]
    assert runs["hinf"][1]["std"]["body_z_acc"] == pytest.approx(p["std"]["body_z_acc"], rel=0.05)


def test_groundhook_holds_the_wheels(runs):
    """Groundhook damps the wheels to the ground: tyre deflection falls (a flipped sign would raise it)."""
    p, g = runs["passive"][1], runs["groundhook"][1]
    for i in range(1, 5):
        assert g["std"][f"tire_defl_{i}"] < 0.97 * p["std"][f"tire_defl_{i}"]  # measured 0.94-0.96; flipped sign: 1.00
    assert g["limits"]["tire_defl_exceed_frac"] < p["limits"]["tire_defl_exceed_frac"]


def test_skyhook_improves_seat(runs):
    assert runs["skyhook"][1]["std"]["seat_z_acc"] < 0.8 * runs["passive"][1]["std"]["seat_z_acc"]


def test_forces_never_exceed_the_limit(car):
    w = road.generate(road.RoadSpec(duration_s=3.0, seed=2), car.wheelbase)
    res, body = run_case(Case(car, "hinf", wheel_input=w, force_limit=150.0))
    assert np.abs(res.u).max() <= 150.0
    assert body["limits"]["force_saturated_frac"] > 0.05  # the limit is active, and counted


def test_control_cycle_time_measured(runs):
    for name in ("skyhook", "lqr", "hinf"):
        ns = runs[name][1]["control_cycle_ns"]
        assert np.isfinite(ns) and 1.0 < ns < 1e6, name
        assert runs[name][1]["control_cycle_source"] == ("C step" if find_compiler() else "generated law")
    assert runs["passive"][1]["control_cycle_ns"] is None and runs["passive"][1]["control_cycle_source"] is None


def test_hierarchical_strategies_and_twins(car):
    """Per-corner strategies; the compiled kernel and its twin agree with the upper level on.

    (Semi-active clipping is left out here: a switch decided on a value that is zero to rounding
    can go either way in the two builds, and the trajectories then part; its property is tested
    on both builds in test_simulate.py.)"""
    assert hierarchical.strategies("lqr") == ("lqr",) * 8
    with pytest.raises(InputError, match="did you mean 'hinf'"):
        hierarchical.strategies("hinff")
    with pytest.raises(InputError, match="eight"):
        hierarchical.strategies("hinf,lqr")
    model = fullcar.state_space(car)
    w = road.generate(road.RoadSpec(duration_s=0.5, seed=3), car.wheelbase)
    law = hierarchical.law(car, w.dt, strategy="hinf,hinf,hinf,hinf,lqr,lqr,passive,passive")
    a = simulate(model, w, law, kernel="numba")
    b = simulate(model, w, law, kernel="numpy")
    np.testing.assert_allclose(a.y, b.y, rtol=1e-9, atol=1e-9 * np.abs(a.y).max())
    assert np.any(a.u != 0)


@pytest.mark.parametrize("ecu_cycle_s, steps", [(0.0035, 4), (0.004, 4), (0.0002, 1), (0.0120000001, 13)])
def test_ecu_cycle_sets_the_period_in_whole_steps(car, ecu_cycle_s, steps):
    """The period is the ECU's cycle time rounded up to whole 1 ms steps (a time of exactly k steps is k
    steps); nothing is timed, and the run equals the one given that period directly, bit for bit."""
    w = road.generate(road.RoadSpec(duration_s=0.3, seed=1), car.wheelbase)
    res, body = run_case(Case(car, "skyhook", wheel_input=w, ecu_cycle_s=ecu_cycle_s))
    assert body["control_period_s"] == pytest.approx(steps * 0.001, rel=1e-12)
    assert body["control_cycle_ns"] is None and body["plant_step_ns"] is None and body["control_cycle_source"] is None
    same, _ = run_case(Case(car, "skyhook", wheel_input=w, control_period_s=steps * 0.001))
    assert np.array_equal(res.y, same.y)


def test_time_cycle_times_the_law_on_request(car):
    """Timed only when asked: the C step where a C compiler exists (CI installs one), else the generated
    law; ``cycle_source="generated law"`` asks for the latter; nothing else in the body changes."""
    w = road.generate(road.RoadSpec(duration_s=0.2, seed=1), car.wheelbase)
    plain = run_case(Case(car, "skyhook", wheel_input=w))[1]
    timed = run_case(Case(car, "skyhook", wheel_input=w, time_cycle=True))[1]
    generated = run_case(Case(car, "skyhook", wheel_input=w, time_cycle=True, cycle_source="generated law"))[1]
    assert plain["control_cycle_ns"] is None and plain["plant_step_ns"] is None
    assert timed["control_cycle_source"] == ("C step" if find_compiler() else "generated law")
    assert generated["control_cycle_source"] == "generated law" and 0 < generated["control_cycle_ns"] < 1e6
    assert 0 < timed["control_cycle_ns"] < 1e6 and 0 < timed["plant_step_ns"] < 1e6  # ns per cycle: a law of 16 gains
    measured = ("control_cycle_ns", "plant_step_ns", "control_cycle_source", "synthesis_s")  # synthesis_s: the build time
    assert {k: v for k, v in timed.items() if k not in measured} == {k: v for k, v in plain.items() if k not in measured}
    with pytest.raises(InputError, match="cycle_source"):
        Case(car, "skyhook", wheel_input=w, time_cycle=True, cycle_source="wall clock")


def test_a_law_with_a_road_feedforward_times_the_generated_law(car):
    """The C export writes no road feedforward: such a law's cycle is the generated law's."""
    from chassiskit.ride import fullcar, timing

    law = hierarchical.law(car, 0.001, strategy="passive", upper_level="printed_equations")
    ns, source = timing.cycle_ns(law, fullcar.state_space(car))
    assert source == "generated law" and 0 < ns < 1e6


def test_unknown_option(car):
    w = road.generate(road.RoadSpec(duration_s=0.2, seed=1), car.wheelbase)
    with pytest.raises(InputError, match="unknown option 'c_skyy'.*did you mean 'c_sky_y'"):
        run_case(Case(car, "skyhook", wheel_input=w, controller_options={"c_skyy": 1.0}))


def test_an_unlimited_force_times_the_generated_law(car):
    """The C export writes a finite clip only: with no force limit the generated law is timed (on any host)."""
    from chassiskit.ride import fullcar, timing
    from chassiskit.ride.control import semiactive

    ns, source = timing.cycle_ns(semiactive.skyhook(0.001), fullcar.state_space(car), float("inf"))
    assert source == "generated law" and 0 < ns < 1e6
    with pytest.raises(InputError, match="cycle source"):
        timing.cycle_ns(semiactive.skyhook(0.001), fullcar.state_space(car), float("inf"), "C step")
