"""H-infinity output-feedback synthesis whose every design is verified independently.

Why this module does not just call :func:`control.hinfsyn`
----------------------------------------------------------
``control.hinfsyn`` (python-control 0.10.2) calls SLICOT SB10AD through slycot with an initial
gamma of 1e100 and the default ``job=3``. SB10AD lowers gamma "until the closed-loop system
leaves stability" (its documentation) and reports that gamma. Closed-loop stability is
necessary, not sufficient, for a gamma-level design. On the paper-A quarter car with
body-acceleration weighting (:func:`quarter_car_generalized_plant`, defaults) it reports
gamma = 3.173 for a controller whose closed-loop peak is 154.6 (at 66.08 rad/s), while no
controller at all can do better than 8.711 (:func:`wheel_hop_invariant_bound`) and the best
verified design measures 8.777. The X-Riccati reciprocal condition estimate it returns is
~1e-13, consistent with the admissibility tests that should reject a too-small gamma being
lost in rounding. The reported value also depends on the starting gamma (3.26 from 1e6, 7.94
from 1e3 with ``job=1``). SB10FD (the fixed-gamma routine) likewise returns controllers for
gamma below the optimum without raising (gamma = 5 gives a closed-loop peak of 61.4); on this
plant its X/Y-Riccati condition estimates were below 2e-13 for every rejected design and
above 1e-6 for every verified one except those within 0.1 % of the optimum, so they hint but
do not decide.

So here a design is accepted only when it is *verified*: the closed loop, formed by
:func:`closed_loop` (not taken from slycot), has every pole left of ``-stability_margin``, and
its H-infinity norm, measured by :func:`chassiskit.ride.control.norms.hinf_norm_report`
(balanced coordinates; Hamiltonian iteration cross-checked by a refined sweep), is *proven*
(Hamiltonian upper bound) to be at most ``gamma (1 + gamma_tol)``. Gamma is bisected
(geometrically) on that pass/fail test, calling SB10FD at each trial, and the gamma reported
is the measured closed-loop norm. ``control.hinfsyn`` is run afterwards for comparison and
verified the same way. If nothing verifies, :class:`SynthesisError` says which plant and what
failed. Bisection presumes that the test passes for every gamma above the optimum; every trial
is recorded in :attr:`HinfDesign.trials` so that can be checked.

Conventions (python-control's ``hinfsyn``): plant inputs ``[w, u]`` (disturbances, then
controls), outputs ``[z, y]`` (performance, then measurements); the controller closes
``u = K y`` (positive feedback).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np

from ...errors import ChassiskitError, InputError, SynthesisError
from ...threads import single_blas_thread
from .generalized_plants import (QC_VELOCITY_INPUTS, QC_VELOCITY_OUTPUTS, QC_VELOCITY_STATES, generalized_plant,  # noqa: F401
                                 quarter_car_generalized_plant, quarter_car_road_velocity_model, ss_arrays,
                                 wheel_hop_invariant_bound)
from .norms import NormResult, below_level, hinf_norm_report

__all__ = [
    "GammaTrial",
    "HinfDesign",
    "closed_loop",
    "reduce_verified",
    "discretize_controller",
    "generalized_plant",
    "quarter_car_generalized_plant",
    "quarter_car_road_velocity_model",
    "synthesize_hinf",
    "wheel_hop_invariant_bound",
]


# --------------------------------------------------------------------------------------------
# Closed loop and synthesis

def closed_loop(plant: control.StateSpace, controller: control.StateSpace,
                n_meas: int, n_con: int) -> control.StateSpace:
    """Lower LFT ``w -> z`` of the plant closed by ``u = K y`` (positive feedback).

    With ``M = (I - D_K D22)^-1`` (well-posedness requires it to exist), the control is
    ``u = M (D_K C2 x + C_K x_K + D_K D21 w)``; states ordered ``[x, x_K]``.

    Parameters
    ----------
    plant : control.StateSpace
        Generalized plant, inputs ``[w, u]``, outputs ``[z, y]``.
    controller : control.StateSpace
        ``K``, ``n_meas`` inputs, ``n_con`` outputs.
    n_meas, n_con : int
        Sizes of ``y`` and ``u``.

    Returns
    -------
    control.StateSpace
        Closed loop from ``w`` to ``z``.

    Raises
    ------
    SynthesisError
        The loop is ill-posed (``I - D_K D22`` singular).
    """
    for arg, sys in (("plant", plant), ("controller", controller)):
        if not isinstance(sys, control.StateSpace) or not sys.isctime():
            raise InputError("must be a continuous-time control.StateSpace", f"argument '{arg}'")
    A, B, C, D = ss_arrays(plant)
    Ak, Bk, Ck, Dk = ss_arrays(controller)
    m1, p1 = B.shape[1] - n_con, C.shape[0] - n_meas
    if not (0 <= m1 and 0 <= p1):
        raise InputError(f"plant has {B.shape[1]} inputs and {C.shape[0]} outputs, fewer than "
                         f"n_con={n_con} / n_meas={n_meas}", "argument 'plant'")
    if controller.ninputs != n_meas or controller.noutputs != n_con:
        raise InputError(f"controller is {controller.noutputs}x{controller.ninputs}, "
                         f"expected {n_con}x{n_meas}", "argument 'controller'")
    B1, B2 = B[:, :m1], B[:, m1:]
    C1, C2 = C[:p1], C[p1:]
    D11, D12, D21, D22 = D[:p1, :m1], D[:p1, m1:], D[p1:, :m1], D[p1:, m1:]
    E = np.eye(n_con) - Dk @ D22
    if np.linalg.cond(E) > 1e12:
        raise SynthesisError(f"closed loop ill-posed: I - D_K D22 is singular "
                             f"(condition {np.linalg.cond(E):.3g})")
    Lx = np.linalg.solve(E, Dk @ C2)    # u = Lx x + Lk xk + Lw w
    Lk = np.linalg.solve(E, Ck)
    Lw = np.linalg.solve(E, Dk @ D21)
    Acl = np.block([[A + B2 @ Lx, B2 @ Lk],
                    [Bk @ (C2 + D22 @ Lx), Ak + Bk @ D22 @ Lk]])
    Bcl = np.vstack([B1 + B2 @ Lw, Bk @ (D21 + D22 @ Lw)])
    Ccl = np.hstack([C1 + D12 @ Lx, D12 @ Lk])
    Dcl = D11 + D12 @ Lw
    return control.ss(Acl, Bcl, Ccl, Dcl)


@dataclass(frozen=True)
class GammaTrial:
    """One synthesis attempt and its verification.

    Attributes
    ----------
    routine : str
        ``"sb10fd"`` (fixed gamma) or ``"hinfsyn"`` (``control.hinfsyn``: SLICOT SB10AD's own
        gamma search).
    gamma : float
        Gamma asked of sb10fd, or the gamma hinfsyn reported [closed-loop norm units].
    outcome : str
        ``"verified"``, ``"norm above gamma"``, ``"unstable closed loop"``,
        ``"norm not certified"``, ``"ill-posed loop"``, ``"unstable controller"`` (only with
        ``stable_controller=True``) or ``"slycot error"``.
    closed_loop_norm : float
        Independently measured closed-loop H-infinity norm (``inf`` if unstable, ``nan`` if
        no controller).
    max_pole_real : float
        Largest real part of the closed-loop poles [rad/s] (``nan`` if no controller).
    message : str
        Slycot's error text, or a one-line account of the verification.
    riccati_rcond : float
        Smaller of slycot's reciprocal condition estimates of the X and Y Riccati equations
        (``nan`` if slycot failed); ~1e-16 marks gamma at the edge of the Riccati solvability.
    """

    routine: str
    gamma: float
    outcome: str
    closed_loop_norm: float
    max_pole_real: float
    message: str
    riccati_rcond: float = np.nan

    @property
    def passed(self) -> bool:
        """Whether this trial produced a verified design."""
        return self.outcome == "verified"


@dataclass(frozen=True)
class HinfDesign:
    """A verified H-infinity controller with the record of how it was found.

    Attributes
    ----------
    controller : control.StateSpace
        ``K`` (continuous time), ``u = K y`` with positive feedback.
    closed_loop : control.StateSpace
        Closed loop ``w -> z`` formed by :func:`closed_loop`.
    gamma_verified : float
        The closed loop's H-infinity norm, measured independently: a peak actually reached;
        the true norm lies in ``[gamma_verified, norm.upper_bound]``.
    peak_frequency : float
        Frequency of that peak [rad/s].
    gamma_target : float
        Gamma asked of SB10FD for this controller, or the gamma ``control.hinfsyn`` reported
        if its controller verified and was the best (``source``); ``norm.upper_bound <=
        gamma_target (1 + gamma_tol)``.
    gamma_reported : float
        Gamma that ``control.hinfsyn`` (SLICOT SB10AD) reported for the same plant; ``nan`` if
        it failed or was not run.
    gamma_reported_actual : float
        Measured closed-loop norm of ``control.hinfsyn``'s controller (``inf`` if its loop is
        unstable, ``nan`` if not run).
    lower_gamma : float
        Largest gamma at which the bisection found no verified design (``nan`` if none was
        tried): the optimum lies in ``(lower_gamma, gamma_target]`` if the pass/fail test is
        monotone in gamma.
    trials : tuple of GammaTrial
        Every attempt, in order.
    source : str
        Routine that produced the returned controller: ``"sb10fd"`` or ``"hinfsyn"``.
    plant_name : str
        Name used in messages.
    norm : NormResult
        Evidence of the closed-loop norm.
    rcond : ndarray
        SB10FD's reciprocal condition numbers (control, measurement transformations, X and Y
        Riccati equations) for this controller.
    """

    controller: control.StateSpace
    closed_loop: control.StateSpace
    gamma_verified: float
    peak_frequency: float
    gamma_target: float
    gamma_reported: float
    gamma_reported_actual: float
    lower_gamma: float
    trials: tuple[GammaTrial, ...]
    source: str
    plant_name: str
    norm: NormResult = field(repr=False)
    rcond: np.ndarray = field(repr=False)

    @property
    def controller_poles(self) -> np.ndarray:
        """Poles of ``K`` [rad/s], sorted by real part."""
        p = np.linalg.eigvals(np.asarray(self.controller.A, dtype=float))
        return p[np.argsort(p.real)]

    def summary(self) -> str:
        """One line: verified gamma, the bracket, what control.hinfsyn reported, trial count."""
        raw = ("control.hinfsyn not run" if np.isnan(self.gamma_reported) else
               f"control.hinfsyn reported {self.gamma_reported:.6g}, its controller measures "
               f"{self.gamma_reported_actual:.6g}")
        return (f"H-infinity design for '{self.plant_name}': verified closed-loop norm "
                f"{self.gamma_verified:.6g} at {self.peak_frequency:.6g} rad/s "
                f"({self.source} gamma {self.gamma_target:.6g}; best verifiable gamma in "
                f"({self.lower_gamma:.6g}, {self.gamma_target:.6g}]); {raw}; "
                f"{len(self.trials)} trials")

    def to_pandas(self):
        """The trials as a pandas DataFrame, one row each."""
        import pandas as pd

        return pd.DataFrame([t.__dict__ for t in self.trials])


def _verify(plant, K, n_meas, n_con, gamma, routine, tol, margin, norm_rtol, rcond,
            stable_controller, quick=False):
    """Form the closed loop of ``K`` and judge it against ``gamma``.

    ``quick``: decide with one Hamiltonian test at ``gamma (1 + tol)``
    (:func:`~chassiskit.ride.control.norms.below_level`) instead of the whole norm computation; a
    pass then has no NormResult (the design chosen is measured in full by the caller).

    Returns (trial, closed loop or None, NormResult or None).
    """
    rc = float(np.min(rcond[2:4])) if len(rcond) >= 4 else np.nan

    def trial(outcome, norm, re, msg):
        return GammaTrial(routine, float(gamma), outcome, float(norm), float(re), msg, rc)

    if not all(np.all(np.isfinite(np.asarray(M, dtype=float))) for M in (K.A, K.B, K.C, K.D)):
        return trial("slycot error", np.nan, np.nan, "controller has non-finite entries"), None, None
    try:
        cl = closed_loop(plant, K, n_meas, n_con)
    except SynthesisError as e:
        return trial("ill-posed loop", np.nan, np.nan, str(e)), None, None
    A = np.asarray(cl.A, dtype=float)
    re = float(np.max(np.linalg.eigvals(A).real)) if A.size else -np.inf
    if not re < -margin:
        msg = f"closed-loop pole with real part {re:.3g} rad/s (need < {-margin:.3g})"
        return trial("unstable closed loop", np.inf, re, msg), cl, None
    if quick:
        verdict, norm = below_level(cl, gamma * (1.0 + tol), rtol=norm_rtol)
        if verdict == "above":
            return trial("norm above gamma", norm, re, f"closed-loop norm {norm:.6g} exceeds gamma "
                         f"{gamma:.6g}"), cl, None
        if verdict == "below":
            ok, why = _controller_ok(K, margin, stable_controller)
            if not ok:
                return trial("unstable controller", np.nan, re, why), cl, None
            return trial("verified", np.nan, re, f"closed-loop norm proven < gamma (1 + tol) = "
                         f"{gamma * (1.0 + tol):.6g} (measured in full if chosen)"), cl, None
    try:
        r = hinf_norm_report(cl, rtol=norm_rtol)
    except ChassiskitError as e:
        return trial("norm not certified", np.nan, re, str(e)), cl, None
    at = f"{r.peak:.6g} at {r.frequency:.6g} rad/s"
    if r.peak > gamma * (1.0 + tol):
        return trial("norm above gamma", r.peak, re,
                     f"closed-loop norm {at} exceeds gamma {gamma:.6g}"), cl, r
    # The pass test uses the proven upper bound, not the measured peak (a lower bound).
    if not r.upper_bound <= gamma * (1.0 + tol):
        return trial("norm not certified", r.peak, re,
                     f"closed-loop norm {at}, but the Hamiltonian test proves only "
                     f"<= {r.upper_bound:.6g}, not <= gamma (1 + tol) = "
                     f"{gamma * (1.0 + tol):.6g}"), cl, r
    ok, why = _controller_ok(K, margin, stable_controller)
    if not ok:
        return trial("unstable controller", r.peak, re, f"closed-loop norm {at}, but {why}"), cl, r
    return trial("verified", r.peak, re, f"closed-loop norm {at} <= gamma {gamma:.6g}"), cl, r


def _controller_ok(K, margin, stable_controller) -> tuple[bool, str]:
    if not stable_controller:
        return True, ""
    Ak = np.asarray(K.A, dtype=float)
    rek = float(np.max(np.linalg.eigvals(Ak).real)) if Ak.size else -np.inf
    return rek < -margin, f"a controller pole has real part {rek:.3g} rad/s (stable controller required)"


#: SB10 error codes that no other gamma can cure (rank and structure conditions).
_STRUCTURAL_INFO = {1, 2, 3, 4, 5}


@single_blas_thread
def synthesize_hinf(plant: control.StateSpace, n_meas: int, n_con: int, *,
                    gamma_tol: float = 1e-3, gamma_max: float = 1e6, gamma_start: float = 1.0,
                    name: str = "plant", stability_margin: float = 1e-6,
                    norm_rtol: float = 1e-6, stable_controller: bool = False,
                    compare_hinfsyn: bool = True, max_trials: int = 80, quick_trials: bool = False) -> HinfDesign:
    """Verified (sub)optimal H-infinity output-feedback controller, gamma by bisection.

    1. SB10FD (fixed-gamma synthesis) at ``gamma_start``, then by factors of 10 up (until a
       design verifies, at most ``gamma_max``) or down (until one fails): a bracket.
    2. Geometric bisection between the largest failing and the smallest passing gamma until
       their ratio is ``<= 1 + gamma_tol``.
    3. If ``compare_hinfsyn``: :func:`control.hinfsyn` itself (SB10AD, gamma search from
       1e100), verified the same way; its reported gamma and measured norm are kept as
       :attr:`HinfDesign.gamma_reported` and :attr:`HinfDesign.gamma_reported_actual`. It
       runs after the bisection, only once a design exists, because SB10AD can take minutes
       on plants without a solution (python-control issue #152).

    A trial passes when the closed loop (:func:`closed_loop`) has all poles left of
    ``-stability_margin`` and its H-infinity norm is proven (Hamiltonian test) to be
    ``<= gamma (1 + gamma_tol)``. With ``quick_trials`` each trial is decided by one
    Hamiltonian eigenvalue problem at that level (:func:`~chassiskit.ride.control.norms.below_level`;
    a failing one is then measured without the sweep), and the passing trials are measured in full
    by :func:`~chassiskit.ride.control.norms.hinf_norm_report`, smallest gamma first, until one
    verifies (if none does, the search is run again with every trial measured in full); without
    it (default) every trial is measured in full. Of the designs measured in full and passing, the
    one with the smallest measured norm is returned. The two can return different designs, both
    verified: on the robust vertical quarter car with comfort weight x2-3 the quick search kept a
    design closer to the optimum whose Tustin image at 1 ms destabilises the full car (radius
    1.03-1.17), where the default's did not.

    Parameters
    ----------
    plant : control.StateSpace
        Continuous-time generalized plant, inputs ``[w, u]``, outputs ``[z, y]``.
    n_meas : int
        Number of measurements ``y`` (the last outputs).
    n_con : int
        Number of controls ``u`` (the last inputs).
    gamma_tol : float, optional
        Relative width of the final gamma bracket, and the slack allowed between the measured
        norm and the requested gamma, in ``(0, 0.5]``.
    gamma_max : float, optional
        Largest gamma tried [closed-loop norm units].
    gamma_start : float, optional
        First gamma tried [closed-loop norm units]; 1 suits weights scaled to the limits.
    name : str, optional
        Plant name used in error messages.
    stability_margin : float, optional
        Closed-loop poles must have real part below ``-stability_margin`` [rad/s].
    norm_rtol : float, optional
        Relative accuracy of the norm computation.
    stable_controller : bool, optional
        Also require ``K`` itself to be stable (poles left of ``-stability_margin``). Near the
        optimum, H-infinity controllers are often unstable (on the quarter car below
        gamma ~8.9, with poles near +100 rad/s), which an implementation may not accept;
        this finds the best verified design among stable controllers instead.
    compare_hinfsyn : bool, optional
        Also run and verify :func:`control.hinfsyn` (see step 3).
    max_trials : int, optional
        Cap on SB10FD calls.
    quick_trials : bool, optional
        Decide each bisection trial by one Hamiltonian test (see above); the returned design is
        measured in full either way. The centralized design uses it (the same design, 0.32 s
        instead of about 1 s of search: ``benchmarks/bench_hinf.py``).

    Returns
    -------
    HinfDesign
        The verified design and every trial.

    Raises
    ------
    InputError
        Bad arguments: not a continuous StateSpace, sizes inconsistent with SB10's needs,
        ``D12`` without full column rank or ``D21`` without full row rank (the plant must
        penalise every control in ``z`` and see noise on every measurement).
    SynthesisError
        No verified design for gamma up to ``gamma_max``; the message names the plant and
        lists every trial and what failed (unstable closed loop, norm above gamma, slycot's
        error text).
    """
    where = f"plant '{name}'"
    if not isinstance(plant, control.StateSpace):
        raise InputError(f"expected a control.StateSpace, got {type(plant).__name__}", where)
    if not plant.isctime():
        raise InputError(f"expected continuous time, got dt={plant.dt}", where)
    A, B, C, D = ss_arrays(plant)
    if not all(np.all(np.isfinite(M)) for M in (A, B, C, D)):
        raise InputError("plant matrices have non-finite entries", where)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    for key, v in dict(n_meas=n_meas, n_con=n_con, max_trials=max_trials).items():
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise InputError(f"must be a positive integer, got {v!r}", f"argument '{key}'")
    if not (m - n_con >= n_meas and p - n_meas >= n_con):
        raise InputError(f"sizes: {m} inputs, {p} outputs; need inputs - n_con >= n_meas and "
                         f"outputs - n_meas >= n_con (n_meas={n_meas}, n_con={n_con})", where)
    if n == 0:
        raise InputError("plant has no states", where)
    for key, v in dict(gamma_max=gamma_max, gamma_start=gamma_start).items():
        if not (np.isfinite(v) and v > 0):
            raise InputError(f"must be finite and > 0, got {v!r}", f"argument '{key}'")
    if not (0 < gamma_tol <= 0.5):
        raise InputError(f"must lie in (0, 0.5], got {gamma_tol!r}", "argument 'gamma_tol'")
    # Assumption (A2) of SB10AD/SB10FD, checked here because SB10FD reports its violation as a
    # Riccati failure at every gamma (observed with D12 = 0), which would cost the whole search.
    D12, D21 = D[:p - n_meas, m - n_con:], D[p - n_meas:, :m - n_con]
    for label, M, rank_needed, hint in (
            ("D12 (z from u)", D12, n_con, "penalise every control directly in z"),
            ("D21 (y from w)", D21, n_meas, "give every measurement a noise input")):
        sv = np.linalg.svd(M, compute_uv=False)
        rank = int(np.sum(sv > np.sqrt(np.finfo(float).eps) * max(1.0, sv.max(initial=0.0))))
        if rank < rank_needed:
            raise InputError(f"{label} has rank {rank} < {rank_needed}: {hint}", where)

    from slycot import sb10fd
    from slycot.exceptions import SlycotError

    trials: list[GammaTrial] = []
    passing: list[tuple] = []   # (norm, trial, K, closed loop, NormResult, rcond)

    def attempt(gamma: float) -> bool:
        try:
            Ak, Bk, Ck, Dk, rcond = sb10fd(n, m, p, n_con, n_meas, gamma, A, B, C, D)
        except SlycotError as e:
            msg = " ".join(str(e).split())
            trials.append(GammaTrial("sb10fd", gamma, "slycot error", np.nan, np.nan, msg))
            if e.info in _STRUCTURAL_INFO:
                raise SynthesisError(f"H-infinity synthesis for plant '{name}': slycot sb10fd "
                                     f"failed at gamma={gamma:.6g}: {msg}") from e
            return False
        K = control.ss(Ak, Bk, Ck, Dk)
        trial, cl, r = _verify(plant, K, n_meas, n_con, gamma, "sb10fd", gamma_tol,
                               stability_margin, norm_rtol, np.asarray(rcond), stable_controller, quick=quick_trials)
        trials.append(trial)
        if trial.passed:
            passing.append((np.nan if r is None else r.peak, trial, K, cl, r, np.asarray(rcond)))
        return trial.passed

    # 1. Bracket: lo is the largest gamma seen to fail, hi the smallest seen to pass.
    lo, hi = np.nan, np.nan
    g = min(gamma_start, gamma_max)
    while len(trials) < max_trials:
        if attempt(g):
            hi = g
            break
        lo = g
        if g >= gamma_max:
            break
        g = min(10.0 * g, gamma_max)
    if np.isnan(hi):
        raise SynthesisError(_failure_message(name, trials, gamma_max))
    floor = 1e-12 * hi
    while np.isnan(lo) and len(trials) < max_trials and hi > floor:
        g = hi / 10.0
        if attempt(g):
            hi = g
        else:
            lo = g
    # 2. Geometric bisection.
    while np.isfinite(lo) and hi / lo > 1.0 + gamma_tol and len(trials) < max_trials:
        g = float(np.sqrt(lo * hi))
        if attempt(g):
            hi = g
        else:
            lo = g

    # 3. What control.hinfsyn would have returned, verified the same way.
    gamma_reported, reported_actual = np.nan, np.nan
    if compare_hinfsyn:
        try:
            K, _, gam, rcond = control.hinfsyn(plant, n_meas, n_con)
        except SlycotError as e:
            trials.append(GammaTrial("hinfsyn", np.nan, "slycot error", np.nan, np.nan,
                                     " ".join(str(e).split())))
        else:
            gamma_reported = float(gam)
            trial, cl, r = _verify(plant, K, n_meas, n_con, gamma_reported, "hinfsyn", gamma_tol,
                                   stability_margin, norm_rtol, np.asarray(rcond),
                                   stable_controller)
            reported_actual = trial.closed_loop_norm
            trials.append(trial)
            if trial.passed:
                passing.append((r.peak, trial, K, cl, r, np.asarray(rcond)))

    # 4. Trials passed by the quick test are measured in full, smallest gamma first, until one verifies.
    measured = [item for item in passing if item[4] is not None]
    for item in sorted((it for it in passing if it[4] is None), key=lambda it: it[1].gamma):
        _, t, K, _, _, rc = item
        full, cl, r = _verify(plant, K, n_meas, n_con, t.gamma, t.routine, gamma_tol, stability_margin, norm_rtol,
                              rc, stable_controller)
        trials[next(i for i, x in enumerate(trials) if x is t)] = full
        if full.passed:
            measured.append((r.peak, full, K, cl, r, rc))
            break
    if not measured:
        if quick_trials:  # every quick pass failed its full measurement: search again the slow way
            return synthesize_hinf(plant, n_meas, n_con, gamma_tol=gamma_tol, gamma_max=gamma_max,
                                   gamma_start=gamma_start, name=name, stability_margin=stability_margin,
                                   norm_rtol=norm_rtol, stable_controller=stable_controller,
                                   compare_hinfsyn=compare_hinfsyn, max_trials=max_trials, quick_trials=False)
        raise SynthesisError(_failure_message(name, trials, gamma_max))
    _, trial, K, cl, r, rcond = min(measured, key=lambda item: item[0])
    return HinfDesign(controller=K, closed_loop=cl, gamma_verified=float(r.peak),
                      peak_frequency=float(r.frequency), gamma_target=float(trial.gamma),
                      gamma_reported=gamma_reported, gamma_reported_actual=float(reported_actual),
                      lower_gamma=float(lo), trials=tuple(trials), source=trial.routine,
                      plant_name=name, norm=r, rcond=rcond)


@single_blas_thread
def reduce_verified(design: "HinfDesign", plant: control.StateSpace, n_meas: int, n_con: int, *,
                    gamma_tol: float = 1e-4, accept=None) -> "HinfDesign":
    """``design`` with its controller cut by balanced truncation to the lowest order that stays verified.

    An order passes when the truncated controller (:func:`control.balred`, ``"truncate"``) is
    stable, its closed loop with ``plant`` (:func:`closed_loop`) is stable, the closed loop's
    H-infinity norm, measured independently (:func:`chassiskit.ride.control.norms.hinf_norm_report`),
    is proven at most ``(1 + gamma_tol)`` times the full design's ``gamma_verified``, and
    ``accept(controller)`` (optional) holds. The lowest passing order is found by bisection between
    1 and the full order (assuming that a higher order does not fail where a lower one passes; the
    returned design is verified whatever the assumption). The result carries the reduced
    controller, its closed loop and its measured norm; ``design`` itself when nothing lower passes.

    During the bisection an order's norm is decided by one Hamiltonian test at the limit
    (:func:`chassiskit.ride.control.norms.below_level`: proven below, or proven not); only the order
    chosen is measured in full, and kept only if that measurement proves it within the limit too
    (else the bisection runs again measuring every order in full). The same orders pass, unless a
    norm lies within the full measurement's certified bracket (2e-6 relative) of the limit. On a
    2-vCPU AMD EPYC VM the centralized wu2014 design, its reduction included, takes 0.83 s this way
    and 1.52 s measuring every order in full (of which 1.04 s are the five full measurements).
    A controller's cost per cycle grows with the square of its order, and H-infinity designs carry
    the weights' states, of which a few often matter: on wu2014 the robust vertical quarter-car
    design goes from 9 states to 5, the centralized full-car design from 34 to 28, each norm
    within 1e-4 of the full design's (their simulated ride metrics unchanged to 3 digits).
    """
    from dataclasses import replace

    K = design.controller
    limit = design.gamma_verified * (1.0 + gamma_tol)

    def measured(order: int, Kr, cl, r):
        return replace(design, controller=Kr, closed_loop=cl, gamma_verified=float(r.peak),
                       peak_frequency=float(r.frequency), norm=r,
                       source=f"{design.source} + balanced truncation to {order} states")

    def attempt(order: int, in_full: bool):
        """None (fails), a measured design, or (order, Kr, cl) proven below the limit by the quick test."""
        Kr = control.balred(K, order, method="truncate")
        if np.max(np.linalg.eigvals(np.asarray(Kr.A, dtype=float)).real) >= 0:
            return None
        cl = closed_loop(plant, Kr, n_meas, n_con)
        if np.max(np.linalg.eigvals(np.asarray(cl.A, dtype=float)).real) >= 0:
            return None
        verdict = "unsure" if in_full else below_level(cl, limit)[0]
        if verdict == "above":
            return None
        r = hinf_norm_report(cl) if verdict == "unsure" else None
        if (r is not None and r.upper_bound > limit) or (accept is not None and not accept(Kr)):
            return None
        return (order, Kr, cl) if r is None else measured(order, Kr, cl, r)

    def bisect(in_full: bool):
        lo, hi, best = 0, K.nstates, design
        while hi - lo > 1:
            mid = (lo + hi) // 2
            got = attempt(mid, in_full)
            if got is None:
                lo = mid
            else:
                hi, best = mid, got
        return best

    best = bisect(in_full=False)
    if isinstance(best, tuple):  # proven below the limit by the quick test: measured in full now
        order, Kr, cl = best
        r = hinf_norm_report(cl)
        best = measured(order, Kr, cl, r) if r.upper_bound <= limit else bisect(in_full=True)
    return best


def _failure_message(name: str, trials: list[GammaTrial], gamma_max: float) -> str:
    parts = []
    for t in trials:
        parts.append(f"{t.routine} gamma={t.gamma:.6g}: {t.outcome} ({t.message})")
    return (f"H-infinity synthesis for plant '{name}': no verified design for gamma up to "
            f"{gamma_max:.6g}; " + "; ".join(parts))


def discretize_controller(controller: control.StateSpace, dt: float, *, method: str = "tustin",
                          prewarp_frequency: float | None = None):
    """Discrete-time matrices of a continuous controller, for the stepping kernel.

    Tustin (bilinear) is the default: it maps the open left half-plane onto the open unit
    disc, so a stable controller stays stable for any ``dt``, and it matches the continuous
    frequency response up to the frequency warping ``w_d = (2 / dt) tan(w dt / 2)``, without
    the half-sample lag of a zero-order-hold equivalent. The controller's input is the sampled
    measurement, not a held signal, so ZOH's exactness assumption does not apply to it (it
    does to the *plant*, whose force input is held). Pass ``prewarp_frequency`` (e.g. the
    wheel-hop frequency, where the design's peak sits) to make the match exact there.
    Caution: a controller pole at ``s = -a`` with ``a dt > 2`` maps to a negative real ``z``
    (a mode alternating in sign every step); near-optimal H-infinity controllers can have
    such fast poles, see :attr:`HinfDesign.controller_poles`. ``method="zoh"`` maps them to
    ``z = exp(-a dt) ~ 0`` instead.

    Parameters
    ----------
    controller : control.StateSpace
        Continuous-time controller.
    dt : float
        Sampling period [s], ``> 0``.
    method : {"tustin", "zoh"}, optional
        Discretization.
    prewarp_frequency : float, optional
        Frequency [rad/s] matched exactly by Tustin (``< pi / dt``); ignored by ZOH.

    Returns
    -------
    Ad, Bd, Cd, Dd : ndarray
        ``x[k+1] = Ad x[k] + Bd y[k]``, ``u[k] = Cd x[k] + Dd y[k]`` (float64, C-contiguous).
    """
    if not isinstance(controller, control.StateSpace) or not controller.isctime():
        raise InputError("must be a continuous-time control.StateSpace", "argument 'controller'")
    if not (np.isfinite(dt) and dt > 0):
        raise InputError(f"must be finite and > 0, got {dt!r}", "argument 'dt'")
    if method not in ("tustin", "zoh"):
        raise InputError(f"must be 'tustin' or 'zoh', got {method!r}", "argument 'method'")
    if prewarp_frequency is not None:
        if method != "tustin":
            raise InputError("prewarp_frequency applies to method='tustin' only",
                             "argument 'prewarp_frequency'")
        if not (np.isfinite(prewarp_frequency) and 0 < prewarp_frequency < np.pi / dt):
            raise InputError(f"must lie in (0, pi/dt) = (0, {np.pi / dt:.6g}) rad/s, got "
                             f"{prewarp_frequency!r}", "argument 'prewarp_frequency'")
    Kd = control.sample_system(controller, dt, method=method, prewarp_frequency=prewarp_frequency)
    return tuple(np.ascontiguousarray(np.asarray(M, dtype=np.float64)) for M in (Kd.A, Kd.B, Kd.C, Kd.D))
