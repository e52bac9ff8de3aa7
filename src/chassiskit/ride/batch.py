"""Many roads, one model and control law: the runs stepped together by the batched kernel
(:func:`chassiskit.ride.engine.kernels.run_batch`), each run's result what :func:`chassiskit.ride.simulation.simulate`
gives for its road alone."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..errors import InputError
from ..vehicle import FullCar
from . import fullcar
from .engine.arrays import BatchOutputs
from .engine.prepare import KERNEL_NAMES, check_limits, diverged, prepare
from .law import DiscreteLaw
from .metrics import DEFAULT_FORCE_LIMIT_N
from .road import WheelInput
from .simulation import result


def simulate_batch(car: FullCar | fullcar.StateSpaceModel, roads: Sequence[WheelInput], law: DiscreteLaw | None = None, *,
                   force_limit: float = DEFAULT_FORCE_LIMIT_N, latency_s: float = 0.0, kernel: str = "numba",
                   start: str = "equilibrium", on_error: str = "raise") -> list:
    """Simulate one car and control law on several roads at once.

    Each run gives what :func:`chassiskit.ride.simulation.simulate` gives for its road alone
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

    Notes
    -----
    A car with nonlinear elements (:attr:`chassiskit.ride.fullcar.StateSpaceModel.nonlinear`) runs through
    the batched nonlinear kernel (:func:`chassiskit.ride.engine.kernels.run_batch_nonlinear`): each run's
    states, forces and events are the single run's bit for bit, its outputs to the BLAS product's rounding.

    Raises
    ------
    InputError
        No roads, roads on different time grids, or a bad argument.
    SimulationError
        A run diverged and ``on_error="raise"``.
    """
    model = car if isinstance(car, fullcar.StateSpaceModel) else fullcar.state_space(car)
    if kernel not in KERNEL_NAMES:
        raise InputError(f"kernel must be one of {', '.join(KERNEL_NAMES)}, got {kernel!r}", where="kernel")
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
    el = prep.elements
    Dn = [] if el is None else [model.nonlinear.Dn * model.nonlinear.active_forces]  # [x; u; g; w]: the element forces
    Mo = np.hstack([prep.C, prep.Du[:, :nu_s], *Dn, prep.Dw])  # outputs from [x; u; w]
    y_cols = np.flatnonzero(np.any(Mo != 0.0, axis=1))  # outputs that are identically 0 (forces of the passive
    Mo = Mo[y_cols]                                      # car) stay 0: no rows for them
    Y = np.zeros((R, n, model.C.shape[0]))  # one block (large enough for huge pages: 10x fewer page faults than
    U = np.zeros((R, n, nu))                 # one array per run here), each run's result a view of its rows
    SAT = np.zeros((R, n), dtype=np.uint8)
    failed_at = np.full(R, -1, dtype=np.int64)
    if prep.feedforward is None:  # no road feedforward: no (R, 0, nu) stack of per-run copies either
        FF = np.zeros((R, 0, nu))
    else:
        FF = np.stack([prep.feedforward_forces(np.concatenate((ZR[r], YR[r]), axis=1), kernel) for r in range(R)])
    from .engine.kernels import BATCH_KERNELS, BATCH_NONLINEAR_KERNELS

    stiff_at = np.full((R, 2), -1, dtype=np.int64)
    EV = None if el is None else np.zeros((R, n), dtype=np.uint8)
    with np.errstate(over="ignore", invalid="ignore"):  # a diverging run overflows on its way to the check that reports it
        if el is None:
            BATCH_KERNELS[kernel](prep.plant, prep.law, prep.actuators, BatchOutputs(c(Mo), y_cols), ZR, YR, FF, X0, Y, U,
                                  SAT, failed_at)
        else:
            BATCH_NONLINEAR_KERNELS[kernel](prep.plant, prep.law, prep.actuators, BatchOutputs(c(Mo), y_cols), el, ZR, YR,
                                            FF, X0, Y, U, SAT, EV, failed_at, stiff_at)
    name = law.name if law is not None else "passive"
    out: list = []
    for r in range(R):
        if stiff_at[r, 0] >= 0:
            from .nonlinear import stop_too_stiff

            err = stop_too_stiff(model.nonlinear, dt, float(t[stiff_at[r, 0]]), int(stiff_at[r, 1]))
            if on_error == "raise":
                raise err
            out.append(err)
            continue
        if failed_at[r] >= 0:
            err = diverged(name, t, int(failed_at[r]))
            if on_error == "raise":
                raise err
            out.append(err)
            continue
        out.append(result(roads[r].t, Y[r], U[r], SAT[r], model, name, force_limit,
                          {"dt_s": dt, "ctrl_every": prep.law.ctrl_every, "latency_s": latency_s,
                           "kernel": f"batch-{kernel}", "batch_runs": R}))
        if EV is not None:
            out[-1].events = EV[r]
    return out

