"""Ride metrics of a simulation: per-channel statistics, ISO 2631-1 comfort values, limit checks.

The per-channel statistics and the limit fractions come from one compiled pass over the outputs
(two for the standard deviation, which subtracts the mean first, as NumPy does), without copies
of the record; each column's sums run row after row, the order of NumPy's ``axis=0`` reductions
of a C-ordered (n, m) array, so the numbers are those of ``np.ascontiguousarray(y).std(axis=0)``
bit for bit (tested), whatever the memory order of ``y``. (NumPy itself sums a contiguous column
pairwise, so ``y.std(axis=0)`` of the F-ordered outputs, or of one column, may differ in the last
bits.) The ISO 2631 weightings are FFT filters whose sampled
responses are cached per record length (:mod:`chassiskit.ride.iso2631`); the seat channel is
weighted once for its a_w and its VDV.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .. import defaults
from ..errors import InputError
from . import iso2631


#: Paper A's actuator force limit [N]: the default of every simulation and case (:mod:`chassiskit.defaults`;
#: :mod:`chassiskit.ride.simulation` imports it from this module, which imports nothing of the simulation).
DEFAULT_FORCE_LIMIT_N = defaults.FORCE_LIMIT_N


@dataclass(frozen=True)
class Limits:
    """Paper A's design limits [SI]: suspension travel, tyre deflection, actuator force."""

    susp_travel_m: float = 0.1
    tire_defl_m: float = 0.02
    force_n: float = DEFAULT_FORCE_LIMIT_N


_NO_COLUMNS = np.zeros(0, dtype=np.int64)


def _as_columns(y) -> np.ndarray:
    """``y`` as a 2-D float array, C- or F-ordered as it is (a copy only for another dtype or layout)."""
    y = np.asarray(y, dtype=float)
    y = y.reshape(-1, 1) if y.ndim == 1 else y
    return y if (y.flags.c_contiguous or y.flags.f_contiguous) else np.ascontiguousarray(y)


def _column_moments(y: np.ndarray, cols_a=_NO_COLUMNS, limit_a: float = 0.0, cols_b=_NO_COLUMNS, limit_b: float = 0.0):
    """:func:`chassiskit.ride.moments.moments`; a record without rows gives NaN for every statistic (not a division
    by zero). The compiled pass is imported on first use: importing this module loads no numba."""
    from .moments import moments

    if y.shape[0] == 0:
        nan = np.full(y.shape[1], np.nan)
        return nan, nan.copy(), nan.copy(), math.nan, math.nan
    std, rms, mx, count_a, count_b = moments(y, cols_a, float(limit_a), cols_b, float(limit_b))
    return std, rms, mx, count_a / y.shape[0], count_b / y.shape[0]


def channel_stats(y: np.ndarray, names) -> dict[str, dict[str, float]]:
    """``{"std": {...}, "rms": {...}, "max_abs": {...}}`` per channel (columns of ``y``)."""
    std, rms, mx, _, _ = _column_moments(_as_columns(y))
    return _named(names, std, rms, mx)


def _named(names, std, rms, mx) -> dict[str, dict[str, float]]:
    return {
        "std": {n: float(v) for n, v in zip(names, std)},
        "rms": {n: float(v) for n, v in zip(names, rms)},
        "max_abs": {n: float(v) for n, v in zip(names, mx)},
    }


def exceed_fraction(y: np.ndarray, limit) -> float:
    """Fraction of time steps at which ANY column of ``y`` is beyond ``+-limit`` (a number, or one per column)."""
    y = _as_columns(y)
    if np.ndim(limit) > 0:  # per-column limits: NumPy's broadcast
        return float(np.mean(np.any(np.abs(y) > np.asarray(limit, dtype=float), axis=1))) if y.shape[0] else math.nan
    return float(_column_moments(y, np.arange(y.shape[1], dtype=np.int64), limit)[3])


@dataclass(frozen=True)
class ComfortValues:
    """ISO 2631-1 comfort values of a run.

    Attributes
    ----------
    seat_z_aw : float
        Frequency-weighted RMS (Wk) of the seat's vertical acceleration [m/s^2].
    body_z_aw : float
        Frequency-weighted RMS (Wk) of the body's vertical acceleration [m/s^2].
    body_y_aw : float
        Frequency-weighted RMS (Wd) of the body's lateral acceleration [m/s^2].
    seat_z_vdv : float
        Vibration dose value (Wk) of the seat's vertical acceleration [m/s^1.75].
    """

    seat_z_aw: float
    body_z_aw: float
    body_y_aw: float
    seat_z_vdv: float


@dataclass(frozen=True)
class LimitFractions:
    """How much of a run is beyond paper A's limits (:class:`Limits`), as fractions of the time steps.

    Attributes
    ----------
    susp_travel_exceed_frac : float
        Fraction of steps at which any corner's suspension travel is beyond its limit [-].
    tire_defl_exceed_frac : float
        Fraction of steps at which any corner's tyre deflection is beyond its limit [-].
    force_saturated_frac : float
        Fraction of steps at which the applied command had been clipped at the force limit [-].
    lift_off_frac : float or None
        A car with nonlinear elements: fraction of steps at which any wheel is off the ground [-]
        (0 without ``tire_lift_off``); ``None`` for the linear car, whose JSON leaves it out.
    bump_stop_frac : float or None
        A car with nonlinear elements: fraction of steps at which any end stop (bump or rebound)
        is engaged [-]; ``None`` for the linear car, left out of its JSON.
    """

    susp_travel_exceed_frac: float
    tire_defl_exceed_frac: float
    force_saturated_frac: float
    lift_off_frac: float | None = None
    bump_stop_frac: float | None = None


@dataclass(frozen=True)
class RideMetrics:
    """The ride metrics of one run (:func:`ride_metrics`).

    Attributes
    ----------
    std : dict of str to float
        Standard deviation of each output channel, by channel name [channel unit].
    rms : dict of str to float
        Root mean square of each output channel [channel unit].
    max_abs : dict of str to float
        Largest absolute value of each output channel [channel unit].
    iso2631 : ComfortValues
        ISO 2631-1 weighted comfort values.
    limits : LimitFractions
        Time fractions beyond the design limits.
    """

    std: dict
    rms: dict
    max_abs: dict
    iso2631: ComfortValues
    limits: LimitFractions

    def to_dict(self) -> dict:
        """The ``ride simulate --json`` structure: ``std``, ``rms``, ``max_abs`` (channel -> value),
        ``iso2631`` and ``limits`` (field -> value), new dicts in that order."""
        limits = {k: v for k, v in asdict(self.limits).items() if v is not None}  # the linear car's as before
        return {"std": dict(self.std), "rms": dict(self.rms), "max_abs": dict(self.max_abs),
                "iso2631": asdict(self.iso2631), "limits": limits}

    @classmethod
    def from_dict(cls, d) -> "RideMetrics":
        """The metrics of a :meth:`to_dict` structure (e.g. read back from ``ride simulate --json``)."""
        return cls(std=dict(d["std"]), rms=dict(d["rms"]), max_abs=dict(d["max_abs"]),
                   iso2631=ComfortValues(**d["iso2631"]), limits=LimitFractions(**d["limits"]))


def ride_metrics(result, limits: Limits = Limits(), drop_s: float = 0.0) -> RideMetrics:
    """Metrics of a :class:`~chassiskit.ride.simulation.SimulationResult`.

    Returns a :class:`RideMetrics`: ``std``, ``rms``, ``max_abs`` per channel; ``iso2631``
    (:class:`ComfortValues`: a_w of seat and body, VDV of the seat); ``limits``
    (:class:`LimitFractions`: the fraction of time any corner's suspension travel or tyre
    deflection is beyond its limit, and the fraction of time the applied command had been clipped
    at the force limit). :meth:`RideMetrics.to_dict` gives the ``ride simulate --json`` structure.

    Parameters
    ----------
    result : SimulationResult
        The run.
    limits : Limits
        The design limits the fractions are counted against.
    drop_s : float
        Initial time to leave out of every statistic [s] (start-up transient).
    """
    t = np.asarray(result.t)
    start = int(np.searchsorted(t, t[0] + drop_s, side="left"))  # the first sample at or after t0 + drop_s
    if start >= t.size:
        raise InputError(f"leaves no sample of the {float(t[-1] - t[0]):g} s record, got {drop_s!r} s", where="drop_s")
    y = _as_columns(result.y)[start:]
    names = list(result.output_labels)
    col = names.index
    travel = np.array([col(f"susp_travel_{i}") for i in range(1, 5)], dtype=np.int64)
    tyre = np.array([col(f"tire_defl_{i}") for i in range(1, 5)], dtype=np.int64)
    std, rms, mx, f_travel, f_tyre = _column_moments(y, travel, limits.susp_travel_m, tyre, limits.tire_defl_m)
    stats = _named(names, std, rms, mx)
    fs = 1.0 / result.dt
    seat_w = iso2631.weight_signal(y[:, col("seat_z_acc")], fs, "Wk")
    comfort = ComfortValues(
        seat_z_aw=float(iso2631.weighted_rms(seat_w, fs, None)),
        body_z_aw=float(iso2631.weighted_rms(y[:, col("body_z_acc")], fs, "Wk")),
        body_y_aw=float(iso2631.weighted_rms(y[:, col("body_y_acc")], fs, "Wd")),
        seat_z_vdv=float(iso2631.vdv(seat_w, fs, None)),
    )
    events = getattr(result, "events", None)
    extra = {}
    if events is not None:  # the nonlinear car's contact and stop events (chassiskit.ride.nonlinear: bits 1, 2)
        ev = events[start:]
        extra = {"lift_off_frac": float(np.mean((ev & 1) != 0)), "bump_stop_frac": float(np.mean((ev & 2) != 0))}
    fractions = LimitFractions(susp_travel_exceed_frac=f_travel, tire_defl_exceed_frac=f_tyre,
                               force_saturated_frac=float(np.mean(result.saturated[start:])), **extra)
    return RideMetrics(std=stats["std"], rms=stats["rms"], max_abs=stats["max_abs"], iso2631=comfort, limits=fractions)
