"""FFT lengths and NumPy's transforms against SciPy's (the reference: what the ride models used before)."""

import numpy as np
import pytest
import scipy.fft as sp_fft

from chassiskit.ride.fftlen import next_fast_len


def test_next_fast_len_is_scipys_real_one():
    rng = np.random.default_rng(3)
    sizes = list(range(1, 5001)) + [int(n) for n in rng.integers(5001, 10**12, 2000)]
    assert [next_fast_len(n) for n in sizes] == [sp_fft.next_fast_len(n, real=True) for n in sizes]
    with pytest.raises(ValueError):
        next_fast_len(0)


def test_numpy_real_ffts_are_scipys_bit_for_bit():
    """Every 5-smooth length up to 2^16 and some up to 2^20, forward (also zero-padded, as the ISO weighting
    pads) and back: the road synthesis and the ISO 2631 weighting moved from scipy.fft to numpy.fft."""
    smooth = sorted({2**a * 3**b * 5**c for a in range(20) for b in range(13) for c in range(9)})
    sizes = [n for n in smooth if n <= 1 << 16] + [n for n in smooth if (1 << 16) < n <= 1 << 20][::8]
    rng = np.random.default_rng(4)
    for n in sizes:
        x = rng.standard_normal(n)
        spec = sp_fft.rfft(x)
        assert np.array_equal(np.fft.rfft(x), spec), n
        assert np.array_equal(np.fft.irfft(spec, n=n), sp_fft.irfft(spec, n=n)), n
        m = max(1, n // 3)
        assert np.array_equal(np.fft.rfft(x[:m], n=n), sp_fft.rfft(x[:m], n=n)), n
        assert np.array_equal(np.fft.rfftfreq(n, d=1e-3), sp_fft.rfftfreq(n, d=1e-3)), n
    two = rng.standard_normal((3, 960))  # along an axis of a 2-D record
    assert np.array_equal(np.fft.rfft(two, n=2700, axis=1), sp_fft.rfft(two, n=2700, axis=1))
