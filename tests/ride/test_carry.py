"""Paper A Sec. 3 step 6 (the actuator error carried into the next cycle): exact when nothing clips, no oscillation after a clip."""

from dataclasses import replace

import numpy as np
import pytest

from chassiskit.ride import fullcar
from chassiskit.ride.control.laws import static_law
import numba

from chassiskit.ride.engine.kernels import shortfall
from chassiskit.ride.road import WheelInput
from chassiskit.ride.simulation import simulate


def test_shortfall_is_the_limits_cut_of_this_command():
    # c - clip(c, -u, u), by hand
    assert numba.njit(shortfall)(1500.0, 2000.0) == 0.0
    assert numba.njit(shortfall)(-2000.0, 2000.0) == 0.0
    assert numba.njit(shortfall)(2500.0, 2000.0) == 500.0
    assert numba.njit(shortfall)(-2600.0, 2000.0) == -600.0
    assert shortfall(2500.0, 2000.0) == 500.0


def _bump_road(n=3000, dt=1e-3, height=0.05):
    """A 50 mm, 0.1 s half-cosine bump under the left wheels at t = 0.2 s, then flat."""
    t = np.arange(n) * dt
    z = np.where((t >= 0.2) & (t < 0.3), 0.5 * height * (1 - np.cos(2 * np.pi * (t - 0.2) / 0.1)), 0.0)
    zr = np.zeros((n, 4))
    zr[:, 0] = zr[:, 2] = z
    return WheelInput(t, zr, np.zeros((n, 4)))


def _skyhook_like(period):
    # an active (not semi-active) sky damper at every vertical corner: u_i = -c v_body_i
    meas = [f"body_z_vel_{i}" for i in range(1, 5)]
    return static_law("sky", meas, {(i, m): -3000.0 for i, m in enumerate(meas)}, period)


@pytest.mark.parametrize("kernel", ["numba", "numpy"])
def test_unclipped_run_carries_exactly_nothing(car, kernel):
    """With the limit never reached, the carried error is exactly 0: forces equal the carry-free run bit for bit."""
    model = fullcar.state_space(car)
    w = _bump_road()
    law = _skyhook_like(w.dt)
    off = simulate(model, w, law, force_limit=1e9, kernel=kernel)
    on = simulate(model, w, replace(law, carry_error=True), force_limit=1e9, kernel=kernel)
    assert np.abs(off.u).max() > 100.0  # the law did act
    assert np.array_equal(on.u, off.u)


@pytest.mark.parametrize("kernel", ["numba", "numpy"])
def test_clipped_spike_does_not_start_an_oscillation(car, kernel):
    """A bump clips the forces for a while; after the clip ends the carry is gone: no sign-alternating force.

    Reference: the carry-free run on the same road. Once neither run clips, both are the same stable
    linear closed loop, so their force difference must decay (it would persist at the control rate
    under the old rule err_k = -err_(k-1)).
    """
    model = fullcar.state_space(car)
    w = _bump_road()
    law = _skyhook_like(w.dt)
    limit = 300.0
    off = simulate(model, w, law, force_limit=limit, kernel=kernel)
    on = simulate(model, w, replace(law, carry_error=True), force_limit=limit, kernel=kernel)
    assert on.saturated.any()
    last_clip = np.flatnonzero(on.saturated | off.saturated).max()
    assert last_clip < 2000  # the clipping ends well before the run does
    f = on.u[last_clip + 5:, 0]
    # a force oscillating every cycle has lag-1 autocorrelation near -1; the skyhook response is smooth
    df = f - f.mean()
    assert np.dot(df[1:], df[:-1]) / np.dot(df, df) > 0.9
    diff = np.abs(on.u[:, 0] - off.u[:, 0])
    assert diff[last_clip + 1:].max() > 0  # the carry did change the response
    tail = diff[-200:].max()
    assert tail <= 1e-3 * diff.max()
