"""The reproduction's page assembled: the summary on top, paper A's sections (:mod:`.wu2014.page`),
paper B's (:mod:`.guo2011.page`), and how the page was made; rendered by
:func:`chassiskit.report.html.render`."""

from __future__ import annotations

from ..report.html import Details, Link, Para, Section, Table
from ..report.page_parts import figure, verdict_block
from ..study.design_cache import GAMMA_RTOL
from .guo2011 import page as paper_b_page
from .guo2011.verdicts import PAPER_B_TOL
from .claims import claims
from .verdicts import MATCH_TOL_PCT
from .wu2014 import page as paper_a_page
from .wu2014.verdicts import REDUCTION_TOL_PP


#: The verdict table's link text per section anchor.
_SECTION_LABELS = {"a-setup": "set-up", "a-experiment": "paper's experiment", "a-table2": "Table 2, 1 ms",
                   "a-periods": "period study", "a-fig5": "Fig. 5", "b-table2": "B Table 2", "b-noisy": "rig noise",
                   "b-rig": "rig-like sweep", "b-moving": "moving axis"}


def page(a: dict, b: dict, summ: dict, figs: dict):
    """(title, subtitle, sections) of the report, from the runs ``a`` and ``b``, the summary
    ``summ`` (the content of ``summary.json``) and the drawn figures ``figs``."""
    V = summ["verdicts"]
    s = summ["settings"]
    counts = summ["verdict_counts"]
    bd = b["dict"]

    mode = "quick run (--quick)" if s["quick"] else "full run"
    rows = claims(summ)
    table = Table(["paper", "claim", "paper's number", "ours (95 % interval)", "verdict (k of n agree)", "why, in one line", "section"],
                  [[c.paper, c.claim, c.paper_value, c.ours, f"{c.status} ({c.tally})" if c.tally else c.status,
                    c.reason, Link(_SECTION_LABELS.get(c.anchor, c.anchor), f"#{c.anchor}")] for c in rows],
                  f"One row per claim: {counts['agrees']} verdicts agree, {counts['differs']} differ, "
                  f"{counts['note']} notes (tolerances: {MATCH_TOL_PCT:g} % on paper A's values, "
                  f"{REDUCTION_TOL_PP:g} points on its reductions, {PAPER_B_TOL['deg']} deg / "
                  f"{PAPER_B_TOL['mm']} mm on paper B's)", row_status=[c.status for c in rows],
                  row_data=[{"verdicts": " ".join(c.verdict_ids)} for c in rows], anchor="verdicts", wrap=True)
    sections = [Section("Verdicts", [
        table, figure(figs, "reductions"),
        Details("Every verdict in full, paper A", [verdict_block(v) for v in V if v["id"].startswith("a.")], open=False),
        Details("Every verdict in full, paper B", [verdict_block(v) for v in V if v["id"].startswith("b.")], open=False),
    ], "summary")]

    sections += paper_a_page.sections(a, summ, figs)
    sections += paper_b_page.sections(b, summ, figs)

    t = summ["timings_s"]
    notes = [Para(n) for n in bd["notes"]]
    cache = summ.get("design_cache")
    cache_txt = ("Design cache off: every H-inf design was synthesized in this run." if cache is None else
                 f"H-inf designs: {cache['hits']} loaded and re-verified (stable closed loop, certified H-inf norm "
                 f"equal to the stored gamma within {100 * GAMMA_RTOL:g} %), {cache.get('shipped', 0)} of them from the "
                 f"designs shipped with chassiskit; {cache['background']} synthesized in a worker process, "
                 f"{cache['misses']} in this process, {cache['rejected']} files rejected, "
                 f"{cache.get('known_failures', 0)} known synthesis failures not attempted again; re-verification "
                 f"took {cache['verify_s']:.1f} s.")
    tt = Table(["step", "time [s]"], [[k, v] for k, v in t.items()], "Run time per step")
    sections.append(Section("How this page was made", [
        Para("chassiskit reproduce runs every scheme and method, computes each verdict from the numbers (agrees = "
             f"within {MATCH_TOL_PCT:g} % for paper A values, within {REDUCTION_TOL_PP:g} percentage points for "
             f"reductions, within paper B's stated {PAPER_B_TOL['deg']} deg / {PAPER_B_TOL['mm']} mm for paper B), "
             "and writes this page, figures/*.png and summary.json."),
        Para(cache_txt), *notes, *[Para(n) for n in (cache or {}).get("notes", [])], tt], "notes"))
    when = summ["generated_utc"].replace("T", " ").replace("+00:00", " UTC")
    sub = (f"Paper A: Wu Long, J. Chongqing Univ. 37(4) 2014; paper B: Guo, Li & Jing, Trans. CSAM 42(10) 2011; "
           f"chassiskit {summ['chassiskit_version']}, {mode}, {when}.")
    return "chassiskit: the two source papers redone", sub, sections
