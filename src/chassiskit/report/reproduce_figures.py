"""The figures of the reproduction page, drawn from the runs: one file each, with its caption
(the drawing itself is :mod:`.paper_figures` and :mod:`.paper_a_study_figures`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..reproduce import paper_a_pareto, paper_a_periods
from ..reproduce.paper_a import RUN_LABELS
from ..study.compare import PAPER_TABLE2

def draw_figures(a: dict, b: dict, fig_dir: Path) -> dict:
    """Draw every figure into ``fig_dir``; returns name -> (path, caption).

    ``a`` and ``b`` are the runs of :func:`chassiskit.reproduce.paper_a.run_paper_a` and
    :func:`chassiskit.reproduce.paper_b.run_paper_b`."""
    from ..kingpin.geometry import RESULT_KEYS
    from ..kingpin.plot import plot_sweep
    from . import paper_figures as pf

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
    cyc = a["cycles"]  # timed side by side once the designs are made (chassiskit.reproduce.paper_a_ccode)
    ours = {"hinf": cyc["hinf"], "hierarchical": cyc["hierarchical"], "hierarchical variant": cyc["hierarchical_variant"],
            "paper's upper level only": a["diagnosis"]["paper_upper_level_cycle_ns"]}
    p = fig_dir / "a_fig05_cycle_time.png"
    pf.control_cycle_times(ours, cmp["paper_cycle_ms"], p, c_ns=a["ccode"]["ns"])
    figs["fig5"] = (p, "Paper A Fig. 5 beside ours: one control cycle per scheme (ours: compiled kernel, ns; paper: "
                       "Matlab 6.5, 1 GHz, ms; ours the laws generated as code, compiled, best of alternated rounds) and the "
                       "ratio hierarchical / centralized.")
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
    figs["road"] = (p, "The road every run drove: Welch PSD of the left track over the driven stretch against ISO 8608 "
                       "class D (vertical) and class A (lateral), with the class band and a least-squares fit.")
    from . import paper_a_study_figures as sf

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
