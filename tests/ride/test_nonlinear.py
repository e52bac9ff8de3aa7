"""The nonlinear car (damper curves, end stops, tyre lift-off, actuator dynamics) against an independent integrator.

The reference integrates the 14-DOF equations of motion with ``scipy.integrate.solve_ivp`` (DOP853,
tight tolerances), sample interval by sample interval (the road is a straight line between samples and
a law's command is held between its instants), with every nonlinear element written here from its
definition in ``chassiskit.conventions`` ("Nonlinear elements"): the element forces themselves, not
the engine's corrections to the linear car. Only the car's linear matrices (M, C, K and the element
rows of :func:`chassiskit.ride.fullcar.second_order`, tested on their own) are the library's.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from chassiskit.errors import InputError, SimulationError
from chassiskit.ride import fullcar, road
from chassiskit.ride.control.semiactive import skyhook
from chassiskit.ride.simulation import simulate
from chassiskit.vehicle import preset

G = 9.81
ACC = ("seat_z_acc", "body_z_acc", "body_pitch_acc", "body_roll_acc")
CURVE = {"velocity_m_s": [-1.0, -0.3, 0.0, 0.1, 1.0], "force_n": [-1100.0, -500.0, 0.0, 250.0, 1900.0]}


def harsh_car(**extra):
    """wu2014 with a digressive asymmetric damper, bump and rebound stops (one progressive), tyre lift-off."""
    fields = dict(damper_curve_z=CURVE, bump_stop_clearance_m=0.035, bump_stop_stiffness=8e4,
                  bump_stop_stiffness_cubic=2e7, rebound_stop_clearance_m=0.04, rebound_stop_stiffness=6e4, tire_lift_off=True)
    return preset("wu2014").replace(**{**fields, **extra})


def harsh_road(duration_s=2.0, seed=3):
    """ISO 8608 class C at 100 km/h: the harsh car's wheels leave the ground ~5 % and its stops engage ~2 % of the time."""
    car = preset("wu2014")
    return road.generate(road.RoadSpec(road_class="C", speed_kmh=100, duration_s=duration_s, dt_s=0.001, seed=seed,
                                       lateral=True), car.wheelbase)


def reference(car, w, law=None, force_limit=2000.0):
    """The car on the road ``w`` from the linear car's equilibrium on its first sample (as ``simulate`` starts),
    by solve_ivp from the element definitions.

    Returns the outputs ``ACC`` and the suspension travels at the samples, and per sample whether any
    wheel is off the ground and whether any stop is engaged."""
    so = fullcar.second_order(car)
    n = so.M.shape[0]
    els = {e.name: e for e in so.elements}
    Jz = np.array([els[f"susp_z_{i}"].J for i in range(1, 5)])
    Jtz = np.array([els[f"tire_z_{i}"].J for i in range(1, 5)])
    Jty = np.array([els[f"tire_y_{i}"].J for i in range(1, 5)])
    kt = np.array(car.corner("tire_stiffness_z"))
    kty = np.array(car.corner("tire_stiffness_y"))
    cz = np.array(car.corner("susp_damping_z"))
    # the linear elements other than the vertical dampers and the tyres
    K = so.K - sum(kt[i] * np.outer(Jtz[i], Jtz[i]) + kty[i] * np.outer(Jty[i], Jty[i]) for i in range(4))
    C = so.C - sum(cz[i] * np.outer(Jz[i], Jz[i]) for i in range(4))
    Minv = np.linalg.inv(so.M)
    # static tyre loads: K_total q = weights (down), each tyre's load k_t times its compression
    weight = np.zeros(n)
    dof = fullcar.DOF
    for name in ("zc", "zu_1", "zu_2", "zu_3", "zu_4", "zp"):
        weight[dof.index(name)] = -so.M[dof.index(name), dof.index(name)] * G
    q_static = np.linalg.solve(so.K, weight)
    load = -kt * (Jtz @ q_static)
    cv, cf = np.array(CURVE["velocity_m_s"]), np.array(CURVE["force_n"])

    def damper(v):  # piecewise linear, the end segments extended
        j = np.clip(np.searchsorted(cv, v) - 1, 0, cv.size - 2)
        return cf[j] + (cf[j + 1] - cf[j]) / (cv[j + 1] - cv[j]) * (v - cv[j])

    def stop(d):
        f = np.zeros(4)
        p = d + car.bump_stop_clearance_m
        f = np.where(p < 0, -car.bump_stop_stiffness * p - car.bump_stop_stiffness_cubic * p ** 3, f)
        p = d - car.rebound_stop_clearance_m
        return np.where(p > 0, -car.rebound_stop_stiffness * p, f)

    tau = None if car.actuator_bandwidth_hz is None else 1.0 / (2 * np.pi * car.actuator_bandwidth_hz)
    model = fullcar.state_space(car)
    if law is not None:
        Cm, Dm = model.signal_rows(law.measurements)
        vrel = [law.measurements.index(v) for v in law.vrel]
    t = w.t
    R = np.asarray(w.r)
    rate = np.diff(R, axis=0) / np.diff(t)[:, None]

    def rhs(tt, y, k, cmd):
        q, qd = y[:n], y[n:2 * n]
        r = R[k] + rate[k] * (tt - t[k])
        d, v = Jz @ q, Jz @ qd
        fs = -damper(v) + stop(d)  # along each suspension (positive extends it)
        ez = Jtz @ q - r[:4]
        ey = Jty @ q - r[4:]
        on = ez <= load / kt if car.tire_lift_off else np.ones(4, bool)
        fz = np.where(on, -kt * ez, -load)  # perturbation from static: the static load lost when off the ground
        fy = np.where(on, -kty * ey, 0.0)
        F = -K @ q - C @ qd + Jz.T @ fs + Jtz.T @ fz + Jty.T @ fy
        dy = np.zeros_like(y)
        if law is not None:
            ua = y[2 * n:]
            if tau is None:
                u = cmd
            else:
                u = ua
                dy[2 * n:] = (cmd - ua) / tau
            F = F + so.Bu @ u
        dy[:n] = qd
        dy[n:2 * n] = Minv @ F
        return dy

    y = np.zeros(2 * n + (8 if law is not None else 0))
    y[:n] = np.linalg.solve(so.K, so.Br_k @ R[0])
    out = np.zeros((t.size, len(ACC) + 4))
    flags = np.zeros((t.size, 2), bool)
    cmd = np.zeros(8)
    for k in range(t.size):
        q = y[:n]
        if law is not None:  # the law at this instant, from the state now
            x = y[:2 * n]
            u_now = y[2 * n:] if tau is not None else cmd
            m = Cm @ x + Dm @ np.concatenate([u_now, R[k]])
            c = law.Dc @ m
            c = np.where(np.array(law.semi_active) & (c * m[vrel] > 0), 0.0, c)
            cmd = np.clip(c, -force_limit, force_limit)
        dy = rhs(t[k], y, min(k, t.size - 2), cmd)
        acc = dy[n:2 * n]
        out[k, :len(ACC)] = [acc[dof.index(d)] for d in ("zp", "zc", "pitch", "roll")]
        d = Jz @ q
        out[k, len(ACC):] = d
        ez = Jtz @ q - R[k, :4]
        flags[k, 0] = car.tire_lift_off and bool(np.any(ez > load / kt))
        flags[k, 1] = bool(np.any(d < -car.bump_stop_clearance_m) or np.any(d > car.rebound_stop_clearance_m))
        if k + 1 < t.size:
            sol = solve_ivp(rhs, (t[k], t[k + 1]), y, method="DOP853", rtol=1e-9, atol=1e-12, args=(k, cmd))
            y = sol.y[:, -1]
    return out, flags


def check_against_reference(res, ref, flags):
    for j, name in enumerate(ACC):
        assert np.std(res.channel(name)) == pytest.approx(np.std(ref[:, j]), rel=0.02), name
    travel = np.max(np.abs(np.array([res.channel(f"susp_travel_{i}") for i in range(1, 5)])))
    assert travel == pytest.approx(np.max(np.abs(ref[:, len(ACC):])), rel=0.03)
    m = res.metrics()
    lift, stop = flags.mean(axis=0)
    assert 0.01 < lift < 0.15 and 0.01 < stop < 0.15, (lift, stop)  # a harsh road: both happen, a few % of the time
    assert m.limits.lift_off_frac == pytest.approx(lift, rel=0.15, abs=0.003)
    assert m.limits.bump_stop_frac == pytest.approx(stop, rel=0.15, abs=0.003)


@pytest.fixture(scope="module")
def passive_reference():
    car, w = harsh_car(), harsh_road()
    return car, w, reference(car, w)


@pytest.mark.parametrize("kernel", ["numba", "numpy"])
def test_passive_nonlinear_car_against_solve_ivp(kernel, passive_reference):
    car, w, (ref, flags) = passive_reference
    res = simulate(car, w, kernel=kernel)
    check_against_reference(res, ref, flags)


def test_skyhook_with_a_10_hz_actuator_against_solve_ivp():
    # the law keeps the body calmer: stops nearer (25 mm) to engage them a few % of the time
    car, w = harsh_car(actuator_bandwidth_hz=10.0, bump_stop_clearance_m=0.025, rebound_stop_clearance_m=0.025), harsh_road()
    law = skyhook(w.dt)
    res = simulate(car, w, law, force_limit=2000.0)
    ref, flags = reference(car, w, law, force_limit=2000.0)
    check_against_reference(res, ref, flags)


def still_road(duration_s=3.0, dt=0.001):
    t = np.arange(int(round(duration_s / dt)) + 1) * dt
    return road.WheelInput(t, np.zeros((t.size, 4)), np.zeros((t.size, 4)))


def test_a_straight_damper_curve_is_the_linear_damper():
    car = preset("wu2014")
    c = car.susp_damping_z
    line = car.replace(damper_curve_z={"velocity_m_s": [-2.0, 0.0, 3.0], "force_n": [-2 * c, 0.0, 3 * c]})
    w = harsh_road(duration_s=1.0)
    lin, nl = simulate(car, w), simulate(line, w)
    assert nl.events is not None and lin.events is None  # the curve's car went through the nonlinear kernel
    scale = np.abs(lin.outputs).max(axis=1)
    stepped = scale > 0
    err = np.abs(nl.outputs - lin.outputs).max(axis=1)[stepped] / scale[stepped]
    assert err.max() <= 1e-12


def energy(car, states):
    """Kinetic plus potential energy [J] of the unforced car (no road): the linear springs and the stops."""
    so = fullcar.second_order(car)
    n = so.M.shape[0]
    q, qd = states[:, :n], states[:, n:]
    e = 0.5 * np.einsum("ki,ij,kj->k", qd, so.M, qd) + 0.5 * np.einsum("ki,ij,kj->k", q, so.K, q)
    d = q @ np.array([e.J for e in so.elements[:4]]).T
    p = np.minimum(d + car.bump_stop_clearance_m, 0.0)
    e += (0.5 * car.bump_stop_stiffness * p ** 2 + 0.25 * car.bump_stop_stiffness_cubic * p ** 4).sum(axis=1)
    p = np.maximum(d - car.rebound_stop_clearance_m, 0.0)
    e += (0.5 * car.rebound_stop_stiffness * p ** 2).sum(axis=1)
    return e


def test_stops_and_a_curve_only_take_energy_out():
    """No road: from a body pushed 60 mm down and pitched, released at rest, the energy decays and never grows."""
    car = harsh_car(tire_lift_off=False, bump_stop_clearance_m=0.02)
    model = fullcar.state_space(car)
    x0 = np.zeros(model.A.shape[0])
    x0[fullcar.DOF.index("zc")] = -0.06
    x0[fullcar.DOF.index("pitch")] = 0.02
    res = simulate(model, still_road(), start=x0, keep_states=True)
    assert res.metrics().limits.bump_stop_frac > 0.01  # the stops did act
    e = energy(car, res.states)
    assert e[-1] < 0.01 * e[0]
    assert np.all(np.diff(e) <= 1e-9 * e[0]), np.diff(e).max() / e[0]


def test_rate_limit_and_force_limit_hold():
    car = harsh_car(actuator_bandwidth_hz=30.0, actuator_rate_limit_n_per_s=5e3)
    w = harsh_road(duration_s=1.0)
    res = simulate(car, w, skyhook(w.dt), force_limit=300.0)
    u = res.u
    assert np.abs(u).max() <= 300.0 and np.abs(u).max() > 200.0
    rate = np.abs(np.diff(u, axis=0)).max() / w.dt
    assert 0.9 * 5e3 < rate <= 5e3 * (1 + 1e-9)  # the limit was reached, and held


def test_static_corner_loads_balance_the_weight():
    """Statics: the four loads carry every mass's weight, and its moments about the CG's x and y axes."""
    car = preset("wu2014").replace(unsprung_mass={"front": 45, "rear": 38})
    loads = fullcar.static_corner_loads(car)
    x, y = car.corner_positions()
    mu = np.array(car.corner("unsprung_mass"))
    mp = car.seat_mass
    assert loads.sum() == pytest.approx(G * (car.sprung_mass + mp + mu.sum()), rel=1e-12)
    assert loads @ x == pytest.approx(G * (mp * car.seat_longitudinal_offset + mu @ x), rel=1e-9)
    assert loads @ y == pytest.approx(G * (-mp * car.seat_lateral_offset + mu @ y), rel=1e-9)


def test_linear_car_json_unchanged_and_nonlinear_adds_two_fractions():
    w = harsh_road(duration_s=0.5)
    lin = simulate(preset("wu2014"), w).metrics().to_dict()
    assert set(lin["limits"]) == {"susp_travel_exceed_frac", "tire_defl_exceed_frac", "force_saturated_frac"}
    nl = simulate(harsh_car(), w).metrics().to_dict()
    assert set(nl["limits"]) - set(lin["limits"]) == {"lift_off_frac", "bump_stop_frac"}


@pytest.mark.parametrize("kernel", ["numba", "numpy"])
@pytest.mark.parametrize("with_law", [False, True])
def test_batch_of_a_nonlinear_car_is_each_run(kernel, with_law):
    """The batched nonlinear kernel: each run's forces and events the single run's bit for bit, its outputs
    (one BLAS product for all runs) to rounding."""
    from chassiskit.ride.batch import simulate_batch

    car = harsh_car(actuator_bandwidth_hz=10.0, actuator_rate_limit_n_per_s=5e4)
    roads = [harsh_road(duration_s=0.5, seed=s) for s in (3, 4, 5)]
    law = skyhook(roads[0].dt) if with_law else None
    batch = simulate_batch(car, roads, law, force_limit=2000.0, kernel=kernel, latency_s=0.002)
    for w, b in zip(roads, batch):
        one = simulate(car, w, law, force_limit=2000.0, kernel=kernel, latency_s=0.002)
        assert np.array_equal(one.inputs, b.inputs) and np.array_equal(one.events, b.events)
        assert np.array_equal(one.saturated, b.saturated)
        scale = np.abs(one.outputs).max(axis=1)
        ok = scale > 0
        assert (np.abs(one.outputs - b.outputs).max(axis=1)[ok] / scale[ok]).max() < 1e-12
        assert np.array_equal(scale > 0, np.abs(b.outputs).max(axis=1) > 0)
    assert batch[0].events.mean() > 0  # the elements acted


def test_batch_reports_a_run_whose_stop_got_too_stiff():
    from chassiskit.ride.batch import simulate_batch

    car = harsh_car(bump_stop_clearance_m=0.005, bump_stop_stiffness=0.0, bump_stop_stiffness_cubic=1e13)
    out = simulate_batch(car, [harsh_road(duration_s=0.5, seed=s) for s in (3, 4)], on_error="return")
    assert all(isinstance(r, SimulationError) and "compressed so far" in str(r) for r in out)


def test_numpy_twin_with_a_law_and_lag_matches_the_compiled_kernel():
    car = harsh_car(actuator_bandwidth_hz=10.0, actuator_rate_limit_n_per_s=5e4)
    w = harsh_road(duration_s=0.5)
    law = skyhook(w.dt)
    a = simulate(car, w, law, force_limit=2000.0)
    b = simulate(car, w, law, force_limit=2000.0, kernel="numpy")
    scale = np.abs(a.outputs).max(axis=1)
    ok = scale > 0
    assert (np.abs(a.outputs - b.outputs).max(axis=1)[ok] / scale[ok]).max() < 1e-9
    assert np.array_equal(a.events, b.events)


def test_exact_stationary_std_refuses_a_nonlinear_car():
    from chassiskit.ride.stationary import stationary_std

    with pytest.raises(InputError, match="linear theory"):
        stationary_std(fullcar.state_space(harsh_car()), road.RoadSpec(), 3.7)


def test_a_stop_too_stiff_for_the_step_is_refused():
    w = harsh_road(duration_s=0.5)
    with pytest.raises(SimulationError, match="bump stop of corner 1 .* too stiff for the time step 0.001 s"):
        simulate(harsh_car(bump_stop_stiffness=1e8), w)
    # a cubic stop that stiffens beyond the step during the run stops it, naming the time and the corner
    with pytest.raises(SimulationError, match=r"at t = .* the end stop of corner \d is compressed so far"):
        simulate(harsh_car(bump_stop_clearance_m=0.005, bump_stop_stiffness=0.0, bump_stop_stiffness_cubic=1e13), w)


def test_every_law_runs_on_the_nonlinear_car(capsys):
    from chassiskit.cli import main

    for law in ("skyhook", "groundhook", "lqr", "hierarchical"):
        code = main(["ride", "simulate", "--vehicle-file", str(write_car(harsh_car(actuator_bandwidth_hz=10.0))),
                     "--controller", law, "--road-class", "C", "--speed-kmh", "100", "--duration-s", "1", "--json"])
        out, err = capsys.readouterr()
        assert code == 0, (law, err)
        d = json.loads(out)
        assert 0.0 < d["limits"]["lift_off_frac"] < 0.2 and "bump_stop_frac" in d["limits"], law


_TMP = []


def write_car(car):
    import tempfile

    from chassiskit.vehicle import to_toml

    f = tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False)
    f.write(to_toml(car))
    f.close()
    _TMP.append(f.name)
    return f.name


BAD = [
    ("damper_curve_z = { velocity_m_s = [0.0, -1.0], force_n = [0.0, 1.0] }", "damper_curve_z", "velocities must increase"),
    ("damper_curve_z = { velocity_m_s = [-1.0, 1.0], force_n = [100.0, 200.0] }", "damper_curve_z", "through (0, 0)"),
    ("damper_curve_z = { velocity_m_s = [-1.0, 0.0, 1.0], force_n = [-1.0, 0.0, -2.0] }", "damper_curve_z", "not monotone"),
    ("damper_curve_z = { velocity_m_s = [0.0], force_n = [0.0] }", "damper_curve_z", "at least two points"),
    ("damper_curve_z = { velocity_m_s = [-1.0, 0.0], force_n = [-1.0] }", "damper_curve_z", "one force per velocity"),
    ("damper_curve_z = { front = { velocity_m_s = [-1.0, 1.0], force_n = [-1.0, 1.0] } }", "damper_curve_z", "four tables"),
    ("bump_stop_clearance_m = -0.01\nbump_stop_stiffness = 1e5", "bump_stop_clearance_m", ">= 0"),
    ("bump_stop_clearance_m = 0.05\nbump_stop_stiffness = -1.0", "bump_stop_stiffness", ">= 0"),
    ("bump_stop_stiffness = 1e5", "bump_stop_stiffness", "needs bump_stop_clearance_m"),
    ("rebound_stop_clearance_m = 0.05", "rebound_stop_clearance_m", "needs rebound_stop_stiffness"),
    ("rebound_stop_clearance_m = 0.05\nrebound_stop_stiffness_cubic = [1e7, 1e7]", "rebound_stop_stiffness_cubic",
     "2 numbers"),
    ("bump_stop_clearance_m = 0.05\nbump_stop_stiffness = 'hard'", "bump_stop_stiffness", "must be"),
    ("tire_lift_off = 1", "tire_lift_off", "true or false"),
    ("actuator_bandwidth_hz = 0.0", "actuator_bandwidth_hz", "> 0"),
    ("actuator_rate_limit_n_per_s = -5.0", "actuator_rate_limit_n_per_s", "> 0"),
]


@pytest.mark.parametrize("line, field, words", BAD, ids=[b[1] + "-" + b[2].split()[0] for b in BAD])
def test_bad_element_values_exit_2_naming_the_field(capsys, tmp_path, line, field, words):
    from chassiskit.cli import main
    from chassiskit.vehicle import to_toml

    f = tmp_path / "car.toml"
    f.write_text(to_toml(preset("wu2014")) + line + "\n")
    code = main(["ride", "model", "--vehicle-file", str(f), "--json"])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and f"field '{field}'" in lines[0] and words in lines[0], err


def test_model_json_reports_the_static_corner_loads(capsys):
    from chassiskit.cli import main

    code = main(["ride", "model", "--vehicle", "wu2014", "--json"])
    d = json.loads(capsys.readouterr()[0])
    assert code == 0
    np.testing.assert_allclose(d["static_corner_loads_n"], fullcar.static_corner_loads(preset("wu2014")), rtol=1e-15)
    assert sum(d["static_corner_loads_n"]) == pytest.approx(G * (730 + 100 + 4 * 40), rel=1e-12)


def test_element_fields_round_trip_through_toml_and_keep_a_linear_car_as_before():
    import tomllib

    from chassiskit.vehicle import from_mapping, to_toml

    base = preset("wu2014")
    soft = {"velocity_m_s": [-1.0, 0.0, 1.0], "force_n": [-800.0, 0.0, 1600.0]}
    car = base.replace(damper_curve_z={"front": CURVE, "rear": soft}, bump_stop_clearance_m=[0.03, 0.03, 0.04, 0.04],
                       bump_stop_stiffness=1e5, tire_lift_off=True, actuator_rate_limit_n_per_s=3e4)
    assert from_mapping(tomllib.loads(to_toml(car))) == car
    assert car.corner("damper_curve_z")[2].force(0.5) == pytest.approx(800.0, rel=1e-15)
    assert car.corner("bump_stop_clearance_m") == (0.03, 0.03, 0.04, 0.04) and car.corner("rebound_stop_stiffness") is None
    one = car.replace(**{"damper_curve_z.rear": CURVE})
    assert one.damper_curve_z.force(-0.3) == -500.0  # all four corners alike again: stored as one curve
    assert base.to_dict() == from_mapping(tomllib.loads(to_toml(base))).to_dict()
    assert not any(name in to_toml(base) for name in ("damper", "stop", "lift", "actuator"))
    assert not base.is_nonlinear and fullcar.state_space(base).nonlinear is None
