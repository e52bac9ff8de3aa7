"""Option parsing shared by the CLI commands: vehicle and road selection. No physics."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..vehicle import FullCar, load_toml, preset

def model_default(name: str) -> str:
    """The end of the help text of the flag for case field ``name``: its default, read from
    :mod:`chassiskit.defaults` (which imports nothing: ``--help`` loads no numerical library)."""
    from .. import defaults

    v = defaults.BY_FIELD[name]
    return f" (default: {v:g})." if isinstance(v, float) else f" (default: {v})."


def resolve_vehicle(vehicle: str | None, vehicle_file: Path | None) -> FullCar:
    if vehicle_file is not None:
        if vehicle not in (None, "wu2014"):
            raise InputError("give --vehicle or --vehicle-file, not both", where="--vehicle-file")
        return load_toml(vehicle_file)
    return preset(vehicle or "wu2014")
