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
