"""Paper A's hierarchical "4WIV" scheme: an upper level over eight parallel quarter-car controllers.

Upper level (every control cycle, compiled in the kernel: :func:`chassiskit.ride.allocation.upper_level`):
predicted body accelerations from the road (Eq. 59-63), corner forces from the five body
equations (Eq. 15-19 with ``F_iz = F_i cos gamma_ei``, ``F_iy = F_i sin gamma_ei``, solved
numerically, least squares when singular), quarter-car target accelerations (Eq. 39-50), and a
feedforward force ``m_ci * a_i*`` per actuator.

Lower level: eight local controllers, four vertical and four lateral, each on its own quarter
car (body mass share ``m_ci`` of :func:`chassiskit.ride.quartercar.mass_shares`) and its own
corner's measurements only. The strategy is chosen per controller: ``hinf`` (default: a
verified H-infinity design per quarter car, measurements travel and body-point velocity),
``lqr`` (quarter-car full state: travel, body-point velocity, tyre deflection, wheel
velocity), ``skyhook`` (semi-active) or ``passive``.

Step 6 (the actuator error carried into the next cycle) is the kernel's ``carry_error``: the
part of a command lost to the force limit is added once to the next command.

Where paper A is ambiguous, and what is chosen here:

* ``t_s`` in Eq. 59-63 is not given: ``prediction_time_s`` (default 0.5 s, about one period of
  the body modes).
* Eq. 63 (yaw) uses vertical inputs over the track; replaced by lateral inputs over the
  wheelbase (see :func:`chassiskit.ride.allocation.predicted_accelerations`).
* Eq. 42-44 and 48-50 carry signs no one geometry gives; the corner-1 form (Eq. 41, 47) is used
  at every corner (see :func:`chassiskit.ride.allocation.quarter_car_targets`).
* How a lower-level controller "tracks" the target is not specified: here the target enters as
  the feedforward force above, added to the local feedback; ``feedforward_gain`` scales it
  (0 turns the upper level off and leaves the eight local controllers).
* Step 5 (mapping the quarter cars back to the body) needs no computation in closed loop: the
  plant is the full 14-DOF car itself, not four quarter cars.
"""

from __future__ import annotations

import functools
import time

import numpy as np

from ...errors import InputError
from ...vehicle import FullCar
from ..allocation import parameter_vector
from ..quartercar import QuarterCar, split
from .hinf import HinfDesign, discretize_controller, quarter_car_generalized_plant, synthesize_hinf
from .laws import block_diagonal, lti_law, static_law
from .lqr import quarter_car_gain
from .reference import with_reference

STRATEGIES = ("hinf", "lqr", "skyhook", "passive")
#: How the upper level works: ``reference`` (well-posed, :mod:`.reference`), ``paper`` (Eq. 59-63, 15-24, 39-50
#: as printed, :mod:`chassiskit.ride.allocation`, added to the commands as a feedforward), ``off`` (local laws only).
UPPER_LEVELS = ("reference", "paper", "off")
DEFAULTS = dict(upper_level="reference", reference_damping_ratio=0.7, prediction_time_s=0.5, feedforward_gain=1.0,
                body_acc_weight=0.6, c_sky=2500.0, c_sky_y=400.0)


def quarter_car_plant(qc: QuarterCar, body_acc_weight: float = DEFAULTS["body_acc_weight"]):
    """The generalized plant of one local controller (vertical or lateral quarter car)."""
    return quarter_car_generalized_plant(qc.sprung_mass, qc.unsprung_mass, qc.susp_stiffness, qc.susp_damping,
                                         qc.tire_stiffness, body_acc_weight=body_acc_weight)


@functools.lru_cache(maxsize=64)
def quarter_car_design_timed(qc: QuarterCar, body_acc_weight: float = DEFAULTS["body_acc_weight"]):
    """Verified H-infinity design of one quarter car and its synthesis time [s] (cached).

    The plant is :func:`quarter_car_generalized_plant`; the controller is required to be stable
    itself (an unstable local controller winds up against the force limit).
    """
    t0 = time.perf_counter()
    G = quarter_car_plant(qc, body_acc_weight)
    name = f"quarter car {qc.corner} {'vertical' if qc.direction == 'z' else 'lateral'}"
    d = synthesize_hinf(G, 2, 1, name=name, gamma_tol=1e-3, stable_controller=True)
    return d, time.perf_counter() - t0


def quarter_car_design(qc: QuarterCar, body_acc_weight: float = DEFAULTS["body_acc_weight"]) -> HinfDesign:
    """Verified H-infinity design of one quarter car (cached)."""
    return quarter_car_design_timed(qc, body_acc_weight)[0]


def _signals(qc: QuarterCar):
    i = qc.corner
    if qc.direction == "z":
        return f"susp_travel_{i}", f"body_z_vel_{i}", f"tire_defl_{i}", f"zu_{i}_dot", f"susp_vel_{i}"
    return f"susp_y_travel_{i}", f"body_y_vel_{i}", f"tire_y_defl_{i}", f"yu_{i}_dot", f"susp_y_vel_{i}"


def local_law(qc: QuarterCar, strategy: str, period_s: float, options: dict):
    """The lower-level law of one quarter car, driving its own actuator only."""
    act = qc.corner - 1 + (0 if qc.direction == "z" else 4)
    travel, body_vel, tyre, wheel_vel, ext_vel = _signals(qc)
    name = f"{strategy}_{qc.direction}{qc.corner}"
    if strategy == "hinf":
        d, sec = quarter_car_design_timed(qc, options.get("body_acc_weight", DEFAULTS["body_acc_weight"]))
        Ad, Bd, Cd, Dd = discretize_controller(d.controller, period_s)
        out = lti_law(name, (travel, body_vel), [act], Ad, Bd, Cd, Dd, period_s)
        out.info["synthesis_s"] = sec
        return out, d
    if strategy == "lqr":
        K = quarter_car_gain(qc)
        meas = (travel, body_vel, tyre, wheel_vel)
        return static_law(name, meas, {(act, m): -K[0, j] for j, m in enumerate(meas)}, period_s), None
    if strategy == "skyhook":
        c = options.get("c_sky" if qc.direction == "z" else "c_sky_y",
                        DEFAULTS["c_sky" if qc.direction == "z" else "c_sky_y"])
        semi = [False] * 8
        semi[act] = True
        vrel = [None] * 8
        vrel[act] = ext_vel
        return static_law(name, (body_vel, ext_vel), {(act, body_vel): -c}, period_s,
                          semi_active=tuple(semi), vrel=tuple(vrel)), None
    if strategy == "passive":
        return static_law(name, (travel,), {}, period_s), None
    raise InputError(f"strategy must be one of {', '.join(STRATEGIES)}, got {strategy!r}", where="--strategy")


def strategies(spec) -> tuple[str, ...]:
    """Eight strategies (fz_1..fz_4, fy_1..fy_4) from one name, a comma list of 8, or a sequence."""
    items = [s.strip() for s in spec.split(",")] if isinstance(spec, str) else list(spec)
    if len(items) == 1:
        items = items * 8
    if len(items) != 8:
        raise InputError(f"give one strategy or eight (fz_1..fz_4, fy_1..fy_4), got {len(items)}", where="--strategy")
    for s in items:
        if s not in STRATEGIES:
            import difflib

            close = difflib.get_close_matches(s, STRATEGIES, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise InputError(f"unknown strategy '{s}'{hint}; choose from {', '.join(STRATEGIES)}", where="--strategy")
    return tuple(items)


def law(car: FullCar, period_s: float, strategy="hinf", **options):
    """The whole hierarchical controller as one kernel law (upper level + 8 local laws)."""
    strat = strategies(strategy)
    vert, lat = split(car)
    laws, designs = [], []
    for qc, s in zip(vert + lat, strat):
        lw, d = local_law(qc, s, period_s, options)
        laws.append(lw)
        designs.append((qc, s, d))
    upper = options.get("upper_level", DEFAULTS["upper_level"])
    if upper not in UPPER_LEVELS:
        raise InputError(f"upper_level must be one of {', '.join(UPPER_LEVELS)}, got {upper!r}", where="upper_level")
    if upper == "paper":
        P = parameter_vector(car, options.get("prediction_time_s", DEFAULTS["prediction_time_s"]),
                             options.get("feedforward_gain", DEFAULTS["feedforward_gain"]))
        out = block_diagonal("hierarchical", laws, feedforward=P, carry_error=True)
    else:
        out = block_diagonal("hierarchical", laws, carry_error=True)
        if upper == "reference":
            out = with_reference(out, car, options.get("reference_damping_ratio", DEFAULTS["reference_damping_ratio"]))
    out.info["upper_level"] = upper
    secs = [lw.info.get("synthesis_s", 0.0) for lw in laws]
    out.info.update(designs=[(f"{qc.direction}{qc.corner} ({s})", d) for qc, s, d in designs if d is not None],
                    strategies=strat, synthesis_s=float(sum(secs)), synthesis_parallel_s=float(max(secs)))
    return out


def designs(car: FullCar, strategy="hinf", **options) -> list[tuple[QuarterCar, HinfDesign]]:
    """The verified H-infinity designs of the local controllers that use ``hinf``."""
    strat = strategies(strategy)
    vert, lat = split(car)
    w = options.get("body_acc_weight", DEFAULTS["body_acc_weight"])
    return [(qc, quarter_car_design(qc, w)) for qc, s in zip(vert + lat, strat) if s == "hinf"]


