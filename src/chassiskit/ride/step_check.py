"""Whether a time step can represent a model and its road: the fastest mode against the step.

The plant is discretized exactly (:mod:`chassiskit.ride.discretize`), so a coarse step never
makes the simulation unstable; it makes it answer a different question. Between samples the
road is a straight line (first-order hold), and a mode faster than the step's Nyquist frequency
responds to the kinks of that line, not to the road: with every mass at 1e-6 kg (modes at
50-64 kHz) and a 1 ms step the seat acceleration std comes out 6921 m/s^2 where the exact
stationary value is 62.4. Such a step is refused; one with fewer than
:data:`STEPS_PER_PERIOD` steps per period of the fastest mode, or a road whose band reaches past
the Nyquist frequency, is run with a warning.
"""

from __future__ import annotations

import numpy as np

from ..errors import SimulationError

#: Fewer steps than this per period of the fastest mode: the run is reported with a warning.
STEPS_PER_PERIOD = 10


def fastest_mode_hz(A: np.ndarray) -> float:
    """The largest ``|lambda| / 2 pi`` of the state matrix [Hz] (an overdamped pole counts by its rate)."""
    if not np.all(np.isfinite(A)):
        raise SimulationError("the model's state matrix is not finite: masses, inertias or stiffnesses out of any "
                              "physical range")
    lam = np.linalg.eigvals(A)
    if not np.all(np.isfinite(lam)):
        raise SimulationError("the model's modes cannot be computed: masses, inertias or stiffnesses out of any physical range")
    return float(np.max(np.abs(lam)) / (2.0 * np.pi)) if lam.size else 0.0


def check_step(A: np.ndarray, dt: float, road_hz: float | None = None) -> list[str]:
    """Refuse a step that cannot represent the model; return warnings when it is merely doubtful.

    Parameters
    ----------
    A : ndarray
        Continuous state matrix [1/s].
    dt : float
        Time step [s].
    road_hz : float, optional
        Highest frequency of the road input [Hz] (speed times the band's upper spatial frequency).

    Raises
    ------
    SimulationError
        The fastest mode is above the step's Nyquist frequency ``1 / (2 dt)``.
    """
    f = fastest_mode_hz(A)
    nyquist = 0.5 / dt
    if f > nyquist:
        raise SimulationError(f"the time step {dt:g} s cannot represent the model: its fastest mode is at {f:.4g} Hz, above "
                              f"the step's Nyquist frequency {nyquist:.4g} Hz; use a step of {1.0 / (2 * STEPS_PER_PERIOD * f):.2g} s "
                              "or less (--dt-s for a generated road, a road file sampled that finely), or check the "
                              "masses and stiffnesses")
    out = []
    if f * dt > 1.0 / STEPS_PER_PERIOD:
        out.append(f"fastest mode {f:.4g} Hz has {1.0 / (f * dt):.3g} steps per period (fewer than {STEPS_PER_PERIOD}): "
                   "accelerations may be off; a smaller --dt-s is safer")
    if road_hz is not None and road_hz > nyquist:
        out.append(f"the road's band reaches {road_hz:.4g} Hz, above the step's Nyquist frequency {nyquist:.4g} Hz: its "
                   "shortest waves are aliased; a smaller --dt-s is safer")
    return out
