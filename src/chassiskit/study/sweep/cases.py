"""A resolved case of a sweep, what a worker receives and runs (:class:`CaseSpec`), and the spec keys
it is built from (:data:`CASE_KEYS`, :data:`ROAD_KEYS`).

Apart from the spec's parsing (:mod:`.spec`, pydantic), which the workers do not need: a worker imports
this module to unpickle its cases, and so loads neither pydantic nor the spec models before its first case.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...ride import road as _road
from ..case import Case

#: Spec key -> (field of :class:`~chassiskit.study.case.Case`, its form in the case id). A key added
#: later enters the id only when it is not its default (:func:`.spec.identity`): existing ids stay.
CASE_KEYS = {
    "controller": ("controller", lambda v: v),
    "force_limit_n": ("force_limit", float),
    "latency_s": ("latency_s", float),
    "control_period_s": ("control_period_s", lambda v: v),
    "ecu_cycle_s": ("ecu_cycle_s", lambda v: v),
    "actuators": ("actuators", lambda v: v),
    "sensors": ("sensors", lambda v: v),
    "sensor_noise": ("sensor_noise", bool),
}
#: Spec keys of the road: fields of :class:`~chassiskit.ride.road.RoadSpec`, same names.
ROAD_KEYS = ("road_class", "lateral_class", "speed_kmh", "duration_s", "dt_s", "seed")


@dataclass(frozen=True)
class CaseSpec:
    """One resolved case of a sweep: its id, its parameters as the spec names them, and what it runs.

    Attributes
    ----------
    case_id : str
        16 hex digits of a SHA-256 over everything that determines the result (:func:`.spec.identity`):
        the vehicle's resolved parameters (after overrides), controller and options, road, limits,
        timing. The same case has the same id in any spec.
    group : str
        The same hash without the road seed: cases of one group can share a batch.
    params : dict
        Spec name -> value, one entry per result column.
    vehicle, controller_options, road : dict
        The resolved vehicle parameters, the law's options, the road's keys (:data:`ROAD_KEYS`);
        the vehicle is checked when the case runs (an invalid one is an error row).
    """

    case_id: str
    group: str
    params: dict
    vehicle: dict
    controller_options: dict
    road: dict
    kernel: str = "numba"

    def to_case(self, wheel_input: _road.WheelInput | None = None) -> Case:
        """The :class:`~chassiskit.study.case.Case` this runs (``InputError`` for an invalid vehicle)."""
        from ...vehicle import from_mapping

        car = from_mapping(self.vehicle, where="vehicle (with vehicle_overrides)")
        road = None if wheel_input is not None else _road.RoadSpec(**self.road)
        return Case(car, road=road, wheel_input=wheel_input, controller_options=dict(self.controller_options),
                    kernel=self.kernel, **{fld: self.params[key] for key, (fld, _) in CASE_KEYS.items()})
