"""The hierarchical scheme on the production (ecu) sensors: each local H-infinity law on its own corner's
accelerometers and travel sensor, the actuator's lag inside its design.

References: the lag-free quarter car's response times the first-order lag and the wash-out (closed form);
SLICOT AB13DD (control.linfnorm) for the designs' norms; the closed loop of the full car with the lag,
assembled here from the road-state model (not the engine's check), for stability; the passive car on the
same road for the ride figures (measured values in the docstrings, docs/control.md).
"""

from dataclasses import replace

import control
import numpy as np
import pytest

from chassiskit.errors import InputError
from chassiskit.ride import road, sensors
from chassiskit.ride.control import hierarchical
from chassiskit.ride.control import quarter_car_designs as qcd
from chassiskit.ride.control.design_models import road_state_model
from chassiskit.ride.control.generalized_plants import generalized_plant, quarter_car_road_velocity_model
from chassiskit.ride.control.registry import hinf_designs
from chassiskit.ride.control.sampled import zoh_plant
from chassiskit.ride.quartercar import split
from chassiskit.study.case import Case, run_case
from chassiskit.vehicle import from_mapping, preset

WU = replace(preset("wu2014"), actuator_bandwidth_hz=10.0)
VERTICAL = ("hinf",) * 4 + ("passive",) * 4
#: docs/vehicle.md's sedan with a 10 Hz actuator.
SEDAN = from_mapping(dict(
    sprung_mass=1290.0, roll_inertia=520.0, pitch_inertia=2100.0, yaw_inertia=2300.0,
    unsprung_mass={"front": 45.0, "rear": 42.0}, susp_stiffness_z={"front": 30e3, "rear": 28e3},
    susp_damping_z={"front": 2600.0, "rear": 2300.0}, susp_stiffness_y=1e5, susp_damping_y=1000.0,
    tire_stiffness_z=220e3, seat_mass=90.0, seat_stiffness=25e3, seat_damping=900.0, wheelbase=2.85,
    front_axle_load_frac=0.57, track_front=1.58, track_rear=1.56, seat_lateral_offset=-0.37,
    seat_longitudinal_offset=-0.15, anti_roll_stiffness_front=25e3, anti_roll_stiffness_rear=12e3,
    actuator_bandwidth_hz=10.0))


def lagged_spectral_radius(law, car) -> float:
    """Spectral radius of the sampled closed loop of ``car`` with its actuator lag (the forces as states,
    design_models.road_state_model) under the discrete ``law``, commands held over the period."""
    law = law.composed()
    A, _, Bu, C, _ = road_state_model(car, list(law.measurements), list(range(8)), car.actuator_bandwidth_hz)
    n = A.shape[0]
    Gd = zoh_plant(control.ss(A, np.hstack([np.zeros((n, 1)), Bu]), C, np.zeros((C.shape[0], 9))), law.period_s, 8)
    Ad, Bd, Cd = np.asarray(Gd.A), np.asarray(Gd.B)[:, 1:], np.asarray(Gd.C)
    loop = np.block([[Ad + Bd @ law.Dc @ Cd, Bd @ law.Cc], [law.Bc @ Cd, law.Ac]])
    return float(np.abs(np.linalg.eigvals(loop)).max())


def test_ecu_quarter_car_model_is_the_car_behind_the_lag():
    """Command to travel = the lag-free quarter car's force to travel times 1 / (1 + s / w_a), at f_a
    exactly 1 / (1 + j); the travel is read through s / (s + w_h), at f_h exactly j / (1 + j); the
    accelerometers have no feedthrough from the command."""
    ms, mu, k, c, kt = 300.0, 45.0, 30e3, 2600.0, 220e3
    P = qcd.ecu_quarter_car_model(ms, mu, k, c, kt, 10.0)
    Q = quarter_car_road_velocity_model(ms, mu, k, c, kt)
    out = list(P.output_labels)
    for f, want in ((10.0, 1.0 / (1.0 + 1j)), (qcd.ECU_TRAVEL_WASHOUT_HZ, None)):
        s = 2j * np.pi * f
        lag_free = Q(s)[list(Q.output_labels).index("susp_travel"), 1]
        ratio = P(s)[out.index("susp_travel"), 1] / lag_free
        np.testing.assert_allclose(ratio, 1.0 / (1.0 + s / (2 * np.pi * 10.0)), rtol=1e-9)
        if want is not None:
            np.testing.assert_allclose(ratio, want, rtol=1e-9)
    s = 2j * np.pi * qcd.ECU_TRAVEL_WASHOUT_HZ
    read = P(s)[out.index("sensor_susp_travel"), 1] / P(s)[out.index("susp_travel"), 1]
    np.testing.assert_allclose(read, 1j / (1.0 + 1j), rtol=1e-9)
    assert np.all(np.asarray(P.D) == 0.0)


@pytest.mark.parametrize("car", [SEDAN, WU], ids=["sedan", "wu2014"])
def test_local_ecu_design_is_verified_independently(car):
    """Front corner (sedan; wu2014 with a 10 Hz actuator): the verified gamma is the closed loop's norm by SLICOT AB13DD within 1 %; the
    controller with the wash-out in front (what the law runs) reads the raw sensors and gives the same
    road-to-performance response, to 1e-9, as the design on the washed-out travel; its static gain on the
    travel is zero (the raw design's was +28.7 kN/m on the sedan); it is stable on the quarter car for every
    body mass."""
    qc = split(car)[0][0]
    ((label, G, d), *_) = hinf_designs("hierarchical", car, {"actuators": "vertical", "sensors": "ecu"})
    assert label == "quarter_car_vertical"
    K = d.controller
    assert K.ninputs == 3 and K.noutputs == 1
    cl = G.lft(K, 1, 3)
    assert np.max(np.linalg.eigvals(cl.A).real) < 0
    assert d.gamma_verified == pytest.approx(control.linfnorm(cl, tol=1e-10)[0], rel=1e-2)
    # the same loop with the raw travel and the wash-out moved into the controller: the road column
    dq = hierarchical.design_quarter_car(qc)
    r = qcd.ROBUST["z"]
    raw = generalized_plant(qcd.ecu_quarter_car_model(dq.sprung_mass, dq.unsprung_mass, dq.susp_stiffness,
                                                      dq.susp_damping, dq.tire_stiffness, 10.0, travel_washout_hz=None),
                            disturbance_inputs=["road_vel"], control_inputs=["force"],
                            performance_outputs=["body_acc", "susp_travel", "tire_defl"],
                            performance_weights=[qcd._weight(r["comfort"]), qcd._weight(r["travel"]),
                                                 qcd._weight(r["tyre"])],
                            control_weights=[r["force"]],
                            measurement_outputs=["sensor_body_acc", "sensor_wheel_acc", "sensor_susp_travel"],
                            sensor_noise=[0.05, 0.05, 0.2e-3], disturbance_weights=[1.0])
    Kraw = qcd.with_travel_washout(K, "z")
    cl_raw = raw.lft(Kraw, 1, 3)
    for f in (0.05, 1.0, 10.0, 40.0):
        s = 2j * np.pi * f
        np.testing.assert_allclose(cl_raw(s)[:, 0], cl(s)[:, 0], rtol=1e-9, atol=1e-12)
    assert abs(np.asarray(control.dcgain(Kraw))[0, 2]) < 1e-6 * abs(np.asarray(control.dcgain(K))[0, 2])
    assert qcd.robust_margin(K, dq, ecu_bandwidth_hz=10.0) < 0


def test_each_local_law_reads_its_own_corner():
    """12 signals, the ecu set's; each corner's actuator is driven by its own three (through the warp gain
    1 of the ecu sensors the allocation mixes the corners' requests, so this is checked with the upper
    level off); the closed loop with the lag is stable."""
    law = hierarchical.law(SEDAN, 1e-3, sensors="ecu", strategy=VERTICAL, upper_level="off")
    meas = list(law.measurements)
    assert set(meas) == set(sensors.signals("ecu", lateral=False))
    c = law.composed()
    for i in range(1, 5):
        reads = {m for j, m in enumerate(c.measurements)
                 if np.any(c.Dc[i - 1, j]) or np.any(c.Cc[i - 1] @ np.linalg.matrix_power(c.Ac, 3) @ c.Bc[:, j])}
        assert reads == {f"body_z_acc_{i}", f"wheel_z_acc_{i}", f"susp_travel_{i}"}
    assert lagged_spectral_radius(law, SEDAN) < 1.0
    default = hierarchical.law(SEDAN, 1e-3, sensors="ecu", strategy=VERTICAL)
    assert default.info["warp_gain"] == 1.0 and default.travel_guard is None


@pytest.mark.parametrize("noise", [False, True])
def test_hierarchical_on_ecu_sensors_on_the_sedan(noise):
    """docs/vehicle.md's sedan, 10 Hz actuator, class C at 90 km/h, 20 s, seed 1, four vertical actuators:
    measured body a_w 0.937x, seat 0.790x, worst travel 1.064x, tyre 0.951x passive (noise on or off: the
    same to 3 digits), no saturation; stable with the lag."""
    spec = road.RoadSpec(road_class="C", speed_kmh=90.0, duration_s=20.0, seed=1)
    _, passive = run_case(Case(SEDAN, "passive", road=spec))
    res, body = run_case(Case(SEDAN, "hierarchical", road=spec, actuators="vertical", sensors="ecu",
                              sensor_noise=noise))
    law = res.info["law"]
    assert law.measurements == sensors.signals("ecu", lateral=False) or set(law.measurements) == set(
        sensors.signals("ecu", lateral=False))
    ratio = lambda key: body["iso2631"][key] / passive["iso2631"][key]  # noqa: E731
    worst = lambda b, ch: max(b["rms"][f"{ch}_{i}"] for i in range(1, 5))  # noqa: E731
    assert ratio("body_z_aw") == pytest.approx(0.937, abs=0.005)
    assert ratio("seat_z_aw") == pytest.approx(0.790, abs=0.005)
    assert worst(body, "susp_travel") / worst(passive, "susp_travel") == pytest.approx(1.064, abs=0.005)
    assert worst(body, "tire_defl") / worst(passive, "tire_defl") == pytest.approx(0.951, abs=0.005)
    assert body["limits"]["force_saturated_frac"] == 0.0
    assert lagged_spectral_radius(law, SEDAN) < 1.0
    assert np.all(res.inputs[4:] == 0.0)


def test_ecu_refusals():
    """No actuator bandwidth; lateral local laws (actuators all); a local law that reads velocities; an upper
    level that reads the body's velocities or the road; a paper-literal local design: each refused naming
    the option."""
    for car, opts, where in ((preset("wu2014"), {"strategy": VERTICAL}, "sensors"),
                             (WU, {}, "actuators"),
                             (WU, {"strategy": ("skyhook",) * 4 + ("passive",) * 4}, "strategy"),
                             (WU, {"strategy": VERTICAL, "upper_level": "reference"}, "upper_level"),
                             (WU, {"strategy": VERTICAL, "upper_level": "printed_equations"}, "upper_level"),
                             (WU, {"strategy": VERTICAL, "local_design": "static_mass_share"}, "local_design")):
        with pytest.raises(InputError) as e:
            hierarchical.law(car, 1e-3, sensors="ecu", **opts)
        assert e.value.where == where
    with pytest.raises(InputError) as e:
        Case(WU, "hierarchical", sensors="velocities").law(None, 1e-3)
    assert e.value.where == "sensors"
    with pytest.raises(InputError) as e:
        Case(WU, "hierarchical", sensors="ecu").law(None, 1e-3)
    assert e.value.where == "actuators"
