import numpy as np
import pytest
from scipy.integrate import quad

from chassiskit.errors import InputError
from chassiskit.ride import road


def test_class_levels():
    # Reference: ISO 8608:2016 Table 1 geometric means of Gd(n0): A 16, B 64, C 256, D 1024, E 4096 (1e-6 m^3).
    for c, v in zip("ABCDE", (16, 64, 256, 1024, 4096)):
        assert road.class_gd0(c) == pytest.approx(v * 1e-6, rel=1e-12)
    assert road.class_gd0("H") == pytest.approx(16e-6 * 4 ** 7, rel=1e-12)
    assert road.classify(1.1e-3) == "D"
    with pytest.raises(InputError):
        road.class_gd0("Z")


def test_profile_variance_and_welch_psd():
    gd0 = road.class_gd0("D")
    rng = np.random.default_rng(3)
    p = road.synthesize_profile(5000.0, gd0, rng)
    # variance = integral of Gd over the band (closed form of the sum of harmonics)
    var = quad(lambda n: road.psd(n, gd0), *road.DEFAULT_BAND, limit=200)[0]
    assert p.z.var() == pytest.approx(var, rel=0.01)
    n, G = road.welch_psd(p.z, p.dx)
    level, w = road.fit_class(n, G)
    assert level == pytest.approx(gd0, rel=0.05)  # ISO 8608 class D level
    assert w == pytest.approx(2.0, abs=0.05)  # slope -2 (waviness 2)
    assert road.classify(level) == "D"


def _long_grid(length_m, dx):
    """The long-period grid size by its definition: the smallest even 5-smooth N with N dx >= max(length, 20 / n_lo)."""
    from scipy.fft import next_fast_len

    need = max(length_m, 20.0 / road.DEFAULT_BAND[0]) / dx
    return next(n for n in range(int(np.ceil(need)), int(need) + 10_000)
                if n % 2 == 0 and next_fast_len(n, real=True) == n)


def test_profile_is_the_sum_of_its_harmonics():
    """Independent computation of the FFT synthesis: the profile at a few points as the explicit sum
    of cosines sum_k A_k cos(2 pi n_k x + phi_k) over the in-band harmonics, with the amplitudes
    A_k = sqrt(2 Gd(n_k) dn) and the phases phi_k drawn from the same generator (one per harmonic,
    in band or not, in order), so it also pins the seed's phase stream."""
    import math

    gd0 = road.class_gd0("C")
    p = road.synthesize_profile(1000.0, gd0, np.random.default_rng(11))  # over half the 1818 m period: one band
    N = p.z.size
    assert N == _long_grid(1000.0, p.dx)
    dn = 1.0 / (N * p.dx)
    k = np.arange(N // 2 + 1)
    n = k * dn
    lo, hi = road.DEFAULT_BAND
    inband = (n >= lo) & (n <= hi)
    phi = np.random.default_rng(11).uniform(0.0, 2.0 * np.pi, size=k.size)
    A = np.sqrt(2.0 * road.psd(n[inband], gd0) * dn)
    for i in (0, 1, 777, N // 3, N - 1):
        x = i * p.dx
        direct = float(np.sum(A * np.cos(2.0 * np.pi * n[inband] * x + phi[inband])))
        assert p.z[i] == pytest.approx(direct, rel=0, abs=1e-12 * math.sqrt(np.sum(A ** 2)))


@pytest.mark.parametrize("length_m", [40.0, 50.8, 335.0, 404.0, 700.0])  # 50.8, 404: the seam on a long harmonic
def test_short_profile_is_the_sum_of_its_two_bands(length_m):
    """A profile shorter than half the long-wave period, as the explicit sum its docstring defines: the
    long-period harmonics below 20 waves per short period with their own phases, the short period's
    harmonics above with the phase of long harmonic ceil(j N / M); the long band linearly interpolated
    from a grid of >= 64 points per its shortest wave, so the tolerance is the linear-interpolation
    bound h^2 / 8 max|z''| with max|z''| <= sum A (2 pi n)^2. The generator ends one phase per long
    harmonic further on, as the long-period synthesis leaves it."""
    gd0 = road.class_gd0("C")
    rng = np.random.default_rng(11)
    p = road.synthesize_profile(length_m, gd0, rng)
    lo, hi = road.DEFAULT_BAND
    M, dx = p.z.size, p.dx
    assert length_m <= M * dx < 1.1 * length_m + 1.0  # the short period: about the length
    N = _long_grid(length_m, dx)
    assert 2 * M <= N
    dn, dm = 1.0 / (N * dx), 1.0 / (M * dx)
    phi = np.random.default_rng(11).uniform(0.0, 2.0 * np.pi, size=N // 2 + 1)
    j = np.arange(M // 2 + 1)
    nj = j * dm
    short = (nj >= max(lo, 20 * dm)) & (nj <= hi)
    k = np.arange(N // 2 + 1)
    nk = k * dn
    below = k * M < j[short][0] * N if short.any() else True  # k dn < (lowest short harmonic), exactly
    long_ = (nk >= lo) & (nk <= hi) & below
    A_s, A_l = np.sqrt(2 * road.psd(nj[short], gd0) * dm), np.sqrt(2 * road.psd(nk[long_], gd0) * dn)
    phi_s = phi[-((-j[short] * N) // M)]  # ceil(j N / M), exactly
    h = 1.0 / (64 * nk[long_][-1])
    tol = h * h / 8 * np.sum(A_l * (2 * np.pi * nk[long_]) ** 2) + 1e-12 * np.sqrt(np.sum(A_s ** 2) + np.sum(A_l ** 2))
    i = np.unique(np.concatenate([[0, 1, M // 3, M - 1], np.linspace(0, M - 1, 400).astype(int)]))
    x = i[:, None] * dx
    direct = (np.sum(A_s * np.cos(2 * np.pi * nj[short] * x + phi_s), axis=1)
              + np.sum(A_l * np.cos(2 * np.pi * nk[long_] * x + phi[long_]), axis=1))
    err = p.z[i] - direct
    assert np.abs(err).max() <= tol
    # in practice: the interpolation error is below 0.05 % of the long band's std (the bound above is all harmonics in phase)
    assert np.sqrt(np.mean(err ** 2)) < 5e-4 * np.sqrt(np.sum(A_l ** 2) / 2)
    assert rng.uniform() == np.random.default_rng(11).uniform(size=N // 2 + 2)[-1]


def test_short_roads_have_the_long_roads_spectrum():
    """Roads of 335 m (20 s at 60 km/h), 48 seeds: two-band profiles against the first 335 m of one-band
    profiles of 2000 m (another period, so other harmonics and phases: independent samples of the same
    spectrum). The same PSD within the tolerance of the single-profile test above (fitted level 5 %,
    slope 0.05), octave by octave within 10 %, and the same mean variance within the seeds' 95 % interval."""
    from chassiskit.ride.road import Profile

    gd0, L = road.class_gd0("D"), 335.0
    new, old = [], []
    for seed in range(48):
        new.append(road.synthesize_profile(L, gd0, np.random.default_rng(seed)))
        old.append(road.synthesize_profile(2000.0, gd0, np.random.default_rng(seed)))  # > 1818 m: one band
    assert 2 * new[0].z.size <= old[0].z.size
    dx = new[0].dx
    x = np.arange(int(L / dx)) * dx
    zn = np.array([p.at(x) for p in new])
    zo = np.array([Profile(p.z, p.dx).at(x) for p in old])
    nper = 2 ** 14
    n, Gn = road.welch_psd(zn[0], dx, nper)
    Gn = np.mean([road.welch_psd(z, dx, nper)[1] for z in zn], axis=0)
    Go = np.mean([road.welch_psd(z, dx, nper)[1] for z in zo], axis=0)
    for G in (Gn, Go):
        level, w = road.fit_class(n, G, band=(0.05, 2.0))
        assert level == pytest.approx(gd0, rel=0.05) and w == pytest.approx(2.0, abs=0.05)
    for f in (0.0625, 0.125, 0.25, 0.5, 1.0, 2.0):
        sel = (n >= f / np.sqrt(2)) & (n < f * np.sqrt(2))
        assert Gn[sel].mean() == pytest.approx(Go[sel].mean(), rel=0.10), f
    vn, vo = zn.var(axis=1), zo.var(axis=1)
    half = 1.96 * np.hypot(vn.std(ddof=1), vo.std(ddof=1)) / np.sqrt(vn.size)
    assert abs(vn.mean() - vo.mean()) < half


def test_rear_is_front_delayed():
    L = 3.7
    spec = road.RoadSpec(speed_kmh=3.6 * L / 0.2, duration_s=2.0, dt_s=0.001, seed=5)  # delay 0.2 s = 200 steps
    w = road.generate(spec, L)
    d = 200
    np.testing.assert_allclose(w.zr[d:, 2], w.zr[:-d, 0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(w.zr[d:, 3], w.zr[:-d, 1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(w.yr[d:, 2], w.yr[:-d, 0], rtol=0, atol=1e-15)


def test_non_integer_delay_matches_profile():
    spec = road.RoadSpec(speed_kmh=60, duration_s=1.0, dt_s=0.001, seed=9)
    L = 3.7
    w = road.generate(spec, L)
    tr = road.tracks(spec, L + spec.speed_ms * 1.0 + 1.0)
    s = L + spec.speed_ms * w.t
    np.testing.assert_allclose(w.zr[:, 2], tr["z_left"].at(s - L), rtol=0, atol=1e-15)
    np.testing.assert_allclose(w.zr[:, 0], tr["z_left"].at(s), rtol=0, atol=1e-15)


def test_seeded_bit_for_bit():
    spec = road.RoadSpec(duration_s=1.0, seed=42)
    a, b = road.generate(spec, 3.7), road.generate(spec, 3.7)
    assert np.array_equal(a.zr, b.zr) and np.array_equal(a.yr, b.yr)
    c = road.generate(road.RoadSpec(duration_s=1.0, seed=43), 3.7)
    assert not np.array_equal(a.zr, c.zr)


def test_lateral_class_level():
    spec = road.RoadSpec(road_class="D", lateral_class="A", duration_s=200.0, dt_s=0.002, seed=1)
    w = road.generate(spec, 3.7)
    # std ratio between classes D and A: sqrt(1024 / 16) = 8 (same band, same slope)
    assert w.zr.std() / w.yr.std() == pytest.approx(8.0, rel=0.1)


def test_coherence():
    w0 = road.generate(road.RoadSpec(duration_s=300.0, dt_s=0.002, seed=2), 3.7)
    assert abs(np.corrcoef(w0.zr[:, 0], w0.zr[:, 1])[0, 1]) < 0.15  # independent by default
    spec = road.RoadSpec(duration_s=100.0, seed=2, track_coherence=0.8)
    w = road.generate(spec, 3.7)
    assert np.corrcoef(w.zr[:, 0], w.zr[:, 1])[0, 1] == pytest.approx(0.8, abs=0.1)
    assert w.zr[:, 1].std() == pytest.approx(w.zr[:, 0].std(), rel=0.15)


def test_csv_round_trip(tmp_path):
    w = road.generate(road.RoadSpec(duration_s=0.5, seed=1), 3.7)
    p = tmp_path / "road.csv"
    w.to_csv(p)
    r = road.read_wheel_input(p)
    np.testing.assert_allclose(r.zr, w.zr, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(r.t, w.t, rtol=0, atol=1e-12)


HEADER = "t_s,zr_1,zr_2,zr_3,zr_4,yr_1,yr_2,yr_3,yr_4\n"
ROW = "{t},0,0,0,0,0,0,0,0\n"


@pytest.mark.parametrize("text,match", [
    ("", "file is empty"),
    (HEADER, "at least 2 data rows"),
    ("t_s,zr_1,zr_2,zr_3,zr_4,yr_1,yr_2,yr_3\n" + ROW.format(t=0), "missing column.*yr_4"),
    (HEADER.strip() + ",speed\n", "unknown column 'speed'"),
    (HEADER.replace("zr_3", "zr3"), "unknown column 'zr3' \\(did you mean 'zr_3'"),
    (HEADER + ROW.format(t=0) + "0.001,0,0,x,0,0,0,0,0\n", "line 3, column zr_3: not a number"),
    (HEADER + ROW.format(t=0) + "0.001,0,0,0,nan,0,0,0,0\n", "line 3, column zr_4: not finite"),
    (HEADER + ROW.format(t=0) + "0.001,0,0\n", "line 3: expected 9 fields, got 3"),
    (HEADER + ROW.format(t=0) + ROW.format(t=0.002) + ROW.format(t=0.001), "line 4, column t_s: time not increasing"),
    (HEADER + "".join(ROW.format(t=t) for t in (0, 0.001, 0.002, 0.004)), "line 5, column t_s: time step not uniform"),
    (HEADER.replace(",", ";") + ROW.format(t=0).replace(",", ";"), "wrong delimiter"),
])
def test_csv_errors(tmp_path, text, match):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(InputError, match=match) as e:
        road.read_wheel_input(p)
    assert "bad.csv" in str(e.value)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        road.read_wheel_input(tmp_path / "nope.csv")


def test_road_sampled_every_20_ms_is_the_linear_interpolation_of_its_samples():
    """Paper A Sec. 4 item 6: the road is known every 0.02 s, interpolated in between."""
    from chassiskit.ride import road as r

    spec = r.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60, duration_s=1.0, seed=2, dt_s=0.001)
    full = r.generate(spec, 3.7)
    s = r.generate(r.RoadSpec(**{**spec.__dict__, "sample_s": 0.02}), 3.7)
    k = np.arange(0, len(full.t), 20)  # the 0.02 s samples are kept exactly
    np.testing.assert_array_equal(s.zr[k], full.zr[k])
    np.testing.assert_array_equal(s.yr[k], full.yr[k])
    # between two samples: the straight line (hand formula at 7 ms past a sample)
    j = 20 * 13 + 7
    a, b = full.zr[20 * 13], full.zr[20 * 14]
    np.testing.assert_allclose(s.zr[j], a + (b - a) * 7 / 20, rtol=1e-12)
    # and it is not the full-rate road (the content above 25 Hz is gone)
    assert np.max(np.abs(s.zr - full.zr)) > 1e-5
    with pytest.raises(InputError, match="between the time step"):
        r.RoadSpec(road_class="D", dt_s=0.001, duration_s=1.0, sample_s=0.0005)


def _numpy_at(z, dx, s):
    """The NumPy expression Profile.at evaluated before it was compiled (the reference for its bits)."""
    length = z.size * dx
    u = np.mod(np.asarray(s, dtype=float), length) / dx
    i = np.floor(u).astype(np.int64)
    frac = u - i
    i %= z.size
    j = (i + 1) % z.size
    return z[i] * (1.0 - frac) + z[j] * frac


def test_profile_at_is_the_numpy_expression_bit_for_bit():
    rng = np.random.default_rng(5)
    prof = road.Profile(rng.normal(size=1000), 0.0110406)
    L = prof.length
    s = np.concatenate([rng.uniform(-3 * L, 5 * L, 20_000), [0.0, L, -L, 2 * L, L - 1e-12, -1e-300, prof.dx * 999.9999999],
                        np.arange(50) * prof.dx])
    assert np.array_equal(prof.at(s), _numpy_at(prof.z, prof.dx, s))
    assert prof.at(np.array([[0.0, L / 2]])).shape == (1, 2)


def test_phase_stream_skip_is_drawing():
    from chassiskit.ride.road import _skip_doubles

    for bitgen in (np.random.PCG64, np.random.MT19937):  # advance, and the drawing fallback
        for half in (False, True):  # with a buffered 32-bit half (advance would drop it): drawn instead
            a, b = np.random.Generator(bitgen(11)), np.random.Generator(bitgen(11))
            if half:
                a.integers(0, 10, dtype=np.int32), b.integers(0, 10, dtype=np.int32)
            a.uniform(0, 1, 7)
            _skip_doubles(a, 12_345)
            b.uniform(0, 1, 7 + 12_345)
            assert np.array_equal(a.integers(0, 2**31, 5, dtype=np.int32), b.integers(0, 2**31, 5, dtype=np.int32))
            assert np.array_equal(a.uniform(0, 1, 100), b.uniform(0, 1, 100))
    a, b = np.random.RandomState(3), np.random.RandomState(3)  # a legacy generator: drawn
    _skip_doubles(a, 1000)
    b.uniform(0, 1, 1000)
    assert np.array_equal(a.uniform(0, 1, 10), b.uniform(0, 1, 10))
    prof = road.synthesize_profile(50.0, 1e-5, np.random.RandomState(0))  # as it took one before
    assert isinstance(prof.at(1.25), np.floating)


def test_band_bins_are_the_mask():
    from chassiskit.ride.road import _band_bins

    rng = np.random.default_rng(3)
    for _ in range(300):
        n_bins = int(rng.integers(2, 5000))
        dn = float(rng.uniform(1e-4, 0.1))
        lo = float(rng.uniform(0, n_bins * dn))
        hi = lo + float(rng.uniform(0, n_bins * dn))
        if rng.random() < 0.2:  # on a bin exactly
            lo = int(rng.integers(0, n_bins)) * dn
        n = np.arange(n_bins) * dn
        idx = np.flatnonzero((n >= lo) & (n <= hi))
        k_lo, k_hi = _band_bins(lo, hi, dn, n_bins)
        if idx.size:
            assert (k_lo, k_hi) == (idx[0], idx[-1])
        else:
            assert k_lo > k_hi
