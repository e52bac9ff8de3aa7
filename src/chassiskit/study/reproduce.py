"""Both source papers' experiments redone: their numbers beside ours, their figures redrawn from
our runs, and a verdict computed from the numbers for every comparison.

Paper A: Wu Long, "Hierarchical modeling and control of four-wheel-independent-vibration-
absorbing (4WIV) vehicle", J. Chongqing Univ. 37(4), 2014 (Table 1 vehicle, Table 2, Figs. 5-11).
Paper B: Guo Konghui, Li Ning, Jing Lixin, "Calculation of vehicle kingpin positional parameters
based on steering test", Trans. CSAM 42(10), 2011 (Tables 2-3, Figs. 4-7).

:func:`reproduce` runs everything and writes ``report.html``, ``figures/*.png`` and
``summary.json`` into an output folder, all at once at the end (nothing partial on failure).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import math
import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import InputError
from . import paper_a_ccode, paper_a_experiment, paper_a_hierarchical, paper_a_pareto, paper_a_periods, paper_a_signals
from .compare import PAPER_TABLE2
from .paper_a_signals import std_standard_error
from .design_cache import GAMMA_RTOL

#: Our variant of the hierarchical scheme (not the paper's): H-infinity on the four vertical
#: quarter cars, skyhook on the four lateral ones.
VARIANT_STRATEGY = "hinf,hinf,hinf,hinf,skyhook,skyhook,skyhook,skyhook"
#: Relative deviation [%] within which one of our numbers "matches" the paper's.
MATCH_TOL_PCT = 10.0
#: Paper A's reductions [%]: ours "matches" when within this many percentage points.
REDUCTION_TOL_PP = 5.0
#: Paper B's stated accuracy of its method (max error 0.05 deg, 0.5 mm against the Adams design).
PAPER_B_TOL = {"deg": 0.05, "mm": 0.5}

#: Reasons that hold for every paper-A comparison of absolute values (facts about paper A).
_A_UNSTATED = ("paper A prints no units for Table 2", "its H-infinity weights are not given (ours: "
               "chassiskit.ride.control.centralized.DEFAULTS and hierarchical.DEFAULTS)",
               "its road length, seed and the window of its statistics are not given")

#: Display names and order of the runs.
RUN_LABELS = {"passive": "passive", "hinf": "centralized H-inf",
              "hierarchical": "hierarchical 4WIV, ours (H-inf x8, robust designs, body-equation upper level)",
              "hierarchical_variant": "hierarchical, ours with lateral skyhook"}

STEPS = ("centralized H-infinity design: reuse it, or start synthesizing it in the background",
         "paper B: Table 2, noisy sweeps, moving axis",
         "paper A: passive", "paper A: hierarchical (H-infinity in all 8 local controllers)",
         "paper A: centralized H-infinity", "paper A: hierarchical with lateral skyhook",
         "paper A: stability over yaw inertia, ablation against the paper-literal scheme, cycle times", "paper A: modes, frequency responses, road PSD",
         "paper A: the paper's experiment (periods 40 / 12 ms, road every 0.02 s, designs per period, seeds)",
         "paper A: period study (1-40 ms, latency 0 and = period) and Pareto fronts (comfort weight swept)",
         "figures", "report")


@dataclass(frozen=True)
class Settings:
    """What one reproduction run uses.

    Attributes
    ----------
    quick : bool
        The short run (``--quick``).
    duration_s : float
        Length of paper A's road [s].
    dt_s : float
        Simulation step [s].
    seed : int
        Road seed (the same road for every scheme).
    n_boot : int
        Bootstrap replicates of paper B's intervals.
    """

    quick: bool = False
    duration_s: float = 20.0
    dt_s: float = 0.001
    seed: int = 1
    n_boot: int = 400
    #: Seeds of paper A's experiment as the paper ran it (:mod:`.paper_a_experiment`).
    seeds: tuple = (1, 2, 3, 4, 5)

    @classmethod
    def for_mode(cls, quick: bool) -> "Settings":
        """The full run (20 s road, 400 bootstraps, 5 seeds) or the quick one (6 s, 100, 3 seeds:
        wide intervals)."""
        return cls(quick=True, duration_s=6.0, n_boot=100, seeds=(1, 2, 3)) if quick else cls()


# ---------------------------------------------------------------------------------------------
# Verdicts: computed from the numbers, never written by hand.

def _verdict(vid: str, section: str, status: str, text: str) -> dict:
    return {"id": vid, "section": section, "status": status, "text": text}


def relative_verdict(vid: str, section: str, what: str, ours: float, paper: float, reasons=(),
                     tol_pct: float = MATCH_TOL_PCT) -> dict:
    """``agrees`` when ``|ours / paper - 1| <= tol_pct`` %, else ``differs`` with ``reasons``."""
    dev = 100.0 * (ours / paper - 1.0)
    if math.isfinite(dev) and abs(dev) <= tol_pct:
        return _verdict(vid, section, "agrees", f"{what}: ours {ours:.4g}, paper {paper:.4g}: matches within "
                                                f"{abs(dev):.1f} % (tolerance {tol_pct:g} %).")
    why = f" Likely reasons: {'; '.join(reasons)}." if reasons else ""
    return _verdict(vid, section, "differs", f"{what}: ours {ours:.4g}, paper {paper:.4g}: differs by {dev:+.1f} %.{why}")


def _pct(x: float) -> str:
    return f"{100.0 * x:.1f} %"


# ---------------------------------------------------------------------------------------------
# Paper A

def _road_spec(s: Settings):
    from ..ride import road

    return road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60.0, duration_s=s.duration_s, dt_s=s.dt_s,
                         seed=s.seed)


def run_paper_a(s: Settings, step=lambda i: None, background=()) -> dict:
    """Paper A's comparison on the Table 1 car (``wu2014``), class D / A road at 60 km/h.

    Parameters
    ----------
    s : Settings
    step : callable
        Called with the index into :data:`STEPS` when a step starts.
    background : sequence of Background
        Workers making the studies' designs (:meth:`DesignCache.prefetch_laws`), waited for
        before the period study.

    Designs come from whatever :func:`chassiskit.study.design_cache.installed` put in place.

    Returns
    -------
    dict
        ``compare`` (the :func:`chassiskit.study.compare.compare` output for passive, hinf and
        hierarchical), ``variant`` (body and result of our variant), ``diagnosis``, ``modes``,
        ``frf``, ``road``, ``stationary`` (exact passive std), ``wheel_input``.
    """
    from ..ride import fullcar
    from ..ride import road as _road
    from ..ride.stationary import stationary_std
    from ..vehicle import preset
    from .compare import compare

    car = preset("wu2014")
    spec = _road_spec(s)
    order = {"passive": 2, "hierarchical": 3, "hinf": 4}
    # The centralized scheme last: its design may still be synthesizing in the background.
    cmp = compare(car, spec, schemes=("passive", "hierarchical", "hinf"), progress=lambda name: step(order[name]))
    step(5)
    var = compare(car, spec, schemes=("hierarchical",), options={"hierarchical": {"strategy": VARIANT_STRATEGY}})
    step(6)
    diag = paper_a_hierarchical.diagnosis(car, spec)
    step(7)
    w = _road.generate(spec, car.wheelbase)
    results = {"passive": cmp["results"]["passive"], "hinf": cmp["results"]["hinf"],
               "hierarchical": cmp["results"]["hierarchical"], "hierarchical_variant": var["results"]["hierarchical"]}
    step(8)
    experiment = paper_a_experiment.run(car, spec, s.seeds)
    step(9)
    for job in background:
        with contextlib.suppress(Exception):  # a design the worker did not make is made here
            job.result()
    periods = paper_a_periods.run(car, w)
    pareto = paper_a_pareto.run(car, w)
    model = fullcar.state_space(car)
    channels = [r["channel"] for r in cmp["table2"]]
    ccode = paper_a_ccode.c_cycle_times({k: cmp["results"][k].info["law"] for k in ("hinf", "hierarchical")},
                                        cmp["results"]["hinf"].force_limit)
    return {"car": car, "spec": spec, "compare": cmp, "experiment": experiment, "periods": periods, "pareto": pareto,
            "ccode": ccode, "variant": {"body": var["schemes"]["hierarchical"]},
            "results": results, "diagnosis": diag, "modes": fullcar.modes(car),
            "frf": paper_a_signals.frequency_responses(car, spec, results, w), "road": paper_a_signals.road_psd(car, spec, w),
            "stationary": stationary_std(model, spec, car.wheelbase, outputs=channels),
            "passive_std_se": {ch: std_standard_error(results["passive"].channel(ch), w.dt, 4096) for ch in channels}}


def paper_a_verdicts(a: dict) -> list[dict]:
    """Every paper-A verdict, computed from the run ``a`` (:func:`run_paper_a`)."""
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
                    f"(commands clipped {_pct(hier['limits']['force_saturated_frac'])} of the time)"]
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
            return _verdict(vid, "paper A Table 2", "agrees",
                            f"{label}: the paper's std reductions against full-car control are reproduced on all six "
                            f"channels within {REDUCTION_TOL_PP:g} percentage points: {span}.")
        why = [f"stability: linear closed-loop spectral radius {rho:.4f}" + (" > 1 (unstable)" if rho > 1 else " < 1 (stable)")]
        worse = [r["label"] for r in rows if r[key] < 0]
        if worse:
            why.append("higher std than our centralized H-inf on " + ", ".join(worse))
        why.append("our centralized design is not the paper's (weights not given), so the baseline differs")
        return _verdict(vid, "paper A Table 2", "differs",
                        f"{label}: the paper's claim (every channel 10-27 % lower than full-car control) is NOT "
                        f"reproduced: {lower} of 6 channels lower, {int(within.sum())} of 6 within "
                        f"{REDUCTION_TOL_PP:g} points of the paper; {span}. Why, from our numbers: {'; '.join(why)}.")

    out.append(claim("ours_reduction_pct", "Hierarchical 4WIV, ours (H-inf in all 8 local controllers, robust "
                     "designs, body-equation upper level; both at the same 1 ms period as the centralized law)",
                     rho_h, "a.reduction.ours"))
    out.append(claim("ours_variant_reduction_pct", "Ours with lateral skyhook (vertical H-inf)",
                     rho_v, "a.reduction.variant"))
    out.extend(paper_a_hierarchical.verdicts(a, _verdict, _pct))
    out.extend(paper_a_experiment.verdicts(a["experiment"], _verdict, REDUCTION_TOL_PP))
    chans = [(r[0], r[1]) for r in PAPER_TABLE2]
    out.extend(paper_a_periods.verdicts(a["periods"], a["experiment"]["control_period_s"], chans, _verdict))
    out.extend(paper_a_pareto.verdicts(a["pareto"], _verdict))

    # Fig. 5: the ratio hierarchical / centralized of one control cycle is the comparable quantity.
    ns_h, ns_c = hier["control_cycle_ns"], bodies["hinf"]["control_cycle_ns"]
    ratio, pratio = ns_h / ns_c, cmp["paper_cycle_ms"]["hierarchical"] / cmp["paper_cycle_ms"]["hinf"]
    up = a["diagnosis"]["paper_upper_level_cycle_ns"]
    law_h, law_c = a["results"]["hierarchical"].info["law"], a["results"]["hinf"].info["law"]
    reasons = [f"ours are cycles of each law generated as code and compiled, on this machine ({ns_c:.0f} ns centralized, {ns_h:.0f} ns hierarchical), "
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
        out.append(_verdict("a.fig5.c", "paper A Fig. 5", "note", f"C step not timed: {cc['reason']}."))
    else:
        out.append(relative_verdict("a.fig5.c", "paper A Fig. 5", "control-cycle time ratio hierarchical / centralized "
                                    "of the laws exported to C99 (ride export-c, double)", cc["ratio"], pratio,
                                    [f"C step {cc['ns']['hinf']:.0f} ns centralized, {cc['ns']['hierarchical']:.0f} ns "
                                     f"hierarchical ({cc['compiler']} {cc['flags']}, best of alternated rounds)"]))
    syn_c = bodies["hinf"].get("synthesis_s")
    syn_par = law_h.info.get("synthesis_parallel_s")
    if syn_c and syn_par:
        out.append(_verdict("a.fig5.synthesis", "paper A Fig. 5", "note",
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
    out.append(_verdict("a.passive.stationary", "paper A set-up", "differs" if bad else "agrees",
                        f"Check of our simulation: passive std from the {a['spec'].duration_s:g} s run against the exact "
                        f"stationary std (frequency domain, infinite run): "
                        + ", ".join(f"{r['label']} {dev[r['channel']]:+.1f} % (±{tol[r['channel']]:.0f} %)" for r in rows)
                        + f"; tolerance two standard errors of a {a['spec'].duration_s:g} s record's std. "
                        + (f"Outside on {', '.join(bad)}." if bad else
                           f"All within (closest to its limit: {worst['label']}).")))
    for key, rd in a["road"].items():
        ok = rd["fit_class"] == rd["class"]
        out.append(_verdict(f"a.road.{key}", "paper A road", "agrees" if ok else "differs",
                            f"{key.capitalize()} road ({rd['track']}, {rd['length_m']:.0f} m): fitted Gd(n0) = "
                            f"{rd['fit_gd0']:.3g} m³ ({rd['fit_gd0'] / rd['class_gd0']:.2f} x the class {rd['class']} mean), "
                            f"waviness {rd['fit_waviness']:.2f} (ISO 8608: 2), i.e. class {rd['fit_class']}; "
                            f"the paper asks for class {rd['class']}."))
    m = a["frf"]["passive_estimate_over_exact_median"]
    out.append(_verdict("a.frf.passive", "paper A frequency responses",
                        "agrees" if abs(m - 1.0) <= MATCH_TOL_PCT / 100 else "differs",
                        f"Check of our estimate: the passive run's sqrt(PSD seat / PSD road) over the exact passive "
                        f"response, median over 1-8 Hz: {m:.3f} (tolerance {MATCH_TOL_PCT:g} %)."))
    return out


# ---------------------------------------------------------------------------------------------
# Paper B

#: Seed of the synthesized rig noise and of the bootstraps (paper B's runs).
NOISE_SEED = 0


def run_paper_b(s: Settings) -> dict:
    """Paper B's reproduction (:func:`chassiskit.kingpin.reproduce.reproduce_paper_b`: Table 2,
    the Table 3 stand-in, the moving axis) and, in addition, the Table 2 sweep itself with
    realistic rig noise, solved by the axis and paper methods with 95 % intervals.

    Returns
    -------
    dict
        ``repro`` (the :class:`PaperBReproduction`), ``dict`` (its JSON form), ``noisy_table2``
        (truth, both methods' results as dicts, coverage), ``noisy_table2_test`` (the data).
    """
    from ..kingpin import paper_b_geometry, solve, steer_sweep, synthesize
    from ..kingpin.geometry import RESULT_KEYS
    from ..kingpin.reproduce import RIG_NOISE_DEG, RIG_NOISE_MM, TABLE2_STEER_MAX_DEG, TABLE2_STEPS, reproduce_paper_b

    r = reproduce_paper_b(noise_seed=NOISE_SEED, n_boot=s.n_boot)
    g = paper_b_geometry()
    steer, _ = steer_sweep(TABLE2_STEER_MAX_DEG, TABLE2_STEPS)
    test = synthesize(g, steer, noise_deg=RIG_NOISE_DEG, noise_mm=RIG_NOISE_MM, seed=NOISE_SEED,
                      source="paper B Table 2 geometry with rig noise (synthesised)")
    ax = solve(test, "axis", n_boot=s.n_boot, seed=NOISE_SEED).to_dict()
    pp = solve(test, "paper", n_boot=s.n_boot, seed=NOISE_SEED).to_dict()
    truth = {k: float(v) for k, v in g.parameters().items() if k in RESULT_KEYS}
    cover = {m: {k: bool(res["ci95"][k][0] <= truth[k] <= res["ci95"][k][1]) for k in RESULT_KEYS if k in (res.get("ci95") or {})}
             for m, res in (("axis", ax), ("paper", pp))}
    noisy = {"truth": truth, "axis": ax, "paper": pp, "covered": cover, "rows": test.n_rows,
             "noise_deg": RIG_NOISE_DEG, "noise_mm": RIG_NOISE_MM, "steer_max_deg": TABLE2_STEER_MAX_DEG,
             "steps": TABLE2_STEPS, "seed": NOISE_SEED}
    return {"repro": r, "dict": r.to_dict(), "noisy_table2": noisy, "noisy_table2_test": test}


def _unit(key: str) -> str:
    return "deg" if key.endswith("_deg") else "mm"


def paper_b_verdicts(b: dict) -> tuple[list[dict], dict]:
    """Every paper-B verdict, computed from the run ``b`` (:func:`run_paper_b`), and the moving
    axis's fixed-axis errors (method -> parameter -> largest error against the instantaneous
    truth over the sweep [deg or mm])."""
    from ..kingpin.geometry import RESULT_KEYS

    d = b["dict"]
    out = []
    rows = d["table2"]
    for method, key in (("our axis method", "ours_axis"), ("our implementation of the paper's method", "ours_paper_method")):
        errs = {r["parameter"]: r[key] - r["design"] for r in rows}
        worst = {u: max((abs(v) for k, v in errs.items() if _unit(k) == u), default=0.0) for u in PAPER_B_TOL}
        ok = all(worst[u] <= PAPER_B_TOL[u] for u in PAPER_B_TOL)
        out.append(_verdict(f"b.table2.{key}", "paper B Table 2", "agrees" if ok else "differs",
                            f"Against the Adams design values, {method} is off by at most {worst['deg']:.3g} deg and "
                            f"{worst['mm']:.3g} mm; paper B claims its method within {PAPER_B_TOL['deg']} deg / "
                            f"{PAPER_B_TOL['mm']} mm."))
    perr = {r["parameter"]: r["paper"] - r["design"] for r in rows}
    pw = {u: max(abs(v) for k, v in perr.items() if _unit(k) == u) for u in PAPER_B_TOL}
    out.append(_verdict("b.table2.paper_claim", "paper B Table 2",
                        "agrees" if all(pw[u] <= PAPER_B_TOL[u] for u in PAPER_B_TOL) else "differs",
                        f"Paper B's own solved values against its design: at most {pw['deg']:.3g} deg and {pw['mm']:.3g} mm "
                        f"(its stated accuracy {PAPER_B_TOL['deg']} deg / {PAPER_B_TOL['mm']} mm)."))
    for r in rows:
        u = _unit(r["parameter"])
        diff = r["ours_paper_method"] - r["paper"]
        ok = abs(diff) <= PAPER_B_TOL[u]
        txt = (f"{r['parameter']} ({r['symbol']}): our paper-method value {r['ours_paper_method']:.3f} vs the paper's "
               f"{r['paper']:.2f} {u}: {'within' if ok else 'outside'} {PAPER_B_TOL[u]} {u} ({diff:+.3f}).")
        if not ok:
            txt += (" Likely reason: paper B prints neither its Adams sweep's steer range and step nor the loaded "
                    "radius, so its small-angle bias differs from that of our synthesised sweep.")
        out.append(_verdict(f"b.table2.vs_paper.{r['parameter']}", "paper B Table 2", "agrees" if ok else "differs", txt))

    nz = b["noisy_table2"]
    for m, label in (("axis", "axis method"), ("paper", "paper's method")):
        c = nz["covered"][m]
        out.append(_verdict(f"b.noisy.{m}", "paper B Table 2 with rig noise",
                            "agrees" if c and all(c.values()) else "differs",
                            f"Table 2 sweep with rig noise ({nz['rows']} rows, {nz['noise_deg']} deg / {nz['noise_mm']} mm): "
                            f"the {label}'s 95 % intervals hold the design value for {sum(c.values())} of {len(c)} "
                            f"parameters" + ("." if all(c.values()) else
                                             f"; missed: {', '.join(k for k, v in c.items() if not v)}.")))
    rl = d["rig_like"]
    cov = rl["covered"]
    n_cov = sum(bool(v) for v in cov.values())
    pci = rl["paper"].get("ci95") or {}
    p_cov = sum(1 for k in RESULT_KEYS if k in pci and pci[k][0] <= rl["truth"][k] <= pci[k][1])
    out.append(_verdict("b.rig.coverage", "paper B rig-like sweep", "agrees" if n_cov == len(cov) else "differs",
                        f"Rig-like sweep ({rl['setup']['rows']} rows, noise {rl['setup']['noise_deg']} deg / "
                        f"{rl['setup']['noise_mm']} mm): the axis method's 95 % intervals hold the true value for "
                        f"{n_cov} of {len(cov)} parameters; the paper method's for {p_cov} of {len(pci) or len(cov)}."))
    t3 = rl["setup"]["table3"]
    for k, v in t3.items():
        if v["rig_report"] is None:
            continue
        u = _unit(k)
        gap = v["paper_method"] - v["rig_report"]
        out.append(_verdict(f"b.table3.{k}", "paper B Table 3", "agrees" if abs(gap) <= PAPER_B_TOL[u] else "differs",
                            f"{k} ({v['symbol']}): paper B's method {v['paper_method']} vs the SPMM rig's own report "
                            f"{v['rig_report']} {u} ({gap:+.2f}; the rig data are not public, so this row is the "
                            f"paper's, not re-run)."))

    mv = d["moving_axis"]
    err_v = mv["virtual_max_abs_error"]
    truth = mv["truth_vs_steer"]
    fixed = {m: {k: float(np.max(np.abs(np.asarray(truth[k]) - mv[m][k]))) for k in RESULT_KEYS} for m in ("axis", "paper")}
    ev = {u: max(v for k, v in err_v.items() if _unit(k) == u) for u in PAPER_B_TOL}
    ef = {u: max(v for m in fixed for k, v in fixed[m].items() if _unit(k) == u) for u in PAPER_B_TOL}
    ok = all(ev[u] <= PAPER_B_TOL[u] for u in PAPER_B_TOL)
    out.append(_verdict("b.moving.virtual", "paper B moving axis", "agrees" if ok else "differs",
                        f"Moving axis (multi-link-like; per degree of rotation about the axis: "
                        + ", ".join(f"{k} {v:+g}" for k, v in mv["rates"].items())
                        + "): the virtual-axis method follows the "
                        f"instantaneous truth within {ev['deg']:.3g} deg / {ev['mm']:.3g} mm over the sweep; one fixed "
                        f"axis (the axis and paper methods) is off by up to {ef['deg']:.3g} deg / {ef['mm']:.3g} mm, "
                        f"as paper B warns for multi-link suspensions."))
    return out, fixed


# ---------------------------------------------------------------------------------------------
# Figures, summary, page

def _figures(a: dict, b: dict, fig_dir: Path) -> dict:
    """Draw every figure into ``fig_dir``; returns name -> (path, caption)."""
    from ..kingpin.geometry import RESULT_KEYS
    from ..kingpin.plot import plot_sweep
    from ..report import paper_figures as pf

    figs = {}
    res = {RUN_LABELS[k]: v for k, v in a["results"].items()}
    hier_std = a["compare"]["schemes"]["hierarchical"]["std"]
    for ch, (num, title) in pf.PAPER_A_FIGURES.items():
        p = fig_dir / f"a_fig{num:02d}_{ch}.png"
        lim = 1.15 * max(float(np.max(np.abs(r.channel(ch)))) for r in a["results"].values())
        pf.paper_a_time_history(res, ch, p, ylim=(-lim, lim))
        figs[f"fig{num}"] = (p, f"Paper A Fig. {num} redrawn: {title}, every scheme on the same road (hierarchical "
                                f"std {hier_std[ch]:.3g}).")
    cmp = a["compare"]
    ours = {"hinf": cmp["schemes"]["hinf"]["control_cycle_ns"], "hierarchical": cmp["schemes"]["hierarchical"]["control_cycle_ns"],
            "hierarchical variant": a["variant"]["body"]["control_cycle_ns"],
            "paper's upper level only": a["diagnosis"]["paper_upper_level_cycle_ns"]}
    p = fig_dir / "a_fig05_cycle_time.png"
    pf.control_cycle_times(ours, cmp["paper_cycle_ms"], p, c_ns=a["ccode"]["ns"])
    figs["fig5"] = (p, "Paper A Fig. 5 beside ours: one control cycle per scheme (ours: compiled kernel, ns; paper: "
                       "Matlab 6.5, 1 GHz, ms) and the ratio hierarchical / centralized.")
    rows = cmp["table2"]
    p = fig_dir / "a_table2_reductions.png"
    pf.reductions(rows, {"paper": [r["paper_reduction_pct"] for r in rows],
                         "ours": [r["ours_reduction_pct"] for r in rows],
                         "ours, lateral skyhook": [r["ours_variant_reduction_pct"] for r in rows]}, p)
    figs["reductions"] = (p, "Table 2's reduction column: std of the hierarchical scheme against full-car "
                             "(centralized) control per channel, positive = lower; bars beyond ±100 % are clipped "
                             "and labelled.")
    fr = a["frf"]
    p = fig_dir / "a_road_to_seat.png"
    est = {RUN_LABELS[k]: v for k, v in fr["estimated"].items()}
    pf.road_to_seat(fr["f_hz"], fr["analytic"], (fr["f_est_hz"], est, {"passive, exact (both tracks)": fr["effective_passive"]}), p)
    figs["frf"] = (p, "Road-to-seat frequency responses: the passive car's exact response to each wheel input (left) and, "
                      "per run, the seat-acceleration spectrum over the road spectrum (mean of the two tracks) estimated "
                      "from the time histories (right; dashed: the passive car's exact value for two independent tracks).")
    rd = a["road"]
    p = fig_dir / "a_road_psd.png"
    pf.road_psd_classes({f"{k} road ({v['track']})": (v["n"], v["G"], v["fit_gd0"], v["fit_waviness"]) for k, v in rd.items()},
                        {f"{k} road ({v['track']})": (v["class"], v["class_gd0"]) for k, v in rd.items()}, p,
                        band=a["spec"].band)
    from ..report import paper_a_study_figures as sf

    p = fig_dir / "a_period_study.png"
    sf.period_study(a["periods"], [(r[0], r[1]) for r in PAPER_TABLE2], paper_a_periods.METRICS, p,
                    a["experiment"]["control_period_s"])
    figs["periods"] = (p, "Period study: each metric against the control period, both schemes, designs made for each "
                          "period and latency (solid: latency 0; dashed: latency = period; vertical lines: paper A's "
                          "periods; a gap: no verified design).")
    p = fig_dir / "a_pareto.png"
    sf.pareto(a["pareto"], p, paper_a_pareto.SATURATION_MAX)
    figs["pareto"] = (p, "Pareto fronts at 1 ms: seat a_w against suspension-travel and tyre-deflection rms, each "
                         "scheme's comfort weight swept (labels: scale on the default; open: saturated 1 % or more).")
    figs["road"] = (p, "The road every run drove: Welch PSD of the left track over the driven stretch against ISO 8608 "
                       "class D (vertical) and class A (lateral), with the class band and a least-squares fit.")

    r = b["repro"]
    data = r.data  # the synthesized steering tests behind each case
    p = fig_dir / "b_fig04_07_sweep.png"
    pf.kingpin_figure(plot_sweep, p, data["table2"])
    figs["b_sweep"] = (p, "Paper B Figs. 4-7 redrawn from our synthesized Adams-like sweep of the Table 2 geometry: "
                          "wheel angles and displacements against steer.")
    p = fig_dir / "b_table2_errors.png"
    pf.kingpin_table2_errors(b["dict"]["table2"], p)
    figs["b_table2"] = (p, "Paper B Table 2 as errors against the design values.")
    nz = b["noisy_table2"]
    p = fig_dir / "b_table2_noisy_intervals.png"
    pf.kingpin_intervals(nz["truth"], {"axis method": nz["axis"], "paper's method": nz["paper"]}, RESULT_KEYS, p)
    figs["b_noisy"] = (p, "The Table 2 sweep with rig noise: estimate minus design value with 95 % bootstrap intervals.")
    p = fig_dir / "b_table2_noisy_sweep.png"
    pf.kingpin_figure(plot_sweep, p, b["noisy_table2_test"])
    figs["b_noisy_sweep"] = (p, "The Table 2 sweep with rig noise (the curves of Figs. 4-7 as a rig would record them).")
    rl = b["dict"]["rig_like"]
    p = fig_dir / "b_rig_intervals.png"
    pf.kingpin_intervals(rl["truth"], {"axis method": rl["axis"], "paper's method": rl["paper"]}, RESULT_KEYS, p)
    figs["b_rig"] = (p, "Rig-like sweep with noise (Table 3 stand-in): estimate minus truth with 95 % bootstrap intervals.")
    p = fig_dir / "b_rig_sweep.png"
    pf.kingpin_figure(plot_sweep, p, data["rig_like"])
    figs["b_rig_sweep"] = (p, "The rig-like up-and-down sweep with noise.")
    p = fig_dir / "b_moving_axis.png"
    pf.kingpin_figure(r.plot, p)
    figs["b_moving"] = (p, "Moving axis (multi-link-like): the virtual-axis method's instantaneous parameters against the "
                           "truth; dotted: what one fixed axis gives.")
    return figs


def _finite(x):
    return None if x is None or not math.isfinite(float(x)) else float(x)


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
    cyc = {"hinf": bodies["hinf"]["control_cycle_ns"], "hierarchical": bodies["hierarchical"]["control_cycle_ns"],
           "hierarchical_variant": bodies["hierarchical_variant"]["control_cycle_ns"],
           "paper_upper_level_only": diag["paper_upper_level_cycle_ns"]}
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
                    "road": road, **paper_a_experiment.summary(a["experiment"]),
                    "period_study": a["periods"], "pareto": a["pareto"]},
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


def _add_variant(a: dict) -> None:
    """Our variant's std per Table 2 channel and its reduction against centralized H-inf."""
    vb = a["variant"]["body"]["std"]
    a["variant_rows"] = []
    for r in a["compare"]["table2"]:
        v = vb[r["channel"]]
        r["ours_hierarchical_variant"] = v
        r["ours_variant_reduction_pct"] = 100.0 * (1.0 - v / r["ours_hinf"])
        a["variant_rows"].append(v)


def reproduce(out_dir, *, quick: bool = False, cache_dir=None, use_cache: bool = True, progress=None,
              background: bool = True) -> dict:
    """Redo both papers' experiments and write ``report.html``, ``figures/*.png`` and ``summary.json``.

    Parameters
    ----------
    out_dir : path-like
        Output folder (created). Files are written to a temporary folder beside it and moved in
        only when everything succeeded.
    quick : bool
        The short run: a 6 s road and 100 bootstraps instead of 20 s and 400.
    cache_dir : path-like, optional
        Where verified H-infinity designs are cached (default
        :func:`chassiskit.study.design_cache.default_dir`).
    use_cache : bool
        Use the design cache at all (without it every design is synthesized in this process).
    progress : callable, optional
        ``progress(index, total, label)`` at the start of each of :data:`STEPS`.
    background : bool
        Synthesize the centralized design in a worker process while the rest runs (needs the cache).

    Returns
    -------
    dict
        The summary (the content of ``summary.json``), plus ``"paths"``.
    """
    from ..cli.common import dumps
    from . import design_cache as dc

    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError("exists and is not a folder", where=f"--out {out_dir}")
    s = Settings.for_mode(quick)
    t_start = time.perf_counter()
    timings: dict[str, float] = {}
    last = {"i": None, "t": t_start}

    def step(i: int) -> None:
        now = time.perf_counter()
        if last["i"] is not None:
            timings[STEPS[last["i"]]] = timings.get(STEPS[last["i"]], 0.0) + now - last["t"]
        last.update(i=i, t=now)
        if progress is not None:
            progress(i, len(STEPS), STEPS[i])

    cache = dc.DesignCache(cache_dir) if use_cache else None
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.reproduce-", dir=out_dir.parent))
    try:
        with contextlib.ExitStack() as stack:
            stack.enter_context(dc.installed(cache))
            step(0)
            if cache is not None and background:
                from ..vehicle import preset

                # The centralized design in a worker while this process runs paper B, compiles the
                # kernel and makes the quarter-car designs; the worker is stopped if this run fails.
                for job in cache.prefetch(preset("wu2014"), {}):
                    stack.callback(job.cancel)
                # the studies' centralized designs (the slow ones) in a second worker
                # (less the ones this process makes first: the experiment's 40 ms and the default design)
                Pc = paper_a_experiment.paper_periods(s.dt_s)["hinf"]
                own = {(Pc, 0.0), (Pc, Pc), (s.dt_s, 0.0)}
                studies = [c for c in paper_a_periods.cases(s.dt_s) + paper_a_pareto.cases() if c[0] == "hinf"
                           and (c[1].get("control_period_s"), c[1].get("latency_s")) not in own
                           and c[1] != paper_a_pareto.options("hinf", 1.0)[0]]
                jobs = cache.prefetch_laws(preset("wu2014"), s.dt_s, studies)
                for job in jobs:
                    stack.callback(job.cancel)
            step(1)
            b = run_paper_b(s)
            a = run_paper_a(s, step, jobs if cache is not None and background else ())
        _add_variant(a)
        va = paper_a_verdicts(a)
        vb, fixed = paper_b_verdicts(b)
        verdicts = va + vb
        step(10)
        fig_dir = tmp / "figures"
        figs = _figures(a, b, fig_dir)
        step(11)
        cache_stats = None if cache is None else {**cache.stats.to_dict(), "directory": str(cache.directory),
                                                  "notes": list(cache.notes)}
        now = time.perf_counter()
        timings[STEPS[last["i"]]] = timings.get(STEPS[last["i"]], 0.0) + now - last["t"]
        timings["total"] = now - t_start  # the page and summary are written within milliseconds after
        summ = summary(a, b, verdicts, fixed, s, dict(timings), cache_stats)
        from ..report.html import render

        html_text = render(*_page(a, b, summ, figs))
        (tmp / "summary.json").write_text(dumps(summ) + "\n")
        (tmp / "report.html").write_text(html_text, encoding="utf-8")
        _move_into(tmp, out_dir)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    summ["paths"] = {"report": str(out_dir / "report.html"), "summary": str(out_dir / "summary.json"),
                     "figures": str(out_dir / "figures")}
    return summ


def _move_into(tmp: Path, out_dir: Path) -> None:
    """Move the finished files from ``tmp`` into ``out_dir``: figures first, the page last."""
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "figures").mkdir(exist_ok=True)
    umask = os.umask(0)
    os.umask(umask)
    for f in sorted((tmp / "figures").iterdir()):
        os.chmod(f, 0o666 & ~umask)
        os.replace(f, out_dir / "figures" / f.name)
    for name in ("summary.json", "report.html"):
        os.chmod(tmp / name, 0o666 & ~umask)
        os.replace(tmp / name, out_dir / name)


# ---------------------------------------------------------------------------------------------
# The page

def _verdict_blocks(verdicts: list, prefix: str) -> list:
    from ..report.html import Verdict

    return [Verdict(v["status"], v["text"]) for v in verdicts if v["id"].startswith(prefix)]


def _short(v: dict) -> str:
    """'agrees (+2 %)' / 'differs (-67 %)' from a relative verdict's text."""
    import re

    m = re.search(r"(within [0-9.]+ %|by [+-][0-9.]+ %)", v["text"])
    return f"{v['status']} ({m.group(1)})" if m else v["status"]


def _page(a: dict, b: dict, summ: dict, figs: dict):
    """(title, subtitle, sections) of the report."""
    from ..kingpin.geometry import RESULT_KEYS
    from ..kingpin.reproduce import TABLE3_NOTE
    from ..report.html import Details, Figure, Para, Section, Table

    V = summ["verdicts"]
    byid = {v["id"]: v for v in V}
    cmp = a["compare"]
    rows = cmp["table2"]
    bodies = dict(cmp["schemes"], hierarchical_variant=a["variant"]["body"])
    s = summ["settings"]
    counts = summ["verdict_counts"]

    def fig(key):
        p, cap = figs[key]
        return Figure(p, cap)

    mode = "quick run (--quick)" if s["quick"] else "full run"
    sections = []
    head = [k for k in ("a.reduction.ours", "a.reduction.variant", "a.stability", "a.upper_level", "a.fig5.ratio",
                        "b.table2.ours_axis", "b.table2.ours_paper_method", "b.rig.coverage", "b.moving.virtual")]
    n_hinf = sum(1 for r in rows if byid[f"a.table2.hinf.{r['channel']}"]["status"] == "agrees")
    n_hier = sum(1 for r in rows if byid[f"a.table2.hier.{r['channel']}"]["status"] == "agrees")
    from ..report.html import Verdict

    sections.append(Section("Summary", [
        Para(f"Both source papers' experiments, redone by chassiskit {summ['chassiskit_version']} ({mode}: paper A road "
             f"{s['duration_s']:g} s at {s['dt_s'] * 1e3:g} ms steps, seed {s['seed']}; paper B with {s['n_boot']} "
             f"bootstrap replicates). Every verdict below is computed from the numbers on this page: "
             f"{counts['agrees']} agree, {counts['differs']} differ, {counts['note']} notes."),
        Verdict("agrees" if n_hinf == len(rows) else "differs",
                f"Paper A Table 2, absolute std: our centralized H-inf matches the paper's full-car control on {n_hinf} of "
                f"{len(rows)} channels, our hierarchical scheme the paper's hierarchical on {n_hier} of "
                f"{len(rows)} (tolerance {MATCH_TOL_PCT:g} %; the paper prints no units)."),
        *[Verdict(byid[k]["status"], byid[k]["text"]) for k in head if k in byid],
    ], "summary"))

    car = a["car"]
    items = list(car.to_dict().items())
    per = (len(items) + 2) // 3
    cols = [items[i * per:(i + 1) * per] for i in range(3)]
    t1 = Table(["parameter", "value"] * 3,
               [sum(([c[j][0], c[j][1]] if j < len(c) else ["", ""] for c in cols), []) for j in range(per)],
               "Paper A Table 1 vehicle (preset wu2014) [SI: kg, kg m², N/m, N s/m, m]", digits=6)
    road = s["road"]
    sections.append(Section("Paper A: set-up", [
        Para(f"Vehicle: paper A Table 1 (preset wu2014). Road: ISO 8608 class {road['road_class']} vertical, class "
             f"{road['lateral_class']} lateral, {road['speed_kmh']:g} km/h, {road['duration_s']:g} s, step "
             f"{road['dt_s']:g} s, seed {road['seed']}; wheels 1 and 3 share the left track, 2 and 4 the right, the "
             f"rear delayed by the wheelbase. Limits: suspension travel ±0.1 m, tyre deflection ±0.02 m, actuator "
             f"force 2000 N. Every scheme runs on the same road."),
        t1, *_verdict_blocks(V, "a.passive.")], "a-setup"))

    t2 = Table(["channel", "full-car: paper", "full-car: ours (centralized H-inf)", "hierarchical: paper",
                "hierarchical: ours", "hierarchical: ours, lateral skyhook", "reduction %: paper",
                "reduction %: ours", "reduction %: ours, lateral skyhook", "passive: ours",
                "passive: exact stationary"],
               [[r["label"], r["paper_full"], r["ours_hinf"], r["paper_hier"], r["ours_hierarchical"],
                 r["ours_hierarchical_variant"], r["paper_reduction_pct"], r["ours_reduction_pct"],
                 r["ours_variant_reduction_pct"], r["ours_passive"], a["stationary"][r["channel"]]] for r in rows],
               "Table 2 in the paper's layout: std of acceleration (ours in m/s² and rad/s²; the paper prints no "
               "units), reduction = hierarchical against full-car control")
    tv = Table(["channel", "centralized H-inf vs paper full-car", "hierarchical (ours) vs paper hierarchical"],
               [[r["label"], _short(byid[f"a.table2.hinf.{r['channel']}"]), _short(byid[f"a.table2.hier.{r['channel']}"])]
                for r in rows], f"Per-channel verdicts (tolerance {MATCH_TOL_PCT:g} %)")
    iso = Table(["scheme", "seat a_w (Wk) [m/s²]", "body z a_w (Wk) [m/s²]", "body y a_w (Wd) [m/s²]",
                 "seat VDV [m/s^1.75]", "travel beyond ±0.1 m", "tyre beyond ±0.02 m", "force clipped",
                 "closed-loop spectral radius", "H-inf gamma"],
                [[RUN_LABELS[k], v["iso2631"]["seat_z_aw"], v["iso2631"]["body_z_aw"], v["iso2631"]["body_y_aw"],
                  v["iso2631"]["seat_z_vdv"], _pct(v["limits"]["susp_travel_exceed_frac"]),
                  _pct(v["limits"]["tire_defl_exceed_frac"]), _pct(v["limits"]["force_saturated_frac"]),
                  v.get("closed_loop_spectral_radius"), v.get("gamma")] for k, v in bodies.items()],
                "ISO 2631-1 weighted RMS and limit fractions (fraction of time any corner is beyond the limit)")
    td, tz, tab = paper_a_hierarchical.tables(a, Table, _pct)
    sections.append(Section("Paper A: Table 2, comfort and limits", [
        t2, tv, Details("Every per-channel verdict in full", [Verdict(v["status"], v["text"]) for v in V
                                                            if v["id"].startswith("a.table2.")], open=False),
        *_verdict_blocks(V, "a.reduction."), fig("reductions"), iso, *_verdict_blocks(V, "a.stability"), td, tz,
        *_verdict_blocks(V, "a.upper_level"), tab,
        Para("Both hierarchical runs are ours: paper A's architecture (an upper level over eight quarter-car "
             "controllers, each on its own corner's measurements) with local designs robust to what the split "
             "ignores and a well-posed upper level (chassiskit.ride.control.hierarchical); the scheme exactly as the "
             "paper prints it is the ablation's last row."),
    ], "a-table2"))
    exp = a["experiment"]
    sections.append(Section("Paper A's experiment, as run by the paper", [
        Para(f"Paper A's Table 2 comes from its Sec. 4 item 6: the road sampled every {exp['road_sample_s']:g} s and "
             f"interpolated, each scheme's control period equal to its compute time per cycle (39.52 ms centralized, "
             f"11.63 ms hierarchical; here {exp['control_period_s']['hinf'] * 1e3:g} and "
             f"{exp['control_period_s']['hierarchical'] * 1e3:g} ms), with the command ready when the computation "
             "ends (latency = period). Both schemes use designs made for their period and latency "
             "(chassiskit.ride.control.sampled), verified in discrete time; the 1 ms designs Tustin-discretised at "
             "these periods are unstable. The equal-period table above separates the architecture from the sample "
             "rate: there both schemes run every 1 ms." + (" Quick mode runs 3 seeds on 6 s roads: its intervals are "
                                                            "wide." if summ["settings"]["quick"] else "")),
        *paper_a_experiment.tables(exp, Table),
        *_verdict_blocks(V, "a.experiment."),
        Para("Period study: both schemes at every period, latency 0 and = period, on the road of the tables above; "
             "the split of the experiment's gap into sample rate and architecture follows."),
        fig("periods"), paper_a_periods.table(a["periods"], Table, [(r[0], r[1]) for r in PAPER_TABLE2]),
        *_verdict_blocks(V, "a.period."),
        Para("Pareto fronts: a scheme's numbers at one weight say nothing about its architecture unless the "
             "constraints match; each front sweeps the scheme's comfort weight at equal timing (1 ms)."),
        fig("pareto"), paper_a_pareto.table(a["pareto"], Table),
        *_verdict_blocks(V, "a.pareto."),
    ], "a-experiment"))

    law_h, law_c = a["results"]["hierarchical"].info["law"], a["results"]["hinf"].info["law"]
    law_v = bodies["hierarchical_variant"]
    cyc = summ["paper_a"]["control_cycle_ns"]
    c_ns = summ["paper_a"]["c_cycle_ns"] or {}
    tc = Table(["scheme", "ours: one cycle [ns]", "ours, C99 -O2 [ns]", "paper: one cycle [ms]", "controller states",
                "synthesis [s]"],
               [["centralized H-inf", cyc["hinf"], c_ns.get("hinf"), cmp["paper_cycle_ms"]["hinf"], law_c.Ac.shape[0],
                 bodies["hinf"].get("synthesis_s")],
                ["hierarchical (ours)", cyc["hierarchical"], c_ns.get("hierarchical"), cmp["paper_cycle_ms"]["hierarchical"],
                 law_h.Ac.shape[0], bodies["hierarchical"].get("synthesis_s")],
                ["hierarchical, ours with lateral skyhook", cyc["hierarchical_variant"], None, None,
                 a["results"]["hierarchical_variant"].info["law"].Ac.shape[0], law_v.get("synthesis_s")],
                ["paper's printed upper level only (all local laws passive)", cyc["paper_upper_level_only"], None, None, 0,
                 None],
                ["ratio hierarchical / centralized", summ["paper_a"]["cycle_ratio_hier_over_hinf"]["ours"],
                 summ["paper_a"]["cycle_ratio_hier_over_hinf"]["ours_c"],
                 summ["paper_a"]["cycle_ratio_hier_over_hinf"]["paper"], None, None]],
               "Fig. 5: control-cycle compute time (ours: the law alone, measurements in, commands out, generated as "
               "code and compiled on its own, median over 15 batches of 2000 cycles; C99: the same law exported by "
               "ride export-c, double, compiled once, best of alternated rounds; "
               "in this run on this machine, so they move with the machine's load; "
               "paper: 100 cycles / 100 on Matlab 6.5, 1 GHz). Synthesis times are those measured when each design "
               "was made (it may come from the design cache).")
    sections.append(Section("Paper A: Fig. 5, control-cycle time", [tc, *_verdict_blocks(V, "a.fig5."), fig("fig5")], "a-fig5"))

    sections.append(Section("Paper A: Figs. 6-11, time histories", [
        Para("Each figure overlays the schemes on the same road; the paper draws only its two schemes (solid: "
             "hierarchical, dashed: full-car)."), *[fig(f"fig{n}") for n in range(6, 12)]], "a-figs"))

    tm = Table(["mode", "frequency [Hz]", "damping ratio", "dominant DOF", "energy share"],
               [[i + 1, m.frequency_hz, m.damping_ratio, m.dominant_dof, m.energy_share] for i, m in enumerate(a["modes"])],
               "Modes of the passive 14-DOF car")
    sections.append(Section("Paper A: modes and road-to-seat frequency responses",
                            [tm, fig("frf"), *_verdict_blocks(V, "a.frf.")], "a-modes"))
    rd = a["road"]
    tr = Table(["direction", "track", "length [m]", "class asked", "class Gd(n0) [m³]", "fitted Gd(n0) [m³]",
                "fitted waviness", "fitted class"],
               [[k, v["track"], v["length_m"], v["class"], v["class_gd0"], v["fit_gd0"], v["fit_waviness"], v["fit_class"]]
                for k, v in rd.items()], "The road against its ISO 8608 class (fit over 0.05-1 cycles/m)")
    sections.append(Section("Paper A: the road's PSD against its ISO 8608 class",
                            [tr, *_verdict_blocks(V, "a.road."), fig("road")], "a-road"))

    bd = b["dict"]
    tb = Table(["parameter", "symbol", "design", "paper", "ours: axis", "ours: paper's method", "paper - design",
                "ours paper's method - design", "ours paper's method - paper"],
               [[r["parameter"], r["symbol"], r["design"], r["paper"], r["ours_axis"], r["ours_paper_method"],
                 r["paper"] - r["design"], r["ours_paper_method"] - r["design"], r["ours_paper_method"] - r["paper"]]
                for r in bd["table2"]],
               "Paper B Table 2 (Adams model): design vs paper vs ours, on our synthesized sweep of the design geometry "
               f"(steer ±{bd['table2_setup']['steer_max_deg']:g} deg, {bd['table2_setup']['steps']} steps) [deg, mm]",
               digits=5,
               row_status=[byid[f"b.table2.vs_paper.{r['parameter']}"]["status"] for r in bd["table2"]])
    sections.append(Section("Paper B: Table 2", [
        tb, *_verdict_blocks(V, "b.table2.ours"), *_verdict_blocks(V, "b.table2.paper_claim"),
        *_verdict_blocks(V, "b.table2.vs_paper."), fig("b_table2")], "b-table2"))
    sections.append(Section("Paper B: Figs. 4-7, the steering sweep", [fig("b_sweep")], "b-figs"))

    nz = b["noisy_table2"]

    def ci(res, k):
        c = (res.get("ci95") or {}).get(k)
        return f"[{c[0]:.3f}, {c[1]:.3f}]" if c else None

    tnz = Table(["parameter", "design", "paper", "ours: axis", "axis 95 % interval", "design inside",
                 "ours: paper's method", "paper's method 95 % interval", "design inside"],
                [[k, nz["truth"][k], next((r["paper"] for r in bd["table2"] if r["parameter"] == k), None), nz["axis"][k],
                  ci(nz["axis"], k), nz["covered"]["axis"].get(k), nz["paper"][k], ci(nz["paper"], k),
                  nz["covered"]["paper"].get(k)] for k in RESULT_KEYS],
                f"The Table 2 sweep (±{nz['steer_max_deg']:g} deg, {nz['steps']} steps) with rig noise "
                f"{nz['noise_deg']} deg / {nz['noise_mm']} mm, seed {nz['seed']} [deg, mm]", digits=5,
                row_status=["agrees" if nz["covered"]["axis"].get(k) else "differs" for k in RESULT_KEYS])
    sections.append(Section("Paper B: the Table 2 sweep with realistic rig noise", [
        tnz, *_verdict_blocks(V, "b.noisy."), fig("b_noisy"), fig("b_noisy_sweep")], "b-noisy"))

    rl = bd["rig_like"]
    t3 = rl["setup"]["table3"]
    pci = rl["paper"].get("ci95") or {}
    trl = Table(["parameter", "truth (= paper's Table 3 method values)", "SPMM rig report (Table 3)", "ours: axis",
                 "axis 95 % interval", "truth inside", "ours: paper's method", "paper's method 95 % interval"],
                [[k, rl["truth"][k], (t3.get(k) or {}).get("rig_report"), rl["axis"][k],
                  f"[{rl['axis']['ci95'][k][0]:.3f}, {rl['axis']['ci95'][k][1]:.3f}]", rl["covered"][k], rl["paper"][k],
                  f"[{pci[k][0]:.3f}, {pci[k][1]:.3f}]" if k in pci else None] for k in RESULT_KEYS],
                "Rig-like up-and-down sweep with noise, 95 % bootstrap intervals [deg, mm]", digits=5,
                row_status=["agrees" if rl["covered"][k] else "differs" for k in RESULT_KEYS])
    sections.append(Section("Paper B: the sweep with realistic rig noise (Table 3 stand-in)", [
        Para(TABLE3_NOTE), trl, *_verdict_blocks(V, "b.rig."), *_verdict_blocks(V, "b.table3."), fig("b_rig"),
        fig("b_rig_sweep")], "b-rig"))

    mv = bd["moving_axis"]
    fixed = summ["paper_b"]["moving_axis"]["fixed_axis_max_abs_error"]
    tmv = Table(["parameter", "straight-ahead truth", "virtual: max |error|", "one fixed axis (axis method): max |error|",
                 "paper's method: max |error|"],
                [[k, mv["truth_straight_ahead"][k], mv["virtual_max_abs_error"][k], fixed["axis"][k], fixed["paper"][k]]
                 for k in RESULT_KEYS],
                f"Moving axis: largest error against the instantaneous truth over the sweep (virtual window "
                f"{mv['window_deg']:g} deg) [deg, mm]", digits=4)
    sections.append(Section("Paper B: a moving axis (multi-link-like), solved with virtual",
                            [tmv, *_verdict_blocks(V, "b.moving."), fig("b_moving")], "b-moving"))

    t = summ["timings_s"]
    notes = [Para(n) for n in bd["notes"]]
    cache = summ.get("design_cache")
    cache_txt = ("Design cache off: every H-inf design was synthesized in this run." if cache is None else
                 f"H-inf designs: {cache['hits']} loaded from the design cache and re-verified (stable closed loop, "
                 f"certified H-inf norm equal to the stored gamma within {100 * GAMMA_RTOL:g} %), {cache['background']} synthesized "
                 f"in a worker process, {cache['misses']} synthesized in this process, {cache['rejected']} cached files "
                 f"rejected; re-verification took {cache['verify_s']:.1f} s.")
    tt = Table(["step", "time [s]"], [[k, v] for k, v in t.items()], "Run time per step")
    sections.append(Section("How this page was made", [
        Para("chassiskit reproduce runs every scheme and method, computes each verdict from the numbers (agrees = "
             f"within {MATCH_TOL_PCT:g} % for paper A values, within {REDUCTION_TOL_PP:g} percentage points for "
             f"reductions, within paper B's stated {PAPER_B_TOL['deg']} deg / {PAPER_B_TOL['mm']} mm for paper B), "
             "and writes this page, figures/*.png and summary.json."),
        Para(cache_txt), *notes, *[Para(n) for n in (cache or {}).get("notes", [])], tt], "notes"))
    sub = (f"Paper A: Wu Long, J. Chongqing Univ. 37(4) 2014. Paper B: Guo, Li & Jing, Trans. CSAM 42(10) 2011. "
           f"Generated {summ['generated_utc']} by chassiskit {summ['chassiskit_version']}, {mode}.")
    return "chassiskit: the two source papers redone", sub, sections
