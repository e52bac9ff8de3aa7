"""Designs tuned to the car: the Wk filter as a state space, the exact stationary a_w, the tuning rules,
the actuator lag in the LQR/LQG designs and the closed-loop check, the full-state bound, and the
acceptance of the tuned laws on the three shipped cars (one road each)."""

import math

import numpy as np
import pytest

from chassiskit.errors import InputError
from chassiskit.ride import fullcar, iso2631
from chassiskit.ride.control import bound, lqg, lqr, tuning
from chassiskit.ride.control.laws import spectral_radius
from chassiskit.ride.road import RoadSpec
from chassiskit.study.case import Case, run_case
from chassiskit.study.tuned_cars import passes, ratios
from chassiskit.vehicle import preset

SEDAN = preset("sedan")


@pytest.mark.parametrize("name", list(iso2631.WEIGHTINGS))
def test_the_weighting_state_space_is_the_standards_filter(name):
    # reference: the zpk of ISO 2631-1 Table A.1 (iso2631.weighting_response), evaluated independently
    f = np.logspace(-2, 2.5, 200)
    A, B, C, D = iso2631.weighting_state_space(name)
    h = np.array([(C @ np.linalg.solve(2j * np.pi * x * np.eye(A.shape[0]) - A, B) + D)[0, 0] for x in f])
    np.testing.assert_allclose(h, iso2631.weighting_response(name, f), rtol=1e-10)


def test_the_design_wk_leaves_out_only_the_100_hz_band_limit():
    f = np.logspace(-1, math.log10(20.0), 100)
    A, B, C, D = iso2631.weighting_state_space("Wk", band_limit_high=False)
    h = np.array([(C @ np.linalg.solve(2j * np.pi * x * np.eye(A.shape[0]) - A, B) + D)[0, 0] for x in f])
    # |H_l| = 1 / sqrt(1 + (f / 100 Hz)^4) (a Butterworth pair): at most 8e-4 off below 20 Hz
    np.testing.assert_allclose(np.abs(h), np.abs(iso2631.weighting_response("Wk", f)) * np.sqrt(1 + (f / 100.0) ** 4),
                               rtol=1e-10)
    assert A.shape == (6, 6) and np.all(np.linalg.eigvals(A).real < 0)


def test_the_stationary_aw_is_the_simulated_one():
    # the passive car's exact stationary a_w (Wk) against a 120 s simulation's (FFT weighting of the record);
    # the rms of 120 s of a band-limited random signal scatters by about 1.5 %
    spec = RoadSpec(road_class="C", speed_kmh=80.0, duration_s=120.0, seed=3)
    ref = tuning.passive_reference(SEDAN, spec)
    _, body = run_case(Case(tuning.linear_car(SEDAN), "passive", road=spec))
    assert body["iso2631"]["body_z_aw"] == pytest.approx(ref.body_aw, rel=0.04)
    assert body["iso2631"]["seat_z_aw"] == pytest.approx(ref.seat_aw, rel=0.04)
    assert max(body["std"][f"susp_travel_{i}"] for i in range(1, 5)) == pytest.approx(max(ref.travel), rel=0.04)


def test_tuning_rules():
    wu = preset("wu2014")
    assert tuning.resolve(wu, "auto", {}) == "paper"
    assert tuning.resolve(wu.replace(actuator_bandwidth_hz=10.0), "auto", {}) == "paper"  # its nonlinear parts aside
    assert tuning.resolve(SEDAN, "auto", {}) == "car"
    assert tuning.resolve(SEDAN, "auto", {"acc_weight": 10.0}) == "paper"
    assert tuning.resolve(wu, "car", {}) == "car"
    with pytest.raises(InputError) as e:
        tuning.resolve(SEDAN, "car", {"acc_weight": 10.0})
    assert e.value.where == "controller_options.acc_weight"
    # hinf: paper A's car keeps its options (and so its design keys) as they were
    assert tuning.tuned_options("hinf", wu, {"actuators": "vertical"}) == {"actuators": "vertical"}
    w = tuning.tuned_options("hinf", SEDAN, {"travel_limit": 0.05})
    assert w["travel_limit"] == 0.05 and set(w) == {"acc_weight", "travel_limit", "tire_limit", "force_scale"}
    ref = tuning.passive_reference(SEDAN)
    assert w["acc_weight"] == pytest.approx(tuning.HINF_ACC / ref.body_aw, rel=1e-12)
    with pytest.raises(InputError, match="<= 1"):
        Case(SEDAN, "lqr", controller_options={"comfort_weight": 1.5})


def test_the_lqr_law_with_the_lag_has_the_designs_closed_loop():
    # the law keeps the forces behind the lag itself; on the car with the lag its loop has the design's
    # eigenvalues and the lag's own (the error between the force and the law's model of it, e^(-2 pi f_a T))
    model = fullcar.state_space(SEDAN)
    law = Case(SEDAN, "lqr", actuators="vertical").law(model, 0.001)[0]
    _, d = lqr.tuned_sampled(SEDAN, 0.001, 0.0, actuators="vertical", tuning="car", comfort_weight=0.5)
    rho = spectral_radius(law, model)
    lag = math.exp(-2 * math.pi * 10.0 * 0.001)
    assert rho == pytest.approx(max(d.closed_loop_radius, lag), abs=1e-9)
    assert law.Ac.shape[0] == 4 + 2 * 6 + 2 * 4  # four forces, two Wk filters of six states, two We of four


def test_the_closed_loop_check_holds_the_lag():
    # a law commanding nothing on a car whose actuators lag at 0.01 Hz: the slowest pole of the loop is the
    # lag's own, e^(-2 pi 0.01 Hz 1 ms) = 0.9999372, slower than the passive car's slowest (0.99936)
    from chassiskit.ride.control.laws import static_law

    slow = SEDAN.replace(actuator_bandwidth_hz=0.01)
    law = static_law("zero", ["susp_vel_1"], {(0, "susp_vel_1"): 0.0}, 0.001)
    passive = spectral_radius(law, fullcar.state_space(tuning.linear_car(SEDAN)))
    assert passive < 0.9994
    assert spectral_radius(law, fullcar.state_space(slow)) == pytest.approx(math.exp(-2 * math.pi * 0.01 * 0.001),
                                                                            abs=1e-12)


def test_the_lqg_law_with_the_lag_is_separated():
    model = fullcar.state_space(SEDAN)
    law = Case(SEDAN, "lqg", actuators="vertical").law(model, 0.001)[0]
    d = lqg.design(SEDAN, 0.001, "vertical")
    assert d["Phi"].shape[0] == 28 + 8 + 4 + 20 and not np.any(d["Du"])  # the forces are states: no feedthrough
    lag = math.exp(-2 * math.pi * 10.0 * 0.001)
    rho = spectral_radius(law, model)
    assert rho < 1.0
    assert rho == pytest.approx(max(d["regulator_radius"], d["estimator_radius"], lag), abs=1e-6)


def test_the_bound_is_the_simulated_full_state_lqr():
    # a point of the front from the exact stationary solution against the full-state LQR law of the same
    # cost simulated (sampled at 1 ms, 60 s, one seed): ratios within 0.04
    road = RoadSpec(road_class="C", speed_kmh=80.0, duration_s=60.0, seed=2)
    lr = tuning.LOG_RHO_0 + tuning.LOG_RHO_SPAN * 0.5
    f = bound.front(SEDAN, "vertical", road, log_rhos=[lr])
    (pt,) = f.rows
    assert pt["tire_weight"] == tuning.TIRE_WEIGHT
    _, passive = run_case(Case(SEDAN, "passive", road=road))
    _, body = run_case(Case(SEDAN, "lqr", road=road, actuators="vertical"))
    r = ratios(body, passive)
    for k in ("body_aw_ratio", "seat_aw_ratio", "travel_ratio", "tire_ratio"):
        assert r[k] == pytest.approx(pt[k], abs=0.04), k
    assert "comfort_weight,log10_rho" in f.to_csv()


def test_the_front_trades_comfort_for_travel():
    f = bound.front(SEDAN, "vertical", log_rhos=[2.3, 2.7, 3.1, 3.5])
    body = [r["body_aw_ratio"] for r in f.rows]
    travel = [r["travel_ratio"] for r in f.rows]
    assert all(np.diff(body) < 0) and all(np.diff(travel) > 0)
    assert all(r["tire_ratio"] <= bound.TIRE_RATIO for r in f.rows)
    mid = f.at_travel(0.5 * (travel[1] + travel[2]))
    assert body[2] < mid["body_aw_ratio"] < body[1]


@pytest.mark.parametrize("car", ["sedan", "suv", "sports"])
def test_the_tuned_laws_meet_their_acceptance(car):
    # the acceptance of docs/control.md's table on one of its roads: ecu sensors with noise, four vertical
    # 10 Hz actuators, default tuning; the bound at each run's own travel
    c = preset(car)
    road = RoadSpec(road_class="C", speed_kmh=100.0, duration_s=20.0, seed=1)
    front = bound.front(c, "vertical", road, log_rhos=np.arange(2.2, 3.25, 0.1))
    _, passive = run_case(Case(c, "passive", road=road))
    for law in ("hinf", "lqg"):
        _, body = run_case(Case(c, law, road=road, actuators="vertical", sensors="ecu", sensor_noise=True))
        row = {"comfort_weight": 0.5, **ratios(body, passive)}
        b = front.at_travel(row["travel_ratio"])
        row.update(bound_body_aw_ratio=b["body_aw_ratio"], bound_seat_aw_ratio=b["seat_aw_ratio"])
        assert passes(row), (law, row)


def test_cli_bound_and_comfort_weight(capsys, tmp_path, monkeypatch):
    from chassiskit.cli import main

    monkeypatch.setenv("CHASSISKIT_DESIGN_CACHE", "off")
    out = tmp_path / "front.csv"
    code = main(["ride", "design", "--vehicle", "sedan", "--bound", "--actuators", "vertical", "--speed-kmh", "100",
                 "--out", str(out)])
    assert code == 0
    lines = out.read_text().splitlines()
    assert lines[0] == ",".join(bound.COLUMNS) and len(lines) > 20
    capsys.readouterr()
    assert main(["ride", "design", "--vehicle", "sedan", "--bound", "--out", str(tmp_path / "front.txt")]) == 2
    assert "--out" in capsys.readouterr().err and not (tmp_path / "front.txt").exists()
    assert main(["ride", "simulate", "--vehicle", "sedan", "--controller", "skyhook", "--comfort-weight", "0.3",
                 "--road-class", "C", "--duration-s", "0.2"]) == 2
    err = capsys.readouterr().err
    assert "--comfort-weight" in err and "lqr or hinf or lqg" in err
    code = main(["ride", "simulate", "--vehicle", "sedan", "--controller", "lqr", "--actuators", "vertical",
                 "--comfort-weight", "1", "--road-class", "C", "--duration-s", "0.5", "--json"])
    assert code == 0


def test_sweep_keys_sensor_noise_and_comfort_weight(tmp_path):
    from chassiskit.study.sweep import load_spec

    def spec(text):
        (tmp_path / "spec.toml").write_text(text)
        return load_spec(tmp_path / "spec.toml")

    base = 'vehicle = "sedan"\ncontroller = "lqg"\nduration_s = 1\nactuators = "vertical"\nsensors = "ecu"\n'
    plain = spec(base).cases()[0]
    noisy = spec(base + "[grid]\nsensor_noise = [false, true]\n").cases()
    assert [c.to_case().sensor_noise for c in noisy] == [False, True]
    assert noisy[0].case_id == plain.case_id != noisy[1].case_id  # a later key enters the id off its default only
    cw = spec(base + "comfort_weight = 0.8\n").cases()[0]
    same = spec(base + "[controller_options]\ncomfort_weight = 0.8\n").cases()[0]
    assert cw.to_case().controller_options == {"comfort_weight": 0.8} and cw.case_id == same.case_id
    with pytest.raises(InputError) as e:
        spec(base + "comfort_weight = 1.5\n")
    assert "comfort_weight" in e.value.where


def test_paper_a_cost_with_the_lag_designs_on_a_users_car():
    # an explicit cost option selects paper A's cost; with the car's lag its forces are states (SLICOT's SB02OD
    # stops on this one at 1 ms; SciPy's solver, the residual checked, solves it)
    model = fullcar.state_space(SEDAN)
    law = Case(SEDAN, "lqr", actuators="vertical", controller_options={"acc_weight": 10.0}).law(model, 0.001)[0]
    assert law.info["tuning"] == "paper" and law.Ac.shape[0] == 4
    assert spectral_radius(law, model) < 1.0
