"""Every method on every rig behaviour (reference: the forward model's design values, paper B Table 2)."""

import numpy as np
import pytest

from chassiskit.kingpin import RESULT_KEYS, AxisGeometry, fit_screw_axis, solve, synthesize
from chassiskit.kingpin.geometry import axis_parameters
from chassiskit.reproduce.guo2011.runs import paper_b_geometry

RIGS = {
    "fixed-pad": dict(rig="fixed-pad"),
    "constant-load": dict(rig="constant-load"),
    "drifting-pad": dict(rig="fixed-pad", pad_drift_mm_per_deg=0.1, pad_drift_mm_per_deg2=0.005),
    "constant-load-drifting": dict(rig="constant-load", pad_drift_mm_per_deg=-0.15),
}
#: Required accuracy on synthesized data: the exact methods within 0.005 deg / 0.02 mm, paper B's within 0.1 deg / 0.5 mm.
TOL = {"axis": (0.005, 0.02), "virtual": (0.005, 0.02), "symmetric_difference": (0.1, 0.5)}


def _random_geometries(n, seed=14):
    # the tested ranges: caster 0-10 deg, KPI 5-18 deg, scrub -20..+60 mm, trail -10..+40 mm, camber +-2 deg
    rng = np.random.default_rng(seed)
    return [AxisGeometry.from_parameters(rng.uniform(0, 10), rng.uniform(5, 18), rng.uniform(-20, 60),
                                         rng.uniform(-10, 40), rng.uniform(280, 340), rng.uniform(-2, 2))
            for _ in range(n)]


GEOMETRIES = {"table2": paper_b_geometry(), "corner_hi": AxisGeometry.from_parameters(10, 18, 60, 40, 340, 2),
              "corner_lo": AxisGeometry.from_parameters(0, 5, -20, -10, 280, -2),
              **{f"random{i}": g for i, g in enumerate(_random_geometries(8))}}
#: A symmetric +-20 deg sweep (paper B's Table 2 range) for every method; +-25 deg without a
#: straight-ahead row and an unordered asymmetric sweep for the exact method. Paper B's method is
#: within 0.5 mm only to about +-20 deg: its small-angle bias reaches 0.62 mm of n_tau at +-25 deg,
#: and on the asymmetric steps its even terms leak (0.09 deg, 0.74 mm of n_tau), on these geometries.
SWEEPS = {"sym": np.linspace(-20, 20, 41), "sym25": np.linspace(-25, 25, 20),
          "asym": np.random.default_rng(3).permutation(np.linspace(-27.3, 22.1, 23))}
METHODS = {"sym": ("axis", "symmetric_difference", "virtual"), "sym25": ("axis",), "asym": ("axis",)}


def _check(r, truth, method, what):
    tol_deg, tol_mm = TOL[method]
    for k in RESULT_KEYS:
        np.testing.assert_allclose(r[k], truth[k], atol=tol_deg if k.endswith("_deg") else tol_mm,
                                   err_msg=f"{what} {k}")


@pytest.mark.parametrize("name", sorted(GEOMETRIES))
@pytest.mark.parametrize("rig", sorted(RIGS))
def test_every_method_is_exact_on_every_rig(name, rig):
    g = GEOMETRIES[name]
    truth = g.parameters()
    for side in ("left", "right"):
        for sweep, steer in SWEEPS.items():
            t = synthesize(g, steer, side=side, **RIGS[rig])
            for method in METHODS[sweep]:
                r = solve(t, method, side=side, n_boot=0).parameters
                _check(r, truth, method, f"{method} {side} {sweep}")


@pytest.mark.parametrize("method", ["axis", "symmetric_difference", "virtual"])
def test_the_rig_does_not_change_the_result(method):
    # same wheel motion, four pad behaviours: the results agree with each other to the exact tolerance
    g = GEOMETRIES["random3"]
    res = [solve(synthesize(g, SWEEPS["sym"], **kw), method, n_boot=0).parameters for kw in RIGS.values()]
    for k in RESULT_KEYS:
        spread = max(r[k] for r in res) - min(r[k] for r in res)
        assert spread <= (0.005 if k.endswith("_deg") else 0.02), (k, spread)


def test_the_old_mean_ground_was_biased_on_constant_load_data():
    # a case with KPI 17.5 deg, design scrub 21.39 mm and trail 62.11 mm. W0 as the plain mean of the
    # per-row estimates puts the ground at the mean pad height: scrub and trail off by 0.1-0.3 mm, KPI exact
    g = AxisGeometry.from_parameters(8.0, 17.5, 21.39, 62.11, 310.0, static_camber_deg=-1.0)
    t = synthesize(g, np.linspace(-25, 25, 51), rig="constant-load")
    R, wc, w0r = t.poses(), t.wheel_centre_displacement(), t.straight_ahead_centre_per_row()
    old = fit_screw_axis(R, wc, w0r.mean(0)).parameters
    new = solve(t, n_boot=0).parameters
    assert abs(old["scrub_radius_mm"] - 21.39) > 0.1 and abs(old["caster_trail_mm"] - 62.11) > 0.05
    np.testing.assert_allclose(old["kpi_deg"], 17.5, atol=1e-9)
    np.testing.assert_allclose([new["scrub_radius_mm"], new["caster_trail_mm"]], [21.39, 62.11], atol=0.002)
    # closed form of the old bias: W0 off by d = (0, 0, mean(e_z) - W0_z) moves every position, and so
    # the fitted axis, by d: the design axis translated by d, cut by z = 0
    d = np.array([0.0, 0.0, w0r[:, 2].mean() - g.wheel_centre0_mm[2]])
    p = axis_parameters(g.direction, g.ground_point_mm + d, g.wheel_centre0_mm + d)
    np.testing.assert_allclose(old["scrub_radius_mm"], p["scrub_radius_mm"], atol=1e-3)
    np.testing.assert_allclose(old["caster_trail_mm"], p["caster_trail_mm"], atol=1e-3)


def test_ground_diagnostics_report_the_pad():
    g = GEOMETRIES["table2"]
    fixed = solve(synthesize(g, SWEEPS["sym"]), n_boot=0).diagnostics
    cl = solve(synthesize(g, SWEEPS["sym"], rig="constant-load"), n_boot=0).diagnostics
    # fixed pad: no pad motion; constant load: the pad follows the wheel-centre rise (forward model's range)
    assert max(abs(fixed["straight_ahead_ground"]["pad_height_min_mm"]),
               abs(fixed["straight_ahead_ground"]["pad_height_max_mm"])) < 1e-9
    t = synthesize(g, SWEEPS["sym"], rig="constant-load")
    pad = g.wheel_centre0_mm[2] + t.wc_z_mm - t.loaded_radius_mm * np.cos(np.radians(t.camber_deg))
    # (to the ground cubic's interpolation error, < 0.003 mm: chassiskit.kingpin.ground)
    np.testing.assert_allclose([cl["straight_ahead_ground"]["pad_height_min_mm"],
                                cl["straight_ahead_ground"]["pad_height_max_mm"]], [pad.min(), pad.max()], atol=0.003)
    # the contact columns agree with the pose horizontally on both rigs
    assert fixed["contact_consistency_rms_mm"] < 1e-9 and cl["contact_consistency_rms_mm"] < 1e-9
