"""Batched kernel vs one run at a time: the same car, law and roads, run-steps per second.

One-at-a-time is what a loop over seeds does: ``simulate(model, road, law)`` per road.
Batched is one ``simulate_batch(model, roads, law)`` call for all of them. Both are whole
calls (discretisation, initial states, stepping, outputs, result objects) on the same
pre-generated roads, timed alternately in one process (best of ``--repeat``); the road
generation and the metrics, which both paths need per run, are timed separately and
printed so the gain per sweep case is visible too, and so is the cost of writing the outputs
alone (memory both paths pay per run-step). Prints the largest difference between the two
paths relative to each channel's scale (0: bit for bit).

    .venv/bin/python benchmarks/bench_batch.py [--runs 32] [--duration-s 10] [--dt-s 0.001] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from chassiskit.ride import fullcar, road
from chassiskit.ride.batch import simulate_batch
from chassiskit.ride.law import DiscreteLaw
from chassiskit.ride.simulation import simulate
from chassiskit.vehicle import preset

from table import record, row


def dynamic_law(dt: float) -> DiscreteLaw:
    """A stable dynamic law using every control feature (3 states, semi-active actuators 1-2), every 2 steps."""
    rng = np.random.default_rng(20141204)
    meas = ("susp_vel_1", "susp_vel_2", "susp_vel_3", "susp_vel_4", "zc_dot")
    Dc = np.zeros((8, len(meas)))
    Dc[np.arange(4), np.arange(4)] = 1500.0
    return DiscreteLaw("dynamic", meas, np.diag([0.9, 0.5, 0.1]), rng.normal(size=(3, len(meas))),
                       100.0 * rng.normal(size=(8, 3)), Dc, period_s=2 * dt,
                       semi_active=(True, True) + (False,) * 6, vrel=("susp_vel_1", "susp_vel_2") + (None,) * 6)


def max_rel_diff(batch, singles) -> float:
    worst = 0.0
    for b, s in zip(batch, singles):
        scale = np.abs(s.y).max(axis=0)
        live = scale > 0
        worst = max(worst, float((np.abs(b.y - s.y).max(axis=0)[live] / scale[live]).max()))
    return worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=32)
    ap.add_argument("--duration-s", type=float, default=10.0)
    ap.add_argument("--dt-s", type=float, default=0.001)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    car = preset("wu2014")
    model = fullcar.state_space(car)
    t0 = time.perf_counter()
    roads = [road.generate(road.RoadSpec(duration_s=a.duration_s, dt_s=a.dt_s, seed=s), car.wheelbase)
             for s in range(1, a.runs + 1)]
    t_road = (time.perf_counter() - t0) / a.runs
    n = roads[0].t.size
    run_steps = a.runs * n
    print(f"{a.runs} runs x {n} steps of {a.dt_s} s (wu2014, 28 states), best of {a.repeat}, whole calls")
    ratios, rows = {}, []
    for label, law in (("passive", None), ("dynamic law", dynamic_law(a.dt_s))):
        simulate(model, roads[0], law)  # compile both (cached on disk after the first run)
        simulate_batch(model, roads[:2], law)
        t_single = t_batch = np.inf
        singles = batch = None
        for _ in range(a.repeat):  # alternate, so both see the same machine load
            t0 = time.perf_counter()
            singles = [simulate(model, w, law) for w in roads]
            t_single = min(t_single, time.perf_counter() - t0)
            t0 = time.perf_counter()
            batch = simulate_batch(model, roads, law)
            t_batch = min(t_batch, time.perf_counter() - t0)
        ratios[label] = t_single / t_batch
        rows.append(row(f"{a.runs} road seeds x {n:,} steps, {label}, batched", f"{t_batch / run_steps * 1e9:.0f} ns/run-step",
                        f"one at a time {t_single / run_steps * 1e9:.0f} ns/run-step", ratios[label]))
        print(f"  {label:12s} one at a time {run_steps / t_single / 1e6:7.3f} M run-steps/s ({t_single / run_steps * 1e9:6.0f} ns)"
              f"   batched {run_steps / t_batch / 1e6:7.3f} M run-steps/s ({t_batch / run_steps * 1e9:6.0f} ns)"
              f"   ratio {ratios[label]:5.1f}x   max |diff|/scale {max_rel_diff(batch, singles):.1e}")
    batch[0].metrics()  # its first call pays one-time set-up (imports, filter design caches): not a per-case cost
    t0 = time.perf_counter()
    for res in batch[: min(8, a.runs)]:
        res.metrics()
    t_metrics = (time.perf_counter() - t0) / min(8, a.runs)
    # What both paths must spend on memory alone: a fresh output array for every run, written once
    # (page faults, the kernel zeroing the pages, then our writes). The batch cannot go below it.
    t_mem = np.inf
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        out = np.zeros((a.runs, n, model.C.shape[0]))
        out[...] = 1.0
        t_mem = min(t_mem, time.perf_counter() - t0)
        del out
    print(f"  writing the outputs alone (fresh {a.runs} x {n} x {model.C.shape[0]} array, once): "
          f"{t_mem / run_steps * 1e9:.0f} ns per run-step")
    per_single = t_single / a.runs
    per_batch = t_batch / a.runs
    print(f"  per sweep case (dynamic law): road {t_road * 1e3:.1f} ms + metrics {t_metrics * 1e3:.1f} ms + simulation "
          f"{per_single * 1e3:.1f} ms one at a time / {per_batch * 1e3:.1f} ms batched "
          f"-> {(t_road + t_metrics + per_single) / (t_road + t_metrics + per_batch):.2f}x per case")
    print("SPEEDUP batched vs one at a time (run-steps per second): "
          + ", ".join(f"{k} {v:.1f}x" for k, v in ratios.items()))
    record(__file__, rows)


if __name__ == "__main__":
    main()
