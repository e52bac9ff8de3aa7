"""Replaying a simulation through a law outside the simulator: the measurements it saw at each control
instant, and the commands the generated law (:mod:`.lawgen`) gives for them. Checks that generated code
(numba or C, :mod:`.compiler`) does what the engine did."""

from __future__ import annotations

import numpy as np

from ..law import DiscreteLaw
from ..metrics import DEFAULT_FORCE_LIMIT_N
from .c import N_CMD


def recorded_measurements(model, road, law: DiscreteLaw, applied: np.ndarray, start: str = "equilibrium") -> np.ndarray:
    """The measurements ``law`` saw at each control instant of a simulation whose applied forces were ``applied``.

    The plant is stepped again in its own coordinates with the simulation's applied forces
    (``SimulationResult.u``), from the same start, and the law's measurements formed at each
    control instant ``k`` (every ``period_s / dt`` steps) as the kernel forms them: ``m = Cm x_k +
    Dm_w w_k + Dm_u u_(k-1)`` (the force applied up to that instant). The plant is stable and
    open-loop here, so these equal the kernel's to rounding (checked by :func:`python_commands`
    reproducing the simulation's commands). Returns (n_control, n_meas), in ``law.measurements`` order.
    """
    from ..discretize import discretize
    from ..engine.prepare import equilibrium_state

    nu = model.n_actuators
    W = np.asarray(road.r, dtype=float)
    dt = road.dt
    every = int(round(law.period_s / dt))
    Ad, Bu, Bw0, Bw1 = discretize(model.A, model.B[:, :nu], model.B[:, nu:], dt)
    Cm, Dm = model.signal_rows(law.measurements)
    x = equilibrium_state(model, W[0]) if start == "equilibrium" else np.zeros(model.A.shape[0])
    rows = []
    prev = np.zeros(nu)
    n = W.shape[0]
    for k in range(n):
        if k % every == 0:
            rows.append(Cm @ x + Dm[:, :nu] @ prev + Dm[:, nu:] @ W[k])
        x = Ad @ x + Bu @ applied[k] + Bw0 @ W[k] + Bw1 @ W[min(k + 1, n - 1)]
        prev = applied[k]
    return np.array(rows)


def python_commands(law: DiscreteLaw | None, meas: np.ndarray, force_limit: float = DEFAULT_FORCE_LIMIT_N):
    """The Python/numba law's forces for the measurement rows ``meas`` (n, n_meas), from a zero state.

    The law is :mod:`chassiskit.ride.codegen.lawgen`'s generated cycle (its commands equal the simulation
    kernel's bit for bit). Returns forces (n, 8) [N] and saturation flags (n,).
    """
    n = meas.shape[0]
    if law is None:
        return np.zeros((n, N_CMD)), np.zeros(n, dtype=bool)
    from .lawgen import law_module

    mod, g = law_module(law)
    order = [law.measurements.index(s) for s in g.measurements]
    nc = law.Ac.shape[0]
    passive_mask = np.array(g.semi_active, dtype=np.bool_)
    vrel_index = np.array([g.measurements.index(v) if s else 0 for s, v in zip(g.semi_active, g.vrel)], dtype=np.int64)
    ffP = np.zeros(1) if g.feedforward is None else np.asarray(g.feedforward.params, dtype=float)
    z = np.zeros
    xc, o, t, t8, cmd, ff, err, out = z(nc), z(N_CMD + nc), z(N_CMD + nc), z(N_CMD), z(N_CMD), z(N_CMD), z(N_CMD), z(N_CMD)
    u_max = np.full(N_CMD, float(force_limit))
    wk = np.zeros(8)
    forces = np.zeros((n, N_CMD))
    sat = np.zeros(n, dtype=bool)
    M = np.ascontiguousarray(meas[:, order], dtype=float)
    for k in range(n):
        sat[k] = mod.cycle(wk, xc, M[k], o, t, t8, cmd, ff, err, out, u_max, passive_mask, vrel_index, ffP,
                           bool(g.carry_error), mod.DIMS)
        forces[k] = out
    return forces, sat


def relative_difference(c: np.ndarray, p: np.ndarray) -> float:
    """``max |c - p| / max |p|`` over every actuator and cycle (0 when both are all zero)."""
    scale = float(np.max(np.abs(p))) if p.size else 0.0
    d = float(np.max(np.abs(np.asarray(c) - p))) if p.size else 0.0
    return d / scale if scale > 0 else d
