"""The tuned laws on the shipped cars: the runs of docs/control.md's table, against passive and the full-state bound.

For each car (the presets ``sedan``, ``suv``, ``sports``: per-axle values, anti-roll bars, 10 Hz
actuators), class C roads at 60 and 100 km/h, seeds 1 and 2, four vertical actuators, the ECU
sensors with their noise: ``hinf`` and ``lqg`` at the default tuning and at ``comfort_weight`` 1,
each run's ratios to the passive car on the same road (body and seat a_w, the worst corner's travel
and tyre-deflection rms), its force saturation and largest command rms, the closed-loop spectral
radius, the LQR front's body and seat a_w at the run's own travel
(:func:`chassiskit.ride.control.bound.front`, the exact stationary solution on that road), and the
certified lower bounds at the run's own point (:func:`chassiskit.ride.control.bound.lower_bound`:
no causal controller with the full state does better at the run's travel, tyre deflection, force
and seat -- for the body -- or body -- for the seat -- a_w) with the run's gap to them.

``python -m chassiskit.study.tuned_cars [--json FILE] [--duration-s S] [--rows FILE]`` prints the
Markdown table; ``--rows`` takes the runs from a JSON file written by ``--json`` and recomputes the
bounds only.
"""

from __future__ import annotations

import argparse
import sys

CARS = ("sedan", "suv", "sports")
SPEEDS_KMH = (60.0, 100.0)
SEEDS = (1, 2)
LAWS = ("hinf", "lqg")
COMFORT_WEIGHTS = (None, 1.0)


def _worst(body: dict, kind: str) -> float:
    return max(body["std"][f"{kind}_{i}"] for i in range(1, 5))


def ratios(body: dict, passive: dict) -> dict:
    """A run's ratios to the passive run on the same road, its saturation, force and radius."""
    return {"body_aw_ratio": body["iso2631"]["body_z_aw"] / passive["iso2631"]["body_z_aw"],
            "seat_aw_ratio": body["iso2631"]["seat_z_aw"] / passive["iso2631"]["seat_z_aw"],
            "travel_ratio": _worst(body, "susp_travel") / _worst(passive, "susp_travel"),
            "tire_ratio": _worst(body, "tire_defl") / _worst(passive, "tire_defl"),
            "force_saturated_frac": body["limits"]["force_saturated_frac"],
            "force_rms_n": max(body["std"][f"force_z_{i}"] for i in range(1, 5)),
            "spectral_radius": body["closed_loop_spectral_radius"]}


def run(cars=CARS, speeds=SPEEDS_KMH, seeds=SEEDS, laws=LAWS, comfort_weights=COMFORT_WEIGHTS,
        duration_s: float = 20.0, log=None) -> list[dict]:
    """The rows of the table (see the module); ``log``: a function called with each row as it is made."""
    from ..ride.control.bound import front
    from ..ride.road import RoadSpec
    from ..vehicle import preset
    from .case import Case, run_case

    rows = []
    for name in cars:
        car = preset(name)
        for v in speeds:
            bound = front(car, "vertical", RoadSpec(road_class="C", speed_kmh=v))
            for seed in seeds:
                spec = RoadSpec(road_class="C", speed_kmh=v, duration_s=duration_s, seed=seed)
                _, passive = run_case(Case(car, "passive", road=spec))
                for law in laws:
                    for c in comfort_weights:
                        opts = {} if c is None else {"comfort_weight": c}
                        _, body = run_case(Case(car, law, road=spec, actuators="vertical", sensors="ecu",
                                                sensor_noise=True, controller_options=opts))
                        r = ratios(body, passive)
                        b = bound.at_travel(r["travel_ratio"])
                        row = {"car": name, "speed_kmh": v, "seed": seed, "law": law,
                               "comfort_weight": 0.5 if c is None else c, **r,
                               "bound_body_aw_ratio": b["body_aw_ratio"], "bound_seat_aw_ratio": b["seat_aw_ratio"]}
                        row.update(lower_bound_columns(car, row))
                        row["passes"] = passes(row)
                        rows.append(row)
                        if log is not None:
                            log(row)
    return rows


def lower_bound_columns(car, row: dict, model=None) -> dict:
    """The lower bounds at a row's point (:func:`chassiskit.ride.control.bound.lower_bound`, class C at
    the row's speed), the row's gap to them (law - bound, ratios) and the bounds' duality gaps."""
    from ..ride.control.bound import lower_bound
    from ..ride.road import RoadSpec

    lb = lower_bound(car, row, "vertical", RoadSpec(road_class="C", speed_kmh=row["speed_kmh"]), model=model)
    return {"lower_body_aw_ratio": lb["body_aw_ratio"], "lower_seat_aw_ratio": lb["seat_aw_ratio"],
            "gap_body": row["body_aw_ratio"] - lb["body_aw_ratio"], "gap_seat": row["seat_aw_ratio"] - lb["seat_aw_ratio"],
            "duality_gap": max(abs(lb["body"]["gap"]), abs(lb["seat"]["gap"])),
            "bound_converged": lb["body"]["converged"] and lb["seat"]["converged"]}


def with_lower_bounds(rows: list[dict], log=None) -> list[dict]:
    """``rows`` (of :func:`run`, e.g. read back from its JSON) with :func:`lower_bound_columns` recomputed."""
    from ..ride.control.bound import bound_model
    from ..ride.road import RoadSpec
    from ..vehicle import preset

    models, out = {}, []
    for r in rows:
        key = (r["car"], r["speed_kmh"])
        car = preset(r["car"])
        if key not in models:
            models[key] = bound_model(car, "vertical", RoadSpec(road_class="C", speed_kmh=r["speed_kmh"]))
        r = {**r, **lower_bound_columns(car, r, models[key])}
        r["passes"] = passes(r)
        out.append(r)
        if log is not None:
            log(r)
    return out


def passes(row: dict) -> bool:
    """Whether a row meets its acceptance: at the default tuning travel and tyre within 1.2x passive,
    saturation within 1 %, seat a_w within 0.92x, body a_w within 0.98x, body and seat within 0.04 of
    the bound at the run's travel, spectral radius below 1; at comfort weight 1 travel within 1.5x and
    body a_w within 0.93x."""
    if row["spectral_radius"] >= 1.0:
        return False
    if row["comfort_weight"] == 1.0:
        return row["travel_ratio"] <= 1.5 and row["body_aw_ratio"] <= 0.93
    return (row["travel_ratio"] <= 1.2 and row["tire_ratio"] <= 1.2 and row["force_saturated_frac"] <= 0.01
            and row["seat_aw_ratio"] <= 0.92 and row["body_aw_ratio"] <= 0.98
            and row["body_aw_ratio"] <= row["bound_body_aw_ratio"] + 0.04
            and row["seat_aw_ratio"] <= row["bound_seat_aw_ratio"] + 0.04)


def markdown(rows: list[dict]) -> str:
    """The rows as docs/control.md's table."""
    head = ("| car | km/h | seed | law | c | body a_w | seat a_w | travel | tyre | sat. % | force rms [N] | "
            "LQR front body | LQR front seat | lower bound body | lower bound seat | gap to lower bound (body/seat) | "
            "radius | passes |")
    out = [head, "|" + "---|" * 18]
    for r in rows:
        out.append(f"| {r['car']} | {r['speed_kmh']:g} | {r['seed']} | {r['law']} | {r['comfort_weight']:g} | "
                   f"{r['body_aw_ratio']:.3f} | {r['seat_aw_ratio']:.3f} | {r['travel_ratio']:.3f} | "
                   f"{r['tire_ratio']:.3f} | {100 * r['force_saturated_frac']:.2f} | {r['force_rms_n']:.0f} | "
                   f"{r['bound_body_aw_ratio']:.3f} | {r['bound_seat_aw_ratio']:.3f} | "
                   f"{r['lower_body_aw_ratio']:.3f} | {r['lower_seat_aw_ratio']:.3f} | "
                   f"{r['gap_body']:+.3f} / {r['gap_seat']:+.3f} | {r['spectral_radius']:.5f} | "
                   f"{'yes' if r['passes'] else 'NO'} |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m chassiskit.study.tuned_cars", description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="also write the rows to this JSON file")
    ap.add_argument("--duration-s", type=float, default=20.0, help="length of each road [s] (default 20)")
    ap.add_argument("--rows", help="take the runs from this JSON file (written by --json); recompute the bounds only")
    a = ap.parse_args(argv)

    def log(r):
        print(f"{r['car']} {r['speed_kmh']:g} {r['seed']} {r['law']} c={r['comfort_weight']:g}: body {r['body_aw_ratio']:.3f} "
              f"seat {r['seat_aw_ratio']:.3f} travel {r['travel_ratio']:.3f} tyre {r['tire_ratio']:.3f} "
              f"sat {r['force_saturated_frac']:.4f} LQR front {r['bound_body_aw_ratio']:.3f}/{r['bound_seat_aw_ratio']:.3f} "
              f"lower bound {r['lower_body_aw_ratio']:.3f}/{r['lower_seat_aw_ratio']:.3f}", file=sys.stderr, flush=True)

    if a.rows:
        import json
        from pathlib import Path

        rows = with_lower_bounds(json.loads(Path(a.rows).read_text()), log=log)
    else:
        rows = run(duration_s=a.duration_s, log=log)
    if a.json:
        import json

        from ..files import atomic_path

        with atomic_path(a.json) as tmp:
            tmp.write_text(json.dumps(rows, indent=1) + "\n")
    print(markdown(rows))
    return 0 if all(r["passes"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
