"""Paper B's figures of the reproduction page, drawn from the runs: one file each, with its caption
(the drawing itself is :mod:`.plots` and :mod:`chassiskit.kingpin.plot`)."""

from __future__ import annotations

from pathlib import Path


def draw_figures(b: dict, fig_dir: Path) -> dict:
    """Draw paper B's figures into ``fig_dir``; returns name -> (path, caption).

    ``b`` is the run of :func:`chassiskit.reproduce.guo2011.runs.run_paper_b`."""
    from ...kingpin.geometry import RESULT_KEYS
    from ...kingpin.plot import plot_sweep
    from . import plots as pf

    figs = {}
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
