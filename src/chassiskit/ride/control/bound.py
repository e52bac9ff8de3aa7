"""The LQR front and the certified full-state lower bound.

:func:`front` sweeps the full-state, ideal-measurement LQR of the tuned cost (the cost of
:mod:`chassiskit.ride.control.tuning`, the actuators of the run, the car's actuator lag as states)
along its comfort weight ``rho`` and evaluates each design's continuous closed loop on the road
exactly (:func:`chassiskit.ride.stationary.stationary_std`, ISO 2631 Wk on the body's and the
seat's vertical acceleration): body and seat a_w against the worst corner's travel rms, as ratios
to the passive car's. Where a design's worst tyre deflection exceeds ``tire_ratio`` times the
passive car's, its tyre weight is raised (x4 at a time) until it does not, so every point is at
matched tyre deflection. It is the front of ONE cost family (body and seat together, pitch and roll,
the command weighed), not a lower bound: a law weighing its channels otherwise (an output-feedback
law on noisy sensors included) can lie below it.

:func:`lower_bound` is a lower bound: at a law's own travel, tyre deflection, force and other comfort
value, the least body (or seat) a_w ANY causal controller with the full state can reach, by
Lagrangian duality of the constrained LQ problem (:func:`bound_model` states what the model assumes).

Examples
--------
>>> from chassiskit.vehicle import preset
>>> f = front(preset("sedan"), log_rhos=[2.6])  # doctest: +SKIP
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field

import numpy as np

from ...vehicle import FullCar
from ..road import RoadSpec
from . import tuning as _t
from .options import actuator_indices

#: The comfort weights of the front by default: ``log10 rho`` from 0.5 below the tuned laws' range to
#: 0.5 above it (:data:`chassiskit.ride.control.tuning.LOG_RHO_0`, ``LOG_RHO_SPAN``), 0.1 apart.
DEFAULT_LOG_RHOS = tuple(np.round(np.arange(_t.LOG_RHO_0 - 0.5, _t.LOG_RHO_0 + _t.LOG_RHO_SPAN + 0.5 + 1e-9, 0.1), 6))
#: Largest tyre-deflection ratio of a point of the front [-], the acceptance's.
TIRE_RATIO = 1.2
#: Columns of :meth:`Front.to_csv`.
COLUMNS = ("comfort_weight", "log10_rho", "tire_weight", "body_aw_ratio", "seat_aw_ratio", "travel_ratio", "tire_ratio",
           "force_rms_n")


@dataclass(frozen=True)
class Front:
    """The full-state front on one car and road (:func:`front`).

    Attributes
    ----------
    rows : list of dict
        One per design, by :data:`COLUMNS`: the comfort weight ``c`` it corresponds to
        (:func:`chassiskit.ride.control.tuning.comfort_rho`; outside [0, 1] beyond the laws'
        range), ``log10 rho``, the tyre weight used, the ratios to passive and the largest command rms [N].
    passive : dict
        The passive car's body and seat a_w [m/s^2], worst travel and tyre rms [m] on the road.
    road : dict
        The road (class, speed).
    actuators : str
    bandwidth_hz : float or None
        The actuators' lag designed with.
    tire_ratio : float
        The largest worst-corner tyre ratio of a point [-].
    rotation_weight : float
        The weight of pitch and roll in the cost [-].
    notes : list of str
        Points left out, and why.
    """

    rows: list
    passive: dict
    road: dict
    actuators: str
    bandwidth_hz: float | None
    tire_ratio: float = TIRE_RATIO
    rotation_weight: float = _t.ROTATION_WEIGHT
    notes: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"rows": [dict(r) for r in self.rows], "passive": dict(self.passive), "road": dict(self.road),
                "actuators": self.actuators, "bandwidth_hz": self.bandwidth_hz, "tire_ratio": self.tire_ratio,
                "rotation_weight": self.rotation_weight,
                "notes": list(self.notes)}

    def to_csv(self) -> str:
        out = io.StringIO()
        w = csv.writer(out, lineterminator="\n")
        w.writerow(COLUMNS)
        for r in self.rows:
            w.writerow([f"{r[c]:.6g}" for c in COLUMNS])
        return out.getvalue()

    def at_travel(self, travel_ratio: float) -> dict:
        """The front's body and seat a_w ratios at ``travel_ratio`` (linear between its points, the
        lowest a_w of the points up to that travel: the best the bound allows there)."""
        pts = sorted(self.rows, key=lambda r: r["travel_ratio"])
        tr = np.array([r["travel_ratio"] for r in pts])
        out = {}
        for k in ("body_aw_ratio", "seat_aw_ratio"):
            v = np.minimum.accumulate(np.array([r[k] for r in pts]))
            out[k] = float(np.interp(travel_ratio, tr, v))
        return out


def front(car: FullCar, actuators: str = "vertical", road: RoadSpec | None = None, log_rhos=None,
          tire_ratio: float = TIRE_RATIO, bandwidth_hz: float | None = "car",
          rotation_weight: float = _t.ROTATION_WEIGHT) -> Front:
    """The full-state, ideal-measurement, Wk-weighted LQR front of ``car`` (see the module).

    Parameters
    ----------
    car : FullCar
    actuators : {"all", "vertical"}
        The actuators (:data:`~.options.ACTUATOR_SETS`).
    road : RoadSpec, optional
        The road the points are evaluated on (default class C at 80 km/h); its duration and seed do
        not matter (a stationary solution).
    log_rhos : sequence of float, optional
        ``log10`` of the comfort weights (default :data:`DEFAULT_LOG_RHOS`).
    tire_ratio : float
        Largest worst-corner tyre deflection over the passive car's [-].
    bandwidth_hz : float, None or "car"
        The actuators' bandwidth [Hz] (``None``: ideal actuators; default the car's ``actuator_bandwidth_hz``).
    rotation_weight : float
        Weight of the body's pitch and roll in the cost (:data:`chassiskit.ride.control.tuning.ROTATION_WEIGHT`,
        the tuned laws'); 0: body heave and seat only, a lower front that buys them with pitch.
    """
    from ...errors import InputError, SynthesisError

    actuator_indices(actuators)
    road = road or _t.REFERENCE_ROAD
    bw = car.actuator_bandwidth_hz if bandwidth_hz == "car" else bandwidth_hz
    if not (isinstance(tire_ratio, (int, float)) and tire_ratio > 0):
        raise InputError(f"must be > 0, got {tire_ratio!r}", where="tire_ratio")
    lin = _t.linear_car(car)
    used = actuator_indices(actuators)
    ref = _t.passive_reference(car, road)
    rows, notes = [], []
    for lr in (DEFAULT_LOG_RHOS if log_rhos is None else log_rhos):
        c = (lr - _t.LOG_RHO_0) / _t.LOG_RHO_SPAN
        tau = _t.TIRE_WEIGHT
        for _ in range(8):
            ch, fw = _rho_channels(car, used, float(lr), tau, rotation_weight)
            p = _t.problem(lin, used, ch, fw, bw)
            try:
                K = _t.continuous_gain(p)
            except SynthesisError as e:
                notes.append(f"log10 rho {lr:g}: {e}")
                pt = None
                break
            pt = _t.evaluate(car, p, K, road)
            if pt.tyre <= tire_ratio:
                break
            tau *= 4.0
        if pt is None or pt.tyre > tire_ratio:
            if pt is not None:
                notes.append(f"log10 rho {lr:g}: tyre ratio {pt.tyre:.3f} above {tire_ratio:g} at tyre weight {tau:g}")
            continue
        rows.append({"comfort_weight": float(c), "log10_rho": float(lr), "tire_weight": float(tau), **pt.to_dict()})
    passive = {"body_z_aw": ref.body_aw, "seat_z_aw": ref.seat_aw, "susp_travel_max_rms_m": max(ref.travel),
               "tire_defl_max_rms_m": max(ref.tyre)}
    return Front(rows, passive, {"road_class": road.road_class, "speed_kmh": road.speed_kmh}, actuators, bw,
                 float(tire_ratio), float(rotation_weight), notes)


def _rho_channels(car: FullCar, used, log_rho: float, tire_weight: float, rotation_weight: float):
    """:func:`chassiskit.ride.control.tuning.car_channels` at ``rho = 10^log_rho``."""
    c = (log_rho - _t.LOG_RHO_0) / _t.LOG_RHO_SPAN
    return _t.car_channels(car, used, c, tire_weight, rotation_weight)


# ---------------------------------------------------------------------------------------------------------------------
# The certified lower bound (Lagrangian duality)

#: The outputs of the lower bound's model (:func:`bound_model`) and their weightings.
LB_OUTPUTS = (("body_z_acc", "Wk"), ("seat_z_acc", "Wk"), ("body_pitch_acc", "We"), ("body_roll_acc", "We")) + tuple(
    (n, None) for n in _t._TRAVEL + _t._TYRE)


#: Least multiplier of a command's constraint (normalized by the force limit) [-]: the LQ problem needs
#: a weight on the command; any positive multiplier keeps the bound a bound.
COMMAND_FLOOR = 1e-6


@dataclass(frozen=True, eq=False)
class BoundModel:
    """The linear-Gaussian model of :func:`lower_bound`: the road-velocity design model of
    :func:`chassiskit.ride.control.tuning.problem` (actuator lag and weighting filters as states)
    driven by white road velocity, with each output's quadratic form on ``(X, u)``.

    Attributes
    ----------
    A, Bu, G : ndarray
        ``X' = A X + Bu u + G w``; ``w`` the eight road velocities (``vr_1..4``, ``vyr_1..4``) [m/s].
    W : ndarray
        Intensity of ``w`` [m^2/s] (diagonal: every track independent).
    forms : dict
        Output name -> ``(Q, N, R)``: ``E[y^2] = E[X' Q X + 2 X' N u + u' R u]`` (the Wk/We-weighted
        value for the comfort outputs); also ``force_<j>`` (the force on the car, behind the lag) and
        ``command_<j>`` per actuator.
    passive : dict
        The passive car's rms of each output in this model [SI].
    """

    A: np.ndarray
    Bu: np.ndarray
    G: np.ndarray
    W: np.ndarray
    forms: dict
    passive: dict
    used: tuple
    bandwidth_hz: float | None


def bound_model(car: FullCar, actuators: str = "vertical", road: RoadSpec | None = None,
                bandwidth_hz: float | None = "car") -> BoundModel:
    """The model of :func:`lower_bound` for ``car`` (its linear part) on ``road`` (classes, speed and
    the spatial band's lower edge used).

    States ``X = [q; q'; f; w; r]``: the linear car's (:func:`chassiskit.ride.fullcar.state_space`,
    physical coordinates, as :func:`chassiskit.ride.control.tuning.closed_loop_model`), the forces
    behind the actuator lag ``f' = 2 pi f_a (u - f)``, the Wk / We weighting filters of
    :data:`LB_OUTPUTS` (:func:`chassiskit.ride.iso2631.weighting_state_space` without its upper band
    limit), and the eight road displacements ``r' = -w0 r + v`` with ``v`` white
    (:func:`chassiskit.ride.control.lqg.road_velocity_intensity` per track, every track independent)
    and ``w0 = 2 pi n_low V`` (``n_low`` the road band's lower edge [cycles/m], ``V`` the speed):
    below it the modelled road is flat, as the generated road is below its band. The suspension
    travel then includes its quasi-static part (a warped road twists the suspension, an anti-roll
    bar resisting), which is a road state's, not the velocity design model's.
    """
    import scipy.linalg

    from ...ride import fullcar
    from ..iso2631 import weighting_state_space
    from .lqg import road_velocity_intensity

    road = road or _t.REFERENCE_ROAD
    bw = car.actuator_bandwidth_hz if bandwidth_hz == "car" else bandwidth_hz
    lin = _t.linear_car(car)
    used = tuple(actuator_indices(actuators))
    m = fullcar.state_space(lin)
    names = [nm for nm, _ in LB_OUTPUTS]
    Cm, Dm = m.signal_rows(names)
    nx, nu = m.A.shape[0], len(used)
    nf = nu if bw is not None else 0
    filters = [weighting_state_space(wt, band_limit_high=False) for _, wt in LB_OUTPUTS if wt]
    nw = sum(f[0].shape[0] for f in filters)
    n = nx + nf + nw + 8
    kr = nx + nf + nw
    A = np.zeros((n, n))
    Bu = np.zeros((n, nu))
    A[:nx, :nx] = m.A
    A[:nx, kr:] = m.B[:, 8:]
    Cf, Ef = np.zeros((nu, n)), np.zeros((nu, nu))
    if nf:
        wa = 2.0 * np.pi * bw
        A[:nx, nx:nx + nf] = m.B[:, list(used)]
        A[nx:nx + nf, nx:nx + nf] = -wa * np.eye(nf)
        Bu[nx:nx + nf] = wa * np.eye(nf)
        Cf[:, nx:nx + nf] = np.eye(nf)
    else:
        Bu[:nx] = m.B[:, list(used)]
        Ef = np.eye(nu)
    w0 = 2.0 * np.pi * road.band[0] * road.speed_ms
    A[kr:, kr:] = -w0 * np.eye(8)
    G = np.zeros((n, 8))
    G[kr:] = np.eye(8)
    forms = {}
    k = nx + nf
    fi = 0
    for row, (name, wt) in enumerate(LB_OUTPUTS):
        cx = np.zeros(n)
        cx[:nx] = Cm[row]
        cx[kr:] = Dm[row, 8:]
        cx += Dm[row, list(used)] @ Cf
        ex = Dm[row, list(used)] @ Ef
        if wt:
            Aw, Bw, Cw, Dw = filters[fi]
            fi += 1
            mm = Aw.shape[0]
            A[k:k + mm, k:k + mm] = Aw
            A[k:k + mm] += np.outer(Bw[:, 0], cx)
            Bu[k:k + mm] += np.outer(Bw[:, 0], ex)
            zx = np.zeros(n)
            zx[k:k + mm] = Cw[0]
            cx, ex = zx + Dw[0, 0] * cx, Dw[0, 0] * ex
            k += mm
        forms[name] = (np.outer(cx, cx), np.outer(cx, ex), np.outer(ex, ex))
    for j in range(nu):
        e = np.zeros(nu)
        e[j] = 1.0
        cx = Cf[j]
        ex = Ef[j]
        forms[f"force_{j + 1}"] = (np.outer(cx, cx), np.outer(cx, ex), np.outer(ex, ex))
        forms[f"command_{j + 1}"] = (np.zeros((n, n)), np.zeros((n, nu)), np.outer(e, e))
    wz = road_velocity_intensity("A", road.speed_kmh) * road.vertical_gd0 / _class_gd0("A")
    wy = road_velocity_intensity("A", road.speed_kmh) * road.horizontal_gd0 / _class_gd0("A") if road.lateral else 0.0
    W = np.diag([wz] * 4 + [wy] * 4)
    S = scipy.linalg.solve_continuous_lyapunov(A, -G @ W @ G.T)
    passive = {name: float(np.sqrt(max(np.trace(Q @ S), 0.0))) for name, (Q, _, _) in forms.items()}
    return BoundModel(A, Bu, G, W, forms, passive, used, bw)


def _class_gd0(c):
    from ..road import class_gd0

    return class_gd0(c)


def _quad(form, K, S) -> float:
    """``E[y^2]`` of a form under ``u = -K X`` with state covariance ``S``."""
    Q, N, R = form
    M = Q - N @ K - K.T @ N.T + K.T @ R @ K
    return float(np.trace(M @ S))


def _dual(m: BoundModel, objective, constraints, lam):
    """``(g, E, J0, K)``: the dual function at ``lam``, each constraint's value and the objective's under
    the Lagrangian's optimal gain ``K``."""
    import scipy.linalg

    Q0, N0, R0 = objective[0]
    s0 = objective[1] ** 2
    Q, N, R = Q0 / s0, N0 / s0, R0 / s0
    for l, (f, s, _) in zip(lam, constraints):
        Q += l * f[0] / s ** 2
        N += l * f[1] / s ** 2
        R += l * f[2] / s ** 2
    R = 0.5 * (R + R.T)
    X = scipy.linalg.solve_continuous_are(m.A, m.Bu, 0.5 * (Q + Q.T), R, s=N)
    K = np.linalg.solve(R, m.Bu.T @ X + N.T)
    V = m.G @ m.W @ m.G.T
    S = scipy.linalg.solve_continuous_lyapunov(m.A - m.Bu @ K, -V)
    J = float(np.trace(X @ V))
    E = np.array([_quad(f, K, S) / s ** 2 for f, s, _ in constraints])
    c = np.array([c for _, _, c in constraints])
    J0 = _quad(objective[0], K, S) / objective[1] ** 2
    return J - float(lam @ c), E, J0, K


def _maximize(m, objective, constraints, lam0, floor, iters: int = 300, rounds: int = 4):
    """Maximize the dual over ``lam >= floor``: L-BFGS-B on ``log lam`` (multipliers of very different
    sizes), then on ``lam`` itself (on ``log lam`` the gradient ``lam (E - c)`` of a multiplier near 0
    vanishes, so a violated constraint would never be taken up), alternately, until neither gains."""
    import scipy.optimize

    c = np.array([cc for _, _, cc in constraints])
    floor = np.asarray(floor, float)
    lo = np.log(np.maximum(floor, 1e-14))

    def dual(lam):
        try:
            g, E, _, _ = _dual(m, objective, constraints, lam)
        except (ValueError, np.linalg.LinAlgError):
            return None
        return g, E

    def f_log(x):
        lam = np.exp(x)
        r = dual(lam)
        return (1e30, np.zeros_like(x)) if r is None else (-r[0], -lam * (r[1] - c))

    def f_lin(lam):
        r = dual(lam)
        return (1e30, np.zeros_like(lam)) if r is None else (-r[0], -(r[1] - c))

    lam = np.maximum(np.asarray(lam0, float), floor)
    best = -np.inf
    opts = {"maxiter": iters, "ftol": 1e-15, "gtol": 1e-12}
    for _ in range(rounds):
        res = scipy.optimize.minimize(f_log, np.log(np.maximum(lam, 1e-14)), jac=True, method="L-BFGS-B",
                                      bounds=[(a, 12.0) for a in lo], options=opts)
        lam = np.maximum(np.exp(res.x), floor)
        res = scipy.optimize.minimize(f_lin, lam, jac=True, method="L-BFGS-B", bounds=[(a, None) for a in floor],
                                      options=opts)
        lam = res.x
        if -res.fun - best <= 1e-9 * max(1.0, abs(res.fun)):
            break
        best = -res.fun
    g, E, J0, _ = _dual(m, objective, constraints, lam)
    return g, E, J0, lam, res


def _constraints(m: BoundModel, point: dict, F: float) -> list:
    """``(form, scale, limit, name)`` of each constraint of :func:`lower_bound` but the other comfort
    value's: ``E[y^2] / scale^2 <= limit``."""
    pas = m.passive
    dmax = max(pas[n] for n in _t._TRAVEL)
    emax = max(pas[n] for n in _t._TYRE)
    nu = len(m.used)
    cons = [(m.forms[n], dmax, float(point["travel_ratio"]) ** 2, n) for n in _t._TRAVEL]
    cons += [(m.forms[n], emax, float(point["tire_ratio"]) ** 2, n) for n in _t._TYRE]
    if point.get("force_rms_n"):
        cons += [(m.forms[f"force_{j + 1}"], float(point["force_rms_n"]), 1.0, f"force_{j + 1}") for j in range(nu)]
    cons += [(m.forms[f"command_{j + 1}"], F, 1.0, f"command_{j + 1}") for j in range(nu)]
    for key, name in (("pitch_aw_ratio", "body_pitch_acc"), ("roll_aw_ratio", "body_roll_acc")):
        if point.get(key) is not None:
            cons.append((m.forms[name], pas[name], float(point[key]) ** 2, name))
    return cons


def lower_bound(car: FullCar, point: dict, actuators: str = "vertical", road: RoadSpec | None = None,
                bandwidth_hz: float | None = "car", command_limit_n: float | None = None, model: BoundModel | None = None) -> dict:
    """A certified lower bound on body and seat a_w at a law's point, by Lagrangian duality.

    For the point's worst-corner travel ``T``, worst tyre deflection ``E`` (ratios to the passive
    car's worst), largest force rms ``U`` [N] and seat a_w ``S`` (ratio), the body bound is the
    minimum over **every causal controller with the full state** (nonlinear, time-varying, sampled,
    on noisy sensors: all of them are in that class) of ``E[a_w,body^2]`` subject to
    ``E[d_i^2] <= T^2`` (each corner), ``E[e_i^2] <= E^2``, ``E[f_j^2] <= U^2`` (the force on the
    car, behind the actuator lag), ``E[u_j^2] <= F^2`` (the command, at most the force limit ``F``
    whatever the law, so every law meets it) and ``E[a_w,seat^2] <= S^2``; the seat bound likewise
    with the body's a_w ``B`` as a constraint. Pitch and roll (We-weighted, ratios) are constrained
    too when the point gives ``pitch_aw_ratio`` / ``roll_aw_ratio``. With multipliers ``lam >= 0``
    the dual function ``g(lam) = trace(X G W G') - sum lam_k c_k`` (``X`` the Riccati solution of
    the LQ problem with the Lagrangian's weights) is below that minimum for ANY ``lam`` (weak
    duality; the LQ regulator is optimal among all causal controllers for a white-noise input); it
    is maximized over ``log lam`` with its gradient ``E_k[K_lam] - c_k`` (the closed loop's
    Lyapunov covariance), and at the maximizer equals the minimum (strong duality).

    The model (:func:`bound_model`) ASSUMES the four wheel tracks' road velocities independent white
    noise of ISO 8608's intensity (:func:`chassiskit.ride.control.lqg.road_velocity_intensity`;
    lateral ones of the lateral class): the rear wheel's delayed copy of the front's road and the
    left/right coherence are not modelled, so a controller using the wheelbase preview could do
    better than this bound on the real road. It is the linear car (nonlinear elements removed)
    with the car's actuator lag. Ratios are to the passive car in the same model.

    Parameters
    ----------
    car : FullCar
    point : dict
        ``travel_ratio``, ``tire_ratio`` [-], ``force_rms_n`` [N] (optional: without it only the force
        limit), ``seat_aw_ratio`` and ``body_aw_ratio`` [-] (each bound uses the other one; one missing:
        that bound without it), optionally ``pitch_aw_ratio``, ``roll_aw_ratio``.
    actuators, road, bandwidth_hz
        As :func:`front`'s.
    command_limit_n : float, optional
        The largest command [N] (default the force limit of a run,
        :data:`chassiskit.ride.metrics.DEFAULT_FORCE_LIMIT_N`).
    model : BoundModel, optional
        :func:`bound_model`'s result for these arguments (to reuse it).

    Returns
    -------
    dict
        ``body_aw_ratio``, ``seat_aw_ratio``: the bounds (ratio to the model's passive car; ``None``
        for a bound not asked); per bound (``body``, ``seat``) ``multipliers`` (constraint name ->
        ``lam``), ``dual`` and ``primal`` (the objective ratio^2 at the maximizer's gain),
        ``gap`` (``primal - dual``), ``max_violation`` (largest ``E_k / c_k - 1`` of that gain),
        ``converged``; ``passive`` (the model's passive rms per output, SI).
    """
    from ...errors import InputError
    from ..metrics import DEFAULT_FORCE_LIMIT_N

    m = model or bound_model(car, actuators, road, bandwidth_hz)
    F = float(DEFAULT_FORCE_LIMIT_N if command_limit_n is None else command_limit_n)
    if not (np.isfinite(F) and F > 0):
        raise InputError(f"must be a positive, finite force [N], got {F!r}", where="command_limit_n")
    for k in ("travel_ratio", "tire_ratio"):
        v = point.get(k)
        if not (isinstance(v, (int, float)) and v > 0):
            raise InputError(f"must be > 0, got {v!r}", where=f"point.{k}")
    pas = m.passive
    base = _constraints(m, point, F)
    out = {"passive": dict(pas), "body_aw_ratio": None, "seat_aw_ratio": None}
    for which, own, other, okey in (("body", "body_z_acc", "seat_z_acc", "seat_aw_ratio"),
                                    ("seat", "seat_z_acc", "body_z_acc", "body_aw_ratio")):
        cons = list(base)
        if point.get(okey) is not None:
            cons.append((m.forms[other], pas[other], float(point[okey]) ** 2, other))
        floor = np.array([COMMAND_FLOOR if n.startswith("command") else 0.0 for *_, n in cons])
        lam0 = np.where(floor > 0, floor, 0.1)
        g, E, J0, lam, res = _maximize(m, (m.forms[own], pas[own]), [c[:3] for c in cons], lam0, floor)
        c = np.array([cc[2] for cc in cons])
        out[which] = {"dual": float(g), "primal": float(J0), "gap": float(J0 - g),
                      "max_violation": float(np.max(E / c - 1.0)),
                      "converged": bool(abs(J0 - g) <= 1e-4 * abs(J0) + 1e-9 and np.max(E / c - 1.0) <= 1e-3),
                      "multipliers": {cc[3]: float(l) for cc, l in zip(cons, lam)}}
        out[f"{which}_aw_ratio"] = float(np.sqrt(max(g, 0.0)))
    return out
