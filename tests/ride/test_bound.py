"""The certified lower bound (Lagrangian duality): strong duality at the maximizer, weak duality
against a feasible controller, the model's passive car, and the bound below simulated laws."""

import numpy as np
import pytest
import scipy.linalg

from chassiskit.errors import InputError
from chassiskit.ride import fullcar
from chassiskit.ride.control import bound, tuning
from chassiskit.ride.road import RoadSpec
from chassiskit.study.case import Case, run_case
from chassiskit.study.tuned_cars import ratios
from chassiskit.vehicle import preset

SEDAN = preset("sedan")
ROAD = RoadSpec(road_class="C", speed_kmh=100.0)


@pytest.fixture(scope="module")
def model():
    return bound.bound_model(SEDAN, "vertical", ROAD)


def _values(m, K):
    """Each output's rms [SI] of the full-state gain ``K`` (``u = -K X``) in the bound's model, by an
    independent Lyapunov solve."""
    Acl = m.A - m.Bu @ K
    assert np.all(np.linalg.eigvals(Acl).real < 0)
    S = scipy.linalg.solve_continuous_lyapunov(Acl, -m.G @ m.W @ m.G.T)
    out = {}
    for name, (Q, N, R) in m.forms.items():
        M = Q - N @ K - K.T @ N.T + K.T @ R @ K
        out[name] = float(np.sqrt(np.trace(M @ S)))
    return out


def test_the_models_passive_car_is_the_physical_cars(model):
    # reference: the passive car's Lyapunov covariance in fullcar.state_space's coordinates, with the
    # road displacements as first-order states of their own (an independent assembly of the same model)
    lin = tuning.linear_car(SEDAN)
    m = fullcar.state_space(lin)
    C, D = m.signal_rows(["tire_defl_1", "susp_travel_3"])
    n = m.A.shape[0]
    w0 = 2 * np.pi * ROAD.band[0] * ROAD.speed_ms
    A = np.block([[m.A, m.B[:, 8:]], [np.zeros((8, n)), -w0 * np.eye(8)]])
    G = np.vstack([np.zeros((n, 8)), np.eye(8)])
    S = scipy.linalg.solve_continuous_lyapunov(A, -G @ model.W @ G.T)
    Cr = np.hstack([C, D[:, 8:]])
    ref = np.sqrt(np.diag(Cr @ S @ Cr.T))
    np.testing.assert_allclose([model.passive["tire_defl_1"], model.passive["susp_travel_3"]], ref, rtol=1e-8)
    # the road velocity's intensity is ISO 8608's (lqg.road_velocity_intensity), lateral class A
    from chassiskit.ride.control.lqg import road_velocity_intensity

    np.testing.assert_allclose(np.diag(model.W), [road_velocity_intensity("C", 100.0)] * 4
                               + [road_velocity_intensity("A", 100.0)] * 4, rtol=1e-12)


def test_strong_duality_at_a_lagrangian_design(model):
    # a design that minimizes the Lagrangian at lam0 is the constrained optimum at its own values
    # (Lagrangian sufficiency), so the dual's maximum, found from another start, must equal its objective
    m = model
    point = {"travel_ratio": 1.0, "tire_ratio": 1.0, "force_rms_n": 300.0}
    cons = bound._constraints(m, point, 2000.0) + [(m.forms["seat_z_acc"], m.passive["seat_z_acc"], 1.0, "seat")]
    obj = (m.forms["body_z_acc"], m.passive["body_z_acc"])
    lam0 = np.array([0.3, 0.2, 0.1, 0.4] + [0.5] * 4 + [0.05] * 4 + [1e-4] * 4 + [0.2])
    _, E0, J00, _ = bound._dual(m, obj, [c[:3] for c in cons], lam0)
    limits = [(f, s, e, n) for (f, s, _, n), e in zip(cons, E0)]
    floor = np.array([bound.COMMAND_FLOOR if n.startswith("command") else 0.0 for *_, n in limits])
    g, E, J0, lam, _ = bound._maximize(m, obj, [c[:3] for c in limits], np.where(floor > 0, floor, 0.1), floor)
    assert g <= J00 * (1 + 1e-9)  # weak duality
    assert abs(g - J00) <= 1e-4 * J00, (g, J00)  # strong duality, to the optimizer's tolerance
    assert abs(J0 - g) <= 1e-4 * J00 and np.max(E / E0 - 1) <= 1e-3  # the maximizer's own design: feasible, optimal


def test_weak_duality_against_the_tuned_lqr(model):
    # the tuned LQR (another cost: pitch, roll and the command weighed) is a feasible controller for
    # the limits of its own values; any lam >= 0 gives a dual value below its objective
    m = model
    p = tuning.car_problem(SEDAN, "vertical")
    assert p.bandwidth_hz == m.bandwidth_hz == SEDAN.actuator_bandwidth_hz
    K = tuning.continuous_gain(p)
    nq = len(fullcar.DOF)
    so = fullcar.second_order(tuning.linear_car(SEDAN))
    S = np.linalg.solve(so.K, so.Br_k)
    # the LQR reads xi = q - S r: on the bound's states [q; q'; f; w; r] (the same lag and filter states)
    Kb = np.hstack([K, -K[:, :nq] @ S])
    v = _values(m, Kb)
    pas = m.passive
    body = v["body_z_acc"] / pas["body_z_acc"]
    point = {"travel_ratio": max(v[n] for n in tuning._TRAVEL) / max(pas[n] for n in tuning._TRAVEL),
             "tire_ratio": max(v[n] for n in tuning._TYRE) / max(pas[n] for n in tuning._TYRE),
             "force_rms_n": max(v[f"force_{j}"] for j in range(1, 5)),
             "seat_aw_ratio": v["seat_z_acc"] / pas["seat_z_acc"]}
    F = max(v[f"command_{j}"] for j in range(1, 5))
    cons = bound._constraints(m, point, F) + [(m.forms["seat_z_acc"], pas["seat_z_acc"], point["seat_aw_ratio"] ** 2, "s")]
    obj = (m.forms["body_z_acc"], pas["body_z_acc"])
    rng = np.random.default_rng(3)
    for _ in range(4):
        lam = rng.uniform(0.0, 2.0, len(cons))
        lam[12:16] = rng.uniform(1e-4, 1e-2, 4)
        g, *_ = bound._dual(m, obj, [c[:3] for c in cons], lam)
        assert g <= body ** 2 * (1 + 1e-9)
    lb = bound.lower_bound(SEDAN, point, model=m, command_limit_n=F)
    assert lb["body"]["converged"]
    assert lb["body_aw_ratio"] <= body * (1 + 1e-9)
    # it is the LQR's cost family that is not the constrained optimum: strictly below it here
    assert lb["body_aw_ratio"] < body - 0.005, (lb["body_aw_ratio"], body)


def test_the_lower_bound_is_below_the_simulated_laws():
    # one car, one road, 20 s: the rms of a 20 s run is within about 3 % of its stationary value
    # (test_tuning's stationary-vs-simulated check), so the tolerance is 0.03 in ratio
    road = RoadSpec(road_class="C", speed_kmh=100.0, duration_s=20.0, seed=1)
    _, passive = run_case(Case(SEDAN, "passive", road=road))
    m = bound.bound_model(SEDAN, "vertical", ROAD)
    for law in ("hinf", "lqg"):
        _, body = run_case(Case(SEDAN, law, road=road, actuators="vertical", sensors="ecu", sensor_noise=True))
        r = ratios(body, passive)
        lb = bound.lower_bound(SEDAN, r, model=m)
        # the dual is a bound whether or not the ascent converged; that it nearly did, the gap says
        for k in ("body", "seat"):
            assert abs(lb[k]["gap"]) <= 1e-3 * lb[k]["primal"], (law, k, lb[k])
        assert lb["body_aw_ratio"] <= r["body_aw_ratio"] + 0.03, (law, lb["body_aw_ratio"], r)
        assert lb["seat_aw_ratio"] <= r["seat_aw_ratio"] + 0.03, (law, lb["seat_aw_ratio"], r)


def test_a_bad_point_names_its_field(model):
    with pytest.raises(InputError) as e:
        bound.lower_bound(SEDAN, {"travel_ratio": 1.0, "tire_ratio": -1.0}, model=model)
    assert e.value.where == "point.tire_ratio"
