"""Confidence intervals by bootstrap over rows (or over row pairs for the paper method).

Each replicate refits on rows drawn with replacement; the estimators are vectorised, so
a whole batch of replicates is one call. Above :data:`MAX_RESAMPLE_ROWS` rows the
replicates draw ``m`` rows out of ``n`` and their spread is scaled by ``sqrt(m / n)``
(the m-out-of-n bootstrap, valid for these smooth root-n estimators), which keeps the
cost fixed for 10^5-row files.

The intervals are percentile intervals widened by ``sqrt(n / (n - k))``: the row
bootstrap, like the HC0 sandwich it approximates, under-states the spread of a
least-squares fit by about that factor in short sweeps. Every replicate re-estimates
the straight-ahead ground height from its own rows (:mod:`.ground`), so that
uncertainty is in the intervals. ``k`` was calibrated by Monte Carlo
(``tests/kingpin/coverage_study.py``: random geometries, noise 0.01-0.02 deg and
0.05-0.2 mm, fixed-pad, constant-load and drifting-pad rigs, 200 sweeps each): for the
screw fit :data:`SCREW_FIT_K` = 5 (mean coverage 0.944 with 21 rows, 0.956 with 11,
0.947 with 41; k = 4 gave 0.936 with 21 rows, k = 6 0.970 with 11), for the virtual
method's weighted windows :data:`WINDOW_FIT_K` = 3 on the effective row count (0.968
with 9-row windows, 0.944 with 17). The paper method's aggregate is a linear regression
and gets residual-based Student-t intervals instead (:func:`paper_intervals.slope_intervals`),
widened by the straight-ahead radius' uncertainty (:func:`paper_intervals.radius0_variance`).
``tests/kingpin/test_kingpin_uncertainty.py`` and ``test_kingpin_coverage.py`` check the
coverage of all three methods.

The intervals cover sampling noise only: not a bias of the method (the paper method's
small-angle error, or a moving axis fitted as fixed), nor a rig calibration error.
"""

from __future__ import annotations

import numpy as np

from .geometry import RESULT_KEYS

#: Default number of bootstrap replicates.
DEFAULT_BOOTSTRAP = 400
#: Most replicates a solve accepts: their row indices take MAX_RESAMPLE_ROWS x 8 bytes each (400 MB here).
MAX_BOOTSTRAP = 100_000
#: Rows drawn per replicate at most (m-out-of-n above this).
MAX_RESAMPLE_ROWS = 500
#: Intervals need at least this fraction of finite replicates.
MIN_FINITE_FRACTION = 0.5
#: Replicates x rows evaluated per batch (memory bound).
BATCH_ROWS = 200_000


def bootstrap_indices(n: int, n_boot: int, rng, max_rows: int = MAX_RESAMPLE_ROWS):
    """Row indices of ``n_boot`` resamples.

    Parameters
    ----------
    n : int
        Number of rows (units) in the data.
    n_boot : int
        Number of replicates.
    rng : numpy.random.Generator
    max_rows : int
        Largest resample size ``m``.

    Returns
    -------
    idx : ndarray of int, shape (n_boot, m)
    scale : float
        ``sqrt(m / n)``, the factor on each replicate's deviation.
    """
    m = min(n, max_rows)
    return rng.integers(0, n, size=(n_boot, m)), float(np.sqrt(m / n))


def run_bootstrap(estimator, n: int, n_boot: int, seed=None, max_rows: int = MAX_RESAMPLE_ROWS):
    """Evaluate a vectorised estimator on bootstrap resamples, in memory-bounded batches.

    Parameters
    ----------
    estimator : callable
        ``estimator(idx)`` with ``idx`` of shape (b, m) returns a dict of arrays (b,).
    n, n_boot : int
        Units in the data, replicates.
    seed : int or numpy.random.Generator, optional
    max_rows : int
        See :func:`bootstrap_indices`.

    Returns
    -------
    replicates : dict of str to ndarray, shape (n_boot,)
    scale : float
    """
    rng = np.random.default_rng(seed)
    idx, scale = bootstrap_indices(n, n_boot, rng, max_rows)
    chunk = max(1, BATCH_ROWS // idx.shape[1])
    parts = [estimator(idx[i : i + chunk]) for i in range(0, n_boot, chunk)]
    reps = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    return reps, scale


def percentile_intervals(estimate: dict, replicates: dict, scale: float, n: int, k: int, level: float = 0.95):
    """Percentile intervals around ``estimate`` from bootstrap replicates.

    Parameters
    ----------
    estimate : dict of str to float
        The full-data estimate.
    replicates : dict of str to ndarray
        Bootstrap replicates of the same keys.
    scale : float
        Factor on the deviations (m-out-of-n).
    n : int
        Units in the data.
    k : int
        Global parameters fitted (for the small-sample widening ``sqrt(n / (n - k))``).
    level : float
        Coverage [-].

    Returns
    -------
    dict of str to (float, float)
        ``(low, high)``; ``(nan, nan)`` where fewer than 10 or than
        :data:`MIN_FINITE_FRACTION` of the replicates are finite.
    """
    a = (1.0 - level) / 2.0
    widen = scale * np.sqrt(n / max(n - k, 1))
    out = {}
    for key, est in estimate.items():
        r = np.asarray(replicates[key], float)
        r = r[np.isfinite(r)]
        # most resamples degenerate (a 3- or 4-row sweep): the survivors are the ones that
        # repeat the data, and their spread says nothing
        if r.size < max(10, MIN_FINITE_FRACTION * np.size(replicates[key])) or not np.isfinite(est):
            out[key] = (float("nan"), float("nan"))
            continue
        lo, hi = np.quantile(r - est, [a, 1.0 - a])
        out[key] = (float(est + widen * lo), float(est + widen * hi))
    return out


def axis_estimator(R, wc, w0_rows, weights=None, ground=None):
    """A vectorised estimator for :func:`run_bootstrap`: the screw fit on resampled rows.

    Each replicate takes the straight-ahead wheel centre from its own rows (the ground
    polynomial of :mod:`chassiskit.kingpin.ground`), so the intervals carry the
    uncertainty of the straight-ahead ground height as well as that of the axis.

    Parameters
    ----------
    R : ndarray, shape (n, 3, 3)
    wc, w0_rows : ndarray, shape (n, 3)
        [mm].
    weights : ndarray, shape (n,), optional
        Row weights of the axis fit carried with the resampled rows (0 for a row that
        only sets the ground height).
    ground : GroundRows, optional
        Which rows set the ground height; :func:`ground.ground_rows` of the rows' steer
        by default.

    Returns
    -------
    callable
        ``idx -> dict`` of the :data:`RESULT_KEYS` plus ``residual_rms_mm``.
    """
    from .axis import fit_screw_axis
    from .ground import centre_from_rows, ground_rows

    steer = np.degrees(np.arctan2(-R[:, 0, 1], R[:, 1, 1]))
    g = ground_rows(steer) if ground is None else ground

    def est(idx):
        w0 = centre_from_rows(steer[idx], w0_rows[idx], g.weights[idx], g.degree)
        f = fit_screw_axis(R[idx], wc[idx], w0, None if weights is None else weights[idx])
        out = {k: f.parameters[k] for k in RESULT_KEYS}
        out["residual_rms_mm"] = f.residual_rms_mm
        out["pitch_mm_per_deg"] = f.pitch_mm_per_deg
        return out

    return est


#: Small-sample widening constant of the screw-fit intervals (see the module text).
SCREW_FIT_K = 5
#: The same for the virtual method's windows (weighted rows, effective count).
WINDOW_FIT_K = 3
