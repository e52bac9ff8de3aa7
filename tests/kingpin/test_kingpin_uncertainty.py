"""Honest intervals: Monte Carlo coverage against the forward model's truth."""

import numpy as np

from chassiskit.kingpin import AxisGeometry, RESULT_KEYS, fit_screw_axis, synthesize
from chassiskit.kingpin.uncertainty import (
    SCREW_FIT_K,
    axis_estimator,
    percentile_intervals,
    run_bootstrap,
)
from chassiskit.kingpin.virtual import virtual_axis
from chassiskit.kingpin.pipeline import solve

TRIALS = 200
# binomial: with p = 0.95 and 200 trials the standard error is 1.5 %; allow about 3 sigma
LOW, HIGH = 0.905, 0.99


def _coverage(make, truth, trials=TRIALS):
    hits = {k: 0 for k in RESULT_KEYS}
    for i in range(trials):
        ci = make(i)
        for k in RESULT_KEYS:
            hits[k] += ci[k][0] <= truth[k] <= ci[k][1]
    return {k: v / trials for k, v in hits.items()}


def test_axis_interval_coverage():
    # small rig sweep: 21 steps over +-20 deg, noise 0.02 deg / 0.2 mm, a geometry not used in tuning
    g = AxisGeometry.from_parameters(6.5, 10.5, 22.0, 18.0, 295.0, static_camber_deg=-0.7)
    steer = np.linspace(-20, 20, 21)

    def make(i):
        t = synthesize(g, steer, noise_deg=0.02, noise_mm=0.2, seed=5000 + i)
        R, wc, w0 = t.poses(), t.wheel_centre_displacement(), t.straight_ahead_centre_per_row()
        est = {k: float(v) for k, v in fit_screw_axis(R, wc, w0).parameters.items() if k in RESULT_KEYS}
        reps, scale = run_bootstrap(axis_estimator(R, wc, w0), t.n_rows, 200, seed=i)
        return percentile_intervals(est, reps, scale, t.n_rows, SCREW_FIT_K)

    cov = _coverage(make, g.parameters())
    assert all(LOW <= c <= HIGH for c in cov.values()), cov
    assert 0.93 <= np.mean(list(cov.values())) <= 0.97, cov


def test_virtual_straight_ahead_interval_coverage():
    # the straight-ahead window holds 9 rows
    g = AxisGeometry.from_parameters(5.5, 13.0, 12.0, 25.0, 310.0)
    steer = np.linspace(-20, 20, 41)

    def make(i):
        t = synthesize(g, steer, noise_deg=0.02, noise_mm=0.2, seed=7000 + i)
        return virtual_axis(t, 8.0, centres_deg=[0.0], n_boot=200, seed=i).straight_ahead.ci95

    cov = _coverage(make, g.parameters())
    assert all(LOW <= c <= HIGH for c in cov.values()), cov


def test_paper_interval_coverage_where_its_bias_is_small():
    # +-8 deg: the method's small-angle bias (< 0.03 mm, < 0.002 deg here) is far inside the noise
    g = AxisGeometry.from_parameters(5.0, 12.0, 16.0, 13.0, 300.0)
    steer = np.linspace(-8, 8, 33)

    def make(i):
        t = synthesize(g, steer, noise_deg=0.02, noise_mm=0.2, seed=9000 + i)
        return solve(t, "symmetric_difference", n_boot=200, seed=i, detect_sweeps=False).ci95

    cov = _coverage(make, g.parameters())
    assert all(LOW <= c <= HIGH for c in cov.values()), cov


def test_m_out_of_n_matches_the_full_bootstrap():
    # independent computation: the full n-row bootstrap on 3000 rows
    g = AxisGeometry.from_parameters(6.0, 12.0, 15.0, 20.0, 300.0)
    t = synthesize(g, np.linspace(-20, 20, 3000), noise_deg=0.02, noise_mm=0.2, seed=1)
    R, wc, w0 = t.poses(), t.wheel_centre_displacement(), t.straight_ahead_centre_per_row()
    est = {k: float(v) for k, v in fit_screw_axis(R, wc, w0).parameters.items() if k in RESULT_KEYS}
    full = percentile_intervals(est, *run_bootstrap(axis_estimator(R, wc, w0), 3000, 300, seed=1, max_rows=3000),
                                3000, SCREW_FIT_K)
    sub = percentile_intervals(est, *run_bootstrap(axis_estimator(R, wc, w0), 3000, 300, seed=2, max_rows=500),
                               3000, SCREW_FIT_K)
    for k in RESULT_KEYS:
        wf, ws = full[k][1] - full[k][0], sub[k][1] - sub[k][0]
        np.testing.assert_allclose(ws, wf, rtol=0.25, err_msg=k)


def test_intervals_are_reproducible_and_contain_the_estimate():
    g = AxisGeometry.from_parameters(6.0, 12.0, 15.0, 20.0, 300.0)
    t = synthesize(g, np.linspace(-20, 20, 21), noise_deg=0.02, noise_mm=0.2, seed=3)
    a, b = solve(t, n_boot=100, seed=4), solve(t, n_boot=100, seed=4)
    assert a.ci95 == b.ci95
    for k in RESULT_KEYS:
        assert a.ci95[k][0] < a.parameters[k] < a.ci95[k][1]


def test_too_few_rows_for_the_bootstrap_give_no_interval_and_say_so():
    # 4 distinct steps: a resample holds all four (needed by the ground cubic through them) with
    # probability 4!/4^4 = 0.094 < MIN_FINITE_FRACTION, so the surviving replicates only repeat the data
    g = AxisGeometry.from_parameters(6.0, 12.0, 15.0, 20.0, 300.0)
    r = solve(synthesize(g, np.array([-20.0, -10.0, 10.0, 20.0]), noise_deg=0.01, noise_mm=0.05, seed=1), n_boot=200)
    assert np.all(np.isnan(r.ci95["scrub_radius_mm"]))
    assert any("no 95 % interval" in w and "scrub_radius_mm" in w for w in r.warnings)
