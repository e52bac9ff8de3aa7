"""LQG on production sensors: the LQR cost with a steady-state Kalman filter, designed in discrete time.

The controller reads the ECU sensors (:data:`chassiskit.ride.sensors.SENSOR_SETS`: body and wheel
accelerometers and travel sensors) and drives the actuators of the run (``actuators``). It is the
separation of two designs for the control period ``T``:

* the regulator: the full-state LQR of :mod:`.lqr` (same cost, same options), designed for ``T``
  (:func:`chassiskit.ride.control.lqr.fullcar_sampled`), ``u = -Kx [xi; q']``; with the quasi-static
  coordinate ``xi = q - S r`` (``S = K^-1 B_r``) that is ``u = -K_a [q; q'; r]``;
* the estimator: a steady-state Kalman filter of the car's state and the road positions ``r`` (eight
  of them) from the sensors. The model is the full car with the road positions as states driven by
  white road velocity (``r' = -w0 r + w``, process noise; :func:`.design_models.road_state_model`), sampled with the commands held over each period
  (``Phi``, ``Gamma``; process covariance ``Qd`` by Van Loan's method). The road-velocity intensity
  is ISO 8608's for a class and speed (:func:`road_velocity_intensity`): each track independent
  (the delay between front and rear wheels and the coherence of left and right are not modelled:
  the filter assumes less than it could know). The measurement noise is the sensors' own
  (:data:`chassiskit.ride.sensors.NOISE_STD`), at the control rate.

An accelerometer reads the actuator forces (a measurement with ``D``): at a control instant the
engine measures with the force applied just before it, the command of the previous instant, which
the controller keeps as a state of its own. With ``p`` the predicted estimate, ``q`` the previous
command, ``e = y - C p - D_u q`` the innovation and ``M`` the filter gain, one cycle is
``f = p + M e``, ``u = -K_a f``, ``p+ = Phi f + Gamma u``, ``q+ = u``.

Anti-windup (default on; law option ``anti_windup=false`` turns it off): at the force limit the
filter predicts with the force applied, not the command, and keeps the force applied as its previous
command: ``p+ = Phi f + Gamma sat(u)``, ``q+ = sat(u)``, i.e. ``Aw = [Gamma; I]`` on the driven
commands (:mod:`.anti_windup`). Its state then stays an estimate of the car's while the limit holds,
and the saturated law's own dynamics are the filter's error dynamics ``Phi (I - M C)`` (stable:
the estimator's spectral radius). Without it the filter assumes the command it issued is the force
applied, and at the limit the estimate drifts. Designed for no latency.
"""

from __future__ import annotations

import functools

import numpy as np
import scipy.linalg

from ...errors import InputError, SynthesisError
from ...vehicle import FullCar
from .. import fullcar
from ..law import DiscreteLaw
from ..road import N0, class_gd0
from ..sensors import noise_std, signals
from .anti_windup import checked
from .design_models import ROAD_CORNER_RAD_S, road_state_model  # noqa: F401  (ROAD_CORNER_RAD_S: public here)
from .laws import N_ACT
from .lqr import fullcar_sampled
from .options import LqgOptions, actuator_indices


def road_velocity_intensity(road_class: str, speed_kmh: float) -> float:
    """Intensity ``W`` [m^2/s] of the road velocity under one wheel, as white noise
    (``E[w(t) w(s)] = W delta(t - s)``), on an ISO 8608 road of class ``road_class`` at ``speed_kmh``.

    With ``Gd(n) = Gd(n0) (n0 / n)^2`` the road's displacement PSD over space [m^3], the time PSD of
    its velocity at speed ``v`` is flat, one-sided ``4 pi^2 Gd(n0) n0^2 v`` [m^2/s]; the two-sided
    intensity is half of it.

    Examples
    --------
    >>> round(road_velocity_intensity("C", 72.0) * 1e3, 4)  # 2 pi^2 * 256e-6 * 0.01 * 20
    1.0106
    """
    v = speed_kmh / 3.6
    return 2.0 * np.pi ** 2 * class_gd0(road_class) * N0 ** 2 * v


def sampled_model(A, B, G, W, period_s: float):
    """``(Phi, Gamma, Qd)``: ``x' = A x + B u + G w`` (``w`` white, intensity ``W``) with ``u`` held
    over ``period_s``; ``Qd = int_0^T e^(A s) G W G' e^(A' s) ds`` (Van Loan, 1978)."""
    n, m = B.shape
    E = scipy.linalg.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * period_s)
    Phi, Gam = E[:n, :n], E[:n, n:]
    F = scipy.linalg.expm(np.block([[-A, G @ W @ G.T], [np.zeros((n, n)), A.T]]) * period_s)
    Qd = F[n:, n:].T @ F[:n, n:]
    return Phi, Gam, 0.5 * (Qd + Qd.T)


def kalman_gain(Phi, C, Qd, R) -> tuple[np.ndarray, np.ndarray]:
    """The steady-state Kalman filter of ``x+ = Phi x + w`` (``cov w = Qd``), ``y = C x + v``
    (``cov v = R``): ``(M, P)`` with ``P`` the predicted error covariance, the solution of
    ``P = Phi P Phi' - Phi P C' (C P C' + R)^-1 C P Phi' + Qd``, and ``M = P C' (C P C' + R)^-1`` the
    gain of the update ``x_k|k = x_k|k-1 + M (y_k - C x_k|k-1)``.

    Raises
    ------
    SynthesisError
        The Riccati equation has no stabilizing solution, or its residual is not small.
    """
    # scaled states: each by the rms of its process noise over a period (road positions ~1e-3 m,
    # velocities ~1e-1 m/s), so the Riccati solver sees numbers of one size
    s = np.sqrt(np.maximum(np.diag(Qd), 0.0))
    s = np.where(s > 0, s, np.max(s) if np.any(s > 0) else 1.0)
    Ph, Cs, Qs = Phi * s[None, :] / s[:, None], C * s[None, :], Qd / np.outer(s, s)
    try:
        Ps = scipy.linalg.solve_discrete_are(Ph.T, Cs.T, Qs, R)
    except (ValueError, np.linalg.LinAlgError) as e:
        raise SynthesisError(f"Kalman filter: the Riccati equation has no solution ({e})") from None
    S = Cs @ Ps @ Cs.T + R
    res = Ph @ Ps @ Ph.T - Ph @ Ps @ Cs.T @ np.linalg.solve(S, Cs @ Ps @ Ph.T) + Qs - Ps
    if not np.max(np.abs(res)) < 1e-8 * max(1.0, np.max(np.abs(Ps))):
        raise SynthesisError(f"Kalman filter: Riccati residual {np.max(np.abs(res)):.3g}")
    P = Ps * np.outer(s, s)
    P = 0.5 * (P + P.T)
    M = np.linalg.solve(C @ P @ C.T + R, C @ P).T
    return M, P


def estimator_model(car: FullCar, measurements, actuators: str, road_class: str, lateral_class: str,
                    speed_kmh: float, bandwidth_hz: float | None = None, filters=()):
    """The estimator's continuous model: ``(A, Bu, G, W, C, Du, R)`` on the state ``[q; q'; r]`` (36):
    the full car (:func:`chassiskit.ride.fullcar.state_space`) with the road positions as states
    driven by the road velocities (``G``, intensity ``W``), the measurements ``y = C x + Du u + v``
    (``cov v = R`` at the control rate, :func:`chassiskit.ride.sensors.noise_std`).

    With ``bandwidth_hz`` the actuator forces behind their lag follow as states (``[q; q'; r; f]``,
    ``Du`` zero), and with ``filters`` (``(signal, A, B, C, D)`` of a weighting filter each, as
    :class:`chassiskit.ride.control.tuning.DesignProblem` holds them) their states last, driven by the
    signal they weigh: states the regulator's cost has (:func:`design` propagates them from the
    estimate, uncorrected)."""
    measurements = list(measurements)
    inputs = [f[0] for f in filters]
    A, G, Bu, C, Du = road_state_model(car, measurements + inputs, actuator_indices(actuators), bandwidth_hz)
    if filters:
        ny = len(measurements)
        Cs, Ds = C[ny:], Du[ny:]
        C, Du = C[:ny], Du[:ny]
        nw = sum(f[1].shape[0] for f in filters)
        n0 = A.shape[0]
        A = np.block([[A, np.zeros((n0, nw))], [np.zeros((nw, n0 + nw))]])
        G = np.vstack([G, np.zeros((nw, G.shape[1]))])
        Bu = np.vstack([Bu, np.zeros((nw, Bu.shape[1]))])
        C = np.hstack([C, np.zeros((ny, nw))])
        k = n0
        for j, (_, Aw, Bw, _, _) in enumerate(filters):
            m = Aw.shape[0]
            A[k:k + m, k:k + m] = Aw
            A[k:k + m, :n0] += np.outer(Bw[:, 0], Cs[j])
            Bu[k:k + m] += np.outer(Bw[:, 0], Ds[j])
            k += m
    W = np.diag([road_velocity_intensity(road_class, speed_kmh)] * 4 + [road_velocity_intensity(lateral_class, speed_kmh)] * 4)
    R = np.diag([noise_std(m) ** 2 for m in measurements])
    return A, Bu, G, W, C, Du, R


@functools.lru_cache(maxsize=16)
def design(car: FullCar, period_s: float, actuators: str = "all", acc_weight=LqgOptions.acc_weight,
           travel_limit=LqgOptions.travel_limit, tire_limit=LqgOptions.tire_limit, force_scale=LqgOptions.force_scale,
           road_class=LqgOptions.road_class, lateral_class=LqgOptions.lateral_class, speed_kmh=LqgOptions.speed_kmh,
           tuning=LqgOptions.tuning, comfort_weight=LqgOptions.comfort_weight):
    """The LQG design for ``period_s``: a dict with the regulator ``K`` (on ``[q; q'; r]``, and the
    forces and the cost's filter states where the regulator has them), the filter gain ``M``, the
    predicted error covariance ``P``, the sampled model (``Phi``, ``Gamma``, ``C``, ``Du``, ``R``) and the
    measurement names. ``tuning``, ``comfort_weight``: the regulator's cost
    (:func:`chassiskit.ride.control.lqr.law`); with the car's cost or an actuator lag the regulator is
    :func:`chassiskit.ride.control.lqr.tuned_sampled`'s and the estimator has its states."""
    from . import tuning as _t
    from .lqr import tuned_sampled

    meas = signals("ecu", lateral=actuators == "all")
    paper = dict(acc_weight=acc_weight, travel_limit=travel_limit, tire_limit=tire_limit, force_scale=force_scale)
    given = {k: v for k, v in paper.items() if v != getattr(LqgOptions, k)}
    if comfort_weight != LqgOptions.comfort_weight:
        given["comfort_weight"] = comfort_weight
    how = _t.resolve(car, tuning, given)
    so = fullcar.second_order(car)
    S = np.linalg.solve(so.K, so.Br_k)
    n = len(fullcar.DOF)
    if how == "paper" and car.actuator_bandwidth_hz is None:
        A, Bu, G, W, C, Du, R = estimator_model(car, meas, actuators, road_class, lateral_class, speed_kmh)
        kw = dict(paper)
        if actuators != "all":
            kw["actuators"] = actuators
        reg = fullcar_sampled(car, float(period_s), 0.0, **kw)
        Kx = reg.Kx
        K = np.hstack([Kx[:, :n], Kx[:, n:], -Kx[:, :n] @ S])
    else:
        kw = dict(paper) if how == "paper" else dict(comfort_weight=float(comfort_weight))
        p, reg = tuned_sampled(car, float(period_s), 0.0, actuators=actuators,
                               tuning=how, **kw)
        A, Bu, G, W, C, Du, R = estimator_model(_t.linear_car(car), meas, actuators, road_class, lateral_class,
                                                speed_kmh, p.bandwidth_hz, p.filters)
        Kx = reg.Kx
        # regulator on [xi; q'; f; w], estimator on [q; q'; r; f; w]
        K = np.hstack([Kx[:, :n], Kx[:, n:2 * n], -Kx[:, :n] @ S, Kx[:, 2 * n:]])
    Phi, Gam, Qd = sampled_model(A, Bu, G, W, period_s)
    # the Kalman filter of the car, its road and forces; the cost's filter states (last) follow their
    # signal's estimate through their own dynamics, uncorrected (they have no noise of their own, and a
    # filter gain on them would only be the estimate's: the car's states do not depend on them)
    n0 = A.shape[0] - sum(f[1].shape[0] for f in (() if how == "paper" and car.actuator_bandwidth_hz is None
                                                   else p.filters))
    M0, P0 = kalman_gain(Phi[:n0, :n0], C[:, :n0], Qd[:n0, :n0], R)
    M = np.zeros((Phi.shape[0], M0.shape[1]))
    M[:n0] = M0
    P = np.zeros_like(Phi)
    P[:n0, :n0] = P0
    rho_est = float(np.max(np.abs(np.linalg.eigvals(Phi - Phi @ M @ C))))
    if not rho_est < 1.0:
        raise SynthesisError(f"LQG: the Kalman filter's error dynamics are unstable (spectral radius {rho_est:.6g})")
    return dict(K=K, M=M, P=P, Phi=Phi, Gamma=Gam, C=C, Du=Du, R=R, Qd=Qd, measurements=meas,
                regulator_radius=reg.closed_loop_radius, estimator_radius=rho_est, tuning=how)


def law(car: FullCar, period_s: float, latency_s: float = 0.0, **options) -> DiscreteLaw:
    """The LQG controller as a kernel law on the ECU sensors (see the module); ``options``: those of
    :class:`~.options.LqgOptions` (``anti_windup``: the filter's observer anti-windup, default on) and
    ``actuators`` (:data:`~.options.ACTUATOR_SETS`).

    Raises
    ------
    InputError
        A latency (the design assumes none).
    SynthesisError
        The filter or the regulator cannot be designed for the period.
    """
    if latency_s > 0:
        raise InputError("the LQG law is designed for no latency; give --latency-s 0", where="latency_s")
    anti_windup = bool(options.pop("anti_windup", LqgOptions.anti_windup))
    actuators = options.get("actuators", "all")
    d = design(car, float(period_s), **options)
    K, M, Phi, Gam, C, Du = d["K"], d["M"], d["Phi"], d["Gamma"], d["C"], d["Du"]
    nx, nu = Phi.shape[0], K.shape[0]
    F = Phi - Gam @ K            # f -> p+
    I_MC = np.eye(nx) - M @ C    # p -> f
    MD = M @ Du                  # q -> f (with a minus)
    Ac = np.block([[F @ I_MC, -F @ MD], [-K @ I_MC, K @ MD]])
    Bc = np.vstack([F @ M, -K @ M])
    used = list(actuator_indices(actuators))
    Cc = np.zeros((N_ACT, nx + nu))
    Dc = np.zeros((N_ACT, M.shape[1]))
    Cc[used] = np.hstack([-K @ I_MC, K @ MD])
    Dc[used] = -K @ M
    out = DiscreteLaw("lqg", tuple(d["measurements"]), Ac, Bc, Cc, Dc, float(period_s))
    if anti_windup:  # the filter predicts with, and remembers, the force applied (see the module)
        Aw = np.zeros((nx + nu, N_ACT))
        Aw[:nx, used] = Gam
        Aw[nx:, used] = np.eye(nu)
        out = checked(out, Aw, "observer (exact: the filter predicts with the force applied)")
    out.info.update(design="sampled", regulator_spectral_radius=d["regulator_radius"],
                    estimator_spectral_radius=d["estimator_radius"])
    return out
