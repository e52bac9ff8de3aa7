"""A long road file read, against the same road generated in memory and against pandas.read_csv.

    .venv/bin/python benchmarks/bench_road_file.py [--rounds 3] [--duration-s 2000]

The road: ``road generate --duration-s 2000`` (2,000,001 rows of ``t_s, zr_1..4, yr_1..4`` at 1 ms,
259 MB). Contenders, alternated round by round (best round of each kept):

* in this process: :func:`chassiskit.ride.road.read_wheel_input` on the file (every rule checked),
  :func:`chassiskit.ride.road.generate` of the same road, and ``pandas.read_csv`` of the file
  (numbers only, no rule checked: what a user's script would call);
* through the CLI, each a fresh process: ``ride simulate --road FILE --json`` and
  ``ride simulate --road-class D --duration-s 2000 --json`` (the same road generated), with their
  peak memory.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from chassiskit.ride import road
from chassiskit.vehicle import preset

from table import record, row

BIN = Path(sys.executable).with_name("chassiskit")


def wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def peak_rss_mb(cmd: list[str]) -> float:
    """Peak resident memory of ``cmd`` [MB] (a child of its own)."""
    code = ("import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL); "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code, *cmd], check=True, capture_output=True, text=True).stdout
    return int(out.split()[-1]) / 1024.0


def best_of(fn, best: float) -> float:
    t0 = time.perf_counter()
    fn()
    return min(best, time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--duration-s", type=float, default=2000.0)
    a = ap.parse_args()
    import pandas as pd

    car = preset("wu2014")
    spec = road.RoadSpec(duration_s=a.duration_s, seed=1)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "road.csv"
        w = road.generate(spec, car.wheelbase)
        w.to_csv(path)
        rows, size_mb = w.t.size, path.stat().st_size / 1e6
        del w
        file_cmd = [str(BIN), "ride", "simulate", "--road", str(path), "--json"]
        gen_cmd = [str(BIN), "ride", "simulate", "--road-class", "D", "--duration-s", f"{a.duration_s:g}", "--json"]
        road.read_wheel_input(path)  # the compiled number pass loaded from numba's cache, as in any later run
        wall(gen_cmd)
        inf = float("inf")
        best = dict(read=inf, generate=inf, pandas=inf, cli_file=inf, cli_gen=inf)
        for _ in range(a.rounds):
            best["read"] = best_of(lambda: road.read_wheel_input(path), best["read"])
            best["generate"] = best_of(lambda: road.generate(spec, car.wheelbase), best["generate"])
            best["pandas"] = best_of(lambda: pd.read_csv(path).to_numpy(), best["pandas"])
            best["cli_file"] = min(best["cli_file"], wall(file_cmd))
            best["cli_gen"] = min(best["cli_gen"], wall(gen_cmd))
        mem_file, mem_gen = peak_rss_mb(file_cmd), peak_rss_mb(gen_cmd)
    print(f"road file of {rows:,} rows ({size_mb:.0f} MB), {a.rounds} rounds (load {os.getloadavg()[0]:.1f}), best of each:")
    print(f"  read_wheel_input {best['read']:.2f} s; the same road generated {best['generate']:.2f} s; "
          f"pandas.read_csv (no checks) {best['pandas']:.2f} s")
    print(f"  ride simulate --road FILE {best['cli_file']:.2f} s ({mem_file:.0f} MB peak); "
          f"--road-class D generated {best['cli_gen']:.2f} s ({mem_gen:.0f} MB peak)")
    record(__file__, [
        row(f"road file of {rows:,} rows read, every rule checked", f"{best['read']:.2f} s",
            f"pandas.read_csv, no checks {best['pandas']:.2f} s", best["pandas"] / best["read"]),
        row(f"ride simulate --road FILE ({rows:,} rows) through the CLI, {mem_file:.0f} MB peak", f"{best['cli_file']:.2f} s",
            f"the same road generated (--road-class D) {best['cli_gen']:.2f} s, {mem_gen:.0f} MB",
            best["cli_gen"] / best["cli_file"]),
    ])


if __name__ == "__main__":
    main()
