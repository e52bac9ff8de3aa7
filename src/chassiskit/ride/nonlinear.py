"""The car's nonlinear elements as the engine runs them: damper curves, end stops, tyre lift-off, actuator dynamics.

The linear car (:func:`chassiskit.ride.fullcar.state_space`) stays the plant, discretised exactly;
each nonlinear element is the difference between its force and the linear element's, a force
input evaluated every step from the state and held over the step (definitions and signs:
:mod:`chassiskit.conventions`, "Nonlinear elements"). Twelve such inputs:

* ``0..3``: along suspension i (the actuator ``fz_i``'s direction, positive extends it):
  ``-(F_i(v) - c_z v)`` for a damper curve, plus the bump and rebound stops' forces;
* ``4..7``: on wheel i, vertical: ``k_t (e - e_s)`` while the tyre is off the ground (its
  deflection ``e`` beyond its static compression ``e_s``), cancelling the linear tyre's force and
  its static load;
* ``8..11``: on wheel i, lateral: ``k_ty e_y`` while off the ground.

They read sixteen signals of the state: the travels, the travel velocities and the vertical and
lateral tyre deflections of the four corners (:data:`SIGNALS`).

Holding a stiff force over a step is stable while ``sqrt(k / m_u) dt <= 1`` (one radian of the
contact mode per step, :data:`MAX_RADIANS_PER_STEP`): a stop, or a damper curve's slope beyond the
linear damping, past that is refused before the run (:func:`check_step`), and a cubic stop whose
tangent stiffness grows past it during the run stops it with a message naming the corner.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SimulationError

#: The signals the nonlinear elements read, in order (:meth:`chassiskit.ride.fullcar.StateSpaceModel.signal_rows` names).
SIGNALS = tuple(f"susp_travel_{i}" for i in range(1, 5)) + tuple(f"susp_vel_{i}" for i in range(1, 5)) \
    + tuple(f"tire_defl_{i}" for i in range(1, 5)) + tuple(f"tire_y_defl_{i}" for i in range(1, 5))
#: Largest ``sqrt(k / m_u) dt`` of an element held over a step [rad].
MAX_RADIANS_PER_STEP = 1.0
#: Event bits per step: a wheel off the ground, an end stop engaged.
LIFT_OFF, STOP = 1, 2


@dataclass(frozen=True, eq=False)
class NonlinearElements:
    """The nonlinear elements of one car, per corner (:func:`from_car`), and the force inputs they act through.

    Attributes
    ----------
    curve_v, curve_f : ndarray, shape (4, K)
        Damper curve points per corner [m/s, N] (``curve_n[i]`` of them used; 0: the linear damper).
    curve_n : ndarray of int64, shape (4,)
    damping_lin : ndarray, shape (4,)
        The linear model's damping ``susp_damping_z`` [N s/m], which the curve's force replaces.
    stops : ndarray, shape (4, 6)
        ``[s_b, k_b, k_b3, s_r, k_r, k_r3]`` per corner [m, N/m, N/m^3]; ``inf`` clearance: no stop.
    static_load_n : ndarray, shape (4,)
        Static corner loads [N] (:func:`chassiskit.ride.fullcar.static_corner_loads`).
    static_defl : ndarray, shape (4,)
        Static tyre compression ``F_static / k_t`` [m] where the tyre lifts off, ``inf`` without lift-off.
    tire_kz, tire_ky, unsprung_mass : ndarray, shape (4,)
    bandwidth_hz, rate_limit_n_per_s : float or None
        Actuator bandwidth and rate limit.
    Bn : ndarray, shape (nx, 12)
        The twelve force inputs' columns in the model's state derivative.
    Dn : ndarray, shape (n_out, 12)
        Their direct feedthrough to the model's outputs (the accelerations).
    """

    curve_v: np.ndarray
    curve_f: np.ndarray
    curve_n: np.ndarray
    damping_lin: np.ndarray
    stops: np.ndarray
    static_load_n: np.ndarray
    static_defl: np.ndarray
    tire_kz: np.ndarray
    tire_ky: np.ndarray
    unsprung_mass: np.ndarray
    bandwidth_hz: float | None
    rate_limit_n_per_s: float | None
    Bn: np.ndarray
    Dn: np.ndarray

    @property
    def has_actuator_dynamics(self) -> bool:
        return self.bandwidth_hz is not None or self.rate_limit_n_per_s is not None

    @property
    def active_forces(self) -> np.ndarray:
        """Which of the twelve force inputs the car's elements can make nonzero (bool (12,))."""
        susp = bool(self.curve_n.any() or np.isfinite(self.stops[:, [0, 3]]).any())
        tyre = bool(np.isfinite(self.static_defl).any())
        return np.array([susp] * 4 + [tyre] * 8)


def from_car(car, so, outputs: tuple, accelerations: dict) -> NonlinearElements | None:
    """The nonlinear elements of ``car`` (``None`` for the linear car), ``so`` its
    :class:`chassiskit.ride.fullcar.SecondOrderModel`, ``outputs`` the model's output names and
    ``accelerations`` the acceleration outputs' DOF indices."""
    if not car.is_nonlinear:
        return None
    from .fullcar import static_corner_loads

    n = so.M.shape[0]
    minv = 1.0 / np.diag(so.M)
    by_name = {e.name: e for e in so.elements}
    Gq = np.zeros((n, 12))
    for i in range(4):
        Gq[:, i] = by_name[f"susp_z_{i + 1}"].J
        Gq[:, 4 + i] = by_name[f"tire_z_{i + 1}"].J
        Gq[:, 8 + i] = by_name[f"tire_y_{i + 1}"].J
    Bn = np.vstack([np.zeros((n, 12)), minv[:, None] * Gq])
    Dn = np.zeros((len(outputs), 12))
    for r, name in enumerate(outputs):
        if name in accelerations:
            Dn[r] = Bn[n + accelerations[name]]
    curves = car.corner("damper_curve_z")
    K = max((len(c.velocity_m_s) for c in curves), default=2) if curves else 2
    cv, cf, cn = np.zeros((4, K)), np.zeros((4, K)), np.zeros(4, dtype=np.int64)
    if curves:
        for i, c in enumerate(curves):
            m = len(c.velocity_m_s)
            cv[i, :m], cf[i, :m], cn[i] = c.velocity_m_s, c.force_n, m
    stops = np.full((4, 6), np.inf)
    for col, name in enumerate(("bump_stop_clearance_m", "bump_stop_stiffness", "bump_stop_stiffness_cubic",
                                "rebound_stop_clearance_m", "rebound_stop_stiffness", "rebound_stop_stiffness_cubic")):
        v = car.corner(name)
        if col % 3 == 0:
            stops[:, col] = np.inf if v is None else v
        else:
            stops[:, col] = 0.0 if v is None else v
    kz = np.array(car.corner("tire_stiffness_z"), dtype=float)
    loads = static_corner_loads(car)
    return NonlinearElements(cv, cf, cn, np.array(car.corner("susp_damping_z"), dtype=float), stops, loads,
                             loads / kz if car.tire_lift_off else np.full(4, np.inf), kz,
                             np.array(car.corner("tire_stiffness_y"), dtype=float),
                             np.array(car.corner("unsprung_mass"), dtype=float), car.actuator_bandwidth_hz,
                             car.actuator_rate_limit_n_per_s, Bn, Dn)


def max_tangent_stiffness(el: NonlinearElements, dt: float) -> np.ndarray:
    """Per corner, the largest stiffness [N/m] an element held over a step of ``dt`` [s] may have on its
    unsprung mass: ``m_u (MAX_RADIANS_PER_STEP / dt)^2``."""
    return el.unsprung_mass * (MAX_RADIANS_PER_STEP / dt) ** 2


def check_step(el: NonlinearElements, dt: float) -> None:
    """Refuse a step ``dt`` [s] over which an element's force cannot be held: a stop's linear stiffness, or
    a damper curve's slope beyond the linear damping, past :data:`MAX_RADIANS_PER_STEP` on its corner.

    Raises
    ------
    SimulationError
        Naming the corner, the element, and the step it needs.
    """
    kmax = max_tangent_stiffness(el, dt)
    for i in range(4):
        for col, what in ((1, "bump stop"), (4, "rebound stop")):
            k = el.stops[i, col]
            if np.isfinite(el.stops[i, col - 1]) and k > kmax[i]:
                need = MAX_RADIANS_PER_STEP * np.sqrt(el.unsprung_mass[i] / k)
                raise SimulationError(f"the {what} of corner {i + 1} ({k:.4g} N/m on {el.unsprung_mass[i]:g} kg) is too stiff "
                                      f"for the time step {dt:g} s: its contact mode needs a step of {need:.2g} s or less "
                                      "(--dt-s), or a softer stop")
        n = el.curve_n[i]
        if n > 0:
            slopes = np.diff(el.curve_f[i, :n]) / np.diff(el.curve_v[i, :n])
            dc = float(np.max(np.abs(slopes - el.damping_lin[i])))
            if dc * dt / el.unsprung_mass[i] > MAX_RADIANS_PER_STEP:
                need = MAX_RADIANS_PER_STEP * el.unsprung_mass[i] / dc
                raise SimulationError(f"the damper curve of corner {i + 1} departs from susp_damping_z by {dc:.4g} N s/m, too "
                                      f"much to hold over the time step {dt:g} s on {el.unsprung_mass[i]:g} kg: use a step of "
                                      f"{need:.2g} s or less (--dt-s), or set susp_damping_z near the curve's slope")


def stop_too_stiff(el: NonlinearElements, dt: float, t: float, corner: int) -> SimulationError:
    """The error for a run stopped at time ``t`` [s] because a cubic stop of ``corner`` (0-based) grew stiffer than
    the step allows."""
    kmax = max_tangent_stiffness(el, dt)[corner]
    return SimulationError(f"at t = {t:.4f} s the end stop of corner {corner + 1} is compressed so far that its tangent "
                           f"stiffness passes {kmax:.4g} N/m, more than the time step {dt:g} s can hold on "
                           f"{el.unsprung_mass[corner]:g} kg (sqrt(k / m_u) dt > {MAX_RADIANS_PER_STEP:g}): use a smaller "
                           "step (--dt-s) or a softer cubic term")

