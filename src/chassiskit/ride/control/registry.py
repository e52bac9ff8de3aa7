"""Control laws by name: each builder takes (model, car, dt, options) and returns a DiscreteLaw or None.

Common options: ``control_period_s`` (default: the simulation step) and ``latency_s``, the timing a
designed law is made for, ``actuators`` (:data:`~.options.ACTUATOR_SETS`: the actuators every law
drives and is designed for; default ``all``) (:class:`chassiskit.study.case.Case` puts its own fields there), and
``designs``, where the H-infinity designs come from (:mod:`.design_source`; taken out of the options
before they are checked, and ignored by the laws without such a design). The rest are the law's own
options, made into its options dataclass (:data:`chassiskit.ride.control.options.OPTIONS`) by
:func:`law_options`, which checks names, types and ranges before any work.
"""

from __future__ import annotations

from ...errors import InputError, closest_hint
from .options import DESIGNS, OPTIONS, LawOptions, actuator_indices, strategies  # noqa: F401  (DESIGNS: the values of ``design``)

#: Options every builder takes: the timing (:class:`chassiskit.study.case.Case` fills them in).
TIMING = ("control_period_s", "latency_s")
#: Options every builder takes besides the timing (:class:`chassiskit.study.case.Case` fills them in).
COMMON = TIMING + ("actuators", "sensors")
#: The sensor sets (:data:`chassiskit.ride.sensors.SENSOR_SETS`) each law can read, its own first; a law
#: not listed reads its own signals only (``sensors`` left out).
LAW_SENSORS = {"lqr": ("full",), "hinf": ("velocities", "ecu"), "lqg": ("ecu",), "skyhook": ("ecu",),
               "groundhook": ("ecu",), "hierarchical": ("ecu",)}
#: The laws whose own signals are no sensor set: a set given is the alternative to them.
OWN_SIGNALS = ("skyhook", "groundhook", "hierarchical")


def _sensors(name: str, options: dict) -> str | None:
    """Pop ``sensors`` from ``options``: ``None`` (the law's own) or a set law ``name`` reads
    (:data:`LAW_SENSORS`; for skyhook and groundhook, whose own signals are no set, the
    set is the alternative to them), else :class:`~chassiskit.errors.InputError` (``where="sensors"``)."""
    from ..sensors import check_sensor_set

    s = options.pop("sensors", None)
    if s is None:
        return None
    check_sensor_set(s)
    allowed = LAW_SENSORS.get(name, ())
    if s not in allowed:
        own = f"reads {' or '.join(allowed)}" if allowed else "reads its own signals"
        takers = [k for k, v in LAW_SENSORS.items() if s in v]
        raise InputError(f"controller '{name}' {own}; sensors {s} is read by {', '.join(takers)}", where="sensors")
    return s


def _actuators(options: dict) -> dict:
    """Pop ``actuators`` from ``options`` (checked): ``{}`` for all eight (the call, and a design's
    cache key, as without the option), else ``{"actuators": name}`` to pass to the law."""
    a = options.pop("actuators", None)
    a = "all" if a is None else a
    actuator_indices(a)
    return {} if a == "all" else {"actuators": a}


def _timing(dt: float, options: dict) -> tuple[float, float]:
    """Pop ``designs`` and the timing from ``options``: ``(control period [s], latency [s])``."""
    options.pop("designs", None)
    p = options.pop("control_period_s", None)
    latency = options.pop("latency_s", None)
    return (dt if p is None else float(p)), (0.0 if latency is None else float(latency))


def _mode(design: str, period_s: float, dt: float, latency_s: float) -> str:
    """``design`` resolved into ``sampled`` / ``continuous`` (``auto``: see :data:`DESIGNS`)."""
    if design == "auto":
        return "sampled" if (period_s > dt * (1 + 1e-9) or latency_s > 0) else "continuous"
    return design


def options_class(name: str) -> type[LawOptions]:
    """The options dataclass of controller ``name``."""
    if name not in OPTIONS:
        raise InputError(f"unknown controller '{name}'", where="controller")
    return OPTIONS[name]


def options_of(name: str) -> set:
    """The law-specific option names controller ``name`` takes (timing options aside)."""
    return set(options_class(name).names())


def law_options(name: str, options) -> LawOptions:
    """The options object of controller ``name`` from a mapping of its options (timing and
    ``designs`` left out); an unknown name is refused naming the option
    (``where="controller_options.NAME"``) with the controllers that take it or the closest name, a
    bad value naming the option. A :class:`~.options.LawOptions` of the right class is returned as it is."""
    cls = options_class(name)
    if isinstance(options, LawOptions):
        if not isinstance(options, cls):
            raise InputError(f"{type(options).__name__} are not the options of controller '{name}'",
                             where="controller_options")
        return options
    own = {k: v for k, v in dict(options).items() if k not in COMMON and k != "designs"}
    allowed = cls.names()
    bad = sorted(set(own) - set(allowed))
    if bad:
        k = bad[0]
        others = [n for n in OPTIONS if n != name and k in options_of(n)]
        if others:
            hint = f"; it applies to controller {' or '.join(others)} only"
        else:
            hint = closest_hint(k, allowed, otherwise=f"; allowed: {', '.join(allowed) or 'none'}")
        raise InputError(f"unknown option '{k}' for controller '{name}'{hint}", where=f"controller_options.{k}")
    return cls(**own)


def check_options(name: str, options) -> None:
    """Refuse an option controller ``name`` does not take, or a bad value (:func:`law_options`). A law
    registered elsewhere (not in :data:`BUILDERS`) checks its own options."""
    if name in BUILDERS:
        law_options(name, options)


def passive(model, car, dt, options):
    _timing(dt, options)
    _actuators(options)
    _sensors("passive", options)
    law_options("passive", options)
    return None


def _semiactive(name, dt, options):
    """Skyhook or groundhook (:mod:`.semiactive`), on the case's actuators and, given, its sensors."""
    from . import semiactive

    p, _ = _timing(dt, options)
    acts = _actuators(options)
    sensors = _sensors(name, options)
    kw = law_options(name, options).changed()
    if sensors is not None:
        kw["sensors"] = sensors
    return getattr(semiactive, name)(p, **kw, **acts)


def skyhook(model, car, dt, options):
    return _semiactive("skyhook", dt, options)


def groundhook(model, car, dt, options):
    return _semiactive("groundhook", dt, options)


def _auto_checked(make, model, mode: str, latency_s: float, auto: bool):
    """``make(mode)`` (``mode``: ``sampled`` or ``continuous``), and when ``design`` was ``auto`` the
    law is also checked on the car (:func:`chassiskit.ride.control.laws.spectral_radius`, with the latency): if it is not stable
    there, the other kind of design is made and used when it is (a continuous design's Tustin image
    replaced by a design for the period; a design for the period by the continuous one). A design for
    the period that cannot be made raises (:class:`~chassiskit.errors.SynthesisError`); with neither
    stable the law asked for is returned and its spectral radius says so.

    Measured on wu2014:

    * hierarchical, ``comfort_scale=0.8``, 1 ms: a vertical local design with a pole at -2610 rad/s,
      stable in continuous time and on every quarter car, whose Tustin image gives the full car
      radius 1.205 (a 250 Hz oscillation at the force limit); the design for 1 ms is stable;
    * hierarchical with local LQR, 12 ms / 12 ms: the local LQRs made for the period are not stable
      under the upper level's warp gain 3 (radius 1.013; 1.023 at 12 / 5 ms), the continuous gains
      are (0.987).
    """
    law = make(mode)
    if not auto or law is None:
        return law
    from .laws import spectral_radius

    rho = spectral_radius(law, model, latency_s)
    if rho < 1.0:
        return law
    other = "sampled" if mode == "continuous" else "continuous"
    alt = make(other)
    rho_alt = spectral_radius(alt, model, latency_s)
    if not rho_alt < 1.0:
        return law
    alt.info["design_note"] = (f"the {mode} design is unstable on the car (spectral radius "
                               f"{rho:.4g}); the {other} one is used (radius {rho_alt:.4g})")
    return alt


def _designed(name: str, dt: float, options: dict, car=None):
    """``(non-default options without design, period [s], latency [s], resolved design, whether it
    was auto, design provider)`` of a designed law, from its builder's ``options``."""
    designs = options.get("designs")
    p, latency = _timing(dt, options)
    acts = _actuators(options)
    sensors = _sensors(name, options)
    opts = law_options(name, options)
    kw = opts.changed()
    kw.pop("design", None)
    if name == "hierarchical":
        kw.update(vertical_strategies(kw.get("strategy", opts.strategy), acts))
    else:
        kw.update(acts)
    if name == "hinf":  # its cost is its options: the car's tuning sets them (:mod:`.tuning`)
        from .tuning import tuned_options

        kw = tuned_options(name, car, kw)
    # a law's own set is left out: the same design key
    if sensors is not None and (name in OWN_SIGNALS or sensors != LAW_SENSORS[name][0]):
        kw["sensors"] = sensors
    return kw, p, latency, _mode(opts.design, p, dt, latency), opts.design == "auto", designs


def lqr(model, car, dt, options):
    from . import lqr as _lqr

    kw, p, latency, mode, auto, _ = _designed("lqr", dt, options)
    return _auto_checked(lambda m: _lqr.law(car, p, design=m, latency_s=latency, **kw), model, mode, latency, auto)


def hinf(model, car, dt, options):
    from . import centralized

    kw, p, latency, mode, auto, designs = _designed("hinf", dt, options, car)
    return _auto_checked(lambda m: centralized.law(car, p, design=m, latency_s=latency, designs=designs, **kw),
                         model, mode, latency, auto)


def hierarchical(model, car, dt, options):
    from . import hierarchical as _h

    kw, p, latency, mode, auto, designs = _designed("hierarchical", dt, options)
    return _auto_checked(lambda m: _h.law(car, p, designs=designs, design=m, latency_s=latency, **kw),
                         model, mode, latency, auto)


def vertical_strategies(strategy, actuators: dict) -> dict:
    """The hierarchical law's ``strategy`` for the actuator set ``actuators`` (as :func:`_actuators`
    gives it): unchanged for all eight (``{}`` when not given); with ``vertical`` actuators one name
    applies to the four vertical corners and the lateral local laws are ``passive`` (no command).

    Raises
    ------
    InputError
        Eight strategies given whose lateral ones are not all ``passive`` (``where="strategy"``).
    """
    if not actuators:
        return {}
    given = strategies(strategy)
    if not isinstance(strategy, str) or "," in strategy:
        if any(s != "passive" for s in given[4:]):
            raise InputError(f"with vertical actuators the lateral local laws (the last four) must be passive, got "
                             f"{', '.join(given[4:])}", where="strategy")
    return {"strategy": given[:4] + ("passive",) * 4}


def lqg(model, car, dt, options):
    from . import lqg as _lqg

    p, latency = _timing(dt, options)
    acts = _actuators(options)
    _sensors("lqg", options)
    return _lqg.law(car, p, latency, **law_options("lqg", options).changed(), **acts)


BUILDERS = {"passive": passive, "skyhook": skyhook, "groundhook": groundhook, "lqr": lqr, "hinf": hinf,
            "hierarchical": hierarchical, "lqg": lqg}


def hinf_designs(name: str, car, options: dict | None = None) -> list:
    """The verified H-infinity designs behind controller ``name``: ``[(label, generalized plant, HinfDesign)]``
    (``options["designs"]``: the provider, :mod:`.design_source`)."""
    options = dict(options or {})
    designs = options.get("designs")
    _timing(0.0, options)
    acts = _actuators(options)
    if name not in ("hinf", "hierarchical"):
        raise InputError(f"controller '{name}' has no H-infinity design; choose hinf or hierarchical", where="controller")
    sensors = _sensors(name, options)
    opts = law_options(name, options)
    if name == "hinf":
        from . import centralized

        from .tuning import tuned_options

        kw = opts.changed()
        kw.pop("design", None)
        kw.pop("anti_windup", None)  # the law's, not the design's
        kw.update(acts)
        kw = tuned_options("hinf", car, kw)
        if sensors == "ecu":
            kw["sensors"] = sensors
        return [("full_car", centralized.centralized_plant(car, **kw), centralized.design(car, designs=designs, **kw))]
    from . import hierarchical as _h

    w, ld, cs = opts.body_acc_weight, opts.local_design, opts.comfort_scale
    strat = vertical_strategies(opts.strategy, acts).get("strategy", opts.strategy)
    on = {} if sensors is None else {"sensors": sensors}
    ecu = _h.ecu_bandwidth(car, dict(on, local_design=ld), _h.strategies(strat))
    label = lambda qc: f"quarter_car_{'vertical' if qc.direction == 'z' else 'lateral'}" + (f"_{qc.corner}" if qc.corner else "")
    return [(label(qc), _h.quarter_car_plant(qc, w, ld, cs, ecu), d)
            for qc, d in _h.designs(car, strat, designs=designs, body_acc_weight=w, local_design=ld,
                                    comfort_scale=cs, **on)]
