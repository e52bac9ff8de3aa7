"""Anti-windup gains of the dynamic laws: the force the limit took off, fed back into the law's state.

The engine runs ``xc+ <- xc+ + Aw (f - c)`` after the force limit (:attr:`chassiskit.ride.law.DiscreteLaw.anti_windup`,
:func:`chassiskit.ride.engine.kernels.back_calculate`), ``c`` the command, ``f`` the force applied. Where the
limit does not act ``f - c = 0`` and the law is its own, bit for bit. While the limit holds every command
(``f`` constant) the law's state runs ``xc+ = (Ac - Aw T Cc) xc + ...``, checked stable
(:func:`saturated_radius`).

Two gains, one idea: the law's state is made to respond to the force the car actually received.

* LQG (:func:`chassiskit.ride.control.lqg.law`): ``Aw = [Gamma; I]`` on the commands it drives, exact: its
  Kalman filter predicts with the force applied and remembers it as its previous command.
* H-infinity laws and the hierarchical scheme (:func:`model_gain`): a stable controller driven by a
  plant's measurements is a functional observer of that plant (Luenberger, 1971): with ``T`` the
  solution of the Sylvester equation ``T Ap - Ac T = Bc Cp`` (the design plant ``Ap, Bp, Cp`` sampled
  at the control period, commands held), the controller's state minus ``T x`` runs on the law's
  own dynamics ``Ac``, whatever the plant state ``x`` does. A force ``d = f - c`` away from the
  command moves the plant's state by ``Bp d`` and so the part ``T x`` the controller follows by
  ``T Bp d``, which the controller would only learn through its measurements, late and filtered:
  ``Aw = T Bp`` puts it into the state at once (the controller's own realization tells the map
  ``T``; this is the model-recovery form of anti-windup, which cannot lock at the limit where the car
  is stable). A measurement that reads the force applied (an accelerometer without an actuator lag:
  ``Dp``) reads it one control instant later in the engine; the plant then carries the previous
  force as a state.

  Why not an observer gain ``Aw = L`` with ``Ac - L Cc`` stable (Astrom and Wittenmark's form): it makes
  the command track the force applied (``c -> f`` at the limit), and where the law's loop gain at
  zero frequency is close to one, as for the centralized law on the ECU sensors (0.99 on wu2014 with a
  10 Hz actuator), the limit becomes an equilibrium: measured, a 0.2 s bump held that law at the limit
  for the next four seconds, against 0.5 s without anti-windup.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.linalg

from ..law import DiscreteLaw, N_ACTUATORS, driven_actuators


def design_plant(car, measurements, period_s: float):
    """``(Ap, Bp, Cp)``: the car (:func:`chassiskit.ride.fullcar.state_space`, with its actuators' lag
    ``f' = 2 pi f_a (u - f)`` when it has ``actuator_bandwidth_hz``) sampled at ``period_s`` [s] with the
    eight commands held, and the rows of ``measurements`` as the engine forms them at a control instant:
    ``m_k = Cp x_k`` with the force applied before the instant a state of its own where a measurement
    reads it (an accelerometer without the lag). The road is left out: the gain concerns the forces."""
    from .. import fullcar

    model = fullcar.state_space(car)
    nx, nu = model.A.shape[0], N_ACTUATORS
    Cm, Dm = model.signal_rows(tuple(measurements))
    A, B, C = model.A, model.B[:, :nu], Cm
    D = Dm[:, :nu]
    if car.actuator_bandwidth_hz is not None:  # the forces are states: f' = wa (u - f)
        wa = 2.0 * np.pi * float(car.actuator_bandwidth_hz)
        A = np.block([[A, B], [np.zeros((nu, nx)), -wa * np.eye(nu)]])
        B = np.vstack([np.zeros((nx, nu)), wa * np.eye(nu)])
        C = np.hstack([C, D])
        D = np.zeros_like(D)
    n = A.shape[0]
    E = scipy.linalg.expm(np.block([[A, B], [np.zeros((nu, n + nu))]]) * period_s)
    Ap, Bp = E[:n, :n], E[:n, n:]
    if np.any(D):  # m_k reads the force applied over the period before: u_(k-1) as a state
        Ap = np.block([[Ap, np.zeros((n, nu))], [np.zeros((nu, n + nu))]])
        Bp = np.vstack([Bp, np.eye(nu)])
        C = np.hstack([C, D])
    return Ap, Bp, C


def model_gain(law: DiscreteLaw, car) -> np.ndarray:
    """``Aw = T Bp`` (n_states, 8) of ``law`` on ``car`` (see the module), ``T`` the solution of
    ``T Ap - Ac T = Bc Cp`` for :func:`design_plant`; zero columns for the actuators the law does not drive."""
    Ap, Bp, Cp = design_plant(car, law.measurements, law.period_s)
    T = scipy.linalg.solve_sylvester(-np.asarray(law.Ac, float), Ap, np.asarray(law.Bc, float) @ Cp)
    Aw = T @ Bp
    Aw[:, [i for i in range(N_ACTUATORS) if i not in driven_actuators(law)]] = 0.0
    return Aw


def saturated_radius(law: DiscreteLaw) -> float:
    """Spectral radius of ``Ac - Aw T Cc``: the law's own dynamics while the limit holds every command
    it drives (``Ac``'s for a law without anti-windup; 0 for a static law)."""
    c = law.composed()
    if c.Ac.shape[0] == 0:
        return 0.0
    A = c.Ac if law.anti_windup is None else c.Ac - np.asarray(law.anti_windup) @ c.Cc
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def checked(law: DiscreteLaw, Aw: np.ndarray, kind: str) -> DiscreteLaw:
    """``law`` with the anti-windup gain ``Aw`` (n_states, 8), or without one when its saturated dynamics
    (:func:`saturated_radius`) would not be stable; ``info["anti_windup"]`` says which (``kind`` or
    ``off: ...``), ``info["anti_windup_radius"]`` the radius."""
    out = replace(law, anti_windup=np.ascontiguousarray(Aw, dtype=float), info=dict(law.info))
    rho = saturated_radius(out)
    if not rho < 1.0:
        law.info.update(anti_windup=f"off: the saturated law would be unstable (spectral radius {rho:.6g})")
        return law
    out.info.update(anti_windup=kind, anti_windup_radius=rho)
    return out


def with_model_gain(law: DiscreteLaw, car) -> DiscreteLaw:
    """``law`` (a dynamic law designed for ``car``) with the anti-windup of :func:`model_gain` (a static law:
    unchanged)."""
    if law.Ac.shape[0] == 0:
        return law
    return checked(law, model_gain(law.composed(), car), "model recovery (Aw = T Bp)")
