"""Paper A's upper level as printed (Sec. 2-3): predicted body accelerations, corner forces, quarter-car targets.

Pure functions on arrays, compiled by numba (``fn.py_func`` is the plain function; :data:`upper_level_py`
and :data:`rows_py` are the interpreted twins, with no compiled code inside). Signs follow
:mod:`chassiskit.conventions`; where the printed equations disagree with that geometry, the
function says which one it replaces. The hierarchical law carries it as a
:class:`chassiskit.ride.law.RoadFeedforward` (:func:`feedforward`): the engine adds its forces
to the commands without knowing what made them.
"""

from __future__ import annotations

import types

import numba
import numpy as np

from ...vehicle import FullCar
from ..law import RoadFeedforward
from ..quartercar import mass_shares

#: Layout of the parameter vector ``P`` the compiled functions take.
PARAMS = ("m_c", "I_y", "I_x", "I_z", "l_f", "l_r", "l_1", "l_2", "l_3", "l_4", "h", "t_s",
          "m_c1", "m_c2", "m_c3", "m_c4", "feedforward_gain")


def parameter_vector(car: FullCar, prediction_time_s: float, feedforward_gain: float = 1.0) -> np.ndarray:
    """``P`` for :func:`upper_level` (see :data:`PARAMS`).

    Raises
    ------
    InputError
        Tracks that differ by axle: the printed equations (Eq. 20-24, 59-63) hold one track.
    """
    if isinstance(car.cg_to_left_track, tuple) or isinstance(car.cg_to_right_track, tuple):
        from ...errors import InputError

        raise InputError("paper A's printed upper level holds one track for both axles; this car's tracks "
                         "differ by axle (use upper_level = body or reference)", where="upper_level")
    return np.array([car.sprung_mass, car.pitch_inertia, car.roll_inertia, car.yaw_inertia,
                     car.cg_to_front_axle, car.cg_to_rear_axle, car.cg_to_left_track, car.cg_to_right_track,
                     car.seat_lateral_offset, car.seat_longitudinal_offset, car.lateral_attachment_height,
                     prediction_time_s, *mass_shares(car), feedforward_gain], dtype=float)


@numba.njit(cache=True)
def predicted_accelerations(r, P, out):
    """Paper A Eq. 59-63: predicted body accelerations from the road inputs ``r`` (8,) [m].

    ``out`` (5,) receives ``(z_c'', y_c'', theta'', phi'', psi'')`` [m/s^2, rad/s^2], each
    ``0.6 / 3 * (road measure) / t_s^2`` (the paper's "99.7 %" rule).

    Eq. 63 prints the yaw prediction with the VERTICAL inputs over the TRACK; a yaw angle is
    set by the lateral inputs over the wheelbase, so here it is
    ``atan(((y_1 + y_2) - (y_3 + y_4)) / (2 (l_f + l_r)))`` (front displaced left = nose-left).
    Eq. 61-62 agree with the conventions (pitch nose-down when the front is lower; roll left-up
    when the left is higher) and are used as printed.
    """
    l_f, l_r, l_1, l_2, t_s = P[4], P[5], P[6], P[7], P[11]
    g = 0.2 / (t_s * t_s)
    out[0] = g * (r[0] + r[1] + r[2] + r[3]) / 4.0
    out[1] = g * (r[4] + r[5] + r[6] + r[7]) / 4.0
    out[2] = g * np.arctan(((r[2] - r[0]) + (r[3] - r[1])) / (2.0 * (l_f + l_r)))
    out[3] = g * np.arctan(((r[0] - r[1]) + (r[2] - r[3])) / (2.0 * (l_1 + l_2)))
    out[4] = g * np.arctan(((r[4] + r[5]) - (r[6] + r[7])) / (2.0 * (l_f + l_r)))


@numba.njit(cache=True)
def force_angles(r, out):
    """``gamma_ei = atan(y_ei / z_ei)`` [rad] (paper A after Eq. 19), in (-pi/2, pi/2]; ``z = 0`` gives +-pi/2."""
    for i in range(4):
        z, y = r[i], r[4 + i]
        if z == 0.0:
            out[i] = np.pi / 2 if y >= 0.0 else -np.pi / 2
        else:
            out[i] = np.arctan(y / z)


@numba.njit(cache=True)
def body_equations(gamma, P):
    """The 5x5 matrix of paper A Eq. 15-19 in the unknowns ``(F_1..F_4, F_p)``.

    Rows: heave, lateral, pitch, roll, yaw, each equal to the body's mass or inertia times its
    acceleration. ``F_iz = F_i cos(gamma_i)``, ``F_iy = F_i sin(gamma_i)``; ``F_p`` is the seat
    force on the driver (the body gets ``-F_p`` at ``x = +l_4, y = -l_3``). With an attachment
    height ``h`` the lateral forces add ``-h F_iy`` to the roll row (Eq. 18 is the ``h = 0`` case).
    """
    l_f, l_r, l_1, l_2, l_3, l_4, h = P[4], P[5], P[6], P[7], P[8], P[9], P[10]
    x = np.array([l_f, l_f, -l_r, -l_r])
    y = np.array([l_1, -l_2, l_1, -l_2])
    A = np.zeros((5, 5))
    for i in range(4):
        c, s = np.cos(gamma[i]), np.sin(gamma[i])
        A[0, i] = c
        A[1, i] = s
        A[2, i] = -x[i] * c
        A[3, i] = y[i] * c - h * s
        A[4, i] = x[i] * s
    A[0, 4] = -1.0
    A[2, 4] = l_4
    A[3, 4] = l_3
    return A


@numba.njit(cache=True)
def _lu_solve(A, b, out):
    """Gaussian elimination with partial pivoting on copies of ``A`` (n x n) and ``b``; returns
    ``|det A|`` (0 when singular, then ``out`` is untouched). A few hundred flops, no LAPACK call:
    this runs every control cycle."""
    n = A.shape[0]
    M = A.copy()
    v = b.copy()
    det = 1.0
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(M[i, k]) > abs(M[p, k]):
                p = i
        if M[p, k] == 0.0:
            return 0.0
        if p != k:
            for j in range(n):
                M[k, j], M[p, j] = M[p, j], M[k, j]
            v[k], v[p] = v[p], v[k]
        det *= M[k, k]
        for i in range(k + 1, n):
            f = M[i, k] / M[k, k]
            for j in range(k, n):
                M[i, j] -= f * M[k, j]
            v[i] -= f * v[k]
    for i in range(n - 1, -1, -1):
        acc = v[i]
        for j in range(i + 1, n):
            acc -= M[i, j] * out[j]
        out[i] = acc / M[i, i]
    return abs(det)


@numba.njit(cache=True)
def corner_forces(acc, gamma, P, out):
    """Solve Eq. 15-19 for ``(F_1..F_4, F_p)`` [N] given the five body accelerations ``acc``.

    Solved numerically (not by the appendix's printed lambda coefficients); when the matrix is
    singular or nearly so, the minimum-norm least-squares solution. "Nearly" is judged by the
    Hadamard ratio ``prod ||row_i|| / |det A|`` (>= 1, a cheap bound-like condition measure: one
    LU instead of an SVD per control cycle) above 1e10, e.g. when every gamma is zero and the
    lateral and yaw rows vanish. Returns that ratio (inf when singular).
    """
    A = body_equations(gamma, P)
    b = np.array([P[0] * acc[0], P[0] * acc[1], P[1] * acc[2], P[2] * acc[3], P[3] * acc[4]])
    rows = 1.0
    for i in range(5):
        rows *= np.sqrt(np.sum(A[i] * A[i]))
    x = np.zeros(5)
    det = _lu_solve(A, b, x)
    cond = rows / det if det > 0.0 else np.inf
    if cond < 1e10:
        out[:] = x
    else:
        out[:] = np.linalg.lstsq(A, b, -1.0)[0]
    return cond


@numba.njit(cache=True)
def quarter_car_targets(acc, F, gamma, P, out):
    """Target accelerations of the eight quarter-car bodies (paper A Eq. 39-50), ``out`` (8,).

    Releasing the neighbour constraints moves quarter car i's body by ``dz_ci`` with
    ``dz_ci'' = (F_iz / m_ci - z_ci'') / 2`` where ``z_ci''`` is the rigid body's acceleration
    at corner i; the target is ``z_ci'' + dz_ci''`` (likewise laterally with ``F_iy``). This is
    Eq. 41 for corner 1 and Eq. 47 for corner 1 laterally; Eq. 42-44 and 48-50 print other
    signs for the other corners (Eq. 43 negates the force and heave terms but not roll), which
    no single geometry gives, so the corner-1 form is used at every corner with the corner
    point of :mod:`chassiskit.conventions` (and the lateral corner point ``y_c + x_i psi - h phi``
    in place of Eq. 33-36's ``+- l_1 phi``).
    """
    l_f, l_r, l_1, l_2, h = P[4], P[5], P[6], P[7], P[10]
    x = np.array([l_f, l_f, -l_r, -l_r])
    y = np.array([l_1, -l_2, l_1, -l_2])
    for i in range(4):
        m = P[12 + i]
        zc = acc[0] - x[i] * acc[2] + y[i] * acc[3]
        yc = acc[1] + x[i] * acc[4] - h * acc[3]
        out[i] = 0.5 * (zc + F[i] * np.cos(gamma[i]) / m)
        out[4 + i] = 0.5 * (yc + F[i] * np.sin(gamma[i]) / m)


@numba.njit(cache=True)
def upper_level(r, P, ff):
    """One upper-level cycle: road ``r`` (8,) -> feedforward forces ``ff`` (8,) [N].

    ``ff_i = feedforward_gain * m_ci * a_i*``: the force that gives quarter car i's body its
    target acceleration ``a_i*`` (vertical for ``fz_i``, lateral for ``fy_i``).
    """
    acc = np.zeros(5)
    gamma = np.zeros(4)
    F = np.zeros(5)
    a = np.zeros(8)
    predicted_accelerations(r, P, acc)
    force_angles(r, gamma)
    corner_forces(acc, gamma, P, F)
    quarter_car_targets(acc, F, gamma, P, a)
    g = P[16]
    for i in range(4):
        ff[i] = g * P[12 + i] * a[i]
        ff[4 + i] = g * P[12 + i] * a[4 + i]


@numba.njit(cache=True)
def rows(R, P, FF):
    """:func:`upper_level` for every road sample ``R[k]`` (n, 8): ``FF[k]`` (n, 8) [N]."""
    ff = np.zeros(8)
    for k in range(R.shape[0]):
        upper_level(R[k], P, ff)
        for i in range(8):
            FF[k, i] = ff[i]


def _interpreted(fn, names):
    """The plain-Python twin of a compiled function whose callees are also interpreted."""
    g = dict(fn.py_func.__globals__)
    g.update({n: globals()[n].py_func for n in names})
    twin = types.FunctionType(fn.py_func.__code__, g, fn.py_func.__name__ + "_py")
    twin.__qualname__ = twin.__name__  # found by that name: a law carrying it pickles (sweeps, Dask)
    return twin


#: The NumPy twin of :func:`upper_level` (used by the kernel's twin): no compiled code inside.
corner_forces_py = _interpreted(corner_forces, ("body_equations", "_lu_solve"))
upper_level_py = _interpreted(upper_level, ("predicted_accelerations", "force_angles", "quarter_car_targets"))
upper_level_py.__globals__["corner_forces"] = corner_forces_py
rows_py = _interpreted(rows, ())
rows_py.__globals__["upper_level"] = upper_level_py


def feedforward(car: FullCar, prediction_time_s: float, feedforward_gain: float = 1.0) -> RoadFeedforward:
    """Paper A's printed upper level for ``car`` as a law's road feedforward (see :func:`upper_level`)."""
    return RoadFeedforward("paper A's printed upper level", parameter_vector(car, prediction_time_s, feedforward_gain),
                           upper_level, rows, rows_py)
