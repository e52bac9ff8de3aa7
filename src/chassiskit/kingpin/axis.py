"""The exact method: the fixed screw axis that best explains every measured wheel pose.

Model, for rows i = 1..n (R_i wheel orientation, P_i wheel-centre position)::

    R_i = Rot(w, theta_i) R_c
    P_i = p + Rot(w, theta_i) (X - p) + h theta_i w

with axis direction ``w``, axis point ``p``, pitch ``h`` [mm/rad], a reference pose
``R_c, X`` and one rotation angle ``theta_i`` per row. The fit has two linear stages,
both exact on noise-free rigid screw motion:

1. Direction (a SARA-type fixed-axis fit on the rotations): the axis is the vector the
   rotations share, ``R_i w_b = w`` for a body-fixed ``w_b``. Minimising
   ``sum |R_i w_b - w|^2`` over unit ``w, w_b`` is maximising ``w^T (sum R_i) w_b``:
   ``w`` and ``w_b`` are the leading singular vectors of ``S = sum R_i``. The polar factor
   of ``S`` is a rotation of the same family (the mean pose), taken as ``R_c``, and each
   ``theta_i`` is the least-squares angle of ``R_i R_c^T`` about ``w``.
2. Location and pitch: with ``w`` and the ``theta_i`` known, the position model is linear
   in ``X``, the two components of ``p`` normal to ``w``, and ``h``; in the basis
   (u1, u2, w) it splits into a complex 2x2 system (the plane normal to the axis: a
   circle fit with known angles) and a straight-line fit along the axis (the pitch).

Everything is vectorised over leading (batch) axes so the bootstrap runs as one call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import axis_parameters, nearest_rotation, skew
from .ground import centre_from_rows, ground_rows


@dataclass
class ScrewAxisFit:
    """A fitted fixed screw axis (arrays carry any batch axes in front).

    Attributes
    ----------
    direction : ndarray, shape (..., 3)
        Unit axis direction, pointing up [-].
    ground_point_mm : ndarray, shape (..., 3)
        The axis' intersection G with the ground plane z = 0 [mm].
    wheel_centre0_mm : ndarray, shape (..., 3)
        Straight-ahead wheel centre W0 used for the offsets [mm].
    pitch_mm_per_deg : ndarray, shape (...)
        Translation along the axis per degree of rotation [mm/deg]; 0 for a kingpin.
    angle_deg : ndarray, shape (..., n)
        Rotation of each row about the axis, from the mean pose [deg].
    residual_mm : ndarray, shape (..., n, 3)
        Measured minus fitted wheel-centre positions [mm].
    residual_rms_mm : ndarray, shape (...)
        Weighted RMS of the wheel-centre position residual (3-D distance) [mm].
    residual_rot_rms_deg : ndarray, shape (...)
        Weighted RMS of the angle between measured and fitted orientations [deg].
    parameters : dict of str to ndarray
        :func:`geometry.axis_parameters` of the fitted axis.
    """

    direction: np.ndarray
    ground_point_mm: np.ndarray
    wheel_centre0_mm: np.ndarray
    pitch_mm_per_deg: np.ndarray
    angle_deg: np.ndarray
    residual_mm: np.ndarray
    residual_rms_mm: np.ndarray
    residual_rot_rms_deg: np.ndarray
    parameters: dict


def fit_screw_axis(R, wc_mm, w0_rows_mm, weights=None) -> ScrewAxisFit:
    """Least-squares fixed screw axis of a set of wheel poses.

    Parameters
    ----------
    R : array_like, shape (..., n, 3, 3)
        Wheel orientations (:func:`geometry.pose_from_angles`).
    wc_mm : array_like, shape (..., n, 3)
        Wheel-centre displacements from the straight-ahead position [mm].
    w0_rows_mm : array_like, shape (..., n, 3) or (..., 3)
        The straight-ahead wheel centre W0 in the kingpin frame [mm], or per-row
        estimates of it (:meth:`SteerTest.straight_ahead_centre_per_row`), from which W0
        is taken on the straight-ahead ground plane (:mod:`chassiskit.kingpin.ground`:
        x, y their weighted mean, z the ground polynomial at steer 0, the steer read from
        ``R``), so that the result does not depend on how the rig's pad moved.
    weights : array_like, shape (..., n), optional
        Non-negative row weights (bootstrap counts); all ones by default.

    Returns
    -------
    ScrewAxisFit
        Exact (to rounding) when the poses are a rigid screw motion about a fixed axis.
        Degenerate sets (all rows one pose, as a bootstrap resample of a short window
        can be) give NaN without a warning; callers check.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return _fit(R, wc_mm, w0_rows_mm, weights)


def _fit(R, wc_mm, w0_rows_mm, weights):
    R = np.asarray(R, dtype=float)
    wc = np.asarray(wc_mm, dtype=float)
    w0r = np.asarray(w0_rows_mm, dtype=float)
    w = np.ones(R.shape[:-2]) if weights is None else np.broadcast_to(np.asarray(weights, float), R.shape[:-2])
    wsum = w.sum(-1)
    if w0r.ndim == R.ndim - 1:
        steer = np.degrees(np.arctan2(-R[..., 0, 1], R[..., 1, 1]))
        g = ground_rows(steer.ravel())
        w0 = centre_from_rows(steer, w0r, np.abs(steer) <= g.window_deg, g.degree, w)
    else:
        w0 = np.broadcast_to(w0r, R.shape[:-3] + (3,))
    P = wc + w0[..., None, :]

    # Stage 1: the direction the rotations share, the mean pose, each row's angle.
    # With Q_i = R_i R_c^T: tr Q_i = <R_i, R_c>, w^T Q_i w = <R_i, w w^T R_c> and
    # w . vee(Q_i - Q_i^T) = <R_i, [w]x R_c> (Frobenius products: no small matmuls).
    S = np.einsum("...n,...nij->...ij", w, R)
    U, _, _ = np.linalg.svd(S)
    omega = U[..., :, 0]
    omega = np.where(omega[..., 2:3] < 0, -omega, omega)
    Rc = nearest_rotation(S)
    KRc = skew(omega) @ Rc
    WRc = omega[..., :, None] * np.einsum("...j,...jk->...k", omega, Rc)[..., None, :]
    M = np.ascontiguousarray(np.stack([Rc, WRc, KRc], -1).reshape(Rc.shape[:-2] + (9, 3)))
    # einsum, not matmul: a threaded BLAS call on these skinny shapes is slow on a busy host
    prods = np.einsum("...nk,...kj->...nj", R.reshape(R.shape[:-2] + (9,)), M)  # tr, w^T Q w, b
    tr, wqw, b = prods[..., 0], prods[..., 1], prods[..., 2]
    theta = np.arctan2(b, tr - wqw)
    c, sn = np.cos(theta), np.sin(theta)

    # Stage 2, in the basis (u1, u2, w) with u2 = w x u1: the position model splits into
    # a plane part, z_i = A e^{i theta_i} + q in complex numbers (z = P.u1 + i P.u2,
    # q = the axis point p, A = X - p), and an axial part P.w = X.w + h theta_i. Both
    # are linear least squares with closed-form normal equations.
    e = np.zeros_like(omega)
    e[..., 0] = 1.0
    u1 = np.cross(omega, e)
    small = np.linalg.norm(u1, axis=-1, keepdims=True) < 1e-6
    e2 = np.zeros_like(omega)
    e2[..., 1] = 1.0
    u1 = np.where(small, np.cross(omega, e2), u1)
    u1 /= np.linalg.norm(u1, axis=-1, keepdims=True)
    u2 = np.cross(omega, u1)
    basis = np.ascontiguousarray(np.stack([u1, u2, omega], -1))  # (..., 3, 3), columns u1, u2, w
    Pb = np.einsum("...nk,...kj->...nj", P, basis)
    z = Pb[..., 0] + 1j * Pb[..., 1]
    ez = c + 1j * sn
    W_ = wsum
    E = np.einsum("...n,...n->...", w, ez)
    r1 = np.einsum("...n,...n->...", w, np.conj(ez) * z)
    r2 = np.einsum("...n,...n->...", w, z)
    det = W_ * W_ - np.abs(E) ** 2
    A = (W_ * r1 - np.conj(E) * r2) / det
    q = (W_ * r2 - E * r1) / det
    za = Pb[..., 2]
    tm = np.einsum("...n,...n->...", w, theta) / W_
    zm = np.einsum("...n,...n->...", w, za) / W_
    dt = theta - tm[..., None]
    h = np.einsum("...n,...n,...n->...", w, dt, za - zm[..., None]) / np.einsum("...n,...n,...n->...", w, dt, dt)
    x3 = zm - h * tm
    rz = z - A[..., None] * ez - q[..., None]
    ra = za - x3[..., None] - h[..., None] * theta
    p = q.real[..., None] * u1 + q.imag[..., None] * u2
    res = np.einsum("...kj,...nj->...nk", basis, np.stack([rz.real, rz.imag, ra], -1))
    res_rms = np.sqrt(np.einsum("...n,...n->...", w, np.abs(rz) ** 2 + ra**2) / W_)
    # |R_i - F_i|_F^2 with the fitted F_i = c R_c + s [w]x R_c + (1 - c) w w^T R_c; the
    # angle between them is 2 asin(|R_i - F_i|_F / sqrt(8)).
    dist2 = np.clip(6.0 - 2.0 * (c * tr + sn * b + (1.0 - c) * wqw), 0.0, None)
    rot_err = np.degrees(2.0 * np.arcsin(np.clip(np.sqrt(dist2 / 8.0), 0.0, 1.0)))
    rot_rms = np.sqrt(np.einsum("...n,...n->...", w, rot_err**2) / W_)
    params = axis_parameters(omega, p, w0)
    return ScrewAxisFit(
        direction=omega,
        ground_point_mm=params["ground_point_mm"],
        wheel_centre0_mm=w0,
        pitch_mm_per_deg=h * np.pi / 180.0,
        angle_deg=np.degrees(theta),
        residual_mm=res,
        residual_rms_mm=res_rms,
        residual_rot_rms_deg=rot_rms,
        parameters=params,
    )


def fit_steer_test(test, weights=None) -> ScrewAxisFit:
    """:func:`fit_screw_axis` of a :class:`~chassiskit.kingpin.data.SteerTest`.

    Parameters
    ----------
    test : SteerTest
        Data in the left-wheel frame.
    weights : array_like, shape (n,), optional
        Row weights.

    Returns
    -------
    ScrewAxisFit
    """
    return fit_screw_axis(test.poses(), test.wheel_centre_displacement(), test.straight_ahead_centre(), weights)
