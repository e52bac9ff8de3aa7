"""The ECU export: a law on the production sensors (12 in) and vertical actuators (4 out), its filter and its
anti-windup inside, compiled and run on the measurements it saw in a simulation; and what it does with a
measurement that is NaN or out of range.

The comparison is :mod:`tests.ride.test_export_c`'s (relative to the run's largest force), at a force limit
that clips in part of the run, so the anti-windup acts in C as in the kernel. The tolerance asked of the
export is 1e-9 (double); measured 3.3e-15 (lqg) and 1.0e-15 (hinf) (float: 4.2e-6 and 1.6e-6).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from chassiskit.cli import main
from chassiskit.ride import fullcar, road as _road, sensors
from chassiskit.ride.codegen import c as export_c, compiler, replay
from chassiskit.ride.simulation import simulate
from chassiskit.study.case import build_law
from chassiskit.vehicle import preset

needs_cc = pytest.mark.skipif(compiler.find_compiler() is None,
                              reason="no C compiler (cc or $CC) on the host: the C export cannot be compiled here")

DT = 0.001
VERTICAL = ("fz_1", "fz_2", "fz_3", "fz_4")
#: controller -> (actuator bandwidth [Hz] of the car, force limit [N]: clips in part of the run)
CASES = {"lqg": (None, 300.0), "hinf": (10.0, 300.0)}

_RUNS: dict = {}


def run_of(controller):
    """(law, model, recorded measurements, Python forces (n, 8), flags, simulation) of one controller, once."""
    if controller not in _RUNS:
        bandwidth, limit = CASES[controller]
        car = replace(preset("wu2014"), actuator_bandwidth_hz=bandwidth)
        model = fullcar.state_space(car)
        spec = _road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60.0, duration_s=1.5, dt_s=DT, seed=3)
        w = _road.generate(spec, car.wheelbase)
        law = build_law(controller, model, car, DT, {"control_period_s": DT, "latency_s": 0.0, "actuators": "vertical",
                                                     "sensors": "ecu"})
        res = simulate(model, w, law, force_limit=limit)
        meas = replay.recorded_measurements(model, w, law, res.u)
        p, ps = replay.python_commands(law, meas, limit)
        _RUNS[controller] = law, model, meas, p, ps, res
    return _RUNS[controller]


@pytest.mark.parametrize("controller", list(CASES))
def test_the_law_reads_the_ecu_sensors_and_drives_four_actuators(controller):
    law, _, meas, p, ps, res = run_of(controller)
    assert law.measurements == sensors.signals("ecu", lateral=False)
    code = export_c.c_code(law, force_limit=CASES[controller][1])
    assert code.commands == VERTICAL and len(code.measurements) == 12
    assert f"#define CK_{controller.upper()}_N_CMD 4" in code.header and "fault_index" in code.header
    assert "anti-windup" in code.source and law.anti_windup is not None
    assert np.all(p[:, 4:] == 0.0)  # the lateral commands the C law does not write are 0 in the Python law
    # the recorded measurements are what the law saw: where they are output channels, the simulation's own
    cols = [j for j, m in enumerate(law.measurements) if m in res.output_labels]
    got = meas[:, cols]
    ref = res.y[:, [res.output_labels.index(law.measurements[j]) for j in cols]]
    assert cols and np.max(np.abs(got - ref) / np.max(np.abs(ref), axis=0)) <= 1e-9
    if CASES[controller][0] is None:  # ideal actuators: the commands are the forces applied
        assert replay.relative_difference(p, res.u) <= 1e-9


@needs_cc
@pytest.mark.parametrize("controller", list(CASES))
def test_c_law_equals_the_python_law_with_filter_and_anti_windup(controller):
    law, _, meas, p, ps, _ = run_of(controller)
    code = export_c.c_code(law, force_limit=CASES[controller][1])
    assert compiler.compile_warnings(code) == ""
    c, cs, fault, index = compiler.run_c_faults(code, meas)
    assert c.shape == (meas.shape[0], 8) and np.all(c[:, 4:] == 0.0)  # the four forces written, in the car's order
    assert replay.relative_difference(c, p) <= 1e-9  # measured 3.3e-15 (lqg), 1.0e-15 (hinf)
    assert np.array_equal(cs, ps) and 0.0 < np.mean(ps) < 1.0  # the limit clips in part of the run
    assert not fault.any() and np.all(index == -1)
    # the anti-windup acts: the C law without it differs
    c_off, _ = compiler.run_c(export_c.c_code(replace(law, anti_windup=None), force_limit=CASES[controller][1]), meas)
    assert np.max(np.abs(c_off - c)) > 1.0  # [N]


@needs_cc
def test_a_faulty_measurement_holds_the_forces_and_flags_it():
    """NaN, +inf and values outside the documented ranges (sensors.MEASUREMENT_RANGE) inserted between good rows:
    on those steps the forces are the last good step's, fault = 1 with the first faulty index, saturated = 0;
    every good step gives the forces the law gives on the good rows alone (the fault does not latch, and the
    law's state, filter and anti-windup included, does not move on a faulty step)."""
    law, _, meas, p, ps, _ = run_of("lqg")
    names = list(law.measurements)
    j_body, j_wheel, j_travel = names.index("body_z_acc_2"), names.index("wheel_z_acc_3"), names.index("susp_travel_4")
    assert sensors.measurement_range("body_z_acc_2") == 50.0
    assert sensors.measurement_range("wheel_z_acc_3") == 500.0
    assert sensors.measurement_range("susp_travel_4") == 0.2
    bad = {  # inserted before good row k: (measurement index, value)
        0: (j_travel, np.nan),  # before the first good step: the held forces are 0
        100: (j_body, np.nan),
        200: (j_travel, 0.21),
        201: (j_travel, -0.21),
        300: (j_wheel, 501.0),
        400: (j_body, -50.5),
        500: (j_wheel, np.inf),
    }
    rows, good = [], []
    for k in range(meas.shape[0]):
        if k in bad:
            j, v = bad[k]
            r = meas[k].copy()
            r[j] = v
            if k == 201:  # two faulty readings at once: the first index is reported
                r[j_body] = np.nan
            rows.append(r)
            good.append(-1)
        rows.append(meas[k])
        good.append(k)
    seq, good = np.array(rows), np.array(good)
    code = export_c.c_code(law, force_limit=CASES["lqg"][1])
    c, cs, fault, index = compiler.run_c_faults(code, seq)
    ok = good >= 0
    assert np.array_equal(fault, ~ok)
    assert replay.relative_difference(c[ok], p[good[ok]]) <= 1e-9  # the good steps: the law on the good rows
    np.testing.assert_array_equal(cs[ok], ps[good[ok]])
    for i in np.flatnonzero(~ok):
        held = c[i - 1] if i > 0 else np.zeros(8)
        np.testing.assert_array_equal(c[i], held)
        assert not cs[i]
    expected_index = {0: j_travel, 100: j_body, 200: j_travel, 201: min(j_body, j_travel), 300: j_wheel, 400: j_body,
                      500: j_wheel}
    got = {int(good[i + 1]): int(index[i]) for i in np.flatnonzero(~ok)}
    assert got == expected_index
    assert np.all(index[ok] == -1)
    # just inside the ranges is a good reading
    edge = meas[:3].copy()
    edge[:, j_body], edge[:, j_wheel], edge[:, j_travel] = 50.0, -500.0, 0.2
    assert not compiler.run_c_faults(code, edge)[2].any()


def test_readme_documents_the_ranges_and_the_fault():
    law = run_of("lqg")[0]
    text = export_c.c_code(law).readme
    assert "body_z_acc_1  [m/s^2]  valid: |m| <= 50 m/s^2" in text
    assert "wheel_z_acc_1  [m/s^2]  valid: |m| <= 500 m/s^2" in text and "susp_travel_1  [m]  valid: |m| <= 0.2 m" in text
    assert "does not latch" in text and "force[3]  fz_4" in text and "force[4]" not in text


def test_cli_export_c_ecu(capsys, tmp_path):
    out = tmp_path / "c"
    assert main(["ride", "export-c", "--controller", "lqg", "--sensors", "ecu", "--actuators", "vertical",
                 "--out", str(out)]) == 0
    header = (out / "ck_lqg.h").read_text()
    assert "#define CK_LQG_N_MEAS 12" in header and "#define CK_LQG_N_CMD 4" in header
    assert "12 measurements, 4 commands" in capsys.readouterr().out
