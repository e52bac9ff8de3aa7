"""The forward model (references: the definitions in docs/kingpin.md, paper B Table 2, closed forms)."""

from pathlib import Path

import numpy as np
import pytest

from chassiskit.errors import InputError
from chassiskit.files import read_toml
from chassiskit.kingpin import AxisGeometry, MovingAxisGeometry, steer_sweep, synthesize
from chassiskit.kingpin.geometry import pose_from_angles, up_in_wheel_plane

TABLES = read_toml(Path(__file__).parent / "data" / "paper_b_tables.toml")


def test_from_offsets_holds_all_six_design_values():
    # source: paper B Table 2 design column (data/paper_b_tables.toml)
    d = {k: v["design"] for k, v in TABLES["table2"].items()}
    g = AxisGeometry.from_offsets(d["caster_deg"], d["kpi_deg"], d["scrub_radius_mm"], d["caster_trail_mm"],
                                  d["kingpin_offset_wc_mm"], d["caster_offset_wc_mm"])
    p = g.parameters()
    for k, v in d.items():
        np.testing.assert_allclose(p[k], v, atol=1e-9, err_msg=k)
    # the loaded radius this implies (closed form, W0_z = (n_tau + r_tau) / tan(tau))
    wz = (13.22 + 13.26) / np.tan(np.radians(5.06))
    np.testing.assert_allclose(g.wheel_centre0_mm[2], wz, rtol=1e-12)
    np.testing.assert_allclose(g.loaded_radius_mm, 299.0605, atol=1e-3)


def test_straight_ahead_rows(geometry):
    # by definition (docs/kingpin.md): at straight-ahead W0 = C0 + R * (in-plane up), contact and wc displacements vanish
    t = synthesize(geometry, np.array([-5.0, 0.0, 5.0]))
    np.testing.assert_allclose([t.wc_x_mm[1], t.wc_y_mm[1], t.wc_z_mm[1], t.contact_x_mm[1], t.contact_y_mm[1]],
                               0.0, atol=1e-10)
    np.testing.assert_allclose(t.loaded_radius_mm[1], geometry.loaded_radius_mm, rtol=1e-13)
    np.testing.assert_allclose(t.camber_deg[1], geometry.static_camber_deg, atol=1e-12)
    np.testing.assert_allclose(t.spin_deg[1], 0.0, atol=1e-12)


def test_rows_hit_targets_and_contact_is_on_the_ground(geometry):
    steer = np.linspace(-30.0, 24.0, 19)
    t = synthesize(geometry, steer)
    np.testing.assert_allclose(t.steer_deg, steer, atol=1e-10)
    # contact = lowest point of the disc: absolute centre - R * up lies on z = 0 (independent recomputation)
    R = pose_from_angles(t.steer_deg, t.camber_deg, t.spin_deg)
    W = geometry.wheel_centre0_mm + t.wheel_centre_displacement()
    C = W - t.loaded_radius_mm[:, None] * up_in_wheel_plane(R[:, :, 1])
    np.testing.assert_allclose(C[:, 2], 0.0, atol=1e-9)
    np.testing.assert_allclose(C[:, :2], np.stack([t.contact_x_mm, t.contact_y_mm], -1), atol=1e-9)


def test_odd_terms_have_the_derived_signs():
    # small-angle odd parts in this frame (derivation in paper.py): camber +tan(caster) sin(d),
    # spin +tan(KPI) sin(d) (paper Eq. 2 prints the opposite sign), wheel centre x -(W0_y - H_y) sin(d)
    g = AxisGeometry.from_parameters(6.0, 12.0, 15.0, 20.0, 300.0)
    t = synthesize(g, np.array([-0.2, 0.2]))
    ds = 2 * np.sin(np.radians(0.2))
    odd = lambda a: (a[1] - a[0]) / ds  # noqa: E731
    p = g.parameters()
    np.testing.assert_allclose(odd(np.sin(np.radians(t.camber_deg))), np.tan(np.radians(6.0)), rtol=2e-3)
    np.testing.assert_allclose(odd(np.sin(np.radians(t.spin_deg))), np.tan(np.radians(12.0)), rtol=2e-3)
    np.testing.assert_allclose(-odd(t.wc_x_mm), p["kingpin_offset_wc_horizontal_mm"], rtol=2e-3)
    np.testing.assert_allclose(odd(t.wc_y_mm), p["caster_offset_wc_mm"], rtol=5e-3)


def test_hardpoints_equal_parameters():
    # independent construction: put two points on a known axis and a wheel centre over C0,
    # all shifted by an arbitrary vehicle-frame offset
    g = AxisGeometry.from_parameters(7.0, 13.0, 18.0, 22.0, 310.0, static_camber_deg=-0.9)
    off = np.array([1200.0, 700.0, 40.0])
    lbj = g.ground_point_mm + 90.0 * g.direction + off
    ubj = g.ground_point_mm + 520.0 * g.direction + off
    h = AxisGeometry.from_hardpoints(lbj, ubj, g.wheel_centre0_mm + off, 310.0, static_camber_deg=-0.9)
    for k, v in g.parameters().items():
        np.testing.assert_allclose(h.parameters()[k], v, atol=1e-9, err_msg=k)


def test_right_side_is_the_mirror():
    g = AxisGeometry.from_parameters(5.0, 10.0, 20.0, 10.0, 300.0)
    left = synthesize(g, np.linspace(-20, 20, 9))
    right = synthesize(g, np.linspace(-20, 20, 9), side="right")
    for c in left.columns():
        np.testing.assert_array_equal(getattr(right.mirrored(), c), getattr(left, c))


def test_moving_axis_with_zero_rates_is_the_fixed_axis():
    g = AxisGeometry.from_parameters(8.0, 11.0, 25.0, 20.0, 305.0, -0.8)
    th = np.linspace(-0.5, 0.5, 11)
    R1, W1 = g.pose(th)
    R2, W2 = MovingAxisGeometry(g, {}).pose(th)
    np.testing.assert_allclose(R2, R1, atol=1e-12)
    np.testing.assert_allclose(W2, W1, atol=1e-9)


def test_moving_axis_integration_converges():
    # second-order integrator: halving the step quarters the difference to a fine reference
    g = AxisGeometry.from_parameters(8.0, 11.0, 25.0, 20.0, 305.0)
    rates = {"caster_deg": 0.05, "scrub_radius_mm": 0.8}
    th = np.array([0.4])
    ref = MovingAxisGeometry(g, rates, step_deg=0.005).pose(th)[1]
    e1 = np.abs(MovingAxisGeometry(g, rates, step_deg=0.4).pose(th)[1] - ref).max()
    e2 = np.abs(MovingAxisGeometry(g, rates, step_deg=0.2).pose(th)[1] - ref).max()
    np.testing.assert_allclose(e1 / e2, 4.0, rtol=0.1)


def test_updown_sweep_layout():
    s, d = steer_sweep(10.0, 5, "updown")
    np.testing.assert_array_equal(s, [0, 5, 10, 5, 0, -5, -10, -5, 0])
    assert list(d) == ["up"] * 3 + ["down"] * 4 + ["up"] * 2


def test_noise_is_seeded_and_has_the_requested_size():
    g = AxisGeometry.from_parameters(5.0, 10.0, 20.0, 10.0, 300.0)
    s = np.linspace(-20, 20, 4001)
    a = synthesize(g, s, noise_deg=0.02, noise_mm=0.2, seed=5)
    b = synthesize(g, s, noise_deg=0.02, noise_mm=0.2, seed=5)
    c = synthesize(g, s)
    np.testing.assert_array_equal(a.camber_deg, b.camber_deg)
    np.testing.assert_allclose(np.std(a.camber_deg - c.camber_deg), 0.02, rtol=0.05)
    np.testing.assert_allclose(np.std(a.wc_x_mm - c.wc_x_mm), 0.2, rtol=0.05)


@pytest.mark.parametrize("kwargs, where", [
    (dict(loaded_radius_mm=0.0), "loaded_radius_mm"),
    (dict(loaded_radius_mm=float("nan")), "loaded_radius_mm"),
    (dict(caster_deg=75.0), "caster_deg"),
])
def test_bad_geometry(kwargs, where):
    base = dict(caster_deg=5.0, kpi_deg=10.0, scrub_radius_mm=20.0, caster_trail_mm=10.0, loaded_radius_mm=300.0)
    with pytest.raises(InputError, match=where):
        AxisGeometry.from_parameters(**{**base, **kwargs})
