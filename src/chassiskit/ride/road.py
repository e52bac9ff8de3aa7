"""ISO 8608 random road profiles, the two tracks, the wheelbase delay, and wheel-input files.

ISO 8608:2016 displacement PSD ``Gd(n) = Gd(n0) (n / n0)^-w`` with ``n0 = 0.1 cycles/m``,
waviness ``w = 2``; class geometric means ``Gd(n0) = 16e-6 * 4^k m^3`` for classes A..H
(k = 0..7). Profiles are synthesized as a sum of harmonics with the exact PSD amplitude
``a_k = sqrt(2 Gd(n_k) dn)`` and uniform random phases (ISO 8608 Annex, the usual
"harmonic superposition"), on a periodic spatial grid evaluated by an inverse FFT. The harmonics
are those of a period of at least 20 of the longest waves (1818 m for the default band); a road
shorter than half of it takes its shorter waves from a period of its own length (same spectrum, a
tenth of the work for 10 s at 60 km/h): see :func:`synthesize_profile`. Every grid has the smallest
even 5-smooth size of at least the points it needs (e.g. 180000 points for 116 s at 60 km/h).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .. import defaults
from ..conventions import CORNER_IS_REAR, CORNER_TRACK
from ..csvread import read_numbers
from ..errors import InputError, closest_hint

N0 = 0.1  #: ISO 8608 reference spatial frequency [cycles/m]
CLASSES = "ABCDEFGH"
#: Fastest speed of a generated road [km/h]: beyond the fastest production cars (~490 km/h). A road's
#: length, and its memory, grows with the speed: 1e12 km/h asked for terabytes.
MAX_SPEED_KMH = 600.0
DEFAULT_BAND = (0.011, 2.83)  #: default spatial band [cycles/m] (ISO 8608 Table 1 range)
WAVINESS = 2.0


def class_gd0(road_class: str) -> float:
    """ISO 8608 geometric-mean ``Gd(n0)`` of a class [m^3]: 16e-6 * 4^k, k = 0 (A) .. 7 (H)."""
    c = str(road_class).strip().upper()
    if len(c) != 1 or c not in CLASSES:
        raise InputError(f"road class must be one of {', '.join(CLASSES)}, got {road_class!r}", where="road class")
    return 16e-6 * 4.0 ** CLASSES.index(c)


def classify(gd0: float) -> str:
    """The ISO 8608 class whose band (geometric limits, factor 2 around the mean) holds ``Gd(n0)`` [m^3]."""
    k = math.log(gd0 / 16e-6, 4.0)
    return CLASSES[int(min(max(round(k), 0), 7))]


def psd(n, gd0: float, waviness: float = WAVINESS) -> np.ndarray:
    """One-sided displacement PSD ``Gd(n)`` [m^3] at spatial frequencies ``n`` [cycles/m]."""
    n = np.asarray(n, dtype=float)
    return gd0 * (n / N0) ** (-waviness)


@dataclass(frozen=True)
class Profile:
    """A periodic spatial profile: heights ``z`` [m] at ``x = k dx`` [m], period ``len(z) dx``."""

    z: np.ndarray
    dx: float

    @property
    def length(self) -> float:
        return self.z.size * self.dx

    def at(self, s: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Heights at positions ``s`` [m] (linear interpolation on the periodic grid); written into ``out``
        (a float array of ``s.size``, strided allowed) when given, and returned."""
        s = np.asarray(s, dtype=float)
        dst = np.empty(s.size) if out is None else out
        _periodic_interp_compiled()(np.ascontiguousarray(s.ravel()), np.asarray(self.z, dtype=float), float(self.dx), dst)
        return dst if out is not None else dst.reshape(s.shape)[()]  # a scalar position: a NumPy scalar


def _periodic_interp(s, z, dx, out):  # pragma: no cover - compiled (numba; its bits tested against the NumPy expression)
    """``out[:] = z`` (period ``L = z.size dx``) linearly interpolated at ``s`` [m], element by element as the
    NumPy expression ``u = mod(s, L) / dx; i = floor(u); f = u - i; z[i % N] (1 - f) + z[(i + 1) % N] f``
    computes it (the same operations in the same order: the same bits), in one pass without temporaries.
    The common case takes shortcuts with equal results: ``mod(s, L)`` is ``s`` for ``0 <= s < L``, floor
    of ``u >= 0`` is its truncation, and ``i % N`` of ``0 <= i < N`` is ``i``. ``out`` may be strided."""
    n = z.size
    length = n * dx
    for k in range(s.size):
        x = s[k]
        if not (0.0 <= x < length):
            x = x % length
        u = x / dx
        i = np.int64(u) if u >= 0.0 else np.int64(np.floor(u))
        frac = u - i
        if i < 0 or i >= n:
            i %= n
        j = i + 1
        if j >= n:
            j -= n
        out[k] = z[i] * (1.0 - frac) + z[j] * frac


@functools.cache
def _periodic_interp_compiled():
    """:func:`_periodic_interp` compiled on first use (numba is imported then, not with this module)."""
    import numba

    return numba.njit(cache=True)(_periodic_interp)


#: Waves of the longest wavelength a synthesized period holds (its lowest harmonic is the 20th).
WAVES_PER_PERIOD = 20
#: Grid points of a generated profile per shortest wavelength.
SAMPLES_PER_WAVELENGTH = 32


def synthesize_profile(length_m: float, gd0: float, rng: np.random.Generator, *, band=DEFAULT_BAND,
                       waviness: float = WAVINESS, samples_per_wavelength: int = SAMPLES_PER_WAVELENGTH) -> Profile:
    """A random ISO 8608 profile at least ``length_m`` long [m].

    The harmonics of a period ``P_long >= 20 / n_lo`` (20 of the longest waves; ``length_m`` if longer)
    with ``a_k = sqrt(2 Gd(n_k) dn)`` and one uniform phase each, drawn in order from ``rng``.
    A profile at least half that period long is that sum itself, on the grid of ``P_long``.
    A shorter one costs what its length costs, with the same spectrum: the waves with at least 20
    periods in ``length_m`` (``n >= 20 / P``, ``P >= length_m`` the short period) are the harmonics of
    ``P``, the longer ones those of ``P_long`` on a coarser grid, linearly interpolated onto the fine one.
    Both take their phases from the same stream: the long band the very phases of the long-period
    profile (so its long waves are that profile's), each short harmonic ``k`` the phase of the long
    harmonic ``ceil(k P_long / P)`` (distinct, above the long band's). The generator ends where the
    long-period synthesis leaves it. Rectangle rule in both bands, hence the same variance per band
    within the accuracy of 20 waves per period.

    The profile repeats with its array's period ``len(z) dx >= length_m``; a short (two-band) profile
    is continuous only within that period (its long waves do not repeat there).

    Parameters
    ----------
    length_m : float
        Minimum length needed [m].
    gd0 : float
        ``Gd(n0)`` [m^3].
    rng : numpy.random.Generator
        Source of the phases.
    band : (float, float)
        Spatial band [cycles/m]; harmonics outside it are zero.
    samples_per_wavelength : int
        Grid points per shortest wavelength (linear interpolation between them; twice as many for the
        long band of a short profile, which is interpolated onto the fine grid first).
    """
    n_lo, n_hi = band
    if not (0 < n_lo < n_hi):
        raise InputError(f"spatial band must satisfy 0 < low < high, got {band}", where="band")
    dx = 1.0 / (samples_per_wavelength * n_hi)
    N = _grid_size(max(length_m, WAVES_PER_PERIOD / n_lo) / dx)
    dn = 1.0 / (N * dx)
    n_bins = N // 2 + 1
    k_lo, k_hi = _band_bins(n_lo, n_hi, dn, n_bins)
    amp = lambda k, step: np.sqrt(2.0 * psd(k * step, gd0, waviness) * step)  # noqa: E731
    short = _short_band(length_m, dx, N, n_lo, n_hi, k_hi, samples_per_wavelength)
    if short is None:  # the long-period profile itself
        # One phase per harmonic, in band or not, is the seed's stream: the phases beyond the band are skipped
        # (PCG64 advanced past them: the same stream, not drawn), the ones below it drawn and unused.
        phase = rng.uniform(0.0, 2.0 * np.pi, size=k_hi + 1)
        _skip_doubles(rng, n_bins - (k_hi + 1))
        return Profile(_irfft_band(N, k_lo, phase[k_lo:], amp(np.arange(k_lo, k_hi + 1), dn)), dx)
    M, j, src, k_top = short
    n_draw = max(k_hi + 1, int(src[-1]) + 1 if src.size else 0)
    phase = rng.uniform(0.0, 2.0 * np.pi, size=n_draw)
    _skip_doubles(rng, n_bins - n_draw)
    dm = 1.0 / (M * dx)
    z = _irfft_band(M, int(j[0]) if j.size else 0, phase[src], amp(j, dm))
    if k_lo <= k_top:  # the long band, on a grid of 2 x samples_per_wavelength per its shortest wave (interpolated twice)
        Nc = _grid_size(2 * samples_per_wavelength * k_top)
        coarse = _irfft_band(Nc, k_lo, phase[k_lo:k_top + 1], amp(np.arange(k_lo, k_top + 1), dn))
        z += Profile(coarse, N * dx / Nc).at(np.arange(M) * dx)
    return Profile(z, dx)


def _short_band(length_m: float, dx: float, N: int, n_lo: float, n_hi: float, k_hi: int, samples_per_wavelength: int):
    """The plan of a two-band profile (see :func:`synthesize_profile`), or None for the long-period one:
    ``(M, j, src, k_top)``, the short period's grid size, its harmonics in band with at least 20 waves,
    the long harmonic whose phase each takes, and the last long harmonic below them. None too when the
    long band's grid would be no smaller than the long period's own (a road of a few metres)."""
    M = _grid_size(length_m / dx)
    if 2 * M > N:
        return None
    dm, n_bins = 1.0 / (M * dx), N // 2 + 1
    j_lo, j_hi = _band_bins(max(n_lo, WAVES_PER_PERIOD * dm), n_hi, dm, M // 2 + 1)
    j = np.arange(j_lo, j_hi + 1)
    # the last long harmonic below the short band's lowest, in integers: k dn < j_lo dm  <=>  k M < j_lo N
    k_top = min(k_hi, (j_lo * N - 1) // M) if j.size else k_hi
    src = -((-j * N) // M)  # ceil(j N / M) > k_top; N / M >= 2: strictly increasing
    if src.size and src[-1] >= n_bins:  # a grid without room above the band (few samples per wave)
        return None
    if 2 * samples_per_wavelength * k_top >= N:
        return None
    return M, j, src, k_top


def _grid_size(points: float) -> int:
    """The smallest even 5-smooth size of at least ``points`` (an FFT-friendly one: ``next_fast_len`` may be
    odd, and one plus it can be twice a large prime, 10x slower; the same size as ``next_fast_len``'s
    whenever that is even)."""
    import scipy.fft  # here, not at the top: reading a road spec (planning a sweep) loads no SciPy

    return 2 * scipy.fft.next_fast_len(max(int(math.ceil(points / 2.0)), 1), real=True)


def _irfft_band(n: int, k0: int, phase: np.ndarray, amp: np.ndarray) -> np.ndarray:
    """``sum_k amp_k cos(2 pi k i / n + phase_k)`` for ``k = k0 .. k0 + len(amp) - 1`` at ``i = 0 .. n - 1``,
    by an inverse real FFT of the nonzero bins only."""
    import scipy.fft

    spec = np.zeros(n // 2 + 1, dtype=complex)
    if amp.size:
        spec[k0:k0 + amp.size] = 0.5 * n * amp * np.exp(1j * phase[:amp.size])
    return scipy.fft.irfft(spec, n=n)


def _band_bins(n_lo: float, n_hi: float, dn: float, n_bins: int) -> tuple[int, int]:
    """First and last bin ``k`` (of ``0 .. n_bins - 1``) with ``n_lo <= k dn <= n_hi``, by the very float
    comparisons of the mask ``(k * dn >= n_lo) & (k * dn <= n_hi)`` (``k_lo > k_hi``: none)."""
    k_lo = min(max(int(math.ceil(n_lo / dn)) - 2, 0), n_bins)
    while k_lo < n_bins and k_lo * dn < n_lo:
        k_lo += 1
    while k_lo > 0 and (k_lo - 1) * dn >= n_lo:
        k_lo -= 1
    k_hi = min(max(int(n_hi / dn) + 2, -1), n_bins - 1)
    while k_hi >= 0 and k_hi * dn > n_hi:
        k_hi -= 1
    while k_hi + 1 < n_bins and (k_hi + 1) * dn <= n_hi:
        k_hi += 1
    return k_lo, k_hi


def _skip_doubles(rng, count: int) -> None:
    """Move ``rng`` past ``count`` uniform doubles (one 64-bit output each), leaving it as drawing them would.

    A ``Generator`` on PCG64 (``default_rng``'s) advances without drawing, unless it holds a buffered
    32-bit half (``advance`` would drop it); any other generator, or a ``RandomState``, draws them."""
    if count <= 0:
        return
    bitgen = getattr(rng, "bit_generator", None)
    if type(bitgen) is np.random.PCG64 and not bitgen.state.get("has_uint32", 0):
        bitgen.advance(count)
    else:
        rng.uniform(0.0, 1.0, size=count)


@dataclass(frozen=True)
class RoadSpec:
    """What road to generate. Classes A..H or an explicit ``Gd(n0)`` [m^3] per direction.

    ``track_coherence`` (0..1) correlates the right track with the left one at all
    wavelengths: right = rho * left + sqrt(1 - rho^2) * independent (same PSD; coherence rho^2).
    Errors name the field (``where="dt_s"``); the CLI shows its flag.
    """

    road_class: str | None = defaults.ROAD_CLASS
    lateral_class: str | None = defaults.LATERAL_CLASS
    speed_kmh: float = defaults.SPEED_KMH
    duration_s: float = defaults.DURATION_S
    dt_s: float = defaults.DT_S
    seed: int = defaults.SEED
    gd0: float | None = None
    lateral_gd0: float | None = None
    band: tuple[float, float] = DEFAULT_BAND
    waviness: float = WAVINESS
    track_coherence: float = defaults.TRACK_COHERENCE
    lateral: bool = True
    #: Road known every ``sample_s`` [s] only, linearly interpolated in between (paper A Sec. 4
    #: item 6: 0.02 s); ``None``: every time step. See :func:`sampled`.
    sample_s: float | None = None

    def __post_init__(self):
        for name in ("speed_kmh", "duration_s", "dt_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"must be a positive number, got {v!r}", where=name)
        if self.speed_kmh > MAX_SPEED_KMH:
            raise InputError(f"{self.speed_kmh:g} km/h is beyond any road vehicle (at most {MAX_SPEED_KMH:g} km/h); "
                             "the speed is in km/h", where="speed_kmh")
        if self.sample_s is not None and not (isinstance(self.sample_s, (int, float)) and math.isfinite(self.sample_s)
                                              and self.dt_s <= self.sample_s <= self.duration_s):
            raise InputError(f"must be between the time step {self.dt_s:g} s and the duration {self.duration_s:g} s, "
                             f"got {self.sample_s!r}", where="sample_s")
        if not 0.0 <= self.track_coherence <= 1.0:
            raise InputError(f"must be in [0, 1], got {self.track_coherence}", where="track_coherence")
        if self.dt_s > self.duration_s:
            raise InputError(f"the time step {self.dt_s:g} s is longer than the duration {self.duration_s:g} s",
                             where="dt_s")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or not 0 <= self.seed < 2**63:
            raise InputError(f"must be an integer from 0 to 2^63 - 1, got {self.seed!r}", where="seed")
        if self.duration_s / self.dt_s > 5e7:
            raise InputError("duration / dt exceeds 5e7 steps", where="duration_s")
        for name in ("gd0", "lateral_gd0"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise InputError(f"must be a positive number [m^3], got {v!r}", where=name)
        for name, needed in (("road_class", self.gd0 is None), ("lateral_class", self.lateral and self.lateral_gd0 is None)):
            if needed:
                try:
                    class_gd0(getattr(self, name))
                except InputError as exc:
                    raise InputError(exc.detail, where=name) from None

    @property
    def speed_ms(self) -> float:
        return self.speed_kmh / 3.6

    @property
    def vertical_gd0(self) -> float:
        return self.gd0 if self.gd0 is not None else class_gd0(self.road_class)

    @property
    def horizontal_gd0(self) -> float:
        return self.lateral_gd0 if self.lateral_gd0 is not None else class_gd0(self.lateral_class)


@dataclass(frozen=True)
class WheelInput:
    """Road inputs at the four wheels on a uniform time grid.

    ``t`` [s] shape (n,); ``zr`` and ``yr`` [m] shape (n, 4), corners 1..4.
    """

    t: np.ndarray
    zr: np.ndarray
    yr: np.ndarray
    #: The time step [s] when ``t[1] - t[0]`` is not it to float resolution (a clock near 1e8 s); None: that difference.
    step: float | None = None

    @property
    def dt(self) -> float:
        """Time step [s]: ``step``, or ``t[1] - t[0]``."""
        return self.step if self.step is not None else float(self.t[1] - self.t[0])

    @property
    def r(self) -> np.ndarray:
        """The 8 road inputs side by side, shape (n, 8), in the order zr_1..4, yr_1..4.

        A new array, except for a generated road, whose ``zr`` and ``yr`` are the two halves of one
        (n, 8) array: that array itself (a long road's inputs are not held twice), so writing into it
        changes ``zr`` and ``yr``; take ``np.array(w.r)`` for a copy to modify."""
        base = self.zr.base
        if (isinstance(base, np.ndarray) and base is self.yr.base and base.shape == (self.t.size, 8)
                and base.dtype == np.float64 and base.flags.c_contiguous
                and _address(self.zr) == _address(base) and _address(self.yr) == _address(base) + 4 * base.itemsize):
            return base
        return np.hstack([self.zr, self.yr])

    def to_csv(self, path) -> None:
        """Write ``t_s, zr_1..zr_4, yr_1..yr_4`` [s, m]."""
        header = ",".join(WHEEL_INPUT_COLUMNS)
        data = np.column_stack([self.t, self.zr, self.yr])
        np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.10g")


def _address(a: np.ndarray) -> int:
    return a.__array_interface__["data"][0]


#: Largest wheel input a road file may hold [m]: ISO 8608 class H over 10 km stays within a few metres.
MAX_ABS_INPUT_M = 100.0
#: Largest time a road file may hold [s] (about 30 years).
MAX_ABS_TIME_S = 1e9
#: Smallest time step of a road file [s].
MIN_STEP_S = 1e-7

WHEEL_INPUT_COLUMNS = ("t_s", "zr_1", "zr_2", "zr_3", "zr_4", "yr_1", "yr_2", "yr_3", "yr_4")


def tracks(spec: RoadSpec, length_m: float) -> dict[str, Profile]:
    """The four spatial profiles (``z_left, z_right, y_left, y_right``), drawn in that order from ``seed``."""
    rng = np.random.default_rng(spec.seed)
    zl = synthesize_profile(length_m, spec.vertical_gd0, rng, band=spec.band, waviness=spec.waviness)
    zr = synthesize_profile(length_m, spec.vertical_gd0, rng, band=spec.band, waviness=spec.waviness)
    out = {"z_left": zl, "z_right": _cohere(zl, zr, spec.track_coherence)}
    if spec.lateral:
        yl = synthesize_profile(length_m, spec.horizontal_gd0, rng, band=spec.band, waviness=spec.waviness)
        yr = synthesize_profile(length_m, spec.horizontal_gd0, rng, band=spec.band, waviness=spec.waviness)
        out.update(y_left=yl, y_right=_cohere(yl, yr, spec.track_coherence))
    return out


def _cohere(left: Profile, indep: Profile, rho: float) -> Profile:
    if rho == 0.0:
        return indep
    return Profile(rho * left.z + math.sqrt(1.0 - rho * rho) * indep.z, left.dx)


def generate(spec: RoadSpec, wheelbase_m: float) -> WheelInput:
    """Wheel inputs for a vehicle driving at constant speed over the two tracks.

    Front wheels are at travelled distance ``s = L + v t``, rear wheels at ``s - L``
    (``L`` the wheelbase [m]), so each rear wheel sees its front wheel's input delayed by
    ``L / v``. Corners 1, 3 run on the left track, 2, 4 on the right.
    """
    if not (math.isfinite(wheelbase_m) and wheelbase_m > 0):
        raise InputError(f"wheelbase must be positive, got {wheelbase_m}", where="vehicle")
    n = int(round(spec.duration_s / spec.dt_s)) + 1
    t = np.arange(n) * spec.dt_s
    v = spec.speed_ms
    s_front = wheelbase_m + v * t
    need = wheelbase_m + v * t[-1] + 1.0
    pr = tracks(spec, need)
    r = np.zeros((n, 8))  # zr_1..4, yr_1..4 as one array (WheelInput.r returns it, no copy)
    zr, yr = r[:, :4], r[:, 4:]
    names = ("left", "right")
    for i in range(4):
        s = s_front - (wheelbase_m if CORNER_IS_REAR[i] else 0.0)
        side = names[CORNER_TRACK[i]]
        pr[f"z_{side}"].at(s, out=zr[:, i])
        if spec.lateral:
            pr[f"y_{side}"].at(s, out=yr[:, i])
    w = WheelInput(t, zr, yr)
    return w if spec.sample_s is None else sampled(w, spec.sample_s)


def generation_bytes(spec: RoadSpec, wheelbase_m: float) -> float:
    """Peak memory of :func:`generate` [bytes], from the sizes alone: the wheel inputs (``n x 8``,
    twice with ``sample_s``), the spatial profiles kept (two or four tracks on the grid of
    :func:`synthesize_profile`) and one profile's synthesis (its harmonics and FFT: about 7 values a
    grid point); checked against measured peaks in ``tests/ride/test_footprint.py``."""
    n = spec.duration_s / spec.dt_s + 1
    length = wheelbase_m + spec.speed_ms * spec.duration_s + 1.0
    dx = 1.0 / (SAMPLES_PER_WAVELENGTH * spec.band[1])  # synthesize_profile's grid
    points = max(length, WAVES_PER_PERIOD / spec.band[0]) / dx
    n_tracks = 4 if spec.lateral else 2
    wheels = n * 8 * 8 * (2 if spec.sample_s is not None else 1)
    return wheels + points * 8 * (n_tracks + 7)


def sampled(w: WheelInput, sample_s: float) -> WheelInput:
    """``w`` as known every ``sample_s`` [s] only (its values at ``t0 + j sample_s``), linearly
    interpolated onto its own time grid: paper A's road (sampled every 0.02 s, "the road value at
    the time the computation finishes is interpolated", Sec. 4 item 6). The last sample is at or
    after the end, so nothing is extrapolated."""
    t0, t1 = float(w.t[0]), float(w.t[-1])
    ts = t0 + np.arange(int(np.ceil((t1 - t0) / sample_s - 1e-9)) + 1) * sample_s
    ts = np.minimum(ts, t1)
    at = lambda col: np.interp(w.t, ts, np.interp(ts, w.t, col))
    return WheelInput(w.t.copy(), np.column_stack([at(c) for c in w.zr.T]), np.column_stack([at(c) for c in w.yr.T]))


def welch_psd(z: np.ndarray, dx: float, nperseg: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One-sided spatial PSD of a profile [m^3] vs spatial frequency [cycles/m] (scipy Welch, Hann)."""
    from scipy.signal import welch

    z = np.asarray(z, dtype=float)
    nperseg = nperseg or min(z.size, 2 ** int(np.floor(np.log2(z.size / 8))))
    n, G = welch(z, fs=1.0 / dx, nperseg=nperseg)
    return n, G


def fit_class(n: np.ndarray, G: np.ndarray, band=(0.05, 1.0)) -> tuple[float, float]:
    """Least-squares fit of ``log G = log Gd(n0) - w log(n / n0)`` over ``band`` [cycles/m].

    Returns ``(gd0 [m^3], waviness w)``.
    """
    sel = (n >= band[0]) & (n <= band[1]) & (G > 0)
    X = np.column_stack([np.ones(sel.sum()), -np.log(n[sel] / N0)])
    coef, *_ = np.linalg.lstsq(X, np.log(G[sel]), rcond=None)
    return float(np.exp(coef[0])), float(coef[1])


def _check_wheel_header(header: list[str], where: str) -> None:
    for h in header:
        if h == "distance_m":
            raise InputError("a distance-based road profile (column 'distance_m'): give it as a road profile "
                             "(--road-profile FILE --speed-kmh V), not as wheel inputs", where=where)
        if h not in WHEEL_INPUT_COLUMNS:
            hint = closest_hint(h, WHEEL_INPUT_COLUMNS, form=" (did you mean '{}'?)")
            raise InputError(f"unknown column {h!r}{hint}; expected {', '.join(WHEEL_INPUT_COLUMNS)}", where=where)
    if len(set(header)) != len(header):
        dup = next(h for h in header if header.count(h) > 1)
        raise InputError(f"column '{dup}' appears twice", where=where)
    missing = [c for c in WHEEL_INPUT_COLUMNS if c not in header]
    if missing:
        raise InputError(f"missing column(s): {', '.join(missing)}", where=where)


def _wheel_limit(column: str) -> tuple[float, str]:
    return (MAX_ABS_TIME_S, "s") if column == "t_s" else (MAX_ABS_INPUT_M, "m")


#: A time step is uniform when every step is within this fraction of the median step ...
STEP_RTOL = 1e-6
#: ... plus this many units in the last place of the largest time (the resolution of the file's
#: times as doubles: a clock near 1e8 s holds a time to 1.5e-8 s only).
STEP_ULPS = 2.0


def read_wheel_input(path) -> WheelInput:
    """Read and validate a wheel-input CSV (``t_s, zr_1..zr_4, yr_1..yr_4`` [s, m]).

    The file is read a chunk at a time (:func:`chassiskit.csvread.read_numbers`). The time step is
    uniform when every step is within ``1e-6`` of the median step plus twice the resolution of the
    largest time as a double (:data:`STEP_RTOL`, :data:`STEP_ULPS`): the step is then ``t[1] - t[0]``
    when the steps agree within ``1e-6`` alone, and the mean step ``(t[-1] - t[0]) / (n - 1)`` when
    only the resolution makes them agree (a clock that starts at 1e8 s: ``t[1] - t[0]`` is off by
    up to 1.5e-8 s there).

    Raises
    ------
    InputError
        Missing file, not UTF-8, missing/extra/duplicate columns, ragged rows, empty cells,
        text, non-finite or absurd values (beyond :data:`MAX_ABS_INPUT_M`, :data:`MAX_ABS_TIME_S`),
        fields over :data:`chassiskit.csvread.FIELD_LIMIT` characters, fewer than 2 rows, time
        not increasing or not uniform; the message names the file, line and column.
    """
    where = str(path)
    table = read_numbers(path, _check_wheel_header, _wheel_limit)
    if table.values.shape[0] < 2:
        raise InputError("needs at least 2 data rows", where=where)
    order = [table.header.index(c) for c in WHEEL_INPUT_COLUMNS]
    data = table.values if order == list(range(len(order))) else table.values[:, order]
    lines = table.lines
    t = data[:, 0]
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        k = bad[0] + 1
        raise InputError(f"time not increasing ({t[k - 1]:g} then {t[k]:g})", where=f"{where}, line {lines[k]}, column t_s")
    step = float(np.median(dt))
    if step < MIN_STEP_S:
        raise InputError(f"time step {step:g} s is below {MIN_STEP_S:g} s", where=f"{where}, column t_s")
    dev = np.abs(dt - step)
    within = STEP_RTOL * step + 1e-12
    resolution = STEP_ULPS * float(np.spacing(max(abs(t[0]), abs(t[-1]))))
    bad = np.flatnonzero(dev > within + resolution)
    if bad.size:
        k = bad[0] + 1
        raise InputError(f"time step not uniform (step {dt[k - 1]:g} s, median step {step:g} s)",
                         where=f"{where}, line {lines[k]}, column t_s")
    mean = None if (dev <= within).all() else float((t[-1] - t[0]) / (t.size - 1))
    r = np.ascontiguousarray(data[:, 1:9])  # zr and yr as the halves of one array: WheelInput.r is it, no copy
    return WheelInput(np.ascontiguousarray(t), r[:, :4], r[:, 4:], step=mean)
