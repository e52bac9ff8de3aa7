"""The law type: a discrete-time linear control law on named signals, with the features the engine runs.

A :class:`DiscreteLaw` is data: its matrices, its period, the measurements it reads, and the
optional features every simulator and code generator treats alike: an allocation of its commands
to the actuators, semi-active actuators, a carried force-limit error, an end-stop guard
(:class:`TravelGuard`), a feedforward from the road (:class:`RoadFeedforward`) and anti-windup
(a back-calculation of the force the limit took off into the law's state, ``anti_windup``). Control
designs (:mod:`chassiskit.ride.control`) build laws; the engine (:mod:`chassiskit.ride.engine`)
runs them; neither imports the other.

The block layout (:func:`block_groups`, :func:`grouped`, :func:`law_blocks`) is how the engine
and the code generators evaluate a law: the connected components of its matrix's nonzero
pattern, blocks of one shape side by side.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from ..errors import InputError

#: Actuators of the full car, in command order (:data:`chassiskit.ride.fullcar.ACTUATORS`).
N_ACTUATORS = 8


@dataclass(frozen=True)
class TravelGuard:
    """An end-stop guard: a nonlinear travel protection added to a vertical corner's command.

    For corner ``i`` with measured travel ``x`` [m] (extension positive) and extension velocity
    ``v`` [m/s]: ``p = x + lead_s v``, ``e = |p| - threshold_m``, and where ``e > 0`` the
    command gets ``-sign(p) stiffness_n_per_m e``. Inside the threshold the command is the
    linear law's, unchanged to the bit. It is applied after the allocation and the feedforward,
    before the carried error and the force limit. Why the hierarchical law carries one:
    :mod:`chassiskit.ride.control.travel_guard`.

    Attributes
    ----------
    threshold_m : float
        Projected travel magnitude [m] beyond which the guard acts.
    stiffness_n_per_m : float
        Force per metre of projected travel beyond the threshold [N/m].
    lead_s : float
        Projection time [s]: the travel used is ``x + lead_s * v``.
    corners : tuple of int
        Corners (1-4) whose vertical actuator is guarded.
    """

    threshold_m: float = 0.09
    stiffness_n_per_m: float = 1.0e5
    lead_s: float = 0.02
    corners: tuple[int, ...] = (1, 2, 3, 4)

    def __post_init__(self):
        for name, least, strict in (("threshold_m", 0.0, True), ("stiffness_n_per_m", 0.0, True), ("lead_s", 0.0, False)):
            v = getattr(self, name)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v) and (v > least if strict else v >= least)
            if not ok:
                raise InputError(f"must be a finite number {'>' if strict else '>='} {least:g}, got {v!r}",
                                 where=f"travel_guard.{name}")
        if not self.corners or any(c not in (1, 2, 3, 4) for c in self.corners) or len(set(self.corners)) != len(self.corners):
            raise InputError(f"must be distinct corners among 1-4, got {self.corners!r}", where="travel_guard.corners")

    def signals(self) -> tuple[str, ...]:
        """The measurements the guard needs: travel and extension velocity of each guarded corner."""
        return tuple(s for c in self.corners for s in (f"susp_travel_{c}", f"susp_vel_{c}"))

    def force(self, travel, velocity) -> np.ndarray:
        """The guard's force [N] for travel [m] and extension velocity [m/s] (arrays of one shape),
        written with NumPy (the engine's scalar form is :func:`chassiskit.ride.engine.kernels.travel_guard`)."""
        p = np.asarray(travel, float) + self.lead_s * np.asarray(velocity, float)
        e = np.maximum(np.abs(p) - self.threshold_m, 0.0)
        return -np.sign(p) * self.stiffness_n_per_m * e


def guard_arrays(guard: TravelGuard | None, measurements, n_actuators: int = N_ACTUATORS) -> tuple[np.ndarray, np.ndarray]:
    """``index`` (n_actuators, 2) int, the travel and velocity positions among ``measurements``;
    ``par`` (n_actuators, 3) float, ``[threshold, stiffness, lead]`` per actuator, stiffness 0 where
    unguarded (corner ``c`` is actuator ``c - 1``). ``guard=None`` gives all zeros (no guard).

    Raises
    ------
    InputError
        A signal the guard needs is not among the law's measurements.
    """
    index = np.zeros((n_actuators, 2), dtype=np.int64)
    par = np.zeros((n_actuators, 3))
    if guard is None:
        return index, par
    meas = list(measurements)
    for c in guard.corners:
        for j, name in enumerate((f"susp_travel_{c}", f"susp_vel_{c}")):
            if name not in meas:
                raise InputError(f"the travel guard needs '{name}' among the law's measurements", where="travel_guard")
            index[c - 1, j] = meas.index(name)
        par[c - 1] = (guard.threshold_m, guard.stiffness_n_per_m, guard.lead_s)
    return index, par


@dataclass(frozen=True)
class RoadFeedforward:
    """A command added at each control instant that depends on the current road sample alone.

    ``cycle(r, params, out)`` writes the forces [N] (``out``, one per actuator) for the road
    sample ``r`` (8,) [m] in place: a numba-compiled function, so a generated law can call it
    once per cycle as an ECU would. ``rows(R, params, OUT)`` does the same for every row of
    ``R`` (n, 8) at once (compiled), and ``rows_twin`` is that function interpreted, with no
    compiled code inside (the engine's NumPy twin uses it). Because the forces depend on the
    road only, the engine evaluates them for all control instants before it steps the car and
    adds them to the commands: the feedforward is data to the engine, whatever law made it.

    Attributes
    ----------
    name : str
        What it is (shown in messages).
    params : ndarray
        The parameter vector the functions take.
    cycle, rows, rows_twin : callable
        See above.
    """

    name: str
    params: np.ndarray
    cycle: Callable
    rows: Callable
    rows_twin: Callable

    def forces(self, R: np.ndarray, compiled: bool = True, n_actuators: int = N_ACTUATORS) -> np.ndarray:
        """The feedforward forces [N] for the road samples ``R`` (n, 8) [m]: array (n, n_actuators)."""
        R = np.ascontiguousarray(R, dtype=float)
        out = np.zeros((R.shape[0], n_actuators))
        (self.rows if compiled else self.rows_twin)(R, np.ascontiguousarray(self.params, dtype=float), out)
        return out


@dataclass(frozen=True)
class DiscreteLaw:
    """A discrete-time linear control law on named measurements, run every ``period_s``.

    ``xc+ = Ac xc + Bc m``, ``u = Cc xc + Dc m`` with ``m`` the signals named in
    ``measurements`` (see :meth:`chassiskit.ride.fullcar.StateSpaceModel.signal_rows`) and
    ``u`` the 8 actuator forces [N] (times ``allocation`` when given: a constant map of the
    controllers' requests to the actuators, kept apart so that the controllers stay separate
    blocks). Actuators flagged in ``semi_active`` produce force only where a damper could
    (``u * v_ext <= 0`` with ``v_ext`` the signal named in ``vrel``).

    Attributes
    ----------
    name : str
        The law's name (``"lqr"``, ``"hierarchical"``, ...).
    measurements : tuple of str
        The signals the law reads, in the order of the columns of ``Bc`` and ``Dc``.
    Ac, Bc, Cc, Dc : ndarray
        The law's matrices (SI: commands in N).
    period_s : float
        Control period [s].
    semi_active : tuple of bool
        Per actuator: a damper, which can only dissipate.
    vrel : tuple of str or None
        Per semi-active actuator: the measurement that is its extension velocity [m/s].
    feedforward : RoadFeedforward, optional
        A command from the road sample, added after the allocation.
    carry_error : bool
        Add the part of the previous command the force limit cut off to the next command, once.
    info : dict
        What the design reports (``gamma``, ``synthesis_s``, ...).
    allocation : ndarray (8, 8), optional
        ``T``: the commands are ``T (Cc xc + Dc m)``; ``None`` is the identity.
    travel_guard : TravelGuard, optional
        An end-stop guard on vertical corners.
    anti_windup : ndarray (n_states, 8), optional
        ``Aw``: after the force limit, ``xc+ <- xc+ + Aw (f - c)`` with ``c`` the command as it
        enters the limit stage (after the allocation, the feedforward and the guard; before the
        carried error, the semi-active rule and the clip) and ``f`` the force applied. Where nothing
        limits the command ``f - c`` is exactly 0 and the state is the law's own, bit for bit.
        With the limit active for a while the state follows ``(Ac - Aw T Cc)``, which the law that
        sets ``Aw`` makes stable (:mod:`chassiskit.ride.control.anti_windup`). ``None``: none.
    """

    name: str
    measurements: tuple[str, ...]
    Ac: np.ndarray
    Bc: np.ndarray
    Cc: np.ndarray
    Dc: np.ndarray
    period_s: float
    semi_active: tuple[bool, ...] = (False,) * N_ACTUATORS
    vrel: tuple[str | None, ...] = (None,) * N_ACTUATORS
    feedforward: RoadFeedforward | None = None
    carry_error: bool = False
    info: dict = field(default_factory=dict)
    allocation: np.ndarray | None = None
    travel_guard: TravelGuard | None = None
    anti_windup: np.ndarray | None = None

    def composed(self) -> "DiscreteLaw":
        """The same law with its allocation folded into ``Cc`` and ``Dc`` (for analysis: one linear map)."""
        if self.allocation is None:
            return self
        return replace(self, Cc=self.allocation @ self.Cc, Dc=self.allocation @ self.Dc, allocation=None)


def law_matrix(law: DiscreteLaw) -> np.ndarray:
    """``L = [[Cc, Dc], [Ac, Bc]]``: the law as one map of ``[xc; m]`` to ``[u; xc+]`` (before any allocation)."""
    return np.block([[law.Cc, law.Dc], [law.Ac, law.Bc]]) if law.Ac.size else np.hstack([law.Cc, law.Dc])


def component_labels(link: np.ndarray) -> np.ndarray:
    """Labels of the connected components of a graph given by its symmetric boolean adjacency matrix,
    numbered in the order of their lowest node (as ``scipy.sparse.csgraph.connected_components``
    numbers them; tested equal). A breadth-first search on the dense pattern: the graphs here
    have tens of nodes."""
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
    (state ``q`` of block ``b`` at ``s0 + q nb + b``), so the engine reads them without a gather.
    Signals and commands are unchanged; only the order of the law's internal sums changes."""
    nc = law.Ac.shape[0]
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
    px, pm = np.array(px, dtype=np.int64), np.array(pm, dtype=np.int64)
    return replace(law, measurements=tuple(law.measurements[j] for j in pm), Ac=law.Ac[np.ix_(px, px)],
                   Bc=law.Bc[np.ix_(px, pm)], Cc=law.Cc[:, px], Dc=law.Dc[:, pm],
                   anti_windup=None if law.anti_windup is None else np.asarray(law.anti_windup, float)[px])


def law_blocks(law: DiscreteLaw) -> dict:
    """The law (ordered by :func:`grouped`) as dense blocks, blocks of one shape evaluated together.

    ``L = [[Cc, Dc], [Ac, Bc]]`` acting on ``[xc; m]`` splits into the connected components of
    its nonzero pattern: for paper A's eight local controllers one block each (two groups of four
    alike), for a centralized law one dense block. ``B = (shape, rows, vals, zero_rows)`` is
    what the engine evaluates each control cycle (:func:`chassiskit.ride.engine.kernels.blocks_mv`,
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


def driven_actuators(law: DiscreteLaw | None, n_actuators: int = N_ACTUATORS) -> tuple[int, ...]:
    """The actuators (command indices) the law can command: a nonzero row of its composed ``[Cc, Dc]``,
    a road feedforward (all), a guarded corner or a semi-active actuator. ``None`` (the passive car):
    all of them. A law on four vertical actuators drives ``(0, 1, 2, 3)``; its other commands are 0.

    Examples
    --------
    >>> import numpy as np
    >>> law = DiscreteLaw("p", ("susp_vel_1",), np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((8, 0)),
    ...                   np.eye(8, 1) * -1000.0, 0.001)
    >>> driven_actuators(law)
    (0,)
    """
    if law is None or law.feedforward is not None:
        return tuple(range(n_actuators))
    c = law.composed()
    rows = np.any(np.hstack([c.Cc, c.Dc]) != 0.0, axis=1)
    for i, semi in enumerate(law.semi_active):
        rows[i] |= bool(semi)
    if law.travel_guard is not None:
        for corner in law.travel_guard.corners:
            rows[corner - 1] = True
    return tuple(int(i) for i in np.flatnonzero(rows))


def multiply_adds(law: DiscreteLaw) -> int:
    """Multiply-adds of one cycle of the law's linear part (its nonzeros and its allocation's; a
    road feedforward's own arithmetic is not included)."""
    return law_blocks(grouped(law))["macs"]


def noise_commands(law: DiscreteLaw, noise: np.ndarray) -> np.ndarray:
    """The commands [N] a measurement noise sequence alone makes the law issue: array (n, 8), row
    ``j`` added to the command of control instant ``j``.

    ``noise`` (n, len(measurements)) is added to the law's measurements at its control instants
    [each measurement's unit]. The law is linear in its measurements, and its state starts at zero,
    so the command of the noisy measurements is the noise-free command plus this response
    (superposition: ``xc+ = Ac xc + Bc n``, ``u = T (Cc xc + Dc n)`` from ``xc = 0``); what follows
    the linear law (the road feedforward, the end-stop guard, the carried error, the force limit,
    semi-active clipping, the anti-windup's back-calculation of what the limit took off) acts on the
    sum. The engine adds it as it adds a road feedforward, so the
    compiled kernels run unchanged; the guard and semi-active clipping read their own signals free
    of noise.
    """
    law = law.composed()
    N = np.asarray(noise, dtype=float)
    if N.ndim != 2 or N.shape[1] != len(law.measurements):
        raise InputError(f"measurement noise must have shape (n, {len(law.measurements)}), got {N.shape}",
                         where=f"controller '{law.name}'")
    if law.Ac.shape[0] == 0:
        return N @ law.Dc.T
    X = np.zeros((N.shape[0], law.Ac.shape[0]))
    BN = N @ law.Bc.T
    x = np.zeros(law.Ac.shape[0])
    for j in range(N.shape[0]):  # the controller's states over the noise (tens of states: a loop is cheap)
        X[j] = x
        x = law.Ac @ x + BN[j]
    return X @ law.Cc.T + N @ law.Dc.T
