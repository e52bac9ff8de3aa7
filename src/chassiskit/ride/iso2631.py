"""ISO 2631-1 frequency weightings and the ride-comfort numbers built on them (a_w, VDV, crest factor).

The weightings are the analog filters of ISO 2631-1:1997 Annex A (normative), the same
cascade that ISO 8041 Table 3 gives for measuring instruments. With ``p = j 2 pi f``
[rad/s] and ``w_i = 2 pi f_i``:

* band-limiting high-pass, 2nd-order Butterworth (``Q1 = 1/sqrt(2)``)::

      H_h(p) = 1 / (1 + sqrt(2) w1/p + (w1/p)^2)

* band-limiting low-pass, 2nd-order Butterworth (``Q2 = 1/sqrt(2)``)::

      H_l(p) = 1 / (1 + sqrt(2) p/w2 + (p/w2)^2)

* acceleration-velocity transition (proportional to acceleration below ``f3``, to
  velocity above ``f4``)::

      H_t(p) = (1 + p/w3) / (1 + p/(Q4 w4) + (p/w4)^2)

* upward step (rising about 6 dB per octave between ``f5`` and ``f6``)::

      H_s(p) = (1 + p/(Q5 w5) + (p/w5)^2) / (1 + p/(Q6 w6) + (p/w6)^2) * (w5/w6)^2

and ``W(p) = K H_h H_l H_t H_s``. A frequency given as infinite removes its factor
(``f3 = inf``: numerator of ``H_t`` is 1; ``f4 = inf`` as well: no ``H_t``;
``f5 = f6 = inf``: no ``H_s``).

The functions here are pure: a weighting is named (``"Wk"``, ``"Wd"``, ...) and looked up in
:data:`WEIGHTINGS`; nothing is configured. Two caches, both keyed by the weighting's parameters,
save recomputing: its zeros and poles (:func:`weighting_zpk` hands out copies), and its response
sampled on the grid of an FFT of up to :data:`CACHED_FFT_MAX` points (:func:`_sampled_response`; a
sweep's records share one length); a longer record's response is evaluated afresh, not kept.
"""

from __future__ import annotations

import functools
import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, closest_hint

__all__ = [
    "WEIGHTINGS",
    "WeightingParameters",
    "crest_factor",
    "vdv",
    "weight_signal",
    "weighted_rms",
    "weighting_parameters",
    "weighting_response",
    "weighting_tf",
    "weighting_zpk",
]

_INF = math.inf
_TWO_PI = 2.0 * math.pi
#: Quality factor of both band-limiting Butterworth sections, exactly 1/sqrt(2).
_Q_BAND = 1.0 / math.sqrt(2.0)
#: Zero padding after the record lets the slowest pole decay by this factor before the
#: circular convolution of the FFT wraps around: e^-30 ~ 1e-13, below double rounding of a_w.
_PAD_DECAY_NEPERS = 30.0


@dataclass(frozen=True)
class WeightingParameters:
    """Parameters of one ISO 2631-1 / ISO 8041 frequency weighting.

    Attributes
    ----------
    name : str
        Symbol of the weighting (``"Wk"``).
    f1_hz, f2_hz : float
        Corners of the band-limiting high-pass and low-pass (Butterworth, Q = 1/sqrt(2)) [Hz].
    f3_hz, f4_hz : float
        Zero and pole frequency of the a-v transition [Hz]; ``inf`` removes the term.
    q4 : float
        Quality factor of the a-v transition pole pair [-].
    f5_hz, f6_hz : float
        Zero-pair and pole-pair frequencies of the upward step [Hz]; ``inf`` removes it.
    q5, q6 : float
        Quality factors of the upward step [-].
    gain : float
        Overall gain K [-].
    use : str
        What the weighting is for (ISO 2631-1:1997 Tables 1 and 2, ISO 2631-4:2001).
    """

    name: str
    f1_hz: float
    f2_hz: float
    f3_hz: float
    f4_hz: float
    q4: float
    f5_hz: float
    q5: float
    f6_hz: float
    q6: float
    gain: float
    use: str


# Parameter table: ISO 2631-1:1997 Table A.1 (Annex A, normative), identical to ISO 8041:2005
# Table 3 ("Parameters of the transfer functions of the frequency weightings"); Wb from
# ISO 2631-4:2001 Table A.1 with the exact Q1 of ISO 8041. Checked value by value against the
# ISO 8041 table as reproduced in the Larson Davis HVM200 Reference Manual, Table 3.1
# ("source: ISO 8041"), https://manualshive.com/en/manual/larson-davis/hvm200/3698114?page=33 .
# The curves these parameters give reproduce the one-third-octave factors of ISO 2631-1
# Table 3 (Wk, Wd, Wc) and the reference-frequency factors of ISO 8041 Table 1 (all seven);
# see tests/ride/test_iso2631.py for the values and where they come from.
WEIGHTINGS: dict[str, WeightingParameters] = {
    p.name: p
    for p in (
        WeightingParameters("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0,
                            "vertical (z) at the seat surface, standing, recumbent; health, comfort, perception"),
        WeightingParameters("Wd", 0.4, 100.0, 2.0, 2.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0,
                            "horizontal (x, y) at the seat surface, standing, recumbent; health, comfort, perception"),
        WeightingParameters("Wc", 0.4, 100.0, 8.0, 8.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0,
                            "seat back, fore-and-aft (x); health, comfort"),
        WeightingParameters("We", 0.4, 100.0, 1.0, 1.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0,
                            "rotational (roll, pitch, yaw) at the seat; comfort"),
        WeightingParameters("Wj", 0.4, 100.0, _INF, _INF, 1.0, 3.75, 0.91, 5.32, 0.91, 1.0,
                            "vertical under the head of a recumbent person; comfort"),
        WeightingParameters("Wf", 0.08, 0.63, _INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0,
                            "vertical, motion sickness (0.1 Hz to 0.5 Hz)"),
        WeightingParameters("Wb", 0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024,
                            "vertical, passenger and crew comfort in railway vehicles (ISO 2631-4)"),
    )
}


def weighting_parameters(name: str) -> WeightingParameters:
    """Look up the parameters of a frequency weighting by name.

    Parameters
    ----------
    name : str
        ``"Wk"``, ``"Wd"``, ``"Wc"``, ``"We"``, ``"Wj"``, ``"Wf"`` or ``"Wb"``; the case is ignored.

    Returns
    -------
    WeightingParameters

    Raises
    ------
    InputError
        If the name is unknown; the message suggests the closest valid name.
    """
    if not isinstance(name, str):
        raise InputError(f"must be a weighting name such as 'Wk', got {name!r}", where="argument 'name'")
    by_lower = {key.lower(): key for key in WEIGHTINGS}
    key = name.strip().lower()
    if key in by_lower:
        return WEIGHTINGS[by_lower[key]]
    hint = closest_hint(key, by_lower, cutoff=0.5)
    valid = ", ".join(WEIGHTINGS)
    raise InputError(f"unknown frequency weighting {name!r}{hint} (valid: {valid})", where="argument 'name'")


def _pole_pair(omega: float, q: float) -> np.ndarray:
    """Roots of s^2 + (omega/q) s + omega^2 [rad/s]."""
    return np.roots([1.0, omega / q, omega * omega])


def weighting_zpk(name: str) -> tuple[np.ndarray, np.ndarray, float]:
    """Zeros, poles and gain of an analog weighting filter, in s [rad/s].

    Parameters
    ----------
    name : str
        Weighting name (see :func:`weighting_parameters`).

    Returns
    -------
    z : ndarray of complex
        Zeros [rad/s].
    p : ndarray of complex
        Poles [rad/s], all in the open left half-plane.
    k : float
        Gain, so that ``W(s) = k prod(s - z) / prod(s - p)``.
    """
    z, p, k = _zpk_of(weighting_parameters(name))  # cached by the parameters; the caller gets its own arrays
    return z.copy(), p.copy(), k


@functools.lru_cache(maxsize=32)
def _zpk_of(par: WeightingParameters) -> tuple[np.ndarray, np.ndarray, float]:
    w1, w2 = _TWO_PI * par.f1_hz, _TWO_PI * par.f2_hz
    zeros = [np.zeros(2)]  # H_h: s^2 / (s^2 + w1/Q1 s + w1^2)
    poles = [_pole_pair(w1, _Q_BAND), _pole_pair(w2, _Q_BAND)]
    gain = par.gain * w2 * w2  # H_l: w2^2 / (s^2 + w2/Q2 s + w2^2)
    if math.isfinite(par.f4_hz):
        w4 = _TWO_PI * par.f4_hz
        poles.append(_pole_pair(w4, par.q4))
        gain *= w4 * w4
        if math.isfinite(par.f3_hz):
            w3 = _TWO_PI * par.f3_hz
            zeros.append(np.array([-w3]))
            gain /= w3
    if math.isfinite(par.f5_hz):
        # (1 + p/(Q5 w5) + (p/w5)^2) / (1 + p/(Q6 w6) + (p/w6)^2) * (w5/w6)^2 is exactly
        # (s^2 + w5/Q5 s + w5^2) / (s^2 + w6/Q6 s + w6^2): monic, gain 1.
        zeros.append(_pole_pair(_TWO_PI * par.f5_hz, par.q5))
        poles.append(_pole_pair(_TWO_PI * par.f6_hz, par.q6))
    return np.concatenate(zeros).astype(complex), np.concatenate(poles).astype(complex), float(gain)


def _section(num, den_w: float, den_q: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(b2 s^2 + b1 s + b0) / (s^2 + (w/q) s + w^2)`` as a state space scaled by ``w`` (states of one
    size whatever the corner: ``x1' = w x2``, ``x2' = -w x1 - (w/q) x2 + u``)."""
    b2, b1, b0 = num
    w, a1 = den_w, den_w / den_q
    A = np.array([[0.0, w], [-w, -a1]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[(b0 - b2 * w * w) / w, b1 - b2 * a1]])
    return A, B, C, np.array([[b2]])


def _series(first, second):
    """The state space of ``second`` after ``first`` (one input, one output each)."""
    A1, B1, C1, D1 = first
    A2, B2, C2, D2 = second
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.block([[A1, np.zeros((n1, n2))], [B2 @ C1, A2]])
    return A, np.vstack([B1, B2 @ D1]), np.hstack([D2 @ C1, C2]), D2 @ D1


def weighting_state_space(name: str, band_limit_high: bool = True):
    """An analog weighting as a state space ``(A, B, C, D)`` (one input, one output), a cascade of
    second-order sections (the band-limiting high-pass, the low-pass, the a-v transition, the upward
    step), each scaled by its corner frequency: a model for control design, where a polynomial
    realization of the eighth-order filter would span 1e-1 to 1e7 in its coefficients.

    Parameters
    ----------
    name : str
        Weighting name (see :func:`weighting_parameters`).
    band_limit_high : bool
        Keep the band-limiting low-pass (100 Hz for Wk); ``False`` leaves it out, so a design model has
        no 100 Hz poles: below 20 Hz that changes the gain by less than 2e-3 (the phase by up to
        0.14 rad at 10 Hz, which a quadratic cost on white inputs does not see).

    Returns
    -------
    A, B, C, D : ndarray
        ``w' = A w + B a``, ``a_w = C w + D a`` [the input's unit].

    Examples
    --------
    >>> A, B, C, D = weighting_state_space("Wk")
    >>> s = 2j * np.pi * 1.0
    >>> h = (C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D)[0, 0]
    >>> round(abs(h), 3)
    0.482
    """
    par = weighting_parameters(name)
    w1 = _TWO_PI * par.f1_hz
    parts = [_section((1.0, 0.0, 0.0), w1, _Q_BAND)]
    if band_limit_high:
        w2 = _TWO_PI * par.f2_hz
        parts.append(_section((0.0, 0.0, w2 * w2), w2, _Q_BAND))
    if math.isfinite(par.f4_hz):
        w4 = _TWO_PI * par.f4_hz
        if math.isfinite(par.f3_hz):
            w3 = _TWO_PI * par.f3_hz
            parts.append(_section((0.0, w4 * w4 / w3, w4 * w4), w4, par.q4))
        else:
            parts.append(_section((0.0, 0.0, w4 * w4), w4, par.q4))
    if math.isfinite(par.f5_hz):
        w5, w6 = _TWO_PI * par.f5_hz, _TWO_PI * par.f6_hz
        parts.append(_section((1.0, w5 / par.q5, w5 * w5), w6, par.q6))
    out = parts[0]
    for p in parts[1:]:
        out = _series(out, p)
    A, B, C, D = out
    return A, B, par.gain * C, par.gain * D


def weighting_tf(name: str) -> tuple[np.ndarray, np.ndarray]:
    """Analog transfer function of a weighting as polynomials in s [rad/s].

    Parameters
    ----------
    name : str
        Weighting name (see :func:`weighting_parameters`).

    Returns
    -------
    num, den : ndarray of float
        Coefficients in descending powers of s, as :func:`scipy.signal.freqs` takes them.
        ``Wk`` is of order 5/8. For evaluation prefer :func:`weighting_response`, which works
        from the factored form and does not lose digits to the expanded polynomials.

    Examples
    --------
    >>> num, den = weighting_tf("Wd")
    >>> len(num) - 1, len(den) - 1
    (3, 6)
    """
    from scipy import signal  # here only: scipy.signal costs ~0.5 s to import, and nothing else here needs it

    num, den = signal.zpk2tf(*weighting_zpk(name))
    return np.real(num).astype(float), np.real(den).astype(float)


def _as_frequencies(f_hz) -> np.ndarray:
    try:
        f = np.asarray(f_hz)
    except (TypeError, ValueError) as exc:
        raise InputError(f"must be an array of frequencies [Hz]: {exc}", where="argument 'f_hz'") from None
    if f.dtype.kind not in "iuf":
        raise InputError(f"must be real frequencies [Hz], got dtype {f.dtype}", where="argument 'f_hz'")
    f = f.astype(float)
    if not np.all(np.isfinite(f)):
        raise InputError("must be finite [Hz]; it holds NaN or inf", where="argument 'f_hz'")
    return f


def _roots_product(s: np.ndarray, roots: np.ndarray) -> np.ndarray:
    """``prod_i (s - roots[i])``, multiplied in the order of the roots."""
    acc = np.ones_like(s) if roots.size == 0 else s - roots[0]
    for r in roots[1:]:
        acc *= s - r
    return acc


def _response(zpk: tuple[np.ndarray, np.ndarray, float], f_hz: np.ndarray) -> np.ndarray:
    """``W(j 2 pi f)``: ``scipy.signal.freqs_zpk``'s arithmetic (``k * prod(s - z) / prod(s - p)``, each product
    in root order), bit for bit (tested), without importing scipy.signal and without its (roots, n) temporaries."""
    z, p, k = zpk
    s = 1j * (_TWO_PI * f_hz.ravel())
    h = np.float64(k) * _roots_product(s, np.asarray(z)) / _roots_product(s, np.asarray(p))
    return h.reshape(f_hz.shape)


def weighting_response(name: str, f_hz):
    """Complex gain of an analog weighting at given frequencies.

    Parameters
    ----------
    name : str
        Weighting name (see :func:`weighting_parameters`).
    f_hz : float or array_like
        Frequencies [Hz].

    Returns
    -------
    complex or ndarray of complex
        ``W(j 2 pi f)`` [-] (output acceleration per input acceleration), same shape as
        ``f_hz``. ``abs()`` of it is the weighting factor that ISO 2631-1 Table 3 tabulates.

    Examples
    --------
    >>> round(abs(weighting_response("Wk", 1.0)), 3), round(abs(weighting_response("Wd", 1.0)), 3)
    (0.482, 1.011)
    """
    zpk = weighting_zpk(name)
    f = _as_frequencies(f_hz)
    h = _response(zpk, f)
    return complex(h) if h.ndim == 0 else h


def _check_fs(fs_hz) -> float:
    if isinstance(fs_hz, (bool, np.bool_)) or not isinstance(fs_hz, numbers.Real):
        raise InputError(f"must be a sampling rate [Hz], got {fs_hz!r}", where="argument 'fs_hz'")
    fs = float(fs_hz)
    if not (math.isfinite(fs) and fs > 0.0):
        raise InputError(f"must be a finite sampling rate > 0 [Hz], got {fs_hz!r}", where="argument 'fs_hz'")
    return fs


def _as_signal(x, axis: int) -> tuple[np.ndarray, int]:
    try:
        a = np.asarray(x)
    except (TypeError, ValueError) as exc:
        raise InputError(f"must be an array of samples [m/s^2]: {exc}", where="argument 'x'") from None
    if a.dtype.kind == "c":
        raise InputError("must be real; got complex samples", where="argument 'x'")
    if a.dtype.kind not in "iuf":
        raise InputError(f"must be numeric samples [m/s^2], got dtype {a.dtype}", where="argument 'x'")
    if a.ndim == 0:
        raise InputError("must be an array of samples, got a scalar", where="argument 'x'")
    if isinstance(axis, (bool, np.bool_)) or not isinstance(axis, numbers.Integral) or not -a.ndim <= axis < a.ndim:
        raise InputError(f"must be an axis of x (ndim {a.ndim}), got {axis!r}", where="argument 'axis'")
    axis = int(axis) % a.ndim
    if a.shape[axis] == 0:
        raise InputError("has no samples", where="argument 'x'")
    a = a.astype(float)
    bad = ~np.isfinite(a)
    if bad.any():
        first = tuple(int(i) for i in np.argwhere(bad)[0])
        where_first = first[0] if a.ndim == 1 else first
        raise InputError(
            f"has {int(bad.sum())} non-finite sample(s) (NaN or inf), the first at index {where_first}",
            where="argument 'x'",
        )
    return a, axis


#: Longest FFT whose sampled response is cached [points]: 2^21 (a 34 min record at 1 ms; 16 MB an entry).
CACHED_FFT_MAX = 1 << 21


def _sampled_response(name: str, n_fft: int, fs: float) -> np.ndarray:
    """``W(j 2 pi f)`` on the bins of a real FFT of ``n_fft`` samples at ``fs`` [Hz] (read-only).

    Cached by the weighting's parameters, not its name alone, so a changed :data:`WEIGHTINGS`
    entry is never answered from the cache; above :data:`CACHED_FFT_MAX` points not cached."""
    import scipy.fft  # here, not at the top: checking a weighting's name loads no SciPy

    if n_fft > CACHED_FFT_MAX:
        return _response(weighting_zpk(name), scipy.fft.rfftfreq(n_fft, d=1.0 / fs))
    return _sampled_response_of(name, weighting_parameters(name), n_fft, fs)


@functools.lru_cache(maxsize=8)
def _sampled_response_of(name: str, par: WeightingParameters, n_fft: int, fs: float) -> np.ndarray:
    import scipy.fft

    h = _response(weighting_zpk(name), scipy.fft.rfftfreq(n_fft, d=1.0 / fs))
    h.flags.writeable = False
    return h


def padding_s(name: str) -> float:
    """Time a record is padded by before its FFT weighting [s]: the slowest pole of the weighting
    decays by ``_PAD_DECAY_NEPERS`` nepers in it, so the filter's response wraps around negligibly."""
    zpk = weighting_zpk(name)
    slowest = float(np.min(-zpk[1].real))  # decay rate of the slowest pole [1/s]
    return _PAD_DECAY_NEPERS / slowest


def _weight(a: np.ndarray, fs: float, axis: int, name: str) -> np.ndarray:
    import scipy.fft

    n = a.shape[axis]
    n_pad = int(math.ceil(padding_s(name) * fs))
    n_fft = scipy.fft.next_fast_len(n + n_pad, real=True)
    h = _sampled_response(name, n_fft, fs)
    shape = [1] * a.ndim
    shape[axis] = h.size
    spectrum = scipy.fft.rfft(a, n=n_fft, axis=axis)
    spectrum *= h.reshape(shape)
    y = scipy.fft.irfft(spectrum, n=n_fft, axis=axis)
    del spectrum
    return np.take(y, np.arange(n), axis=axis)


def weight_signal(x, fs_hz: float, name: str, *, axis: int = -1) -> np.ndarray:
    """Frequency-weight a sampled acceleration record.

    Parameters
    ----------
    x : array_like
        Acceleration samples [m/s^2] (for ``"We"``, angular acceleration [rad/s^2]), equally
        spaced in time along ``axis``; the record is taken to start from rest.
    fs_hz : float
        Sampling rate [Hz].
    name : str
        Weighting name (see :func:`weighting_parameters`).
    axis : int, optional
        Time axis of ``x``. Default the last.

    Returns
    -------
    ndarray
        Weighted acceleration [m/s^2], same shape as ``x``.

    Raises
    ------
    InputError
        For non-finite or non-numeric samples, ``fs_hz <= 0`` or an unknown weighting.

    Notes
    -----
    Discretisation: frequency-domain weighting. The record is zero-padded, transformed with a
    real FFT, multiplied bin by bin by the exact analog response ``W(j 2 pi f)`` (magnitude
    and phase) and transformed back. The padding (the slowest pole decays by e^-30 over it,
    about 17 s for Wk, 84 s for Wf) makes the circular convolution a linear one, so the
    result is the causal analog filter started from rest, applied to the band-limited signal
    the samples stand for. Its impulse response is the band-limited version of the analog
    one, which rings slightly before t = 0: the output near the end of the record feels the
    missing future samples, an error that decays like ``|W(fs/2)| / (pi n)`` with the
    distance of n samples from the end and is nil in the interior.

    Measured steady-state gain error against ``|W(f)|`` (sine, RMS over 20 s of whole periods
    after a 20 s switch-on transient, Wk and Wd): below 2e-11 relative at fs = 1000 Hz over
    0.5-80 Hz, where ``|W(500 Hz)|`` is tiny. At fs = 50 Hz the band limit sits where Wk is
    still 0.51, so the end effect shows: with the window ending 2 s before the record does,
    below 1e-6 up to 12.5 Hz, 8e-6 at 20 Hz and 1.4e-4 at 24 Hz; with 20 s to spare, below
    2e-6 right up to 24 Hz.
    For comparison, a bilinear design (``scipy.signal.bilinear_zpk`` of the same zpk,
    prewarped anywhere from 1 Hz to 16 Hz) is 3.4 % low at 80 Hz for fs = 1000 Hz, and at
    fs = 50 Hz is 36-60 % off at 20 Hz and 100 % at Nyquist, because it squeezes the whole
    analog axis, the 100 Hz band limit included, below 25 Hz (bilinear design error measured
    over 400 frequencies, Wk and Wd). The price of the FFT is that
    the filter is not streaming (the whole record is needed) and costs O(n log n) memory
    and time; a record that starts or ends abruptly (a 1 g offset, a shock at t = 0) gives
    the same switch-on transient an analog instrument would.

    A record sampled at fs covers only frequencies below fs/2: at fs = 50 Hz (the 0.02 s road
    step of paper A) the weighting is exact up to 25 Hz, but whatever the vehicle does
    between 25 Hz and 80 Hz, where Wk is still 0.51 to 0.13, is absent from the samples and
    so from a_w. Sample at fs >= 200 Hz to cover the 0.5-80 Hz band of ISO 2631-1.

    Examples
    --------
    >>> import numpy as np
    >>> fs = 1000.0
    >>> t = np.arange(0, 30, 1 / fs)
    >>> y = weight_signal(np.sin(2 * np.pi * 4.0 * t), fs, "Wk")
    >>> round(float(np.max(np.abs(y[20000:]))), 3)  # |Wk(4 Hz)|
    0.967
    """
    par = weighting_parameters(name)
    fs = _check_fs(fs_hz)
    a, ax = _as_signal(x, axis)
    return _weight(a, fs, ax, par.name)


def _prepared(x, fs_hz, name, axis) -> tuple[np.ndarray, float, int]:
    """Validate, then weight unless ``name`` is None (x already weighted)."""
    if name is not None:
        name = weighting_parameters(name).name
    fs = _check_fs(fs_hz)
    a, ax = _as_signal(x, axis)
    return (a if name is None else _weight(a, fs, ax, name)), fs, ax


def _scalar(v: np.ndarray):
    return float(v) if np.ndim(v) == 0 else v


def weighted_rms(x, fs_hz: float, name: str | None = "Wk", *, axis: int = -1):
    """Frequency-weighted r.m.s. acceleration a_w, ISO 2631-1:1997 Formula (1).

    ``a_w = [ (1/T) integral_0^T a_w(t)^2 dt ]^(1/2)`` over the whole record.

    Parameters
    ----------
    x : array_like
        Acceleration samples [m/s^2] along ``axis``.
    fs_hz : float
        Sampling rate [Hz].
    name : str or None, optional
        Weighting name, default ``"Wk"``; ``None`` if ``x`` is already weighted.
    axis : int, optional
        Time axis of ``x``. Default the last.

    Returns
    -------
    float or ndarray
        a_w [m/s^2]; a float for a 1-D record, else an array over the other axes.

    Notes
    -----
    ISO 2631-1 (6.2.1) holds the r.m.s. method sufficient for crest factors up to 9; above
    that, or with occasional shocks, report :func:`vdv` as well.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 10, 1e-3)
    >>> round(weighted_rms(np.sin(2 * np.pi * t), 1000.0, None), 4)  # 1/sqrt(2)
    0.7071
    """
    y, _, ax = _prepared(x, fs_hz, name, axis)
    return _scalar(np.sqrt(np.mean(y * y, axis=ax)))


def vdv(x, fs_hz: float, name: str | None = "Wk", *, axis: int = -1):
    """Vibration dose value, ISO 2631-1:1997 Formula (5).

    ``VDV = [ integral_0^T a_w(t)^4 dt ]^(1/4)``, the fourth-power dose, more sensitive to
    peaks than a_w and accumulating with exposure time (as ``T^(1/4)``).

    Parameters
    ----------
    x : array_like
        Acceleration samples [m/s^2] along ``axis``.
    fs_hz : float
        Sampling rate [Hz]; the integral is the sum times 1/fs [s].
    name : str or None, optional
        Weighting name, default ``"Wk"``; ``None`` if ``x`` is already weighted.
    axis : int, optional
        Time axis of ``x``. Default the last.

    Returns
    -------
    float or ndarray
        VDV [m/s^1.75]; a float for a 1-D record.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 8, 1e-3)
    >>> round(vdv(np.sin(2 * np.pi * t), 1000.0, None), 4)  # (3 * 8 / 8) ** 0.25
    1.3161
    """
    y, fs, ax = _prepared(x, fs_hz, name, axis)
    y2 = y * y  # (y^2)^2, not y**4: NumPy's power calls pow() per sample (0.55 ms of a 10 s record, 30x the products)
    y2 *= y2
    return _scalar((np.sum(y2, axis=ax) / fs) ** 0.25)


def crest_factor(x, fs_hz: float, name: str | None = "Wk", *, axis: int = -1):
    """Crest factor of the weighted acceleration, ISO 2631-1:1997 6.2.1.

    The modulus of the largest instantaneous peak of the frequency-weighted acceleration
    divided by its r.m.s. value.

    Parameters
    ----------
    x : array_like
        Acceleration samples [m/s^2] along ``axis``.
    fs_hz : float
        Sampling rate [Hz].
    name : str or None, optional
        Weighting name, default ``"Wk"``; ``None`` if ``x`` is already weighted.
    axis : int, optional
        Time axis of ``x``. Default the last.

    Returns
    -------
    float or ndarray
        Crest factor [-]; sqrt(2) for a sine. Above 9 the r.m.s. method is not sufficient
        (ISO 2631-1 6.2.2).

    Raises
    ------
    InputError
        If the weighted signal is zero everywhere (crest factor undefined).
    """
    y, _, ax = _prepared(x, fs_hz, name, axis)
    rms = np.sqrt(np.mean(y * y, axis=ax))
    if np.any(rms == 0.0):
        raise InputError("weighted acceleration is zero everywhere; crest factor undefined", where="argument 'x'")
    return _scalar(np.max(np.abs(y), axis=ax) / rms)
