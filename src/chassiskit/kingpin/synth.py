"""The forward model's kinematics: a knuckle turning about a steering axis.

The body is fixed; :class:`AxisGeometry` turns the wheel about a fixed axis (a
ball-joint kingpin), :class:`MovingAxisGeometry` integrates an instantaneous axis that
moves with steer (the multi-link case). How a rig turns the resulting wheel poses into
rows (its pad, noise, sweeps) is :mod:`chassiskit.kingpin.rig`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .geometry import (
    angles_from_pose,
    axis_direction,
    axis_parameters,
    pose_from_angles,
    rotation_about,
)


def _vec3(v, name):
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InputError(f"expected three finite numbers x, y, z [mm], got {v!r}", where=name)
    return a


def _positive(v, name):
    if not (np.isfinite(v) and v > 0):
        raise InputError(f"must be a finite number > 0, got {v!r}", where=name)
    return float(v)


def _angle(v, name, lim):
    if not (np.isfinite(v) and abs(v) < lim):
        raise InputError(f"must be a finite angle within +-{lim:g} deg, got {v!r}", where=name)
    return float(v)


@dataclass(frozen=True)
class AxisGeometry:
    """A fixed steering axis and the wheel at straight-ahead, in the kingpin frame.

    Parameters
    ----------
    direction : ndarray, shape (3,)
        Unit axis direction, pointing up [-].
    ground_point_mm : ndarray, shape (3,)
        Axis intersection G with the ground [mm].
    wheel_centre0_mm : ndarray, shape (3,)
        Straight-ahead wheel centre W0 = R (0, sin g0, cos g0) [mm].
    static_camber_deg : float
        Camber at straight-ahead g0 [deg].
    pitch_mm_per_deg : float
        Translation along the axis per degree of steer rotation [mm/deg]; 0 for a
        ball-joint axis.

    Use :meth:`from_parameters`, :meth:`from_hardpoints` or :meth:`from_offsets`.
    """

    direction: np.ndarray
    ground_point_mm: np.ndarray
    wheel_centre0_mm: np.ndarray
    static_camber_deg: float = 0.0
    pitch_mm_per_deg: float = 0.0

    @classmethod
    def from_parameters(
        cls,
        caster_deg: float,
        kpi_deg: float,
        scrub_radius_mm: float,
        caster_trail_mm: float,
        loaded_radius_mm: float,
        static_camber_deg: float = 0.0,
        pitch_mm_per_deg: float = 0.0,
    ) -> "AxisGeometry":
        """Geometry from the axis parameters.

        Parameters
        ----------
        caster_deg, kpi_deg : float
            Caster (top rearward) and KPI (top inboard) [deg].
        scrub_radius_mm, caster_trail_mm : float
            ``C0_y - G_y`` and ``G_x - C0_x`` [mm].
        loaded_radius_mm : float
            Straight-ahead loaded radius [mm], > 0.
        static_camber_deg : float
            Straight-ahead camber, top outboard [deg].
        pitch_mm_per_deg : float
            Screw pitch [mm/deg].
        """
        _angle(caster_deg, "caster_deg", 60)
        _angle(kpi_deg, "kpi_deg", 60)
        _angle(static_camber_deg, "static_camber_deg", 30)
        r = _positive(loaded_radius_mm, "loaded_radius_mm")
        g0 = np.radians(static_camber_deg)
        return cls(
            direction=axis_direction(caster_deg, kpi_deg),
            ground_point_mm=np.array([caster_trail_mm, -scrub_radius_mm, 0.0], float),
            wheel_centre0_mm=r * np.array([0.0, np.sin(g0), np.cos(g0)]),
            static_camber_deg=float(static_camber_deg),
            pitch_mm_per_deg=float(pitch_mm_per_deg),
        )

    @classmethod
    def from_hardpoints(
        cls,
        lower_ball_joint_mm,
        upper_ball_joint_mm,
        wheel_centre_mm,
        loaded_radius_mm: float,
        static_camber_deg: float = 0.0,
        side: str = "left",
    ) -> "AxisGeometry":
        """Geometry from ball joints and the wheel centre, in any vehicle frame.

        Parameters
        ----------
        lower_ball_joint_mm, upper_ball_joint_mm : array_like, shape (3,)
            Points of the steering axis in a vehicle frame (x forward, y left, z up) [mm].
        wheel_centre_mm : array_like, shape (3,)
            Straight-ahead wheel centre in the same frame [mm].
        loaded_radius_mm : float
            Straight-ahead loaded radius [mm]; C0 lies this far below the wheel centre
            along the wheel plane and defines the origin and the ground plane.
        static_camber_deg : float
            Straight-ahead camber [deg].
        side : {"left", "right"}
            Which wheel the points belong to; a right wheel's points (y negative,
            outboard is -y) are mirrored into the left-wheel frame.

        Returns
        -------
        AxisGeometry
            In the left-wheel kingpin frame (synthesise with ``side="right"`` to write
            the right wheel's vehicle-frame rows).
        """
        a = _vec3(lower_ball_joint_mm, "lower_ball_joint_mm")
        b = _vec3(upper_ball_joint_mm, "upper_ball_joint_mm")
        w = _vec3(wheel_centre_mm, "wheel_centre_mm")
        if side not in ("left", "right"):
            raise InputError(f"unknown side {side!r}; use 'left' or 'right'", where="side")
        if side == "right":
            a, b, w = (v * np.array([1.0, -1.0, 1.0]) for v in (a, b, w))
        r = _positive(loaded_radius_mm, "loaded_radius_mm")
        _angle(static_camber_deg, "static_camber_deg", 30)
        d = b - a
        n = np.linalg.norm(d)
        if n < 1e-9 or abs(d[2]) < 1e-6 * n:
            raise InputError("the ball joints must be distinct and not level", where="upper_ball_joint_mm")
        d = d / n if d[2] > 0 else -d / n
        g0 = np.radians(static_camber_deg)
        w0 = r * np.array([0.0, np.sin(g0), np.cos(g0)])
        c0 = w - w0
        a = a - c0
        g = a - (a[2] / d[2]) * d
        return cls(direction=d, ground_point_mm=g, wheel_centre0_mm=w0, static_camber_deg=float(static_camber_deg))

    @classmethod
    def from_offsets(
        cls,
        caster_deg: float,
        kpi_deg: float,
        scrub_radius_mm: float,
        caster_trail_mm: float,
        kingpin_offset_wc_mm: float,
        caster_offset_wc_mm: float,
    ) -> "AxisGeometry":
        """The geometry whose six published parameters are the given ones.

        The two wheel-centre offsets fix W0 = R (0, sin g0, cos g0): from the
        definitions, ``W0_z = (caster_offset_wc + caster_trail) / tan(caster)`` and
        ``W0_y = kingpin_offset_wc / cos(KPI) - scrub - W0_z tan(KPI)``; this returns the
        loaded radius ``R = |W0|`` and static camber ``g0 = atan2(W0_y, W0_z)`` that make
        all six consistent (used to rebuild paper B's Adams model, whose loaded radius is
        not printed).

        Parameters
        ----------
        caster_deg, kpi_deg : float
            [deg]; caster must not be zero.
        scrub_radius_mm, caster_trail_mm, kingpin_offset_wc_mm, caster_offset_wc_mm : float
            [mm].
        """
        t = np.tan(np.radians(_angle(caster_deg, "caster_deg", 60)))
        k = np.tan(np.radians(_angle(kpi_deg, "kpi_deg", 60)))
        if abs(t) < 1e-6:
            raise InputError("caster must be non-zero to place the wheel centre from the offsets", where="caster_deg")
        wz = (caster_offset_wc_mm + caster_trail_mm) / t
        wy = kingpin_offset_wc_mm / np.cos(np.arctan(k)) - scrub_radius_mm - wz * k
        r = float(np.hypot(wy, wz))
        if not wz > 0:
            raise InputError("the offsets put the wheel centre below the ground", where="caster_offset_wc_mm")
        return cls.from_parameters(
            caster_deg, kpi_deg, scrub_radius_mm, caster_trail_mm, r, float(np.degrees(np.arctan2(wy, wz)))
        )

    @property
    def loaded_radius_mm(self) -> float:
        """Straight-ahead loaded radius ``|W0 - C0|`` [mm]."""
        return float(np.linalg.norm(self.wheel_centre0_mm))

    def parameters(self) -> dict:
        """The true :data:`~chassiskit.kingpin.geometry.RESULT_KEYS` of this geometry [deg, mm]."""
        p = axis_parameters(self.direction, self.ground_point_mm, self.wheel_centre0_mm)
        return {k: float(v) for k, v in p.items() if np.ndim(v) == 0}

    def parameters_at(self, theta_rad):
        """The axis parameters at rotation ``theta_rad``: constant for a fixed axis."""
        p = self.parameters()
        th = np.asarray(theta_rad, float)
        return {k: np.full(th.shape, v) for k, v in p.items()}

    def shifted(self, lateral_mm: float) -> "AxisGeometry":
        """The same axis moved inboard by ``lateral_mm`` (scrub grows by that much)."""
        g = self.ground_point_mm - np.array([0.0, lateral_mm, 0.0])
        return AxisGeometry(self.direction, g, self.wheel_centre0_mm, self.static_camber_deg, self.pitch_mm_per_deg)

    def pose(self, theta_rad):
        """Wheel orientation and centre after turning ``theta_rad`` about the axis.

        Parameters
        ----------
        theta_rad : array_like, shape (k,)
            Rotation about the (upward) axis, positive turning left [rad].

        Returns
        -------
        R : ndarray, shape (k, 3, 3)
        W : ndarray, shape (k, 3)
            Wheel-centre positions [mm].
        """
        th = np.atleast_1d(np.asarray(theta_rad, float))
        rot = rotation_about(self.direction, th)
        r0 = pose_from_angles(0.0, self.static_camber_deg, 0.0)
        g = self.ground_point_mm
        h = self.pitch_mm_per_deg * 180.0 / np.pi
        w = g + (rot @ (self.wheel_centre0_mm - g)) + (h * th)[:, None] * self.direction
        return rot @ r0, w

    def theta_for_steer(self, steer_deg):
        """Rotation about the axis [rad] that gives each wheel steer angle [deg] (Newton)."""
        target = np.radians(np.atleast_1d(np.asarray(steer_deg, float)))
        th = target / max(self.direction[2], 0.2)
        for _ in range(50):
            f = np.radians(angles_from_pose(self.pose(th)[0])[0]) - target
            eps = 1e-7
            df = (np.radians(angles_from_pose(self.pose(th + eps)[0])[0]) - np.radians(angles_from_pose(self.pose(th - eps)[0])[0])) / (2 * eps)
            step = f / df
            th = th - step
            if np.max(np.abs(step)) < 1e-15:
                break
        return th


@dataclass(frozen=True)
class MovingAxisGeometry:
    """A steering axis that moves with steer: each parameter linear in the rotation angle.

    The instantaneous axis at rotation ``theta`` [deg] has caster, KPI, scrub and trail
    ``base + rate * theta`` (in the fixed kingpin frame, with the straight-ahead C0 and
    W0); the poses are the integral of that instantaneous screw, by midpoint exponential
    steps of ``step_deg`` (second order: about 1e-6 mm of drift at the default step), so
    the instantaneous axis of the synthesised motion is the prescribed one.

    Parameters
    ----------
    base : AxisGeometry
        The axis and wheel at straight-ahead.
    rates : dict of str to float
        Any of ``caster_deg``, ``kpi_deg`` [deg/deg], ``scrub_radius_mm``,
        ``caster_trail_mm`` [mm/deg]: change per degree of rotation about the axis.
    step_deg : float
        Integration step [deg].
    """

    base: AxisGeometry
    rates: dict = field(default_factory=dict)
    step_deg: float = 0.005

    def __post_init__(self):
        unknown = set(self.rates) - {"caster_deg", "kpi_deg", "scrub_radius_mm", "caster_trail_mm"}
        if unknown:
            raise InputError(f"unknown rate(s) {sorted(unknown)}", where="rates")
        object.__setattr__(self, "_grid", None)

    @property
    def wheel_centre0_mm(self):
        return self.base.wheel_centre0_mm

    @property
    def static_camber_deg(self):
        return self.base.static_camber_deg

    def _axis(self, theta_rad):
        p = self.base.parameters()
        tdeg = np.degrees(theta_rad)
        c = p["caster_deg"] + self.rates.get("caster_deg", 0.0) * tdeg
        k = p["kpi_deg"] + self.rates.get("kpi_deg", 0.0) * tdeg
        s = p["scrub_radius_mm"] + self.rates.get("scrub_radius_mm", 0.0) * tdeg
        t = p["caster_trail_mm"] + self.rates.get("caster_trail_mm", 0.0) * tdeg
        g = np.stack([t, -s, np.zeros_like(t)], -1)
        return axis_direction(c, k), g

    def parameters_at(self, theta_rad):
        """The instantaneous axis' parameters at rotation ``theta_rad`` [rad] (arrays)."""
        d, g = self._axis(np.asarray(theta_rad, float))
        p = axis_parameters(d, g, self.base.wheel_centre0_mm)
        return {k: v for k, v in p.items() if k not in ("ground_point_mm", "wheel_centre_height_point_mm")}

    def parameters(self) -> dict:
        """The parameters of the instantaneous axis at straight-ahead [deg, mm]."""
        return self.base.parameters()

    def _step(self, theta0, dtheta):
        """Homogeneous transforms of midpoint steps from ``theta0`` by ``dtheta`` [rad]."""
        d, g = self._axis(theta0 + dtheta / 2.0)
        rot = rotation_about(d, dtheta)
        T = np.zeros(np.shape(theta0) + (4, 4))
        T[..., :3, :3] = rot
        T[..., :3, 3] = g - np.einsum("...ij,...j->...i", rot, g)
        T[..., 3, 3] = 1.0
        return T

    def _nodes(self, limit_rad):
        """Integrated transforms on the grid ``k * step`` out to ``limit_rad`` each way."""
        if self._grid is not None and self._grid[0] >= limit_rad:
            return self._grid
        h = np.radians(self.step_deg)
        n = int(np.ceil(limit_rad / h))
        k = np.arange(n)
        out = {}
        for sign in (1.0, -1.0):
            steps = self._step(sign * k * h, np.full(n, sign * h))
            T = np.empty((n + 1, 4, 4))
            T[0] = np.eye(4)
            for i in range(n):
                T[i + 1] = steps[i] @ T[i]
            out[sign] = T
        grid = (n * h, h, out)
        object.__setattr__(self, "_grid", grid)
        return grid

    def pose(self, theta_rad):
        """Wheel orientation and centre after turning ``theta_rad`` (integrated).

        Parameters
        ----------
        theta_rad : array_like, shape (k,)
            [rad].

        Returns
        -------
        R : ndarray, shape (k, 3, 3)
        W : ndarray, shape (k, 3)
            [mm].
        """
        th = np.atleast_1d(np.asarray(theta_rad, float))
        _, h, nodes = self._nodes(float(np.max(np.abs(th))) + 1e-9)
        T = np.empty(th.shape + (4, 4))
        for sign in (1.0, -1.0):
            sel = (th >= 0) if sign > 0 else (th < 0)
            if not sel.any():
                continue
            a = np.abs(th[sel])
            k = np.floor(a / h).astype(int)
            rest = sign * (a - k * h)
            T[sel] = self._step(sign * k * h, rest) @ nodes[sign][k]
        R0 = pose_from_angles(0.0, self.base.static_camber_deg, 0.0)
        W = np.einsum("kij,j->ki", T[:, :3, :3], self.base.wheel_centre0_mm) + T[:, :3, 3]
        return T[:, :3, :3] @ R0, W

    def theta_for_steer(self, steer_deg):
        """Rotation [rad] giving each wheel steer angle [deg] (interpolated on the grid)."""
        target = np.atleast_1d(np.asarray(steer_deg, float))
        lim = np.radians(np.max(np.abs(target)) * 1.3 + 2.0)
        grid = np.linspace(-lim, lim, 2 * int(np.ceil(lim / np.radians(self.step_deg))) + 1)
        steer = angles_from_pose(self.pose(grid)[0])[0]
        if np.any(np.diff(steer) <= 0):
            raise InputError("the moving axis' steer is not monotonic in its rotation", where="rates")
        return np.interp(target, steer, grid)
