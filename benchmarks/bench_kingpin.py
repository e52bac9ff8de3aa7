"""Benchmark of the steering-axis solvers on a 10^5-row steering test.

Prints timings only (no assertions): synthesis, CSV write and read, the three methods
with and without intervals, and the ratio against what an engineer would otherwise write:
a general nonlinear least-squares fit (scipy.optimize.least_squares) of the same fixed
axis to the same rows, with each row's rotation angle profiled out in closed form.

Run: ``.venv/bin/python benchmarks/bench_kingpin.py [rows]``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from chassiskit.kingpin import AxisGeometry, RESULT_KEYS, read_steer_test, solve, synthesize, write_steer_test
from chassiskit.kingpin.geometry import axis_direction, axis_parameters, rotation_about

from table import record, row


def best_of(fn, repeat=3):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def scipy_fit(test):
    """The generic alternative: nonlinear least squares on the wheel-centre positions over
    caster, KPI, G_x, G_y and the reference wheel centre (7 unknowns), each row's rotation
    angle about the trial axis profiled out in closed form from its orientation."""
    R = test.poses()
    W = test.straight_ahead_centre_per_row().mean(0) + test.wheel_centre_displacement()
    i0 = int(np.argmin(np.abs(test.steer_deg)))
    Q = R @ R[i0].T
    vee = np.stack([Q[:, 2, 1] - Q[:, 1, 2], Q[:, 0, 2] - Q[:, 2, 0], Q[:, 1, 0] - Q[:, 0, 1]], -1)
    trQ = np.trace(Q, axis1=1, axis2=2)

    def residual(x):
        d = axis_direction(x[0], x[1])
        g = np.array([x[2], x[3], 0.0])
        th = np.arctan2(vee @ d, trQ - np.einsum("i,nij,j->n", d, Q, d))
        model = g + np.einsum("nij,j->ni", rotation_about(d, th), x[4:7] - g)
        return (model - W).ravel()

    sol = least_squares(residual, x0=np.r_[0.0, 0.0, 0.0, 0.0, W[i0]], method="lm")
    d = axis_direction(sol.x[0], sol.x[1])
    return axis_parameters(d, np.array([sol.x[2], sol.x[3], 0.0]), W.mean(0) - test.wheel_centre_displacement().mean(0))


def main(rows: int = 100_000):
    g = AxisGeometry.from_parameters(5.06, 12.68, 16.30, 13.26, 299.0)
    truth = g.parameters()
    steer = np.linspace(-25.0, 25.0, rows)
    t_syn, test = best_of(lambda: synthesize(g, steer, noise_deg=0.02, noise_mm=0.2, seed=1), 1)
    print(f"rows: {rows}")
    print(f"synthesize (forward model, noisy)        {t_syn * 1e3:9.1f} ms")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "steer.csv"
        t_w, _ = best_of(lambda: write_steer_test(test, path), 1)
        t_r, test = best_of(lambda: read_steer_test(path))
    print(f"write canonical CSV                      {t_w * 1e3:9.1f} ms")
    print(f"read canonical CSV (checked)             {t_r * 1e3:9.1f} ms")
    cases = [
        ("axis, no intervals", dict(method="axis", n_boot=0)),
        ("axis, 400 bootstrap replicates", dict(method="axis", n_boot=400)),
        ("symmetric_difference, with intervals", dict(method="symmetric_difference", n_boot=1)),
        ("virtual, no intervals", dict(method="virtual", n_boot=0)),
        ("virtual, with intervals", dict(method="virtual", n_boot=400)),
    ]
    results = {}
    for name, kw in cases:
        t, r = best_of(lambda: solve(test, **kw), 3 if kw["n_boot"] == 0 else 1)
        results[name] = (t, r)
        err = max(abs(r.parameters[k] - truth[k]) for k in ("scrub_radius_mm", "caster_trail_mm"))
        print(f"solve {name:<34} {t * 1e3:9.1f} ms   (max |error| scrub/trail {err:.3f} mm)")
    t_sp, p_sp = best_of(lambda: scipy_fit(test), 1)
    t_ax = results["axis, no intervals"][0]
    ours = results["axis, no intervals"][1].parameters
    diff = max(abs(float(p_sp[k]) - ours[k]) for k in RESULT_KEYS)
    print(f"scipy least_squares fixed-axis fit       {t_sp * 1e3:9.1f} ms   (max |difference| to ours {diff:.3g})")
    print(f"ratio scipy / ours (axis, no intervals)  {t_sp / t_ax:9.1f} x")
    record(__file__, [row(f"fixed steering axis from {rows:,} rows (axis method, no intervals)",
                          f"{t_ax * 1e3:.0f} ms", f"scipy.optimize.least_squares {t_sp * 1e3:.0f} ms", t_sp / t_ax)])


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100_000)
