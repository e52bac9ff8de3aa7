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

    Made from its buffers (``pa.Array.from_buffers``) rather than by ``pa.array``: pyarrow's first
    ``pa.array`` (and ``pq.read_table``, ``Table.take`` of a list) in a process imports pandas when it is
    installed, to check whether the values are pandas objects: 0.25 s of the sweep's own process, while
    its workers compute, for a table of a few Python numbers (the 2-core reference machine). For values of
    the type's own kind (``str``; ``bool``; ``int``; ``int`` or ``float``; NumPy scalars of those kinds too)
    the arrays are those ``pa.array(values, type=type)`` makes (tested), but for text that cannot be UTF-8
    (a lone surrogate in an error message), which is written with a backslash escape instead of failing.
    Any other value is a TypeError (``pa.array`` converts some: ``True`` to 1.0, 2.5 to the int 2).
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
    n = len(values)
    valid = np.fromiter((v is not None for v in values), dtype=bool, count=n)
    nulls = n - int(np.count_nonzero(valid))
    mask = pa.py_buffer(np.packbits(valid, bitorder="little")) if nulls else None
    if pa.types.is_string(type):
        data = [b"" if v is None else v.encode("utf-8", "backslashreplace") for v in values]
        offsets = np.zeros(n + 1, dtype=np.int64)
        np.cumsum([len(b) for b in data], out=offsets[1:])
        if offsets[-1] > np.iinfo(np.int32).max:
            raise ValueError(f"{offsets[-1]} bytes of text do not fit one Arrow string array")
        buffers = [mask, pa.py_buffer(offsets.astype(np.int32)), pa.py_buffer(b"".join(data))]
    elif pa.types.is_boolean(type):
        bits = np.fromiter((v is not None and bool(v) for v in values), dtype=bool, count=n)
        buffers = [mask, pa.py_buffer(np.packbits(bits, bitorder="little"))]
    else:
        dtype = np.int64 if type == pa.int64() else np.float64
        buffers = [mask, pa.py_buffer(np.array([0 if v is None else v for v in values], dtype=dtype))]
    return pa.Array.from_buffers(type, n, buffers, null_count=nulls)


def read_table(path: Path):
    """A Parquet file of the folder, or an InputError naming it when it is corrupt.

    Read with ``ParquetFile`` (one file, as ``pq.read_table`` of it), which leaves pandas unimported
    (:func:`arrow_array` says why that matters)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        with pq.ParquetFile(path) as f:
            return f.read()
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
    return merged.take(arrow_array(keep, pa.int64())), sources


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
