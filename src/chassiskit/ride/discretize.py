"""Exact discretisation of a continuous linear plant: zero-order hold in the actuator forces,
first-order (linear) hold in the road inputs.

The road is known at the samples and is smooth, so a linear interpolation between samples
(first-order hold, as ``scipy.signal.lsim`` assumes) is its exact-discretisation model; the
actuator forces are held by the controller between updates (zero-order hold).

With ``E = expm([[A dt, B dt, 0], [0, 0, I], [0, 0, 0]]) = [[Phi, Ga, Gb], [0, I, I], [0, 0, I]]``
(the construction ``scipy.signal.lsim`` uses), ZOH gives ``x+ = Phi x + Ga u_k`` and FOH gives
``x+ = Phi x + (Ga - Gb) w_k + Gb w_{k+1}``.
"""

from __future__ import annotations

import numpy as np


def hold_matrices(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(Phi, Ga, Gb)`` of the block exponential above, for step ``dt`` [s]."""
    n, m = B.shape
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n] = A * dt
    M[:n, n:n + m] = B * dt
    M[n:n + m, n + m:] = np.eye(m)
    from scipy.linalg import expm  # on first use: importing this module loads no SciPy

    E = expm(M)
    return E[:n, :n], E[:n, n:n + m], E[:n, n + m:]


def discretize(A, B_zoh, B_foh, dt):
    """Exact discretisation with ZOH columns ``B_zoh`` and FOH columns ``B_foh``.

    Returns
    -------
    Ad, Bu, Bw0, Bw1 : ndarray
        ``x_{k+1} = Ad x_k + Bu u_k + Bw0 w_k + Bw1 w_{k+1}``.
    """
    nu = B_zoh.shape[1]
    Phi, Ga, Gb = hold_matrices(A, np.hstack([B_zoh, B_foh]), dt)
    return Phi, Ga[:, :nu], Ga[:, nu:] - Gb[:, nu:], Gb[:, nu:]


def shift_foh(Ad, Bu, Bw0, Bw1, C, Dw):
    """Remove the look-ahead of the first-order hold by the exact change of state ``z = x - Bw1 w``.

    ``x+ = Ad x + Bu u + Bw0 w_k + Bw1 w_{k+1}`` becomes ``z+ = Ad z + Bu u + (Ad Bw1 + Bw0) w_k``
    and ``y = C x + Dw w = C z + (Dw + C Bw1) w``: the same trajectory with one input product
    less per step. Returns ``(Bw, Dw_z)``; measurements rows transform like ``C`` (``Dmw + Cm Bw1``).
    """
    return Ad @ Bw1 + Bw0, Dw + C @ Bw1
