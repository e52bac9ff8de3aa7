"""Physical conventions of chassiskit and the glossary of its names and units, written once.
Every module refers here; tests check them.

Units
-----
SI everywhere in the ride side (m, kg, s, N, rad); the kingpin side's files use mm and deg
because K&C rigs report those, and its results keep those units (``*_mm``, ``*_deg``).

Ride axes (ISO 8855, vehicle fixed)
-----------------------------------
x forward, y left, z up. Pitch ``theta`` positive nose-DOWN (a point at x > 0 moves down:
``dz = -x * theta``); roll ``phi`` positive LEFT side UP (``dz = +y * phi``); yaw ``psi``
positive nose-left (``dy = +x * psi``). A roll rotation moves a point at height ``h`` above
the CG laterally by ``-h * phi``.

Corner numbering
----------------
1 front-left, 2 front-right, 3 rear-left, 4 rear-right, at
``x = (+l_f, +l_f, -l_r, -l_r)`` and ``y = (+l_1, -l_2, +l_1, -l_2)``.
Road tracks: the LEFT track feeds corners 1 and 3, the RIGHT track corners 2 and 4; the rear
corners see their track delayed by the wheelbase ``(l_f + l_r) / speed``.

Road profiles (distance based)
------------------------------
A measured profile gives road heights against travelled distance ``d`` [m]. At ``t = 0`` the rear
axle stands at the profile's first distance ``d_0`` and the front axle a wheelbase ``L`` ahead, at
``d_0 + L``. At constant speed ``v`` the rear wheels are at ``d_0 + v t`` and the front ones at
``d_0 + L + v t``: the rear wheels see what the front ones saw ``L / v`` earlier. The run ends when
the front axle reaches the last distance ``d_1``, so it lasts ``(d_1 - d_0 - L) / v``; a profile no
longer than the wheelbase is refused. Heights between the profile's points are linear
interpolations (:func:`chassiskit.ride.profile.profile_wheel_input`).

Actuators and deflections
-------------------------
An actuator force ``fz_i`` (``fy_i``) acts between body and wheel i, pushing the body up
(left) and the wheel down (right). Suspension travel = vertical body point minus wheel
(positive: extension); tyre deflection = wheel minus road (positive: tyre extended, the
tyre spring force on the wheel is ``-k_t * tire_defl``).

Anti-roll bars
--------------
An axle's anti-roll bar (stiffness ``K`` [N m/rad], ``anti_roll_stiffness_front`` / ``_rear``)
stores the potential energy ``1/2 K theta^2`` with ``theta = (d_left - d_right) / t``: ``d`` the
suspension deflections (body point minus wheel, as the travel above) of the axle's left and right
corners and ``t`` the axle's track (its left plus right distance from the CG). With the wheels
held, the body's roll stiffness grows by exactly ``K`` (``d_left - d_right = t * phi``); equal
deflections left and right (heave, pitch) do not twist it.

Per-corner and per-axle values
------------------------------
A per-corner vehicle field (:data:`PER_CORNER`) is one number for the four corners, a pair
``{front, rear}`` or four numbers in corner order; a per-axle field (:data:`PER_AXLE`) one number
or ``{front, rear}``.

Nonlinear elements
------------------
All optional (:data:`NONLINEAR_FIELDS`); the model's state is measured from the static equilibrium,
so the suspension travel ``d`` (body point minus wheel, positive extension) and the clearances of
the end stops are counted from the static position. A damper curve gives the force ``F(v)``
resisting the extension velocity ``v`` (``F`` has the sign of ``v``). A bump stop adds
``-k_b (d + s_b) - k_b3 (d + s_b)^3`` along the suspension (the actuators' direction: positive
pushes the body up) when ``d < -s_b``; a rebound stop ``-k_r (d - s_r) - k_r3 (d - s_r)^3`` when
``d > s_r``. With ``tire_lift_off`` a tyre whose deflection (wheel minus road) exceeds its static
compression ``F_static / k_t`` carries no force (vertical and lateral); ``F_static`` the static
corner load (:data:`STATIC_LOAD_GRAVITY`). An actuator with ``actuator_bandwidth_hz`` applies its
command through a first-order lag, with ``actuator_rate_limit_n_per_s`` at most that rate of
change; the force limit applies to the command.

Kingpin side: ISO 8855 for a LEFT wheel, origin at the straight-ahead contact-patch
centre; right-wheel files are mirrored before solving (see ``chassiskit.kingpin``).

Glossary
--------
:data:`GLOSSARY` holds every public name of a quantity (vehicle parameters, the full car's
degrees of freedom and output channels, the kingpin results) with its paper symbol, unit and
meaning, each name exactly once. :data:`chassiskit.vehicle.GLOSSARY`,
:data:`chassiskit.ride.fullcar.OUTPUT_UNITS`, :data:`chassiskit.ride.fullcar.DOF_UNITS`,
:data:`chassiskit.kingpin.geometry.RESULT_UNITS` and ``RESULT_LABELS`` are drawn from it.
"""

from __future__ import annotations

from typing import NamedTuple


class Entry(NamedTuple):
    """One glossary entry (a tuple ``(symbol, unit, description)``)."""

    #: Symbol in the papers (``""`` where they have none); a vehicle parameter's symbol is
    #: also accepted as its name in files and overrides.
    symbol: str
    #: SI unit on the ride side; ``mm`` or ``deg`` on the kingpin side; ``-`` for none.
    unit: str
    #: What it is, signs included.
    description: str


#: Vehicle parameters (:class:`chassiskit.vehicle.FullCar` fields), paper A Table 1 symbols.
VEHICLE_PARAMETERS: dict[str, Entry] = {name: Entry(*e) for name, e in {
    "sprung_mass": ("m_c", "kg", "sprung (body) mass"),
    "roll_inertia": ("I_x", "kg m^2", "body roll moment of inertia about the CG"),
    "pitch_inertia": ("I_y", "kg m^2", "body pitch moment of inertia about the CG"),
    "yaw_inertia": ("I_z", "kg m^2", "body yaw moment of inertia about the CG"),
    "unsprung_mass": ("m_u", "kg", "unsprung mass of one wheel"),
    "susp_stiffness_z": ("k_z", "N/m", "vertical suspension stiffness, one corner"),
    "susp_damping_z": ("c_z", "N s/m", "vertical suspension damping, one corner"),
    "susp_stiffness_y": ("k_y", "N/m", "lateral suspension stiffness, one corner"),
    "susp_damping_y": ("c_y", "N s/m", "lateral suspension damping, one corner"),
    "tire_stiffness_z": ("k_t", "N/m", "vertical tyre stiffness, one wheel"),
    "tire_stiffness_y": ("k_ty", "N/m", "lateral tyre stiffness, one wheel (paper A: equal to k_t)"),
    "seat_mass": ("m_p", "kg", "driver + seat mass"),
    "seat_stiffness": ("k_p", "N/m", "seat stiffness"),
    "seat_damping": ("c_p", "N s/m", "seat damping"),
    "cg_to_front_axle": ("l_f", "m", "CG to front axle, longitudinal"),
    "cg_to_rear_axle": ("l_r", "m", "CG to rear axle, longitudinal"),
    "cg_to_left_track": ("l_1", "m", "CG to left wheel line, lateral"),
    "cg_to_right_track": ("l_2", "m", "CG to right wheel line, lateral"),
    "seat_lateral_offset": ("l_3", "m", "seat point lateral offset to the RIGHT of the CG (seat at y = -l_3; "
                            "negative: left of the CG)"),
    "seat_longitudinal_offset": ("l_4", "m", "seat point longitudinal offset ahead of the CG (seat at x = +l_4; "
                                 "negative: behind the CG)"),
    "lateral_attachment_height": ("h", "m", "height of the lateral suspension attachments above the CG (0 reproduces paper A Eq. 15-19)"),
    "anti_roll_stiffness_front": ("K_af", "N m/rad", "front anti-roll bar stiffness (energy 1/2 K theta^2, "
                                  "theta = (d_left - d_right) / track)"),
    "anti_roll_stiffness_rear": ("K_ar", "N m/rad", "rear anti-roll bar stiffness (energy 1/2 K theta^2, "
                                 "theta = (d_left - d_right) / track)"),
    # the nonlinear elements (all optional; a car without them is the linear car)
    "damper_curve_z": ("F_z(v)", "N", "vertical damper force against its extension velocity, a table "
                       "{ velocity_m_s = [...], force_n = [...] } (piecewise linear, extended linearly beyond the ends, "
                       "through (0, 0), non-decreasing); replaces susp_damping_z where given"),
    "bump_stop_clearance_m": ("s_b", "m", "suspension travel from the static position to the bump stop "
                              "(compression: the stop acts when the travel d < -s_b)"),
    "bump_stop_stiffness": ("k_b", "N/m", "bump stop stiffness: added force -k_b (d + s_b) - k_b3 (d + s_b)^3 "
                            "along the suspension when d < -s_b"),
    "bump_stop_stiffness_cubic": ("k_b3", "N/m^3", "cubic (progressive) term of the bump stop"),
    "rebound_stop_clearance_m": ("s_r", "m", "suspension travel from the static position to the rebound stop "
                                 "(extension: the stop acts when d > s_r)"),
    "rebound_stop_stiffness": ("k_r", "N/m", "rebound stop stiffness: added force -k_r (d - s_r) - k_r3 (d - s_r)^3 "
                               "when d > s_r"),
    "rebound_stop_stiffness_cubic": ("k_r3", "N/m^3", "cubic (progressive) term of the rebound stop"),
    "tire_lift_off": ("lift_off", "-", "true: a tyre extended beyond its static compression carries no force, "
                      "vertical or lateral (static loads: STATIC_LOAD_GRAVITY)"),
    "actuator_bandwidth_hz": ("f_a", "Hz", "actuator bandwidth: every active force follows its command through "
                              "1 / (s / (2 pi f_a) + 1)"),
    "actuator_rate_limit_n_per_s": ("r_a_max", "N/s", "largest rate of change of an active force"),
}.items()}

#: Vehicle fields that take a value per corner (a number, ``{front, rear}`` or four numbers).
PER_CORNER = ("unsprung_mass", "susp_stiffness_z", "susp_damping_z", "susp_stiffness_y", "susp_damping_y",
              "tire_stiffness_z", "tire_stiffness_y", "damper_curve_z", "bump_stop_clearance_m", "bump_stop_stiffness",
              "bump_stop_stiffness_cubic", "rebound_stop_clearance_m", "rebound_stop_stiffness",
              "rebound_stop_stiffness_cubic")
#: The optional vehicle fields of the nonlinear elements: a car without any of them is the linear car,
#: stepped by exactly the linear code.
NONLINEAR_FIELDS = ("damper_curve_z", "bump_stop_clearance_m", "bump_stop_stiffness", "bump_stop_stiffness_cubic",
                    "rebound_stop_clearance_m", "rebound_stop_stiffness", "rebound_stop_stiffness_cubic",
                    "tire_lift_off", "actuator_bandwidth_hz", "actuator_rate_limit_n_per_s")
#: Vehicle fields that take a value per axle (a number or ``{front, rear}``).
PER_AXLE = ("cg_to_left_track", "cg_to_right_track")

#: Keys a vehicle file or mapping may give in place of fields (an engineer's description of the car);
#: they are turned into fields on reading and are not stored.
VEHICLE_INPUTS: dict[str, Entry] = {name: Entry(*e) for name, e in {
    "wheelbase": ("L", "m", "front to rear axle; with front_axle_load_frac, in place of cg_to_front_axle and "
                  "cg_to_rear_axle"),
    "front_axle_load_frac": ("", "-", "static share of the sprung weight on the front axle, "
                             "cg_to_rear_axle / wheelbase"),
    "track_front": ("t_f", "m", "front track width, the wheel lines symmetric about the CG (in place of "
                    "cg_to_left_track / cg_to_right_track)"),
    "track_rear": ("t_r", "m", "rear track width, the wheel lines symmetric about the CG"),
    "description": ("", "text", "free text about the car (not used)"),
}.items()}

#: Typical values for a passenger car, by vehicle field or input key (for the field reference).
TYPICAL: dict[str, str] = {
    "sprung_mass": "900 - 2200", "roll_inertia": "300 - 900", "pitch_inertia": "1200 - 4000",
    "yaw_inertia": "1500 - 4500", "unsprung_mass": "30 - 60", "susp_stiffness_z": "15e3 - 60e3",
    "susp_damping_z": "1000 - 4000", "susp_stiffness_y": "1e4 - 1e6", "susp_damping_y": "100 - 5000",
    "tire_stiffness_z": "150e3 - 300e3", "tire_stiffness_y": "100e3 - 250e3", "seat_mass": "60 - 120",
    "seat_stiffness": "1e3 - 1e5", "seat_damping": "200 - 2000", "cg_to_front_axle": "1.0 - 1.6",
    "cg_to_rear_axle": "1.2 - 1.8", "cg_to_left_track": "0.7 - 0.85", "cg_to_right_track": "0.7 - 0.85",
    "seat_lateral_offset": "-0.45 - 0.45", "seat_longitudinal_offset": "-0.6 - 0.4",
    "lateral_attachment_height": "-0.4 - 0.1", "anti_roll_stiffness_front": "0 - 60e3",
    "anti_roll_stiffness_rear": "0 - 30e3", "damper_curve_z": "rebound 1.5-3x compression, digressive above 0.1 m/s",
    "bump_stop_clearance_m": "0.04 - 0.10", "bump_stop_stiffness": "5e4 - 5e5", "bump_stop_stiffness_cubic": "0 - 1e9",
    "rebound_stop_clearance_m": "0.05 - 0.12", "rebound_stop_stiffness": "5e4 - 5e5",
    "rebound_stop_stiffness_cubic": "0 - 1e9", "tire_lift_off": "", "actuator_bandwidth_hz": "5 - 60",
    "actuator_rate_limit_n_per_s": "1e4 - 2e5", "wheelbase": "2.4 - 3.1", "front_axle_load_frac": "0.45 - 0.62",
    "track_front": "1.4 - 1.7", "track_rear": "1.4 - 1.7", "description": "",
}

_CORNER = range(1, 5)

#: Degrees of freedom of the 14-DOF full car (:data:`chassiskit.ride.fullcar.DOF`), signs as above.
RIDE_DOFS: dict[str, Entry] = {
    "zc": Entry("z_c", "m", "body vertical displacement at the CG (positive up)"),
    "yc": Entry("y_c", "m", "body lateral displacement at the CG (positive left)"),
    "pitch": Entry("theta", "rad", "body pitch angle (positive nose-down)"),
    "roll": Entry("phi", "rad", "body roll angle (positive left side up)"),
    "yaw": Entry("psi", "rad", "body yaw angle (positive nose-left)"),
    **{f"zu_{i}": Entry(f"z_u{i}", "m", f"wheel {i} vertical displacement (positive up)") for i in _CORNER},
    **{f"yu_{i}": Entry(f"y_u{i}", "m", f"wheel {i} lateral displacement (positive left)") for i in _CORNER},
    "zp": Entry("z_p", "m", "seat (driver + seat mass) vertical displacement (positive up)"),
}

#: Output channels of the full car (:data:`chassiskit.ride.fullcar.OUTPUTS`), signs as above.
RIDE_OUTPUTS: dict[str, Entry] = {
    "seat_z_acc": Entry("z_p''", "m/s^2", "seat vertical acceleration"),
    "body_z_acc": Entry("z_c''", "m/s^2", "body vertical acceleration at the CG"),
    "body_y_acc": Entry("y_c''", "m/s^2", "body lateral acceleration at the CG"),
    "body_pitch_acc": Entry("theta''", "rad/s^2", "body pitch angular acceleration"),
    "body_roll_acc": Entry("phi''", "rad/s^2", "body roll angular acceleration"),
    "body_yaw_acc": Entry("psi''", "rad/s^2", "body yaw angular acceleration"),
    **{f"susp_travel_{i}": Entry("", "m", f"suspension travel of corner {i}: body point minus wheel "
                                 "(positive: extension)") for i in _CORNER},
    **{f"tire_defl_{i}": Entry("", "m", f"tyre deflection of wheel {i}: wheel minus road "
                               "(positive: tyre extended)") for i in _CORNER},
    **{f"force_z_{i}": Entry(f"f_z{i}", "N", f"vertical actuator force of corner {i} (positive: body up, "
                             "wheel down)") for i in _CORNER},
    **{f"force_y_{i}": Entry(f"f_y{i}", "N", f"lateral actuator force of corner {i} (positive: body left, "
                             "wheel right)") for i in _CORNER},
}

#: Measurable signals of the full car besides its outputs and states (the production sensors of
#: :data:`chassiskit.ride.sensors.SENSOR_SETS` among them; :meth:`chassiskit.ride.fullcar.StateSpaceModel.signal_rows`).
#: A body point is where corner i's suspension meets the body (vertical: at the CG's height; lateral: at
#: ``lateral_attachment_height``); accelerations are absolute (an accelerometer reads them plus gravity,
#: which its offset removes).
RIDE_SIGNALS: dict[str, Entry] = {
    **{f"body_z_acc_{i}": Entry("", "m/s^2", f"vertical acceleration of the body at corner {i}'s body point "
                                "(positive up): a body accelerometer") for i in _CORNER},
    **{f"body_y_acc_{i}": Entry("", "m/s^2", f"lateral acceleration of the body at corner {i}'s lateral "
                                "attachment point (positive left)") for i in _CORNER},
    **{f"wheel_z_acc_{i}": Entry("", "m/s^2", f"vertical acceleration of wheel {i} (positive up): a wheel "
                                 "accelerometer") for i in _CORNER},
    **{f"susp_y_travel_{i}": Entry("", "m", f"lateral suspension travel of corner {i}: body point minus wheel "
                                   "(positive: body left of the wheel)") for i in _CORNER},
}

#: Results of every kingpin method (:data:`chassiskit.kingpin.geometry.RESULT_KEYS`), paper B symbols.
KINGPIN_RESULTS: dict[str, Entry] = {
    "caster_deg": Entry("tau", "deg", "caster"),
    "kpi_deg": Entry("sigma", "deg", "kingpin inclination"),
    "scrub_radius_mm": Entry("r_sigma", "mm", "scrub radius"),
    "caster_trail_mm": Entry("r_tau", "mm", "caster trail"),
    "normal_trail_mm": Entry("", "mm", "normal (mechanical) trail"),
    "kingpin_offset_wc_mm": Entry("r_a", "mm", "kingpin offset at wheel centre"),
    "kingpin_offset_wc_horizontal_mm": Entry("", "mm", "kingpin offset at wheel centre, horizontal"),
    "caster_offset_wc_mm": Entry("n_tau", "mm", "caster offset at wheel centre"),
}

#: The sections of the glossary, by what they name.
SECTIONS: dict[str, dict[str, Entry]] = {
    "vehicle parameter": VEHICLE_PARAMETERS,
    "vehicle input": VEHICLE_INPUTS,
    "full-car degree of freedom": RIDE_DOFS,
    "full-car output": RIDE_OUTPUTS,
    "full-car signal": RIDE_SIGNALS,
    "kingpin result": KINGPIN_RESULTS,
}

#: Every name of the glossary: name -> :class:`Entry` (no name is in two sections; tested).
GLOSSARY: dict[str, Entry] = {name: e for section in SECTIONS.values() for name, e in section.items()}


def unit(name: str) -> str:
    """The unit of the quantity called ``name`` (a key of :data:`GLOSSARY`)."""
    return GLOSSARY[name].unit


def label(name: str) -> str:
    """A short human name of ``name``: its description, then its symbol if it has one."""
    e = GLOSSARY[name]
    return f"{e.description} {e.symbol}" if e.symbol else e.description

#: Standard gravity [m/s^2] (ISO 80000-3).
GRAVITY = 9.80665

#: Gravity of the static corner loads [m/s^2], the loads a tyre carries at rest that set its lift-off
#: (``tire_lift_off``): the linear car's equilibrium under gravity with every mass's weight (body, seat,
#: the four unsprung masses), :func:`chassiskit.ride.fullcar.static_corner_loads`. 9.81, the value of
#: vehicle data sheets, so a corner load computed by hand from one agrees to the newton.
STATIC_LOAD_GRAVITY = 9.81

#: Corner names in order.
CORNERS = ("front-left", "front-right", "rear-left", "rear-right")

#: Which road track feeds each corner (0 left, 1 right). Tuples (immutable; ``np.asarray`` for a mask): this
#: module loads no NumPy, which ``chassiskit --help`` would pay 0.1 s for.
CORNER_TRACK = (0, 1, 0, 1)

#: Whether each corner is a rear corner (delayed by the wheelbase).
CORNER_IS_REAR = (False, False, True, True)


def corner_positions(l_f: float, l_r: float, l_1, l_2) -> tuple[np.ndarray, np.ndarray]:
    """Longitudinal and lateral positions of the four corners relative to the CG.

    Parameters
    ----------
    l_f, l_r : float
        CG to front / rear axle [m].
    l_1, l_2 : float or (float, float)
        CG to left / right wheel track line [m]: one value for both axles or ``(front, rear)``.

    Returns
    -------
    x, y : ndarray, shape (4,)
        Corner coordinates [m], ISO 8855 (x forward, y left), corners 1..4.
    """
    import numpy as np

    l1f, l1r = (l_1, l_1) if isinstance(l_1, (int, float)) else l_1
    l2f, l2r = (l_2, l_2) if isinstance(l_2, (int, float)) else l_2
    x = np.array([l_f, l_f, -l_r, -l_r], dtype=float)
    y = np.array([l1f, -l2f, l1r, -l2r], dtype=float)
    return x, y


def anti_roll_angle(d_left, d_right, track):
    """Twist angle of an anti-roll bar [rad]: ``(d_left - d_right) / track``.

    Parameters
    ----------
    d_left, d_right : float or ndarray
        Suspension deflections (body point minus wheel) of the axle's left and right corners [m].
    track : float
        The axle's track, left plus right distance from the CG [m].
    """
    return (d_left - d_right) / track
