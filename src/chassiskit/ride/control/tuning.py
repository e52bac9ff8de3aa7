"""Designs tuned to the car: LQR costs that weigh each channel by the passive car's own response, and
their closed loops evaluated exactly.

A cost written in absolute units (paper A's: body accelerations times 3 s^2/m, travel over 0.1 m,
tyre deflection over 0.02 m, force over 100 N) means a different trade on every car: on a sedan
whose passive travel is 14 mm rms it hardly acts (body a_w -2 %). Here every channel is divided by
the passive car's stationary rms of it on a reference road (:data:`REFERENCE_ROAD`, from the exact
stationary solution, :func:`chassiskit.ride.stationary.stationary_std`), so a unit of cost is "as
much as the passive car has", whatever the car:

``J = rho(c) / 2 [(a_w,body / A_b)^2 + (a_w,seat / A_s)^2 + h ((p_w / P)^2 + (r_w / Rl)^2)] + 1/4 sum_i (d_i / D_i)^2
+ tau / 4 sum_i (e_i / E_i)^2 + r sum_j (u_j / F)^2``

* ``a_w``: the body's (CG) and the seat's vertical acceleration through the ISO 2631-1 Wk weighting
  (:func:`chassiskit.ride.iso2631.weighting_state_space`, without its 100 Hz band limit), so the
  cost is the comfort value itself; ``A_b``, ``A_s`` the passive car's a_w; ``p_w``, ``r_w`` the
  body's pitch and roll accelerations through ISO 2631-1's We, over the passive car's (``P``, ``Rl``),
  ``h`` = :data:`ROTATION_WEIGHT`;
* ``d_i``, ``e_i``: each corner's suspension travel and tyre deflection over the passive car's
  (``D_i``, ``E_i``), ``tau`` = :data:`TIRE_WEIGHT`; with lateral actuators also the lateral
  travel and tyre deflection over the passive car's, and the body's lateral acceleration over its
  passive rms, weighted as the vertical ones;
* ``u_j``: each command over ``F = m_s / 4 * A_b`` (the corner force that gives the body the passive
  car's a_w), ``r`` = :data:`FORCE_WEIGHT`;
* ``rho(c) = 10^(LOG_RHO_0 + LOG_RHO_SPAN c)``: the comfort weight ``c`` in [0, 1] (the
  ``comfort_weight`` option; 0 road holding, 1 comfort), :data:`COMFORT_WEIGHT` by default, where the
  design keeps about the passive car's travel.

With ``actuator_bandwidth_hz`` on the car the actuators' lag ``f' = 2 pi f_a (u - f)`` is in the
design model (the forces are states; the accelerations, and so the cost, read the force, the cost
of the command is on ``u``). Which cost a law uses is its ``tuning`` option (:func:`resolve`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...vehicle import FullCar
from .. import fullcar
from ..road import RoadSpec

#: ``tuning`` of the LQR, LQG and H-infinity laws: ``car`` (the cost of this module), ``paper`` (paper
#: A's absolute weights, the options ``acc_weight`` etc.), ``auto`` (:func:`resolve`).
TUNINGS = ("auto", "paper", "car")
#: Options of paper A's cost: one of them given makes ``auto`` tuning ``paper``.
PAPER_COST_OPTIONS = ("acc_weight", "acc_lowpass_hz", "travel_limit", "tire_limit", "force_scale")
#: Default comfort weight ``c`` [-].
COMFORT_WEIGHT = 0.5
#: ``log10 rho`` at ``c = 0`` and its span to ``c = 1``: calibrated on the three cars shipped
#: (``sedan``, ``suv``, ``sports``) so that ``c = 0.5`` keeps the worst corner's travel about the
#: passive car's and ``c = 1`` within 1.5x (docs/control.md, "Tuned for the car").
LOG_RHO_0, LOG_RHO_SPAN = 1.9, 1.6
#: Weight ``tau`` of the tyre deflections [-].
TIRE_WEIGHT = 1.0
#: Weight ``r`` of the commands [-].
FORCE_WEIGHT = 30.0
#: The road the passive responses are taken on: the ratios of the linear car's responses do not depend
#: on the road's class, and little on its speed (a white road velocity; the wheelbase delay moves).
REFERENCE_ROAD = RoadSpec(road_class="C", lateral_class="A", speed_kmh=80.0)

_TRAVEL = tuple(f"susp_travel_{i}" for i in range(1, 5))
_TYRE = tuple(f"tire_defl_{i}" for i in range(1, 5))
_TRAVEL_Y = tuple(f"susp_y_travel_{i}" for i in range(1, 5))
_TYRE_Y = tuple(f"tire_y_defl_{i}" for i in range(1, 5))
#: The comfort channels and their weighting.
COMFORT = (("body_z_acc", "Wk"), ("seat_z_acc", "Wk"), ("body_pitch_acc", "We"), ("body_roll_acc", "We"))
#: Weight of the body's pitch and roll (We-weighted) relative to its heave's [-]: without them the cost
#: buys heave and seat comfort with pitch (+16 % pitch acceleration on the sedan at 100 km/h).
ROTATION_WEIGHT = 0.5


def linear_car(car: FullCar) -> FullCar:
    """``car`` without its nonlinear elements (the linear car every law is designed on)."""
    if not car.is_nonlinear:
        return car
    from ...conventions import NONLINEAR_FIELDS

    return car.replace(**{n: (False if n == "tire_lift_off" else None) for n in NONLINEAR_FIELDS})


@functools.lru_cache(maxsize=4)
def _paper_car() -> FullCar:
    from ...vehicle import preset

    return preset("wu2014")


def is_paper_car(car: FullCar) -> bool:
    """Whether ``car`` is paper A's (the ``wu2014`` preset), its nonlinear elements aside."""
    return linear_car(car) == _paper_car()


def resolve(car: FullCar, tuning: str, options) -> str:
    """``paper`` or ``car``: ``tuning`` itself, or for ``auto`` ``paper`` on paper A's car (so its
    reproduction keeps paper A's weights) or when any of :data:`PAPER_COST_OPTIONS` is given in
    ``options``, else ``car``.

    Raises
    ------
    InputError
        ``tuning="car"`` with one of paper A's cost options (``where="controller_options.NAME"``).
    """
    given = [k for k in PAPER_COST_OPTIONS if k in options]
    if tuning == "car" and given:
        raise InputError(f"sets paper A's cost, which tuning car replaces; give tuning paper (or auto) with it",
                         where=f"controller_options.{given[0]}")
    if tuning != "auto":
        return tuning
    return "paper" if (given or is_paper_car(car)) else "car"


def comfort_rho(comfort_weight: float) -> float:
    """``rho(c)`` of the module's cost [-]."""
    return 10.0 ** (LOG_RHO_0 + LOG_RHO_SPAN * float(comfort_weight))


@dataclass(frozen=True)
class PassiveReference:
    """The passive linear car's stationary responses on a road (:func:`passive_reference`).

    Attributes
    ----------
    body_aw, seat_aw : float
        Wk-weighted rms of the body's (CG) and the seat's vertical acceleration [m/s^2].
    travel, tyre : tuple of 4 float
        Suspension travel and tyre deflection rms per corner [m].
    pitch_aw, roll_aw : float
        ISO 2631-1 We-weighted rms of the body's pitch and roll acceleration [rad/s^2].
    lateral_acc : float
        Body lateral acceleration rms [m/s^2].
    lateral_travel, lateral_tyre : tuple of 4 float
        Lateral suspension travel and tyre deflection rms per corner [m].
    """

    body_aw: float
    seat_aw: float
    travel: tuple
    tyre: tuple
    pitch_aw: float
    roll_aw: float
    lateral_acc: float
    lateral_travel: tuple
    lateral_tyre: tuple


def _road_model(names, A, Br, Cx, Dr, states):
    """A :class:`~chassiskit.ride.fullcar.StateSpaceModel` with road-displacement inputs only
    (what :func:`~chassiskit.ride.stationary.stationary_std` takes for a closed loop)."""
    roads = tuple(f"zr_{i}" for i in range(1, 5)) + tuple(f"yr_{i}" for i in range(1, 5))
    return fullcar.StateSpaceModel(A, Br, Cx, Dr, tuple(states), roads, tuple(names))


def _stationary(model, road: RoadSpec, car: FullCar, names) -> dict:
    from ..iso2631 import weighting_response
    from ..stationary import stationary_std

    w = {n: functools.partial(weighting_response, wt) for n, wt in COMFORT if n in names}
    return stationary_std(model, road, car.wheelbase, list(names), weightings=w)


EVALUATED = (("body_z_acc", "seat_z_acc", "body_pitch_acc", "body_roll_acc", "body_y_acc") + _TRAVEL + _TYRE + _TRAVEL_Y
             + _TYRE_Y)


@functools.lru_cache(maxsize=32)
def passive_reference(car: FullCar, road: RoadSpec = REFERENCE_ROAD) -> PassiveReference:
    """The passive linear car's (:func:`linear_car`) stationary responses on ``road`` (exact)."""
    lin = linear_car(car)
    m = fullcar.state_space(lin)
    Cm, Dm = m.signal_rows(list(EVALUATED))
    model = _road_model(EVALUATED, m.A, m.B[:, 8:], Cm, Dm[:, 8:], m.states)
    s = _stationary(model, road, lin, EVALUATED)
    return PassiveReference(s["body_z_acc"], s["seat_z_acc"], tuple(s[n] for n in _TRAVEL), tuple(s[n] for n in _TYRE),
                            s["body_pitch_acc"], s["body_roll_acc"], s["body_y_acc"], tuple(s[n] for n in _TRAVEL_Y), tuple(s[n] for n in _TYRE_Y))


@dataclass(frozen=True, eq=False)
class DesignProblem:
    """A full-car LQR problem on the road-velocity design model (:mod:`.design_models`) with the
    actuator lag and weighting filters as states.

    Attributes
    ----------
    A, Bu : ndarray
        ``X' = A X + Bu u`` (road velocity aside), ``X = [xi; q'; f; w]``: the design model's 28
        states, the forces (with a lag), the weighting filters' states.
    Q, R, N : ndarray
        The cost ``int X' Q X + 2 X' N u + u' R u dt``.
    used : tuple of int
        The actuators (indices into :data:`chassiskit.ride.fullcar.ACTUATORS`).
    bandwidth_hz : float or None
        The actuators' lag in the model.
    filters : tuple
        ``(output name, A, B, C, D)`` of each weighting filter, in the order of their states.
    """

    A: np.ndarray
    Bu: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    N: np.ndarray
    used: tuple
    bandwidth_hz: float | None
    filters: tuple

    @property
    def n_internal(self) -> int:
        """The states after the design model's 28 (forces, filters): a law keeps them itself."""
        return self.A.shape[0] - 2 * len(fullcar.DOF)


def problem(car: FullCar, used, channels, force_weights, bandwidth_hz=None) -> DesignProblem:
    """The LQR problem of ``channels`` on ``car``'s design model (:class:`DesignProblem`).

    Parameters
    ----------
    car : FullCar
        The (linear) car.
    used : sequence of int
        The actuators commanded.
    channels : sequence of (str, float, str or None)
        ``(output of DESIGN_OUTPUTS, weight [1/unit], weighting or None)``: the cost holds
        ``(weight * W y)^2``, ``W`` the weighting's filter (:func:`chassiskit.ride.iso2631.weighting_state_space`
        without its upper band limit), or ``y`` itself.
    force_weights : float or sequence
        Weight of each command [1/N].
    bandwidth_hz : float, optional
        The actuators' bandwidth [Hz]; ``None``: ideal actuators.
    """
    from ..iso2631 import weighting_state_space
    from .design_models import fullcar_velocity_model

    used = tuple(used)
    P = fullcar_velocity_model(car)
    names = list(P.output_labels)
    A0, B0, C0, D0 = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
    nx, nu = A0.shape[0], len(used)
    Bf, Df = B0[:, [8 + i for i in used]], D0[:, [8 + i for i in used]]
    nf = nu if bandwidth_hz is not None else 0
    filters = [(name, *weighting_state_space(wt, band_limit_high=False)) for name, _, wt in channels if wt]
    nw = sum(f[1].shape[0] for f in filters)
    n = nx + nf + nw
    A = np.zeros((n, n))
    Bu = np.zeros((n, nu))
    A[:nx, :nx] = A0
    # the force on the plant: the lag's state, or the command itself
    Cf = np.zeros((nu, n))  # force = Cf X + Ef u
    Ef = np.zeros((nu, nu))
    if nf:
        wa = 2.0 * np.pi * bandwidth_hz
        A[:nx, nx:nx + nf] = Bf
        A[nx:nx + nf, nx:nx + nf] = -wa * np.eye(nf)
        Bu[nx:nx + nf] = wa * np.eye(nf)
        Cf[:, nx:nx + nf] = np.eye(nf)
    else:
        Bu[:nx] = Bf
        Ef = np.eye(nu)

    def signal(name):  # y = cx X + ex u
        k = names.index(name)
        cx = np.zeros(n)
        cx[:nx] = C0[k]
        return cx + Df[k] @ Cf, Df[k] @ Ef

    rows_x, rows_u = [], []
    k = nx + nf
    fi = 0
    for name, weight, wt in channels:
        cx, ex = signal(name)
        if wt:
            _, Aw, Bw, Cw, Dw = filters[fi]
            fi += 1
            m = Aw.shape[0]
            A[k:k + m] += np.outer(Bw[:, 0], cx)
            Bu[k:k + m] += np.outer(Bw[:, 0], ex)
            zx = np.zeros(n)
            zx[k:k + m] = Cw[0]
            zx, ze = zx + Dw[0, 0] * cx, Dw[0, 0] * ex
            A[k:k + m, k:k + m] = Aw
            k += m
        else:
            zx, ze = cx, ex
        rows_x.append(weight * zx)
        rows_u.append(weight * ze)
    Cz, Dz = np.array(rows_x), np.array(rows_u)
    fw = np.broadcast_to(np.asarray(force_weights, float), (nu,))
    Q = Cz.T @ Cz
    R = Dz.T @ Dz + np.diag(fw ** 2)
    N = Cz.T @ Dz
    return DesignProblem(A, Bu, 0.5 * (Q + Q.T), 0.5 * (R + R.T), N, used, bandwidth_hz, tuple(filters))


def car_channels(car: FullCar, used, comfort_weight: float = COMFORT_WEIGHT, tire_weight: float = TIRE_WEIGHT,
                 rotation_weight: float = ROTATION_WEIGHT):
    """``(channels, force weight)`` of the module's cost for ``car`` (:func:`problem`'s arguments)."""
    ref = passive_reference(car)
    rho = comfort_rho(comfort_weight)
    ch = [("body_z_acc", np.sqrt(rho / 2) / ref.body_aw, "Wk"), ("seat_z_acc", np.sqrt(rho / 2) / ref.seat_aw, "Wk"),
          ("body_pitch_acc", np.sqrt(rho * rotation_weight / 2) / ref.pitch_aw, "We"),
          ("body_roll_acc", np.sqrt(rho * rotation_weight / 2) / ref.roll_aw, "We")]
    if rotation_weight == 0:
        ch = ch[:2]
    ch += [(n, 0.5 / d, None) for n, d in zip(_TRAVEL, ref.travel)]
    ch += [(n, np.sqrt(tire_weight) / 2 / e, None) for n, e in zip(_TYRE, ref.tyre)]
    if any(i >= 4 for i in used):
        ch += [("body_y_acc", np.sqrt(rho / 2) / ref.lateral_acc, None)]
        ch += [(n, 0.5 / d, None) for n, d in zip(_TRAVEL_Y, ref.lateral_travel)]
        ch += [(n, np.sqrt(tire_weight) / 2 / e, None) for n, e in zip(_TYRE_Y, ref.lateral_tyre)]
    force = car.sprung_mass / 4 * ref.body_aw
    return ch, np.sqrt(FORCE_WEIGHT) / force


@functools.lru_cache(maxsize=32)
def car_problem(car: FullCar, actuators: str = "all", comfort_weight: float = COMFORT_WEIGHT,
                tire_weight: float = TIRE_WEIGHT) -> DesignProblem:
    """The module's cost for ``car`` (its lag included when it has ``actuator_bandwidth_hz``)."""
    from .options import actuator_indices

    used = actuator_indices(actuators)
    ch, fw = car_channels(car, used, comfort_weight, tire_weight)
    return problem(linear_car(car), used, ch, fw, car.actuator_bandwidth_hz)


def paper_problem(car: FullCar, actuators: str, acc_weight, travel_limit, tire_limit, force_scale) -> DesignProblem:
    """Paper A's LQR cost (:mod:`.lqr`) as a :class:`DesignProblem`, with the car's actuator lag."""
    from .options import actuator_indices

    acc = ["seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc"]
    ch = [(n, acc_weight, None) for n in acc] + [(n, 1 / travel_limit, None) for n in _TRAVEL + _TRAVEL_Y]
    ch += [(n, 1 / tire_limit, None) for n in _TYRE + _TYRE_Y]
    return problem(linear_car(car), actuator_indices(actuators), ch, 1 / force_scale, car.actuator_bandwidth_hz)


def continuous_gain(p: DesignProblem) -> np.ndarray:
    """The continuous LQR gain of ``p`` (``u = -K X``), the Riccati residual checked.

    Raises
    ------
    SynthesisError
        No stabilizing solution, or a residual above 1e-8 of the solution's size.
    """
    import scipy.linalg

    from ...errors import SynthesisError

    try:
        X = scipy.linalg.solve_continuous_are(p.A, p.Bu, p.Q, p.R, s=p.N)
    except (ValueError, np.linalg.LinAlgError) as e:
        raise SynthesisError(f"LQR: the Riccati equation has no solution ({e})") from None
    G = p.Bu.T @ X + p.N.T
    K = np.linalg.solve(p.R, G)
    res = p.A.T @ X + X @ p.A - G.T @ K + p.Q
    if not np.max(np.abs(res)) < 1e-8 * max(1.0, np.max(np.abs(X)), np.max(np.abs(p.Q))):
        raise SynthesisError(f"LQR: Riccati residual {np.max(np.abs(res)):.3g}")
    if not np.all(np.linalg.eigvals(p.A - p.Bu @ K).real < 0):
        raise SynthesisError("LQR: the closed loop is not stable")
    return K


def closed_loop_model(car: FullCar, p: DesignProblem, K: np.ndarray):
    """The continuous closed loop of the full-state gain ``K`` (on ``X`` of ``p``) on the linear car, with
    road-displacement inputs; outputs :data:`EVALUATED` and the commands ``u_<actuator>``."""
    lin = linear_car(car)
    m = fullcar.state_space(lin)
    nx = m.A.shape[0]
    nu = len(p.used)
    n = p.A.shape[0]
    Cm, Dm = m.signal_rows(list(EVALUATED))
    Bf, Br = m.B[:, list(p.used)], m.B[:, 8:]
    Dmf, Dmr = Dm[:, list(p.used)], Dm[:, 8:]
    # open loop in physical coordinates: X = [x; f; w], u in, r in
    A = np.zeros((n, n))
    Bu = np.zeros((n, nu))
    Brr = np.zeros((n, 8))
    A[:nx, :nx] = m.A
    Brr[:nx] = Br
    Cf, Ef = np.zeros((nu, n)), np.zeros((nu, nu))
    nf = nu if p.bandwidth_hz is not None else 0
    if nf:
        wa = 2.0 * np.pi * p.bandwidth_hz
        A[:nx, nx:nx + nf] = Bf
        A[nx:nx + nf, nx:nx + nf] = -wa * np.eye(nf)
        Bu[nx:nx + nf] = wa * np.eye(nf)
        Cf[:, nx:nx + nf] = np.eye(nf)
    else:
        Bu[:nx] = Bf
        Ef = np.eye(nu)
    k = nx + nf
    for name, Aw, Bw, _, _ in p.filters:
        c, d = m.signal_rows([name])
        cx = np.zeros(n)
        cx[:nx] = c[0]
        fx = d[0, list(p.used)]
        mm = Aw.shape[0]
        A[k:k + mm, k:k + mm] = Aw
        A[k:k + mm] += np.outer(Bw[:, 0], cx + fx @ Cf)
        Bu[k:k + mm] += np.outer(Bw[:, 0], fx @ Ef)
        Brr[k:k + mm] += np.outer(Bw[:, 0], d[0, 8:])
        k += mm
    # u = -K [xi; q'; f; w], xi = q - S r
    so = fullcar.second_order(lin)
    S = np.linalg.solve(so.K, so.Br_k)
    nq = len(fullcar.DOF)
    Kx, Kr = K.copy(), K[:, :nq] @ S
    Acl = A - Bu @ Kx
    Bcl = Brr + Bu @ Kr
    Cx = np.zeros((Cm.shape[0], n))
    Cx[:, :nx] = Cm
    Cx += Dmf @ Cf
    Cy = np.vstack([Cx - (Dmf @ Ef) @ Kx, -Kx])
    Dy = np.vstack([Dmr + (Dmf @ Ef) @ Kr, Kr])
    from .. import fullcar as fc

    names = EVALUATED + tuple(f"u_{fc.ACTUATORS[i]}" for i in p.used)
    states = list(m.states) + [f"state_{j}" for j in range(n - nx)]
    return _road_model(names, Acl, Bcl, Cy, Dy, states)


@dataclass(frozen=True)
class StationaryPoint:
    """A closed loop's stationary responses on a road, as ratios to the passive car's (:func:`evaluate`).

    Attributes
    ----------
    body_aw, seat_aw : float
        Wk-weighted body (CG) and seat vertical acceleration, over the passive car's [-].
    travel, tyre : float
        The worst corner's suspension travel and tyre deflection rms over the passive car's worst [-].
    force_rms : float
        The largest command's rms [N].
    """

    body_aw: float
    seat_aw: float
    travel: float
    tyre: float
    force_rms: float

    def to_dict(self) -> dict:
        return {"body_aw_ratio": self.body_aw, "seat_aw_ratio": self.seat_aw, "travel_ratio": self.travel,
                "tire_ratio": self.tyre, "force_rms_n": self.force_rms}


def evaluate(car: FullCar, p: DesignProblem, K: np.ndarray, road: RoadSpec) -> StationaryPoint:
    """The stationary point of the closed loop of ``K`` on ``road`` (exact; :func:`closed_loop_model`)."""
    model = closed_loop_model(car, p, K)
    lam = np.linalg.eigvals(model.A)
    if not np.all(lam.real < 0):
        raise InputError(f"the closed loop is unstable (eigenvalue {lam[np.argmax(lam.real)]:.4g})", where="gain")
    s = _stationary(model, road, car, model.outputs)
    ref = passive_reference(car, road)
    travel = max(s[n] for n in _TRAVEL) / max(ref.travel)
    tyre = max(s[n] for n in _TYRE) / max(ref.tyre)
    force = max(s[n] for n in model.outputs if n.startswith("u_"))
    return StationaryPoint(s["body_z_acc"] / ref.body_aw, s["seat_z_acc"] / ref.seat_aw, travel, tyre, force)


#: The H-infinity law's weights with the car's tuning, in units of the passive car's responses
#: (:func:`hinf_weights`): ``acc_weight A_b`` at ``c = 0.5``, ``log10`` of its change per unit of ``c``,
#: ``travel_limit / D``, ``tire_limit / E`` (worst corners), ``force_scale / F``. Paper A's weights on
#: paper A's car are 2.9, -, 7.2, 4.2 and 0.56 of these units.
HINF_ACC, HINF_ACC_SPAN, HINF_TRAVEL, HINF_TIRE, HINF_FORCE = 3.0, 0.7, 7.0, 4.0, 0.56


def hinf_weights(car: FullCar, comfort_weight: float = COMFORT_WEIGHT) -> dict:
    """The centralized H-infinity law's ``acc_weight`` [s^2/m], ``travel_limit``, ``tire_limit`` [m] and
    ``force_scale`` [N] for ``car`` (tuning ``car``): each in units of the passive car's response
    (:func:`passive_reference`; the worst corner's travel and tyre rms, ``F = m_s / 4 A_b``) by
    :data:`HINF_ACC` etc., the acceleration weight scaled by ``10^(HINF_ACC_SPAN (c - 0.5))``."""
    ref = passive_reference(car)
    acc = HINF_ACC * 10.0 ** (HINF_ACC_SPAN * (float(comfort_weight) - 0.5)) / ref.body_aw
    return {"acc_weight": float(acc), "travel_limit": float(HINF_TRAVEL * max(ref.travel)),
            "tire_limit": float(HINF_TIRE * max(ref.tyre)),
            "force_scale": float(HINF_FORCE * car.sprung_mass / 4 * ref.body_aw)}


def tuned_options(name: str, car: FullCar, kw: dict) -> dict:
    """``kw`` (a law's non-default options) with ``tuning`` and ``comfort_weight`` resolved for a law
    whose cost is its options (``hinf``): with the car's tuning the weights of :func:`hinf_weights`,
    each one given in ``kw`` kept (it overrides the tuning); with paper A's, ``kw`` as it was (the same
    design, and design key, as without these options)."""
    kw = dict(kw)
    tuning = kw.pop("tuning", "auto")
    comfort = kw.pop("comfort_weight", COMFORT_WEIGHT)
    if tuning == "auto":
        how = "car" if (comfort != COMFORT_WEIGHT or not is_paper_car(car)) else "paper"
    else:
        how = tuning
    if how == "paper":
        if comfort != COMFORT_WEIGHT:
            raise InputError("applies to tuning car (the car's weights); give tuning car or auto",
                             where="controller_options.comfort_weight")
        return kw
    return {**hinf_weights(car, comfort), **kw}
