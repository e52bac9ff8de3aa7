"""The moving (virtual) steering axis: the screw fit over a sliding steer window.

A multi-link suspension has no fixed kingpin: its instantaneous steering axis moves as
the wheel steers, which paper B's method assumes away. Fitting the fixed screw axis of
:mod:`chassiskit.kingpin.axis` to the rows inside a window of steer centred on ``c``
gives the finite helical axis of that window, which approximates the instantaneous axis
at ``c`` to second order in the window width (exact for a fixed axis). Every parameter
is then a function of steer, measured in the fixed kingpin frame (relative to the
straight-ahead C0 and W0), so a fixed axis gives flat curves and any slope is axis motion.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError
from .axis import fit_screw_axis
from .geometry import RESULT_KEYS
from .uncertainty import MAX_RESAMPLE_ROWS, WINDOW_FIT_K, axis_estimator, percentile_intervals, run_bootstrap

#: Default full window width [deg].
DEFAULT_WINDOW_DEG = 8.0
#: Fewest rows a window may hold.
MIN_WINDOW_ROWS = 5
#: Most window centres along the sweep.
MAX_CENTRES = 41
#: Rows drawn per replicate at most for the intervals of the off-centre windows.
CURVE_RESAMPLE_ROWS = 300



def window_weights(steer_deg, centre_deg: float):
    """Row weights of one window, with zero first and third moments about its centre.

    ``w_i = 1 + a d_i + b d_i^3`` with ``d_i = steer_i - centre`` and ``a, b`` such that
    ``sum w d = sum w d^3 = 0``. The rotation stage of the fit sees the window's weighted
    mean steer, the location stage (whose leverage grows as ``d^2``) sees
    ``sum w d^3 / sum w d^2``; with both zero the fitted axis is the instantaneous axis at
    the centre to second order even when a window slid across a grid of steps holds its
    rows lopsidedly. A symmetric window gets equal weights. Negative weights (only in a
    very lopsided window) are clipped.

    Parameters
    ----------
    steer_deg : ndarray
        Steer of the window's rows [deg].
    centre_deg : float
        [deg].

    Returns
    -------
    ndarray
        Weights, mean 1.
    """
    d = np.asarray(steer_deg, float) - centre_deg
    scale = max(float(np.max(np.abs(d))), 1e-12)
    u = d / scale
    m, uk = [float(u.size)], np.ones_like(u)
    for _ in range(6):
        uk = uk * u
        m.append(float(np.sum(uk)))
    A = np.array([[m[2], m[4]], [m[4], m[6]]])
    try:
        a, b = np.linalg.solve(A, -np.array([m[1], m[3]]))
    except np.linalg.LinAlgError:
        a, b = 0.0, 0.0
    w = np.clip(1.0 + a * u + b * u**3, 0.0, None)
    return w * (w.size / w.sum())


def window_centres(steer_deg, window_deg: float = DEFAULT_WINDOW_DEG, max_centres: int = MAX_CENTRES):
    """Window centres spanning the sweep, always including straight-ahead.

    Parameters
    ----------
    steer_deg : array_like
        [deg].
    window_deg : float
        Full window width [deg].
    max_centres : int
        Most centres.

    Returns
    -------
    ndarray
        Sorted centres [deg] in ``[min + w/2, max - w/2]``.

    Raises
    ------
    InputError
        The window is too wide to sit at straight-ahead inside the sweep.
    """
    s = np.asarray(steer_deg, float)
    hw = window_deg / 2.0
    lo, hi = float(s.min()) + hw, float(s.max()) - hw
    if not (lo <= 0.0 <= hi):
        raise InputError(
            f"a {window_deg:g} deg window does not fit around straight-ahead in a sweep from "
            f"{s.min():g} to {s.max():g} deg; use a smaller --window-deg"
        )
    inside = np.unique(np.round(s[(s >= lo) & (s <= hi)], 6))
    num = int(min(max_centres, max(inside.size, 3)))
    c = np.linspace(lo, hi, num)
    c[np.argmin(np.abs(c))] = 0.0
    return np.unique(c)


@dataclasses.dataclass(frozen=True)
class StraightAheadWindow:
    """The virtual-axis fit of the window centred on steer 0.

    Attributes
    ----------
    parameters : dict of str to float
        :data:`~chassiskit.kingpin.geometry.RESULT_KEYS` [deg, mm].
    ci95 : dict of str to (float, float) or None
        95 % bootstrap intervals [deg, mm]; None without a bootstrap.
    residual_rms_mm : float
        Wheel-centre position residual RMS of the window's fit [mm].
    residual_rot_rms_deg : float
        Rotation residual RMS of the window's fit [deg].
    pitch_mm_per_deg : float
        Screw pitch: translation along the axis per degree of rotation about it [mm/deg].
    n_rows : int
        Rows in the window.
    """

    parameters: dict
    ci95: dict | None
    residual_rms_mm: float
    residual_rot_rms_deg: float
    pitch_mm_per_deg: float
    n_rows: int


@dataclasses.dataclass(frozen=True)
class VirtualAxisResult:
    """The instantaneous steering axis versus steer (:func:`virtual_axis`).

    Attributes
    ----------
    vs_steer : list of dict
        Per window: ``steer_deg`` (centre) [deg], ``n_rows``, the :data:`RESULT_KEYS` [deg, mm],
        ``residual_rms_mm`` [mm], ``pitch_mm_per_deg`` [mm/deg] and, with a bootstrap, ``ci95``.
    straight_ahead : StraightAheadWindow
        The window at steer 0.
    axis_motion : dict
        How far the axis moves over the sweep: ``range`` (max - min of every parameter) [deg, mm],
        ``max_direction_change_deg`` (largest angle between a window's axis and the straight-ahead
        one) [deg], ``ground_point_travel_mm`` and ``wheel_centre_height_point_travel_mm`` (largest
        distance of G and H from their straight-ahead positions) [mm], ``fixed_axis_residual_rms_mm``
        (one fixed axis fitted to all rows; large when the axis moves) [mm], ``window_deg`` [deg].
    """

    vs_steer: list
    straight_ahead: StraightAheadWindow
    axis_motion: dict


def virtual_axis(test, window_deg: float = DEFAULT_WINDOW_DEG, *, centres_deg=None, n_boot: int = 0, seed=0,
                 n_boot_curve: int | None = None):
    """The instantaneous steering axis versus steer.

    Parameters
    ----------
    test : SteerTest
        Data in the left-wheel frame.
    window_deg : float
        Full width of the steer window of each fit [deg].
    centres_deg : array_like, optional
        Window centres [deg]; :func:`window_centres` by default.
    n_boot : int
        Bootstrap replicates for the straight-ahead window's intervals (0: none).
    seed : int, optional
        Bootstrap seed.
    n_boot_curve : int, optional
        Replicates for the interval of every other window; ``max(100, n_boot // 4)`` by
        default when ``n_boot`` > 0 (drawing at most :data:`CURVE_RESAMPLE_ROWS` rows,
        m-out-of-n, to keep long files fast).

    Returns
    -------
    VirtualAxisResult
        ``vs_steer`` (every window), ``straight_ahead`` (the window at steer 0) and ``axis_motion``.

    Raises
    ------
    InputError
        The window does not fit or holds too few rows.
    """
    if not (np.isfinite(window_deg) and window_deg > 0):
        raise InputError(f"must be > 0 deg, got {window_deg!r}", where="window_deg")
    s = test.steer_deg
    centres = window_centres(s, window_deg) if centres_deg is None else np.asarray(centres_deg, float)
    R = test.poses()
    wc = test.wheel_centre_displacement()
    w0r = test.straight_ahead_centre_per_row()
    # every window is measured from the one straight-ahead ground plane (W0 from the rows
    # near steer 0); a window's bootstrap resamples its rows and the ground rows together
    ground = test.ground_rows()
    w0 = test.straight_ahead_centre()
    near = ground.weights > 0
    hw = window_deg / 2.0
    nbc = (max(100, n_boot // 4) if n_boot else 0) if n_boot_curve is None else n_boot_curve
    rows, dirs, gs, hs = [], [], [], []
    sa = None
    for j, c in enumerate(centres):
        sel = np.flatnonzero(np.abs(s - c) <= hw + 1e-9)
        if sel.size < MIN_WINDOW_ROWS:
            raise InputError(
                f"the {window_deg:g} deg window at steer {c:g} deg holds {sel.size} row(s), fewer than "
                f"{MIN_WINDOW_ROWS}; use a wider --window-deg",
                where=test.where(column="steer_deg"),
            )
        w = window_weights(s[sel], c)
        f = fit_screw_axis(R[sel], wc[sel], w0, w)
        est = {k: float(f.parameters[k]) for k in RESULT_KEYS}
        if not all(np.isfinite(v) for v in est.values()):
            raise InputError(f"the window at steer {c:g} deg does not determine an axis; use a wider --window-deg",
                             where=test.where(column="steer_deg"))
        row = {"steer_deg": float(c), "n_rows": int(sel.size), **est,
               "residual_rms_mm": float(f.residual_rms_mm), "pitch_mm_per_deg": float(f.pitch_mm_per_deg)}
        nb, mr = (n_boot, MAX_RESAMPLE_ROWS) if c == 0.0 else (nbc, CURVE_RESAMPLE_ROWS)
        ci = None
        if nb:
            u = np.flatnonzero(near | np.isin(np.arange(s.size), sel))
            fw = np.zeros(s.size)
            fw[sel] = w
            g_u = dataclasses.replace(ground, weights=ground.weights[u])
            est_u = axis_estimator(R[u], wc[u], w0r[u], fw[u], g_u)
            reps, scale = run_bootstrap(est_u, u.size, nb, max_rows=mr, seed=None if seed is None else [int(seed), j])
            n_eff = float(w.sum() ** 2 / (w**2).sum())
            ci = percentile_intervals(est, reps, scale, n_eff, WINDOW_FIT_K)
            row["ci95"] = {k: list(v) for k, v in ci.items()}
        rows.append(row)
        dirs.append(f.direction)
        gs.append(f.parameters["ground_point_mm"])
        hs.append(f.parameters["wheel_centre_height_point_mm"])
        if c == 0.0:
            j0 = j
            sa = StraightAheadWindow(parameters=est, ci95=ci, residual_rms_mm=float(f.residual_rms_mm),
                                     residual_rot_rms_deg=float(f.residual_rot_rms_deg),
                                     pitch_mm_per_deg=float(f.pitch_mm_per_deg), n_rows=int(sel.size))
    if sa is None:
        raise InputError("the window centres must include straight-ahead (0 deg)", where="centres_deg")
    dirs, gs, hs = np.array(dirs), np.array(gs), np.array(hs)
    angle = np.degrees(np.arctan2(np.linalg.norm(np.cross(dirs, dirs[j0]), axis=-1), dirs @ dirs[j0]))
    whole = fit_screw_axis(R, wc, w0)
    motion = {
        "range": {k: float(max(r[k] for r in rows) - min(r[k] for r in rows)) for k in RESULT_KEYS},
        "max_direction_change_deg": float(angle.max()),
        "ground_point_travel_mm": float(np.linalg.norm(gs - gs[j0], axis=-1).max()),
        "wheel_centre_height_point_travel_mm": float(np.linalg.norm(hs - hs[j0], axis=-1).max()),
        "fixed_axis_residual_rms_mm": float(whole.residual_rms_mm),
        "window_deg": float(window_deg),
    }
    return VirtualAxisResult(rows, sa, motion)
