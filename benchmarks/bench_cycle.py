"""One control cycle of paper A's two schemes, side by side: the law alone, the plant's share, multiply-adds.

    .venv/bin/python benchmarks/bench_cycle.py [--rounds 7]

Paper A's Fig. 5 claims one hierarchical cycle costs 0.29 of a centralized one (1.163 s vs 3.952 s per
100 cycles, Matlab 6.5, 1 GHz). Here the contenders are timed in one process, alternated round by
round, and the best round of each is kept (the least disturbed by the machine's other work):

* ``control_cycle_ns``: the law itself in the compiled kernel, measurements in, commands out
  (:func:`chassiskit.ride.control.laws.control_cycle_ns`);
* ``plant_step_ns``: forming the law's measurements from the plant state, common bookkeeping
  (:func:`chassiskit.ride.control.laws.plant_step_ns`);
* ``MACs``: the law's nonzero multiply-adds per cycle (:func:`chassiskit.ride.control.laws.multiply_adds`);
  the paper-literal upper level adds its 5x5 solve and trigonometry, not counted there.
"""

from __future__ import annotations

import argparse

from chassiskit.ride import fullcar
from chassiskit.ride.control import centralized, hierarchical
from chassiskit.ride.control.laws import control_cycle_ns, multiply_adds, plant_step_ns
from chassiskit.vehicle import preset


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=7)
    a = ap.parse_args()
    car = preset("wu2014")
    model = fullcar.state_space(car)
    dt = 0.001
    laws = {
        "centralized H-inf": centralized.law(car, dt),
        "hierarchical (default: H-inf x8, reference upper level)": hierarchical.law(car, dt),
        "hierarchical, H-inf vertical + skyhook lateral": hierarchical.law(car, dt, strategy="hinf,hinf,hinf,hinf,skyhook,skyhook,skyhook,skyhook"),
        "hierarchical, H-inf x8, upper level off": hierarchical.law(car, dt, upper_level="off"),
        "hierarchical, H-inf x8, paper-literal upper level": hierarchical.law(car, dt, upper_level="paper"),
    }
    best = {k: [float("inf"), float("inf")] for k in laws}
    for _ in range(a.rounds):
        for k, law in laws.items():
            best[k][0] = min(best[k][0], control_cycle_ns(law, model, repeats=5))
            best[k][1] = min(best[k][1], plant_step_ns(law, model, repeats=5))
    ref = best["centralized H-inf"][0]
    print(f"wu2014, 1 ms designs; best of {a.rounds} alternated rounds (each the median of 5 batches of 2000 cycles)")
    print(f"{'law':56s} {'states':>6s} {'MACs':>6s} {'law [ns]':>9s} {'plant [ns]':>10s} {'law / centralized':>18s}")
    for k, law in laws.items():
        print(f"{k:56s} {law.Ac.shape[0]:6d} {multiply_adds(law):6d} {best[k][0]:9.0f} {best[k][1]:10.0f} {best[k][0] / ref:18.3f}")
    print("paper A (Matlab 6.5, 1 GHz): hierarchical / centralized = 11.63 / 39.52 ms = 0.294")


if __name__ == "__main__":
    main()
