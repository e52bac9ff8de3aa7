"""Verified H-infinity synthesis vs plain ``control.hinfsyn``: time and what each delivers.

The tool a user would use instead is ``control.hinfsyn(P, 2, 1)`` (SLICOT SB10AD). Both run
on the paper-A quarter car (:func:`quarter_car_generalized_plant`), best of ``--repeat``
alternated round by round in one process; the norms of both closed loops are measured with
:func:`hinf_norm` and printed beside each routine's own claim. The Hamiltonian/sweep norm
itself is timed too. Then the same for the centralized full-car plant (wu2014, 28 states), and
the whole centralized design as ``ride simulate --controller hinf`` makes it (bisection and model
reduction). BLAS runs on one thread for both contenders (:mod:`chassiskit.threads`).

    .venv/bin/python benchmarks/bench_hinf.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import time

import control

from chassiskit.ride.control.hinf import (quarter_car_generalized_plant, synthesize_hinf,
                                          wheel_hop_invariant_bound)
from chassiskit.ride.control import centralized
from chassiskit.ride.control.norms import hinf_norm
from chassiskit.threads import limit_blas_threads
from chassiskit.vehicle import preset

from table import record, row


def best_of(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def alternated(fns: dict, repeat: int) -> dict:
    """``{name: (best seconds, last result)}``, the contenders run in turn, round by round."""
    out = {k: (float("inf"), None) for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            t, r = best_of(fn, 1)
            out[k] = (min(out[k][0], t), r)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    limit_blas_threads()

    P = quarter_car_generalized_plant(730.0 / 4, 40.0, 19000.0, 1300.0, 175500.0)
    bound, w1 = wheel_hop_invariant_bound(730.0 / 4, 40.0, 175500.0, 0.6)
    control.hinfsyn(P, 2, 1)  # warm-up (imports, BLAS threads)
    q = alternated({"raw": lambda: control.hinfsyn(P, 2, 1),
                    "full": lambda: synthesize_hinf(P, 2, 1, name="quarter car", compare_hinfsyn=False),
                    "quick": lambda: synthesize_hinf(P, 2, 1, name="quarter car", compare_hinfsyn=False,
                                                     quick_trials=True)}, args.repeat)
    (t_raw, (K, CL, gam, _)), (t_ver, design), (t_quick, dq) = q["raw"], q["full"], q["quick"]
    t_norm, (peak_raw, _) = best_of(lambda: hinf_norm(CL), args.repeat)

    print(f"invariant-point lower bound (closed form): {bound:.4f} at {w1:.2f} rad/s")
    print(f"control.hinfsyn : {t_raw * 1e3:8.1f} ms  claims gamma {gam:.4f}, "
          f"closed loop measures {peak_raw:.4f}")
    print(f"synthesize_hinf : {t_ver * 1e3:8.1f} ms  verified gamma {design.gamma_verified:.4f} "
          f"({len(design.trials)} sb10fd trials, bracket "
          f"({design.lower_gamma:.4f}, {design.gamma_target:.4f}])")
    print(f"hinf_norm (8-state closed loop): {t_norm * 1e3:.1f} ms per call")
    print(f"time ratio synthesize_hinf / control.hinfsyn: {t_ver / t_raw:.2f}")
    print(f"synthesize_hinf, quick trials: {t_quick * 1e3:8.1f} ms  verified gamma {dq.gamma_verified:.4f}; "
          f"ratio to control.hinfsyn {t_quick / t_raw:.2f}")

    car = preset("wu2014")
    G = centralized.centralized_plant(car)
    n_meas = len(centralized.measurements(centralized.HinfOptions.measure_travel)[0])
    c = alternated({"raw": lambda: control.hinfsyn(G, n_meas, 8),
                    "ours": lambda: synthesize_hinf(G, n_meas, 8, name="full car", gamma_tol=1e-2,
                                                    stable_controller=True, compare_hinfsyn=False, quick_trials=True),
                    "design": lambda: centralized.design_timed.__wrapped__(car)}, min(args.repeat, 2))
    (t_raw_c, (_, CLc, gam_c, _)), (t_ver_c, dc), (t_full, _) = c["raw"], c["ours"], c["design"]
    print(f"centralized, control.hinfsyn : {t_raw_c:6.2f} s  claims gamma {gam_c:.4f}, closed loop measures "
          f"{hinf_norm(CLc)[0]:.4f}")
    print(f"centralized, synthesize_hinf : {t_ver_c:6.2f} s  verified gamma {dc.gamma_verified:.4f} "
          f"({len(dc.trials)} trials); ratio {t_ver_c / t_raw_c:.2f}")
    print(f"centralized design with model reduction (what ride simulate makes): {t_full:.2f} s")
    record(__file__, [
        row("verified H-inf synthesis, quarter car (quick trials)", f"{t_quick * 1e3:.0f} ms",
            f"control.hinfsyn {t_raw * 1e3:.0f} ms (unverified)", t_raw / t_quick),
        row("verified H-inf synthesis, centralized 28-state plant", f"{t_ver_c:.2f} s",
            f"control.hinfsyn {t_raw_c:.2f} s (unverified)", t_raw_c / t_ver_c)])


if __name__ == "__main__":
    main()
