"""2-DOF quarter cars (vertical and lateral) and the split of the full car into four of each.

The split follows paper A Sec. 2: the body mass is shared among the corners by static load
share, ``m_c1 = l_r l_2 m_c / ((l_f + l_r)(l_1 + l_2))`` and likewise (see
:func:`mass_shares`); the seat is not part of any quarter car.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..vehicle import FullCar

#: Quarter-car state, input and output names (vertical; lateral uses the same order).
QC_STATES = ("xs", "xu", "xs_dot", "xu_dot")
QC_INPUTS = ("f", "xr")
QC_OUTPUTS = ("body_acc", "susp_travel", "tire_defl", "force")


@dataclass(frozen=True)
class QuarterCar:
    """A 2-DOF quarter car [SI]: body ``sprung_mass`` on a spring/damper over a wheel ``unsprung_mass``
    on a tyre spring. ``direction`` is ``"z"`` (vertical) or ``"y"`` (lateral)."""

    sprung_mass: float
    unsprung_mass: float
    susp_stiffness: float
    susp_damping: float
    tire_stiffness: float
    direction: str = "z"
    corner: int = 0

    def state_space(self):
        """``(A, B, C, D)``: states (xs, xu, xs', xu'), inputs (actuator force f, road xr),
        outputs (body acceleration, suspension travel xs-xu, tyre deflection xu-xr, force f).

        The actuator force pushes the body up (left) and the wheel down (right).
        """
        ms, mu, k, c, kt = self.sprung_mass, self.unsprung_mass, self.susp_stiffness, self.susp_damping, self.tire_stiffness
        A = np.array([
            [0, 0, 1, 0],
            [0, 0, 0, 1],
            [-k / ms, k / ms, -c / ms, c / ms],
            [k / mu, -(k + kt) / mu, c / mu, -c / mu],
        ], dtype=float)
        B = np.array([[0, 0], [0, 0], [1 / ms, 0], [-1 / mu, kt / mu]], dtype=float)
        C = np.array([A[2], [1, -1, 0, 0], [0, 1, 0, 0], [0, 0, 0, 0]], dtype=float)
        D = np.array([B[2], [0, 0], [0, -1], [1, 0]], dtype=float)
        return A, B, C, D

    def natural_frequencies_hz(self) -> tuple[float, float]:
        """Undamped natural frequencies [Hz] (body, wheel hop), closed form.

        Roots in w^2 of ``ms mu w^4 - (k mu + (k + kt) ms) w^2 + k kt = 0``.
        """
        ms, mu, k, kt = self.sprung_mass, self.unsprung_mass, self.susp_stiffness, self.tire_stiffness
        a, b, c = ms * mu, -(k * mu + (k + kt) * ms), k * kt
        disc = np.sqrt(b * b - 4 * a * c)
        w2 = sorted(((-b - disc) / (2 * a), (-b + disc) / (2 * a)))
        return float(np.sqrt(w2[0]) / (2 * np.pi)), float(np.sqrt(w2[1]) / (2 * np.pi))

    def invariant_frequency_hz(self) -> float:
        """Wheel-hop invariant frequency sqrt(k_t / m_u) / 2 pi [Hz]: there, a force between body
        and wheel cannot change the body acceleration's response to the road."""
        return float(np.sqrt(self.tire_stiffness / self.unsprung_mass) / (2 * np.pi))


def mass_shares(car: FullCar) -> np.ndarray:
    """Static body-mass shares of corners 1..4 [kg] (paper A, after Eq. 32).

    ``m_c1 = l_r l_2 m_c / (L W)``, ``m_c2 = l_r l_1 m_c / (L W)``, ``m_c3 = l_f l_2 m_c / (L W)``,
    ``m_c4 = l_f l_1 m_c / (L W)`` with wheelbase L and track W. They sum to ``m_c`` and put the
    load's centre at the CG (front share ~ l_r, left share ~ l_2). With tracks that differ by
    axle, each axle's load ``m_c l_r / L`` (``m_c l_f / L``) is shared between its left and right
    corners by that axle's ``l_2 / W`` and ``l_1 / W`` (each axle balanced in roll on its own).
    """
    lf, lr = car.cg_to_front_axle, car.cg_to_rear_axle
    (l1f, l1r), (l2f, l2r) = car.axle("cg_to_left_track"), car.axle("cg_to_right_track")
    L = lf + lr
    LW = np.array([L * (l1f + l2f)] * 2 + [L * (l1r + l2r)] * 2)
    return car.sprung_mass * np.array([lr * l2f, lr * l1f, lf * l2r, lf * l1r]) / LW


def split(car: FullCar) -> tuple[list[QuarterCar], list[QuarterCar]]:
    """The full car as four vertical and four lateral quarter cars (corners 1..4), each on its
    corner's own unsprung mass, springs, damper and tyre. The anti-roll bars couple the corners
    of an axle and are not part of any quarter car."""
    shares = mass_shares(car)
    mu = car.corner("unsprung_mass")
    kz, cz, ktz = car.corner("susp_stiffness_z"), car.corner("susp_damping_z"), car.corner("tire_stiffness_z")
    ky, cy, kty = car.corner("susp_stiffness_y"), car.corner("susp_damping_y"), car.corner("tire_stiffness_y")
    vert = [QuarterCar(float(m), mu[i], kz[i], cz[i], ktz[i], "z", i + 1) for i, m in enumerate(shares)]
    lat = [QuarterCar(float(m), mu[i], ky[i], cy[i], kty[i], "y", i + 1) for i, m in enumerate(shares)]
    return vert, lat
