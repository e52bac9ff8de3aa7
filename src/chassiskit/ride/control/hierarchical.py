"""Paper A's hierarchical "4WIV" scheme: an upper level over eight parallel quarter-car controllers.

Lower level: eight local controllers, four vertical and four lateral, each driving its own
corner's actuator from its own corner's measurements. The strategy is chosen per controller:
``hinf`` (default: a verified H-infinity design, :mod:`.quarter_car_designs`), ``lqr``
(quarter-car full state: travel, body-point velocity, tyre deflection, wheel velocity),
``skyhook`` (semi-active) or ``passive``. ``local_design`` picks the H-infinity problem:
``"robust"`` (default: one design per direction, stable for every body mass the split can
present, shaped weights) or ``"static_mass_share"`` (each corner on its static mass share with a flat
comfort weight, as paper A describes; unstable laterally on wu2014: see that module).

Upper level (``upper_level``):

* ``"body"`` (default): the body equations (Eq. 15-24's role) as a constant allocation of the
  quarter cars' force requests, :mod:`.body_allocation`: the heave and roll patterns pass as
  asked, the pitch pattern (the lightest modal corner mass) is scaled by ``pitch_gain``, the
  body-free (warp) pattern by ``warp_gain`` for road holding (``"auto"``: 3 unless a vertical
  design for the control period needs less, :data:`WARP_GAINS`), the lateral yaw pattern by
  ``yaw_gain`` (``"auto"``: 1 unless a lateral design for the control period needs less,
  :data:`YAW_GAINS`).
* ``"reference"``: ``"body"`` plus a reference body whose corner velocities the local
  controllers track (Eq. 59-63 and 39-50's role, the model-reference part), :mod:`.reference`.
* ``"printed_equations"``: Eq. 59-63, 15-24 (with ``gamma_ei = atan(y_ei / z_ei)``) and 39-50 as printed,
  added to the commands as a feedforward (:mod:`chassiskit.ride.control.printed_upper_level`): ill-posed, kept to
  measure it.
* ``"off"``: the eight local controllers alone.

End-stop guard (``travel_guard``, :mod:`.travel_guard`): ``"auto"`` (default) adds it to the
vertical corners whose local law is a robust H-infinity design, unless the upper level is
``"printed_equations"`` (the paper-literal variant stays as printed); ``"off"``; or a
:class:`~.travel_guard.TravelGuard` (or a dict of its fields). It acts only when a corner's
projected travel is beyond 90 % of the limit, so the linear law and its margins are unchanged.

On the production sensors (``sensors="ecu"``, vertical actuators): each vertical local law is a robust
H-infinity design on its corner's body-point and wheel accelerometers and travel sensor, the actuator's
lag inside the design (:func:`~chassiskit.ride.control.quarter_car_designs.robust_plant`, the travel
read through a wash-out); the upper level ``body`` (it reads nothing) with ``warp_gain`` auto 1
(:data:`ECU_WARP_GAINS`) or ``off``; no end-stop guard by default. What is refused there and why:
:func:`ecu_bandwidth`.

Step 6 (the actuator error carried into the next cycle) is the kernel's ``carry_error``
(:func:`chassiskit.ride.engine.kernels.shortfall`), on in every variant.

Where paper A is ambiguous, and what is chosen here:

* ``t_s`` in Eq. 59-63 (``"printed_equations"`` only) is not given: ``prediction_time_s`` (default 0.5 s).
* Eq. 63 (yaw) uses vertical inputs over the track; replaced by lateral inputs over the
  wheelbase (see :func:`chassiskit.ride.control.printed_upper_level.predicted_accelerations`).
* Eq. 42-44 and 48-50 carry signs no one geometry gives; the corner-1 form (Eq. 41, 47) is used
  at every corner (see :func:`chassiskit.ride.control.printed_upper_level.quarter_car_targets`).
* How a lower-level controller "tracks" the target is not specified: ``"printed_equations"`` adds it as a
  feedforward force (``feedforward_gain`` scales it); ``"reference"`` gives it to the local
  controllers as a reference for their velocity measurement.
* Step 5 (mapping the quarter cars back to the body) needs no computation in closed loop: the
  plant is the full 14-DOF car itself, not four quarter cars.
"""

from __future__ import annotations

import functools
import time
from dataclasses import replace

import numpy as np

from ...errors import InputError, SynthesisError
from ...vehicle import FullCar
from ..quartercar import QuarterCar, split
from . import quarter_car_designs as qcd
from .anti_windup import with_model_gain
from .body_allocation import with_allocation
from .design_source import provider
from .hinf import HinfDesign, discretize_controller, synthesize_hinf
from .laws import block_diagonal, lti_law, static_law
from .printed_upper_level import feedforward as printed_feedforward
from ..law import TravelGuard
from .lqr import quarter_car_gain, quarter_car_sampled, sampled_law
from .options import STRATEGIES, UPPER_LEVELS, HierarchicalOptions, check_value, strategies  # noqa: F401  (STRATEGIES: public here)
from .reference import with_reference



#: ``yaw_gain="auto"``: the first of these for which the lateral local design exists (a design for
#: a control period must then be stable on the yaw mode under that gain, on every heavier mass at
#: gain 1). Measured on wu2014 (robust lateral design, 43 kg yaw mode): 1 at 1-12 ms; at 20 ms the
#: yaw mode is unstable at gain 1 (radius 1.16, 1.13 with 20 ms latency) and stable from 0.75 /
#: 0.5; at 40 ms from 0.5, with 40 ms latency from 0.25.
YAW_GAINS = (1.0, 0.75, 0.5, 0.35, 0.25, 0.15, 0.1)
#: ``warp_gain="auto"``: likewise for the vertical design under the gain on the warp pattern
#: (where the body does not move: the wheels alone). 3 everywhere on wu2014 except 20 ms / 0 ms,
#: where the fixed-body loop is unstable under 3 (radius 1.148) and 2 works.
WARP_GAINS = (3.0, 2.5, 2.0, 1.5, 1.0)
#: ``warp_gain="auto"`` on the ``ecu`` sensors: 1. Behind the actuator's lag the warp gain takes the
#: damping out of the wheel on the fixed body: on the sedan of docs/vehicle.md (10 Hz actuator,
#: front design) damping ratio 0.38 at 12.8 Hz under gain 1, 0.26 at 16 Hz under 2, 0.06 at 19 Hz
#: under 3; simulated (class C, 90 km/h, 20 s) the force is at its limit 13 % of the time under 3,
#: never under 1, and the tyre deflection is lower under 1 (0.951 against 0.963 x passive): the road
#: holding the gain is there for is not bought behind a lag.
ECU_WARP_GAINS = (1.0,)
_AUTO = {"warp_gain": (WARP_GAINS, "z"), "yaw_gain": (YAW_GAINS, "y")}
#: The options under which :func:`_gains` passes a design for a control period's body mass [kg] per
#: direction to :func:`local_law` (None: the recipe's, :data:`~.quarter_car_designs.ROBUST`).
DESIGN_MASS_KEYS = {"z": "design_mass_z_kg", "y": "design_mass_y_kg"}


def _opt(options: dict, key: str):
    """Option ``key`` of ``options``, else its default (:class:`~.options.HierarchicalOptions`)."""
    return options.get(key, getattr(HierarchicalOptions, key))


def check_upper_level(value: str) -> str:
    """``value`` if it is one of :data:`UPPER_LEVELS`, else :class:`~chassiskit.errors.InputError`
    (the earlier name ``"paper"`` is refused with the new one)."""
    return check_value(HierarchicalOptions, "upper_level", value, where="upper_level")


def design_quarter_car(qc: QuarterCar, local_design: str = "robust", design_mass_kg: float | None = None) -> QuarterCar:
    """The quarter car a local design is made on: ``qc`` itself (``"static_mass_share"``), or one per
    direction (``"robust"``: corner and body share do not enter its plant; the body is the recipe's
    design mass, :data:`~.quarter_car_designs.ROBUST`, or ``design_mass_kg`` [kg])."""
    if local_design == "robust":
        m = qcd.ROBUST[qc.direction]["sprung_mass"] if design_mass_kg is None else float(design_mass_kg)
        return replace(qc, corner=0, sprung_mass=m)
    return qc


def quarter_car_plant(qc: QuarterCar, body_acc_weight: float = HierarchicalOptions.body_acc_weight, local_design: str = "robust",
                      comfort_scale: float = HierarchicalOptions.comfort_scale, ecu_bandwidth_hz: float | None = None):
    """The generalized plant of one local controller (vertical or lateral quarter car);
    ``comfort_scale`` multiplies a robust design's comfort weight; ``ecu_bandwidth_hz`` [Hz]: the
    design on the corner's production sensors with the actuator's lag
    (:func:`~chassiskit.ride.control.quarter_car_designs.robust_plant`)."""
    return qcd.plant(qc, local_design, body_acc_weight, comfort_scale, ecu_bandwidth_hz)


def _design_label(qc: QuarterCar, local_design: str, ecu_bandwidth_hz: float | None = None) -> str:
    where = f"corner {qc.corner} " if qc.corner else ""
    on = "" if ecu_bandwidth_hz is None else f", ecu sensors, {ecu_bandwidth_hz:g} Hz actuator"
    return f"quarter car {where}{'vertical' if qc.direction == 'z' else 'lateral'} ({local_design}{on})"


@functools.lru_cache(maxsize=64)
def quarter_car_design_timed(qc: QuarterCar, body_acc_weight: float = HierarchicalOptions.body_acc_weight,
                             local_design: str = "robust", comfort_scale: float = HierarchicalOptions.comfort_scale,
                             ecu_bandwidth_hz: float | None = None):
    """Verified H-infinity design of one quarter car and its synthesis time [s] (cached).

    The plant is :func:`quarter_car_plant`; the controller is required to be stable itself (an
    unstable local controller winds up against the force limit). A robust design is then cut to
    the lowest order that stays verified (:func:`chassiskit.ride.control.quarter_car_designs.reduced`).
    ``ecu_bandwidth_hz`` [Hz]: the design on the corner's production sensors with the actuator's lag.
    """
    t0 = time.perf_counter()
    G = quarter_car_plant(qc, body_acc_weight, local_design, comfort_scale, ecu_bandwidth_hz)
    name = _design_label(qc, local_design, ecu_bandwidth_hz)
    n_meas = len(qcd.measurement_kinds(local_design, qc.direction, ecu_bandwidth_hz is not None))
    d = synthesize_hinf(G, n_meas, 1, name=name, gamma_tol=1e-3, stable_controller=True)
    if local_design == "robust":  # the lowest order that stays verified: a cheaper cycle, the same design
        d = qcd.reduced(d, G, qc, local_design, ecu_bandwidth_hz=ecu_bandwidth_hz)
    if ecu_bandwidth_hz is not None:  # the body-mass check, required of the design itself (not only of its reductions)
        margin = qcd.robust_margin(d.controller, qc, local_design, ecu_bandwidth_hz=ecu_bandwidth_hz)
        if not margin < 0:
            raise SynthesisError(f"{name}: the design is not stable on the quarter car for every body mass "
                                 f"(largest real part {margin:.4g} 1/s)")
    return d, time.perf_counter() - t0


@functools.lru_cache(maxsize=64)
def quarter_car_sampled_design_timed(qc: QuarterCar, period_s: float, latency_s: float = 0.0,
                                     body_acc_weight: float = HierarchicalOptions.body_acc_weight, local_design: str = "robust",
                                     mass_range_kg=qcd.ROBUST_MASS_RANGE_KG,
                                     comfort_scale: float = HierarchicalOptions.comfort_scale, upper_gains=None,
                                     ecu_bandwidth_hz: float | None = None):
    """Verified H-infinity design of one quarter car for a control period and latency [s]
    (:func:`chassiskit.ride.control.sampled.design`; a robust design must also be stable on the
    sampled quarter car for every body mass in ``mass_range_kg`` and under ``upper_gains``, the
    upper level's ``(warp gain, mode gains, light gain)`` (:func:`_upper_gains`; None: all 1),
    :func:`~chassiskit.ride.control.quarter_car_designs.robust_margin`) and its synthesis time [s] (cached);
    ``ecu_bandwidth_hz`` as for :func:`quarter_car_design_timed`."""
    from . import sampled

    t0 = time.perf_counter()
    G = quarter_car_plant(qc, body_acc_weight, local_design, comfort_scale, ecu_bandwidth_hz)
    name = _design_label(qc, local_design, ecu_bandwidth_hz)
    n_meas = len(qcd.measurement_kinds(local_design, qc.direction, ecu_bandwidth_hz is not None))
    accept = None
    if local_design == "robust":
        accept = lambda K: qcd.sampled_margin(K, qc, latency_s, mass_range_kg, upper_gains, ecu_bandwidth_hz) < 0
    d = sampled.design(G, n_meas, 1, period_s, latency_s, name=name, gamma_tol=1e-3, reduce=local_design == "robust",
                       accept=accept)
    return d, time.perf_counter() - t0


def quarter_car_design(qc: QuarterCar, body_acc_weight: float = HierarchicalOptions.body_acc_weight,
                       local_design: str = "robust", comfort_scale: float = HierarchicalOptions.comfort_scale,
                       designs=None, ecu_bandwidth_hz: float | None = None) -> HinfDesign:
    """Verified H-infinity design of one quarter car (cached), from the provider ``designs``
    (:mod:`.design_source`; default: this process's cache); ``ecu_bandwidth_hz`` [Hz]: on the production
    sensors with that actuator lag."""
    return provider(designs).quarter_car(design_quarter_car(qc, local_design), body_acc_weight, local_design,
                                         comfort_scale, **_ecu_kw(ecu_bandwidth_hz))[0]


def _ecu_kw(ecu_bandwidth_hz) -> dict:
    """The design functions' keyword for a design on the production sensors: none without one (the
    call, and its design's cache key, as for the law's own signals)."""
    return {} if ecu_bandwidth_hz is None else {"ecu_bandwidth_hz": float(ecu_bandwidth_hz)}


#: The local strategies that run on the ``ecu`` sensors: the H-infinity design on the corner's
#: sensors, or nothing (``passive``); local LQR and skyhook read velocities no production sensor gives.
ECU_STRATEGIES = ("hinf", "passive")
#: The upper levels that run on the ``ecu`` sensors: ``body`` (an allocation of the local commands,
#: reading nothing) and ``off``; ``reference`` and ``printed_equations`` read the body-point
#: velocities and the road.
ECU_UPPER_LEVELS = ("body", "off")


def ecu_bandwidth(car: FullCar, options: dict, strat=None, upper: str | None = None) -> float | None:
    """The actuator bandwidth [Hz] the local designs on the ``ecu`` sensors are made with
    (``options["sensors"] == "ecu"``), None on the law's own signals.

    Raises
    ------
    InputError
        On ``ecu``: the car has no ``actuator_bandwidth_hz`` (with an ideal actuator an accelerometer
        reads the command itself: a loop the design does not take), a lateral local law of ``strat``
        is not ``passive`` (no lateral design on a corner's lateral accelerometer and travel behind the
        lag was found stable over the body masses: on wu2014 with 10 Hz the robust lateral recipe's is
        stable only near its 191 kg design mass, +1.4 1/s at 11 Hz from 500 kg up, and the law's
        closed loop with the lag has radius 1.0013), a local strategy of ``strat``
        is not in :data:`ECU_STRATEGIES`, the upper level ``upper`` is not in :data:`ECU_UPPER_LEVELS`,
        or the local design is not ``robust``.
    """
    if options.get("sensors") != "ecu":
        return None
    if car.actuator_bandwidth_hz is None:
        raise InputError("hierarchical on the ecu sensors designs each local law with the actuator's lag: give the "
                         "vehicle's actuator_bandwidth_hz", where="sensors")
    if any(s != "passive" for s in tuple(strat or ())[4:]):
        raise InputError("on the ecu sensors the hierarchical scheme drives the vertical actuators: choose actuators "
                         "vertical (or passive lateral local laws)", where="actuators")
    bad = [s for s in (strat or ()) if s not in ECU_STRATEGIES]
    if bad:
        raise InputError(f"on the ecu sensors the local laws are {' or '.join(ECU_STRATEGIES)}, got {bad[0]} (it reads "
                         "velocities no production sensor gives)", where="strategy")
    if upper is not None and upper not in ECU_UPPER_LEVELS:
        raise InputError(f"on the ecu sensors the upper level is {' or '.join(ECU_UPPER_LEVELS)}, got {upper} (it reads "
                         "the body-point velocities and the road)", where="upper_level")
    if _opt(options, "local_design") != "robust":
        raise InputError("on the ecu sensors the local designs are robust ones (local_design robust)",
                         where="local_design")
    return float(car.actuator_bandwidth_hz)


_SIGNALS = {"z": dict(susp_travel="susp_travel_{i}", body_vel="body_z_vel_{i}", tire_defl="tire_defl_{i}",
                      wheel_vel="zu_{i}_dot", susp_vel="susp_vel_{i}"),
            "y": dict(susp_travel="susp_y_travel_{i}", body_vel="body_y_vel_{i}", tire_defl="tire_y_defl_{i}",
                      wheel_vel="yu_{i}_dot", susp_vel="susp_y_vel_{i}")}


def signal(qc: QuarterCar, kind: str) -> str:
    """The full-car signal name of ``kind`` (susp_travel, body_vel, tire_defl, wheel_vel, susp_vel) at ``qc``'s corner."""
    return _SIGNALS[qc.direction][kind].format(i=qc.corner)


def _upper_gains(car: FullCar, qc: QuarterCar, options: dict):
    """What the upper level does to ``qc``'s direction, for a design's stability check:
    ``(warp gain, mode gains, light gain)`` (:func:`~chassiskit.ride.control.quarter_car_designs.robust_margin`'s
    ``warp_gain``, ``mode_gains``, ``light_gain``): vertically ``(warp_gain, (pitch_gain, 1), None)``;
    laterally ``(warp_gain_y, (1,), (lateral-translation modal mass, yaw_gain))`` (the masses below
    it are the yaw mode's); None without an allocation (upper level ``printed_equations`` or ``off``)."""
    if _opt(options, "upper_level") not in ("body", "reference"):
        return None
    if qc.direction == "z":
        g = _opt(options, "warp_gain")
        return float(WARP_GAINS[0] if g == "auto" else g), (float(_opt(options, "pitch_gain")), 1.0), None
    g = options.get("yaw_gain", 1.0)
    light = None if g == "auto" or float(g) == 1.0 else (float(qcd.modal_corner_masses(car, "y")[0][1]), float(g))
    return float(_opt(options, "warp_gain_y")), (1.0,), light


def local_law(qc: QuarterCar, strategy: str, period_s: float, options: dict, car: FullCar | None = None, designs=None):
    """The lower-level law of one quarter car, driving its own actuator only: ``(law, design or None)``.

    With ``options["design"] == "sampled"`` the H-infinity design is made for the period and
    ``options["latency_s"]``, robust over :func:`~chassiskit.ride.control.quarter_car_designs.sampled_mass_range`
    of ``car`` (required then) under the upper level's gains on the body modes (:func:`_upper_gains`).
    ``designs`` provides the H-infinity designs (:mod:`.design_source`; default: this process's cache)."""
    act = qc.corner - 1 + (0 if qc.direction == "z" else 4)
    name = f"{strategy}_{qc.direction}{qc.corner}"
    ecu = ecu_bandwidth(car, options, (strategy,)) if car is not None else None
    if strategy == "hinf":
        local_design = _opt(options, "local_design")
        # on the ecu sensors the design reads the travel through a wash-out: put it in front (raw sensors in)
        reads = (lambda K: K) if ecu is None else (lambda K: qcd.with_travel_washout(K, qc.direction))
        if options.get("design") == "sampled":
            dq = design_quarter_car(qc, local_design, options.get(DESIGN_MASS_KEYS[qc.direction]))
            d, sec = provider(designs).quarter_car_sampled(dq, float(period_s),
                                                           float(options.get("latency_s", 0.0)),
                                                           _opt(options, "body_acc_weight"), local_design,
                                                           qcd.sampled_mass_range(car, qc.direction),
                                                           float(_opt(options, "comfort_scale")),
                                                           _upper_gains(car, qc, options), **_ecu_kw(ecu))
            K = reads(d.controller)
            Ad, Bd, Cd, Dd = (np.ascontiguousarray(np.asarray(M, float)) for M in (K.A, K.B, K.C, K.D))
        else:
            d, sec = provider(designs).quarter_car(design_quarter_car(qc, local_design), _opt(options, "body_acc_weight"),
                                                   local_design, float(_opt(options, "comfort_scale")), **_ecu_kw(ecu))
            Ad, Bd, Cd, Dd = discretize_controller(reads(d.controller), period_s)
        if ecu is None:
            meas = tuple(signal(qc, k) for k in qcd.measurement_kinds(local_design, qc.direction))
        else:
            meas = tuple(qcd.ECU_SIGNALS[qc.direction][k].format(i=qc.corner) for k in qcd.ECU_MEASUREMENTS[qc.direction])
        out = lti_law(name, meas, [act], Ad, Bd, Cd, Dd, period_s)
        out.info["synthesis_s"] = sec
        return out, d
    if strategy == "lqr":
        meas = tuple(signal(qc, k) for k in ("susp_travel", "body_vel", "tire_defl", "wheel_vel"))
        if options.get("design") == "sampled":
            return sampled_law(name, meas, [act], quarter_car_sampled(qc, float(period_s),
                                                                      float(options.get("latency_s", 0.0)))), None
        K = quarter_car_gain(qc)
        return static_law(name, meas, {(act, m): -K[0, j] for j, m in enumerate(meas)}, period_s), None
    if strategy == "skyhook":
        c = _opt(options, "c_sky" if qc.direction == "z" else "c_sky_y")
        body_vel, ext_vel = signal(qc, "body_vel"), signal(qc, "susp_vel")
        semi = [False] * 8
        semi[act] = True
        vrel = [None] * 8
        vrel[act] = ext_vel
        return static_law(name, (body_vel, ext_vel), {(act, body_vel): -c}, period_s,
                          semi_active=tuple(semi), vrel=tuple(vrel)), None
    if strategy == "passive":  # no command, and no signal read (a vertical-only car has no lateral sensors)
        return static_law(name, (), {}, period_s), None
    raise InputError(f"strategy must be one of {', '.join(STRATEGIES)}, got {strategy!r}", where="strategy")


def _gains(car: FullCar, period_s: float, strat, options: dict, designs=None) -> dict:
    """The upper level's ``warp_gain`` and ``yaw_gain``: as given, or for ``"auto"``:

    * ``warp_gain``: the first of :data:`WARP_GAINS` for which the vertical local design for the
      control period exists (checked under it); 3 for a continuous design. When no gain has a design
      on the recipe's body mass, the ladder is walked again on the next design mass of
      :data:`~.quarter_car_designs.SAMPLED_DESIGN_MASSES_KG` (returned under :data:`DESIGN_MASS_KEYS`; the
      same for ``yaw_gain``'s lateral designs); on the ``ecu`` sensors the ladder is :data:`ECU_WARP_GAINS`;
    * ``yaw_gain``: among the gains of :data:`YAW_GAINS` at or below the first one for which the
      lateral local design exists (1 for a continuous design), the one under which the car's yaw
      mode, as its corners see it (the quarter car on the lightest lateral modal mass, 43 kg on
      wu2014), responds least to the road (:func:`_quietest_yaw_gain`).

    The first gain of each ladder unless those laws are robust H-infinity designs under the
    ``body`` or ``reference`` upper level (the only ones that apply the gains)."""
    out = {}
    vert, lat = split(car)
    on_ecu = ecu_bandwidth(car, options) is not None
    for key, (ladder, direction) in _AUTO.items():
        if key == "warp_gain" and on_ecu:
            ladder = ECU_WARP_GAINS
        g = _opt(options, key)
        if g != "auto":
            try:
                g = float(g)
            except (TypeError, ValueError):
                raise InputError(f"must be 'auto' or a number >= 0, got {g!r}", where=key) from None
            if not (np.isfinite(g) and g >= 0):
                raise InputError(f"must be 'auto' or a number >= 0, got {g!r}", where=key)
            out[key] = g
            continue
        # one quarter car per distinct design (robust: per axle when front and rear corners differ)
        qcs = list({design_quarter_car(qc): qc for qc, s in zip(vert + lat, strat)
                    if s == "hinf" and qc.direction == direction}.values())
        if (not qcs or _opt(options, "local_design") != "robust"
                or _opt(options, "upper_level") not in ("body", "reference")):
            out[key] = ladder[0]
            continue
        out[key] = ladder[0]
        if options.get("design") == "sampled":
            # a heavier design body only when no gain of the ladder has a design on the lighter one
            mass_key = DESIGN_MASS_KEYS[direction]
            err = None
            for mass in qcd.SAMPLED_DESIGN_MASSES_KG[direction]:
                for g in ladder:
                    try:
                        for qc in qcs:
                            local_law(qc, "hinf", period_s, dict(options, **{key: g, mass_key: mass}), car, designs)
                        out[key], out[mass_key] = g, mass
                        break
                    except SynthesisError as e:
                        err = e
                else:
                    continue
                break
            else:
                raise err
        if key == "yaw_gain":
            out[key] = _quietest_yaw_gain(car, qcs, period_s, dict(options, **out), out[key], designs)
    return out


def _quietest_yaw_gain(car: FullCar, qcs, period_s: float, options: dict, first: float, designs=None) -> float:
    """The gain of :data:`YAW_GAINS` at or below ``first`` that minimises
    :func:`~chassiskit.ride.control.quarter_car_designs.quarter_car_h2` of the lateral local law (the
    one with a design under ``first``) on the yaw modal mass, summed over the distinct lateral
    designs ``qcs``; for a design for the period, one checked under the chosen gain (else ``first``).

    Measured on wu2014: the quarter-car ranking is the full car's. At 12 ms / 12 ms the 43 kg loop's
    norm is 59.0 at gain 1, 35.9 at gain 0 (the passive corner) and least, 28.2, at 0.15; simulated
    (class D/A, 60 km/h, 20 s, seeds 1-2) body yaw acceleration std 0.86-0.87 rad/s^2 at gain 1
    against 0.59-0.61 passive and 0.53-0.55 at 0.1. At 1 ms (continuous design) 7.64 at 1, least
    at 0.5 (6.79).
    """
    import control

    m_yaw = float(qcd.modal_corner_masses(car, "y")[0][0])
    latency = float(options.get("latency_s", 0.0))
    ecu = ecu_bandwidth(car, options)
    norms = dict.fromkeys((g for g in YAW_GAINS if g <= first), 0.0)
    for qc in qcs:
        lw, _ = local_law(qc, "hinf", period_s, dict(options, yaw_gain=first), car, designs)
        act = qc.corner - 1 + 4
        K = control.ss(lw.Ac, lw.Bc, lw.Cc[act:act + 1], lw.Dc[act:act + 1], period_s)
        for g in norms:
            norms[g] += qcd.quarter_car_h2(K, qc, m_yaw, g, latency, ecu)
    best = min(norms, key=norms.get)
    if best != first and options.get("design") == "sampled":
        try:
            for qc in qcs:
                local_law(qc, "hinf", period_s, dict(options, yaw_gain=best), car, designs)
        except SynthesisError:
            return first
    return best


def law(car: FullCar, period_s: float, strategy="hinf", designs=None, **options):
    """The whole hierarchical controller as one kernel law (upper level + 8 local laws); ``designs``
    provides the local H-infinity designs (:mod:`.design_source`; default: this process's cache)."""
    strat = strategies(strategy)
    upper = check_upper_level(_opt(options, "upper_level"))
    qcd.check_local_design(_opt(options, "local_design"))
    on_ecu = ecu_bandwidth(car, options, strat, upper) is not None
    vert, lat = split(car)
    options = dict(options, **_gains(car, period_s, strat, options, designs))
    laws, made = [], []
    for qc, s in zip(vert + lat, strat):
        lw, d = local_law(qc, s, period_s, options, car, designs)
        laws.append(lw)
        made.append((qc, s, d))
    if upper == "printed_equations":
        t_s = check_value(HierarchicalOptions, "prediction_time_s", _opt(options, "prediction_time_s"), where="prediction_time_s")
        ff = printed_feedforward(car, t_s, _opt(options, "feedforward_gain"))
        out = block_diagonal("hierarchical", laws, feedforward=ff, carry_error=True)
    else:
        out = block_diagonal("hierarchical", laws, carry_error=True)
        if upper in ("body", "reference"):
            out = with_allocation(out, car, options["warp_gain"], _opt(options, "warp_gain_y"),
                                  _opt(options, "pitch_gain"), options["yaw_gain"])
        if upper == "reference":
            out = with_reference(out, car, _opt(options, "reference_damping_ratio"), _opt(options, "reference_frequency_hz"))
    if _opt(options, "anti_windup"):  # the local laws' states follow the force applied (anti_windup.with_model_gain)
        out = with_model_gain(out, car)
    guard = travel_guard(_opt(options, "travel_guard"), upper, _opt(options, "local_design"), strat, on_ecu)
    if guard is not None:
        out = replace(out, travel_guard=guard)
    # the quarter cars of one direction share one robust design: count its synthesis once
    secs = {}
    for lw, (qc, s, d) in zip(laws, made):
        if d is not None:
            secs[id(d)] = lw.info.get("synthesis_s", 0.0)
    out.info.update(designs=[(f"{qc.direction}{qc.corner} ({s})", d) for qc, s, d in made if d is not None],
                    strategies=strat, upper_level=upper, local_design=_opt(options, "local_design"),
                    warp_gain=options["warp_gain"], yaw_gain=options["yaw_gain"],
                    design_mass_kg={d: options.get(k) for d, k in DESIGN_MASS_KEYS.items()},
                    travel_guard=None if guard is None else dict(threshold_m=guard.threshold_m,
                                                                 stiffness_n_per_m=guard.stiffness_n_per_m,
                                                                 lead_s=guard.lead_s, corners=list(guard.corners)),
                    design=options.get("design", "continuous"),
                    synthesis_s=float(sum(secs.values())), synthesis_parallel_s=float(max(secs.values(), default=0.0)))
    return out


def travel_guard(value, upper_level: str, local_design: str, strat, ecu: bool = False) -> TravelGuard | None:
    """The end-stop guard of a hierarchical law (see the module): ``value`` ``"auto"``, ``"off"``, a
    :class:`TravelGuard` or a dict of its fields; ``strat`` the eight local strategies. ``"auto"`` is
    off on the ``ecu`` sensors (``ecu``): the guard reads the extension velocity, which none of them gives."""
    if isinstance(value, TravelGuard):
        return value
    if isinstance(value, dict):
        try:
            return TravelGuard(**{k: (tuple(v) if k == "corners" else v) for k, v in value.items()})
        except TypeError as e:
            raise InputError(f"unknown field in {sorted(value)}: {e}", where="travel_guard") from None
    if value == "off":
        return None
    if value != "auto":
        raise InputError(f"must be auto, off, a TravelGuard or a dict of its fields, got {value!r}", where="travel_guard")
    corners = tuple(i + 1 for i in range(4) if strat[i] == "hinf")
    if upper_level == "printed_equations" or local_design != "robust" or not corners or ecu:
        return None
    return TravelGuard(corners=corners)


def designs(car: FullCar, strategy="hinf", designs=None, **options) -> list[tuple[QuarterCar, HinfDesign]]:
    """The verified H-infinity designs of the local controllers that use ``hinf``: ``(design quarter car, design)``,
    from the provider ``designs`` (:mod:`.design_source`; default: this process's cache)."""
    strat = strategies(strategy)
    vert, lat = split(car)
    ld = qcd.check_local_design(_opt(options, "local_design"))
    w = _opt(options, "body_acc_weight")
    cs = float(_opt(options, "comfort_scale"))
    ecu = ecu_bandwidth(car, options, strat)
    out, seen = [], set()
    for qc, s in zip(vert + lat, strat):
        if s != "hinf":
            continue
        dq = design_quarter_car(qc, ld)
        if dq in seen:
            continue
        seen.add(dq)
        out.append((dq, quarter_car_design(qc, w, ld, cs, designs=designs, ecu_bandwidth_hz=ecu)))
    return out
