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
        "hierarchical (default: H-inf x8, body-equation upper level)": hierarchical.law(car, dt),
        "hierarchical, H-inf vertical + skyhook lateral": hierarchical.law(car, dt, strategy="hinf,hinf,hinf,hinf,skyhook,skyhook,skyhook,skyhook"),
        "hierarchical, H-inf x8, upper level off": hierarchical.law(car, dt, upper_level="off"),
        "hierarchical, H-inf x8, paper-literal upper level": hierarchical.law(car, dt, upper_level="paper"),
    }
    best = {k: [float("inf"), float("inf")] for k in laws}
    for _ in range(a.rounds):
        for k, law in laws.items():
            best[k][0] = min(best[k][0], control_cycle_ns(law, model, repeats=5))
            best[k][1] = min(best[k][1], plant_step_ns(law, model, repeats=5))
    # The arithmetic alone, each law in the fastest form measured: the centralized law as one dense product
    # (the kernel's block evaluator), the hierarchical one as generated straight-line code (what an ECU code
    # generator emits; numba-compiled here, ~3 s); both bit-identical to the kernel's sums.
    arith = {"centralized H-inf": _block_ns(laws["centralized H-inf"], model),
             "hierarchical (default: H-inf x8, body-equation upper level)": _straight_line_ns(
                 laws["hierarchical (default: H-inf x8, body-equation upper level)"])}
    ref = best["centralized H-inf"][0]
    print(f"wu2014, 1 ms designs; best of {a.rounds} alternated rounds (each the median of 5 batches of 2000 cycles)")
    print(f"{'law':56s} {'states':>6s} {'MACs':>6s} {'law [ns]':>9s} {'plant [ns]':>10s} {'law / centralized':>18s}")
    for k, law in laws.items():
        print(f"{k:56s} {law.Ac.shape[0]:6d} {multiply_adds(law):6d} {best[k][0]:9.0f} {best[k][1]:10.0f} {best[k][0] / ref:18.3f}")
    print("paper A (Matlab 6.5, 1 GHz): hierarchical / centralized = 11.63 / 39.52 ms = 0.294")
    c, h = arith.values()
    print(f"the law's products alone, best form of each: centralized {c:.0f} ns (one dense block), hierarchical "
          f"{h:.0f} ns (straight-line code incl. the 8 x 8 allocation): ratio {h / c:.3f}")


def _block_ns(law, model, n=20000, repeats=5):
    """The kernel's block product of ``law`` alone [ns per cycle], best of ``repeats``."""
    import time

    import numba
    import numpy as np

    from chassiskit.ride.kernel import _blocks_mv
    from chassiskit.ride.simulate import _law_arrays

    la = _law_arrays(model, law, law.period_s, np.zeros((model.A.shape[0], 8)))
    nc, nm = law.Ac.shape[0], la["CmT"].shape[1]
    rng = np.random.default_rng(0)
    xc, meas = rng.normal(size=nc), rng.normal(size=nm)
    o, t, w = np.zeros(8 + nc), np.zeros(la["B"][1].size), np.zeros(la["B"][1].size + nc + nm)

    @numba.njit
    def rep(k, B, o, xc, meas, t, w):
        for _ in range(k):
            _blocks_mv(o, B, xc, meas, t, w)

    args = (la["B"], o, xc, meas, t, w)
    rep(1, *args)
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        rep(n, *args)
        best = min(best, (time.perf_counter() - t0) / n * 1e9)
    return best


def _straight_line_ns(law, n=20000, repeats=5):
    """``law``'s products (blocks, then its allocation) as generated straight-line code [ns per cycle]."""
    import time

    import numba
    import numpy as np

    from chassiskit.ride.simulate import _law_matrix, grouped

    g = grouped(law)
    M = _law_matrix(g)
    nc, nu = g.Ac.shape[0], g.Cc.shape[0]
    lines = ["def f(xc, meas, o, c):"]
    for i in range(M.shape[0]):
        terms = [f"{float(M[i, j])!r} * " + (f"xc[{j}]" if j < nc else f"meas[{j - nc}]") for j in np.flatnonzero(M[i])]
        lines.append(f"    o[{i}] = " + (" + ".join(terms) or "0.0"))
    T = np.eye(nu) if g.allocation is None else g.allocation
    for i in range(nu):
        lines.append(f"    c[{i}] = " + " + ".join(f"{float(T[i, j])!r} * o[{j}]" for j in range(nu)))
    ns = {}
    exec("\n".join(lines), ns)
    f = numba.njit(fastmath={"contract"})(ns["f"])
    rng = np.random.default_rng(0)
    xc, meas, o, c = rng.normal(size=nc), rng.normal(size=len(g.measurements)), np.zeros(M.shape[0]), np.zeros(nu)

    @numba.njit
    def rep(k, xc, meas, o, c):
        for _ in range(k):
            f(xc, meas, o, c)

    rep(1, xc, meas, o, c)
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        rep(n, xc, meas, o, c)
        best = min(best, (time.perf_counter() - t0) / n * 1e9)
    return best


if __name__ == "__main__":
    main()
