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
