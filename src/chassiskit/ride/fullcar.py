"""The 14-DOF full-vehicle ride model, assembled from corner geometry, as a named state space.

DOF order ``zc, yc, pitch, roll, yaw, zu_1..zu_4, yu_1..yu_4, zp``; axes, signs and corner
numbering as in :mod:`chassiskit.conventions`.

Every spring and damper is an element between two points; its deflection is a row ``J`` of
the DOFs (plus, for the tyres, a road input), and it contributes ``k J^T J`` to the stiffness
matrix (``c J^T J`` to damping). M, C and K are therefore symmetric by construction. The
printed equations of paper A are NOT used; where the geometry differs from them, the row that
builds the term says which equation it replaces and why.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..conventions import GLOSSARY, STATIC_LOAD_GRAVITY, anti_roll_angle
from ..vehicle import FullCar

DOF = (
    "zc", "yc", "pitch", "roll", "yaw",
    "zu_1", "zu_2", "zu_3", "zu_4",
    "yu_1", "yu_2", "yu_3", "yu_4",
    "zp",
)
#: Unit of each DOF (from :data:`chassiskit.conventions.GLOSSARY`).
DOF_UNITS = tuple(GLOSSARY[d].unit for d in DOF)

ACTUATORS = ("fz_1", "fz_2", "fz_3", "fz_4", "fy_1", "fy_2", "fy_3", "fy_4")
ROAD_INPUTS = ("zr_1", "zr_2", "zr_3", "zr_4", "yr_1", "yr_2", "yr_3", "yr_4")
INPUTS = ACTUATORS + ROAD_INPUTS

OUTPUTS = (
    "seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc",
    "susp_travel_1", "susp_travel_2", "susp_travel_3", "susp_travel_4",
    "tire_defl_1", "tire_defl_2", "tire_defl_3", "tire_defl_4",
    "force_z_1", "force_z_2", "force_z_3", "force_z_4",
    "force_y_1", "force_y_2", "force_y_3", "force_y_4",
)
#: Unit of each output channel (from :data:`chassiskit.conventions.GLOSSARY`, with its meaning).
OUTPUT_UNITS = {n: GLOSSARY[n].unit for n in OUTPUTS}

_I = {name: k for k, name in enumerate(DOF)}


@dataclass(frozen=True)
class Element:
    """One spring/damper: deflection ``J @ q - G @ r`` (r: the 8 road inputs), stiffness, damping."""

    name: str
    J: np.ndarray
    G: np.ndarray
    stiffness: float
    damping: float


def _row(**coefs: float) -> np.ndarray:
    r = np.zeros(len(DOF))
    for name, c in coefs.items():
        r[_I[name]] += c
    return r


def elements(car: FullCar) -> list[Element]:
    """The spring/damper elements of the full car with their deflection rows: 17, and one per
    anti-roll bar of nonzero stiffness.

    Each corner's element takes that corner's own value (:meth:`chassiskit.vehicle.FullCar.corner`);
    the tracks may differ by axle. Deflections (positive = element extended):

    * vertical suspension i: ``zc - x_i*pitch + y_i*roll - zu_i``. Replaces the printed corner
      displacements Eq. 25-28, whose rear corners print ``+l_f*theta`` where the rear arm is
      ``l_r``; and the pitch/roll arms of Eq. 3-4, which contradict Eq. 17-18 (wheels 1,2
      multiplied by ``l_r``; both front wheels at ``l_1``).
    * lateral suspension i: ``yc + x_i*yaw - h*roll - yu_i``. Replaces Eq. 33-36, which add
      ``+-l_1*Phi`` (half-track times roll) to a LATERAL displacement: a roll rotation moves
      a point sideways by its height, not its half-track; ``h = 0`` gives the paper's
      Eq. 15-19, where lateral forces have no roll moment.
    * vertical tyre i: ``zu_i - zr_i``; lateral tyre i: ``yu_i - yr_i`` (no tyre damping).
      The tyre terms replace Eq. 51 and 53, which print ``(k_u + k_m)`` with a minus sign for
      wheels 1-2 and a plus sign for wheels 3-4; one sign for all wheels follows from geometry.
    * seat: ``zp - (zc - l_4*pitch - l_3*roll)``, the seat point at ``x = +l_4, y = -l_3``.
      Replaces Eq. 29, which prints the seat point with all signs reversed.
    * anti-roll bar of an axle (``arb_front``, ``arb_rear``; only when its stiffness is not zero,
      so that a car without bars is assembled exactly as before they existed): the twist
      ``(d_left - d_right) / t`` of :func:`chassiskit.conventions.anti_roll_angle`, ``d`` the
      axle's vertical suspension deflections and ``t`` its track; stiffness ``K`` [N m/rad]
      (energy ``1/2 K theta^2``), no damping.
    """
    x, y = car.corner_positions()
    h = car.lateral_attachment_height
    kz, cz = car.corner("susp_stiffness_z"), car.corner("susp_damping_z")
    ky, cy = car.corner("susp_stiffness_y"), car.corner("susp_damping_y")
    ktz, kty = car.corner("tire_stiffness_z"), car.corner("tire_stiffness_y")
    out: list[Element] = []
    zero_g = np.zeros(8)
    for i in range(4):
        c = i + 1
        out.append(Element(f"susp_z_{c}", _row(zc=1.0, pitch=-x[i], roll=y[i], **{f"zu_{c}": -1.0}), zero_g,
                           kz[i], cz[i]))
    for i in range(4):
        c = i + 1
        out.append(Element(f"susp_y_{c}", _row(yc=1.0, yaw=x[i], roll=-h, **{f"yu_{c}": -1.0}), zero_g,
                           ky[i], cy[i]))
    for i in range(4):
        g = np.zeros(8)
        g[i] = 1.0
        out.append(Element(f"tire_z_{i + 1}", _row(**{f"zu_{i + 1}": 1.0}), g, ktz[i], 0.0))
    for i in range(4):
        g = np.zeros(8)
        g[4 + i] = 1.0
        out.append(Element(f"tire_y_{i + 1}", _row(**{f"yu_{i + 1}": 1.0}), g, kty[i], 0.0))
    out.append(Element("seat", _row(zp=1.0, zc=-1.0, pitch=car.seat_longitudinal_offset, roll=car.seat_lateral_offset),
                       zero_g, car.seat_stiffness, car.seat_damping))
    for axle, (left, right), stiffness in (("front", (0, 1), car.anti_roll_stiffness_front),
                                           ("rear", (2, 3), car.anti_roll_stiffness_rear)):
        if stiffness == 0.0:
            continue
        track = y[left] - y[right]
        J = anti_roll_angle(out[left].J, out[right].J, track)
        out.append(Element(f"arb_{axle}", J, zero_g, stiffness, 0.0))
    return out


def mass_matrix(car: FullCar) -> np.ndarray:
    """Diagonal mass matrix [kg, kg m^2] in DOF order (body about its CG, principal axes)."""
    mu = list(car.corner("unsprung_mass"))
    m = [car.sprung_mass, car.sprung_mass, car.pitch_inertia, car.roll_inertia, car.yaw_inertia]
    m += mu + mu + [car.seat_mass]
    return np.diag(np.array(m, dtype=float))


@dataclass(frozen=True)
class SecondOrderModel:
    """``M q'' + C q' + K q = Bu u + Br r`` with named DOFs, actuators and road inputs [SI]."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Bu: np.ndarray
    Br_k: np.ndarray  # road displacement -> generalized force through springs
    Br_c: np.ndarray  # road velocity -> generalized force through dampers (zero here: no tyre damping)
    elements: tuple = field(repr=False)


def second_order(car: FullCar) -> SecondOrderModel:
    """Assemble M, C, K and the input matrices from :func:`elements`.

    Actuator i acts along suspension element i (body up/left, wheel down/right), so its
    generalized force is ``J_i^T f_i`` (virtual work along the element's extension).
    """
    els = elements(car)
    n = len(DOF)
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    Brk = np.zeros((n, 8))
    Brc = np.zeros((n, 8))
    for e in els:
        K += e.stiffness * np.outer(e.J, e.J)
        C += e.damping * np.outer(e.J, e.J)
        # force -k*(J q - G r) along J: generalized force +k J^T G r
        Brk += e.stiffness * np.outer(e.J, e.G)
        Brc += e.damping * np.outer(e.J, e.G)
    by_name = {e.name: e for e in els}
    Bu = np.column_stack([by_name[f"susp_z_{i}"].J for i in range(1, 5)] + [by_name[f"susp_y_{i}"].J for i in range(1, 5)])
    return SecondOrderModel(mass_matrix(car), C, K, Bu, Brk, Brc, tuple(els))


@dataclass(frozen=True)
class StateSpaceModel:
    """Continuous-time ``x' = A x + B [u; r]``, ``y = C x + D [u; r]`` with names [SI].

    States ``x = [q; q']`` (DOF positions, then ``<dof>_dot``); inputs the 8 actuator forces
    then the 8 road displacements; outputs :data:`OUTPUTS`.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    dof: tuple[str, ...] = DOF
    signals: dict = field(default_factory=dict, repr=False)  # extra measurable signals: name -> (c, d)
    #: The car's nonlinear elements (:class:`chassiskit.ride.nonlinear.NonlinearElements`), which the
    #: simulation runs around this linear model; ``None``: the linear car. Laws are designed on the linear model.
    nonlinear: object = field(default=None, repr=False, compare=False)

    @property
    def n_actuators(self) -> int:
        return sum(1 for n in self.inputs if n.startswith("f"))

    def to_control(self):
        """This model as a named :class:`control.StateSpace`."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, states=list(self.states),
                          inputs=list(self.inputs), outputs=list(self.outputs))

    def signal_rows(self, names) -> tuple[np.ndarray, np.ndarray]:
        """Rows ``(Cm, Dm)`` of measurable signals, ``m = Cm x + Dm [u; r]``.

        A name is an output channel, a state (``zc``, ``zu_1_dot``, ...), or one of
        ``susp_vel_i`` (vertical suspension extension velocity [m/s]), ``susp_y_travel_i``,
        ``susp_y_vel_i``, ``tire_y_defl_i`` (lateral), ``susp_travel_dyn_i``, ``susp_y_travel_dyn_i`` (travel
        relative to the quasi-static equilibrium on the current road), ``body_z_vel_i``, ``body_y_vel_i`` (body point velocity at
        corner i [m/s]), ``body_z_acc_i``, ``body_y_acc_i``, ``wheel_z_acc_i`` (accelerometers: body point and
        wheel acceleration [m/s^2], :data:`chassiskit.conventions.RIDE_SIGNALS`), ``xi_<dof>`` (position relative to the quasi-static equilibrium on the
        current road, the coordinate of :mod:`chassiskit.ride.control.design_models`), ``zr_i``,
        ``yr_i`` (the road inputs [m]).
        """
        from ..errors import InputError

        rows_c, rows_d = [], []
        nx, nin = self.A.shape[0], self.B.shape[1]
        for name in names:
            if name in self.outputs:
                k = self.outputs.index(name)
                rows_c.append(self.C[k]); rows_d.append(self.D[k])
            elif name in self.states:
                c = np.zeros(nx); c[self.states.index(name)] = 1.0
                rows_c.append(c); rows_d.append(np.zeros(nin))
            elif name in self.signals:
                c, d = self.signals[name]
                rows_c.append(c); rows_d.append(d)
            else:
                from ..errors import closest_hint

                hint = closest_hint(name, list(self.outputs) + list(self.states) + list(self.signals))
                raise InputError(f"unknown signal '{name}'{hint}", where="measurement")
        return np.array(rows_c).reshape(-1, nx), np.array(rows_d).reshape(-1, nin)

    def nonlinear_feedthrough(self, names) -> np.ndarray:
        """How the nonlinear elements' twelve forces (:attr:`nonlinear`) enter the signals ``names``
        directly: rows (len(names), 12), nonzero for accelerations (an output's
        :attr:`~chassiskit.ride.nonlinear.NonlinearElements.Dn` row; an accelerometer signal's, the
        derivative of its velocity row, ``c_v Bn``); zeros for the linear car's forces."""
        nl = self.nonlinear
        out = np.zeros((len(names), 12 if nl is None else nl.Bn.shape[1]))
        if nl is None:
            return out
        for r, name in enumerate(names):
            if name in self.outputs:
                out[r] = nl.Dn[self.outputs.index(name)]
            elif name in ACCELERATION_SIGNALS:
                (cv,), _ = self.signal_rows([ACCELERATION_SIGNALS[name]])
                out[r] = cv @ nl.Bn
        return out

    def output_index(self, name: str) -> int:
        return self.outputs.index(name)

    def input_index(self, name: str) -> int:
        return self.inputs.index(name)

    def frequency_response(self, f_hz, inputs=None, outputs=None) -> np.ndarray:
        """Complex frequency response ``H[out, in, f]`` [output unit per input unit].

        Parameters
        ----------
        f_hz : array_like
            Frequencies [Hz].
        inputs, outputs : sequence of str, optional
            Names to keep (default: all).
        """
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        ii = [self.inputs.index(n) for n in (inputs or self.inputs)]
        oo = [self.outputs.index(n) for n in (outputs or self.outputs)]
        B, C, D = self.B[:, ii], self.C[oo, :], self.D[np.ix_(oo, ii)]
        n = self.A.shape[0]
        H = np.empty((len(oo), len(ii), f.size), dtype=complex)
        eye = np.eye(n)
        for k, fk in enumerate(f):
            H[:, :, k] = C @ np.linalg.solve(2j * np.pi * fk * eye - self.A, B) + D
        return H


def state_space(car: FullCar) -> StateSpaceModel:
    """The 14-DOF full car as a named continuous-time state space (28 states, 16 inputs, 22 outputs)."""
    so = second_order(car)
    ss = state_space_from_second_order(so, car)
    if not car.is_nonlinear:
        return ss
    from dataclasses import replace

    from .nonlinear import from_car

    accelerations = {name: _I[dof] for name, dof in ACCELERATION_DOF.items()}
    return replace(ss, nonlinear=from_car(car, so, OUTPUTS, accelerations))


#: The accelerometer signals (:meth:`StateSpaceModel.signal_rows`) and the velocity each is the derivative of.
ACCELERATION_SIGNALS = {**{f"body_z_acc_{i}": f"body_z_vel_{i}" for i in range(1, 5)},
                        **{f"body_y_acc_{i}": f"body_y_vel_{i}" for i in range(1, 5)},
                        **{f"wheel_z_acc_{i}": f"zu_{i}_dot" for i in range(1, 5)}}

#: The acceleration output channels and the DOF each is the second derivative of.
ACCELERATION_DOF = {"seat_z_acc": "zp", "body_z_acc": "zc", "body_y_acc": "yc",
                    "body_pitch_acc": "pitch", "body_roll_acc": "roll", "body_yaw_acc": "yaw"}


def state_space_from_second_order(so: SecondOrderModel, car: FullCar) -> StateSpaceModel:
    n = len(DOF)
    Minv = np.linalg.inv(so.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ so.K, -Minv @ so.C]])
    Bq = np.hstack([so.Bu, so.Br_k])  # generalized force per input
    B = np.vstack([np.zeros((n, 16)), Minv @ Bq])
    # Rows of the outputs.
    acc_rows = ACCELERATION_DOF
    by_name = {e.name: e for e in so.elements}
    Cm = []
    Dm = []
    for name in OUTPUTS:
        if name in acc_rows:
            k = _I[acc_rows[name]]
            Cm.append(A[n + k])
            Dm.append(B[n + k])
        elif name.startswith("susp_travel_"):
            J = by_name[f"susp_z_{name[-1]}"].J
            Cm.append(np.concatenate([J, np.zeros(n)]))
            Dm.append(np.zeros(16))
        elif name.startswith("tire_defl_"):
            e = by_name[f"tire_z_{name[-1]}"]
            Cm.append(np.concatenate([e.J, np.zeros(n)]))
            Dm.append(np.concatenate([np.zeros(8), -e.G]))
        else:  # force_z_i / force_y_i: the actuator force itself
            d = np.zeros(16)
            d[ACTUATORS.index(name.replace("force_", "f"))] = 1.0
            Cm.append(np.zeros(2 * n))
            Dm.append(d)
    states = DOF + tuple(f"{d}_dot" for d in DOF)
    z = np.zeros(n)
    d0 = np.zeros(16)
    signals = {}
    # xi_<dof>: position relative to the quasi-static equilibrium on the current road (the
    # design models' coordinate, chassiskit.ride.control.design_models): q - K^-1 B_r r.
    S = np.linalg.solve(so.K, so.Br_k)
    for k, dof in enumerate(DOF):
        c = np.zeros(2 * n)
        c[k] = 1.0
        signals[f"xi_{dof}"] = (c, np.concatenate([np.zeros(8), -S[k]]))
    for i in range(1, 5):
        Jz, Jy = by_name[f"susp_z_{i}"].J, by_name[f"susp_y_{i}"].J
        body_z, body_y = Jz.copy(), Jy.copy()
        body_z[_I[f"zu_{i}"]] = 0.0
        body_y[_I[f"yu_{i}"]] = 0.0
        signals[f"susp_vel_{i}"] = (np.concatenate([z, Jz]), d0)
        signals[f"susp_y_travel_{i}"] = (np.concatenate([Jy, z]), d0)
        signals[f"susp_y_vel_{i}"] = (np.concatenate([z, Jy]), d0)
        signals[f"body_z_vel_{i}"] = (np.concatenate([z, body_z]), d0)
        signals[f"body_y_vel_{i}"] = (np.concatenate([z, body_y]), d0)
        # accelerometers: the same points' accelerations, q'' = A[n:] x + B[n:] [u; r] (they depend on the
        # actuator forces and, at the wheel, on the road: through D)
        signals[f"body_z_acc_{i}"] = (body_z @ A[n:], body_z @ B[n:])
        signals[f"body_y_acc_{i}"] = (body_y @ A[n:], body_y @ B[n:])
        signals[f"wheel_z_acc_{i}"] = (A[n + _I[f"zu_{i}"]].copy(), B[n + _I[f"zu_{i}"]].copy())
        # travel relative to the quasi-static equilibrium on the current road (design-model coordinate)
        signals[f"susp_travel_dyn_{i}"] = (np.concatenate([Jz, z]), np.concatenate([np.zeros(8), -(Jz @ S)]))
        signals[f"susp_y_travel_dyn_{i}"] = (np.concatenate([Jy, z]), np.concatenate([np.zeros(8), -(Jy @ S)]))
        # the road inputs themselves (paper A's upper level reads them: Eq. 59-63)
        for j, road_name in ((7 + i, f"zr_{i}"), (11 + i, f"yr_{i}")):
            d = np.zeros(16)
            d[j] = 1.0
            signals[road_name] = (np.zeros(2 * n), d)
        ety = by_name[f"tire_y_{i}"]
        signals[f"tire_y_defl_{i}"] = (np.concatenate([ety.J, z]), np.concatenate([np.zeros(8), -ety.G]))
    return StateSpaceModel(A, B, np.array(Cm), np.array(Dm), states, INPUTS, OUTPUTS, DOF, signals)


@dataclass(frozen=True)
class Mode:
    """One vibration mode of the passive car."""

    frequency_hz: float  # undamped natural frequency |lambda| / 2 pi [Hz]
    damping_ratio: float  # -Re(lambda) / |lambda| [-]
    dominant_dof: str  # DOF holding the largest share of the mode's kinetic energy
    energy_share: float  # that share [-]


def modes(car: FullCar) -> list[Mode]:
    """Modal analysis of the passive full car, sorted by frequency.

    Eigenvalues of the state matrix; one entry per complex-conjugate pair (overdamped real
    pairs are reported with their own real eigenvalues). The dominant DOF is the one holding
    the largest share of ``m_k |v_k|^2`` (kinetic-energy weight of the velocity mode shape).
    """
    ss = state_space(car)
    w, V = np.linalg.eig(ss.A)
    n = len(DOF)
    mdiag = np.diag(mass_matrix(car))
    out: list[Mode] = []
    for lam, v in zip(w, V.T):
        if lam.imag < -1e-9:
            continue
        vel = v[n:]
        e = mdiag * np.abs(vel) ** 2
        share = e / e.sum()
        k = int(np.argmax(share))
        out.append(Mode(abs(lam) / (2 * np.pi), float(-lam.real / abs(lam)), DOF[k], float(share[k])))
    out.sort(key=lambda m: m.frequency_hz)
    return out


def static_deflection(car: FullCar, gravity: float) -> dict[str, np.ndarray]:
    """Static equilibrium under gravity: DOF displacements and element deflections [m].

    Returns ``{"q": q, "<element>": deflection, ...}``; springs in compression are negative.
    """
    so = second_order(car)
    f = np.zeros(len(DOF))
    m = np.diag(so.M)
    for name in ("zc", "zu_1", "zu_2", "zu_3", "zu_4", "zp"):
        f[_I[name]] = -m[_I[name]] * gravity
    q = np.linalg.solve(so.K, f)
    out = {"q": q}
    for e in so.elements:
        out[e.name] = e.J @ q
    return out


def static_corner_loads(car: FullCar) -> np.ndarray:
    """The four static tyre loads [N], corners 1..4: the linear car's equilibrium under gravity
    :data:`chassiskit.conventions.STATIC_LOAD_GRAVITY` with every mass's weight (body, seat, the
    unsprung masses), ``-k_t`` times each tyre's static deflection. They sum to the car's weight."""
    s = static_deflection(car, STATIC_LOAD_GRAVITY)
    kt = np.array(car.corner("tire_stiffness_z"), dtype=float)
    return np.array([-kt[i] * s[f"tire_z_{i + 1}"] for i in range(4)])
