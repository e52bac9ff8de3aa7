"""Pinned outputs of both kernel builds (compiled and NumPy twin), single-run and batched: bit for bit
on every machine pins were recorded on, to rounding everywhere.

Inputs: ``data/kernel_pin.npz``, written at commit 773d7c6 (before the kernel's interface was restructured,
issue 12 item 5) by ``data/record_kernel_pin.py``: the wu2014 car, a 0.5 s class D road (seeds 3 and 4,
dt 1 ms), force limit 600 N (the limit clips), latency 2 ms, and four laws built by the registry then
(skyhook; lqr at a 2 ms period; hierarchical, whose allocation and carried error are on; hierarchical
with paper A's upper level, whose feedforward is on). The laws and roads are stored, so these tests pin
the simulation path (discretisation, step coordinates, law arrays, kernels), not the designs or road
synthesis, which other modules own.

Bits depend on the machine: numba compiles for the host CPU (with fastmath reassociation, so the vector
width changes the order of sums) and the twin's products go through the BLAS core picked for it. So
``data/kernel_pin_machines.json`` holds the sha256 of ``y``, ``u`` and ``saturated`` of each run per
machine (:func:`machine`: LLVM's host CPU name and the BLAS core). The first set was recorded on
2026-12-16 on a machine whose fingerprint was not recorded; the set for ``znver2/Haswell`` (AMD EPYC)
was recorded on 2026-12-22 from commit 6b947b9 (unchanged simulation path: the first set's tree plus
refactors that left it bit-equal there) by ``data/record_kernel_pin_machine.py``, which also wrote
``data/kernel_pin_outputs.npz``, the single runs' outputs themselves. A refactor of the kernel must leave
every recorded hash of its machine unchanged; on a machine without a set the bit-for-bit test is skipped
(and says how to record one, from an unchanged tree only, never to make a refactor pass), and every run
must still equal the stored outputs to rounding (1e-9 of each channel's peak; the last samples the two
machines recorded differ by 3e-13 and 2e-12 of their values, with the same number of saturated steps).
"""

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from chassiskit.ride import fullcar
from chassiskit.ride.batch import simulate_batch
from chassiskit.ride.road import WheelInput
from chassiskit.ride.simulate import DiscreteLaw, simulate

DATA = np.load(Path(__file__).parent / "data" / "kernel_pin.npz")
MACHINES = json.loads((Path(__file__).parent / "data" / "kernel_pin_machines.json").read_text())
OUTPUTS = Path(__file__).parent / "data" / "kernel_pin_outputs.npz"  # read by the test (the recorder writes it)
LAWS = ("skyhook", "lqr", "hierarchical", "hierarchical_paper")
KERNELS = ("numba", "numpy")
RTOL_PEAK = 1e-9  # of each channel's peak: rounding of another CPU or BLAS, not a change of the path


def machine() -> str:
    """What the bits of a run depend on: the CPU numba compiles for (``NUMBA_CPU_NAME`` if set, else the host's)
    and the BLAS core NumPy's products use (NumPy's own library only: SciPy's loads later, with scipy.linalg)."""
    import llvmlite.binding as llvm
    import numba
    from threadpoolctl import threadpool_info

    blas = sorted({str(i.get("architecture") or i.get("internal_api")) for i in threadpool_info()
                   if i.get("user_api") == "blas" and "numpy" in str(i.get("filepath", ""))})
    return f"{numba.config.CPU_NAME or llvm.get_host_cpu_name()}/{'+'.join(blas) or 'no-blas'}"


def runs(model, roads, name, kernel):
    """The single run on road 1 and the batched runs on roads 1, 2 of law ``name`` (``passive``: no law, single only)."""
    if name == "passive":
        return simulate(model, roads[0], None, kernel=kernel), []
    kw = dict(force_limit=600.0, latency_s=0.002, kernel=kernel)
    law = _law(name)
    return simulate(model, roads[0], law, **kw), simulate_batch(model, roads, law, **kw)


def _digest(res) -> str:
    return hashlib.sha256(b"".join(np.ascontiguousarray(a).tobytes() for a in (res.y, res.u, res.saturated))).hexdigest()


def _law(name: str) -> DiscreteLaw:
    meta = json.loads(str(DATA[f"{name}__meta"]))
    opt = lambda f, has: DATA[f"{name}__{f}"] if meta[has] else None
    return DiscreteLaw(meta["name"], tuple(meta["measurements"]), DATA[f"{name}__Ac"], DATA[f"{name}__Bc"],
                       DATA[f"{name}__Cc"], DATA[f"{name}__Dc"], meta["period_s"], tuple(meta["semi_active"]),
                       tuple(meta["vrel"]), feedforward=opt("feedforward", "has_ff"), carry_error=meta["carry_error"],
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
def test_pinned_outputs_bit_for_bit(setup, name, kernel):
    here = machine()
    if here not in MACHINES:  # (the first set's key, "(not recorded)", names no machine: kept as a record)
        pytest.skip(f"no pins recorded for this machine ({here}): from a tree whose simulation path is known unchanged, "
                    "python tests/ride/data/record_kernel_pin_machine.py (then compare with the stored outputs)")
    pin = MACHINES[here]["pins"][f"{name}/{kernel}"]
    single, batched = runs(*setup, name, kernel)
    if "sample" in pin:
        assert [float(single.y[-1, 0]).hex(), float(single.u[-1, 0]).hex(), int(single.saturated.sum())] == pin["sample"]
    assert _digest(single) == pin["single"]
    assert [_digest(r) for r in batched] == pin.get("batch", [])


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


def test_machine_fingerprint_names_cpu_and_blas():
    cpu, _, blas = machine().partition("/")
    assert cpu and blas
