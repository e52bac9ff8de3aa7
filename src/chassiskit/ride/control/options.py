"""The options of each control law: one frozen dataclass per law, documented, with units and defaults.

Each field carries its unit, a one-line description and the kind of value it takes in its
``metadata``; an options object is checked when it is made (a value of the wrong type or out of
range raises :class:`~chassiskit.errors.InputError` naming the field as
``controller_options.NAME``). :meth:`LawOptions.from_mapping` also checks the names (an unknown
one is refused with the closest valid name). :mod:`.registry` builds every law from these objects;
the law modules take their defaults from them. The timing a law is designed for
(``control_period_s``, ``latency_s``) is not a law option: the run (:class:`chassiskit.study.case.Case`)
owns it.

Examples
--------
>>> LqrOptions.from_mapping({"acc_weight": 10}).acc_weight
10.0
>>> LqrOptions.from_mapping({"acc_wieght": 10})
Traceback (most recent call last):
...
chassiskit.errors.InputError: controller_options.acc_wieght: unknown option 'acc_wieght'; did you mean 'acc_weight'?
"""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import MISSING, dataclass, field, fields
from typing import ClassVar

from ...errors import InputError, closest_hint

#: ``design`` of the designed laws (H-infinity, LQR): ``auto`` designs for the control period and
#: latency whenever they are not the simulation step and 0, else in continuous time (Tustin-discretised),
#: and checks the result on the car (:func:`chassiskit.ride.control.registry.lqr`); ``sampled`` always
#: designs for them; ``continuous`` never does.
DESIGNS = ("auto", "sampled", "continuous")
#: Local control strategies of the hierarchical law, per force channel.
STRATEGIES = ("hinf", "lqr", "skyhook", "passive")
#: Upper levels of the hierarchical law.
UPPER_LEVELS = ("body", "reference", "printed_equations", "off")
#: Local H-infinity designs of the hierarchical law: one per direction (``robust``) or paper A's per corner.
LOCAL_DESIGNS = ("robust", "static_mass_share")
#: The actuator sets a law can drive (``actuators``, a field of the run,
#: :class:`chassiskit.study.case.Case`): ``all`` the eight of the full car (fz_1..fz_4, fy_1..fy_4, paper A's),
#: ``vertical`` fz_1..fz_4 only (what a production active suspension has: the lateral commands are zero).
ACTUATOR_SETS = ("all", "vertical")


def actuator_indices(actuators: str) -> tuple[int, ...]:
    """The command indices (into :data:`chassiskit.ride.fullcar.ACTUATORS`) of the set ``actuators``
    (:data:`ACTUATOR_SETS`).

    Raises
    ------
    InputError
        ``actuators`` is not one of :data:`ACTUATOR_SETS` (``where="actuators"``).

    Examples
    --------
    >>> actuator_indices("vertical")
    (0, 1, 2, 3)
    """
    if actuators not in ACTUATOR_SETS:
        hint = closest_hint(str(actuators), ACTUATOR_SETS, otherwise="")
        raise InputError(f"must be one of {', '.join(ACTUATOR_SETS)}, got {actuators!r}{hint}", where="actuators")
    return tuple(range(8)) if actuators == "all" else (0, 1, 2, 3)


#: Option values that were called otherwise: the old name is refused with the new one.
RENAMED = {"paper": ("printed_equations", "static_mass_share", "symmetric_difference")}

_FLOAT, _BOOL, _CHOICE, _AUTO_FLOAT, _OPTIONAL_FLOAT, _STRATEGY, _GUARD = (
    "float", "bool", "choice", "auto|float", "none|float", "strategy", "travel_guard")


def option(default, unit: str, doc: str, kind: str = _FLOAT, *, choices: tuple = (), minimum: float | None = None,
           above: float | None = None, maximum: float | None = None):
    """A law option: a dataclass field with its unit, description and value check in ``metadata``.

    Parameters
    ----------
    default
        The default value.
    unit : str
        The unit (``"N s/m"``; ``"-"`` for a number without unit, ``""`` for a name).
    doc : str
        One line on what it does.
    kind : str
        ``"float"``, ``"bool"``, ``"choice"`` (one of ``choices``), ``"auto|float"``, ``"none|float"``,
        ``"strategy"`` (one of :data:`STRATEGIES` or eight of them) or ``"travel_guard"``.
    minimum, above : float, optional
        The smallest value allowed (``minimum``), or the value it must exceed (``above``).
    maximum : float, optional
        The largest value allowed.
    """
    return field(default=default, metadata=dict(unit=unit, doc=doc, kind=kind, choices=tuple(choices),
                                                minimum=minimum, above=above, maximum=maximum))


def strategies(spec) -> tuple[str, ...]:
    """Eight strategies (fz_1..fz_4, fy_1..fy_4) from one name, a comma list of 8, or a sequence."""
    items = [s.strip() for s in spec.split(",")] if isinstance(spec, str) else list(spec)
    if len(items) == 1:
        items = items * 8
    if len(items) != 8:
        raise InputError(f"give one strategy or eight (fz_1..fz_4, fy_1..fy_4), got {len(items)}", where="strategy")
    for s in items:
        if s not in STRATEGIES:
            hint = closest_hint(str(s), STRATEGIES)
            raise InputError(f"unknown strategy '{s}'{hint}; choose from {', '.join(STRATEGIES)}", where="strategy")
    return tuple(items)


def _real(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _checked_number(name: str, value, meta: dict) -> float:
    if not (_real(value) and math.isfinite(value)):
        raise InputError(f"must be a finite number{_unit(meta)}, got {value!r}", where=f"controller_options.{name}")
    lo, above = meta["minimum"], meta["above"]
    if lo is not None and value < lo:
        raise InputError(f"must be >= {lo:g}{_unit(meta)}, got {value!r}", where=f"controller_options.{name}")
    if above is not None and not value > above:
        raise InputError(f"must be > {above:g}{_unit(meta)}, got {value!r}", where=f"controller_options.{name}")
    hi = meta.get("maximum")
    if hi is not None and value > hi:
        raise InputError(f"must be <= {hi:g}{_unit(meta)}, got {value!r}", where=f"controller_options.{name}")
    return float(value)


def _unit(meta: dict) -> str:
    return f" [{meta['unit']}]" if meta["unit"] not in ("", "-") else ""


def _checked(name: str, value, meta: dict):
    """``value`` of option ``name`` checked against its metadata, numbers as ``float``."""
    kind, where = meta["kind"], f"controller_options.{name}"
    if kind == _FLOAT:
        return _checked_number(name, value, meta)
    if kind == _BOOL:
        if not isinstance(value, bool):
            raise InputError(f"must be true or false, got {value!r}", where=where)
        return value
    if kind == _CHOICE:
        renamed = [new for new in RENAMED.get(value, ()) if new in meta["choices"]] if isinstance(value, str) else []
        if renamed:
            raise InputError(f"{value!r} is now called {renamed[0]!r}", where=where)
        if value not in meta["choices"]:
            raise InputError(f"must be one of {', '.join(meta['choices'])}, got {value!r}", where=where)
        return value
    if kind == _AUTO_FLOAT:
        return value if value == "auto" else _checked_number(name, value, meta)
    if kind == _OPTIONAL_FLOAT:
        return None if value is None else _checked_number(name, value, meta)
    if kind == _STRATEGY:
        try:
            strategies(value)
        except (InputError, TypeError) as e:
            raise InputError(getattr(e, "detail", str(e)), where=where) from None
        return value if isinstance(value, str) else tuple(value)  # a tuple: the options stay hashable
    if kind == _GUARD:
        from ..law import TravelGuard

        if value in ("auto", "off") or isinstance(value, (dict, TravelGuard)):
            return value
        raise InputError(f"must be auto, off, a TravelGuard or a dict of its fields, got {value!r}", where=where)
    raise AssertionError(kind)  # pragma: no cover - every kind is listed above


def check_value(options_class, name: str, value, where: str | None = None):
    """``value`` of the field ``name`` of ``options_class`` checked as the dataclass checks it (a
    law's builder called directly from Python checks its arguments with this); ``where`` names it
    in the error (default ``controller_options.NAME``).

    Raises
    ------
    InputError
        The value is not one the field takes (an old name of a value: the new one is named).
    """
    meta = {f.name: f.metadata for f in fields(options_class)}[name]
    try:
        return _checked(name, value, meta)
    except InputError as e:
        if where is None:
            raise
        raise InputError(e.detail, where=where) from None


@dataclass(frozen=True)
class LawOptions:
    """Base of the options dataclasses: checks every field when made (see the module)."""

    #: The controller name these options belong to.
    controller: ClassVar[str] = ""

    def __post_init__(self):
        for f in fields(self):
            object.__setattr__(self, f.name, _checked(f.name, getattr(self, f.name), f.metadata))

    @classmethod
    def names(cls) -> list[str]:
        """The option names, in declaration order."""
        return [f.name for f in fields(cls)]

    @classmethod
    def from_mapping(cls, options) -> "LawOptions":
        """The options of a mapping of names to values (a sweep spec's ``controller_options``, the
        command line's ``--law-option``); an unknown name is refused with the closest valid one."""
        allowed = cls.names()
        for k in options:
            if k not in allowed:
                hint = closest_hint(str(k), allowed, otherwise=f"; allowed: {', '.join(allowed) or 'none'}")
                raise InputError(f"unknown option '{k}'{hint}", where=f"controller_options.{k}")
        return cls(**dict(options))

    def changed(self) -> dict:
        """The fields whose value is not the default, by name: what the law functions are called with,
        so an option given at its default and one left out make the same call (and the same design
        cache key)."""
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.default is MISSING or not _same(v, f.default):
                out[f.name] = v
        return out

    def to_dict(self) -> dict:
        """Every field by name."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def parse(cls, name: str, text: str):
        """The value of option ``name`` written as ``text`` on the command line, in the field's type
        (checked when the options are made): numbers, ``true``/``false``, ``auto``, ``none``, a
        name, or (``travel_guard``) a JSON object of the guard's fields."""
        meta = {f.name: f.metadata for f in fields(cls)}[name]
        kind, t = meta["kind"], text.strip()
        if kind == _BOOL:
            low = t.lower()
            if low in ("true", "yes", "1", "on"):
                return True
            if low in ("false", "no", "0", "off"):
                return False
            return t
        if kind == _FLOAT or (kind == _AUTO_FLOAT and t != "auto") or (kind == _OPTIONAL_FLOAT and t.lower() != "none"):
            try:
                return float(t)
            except ValueError:
                raise InputError(f"must be a number{_unit(meta)}, got {t!r}", where=f"controller_options.{name}") from None
        if kind == _OPTIONAL_FLOAT:
            return None
        if kind == _GUARD and t.startswith("{"):
            try:
                return json.loads(t)
            except json.JSONDecodeError as e:
                raise InputError(f"not a JSON object: {e.msg}", where=f"controller_options.{name}") from None
        return t

    @classmethod
    def describe(cls) -> list[tuple[str, str, str, str, str]]:
        """``(name, type, default, unit, description)`` of every option, for ``--list-options``."""
        rows = []
        for f in fields(cls):
            m = f.metadata
            kind = "|".join(m["choices"]) if m["kind"] == _CHOICE else m["kind"]
            if m["kind"] == _STRATEGY:
                kind = f"{'|'.join(STRATEGIES)} (or 8, comma-separated)"
            elif m["kind"] == _GUARD:
                kind = "auto|off|JSON object"
            rows.append((f.name, kind, _shown(f.default), m["unit"], m["doc"]))
        return rows


def _same(a, b) -> bool:
    return type(a) is type(b) and a == b if not (_real(a) and _real(b)) else float(a) == float(b)


def _shown(v) -> str:
    if v is None:
        return "none"
    if isinstance(v, bool):
        return str(v).lower()
    return f"{v:g}" if isinstance(v, float) else str(v)


#: ``tuning`` of the LQR, LQG and H-infinity laws (:mod:`chassiskit.ride.control.tuning`): ``car`` weighs
#: each channel by the passive car's own response, ``paper`` uses paper A's weights (``acc_weight`` etc.),
#: ``auto`` is ``paper`` on paper A's car or when one of those weights is given, else ``car``.
TUNINGS = ("auto", "paper", "car")


def _tuning():
    return option("auto", "", "the cost: the car's own (car), paper A's weights (paper), or auto", _CHOICE,
                  choices=TUNINGS)


def _comfort_weight():
    return option(0.5, "-", "with the car's cost: 0 road holding .. 1 comfort", minimum=0.0, maximum=1.0)


def _design():
    return option("auto", "", "design for the control period and latency (sampled), in continuous time, or "
                  "choose (auto)", _CHOICE, choices=DESIGNS)


@dataclass(frozen=True)
class PassiveOptions(LawOptions):
    """The passive car: no options."""

    controller: ClassVar[str] = "passive"


@dataclass(frozen=True)
class SkyhookOptions(LawOptions):
    """Skyhook law (:func:`chassiskit.ride.control.semiactive.skyhook`).

    Attributes
    ----------
    c_sky : float
        Vertical skyhook damping [N s/m] (default 2500).
    c_sky_y : float
        Lateral skyhook damping [N s/m] (default 400).
    velocity_corner_hz : float
        With ``sensors="ecu"``: the corner frequency of the leaky integrator that estimates the
        body-point velocities from the accelerometers [Hz] (default 0.3;
        :func:`chassiskit.ride.control.semiactive.velocity_estimator`).
    """

    controller: ClassVar[str] = "skyhook"
    c_sky: float = option(2500.0, "N s/m", "vertical skyhook damping", minimum=0.0)
    c_sky_y: float = option(400.0, "N s/m", "lateral skyhook damping", minimum=0.0)
    velocity_corner_hz: float = option(0.3, "Hz", "corner of the velocity estimate (sensors ecu)", above=0.0)


@dataclass(frozen=True)
class GroundhookOptions(LawOptions):
    """Groundhook law (:func:`chassiskit.ride.control.semiactive.groundhook`).

    Attributes
    ----------
    c_ground : float
        Vertical groundhook damping [N s/m] (default 1500).
    c_ground_y : float
        Lateral groundhook damping [N s/m] (default 200).
    velocity_corner_hz : float
        With ``sensors="ecu"``: the corner frequency of the leaky integrator that estimates the
        wheel velocities from the accelerometers [Hz] (default 0.3;
        :func:`chassiskit.ride.control.semiactive.velocity_estimator`).
    """

    controller: ClassVar[str] = "groundhook"
    c_ground: float = option(1500.0, "N s/m", "vertical groundhook damping", minimum=0.0)
    c_ground_y: float = option(200.0, "N s/m", "lateral groundhook damping", minimum=0.0)
    velocity_corner_hz: float = option(0.3, "Hz", "corner of the velocity estimate (sensors ecu)", above=0.0)


@dataclass(frozen=True)
class LqrOptions(LawOptions):
    """Full-state LQR (:func:`chassiskit.ride.control.lqr.law`): the cost weighs each output by one
    over its limit.

    Attributes
    ----------
    acc_weight : float
        Weight of the body accelerations [s^2/m] (default 3).
    travel_limit : float
        Suspension travel that costs as much as ``acc_weight`` m/s^2 [m] (default 0.1).
    tire_limit : float
        Tyre deflection scale [m] (default 0.02).
    force_scale : float
        Actuator force scale [N] (default 100).
    design : {"auto", "sampled", "continuous"}
        How the gain is designed (:data:`DESIGNS`; default auto).
    tuning : {"auto", "paper", "car"}
        The cost (:data:`TUNINGS`, :func:`chassiskit.ride.control.tuning.resolve`; default auto): with
        ``car`` the four options above are not used.
    comfort_weight : float
        With the car's cost, where on its front [-]: 0 road holding, 1 comfort (default 0.5, about
        the passive car's travel).
    anti_windup : bool
        A law with states of its own (the car's cost's weighting filters, the forces behind an
        actuator lag) runs them on the force applied at the limit (default true;
        :mod:`chassiskit.ride.control.anti_windup`); a static law has nothing to wind up.
    """

    controller: ClassVar[str] = "lqr"
    acc_weight: float = option(3.0, "s^2/m", "weight of the body accelerations", minimum=0.0)
    travel_limit: float = option(0.1, "m", "suspension travel scale of the cost", above=0.0)
    tire_limit: float = option(0.02, "m", "tyre deflection scale of the cost", above=0.0)
    force_scale: float = option(100.0, "N", "actuator force scale of the cost", above=0.0)
    design: str = _design()
    tuning: str = _tuning()
    comfort_weight: float = _comfort_weight()
    anti_windup: bool = option(True, "", "run the law's own states on the force applied at the limit", _BOOL)


@dataclass(frozen=True)
class HinfOptions(LawOptions):
    """Centralized H-infinity law (:func:`chassiskit.ride.control.centralized.law`).

    Attributes
    ----------
    acc_weight : float
        Weight of the body accelerations [s^2/m] (default 3).
    acc_lowpass_hz : float
        Corner frequency of the acceleration weight's low-pass [Hz]; 0 for a flat weight (default 5).
    travel_limit : float
        Suspension travel scale [m] (default 0.1).
    tire_limit : float
        Tyre deflection scale [m] (default 0.02).
    force_scale : float
        Actuator force scale [N] (default 100).
    lateral_road_scale : float
        Lateral road input relative to the vertical one [-] (default 0.125).
    noise : float
        Sensor noise weight [measurement unit] (default 1e-3).
    measure_travel : bool
        Whether the suspension travels are measured besides the velocities (default false).
    design : {"auto", "sampled", "continuous"}
        How the controller is designed (:data:`DESIGNS`; default auto).
    anti_windup : bool
        Back-calculate what the force limit takes off into the controller's state (default true;
        :mod:`chassiskit.ride.control.anti_windup`).
    tuning : {"auto", "paper", "car"}
        The weights (:data:`TUNINGS`; default auto): with ``car`` ``acc_weight``, ``travel_limit``,
        ``tire_limit`` and ``force_scale`` come from the car's passive responses
        (:func:`chassiskit.ride.control.tuning.hinf_weights`), each one given overriding its value.
    comfort_weight : float
        With the car's weights, where on the front [-]: 0 road holding, 1 comfort (default 0.5).
    """

    controller: ClassVar[str] = "hinf"
    acc_weight: float = option(3.0, "s^2/m", "weight of the body accelerations", minimum=0.0)
    acc_lowpass_hz: float = option(5.0, "Hz", "low-pass corner of the acceleration weight (0: flat)", minimum=0.0)
    travel_limit: float = option(0.1, "m", "suspension travel scale of the cost", above=0.0)
    tire_limit: float = option(0.02, "m", "tyre deflection scale of the cost", above=0.0)
    force_scale: float = option(100.0, "N", "actuator force scale of the cost", above=0.0)
    lateral_road_scale: float = option(0.125, "-", "lateral road input relative to the vertical", minimum=0.0)
    noise: float = option(1e-3, "measurement unit", "sensor noise weight", minimum=0.0)
    measure_travel: bool = option(False, "", "measure the suspension travels besides the velocities", _BOOL)
    design: str = _design()
    anti_windup: bool = option(True, "", "feed what the force limit takes off back into the law's state", _BOOL)
    tuning: str = _tuning()
    comfort_weight: float = _comfort_weight()


@dataclass(frozen=True)
class LqgOptions(LawOptions):
    """LQG on the ECU sensors (:func:`chassiskit.ride.control.lqg.law`): the LQR cost of
    :class:`LqrOptions` and the road its Kalman filter assumes.

    Attributes
    ----------
    acc_weight, travel_limit, tire_limit, force_scale : float
        The LQR cost, as :class:`LqrOptions` (defaults 3 s^2/m, 0.1 m, 0.02 m, 100 N).
    road_class : str
        ISO 8608 class of the vertical road the filter assumes (process noise; default C).
    lateral_class : str
        ISO 8608 class of the lateral road input the filter assumes (default A).
    speed_kmh : float
        Speed the filter assumes [km/h] (default 80).
    anti_windup : bool
        Back-calculate what the force limit takes off into the controller's state (default true;
        :mod:`chassiskit.ride.control.anti_windup`).
    tuning, comfort_weight
        The regulator's cost, as :class:`LqrOptions` (defaults auto, 0.5).
    """

    controller: ClassVar[str] = "lqg"
    acc_weight: float = option(3.0, "s^2/m", "weight of the body accelerations", minimum=0.0)
    travel_limit: float = option(0.1, "m", "suspension travel scale of the cost", above=0.0)
    tire_limit: float = option(0.02, "m", "tyre deflection scale of the cost", above=0.0)
    force_scale: float = option(100.0, "N", "actuator force scale of the cost", above=0.0)
    road_class: str = option("C", "", "ISO 8608 class of the road the Kalman filter assumes", _CHOICE,
                             choices=tuple("ABCDEFGH"))
    lateral_class: str = option("A", "", "ISO 8608 class of the lateral road input the Kalman filter assumes", _CHOICE,
                                choices=tuple("ABCDEFGH"))
    speed_kmh: float = option(80.0, "km/h", "speed the Kalman filter assumes", above=0.0)
    anti_windup: bool = option(True, "", "feed what the force limit takes off back into the law's state", _BOOL)
    tuning: str = _tuning()
    comfort_weight: float = _comfort_weight()


@dataclass(frozen=True)
class HierarchicalOptions(LawOptions):
    """Hierarchical law (:func:`chassiskit.ride.control.hierarchical.law`): an upper level over eight local laws.

    Attributes
    ----------
    strategy : str or sequence of str
        Local strategy, one for all or eight (fz_1..fz_4, fy_1..fy_4) from :data:`STRATEGIES` (default hinf).
    design : {"auto", "sampled", "continuous"}
        How the local designs are made (:data:`DESIGNS`; default auto).
    upper_level : {"body", "reference", "printed_equations", "off"}
        The upper level (default body).
    warp_gain : float or "auto"
        Gain of the vertical local laws on the warp pattern [-] (default auto: the first stable of
        :data:`~chassiskit.ride.control.hierarchical.WARP_GAINS`).
    pitch_gain : float
        Gain on the pitch pattern [-] (default 0.5).
    warp_gain_y : float
        Gain of the lateral local laws on their warp pattern [-] (default 1).
    yaw_gain : float or "auto"
        Gain on the yaw pattern [-] (default auto: the first stable of
        :data:`~chassiskit.ride.control.hierarchical.YAW_GAINS`).
    local_design : {"robust", "static_mass_share"}
        One robust local design per direction, or paper A's per corner (default robust).
    reference_damping_ratio : float
        Damping ratio of the reference model (``upper_level="reference"``) [-] (default 0.7).
    reference_frequency_hz : float or None
        Natural frequency of the reference model [Hz] (default none: the car's own).
    prediction_time_s : float
        Preview time of paper A's upper level (``upper_level="printed_equations"``) [s] (default 0.5).
    feedforward_gain : float
        Gain of paper A's feedforward [-] (default 1).
    body_acc_weight : float
        Weight of the body acceleration in the local designs [s^2/m] (default 0.6).
    comfort_scale : float
        Scale of the local designs' comfort weight [-] (default 1).
    c_sky, c_sky_y : float
        Vertical and lateral damping of skyhook local laws [N s/m] (defaults 2500, 400).
    travel_guard : "auto", "off", TravelGuard or dict
        The end-stop guard (:mod:`chassiskit.ride.control.travel_guard`; default auto).
    anti_windup : bool
        Back-calculate what the force limit takes off into the local H-infinity laws' states (default true;
        :mod:`chassiskit.ride.control.anti_windup`).
    """

    controller: ClassVar[str] = "hierarchical"
    strategy: object = option("hinf", "", "local strategy: one name, or eight comma-separated", _STRATEGY)
    design: str = _design()
    upper_level: str = option("body", "", "the upper level", _CHOICE, choices=UPPER_LEVELS)
    warp_gain: object = option("auto", "-", "vertical local gain on the warp pattern (auto: first stable)", _AUTO_FLOAT)
    pitch_gain: float = option(0.5, "-", "gain on the pitch pattern")
    warp_gain_y: float = option(1.0, "-", "lateral local gain on the warp pattern")
    yaw_gain: object = option("auto", "-", "gain on the yaw pattern (auto: first stable)", _AUTO_FLOAT)
    local_design: str = option("robust", "", "one robust design per direction, or paper A's per corner", _CHOICE,
                               choices=LOCAL_DESIGNS)
    reference_damping_ratio: float = option(0.7, "-", "damping ratio of the reference model", above=0.0)
    reference_frequency_hz: object = option(None, "Hz", "natural frequency of the reference model (none: the car's)",
                                            _OPTIONAL_FLOAT, above=0.0)
    prediction_time_s: float = option(0.5, "s", "preview time of paper A's upper level", above=0.0)
    feedforward_gain: float = option(1.0, "-", "gain of paper A's feedforward")
    body_acc_weight: float = option(0.6, "s^2/m", "body acceleration weight of the local designs", above=0.0)
    comfort_scale: float = option(1.0, "-", "scale of the local designs' comfort weight", above=0.0)
    c_sky: float = option(2500.0, "N s/m", "vertical damping of skyhook local laws", minimum=0.0)
    c_sky_y: float = option(400.0, "N s/m", "lateral damping of skyhook local laws", minimum=0.0)
    travel_guard: object = option("auto", "", "end-stop guard: auto, off, or a JSON object of its fields", _GUARD)
    anti_windup: bool = option(True, "", "feed what the force limit takes off back into the law's state", _BOOL)


#: The options class of each registered law, by controller name.
OPTIONS = {cls.controller: cls for cls in (PassiveOptions, SkyhookOptions, GroundhookOptions, LqrOptions, HinfOptions,
                                           HierarchicalOptions, LqgOptions)}
