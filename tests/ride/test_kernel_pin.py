"""Pinned outputs of both kernel builds (compiled and NumPy twin), single-run and batched: bit for bit.

Provenance: the hashes below were recorded on 2026-12-16 from commit 773d7c6 (before the kernel's
interface was restructured, issue 12 item 5), on this project's 2-core x86-64 machine (numba 0.68.1, NumPy 2.4.6,
OpenBLAS), with ``data/record_kernel_pin.py``, which wrote ``data/kernel_pin.npz``: the wu2014 car, a 0.5 s class D road
(seeds 3 and 4, dt 1 ms), force limit 600 N (the limit clips), latency 2 ms, and four laws built by
the registry then (skyhook; lqr at a 2 ms period; hierarchical, whose allocation and carried error
are on; hierarchical with paper A's upper level, whose feedforward is on). The laws and roads are
stored in the .npz, so this test pins the simulation path (discretisation, step coordinates, law
arrays, kernels) and not the designs or road synthesis, which other modules own.

Each hash is the sha256 of the bytes of ``y``, ``u`` and ``saturated`` of a run. A refactor of the
kernel must leave every one unchanged. (Another CPU or BLAS may round differently: then re-record
from an unchanged tree, never to make a refactor pass.)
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

#: (law, kernel) -> (sha256 of the single run on road 1, [sha256 of each batched run on roads 1, 2],
#: (y[-1, 0].hex(), u[-1, 0].hex(), number of saturated steps) of the single run, for a readable failure)
PINNED = {
    ("skyhook", "numba"): ("16459add5bb5fb35ad0e9e3ea4c6fa39710505d163d4cef5fd4a9479e81ef496",
                           ["40d407f3eeed36f4ba71cb8918157e78fd88609e7f51bd24a167a23c55072ecc",
                            "fcd1c028d12bef9087bd4888e80a9a600078554a88bc144a0666ac7bf8ec0667"],
                           ("-0x1.5ea3b29d79a97p-2", "0x1.59943fc142c04p+5", 28)),
    ("skyhook", "numpy"): ("fc36c11fa0a014e37dfff2f2b1cd107c6a9e4e4626e45bfb325415e5f7116783",
                           ["8e8bb84063e332c47ee90c8e04afa11a25af37865f4ad98700359852a8b80abb",
                            "a238573cfce8c5e4635d25e0eb88cd7de3354448338b22e72daad852e79039a5"],
                           ("-0x1.5ea3b29d79a93p-2", "0x1.59943fc142c13p+5", 28)),
    ("lqr", "numba"): ("94d5b30cabec537ff6c134de14ff06f3f01595c499895d018e230d5d96697f1a",
                       ["1b31993fcf0c37a6088521201deb9416b8ac93bee7c7edb45d2f32c918f0ab95",
                        "b692f7b4b8d301f02670d40008bf1c2c396968f8e530763bed270a64151f65f5"],
                       ("-0x1.4d2dd7f609419p-2", "0x1.1361ef2c915d6p+5", 0)),
    ("lqr", "numpy"): ("d8a36f922bd49e1f586deb0b40da1da59ef8dbe267760be092ade09c97f028ef",
                       ["1cd0bbbd9fb4348d98811572306c9b94ae2b6e8a2eb697ff38ec0c26e34f28ea",
                        "d8b5873ac4bf4e4042bcf618cd7b25c7ebf3510a31b7facd70a3af7e3e13bb28"],
                       ("-0x1.4d2dd7f60941fp-2", "0x1.1361ef2c915f4p+5", 0)),
    ("hierarchical", "numba"): ("916121296ac9591d7434053cfbb1430ee8eccbf2de98f71d8cd41671cf448f3f",
                                ["0b7102856d86acbe919b8ffefb3dcb6981ff10be5fb0a3fcc6879758e08ba8e4",
                                 "300a50aef2c6207d1cda56287c20dac190ab3f82d69320ff4b80edea609861d4"],
                                ("-0x1.49b0286d1b8a7p-2", "0x1.0730b9c3d712fp+5", 300)),
    ("hierarchical", "numpy"): ("76c7cc048e4c00416180994b799ef16606a8f297a19b8edf53c32bc276c17b0a",
                                ["d5805db6f23b4a95b1fda16e930cd2cae82e3b4952f2782432193bf094067635",
                                 "33b6778c8d8ebc085238ad794207a3bde6de13389e09dc95538478f30586a653"],
                                ("-0x1.49b0286d1b8b0p-2", "0x1.0730b9c3d6e51p+5", 300)),
    ("hierarchical_paper", "numba"): ("10e64cd507a0bb57057601fcc1f091b84c0bcad448eb667abf879d06e81fcdbd",
                                      ["335a8539ae6df4985cc7a939f00e4fa2fe63d391deea7c9e59cf38d891888331",
                                       "4ad33fc8e1258a6c9a3d647b4ae9455989eafb4253f23d06534c21b93f2fb95b"],
                                      ("-0x1.382d31c95d813p-2", "-0x1.58da710b3d832p+5", 404)),
    ("hierarchical_paper", "numpy"): ("7c489882b1c4c1fcecfbba0f2b0e573aa1d985210b259325ec7eefba3fe111d9",
                                      ["0b0849dbc218aef02c2a09b1f04c7b7b9e53be936b82a916abb703d34e002bf7",
                                       "c90241f5702bd6b4a3dcfea5c016d562a74a3af01de8c67eecaa1e0c68f2d0ba"],
                                      ("-0x1.382d31c95d803p-2", "-0x1.58da710b3d7d3p+5", 404)),
}
PASSIVE = {"numba": "7956bbab041c7e38799f97931c3449550332fd72d2e8e1ee11664a67ae4d4fa0",
           "numpy": "c922d61d81490ad5e68fb818951eb963b96a27103c8eb12b0688a5d741d7bf19"}


def _digest(res) -> str:
    return hashlib.sha256(b"".join(np.ascontiguousarray(a).tobytes() for a in (res.y, res.u, res.saturated))).hexdigest()


def _law(name: str) -> DiscreteLaw:
    meta = json.loads(str(DATA[f"{name}__meta"]))
    opt = lambda f, has: DATA[f"{name}__{f}"] if meta[has] else None
    return DiscreteLaw(meta["name"], tuple(meta["measurements"]), DATA[f"{name}__Ac"], DATA[f"{name}__Bc"],
                       DATA[f"{name}__Cc"], DATA[f"{name}__Dc"], meta["period_s"], tuple(meta["semi_active"]),
                       tuple(meta["vrel"]), feedforward=opt("feedforward", "has_ff"), carry_error=meta["carry_error"],
                       allocation=opt("allocation", "has_alloc"))


@pytest.fixture(scope="module")
def setup():
    from chassiskit.vehicle import preset

    t = DATA["road_t"]
    roads = [WheelInput(t, DATA["road_zr"], DATA["road_yr"]), WheelInput(t, DATA["road2_zr"], DATA["road2_yr"])]
    return fullcar.state_space(preset("wu2014")), roads


@pytest.mark.parametrize("name, kernel", list(PINNED))
def test_pinned_outputs(setup, name, kernel):
    model, roads = setup
    single, batched, sample = PINNED[(name, kernel)]
    kw = dict(force_limit=600.0, latency_s=0.002, kernel=kernel)
    law = _law(name)
    res = simulate(model, roads[0], law, **kw)
    assert (float(res.y[-1, 0]).hex(), float(res.u[-1, 0]).hex(), int(res.saturated.sum())) == sample
    assert _digest(res) == single
    assert [_digest(r) for r in simulate_batch(model, roads, law, **kw)] == batched


@pytest.mark.parametrize("kernel", list(PASSIVE))
def test_pinned_passive(setup, kernel):
    model, roads = setup
    assert _digest(simulate(model, roads[0], None, kernel=kernel)) == PASSIVE[kernel]
