"""Paper B's method with re-derived signs (references: forward model, closed forms, paper B Table 2)."""

from pathlib import Path

import numpy as np
import pytest

from chassiskit.errors import InputError
from chassiskit.files import read_toml
from chassiskit.kingpin import AxisGeometry, RESULT_KEYS, solve, synthesize
from chassiskit.kingpin.paper import aggregate_slopes, pair_differences, pair_rows, paper_method, parameters_from_slopes
from chassiskit.reproduce.guo2011.runs import reproduce_paper_b

TABLES = read_toml(Path(__file__).parent / "data" / "paper_b_tables.toml")
TOL = {"deg": 0.002, "mm": 0.01}


def _tol(k):
    return TOL["deg"] if k.endswith("_deg") else TOL["mm"]


@pytest.mark.parametrize("side", ["left", "right"])
def test_small_angle_limit_is_exact(geometry, side):
    # within the paper's assumptions (no static camber, no screw pitch) the method is exact to first
    # order: at +-2 deg steer it must match the forward model's truth
    p = geometry.parameters()
    g = AxisGeometry.from_parameters(p["caster_deg"], p["kpi_deg"], p["scrub_radius_mm"], p["caster_trail_mm"],
                                     geometry.loaded_radius_mm)
    t = synthesize(g, np.linspace(-2, 2, 9), side=side)
    agg = solve(t, "symmetric_difference", side=side, n_boot=0).parameters
    truth = g.parameters()
    for k in RESULT_KEYS:
        np.testing.assert_allclose(agg[k], truth[k], atol=_tol(k) * (3 if k.endswith("mm") else 1), err_msg=k)


def test_static_camber_first_order_error_and_its_correction():
    # the paper takes m ~ g (camber neglected); to first order in steer its caster then is
    # tan(tau_p) = tan(tau) cos(g0)^2 / (cos(g0) - tan(sigma) sin(g0)) (closed form, derived in this frame);
    # parameters_from_slopes with the straight-ahead camber inverts that (reference: the design values)
    tau, sig, g0 = 14.0, 6.0, -2.5
    g = AxisGeometry.from_parameters(tau, sig, 2.0, 70.0, 340.0, static_camber_deg=g0)
    t = synthesize(g, np.linspace(-1, 1, 9))
    pairs = pair_differences(t, min_steer_deg=0.2)
    raw = parameters_from_slopes(aggregate_slopes(pairs)[0])  # the paper's equations, g0 = 0
    c, s = np.cos(np.radians(g0)), np.sin(np.radians(g0))
    ref = np.degrees(np.arctan(np.tan(np.radians(tau)) * c * c / (c - np.tan(np.radians(sig)) * s)))
    np.testing.assert_allclose(raw["caster_deg"], ref, atol=0.002)
    assert abs(raw["caster_deg"] - tau) > 0.05
    np.testing.assert_allclose(pairs.static_camber_deg, g0, atol=1e-6)
    agg = paper_method(t, min_steer_deg=0.2).parameters
    truth = g.parameters()
    for k in RESULT_KEYS:
        np.testing.assert_allclose(agg[k], truth[k], atol=0.002 if k.endswith("_deg") else 0.01, err_msg=k)


def test_bias_grows_with_steer_range():
    # the residual small-angle bias grows roughly as steer^2 (forward model)
    g = AxisGeometry.from_parameters(5.0, 12.0, 16.0, 13.0, 300.0)
    err = []
    for m in (5.0, 10.0, 20.0):
        agg = paper_method(synthesize(g, np.linspace(-m, m, 21))).parameters
        err.append(abs(agg["scrub_radius_mm"] - 16.0))
    assert err[0] < err[1] < err[2]
    np.testing.assert_allclose(err[2] / err[1], 4.0, rtol=0.35)


def test_printed_formulas_have_wrong_signs():
    # closed form of the printed nominal-contact sign error: K_printed - K = -2 R sin(theta_c) (cos d, sin d),
    # so scrub_printed ~ scrub + 2 R tan(KPI); Eq. (2) as printed gives -KPI
    g = AxisGeometry.from_parameters(5.0, 12.0, 16.0, 13.0, 300.0)
    t = synthesize(g, np.linspace(-2, 2, 9))
    printed = paper_method(t, as_printed=True, min_steer_deg=0.4).parameters
    np.testing.assert_allclose(printed["kpi_deg"], -12.0, atol=0.01)
    np.testing.assert_allclose(printed["scrub_radius_mm"] - 16.0, 2 * 300.0 * np.tan(np.radians(12.0)), rtol=0.01)
    ours = paper_method(t, min_steer_deg=0.4).parameters
    np.testing.assert_allclose(ours["kpi_deg"], 12.0, atol=0.002)
    np.testing.assert_allclose(ours["scrub_radius_mm"], 16.0, atol=0.01)


def test_asymmetric_toe_uses_the_sine_difference():
    # right steps 10 % smaller than left ones (Ackermann-like): ds = sin(d_l) - sin(d_r) keeps the method
    # right; the printed 2 sin(d) would scale every slope by about (1 + 0.9) / 2
    g = AxisGeometry.from_parameters(5.0, 12.0, 16.0, 13.0, 300.0)
    left = np.linspace(1, 8, 8)
    t = synthesize(g, np.concatenate([-0.9 * left, [0.0], left]))
    pairs = pair_differences(t)
    assert pairs.n_pairs == 7  # -0.9 deg is below the 1 deg pairing floor
    np.testing.assert_allclose(pairs.steer_right_deg, -0.9 * pairs.steer_left_deg, rtol=1e-9)
    ours = parameters_from_slopes(aggregate_slopes(pairs)[0])
    truth = g.parameters()
    # what remains is the even terms' leakage, (d_l^2 - d_r^2) times their curvature (forward model):
    # below 0.1 deg and 0.5 mm here
    for k in RESULT_KEYS:
        np.testing.assert_allclose(ours[k], truth[k], atol=0.1 if k.endswith("_deg") else 0.5, err_msg=k)
    two_sin = 2 * np.sin(np.radians(pairs.steer_left_deg))
    printed_den = parameters_from_slopes(
        np.sum(pairs.diff * two_sin[:, None], 0) / np.sum(two_sin**2))
    # ds = sin(d) + sin(0.9 d) ~ 1.9 sin(d): the printed denominator scales every slope by 0.95
    np.testing.assert_allclose(np.tan(np.radians(printed_den["caster_deg"])) / np.tan(np.radians(ours["caster_deg"])),
                               0.95, atol=2e-3)
    np.testing.assert_allclose(printed_den["scrub_radius_mm"] / ours["scrub_radius_mm"], 0.95, atol=2e-3)


def test_pairing():
    s = np.array([0.0, 3.0, -2.9, 6.0, -6.2, 9.0, 0.3, -0.2, 12.0])
    left, right = pair_rows(s)
    np.testing.assert_array_equal(s[left], [3.0, 6.0])
    np.testing.assert_array_equal(s[right], [-2.9, -6.2])


def test_no_pairs_is_an_input_error():
    g = AxisGeometry.from_parameters(5.0, 12.0, 16.0, 13.0, 300.0)
    t = synthesize(g, np.array([-1.5, 0.0, 6.0, 12.0, 18.0]))
    with pytest.raises(InputError, match="pair"):
        solve(t, "symmetric_difference", n_boot=0)


def test_reproduce_table2():
    # sources: paper B Table 2 (design, solved) and the forward model
    r = reproduce_paper_b(noise_seed=0, n_boot=100)
    rows = {row["parameter"]: row for row in r.table2}
    assert set(rows) == set(TABLES["table2"])
    for k, ref in TABLES["table2"].items():
        row = rows[k]
        assert row["design"] == ref["design"] and row["paper"] == ref["solved"]
        np.testing.assert_allclose(row["ours_axis"], ref["design"], atol=1e-8, err_msg=k)
        # the symmetric-difference method at +-20 deg: within the paper's own stated error
        # (0.05 deg, 0.5 mm) of the design
        np.testing.assert_allclose(row["ours_paper_method"], ref["design"],
                                   atol=0.05 if k.endswith("_deg") else 0.5, err_msg=k)
    # rig-like case: the axis fit's interval is reported for every key
    assert set(r.rig_like["axis"]["ci95"]) == set(RESULT_KEYS)
    # moving-axis case: virtual follows the instantaneous truth, one fixed axis does not fit
    for k, e in r.moving_axis["virtual_max_abs_error"].items():
        assert e < (0.01 if k.endswith("_deg") else 0.05), k
    assert r.moving_axis["axis"]["residual_rms_mm"] > 0.5
