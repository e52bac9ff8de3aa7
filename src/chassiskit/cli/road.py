"""`chassiskit road` commands: wheel inputs from ISO 8608 roads or measured profiles."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .common import atomic_path, check_outputs, field_flags
from .common_options import resolve_vehicle
from .common_options import model_default
from .ride import given

NAME = "road"
app = typer.Typer(help="ISO 8608 road profiles and wheel-input files.", no_args_is_help=True)


@app.command("generate")
@field_flags(flags={"road_class": "--class"})
def generate(
    out: Path = typer.Option(..., "--out", help="Wheel-input CSV to write (t_s, zr_1..zr_4, yr_1..yr_4) \\[s, m]."),
    vehicle: Optional[str] = typer.Option("wu2014", "--vehicle", help="Vehicle preset (sets the wheelbase delay)."),
    vehicle_file: Optional[Path] = typer.Option(None, "--vehicle-file", help="Vehicle TOML file instead of a preset."),
    road_class: Optional[str] = typer.Option(None, "--class", help="ISO 8608 class A-H of the vertical profile" + model_default("road_class")),
    lateral_class: Optional[str] = typer.Option(None, "--lateral-class", help="ISO 8608 class A-H of the lateral input" + model_default("lateral_class")),
    gd0: Optional[float] = typer.Option(None, "--gd0", help="Explicit vertical Gd(n0) \\[m^3] instead of a class."),
    speed_kmh: Optional[float] = typer.Option(None, "--speed-kmh", help="Vehicle speed \\[km/h]" + model_default("speed_kmh")),
    duration_s: Optional[float] = typer.Option(None, "--duration-s", help="Duration \\[s]" + model_default("duration_s")),
    dt_s: Optional[float] = typer.Option(None, "--dt-s", help="Time step \\[s]" + model_default("dt_s")),
    seed: Optional[int] = typer.Option(None, "--seed", min=0, help="Random seed (same seed, same road, bit for bit)" + model_default("seed")),
    coherence: Optional[float] = typer.Option(None, "--track-coherence", help="Left/right track coherence 0..1 (0: independent)" + model_default("track_coherence")),
) -> None:
    """Generate wheel inputs on two ISO 8608 tracks, rear wheels delayed by the wheelbase."""
    from ..ride import road as _road

    check_outputs({"--out": out}, {"--vehicle-file": vehicle_file})
    car = resolve_vehicle(vehicle, vehicle_file)
    spec = _road.RoadSpec(**given(road_class=road_class, lateral_class=lateral_class, speed_kmh=speed_kmh,
                                  duration_s=duration_s, dt_s=dt_s, seed=seed, gd0=gd0, track_coherence=coherence))
    w = _road.generate(spec, car.wheelbase)
    with atomic_path(out) as tmp:
        w.to_csv(tmp)
    typer.echo(f"wrote {out} ({w.t.size} rows, dt {w.dt:g} s)", err=True)


@app.command("from-profile")
@field_flags
def from_profile(
    profile: Path = typer.Argument(..., help="Road profile CSV: distance_m and z_m, or z_left_m and z_right_m \\[m]."),
    out: Path = typer.Option(..., "--out", help="Wheel-input CSV to write (t_s, zr_1..zr_4, yr_1..yr_4) \\[s, m]."),
    vehicle: Optional[str] = typer.Option("wu2014", "--vehicle", help="Vehicle preset (sets the wheelbase)."),
    vehicle_file: Optional[Path] = typer.Option(None, "--vehicle-file", help="Vehicle TOML file instead of a preset."),
    speed_kmh: float = typer.Option(..., "--speed-kmh", help="Vehicle speed \\[km/h]."),
    dt_s: Optional[float] = typer.Option(None, "--dt-s", help="Time step \\[s]" + model_default("dt_s")),
) -> None:
    """Wheel inputs of a car driving over a measured profile: rear axle at the first distance at t = 0, front axle a
    wheelbase ahead; the run ends when the front axle reaches the last distance."""
    from ..ride.profile import profile_wheel_input, read_profile

    check_outputs({"--out": out}, {"PROFILE": profile, "--vehicle-file": vehicle_file})
    car = resolve_vehicle(vehicle, vehicle_file)
    w = profile_wheel_input(read_profile(profile), car.wheelbase, speed_kmh, **given(dt_s=dt_s))
    with atomic_path(out) as tmp:
        w.to_csv(tmp)
    typer.echo(f"wrote {out} ({w.t.size} rows, dt {w.dt:g} s, {w.t[-1]:g} s)", err=True)
