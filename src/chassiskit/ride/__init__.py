"""The ride side: the 14-DOF full car, ISO 8608 roads, control laws, simulation, ride metrics.

What a script uses, loaded on first use (PEP 562), so ``import chassiskit.ride`` costs nothing:

* the vehicle: :class:`FullCar` (:mod:`chassiskit.vehicle`), :func:`preset`, :func:`preset_names`,
  :func:`load_toml`;
* the model: :mod:`fullcar` (:func:`state_space` -> :class:`StateSpaceModel`, with
  ``to_control()`` for a :class:`control.StateSpace`);
* the road: :mod:`road` (:class:`RoadSpec`, ``road.generate(spec, wheelbase)`` -> :class:`WheelInput`);
  measured profiles: :func:`read_profile` -> :class:`RoadProfile`, ``profile_wheel_input(profile,
  wheelbase, speed_kmh, dt_s)`` -> :class:`WheelInput` (:mod:`chassiskit.ride.profile`);
* the law type: :class:`DiscreteLaw` (:mod:`law`: its blocks, :class:`TravelGuard`,
  :class:`RoadFeedforward`);
* control laws: :data:`CONTROLLERS` (name -> builder ``(model, car, dt, options) -> DiscreteLaw``,
  ``None`` for the passive car), the law modules under :mod:`control`;
* simulation: :func:`simulate` and :func:`simulate_batch` -> :class:`SimulationResult`
  (``to_pandas()``, ``plot()``, ``metrics()``), :func:`plot_time_histories`; the engine that
  steps them is :mod:`engine`;
* metrics: :mod:`metrics` (:func:`ride_metrics`, :class:`Limits`), :func:`stationary_std`.

The modules depend on each other in one direction: the model (``fullcar``, ``quartercar``,
``road``, ``discretize``) < the law type (``law``) < the engine (``engine``) < ``simulate`` <
``control``; code generation (``codegen``) and cycle timing (``timing``, on request only) sit
beside ``simulate``. A worked example is ``docs/ride.md``, whose code runs as a test.
"""

from __future__ import annotations

import importlib

#: Public name -> (module, attribute; None for the module itself).
_EXPORTS = {
    "FullCar": ("chassiskit.vehicle", "FullCar"),
    "preset": ("chassiskit.vehicle", "preset"),
    "preset_names": ("chassiskit.vehicle", "preset_names"),
    "load_toml": ("chassiskit.vehicle", "load_toml"),
    "fullcar": ("chassiskit.ride.fullcar", None),
    "state_space": ("chassiskit.ride.fullcar", "state_space"),
    "StateSpaceModel": ("chassiskit.ride.fullcar", "StateSpaceModel"),
    "road": ("chassiskit.ride.road", None),
    "RoadSpec": ("chassiskit.ride.road", "RoadSpec"),
    "WheelInput": ("chassiskit.ride.road", "WheelInput"),
    "RoadProfile": ("chassiskit.ride.profile", "RoadProfile"),
    "read_profile": ("chassiskit.ride.profile", "read_profile"),
    "profile_wheel_input": ("chassiskit.ride.profile", "profile_wheel_input"),
    "control": ("chassiskit.ride.control", None),
    "CONTROLLERS": ("chassiskit.ride.control.registry", "BUILDERS"),
    "law": ("chassiskit.ride.law", None),
    "DiscreteLaw": ("chassiskit.ride.law", "DiscreteLaw"),
    "TravelGuard": ("chassiskit.ride.law", "TravelGuard"),
    "RoadFeedforward": ("chassiskit.ride.law", "RoadFeedforward"),
    "engine": ("chassiskit.ride.engine", None),
    "simulation": ("chassiskit.ride.simulation", None),
    "simulate": ("chassiskit.ride.simulation", "simulate"),
    "SimulationResult": ("chassiskit.ride.simulation", "SimulationResult"),
    "simulate_batch": ("chassiskit.ride.batch", "simulate_batch"),
    "plot_time_histories": ("chassiskit.ride.plot", "plot_time_histories"),
    "metrics": ("chassiskit.ride.metrics", None),
    "ride_metrics": ("chassiskit.ride.metrics", "ride_metrics"),
    "Limits": ("chassiskit.ride.metrics", "Limits"),
    "stationary_std": ("chassiskit.ride.stationary", "stationary_std"),
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    try:
        module, attr = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    value = importlib.import_module(module)
    if attr is not None:
        value = getattr(value, attr)
    globals()[name] = value  # resolved once
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
