"""Semi-active laws: skyhook and groundhook. The kernel keeps a force only where a damper could make it.

On the ``ecu`` sensors (accelerometers and travel sensors, :mod:`chassiskit.ride.sensors`) the
velocity each law multiplies (body point for skyhook, wheel for groundhook) is estimated inside
the law by a leaky integrator of the accelerometer (:func:`velocity_estimator`), trapezoidal so
that it adds no half-sample phase lead: per corner ``v_k = a v_(k-1) + (b / 2) (acc_k + acc_(k-1))``,
``a = exp(-w_c T)``, ``b = (1 - a) / w_c``, ``w_c = 2 pi velocity_corner_hz`` (DC gain ``1 / w_c``,
as the continuous ``1 / (s + w_c)``), one controller state per corner. Its response to a true
velocity is ``H(e^(jwT)) jw`` with ``H(z) = (b / 2) (z + 1) / (z - a)``, the first-order high-pass
``jw / (jw + w_c)`` for ``wT << 1``: with the default 0.3 Hz, -4.2 % and +16.7 degrees at 1 Hz,
-0.08 % and +1.7 degrees at 10 Hz (1 ms period). The leak bounds the estimate's response to an
accelerometer offset (``1 / w_c`` m/s per m/s^2: 0.53 s) and the drift of integrated sensor noise,
at the price of that low-frequency error. The travel sensor is not used: the law's only use of the
relative velocity would be the damper rule below.

The semi-active rule (a force only where it dissipates, ``u * v_ext <= 0``) is the damper's own
physics, not a decision of the law: a continuously variable damper asked for a force can only
make it where the suspension moves the right way. It is therefore applied by the engine with the
true extension velocity (``susp_vel_i``, read free of noise, as the documentation of sensor noise
says), with or without ``ecu`` sensors, and the law needs no estimate of it.
"""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from ..law import N_ACTUATORS, DiscreteLaw
from .laws import static_law
from .options import GroundhookOptions, SkyhookOptions, actuator_indices


def velocity_estimator(corner_hz: float, period_s: float) -> tuple[float, float]:
    """``(a, b)`` of the leaky integrator ``v_k = a v_(k-1) + (b / 2) (acc_k + acc_(k-1))`` [m/s from m/s^2]:
    ``a = exp(-2 pi corner_hz period_s)``, ``b = (1 - a) / (2 pi corner_hz)`` (DC gain ``1 / w_c``,
    the continuous ``1 / (s + w_c)``'s)."""
    wc = 2.0 * np.pi * float(corner_hz)
    a = float(np.exp(-wc * float(period_s)))
    return a, (1.0 - a) / wc


def estimate_response(f_hz, corner_hz: float, period_s: float) -> np.ndarray:
    """The estimate's response to the true velocity at ``f_hz`` [Hz]: ``H(e^(jwT)) jw`` (complex; 1 is exact)."""
    a, b = velocity_estimator(corner_hz, period_s)
    w = 2.0 * np.pi * np.asarray(f_hz, dtype=float)
    z = np.exp(1j * w * float(period_s))
    return 0.5 * b * (z + 1) / (z - a) * 1j * w


def _ecu_hook(name: str, acc: str, c_z: float, c_y: float, period_s: float, corner_hz: float,
              actuators: str) -> DiscreteLaw:
    """The hook law on velocities estimated from the accelerometers ``acc`` (``{axis}``, ``{i}``):
    the trapezoidal integrator with one state, ``x_(k+1) = a x_k + b (1 + a) / 2 acc_k``, estimate
    ``v_k = x_k + (b / 2) acc_k`` (``H(z) = (b / 2) (z + 1) / (z - a)``), command ``c v_k``."""
    used = actuator_indices(actuators)
    a, b = velocity_estimator(corner_hz, period_s)
    rows = [(4 * k + i - 1, axis, c, i) for k, (axis, c) in enumerate((("z", c_z), ("y", c_y)))
            for i in range(1, 5) if 4 * k + i - 1 in used]
    accs = [acc.format(axis=axis, i=i) for _, axis, _, i in rows]
    exts = [("susp_vel_{i}" if axis == "z" else "susp_y_vel_{i}").format(i=i) for _, axis, _, i in rows]
    meas = tuple(accs + exts)
    n = len(rows)
    Ac, Bc = a * np.eye(n), np.zeros((n, len(meas)))
    Cc, Dc = np.zeros((N_ACTUATORS, n)), np.zeros((N_ACTUATORS, len(meas)))
    semi, vrel = [False] * N_ACTUATORS, [None] * N_ACTUATORS
    for q, (r, _, c, _) in enumerate(rows):
        Bc[q, q] = 0.5 * b * (1.0 + a)
        Cc[r, q], Dc[r, q] = c, 0.5 * c * b
        semi[r], vrel[r] = True, exts[q]
    return DiscreteLaw(name, meas, Ac, Bc, Cc, Dc, period_s, semi_active=tuple(semi), vrel=tuple(vrel),
                       info={"sensors": "ecu", "velocity_corner_hz": float(corner_hz)})


def _hook(name: str, signal: str, c_z: float, c_y: float, period_s: float, actuators: str = "all"):
    """A semi-active damper law ``f = c * v`` on one velocity signal per corner (``{signal}`` with
    ``{axis}`` z/y and ``{i}`` the corner), clipped to what a damper across the suspension can make;
    only the actuators of the set ``actuators`` (:data:`~.options.ACTUATOR_SETS`) act and are read for."""
    used = actuator_indices(actuators)
    meas, gains, semi, vrel = [], {}, [False] * 8, [None] * 8
    for k, (axis, c) in enumerate((("z", c_z), ("y", c_y))):
        ext = "susp_vel_{i}" if axis == "z" else "susp_y_vel_{i}"
        for i in range(1, 5):
            if 4 * k + i - 1 not in used:
                continue
            v = signal.format(axis=axis, i=i)
            meas += [v, ext.format(i=i)]
            gains[(4 * k + i - 1, v)] = c
            semi[4 * k + i - 1], vrel[4 * k + i - 1] = True, ext.format(i=i)
    return static_law(name, meas, gains, period_s, semi_active=tuple(semi), vrel=tuple(vrel))


def skyhook(period_s: float, c_sky: float = SkyhookOptions.c_sky, c_sky_y: float = SkyhookOptions.c_sky_y,
            actuators: str = "all", sensors: str | None = None,
            velocity_corner_hz: float = SkyhookOptions.velocity_corner_hz):
    """Skyhook: ``f_i = -c_sky * v_body_i`` at each corner (body point velocity), semi-active.

    Parameters
    ----------
    period_s : float
        Control period [s].
    c_sky, c_sky_y : float
        Vertical and lateral skyhook damping [N s/m] (:class:`~.options.SkyhookOptions`).
    actuators : {"all", "vertical"}
        The actuators driven (:data:`~.options.ACTUATOR_SETS`).
    sensors : {None, "ecu"}
        ``None``: the body-point velocities read directly; ``"ecu"``: estimated from the body
        accelerometers (``body_{z,y}_acc_i``) by the leaky integrator (see the module).
    velocity_corner_hz : float
        The estimator's corner frequency [Hz] (``sensors="ecu"`` only).
    """
    if sensors == "ecu":
        return _ecu_hook("skyhook", "body_{axis}_acc_{i}", -c_sky, -c_sky_y, period_s, velocity_corner_hz, actuators)
    return _hook("skyhook", "body_{axis}_vel_{i}", -c_sky, -c_sky_y, period_s, actuators)


def groundhook(period_s: float, c_ground: float = GroundhookOptions.c_ground,
               c_ground_y: float = GroundhookOptions.c_ground_y, actuators: str = "all", sensors: str | None = None,
               velocity_corner_hz: float = GroundhookOptions.velocity_corner_hz):
    """Groundhook: a damper from each wheel to the ground, ``f_i = +c * v_wheel_i`` (the force on
    the wheel is ``-f_i``), semi-active.

    Parameters
    ----------
    period_s : float
        Control period [s].
    c_ground, c_ground_y : float
        Vertical and lateral groundhook damping [N s/m] (:class:`~.options.GroundhookOptions`).
    actuators : {"all", "vertical"}
        The actuators driven (:data:`~.options.ACTUATOR_SETS`).
    sensors : {None, "ecu"}
        ``None``: the wheel velocities read directly; ``"ecu"``: estimated from the wheel
        accelerometers (``wheel_z_acc_i``) by the leaky integrator (see the module); the ``ecu``
        set has no lateral wheel accelerometer, so it needs ``actuators="vertical"``.
    velocity_corner_hz : float
        The estimator's corner frequency [Hz] (``sensors="ecu"`` only).
    """
    if sensors == "ecu":
        if actuators != "vertical":
            raise InputError("groundhook on the ecu sensors needs actuators vertical (the ecu set has no lateral "
                             "wheel accelerometer)", where="actuators")
        return _ecu_hook("groundhook", "wheel_{axis}_acc_{i}", c_ground, c_ground_y, period_s, velocity_corner_hz,
                         actuators)
    return _hook("groundhook", "{axis}u_{i}_dot", c_ground, c_ground_y, period_s, actuators)
