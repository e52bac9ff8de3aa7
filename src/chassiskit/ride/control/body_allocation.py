"""Paper A's upper level, body equations step (Eq. 15-24), made constant: corner forces split by what they move.

Eq. 20-24 solve the five body equations for the corner forces, each force's direction set by
``gamma_ei = atan(y_ei / z_ei)``: a 5x5 system that changes every cycle and turns singular
whenever a vertical road input crosses zero (:mod:`chassiskit.ride.control.printed_upper_level` keeps it, as
``upper_level="printed_equations"``). What the body equations say about the corner forces does not depend on
the road: vertically (heave, pitch, roll) and laterally (lateral, yaw, with the roll arm ``h``)
apart, ``J^T f`` is the generalised force on the body, and the corner-force patterns in the null
space of ``J^T`` move no body DOF at all (:func:`body_free_patterns`): vertically one, warp
``(1, -1, -1, 1) / 2`` whatever the geometry; laterally two (with h = 0: opposite forces on the
two wheels of an axle, combined so the yaw moments cancel).

The upper level takes the eight quarter cars' force requests ``f`` and applies ``u = T f`` with
a constant ``T``, diagonal in the body's modal coordinates as its corners see them (the
eigenvectors of ``G = J M^-1 J^T``):

* the body-free part (``N``, an orthonormal basis of those patterns), which acts on the wheels and
  tyres only, is scaled by ``g`` (``warp_gain``, ``warp_gain_y``): a body-free force costs no body
  acceleration, so it is where road holding is cheap;
* the pitch pattern is scaled by ``pitch_gain``: seen from the corners the pitching body is the
  lightest mode (84 kg on wu2014, against the 300 kg the local designs assume), so the quarter
  cars' requests accelerate it 3.6 times more than they were designed to; halving them lowered
  the worst acceleration ratio by 2-3 % and raised the tyre-deflection exceedances by 5-10 %, still
  below the centralized design's (wu2014, class D/A, 60-120 km/h);
* the yaw pattern (the lightest lateral modal corner mass, 43 kg on wu2014) is scaled by
  ``yaw_gain``: 1 by default; a lateral design for a long control period (20-40 ms) is not stable
  on that light a mode at full gain (:mod:`.quarter_car_designs`), and under a gain below 1 it is
  (``yaw_gain="auto"`` of :func:`chassiskit.ride.control.hierarchical.law` picks the largest that works);
* heave and roll pass as the quarter cars asked.

With one local design per direction (:mod:`.quarter_car_designs`) the closed loop therefore still
splits into quarter cars: a mode of modal mass ``m_k`` under ``g_k`` times the controller
(:func:`chassiskit.ride.control.quarter_car_designs.robust_margin` checks every mass under each
gain). ``T`` is the law's ``allocation`` (applied to the quarter cars' commands each cycle: 16
multiply-adds vertically, and 16 laterally once the yaw gain is not 1), so the eight local laws stay eight
small blocks in the kernel.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...errors import InputError
from ...vehicle import FullCar
from ..law import DiscreteLaw
from .reference import corner_jacobians


def body_free_patterns(car: FullCar, direction: str) -> np.ndarray:
    """Orthonormal corner-force patterns (4, k) that give the body no force or moment (null space of ``J^T``)."""
    Jz, Jy = corner_jacobians(car)
    J = Jz if direction == "z" else Jy
    u, s, vt = np.linalg.svd(J.T)  # J.T is 5 x 4
    rank = int(np.sum(s > 1e-12 * s.max()))
    return vt[rank:].T


def pitch_pattern(car: FullCar) -> np.ndarray:
    """The vertical corner-force pattern (4,) of the body's pitch mode as the corners see it: the
    eigenvector of ``G = J M^-1 J^T`` (:func:`chassiskit.ride.control.quarter_car_designs.modal_corner_masses`)
    whose generalised force ``J^T v`` is mostly pitch moment."""
    from .quarter_car_designs import modal_corner_masses

    Jz, _ = corner_jacobians(car)
    _, V = modal_corner_masses(car, "z")
    share = np.abs(Jz.T @ V)[[0, 2, 3]]  # heave, pitch, roll rows of J^T v
    share = share / np.maximum(share.sum(axis=0), 1e-300)
    return V[:, int(np.argmax(share[1]))]


def yaw_pattern(car: FullCar) -> np.ndarray:
    """The lateral corner-force pattern (4,) of the body's lightest lateral mode as the corners see it
    (the yaw pattern: 43 kg on wu2014, against 191 kg for lateral translation)."""
    from .quarter_car_designs import modal_corner_masses

    return modal_corner_masses(car, "y")[1][:, 0]


def _gain(g, name):
    if not (np.isfinite(g) and g >= 0):
        raise InputError(f"must be finite and >= 0, got {g!r}", where=name)


def allocation_matrix(car: FullCar, warp_gain: float = 1.0, warp_gain_y: float = 1.0, pitch_gain: float = 1.0,
                      yaw_gain: float = 1.0) -> np.ndarray:
    """``T`` (8 x 8, actuators fz_1..4, fy_1..4): ``I + (g_w - 1) N N^T + (g_p - 1) p p^T`` vertically
    (``p`` :func:`pitch_pattern`), ``I + (g_wy - 1) N_y N_y^T + (g_yaw - 1) p_y p_y^T`` laterally
    (``p_y`` :func:`yaw_pattern`)."""
    T = np.eye(8)
    for sl, g, d, name in ((slice(0, 4), warp_gain, "z", "warp_gain"), (slice(4, 8), warp_gain_y, "y", "warp_gain_y")):
        _gain(g, name)
        N = body_free_patterns(car, d)
        T[sl, sl] += (g - 1.0) * N @ N.T
    _gain(pitch_gain, "pitch_gain")
    _gain(yaw_gain, "yaw_gain")
    p = pitch_pattern(car)
    T[:4, :4] += (pitch_gain - 1.0) * np.outer(p, p)
    if yaw_gain != 1.0:
        q = yaw_pattern(car)
        T[4:, 4:] += (yaw_gain - 1.0) * np.outer(q, q)
    return T


def with_allocation(law: DiscreteLaw, car: FullCar, warp_gain: float = 1.0, warp_gain_y: float = 1.0,
                    pitch_gain: float = 1.0, yaw_gain: float = 1.0) -> DiscreteLaw:
    """``law`` (the quarter cars' requests ``f``) with the upper level's ``u = T f`` as its allocation."""
    T = allocation_matrix(car, warp_gain, warp_gain_y, pitch_gain, yaw_gain)
    if law.allocation is not None:
        T = T @ law.allocation
    return replace(law, allocation=T, info=dict(law.info, warp_gain=warp_gain, warp_gain_y=warp_gain_y,
                                                pitch_gain=pitch_gain, yaw_gain=yaw_gain))
