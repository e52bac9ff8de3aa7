"""Vehicle parameters: the full-car dataclass, the glossary of its names and units, presets, TOML I/O."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

from .conventions import VEHICLE_PARAMETERS
from .errors import InputError, closest_hint
from .files import read_toml

#: Glossary of the vehicle parameters: field -> (paper symbol, unit, description); the entries
#: of :data:`chassiskit.conventions.VEHICLE_PARAMETERS`, where they are defined.
GLOSSARY: dict[str, tuple[str, str, str]] = VEHICLE_PARAMETERS

#: Aliases accepted in files and overrides: paper symbols, with and without the underscore.
ALIASES: dict[str, str] = {}
for _name, (_sym, _u, _d) in GLOSSARY.items():
    ALIASES[_sym] = _name
    ALIASES[_sym.replace("_", "")] = _name

#: Fields that may be zero (geometry offsets); every other field must be strictly positive.
_MAY_BE_ZERO = {"seat_lateral_offset", "seat_longitudinal_offset"}
_MAY_BE_ANY_SIGN = {"lateral_attachment_height"}

#: Largest magnitude of a parameter, by unit: beyond any road vehicle by a wide margin (a 450 t mining
#: truck, a rail wagon's suspension, a 20 m articulated bus all stay far inside). A value past it is a
#: unit or typing mistake: a 1e300 kg body would simulate without complaint, its slow modes no
#: step check could catch. Small values are left to the step check of a simulation
#: (:mod:`chassiskit.ride.step_check`), which names the fastest mode they make.
PLAUSIBLE_MAX: dict[str, float] = {"kg": 1e6, "kg m^2": 1e8, "N/m": 1e10, "N s/m": 1e9, "m": 100.0}


@dataclass(frozen=True)
class FullCar:
    """Parameters of the 14-DOF full vehicle [SI units]; names and units in :data:`GLOSSARY`.

    Per-corner quantities (unsprung mass, suspension and tyre stiffness and damping) are the
    same at every corner, as in paper A. All values are validated on construction: masses,
    inertias, stiffnesses, dampings and axle/track distances positive and finite; seat
    offsets non-negative; attachment height finite.
    """

    sprung_mass: float
    roll_inertia: float
    pitch_inertia: float
    yaw_inertia: float
    unsprung_mass: float
    susp_stiffness_z: float
    susp_damping_z: float
    susp_stiffness_y: float
    susp_damping_y: float
    tire_stiffness_z: float
    tire_stiffness_y: float
    seat_mass: float
    seat_stiffness: float
    seat_damping: float
    cg_to_front_axle: float
    cg_to_rear_axle: float
    cg_to_left_track: float
    cg_to_right_track: float
    seat_lateral_offset: float = 0.0
    seat_longitudinal_offset: float = 0.0
    lateral_attachment_height: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise InputError(f"must be a number, got {v!r}", where=f"field '{f.name}'")
            try:
                v = float(v)
            except OverflowError:  # an integer of hundreds of digits
                raise InputError(f"must be finite, got an integer beyond 1e308", where=f"field '{f.name}'") from None
            object.__setattr__(self, f.name, v)
            if not math.isfinite(v):
                raise InputError(f"must be finite, got {v}", where=f"field '{f.name}'")
            unit = GLOSSARY[f.name][1]
            if abs(v) > PLAUSIBLE_MAX[unit]:
                raise InputError(f"{v:g} {unit} is beyond any physical range for a road vehicle (at most "
                                 f"{PLAUSIBLE_MAX[unit]:g} {unit}); check the unit", where=f"field '{f.name}'")
            if f.name in _MAY_BE_ANY_SIGN:
                continue
            if f.name in _MAY_BE_ZERO:
                if v < 0:
                    raise InputError(f"must be >= 0 [{GLOSSARY[f.name][1]}], got {v}", where=f"field '{f.name}'")
            elif v <= 0:
                raise InputError(f"must be > 0 [{GLOSSARY[f.name][1]}], got {v}", where=f"field '{f.name}'")

    @property
    def wheelbase(self) -> float:
        """Wheelbase l_f + l_r [m]."""
        return self.cg_to_front_axle + self.cg_to_rear_axle

    @property
    def track(self) -> float:
        """Track width l_1 + l_2 [m]."""
        return self.cg_to_left_track + self.cg_to_right_track

    def to_dict(self) -> dict[str, float]:
        """All fields as a plain dict (full names)."""
        return dataclasses.asdict(self)

    def replace(self, **changes: Any) -> "FullCar":
        """A copy with some fields changed; accepts full names or paper symbols (``kz``, ``k_z``)."""
        return from_mapping({**self.to_dict(), **_canonical_keys(changes, where="override")})


def _canonical_keys(data: Mapping[str, Any], where: str) -> dict[str, Any]:
    names = [f.name for f in fields(FullCar)]
    out: dict[str, Any] = {}
    for key, value in data.items():
        name = key if key in GLOSSARY else ALIASES.get(key)
        if name is None:
            hint = closest_hint(key, {**{n: n for n in names}, **ALIASES}, cutoff=0.5)
            raise InputError(f"unknown vehicle parameter '{key}'{hint}", where=where)
        if name in out:
            raise InputError(f"parameter '{name}' given twice (as '{key}')", where=where)
        out[name] = value
    return out


def from_mapping(data: Mapping[str, Any], where: str = "vehicle") -> FullCar:
    """Build a validated :class:`FullCar` from a mapping of full names or paper symbols.

    ``tire_stiffness_y`` defaults to ``tire_stiffness_z`` (paper A Eq. 51-52 assumption).

    Raises
    ------
    InputError
        Unknown, missing or invalid field (the message names it and suggests the closest name).
    """
    canon = _canonical_keys(data, where=where)
    if "tire_stiffness_y" not in canon and "tire_stiffness_z" in canon:
        canon["tire_stiffness_y"] = canon["tire_stiffness_z"]
    required = [f.name for f in fields(FullCar) if f.default is dataclasses.MISSING]
    missing = [n for n in required if n not in canon]
    if missing:
        raise InputError(f"missing vehicle parameter(s): {', '.join(missing)}", where=where)
    for name, value in canon.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"must be a number, got {value!r}", where=f"{where}: field '{name}'")
    try:
        return FullCar(**canon)
    except InputError as exc:
        raise InputError(exc.detail, where=f"{where}: {exc.where}") from None


PRESETS_DIR = Path(__file__).parent / "data"


def preset_names() -> list[str]:
    """Names of the bundled vehicle presets."""
    return sorted(p.stem for p in PRESETS_DIR.glob("*.toml"))


def load_toml(path: str | Path) -> FullCar:
    """Read a vehicle TOML file (flat table of fields; full names or paper symbols).

    Raises
    ------
    InputError
        Missing file, TOML syntax error (:func:`chassiskit.files.read_toml`), unknown/missing/invalid
        field; the message names the file.
    """
    p = Path(path)
    data = read_toml(p)
    data.pop("description", None)
    data.pop("source", None)
    return from_mapping(data, where=str(p))


def preset(name: str) -> FullCar:
    """A bundled vehicle by name (``wu2014`` = paper A Table 1)."""
    names = preset_names()
    if name not in names:
        hint = closest_hint(name, names, otherwise=f"; available: {', '.join(names)}")
        raise InputError(f"unknown vehicle preset '{name}'{hint}", where="--vehicle")
    return load_toml(PRESETS_DIR / f"{name}.toml")


def to_toml(car: FullCar) -> str:
    """TOML text of ``car`` (full names, SI units in comments) that :func:`load_toml` reads back."""
    lines = []
    for name, value in car.to_dict().items():
        sym, unit, desc = GLOSSARY[name]
        lines.append(f"{name} = {value!r}  # {sym} [{unit}] {desc}")
    return "\n".join(lines) + "\n"
