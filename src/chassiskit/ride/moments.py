"""The compiled pass of the ride metrics (:mod:`chassiskit.ride.metrics`): per-column std, rms and
max |.| of a record in one read of it (two for the std, which subtracts the mean first, as NumPy does),
and the rows beyond a limit (a read of the limited columns). Each column's sums run row after row,
the order of NumPy's ``axis=0`` reductions of a C-ordered array, so the numbers are NumPy's bit for bit, whatever the memory
order of the record. Its own module so that importing the metrics loads no numba (a sweep's own
process, which validates cases but computes none).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def _one_column(y, j, s, ss, mx, nan):  # pragma: no cover - compiled
    """Sum, sum of squares and max |.| of column ``j`` (a NaN noted), row after row."""
    a0 = b0 = c0 = 0.0
    na = False
    for i in range(y.shape[0]):
        v = y[i, j]
        a0 += v
        b0 += v * v
        a = abs(v)
        if a > c0:
            c0 = a
        elif a != a:
            na = True
    s[j], ss[j], mx[j], nan[j] = a0, b0, c0, na


@numba.njit(cache=True, inline="always")
def _four_columns(y, j, s, ss, mx, nan):  # pragma: no cover - compiled
    """:func:`_one_column` of columns ``j .. j+3`` side by side (four independent sums, in registers)."""
    a0 = a1 = a2 = a3 = 0.0
    b0 = b1 = b2 = b3 = 0.0
    c0 = c1 = c2 = c3 = 0.0
    n0 = n1 = n2 = n3 = False
    for i in range(y.shape[0]):
        v0, v1, v2, v3 = y[i, j], y[i, j + 1], y[i, j + 2], y[i, j + 3]
        a0 += v0
        a1 += v1
        a2 += v2
        a3 += v3
        b0 += v0 * v0
        b1 += v1 * v1
        b2 += v2 * v2
        b3 += v3 * v3
        w = abs(v0)
        if w > c0:
            c0 = w
        elif w != w:
            n0 = True
        w = abs(v1)
        if w > c1:
            c1 = w
        elif w != w:
            n1 = True
        w = abs(v2)
        if w > c2:
            c2 = w
        elif w != w:
            n2 = True
        w = abs(v3)
        if w > c3:
            c3 = w
        elif w != w:
            n3 = True
    s[j], s[j + 1], s[j + 2], s[j + 3] = a0, a1, a2, a3
    ss[j], ss[j + 1], ss[j + 2], ss[j + 3] = b0, b1, b2, b3
    mx[j], mx[j + 1], mx[j + 2], mx[j + 3] = c0, c1, c2, c3
    nan[j], nan[j + 1], nan[j + 2], nan[j + 3] = n0, n1, n2, n3


@numba.njit(cache=True, inline="always")
def _four_deviations(y, j, mean, d):  # pragma: no cover - compiled
    """Sums of squared deviations from ``mean`` of columns ``j .. j+3``, side by side, row after row."""
    u0, u1, u2, u3 = mean[j], mean[j + 1], mean[j + 2], mean[j + 3]
    d0 = d1 = d2 = d3 = 0.0
    for i in range(y.shape[0]):
        e = y[i, j] - u0
        d0 += e * e
        e = y[i, j + 1] - u1
        d1 += e * e
        e = y[i, j + 2] - u2
        d2 += e * e
        e = y[i, j + 3] - u3
        d3 += e * e
    d[j], d[j + 1], d[j + 2], d[j + 3] = d0, d1, d2, d3


@numba.njit(cache=True)
def _row_major_sums(y):  # pragma: no cover - compiled
    """Per column: sum, sum of squares, max |.|, whether a NaN, sum of squared deviations from the mean;
    each row updates every column's sums (rows contiguous)."""
    n, m = y.shape
    s = np.zeros(m)
    ss = np.zeros(m)
    mx = np.zeros(m)
    nan = np.zeros(m, dtype=np.bool_)
    for i in range(n):
        for j in range(m):
            v = y[i, j]
            s[j] += v
            ss[j] += v * v
            a = abs(v)
            if a > mx[j]:
                mx[j] = a
            elif a != a:
                nan[j] = True
    mean = s / n
    d = np.zeros(m)
    for i in range(n):
        for j in range(m):
            e = y[i, j] - mean[j]
            d[j] += e * e
    return s, ss, mx, nan, d


@numba.njit(cache=True)
def _column_major_sums(y):  # pragma: no cover - compiled
    """:func:`_row_major_sums` four columns side by side (columns contiguous)."""
    n, m = y.shape
    s = np.zeros(m)
    ss = np.zeros(m)
    mx = np.zeros(m)
    nan = np.zeros(m, dtype=np.bool_)
    whole = m - m % 4
    for j in range(0, whole, 4):
        _four_columns(y, j, s, ss, mx, nan)
    for j in range(whole, m):
        _one_column(y, j, s, ss, mx, nan)
    mean = s / n
    d = np.zeros(m)
    for j in range(0, whole, 4):
        _four_deviations(y, j, mean, d)
    for j in range(whole, m):
        dj = 0.0
        for i in range(n):
            e = y[i, j] - mean[j]
            dj += e * e
        d[j] = dj
    return s, ss, mx, nan, d


@numba.njit(cache=True)
def moments(y, cols_a, limit_a, cols_b, limit_b):  # pragma: no cover - compiled
    """Per column of ``y`` (n, m): std (population), rms, max |.|; and the number of rows in which any
    of ``cols_a`` is beyond ``+-limit_a`` (likewise ``cols_b``). Each column's sums run row after row,
    as NumPy's reduction along axis 0 of a C-ordered array does, whatever the memory order of ``y``;
    NaN propagates to std, rms and max.

    The loop order follows the memory order, the sums' order does not: with rows contiguous (the
    batch's C-ordered rows) each row updates every column's sums; with columns contiguous (a single
    run's column-major outputs) four columns are summed side by side. Either way no sum waits on the
    one before it, as it does a column at a time (each addition waits for the last): 22 outputs of a
    10 s run at 1 ms take 0.37 ms row-major and 0.35 ms column-major, against 0.9 and 0.7 ms a column
    at a time (the limit counts included; on a 2-vCPU AMD EPYC VM)."""
    if y.strides[0] >= y.strides[1]:  # rows contiguous (or one column)
        s, ss, mx, nan, d = _row_major_sums(y)
    else:
        s, ss, mx, nan, d = _column_major_sums(y)
    n = y.shape[0]
    std = np.sqrt(d / n)
    rms = np.sqrt(ss / n)
    for j in range(mx.size):
        if nan[j]:
            mx[j] = np.nan
    return std, rms, mx, _rows_beyond(y, cols_a, limit_a), _rows_beyond(y, cols_b, limit_b)


@numba.njit(cache=True)
def _rows_beyond(y, cols, limit):  # pragma: no cover - compiled
    """The number of rows of ``y`` in which any of ``cols`` is beyond ``+-limit`` (NaN is not beyond)."""
    n, k = y.shape[0], cols.size
    count = 0
    if k == 0:
        return count
    if y.strides[0] >= y.strides[1]:  # rows contiguous: row by row
        for i in range(n):
            for c in range(k):
                if abs(y[i, cols[c]]) > limit:
                    count += 1
                    break
        return count
    beyond = np.zeros(n, dtype=np.bool_)  # columns contiguous: a column at a time, rows marked
    for c in range(k):
        j = cols[c]
        for i in range(n):
            if abs(y[i, j]) > limit:
                beyond[i] = True
    for i in range(n):
        count += beyond[i]
    return count
