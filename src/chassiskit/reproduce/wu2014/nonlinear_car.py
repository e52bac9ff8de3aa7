"""Paper A's schemes on a car that behaves like a car: the Table 1 car with end stops, tyre lift-off, a
digressive damper and a 10 Hz actuator, beside the linear car, on the same road.

Paper A's plant is linear and its actuators ideal. :func:`run` runs passive, centralized H-infinity and
hierarchical (their designs unchanged: on the linear model) on both cars and :func:`rows` lays the
results side by side: each Table 2 channel's std on the linear and on the nonlinear car, and how often
the nonlinear car's wheels left the ground and its stops engaged. :func:`ablation` separates the causes
of a change: the same runs with one element alone, or with every element but one.
"""

from __future__ import annotations

from dataclasses import replace

#: The nonlinear elements added to the Table 1 car (``wu2014``): a digressive damper whose slope near
#: zero is its ``susp_damping_z`` (1300 N s/m, rebound 2x compression above 0.1 m/s), bump and rebound
#: stops 50 mm from the static position (the bump stop progressive), tyre lift-off and a 10 Hz actuator.
ELEMENTS = {
    "damper_curve_z": {"velocity_m_s": [-1.0, -0.1, 0.0, 0.1, 1.0], "force_n": [-650.0, -130.0, 0.0, 130.0, 1300.0]},
    "bump_stop_clearance_m": 0.05, "bump_stop_stiffness": 1e5, "bump_stop_stiffness_cubic": 5e7,
    "rebound_stop_clearance_m": 0.05, "rebound_stop_stiffness": 1e5,
    "tire_lift_off": True, "actuator_bandwidth_hz": 10.0,
}
SCHEMES = ("passive", "hinf", "hierarchical")

#: The ablations of :func:`ablation`: a name and the elements of :data:`ELEMENTS` the car keeps.
ABLATIONS = {
    "the actuator lag alone": ("actuator_bandwidth_hz",),
    "every element but the actuator lag": tuple(k for k in ELEMENTS if k != "actuator_bandwidth_hz"),
    "every element but tyre lift-off": tuple(k for k in ELEMENTS if k != "tire_lift_off"),
}
#: The active schemes and the channels the ablation reports.
ABLATION_SCHEMES = ("hinf", "hierarchical")
ABLATION_CHANNELS = ("body_y_acc", "body_z_acc", "seat_z_acc")


def nonlinear_car(car):
    """``car`` with :data:`ELEMENTS`."""
    return car.replace(**ELEMENTS)


def run(case, schemes=SCHEMES) -> dict:
    """Every scheme on ``case``'s road (a :class:`~chassiskit.study.case.Case` with a generated road), on
    ``case.car`` and on :func:`nonlinear_car` of it: ``{"linear": compare(...), "nonlinear": compare(...)}``
    (:func:`chassiskit.reproduce.wu2014.table2.compare`)."""
    from .table2 import compare

    return {"linear": compare(case, schemes=schemes),
            "nonlinear": compare(replace(case, car=nonlinear_car(case.car)), schemes=schemes)}


def rows(out: dict, schemes=SCHEMES) -> list[dict]:
    """One row per scheme and Table 2 channel: ``scheme, channel, linear_std, nonlinear_std, change_pct``,
    and the nonlinear run's ``lift_off_frac`` and ``bump_stop_frac``."""
    result = []
    lin, nl = out["linear"]["schemes"], out["nonlinear"]["schemes"]
    for scheme in schemes:
        for r in out["linear"]["table2"]:
            ch = r["channel"]
            a, b = lin[scheme]["std"][ch], nl[scheme]["std"][ch]
            result.append({"scheme": scheme, "channel": ch, "linear_std": a, "nonlinear_std": b,
                           "change_pct": 100.0 * (b / a - 1.0),
                           "lift_off_frac": nl[scheme]["limits"]["lift_off_frac"],
                           "bump_stop_frac": nl[scheme]["limits"]["bump_stop_frac"]})
    return result


def ablation(case, linear: dict, schemes=ABLATION_SCHEMES, ablations=None) -> list[dict]:
    """The active schemes on ``case``'s road on the Table 1 car with only some of :data:`ELEMENTS`
    (:data:`ABLATIONS`), against ``linear`` (the linear car's ``compare`` output on the same road):
    one row per ablation and scheme, ``ablation, scheme, kept`` (the elements kept) and, per channel of
    :data:`ABLATION_CHANNELS`, ``<channel>_change_pct`` (the std's change from the linear car, %)."""
    from .table2 import compare

    ablations = ABLATIONS if ablations is None else ablations
    out = []
    for name, kept in ablations.items():
        car = case.car.replace(**{k: ELEMENTS[k] for k in kept})
        got = compare(replace(case, car=car), schemes=schemes)["schemes"]
        for scheme in schemes:
            a, b = linear["schemes"][scheme]["std"], got[scheme]["std"]
            out.append({"ablation": name, "scheme": scheme, "kept": list(kept),
                        **{f"{ch}_change_pct": 100.0 * (b[ch] / a[ch] - 1.0) for ch in ABLATION_CHANNELS}})
    return out
