"""FFT lengths for the ride models' real transforms (roads, ISO 2631 weightings).

The transforms themselves are ``numpy.fft``'s: NumPy (from 2.0, hence the requirement) and SciPy both
build on the C++ pocketfft, and their ``rfft``/``irfft`` agree bit for bit on every 5-smooth length up to
2^20 (tested, NumPy 2.4.6 and SciPy 1.17.1; NumPy 1.x used an older C pocketfft), while importing
``scipy.fft`` costs a sweep worker's start 0.1 s more (it parses 200 docstrings and imports
``scipy.special``; measured on the 2-core reference machine). NumPy's are ~10 % slower per call
(27,000 points: 0.24 against 0.22 ms), about 0.2 ms of a 10 s case. What NumPy lacks is SciPy's
``next_fast_len(n, real=True)``, the smallest 5-smooth length: :func:`next_fast_len` (tested equal).
"""

from __future__ import annotations


def next_fast_len(n: int) -> int:
    """The smallest ``m >= n`` of the form ``2^a 3^b 5^c`` (``n >= 1``): a fast length for a real FFT,
    as ``scipy.fft.next_fast_len(n, real=True)`` returns it."""
    n = int(n)
    if n < 1:
        raise ValueError(f"a length must be at least 1, got {n}")
    if n <= 6:
        return n
    best = 1 << (n - 1).bit_length()  # the power of two at or above n
    p5 = 1
    while p5 < best:
        p35 = p5
        while p35 < best:
            p2 = 1 << (-(-n // p35) - 1).bit_length()  # the least power of two with p2 * p35 >= n
            best = min(best, p2 * p35)
            p35 *= 3
        p5 *= 5
    return best
