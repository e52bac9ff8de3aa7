"""The sensor sets a law can read, and the noise of production sensors.

Three sets (:data:`SENSOR_SETS`), named for what a car would need to carry:

* ``full``: the full state of the design model, positions relative to the quasi-static equilibrium
  on the current road (``xi_<dof>``) and velocities (``<dof>_dot``): 28 signals no car measures
  (the full-state LQR's);
* ``velocities``: the suspension extension velocities and the body-point velocities at the four
  corners (the centralized H-infinity law's; with lateral actuators also the lateral ones);
* ``ecu``: what a production active suspension carries: a vertical accelerometer on the body at
  each corner's body point (``body_z_acc_i``) [m/s^2], one on each wheel (``wheel_z_acc_i``)
  [m/s^2] and a travel sensor per corner (``susp_travel_i``) [m]: 12 signals; with lateral
  actuators also the body's lateral acceleration at each corner (``body_y_acc_i``) and the lateral
  travel (``susp_y_travel_i``): 20.

Noise (``sensor_noise``): white, Gaussian, independent between sensors and control instants, at
the control rate, with the standard deviations of :data:`NOISE_STD` by kind of sensor:
accelerometers 0.05 m/s^2 rms (a MEMS accelerometer of about 0.3 mg/sqrt(Hz) over a few hundred
Hz), travel sensors 0.2 mm rms (a 12-bit reading of about 0.2 m of travel, with some margin).
The designs that model sensor noise assume these levels.

Ranges (:data:`MEASUREMENT_RANGE`, :func:`measurement_range`): the readings an exported law
(:mod:`chassiskit.ride.codegen.c`) accepts; outside them, or NaN, the reading is a fault and the law
holds its last command. Body accelerometers +-50 m/s^2 (5.1 g: production body accelerometers are
+-2 g to +-6 g parts), wheel accelerometers +-500 m/s^2 (51 g: hub-mounted parts span +-50 g to
+-100 g), travel sensors +-0.2 m (beyond any passenger car's travel between its end stops, about
+-0.1 m). On wu2014, passive, a class D road at 90 km/h (20 s, seed 1) peaks at 15.7 m/s^2 on the
body and 134 m/s^2 on a wheel, a class C road at 7.8 and 67 m/s^2: three times inside the ranges. A
reading outside them is a broken sensor or wire, not the car.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError, closest_hint
from .fullcar import DOF

#: The sensor sets by name (see the module).
SENSOR_SETS = ("full", "velocities", "ecu")

#: Noise standard deviation by kind of sensor [the signal's unit]: ``acceleration`` [m/s^2], ``travel`` [m].
NOISE_STD = {"acceleration": 0.05, "travel": 0.2e-3}

#: The range of a valid reading by kind of sensor, ``|m| <= range`` [the signal's unit] (see the module).
MEASUREMENT_RANGE = {"body_acceleration": 50.0, "wheel_acceleration": 500.0, "travel": 0.2}

#: The stream of the sensor noise's random numbers beside the road seed (the road's own stream
#: is the seed alone, so the noise is independent of the road drawn with the same seed).
NOISE_STREAM = 0x5E45


def check_sensor_set(name: str) -> str:
    """``name`` if it is one of :data:`SENSOR_SETS`, else :class:`~chassiskit.errors.InputError`
    (``where="sensors"``)."""
    if name not in SENSOR_SETS:
        hint = closest_hint(str(name), SENSOR_SETS, otherwise="")
        raise InputError(f"must be one of {', '.join(SENSOR_SETS)}, got {name!r}{hint}", where="sensors")
    return name


def signals(sensors: str, lateral: bool = True) -> tuple[str, ...]:
    """The signal names (:meth:`chassiskit.ride.fullcar.StateSpaceModel.signal_rows`) of the set
    ``sensors``; ``lateral``: with the lateral actuators' sensors (``actuators="all"``).

    Examples
    --------
    >>> signals("ecu", lateral=False)[:5]
    ('body_z_acc_1', 'body_z_acc_2', 'body_z_acc_3', 'body_z_acc_4', 'wheel_z_acc_1')
    >>> len(signals("ecu", lateral=False)), len(signals("ecu"))
    (12, 20)
    """
    check_sensor_set(sensors)
    c = range(1, 5)
    if sensors == "full":
        return tuple(f"xi_{d}" for d in DOF) + tuple(f"{d}_dot" for d in DOF)
    if sensors == "velocities":
        out = [f"susp_vel_{i}" for i in c] + ([f"susp_y_vel_{i}" for i in c] if lateral else [])
        out += [f"body_z_vel_{i}" for i in c] + ([f"body_y_vel_{i}" for i in c] if lateral else [])
        return tuple(out)
    out = [f"body_z_acc_{i}" for i in c] + [f"wheel_z_acc_{i}" for i in c] + [f"susp_travel_{i}" for i in c]
    if lateral:
        out += [f"body_y_acc_{i}" for i in c] + [f"susp_y_travel_{i}" for i in c]
    return tuple(out)


def noise_std(name: str) -> float:
    """The noise standard deviation of the sensor of signal ``name`` (:data:`NOISE_STD`) [its unit].

    Raises
    ------
    InputError
        ``name`` is not a signal of a sensor with a documented noise level (an accelerometer or a
        travel sensor: the ``ecu`` set).
    """
    if name in signals("ecu") and "_acc_" in name:
        return NOISE_STD["acceleration"]
    if name in signals("ecu"):
        return NOISE_STD["travel"]
    raise InputError(f"sensor noise is defined for accelerometers and travel sensors (sensors ecu); the law reads "
                     f"'{name}'", where="sensor_noise")


def measurement_range(name: str) -> float | None:
    """The largest valid ``|reading|`` of the sensor of signal ``name`` (:data:`MEASUREMENT_RANGE`) [its unit],
    or None for a signal that is not an ECU sensor's (a velocity, a state: only a non-finite value is a fault).

    Examples
    --------
    >>> measurement_range("wheel_z_acc_1"), measurement_range("susp_travel_2"), measurement_range("susp_vel_1")
    (500.0, 0.2, None)
    """
    if name not in signals("ecu"):
        return None
    if "_acc_" in name:
        return MEASUREMENT_RANGE["wheel_acceleration" if name.startswith("wheel_") else "body_acceleration"]
    return MEASUREMENT_RANGE["travel"]


def measurement_noise(names, n_instants: int, seed: int, noise_free=()) -> np.ndarray:
    """White sensor noise for the signals ``names`` at ``n_instants`` control instants: array
    (n_instants, len(names)) [each signal's unit], drawn from ``numpy.random.default_rng((NOISE_STREAM, seed))``
    (``seed``: the road's seed) with the standard deviations :func:`noise_std`. The signals in
    ``noise_free`` get none: those a law does not feed into its commands but that the engine's
    semi-active clipping reads (a damper's own extension velocity, its physics, not a sensor)."""
    free = set(noise_free)
    std = np.array([0.0 if m in free else noise_std(m) for m in names], dtype=float)
    rng = np.random.default_rng((NOISE_STREAM, int(seed)))
    return rng.standard_normal((int(n_instants), std.size)) * std
