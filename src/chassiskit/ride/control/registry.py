"""Control laws by name: each builder takes (model, car, dt, options) and returns a DiscreteLaw or None.

Common options: ``control_period_s`` (default: the simulation step). Law-specific options are
passed through (see each module's ``DEFAULTS``).
"""

from __future__ import annotations

from ...errors import InputError


def _period(dt: float, options: dict) -> float:
    p = options.pop("control_period_s", None)
    options.pop("latency_s", None)  # laws that are not designed do not depend on it
    return dt if p is None else float(p)


#: ``design`` option of the designed laws (H-infinity, LQR): ``auto`` (default) designs for the control
#: period and latency whenever they are not the simulation step and 0, else in continuous time
#: (Tustin-discretised) unless that law is unstable on the car (:func:`_auto_checked`); ``sampled``
#: always designs for them; ``continuous`` never does.
DESIGNS = ("auto", "sampled", "continuous")


def _designed_timing(dt: float, options: dict) -> float:
    """Pop the period, resolve ``design`` into ``sampled`` / ``continuous`` and keep ``latency_s``."""
    p = options.pop("control_period_s", None)
    p = dt if p is None else float(p)
    latency = float(options.get("latency_s", 0.0))
    mode = options.get("design", "auto")
    if mode not in DESIGNS:
        raise InputError(f"must be one of {', '.join(DESIGNS)}, got {mode!r}", where="design")
    if mode == "auto":
        mode = "sampled" if (p > dt * (1 + 1e-9) or latency > 0) else "continuous"
    options["design"] = mode
    return p


def _check(options: dict, allowed: set, name: str) -> None:
    bad = set(options) - allowed
    if bad:
        import difflib

        k = sorted(bad)[0]
        close = difflib.get_close_matches(k, sorted(allowed), n=1)
        hint = f"; did you mean '{close[0]}'?" if close else f"; allowed: {', '.join(sorted(allowed)) or 'none'}"
        raise InputError(f"unknown option '{k}' for controller '{name}'{hint}", where="controller_options")


def passive(model, car, dt, options):
    _period(dt, options)
    _check(options, set(), "passive")
    return None


def skyhook(model, car, dt, options):
    from . import semiactive

    p = _period(dt, options)
    _check(options, {"c_sky", "c_sky_y"}, "skyhook")
    return semiactive.skyhook(p, **options)


def groundhook(model, car, dt, options):
    from . import semiactive

    p = _period(dt, options)
    _check(options, {"c_ground", "c_ground_y"}, "groundhook")
    return semiactive.groundhook(p, **options)


def _auto_checked(make, model, options: dict, auto: bool):
    """``make(options)``; when ``design`` was ``auto`` and resolved to ``continuous``, the law is
    also checked on the car (:func:`chassiskit.ride.control.laws.spectral_radius`) and, if the
    Tustin-discretised continuous design is not stable there, designed for the period instead.

    Measured on wu2014: the hierarchical scheme with ``comfort_scale=0.8`` at 1 ms has a vertical
    local design with a pole at -2610 rad/s, stable in continuous time and on every quarter car,
    whose Tustin image at 1 ms gives the full car spectral radius 1.205 (a 250 Hz oscillation at
    the force limit); the design for 1 ms is stable."""
    law = make(options)
    if auto and options.get("design") == "continuous" and law is not None:
        from .laws import spectral_radius

        rho = spectral_radius(law, model)
        if not rho < 1.0:
            law = make(dict(options, design="sampled"))
            law.info["design_note"] = (f"the continuous design, Tustin-discretised, is unstable on the car "
                                       f"(spectral radius {rho:.4g}): designed for the period instead")
    return law


def lqr(model, car, dt, options):
    from . import lqr as _lqr

    auto = options.get("design", "auto") == "auto"
    p = _designed_timing(dt, options)
    _check(options, set(_lqr.DEFAULTS) | {"design", "latency_s"}, "lqr")
    return _auto_checked(lambda o: _lqr.law(car, p, **o), model, options, auto)


def hinf(model, car, dt, options):
    from . import centralized

    auto = options.get("design", "auto") == "auto"
    p = _designed_timing(dt, options)
    _check(options, set(centralized.DEFAULTS) | {"design", "latency_s"}, "hinf")
    return _auto_checked(lambda o: centralized.law(car, p, **o), model, options, auto)


def hierarchical(model, car, dt, options):
    from . import hierarchical as _h

    auto = options.get("design", "auto") == "auto"
    p = _designed_timing(dt, options)
    _check(options, set(_h.DEFAULTS) | {"strategy", "design", "latency_s"}, "hierarchical")
    return _auto_checked(lambda o: _h.law(car, p, **o), model, options, auto)


BUILDERS = {"passive": passive, "skyhook": skyhook, "groundhook": groundhook, "lqr": lqr, "hinf": hinf,
            "hierarchical": hierarchical}


def hinf_designs(name: str, car, options: dict | None = None) -> list:
    """The verified H-infinity designs behind controller ``name``: ``[(label, generalized plant, HinfDesign)]``."""
    options = dict(options or {})
    options.pop("control_period_s", None)
    options.pop("latency_s", None)
    options.pop("design", None)
    if name == "hinf":
        from . import centralized

        _check(options, set(centralized.DEFAULTS), "hinf")
        return [("full_car", centralized.centralized_plant(car, **options), centralized.design(car, **options))]
    if name == "hierarchical":
        from . import hierarchical as _h

        _check(options, set(_h.DEFAULTS) | {"strategy"}, "hierarchical")
        strategy = options.pop("strategy", "hinf")
        w = options.get("body_acc_weight", _h.DEFAULTS["body_acc_weight"])
        ld = options.get("local_design", _h.DEFAULTS["local_design"])
        cs = float(options.get("comfort_scale", _h.DEFAULTS["comfort_scale"]))
        label = lambda qc: f"quarter_car_{'vertical' if qc.direction == 'z' else 'lateral'}" + (f"_{qc.corner}" if qc.corner else "")
        return [(label(qc), _h.quarter_car_plant(qc, w, ld, cs), d)
                for qc, d in _h.designs(car, strategy, body_acc_weight=w, local_design=ld, comfort_scale=cs)]
    raise InputError(f"controller '{name}' has no H-infinity design; choose hinf or hierarchical", where="--controller")
