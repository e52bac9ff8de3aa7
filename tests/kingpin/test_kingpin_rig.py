"""The rig behaviours of the forward model (reference: an independent lowest-point search on the wheel disc)."""

import numpy as np
import pytest

from chassiskit.cli import main
from chassiskit.errors import InputError
from chassiskit.kingpin import RIGS, AxisGeometry, read_steer_test, synthesize
from chassiskit.kingpin.geometry import pose_from_angles

GEOM = AxisGeometry.from_parameters(8.0, 17.5, 21.39, 62.11, 310.0, static_camber_deg=-1.0)
STEER = np.linspace(-30.0, 24.0, 19)


def lowest_point(test, radius_mm):
    """Brute force: the lowest point on each row's wheel circle of the given radius.

    Independent of the synthesiser's closed form (which goes along the in-plane up line):
    the circle is spanned by the pose's forward line n and its up line n x m; a grid of
    20001 angles, then 20001 angles across the best two steps (angle error ~3e-8 rad,
    ~1e-5 mm horizontally at 310 mm).
    """
    R = pose_from_angles(test.steer_deg, test.camber_deg, test.spin_deg)
    W = GEOM.wheel_centre0_mm + test.wheel_centre_displacement()
    out = []
    for i in range(test.n_rows):
        n, u = R[i, :, 0], R[i, :, 2]
        phi = np.linspace(-np.pi, np.pi, 20001)
        for _ in range(2):
            z = np.cos(phi) * n[2] + np.sin(phi) * u[2]
            j = int(np.argmin(z))
            step = phi[1] - phi[0]
            best = phi[j]
            phi = np.linspace(best - step, best + step, 20001)
        out.append(W[i] + radius_mm[i] * (np.cos(best) * n + np.sin(best) * u))
    return np.array(out)


def test_same_wheel_motion_on_every_rig():
    # the rig changes only the contact and radius columns, never the wheel's pose
    rows = {rig: synthesize(GEOM, STEER, rig=rig) for rig in RIGS}
    drift = synthesize(GEOM, STEER, pad_drift_mm_per_deg=0.1, pad_drift_mm_per_deg2=0.005)
    for t in (*rows.values(), drift):
        for c in ("steer_deg", "camber_deg", "spin_deg", "wc_x_mm", "wc_y_mm", "wc_z_mm"):
            np.testing.assert_allclose(getattr(t, c), getattr(rows["fixed-pad"], c), atol=1e-12, err_msg=c)


def test_constant_load_keeps_the_radius_and_the_pad_follows_the_wheel():
    t = synthesize(GEOM, STEER, rig="constant-load")
    np.testing.assert_allclose(t.loaded_radius_mm, GEOM.loaded_radius_mm, rtol=1e-13)
    low = lowest_point(t, t.loaded_radius_mm)
    # horizontal contact = the disc's lowest point (grid step 3e-5 rad: < 1e-5 mm)
    np.testing.assert_allclose(low[:, :2], np.stack([t.contact_x_mm, t.contact_y_mm], -1), atol=1e-4)
    # the pad is not on the straight-ahead ground: it rises and falls by millimetres with steer,
    # to W_z - R0 cos(camber) (closed form: the disc's lowest point is R0 cos(camber) below its centre)
    w_z = GEOM.wheel_centre0_mm[2] + t.wc_z_mm
    np.testing.assert_allclose(low[:, 2], w_z - GEOM.loaded_radius_mm * np.cos(np.radians(t.camber_deg)), atol=1e-6)
    assert np.ptp(low[:, 2]) > 5.0
    np.testing.assert_allclose(low[STEER == 0.0, 2], 0.0, atol=1e-6)


def test_fixed_pad_and_drifting_pad_heights():
    # fixed pad: the lowest point of the disc (radius = the radius column) is on z = 0;
    # drifting pad: at the requested height a steer + b steer^2
    fixed = synthesize(GEOM, STEER, rig="fixed-pad")
    np.testing.assert_allclose(lowest_point(fixed, fixed.loaded_radius_mm)[:, 2], 0.0, atol=1e-6)
    d = synthesize(GEOM, STEER, pad_drift_mm_per_deg=0.1, pad_drift_mm_per_deg2=0.005)
    low = lowest_point(d, d.loaded_radius_mm)
    np.testing.assert_allclose(low[:, 2], 0.1 * STEER + 0.005 * STEER**2, atol=1e-6)
    np.testing.assert_allclose(low[:, :2], np.stack([d.contact_x_mm, d.contact_y_mm], -1), atol=1e-4)


def test_straight_ahead_row_is_on_the_design_ground_on_every_rig():
    for rig in RIGS:
        t = synthesize(GEOM, np.array([-5.0, 0.0, 5.0]), rig=rig, pad_drift_mm_per_deg=0.3)
        np.testing.assert_allclose([t.contact_x_mm[1], t.contact_y_mm[1]], 0.0, atol=1e-10)
        np.testing.assert_allclose(t.loaded_radius_mm[1], GEOM.loaded_radius_mm, rtol=1e-13)


@pytest.mark.parametrize("kwargs, where", [
    (dict(rig="floating"), "rig"),
    (dict(pad_drift_mm_per_deg=float("nan")), "pad_drift_mm_per_deg"),
])
def test_bad_rig_options(kwargs, where):
    with pytest.raises(InputError, match=where):
        synthesize(GEOM, STEER, **kwargs)


def test_synth_cli_writes_both_rigs(tmp_path, capsys):
    out = {}
    for rig in RIGS:
        p = tmp_path / f"{rig}.csv"
        assert main(["kingpin", "synth", "--rig", rig, "--kpi-deg", "17.5", "--out", str(p)]) == 0
        out[rig] = read_steer_test(p)
    np.testing.assert_allclose(out["constant-load"].loaded_radius_mm, 300.0, rtol=1e-12)  # --loaded-radius-mm default
    assert np.ptp(out["fixed-pad"].loaded_radius_mm) > 1.0
    p = tmp_path / "drift.csv"
    assert main(["kingpin", "synth", "--pad-drift-mm-per-deg", "0.2", "--out", str(p)]) == 0
    capsys.readouterr()
    assert main(["kingpin", "synth", "--rig", "floating"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown rig 'floating'" in err[0]
