"""Building blocks for control laws: static gains, LTI controllers, block-diagonal assemblies,
and the linear closed loop's spectral radius."""

from __future__ import annotations

import numpy as np

from ..fullcar import ACTUATORS
from ..law import DiscreteLaw

N_ACT = len(ACTUATORS)


def static_law(name: str, measurements, gains: dict, period_s: float, **kw) -> DiscreteLaw:
    """``u = Dc m``: ``gains`` maps (actuator index, measurement name) -> gain [N per unit]."""
    measurements = tuple(measurements)
    Dc = np.zeros((N_ACT, len(measurements)))
    for (i, m), g in gains.items():
        Dc[i, measurements.index(m)] += g
    return DiscreteLaw(name, measurements, np.zeros((0, 0)), np.zeros((0, len(measurements))),
                       np.zeros((N_ACT, 0)), Dc, period_s, **kw)


def lti_law(name: str, measurements, actuators, Ad, Bd, Cd, Dd, period_s: float, **kw) -> DiscreteLaw:
    """A discrete LTI controller from ``measurements`` to the actuators with indices ``actuators``."""
    measurements = tuple(measurements)
    Cc = np.zeros((N_ACT, Ad.shape[0]))
    Dc = np.zeros((N_ACT, len(measurements)))
    Cc[list(actuators)] = Cd
    Dc[list(actuators)] = Dd
    return DiscreteLaw(name, measurements, np.asarray(Ad, float), np.asarray(Bd, float), Cc, Dc, period_s, **kw)


def block_diagonal(name: str, laws, **kw) -> DiscreteLaw:
    """Run several laws side by side as one (parallel local controllers).

    Each law keeps its own states and measurements; their commands add (each normally drives
    its own actuators). Semi-active flags and extension-velocity signals are merged per actuator.
    """
    meas: list[str] = []
    for law in laws:
        for m in law.measurements:
            if m not in meas:
                meas.append(m)
    nc = sum(law.Ac.shape[0] for law in laws)
    Ac = np.zeros((nc, nc))
    Bc = np.zeros((nc, len(meas)))
    Cc = np.zeros((N_ACT, nc))
    Dc = np.zeros((N_ACT, len(meas)))
    semi = [False] * N_ACT
    vrel: list = [None] * N_ACT
    k = 0
    periods = {law.period_s for law in laws}
    if len(periods) != 1:
        from ...errors import InputError

        raise InputError(f"parallel laws must share one control period, got {sorted(periods)}", where=name)
    for law in laws:
        n = law.Ac.shape[0]
        idx = [meas.index(m) for m in law.measurements]
        Ac[k:k + n, k:k + n] = law.Ac
        Bc[k:k + n, idx] = law.Bc
        Cc[:, k:k + n] = law.Cc
        Dc[:, idx] += law.Dc
        for i in range(N_ACT):
            if law.semi_active[i]:
                semi[i], vrel[i] = True, law.vrel[i]
        k += n
    return DiscreteLaw(name, tuple(meas), Ac, Bc, Cc, Dc, periods.pop(), tuple(semi), tuple(vrel), **kw)


def spectral_radius(law: DiscreteLaw, model, latency_s: float = 0.0) -> float:
    """Spectral radius of the linear closed loop (plant discretised at the law's period, commands
    ``latency_s`` late, no force limit, semi-active clipping ignored): below 1 means stable.

    At a control instant the kernel evaluates ``u = Cc xc + Dc m`` with ``m = Cm x + Dmu u_a`` and
    holds ``u`` over the period, ``u_a`` being the force applied just before the instant (the
    command of ``d + 1`` periods before, ``d`` whole periods of latency; an accelerometer reads it):
    ``[x; xc]+ = [[Ad + Bu Dc Cm, Bu Cc], [Bc Cm, Ac]] [x; xc]`` with past commands among the
    states where the latency or a force-dependent measurement needs them (the plant of
    :func:`chassiskit.ride.control.sampled.zoh_plant`, one more past command for ``u_a`` when it
    holds too few). A car with ``actuator_bandwidth_hz`` has the actuators' lag in the loop
    (:func:`with_actuator_lag`; its rate limit, a nonlinearity, is not).
    """
    from ..discretize import hold_matrices

    law = law.composed()
    Cm, Dm = model.signal_rows(law.measurements)
    Dmu = Dm[:, :N_ACT]
    A, Bu = model.A, model.B[:, :N_ACT]
    nl = getattr(model, "nonlinear", None)
    if nl is not None and nl.bandwidth_hz is not None:
        # the actuators' lag f' = 2 pi f_a (u - f): the forces are states, which the accelerometers read
        A, Bu, Cm, Dmu = with_actuator_lag(A, Bu, Cm, Dmu, nl.bandwidth_hz)
    if latency_s > 0 or np.any(Dmu):
        import control

        from .sampled import zoh_plant

        n = A.shape[0]
        Gd = zoh_plant(control.ss(A, np.hstack([np.zeros((n, 1)), Bu]), Cm,
                                  np.zeros((Cm.shape[0], N_ACT + 1))), law.period_s, N_ACT, latency_s)
        Ad, Bu, Cm = np.asarray(Gd.A), np.asarray(Gd.B)[:, 1:], np.asarray(Gd.C)
        if np.any(Dmu):
            d = int(np.floor(latency_s / law.period_s + 1e-9))
            m = (Ad.shape[0] - n) // N_ACT  # past commands held: u[k-1] .. u[k-m]
            if m < d + 1:  # one more: u[k-m-1] = the oldest held one a period later
                Ad = np.block([[Ad, np.zeros((Ad.shape[0], N_ACT))], [np.zeros((N_ACT, Ad.shape[0] + N_ACT))]])
                if m:
                    Ad[-N_ACT:, n + (m - 1) * N_ACT: n + m * N_ACT] = np.eye(N_ACT)
                Bu = np.vstack([Bu, np.eye(N_ACT) if m == 0 else np.zeros((N_ACT, N_ACT))])
                Cm = np.hstack([Cm, np.zeros((Cm.shape[0], N_ACT))])
            Cm = Cm.copy()
            Cm[:, n + d * N_ACT: n + (d + 1) * N_ACT] += Dmu
    else:
        Ad, Bu, _ = hold_matrices(A, Bu, law.period_s)
    nc = law.Ac.shape[0]
    top = np.hstack([Ad + Bu @ law.Dc @ Cm, Bu @ law.Cc])
    bottom = np.hstack([law.Bc @ Cm, law.Ac]) if nc else np.zeros((0, top.shape[1]))
    return float(np.max(np.abs(np.linalg.eigvals(np.vstack([top, bottom])))))


def with_actuator_lag(A, Bu, Cm, Dmu, bandwidth_hz: float):
    """The plant ``x' = A x + Bu f``, ``m = Cm x + Dmu f`` with the forces behind a first-order lag
    ``f' = 2 pi f_a (u - f)``: ``(A, Bu, Cm, Dmu)`` on the state ``[x; f]`` with ``u`` in (``Dmu`` zero:
    a measurement reads the force, a state)."""
    n, m = Bu.shape
    wa = 2.0 * np.pi * bandwidth_hz
    A2 = np.block([[A, Bu], [np.zeros((m, n)), -wa * np.eye(m)]])
    B2 = np.vstack([np.zeros((n, m)), wa * np.eye(m)])
    return A2, B2, np.hstack([Cm, Dmu]), np.zeros_like(Dmu)
