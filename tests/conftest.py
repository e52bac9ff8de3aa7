import os

# The tests exercise synthesis and the cache folder: the designs shipped as package data are used
# only where a test names them (tests/study/test_design_cache.py).
os.environ.setdefault("CHASSISKIT_NO_SHIPPED_DESIGNS", "1")

from chassiskit.threads import limit_blas_threads

limit_blas_threads()  # as the command line does (chassiskit.threads)

import numpy as np
import pytest

from chassiskit.vehicle import preset


@pytest.fixture
def car():
    """Paper A Table 1 vehicle."""
    return preset("wu2014")


@pytest.fixture
def rng():
    return np.random.default_rng(20141204)


@pytest.fixture
def symmetric_car(car):
    """wu2014 made symmetric (l_f = l_r, l_1 = l_2, seat over the CG), for closed-form statics."""
    return car.replace(cg_to_front_axle=1.85, cg_to_rear_axle=1.85, seat_lateral_offset=0.0, seat_longitudinal_offset=0.0)
