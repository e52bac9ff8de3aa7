"""Paper A's verdicts: Table 2 (absolute std and the reductions), the hierarchical scheme's
diagnosis, the experiment, the studies, Fig. 5, and the checks of our own simulation."""

from __future__ import annotations

import numpy as np

from ..verdicts import MATCH_TOL_PCT, pct, relative_verdict, verdict
from . import diagnosis, experiment, pareto, periods
from .table2 import PAPER_TABLE2

#: Paper A's reductions [%]: ours "matches" when within this many percentage points.
REDUCTION_TOL_PP = 5.0

#: Reasons that hold for every paper-A comparison of absolute values (facts about paper A).
_A_UNSTATED = ("paper A prints no units for Table 2", "its H-infinity weights are not given (ours: "
               "chassiskit.ride.control.options.HinfOptions and HierarchicalOptions)",
               "its road length, seed and the window of its statistics are not given")


def paper_a_verdicts(a: dict) -> list[dict]:
    """Every paper-A verdict, computed from the run ``a`` (:func:`chassiskit.reproduce.wu2014.runs.run_paper_a`)."""
    cmp = a["compare"]
    rows = cmp["table2"]
    bodies = cmp["schemes"]
    hier, var = bodies["hierarchical"], a["variant"]["body"]
    rho_h = hier.get("closed_loop_spectral_radius", float("nan"))
    rho_v = var.get("closed_loop_spectral_radius", float("nan"))
    out = []
    for r in rows:
        out.append(relative_verdict(f"a.table2.hinf.{r['channel']}", "paper A Table 2",
                                    f"{r['label']} std, centralized H-inf vs the paper's full-car control",
                                    r["ours_hinf"], r["paper_full"], _A_UNSTATED))
    unstable = []
    if rho_h > 1.0:
        unstable = [f"our hierarchical closed loop is unstable (linear spectral radius {rho_h:.4f} > 1); "
                    f"its response is bounded only by the {a['results']['hierarchical'].force_limit:g} N force limit "
                    f"(commands clipped {pct(hier['limits']['force_saturated_frac'])} of the time)"]
    for r in rows:
        out.append(relative_verdict(f"a.table2.hier.{r['channel']}", "paper A Table 2",
                                    f"{r['label']} std, hierarchical (ours) vs the paper's hierarchical",
                                    r["ours_hierarchical"], r["paper_hier"], unstable + list(_A_UNSTATED)))

    # The paper's claim: the hierarchical scheme lowers every channel's std by 10-27 % against full-car control.
    def claim(key: str, label: str, rho: float, vid: str) -> dict:
        red = np.array([r[key] for r in rows])
        paper = np.array([r["paper_reduction_pct"] for r in rows])
        within = np.abs(red - paper) <= REDUCTION_TOL_PP
        lower = int(np.sum(red > 0))
        span = f"ours {red.min():+.1f} % to {red.max():+.1f} % (paper {paper.min():.1f} % to {paper.max():.1f} %)"
        if within.all():
            return verdict(vid, "paper A Table 2", "agrees",
                           f"{label}: the paper's std reductions against full-car control are reproduced on all six "
                           f"channels within {REDUCTION_TOL_PP:g} percentage points: {span}.")
        why = [f"stability: linear closed-loop spectral radius {rho:.4f}" + (" > 1 (unstable)" if rho > 1 else " < 1 (stable)")]
        worse = [r["label"] for r in rows if r[key] < 0]
        if worse:
            why.append("higher std than our centralized H-inf on " + ", ".join(worse))
        why.append("our centralized design is not the paper's (weights not given), so the baseline differs")
        return verdict(vid, "paper A Table 2", "differs",
                       f"{label}: the paper's claim (every channel 10-27 % lower than full-car control) is NOT "
                       f"reproduced: {lower} of 6 channels lower, {int(within.sum())} of 6 within "
                       f"{REDUCTION_TOL_PP:g} points of the paper; {span}. Why, from our numbers: {'; '.join(why)}.")

    out.append(claim("ours_reduction_pct", "Hierarchical 4WIV, ours (H-inf in all 8 local controllers, robust "
                     "designs, body-equation upper level; both at the same 1 ms period as the centralized law)",
                     rho_h, "a.reduction.ours"))
    out.append(claim("ours_variant_reduction_pct", "Ours with lateral skyhook (vertical H-inf)",
                     rho_v, "a.reduction.variant"))
    out.extend(diagnosis.verdicts(a, verdict, pct))
    out.extend(experiment.verdicts(a["experiment"], verdict, REDUCTION_TOL_PP))
    chans = [(r[0], r[1]) for r in PAPER_TABLE2]
    out.extend(periods.verdicts(a["periods"], a["experiment"]["control_period_s"], chans, verdict))
    out.extend(pareto.verdicts(a["pareto"], verdict))

    # Fig. 5: the ratio hierarchical / centralized of one control cycle is the comparable quantity.
    ns_h, ns_c = a["cycles"]["hierarchical"], a["cycles"]["hinf"]  # timed side by side (ccode.law_cycle_times)
    ratio, pratio = ns_h / ns_c, cmp["paper_cycle_ms"]["hierarchical"] / cmp["paper_cycle_ms"]["hinf"]
    up = a["diagnosis"]["paper_upper_level_cycle_ns"]
    law_h, law_c = a["results"]["hierarchical"].info["law"], a["results"]["hinf"].info["law"]
    reasons = [f"ours are cycles of each law generated as code and compiled, on the host that ran the report ({ns_c:.0f} ns centralized, {ns_h:.0f} ns hierarchical, "
               f"best of alternated rounds), "
               f"the paper's Matlab 6.5 on a 1 GHz CPU (ms), and what its 'one round of solving the control quantities' "
               f"contained is not stated",
               f"the paper's printed upper level alone (Eq. 59-63, 15-24, 39-50; all local laws passive) measured "
               f"{up:.0f} ns per cycle; ours is a constant 8 x 8 allocation",
               f"multiply-adds per cycle: centralized {bodies['hinf']['multiply_adds']}, hierarchical "
               f"{hier['multiply_adds']} (ratio {hier['multiply_adds'] / bodies['hinf']['multiply_adds']:.2f}); ours "
               f"time each law generated as code and compiled on its own, as an ECU runs it (the simulation "
               f"kernel's generic block product runs the eight small blocks at a lower rate per multiply-add: "
               f"benchmarks/bench_cycle.py)",
               f"controller states: centralized {law_c.Ac.shape[0]}, hierarchical {law_h.Ac.shape[0]} in total"]
    out.append(relative_verdict("a.fig5.ratio", "paper A Fig. 5",
                                "control-cycle time ratio hierarchical / centralized", ratio, pratio, reasons))
    cc = a["ccode"]
    if cc["ns"] is None:
        out.append(verdict("a.fig5.c", "paper A Fig. 5", "note", f"C step not timed: {cc['reason']}."))
    else:
        out.append(relative_verdict("a.fig5.c", "paper A Fig. 5", "control-cycle time ratio hierarchical / centralized "
                                    "of the laws exported to C99 (ride export-c, double)", cc["ratio"], pratio,
                                    [f"C step {cc['ns']['hinf']:.0f} ns centralized, {cc['ns']['hierarchical']:.0f} ns "
                                     f"hierarchical ({cc['compiler']} {cc['flags']}, best of alternated rounds)"]))
    syn_c = bodies["hinf"].get("synthesis_s")
    syn_par = law_h.info.get("synthesis_parallel_s")
    if syn_c and syn_par:
        out.append(verdict("a.fig5.synthesis", "paper A Fig. 5", "note",
                           f"If the paper's cycle included controller synthesis (not stated): ours took {syn_c:.1f} s "
                           f"centralized vs {syn_par:.1f} s for the slowest of the 8 quarter-car designs run in "
                           f"parallel (ratio {syn_par / syn_c:.3f}; paper's cycle ratio {pratio:.3f}); "
                           f"{law_h.info.get('synthesis_s', float('nan')):.1f} s for the 8 in series."))

    # Our own consistency: the simulated passive std against the exact stationary std, within two
    # standard errors of a record this long.
    st, se = a["stationary"], a["passive_std_se"]
    dev = {r["channel"]: 100.0 * (r["ours_passive"] / st[r["channel"]] - 1.0) for r in rows}
    tol = {ch: 200.0 * se[ch] for ch in dev}
    bad = [r["label"] for r in rows if abs(dev[r["channel"]]) > tol[r["channel"]]]
    worst = max(rows, key=lambda r: abs(dev[r["channel"]]) / tol[r["channel"]])
    out.append(verdict("a.passive.stationary", "paper A set-up", "differs" if bad else "agrees",
                       f"Check of our simulation: passive std from the {a['spec'].duration_s:g} s run against the exact "
                       f"stationary std (frequency domain, infinite run): "
                       + ", ".join(f"{r['label']} {dev[r['channel']]:+.1f} % (±{tol[r['channel']]:.0f} %)" for r in rows)
                       + f"; tolerance two standard errors of a {a['spec'].duration_s:g} s record's std. "
                       + (f"Outside on {', '.join(bad)}." if bad else
                           f"All within (closest to its limit: {worst['label']}).")))
    for key, rd in a["road"].items():
        ok = rd["fit_class"] == rd["class"]
        out.append(verdict(f"a.road.{key}", "paper A road", "agrees" if ok else "differs",
                           f"{key.capitalize()} road ({rd['track']}, {rd['length_m']:.0f} m): fitted Gd(n0) = "
                           f"{rd['fit_gd0']:.3g} m³ ({rd['fit_gd0'] / rd['class_gd0']:.2f} x the class {rd['class']} mean), "
                           f"waviness {rd['fit_waviness']:.2f} (ISO 8608: 2), i.e. class {rd['fit_class']}; "
                           f"the paper asks for class {rd['class']}."))
    m = a["frf"]["passive_estimate_over_exact_median"]
    out.append(verdict("a.frf.passive", "paper A frequency responses",
                       "agrees" if abs(m - 1.0) <= MATCH_TOL_PCT / 100 else "differs",
                       f"Check of our estimate: the passive run's sqrt(PSD seat / PSD road) over the exact passive "
                       f"response, median over 1-8 Hz: {m:.3f} (tolerance {MATCH_TOL_PCT:g} %)."))
    return out
