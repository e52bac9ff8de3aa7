"""Orchestration: mirror, check, choose the method by name, split up and down sweeps."""

from __future__ import annotations

import numpy as np

from ..errors import FitError, InputError
from .axis import fit_screw_axis
from .data import MIN_SIDE_DEG, SteerTest, unit_warnings, validate
from .geometry import RESULT_KEYS
from .ground import ground_height_fit
from .paper import paper_method
from .paper_intervals import radius0_variance, slope_intervals
from .results import KingpinResult
from .uncertainty import DEFAULT_BOOTSTRAP, MAX_BOOTSTRAP, MAX_RESAMPLE_ROWS, SCREW_FIT_K, axis_estimator, percentile_intervals, run_bootstrap
from .virtual import DEFAULT_WINDOW_DEG, virtual_axis

#: The methods :func:`solve` knows.
METHODS = ("axis", "symmetric_difference", "virtual")
#: Contact columns disagreeing with the wheel-centre columns by more than this warn [mm].
CONSISTENCY_WARN_MM = 2.0
#: A fixed-axis residual above this warns that the axis may move [mm] ...
RESIDUAL_WARN_MM = 1.0
#: ... and so does one above this floor that is smooth in steer (lag-1 correlation).
RESIDUAL_FLOOR_MM = 0.02
AUTOCORR_WARN = 0.5
#: A fixed-axis residual above this that is not smooth in steer (lag-1 correlation below
#: AUTOCORR_WARN) is not a steering test: the data are refused unless ``force`` [mm]. A moving
#: axis leaves a smooth residual (7.7 mm, correlation 0.88, at 0.3 deg/deg over +-35 deg);
#: rig noise a small one (0.9 mm at 0.5 mm and 0.05 deg); pure noise 16 mm at correlation -0.2.
RIGID_TOLERANCE_MM = 5.0


def solve(
    test: SteerTest,
    method: str = "axis",
    side: str = "left",
    *,
    n_boot: int = DEFAULT_BOOTSTRAP,
    seed=0,
    window_deg: float = DEFAULT_WINDOW_DEG,
    detect_sweeps: bool = True,
    force: bool = False,
) -> KingpinResult:
    """Steering-axis parameters of a steering test.

    Parameters
    ----------
    test : SteerTest
        Canonical data as the rig reports them (a right wheel in the vehicle frame).
    method : {"axis", "symmetric_difference", "virtual"}
        ``axis``: the exact fixed screw-axis fit (default). ``symmetric_difference``: paper B's
        method, the differences of left/right pairs of steer, with corrected signs. ``virtual``: the moving axis over a
        sliding steer window.
    side : {"left", "right"}
        The wheel; a right wheel's data are mirrored first so the results have the same
        signs on both sides.
    n_boot : int
        Bootstrap replicates for the 95 % intervals of ``axis`` and ``virtual`` (0: no
        intervals); ``symmetric_difference`` computes residual-based intervals whenever this is > 0.
    seed : int, optional
        Bootstrap seed (results are reproducible for a given seed).
    window_deg : float
        Virtual method: full window width [deg].
    detect_sweeps : bool
        Detect up and down sweeps and solve each as well.
    force : bool
        Solve data that do not fit one rigid rotation (see :func:`check_rigid`) anyway, with a warning.

    Returns
    -------
    KingpinResult

    Raises
    ------
    InputError
        Unknown method or side, or data the method cannot use (see
        :func:`data.validate`).
    FitError
        The data are not one rigid rotation of the wheel within :data:`RIGID_TOLERANCE_MM`
        (not a steering test), unless ``force``.
    """
    if method == "paper":
        raise InputError("'paper' is now called 'symmetric_difference' (paper B's method)", where="method")
    if method not in METHODS:
        raise InputError(f"unknown method {method!r}; use one of {', '.join(METHODS)}", where="method")
    if side not in ("left", "right"):
        raise InputError(f"unknown side {side!r}; use 'left' or 'right'", where="side")
    if int(n_boot) < 0:
        raise InputError(f"must be >= 0, got {n_boot!r}", where="n_boot")
    if int(n_boot) > MAX_BOOTSTRAP:
        raise InputError(f"at most {MAX_BOOTSTRAP} replicates (95 % percentiles settle within a few thousand; "
                         f"{int(n_boot):.3g} would take {int(n_boot) * MAX_RESAMPLE_ROWS * 8 / 2**30:.3g} GiB of indices)",
                         where="n_boot")
    data = test.mirrored() if side == "right" else test
    validate(data)
    not_rigid = check_rigid(data)
    if not_rigid and not force:
        raise FitError(f"{data.source}: {not_rigid}; --force gives the numbers anyway")
    result = _SOLVERS[method](data, int(n_boot), seed, window_deg)
    if not_rigid:
        result.warnings.append(f"{not_rigid}; solved anyway (force)")
    result.warnings.extend(unit_warnings(data))
    result.side = side
    missing = [k for k, v in result.ci95.items() if not np.all(np.isfinite(v))]
    if missing:
        result.warnings.append(
            f"no 95 % interval for {', '.join(missing)}: most bootstrap resamples of these {data.n_rows} rows "
            "hold too few distinct steer steps (near straight-ahead, for the ground height)"
        )
    result.diagnostics.update(ground_diagnostics(data))
    spread = result.diagnostics["contact_consistency_rms_mm"]
    if spread > CONSISTENCY_WARN_MM:
        result.warnings.append(
            f"the contact-patch columns place the straight-ahead wheel centre {spread:.1f} mm RMS apart "
            "horizontally from row to row: check the signs and units of contact_*, wc_* and loaded_radius_mm"
        )
    if detect_sweeps:
        parts = split_sweeps(data.steer_deg)
        if parts is not None:
            result.sweeps = _solve_sweeps(data, parts, method, int(n_boot), seed, window_deg, result.warnings)
    return result


def ground_diagnostics(data) -> dict:
    """How the contact columns agree with the wheel pose, and where the pad was.

    Parameters
    ----------
    data : SteerTest
        Left-wheel frame.

    Returns
    -------
    dict
        ``contact_consistency_rms_mm``: horizontal RMS scatter of the per-row
        straight-ahead wheel centres (0 on consistent columns on any rig; a wrong sign
        or unit of ``contact_*`` shows here) [mm]; ``straight_ahead_ground``: the
        ground polynomial's ``w0_z_mm``, ``w0_z_sd_mm``, ``fit_residual_rms_mm``, its
        ``rows`` and ``degree``, and the range of the pad height the columns imply,
        ``pad_height_min_mm`` / ``pad_height_max_mm`` (0 for a fixed pad; the wheel
        centre's rise for a constant-load pad) [mm].
    """
    w0r = data.straight_ahead_centre_per_row()
    g = data.ground_rows()
    fit = ground_height_fit(data.steer_deg, w0r, g)
    spread = float(np.sqrt(np.mean(np.sum((w0r[:, :2] - w0r[:, :2].mean(0)) ** 2, -1))))
    pad = fit.pop("pad_height_mm")
    fit.update(rows=int(g.weights.sum()), degree=g.degree, window_deg=g.window_deg,
               pad_height_min_mm=float(pad.min()), pad_height_max_mm=float(pad.max()))
    return {"contact_consistency_rms_mm": spread, "straight_ahead_ground": fit}


def _axis(data, n_boot, seed, window_deg):
    R = data.poses()
    wc = data.wheel_centre_displacement()
    w0r = data.straight_ahead_centre_per_row()
    ground = data.ground_rows()
    f = fit_screw_axis(R, wc, data.straight_ahead_centre())
    est = {k: float(f.parameters[k]) for k in RESULT_KEYS}
    _check_finite(est, data)
    ci = {}
    if n_boot:
        reps, scale = run_bootstrap(axis_estimator(R, wc, w0r, ground=ground), data.n_rows, n_boot, seed)
        ci = percentile_intervals(est, reps, scale, data.n_rows, SCREW_FIT_K)
    res = KingpinResult(
        method="axis", side="left", parameters=est, ci95=ci, residual_rms_mm=float(f.residual_rms_mm),
        n_rows=data.n_rows, source=data.source,
        diagnostics={
            "residual_rot_rms_deg": float(f.residual_rot_rms_deg),
            "pitch_mm_per_deg": float(f.pitch_mm_per_deg),
            "axis_direction": f.direction.tolist(),
            "ground_point_mm": f.parameters["ground_point_mm"].tolist(),
            "wheel_centre_height_point_mm": f.parameters["wheel_centre_height_point_mm"].tolist(),
            "wheel_centre0_mm": f.wheel_centre0_mm.tolist(),
            "n_boot": n_boot,
        },
        row_steer_deg=data.steer_deg, row_residual_mm=np.linalg.norm(f.residual_mm, axis=-1),
    )
    rho = residual_autocorrelation(data.steer_deg, f.residual_mm)
    res.diagnostics["residual_autocorrelation"] = rho
    if f.residual_rms_mm > RESIDUAL_WARN_MM or (f.residual_rms_mm > RESIDUAL_FLOOR_MM and rho > AUTOCORR_WARN):
        smooth = "smooth in steer" if rho > AUTOCORR_WARN else "not smooth in steer"
        why = ("the axis moves with steer (try --method virtual) or the columns are inconsistent" if rho > AUTOCORR_WARN
               else "noise above the rig's usual level, or inconsistent columns")
        res.warnings.append(f"one fixed axis leaves {f.residual_rms_mm:.3g} mm RMS, {smooth} (lag-1 correlation {rho:.2f}): {why}")
    return res


def check_rigid(data) -> str:
    """Why ``data`` are not a steering test, or ``""``: one fixed screw axis leaves more than
    :data:`RIGID_TOLERANCE_MM` RMS of the wheel-centre motion, and not smoothly in steer
    (a moving axis is smooth; noise, or columns that are not a wheel's pose, are not)."""
    f = fit_screw_axis(data.poses(), data.wheel_centre_displacement(), data.straight_ahead_centre())
    rms = float(f.residual_rms_mm)
    if not (rms > RIGID_TOLERANCE_MM):
        return "" if np.isfinite(rms) else "the wheel poses do not determine a rotation"
    rho = residual_autocorrelation(data.steer_deg, f.residual_mm)
    if rho >= AUTOCORR_WARN:
        return ""
    return (f"not one rigid rotation of the wheel: a fixed screw axis leaves {rms:.3g} mm RMS of the wheel-centre "
            f"motion (tolerance {RIGID_TOLERANCE_MM:g} mm), not smooth in steer (lag-1 correlation {rho:.2f}), "
            f"{float(f.residual_rot_rms_deg):.3g} deg RMS of its rotation: noise or columns that are not a steering test")


def residual_autocorrelation(steer_deg, residual_mm) -> float:
    """Lag-1 correlation of the wheel-centre residual vectors taken in steer order.

    About 0 for measurement noise, near 1 when the residual is a smooth function of steer
    (a moving axis, a mis-mapped column).

    Parameters
    ----------
    steer_deg : ndarray, shape (n,)
    residual_mm : ndarray, shape (n, 3)

    Returns
    -------
    float
    """
    r = np.asarray(residual_mm, float)[np.argsort(steer_deg, kind="stable")]
    den = float(np.sum(r * r))
    if r.shape[0] < 3 or den == 0.0:
        return 0.0
    return float(np.sum(r[1:] * r[:-1]) / den)


def _check_finite(est, data):
    if not all(np.isfinite(v) for v in est.values()):
        raise InputError("the rows do not determine a steering axis (too few distinct steer steps)",
                         where=data.where(column="steer_deg"))


def _symmetric_difference(data, n_boot, seed, window_deg):
    pm = paper_method(data)
    agg, per_pair, pairs, rms = pm.parameters, pm.per_pair, pm.pairs, pm.residual_rms_mm
    # residual-based (the aggregate is a linear regression; a row bootstrap of ~15 pairs
    # under-covered at 0.89-0.93 in the Monte Carlo test): intervals whenever n_boot > 0
    ci = slope_intervals(pairs, extra_var=radius0_variance(data)) if (n_boot and pairs.n_pairs >= 3) else {}
    res = KingpinResult(
        method="symmetric_difference", side="left", parameters=agg, ci95=ci, residual_rms_mm=rms, n_rows=data.n_rows,
        source=data.source,
        diagnostics={"n_pairs": pairs.n_pairs, "interval": "residual-based, t, plus the straight-ahead radius",
                     "static_camber_deg": pairs.static_camber_deg},
        per_pair=per_pair,
    )
    if pairs.n_pairs < 3:
        res.warnings.append(f"only {pairs.n_pairs} left/right pair(s): no interval")
    return res


def _virtual(data, n_boot, seed, window_deg):
    va = virtual_axis(data, window_deg, n_boot=n_boot, seed=seed)
    sa = va.straight_ahead
    return KingpinResult(
        method="virtual", side="left", parameters=sa.parameters, ci95=sa.ci95 or {},
        residual_rms_mm=sa.residual_rms_mm, n_rows=data.n_rows, source=data.source,
        diagnostics={"residual_rot_rms_deg": sa.residual_rot_rms_deg, "pitch_mm_per_deg": sa.pitch_mm_per_deg,
                     "straight_ahead_window_rows": sa.n_rows, "window_deg": float(window_deg), "n_boot": n_boot},
        vs_steer=va.vs_steer, axis_motion=va.axis_motion,
    )


_SOLVERS = {"axis": _axis, "symmetric_difference": _symmetric_difference, "virtual": _virtual}


def turning_points(steer_deg, threshold_deg: float | None = None):
    """Indices where the steer sweep reverses, noise-robust, including both ends.

    A reversal counts once steer has come back from its running extreme by more than
    ``threshold_deg`` (by default the larger of 0.5 deg and 2 % of the range), so noise
    on a slow sweep does not split it. Long files are scanned on every k-th row and each
    reversal then placed at the extreme of its neighbourhood.

    Parameters
    ----------
    steer_deg : array_like, shape (n,)
        Steer in test (file) order [deg].
    threshold_deg : float, optional

    Returns
    -------
    list of int
    """
    s = np.asarray(steer_deg, float)
    n = s.size
    thr = max(0.5, 0.02 * float(np.ptp(s))) if threshold_deg is None else float(threshold_deg)
    k = max(1, n // 2000)
    coarse = _zigzag(s[::k].tolist(), thr)
    tp = [0]
    for j, is_max in coarse:
        a, b = max(0, (j - 1) * k), min(n, (j + 1) * k + 1)
        seg = s[a:b]
        tp.append(a + int(np.argmax(seg) if is_max else np.argmin(seg)))
    if tp[-1] != n - 1:
        tp.append(n - 1)
    return tp


def _zigzag(s, thr):
    """Reversals of a sequence as (index, is_maximum), by the running-extreme rule."""
    out = []
    dirn, hi_i, lo_i, ext = 0, 0, 0, 0
    for i in range(1, len(s)):
        v = s[i]
        if dirn == 0:
            if v > s[hi_i]:
                hi_i = i
            if v < s[lo_i]:
                lo_i = i
            if s[hi_i] - s[lo_i] > thr:
                dirn = 1 if hi_i > lo_i else -1
                ext = hi_i if dirn == 1 else lo_i
        elif dirn == 1:
            if v >= s[ext]:
                ext = i
            elif s[ext] - v > thr:
                out.append((ext, True))
                dirn, ext = -1, i
        else:
            if v <= s[ext]:
                ext = i
            elif v - s[ext] > thr:
                out.append((ext, False))
                dirn, ext = 1, i
    return out


def split_sweeps(steer_deg, max_runs: int = 8):
    """Rows of the up (steer increasing) and down sweeps, if the file holds both.

    Parameters
    ----------
    steer_deg : array_like, shape (n,)
        Steer in file order [deg].
    max_runs : int
        More monotone runs than this means the rows are not in test order (no split).

    Returns
    -------
    dict with ``"up"`` and ``"down"`` row-index arrays, or None
        None when there is one sweep, the rows are unordered, or either direction does
        not reach both sides of straight-ahead. A turning-point row belongs to the run
        that ends there.
    """
    s = np.asarray(steer_deg, float)
    tp = turning_points(s)
    if len(tp) < 3 or len(tp) - 1 > max_runs:
        return None
    parts = {"up": [], "down": []}
    for i, (a, b) in enumerate(zip(tp[:-1], tp[1:])):
        # a row belongs to the run that arrives at it (the turning row ends its run)
        parts["up" if s[b] > s[a] else "down"].extend(range(a if i == 0 else a + 1, b + 1))
    out = {}
    for k, v in parts.items():
        idx = np.unique(np.asarray(v, int))
        if idx.size < 5 or s[idx].min() > -MIN_SIDE_DEG or s[idx].max() < MIN_SIDE_DEG:
            return None
        out[k] = idx
    return out


def _solve_sweeps(data, parts, method, n_boot, seed, window_deg, warnings):
    out = {}
    for k, idx in parts.items():
        try:
            r = _SOLVERS[method](data.subset(idx), n_boot, seed, window_deg)
        except InputError as exc:  # a sweep alone may be too short for the method: say so, keep the rest
            warnings.append(f"the {k} sweep alone could not be solved: {exc.detail}")
            return None
        out[k] = {**r.parameters, "residual_rms_mm": r.residual_rms_mm, "n_rows": r.n_rows,
                  "ci95": {kk: list(v) for kk, v in r.ci95.items()}}
    out["down_minus_up"] = {k: out["down"][k] - out["up"][k] for k in RESULT_KEYS}
    return out
