"""The command line: outputs, exit codes, one-line errors, nothing written on failure."""

import json

import numpy as np
import pytest
from scipy.io import loadmat

from chassiskit.cli import main


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_help_everywhere(capsys):
    for args in (["--help"], ["ride", "--help"], ["ride", "model", "--help"], ["ride", "simulate", "--help"],
                 ["road", "--help"], ["road", "generate", "--help"], ["kingpin", "--help"]):
        code, out, _ = run(capsys, *args)
        assert code == 0 and "Usage" in out, args


def test_model_json_and_mat(capsys, tmp_path):
    code, out, _ = run(capsys, "ride", "model", "--vehicle", "wu2014", "--json")
    assert code == 0
    d = json.loads(out)
    assert len(d["dof"]) == 14 and len(d["states"]) == 28
    assert np.array(d["A"]).shape == (28, 28) and np.array(d["B"]).shape == (28, 16)
    assert np.array(d["C"]).shape == (22, 28) and np.array(d["D"]).shape == (22, 16)
    assert d["inputs"][:2] == ["fz_1", "fz_2"] and d["inputs"][8] == "zr_1"
    assert len(d["modes"]) == 14 and {"frequency_hz", "damping_ratio", "dominant_dof"} <= set(d["modes"][0])
    code, _, _ = run(capsys, "ride", "model", "--mat", str(tmp_path / "m.mat"))
    assert code == 0
    m = loadmat(tmp_path / "m.mat")
    np.testing.assert_allclose(m["A"], np.array(d["A"]), rtol=1e-15)


def test_road_file_and_simulate_agree(capsys, tmp_path):
    road_csv = tmp_path / "road.csv"
    code, _, _ = run(capsys, "road", "generate", "--class", "D", "--lateral-class", "A", "--speed-kmh", "60",
                     "--duration-s", "2", "--dt-s", "0.001", "--seed", "3", "--out", str(road_csv))
    assert code == 0
    code, out1, _ = run(capsys, "ride", "simulate", "--road", str(road_csv), "--json", "--out", str(tmp_path / "ts.csv"))
    assert code == 0
    code, out2, _ = run(capsys, "ride", "simulate", "--road-class", "D", "--duration-s", "2", "--seed", "3", "--json")
    a, b = json.loads(out1), json.loads(out2)
    assert a["controller"] == "passive" and a["dt_s"] == pytest.approx(0.001, rel=1e-9)
    for ch in a["std"]:
        assert a["std"][ch] == pytest.approx(b["std"][ch], rel=1e-6, abs=1e-12), ch  # CSV keeps 10 digits
    import pandas as pd

    ts = pd.read_csv(tmp_path / "ts.csv")
    assert list(ts.columns[:3]) == ["t_s", "seat_z_acc", "body_z_acc"] and len(ts) == 2001
    assert ts["body_z_acc"].std(ddof=0) == pytest.approx(a["std"]["body_z_acc"], rel=1e-6)


def test_table_output(capsys):
    code, out, _ = run(capsys, "ride", "simulate", "--road-class", "C", "--duration-s", "1")
    assert code == 0 and "body_z_acc" in out and "ISO 2631-1" in out


@pytest.mark.parametrize("args,match", [
    (["ride", "simulate", "--road-class", "Q"], "road class"),
    (["ride", "simulate"], "--road"),
    (["ride", "simulate", "--road-class", "D", "--controller", "pasive"], "did you mean 'passive'"),
    (["ride", "simulate", "--road-class", "D", "--speed-kmh", "-5"], "speed-kmh"),
    (["ride", "simulate", "--road-class", "D", "--vehicle", "wu2015"], "did you mean 'wu2014'"),
    (["ride", "simulate", "--road-class", "D", "--bogus"], "No such option"),
    (["road", "generate", "--out", "x.csv", "--dt-s", "0"], "dt-s"),
])
def test_bad_input_exit_2_one_line(capsys, tmp_path, monkeypatch, args, match):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, *args)
    assert code == 2
    assert err.count("\n") == 1 and match in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_bad_road_file_writes_nothing(capsys, tmp_path):
    bad = tmp_path / "road.csv"
    bad.write_text("t_s,zr_1,zr_2,zr_3,zr_4,yr_1,yr_2,yr_3,yr_4\n0,0,0,0,0,0,0,0,0\n0.001,0,0,0,0,0,0,abc,0\n")
    out = tmp_path / "ts.csv"
    code, _, err = run(capsys, "ride", "simulate", "--road", str(bad), "--out", str(out), "--json-out", str(tmp_path / "m.json"))
    assert code == 2 and "road.csv, line 3, column yr_3" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["road.csv"]


def test_vehicle_file_errors(capsys, tmp_path):
    from chassiskit.vehicle import preset, to_toml

    p = tmp_path / "car.toml"
    p.write_text(to_toml(preset("wu2014")).replace("sprung_mass = 730.0", "sprung_mass = -730.0"))
    code, _, err = run(capsys, "ride", "model", "--vehicle-file", str(p), "--json")
    assert code == 2 and "car.toml" in err and "sprung_mass" in err and "> 0" in err
    p.write_text(to_toml(preset("wu2014")) + "kzz = 3\n")
    code, _, err = run(capsys, "ride", "model", "--vehicle-file", str(p))
    assert code == 2 and "did you mean" in err


def test_divergence_exit_1_nothing_written(capsys, tmp_path, monkeypatch):
    """An unstable closed loop: a clear error, exit 1, no output files."""
    import numpy as np

    from chassiskit.ride.law import DiscreteLaw
    from chassiskit.study import case

    def unstable(model, car, dt, options):
        Dc = np.zeros((8, 1))
        Dc[0, 0] = 5e7
        return DiscreteLaw("unstable", ("body_z_vel_1",), np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((8, 0)), Dc, period_s=dt)

    monkeypatch.setitem(case.CONTROLLERS, "unstable", unstable)
    out = tmp_path / "ts.csv"
    code, _, err = run(capsys, "ride", "simulate", "--road-class", "D", "--duration-s", "2", "--controller", "unstable",
                       "--force-limit-n", "inf", "--out", str(out))
    assert code == 1 and "diverged" in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_simulate_with_controller(capsys):
    code, out, _ = run(capsys, "ride", "simulate", "--road-class", "D", "--duration-s", "1", "--controller", "skyhook",
                       "--control-period-s", "0.002", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["controller"] == "skyhook" and d["control_period_s"] == pytest.approx(0.002, rel=1e-12)
    assert d["control_cycle_ns"] is None and d["plant_step_ns"] is None and d["control_cycle_source"] is None  # not asked
    assert d["closed_loop_spectral_radius"] < 1.0
    code, _, err = run(capsys, "ride", "simulate", "--road-class", "D", "--controller", "lqr", "--strategy", "hinf")
    assert code == 2 and "--strategy" in err


def test_simulate_times_the_cycle_on_request(capsys):
    code, out, _ = run(capsys, "ride", "simulate", "--road-class", "D", "--duration-s", "0.5", "--controller", "skyhook",
                       "--time-cycle", "--json")
    assert code == 0
    d = json.loads(out)
    from chassiskit.ride.codegen.compiler import find_compiler

    source = "C step" if find_compiler() else "generated law"  # the C step where a compiler exists
    assert d["control_cycle_source"] == source and d["control_cycle_ns"] > 0 and d["plant_step_ns"] > 0
    code, out, _ = run(capsys, "ride", "simulate", "--road-class", "D", "--duration-s", "0.5", "--controller", "skyhook",
                       "--time-cycle")
    assert code == 0 and "control cycle" in out and source in out


def test_law_option_reaches_the_law(capsys):
    """--law-option sets the law's option, parsed to its type: the run is the one of a Case with that option."""
    from chassiskit.ride.road import RoadSpec
    from chassiskit.study.case import Case, run_case
    from chassiskit.vehicle import preset

    code, out, _ = run(capsys, "ride", "simulate", "--road-class", "D", "--duration-s", "1", "--controller", "skyhook",
                       "--law-option", "c_sky=1200", "--law-option", "c_sky_y=0", "--json")
    assert code == 0
    d = json.loads(out)
    body = run_case(Case(preset("wu2014"), "skyhook", road=RoadSpec(road_class="D", duration_s=1.0),
                         controller_options={"c_sky": 1200.0, "c_sky_y": 0.0}))[1]
    default = run_case(Case(preset("wu2014"), "skyhook", road=RoadSpec(road_class="D", duration_s=1.0)))[1]
    assert d["std"] == body["std"] and d["iso2631"] == body["iso2631"]
    assert d["iso2631"]["seat_z_aw"] != default["iso2631"]["seat_z_aw"]


def test_list_options(capsys):
    from chassiskit.ride.control.options import LqrOptions

    code, out, _ = run(capsys, "ride", "simulate", "--controller", "lqr", "--list-options")
    assert code == 0
    lines = out.strip().splitlines()
    assert lines[0].startswith("lqr options") and lines[1].split()[:4] == ["name", "type", "default", "unit"]
    assert [ln.split()[0] for ln in lines[2:]] == LqrOptions.names()
    assert lines[2].split()[:4] == ["acc_weight", "float", "3", "s^2/m"]
    code, out, _ = run(capsys, "ride", "simulate", "--controller", "passive", "--list-options")
    assert code == 0 and out.strip() == "passive: no options"
    code, _, err = run(capsys, "ride", "simulate", "--controller", "lqrr", "--list-options")
    assert code == 2 and "did you mean 'lqr'" in err and err.count("\n") == 1


def test_design_hierarchical_json_and_mat(capsys, tmp_path):
    from chassiskit.ride.control.hinf import wheel_hop_invariant_bound
    from chassiskit.ride.quartercar import mass_shares
    from chassiskit.vehicle import preset

    strat = "hinf,hinf,hinf,hinf,passive,passive,passive,passive"
    # default (robust): one vertical design serves the four corners; it is verified like any other
    code, out, _ = run(capsys, "ride", "design", "--controller", "hierarchical", "--strategy", strat, "--json")
    assert code == 0
    d = json.loads(out)["controllers"]
    assert [e["name"] for e in d] == ["quarter_car_vertical"] and d[0]["gamma"] > 0
    # the paper-literal designs, one per corner on its static mass share
    code, out, _ = run(capsys, "ride", "design", "--controller", "hierarchical", "--strategy", strat, "--json",
                       "--local-design", "static_mass_share", "--mat", str(tmp_path / "mat"))
    assert code == 0
    d = json.loads(out)["controllers"]
    assert [e["name"] for e in d] == [f"quarter_car_vertical_{i}" for i in range(1, 5)]
    shares = mass_shares(preset("wu2014"))
    for e, m in zip(d, shares):
        p, k = e["plant"], e["controller"]
        assert np.array(p["B"]).shape[1] == p["n_w"] + p["n_u"] and np.array(p["C"]).shape[0] == p["n_z"] + p["n_y"]
        assert np.array(k["B"]).shape[1] == p["n_y"] and np.array(k["C"]).shape[0] == p["n_u"]
        bound, _ = wheel_hop_invariant_bound(m, 40.0, 175500.0, 0.6)  # closed form: no controller beats it
        assert bound <= e["gamma"] < 1.1 * bound
    assert sorted(p.name for p in (tmp_path / "mat").iterdir()) == [f"quarter_car_vertical_{i}.mat" for i in range(1, 5)]
    code, _, err = run(capsys, "ride", "design", "--controller", "lqr")
    assert code == 2 and "no H-infinity design" in err


def test_simulate_at_paper_a_period_uses_the_design_for_it(capsys):
    """Paper A's centralized period (39.52 ms -> 40 ms) on its 0.02 s road: the design made for
    40 ms is stable (the 1 ms design Tustin-discretised at 40 ms is not: spectral radius 1.094,
    tests/ride/test_sampled.py); the same run through the API gives the same numbers."""
    from chassiskit import vehicle
    from chassiskit.ride import road
    from chassiskit.study.case import Case, run_case

    args = ("--road-class", "D", "--duration-s", "3", "--controller", "hinf", "--control-period-s", "0.04",
            "--road-sample-s", "0.02", "--json")
    code, out, _ = run(capsys, "ride", "simulate", *args)
    assert code == 0
    d = json.loads(out)
    assert d["closed_loop_spectral_radius"] < 1.0 and d["control_period_s"] == pytest.approx(0.04)
    car = vehicle.preset("wu2014")
    spec = road.RoadSpec(road_class="D", duration_s=3.0, sample_s=0.02)
    _, body = run_case(Case(car, "hinf", road=spec, control_period_s=0.04))
    assert body["std"]["seat_z_acc"] == pytest.approx(d["std"]["seat_z_acc"], rel=1e-9)
    code, _, err = run(capsys, "ride", "simulate", "--road-class", "D", "--controller", "skyhook", "--design", "sampled")
    assert code == 2 and "--design" in err


def test_simulate_lqr_at_a_long_period_uses_the_sampled_lqr(capsys):
    """``--controller lqr --control-period-s 0.04 --latency-s 0.04``: the gain designed for the
    sampled, delayed loop (its closed loop's radius is the design's, tests/ride/test_sampled_lqr.py);
    ``--design continuous`` applies the continuous gain there: unstable (measured radius 1.008)."""
    from chassiskit import vehicle
    from chassiskit.ride.control.lqr import fullcar_sampled

    args = ("--road-class", "D", "--duration-s", "2", "--controller", "lqr", "--control-period-s", "0.04",
            "--latency-s", "0.04", "--json")
    code, out, _ = run(capsys, "ride", "simulate", *args)
    assert code == 0
    rho = json.loads(out)["closed_loop_spectral_radius"]
    assert rho == pytest.approx(fullcar_sampled(vehicle.preset("wu2014"), 0.04, 0.04).closed_loop_radius, rel=1e-9)
    assert rho < 1.0
    code, out, _ = run(capsys, "ride", "simulate", *args, "--design", "continuous")
    assert code == 0 and json.loads(out)["closed_loop_spectral_radius"] > 1.0


def test_help_loads_no_scipy_numba_or_dask():
    """`chassiskit --help` and `chassiskit ride --help` import only what the command line needs (the
    science libraries load with the command that uses them, NumPy too): measured 0.20 s for --help, 0.6 s
    before; on the AMD EPYC VM of 2026-12-22 0.31-0.35 s with NumPy (over the 0.3 s asked), 0.21-0.23 s without."""
    import subprocess
    import sys

    code = ("import sys; from chassiskit.cli import main; main(['--help']); main(['ride', '--help']); "
            "print('LOADED:' + ' '.join(m for m in ('numpy', 'scipy', 'scipy.signal', 'numba', 'dask', 'matplotlib', 'control') "
            "if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip().splitlines()[-1] == "LOADED:"


def test_help_shows_the_models_defaults_and_units():
    """`ride simulate --help` shows each case default as the model holds it (chassiskit.defaults, read by
    RoadSpec, Case and the force limit) and the units in brackets (rich markup would drop an unescaped
    [km/h]); `ride simulate --help` itself loads no scipy or numba."""
    import subprocess
    import sys

    from chassiskit import defaults
    from chassiskit.ride.metrics import DEFAULT_FORCE_LIMIT_N
    from chassiskit.ride.road import RoadSpec
    from chassiskit.study.case import Case

    spec = RoadSpec()
    assert (spec.speed_kmh, spec.duration_s, spec.dt_s, spec.seed, spec.lateral_class) == (
        defaults.SPEED_KMH, defaults.DURATION_S, defaults.DT_S, defaults.SEED, defaults.LATERAL_CLASS)
    assert Case.defaults()["force_limit"] == DEFAULT_FORCE_LIMIT_N == defaults.FORCE_LIMIT_N == 2000.0
    assert Case.defaults()["latency_s"] == defaults.LATENCY_S
    code = ("import sys; from chassiskit.cli import main; main(['ride', 'simulate', '--help'])\n"
            "print('LOADED:' + ' '.join(m for m in ('scipy', 'numba') if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env={**__import__("os").environ, "COLUMNS": "200"})
    text = " ".join(r.stdout.split())
    assert "Speed [km/h] (default: 60)." in text and "Actuator force limit [N] (default: 2000)." in text
    assert "Time step of a generated road or a profile [s] (default: 0.001)." in text
    assert r.stdout.strip().splitlines()[-1] == "LOADED:"


@pytest.mark.parametrize("flag, value", [("--upper-level", "bogus"), ("--strategy", "hinf,foo"), ("--travel-guard", "bogus")])
def test_a_bad_hierarchical_option_names_its_flag(capsys, flag, value):
    code, _, err = run(capsys, "ride", "simulate", "--controller", "hierarchical", "--road-class", "D", "--duration-s", "0.1",
                       flag, value)
    assert code == 2 and err.strip().count("\n") == 0 and err.startswith(f"chassiskit: error: {flag}:")


@pytest.mark.parametrize("flag, new", [("--upper-level", "printed_equations"), ("--local-design", "static_mass_share")])
def test_the_old_option_value_paper_is_refused_with_its_new_name(capsys, flag, new):
    code, out, err = run(capsys, "ride", "simulate", "--controller", "hierarchical", "--road-class", "D", "--duration-s", "0.1",
                         flag, "paper")
    assert code == 2 and out == "" and err.strip().count("\n") == 0
    assert err.startswith(f"chassiskit: error: {flag}:") and f"'{new}'" in err


def test_ctrl_c_exits_130_with_one_line(capsys, tmp_path, monkeypatch):
    """A KeyboardInterrupt inside a command: status 130 (128 + SIGINT, as a shell reports it), one line."""
    from chassiskit.ride import road

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(road, "generate", interrupted)
    code, out, err = run(capsys, "road", "generate", "--out", str(tmp_path / "r.csv"), "--duration-s", "1")
    assert code == 130 and out == "" and err == "chassiskit: interrupted\n"
    assert list(tmp_path.iterdir()) == []


def test_a_bare_group_prints_its_help_and_exits_2(capsys):
    for group in ([], ["ride"], ["sweep"]):
        code, out, err = run(capsys, *group)
        both = out + err  # the help goes to stdout where typer prints it with rich
        assert code == 2 and both.count("Usage:") == 1 and "Commands" in both, group
    code, out, err = run(capsys, "--no-such-flag")  # a usage error of the group itself: one line
    assert code == 2 and err.count("\n") == 1 and "--no-such-flag" in err


def test_installed_script_and_module_return_the_status(tmp_path):
    """The console script (chassiskit.cli:script) and `python -m chassiskit` exit with main's status."""
    import subprocess
    import sys
    from pathlib import Path

    script = Path(sys.executable).with_name("chassiskit")
    for cmd in ([str(script)], [sys.executable, "-m", "chassiskit"]):
        if not Path(cmd[0]).exists():
            continue
        ok = subprocess.run(cmd + ["--help"], capture_output=True, text=True)
        assert ok.returncode == 0 and "Usage:" in ok.stdout, cmd
        bad = subprocess.run(cmd + ["road", "generate", "--out", str(tmp_path / "r.csv"), "--class", "Z"],
                             capture_output=True, text=True)
        assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "road class" in bad.stderr, (cmd, bad.stderr)


def test_compare_gives_each_scheme_its_own_ecu_cycle_time(capsys):
    """paper A's mechanism: each scheme at the period its own computation takes (rounded up to whole steps)."""
    code, out, err = run(capsys, "ride", "compare", "--duration-s", "0.3", "--ecu-cycle-s", "hinf=0.0035,hierarchical=0.0012",
                         "--json")
    assert code == 0, err
    periods = {k: v["control_period_s"] for k, v in json.loads(out)["schemes"].items()}
    assert periods["hinf"] == pytest.approx(0.004, rel=1e-12) and periods["hierarchical"] == pytest.approx(0.002, rel=1e-12)
    assert periods["passive"] is None


@pytest.mark.parametrize("value, match", [("0.004", "SCHEME=SECONDS"), ("hinf=-1", "SCHEME=SECONDS"),
                                          ("hinf=0.004,hinf=0.002", "given twice"), ("lqr=0.004", "no active scheme")])
def test_compare_ecu_cycle_bad_values_exit_2_with_one_line(capsys, value, match):
    code, out, err = run(capsys, "ride", "compare", "--duration-s", "0.3", "--ecu-cycle-s", value)
    assert code == 2 and out == "" and err.count("\n") == 1 and "--ecu-cycle-s" in err and match in err


@pytest.mark.parametrize("sig, code, word", [("SIGINT", 130, "interrupted"), ("SIGTERM", 143, "terminated")])
def test_a_signal_stops_a_command_with_one_line_and_nothing_written(tmp_path, sig, code, word):
    """SIGINT (Ctrl-C) and SIGTERM: exit 130 / 143, one line, no traceback, no output and no temporary left."""
    import os
    import signal
    import subprocess
    import sys
    import time

    cmd = [sys.executable, "-m", "chassiskit", "ride", "simulate", "--road-class", "D", "--duration-s", "3000",
           "--out", str(tmp_path / "ts.csv"), "--json-out", str(tmp_path / "m.json")]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    time.sleep(2.0)
    p.send_signal(getattr(signal, sig))
    out, err = p.communicate(timeout=120)
    assert p.returncode == code, err
    assert err == f"chassiskit: {word}\n" and out == ""
    assert os.listdir(tmp_path) == []


def test_own_car_fields_and_malformed_values(capsys, tmp_path):
    """`ride fields` prints the generated reference; a malformed per-corner value or several unknown keys
    are one line naming the field, exit 2."""
    from chassiskit.vehicle import field_reference, preset, to_toml

    code, out, _ = run(capsys, "ride", "fields")
    assert code == 0 and out == field_reference()
    base = to_toml(preset("wu2014"))
    p = tmp_path / "car.toml"
    for line, field in (("unsprung_mass = [45, 45, 42]", "unsprung_mass"),
                        ("susp_stiffness_z = { front = 30e3 }", "susp_stiffness_z"),
                        ('tire_stiffness_z = "stiff"', "tire_stiffness_z"),
                        ("cg_to_left_track = [0.7, 0.7, 0.7, 0.7]", "cg_to_left_track")):
        name = line.split(" =")[0]
        text = "\n".join(ln for ln in base.splitlines() if not ln.startswith(name + " ")) + "\n" + line + "\n"
        p.write_text(text)
        code, _, err = run(capsys, "ride", "model", "--vehicle-file", str(p))
        assert code == 2 and len(err.strip().splitlines()) == 1, err
        assert "car.toml" in err and f"field '{field}'" in err, err
    p.write_text(base + "spring_front = 3\ndamper = 1\narb = 2\n")
    code, _, err = run(capsys, "ride", "model", "--vehicle-file", str(p))
    assert code == 2 and len(err.strip().splitlines()) == 1
    for key, meant in (("spring_front", "susp_stiffness_z"), ("damper", "susp_damping_z"),
                       ("arb", "anti_roll_stiffness_front' or 'anti_roll_stiffness_rear")):
        assert f"'{key}' (did you mean '{meant}'?" in err, err
