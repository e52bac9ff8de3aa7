"""Paper A's upper level made well-posed: a reference body whose corner velocities the quarter cars track.

Paper A (Sec. 3) calls its scheme model-reference: the upper level turns the road into body-level
targets (Eq. 59-63), corner forces (Eq. 15-24) and quarter-car target accelerations (Eq. 39-50),
and the eight lower-level controllers track them. Taken literally
(:mod:`chassiskit.ride.control.printed_upper_level`, still selectable as ``upper_level="printed_equations"``) that is
ill-posed: the force angle ``gamma_ei = atan(y_ei / z_ei)`` swings to +-90 deg whenever the
vertical road input crosses zero, the 5x5 system then turns near-singular (corner forces of
173 kN before clipping measured on wu2014, class D), the "target" is a 99.7 % bound proportional
to the road height rather than a motion, and nothing tracks it (it is added to the command).

Here each step keeps its role with a well-posed content:

* **Body-level targets** (replaces Eq. 59-63): the motion of a *reference body*, the car's rigid
  body (mass ``m_c``, inertias ``I_y, I_x, I_z``) on the series suspension-and-tyre springs
  ``k k_t / (k + k_t)`` of each corner, driven by the road at the four wheels, with an ideal
  skyhook damper per corner ``c_i = 2 zeta sqrt(k_ser m_ci)`` (each corner's static share
  ``m_ci`` damped at ratio ``zeta``): the ride the body should have on this road. Linear, time
  invariant, driven by the road only.
* **Corner forces** (replaces Eq. 15-24 and the angle ``gamma_ei``): the reference body's own
  spring and sky forces, vertical and lateral apart; no 5x5 solve per cycle, nothing singular.
* **Quarter-car targets** (replaces Eq. 39-50): the reference body's velocity at each corner's
  attachment point, ``z_c' - x_i theta' + y_i phi'`` and ``y_c' + x_i psi' - h phi'``
  (:mod:`chassiskit.conventions`). Eq. 39-50's half-sum with the released quarter car's own
  acceleration would need an integrator per corner (a marginally stable target); the rigid-body
  kinematics give every corner a target consistent with one body.
* **Tracking**: every local controller receives its corner's body-point velocity *minus* the
  target in place of the velocity (``body_z_vel_i`` -> ``body_z_vel_i - v*_z,i``, likewise
  laterally): the targets are reference inputs, not forces added to the command.

The reference is sampled at the control period (zero-order hold of the road sample of the
control instant) and composed with the local controllers into one linear law
(:func:`with_reference`), so it costs its nonzeros in the kernel and leaves the closed loop's
poles to the local controllers (it is driven by the road alone: the closed loop is block
triangular, its spectral radius the local loop's or the reference's own, whichever is larger).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from ...errors import InputError
from ...vehicle import FullCar
from ..quartercar import mass_shares
from ..law import DiscreteLaw

#: Reference-body coordinates (the body DOFs of :data:`chassiskit.ride.fullcar.DOF`).
BODY_DOF = ("zc", "yc", "pitch", "roll", "yaw")
#: The measurement each target replaces, corners 1..4 vertical then lateral.
TRACKED = tuple(f"body_z_vel_{i}" for i in range(1, 5)) + tuple(f"body_y_vel_{i}" for i in range(1, 5))
ROAD = tuple(f"zr_{i}" for i in range(1, 5)) + tuple(f"yr_{i}" for i in range(1, 5))


def corner_jacobians(car: FullCar) -> tuple[np.ndarray, np.ndarray]:
    """``(Jz, Jy)``, each (4, 5): body-point displacement at corner i per body DOF (:data:`BODY_DOF`)."""
    x, y = car.corner_positions()
    h = car.lateral_attachment_height
    Jz = np.zeros((4, 5))
    Jy = np.zeros((4, 5))
    Jz[:, 0], Jz[:, 2], Jz[:, 3] = 1.0, -x, y
    Jy[:, 1], Jy[:, 3], Jy[:, 4] = 1.0, -h, x
    return Jz, Jy


def reference_body(car: FullCar, damping_ratio: float = 0.7, frequency_hz: float | None = None):
    """The continuous reference body ``(A, B, C)``: states ``[q; q']`` (q in :data:`BODY_DOF`),
    inputs the road (:data:`ROAD`) [m], outputs the target body-point velocities (:data:`TRACKED`) [m/s].

    ``M q'' = sum_i J_i^T (k_i (r_i - J_i q) - c_i J_i q')`` over the vertical and lateral corner
    elements. ``k_i`` [N/m] is the corner's series suspension and tyre spring ``k k_t / (k + k_t)``,
    or, with ``frequency_hz``, the spring that puts the corner's share at that frequency,
    ``m_ci (2 pi f)^2`` (a softer "virtual" suspension: the body follows the road only below
    ``f``); ``c_i = 2 zeta sqrt(k_i m_ci)`` [N s/m].
    """
    if not (np.isfinite(damping_ratio) and damping_ratio > 0):
        raise InputError(f"must be finite and > 0, got {damping_ratio!r}", where="reference_damping_ratio")
    if frequency_hz is not None and not (np.isfinite(frequency_hz) and frequency_hz > 0):
        raise InputError(f"must be finite and > 0 [Hz], got {frequency_hz!r}", where="reference_frequency_hz")
    Jz, Jy = corner_jacobians(car)
    J = np.vstack([Jz, Jy])  # (8, 5)
    m = mass_shares(car)
    if frequency_hz is None:
        kz, ktz = np.array(car.corner("susp_stiffness_z")), np.array(car.corner("tire_stiffness_z"))
        ky, kty = np.array(car.corner("susp_stiffness_y")), np.array(car.corner("tire_stiffness_y"))
        k = np.r_[kz * ktz / (kz + ktz), ky * kty / (ky + kty)]
    else:
        k = np.r_[m, m] * (2 * np.pi * frequency_hz) ** 2
    c = 2.0 * damping_ratio * np.sqrt(k * np.r_[m, m])
    M = np.diag([car.sprung_mass, car.sprung_mass, car.pitch_inertia, car.roll_inertia, car.yaw_inertia])
    Minv = np.linalg.inv(M)
    K = J.T @ (k[:, None] * J)
    Cd = J.T @ (c[:, None] * J)
    A = np.block([[np.zeros((5, 5)), np.eye(5)], [-Minv @ K, -Minv @ Cd]])
    B = np.vstack([np.zeros((5, 8)), Minv @ J.T @ np.diag(k)])
    C = np.hstack([np.zeros((8, 5)), J])
    return A, B, C


def discrete_reference(car: FullCar, period_s: float, damping_ratio: float = 0.7, frequency_hz: float | None = None):
    """``(Ad, Bd, C)`` of :func:`reference_body` with the road sample held over ``period_s`` [s] (ZOH, exact)."""
    A, B, C = reference_body(car, damping_ratio, frequency_hz)
    n, m = B.shape
    E = expm(np.block([[A, B], [np.zeros((m, n + m))]]) * period_s)
    return E[:n, :n], E[:n, n:], C


def with_reference(law: DiscreteLaw, car: FullCar, damping_ratio: float = 0.7, frequency_hz: float | None = None,
                   name: str | None = None) -> DiscreteLaw:
    """``law`` (the local controllers) tracking the reference body: one linear law.

    With reference state ``xr`` (``xr+ = Ar xr + Br w``, targets ``v* = Cr xr``) and ``S`` putting
    each target on the measurement it replaces (:data:`TRACKED`), the local law sees ``m - S v*``::

        [xr; xc]+ = [[Ar, 0], [-Bc S Cr, Ac]] [xr; xc] + [[0, Br], [Bc, 0]] [m; w]
        u         = [-Dc S Cr, Cc] [xr; xc] + [Dc, 0] [m; w]

    ``w`` are the road inputs, appended to the measurements (:data:`ROAD`). A tracked signal the
    local law does not measure gets no target (its corner's law uses other signals).
    """
    if law.feedforward is not None:
        raise InputError("the reference replaces paper A's feedforward upper level; give the local law alone",
                         where=f"controller '{law.name}'")
    Ar, Br, Cr = discrete_reference(car, law.period_s, damping_ratio, frequency_hz)
    nr = Ar.shape[0]
    meas = tuple(law.measurements)
    nm, nc, nu = len(meas), law.Ac.shape[0], law.Cc.shape[0]
    S = np.zeros((nm, 8))
    for t, sig in enumerate(TRACKED):
        if sig in meas:
            S[meas.index(sig), t] = 1.0
    SC = S @ Cr  # (nm, nr)
    Ac = np.block([[Ar, np.zeros((nr, nc))], [-law.Bc @ SC, law.Ac]])
    Bc = np.block([[np.zeros((nr, nm)), Br], [law.Bc, np.zeros((nc, 8))]])
    Cc = np.hstack([-law.Dc @ SC, law.Cc])
    Dc = np.hstack([law.Dc, np.zeros((nu, 8))])
    info = dict(law.info, reference_states=nr, reference_damping_ratio=damping_ratio, reference_frequency_hz=frequency_hz)
    return DiscreteLaw(name or law.name, meas + ROAD, Ac, Bc, Cc, Dc, law.period_s, law.semi_active, law.vrel,
                       None, law.carry_error, info, law.allocation)
