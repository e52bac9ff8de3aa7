"""Many roads, one model and control law: the runs stepped together (the batched kernel).

The single-run kernel (:mod:`chassiskit.ride.kernel`) steps one state vector, so most of its
time goes to loop overhead on short vectors. Here the states of ``R`` runs are the columns of
one array (nx, R) and every loop of a step runs along the runs (contiguous, vectorised):

- the plant update is the single kernel's arithmetic, element by element: the tridiagonal
  modal ``Ad`` product unfused, then the ``Bu u`` and ``Bw w`` terms one fused multiply-add
  each in the same order (:func:`_madd`), so every run's state trajectory is the single run's,
  bit for bit;
- at a control instant every run goes through the single kernel's control cycle
  (:func:`chassiskit.ride.kernel.measure` and :func:`chassiskit.ride.kernel.law_cycle`: measurement, law, paper A's
  feedforward by the same :func:`chassiskit.ride.kernel.feedforward`, carried error, semi-active
  rule, limits) with every product summed term by term in its order, so the forces are the
  single run's bit for bit too. That matters: a semi-active actuator switches on the sign of a
  velocity that is zero to rounding at the equilibrium start, where a different order of sums
  could flip the switch;
- the outputs of a step are one small BLAS product for all runs, ``y = [C, Du, Dw] @ [x; u; w]``
  (its rounding is BLAS's: the same as the single kernel's on this machine's OpenBLAS, to the
  last bit in the tests, but not promised), buffered per chunk of steps and written run-major.

The plant, law and limits come from :func:`chassiskit.ride.simulate.prepare`, as the single
kernel's do; hold, latency and the divergence check follow the single kernel's rules, so a run
that diverges fails at the same step with the same message while the others go on.

As in :mod:`chassiskit.ride.kernel`, one source has two builds: :data:`BATCH_KERNELS`
``"numba"`` compiles :func:`run_batch`; ``"numpy"`` is the same function interpreted, whose
helpers (each declared with :func:`chassiskit.ride.kernel.twin`) then run their NumPy bodies.
"""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np

from ..errors import InputError
from ..vehicle import FullCar
from . import fullcar
from numba.extending import register_jitable

from .kernel import Actuators, Law, Plant, cached, clip, dissipative, feedforward, shortfall, travel_guard, twin
from .road import WheelInput
from .simulate import DEFAULT_FORCE_LIMIT_N, DiscreteLaw, SimulationResult, check_limits, diverged, prepare

_COLUMNS = 2048  # steps x runs per chunk: its [x; u; w] and output buffers (~1 MB) stay in the L2 cache
_FASTMATH = {"reassoc", "contract", "arcp"}  # kernel.gemv's flags, so every product rounds as it does


def _gemm_loops(out, AT, X):  # out += A @ X with AT = A.T (n_in, n_out), X (n_in, R): each entry summed as kernel.gemv sums it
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
    """``out += A @ X`` (``AT = A.T``, X (n_in, R)) summed as kernel.gemv sums it, term by term in j
    order, one fused multiply-add each; four terms per pass over ``out`` (the loads and stores of
    ``out`` are what a term-per-pass loop spends its time on)."""
    _gemm(out, AT, X)


def _gemm_band_loops(out, AT, X, lower, upper):  # out = A @ X for a banded A, as kernel.gemv_band sums it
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


@twin(_tridiag_loops)  # no fastmath: kernel.run's tridiagonal update (not contracted), bit for bit
def _tridiag(Xn, X, dg, sp, sb):  # interpreted: elementwise, not contracted, the single twin's loop
    Xn[0] = dg[0] * X[0] + sp[0] * X[1]
    Xn[1:-1] = sb[1:-1, None] * X[:-2] + dg[1:-1, None] * X[1:-1] + sp[1:-1, None] * X[2:]
    Xn[-1] = sb[-1] * X[-2] + dg[-1] * X[-1]


@register_jitable
def _guard(cmd, meas, guard_index, guard_par):
    # kernel.travel_guard on each run's commands cmd[:, r] from its measurements meas[:, r], in place
    for r in range(cmd.shape[1]):
        travel_guard(cmd[:, r], meas[:, r], guard_index, guard_par)


def _limit_loops(cmd, meas, err, passive_mask, vrel_index, u_max, carry_error, out_cmd, out_sat):
    # the end of kernel.law_cycle, per run: carried error, semi-active rule, limit; returns nothing,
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
    if carry_error:  # kernel.shortfall, elementwise
        err[...] = cmd - np.clip(cmd, -u_max[:, None], u_max[:, None])


def _feedforward_loops(cmd, w, wv, ffP, ff, failed_at):
    # paper A's upper level on each live run's current road sample w[:, r], added to its command
    for r in range(cmd.shape[1]):
        if failed_at[r] < 0:
            for i in range(w.shape[0]):
                wv[i] = w[i, r]
            feedforward(wv, ffP, ff)
            for i in range(cmd.shape[0]):
                cmd[i, r] += ff[i]


@twin(_feedforward_loops)
def _feedforward(cmd, w, wv, ffP, ff, failed_at):
    for r in np.flatnonzero(failed_at < 0):
        feedforward(np.ascontiguousarray(w[:, r]), ffP, ff)
        cmd[:, r] += ff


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


class BatchOutputs(NamedTuple):
    """The outputs the batched kernel forms: ``y[cols] = M [x; u; w]`` (``M`` without the rows that are identically 0)."""

    M: np.ndarray
    cols: np.ndarray


def run_batch(plant: Plant, law: Law, act: Actuators, out: BatchOutputs, ZR, YR, X0, Y, U, SAT, failed_at):
    """Step every run ``r`` through all samples of its road, ``w = [ZR[r], YR[r]]`` (n, 4 + 4).

    The plant and the law are the single kernel's (:func:`chassiskit.ride.kernel.run`), run by
    run and bit for bit, from the same :func:`chassiskit.ride.simulate.prepare`; ``X0`` (nx, R)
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
    has_ctrl = nu > 0 and (nm > 0 or nc > 0)  # as kernel.run decides it
    has_guard = law.guard_par.shape[0] > 0 and law.guard_par[:, 1].max() > 0.0
    nu_s = nu if has_ctrl else 0
    n_ctrl = (n_steps + ctrl_every - 1) // ctrl_every if has_ctrl else 0
    cmd_hist = np.zeros((n_ctrl, nu, runs))
    sat_hist = np.zeros((n_ctrl, runs), dtype=np.uint8)
    XC = np.zeros((nc, runs))  # the controller states and carried errors (the cycle's persistent state)
    ERR = np.zeros((nu, runs))
    o = np.zeros((nu + nc, runs))  # [c; xc+] = [[Cc, Dc], [Ac, Bc]] [xc; m], as kernel.law_cycle forms it
    t8 = np.zeros((nu, runs))
    meas = np.zeros((nm, runs))
    cmd = np.zeros((nu, runs))
    ff = np.zeros(nu)
    wv = np.zeros(nw)
    X = X0.copy()  # x_k of every run, and x_(k+1) being formed
    Xn = np.zeros((nx, runs))
    w = np.zeros((nw, runs))  # w_k
    u = np.zeros((nu_s, runs))  # the force applied
    tridiag = ad_lower == 1 and ad_upper == 1 and nx >= 2
    dg = np.zeros(nx)
    sp = np.zeros(nx)
    sb = np.zeros(nx)
    for i in range(nx):  # A[i, i], A[i, i + 1], A[i, i - 1] from AdT = A.T, as kernel.run reads them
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
            if has_ctrl and k % ctrl_every == 0:  # kernel.measure and kernel.law_cycle, all runs at once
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
                if TT.shape[0] > 0:  # the law's allocation c <- T c, as kernel.law_cycle applies it
                    t8[:, :] = 0.0
                    _madd(t8, TT, cmd)  # ordered fused sums, as kernel.gemv_ordered
                    cmd[:, :] = t8
                if law.ff_mode == 1:
                    _feedforward(cmd, w, wv, law.ffP, ff, failed_at)
                if has_guard:
                    _guard(cmd, meas, law.guard_index, law.guard_par)
                _limit(cmd, meas, ERR, law.passive_mask, law.vrel_index, u_max, law.carry_error, cmd_hist[j], sat_hist[j])
            if has_ctrl:
                if k >= delay_steps:
                    j = (k - delay_steps) // ctrl_every
                    u[:, :] = cmd_hist[j]
                    SAT[:, k] = sat_hist[j]
                _copy_to_z(Z, q, nx, u)
            np.dot(Mo, Z[q], Yb[q])  # y_k of every run: one small BLAS product (cache-resident, one thread)
            if tridiag:  # x+ = Ad x + Bu u + Bw w, in kernel.run's order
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


#: The batched kernel, compiled (first call compiles; cached on disk) and its twin, the same function interpreted.
BATCH_KERNELS = {"numba": cached(run_batch), "numpy": run_batch}


def simulate_batch(car: FullCar | fullcar.StateSpaceModel, roads: Sequence[WheelInput], law: DiscreteLaw | None = None, *,
                   force_limit: float = DEFAULT_FORCE_LIMIT_N, latency_s: float = 0.0, kernel: str = "numba",
                   start: str = "equilibrium", on_error: str = "raise") -> list:
    """Simulate one car and control law on several roads at once.

    Each run gives what :func:`chassiskit.ride.simulate.simulate` gives for its road alone
    (same arguments): the same states and applied forces bit for bit, the outputs to the
    rounding of the BLAS product that forms them (in practice bit for bit too).

    Parameters
    ----------
    car : FullCar or StateSpaceModel
        The vehicle (or its already-built model), shared by every run.
    roads : sequence of WheelInput
        One road per run, all on the same time grid; the step is their ``dt`` [s].
    law : DiscreteLaw, optional
        Control law shared by every run; ``None`` is the passive car.
    force_limit : float
        Actuator force limit [N].
    latency_s : float
        Delay from a control instant to its command being applied [s] (rounded to steps).
    kernel : {"numba", "numpy"}
        The compiled batched kernel or its NumPy twin.
    start : {"equilibrium", "rest"}
        Initial state of each run: static equilibrium on its first road sample, or zero.
    on_error : {"raise", "return"}
        What a run whose state diverges does: raise its :class:`~chassiskit.errors.SimulationError`
        (after all runs finished), or put the error in its place in the returned list.

    Returns
    -------
    list of SimulationResult (or SimulationError where a run diverged and ``on_error="return"``)
        One entry per road, in order.

    Raises
    ------
    InputError
        No roads, roads on different time grids, or a bad argument.
    SimulationError
        A run diverged and ``on_error="raise"``.
    """
    model = car if isinstance(car, fullcar.StateSpaceModel) else fullcar.state_space(car)
    if kernel not in BATCH_KERNELS:
        raise InputError(f"kernel must be one of {', '.join(BATCH_KERNELS)}, got {kernel!r}", where="kernel")
    if on_error not in ("raise", "return"):
        raise InputError(f"must be 'raise' or 'return', got {on_error!r}", where="on_error")
    if start not in ("equilibrium", "rest"):
        raise InputError(f"must be 'equilibrium' or 'rest', got {start!r}", where="start")
    check_limits(force_limit, latency_s)
    roads = list(roads)
    if not roads:
        raise InputError("needs at least one road", where="roads")
    t = roads[0].t
    if t.size < 2:
        raise InputError("needs at least 2 time samples", where="road")
    for i, w in enumerate(roads[1:], start=1):
        if not np.array_equal(w.t, t):
            raise InputError(f"road {i} is on a different time grid from road 0; a batch shares one grid", where="roads")
    dt = roads[0].dt
    nu = model.n_actuators
    R, n = len(roads), t.size
    prep = prepare(model, law, dt, force_limit, latency_s)  # as simulate steps it
    nx = model.A.shape[0]
    nu_s = nu if prep.has_ctrl else 0
    c = np.ascontiguousarray
    # The runs' roads as two (R, n, 4) arrays (a copy; typed lists of the runs' arrays cost ~1 s of numba
    # compilation in every new process, their helpers being uncached).
    ZR = np.empty((R, n, roads[0].zr.shape[1]))
    YR = np.empty((R, n, roads[0].yr.shape[1]))
    for r, w in enumerate(roads):
        ZR[r] = w.zr
        YR[r] = w.yr
    X0 = np.zeros((nx, R))
    for r in range(R):  # per run, as simulate starts it
        X0[:, r] = prep.initial_state(model, np.concatenate((ZR[r][0], YR[r][0])), start)
    Mo = np.hstack([prep.C, prep.Du[:, :nu_s], prep.Dw])  # outputs from [x; u; w]
    y_cols = np.flatnonzero(np.any(Mo != 0.0, axis=1))  # outputs that are identically 0 (forces of the passive
    Mo = Mo[y_cols]                                      # car) stay 0: no rows for them
    Y = np.zeros((R, n, model.C.shape[0]))  # one block (large enough for huge pages: 10x fewer page faults than
    U = np.zeros((R, n, nu))                 # one array per run here), each run's result a view of its rows
    SAT = np.zeros((R, n), dtype=np.uint8)
    failed_at = np.full(R, -1, dtype=np.int64)
    with np.errstate(over="ignore", invalid="ignore"):  # a diverging run overflows on its way to the check that reports it
        BATCH_KERNELS[kernel](prep.plant, prep.law, prep.actuators, BatchOutputs(c(Mo), y_cols), ZR, YR, X0, Y, U, SAT,
                              failed_at)
    name = law.name if law is not None else "passive"
    out: list = []
    for r in range(R):
        if failed_at[r] >= 0:
            err = diverged(name, t, int(failed_at[r]))
            if on_error == "raise":
                raise err
            out.append(err)
            continue
        out.append(SimulationResult(roads[r].t, Y[r], U[r], SAT[r].astype(bool), model.outputs, name, float(force_limit),
                                    info={"dt_s": dt, "ctrl_every": prep.law.ctrl_every, "latency_s": latency_s,
                                          "kernel": f"batch-{kernel}", "batch_runs": R}))
    return out
