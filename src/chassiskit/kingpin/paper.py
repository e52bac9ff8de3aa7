"""Paper B's method (Guo, Li & Jing 2011): symmetric differences of left and right steer.

Steering left and right by (about) the same angle and differencing cancels the terms
even in the rotation angle; what is left is proportional to ``sin(delta_l) -
sin(delta_r)``. For a pair of rows (l: steer > 0, r: steer < 0), with
``ds = sin(delta_l) - sin(delta_r)``, in the kingpin frame (x forward, y outboard, z up)::

    tan(caster) =  (sin g_l - sin g_r) / ds                          paper Eq. (1)
    tan(KPI)    = +(sin t_l - sin t_r) / ds                          paper Eq. (2), sign replaced
    scrub       = -(K_xl - K_xr) / ds                                paper Eq. (3)
    trail       = -(K_yl - K_yr) / ds                                paper Eq. (4)
    r_a         = -(W_xl - W_xr) / ds * cos(KPI)                     paper Eq. (5)
    n_tau       =  (W_yl - W_yr) / ds                                paper Eq. (6)
    K           = C + R sin(alpha) (cos delta, sin delta),
                  sin(alpha) = sin(t) / cos(g)                       paper Sec. 3.1, sign replaced,
                                                                     taken from W (below)

(g camber, t spin, C contact patch, W wheel centre, R loaded radius). What changed
against the print, and why:

* ``2 sin(delta)`` becomes ``sin(delta_l) - sin(delta_r)``: the paper sets
  ``delta_r = -delta_l`` (its Eq. 9 step); a rig's left and right steps are not
  exactly symmetric (toe, Ackermann, compliance), and the paper's own intermediate step
  already has ``sin(delta_l) - sin(delta_r)``.
* Eq. (2): the paper writes the axis direction ``[-tan(tau), tan(sigma), 1]`` and gets
  ``sigma = -atan(...)``. Its contact-point vector ``EK = [-r_tau, r_sigma, 0]`` (scrub
  positive with the contact patch outboard of the axis) needs y outboard, and in a
  y-outboard frame a positive (top inboard) KPI is ``[-tan(tau), -tan(sigma), 1]``. With
  that direction the odd part of ``n_z = sin(t)`` is ``+tan(sigma) sin(delta)``, so the
  sign of Eq. (2) flips. Eqs. (1) and (3)-(6) do not involve that component and keep
  their printed signs (checked against the forward model in the tests).
* Nominal contact point: the paper prints ``K = C - R sin(theta_c) (cos, sin)``. A wheel
  whose forward line tilts up (spin > 0) has rotated backwards about its spin axis, so
  its wheel-fixed bottom point K has moved FORWARD of the lowest point C: ``K = C + ...``.
  The paper's approximation ``sin(alpha) ~ sin(theta_c)`` is replaced by the exact
  ``sin(alpha) = sin(theta_c) / cos(gamma)`` from its own Fig. 3 relation.

* K is computed as ``W - R0 d`` from the wheel centre, the pose and the straight-ahead
  loaded radius R0 (:func:`nominal_contact`): the same as the paper's form on a
  constant-load rig, and independent of how the rig's pad moved.
* Static camber: the paper's equations hold for zero static camber; the solved angles
  and offsets are corrected for it (:func:`parameters_from_slopes`).

The remaining approximations (``sin(delta) ~ sin(theta) / N``, the axis' ground point
taken as fixed) are the paper's, and make the method biased at large steer;
:mod:`chassiskit.kingpin.axis` is exact. Intervals: :mod:`.paper_intervals`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .geometry import up_in_wheel_plane

#: Pairs with ``|steer|`` below this are skipped: the differences are noise there [deg].
MIN_PAIR_STEER_DEG = 1.0
#: Left and right steer of a pair may differ in magnitude by this fraction at most.
PAIR_TOLERANCE = 0.15

#: The six differenced channels, in the order of :func:`pair_differences`.
CHANNELS = ("sin_camber", "sin_spin", "k_x", "k_y", "w_x", "w_y")


@dataclass
class PairTable:
    """The row pairs used by the method and their differences.

    Attributes
    ----------
    left, right : ndarray of int
        Row indices of the left-steer (steer > 0) and right-steer rows.
    steer_left_deg, steer_right_deg : ndarray
        Their steer angles [deg].
    ds : ndarray
        ``sin(delta_l) - sin(delta_r)`` [-].
    diff : ndarray, shape (n_pairs, 6)
        Left-minus-right differences of :data:`CHANNELS` [-, -, mm, mm, mm, mm].
    static_camber_deg : float
        Camber at straight-ahead, for :func:`parameters_from_slopes` [deg].
    """

    left: np.ndarray
    right: np.ndarray
    steer_left_deg: np.ndarray
    steer_right_deg: np.ndarray
    ds: np.ndarray
    diff: np.ndarray
    static_camber_deg: float = 0.0

    @property
    def n_pairs(self) -> int:
        return int(self.left.size)


def nominal_contact(test, *, as_printed: bool = False, radius0_mm: float | None = None):
    """The nominal contact point K (wheel-fixed point that was at C0), horizontal [mm].

    ``K = W - R0 d`` with ``W`` the wheel centre, ``R0`` the straight-ahead loaded
    radius and ``d`` the wheel-fixed line that pointed from C0 to W0 at straight-ahead.
    In the wheel plane ``d`` is the in-plane up line ``up`` turned back by the in-plane
    angle ``alpha``, whose horizontal part is ``up_xy - sin(alpha) (cos delta, sin delta)``
    to first order in ``alpha`` (the paper's approximation), so::

        K = W_xy - R0 up_xy + R0 sin(alpha) (cos delta, sin delta)
          = C + (R - R0) up_xy + R0 sin(alpha) (cos delta, sin delta)

    The second form is paper B's ``K = C + R sin(alpha) (cos, sin)`` (sign corrected)
    when the loaded radius R stays at R0, as on a constant-load rig; on a rig whose
    pad stays fixed R follows the wheel centre and the paper's form picks a wheel-fixed
    point at the wrong distance. The first form is used: it needs the wheel centre, the
    pose and R0 only, so it does not depend on how the pad moved.

    Parameters
    ----------
    test : SteerTest
        Data in the left-wheel frame.
    as_printed : bool
        Use the paper's printed ``K = C - R sin(theta_c) (cos delta, sin delta)``.
    radius0_mm : float, optional
        Straight-ahead loaded radius R0 [mm]; ``|W0 - C0|`` of
        :meth:`SteerTest.straight_ahead_centre` by default.

    Returns
    -------
    k_x, k_y : ndarray
        [mm].
    """
    d = np.radians(test.steer_deg)
    t = np.radians(test.spin_deg)
    if as_printed:
        off = -test.loaded_radius_mm * np.sin(t)
        return test.contact_x_mm + off * np.cos(d), test.contact_y_mm + off * np.sin(d)
    w0 = test.straight_ahead_centre()
    r0 = float(np.linalg.norm(w0)) if radius0_mm is None else float(radius0_mm)
    up = up_in_wheel_plane(test.poses()[:, :, 1])
    sa = np.sin(t) / np.cos(np.radians(test.camber_deg))
    kx = w0[0] + test.wc_x_mm - r0 * (up[:, 0] - sa * np.cos(d))
    ky = w0[1] + test.wc_y_mm - r0 * (up[:, 1] - sa * np.sin(d))
    return kx, ky


def pair_rows(steer_deg, min_steer_deg: float = MIN_PAIR_STEER_DEG, tolerance: float = PAIR_TOLERANCE):
    """Match left-steer rows with right-steer rows of nearly the same magnitude.

    Both sides sorted by magnitude, the side with fewer rows walks up the other with a
    pointer, each row taking the nearest not-yet-used row at or after the pointer (an
    order-preserving matching, so an Ackermann-like 10 % mismatch still pairs step k
    with step k). A pair is kept when the magnitudes differ by at most ``tolerance`` of
    the larger plus 0.05 deg.

    Parameters
    ----------
    steer_deg : array_like, shape (n,)
        [deg].
    min_steer_deg : float
        Rows with ``|steer|`` below this are not paired [deg].
    tolerance : float
        Relative magnitude mismatch allowed [-].

    Returns
    -------
    left, right : ndarray of int
        Row indices, sorted by increasing steer of the left row.
    """
    s = np.asarray(steer_deg, float)
    pos = np.flatnonzero(s >= min_steer_deg)
    neg = np.flatnonzero(-s >= min_steer_deg)
    if pos.size == 0 or neg.size == 0:
        return np.array([], int), np.array([], int)
    small, large = (pos, neg) if pos.size <= neg.size else (neg, pos)
    small = small[np.argsort(np.abs(s[small]), kind="stable")]
    large = large[np.argsort(np.abs(s[large]), kind="stable")]
    # Dense sweeps: match by rank (by quantile when the counts differ a little), which is
    # the order-preserving optimum for equal counts; fall back to the walk below otherwise.
    j = np.arange(small.size) if small.size == 1 else np.round(
        np.arange(small.size) * (large.size - 1) / (small.size - 1)).astype(int)
    ma, mb = np.abs(s[small]), np.abs(s[large[j]])
    if np.all(np.abs(ma - mb) <= tolerance * np.maximum(ma, mb) + 0.05):
        a, b = small, large[j]
        left, right = (a, b) if pos.size <= neg.size else (b, a)
        order = np.argsort(s[left], kind="stable")
        return left[order], right[order]
    ms, ml = np.abs(s[small]).tolist(), np.abs(s[large]).tolist()
    a, b = [], []
    j, nl = 0, len(ml)
    for i, v in enumerate(ms):
        if j >= nl:
            break
        while j + 1 < nl and abs(ml[j + 1] - v) < abs(ml[j] - v):
            j += 1
        if abs(ml[j] - v) <= tolerance * max(v, ml[j]) + 0.05:
            a.append(small[i])
            b.append(large[j])
            j += 1
    a, b = np.asarray(a, int), np.asarray(b, int)
    left, right = (a, b) if pos.size <= neg.size else (b, a)
    order = np.argsort(s[left], kind="stable")
    return left[order], right[order]


def pair_differences(test, *, as_printed: bool = False, min_steer_deg: float = MIN_PAIR_STEER_DEG,
                     radius0_mm: float | None = None) -> PairTable:
    """Pair the rows and difference the six channels.

    Parameters
    ----------
    test : SteerTest
        Data in the left-wheel frame.
    as_printed : bool
        Use the printed nominal-contact formula and ``2 sin(delta_l)`` as denominator.
    min_steer_deg : float
        Smallest ``|steer|`` paired [deg].
    radius0_mm : float, optional
        Straight-ahead loaded radius for :func:`nominal_contact` [mm].

    Returns
    -------
    PairTable

    Raises
    ------
    InputError
        No pair of left and right steps matches.
    """
    l, r = pair_rows(test.steer_deg, min_steer_deg)
    if l.size == 0:
        raise InputError(
            f"no left/right pair of steer steps beyond {min_steer_deg:g} deg matches in magnitude; "
            "the paper method needs symmetric steps",
            where=test.where(column="steer_deg"),
        )
    kx, ky = nominal_contact(test, as_printed=as_printed, radius0_mm=radius0_mm)
    ch = np.stack(
        [
            np.sin(np.radians(test.camber_deg)),
            np.sin(np.radians(test.spin_deg)),
            kx,
            ky,
            test.wc_x_mm,
            test.wc_y_mm,
        ],
        -1,
    )
    sl, sr = np.sin(np.radians(test.steer_deg[l])), np.sin(np.radians(test.steer_deg[r]))
    ds = 2.0 * sl if as_printed else sl - sr
    g0 = 0.0 if as_printed else test.straight_ahead_camber_deg()
    return PairTable(l, r, test.steer_deg[l], test.steer_deg[r], ds, ch[l] - ch[r], g0)


def parameters_from_slopes(slopes, *, as_printed: bool = False, static_camber_deg: float = 0.0):
    """The six paper parameters (plus the derived two) from the channel slopes.

    Paper B's equations hold for zero static camber. With a static camber ``g0`` the
    odd parts of the forward model (first order in the rotation ``theta`` about
    ``w = [-a, -b, 1] / N``, ``a = tan(caster)``, ``b = tan(KPI)``; derived from
    ``m = m0 + theta w x m0``, ``m0 = (0, cos g0, -sin g0)``) are
    ``sin(delta) = theta (cos g0 - b sin g0) / (N cos g0)``,
    ``sin(camber) = sin g0 + theta a cos g0 / N``, ``sin(spin) = theta b / N``, and the
    horizontal motions of W and K are ``theta / N`` times the offsets. Solving the two
    angle slopes ``S1, S2`` for ``a, b``::

        tan(KPI)    = S2 cos g0 / (cos g0 + S2 sin g0)
        tan(caster) = S1 / (cos g0 + S2 sin g0)
        offsets     = (printed formulas) * cos g0 / (cos g0 + S2 sin g0)

    which are the paper's equations at ``g0 = 0``. (Uncorrected, a static camber of
    2 deg moved KPI by 0.19 deg and r_a by 1.4 mm at KPI 18 deg.)

    Parameters
    ----------
    slopes : ndarray, shape (..., 6)
        Differences of :data:`CHANNELS` divided by ``ds`` (per pair or aggregated).
    as_printed : bool
        Use the printed sign of Eq. (2) (and no camber correction).
    static_camber_deg : float
        Straight-ahead camber g0 [deg].

    Returns
    -------
    dict of str to ndarray
        :data:`~chassiskit.kingpin.geometry.RESULT_KEYS`.
    """
    b = np.asarray(slopes, float)
    if as_printed:
        caster, kpi, f = np.arctan(b[..., 0]), -np.arctan(b[..., 1]), 1.0
    else:
        c0, s0 = np.cos(np.radians(static_camber_deg)), np.sin(np.radians(static_camber_deg))
        den = c0 + b[..., 1] * s0
        caster, kpi, f = np.arctan(b[..., 0] / den), np.arctan(b[..., 1] * c0 / den), c0 / den
    trail = -b[..., 3] * f
    off_h = -b[..., 4] * f
    return {
        "caster_deg": np.degrees(caster),
        "kpi_deg": np.degrees(kpi),
        "scrub_radius_mm": -b[..., 2] * f,
        "caster_trail_mm": trail,
        "normal_trail_mm": trail * np.cos(caster),
        "kingpin_offset_wc_mm": off_h * np.cos(kpi),
        "kingpin_offset_wc_horizontal_mm": off_h,
        "caster_offset_wc_mm": b[..., 5] * f,
    }


def aggregate_slopes(pairs: PairTable, weights=None):
    """Least-squares slope through the origin of each channel's difference on ``ds``.

    The pairs are weighted by ``ds^2`` (equivalently, each difference is regressed on
    ``ds``), which down-weights the small-steer pairs whose quotients are noise.

    Parameters
    ----------
    pairs : PairTable
    weights : array_like, shape (..., n_pairs), optional
        Pair weights (bootstrap counts).

    Returns
    -------
    slopes : ndarray, shape (..., 6)
    residual_rms_mm : ndarray, shape (...)
        RMS of the residual differences of the four displacement channels, divided by
        sqrt(2) so that it estimates a per-row error [mm].
    """
    w = np.ones(pairs.n_pairs) if weights is None else np.asarray(weights, float)
    ds = pairs.ds
    num = np.einsum("...p,p,pc->...c", w, ds, pairs.diff)
    den = np.einsum("...p,p->...", w, ds * ds)
    slopes = num / den[..., None]
    res = pairs.diff[..., 2:] - slopes[..., None, 2:] * ds[:, None]
    rms = np.sqrt(np.einsum("...p,...pc->...", w, res**2) / (2.0 * 4.0 * w.sum(-1)))
    return slopes, rms


#: Most pairs listed in ``per_pair`` (evenly spaced); all pairs enter the aggregate.
MAX_LISTED_PAIRS = 200


@dataclass(frozen=True)
class PaperMethodResult:
    """Paper B's symmetric-difference solution of one steering test (:func:`paper_method`).

    Attributes
    ----------
    parameters : dict of str to float
        :data:`~chassiskit.kingpin.geometry.RESULT_KEYS` from the aggregated slopes [deg, mm].
    per_pair : list of dict
        ``steer_left_deg``, ``steer_right_deg`` [deg] and the parameters [deg, mm] of each pair, by
        increasing steer (at most :data:`MAX_LISTED_PAIRS`, evenly spaced).
    pairs : PairTable
        The left/right pairs and their differences.
    residual_rms_mm : float
        RMS of the pair differences about the aggregate slope [mm] (see :func:`aggregate_slopes`).
    """

    parameters: dict
    per_pair: list
    pairs: PairTable
    residual_rms_mm: float


def paper_method(test, *, as_printed: bool = False, min_steer_deg: float = MIN_PAIR_STEER_DEG):
    """Paper B's symmetric-difference solution, per pair and aggregated.

    Parameters
    ----------
    test : SteerTest
        Data in the left-wheel frame.
    as_printed : bool
        Apply the formulas exactly as printed (``2 sin(delta)``, the printed signs of
        Eq. 2 and of the nominal contact point); for comparison only.
    min_steer_deg : float
        Smallest ``|steer|`` paired [deg].

    Returns
    -------
    PaperMethodResult
        The aggregate ``parameters``, ``per_pair``, the ``pairs`` and ``residual_rms_mm``.
    """
    pairs = pair_differences(test, as_printed=as_printed, min_steer_deg=min_steer_deg)
    slopes, rms = aggregate_slopes(pairs)
    agg = {k: float(v) for k, v in parameters_from_slopes(slopes, as_printed=as_printed,
                                                                      static_camber_deg=pairs.static_camber_deg).items()}
    listed = np.unique(np.linspace(0, pairs.n_pairs - 1, min(pairs.n_pairs, MAX_LISTED_PAIRS)).round().astype(int))
    each = parameters_from_slopes(pairs.diff[listed] / pairs.ds[listed, None], as_printed=as_printed,
                                  static_camber_deg=pairs.static_camber_deg)
    per_pair = [
        {"steer_left_deg": float(pairs.steer_left_deg[i]), "steer_right_deg": float(pairs.steer_right_deg[i]),
         **{k: float(v[j]) for k, v in each.items()}}
        for j, i in enumerate(listed)
    ]
    return PaperMethodResult(agg, per_pair, pairs, float(rms))
