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
