"""The body of ``summary.json``: the numbers of both reproductions, the verdicts, the run's settings
and timings."""

from __future__ import annotations

import datetime as _dt

from .. import __version__
from .guo2011.verdicts import PAPER_B_TOL
from .settings import Settings
from .verdicts import MATCH_TOL_PCT
from .wu2014 import experiment
from .wu2014.runs import RUN_LABELS, VARIANT_STRATEGY
from .wu2014.verdicts import REDUCTION_TOL_PP

def summary(a: dict, b: dict, verdicts: list, fixed_axis: dict, s: Settings, timings: dict, cache_stats) -> dict:
    """The ``summary.json`` body."""
    cmp = a["compare"]
    rows = []
    for r, vr in zip(cmp["table2"], a["variant_rows"]):
        rows.append({"channel": r["channel"], "label": r["label"], "paper_full": r["paper_full"],
                     "paper_hier": r["paper_hier"], "paper_reduction_pct": r["paper_reduction_pct"],
                     "ours_passive": r["ours_passive"], "ours_hinf": r["ours_hinf"],
                     "ours_hierarchical": r["ours_hierarchical"], "ours_hierarchical_variant": vr,
                     "ours_reduction_pct": r["ours_reduction_pct"],
                     "ours_variant_reduction_pct": r["ours_variant_reduction_pct"],
                     "stationary_passive": a["stationary"][r["channel"]],
                     "passive_std_rel_se": a["passive_std_se"][r["channel"]]})
    schemes = {}
    bodies = dict(cmp["schemes"])
    bodies["hierarchical_variant"] = a["variant"]["body"]
    for k, v in bodies.items():
        schemes[k] = {"label": RUN_LABELS[k], "iso2631": v["iso2631"], "limits": v["limits"],
                      "closed_loop_spectral_radius": v.get("closed_loop_spectral_radius"), "gamma": v.get("gamma"),
                      "control_cycle_ns": v.get("control_cycle_ns"), "control_period_s": v.get("control_period_s"),
                      "synthesis_s": v.get("synthesis_s"),
                      "std": {ch: v["std"][ch] for ch in (r["channel"] for r in cmp["table2"])}}
    diag = a["diagnosis"]
    cyc = {**a["cycles"], "paper_upper_level_only": diag["paper_upper_level_cycle_ns"]}  # side by side (wu2014.ccode)
    road = {k: {kk: vv for kk, vv in v.items() if kk not in ("n", "G")} for k, v in a["road"].items()}
    bd = b["dict"]
    return {
        "chassiskit_version": __version__,
        "generated_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "settings": {"quick": s.quick, "duration_s": s.duration_s, "dt_s": s.dt_s, "seed": s.seed, "n_boot": s.n_boot,
                     "seeds": list(s.seeds),
                     "vehicle": "wu2014", "road": cmp["road"], "variant_strategy": VARIANT_STRATEGY,
                     "match_tol_pct": MATCH_TOL_PCT, "reduction_tol_pp": REDUCTION_TOL_PP, "paper_b_tol": PAPER_B_TOL},
        "paper_a": {"table2": rows, "control_cycle_ns": cyc, "paper_cycle_ms": cmp["paper_cycle_ms"],
                    "cycle_ratio_hier_over_hinf": {"paper": cmp["paper_cycle_ms"]["hierarchical"] / cmp["paper_cycle_ms"]["hinf"],
                                                   "ours": cyc["hierarchical"] / cyc["hinf"],
                                                   "ours_c": a["ccode"].get("ratio")},
                    "c_cycle_ns": a["ccode"]["ns"],
                    "schemes": schemes, "spectral_radius_by_mix": diag["spectral_radius"],
                    "yaw_inertia_sweep": {f"{k:g}": v for k, v in diag["yaw_inertia_sweep"].items()},
                    "ablation": diag["ablation"],
                    "modes": [{"frequency_hz": m.frequency_hz, "damping_ratio": m.damping_ratio,
                               "dominant_dof": m.dominant_dof, "energy_share": m.energy_share} for m in a["modes"]],
                    "road": road, **experiment.summary(a["experiment"]),
                    "period_study": a["periods"], "pareto": a["pareto"], "nonlinear_car": a["nonlinear_car"],
                    "nonlinear_ablation": a["nonlinear_ablation"]},
        "paper_b": {"table2": [{k: r[k] for k in ("parameter", "symbol", "design", "paper", "synth_truth", "ours_axis",
                                                  "ours_paper_method")} for r in bd["table2"]],
                    "table2_noisy": {"truth": b["noisy_table2"]["truth"], "covered": b["noisy_table2"]["covered"],
                                     **{m: {k: b["noisy_table2"][m][k] for k in b["noisy_table2"]["truth"]}
                                        for m in ("axis", "paper")},
                                     "axis_ci95": b["noisy_table2"]["axis"]["ci95"],
                                     "paper_ci95": b["noisy_table2"]["paper"].get("ci95"),
                                     "setup": {k: b["noisy_table2"][k] for k in ("rows", "noise_deg", "noise_mm",
                                                                                  "steer_max_deg", "steps", "seed")}},
                    "rig_like": {"truth": bd["rig_like"]["truth"], "covered": bd["rig_like"]["covered"],
                                 "axis": {k: bd["rig_like"]["axis"][k] for k in bd["rig_like"]["truth"]},
                                 "axis_ci95": bd["rig_like"]["axis"]["ci95"],
                                 "paper": {k: bd["rig_like"]["paper"][k] for k in bd["rig_like"]["truth"]},
                                 "paper_ci95": bd["rig_like"]["paper"].get("ci95"), "setup": bd["rig_like"]["setup"]},
                    "moving_axis": {"rates": bd["moving_axis"]["rates"],
                                    "virtual_max_abs_error": bd["moving_axis"]["virtual_max_abs_error"],
                                    "fixed_axis_max_abs_error": fixed_axis}},
        "verdicts": verdicts,
        "verdict_counts": {st: sum(1 for v in verdicts if v["status"] == st) for st in ("agrees", "differs", "note")},
        "timings_s": timings, "design_cache": cache_stats,
    }
