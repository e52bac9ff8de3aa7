"""LQR designed for a control period and a latency: the continuous cost, integrated exactly over the sampled loop.

A continuous LQR gain applied every 40 ms is not the optimum of the sampled loop (and need not
be stable). Here the design is the discrete optimum of the *same* continuous cost
``J = int (x' Q x + 2 x' N u + u' R u) dt`` for the loop a controller really runs: it samples
the state every ``period_s``, and its command reaches the actuators ``latency_s`` later and is
held until the next one arrives (zero-order hold; the kernel's rule, the plant of
:func:`chassiskit.ride.control.sampled.zoh_plant`).

With ``latency = d P + tau`` (``0 <= tau < P``) the force over ``[kP, kP + tau)`` is ``u[k-d-1]``
and over ``[kP + tau, (k+1)P)`` it is ``u[k-d]``; the past commands are states. Over each piece
of length ``h`` with the force ``v`` held, the cost is ``[x0; v]' Qh [x0; v]`` with
``Qh = int_0^h e^(F' s) Qc e^(F s) ds``, ``F = [[A, B], [0, 0]]``, ``Qc = [[Q, N], [N', R]]``,
computed by Van Loan's block exponential (C. F. Van Loan, "Computing integrals involving the
matrix exponential", IEEE TAC 23(3), 1978; Franklin, Powell and Workman, *Digital Control of
Dynamic Systems*, Sec. 9.4.4). Summing the pieces gives the discrete cost
``sum [xi; u]' H [xi; u]`` of the augmented state ``xi = [x, u[k-1], ..., u[k-m]]``, solved by
:func:`control.dlqr` with its cross term. As the period goes to 0 at zero latency the gain
tends to the continuous one (tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from scipy.linalg import expm

from .sampled import delay_split


def piece_cost(A: np.ndarray, B: np.ndarray, Qc: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """``(E, Qh)`` over one piece of length ``h`` [s] with the input held.

    ``E = e^(F h)`` (so ``[x(h); v] = E [x0; v]``) and ``Qh = int_0^h e^(F' s) Qc e^(F s) ds``,
    ``F = [[A, B], [0, 0]]``, from ``expm([[-F', Qc], [0, F]] h) = [[., M12], [0, E]]``, ``Qh = E' M12``.
    """
    n, m = B.shape
    k = n + m
    F = np.zeros((k, k))
    F[:n, :n], F[:n, n:] = A, B
    if h == 0.0:
        return np.eye(k), np.zeros((k, k))
    M = np.zeros((2 * k, 2 * k))
    M[:k, :k] = -F.T
    M[:k, k:] = Qc
    M[k:, k:] = F
    X = expm(M * h)
    E = X[k:, k:]
    Qh = E.T @ X[:k, k:]
    return E, 0.5 * (Qh + Qh.T)


@dataclass(frozen=True)
class SampledLQR:
    """A discrete LQR for one control period and latency.

    Attributes
    ----------
    Kx : ndarray (m x n)
        Gain on the plant state: ``u[k] = -Kx x[k] - Kq q[k]``.
    Kq : ndarray (m x m*n_past)
        Gain on the past commands ``q = [u[k-1], ..., u[k-n_past]]`` (empty at zero latency).
    Ad, Bd, Qd, Rd, Nd : ndarray
        The augmented discrete plant ``xi+ = Ad xi + Bd u`` and its exact sampled cost.
    closed_loop_radius : float
        Spectral radius of ``Ad - Bd K`` (< 1 by construction; recorded as the check).
    period_s, latency_s : float
        What it was designed for [s].
    """

    Kx: np.ndarray
    Kq: np.ndarray
    Ad: np.ndarray
    Bd: np.ndarray
    Qd: np.ndarray
    Rd: np.ndarray
    Nd: np.ndarray
    closed_loop_radius: float
    period_s: float
    latency_s: float

    @property
    def n_past(self) -> int:
        return self.Kq.shape[1] // self.Kx.shape[0]


def sampled_cost(A, B, Q, R, N, period_s: float, latency_s: float = 0.0):
    """The augmented discrete plant and its exact cost: ``(Ad, Bd, Qd, Rd, Nd, n_past)``.

    ``A`` (n x n), ``B`` (n x m) continuous; ``Q``, ``R``, ``N`` the continuous cost (above).
    State ``xi = [x, u[k-1], ..., u[k-n_past]]`` with ``n_past = d + (tau > 0)``; input ``u[k]``.
    """
    A, B, Q, R, N = (np.asarray(M, float) for M in (A, B, Q, R, N))
    n, m = B.shape
    d, tau = delay_split(period_s, latency_s)
    n_past = d + (1 if tau > 0 else 0)
    nxi = n + n_past * m
    nz = nxi + m  # [xi; u[k]]
    Qc = np.block([[Q, N], [N.T, R]])

    def command(j):
        """Rows of ``[xi; u[k]]`` that give ``u[k-j]``."""
        S = np.zeros((m, nz))
        if j == 0:
            S[:, nxi:] = np.eye(m)
        else:
            S[:, n + (j - 1) * m: n + j * m] = np.eye(m)
        return S

    Sx = np.zeros((n, nz))
    Sx[:, :n] = np.eye(n)
    H = np.zeros((nz, nz))
    X = Sx  # rows giving the piece's starting state
    for v, h in ((command(d + 1), tau), (command(d), period_s - tau)):
        if h == 0.0:
            continue
        E, Qh = piece_cost(A, B, Qc, h)
        Z = np.vstack([X, v])
        H += Z.T @ Qh @ Z
        X = E[:n] @ Z
    Ad = np.zeros((nxi, nxi))
    Bd = np.zeros((nxi, m))
    Ad[:n], Bd[:n] = X[:, :nxi], X[:, nxi:]
    if n_past:
        Bd[n:n + m] = np.eye(m)
        for j in range(1, n_past):
            Ad[n + j * m: n + (j + 1) * m, n + (j - 1) * m: n + j * m] = np.eye(m)
    H = 0.5 * (H + H.T)
    return Ad, Bd, H[:nxi, :nxi], H[nxi:, nxi:], H[:nxi, nxi:], n_past


def _scipy_dare(A, B, Q, R, N):
    """The stabilizing solution of the discrete Riccati equation by SciPy, or ``None``."""
    import scipy.linalg

    try:
        return scipy.linalg.solve_discrete_are(A, B, Q, R, s=N, balanced=True)
    except (ValueError, np.linalg.LinAlgError):
        return None


def _dare_residual(A, B, Q, R, N, X) -> float:
    """Relative residual of the discrete Riccati equation at ``X``."""
    G = B.T @ X @ A + N.T
    res = A.T @ X @ A - X - G.T @ np.linalg.solve(R + B.T @ X @ B, G) + Q
    return float(np.linalg.norm(res) / max(np.linalg.norm(X), np.linalg.norm(Q)))


def design(A, B, Q, R, N, period_s: float, latency_s: float = 0.0) -> SampledLQR:
    """Discrete LQR of the continuous cost for ``period_s`` and ``latency_s`` (see the module).

    The Riccati equation is solved in scaled units: commands (and the past commands among the
    states) in units of ``s = 1 / sqrt(max eig(R))`` (the continuous command cost; ``Rd`` itself is
    0 when the latency is a whole number of periods) and the cost divided by its largest eigenvalue. Unscaled, SLICOT SB02OD (under :func:`control.dlqr`) stopped with "roundoff changed
    values of some complex eigenvalues" on the full car at 12 ms / 5 ms latency (its cost's
    eigenvalues span 5e-7 to 1e4); scaled it solves, with a residual checked here.
    """
    from ...errors import SynthesisError

    Ad, Bd, Qd, Rd, Nd, n_past = sampled_cost(A, B, Q, R, N, period_s, latency_s)
    n, m = np.asarray(B).shape
    s = float(np.sqrt(1.0 / np.max(np.linalg.eigvalsh(np.atleast_2d(np.asarray(R, float))))))
    t = np.concatenate([np.ones(n), np.full(n_past * m, s)])  # state scaling xi = diag(t) xi'
    A2, B2 = Ad * t[None, :] / t[:, None], Bd * s / t[:, None]
    Q2, N2, R2 = Qd * np.outer(t, t), Nd * t[:, None] * s, Rd * s * s
    c = float(np.max(np.linalg.eigvalsh(np.block([[Q2, N2], [N2.T, R2]]))))
    try:
        K2, X2, _ = control.dlqr(A2, B2, Q2 / c, R2 / c, N2 / c)
    except (ArithmeticError, ValueError, np.linalg.LinAlgError, Warning) as exc:  # SLICOT's errors, its warnings where they are errors
        # SciPy's solver (a QZ of the symplectic pencil, balanced) solves some that SB02OD stops on: the full
        # car with its actuator lag as force states under paper A's cost, 1 ms ("roundoff changed values")
        X2 = _scipy_dare(A2, B2, Q2 / c, R2 / c, N2 / c)
        if X2 is None:
            reason = next((line.strip().rstrip(",;: ") for line in str(exc).splitlines() if line.strip()),
                          type(exc).__name__)
            raise SynthesisError(f"sampled LQR ({period_s * 1e3:g} ms, latency {latency_s * 1e3:g} ms): the Riccati "
                                 f"equation has no solution at this period ({reason}); try a shorter control period") from None
        G = B2.T @ X2 @ A2 + (N2 / c).T
        K2 = np.linalg.solve(R2 / c + B2.T @ X2 @ B2, G)
    K = s * np.asarray(K2) / t[None, :]
    r = _dare_residual(A2, B2, Q2 / c, R2 / c, N2 / c, np.asarray(X2))
    if not r < 1e-8:
        raise SynthesisError(f"sampled LQR ({period_s * 1e3:g} ms, latency {latency_s * 1e3:g} ms): "
                             f"Riccati residual {r:.3g}")
    rho = float(np.max(np.abs(np.linalg.eigvals(Ad - Bd @ K))))
    if not rho < 1.0:
        raise SynthesisError(f"sampled LQR ({period_s * 1e3:g} ms, latency {latency_s * 1e3:g} ms): "
                             f"closed loop unstable, spectral radius {rho:.6g}")
    return SampledLQR(K[:, :n], K[:, n:], Ad, Bd, Qd, Rd, Nd, rho, float(period_s), float(latency_s))
