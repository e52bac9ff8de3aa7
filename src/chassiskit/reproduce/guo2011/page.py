"""The paper-B part of the reproduction page: Table 2, Figs. 4-7, the Table 2 sweep with rig noise,
the rig-like sweep standing in for Table 3, and the moving axis. Prose and layout only: every
number comes from the run and the summary."""

from __future__ import annotations

from ...kingpin.geometry import RESULT_KEYS
from .runs import TABLE3_NOTE
from ...report.html import Para, Section, Table
from ...report.page_parts import figure, verdict_blocks


def sections(b: dict, summ: dict, figs: dict) -> list:
    """The page's paper-B sections, from the run ``b`` (:func:`chassiskit.reproduce.guo2011.runs.run_paper_b`),
    the summary ``summ`` and the drawn figures ``figs``."""
    V = summ["verdicts"]
    byid = {v["id"]: v for v in V}

    def fig(key):
        return figure(figs, key)

    sections = []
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
        tb, *verdict_blocks(V, "b.table2.ours"), *verdict_blocks(V, "b.table2.paper_claim"),
        *verdict_blocks(V, "b.table2.vs_paper."), fig("b_table2")], "b-table2"))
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
        tnz, *verdict_blocks(V, "b.noisy."), fig("b_noisy"), fig("b_noisy_sweep")], "b-noisy"))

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
        Para(TABLE3_NOTE), trl, *verdict_blocks(V, "b.rig."), *verdict_blocks(V, "b.table3."), fig("b_rig"),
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
                            [tmv, *verdict_blocks(V, "b.moving."), fig("b_moving")], "b-moving"))
    return sections
