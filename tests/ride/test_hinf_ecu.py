"""The centralized H-infinity law on the ECU sensors with the actuator's lag inside the generalized plant."""

from dataclasses import replace

import control
import numpy as np
import pytest

from chassiskit.errors import InputError
from chassiskit.ride import fullcar, road, sensors
from chassiskit.ride.control import centralized
from chassiskit.ride.control.norms import hinf_norm
from chassiskit.ride.control.registry import hinf_designs
from chassiskit.study.case import Case, run_case
from chassiskit.vehicle import preset

CAR = replace(preset("wu2014"), actuator_bandwidth_hz=10.0)


def test_the_lag_is_in_the_plant():
    """Command to travel of the ECU plant = force to travel of the car times 1 / (1 + s / (2 pi f_a)):
    at f_a exactly 1 / (1 + j) (a first-order lag at its corner)."""
    P = centralized.ecu_physical_plant(CAR, "vertical")
    model = fullcar.state_space(replace(CAR, actuator_bandwidth_hz=None))
    s = 2j * np.pi * 10.0
    out, cmd = list(P.output_labels).index("susp_travel_1"), list(P.input_labels).index("fz_1")
    with_lag = P(s)[out, cmd]
    k = model.outputs.index("susp_travel_1")
    without = (model.C[k] @ np.linalg.solve(s * np.eye(model.A.shape[0]) - model.A, model.B[:, 0]))
    np.testing.assert_allclose(with_lag / without, 1.0 / (1.0 + 1j), rtol=1e-9)
    assert list(P.output_labels)[-12:] == [f"sensor_{m}" for m in sensors.signals("ecu", lateral=False)]


def test_design_is_verified_independently():
    """The verified gamma is the closed loop's norm measured by another method (control.lft and SLICOT
    AB13DD through control.linfnorm), within 1 %, and by the Hamiltonian bisection of norms.hinf_norm."""
    ((label, G, d),) = hinf_designs("hinf", CAR, {"actuators": "vertical", "sensors": "ecu"})
    K = d.controller
    assert K.ninputs == 12 and K.noutputs == 4
    cl = G.lft(K, 4, 12)
    assert np.max(np.linalg.eigvals(cl.A).real) < 0
    measured = control.linfnorm(cl, tol=1e-10)[0]
    assert d.gamma_verified == pytest.approx(measured, rel=1e-2)
    assert d.gamma_verified == pytest.approx(hinf_norm(cl)[0], rel=1e-2)


def test_hinf_on_ecu_sensors_on_a_road():
    """wu2014 with a 10 Hz actuator, class C at 90 km/h, 10 s, noisy ECU sensors: body and seat a_w below
    passive (measured 0.915x and 0.804x), travel and tyre within 1.1x, no saturation."""
    spec = road.RoadSpec(road_class="C", speed_kmh=90.0, duration_s=10.0, seed=1)
    _, passive = run_case(Case(CAR, "passive", road=spec))
    res, body = run_case(Case(CAR, "hinf", road=spec, actuators="vertical", sensors="ecu", sensor_noise=True))
    assert res.info["law"].measurements == sensors.signals("ecu", lateral=False)
    assert body["iso2631"]["body_z_aw"] < 0.95 * passive["iso2631"]["body_z_aw"]
    assert body["iso2631"]["seat_z_aw"] < 0.85 * passive["iso2631"]["seat_z_aw"]
    for ch in ("susp_travel", "tire_defl"):
        worst = lambda b: max(b["rms"][f"{ch}_{i}"] for i in range(1, 5))  # noqa: E731
        assert worst(body) <= 1.1 * worst(passive)
    assert body["limits"]["force_saturated_frac"] <= 0.01
    assert np.all(res.inputs[4:] == 0.0)


def test_ecu_sensors_need_the_actuator_bandwidth():
    with pytest.raises(InputError) as e:
        Case(preset("wu2014"), "hinf", sensors="ecu").law(fullcar.state_space(preset("wu2014")), 1e-3)
    assert e.value.where == "sensors" and "actuator_bandwidth_hz" in str(e.value)


def test_cli_design_on_ecu_sensors(capsys, tmp_path, monkeypatch):
    import json

    from chassiskit.cli import main
    from chassiskit.vehicle import to_toml

    monkeypatch.setenv("CHASSISKIT_DESIGN_CACHE", str(tmp_path / "cache"))
    (tmp_path / "car.toml").write_text(to_toml(CAR))
    args = ["ride", "design", "--vehicle-file", str(tmp_path / "car.toml"), "--controller", "hinf",
            "--actuators", "vertical", "--sensors", "ecu", "--json"]
    for _ in range(2):  # synthesized, then loaded from the cache and verified again
        assert main(args) == 0
        (entry,) = json.loads(capsys.readouterr().out)["controllers"]
        assert entry["plant"]["n_y"] == 12 and entry["plant"]["n_u"] == 4


def test_hierarchical_designs_on_ecu_sensors_need_vertical_actuators():
    """The hierarchical scheme on the ecu sensors drives the vertical actuators only
    (tests/ride/test_hierarchical_ecu.py); a sensor set it does not read is refused."""
    with pytest.raises(InputError) as e:
        hinf_designs("hierarchical", CAR, {"sensors": "ecu"})
    assert e.value.where == "actuators"
    with pytest.raises(InputError) as e:
        hinf_designs("hierarchical", CAR, {"sensors": "velocities"})
    assert e.value.where == "sensors" and "reads ecu" in str(e.value)
