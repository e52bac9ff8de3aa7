"""Step coordinates: the discrete plant in real modal form (or real Schur form), in which the kernels step it cheaply."""

from __future__ import annotations

import numpy as np

from ..law import component_labels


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
    by :func:`chassiskit.ride.engine.prepare.prepare`, so single and batched runs step the same numbers.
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


