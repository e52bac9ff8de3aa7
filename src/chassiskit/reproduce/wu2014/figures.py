"""Paper A's figures of the reproduction page, drawn from the runs: one file each, with its caption
(the drawing itself is :mod:`.plots` and :mod:`.study_plots`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import experiment, pareto, periods
from .runs import RUN_LABELS
from .table2 import PAPER_TABLE2


def draw_figures(a: dict, fig_dir: Path) -> dict:
    """Draw paper A's figures into ``fig_dir``; returns name -> (path, caption).

    ``a`` is the run of :func:`chassiskit.reproduce.wu2014.runs.run_paper_a`."""
    from . import plots as pf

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
    cyc = a["cycles"]  # timed side by side once the designs are made (chassiskit.reproduce.wu2014.ccode)
    ours = {"hinf": cyc["hinf"], "hierarchical": cyc["hierarchical"], "hierarchical variant": cyc["hierarchical_variant"],
            "paper's upper level only": a["diagnosis"]["paper_upper_level_cycle_ns"]}
    p = fig_dir / "a_fig05_cycle_time.png"
    pf.control_cycle_times(ours, cmp["paper_cycle_ms"], p, c_ns=a["ccode"]["ns"])
    figs["fig5"] = (p, "Paper A Fig. 5 beside ours: one control cycle per scheme (ours: compiled kernel, ns; paper: "
                       "Matlab 6.5, 1 GHz, ms; ours the laws generated as code, compiled, best of alternated rounds) and the "
                       "ratio hierarchical / centralized.")
    rows = cmp["table2"]
    p = fig_dir / "a_table2_reductions.png"
    exp = experiment.table2(a["experiment"], "period")
    P = a["experiment"]["control_period_s"]
    pf.reductions(rows, {
        "paper": ([r["paper_reduction_pct"] for r in rows], None),
        f"ours, as the paper ran it ({P['hinf'] * 1e3:g} / {P['hierarchical'] * 1e3:g} ms, latency = period; "
        f"mean of {len(a['experiment']['seeds'])} seeds)":
            ([r["ours_reduction_pct_mean"] for r in exp], [r["ours_reduction_pct_ci95"] for r in exp]),
        "ours, both every 1 ms": ([r["ours_reduction_pct"] for r in rows], None),
        "ours with lateral skyhook, 1 ms": ([r["ours_variant_reduction_pct"] for r in rows], None)}, p)
    figs["reductions"] = (p, "Paper A Table 2's reduction column, the paper's beside ours: std of the hierarchical "
                             "scheme against full-car (centralized) control per channel, positive = lower; error "
                             "bars: 95 % Student-t intervals over the seeds; bars beyond ±100 % are clipped and "
                             "labelled.")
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
    from . import study_plots as sf

    p = fig_dir / "a_period_study.png"
    sf.period_study(a["periods"], [(r[0], r[1]) for r in PAPER_TABLE2], periods.METRICS, p,
                    a["experiment"]["control_period_s"])
    figs["periods"] = (p, "Period study: each metric against the control period, both schemes, designs made for each "
                          "period and latency (solid: latency 0; dashed: latency = period; vertical lines: paper A's "
                          "periods; a gap: no verified design).")
    p = fig_dir / "a_pareto.png"
    sf.pareto(a["pareto"], p, pareto.SATURATION_MAX)
    figs["pareto"] = (p, "Pareto fronts at 1 ms: seat a_w against suspension-travel and tyre-deflection rms, each "
                         "scheme's comfort weight swept (labels: scale on the default; open: saturated 1 % or more).")

    return figs
