"""One control cycle of paper A's two schemes, side by side: the law alone, the kernel's cost, the plant's share.

    .venv/bin/python benchmarks/bench_cycle.py [--rounds 7]

Paper A's Fig. 5 claims one hierarchical cycle costs 0.29 of a centralized one (1.163 s vs 3.952 s per
100 cycles, Matlab 6.5, 1 GHz). Here the contenders are timed in one process, alternated round by
round, and the best round of each is kept (the least disturbed by the machine's other work):

* ``law``: the law itself, generated as code with its coefficients in it and compiled on its own,
  measurements in, commands out (:func:`chassiskit.ride.timing.control_cycle_ns`; what an ECU's
  generated code runs; its commands equal the kernel's bit for bit);
* ``kernel``: the same cycle as the simulation kernel runs it, through its generic block product
  (:func:`chassiskit.ride.timing.kernel_cycle_ns`);
* ``plant``: forming the law's measurements from the plant state, common bookkeeping
  (:func:`chassiskit.ride.timing.plant_step_ns`);
* ``MACs``: the law's nonzero multiply-adds per cycle, its allocation's included
  (:func:`chassiskit.ride.law.multiply_adds`); the paper-literal upper level adds its 5x5
  solve and trigonometry, not counted there.
"""

from __future__ import annotations

import argparse

from chassiskit.ride import fullcar
from chassiskit.ride.control import centralized, hierarchical
from chassiskit.ride.law import multiply_adds
from chassiskit.ride.timing import control_cycle_ns, kernel_cycle_ns, plant_step_ns
from chassiskit.vehicle import preset

from table import record, row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=7)
    a = ap.parse_args()
    car = preset("wu2014")
    model = fullcar.state_space(car)
    dt = 0.001
    laws = {
        "centralized H-inf": centralized.law(car, dt),
        "hierarchical (default: H-inf x8, body-equation upper level)": hierarchical.law(car, dt),
        "hierarchical, H-inf vertical + skyhook lateral": hierarchical.law(car, dt, strategy="hinf,hinf,hinf,hinf,skyhook,skyhook,skyhook,skyhook"),
        "hierarchical, H-inf x8, upper level off": hierarchical.law(car, dt, upper_level="off"),
        "hierarchical, H-inf x8, paper-literal upper level": hierarchical.law(car, dt, upper_level="printed_equations"),
    }
    timers = (control_cycle_ns, kernel_cycle_ns, plant_step_ns)
    best = {k: [float("inf")] * len(timers) for k in laws}
    for law in laws.values():  # compile (the generated laws: seconds each, then cached on disk)
        control_cycle_ns(law, model, n=1, repeats=1)
    for _ in range(a.rounds):
        for k, law in laws.items():
            for i, timer in enumerate(timers):
                best[k][i] = min(best[k][i], timer(law, model, repeats=5))
    ref, ref_k = best["centralized H-inf"][0], best["centralized H-inf"][1]
    print(f"wu2014, 1 ms designs; best of {a.rounds} alternated rounds (each the median of 5 batches of 2000 cycles)")
    print(f"{'law':60s} {'states':>6s} {'MACs':>5s} {'law [ns]':>9s} {'ratio':>6s} {'kernel [ns]':>11s} {'ratio':>6s} "
          f"{'plant [ns]':>10s}")
    for k, law in laws.items():
        c, kc, p = best[k]
        print(f"{k:60s} {law.Ac.shape[0]:6d} {multiply_adds(law):5d} {c:9.0f} {c / ref:6.3f} {kc:11.0f} {kc / ref_k:6.3f} {p:10.0f}")
    print("paper A (Matlab 6.5, 1 GHz): hierarchical / centralized = 11.63 / 39.52 ms = 0.294")
    hier = best["hierarchical (default: H-inf x8, body-equation upper level)"][0]
    record(__file__, [row("one control cycle, paper A's hierarchical scheme against the centralized H-inf law "
                          "(generated law; paper A: 3.40x)", f"{hier:.0f} ns", f"centralized {ref:.0f} ns", ref / hier)])


if __name__ == "__main__":
    main()
