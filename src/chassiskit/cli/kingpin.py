"""`chassiskit kingpin` commands: solve a steering test, synthesise one, reproduce paper B.

Parses options and delegates to :mod:`chassiskit.kingpin`; writes outputs atomically.
"""

from __future__ import annotations

import sys
from typing import List, Optional

import typer

from ..errors import InputError
from .common import atomic_outputs, atomic_path, check_outputs, dumps, field_flags, print_json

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
@field_flags(flags={"n_boot": "--bootstrap", "window_deg": "--window-deg", "side": "--side", "method": "--method"})
def solve(
    file: str = typer.Argument(..., help="Steering-test CSV (canonical columns, or any export with --columns)."),
    side: str = typer.Option("left", "--side", help="Wheel: left or right (a right wheel's file is mirrored)."),
    method: str = typer.Option("axis", "--method", help="axis (exact screw-axis fit), symmetric_difference (paper B's method), virtual (moving axis)."),
    columns: Optional[str] = typer.Option(None, "--columns", help="Column-map TOML for rig exports."),
    json_: bool = typer.Option(False, "--json", help="Print the result as JSON."),
    json_out: Optional[str] = typer.Option(None, "--json-out", help="Also write the JSON result to this file."),
    plot: Optional[str] = typer.Option(None, "--plot", help="Write the figure (angles, displacements, parameters vs steer)."),
    bootstrap: int = typer.Option(400, "--bootstrap", min=0, help="Bootstrap replicates for the 95 % intervals (0: none)."),
    seed: int = typer.Option(0, "--seed", min=0, help="Bootstrap seed."),
    window_deg: float = typer.Option(8.0, "--window-deg", help="virtual: full steer window of each fit (deg)."),
    force: bool = typer.Option(False, "--force", help="Solve data that are not one rigid rotation of the wheel anyway."),
):
    """Solve caster, KPI, scrub, trails and wheel-centre offsets from a steering test."""
    from ..kingpin import read_steer_test
    from ..kingpin import solve as solve_

    check_outputs({"--json-out": json_out, "--plot": plot}, {"FILE": file, "--columns": columns})
    test = read_steer_test(file, columns)
    result = solve_(test, method=method, side=side, n_boot=bootstrap, seed=seed, window_deg=window_deg, force=force)
    d = result.to_dict()
    with atomic_outputs(plot, json_out) as (tmp_plot, tmp_json):  # both or neither
        if tmp_plot is not None:
            result.plot(tmp_plot, data=test.mirrored() if side == "right" else test)
        if tmp_json is not None:
            tmp_json.write_text(dumps(d) + "\n")
    if json_:
        print_json(d)
    else:
        sys.stdout.write(result.table() + "\n")


@app.command()
def synth(
    out: Optional[str] = typer.Option(None, "--out", help="CSV to write (default: standard output)."),
    caster_deg: Optional[float] = typer.Option(None, "--caster-deg", help="Caster, top rearward (deg); default 5.06."),
    kpi_deg: Optional[float] = typer.Option(None, "--kpi-deg", help="Kingpin inclination, top inboard (deg); default 12.68."),
    scrub_mm: Optional[float] = typer.Option(None, "--scrub-mm", help="Scrub radius C0_y - G_y (mm); default 16.30."),
    trail_mm: Optional[float] = typer.Option(None, "--trail-mm", help="Caster trail G_x - C0_x (mm); default 13.26."),
    loaded_radius_mm: float = typer.Option(300.0, "--loaded-radius-mm", help="Straight-ahead loaded radius (mm)."),
    static_camber_deg: float = typer.Option(0.0, "--static-camber-deg", help="Straight-ahead camber (deg)."),
    pitch_mm_per_deg: Optional[float] = typer.Option(None, "--pitch-mm-per-deg", help="Screw pitch of the axis (mm/deg); default 0.0."),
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
    seed: Optional[int] = typer.Option(None, "--seed", min=0, help="Noise seed."),
    side: str = typer.Option("left", "--side", help="left, or right (written in the vehicle frame, y left)."),
    rig: str = typer.Option("fixed-pad", "--rig", help="fixed-pad (loaded radius follows the wheel) or constant-load (pad follows, radius constant)."),
    pad_drift_mm_per_deg: float = typer.Option(0.0, "--pad-drift-mm-per-deg", help="Pad height drift per deg of steer, added to the rig's (mm/deg)."),
    pad_drift_mm_per_deg2: float = typer.Option(0.0, "--pad-drift-mm-per-deg2", help="Pad height drift per deg^2 of steer (mm/deg^2)."),
):
    """Write a synthetic steering test (the forward model) as canonical CSV."""
    from ..kingpin import AxisGeometry, MovingAxisGeometry, steer_sweep, synthesize
    from ..kingpin.io import format_csv

    check_outputs({"--out": out})
    hp = [lower_ball_joint, upper_ball_joint, wheel_centre]
    if any(v is not None for v in hp):
        if any(v is None for v in hp):
            raise InputError("hardpoints need all of --lower-ball-joint, --upper-ball-joint, --wheel-centre",
                             where="option --wheel-centre")
        params = {"--caster-deg": caster_deg, "--kpi-deg": kpi_deg, "--scrub-mm": scrub_mm, "--trail-mm": trail_mm,
                  "--pitch-mm-per-deg": pitch_mm_per_deg}
        given = [f for f, v in params.items() if v is not None]
        if given:
            raise InputError("give the axis by hardpoints or by parameters, not both", where=f"option {given[0]}")
        geom = AxisGeometry.from_hardpoints(_vec(lower_ball_joint, "--lower-ball-joint"),
                                            _vec(upper_ball_joint, "--upper-ball-joint"),
                                            _vec(wheel_centre, "--wheel-centre"), loaded_radius_mm, static_camber_deg,
                                            side=side)
    else:
        pick = lambda v, default: default if v is None else v  # noqa: E731
        geom = AxisGeometry.from_parameters(pick(caster_deg, 5.06), pick(kpi_deg, 12.68), pick(scrub_mm, 16.30),
                                            pick(trail_mm, 13.26), loaded_radius_mm, static_camber_deg,
                                            pick(pitch_mm_per_deg, 0.0))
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
    seed: int = typer.Option(0, "--seed", min=0, help="Seed of the rig-like sweep's noise."),
    plot: Optional[str] = typer.Option(None, "--plot", help="Write the moving-axis figure."),
):
    """Reproduce paper B: Table 2, a rig-like sweep for Table 3, and a moving axis."""
    from ..reproduce.guo2011.runs import reproduce_paper_b

    check_outputs({"--plot": plot})
    r = reproduce_paper_b(noise_seed=seed)
    if plot:
        with atomic_path(plot) as tmp:
            r.plot(tmp)
    if json_:
        print_json(r.to_dict())
    else:
        sys.stdout.write(r.table() + "\n")
