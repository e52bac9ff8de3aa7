"""Monte Carlo coverage of the 95 % intervals on the three rig behaviours.

Each trial draws a geometry (caster 0-10 deg, KPI 5-18 deg, scrub -20..+60 mm, trail
-10..+40 mm, static camber +-2 deg, loaded radius 280-340 mm), a noise level (0.01-0.02
deg on the angles, 0.05-0.2 mm on displacements and radius), writes the sweep as the rig
would (:data:`RIG_BEHAVIOURS`) and counts how often each interval holds the forward
model's true value. The reference values are the geometry's own parameters
(:meth:`AxisGeometry.parameters`).

Run as a script for the full study (200 trials per rig and method)::

    .venv/bin/python tests/kingpin/coverage_study.py [trials]

``test_kingpin_coverage.py`` runs the same code with fewer trials.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from chassiskit.kingpin import RESULT_KEYS, AxisGeometry, solve, synthesize, virtual_axis

#: rig behaviour -> keyword arguments of :func:`synthesize`. The drifting pad sits on a
#: fixed-pad rig whose pad height drifts 0.1 mm/deg + 0.005 mm/deg^2 (4 mm at 20 deg).
RIG_BEHAVIOURS = {
    "fixed-pad": dict(rig="fixed-pad"),
    "constant-load": dict(rig="constant-load"),
    "drifting-pad": dict(rig="fixed-pad", pad_drift_mm_per_deg=0.1, pad_drift_mm_per_deg2=0.005),
}

#: method -> steer targets [deg]. The symmetric-difference method is checked on +-8 deg, where its
#: small-angle bias (< 0.01 deg, < 0.05 mm) is well inside the noise; its intervals do
#: not cover that bias (docs/kingpin.md).
SWEEPS = {
    "axis": np.linspace(-20.0, 20.0, 21),
    "virtual": np.linspace(-20.0, 20.0, 41),
    "symmetric_difference": np.linspace(-8.0, 8.0, 33),
}
#: method -> the number that, with the seed and the rig, picks the random stream of its trials
#: (the coverages in docs/kingpin.md were measured on these streams).
STREAMS = {"axis": 4, "virtual": 7, "symmetric_difference": 5}


def random_geometry(rng) -> AxisGeometry:
    """A geometry drawn uniformly from the tested ranges (caster 0-10 deg, KPI 5-18 deg, scrub -20..60 mm,
    trail -10..40 mm, loaded radius 280-340 mm, static camber +-2 deg)."""
    return AxisGeometry.from_parameters(
        caster_deg=rng.uniform(0.0, 10.0), kpi_deg=rng.uniform(5.0, 18.0), scrub_radius_mm=rng.uniform(-20.0, 60.0),
        caster_trail_mm=rng.uniform(-10.0, 40.0), loaded_radius_mm=rng.uniform(280.0, 340.0),
        static_camber_deg=rng.uniform(-2.0, 2.0))


def coverage(method: str, rig: str, trials: int, seed: int = 0, n_boot: int = 200):
    """Fraction of trials whose 95 % interval holds the truth, per parameter.

    Parameters
    ----------
    method : {"axis", "symmetric_difference", "virtual"}
    rig : str
        A key of :data:`RIG_BEHAVIOURS`.
    trials : int
    seed : int
        Seeds the geometries, noise levels and noise.
    n_boot : int
        Bootstrap replicates (axis, virtual).

    Returns
    -------
    dict of str to float
        Coverage of every :data:`RESULT_KEYS` entry [-].
    """
    rng = np.random.default_rng([seed, len(rig), STREAMS[method]])
    hits = dict.fromkeys(RESULT_KEYS, 0)
    for i in range(trials):
        g = random_geometry(rng)
        nd, nm = rng.uniform(0.01, 0.02), rng.uniform(0.05, 0.2)
        t = synthesize(g, SWEEPS[method], noise_deg=nd, noise_mm=nm, seed=rng.integers(2**32),
                       **RIG_BEHAVIOURS[rig])
        if method == "virtual":  # the reported (straight-ahead) window only: the curves' windows are not needed
            ci = virtual_axis(t, centres_deg=[0.0], n_boot=n_boot, seed=i).straight_ahead.ci95
        else:
            ci = solve(t, method, n_boot=n_boot, seed=i, detect_sweeps=False).ci95
        truth = g.parameters()
        for k in RESULT_KEYS:
            hits[k] += ci[k][0] <= truth[k] <= ci[k][1]
    return {k: v / trials for k, v in hits.items()}


def main(trials: int = 200) -> None:
    for method in ("axis", "virtual", "symmetric_difference"):
        for rig in RIG_BEHAVIOURS:
            t0 = time.perf_counter()
            cov = coverage(method, rig, trials)
            c = np.array(list(cov.values()))
            print(f"{method:20s} {rig:14s} trials {trials}: min {c.min():.3f} mean {c.mean():.3f} max {c.max():.3f}  "
                  + " ".join(f"{k.split('_')[0]}{'_wc' if '_wc' in k else ''}={v:.3f}" for k, v in cov.items())
                  + f"  ({time.perf_counter() - t0:.1f} s)", flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200)
