"""A model and a control law made ready for the kernels at one time step: the one prepared object both kernels run.

Importing this module loads neither numba nor SciPy's linear algebra (they are imported on first
use), so code that builds and checks cases without running them stays light.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError, SimulationError
from .. import fullcar
from ..discretize import discretize, shift_foh
from ..law import DiscreteLaw, RoadFeedforward, grouped, guard_arrays, law_blocks
from .arrays import Actuators, Elements, Law, Plant
from .coordinates import step_coordinates

#: The kernels by name (:data:`chassiskit.ride.engine.kernels.KERNELS`), named here without loading numba.
KERNEL_NAMES = ("numba", "numpy")


def law_arrays(model: fullcar.StateSpaceModel, law: DiscreteLaw | None, dt: float, Bw1: np.ndarray) -> dict:
    """The arrays the kernels run ``law`` with on ``model`` at step ``dt`` [s] (``None``: no law).

    Keys (the fields of :class:`chassiskit.ride.engine.arrays.Law`, plus ``macs``): ``CmT``, ``DmuT``,
    ``DmwT`` the law's measurement rows ``m = Cm x + Dmu u + Dmw w`` transposed (``Dmw`` for the
    shifted state of :func:`chassiskit.ride.discretize.shift_foh`, whose ``Bw1`` is given);
    ``B`` the law in dense blocks (:func:`chassiskit.ride.law.law_blocks`) and ``LxT``, ``LmT`` the
    same law as two dense maps of ``xc`` and ``m`` (the batched kernel's); ``TT`` the allocation
    transposed (empty: none); ``ctrl_every`` the period in steps; ``passive_mask`` the semi-active
    actuators and ``vrel_index`` each one's extension velocity among the measurements;
    ``carry_error``; ``guard_index``, ``guard_par`` the end-stop guard (:func:`chassiskit.ride.law.guard_arrays`);
    ``AwT`` the anti-windup gain transposed (``(0, 0)``: none).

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
                    carry_error=False,
                    guard_index=np.zeros((nu, 2), dtype=np.int64), guard_par=np.zeros((nu, 3)), AwT=np.zeros((0, 0)))
    ctrl_every = control_steps(law, dt)
    nc = law.Ac.shape[0]
    nm = len(law.measurements)
    shapes = {"Ac": (nc, nc), "Bc": (nc, nm), "Cc": (nu, nc), "Dc": (nu, nm), "anti_windup": (nc, nu)}
    for name, shape in shapes.items():
        if getattr(law, name) is not None and np.shape(getattr(law, name)) != shape:
            raise InputError(f"{name} has shape {np.shape(getattr(law, name))}, expected {shape}", where=f"controller '{law.name}'")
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
    guard_index, guard_par = guard_arrays(law.travel_guard, law.measurements, nu)
    return dict(CmT=c(Cm.T), DmuT=c(Dm[:, :nu].T), DmwT=c((Dm[:, nu:] + Cm @ Bw1).T),  # shifted state: see shift_foh
                LxT=c(np.vstack([law.Cc, law.Ac]).T, dtype=float), LmT=c(np.vstack([law.Dc, law.Bc]).T, dtype=float),
                **law_blocks(law),
                TT=np.zeros((0, 0)) if law.allocation is None else c(np.asarray(law.allocation, dtype=float).T),
                ctrl_every=ctrl_every, passive_mask=np.array(law.semi_active, dtype=np.bool_), vrel_index=vrel_index,
                carry_error=bool(law.carry_error), guard_index=guard_index, guard_par=guard_par,
                AwT=np.zeros((0, 0)) if law.anti_windup is None or nc == 0 else c(np.asarray(law.anti_windup, dtype=float).T))


def control_steps(law: DiscreteLaw, dt: float) -> int:
    """The law's period in time steps of ``dt`` [s].

    Raises
    ------
    InputError
        The period is not a whole multiple of ``dt``.
    """
    ratio = law.period_s / dt
    ctrl_every = int(round(ratio))
    if ctrl_every < 1 or abs(ratio - ctrl_every) > 1e-6 * ratio:
        raise InputError(f"control period {law.period_s:g} s must be a whole multiple of the time step {dt:g} s",
                         where="control_period_s")
    return ctrl_every


def latency_steps(latency_s: float, dt: float) -> int:
    """The latency [s] in time steps of ``dt`` [s].

    Raises
    ------
    InputError
        The latency is not a whole number of steps (it would be rounded without a word).
    """
    ratio = latency_s / dt
    k = int(round(ratio))
    if abs(ratio - k) > 1e-6 * max(1.0, ratio):
        lo, hi = math.floor(ratio) * dt, math.ceil(ratio) * dt
        raise InputError(f"must be a whole number of time steps of {dt:g} s, got {latency_s:g} s ({lo:g} s or {hi:g} s?)",
                         where="latency_s")
    return k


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
    :func:`chassiskit.ride.discretize.shift_foh` in the coordinates of
    :func:`chassiskit.ride.engine.coordinates.step_coordinates`), ``y = C s + Du u + Dw w``.
    ``has_ctrl``: the law acts (actuators, and measurements or states). ``feedforward``: the
    law's road feedforward, or None.
    """

    plant: Plant
    law: Law
    actuators: Actuators
    Vinv: np.ndarray
    Bw1: np.ndarray
    C: np.ndarray
    Du: np.ndarray
    Dw: np.ndarray
    has_ctrl: bool
    feedforward: RoadFeedforward | None = None
    V: np.ndarray | None = None  # step coordinates -> shifted model state, s = Vinv z
    elements: Elements | None = None  # the nonlinear elements (element_arrays), None: the linear car

    def initial_state(self, model: fullcar.StateSpaceModel, w0: np.ndarray, start) -> np.ndarray:
        """Step coordinates of the static equilibrium on the road sample ``w0`` (8,), of rest, or of the model
        state ``start`` (an array)."""
        if isinstance(start, np.ndarray):
            x0 = start
        else:
            x0 = equilibrium_state(model, w0) if start == "equilibrium" else np.zeros(model.A.shape[0])
        return self.Vinv @ (x0 - self.Bw1 @ w0)

    def feedforward_forces(self, W: np.ndarray, kernel: str = "numba") -> np.ndarray:
        """The road feedforward at every control instant of the road samples ``W`` (n, 8): array
        (n_ctrl, nu) [N], or (0, nu) when the law has none (what the kernels take as ``FF``).
        ``kernel="numpy"`` evaluates it interpreted, as the NumPy twin runs everything."""
        nu = self.actuators.u_max.shape[0]
        if self.feedforward is None or not self.has_ctrl:
            return np.zeros((0, nu))
        return self.feedforward.forces(W[::self.law.ctrl_every], compiled=kernel == "numba", n_actuators=nu)


def prepare(model: fullcar.StateSpaceModel, law: DiscreteLaw | None, dt: float, force_limit: float,
            latency_s: float) -> Prepared:
    """``model`` and ``law`` as the kernels run them at step ``dt`` [s]: exact discretisation
    (:func:`chassiskit.ride.discretize.discretize`), shifted state, step coordinates
    (:func:`chassiskit.ride.engine.coordinates.step_coordinates`), the law's arrays
    (:func:`law_arrays`), the force limit [N] and the latency [s] in steps."""
    nu = model.n_actuators
    Ad, Bu, Bw0, Bw1 = discretize(model.A, model.B[:, :nu], model.B[:, nu:], dt)
    Bw, Dw = shift_foh(Ad, Bu, Bw0, Bw1, model.C, model.D[:, nu:])
    la = law_arrays(model, law, dt, Bw1)
    T, V, Vinv, Bu_s, Bw_s, C_s, ad_lower, ad_upper = step_coordinates(Ad, Bu, Bw, model.C, la)
    c = np.ascontiguousarray
    kernel_law = Law(**{name: la[name] for name in Law._fields})
    has_ctrl = nu > 0 and (la["CmT"].shape[1] > 0 or la["LxT"].shape[0] > 0)
    el = None if model.nonlinear is None else element_arrays(model, law, dt, V, Vinv, Bu, Bw0, Bw1)
    return Prepared(Plant(c(T.T), ad_lower, ad_upper, c(Bu_s.T), c(Bw_s.T)), kernel_law,
                    Actuators(np.full(nu, float(force_limit)), latency_steps(latency_s, dt)),
                    Vinv, Bw1, C_s, model.D[:, :nu], Dw, has_ctrl, None if law is None else law.feedforward, V, el)


def element_arrays(model: fullcar.StateSpaceModel, law: DiscreteLaw | None, dt: float, V: np.ndarray, Vinv: np.ndarray,
                   Bu: np.ndarray, Bw0: np.ndarray, Bw1: np.ndarray) -> Elements:
    """The nonlinear elements of ``model`` (:attr:`~chassiskit.ride.fullcar.StateSpaceModel.nonlinear`) as the
    nonlinear kernel runs them at step ``dt`` [s], in the step coordinates ``s = Vinv z`` of the shifted state
    ``z = x - Bw1 w``: signal rows ``Sn V`` and ``Dn + Sn Bw1`` (as the law's measurements, :func:`law_arrays`);
    the force inputs held over a step (zero-order hold) in step coordinates; the measurements' feedthrough of
    the forces in the law's measurement order (:func:`chassiskit.ride.law.grouped`). The step is checked first
    (:func:`chassiskit.ride.nonlinear.check_step`).

    The held force inputs need no exponential of their own: along suspension i the input is the actuator
    ``fz_i``'s (``Bu`` column i), and a force on wheel i is the road input's column over the tyre's
    stiffness, whose zero-order hold is ``(Bw0 + Bw1) / k`` (``discretize``'s first-order hold split).
    """
    from ..nonlinear import SIGNALS, check_step, max_tangent_stiffness

    nl = model.nonlinear
    check_step(nl, dt)
    nu = model.n_actuators
    Sn, Dn = model.signal_rows(SIGNALS)
    road_hold = Bw0 + Bw1
    Ga = np.hstack([Bu[:, :4], road_hold[:, :4] / nl.tire_kz, road_hold[:, 4:8] / nl.tire_ky])
    if law is None:
        DmnT = np.zeros((nl.Bn.shape[1], 0))
    else:
        names = grouped(law).measurements
        DmnT = model.nonlinear_feedthrough(names).reshape(len(names), -1).T
    lag = 0.0 if nl.bandwidth_hz is None else math.exp(-2.0 * math.pi * nl.bandwidth_hz * dt)
    rate = math.inf if nl.rate_limit_n_per_s is None else nl.rate_limit_n_per_s * dt
    S = Sn @ V
    BnT = (Vinv @ Ga).T
    need = np.zeros(len(SIGNALS), dtype=np.bool_)
    has_stops = bool(np.isfinite(nl.stops[:, [0, 3]]).any())
    need[0:4] = has_stops or bool(nl.curve_n.any())
    need[4:8] = bool(nl.curve_n.any())
    need[8:12] = bool(np.isfinite(nl.static_defl).any())
    c = np.ascontiguousarray
    Dnw = Dn[:, nu:] + Sn @ Bw1
    every = np.where(need[:, None], S, 0.0)  # the signals formed every step, side by side
    lo, hi = _support(every[need]) if need.any() else (np.zeros(1, np.int64), np.zeros(1, np.int64))
    s_lo, s_hi = int(lo.min()), int(hi.max())
    return Elements(c(S), *_support(S), c(Dnw), c(every.T), c(np.where(need[:, None], Dnw, 0.0).T), s_lo, s_hi,
                    need[::4].copy(),
                    c(BnT), *_support(BnT), c(DmnT),
                    bool(np.any(DmnT != 0.0)), bool(nl.active_forces[0]), bool(nl.active_forces[4]), c(nl.curve_v),
                    c(nl.curve_f), c(_slopes(nl.curve_v, nl.curve_f, nl.curve_n)), c(nl.curve_n), c(nl.damping_lin),
                    c(nl.stops), c(nl.static_defl), c(nl.tire_kz), c(nl.tire_ky), c(max_tangent_stiffness(nl, dt)),
                    float(lag), float(rate), bool(nl.has_actuator_dynamics))


def _support(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row of ``M``, the range ``[lo, hi)`` holding its nonzeros (``lo = hi = 0``: none)."""
    nz = M != 0.0
    any_ = nz.any(axis=1)
    lo = np.where(any_, nz.argmax(axis=1), 0)
    hi = np.where(any_, M.shape[1] - nz[:, ::-1].argmax(axis=1), 0)
    return lo.astype(np.int64), hi.astype(np.int64)


def _slopes(cv: np.ndarray, cf: np.ndarray, cn: np.ndarray) -> np.ndarray:
    """Slope of each damper curve's segments [N s/m], ``(cf[j + 1] - cf[j]) / (cv[j + 1] - cv[j])`` (0 past a curve's end)."""
    out = np.zeros_like(cf)
    for i, n in enumerate(cn):
        if n > 1:
            out[i, :n - 1] = np.diff(cf[i, :n]) / np.diff(cv[i, :n])
    return out
