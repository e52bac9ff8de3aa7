"""`chassiskit road` commands: generate ISO 8608 wheel inputs."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .common import atomic_path, check_outputs
from .common_options import resolve_vehicle

NAME = "road"
app = typer.Typer(help="ISO 8608 road profiles and wheel-input files.", no_args_is_help=True)


@app.command("generate")
def generate(
    out: Path = typer.Option(..., "--out", help="Wheel-input CSV to write (t_s, zr_1..zr_4, yr_1..yr_4) [s, m]."),
    vehicle: Optional[str] = typer.Option("wu2014", "--vehicle", help="Vehicle preset (sets the wheelbase delay)."),
    vehicle_file: Optional[Path] = typer.Option(None, "--vehicle-file", help="Vehicle TOML file instead of a preset."),
    road_class: str = typer.Option("D", "--class", help="ISO 8608 class A-H of the vertical profile."),
    lateral_class: str = typer.Option("A", "--lateral-class", help="ISO 8608 class A-H of the lateral input."),
    gd0: Optional[float] = typer.Option(None, "--gd0", help="Explicit vertical Gd(n0) [m^3] instead of a class."),
    speed_kmh: float = typer.Option(60.0, "--speed-kmh", help="Vehicle speed [km/h]."),
    duration_s: float = typer.Option(20.0, "--duration-s", help="Duration [s]."),
    dt_s: float = typer.Option(0.001, "--dt-s", help="Time step [s]."),
    seed: int = typer.Option(1, "--seed", min=0, help="Random seed (same seed, same road, bit for bit)."),
    coherence: float = typer.Option(0.0, "--track-coherence", help="Left/right track coherence 0..1 (0: independent)."),
) -> None:
    """Generate wheel inputs on two ISO 8608 tracks, rear wheels delayed by the wheelbase."""
    from ..ride import road as _road

    check_outputs({"--out": out}, {"--vehicle-file": vehicle_file})
    car = resolve_vehicle(vehicle, vehicle_file)
    spec = _road.RoadSpec(road_class=road_class, lateral_class=lateral_class, speed_kmh=speed_kmh,
                          duration_s=duration_s, dt_s=dt_s, seed=seed, gd0=gd0, track_coherence=coherence)
    w = _road.generate(spec, car.wheelbase)
    with atomic_path(out) as tmp:
        w.to_csv(tmp)
    typer.echo(f"wrote {out} ({w.t.size} rows, dt {w.dt:g} s)", err=True)
