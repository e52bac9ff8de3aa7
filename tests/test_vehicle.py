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


def test_per_corner_forms_and_storage(car):
    c = car.replace(unsprung_mass={"front": 45, "rear": 42}, susp_damping_z=[1, 2, 3, 4],
                    cg_to_left_track={"front": 0.8, "rear": 0.75})
    assert c.unsprung_mass == (45.0, 45.0, 42.0, 42.0) and c.corner("unsprung_mass") == c.unsprung_mass
    assert c.axle("unsprung_mass") == (45.0, 42.0) and c.corner("susp_stiffness_z") == (19000.0,) * 4
    assert c.cg_to_left_track == (0.8, 0.75) and c.axle("cg_to_right_track") == (0.76, 0.76)
    assert (c.track_front, c.track_rear) == (0.8 + 0.76, 0.75 + 0.76)
    with pytest.raises(InputError, match="track_front / track_rear"):
        c.track
    d = c.to_dict()
    assert d["unsprung_mass"] == [45.0, 45.0, 42.0, 42.0] and d["susp_damping_z"] == [1.0, 2.0, 3.0, 4.0]
    assert d["cg_to_left_track"] == {"front": 0.8, "rear": 0.75} and d["cg_to_right_track"] == 0.76
    assert vehicle.from_mapping(d) == c
    assert c.replace(**{"unsprung_mass.rear": 40}).unsprung_mass == (45.0, 45.0, 40.0, 40.0)
    assert car.replace(**{"kz.front": 30e3}).susp_stiffness_z == (30e3, 30e3, 19e3, 19e3)  # paper symbol, one axle
    assert c.is_per_corner and not car.is_per_corner
    with pytest.raises(InputError, match="one value for the car"):
        car.replace(**{"sprung_mass.front": 1.0})


@pytest.mark.parametrize("value,msg", [
    ([1.0, 2.0, 3.0], "3 numbers"),
    ({"front": 1.0}, "no 'rear'"),
    ({"front": 1.0, "rear": 2.0, "middle": 3.0}, "unknown key 'middle'"),
    ("stiff", "must be a number, { front"),
    ([1.0, 2.0, -3.0, 4.0], "must be > 0"),
])
def test_malformed_per_corner_value_names_the_field(car, value, msg):
    with pytest.raises(InputError, match=msg) as e:
        car.replace(susp_stiffness_z=value)
    assert "field 'susp_stiffness_z'" in str(e.value)


def test_seat_anywhere_and_bars_serialize_only_when_given(car):
    c = car.replace(seat_lateral_offset=-0.37, seat_longitudinal_offset=-0.2)
    assert (c.seat_lateral_offset, c.seat_longitudinal_offset) == (-0.37, -0.2)
    assert "anti_roll_stiffness_front" not in car.to_dict() and "anti_roll" not in vehicle.to_toml(car)
    b = car.replace(anti_roll_stiffness_front=2e4)
    assert b.to_dict()["anti_roll_stiffness_front"] == 2e4 and "anti_roll_stiffness_rear" not in b.to_dict()


def _without(car, *names):
    return {k: v for k, v in car.to_dict().items() if k not in names}


def test_wheelbase_is_exact(car):
    # 1.2 + 1.65 in binary floating point is 2.8499999999999996; the decimal sum is 2.85
    assert 1.2 + 1.65 != 2.85 and car.replace(cg_to_front_axle=1.2, cg_to_rear_axle=1.65).wheelbase == 2.85
    base = _without(car, "cg_to_front_axle", "cg_to_rear_axle")
    for L, frac in ((2.85, 0.57), (2.7, 0.6), (3.05, 0.515), (2.612, 0.5333)):
        c = vehicle.from_mapping({**base, "wheelbase": L, "front_axle_load_frac": frac})
        assert c.wheelbase == L and c.cg_to_rear_axle / L == pytest.approx(frac, rel=1e-15)
    c = vehicle.from_mapping({**base, "wheelbase": 2.85, "cg_to_front_axle": 1.2})
    assert (c.cg_to_front_axle, c.cg_to_rear_axle, c.wheelbase) == (1.2, 1.65, 2.85)


@pytest.mark.parametrize("extra,msg", [
    ({"front_axle_load_frac": 0.5}, "needs wheelbase"),
    ({"wheelbase": 3.0, "front_axle_load_frac": 1.2}, "must be in \\(0, 1\\)"),
    ({"wheelbase": 3.0, "front_axle_load_frac": 0.5, "cg_to_front_axle": 1.5}, "not both"),
    ({"wheelbase": 3.0}, "front_axle_load_frac"),
    ({"wheelbase": 3.0, "cg_to_rear_axle": 3.5}, "between the axles"),
    ({"wheelbase": 3.0, "front_axle_load_frac": 0.5, "track_front": 1.5}, "give track_rear with track_front"),
    ({"wheelbase": 3.0, "front_axle_load_frac": 0.5, "track_front": 1.5, "track_rear": 1.5, "cg_to_left_track": 0.7},
     "not both"),
    ({"wheelbase": 3.0, "front_axle_load_frac": 0.5, "description": 3}, "must be text"),
])
def test_engineer_keys_refused_when_inconsistent(car, extra, msg):
    with pytest.raises(InputError, match=msg):
        vehicle.from_mapping({**_without(car, "cg_to_front_axle", "cg_to_rear_axle"), **extra})


def test_every_unknown_key_in_one_message_with_a_meaning(car):
    with pytest.raises(InputError) as e:
        vehicle.from_mapping({**car.to_dict(), "spring_front": 1, "damper": 2, "tyre": 3, "arb_rear": 4,
                              "wheel_base": 3, "lateral_spring": 5})
    msg = str(e.value)
    for key, meant in (("spring_front", "susp_stiffness_z"), ("damper", "susp_damping_z"), ("tyre", "tire_stiffness_z"),
                       ("arb_rear", "anti_roll_stiffness_rear"), ("wheel_base", "wheelbase"),
                       ("lateral_spring", "susp_stiffness_y")):
        assert f"'{key}' (did you mean '{meant}'?" in msg, key
    assert "per axle: susp_stiffness_z = { front = ..., rear = ... }" in msg
    c = vehicle.from_mapping({**car.to_dict(), "description": "any text"})
    assert c == car


def test_replace_with_the_engineers_keys(car):
    c = car.replace(wheelbase=3.0)
    assert c.wheelbase == 3.0 and c.cg_to_rear_axle / 3.0 == pytest.approx(2.2 / 3.7, rel=1e-15)
    c = car.replace(wheelbase=3.0, front_axle_load_frac=0.5)
    assert (c.cg_to_front_axle, c.cg_to_rear_axle) == (1.5, 1.5)
    c = car.replace(track_rear=1.6)
    assert (c.track_front, c.track_rear) == (1.52, 1.6) and c.axle("cg_to_left_track") == (0.76, 0.8)


@pytest.mark.parametrize("key,meant", [
    ("seat_stiffness_z", "'seat_stiffness'"),  # a near-typo of a field wins over its words
    ("wheel_base", "'wheelbase'"),
    ("arb", "'anti_roll_stiffness_front' or 'anti_roll_stiffness_rear'"),
    ("track", "'track_front' or 'track_rear'"),
    ("sway_bar_rear", "'anti_roll_stiffness_rear'"),
    ("unsprung_mass_rear", "'unsprung_mass'"),
    ("kzz", "'susp_stiffness_z'"),
])
def test_suggestions(car, key, meant):
    with pytest.raises(InputError, match=f"'{key}'; did you mean {meant}\\?"):
        vehicle.from_mapping({**car.to_dict(), key: 1.0})
