import pytest

from chassiskit import vehicle
from chassiskit.errors import InputError


def test_wu2014_is_paper_a_table_1(car):
    # Reference: paper A (Wu 2014) Table 1, as transcribed in shared/notes/seed-digest.md.
    expect = dict(seat_mass=100, seat_damping=250, seat_stiffness=1800, sprung_mass=730, pitch_inertia=1230,
                  roll_inertia=1230, yaw_inertia=615, unsprung_mass=40, susp_damping_z=1300, susp_damping_y=200,
                  susp_stiffness_z=19000, susp_stiffness_y=30000, tire_stiffness_z=175500, tire_stiffness_y=175500,
                  cg_to_front_axle=1.5, cg_to_rear_axle=2.2, cg_to_left_track=0.76, cg_to_right_track=0.76,
                  seat_lateral_offset=0.55, seat_longitudinal_offset=0.35, lateral_attachment_height=0.0)
    assert car.to_dict() == pytest.approx(expect, rel=0, abs=0)
    assert car.wheelbase == pytest.approx(3.7, abs=1e-12)


def test_aliases_and_closest_name(car):
    assert car.replace(kz=21000).susp_stiffness_z == 21000.0
    assert car.replace(m_c=800).sprung_mass == 800.0
    with pytest.raises(InputError, match="did you mean 'susp_stiffness_z'"):
        car.replace(kzz=1)


@pytest.mark.parametrize("field,value,msg", [
    ("sprung_mass", -1.0, "must be > 0"),
    ("roll_inertia", 0.0, "must be > 0"),
    ("susp_damping_z", float("nan"), "must be finite"),
    ("anti_roll_stiffness_front", -0.1, "must be >= 0"),
    ("tire_stiffness_z", "stiff", "must be a number"),
])
def test_validation_names_the_field(car, field, value, msg):
    with pytest.raises(InputError, match=msg) as e:
        car.replace(**{field: value})
    assert field in str(e.value)


def test_toml_round_trip_and_errors(car, tmp_path):
    p = tmp_path / "car.toml"
    p.write_text(vehicle.to_toml(car))
    assert vehicle.load_toml(p) == car
    p.write_text(vehicle.to_toml(car) + "wheel_base = 3\n")
    with pytest.raises(InputError, match=r"car.toml.*unknown vehicle parameter 'wheel_base'"):
        vehicle.load_toml(p)
    p.write_text("sprung_mass = [1\n")
    with pytest.raises(InputError, match="not valid TOML"):
        vehicle.load_toml(p)
    p.write_text("sprung_mass = 700\n")
    with pytest.raises(InputError, match="missing vehicle parameter"):
        vehicle.load_toml(p)


def test_unknown_preset_suggests():
    with pytest.raises(InputError, match="did you mean 'wu2014'"):
        vehicle.preset("wu2015")
