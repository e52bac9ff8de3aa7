"""The reproduction's page assembled: the summary on top, paper A's sections (:mod:`.wu2014.page`),
paper B's (:mod:`.guo2011.page`), and how the page was made; rendered by
:func:`chassiskit.report.html.render`."""

from __future__ import annotations

from ..report.html import Para, Section, Table, Verdict
from ..study.design_cache import GAMMA_RTOL
from .guo2011 import page as paper_b_page
from .guo2011.verdicts import PAPER_B_TOL
from .verdicts import MATCH_TOL_PCT
from .wu2014 import page as paper_a_page
from .wu2014.verdicts import REDUCTION_TOL_PP


def page(a: dict, b: dict, summ: dict, figs: dict):
    """(title, subtitle, sections) of the report, from the runs ``a`` and ``b``, the summary
    ``summ`` (the content of ``summary.json``) and the drawn figures ``figs``."""
    V = summ["verdicts"]
    byid = {v["id"]: v for v in V}
    rows = a["compare"]["table2"]
    s = summ["settings"]
    counts = summ["verdict_counts"]
    bd = b["dict"]

    mode = "quick run (--quick)" if s["quick"] else "full run"
    sections = []
    head = [k for k in ("a.reduction.ours", "a.reduction.variant", "a.stability", "a.upper_level", "a.fig5.ratio",
                        "b.table2.ours_axis", "b.table2.ours_paper_method", "b.rig.coverage", "b.moving.virtual")]
    n_hinf = sum(1 for r in rows if byid[f"a.table2.hinf.{r['channel']}"]["status"] == "agrees")
    n_hier = sum(1 for r in rows if byid[f"a.table2.hier.{r['channel']}"]["status"] == "agrees")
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

    sections += paper_a_page.sections(a, summ, figs)
    sections += paper_b_page.sections(b, summ, figs)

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
