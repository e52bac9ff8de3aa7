"""The glossary (chassiskit.conventions.GLOSSARY): every public quantity named once, with a unit,
and the tables drawn from it (vehicle.GLOSSARY, fullcar.OUTPUT_UNITS / DOF_UNITS, the kingpin
RESULT_UNITS / RESULT_LABELS) as they were before they were drawn from it."""

from __future__ import annotations

from collections import Counter
from dataclasses import fields

import pytest

from chassiskit import conventions, vehicle
from chassiskit.conventions import GLOSSARY, SECTIONS
from chassiskit.kingpin import geometry
from chassiskit.ride import fullcar


def _count(name: str) -> int:
    return sum(name in section for section in SECTIONS.values())


def test_no_name_in_two_sections():
    counts = Counter(name for section in SECTIONS.values() for name in section)
    assert [n for n, c in counts.items() if c > 1] == []
    assert len(GLOSSARY) == sum(len(s) for s in SECTIONS.values())


@pytest.mark.parametrize("name", fullcar.OUTPUTS + fullcar.DOF + geometry.RESULT_KEYS
                         + tuple(f.name for f in fields(vehicle.FullCar)))
def test_every_quantity_has_exactly_one_entry_with_a_unit(name):
    assert _count(name) == 1
    e = GLOSSARY[name]
    assert e.unit and e.description, e


def test_sections_are_exactly_the_models_names():
    assert tuple(conventions.RIDE_OUTPUTS) == fullcar.OUTPUTS
    assert tuple(conventions.RIDE_DOFS) == fullcar.DOF
    assert tuple(conventions.KINGPIN_RESULTS) == geometry.RESULT_KEYS
    assert tuple(conventions.VEHICLE_PARAMETERS) == tuple(f.name for f in fields(vehicle.FullCar))


def test_kingpin_units_follow_the_suffix():
    for k in geometry.RESULT_KEYS:
        assert GLOSSARY[k].unit == ("deg" if k.endswith("_deg") else "mm")


def test_derived_tables_as_before():
    """The literal tables the modules held before the glossary (git 61bd698)."""
    assert vehicle.GLOSSARY is conventions.VEHICLE_PARAMETERS
    assert vehicle.GLOSSARY["sprung_mass"] == ("m_c", "kg", "sprung (body) mass")
    assert vehicle.ALIASES["kt"] == vehicle.ALIASES["k_t"] == "tire_stiffness_z"
    assert fullcar.DOF_UNITS == ("m", "m", "rad", "rad", "rad") + ("m",) * 9
    assert fullcar.OUTPUT_UNITS == {
        **{n: "m/s^2" for n in ("seat_z_acc", "body_z_acc", "body_y_acc")},
        **{n: "rad/s^2" for n in ("body_pitch_acc", "body_roll_acc", "body_yaw_acc")},
        **{f"susp_travel_{i}": "m" for i in range(1, 5)},
        **{f"tire_defl_{i}": "m" for i in range(1, 5)},
        **{f"force_{a}_{i}": "N" for a in "zy" for i in range(1, 5)},
    }
    assert geometry.RESULT_LABELS == {
        "caster_deg": "caster tau",
        "kpi_deg": "kingpin inclination sigma",
        "scrub_radius_mm": "scrub radius r_sigma",
        "caster_trail_mm": "caster trail r_tau",
        "normal_trail_mm": "normal (mechanical) trail",
        "kingpin_offset_wc_mm": "kingpin offset at wheel centre r_a",
        "kingpin_offset_wc_horizontal_mm": "kingpin offset at wheel centre, horizontal",
        "caster_offset_wc_mm": "caster offset at wheel centre n_tau",
    }
    assert list(geometry.RESULT_UNITS) == list(geometry.RESULT_KEYS)
    assert conventions.unit("body_pitch_acc") == "rad/s^2"
