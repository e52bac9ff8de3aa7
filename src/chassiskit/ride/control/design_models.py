"""Design models for controller synthesis: the full car driven by road VELOCITY, without integrators.

H-infinity synthesis needs a stabilisable, detectable plant. The simulation model of
:mod:`chassiskit.ride.fullcar` takes road displacements; driving it by road velocity would add
eight uncontrollable integrators. Here the positions are measured from the quasi-static
equilibrium on the current road instead: ``xi = q - S r`` with ``S = K^-1 B_r`` (so that
``K S = B_r``). Then ``M q'' = -K xi - C q' + B_u u`` (the road drops out) and ``xi' = q' - S w``
with ``w = dr/dt``: 28 states, road velocity in, no integrators.

Outputs in this model are the *dynamic* parts: a suspension travel or tyre deflection here is
its value minus the quasi-static value the same road would give at rest (``J S r``). That
static part is the car's slow warp on a twisted road; it is what the design model leaves out,
and it is why the simulation (which has it) is the judge of every design.
"""

from __future__ import annotations

import control
import numpy as np

from ...vehicle import FullCar
from .. import fullcar

#: Performance outputs offered by :func:`fullcar_velocity_model` (names of :data:`fullcar.OUTPUTS`
#: plus the lateral deflections).
DESIGN_OUTPUTS = (
    ("seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc")
    + tuple(f"susp_travel_{i}" for i in range(1, 5)) + tuple(f"susp_y_travel_{i}" for i in range(1, 5))
    + tuple(f"tire_defl_{i}" for i in range(1, 5)) + tuple(f"tire_y_defl_{i}" for i in range(1, 5))
    + tuple(f"susp_vel_{i}" for i in range(1, 5)) + tuple(f"susp_y_vel_{i}" for i in range(1, 5))
    + tuple(f"body_z_vel_{i}" for i in range(1, 5)) + tuple(f"body_y_vel_{i}" for i in range(1, 5))
)


def fullcar_velocity_model(car: FullCar) -> control.StateSpace:
    """The 14-DOF car in quasi-static-relative coordinates, driven by road velocity.

    Returns
    -------
    control.StateSpace
        States ``xi_<dof>`` then ``<dof>_dot``; inputs ``vr_1..vr_4, vyr_1..vyr_4`` (road
        velocities [m/s]) then ``fz_1..fy_4`` [N]; outputs :data:`DESIGN_OUTPUTS` [SI].
    """
    so = fullcar.second_order(car)
    n = len(fullcar.DOF)
    S = np.linalg.solve(so.K, so.Br_k)  # quasi-static displacement per road displacement
    Minv = np.linalg.inv(so.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ so.K, -Minv @ so.C]])
    Bw = np.vstack([-S, np.zeros((n, 8))])
    Bu = np.vstack([np.zeros((n, 8)), Minv @ so.Bu])
    B = np.hstack([Bw, Bu])
    I = {d: k for k, d in enumerate(fullcar.DOF)}
    els = {e.name: e for e in so.elements}
    rows_c, rows_d = [], []
    acc = {"seat_z_acc": "zp", "body_z_acc": "zc", "body_y_acc": "yc", "body_pitch_acc": "pitch",
           "body_roll_acc": "roll", "body_yaw_acc": "yaw"}
    z = np.zeros(n)
    for name in DESIGN_OUTPUTS:
        d = np.zeros(16)
        if name in acc:
            k = n + I[acc[name]]
            c, d = A[k], B[k].copy()
        else:
            kind, i = name.rsplit("_", 1)
            J = {"susp_travel": "susp_z", "susp_y_travel": "susp_y", "tire_defl": "tire_z", "tire_y_defl": "tire_y",
                 "susp_vel": "susp_z", "susp_y_vel": "susp_y", "body_z_vel": "susp_z", "body_y_vel": "susp_y"}[kind]
            row = els[f"{J}_{i}"].J.copy()
            if kind.startswith("body"):
                row[I[("zu_" if "z" in kind else "yu_") + i]] = 0.0
            if kind.endswith("vel"):
                c = np.concatenate([z, row])
            else:
                c = np.concatenate([row, z])
        rows_c.append(c)
        rows_d.append(d)
    states = [f"xi_{d}" for d in fullcar.DOF] + [f"{d}_dot" for d in fullcar.DOF]
    inputs = [f"vr_{i}" for i in range(1, 5)] + [f"vyr_{i}" for i in range(1, 5)] + list(fullcar.ACTUATORS)
    return control.ss(A, B, np.array(rows_c), np.array(rows_d), states=states, inputs=inputs, outputs=list(DESIGN_OUTPUTS))


#: The road positions' model of :func:`road_state_model`, ``r' = -w0 r + w``: ``w0`` [rad/s] (0.05 Hz).
#: Below it the modelled road is flat (ISO 8608's ``(n0 / n)^2`` above). Without it the common height
#: of the car and its road would be a state that no accelerometer or travel sensor sees and that never
#: settles: an estimator would have no steady state, a design on those sensors no stabilizing solution.
ROAD_CORNER_RAD_S = 2.0 * np.pi * 0.05


def road_state_model(car: FullCar, signals, used, bandwidth_hz: float | None = None):
    """The full car with the road positions as states, driven by road velocity, for designs on
    sensors that read absolute quantities (a travel sensor, accelerometers).

    States ``[q; q'; r]`` (:func:`chassiskit.ride.fullcar.state_space`'s, then the eight road
    positions, ``r' = -w0 r + w``, :data:`ROAD_CORNER_RAD_S`), and with ``bandwidth_hz`` one
    actuator force per command, ``f' = 2 pi f_a (u - f)``.

    Parameters
    ----------
    car : FullCar
    signals : sequence of str
        The outputs (:meth:`chassiskit.ride.fullcar.StateSpaceModel.signal_rows` names).
    used : sequence of int
        The actuators commanded (indices into :data:`chassiskit.ride.fullcar.ACTUATORS`).
    bandwidth_hz : float, optional
        The actuators' bandwidth [Hz]; ``None``: ideal actuators.

    Returns
    -------
    A, Bw, Bu, C, Du : ndarray
        ``x' = A x + Bw w + Bu u``, ``y = C x + Du u``; ``Du`` zero with the lag (the forces are states).
    """
    model = fullcar.state_space(car)
    used = list(used)
    nx, nr, nu = model.A.shape[0], 8, len(used)
    nf = nu if bandwidth_hz is not None else 0
    n = nx + nr + nf
    A = np.zeros((n, n))
    A[:nx, :nx] = model.A
    A[:nx, nx:nx + nr] = model.B[:, 8:]
    A[nx:nx + nr, nx:nx + nr] = -ROAD_CORNER_RAD_S * np.eye(nr)
    Bw = np.zeros((n, nr))
    Bw[nx:nx + nr] = np.eye(nr)
    Bu = np.zeros((n, nu))
    Cm, Dm = model.signal_rows(list(signals))
    C = np.hstack([Cm, Dm[:, 8:], np.zeros((Cm.shape[0], nf))])
    if bandwidth_hz is None:
        Bu[:nx] = model.B[:, used]
        return A, Bw, Bu, C, Dm[:, used]
    wa = 2.0 * np.pi * bandwidth_hz
    A[:nx, nx + nr:] = model.B[:, used]
    A[nx + nr:, nx + nr:] = -wa * np.eye(nu)
    Bu[nx + nr:] = wa * np.eye(nu)
    C[:, nx + nr:] = Dm[:, used]
    return A, Bw, Bu, C, np.zeros((C.shape[0], nu))
