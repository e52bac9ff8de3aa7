"""The stepping kernel: a discrete plant, an optional discrete control law, saturation. Arrays only.

One source, two builds: :func:`run_numba` is ``_run`` compiled by numba; :func:`run_numpy`
is the same function object evaluated by the Python interpreter with NumPy's matrix-vector
product in place of the compiled one (the pvlib pattern). Tests run both.

Per step ``k`` (time ``k dt``):

1. at a control instant (``k % ctrl_every == 0``): measurement
   ``m = Cm x + Dmw w_k + Dmu u_applied`` (:func:`_measure`); then the law (:func:`_law_cycle`):
   command ``c = Cc xc + Dc m``; ``xc <- Ac xc + Bc m`` (dense blocks, :func:`_blocks_mv`), times
   the law's allocation when it has one; a semi-active actuator (``passive_mask``) keeps ``c``
   only if it dissipates (``c * m[vrel_index] <= 0``, with ``m[vrel_index]`` its extension
   velocity), else 0 (:func:`_dissipative`); then ``|c| <= u_max`` (:func:`_clip`). Commands are stored with their instant. With ``ff_mode == 1`` the command
   first gets paper A's upper-level feedforward (:func:`chassiskit.ride.allocation.upper_level`
   on the current road sample); with ``carry_error`` the part of the previous command the force
   limit took off (:func:`_shortfall`) is added once to the next (paper A Sec. 3, step 6).
2. the command applied at ``k`` is the newest one whose instant ``j`` satisfies
   ``j + delay_steps <= k`` (zero before the first): hold and latency in one rule.
3. ``x <- Ad x + Bu u_applied + Bw w_k``, with ``Ad`` banded (``ad_lower`` sub-, ``ad_upper``
   super-diagonals): the caller steps in real modal coordinates (2x2 blocks, 3 products per state)
   or, when the eigenvectors are ill-conditioned, in real Schur form (upper Hessenberg).

The plant's state here is the shifted state of :func:`chassiskit.ride.discretize.shift_foh`,
which turns the first-order hold in the road (``Bw0 w_k + Bw1 w_{k+1}``) into a one-sample
input, so the kernel needs no look-ahead.

Outputs ``y_k = C x_k + Du u_k + Dw w_k`` are formed per chunk, after its finiteness check, for
the rows ``out_idx`` of ``Y`` (the caller fills rows that are the applied forces alone).
Non-finite states stop the run; the wrapper raises :class:`~chassiskit.errors.SimulationError`.
"""

from __future__ import annotations

import hashlib
import types
from pathlib import Path

import numba
import numpy as np


def _drop_stale_cache() -> None:
    """Numba's on-disk cache of a function is invalidated by edits to ITS file only, not to the
    functions it calls. The kernels (here and in batch.py) call the upper level in allocation.py, so an
    edit there would leave a stale compiled kernel; keep a digest of both sources beside the cache and drop the
    kernel's cache files when it changes. (Only our own cache files; silently skipped when the
    folder is read-only, as in an installed package, whose sources do not change.)"""
    here = Path(__file__).parent
    try:
        digest = hashlib.sha256(b"".join((here / n).read_bytes() for n in ("kernel.py", "batch.py", "allocation.py"))).hexdigest()
        cache = here / "__pycache__"
        stamp = cache / "kernel-sources.sha256"
        if stamp.is_file() and stamp.read_text() == digest:
            return
        for f in [*cache.glob("kernel.*.nb[ic]"), *cache.glob("batch.*.nb[ic]")]:  # batch.py calls the upper level too
            f.unlink()
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:
        pass


_drop_stale_cache()

from .allocation import upper_level as _upper_level
from .allocation import upper_level_py as _upper_level_py

_CHUNK = 4096
_FASTMATH = {"reassoc", "contract", "arcp"}  # no 'nnan'/'ninf': the divergence check must survive


@numba.njit(fastmath=_FASTMATH, cache=True)
def _gemv(out, AT, x):  # out += A @ x, with AT = A.T (column-by-column axpy: contiguous inner loop)
    n_in, n_out = AT.shape
    for j in range(n_in):
        xj = x[j]
        if xj != 0.0:
            for i in range(n_out):
                out[i] += AT[j, i] * xj


@numba.njit(fastmath=_FASTMATH, cache=True)
def _outputs(Yt, CT, DuT, DwT, Xc, U, W, a, b):
    """``Yt[:, :m] = C X + Du U' + Dw W'`` for a chunk of ``m = b - a`` steps (``Xc`` one row per state).

    One coefficient at a time along time: long contiguous inner loops, and the zero coefficients
    (most of C: travel and tyre rows touch one or two states) skipped. No BLAS: its threads
    thrash on a loaded 2-core machine.
    """
    m = b - a
    for i in range(Yt.shape[0]):
        yi = Yt[i]
        for r in range(m):
            yi[r] = 0.0
        for j in range(CT.shape[0]):
            c = CT[j, i]
            if c != 0.0:
                xj = Xc[j]
                for r in range(m):
                    yi[r] += c * xj[r]
        for j in range(DuT.shape[0]):
            c = DuT[j, i]
            if c != 0.0:
                for r in range(m):
                    yi[r] += c * U[a + r, j]
        for j in range(DwT.shape[0]):
            c = DwT[j, i]
            if c != 0.0:
                for r in range(m):
                    yi[r] += c * W[a + r, j]


def _outputs_numpy(Yt, CT, DuT, DwT, Xc, U, W, a, b):
    m = b - a
    Yt[:, :m] = CT.T @ Xc[:, :m] + DuT.T @ U[a:b].T + DwT.T @ W[a:b].T


@numba.njit(fastmath={"contract"}, cache=True)
def _gemv_ordered(out, AT, x):  # out += A @ x, each out[i] summed in ascending j, one fused multiply-add per term
    n_in, n_out = AT.shape
    for j in range(n_in):
        xj = x[j]
        if xj != 0.0:
            for i in range(n_out):
                out[i] += AT[j, i] * xj


@numba.njit(fastmath=_FASTMATH, cache=True)
def _gemv_row(out, AT, X, k):  # out += A @ X[k] without making the view X[k]
    n_in, n_out = AT.shape
    for j in range(n_in):
        xj = X[k, j]
        if xj != 0.0:
            for i in range(n_out):
                out[i] += AT[j, i] * xj


def _gemv_row_numpy(out, AT, X, k):
    out += X[k] @ AT


def _gemv_numpy(out, AT, x):
    out += x @ AT


def _gemv_band_numpy(out, AT, x, lower, upper):
    out += x @ AT


@numba.njit(fastmath=_FASTMATH, cache=True)
def _gemv_band(out, AT, x, lower, upper):  # out += A @ x for a banded A: A[i, j] = 0 unless j - upper <= i <= j + lower
    n_in, n_out = AT.shape
    for j in range(n_in):
        xj = x[j]
        if xj != 0.0:
            for i in range(max(0, j - upper), min(j + lower + 1, n_out)):
                out[i] += AT[j, i] * xj


@numba.njit(cache=True)
def _dissipative(c, semi_active, v):
    """Command ``c``, or 0 for a semi-active actuator that could not make it (``c * v > 0``, ``v`` its
    extension velocity). Shared by this kernel's control cycle and the batched one (:mod:`chassiskit.ride.batch`)."""
    if semi_active and c * v > 0.0:
        return 0.0
    return c


@numba.njit(cache=True)
def _clip(c, u_max):
    """``c`` limited to ``|c| <= u_max``. (Scalar in, scalar out: a (force, flag) tuple return cost
    ~15 ns per actuator in numba, more than a local law's arithmetic.)"""
    if c > u_max:
        return u_max
    if c < -u_max:
        return -u_max
    return c


@numba.njit(cache=True)
def _shortfall(c, u_max):
    """Paper A Sec. 3 step 6: the part of this cycle's own command ``c`` the force limit takes off, ``c - clip(c)``.

    It is carried into the next command once and never again: the carry is not fed back into
    itself, so it is exactly 0 whenever the command is within the limit and cannot oscillate or
    wind up. (The earlier rule, ``cmd - applied`` with ``applied`` computed from ``cmd + carry``,
    gave ``err_k = -err_(k-1)`` whenever nothing clipped: a carry that flipped sign every cycle
    and never decayed, so one clipped spike started a permanent force oscillation at the
    control rate.) A semi-active actuator's zeroed command is not a shortfall: a damper cannot
    deliver it in the next cycle either.
    """
    return c - _clip(c, u_max)


@numba.njit(fastmath={"contract"}, cache=True)  # fused, never reordered: each sum in ascending column order
def _blocks_mv(o, B, xc, meas, t, w):
    """``o = L [xc; meas]`` for ``L`` stored as dense blocks, blocks of one shape evaluated together.

    ``B = (shape, rows, vals, zero_rows)`` (:func:`chassiskit.ride.simulate.law_blocks`, on a law
    ordered by :func:`chassiskit.ride.simulate.grouped`). Group ``g``, ``shape[g] = (nb, nr, ncb,
    nx, s0, m0, ro, vo)``, holds ``nb`` blocks of ``nr`` rows and ``ncb`` columns; column ``j`` of
    block ``b`` is ``xc[s0 + j nb + b]`` for ``j < nx``, else ``meas[m0 + (j - nx) nb + b]``
    (side by side, no gather); its rows ``rows[ro:]`` as (nr, nb), its values ``vals[vo:]`` as
    (ncb, nr, nb). The four quarter cars of one direction thus step as four sums side by side.
    Every row of ``o`` is in one block or in ``zero_rows``. Each ``o[i]`` gets its terms in
    ascending column order, one fused multiply-add each, as :func:`_gemv` sums them; the zeros
    outside the blocks add exactly nothing, so the result is the dense product's, bit for bit
    (for finite inputs). ``t`` and ``w`` (the largest group's nr * nb and ncb * nb) are workspace. A dense law (one
    block) runs column by column with unsigned indices (a signed index costs a wrap-around test
    per element and stops the loop vectorising: 5x slower on the centralized law's 42 rows).
    """
    shape, rows, vals, zero_rows = B
    for i in range(zero_rows.shape[0]):
        o[zero_rows[i]] = 0.0
    for g in range(shape.shape[0]):
        nb = shape[g, 0]
        nr = shape[g, 1]
        ncb = shape[g, 2]
        nx = shape[g, 3]
        s0 = shape[g, 4]
        m0 = shape[g, 5]
        ro = shape[g, 6]
        vo = shape[g, 7]
        if nb == 1:
            unr = np.uint64(nr)
            for q in range(unr):
                t[q] = 0.0
            for j in range(ncb):
                xj = xc[s0 + j] if j < nx else meas[m0 + j - nx]
                base = np.uint64(vo + j * nr)
                for q in range(unr):
                    t[q] += vals[base + q] * xj
        elif nb == 4:  # the four corners of one direction: four sums in registers, side by side
            # the group's inputs are two contiguous runs (grouped layout): one copy into w, then one loop
            # (two loops, states then measurements, measured 2.7x slower)
            n4 = nx * 4
            for k in range(n4):
                w[k] = xc[s0 + k]
            for k in range(ncb * 4 - n4):
                w[n4 + k] = meas[m0 + k]
            stride = nr * 4
            for q in range(nr):
                a0 = 0.0
                a1 = 0.0
                a2 = 0.0
                a3 = 0.0
                base = vo + q * 4
                for j in range(ncb):
                    k = j * 4
                    a0 += vals[base] * w[k]
                    a1 += vals[base + 1] * w[k + 1]
                    a2 += vals[base + 2] * w[k + 2]
                    a3 += vals[base + 3] * w[k + 3]
                    base += stride
                tq = q * 4
                t[tq] = a0
                t[tq + 1] = a1
                t[tq + 2] = a2
                t[tq + 3] = a3
        else:
            for k in range(nr * nb):
                t[k] = 0.0
            for j in range(ncb):
                for b in range(nb):
                    xj = xc[s0 + j * nb + b] if j < nx else meas[m0 + (j - nx) * nb + b]
                    base = vo + j * nr * nb + b
                    for q in range(nr):
                        t[q * nb + b] += vals[base + q * nb] * xj
        for k in range(nr * nb):
            o[rows[ro + k]] = t[k]


def _blocks_mv_numpy(o, B, xc, meas, t, w):  # the twin: NumPy's dense products, as the batch's twin forms them
    shape, rows, vals, zero_rows = B
    nc = xc.shape[0]
    LT = np.zeros((nc + meas.shape[0], o.shape[0]))
    for nb, nr, ncb, nx, s0, m0, ro, vo in shape:
        R = rows[ro:ro + nr * nb].reshape(nr, nb)
        C = np.r_[s0 + np.arange(nx * nb), nc + m0 + np.arange((ncb - nx) * nb)].reshape(ncb, nb)
        V = vals[vo:vo + ncb * nr * nb].reshape(ncb, nr, nb)
        for b in range(nb):
            LT[np.ix_(C[:, b], R[:, b])] = V[:, :, b]
    o[:] = 0.0
    o += xc @ LT[:nc]
    o += meas @ LT[nc:]


@numba.njit(cache=True)
def _measure(x, wk, u, meas, CmT, DmuT, DmwT):
    """The law's measurements ``m = Cm x + Dmw w_k + Dmu u`` (the plant's bookkeeping, not the law)."""
    meas[:] = 0.0
    _gemv(meas, CmT, x)
    _gemv(meas, DmwT, wk)
    _gemv(meas, DmuT, u)


@numba.njit(cache=True)
def _law_cycle(wk, xc, meas, t, w, o, t8, cmd, ff, err, out, B, TT, u_max, passive_mask, vrel_index, ff_mode, ffP,
               carry_error):
    """The law itself, measurements in, applied commands out; returns 1 if the force limit clipped.

    ``[c; xc+] = L [xc; m]`` with ``L = [[Cc, Dc], [Ac, Bc]]`` in dense blocks (:func:`_blocks_mv`),
    then the upper level's constant allocation ``c <- T c`` when the law has one (``TT = T.T``,
    empty otherwise), paper A's feedforward (``ff_mode == 1``), the carried error, the semi-active
    rule and the limit. ``t``, ``w``, ``o``, ``t8`` are workspace.
    """
    nu = out.shape[0]
    nc = xc.shape[0]
    _blocks_mv(o, B, xc, meas, t, w)
    for i in range(nu):
        cmd[i] = o[i]
    for i in range(nc):
        xc[i] = o[nu + i]
    if TT.shape[0] > 0:
        for i in range(nu):
            t8[i] = 0.0
        _gemv_ordered(t8, TT, cmd)  # not reassociated: the batch and the generated law (lawgen) sum it alike
        for i in range(nu):
            cmd[i] = t8[i]
    if ff_mode == 1:
        _upper_level(wk, ffP, ff)
        for i in range(nu):
            cmd[i] += ff[i]
    s = 0
    for i in range(nu):
        c = cmd[i] + err[i] if carry_error else cmd[i]
        c = _dissipative(c, passive_mask[i], meas[vrel_index[i]] if passive_mask[i] else 0.0)
        f = _clip(c, u_max[i])
        out[i] = f
        if f != c:
            s = 1
        if carry_error:
            err[i] = _shortfall(cmd[i], u_max[i])
    return s


def _run(AdT, ad_lower, ad_upper, BuT, BwT, CT, DuT, DwT, W,
         CmT, DmuT, DmwT, B, TT,
         ctrl_every, delay_steps, u_max, passive_mask, vrel_index,
         ff_mode, ffP, carry_error,
         x0, xc0, Y, out_idx, U, SAT):
    n_steps = W.shape[0]
    nx = AdT.shape[0]
    nu = BuT.shape[0]
    nm = CmT.shape[1]
    nc = xc0.shape[0]
    has_ctrl = nu > 0 and (nm > 0 or nc > 0)
    n_ctrl = (n_steps + ctrl_every - 1) // ctrl_every if has_ctrl else 0
    cmd_hist = np.zeros((n_ctrl, nu))
    sat_hist = np.zeros(n_ctrl, dtype=np.uint8)
    x = x0.copy()
    xn = np.zeros(nx)
    xc = xc0.copy()
    o = np.zeros(nu + nc)
    t = np.zeros(B[1].shape[0])  # as large as any group's rows
    w = np.zeros(B[1].shape[0] + nc + nm)  # and columns
    t8 = np.zeros(nu)
    meas = np.zeros(nm)
    cmd = np.zeros(nu)
    ff = np.zeros(nu)
    err = np.zeros(nu)
    u = np.zeros(nu)
    Xc = np.zeros((_CHUNK, nx))
    tridiag = ad_lower == 1 and ad_upper == 1 and nx >= 2
    dg = np.zeros(nx)
    sp = np.zeros(nx)
    sb = np.zeros(nx)
    for i in range(nx):  # A[i, i], A[i, i + 1], A[i, i - 1] from AdT = A.T
        dg[i] = AdT[i, i]
        if i + 1 < nx:
            sp[i] = AdT[i + 1, i]
        if i > 0:
            sb[i] = AdT[i - 1, i]
    Yt = np.zeros((out_idx.shape[0], _CHUNK))
    for a in range(0, n_steps, _CHUNK):
        b = min(a + _CHUNK, n_steps)
        for k in range(a, b):
            if has_ctrl and k % ctrl_every == 0:
                j = k // ctrl_every
                _measure(x, W[k], u, meas, CmT, DmuT, DmwT)
                sat_hist[j] = _law_cycle(W[k], xc, meas, t, w, o, t8, cmd, ff, err, cmd_hist[j], B, TT,
                                         u_max, passive_mask, vrel_index, ff_mode, ffP, carry_error)
            if has_ctrl and k >= delay_steps:
                j = (k - delay_steps) // ctrl_every
                u[:] = cmd_hist[j]
                SAT[k] = sat_hist[j]
            # explicit loops, no array views: a view per step costs reference counting
            for i in range(nx):
                Xc[k - a, i] = x[i]
                xn[i] = 0.0
            if tridiag:  # modal form: xn_i = sub_i x_(i-1) + diag_i x_i + sup_i x_(i+1), no branches
                xn[0] = dg[0] * x[0] + sp[0] * x[1]
                for i in range(1, nx - 1):
                    xn[i] = sb[i] * x[i - 1] + dg[i] * x[i] + sp[i] * x[i + 1]
                xn[nx - 1] = sb[nx - 1] * x[nx - 2] + dg[nx - 1] * x[nx - 1]
            else:
                _gemv_band(xn, AdT, x, ad_lower, ad_upper)
            if has_ctrl:  # without a law the forces stay zero (U, too)
                for i in range(nu):
                    U[k, i] = u[i]
                _gemv(xn, BuT, u)
            _gemv_row(xn, BwT, W, k)
            for i in range(nx):
                x[i] = xn[i]
        m = b - a
        for r in range(m):
            for i in range(nx):
                if not np.isfinite(Xc[r, i]):
                    return 1, a + r
        _outputs(Yt, CT, DuT, DwT, np.ascontiguousarray(Xc[:m].T), U, W, a, b)
        for r in range(m):
            for i in range(Yt.shape[0]):
                Y[a + r, out_idx[i]] = Yt[i, r]
    return 0, n_steps


@numba.njit(cache=True)
def law_cycles(n, wk, meas, nc, B, TT, u_max, passive_mask, vrel_index, ff_mode, ffP, carry_error):
    """Evaluate ``n`` cycles of the law alone back to back (measurements in, commands out), for timing."""
    nu = u_max.shape[0]
    xc = np.zeros(nc)
    o = np.zeros(nu + nc)
    t = np.zeros(B[1].shape[0])
    w = np.zeros(B[1].shape[0] + nc + meas.shape[0])
    t8 = np.zeros(nu)
    cmd = np.zeros(nu)
    ff = np.zeros(nu)
    err = np.zeros(nu)
    out = np.zeros(nu)
    s = 0
    for _ in range(n):
        s += _law_cycle(wk, xc, meas, t, w, o, t8, cmd, ff, err, out, B, TT, u_max, passive_mask, vrel_index,
                        ff_mode, ffP, carry_error)
    return s


@numba.njit(cache=True)
def measure_cycles(n, x, wk, u, nm, CmT, DmuT, DmwT):
    """Form the law's measurements from the plant state ``n`` times (the plant's share of a cycle), for timing."""
    meas = np.zeros(nm)
    acc = 0.0
    for _ in range(n):
        _measure(x, wk, u, meas, CmT, DmuT, DmwT)
        acc += meas[0]
        x[0] += 1e-300
    return acc


#: The compiled kernel (first call compiles; cached on disk).
run_numba = numba.njit(cache=True)(_run)

#: The same source, interpreted, with NumPy's product: the kernel's twin.
_NUMPY_GLOBALS = {**_run.__globals__, "_dissipative": _dissipative.py_func, "_clip": _clip.py_func, "_shortfall": _shortfall.py_func, "_gemv": _gemv_numpy, "_gemv_ordered": _gemv_numpy, "_gemv_band": _gemv_band_numpy, "_outputs": _outputs_numpy, "_blocks_mv": _blocks_mv_numpy, "_gemv_row": _gemv_row_numpy, "_upper_level": _upper_level_py}
_measure_numpy = types.FunctionType(_measure.py_func.__code__, _NUMPY_GLOBALS, "_measure_numpy")
_law_cycle_numpy = types.FunctionType(_law_cycle.py_func.__code__, _NUMPY_GLOBALS, "_law_cycle_numpy")
run_numpy = types.FunctionType(_run.__code__, {**_NUMPY_GLOBALS, "_measure": _measure_numpy, "_law_cycle": _law_cycle_numpy},
                               "run_numpy")

KERNELS = {"numba": run_numba, "numpy": run_numpy}
