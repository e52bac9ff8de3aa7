"""Pinned outputs of both kernel builds (compiled and NumPy twin), single-run and batched, to rounding.

Inputs: ``data/kernel_pin.npz`` (written by ``data/record_kernel_pin.py``): the wu2014 car, a 0.5 s
class D road (seeds 3 and 4, dt 1 ms), force limit 600 N (the limit clips), latency 2 ms, and four
laws (skyhook; lqr at a 2 ms period; hierarchical, whose allocation and carried error are on;
hierarchical with paper A's printed upper level, whose road feedforward is on). The laws and roads
are stored, so these tests pin the simulation path (discretisation, step coordinates, law arrays,
kernels), not the designs or road synthesis, which other modules own.

Reference: ``data/kernel_pin_outputs.npz``, the single runs' outputs recorded from the same path.
Every run must equal them to 1e-9 of each channel's peak with the same saturated steps. Bits are
not compared: numba compiles for the host CPU (fastmath reassociation follows the vector width)
and NumPy's products go through the BLAS core picked for it, so the last bits differ between
machines (by 3e-13 and 2e-12 of the values between two recorded machines).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from chassiskit.ride import fullcar
from chassiskit.ride.batch import simulate_batch
from chassiskit.ride.road import WheelInput
from chassiskit.ride.control import printed_upper_level as pul
from chassiskit.ride.law import DiscreteLaw, RoadFeedforward
from chassiskit.ride.simulation import simulate

DATA = np.load(Path(__file__).parent / "data" / "kernel_pin.npz")
OUTPUTS = Path(__file__).parent / "data" / "kernel_pin_outputs.npz"  # read by the test (the recorder writes it)
LAWS = ("skyhook", "lqr", "hierarchical", "hierarchical_paper")
KERNELS = ("numba", "numpy")
RTOL_PEAK = 1e-9  # of each channel's peak: rounding of another CPU or BLAS, not a change of the path


def runs(model, roads, name, kernel):
    """The single run on road 1 and the batched runs on roads 1, 2 of law ``name`` (``passive``: no law, single only)."""
    if name == "passive":
        return simulate(model, roads[0], None, kernel=kernel), []
    kw = dict(force_limit=600.0, latency_s=0.002, kernel=kernel)
    law = _law(name)
    return simulate(model, roads[0], law, **kw), simulate_batch(model, roads, law, **kw)


def _law(name: str) -> DiscreteLaw:
    meta = json.loads(str(DATA[f"{name}__meta"]))
    opt = lambda f, has: DATA[f"{name}__{f}"] if meta[has] else None
    P = opt("feedforward", "has_ff")  # paper A's printed upper level: its parameter vector is stored
    ff = None if P is None else RoadFeedforward("paper A's printed upper level", P, pul.upper_level, pul.rows, pul.rows_py)
    return DiscreteLaw(meta["name"], tuple(meta["measurements"]), DATA[f"{name}__Ac"], DATA[f"{name}__Bc"],
                       DATA[f"{name}__Cc"], DATA[f"{name}__Dc"], meta["period_s"], tuple(meta["semi_active"]),
                       tuple(meta["vrel"]), feedforward=ff, carry_error=meta["carry_error"],
                       allocation=opt("allocation", "has_alloc"))


def inputs():
    """The model and the two stored roads."""
    from chassiskit.vehicle import preset

    t = DATA["road_t"]
    roads = [WheelInput(t, DATA["road_zr"], DATA["road_yr"]), WheelInput(t, DATA["road2_zr"], DATA["road2_yr"])]
    return fullcar.state_space(preset("wu2014")), roads


@pytest.fixture(scope="module")
def setup():
    return inputs()


CASES = [(name, kernel) for name in LAWS + ("passive",) for kernel in KERNELS]


@pytest.mark.parametrize("name, kernel", CASES)
def test_outputs_equal_the_stored_ones_to_rounding(setup, name, kernel):
    single, batched = runs(*setup, name, kernel)
    reference = np.load(OUTPUTS)
    for res in [single] + batched[:1]:  # the batch's first road is road 1
        for field in ("y", "u"):
            got, ref = np.asarray(getattr(res, field)), reference[f"{name}__{field}"]
            peak = np.max(np.abs(ref), axis=0)
            assert got.shape == ref.shape
            assert np.all(np.abs(got - ref) <= RTOL_PEAK * peak), (field, float(np.max(np.abs(got - ref) / np.maximum(peak, 1e-300))))
        assert np.array_equal(np.asarray(res.saturated), reference[f"{name}__saturated"])
