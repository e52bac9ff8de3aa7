"""One ride case: the typed model of a run (vehicle, road, controller and its options, timing,
limits) with its defaults and checks in one place, and the run itself -> result and metrics.

Everything that runs a case builds a :class:`Case`: ``ride simulate`` and ``ride compare`` (the CLI
only maps its flags to the fields), :func:`chassiskit.reproduce.wu2014.table2.compare`, the sweep's resolved
cases (:meth:`chassiskit.study.sweep.CaseSpec.to_case`) and paper A's reproduction. The road part
is a :class:`chassiskit.ride.road.RoadSpec` (class, speed, duration, time step ``dt_s``, seed), or
the wheel inputs of a file. Errors name the fields (``where="control_period_s"``); the CLI shows
its flags instead (:data:`chassiskit.cli.common.FIELD_FLAGS`).
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass, field, fields

from .. import defaults
from ..errors import InputError, closest_hint
from ..ride import road as _road
from ..ride.control.options import LawOptions, actuator_indices
from ..ride.control.registry import BUILDERS, check_options, law_options
from ..ride.metrics import DEFAULT_FORCE_LIMIT_N
from ..ride.simulation import SimulationResult, simulate
from ..vehicle import FullCar

#: Control laws by name; each entry builds a DiscreteLaw (or None) from (model, car, dt, options).
CONTROLLERS: dict[str, object] = dict(BUILDERS)


def controller_names() -> list[str]:
    return list(CONTROLLERS)


def check_controller(name: str) -> None:
    """Refuse an unknown controller name, with the closest one (``where="controller"``)."""
    if name not in CONTROLLERS:
        hint = closest_hint(str(name), list(CONTROLLERS), otherwise=f"; available: {', '.join(CONTROLLERS)}")
        raise InputError(f"unknown controller '{name}'{hint}", where="controller")


def build_law(name: str, model, car: FullCar, dt: float, options: dict | None = None):
    """The control law called ``name`` for this car and step (``None`` for passive)."""
    check_controller(name)
    return CONTROLLERS[name](model, car, dt, dict(options or {}))


def _number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


@dataclass(frozen=True)
class Case:
    """Everything that defines one ride simulation; checked when made.

    Parameters
    ----------
    car : FullCar
        The vehicle.
    controller : str
        Control law by name (:func:`controller_names`).
    road : RoadSpec, optional
        The generated road: ISO 8608 classes, speed [km/h], duration [s], time step ``dt_s`` [s], seed.
    wheel_input : WheelInput, optional
        The wheel inputs to use instead of generating ``road`` (a road file, or ``road`` generated
        once for several cases); ``road``, when given too, describes them (the step check's road band).
    controller_options : dict or LawOptions
        The law's own options (its options dataclass, :data:`chassiskit.ride.control.options.OPTIONS`,
        or a dict of its fields); names, types and ranges are checked against the controller.
    force_limit : float
        Actuator force limit [N], ``inf`` for none.
    latency_s : float
        Control latency [s]; a designed law (``design``) is made for it.
    control_period_s : float, optional
        The law's update period [s] (default: the time step), a whole multiple of the time step.
    ecu_cycle_s : float, optional
        Instead of ``control_period_s``: the ECU's compute time per control cycle [s]; the control
        period is that time rounded up to whole time steps (paper A's mechanism, where a slower
        scheme acts on a coarser grid), so the result does not depend on the host.
    kernel : {"numba", "numpy"}
        The stepping kernel.
    time_cycle : bool
        Whether to time the law's cycle on this host (``control_cycle_ns`` and ``plant_step_ns``;
        default ``False``: they are ``None``, and nothing is compiled or timed). Timing compiles the
        law as code (0.2-4 s per new law); no result depends on it.
    cycle_source : {"auto", "C step", "generated law"}
        What ``time_cycle`` times (:func:`chassiskit.ride.timing.cycle_ns`): ``"auto"`` the law
        exported to C and compiled where a C compiler exists, else the law generated as numba code;
        ``"generated law"`` the latter always (laws compared on one footing).
    actuators : {"all", "vertical"}
        The actuators the law drives and is designed for
        (:data:`chassiskit.ride.control.options.ACTUATOR_SETS`): ``all`` the eight of the full car
        (default), ``vertical`` fz_1..fz_4 (the lateral commands are zero).
    sensors : {"full", "velocities", "ecu"}, optional
        The sensor set the law reads (:data:`chassiskit.ride.sensors.SENSOR_SETS`); ``None``
        (default): the law's own. A law refuses a set it cannot read
        (:data:`chassiskit.ride.control.registry.LAW_SENSORS`).
    sensor_noise : bool
        Add white sensor noise at the control rate to the law's measurements
        (:mod:`chassiskit.ride.sensors`: 0.05 m/s^2 rms on accelerometers, 0.2 mm on travel),
        drawn from the road's seed (0 with a road file); only for accelerometers and travel
        sensors (``sensors="ecu"``).
    designs : object, optional
        Where the law's H-infinity designs come from (:mod:`chassiskit.ride.control.design_source`:
        ``None``, the in-process designs, or a :class:`chassiskit.study.design_cache.DesignCache`);
        not part of what the case is (it changes how fast a design is had, not the design).

    Raises
    ------
    InputError
        A field out of range, an unknown controller or option; ``where`` names the field
        (``"control_period_s"``, ``"controller_options.strategy"``).
    """

    car: FullCar
    controller: str = "passive"
    road: _road.RoadSpec | None = None
    wheel_input: _road.WheelInput | None = None
    controller_options: dict = field(default_factory=dict)
    force_limit: float = DEFAULT_FORCE_LIMIT_N
    latency_s: float = defaults.LATENCY_S
    control_period_s: float | None = None
    ecu_cycle_s: float | None = None
    kernel: str = "numba"
    time_cycle: bool = False
    cycle_source: str = "auto"
    actuators: str = "all"
    sensors: str | None = None
    sensor_noise: bool = False
    designs: object = field(default=None, compare=False, repr=False)

    def __post_init__(self):
        if not isinstance(self.car, FullCar):
            raise InputError(f"must be a FullCar, got {type(self.car).__name__}", where="car")
        check_controller(self.controller)
        if self.road is not None and not isinstance(self.road, _road.RoadSpec):
            raise InputError(f"must be a RoadSpec, got {type(self.road).__name__}", where="road")
        opts = self.controller_options
        if isinstance(opts, LawOptions):  # of this controller (refused otherwise), as the changed fields
            opts = law_options(self.controller, opts).changed()
        else:
            opts = dict(opts or {})  # the case's own copy
        object.__setattr__(self, "controller_options", opts)
        check_options(self.controller, self.controller_options)
        if not _number(self.force_limit) or math.isnan(self.force_limit) or self.force_limit < 0:
            raise InputError(f"must be >= 0 [N], got {self.force_limit}", where="force_limit")
        if not (_number(self.latency_s) and math.isfinite(self.latency_s) and self.latency_s >= 0):
            raise InputError(f"must be >= 0 [s], got {self.latency_s}", where="latency_s")
        if self.control_period_s is not None and self.ecu_cycle_s is not None:
            raise InputError("give one of them: the ECU's cycle time sets the control period",
                             where="ecu_cycle_s with control_period_s")
        if self.control_period_s is not None and not (_number(self.control_period_s) and math.isfinite(self.control_period_s)
                                                      and self.control_period_s > 0):
            raise InputError(f"must be > 0 [s], got {self.control_period_s}", where="control_period_s")
        if self.ecu_cycle_s is not None and not (_number(self.ecu_cycle_s) and math.isfinite(self.ecu_cycle_s)
                                                 and self.ecu_cycle_s > 0):
            raise InputError(f"must be > 0 [s], got {self.ecu_cycle_s}", where="ecu_cycle_s")
        if self.cycle_source != "auto":
            from ..ride.timing import CYCLE_SOURCES

            if self.cycle_source not in CYCLE_SOURCES:
                raise InputError(f"must be one of {', '.join(map(repr, CYCLE_SOURCES))}, got {self.cycle_source!r}",
                                 where="cycle_source")
        actuator_indices(self.actuators)
        if self.sensors is not None:
            from ..ride.sensors import check_sensor_set

            check_sensor_set(self.sensors)
        if not isinstance(self.sensor_noise, bool):
            raise InputError(f"must be true or false, got {self.sensor_noise!r}", where="sensor_noise")
        if not isinstance(self.time_cycle, bool):
            raise InputError(f"must be true or false, got {self.time_cycle!r}", where="time_cycle")

    @classmethod
    def defaults(cls) -> dict:
        """Every field's default (``car`` aside): the one place they are written."""
        return {f.name: f.default for f in fields(cls) if f.name not in ("car", "controller_options", "designs")}

    def wheel_inputs(self) -> _road.WheelInput:
        if self.wheel_input is not None:
            return self.wheel_input
        if self.road is None:
            raise InputError("give a road file or a road class", where="road")
        return _road.generate(self.road, self.car.wheelbase)

    def law_options(self, control_period_s: float | None = None) -> dict:
        """The options the law's builder takes: the controller's options and the case's timing."""
        opts = dict(self.controller_options)
        period = self.control_period_s if control_period_s is None else control_period_s
        if period is not None:
            opts["control_period_s"] = period
        opts["latency_s"] = self.latency_s  # a law designed for its timing (registry.DESIGNS) uses it
        if self.actuators != "all":  # left out at its default: the options, and the design keys, as before
            opts["actuators"] = self.actuators
        if self.sensors is not None:
            opts["sensors"] = self.sensors
        if self.designs is not None:
            opts["designs"] = self.designs
        return opts

    def control_period(self, dt: float) -> float | None:
        """The law's period at step ``dt`` [s]: ``control_period_s``, or ``ecu_cycle_s`` rounded up to
        whole steps, or ``None`` (the step itself)."""
        if self.ecu_cycle_s is None:
            return self.control_period_s
        return max(1, math.ceil(self.ecu_cycle_s / dt - 1e-9)) * dt  # 1e-9: a cycle of exactly k steps is k steps

    def law(self, model, dt: float):
        """The case's law at step ``dt`` [s]; returns (law, build seconds)."""
        t0 = time.perf_counter()
        law = build_law(self.controller, model, self.car, dt, self.law_options(self.control_period(dt)))
        return law, time.perf_counter() - t0


#: Fewest samples a record should have for its standard deviations and RMS to mean something.
MIN_SAMPLES = 100


def _record_warnings(n_samples: int, duration_s: float, period_s: float | None, latency_s: float) -> list[str]:
    """What makes a run's metrics doubtful though it ran: too few samples, a law that acts at most
    once (its period longer than the run) or never (its latency longer than the run)."""
    out = []
    if n_samples < MIN_SAMPLES:
        out.append(f"the record has {n_samples} samples, too few for meaningful standard deviations "
                   f"(at least {MIN_SAMPLES})")
    if period_s is not None and period_s > duration_s:
        out.append(f"the control period {period_s:g} s is longer than the run ({duration_s:g} s): the law acts once")
    if latency_s > duration_s:
        out.append(f"the latency {latency_s:g} s is longer than the run ({duration_s:g} s): no command is ever applied")
    return out


def memory_bytes(case: Case, model, time_series: bool = False) -> float:
    """Estimated peak memory of running ``case`` on ``model`` (its state space) [bytes]
    (:func:`chassiskit.ride.footprint.run_bytes`)."""
    import numpy as np

    from ..ride import iso2631
    from ..ride.footprint import run_bytes

    if case.wheel_input is not None:
        n, dt, road = case.wheel_input.t.size, case.wheel_input.dt, 0.0
    else:
        n, dt = case.road.duration_s / case.road.dt_s + 1, case.road.dt_s
        road = _road.generation_bytes(case.road, case.car.wheelbase)
    if case.controller == "passive":  # the channels the kernel writes: those of the state or the road
        road_cols = model.D[:, model.n_actuators:]
        n_out, n_act = int(np.count_nonzero(np.any(model.C != 0, axis=1) | np.any(road_cols != 0, axis=1))), 0
    else:
        n_out, n_act = model.C.shape[0], model.n_actuators
    pad = max(iso2631.padding_s(w) for w in ("Wk", "Wd"))
    return run_bytes(n, n_out, n_act, 1.0 / dt, pad, road_bytes=road, road_in_memory=case.wheel_input is not None,
                     time_series=time_series, nonlinear=case.car.is_nonlinear)


def check_memory(case: Case, model, time_series: bool = False) -> None:
    """Refuse ``case`` when its :func:`memory_bytes` exceeds what this process may still take."""
    from ..memory import check_fits

    if case.wheel_input is not None:
        w = case.wheel_input
        what, where = f"a {float(w.t[-1] - w.t[0]):g} s road file at {w.dt:g} s steps", "road"
        advice = "use a shorter record or a longer time step"
    else:
        what = f"a {case.road.duration_s:g} s run at {case.road.dt_s:g} s steps"
        where, advice = "duration_s", "shorten the run (--duration-s) or lengthen the step (--dt-s)"
    if time_series:
        advice += ", or leave out --out"
    check_fits(memory_bytes(case, model, time_series), what, where, advice)


def sensor_noise(case: Case, law, wheel_input: _road.WheelInput):
    """The sensor noise of ``case`` for ``law`` on ``wheel_input``: one row per control instant
    (:func:`chassiskit.ride.sensors.measurement_noise`, seeded from the road's seed, 0 with a road file)."""
    from ..ride.engine.prepare import control_steps
    from ..ride.sensors import measurement_noise

    if law is None:
        raise InputError("the passive car reads no sensor", where="sensor_noise")
    every = control_steps(law, wheel_input.dt)
    n_ctrl = (wheel_input.t.size + every - 1) // every
    return measurement_noise(law.measurements, n_ctrl, case.road.seed if case.road is not None else 0,
                             noise_free=damper_only_signals(law))


def damper_only_signals(law) -> tuple[str, ...]:
    """The measurements of ``law`` read only by the engine's semi-active clipping (named in
    ``vrel``, with no weight in the law's matrices): a damper's own extension velocity."""
    import numpy as np

    used = np.zeros(len(law.measurements), dtype=bool)
    for M in (law.Bc, law.Dc):
        if M.size:
            used |= np.any(M != 0.0, axis=0)
    return tuple(m for j, m in enumerate(law.measurements) if m in law.vrel and not used[j])


def run_case(case: Case, time_series: bool = False) -> tuple[SimulationResult, dict]:
    """Simulate ``case``; returns the result and its metrics (the ``ride simulate --json`` body).

    The body adds ``control_cycle_ns`` (with ``case.time_cycle``: the median time of one cycle of
    the law itself, measurements in, commands out, as an ECU runs it: :func:`chassiskit.ride.timing.cycle_ns`;
    else, and for the passive car, ``None``), ``control_cycle_source`` (what was timed: ``"C step"``
    where a C compiler exists, else ``"generated law"``; or ``None``), ``control_period_s`` and ``synthesis_s``; with a law also ``plant_step_ns`` (with
    ``time_cycle``: forming its measurements from the plant state, timed apart; else ``None``), ``multiply_adds`` (the law's nonzeros per
    cycle) and ``closed_loop_spectral_radius``; ``warnings`` (a list of text) when the step is
    doubtful for the model or the road (:func:`chassiskit.ride.step_check.check_step`, which
    refuses, with a SimulationError, a step that cannot represent the model at all).

    A run whose memory estimate (:func:`memory_bytes`; with ``time_series``, what writing every channel
    takes too) exceeds what the process may take is refused (:func:`chassiskit.memory.check_fits`)
    before any work.
    """
    from ..ride import fullcar

    from ..ride.step_check import check_step

    model = fullcar.state_space(case.car)
    check_memory(case, model, time_series)  # before the road is made: a run that cannot fit is refused at once
    w = case.wheel_inputs()
    road_hz = case.road.speed_ms * case.road.band[1] if case.road is not None else None
    warnings = check_step(model.A, w.dt, road_hz)  # before any design: a step that cannot represent the car is refused
    if model.nonlinear is not None:  # and a stop or damper curve too stiff to hold over the step
        from ..ride.nonlinear import check_step as check_elements

        check_elements(model.nonlinear, w.dt)
    from ..ride.engine.prepare import latency_steps

    latency_steps(case.latency_s, w.dt)  # before any design too: a latency of no whole number of steps is refused
    law, build_s = case.law(model, w.dt)
    noise = None
    if case.sensor_noise:
        noise = sensor_noise(case, law, w)
    res = simulate(model, w, law, force_limit=case.force_limit, latency_s=case.latency_s, kernel=case.kernel,
                   measurement_noise=noise)
    res.controller = case.controller
    dt_s, duration_s, n_samples = w.dt, float(w.t[-1] - w.t[0]), int(w.t.size)
    del w  # a generated road is not needed for the metrics: its memory is free for theirs (a lower peak)
    m = res.metrics().to_dict()
    body = {"controller": case.controller, "dt_s": dt_s, "duration_s": duration_s, **m,
            "control_cycle_ns": None, "control_cycle_source": None,
            "control_period_s": None if law is None else law.period_s,
            "synthesis_s": None if law is None else law.info.get("synthesis_s", build_s)}
    if law is not None:
        from ..ride.control.laws import spectral_radius
        from ..ride.law import multiply_adds

        body["plant_step_ns"] = None
        if case.time_cycle:  # nothing is compiled or timed unless asked
            from ..ride.timing import cycle_ns, plant_step_ns

            body["control_cycle_ns"], body["control_cycle_source"] = cycle_ns(law, model, case.force_limit, case.cycle_source)
            body["plant_step_ns"] = plant_step_ns(law, model)
        body["multiply_adds"] = multiply_adds(law)
        body["closed_loop_spectral_radius"] = spectral_radius(law, model, case.latency_s)
        if "gamma" in law.info:
            body["gamma"] = law.info["gamma"]
    warnings = warnings + _record_warnings(n_samples, duration_s, None if law is None else law.period_s, case.latency_s)
    if warnings:
        body["warnings"] = warnings
    res.info["law"] = law
    return res, body
