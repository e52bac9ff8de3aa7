"""Control laws by name: each builder takes (model, car, dt, options) and returns a DiscreteLaw or None.

Common options: ``control_period_s`` (default: the simulation step) and ``latency_s``, the timing a
designed law is made for (:class:`chassiskit.study.case.Case` puts its own fields there), and
``designs``, where the H-infinity designs come from (:mod:`.design_source`; taken out of the options
before they are checked, and ignored by the laws without such a design). Law-specific options are
passed through (see each module's ``DEFAULTS``); :func:`check_options` checks their names, before
any work, against :func:`options_of`.
"""

from __future__ import annotations

from ...errors import InputError, closest_hint


def _designs(options: dict):
    """Pop the ``designs`` provider (None: the in-process designs) from ``options``."""
    return options.pop("designs", None)


def _period(dt: float, options: dict) -> float:
    _designs(options)
    p = options.pop("control_period_s", None)
    options.pop("latency_s", None)  # laws that are not designed do not depend on it
    return dt if p is None else float(p)


#: ``design`` option of the designed laws (H-infinity, LQR): ``auto`` (default) designs for the control
#: period and latency whenever they are not the simulation step and 0, else in continuous time
#: (Tustin-discretised); either is checked on the car and swapped for the other when only that one is
#: stable there (:func:`_auto_checked`); ``sampled``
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


#: Options every builder takes: the timing (:class:`chassiskit.study.case.Case` fills them in).
TIMING = ("control_period_s", "latency_s")


def options_of(name: str) -> set:
    """The law-specific option names controller ``name`` takes (timing options aside)."""
    if name in ("passive",):
        return set()
    if name == "skyhook":
        return {"c_sky", "c_sky_y"}
    if name == "groundhook":
        return {"c_ground", "c_ground_y"}
    if name == "lqr":
        from . import lqr as _lqr

        return set(_lqr.DEFAULTS) | {"design"}
    if name == "hinf":
        from . import centralized

        return set(centralized.DEFAULTS) | {"design"}
    if name == "hierarchical":
        from . import hierarchical as _h

        return set(_h.DEFAULTS) | {"strategy", "design"}
    raise InputError(f"unknown controller '{name}'", where="controller")


def check_options(name: str, options) -> None:
    """Refuse an option controller ``name`` does not take; the message names the option
    (``where="controller_options.NAME"``), the controllers that take it, or the closest name. A law
    registered elsewhere (not in :data:`BUILDERS`) checks its own options."""
    if name not in BUILDERS:
        return
    allowed = options_of(name)
    bad = sorted(set(options) - allowed - set(TIMING))
    if not bad:
        return
    k = bad[0]
    others = [n for n in BUILDERS if n != name and k in options_of(n)]
    if others:
        hint = f"; it applies to controller {' or '.join(others)} only"
    else:
        hint = closest_hint(k, sorted(allowed), otherwise=f"; allowed: {', '.join(sorted(allowed)) or 'none'}")
    raise InputError(f"unknown option '{k}' for controller '{name}'{hint}", where=f"controller_options.{k}")


def passive(model, car, dt, options):
    _period(dt, options)
    check_options("passive", options)
    return None


def skyhook(model, car, dt, options):
    from . import semiactive

    p = _period(dt, options)
    check_options("skyhook", options)
    return semiactive.skyhook(p, **options)


def groundhook(model, car, dt, options):
    from . import semiactive

    p = _period(dt, options)
    check_options("groundhook", options)
    return semiactive.groundhook(p, **options)


def _auto_checked(make, model, options: dict, auto: bool):
    """``make(options)``, and when ``design`` was ``auto`` the law is also checked on the car
    (:func:`chassiskit.ride.control.laws.spectral_radius`, with the latency): if it is not stable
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
    law = make(options)
    if not auto or law is None:
        return law
    from .laws import spectral_radius

    latency = float(options.get("latency_s", 0.0))
    rho = spectral_radius(law, model, latency)
    if rho < 1.0:
        return law
    other = "sampled" if options.get("design") == "continuous" else "continuous"
    alt = make(dict(options, design=other))
    rho_alt = spectral_radius(alt, model, latency)
    if not rho_alt < 1.0:
        return law
    alt.info["design_note"] = (f"the {options.get('design')} design is unstable on the car (spectral radius "
                               f"{rho:.4g}); the {other} one is used (radius {rho_alt:.4g})")
    return alt


def lqr(model, car, dt, options):
    from . import lqr as _lqr

    _designs(options)
    auto = options.get("design", "auto") == "auto"
    p = _designed_timing(dt, options)
    check_options("lqr", options)
    return _auto_checked(lambda o: _lqr.law(car, p, **o), model, options, auto)


def hinf(model, car, dt, options):
    from . import centralized

    designs = _designs(options)
    auto = options.get("design", "auto") == "auto"
    p = _designed_timing(dt, options)
    check_options("hinf", options)
    return _auto_checked(lambda o: centralized.law(car, p, designs=designs, **o), model, options, auto)


def hierarchical(model, car, dt, options):
    from . import hierarchical as _h

    designs = _designs(options)
    auto = options.get("design", "auto") == "auto"
    p = _designed_timing(dt, options)
    check_options("hierarchical", options)
    return _auto_checked(lambda o: _h.law(car, p, designs=designs, **o), model, options, auto)


BUILDERS = {"passive": passive, "skyhook": skyhook, "groundhook": groundhook, "lqr": lqr, "hinf": hinf,
            "hierarchical": hierarchical}


def hinf_designs(name: str, car, options: dict | None = None) -> list:
    """The verified H-infinity designs behind controller ``name``: ``[(label, generalized plant, HinfDesign)]``
    (``options["designs"]``: the provider, :mod:`.design_source`)."""
    options = dict(options or {})
    designs = _designs(options)
    options.pop("control_period_s", None)
    options.pop("latency_s", None)
    options.pop("design", None)
    if name == "hinf":
        from . import centralized

        check_options("hinf", options)
        return [("full_car", centralized.centralized_plant(car, **options), centralized.design(car, designs=designs, **options))]
    if name == "hierarchical":
        from . import hierarchical as _h

        check_options("hierarchical", options)
        strategy = options.pop("strategy", "hinf")
        w = options.get("body_acc_weight", _h.DEFAULTS["body_acc_weight"])
        ld = options.get("local_design", _h.DEFAULTS["local_design"])
        cs = float(options.get("comfort_scale", _h.DEFAULTS["comfort_scale"]))
        label = lambda qc: f"quarter_car_{'vertical' if qc.direction == 'z' else 'lateral'}" + (f"_{qc.corner}" if qc.corner else "")
        return [(label(qc), _h.quarter_car_plant(qc, w, ld, cs), d)
                for qc, d in _h.designs(car, strategy, designs=designs, body_acc_weight=w, local_design=ld,
                                        comfort_scale=cs)]
    raise InputError(f"controller '{name}' has no H-infinity design; choose hinf or hierarchical", where="controller")
