"""Full-state LQR on the full car (and on a quarter car), weighting the comfort and limit channels.

Cost ``J = int z' W z + u' R u dt`` with ``z`` the accelerations (times ``acc_weight``), the
suspension travels / ``travel_limit`` and tyre deflections / ``tire_limit``, and
``R = I / force_scale^2``; solved by :func:`control.lqr` on the road-velocity design model
(``Q = C' W C``, ``R + D' W D``, cross term ``N = C' W D``). The state fed back is the design
model's: positions relative to the quasi-static equilibrium on the current road (signals
``xi_<dof>``) and velocities.

For a control period and latency (``design="sampled"``) the same cost is integrated exactly over
the sampled, delayed loop and solved in discrete time (:mod:`.sampled_lqr`); the law then also
feeds back the commands still on their way to the actuators.
"""

from __future__ import annotations

import functools

import control
import numpy as np

from ...vehicle import FullCar
from .. import fullcar
from ..law import N_ACTUATORS, DiscreteLaw
from . import sampled_lqr
from .anti_windup import checked
from .design_models import fullcar_velocity_model
from .laws import lti_law, static_law
from .options import LqrOptions, actuator_indices
from .tuning import COMFORT_WEIGHT

#: ``force_scale`` plays the role of R: with paper A's 2000 N the gain asks for more than 2000 N on a
#: class-D road (clipped 42 % of the time, body heave acceleration doubled: measured on wu2014, 60 km/h).


def _cost(Cz, Dz, wz, force_scale):
    """``(Q, R, N)`` of ``z' W z + u' u / force_scale^2`` with ``z = Cz x + Dz u``, ``W = diag(wz^2)``."""
    W = np.diag(np.asarray(wz, float) ** 2)
    Q = Cz.T @ W @ Cz
    Q = 0.5 * (Q + Q.T)  # exactly symmetric (python-control checks to the last bit)
    R = Dz.T @ W @ Dz + np.eye(Dz.shape[1]) / force_scale ** 2
    R = 0.5 * (R + R.T)
    return Q, R, Cz.T @ W @ Dz


def _lqr_gain(A, Bu, Cz, Dz, wz, force_scale):
    K, _, _ = control.lqr(A, Bu, *_cost(Cz, Dz, wz, force_scale))
    return np.asarray(K)


def _fullcar_problem(car: FullCar, acc_weight, travel_limit, tire_limit, actuators="all"):
    """``(A, Bu, Cz, Dz, wz)`` of the full-car LQR on the road-velocity design model, with the
    actuators of the set ``actuators`` (:data:`~.options.ACTUATOR_SETS`) as its controls."""
    P = fullcar_velocity_model(car)
    names = list(P.output_labels)
    acc = ["seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc"]
    lim = [f"susp_travel_{i}" for i in range(1, 5)] + [f"susp_y_travel_{i}" for i in range(1, 5)]
    tyre = [f"tire_defl_{i}" for i in range(1, 5)] + [f"tire_y_defl_{i}" for i in range(1, 5)]
    rows = [names.index(n) for n in acc + lim + tyre]
    wz = [acc_weight] * 6 + [1 / travel_limit] * 8 + [1 / tire_limit] * 8
    u = [8 + i for i in actuator_indices(actuators)]
    return np.asarray(P.A), np.asarray(P.B[:, u]), np.asarray(P.C[rows]), np.asarray(P.D[np.ix_(rows, u)]), wz


@functools.lru_cache(maxsize=16)
def fullcar_gain(car: FullCar, acc_weight=LqrOptions.acc_weight, travel_limit=LqrOptions.travel_limit,
                 tire_limit=LqrOptions.tire_limit, force_scale=LqrOptions.force_scale, actuators="all") -> np.ndarray:
    """LQR gain ``K`` (one row per actuator of ``actuators``: 8 x 28 for ``all``, 4 x 28 for
    ``vertical``), ``u = -K [xi; q']``."""
    return _lqr_gain(*_fullcar_problem(car, acc_weight, travel_limit, tire_limit, actuators), force_scale)


@functools.lru_cache(maxsize=16)
def fullcar_sampled(car: FullCar, period_s: float, latency_s: float = 0.0, acc_weight=LqrOptions.acc_weight,
                    travel_limit=LqrOptions.travel_limit, tire_limit=LqrOptions.tire_limit,
                    force_scale=LqrOptions.force_scale, actuators="all"):
    """The full-car LQR of the same cost designed for ``period_s`` and ``latency_s``
    (:func:`chassiskit.ride.control.sampled_lqr.design`)."""
    A, Bu, Cz, Dz, wz = _fullcar_problem(car, acc_weight, travel_limit, tire_limit, actuators)
    return sampled_lqr.design(A, Bu, *_cost(Cz, Dz, wz, force_scale), period_s, latency_s)


def sampled_law(name: str, measurements, actuators, d, n_internal: int = 0, anti_windup: bool = True) -> DiscreteLaw:
    """A :class:`~chassiskit.ride.control.sampled_lqr.SampledLQR` as a kernel law: its states are the
    plant states it does not measure (the last ``n_internal`` of the design's: actuator forces behind a
    lag, weighting filters), propagated by the design's own sampled model, and the past commands it
    issued: ``u[k] = -Kx m - Kc c``, ``c+ = (Ad - Bd K)[c, :] [m; c]``.

    With ``n_internal = 0`` the states are the past commands only, ``q+ = [u[k], q_1, ..., q_(n-1)]``.
    The internal states are the law's model of them: exact on the linear car, where the actuators
    apply the commands issued; at the force limit ``anti_windup`` (default true) runs that model on
    the force applied (:mod:`.anti_windup`)."""
    m, nq = d.Kx.shape[0], d.Kq.shape[1]
    if n_internal == 0:
        Ac = np.zeros((nq, nq))
        Bc = np.zeros((nq, d.Kx.shape[1]))
        if nq:
            Ac[:m], Bc[:m] = -d.Kq, -d.Kx
            Ac[m:, :nq - m] = np.eye(nq - m)
        return lti_law(name, measurements, actuators, Ac, Bc, -d.Kq, -d.Kx, d.period_s)
    n_meas = d.Kx.shape[1] - n_internal
    K = np.hstack([d.Kx, d.Kq])
    F = d.Ad - d.Bd @ K
    c = slice(n_meas, None)
    out = lti_law(name, measurements, actuators, F[c, c], F[c, :n_meas], -K[:, c], -K[:, :n_meas], d.period_s)
    if not anti_windup:
        return out
    # the law's model of its states runs on the force applied: c+ = Ad[c] z + Bd[c] f (exact observer
    # anti-windup; without it, at the force limit the modelled forces and filters run on a command the
    # car never received)
    Aw = np.zeros((F.shape[0] - n_meas, N_ACTUATORS))
    Aw[:, list(actuators)] = d.Bd[c]
    return checked(out, Aw, "observer (exact: the law's model of its states runs on the force applied)")


@functools.lru_cache(maxsize=16)
def tuned_sampled(car: FullCar, period_s: float, latency_s: float = 0.0, actuators: str = "all", tuning: str = "car",
                  comfort_weight: float = COMFORT_WEIGHT, acc_weight=LqrOptions.acc_weight,
                  travel_limit=LqrOptions.travel_limit, tire_limit=LqrOptions.tire_limit,
                  force_scale=LqrOptions.force_scale):
    """``(problem, SampledLQR)``: the full-car LQR designed for ``period_s`` and ``latency_s`` on the
    car's own cost (``tuning="car"``, :func:`chassiskit.ride.control.tuning.car_problem`) or on paper
    A's (``"paper"``) with the car's actuator lag as states."""
    from . import tuning as _t

    if tuning == "car":
        p = _t.car_problem(car, actuators, comfort_weight)
    else:
        p = _t.paper_problem(car, actuators, acc_weight, travel_limit, tire_limit, force_scale)
    return p, sampled_lqr.design(p.A, p.Bu, p.Q, p.R, p.N, period_s, latency_s)


def law(car: FullCar, period_s: float, design: str = "continuous", latency_s: float = 0.0, **options):
    """Full-state LQR as a kernel law (``u = -K x`` on the signals ``xi_<dof>``, ``<dof>_dot``).

    ``design="sampled"``: the gain (and the past commands' gain when ``latency_s > 0``) of the
    same cost designed for the period (:func:`fullcar_sampled`); else the continuous gain.
    ``actuators`` (an option, :data:`~.options.ACTUATOR_SETS`): the actuators designed for and
    driven; the others' commands are zero. ``tuning`` and ``comfort_weight``
    (:func:`chassiskit.ride.control.tuning.resolve`): the car's own cost, or paper A's. The car's
    cost, or a car with ``actuator_bandwidth_hz``, has states the law does not measure (the
    weighting filters, the forces behind the lag): the law keeps them itself and is always
    designed for its period (:func:`tuned_sampled`, :func:`sampled_law`)."""
    from . import tuning as _t

    meas = [f"xi_{d}" for d in fullcar.DOF] + [f"{d}_dot" for d in fullcar.DOF]
    actuators = options.get("actuators", "all")
    used = actuator_indices(actuators)
    comfort = options.pop("comfort_weight", COMFORT_WEIGHT)
    anti_windup = bool(options.pop("anti_windup", LqrOptions.anti_windup))
    how = _t.resolve(car, options.pop("tuning", "auto"), {**options, **({"comfort_weight": comfort}
                                                                        if comfort != COMFORT_WEIGHT else {})})
    if how == "car" or car.actuator_bandwidth_hz is not None:
        kw = dict(options, tuning=how)
        if how == "car":
            kw["comfort_weight"] = float(comfort)
        p, d = tuned_sampled(car, float(period_s), float(latency_s), **kw)
        out = sampled_law("lqr", meas, used, d, p.n_internal, anti_windup)
        out.info.update(design="sampled", latency_s=float(latency_s), tuning=how)
        return out
    if design == "sampled":
        d = fullcar_sampled(car, float(period_s), float(latency_s), **options)
        out = sampled_law("lqr", meas, used, d)
        out.info.update(design="sampled", latency_s=float(latency_s))
        return out
    K = fullcar_gain(car, **options)
    gains = {(i, m): -K[r, j] for r, i in enumerate(used) for j, m in enumerate(meas)}
    return static_law("lqr", meas, gains, period_s)


def quarter_car_gain(qc, acc_weight=LqrOptions.acc_weight, travel_limit=LqrOptions.travel_limit,
                     tire_limit=LqrOptions.tire_limit, force_scale=LqrOptions.force_scale) -> np.ndarray:
    """LQR gain (1 x 4) of a quarter car on its states (travel, body velocity, tyre deflection, wheel velocity)."""
    from .hinf import quarter_car_road_velocity_model

    P = quarter_car_road_velocity_model(qc.sprung_mass, qc.unsprung_mass, qc.susp_stiffness, qc.susp_damping,
                                        qc.tire_stiffness)
    A, B, C, D = (np.asarray(M) for M in (P.A, P.B, P.C, P.D))
    rows = [0, 1, 2]  # body_acc, susp_travel, tire_defl
    return _lqr_gain(A, B[:, 1:], C[rows], D[rows, 1:], [acc_weight, 1 / travel_limit, 1 / tire_limit], force_scale)


def quarter_car_sampled(qc, period_s: float, latency_s: float = 0.0, acc_weight=LqrOptions.acc_weight,
                        travel_limit=LqrOptions.travel_limit, tire_limit=LqrOptions.tire_limit,
                        force_scale=LqrOptions.force_scale):
    """:func:`quarter_car_gain`'s cost designed for ``period_s`` and ``latency_s``."""
    from .hinf import quarter_car_road_velocity_model

    P = quarter_car_road_velocity_model(qc.sprung_mass, qc.unsprung_mass, qc.susp_stiffness, qc.susp_damping,
                                        qc.tire_stiffness)
    A, B, C, D = (np.asarray(M) for M in (P.A, P.B, P.C, P.D))
    rows = [0, 1, 2]
    Q, R, N = _cost(C[rows], D[rows, 1:], [acc_weight, 1 / travel_limit, 1 / tire_limit], force_scale)
    return sampled_lqr.design(A, B[:, 1:], Q, R, N, period_s, latency_s)
