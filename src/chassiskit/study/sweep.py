"""Parameter sweeps and Monte Carlo studies: the spec, its cases, Dask execution, crash-safe Parquet results.

A sweep spec (TOML) holds a base case under the CLI's flag names and a ``[grid]`` of lists
under the same names, combined as a full product or paired (``mode = "zip"``). Each
resolved case gets a stable id (a hash of everything that determines its result), so
results can be resumed, merged and de-duplicated by id.

Cases that differ only in their road seed share a batch: the first runs through
:func:`chassiskit.study.case.run_case` (the single-run path, which also measures the law's
cycle time), the rest through the batched kernel :func:`chassiskit.ride.batch.simulate_batch`
with the very law that run built; the first case is in the batch too, and the batch is
used only if it reproduces the single run (else its cases run one by one).

Execution is on Dask's distributed scheduler: a ``LocalCluster`` on loopback by default, or
an existing scheduler. Rows are appended as Parquet parts as tasks finish (each part
written whole, then renamed into place) and consolidated into ``results.parquet`` at the
end, so a crash or kill loses nothing already written, and ``resume`` re-runs only the
cases without an ``ok`` row.
"""

from __future__ import annotations

import contextlib
import difflib
import hashlib
import itertools
import json
import math
import os
import re
import sys
import tempfile
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Callable, Iterable, Mapping, Optional, Sequence

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError

from ..errors import InputError
from .sweep_folder import (check_case_count, check_no_links, check_same_study, open_lock, read_table, seed_range,
                           stale_temporaries, write_spec_copy)
from ..ride import road as _road
from ..vehicle import ALIASES, GLOSSARY

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

RESULTS_FILE = "results.parquet"
PARTS_DIR = "parts"
SPEC_COPY = "spec.toml"
_ID_VERSION = "chassiskit-case-v1"  # part of every case id: bump when the meaning of a case changes
_TABLES = ("controller_options", "vehicle_overrides")


# --------------------------------------------------------------------------- the spec

def _road_class(value: str) -> str:
    c = value.strip().upper()
    if len(c) != 1 or c not in _road.CLASSES:
        raise ValueError(f"must be one of {', '.join(_road.CLASSES)}, got {value!r}")
    return c


_Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
_NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
_RoadClass = Annotated[str, AfterValidator(_road_class)]


class BaseCase(BaseModel):
    """The scalar keys of a sweep spec: the ``ride simulate`` flags, same names, same units and defaults.

    ``vehicle`` (a preset name) or ``vehicle_file`` (a vehicle TOML path, relative to the spec
    file); with neither, ``wu2014``. ``force_limit_n`` may be ``inf`` (no limit).
    """

    model_config = ConfigDict(strict=True, extra="forbid")

    vehicle: Optional[str] = None
    vehicle_file: Optional[str] = None
    controller: str = "passive"
    road_class: _RoadClass = "D"
    lateral_class: _RoadClass = "A"
    speed_kmh: _Positive = 60.0  # [km/h]
    duration_s: _Positive = 20.0  # [s]
    dt_s: _Positive = 0.001  # [s]
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 1
    force_limit_n: Annotated[float, Field(ge=0)] = 2000.0  # [N]
    latency_s: _NonNegative = 0.0  # [s]
    control_period_s: Optional[_Positive] = None  # [s]
    ecu_slowdown: Optional[_Positive] = None  # [-]


SCALAR_KEYS = tuple(BaseCase.model_fields)
SPEC_KEYS = SCALAR_KEYS + _TABLES + ("grid", "mode")
MODES = ("product", "zip")


def closest_hint(name: str, pool: Iterable[str]) -> str:
    """``"; did you mean 'X'?"`` for the closest name in ``pool`` (a name it starts first), or ``""``."""
    pool = list(pool)
    close = [p for p in pool if p.startswith(name)] or difflib.get_close_matches(name, pool, n=1, cutoff=0.5)
    return f"; did you mean '{close[0]}'?" if close else ""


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
    full = name if name in GLOSSARY else ALIASES.get(name)
    if full is None:
        raise InputError(f"unknown vehicle parameter '{name}'{closest_hint(name, list(GLOSSARY) + list(ALIASES))}", where=where)
    return full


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
        if key not in SCALAR_KEYS:
            hint = closest_hint(key, SCALAR_KEYS + _TABLES)
            if key in _TABLES:
                raise InputError(f"'{key}' is a table: vary one entry as '{key}.NAME'", where=where)
            raise InputError(f"unknown key '{key}'{hint}", where=where)
        return key
    if head not in _TABLES:
        raise InputError(f"unknown table '{head}' in '{key}'{closest_hint(head, _TABLES)}", where=where)
    if not tail or "." in tail:
        raise InputError(f"'{key}' must be '{head}.NAME' (one level)", where=where)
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
            for name, v in value.items():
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
            for name, v in value.items():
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
    from .case import controller_names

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
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise InputError("no such file", where=str(p)) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", where=str(p)) from None
    try:
        text = raw.decode("utf-8")
        data = tomllib.loads(text)
    except UnicodeDecodeError:
        raise InputError("not UTF-8 text", where=str(p)) from None
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
        if m:
            raise InputError(f"not valid TOML: {msg[: m.start()].strip()} (column {m.group(2)})",
                             where=f"{p}, line {m.group(1)}") from None
        if "end of document" in msg:
            raise InputError(f"not valid TOML: {msg}", where=f"{p}, line {text.count(chr(10)) + 1}") from None
        raise InputError(f"not valid TOML: {msg}", where=str(p)) from None
    except ValueError as exc:  # tomllib on an integer of over 4300 digits
        raise InputError(f"not valid TOML: {exc}", where=str(p)) from None
    return parse_spec(data, source=str(p), root=p.parent, text=text)


# --------------------------------------------------------------------------- cases

_VEHICLE_CACHE: dict[tuple, dict] = {}


def _base_vehicle(vehicle: str | None, vehicle_file: str | None, root: Path, where: str) -> dict:
    """The parameters (full names, floats) of a preset or a vehicle file; read once per process."""
    from ..vehicle import load_toml, preset

    if vehicle_file is not None:
        path = Path(vehicle_file)
        path = path if path.is_absolute() else root / path
        key = ("file", str(path.resolve()))
        if key not in _VEHICLE_CACHE:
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


@dataclass(frozen=True)
class CaseSpec:
    """One resolved case of a sweep: its id, its parameters as the spec names them, and what it runs.

    Attributes
    ----------
    case_id : str
        16 hex digits of a SHA-256 over everything that determines the result: the vehicle's
        resolved parameters (after overrides), controller and options, road, limits, timing.
        The same case has the same id in any spec.
    group : str
        The same hash without the road seed: cases of one group can share a batch.
    params : dict
        Spec name -> value, one entry per result column.
    """

    case_id: str
    group: str
    params: dict
    vehicle: dict
    controller: str
    controller_options: dict
    road: dict
    force_limit: float
    latency_s: float
    control_period_s: Optional[float] = None
    ecu_slowdown: Optional[float] = None
    kernel: str = "numba"

    def to_case(self, wheel_input: _road.WheelInput | None = None):
        """The :class:`~chassiskit.study.case.Case` this runs (``InputError`` for an invalid vehicle)."""
        from ..vehicle import from_mapping
        from .case import Case

        car = from_mapping(self.vehicle, where="vehicle (with vehicle_overrides)")
        road = None if wheel_input is not None else _road.RoadSpec(**self.road)
        return Case(car, self.controller, road=road, wheel_input=wheel_input,
                    controller_options=dict(self.controller_options), force_limit=self.force_limit,
                    latency_s=self.latency_s, control_period_s=self.control_period_s,
                    ecu_slowdown=self.ecu_slowdown, kernel=self.kernel)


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
    road = {k: p[k] for k in ("road_class", "lateral_class", "speed_kmh", "duration_s", "dt_s", "seed")}
    identity = {"v": _ID_VERSION, "vehicle": vehicle, "controller": p["controller"], "controller_options": _normalise(options),
                "road": _normalise(road), "force_limit_n": float(p["force_limit_n"]), "latency_s": float(p["latency_s"]),
                "control_period_s": p["control_period_s"], "ecu_slowdown": p["ecu_slowdown"]}
    group = {**identity, "road": {k: v for k, v in identity["road"].items() if k != "seed"}}
    return CaseSpec(_digest(identity), _digest(group), p, vehicle, p["controller"], options, road,
                    float(p["force_limit_n"]), float(p["latency_s"]), p["control_period_s"], p["ecu_slowdown"])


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


# --------------------------------------------------------------------------- running cases (on a worker)

def metric_columns() -> list[str]:
    """The metric columns of a results table, in order."""
    from ..ride.fullcar import OUTPUTS

    return ([f"std_{ch}" for ch in OUTPUTS] + ["aw_seat_z", "aw_body_z", "aw_body_y", "vdv_seat_z",
             "susp_travel_exceed_frac", "tire_defl_exceed_frac", "force_saturated_frac",
             "control_cycle_ns", "law_period_s"])


INFO_COLUMNS = ("case_id", "status", "error", "batched", "wall_s")
_TIMING = {"control_cycle_ns", "wall_s"}  # measured, so they differ between runs of the same case


def _num(v) -> float:
    return math.nan if v is None else float(v)


def _metrics_row(body: Mapping[str, Any]) -> dict:
    """The ``run_case`` body (``ride simulate --json``) as flat result columns."""
    from ..ride.fullcar import OUTPUTS

    std, iso, lim = body.get("std", {}), body.get("iso2631", {}), body.get("limits", {})
    row = {f"std_{ch}": _num(std.get(ch)) for ch in OUTPUTS}
    row.update(aw_seat_z=_num(iso.get("seat_z_aw")), aw_body_z=_num(iso.get("body_z_aw")),
               aw_body_y=_num(iso.get("body_y_aw")), vdv_seat_z=_num(iso.get("seat_z_vdv")))
    for k in ("susp_travel_exceed_frac", "tire_defl_exceed_frac", "force_saturated_frac"):
        row[k] = _num(lim.get(k))
    row["control_cycle_ns"] = _num(body.get("control_cycle_ns"))
    row["law_period_s"] = _num(body.get("control_period_s"))  # the period the law ran at (ecu_slowdown sets it)
    return row


def _row(cs: CaseSpec, status: str, error: str | None, metrics: Mapping | None, batched: bool, wall_s: float) -> dict:
    row = {"case_id": cs.case_id, **cs.params, "status": status, "error": error, "batched": batched}
    row.update({k: math.nan for k in metric_columns()})
    if metrics:
        row.update(metrics)
    row["wall_s"] = wall_s
    return row


def _error_text(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def _run_single(cs: CaseSpec, wheel_input=None):
    """(row, result) of one case through run_case; a failure is an error row and result None."""
    from .case import run_case

    t0 = time.perf_counter()
    try:
        res, body = run_case(cs.to_case(wheel_input))
    except Exception as exc:  # a failing case is a result (an error row), never the end of the sweep
        return _row(cs, "error", _error_text(exc), None, False, time.perf_counter() - t0), None
    return _row(cs, "ok", None, _metrics_row(body), False, time.perf_counter() - t0), res


def _same_metrics(a: Mapping, b: Mapping, rtol: float = 1e-9) -> bool:
    for k in metric_columns():
        if k in _TIMING:
            continue
        x, y = a.get(k, math.nan), b.get(k, math.nan)
        if not (x == y or (math.isnan(x) and math.isnan(y)) or abs(x - y) <= rtol * max(abs(x), abs(y))):
            return False
    return True


def run_cases(cases: Sequence[CaseSpec]) -> list[dict]:
    """Run cases and return their result rows (one per case, in order). Never raises for a failing case.

    Cases of one group (differing only in seed) run batched: the first through
    :func:`~chassiskit.study.case.run_case`, then all of them through
    :func:`~chassiskit.ride.batch.simulate_batch` with that run's law. The batch is used
    only if its first run reproduces the single run (rtol 1e-9); otherwise, or when the law
    is not a plain :class:`~chassiskit.ride.simulate.DiscreteLaw`, every case runs singly.
    Batched rows carry the single run's ``control_cycle_ns`` (the same law) and a share
    of the batch's wall time.
    """
    cases = list(cases)
    groups: dict[str, list[int]] = {}
    for i, cs in enumerate(cases):
        groups.setdefault(cs.group, []).append(i)
    rows: list[dict | None] = [None] * len(cases)
    for idx in groups.values():
        for i, row in zip(idx, _run_group([cases[i] for i in idx])):
            rows[i] = row
    return rows  # type: ignore[return-value]


def _run_group(cases: list[CaseSpec]) -> list[dict]:
    if len(cases) == 1:
        return [_run_single(cases[0])[0]]
    from ..ride import fullcar
    from ..ride.batch import simulate_batch
    from ..ride.simulate import DiscreteLaw

    t0 = time.perf_counter()
    try:
        first = cases[0].to_case()
        wheels = [_road.generate(_road.RoadSpec(**cs.road), first.car.wheelbase) for cs in cases]
    except Exception:  # shared by the whole group (only the seed differs): let each case report it
        return [_run_single(cs)[0] for cs in cases]
    t_road = (time.perf_counter() - t0) / len(cases)

    def singly():
        return [ref_row] + [_run_single(cs, w)[0] for cs, w in zip(cases[1:], wheels[1:])]

    ref_row, ref = _run_single(cases[0], wheels[0])  # the single-run path: its law, its cycle time, its metrics
    ref_row["wall_s"] += t_road
    if ref is None or "law" not in ref.info:
        return singly()
    law = ref.info["law"]
    if law is not None and not isinstance(law, DiscreteLaw):
        return singly()
    case = cases[0].to_case(wheels[0])
    t1 = time.perf_counter()
    try:
        batch = simulate_batch(fullcar.state_space(case.car), wheels, law, force_limit=case.force_limit,
                               latency_s=case.latency_s, kernel=case.kernel, on_error="return")
    except Exception:
        return singly()
    t_batch = (time.perf_counter() - t1) / len(cases)
    same_law = {"control_cycle_ns": ref_row["control_cycle_ns"], "control_period_s": ref_row["law_period_s"]}
    rows = []
    for cs, res in zip(cases, batch):
        t2 = time.perf_counter()
        if isinstance(res, Exception):
            row = _row(cs, "error", _error_text(res), None, True, 0.0)
        else:
            res.controller = case.controller
            row = _row(cs, "ok", None, _metrics_row({**res.metrics(), **same_law}), True, 0.0)
        row["wall_s"] = t_road + t_batch + (time.perf_counter() - t2)
        rows.append(row)
    if rows[0]["status"] != "ok" or not _same_metrics(rows[0], ref_row):  # the batch must reproduce the single run
        return singly()
    return [ref_row] + rows[1:]


def _run_task(cases: Sequence[CaseSpec]) -> list[dict]:
    """The Dask task: one batch of cases -> rows (module-level, so workers import it by name)."""
    return run_cases(cases)


def plan_batches(cases: Sequence[CaseSpec], batch_size: int = 32) -> list[list[CaseSpec]]:
    """Tasks: cases of one group (same but for the seed) in runs of up to ``batch_size``; others alone."""
    if batch_size < 1:
        raise InputError(f"must be >= 1, got {batch_size}", where="--batch-size")
    groups: dict[str, list[CaseSpec]] = {}
    for cs in cases:
        groups.setdefault(cs.group, []).append(cs)
    out = []
    for members in groups.values():
        for i in range(0, len(members), batch_size):
            out.append(members[i:i + batch_size])
    return out


# --------------------------------------------------------------------------- the results folder

def _column_types(cases: Sequence[CaseSpec]):
    """Arrow type and converter of each parameter column, from the values the cases take."""
    import pyarrow as pa

    names: list[str] = []
    for cs in cases:
        for k in cs.params:
            if k not in names:
                names.append(k)
    plan = {}
    for name in names:
        vals = [cs.params.get(name) for cs in cases]
        vals = [v for v in vals if v is not None]
        if vals and all(isinstance(v, bool) for v in vals):
            plan[name] = (pa.bool_(), bool)
        elif vals and all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
            plan[name] = (pa.int64(), int)
        elif vals and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            plan[name] = (pa.float64(), float)
        elif all(isinstance(v, str) for v in vals):
            plan[name] = (pa.string(), str)
        else:  # tables, lists or mixed types (controller options): JSON text
            plan[name] = (pa.string(), lambda v: json.dumps(v, sort_keys=True))
    return plan


def _schema(plan):
    import pyarrow as pa

    fields = [pa.field("case_id", pa.string())] + [pa.field(k, t) for k, (t, _) in plan.items()]
    fields += [pa.field("status", pa.string()), pa.field("error", pa.string()), pa.field("batched", pa.bool_())]
    fields += [pa.field(k, pa.float64()) for k in metric_columns()] + [pa.field("wall_s", pa.float64())]
    return pa.schema(fields)


def _table(rows: Sequence[Mapping], plan, schema):
    import pyarrow as pa

    cols = {}
    for f in schema:
        conv = plan[f.name][1] if f.name in plan else None
        vals = [r.get(f.name) for r in rows]
        cols[f.name] = [None if v is None else (conv(v) if conv else v) for v in vals]
    return pa.table(cols, schema=schema)


def _write_atomic(table, path: Path) -> None:
    """Write a Parquet file whole, then rename it into place: a reader sees all of it or none."""
    import pyarrow.parquet as pq

    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        pq.write_table(table, tmp)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _part_files(out: Path) -> list[Path]:
    return sorted((out / PARTS_DIR).glob("part-*.parquet"))  # names start with a nanosecond clock: oldest first


def _merged_table(out: Path, order: Sequence[str] | None = None):
    """results.parquet and every part, one row per case id: the newest ``ok`` row, else the newest row."""
    import pyarrow as pa

    sources = ([out / RESULTS_FILE] if (out / RESULTS_FILE).exists() else []) + _part_files(out)
    if not sources:
        return None, []
    tables = [read_table(p) for p in sources]
    merged = pa.concat_tables(tables, promote_options="permissive")
    ids = merged.column("case_id").to_pylist()
    ok = [s == "ok" for s in merged.column("status").to_pylist()]
    best: dict[str, int] = {}
    for i, (cid, good) in enumerate(zip(ids, ok)):  # later rows are newer
        j = best.get(cid)
        if j is None or good or not ok[j]:
            best[cid] = i
    rank = {cid: k for k, cid in enumerate(order or [])}
    first_seen = {cid: best[cid] for cid in best}
    keep = sorted(best.values(), key=lambda i: (rank.get(ids[i], len(rank)), first_seen[ids[i]]))
    return merged.take(pa.array(keep, type=pa.int64())), sources


def consolidate(out: str | os.PathLike, order: Sequence[str] | None = None) -> Path | None:
    """Merge the parts into ``results.parquet`` (one row per case id) and remove them.

    Safe to interrupt at any point: the new file replaces the old one whole, and parts are
    removed only after it is in place (a part merged twice is de-duplicated again).
    Returns the results path, or ``None`` when there is nothing yet.
    """
    out = Path(out)
    table, sources = _merged_table(out, order)
    if table is None:
        return None
    path = out / RESULTS_FILE
    _write_atomic(table, path)
    for p in sources:
        if p != path:
            with contextlib.suppress(FileNotFoundError):
                p.unlink()
    return path


def read_results(out: str | os.PathLike):
    """The results of a sweep folder as a pandas DataFrame (parts of a running or killed sweep included).

    Raises
    ------
    InputError
        The folder holds no results.
    """
    out = Path(out)
    if not out.is_dir():
        raise InputError("no such folder", where=str(out))
    table, _ = _merged_table(out)
    if table is None:
        raise InputError(f"no {RESULTS_FILE} and no parts here: not a sweep folder, or nothing finished yet", where=str(out))
    return table.to_pandas()


@contextlib.contextmanager
def _lock(out: Path):
    """One sweep at a time per folder (released by the OS if the process dies)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover (Windows: no lock)
        yield
        return
    fh = open_lock(out)
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise InputError("another sweep is writing to this folder", where=str(out)) from None
        yield
    finally:
        fh.close()


# --------------------------------------------------------------------------- the sweep

@dataclass
class SweepProgress:
    """What a progress callback sees after each finished task."""

    total: int
    done: int
    failed: int
    elapsed_s: float

    @property
    def rate(self) -> float:
        """Cases per second so far [1/s]."""
        return self.done / self.elapsed_s if self.elapsed_s > 0 else 0.0


@dataclass
class SweepReport:
    """What a sweep did.

    Attributes
    ----------
    n_cases : int
        Cases in the spec (distinct ids).
    n_skipped : int
        Cases already ``ok`` in the folder (``resume``), not run again.
    n_run, n_ok, n_error : int
        Cases run now, and how they ended.
    results : Path
        The consolidated ``results.parquet``.
    wall_s : float
        Wall time of the sweep [s].
    scheduler : str
        Address of the scheduler the cases ran on (empty when nothing needed running).
    """

    n_cases: int
    n_skipped: int
    n_run: int = 0
    n_ok: int = 0
    n_error: int = 0
    results: Optional[Path] = None
    wall_s: float = 0.0
    scheduler: str = ""


def _require_study_extra() -> None:
    """Dask and pyarrow are the optional ``study`` extra: say so instead of failing on an import."""
    import importlib.util

    missing = [m for m in ("distributed", "pyarrow") if importlib.util.find_spec(m) is None]
    if missing:
        raise InputError(f"sweeps need {' and '.join(missing)}: pip install 'chassiskit[study]'", where="chassiskit sweep")


def _cluster(scheduler: str | None, workers: int | None, processes: bool, dashboard_address: str | None):
    """(client, cluster or None): connect to ``scheduler``, or start a loopback LocalCluster."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout="20s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach the Dask scheduler: {exc}", where=f"--scheduler {scheduler}") from None
    n = workers if workers is not None else (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)
    if n < 1:
        raise InputError(f"must be >= 1, got {n}", where="--workers")
    # Loopback only: the scheduler, the workers and their HTTP endpoints listen on 127.0.0.1. Without a dashboard
    # the scheduler still serves /health and /metrics, by default on port 8787 of every interface (and the in-process
    # transport would bind the workers' to the machine's address), hence tcp on 127.0.0.1 and a random loopback port.
    kw = {} if dashboard_address else {"scheduler_kwargs": {"dashboard": False, "dashboard_address": "127.0.0.1:0"}}
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=processes, host="127.0.0.1", protocol="tcp://",
                           dashboard_address=dashboard_address, **kw)
    return Client(cluster), cluster


def run_sweep(spec: SweepSpec | str | os.PathLike, out: str | os.PathLike, *, scheduler: str | None = None,
              workers: int | None = None, resume: bool = False, batch_size: int = 32, progress: bool = True,
              on_progress: Callable[[SweepProgress], None] | None = None, processes: bool = True,
              dashboard_address: str | None = None) -> SweepReport:
    """Run every case of a sweep on Dask and write ``out/results.parquet``.

    Parameters
    ----------
    spec : SweepSpec or path
        The sweep (a spec file is read with :func:`load_spec`).
    out : path
        Results folder: ``results.parquet``, ``parts/`` while running, a copy of the spec.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://HOST:PORT``); default: a ``LocalCluster``.
    workers : int, optional
        Worker processes of the local cluster (default: the usable cores), one thread each.
    resume : bool
        Continue in a folder that already holds results: cases with an ``ok`` row are skipped.
        Without it such a folder is refused.
    batch_size : int
        Most seeds stepped together by the batched kernel in one task.
    progress : bool
        Show a progress bar (cases done / failed / rate / ETA) on stderr.
    on_progress : callable, optional
        Called with a :class:`SweepProgress` after each finished task (after its rows are on disk).
    processes : bool
        Local cluster with worker processes (default) or threads in this process.
    dashboard_address : str, optional
        Serve the Dask dashboard of the local cluster there (e.g. ``127.0.0.1:8787``); off by default.

    Returns
    -------
    SweepReport

    Raises
    ------
    InputError
        Bad spec, folder already holding results without ``resume``, folder in use, scheduler unreachable.
    """
    t_start = time.perf_counter()
    _require_study_extra()
    if scheduler is not None and workers is not None:
        raise InputError("--workers sizes the local cluster; with --scheduler the cluster's own workers run the cases",
                         where="--workers")
    if batch_size < 1:
        raise InputError(f"must be >= 1, got {batch_size}", where="--batch-size")
    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    cases = spec.cases()
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", where=f"--out {out}")
    check_no_links(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / PARTS_DIR).mkdir(exist_ok=True)
    order = [cs.case_id for cs in cases]
    report = SweepReport(n_cases=len(cases), n_skipped=0)
    with _lock(out):
        for stale in stale_temporaries(out):  # half-written by a killed sweep: never renamed, never read
            stale.unlink(missing_ok=True)
        existing = (out / RESULTS_FILE).exists() or bool(_part_files(out))
        done: set[str] = set()
        if existing:
            if not resume:
                raise InputError("already holds sweep results; pass --resume to finish them, or choose another --out",
                                 where=str(out))
            check_same_study(out, spec.text)
            consolidate(out, order)
            table, _ = _merged_table(out, order)
            done = {cid for cid, st in zip(table.column("case_id").to_pylist(), table.column("status").to_pylist())
                    if st == "ok"}
        if spec.text is not None:
            write_spec_copy(out, spec.text)
        todo = [cs for cs in cases if cs.case_id not in done]
        report.n_skipped = len(cases) - len(todo)
        plan = _column_types(cases)
        schema = _schema(plan)
        if todo:
            tasks = plan_batches(todo, batch_size)
            client, cluster = _cluster(scheduler, workers, processes, dashboard_address)
            report.scheduler = client.scheduler.address
            try:
                _execute(client, tasks, out, plan, schema, report, progress, on_progress, order)
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
        report.results = consolidate(out, order)
    report.wall_s = time.perf_counter() - t_start
    return report


CONSOLIDATE_EVERY = 256  # parts: merged into results.parquet along the way, so a long sweep never piles up files


def _execute(client, tasks, out: Path, plan, schema, report: SweepReport, show: bool, on_progress,
             order: Sequence[str] = ()) -> None:
    from distributed import as_completed
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    total = sum(len(t) for t in tasks)
    tag = uuid.uuid4().hex[:8]
    futures = {}
    for i, batch in enumerate(tasks):
        f = client.submit(_run_task, batch, key=f"chassiskit-sweep-{tag}-{i}", pure=False)
        futures[f.key] = (f, batch)
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("failed {task.fields[failed]}"), TextColumn("{task.fields[rate]}"),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    t0 = time.perf_counter()
    done = failed = n_parts = 0
    with Progress(*columns, console=Console(stderr=True), disable=not show, transient=False) as bar:
        task_id = bar.add_task("cases", total=total, failed=0, rate="")
        for fut in as_completed([f for f, _ in futures.values()]):
            batch = futures.pop(fut.key)[1]
            try:
                rows = fut.result()
            except Exception as exc:  # the task itself failed (e.g. its workers kept dying): error rows, go on
                rows = [_row(cs, "error", f"task failed: {_error_text(exc)}", None, False, math.nan) for cs in batch]
            fut.release()
            part = out / PARTS_DIR / f"part-{time.time_ns():020d}-{uuid.uuid4().hex[:8]}.parquet"
            _write_atomic(_table(rows, plan, schema), part)
            n_parts += 1
            if n_parts % CONSOLIDATE_EVERY == 0:
                consolidate(out, order)
            n_err = sum(r["status"] != "ok" for r in rows)
            done += len(rows)
            failed += n_err
            report.n_run += len(rows)
            report.n_error += n_err
            report.n_ok += len(rows) - n_err
            elapsed = time.perf_counter() - t0
            bar.update(task_id, advance=len(rows), failed=failed, rate=f"{done / elapsed:.2f} cases/s")
            if on_progress is not None:
                on_progress(SweepProgress(total, done, failed, elapsed))
