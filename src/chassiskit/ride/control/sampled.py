"""H-infinity designs made for a control period and a latency, verified in discrete time.

A design made in continuous time and discretised afterwards is only valid while the period is
short against the loop's dynamics: on wu2014 the robust vertical local design, Tustin-discretised,
is unstable from a 5 ms period and the centralized one at 40 ms (paper A's controllers act every
11.63 and 39.52 ms). Here the design is made for the sampled loop itself:

1. :func:`zoh_plant`: the continuous generalized plant seen by a controller that samples its
   measurements every ``period_s`` and whose command reaches the actuators ``latency_s`` later,
   held until the next one (zero-order hold; the kernel's rule, :mod:`chassiskit.ride.engine.kernels`
   step 2). A latency ``L = d P + tau`` (``0 <= tau < P``) gives ``x+ = Phi x + G1 u[k-d-1] +
   G0 u[k-d]`` with ``G0 = int_0^(P-tau) e^(A s) ds B`` and ``G1 = e^(A (P-tau)) int_0^tau e^(A s) ds
   B`` (the modified z-transform, Franklin-Powell-Workman, *Digital Control*, Sec. 4.3.4); the
   past commands are states. Road velocity and sensor noise are held too (the design's model of
   them).
2. :func:`w_plane`: the bilinear map ``z = (1 + w T/2) / (1 - w T/2)`` takes the unit disc onto
   the left half-plane and the unit circle onto the imaginary axis, so the discrete plant becomes
   a continuous one with the *same* H-infinity norm for every controller (the map is exact, not
   an approximation). Its ``D22`` (the plant's gain at ``z = -1``) is not 0; SLICOT SB10FD
   takes it as it is (measured: with ``D22`` zeroed and the controller loop-shifted back, the
   stable-controller requirement no longer held for the shifted controller, lateral, 12 ms).
3. :func:`balanced` rescales the w-plane plant's states (SLICOT TB01ID); the continuous design
   is :func:`chassiskit.ride.control.hinf.synthesize_hinf` (verified there, in the w-plane, on the
   plant with its ``D22``; controller stable), cut by
   :func:`chassiskit.ride.control.hinf.reduce_verified`, and mapped back by Tustin at
   ``T = period_s`` (the exact inverse of 2).
4. :func:`verify_discrete` then checks the result in discrete time, independently of the
   mapping: the closed loop of the discrete plant and the discrete controller has spectral
   radius < 1, and its discrete H-infinity norm, measured by SLICOT AB13DD through
   :func:`control.linfnorm` (``dico='D'``) and bounded below by a unit-circle frequency grid, is the
   verified w-plane norm.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from scipy.linalg import expm

from ...errors import InputError, SynthesisError
from ...threads import single_blas_thread
from ..discretize import hold_matrices


def delay_split(period_s: float, latency_s: float) -> tuple[int, float]:
    """``latency = d period + tau``, ``0 <= tau < period``; a ``tau`` below 1e-9 periods is 0."""
    if not (np.isfinite(period_s) and period_s > 0):
        raise InputError(f"must be > 0 [s], got {period_s!r}", where="control period")
    if not (np.isfinite(latency_s) and latency_s >= 0):
        raise InputError(f"must be >= 0 [s], got {latency_s!r}", where="latency")
    d = int(np.floor(latency_s / period_s + 1e-9))
    tau = latency_s - d * period_s
    if tau < 1e-9 * period_s:
        tau = 0.0
    return d, tau


def held_input_matrices(A: np.ndarray, B: np.ndarray, period_s: float, latency_s: float):
    """``(Phi, G0, G1, d, tau)``: ``x+ = Phi x + G0 u[k-d] + G1 u[k-d-1]`` for an input ``B`` held
    over each period and delayed by ``latency_s`` (``G1 = 0`` when ``tau = 0``)."""
    d, tau = delay_split(period_s, latency_s)
    Phi, G_full, _ = hold_matrices(A, B, period_s)
    if tau == 0.0:
        return Phi, G_full, np.zeros_like(G_full), d, tau
    _, G0, _ = hold_matrices(A, B, period_s - tau)
    _, Gt, _ = hold_matrices(A, B, tau)
    return Phi, G0, expm(A * (period_s - tau)) @ Gt, d, tau


def zoh_plant(plant: control.StateSpace, period_s: float, n_con: int, latency_s: float = 0.0) -> control.StateSpace:
    """The sampled generalized plant (discrete, ``dt = period_s``) of a continuous one (inputs ``[w, u]``).

    States ``[x, u[k-1], ..., u[k-m]]`` with ``m = d + (tau > 0)`` past commands (see the module).
    Outputs are sampled at the control instants with the force applied there: ``u[k-d]`` when
    ``tau = 0``, else ``u[k-d-1]``.
    """
    A, B, C, D = (np.asarray(M, float) for M in (plant.A, plant.B, plant.C, plant.D))
    nx, m_in = B.shape
    nw = m_in - n_con
    Phi, Gw, _ = hold_matrices(A, B[:, :nw], period_s)
    _, G0, G1, d, tau = held_input_matrices(A, B[:, nw:], period_s, latency_s)
    m = d + (1 if tau > 0 else 0)
    nq = m * n_con
    n = nx + nq

    def pick(j):
        """(state columns, input columns) that give ``u[k-j]``."""
        Sq, Su = np.zeros((n_con, n)), np.zeros((n_con, n_con))
        if j == 0:
            Su[:] = np.eye(n_con)
        else:
            Sq[:, nx + (j - 1) * n_con: nx + j * n_con] = np.eye(n_con)
        return Sq, Su

    Ad = np.zeros((n, n))
    Bd = np.zeros((n, m_in))
    Ad[:nx, :nx] = Phi
    Bd[:nx, :nw] = Gw
    for G, j in ((G0, d), (G1, d + 1)):
        if j > m and not np.any(G):
            continue
        Sq, Su = pick(j)
        Ad[:nx] += G @ Sq
        Bd[:nx, nw:] += G @ Su
    if m:
        Bd[nx:nx + n_con, nw:] = np.eye(n_con)
        for j in range(1, m):
            Ad[nx + j * n_con: nx + (j + 1) * n_con, nx + (j - 1) * n_con: nx + j * n_con] = np.eye(n_con)
    Sq, Su = pick(d + (1 if tau > 0 else 0))
    Cd = np.hstack([C, np.zeros((C.shape[0], nq))]) + D[:, nw:] @ Sq
    Dd = np.hstack([D[:, :nw], D[:, nw:] @ Su])
    return control.ss(Ad, Bd, Cd, Dd, period_s)


def w_plane(sys: control.StateSpace) -> control.StateSpace:
    """The continuous system ``G_w(w) = G_d((1 + w T/2) / (1 - w T/2))`` of a discrete one (``T = sys.dt``).

    With ``M = (I + A)^-1`` and ``a = 2 / T``: ``A_w = a (A - I) M``, ``B_w = sqrt(2a) M B``,
    ``C_w = sqrt(2a) C M``, ``D_w = D - C M B`` (derived from ``zI - A = (I + A)(wI - A_w) / (a - w)``).
    """
    T = float(sys.dt)
    A, B, C, D = (np.asarray(M, float) for M in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    I = np.eye(n)
    if np.linalg.cond(I + A) > 1e12:
        raise SynthesisError("the sampled plant has a pole at z = -1: no bilinear image")
    M = np.linalg.inv(I + A)
    a = 2.0 / T
    s = np.sqrt(2.0 * a)
    return control.ss(a * (A - I) @ M, s * M @ B, s * C @ M, D - C @ M @ B)


def balanced(sys: control.StateSpace) -> control.StateSpace:
    """``sys`` in diagonally scaled state coordinates (SLICOT TB01ID, ``job='A'``): the same
    input-output map, better conditioned for the Riccati solvers.

    The sampled plants mix states of very different sizes (positions [m], velocities, the
    delayed commands [N]); unscaled, SB10FD failed at every gamma on the centralized w-plane
    plant at 1 ms / 1 ms and 10 ms / 10 ms (X- or Y-Riccati not solved, or an unstable closed
    loop from a "successful" call), and scaled it gives a verified design at each (norm 28.39).
    """
    import slycot

    A, B, C = (np.array(M, float, order="F") for M in (sys.A, sys.B, sys.C))
    if A.size == 0:
        return sys
    _, A, B, C, _ = slycot.tb01id(A.shape[0], B.shape[1], C.shape[0], 0.0, A, B, C, job="A")
    return control.ss(A, B, C, np.asarray(sys.D, float))


def closed_loop_discrete(plant: control.StateSpace, K: control.StateSpace, n_meas: int, n_con: int) -> control.StateSpace:
    """Lower LFT ``w -> z`` of a discrete plant closed by a discrete ``u = K y`` (same period)."""
    from .hinf import closed_loop

    as_c = lambda s: control.ss(s.A, s.B, s.C, s.D)
    cl = closed_loop(as_c(plant), as_c(K), n_meas, n_con)
    return control.ss(cl.A, cl.B, cl.C, cl.D, plant.dt)


@dataclass(frozen=True)
class DiscreteCheck:
    """What :func:`verify_discrete` measured: spectral radius, AB13DD norm, grid lower bound."""

    spectral_radius: float
    norm: float
    norm_grid: float
    controller_radius: float


def verify_discrete(plant_d: control.StateSpace, Kd: control.StateSpace, n_meas: int, n_con: int,
                    gamma: float, rtol: float = 1e-3, n_grid: int = 400) -> DiscreteCheck:
    """Check a discrete design in discrete time; raises :class:`SynthesisError` when it fails.

    Passes when the closed loop's spectral radius is < 1 and its discrete H-infinity norm (AB13DD
    via :func:`control.linfnorm`, and the largest gain on a ``n_grid``-point unit-circle grid, a
    lower bound computed apart: the larger of the two) is at most ``gamma (1 + rtol)``.
    """
    cl = closed_loop_discrete(plant_d, Kd, n_meas, n_con)
    Acl = np.asarray(cl.A, float)
    rho = float(np.max(np.abs(np.linalg.eigvals(Acl)))) if Acl.size else 0.0
    Ak = np.asarray(Kd.A, float)
    rho_k = float(np.max(np.abs(np.linalg.eigvals(Ak)))) if Ak.size else 0.0
    if not rho < 1.0:
        raise SynthesisError(f"sampled closed loop unstable: spectral radius {rho:.6g}")
    norm = float(control.linfnorm(cl, tol=1e-8)[0])
    T = float(plant_d.dt)
    omega = np.linspace(0.0, np.pi / T, n_grid)
    B, C, D = (np.asarray(M, float) for M in (cl.B, cl.C, cl.D))
    I = np.eye(Acl.shape[0])
    grid = max(np.linalg.svd(C @ np.linalg.solve(np.exp(1j * w * T) * I - Acl, B) + D, compute_uv=False)[0] for w in omega)
    # AB13DD's estimate can sit below the grid's lower bound (measured: 25.8426 against 25.8436,
    # 4e-5 relative, vertical 20 ms / 20 ms), so the larger of the two is what is compared
    if max(norm, grid) > gamma * (1.0 + rtol):
        raise SynthesisError(f"sampled closed-loop norm {norm:.6g} (AB13DD; unit-circle grid {grid:.6g}) "
                             f"exceeds the verified w-plane norm {gamma:.6g}")
    return DiscreteCheck(rho, max(norm, float(grid)), float(grid), rho_k)


@dataclass(frozen=True)
class SampledDesign:
    """A verified design for one control period and latency.

    Attributes
    ----------
    controller : control.StateSpace
        Discrete controller (``dt = period_s``), ``u[k] = K y[k]``.
    w_design : HinfDesign
        The verified w-plane design (its ``gamma_verified`` is the discrete loop's norm).
    period_s, latency_s : float
        What it was designed for [s].
    check : DiscreteCheck
        The discrete-time verification.
    """

    controller: control.StateSpace
    w_design: object
    period_s: float
    latency_s: float
    check: DiscreteCheck

    @property
    def gamma_verified(self) -> float:
        return self.check.norm


@single_blas_thread
def design(plant: control.StateSpace, n_meas: int, n_con: int, period_s: float, latency_s: float = 0.0, *,
           name: str = "plant", gamma_tol: float = 1e-3, reduce: bool = True, accept=None) -> SampledDesign:
    """Verified H-infinity design of the continuous generalized plant ``plant`` for a period and latency.

    ``accept(Kd)``, optional, must also hold for the (reduced) discrete controller (e.g. a
    robustness check); the full-order design is kept when no reduced one passes it.
    """
    from .hinf import reduce_verified, synthesize_hinf

    Gd = zoh_plant(plant, period_s, n_con, latency_s)
    Gw = balanced(w_plane(Gd))
    back = lambda K: control.sample_system(K, period_s, method="bilinear")
    label = f"{name} (sampled {period_s * 1e3:g} ms, latency {latency_s * 1e3:g} ms)"
    d = synthesize_hinf(Gw, n_meas, n_con, name=label, gamma_tol=gamma_tol, stable_controller=True,
                        compare_hinfsyn=False)
    full = d
    if reduce:
        ok = None if accept is None else (lambda K: accept(back(K)))
        d = reduce_verified(d, Gw, n_meas, n_con, gamma_tol=1e-4, accept=ok)
    Kd = back(d.controller)
    if accept is not None and not accept(Kd):
        d, Kd = full, back(full.controller)
        if not accept(Kd):
            raise SynthesisError(f"{label}: the design fails its acceptance check")
    check = verify_discrete(Gd, Kd, n_meas, n_con, d.gamma_verified, rtol=max(gamma_tol, 1e-4) + 1e-6)
    return SampledDesign(Kd, d, float(period_s), float(latency_s), check)
