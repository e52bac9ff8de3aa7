"""The one CSV reader core: every CSV file chassiskit reads goes through these two functions.

:func:`read_text` turns a path into text (missing file, folder, unreadable file, bytes that are
not UTF-8, a byte-order mark) and :func:`records` turns lines into records (a field over the
size limit, a malformed quote); both raise :class:`~chassiskit.errors.InputError` naming the
file and line. The readers (road wheel inputs, steering tests) check their own columns.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path
from typing import Iterable, Iterator

from .errors import InputError

#: Largest field accepted [characters]: a number never needs more; Python's csv default is 131072.
FIELD_LIMIT = 1000

#: A number field: a plain decimal or scientific literal in ASCII (``-1.5``, ``.5``, ``2e-3``), or
#: ``inf`` / ``nan`` (refused later as not finite, with that message). Python's ``float`` also takes
#: digit separators (``1_5`` is 15.0) and other scripts' digits, which no export means as numbers.
NUMBER = re.compile(r"\s*[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)\s*",
                    re.ASCII | re.IGNORECASE)
#: What :data:`NUMBER` takes, for messages.
NUMBER_FORM = "a plain decimal or scientific number (digits 0-9, '.', 'e')"


def number(cell: str) -> float | None:
    """``cell`` as a float when it is a plain number literal (:data:`NUMBER`), else None."""
    return float(cell) if NUMBER.fullmatch(cell) else None


def read_text(path) -> str:
    """The text of a UTF-8 file, without a leading byte-order mark.

    Raises
    ------
    InputError
        No such file, a folder, unreadable, not UTF-8 (with the byte offset), a NUL byte.
    """
    p = Path(path)
    src = str(path)
    if not p.exists():
        raise InputError("no such file", where=src)
    if not p.is_file():
        raise InputError("not a file", where=src)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", where=src) from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        utf16 = data[:2] in (b"\xff\xfe", b"\xfe\xff")
        what = "a UTF-16 file; save it as UTF-8" if utf16 else f"not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})"
        raise InputError(what, where=f"{src}, line {line}") from None
    nul = text.find("\x00")
    if nul >= 0:
        raise InputError("a NUL byte: not a text file", where=f"{src}, line {text.count(chr(10), 0, nul) + 1}")
    return text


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
