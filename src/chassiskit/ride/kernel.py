"""The stepping kernel: a discrete plant, an optional discrete control law, saturation. Arrays only.

One source, two builds (the pvlib pattern): every function here is plain Python. Called from the
interpreter it is the NumPy twin (:data:`run_numpy` is :func:`run` itself); compiled by numba it
is the fast kernel (:data:`run_numba`). A helper whose compiled form differs from its twin (the
products: loops in the kernel, NumPy's product in the twin) is declared once with :func:`twin`,
both bodies side by side; the others are :func:`numba.extending.register_jitable`. Tests run both.

The kernel's arguments are grouped (:class:`Plant`, :class:`Law`, :class:`Actuators`,
:class:`Outputs`: numba-compatible named tuples), built for both kernels by
:func:`chassiskit.ride.simulate.prepare`.

Numba's disk cache of a function is keyed by its own source file (and bytecode): code it calls
from ANOTHER file is compiled into it and not re-checked. The kernels call paper A's upper level
(:mod:`chassiskit.ride.allocation`), and the batched kernel this file's helpers, so the kernels
are compiled by :func:`cached`, which finds those files by walking the calls and flushes the
function's numba cache when they change (no list kept by hand).

Per step ``k`` (time ``k dt``):

1. at a control instant (``k % ctrl_every == 0``): measurement
   ``m = Cm x + Dmw w_k + Dmu u_applied`` (:func:`measure`); then the law (:func:`law_cycle`):
   command ``c = Cc xc + Dc m``; ``xc <- Ac xc + Bc m`` (dense blocks, :func:`blocks_mv`), times
   the law's allocation when it has one; a semi-active actuator (``passive_mask``) keeps ``c``
   only if it dissipates (``c * m[vrel_index] <= 0``, with ``m[vrel_index]`` its extension
   velocity), else 0 (:func:`dissipative`); then ``|c| <= u_max`` (:func:`clip`). Commands are stored with their instant. With ``ff_mode == 1`` the command
   first gets paper A's upper-level feedforward (:func:`feedforward`
   on the current road sample); with ``carry_error`` the part of the previous command the force
   limit took off (:func:`shortfall`) is added once to the next (paper A Sec. 3, step 6).
2. the command applied at ``k`` is the newest one whose instant ``j`` satisfies
   ``j + delay_steps <= k`` (zero before the first): hold and latency in one rule.
3. ``x <- Ad x + Bu u_applied + Bw w_k``, with ``Ad`` banded (``ad_lower`` sub-, ``ad_upper``
   super-diagonals): the caller steps in real modal coordinates (2x2 blocks, 3 products per state)
   or, when the eigenvectors are ill-conditioned, in real Schur form (upper Hessenberg).

The plant's state here is the shifted state of :func:`chassiskit.ride.discretize.shift_foh`,
which turns the first-order hold in the road (``Bw0 w_k + Bw1 w_{k+1}``) into a one-sample
input, so the kernel needs no look-ahead.

Outputs ``y_k = C x_k + Du u_k + Dw w_k`` are formed per chunk, after its finiteness check, for
the rows ``out.rows`` of ``Y`` (:class:`Outputs`; the caller fills rows that are the applied forces alone).
Non-finite states stop the run; the wrapper raises :class:`~chassiskit.errors.SimulationError`.
"""

from __future__ import annotations

import hashlib
import inspect
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np
from numba.extending import overload, register_jitable

from .allocation import upper_level, upper_level_py

_CHUNK = 4096
_FASTMATH = {"reassoc", "contract", "arcp"}  # no 'nnan'/'ninf': the divergence check must survive


class Plant(NamedTuple):
    """The discrete plant in step coordinates: ``x+ = Ad x + Bu u + Bw w_k`` (matrices transposed)."""

    AdT: np.ndarray  # Ad.T, banded: ad_lower sub-, ad_upper super-diagonals of Ad
    ad_lower: int
    ad_upper: int
    BuT: np.ndarray
    BwT: np.ndarray


class Law(NamedTuple):
    """A control law as the kernels run it (:func:`chassiskit.ride.simulate.law_arrays` describes each field)."""

    CmT: np.ndarray
    DmuT: np.ndarray
    DmwT: np.ndarray
    B: tuple
    LxT: np.ndarray
    LmT: np.ndarray
    TT: np.ndarray
    ctrl_every: int
    passive_mask: np.ndarray
    vrel_index: np.ndarray
    ff_mode: int
    ffP: np.ndarray
    carry_error: bool
    guard_index: np.ndarray
    guard_par: np.ndarray


class Actuators(NamedTuple):
    """What the actuators do with a command: limit it to ``|u| <= u_max`` [N] and apply it ``delay_steps`` later."""

    u_max: np.ndarray
    delay_steps: int


class Outputs(NamedTuple):
    """The output rows the single kernel forms, ``Y[:, rows] = C x + Du u + Dw w`` (matrices transposed)."""

    CT: np.ndarray
    DuT: np.ndarray
    DwT: np.ndarray
    rows: np.ndarray


_COMPILED_AS: dict = {}  # twin -> the function numba compiles in its place (read by _compiled_sources)


def twin(compiled, **jit_options):
    """Declare the decorated plain function the NumPy twin of ``compiled``: the interpreter runs the
    decorated body, and wherever compiled code calls it numba compiles ``compiled`` (a plain Python
    function, with ``jit_options`` such as ``fastmath``) in its place."""
    def wrap(fn):
        overload(fn, jit_options=jit_options, strict=False)(lambda *args: compiled)
        _COMPILED_AS[fn] = compiled
        return fn
    return wrap


def _compiled_sources(fn) -> list:
    """The source files of every function of this package that compiled ``fn`` runs, ``fn``'s own first."""
    seen, files, todo = set(), [], [fn]
    while todo:
        f = todo.pop()
        f = getattr(f, "py_func", f)  # a numba dispatcher: its Python function
        if f in seen or not inspect.isfunction(f) or not f.__module__.startswith("chassiskit."):
            continue
        seen.add(f)
        path = inspect.getfile(f)
        if path not in files:
            files.append(path)
        todo += [f.__globals__[n] for n in f.__code__.co_names if n in f.__globals__]
        if f in _COMPILED_AS:
            todo.append(_COMPILED_AS[f])
    return files


def sources_digest(fn) -> str:
    """sha256 of the source files compiled ``fn`` runs (:func:`_compiled_sources`)."""
    h = hashlib.sha256()
    for path in _compiled_sources(fn):
        h.update(Path(path).read_bytes())
    return h.hexdigest()


def cached(fn):
    """``numba.njit(cache=True)`` of ``fn``, whose cache is flushed when a file it runs code from changes.

    Numba checks only ``fn``'s own file; the digest of the others (:func:`sources_digest`) is kept
    beside numba's cache of ``fn``, and a different one empties that cache (numba's own flush), so
    the next call compiles. Skipped quietly where the cache folder is read-only (an installed
    package, whose sources do not change).
    """
    dispatcher = numba.njit(cache=True)(fn)
    cache = getattr(dispatcher, "_cache", None)
    if cache is not None and len(_compiled_sources(fn)) > 1:
        try:
            stamp = Path(cache.cache_path) / f"{fn.__module__}.{fn.__qualname__}.sources.sha256"
            digest = sources_digest(fn)
            if not (stamp.is_file() and stamp.read_text() == digest):
                stamp.parent.mkdir(parents=True, exist_ok=True)
                cache.flush()
                stamp.write_text(digest)
        except OSError:
            pass
    return dispatcher


def _gemv_loops(out, AT, x):  # out += A @ x, with AT = A.T (column-by-column axpy: contiguous inner loop)
    n_in, n_out = AT.shape
    for j in range(n_in):
        xj = x[j]
        if xj != 0.0:
            for i in range(n_out):
                out[i] += AT[j, i] * xj


@twin(_gemv_loops, fastmath=_FASTMATH)
def gemv(out, AT, x):
    """``out += A @ x`` with ``AT = A.T`` (compiled: column-by-column axpy, a contiguous inner loop)."""
    out += x @ AT


@twin(_gemv_loops, fastmath={"contract"})
def gemv_ordered(out, AT, x):
    """:func:`gemv` with each ``out[i]`` summed in ascending ``j``, one fused multiply-add per term (compiled)."""
    out += x @ AT


def _gemv_row_loops(out, AT, X, k):  # out += A @ X[k] without making the view X[k]
    n_in, n_out = AT.shape
    for j in range(n_in):
        xj = X[k, j]
        if xj != 0.0:
            for i in range(n_out):
                out[i] += AT[j, i] * xj


@twin(_gemv_row_loops, fastmath=_FASTMATH)
def gemv_row(out, AT, X, k):
    """``out += A @ X[k]`` (compiled: without making the view ``X[k]``)."""
    out += X[k] @ AT

def _gemv_band_loops(out, AT, x, lower, upper):  # out += A @ x for a banded A: A[i, j] = 0 unless j - upper <= i <= j + lower
    n_in, n_out = AT.shape
    for j in range(n_in):
        xj = x[j]
        if xj != 0.0:
            for i in range(max(0, j - upper), min(j + lower + 1, n_out)):
                out[i] += AT[j, i] * xj


@twin(_gemv_band_loops, fastmath=_FASTMATH)
def gemv_band(out, AT, x, lower, upper):
    """``out += A @ x`` for a banded ``A`` (compiled: the band only)."""
    out += x @ AT

def _outputs_loops(Yt, CT, DuT, DwT, Xc, U, W, a, b):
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


@twin(_outputs_loops, fastmath=_FASTMATH)
def outputs(Yt, CT, DuT, DwT, Xc, U, W, a, b):
    """``Yt[:, :m] = C X + Du U' + Dw W'`` for a chunk of ``m = b - a`` steps (``Xc`` one row per state).

    One coefficient at a time along time: long contiguous inner loops, and the zero coefficients
    (most of C: travel and tyre rows touch one or two states) skipped. No BLAS: its threads
    thrash on a loaded 2-core machine.
    """
    m = b - a
    Yt[:, :m] = CT.T @ Xc[:, :m] + DuT.T @ U[a:b].T + DwT.T @ W[a:b].T


@register_jitable
def dissipative(c, semi_active, v):
    """Command ``c``, or 0 for a semi-active actuator that could not make it (``c * v > 0``, ``v`` its
    extension velocity). Shared by this kernel's control cycle and the batched one (:mod:`chassiskit.ride.batch`)."""
    if semi_active and c * v > 0.0:
        return 0.0
    return c


@register_jitable
def clip(c, u_max):
    """``c`` limited to ``|c| <= u_max``. (Scalar in, scalar out: a (force, flag) tuple return cost
    ~15 ns per actuator in numba, more than a local law's arithmetic.)"""
    if c > u_max:
        return u_max
    if c < -u_max:
        return -u_max
    return c


def travel_guard(cmd, meas, guard_index, guard_par):
    """The end-stop guard (:mod:`chassiskit.ride.control.travel_guard`), in place on the commands
    ``cmd``: for each actuator ``i`` with ``k = guard_par[i, 1] > 0``, ``p = m[guard_index[i, 0]] +
    guard_par[i, 2] m[guard_index[i, 1]]`` (travel projected ``lead`` ahead) and, where
    ``e = |p| - guard_par[i, 0] > 0``, ``cmd[i] -= sign(p) k e``. No other command changes."""
    for i in range(guard_par.shape[0]):
        k = guard_par[i, 1]
        if k > 0.0:
            p = meas[guard_index[i, 0]] + guard_par[i, 2] * meas[guard_index[i, 1]]
            e = abs(p) - guard_par[i, 0]
            if e > 0.0:
                if p > 0.0:
                    cmd[i] -= k * e
                else:
                    cmd[i] += k * e


# compiled with its own flags, none, wherever it is called (a register_jitable function takes its caller's:
# the generated laws' cycles contract a*b + c, and fused there the projection rounded differently)
overload(travel_guard, jit_options={"fastmath": False}, strict=False)(lambda *args: travel_guard)


@register_jitable
def shortfall(c, u_max):
    """Paper A Sec. 3 step 6: the part of this cycle's own command ``c`` the force limit takes off, ``c - clip(c)``.

    It is carried into the next command once and never again: the carry is not fed back into
    itself, so it is exactly 0 whenever the command is within the limit and cannot oscillate or
    wind up. (The earlier rule, ``cmd - applied`` with ``applied`` computed from ``cmd + carry``,
    gave ``err_k = -err_(k-1)`` whenever nothing clipped: a carry that flipped sign every cycle
    and never decayed, so one clipped spike started a permanent force oscillation at the
    control rate.) A semi-active actuator's zeroed command is not a shortfall: a damper cannot
    deliver it in the next cycle either.
    """
    return c - clip(c, u_max)

def _blocks_mv_loops(o, B, xc, meas, t, w):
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


@twin(_blocks_mv_loops, fastmath={"contract"})  # fused, never reordered: each sum in ascending column order
def blocks_mv(o, B, xc, meas, t, w):
    """``o = L [xc; meas]`` for ``L`` stored as dense blocks, blocks of one shape evaluated together.

    ``B = (shape, rows, vals, zero_rows)`` (:func:`chassiskit.ride.simulate.law_blocks`, on a law
    ordered by :func:`chassiskit.ride.simulate.grouped`). Group ``g``, ``shape[g] = (nb, nr, ncb,
    nx, s0, m0, ro, vo)``, holds ``nb`` blocks of ``nr`` rows and ``ncb`` columns; column ``j`` of
    block ``b`` is ``xc[s0 + j nb + b]`` for ``j < nx``, else ``meas[m0 + (j - nx) nb + b]``
    (side by side, no gather); its rows ``rows[ro:]`` as (nr, nb), its values ``vals[vo:]`` as
    (ncb, nr, nb). The four quarter cars of one direction thus step as four sums side by side.
    Every row of ``o`` is in one block or in ``zero_rows``. Each ``o[i]`` gets its terms in
    ascending column order, one fused multiply-add each, as :func:`gemv` sums them; the zeros
    outside the blocks add exactly nothing, so the result is the dense product's, bit for bit
    (for finite inputs). ``t`` and ``w`` (the largest group's nr * nb and ncb * nb) are workspace. A dense law (one
    block) runs column by column with unsigned indices (a signed index costs a wrap-around test
    per element and stops the loop vectorising: 5x slower on the centralized law's 42 rows).
    Interpreted: NumPy's dense products, as the batch's twin forms them.
    """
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


def _feedforward_compiled(r, P, ff):
    upper_level(r, P, ff)


@twin(_feedforward_compiled)
def feedforward(r, P, ff):
    """Paper A's upper level on the road sample ``r`` (8,): feedforward forces ``ff`` (8,) [N]
    (:func:`chassiskit.ride.allocation.upper_level`; interpreted: its twin ``upper_level_py``)."""
    upper_level_py(r, P, ff)


@register_jitable
def measure(x, wk, u, meas, CmT, DmuT, DmwT):
    """The law's measurements ``m = Cm x + Dmw w_k + Dmu u`` (the plant's bookkeeping, not the law)."""
    meas[:] = 0.0
    gemv(meas, CmT, x)
    gemv(meas, DmwT, wk)
    gemv(meas, DmuT, u)


@register_jitable
def law_cycle(wk, xc, meas, t, w, o, t8, cmd, ff, err, out, B, TT, u_max, passive_mask, vrel_index, ff_mode, ffP,
              carry_error, guard_index, guard_par):
    """The law itself, measurements in, applied commands out; returns 1 if the force limit clipped.

    ``[c; xc+] = L [xc; m]`` with ``L = [[Cc, Dc], [Ac, Bc]]`` in dense blocks (:func:`blocks_mv`),
    then the upper level's constant allocation ``c <- T c`` when the law has one (``TT = T.T``,
    empty otherwise), paper A's feedforward (``ff_mode == 1``), the end-stop guard
    (:func:`travel_guard`; ``guard_par`` all zero: none), the carried error, the semi-active rule
    and the limit. ``t``, ``w``, ``o``, ``t8`` are workspace.
    """
    nu = out.shape[0]
    nc = xc.shape[0]
    blocks_mv(o, B, xc, meas, t, w)
    for i in range(nu):
        cmd[i] = o[i]
    for i in range(nc):
        xc[i] = o[nu + i]
    if TT.shape[0] > 0:
        for i in range(nu):
            t8[i] = 0.0
        gemv_ordered(t8, TT, cmd)  # not reassociated: the batch and the generated law (lawgen) sum it alike
        for i in range(nu):
            cmd[i] = t8[i]
    if ff_mode == 1:
        feedforward(wk, ffP, ff)
        for i in range(nu):
            cmd[i] += ff[i]
    travel_guard(cmd, meas, guard_index, guard_par)
    s = 0
    for i in range(nu):
        c = cmd[i] + err[i] if carry_error else cmd[i]
        c = dissipative(c, passive_mask[i], meas[vrel_index[i]] if passive_mask[i] else 0.0)
        f = clip(c, u_max[i])
        out[i] = f
        if f != c:
            s = 1
        if carry_error:
            err[i] = shortfall(cmd[i], u_max[i])
    return s


def run(plant: Plant, law: Law, act: Actuators, out: Outputs, W, x0, xc0, Y, U, SAT):
    """Step ``plant`` under ``law`` through the road samples ``W`` (n, 8) from the states ``x0``, ``xc0``.

    Writes the outputs ``Y[:, out.rows]``, the applied forces ``U`` (n, nu) and the saturation
    flags ``SAT`` (n,); returns ``(0, n)``, or ``(1, k)`` when the state went non-finite at step ``k``.
    """
    AdT, ad_lower, ad_upper, BuT, BwT = plant
    CT, DuT, DwT, out_idx = out
    CmT, DmuT, DmwT, B, TT = law.CmT, law.DmuT, law.DmwT, law.B, law.TT
    ctrl_every, delay_steps, u_max = law.ctrl_every, act.delay_steps, act.u_max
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
                measure(x, W[k], u, meas, CmT, DmuT, DmwT)
                sat_hist[j] = law_cycle(W[k], xc, meas, t, w, o, t8, cmd, ff, err, cmd_hist[j], B, TT, u_max,
                                        law.passive_mask, law.vrel_index, law.ff_mode, law.ffP, law.carry_error,
                                        law.guard_index, law.guard_par)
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
                gemv_band(xn, AdT, x, ad_lower, ad_upper)
            if has_ctrl:  # without a law the forces stay zero (U, too)
                for i in range(nu):
                    U[k, i] = u[i]
                gemv(xn, BuT, u)
            gemv_row(xn, BwT, W, k)
            for i in range(nx):
                x[i] = xn[i]
        m = b - a
        for r in range(m):
            for i in range(nx):
                if not np.isfinite(Xc[r, i]):
                    return 1, a + r
        outputs(Yt, CT, DuT, DwT, np.ascontiguousarray(Xc[:m].T), U, W, a, b)
        for r in range(m):
            for i in range(Yt.shape[0]):
                Y[a + r, out_idx[i]] = Yt[i, r]
    return 0, n_steps


#: The compiled kernel (first call compiles; cached on disk) and its twin, the same function interpreted.
run_numba = cached(run)
run_numpy = run
KERNELS = {"numba": run_numba, "numpy": run_numpy}


@cached
def law_cycles(n, wk, meas, nc, B, TT, u_max, passive_mask, vrel_index, ff_mode, ffP, carry_error, guard_index,
               guard_par):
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
        s += law_cycle(wk, xc, meas, t, w, o, t8, cmd, ff, err, out, B, TT, u_max, passive_mask, vrel_index,
                       ff_mode, ffP, carry_error, guard_index, guard_par)
    return s


@cached
def measure_cycles(n, x, wk, u, nm, CmT, DmuT, DmwT):
    """Form the law's measurements from the plant state ``n`` times (the plant's share of a cycle), for timing."""
    meas = np.zeros(nm)
    acc = 0.0
    for _ in range(n):
        measure(x, wk, u, meas, CmT, DmuT, DmwT)
        acc += meas[0]
        x[0] += 1e-300
    return acc


#: :func:`law_cycle` compiled, to call from Python (called from the interpreter, the plain function
#: is the NumPy twin; inside the compiled kernel it is inlined as it is).
law_cycle_compiled = cached(law_cycle)
#: :func:`shortfall` compiled, to call from Python.
shortfall_compiled = cached(shortfall)
