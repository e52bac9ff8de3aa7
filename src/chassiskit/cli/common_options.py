"""Option parsing shared by the CLI commands: vehicle and road selection. No physics."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..vehicle import FullCar, load_toml, preset

#: The end of a flag's help text whose default is the case model's (:class:`chassiskit.study.case.Case`).
MODEL_DEFAULT = " (default: the case model's)."


def resolve_vehicle(vehicle: str | None, vehicle_file: Path | None) -> FullCar:
    if vehicle_file is not None:
        if vehicle not in (None, "wu2014"):
            raise InputError("give --vehicle or --vehicle-file, not both", where="--vehicle-file")
        return load_toml(vehicle_file)
    return preset(vehicle or "wu2014")
