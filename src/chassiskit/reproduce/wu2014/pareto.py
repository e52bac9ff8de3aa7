"""Pareto fronts of paper A's two schemes: comfort against suspension travel and tyre deflection.

One design at one weight says little about an architecture: a scheme that gives less seat
acceleration for more travel or more tyre deflection has only been weighted differently. Here
each scheme's main weight, its comfort weight, is swept over :data:`WEIGHT_SCALES` times its
default (centralized: ``acc_weight``, 3.0; hierarchical: ``comfort_scale``, which multiplies both
robust local designs' comfort weights), each design verified, on one road, both at the
simulation step (1 ms, latency 0): equal timing, so what differs is the architecture and the
weights. Rows (``summary.json`` ``paper_a.pareto``): ``scheme``, ``weight`` (the scale factor [-];
``weight_value`` the weight itself), ``seat_z_aw`` [m/s^2], ``susp_travel_rms_m``,
``tire_defl_rms_m`` [m] (quadratic means over the four corners, as in :mod:`.periods`),
``force_saturated_frac``.

:func:`matched` states the comparison at matched constraints: the other scheme's seat a_w at the
same travel (or tyre) rms, interpolated linearly along its front, only inside the range its
front covers and only over designs with saturation under :data:`SATURATION_MAX` (:func:`front`: the
non-dominated designs); :func:`matched_both` the best seat a_w of the other scheme's designs within
both constraints at once. Both ways: the hierarchical front at the centralized default design's
travel and tyre rms, and the centralized front at the hierarchical default's.
"""

from __future__ import annotations

import numpy as np

from .periods import corner_rms

#: Comfort-weight scale factors of the sweep [-] (1 = the scheme's default design), up to where a
#: front's force saturation passes :data:`SATURATION_MAX`. Measured on wu2014 (class D/A, 60 km/h, 6 s,
#: seed 1): the centralized front saturates 0.4-0.5 % at 4-12x and 2.7 % at 16x (3.7 % at 24x); the
#: hierarchical one 1.2 % at 1.5x, then at most 0.6 % and none from 8x to 24x (its local designs
#: are kept robust over every body mass, which caps their gain), its seat a_w still falling there.
WEIGHT_SCALES = (0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 24.0)
#: A front point counts only below this force-saturation share [-] (1 %).
SATURATION_MAX = 0.01
SCHEMES = ("hinf", "hierarchical")


def options(scheme: str, scale: float) -> tuple[dict, float]:
    """``(controller options, the weight's value)`` of ``scheme`` at comfort-weight scale ``scale``."""
    if scheme == "hinf":
        from ...ride.control.options import HinfOptions

        v = HinfOptions.acc_weight * scale
        return {"acc_weight": v}, v
    if scheme == "hierarchical":
        return {"comfort_scale": float(scale)}, float(scale)
    raise ValueError(f"no comfort weight for scheme {scheme!r}")


def cases(schemes=SCHEMES, scales=WEIGHT_SCALES) -> list[tuple[str, dict]]:
    """``(scheme, controller options)`` of every design of the fronts."""
    return [(scheme, options(scheme, k)[0]) for scheme in schemes for k in scales]


def run(car, wheel_input, schemes=SCHEMES, scales=WEIGHT_SCALES, designs=None) -> list[dict]:
    """The fronts' rows (see the module) on ``wheel_input``; ``designs`` provides the H-infinity designs
    (:mod:`chassiskit.ride.control.design_source`)."""
    from ...study.case import Case, run_case

    from ...errors import SynthesisError

    rows = []
    for scheme in schemes:
        for k in scales:
            opts, value = options(scheme, k)
            try:
                body = run_case(Case(car, scheme, wheel_input=wheel_input, controller_options=opts, time_cycle=False,
                                     designs=designs))[1]
            except SynthesisError as exc:  # no verified design at this weight: a gap in the front, reported
                rows.append({"scheme": scheme, "weight": float(k), "weight_value": value, "design_error": str(exc),
                             "seat_z_aw": None, "susp_travel_rms_m": None, "tire_defl_rms_m": None,
                             "force_saturated_frac": None})
                continue
            rows.append({"scheme": scheme, "weight": float(k), "weight_value": value,
                         "seat_z_aw": body["iso2631"]["seat_z_aw"], "susp_travel_rms_m": corner_rms(body, "susp_travel"),
                         "tire_defl_rms_m": corner_rms(body, "tire_defl"),
                         "force_saturated_frac": body["limits"]["force_saturated_frac"]})
    return rows


def _usable(rows: list[dict], scheme: str) -> list[dict]:
    """``scheme``'s rows with a design and saturation under :data:`SATURATION_MAX`."""
    return [r for r in rows if r["scheme"] == scheme and r["seat_z_aw"] is not None
            and r["force_saturated_frac"] < SATURATION_MAX]


def front(rows: list[dict], scheme: str, x: str) -> tuple[np.ndarray, np.ndarray]:
    """``(x, seat a_w)`` of ``scheme``'s Pareto front in ``x``: its designs under the saturation limit
    that no other of them beats in both (less or equal ``x`` and less seat a_w), sorted by ``x``. A
    swept weight need not move ``x`` monotonically (the hierarchical front's tyre rms stays within
    6.8-7.5 mm from 0.25x to 24x), so the designs in weight order are no front."""
    xs, ys = [], []
    for px, py in sorted((r[x], r["seat_z_aw"]) for r in _usable(rows, scheme)):
        if not ys or py < ys[-1]:
            xs.append(px)
            ys.append(py)
    return np.array(xs), np.array(ys)


def matched_both(rows: list[dict], reference: str = "hinf", other: str = "hierarchical") -> dict:
    """The best seat a_w of ``other`` among its designs (under the saturation limit) whose travel and
    tyre rms are both at most those of ``reference``'s default design (weight 1): ``{"travel", "tyre",
    "reference_seat_z_aw", "other_seat_z_aw", "other_weight", "ratio"}`` (``other_*`` None when none is)."""
    ref = next(r for r in rows if r["scheme"] == reference and r["weight"] == 1.0)
    ok = [r for r in _usable(rows, other) if ref["seat_z_aw"] is not None
          and r["susp_travel_rms_m"] <= ref["susp_travel_rms_m"] and r["tire_defl_rms_m"] <= ref["tire_defl_rms_m"]]
    best = min(ok, key=lambda r: r["seat_z_aw"], default=None)
    return {"travel": ref["susp_travel_rms_m"], "tyre": ref["tire_defl_rms_m"], "reference_seat_z_aw": ref["seat_z_aw"],
            "other_seat_z_aw": None if best is None else best["seat_z_aw"],
            "other_weight": None if best is None else best["weight"],
            "ratio": None if best is None else best["seat_z_aw"] / ref["seat_z_aw"]}


def matched(rows: list[dict], reference: str = "hinf", other: str = "hierarchical") -> dict:
    """Seat a_w of ``other`` at the travel and tyre rms of ``reference``'s default design (weight 1).

    Returns ``{x: {"at", "reference_seat_z_aw", "other_seat_z_aw", "ratio"}}`` for ``x`` in
    ``susp_travel_rms_m`` and ``tire_defl_rms_m``; ``other_seat_z_aw`` is ``None`` when ``at`` is
    outside the other front's range (no matched comparison exists there).
    """
    ref = next(r for r in rows if r["scheme"] == reference and r["weight"] == 1.0)
    out = {}
    for x in ("susp_travel_rms_m", "tire_defl_rms_m"):
        xs, ys = front(rows, other, x)
        at = ref[x]  # None when the reference design itself could not be made
        inside = at is not None and xs.size >= 2 and xs[0] <= at <= xs[-1]
        v = float(np.interp(at, xs, ys)) if inside else None
        out[x] = {"at": at, "reference_seat_z_aw": ref["seat_z_aw"], "other_seat_z_aw": v,
                  "ratio": None if v is None else v / ref["seat_z_aw"]}
    return out


def verdicts(rows: list[dict], make) -> list[dict]:
    """The matched comparison (:func:`matched`) as notes; ``make(id, section, status, text)``."""
    sec = "Paper A's experiment, as run by the paper"
    out = []
    over = [r for r in rows if r["force_saturated_frac"] is not None and r["force_saturated_frac"] >= SATURATION_MAX]
    gone = [r for r in rows if r["seat_z_aw"] is None]
    name = {"hinf": "centralized", "hierarchical": "hierarchical"}
    for ref, other, prefix in (("hinf", "hierarchical", "a.pareto."), ("hierarchical", "hinf", "a.pareto.reverse.")):
        both = matched(rows, ref, other)
        for x, what in (("susp_travel_rms_m", "suspension-travel"), ("tire_defl_rms_m", "tyre-deflection")):
            m = both[x]
            if m["at"] is None:
                text = f"The {name[ref]} default design has no verified design on this road: no matched comparison."
            elif m["other_seat_z_aw"] is None:
                text = (f"At the {name[ref]} default design's {what} rms ({1e3 * m['at']:.2f} mm) the {name[other]} front "
                        f"has no design (its range does not reach it): no matched comparison on this road.")
            else:
                text = (f"At matched {what} rms ({1e3 * m['at']:.2f} mm, the {name[ref]} default design's), 1 ms both: "
                        f"seat a_w {name[other]} {m['other_seat_z_aw']:.4f} against {name[ref]} "
                        f"{m['reference_seat_z_aw']:.4f} m/s^2 ({100.0 * (m['ratio'] - 1.0):+.1f} %), interpolated along "
                        f"the {name[other]} front.")
            out.append(make(f"{prefix}{x}", sec, "note", text))
        b = matched_both(rows, ref, other)
        if b["reference_seat_z_aw"] is None:
            text = f"The {name[ref]} default design has no verified design on this road: no matched comparison."
        elif b["other_seat_z_aw"] is None:
            text = (f"No {name[other]} design has both travel rms at most {1e3 * b['travel']:.2f} mm and tyre rms at most "
                    f"{1e3 * b['tyre']:.2f} mm (the {name[ref]} default design's) on this road.")
        else:
            text = (f"Among the {name[other]} designs with both travel and tyre rms at most the {name[ref]} default "
                    f"design's ({1e3 * b['travel']:.2f} / {1e3 * b['tyre']:.2f} mm), the best seat a_w is "
                    f"{b['other_seat_z_aw']:.4f} m/s^2 (weight x{b['other_weight']:g}) against {b['reference_seat_z_aw']:.4f} "
                    f"({100.0 * (b['ratio'] - 1.0):+.1f} %).")
        out.append(make(f"{prefix}both", sec, "note", text))
    out.append(make("a.pareto.saturation", sec, "note",
                    f"Pareto fronts: {len(rows)} designs ({len(WEIGHT_SCALES)} comfort-weight scales per scheme), "
                    f"{len(over)} with the force at its limit {100 * SATURATION_MAX:g} % of the time or more (left out of "
                    "the fronts and the matched comparison)"
                    + (f"; {len(gone)} weights without a verified design" if gone else "") + "."))
    return out


def table(rows: list[dict], Table):
    """The report's table of the fronts."""
    lab = {"hinf": "centralized H-inf (acc_weight)", "hierarchical": "hierarchical (comfort_scale)"}
    return Table(["scheme", "weight scale", "weight", "seat a_w [m/s^2]", "travel rms [mm]", "tyre rms [mm]", "saturated %"],
                 [[lab[r["scheme"]], r["weight"], r["weight_value"], r["seat_z_aw"], 1e3 * r["susp_travel_rms_m"],
                   1e3 * r["tire_defl_rms_m"], 100.0 * r["force_saturated_frac"]] if r["seat_z_aw"] is not None
                  else [lab[r["scheme"]], r["weight"], r["weight_value"], "no verified design", "", "", ""] for r in rows],
                 "Pareto fronts: each scheme's comfort weight swept, 1 ms, latency 0, one road", digits=4)
