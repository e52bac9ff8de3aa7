"""`chassiskit kingpin` commands: solve a steering test, synthesise one, reproduce paper B.

Parses options and delegates to :mod:`chassiskit.kingpin`; writes outputs atomically.
"""

from __future__ import annotations

import sys
from typing import List, Optional

import typer

from ..errors import InputError
from .common import atomic_path, print_json, write_json

NAME = "kingpin"
app = typer.Typer(
    help="Steering-axis (kingpin) identification from K&C steering-test data.",
    no_args_is_help=True,
)


def _vec(text: Optional[str], option: str):
    if text is None:
        return None
    parts = [p for p in text.replace(";", ",").split(",") if p.strip()]
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        vals = []
    if len(vals) != 3:
        raise InputError(f"expected three numbers X,Y,Z (mm), got {text!r}", where=f"option {option}")
    return vals


def _rates(items: List[str]):
    out = {}
    for it in items or []:
        key, sep, val = it.partition("=")
        try:
            out[key.strip()] = float(val)
        except ValueError:
            sep = ""
        if not sep:
            raise InputError(f"expected KEY=VALUE, got {it!r}", where="option --axis-rate")
    return out


@app.command()
def solve(
    file: str = typer.Argument(..., help="Steering-test CSV (canonical columns, or any export with --columns)."),
    side: str = typer.Option("left", "--side", help="Wheel: left or right (a right wheel's file is mirrored)."),
    method: str = typer.Option("axis", "--method", help="axis (exact screw-axis fit), paper (paper B), virtual (moving axis)."),
    columns: Optional[str] = typer.Option(None, "--columns", help="Column-map TOML for rig exports."),
    json_: bool = typer.Option(False, "--json", help="Print the result as JSON."),
    json_out: Optional[str] = typer.Option(None, "--json-out", help="Also write the JSON result to this file."),
    plot: Optional[str] = typer.Option(None, "--plot", help="Write the figure (angles, displacements, parameters vs steer)."),
    bootstrap: int = typer.Option(400, "--bootstrap", help="Bootstrap replicates for the 95 % intervals (0: none)."),
    seed: int = typer.Option(0, "--seed", help="Bootstrap seed."),
    window_deg: float = typer.Option(8.0, "--window-deg", help="virtual: full steer window of each fit (deg)."),
):
    """Solve caster, KPI, scrub, trails and wheel-centre offsets from a steering test."""
    from ..kingpin import read_steer_test
    from ..kingpin import solve as solve_

    test = read_steer_test(file, columns)
    result = solve_(test, method=method, side=side, n_boot=bootstrap, seed=seed, window_deg=window_deg)
    if plot:
        data = test.mirrored() if side == "right" else test
        with atomic_path(plot) as tmp:
            result.plot(tmp, data=data)
    d = result.to_dict()
    if json_out:
        write_json(d, json_out)
    if json_:
        print_json(d)
    else:
        sys.stdout.write(result.table() + "\n")


@app.command()
def synth(
    out: Optional[str] = typer.Option(None, "--out", help="CSV to write (default: standard output)."),
    caster_deg: float = typer.Option(5.06, "--caster-deg", help="Caster, top rearward (deg)."),
    kpi_deg: float = typer.Option(12.68, "--kpi-deg", help="Kingpin inclination, top inboard (deg)."),
    scrub_mm: float = typer.Option(16.30, "--scrub-mm", help="Scrub radius C0_y - G_y (mm)."),
    trail_mm: float = typer.Option(13.26, "--trail-mm", help="Caster trail G_x - C0_x (mm)."),
    loaded_radius_mm: float = typer.Option(300.0, "--loaded-radius-mm", help="Straight-ahead loaded radius (mm)."),
    static_camber_deg: float = typer.Option(0.0, "--static-camber-deg", help="Straight-ahead camber (deg)."),
    pitch_mm_per_deg: float = typer.Option(0.0, "--pitch-mm-per-deg", help="Screw pitch of the axis (mm/deg)."),
    lower_ball_joint: Optional[str] = typer.Option(None, "--lower-ball-joint", help="Hardpoint X,Y,Z (mm), vehicle frame of the --side wheel."),
    upper_ball_joint: Optional[str] = typer.Option(None, "--upper-ball-joint", help="Hardpoint X,Y,Z (mm)."),
    wheel_centre: Optional[str] = typer.Option(None, "--wheel-centre", help="Straight-ahead wheel centre X,Y,Z (mm)."),
    axis_rate: List[str] = typer.Option([], "--axis-rate", help="Moving axis: KEY=RATE per deg of steer rotation (caster_deg, kpi_deg, scrub_radius_mm, caster_trail_mm); repeatable."),
    steer_max_deg: float = typer.Option(20.0, "--steer-max-deg", help="Largest left steer (deg)."),
    steer_min_deg: Optional[float] = typer.Option(None, "--steer-min-deg", help="Largest right steer (deg) (default -max)."),
    steps: int = typer.Option(41, "--steps", help="Steer steps across the range."),
    sweep: str = typer.Option("single", "--sweep", help="single, or updown (0 -> left -> right -> 0)."),
    noise_deg: float = typer.Option(0.0, "--noise-deg", help="Noise on the angles, 1 sigma (deg)."),
    noise_mm: float = typer.Option(0.0, "--noise-mm", help="Noise on displacements and radius, 1 sigma (mm)."),
    hysteresis_mm: float = typer.Option(0.0, "--hysteresis-mm", help="Down sweep turns about the axis moved inboard by this (mm)."),
    seed: Optional[int] = typer.Option(None, "--seed", help="Noise seed."),
    side: str = typer.Option("left", "--side", help="left, or right (written in the vehicle frame, y left)."),
    rig: str = typer.Option("fixed-pad", "--rig", help="fixed-pad (loaded radius follows the wheel) or constant-load (pad follows, radius constant)."),
    pad_drift_mm_per_deg: float = typer.Option(0.0, "--pad-drift-mm-per-deg", help="Pad height drift per deg of steer, added to the rig's (mm/deg)."),
    pad_drift_mm_per_deg2: float = typer.Option(0.0, "--pad-drift-mm-per-deg2", help="Pad height drift per deg^2 of steer (mm/deg^2)."),
):
    """Write a synthetic steering test (the forward model) as canonical CSV."""
    from ..kingpin import AxisGeometry, MovingAxisGeometry, steer_sweep, synthesize
    from ..kingpin.io import format_csv

    hp = [lower_ball_joint, upper_ball_joint, wheel_centre]
    if any(v is not None for v in hp):
        if any(v is None for v in hp):
            raise InputError("hardpoints need all of --lower-ball-joint, --upper-ball-joint, --wheel-centre",
                             where="option --wheel-centre")
        geom = AxisGeometry.from_hardpoints(_vec(lower_ball_joint, "--lower-ball-joint"),
                                            _vec(upper_ball_joint, "--upper-ball-joint"),
                                            _vec(wheel_centre, "--wheel-centre"), loaded_radius_mm, static_camber_deg,
                                            side=side)
    else:
        geom = AxisGeometry.from_parameters(caster_deg, kpi_deg, scrub_mm, trail_mm, loaded_radius_mm,
                                            static_camber_deg, pitch_mm_per_deg)
    rates = _rates(axis_rate)
    if rates:
        geom = MovingAxisGeometry(geom, rates)
    steer, direction = steer_sweep(steer_max_deg, steps, sweep, steer_min_deg)
    test = synthesize(geom, steer, direction=direction, noise_deg=noise_deg, noise_mm=noise_mm, seed=seed,
                      side=side, hysteresis_mm=hysteresis_mm, rig=rig, pad_drift_mm_per_deg=pad_drift_mm_per_deg,
                      pad_drift_mm_per_deg2=pad_drift_mm_per_deg2)
    text = format_csv(test)
    if out:
        with atomic_path(out) as tmp:
            tmp.write_text(text)
    else:
        sys.stdout.write(text)


@app.command()
def reproduce(
    json_: bool = typer.Option(False, "--json", help="Print everything as JSON."),
    seed: int = typer.Option(0, "--seed", help="Seed of the rig-like sweep's noise."),
    plot: Optional[str] = typer.Option(None, "--plot", help="Write the moving-axis figure."),
):
    """Reproduce paper B: Table 2, a rig-like sweep for Table 3, and a moving axis."""
    from ..kingpin import reproduce_paper_b

    r = reproduce_paper_b(noise_seed=seed)
    if plot:
        with atomic_path(plot) as tmp:
            r.plot(tmp)
    if json_:
        print_json(r.to_dict())
    else:
        sys.stdout.write(r.table() + "\n")
