"""The verdict table the report opens with: one row per claim of each paper (the claim, the paper's
number, ours with its 95 % interval where there is one, the verdict, the reason in one line, the
page section), built from ``summary.json``'s numbers and verdicts.

A claim gathers the verdicts under its id prefixes (:data:`CLAIMS`); its verdict is ``differs``
when any of them differs, ``note`` when all are notes, else ``agrees``. A verdict that no claim
names gets a row of its own, so the table always accounts for every verdict.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .wu2014 import pareto, periods


@dataclass(frozen=True)
class Claim:
    """One row of the verdict table.

    Attributes
    ----------
    paper : str
        ``"A"`` or ``"B"``.
    claim : str
        What the paper claims (or what we check), in one line.
    paper_value : str
        The paper's number.
    ours : str
        Our number, with its 95 % interval where there is one.
    status : str
        ``agrees``, ``differs`` or ``note``.
    tally : str
        How many of the claim's verdicts agree (``"4 of 6"``), empty for a single verdict.
    reason : str
        Why, in one line.
    anchor : str
        The page section that shows the numbers.
    verdict_ids : tuple of str
        The verdicts of ``summary.json`` this row stands for.
    """

    paper: str
    claim: str
    paper_value: str
    ours: str
    status: str
    tally: str
    reason: str
    anchor: str
    verdict_ids: tuple


def _pp(x: float) -> str:
    return f"{x:+.1f}"


def _span(xs) -> str:
    xs = [float(x) for x in xs]
    return f"{min(xs):+.1f} to {max(xs):+.1f} %"


def _small(x: float) -> str:
    return f"{x:.2g}" if abs(x) >= 1e-3 else "< 0.001"


def _status(vs: list) -> str:
    st = {v["status"] for v in vs}
    return "differs" if "differs" in st else "note" if st == {"note"} else "agrees"


def _tally(vs: list) -> str:
    judged = [v for v in vs if v["status"] != "note"]
    if len(judged) < 2:
        return ""
    return f"{sum(v['status'] == 'agrees' for v in judged)} of {len(judged)}"


def _adder(rows: list, paper: str, pick):
    """``add(claim, paper_value, ours, reason, anchor, prefixes)``: a row of ``paper`` for the verdicts
    ``pick(prefixes)`` returns (none: no row)."""
    def add(claim, paper_value, ours, reason, anchor, prefixes):
        vs = pick(prefixes)
        if vs:
            rows.append(Claim(paper, claim, paper_value, ours, _status(vs), _tally(vs), reason, anchor,
                              tuple(v["id"] for v in vs)))
    return add


def _finite(xs) -> list:
    return [float(x) for x in xs if x is not None and np.isfinite(x)]


def _paper_a(summ: dict, pick) -> list:
    pa = summ["paper_a"]
    t2 = pa["table2"]
    paper_red = [r["paper_reduction_pct"] for r in t2]
    paper_span = f"{min(paper_red):.1f} to {max(paper_red):.1f} % lower"
    exp = {r["channel"]: r for r in pa["seeds"]["table2"]}
    P = pa["paper_experiment"]["control_period_s"]
    n_seeds = len(pa["seeds"]["seeds"])
    lo = _finite(exp[r["channel"]]["ours_reduction_pct_ci95"][0] for r in t2)
    hi = _finite(exp[r["channel"]]["ours_reduction_pct_ci95"][1] for r in t2)
    ci = f"95 %: {min(lo):+.0f} to {max(hi):+.0f}; " if lo and hi else ""
    eff = [e for e in (periods.effects(pa["period_study"], P, r["channel"]) for r in t2) if e is not None]
    split = (f"sample rate {_pp(np.mean([e['sample_rate_pct'] for e in eff]))} %, architecture "
             f"{_pp(np.mean([e['architecture_pct'] for e in eff]))} % (period study, mean)"
             if eff else "no split: a period-study design is missing")
    rho = pa["schemes"]["hierarchical"]["closed_loop_spectral_radius"]
    rho_v = pa["schemes"]["hierarchical_variant"]["closed_loop_spectral_radius"]
    worse = sum(1 for r in t2 if r["ours_reduction_pct"] < 0)
    rows = []
    add = _adder(rows, "A", pick)
    add(f"Hierarchical lowers every Table 2 std vs full-car control, as the paper ran it ({P['hinf'] * 1e3:g} / "
        f"{P['hierarchical'] * 1e3:g} ms)", paper_span,
        f"{_span(exp[r['channel']]['ours_reduction_pct_mean'] for r in t2)} ({ci}{n_seeds} seeds)", split,
        "a-experiment", ("a.experiment.",))
    add("The same, both schemes every 1 ms (the architecture alone)", paper_span,
        _span(r["ours_reduction_pct"] for r in t2),
        f"higher std than centralized on {worse} of {len(t2)} channels (spectral radius {rho:.4f})",
        "a-table2", ("a.reduction.ours",))
    worse_v = sum(1 for r in t2 if r["ours_variant_reduction_pct"] < 0)
    add("The same, ours with lateral skyhook, 1 ms", paper_span, _span(r["ours_variant_reduction_pct"] for r in t2),
        f"higher std on {worse_v} of {len(t2)} (radius {rho_v:.4f}); our centralized baseline", "a-table2",
        ("a.reduction.variant",))
    for key, what, paper_key, ours_key in (("hinf", "full-car (centralized) control", "paper_full", "ours_hinf"),
                                           ("hier", "hierarchical control", "paper_hier", "ours_hierarchical")):
        dev = [100.0 * (r[ours_key] / r[paper_key] - 1.0) for r in t2]
        add(f"Table 2 std, {what}", f"{min(r[paper_key] for r in t2):g} to {max(r[paper_key] for r in t2):g}",
            f"{_span(dev)} off", "the paper prints no units, weights, road length or seed", "a-table2",
            (f"a.table2.{key}.",))
    radius = pa["spectral_radius_by_mix"]
    add("The hierarchical scheme is stable (implied)", "stable",
        f"radius {max(radius['robust'].values()):.4f} (paper-literal {max(radius['paper'].values()):.4f})",
        "the paper-literal lateral designs destabilise the car", "a-table2", ("a.stability", "a.upper_level"))
    ps = pa["period_study"]
    n_ok = sum(1 for r in ps if r["std"] is not None)
    add("Period study (ours), 1-40 ms, latency 0 and = period", "—",
        f"{n_ok} of {len(ps)} designs verified, {len(periods.unstable(ps))} unstable",
        "splits the experiment's gap into sample rate and architecture", "a-periods", ("a.period.",))
    m = pareto.matched(pa["pareto"])
    at = "; ".join(f"{what} " + ("no match" if m[x]["ratio"] is None else f"{100.0 * (m[x]['ratio'] - 1.0):+.1f} %")
                   for x, what in (("susp_travel_rms_m", "travel"), ("tire_defl_rms_m", "tyre")))
    add("Pareto fronts (ours), 1 ms: hierarchical seat a_w at matched rms", "—", at,
        "one weight says nothing of an architecture: fronts do", "a-periods", ("a.pareto.",))
    cr = pa["cycle_ratio_hier_over_hinf"]
    add("Fig. 5: a hierarchical cycle is faster (time ratio)", f"{cr['paper']:.3f}",
        f"{cr['ours']:.3f}" + (f" (C99: {cr['ours_c']:.3f})" if cr.get("ours_c") else ""),
        "ours: the law alone, compiled; the paper's cycle content is not stated", "a-fig5", ("a.fig5.",))
    add("Our checks: stationary std, frequency response, road class", "—", "see the sections",
        "consistency of our simulation, not a claim of the paper", "a-setup", ("a.passive.", "a.frf.", "a.road."))
    return rows


def _paper_b(summ: dict, pick) -> list:
    pb = summ["paper_b"]
    tol = summ["settings"]["paper_b_tol"]
    tol_txt = f"{tol['deg']:g} deg / {tol['mm']:g} mm"
    t2 = pb["table2"]
    unit = lambda k: "deg" if k.endswith("_deg") else "mm"

    def worst(key, ref):
        e = {u: max(abs(r[key] - r[ref]) for r in t2 if unit(r["parameter"]) == u) for u in ("deg", "mm")}
        return f"{_small(e['deg'])} deg / {_small(e['mm'])} mm"

    rows = []
    add = _adder(rows, "B", pick)
    add(f"The method solves the Adams model's kingpin within {tol_txt}", worst("paper", "design"),
        f"axis {worst('ours_axis', 'design')}; paper's {worst('ours_paper_method', 'design')}",
        "ours on a synthesized sweep of the design geometry", "b-table2", ("b.table2.paper_claim", "b.table2.ours_"))
    add("Our paper-method values against the paper's", f"within {tol_txt}", f"{worst('ours_paper_method', 'paper')}",
        "no steer range or loaded radius in the paper", "b-table2", ("b.table2.vs_paper.",))
    nz = pb["table2_noisy"]["covered"]
    add("With rig noise, the 95 % intervals hold the design", "—",
        f"axis {sum(nz['axis'].values())} of {len(nz['axis'])}, paper's method "
        f"{sum(bool(v) for v in (nz.get('paper') or {}).values())} of {len(nz.get('paper') or {})}",
        "bootstrap over the sweep's rows", "b-noisy", ("b.noisy.",))
    rl = pb["rig_like"]
    add("Rig-like sweep (Table 3 stand-in): the intervals hold the truth", "—",
        f"axis {sum(bool(v) for v in rl['covered'].values())} of {len(rl['covered'])}",
        "the rig data are not public: synthesized, with noise", "b-rig", ("b.rig.",))
    add("Table 3: the method against the SPMM rig's own report", f"within {tol_txt}", "not re-run",
        "the paper's own numbers, as printed", "b-rig", ("b.table3.",))
    mv = pb["moving_axis"]
    ev = max(mv["virtual_max_abs_error"][k] for k in mv["virtual_max_abs_error"] if unit(k) == "deg")
    ef = max(v for m in mv["fixed_axis_max_abs_error"].values() for k, v in m.items() if unit(k) == "deg")
    add("A fixed axis fails on a multi-link (moving) axis", "warned",
        f"virtual {ev:.2g} deg worst, one fixed axis {ef:.2g} deg", "the virtual-axis method follows the axis",
        "b-moving", ("b.moving.",))
    return rows


def claims(summ: dict) -> list:
    """The verdict table's rows (:class:`Claim`), paper A first, from ``summ`` (the content of
    ``summary.json``); every verdict of ``summ["verdicts"]`` is in exactly one row."""
    verdicts = summ["verdicts"]
    taken: set = set()

    def pick(prefixes) -> list:
        out = [v for v in verdicts if v["id"] not in taken and any(v["id"].startswith(p) for p in prefixes)]
        taken.update(v["id"] for v in out)
        return out

    rows = _paper_a(summ, pick) + _paper_b(summ, pick)
    for v in verdicts:
        if v["id"] not in taken:
            taken.add(v["id"])
            rows.append(Claim(v["id"][0].upper(), v["section"], "—", "—", v["status"], "", v["text"][:120],
                              "summary", (v["id"],)))
    return rows
