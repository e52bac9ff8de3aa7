"""Paper A's comparison: passive, centralized H-infinity and hierarchical 4WIV on the same road."""

from __future__ import annotations

from dataclasses import replace

from ...errors import InputError
from ...ride import road as _road
from ...study.case import Case, run_case

#: Paper A Table 2 (std of acceleration, units not printed): channel, label, full-car, hierarchical, reduction %.
PAPER_TABLE2 = (
    ("seat_z_acc", "seat vertical", 0.37, 0.31, 16.2),
    ("body_z_acc", "body vertical", 5.51, 4.55, 17.4),
    ("body_y_acc", "body lateral", 2.68, 2.19, 18.3),
    ("body_pitch_acc", "body pitch", 5.02, 3.70, 26.3),
    ("body_roll_acc", "body roll", 4.12, 3.70, 10.2),
    ("body_yaw_acc", "body yaw", 2.24, 1.87, 16.5),
)
#: Paper A Fig. 5 / Sec. 4: 100 control cycles took 3.952 s (full car) and 1.163 s (hierarchical),
#: Matlab 6.5 on a 1 GHz CPU: per cycle [ms].
PAPER_CYCLE_MS = {"hinf": 39.52, "hierarchical": 11.63}

SCHEMES = ("passive", "hinf", "hierarchical")


def compare(case: Case, *, schemes=SCHEMES, options: dict | None = None, progress=None,
            ecu_cycle_s: dict | None = None) -> dict:
    """Run every scheme on ``case``'s road (same seed) and lay the results out as paper A's Table 2.

    ``case`` (a :class:`~chassiskit.study.case.Case` with a generated ``road``) gives the car, the
    road, the limits and the timing; its controller is replaced by each scheme in turn, with
    ``options[scheme]`` as its options; the passive car runs without a control period or ECU cycle time.
    ``ecu_cycle_s`` maps a scheme to its ECU's compute time per cycle [s] (paper A's mechanism: each
    scheme acts on the period its own computation takes, e.g. ``{"hinf": 0.03952, "hierarchical":
    0.01163}``, the paper's); a scheme it names runs at that period instead of the case's.

    Returns ``{"schemes": {name: ride-simulate body}, "table2": [rows], "results": {name: SimulationResult}}``;
    each row: ``channel, label, paper_full, paper_hier, paper_reduction_pct, ours_passive, ours_hinf,
    ours_hierarchical, ours_reduction_pct`` (hierarchical against hinf, as the paper's column).
    """
    options = options or {}
    ecu_cycle_s = dict(ecu_cycle_s or {})
    unknown = sorted(set(ecu_cycle_s) - (set(schemes) - {"passive"}))
    if unknown:
        raise InputError(f"names no active scheme compared ({', '.join(s for s in schemes if s != 'passive')}): "
                         f"{', '.join(unknown)}", where="ecu_cycle_s")
    spec = case.road
    if spec is None:
        raise InputError("compare needs a generated road (a RoadSpec)", where="road")
    w = _road.generate(spec, case.car.wheelbase)
    bodies, results = {}, {}
    for name in schemes:
        if progress is not None:
            progress(name)
        active = name != "passive"
        own = ecu_cycle_s.get(name)
        one = replace(case, controller=name, road=None, wheel_input=w, controller_options=dict(options.get(name, {})),
                      control_period_s=case.control_period_s if active and own is None else None,
                      ecu_cycle_s=(own if own is not None else case.ecu_cycle_s) if active else None)
        res, body = run_case(one)
        bodies[name], results[name] = body, res
    rows = []
    for ch, label, pf, ph, pr in PAPER_TABLE2:
        row = {"channel": ch, "label": label, "paper_full": pf, "paper_hier": ph, "paper_reduction_pct": pr}
        for name in schemes:
            row[f"ours_{name}"] = bodies[name]["std"][ch]
        if "hinf" in bodies and "hierarchical" in bodies:
            row["ours_reduction_pct"] = 100.0 * (1.0 - row["ours_hierarchical"] / row["ours_hinf"])
        rows.append(row)
    return {"schemes": bodies, "table2": rows, "results": results,
            "road": {"road_class": spec.road_class, "lateral_class": spec.lateral_class, "speed_kmh": spec.speed_kmh,
                     "duration_s": spec.duration_s, "dt_s": spec.dt_s, "seed": spec.seed},
            "paper_cycle_ms": dict(PAPER_CYCLE_MS)}
