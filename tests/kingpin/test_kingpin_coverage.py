"""Coverage of the 95 % intervals on the three rig behaviours (reference: the forward model's truth).

The same Monte Carlo as ``coverage_study.py`` (random geometries in the tested ranges,
noise 0.01-0.02 deg and 0.05-0.2 mm), with 60 sweeps per rig and method instead of 200.
Band: with 60 trials at a true coverage of 0.95 (0.93) a parameter covers at most 50 of 60
(0.833) with probability 0.0007 (0.008), so each parameter must cover at least 51 of 60;
the mean over the eight correlated parameters must lie in [0.90, 0.99]. The bias of a ground
height taken as the plain mean of all rows (0.1-0.35 mm of scrub and trail on constant-load
rigs) left about two thirds.
The 200-sweep results are quoted in docs/kingpin.md.
"""

import numpy as np
import pytest

from coverage_study import RIG_BEHAVIOURS, coverage

TRIALS = 60
MIN_HITS = 51


@pytest.mark.parametrize("method", ["axis", "virtual", "symmetric_difference"])
@pytest.mark.parametrize("rig", sorted(RIG_BEHAVIOURS))
def test_intervals_cover_the_truth(method, rig):
    cov = coverage(method, rig, TRIALS, seed=60)
    assert all(c * TRIALS >= MIN_HITS - 1e-9 for c in cov.values()), cov
    assert 0.90 <= np.mean(list(cov.values())) <= 0.99, cov
