"""Sweep specs: parsing, validation messages, case expansion and stable case ids (no Dask here)."""

import textwrap

import pytest

from chassiskit.errors import InputError
from chassiskit.study.sweep import load_spec, parse_spec
from chassiskit.vehicle import preset, to_toml

ISSUE_EXAMPLE = """
vehicle = "wu2014"
controller = "passive"
road_class = "D"
lateral_class = "A"
duration_s = 20
dt_s = 0.001
[grid]
speed_kmh = [40, 60, 80]
seed = [1, 2, 3]
"""


def write(tmp_path, text, name="spec.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def test_issue_example_is_a_full_product_in_spec_order(tmp_path):
    cases = load_spec(write(tmp_path, ISSUE_EXAMPLE)).cases()
    assert [(c.params["speed_kmh"], c.params["seed"]) for c in cases] == [
        (40.0, 1), (40.0, 2), (40.0, 3), (60.0, 1), (60.0, 2), (60.0, 3), (80.0, 1), (80.0, 2), (80.0, 3)]
    c = cases[0]
    assert c.params["duration_s"] == 20.0 and c.params["dt_s"] == 0.001
    assert c.params["road_class"] == "D" and c.params["vehicle"] == "wu2014" and c.params["vehicle_file"] is None
    assert c.params["force_limit_n"] == 2000.0  # defaults of the ride simulate flags
    assert c.road == {"road_class": "D", "lateral_class": "A", "speed_kmh": 40.0, "duration_s": 20.0, "dt_s": 0.001, "seed": 1}
    assert len({c.case_id for c in cases}) == 9
    assert len({c.group for c in cases}) == 3  # one group per speed: seeds share a batch


def test_case_ids_are_stable_and_depend_only_on_the_resolved_case(tmp_path):
    a = load_spec(write(tmp_path, ISSUE_EXAMPLE)).cases()
    # the same cases written differently: zip mode, floats for ints, a lower-case class, a vehicle file
    # holding the preset's parameters, the base speed given through the grid
    (tmp_path / "car.toml").write_text(to_toml(preset("wu2014")))
    b = load_spec(write(tmp_path, """
        vehicle_file = "car.toml"
        road_class = "d"
        duration_s = 20.0
        dt_s = 0.001
        [grid]
        mode = "zip"
        speed_kmh = [80.0, 40.0]
        seed = [3, 1]
        """, "other.toml")).cases()
    ids = {(c.params["speed_kmh"], c.params["seed"]): c.case_id for c in a}
    assert [c.case_id for c in b] == [ids[(80.0, 3)], ids[(40.0, 1)]]
    assert [c.case_id for c in load_spec(tmp_path / "spec.toml").cases()] == [c.case_id for c in a]  # re-read: same ids
    assert a[0].case_id == "027912a4200142af"  # pinned (this code, wu2014 preset): a change here breaks every --resume


def test_overrides_and_options_in_grid_and_base(tmp_path):
    spec = load_spec(write(tmp_path, """
        duration_s = 2
        [vehicle_overrides]
        c_z = 1500
        [controller_options]
        control_period_s = 0.01
        [grid]
        vehicle_overrides.kz = [18000, 22000]
        "controller_options.extra" = [1, 2]
        """))
    cases = spec.cases()
    assert len(cases) == 4
    c = cases[3]
    assert c.params["vehicle_overrides.kz"] == 22000.0 and c.params["vehicle_overrides.c_z"] == 1500.0
    assert c.vehicle["susp_stiffness_z"] == 22000.0 and c.vehicle["susp_damping_z"] == 1500.0
    assert c.controller_options == {"control_period_s": 0.01, "extra": 2}
    # an override equal to the paper symbol's full name is the same case
    same = load_spec(write(tmp_path, """
        duration_s = 2
        [vehicle_overrides]
        susp_damping_z = 1500.0
        susp_stiffness_z = 22000.0
        [controller_options]
        control_period_s = 0.01
        extra = 2
        """, "same.toml")).cases()
    assert same[0].case_id == c.case_id


def test_duplicate_combinations_run_once(tmp_path):
    cases = load_spec(write(tmp_path, """
        [grid]
        seed = [1, 2, 1]
        """)).cases()
    assert [c.params["seed"] for c in cases] == [1, 2]


def test_seed_range_for_monte_carlo(tmp_path):
    cases = load_spec(write(tmp_path, """
        [grid]
        seed = { start = 10, stop = 16, step = 2 }
        """)).cases()
    assert [c.params["seed"] for c in cases] == [10, 12, 14]


def test_top_level_key_is_the_base_case_the_grid_varies(tmp_path):
    cases = load_spec(write(tmp_path, """
        seed = 4
        speed_kmh = 50
        [grid]
        seed = [1, 2]
        """)).cases()
    assert [(c.params["seed"], c.params["speed_kmh"]) for c in cases] == [(1, 50), (2, 50)]


@pytest.mark.parametrize("text, where, message", [
    ('sped_kmh = 50', "spec.toml", "unknown key 'sped_kmh'; did you mean 'speed_kmh'?"),
    ('[grid]\nsed = [1, 2]', "[grid] sed", "unknown key 'sed'; did you mean 'seed'?"),
    ('[grid]\nvehicle_overrides.kzz = [1.0]', "vehicle_overrides.kzz", "unknown vehicle parameter 'kzz'; did you mean"),
    ('[vehicle_overrides]\nsprung_mas = 1.0', "[vehicle_overrides] sprung_mas", "did you mean 'sprung_mass'?"),
    ('controller = "pasive"', "controller", "unknown controller 'pasive'; did you mean 'passive'?"),
    ('vehicle = "wu2015"', "vehicle", "unknown vehicle preset 'wu2015'; did you mean 'wu2014'?"),
    ('speed_kmh = "fast"', "speed_kmh", "Input should be a valid number, got 'fast'"),
    ('speed_kmh = -3', "speed_kmh", "Input should be greater than 0, got -3"),
    ('road_class = "Z"', "road_class", "must be one of A, B, C, D, E, F, G, H, got 'Z'"),
    ('[grid]\nseed = [1, 2.5]', "[grid] seed[1]", "Input should be a valid integer, got 2.5"),
    ('[grid]\nspeed_kmh = []', "[grid] speed_kmh", "the list is empty"),
    ('[grid]\nspeed_kmh = 60', "[grid] speed_kmh", "must be a list of values, got 60"),
    ('[grid]\nmode = "zip"\nspeed_kmh = [40, 60]\nseed = [1, 2, 3]', "[grid]", "speed_kmh has 2, seed has 3"),
    ('[grid]\nmode = "pairs"\nseed = [1]', "mode", "must be 'product' or 'zip'"),
    ('vehicle = "wu2014"\nvehicle_file = "car.toml"', "vehicle_file", "give vehicle or vehicle_file, not both"),
    ('[grid]\nvehicle_overrides.kz = [1.0]\n"vehicle_overrides.k_z" = [2.0]', "vehicle_overrides", "given twice"),
    ('vehicle_file = "missing.toml"', "missing.toml", "no such file"),
    ('[grid]\nseed = { start = 1 }', "[grid] seed", "a seed range is"),
])
def test_spec_errors_name_the_key(tmp_path, text, where, message):
    p = write(tmp_path, text)
    with pytest.raises(InputError) as e:
        load_spec(p)
    assert where in str(e.value)
    assert message in str(e.value)
    assert str(p) in str(e.value)  # and the file


def test_toml_syntax_error_names_file_and_line(tmp_path):
    p = write(tmp_path, 'vehicle = "wu2014"\nduration_s = = 2\nseed = 1\n')
    with pytest.raises(InputError) as e:
        load_spec(p)
    assert str(e.value).startswith(f"{p}, line 2: not valid TOML: Invalid value (column 14)")
    p = write(tmp_path, 'seed = [1,\n', "end.toml")
    with pytest.raises(InputError) as e:
        load_spec(p)
    assert str(e.value).startswith(f"{p}, line 2: not valid TOML")  # the end of the document: its last line


def test_missing_spec_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_spec(tmp_path / "nope.toml")


def test_parse_spec_from_a_mapping():
    spec = parse_spec({"duration_s": 2, "grid": {"road_class": ["C", "D"], "speed_kmh": [50]}})
    assert spec.n_combinations == 2
    assert [c.params["road_class"] for c in spec.cases()] == ["C", "D"]


def test_ecu_cycle_s_is_a_case_key_and_a_spec_with_ecu_slowdown_is_refused_naming_it(tmp_path):
    for text in ('controller = "lqr"\necu_slowdown = 2.0\n', 'controller = "lqr"\n[grid]\necu_slowdown = [2.0, 3.0]\n'):
        with pytest.raises(InputError, match="'ecu_slowdown' is no longer a spec key: give ecu_cycle_s"):
            load_spec(write(tmp_path, text))
    plain = load_spec(write(tmp_path, 'controller = "lqr"\nduration_s = 1\n')).cases()[0]
    ecu = load_spec(write(tmp_path, 'controller = "lqr"\nduration_s = 1\necu_cycle_s = 0.0035\n')).cases()[0]
    assert ecu.params["ecu_cycle_s"] == 0.0035 and ecu.to_case().ecu_cycle_s == 0.0035
    assert plain.params["ecu_cycle_s"] is None and plain.to_case().ecu_cycle_s is None
    assert ecu.case_id != plain.case_id  # a key added later enters the id only off its default


def test_controller_options_of_a_spec_are_checked_by_the_laws_options(tmp_path):
    from chassiskit.study.sweep.spec import check_cases

    ok = load_spec(write(tmp_path, 'controller = "lqr"\nduration_s = 1\n[grid]\n"controller_options.acc_weight" = [1, 10]\n'))
    check_cases(ok.cases(), "spec.toml")
    assert ok.cases()[1].to_case().controller_options == {"acc_weight": 10}
    for body, where in (('"controller_options.acc_wieght" = [1, 10]', "did you mean 'acc_weight'"),
                        ('"controller_options.acc_weight" = ["a", "b"]', "controller_options.acc_weight")):
        bad = load_spec(write(tmp_path, f'controller = "lqr"\nduration_s = 1\n[grid]\n{body}\n'))
        with pytest.raises(InputError, match=where):
            check_cases(bad.cases(), "spec.toml")
