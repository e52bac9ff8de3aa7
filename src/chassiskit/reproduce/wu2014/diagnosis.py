"""Paper A's hierarchical scheme in the reproduction: stability margins, the ablation that separates the causes, its verdicts.

:func:`diagnosis` measures, on the reproduction's car and road:

* the linear closed-loop spectral radius per local-controller mix, for our design (robust local
  H-infinity, :mod:`chassiskit.ride.control.quarter_car_designs`) and for the paper-literal one
  (each corner on its static mass share, flat comfort weight);
* both over the yaw inertia (400 to 2500 kg m^2): the paper-literal lateral loop is unstable below
  about ``m_c l_f l_r`` (2409 kg m^2 on wu2014);
* an ablation on the same road, one change at a time from our default: the upper level off, the
  end-stop guard off (:mod:`chassiskit.ride.control.travel_guard`; on paper A's 60 km/h road it
  acts on no or few cycles: its effect is at 100-120 km/h),
  the reference-body upper level, the paper's printed upper level (Eq. 59-63, 15-24, 39-50 as a
  feedforward), the paper-literal local designs, and the paper-literal scheme as a whole.

:func:`verdicts` and :func:`tables` turn that into the report's statements and tables.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

#: The scheme exactly as paper A describes it (as far as it can be run).
PAPER_LITERAL = {"local_design": "static_mass_share", "upper_level": "printed_equations"}

#: Local-controller mixes (fz_1..4 | fy_1..4) whose closed-loop stability is reported.
MIXES = {"hinf x8": "hinf",
         "vertical hinf, lateral passive": "hinf,hinf,hinf,hinf,passive,passive,passive,passive",
         "vertical passive, lateral hinf": "passive,passive,passive,passive,hinf,hinf,hinf,hinf",
         "vertical hinf, lateral skyhook": "hinf,hinf,hinf,hinf,skyhook,skyhook,skyhook,skyhook"}

#: The ablation: label -> hierarchical options (each one change from the default, then the paper's scheme).
ABLATION = {"ours (default: robust local H-inf, body-equation upper level)": {},
            "upper level off": {"upper_level": "off"},
            "end-stop guard off (the linear law alone)": {"travel_guard": "off"},
            "upper level without its pitch gain (warp only)": {"pitch_gain": 1.0},
            "reference-body upper level": {"upper_level": "reference"},
            "paper's printed upper level (Eq. 59-63, 15-24, 39-50)": {"upper_level": "printed_equations"},
            "paper-literal local designs (static mass shares)": {"local_design": "static_mass_share"},
            "paper-literal scheme (both)": dict(PAPER_LITERAL)}

#: The two local designs compared, by the key they have in ``summary.json`` (``robust``, ``paper``).
DESIGNS = {"robust": "robust", "paper": "static_mass_share"}

YAW_INERTIAS = (400.0, 615.0, 1000.0, 1500.0, 2000.0, 2400.0, 2500.0)

_KEEP = ("std", "limits", "iso2631", "closed_loop_spectral_radius", "control_cycle_ns", "multiply_adds")


def diagnosis(car, spec, designs=None) -> dict:
    """Spectral radii per mix and over yaw inertia, the ablation runs, the paper-literal upper level's cycle;
    ``designs`` provides the H-infinity designs (:mod:`chassiskit.ride.control.design_source`)."""
    from ...ride import fullcar
    from ...ride.control import hierarchical
    from ...ride.control.laws import spectral_radius
    from ...ride.timing import control_cycle_ns
    from ...study.case import Case
    from .table2 import compare

    model = fullcar.state_space(car)
    dt = spec.dt_s
    radius = {key: {k: spectral_radius(hierarchical.law(car, dt, strategy=v, designs=designs, local_design=design,
                                                       upper_level="off"), model)
                    for k, v in MIXES.items()} for key, design in DESIGNS.items()}
    sweep = {}
    for iz in YAW_INERTIAS:
        c = replace(car, yaw_inertia=iz)
        m = fullcar.state_space(c)
        sweep[iz] = {key: spectral_radius(hierarchical.law(c, dt, designs=designs, local_design=design, upper_level="off"), m)
                     for key, design in DESIGNS.items()}
    ablation = {}
    for label, opts in ABLATION.items():
        body = compare(Case(car, road=spec, designs=designs, time_cycle=True, cycle_source="generated law"), schemes=("hierarchical",), options={"hierarchical": opts})["schemes"]["hierarchical"]
        ablation[label] = {k: body.get(k) for k in _KEEP}
    upper = hierarchical.law(car, dt, strategy="passive", designs=designs, upper_level="printed_equations")
    return {"spectral_radius": radius, "strategies": dict(MIXES), "yaw_inertia_sweep": sweep,
            "critical_yaw_inertia": car.sprung_mass * car.cg_to_front_axle * car.cg_to_rear_axle,
            "ablation": ablation, "paper_upper_level_cycle_ns": control_cycle_ns(upper, model)}


def verdicts(a: dict, make, pct) -> list[dict]:
    """The stability and ablation verdicts of run ``a`` (``make(id, section, status, text)``, ``pct(x)``)."""
    d = a["diagnosis"]
    passive = a["compare"]["schemes"]["passive"]
    rows = a["compare"]["table2"]
    r_ours, r_paper = d["spectral_radius"]["robust"], d["spectral_radius"]["paper"]
    txt = lambda r: "; ".join(f"{k}: {v:.4f}" for k, v in r.items())
    unstable_iz = [iz for iz, v in d["yaw_inertia_sweep"].items() if v["paper"] > 1.0]
    stable_ours = all(v["robust"] < 1.0 for v in d["yaw_inertia_sweep"].values())
    lat = r_paper["vertical passive, lateral hinf"] > 1.0 and r_paper["vertical hinf, lateral passive"] < 1.0
    out = [make("a.stability", "paper A hierarchical scheme", "agrees" if max(r_ours.values()) < 1.0 else "differs",
                f"Linear closed-loop spectral radius (below 1 is stable). Our local designs (one per direction, stable "
                f"on the quarter car for every body mass from 15 kg to a fixed body): {txt(r_ours)}; stable for every "
                f"yaw inertia tried ({min(d['yaw_inertia_sweep']):g}-{max(d['yaw_inertia_sweep']):g} kg m²): "
                f"{'yes' if stable_ours else 'no'}. The paper-literal local designs (each corner on its static mass "
                f"share, flat comfort weight): {txt(r_paper)}"
                + ("; the lateral ones are the cause (alone unstable, the vertical ones alone stable)" if lat else "")
                + (f"; unstable for I_z = {', '.join(f'{iz:g}' for iz in unstable_iz)} kg m² and stable above "
                   f"m_c l_f l_r = {d['critical_yaw_inertia']:.0f} kg m², where the quarter-car split's lateral modal "
                   f"masses approach the designs' static shares." if unstable_iz else "."))]
    abl = d["ablation"]
    base = next(iter(abl.values()))

    def worst(body):
        return max(body["std"][r["channel"]] / passive["std"][r["channel"]] for r in rows)

    parts = []
    for label, body in abl.items():
        rho = body["closed_loop_spectral_radius"]
        parts.append(f"{label}: spectral radius {rho:.4f}, worst acceleration std {worst(body):.2f} x passive, seat a_w "
                     f"{body['iso2631']['seat_z_aw'] / passive['iso2631']['seat_z_aw']:.2f} x passive, travel beyond "
                     f"±0.1 m {pct(body['limits']['susp_travel_exceed_frac'])}, tyre beyond "
                     f"±0.02 m {pct(body['limits']['tire_defl_exceed_frac'])}, force clipped "
                     f"{pct(body['limits']['force_saturated_frac'])}")
    off, ref = abl["upper level off"], abl["reference-body upper level"]
    aw = lambda b: b["iso2631"]["seat_z_aw"] / passive["iso2631"]["seat_z_aw"]
    helps = base["limits"]["tire_defl_exceed_frac"] < off["limits"]["tire_defl_exceed_frac"]
    same_acc = abs(worst(base) / worst(off) - 1.0) < 0.01
    worst_label = max(list(abl)[1:], key=lambda k: worst(abl[k]))
    out.append(make("a.upper_level", "paper A hierarchical scheme", "note",
                    "Ablation on this road, one change at a time from our default (passive: tyre beyond ±0.02 m "
                    f"{pct(passive['limits']['tire_defl_exceed_frac'])}): " + "; ".join(parts) + ". Our upper level "
                    "splits the quarter cars' force requests through the body equations, scales the warp pattern, "
                    "which moves no body DOF, by 3 and the pitch pattern, the lightest modal corner mass, by 0.5: "
                    "against the upper level off it "
                    + ("lowers" if helps else "does not lower") + " the tyre-deflection exceedances, with the worst "
                    "acceleration ratio " + ("unchanged to 1 %" if same_acc else f"{worst(base):.3f} against {worst(off):.3f}")
                    + f". Tracking the reference body changes seat a_w from {aw(base):.2f} to {aw(ref):.2f} x passive. "
                    f"Largest degradation of the worst acceleration ratio: {worst_label} ({worst(abl[worst_label]):.2f})."))
    return out


def tables(a: dict, Table, pct) -> list:
    """The report's stability, yaw-inertia and ablation tables."""
    d = a["diagnosis"]
    passive = a["compare"]["schemes"]["passive"]
    rows = a["compare"]["table2"]
    td = Table(["local controllers (fz_1..4 | fy_1..4)", "strategies", "ours: spectral radius", "paper-literal: spectral radius"],
               [[k, d["strategies"][k], d["spectral_radius"]["robust"][k], d["spectral_radius"]["paper"][k]]
                for k in d["strategies"]],
               "Linear closed-loop spectral radius per local-controller mix (below 1 is stable; upper level off)", digits=6)
    tz = Table(["yaw inertia I_z [kg m²]", "ours: spectral radius", "paper-literal: spectral radius"],
               [[iz, v["robust"], v["paper"]] for iz, v in d["yaw_inertia_sweep"].items()],
               f"H-inf x8 over the yaw inertia (wu2014: {a['car'].yaw_inertia:g}; m_c l_f l_r = "
               f"{d['critical_yaw_inertia']:.0f})", digits=6)
    ta = Table(["variant"] + [r["label"] + " std / passive" for r in rows]
               + ["seat a_w / passive", "travel beyond ±0.1 m", "tyre beyond ±0.02 m", "force clipped", "spectral radius",
                  "cycle [ns]"],
               [[label] + [b["std"][r["channel"]] / passive["std"][r["channel"]] for r in rows]
                + [b["iso2631"]["seat_z_aw"] / passive["iso2631"]["seat_z_aw"], pct(b["limits"]["susp_travel_exceed_frac"]),
                   pct(b["limits"]["tire_defl_exceed_frac"]),
                   pct(b["limits"]["force_saturated_frac"]), b["closed_loop_spectral_radius"], b["control_cycle_ns"]]
                for label, b in d["ablation"].items()],
               "Ablation on the same road: each row one change from our default, the last the paper's scheme as printed",
               digits=4)
    return [td, tz, ta]
