"""Exact stationary response statistics of a linear car on an ISO 8608 road, in the frequency domain.

For a vehicle at speed v, a track of spatial PSD ``Gd(n)`` is a time signal of one-sided PSD
``S(f) = Gd(f / v) / v`` [m^2/Hz] over ``v n_lo <= f <= v n_hi``. Corners 1 and 3 see the left
track, the rear one delayed by ``tau = L / v``; 2 and 4 the right track. With ``H_i(f)`` the
response of an output to road input i, the output PSD is

``S_y = S_z (|G_L|^2 + |G_R|^2 + 2 rho Re(G_L conj(G_R))) + (the same for the lateral inputs)``,
``G_L = H_1 + H_3 exp(-j 2 pi f tau)``, ``G_R = H_2 + H_4 exp(-j 2 pi f tau)``,

with ``rho`` the track coherence (tracks as built by :func:`chassiskit.ride.road.tracks`). The
variance is its integral over the band (composite Simpson on a uniform grid fine enough to
resolve the narrowest resonance and the delay ripple). The frequency responses come from the
eigen-decomposition of A, so each frequency costs one diagonal solve.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import simpson

from ..errors import InputError
from . import fullcar
from .road import RoadSpec, psd


def _responses(model: fullcar.StateSpaceModel, f: np.ndarray, in_idx, out_idx) -> np.ndarray:
    lam, V = np.linalg.eig(model.A)
    Vinv = np.linalg.inv(V)
    CV = model.C[out_idx] @ V  # (no, nx)
    VB = Vinv @ model.B[:, in_idx]  # (nx, ni)
    D = model.D[np.ix_(out_idx, in_idx)]
    s = 2j * np.pi * f
    H = np.einsum("ok,fk,ki->foi", CV, 1.0 / (s[:, None] - lam[None, :]), VB, optimize=True)
    return H + D[None, :, :]


def stationary_std(model: fullcar.StateSpaceModel, spec: RoadSpec, wheelbase_m: float, outputs=None,
                   points_per_bandwidth: int = 40, max_points: int = 400_001, weightings=None) -> dict[str, float]:
    """Stationary standard deviation of each output of a linear car on the road [output units].

    The model is the passive car, or any linear closed loop in its form whose inputs are the road
    displacements (a model with actuator inputs has them first; they are left open).

    Parameters
    ----------
    model : StateSpaceModel
        The car (inputs: 8 actuators then 8 road displacements), or a closed loop (the road displacements only).
    spec : RoadSpec
        Road classes, speed, band, waviness and coherence.
    wheelbase_m : float
        Wheelbase [m] (front-to-rear delay ``L / v``).
    outputs : sequence of str, optional
        Channels (default: every output).
    weightings : mapping of str to callable, optional
        Output -> its frequency weighting ``W(f_hz)`` (complex gain at frequencies [Hz], as
        :func:`chassiskit.ride.iso2631.weighting_response` with the weighting's name bound): that
        output's PSD is weighted by ``|W(f)|^2``, so its value is the stationary a_w.

    Raises
    ------
    InputError
        The model has nonlinear elements (:attr:`~chassiskit.ride.fullcar.StateSpaceModel.nonlinear`):
        its stationary response is not this linear theory's.
    """
    if model.nonlinear is not None:
        raise InputError("the exact stationary std is linear theory: this car has nonlinear elements (damper curve, "
                         "end stops, tyre lift-off or actuator dynamics); simulate it, or compute the std of its linear "
                         "model (the car without those fields)", where="stationary_std")
    outputs = list(outputs or model.outputs)
    oi = [model.outputs.index(o) for o in outputs]
    nu = model.n_actuators
    v = spec.speed_ms
    f_lo, f_hi = spec.band[0] * v, spec.band[1] * v
    lam = np.linalg.eigvals(model.A)
    half_bw = np.abs(lam.real[(np.abs(lam.imag) > 0) & (np.abs(lam.imag) / (2 * np.pi) < 2 * f_hi)]) / (2 * np.pi)
    tau = wheelbase_m / v
    df = min(half_bw.min() if half_bw.size else f_hi, 1.0 / tau, f_lo) / points_per_bandwidth
    npts = int(min(max_points, np.ceil((f_hi - f_lo) / df))) | 1  # odd count for Simpson
    f = np.linspace(f_lo, f_hi, npts)
    delay = np.exp(-2j * np.pi * f * tau)[:, None]
    rho = spec.track_coherence
    gain2 = np.ones((f.size, len(oi)))
    for name, w in dict(weightings or {}).items():
        if name not in outputs:
            raise InputError(f"weights output '{name}', which is not among the outputs", where="weightings")
        gain2[:, outputs.index(name)] = np.abs(w(f)) ** 2
    total = np.zeros(len(oi))
    groups = [(0, spec.vertical_gd0)]
    if spec.lateral:
        groups.append((4, spec.horizontal_gd0))
    for base, gd0 in groups:
        S = psd(f / v, gd0, spec.waviness) / v
        H = np.zeros((f.size, len(oi), 4), dtype=complex)
        for chunk in range(0, f.size, 20000):
            sl = slice(chunk, chunk + 20000)
            H[sl] = _responses(model, f[sl], [nu + base + i for i in range(4)], oi)
        GL = H[:, :, 0] + H[:, :, 2] * delay
        GR = H[:, :, 1] + H[:, :, 3] * delay
        Sy = gain2 * S[:, None] * (np.abs(GL) ** 2 + np.abs(GR) ** 2 + 2 * rho * np.real(GL * np.conj(GR)))
        total += simpson(Sy, x=f, axis=0)
    return {name: float(np.sqrt(val)) for name, val in zip(outputs, total)}
