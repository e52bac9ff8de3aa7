"""The sweep spec: the TOML file, its validation, and the resolved cases with their stable ids.

A resolved case (:class:`CaseSpec`) runs as the typed case model
:class:`chassiskit.study.case.Case`: the spec's scalar keys (:class:`BaseCase`, the TOML file's
types and ranges) take their defaults from that model and from its road
(:class:`chassiskit.ride.road.RoadSpec`), and :data:`CASE_KEYS` maps each key to the model's field
in one table, which :meth:`CaseSpec.to_case` and the case id (:func:`identity`) both read.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Iterable, Mapping, Optional

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError

from ... import errors
from ...errors import InputError
from ...files import loads_toml
from .folder import check_case_count, seed_range
from ...ride import road as _road
from ...conventions import PER_AXLE, PER_CORNER
from ...vehicle import ALIASES, GLOSSARY
from ..case import Case
from .cases import CASE_KEYS, ROAD_KEYS, CaseSpec  # noqa: F401  (CaseSpec re-exported: the spec's resolved cases)

_ID_VERSION = "chassiskit-case-v1"  # part of every case id: bump when the meaning of a case changes
_TABLES = ("controller_options", "vehicle_overrides")

#: The case keys of the first ids: always hashed. A key added since enters an id only off its default.
_ID_V1_KEYS = ("controller", "force_limit_n", "latency_s", "control_period_s")
#: A key of the first ids that no spec takes any more, hashed with the only value it can have now: the ids stay.
_ID_V1_RETIRED = {"ecu_slowdown": None}
#: Keys a spec once took, and what to give instead.
RETIRED_KEYS = {"ecu_slowdown": "give ecu_cycle_s instead, the ECU's compute time per control cycle [s] (the control "
                                "period follows it, rounded up to whole time steps)"}
_CASE = Case.defaults()
_ROAD = _road.RoadSpec()

# --------------------------------------------------------------------------- the spec

def _road_class(value: str) -> str:
    c = value.strip().upper()
    if len(c) != 1 or c not in _road.CLASSES:
        raise ValueError(f"must be one of {', '.join(_road.CLASSES)}, got {value!r}")
    return c


def _sensor_set(value: str) -> str:
    from ...ride.sensors import SENSOR_SETS

    if value not in SENSOR_SETS:
        raise ValueError(f"must be one of {', '.join(SENSOR_SETS)}")
    return value


def _actuator_set(value: str) -> str:
    from ...ride.control.options import ACTUATOR_SETS

    if value not in ACTUATOR_SETS:
        raise ValueError(f"must be one of {', '.join(ACTUATOR_SETS)}")
    return value


_Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
_NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
_RoadClass = Annotated[str, AfterValidator(_road_class)]


class BaseCase(BaseModel):
    """The scalar keys of a sweep spec: the ``ride simulate`` flags, same names and units, the case model's defaults.

    ``vehicle`` (a preset name) or ``vehicle_file`` (a vehicle TOML path, relative to the spec
    file); with neither, ``wu2014``. ``force_limit_n`` may be ``inf`` (no limit).
    """

    model_config = ConfigDict(strict=True, extra="forbid")

    vehicle: Optional[str] = None
    vehicle_file: Optional[str] = None
    controller: str = _CASE["controller"]
    road_class: _RoadClass = _ROAD.road_class
    lateral_class: _RoadClass = _ROAD.lateral_class
    speed_kmh: _Positive = _ROAD.speed_kmh  # [km/h]
    duration_s: _Positive = _ROAD.duration_s  # [s]
    dt_s: _Positive = _ROAD.dt_s  # [s]
    seed: Annotated[int, Field(ge=0, lt=2**63)] = _ROAD.seed
    force_limit_n: Annotated[float, Field(ge=0)] = _CASE["force_limit"]  # [N]
    latency_s: _NonNegative = _CASE["latency_s"]  # [s]
    control_period_s: Optional[_Positive] = _CASE["control_period_s"]  # [s]
    ecu_cycle_s: Optional[_Positive] = _CASE["ecu_cycle_s"]  # [s]
    actuators: Annotated[str, AfterValidator(_actuator_set)] = _CASE["actuators"]  # all | vertical
    sensors: Optional[Annotated[str, AfterValidator(_sensor_set)]] = _CASE["sensors"]  # full | velocities | ecu
    sensor_noise: bool = _CASE["sensor_noise"]  # white noise on the ecu sensors
    #: the law option ``comfort_weight`` (lqr, lqg, hinf with the car's tuning), a key of its own
    comfort_weight: Optional[Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]] = None


SCALAR_KEYS = tuple(BaseCase.model_fields)
SPEC_KEYS = SCALAR_KEYS + _TABLES + ("grid", "mode")
MODES = ("product", "zip")


def closest_hint(name: str, pool: Iterable[str]) -> str:
    """``"; did you mean 'X'?"`` for the closest name in ``pool`` (a name it starts first), or ``""``."""
    return errors.closest_hint(name, pool, cutoff=0.5, prefix=True)


def _check_scalar(key: str, value: Any, where: str) -> Any:
    """One scalar key's value, validated (and normalised: ints to floats, classes upper-case)."""
    if isinstance(value, (dict, list)):
        raise InputError(f"must be a single value, got a {'table' if isinstance(value, dict) else 'list'}", where=where)
    try:
        return getattr(BaseCase.model_validate({key: value}), key)
    except ValidationError as exc:
        err = exc.errors()[0]
        msg = err["msg"].removeprefix("Value error, ")
        raise InputError(f"{msg}, got {value!r}", where=where) from None


def _canonical_vehicle_key(name: str, where: str) -> str:
    """The full name of a vehicle override: a field (or its paper symbol), or ``FIELD.front`` /
    ``FIELD.rear`` for one axle of a per-corner or per-axle field."""
    base, dot, axle = name.rpartition(".")
    if not dot or axle not in ("front", "rear"):
        base, axle = name, None
    full = base if base in GLOSSARY else ALIASES.get(base)
    if full is None:
        raise InputError(f"unknown vehicle parameter '{base}'{closest_hint(base, list(GLOSSARY) + list(ALIASES))}", where=where)
    if axle is None:
        return full
    if full not in PER_CORNER + PER_AXLE:
        raise InputError(f"'{full}' has one value for the car; '.{axle}' applies to {', '.join(PER_CORNER + PER_AXLE)}",
                         where=where)
    return f"{full}.{axle}"


def _table_entries(table: str, value: dict):
    """``(NAME, v)`` of a table; in ``vehicle_overrides`` a TOML dotted key ``FIELD.front = ...``
    (a table ``{ front = ..., rear = ... }``) gives one entry per axle, ``FIELD.front`` and ``FIELD.rear``."""
    for name, v in value.items():
        if table == "vehicle_overrides" and isinstance(v, dict) and v and set(v) <= {"front", "rear"}:
            for axle, x in v.items():
                yield f"{name}.{axle}", x
        else:
            yield name, v


def _check_override(name: str, value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"must be a number, got {value!r}", where=where)
    if isinstance(value, int) and abs(value) > 1e308:
        raise InputError("must be finite, got an integer beyond 1e308", where=where)
    return float(value)


def _check_key(key: str, value: Any, where: str) -> Any:
    """A value under a (possibly dotted) spec name."""
    head, dot, tail = key.partition(".")
    if dot:
        if head == "vehicle_overrides":
            _canonical_vehicle_key(tail, where)
            return _check_override(tail, value, where)
        if isinstance(value, int) and not isinstance(value, bool) and not -2**63 <= value < 2**63:
            raise InputError("an integer beyond 64 bits", where=where)  # no Parquet column holds it
        return value  # controller_options: the law's builder checks them
    return _check_scalar(key, value, where)


def _flat_key(key: str, where: str) -> str:
    """A spec name as written: a scalar key, or ``vehicle_overrides.NAME`` / ``controller_options.NAME``."""
    head, dot, tail = key.partition(".")
    if not dot:
        if key in RETIRED_KEYS:
            raise InputError(f"'{key}' is no longer a spec key: {RETIRED_KEYS[key]}", where=where)
        if key not in SCALAR_KEYS:
            hint = closest_hint(key, SCALAR_KEYS + _TABLES)
            if key in _TABLES:
                raise InputError(f"'{key}' is a table: vary one entry as '{key}.NAME'", where=where)
            raise InputError(f"unknown key '{key}'{hint}", where=where)
        return key
    if head not in _TABLES:
        raise InputError(f"unknown table '{head}' in '{key}'{closest_hint(head, _TABLES)}", where=where)
    axle_key = head == "vehicle_overrides" and tail.count(".") == 1 and tail.rpartition(".")[2] in ("front", "rear")
    if not tail or ("." in tail and not axle_key):
        raise InputError(f"'{key}' must be '{head}.NAME' (one level; '{head}.NAME.front' / '.rear' for one axle)"
                         if head == "vehicle_overrides" else f"'{key}' must be '{head}.NAME' (one level)", where=where)
    return key


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the base case and the grid, by spec name (tables flattened to ``table.NAME``).

    Attributes
    ----------
    base : dict
        Every scalar key (defaults filled in) and every ``vehicle_overrides.NAME`` /
        ``controller_options.NAME`` entry of the base case.
    grid : dict
        Spec name -> tuple of validated values, in the spec's order.
    mode : {"product", "zip"}
        Full product of the grid axes (last axis fastest) or element-wise pairing.
    source : str
        Where the spec came from (for messages).
    root : Path
        Folder that relative ``vehicle_file`` paths are read from.
    text : str, optional
        The spec's TOML text (copied next to the results).
    """

    base: dict
    grid: dict
    mode: str = "product"
    source: str = "<spec>"
    root: Path = Path(".")
    text: Optional[str] = None

    @property
    def n_combinations(self) -> int:
        if not self.grid:
            return 1
        lengths = [len(v) for v in self.grid.values()]
        return math.prod(lengths) if self.mode == "product" else lengths[0]

    def cases(self) -> list["CaseSpec"]:
        """Every case of the sweep, resolved, in spec order; cases resolving to the same id appear once."""
        return expand(self)


def parse_spec(data: Mapping[str, Any], source: str = "<spec>", root: str | os.PathLike = ".", text: str | None = None) -> SweepSpec:
    """Validate a sweep spec given as a mapping (a parsed TOML document).

    Raises
    ------
    InputError
        Unknown keys (with the closest name), wrong types or values, empty or non-list grid
        entries, zip length mismatch, a key given twice, unknown controller, vehicle preset or
        vehicle parameter, an unreadable vehicle file. The message names the key.
    """
    where = source
    data = dict(data)
    for key in data:
        if key in RETIRED_KEYS:
            raise InputError(f"'{key}' is no longer a spec key: {RETIRED_KEYS[key]}", where=where)
        if key not in SPEC_KEYS:
            raise InputError(f"unknown key '{key}'{closest_hint(key, SPEC_KEYS)}", where=where)
    grid_in = data.pop("grid", {})
    if not isinstance(grid_in, dict):
        raise InputError("must be a table ([grid])", where=f"{where}: grid")
    grid_in = dict(grid_in)
    modes = [m for m in (data.pop("mode", None), grid_in.pop("mode", None)) if m is not None]
    if len(modes) == 2:
        raise InputError("'mode' given twice (top level and [grid]); give it once", where=f"{where}: mode")
    mode = modes[0] if modes else "product"
    if mode not in MODES:
        raise InputError(f"must be 'product' or 'zip', got {mode!r}", where=f"{where}: mode")

    base: dict[str, Any] = {}
    for key, value in data.items():
        if key in _TABLES:
            if not isinstance(value, dict):
                raise InputError(f"must be a table ([{key}])", where=f"{where}: {key}")
            for name, v in _table_entries(key, value):
                base[f"{key}.{name}"] = _check_key(f"{key}.{name}", v, f"{where}: [{key}] {name}")
        else:
            base[key] = _check_scalar(key, value, f"{where}: {key}")

    grid: dict[str, tuple] = {}
    for key, value in _flatten_grid(grid_in, where):
        name = _flat_key(key, f"{where}: [grid] {key}")
        if name in grid:
            raise InputError(f"'{name}' appears twice in [grid]", where=f"{where}: [grid] {key}")
        values = _grid_values(name, value, f"{where}: [grid] {key}")
        grid[name] = tuple(_check_key(name, v, f"{where}: [grid] {key}[{i}]") for i, v in enumerate(values))
    if mode == "zip" and grid:
        lengths = {k: len(v) for k, v in grid.items()}
        if len(set(lengths.values())) > 1:
            detail = ", ".join(f"{k} has {n}" for k, n in lengths.items())
            raise InputError(f"mode = \"zip\" pairs the lists element by element, so they must be equally long: {detail}",
                             where=f"{where}: [grid]")
    _check_duplicate_overrides(list(base) + list(grid), where)
    spec = SweepSpec(base={**{k: v for k, v in BaseCase().model_dump().items()}, **base}, grid=grid, mode=mode,
                     source=source, root=Path(root), text=text)
    check_case_count(spec.n_combinations, where)  # before anything is expanded or checked per value
    _check_names(spec)
    return spec


def _flatten_grid(grid: dict, where: str):
    """``[grid]`` entries as (spec name, value); TOML dotted keys (``vehicle_overrides.kz = [...]``) arrive as tables."""
    for key, value in grid.items():
        if key in _TABLES and isinstance(value, dict):
            for name, v in _table_entries(key, value):
                yield f"{key}.{name}", v
        else:
            yield key, value


def _grid_values(name: str, value: Any, where: str) -> list:
    if name == "seed" and isinstance(value, dict):  # Monte Carlo: a range of seeds
        unknown = set(value) - {"start", "stop", "step"}
        if unknown or "stop" not in value:
            raise InputError("a seed range is { start = A, stop = B, step = C } (stop excluded; start 0, step 1 by default)",
                             where=where)
        parts = [value.get("start", 0), value["stop"], value.get("step", 1)]
        if any(isinstance(p, bool) or not isinstance(p, int) for p in parts) or parts[2] <= 0:
            raise InputError(f"start, stop and step must be integers with step > 0, got {value}", where=where)
        value = list(seed_range(*parts, where))
    if not isinstance(value, list):
        raise InputError(f"a [grid] entry must be a list of values, got {value!r}", where=where)
    if not value:
        raise InputError("the list is empty", where=where)
    return value


def _check_duplicate_overrides(names: Iterable[str], where: str) -> None:
    seen: dict[str, str] = {}
    for name in names:
        head, _, tail = name.partition(".")
        if head != "vehicle_overrides":
            continue
        full = _canonical_vehicle_key(tail, f"{where}: {name}")
        if full in seen and seen[full] != name:
            raise InputError(f"vehicle parameter '{full}' given twice (as '{seen[full]}' and '{name}')", where=f"{where}: {name}")
        seen[full] = name


def _check_names(spec: SweepSpec) -> None:
    """Controllers, presets and vehicle files, checked once per distinct value before anything runs."""
    from ..case import controller_names

    where = spec.source
    names = controller_names()
    for c in {spec.base["controller"], *spec.grid.get("controller", ())}:
        if c not in names:
            raise InputError(f"unknown controller '{c}'{closest_hint(c, names) or '; available: ' + ', '.join(names)}",
                             where=f"{where}: controller")
    vehicles = spec.grid.get("vehicle", (spec.base["vehicle"],))
    files = spec.grid.get("vehicle_file", (spec.base["vehicle_file"],))
    if any(v is not None for v in vehicles) and any(f is not None for f in files):
        raise InputError("give vehicle or vehicle_file, not both", where=f"{where}: vehicle_file")
    for v in vehicles:
        _base_vehicle(v, None, spec.root, where)
    for f in files:
        _base_vehicle(None, f, spec.root, where)


def load_spec(path: str | os.PathLike) -> SweepSpec:
    """Read and validate a sweep spec file (TOML).

    Raises
    ------
    InputError
        Missing file, TOML syntax error (the message names the file and line), or any
        error of :func:`parse_spec`.
    """
    from ...csvread import read_text

    p = Path(path)
    text = read_text(p)  # the one text reader: no such file, not a regular file (a FIFO), not UTF-8, a BOM dropped
    data = loads_toml(text, str(p))  # the one TOML parser: its errors name the file and line
    return parse_spec(data, source=str(p), root=p.parent, text=text)


# --------------------------------------------------------------------------- cases

_VEHICLE_CACHE: dict[tuple, dict] = {}


def _base_vehicle(vehicle: str | None, vehicle_file: str | None, root: Path, where: str) -> dict:
    """The parameters (full names, floats) of a preset or a vehicle file; a file parsed once per
    process and content (an edited file is read again: the cache is keyed by its bytes' digest)."""
    from ...vehicle import load_toml, preset

    if vehicle_file is not None:
        path = Path(vehicle_file)
        path = path if path.is_absolute() else root / path
        try:
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
        except OSError:
            digest = None  # load_toml names the problem
        key = ("file", str(path.resolve()), digest)
        if digest is None or key not in _VEHICLE_CACHE:
            try:
                _VEHICLE_CACHE[key] = load_toml(path).to_dict()
            except InputError as exc:
                raise InputError(exc.detail, where=f"{where}: vehicle_file {exc.where}") from None
    else:
        key = ("preset", vehicle or "wu2014")
        if key not in _VEHICLE_CACHE:
            try:
                _VEHICLE_CACHE[key] = preset(key[1]).to_dict()
            except InputError as exc:
                raise InputError(exc.detail, where=f"{where}: vehicle") from None
    return dict(_VEHICLE_CACHE[key])


def _normalise(value: Any) -> Any:
    """A JSON-able form for hashing, in which 2 and 2.0 are the same value."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, dict):
        return {str(k): _normalise(v) for k, v in sorted(value.items())}
    if isinstance(value, (list, tuple)):
        return [_normalise(v) for v in value]
    return str(value)


def _digest(obj: Any) -> str:
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def identity(vehicle: Mapping[str, float], options: Mapping[str, Any], road: Mapping[str, Any],
             params: Mapping[str, Any]) -> dict:
    """What determines a case's result, as hashed into its id: the vehicle's resolved parameters,
    the controller's options, the road (:data:`ROAD_KEYS`) and the case keys (:data:`CASE_KEYS`)."""
    return {"v": _ID_VERSION, "vehicle": dict(vehicle), "controller_options": _normalise(dict(options)),
            "road": _normalise(dict(road)), **_ID_V1_RETIRED,
            **{key: form(params[key]) for key, (fld, form) in CASE_KEYS.items()
               if key in _ID_V1_KEYS or params[key] != _CASE[fld]}}  # a later key: only when not its default


def resolve(params: Mapping[str, Any], root: str | os.PathLike = ".", where: str = "case") -> CaseSpec:
    """The :class:`CaseSpec` of one combination of spec values (all scalar keys present)."""
    p = dict(params)
    vehicle = _base_vehicle(p["vehicle"], p["vehicle_file"], Path(root), where)
    if p["vehicle"] is None and p["vehicle_file"] is None:
        p["vehicle"] = "wu2014"
    options: dict[str, Any] = {}
    for name, value in p.items():
        head, _, tail = name.partition(".")
        if head == "vehicle_overrides":
            vehicle[_canonical_vehicle_key(tail, where)] = float(value)
        elif head == "controller_options":
            options[tail] = value
    if p.get("comfort_weight") is not None:  # the law option; the same case (and id) as controller_options.comfort_weight
        if "comfort_weight" in options:
            raise InputError("given twice: as comfort_weight and as controller_options.comfort_weight", where=where)
        options["comfort_weight"] = p["comfort_weight"]
    road = {k: p[k] for k in ROAD_KEYS}
    ident = identity(vehicle, options, road, p)
    group = {**ident, "road": {k: v for k, v in ident["road"].items() if k != "seed"}}
    return CaseSpec(_digest(ident), _digest(group), p, vehicle, options, road)


def check_cases(cases: Iterable[CaseSpec], source: str) -> None:
    """Refuse a sweep none of whose cases the model accepts, before any work.

    Each group's :class:`~chassiskit.study.case.Case` is made once (the cases of a group differ in the
    seed only). When some are refused and others not, the refused ones become error rows as the run
    reaches them (a grid may reach past the model's range on purpose); when every one is refused
    (``ecu_cycle_s`` with ``control_period_s`` in the base case, an implausible base override), the
    spec itself is wrong, and this says so once instead of a results table of errors.

    Raises
    ------
    InputError
        Every group refused: ``where`` names the spec, the first case and its field.
    """
    seen, first = set(), None
    for cs in cases:
        if cs.group in seen:
            continue
        seen.add(cs.group)
        try:
            cs.to_case()
            return
        except InputError as exc:
            first = first or (cs, exc)
    if first is not None:
        cs, exc = first
        raise InputError(f"{exc.detail} (every case of the spec is refused)", where=f"{source}: case {cs.case_id} ({exc.where})")


def expand(spec: SweepSpec) -> list[CaseSpec]:
    """Every case of ``spec`` in order (product: last grid axis fastest), duplicates by id dropped."""
    names = list(spec.grid)
    if not names:
        combos: Iterable[tuple] = [()]
    elif spec.mode == "zip":
        combos = zip(*spec.grid.values())
    else:
        combos = itertools.product(*spec.grid.values())
    out, seen = [], set()
    for values in combos:
        params = {**spec.base, **dict(zip(names, values))}
        cs = resolve(params, spec.root, spec.source)
        if cs.case_id not in seen:
            seen.add(cs.case_id)
            out.append(cs)
    return out
