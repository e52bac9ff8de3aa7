"""The arrays the kernels take, grouped as numba-compatible named tuples (no numba imported here)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Plant(NamedTuple):
    """The discrete plant in step coordinates: ``x+ = Ad x + Bu u + Bw w_k`` (matrices transposed)."""

    AdT: np.ndarray  # Ad.T, banded: ad_lower sub-, ad_upper super-diagonals of Ad
    ad_lower: int
    ad_upper: int
    BuT: np.ndarray
    BwT: np.ndarray


class Law(NamedTuple):
    """A control law as the kernels run it (:func:`chassiskit.ride.engine.prepare.law_arrays` describes each field)."""

    CmT: np.ndarray
    DmuT: np.ndarray
    DmwT: np.ndarray
    B: tuple
    LxT: np.ndarray
    LmT: np.ndarray
    TT: np.ndarray
    ctrl_every: int
    passive_mask: np.ndarray
    vrel_index: np.ndarray
    carry_error: bool
    guard_index: np.ndarray
    guard_par: np.ndarray
    AwT: np.ndarray  # the anti-windup gain transposed (nu, nc); (0, 0): none


class Actuators(NamedTuple):
    """What the actuators do with a command: limit it to ``|u| <= u_max`` [N] and apply it ``delay_steps`` later."""

    u_max: np.ndarray
    delay_steps: int


class Outputs(NamedTuple):
    """The output rows the single kernel forms, ``Y[:, rows] = C x + Du u + Dw w`` (matrices transposed)."""

    CT: np.ndarray
    DuT: np.ndarray
    DwT: np.ndarray
    rows: np.ndarray


class BatchOutputs(NamedTuple):
    """The outputs the batched kernel forms: ``y[cols] = M [x; u; w]`` (``M`` without the rows that are identically 0)."""

    M: np.ndarray
    cols: np.ndarray


class Elements(NamedTuple):
    """The nonlinear elements as the nonlinear kernel runs them (:func:`chassiskit.ride.engine.prepare.element_arrays`).

    Signal ``r`` (16: travels, travel velocities, vertical and lateral tyre deflections,
    :data:`chassiskit.ride.nonlinear.SIGNALS`) is ``Sn[r, lo:hi] s[lo:hi] + Dnw[r] w_k`` with
    ``lo, hi = sn_lo[r], sn_hi[r]`` (its nonzero states: the vertical or the lateral block of the
    step coordinates). The kinds ``kinds`` (travels, velocities, vertical tyre deflections) the car's
    elements read are formed every step, four corners side by side, from ``SnT``, ``DnwT`` over the
    states ``s_lo:s_hi``; a lateral tyre deflection only while its wheel is off the ground
    (:func:`~chassiskit.ride.engine.kernels.signal`). Forces ``g`` (12) enter the step as ``Bn g``
    (column ``c``'s nonzero rows ``bn_lo[c]:bn_hi[c]``), the outputs as ``Dn g`` and, when
    ``has_dmn``, the law's measurements as ``Dmn g``.
    """

    Sn: np.ndarray  # (16, nx)
    sn_lo: np.ndarray  # (16,) int64
    sn_hi: np.ndarray
    Dnw: np.ndarray  # (16, 8)
    SnT: np.ndarray  # (nx, 16): the rows computed every step, transposed (the others zero)
    DnwT: np.ndarray  # (8, 16)
    s_lo: int  # their nonzero states
    s_hi: int
    kinds: np.ndarray  # (4,) bool: travels, travel velocities, vertical tyre deflections read every step (lateral: never)
    BnT: np.ndarray  # (12, nx)
    bn_lo: np.ndarray  # (12,) int64
    bn_hi: np.ndarray
    DmnT: np.ndarray  # (12, nm)
    has_dmn: bool
    has_susp: bool  # a damper curve or end stops
    has_lift: bool  # tyre lift-off
    curve_v: np.ndarray  # (4, K)
    curve_f: np.ndarray  # (4, K)
    curve_s: np.ndarray  # (4, K): slope of segment j (the last column unused)
    curve_n: np.ndarray  # (4,) int64
    damping_lin: np.ndarray  # (4,)
    stops: np.ndarray  # (4, 6): s_b, k_b, k_b3, s_r, k_r, k_r3
    static_defl: np.ndarray  # (4,)
    tire_kz: np.ndarray  # (4,)
    tire_ky: np.ndarray  # (4,)
    k_max: np.ndarray  # (4,): largest tangent stiffness of a stop held over a step [N/m]
    lag: float  # exp(-2 pi f_a dt), 0: no lag
    rate_step: float  # largest force change per step [N], inf: none
    actuator_dynamics: bool
