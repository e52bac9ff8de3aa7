"""Passive 14-DOF simulation: chassiskit's compiled kernel vs scipy.signal.lsim and control.forced_response.

All three run the same exported continuous system (28 states, 8 road inputs, 22 outputs) on the
same road, with the same input interpretation (linear interpolation between samples), in one
process. Prints wall times, ns per step, the ratios, and the largest output difference. Then the
same car with nonlinear elements (a digressive damper curve, bump and rebound stops, tyre lift-off)
through the nonlinear kernel, passive and with skyhook on a 10 Hz actuator, beside the linear car's
cost per step and lsim's.

    .venv/bin/python benchmarks/bench_simulate.py [--steps 60000] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

import control
import numpy as np
import scipy.signal

from chassiskit.ride import fullcar, road
from chassiskit.ride.simulation import simulate
from chassiskit.vehicle import preset

from table import record, row


def best_of(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=60_000)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    car = preset("wu2014")
    ss = fullcar.state_space(car)
    dt = 0.001
    w = road.generate(road.RoadSpec(duration_s=(a.steps - 1) * dt, dt_s=dt, seed=1), car.wheelbase)
    n = w.t.size
    simulate(ss, w, start="rest")  # compile (cached on disk after the first run)
    t_ck, res = best_of(lambda: simulate(ss, w, start="rest"), a.repeat)
    sys_sp = scipy.signal.StateSpace(ss.A, ss.B[:, 8:], ss.C, ss.D[:, 8:])
    t_lsim, (_, y_lsim, _) = best_of(lambda: scipy.signal.lsim(sys_sp, w.r, w.t), a.repeat)
    sys_ct = control.ss(ss.A, ss.B[:, 8:], ss.C, ss.D[:, 8:])
    t_ctl, r_ctl = best_of(lambda: control.forced_response(sys_ct, w.t, w.r.T), a.repeat)
    y_ctl = np.asarray(r_ctl.outputs).T  # python-control: (n_out, n)
    t_np, _ = best_of(lambda: simulate(ss, w, start="rest", kernel="numpy"), 1)
    acc = slice(0, 14)
    scale = np.abs(y_lsim[:, acc]).max(axis=0)
    print(f"passive 14-DOF, {n} steps of {dt} s, best of {a.repeat} (whole call: discretisation + stepping + outputs)")
    for name, t in (("chassiskit (numba kernel)", t_ck), ("chassiskit (NumPy twin)", t_np),
                    ("scipy.signal.lsim", t_lsim), ("control.forced_response", t_ctl)):
        print(f"  {name:28s} {t * 1e3:9.1f} ms  {t / n * 1e9:8.0f} ns/step  ratio to kernel {t / t_ck:6.1f}x")
    print(f"  max |difference| / max |y| vs lsim:             {np.max(np.abs(res.y[:, acc] - y_lsim[:, acc]).max(0) / scale):.2e}")
    print(f"  max |difference| / max |y| vs forced_response:  {np.max(np.abs(res.y[:, acc] - y_ctl[:, acc]).max(0) / scale):.2e}")
    print(f"SPEEDUP kernel vs scipy.signal.lsim: {t_lsim / t_ck:.1f}x; vs control.forced_response: {t_ctl / t_ck:.1f}x")
    # the nonlinear car: the same linear plant plus the elements' forces each step
    from chassiskit.ride.control.semiactive import skyhook

    curve = {"velocity_m_s": [-1.0, -0.3, 0.0, 0.1, 1.0], "force_n": [-1100.0, -500.0, 0.0, 250.0, 1900.0]}
    nl_car = car.replace(damper_curve_z=curve, bump_stop_clearance_m=0.035, bump_stop_stiffness=8e4,
                         bump_stop_stiffness_cubic=2e7, rebound_stop_clearance_m=0.04, rebound_stop_stiffness=6e4,
                         tire_lift_off=True)
    nl_ss = fullcar.state_space(nl_car)
    act_ss = fullcar.state_space(nl_car.replace(actuator_bandwidth_hz=10.0))
    law = skyhook(dt)
    simulate(nl_ss, w, start="rest")
    simulate(act_ss, w, law, start="rest")
    simulate(ss, w, law, start="rest")
    t_nl, _ = best_of(lambda: simulate(nl_ss, w, start="rest"), a.repeat)
    t_sky, _ = best_of(lambda: simulate(ss, w, law, start="rest"), a.repeat)
    t_nl_sky, _ = best_of(lambda: simulate(act_ss, w, law, start="rest"), a.repeat)
    print("nonlinear car (damper curve, bump and rebound stops, tyre lift-off), same road:")
    for name, t, lin in (("passive", t_nl, t_ck), ("skyhook, 10 Hz actuator", t_nl_sky, t_sky)):
        print(f"  {name:28s} {t * 1e3:9.1f} ms  {t / n * 1e9:8.0f} ns/step  linear car {lin / n * 1e9:6.0f} ns/step "
              f"({t / lin:4.2f}x)  lsim {t_lsim / t:5.1f}x slower")
    what = f"passive 14-DOF, {n:,} steps of 1 ms, whole call"
    record(__file__, [row(what, f"{t_ck * 1e3:.0f} ms", f"scipy.signal.lsim {t_lsim * 1e3:.0f} ms", t_lsim / t_ck),
                      row(what, f"{t_ck * 1e3:.0f} ms", f"control.forced_response {t_ctl * 1e3:.0f} ms", t_ctl / t_ck),
                      row(f"nonlinear car (stops, lift-off, damper curve), passive, {n:,} steps of 1 ms",
                          f"{t_nl * 1e3:.0f} ms", f"scipy.signal.lsim of the linear car {t_lsim * 1e3:.0f} ms", t_lsim / t_nl)])


if __name__ == "__main__":
    main()
