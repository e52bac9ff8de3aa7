"""The H-infinity norm of a continuous-time state-space system, computed two independent ways.

The H-infinity synthesis layer (:mod:`chassiskit.ride.control.hinf`) does not trust the gamma a
synthesis routine reports; it measures the closed loop here. Two methods that share nothing but
the frequency-response evaluation are run and must agree:

* the Hamiltonian-eigenvalue iteration of Boyd & Balakrishnan (1990) with the midpoint rule of
  Bruinsma & Steinbuch (1990): ``gamma`` is a singular value of ``G(j w)`` exactly when
  ``j w`` is an eigenvalue of the Hamiltonian matrix ``H(gamma)``; starting from a lower bound,
  the iteration raises it to the largest singular value at the midpoints of the intervals
  between crossings, until ``H((1 + 2 rtol) gamma_lb)`` has no imaginary eigenvalue, which
  certifies ``gamma_lb <= ||G||_inf <= (1 + 2 rtol) gamma_lb``; reported crossings that
  evaluation of ``sigma_max`` refutes are discarded (see :func:`_hamiltonian_peak`), and the
  state coordinates are first balanced (:func:`_balance`);
* a dense logarithmic frequency sweep, densified at the poles' frequencies, whose local maxima
  are refined by bounded scalar maximisation.

Every peak value returned is an actual evaluation ``sigma_max(G(j w))`` at the frequency
returned, so it is always a valid lower bound; the Hamiltonian certificate supplies the upper
bound. A sweep value above that upper bound means the certificate was wrong (a missed
imaginary-axis eigenvalue); the iteration is then restarted from the sweep's value.

References
----------
S. Boyd, V. Balakrishnan, "A regularity result for the singular values of a transfer matrix
and a quadratically convergent algorithm for computing its L-infinity norm", Systems & Control
Letters 15 (1990) 1-7.
N. A. Bruinsma, M. Steinbuch, "A fast algorithm to compute the H-infinity-norm of a transfer
function matrix", Systems & Control Letters 14 (1990) 287-293.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.optimize

from ...errors import ChassiskitError, InputError
from ...threads import single_blas_thread

#: Frequencies evaluated per batch of the frequency response (bounds the memory of the batched
#: solve to ``_CHUNK * n_states**2`` complex numbers).
_CHUNK = 512


@dataclass(frozen=True)
class NormResult:
    """The H-infinity norm of a system with the evidence for it.

    Attributes
    ----------
    peak : float
        Largest singular value found, ``sigma_max(G(j frequency))`` [output units / input
        units]; ``inf`` if the system is not stable.
    frequency : float
        Frequency of ``peak`` [rad/s]; ``inf`` if the peak is the feedthrough ``D`` (reached as
        w -> inf), ``nan`` for an unstable system.
    upper_bound : float
        Proven upper bound of the norm (a level at which the Hamiltonian has no imaginary
        eigenvalue): ``peak (1 + 2 rtol)`` when ``certified``, otherwise the smallest of
        ``peak (1 + f)``, f = 1e-5 ... 1e-1, that could be proven, or ``inf``.
    certified : bool
        True if ``peak <= ||G||_inf <= upper_bound <= peak (1 + 2 rtol)``.
    hamiltonian_peak, hamiltonian_frequency : float
        The Hamiltonian iteration's own peak [same units as ``peak``] and frequency [rad/s].
    sweep_peak, sweep_frequency : float
        The refined frequency sweep's peak and frequency [rad/s].
    iterations : int
        Hamiltonian eigenvalue problems solved.
    stable : bool
        Whether all poles have negative real part.
    """

    peak: float
    frequency: float
    upper_bound: float
    certified: bool
    hamiltonian_peak: float
    hamiltonian_frequency: float
    sweep_peak: float
    sweep_frequency: float
    iterations: int
    stable: bool


def _matrices(sys, where: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Check that ``sys`` is a finite continuous-time StateSpace; return its float matrices."""
    if not isinstance(sys, control.StateSpace):
        raise InputError(f"expected a control.StateSpace, got {type(sys).__name__}", where)
    if not sys.isctime():
        raise InputError(f"expected a continuous-time system, got sampling time dt={sys.dt}", where)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
    for name, M in zip("ABCD", (A, B, C, D)):
        if not np.all(np.isfinite(M)):
            raise InputError(f"matrix {name} has non-finite entries", where)
    return A, B, C, D


def _balance(A: np.ndarray, B: np.ndarray, C: np.ndarray):
    """Diagonal state scaling by powers of 2 that balances the rows and columns of
    ``[[A, B], [C, 0]]`` (Parlett-Reinsch, as SLICOT TB01ID does); exact, transfer unchanged.

    Near-optimal H-infinity closed loops have poles spread over ten decades (a controller pole
    at -6e8 rad/s beside a weight pole at -0.01); unbalanced, ``C (j w I - A)^-1 B`` then loses
    ~5 digits and a flat singular-value curve shows spurious peaks.
    """
    A, B, C = A.copy(), B.copy(), C.copy()
    n = A.shape[0]
    for _ in range(100):
        changed = False
        for i in range(n):
            c = np.sum(np.abs(A[:, i])) - abs(A[i, i]) + np.sum(np.abs(C[:, i]))
            r = np.sum(np.abs(A[i, :])) - abs(A[i, i]) + np.sum(np.abs(B[i, :]))
            if c == 0.0 or r == 0.0:
                continue
            f = 2.0 ** np.round(0.5 * np.log2(r / c))
            if f != 1.0 and c * f + r / f < 0.95 * (c + r):
                A[:, i] *= f
                A[i, :] /= f
                C[:, i] *= f
                B[i, :] /= f
                changed = True
        if not changed:
            break
    return A, B, C


def _check_rtol(rtol: float) -> float:
    rtol = float(rtol)
    if not (1e-12 <= rtol <= 0.1):
        raise InputError(f"rtol must lie in [1e-12, 0.1], got {rtol!r}", "argument 'rtol'")
    return rtol


def is_stable(sys: control.StateSpace, *, margin: float = 0.0) -> bool:
    """Whether every pole of a continuous-time system lies left of ``-margin``.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system.
    margin : float, optional
        Required distance of the poles from the imaginary axis [rad/s], ``>= 0``.

    Returns
    -------
    bool
        True if ``max Re(eig(A)) < -margin`` (a system without states is stable).

    Examples
    --------
    >>> import control
    >>> is_stable(control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]))
    True
    """
    A, _, _, _ = _matrices(sys, "argument 'sys'")
    if margin < 0 or not np.isfinite(margin):
        raise InputError(f"margin must be finite and >= 0, got {margin!r}", "argument 'margin'")
    if A.shape[0] == 0:
        return True
    return bool(np.max(np.linalg.eigvals(A).real) < -margin)


def sigma_max(sys: control.StateSpace, omega) -> np.ndarray:
    """Largest singular value of the frequency response ``G(j omega)``.

    Evaluated as ``C (j w I - A)^-1 B + D`` by batched LU solves, independently of slycot.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system.
    omega : array_like
        Frequencies [rad/s], ``>= 0``; ``inf`` gives ``sigma_max(D)``.

    Returns
    -------
    ndarray
        ``sigma_max(G(j omega))`` [output units / input units], same shape as ``omega``.
    """
    A, B, C, D = _matrices(sys, "argument 'sys'")
    A, B, C = _balance(A, B, C)
    w = np.asarray(omega, dtype=float)
    return _sigma_max(A, B, C, D, w.ravel()).reshape(w.shape)


def _sigma_max(A, B, C, D, w: np.ndarray) -> np.ndarray:
    out = np.empty(w.shape[0])
    p, m = D.shape
    if p == 0 or m == 0:
        out[:] = 0.0
        return out
    d_norm = np.linalg.norm(D, 2) if D.size else 0.0
    inf = ~np.isfinite(w)
    out[inf] = d_norm
    wf = w[~inf]
    n = A.shape[0]
    if n == 0:
        out[~inf] = d_norm
        return out
    eye = np.eye(n)
    vals = np.empty(wf.shape[0])
    # Solve with the smaller of B's and C^T's column counts as right-hand sides.
    transpose = p < m
    rhs = (C.T if transpose else B).astype(complex)
    for k in range(0, wf.shape[0], _CHUNK):
        ws = wf[k:k + _CHUNK]
        M = 1j * ws[:, None, None] * eye - (A.T if transpose else A)
        X = np.linalg.solve(M, np.broadcast_to(rhs, (ws.shape[0],) + rhs.shape))
        G = (np.swapaxes(X, 1, 2) @ B if transpose else C @ X) + D
        vals[k:k + _CHUNK] = np.linalg.svd(G, compute_uv=False)[:, 0]
    out[~inf] = vals
    return out


class _Response:
    """``sigma_max(G(j w))`` of one system at many frequencies, from its complex Schur form.

    ``A = U T U^H`` (unitary ``U``, upper-triangular ``T``; backward stable) is computed once, so
    each frequency costs a triangular substitution, ``O(n^2)`` per right-hand side, instead of an LU
    factorisation, ``O(n^3)``: ``G(j w) = (C U) (j w I - T)^-1 (U^H B) + D``, the substitution run
    for a batch of frequencies at once. Same values as :func:`_sigma_max` to ~1e-13 on well-scaled
    systems (tested), but not on stiff ones (a pole at -6e8 rad/s beside one at -0.01: 4e-5 off,
    because the Schur form's error is relative to ``||A||``), so only the dense sweep's grid uses it
    (:func:`_sweep_peak`), to find where the peaks are; every value the module returns is a direct solve.
    """

    def __init__(self, A, B, C, D):
        import scipy.linalg

        self.D = D
        p, m = D.shape
        self.n = A.shape[0]
        self.d_norm = float(np.linalg.norm(D, 2)) if D.size else 0.0
        if self.n == 0 or p == 0 or m == 0:
            return
        T, U = scipy.linalg.schur(A, output="complex")
        self.T = T
        self.Bt = U.conj().T @ B
        self.Ct = C @ U

    def _responses(self, ws: np.ndarray) -> np.ndarray:
        """``G(j w)`` for each of ``ws`` (finite): shape ``(len(ws), p, m)``.

        The frequencies are the last, contiguous axis, so each substitution step is one
        matrix-vector product over all of them."""
        T, n, N = self.T, self.n, ws.shape[0]
        den = 1j * ws[None, :] - np.diag(T)[:, None]  # (n, N): j w - T_ii
        p, m = self.D.shape
        if p < m:  # Y = Ct (j w I - T)^-1 by forward substitution over its columns, then G = Y Bt + D
            Y = np.empty((n, p, N), dtype=complex)
            for j in range(n):
                acc = np.broadcast_to(self.Ct[:, j:j + 1], (p, N)).copy()
                if j:
                    acc += (T[:j, j] @ Y[:j].reshape(j, p * N)).reshape(p, N)
                Y[j] = acc / den[j]
            G = np.tensordot(Y, self.Bt, axes=(0, 0))  # (p, N, m)
            return np.transpose(G, (1, 0, 2)) + self.D
        X = np.empty((n, m, N), dtype=complex)  # X = (j w I - T)^-1 Bt by back substitution
        for i in range(n - 1, -1, -1):
            acc = np.broadcast_to(self.Bt[i][:, None], (m, N)).copy()
            k = n - i - 1
            if k:
                acc += (T[i, i + 1:] @ X[i + 1:].reshape(k, m * N)).reshape(m, N)
            X[i] = acc / den[i]
        G = np.tensordot(self.Ct, X, axes=(1, 0))  # (p, m, N)
        return np.transpose(G, (2, 0, 1)) + self.D

    def __call__(self, w) -> np.ndarray:
        w = np.atleast_1d(np.asarray(w, dtype=float)).ravel()
        out = np.empty(w.shape[0])
        p, m = self.D.shape
        if p == 0 or m == 0:
            out[:] = 0.0
            return out
        fin = np.isfinite(w)
        out[~fin] = self.d_norm
        if self.n == 0:
            out[fin] = self.d_norm
            return out
        wf = w[fin]
        vals = np.empty(wf.shape[0])
        for k in range(0, wf.shape[0], _CHUNK):
            vals[k:k + _CHUNK] = np.linalg.svd(self._responses(wf[k:k + _CHUNK]), compute_uv=False)[:, 0]
        out[fin] = vals
        return out


def _pole_frequencies(A: np.ndarray) -> np.ndarray:
    """Frequencies where peaks live: the poles' moduli and imaginary parts [rad/s]."""
    if A.shape[0] == 0:
        return np.zeros(0)
    lam = np.linalg.eigvals(A)
    f = np.concatenate([np.abs(lam), np.abs(lam.imag)])
    return np.unique(f[f > 0])


def _axis_crossings(A, B, C, D, gamma: float) -> np.ndarray:
    """Frequencies w >= 0 [rad/s] at which ``gamma`` is a singular value of ``G(j w)``.

    They are the imaginary-axis eigenvalues ``j w`` of the Hamiltonian (Boyd-Balakrishnan)::

        H = [[ A + B R^-1 D^T C,          B R^-1 B^T          ],
             [ -C^T (I + D R^-1 D^T) C,   -(A + B R^-1 D^T C)^T ]],   R = gamma^2 I - D^T D,

    valid for ``gamma > sigma_max(D)`` and ``A`` without imaginary eigenvalues.
    """
    p, m = D.shape
    R = gamma**2 * np.eye(m) - D.T @ D
    Rinv_Dt = np.linalg.solve(R, D.T)
    Rinv_Bt = np.linalg.solve(R, B.T)
    F = A + B @ Rinv_Dt @ C
    H = np.block([
        [F, B @ Rinv_Bt],
        [-C.T @ (np.eye(p) + D @ Rinv_Dt) @ C, -F.T],
    ])
    lam = np.linalg.eigvals(H)
    # An eigenvalue on the axis is computed with a real part of the order eps ||H|| (times its
    # conditioning); a genuine off-axis one at gamma = (1 + 2 rtol) * peak sits ~ sqrt(rtol) *
    # bandwidth away. The tolerance lies between the two, and its absolute part stays well
    # below slow real poles (a weight pole at -0.01 rad/s beside a controller pole at -6e8
    # gives ||H|| ~ 1e9). Misclassification costs extra midpoint evaluations (a spurious
    # crossing) or is caught by the sweep cross-check (a missed one).
    tol = 1e-8 * np.abs(lam) + 1e-13 * np.linalg.norm(H, 1)
    on_axis = np.abs(lam.real) <= tol
    return np.unique(np.abs(lam.imag[on_axis]))


def _refine(f, w_lo: float, w_hi: float) -> tuple[float, float]:
    """Maximise ``f(w)`` over ``[w_lo, w_hi]`` (log-spaced bounded Brent); return (value, w)."""
    if w_lo <= 0:
        w_lo = w_hi * 1e-6
    value = lambda w: float(np.asarray(f(w)).ravel()[0])
    res = scipy.optimize.minimize_scalar(
        lambda x: -value(np.exp(x)), bounds=(np.log(w_lo), np.log(w_hi)), method="bounded",
        options={"xatol": 1e-10, "maxiter": 200},
    )
    w = float(np.exp(res.x))
    return value(w), w


def _largest_near_crossings(sig, crossings: np.ndarray, level: float) -> tuple[float, float]:
    """``(sigma_max, w)``, the largest of ``sig`` at the crossings of ``level`` and the midpoints of the
    intervals between them (geometric and arithmetic), of ``[0, first crossing]`` and beyond the last
    one: ``sigma_max`` exceeds ``level`` in some of them when the crossings are genuine. With no value
    above ``level`` there, each crossing is refined locally first, so a narrow peak is not missed."""
    edges = np.concatenate([[0.0], crossings])
    mids = [0.5 * (edges[:-1] + edges[1:])]
    inner = edges[1:]
    if inner.size > 1:
        mids.append(np.sqrt(inner[:-1] * inner[1:]))
    mids.append(np.array([2.0 * crossings[-1]]))
    cand = np.concatenate(mids + [crossings])
    vals = sig(cand)
    k = int(np.argmax(vals))
    best = (float(vals[k]), float(cand[k]))
    if best[0] < level:
        for wc in crossings:
            if wc > 0:
                best = max(best, _refine(sig, wc / 1.05, wc * 1.05))
    return best


def _hamiltonian_peak(A, B, C, D, rtol: float, gamma_lb: float, w_lb: float, max_iter: int = 100):
    """Bruinsma-Steinbuch iteration from a lower bound ``gamma_lb`` reached at ``w_lb``.

    Each reported crossing is checked by evaluation: a genuine crossing at level ``gamma`` has
    ``sigma_max >= gamma`` at it and nearby. Crossings that evaluation refutes (the sampled
    and locally maximised ``sigma_max`` stays below ``gamma`` at the crossing, at the interval
    midpoints and within +-5 % of each crossing) are discarded as numerical artefacts of the
    on-axis classification, e.g. a slow real pole pair counted as imaginary.

    Returns (peak, frequency, upper_bound, certified, iterations).
    """
    sig = lambda w: _sigma_max(A, B, C, D, np.atleast_1d(np.asarray(w, dtype=float)))
    iterations = 0
    for _ in range(max_iter):
        gamma = (1.0 + 2.0 * rtol) * gamma_lb
        crossings = _axis_crossings(A, B, C, D, gamma)
        iterations += 1
        if crossings.size == 0:
            return gamma_lb, w_lb, gamma, True, iterations
        best = _largest_near_crossings(sig, crossings, gamma)
        if best[0] > gamma_lb:
            gamma_lb, w_lb = best
            continue
        # Every crossing refuted by evaluation: none is genuine, gamma is an upper bound.
        return gamma_lb, w_lb, gamma, True, iterations
    upper, more = _loose_upper(A, B, C, D, rtol, gamma_lb)
    return gamma_lb, w_lb, upper, False, iterations + more


def _loose_upper(A, B, C, D, rtol: float, gamma_lb: float) -> tuple[float, int]:
    """Smallest level ``gamma_lb (1 + f)``, f = 1e-5 ... 1e-1, without axis crossings.

    Used when the iteration does not converge in ``max_iter`` steps: a looser but proven upper
    bound, which is what a verification against a tolerance needs.
    """
    tried = 0
    for f in (1e-5, 1e-4, 1e-3, 1e-2, 1e-1):
        if f <= 2.0 * rtol:
            continue
        tried += 1
        if _axis_crossings(A, B, C, D, gamma_lb * (1.0 + f)).size == 0:
            return gamma_lb * (1.0 + f), tried
    return np.inf, tried


def _sweep_peak(A, B, C, D, points_per_decade: int = 100, n_refine: int = 8, grid_sig=None) -> tuple[float, float]:
    """Dense log sweep (plus the pole frequencies), top local maxima refined; (peak, w).

    ``grid_sig(w)``, optional: a faster evaluator for the dense grid only (:class:`_Response`);
    the grid's maximum and every refined value are evaluated by the direct solve (:func:`_sigma_max`),
    so the peak returned is one, as everywhere in this module."""
    sig = lambda w: _sigma_max(A, B, C, D, np.atleast_1d(np.asarray(w, dtype=float)))
    pf = _pole_frequencies(A)
    if pf.size == 0:
        pf = np.array([1.0])
    lo, hi = np.log10(pf.min()) - 3.0, np.log10(pf.max()) + 3.0
    grid = np.logspace(lo, hi, int(np.ceil((hi - lo) * points_per_decade)) + 1)
    near_poles = (pf[:, None] * np.array([0.98, 0.995, 1.0, 1.005, 1.02])).ravel()
    w = np.unique(np.concatenate([[0.0], grid, near_poles]))
    s = (grid_sig or sig)(w)
    best_w = float(w[np.argmax(s)])
    best_v = float(sig(best_w)[0])
    d_norm = float(sig(np.array([np.inf]))[0])
    if d_norm > best_v:
        best_v, best_w = d_norm, np.inf
    # Local maxima of the sampled curve, largest first.
    interior = np.flatnonzero((s[1:-1] >= s[:-2]) & (s[1:-1] >= s[2:])) + 1
    for i in interior[np.argsort(s[interior])[::-1][:n_refine]]:
        v, wr = _refine(sig, w[i - 1], w[i + 1])
        if v > best_v:
            best_v, best_w = v, wr
    return best_v, best_w


@single_blas_thread
def hinf_norm_report(sys: control.StateSpace, *, rtol: float = 1e-6) -> NormResult:
    """H-infinity norm of a continuous-time system, with both methods' evidence.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system (MIMO allowed).
    rtol : float, optional
        Relative accuracy of the certified bracket ``[peak, peak (1 + 2 rtol)]``, in
        ``[1e-12, 0.1]``.

    Returns
    -------
    NormResult
        Peak, its frequency, the certified upper bound and the two methods' values.

    Raises
    ------
    InputError
        ``sys`` is not a finite continuous-time StateSpace, or ``rtol`` is out of range.
    ChassiskitError
        The sweep contradicts the Hamiltonian certificate even after a restart from the
        sweep's value (not observed; it would mean the eigenvalue test is unreliable for this
        system).
    """
    A, B, C, D = _matrices(sys, "argument 'sys'")
    rtol = _check_rtol(rtol)
    p, m = D.shape
    n = A.shape[0]
    if n and np.max(np.linalg.eigvals(A).real) >= 0:
        nan = float("nan")
        return NormResult(np.inf, nan, np.inf, True, np.inf, nan, np.inf, nan, 0, False)
    d_norm = float(np.linalg.norm(D, 2)) if D.size else 0.0
    if n == 0 or p == 0 or m == 0 or not (np.any(B) and np.any(C)):
        return NormResult(d_norm, np.inf, d_norm, True, d_norm, np.inf, d_norm, np.inf, 0, True)

    A, B, C = _balance(A, B, C)
    sig = lambda w: _sigma_max(A, B, C, D, np.atleast_1d(np.asarray(w, dtype=float)))
    # Starting lower bound of the Hamiltonian iteration: w = 0, inf and the pole frequencies,
    # plus a few generic frequencies so that a transfer that vanishes there still starts > 0.
    pf = _pole_frequencies(A)
    scale = float(np.median(pf)) if pf.size else 1.0
    w0 = np.concatenate([[0.0, np.inf], pf, scale * np.array([0.371, 1.73, 13.1])])
    s0 = sig(w0)
    k = int(np.argmax(s0))
    gamma_lb, w_lb = float(s0[k]), float(w0[k])
    s_peak, s_w = _sweep_peak(A, B, C, D, grid_sig=_Response(A, B, C, D))
    if gamma_lb == 0.0:
        if s_peak == 0.0:   # zero at every sampled frequency: the zero transfer
            return NormResult(0.0, 0.0, 0.0, True, 0.0, 0.0, 0.0, 0.0, 0, True)
        gamma_lb, w_lb = s_peak, s_w

    h_peak, h_w, upper, certified, iters = _hamiltonian_peak(A, B, C, D, rtol, gamma_lb, w_lb)
    if s_peak > upper * (1.0 + 1e-9):
        # The sweep found a value above the certified bound: the certificate missed a crossing.
        # Restart the iteration from the sweep's (valid) lower bound.
        h_peak, h_w, upper, certified, more = _hamiltonian_peak(A, B, C, D, rtol, s_peak, s_w)
        iters += more
        if s_peak > upper * (1.0 + 1e-9):
            raise ChassiskitError(
                f"H-infinity norm: the frequency sweep found {s_peak:.6g} at {s_w:.6g} rad/s, "
                f"above the Hamiltonian bound {upper:.6g}; the eigenvalue test is unreliable here"
            )
    peak, freq = (h_peak, h_w) if h_peak >= s_peak else (s_peak, s_w)
    return NormResult(float(peak), float(freq), float(upper), bool(certified), float(h_peak),
                      float(h_w), float(s_peak), float(s_w), iters, True)


@single_blas_thread
def below_level(sys: control.StateSpace, level: float, *, rtol: float = 1e-6):
    """Whether the H-infinity norm of a *stable* continuous system is below ``level``, decided cheaply.

    One Hamiltonian eigenvalue problem at ``level`` (:func:`_axis_crossings`) instead of a whole
    norm computation: no imaginary eigenvalue (and ``sigma_max(D) < level``) proves
    ``||G||_inf < level``, because ``sigma_max(G(j w))`` is continuous, tends to ``sigma_max(D)``
    and never equals ``level``. A crossing that evaluation confirms (``sigma_max >= level`` at it,
    at an interval midpoint or nearby) proves the norm is at least ``level``; the norm is then
    measured without the sweep (the Hamiltonian iteration from that value, certified). What a
    synthesis needs for each trial gamma; the design it returns is measured in full
    (:func:`hinf_norm_report`).

    Returns
    -------
    (verdict, norm) : (str, float)
        ``("below", nan)``; ``("above", certified peak)``; or ``("unsure", nan)`` when the
        eigenvalue test reports crossings that evaluation refutes (decide with :func:`hinf_norm_report`).
    """
    A, B, C, D = _matrices(sys, "argument 'sys'")
    d_norm = float(np.linalg.norm(D, 2)) if D.size else 0.0
    if A.shape[0] == 0 or not (np.any(B) and np.any(C)):
        return ("below", float("nan")) if d_norm < level else ("above", d_norm)
    A, B, C = _balance(A, B, C)
    sig = lambda w: _sigma_max(A, B, C, D, np.atleast_1d(np.asarray(w, dtype=float)))
    if d_norm >= level:
        best = (d_norm, np.inf)
    else:
        crossings = _axis_crossings(A, B, C, D, level)
        if crossings.size == 0:
            return "below", float("nan")
        best = _largest_near_crossings(sig, crossings, level)
        if best[0] < level * (1.0 - 1e-9):
            return "unsure", float("nan")
    peak, _, upper, certified, _ = _hamiltonian_peak(A, B, C, D, _check_rtol(rtol), best[0], best[1])
    return "above", float(peak)


def hinf_norm(sys: control.StateSpace, *, rtol: float = 1e-6) -> tuple[float, float]:
    """H-infinity norm of a continuous-time system and the frequency where it is reached.

    The Hamiltonian iteration (Bruinsma-Steinbuch) and a refined dense frequency sweep are both
    run; see :func:`hinf_norm_report` for the evidence and the module docstring for the method.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system (MIMO allowed).
    rtol : float, optional
        Relative accuracy: the true norm lies in ``[peak, peak (1 + 2 rtol)]`` when certified.

    Returns
    -------
    peak : float
        ``max_w sigma_max(G(j w))`` [output units / input units]; ``inf`` if ``sys`` is not
        stable (a pole with real part >= 0).
    freq_rad_s : float
        Frequency of the peak [rad/s]; ``inf`` if the peak is reached as w -> inf, ``nan`` if
        ``sys`` is unstable.

    Examples
    --------
    >>> import control
    >>> peak, w = hinf_norm(control.ss([[-2.0]], [[1.0]], [[1.0]], [[0.0]]))  # 1 / (s + 2)
    >>> round(peak, 6), w
    (0.5, 0.0)
    """
    r = hinf_norm_report(sys, rtol=rtol)
    return r.peak, r.frequency
