"""Numerical nonsense: a step that cannot represent the model is refused, a doubtful one warned about."""

import json
import re

import numpy as np
import pytest

from chassiskit.cli import main
from chassiskit.errors import SimulationError
from chassiskit.ride import fullcar
from chassiskit.ride.step_check import check_step, fastest_mode_hz
from chassiskit.vehicle import PRESETS_DIR, preset

WU = (PRESETS_DIR / "wu2014.toml").read_text()


def test_fastest_mode_of_wu2014():
    # the wheel hop: sqrt((k_t + k_z) / m_u) / 2 pi = sqrt(194500 / 40) / 2 pi = 11.1 Hz, moved a little by the body
    assert fastest_mode_hz(fullcar.state_space(preset("wu2014")).A) == pytest.approx(11.5, abs=0.1)


def test_check_step_thresholds():
    A = fullcar.state_space(preset("wu2014")).A
    assert check_step(A, 0.001, road_hz=47.2) == []
    assert "steps per period" in check_step(A, 0.02)[0]  # 11.5 Hz * 0.02 s = 0.23: 4.3 steps per period
    assert "aliased" in check_step(A, 0.005, road_hz=150.0)[0]
    with pytest.raises(SimulationError, match="Nyquist"):
        check_step(A, 0.05)  # Nyquist 10 Hz < 11.5 Hz
    with pytest.raises(SimulationError, match="not finite"):
        check_step(np.full((2, 2), np.inf), 0.001)


def _car(tmp_path, **fields):
    text = WU
    for k, v in fields.items():
        text = re.sub(rf"^{k} = [^ ]+", f"{k} = {v}", text, flags=re.M)
    p = tmp_path / "car.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("fields", [
    {"seat_mass": 1e-6, "sprung_mass": 1e-6, "unsprung_mass": 1e-6, "pitch_inertia": 1e-6, "roll_inertia": 1e-6,
     "yaw_inertia": 1e-6},
    {"tire_stiffness_z": 5e9, "tire_stiffness_y": 5e9},  # wheel hop at sqrt(5e9 / 40) / 2 pi = 1.8 kHz
    {"seat_mass": 1e-300, "sprung_mass": 1e-300, "unsprung_mass": 1e-300},
], ids=["masses-1e-6", "stiffness-5e9", "masses-1e-300"])
def test_simulation_the_step_cannot_represent_is_refused(capsys, tmp_path, fields):
    car = _car(tmp_path, **fields)
    out = tmp_path / "m.json"
    code = main(["ride", "simulate", "--vehicle-file", str(car), "--road-class", "D", "--duration-s", "1",
                 "--json-out", str(out)])
    err = capsys.readouterr().err
    assert code == 1, err
    assert len(err.splitlines()) == 1 and err.startswith("chassiskit: failed:"), err
    assert "Nyquist" in err or "physical range" in err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["car.toml"]


@pytest.mark.parametrize("field, value, unit", [("sprung_mass", "1e300", "kg"), ("tire_stiffness_z", "1e12", "N/m"),
                                               ("cg_to_front_axle", "1500", "m")])
def test_parameter_beyond_any_vehicle_is_refused_at_load(capsys, tmp_path, field, value, unit):
    """A value past chassiskit.vehicle.PLAUSIBLE_MAX (a unit or typing mistake) is an input error naming
    the file and the field, before any work; without the bound a 1e300 kg body would simulate with exit 0."""
    car = _car(tmp_path, **{field: value})
    code = main(["ride", "simulate", "--vehicle-file", str(car), "--road-class", "D", "--duration-s", "1", "--json"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1, err
    assert f"car.toml: field '{field}'" in err and f"{unit} is beyond any physical range" in err


def test_doubtful_step_is_warned_about_in_the_json(capsys):
    assert main(["ride", "simulate", "--road-class", "D", "--duration-s", "2", "--dt-s", "0.02", "--json"]) == 0
    body = json.loads(capsys.readouterr().out)
    assert any("steps per period" in w for w in body["warnings"])
    assert main(["ride", "simulate", "--road-class", "D", "--duration-s", "2", "--json"]) == 0
    assert "warnings" not in json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("fields", [
    {"seat_mass": 1e-300, "sprung_mass": 1e-300, "unsprung_mass": 1e-300},
    {"sprung_mass": 1e300},
], ids=["masses-1e-300", "sprung-1e300"])
def test_model_whose_modes_overflow_is_refused(capsys, tmp_path, fields):
    car = _car(tmp_path, **fields)
    code = main(["ride", "model", "--vehicle-file", str(car), "--json", "--mat", str(tmp_path / "m.mat")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1 and "car.toml" in err and "physical range" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["car.toml"]
