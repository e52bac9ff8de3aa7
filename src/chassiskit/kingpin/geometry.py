"""Wheel poses and steering-axis geometry in the kingpin frame.

The frame (see ``docs/kingpin.md``): ISO 8855 for a LEFT wheel, x forward, y left
(outboard), z up, origin at the straight-ahead contact-patch centre C0 on the ground
plane z = 0. Angles are in degrees at the public boundary and radians inside; lengths
are in millimetres.

A wheel pose is the rotation matrix ``R = [n, m, n x m]`` whose columns are, in the
ground frame, the wheel-fixed forward line ``n`` (horizontal at straight-ahead), the
spin axis ``m`` (outboard) and the wheel-fixed "up" line. Every function here is
vectorised over leading axes.
"""

from __future__ import annotations

import numpy as np

from ..conventions import GLOSSARY, label

#: The results every method reports, in this order [deg or mm].
RESULT_KEYS = (
    "caster_deg",
    "kpi_deg",
    "scrub_radius_mm",
    "caster_trail_mm",
    "normal_trail_mm",
    "kingpin_offset_wc_mm",
    "kingpin_offset_wc_horizontal_mm",
    "caster_offset_wc_mm",
)

#: Units of :data:`RESULT_KEYS` (from :data:`chassiskit.conventions.GLOSSARY`, with their meaning).
RESULT_UNITS = {k: GLOSSARY[k].unit for k in RESULT_KEYS}

#: Short human names of :data:`RESULT_KEYS` (with the paper's symbol).
RESULT_LABELS = {k: label(k) for k in RESULT_KEYS}


def rotation_about(axis, angle_rad):
    """Rotation matrices about unit axes (Rodrigues' formula).

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Unit rotation axes [-].
    angle_rad : array_like, shape (...)
        Right-handed rotation angles about ``axis`` [rad].

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``cos(a) I + sin(a) [k]x + (1 - cos(a)) k k^T`` (element-wise, no small matmuls).
    """
    k = np.asarray(axis, dtype=float)
    a = np.asarray(angle_rad, dtype=float)
    c = np.cos(a)[..., None, None]
    s = np.sin(a)[..., None, None]
    kk = k[..., :, None] * k[..., None, :]
    return c * np.eye(3) + s * skew(k) + (1.0 - c) * kk


def skew(v):
    """The cross-product matrix ``[v]x`` with ``[v]x @ w == cross(v, w)``.

    Parameters
    ----------
    v : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape + (3,))
    x, y, w = v[..., 0], v[..., 1], v[..., 2]
    out[..., 0, 1], out[..., 0, 2] = -w, y
    out[..., 1, 0], out[..., 1, 2] = w, -x
    out[..., 2, 0], out[..., 2, 1] = -y, x
    return out


def pose_from_angles(steer_deg, camber_deg, spin_deg):
    """Wheel orientation from the three measured angles.

    The decomposition is ``R = Rz(steer) Rx(-camber) Ry(-alpha)`` with
    ``sin(alpha) = sin(spin) / cos(camber)``, which reproduces the definitions
    ``steer = atan2(-m_x, m_y)``, ``camber = asin(-m_z)``, ``spin = asin(n_z)`` exactly
    (``alpha`` is the paper's angle of the wheel-fixed line in the wheel plane).

    Parameters
    ----------
    steer_deg, camber_deg, spin_deg : array_like, shape (...)
        Steer (positive: wheel turns left), camber (positive: top outboard) and spin
        (positive: the forward line tilts up) [deg]. ``|sin(spin)| <= cos(camber)``.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Columns ``n`` (forward), ``m`` (spin axis, outboard), ``n x m`` (up).
    """
    d = np.radians(np.asarray(steer_deg, dtype=float))
    g = np.radians(np.asarray(camber_deg, dtype=float))
    s = np.radians(np.asarray(spin_deg, dtype=float))
    d, g, s = np.broadcast_arrays(d, g, s)
    cd, sd, cg, sg = np.cos(d), np.sin(d), np.cos(g), np.sin(g)
    sa = np.clip(np.sin(s) / cg, -1.0, 1.0)
    ca = np.sqrt(1.0 - sa * sa)
    R = np.empty(d.shape + (3, 3))
    R[..., 0, 0] = cd * ca - sd * sg * sa
    R[..., 1, 0] = sd * ca + cd * sg * sa
    R[..., 2, 0] = cg * sa
    R[..., 0, 1] = -cg * sd
    R[..., 1, 1] = cg * cd
    R[..., 2, 1] = -sg
    R[..., 0, 2] = -ca * sd * sg - sa * cd
    R[..., 1, 2] = ca * cd * sg - sa * sd
    R[..., 2, 2] = ca * cg
    return R


def angles_from_pose(R):
    """The measured angles of a wheel pose (inverse of :func:`pose_from_angles`).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Wheel poses, columns ``n, m, n x m``.

    Returns
    -------
    steer_deg, camber_deg, spin_deg : ndarray, shape (...)
        ``atan2(-m_x, m_y)``, ``asin(-m_z)``, ``asin(n_z)`` [deg].
    """
    R = np.asarray(R, dtype=float)
    n, m = R[..., :, 0], R[..., :, 1]
    steer = np.degrees(np.arctan2(-m[..., 0], m[..., 1]))
    camber = np.degrees(np.arcsin(np.clip(-m[..., 2], -1.0, 1.0)))
    spin = np.degrees(np.arcsin(np.clip(n[..., 2], -1.0, 1.0)))
    return steer, camber, spin


def up_in_wheel_plane(m):
    """Unit vector in the wheel plane, perpendicular to the spin axis, pointing up.

    The contact-patch centre is the lowest point of the wheel disc: it lies at the
    loaded radius from the wheel centre along minus this vector.

    Parameters
    ----------
    m : array_like, shape (..., 3)
        Spin-axis unit vectors [-], not vertical.

    Returns
    -------
    ndarray, shape (..., 3)
        ``(e_z - m_z m) / sqrt(1 - m_z^2)``.
    """
    m = np.asarray(m, dtype=float)
    mz = m[..., 2:3]
    v = np.array([0.0, 0.0, 1.0]) - mz * m
    return v / np.sqrt(1.0 - mz * mz)


def wheel_centre_from_contact(contact_x_mm, contact_y_mm, loaded_radius_mm, R):
    """Absolute wheel-centre positions from the contact patch, the radius and the pose.

    Parameters
    ----------
    contact_x_mm, contact_y_mm : array_like, shape (...)
        Contact-patch centre in the kingpin frame (its displacement from C0) [mm].
    loaded_radius_mm : array_like, shape (...)
        Distance from the wheel centre to the contact-patch centre [mm].
    R : array_like, shape (..., 3, 3)
        Wheel poses.

    Returns
    -------
    ndarray, shape (..., 3)
        Wheel-centre positions in the kingpin frame [mm].
    """
    R = np.asarray(R, dtype=float)
    up = up_in_wheel_plane(R[..., :, 1])
    cx, cy, r = np.broadcast_arrays(
        np.asarray(contact_x_mm, float), np.asarray(contact_y_mm, float), np.asarray(loaded_radius_mm, float)
    )
    c = np.stack([cx, cy, np.zeros_like(cx)], -1)
    return c + r[..., None] * up


def axis_direction(caster_deg, kpi_deg):
    """Unit steering-axis direction (pointing up) from caster and KPI.

    Parameters
    ----------
    caster_deg : array_like
        Side-view angle from vertical, top rearward [deg].
    kpi_deg : array_like
        Front-view angle from vertical, top inboard (towards -y) [deg].

    Returns
    -------
    ndarray, shape (..., 3)
        ``[-tan(caster), -tan(kpi), 1] / norm``. The paper writes
        ``[-tan(tau), tan(sigma), 1]``, which in a y-outboard frame leans the top
        OUTBOARD; the paper's own contact-point vector ``[-r_tau, r_sigma, 0]`` needs
        y outboard, so the sign of the y component is replaced here.
    """
    t = np.tan(np.radians(np.asarray(caster_deg, dtype=float)))
    k = np.tan(np.radians(np.asarray(kpi_deg, dtype=float)))
    t, k = np.broadcast_arrays(t, k)
    v = np.stack([-t, -k, np.ones_like(t)], -1)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def axis_parameters(direction, point, wheel_centre0):
    """Caster, KPI, scrub, trails and wheel-centre offsets of a steering axis.

    Parameters
    ----------
    direction : array_like, shape (..., 3)
        Axis direction (either sense; it is taken pointing up) [-]. Must not be
        horizontal.
    point : array_like, shape (..., 3)
        Any point of the axis in the kingpin frame [mm].
    wheel_centre0 : array_like, shape (..., 3)
        Straight-ahead wheel centre W0 in the kingpin frame [mm].

    Returns
    -------
    dict of str to ndarray
        The :data:`RESULT_KEYS` [deg, mm], plus ``ground_point_mm`` (G, shape (..., 3))
        and ``wheel_centre_height_point_mm`` (H, shape (..., 3)). Definitions:
        ``scrub = C0_y - G_y``, ``caster_trail = G_x - C0_x``,
        ``normal_trail = caster_trail cos(caster)``,
        ``kingpin_offset_wc_horizontal = W0_y - H_y``,
        ``kingpin_offset_wc = (W0_y - H_y) cos(KPI)``, ``caster_offset_wc = W0_x - H_x``.
    """
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    d = np.where(d[..., 2:3] < 0, -d, d)
    p = np.asarray(point, dtype=float)
    w0 = np.asarray(wheel_centre0, dtype=float)
    caster = np.arctan2(-d[..., 0], d[..., 2])
    kpi = np.arctan2(-d[..., 1], d[..., 2])
    g = p + (-p[..., 2] / d[..., 2])[..., None] * d
    h = p + ((w0[..., 2] - p[..., 2]) / d[..., 2])[..., None] * d
    trail = g[..., 0]
    off_h = w0[..., 1] - h[..., 1]
    return {
        "caster_deg": np.degrees(caster),
        "kpi_deg": np.degrees(kpi),
        "scrub_radius_mm": -g[..., 1],
        "caster_trail_mm": trail,
        "normal_trail_mm": trail * np.cos(caster),
        "kingpin_offset_wc_mm": off_h * np.cos(kpi),
        "kingpin_offset_wc_horizontal_mm": off_h,
        "caster_offset_wc_mm": w0[..., 0] - h[..., 0],
        "ground_point_mm": g,
        "wheel_centre_height_point_mm": h,
    }


def nearest_rotation(S):
    """The rotation matrix nearest (Frobenius) to each 3x3 matrix (polar factor).

    Parameters
    ----------
    S : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    U, _, Vt = np.linalg.svd(np.asarray(S, dtype=float))
    d = np.sign(np.linalg.det(U @ Vt))
    U = U.copy()
    U[..., :, 2] *= d[..., None]
    return U @ Vt


def rotation_angle_deg(R):
    """Rotation angle of each rotation matrix [deg], in [0, 180].

    Uses ``atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2)``, accurate near zero where
    ``acos`` of the trace is not.
    """
    R = np.asarray(R, dtype=float)
    v = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1)
    c = (np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.degrees(np.arctan2(np.linalg.norm(v, axis=-1) / 2.0, c))
