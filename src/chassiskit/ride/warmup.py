"""Compile the numba code of a ride simulation once, ahead of use: ``python -m chassiskit.ride.warmup``.

Numba compiles a function the first time it meets a new kind of argument (type, memory layout) and keeps
the machine code on disk, so only the first run of each kind pays: about 13 s for the single-run kernel,
7.5 s for the batched one that sweeps use, about a second for each of the rest (measured on a 2-core VM
with an empty cache). The install step (``make``) runs this module, so no command pays it later: the
single-run kernel without and with a law, the batched kernel (both :mod:`chassiskit.ride.engine.kernels`),
the metrics' pass (:mod:`chassiskit.ride.moments`) for each layout the results come in (column-major
single runs, C-ordered batch rows, either sliced by ``drop_s``), the road's interpolation (into a
column, and by :meth:`Profile.at`), and the road files' number parser (:mod:`chassiskit.csvnumbers`).
"""

from __future__ import annotations

import time


def compile_kernels() -> float:
    """Run every compiled path once on short roads; returns the seconds it took (compiling, or loading)."""
    t0 = time.perf_counter()
    from ..vehicle import preset
    from . import fullcar, road
    from .batch import simulate_batch
    from .control import semiactive
    from .simulation import simulate

    car = preset("wu2014")
    model = fullcar.state_space(car)
    roads = [road.generate(road.RoadSpec(duration_s=0.2, seed=seed), car.wheelbase) for seed in (1, 2)]
    road.tracks(road.RoadSpec(duration_s=0.2), 1.0)["z_left"].at(0.5)
    from ..csvnumbers import parse_rows

    parse_rows(b"0,1.5\n", 2, 1000, True)
    law = semiactive.skyhook(roads[0].dt)
    for a_law in (None, law):  # the single-run kernel, then the batched one, each without and with a law
        run = simulate(model, roads[0], a_law)
        run.metrics()
        run.metrics(drop_s=0.05)
    for a_law in (None, law):
        for run in simulate_batch(model, roads, a_law):
            run.metrics()
            run.metrics(drop_s=0.05)
    return time.perf_counter() - t0


if __name__ == "__main__":
    print(f"chassiskit: numba kernels ready ({compile_kernels():.1f} s)")
