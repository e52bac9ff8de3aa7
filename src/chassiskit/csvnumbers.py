"""The compiled pass of :func:`chassiskit.csvread.read_numbers`: rows of plain numbers, parsed to the
very values Python's ``float`` gives, or a refusal to parse (the caller then reads row by row).

A field is ``[spaces][+-]digits[.digits][(e|E)[+-]digits][spaces]`` (at least one digit before or
after the point), the form :data:`chassiskit.csvread.NUMBER` takes without ``inf`` and ``nan``. Its
value is exact where one IEEE operation gives it: at most 15 significant digits ``m`` and a power
of ten ``|e| <= 22`` (both exactly representable, so ``m * 10^e`` or ``m / 10^-e`` is the correctly
rounded value, as ``float`` computes it; Clinger 1990). The rare other fields (17 significant digits,
a large exponent) are converted by ``float`` itself.
"""

from __future__ import annotations

import functools

import numpy as np

#: Status of :func:`_parse_rows`: the chunk is not rows of plain numbers.
NOT_PLAIN = -1


def _parse_rows(buf, ncol, field_limit, last, out, slow):  # pragma: no cover - compiled (tested against float)
    """Parse ``buf`` (uint8, ending with a line end) into ``out`` (rows, ncol); returns ``(rows, slow
    fields)`` or ``(NOT_PLAIN, 0)``.

    A field the one-operation rule cannot convert is left NaN in ``out`` and recorded in ``slow``
    as ``(start, end, row, column)``. Blank lines are taken only at the end of the file's last chunk.
    The final ``\\n`` stops every scan, so no byte is read past the end."""
    pow10 = np.empty(23)
    p = 1.0
    for k in range(23):
        pow10[k] = p
        p *= 10.0
    n = buf.size
    i = 0
    row = 0
    ns = 0
    while i < n:
        j = i
        b = buf[j]
        while b == 32 or b == 9 or b == 13:
            j += 1
            b = buf[j]
        if b == 10:  # a blank line: only trailing ones, in the last chunk
            if not last:
                return NOT_PLAIN, 0
            while j < n:
                b = buf[j]
                if not (b == 32 or b == 9 or b == 13 or b == 10):
                    return NOT_PLAIN, 0
                j += 1
            return row, ns
        if row >= out.shape[0]:
            return NOT_PLAIN, 0
        col = 0
        while True:
            fstart = i
            b = buf[i]
            while b == 32 or b == 9:
                i += 1
                b = buf[i]
            start = i
            neg = b == 45
            if neg or b == 43:
                i += 1
                b = buf[i]
            m = np.int64(0)
            digits = 0
            e10 = 0
            exact = True
            d = np.int64(b) - 48
            while 0 <= d <= 9:
                if m < 100000000000000:
                    m = m * 10 + d
                else:
                    exact = False
                digits += 1
                i += 1
                d = np.int64(buf[i]) - 48
            if d == -2:  # a point ('.' is '0' - 2)
                i += 1
                d = np.int64(buf[i]) - 48
                while 0 <= d <= 9:
                    if m < 100000000000000:
                        m = m * 10 + d
                        e10 -= 1
                    else:
                        exact = False
                    digits += 1
                    i += 1
                    d = np.int64(buf[i]) - 48
            if digits == 0:
                return NOT_PLAIN, 0
            b = buf[i]
            if b == 101 or b == 69:
                i += 1
                b = buf[i]
                eneg = b == 45
                if eneg or b == 43:
                    i += 1
                ev = 0
                ed = 0
                d = np.int64(buf[i]) - 48
                while 0 <= d <= 9:
                    if ev < 100000:
                        ev = ev * 10 + d
                    ed += 1
                    i += 1
                    d = np.int64(buf[i]) - 48
                if ed == 0:
                    return NOT_PLAIN, 0
                e10 += -ev if eneg else ev
            end = i
            b = buf[i]
            while b == 32 or b == 9:
                i += 1
                b = buf[i]
            if col >= ncol or i - fstart > field_limit:
                return NOT_PLAIN, 0
            if exact and -22 <= e10 <= 22:
                x = float(m)
                x = x * pow10[e10] if e10 >= 0 else x / pow10[-e10]
                out[row, col] = -x if neg else x
            else:
                out[row, col] = np.nan
                slow[ns, 0] = start
                slow[ns, 1] = end
                slow[ns, 2] = row
                slow[ns, 3] = col
                ns += 1
            col += 1
            if b == 44:
                i += 1
                continue
            if b == 13:  # only as part of a \r\n line end (csv takes a lone \r as one)
                i += 1
                b = buf[i]
            if b != 10:
                return NOT_PLAIN, 0
            i += 1
            break
        if col != ncol:
            return NOT_PLAIN, 0
        row += 1
    return row, ns


@functools.cache
def _compiled():
    """:func:`_parse_rows` compiled on first use (numba is imported then, not with this module)."""
    import numba

    return numba.njit(cache=True, nogil=True)(_parse_rows)


def parse_rows(data: bytes, ncol: int, field_limit: int, last: bool, compiled: bool = True) -> np.ndarray | None:
    """The rows of ``data`` (whole lines of ``ncol`` plain numbers each), shape (rows, ncol), or None
    when it holds anything else (an empty or blank line before the end of the file, another
    character, another number of fields, a field over ``field_limit`` characters).

    ``compiled=False`` runs the same code as Python (slow; for tests of the compiled code)."""
    if not data:
        return np.empty((0, ncol))
    if not data.endswith(b"\n"):  # the file's last line without its line end: the scans stop at one
        data = data + b"\n"
    buf = np.frombuffer(data, dtype=np.uint8)
    cap = int(np.count_nonzero(buf == 10)) + 1
    out = np.empty((cap, ncol))
    slow = np.empty((cap * ncol, 4), dtype=np.int64)  # room for every field (untouched pages cost nothing)
    rows, ns = (_compiled() if compiled else _parse_rows)(buf, ncol, field_limit, last, out, slow)
    if rows == NOT_PLAIN:
        return None
    out = out[:rows]
    for start, end, r, col in slow[:ns].tolist():
        out[r, col] = float(data[start:end])
    return out
