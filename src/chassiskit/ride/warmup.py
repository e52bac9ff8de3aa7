"""Compile the numba code of a ride simulation once, ahead of use: ``python -m chassiskit.ride.warmup``
(a single run's code) and ``python -m chassiskit.ride.warmup --batch`` (that and the batched kernel).

Numba compiles a function the first time it meets a new kind of argument (type, memory layout) and keeps
the machine code on disk, so only the first run of each kind pays: about 13 s for the single-run kernel,
7.5 s for the batched one that sweeps use, about a second for each of the rest (measured on a 2-core VM
with an empty cache). ``make demo``'s install compiles what a single run uses (the report, ``ride
simulate``): the single-run kernel without and with a law (:mod:`chassiskit.ride.engine.kernels`), the
metrics' pass (:mod:`chassiskit.ride.moments`) for column-major single runs, whole or sliced by
``drop_s``, the road's interpolation (into a column, and by :meth:`Profile.at`) and the road files'
number parser (:mod:`chassiskit.csvnumbers`). ``make test``'s install adds the batched kernel and the
metrics for its C-ordered batch rows, which sweeps use; without it the first sweep compiles them.
"""

from __future__ import annotations

import time


def compile_kernels(batch: bool = True) -> float:
    """Run every compiled path once on short roads, the batched ones only with ``batch``; returns the
    seconds it took (compiling, or loading)."""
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
    for a_law in (None, law) if batch else ():
        for run in simulate_batch(model, roads, a_law):
            run.metrics()
            run.metrics(drop_s=0.05)
    return time.perf_counter() - t0


if __name__ == "__main__":
    import sys

    what = "single-run and batched" if "--batch" in sys.argv[1:] else "single-run"
    print(f"chassiskit: {what} numba kernels ready ({compile_kernels('--batch' in sys.argv[1:]):.1f} s)")
