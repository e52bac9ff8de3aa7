"""A car that is not paper A's: per-axle and per-corner values, per-axle tracks, anti-roll bars, a seat
left of and behind the CG. The 14-DOF model against an assembly written here from the element
energies (not the library's code), the anti-roll bar against its closed form, and every downstream
path (modes, the exact stationary std, each controller, export to C, a sweep over one axle).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from chassiskit import vehicle
from chassiskit.ride import fullcar, road, stationary
from chassiskit.ride.simulation import simulate
from chassiskit.study.case import Case, run_case
from chassiskit.vehicle import FullCar, preset

DOCS = Path(__file__).resolve().parents[2] / "docs" / "vehicle.md"


def own_car(**changes) -> FullCar:
    """Every new feature at once; no two corners alike in the dampers, tracks asymmetric about the CG."""
    base = dict(
        sprung_mass=1290.0, roll_inertia=520.0, pitch_inertia=2100.0, yaw_inertia=2300.0,
        unsprung_mass={"front": 45.0, "rear": 42.0},
        susp_stiffness_z={"front": 30e3, "rear": 28e3},
        susp_damping_z=[2600.0, 2650.0, 2300.0, 2250.0],
        susp_stiffness_y={"front": 1.2e5, "rear": 1.0e5},
        susp_damping_y={"front": 1100.0, "rear": 900.0},
        tire_stiffness_z={"front": 230e3, "rear": 215e3},
        tire_stiffness_y={"front": 160e3, "rear": 150e3},
        seat_mass=90.0, seat_stiffness=25e3, seat_damping=900.0,
        cg_to_front_axle=1.2255, cg_to_rear_axle=1.6245,
        cg_to_left_track={"front": 0.80, "rear": 0.77}, cg_to_right_track={"front": 0.78, "rear": 0.79},
        seat_lateral_offset=-0.37, seat_longitudinal_offset=-0.15, lateral_attachment_height=-0.2,
        anti_roll_stiffness_front=25e3, anti_roll_stiffness_rear=12e3,
    )
    return vehicle.from_mapping({**base, **changes})


# -- the independent assembly ------------------------------------------------------------------------

def _deflections(car: FullCar, q: np.ndarray):
    """``[(deflection, stiffness, damping)]`` of every element at displacement ``q`` (DOF order of
    :data:`chassiskit.ride.fullcar.DOF`, written out here), from the point kinematics of the conventions:
    a body point at (x, y) moves up by ``zc - x pitch + y roll``; at height h sideways by
    ``yc + x yaw - h roll``; the seat point is at ``x = +l_4, y = -l_3``."""
    zc, yc, th, ph, ps = q[:5]
    zu, yu, zp = q[5:9], q[9:13], q[13]
    lf, lr = car.cg_to_front_axle, car.cg_to_rear_axle
    (l1f, l1r), (l2f, l2r) = car.axle("cg_to_left_track"), car.axle("cg_to_right_track")
    x = [lf, lf, -lr, -lr]
    y = [l1f, -l2f, l1r, -l2r]
    h = car.lateral_attachment_height
    c = car.corner
    out, dz = [], []
    for i in range(4):
        dz.append(zc - x[i] * th + y[i] * ph - zu[i])
        out.append((dz[i], c("susp_stiffness_z")[i], c("susp_damping_z")[i]))
        out.append((yc + x[i] * ps - h * ph - yu[i], c("susp_stiffness_y")[i], c("susp_damping_y")[i]))
        out.append((zu[i], c("tire_stiffness_z")[i], 0.0))
        out.append((yu[i], c("tire_stiffness_y")[i], 0.0))
    seat_z = zc - car.seat_longitudinal_offset * th + (-car.seat_lateral_offset) * ph
    out.append((zp - seat_z, car.seat_stiffness, car.seat_damping))
    out.append(((dz[0] - dz[1]) / (l1f + l2f), car.anti_roll_stiffness_front, 0.0))
    out.append(((dz[2] - dz[3]) / (l1r + l2r), car.anti_roll_stiffness_rear, 0.0))
    return out


def _quadratic_form(energy, n: int) -> np.ndarray:
    """The symmetric matrix of a quadratic form ``energy(q) = 1/2 q^T A q``, by polarization on unit vectors."""
    e = np.eye(n)
    A = np.empty((n, n))
    for i in range(n):
        A[i, i] = 2.0 * energy(e[i])
        for j in range(i):
            A[i, j] = A[j, i] = energy(e[i] + e[j]) - energy(e[i]) - energy(e[j])
    return A


def independent_matrices(car: FullCar):
    """``(M, C, K)`` from the kinetic energy, the Rayleigh dissipation function and the potential energy."""
    n = 14
    mu = car.corner("unsprung_mass")
    masses = [car.sprung_mass, car.sprung_mass, car.pitch_inertia, car.roll_inertia, car.yaw_inertia,
              *mu, *mu, car.seat_mass]
    T = lambda v: 0.5 * sum(m * vi * vi for m, vi in zip(masses, v))  # noqa: E731
    V = lambda q: 0.5 * sum(k * d * d for d, k, _ in _deflections(car, q))  # noqa: E731
    D = lambda v: 0.5 * sum(c * d * d for d, _, c in _deflections(car, v))  # noqa: E731
    return _quadratic_form(T, n), _quadratic_form(D, n), _quadratic_form(V, n)


def _state_matrix(M, C, K):
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])


def _matched_relative_error(a: np.ndarray, b: np.ndarray) -> float:
    """Largest ``|a_k - b_match| / |a_k|`` with each ``a_k`` paired with a distinct nearest ``b``."""
    b = list(b)
    worst = 0.0
    for lam in sorted(a, key=abs):
        j = int(np.argmin([abs(lam - x) for x in b]))
        worst = max(worst, abs(lam - b.pop(j)) / abs(lam))
    return worst


def test_model_equals_the_independent_assembly():
    car = own_car()
    so = fullcar.second_order(car)
    M, C, K = independent_matrices(car)
    # matrices: the same sums in another order, so to rounding of the largest entry
    for name, ours, ref in (("M", so.M, M), ("C", so.C, C), ("K", so.K, K)):
        np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-12 * np.abs(ref).max(), err_msg=name)
    lam_lib = np.linalg.eigvals(fullcar.state_space(car).A)
    lam_ref = np.linalg.eigvals(_state_matrix(M, C, K))
    assert _matched_relative_error(lam_ref, lam_lib) < 1e-9


def test_a_car_given_per_corner_with_equal_values_is_the_scalar_car():
    car = preset("wu2014")
    forms = {"unsprung_mass": [40, 40, 40, 40], "susp_stiffness_z": {"front": 19000, "rear": 19000},
             "susp_damping_z": (1300.0,) * 4, "tire_stiffness_z": {"front": 175500.0, "rear": 175500.0},
             "cg_to_left_track": {"front": 0.76, "rear": 0.76}}
    same = car.replace(**forms)
    assert same == car and same.to_dict() == car.to_dict() and hash(same) == hash(car)
    a, b = fullcar.state_space(car), fullcar.state_space(same)
    for m in "ABCD":
        assert np.array_equal(getattr(a, m), getattr(b, m)), m
    assert vehicle.to_toml(same) == vehicle.to_toml(car)


def _roll_stiffness_wheels_held(car: FullCar) -> float:
    """Moment per roll angle [N m/rad] with the eight wheel DOFs held and the body and seat free:
    the inverse of the roll entry of the compliance of the free block."""
    K = fullcar.second_order(car).K
    free = [fullcar.DOF.index(d) for d in ("zc", "yc", "pitch", "roll", "yaw", "zp")]
    compliance = np.linalg.inv(K[np.ix_(free, free)])
    return 1.0 / compliance[3, 3]


@pytest.mark.parametrize("front,rear", [(25e3, 0.0), (0.0, 12e3), (25e3, 12e3)])
def test_anti_roll_bars_add_exactly_their_stiffness_in_roll(front, rear):
    """With the wheels held, roll makes ``d_left - d_right = t phi``: the bars add ``K_f + K_r`` (closed form;
    the other body DOFs free, the Sherman-Morrison identity keeps the increase exact)."""
    bare = own_car(anti_roll_stiffness_front=0.0, anti_roll_stiffness_rear=0.0)
    barred = own_car(anti_roll_stiffness_front=front, anti_roll_stiffness_rear=rear)
    assert _roll_stiffness_wheels_held(barred) - _roll_stiffness_wheels_held(bare) == pytest.approx(front + rear, rel=1e-9)
    assert len(fullcar.elements(bare)) == 17 and len(fullcar.elements(barred)) == 17 + (front > 0) + (rear > 0)


def test_an_anti_roll_bar_ignores_equal_deflections():
    """Heave, pitch and an axle's wheels lifted alike deflect left and right equally: no bar force."""
    bare = own_car(anti_roll_stiffness_front=0.0, anti_roll_stiffness_rear=0.0)
    barred = own_car()
    K0, K1 = fullcar.second_order(bare).K, fullcar.second_order(barred).K
    I = {d: k for k, d in enumerate(fullcar.DOF)}
    heave = np.zeros(14); heave[I["zc"]] = 0.01  # noqa: E702
    wheels_front = np.zeros(14); wheels_front[[I["zu_1"], I["zu_2"]]] = 0.02  # noqa: E702
    # pitch: the body points of one axle move alike only when that axle is level; with both tracks' points at
    # the same x, pitch alone moves left and right equally
    pitch = np.zeros(14); pitch[I["pitch"]] = 0.003  # noqa: E702
    for q in (heave, wheels_front, pitch):
        np.testing.assert_allclose(K1 @ q, K0 @ q, rtol=0, atol=1e-12 * np.abs(K0 @ q).max())
    bars = [e for e in fullcar.elements(barred) if e.name.startswith("arb_")]
    assert [e.name for e in bars] == ["arb_front", "arb_rear"]
    roll = np.zeros(14); roll[I["roll"]] = 0.01  # noqa: E702
    assert [e.J @ roll for e in bars] == pytest.approx([0.01, 0.01], rel=1e-12)  # theta = (d_l - d_r) / t = phi


# -- the engineers' description ----------------------------------------------------------------------

def _docs_example() -> str:
    return re.search(r"```toml\n(.*?)```", DOCS.read_text(), re.S).group(1)


def test_the_documented_sedan_loads_and_round_trips(tmp_path):
    p = tmp_path / "sedan.toml"
    p.write_text(_docs_example())
    car = vehicle.load_toml(p)
    assert car.wheelbase == 2.85  # given; l_f + l_r in binary would be 2.8499999999999996
    assert (car.cg_to_front_axle, car.cg_to_rear_axle) == (1.2255, 1.6245)  # 0.57 of the weight on the front axle
    assert car.cg_to_rear_axle / car.wheelbase == pytest.approx(0.57, rel=1e-15)
    assert (car.track_front, car.track_rear) == pytest.approx((1.58, 1.56), rel=1e-15)
    assert car.corner("unsprung_mass") == (45.0, 45.0, 42.0, 42.0)
    assert sum(car.corner("unsprung_mass")) + car.sprung_mass == 1464.0
    q = tmp_path / "again.toml"
    q.write_text(vehicle.to_toml(car))
    assert vehicle.load_toml(q) == car
    assert "unsprung_mass = { front = 45.0, rear = 42.0 }" in q.read_text()


def test_field_reference_lists_every_field_and_is_the_documented_one():
    from dataclasses import fields

    from chassiskit.conventions import VEHICLE_INPUTS

    text = vehicle.field_reference()
    for name in [f.name for f in fields(FullCar)] + list(VEHICLE_INPUTS):
        assert f"| `{name}` |" in text, name
    assert text in DOCS.read_text()  # docs/vehicle.md holds the generated table as it is now


# -- downstream on this car --------------------------------------------------------------------------

def test_modes_are_the_independent_eigenvalues():
    car = own_car()
    M, C, K = independent_matrices(car)
    lam = np.linalg.eigvals(_state_matrix(M, C, K))
    lam = lam[lam.imag > 1e-9]
    f_ref = np.sort(np.abs(lam) / (2 * np.pi))
    f_lib = np.array([m.frequency_hz for m in fullcar.modes(car)])
    assert f_lib.size == 14 == f_ref.size  # every mode underdamped on this car
    np.testing.assert_allclose(f_lib, f_ref, rtol=1e-9)


def test_stationary_std_matches_a_400_s_simulation():
    car = own_car()
    spec = road.RoadSpec(duration_s=400.0, dt_s=0.002, seed=11)
    ss = fullcar.state_space(car)
    exact = stationary.stationary_std(ss, spec, car.wheelbase)
    m = simulate(ss, road.generate(spec, car.wheelbase)).metrics(drop_s=5.0).std
    for ch in ("seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc",
               "susp_travel_1", "susp_travel_4", "tire_defl_2", "tire_defl_3"):
        assert m[ch] == pytest.approx(exact[ch], rel=0.03), ch


@pytest.mark.parametrize("controller", ["skyhook", "groundhook", "lqr", "hinf", "hierarchical"])
def test_every_controller_is_stable_on_this_car(controller):
    car = own_car()
    spec = road.RoadSpec(road_class="D", lateral_class="A", duration_s=2.0, dt_s=0.001, seed=1)
    res, body = run_case(Case(car, controller, road=spec))
    assert body["closed_loop_spectral_radius"] < 1.0
    assert np.isfinite(res.y).all()


def test_hierarchical_local_designs_use_each_corners_values():
    from chassiskit.ride.quartercar import mass_shares, split

    car = own_car()
    vert, lat = split(car)
    assert [q.unsprung_mass for q in vert] == [45.0, 45.0, 42.0, 42.0]
    assert [q.susp_damping for q in vert] == [2600.0, 2650.0, 2300.0, 2250.0]
    assert [q.tire_stiffness for q in lat] == [160e3, 160e3, 150e3, 150e3]
    m = mass_shares(car)
    assert m.sum() == pytest.approx(car.sprung_mass, rel=1e-14)
    # each axle balanced in roll on its own track, the axles' loads in the ratio l_r : l_f
    assert m[0] * 0.80 == pytest.approx(m[1] * 0.78, rel=1e-14) and m[2] * 0.77 == pytest.approx(m[3] * 0.79, rel=1e-14)
    assert (m[0] + m[1]) / (m[2] + m[3]) == pytest.approx(1.6245 / 1.2255, rel=1e-14)


def test_printed_upper_level_refuses_tracks_that_differ_by_axle():
    from chassiskit.errors import InputError
    from chassiskit.ride.control.printed_upper_level import parameter_vector

    with pytest.raises(InputError, match="one track for both axles"):
        parameter_vector(own_car(), 0.05)
    assert parameter_vector(own_car(cg_to_left_track=0.79, cg_to_right_track=0.79), 0.05).shape == (17,)


@pytest.mark.skipif(__import__("chassiskit.ride.codegen.compiler", fromlist=["x"]).find_compiler() is None,
                    reason="no C compiler (cc or $CC) on the host: the C export cannot be compiled here")
@pytest.mark.parametrize("controller", ["lqr", "hierarchical"])
def test_export_c_compiles_and_equals_the_python_law(controller):
    """The C export of a law designed on this car, driven with the measurements its Python law saw:
    the same commands to 1e-12 of the largest force (the bound of tests/ride/test_export_c.py)."""
    from chassiskit.ride.codegen import c as export_c, compiler, replay
    from chassiskit.study.case import build_law

    car, dt, limit = own_car(), 0.001, 1000.0
    model = fullcar.state_space(car)
    w = road.generate(road.RoadSpec(road_class="D", lateral_class="A", duration_s=1.0, dt_s=dt, seed=3), car.wheelbase)
    law = build_law(controller, model, car, dt, {"control_period_s": dt, "latency_s": 0.0})
    res = simulate(model, w, law, force_limit=limit)
    meas = replay.recorded_measurements(model, w, law, res.u)
    p, _ = replay.python_commands(law, meas, limit)
    code = export_c.c_code(law, precision="double", force_limit=limit)
    assert compiler.compile_warnings(code) == ""
    c, _ = compiler.run_c(code, meas)
    assert replay.relative_difference(c, p) <= 1e-12


def test_a_sweep_over_the_front_springs(tmp_path):
    """``vehicle_overrides.susp_stiffness_z.front`` varies the front axle and keeps the rear as the file has it."""
    from chassiskit.study.sweep import parse_spec, run_cases

    (tmp_path / "car.toml").write_text(vehicle.to_toml(own_car()))
    spec = parse_spec({"vehicle_file": "car.toml", "duration_s": 1, "dt_s": 0.005,
                       "grid": {"vehicle_overrides": {"susp_stiffness_z": {"front": [26e3, 34e3]}}}}, root=tmp_path)
    cases = spec.cases()
    assert [c.to_case().car.corner("susp_stiffness_z") for c in cases] == [(26e3, 26e3, 28e3, 28e3), (34e3, 34e3, 28e3, 28e3)]
    rows = run_cases(cases)
    assert [r["status"] for r in rows] == ["ok", "ok"], [r.get("error") for r in rows]
    assert [r["vehicle_overrides.susp_stiffness_z.front"] for r in rows] == [26e3, 34e3]
    assert rows[0]["aw_seat_z"] != pytest.approx(rows[1]["aw_seat_z"], rel=1e-3)
    # the same cases, written as one quoted key
    same = parse_spec({"vehicle_file": "car.toml", "duration_s": 1, "dt_s": 0.005,
                       "grid": {"vehicle_overrides.susp_stiffness_z.front": [26e3, 34e3]}}, root=tmp_path).cases()
    assert [c.case_id for c in same] == [c.case_id for c in cases]


def test_design_cache_keys_follow_the_car(tmp_path):
    """A per-corner car has its own design key; the scalar car given per corner with equal values keeps the scalar one."""
    from chassiskit.study.design_cache import DesignCache

    cache = DesignCache(tmp_path)
    car = preset("wu2014")
    k0 = cache.centralized_key(car)
    assert cache.centralized_key(car.replace(unsprung_mass=[40.0] * 4)) == k0
    assert cache.centralized_key(car.replace(unsprung_mass={"front": 40.0, "rear": 42.0})) != k0
    assert cache.centralized_key(car.replace(anti_roll_stiffness_rear=1e3)) != k0
