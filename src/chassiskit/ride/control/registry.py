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
#: (Tustin-discretised); ``sampled`` always designs for them; ``continuous`` never does.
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


def lqr(model, car, dt, options):
    from . import lqr as _lqr

    p = _designed_timing(dt, options)
    _check(options, set(_lqr.DEFAULTS) | {"design", "latency_s"}, "lqr")
    return _lqr.law(car, p, **options)


def hinf(model, car, dt, options):
    from . import centralized

    p = _designed_timing(dt, options)
    _check(options, set(centralized.DEFAULTS) | {"design", "latency_s"}, "hinf")
    return centralized.law(car, p, **options)


def hierarchical(model, car, dt, options):
    from . import hierarchical as _h

    p = _designed_timing(dt, options)
    _check(options, set(_h.DEFAULTS) | {"strategy", "design", "latency_s"}, "hierarchical")
    return _h.law(car, p, **options)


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
