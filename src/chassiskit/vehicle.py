"""Vehicle parameters: the full-car dataclass, the glossary of its names and units, presets, TOML I/O."""

from __future__ import annotations

import dataclasses
import decimal
import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

from .conventions import NONLINEAR_FIELDS, PER_AXLE, PER_CORNER, TYPICAL, VEHICLE_INPUTS, VEHICLE_PARAMETERS
from .errors import InputError, closest_hint, closest_name
from .files import read_toml

#: Glossary of the vehicle parameters: field -> (paper symbol, unit, description); the entries
#: of :data:`chassiskit.conventions.VEHICLE_PARAMETERS`, where they are defined.
GLOSSARY: dict[str, tuple[str, str, str]] = VEHICLE_PARAMETERS

#: Aliases accepted in files and overrides: paper symbols, with and without the underscore.
ALIASES: dict[str, str] = {}
for _name, (_sym, _u, _d) in GLOSSARY.items():
    if "(" in _sym:  # a function's symbol (F_z(v)) is no name
        continue
    ALIASES[_sym] = _name
    ALIASES[_sym.replace("_", "")] = _name

#: Words of an unknown key -> the field an engineer most likely meant (by meaning, not spelling):
#: checked in order, the first word found in the key wins.
MEANINGS: tuple[tuple[str, str], ...] = (
    ("unsprung", "unsprung_mass"), ("wheel_mass", "unsprung_mass"), ("corner_mass", "unsprung_mass"),
    ("arb", "anti_roll_stiffness_*"), ("anti_roll", "anti_roll_stiffness_*"), ("antiroll", "anti_roll_stiffness_*"),
    ("sway", "anti_roll_stiffness_*"), ("stabili", "anti_roll_stiffness_*"),
    ("tyre", "tire_stiffness_z"), ("tire", "tire_stiffness_z"),
    ("spring", "susp_stiffness_z"), ("stiffness", "susp_stiffness_z"), ("rate", "susp_stiffness_z"),
    ("damper", "susp_damping_z"), ("damping", "susp_damping_z"), ("shock", "susp_damping_z"),
    ("wheelbase", "wheelbase"), ("wheel_base", "wheelbase"), ("weight_dist", "front_axle_load_frac"),
    ("load", "front_axle_load_frac"), ("track", "track_front"),
    ("ixx", "roll_inertia"), ("iyy", "pitch_inertia"), ("izz", "yaw_inertia"),
    ("driver", "seat_mass"), ("mass", "sprung_mass"), ("weight", "sprung_mass"),
    ("notes", "description"), ("comment", "description"), ("name", "description"),
)

#: Fields that may be zero; every other field must be strictly positive unless it takes any sign.
_MAY_BE_ZERO = {"anti_roll_stiffness_front", "anti_roll_stiffness_rear", "bump_stop_clearance_m", "bump_stop_stiffness",
                "bump_stop_stiffness_cubic", "rebound_stop_clearance_m", "rebound_stop_stiffness",
                "rebound_stop_stiffness_cubic"}
_MAY_BE_ANY_SIGN = {"lateral_attachment_height", "seat_lateral_offset", "seat_longitudinal_offset"}
#: Fields written by :meth:`FullCar.to_dict` and :func:`to_toml` only when not at their default,
#: so that a car without them serializes (and hashes into case ids and design keys) as before they existed.
_OMIT_AT_DEFAULT = ("anti_roll_stiffness_front", "anti_roll_stiffness_rear") + NONLINEAR_FIELDS
#: The end stops: (clearance, linear stiffness, cubic stiffness) fields of each.
STOPS = (("bump_stop_clearance_m", "bump_stop_stiffness", "bump_stop_stiffness_cubic"),
         ("rebound_stop_clearance_m", "rebound_stop_stiffness", "rebound_stop_stiffness_cubic"))
_AXLES = ("front", "rear")

#: Largest magnitude of a parameter, by unit: beyond any road vehicle by a wide margin (a 450 t mining
#: truck, a rail wagon's suspension, a 20 m articulated bus all stay far inside). A value past it is a
#: unit or typing mistake: a 1e300 kg body would simulate without complaint, its slow modes no
#: step check could catch. Small values are left to the step check of a simulation
#: (:mod:`chassiskit.ride.step_check`), which names the fastest mode they make.
PLAUSIBLE_MAX: dict[str, float] = {"kg": 1e6, "kg m^2": 1e8, "N/m": 1e10, "N s/m": 1e9, "m": 100.0,
                                   "N m/rad": 1e10, "N/m^3": 1e14, "Hz": 1e5, "N/s": 1e10}

_FORMS = {"corner": "a number, { front = ..., rear = ... } or four numbers in corner order "
                    "(front-left, front-right, rear-left, rear-right)",
          "axle": "a number or { front = ..., rear = ... }"}


def _number(v: Any, name: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"must be a number, got {v!r}", where=f"field '{name}'")
    try:
        v = float(v)
    except OverflowError:  # an integer of hundreds of digits
        raise InputError("must be finite, got an integer beyond 1e308", where=f"field '{name}'") from None
    if not math.isfinite(v):
        raise InputError(f"must be finite, got {v}", where=f"field '{name}'")
    unit = GLOSSARY[name][1]
    if abs(v) > PLAUSIBLE_MAX[unit]:
        raise InputError(f"{v:g} {unit} is beyond any physical range for a road vehicle (at most "
                         f"{PLAUSIBLE_MAX[unit]:g} {unit}); check the unit", where=f"field '{name}'")
    if name in _MAY_BE_ANY_SIGN:
        return v
    if name in _MAY_BE_ZERO:
        if v < 0:
            raise InputError(f"must be >= 0 [{unit}], got {v}", where=f"field '{name}'")
    elif v <= 0:
        raise InputError(f"must be > 0 [{unit}], got {v}", where=f"field '{name}'")
    return v


def _values(v: Any, name: str, n: int) -> tuple[float, ...]:
    """``v`` (a number, ``{front, rear}``, or ``n`` numbers) as ``n`` validated floats (4 corners or 2 axles)."""
    kind = "corner" if n == 4 else "axle"
    if isinstance(v, Mapping):
        keys = set(v)
        if keys != set(_AXLES):
            missing = [a for a in _AXLES if a not in keys]
            extra = sorted(str(k) for k in keys - set(_AXLES))
            what = (f"the table has no '{missing[0]}'" if missing else f"unknown key '{extra[0]}' in the table")
            raise InputError(f"{what}; give {_FORMS[kind]}", where=f"field '{name}'")
        f, r = _number(v["front"], name), _number(v["rear"], name)
        return (f, f, r, r) if n == 4 else (f, r)
    if isinstance(v, (list, tuple)):
        if len(v) != n:
            raise InputError(f"{len(v)} numbers; give {_FORMS[kind]}", where=f"field '{name}'")
        return tuple(_number(x, name) for x in v)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"must be {_FORMS[kind]}, got {v!r}", where=f"field '{name}'")
    x = _number(v, name)
    return (x,) * n


@dataclass(frozen=True)
class DamperCurve:
    """A damper's force against its extension velocity: piecewise linear through the points
    ``(velocity_m_s[j], force_n[j])`` [m/s, N], extended linearly beyond the ends; validated on
    construction (at least two points, velocities increasing, forces non-decreasing, ``F(0) = 0``)."""

    velocity_m_s: tuple[float, ...]
    force_n: tuple[float, ...]

    def __post_init__(self) -> None:
        where = "field 'damper_curve_z'"
        v, f = self.velocity_m_s, self.force_n
        for key, vals in (("velocity_m_s", v), ("force_n", f)):
            if not isinstance(vals, (list, tuple)) or any(isinstance(x, bool) or not isinstance(x, (int, float))
                                                          or not math.isfinite(x) for x in vals):
                raise InputError(f"'{key}' must be a list of finite numbers, got {vals!r}", where=where)
        v, f = tuple(float(x) for x in v), tuple(float(x) for x in f)
        if len(v) != len(f):
            raise InputError(f"{len(v)} velocities and {len(f)} forces; give one force per velocity", where=where)
        if len(v) < 2:
            raise InputError(f"needs at least two points, got {len(v)}", where=where)
        for j in range(1, len(v)):
            if not v[j] > v[j - 1]:
                raise InputError(f"velocities must increase: {v[j]:g} m/s after {v[j - 1]:g} m/s", where=where)
            if f[j] < f[j - 1]:
                raise InputError(f"not monotone: the force falls from {f[j - 1]:g} N at {v[j - 1]:g} m/s to {f[j]:g} N "
                                 f"at {v[j]:g} m/s; a damper's force grows with its velocity", where=where)
        f0 = self._at(v, f, 0.0)
        if abs(f0) > 1e-9 * max(abs(x) for x in f):
            raise InputError(f"must pass through (0, 0): the force at 0 m/s is {f0:g} N", where=where)
        if max(abs(x) for x in f) > 1e7 or max(abs(x) for x in v) > 1e3:
            raise InputError("beyond any physical range for a road vehicle (forces within 1e7 N, velocities within "
                             "1e3 m/s); check the units", where=where)
        object.__setattr__(self, "velocity_m_s", v)
        object.__setattr__(self, "force_n", f)

    @staticmethod
    def _at(v, f, x: float) -> float:
        j = 0
        while j < len(v) - 2 and x > v[j + 1]:
            j += 1
        return f[j] + (f[j + 1] - f[j]) * (x - v[j]) / (v[j + 1] - v[j])

    def force(self, velocity: float) -> float:
        """The force [N] at the extension velocity ``velocity`` [m/s]."""
        return self._at(self.velocity_m_s, self.force_n, float(velocity))

    def to_dict(self) -> dict:
        """``{"velocity_m_s": [...], "force_n": [...]}``, the vehicle file's table."""
        return {"velocity_m_s": list(self.velocity_m_s), "force_n": list(self.force_n)}


def _curve(v: Any) -> DamperCurve:
    if isinstance(v, DamperCurve):
        return v
    if isinstance(v, Mapping) and set(v) == {"velocity_m_s", "force_n"}:
        return DamperCurve(v["velocity_m_s"], v["force_n"])
    raise InputError(f"must be a table {{ velocity_m_s = [...], force_n = [...] }}, {{ front = table, rear = table }} "
                     f"or four tables, got {v!r}", where="field 'damper_curve_z'")


def _curves(v: Any) -> tuple[DamperCurve, ...]:
    """A damper curve in any per-corner form as four :class:`DamperCurve`."""
    if isinstance(v, Mapping) and set(v) == set(_AXLES):
        f, r = _curve(v["front"]), _curve(v["rear"])
        return (f, f, r, r)
    if isinstance(v, (list, tuple)) and not isinstance(v, DamperCurve):
        if len(v) != 4:
            raise InputError(f"{len(v)} tables; give one table, {{ front = table, rear = table }} or four tables",
                             where="field 'damper_curve_z'")
        return tuple(_curve(x) for x in v)
    return (_curve(v),) * 4


def _stored(vals: tuple[float, ...]) -> float | tuple[float, ...]:
    """One number when every corner (axle) has the same value: a uniform car is stored, compared,
    printed and serialized as it was when the fields held one value."""
    return vals[0] if all(x == vals[0] for x in vals) else vals


def _decimal_sum(a: float, b: float) -> float:
    """``a + b`` as the sum of their shortest decimal forms, rounded once: 1.2 + 1.65 is 2.85, not
    the binary sum 2.8499999999999996."""
    with decimal.localcontext() as ctx:
        ctx.prec = 60
        return float(decimal.Decimal(repr(a)) + decimal.Decimal(repr(b)))


@dataclass(frozen=True)
class FullCar:
    """Parameters of the 14-DOF full vehicle [SI units]; names and units in :data:`GLOSSARY`.

    The per-corner fields (:data:`chassiskit.conventions.PER_CORNER`: unsprung mass, suspension
    and tyre stiffness and damping) take one number for all four corners (paper A), a mapping
    ``{"front": ..., "rear": ...}`` or four numbers in corner order (front-left, front-right,
    rear-left, rear-right); the tracks ``cg_to_left_track`` / ``cg_to_right_track`` one number or
    ``{"front": ..., "rear": ...}``. A field is stored as a float when its corners (axles) are all
    equal, else as a tuple of four (two) floats; :meth:`corner` and :meth:`axle` always give the
    tuple. All values are validated on construction: masses, inertias, stiffnesses, dampings and
    axle/track distances positive and finite; anti-roll stiffnesses non-negative; seat offsets and
    attachment height finite, of either sign.

    Examples
    --------
    >>> car = preset("wu2014").replace(unsprung_mass={"front": 45, "rear": 42})
    >>> car.unsprung_mass, car.corner("unsprung_mass")
    ((45.0, 45.0, 42.0, 42.0), (45.0, 45.0, 42.0, 42.0))
    >>> preset("wu2014").replace(unsprung_mass=[40, 40, 40, 40]) == preset("wu2014")
    True
    """

    sprung_mass: float
    roll_inertia: float
    pitch_inertia: float
    yaw_inertia: float
    unsprung_mass: float | tuple[float, float, float, float]
    susp_stiffness_z: float | tuple[float, float, float, float]
    susp_damping_z: float | tuple[float, float, float, float]
    susp_stiffness_y: float | tuple[float, float, float, float]
    susp_damping_y: float | tuple[float, float, float, float]
    tire_stiffness_z: float | tuple[float, float, float, float]
    tire_stiffness_y: float | tuple[float, float, float, float]
    seat_mass: float
    seat_stiffness: float
    seat_damping: float
    cg_to_front_axle: float
    cg_to_rear_axle: float
    cg_to_left_track: float | tuple[float, float]
    cg_to_right_track: float | tuple[float, float]
    seat_lateral_offset: float = 0.0
    seat_longitudinal_offset: float = 0.0
    lateral_attachment_height: float = 0.0
    anti_roll_stiffness_front: float = 0.0
    anti_roll_stiffness_rear: float = 0.0
    damper_curve_z: DamperCurve | tuple | None = None
    bump_stop_clearance_m: float | tuple[float, float, float, float] | None = None
    bump_stop_stiffness: float | tuple[float, float, float, float] | None = None
    bump_stop_stiffness_cubic: float | tuple[float, float, float, float] | None = None
    rebound_stop_clearance_m: float | tuple[float, float, float, float] | None = None
    rebound_stop_stiffness: float | tuple[float, float, float, float] | None = None
    rebound_stop_stiffness_cubic: float | tuple[float, float, float, float] | None = None
    tire_lift_off: bool = False
    actuator_bandwidth_hz: float | None = None
    actuator_rate_limit_n_per_s: float | None = None

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in NONLINEAR_FIELDS and v is None:
                continue
            if f.name == "damper_curve_z":
                v = _stored(_curves(v))
            elif f.name == "tire_lift_off":
                if not isinstance(v, bool):
                    raise InputError(f"must be true or false, got {v!r}", where="field 'tire_lift_off'")
            elif f.name in PER_CORNER:
                v = _stored(_values(v, f.name, 4))
            elif f.name in PER_AXLE:
                v = _stored(_values(v, f.name, 2))
            else:
                v = _number(v, f.name)
            object.__setattr__(self, f.name, v)
        for clearance, *stiffness in STOPS:
            given = [n for n in stiffness if getattr(self, n) is not None]
            if getattr(self, clearance) is None and given:
                raise InputError(f"needs {clearance} (where the stop starts)", where=f"field '{given[0]}'")
            if getattr(self, clearance) is not None and not given:
                raise InputError(f"needs {stiffness[0]} or {stiffness[1]} (the stop's stiffness)",
                                 where=f"field '{clearance}'")

    @property
    def is_nonlinear(self) -> bool:
        """Whether the car has any nonlinear element (:data:`chassiskit.conventions.NONLINEAR_FIELDS`)."""
        return any(getattr(self, n) not in (None, False) for n in NONLINEAR_FIELDS)

    def corner(self, name: str) -> tuple:
        """The four corner values of a per-corner field (corners 1..4) [the field's unit]; ``None`` for an
        optional field the car does not have."""
        if name not in PER_CORNER:
            raise InputError(f"not a per-corner field; per-corner fields are {', '.join(PER_CORNER)}", where=name)
        v = getattr(self, name)
        if v is None:
            return None
        return v if isinstance(v, tuple) else (v,) * 4

    def axle(self, name: str) -> tuple[float, float]:
        """``(front, rear)`` of a per-axle field (the tracks) or of a per-corner field whose left and
        right corners are equal [the field's unit]."""
        if name in PER_AXLE:
            v = getattr(self, name)
            return v if isinstance(v, tuple) else (v, v)
        c = self.corner(name)
        if c[0] != c[1] or c[2] != c[3]:
            raise InputError(f"left and right corners differ ({list(c)}); use corner()", where=name)
        return c[0], c[2]

    @property
    def is_per_corner(self) -> bool:
        """Whether any per-corner or per-axle field differs between corners (axles)."""
        return any(isinstance(getattr(self, n), tuple) for n in PER_CORNER + PER_AXLE)

    def corner_positions(self):
        """``(x, y)``, each shape (4,): the corners' positions relative to the CG [m]
        (:func:`chassiskit.conventions.corner_positions`)."""
        from .conventions import corner_positions

        return corner_positions(self.cg_to_front_axle, self.cg_to_rear_axle, self.cg_to_left_track,
                                self.cg_to_right_track)

    @property
    def wheelbase(self) -> float:
        """Wheelbase l_f + l_r [m], the decimal sum of the two distances (1.2 + 1.65 is 2.85)."""
        return _decimal_sum(self.cg_to_front_axle, self.cg_to_rear_axle)

    @property
    def track_front(self) -> float:
        """Front track width, left plus right distance from the CG [m]."""
        (l1, _), (l2, _) = self.axle("cg_to_left_track"), self.axle("cg_to_right_track")
        return l1 + l2

    @property
    def track_rear(self) -> float:
        """Rear track width [m]."""
        (_, l1), (_, l2) = self.axle("cg_to_left_track"), self.axle("cg_to_right_track")
        return l1 + l2

    @property
    def track(self) -> float:
        """Track width l_1 + l_2 [m] of a car whose axles have one track (else :attr:`track_front`,
        :attr:`track_rear`)."""
        if isinstance(self.cg_to_left_track, tuple) or isinstance(self.cg_to_right_track, tuple):
            raise InputError("the track differs by axle; use track_front / track_rear", where="track")
        return self.cg_to_left_track + self.cg_to_right_track

    def to_dict(self) -> dict[str, Any]:
        """All fields as a plain dict (full names): a number, or a list of four corner values, or
        ``{"front": ..., "rear": ...}`` for a track that differs by axle; anti-roll stiffnesses
        only when not zero. :func:`from_mapping` reads it back."""
        out: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in _OMIT_AT_DEFAULT and v == f.default:
                continue
            if isinstance(v, DamperCurve):
                v = v.to_dict()
            elif f.name == "damper_curve_z":
                v = ({"front": v[0].to_dict(), "rear": v[2].to_dict()} if v[0] == v[1] and v[2] == v[3]
                     else [c.to_dict() for c in v])
            elif isinstance(v, tuple):
                v = dict(zip(_AXLES, v)) if f.name in PER_AXLE else list(v)
            out[f.name] = v
        return out

    def replace(self, **changes: Any) -> "FullCar":
        """A copy with some fields changed; accepts full names or paper symbols (``kz``, ``k_z``),
        any form of a per-corner value, and ``<field>.front`` / ``<field>.rear`` for one axle of a
        per-corner or per-axle field (``replace(**{"susp_stiffness_z.front": 30e3})``); ``wheelbase``
        (the front axle's load share kept unless given) and ``track_front`` / ``track_rear`` (the other
        axle's track kept) in place of the fields they stand for."""
        changes = _canonical_keys(changes, where="override")
        base = self.to_dict()
        # an engineer's key replaces the fields it stands for
        if "wheelbase" in changes:
            kept = [n for n in ("cg_to_front_axle", "cg_to_rear_axle") if n in changes]
            for n in ("cg_to_front_axle", "cg_to_rear_axle"):
                base.pop(n)
            if not kept and "front_axle_load_frac" not in changes:  # the load share kept
                changes["front_axle_load_frac"] = self.cg_to_rear_axle / self.wheelbase
        if "track_front" in changes or "track_rear" in changes:
            for n in ("cg_to_left_track", "cg_to_right_track"):
                base.pop(n)
            changes.setdefault("track_front", self.track_front)
            changes.setdefault("track_rear", self.track_rear)
        return from_mapping({**base, **changes})


def _meaning(key: str) -> list[str]:
    """The fields ``key`` most likely means by its words (:data:`MEANINGS`): one, or a front/rear pair."""
    k = key.lower().replace("-", "_")
    for word, name in MEANINGS:
        if word in k:
            if name in ("anti_roll_stiffness_*", "track_front"):
                stem = "anti_roll_stiffness_" if name.startswith("anti") else "track_"
                axles = [a for a in _AXLES if a in k]
                return [stem + a for a in (axles or _AXLES)]
            if name.endswith("_z") and any(t in k for t in ("lateral", "_y", "side")):
                return [name[:-1] + "y"]
            return [name]
    return []


def _suggestion(key: str) -> str:
    """``did you mean 'x'?`` for an unknown key: a near-typo of a name first, then by meaning
    (:data:`MEANINGS`), then the closest spelling; ``""`` when nothing is close."""
    names = {**{n: n for n in GLOSSARY}, **{n: n for n in VEHICLE_INPUTS}, **ALIASES}
    typo = closest_name(key, names, cutoff=0.85)
    close = [typo] if typo else (_meaning(key) or [n for n in [closest_name(key, names, cutoff=0.5)] if n])
    if not close:
        return ""
    tail = ""
    if close[0] in PER_CORNER and any(a in key.lower() for a in _AXLES):
        tail = f" per axle: {close[0]} = {{ front = ..., rear = ... }}"
    return "did you mean " + " or ".join(f"'{c}'" for c in close) + f"?{tail}"


def _split_axle_key(key: str) -> tuple[str, str | None]:
    head, dot, tail = key.rpartition(".")
    return (head, tail) if dot and tail in _AXLES else (key, None)


def _canonical_keys(data: Mapping[str, Any], where: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    unknown: list[str] = []
    for key, value in data.items():
        base, axle = _split_axle_key(key)
        name = base if (base in GLOSSARY or base in VEHICLE_INPUTS) else ALIASES.get(base)
        if name is not None and axle is not None and name not in PER_CORNER + PER_AXLE:
            raise InputError(f"'{name}' has one value for the car; '.{axle}' applies to {', '.join(PER_CORNER + PER_AXLE)}",
                             where=where)
        if name is None:
            unknown.append(key)
            continue
        full = name if axle is None else f"{name}.{axle}"
        if full in out:
            raise InputError(f"parameter '{full}' given twice (as '{key}')", where=where)
        out[full] = value
    if unknown:
        if len(unknown) == 1:
            hint = _suggestion(unknown[0])
            raise InputError(f"unknown vehicle parameter '{unknown[0]}'{'; ' + hint if hint else ''}", where=where)
        parts = [f"'{k}'" + (f" ({_suggestion(k)})" if _suggestion(k) else "") for k in unknown]
        raise InputError(f"unknown vehicle parameters {', '.join(parts)}", where=where)
    return out


def _split_wheelbase(wheelbase: float, cg_to_rear: float) -> float:
    """The other CG-to-axle distance, given one, such that ``FullCar.wheelbase`` gives ``wheelbase`` back exactly."""
    with decimal.localcontext() as ctx:
        ctx.prec = 60
        front = float(decimal.Decimal(repr(wheelbase)) - decimal.Decimal(repr(cg_to_rear)))
    for cand in (front, math.nextafter(front, math.inf), math.nextafter(front, -math.inf)):
        if _decimal_sum(cand, cg_to_rear) == wheelbase:
            return cand
    return front  # not reached for wheelbases of a road vehicle; the sum is then within one ulp


def _engineer_keys(canon: dict[str, Any], where: str) -> None:
    """Turn ``wheelbase`` / ``front_axle_load_frac`` and ``track_front`` / ``track_rear`` into fields, in place."""
    def num(name: str) -> float:
        v = canon.pop(name)
        if isinstance(v, int) and not isinstance(v, bool) and abs(v) > 1e308:
            v = math.inf  # an integer of hundreds of digits: refused below, as not finite
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise InputError(f"must be a number > 0 [{VEHICLE_INPUTS[name].unit}], got {v!r}", where=f"{where}: field '{name}'")
        return float(v)

    desc = canon.pop("description", None)
    if desc is not None and not isinstance(desc, str):
        raise InputError(f"must be text, got {desc!r}", where=f"{where}: field 'description'")
    if "wheelbase" in canon or "front_axle_load_frac" in canon:
        given = [n for n in ("cg_to_front_axle", "cg_to_rear_axle") if n in canon]
        if "wheelbase" not in canon:
            raise InputError("front_axle_load_frac needs wheelbase", where=f"{where}: field 'front_axle_load_frac'")
        if "front_axle_load_frac" in canon and given:
            raise InputError(f"give wheelbase with front_axle_load_frac or with {given[0]}, not both",
                             where=f"{where}: field '{given[0]}'")
        if "front_axle_load_frac" not in canon and len(given) != 1:
            raise InputError("give wheelbase with front_axle_load_frac (or with one of cg_to_front_axle, cg_to_rear_axle)",
                             where=f"{where}: field 'wheelbase'")
        L = num("wheelbase")
        if "front_axle_load_frac" in canon:
            frac = num("front_axle_load_frac")
            if frac >= 1:
                raise InputError(f"must be in (0, 1), got {frac!r}", where=f"{where}: field 'front_axle_load_frac'")
            # the front axle carries l_r / L of the weight; the product of the decimal forms (0.57 of 2.85 is 1.6245)
            with decimal.localcontext() as ctx:
                ctx.prec = 60
                known, name = float(decimal.Decimal(repr(frac)) * decimal.Decimal(repr(L))), "cg_to_rear_axle"
        else:
            name = given[0]
            known = _number(canon[name], name)
            if known >= L:
                raise InputError(f"the CG must lie between the axles: {known!r} m of a {L!r} m wheelbase",
                                 where=f"{where}: field '{name}'")
        other = "cg_to_front_axle" if name == "cg_to_rear_axle" else "cg_to_rear_axle"
        canon[name], canon[other] = known, _split_wheelbase(L, known)
    if "track_front" in canon or "track_rear" in canon:
        both = [n for n in ("track_front", "track_rear") if n in canon]
        if len(both) != 2:
            other = "track_rear" if both == ["track_front"] else "track_front"
            raise InputError(f"give {other} with {both[0]} (one track per axle)", where=f"{where}: field '{both[0]}'")
        for n in ("cg_to_left_track", "cg_to_right_track"):
            if n in canon or any(k.startswith(n + ".") for k in canon):
                raise InputError(f"give track_front / track_rear or {n}, not both", where=f"{where}: field '{n}'")
        tf, tr = num("track_front"), num("track_rear")
        half = {"front": tf / 2, "rear": tr / 2}
        canon["cg_to_left_track"] = dict(half)
        canon["cg_to_right_track"] = dict(half)


def _apply_axle_keys(canon: dict[str, Any], where: str) -> None:
    """Merge ``<field>.front`` / ``<field>.rear`` into their field (its other axle kept), in place."""
    for key in [k for k in canon if "." in k]:
        name, axle = key.split(".")
        value = canon.pop(key)
        if name not in canon:
            raise InputError(f"'{key}' needs a value of '{name}' for the other axle", where=where)
        try:
            if name == "damper_curve_z":
                c = list(_curves(canon[name]))
                k = 0 if axle == "front" else 2
                c[k] = c[k + 1] = _curve(value)
                canon[name] = c
            elif name in PER_CORNER:
                c = list(_values(canon[name], name, 4))
                k = 0 if axle == "front" else 2
                c[k] = c[k + 1] = value
                canon[name] = c
            else:
                a = list(_values(canon[name], name, 2))
                a[_AXLES.index(axle)] = value
                canon[name] = {"front": a[0], "rear": a[1]}
        except InputError as exc:
            raise InputError(exc.detail, where=f"{where}: {exc.where}") from None


def from_mapping(data: Mapping[str, Any], where: str = "vehicle") -> FullCar:
    """Build a validated :class:`FullCar` from a mapping of full names or paper symbols.

    Besides the fields, ``wheelbase`` with ``front_axle_load_frac`` (or with one of the CG-to-axle
    distances), ``track_front`` with ``track_rear`` (wheel lines symmetric about the CG),
    ``description`` (any text, not stored) and ``<field>.front`` / ``<field>.rear`` (one axle of a
    per-corner or per-axle field) are read. ``tire_stiffness_y`` defaults to ``tire_stiffness_z``
    (paper A Eq. 51-52 assumption).

    Raises
    ------
    InputError
        Unknown keys (all in one message, each with the closest name by meaning or spelling),
        a missing or invalid field (the message names it).
    """
    canon = _canonical_keys(data, where=where)
    _engineer_keys(canon, where)
    if "tire_stiffness_y" not in canon and "tire_stiffness_z" in canon:
        canon["tire_stiffness_y"] = canon["tire_stiffness_z"]
    required = [f.name for f in fields(FullCar) if f.default is dataclasses.MISSING]
    missing = [n for n in required if n not in canon]
    if missing:
        raise InputError(f"missing vehicle parameter(s): {', '.join(missing)}", where=where)
    _apply_axle_keys(canon, where)
    try:
        return FullCar(**canon)
    except InputError as exc:
        raise InputError(exc.detail, where=f"{where}: {exc.where}") from None


def field_reference() -> str:
    """The vehicle field reference (Markdown) from the glossary: every field and input key, its unit,
    meaning, accepted forms, default and a typical range for a passenger car. ``docs/vehicle.md``
    is this text."""
    defaults = {f.name: f.default for f in fields(FullCar)}
    rows = ["| name | symbol | unit | meaning | accepted forms | default | typical (passenger car) |",
            "|---|---|---|---|---|---|---|"]

    def form(name: str) -> str:
        if name == "damper_curve_z":
            return "table; `{ front = table, rear = table }`; four tables"
        if name == "tire_lift_off":
            return "true / false"
        if name in PER_CORNER:
            return "number; `{ front, rear }`; `[FL, FR, RL, RR]`"
        if name in PER_AXLE:
            return "number; `{ front, rear }`"
        return "text" if name == "description" else "number"

    for name, e in {**GLOSSARY, **VEHICLE_INPUTS}.items():
        d = defaults.get(name, dataclasses.MISSING)
        if name == "tire_stiffness_y":
            dtext = "tire_stiffness_z"
        elif name in NONLINEAR_FIELDS:
            dtext = "false" if name == "tire_lift_off" else "none (linear car)"
        elif name in defaults:
            dtext = "required" if d is dataclasses.MISSING else f"{d:g}"
        else:
            dtext = "-"
        desc = e.description.replace("|", "\\|")
        rows.append(f"| `{name}` | {e.symbol or '-'} | {e.unit} | {desc} | {form(name)} | {dtext} | {TYPICAL.get(name) or '-'} |")
    return "\n".join(rows) + "\n"


PRESETS_DIR = Path(__file__).parent / "data"


def preset_names() -> list[str]:
    """Names of the bundled vehicle presets."""
    return sorted(p.stem for p in PRESETS_DIR.glob("*.toml"))


def load_toml(path: str | Path) -> FullCar:
    """Read a vehicle TOML file (a table of fields, full names or paper symbols, as :func:`from_mapping` reads).

    Raises
    ------
    InputError
        Missing file, TOML syntax error (:func:`chassiskit.files.read_toml`), unknown/missing/invalid
        field; the message names the file.
    """
    p = Path(path)
    data = read_toml(p)
    data.pop("source", None)
    return from_mapping(data, where=str(p))


def preset(name: str) -> FullCar:
    """A bundled vehicle by name (``wu2014`` = paper A Table 1)."""
    names = preset_names()
    if name not in names:
        hint = closest_hint(name, names, otherwise=f"; available: {', '.join(names)}")
        raise InputError(f"unknown vehicle preset '{name}'{hint}", where="--vehicle")
    return load_toml(PRESETS_DIR / f"{name}.toml")


def _toml_inline(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_inline(x)}" for k, x in v.items()) + " }"
    if isinstance(v, list):
        return "[" + ", ".join(_toml_inline(x) for x in v) + "]"
    return repr(v)


def _toml_value(name: str, v: Any) -> str:
    if isinstance(v, bool) or name == "damper_curve_z":
        return _toml_inline(v)
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {x!r}" for k, x in v.items()) + " }"
    if isinstance(v, list):
        if v[0] == v[1] and v[2] == v[3]:  # per axle: the form an engineer writes
            return f"{{ front = {v[0]!r}, rear = {v[2]!r} }}"
        return "[" + ", ".join(repr(x) for x in v) + "]"
    return repr(v)


def to_toml(car: FullCar) -> str:
    """TOML text of ``car`` (full names, SI units in comments) that :func:`load_toml` reads back."""
    lines = []
    for name, value in car.to_dict().items():
        sym, unit, desc = GLOSSARY[name]
        lines.append(f"{name} = {_toml_value(name, value)}  # {sym} [{unit}] {desc}")
    return "\n".join(lines) + "\n"
