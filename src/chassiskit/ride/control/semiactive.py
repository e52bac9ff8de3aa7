"""Semi-active laws: skyhook and groundhook. The kernel keeps a force only where a damper could make it."""

from __future__ import annotations

from .laws import static_law
from .options import GroundhookOptions, SkyhookOptions, actuator_indices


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
            actuators: str = "all"):
    """Skyhook: ``f_i = -c_sky * v_body_i`` at each corner (body point velocity), semi-active.

    Parameters
    ----------
    period_s : float
        Control period [s].
    c_sky, c_sky_y : float
        Vertical and lateral skyhook damping [N s/m] (:class:`~.options.SkyhookOptions`).
    actuators : {"all", "vertical"}
        The actuators driven (:data:`~.options.ACTUATOR_SETS`).
    """
    return _hook("skyhook", "body_{axis}_vel_{i}", -c_sky, -c_sky_y, period_s, actuators)


def groundhook(period_s: float, c_ground: float = GroundhookOptions.c_ground,
               c_ground_y: float = GroundhookOptions.c_ground_y, actuators: str = "all"):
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
    """
    return _hook("groundhook", "{axis}u_{i}_dot", c_ground, c_ground_y, period_s, actuators)
