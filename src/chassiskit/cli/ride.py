"""`chassiskit ride` commands: the model, simulations."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import List, Optional

import typer

from ..errors import InputError
from ..ride.control.registry import BUILDERS
from .common import atomic_outputs, atomic_path, check_outputs, design_cache, dumps, field_flags, print_json
from .common_options import model_default, resolve_vehicle
from .law_options import LAW_OPTION_HELP, format_law_options, parse_law_options

NAME = "ride"
app = typer.Typer(help="Ride dynamics: the 14-DOF model, simulations, metrics.", no_args_is_help=True)

_VEHICLE = typer.Option("wu2014", "--vehicle", help="Vehicle preset name.")
_VEHICLE_FILE = typer.Option(None, "--vehicle-file", help="Vehicle TOML file (its fields: chassiskit ride fields, docs/vehicle.md).")
_ECU_CYCLE = typer.Option(None, "--ecu-cycle-s", help="The ECU's compute time per control cycle \\[s]: the control period "
                                                      "follows it, rounded up to whole time steps (instead of --control-period-s).")
#: The flag ``--ecu-cycle-s`` replaced: still parsed, so that it is refused with the new one's name.
_ECU_SLOWDOWN = typer.Option(None, "--ecu-slowdown", hidden=True)
_SENSORS = typer.Option(None, "--sensors", help="The sensors the law reads: full (the full state) | velocities "
                        "(suspension and body-point velocities) | ecu (body and wheel accelerometers and a travel "
                        "sensor per corner); default: the law's own (docs/control.md).")
_SENSOR_NOISE = typer.Option(None, "--sensor-noise", help="on | off (default): white sensor noise at the control "
                             "rate, 0.05 m/s² rms on accelerometers and 0.2 mm on travel, seeded from the road seed.")
_ACTUATORS = typer.Option(None, "--actuators", help="The actuators every law drives and is designed for: all (default: "
                          "fz_1..fz_4 and fy_1..fy_4, paper A's) | vertical (fz_1..fz_4 only).")
_COMFORT = typer.Option(None, "--comfort-weight", help="lqr, lqg, hinf with the car's own tuning: 0 (road holding) .. 1 "
                        "(comfort), default 0.5 (about the passive car's travel); the law option comfort_weight.")
_TIME_CYCLE = typer.Option(False, "--time-cycle",
                           help="Time one control cycle of the law on this host, as an ECU runs it: exported to C and "
                                "compiled where a C compiler exists, else generated as numba code. Adds control_cycle_ns, "
                                "plant_step_ns and control_cycle_source (\"C step\" or \"generated law\") to the output; "
                                "without it nothing is compiled or timed and they are null.")
#: The case flags hold no defaults: a flag not given leaves the case model's (chassiskit.study.case.Case,
#: chassiskit.ride.road.RoadSpec), written there once.


def _refuse_slowdown(value) -> None:
    if value is not None:
        raise InputError("is no longer taken (the period followed the host's timing): give --ecu-cycle-s S, the "
                         "ECU's compute time per control cycle [s]", where="--ecu-slowdown")


def given(**values) -> dict:
    """The flags given (not ``None``), by the model's field names."""
    return {k: v for k, v in values.items() if v is not None}


def model_dict(car) -> dict:
    from ..ride import fullcar

    ss = fullcar.state_space(car)
    return {
        "dof": list(ss.dof), "states": list(ss.states), "inputs": list(ss.inputs), "outputs": list(ss.outputs),
        "A": ss.A, "B": ss.B, "C": ss.C, "D": ss.D,
        "modes": [{"frequency_hz": m.frequency_hz, "damping_ratio": m.damping_ratio, "dominant_dof": m.dominant_dof}
                  for m in fullcar.modes(car)],
        "static_corner_loads_n": fullcar.static_corner_loads(car),
    }


@app.command("model")
def model(
    vehicle: Optional[str] = _VEHICLE,
    vehicle_file: Optional[Path] = _VEHICLE_FILE,
    json_: bool = typer.Option(False, "--json", help="Print the model as JSON."),
    mat: Optional[Path] = typer.Option(None, "--mat", help="Write the model to a MATLAB/Octave .mat file."),
) -> None:
    """The 14-DOF full-car state space (SI) and its modes."""
    import numpy as np

    check_outputs({"--mat": mat}, {"--vehicle-file": vehicle_file})
    car = resolve_vehicle(vehicle, vehicle_file)
    try:
        with np.errstate(over="raise", divide="raise", invalid="raise"):  # overflow in the modes: a vehicle no step or table can represent
            d = model_dict(car)
    except (FloatingPointError, np.linalg.LinAlgError) as exc:
        raise InputError(f"the model's modes cannot be computed ({exc}): masses, inertias or stiffnesses out of any "
                         "physical range", where=str(vehicle_file or f"--vehicle {vehicle}")) from None
    if mat is not None:
        from scipy.io import savemat

        with atomic_path(mat) as tmp:
            with open(tmp, "wb") as fh:
                savemat(fh, {k: (v if k != "modes" else {
                    "frequency_hz": [m["frequency_hz"] for m in v],
                    "damping_ratio": [m["damping_ratio"] for m in v],
                    "dominant_dof": [m["dominant_dof"] for m in v]}) for k, v in d.items()})
    if json_:
        print_json(d)
    elif mat is None:
        from rich.console import Console
        from rich.table import Table

        t = Table(title=f"Modes of the 14-DOF car ({len(d['states'])} states)")
        for c in ("mode", "frequency [Hz]", "damping ratio", "dominant DOF"):
            t.add_column(c, justify="right")
        for i, m in enumerate(d["modes"], 1):
            t.add_row(str(i), f"{m['frequency_hz']:.3f}", f"{m['damping_ratio']:.3f}", m["dominant_dof"])
        Console().print(t)


@app.command("fields")
def fields_cmd() -> None:
    """The vehicle file's fields: unit, meaning, accepted forms, default, typical passenger-car range (Markdown)."""
    from ..vehicle import field_reference

    typer.echo(field_reference(), nl=False)


@app.command("simulate")
@field_flags
def simulate(
    vehicle: Optional[str] = _VEHICLE,
    vehicle_file: Optional[Path] = _VEHICLE_FILE,
    controller: str = typer.Option("passive", "--controller", help=f"Control law: {', '.join(BUILDERS)}."),
    road_file: Optional[Path] = typer.Option(None, "--road", help="Wheel-input CSV (t_s, zr_1..zr_4, yr_1..yr_4)."),
    road_profile: Optional[Path] = typer.Option(None, "--road-profile",
                                                help="Measured road profile CSV (distance_m, z_m or z_left_m, z_right_m), "
                                                     "driven at --speed-kmh, sampled at --dt-s."),
    road_class: Optional[str] = typer.Option(None, "--road-class", help="ISO 8608 class A-H of a generated road."),
    lateral_class: Optional[str] = typer.Option(None, "--lateral-class", help="ISO 8608 class of the lateral input" + model_default("lateral_class")),
    speed_kmh: Optional[float] = typer.Option(None, "--speed-kmh", help="Speed \\[km/h]" + model_default("speed_kmh")),
    duration_s: Optional[float] = typer.Option(None, "--duration-s", help="Duration \\[s]" + model_default("duration_s")),
    seed: Optional[int] = typer.Option(None, "--seed", min=0, help="Road seed" + model_default("seed")),
    dt_s: Optional[float] = typer.Option(None, "--dt-s", help="Time step of a generated road or a profile \\[s]" + model_default("dt_s")),
    coherence: Optional[float] = typer.Option(None, "--track-coherence", help="Left/right track coherence 0..1 of a "
                                              "generated road (0: independent)" + model_default("track_coherence")),
    force_limit: Optional[float] = typer.Option(None, "--force-limit-n", help="Actuator force limit \\[N]" + model_default("force_limit")),
    latency_s: Optional[float] = typer.Option(None, "--latency-s", help="Control latency \\[s]" + model_default("latency_s")),
    control_period_s: Optional[float] = typer.Option(None, "--control-period-s", help="Control period \\[s] (default: the time step)."),
    ecu_cycle_s: Optional[float] = _ECU_CYCLE,
    ecu_slowdown: Optional[float] = _ECU_SLOWDOWN,
    time_cycle: bool = _TIME_CYCLE,
    actuators: Optional[str] = _ACTUATORS,
    sensors: Optional[str] = _SENSORS,
    sensor_noise: Optional[str] = _SENSOR_NOISE,
    design: Optional[str] = typer.Option(None, "--design",
                                         help="hinf, lqr, hierarchical: auto (default: designed for the control period and latency "
                                              "when they are not the time step and 0) | sampled | continuous."),
    road_sample_s: Optional[float] = typer.Option(None, "--road-sample-s",
                                                  help="Generated road known every this many seconds, interpolated between (paper A: 0.02)."),
    strategy: Optional[str] = typer.Option(None, "--strategy", help="hierarchical: hinf|lqr|skyhook|passive, one or 8 comma-separated."),
    upper_level: Optional[str] = typer.Option(None, "--upper-level",
                                              help="hierarchical: body (default) | reference | printed_equations (paper A's Eq. 59-63, 15-24, 39-50 as printed) | off."),
    local_design: Optional[str] = typer.Option(None, "--local-design",
                                               help="hierarchical: robust (default) | static_mass_share (each corner on its static mass share)."),
    travel_guard: Optional[str] = typer.Option(None, "--travel-guard",
                                               help="hierarchical: auto (default: an end-stop guard beyond 90 % of the travel "
                                                    "limit on the robust H-infinity corners) | off."),
    law_option: Optional[List[str]] = typer.Option(None, "--law-option", help=LAW_OPTION_HELP),
    comfort_weight: Optional[float] = _COMFORT,
    list_options: bool = typer.Option(False, "--list-options", help="List the options of --controller and exit."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write t_s and every channel to this CSV."),
    json_: bool = typer.Option(False, "--json", help="Print the metrics as JSON."),
    json_out: Optional[Path] = typer.Option(None, "--json-out", help="Write the JSON metrics to this file."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write a figure of paper A's six acceleration channels (.png, .pdf, .svg, ...)."),
) -> None:
    """Simulate the full car on a road file or a generated ISO 8608 road; print ride metrics.

    The control cycle is timed only with --time-cycle (control_cycle_ns, plant_step_ns and control_cycle_source are null in the JSON otherwise).
    """
    from ..ride import road as _road
    from ..study.case import Case, run_case

    if list_options:
        print(format_law_options(controller))
        return
    _refuse_slowdown(ecu_slowdown)
    check_outputs({"--out": out, "--json-out": json_out, "--plot": plot},
                  {"--road": road_file, "--road-profile": road_profile, "--vehicle-file": vehicle_file})
    car = resolve_vehicle(vehicle, vehicle_file)
    if sum(x is not None for x in (road_file, road_profile, road_class)) != 1:
        raise InputError("give exactly one of --road FILE, --road-profile FILE or --road-class A-H", where="--road")
    generated = (("--lateral-class", lateral_class), ("--duration-s", duration_s), ("--seed", seed),
                 ("--road-sample-s", road_sample_s), ("--track-coherence", coherence))
    if road_file is not None:  # flags of a generated road do nothing with a road file: refused, not ignored
        for flag, value in (("--speed-kmh", speed_kmh), ("--dt-s", dt_s)) + generated:
            if value is not None:
                raise InputError(f"applies to a generated road (--road-class); a road file gives its own time steps, "
                                 "duration and speed", where=f"{flag} with --road")
    if road_profile is not None:
        for flag, value in generated:
            if value is not None:
                raise InputError("applies to a generated road (--road-class); a measured profile gives its own tracks "
                                 "and its length the duration", where=f"{flag} with --road-profile")
        if speed_kmh is None:
            raise InputError("a measured profile is driven at the speed given: add --speed-kmh V", where="--road-profile")
    options = {k: v for k, v in (("strategy", strategy), ("upper_level", upper_level), ("local_design", local_design),
                                 ("travel_guard", travel_guard), ("design", design),
                                 ("comfort_weight", comfort_weight)) if v is not None}
    options = parse_law_options(controller, law_option, options)
    road = None if road_class is None else _road.RoadSpec(**given(
        road_class=road_class, lateral_class=lateral_class, speed_kmh=speed_kmh, duration_s=duration_s, dt_s=dt_s,
        seed=seed, sample_s=road_sample_s, track_coherence=coherence))
    case = Case(car, controller, road=road, controller_options=options, designs=design_cache(), time_cycle=time_cycle,
                **given(force_limit=force_limit, latency_s=latency_s, control_period_s=control_period_s,
                        ecu_cycle_s=ecu_cycle_s, actuators=actuators, sensors=sensors,
                        sensor_noise=_on_off(sensor_noise, "--sensor-noise")))
    if road_file is not None:
        case = replace(case, wheel_input=_road.read_wheel_input(road_file))
    if road_profile is not None:
        from ..ride.profile import profile_wheel_input, read_profile

        case = replace(case, wheel_input=profile_wheel_input(read_profile(road_profile), car.wheelbase, speed_kmh,
                                                             **given(dt_s=dt_s)))
    res, body = run_case(case, time_series=out is not None)
    with atomic_outputs(out, json_out, plot) as (tmp_csv, tmp_json, tmp_png):
        if tmp_csv is not None:
            res.to_pandas().to_csv(tmp_csv, float_format="%.9g")
        if tmp_json is not None:
            tmp_json.write_text(dumps(body) + "\n")
        if tmp_png is not None:
            from ..report.figures import plot_time_histories

            plot_time_histories({controller: res}).savefig(tmp_png, format=plot.suffix[1:].lower(), dpi=110, bbox_inches="tight")
    if json_:
        print_json(body)
    else:
        _print_table(body)


def _on_off(text: str | None, flag: str) -> bool | None:
    """``on`` / ``off`` as ``True`` / ``False`` (``None``: not given)."""
    if text is None:
        return None
    if text not in ("on", "off"):
        raise InputError(f"must be on or off, got {text!r}", where=flag)
    return text == "on"


def _print_table(body: dict) -> None:
    from rich.console import Console

    from ..ride import fullcar
    from rich.table import Table

    t = Table(title=f"{body['controller']}: {body['duration_s']:g} s at dt {body['dt_s']:g} s")
    for c in ("channel", "std", "rms", "max |x|", "unit"):
        t.add_column(c, justify="right")
    for ch, sd in body["std"].items():
        t.add_row(ch, f"{sd:.4g}", f"{body['rms'][ch]:.4g}", f"{body['max_abs'][ch]:.4g}", fullcar.OUTPUT_UNITS[ch])
    c = Console()
    c.print(t)
    for w in body.get("warnings", []):
        c.print(f"warning: {w}", markup=False)
    iso = body["iso2631"]
    c.print(f"ISO 2631-1: seat a_w {iso['seat_z_aw']:.4g} m/s² (Wk), body a_w {iso['body_z_aw']:.4g} m/s² (Wk), "
            f"lateral a_w {iso['body_y_aw']:.4g} m/s² (Wd), seat VDV {iso['seat_z_vdv']:.4g} m/s^1.75")
    if body.get("control_cycle_ns") is not None:
        c.print(f"control cycle {body['control_cycle_ns']:.0f} ns ({body['control_cycle_source']} alone, median; forming its "
                f"measurements {body['plant_step_ns']:.0f} ns), {body['multiply_adds']} multiply-adds, period "
                f"{body['control_period_s']:g} s")
    lim = body["limits"]
    c.print(f"limits: travel beyond ±0.1 m {100 * lim['susp_travel_exceed_frac']:.2f} % of time, tyre beyond ±0.02 m "
            f"{100 * lim['tire_defl_exceed_frac']:.2f} %, force saturated {100 * lim['force_saturated_frac']:.2f} %")
    if "lift_off_frac" in lim:  # a car with nonlinear elements
        c.print(f"a wheel off the ground {100 * lim['lift_off_frac']:.2f} % of time, an end stop engaged "
                f"{100 * lim['bump_stop_frac']:.2f} %")


@app.command("design")
@field_flags
def design(
    vehicle: Optional[str] = _VEHICLE,
    vehicle_file: Optional[Path] = _VEHICLE_FILE,
    controller: str = typer.Option("hinf", "--controller", help="hinf (centralized) or hierarchical (its local H-infinity designs)."),
    strategy: Optional[str] = typer.Option(None, "--strategy", help="hierarchical: strategies per local controller."),
    local_design: Optional[str] = typer.Option(None, "--local-design",
                                               help="hierarchical: robust (default, one design per direction) | static_mass_share."),
    actuators: Optional[str] = _ACTUATORS,
    sensors: Optional[str] = _SENSORS,
    law_option: Optional[List[str]] = typer.Option(None, "--law-option", help=LAW_OPTION_HELP),
    comfort_weight: Optional[float] = _COMFORT,
    bound: bool = typer.Option(False, "--bound", help="Instead: the full-state, ideal-measurement, Wk-weighted LQR "
                               "front for --actuators and the car's actuator bandwidth (exact stationary solution)."),
    road_class: str = typer.Option("C", "--road-class", help="--bound: ISO 8608 class of the road."),
    speed_kmh: float = typer.Option(80.0, "--speed-kmh", help="--bound: speed \\[km/h]."),
    tire_ratio: float = typer.Option(1.2, "--tire-ratio", help="--bound: largest worst-corner tyre deflection over "
                                     "the passive car's."),
    out: Optional[Path] = typer.Option(None, "--out", help="--bound: write the front to this .csv or .json file."),
    json_: bool = typer.Option(False, "--json", help="Print the designs (with --bound: the front) as JSON."),
    mat: Optional[Path] = typer.Option(None, "--mat", help="Write one .mat file per design into this folder."),
) -> None:
    """Verified H-infinity designs: generalized plant, continuous controller (u = K y), verified gamma.
    With --bound: the front of the tuned full-state LQR cost family (not a lower bound: the certified
    lower bound at a law's point is chassiskit.ride.control.bound.lower_bound; docs/control.md)."""
    from ..ride.control.registry import hinf_designs

    car = resolve_vehicle(vehicle, vehicle_file)
    if bound:
        _bound(car, actuators, road_class, speed_kmh, tire_ratio, out, json_)
        return
    opts = {"strategy": strategy} if strategy else {}
    if comfort_weight is not None:
        opts["comfort_weight"] = comfort_weight
    if local_design is not None:
        if controller != "hierarchical":
            raise InputError("--local-design applies to --controller hierarchical only", where="--local-design")
        opts["local_design"] = local_design
    opts = parse_law_options(controller, law_option, opts)
    entries = []
    for name, P, d in hinf_designs(controller, car, dict(opts, designs=design_cache(),
                                                         **given(actuators=actuators, sensors=sensors))):
        n_u = d.controller.noutputs
        n_y = d.controller.ninputs
        entries.append({
            "name": name,
            "plant": {"A": P.A, "B": P.B, "C": P.C, "D": P.D, "n_w": P.ninputs - n_u, "n_u": n_u,
                      "n_z": P.noutputs - n_y, "n_y": n_y},
            "controller": {"A": d.controller.A, "B": d.controller.B, "C": d.controller.C, "D": d.controller.D},
            "gamma": d.gamma_verified,
        })
    if mat is not None:
        from scipy.io import savemat

        paths = [mat / f"{e['name']}.mat" for e in entries]
        with atomic_outputs(*paths) as tmps:
            for e, tmp in zip(entries, tmps):
                with open(tmp, "wb") as fh:
                    savemat(fh, {"plant": e["plant"], "controller": e["controller"], "gamma": e["gamma"], "name": e["name"]})
    if json_:
        print_json({"controllers": entries})
    else:
        from rich.console import Console
        from rich.table import Table

        t = Table(title=f"verified H-infinity designs ({controller})")
        for c in ("name", "plant states", "controller states", "verified gamma"):
            t.add_column(c, justify="right")
        for e in entries:
            t.add_row(e["name"], str(len(e["plant"]["A"])), str(len(e["controller"]["A"])), f"{e['gamma']:.5g}")
        Console().print(t)


def _bound(car, actuators, road_class, speed_kmh, tire_ratio, out, json_) -> None:
    """``ride design --bound``: the front (:func:`chassiskit.ride.control.bound.front`), printed or written."""
    from ..ride import road as _road
    from ..ride.control.bound import COLUMNS, front

    if out is not None and out.suffix.lower() not in (".csv", ".json"):
        raise InputError("must end in .csv or .json", where=f"--out {out}")
    check_outputs({"--out": out}, {})
    spec = _road.RoadSpec(road_class=road_class, speed_kmh=speed_kmh)
    f = front(car, actuators or "all", spec, tire_ratio=tire_ratio)
    if out is not None:
        with atomic_outputs(out) as (tmp,):
            tmp.write_text(f.to_csv() if out.suffix.lower() == ".csv" else dumps(f.to_dict()) + "\n")
    if json_:
        print_json(f.to_dict())
    elif out is None:
        from rich.console import Console
        from rich.table import Table

        t = Table(title=f"full-state bound ({f.actuators} actuators, bandwidth {f.bandwidth_hz} Hz, class "
                        f"{road_class} at {speed_kmh:g} km/h; ratios to passive)")
        for c in COLUMNS:
            t.add_column(c, justify="right")
        for r in f.rows:
            t.add_row(*(f"{r[c]:.4g}" for c in COLUMNS))
        Console().print(t)
        for n in f.notes:
            Console().print(f"note: {n}", markup=False)


def _scheme_values(text: str | None, flag: str) -> dict:
    """``"hinf=0.04,hierarchical=0.012"`` -> ``{"hinf": 0.04, "hierarchical": 0.012}`` (None -> {})."""
    if text is None:
        return {}
    out = {}
    for item in text.split(","):
        name, sep, value = item.partition("=")
        name = name.strip()
        try:
            number = float(value)
        except ValueError:
            number = None
        if not sep or not name or number is None or not (number > 0 and number != float("inf")):
            raise InputError(f"expected SCHEME=SECONDS pairs (a time > 0), as hinf=0.03952,hierarchical=0.01163; "
                             f"got {item.strip()!r}", where=flag)
        if name in out:
            raise InputError(f"{name} given twice", where=flag)
        out[name] = number
    return out


@app.command("compare")
@field_flags
def compare_cmd(
    vehicle: Optional[str] = _VEHICLE,
    vehicle_file: Optional[Path] = _VEHICLE_FILE,
    road_class: Optional[str] = typer.Option(None, "--road-class", help="ISO 8608 class of the vertical road" + model_default("road_class")),
    lateral_class: Optional[str] = typer.Option(None, "--lateral-class", help="ISO 8608 class of the lateral input" + model_default("lateral_class")),
    speed_kmh: Optional[float] = typer.Option(None, "--speed-kmh", help="Speed \\[km/h]" + model_default("speed_kmh")),
    duration_s: Optional[float] = typer.Option(None, "--duration-s", help="Duration \\[s]" + model_default("duration_s")),
    seed: Optional[int] = typer.Option(None, "--seed", min=0, help="Road seed" + model_default("seed")),
    dt_s: Optional[float] = typer.Option(None, "--dt-s", help="Time step \\[s]" + model_default("dt_s")),
    control_period_s: Optional[float] = typer.Option(None, "--control-period-s", help="Control period \\[s]."),
    latency_s: Optional[float] = typer.Option(None, "--latency-s", help="Control latency \\[s]" + model_default("latency_s")),
    ecu_cycle_s: Optional[str] = typer.Option(None, "--ecu-cycle-s", help="Each scheme's ECU compute time per control cycle "
                                              "\\[s], as hinf=S,hierarchical=S: each runs at the period its own "
                                              "computation takes, rounded up to whole time steps (paper A: "
                                              "hinf=0.03952,hierarchical=0.01163)."),
    ecu_slowdown: Optional[float] = _ECU_SLOWDOWN,
    time_cycle: bool = _TIME_CYCLE,
    json_: bool = typer.Option(False, "--json", help="Print the comparison as JSON."),
) -> None:
    """Passive, centralized H-infinity and hierarchical 4WIV on the same road: paper A's Table 2."""
    from ..ride import road as _road
    from ..study.case import Case
    from ..reproduce.wu2014.table2 import compare

    _refuse_slowdown(ecu_slowdown)
    car = resolve_vehicle(vehicle, vehicle_file)
    spec = _road.RoadSpec(**given(road_class=road_class, lateral_class=lateral_class, speed_kmh=speed_kmh,
                                  duration_s=duration_s, dt_s=dt_s, seed=seed))
    cycles = _scheme_values(ecu_cycle_s, "--ecu-cycle-s")
    if cycles and control_period_s is not None:
        raise InputError("give one of them: the ECU's cycle time sets the control period",
                         where="--ecu-cycle-s with --control-period-s")
    out = compare(Case(car, road=spec, designs=design_cache(), time_cycle=time_cycle,
                       **given(control_period_s=control_period_s, latency_s=latency_s)), ecu_cycle_s=cycles)
    body = {"road": out["road"], "table2": out["table2"], "paper_cycle_ms": out["paper_cycle_ms"],
            "schemes": {k: {kk: v[kk] for kk in ("iso2631", "limits", "control_cycle_ns", "control_cycle_source", "control_period_s",
                                              "synthesis_s")}
                        for k, v in out["schemes"].items()}}
    if json_:
        print_json(body)
        return
    from rich.console import Console
    from rich.table import Table

    t = Table(title="Paper A Table 2: std of acceleration (paper: units not printed; ours: m/s², rad/s²)")
    for c in ("channel", "paper full", "paper hier.", "paper red. %", "ours passive", "ours hinf", "ours hier.", "ours red. %"):
        t.add_column(c, justify="right")
    for r in out["table2"]:
        t.add_row(r["label"], f"{r['paper_full']:.2f}", f"{r['paper_hier']:.2f}", f"{r['paper_reduction_pct']:.1f}",
                  f"{r['ours_passive']:.3f}", f"{r['ours_hinf']:.3f}", f"{r['ours_hierarchical']:.3f}",
                  f"{r['ours_reduction_pct']:.1f}")
    c = Console()
    c.print(t)
    t2 = Table(title="per scheme")
    for col in ("scheme", "seat a_w [m/s²]", "travel > 0.1 m", "tyre > 0.02 m", "force saturated", "cycle [ns]", "period [s]", "synthesis [s]"):
        t2.add_column(col, justify="right")
    for k, v in out["schemes"].items():
        lim = v["limits"]
        fmt = lambda x, f: "-" if x is None else format(x, f)  # noqa: E731
        t2.add_row(k, f"{v['iso2631']['seat_z_aw']:.3f}", f"{100 * lim['susp_travel_exceed_frac']:.2f} %",
                   f"{100 * lim['tire_defl_exceed_frac']:.2f} %", f"{100 * lim['force_saturated_frac']:.2f} %",
                   fmt(v["control_cycle_ns"], ".0f"), fmt(v["control_period_s"], "g"), fmt(v["synthesis_s"], ".2f"))
    c.print(t2)
    c.print(f"paper per-cycle time: {out['paper_cycle_ms']['hinf']} ms full car, {out['paper_cycle_ms']['hierarchical']} ms hierarchical (Matlab 6.5, 1 GHz)")


@app.command("export-c")
@field_flags
def export_c_cmd(
    vehicle: Optional[str] = _VEHICLE,
    vehicle_file: Optional[Path] = _VEHICLE_FILE,
    controller: str = typer.Option(..., "--controller", help=f"Control law: {', '.join(BUILDERS)}."),
    control_period_s: Optional[float] = typer.Option(None, "--control-period-s",
                                                     help="Control period \\[s] (default: ride simulate's default time step)."),
    latency_s: Optional[float] = typer.Option(None, "--latency-s", help="Control latency the law is designed for \\[s]" + model_default("latency_s")),
    design: Optional[str] = typer.Option(None, "--design", help="hinf, lqr, hierarchical: auto (default) | sampled | continuous."),
    force_limit: Optional[float] = typer.Option(None, "--force-limit-n", help="Actuator force limit built into the code \\[N]" + model_default("force_limit")),
    actuators: Optional[str] = _ACTUATORS,
    sensors: Optional[str] = _SENSORS,
    law_option: Optional[List[str]] = typer.Option(None, "--law-option", help=LAW_OPTION_HELP),
    comfort_weight: Optional[float] = _COMFORT,
    precision: str = typer.Option("double", "--precision", help="float | double: the C type of the code."),
    out: Path = typer.Option(..., "--out", help="Folder for <prefix>.c, <prefix>.h and README (created)."),
) -> None:
    """A controller as C99 code for an ECU: source, header and a README with its I/O order, units and period."""
    from ..ride.codegen import c as export_c
    from ..ride import fullcar
    from ..ride import road as _road
    from ..study.case import Case

    if precision not in export_c.PRECISIONS:
        raise InputError(f"must be one of {', '.join(export_c.PRECISIONS)}, got {precision!r}", where="--precision")
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", where=f"--out {out}")
    car = resolve_vehicle(vehicle, vehicle_file)
    case = Case(car, controller, controller_options=parse_law_options(controller, law_option,
                                                                      given(design=design, comfort_weight=comfort_weight)),
                designs=design_cache(),
                **given(force_limit=force_limit, latency_s=latency_s, control_period_s=control_period_s,
                        actuators=actuators, sensors=sensors))
    dt = _road.RoadSpec.dt_s  # ride simulate's default step: the same law as `ride simulate --control-period-s P`
    law = case.law(fullcar.state_space(car), dt)[0]
    code = export_c.c_code(law, precision=precision, force_limit=case.force_limit,
                           period_s=case.control_period_s if case.control_period_s is not None else dt)
    files = code.files()
    with atomic_outputs(*(out / name for name in files)) as tmps:
        for tmp, text in zip(tmps, files.values()):
            tmp.write_text(text)
    print(f"{controller}: {', '.join(str(out / n) for n in files)} ({precision}, period {code.period_s:g} s, "
          f"{len(code.measurements)} measurements, {len(code.commands)} commands, {code.multiply_adds} multiply-adds)")


@app.command("export-fmu")
@field_flags
def export_fmu_cmd(
    vehicle: Optional[str] = _VEHICLE,
    vehicle_file: Optional[Path] = _VEHICLE_FILE,
    controller: Optional[str] = typer.Option(None, "--controller", help=f"Control law to export: {', '.join(BUILDERS)}."),
    plant: bool = typer.Option(False, "--plant", help="Export the (linear) car instead of a law."),
    control_period_s: Optional[float] = typer.Option(None, "--control-period-s",
                                                     help="Control period of the law \\[s] (default: ride simulate's default time step)."),
    latency_s: Optional[float] = typer.Option(None, "--latency-s", help="Control latency the law is designed for \\[s]" + model_default("latency_s")),
    design: Optional[str] = typer.Option(None, "--design", help="hinf, lqr, hierarchical: auto (default) | sampled | continuous."),
    force_limit: Optional[float] = typer.Option(None, "--force-limit-n", help="Start value of the law FMU's force_limit_n parameter \\[N]" + model_default("force_limit")),
    actuators: Optional[str] = _ACTUATORS,
    sensors: Optional[str] = _SENSORS,
    law_option: Optional[List[str]] = typer.Option(None, "--law-option", help=LAW_OPTION_HELP),
    comfort_weight: Optional[float] = _COMFORT,
    dt_s: Optional[float] = typer.Option(None, "--dt-s", help="The car FMU's fixed step \\[s] (default: ride simulate's default time step)."),
    out: Path = typer.Option(..., "--out", help="The .fmu file to write."),
) -> None:
    """A controller (--controller) or the car (--plant) as an FMI 2.0 co-simulation FMU, compiled for this platform
    with its C sources inside (docs/fmu.md)."""
    from ..ride.codegen import fmu
    from ..ride import fullcar
    from ..ride import road as _road
    from ..study.case import Case

    if (controller is None) == (not plant):
        raise InputError("give exactly one of --controller NAME or --plant", where="--controller")
    if plant:
        for flag, value in (("--control-period-s", control_period_s), ("--latency-s", latency_s), ("--design", design),
                            ("--force-limit-n", force_limit), ("--law-option", law_option)):
            if value:
                raise InputError("applies to a controller, not to --plant", where=flag)
        for flag, value in (("--actuators", actuators), ("--sensors", sensors), ("--comfort-weight", comfort_weight)):
            if value is not None:
                raise InputError("applies to a controller, not to --plant", where=flag)
    elif dt_s is not None:
        raise InputError("applies to --plant (a law runs at its --control-period-s)", where="--dt-s")
    if out.is_dir():
        raise InputError("is a folder: give the .fmu file to write", where=f"--out {out}")
    car = resolve_vehicle(vehicle, vehicle_file)
    dt = _road.RoadSpec.dt_s
    if plant:
        spec = fmu.plant_fmu(fullcar.state_space(car), dt_s if dt_s is not None else dt,
                             name=vehicle_file.stem if vehicle_file is not None else (vehicle or "wu2014"))
    else:
        case = Case(car, controller, controller_options=parse_law_options(controller, law_option,
                                                                      given(design=design, comfort_weight=comfort_weight)),
                    designs=design_cache(),
                    **given(force_limit=force_limit, latency_s=latency_s, control_period_s=control_period_s,
                            actuators=actuators, sensors=sensors))
        law = case.law(fullcar.state_space(car), dt)[0]  # as export-c: the law of `ride simulate --control-period-s P`
        spec = fmu.law_fmu(law, force_limit=case.force_limit,
                           period_s=case.control_period_s if case.control_period_s is not None else dt)
    fmu.write_fmu(spec, out)
    n_in = sum(v.causality == "input" for v in spec.variables)
    n_out = sum(v.causality == "output" for v in spec.variables)
    print(f"{out}: {spec.model_identifier} (FMI 2.0 co-simulation, {n_in} inputs, {n_out} outputs, "
          f"step {spec.step_s:g} s, GUID {spec.guid})")
