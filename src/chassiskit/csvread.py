"""The one CSV reader core: every CSV file chassiskit reads goes through these functions.

:func:`chunks` reads a file a few megabytes at a time (missing file, folder, unreadable file, a
UTF-16 byte-order mark, and a UTF-8 one dropped), :func:`chunk_text` decodes one chunk (bytes that
are not UTF-8, a NUL byte), :func:`read_text` is the whole text, and :func:`records` turns lines
into records (a field over the size limit, a malformed quote); each raises
:class:`~chassiskit.errors.InputError` naming the file and line. :func:`read_numbers` reads a table
of numbers (road files) chunk by chunk: memory holds the numbers, never the text, and a file's first
bad byte or cell is reported when its chunk is reached. The readers (road wheel inputs, road
profiles, steering tests) check their own columns.
"""

from __future__ import annotations

import csv
import io
import math
import re
from array import array
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterable, Iterator

from .errors import InputError

if TYPE_CHECKING:  # NumPy is loaded by the reading of numbers only: the TOML readers and `--help` need none
    import numpy as np

#: Largest field accepted [characters]: a number never needs more; Python's csv default is 131072.
FIELD_LIMIT = 1000

#: A number field: a plain decimal or scientific literal in ASCII (``-1.5``, ``.5``, ``2e-3``), or
#: ``inf`` / ``nan`` (refused later as not finite, with that message). Python's ``float`` also takes
#: digit separators (``1_5`` is 15.0) and other scripts' digits, which no export means as numbers.
NUMBER = re.compile(r"\s*[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)\s*",
                    re.ASCII | re.IGNORECASE)
#: What :data:`NUMBER` takes, for messages.
NUMBER_FORM = "a plain decimal or scientific number (digits 0-9, '.', 'e')"

#: Bytes read at a time [bytes]: a chunk holds whole lines (a line longer than this is cut).
CHUNK_BYTES = 1 << 22

_BOM = b"\xef\xbb\xbf"


def number(cell: str) -> float | None:
    """``cell`` as a float when it is a plain number literal (:data:`NUMBER`), else None."""
    return float(cell) if NUMBER.fullmatch(cell) else None


@dataclass(frozen=True)
class Chunk:
    """A piece of a file: ``data`` (bytes, a UTF-8 byte-order mark dropped), its first line's number
    ``first_line``, its file offset ``offset`` [bytes]; ``whole_lines``: it ends at a line end or at
    the end of the file; ``last``: it is the file's last chunk."""

    data: bytes
    first_line: int
    offset: int
    whole_lines: bool
    last: bool


def _open(path):
    p = Path(path)
    src = str(path)
    if not p.exists():
        raise InputError("no such file", where=src)
    if not p.is_file():
        raise InputError("not a file", where=src)
    try:
        return open(p, "rb")
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", where=src) from None


def _count_newlines(data: bytes, end: int) -> int:
    return data.count(b"\n", 0, end)


def chunks(path, size: int | None = None,
           count_newlines: Callable[[bytes, int], int] = _count_newlines) -> Iterator[Chunk]:
    """The file in chunks of about ``size`` bytes (default :data:`CHUNK_BYTES`), each cut after its
    last line end (a line longer than ``size`` is cut at a character boundary: ``whole_lines``
    False). ``count_newlines(data, end)`` counts the line ends of ``data[:end]`` (line numbers).

    Raises
    ------
    InputError
        No such file, a folder (or anything but a regular file), unreadable, a UTF-16 file.
    """
    src = str(path)
    size = size or CHUNK_BYTES
    with _open(path) as fh:
        def read() -> bytes:
            try:
                return fh.read(size)
            except OSError as exc:
                raise InputError(f"cannot read: {exc.strerror}", where=src) from None

        data = read()
        if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
            raise InputError("a UTF-16 file; save it as UTF-8", where=f"{src}, line 1")
        offset = 0
        if data.startswith(_BOM):
            data, offset = data[3:], 3
        line = 1
        while True:
            more = read() if data else b""
            if not more:
                if data:
                    yield Chunk(data, line, offset, True, True)
                return
            cut = data.rfind(b"\n") + 1
            whole = cut > 0
            if not whole:  # one line longer than a chunk: cut before the last character's first byte
                cut = len(data)
                j = cut - 1
                while j > 0 and cut - j < 4 and data[j] & 0xC0 == 0x80:
                    j -= 1
                if data[j] >= 0xC0:
                    cut = j
            yield Chunk(data[:cut], line, offset, whole, False)
            line += count_newlines(data, cut)
            offset += cut
            data = data[cut:] + more


def chunk_text(chunk: Chunk, source: str) -> str:
    """The text of one chunk.

    Raises
    ------
    InputError
        Bytes that are not UTF-8 (with the byte and its file offset), a NUL byte; naming the line.
    """
    data = chunk.data
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = chunk.first_line + data.count(b"\n", 0, exc.start)
        raise InputError(f"not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {chunk.offset + exc.start})",
                         where=f"{source}, line {line}") from None
    nul = text.find("\x00")
    if nul >= 0:
        raise InputError("a NUL byte: not a text file", where=f"{source}, line {chunk.first_line + text.count(chr(10), 0, nul)}")
    return text


def read_text(path) -> str:
    """The text of a UTF-8 file, without a leading byte-order mark.

    Raises
    ------
    InputError
        No such file, a folder, unreadable, not UTF-8 (with the byte offset), a NUL byte; each
        found when the chunk holding it is read (:func:`chunks`), before the rest is.
    """
    return "".join(chunk_text(c, str(path)) for c in chunks(path))


def text_lines(parts: Iterable[Chunk], source: str) -> Iterator[str]:
    """The lines of consecutive chunks, line ends kept (``\\n``, ``\\r\\n`` or ``\\r``, as ``csv`` wants).

    A line longer than a chunk is joined again, up to four chunks (a line that long is refused by
    any reader: ``csv`` then sees a piece of it, over the field limit or with too many fields)."""
    pending = ""
    for c in parts:
        lines = io.StringIO(pending + chunk_text(c, source), newline="").readlines()
        pending = ""
        if not c.whole_lines and lines and len(lines[-1]) < 4 * CHUNK_BYTES:
            pending = lines.pop()
        yield from lines
    if pending:
        yield pending


def records(lines: Iterable[str], source: str, *, delimiter: str = ",", skipinitialspace: bool = False,
            first_line: int = 1) -> Iterator[tuple[int, list[str]]]:
    """``(line number, fields)`` of each CSV record in ``lines`` (line numbers from ``first_line``).

    Raises
    ------
    InputError
        A field longer than :data:`FIELD_LIMIT` characters or malformed CSV, naming the line.
    """
    reader = csv.reader(lines, delimiter=delimiter, skipinitialspace=skipinitialspace)
    while True:
        try:
            rec = next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            big = "field limit" in str(exc)
            what = f"a field over {csv.field_size_limit()} characters (at most {FIELD_LIMIT})" if big else f"malformed CSV: {exc}"
            raise InputError(what, where=f"{source}, line {first_line + reader.line_num - 1}") from None
        ln = first_line + reader.line_num - 1
        for f in rec:
            if len(f) > FIELD_LIMIT:
                raise InputError(f"a field of {len(f)} characters (at most {FIELD_LIMIT})", where=f"{source}, line {ln}")
        yield ln, rec


@dataclass(frozen=True)
class NumberTable:
    """A CSV table of numbers as :func:`read_numbers` read it."""

    #: Column names as in the file's first line (stripped), in the file's order.
    header: tuple[str, ...]
    #: The numbers, shape (rows, columns), columns in the file's order.
    values: np.ndarray
    #: The file's line number of each row, shape (rows,).
    lines: np.ndarray


def read_numbers(path, check_header: Callable[[list[str], str], None],
                 limit: Callable[[str], tuple[float, str]]) -> NumberTable:
    """Read a comma-separated table of numbers: a header line, then one row of numbers per line.

    ``check_header(header, where)`` checks the column names (raising an InputError at ``where``,
    the header's line); ``limit(column)`` gives the largest magnitude a column's value may have and
    its unit (``(100.0, "m")``). Blank lines are skipped. The file is read a chunk at a time
    (:func:`chunks`); a chunk of plain numbers only (ASCII digits, signs, points, exponents,
    spaces, commas) is parsed by a compiled pass giving the very values of Python's ``float``
    (:mod:`chassiskit.csvnumbers`), anything else row by row; both apply the same rules.

    Raises
    ------
    InputError
        As :func:`chunks`, :func:`chunk_text` and :func:`records`; an empty file; a header that is
        one field with a ``;`` or a tab (wrong delimiter); a row with another number of fields; a
        cell that is not a :data:`NUMBER`, not finite, or beyond its column's limit. The message
        names the file, line and column.
    """
    import numpy as np

    where = str(path)
    parts = chunks(path, count_newlines=_count_newlines_numpy)
    first = next(parts, None)
    if first is None:
        raise InputError("file is empty", where=where)
    end = first.data.find(b"\n") + 1
    if b'"' in first.data[:end or len(first.data)] or not first.whole_lines or end == 0:
        # a quoted header (a field may span lines), a header line longer than a chunk, or the header alone:
        # the whole file row by row
        head_recs = records(text_lines(_chain(first, parts), where), where)
        rest_first = None
    else:
        head = Chunk(first.data[:end], 1, first.offset, True, False)
        head_recs = records(text_lines([head], where), where)
        rest_first = Chunk(first.data[end:], 2, first.offset + end, True, first.last)
    try:
        _, header = next(head_recs)
    except StopIteration:
        raise InputError("file is empty", where=where) from None
    header = [h.strip() for h in header]
    if len(header) == 1 and (";" in header[0] or "\t" in header[0]):
        raise InputError("wrong delimiter: columns must be separated by commas", where=f"{where}, line 1")
    check_header(header, f"{where}, line 1")
    ncol = len(header)
    limits = [limit(h) for h in header]
    bound = np.array([lim for lim, _ in limits])
    blocks, line_blocks = [], []
    if rest_first is None:
        slow = head_recs
    else:
        slow = None
        c = rest_first
        while c is not None:  # next(), not a for loop over a chain: leaving that loop would close the file's chunks
            got = _fast_chunk(c, ncol, bound)
            if got is None:  # not plain numbers, or a value to refuse: row by row from here, for the exact message
                slow = records(text_lines(_chain(c, parts), where), where, first_line=c.first_line)
                break
            blocks.append(got)
            line_blocks.append(np.arange(c.first_line, c.first_line + got.shape[0], dtype=np.int64))
            c = next(parts, None)
    if slow is not None:
        vals, lines = _slow_rows(slow, header, limits, where)
        blocks.append(np.frombuffer(vals, dtype=float).reshape(-1, ncol))
        line_blocks.append(np.frombuffer(lines, dtype=np.int64))
    values = blocks[0] if len(blocks) == 1 else np.concatenate(blocks)
    return NumberTable(tuple(header), values, np.concatenate(line_blocks))


def _count_newlines_numpy(data: bytes, end: int) -> int:
    """:func:`_count_newlines` vectorized (``bytes.count`` takes a byte at a time: 0.25 s for 259 MB)."""
    import numpy as np

    return int(np.count_nonzero(np.frombuffer(data, dtype=np.uint8, count=end) == 10))


def _chain(first: Chunk, rest: Iterator[Chunk]) -> Iterator[Chunk]:
    yield first
    yield from rest


def _slow_rows(recs, header: list[str], limits: list[tuple[float, str]], where: str) -> tuple[array, array]:
    """The rows of ``recs`` checked one cell at a time: the rules' reference."""
    vals, lines = array("d"), array("q")
    ncol = len(header)
    for lineno, row in recs:
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != ncol:
            raise InputError(f"expected {ncol} fields, got {len(row)}", where=f"{where}, line {lineno}")
        for col, cell, (lim, unit) in zip(header, row, limits):
            v = number(cell)
            if v is None:
                raise InputError(f"not a number: {cell.strip()!r} (give {NUMBER_FORM})",
                                 where=f"{where}, line {lineno}, column {col}")
            if not math.isfinite(v):
                raise InputError(f"not finite: {cell.strip()!r}", where=f"{where}, line {lineno}, column {col}")
            if abs(v) > lim:
                raise InputError(f"{v:g} {unit} is beyond +-{lim:g} {unit}", where=f"{where}, line {lineno}, column {col}")
            vals.append(v)
        lines.append(lineno)
    return vals, lines


def _fast_chunk(c: Chunk, ncol: int, bound: np.ndarray) -> np.ndarray | None:
    """The rows of a chunk of whole lines of plain numbers, each within ``bound``, or None (the chunk
    needs the row-by-row reading: other characters, blank lines before its end, a value to refuse)."""
    if not c.whole_lines:
        return None
    import numpy as np

    from .csvnumbers import parse_rows

    got = parse_rows(c.data, ncol, FIELD_LIMIT, c.last)
    if got is None or not (np.abs(got) <= bound).all():  # NaN (none here) or beyond: refused row by row
        return None
    return got
