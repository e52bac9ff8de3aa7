"""Intervals of paper B's method: residual-based t intervals of the slopes, plus the straight-ahead radius.

The aggregate of :func:`paper.paper_method` is a least-squares slope through the origin
per channel, so its intervals follow from the pair residuals (a row bootstrap of ~15
pairs under-covered at 0.89-0.93); the nominal contact point also scales with the
straight-ahead loaded radius R0, whose uncertainty comes from the rows near
straight-ahead (:mod:`chassiskit.kingpin.ground`) and is added by the delta method.
"""

from __future__ import annotations

import numpy as np

from .ground import ground_height_fit
from .paper import MIN_PAIR_STEER_DEG, PairTable, aggregate_slopes, pair_differences, parameters_from_slopes


def slope_intervals(pairs: PairTable, level: float = 0.95, extra_var=None):
    """Residual-based intervals of the aggregated parameters.

    Each channel's aggregate is a least-squares slope through the origin of the pair
    differences on ``ds``; with residuals ``e`` (pairs x channels) the slopes'
    covariance is ``(e^T e) / (n - 1) / sum(ds^2)`` and the parameters' follows by the
    delta method (numerical gradient of :func:`parameters_from_slopes`). Student-t
    quantiles with ``n - 1`` degrees of freedom; exact for a linear model with Gaussian
    noise of equal size in every pair, which is what differencing symmetric rows gives.

    Parameters
    ----------
    pairs : PairTable
        At least three pairs.
    level : float
        Coverage [-].
    extra_var : dict of str to float, optional
        Variance added to each parameter's from a source independent of the pair
        differences (the straight-ahead loaded radius, :func:`radius0_variance`)
        [deg^2 or mm^2].

    Returns
    -------
    dict of str to (float, float)
    """
    from scipy.special import stdtrit  # the t quantile, without importing all of scipy.stats

    slopes, _ = aggregate_slopes(pairs)
    n = pairs.n_pairs
    e = pairs.diff - slopes[None, :] * pairs.ds[:, None]
    cov = (e.T @ e) / (n - 1) / float(np.sum(pairs.ds**2))
    g0 = pairs.static_camber_deg
    base = parameters_from_slopes(slopes, static_camber_deg=g0)
    grads = {k: np.zeros(6) for k in base}
    for j in range(6):
        h = 1e-6 * max(1.0, abs(slopes[j]))
        up, dn = slopes.copy(), slopes.copy()
        up[j] += h
        dn[j] -= h
        pu, pd = parameters_from_slopes(up, static_camber_deg=g0), parameters_from_slopes(dn, static_camber_deg=g0)
        for k in base:
            grads[k][j] = (pu[k] - pd[k]) / (2 * h)
    q = float(stdtrit(n - 1, 0.5 + level / 2.0))
    out = {}
    for k, v in base.items():
        sd = float(np.sqrt(max(grads[k] @ cov @ grads[k], 0.0) + (extra_var or {}).get(k, 0.0)))
        out[k] = (float(v) - q * sd, float(v) + q * sd)
    return out


def radius0_variance(test, min_steer_deg: float = MIN_PAIR_STEER_DEG):
    """Each parameter's variance from the uncertainty of the straight-ahead loaded radius.

    The nominal contact point scales with R0 (:func:`nominal_contact`), so scrub and
    trail carry the uncertainty of the straight-ahead ground height; R0 comes from the
    ``loaded_radius_mm`` and ``wc_z_mm`` columns near straight-ahead, independent of
    the differenced channels. Delta method: ``(dp/dR0 * sd(R0))^2`` with
    ``sd(R0) = sd(W0_z) W0_z / R0`` (:func:`ground.ground_height_fit`).

    Parameters
    ----------
    test : SteerTest
        Data in the left-wheel frame.
    min_steer_deg : float
        Smallest ``|steer|`` paired [deg].

    Returns
    -------
    dict of str to float
        [deg^2 or mm^2]; empty when the ground fit has no residual degrees of freedom.
    """
    w0 = test.straight_ahead_centre()
    r0 = float(np.linalg.norm(w0))
    sd_z = ground_height_fit(test.steer_deg, test.straight_ahead_centre_per_row(), test.ground_rows())["w0_z_sd_mm"]
    if not np.isfinite(sd_z):
        return {}
    sd = sd_z * w0[2] / r0
    h = 1.0
    pairs = [pair_differences(test, min_steer_deg=min_steer_deg, radius0_mm=r0 + e) for e in (h, -h)]
    at = [parameters_from_slopes(aggregate_slopes(p)[0], static_camber_deg=p.static_camber_deg) for p in pairs]
    return {k: float(((at[0][k] - at[1][k]) / (2 * h) * sd) ** 2) for k in at[0]}
