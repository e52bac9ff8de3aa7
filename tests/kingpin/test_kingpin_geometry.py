"""Frame, poses and the parameter definitions (references: the definitions in docs/kingpin.md, closed forms)."""

import ast
import inspect
from pathlib import Path

import numpy as np

import chassiskit.kingpin as kp
from chassiskit.kingpin.geometry import (
    angles_from_pose,
    axis_direction,
    axis_parameters,
    pose_from_angles,
    rotation_about,
    up_in_wheel_plane,
)


def test_pose_round_trip(kp_rng):
    # definitions steer = atan2(-m_x, m_y), camber = asin(-m_z), spin = asin(n_z)
    a = np.stack([kp_rng.uniform(-40, 40, 500), kp_rng.uniform(-8, 8, 500), kp_rng.uniform(-8, 8, 500)])
    R = pose_from_angles(*a)
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)
    np.testing.assert_allclose(np.stack(angles_from_pose(R)), a, atol=1e-11)


def test_pose_closed_forms():
    # pure steer delta: m = (-sin d, cos d, 0), n = (cos d, sin d, 0)
    d = np.radians(17.0)
    R = pose_from_angles(17.0, 0.0, 0.0)
    np.testing.assert_allclose(R[:, 1], [-np.sin(d), np.cos(d), 0.0], atol=1e-15)
    np.testing.assert_allclose(R[:, 0], [np.cos(d), np.sin(d), 0.0], atol=1e-15)
    # camber g, top outboard: m_z = -sin g and the in-plane up vector leans outboard (+y)
    g = np.radians(3.0)
    R = pose_from_angles(0.0, 3.0, 0.0)
    np.testing.assert_allclose(R[:, 1], [0.0, np.cos(g), -np.sin(g)], atol=1e-15)
    np.testing.assert_allclose(up_in_wheel_plane(R[:, 1]), [0.0, np.sin(g), np.cos(g)], atol=1e-15)
    # spin s: the forward line tilts up, n_z = sin s
    R = pose_from_angles(0.0, 0.0, 2.0)
    np.testing.assert_allclose(R[2, 0], np.sin(np.radians(2.0)), atol=1e-15)


def test_rodrigues_matches_quaternion_matrix_of_the_paper():
    # paper B's Euler-parameter matrix A (Haug) for e0 = cos(t/2), e = sin(t/2) k
    k = np.array([0.2, -0.3, 0.9])
    k /= np.linalg.norm(k)
    t = 0.7
    e0, (e1, e2, e3) = np.cos(t / 2), np.sin(t / 2) * k
    A = 2 * np.array([
        [e0**2 + e1**2 - 0.5, e1 * e2 - e0 * e3, e1 * e3 + e0 * e2],
        [e1 * e2 + e0 * e3, e0**2 + e2**2 - 0.5, e2 * e3 - e0 * e1],
        [e1 * e3 - e0 * e2, e2 * e3 + e0 * e1, e0**2 + e3**2 - 0.5],
    ])
    np.testing.assert_allclose(rotation_about(k, t), A, atol=1e-15)


def test_axis_direction_signs():
    # caster top rearward (-x), KPI top inboard (-y for a left wheel)
    d = axis_direction(5.0, 12.0)
    assert d[0] < 0 and d[1] < 0 and d[2] > 0
    np.testing.assert_allclose(-d[0] / d[2], np.tan(np.radians(5.0)), rtol=1e-14)
    np.testing.assert_allclose(-d[1] / d[2], np.tan(np.radians(12.0)), rtol=1e-14)


def test_axis_parameters_closed_form():
    # caster 10 deg, KPI 8 deg through G = (20, -30, 0); W0 = (0, 4, 300)
    t, k = np.tan(np.radians(10.0)), np.tan(np.radians(8.0))
    d = np.array([-t, -k, 1.0])
    G = np.array([20.0, -30.0, 0.0])
    W0 = np.array([0.0, 4.0, 300.0])
    p = axis_parameters(-d, G + 123.0 * d, W0)  # either sense, any point of the axis
    H = G + 300.0 * d
    ref = {
        "caster_deg": 10.0, "kpi_deg": 8.0, "scrub_radius_mm": 30.0, "caster_trail_mm": 20.0,
        "normal_trail_mm": 20.0 * np.cos(np.radians(10.0)),
        "kingpin_offset_wc_horizontal_mm": 4.0 - H[1],
        "kingpin_offset_wc_mm": (4.0 - H[1]) * np.cos(np.radians(8.0)),
        "caster_offset_wc_mm": 0.0 - H[0],
    }
    for key, v in ref.items():
        np.testing.assert_allclose(p[key], v, atol=1e-10, err_msg=key)
    np.testing.assert_allclose(p["ground_point_mm"], G, atol=1e-10)


def test_mirror_is_the_issue_rule_and_an_involution():
    t = kp.synthesize(kp.AxisGeometry.from_parameters(6, 11, 20, 15, 300), np.linspace(-10, 10, 5))
    m = t.mirrored()
    for c in kp.CANONICAL_COLUMNS:
        sign = -1.0 if c in ("steer_deg", "wc_y_mm", "contact_y_mm") else 1.0
        np.testing.assert_array_equal(getattr(m, c), sign * getattr(t, c))
        np.testing.assert_array_equal(getattr(m.mirrored(), c), getattr(t, c))


def test_no_assert_in_library_code():
    # style: no `assert` in library code (it vanishes under python -O)
    root = Path(kp.__file__).parent
    files = list(root.glob("*.py")) + [root.parent / "cli" / "kingpin.py"]
    offenders = [f"{f.name}:{n.lineno}" for f in files for n in ast.walk(ast.parse(f.read_text()))
                 if isinstance(n, ast.Assert)]
    assert offenders == []


def test_public_api_documented():
    for name in kp.__all__:
        obj = getattr(kp, name)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            assert obj.__doc__ and obj.__doc__.strip(), name


def test_package_doctest():
    import doctest

    failed, attempted = doctest.testmod(kp, verbose=False)
    assert attempted >= 3 and failed == 0
