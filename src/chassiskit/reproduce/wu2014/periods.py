"""Paper A's two schemes over the control period: what the sample rate alone does.

Both schemes (centralized H-infinity ``hinf`` and the hierarchical ``hierarchical``) are run at
control periods :data:`PERIODS_MS` (1, 2, 5, 10 and 20 ms, and paper A's two compute times rounded to
the step, 11.63 -> 12 ms and 39.52 -> 40 ms), each with latency 0 (the command applied at the
control instant) and latency = period (applied when a computation that took the period ends),
on one road (the report's, ``Settings.road``). Every law is designed for its period and latency
(:mod:`chassiskit.ride.control.sampled`, the ``design="auto"`` rule of
:mod:`chassiskit.ride.control.registry`: at 1 ms / 0 the continuous design, Tustin-discretised),
so each row is what

    chassiskit ride simulate --controller <scheme> --road-class D --lateral-class A --speed-kmh 60
        --duration-s <T> --seed <seed> --control-period-s <P> --latency-s <L> --json

prints (tested).

Row fields (``summary.json`` ``paper_a.period_study``): ``scheme``, ``control_period_s``,
``latency_s`` [s], ``upper_level_gains`` (hierarchical: the upper level's ``warp_gain`` and
``yaw_gain`` as ``"auto"`` chose them for that period and latency:
:data:`chassiskit.ride.control.hierarchical.YAW_GAINS`), ``std`` (the six paper-A channels), ``seat_z_aw`` [m/s^2, ISO 2631-1 Wk],
``susp_travel_rms_m`` and ``tire_defl_rms_m`` (quadratic mean over the four corners of the
vertical suspension travel and tyre deflection rms [m]), ``force_saturated_frac`` (share of
actuator-samples at the force limit), ``closed_loop_spectral_radius`` (the linear loop with the
latency, :func:`chassiskit.ride.control.laws.spectral_radius`). A period at which no design of
the scheme's recipe is verified and stable gives a row with ``design_error`` (the reason) and
``None`` metrics, drawn as a gap: it is reported, not hidden.
"""

from __future__ import annotations

import numpy as np

from ...errors import SynthesisError

#: Control periods of the study [ms]: 1, 2, 5, 10, 20, 40 and paper A's 11.63 ms rounded (12).
PERIODS_MS = (1.0, 2.0, 5.0, 10.0, 12.0, 20.0, 40.0)
SCHEMES = ("hinf", "hierarchical")
LATENCIES = ("zero", "period")
SCHEME_LABELS = {"hinf": "centralized H-inf", "hierarchical": "hierarchical (8 x H-inf)"}
#: Metrics of a row other than the six stds, with their axis labels.
METRICS = {"seat_z_aw": "seat a_w [m/s^2]", "susp_travel_rms_m": "susp. travel rms [m]",
           "tire_defl_rms_m": "tyre defl. rms [m]", "force_saturated_frac": "force saturated [-]",
           "closed_loop_spectral_radius": "spectral radius [-]"}


def periods_s(dt_s: float) -> list[float]:
    """:data:`PERIODS_MS` rounded to whole simulation steps [s] (at least one step), ascending, unique."""
    return sorted({max(1, round(ms * 1e-3 / dt_s)) * dt_s for ms in PERIODS_MS})


def corner_rms(body: dict, stem: str) -> float:
    """Quadratic mean over the four corners of ``body["rms"][f"{stem}_{i}"]`` [signal unit]."""
    return float(np.sqrt(np.mean([body["rms"][f"{stem}_{i}"] ** 2 for i in range(1, 5)])))


def row(scheme: str, period_s: float, latency_s: float, body: dict | None, error: str | None = None,
        gains: dict | None = None) -> dict:
    """One study row from a ``ride simulate --json`` body (``None`` with ``error``: no design);
    ``gains``: the hierarchical upper level's ``warp_gain`` and ``yaw_gain`` (``"auto"`` resolved)."""
    out = {"scheme": scheme, "control_period_s": float(period_s), "latency_s": float(latency_s)}
    if gains:
        out["upper_level_gains"] = dict(gains)
    if body is None:
        return {**out, "design_error": error, "std": None, **{k: None for k in METRICS}}
    return {**out, "std": dict(body["std"]), "seat_z_aw": body["iso2631"]["seat_z_aw"],
            "susp_travel_rms_m": corner_rms(body, "susp_travel"), "tire_defl_rms_m": corner_rms(body, "tire_defl"),
            "force_saturated_frac": body["limits"]["force_saturated_frac"],
            "closed_loop_spectral_radius": body["closed_loop_spectral_radius"]}


def cases(dt_s: float, schemes=SCHEMES, latencies=LATENCIES, periods=None) -> list[tuple[str, dict]]:
    """``(scheme, controller options)`` of every row, as :func:`chassiskit.study.case.build_law` takes them."""
    return [(scheme, {"control_period_s": P, "latency_s": 0.0 if lat == "zero" else P})
            for scheme in schemes for P in (periods or periods_s(dt_s)) for lat in latencies]


def run(car, wheel_input, schemes=SCHEMES, latencies=LATENCIES, periods=None, designs=None) -> list[dict]:
    """The study's rows (see the module), on ``wheel_input`` (a generated road's wheel inputs);
    ``designs`` provides the H-infinity designs (:mod:`chassiskit.ride.control.design_source`)."""
    from ...study.case import Case, run_case

    rows = []
    for scheme in schemes:
        for P in periods or periods_s(wheel_input.dt):
            for lat in latencies:
                L = 0.0 if lat == "zero" else P
                case = Case(car, scheme, wheel_input=wheel_input, control_period_s=P, latency_s=L, time_cycle=False,
                            designs=designs)
                try:
                    res, body = run_case(case)
                except SynthesisError as exc:
                    rows.append(row(scheme, P, L, None, str(exc)))
                    continue
                info = res.info["law"].info
                rows.append(row(scheme, P, L, body, gains={k: info[k] for k in ("warp_gain", "yaw_gain") if k in info}))
    return rows


def _lowered(r: dict) -> bool:
    """Whether a hierarchical row's upper level runs below the first gains of its ladders."""
    from ...ride.control.hierarchical import WARP_GAINS, YAW_GAINS

    g = r.get("upper_level_gains")
    return bool(g) and (g.get("warp_gain"), g.get("yaw_gain")) != (WARP_GAINS[0], YAW_GAINS[0])


def missing(rows: list[dict]) -> list[dict]:
    """The rows without a design."""
    return [r for r in rows if r["std"] is None]


def unstable(rows: list[dict]) -> list[dict]:
    """Rows whose design is not stable on the car (spectral radius >= 1): should be none."""
    return [r for r in rows if r["std"] is not None and not r["closed_loop_spectral_radius"] < 1.0]


def at(rows: list[dict], scheme: str, period_s: float, latency: str) -> dict | None:
    """The row of ``scheme`` at ``period_s`` with latency ``"zero"`` or ``"period"``."""
    for r in rows:
        if (r["scheme"] == scheme and abs(r["control_period_s"] - period_s) < 1e-12
                and (r["latency_s"] == 0.0) == (latency == "zero")):
            return r
    return None


def table(rows: list[dict], Table, channels):
    """The report's table of the study (one row per scheme, period and latency)."""
    head = ["scheme", "period [ms]", "latency [ms]", *[label for _, label in channels], "seat a_w", "travel rms [mm]",
            "tyre rms [mm]", "saturated %", "radius"]
    body = []
    for r in rows:
        label = SCHEME_LABELS[r["scheme"]]
        g = r.get("upper_level_gains") or {}
        if g and _lowered(r):
            label += f", warp {g['warp_gain']:g} / yaw {g['yaw_gain']:g}"
        lead = [label, r["control_period_s"] * 1e3, r["latency_s"] * 1e3]
        if r["std"] is None:
            body.append(lead + ["no verified design"] + [""] * (len(head) - 4))
            continue
        body.append(lead + [r["std"][ch] for ch, _ in channels]
                    + [r["seat_z_aw"], 1e3 * r["susp_travel_rms_m"], 1e3 * r["tire_defl_rms_m"],
                       100.0 * r["force_saturated_frac"], r["closed_loop_spectral_radius"]])
    return Table(head, body, "Period study: both schemes at each control period, designs made for the period and "
                             "latency (std in m/s^2 or rad/s^2)", digits=4)


def effects(rows: list[dict], paper_periods: dict, channel: str = "seat_z_acc") -> dict | None:
    """The paper's experiment's gap on ``channel`` split in two, latency = period:

    * ``sample_rate_pct``: ``100 (1 - std_hinf(P_h) / std_hinf(P_c))``, the centralized scheme at the
      hierarchical one's period against its own (what the faster period alone gives);
    * ``architecture_pct``: ``100 (1 - std_hier(P_h) / std_hinf(P_h))``, both at ``P_h`` (what the
      architecture gives at equal period);
    * ``total_pct``: ``100 (1 - std_hier(P_h) / std_hinf(P_c))`` (the experiment's reduction on this road).

    ``None`` when a row is missing.
    """
    Pc, Ph = paper_periods["hinf"], paper_periods["hierarchical"]
    c_own, c_fast, h = at(rows, "hinf", Pc, "period"), at(rows, "hinf", Ph, "period"), at(rows, "hierarchical", Ph, "period")
    if any(r is None or r["std"] is None for r in (c_own, c_fast, h)):
        return None
    a, b, c = c_own["std"][channel], c_fast["std"][channel], h["std"][channel]
    return {"channel": channel, "sample_rate_pct": 100.0 * (1.0 - b / a), "architecture_pct": 100.0 * (1.0 - c / b),
            "total_pct": 100.0 * (1.0 - c / a)}


def verdicts(rows: list[dict], paper_periods: dict, channels, make) -> list[dict]:
    """Stability of every design in the study, the missing designs, and per channel the split of the
    experiment's gap into sample rate and architecture (:func:`effects`); ``make(id, section, status, text)``."""
    sec = "Paper A's experiment, as run by the paper"
    out = []
    bad, gone = unstable(rows), missing(rows)
    n = len(rows) - len(gone)
    radius = max((r["closed_loop_spectral_radius"] for r in rows if r["std"] is not None), default=float("nan"))
    out.append(make("a.period.stable", sec, "agrees" if not bad else "differs",
                    f"Period study: {n} designs made for their period and latency, every one verified in discrete time; "
                    f"{len(bad)} unstable on the car (largest closed-loop spectral radius {radius:.5f})."))
    if gone:
        where = ", ".join(f"{SCHEME_LABELS[r['scheme']]} {r['control_period_s'] * 1e3:g} ms / {r['latency_s'] * 1e3:g} ms"
                          for r in gone)
        out.append(make("a.period.missing", sec, "note",
                        f"No verified design stable on the car's body-mass range at: {where} ({gone[0]['design_error']})."))
    gains = [r for r in rows if r["std"] is not None and r.get("upper_level_gains")]
    if gains:
        where = ", ".join(f"{r['control_period_s'] * 1e3:g}/{r['latency_s'] * 1e3:g} ms: "
                          f"{r['upper_level_gains']['warp_gain']:g}/{r['upper_level_gains']['yaw_gain']:g}" for r in gains)
        out.append(make("a.period.upper_gains", sec, "note",
                        "The hierarchical upper level's warp / yaw gains per period / latency (yaw_gain and warp_gain "
                        f"'auto'): {where}. The yaw gain is the one under which the quarter car on the 43 kg yaw mode "
                        "responds least to the road, among those with a verified lateral design (at 20-40 ms there is "
                        "none at full gain); the warp gain is below 3 only where no vertical design is stable on the "
                        "wheels alone under 3."))
    for ch, label in channels:
        e = effects(rows, paper_periods, ch)
        if e is None:
            continue
        out.append(make(f"a.period.effect.{ch}", sec, "note",
                        f"{label}, latency = period, one road: the paper's experiment's reduction {e['total_pct']:+.1f} % "
                        f"splits into the sample rate (centralized at {paper_periods['hierarchical'] * 1e3:g} ms against "
                        f"{paper_periods['hinf'] * 1e3:g} ms: {e['sample_rate_pct']:+.1f} %) and the architecture (both at "
                        f"{paper_periods['hierarchical'] * 1e3:g} ms: {e['architecture_pct']:+.1f} %)."))
    return out
