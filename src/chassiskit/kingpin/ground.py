"""The straight-ahead ground plane: where the wheel centre W0 sits above C0, whatever the pad does.

The parameters are defined in the ground plane of the straight-ahead (design) position
(ISO 8855 / SAE J670): the plane through the straight-ahead contact-patch centre C0,
z = 0. A rig that keeps its pad fixed keeps the contact patch on that plane and lets the
loaded radius follow the wheel centre; a rig that holds a constant vertical load moves
its pad with the wheel instead (loaded radius constant, contact height following the
wheel centre); real rigs do anything in between. Each row's columns place the wheel
centre at ``C_i + R_i up_i`` above that row's pad, so the per-row estimate of W0,
``e_i = C_i + R_i up_i - wc_i`` (:meth:`SteerTest.straight_ahead_centre_per_row`), is

* exact horizontally on every rig (the contact patch is the disc's lowest point
  whatever the pad height), so ``W0_x, W0_y`` is the mean over all rows, and
* ``W0_z - h_i`` vertically, with ``h_i`` the pad height of row i above the
  straight-ahead ground (``h = 0`` at steer 0 by definition, unknown elsewhere).

``W0_z`` therefore comes from the straight-ahead row: a least-squares polynomial of
degree :data:`GROUND_DEGREE` in steer through the rows within :data:`GROUND_WINDOW_DEG`
of straight-ahead, evaluated at steer 0 (exact for a fixed pad, whose ``e_z`` is
constant, and for any pad drift polynomial in steer up to that degree; for a
constant-load pad the interpolation error is below 0.003 mm on geometries with caster
0-10 deg, KPI 5-18 deg and sweeps to +-35 deg). Steer 0 need not be a row.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Rows within this steer of straight-ahead set the ground height [deg] ...
GROUND_WINDOW_DEG = 15.0
#: ... through a polynomial in steer of this degree.
GROUND_DEGREE = 3


@dataclass(frozen=True)
class GroundRows:
    """Which rows set the straight-ahead ground height, and the polynomial's degree.

    Attributes
    ----------
    weights : ndarray, shape (n,)
        1 for a row inside the ground window, 0 outside [-].
    degree : int
        Degree of the polynomial in steer [-].
    window_deg : float
        Half width of the window actually used (widened on sparse sweeps) [deg].
    """

    weights: np.ndarray
    degree: int
    window_deg: float


def ground_rows(steer_deg, window_deg: float = GROUND_WINDOW_DEG, degree: int = GROUND_DEGREE) -> GroundRows:
    """The rows (and polynomial degree) that set the straight-ahead ground height.

    The window is widened until it holds ``degree + 3`` distinct steer values (or all of
    them), and the degree lowered to ``distinct - 1`` on a sweep with fewer values.

    Parameters
    ----------
    steer_deg : array_like, shape (n,)
        Steer of every row, left-wheel frame [deg].
    window_deg : float
        Half width of the window about straight-ahead [deg].
    degree : int
        Largest polynomial degree [-].

    Returns
    -------
    GroundRows
    """
    s = np.asarray(steer_deg, float).reshape(-1)
    distinct = np.unique(np.round(s, 9))
    need = min(distinct.size, degree + 3)
    reach = np.sort(np.abs(distinct))[need - 1]
    win = max(float(window_deg), float(reach) + 1e-9)
    inside = np.abs(s) <= win
    deg = int(min(degree, np.unique(np.round(s[inside], 9)).size - 1))
    return GroundRows(weights=inside.astype(float), degree=deg, window_deg=win)


def _design(steer_deg, degree):
    u = np.asarray(steer_deg, float) / GROUND_WINDOW_DEG
    cols = [np.ones_like(u)]
    for _ in range(degree):
        cols.append(cols[-1] * u)
    return np.stack(cols, -1)


def straight_ahead_centre(steer_deg, w0_rows_mm, ground: GroundRows | None = None):
    """The straight-ahead wheel centre W0 of one data set.

    Parameters
    ----------
    steer_deg : array_like, shape (n,)
        Steer of the rows [deg].
    w0_rows_mm : array_like, shape (n, 3)
        Per-row estimates ``C_i + R_i up_i - wc_i`` [mm].
    ground : GroundRows, optional
        :func:`ground_rows` of ``steer_deg`` by default.

    Returns
    -------
    ndarray, shape (3,)
        ``W0`` [mm]: x and y the mean over all rows, z the ground polynomial at steer 0.
    """
    g = ground_rows(steer_deg) if ground is None else ground
    return centre_from_rows(steer_deg, w0_rows_mm, g.weights, g.degree)


def centre_from_rows(steer_deg, w0_rows_mm, ground_weights, degree: int, weights=None):
    """:func:`straight_ahead_centre`, vectorised over resamples (the bootstrap's form).

    Parameters
    ----------
    steer_deg : array_like, shape (..., n)
        [deg].
    w0_rows_mm : array_like, shape (..., n, 3)
        [mm].
    ground_weights : array_like, shape (..., n)
        :attr:`GroundRows.weights` of the same rows [-].
    degree : int
        :attr:`GroundRows.degree`.
    weights : array_like, shape (..., n), optional
        Row weights (bootstrap counts, window weights) [-].

    Returns
    -------
    ndarray, shape (..., 3)
        [mm]; NaN where a resample does not determine the polynomial.
    """
    s = np.asarray(steer_deg, float)
    w0r = np.asarray(w0_rows_mm, float)
    w = np.ones(s.shape) if weights is None else np.broadcast_to(np.asarray(weights, float), s.shape)
    xy = np.einsum("...n,...nk->...k", w, w0r[..., :2]) / w.sum(-1)[..., None]
    wg = w * np.broadcast_to(np.asarray(ground_weights, float), s.shape)
    V = _design(s, degree)
    A = np.einsum("...n,...ni,...nj->...ij", wg, V, V)
    b = np.einsum("...n,...ni,...n->...i", wg, V, w0r[..., 2])
    # a resample holding too few distinct steps near straight-ahead: NaN, not a warning
    scale = np.maximum(np.prod(np.diagonal(A, axis1=-2, axis2=-1), -1), 1e-300)
    ok = np.abs(np.linalg.det(A)) > 1e-10 * scale
    A = np.where(ok[..., None, None], A, np.eye(degree + 1))
    z = np.where(ok, np.linalg.solve(A, b[..., None])[..., 0, 0], np.nan)
    return np.concatenate([xy, z[..., None]], -1)


def ground_height_fit(steer_deg, w0_rows_mm, ground: GroundRows):
    """``W0_z``, its standard error and the pad height of every row (one data set).

    Parameters
    ----------
    steer_deg : array_like, shape (n,)
        [deg].
    w0_rows_mm : array_like, shape (n, 3)
        Per-row estimates of W0 [mm].
    ground : GroundRows

    Returns
    -------
    dict
        ``w0_z_mm`` (W0_z [mm]), ``w0_z_sd_mm`` (residual-based standard error of the
        polynomial at steer 0 [mm]; NaN without residual degrees of freedom),
        ``fit_residual_rms_mm`` (of the polynomial through the window [mm]) and
        ``pad_height_mm`` (``W0_z - e_z`` per row: the pad height above the
        straight-ahead ground the columns imply [mm]).
    """
    s = np.asarray(steer_deg, float)
    ez = np.asarray(w0_rows_mm, float)[:, 2]
    sel = ground.weights > 0
    V = _design(s[sel], ground.degree)
    coef, *_ = np.linalg.lstsq(V, ez[sel], rcond=None)
    res = ez[sel] - V @ coef
    dof = int(sel.sum()) - (ground.degree + 1)
    cov0 = float(np.linalg.inv(V.T @ V)[0, 0])
    sd = float(np.sqrt(np.sum(res**2) / dof * cov0)) if dof > 0 else float("nan")
    return {
        "w0_z_mm": float(coef[0]),
        "w0_z_sd_mm": sd,
        "fit_residual_rms_mm": float(np.sqrt(np.mean(res**2))),
        "pad_height_mm": float(coef[0]) - ez,
    }


def value_at_straight_ahead(steer_deg, values, ground: GroundRows | None = None) -> float:
    """Any column at steer 0, by the ground polynomial through the rows near straight-ahead.

    Parameters
    ----------
    steer_deg : array_like, shape (n,)
        [deg].
    values : array_like, shape (n,)
        The column (for example ``camber_deg``) [any unit].
    ground : GroundRows, optional
        :func:`ground_rows` of ``steer_deg`` by default.

    Returns
    -------
    float
        [unit of ``values``].
    """
    s = np.asarray(steer_deg, float)
    g = ground_rows(s) if ground is None else ground
    sel = g.weights > 0
    coef, *_ = np.linalg.lstsq(_design(s[sel], g.degree), np.asarray(values, float)[sel], rcond=None)
    return float(coef[0])
