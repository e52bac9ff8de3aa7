"""The paper-A part of the reproduction page: set-up, Table 2, the paper's experiment with the
period study and Pareto fronts, Fig. 5, Figs. 6-11, modes and the road. Prose and layout only:
every number comes from the run and the summary."""

from __future__ import annotations

from ...ride.metrics import Limits
from . import diagnosis, experiment, pareto, periods
from .runs import RUN_LABELS
from ..verdicts import MATCH_TOL_PCT, pct
from .table2 import PAPER_TABLE2
from ...report.html import Details, Para, Section, Table, Verdict
from ...report.page_parts import figure, short, verdict_blocks


def ablation_finding(top: dict, ablation: list, label: dict) -> str:
    """What the ablation says of the largest change ``top`` (a row of
    :func:`chassiskit.reproduce.wu2014.nonlinear_car.rows`): each ablation's change of the same scheme and
    channel, and, when one element alone gives at least 80 % of the change and every element but it less
    than 20 %, that this element accounts for it."""
    ch, scheme = top["channel"], top["scheme"]
    mine = [r for r in ablation if r["scheme"] == scheme and f"{ch}_change_pct" in r]
    if not mine:
        return ""
    full = top["change_pct"]
    got = {r["ablation"]: r[f"{ch}_change_pct"] for r in mine}
    text = (f"Ablation ({label[scheme]}, {ch}; {full:+.0f} % with every element): "
            + "; ".join(f"{k} {v:+.0f} %" for k, v in got.items()) + ".")
    for r in mine:
        if len(r["kept"]) != 1:
            continue
        (el,) = r["kept"]
        rest = [o for o in mine if o is not r and el not in o["kept"]]
        if rest and abs(got[r["ablation"]]) >= 0.8 * abs(full) and all(abs(got[o["ablation"]]) < 0.2 * abs(full) for o in rest):
            text += f" The element {el} alone accounts for the change."
    return text


def nonlinear_section(rows: list, ablation: list = ()) -> Section:
    """Paper A's schemes on the Table 1 car with end stops, tyre lift-off, a digressive damper and a 10 Hz
    actuator, beside the linear car (:mod:`chassiskit.reproduce.wu2014.nonlinear_car`), and the ablation
    that separates the elements' effects (:func:`chassiskit.reproduce.wu2014.nonlinear_car.ablation`)."""
    from ...ride.fullcar import OUTPUT_UNITS
    from .nonlinear_car import ABLATION_CHANNELS, ELEMENTS, SCHEMES

    label = {"passive": "passive", "hinf": "centralized H-inf", "hierarchical": "hierarchical 4WIV"}
    by = {(r["scheme"], r["channel"]): r for r in rows}
    channels = list(dict.fromkeys(r["channel"] for r in rows))
    cols = ["channel"] + [f"{label[k]}: {what}" for k in SCHEMES for what in ("linear", "nonlinear", "change %")]
    body = [[f"{ch} [{OUTPUT_UNITS[ch]}]"] + sum(([by[k, ch]["linear_std"], by[k, ch]["nonlinear_std"],
                                                  by[k, ch]["change_pct"]] for k in SCHEMES), []) for ch in channels]
    t = Table(cols, body, "Std of each Table 2 channel on the linear Table 1 car and on the same car with the "
              "elements named above, same road and designs", digits=3)
    top = max(rows, key=lambda r: abs(r["change_pct"]))
    frac = "; ".join(f"{label[k]} {100 * by[k, channels[0]]['lift_off_frac']:.1f} % / "
                     f"{100 * by[k, channels[0]]['bump_stop_frac']:.1f} %" for k in SCHEMES)
    parts = [
        Para(f"Paper A's plant is linear and its actuators ideal. Here the same designs (made on the linear model) "
             f"run on the Table 1 car with bump and rebound stops {1000 * ELEMENTS['bump_stop_clearance_m']:g} mm "
             f"from the static position, tyre lift-off, a digressive damper and a "
             f"{ELEMENTS['actuator_bandwidth_hz']:g} Hz actuator lag. Time with any wheel off the ground / any stop "
             f"engaged: {frac}. Largest change: {label[top['scheme']]}, {top['channel']} {top['change_pct']:+.0f} %. "
             "Not a claim of the paper: how far its conclusions carry to a car that behaves like one."),
        t]
    finding = ablation_finding(top, list(ablation), label)
    if finding:
        parts.append(Para(finding))
    if ablation:
        parts.append(Table(["ablation", "scheme"] + [f"{ch}: change %" for ch in ABLATION_CHANNELS],
                           [[r["ablation"], label[r["scheme"]]] + [r[f"{ch}_change_pct"] for ch in ABLATION_CHANNELS]
                            for r in ablation],
                           "The same designs on the Table 1 car with only some of the elements: each std's change from "
                           "the linear car, same road", digits=3))
    return Section("Paper A's schemes on a car with end stops, lift-off and a 10 Hz actuator", parts, "a-nonlinear")


def sections(a: dict, summ: dict, figs: dict) -> list:
    """The page's paper-A sections, from the run ``a`` (:func:`chassiskit.reproduce.wu2014.runs.run_paper_a`),
    the summary ``summ`` (its verdicts) and the drawn figures ``figs``."""
    V = summ["verdicts"]
    byid = {v["id"]: v for v in V}
    cmp = a["compare"]
    rows = cmp["table2"]
    bodies = dict(cmp["schemes"], hierarchical_variant=a["variant"]["body"])
    s = summ["settings"]

    def fig(key):
        return figure(figs, key)

    sections = []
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
             f"rear delayed by the wheelbase. Limits: suspension travel ±{Limits().susp_travel_m:g} m, tyre deflection "
             f"±{Limits().tire_defl_m:g} m, actuator force {Limits().force_n:g} N. Every scheme runs on the same road."),
        t1, *verdict_blocks(V, "a.passive.")], "a-setup"))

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
               [[r["label"], short(byid[f"a.table2.hinf.{r['channel']}"]), short(byid[f"a.table2.hier.{r['channel']}"])]
                for r in rows], f"Per-channel verdicts (tolerance {MATCH_TOL_PCT:g} %)")
    iso = Table(["scheme", "seat a_w (Wk) [m/s²]", "body z a_w (Wk) [m/s²]", "body y a_w (Wd) [m/s²]",
                 "seat VDV [m/s^1.75]", "travel beyond ±0.1 m", "tyre beyond ±0.02 m", "force clipped",
                 "closed-loop spectral radius", "H-inf gamma"],
                [[RUN_LABELS[k], v["iso2631"]["seat_z_aw"], v["iso2631"]["body_z_aw"], v["iso2631"]["body_y_aw"],
                  v["iso2631"]["seat_z_vdv"], pct(v["limits"]["susp_travel_exceed_frac"]),
                  pct(v["limits"]["tire_defl_exceed_frac"]), pct(v["limits"]["force_saturated_frac"]),
                  v.get("closed_loop_spectral_radius"), v.get("gamma")] for k, v in bodies.items()],
                "ISO 2631-1 weighted RMS and limit fractions (fraction of time any corner is beyond the limit)")
    td, tz, tab = diagnosis.tables(a, Table, pct)
    exp = a["experiment"]
    P = exp["control_period_s"]
    sections.append(Section("Paper A's experiment, as run by the paper", [
        Para(f"Paper A's Table 2 comes from its Sec. 4 item 6: the road sampled every {exp['road_sample_s']:g} s and "
             f"interpolated, each scheme's control period equal to its compute time per cycle (39.52 ms centralized, "
             f"11.63 ms hierarchical; here {P['hinf'] * 1e3:g} and {P['hierarchical'] * 1e3:g} ms), the command "
             "ready when the computation ends (latency = period)."),
        Para("Both schemes use designs made for their period and latency (chassiskit.ride.control.sampled), verified "
             "in discrete time; the 1 ms designs Tustin-discretised at these periods are unstable. The equal-period "
             "comparison below separates the architecture from the sample rate." + (
                 " Quick mode runs 3 seeds on 6 s roads: its intervals are wide." if summ["settings"]["quick"] else "")),
        *experiment.tables(exp, Table),
        *verdict_blocks(V, "a.experiment."),
    ], "a-experiment"))
    sections.append(Section("Paper A: Table 2 at equal periods (1 ms), comfort and limits", [
        Para("Both hierarchical runs are ours: paper A's architecture (an upper level over eight quarter-car "
             "controllers, each on its own corner's measurements) with local designs robust to what the split "
             "ignores and a well-posed upper level (chassiskit.ride.control.hierarchical); the scheme exactly as the "
             "paper prints it is the ablation's last row. The reductions are drawn in the verdicts' figure."),
        t2, tv, Details("Every per-channel verdict in full", [Verdict(v["status"], v["text"]) for v in V
                                                            if v["id"].startswith("a.table2.")], open=False),
        *verdict_blocks(V, "a.reduction."), iso, *verdict_blocks(V, "a.stability"), td, tz,
        *verdict_blocks(V, "a.upper_level"), tab,
    ], "a-table2"))
    sections.append(Section("Paper A: period study and Pareto fronts", [
        Para("Period study: both schemes at every period, latency 0 and = period, on the road of the equal-period "
             "table; the split of the experiment's gap into sample rate and architecture follows."),
        fig("periods"), periods.table(a["periods"], Table, [(r[0], r[1]) for r in PAPER_TABLE2]),
        *verdict_blocks(V, "a.period."),
        Para("Pareto fronts: a scheme's numbers at one weight say nothing about its architecture unless the "
             "constraints match; each front sweeps the scheme's comfort weight at equal timing (1 ms)."),
        fig("pareto"), pareto.table(a["pareto"], Table),
        *verdict_blocks(V, "a.pareto."),
    ], "a-periods"))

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
               "in this run on the host that ran the report, so they move with its load; "
               "paper: 100 cycles / 100 on Matlab 6.5, 1 GHz). Synthesis times are those measured when each design "
               "was made (it may come from the design cache).")
    sections.append(Section("Paper A: Fig. 5, control-cycle time", [tc, *verdict_blocks(V, "a.fig5."), fig("fig5")], "a-fig5"))
    sections.append(nonlinear_section(a["nonlinear_car"], a.get("nonlinear_ablation", ())))

    sections.append(Section("Paper A: Figs. 6-11, time histories", [
        Para("Each figure overlays the schemes on the same road; the paper draws only its two schemes (solid: "
             "hierarchical, dashed: full-car)."), *[fig(f"fig{n}") for n in range(6, 12)]], "a-figs"))

    tm = Table(["mode", "frequency [Hz]", "damping ratio", "dominant DOF", "energy share"],
               [[i + 1, m.frequency_hz, m.damping_ratio, m.dominant_dof, m.energy_share] for i, m in enumerate(a["modes"])],
               "Modes of the passive 14-DOF car")
    sections.append(Section("Paper A: modes and road-to-seat frequency responses",
                            [tm, fig("frf"), *verdict_blocks(V, "a.frf.")], "a-modes"))
    rd = a["road"]
    tr = Table(["direction", "track", "length [m]", "class asked", "class Gd(n0) [m³]", "fitted Gd(n0) [m³]",
                "fitted waviness", "fitted class"],
               [[k, v["track"], v["length_m"], v["class"], v["class_gd0"], v["fit_gd0"], v["fit_waviness"], v["fit_class"]]
                for k, v in rd.items()], "The road against its ISO 8608 class (fit over 0.05-1 cycles/m)")
    sections.append(Section("Paper A: the road's PSD against its ISO 8608 class",
                            [tr, *verdict_blocks(V, "a.road."), fig("road")], "a-road"))
    return sections
