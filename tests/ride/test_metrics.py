import numpy as np
import pytest

from chassiskit.ride import metrics, road
from chassiskit.ride.simulation import simulate


def test_channel_stats_against_numpy(rng):
    y = rng.normal(1.0, 2.0, size=(5000, 3))
    s = metrics.channel_stats(y, ["a", "b", "c"])
    assert s["std"]["b"] == pytest.approx(np.std(y[:, 1]), rel=1e-12)
    assert s["rms"]["c"] == pytest.approx(np.sqrt(np.mean(y[:, 2] ** 2)), rel=1e-12)
    assert s["max_abs"]["a"] == pytest.approx(np.abs(y[:, 0]).max(), rel=0)


def test_exceed_fraction():
    y = np.array([[0.0, 0.2], [0.0, 0.0], [-0.3, 0.0], [0.05, 0.05]])
    assert metrics.exceed_fraction(y, 0.1) == pytest.approx(0.5, abs=0)
    # a sine of amplitude A is beyond a*A for (2/pi) acos(a) of the time (closed form)
    t = np.linspace(0, 100, 1_000_001)
    assert metrics.exceed_fraction(np.sin(2 * np.pi * t), 0.5) == pytest.approx(2 / np.pi * np.arccos(0.5), abs=1e-4)


def test_ride_metrics_structure(car):
    w = road.generate(road.RoadSpec(duration_s=3.0, seed=1), car.wheelbase)
    res = simulate(car, w)
    m = res.metrics()
    assert isinstance(m, metrics.RideMetrics)
    assert isinstance(m.iso2631, metrics.ComfortValues) and isinstance(m.limits, metrics.LimitFractions)
    assert list(m.std) == list(m.rms) == list(m.max_abs) == list(res.output_labels)  # every channel, in output order
    assert m.limits.force_saturated_frac == 0.0  # passive: no actuator
    assert m.std["force_z_1"] == 0.0
    # a_w of the seat is below the unweighted RMS here (Wk < 1 below 4 Hz, where the seat moves)
    assert 0 < m.iso2631.seat_z_aw < m.rms["seat_z_acc"]


def test_ride_metrics_to_dict_is_the_json_structure(car):
    """``to_dict()`` is the ``ride simulate --json`` body's metrics part: these keys in this order, plain
    floats, the same numbers as the fields; ``from_dict`` reads it back to an equal object."""
    import json

    w = road.generate(road.RoadSpec(duration_s=3.0, seed=1), car.wheelbase)
    m = simulate(car, w).metrics(drop_s=0.5)
    d = m.to_dict()
    assert list(d) == ["std", "rms", "max_abs", "iso2631", "limits"]
    assert list(d["iso2631"]) == ["seat_z_aw", "body_z_aw", "body_y_aw", "seat_z_vdv"]
    assert list(d["limits"]) == ["susp_travel_exceed_frac", "tire_defl_exceed_frac", "force_saturated_frac"]
    assert d["iso2631"]["seat_z_vdv"] == m.iso2631.seat_z_vdv and d["limits"]["tire_defl_exceed_frac"] == m.limits.tire_defl_exceed_frac
    assert d["std"] == m.std and d["std"] is not m.std  # a copy: editing the dict leaves the metrics alone
    assert metrics.RideMetrics.from_dict(json.loads(json.dumps(d))) == m  # floats survive JSON exactly
    with pytest.raises(AttributeError):
        m.iso2631.seat_z_aw = 0.0  # frozen


def test_channel_stats_are_numpys_bit_for_bit(rng):
    # the compiled pass sums in NumPy's order for axis-0 reductions: the independent computation is NumPy's
    y = rng.normal(size=(12_345, 22)) * np.logspace(-3, 3, 22) + rng.normal(size=22)
    s = metrics.channel_stats(y, [str(i) for i in range(22)])
    assert np.array_equal(list(s["std"].values()), y.std(axis=0))
    assert np.array_equal(list(s["rms"].values()), np.sqrt(np.mean(y * y, axis=0)))
    assert np.array_equal(list(s["max_abs"].values()), np.abs(y).max(axis=0))
    # a strided view, a column-major array (the kernel's outputs) and its row slice: the same numbers
    for view in (y[::3, ::2], np.asfortranarray(y), np.asfortranarray(y)[100:], np.asfortranarray(y)[:, 3:5]):
        v = metrics.channel_stats(view, [str(i) for i in range(view.shape[1])])
        assert np.array_equal(list(v["std"].values()), np.ascontiguousarray(view).std(axis=0))
        assert np.array_equal(list(v["max_abs"].values()), np.abs(view).max(axis=0))
        lim = float(np.median(np.abs(view)))
        assert metrics.exceed_fraction(view, lim) == float(np.mean(np.any(np.abs(view) > lim, axis=1)))


def test_moments_every_width_and_order_match_numpy_row_order_sums():
    """Both loop orders (rows contiguous; columns four side by side, then one by one) give NumPy's
    axis-0 reductions of the C-ordered array bit for bit, for 1 to 9 columns, a NaN in any column,
    and the limit counts of np.any over the chosen columns."""
    rng = np.random.default_rng(11)
    for m in range(1, 10):
        y = rng.standard_normal((257, m)) * 10.0 ** rng.uniform(-3, 2, m)
        if m > 2:
            y[17, m - 2] = np.nan
        c = np.ascontiguousarray(y)
        cols = np.arange(0, m, 2, dtype=np.int64)
        lim = float(np.nanmedian(np.abs(y)))
        for view in (c, np.asfortranarray(y), np.asfortranarray(y)[5:], c[5:], c[::2], c[::-1], np.asfortranarray(y)[::-1]):
            ref = np.ascontiguousarray(view)
            # NumPy sums a lone contiguous column pairwise: a zero column beside it keeps its row order
            wide = np.column_stack([ref, np.zeros(len(ref))])
            std, rms, mx, fa, fb = metrics._column_moments(view, cols, lim, cols[:1], 2.0 * lim)
            assert np.array_equal(std, wide.std(axis=0)[:m], equal_nan=True)
            assert np.array_equal(rms, np.sqrt(np.mean(wide * wide, axis=0))[:m], equal_nan=True)
            assert np.array_equal(mx, np.abs(ref).max(axis=0), equal_nan=True)
            assert fa == float(np.mean(np.any(np.abs(ref[:, cols]) > lim, axis=1)))
            assert fb == float(np.mean(np.abs(ref[:, cols[0]]) > 2.0 * lim))


def test_channel_stats_nan_propagates():
    y = np.array([[1.0, 2.0], [np.nan, 3.0], [0.5, -4.0]])
    s = metrics.channel_stats(y, ["a", "b"])
    assert np.isnan(s["std"]["a"]) and np.isnan(s["rms"]["a"]) and np.isnan(s["max_abs"]["a"])
    assert s["max_abs"]["b"] == 4.0


def test_ride_metrics_drop_s_is_the_slice(car):
    w = road.generate(road.RoadSpec(duration_s=3.0, seed=2), car.wheelbase)
    res = simulate(car, w)
    m = res.metrics(drop_s=1.0)
    keep = res.t >= res.t[0] + 1.0
    y = res.y[keep]
    i = list(res.output_labels).index("seat_z_acc")
    assert m.std["seat_z_acc"] == float(np.ascontiguousarray(y).std(axis=0)[i])  # row-order sums (NumPy sums a contiguous column pairwise)
    from chassiskit.ride import iso2631

    assert m.iso2631.seat_z_vdv == float(iso2631.vdv(y[:, i], 1.0 / res.dt, "Wk"))
    assert m.iso2631.seat_z_aw == float(iso2631.weighted_rms(y[:, i], 1.0 / res.dt, "Wk"))
    travel = y[:, [list(res.output_labels).index(f"susp_travel_{k}") for k in range(1, 5)]]
    assert m.limits.susp_travel_exceed_frac == float(np.mean(np.any(np.abs(travel) > 0.1, axis=1)))


def test_empty_records_give_nan_and_drop_s_past_the_end_is_refused(car):
    from chassiskit.errors import InputError

    s = metrics.channel_stats(np.zeros((0, 2)), ["a", "b"])
    assert np.isnan(s["std"]["a"]) and np.isnan(s["max_abs"]["b"])  # as NumPy's reductions of nothing
    assert np.isnan(metrics.exceed_fraction(np.zeros((0, 3)), 0.1))
    y = np.array([[0.15, 0.0], [0.0, 0.15], [0.0, 0.25]])
    assert metrics.exceed_fraction(y, np.array([0.1, 0.2])) == pytest.approx(2 / 3, abs=0)  # a limit per column
    res = simulate(car, road.generate(road.RoadSpec(duration_s=1.0, seed=1), car.wheelbase))
    with pytest.raises(InputError, match="drop_s"):
        res.metrics(drop_s=2.0)
    assert res.metrics(drop_s=0.999).std["seat_z_acc"] >= 0.0  # one sample left
