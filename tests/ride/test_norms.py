"""Tests of chassiskit.ride.control.norms: the independent H-infinity norm.

Reference values: closed forms (first- and second-order systems, a lead filter), SLICOT AB13DD
through ``control.linfnorm`` (a separate implementation of the same kind of algorithm), and a
dense frequency grid evaluated with python-control's own frequency response.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from chassiskit.errors import InputError
from chassiskit.ride.control.norms import hinf_norm, hinf_norm_report, is_stable, sigma_max


@pytest.fixture
def rng():
    return np.random.default_rng(20240611)


def random_stable_mimo(rng, n, p, m, *, min_damping=0.005):
    """Random stable MIMO system: real and lightly-to-well damped complex poles, random
    orthogonal similarity, random B, C, D. Seeded by the caller's generator."""
    blocks = []
    k = 0
    while k < n:
        if n - k >= 2 and rng.random() < 0.7:
            wn = 10 ** rng.uniform(-1, 2)
            zeta = 10 ** rng.uniform(np.log10(min_damping), np.log10(0.7))
            re, im = -zeta * wn, wn * np.sqrt(1 - zeta**2)
            blocks.append(np.array([[re, im], [-im, re]]))
            k += 2
        else:
            blocks.append(np.array([[-(10 ** rng.uniform(-1, 2))]]))
            k += 1
    from scipy.linalg import block_diag
    from scipy.stats import ortho_group

    Q = ortho_group.rvs(n, random_state=rng)
    A = Q @ block_diag(*blocks) @ Q.T
    return control.ss(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)),
                      0.3 * rng.standard_normal((p, m)))


@pytest.mark.parametrize("a", [0.5, 2.0, 30.0])
def test_first_order_peak_is_dc_gain(a):
    # Closed form: |1/(j w + a)| = 1/sqrt(w^2 + a^2), largest at w = 0: 1/a.
    peak, w = hinf_norm(control.ss([[-a]], [[1.0]], [[1.0]], [[0.0]]))
    assert peak == pytest.approx(1.0 / a, rel=1e-9)
    assert w == pytest.approx(0.0, abs=1e-6 * a)


@pytest.mark.parametrize("zeta", [0.01, 0.1, 0.3, 0.6])
def test_second_order_resonance_peak(zeta):
    # Closed form for wn^2 / (s^2 + 2 zeta wn s + wn^2), zeta < 1/sqrt(2):
    # peak 1 / (2 zeta sqrt(1 - zeta^2)) at w = wn sqrt(1 - 2 zeta^2).
    wn = 7.0
    G = control.ss(control.tf([wn**2], [1.0, 2 * zeta * wn, wn**2]))
    peak, w = hinf_norm(G)
    assert peak == pytest.approx(1.0 / (2 * zeta * np.sqrt(1 - zeta**2)), rel=1e-8)
    # The peak is flat (quadratic) in w, so its location is known to ~sqrt(rtol) only.
    assert w == pytest.approx(wn * np.sqrt(1 - 2 * zeta**2), rel=2e-3)


def test_second_order_overdamped_peak_at_zero():
    # Closed form: for zeta >= 1/sqrt(2) |G(jw)| decreases monotonically from G(0) = 1.
    G = control.ss(control.tf([4.0], [1.0, 2 * 0.9 * 2.0, 4.0]))
    peak, w = hinf_norm(G)
    assert peak == pytest.approx(1.0, rel=1e-9)
    assert w == pytest.approx(0.0, abs=1e-3)


def test_peak_at_infinity_from_feedthrough():
    # Closed form: |(10 s + 1)/(s + 1)|^2 = (100 w^2 + 1)/(w^2 + 1) rises to 100: sup = 10 at w -> inf.
    peak, w = hinf_norm(control.ss(control.tf([10.0, 1.0], [1.0, 1.0])))
    assert peak == pytest.approx(10.0, rel=1e-9)
    assert w == np.inf


def test_static_gain_is_its_largest_singular_value():
    # Reference: numpy SVD of D.
    D = np.array([[1.0, 2.0], [3.0, -1.0], [0.5, 0.0]])
    peak, _ = hinf_norm(control.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((3, 0)), D))
    assert peak == pytest.approx(np.linalg.svd(D, compute_uv=False)[0], rel=1e-12)


@pytest.mark.parametrize("trial", range(8))
def test_random_mimo_against_ab13dd_and_dense_grid(trial):
    rng = np.random.default_rng([20240611, trial])
    n, p, m = int(rng.integers(2, 11)), int(rng.integers(1, 5)), int(rng.integers(1, 5))
    G = random_stable_mimo(rng, n, p, m)
    r = hinf_norm_report(G, rtol=1e-8)
    assert r.certified and r.stable
    # Reference 1: SLICOT AB13DD (control.linfnorm); L-inf = H-inf for a stable system.
    ref, _ = control.linfnorm(G, tol=1e-10)
    assert r.peak == pytest.approx(ref, rel=1e-6)
    # Reference 2: dense grid with python-control's frequency response (a lower bound that
    # is close when the grid resolves the peak).
    lam = np.linalg.eigvals(G.A)
    poles = np.abs(lam)
    # 8000 log points plus each pole's modulus and imaginary part, where sharp peaks sit.
    w = np.unique(np.concatenate([np.logspace(np.log10(poles.min()) - 2, np.log10(poles.max()) + 2,
                                              8000), poles, np.abs(lam.imag)]))
    H = G(1j * w, squeeze=False)   # (p, m, len(w))
    grid = np.linalg.svd(np.moveaxis(H, 2, 0), compute_uv=False)[:, 0].max()
    assert r.peak >= grid * (1 - 1e-10)
    assert r.peak == pytest.approx(grid, rel=2e-3)
    # The returned frequency really carries the peak.
    assert sigma_max(G, [r.frequency])[0] == pytest.approx(r.peak, rel=1e-12)


def test_hamiltonian_and_sweep_agree_on_lightly_damped_system(rng):
    # Independent methods (Hamiltonian iteration vs refined sweep) must agree to the
    # certified accuracy on sharp peaks (damping down to 0.1 %).
    G = random_stable_mimo(rng, 8, 2, 3, min_damping=0.001)
    r = hinf_norm_report(G, rtol=1e-7)
    assert r.certified
    assert r.sweep_peak == pytest.approx(r.hamiltonian_peak, rel=1e-6)
    assert r.peak <= r.upper_bound <= r.peak * (1 + 2e-7) * (1 + 1e-12)


def test_unstable_and_marginal_systems_have_infinite_norm():
    unstable = control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]])
    integrator = control.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]])
    for G in (unstable, integrator):
        peak, w = hinf_norm(G)
        assert peak == np.inf and np.isnan(w)
        assert not is_stable(G)
    assert is_stable(control.ss([[-1e-3]], [[1.0]], [[1.0]], [[0.0]]))
    assert not is_stable(control.ss([[-1e-3]], [[1.0]], [[1.0]], [[0.0]]), margin=1e-2)


def test_bad_input_raises_input_error():
    with pytest.raises(InputError, match="StateSpace"):
        hinf_norm(control.tf([1.0], [1.0, 1.0]))
    with pytest.raises(InputError, match="continuous-time"):
        hinf_norm(control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 0.1))
    with pytest.raises(InputError, match="rtol"):
        hinf_norm(control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]), rtol=0.0)


def test_ill_conditioned_near_optimal_closed_loop_is_certified():
    # The mixed-sensitivity example of python-control's augw docs (unstable plant 1/(s - 1)):
    # control.hinfsyn's near-optimal controller puts a closed-loop pole at ~-6e8 rad/s beside
    # the weight pole at -0.01, and sigma_max is flat to 1e-6 over all frequencies. Before
    # balancing, the evaluation lost ~5 digits, showed spurious peaks (2.09167) and could not
    # be certified. Reference: SB10AD's reported gamma 2.0915486 for this plant (which the
    # refined sweep and the Hamiltonian iteration here reproduce independently), and the
    # closed-form lower bound sigma_max(D) = sigma_max(G(j inf)).
    import warnings

    g = control.tf([1.0], [1.0, -1.0])
    w1 = control.tf([1.0, 10.0], [10.0, 0.1])
    w3 = control.tf([1.0, 0.1], [0.01, 1.0])
    with warnings.catch_warnings():
        # python-control 0.10.2's augw calls its own deprecated connect(): not ours to fix.
        warnings.filterwarnings("ignore", "connect\\(\\) is deprecated", FutureWarning)
        P = control.augw(g, w1, control.tf([0.1], [1.0]), w3)
    K, CL, gam, _ = control.hinfsyn(P, 1, 1)
    assert np.min(np.linalg.eigvals(CL.A).real) < -1e8        # the ill-conditioning is there
    r = hinf_norm_report(CL)
    assert r.certified
    assert r.peak == pytest.approx(gam, rel=1e-5)
    assert r.sweep_peak == pytest.approx(r.hamiltonian_peak, rel=2e-6)
    assert r.peak >= np.linalg.svd(np.asarray(CL.D), compute_uv=False)[0] * (1 - 1e-12)


def test_zero_transfer_with_states_has_zero_norm():
    # C A^k B = 0 for all k and D = 0 (B excites a mode C does not see): G = 0, norm 0.
    G = control.ss(np.diag([-1.0, -2.0]), [[1.0], [0.0]], [[0.0, 1.0]], [[0.0]])
    assert hinf_norm(G)[0] == 0.0


@pytest.mark.parametrize("p, m", [(3, 5), (5, 3), (4, 4), (1, 6)])
def test_schur_frequency_response_equals_the_direct_solve(p, m):
    """The norm routines evaluate G(jw) from A's complex Schur form by triangular substitution over a
    batch of frequencies (norms._Response); the reference is the direct complex solve per frequency
    (norms._sigma_max, LU), on random stable systems with clustered, lightly damped and fast poles,
    both orientations of the substitution (p < m and p >= m), w = 0 and w = inf included. The Schur
    evaluator only locates the sweep's peaks (every value returned is a direct solve), so 1e-6
    relative is what it needs; measured here: 2e-9 (the similarity that fills A costs digits)."""
    from chassiskit.ride.control import norms

    rng = np.random.default_rng(p * 10 + m)
    n = 40
    poles = np.r_[-rng.uniform(0.01, 1e4, 10), -1e-3 * np.ones(4)]
    pairs = [(-z * w, w * np.sqrt(1 - z * z)) for z, w in zip(rng.uniform(1e-3, 0.3, 13), rng.uniform(1, 1e3, 13))]
    A = np.zeros((n, n))
    A[:14, :14] = np.diag(poles)
    for k, (re, im) in enumerate(pairs):
        i = 14 + 2 * k
        A[i:i + 2, i:i + 2] = [[re, im], [-im, re]]
    S = rng.normal(size=(n, n))
    A = S @ A @ np.linalg.inv(S)  # a full matrix with those poles
    B, C, D = rng.normal(size=(n, m)), rng.normal(size=(p, n)), 0.1 * rng.normal(size=(p, m))
    w = np.r_[0.0, np.logspace(-4, 5, 700), np.inf]
    ref = norms._sigma_max(A, B, C, D, w)
    got = norms._Response(A, B, C, D)(w)
    np.testing.assert_allclose(got, ref, rtol=1e-6)
