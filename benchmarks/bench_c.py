"""Every controller's step exported to C (``chassiskit ride export-c``), compiled with ``cc -O2 -std=c99``, timed.

    .venv/bin/python benchmarks/bench_c.py [--rounds 7] [--period-s 0.001]

Paper A's Fig. 5 claims one hierarchical cycle costs 0.294 of a centralized one (1.163 s vs 3.952 s
per 100 cycles, Matlab 6.5, 1 GHz). This times the code that would run on an ECU: each law's C step
(:func:`chassiskit.ride.timing.c_step_ns`'s driver: 20000 steps back to back on fixed
measurements, median of 5 batches), in double and float, beside the same law generated for numba
(:func:`chassiskit.ride.timing.control_cycle_ns`, what ``ride simulate`` reports). The
executables are compiled once and the contenders alternated round by round; the best round of each
is kept (the least disturbed by the machine's other work). Printed: ns per cycle, multiply-adds,
the C step against numba's, and the hierarchical / centralized ratio of each.
"""

from __future__ import annotations

import argparse
import os

from chassiskit.ride import fullcar, timing
from chassiskit.ride.codegen import c as export_c, compiler
from chassiskit.ride.law import multiply_adds
from chassiskit.ride.timing import control_cycle_ns
from chassiskit.study.case import build_law
from chassiskit.vehicle import preset

from table import record, row

CONTROLLERS = ("passive", "skyhook", "groundhook", "lqr", "hinf", "hierarchical")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--period-s", type=float, default=0.001)
    a = ap.parse_args()
    if compiler.find_compiler() is None:
        raise SystemExit("no C compiler (cc or $CC): nothing to time")
    car = preset("wu2014")
    model = fullcar.state_space(car)
    laws = {k: build_law(k, model, car, 0.001, {"control_period_s": a.period_s}) for k in CONTROLLERS}
    timers = {(k, p): timing.CTimer(export_c.c_code(law, precision=p)) for k, law in laws.items()
              for p in export_c.PRECISIONS}
    best = {key: float("inf") for key in [*timers, *((k, "numba") for k in laws if laws[k] is not None)]}
    for k, law in laws.items():  # compile the numba laws once (cached on disk)
        if law is not None:
            control_cycle_ns(law, model, n=1, repeats=1)
    for _ in range(a.rounds):
        for k, law in laws.items():
            for p in export_c.PRECISIONS:
                best[k, p] = min(best[k, p], timers[k, p].ns(n=20000, repeats=5))
            if law is not None:
                best[k, "numba"] = min(best[k, "numba"], control_cycle_ns(law, model, repeats=5))
    for t in timers.values():
        t.close()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"wu2014, period {a.period_s:g} s; best of {a.rounds} alternated rounds; {os.cpu_count()} cores, "
          f"load average {load:.2f}; compiler {compiler.find_compiler()} {' '.join(export_c.CFLAGS)}")
    print(f"{'controller':14s} {'states':>6s} {'MACs':>5s} {'C double [ns]':>13s} {'C float [ns]':>12s} "
          f"{'numba [ns]':>10s} {'C/numba':>7s}")
    for k, law in laws.items():
        nb = best.get((k, "numba"), float("nan"))
        print(f"{k:14s} {0 if law is None else law.Ac.shape[0]:6d} {0 if law is None else multiply_adds(law):5d} "
              f"{best[k, 'double']:13.1f} {best[k, 'float']:12.1f} {nb:10.1f} {best[k, 'double'] / nb:7.3f}")
    r = lambda col: best["hierarchical", col] / best["hinf", col]  # noqa: E731
    print(f"hierarchical / centralized: C double {r('double'):.3f}, C float {r('float'):.3f}, numba {r('numba'):.3f}, "
          f"multiply-adds {multiply_adds(laws['hierarchical']) / multiply_adds(laws['hinf']):.3f}; "
          "paper A (Matlab 6.5, 1 GHz): 11.63 / 39.52 ms = 0.294")
    record(__file__, [row("one control cycle exported to C (double), hierarchical against centralized "
                          "(paper A: 3.40x)", f"{best['hierarchical', 'double']:.0f} ns",
                          f"centralized {best['hinf', 'double']:.0f} ns", 1.0 / r('double'))])


if __name__ == "__main__":
    main()
