"""Rig files in and out: the canonical CSV, and column maps for other exports.

A column map (TOML) turns a rig or Adams export into the canonical form::

    delimiter = ";"          # optional, default ","
    skip_rows = 2            # optional: lines before the header row
    comment = "#"            # optional: lines starting with this are skipped

    [columns]
    steer_deg = { name = "Toe Angle Left", unit = "rad", sign = -1 }
    wc_x_mm = { name = "Wheel Centre X", unit = "m" }

Each entry maps one canonical column to the export's column ``name``, its ``unit``
(``deg`` or ``rad`` for angles, ``mm`` or ``m`` for lengths) and ``sign`` (+1 or -1, to
turn the export's sign sense into the canonical one). Canonical columns without an entry
are read under their own names. With a map, other columns of the export are ignored;
without one, the file must hold exactly the canonical columns.
"""

from __future__ import annotations

import io as _io
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..csvread import NUMBER, NUMBER_FORM, number, read_text
from ..csvread import records as csv_records
from ..errors import InputError, closest_hint
from ..files import read_toml
from .data import CANONICAL_COLUMNS, SteerTest

_UNITS = {"deg": ("angle", 1.0), "rad": ("angle", 180.0 / np.pi), "mm": ("length", 1.0), "m": ("length", 1000.0)}


def _kind(column: str) -> str:
    return "angle" if column.endswith("_deg") else "length"


@dataclass(frozen=True)
class ColumnSpec:
    """How one canonical column is read from an export.

    Parameters
    ----------
    name : str
        Column name in the export.
    unit : str
        ``deg``, ``rad``, ``mm`` or ``m``.
    sign : float
        +1 or -1.
    """

    name: str
    unit: str
    sign: float = 1.0

    @property
    def factor(self) -> float:
        """Multiplier from the export's values to the canonical ones."""
        return self.sign * _UNITS[self.unit][1]


@dataclass(frozen=True)
class ColumnMap:
    """A column map: file layout and one :class:`ColumnSpec` per canonical column.

    Parameters
    ----------
    columns : dict of str to ColumnSpec
        By canonical column name.
    delimiter : str
        Field delimiter.
    skip_rows : int
        Lines before the header.
    comment : str or None
        Lines starting with this are skipped.
    source : str
        Where the map came from (for messages).
    """

    columns: dict = field(default_factory=dict)
    delimiter: str = ","
    skip_rows: int = 0
    comment: str | None = None
    source: str = "<column map>"

    def __post_init__(self):
        seen = {}
        for c in CANONICAL_COLUMNS:  # two canonical columns from one rig column would fit nonsense
            n = self.spec(c).name
            if n in seen:
                raise InputError(f"{seen[n]} and {c} both read the export's column {n!r}; map each to its own column",
                                 where=f"{self.source}, [columns]")
            seen[n] = c

    def spec(self, column: str) -> ColumnSpec:
        """The spec of a canonical column (identity when the map has no entry)."""
        return self.columns.get(column) or ColumnSpec(column, "deg" if _kind(column) == "angle" else "mm")


def _suggest(name, choices):
    return closest_hint(name, choices, form=" (did you mean {!r}?)")


def load_column_map(path) -> ColumnMap:
    """Read a column-map TOML file.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file.

    Returns
    -------
    ColumnMap

    Raises
    ------
    InputError
        Missing or unreadable file, bad TOML, an unknown key, a unit that does not fit
        the column, a sign other than +-1.
    """
    src = str(path)
    doc = read_toml(path)
    allowed = {"delimiter", "skip_rows", "comment", "columns"}
    for k in doc:
        if k not in allowed:
            raise InputError(f"unknown key {k!r}{_suggest(k, allowed)}", where=src)
    delim = doc.get("delimiter", ",")
    if not isinstance(delim, str) or len(delim) != 1:
        raise InputError(f"delimiter must be one character, got {delim!r}", where=f"{src}, key 'delimiter'")
    skip = doc.get("skip_rows", 0)
    if not isinstance(skip, int) or isinstance(skip, bool) or skip < 0:
        raise InputError(f"skip_rows must be an integer >= 0, got {skip!r}", where=f"{src}, key 'skip_rows'")
    comment = doc.get("comment")
    if comment is not None and (not isinstance(comment, str) or not comment):
        raise InputError(f"comment must be a non-empty string, got {comment!r}", where=f"{src}, key 'comment'")
    cols = doc.get("columns", {})
    if not isinstance(cols, dict):
        raise InputError("[columns] must be a table", where=src)
    specs = {}
    for key, entry in cols.items():
        where = f"{src}, [columns.{key}]"
        if key not in CANONICAL_COLUMNS:
            raise InputError(f"unknown canonical column {key!r}{_suggest(key, CANONICAL_COLUMNS)}", where=where)
        if isinstance(entry, str):
            entry = {"name": entry}
        if not isinstance(entry, dict):
            raise InputError("must be a table {name, unit, sign} or a column name", where=where)
        for k in entry:
            if k not in ("name", "unit", "sign"):
                raise InputError(f"unknown key {k!r}{_suggest(k, ('name', 'unit', 'sign'))}", where=where)
        name = entry.get("name")
        if not isinstance(name, str) or not name.strip():
            raise InputError("needs a column 'name'", where=where)
        unit = entry.get("unit", "deg" if _kind(key) == "angle" else "mm")
        if unit not in _UNITS or _UNITS[unit][0] != _kind(key):
            ok = [u for u, (kind, _) in _UNITS.items() if kind == _kind(key)]
            raise InputError(f"unit {unit!r} does not fit this {_kind(key)}; use one of {ok}", where=where)
        sign = entry.get("sign", 1)
        if isinstance(sign, bool) or sign not in (1, -1):
            raise InputError(f"sign must be 1 or -1, got {sign!r}", where=where)
        specs[key] = ColumnSpec(name.strip(), unit, float(sign))
    return ColumnMap(specs, delim, skip, comment, src)


def _guess_delimiter(header_line: str, expected: str):
    for d in (";", "\t", "|", ","):
        if d != expected and d in header_line:
            return d
    return None


def read_steer_test(path, columns=None) -> SteerTest:
    """Read a steering test from a CSV file.

    Parameters
    ----------
    path : str or os.PathLike
        The canonical CSV (header names exact, any row order), or a rig export read
        through ``columns``.
    columns : ColumnMap or str or os.PathLike, optional
        A column map, or the path of its TOML file.

    Returns
    -------
    SteerTest
        In the file's frame (a right wheel is mirrored later, by the solver).

    Raises
    ------
    InputError
        Missing file, empty file, header only, missing / unknown / duplicate column,
        ragged row, wrong delimiter, empty or non-numeric or NaN cell. The message names
        the file, the row (and line) and the column.
    """
    src = str(path)
    cmap = columns if isinstance(columns, ColumnMap) or columns is None else load_column_map(columns)
    return parse_steer_test(read_text(path), src, cmap)


def parse_steer_test(text: str, source: str = "<text>", columns: ColumnMap | None = None) -> SteerTest:
    """Parse CSV text into a :class:`SteerTest` (see :func:`read_steer_test`)."""
    cmap = columns or ColumnMap()
    delim = cmap.delimiter
    lines = text.splitlines()
    start = cmap.skip_rows
    if not any(line.strip() for line in lines[start:]):
        raise InputError("empty file" if not text.strip() else f"nothing after the {start} skipped line(s)", where=source)
    fast = _parse_fast(text, lines, source, cmap)
    if fast is not None:
        return fast
    header, hline = None, None
    records, line_no = [], []
    for ln, rec in csv_records(lines[start:], source, delimiter=delim, skipinitialspace=True, first_line=start + 1):
        if not rec or all(not f.strip() for f in rec):
            continue
        if cmap.comment and rec[0].lstrip().startswith(cmap.comment):
            continue
        if header is None:
            header, hline = [h.strip() for h in rec], ln
            continue
        records.append(rec)
        line_no.append(ln)
    if header is None:
        raise InputError("empty file (no header row)", where=source)
    trailing = len(header) > 1 and header[-1] == ""  # every line ends with a delimiter
    if trailing:
        header = header[:-1]
    _check_header(header, hline, lines[hline - 1], source, cmap)
    if not records:
        raise InputError("no data rows (header only)", where=source)
    nf = len(header)
    if trailing:
        records = [r[:-1] if len(r) == nf + 1 and not r[-1].strip() else r for r in records]
    for i, rec in enumerate(records):
        if len(rec) != nf:
            raise InputError(
                f"{len(rec)} field(s), the header has {nf}", where=f"{source}, row {i + 1} (line {line_no[i]})"
            )
    index = {h: j for j, h in enumerate(header)}
    out = {}
    for c in CANONICAL_COLUMNS:
        spec = cmap.spec(c)
        j = index[spec.name]
        raw = [rec[j] for rec in records]
        try:
            vals = np.array(raw, dtype=float)
        except ValueError:
            vals = None
        if vals is None or not np.all(np.isfinite(vals)) or not all(NUMBER.fullmatch(cell) for cell in raw):
            for i, cell in enumerate(raw):
                v = number(cell)
                if v is None or not np.isfinite(v):
                    what = ("empty cell" if not cell.strip() else f"not a finite number: {cell.strip()!r}"
                            + ("" if v is not None else f" (give {NUMBER_FORM})"))
                    col = c if spec.name == c else f"{spec.name!r} (-> {c})"
                    raise InputError(what, where=f"{source}, row {i + 1} (line {line_no[i]}), column {col}")
        out[c] = vals * spec.factor
    n = len(records)
    return SteerTest.from_columns(out, source=source, rows=np.arange(1, n + 1), lines=np.asarray(line_no))


def _parse_fast(text, lines, source, cmap):
    """The C parser for large clean files; None (use the checking parser) on any doubt.

    Only used without comment lines and when every data line is non-blank, so row and
    line numbers stay exact; any parse problem, short row or non-finite value falls back
    to the line-by-line parser, which names the row and column.
    """
    import pandas as pd

    start = cmap.skip_rows
    body = lines[start:]
    if cmap.comment or len(body) < 2000:
        return None
    first = next((i for i, line in enumerate(body) if line.strip()), None)
    if first is None:
        return None
    tail = body[first + 1 :]
    while tail and not tail[-1].strip():
        tail = tail[:-1]
    if any(not line.strip() for line in tail):
        return None
    try:
        header = [h.strip() for h in next(csv_records([body[first]], source, delimiter=cmap.delimiter,
                                                      skipinitialspace=True))[1]]
        _check_header(header, start + first + 1, body[first], source, cmap)
    except InputError:
        return None
    try:
        df = pd.read_csv(_io.StringIO("\n".join(tail)), sep=cmap.delimiter, header=None, names=header,
                         skipinitialspace=True, dtype=float, engine="c", on_bad_lines="error")
    except (ValueError, pd.errors.ParserError):
        return None
    if len(df) != len(tail):
        return None
    out = {}
    for c in CANONICAL_COLUMNS:
        spec = cmap.spec(c)
        v = df[spec.name].to_numpy(dtype=float)
        if not np.all(np.isfinite(v)):
            return None
        out[c] = v * spec.factor
    n = len(tail)
    rows = np.arange(1, n + 1)
    return SteerTest.from_columns(out, source=source, rows=rows, lines=rows + start + first + 1)


def _check_header(header, hline, raw_line, source, cmap):
    where = f"{source}, line {hline} (header)"
    if len(header) == 1 and len(CANONICAL_COLUMNS) > 1:
        d = _guess_delimiter(raw_line, cmap.delimiter)
        hint = f"; it seems to use {d!r} (set delimiter = {d!r} in a --columns map)" if d else ""
        raise InputError(f"one column only: {header[0][:60]!r}; expected {cmap.delimiter!r}-separated columns{hint}", where=where)
    seen = set()
    for h in header:
        if h in seen:
            raise InputError(f"duplicate column {h!r}", where=where)
        seen.add(h)
    wanted = {c: cmap.spec(c).name for c in CANONICAL_COLUMNS}
    missing = [(c, n) for c, n in wanted.items() if n not in seen]
    if not cmap.columns:
        unknown = [h for h in header if h not in CANONICAL_COLUMNS]
        if unknown:
            h = unknown[0]
            raise InputError(
                f"unknown column {h!r}{_suggest(h, CANONICAL_COLUMNS)}; the canonical columns are "
                f"{', '.join(CANONICAL_COLUMNS)} (use --columns MAP for other names)",
                where=where,
            )
    if missing:
        c, n = missing[0]
        more = f" and {len(missing) - 1} more" if len(missing) > 1 else ""
        via = f" (mapped to {c} by {cmap.source})" if n != c else ""
        raise InputError(f"missing column {n!r}{via}{more}{_suggest(n, seen)}", where=where)


def format_csv(test: SteerTest, precision: int = 15) -> str:
    """The canonical CSV text of a steering test.

    Parameters
    ----------
    test : SteerTest
    precision : int
        Significant digits.

    Returns
    -------
    str
    """
    fmt = ",".join([f"%.{precision}g"] * len(CANONICAL_COLUMNS))
    cols = np.stack([getattr(test, c) for c in CANONICAL_COLUMNS], -1).tolist()
    return ",".join(CANONICAL_COLUMNS) + "\n" + "".join([fmt % tuple(r) + "\n" for r in cols])


def write_steer_test(test: SteerTest, path: str | os.PathLike, precision: int = 15) -> None:
    """Write the canonical CSV of a steering test to ``path`` (not atomically; the CLI
    wraps this in :func:`chassiskit.cli.common.atomic_path`)."""
    Path(path).write_text(format_csv(test, precision))
