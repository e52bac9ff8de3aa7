"""The rig: how a steering test's rows are written from the wheel's poses.

A K&C rig measures the wheel's pose (orientation, centre) and reports where the contact
patch is and how far it lies below the wheel centre. What that means depends on the
rig's pad (:data:`RIGS`):

* ``"fixed-pad"``: the pad stays on the straight-ahead ground plane z = 0 (an Adams/Car
  steering analysis, a rig in position control): the contact patch, the lowest point of
  the wheel disc, stays on it and the loaded radius follows the wheel centre.
* ``"constant-load"``: the pad holds a constant vertical wheel load and moves with the
  wheel: the loaded radius stays at its straight-ahead value and the contact patch's
  height follows the wheel centre.

A pad drift (``pad_drift_mm_per_deg``, ``pad_drift_mm_per_deg2``) adds a height
``a steer + b steer^2`` to either, for any mix in between. The contact patch is always
the lowest point of the disc at the pad's height; the parameters (defined on the
straight-ahead ground plane) are the same for all of them.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .data import SteerTest
from .geometry import angles_from_pose, up_in_wheel_plane
from .synth import AxisGeometry

#: The pad behaviours :func:`synthesize` writes.
RIGS = ("fixed-pad", "constant-load")


#: Largest steer of a steering test [deg], either way: a road wheel's lock is about 45 deg.
MAX_STEER_DEG = 90.0
#: Most steer steps of one synthetic test.
MAX_STEPS = 1_000_000


def steer_sweep(steer_max_deg: float = 20.0, steps: int = 41, sweep: str = "single", steer_min_deg: float | None = None):
    """Steer targets of a steering test, in test order.

    Parameters
    ----------
    steer_max_deg : float
        Largest left steer [deg], > 0.
    steps : int
        Number of steps across ``[steer_min_deg, steer_max_deg]``, >= 3.
    sweep : {"single", "updown"}
        ``"single"``: one pass from right to left lock. ``"updown"``: straight-ahead to
        left lock, to right lock and back to straight-ahead (the up sweep, steer
        increasing, then the down sweep, steer decreasing, then up again).
    steer_min_deg : float, optional
        Largest right steer (negative) [deg]; ``-steer_max_deg`` by default.

    Returns
    -------
    steer_deg : ndarray
        Targets [deg].
    direction : ndarray of str
        ``"up"`` or ``"down"`` for each row.
    """
    if not (np.isfinite(steer_max_deg) and steer_max_deg > 0):
        raise InputError(f"must be a finite number > 0, got {steer_max_deg!r}", where="steer_max_deg")
    hi = float(steer_max_deg)
    lo = -hi if steer_min_deg is None else float(steer_min_deg)
    for name, v in (("steer_max_deg", hi), ("steer_min_deg", lo)):
        if not (np.isfinite(v) and abs(v) <= MAX_STEER_DEG):  # beyond, the angles wrap and the data lie
            raise InputError(f"must be within +-{MAX_STEER_DEG:g} deg (a road wheel's steer), got {v!r}", where=name)
    if not lo < hi:
        raise InputError(f"must be below steer_max_deg, got {lo!r}", where="steer_min_deg")
    if not 3 <= int(steps) <= MAX_STEPS:
        raise InputError(f"need 3 to {MAX_STEPS} steps, got {steps!r}", where="steps")
    a = np.linspace(lo, hi, int(steps))
    if sweep == "single":
        return a, np.array(["up"] * a.size)
    if sweep != "updown":
        raise InputError(f"unknown sweep {sweep!r}; use 'single' or 'updown'", where="sweep")
    if lo >= 0:
        raise InputError("an up-down sweep needs steer_min_deg < 0", where="steer_min_deg")
    i0 = int(np.argmin(np.abs(a)))
    up1 = a[i0:]
    down = a[::-1][1:]
    up2 = a[1 : i0 + 1]
    steer = np.concatenate([up1, down, up2])
    direction = np.array(["up"] * up1.size + ["down"] * down.size + ["up"] * up2.size)
    return steer, direction


def rows_from_poses(R, W, wheel_centre0_mm, pad_height_mm=None):
    """The nine canonical columns of a set of exact poses.

    Parameters
    ----------
    R : ndarray, shape (k, 3, 3)
        Wheel orientations.
    W : ndarray, shape (k, 3)
        Wheel-centre positions [mm].
    wheel_centre0_mm : array_like, shape (3,)
        Straight-ahead wheel centre [mm].
    pad_height_mm : array_like, shape (k,), optional
        Height of the rig's pad above the straight-ahead ground plane [mm]; 0 (a fixed
        pad) by default.

    Returns
    -------
    dict of str to ndarray
        Canonical columns; the contact patch is where the wheel plane's downward line
        from the centre meets the pad, the loaded radius the length of that line.
    """
    steer, camber, spin = angles_from_pose(R)
    up = up_in_wheel_plane(R[..., :, 1])
    pad = np.zeros(W.shape[0]) if pad_height_mm is None else np.asarray(pad_height_mm, float)
    radius = (W[:, 2] - pad) / up[:, 2]
    c = W - radius[:, None] * up
    wc = W - np.asarray(wheel_centre0_mm, float)
    return {
        "steer_deg": steer,
        "camber_deg": camber,
        "spin_deg": spin,
        "wc_x_mm": wc[:, 0],
        "wc_y_mm": wc[:, 1],
        "wc_z_mm": wc[:, 2],
        "contact_x_mm": c[:, 0],
        "contact_y_mm": c[:, 1],
        "loaded_radius_mm": radius,
    }


def pad_height(rig, R, W, wheel_centre0_mm, drift_mm_per_deg: float = 0.0, drift_mm_per_deg2: float = 0.0):
    """Height of the rig's pad above the straight-ahead ground plane for each pose [mm].

    Parameters
    ----------
    rig : {"fixed-pad", "constant-load"}
        See the module text.
    R : ndarray, shape (k, 3, 3)
        Wheel orientations.
    W : ndarray, shape (k, 3)
        Wheel-centre positions [mm].
    wheel_centre0_mm : array_like, shape (3,)
        Straight-ahead wheel centre (its norm is the straight-ahead loaded radius) [mm].
    drift_mm_per_deg, drift_mm_per_deg2 : float
        Pad drift ``a steer + b steer^2`` added [mm/deg, mm/deg^2].

    Returns
    -------
    ndarray, shape (k,)
        0 for a fixed pad; ``W_z - R0 up_z`` (the loaded radius held at its
        straight-ahead value R0) for a constant load; plus the drift.
    """
    if rig not in RIGS:
        raise InputError(f"unknown rig {rig!r}; use one of {', '.join(RIGS)}", where="rig")
    for v, name in ((drift_mm_per_deg, "pad_drift_mm_per_deg"), (drift_mm_per_deg2, "pad_drift_mm_per_deg2")):
        if not np.isfinite(v):
            raise InputError(f"must be a finite number, got {v!r}", where=name)
    steer = angles_from_pose(R)[0]
    h = drift_mm_per_deg * steer + drift_mm_per_deg2 * steer**2
    if rig == "constant-load":
        r0 = float(np.linalg.norm(wheel_centre0_mm))
        h = h + W[:, 2] - r0 * up_in_wheel_plane(R[..., :, 1])[:, 2]
    return h


def synthesize(
    geometry,
    steer_deg=None,
    *,
    direction=None,
    noise_deg: float = 0.0,
    noise_mm: float = 0.0,
    seed=None,
    side: str = "left",
    hysteresis_mm: float = 0.0,
    rig: str = "fixed-pad",
    pad_drift_mm_per_deg: float = 0.0,
    pad_drift_mm_per_deg2: float = 0.0,
    source: str = "<synth>",
) -> SteerTest:
    """Canonical steering-test rows from a geometry (the test bed of the solvers).

    Parameters
    ----------
    geometry : AxisGeometry or MovingAxisGeometry
        The kinematics.
    steer_deg : array_like, optional
        Wheel steer targets in test order [deg]; ``steer_sweep()`` by default.
    direction : array_like of str, optional
        ``"up"``/``"down"`` per row (from :func:`steer_sweep`); used by ``hysteresis_mm``.
    noise_deg : float
        Standard deviation of Gaussian noise added to steer, camber and spin [deg].
    noise_mm : float
        Standard deviation of Gaussian noise added to the five displacements and the
        loaded radius [mm].
    seed : int or numpy.random.Generator, optional
        Noise seed.
    side : {"left", "right"}
        ``"right"`` writes a right wheel in the vehicle frame (the left-wheel rows
        mirrored), as a rig reports it.
    hysteresis_mm : float
        Simple hysteresis: the down-sweep rows turn about the axis moved inboard by this
        much [mm] (fixed axes only).
    rig : {"fixed-pad", "constant-load"}
        How the rig's pad moves (module text): fixed on the ground (loaded radius
        follows) or with the wheel at constant load (loaded radius constant).
    pad_drift_mm_per_deg, pad_drift_mm_per_deg2 : float
        Pad height ``a steer + b steer^2`` added to the rig's [mm/deg, mm/deg^2].
    source : str
        Name used in messages.

    Returns
    -------
    SteerTest
    """
    if side not in ("left", "right"):
        raise InputError(f"unknown side {side!r}; use 'left' or 'right'", where="side")
    for v, name in ((noise_deg, "noise_deg"), (noise_mm, "noise_mm")):
        if not (np.isfinite(v) and v >= 0):
            raise InputError(f"must be a finite number >= 0, got {v!r}", where=name)
    if steer_deg is None:
        steer_deg, direction = steer_sweep()
    steer = np.asarray(steer_deg, float).reshape(-1)
    theta = geometry.theta_for_steer(steer)
    R, W = geometry.pose(theta)
    if hysteresis_mm:
        if not isinstance(geometry, AxisGeometry):
            raise InputError("hysteresis is modelled for fixed axes only", where="hysteresis_mm")
        if direction is None:
            raise InputError("hysteresis needs the sweep direction of each row", where="hysteresis_mm")
        down = np.asarray(direction) == "down"
        if down.any():
            g2 = geometry.shifted(hysteresis_mm)
            th2 = g2.theta_for_steer(steer[down])
            R2, W2 = g2.pose(th2)
            R[down], W[down] = R2, W2
    pad = pad_height(rig, R, W, geometry.wheel_centre0_mm, pad_drift_mm_per_deg, pad_drift_mm_per_deg2)
    cols = rows_from_poses(R, W, geometry.wheel_centre0_mm, pad)
    if noise_deg or noise_mm:
        rng = np.random.default_rng(seed)
        for c in cols:
            s = noise_deg if c.endswith("_deg") else noise_mm
            cols[c] = cols[c] + rng.normal(0.0, s, cols[c].shape)
    test = SteerTest.from_columns(cols, source=source)
    return test.mirrored() if side == "right" else test
