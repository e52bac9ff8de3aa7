"""The compiled stepping kernels: a discrete plant, an optional discrete control law, saturation. Arrays only.

One source, two builds (the pvlib pattern): every function here is plain Python. Called from the
interpreter it is the NumPy twin (:data:`KERNELS` ``"numpy"`` is :func:`run` itself); compiled by
numba it is the fast kernel (``"numba"``). A helper whose compiled form differs from its twin
(the products: loops in the kernel, NumPy's product in the twin) is declared once with
:func:`twin`, both bodies side by side; the others are :func:`numba.extending.register_jitable`.
Tests run both.

Every function the compiled kernels run is in this one file, on purpose: numba's disk cache of a
function is checked against its own source file only, so code it called from another file could
be stale after an edit. ``tests/ride/test_kernel_cache.py`` checks that no compiled code here
calls chassiskit code outside this file.

The kernels' arguments are grouped (:mod:`chassiskit.ride.engine.arrays`), built for both kernels
by :func:`chassiskit.ride.engine.prepare.prepare`.

Per step ``k`` (time ``k dt``) of :func:`run`:

1. at a control instant (``k % ctrl_every == 0``, the ``j``-th): measurement
   ``m = Cm x + Dmw w_k + Dmu u_applied`` (:func:`measure`); then the law (:func:`law_cycle`):
   command ``c = Cc xc + Dc m``; ``xc <- Ac xc + Bc m`` (dense blocks, :func:`blocks_mv`), times
   the law's allocation when it has one; plus the law's road feedforward ``FF[j]`` when it has
   one (evaluated for all control instants before the run: it depends on the road alone); the
   end-stop guard (:func:`travel_guard`); with ``carry_error`` the part of the previous command
   the force limit took off (:func:`shortfall`) added once; a semi-active actuator
   (``passive_mask``) keeps ``c`` only if it dissipates (``c * m[vrel_index] <= 0``), else 0
   (:func:`dissipative`); then ``|c| <= u_max`` (:func:`clip`); with the law's anti-windup the
   part the limit stage took off goes back into its state, ``xc <- xc + Aw (f - c)``
   (:func:`back_calculate`). Commands are stored with their instant.
2. the command applied at ``k`` is the newest one whose instant ``j`` satisfies
   ``j + delay_steps <= k`` (zero before the first): hold and latency in one rule.
3. ``x <- Ad x + Bu u_applied + Bw w_k``, with ``Ad`` banded (``ad_lower`` sub-, ``ad_upper``
   super-diagonals): the caller steps in real modal coordinates (2x2 blocks, 3 products per state)
   or, when the eigenvectors are ill-conditioned, in real Schur form (upper Hessenberg).

The plant's state here is the shifted state of :func:`chassiskit.ride.discretize.shift_foh`,
which turns the first-order hold in the road (``Bw0 w_k + Bw1 w_{k+1}``) into a one-sample
input, so the kernel needs no look-ahead.

Outputs ``y_k = C x_k + Du u_k + Dw w_k`` are formed per chunk, after its finiteness check, for
the rows ``out.rows`` of ``Y`` (the caller fills rows that are the applied forces alone).
Non-finite states stop the run; the caller raises :class:`~chassiskit.errors.SimulationError`.

:func:`run_nonlinear` is :func:`run` for a car with nonlinear elements (damper curves, end stops,
tyre lift-off, actuator dynamics: :mod:`chassiskit.ride.nonlinear`): the same exact linear step plus
twelve element forces evaluated from the state each step and held over it; a linear car never
enters it, so its results are :func:`run`'s, bit for bit.

:func:`run_batch` steps many runs of one plant and law at once, the states of ``R`` runs the
columns of one array (nx, R), every loop of a step along the runs:

- the plant update is the single kernel's arithmetic, element by element: the tridiagonal
  modal ``Ad`` product unfused, then the ``Bu u`` and ``Bw w`` terms one fused multiply-add
  each in the same order (:func:`_madd`), so every run's state trajectory is the single run's,
  bit for bit;
- at a control instant every run goes through the single kernel's control cycle with every
  product summed term by term in its order, so the forces are the single run's bit for bit
  too. That matters: a semi-active actuator switches on the sign of a velocity that is zero to
  rounding at the equilibrium start, where a different order of sums could flip the switch;
- the outputs of a step are one small BLAS product for all runs, ``y = [C, Du, Dw] @ [x; u; w]``
  (its rounding is BLAS's: in the tests the same as the single kernel's to the last bit, but not
  promised), buffered per chunk of steps and written run-major.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numba
import numpy as np
from numba.extending import overload, register_jitable

from .arrays import Actuators, BatchOutputs, Elements, Law, Outputs, Plant  # noqa: F401 (annotations)

_CHUNK = 4096
_COLUMNS = 2048  # steps x runs per chunk of the batch: its [x; u; w] and output buffers (~1 MB) stay in the L2 cache
_FASTMATH = {"reassoc", "contract", "arcp"}  # no 'nnan'/'ninf': the divergence check must survive

#: twin -> the function numba compiles in its place (read by tests/ride/test_kernel_cache.py).
COMPILED_AS: dict = {}


def twin(compiled, **jit_options):
    """Declare the decorated plain function the NumPy twin of ``compiled``: the interpreter runs the
    decorated body, and wherever compiled code calls it numba compiles ``compiled`` (a plain Python
    function, with ``jit_options`` such as ``fastmath``) in its place."""
    def wrap(fn):
        overload(fn, jit_options=jit_options, strict=False)(lambda *args: compiled)
        COMPILED_AS[fn] = compiled
        return fn
    return wrap


def source_digest() -> str:
    """sha256 of this file: code generated against the kernels' helpers (:mod:`chassiskit.ride.codegen.lawgen`)
    names it, so a change here is a new generated file."""
    return hashlib.sha256(Path(__file__).read_bytes()).hexdigest()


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
    extension velocity). Shared by the single and the batched control cycle."""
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
    """The end-stop guard (:class:`chassiskit.ride.law.TravelGuard`), in place on the commands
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
    wind up. (The rule ``cmd - applied``, with ``applied`` computed from ``cmd + carry``, gives
    ``err_k = -err_(k-1)`` whenever nothing clips: a carry that flips sign every cycle and never
    decays, so one clipped spike starts a permanent force oscillation at the control rate.)
    A semi-active actuator's zeroed command is not a shortfall: a damper cannot deliver it in the
    next cycle either.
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

    ``B = (shape, rows, vals, zero_rows)`` (:func:`chassiskit.ride.law.law_blocks`, on a law
    ordered by :func:`chassiskit.ride.law.grouped`). Group ``g``, ``shape[g] = (nb, nr, ncb,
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


@register_jitable
def measure(x, wk, u, meas, CmT, DmuT, DmwT):
    """The law's measurements ``m = Cm x + Dmw w_k + Dmu u`` (the plant's bookkeeping, not the law)."""
    meas[:] = 0.0
    gemv(meas, CmT, x)
    gemv(meas, DmwT, wk)
    gemv(meas, DmuT, u)


@register_jitable
def back_calculate(xc, AwT, cmd, out, d):
    """Anti-windup (:attr:`chassiskit.ride.law.DiscreteLaw.anti_windup`), in place on the law's next
    state ``xc``: ``d = out - cmd`` (the force applied less the command that entered the limit stage),
    ``xc += Aw d`` (``AwT = Aw.T``) summed as :func:`gemv_ordered` sums it, term by term in ascending
    actuator order, a zero ``d`` skipped: where nothing limits, ``xc`` is left as it was, bit for bit.
    ``d`` is workspace."""
    for i in range(out.shape[0]):
        d[i] = out[i] - cmd[i]
    gemv_ordered(xc, AwT, d)


@register_jitable
def law_cycle(xc, meas, t, w, o, t8, cmd, FF, j, err, out, B, TT, u_max, passive_mask, vrel_index, carry_error,
              guard_index, guard_par, AwT):
    """The law itself, measurements in, applied commands out; returns 1 if the force limit clipped.

    ``[c; xc+] = L [xc; m]`` with ``L = [[Cc, Dc], [Ac, Bc]]`` in dense blocks (:func:`blocks_mv`),
    then the upper level's constant allocation ``c <- T c`` when the law has one (``TT = T.T``,
    empty otherwise), the road feedforward of this control instant ``FF[j]`` (``FF`` empty: none), the end-stop guard
    (:func:`travel_guard`; ``guard_par`` all zero: none), the carried error, the semi-active rule
    and the limit, then the anti-windup (:func:`back_calculate`; ``AwT`` empty: none). ``t``, ``w``,
    ``o``, ``t8`` are workspace.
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
    if FF.shape[0] > 0:
        for i in range(nu):
            cmd[i] += FF[j, i]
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
    if AwT.shape[0] > 0:
        back_calculate(xc, AwT, cmd, out, t8)
    return s


def run(plant: Plant, law: Law, act: Actuators, out: Outputs, W, FF, x0, xc0, Y, U, SAT):
    """Step ``plant`` under ``law`` through the road samples ``W`` (n, 8) from the states ``x0``, ``xc0``.

    ``FF`` (n_ctrl, nu) is the law's road feedforward at each control instant [N], or (0, nu): none.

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
                sat_hist[j] = law_cycle(xc, meas, t, w, o, t8, cmd, FF, j, err, cmd_hist[j], B, TT, u_max,
                                        law.passive_mask, law.vrel_index, law.carry_error, law.guard_index,
                                        law.guard_par, law.AwT)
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
KERNELS = {"numba": numba.njit(cache=True)(run), "numpy": run}


@register_jitable
def signal(Sn, sn_lo, sn_hi, Dnw, r, x, W, k):
    """Signal ``r`` of the nonlinear elements at step ``k`` alone: its nonzero states, then the road (:class:`~.arrays.Elements`)."""
    s = 0.0
    for j in range(sn_lo[r], sn_hi[r]):
        s += Sn[r, j] * x[j]
    for j in range(W.shape[1]):
        s += Dnw[r, j] * W[k, j]
    return s


@register_jitable
def actuator_step(c, ua, lag, rate_step):
    """One step of an actuator's force ``ua`` toward its command ``c``: the first-order lag's exact step
    for a held command (``lag = exp(-2 pi f_a dt)``; 0: none), at most ``rate_step`` [N]. Returns
    ``(applied, next)``: the force held over the step (the mean of its ends) and the force at its end."""
    du = (c - ua) * (1.0 - lag)
    if du > rate_step:
        du = rate_step
    elif du < -rate_step:
        du = -rate_step
    return ua + 0.5 * du, ua + du


def run_nonlinear(plant: Plant, law: Law, act: Actuators, out: Outputs, el: Elements, W, FF, x0, xc0, Y, UG, SAT, EV, XS):
    """:func:`run` with the car's nonlinear elements (:class:`~.arrays.Elements`): per step ``k``, the
    signals ``sig = Sn x + Dnw w_k`` and the forces ``g`` (:mod:`chassiskit.ride.nonlinear`; returns
    ``(2 + i, k)`` when corner ``i``'s end stop is stiffer than the step holds) first; at a control
    instant the measurement adds ``Dmn g``; the command applied goes through the actuator's lag and rate
    limit (:func:`actuator_step`) when the car has them; ``x <- Ad x + Bu u + Bn g + Bw w_k``. Only the
    signals and forces the car's elements use are formed (a damper curve alone: four velocities a step).

    ``UG`` (n, nu + 12) receives the applied forces then ``g`` (the outputs are ``C x + [Du, Dn] [u; g] +
    Dw w``, ``out.DuT`` holding both); ``EV`` (n,) the event bits; ``XS`` (n, nx) the states, when it
    has rows. Returns ``(0, n)``, ``(1, k)`` for a non-finite state at step ``k``, or ``(2 + i, k)``
    when corner ``i``'s end stop got stiffer than the step holds at step ``k``.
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
    ng = el.BnT.shape[0]
    keep = XS.shape[0] > 0
    has_ctrl = nu > 0 and (nm > 0 or nc > 0)
    n_ctrl = (n_steps + ctrl_every - 1) // ctrl_every if has_ctrl else 0
    cmd_hist = np.zeros((n_ctrl, nu))
    sat_hist = np.zeros(n_ctrl, dtype=np.uint8)
    x = x0.copy()
    xn = np.zeros(nx)
    xc = xc0.copy()
    o = np.zeros(nu + nc)
    t = np.zeros(B[1].shape[0])
    w = np.zeros(B[1].shape[0] + nc + nm)
    t8 = np.zeros(nu)
    meas = np.zeros(nm)
    cmd = np.zeros(nu)
    err = np.zeros(nu)
    u = np.zeros(nu)
    c_now = np.zeros(nu)  # the command in force
    ua = np.zeros(nu)  # the actuators' forces (with their dynamics)
    sig = np.zeros(el.Sn.shape[0])
    g = np.zeros(ng)
    Xc = np.zeros((_CHUNK, nx))
    tridiag = ad_lower == 1 and ad_upper == 1 and nx >= 2
    dg = np.zeros(nx)
    sp = np.zeros(nx)
    sb = np.zeros(nx)
    for i in range(nx):
        dg[i] = AdT[i, i]
        if i + 1 < nx:
            sp[i] = AdT[i + 1, i]
        if i > 0:
            sb[i] = AdT[i - 1, i]
    Yt = np.zeros((out_idx.shape[0], _CHUNK))
    has_susp, has_lift = el.has_susp, el.has_lift
    kinds, SnT, DnwT, s_lo, s_hi, nw = el.kinds, el.SnT, el.DnwT, el.s_lo, el.s_hi, el.DnwT.shape[0]
    BnT, bn_lo, bn_hi = el.BnT, el.bn_lo, el.bn_hi
    curve_v, curve_f, curve_s, curve_n, damping_lin = el.curve_v, el.curve_f, el.curve_s, el.curve_n, el.damping_lin
    stops, static_defl, tire_kz, tire_ky, k_max = el.stops, el.static_defl, el.tire_kz, el.tire_ky, el.k_max
    for a in range(0, n_steps, _CHUNK):
        b = min(a + _CHUNK, n_steps)
        for k in range(a, b):
            # the signals, four corners of one kind side by side: four sums in registers (a loop over all sixteen kept
            # them in memory, 2x slower); written out here, as the forces below: a helper's arrays were
            # reference-counted on every call (even inlined), +0.1 us a step each
            for kind in range(4):
                if not kinds[kind]:
                    continue
                q = 4 * kind
                a0 = 0.0
                a1 = 0.0
                a2 = 0.0
                a3 = 0.0
                for j in range(s_lo, s_hi):
                    xj = x[j]
                    a0 += SnT[j, q] * xj
                    a1 += SnT[j, q + 1] * xj
                    a2 += SnT[j, q + 2] * xj
                    a3 += SnT[j, q + 3] * xj
                for j in range(nw):
                    wj = W[k, j]
                    a0 += DnwT[j, q] * wj
                    a1 += DnwT[j, q + 1] * wj
                    a2 += DnwT[j, q + 2] * wj
                    a3 += DnwT[j, q + 3] * wj
                sig[q] = a0
                sig[q + 1] = a1
                sig[q + 2] = a2
                sig[q + 3] = a3
            # the element forces (chassiskit.ride.nonlinear)
            ev = 0
            for i in range(4 if has_susp else 0):
                d = sig[i]
                f = 0.0
                n = curve_n[i]
                if n > 0:  # the curve's force in place of the linear damper's
                    v = sig[4 + i]
                    q = 0
                    while q < n - 2 and v > curve_v[i, q + 1]:
                        q += 1
                    f -= curve_f[i, q] + curve_s[i, q] * (v - curve_v[i, q]) - damping_lin[i] * v
                p = d + stops[i, 0]  # bump: d < -s_b
                if p < 0.0:
                    ev |= 2
                    if stops[i, 1] + 3.0 * stops[i, 2] * p * p > k_max[i]:
                        return 2 + i, k
                    f -= stops[i, 1] * p + stops[i, 2] * p * p * p
                p = d - stops[i, 3]  # rebound: d > s_r
                if p > 0.0:
                    ev |= 2
                    if stops[i, 4] + 3.0 * stops[i, 5] * p * p > k_max[i]:
                        return 2 + i, k
                    f -= stops[i, 4] * p + stops[i, 5] * p * p * p
                g[i] = f
            for i in range(4 if has_lift else 0):
                e = sig[8 + i] - static_defl[i]
                if e > 0.0:  # off the ground: the tyre's linear force and its static load cancelled
                    ev |= 1
                    g[4 + i] = tire_kz[i] * e
                    g[8 + i] = tire_ky[i] * signal(el.Sn, el.sn_lo, el.sn_hi, el.Dnw, 12 + i, x, W, k)
                else:
                    g[4 + i] = 0.0
                    g[8 + i] = 0.0
            EV[k] = ev
            if has_ctrl and k % ctrl_every == 0:
                j = k // ctrl_every
                measure(x, W[k], u, meas, CmT, DmuT, DmwT)
                if el.has_dmn:
                    gemv(meas, el.DmnT, g)
                sat_hist[j] = law_cycle(xc, meas, t, w, o, t8, cmd, FF, j, err, cmd_hist[j], B, TT, u_max,
                                        law.passive_mask, law.vrel_index, law.carry_error, law.guard_index,
                                        law.guard_par, law.AwT)
            if has_ctrl and k >= delay_steps:
                j = (k - delay_steps) // ctrl_every
                for i in range(nu):
                    c_now[i] = cmd_hist[j, i]
                SAT[k] = sat_hist[j]
            if has_ctrl:
                for i in range(nu):
                    if el.actuator_dynamics:
                        u[i], ua[i] = actuator_step(c_now[i], ua[i], el.lag, el.rate_step)
                    else:
                        u[i] = c_now[i]
            for i in range(nx):
                Xc[k - a, i] = x[i]
                xn[i] = 0.0
            if keep:
                for i in range(nx):
                    XS[k, i] = x[i]
            if tridiag:
                xn[0] = dg[0] * x[0] + sp[0] * x[1]
                for i in range(1, nx - 1):
                    xn[i] = sb[i] * x[i - 1] + dg[i] * x[i] + sp[i] * x[i + 1]
                xn[nx - 1] = sb[nx - 1] * x[nx - 2] + dg[nx - 1] * x[nx - 1]
            else:
                gemv_band(xn, AdT, x, ad_lower, ad_upper)
            if has_ctrl:
                for i in range(nu):
                    UG[k, i] = u[i]
                gemv(xn, BuT, u)
            for i in range(ng):
                UG[k, nu + i] = g[i]
            for c in range(ng):  # xn += Bn g, each nonzero force over its column's nonzero rows
                gc = g[c]
                if gc != 0.0:
                    for i in range(bn_lo[c], bn_hi[c]):
                        xn[i] += BnT[c, i] * gc
            gemv_row(xn, BwT, W, k)
            for i in range(nx):
                x[i] = xn[i]
        m = b - a
        for r in range(m):
            for i in range(nx):
                if not np.isfinite(Xc[r, i]):
                    return 1, a + r
        outputs(Yt, CT, DuT, DwT, np.ascontiguousarray(Xc[:m].T), UG, W, a, b)
        for r in range(m):
            for i in range(Yt.shape[0]):
                Y[a + r, out_idx[i]] = Yt[i, r]
    return 0, n_steps


#: The nonlinear car's kernel, compiled (first call compiles; cached on disk), and its twin.
NONLINEAR_KERNELS = {"numba": numba.njit(cache=True)(run_nonlinear), "numpy": run_nonlinear}


def _gemm_loops(out, AT, X):  # out += A @ X with AT = A.T (n_in, n_out), X (n_in, R): each entry summed as gemv sums it
    n_in, n_out = AT.shape
    runs = X.shape[1]
    for j in range(n_in):  # j ascending, one fused multiply-add per term: the single kernel's sequence, bit for bit
        for i in range(n_out):
            a = AT[j, i]
            if a != 0.0:
                for r in range(runs):
                    out[i, r] += a * X[j, r]


@twin(_gemm_loops, fastmath=_FASTMATH)
def _gemm(out, AT, X):
    for r in range(X.shape[1]):  # the single twin's vector-matrix product, run by run: the same rounding
        out[:, r] += np.ascontiguousarray(X[:, r]) @ AT


def _madd_loops(out, AT, X):
    n_in, n_out = AT.shape
    runs = X.shape[1]
    j = 0
    while j + 4 <= n_in:
        for i in range(n_out):
            a0 = AT[j, i]
            a1 = AT[j + 1, i]
            a2 = AT[j + 2, i]
            a3 = AT[j + 3, i]
            if a0 == 0.0 and a1 == 0.0 and a2 == 0.0 and a3 == 0.0:  # adds exactly nothing (the uncoupled blocks)
                continue
            for r in range(runs):
                out[i, r] = out[i, r] + a0 * X[j, r] + a1 * X[j + 1, r] + a2 * X[j + 2, r] + a3 * X[j + 3, r]
        j += 4
    while j < n_in:
        for i in range(n_out):
            a0 = AT[j, i]
            if a0 == 0.0:
                continue
            for r in range(runs):
                out[i, r] = out[i, r] + a0 * X[j, r]
        j += 1


@twin(_madd_loops, fastmath={"contract"})  # fused, not reordered: each term one FMA, j ascending
def _madd(out, AT, X):
    """``out += A @ X`` (``AT = A.T``, X (n_in, R)) summed as gemv sums it, term by term in j
    order, one fused multiply-add each; four terms per pass over ``out`` (the loads and stores of
    ``out`` are what a term-per-pass loop spends its time on)."""
    _gemm(out, AT, X)


def _gemm_band_loops(out, AT, X, lower, upper):  # out = A @ X for a banded A, as gemv_band sums it
    n_in, n_out = AT.shape
    runs = X.shape[1]
    out[:, :] = 0.0
    for j in range(n_in):
        for i in range(max(0, j - upper), min(j + lower + 1, n_out)):
            a = AT[j, i]
            if a != 0.0:
                for r in range(runs):
                    out[i, r] += a * X[j, r]


@twin(_gemm_band_loops, fastmath=_FASTMATH)
def _gemm_band(out, AT, X, lower, upper):
    out[...] = 0.0
    _gemm(out, AT, X)


def _tridiag_loops(Xn, X, dg, sp, sb):  # Xn = A @ X for a tridiagonal A (diagonal dg, super- sp, sub-diagonal sb)
    nx, runs = X.shape
    for r in range(runs):
        Xn[0, r] = dg[0] * X[0, r] + sp[0] * X[1, r]
    for i in range(1, nx - 1):
        for r in range(runs):
            Xn[i, r] = sb[i] * X[i - 1, r] + dg[i] * X[i, r] + sp[i] * X[i + 1, r]
    for r in range(runs):
        Xn[nx - 1, r] = sb[nx - 1] * X[nx - 2, r] + dg[nx - 1] * X[nx - 1, r]


@twin(_tridiag_loops)  # no fastmath: run's tridiagonal update (not contracted), bit for bit
def _tridiag(Xn, X, dg, sp, sb):  # interpreted: elementwise, not contracted, the single twin's loop
    Xn[0] = dg[0] * X[0] + sp[0] * X[1]
    Xn[1:-1] = sb[1:-1, None] * X[:-2] + dg[1:-1, None] * X[1:-1] + sp[1:-1, None] * X[2:]
    Xn[-1] = sb[-1] * X[-2] + dg[-1] * X[-1]


@register_jitable
def _guard(cmd, meas, guard_index, guard_par):
    # travel_guard on each run's commands cmd[:, r] from its measurements meas[:, r], in place
    for r in range(cmd.shape[1]):
        travel_guard(cmd[:, r], meas[:, r], guard_index, guard_par)


def _limit_loops(cmd, meas, err, passive_mask, vrel_index, u_max, carry_error, out_cmd, out_sat):
    # the end of law_cycle, per run: carried error, semi-active rule, limit; returns nothing,
    # writes the applied commands ``out_cmd`` (nu, R) and saturation flags ``out_sat`` (R,)
    nu, runs = cmd.shape
    for r in range(runs):
        s = 0
        m_r = meas[:, r]
        for i in range(nu):
            c = cmd[i, r] + err[i, r] if carry_error else cmd[i, r]
            c = dissipative(c, passive_mask[i], m_r[vrel_index[i]] if passive_mask[i] else 0.0)
            f = clip(c, u_max[i])
            out_cmd[i, r] = f
            if f != c:
                s = 1
            if carry_error:
                err[i, r] = shortfall(cmd[i, r], u_max[i])
        out_sat[r] = s


@twin(_limit_loops)
def _limit(cmd, meas, err, passive_mask, vrel_index, u_max, carry_error, out_cmd, out_sat):
    c = cmd + err if carry_error else cmd.copy()
    if passive_mask.any():
        c[passive_mask[:, None] & (c * meas[vrel_index] > 0.0)] = 0.0
    hi = c > u_max[:, None]
    lo = c < -u_max[:, None]
    c = np.where(hi, u_max[:, None], np.where(lo, -u_max[:, None], c))
    out_cmd[...] = c
    out_sat[...] = (hi | lo).any(axis=0)
    if carry_error:  # shortfall, elementwise
        err[...] = cmd - np.clip(cmd, -u_max[:, None], u_max[:, None])


def _feedforward_loops(cmd, FF, j):
    # the law's road feedforward of control instant j, added to each run's command
    for r in range(cmd.shape[1]):
        for i in range(cmd.shape[0]):
            cmd[i, r] += FF[r, j, i]


@twin(_feedforward_loops)
def _feedforward(cmd, FF, j):
    cmd += FF[:, j].T


def _load_roads_loops(Z, row, ZR, YR, a, b):
    # Z[q, row + i, r] = [zr; yr] of run r at step a + q: the chunk's road samples of every run
    nz = ZR[0].shape[1]
    for r in range(len(ZR)):
        zr = ZR[r]
        yr = YR[r]
        for q in range(b - a):
            for i in range(nz):
                Z[q, row + i, r] = zr[a + q, i]
            for i in range(yr.shape[1]):
                Z[q, row + nz + i, r] = yr[a + q, i]


@twin(_load_roads_loops)
def _load_roads(Z, row, ZR, YR, a, b):
    nz = ZR[0].shape[1]
    Z[: b - a, row:row + nz] = np.stack([zr[a:b] for zr in ZR], axis=2)
    Z[: b - a, row + nz:row + nz + YR[0].shape[1]] = np.stack([yr[a:b] for yr in YR], axis=2)


def _copy_z_loops(dst, Z, q, row):  # dst[i, r] = Z[q, row + i, r]
    for i in range(dst.shape[0]):
        for r in range(dst.shape[1]):
            dst[i, r] = Z[q, row + i, r]


@twin(_copy_z_loops)
def _copy_z(dst, Z, q, row):
    dst[...] = Z[q, row:row + dst.shape[0]]


def _copy_to_z_loops(Z, q, row, src):  # Z[q, row + i, r] = src[i, r]
    for i in range(src.shape[0]):
        for r in range(src.shape[1]):
            Z[q, row + i, r] = src[i, r]


@twin(_copy_to_z_loops)
def _copy_to_z(Z, q, row, src):
    Z[q, row:row + src.shape[0]] = src


def _check_loops(Z, nx, m, a, X, failed_at):
    for r in range(X.shape[1]):
        if failed_at[r] >= 0:
            continue
        ok = True
        for i in range(nx):
            if not np.isfinite(X[i, r]):
                ok = False
        if ok:
            continue
        for q in range(m):
            for i in range(nx):
                if not np.isfinite(Z[q, i, r]):
                    failed_at[r] = a + q
                    break
            if failed_at[r] >= 0:
                break


@twin(_check_loops)
def _check(Z, nx, m, a, X, failed_at):
    """Mark each live run whose state went non-finite in this chunk with its first such step.

    ``Z[q, :nx]`` are the states x_(a+q), ``X`` the state after the chunk. A non-finite state stays
    non-finite (``Ad`` is invertible, so every state feeds some next state), so only runs whose ``X``
    is non-finite are searched; a run diverging at the chunk's last step is found in the next chunk.
    Runs never mix (each is its own column), so a diverging run disturbs no other.
    """
    for r in np.flatnonzero(~np.isfinite(X).all(axis=0) & (failed_at < 0)):
        bad = ~np.isfinite(Z[:m, :nx, r]).all(axis=1)
        if bad.any():
            failed_at[r] = a + int(np.argmax(bad))


def _flush_loops(Yb, row, Y, cols, a, b):  # Y[r, a + q, cols[i]] = Yb[q, row + i, r]: chunk buffer -> run-major result
    for r in range(Y.shape[0]):  # each run's rows written in order (Yb, read across, is L2-resident)
        for q in range(b - a):
            for i in range(cols.shape[0]):
                Y[r, a + q, cols[i]] = Yb[q, row + i, r]


@twin(_flush_loops)
def _flush(Yb, row, Y, cols, a, b):
    Y[:, a:b, cols] = Yb[: b - a, row:row + cols.size].transpose(2, 0, 1)


def run_batch(plant: Plant, law: Law, act: Actuators, out: BatchOutputs, ZR, YR, FF, X0, Y, U, SAT, failed_at):
    """Step every run ``r`` through all samples of its road, ``w = [ZR[r], YR[r]]`` (n, 4 + 4).

    The plant and the law are the single kernel's (:func:`run`), run by
    run and bit for bit, from the same :func:`chassiskit.ride.engine.prepare.prepare`; ``X0`` (nx, R)
    the initial shifted states in step coordinates. The law acts when the single kernel's would
    (``nu_s`` forces, else 0 and ``u`` stays 0). ``Z`` (m, rows, R) keeps ``[x; u; w]`` of every
    run for the ``m`` steps of a chunk; the outputs of step ``q`` are ``out.M @ Z[q]`` (columns
    for ``x``, the ``nu_s`` forces, ``w``). ``Y[r, k]``, ``U[r, k]``, ``SAT[r, k]`` receive the
    outputs, applied forces and saturation flags; ``failed_at[r]`` (initially -1) the step at
    which run ``r`` diverged (its later values are meaningless).
    """
    AdT, ad_lower, ad_upper, BuT, BwT = plant
    Mo, y_cols = out
    CmT, DmuT, DmwT, LxT, LmT, TT = law.CmT, law.DmuT, law.DmwT, law.LxT, law.LmT, law.TT
    ctrl_every, delay_steps, u_max = law.ctrl_every, act.delay_steps, act.u_max
    n_steps = ZR[0].shape[0]
    nx, runs = X0.shape
    nu = BuT.shape[0]
    nw = ZR[0].shape[1] + YR[0].shape[1]
    nm = CmT.shape[1]
    nc = LxT.shape[0]
    has_ctrl = nu > 0 and (nm > 0 or nc > 0)  # as run decides it
    has_guard = law.guard_par.shape[0] > 0 and law.guard_par[:, 1].max() > 0.0
    nu_s = nu if has_ctrl else 0
    n_ctrl = (n_steps + ctrl_every - 1) // ctrl_every if has_ctrl else 0
    cmd_hist = np.zeros((n_ctrl, nu, runs))
    sat_hist = np.zeros((n_ctrl, runs), dtype=np.uint8)
    XC = np.zeros((nc, runs))  # the controller states and carried errors (the cycle's persistent state)
    ERR = np.zeros((nu, runs))
    o = np.zeros((nu + nc, runs))  # [c; xc+] = [[Cc, Dc], [Ac, Bc]] [xc; m], as law_cycle forms it
    t8 = np.zeros((nu, runs))
    meas = np.zeros((nm, runs))
    cmd = np.zeros((nu, runs))
    X = X0.copy()  # x_k of every run, and x_(k+1) being formed
    Xn = np.zeros((nx, runs))
    w = np.zeros((nw, runs))  # w_k
    u = np.zeros((nu_s, runs))  # the force applied
    tridiag = ad_lower == 1 and ad_upper == 1 and nx >= 2
    dg = np.zeros(nx)
    sp = np.zeros(nx)
    sb = np.zeros(nx)
    for i in range(nx):  # A[i, i], A[i, i + 1], A[i, i - 1] from AdT = A.T, as run reads them
        dg[i] = AdT[i, i]
        if i + 1 < nx:
            sp[i] = AdT[i + 1, i]
        if i > 0:
            sb[i] = AdT[i - 1, i]
    m = max(1, min(n_steps, _COLUMNS // runs))  # steps per chunk
    u_cols = np.arange(nu)
    Z = np.zeros((m, nx + nu_s + nw, runs))  # [x; u; w] of every run, step by step through the chunk
    Yb = np.zeros((m, Mo.shape[0], runs))  # their outputs
    for a in range(0, n_steps, m):
        b = min(a + m, n_steps)
        _load_roads(Z, nx + nu_s, ZR, YR, a, b)
        for k in range(a, b):
            q = k - a
            _copy_to_z(Z, q, 0, X)
            _copy_z(w, Z, q, nx + nu_s)
            if has_ctrl and k % ctrl_every == 0:  # measure and law_cycle, all runs at once
                j = k // ctrl_every
                meas[:, :] = 0.0
                _gemm(meas, CmT, X)
                _gemm(meas, DmwT, w)
                _gemm(meas, DmuT, u)  # the force applied so far
                o[:, :] = 0.0
                _gemm(o, LxT, XC)
                _gemm(o, LmT, meas)
                cmd[:, :] = o[:nu]
                XC[:, :] = o[nu:]
                if TT.shape[0] > 0:  # the law's allocation c <- T c, as law_cycle applies it
                    t8[:, :] = 0.0
                    _madd(t8, TT, cmd)  # ordered fused sums, as gemv_ordered
                    cmd[:, :] = t8
                if FF.shape[1] > 0:
                    _feedforward(cmd, FF, j)
                if has_guard:
                    _guard(cmd, meas, law.guard_index, law.guard_par)
                _limit(cmd, meas, ERR, law.passive_mask, law.vrel_index, u_max, law.carry_error, cmd_hist[j], sat_hist[j])
                if law.AwT.shape[0] > 0:  # anti-windup, as back_calculate: d = f - c, XC += Aw d (ordered sums)
                    t8[:, :] = cmd_hist[j] - cmd
                    _madd(XC, law.AwT, t8)
            if has_ctrl:
                if k >= delay_steps:
                    j = (k - delay_steps) // ctrl_every
                    u[:, :] = cmd_hist[j]
                    SAT[:, k] = sat_hist[j]
                _copy_to_z(Z, q, nx, u)
            np.dot(Mo, Z[q], Yb[q])  # y_k of every run: one small BLAS product (cache-resident, one thread)
            if tridiag:  # x+ = Ad x + Bu u + Bw w, in run's order
                _tridiag(Xn, X, dg, sp, sb)
            else:
                _gemm_band(Xn, AdT, X, ad_lower, ad_upper)
            if has_ctrl:
                _madd(Xn, BuT, u)
            _madd(Xn, BwT, w)
            X, Xn = Xn, X
        _check(Z, nx, b - a, a, X, failed_at)
        _flush(Yb, 0, Y, y_cols, a, b)
        if has_ctrl:  # without a law the forces stay all zeros (and untouched)
            _flush(Z, nx, U, u_cols, a, b)


#: The batched kernel, compiled (first call compiles; cached on disk), and its twin, the same function interpreted.
BATCH_KERNELS = {"numba": numba.njit(cache=True)(run_batch), "numpy": run_batch}


def run_batch_nonlinear(plant: Plant, law: Law, act: Actuators, out: BatchOutputs, el: Elements, ZR, YR, FF, X0, Y, U,
                        SAT, EV, failed_at, stiff_at):
    """:func:`run_batch` for a car with nonlinear elements: every run ``r`` steps as :func:`run_nonlinear` steps it
    alone, the same arithmetic in the same order (states, forces and events bit for bit); the outputs of a step are
    ``out.M @ [x; u; g; w]`` (one BLAS product for all runs). ``EV[r, k]`` the event bits; ``stiff_at[r] = (k, i)``
    (initially -1) where corner ``i``'s end stop got stiffer than the step holds (the run stops being meaningful,
    as a diverged one's)."""
    AdT, ad_lower, ad_upper, BuT, BwT = plant
    Mo, y_cols = out
    CmT, DmuT, DmwT, LxT, LmT, TT = law.CmT, law.DmuT, law.DmwT, law.LxT, law.LmT, law.TT
    ctrl_every, delay_steps, u_max = law.ctrl_every, act.delay_steps, act.u_max
    n_steps = ZR[0].shape[0]
    nx, runs = X0.shape
    nu = BuT.shape[0]
    ng = el.BnT.shape[0]
    nw = ZR[0].shape[1] + YR[0].shape[1]
    nm = CmT.shape[1]
    nc = LxT.shape[0]
    has_ctrl = nu > 0 and (nm > 0 or nc > 0)
    has_guard = law.guard_par.shape[0] > 0 and law.guard_par[:, 1].max() > 0.0
    nu_s = nu if has_ctrl else 0
    n_ctrl = (n_steps + ctrl_every - 1) // ctrl_every if has_ctrl else 0
    cmd_hist = np.zeros((n_ctrl, nu, runs))
    sat_hist = np.zeros((n_ctrl, runs), dtype=np.uint8)
    XC = np.zeros((nc, runs))
    ERR = np.zeros((nu, runs))
    o = np.zeros((nu + nc, runs))
    t8 = np.zeros((nu, runs))
    meas = np.zeros((nm, runs))
    cmd = np.zeros((nu, runs))
    X = X0.copy()
    Xn = np.zeros((nx, runs))
    w = np.zeros((nw, runs))
    u = np.zeros((nu_s, runs))
    UA = np.zeros((nu_s, runs))  # the actuators' forces (with their dynamics)
    G = np.zeros((ng, runs))
    sig = np.zeros(el.Sn.shape[0])
    tridiag = ad_lower == 1 and ad_upper == 1 and nx >= 2
    dg = np.zeros(nx)
    sp = np.zeros(nx)
    sb = np.zeros(nx)
    for i in range(nx):
        dg[i] = AdT[i, i]
        if i + 1 < nx:
            sp[i] = AdT[i + 1, i]
        if i > 0:
            sb[i] = AdT[i - 1, i]
    m = max(1, min(n_steps, _COLUMNS // runs))
    u_cols = np.arange(nu)
    g_row = nx + nu_s
    w_row = g_row + ng
    Z = np.zeros((m, w_row + nw, runs))  # [x; u; g; w] of every run
    Yb = np.zeros((m, Mo.shape[0], runs))
    has_susp, has_lift = el.has_susp, el.has_lift
    kinds, SnT, DnwT, s_lo, s_hi = el.kinds, el.SnT, el.DnwT, el.s_lo, el.s_hi
    curve_v, curve_f, curve_s, curve_n, damping_lin = el.curve_v, el.curve_f, el.curve_s, el.curve_n, el.damping_lin
    stops, static_defl, tire_kz, tire_ky, k_max = el.stops, el.static_defl, el.tire_kz, el.tire_ky, el.k_max
    Sn, sn_lo, sn_hi, Dnw = el.Sn, el.sn_lo, el.sn_hi, el.Dnw
    for a in range(0, n_steps, m):
        b = min(a + m, n_steps)
        _load_roads(Z, w_row, ZR, YR, a, b)
        for k in range(a, b):
            q = k - a
            _copy_to_z(Z, q, 0, X)
            _copy_z(w, Z, q, w_row)
            for r in range(runs):  # the element forces, run by run, as run_nonlinear forms them
                if stiff_at[r, 0] >= 0:
                    continue
                for kind in range(4):
                    if not kinds[kind]:
                        continue
                    c4 = 4 * kind
                    a0 = 0.0
                    a1 = 0.0
                    a2 = 0.0
                    a3 = 0.0
                    for j in range(s_lo, s_hi):
                        xj = X[j, r]
                        a0 += SnT[j, c4] * xj
                        a1 += SnT[j, c4 + 1] * xj
                        a2 += SnT[j, c4 + 2] * xj
                        a3 += SnT[j, c4 + 3] * xj
                    for j in range(nw):
                        wj = w[j, r]
                        a0 += DnwT[j, c4] * wj
                        a1 += DnwT[j, c4 + 1] * wj
                        a2 += DnwT[j, c4 + 2] * wj
                        a3 += DnwT[j, c4 + 3] * wj
                    sig[c4] = a0
                    sig[c4 + 1] = a1
                    sig[c4 + 2] = a2
                    sig[c4 + 3] = a3
                ev = 0
                for i in range(4 if has_susp else 0):
                    d = sig[i]
                    f = 0.0
                    n = curve_n[i]
                    if n > 0:
                        v = sig[4 + i]
                        s = 0
                        while s < n - 2 and v > curve_v[i, s + 1]:
                            s += 1
                        f -= curve_f[i, s] + curve_s[i, s] * (v - curve_v[i, s]) - damping_lin[i] * v
                    p = d + stops[i, 0]
                    if p < 0.0:
                        ev |= 2
                        if stops[i, 1] + 3.0 * stops[i, 2] * p * p > k_max[i] and stiff_at[r, 0] < 0:
                            stiff_at[r, 0] = k
                            stiff_at[r, 1] = i
                        f -= stops[i, 1] * p + stops[i, 2] * p * p * p
                    p = d - stops[i, 3]
                    if p > 0.0:
                        ev |= 2
                        if stops[i, 4] + 3.0 * stops[i, 5] * p * p > k_max[i] and stiff_at[r, 0] < 0:
                            stiff_at[r, 0] = k
                            stiff_at[r, 1] = i
                        f -= stops[i, 4] * p + stops[i, 5] * p * p * p
                    G[i, r] = f
                for i in range(4 if has_lift else 0):
                    e = sig[8 + i] - static_defl[i]
                    if e > 0.0:
                        ev |= 1
                        G[4 + i, r] = tire_kz[i] * e
                        ty = 0.0
                        for j in range(sn_lo[12 + i], sn_hi[12 + i]):
                            ty += Sn[12 + i, j] * X[j, r]
                        for j in range(nw):
                            ty += Dnw[12 + i, j] * w[j, r]
                        G[8 + i, r] = tire_ky[i] * ty
                    else:
                        G[4 + i, r] = 0.0
                        G[8 + i, r] = 0.0
                EV[r, k] = ev
            if has_ctrl and k % ctrl_every == 0:
                j = k // ctrl_every
                meas[:, :] = 0.0
                _gemm(meas, CmT, X)
                _gemm(meas, DmwT, w)
                _gemm(meas, DmuT, u)
                if el.has_dmn:
                    _gemm(meas, el.DmnT, G)
                o[:, :] = 0.0
                _gemm(o, LxT, XC)
                _gemm(o, LmT, meas)
                cmd[:, :] = o[:nu]
                XC[:, :] = o[nu:]
                if TT.shape[0] > 0:
                    t8[:, :] = 0.0
                    _madd(t8, TT, cmd)
                    cmd[:, :] = t8
                if FF.shape[1] > 0:
                    _feedforward(cmd, FF, j)
                if has_guard:
                    _guard(cmd, meas, law.guard_index, law.guard_par)
                _limit(cmd, meas, ERR, law.passive_mask, law.vrel_index, u_max, law.carry_error, cmd_hist[j], sat_hist[j])
                if law.AwT.shape[0] > 0:  # anti-windup, as back_calculate: d = f - c, XC += Aw d (ordered sums)
                    t8[:, :] = cmd_hist[j] - cmd
                    _madd(XC, law.AwT, t8)
            if has_ctrl:
                if k >= delay_steps:
                    j = (k - delay_steps) // ctrl_every
                    for r in range(runs):
                        for i in range(nu):
                            if el.actuator_dynamics:
                                u[i, r], UA[i, r] = actuator_step(cmd_hist[j, i, r], UA[i, r], el.lag, el.rate_step)
                            else:
                                u[i, r] = cmd_hist[j, i, r]
                        SAT[r, k] = sat_hist[j, r]
                elif el.actuator_dynamics:  # no command yet: the forces stay where they are (0), as run_nonlinear's
                    for r in range(runs):
                        for i in range(nu):
                            u[i, r], UA[i, r] = actuator_step(0.0, UA[i, r], el.lag, el.rate_step)
                _copy_to_z(Z, q, nx, u)
            _copy_to_z(Z, q, g_row, G)
            np.dot(Mo, Z[q], Yb[q])
            if tridiag:
                _tridiag(Xn, X, dg, sp, sb)
            else:
                _gemm_band(Xn, AdT, X, ad_lower, ad_upper)
            if has_ctrl:
                _madd(Xn, BuT, u)
            for r in range(runs):  # Bn g, as run_nonlinear adds it
                for c in range(ng):
                    gc = G[c, r]
                    if gc != 0.0:
                        for i in range(el.bn_lo[c], el.bn_hi[c]):
                            Xn[i, r] += el.BnT[c, i] * gc
            _madd(Xn, BwT, w)
            X, Xn = Xn, X
        _check(Z, nx, b - a, a, X, failed_at)
        _flush(Yb, 0, Y, y_cols, a, b)
        if has_ctrl:
            _flush(Z, nx, U, u_cols, a, b)


#: The nonlinear car's batched kernel, compiled (first call compiles; cached on disk), and its twin.
BATCH_NONLINEAR_KERNELS = {"numba": numba.njit(cache=True)(run_batch_nonlinear), "numpy": run_batch_nonlinear}
