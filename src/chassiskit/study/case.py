"""One ride case: vehicle + road + controller -> simulation result and metrics."""

from __future__ import annotations

import difflib
import math
import time
from dataclasses import dataclass, field

from ..errors import InputError
from ..ride import road as _road
from ..ride.control.registry import BUILDERS
from ..ride.simulate import DEFAULT_FORCE_LIMIT_N, SimulationResult, simulate
from ..vehicle import FullCar

#: Control laws by name; each entry builds a DiscreteLaw (or None) from (model, car, dt, options).
CONTROLLERS: dict[str, object] = dict(BUILDERS)


def controller_names() -> list[str]:
    return list(CONTROLLERS)


def build_law(name: str, model, car: FullCar, dt: float, options: dict | None = None):
    """The control law called ``name`` for this car and step (``None`` for passive)."""
    if name not in CONTROLLERS:
        close = difflib.get_close_matches(name, CONTROLLERS, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else f"; available: {', '.join(CONTROLLERS)}"
        raise InputError(f"unknown controller '{name}'{hint}", where="--controller")
    return CONTROLLERS[name](model, car, dt, dict(options or {}))


@dataclass
class Case:
    """Everything that defines one ride simulation.

    ``control_period_s`` (default: the road's time step) is the law's update period [s];
    ``ecu_slowdown`` instead sets it from the law's own measured cycle time times this factor
    (a slower target processor), rounded up to whole steps: paper A's mechanism, where a
    slower scheme acts on a coarser grid. ``time_cycle=False`` skips timing the law's cycle
    (``control_cycle_ns`` and ``plant_step_ns`` are then ``None``; timing compiles the law as
    code, 0.2-4 s per new law); ``ecu_slowdown`` times it regardless, as it needs the cycle time.
    """

    car: FullCar
    controller: str = "passive"
    road: _road.RoadSpec | None = None
    wheel_input: _road.WheelInput | None = None
    controller_options: dict = field(default_factory=dict)
    force_limit: float = DEFAULT_FORCE_LIMIT_N
    latency_s: float = 0.0
    control_period_s: float | None = None
    ecu_slowdown: float | None = None
    kernel: str = "numba"
    time_cycle: bool = True

    def __post_init__(self):
        if self.control_period_s is not None and self.ecu_slowdown is not None:
            raise InputError("give one of them: the slowdown sets the control period",
                             where="--ecu-slowdown with --control-period-s")

    def wheel_inputs(self) -> _road.WheelInput:
        if self.wheel_input is not None:
            return self.wheel_input
        if self.road is None:
            raise InputError("give a road file or a road class", where="road")
        return _road.generate(self.road, self.car.wheelbase)


def _law_for(case: Case, model, dt: float):
    """Build the case's law; returns (law, cycle_ns, build seconds)."""
    from ..ride.control.laws import control_cycle_ns

    opts = dict(case.controller_options)
    if case.control_period_s is not None:
        if not (math.isfinite(case.control_period_s) and case.control_period_s > 0):
            raise InputError(f"must be > 0 [s], got {case.control_period_s}", where="--control-period-s")
        opts["control_period_s"] = case.control_period_s
    opts["latency_s"] = case.latency_s  # a law designed for its timing (registry.DESIGNS) uses it
    t0 = time.perf_counter()
    law = build_law(case.controller, model, case.car, dt, opts)
    build_s = time.perf_counter() - t0
    if law is None:
        return None, None, build_s
    cycle = control_cycle_ns(law, model, case.force_limit) if (case.time_cycle or case.ecu_slowdown is not None) else None
    if case.ecu_slowdown is not None:
        if not (math.isfinite(case.ecu_slowdown) and case.ecu_slowdown > 0):
            raise InputError(f"must be > 0, got {case.ecu_slowdown}", where="--ecu-slowdown")
        steps = max(1, math.ceil(cycle * 1e-9 * case.ecu_slowdown / dt - 1e-9))
        opts["control_period_s"] = steps * dt
        law = build_law(case.controller, model, case.car, dt, opts)
    return law, cycle, build_s


def run_case(case: Case) -> tuple[SimulationResult, dict]:
    """Simulate ``case``; returns the result and its metrics (the ``ride simulate --json`` body).

    The body adds ``control_cycle_ns`` (median time of one cycle of the law itself, generated
    as code and compiled on its own, measurements in, commands out; ``None`` for the passive car),
    ``control_period_s`` and ``synthesis_s``; with a law also ``plant_step_ns`` (forming its
    measurements from the plant state, timed apart), ``multiply_adds`` (the law's nonzeros per
    cycle) and ``closed_loop_spectral_radius``; ``warnings`` (a list of text) when the step is
    doubtful for the model or the road (:func:`chassiskit.ride.step_check.check_step`, which
    refuses, with a SimulationError, a step that cannot represent the model at all).
    """
    from ..ride import fullcar

    from ..ride.step_check import check_step

    w = case.wheel_inputs()
    model = fullcar.state_space(case.car)
    road_hz = case.road.speed_ms * case.road.band[1] if case.road is not None else None
    warnings = check_step(model.A, w.dt, road_hz)  # before any design: a step that cannot represent the car is refused
    law, cycle, build_s = _law_for(case, model, w.dt)
    res = simulate(model, w, law, force_limit=case.force_limit, latency_s=case.latency_s, kernel=case.kernel)
    res.controller = case.controller
    m = res.metrics()
    body = {"controller": case.controller, "dt_s": w.dt, "duration_s": float(w.t[-1] - w.t[0]), **m,
            "control_cycle_ns": cycle,
            "control_period_s": None if law is None else law.period_s,
            "synthesis_s": None if law is None else law.info.get("synthesis_s", build_s)}
    if law is not None:
        from ..ride.control.laws import multiply_adds, plant_step_ns, spectral_radius

        body["plant_step_ns"] = plant_step_ns(law, model) if case.time_cycle else None
        body["multiply_adds"] = multiply_adds(law)
        body["closed_loop_spectral_radius"] = spectral_radius(law, model, case.latency_s)
        if "gamma" in law.info:
            body["gamma"] = law.info["gamma"]
    if warnings:
        body["warnings"] = warnings
    res.info["law"] = law
    return res, body
