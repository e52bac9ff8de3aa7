"""The stepping kernel (both builds), against scipy.signal.lsim and the exact stationary std."""

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

from chassiskit.errors import InputError, SimulationError
from chassiskit.ride import fullcar, road, stationary
from chassiskit.ride.control import semiactive
from chassiskit.ride.law import DiscreteLaw
from chassiskit.ride.simulation import simulate

KERNELS = ["numba", "numpy"]


@pytest.fixture(scope="module")
def short_road():
    return road.generate(road.RoadSpec(duration_s=2.0, dt_s=0.001, seed=7), 3.7)


@pytest.mark.parametrize("kernel", KERNELS)
def test_passive_matches_lsim(car, short_road, kernel):
    """Independent computation: scipy.signal.lsim (linear interpolation of inputs = our road FOH)."""
    ss = fullcar.state_space(car)
    res = simulate(ss, short_road, kernel=kernel, start="rest")
    sys = scipy.signal.StateSpace(ss.A, ss.B[:, 8:], ss.C, ss.D[:, 8:])
    _, y, _ = scipy.signal.lsim(sys, short_road.r, short_road.t)
    scale = np.abs(y).max(axis=0) + 1e-300
    err = np.abs(res.y - y).max(axis=0) / scale
    acc = [ss.outputs.index(n) for n in ss.outputs if not n.startswith("force")]
    assert err[acc].max() < 1e-9


def test_twins_agree(car, short_road):
    ss = fullcar.state_space(car)
    law = DiscreteLaw("test", ("susp_vel_1", "susp_travel_2"), np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((8, 0)),
                      np.diag([-800.0, 30000.0, 0, 0, 0, 0, 0, 0])[:, :2], period_s=0.002)
    a = simulate(ss, short_road, law, kernel="numba", latency_s=0.003, force_limit=150.0)
    b = simulate(ss, short_road, law, kernel="numpy", latency_s=0.003, force_limit=150.0)
    np.testing.assert_allclose(a.y, b.y, rtol=1e-10, atol=1e-12 * np.abs(a.y).max())
    np.testing.assert_array_equal(a.saturated, b.saturated)


def test_equilibrium_start_has_no_transient(car, short_road):
    res = simulate(car, short_road)
    for ch in ("seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc"):
        assert abs(res.channel(ch)[0]) < 1e-9, ch
    rest = simulate(car, short_road, start="rest")
    # from rest, the tyre starts deflected by the whole road height (wheel minus road)
    assert rest.channel("tire_defl_1")[0] == pytest.approx(-short_road.zr[0, 0], rel=1e-12)


@pytest.mark.parametrize("kernel", KERNELS)
def test_hold_latency_and_saturation(car, short_road, kernel):
    """u_k = clip(g * travel_1 at the newest control instant j with 5 j + 3 <= k)."""
    g = 40000.0
    Dc = np.zeros((8, 1))
    Dc[0, 0] = g
    law = DiscreteLaw("p", ("susp_travel_1",), np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((8, 0)), Dc, period_s=0.005)
    res = simulate(car, short_road, law, kernel=kernel, latency_s=0.003, force_limit=200.0)
    travel = res.channel("susp_travel_1")
    k = np.arange(res.t.size)
    j = (k - 3) // 5
    expect = np.where(k >= 3, np.clip(g * travel[np.maximum(j, 0) * 5], -200, 200), 0.0)
    np.testing.assert_allclose(res.u[:, 0], expect, rtol=1e-12, atol=1e-9)
    assert np.abs(res.u).max() <= 200.0
    np.testing.assert_array_equal(res.channel("force_z_1"), res.u[:, 0])
    sat = np.where(k >= 3, np.abs(g * travel[np.maximum(j, 0) * 5]) > 200, False)
    np.testing.assert_array_equal(res.saturated, sat)


@pytest.mark.parametrize("kernel", KERNELS)
def test_semi_active_only_dissipates(car, short_road, kernel):
    """Skyhook-like law with semi-active clipping: u * v_ext <= 0 at every step (a damper's force)."""
    Dc = np.zeros((8, 2))
    Dc[0, 0] = -3000.0
    law = DiscreteLaw("sky", ("body_z_vel_1", "susp_vel_1"), np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((8, 0)), Dc,
                      period_s=0.001, semi_active=(True,) + (False,) * 7, vrel=("susp_vel_1",) + (None,) * 7)
    res = simulate(car, short_road, law, kernel=kernel)
    assert np.count_nonzero(res.u[:, 0]) > 100  # it does act
    # the extension velocity, by central differences of the travel output (approximate at sign changes)
    v = np.gradient(res.channel("susp_travel_1"), res.dt)
    active = np.abs(res.u[:, 0]) > 1.0
    assert np.mean(res.u[active, 0] * v[active] <= 0) > 0.97  # FD velocity is approximate near sign changes


def test_divergence_raises(car, short_road):
    Dc = np.zeros((8, 1))
    Dc[0, 0] = 5e7  # positive feedback on the body velocity at corner 1
    law = DiscreteLaw("unstable", ("body_z_vel_1",), np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((8, 0)), Dc, period_s=0.001)
    with pytest.raises(SimulationError, match="diverged"):
        simulate(car, short_road, law, force_limit=np.inf)


def test_bad_period(car, short_road):
    law = DiscreteLaw("x", (), np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((8, 0)), np.zeros((8, 0)), period_s=0.0015)
    with pytest.raises(InputError, match="whole multiple"):
        simulate(car, short_road, law)


def test_time_domain_std_matches_stationary(car):
    """A long road's std within a few % of the exact frequency-domain stationary value."""
    spec = road.RoadSpec(duration_s=400.0, dt_s=0.002, seed=11)
    ss = fullcar.state_space(car)
    exact = stationary.stationary_std(ss, spec, car.wheelbase)
    res = simulate(ss, road.generate(spec, car.wheelbase))
    m = res.metrics(drop_s=5.0).std
    for ch in ("seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc",
               "susp_travel_1", "susp_travel_4", "tire_defl_2", "tire_defl_3"):
        assert m[ch] == pytest.approx(exact[ch], rel=0.04), ch


def test_stationary_against_direct_integration():
    """The modal/Simpson integral against an independent one: direct solves on a log grid, trapezoid."""
    from chassiskit.vehicle import preset

    car = preset("wu2014")
    ss = fullcar.state_space(car)
    spec = road.RoadSpec(speed_kmh=72.0, seed=1)
    got = stationary.stationary_std(ss, spec, car.wheelbase, outputs=["body_pitch_acc"])["body_pitch_acc"]
    # independent: trapezoid on a log grid with the full 8x8 input cross-spectral matrix
    v = spec.speed_ms
    f = np.geomspace(spec.band[0] * v, spec.band[1] * v, 40_000)
    H = ss.frequency_response(f, inputs=["zr_1", "zr_2", "zr_3", "zr_4"], outputs=["body_pitch_acc"])[0]
    tau = car.wheelbase / v
    S = road.psd(f / v, spec.vertical_gd0) / v
    GL = H[0] + H[2] * np.exp(-2j * np.pi * f * tau)
    GR = H[1] + H[3] * np.exp(-2j * np.pi * f * tau)
    ref = np.sqrt(scipy.integrate.trapezoid(S * (np.abs(GL) ** 2 + np.abs(GR) ** 2), f))
    assert got == pytest.approx(ref, rel=2e-3)


def test_schur_path_matches_lsim(car, short_road, monkeypatch):
    """With the modal basis refused (condition limit 1), the kernel steps in real Schur form: same result."""
    from chassiskit.ride.engine import coordinates

    monkeypatch.setattr(coordinates, "MODAL_COND_MAX", 1.0)
    ss = fullcar.state_space(car)
    res = simulate(ss, short_road, start="rest")
    sys = scipy.signal.StateSpace(ss.A, ss.B[:, 8:], ss.C, ss.D[:, 8:])
    _, y, _ = scipy.signal.lsim(sys, short_road.r, short_road.t)
    acc = slice(0, 14)
    err = np.abs(res.y[:, acc] - y[:, acc]).max(axis=0) / np.abs(y[:, acc]).max(axis=0)
    assert err.max() < 1e-9


@pytest.mark.parametrize("kernel", KERNELS)
def test_vertical_and_lateral_stay_exactly_uncoupled(car, short_road, kernel):
    """The model couples no vertical state to a lateral one (its A is block diagonal up to ordering), and
    the stepping coordinates are built block by block (simulate.step_coordinates), so a road with no
    lateral input gives lateral outputs that are exactly zero, not rounding noise; and vice versa.
    (An eigenvector basis of the whole matrix mixes the blocks at 1e-13..1e-20 and fails this.)"""
    ss = fullcar.state_space(car)
    lat = [ss.outputs.index(n) for n in ("body_y_acc", "body_yaw_acc")]
    vert = [i for i, n in enumerate(ss.outputs) if not n.startswith("force") and i not in lat]
    only_z = road.WheelInput(short_road.t, short_road.zr, np.zeros_like(short_road.yr))
    only_y = road.WheelInput(short_road.t, np.zeros_like(short_road.zr), short_road.yr)
    rz = simulate(ss, only_z, kernel=kernel)
    ry = simulate(ss, only_y, kernel=kernel)
    assert np.all(rz.y[:, lat] == 0.0) and np.abs(rz.y[:, vert]).max() > 0.1
    assert np.all(ry.y[:, vert] == 0.0) and np.abs(ry.y[:, lat]).max() > 1e-3


def test_step_coordinates_keep_the_models_zeros(car):
    """Independent check of the block form: T tridiagonal, V^-1 Ad V = T, and the input and output
    matrices zero exactly where the physical ones couple nothing (vertical inputs to lateral states)."""
    from chassiskit.ride.discretize import discretize, shift_foh
    from chassiskit.ride.engine.coordinates import step_coordinates
    from chassiskit.ride.engine.prepare import law_arrays

    ss = fullcar.state_space(car)
    Ad, Bu, Bw0, Bw1 = discretize(ss.A, ss.B[:, :8], ss.B[:, 8:], 0.001)
    Bw, _ = shift_foh(Ad, Bu, Bw0, Bw1, ss.C, ss.D[:, 8:])
    la = law_arrays(ss, None, 0.001, Bw1)
    T, V, Vinv, Bu_s, Bw_s, C_s, lower, upper = step_coordinates(Ad, Bu, Bw, ss.C, la)
    assert (lower, upper) == (1, 1)
    assert np.all(np.triu(T, 2) == 0.0) and np.all(np.tril(T, -2) == 0.0)
    np.testing.assert_allclose(Vinv @ Ad @ V, T, atol=1e-12 * np.abs(T).max())
    np.testing.assert_allclose(V @ Vinv, np.eye(28), atol=1e-12)
    # 16 vertical and 12 lateral states: each column of Bw_s (a road input) reaches one block only
    assert np.count_nonzero(Bw_s) == 16 * 4 + 12 * 4
    assert np.count_nonzero(Bu_s) == 16 * 4 + 12 * 4
    yi = [ss.outputs.index(n) for n in ("body_y_acc", "body_yaw_acc")]
    assert np.count_nonzero(C_s[yi]) == 2 * 12


def test_result_is_shaped_as_python_control_shapes_it(car, short_road):
    """As python-control's TimeResponseData: ``time`` (n,), ``outputs`` (n_out, n) with
    ``output_labels``, ``inputs`` (n_act, n) with ``input_labels``; ``y``, ``u`` the same data time-major."""
    import control

    res = simulate(car, short_road, semiactive.skyhook(short_road.dt))
    ss = fullcar.state_space(car)
    n = short_road.t.size
    assert res.time is res.t and res.time.shape == (n,)
    assert res.outputs.shape == (len(ss.outputs), n) and res.output_labels == tuple(ss.outputs)
    assert res.inputs.shape == (8, n) and res.input_labels == fullcar.ACTUATORS
    assert np.shares_memory(res.y, res.outputs) and res.y.shape == (n, len(ss.outputs))
    np.testing.assert_array_equal(res.u, res.inputs.T)
    i = res.output_labels.index("seat_z_acc")
    np.testing.assert_array_equal(res.outputs[i], res.channel("seat_z_acc"))
    # the same layout python-control gives for a MIMO system's forced response
    ref = control.forced_response(control.ss(-np.eye(2), np.eye(2), np.eye(2), 0), T=np.linspace(0, 1, 5), U=np.zeros((2, 5)))
    assert ref.outputs.shape == (2, 5) and ref.time.shape == (5,)
    df = res.to_pandas()
    assert list(df.columns) == list(res.output_labels) and df.index.name == "t_s"
    np.testing.assert_array_equal(df["seat_z_acc"].to_numpy(), res.channel("seat_z_acc"))


def test_plot_goes_through_the_ride_plotting_module(car, short_road, tmp_path):
    """result.plot() draws with chassiskit.ride.plot (physics imports nothing from report/); the
    report's name for the same function stays importable."""
    from chassiskit.report import figures
    from chassiskit.ride import plot

    assert figures.plot_time_histories is plot.plot_time_histories
    res = simulate(car, short_road)
    fig = res.plot(channels=["seat_z_acc", "body_y_acc"], path=tmp_path / "t.png")
    assert len(fig.axes) == 2 and (tmp_path / "t.png").stat().st_size > 0
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_ydata(), res.channel("seat_z_acc"))


def test_blocks_are_scipys_weak_connected_components(car):
    """The dense search labels blocks as scipy.sparse.csgraph.connected_components (weak) does: the same index
    sets in the same order, on the model's discretised matrix and on random patterns (the reference)."""
    from scipy.linalg import expm
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    from chassiskit.ride.engine.coordinates import _blocks

    def reference(M):
        k, label = connected_components(csr_matrix(M != 0), directed=True, connection="weak")
        return [np.flatnonzero(label == c) for c in range(k)]

    rng = np.random.default_rng(4)
    mats = [expm(fullcar.state_space(car).A * 1e-3)]
    for _ in range(200):
        n = int(rng.integers(1, 40))
        mats.append(rng.normal(size=(n, n)) * (rng.random((n, n)) < rng.uniform(0.0, 0.15)))
    for M in mats:
        got, want = _blocks(M), reference(M)
        assert len(got) == len(want) and all(np.array_equal(a, b) for a, b in zip(got, want))
    assert len(_blocks(mats[0])) >= 2  # vertical and lateral: at least two blocks


def test_component_labels_are_scipys_on_law_graphs(car):
    """The law's block grouping sees the components scipy's undirected search finds on the bipartite
    row/column graph of L = [[Cc, Dc], [Ac, Bc]] (centralized, hierarchical and skyhook laws; same labels)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    from chassiskit.ride.control import centralized, hierarchical, semiactive
    from chassiskit.ride.law import component_labels, law_matrix

    for law in (centralized.law(car, 0.001), hierarchical.law(car, 0.001), semiactive.skyhook(0.001)):
        M = law_matrix(law)
        nr, nc = M.shape
        r, c = np.nonzero(M)
        g = coo_matrix((np.ones(r.size), (r, nr + c)), shape=(nr + nc, nr + nc))
        _, want = connected_components(g, directed=False)
        link = np.zeros((nr + nc, nr + nc), dtype=bool)
        link[r, nr + c] = link[nr + c, r] = True
        assert np.array_equal(component_labels(link), want)


def test_plot_time_histories_takes_a_result_a_list_or_a_dict(car, short_road):
    from chassiskit.errors import InputError
    from chassiskit.ride.plot import plot_time_histories

    a = simulate(car, short_road)
    b = simulate(car.replace(susp_damping_z={"front": 1500.0, "rear": 1300.0}), short_road)
    labels = lambda fig: [ln.get_label() for ln in fig.axes[0].lines]  # noqa: E731
    assert labels(plot_time_histories({"soft": a, "firm": b}, channels=["seat_z_acc"])) == ["soft", "firm"]
    assert labels(plot_time_histories([a, b], channels=["seat_z_acc"])) == ["passive (1)", "passive (2)"]
    fig = plot_time_histories(a, channels=["seat_z_acc"])
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_ydata(), a.channel("seat_z_acc"))
    with pytest.raises(InputError, match="results"):
        plot_time_histories([1, 2])
