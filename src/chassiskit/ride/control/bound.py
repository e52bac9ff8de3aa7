"""The full-state bound: the front of the Wk-weighted LQR with ideal measurements, from the exact stationary solution.

No law reading sensors can do better, at a given travel, than the full-state LQR of a cost on the
comfort values themselves with every state known exactly; an output-feedback law on noisy sensors
is judged by how close it comes. :func:`front` sweeps that LQR (the cost of
:mod:`chassiskit.ride.control.tuning`, the actuators of the run, the car's actuator lag as states)
along its comfort weight ``rho`` and evaluates each design's continuous closed loop on the road
exactly (:func:`chassiskit.ride.stationary.stationary_std`, ISO 2631 Wk on the body's and the
seat's vertical acceleration): body and seat a_w against the worst corner's travel rms, as ratios
to the passive car's. Where a design's worst tyre deflection exceeds ``tire_ratio`` times the
passive car's, its tyre weight is raised (x4 at a time) until it does not, so every point is at
matched tyre deflection.

It is a bound for the cost's trade (body and seat together, travel, tyre, force): a law weighing
body against seat otherwise could lie below it in one of the two; its points are Pareto-optimal
for the quadratic cost, not for a_w alone.

Examples
--------
>>> from chassiskit.vehicle import preset
>>> f = front(preset("sedan"), log_rhos=[2.6])  # doctest: +SKIP
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field

import numpy as np

from ...vehicle import FullCar
from ..road import RoadSpec
from . import tuning as _t
from .options import actuator_indices

#: The comfort weights of the front by default: ``log10 rho`` from 0.5 below the tuned laws' range to
#: 0.5 above it (:data:`chassiskit.ride.control.tuning.LOG_RHO_0`, ``LOG_RHO_SPAN``), 0.1 apart.
DEFAULT_LOG_RHOS = tuple(np.round(np.arange(_t.LOG_RHO_0 - 0.5, _t.LOG_RHO_0 + _t.LOG_RHO_SPAN + 0.5 + 1e-9, 0.1), 6))
#: Largest tyre-deflection ratio of a point of the front [-], the acceptance's.
TIRE_RATIO = 1.2
#: Columns of :meth:`Front.to_csv`.
COLUMNS = ("comfort_weight", "log10_rho", "tire_weight", "body_aw_ratio", "seat_aw_ratio", "travel_ratio", "tire_ratio",
           "force_rms_n")


@dataclass(frozen=True)
class Front:
    """The full-state front on one car and road (:func:`front`).

    Attributes
    ----------
    rows : list of dict
        One per design, by :data:`COLUMNS`: the comfort weight ``c`` it corresponds to
        (:func:`chassiskit.ride.control.tuning.comfort_rho`; outside [0, 1] beyond the laws'
        range), ``log10 rho``, the tyre weight used, the ratios to passive and the largest command rms [N].
    passive : dict
        The passive car's body and seat a_w [m/s^2], worst travel and tyre rms [m] on the road.
    road : dict
        The road (class, speed).
    actuators : str
    bandwidth_hz : float or None
        The actuators' lag designed with.
    tire_ratio : float
        The largest worst-corner tyre ratio of a point [-].
    rotation_weight : float
        The weight of pitch and roll in the cost [-].
    notes : list of str
        Points left out, and why.
    """

    rows: list
    passive: dict
    road: dict
    actuators: str
    bandwidth_hz: float | None
    tire_ratio: float = TIRE_RATIO
    rotation_weight: float = _t.ROTATION_WEIGHT
    notes: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"rows": [dict(r) for r in self.rows], "passive": dict(self.passive), "road": dict(self.road),
                "actuators": self.actuators, "bandwidth_hz": self.bandwidth_hz, "tire_ratio": self.tire_ratio,
                "rotation_weight": self.rotation_weight,
                "notes": list(self.notes)}

    def to_csv(self) -> str:
        out = io.StringIO()
        w = csv.writer(out, lineterminator="\n")
        w.writerow(COLUMNS)
        for r in self.rows:
            w.writerow([f"{r[c]:.6g}" for c in COLUMNS])
        return out.getvalue()

    def at_travel(self, travel_ratio: float) -> dict:
        """The front's body and seat a_w ratios at ``travel_ratio`` (linear between its points, the
        lowest a_w of the points up to that travel: the best the bound allows there)."""
        pts = sorted(self.rows, key=lambda r: r["travel_ratio"])
        tr = np.array([r["travel_ratio"] for r in pts])
        out = {}
        for k in ("body_aw_ratio", "seat_aw_ratio"):
            v = np.minimum.accumulate(np.array([r[k] for r in pts]))
            out[k] = float(np.interp(travel_ratio, tr, v))
        return out


def front(car: FullCar, actuators: str = "vertical", road: RoadSpec | None = None, log_rhos=None,
          tire_ratio: float = TIRE_RATIO, bandwidth_hz: float | None = "car",
          rotation_weight: float = _t.ROTATION_WEIGHT) -> Front:
    """The full-state, ideal-measurement, Wk-weighted LQR front of ``car`` (see the module).

    Parameters
    ----------
    car : FullCar
    actuators : {"all", "vertical"}
        The actuators (:data:`~.options.ACTUATOR_SETS`).
    road : RoadSpec, optional
        The road the points are evaluated on (default class C at 80 km/h); its duration and seed do
        not matter (a stationary solution).
    log_rhos : sequence of float, optional
        ``log10`` of the comfort weights (default :data:`DEFAULT_LOG_RHOS`).
    tire_ratio : float
        Largest worst-corner tyre deflection over the passive car's [-].
    bandwidth_hz : float, None or "car"
        The actuators' bandwidth [Hz] (``None``: ideal actuators; default the car's ``actuator_bandwidth_hz``).
    rotation_weight : float
        Weight of the body's pitch and roll in the cost (:data:`chassiskit.ride.control.tuning.ROTATION_WEIGHT`,
        the tuned laws'); 0: body heave and seat only, a lower front that buys them with pitch.
    """
    from ...errors import InputError, SynthesisError

    actuator_indices(actuators)
    road = road or _t.REFERENCE_ROAD
    bw = car.actuator_bandwidth_hz if bandwidth_hz == "car" else bandwidth_hz
    if not (isinstance(tire_ratio, (int, float)) and tire_ratio > 0):
        raise InputError(f"must be > 0, got {tire_ratio!r}", where="tire_ratio")
    lin = _t.linear_car(car)
    used = actuator_indices(actuators)
    ref = _t.passive_reference(car, road)
    rows, notes = [], []
    for lr in (DEFAULT_LOG_RHOS if log_rhos is None else log_rhos):
        c = (lr - _t.LOG_RHO_0) / _t.LOG_RHO_SPAN
        tau = _t.TIRE_WEIGHT
        for _ in range(8):
            ch, fw = _rho_channels(car, used, float(lr), tau, rotation_weight)
            p = _t.problem(lin, used, ch, fw, bw)
            try:
                K = _t.continuous_gain(p)
            except SynthesisError as e:
                notes.append(f"log10 rho {lr:g}: {e}")
                pt = None
                break
            pt = _t.evaluate(car, p, K, road)
            if pt.tyre <= tire_ratio:
                break
            tau *= 4.0
        if pt is None or pt.tyre > tire_ratio:
            if pt is not None:
                notes.append(f"log10 rho {lr:g}: tyre ratio {pt.tyre:.3f} above {tire_ratio:g} at tyre weight {tau:g}")
            continue
        rows.append({"comfort_weight": float(c), "log10_rho": float(lr), "tire_weight": float(tau), **pt.to_dict()})
    passive = {"body_z_aw": ref.body_aw, "seat_z_aw": ref.seat_aw, "susp_travel_max_rms_m": max(ref.travel),
               "tire_defl_max_rms_m": max(ref.tyre)}
    return Front(rows, passive, {"road_class": road.road_class, "speed_kmh": road.speed_kmh}, actuators, bw,
                 float(tire_ratio), float(rotation_weight), notes)


def _rho_channels(car: FullCar, used, log_rho: float, tire_weight: float, rotation_weight: float):
    """:func:`chassiskit.ride.control.tuning.car_channels` at ``rho = 10^log_rho``."""
    c = (log_rho - _t.LOG_RHO_0) / _t.LOG_RHO_SPAN
    return _t.car_channels(car, used, c, tire_weight, rotation_weight)
