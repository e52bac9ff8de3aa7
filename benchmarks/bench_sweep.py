"""A sweep through the CLI against lsim on the same cases one after another.

    .venv/bin/python benchmarks/bench_sweep.py [--cases 200] [--duration-s 10] [--workers 2] [--rounds 2]

Contenders, alternated round by round in one run (best round of each kept):

* ``chassiskit sweep SPEC --out DIR --workers 2``: passive car, class D, seeds 1..N, each case
  ``--duration-s`` at 1 ms, a fresh process each time: start-up, the loopback Dask cluster,
  road synthesis, the batched kernel, metrics and the Parquet results all included; the same
  sweep of 2 cases gives the fixed cost, so the marginal cost per case is printed too;
* ``scipy.signal.lsim`` alone on each of the same N roads (pre-generated, not timed), one after
  another in this process: no road, no metrics, nothing written.

Prints the times and the ratios (lsim / sweep) of the best rounds, the median and range of the
rounds' own ratios, per case also per worker (the sweep runs on ``--workers`` cores, lsim on one).
lsim's cost per 10 s case (~57 ms, ~5.7 us/step) is above its per-step
cost on long records (bench_cli, ~3.8 us/step): its fixed cost per call.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy.signal

from chassiskit.ride import fullcar, road
from chassiskit.vehicle import preset

from table import record, row

BIN = Path(sys.executable).with_name("chassiskit")


def spec_text(n: int, duration_s: float) -> str:
    return (f'controller = "passive"\nroad_class = "D"\nduration_s = {duration_s}\n'
            f"[grid]\nseed = {{ start = 1, stop = {n + 1} }}\n")


def sweep(folder: Path, spec: Path, workers: int) -> float:
    shutil.rmtree(folder, ignore_errors=True)
    t0 = time.perf_counter()
    out = subprocess.run([str(BIN), "sweep", str(spec), "--out", str(folder), "--workers", str(workers), "--no-progress",
                          "--json"], check=True, capture_output=True, text=True).stdout
    t = time.perf_counter() - t0
    report = json.loads(out)
    if report.get("ok") != report.get("cases"):
        raise SystemExit(f"sweep failed: {report}")
    return t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--duration-s", type=float, default=10.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=2)
    a = ap.parse_args()
    car = preset("wu2014")
    ss = fullcar.state_space(car)
    sys_sp = scipy.signal.StateSpace(ss.A, ss.B[:, 8:], ss.C, ss.D[:, 8:])
    roads = [road.generate(road.RoadSpec(road_class="D", duration_s=a.duration_s, seed=s), car.wheelbase)
             for s in range(1, a.cases + 1)]
    inputs = [(np.ascontiguousarray(w.r), w.t) for w in roads]
    del roads
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        big, small = tmp / "big.toml", tmp / "small.toml"
        big.write_text(spec_text(a.cases, a.duration_s))
        small.write_text(spec_text(2, a.duration_s))
        sweep(tmp / "warm", small, a.workers)  # disk caches (numba's, the interpreter's)
        rounds = {"sweep": [], "sweep2": [], "lsim": []}
        for _ in range(a.rounds):
            rounds["sweep"].append(sweep(tmp / "out", big, a.workers))
            rounds["sweep2"].append(sweep(tmp / "out2", small, a.workers))
            t0 = time.perf_counter()
            for r, t in inputs:
                scipy.signal.lsim(sys_sp, r, t)
            rounds["lsim"].append(time.perf_counter() - t0)
    best = {k: min(v) for k, v in rounds.items()}
    n = a.cases
    per_case = (best["sweep"] - best["sweep2"]) / (n - 2)
    print(f"{n} passive cases of {a.duration_s:g} s at 1 ms, {a.workers} local workers, best of {a.rounds} rounds "
          f"(load {os.getloadavg()[0]:.1f})")
    print(f"  chassiskit sweep: {best['sweep']:.2f} s wall (2 cases: {best['sweep2']:.2f} s, the fixed cost); "
          f"marginal {per_case * 1e3:.1f} ms per case")
    print(f"  scipy.signal.lsim one after another: {best['lsim']:.2f} s, {best['lsim'] / n * 1e3:.1f} ms per case")
    ratios = [lsim / sw for lsim, sw in zip(rounds["lsim"], rounds["sweep"])]
    print(f"  rounds, sweep: {' '.join(f'{x:.2f}' for x in rounds['sweep'])} s; lsim: "
          f"{' '.join(f'{x:.2f}' for x in rounds['lsim'])} s; per-round ratio median {np.median(ratios):.2f}x "
          f"({min(ratios):.2f}-{max(ratios):.2f}x)")
    print(f"RATIO lsim / sweep: {best['lsim'] / best['sweep']:.2f}x with start-up, best rounds; "
          f"per case, start-up excluded: {best['lsim'] / n / per_case:.2f}x on {a.workers} workers, "
          f"{best['lsim'] / n / per_case / a.workers:.2f}x per worker (lsim runs on one core)")
    record(__file__, [row(f"{n} passive cases of {a.duration_s:g} s on {a.workers} workers, start-up included",
                          f"{best['sweep']:.2f} s", f"scipy.signal.lsim case after case {best['lsim']:.2f} s",
                          float(np.median(ratios)))])


if __name__ == "__main__":
    main()
