"""End to end through the CLI: a ride simulation's marginal cost per step, and start-up, against lsim.

    .venv/bin/python benchmarks/bench_cli.py [--rounds 3]

Contenders, alternated round by round in one run (best round of each kept):

* ``chassiskit ride simulate --road-class D --duration-s 630 --json`` minus the same for 30 s, each
  a fresh process: the marginal cost of 600 s of road (600,000 steps of 1 ms), road synthesis,
  simulation, ISO 2631 and channel metrics and the JSON included, start-up excluded;
* ``scipy.signal.lsim`` alone on the same passive 14-DOF system (28 states, 8 road inputs, 22
  outputs) and the same 600 s road, (a) warm: in this process, its second and later calls,
  (b) cold: its first call in a fresh process, whose memory is new to it as the CLI's is (a fresh
  process pays ~2-3 ms per MB of memory it grows by, so the cold figure is what a
  user's script meets);
* ``chassiskit --help`` (start-up alone).

Prints the times, the ratios (lsim / marginal CLI cost) and the CLI's peak memory.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import scipy.signal

from chassiskit.ride import fullcar, road
from chassiskit.vehicle import preset

from table import record, row

BIN = Path(sys.executable).with_name("chassiskit")
STEPS = 600_000

LSIM_COLD = """
import sys, time, numpy as np, scipy.signal
from chassiskit.ride import fullcar, road
from chassiskit.vehicle import preset
car = preset("wu2014"); ss = fullcar.state_space(car)
w = road.generate(road.RoadSpec(duration_s=600.0, dt_s=0.001, seed=1), car.wheelbase)
r, t = np.ascontiguousarray(w.r), w.t.copy(); del w
sp = scipy.signal.StateSpace(ss.A, ss.B[:, 8:], ss.C, ss.D[:, 8:])
t0 = time.perf_counter(); scipy.signal.lsim(sp, r, t); print(time.perf_counter() - t0)
"""


def wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def cli(duration_s: float) -> list[str]:
    return [str(BIN), "ride", "simulate", "--road-class", "D", "--duration-s", f"{duration_s:g}", "--json"]


def peak_rss_mb(cmd: list[str]) -> float:
    """Peak resident memory of ``cmd`` [MB] (a child of its own, so no other child's peak counts)."""
    code = ("import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL); "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code, *cmd], check=True, capture_output=True, text=True).stdout
    return int(out.split()[-1]) / 1024.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    car = preset("wu2014")
    ss = fullcar.state_space(car)
    w = road.generate(road.RoadSpec(duration_s=STEPS * 1e-3, dt_s=1e-3, seed=1), car.wheelbase)
    sys_sp = scipy.signal.StateSpace(ss.A, ss.B[:, 8:], ss.C, ss.D[:, 8:])
    r, t = np.ascontiguousarray(w.r), w.t
    scipy.signal.lsim(sys_sp, r[:1000], t[:1000])
    wall(cli(30))  # warm the disk caches (numba's, the interpreter's)
    best = {k: np.inf for k in ("cli30", "cli630", "lsim_warm", "lsim_cold", "help")}
    rounds = []  # each round's own marginal (630 s run minus the 30 s run just before it)
    for _ in range(a.rounds):
        t30, t630 = wall(cli(30)), wall(cli(630))
        rounds.append(t630 - t30)
        best["cli30"] = min(best["cli30"], t30)
        best["cli630"] = min(best["cli630"], t630)
        t0 = time.perf_counter()
        scipy.signal.lsim(sys_sp, r, t)
        best["lsim_warm"] = min(best["lsim_warm"], time.perf_counter() - t0)
        out = subprocess.run([sys.executable, "-c", LSIM_COLD], check=True, capture_output=True, text=True).stdout
        best["lsim_cold"] = min(best["lsim_cold"], float(out.split()[-1]))
        for _ in range(3):
            best["help"] = min(best["help"], wall([str(BIN), "--help"]))
    marginal = best["cli630"] - best["cli30"]
    med, lo, hi = float(np.median(rounds)), min(rounds), max(rounds)
    ns = lambda s: s / STEPS * 1e9
    print(f"ride simulate through the CLI, passive, class D, 1 ms, {a.rounds} rounds (load {os.getloadavg()[0]:.1f})")
    print(f"  30 s run {best['cli30']:.2f} s, 630 s run {best['cli630']:.2f} s (best of each): marginal {marginal:.2f} s, "
          f"{ns(marginal):.0f} ns/step; per round {ns(med):.0f} ns/step median ({ns(lo):.0f}-{ns(hi):.0f}) "
          f"(peak memory {peak_rss_mb(cli(30)):.0f} / {peak_rss_mb(cli(630)):.0f} MB)")
    print(f"  scipy.signal.lsim, 600 s: warm {best['lsim_warm']:.2f} s ({ns(best['lsim_warm']):.0f} ns/step), "
          f"cold (first call, fresh process) {best['lsim_cold']:.2f} s ({ns(best['lsim_cold']):.0f} ns/step)")
    print(f"RATIO lsim / CLI marginal: best of each warm {best['lsim_warm'] / marginal:.2f}x, cold "
          f"{best['lsim_cold'] / marginal:.2f}x; per-round median warm {best['lsim_warm'] / med:.2f}x, cold "
          f"{best['lsim_cold'] / med:.2f}x")
    print(f"chassiskit --help: {best['help']:.3f} s")
    print(json.dumps({k: round(v, 4) for k, v in best.items()}))
    record(__file__, [row("ride simulate through the CLI, 600 000 steps (630 s run minus 30 s run)",
                          f"{ns(marginal):.0f} ns/step", f"scipy.signal.lsim {ns(best['lsim_warm']):.0f} ns/step",
                          best['lsim_warm'] / marginal)])


if __name__ == "__main__":
    main()
