"""Paper B's verdicts: Table 2 against the design and the paper, the noisy and rig-like sweeps'
intervals, Table 3, and the moving axis."""

from __future__ import annotations

import numpy as np

from ...kingpin.geometry import RESULT_KEYS
from ..verdicts import verdict

#: Paper B's stated accuracy of its method (max error 0.05 deg, 0.5 mm against the Adams design).
PAPER_B_TOL = {"deg": 0.05, "mm": 0.5}


def _unit(key: str) -> str:
    return "deg" if key.endswith("_deg") else "mm"


def paper_b_verdicts(b: dict) -> tuple[list[dict], dict]:
    """Every paper-B verdict, computed from the run ``b`` (:func:`chassiskit.reproduce.guo2011.runs.run_paper_b`), and the moving
    axis's fixed-axis errors (method -> parameter -> largest error against the instantaneous
    truth over the sweep [deg or mm])."""
    d = b["dict"]
    out = []
    rows = d["table2"]
    for method, key in (("our axis method", "ours_axis"), ("our implementation of the paper's method", "ours_paper_method")):
        errs = {r["parameter"]: r[key] - r["design"] for r in rows}
        worst = {u: max((abs(v) for k, v in errs.items() if _unit(k) == u), default=0.0) for u in PAPER_B_TOL}
        ok = all(worst[u] <= PAPER_B_TOL[u] for u in PAPER_B_TOL)
        out.append(verdict(f"b.table2.{key}", "paper B Table 2", "agrees" if ok else "differs",
                           f"Against the Adams design values, {method} is off by at most {worst['deg']:.3g} deg and "
                           f"{worst['mm']:.3g} mm; paper B claims its method within {PAPER_B_TOL['deg']} deg / "
                           f"{PAPER_B_TOL['mm']} mm."))
    perr = {r["parameter"]: r["paper"] - r["design"] for r in rows}
    pw = {u: max(abs(v) for k, v in perr.items() if _unit(k) == u) for u in PAPER_B_TOL}
    out.append(verdict("b.table2.paper_claim", "paper B Table 2",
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
        out.append(verdict(f"b.table2.vs_paper.{r['parameter']}", "paper B Table 2", "agrees" if ok else "differs", txt))

    nz = b["noisy_table2"]
    for m, label in (("axis", "axis method"), ("paper", "paper's method")):
        c = nz["covered"][m]
        out.append(verdict(f"b.noisy.{m}", "paper B Table 2 with rig noise",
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
    out.append(verdict("b.rig.coverage", "paper B rig-like sweep", "agrees" if n_cov == len(cov) else "differs",
                       f"Rig-like sweep ({rl['setup']['rows']} rows, noise {rl['setup']['noise_deg']} deg / "
                       f"{rl['setup']['noise_mm']} mm): the axis method's 95 % intervals hold the true value for "
                       f"{n_cov} of {len(cov)} parameters; the paper method's for {p_cov} of {len(pci) or len(cov)}."))
    t3 = rl["setup"]["table3"]
    for k, v in t3.items():
        if v["rig_report"] is None:
            continue
        u = _unit(k)
        gap = v["paper_method"] - v["rig_report"]
        out.append(verdict(f"b.table3.{k}", "paper B Table 3", "agrees" if abs(gap) <= PAPER_B_TOL[u] else "differs",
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
    out.append(verdict("b.moving.virtual", "paper B moving axis", "agrees" if ok else "differs",
                       f"Moving axis (multi-link-like; per degree of rotation about the axis: "
                       + ", ".join(f"{k} {v:+g}" for k, v in mv["rates"].items())
                       + "): the virtual-axis method follows the "
                       f"instantaneous truth within {ev['deg']:.3g} deg / {ev['mm']:.3g} mm over the sweep; one fixed "
                       f"axis (the axis and paper methods) is off by up to {ef['deg']:.3g} deg / {ef['mm']:.3g} mm, "
                       f"as paper B warns for multi-link suspensions."))
    return out, fixed
