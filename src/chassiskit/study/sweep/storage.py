"""The results of a sweep on disk: Parquet parts written whole as tasks finish, merged into
``results.parquet`` (one row per case id, the newest ``ok`` row first), read back as pandas.
"""

from __future__ import annotations

import builtins
import contextlib
import json
import os
from pathlib import Path
from typing import Mapping, Sequence

from ...errors import InputError
from ...files import atomic_path
from .execute import metric_columns
from .cases import CaseSpec

RESULTS_FILE = "results.parquet"
PARTS_DIR = "parts"
SPEC_COPY = "spec.toml"
#: Columns every results file of a sweep has.
REQUIRED_COLUMNS = ("case_id", "status")


def column_types(cases: Sequence[CaseSpec]):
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


def results_schema(plan):
    """The Arrow schema of a results table: id, parameters (typed by ``plan``), status, metrics."""
    import pyarrow as pa

    fields = [pa.field("case_id", pa.string())] + [pa.field(k, t) for k, (t, _) in plan.items()]
    fields += [pa.field("status", pa.string()), pa.field("error", pa.string()), pa.field("batched", pa.bool_())]
    fields += [pa.field(k, pa.float64()) for k in metric_columns()] + [pa.field("wall_s", pa.float64())]
    return pa.schema(fields)


def rows_table(rows: Sequence[Mapping], plan, schema):
    """Result rows (:func:`~chassiskit.study.sweep.execute.result_row`) as an Arrow table of ``schema``."""
    import pyarrow as pa

    cols = []
    for f in schema:
        conv = plan[f.name][1] if f.name in plan else None
        vals = [r.get(f.name) for r in rows]
        cols.append(arrow_array([None if v is None else (conv(v) if conv else v) for v in vals], f.type))
    return pa.Table.from_arrays(cols, schema=schema)


def arrow_array(values: Sequence, type):
    """``values`` (None for a null) as an Arrow array of ``type`` (string, bool, int64 or float64).

    ``pa.array(values, type=type)``, after two checks of the values: each is of the type's own kind
    (``str``; ``bool``; ``int``; ``int`` or ``float``; NumPy scalars of those kinds too), else a
    TypeError (``pa.array`` converts some: ``True`` to 1.0, 2.5 to the int 2); and text that cannot be
    UTF-8 (a lone surrogate in an error message) is written with a backslash escape instead of failing.
    An ``int`` in a float64 column is converted by ``float`` (beyond 2^53, to the nearest double).
    """
    import numpy as np
    import pyarrow as pa

    kinds = {pa.string(): (str,), pa.bool_(): (bool, np.bool_), pa.int64(): (int, np.integer),
             pa.float64(): (int, float, np.integer, np.floating)}
    if type not in kinds:
        raise TypeError(f"no Arrow array of {type} here")
    for v in values:
        if v is not None and (not isinstance(v, kinds[type]) or (type != pa.bool_() and isinstance(v, (bool, np.bool_)))):
            raise TypeError(f"{v!r} ({builtins.type(v).__name__}) is not a value of an Arrow {type} column")
    if pa.types.is_string(type):
        values = [None if v is None else v.encode("utf-8", "backslashreplace").decode("utf-8") for v in values]
    elif type == pa.float64():  # an int beyond 2^53 rounds, as NumPy's float64 does (pa.array refuses it)
        values = [None if v is None else float(v) for v in values]
    return pa.array(values, type=type)


def read_table(path: Path):
    """A Parquet file of the folder, or an InputError naming it when it is corrupt."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        return pq.read_table(path)
    except (pa.ArrowException, OSError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"not a readable Parquet file ({first}); move it away to start over", where=str(path)) from None


def write_table(table, path: Path) -> None:
    """Write a Parquet file whole and flushed to disk, then rename it into place: a reader sees
    all of it or none, also after a power loss."""
    import pyarrow.parquet as pq

    with atomic_path(path, durable=True) as tmp:
        pq.write_table(table, tmp)


def part_files(out: Path) -> list[Path]:
    """The finished parts of a results folder, oldest first."""
    return sorted((out / PARTS_DIR).glob("part-*.parquet"))  # names start with a nanosecond clock: oldest first


def merged_table(out: Path, order: Sequence[str] | None = None):
    """results.parquet and every part, one row per case id: the newest ``ok`` row, else the newest row."""
    import pyarrow as pa

    sources = ([out / RESULTS_FILE] if (out / RESULTS_FILE).exists() else []) + part_files(out)
    if not sources:
        return None, []
    tables = [read_table(p) for p in sources]
    for path, t in zip(sources, tables):  # a Parquet file of another kind (or version) is named, not a KeyError
        missing = [c for c in REQUIRED_COLUMNS if c not in t.column_names]
        if missing:
            raise InputError(f"is not a sweep results file: no {', '.join(missing)} column; move it away to start over",
                             where=str(path))
    try:
        merged = pa.concat_tables(tables, promote_options="permissive")
    except pa.ArrowException as exc:  # parts of different column types: written by different specs
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"its results files do not fit together ({first}); move the folder away to start over",
                         where=str(out)) from None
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
    table, sources = merged_table(out, order)
    if table is None:
        return None
    path = out / RESULTS_FILE
    write_table(table, path)
    for p in sources:
        if p != path:
            with contextlib.suppress(FileNotFoundError):
                p.unlink()
    return path


def check_resumable(table, cases: Sequence[CaseSpec], plan, where: str) -> None:
    """Refuse to continue ``table`` (a folder's merged results) with ``cases``: a parameter column
    whose type differs from the one the new cases take (a value written as text where it was a
    number), or a case whose parameters equal a stored row's but whose id differs (what the
    parameters do not show changed: the content of a file the spec names, say).

    Raises
    ------
    InputError
        Naming the column or the case, ``where`` the folder.
    """
    import pyarrow as pa

    names = [k for k in plan if k in table.column_names]
    for k in names:
        old = table.schema.field(k).type
        if old != plan[k][0] and not pa.types.is_null(old) and table.column(k).null_count < table.num_rows:
            raise InputError(f"its column {k} holds {old} values, the spec now gives {plan[k][0]}: another study; "
                             "choose another --out", where=where)
    stored = {}
    columns = {k: table.column(k).to_pylist() for k in names}
    for i, cid in enumerate(table.column("case_id").to_pylist()):
        stored.setdefault(tuple(columns[k][i] for k in names), cid)
    swept = [i for i, k in enumerate(names) if len({repr(cs.params.get(k)) for cs in cases}) > 1]
    for cs in cases:
        key = tuple(None if cs.params.get(k) is None else plan[k][1](cs.params[k]) for k in names)
        cid = stored.get(key)
        if cid is not None and cid != cs.case_id:
            shown = ", ".join(f"{names[i]}={key[i]}" for i in swept) or "the base case"
            raise InputError(f"what a case runs changed (a vehicle file the spec names, say): {shown} was run as {cid}, "
                             f"the spec now makes it {cs.case_id}; --resume continues the same study, choose another --out",
                             where=where)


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
    table, _ = merged_table(out)
    if table is None:
        raise InputError(f"no {RESULTS_FILE} and no parts here: not a sweep folder, or nothing finished yet", where=str(out))
    return table.to_pandas()
