"""Closed-loop time simulation of the full car on wheel inputs -> a result object.

The module is callable: ``chassiskit.ride.simulate(car, road, law)`` runs :func:`simulate`.
"""

from __future__ import annotations

import inspect
import math
import sys
import types
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError, SimulationError
from ..vehicle import FullCar
from . import fullcar
from .control.travel_guard import TravelGuard, arrays as guard_arrays
from .discretize import discretize, shift_foh
from .metrics import DEFAULT_FORCE_LIMIT_N  # the default force limit [N], kept importable from here
from .road import WheelInput

if TYPE_CHECKING:
    from . import kernel as _kernel

#: The kernels :func:`simulate` runs (:data:`chassiskit.ride.kernel.KERNELS`, tested equal), named here so that
#: importing this module loads neither numba nor SciPy: the kernel module (numba) is imported by the first run.
#: A sweep's own process builds and checks its cases with this module and runs none of them.
KERNEL_NAMES = ("numba", "numpy")


@dataclass(frozen=True)
class DiscreteLaw:
    """A discrete-time linear control law on named measurements, run every ``period_s``.

    ``xc+ = Ac xc + Bc m``, ``u = Cc xc + Dc m`` with ``m`` the signals named in
    ``measurements`` (see :meth:`chassiskit.ride.fullcar.StateSpaceModel.signal_rows`) and
    ``u`` the 8 actuator forces [N] (times ``allocation`` when given: an upper level's constant
    map of the controllers' requests to the actuators, kept apart so that the controllers stay
    separate blocks). Actuators flagged in ``semi_active`` produce force only where a damper
    could (``u * v_ext <= 0`` with ``v_ext`` the signal named in ``vrel``).
    """

    name: str
    measurements: tuple[str, ...]
    Ac: np.ndarray
    Bc: np.ndarray
    Cc: np.ndarray
    Dc: np.ndarray
    period_s: float
    semi_active: tuple[bool, ...] = (False,) * 8
    vrel: tuple[str | None, ...] = (None,) * 8
    feedforward: np.ndarray | None = None  # paper A upper-level parameters (allocation.PARAMS), or None
    carry_error: bool = False
    info: dict = field(default_factory=dict)
    allocation: np.ndarray | None = None  # T (8 x 8): the commands are T (Cc xc + Dc m); None = identity
    travel_guard: "TravelGuard | None" = None  # end-stop guard (chassiskit.ride.control.travel_guard), or None

    def composed(self) -> "DiscreteLaw":
        """The same law with its allocation folded into ``Cc`` and ``Dc`` (for analysis: one linear map)."""
        if self.allocation is None:
            return self
        from dataclasses import replace

        return replace(self, Cc=self.allocation @ self.Cc, Dc=self.allocation @ self.Dc, allocation=None)


@dataclass
class SimulationResult:
    """Time histories of a simulation [SI].

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time [s] (also :attr:`time`).
    y : ndarray, shape (n, n_out)
        Output channels (:data:`chassiskit.ride.fullcar.OUTPUTS`), one column per name in ``outputs``.
    u : ndarray, shape (n, 8)
        Applied actuator forces [N].
    saturated : ndarray of bool, shape (n,)
        Whether the command applied at each step had been clipped at the force limit.
    outputs : tuple of str
        The NAMES of the columns of ``y`` (also :attr:`output_labels`). Unlike python-control's
        ``TimeResponseData.outputs``, which holds the data; here the data is ``y`` (time along the
        first axis, where python-control puts it along the last). Kept for existing scripts.
    controller : str
        Name of the control law (``"passive"`` without one).
    force_limit : float
        Actuator force limit of the run [N].
    info : dict
        Step, control period in steps, latency and kernel of the run.

    Examples
    --------
    See ``docs/ride.md``: ``result.channel("seat_z_acc")``, ``result.metrics()``,
    ``result.to_pandas()``, ``result.plot()``.
    """

    t: np.ndarray
    y: np.ndarray
    u: np.ndarray
    saturated: np.ndarray
    outputs: tuple[str, ...]
    controller: str
    force_limit: float
    info: dict = field(default_factory=dict)

    @property
    def time(self) -> np.ndarray:
        """Time [s] (python-control's name for :attr:`t`)."""
        return self.t

    @property
    def output_labels(self) -> list[str]:
        """Names of the output channels, the columns of ``y`` (python-control's name; the same as ``outputs`` here)."""
        return list(self.outputs)

    @property
    def dt(self) -> float:
        """Time step [s]."""
        return float(self.t[1] - self.t[0])

    def channel(self, name: str) -> np.ndarray:
        """One output channel's time history."""
        if name not in self.outputs:
            raise InputError(f"unknown channel '{name}'", where="channel")
        return self.y[:, self.outputs.index(name)]

    def to_pandas(self):
        """A DataFrame indexed by ``t_s`` with one column per output channel."""
        import pandas as pd

        df = pd.DataFrame(self.y, columns=list(self.outputs))
        df.insert(0, "t_s", self.t)
        return df.set_index("t_s")

    def metrics(self, **kwargs):
        """Ride metrics of this run (see :func:`chassiskit.ride.metrics.ride_metrics`)."""
        from .metrics import ride_metrics

        return ride_metrics(self, **kwargs)

    def plot(self, channels=None, ax=None, path=None):
        """Plot channels against time (:func:`chassiskit.ride.plot.plot_time_histories`); returns the
        Figure (saved to ``path`` if given). Channels default to paper A's Figs. 6-11."""
        from .plot import plot_time_histories

        return plot_time_histories({self.controller: self}, channels=channels, ax=ax, path=path)


def law_arrays(model: fullcar.StateSpaceModel, law: DiscreteLaw | None, dt: float, Bw1: np.ndarray) -> dict:
    """The arrays the kernels run ``law`` with on ``model`` at step ``dt`` [s] (``None``: no law).

    Keys (the fields of :class:`chassiskit.ride.kernel.Law`, plus ``macs``): ``CmT``, ``DmuT``,
    ``DmwT`` the law's measurement rows ``m = Cm x + Dmu u + Dmw w`` transposed (``Dmw`` for the
    shifted state of :func:`chassiskit.ride.discretize.shift_foh`, whose ``Bw1`` is given);
    ``B`` the law in dense blocks (:func:`law_blocks`) and ``LxT``, ``LmT`` the same law as two
    dense maps of ``xc`` and ``m`` (the batched kernel's); ``TT`` the allocation transposed (empty:
    none); ``ctrl_every`` the period in steps; ``passive_mask`` the semi-active actuators and
    ``vrel_index`` each one's extension velocity among the measurements; ``ff_mode`` (1: paper A's
    upper level with parameters ``ffP``); ``carry_error``; ``guard_index``, ``guard_par`` the
    end-stop guard (:func:`chassiskit.ride.control.travel_guard.arrays`).

    Raises
    ------
    InputError
        The period is not a whole multiple of ``dt``, a matrix has the wrong shape, or a
        semi-active actuator's velocity is not measured.
    """
    nu = model.n_actuators
    if law is None:
        return dict(CmT=np.zeros((model.A.shape[0], 0)), DmuT=np.zeros((nu, 0)), DmwT=np.zeros((8, 0)),
                    LxT=np.zeros((0, nu)), LmT=np.zeros((0, nu)),
                    B=(np.zeros((0, 8), dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0),
                       np.arange(nu, dtype=np.int64)), macs=0,
                    TT=np.zeros((0, 0)),
                    ctrl_every=1, passive_mask=np.zeros(nu, dtype=np.bool_), vrel_index=np.zeros(nu, dtype=np.int64),
                    ff_mode=0, ffP=np.zeros(1), carry_error=False,
                    guard_index=np.zeros((nu, 2), dtype=np.int64), guard_par=np.zeros((nu, 3)))
    ratio = law.period_s / dt
    ctrl_every = int(round(ratio))
    if ctrl_every < 1 or abs(ratio - ctrl_every) > 1e-6 * ratio:
        raise InputError(f"control period {law.period_s:g} s must be a whole multiple of the time step {dt:g} s",
                         where="control_period_s")
    nc = law.Ac.shape[0]
    nm = len(law.measurements)
    shapes = {"Ac": (nc, nc), "Bc": (nc, nm), "Cc": (nu, nc), "Dc": (nu, nm)}
    for name, shape in shapes.items():
        if getattr(law, name).shape != shape:
            raise InputError(f"{name} has shape {getattr(law, name).shape}, expected {shape}", where=f"controller '{law.name}'")
    law = grouped(law)  # the kernel's block layout (internal order only)
    Cm, Dm = model.signal_rows(law.measurements)
    vrel_index = np.zeros(nu, dtype=np.int64)
    for i, (semi, v) in enumerate(zip(law.semi_active, law.vrel)):
        if semi:
            if v not in law.measurements:
                raise InputError(f"semi-active actuator {i + 1} needs its extension velocity '{v}' among the measurements",
                                 where=f"controller '{law.name}'")
            vrel_index[i] = law.measurements.index(v)
    c = np.ascontiguousarray
    return dict(CmT=c(Cm.T), DmuT=c(Dm[:, :nu].T), DmwT=c((Dm[:, nu:] + Cm @ Bw1).T),  # shifted state: see shift_foh
                LxT=c(np.vstack([law.Cc, law.Ac]).T, dtype=float), LmT=c(np.vstack([law.Dc, law.Bc]).T, dtype=float),
                **law_blocks(law),
                TT=np.zeros((0, 0)) if law.allocation is None else c(np.asarray(law.allocation, dtype=float).T),
                ctrl_every=ctrl_every, passive_mask=np.array(law.semi_active, dtype=np.bool_), vrel_index=vrel_index,
                ff_mode=0 if law.feedforward is None else 1,
                ffP=np.zeros(1) if law.feedforward is None else np.ascontiguousarray(law.feedforward, dtype=float),
                carry_error=bool(law.carry_error),
                **dict(zip(("guard_index", "guard_par"), guard_arrays(law.travel_guard, law.measurements, nu))))




def law_matrix(law: DiscreteLaw) -> np.ndarray:
    """``L = [[Cc, Dc], [Ac, Bc]]``: the law as one map of ``[xc; m]`` to ``[u; xc+]`` (before any allocation)."""
    return np.block([[law.Cc, law.Dc], [law.Ac, law.Bc]]) if law.Ac.size else np.hstack([law.Cc, law.Dc])


def block_groups(law: DiscreteLaw) -> list:
    """The connected components of ``L = [[Cc, Dc], [Ac, Bc]]``'s nonzero pattern (rows and
    columns as nodes), grouped by shape: ``[[(rows, cols), ...], ...]``, each block's rows and
    columns ascending, the blocks of a group in the order of their first row."""
    M = law_matrix(law)
    nr, ncol = M.shape
    r, c = np.nonzero(M)
    if r.size == 0:
        return []
    link = np.zeros((nr + ncol, nr + ncol), dtype=bool)  # rows and columns as nodes, an entry as an edge
    link[r, nr + c] = link[nr + c, r] = True
    label = component_labels(link)
    nc = law.Ac.shape[0]
    groups: dict = {}
    for lab in np.unique(label[r]):
        rb, cb = np.flatnonzero(label[:nr] == lab), np.flatnonzero(label[nr:] == lab)
        key = (rb.size, cb.size, int(np.sum(cb < nc)), int(np.sum(rb < law.Cc.shape[0])))
        groups.setdefault(key, []).append((rb, cb))
    return [sorted(v, key=lambda b: b[0][0]) for _, v in sorted(groups.items())]


def grouped(law: DiscreteLaw) -> DiscreteLaw:
    """The same law with its states and measurements reordered for :func:`law_blocks`: the blocks
    of one group (:func:`block_groups`) get their states, and their measurements, side by side
    (state ``q`` of block ``b`` at ``s0 + q nb + b``), so the kernel reads them without a gather.
    Signals and commands are unchanged; only the order of the law's internal sums changes."""
    nc, nu = law.Ac.shape[0], law.Cc.shape[0]
    px, pm = [], []
    for group in block_groups(law):
        cbs = [cb for _, cb in group]
        px += [int(cb[q]) for q in range(int(np.sum(cbs[0] < nc))) for cb in cbs]
        pm += [int(cb[j]) - nc for j in range(int(np.sum(cbs[0] < nc)), cbs[0].size) for cb in cbs]
    seen_x, seen_m = set(px), set(pm)
    px += [i for i in range(nc) if i not in seen_x]
    pm += [j for j in range(len(law.measurements)) if j not in seen_m]
    if px == list(range(nc)) and pm == list(range(len(law.measurements))):
        return law
    from dataclasses import replace

    px, pm = np.array(px, dtype=np.int64), np.array(pm, dtype=np.int64)
    return replace(law, measurements=tuple(law.measurements[j] for j in pm), Ac=law.Ac[np.ix_(px, px)],
                   Bc=law.Bc[np.ix_(px, pm)], Cc=law.Cc[:, px], Dc=law.Dc[:, pm])


def law_blocks(law: DiscreteLaw) -> dict:
    """The law (ordered by :func:`grouped`) as dense blocks, blocks of one shape evaluated together.

    ``L = [[Cc, Dc], [Ac, Bc]]`` acting on ``[xc; m]`` splits into the connected components of
    its nonzero pattern: for paper A's eight local controllers one block each (two groups of four
    alike), for a centralized law one dense block. ``B = (shape, rows, vals, zero_rows)`` is
    what the kernel evaluates each control cycle (:func:`chassiskit.ride.kernel.blocks_mv`,
    which gives the layout). ``macs`` counts the multiply-adds of the law's nonzeros and of its
    allocation's.
    """
    M = law_matrix(law)
    nc = law.Ac.shape[0]
    shape, rows, vals = [], [], []
    for group in block_groups(law):
        nb = len(group)
        n_r, n_c, n_x = group[0][0].size, group[0][1].size, int(np.sum(group[0][1] < nc))
        C = np.stack([cb for _, cb in group], axis=1)  # (ncb, nb)
        s0 = int(C[0, 0]) if n_x else 0
        m0 = int(C[n_x, 0]) - nc if n_c > n_x else 0
        want = np.r_[s0 + np.arange(n_x * nb), nc + m0 + np.arange((n_c - n_x) * nb)].reshape(n_c, nb)
        if not np.array_equal(C, want):
            raise RuntimeError(f"law '{law.name}': law_blocks needs a law ordered by grouped()")
        shape.append((nb, n_r, n_c, n_x, s0, m0, len(rows), len(vals)))
        rows.extend(np.stack([rb for rb, _ in group], axis=1).ravel())                 # (nr, nb)
        vals.extend(np.stack([M[np.ix_(rb, cb)].T for rb, cb in group], axis=2).ravel())  # (ncb, nr, nb)
    covered = np.zeros(M.shape[0], dtype=bool)
    covered[np.array(rows, dtype=np.int64)] = True
    i64 = lambda v: np.array(v, dtype=np.int64)
    macs = int(np.count_nonzero(M)) + (0 if law.allocation is None else int(np.count_nonzero(law.allocation)))
    return dict(B=(i64(shape).reshape(-1, 8), i64(rows), np.array(vals, dtype=float), np.flatnonzero(~covered)),
                macs=macs)


#: Largest condition number of the real modal basis accepted for stepping; above it, Schur form.
MODAL_COND_MAX = 1e6


def step_coordinates(Ad, Bu, Bw, C, la: dict):
    """Coordinates ``s = V^-1 z`` in which the kernel steps ``Ad`` cheaply, with its band.

    ``Ad`` is first split into its uncoupled blocks (the connected components of its nonzero
    pattern: for the 14-DOF car the vertical states and the lateral ones, which the model does
    not couple), each block is brought to real modal form (``scipy.linalg.cdf2rdf``: 2x2 blocks)
    and the blocks are laid side by side, so the whole ``T`` is tridiagonal (band 1/1) and
    ``V`` block diagonal: the input and output matrices in the new coordinates keep the model's
    exact zeros (an eigenvector basis of the whole matrix would mix the blocks by rounding,
    1e-13..1e-20, and make them dense). When a block's eigenvector basis has condition number
    above :data:`MODAL_COND_MAX`, the whole ``Ad`` is stepped in real Schur form instead
    (orthogonal ``V``, upper Hessenberg: band 1/n). The trajectory is the same up to rounding
    (the kernel is checked against ``scipy.signal.lsim`` to 1e-9 of the peak). Returns
    ``(T, V, V^-1, V^-1 Bu, V^-1 Bw, C V, lower, upper)`` and turns the law's measurement rows
    (``la["CmT"]``) to the new coordinates in place. Initial states map as ``s0 = V^-1 z0``. Used
    by :func:`simulate` and :func:`chassiskit.ride.batch.simulate_batch`, so both step the same numbers.
    """
    n = Ad.shape[0]
    modal = _modal_blocks(Ad)
    if modal is not None:
        T, V, Vinv = modal
        lower, upper = 1, 1
    else:
        from scipy.linalg import schur

        T, V = schur(Ad, output="real")
        lower, upper = 1, n
        Vinv = V.T
    la["CmT"] = np.ascontiguousarray(V.T @ la["CmT"])  # rows Cm V, stored transposed
    return T, V, Vinv, Vinv @ Bu, Vinv @ Bw, C @ V, lower, upper


def _blocks(M: np.ndarray) -> list:
    """Index sets of the uncoupled blocks of ``M``: the connected components of its nonzero pattern
    (``M`` or ``M.T`` nonzero links two states), each sorted, in the order of their lowest index: what
    ``scipy.sparse.csgraph.connected_components(..., connection="weak")`` labels (tested equal)."""
    label = component_labels((M != 0) | (M != 0).T)
    return [np.flatnonzero(label == c) for c in range(int(label.max()) + 1)] if label.size else []


def component_labels(link: np.ndarray) -> np.ndarray:
    """Labels of the connected components of a graph given by its symmetric boolean adjacency matrix,
    numbered in the order of their lowest node (as ``scipy.sparse.csgraph.connected_components``
    numbers them). A breadth-first search on the dense pattern: the graphs here have tens of nodes,
    and scipy.sparse cost 0.1 s to import in every command and worker that simulates."""
    n = link.shape[0]
    label = np.full(n, -1, dtype=np.int64)
    k = 0
    for start in range(n):
        if label[start] >= 0:
            continue
        members = np.zeros(n, dtype=bool)
        members[start] = True
        front = members.copy()
        while front.any():
            front = link[front].any(axis=0) & ~members
            members |= front
        label[members] = k
        k += 1
    return label


def _modal_block(A: np.ndarray):
    """Real modal form of one block: ``(T, V)`` with ``T = V^-1 A V`` tridiagonal, or None."""
    from scipy.linalg import cdf2rdf

    n = A.shape[0]
    if n == 1:
        return A.copy(), np.ones((1, 1))
    lam, vec = np.linalg.eig(A)
    if not (np.all(np.isfinite(vec)) and np.linalg.cond(vec) < MODAL_COND_MAX):
        return None
    lam, vec = _pair_conjugates(lam, vec)
    try:
        _, V = cdf2rdf(lam, vec)
        T = np.linalg.solve(V, A @ V)
    except (ValueError, np.linalg.LinAlgError):
        return None
    band = np.abs(T) > 1e-12 * np.abs(T).max()
    if np.linalg.cond(V) >= MODAL_COND_MAX or np.any(np.abs(np.subtract.outer(np.arange(n), np.arange(n)))[band] > 1):
        return None
    return np.where(band, T, 0.0), V


def _modal_blocks(Ad: np.ndarray):
    """``(T, V, V^-1)`` from the real modal form of each uncoupled block of ``Ad``, or None."""
    n = Ad.shape[0]
    T = np.zeros((n, n))
    V = np.zeros((n, n))
    Vinv = np.zeros((n, n))
    o = 0
    for idx in _blocks(Ad):
        got = _modal_block(Ad[np.ix_(idx, idx)])
        if got is None:
            return None
        Tb, Vb = got
        k = idx.size
        cols = np.arange(o, o + k)
        T[o:o + k, o:o + k] = Tb
        V[np.ix_(idx, cols)] = Vb
        Vinv[np.ix_(cols, idx)] = np.linalg.inv(Vb)
        o += k
    if np.linalg.cond(V) >= MODAL_COND_MAX:
        return None
    return T, V, Vinv


def _pair_conjugates(lam, vec):
    """Order eigenpairs so each complex pair is adjacent as (a + ib, a - ib), reals first."""
    idx_real = [i for i in range(lam.size) if lam[i].imag == 0]
    pos = [i for i in range(lam.size) if lam[i].imag > 0]
    used = set()
    order = list(idx_real)
    for i in pos:
        # its conjugate: the unused eigenvalue nearest conj(lam[i]) with negative imaginary part
        cands = [j for j in range(lam.size) if lam[j].imag < 0 and j not in used]
        j = min(cands, key=lambda j: abs(lam[j] - np.conj(lam[i])))
        used.add(j)
        order += [i, j]
    order = np.array(order)
    lam, vec = lam[order].copy(), vec[:, order].copy()
    for k in range(len(idx_real), lam.size, 2):  # exact conjugates, as cdf2rdf checks
        lam[k + 1] = np.conj(lam[k])
        vec[:, k + 1] = np.conj(vec[:, k])
    return lam, vec


def diverged(name: str, t: np.ndarray, k: int) -> SimulationError:
    """The error for a run whose state went non-finite at step ``k`` (time ``t[k]``) under law ``name``."""
    return SimulationError(f"controller '{name}': the state diverged (non-finite) at t = {t[k]:.4f} s (step {k}); "
                           f"the closed loop is unstable at this step and period")


def equilibrium_state(model: fullcar.StateSpaceModel, r0: np.ndarray) -> np.ndarray:
    """Static state for a constant road input ``r0`` (8,) with no actuator force: ``A x = -B_r r0``."""
    nu = model.n_actuators
    return np.linalg.solve(model.A, -model.B[:, nu:] @ r0)


def check_limits(force_limit: float, latency_s: float) -> None:
    """Refuse a negative or NaN force limit [N] and a negative or non-finite latency [s]."""
    if math.isnan(force_limit) or force_limit < 0:
        raise InputError(f"must be >= 0 [N], got {force_limit}", where="force limit")
    if not (math.isfinite(latency_s) and latency_s >= 0):
        raise InputError(f"must be >= 0 [s], got {latency_s}", where="latency_s")


@dataclass(frozen=True)
class Prepared:
    """A model and control law made ready for the kernels at one time step (:func:`prepare`).

    ``plant``, ``law`` and ``actuators`` are what both kernels take; the rest maps the model's
    states and outputs to the step coordinates: ``s = Vinv (x - Bw1 w)`` (the shifted state of
    :func:`chassiskit.ride.discretize.shift_foh` in the coordinates of :func:`step_coordinates`),
    ``y = C s + Du u + Dw w``. ``has_ctrl``: the law acts (actuators, and measurements or states).
    """

    plant: _kernel.Plant
    law: _kernel.Law
    actuators: _kernel.Actuators
    Vinv: np.ndarray
    Bw1: np.ndarray
    C: np.ndarray
    Du: np.ndarray
    Dw: np.ndarray
    has_ctrl: bool

    def initial_state(self, model: fullcar.StateSpaceModel, w0: np.ndarray, start: str) -> np.ndarray:
        """Step coordinates of the static equilibrium on the road sample ``w0`` (8,), or of rest."""
        x0 = equilibrium_state(model, w0) if start == "equilibrium" else np.zeros(model.A.shape[0])
        return self.Vinv @ (x0 - self.Bw1 @ w0)


def prepare(model: fullcar.StateSpaceModel, law: DiscreteLaw | None, dt: float, force_limit: float,
            latency_s: float) -> Prepared:
    """``model`` and ``law`` as the kernels run them at step ``dt`` [s]: exact discretisation
    (:func:`chassiskit.ride.discretize.discretize`), shifted state, step coordinates
    (:func:`step_coordinates`), the law's arrays (:func:`law_arrays`), the force limit [N] and the
    latency [s] in steps. Used by :func:`simulate` and :func:`chassiskit.ride.batch.simulate_batch`."""
    from . import kernel as _kernel

    nu = model.n_actuators
    Ad, Bu, Bw0, Bw1 = discretize(model.A, model.B[:, :nu], model.B[:, nu:], dt)
    Bw, Dw = shift_foh(Ad, Bu, Bw0, Bw1, model.C, model.D[:, nu:])
    la = law_arrays(model, law, dt, Bw1)
    T, _, Vinv, Bu_s, Bw_s, C_s, ad_lower, ad_upper = step_coordinates(Ad, Bu, Bw, model.C, la)
    c = np.ascontiguousarray
    kernel_law = _kernel.Law(**{name: la[name] for name in _kernel.Law._fields})
    has_ctrl = nu > 0 and (la["CmT"].shape[1] > 0 or la["LxT"].shape[0] > 0)
    return Prepared(_kernel.Plant(c(T.T), ad_lower, ad_upper, c(Bu_s.T), c(Bw_s.T)), kernel_law,
                    _kernel.Actuators(np.full(nu, float(force_limit)), int(round(latency_s / dt))),
                    Vinv, Bw1, C_s, model.D[:, :nu], Dw, has_ctrl)


def simulate(car: FullCar | fullcar.StateSpaceModel, road: WheelInput, law: DiscreteLaw | None = None, *,
             force_limit: float = DEFAULT_FORCE_LIMIT_N, latency_s: float = 0.0, kernel: str = "numba",
             start: str = "equilibrium") -> SimulationResult:
    """Simulate the full car on ``road`` with an optional control law.

    Parameters
    ----------
    car : FullCar or StateSpaceModel
        The vehicle (or its already-built model).
    road : WheelInput
        Road inputs on a uniform time grid; the simulation step is its ``dt`` [s].
    law : DiscreteLaw, optional
        Control law; ``None`` is the passive car (no actuator force).
    force_limit : float
        Actuator force limit [N], applied to every command.
    latency_s : float
        Delay from a control instant to its command being applied [s] (rounded to steps).
    kernel : {"numba", "numpy"}
        The compiled kernel or its NumPy twin.
    start : {"equilibrium", "rest"}
        Initial state: static equilibrium on the first road sample (no start-up transient), or zero.

    Raises
    ------
    SimulationError
        The state became non-finite.
    """
    model = car if isinstance(car, fullcar.StateSpaceModel) else fullcar.state_space(car)
    if kernel not in KERNEL_NAMES:
        raise InputError(f"kernel must be one of {', '.join(KERNEL_NAMES)}, got {kernel!r}", where="kernel")
    from . import kernel as _kernel

    check_limits(force_limit, latency_s)
    if start not in ("equilibrium", "rest"):
        raise InputError(f"start must be 'equilibrium' or 'rest', got {start!r}", where="start")
    t = road.t
    if t.size < 2:
        raise InputError("needs at least 2 time samples", where="road")
    dt = road.dt
    nu = model.n_actuators
    W = np.ascontiguousarray(road.r, dtype=float)
    prep = prepare(model, law, dt, force_limit, latency_s)
    n = t.size
    # Outputs that depend on the state or the road are formed in the kernel; those that are the
    # applied forces only (zero C and Dw rows: force_z_i, force_y_i) are filled from U afterwards.
    Du, Dw = prep.Du, prep.Dw
    stepped = np.flatnonzero(np.any(prep.C != 0, axis=1) | np.any(Dw != 0, axis=1))
    forces_only = np.setdiff1d(np.arange(model.C.shape[0]), stepped)
    # Column-major outputs: each channel contiguous in time (as the kernel writes and the metrics read it), and the
    # channels the kernel never writes (the passive car's forces) are zero pages never touched.
    Y = np.zeros((n, model.C.shape[0]), order="F")
    U = np.zeros((n, nu))
    SAT = np.zeros(n, dtype=np.uint8)
    z0 = prep.initial_state(model, W[0], start)
    c = np.ascontiguousarray
    # Without a law the forces stay zero: their output terms are left out (adding 0.0 to a sum that started
    # at +0.0 changes no bit), so the compiled kernel, which skips zero coefficients, never reads U, whose zero
    # pages are then never touched (the NumPy twin still multiplies by it).
    DuT = c(Du[stepped].T) if prep.has_ctrl else np.zeros((nu, stepped.size))
    outputs = _kernel.Outputs(c(prep.C[stepped].T), DuT, c(Dw[stepped].T), stepped.astype(np.int64))
    status, k = _kernel.KERNELS[kernel](prep.plant, prep.law, prep.actuators, outputs, W, z0, np.zeros(prep.law.LxT.shape[0]),
                                Y, U, SAT)
    name = law.name if law is not None else "passive"
    if status != 0:
        raise diverged(name, t, k)
    if forces_only.size and nu and law is not None:
        Y[:, forces_only] = U @ Du[forces_only].T
    return SimulationResult(t, Y, U, SAT.astype(bool), model.outputs, name, float(force_limit),
                            info={"dt_s": dt, "ctrl_every": prep.law.ctrl_every, "latency_s": latency_s, "kernel": kernel})


class _CallableModule(types.ModuleType):
    """This module, callable as :func:`simulate`: ``chassiskit.ride.simulate`` (exported by the ride
    package) is one object that is both the function scripts call and the module that code written
    before the export imported (``from chassiskit.ride import simulate as sm; sm.DiscreteLaw``)."""

    def __call__(self, *args, **kwargs):
        return simulate(*args, **kwargs)


def __getattr__(name: str):
    """``KERNELS`` (the kernels by name, :data:`chassiskit.ride.kernel.KERNELS`), importable from here as before,
    made on first use (it loads numba)."""
    if name == "KERNELS":
        from .kernel import KERNELS

        return KERNELS
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__signature__ = inspect.signature(simulate)  # what inspect and help() show for the call
sys.modules[__name__].__class__ = _CallableModule
