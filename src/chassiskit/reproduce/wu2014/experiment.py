"""Paper A's experiment as the paper ran it: each scheme's control period is its compute time.

Paper A Sec. 4 item 6: the road is sampled every 0.02 s and each scheme's next control cycle
uses the road value interpolated at the time its own computation finishes; 100 cycles took
3.952 s (centralized) and 1.163 s (hierarchical), so the centralized controller acts every
39.52 ms and the hierarchical one every 11.63 ms. Here:

* periods: the paper's, rounded to the simulation step (40 and 12 ms at 1 ms);
* road: :attr:`chassiskit.ride.road.RoadSpec.sample_s` = 0.02 s (linear interpolation);
* designs: made for each period and latency (:mod:`chassiskit.ride.control.sampled`); the
  continuous designs Tustin-discretised at these periods are unstable (radius 1.09 at 40 ms
  centralized, 4.1 at 12 ms hierarchical);
* latency: equal to the period (the command is ready when the computation that took the period
  ends: the reading of item 6 the verdicts use) and 0 (the command applied at the control
  instant), both reported;
* several seeds: each reduction ``100 (1 - std_hier / std_hinf)`` per seed, its mean and a 95 %
  Student-t interval over the seeds (:func:`interval`).

A reduction "agrees" with the paper only when the paper's value is inside the interval or within
:data:`chassiskit.reproduce.wu2014.verdicts.REDUCTION_TOL_PP` of it.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .table2 import PAPER_CYCLE_MS, PAPER_TABLE2

#: The road's sample interval in paper A Sec. 4 item 6 [s].
ROAD_SAMPLE_S = 0.02


def paper_periods(dt_s: float) -> dict:
    """Paper A's per-cycle compute times rounded to whole simulation steps [s]."""
    return {k: max(1, round(ms * 1e-3 / dt_s)) * dt_s for k, ms in PAPER_CYCLE_MS.items()}


def interval(x, level: float = 0.95) -> tuple[float, float, float]:
    """Mean and two-sided Student-t interval of the mean of ``x`` (``nan`` bounds for one value)."""
    from scipy import stats

    x = np.asarray(x, float)
    m = float(x.mean())
    if x.size < 2:
        return m, float("nan"), float("nan")
    h = float(stats.t.ppf(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / np.sqrt(x.size))
    return m, m - h, m + h


def run(car, spec, seeds, latencies=("zero", "period"), designs=None) -> dict:
    """Passive, centralized at its paper period and hierarchical at its own, on the 0.02 s road, per seed;
    ``designs`` provides the H-infinity designs (:mod:`chassiskit.ride.control.design_source`).

    Returns ``{"control_period_s", "road_sample_s", "seeds", "runs": {latency: {seed: {scheme: body}}}}``
    (bodies as ``ride simulate --json``).
    """
    from ...ride import road as _road
    from ...study.case import Case, run_case

    periods = paper_periods(spec.dt_s)
    runs = {}
    for lat in latencies:
        runs[lat] = {}
        for seed in seeds:
            sp = replace(spec, seed=int(seed), sample_s=ROAD_SAMPLE_S)
            w = _road.generate(sp, car.wheelbase)
            bodies = {"passive": run_case(Case(car, "passive", wheel_input=w))[1]}
            for name in ("hinf", "hierarchical"):
                P = periods[name]
                case = Case(car, name, wheel_input=w, control_period_s=P, latency_s=0.0 if lat == "zero" else P,
                            controller_options={"design": "sampled"}, designs=designs)
                bodies[name] = run_case(case)[1]
            runs[lat][int(seed)] = bodies
    return {"control_period_s": periods, "road_sample_s": ROAD_SAMPLE_S, "seeds": [int(s) for s in seeds], "runs": runs}


def table2(exp: dict, latency: str = "zero") -> list[dict]:
    """Table 2 under the paper's experiment: mean std over the seeds per scheme, the reduction of
    the means, and the per-seed reductions' mean and 95 % interval."""
    runs = exp["runs"][latency]
    out = []
    for ch, label, pf, ph, pr in PAPER_TABLE2:
        h = np.array([runs[s]["hinf"]["std"][ch] for s in exp["seeds"]])
        g = np.array([runs[s]["hierarchical"]["std"][ch] for s in exp["seeds"]])
        p = np.array([runs[s]["passive"]["std"][ch] for s in exp["seeds"]])
        red = 100.0 * (1.0 - g / h)
        m, lo, hi = interval(red)
        out.append({"channel": ch, "label": label, "paper_full": pf, "paper_hier": ph, "paper_reduction_pct": pr,
                    "ours_passive": float(p.mean()), "ours_hinf": float(h.mean()), "ours_hierarchical": float(g.mean()),
                    "ours_reduction_pct": float(100.0 * (1.0 - g.mean() / h.mean())),
                    "ours_reduction_pct_mean": m, "ours_reduction_pct_ci95": [lo, hi]})
    return out


def summary(exp: dict) -> dict:
    """``paper_a.paper_experiment`` and ``paper_a.seeds`` of ``summary.json``;
    the main table has latency = period, ``table2_latency_zero`` the other reading."""
    t0 = table2(exp, "period")
    keep = ("channel", "paper_full", "paper_hier", "ours_hinf", "ours_hierarchical", "ours_reduction_pct")
    pe = {"control_period_s": dict(exp["control_period_s"]), "road_sample_s": exp["road_sample_s"],
          "latency": "equal to the period", "seeds": list(exp["seeds"]), "table2": [{k: r[k] for k in keep} for r in t0]}
    if "zero" in exp["runs"]:
        pe["table2_latency_zero"] = [{k: r[k] for k in keep} for r in table2(exp, "zero")]
    seeds = {"seeds": list(exp["seeds"]), "experiment": "paper's (periods above, road every 0.02 s, latency = period)",
             "table2": [{"channel": r["channel"], "ours_reduction_pct_mean": r["ours_reduction_pct_mean"],
                         "ours_reduction_pct_ci95": r["ours_reduction_pct_ci95"],
                         "paper_reduction_pct": r["paper_reduction_pct"]} for r in t0]}
    return {"paper_experiment": pe, "seeds": seeds}


def verdicts(exp: dict, make, tol_pp: float) -> list[dict]:
    """One verdict per Table 2 channel from the seed intervals (``make(id, section, status, text)``)."""
    out = []
    for r in table2(exp, "period"):
        m, (lo, hi), pr = r["ours_reduction_pct_mean"], r["ours_reduction_pct_ci95"], r["paper_reduction_pct"]
        inside = np.isfinite(lo) and lo <= pr <= hi
        near = abs(m - pr) <= tol_pp
        status = "agrees" if (inside or near) else "differs"
        how = ("the paper's value is inside the interval" if inside else
               f"within {tol_pp:g} pp of the paper's" if near else "the paper's value is outside the interval")
        out.append(make(f"a.experiment.{r['channel']}", "Paper A's experiment, as run by the paper", status,
                        f"{r['label']}: reduction hierarchical vs centralized {m:+.1f} % (95 % interval "
                        f"{lo:+.1f} to {hi:+.1f} over {len(exp['seeds'])} seeds) at the paper's periods, latency = "
                        f"period; paper "
                        f"{pr:.1f} %: {how}."))
    return out


def tables(exp: dict, Table) -> list:
    """The report's tables: Table 2 under the paper's experiment, latency 0 and = period."""
    out = []
    P = exp["control_period_s"]
    for lat, what in (("period", "latency = period"), ("zero", "latency 0")):
        if lat not in exp["runs"]:
            continue
        rows = table2(exp, lat)
        out.append(Table(["channel", "paper full-car", "paper hierarchical", "paper reduction %", "ours passive",
                          f"ours centralized ({P['hinf'] * 1e3:g} ms)", f"ours hierarchical ({P['hierarchical'] * 1e3:g} ms)",
                          "ours reduction % (mean)", "95 % interval"],
                         [[r["label"], r["paper_full"], r["paper_hier"], r["paper_reduction_pct"], r["ours_passive"],
                           r["ours_hinf"], r["ours_hierarchical"], r["ours_reduction_pct_mean"],
                           f"{r['ours_reduction_pct_ci95'][0]:+.1f} to {r['ours_reduction_pct_ci95'][1]:+.1f}"] for r in rows],
                         f"Table 2 under paper A's experiment ({what}; road every {exp['road_sample_s']:g} s; "
                         f"designs for each period; mean std over seeds {exp['seeds']})", digits=4))
    return out
