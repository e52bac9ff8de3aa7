"""The error module's closest-name hint: the one helper every "unknown name" message uses."""

from __future__ import annotations

import doctest

import pytest

from chassiskit import errors
from chassiskit.errors import InputError, closest_hint, closest_name


def test_doctest():
    failed, attempted = doctest.testmod(errors, verbose=False)
    assert attempted >= 2 and failed == 0


@pytest.mark.parametrize("name, choices, kwargs, expected", [
    ("wu2015", ["wu2014", "sedan"], {}, "wu2014"),
    ("zzz", ["wu2014"], {}, None),
    ("kzz", {"k_z": "susp_stiffness_z", "kz": "susp_stiffness_z"}, {"cutoff": 0.5}, "susp_stiffness_z"),  # a mapping: its value
    ("wk", {"wk": "Wk", "wd": "Wd"}, {}, "Wk"),
    ("contr", ["controller", "controller_options"], {"prefix": True}, "controller"),  # a prefix wins first
    ("abc", ["abd"], {"cutoff": 0.7}, None),  # ratio 2/3 below the cutoff
])
def test_closest_name(name, choices, kwargs, expected):
    assert closest_name(name, choices, **kwargs) == expected


def test_hint_forms():
    assert closest_hint("steer", ["steer_deg"]) == "; did you mean 'steer_deg'?"
    assert closest_hint("steer", ["steer_deg"], form=" (did you mean {!r}?)") == " (did you mean 'steer_deg'?)"
    assert closest_hint("x", ["steer_deg"], otherwise="; available: steer_deg") == "; available: steer_deg"
    assert closest_hint("x", ["steer_deg"]) == ""


def test_vehicle_and_kingpin_messages_unchanged(tmp_path):
    from chassiskit import vehicle
    from chassiskit.kingpin.io import load_column_map

    with pytest.raises(InputError, match=r"unknown vehicle parameter 'kzz'; did you mean 'susp_stiffness_z'\?"):
        vehicle.from_mapping({**vehicle.preset("wu2014").to_dict(), "kzz": 1.0})
    with pytest.raises(InputError, match=r"unknown vehicle preset 'qqq'; available: "):
        vehicle.preset("qqq")
    m = tmp_path / "map.toml"
    m.write_text('delimeter = ";"\n')
    with pytest.raises(InputError, match=r"unknown key 'delimeter' \(did you mean 'delimiter'\?\)"):
        load_column_map(m)


@pytest.mark.parametrize("data, message", [
    (b"a = [1\n", "car.toml, line 2: not valid TOML: Unclosed array"),  # the end of the document
    (b"a = 1\nb = \n", "car.toml, line 2: not valid TOML: Invalid value (column 5)"),
    (b"a = 1\xe9\n", "car.toml, line 1: not UTF-8 text (byte 0xe9 at offset 5)"),
    (b"a = 1\n\x00", "car.toml, line 2: a NUL byte"),
    (b"a = " + b"1" * 5000, "4300 digits"),
])
def test_read_toml_errors_name_file_and_line(tmp_path, data, message):
    from chassiskit.files import read_toml

    p = tmp_path / "car.toml"
    p.write_bytes(data)
    with pytest.raises(InputError) as e:
        read_toml(p)
    assert message in str(e.value)
    with pytest.raises(InputError, match="no such file"):
        read_toml(tmp_path / "missing.toml")
    with pytest.raises(InputError, match="not a file"):
        read_toml(tmp_path)


def test_read_toml_reads(tmp_path):
    from chassiskit.files import read_toml

    p = tmp_path / "a.toml"
    p.write_text('x = 1.5\n[t]\ny = "z"\n', encoding="utf-8")
    assert read_toml(p) == {"x": 1.5, "t": {"y": "z"}}


def test_read_toml_drops_a_byte_order_mark(tmp_path):
    from chassiskit.files import read_toml

    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbfx = 2\n")
    assert read_toml(p) == {"x": 2}
