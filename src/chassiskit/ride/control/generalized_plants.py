"""Generalized plants for H-infinity design: the quarter-car models and the weighting of a physical plant.

:func:`generalized_plant` turns a physical plant (named inputs and outputs) and frequency weights
into the ``[w, u] -> [z, y]`` plant that :func:`chassiskit.ride.control.hinf.synthesize_hinf`
designs on; :func:`quarter_car_road_velocity_model` and :func:`quarter_car_generalized_plant` are
the quarter car's (paper A's local problem); :func:`wheel_hop_invariant_bound` is the closed-form
floor of the body-acceleration norm that no controller can beat (the check of a synthesis).

Conventions (python-control's ``hinfsyn``): plant inputs ``[w, u]`` (disturbances, then controls),
outputs ``[z, y]`` (performance, then measurements). Split from :mod:`.hinf` (which re-exports
these names) so that the synthesis module holds synthesis and verification only.
"""

from __future__ import annotations

from typing import Sequence

import control
import numpy as np

from ... import defaults
from ...errors import InputError

# --------------------------------------------------------------------------------------------
# Small state-space algebra on (A, B, C, D) tuples; explicit so the state order is known.

def ss_arrays(sys) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C, D)`` of a state-space system as float arrays."""
    return tuple(np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))


def _blockdiag(systems):
    """Block-diagonal (appended) system of (A, B, C, D) tuples."""
    from scipy.linalg import block_diag

    A = block_diag(*[s[0] for s in systems]) if systems else np.zeros((0, 0))
    B = block_diag(*[s[1] for s in systems])
    C = block_diag(*[s[2] for s in systems])
    D = block_diag(*[s[3] for s in systems])
    n = sum(s[0].shape[0] for s in systems)
    m = sum(s[1].shape[1] for s in systems)
    p = sum(s[2].shape[0] for s in systems)
    return (A.reshape(n, n), B.reshape(n, m), C.reshape(p, n), D.reshape(p, m))


def _series(first, second):
    """``second(first(u))``; states ordered [first, second]."""
    A1, B1, C1, D1 = first
    A2, B2, C2, D2 = second
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.block([[A1, np.zeros((n1, n2))], [B2 @ C1, A2]])
    B = np.vstack([B1, B2 @ D1])
    C = np.hstack([D2 @ C1, C2])
    return A, B, C, D2 @ D1


def _weight(w, where: str):
    """A SISO weight (number or stable continuous-time LTI) as an (A, B, C, D) tuple."""
    if isinstance(w, (int, float, np.floating, np.integer)) and not isinstance(w, bool):
        if not np.isfinite(w):
            raise InputError(f"weight must be finite, got {w!r}", where)
        return (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[float(w)]]))
    if isinstance(w, (control.StateSpace, control.TransferFunction)):
        s = control.ss(w)
        if s.ninputs != 1 or s.noutputs != 1:
            raise InputError(f"weight must be SISO, got {s.noutputs}x{s.ninputs}", where)
        if not s.isctime():
            raise InputError("weight must be continuous-time", where)
        A = np.asarray(s.A, dtype=float)
        if A.size and np.max(np.linalg.eigvals(A).real) >= 0:
            raise InputError("weight must be stable (all poles with negative real part)", where)
        return ss_arrays(s)
    raise InputError(f"weight must be a number or a SISO control.StateSpace/TransferFunction, "
                     f"got {type(w).__name__}", where)


def _weight_gain(w, omega: float) -> float:
    """|W(j omega)| of a weight given as a number or SISO LTI."""
    A, B, C, D = _weight(w, "weight")
    if A.shape[0] == 0:
        return abs(float(D[0, 0]))
    G = C @ np.linalg.solve(1j * omega * np.eye(A.shape[0]) - A, B) + D
    return float(abs(G[0, 0]))


def _resolve(items, labels: Sequence[str], kind: str, where: str) -> list[int]:
    """Indices of signals given by index or by name."""
    out = []
    for it in items:
        if isinstance(it, str):
            if it not in labels:
                raise InputError(f"no {kind} named {it!r}; {kind}s are {list(labels)}", where)
            out.append(list(labels).index(it))
        elif isinstance(it, (int, np.integer)) and not isinstance(it, bool):
            if not 0 <= it < len(labels):
                raise InputError(f"{kind} index {it} out of range 0..{len(labels) - 1}", where)
            out.append(int(it))
        else:
            raise InputError(f"{kind} must be given by index or name, got {it!r}", where)
    if len(set(out)) != len(out):
        raise InputError(f"{kind}s listed twice: {list(items)}", where)
    return out


# --------------------------------------------------------------------------------------------
# Plants

#: States, inputs and outputs of :func:`quarter_car_road_velocity_model`.
QC_VELOCITY_STATES = ("susp_travel", "body_vel", "tire_defl", "wheel_vel")
QC_VELOCITY_INPUTS = ("road_vel", "force")
QC_VELOCITY_OUTPUTS = ("body_acc", "susp_travel", "tire_defl", "body_vel", "susp_vel")


def quarter_car_road_velocity_model(sprung_mass: float, unsprung_mass: float,
                                    susp_stiffness: float, susp_damping: float,
                                    tire_stiffness: float) -> control.StateSpace:
    """Vertical 2-DOF quarter car driven by road velocity, in deflection coordinates.

    Body ``m_s`` over wheel ``m_u`` through spring ``k_s`` and damper ``c_s``; tyre spring
    ``k_t`` (no tyre damping) to the road ``z_r``; actuator force ``f`` between body and wheel,
    pushing the body up and the wheel down (:mod:`chassiskit.conventions`). The states are
    deflections and velocities, so the road enters as its velocity ``dz_r/dt``: this is the
    form whose disturbance has a flat (ISO 8608 class) spectrum and in which no state is an
    uncontrollable integrator, as H-infinity synthesis needs. (The displacement-input model
    of :mod:`chassiskit.ride.quartercar` has the road *position* as input.)

    Parameters
    ----------
    sprung_mass : float
        Body mass share ``m_s`` [kg].
    unsprung_mass : float
        Wheel mass ``m_u`` [kg].
    susp_stiffness : float
        Suspension spring ``k_s`` [N/m].
    susp_damping : float
        Suspension damper ``c_s`` [N s/m], ``>= 0``.
    tire_stiffness : float
        Tyre spring ``k_t`` [N/m].

    Returns
    -------
    control.StateSpace
        States :data:`QC_VELOCITY_STATES` = (``z_s - z_u`` [m], ``dz_s/dt`` [m/s],
        ``z_u - z_r`` [m], ``dz_u/dt`` [m/s]); inputs :data:`QC_VELOCITY_INPUTS` = (road
        velocity [m/s], actuator force [N]); outputs :data:`QC_VELOCITY_OUTPUTS` = (body
        acceleration [m/s^2], suspension travel ``z_s - z_u`` [m], tyre deflection
        ``z_u - z_r`` [m], body velocity [m/s], suspension extension velocity
        ``dz_s/dt - dz_u/dt`` [m/s]).
    """
    values = dict(sprung_mass=sprung_mass, unsprung_mass=unsprung_mass,
                  susp_stiffness=susp_stiffness, susp_damping=susp_damping,
                  tire_stiffness=tire_stiffness)
    for key, v in values.items():
        ok = np.isfinite(v) and (v >= 0 if key == "susp_damping" else v > 0)
        if not ok:
            raise InputError(f"must be finite and {'>= 0' if key == 'susp_damping' else '> 0'}, "
                             f"got {v!r}", f"argument '{key}'")
    ms, mu, k, c, kt = (float(v) for v in values.values())
    A = np.array([
        [0.0, 1.0, 0.0, -1.0],
        [-k / ms, -c / ms, 0.0, c / ms],
        [0.0, 0.0, 0.0, 1.0],
        [k / mu, c / mu, -kt / mu, -c / mu],
    ])
    B = np.array([[0.0, 0.0], [0.0, 1.0 / ms], [-1.0, 0.0], [0.0, -1.0 / mu]])
    C = np.array([A[1], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, -1.0]])
    D = np.array([B[1], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    return control.ss(A, B, C, D, states=list(QC_VELOCITY_STATES), inputs=list(QC_VELOCITY_INPUTS),
                      outputs=list(QC_VELOCITY_OUTPUTS))


def generalized_plant(physical: control.StateSpace, *,
                      disturbance_inputs: Sequence[int | str],
                      control_inputs: Sequence[int | str],
                      performance_outputs: Sequence[int | str],
                      performance_weights: Sequence,
                      control_weights: Sequence,
                      measurement_outputs: Sequence[int | str],
                      sensor_noise: Sequence[float],
                      disturbance_weights: Sequence | None = None) -> control.StateSpace:
    """Assemble a weighted generalized plant from a physical plant.

    ::

        z_i = W_z,i * y_phys[performance_outputs[i]]     (performance)
        z_u,j = W_u,j * u_j                              (control effort)
        y_k = y_phys[measurement_outputs[k]] + noise_k * n_k
        w_phys = W_d * w                                 (disturbance shaping)

    Parameters
    ----------
    physical : control.StateSpace
        Continuous-time physical plant; its inputs include the disturbances and the controls.
    disturbance_inputs, control_inputs : sequence of int or str
        Physical inputs that are disturbances ``w`` and controls ``u`` (index or name).
    performance_outputs : sequence of int or str
        Physical outputs penalised in ``z``.
    performance_weights : sequence
        One weight per performance output: a number or a stable SISO LTI [1 / output unit,
        so that ``z`` is dimensionless, e.g. ``1 / 0.1`` for a 0.1 m travel limit].
    control_weights : sequence
        One weight per control input, number or stable SISO LTI [1 / control unit]; they make
        ``D12`` full column rank, which the synthesis needs.
    measurement_outputs : sequence of int or str
        Physical outputs the controller measures (their physical units, unweighted).
    sensor_noise : sequence of float
        Noise scale of each measurement [measurement unit per unit noise input], ``> 0``;
        makes ``D21`` full row rank.
    disturbance_weights : sequence, optional
        One shaping weight per disturbance [physical disturbance unit per unit ``w``];
        default 1.

    Returns
    -------
    control.StateSpace
        Inputs ``[w (disturbances), n (sensor noise), u (controls)]``, outputs
        ``[z (performance), z_u (control effort), y (measurements)]``, with signal names;
        use ``n_meas = len(measurement_outputs)`` and ``n_con = len(control_inputs)``.
        States: the physical plant's, then the disturbance weights', then the output weights'.
    """
    if not isinstance(physical, control.StateSpace) or not physical.isctime():
        raise InputError("must be a continuous-time control.StateSpace", "argument 'physical'")
    ins, outs = list(physical.input_labels), list(physical.output_labels)
    iw = _resolve(disturbance_inputs, ins, "input", "argument 'disturbance_inputs'")
    iu = _resolve(control_inputs, ins, "input", "argument 'control_inputs'")
    iz = _resolve(performance_outputs, outs, "output", "argument 'performance_outputs'")
    iy = _resolve(measurement_outputs, outs, "output", "argument 'measurement_outputs'")
    if set(iw) & set(iu):
        raise InputError("an input is both a disturbance and a control", "argument 'control_inputs'")
    if not iw or not iu or not iz or not iy:
        raise InputError("need at least one disturbance, control, performance output and "
                         "measurement", "argument 'physical'")
    if len(performance_weights) != len(iz):
        raise InputError(f"{len(performance_weights)} weights for {len(iz)} performance outputs",
                         "argument 'performance_weights'")
    if len(control_weights) != len(iu):
        raise InputError(f"{len(control_weights)} weights for {len(iu)} controls",
                         "argument 'control_weights'")
    noise = np.asarray(sensor_noise, dtype=float).ravel()
    if noise.shape != (len(iy),) or not np.all(np.isfinite(noise)) or np.any(noise <= 0):
        raise InputError(f"need {len(iy)} finite noise scales > 0, got {list(sensor_noise)}",
                         "argument 'sensor_noise'")
    if disturbance_weights is None:
        disturbance_weights = [1.0] * len(iw)
    if len(disturbance_weights) != len(iw):
        raise InputError(f"{len(disturbance_weights)} weights for {len(iw)} disturbances",
                         "argument 'disturbance_weights'")

    A, B, C, D = ss_arrays(physical)
    nw, nn, nu, nz, ny = len(iw), len(iy), len(iu), len(iz), len(iy)
    # Unweighted augmented plant: inputs [w, n, u], outputs [z_raw, u, y].
    Ba = np.hstack([B[:, iw], np.zeros((A.shape[0], nn)), B[:, iu]])
    Ca = np.vstack([C[iz], np.zeros((nu, A.shape[0])), C[iy]])
    Da = np.block([
        [D[np.ix_(iz, iw)], np.zeros((nz, nn)), D[np.ix_(iz, iu)]],
        [np.zeros((nu, nw + nn)), np.eye(nu)],
        [D[np.ix_(iy, iw)], np.diag(noise), D[np.ix_(iy, iu)]],
    ])
    unit = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1)))
    w_in = _blockdiag([_weight(w, f"argument 'disturbance_weights', item {i}")
                       for i, w in enumerate(disturbance_weights)] + [unit] * (nn + nu))
    w_out = _blockdiag([_weight(w, f"argument 'performance_weights', item {i}")
                        for i, w in enumerate(performance_weights)]
                       + [_weight(w, f"argument 'control_weights', item {i}")
                          for i, w in enumerate(control_weights)] + [unit] * ny)
    Ap, Bp, Cp, Dp = _series(_series(w_in, (A, Ba, Ca, Da)), w_out)
    # _series orders states [first, second]: reorder to [physical, input weights, output weights].
    n_in, n_ph = w_in[0].shape[0], A.shape[0]
    order = np.r_[n_in:n_in + n_ph, 0:n_in, n_in + n_ph:Ap.shape[0]]
    Ap, Bp, Cp = Ap[np.ix_(order, order)], Bp[order], Cp[:, order]
    inputs = [ins[i] for i in iw] + [f"noise_{outs[i]}" for i in iy] + [ins[i] for i in iu]
    outputs = [f"z_{outs[i]}" for i in iz] + [f"z_{ins[i]}" for i in iu] + [f"y_{outs[i]}" for i in iy]
    return control.ss(Ap, Bp, Cp, Dp, inputs=inputs, outputs=outputs)


def quarter_car_generalized_plant(sprung_mass: float, unsprung_mass: float,
                                  susp_stiffness: float, susp_damping: float,
                                  tire_stiffness: float, *,
                                  body_acc_weight=0.6,
                                  travel_limit: float = 0.1,
                                  tire_defl_limit: float = 0.02,
                                  force_limit: float = defaults.FORCE_LIMIT_N,
                                  sensor_noise: tuple[float, float] = (1e-3, 1e-3)) -> control.StateSpace:
    """Weighted generalized plant of the vertical quarter car for H-infinity synthesis.

    Built by :func:`generalized_plant` from :func:`quarter_car_road_velocity_model`.
    Disturbance: road vertical velocity [m/s]. Performance: body acceleration times
    ``body_acc_weight``, suspension travel / ``travel_limit``, tyre deflection /
    ``tire_defl_limit``, actuator force / ``force_limit``. Measurements: suspension travel [m]
    and body velocity [m/s], each with a sensor-noise input.

    Parameters
    ----------
    sprung_mass, unsprung_mass : float
        ``m_s``, ``m_u`` [kg].
    susp_stiffness : float
        ``k_s`` [N/m].
    susp_damping : float
        ``c_s`` [N s/m].
    tire_stiffness : float
        ``k_t`` [N/m].
    body_acc_weight : float or SISO LTI, optional
        Comfort weight on body acceleration [s^2/m, i.e. per m/s^2]; a frequency-shaped
        weight (for example an ISO 2631 approximation) may be given as an LTI. The default
        0.6 with the paper-A corner gives the invariant-point bound ~8.71 (:func:`wheel_hop_invariant_bound`).
    travel_limit : float, optional
        Suspension travel scale [m] (paper A: 0.1 m).
    tire_defl_limit : float, optional
        Tyre deflection scale [m] (paper A: 0.02 m).
    force_limit : float, optional
        Actuator force scale [N] (paper A: 2000 N).
    sensor_noise : (float, float), optional
        Noise scales of the travel [m] and body-velocity [m/s] measurements.

    Returns
    -------
    control.StateSpace
        Inputs ``[road_vel, noise_susp_travel, noise_body_vel, force]``, outputs
        ``[z_body_acc, z_susp_travel, z_tire_defl, z_force, y_susp_travel, y_body_vel]``;
        synthesise with ``n_meas=2, n_con=1``.
    """
    for key, v in dict(travel_limit=travel_limit, tire_defl_limit=tire_defl_limit,
                       force_limit=force_limit).items():
        if not (np.isfinite(v) and v > 0):
            raise InputError(f"must be finite and > 0, got {v!r}", f"argument '{key}'")
    phys = quarter_car_road_velocity_model(sprung_mass, unsprung_mass, susp_stiffness,
                                           susp_damping, tire_stiffness)
    return generalized_plant(
        phys,
        disturbance_inputs=["road_vel"], control_inputs=["force"],
        performance_outputs=["body_acc", "susp_travel", "tire_defl"],
        performance_weights=[body_acc_weight, 1.0 / travel_limit, 1.0 / tire_defl_limit],
        control_weights=[1.0 / force_limit],
        measurement_outputs=["susp_travel", "body_vel"],
        sensor_noise=sensor_noise,
    )


def wheel_hop_invariant_bound(sprung_mass: float, unsprung_mass: float, tire_stiffness: float,
                              body_acc_weight=0.6) -> tuple[float, float]:
    """Closed-form lower bound on the achievable H-infinity norm of the quarter-car plant.

    The actuator and the suspension act between body and wheel, so they cancel in the sum of
    the two masses' equations: ``m_s s^2 Z_s + (m_u s^2 + k_t) Z_u = k_t Z_r``. At the
    wheel-hop invariant frequency ``w_1 = sqrt(k_t / m_u)`` the wheel term vanishes, so for
    *every* controller that stabilises the loop the body acceleration is
    ``s^2 Z_s = k_t Z_r / m_s``; per unit road velocity ``V_r = s Z_r`` its magnitude is
    ``k_t / (m_s w_1) = sqrt(k_t m_u) / m_s``. That entry sits in the road column of the
    weighted closed loop, so ``||T_zw||_inf >= sigma_max(T_zw(j w_1)) >= |W(j w_1)|
    sqrt(k_t m_u) / m_s``.

    Parameters
    ----------
    sprung_mass, unsprung_mass : float
        ``m_s``, ``m_u`` [kg].
    tire_stiffness : float
        ``k_t`` [N/m].
    body_acc_weight : float or SISO LTI, optional
        The comfort weight ``W`` used in :func:`quarter_car_generalized_plant` [s^2/m].

    Returns
    -------
    bound : float
        Lower bound on the closed-loop norm from road velocity [dimensionless weighted output
        per m/s].
    frequency : float
        ``w_1`` [rad/s].

    Examples
    --------
    >>> bound, w1 = wheel_hop_invariant_bound(182.5, 40.0, 175500.0, 0.6)
    >>> round(bound, 4), round(w1, 3)
    (8.7108, 66.238)
    """
    for key, v in dict(sprung_mass=sprung_mass, unsprung_mass=unsprung_mass,
                       tire_stiffness=tire_stiffness).items():
        if not (np.isfinite(v) and v > 0):
            raise InputError(f"must be finite and > 0, got {v!r}", f"argument '{key}'")
    w1 = float(np.sqrt(tire_stiffness / unsprung_mass))
    gain = _weight_gain(body_acc_weight, w1)
    return gain * float(np.sqrt(tire_stiffness * unsprung_mass)) / sprung_mass, w1
