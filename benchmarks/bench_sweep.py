"""A sweep through the CLI against ``scipy.signal.lsim`` on the same cases one after another.

    .venv/bin/python benchmarks/bench_sweep.py [--cases 2000] [--duration-s 10] [--workers 2] [--rounds 3]
                                               [--lsim-cases 200] [--lqr-cases 200] [--quick]

Part 1, passive car, alternated round by round in one run:

* ``chassiskit sweep SPEC --out DIR --workers 2``: class D roads, seeds 1..N, each case ``--duration-s`` at
  1 ms, a fresh process each round: start-up, the loopback Dask cluster and its workers' start, road
  synthesis, the batched kernel, metrics and the Parquet results all included;
* ``scipy.signal.lsim`` alone on the same roads (made beforehand, not timed), one case after another in
  this process, on one core: no road, no metrics, nothing written. lsim's cost per case does not depend
  on the road, so it is timed on the first ``--lsim-cases`` roads and scaled to N (the output says so).

Each round prints both times and their ratio (lsim / sweep); the verdict is the median of the rounds'
ratios (asked: at least 15x at 2,000 cases of 10 s on 2 workers).

Part 2: sweeps of ``--lqr-cases`` cases with the LQR law and with the passive car (the same roads),
alternated; the verdict is the median of the rounds' ratios LQR / passive (asked: at most 2x).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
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

#: Asked of the sweep at 2,000 cases, start-up included: lsim's time over the sweep's, at least.
MIN_LSIM_RATIO = 15.0
#: Asked of a sweep of the LQR law: its time over the passive car's, at most.
MAX_LQR_RATIO = 2.0


def spec_text(n: int, duration_s: float, controller: str) -> str:
    return (f'controller = "{controller}"\nroad_class = "D"\nduration_s = {duration_s}\n'
            f"[grid]\nseed = {{ start = 1, stop = {n + 1} }}\n")


def sweep(folder: Path, spec: Path, workers: int) -> float:
    """Wall time of ``chassiskit sweep SPEC`` in a fresh process [s]; every case must be ok."""
    shutil.rmtree(folder, ignore_errors=True)
    t0 = time.perf_counter()
    done = subprocess.run([str(BIN), "sweep", str(spec), "--out", str(folder), "--workers", str(workers),
                           "--no-progress", "--json"], capture_output=True, text=True)
    t = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"sweep failed ({done.returncode}): {done.stderr.strip()}")
    report = json.loads(done.stdout)
    if report.get("ok") != report.get("cases"):
        raise SystemExit(f"sweep failed: {report}")
    return t


def lsim_inputs(n: int, duration_s: float):
    """The wheel inputs of seeds 1..n and the state space lsim runs (road inputs only)."""
    car = preset("wu2014")
    ss = fullcar.state_space(car)
    system = scipy.signal.StateSpace(ss.A, ss.B[:, 8:], ss.C, ss.D[:, 8:])
    roads = [road.generate(road.RoadSpec(road_class="D", duration_s=duration_s, seed=s), car.wheelbase)
             for s in range(1, n + 1)]
    return system, [(np.ascontiguousarray(w.r), w.t) for w in roads]


def lsim_time(system, inputs) -> float:
    t0 = time.perf_counter()
    for r, t in inputs:
        scipy.signal.lsim(system, r, t)
    return time.perf_counter() - t0


def part_lsim(tmp: Path, a) -> float:
    n, m = a.cases, min(a.lsim_cases, a.cases)
    system, inputs = lsim_inputs(m, a.duration_s)
    spec = tmp / "passive.toml"
    spec.write_text(spec_text(n, a.duration_s, "passive"))
    print(f"part 1: {n} passive cases of {a.duration_s:g} s at 1 ms, {a.workers} local workers, start-up included; "
          f"lsim timed on {m} of the {n} cases, scaled by {n / m:g}")
    ratios = []
    for i in range(a.rounds):
        t_sweep = sweep(tmp / "out", spec, a.workers)
        t_lsim = lsim_time(system, inputs) * n / m
        ratios.append(t_lsim / t_sweep)
        print(f"  round {i + 1}: sweep {t_sweep:6.2f} s, lsim {t_lsim:7.2f} s ({t_lsim / n * 1e3:.1f} ms per case): "
              f"{ratios[-1]:.2f}x  (load {os.getloadavg()[0]:.1f})", flush=True)
    ratio = statistics.median(ratios)
    verdict = ("a short check: the target applies at 2,000 cases" if a.quick else
               f"{'meets' if ratio >= MIN_LSIM_RATIO else 'misses'} >= {MIN_LSIM_RATIO:g}x")
    print(f"RATIO lsim / sweep: median {ratio:.2f}x of {a.rounds} rounds ({verdict})")
    return ratio


def part_lqr(tmp: Path, a) -> float:
    n = a.lqr_cases
    specs = {}
    for controller in ("lqr", "passive"):
        specs[controller] = tmp / f"{controller}-{n}.toml"
        specs[controller].write_text(spec_text(n, a.duration_s, controller))
    print(f"part 2: {n} cases of {a.duration_s:g} s, LQR law against the passive car, {a.workers} local workers, "
          "start-up included")
    ratios = []
    for i in range(a.rounds):
        order = ("lqr", "passive") if i % 2 == 0 else ("passive", "lqr")
        t = {c: sweep(tmp / f"out-{c}", specs[c], a.workers) for c in order}
        ratios.append(t["lqr"] / t["passive"])
        print(f"  round {i + 1}: LQR {t['lqr']:6.2f} s, passive {t['passive']:6.2f} s: {ratios[-1]:.2f}x  "
              f"(load {os.getloadavg()[0]:.1f})", flush=True)
    ratio = statistics.median(ratios)
    verdict = ("a short check: the target applies at 200 cases" if a.quick else
               f"{'meets' if ratio <= MAX_LQR_RATIO else 'misses'} <= {MAX_LQR_RATIO:g}x")
    print(f"RATIO LQR / passive: median {ratio:.2f}x of {a.rounds} rounds ({verdict})")
    return ratio


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=2000, help="passive cases of part 1")
    ap.add_argument("--duration-s", type=float, default=10.0, help="road length of each case [s]")
    ap.add_argument("--workers", type=int, default=2, help="local Dask workers")
    ap.add_argument("--rounds", type=int, default=3, help="alternated rounds of each part")
    ap.add_argument("--lsim-cases", type=int, default=200, help="cases lsim is timed on (scaled to --cases)")
    ap.add_argument("--lqr-cases", type=int, default=200, help="cases of each sweep of part 2 (0: no part 2)")
    ap.add_argument("--quick", action="store_true", help="a short check: 200 cases, lsim on 50, part 2 on 50, 1 round")
    a = ap.parse_args()
    if a.quick:
        a.cases, a.lsim_cases, a.lqr_cases, a.rounds = 200, 50, 50, 1
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        warm = tmp / "warm.toml"
        for controller in ("passive", "lqr"):  # disk caches (numba's, the interpreter's) before any timing
            warm.write_text(spec_text(2, a.duration_s, controller))
            sweep(tmp / "warm", warm, a.workers)
        ratio = part_lsim(tmp, a)
        rows = [row(f"sweep of {a.cases} passive cases of {a.duration_s:g} s, {a.workers} workers, start-up included",
                    "chassiskit sweep", "scipy.signal.lsim case after case", ratio)]
        if a.lqr_cases > 0:
            rows.append(row(f"sweep of {a.lqr_cases} LQR cases against {a.lqr_cases} passive (cost ratio, <= 2 asked)",
                            "LQR sweep", "passive sweep", part_lqr(tmp, a)))
    if not a.quick:
        record(__file__, rows)


if __name__ == "__main__":
    main()
