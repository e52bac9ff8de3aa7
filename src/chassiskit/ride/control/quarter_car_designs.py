"""The lower level's quarter-car H-infinity problems: paper-literal, and robust to what the split ignores.

Paper A designs each local controller on its own quarter car, the body mass being the corner's
static share ``m_ci`` (:func:`chassiskit.ride.quartercar.mass_shares`). ``"static_mass_share"`` keeps that
(with the flat comfort weight of :func:`chassiskit.ride.control.hinf.quarter_car_generalized_plant`).
Measured on wu2014 it fails in two ways:

* **no margin for the coupling**: seen from its four attachment points, the rigid body is not
  four masses ``m_ci`` but four modes with *modal corner masses*
  (:func:`modal_corner_masses`): vertically 84 kg (pitch), 195 kg (heave), 532 kg (roll) and
  infinite (warp: the body does not move); laterally 43 kg and 191 kg and twice infinite (I_z =
  615 kg m^2; 28 kg at I_z = 400). The lateral designs on 217 / 148 kg destabilise the 43 kg mode
  (+142 1/s at 20.8 Hz): the paper-literal scheme's closed-loop spectral radius is 1.13.
* **weak weighting**: a flat comfort weight puts the H-infinity worst case at the wheel-hop
  invariant point, where no force between body and wheel acts on the body; the design had a
  37 Hz pole pair damped 0.002 and 9e4 N s/m of gain at 50 Hz.

``"robust"`` (the default) answers both:

* **one design per direction, used at all four corners.** The corner elements are identical,
  so with one controller per direction the closed loop of the rigid body splits exactly into
  quarter cars whose body masses are the modal corner masses (the seat adds a small coupling).
  The design is therefore required to be stable on the quarter car for *every* body mass from
  :data:`ROBUST_MASS_RANGE_KG` to a fixed body (:func:`robust_margin`), which covers every yaw
  inertia, and it is made on a body mass inside that range (:data:`ROBUST`): 300 kg
  vertically, 191 kg laterally (the heave / lateral-translation modal masses; designing on the
  lightest mode instead, 84 / 43 kg, was stable at that mass only and raised body accelerations
  25-50 %).
* **shaped weights**: comfort band-limited (vertical ``4 (s/w1) / ((s/w1 + 1)(s/w2 + 1))``,
  2-12 Hz, around the ISO 2631 Wk region; lateral a 5 Hz low-pass), tyre deflection weighted in
  the wheel-hop band vertically (``360 (s/w3) / ((s/w3 + 1)(s/w4 + 1))``, 6-20 Hz; laterally a flat
  50 / m), travel / 0.1 m, force / 100 N; lateral road scaled by 1/8 (ISO class A against D); all in
  :data:`ROBUST`.
* **measurements** body-point velocity and suspension extension velocity, and vertically the
  suspension travel (weighted below 0.7 Hz: it keeps the travel within its limit at 100-120 km/h).

On the production sensors (``ecu_bandwidth_hz`` given: :func:`robust_plant`) the same recipe is
designed on the corner's body-point and wheel accelerations and its travel (:data:`ECU_MEASUREMENTS`),
with their documented noise and the actuator's first-order lag in the plant
(:func:`ecu_quarter_car_model`), the travel read through a wash-out (:data:`ECU_TRAVEL_WASHOUT_HZ`).

Every design is verified by :func:`chassiskit.ride.control.hinf.synthesize_hinf` with a stable
controller.
"""

from __future__ import annotations

import control
import numpy as np

from ...errors import InputError
from ...vehicle import FullCar
from ..quartercar import QuarterCar
from .hinf import generalized_plant, quarter_car_generalized_plant, quarter_car_road_velocity_model
from .options import LOCAL_DESIGNS  # noqa: F401  (public here too)


def check_local_design(value: str) -> str:
    """``value`` if it is one of :data:`LOCAL_DESIGNS`, else :class:`~chassiskit.errors.InputError`
    (the earlier name ``"paper"`` is refused with the new one)."""
    from .options import HierarchicalOptions, check_value

    return check_value(HierarchicalOptions, "local_design", value, where="local_design")


#: Body masses [kg] over which a robust local design must be stable (plus a fixed body).
ROBUST_MASS_RANGE_KG = (15.0, 5000.0)
#: A design for a control period (:mod:`.sampled`) must be stable from the car's lightest modal
#: corner mass divided by this factor: sampled at 5-40 ms no design of this recipe is stable on a
#: 15 kg body (measured on wu2014, full-order designs: lateral unstable below 37 kg at 5 ms with
#: 5 ms latency, below 37-43 kg at 12 ms, below 57 kg at 40 ms; vertical below 77 kg at 40 ms with
#: 40 ms latency; the car's lightest modes are 43 kg laterally, 84 kg vertically).
SAMPLED_MASS_MARGIN = 1.0


def sampled_mass_range(car: FullCar, direction: str) -> tuple[float, float]:
    """Body masses [kg] a design for a control period must be stable on: from the car's lightest
    modal corner mass / :data:`SAMPLED_MASS_MARGIN` to the top of :data:`ROBUST_MASS_RANGE_KG`."""
    return float(modal_corner_masses(car, direction)[0][0] / SAMPLED_MASS_MARGIN), ROBUST_MASS_RANGE_KG[1]


def band_pass(gain: float, f_lo_hz: float, f_hi_hz: float):
    """``gain (s/w_lo) / ((s/w_lo + 1)(s/w_hi + 1))``: about ``gain`` between the corners [Hz]."""
    wl, wh = 2 * np.pi * f_lo_hz, 2 * np.pi * f_hi_hz
    return control.tf([gain / wl, 0.0], np.polymul([1 / wl, 1.0], [1 / wh, 1.0]))


def low_pass(gain: float, f_hz: float):
    """``gain w / (s + w)`` with ``w = 2 pi f_hz``."""
    w = 2 * np.pi * f_hz
    return control.tf([gain * w], [1.0, w])


#: The robust recipe per direction: design body mass [kg], weights (comfort, travel, tyre, force),
#: road scale, sensor noise [measurement units], measurements. Chosen on wu2014 (class D/A, 30-120
#: km/h, several seeds) with the upper level's gains (:mod:`.body_allocation`). The tyre weight
#: trades road holding against body acceleration (tyre exceed fraction 0.026 at body z 1.02 x
#: passive, 0.022 at 1.05, without the warp gain); the vertical travel weight is a 0.7 Hz low-pass
#: with the travel measured: a flat travel weight, even 4x larger, and velocity measurements alone
#: left the front travel beyond 0.1 m 0.07-0.15 % of the time at 100-120 km/h (centralized: 0).
#: What this recipe leaves (beyond 0.1 m 0.017-0.043 % at 100 km/h on two seeds of five) the end-stop
#: guard of the hierarchical law removes (:mod:`.travel_guard`): no linear weight tried removed it
#: without raising body z at 40 km/h beyond 1.05 x passive or the tyre deflection.
ROBUST = {
    "z": dict(sprung_mass=300.0, comfort=(band_pass, 4.0, 2.0, 12.0), travel=(low_pass, 200.0, 0.7),
              tyre=(band_pass, 360.0, 6.0, 20.0), force=1.0 / 100.0, road_scale=1.0, noise=1e-3,
              measurements=("susp_travel", "body_vel", "susp_vel")),
    "y": dict(sprung_mass=191.0, comfort=(low_pass, 3.0, 5.0), travel=10.0, tyre=50.0,
              force=1.0 / 100.0, road_scale=0.125, noise=1e-3, measurements=("body_vel", "susp_vel")),
}


#: Design body masses [kg] of a robust design for a control period per direction, in the order
#: tried: the recipe's own (:data:`ROBUST`) first; a heavier one only when no design on the lighter
#: one passes the body-mass check under any gain of the upper level's ladder
#: (:data:`chassiskit.ride.control.hierarchical.WARP_GAINS`, ``YAW_GAINS``). Measured on wu2014 at
#: 1 ms: at comfort x3 every vertical design on 300 kg, at every gamma from the optimum to 5x it,
#: leaves a body of 3000-5000 kg on its spring slowly unstable (``|z|`` 1.00005, +0.05 1/s at 5000 kg):
#: its low-frequency force on the extension velocity (+4780 N s/m) outweighs the passive damper
#: (1300) and its own sky-hook term (-1330 on the body velocity), so a body heavy enough to move at
#: that frequency is undamped; designed on 500 kg the check passes under every warp gain (worst
#: -0.12 1/s). Laterally at x4 the same on 191 kg (+0.02 1/s), passed on 300 kg (-0.40 1/s). A
#: heavier design body leaves the controller less room to cancel the damper.
SAMPLED_DESIGN_MASSES_KG = {"z": (300.0, 500.0, 800.0, 1200.0, 2000.0), "y": (191.0, 300.0, 500.0, 800.0)}


def _weight(spec):
    return spec[0](*spec[1:]) if isinstance(spec, tuple) else spec


def robust_plant(qc: QuarterCar, comfort_scale: float = 1.0, ecu_bandwidth_hz: float | None = None) -> control.StateSpace:
    """The robust generalized plant of the design quarter car ``qc``
    (:func:`chassiskit.ride.control.hierarchical.design_quarter_car`: a corner's own body share is
    not used, see the module; its body mass is the design mass, :data:`ROBUST`'s unless a fallback of
    :data:`SAMPLED_DESIGN_MASSES_KG`), its comfort weight times ``comfort_scale`` (the weight a Pareto front sweeps).

    Inputs ``[road_vel, noise..., force]``; outputs ``[z_body_acc, z_susp_travel, z_tire_defl,
    z_force, y...]`` with one measurement and noise per entry of ``ROBUST[direction]["measurements"]``;
    ``n_meas`` = their number, ``n_con=1``.

    With ``ecu_bandwidth_hz`` [Hz] the design on the corner's production sensors
    (:data:`ECU_MEASUREMENTS`, each with its documented noise, :data:`chassiskit.ride.sensors.NOISE_STD`)
    with the actuator's lag inside (:func:`ecu_quarter_car_model`); the weights are the same.
    """
    r = ROBUST[qc.direction]
    if ecu_bandwidth_hz is None:
        phys = quarter_car_road_velocity_model(qc.sprung_mass, qc.unsprung_mass, qc.susp_stiffness, qc.susp_damping,
                                               qc.tire_stiffness)
        meas, noise = list(r["measurements"]), [r["noise"]] * len(r["measurements"])
    else:
        phys = ecu_quarter_car_model(qc.sprung_mass, qc.unsprung_mass, qc.susp_stiffness, qc.susp_damping,
                                     qc.tire_stiffness, ecu_bandwidth_hz)
        meas = [f"sensor_{k}" for k in ECU_MEASUREMENTS[qc.direction]]
        noise = [ecu_noise_std(k) for k in ECU_MEASUREMENTS[qc.direction]]
    return generalized_plant(phys, disturbance_inputs=["road_vel"], control_inputs=["force"],
                             performance_outputs=["body_acc", "susp_travel", "tire_defl"],
                             performance_weights=[comfort_scale * _weight(r["comfort"]), _weight(r["travel"]),
                                                  _weight(r["tyre"])],
                             control_weights=[r["force"]], measurement_outputs=meas,
                             sensor_noise=noise, disturbance_weights=[r["road_scale"]])


#: What a local design on the production sensors measures at its corner, in its input order
#: (:data:`chassiskit.ride.sensors.SENSOR_SETS` ``ecu``): vertically the body-point and wheel
#: accelerations [m/s^2] and the travel [m]; laterally the body-point acceleration and the travel
#: (the set has no lateral wheel accelerometer).
ECU_MEASUREMENTS = {"z": ("body_acc", "wheel_acc", "susp_travel"), "y": ("body_acc", "susp_travel")}
#: The full-car signal of each :data:`ECU_MEASUREMENTS` kind at corner ``i``.
ECU_SIGNALS = {"z": {"body_acc": "body_z_acc_{i}", "wheel_acc": "wheel_z_acc_{i}", "susp_travel": "susp_travel_{i}"},
               "y": {"body_acc": "body_y_acc_{i}", "susp_travel": "susp_y_travel_{i}"}}


def ecu_noise_std(kind: str) -> float:
    """The noise standard deviation [the signal's unit] of an :data:`ECU_MEASUREMENTS` kind."""
    from ..sensors import NOISE_STD

    return NOISE_STD["travel"] if kind == "susp_travel" else NOISE_STD["acceleration"]


#: Corner [Hz] of the first-order wash-out ``s / (s + w_h)`` through which a local design on the
#: production sensors reads the travel (:func:`with_travel_washout`). A quarter car's travel has no
#: static part, so a design on the raw reading is free to put a static gain on it, and did: +28.7 kN/m
#: on the sedan of docs/vehicle.md, a negative spring as stiff as the car's own, which would hold a
#: force against any change of load or ride height (570 N for 20 mm). The wash-out makes that gain
#: zero; its corner is below the body modes (1-1.5 Hz). Measured on that sedan (10 Hz actuator, class
#: C, 90 km/h, 20 s, upper level off) it costs little: body a_w 0.934 against 0.931 x passive, seat
#: 0.768 against 0.764, tyre deflection 0.951 against 0.958.
ECU_TRAVEL_WASHOUT_HZ = 0.1

#: States, inputs and outputs of :func:`ecu_quarter_car_model`.
ECU_QC_STATES = ("susp_travel", "body_vel", "tire_defl", "wheel_vel", "force", "travel_low_pass")
ECU_QC_OUTPUTS = ("body_acc", "susp_travel", "tire_defl", "sensor_body_acc", "sensor_wheel_acc", "sensor_susp_travel")


def ecu_quarter_car_model(sprung_mass: float, unsprung_mass: float, susp_stiffness: float, susp_damping: float,
                          tire_stiffness: float, bandwidth_hz: float,
                          travel_washout_hz: float | None = ECU_TRAVEL_WASHOUT_HZ) -> control.StateSpace:
    """The quarter car of :func:`~chassiskit.ride.control.generalized_plants.quarter_car_road_velocity_model`
    [kg, N/m, N s/m] with its actuator's lag ``f' = 2 pi f_a (u - f)`` (``bandwidth_hz`` = ``f_a`` [Hz]):
    the force is a state, so the accelerometers read it without feedthrough (as
    :func:`chassiskit.ride.control.centralized.ecu_physical_plant` does for the full car).

    States :data:`ECU_QC_STATES` [m, m/s, m, m/s, N, m]; inputs ``road_vel`` [m/s], ``force`` (the
    command) [N]; outputs :data:`ECU_QC_OUTPUTS`: the body acceleration [m/s^2], travel and tyre
    deflection [m] (performance), then what the controller reads: body and wheel acceleration
    [m/s^2] and the travel [m] through the wash-out ``s / (s + w_h)``, ``w_h = 2 pi travel_washout_hz``
    (state ``travel_low_pass``, ``x_h' = w_h (x - x_h)``, read ``x - x_h``; ``None``: the raw travel,
    the state then unobservable and stable). A travel sensor reads the model's travel: on a quarter car
    the quasi-static travel on any road height is zero.
    """
    if not (np.isfinite(bandwidth_hz) and bandwidth_hz > 0):
        raise InputError(f"must be finite and > 0, got {bandwidth_hz!r}", where="actuator_bandwidth_hz")
    P = quarter_car_road_velocity_model(sprung_mass, unsprung_mass, susp_stiffness, susp_damping, tire_stiffness)
    A0, B0 = np.asarray(P.A), np.asarray(P.B)
    wa = 2.0 * np.pi * float(bandwidth_hz)
    wh = 2.0 * np.pi * (ECU_TRAVEL_WASHOUT_HZ if travel_washout_hz is None else float(travel_washout_hz))
    A = np.zeros((6, 6))
    A[:4, :4] = A0
    A[:4, 4] = B0[:, 1]
    A[4, 4] = -wa
    A[5, 0], A[5, 5] = wh, -wh
    B = np.zeros((6, 2))
    B[:4, 0] = B0[:, 0]
    B[4, 1] = wa
    travel, tyre = np.eye(6)[0], np.eye(6)[2]
    read = travel - (0.0 if travel_washout_hz is None else 1.0) * np.eye(6)[5]
    C = np.array([A[1], travel, tyre, A[1], A[3], read])
    return control.ss(A, B, C, np.zeros((6, 2)), states=list(ECU_QC_STATES), inputs=["road_vel", "force"],
                      outputs=list(ECU_QC_OUTPUTS))


def with_travel_washout(controller: control.StateSpace, direction: str,
                        travel_washout_hz: float = ECU_TRAVEL_WASHOUT_HZ) -> control.StateSpace:
    """``controller`` (a design on :func:`ecu_quarter_car_model`'s washed-out travel) preceded by the
    wash-out, so that it reads the raw sensors of :data:`ECU_MEASUREMENTS` in their order: one more
    state, first. A discrete controller (``dt`` its period, a design for the period on the sampled
    plant with the continuous wash-out inside) gets the wash-out's Tustin image: its corner is far below
    the Nyquist frequency of any control period, where the two agree."""
    kinds = ECU_MEASUREMENTS[direction]
    n = len(kinds)
    j = kinds.index("susp_travel")
    wh = 2.0 * np.pi * float(travel_washout_hz)
    Bw = np.zeros((1, n))
    Bw[0, j] = wh
    Cw = np.zeros((n, 1))
    Cw[j, 0] = -1.0
    W = control.ss([[-wh]], Bw, Cw, np.eye(n))
    if controller.isdtime(strict=True):
        W = control.sample_system(W, controller.dt, method="bilinear")
    Ak, Bk, Ck, Dk = (np.asarray(M, float) for M in (controller.A, controller.B, controller.C, controller.D))
    Aw, Bw, Cw, Dw = (np.asarray(M, float) for M in (W.A, W.B, W.C, W.D))
    nk = Ak.shape[0]
    A = np.block([[Aw, np.zeros((1, nk))], [Bk @ Cw, Ak]])
    B = np.vstack([Bw, Bk @ Dw])
    C = np.hstack([Dk @ Cw, Ck])
    return control.ss(A, B, C, Dk @ Dw, controller.dt)


def plant(qc: QuarterCar, local_design: str = "robust", body_acc_weight=0.6, comfort_scale: float = 1.0,
          ecu_bandwidth_hz: float | None = None) -> control.StateSpace:
    """The generalized plant of one local controller; ``body_acc_weight`` applies to
    ``"static_mass_share"`` only, ``comfort_scale`` and ``ecu_bandwidth_hz`` (the design on the
    production sensors with the actuator's lag, :func:`robust_plant`) to ``"robust"`` only."""
    if not (np.isfinite(comfort_scale) and comfort_scale > 0):
        raise InputError(f"must be finite and > 0, got {comfort_scale!r}", where="comfort_scale")
    if check_local_design(local_design) == "robust":
        return robust_plant(qc, comfort_scale, ecu_bandwidth_hz)
    if ecu_bandwidth_hz is not None:
        raise InputError("the local designs on the ecu sensors are robust designs; local_design static_mass_share "
                         "reads its own signals", where="local_design")
    return quarter_car_generalized_plant(qc.sprung_mass, qc.unsprung_mass, qc.susp_stiffness, qc.susp_damping,
                                         qc.tire_stiffness, body_acc_weight=body_acc_weight)


def measurement_kinds(local_design: str, direction: str, ecu: bool = False) -> tuple[str, ...]:
    """What the controller of ``local_design`` in ``direction`` measures, in its input order (``ecu``:
    on the production sensors, :data:`ECU_MEASUREMENTS`)."""
    if ecu:
        return ECU_MEASUREMENTS[direction]
    return tuple(ROBUST[direction]["measurements"]) if local_design == "robust" else ("susp_travel", "body_vel")


def modal_corner_masses(car: FullCar, direction: str) -> tuple[np.ndarray, np.ndarray]:
    """Modal corner masses [kg] of the rigid body seen from its four attachment points, and the modes.

    ``G = J M^-1 J^T`` (4 x 4) maps corner forces to corner body-point accelerations (``J`` the
    corner rows of :func:`chassiskit.ride.control.reference.corner_jacobians`, ``M`` the body's
    mass and inertias); its eigenvalues ``lambda_k`` give masses ``1 / lambda_k`` (``inf`` for a
    force pattern that moves no body DOF: warp). Ascending mass; columns of the second array are
    the corner patterns.
    """
    from .reference import corner_jacobians

    Jz, Jy = corner_jacobians(car)
    J = Jz if direction == "z" else Jy
    M = np.diag([car.sprung_mass, car.sprung_mass, car.pitch_inertia, car.roll_inertia, car.yaw_inertia])
    G = J @ np.linalg.solve(M, J.T)
    lam, V = np.linalg.eigh(G)
    tiny = 1e-9 * lam.max()
    with np.errstate(divide="ignore"):
        mass = np.where(lam > tiny, 1.0 / np.where(lam > tiny, lam, 1.0), np.inf)
    order = np.argsort(mass)
    return mass[order], V[:, order]


def _loop_matrices(qc: QuarterCar, sprung_mass: float, local_design: str = "robust", ecu_bandwidth_hz=None):
    """Continuous ``(A, B2, C2)`` of ``qc``'s quarter car with body mass ``sprung_mass`` (``inf``: body
    fixed) from the force (with ``ecu_bandwidth_hz``: the command, through the actuator's lag) to the
    local controller's measurements."""
    ecu = ecu_bandwidth_hz is not None
    kinds = measurement_kinds(local_design, qc.direction, ecu)
    if np.isfinite(sprung_mass):
        if ecu:
            P = ecu_quarter_car_model(sprung_mass, qc.unsprung_mass, qc.susp_stiffness, qc.susp_damping,
                                      qc.tire_stiffness, ecu_bandwidth_hz)
            kinds = [f"sensor_{k}" for k in kinds]
        else:
            P = quarter_car_road_velocity_model(sprung_mass, qc.unsprung_mass, qc.susp_stiffness, qc.susp_damping,
                                                qc.tire_stiffness)
        idx = [list(P.output_labels).index(k) for k in kinds]
        return np.asarray(P.A), np.asarray(P.B)[:, 1:2], np.asarray(P.C)[idx]
    # states: tyre deflection, wheel velocity; the travel's dynamic part is then minus the tyre
    # deflection (travel + tyre deflection = body minus road, constant with the body fixed)
    k, c, kt, mu = qc.susp_stiffness, qc.susp_damping, qc.tire_stiffness, qc.unsprung_mass
    A = np.array([[0.0, 1.0], [-(k + kt) / mu, -c / mu]])
    B2 = np.array([[0.0], [-1.0 / mu]])
    if not ecu:
        rows = {"susp_travel": [-1.0, 0.0], "body_vel": [0.0, 0.0], "susp_vel": [0.0, -1.0]}
        return A, B2, np.array([rows[k] for k in kinds])
    # the force a state behind the lag, then the travel's wash-out: [tyre deflection, wheel velocity, force, x_h]
    wa, wh = 2.0 * np.pi * float(ecu_bandwidth_hz), 2.0 * np.pi * ECU_TRAVEL_WASHOUT_HZ
    A = np.block([[A, B2, np.zeros((2, 1))], [np.zeros((1, 2)), -wa * np.ones((1, 1)), np.zeros((1, 1))],
                  [np.array([[-wh, 0.0, 0.0, -wh]])]])
    rows = {"body_acc": [0.0, 0.0, 0.0, 0.0], "wheel_acc": list(A[1]), "susp_travel": [-1.0, 0.0, 0.0, -1.0]}
    return A, np.array([[0.0], [0.0], [wa], [0.0]]), np.array([rows[k] for k in kinds])


def quarter_car_poles(controller: control.StateSpace, qc: QuarterCar, sprung_mass: float, local_design: str = "robust",
                      gain: float = 1.0, latency_s: float = 0.0, ecu_bandwidth_hz: float | None = None) -> np.ndarray:
    """Poles of ``qc``'s quarter car with body mass ``sprung_mass`` (``inf``: body fixed) under
    ``gain * controller``: [1/s] for a continuous controller; for a discrete one (period
    ``controller.dt``, commands ``latency_s`` late) the eigenvalues ``z`` of the sampled loop
    (:func:`chassiskit.ride.control.sampled.zoh_plant`).

    A fixed body leaves the wheel on its spring, damper and tyre in parallel (body velocity 0):
    the warp mode of :mod:`.body_allocation`. ``ecu_bandwidth_hz``: a design on the production
    sensors with that actuator lag (:func:`robust_plant`).
    """
    A, B2, C2 = _loop_matrices(qc, sprung_mass, local_design, ecu_bandwidth_hz)
    if controller.isdtime(strict=True):
        from .sampled import zoh_plant

        n = A.shape[0]
        Gd = zoh_plant(control.ss(A, np.hstack([np.zeros((n, 1)), B2]), C2, np.zeros((C2.shape[0], 2))),
                       float(controller.dt), 1, float(latency_s))
        A, B2, C2 = np.asarray(Gd.A), np.asarray(Gd.B)[:, 1:2], np.asarray(Gd.C)
    Ak, Bk, Ck, Dk = (np.asarray(M, float) for M in (controller.A, controller.B, controller.C, controller.D))
    Ck, Dk = gain * Ck, gain * Dk
    return np.linalg.eigvals(np.block([[A + B2 @ Dk @ C2, B2 @ Ck], [Bk @ C2, Ak]]))


def robust_margin(controller: control.StateSpace, qc: QuarterCar, local_design: str = "robust", warp_gain: float = 1.0,
                  mode_gains=(1.0,), n: int = 60, latency_s: float = 0.0, mass_range_kg=ROBUST_MASS_RANGE_KG,
                  light_gain=None, ecu_bandwidth_hz: float | None = None) -> float:
    """Largest real part [1/s] of the quarter-car poles over body masses in ``mass_range_kg``
    (default :data:`ROBUST_MASS_RANGE_KG`; log-spaced, ``n``) and a fixed body under each controller gain in ``mode_gains`` (the upper
    level's gains on the body modes, :mod:`.body_allocation`), the fixed body also under
    ``warp_gain`` (its gain on the pattern that moves no body DOF); < 0: stable for all. For a
    discrete controller the sampled loop's ``max log|z| / period`` [1/s] (same sign rule).

    ``light_gain = (mass_kg, gain)``, optional: the masses below ``mass_kg`` are checked under
    ``gain`` instead (the lateral yaw mode under the upper level's ``yaw_gain``: the masses below
    the lateral-translation modal mass are the yaw mode's, for every yaw inertia). ``ecu_bandwidth_hz``:
    a design on the production sensors with that actuator lag."""
    masses = np.r_[np.geomspace(*mass_range_kg, n), np.inf]
    if light_gain is not None:
        masses = np.union1d(masses, [light_gain[0]])  # the split mass itself is checked at gain 1
    # discrete controller: log|z| / period is the continuous real part's counterpart
    growth = ((lambda z: np.log(np.abs(z)).max() / float(controller.dt)) if controller.isdtime(strict=True)
              else (lambda p: p.real.max()))
    poles = lambda m, g: quarter_car_poles(controller, qc, m, local_design, g, latency_s, ecu_bandwidth_hz)
    gains = lambda m: (light_gain[1],) if light_gain is not None and m < light_gain[0] else mode_gains
    worst = max(growth(poles(m, g)) for m in masses for g in gains(m))
    return float(max(worst, growth(poles(np.inf, warp_gain))))


def quarter_car_h2(controller: control.StateSpace, qc: QuarterCar, sprung_mass: float, gain: float = 1.0,
                   latency_s: float = 0.0, ecu_bandwidth_hz: float | None = None) -> float:
    """Body-acceleration response of ``qc``'s sampled quarter car (body mass ``sprung_mass`` [kg])
    under ``gain`` times the discrete ``controller`` (period ``controller.dt``, commands
    ``latency_s`` late): the discrete H2 norm from the held road velocity to the body acceleration,
    ``sqrt(C X C' + D D')`` with ``X`` the closed loop's controllability Gramian; ``inf`` when the loop
    is unstable. Used to rank gains on one mode (:data:`chassiskit.ride.control.hierarchical.YAW_GAINS`),
    not as a ride figure. ``ecu_bandwidth_hz``: a law on the production sensors with that actuator lag,
    reading the raw sensors (the wash-out in front, :func:`with_travel_washout`)."""
    from .sampled import closed_loop_discrete, zoh_plant

    if ecu_bandwidth_hz is None:
        P = quarter_car_road_velocity_model(sprung_mass, qc.unsprung_mass, qc.susp_stiffness, qc.susp_damping,
                                            qc.tire_stiffness)
        kinds = measurement_kinds("robust", qc.direction)
    else:
        # the controller here is the law's, which reads the raw travel (:func:`with_travel_washout`)
        P = ecu_quarter_car_model(sprung_mass, qc.unsprung_mass, qc.susp_stiffness, qc.susp_damping,
                                  qc.tire_stiffness, ecu_bandwidth_hz, travel_washout_hz=None)
        kinds = [f"sensor_{k}" for k in ECU_MEASUREMENTS[qc.direction]]
    names = list(P.output_labels)
    rows = [names.index("body_acc")] + [names.index(k) for k in kinds]
    Gd = zoh_plant(control.ss(P.A, P.B, np.asarray(P.C)[rows], np.asarray(P.D)[rows]), float(controller.dt), 1,
                   latency_s)
    K = control.ss(controller.A, controller.B, gain * np.asarray(controller.C), gain * np.asarray(controller.D),
                   controller.dt)
    cl = closed_loop_discrete(Gd, K, len(rows) - 1, 1)
    A = np.asarray(cl.A, float)
    if np.abs(np.linalg.eigvals(A)).max() >= 1.0:
        return float("inf")
    B, C, D = np.asarray(cl.B, float)[:, :1], np.asarray(cl.C, float)[:1], np.asarray(cl.D, float)[:1, :1]
    X = control.dlyap(A, B @ B.T)
    return float(np.sqrt((C @ X @ C.T + D @ D.T)[0, 0]))


def sampled_margin(controller: control.StateSpace, qc: QuarterCar, latency_s: float, mass_range_kg,
                   upper_gains=None, ecu_bandwidth_hz: float | None = None) -> float:
    """:func:`robust_margin` of a robust design for a control period over ``mass_range_kg`` under the
    upper level's ``upper_gains = (warp gain, mode gains, light gain)`` (None: all 1)."""
    warp, modes, light = upper_gains if upper_gains is not None else (1.0, (1.0,), None)
    return robust_margin(controller, qc, "robust", warp_gain=warp, mode_gains=tuple(modes), latency_s=latency_s,
                         mass_range_kg=mass_range_kg, light_gain=light, ecu_bandwidth_hz=ecu_bandwidth_hz)


def reduced(design, plant: control.StateSpace, qc: QuarterCar, local_design: str = "robust", gamma_tol: float = 1e-4,
            ecu_bandwidth_hz: float | None = None):
    """``design`` cut to the lowest order that stays verified
    (:func:`chassiskit.ride.control.hinf.reduce_verified`) and stable on the quarter car for every
    body mass (:func:`robust_margin`). On wu2014 the robust vertical design goes from 9 states to 5
    with the norm unchanged to 6 digits: 120 multiply-adds per corner and cycle become 48; the
    lateral one keeps its 5."""
    from .hinf import reduce_verified

    n_meas = len(measurement_kinds(local_design, qc.direction, ecu_bandwidth_hz is not None))
    return reduce_verified(design, plant, n_meas, 1, gamma_tol=gamma_tol,
                           accept=lambda K: robust_margin(K, qc, local_design, ecu_bandwidth_hz=ecu_bandwidth_hz) < 0)
