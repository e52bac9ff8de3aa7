"""Controllers: synthesis time, control-cycle time in the compiled kernel, and the closed-loop
simulation against scipy.signal.lsim of the same linear closed loop (no force limit).

    .venv/bin/python benchmarks/bench_control.py [--duration-s 20]

The lsim reference is the continuous closed loop (plant + the continuous controller before its
Tustin discretisation), so the outputs differ by the discretisation only; the difference is printed.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import scipy.signal

from chassiskit.ride import fullcar, road
from chassiskit.ride.simulation import simulate
from chassiskit.ride.timing import control_cycle_ns
from chassiskit.study.case import Case
from chassiskit.vehicle import preset

from table import record, row


def continuous_closed_loop(model, K, meas):
    """Plant with u = K(y) (continuous LTI K on the named measurements), road in, outputs out."""
    Cm, Dm = model.signal_rows(meas)
    A, B, C, D = model.A, model.B, model.C, model.D
    n, nk = A.shape[0], K.nstates
    Bu, Bw = B[:, :8], B[:, 8:]
    Dmw = Dm[:, 8:]
    Acl = np.block([[A + Bu @ K.D @ Cm, Bu @ K.C], [K.B @ Cm, K.A]])
    Bcl = np.vstack([Bw + Bu @ K.D @ Dmw, K.B @ Dmw])
    Ccl = np.hstack([C + D[:, :8] @ K.D @ Cm, D[:, :8] @ K.C])
    Dcl = D[:, 8:] + D[:, :8] @ K.D @ Dmw
    return scipy.signal.StateSpace(Acl, Bcl, Ccl, Dcl)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration-s", type=float, default=20.0)
    a = ap.parse_args()
    car = preset("wu2014")
    model = fullcar.state_space(car)
    w = road.generate(road.RoadSpec(duration_s=a.duration_s, dt_s=0.001, seed=1), car.wheelbase)
    print(f"wu2014, class D/A road, {w.t.size} steps of 1 ms")
    print(f"{'scheme':14s} {'synthesis [s]':>14s} {'cycle [ns]':>11s} {'kernel sim [ms]':>16s} {'lsim [ms]':>10s} {'ratio':>7s} {'max|dy|/max|y|':>15s}")
    rows = []
    for name in ("skyhook", "lqr", "hinf", "hierarchical"):
        opts = {}  # the default hierarchical law (H-inf x8, robust designs) is stable without the force limit
        case = Case(car, name, wheel_input=w, force_limit=np.inf, controller_options=opts)
        t0 = time.perf_counter()
        law, _ = case.law(model, w.dt)
        synth = law.info.get("synthesis_s", time.perf_counter() - t0)
        cycle = control_cycle_ns(law, model, np.inf)  # the generated law (the C export writes no unlimited force)
        simulate(model, w, law, force_limit=np.inf, start="rest")  # compiled
        t0 = time.perf_counter()
        res = simulate(model, w, law, force_limit=np.inf, start="rest")  # lsim starts at rest too
        t_k = time.perf_counter() - t0
        t_l, err = float("nan"), float("nan")
        if name in ("lqr", "hinf"):
            import control

            if name == "lqr":
                from chassiskit.ride.control.lqr import fullcar_gain

                Kg = fullcar_gain(car)
                meas = [f"xi_{d}" for d in fullcar.DOF] + [f"{d}_dot" for d in fullcar.DOF]
                K = control.ss(np.zeros((0, 0)), np.zeros((0, len(meas))), np.zeros((8, 0)), -Kg)
            else:
                from chassiskit.ride.control.centralized import MEASUREMENTS, design

                K, meas = design(car).controller, list(MEASUREMENTS)
            sys = continuous_closed_loop(model, K, meas)
            t0 = time.perf_counter()
            _, y, _ = scipy.signal.lsim(sys, w.r, w.t)
            t_l = time.perf_counter() - t0
            acc = slice(0, 6)
            err = float(np.max(np.abs(res.y[:, acc] - y[:, acc]).max(0) / np.abs(y[:, acc]).max(0)))
        print(f"{name:14s} {synth:14.2f} {cycle:11.0f} {t_k * 1e3:16.1f} {t_l * 1e3:10.1f} {t_l / t_k:7.1f} {err:15.2e}")
        if name in ("lqr", "hinf"):
            rows.append(row(f"closed loop with {name}, {w.t.size:,} steps of 1 ms", f"{t_k * 1e3:.0f} ms",
                            f"scipy.signal.lsim of the linear closed loop {t_l * 1e3:.0f} ms", t_l / t_k))
    record(__file__, rows)


if __name__ == "__main__":
    main()
