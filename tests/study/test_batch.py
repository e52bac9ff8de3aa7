"""The batched kernel (both builds) against the single-run simulate(), run by run."""

import math

import numpy as np
import pytest

from chassiskit.errors import InputError, SimulationError
from chassiskit.ride import fullcar, road
from chassiskit.ride.batch import simulate_batch
from chassiskit.ride.law import DiscreteLaw
from chassiskit.ride.simulation import simulate

KERNELS = ["numba", "numpy"]
RTOL = 1e-12  # identical to ~1e-12 relative: only the order of sums in the products differs


def assert_same_run(batched, single):
    """Every channel within RTOL of its own scale; forces and saturation flags likewise."""
    scale = np.abs(single.y).max(axis=0)
    for i, name in enumerate(single.output_labels):
        np.testing.assert_allclose(batched.y[:, i], single.y[:, i], rtol=0, atol=RTOL * scale[i] + 1e-300, err_msg=name)
    np.testing.assert_allclose(batched.u, single.u, rtol=0, atol=RTOL * (np.abs(single.u).max() + 1e-300))
    np.testing.assert_array_equal(batched.saturated, single.saturated)
    np.testing.assert_array_equal(batched.t, single.t)
    assert batched.output_labels == single.output_labels


@pytest.mark.parametrize("kernel", KERNELS)
def test_passive_runs_match_single_runs(wu2014, short_roads, kernel):
    model = fullcar.state_space(wu2014)
    batch = simulate_batch(model, short_roads, kernel=kernel)
    assert len(batch) == len(short_roads)
    for b, w in zip(batch, short_roads):
        assert_same_run(b, simulate(model, w, kernel=kernel))
    # the runs really differ (different seeds), so a mix-up of runs would not pass
    assert abs(batch[0].channel("body_z_acc").std() / batch[1].channel("body_z_acc").std() - 1.0) > 1e-3


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("start", ["equilibrium", "rest"])
@pytest.mark.parametrize("which", ["dynamic_law", "upper_level_law"])
def test_controlled_runs_match_single_runs(wu2014, short_roads, request, which, kernel, start):
    """Controller states, semi-active rule, hold, latency, saturation (and feedforward, carried error), per run."""
    law = request.getfixturevalue(which)
    model = fullcar.state_space(wu2014)
    kw = dict(force_limit=300.0, latency_s=0.015, kernel=kernel, start=start)
    batch = simulate_batch(model, short_roads, law, **kw)
    for b, w in zip(batch, short_roads):
        s = simulate(model, w, law, **kw)
        assert_same_run(b, s)
    for b, w in zip(batch, short_roads):  # the state and control path are the single kernel's, bit for bit
        np.testing.assert_array_equal(b.u, simulate(model, w, law, **kw).u)
    sat = batch[0].saturated.mean()
    assert 0.2 < sat < 1.0  # the limit is active part of the time: the clip path is exercised
    assert np.all(batch[0].u[:3] == 0.0)  # latency 3 steps: nothing applied before step 3


def test_metrics_of_batched_runs_match(wu2014, short_roads):
    """What the sweep stores: the ride metrics of each run."""
    model = fullcar.state_space(wu2014)
    batch = simulate_batch(model, short_roads)
    for b, w in zip(batch, short_roads):
        mb, ms = b.metrics().to_dict(), simulate(model, w).metrics().to_dict()
        for group in ("std", "rms", "iso2631"):
            for key, v in ms[group].items():
                assert mb[group][key] == pytest.approx(v, rel=RTOL, abs=1e-300), (group, key)
        assert mb["limits"] == ms["limits"]


def _unstable_law():
    """Negative damping on corner 1 (force pushes along the extension velocity), no force limit."""
    Dc = np.zeros((8, 1))
    Dc[0, 0] = 2.0e5
    return DiscreteLaw("unstable", ("susp_vel_1",), np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((8, 0)), Dc,
                       period_s=0.005)


@pytest.mark.parametrize("kernel", KERNELS)
def test_a_diverging_run_fails_alone_at_the_single_runs_step(wu2014, short_roads, kernel):
    """A flat road from rest never moves, so only the rough-road run diverges."""
    model = fullcar.state_space(wu2014)
    law = _unstable_law()
    w = short_roads[0]
    flat = road.WheelInput(w.t, np.zeros_like(w.zr), np.zeros_like(w.yr))
    kw = dict(force_limit=math.inf, kernel=kernel, start="rest")
    with pytest.raises(SimulationError) as single, np.errstate(over="ignore", invalid="ignore"):
        simulate(model, w, law, **kw)  # the single NumPy twin overflows on its way to the check (expected here)
    out = simulate_batch(model, [flat, w, flat], law, on_error="return", **kw)
    assert isinstance(out[1], SimulationError)
    assert str(out[1]) == str(single.value)  # same step, same message
    for r in (0, 2):
        np.testing.assert_array_equal(out[r].y, 0.0)
    with pytest.raises(SimulationError, match="diverged"):
        simulate_batch(model, [flat, w], law, **kw)


def test_divergence_found_at_its_step_across_chunk_boundaries(wu2014, short_roads):
    """The state is checked once per chunk of batch._COLUMNS // runs steps: 20 steps with 100 runs
    (the divergence inside a chunk), 1 step with 1025 (at every chunk boundary): still the single
    run's step and message."""
    model = fullcar.state_space(wu2014)
    law = _unstable_law()
    w = short_roads[0]
    flat = road.WheelInput(w.t, np.zeros_like(w.zr), np.zeros_like(w.yr))
    kw = dict(force_limit=math.inf, start="rest")
    with pytest.raises(SimulationError) as single:
        simulate(model, w, law, **kw)
    for runs, where in ((100, 50), (1025, 0), (1025, 700), (1025, 1024)):
        roads = [flat] * runs
        roads[where] = w
        out = simulate_batch(model, roads, law, on_error="return", **kw)
        assert [i for i, o in enumerate(out) if isinstance(o, SimulationError)] == [where]
        assert str(out[where]) == str(single.value)


def test_bad_batches_are_refused(wu2014, short_roads):
    other = road.generate(road.RoadSpec(duration_s=2.0, dt_s=0.0025, seed=1), wu2014.wheelbase)
    with pytest.raises(InputError, match="different time grid"):
        simulate_batch(wu2014, [short_roads[0], other])
    with pytest.raises(InputError, match="at least one road"):
        simulate_batch(wu2014, [])
    with pytest.raises(InputError, match="kernel"):
        simulate_batch(wu2014, short_roads[:1], kernel="fortran")
    with pytest.raises(InputError, match="on_error"):
        simulate_batch(wu2014, short_roads[:1], on_error="ignore")


@pytest.mark.parametrize("kernel", KERNELS)
def test_hierarchical_law_runs_match_single_runs(wu2014, short_roads, kernel):
    """Paper A's default hierarchical law: eight local blocks evaluated in two groups, states and
    measurements reordered for them, a constant allocation after them: per run the single kernel's
    forces, bit for bit (the batch sums every product densely in ascending column order)."""
    from chassiskit.ride.control import hierarchical

    law = hierarchical.law(wu2014, short_roads[0].dt)
    assert law.allocation is not None
    model = fullcar.state_space(wu2014)
    kw = dict(force_limit=300.0, kernel=kernel)
    for b, w in zip(simulate_batch(model, short_roads, law, **kw), short_roads):
        s = simulate(model, w, law, **kw)
        assert_same_run(b, s)
        np.testing.assert_array_equal(b.u, s.u)
        assert 0.0 < b.saturated.mean() < 1.0
