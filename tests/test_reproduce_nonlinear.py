"""Paper A's schemes on the car with stops, lift-off, a damper curve and a 10 Hz actuator, beside the linear car."""

from dataclasses import replace

import pytest

from chassiskit.reproduce.wu2014 import nonlinear_car
from chassiskit.ride import road
from chassiskit.study.case import Case, run_case
from chassiskit.vehicle import preset


def test_rows_are_the_two_cars_runs_side_by_side():
    spec = road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60.0, duration_s=1.0, dt_s=0.001, seed=1)
    case = Case(preset("wu2014"), road=spec)
    rows = nonlinear_car.rows(nonlinear_car.run(case, schemes=("passive",)), schemes=("passive",))
    assert [r["channel"] for r in rows] == ["seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc",
                                            "body_roll_acc", "body_yaw_acc"]
    _, lin = run_case(replace(case, controller="passive"))
    _, nl = run_case(replace(case, car=nonlinear_car.nonlinear_car(case.car), controller="passive"))
    for r in rows:
        assert r["linear_std"] == lin["std"][r["channel"]] and r["nonlinear_std"] == nl["std"][r["channel"]]
        assert r["change_pct"] == pytest.approx(100.0 * (r["nonlinear_std"] / r["linear_std"] - 1.0), rel=1e-12)
    assert rows[0]["lift_off_frac"] == nl["limits"]["lift_off_frac"] > 0.0  # paper A's road lifts the Table 1 car's wheels
    assert "lift_off_frac" not in lin["limits"]


def test_the_ablation_rows_are_runs_on_the_car_with_only_the_kept_elements():
    """Each ablation row is the change of an independent run on the Table 1 car with only the elements it
    keeps, from the linear car's run on the same road."""
    from chassiskit.reproduce.wu2014.table2 import compare

    spec = road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60.0, duration_s=1.0, dt_s=0.001, seed=1)
    case = Case(preset("wu2014"), road=spec)
    linear = compare(case, schemes=("hinf",))
    abl = {"lag": ("actuator_bandwidth_hz",)}
    (row,) = nonlinear_car.ablation(case, linear, schemes=("hinf",), ablations=abl)
    assert (row["ablation"], row["scheme"], row["kept"]) == ("lag", "hinf", ["actuator_bandwidth_hz"])
    car = case.car.replace(actuator_bandwidth_hz=nonlinear_car.ELEMENTS["actuator_bandwidth_hz"])
    _, lin = run_case(replace(case, controller="hinf"))
    _, lag = run_case(replace(case, car=car, controller="hinf"))
    for ch in nonlinear_car.ABLATION_CHANNELS:
        assert row[f"{ch}_change_pct"] == pytest.approx(100.0 * (lag["std"][ch] / lin["std"][ch] - 1.0), rel=1e-9)
    assert row["body_z_acc_change_pct"] != 0.0  # the lag changes the run


def test_the_ablation_finding_names_an_element_only_when_the_numbers_separate_it():
    from chassiskit.reproduce.wu2014.page import ablation_finding

    label = {"hierarchical": "hierarchical 4WIV"}
    top = {"scheme": "hierarchical", "channel": "body_y_acc", "change_pct": 900.0}

    def rows(alone, without):
        return [{"ablation": "lag alone", "scheme": "hierarchical", "kept": ["actuator_bandwidth_hz"],
                 "body_y_acc_change_pct": alone},
                {"ablation": "all but the lag", "scheme": "hierarchical", "kept": ["tire_lift_off"],
                 "body_y_acc_change_pct": without}]

    assert "actuator_bandwidth_hz alone accounts" in ablation_finding(top, rows(880.0, 14.0), label)
    assert "accounts" not in ablation_finding(top, rows(880.0, 400.0), label)  # the rest matters too
    assert "accounts" not in ablation_finding(top, rows(500.0, 14.0), label)   # the element alone falls short
    assert "lag alone +880 %" in ablation_finding(top, rows(880.0, 14.0), label)
    assert ablation_finding(top, [], label) == ""
