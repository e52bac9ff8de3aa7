"""Closed-loop time simulation of the full car on wheel inputs: :func:`simulate` -> :class:`SimulationResult`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..vehicle import FullCar
from . import fullcar
from .engine.prepare import KERNEL_NAMES, check_limits, diverged, prepare
from .law import DiscreteLaw
from .metrics import DEFAULT_FORCE_LIMIT_N
from .road import WheelInput


@dataclass
class SimulationResult:
    """Time histories of a simulation [SI], shaped as python-control's ``TimeResponseData``.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Time [s].
    outputs : ndarray, shape (n_out, n)
        Output channels (:data:`chassiskit.ride.fullcar.OUTPUTS`), one row per name in
        ``output_labels``, time along the last axis (as python-control).
    inputs : ndarray, shape (n_act, n)
        Applied actuator forces [N], one row per name in ``input_labels``.
    output_labels : tuple of str
        Names of the rows of ``outputs``.
    input_labels : tuple of str
        Names of the rows of ``inputs`` (:data:`chassiskit.ride.fullcar.ACTUATORS`).
    saturated : ndarray of bool, shape (n,)
        Whether the command applied at each step had been clipped at the force limit.
    controller : str
        Name of the control law (``"passive"`` without one).
    force_limit : float
        Actuator force limit of the run [N].
    info : dict
        Step, control period in steps, latency and kernel of the run.
    events : ndarray of uint8, shape (n,), or None
        A car with nonlinear elements: per step, bit 1 set when any wheel is off the ground, bit 2
        when any end stop is engaged (:data:`chassiskit.ride.nonlinear.LIFT_OFF`, ``STOP``); ``None``
        for the linear car.
    states : ndarray, shape (n, nx), or None
        The model's state at every step (``simulate(..., keep_states=True)`` of a nonlinear car).

    Notes
    -----
    ``t``, ``y`` (n, n_out) and ``u`` (n, n_act) are the same data with time along the first axis
    (views, no copies): ``y[:, j]`` is the channel ``output_labels[j]``.

    Examples
    --------
    See ``docs/ride.md``: ``result.channel("seat_z_acc")``, ``result.metrics()``,
    ``result.to_pandas()``, ``result.plot()``.
    """

    time: np.ndarray
    outputs: np.ndarray
    inputs: np.ndarray
    output_labels: tuple[str, ...]
    input_labels: tuple[str, ...]
    saturated: np.ndarray
    controller: str
    force_limit: float
    info: dict = field(default_factory=dict)
    events: np.ndarray | None = None
    states: np.ndarray | None = None

    @property
    def t(self) -> np.ndarray:
        """Time [s] (the same array as :attr:`time`)."""
        return self.time

    @property
    def y(self) -> np.ndarray:
        """Outputs with time along the first axis, (n, n_out): ``outputs.T``."""
        return self.outputs.T

    @property
    def u(self) -> np.ndarray:
        """Applied actuator forces [N] with time along the first axis, (n, n_act): ``inputs.T``."""
        return self.inputs.T

    @property
    def dt(self) -> float:
        """Time step [s]: the run's (``info["dt_s"]``, the road's :attr:`~chassiskit.ride.road.WheelInput.dt`),
        else ``time[1] - time[0]``."""
        dt = self.info.get("dt_s")
        return float(dt) if dt is not None else float(self.time[1] - self.time[0])

    def channel(self, name: str) -> np.ndarray:
        """One output channel's time history."""
        if name not in self.output_labels:
            raise InputError(f"unknown channel '{name}'", where="channel")
        return self.outputs[self.output_labels.index(name)]

    def to_pandas(self):
        """A DataFrame indexed by ``t_s`` with one column per output channel."""
        import pandas as pd

        df = pd.DataFrame(self.y, columns=list(self.output_labels))
        df.insert(0, "t_s", self.time)
        return df.set_index("t_s")

    def metrics(self, **kwargs):
        """Ride metrics of this run (see :func:`chassiskit.ride.metrics.ride_metrics`)."""
        from .metrics import ride_metrics

        return ride_metrics(self, **kwargs)

    def plot(self, channels=None, ax=None, path=None):
        """Plot channels against time (:func:`chassiskit.ride.plot.plot_time_histories`); returns the
        Figure (saved to ``path`` if given). Channels default to paper A's Figs. 6-11."""
        from .plot import plot_time_histories

        return plot_time_histories({self.controller: self}, channels=channels, ax=ax, path=path)


def result(t, Y, U, SAT, model: fullcar.StateSpaceModel, name: str, force_limit: float, info: dict) -> SimulationResult:
    """A :class:`SimulationResult` from time-major arrays ``Y`` (n, n_out), ``U`` (n, n_act), ``SAT`` (n,)."""
    return SimulationResult(t, Y.T, U.T, tuple(model.outputs), tuple(fullcar.ACTUATORS[:model.n_actuators]),
                            SAT.astype(bool), name, float(force_limit), info=info)


def _with_noise(FF: np.ndarray, law, noise, n_steps: int, ctrl_every: int, has_ctrl: bool) -> np.ndarray:
    """The per-instant command additions ``FF`` with the commands of the measurement ``noise`` added."""
    from .law import noise_commands

    if law is None or not has_ctrl:
        raise InputError("applies to a control law with measurements", where="measurement_noise")
    n_ctrl = (n_steps + ctrl_every - 1) // ctrl_every
    if np.shape(noise)[0] != n_ctrl:
        raise InputError(f"needs one row per control instant ({n_ctrl}), got {np.shape(noise)[0]}", where="measurement_noise")
    U = noise_commands(law, noise)
    return np.ascontiguousarray(U if FF.shape[0] == 0 else FF + U)


def simulate(car: FullCar | fullcar.StateSpaceModel, road: WheelInput, law: DiscreteLaw | None = None, *,
             force_limit: float = DEFAULT_FORCE_LIMIT_N, latency_s: float = 0.0, kernel: str = "numba",
             start="equilibrium", keep_states: bool = False, measurement_noise: np.ndarray | None = None) -> SimulationResult:
    """Simulate the full car on ``road`` with an optional control law.

    Parameters
    ----------
    car : FullCar or StateSpaceModel
        The vehicle (or its already-built model).
    road : WheelInput
        Road inputs on a uniform time grid; the simulation step is its ``dt`` [s].
    law : DiscreteLaw, optional
        Control law; ``None`` is the passive car (no actuator force).
    force_limit : float
        Actuator force limit [N], applied to every command.
    latency_s : float
        Delay from a control instant to its command being applied [s] (rounded to steps).
    kernel : {"numba", "numpy"}
        The compiled kernel or its NumPy twin.
    start : {"equilibrium", "rest"} or ndarray
        Initial state: static equilibrium on the first road sample (no start-up transient), zero, or
        the model's state itself (nx,) [SI], measured from the static equilibrium.
    keep_states : bool
        Keep the model's state at every step in ``states`` (a car with nonlinear elements only).
    measurement_noise : ndarray, optional
        Noise (n_ctrl, len(law.measurements)) added to the law's measurements at each of its
        control instants [each measurement's unit] (:func:`chassiskit.ride.sensors.measurement_noise`);
        run as the commands it causes (:func:`chassiskit.ride.law.noise_commands`). ``None``: none
        (the run is the same to the bit as without the argument).

    Notes
    -----
    A car with nonlinear elements (:attr:`chassiskit.ride.fullcar.StateSpaceModel.nonlinear`) runs
    through the nonlinear kernel (:func:`chassiskit.ride.engine.kernels.run_nonlinear`): the linear
    model discretised exactly, the elements' forces evaluated each step and held over it; the linear
    car through the linear kernel, unchanged.

    Returns
    -------
    SimulationResult

    Raises
    ------
    InputError
        A bad argument, or a law that does not fit the model or the step.
    SimulationError
        The state became non-finite, or an element is too stiff for the step.
    """
    model = car if isinstance(car, fullcar.StateSpaceModel) else fullcar.state_space(car)
    if keep_states and model.nonlinear is None:
        raise InputError("applies to a car with nonlinear elements", where="keep_states")
    if kernel not in KERNEL_NAMES:
        raise InputError(f"kernel must be one of {', '.join(KERNEL_NAMES)}, got {kernel!r}", where="kernel")
    check_limits(force_limit, latency_s)
    check_start(start, model)
    t = road.t
    if t.size < 2:
        raise InputError("needs at least 2 time samples", where="road")
    from .engine.arrays import Outputs
    from .engine.kernels import KERNELS

    dt = road.dt
    nu = model.n_actuators
    W = np.ascontiguousarray(road.r, dtype=float)
    prep = prepare(model, law, dt, force_limit, latency_s)
    n = t.size
    # Outputs that depend on the state or the road are formed in the kernel; those that are the
    # applied forces only (zero C and Dw rows: force_z_i, force_y_i) are filled from U afterwards.
    Du, Dw = prep.Du, prep.Dw
    stepped = np.flatnonzero(np.any(prep.C != 0, axis=1) | np.any(Dw != 0, axis=1))
    forces_only = np.setdiff1d(np.arange(model.C.shape[0]), stepped)
    # Column-major outputs: each channel contiguous in time (as the kernel writes and the metrics read it), and the
    # channels the kernel never writes (the passive car's forces) are zero pages never touched.
    Y = np.zeros((n, model.C.shape[0]), order="F")
    U = np.zeros((n, nu))
    SAT = np.zeros(n, dtype=np.uint8)
    z0 = prep.initial_state(model, W[0], start)
    c = np.ascontiguousarray
    # Without a law the forces stay zero: their output terms are left out (adding 0.0 to a sum that started
    # at +0.0 changes no bit), so the compiled kernel, which skips zero coefficients, never reads U.
    DuT = c(Du[stepped].T) if prep.has_ctrl else np.zeros((nu, stepped.size))
    outputs = Outputs(c(prep.C[stepped].T), DuT, c(Dw[stepped].T), stepped.astype(np.int64))
    FF = prep.feedforward_forces(W, kernel)
    if measurement_noise is not None:
        FF = _with_noise(FF, law, measurement_noise, n, prep.law.ctrl_every, prep.has_ctrl)
    name = law.name if law is not None else "passive"
    events = states = None
    if prep.elements is None:
        status, k = KERNELS[kernel](prep.plant, prep.law, prep.actuators, outputs, W, FF, z0,
                                    np.zeros(prep.law.LxT.shape[0]), Y, U, SAT)
    else:
        from .engine.kernels import NONLINEAR_KERNELS

        el = prep.elements
        ng = el.BnT.shape[0]
        Dn = model.nonlinear.Dn * model.nonlinear.active_forces  # a force that stays 0 is left out of the outputs
        outputs = outputs._replace(DuT=c(np.vstack([outputs.DuT, Dn[stepped].T])))
        UG = np.zeros((n, nu + ng), order="F")  # column-major: the outputs read each force along time
        events = np.zeros(n, dtype=np.uint8)
        XS = np.zeros((n if keep_states else 0, z0.size))
        status, k = NONLINEAR_KERNELS[kernel](prep.plant, prep.law, prep.actuators, outputs, el, W, FF, z0,
                                              np.zeros(prep.law.LxT.shape[0]), Y, UG, SAT, events, XS)
        U[:] = UG[:, :nu]
        if status >= 2:
            from .nonlinear import stop_too_stiff

            raise stop_too_stiff(model.nonlinear, dt, float(t[k]), status - 2)
        if keep_states:  # step coordinates -> the model's state: x = V s + Bw1 w
            states = XS @ prep.V.T + W @ prep.Bw1.T
    if status != 0:
        raise diverged(name, t, k)
    if forces_only.size and nu and law is not None:
        Y[:, forces_only] = U @ Du[forces_only].T
    res = result(t, Y, U, SAT, model, name, force_limit,
                 {"dt_s": dt, "ctrl_every": prep.law.ctrl_every, "latency_s": latency_s, "kernel": kernel})
    res.events, res.states = events, states
    return res


def check_start(start, model: fullcar.StateSpaceModel) -> None:
    """Refuse a ``start`` that is neither ``"equilibrium"``, ``"rest"`` nor a finite state of ``model``."""
    if isinstance(start, np.ndarray):
        if start.shape != (model.A.shape[0],) or not np.all(np.isfinite(start)):
            raise InputError(f"a state must be {model.A.shape[0]} finite numbers, got shape {start.shape}", where="start")
        return
    if start not in ("equilibrium", "rest"):
        raise InputError(f"start must be 'equilibrium', 'rest' or a state, got {start!r}", where="start")
