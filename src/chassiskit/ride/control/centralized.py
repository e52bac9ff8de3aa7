"""One H-infinity controller for the whole car (paper A's "full-car control"), verified.

Generalized plant (built by :func:`chassiskit.ride.control.hinf.generalized_plant` on the
road-velocity design model of :mod:`.design_models`):

* disturbances: the 8 road velocities (vertical and lateral) [m/s], the lateral ones scaled by
  ``lateral_road_scale`` (1/8 = the amplitude ratio of ISO 8608 class A to class D, paper A's
  pair), plus one sensor-noise input per measurement;
* controls: the 8 actuator forces [N];
* performance: seat and body accelerations (heave, lateral, pitch, roll, yaw) through the
  comfort weight ``acc_weight * wc / (s + wc)``, ``wc = 2 pi acc_lowpass_hz`` (it keeps the
  design off the wheel-hop invariant frequency, ~10.5 Hz, where no force between body and wheel
  changes the body acceleration); vertical and lateral suspension travel / ``travel_limit`` and
  tyre deflection / ``tire_limit`` (paper A's 0.1 m and 0.02 m); each force / ``force_scale``.

  ``force_scale`` is 100 N rather than paper A's 2000 N limit: H-infinity bounds the response per
  unit road velocity, and a class-D road at 60 km/h has ~0.56 m/s rms road velocity, so with
  force / 2000 N the design asks for far more than 2000 N. Measured on wu2014, class D/A, 60 km/h,
  20 s: with force / 2000 N the forces are clipped 75-85 % of the time and body pitch acceleration
  triples; with 100 N, 0 % and every acceleration channel at or below passive but heave.
* measurements (16): suspension extension velocities (vertical, lateral) and body-point
  velocities at the four corners (vertical, lateral) [m/s], each with noise ``noise``; with
  ``measure_travel`` also the eight suspension travels relative to the quasi-static equilibrium
  on the road [m] (24 in all).

What it achieves (measured on wu2014, class D/A road, 60 km/h, 20 s, seed 1, against passive):
seat acceleration std x0.71, body lateral x0.76-0.81, roll x0.91-0.92, yaw x0.62-0.66, pitch
x0.99-1.00, heave x1.01-1.03 (comfort low-pass corners 3-8 Hz; with travel measurements heave
x1.012 and a 10x slower synthesis). An H-infinity design bounds the worst frequency, which for
heave is the wheel-hop invariant point (~10.5 Hz), where no force between body and wheel
changes the body acceleration; it does not minimise the rms, so the heave std is not lowered.
The LQR (a quadratic cost) does lower it (x0.95).

Every design is verified by :func:`chassiskit.ride.control.hinf.synthesize_hinf`, then cut to
the lowest order that stays verified (:func:`chassiskit.ride.control.hinf.reduce_verified`), as
the hierarchical scheme's local designs are.
"""

from __future__ import annotations

import functools
import time

import numpy as np

from ...vehicle import FullCar
from .anti_windup import with_model_gain
from .design_models import fullcar_velocity_model
from .design_source import provider
from .hinf import HinfDesign, discretize_controller, generalized_plant, reduce_verified, synthesize_hinf
from .laws import lti_law
from .options import HinfOptions, actuator_indices

ACC = ("seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc")
VELOCITIES = (tuple(f"susp_vel_{i}" for i in range(1, 5)) + tuple(f"susp_y_vel_{i}" for i in range(1, 5))
              + tuple(f"body_z_vel_{i}" for i in range(1, 5)) + tuple(f"body_y_vel_{i}" for i in range(1, 5)))
#: Travel measurements: the design model's travel is relative to the quasi-static equilibrium on the
#: current road; in the simulation that is the signal ``susp_travel_dyn_i``.
TRAVELS_DESIGN = tuple(f"susp_travel_{i}" for i in range(1, 5)) + tuple(f"susp_y_travel_{i}" for i in range(1, 5))
TRAVELS_SIM = tuple(f"susp_travel_dyn_{i}" for i in range(1, 5)) + tuple(f"susp_y_travel_dyn_{i}" for i in range(1, 5))


def measurements(measure_travel: bool, actuators: str = "all") -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(design-model names, simulation signal names) of the measurement set; with ``vertical``
    actuators the vertical signals only (a car without lateral actuators has no lateral sensors)."""
    keep = (lambda m: "_y_" not in m) if actuators == "vertical" else (lambda m: True)
    vel = tuple(filter(keep, VELOCITIES))
    if measure_travel:
        return vel + tuple(filter(keep, TRAVELS_DESIGN)), vel + tuple(filter(keep, TRAVELS_SIM))
    return vel, vel


def design_measurements(options: dict) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """:func:`measurements` of a design's ``options`` (the ECU signals with ``sensors="ecu"``)."""
    if options.get("sensors") == "ecu":
        meas = ecu_measurements(options.get("actuators", "all"))
        return meas, meas
    return measurements(options.get("measure_travel", HinfOptions.measure_travel), options.get("actuators", "all"))


MEASUREMENTS = measurements(False)[1]


def ecu_physical_plant(car: FullCar, actuators: str = "all"):
    """The physical plant of a design on the ECU sensors (:data:`chassiskit.ride.sensors.SENSOR_SETS`):
    the full car with the road positions as states and the actuators' lag ``f' = 2 pi f_a (u - f)``
    (``actuator_bandwidth_hz``): :func:`.design_models.road_state_model`, as the LQG law's filter.

    Inputs ``vr_1..vr_4, vyr_1..vyr_4`` (road velocities [m/s]) then the commands of ``actuators`` [N];
    outputs :data:`ACC`, the travels and tyre deflections (absolute: what the limits and a travel sensor
    see), then the ECU signals (named ``sensor_<signal>``).

    Raises
    ------
    InputError
        The car has no actuator bandwidth: with ideal actuators an accelerometer reads the command
        itself, a loop the design does not take.
    """
    import control

    from ...errors import InputError
    from .. import fullcar
    from ..sensors import signals
    from .design_models import road_state_model
    from .options import actuator_indices

    if car.actuator_bandwidth_hz is None:
        raise InputError("hinf on the ecu sensors designs with the actuator's lag: give the vehicle's "
                         "actuator_bandwidth_hz", where="sensors")
    used = list(actuator_indices(actuators))
    travel = [f"susp_travel_{i}" for i in range(1, 5)] + [f"susp_y_travel_{i}" for i in range(1, 5)]
    tyre = [f"tire_defl_{i}" for i in range(1, 5)] + [f"tire_y_defl_{i}" for i in range(1, 5)]
    meas = list(signals("ecu", lateral=actuators == "all"))
    A, Bw, Bu, C, _ = road_state_model(car, list(ACC) + travel + tyre + meas, used, car.actuator_bandwidth_hz)
    B = np.hstack([Bw, Bu])
    ins = [f"vr_{i}" for i in range(1, 5)] + [f"vyr_{i}" for i in range(1, 5)] + [fullcar.ACTUATORS[i] for i in used]
    names = list(ACC) + travel + tyre + [f"sensor_{m}" for m in meas]  # names unique: a travel is both
    return control.ss(A, B, C, np.zeros((C.shape[0], B.shape[1])), inputs=ins, outputs=names)


def ecu_measurements(actuators: str = "all") -> tuple[str, ...]:
    """The ECU signals a design on them reads (:func:`chassiskit.ride.sensors.signals`)."""
    from ..sensors import signals

    return signals("ecu", lateral=actuators == "all")


def ecu_plant(car: FullCar, acc_weight=HinfOptions.acc_weight, acc_lowpass_hz=HinfOptions.acc_lowpass_hz,
              travel_limit=HinfOptions.travel_limit, tire_limit=HinfOptions.tire_limit,
              force_scale=HinfOptions.force_scale, lateral_road_scale=HinfOptions.lateral_road_scale,
              actuators="all"):
    """The generalized plant of the centralized design on the ECU sensors with the actuator lag
    (:func:`ecu_physical_plant`): the weights of :func:`centralized_plant`, each sensor's noise its
    documented level (:data:`chassiskit.ride.sensors.NOISE_STD`)."""
    import control

    from ..sensors import noise_std

    P = ecu_physical_plant(car, actuators)
    n_u = P.ninputs - 8
    wc = 2 * np.pi * acc_lowpass_hz
    comfort = control.tf([acc_weight * wc], [1.0, wc]) if acc_lowpass_hz > 0 else acc_weight
    n_perf = len(ACC) + 16
    meas = ecu_measurements(actuators)  # by index: a travel is both a performance output and a sensor
    weights = [comfort] * len(ACC) + [1.0 / travel_limit] * 8 + [1.0 / tire_limit] * 8
    return generalized_plant(P, disturbance_inputs=list(range(8)), control_inputs=list(range(8, 8 + n_u)),
                             performance_outputs=list(range(n_perf)), performance_weights=weights,
                             control_weights=[1.0 / force_scale] * n_u,
                             measurement_outputs=list(range(n_perf, n_perf + len(meas))),
                             sensor_noise=[noise_std(m) for m in meas],
                             disturbance_weights=[1.0] * 4 + [lateral_road_scale] * 4)


def centralized_plant(car: FullCar, acc_weight=HinfOptions.acc_weight, acc_lowpass_hz=HinfOptions.acc_lowpass_hz,
                      travel_limit=HinfOptions.travel_limit, tire_limit=HinfOptions.tire_limit,
                      force_scale=HinfOptions.force_scale, lateral_road_scale=HinfOptions.lateral_road_scale,
                      noise=HinfOptions.noise, measure_travel=HinfOptions.measure_travel, actuators="all",
                      sensors="velocities"):
    """The generalized plant above (inputs ``[w, n, u]``, outputs ``[z, z_u, y]``); its controls
    are the actuators of the set ``actuators`` (:data:`~.options.ACTUATOR_SETS`); with
    ``sensors="ecu"`` the plant of :func:`ecu_plant` (``noise`` and ``measure_travel`` unused)."""
    if sensors == "ecu":
        return ecu_plant(car, acc_weight, acc_lowpass_hz, travel_limit, tire_limit, force_scale, lateral_road_scale,
                         actuators)
    import control
    import numpy as np

    P = fullcar_velocity_model(car)
    wc = 2 * np.pi * acc_lowpass_hz
    comfort = control.tf([acc_weight * wc], [1.0, wc]) if acc_lowpass_hz > 0 else acc_weight
    travel = [f"susp_travel_{i}" for i in range(1, 5)] + [f"susp_y_travel_{i}" for i in range(1, 5)]
    tyre = [f"tire_defl_{i}" for i in range(1, 5)] + [f"tire_y_defl_{i}" for i in range(1, 5)]
    perf = list(ACC) + travel + tyre
    weights = [comfort] * len(ACC) + [1.0 / travel_limit] * 8 + [1.0 / tire_limit] * 8
    used = actuator_indices(actuators)
    return generalized_plant(P, disturbance_inputs=list(P.input_labels[:8]),
                             control_inputs=[P.input_labels[8 + i] for i in used],
                             performance_outputs=perf, performance_weights=weights,
                             control_weights=[1.0 / force_scale] * len(used),
                             measurement_outputs=list(measurements(measure_travel, actuators)[0]),
                             sensor_noise=[noise] * len(measurements(measure_travel, actuators)[0]),
                             disturbance_weights=[1.0] * 4 + [lateral_road_scale] * 4)


def n_controls(options: dict) -> int:
    """The number of controls of the design with ``options`` (its ``actuators``, default all eight)."""
    return len(actuator_indices(options.get("actuators", "all")))


@functools.lru_cache(maxsize=16)
def design_timed(car: FullCar, **options) -> tuple[HinfDesign, float]:
    """The verified centralized design for ``car`` and the seconds its synthesis took (cached)."""
    t0 = time.perf_counter()
    G = centralized_plant(car, **options)
    n_meas = len(design_measurements(options)[0])
    # control.hinfsyn's own result is not compared here (compare_hinfsyn=False): on this plant SB10AD
    # took 3.3 s of the 4.7 s design, to report gamma 9.23 for a closed loop measuring 326 (never the
    # design kept); the quarter-car designs keep the comparison (tests/ride/test_hinf.py). Its trials are
    # decided by the quick Hamiltonian test (the same design as the full search, gamma 28.3924)
    n_con = n_controls(options)
    d = synthesize_hinf(G, n_meas, n_con, name="full car (centralized H-infinity)", gamma_tol=1e-2,
                        stable_controller=True, compare_hinfsyn=False, quick_trials=True)
    # the lowest order that stays verified, as for the hierarchical scheme's local designs: a fair cycle cost
    d = reduce_verified(d, G, n_meas, n_con)
    return d, time.perf_counter() - t0


def design(car: FullCar, designs=None, **options) -> HinfDesign:
    """The verified centralized design for ``car`` (cached per car and options), from the provider
    ``designs`` (:mod:`.design_source`; default: this process's cache)."""
    return provider(designs).centralized(car, **options)[0]


@functools.lru_cache(maxsize=32)
def sampled_design_timed(car: FullCar, period_s: float, latency_s: float = 0.0, **options):
    """The verified centralized design for a control period and latency [s]
    (:func:`chassiskit.ride.control.sampled.design`, in-process cache) and its synthesis seconds."""
    from . import sampled

    t0 = time.perf_counter()
    G = centralized_plant(car, **options)
    n_meas = len(design_measurements(options)[0])
    d = sampled.design(G, n_meas, n_controls(options), period_s, latency_s, name="full car (centralized H-infinity)",
                       gamma_tol=1e-2)
    return d, time.perf_counter() - t0


def law(car: FullCar, period_s: float, design: str = "continuous", latency_s: float = 0.0, designs=None, **options):
    """The centralized controller as a kernel law: designed in continuous time and
    Tustin-discretised at ``period_s`` (``design="continuous"``), or designed for the period and
    ``latency_s`` (``"sampled"``, :mod:`.sampled`). ``designs`` provides the design
    (:mod:`.design_source`; default: this process's cache). ``anti_windup`` (default on): the
    back-calculation at the force limit (:func:`.anti_windup.with_model_gain`)."""
    anti_windup = bool(options.pop("anti_windup", HinfOptions.anti_windup))
    designs = provider(designs)
    if design == "sampled":
        d, seconds = designs.centralized_sampled(car, float(period_s), float(latency_s), **options)
        K = d.controller
        Ad, Bd, Cd, Dd = (np.ascontiguousarray(np.asarray(M, float)) for M in (K.A, K.B, K.C, K.D))
    else:
        d, seconds = designs.centralized(car, **options)
        Ad, Bd, Cd, Dd = discretize_controller(d.controller, period_s)
    sim_names = design_measurements(options)[1]
    out = lti_law("hinf", sim_names, actuator_indices(options.get("actuators", "all")), Ad, Bd, Cd, Dd, period_s)
    out.info.update(gamma=d.gamma_verified, order=d.controller.nstates, synthesis_s=seconds, designs=[("full car", d)],
                    design=design, designed_latency_s=float(latency_s) if design == "sampled" else None)
    return with_model_gain(out, car) if anti_windup else out
