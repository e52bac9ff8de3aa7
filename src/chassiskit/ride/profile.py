"""Measured road profiles: heights against travelled distance, read from a file, and the wheel inputs
of a car driving over them at a constant speed.

A profile file (a profilometer's export) has the columns ``distance_m`` and either ``z_m`` (one
track: both sides alike) or ``z_left_m`` and ``z_right_m`` [m], distances increasing, at any spacing;
the heights are interpolated linearly at the simulation step. It is read by the reader core of the
wheel-input files (:func:`chassiskit.csvread.read_numbers`), with the same rules. Where the car
stands and how long it drives: :mod:`chassiskit.conventions` (road profiles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import defaults
from ..conventions import CORNER_IS_REAR, CORNER_TRACK
from ..csvread import read_numbers
from ..errors import InputError, closest_hint
from .road import WheelInput

#: The columns a profile file may have: ``distance_m`` and ``z_m``, or ``distance_m``, ``z_left_m`` and ``z_right_m``.
PROFILE_COLUMNS = ("distance_m", "z_m", "z_left_m", "z_right_m")
#: Largest height a profile may hold [m]: a road's unevenness is centimetres; a metre is a unit mistake.
MAX_ABS_HEIGHT_M = 1.0
#: Largest distance a profile may hold [m] (10,000 km).
MAX_ABS_DISTANCE_M = 1e7
#: Most time steps a run over a profile may take (as :class:`chassiskit.ride.road.RoadSpec`).
MAX_STEPS = 5e7


@dataclass(frozen=True)
class RoadProfile:
    """Road heights against travelled distance on the two tracks.

    ``distance`` [m] shape (n,), strictly increasing; ``z_left``, ``z_right`` [m] shape (n,) (the same
    array for a one-track profile); ``source`` names the file in messages.
    """

    distance: np.ndarray
    z_left: np.ndarray
    z_right: np.ndarray
    source: str = "road profile"

    @property
    def length(self) -> float:
        """Distance from the first to the last point [m]."""
        return float(self.distance[-1] - self.distance[0])


def _check_header(header: list[str], where: str) -> None:
    expected = "expected distance_m and z_m, or distance_m, z_left_m and z_right_m"
    for h in header:
        if h not in PROFILE_COLUMNS:
            if h == "t_s":
                raise InputError("a time-based wheel-input file (column 't_s'): give it with --road, not as a "
                                 "road profile", where=where)
            hint = closest_hint(h, PROFILE_COLUMNS, form=" (did you mean '{}'?)")
            raise InputError(f"unknown column {h!r}{hint}; {expected}", where=where)
    if len(set(header)) != len(header):
        dup = next(h for h in header if header.count(h) > 1)
        raise InputError(f"column '{dup}' appears twice", where=where)
    if "z_m" in header and ("z_left_m" in header or "z_right_m" in header):
        raise InputError("give z_m (one track) or z_left_m and z_right_m, not both", where=where)
    missing = [c for c in ("distance_m",) if c not in header]
    if "z_m" not in header:
        missing += [c for c in ("z_left_m", "z_right_m") if c not in header] if ("z_left_m" in header or "z_right_m" in header) \
            else ["z_m (or z_left_m and z_right_m)"]
    if missing:
        raise InputError(f"missing column(s): {', '.join(missing)}", where=where)


def _limit(column: str) -> tuple[float, str]:
    return (MAX_ABS_DISTANCE_M, "m") if column == "distance_m" else (MAX_ABS_HEIGHT_M, "m")


def read_profile(path) -> RoadProfile:
    """Read and validate a road-profile CSV (``distance_m`` and ``z_m``, or ``z_left_m`` and ``z_right_m`` [m]).

    Raises
    ------
    InputError
        As :func:`chassiskit.ride.road.read_wheel_input` (missing file, not UTF-8, missing, unknown
        or duplicate columns, ragged rows, text, non-finite values, fields over the size limit),
        and: both ``z_m`` and a per-side column, heights beyond +-:data:`MAX_ABS_HEIGHT_M`,
        distances beyond :data:`MAX_ABS_DISTANCE_M`, fewer than 2 rows, distances not strictly
        increasing; the message names the file, line and column.
    """
    where = str(path)
    table = read_numbers(path, _check_header, _limit)
    if table.values.shape[0] < 2:
        raise InputError("needs at least 2 data rows", where=where)
    col = {h: table.values[:, k].copy() for k, h in enumerate(table.header)}
    d = col["distance_m"]
    bad = np.flatnonzero(np.diff(d) <= 0)
    if bad.size:
        k = bad[0] + 1
        raise InputError(f"distance not increasing ({d[k - 1]:g} then {d[k]:g})",
                         where=f"{where}, line {table.lines[k]}, column distance_m")
    if "z_m" in col:
        return RoadProfile(d, col["z_m"], col["z_m"], where)
    return RoadProfile(d, col["z_left_m"], col["z_right_m"], where)


def profile_wheel_input(profile: RoadProfile, wheelbase_m: float, speed_kmh: float,
                        dt_s: float = defaults.DT_S) -> WheelInput:
    """The wheel inputs of a car driving over ``profile`` at ``speed_kmh``, sampled every ``dt_s``.

    At ``t = 0`` the rear axle stands at the profile's first distance ``d0`` and the front axle a
    wheelbase ``L`` ahead; at time ``t`` the rear wheels are at ``d0 + v t`` and the front ones at
    ``d0 + L + v t`` (so the rear wheels see what the front ones saw ``L / v`` earlier). The run
    ends when the front axle reaches the last distance: it lasts ``T = (length - L) / v``, sampled
    at ``t_k = k dt_s`` for ``t_k <= T``. Heights are interpolated linearly between the profile's
    points; corners 1 and 3 run on the left track, 2 and 4 on the right; the lateral inputs are zero.

    Parameters
    ----------
    profile : RoadProfile
        The road.
    wheelbase_m : float
        Wheelbase ``L`` [m].
    speed_kmh : float
        Constant speed [km/h].
    dt_s : float
        Time step [s].

    Raises
    ------
    InputError
        A speed or step that is not a positive number (``where="speed_kmh"``, ``"dt_s"``); a profile
        no longer than the wheelbase, or too short for two time steps at this speed, or a run of
        more than 5e7 steps (naming the file).
    """
    for name, v in (("speed_kmh", speed_kmh), ("dt_s", dt_s)):
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise InputError(f"must be a positive number, got {v!r}", where=name)
    if not (math.isfinite(wheelbase_m) and wheelbase_m > 0):
        raise InputError(f"wheelbase must be positive, got {wheelbase_m}", where="vehicle")
    span = profile.length
    if span <= wheelbase_m:
        raise InputError(f"the profile is {span:g} m long, no longer than the wheelbase {wheelbase_m:g} m: the front "
                         "axle starts a wheelbase ahead of the first distance and must have road to drive on",
                         where=profile.source)
    v = speed_kmh / 3.6
    duration = (span - wheelbase_m) / v
    steps = duration / dt_s
    if steps > MAX_STEPS:
        raise InputError(f"a run of {duration:g} s at {speed_kmh:g} km/h is {steps:.3g} steps of {dt_s:g} s, more than "
                         f"{MAX_STEPS:.0e}", where=profile.source)
    n = int(math.floor(steps + 1e-9)) + 1  # 1e-9: a run of exactly k steps has its last sample at T
    if n < 2:
        raise InputError(f"the run lasts {duration:g} s at {speed_kmh:g} km/h ({span:g} m of profile less the wheelbase "
                         f"{wheelbase_m:g} m), less than one time step of {dt_s:g} s", where=profile.source)
    t = np.arange(n) * dt_s
    s_rear = profile.distance[0] + v * t
    s_front = s_rear + wheelbase_m
    r = np.zeros((n, 8))  # zr_1..4, yr_1..4 (lateral zero) as one array: WheelInput.r is it
    tracks = (profile.z_left, profile.z_right)
    for i in range(4):
        r[:, i] = np.interp(s_rear if CORNER_IS_REAR[i] else s_front, profile.distance, tracks[CORNER_TRACK[i]])
    return WheelInput(t, r[:, :4], r[:, 4:])
