"""Ride metrics of a simulation: per-channel statistics, ISO 2631-1 comfort values, limit checks."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import defaults
from . import iso2631


#: Paper A's actuator force limit [N]: the default of every simulation and case (:mod:`chassiskit.defaults`;
#: :mod:`chassiskit.ride.simulate` imports it from this module, which imports nothing of the simulation).
DEFAULT_FORCE_LIMIT_N = defaults.FORCE_LIMIT_N


@dataclass(frozen=True)
class Limits:
    """Paper A's design limits [SI]: suspension travel, tyre deflection, actuator force."""

    susp_travel_m: float = 0.1
    tire_defl_m: float = 0.02
    force_n: float = DEFAULT_FORCE_LIMIT_N


def channel_stats(y: np.ndarray, names) -> dict[str, dict[str, float]]:
    """``{"std": {...}, "rms": {...}, "max_abs": {...}}`` per channel (columns of ``y``)."""
    y = np.asarray(y, dtype=float)
    std = y.std(axis=0)
    rms = np.sqrt(np.mean(y * y, axis=0))
    mx = np.abs(y).max(axis=0)
    return {
        "std": {n: float(v) for n, v in zip(names, std)},
        "rms": {n: float(v) for n, v in zip(names, rms)},
        "max_abs": {n: float(v) for n, v in zip(names, mx)},
    }


def exceed_fraction(y: np.ndarray, limit: float) -> float:
    """Fraction of time steps at which ANY column of ``y`` is beyond ``+-limit``."""
    y = np.atleast_2d(np.asarray(y, dtype=float).T).T
    return float(np.mean(np.any(np.abs(y) > limit, axis=1)))


def ride_metrics(result, limits: Limits = Limits(), drop_s: float = 0.0) -> dict:
    """Metrics of a :class:`~chassiskit.ride.simulate.SimulationResult`.

    Returns the ``ride simulate --json`` structure: ``std``, ``rms``, ``max_abs`` per channel;
    ``iso2631`` with ``seat_z_aw`` and ``body_z_aw`` (Wk), ``body_y_aw`` (Wd) [m/s^2] and
    ``seat_z_vdv`` (Wk) [m/s^1.75]; ``limits`` with the fraction of time any corner's
    suspension travel or tyre deflection is beyond its limit, and the fraction of time the
    applied command had been clipped at the force limit.

    Parameters
    ----------
    drop_s : float
        Initial time to leave out of every statistic [s] (start-up transient).
    """
    keep = result.t >= result.t[0] + drop_s
    y = result.y[keep]
    names = list(result.outputs)
    out = channel_stats(y, names)
    fs = 1.0 / result.dt

    def ch(n):
        return y[:, names.index(n)]

    out["iso2631"] = {
        "seat_z_aw": float(iso2631.weighted_rms(ch("seat_z_acc"), fs, "Wk")),
        "body_z_aw": float(iso2631.weighted_rms(ch("body_z_acc"), fs, "Wk")),
        "body_y_aw": float(iso2631.weighted_rms(ch("body_y_acc"), fs, "Wd")),
        "seat_z_vdv": float(iso2631.vdv(ch("seat_z_acc"), fs, "Wk")),
    }
    travel = np.column_stack([ch(f"susp_travel_{i}") for i in range(1, 5)])
    tyre = np.column_stack([ch(f"tire_defl_{i}") for i in range(1, 5)])
    out["limits"] = {
        "susp_travel_exceed_frac": exceed_fraction(travel, limits.susp_travel_m),
        "tire_defl_exceed_frac": exceed_fraction(tyre, limits.tire_defl_m),
        "force_saturated_frac": float(np.mean(result.saturated[keep])),
    }
    return out
