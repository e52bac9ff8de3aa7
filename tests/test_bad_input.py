"""Bad input, hostile files and contradictory options, class by class, through the CLI.

Each refused case must exit 2 with exactly one stderr line (no traceback, no control
characters from the input) that names the file and line/column or the option, and must leave
the working folder exactly as it was (no output, no temporary file, nothing overwritten).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from chassiskit.cli import main
from chassiskit.ride.road import WHEEL_INPUT_COLUMNS
from chassiskit.vehicle import PRESETS_DIR

HEADER = ",".join(WHEEL_INPUT_COLUMNS)


def road_text(rows: int = 201, dt: float = 0.001) -> str:
    t = np.arange(rows) * dt
    z = 0.01 * np.sin(2 * np.pi * 3 * t)
    lines = [HEADER] + [",".join([f"{ti:.6g}"] + [f"{z[i]:.6g}"] * 4 + ["0"] * 4) for i, ti in enumerate(t)]
    return "\n".join(lines) + "\n"


def snapshot(folder) -> dict:
    """Every entry under ``folder`` (links not followed) with its bytes or link target."""
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = os.path.join(root, name)
            if os.path.islink(p):
                out[p] = ("link", os.readlink(p))
            elif os.path.isfile(p):
                with open(p, "rb") as fh:
                    out[p] = ("file", fh.read())
            else:
                out[p] = ("dir", None)
    return out


def assert_refused(capsys, folder, args, *names, code=2):
    before = snapshot(folder)
    got = main([str(a) for a in args])
    out, err = capsys.readouterr()
    assert got == code, (args, err)
    lines = err.splitlines()
    assert len(lines) == 1 and err.endswith("\n"), err
    assert "Traceback" not in err and all(c.isprintable() for c in lines[0]), err
    for n in names:
        assert str(n) in err, (n, err)
    assert snapshot(folder) == before, "the folder changed"
    return lines[0]


@pytest.fixture
def road(tmp_path):
    p = tmp_path / "road.csv"
    p.write_text(road_text())
    return p


def _mutate(text: str, line: int, col: int, cell: str) -> str:
    rows = text.splitlines()
    f = rows[line - 1].split(",")
    f[col] = cell
    rows[line - 1] = ",".join(f)
    return "\n".join(rows) + "\n"


# (id, file bytes from the valid text, substrings the message must hold)
ROAD_FILES = [
    ("utf16", lambda t: t.encode("utf-16"), ["UTF-16", "line 1"]),
    ("latin1-byte", lambda t: _mutate(t, 5, 2, "0.01").encode().replace(b"0.01", b"0.0\xe91", 1), ["not UTF-8", "line 5"]),
    ("nul-byte", lambda t: (t[:200] + "\x00" + t[200:]).encode(), ["NUL"]),
    ("huge-field", lambda t: _mutate(t, 3, 1, "1" * 200_000).encode(), ["line 3", "characters"]),
    ("huge-field-csv-limit", lambda t: _mutate(t, 3, 1, '"' + "1" * 140_000 + '"').encode(), ["line 3", "characters"]),
    ("height-1e300", lambda t: _mutate(t, 4, 2, "1e300").encode(), ["line 4, column zr_2", "beyond"]),
    ("lateral-200m", lambda t: _mutate(t, 6, 7, "-200").encode(), ["line 6, column yr_3"]),
    ("time-1e300", lambda t: _mutate(t, 202, 0, "1e300").encode(), ["line 202, column t_s"]),
    ("inf", lambda t: _mutate(t, 3, 4, "inf").encode(), ["line 3, column zr_4", "not finite"]),
    ("nan", lambda t: _mutate(t, 3, 4, "nan").encode(), ["line 3, column zr_4"]),
    ("text", lambda t: _mutate(t, 9, 1, "abc").encode(), ["line 9, column zr_1"]),
    # float() takes digit separators and other scripts' digits: 0_0_1 would be 1.0 m, 1_5 15.0 m
    ("digit-separators", lambda t: _mutate(t, 7, 2, "0_0_1").encode(), ["line 7, column zr_2", "'0_0_1'", "plain decimal"]),
    ("digit-separator", lambda t: _mutate(t, 8, 3, "1_5").encode(), ["line 8, column zr_3", "'1_5'"]),
    ("arabic-indic-digits", lambda t: _mutate(t, 5, 1, "\u0661\u0662").encode(), ["line 5, column zr_1", "plain decimal"]),
    ("tiny-step", lambda t: road_text(rows=50, dt=1e-9).encode(), ["column t_s", "below"]),
    ("newline-in-header", lambda t: t.replace("t_s", '"t_s\nX\x1b[31m"', 1).encode(), ["unknown column", "line 1"]),
    ("semicolons", lambda t: t.replace(",", ";").encode(), ["delimiter", "line 1"]),
    ("empty", lambda t: b"", ["empty"]),
]


@pytest.mark.parametrize("make, names", [pytest.param(m, n, id=i) for i, m, n in ROAD_FILES])
def test_road_file_refused(capsys, tmp_path, make, names):
    p = tmp_path / "road.csv"
    p.write_bytes(make(road_text()))
    line = assert_refused(capsys, tmp_path, ["ride", "simulate", "--road", p, "--json-out", tmp_path / "m.json"],
                          str(p), *names)
    assert len(line) <= 400


def test_road_and_steer_readers_agree_on_bom(capsys, tmp_path):
    from chassiskit.csvread import read_text
    from chassiskit.kingpin import read_steer_test
    from chassiskit.ride.road import read_wheel_input

    p = tmp_path / "road.csv"
    p.write_bytes(b"\xef\xbb\xbf" + road_text().encode())
    assert read_wheel_input(p).t.size == 201
    assert read_text(p).startswith("t_s")
    code = main(["kingpin", "synth", "--out", str(tmp_path / "s.csv")])
    assert code == 0
    s = tmp_path / "s.csv"
    s.write_bytes(b"\xef\xbb\xbf" + s.read_bytes())
    assert read_steer_test(s).steer_deg.size == 41
    s.write_bytes(s.read_bytes().decode("utf-8-sig").encode("utf-16"))
    capsys.readouterr()
    assert_refused(capsys, tmp_path, ["kingpin", "solve", s], str(s), "UTF-16")


def test_steer_file_huge_field_and_header_newline(capsys, tmp_path):
    main(["kingpin", "synth", "--out", str(tmp_path / "s.csv")])
    s = tmp_path / "s.csv"
    good = s.read_text()
    rows = good.splitlines()
    rows[3] = "1" * 200_000 + rows[3][rows[3].index(","):]
    s.write_text("\n".join(rows) + "\n")
    capsys.readouterr()
    assert_refused(capsys, tmp_path, ["kingpin", "solve", s], str(s), "line 4", "characters")
    s.write_text('"steer\ndeg",' + good[good.index(",") + 1:])
    assert_refused(capsys, tmp_path, ["kingpin", "solve", s], str(s), "unknown column", "(header)")


def _columns_map(tmp_path):
    p = tmp_path / "map.toml"
    p.write_text('[columns]\nsteer_deg = "Toe"\ncamber_deg = "Toe"\n')
    return p


def _hardpoints():
    return ["--lower-ball-joint", "0,700,100", "--upper-ball-joint", "-20,650,400", "--wheel-centre", "0,760,300"]


# (id, argv after "chassiskit" with {tmp} for the folder, names the message must hold)
OPTIONS = [
    ("dt-above-duration", ["ride", "simulate", "--road-class", "D", "--dt-s", "1", "--duration-s", "0.5",
                           "--json-out", "{tmp}/m.json"], ["--dt-s", "0.5"]),
    ("road-dt-above-duration", ["road", "generate", "--out", "{tmp}/r.csv", "--dt-s", "2", "--duration-s", "1"], ["--dt-s"]),
    ("simulate-negative-seed", ["ride", "simulate", "--road-class", "D", "--seed", "-1", "--json-out", "{tmp}/m.json"],
     ["--seed"]),
    ("road-negative-seed", ["road", "generate", "--out", "{tmp}/r.csv", "--seed", "-3"], ["--seed"]),
    ("synth-negative-seed", ["kingpin", "synth", "--out", "{tmp}/s.csv", "--seed", "-1"], ["--seed"]),
    ("solve-negative-seed", ["kingpin", "solve", "{tmp}/none.csv", "--seed", "-1"], ["--seed"]),
    ("compare-negative-seed", ["ride", "compare", "--seed", "-1"], ["--seed"]),
    ("ecu-and-period", ["ride", "simulate", "--road-class", "D", "--duration-s", "0.5", "--controller", "lqr",
                        "--ecu-cycle-s", "0.002", "--control-period-s", "0.01", "--json-out", "{tmp}/m.json"],
     ["--ecu-cycle-s", "--control-period-s"]),
    ("compare-ecu-and-period", ["ride", "compare", "--ecu-cycle-s", "hinf=0.002,hierarchical=0.002", "--control-period-s", "0.01"],
     ["--ecu-cycle-s", "--control-period-s"]),
    ("ecu-slowdown-retired", ["ride", "simulate", "--road-class", "D", "--ecu-slowdown", "2", "--json-out", "{tmp}/m.json"],
     ["--ecu-slowdown", "--ecu-cycle-s"]),
    ("compare-ecu-slowdown-retired", ["ride", "compare", "--ecu-slowdown", "2"], ["--ecu-slowdown", "--ecu-cycle-s"]),
    ("ecu-cycle-zero", ["ride", "simulate", "--road-class", "D", "--controller", "lqr", "--ecu-cycle-s", "0",
                        "--json-out", "{tmp}/m.json"], ["--ecu-cycle-s", "> 0"]),
    ("law-option-unknown", ["ride", "simulate", "--road-class", "D", "--controller", "lqr", "--law-option",
                            "acc_wieght=10", "--json-out", "{tmp}/m.json"],
     ["--law-option acc_wieght", "did you mean 'acc_weight'"]),
    ("law-option-other-law", ["ride", "simulate", "--road-class", "D", "--controller", "skyhook", "--law-option",
                              "acc_weight=10", "--json-out", "{tmp}/m.json"], ["--law-option acc_weight", "lqr or hinf"]),
    ("law-option-not-a-number", ["ride", "simulate", "--road-class", "D", "--controller", "lqr", "--law-option",
                                 "acc_weight=ten", "--json-out", "{tmp}/m.json"], ["--law-option acc_weight", "number"]),
    ("law-option-out-of-range", ["ride", "simulate", "--road-class", "D", "--controller", "lqr", "--law-option",
                                 "force_scale=0", "--json-out", "{tmp}/m.json"], ["--law-option force_scale", "> 0"]),
    ("law-option-no-equals", ["ride", "simulate", "--road-class", "D", "--controller", "lqr", "--law-option",
                              "acc_weight", "--json-out", "{tmp}/m.json"], ["--law-option", "NAME=VALUE"]),
    ("law-option-twice", ["ride", "simulate", "--road-class", "D", "--controller", "hierarchical", "--strategy", "lqr",
                          "--law-option", "strategy=hinf", "--json-out", "{tmp}/m.json"],
     ["--law-option strategy", "twice"]),
    ("law-option-choice", ["ride", "export-c", "--controller", "lqr", "--law-option", "design=fast", "--out",
                           "{tmp}/c"], ["--law-option design", "auto, sampled, continuous"]),
    ("design-law-option-unknown", ["ride", "design", "--controller", "hinf", "--law-option", "nois=1e-3"],
     ["--law-option nois", "did you mean 'noise'"]),
    ("steer-400", ["kingpin", "synth", "--out", "{tmp}/s.csv", "--steer-max-deg", "400"], ["steer_max_deg", "90"]),
    ("steer-min-400", ["kingpin", "synth", "--out", "{tmp}/s.csv", "--steer-min-deg", "-400"], ["steer_min_deg"]),
    ("steps-1e9", ["kingpin", "synth", "--out", "{tmp}/s.csv", "--steps", "1000000000"], ["steps"]),
    ("hardpoints-and-caster", ["kingpin", "synth", "--out", "{tmp}/s.csv", "--caster-deg", "3", *_hardpoints()],
     ["--caster-deg", "hardpoints"]),
    ("hardpoints-and-pitch", ["kingpin", "synth", "--out", "{tmp}/s.csv", "--pitch-mm-per-deg", "0.1", *_hardpoints()],
     ["--pitch-mm-per-deg"]),
    ("map-two-to-one", ["kingpin", "solve", "{tmp}/none.csv", "--columns", "{map}"], ["map.toml", "steer_deg", "camber_deg"]),
]


@pytest.mark.parametrize("argv, names", [pytest.param(a, n, id=i) for i, a, n in OPTIONS])
def test_option_refused(capsys, tmp_path, argv, names):
    m = _columns_map(tmp_path)
    args = [a.format(tmp=tmp_path, map=m) for a in argv]
    assert_refused(capsys, tmp_path, args, *names)


def test_synth_hardpoints_alone_still_work(capsys, tmp_path):
    assert main(["kingpin", "synth", "--out", str(tmp_path / "s.csv"), *_hardpoints()]) == 0
    assert (tmp_path / "s.csv").stat().st_size > 0


def _outputs(tmp_path, road):
    (tmp_path / "folder").mkdir()
    (tmp_path / "plain.txt").write_text("x")
    os.symlink(tmp_path / "nowhere" / "x.json", tmp_path / "dangling.json")
    sim = ["ride", "simulate", "--road", str(road)]
    return [
        ("json-out-folder", sim + ["--json-out", tmp_path / "folder"], ["--json-out", "folder"]),
        ("out-folder", sim + ["--out", tmp_path / "folder"], ["--out"]),
        ("out-under-a-file", sim + ["--out", tmp_path / "plain.txt" / "ts.csv"], ["--out", "not a folder"]),
        ("dangling-link", sim + ["--json-out", tmp_path / "dangling.json"], ["--json-out", "symbolic link"]),
        ("plot-to-stream", sim + ["--plot", "/dev/stdout"], ["--plot", "stream"]),
        ("plot-no-extension", sim + ["--plot", tmp_path / "fig"], ["--plot", "none"]),
        ("plot-tmp", sim + ["--plot", tmp_path / "fig.tmp"], ["--plot", "'.tmp'"]),
        ("out-is-json-out", sim + ["--out", tmp_path / "a.csv", "--json-out", tmp_path / "a.csv"], ["--json-out", "--out"]),
        ("out-is-input", sim + ["--out", road], ["--out", "--road"]),
        ("json-out-is-input-via-dots", sim + ["--json-out", tmp_path / "folder" / ".." / "road.csv"], ["--road"]),
        ("road-out-is-vehicle", ["road", "generate", "--out", tmp_path / "car.toml", "--vehicle-file", tmp_path / "car.toml"],
         ["--out", "--vehicle-file"]),
        ("road-out-folder", ["road", "generate", "--out", tmp_path / "folder"], ["--out"]),
        ("model-mat-folder", ["ride", "model", "--mat", tmp_path / "folder"], ["--mat"]),
        ("synth-out-folder", ["kingpin", "synth", "--out", tmp_path / "folder"], ["--out"]),
        ("solve-json-out-is-input", ["kingpin", "solve", tmp_path / "s.csv", "--json-out", tmp_path / "s.csv"], ["FILE"]),
        ("solve-plot-unknown", ["kingpin", "solve", tmp_path / "s.csv", "--plot", tmp_path / "f.xyz"], ["--plot"]),
        ("reproduce-plot-none", ["kingpin", "reproduce", "--plot", tmp_path / "f"], ["--plot"]),
    ]


OUTPUT_IDS = [  # the ids of _outputs (which needs the folder to build its paths)
    "json-out-folder", "out-folder", "out-under-a-file", "dangling-link", "plot-to-stream", "plot-no-extension", "plot-tmp",
    "out-is-json-out", "out-is-input", "json-out-is-input-via-dots", "road-out-is-vehicle", "road-out-folder",
    "model-mat-folder", "synth-out-folder", "solve-json-out-is-input", "solve-plot-unknown", "reproduce-plot-none"]


@pytest.mark.parametrize("case", OUTPUT_IDS)
def test_output_refused(capsys, tmp_path, road, case):
    main(["kingpin", "synth", "--out", str(tmp_path / "s.csv")])
    (tmp_path / "car.toml").write_bytes((PRESETS_DIR / "wu2014.toml").read_bytes())
    capsys.readouterr()
    table = {i: (a, n) for i, a, n in _outputs(tmp_path, road)}
    args, names = table[case]
    assert_refused(capsys, tmp_path, args, *names)


# (id, vehicle TOML text, names)
VEHICLES = [
    ("newline-key", '"sprung\\nmass\\u001b[2J" = 1\n', ["car.toml"]),
    ("100k-string", 'sprung_mass = "' + "x" * 100_000 + '"\n', ["car.toml", "sprung_mass"]),
    ("not-toml", "= = =\n", ["car.toml"]),
    ("latin1", None, ["car.toml"]),
    ("int-400-digits", (PRESETS_DIR / "wu2014.toml").read_text().replace("sprung_mass = 730.0", "sprung_mass = " + "1" * 400),
     ["car.toml", "sprung_mass", "1e308"]),
    ("int-5000-digits", "sprung_mass = " + "1" * 5000 + "\n", ["car.toml", "4300 digits"]),
]


@pytest.mark.parametrize("text, names", [pytest.param(t, n, id=i) for i, t, n in VEHICLES])
def test_vehicle_file_message_one_short_line(capsys, tmp_path, text, names):
    p = tmp_path / "car.toml"
    if text is None:
        p.write_bytes(b"sprung_mass = 1\xe9\n")
    else:
        p.write_text(text)
    line = assert_refused(capsys, tmp_path, ["ride", "model", "--vehicle-file", p, "--json"], *names)
    assert len(line) <= 400


def _noise_test(path, seed=1, n=41):
    from chassiskit.kingpin.data import CANONICAL_COLUMNS

    rng = np.random.default_rng(seed)
    cols = {c: rng.normal(0.0, 10.0, n) for c in CANONICAL_COLUMNS}
    cols["steer_deg"] = np.linspace(-20.0, 20.0, n)
    cols["loaded_radius_mm"] = 300.0 + rng.normal(0.0, 1.0, n)
    rows = [",".join(f"{cols[c][i]:.6g}" for c in CANONICAL_COLUMNS) for i in range(n)]
    path.write_text(",".join(CANONICAL_COLUMNS) + "\n" + "\n".join(rows) + "\n")
    return path


@pytest.mark.parametrize("method", ["axis", "symmetric_difference", "virtual"])
def test_kingpin_on_noise_refused_unless_forced(capsys, tmp_path, method):
    f = _noise_test(tmp_path / "noise.csv")
    line = assert_refused(capsys, tmp_path, ["kingpin", "solve", f, "--method", method, "--bootstrap", "0",
                                             "--json-out", tmp_path / "r.json"], str(f), "mm RMS", "--force", code=1)
    assert line.startswith("chassiskit: failed:")
    assert main(["kingpin", "solve", str(f), "--method", method, "--bootstrap", "0", "--force", "--json"]) == 0
    assert "solved anyway" in capsys.readouterr().out


def test_temporary_left_by_a_killed_command_is_removed(capsys, tmp_path):
    import subprocess
    import sys

    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()  # its pid is free now: a command killed with SIGKILL
    stale = tmp_path / f".s.csv.{p.pid}.abcd_123.csv"
    stale.write_bytes(b"x" * 1000)
    alive = tmp_path / f".s.csv.{os.getpid()}.abcd_456.csv"  # a running command's: kept
    alive.write_bytes(b"y")
    other = tmp_path / ".notes.1.abcd_123.csv"  # another output's name: kept
    other.write_bytes(b"z")
    assert main(["kingpin", "synth", "--out", str(tmp_path / "s.csv")]) == 0
    assert not stale.exists() and alive.exists() and other.exists()
    assert sorted(q.name for q in tmp_path.iterdir()) == sorted([alive.name, other.name, "s.csv"])


def test_error_line_of_a_multiline_library_message(capsys, monkeypatch):
    """A library's multi-line message (SLICOT's were 6 lines) and a 100 KB one print as one short line."""
    from chassiskit.cli import MAX_LINE, one_line
    from chassiskit.errors import SynthesisError

    text = one_line("SB10AD: info = 5\n  The X-Riccati equation\n\twas not solved\x1b[0m" + "x" * 100_000 + "END")
    assert text.isprintable() and len(text) <= MAX_LINE and text.endswith("END") and "\\n" in text

    def fail(*args, **kwargs):
        raise SynthesisError("line one\nline two\nline three")

    monkeypatch.setattr("chassiskit.cli.ride.resolve_vehicle", fail)
    assert main(["ride", "model", "--json"]) == 1
    err = capsys.readouterr().err
    assert err == "chassiskit: failed: line one\\nline two\\nline three\n"


def test_outputs_to_streams_and_through_links(tmp_path):
    """A stream is written directly once the output is complete (/dev/stdout, /dev/null, a FIFO), and a
    link to a file writes the file and keeps the link. Renaming onto /dev/stdout replaced the device
    link itself with a regular file (as root), so these were refused or broke the machine's /dev."""
    import subprocess
    import sys
    import threading

    base = [sys.executable, "-m", "chassiskit", "ride", "simulate", "--road-class", "D", "--duration-s", "0.1"]
    was_link = os.path.islink("/dev/stdout")
    r = subprocess.run(base + ["--json-out", "/dev/stdout"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout[r.stdout.index("{"):r.stdout.rindex("}") + 1])["controller"] == "passive"
    assert os.path.islink("/dev/stdout") == was_link
    assert subprocess.run(base + ["--json-out", "/dev/null"], capture_output=True).returncode == 0
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    assert subprocess.run(base + ["--json-out", str(fifo)], capture_output=True).returncode == 0
    reader.join(timeout=60)
    assert json.loads(got[0])["duration_s"] == pytest.approx(0.1)
    target = tmp_path / "target.json"
    target.write_text("old")
    (tmp_path / "link.json").symlink_to(target)
    assert subprocess.run(base + ["--json-out", str(tmp_path / "link.json")], capture_output=True).returncode == 0
    assert (tmp_path / "link.json").is_symlink() and json.loads(target.read_text())["controller"] == "passive"


def test_a_regular_file_under_dev_is_a_file_not_a_stream(tmp_path):
    """/dev/shm holds regular files: a second write replaces the first (a stream would get both)."""
    from chassiskit.files import is_stream, write_json

    if not os.path.isdir("/dev/shm") or not os.access("/dev/shm", os.W_OK):
        pytest.skip("no writable /dev/shm here")
    p = f"/dev/shm/chassiskit-test-{os.getpid()}.json"
    try:
        write_json({"a": 1}, p)
        write_json({"b": 2}, p)
        assert not is_stream(p) and json.loads(Path(p).read_text()) == {"b": 2}
    finally:
        if os.path.exists(p):
            os.remove(p)


def test_a_link_into_a_folder_named_fd_is_a_file(tmp_path):
    """Only a link through /proc/ or /dev/fd/ counts as a stream, not any path containing '/fd/'."""
    from chassiskit.files import is_stream

    (tmp_path / "fd").mkdir()
    (tmp_path / "fd" / "t.json").write_text("x")
    (tmp_path / "l.json").symlink_to(tmp_path / "fd" / "t.json")
    assert not is_stream(tmp_path / "l.json")


@pytest.mark.parametrize("kind", ["spec", "vehicle"])
def test_toml_nested_thousands_deep_is_one_line(capsys, tmp_path, kind):
    """A RecursionError in the TOML parser was an internal error; nesting beyond 32 levels is refused, naming the file."""
    p = tmp_path / f"{kind}.toml"
    p.write_text("x = " + "[" * 3000 + "]" * 3000 + "\n")
    args = (["sweep", p, "--out", tmp_path / "out"] if kind == "spec" else
            ["ride", "simulate", "--vehicle-file", p, "--road-class", "D", "--duration-s", "0.1", "--json-out", tmp_path / "m.json"])
    assert_refused(capsys, tmp_path, args, str(p), "nested deeper than 32")


def test_a_spec_that_is_a_fifo_is_refused_not_waited_for(capsys, tmp_path):
    import os
    import signal

    fifo = tmp_path / "spec.toml"
    os.mkfifo(fifo)
    signal.signal(signal.SIGALRM, lambda *a: (_ for _ in ()).throw(TimeoutError("the command waited on the FIFO")))
    signal.alarm(10)
    try:
        assert_refused(capsys, tmp_path, ["sweep", fifo, "--out", tmp_path / "out"], str(fifo), "not a file")
    finally:
        signal.alarm(0)


def test_a_spec_with_a_byte_order_mark_is_read_as_the_csvs_are(capsys, tmp_path):
    from chassiskit.study.sweep import load_spec

    p = tmp_path / "spec.toml"
    p.write_bytes("\ufeffduration_s = 1\n[grid]\nseed = [1, 2]\n".encode("utf-8"))
    spec = load_spec(p)
    assert len(spec.cases()) == 2 and not spec.text.startswith("\ufeff")


@pytest.mark.parametrize("flag, value", [("--dt-s", "0.0005"), ("--duration-s", "5"), ("--speed-kmh", "90"), ("--seed", "3"),
                                         ("--lateral-class", "B"), ("--road-sample-s", "0.02"), ("--track-coherence", "0.5")])
def test_generated_road_flags_with_a_road_file_are_refused_not_ignored(capsys, tmp_path, road, flag, value):
    assert_refused(capsys, tmp_path, ["ride", "simulate", "--road", road, flag, value, "--json-out", tmp_path / "m.json"],
                   f"{flag} with --road", "generated road")


@pytest.fixture
def profile(tmp_path):
    p = tmp_path / "profile.csv"
    d = np.arange(0.0, 60.0, 0.05)
    p.write_text("distance_m,z_m\n" + "".join(f"{x:.2f},{0.01 * np.sin(x):.6f}\n" for x in d))
    return p


@pytest.mark.parametrize("extra, names", [
    (["--speed-kmh", "50", "--duration-s", "5"], ["--duration-s with --road-profile", "length"]),
    (["--speed-kmh", "50", "--seed", "3"], ["--seed with --road-profile"]),
    (["--speed-kmh", "50", "--track-coherence", "0.5"], ["--track-coherence with --road-profile"]),
    (["--speed-kmh", "50", "--road-sample-s", "0.02"], ["--road-sample-s with --road-profile"]),
    ([], ["--road-profile", "--speed-kmh"]),
    (["--speed-kmh", "0"], ["--speed-kmh", "positive"]),
    (["--speed-kmh", "50", "--dt-s", "-1"], ["--dt-s", "positive"]),
    (["--speed-kmh", "50", "--road-class", "D"], ["exactly one of --road FILE, --road-profile FILE or --road-class"]),
])
def test_road_profile_flags_that_cannot_apply_are_refused(capsys, tmp_path, profile, extra, names):
    assert_refused(capsys, tmp_path, ["ride", "simulate", "--road-profile", profile, *extra, "--json-out", tmp_path / "m.json"],
                   *names)


@pytest.mark.parametrize("text, names", [
    ("distance_m,z_m\n0,0\n10,0.01\n5,0\n", ["line 4, column distance_m", "not increasing"]),
    ("distance_m,z_m\n0,0\n2,0.01\n", ["2 m long", "wheelbase"]),
    ("distance_m,z_m\n0,0\n10,1.2\n", ["line 3, column z_m", "beyond"]),
    ("distance_m,z_m\n0,0\n10,0\x00\n", ["line 3", "NUL"]),
])
def test_road_profile_files_refused(capsys, tmp_path, text, names):
    p = tmp_path / "p.csv"
    p.write_text(text)
    for cmd in (["ride", "simulate", "--road-profile", p, "--speed-kmh", "50", "--json-out", tmp_path / "m.json"],
                ["road", "from-profile", p, "--speed-kmh", "50", "--out", tmp_path / "w.csv"]):
        assert_refused(capsys, tmp_path, cmd, str(p), *names)


def test_a_road_clock_near_1e8_s_is_uniform_to_its_resolution(capsys, tmp_path):
    """A road whose times run from 1e8 s in 1 ms steps (written exactly, ``100000000.001``; held as doubles
    to 1.5e-8 s) is accepted with a 1 ms step, and gives the metrics of the same road from t = 0 (the mean
    step's error is the resolution over the duration, 7.5e-8 relative here); a step of 2 ms among them is
    still refused."""
    base = road_text().splitlines()
    late = [base[0]] + [f"{1e8 + k / 1000:.3f}," + line.split(",", 1)[1] for k, line in enumerate(base[1:])]
    bodies = []
    for name, lines in (("early.csv", base), ("late.csv", late)):
        p = tmp_path / name
        p.write_text("\n".join(lines) + "\n")
        out = tmp_path / f"{name}.json"
        assert main(["ride", "simulate", "--road", str(p), "--json-out", str(out)]) == 0, capsys.readouterr().err
        bodies.append(json.loads(out.read_text()))
    early, late_body = bodies
    assert late_body["dt_s"] == pytest.approx(0.001, rel=1e-6) and late_body["duration_s"] == pytest.approx(0.2, rel=1e-6)
    for k, v in early["std"].items():
        assert late_body["std"][k] == pytest.approx(v, rel=1e-5, abs=1e-15), k
    gap = [late[0]] + late[1:100] + [f"{1e8 + 0.1 + k / 1000:.3f}," + line.split(",", 1)[1] for k, line in enumerate(base[101:])]
    bad = tmp_path / "gap.csv"
    bad.write_text("\n".join(gap) + "\n")
    assert_refused(capsys, tmp_path, ["ride", "simulate", "--road", bad, "--json-out", tmp_path / "m.json"],
                   "line 101, column t_s", "not uniform")


def test_a_two_row_road_says_its_metrics_mean_nothing(capsys, tmp_path):
    """Two rows (one step of 1 ms) run, and both the table and the JSON say that two samples are too few
    for a standard deviation (the metrics are not given as if they meant something)."""
    p = tmp_path / "two.csv"
    p.write_text("\n".join(road_text().splitlines()[:3]) + "\n")
    out = tmp_path / "m.json"
    assert main(["ride", "simulate", "--road", str(p)]) == 0
    assert "warning: the record has 2 samples, too few for meaningful standard deviations" in capsys.readouterr().out
    assert main(["ride", "simulate", "--road", str(p), "--json-out", str(out)]) == 0
    assert any("2 samples" in w for w in json.loads(out.read_text())["warnings"])


def test_an_output_that_becomes_a_folder_mid_run_leaves_no_other_output(capsys, tmp_path, monkeypatch):
    """``--out`` turned into a folder while the run went on: exit 2 naming it, and neither the JSON nor the
    plot (written to temporaries meanwhile) is left: all outputs or none."""
    from chassiskit.study import case as case_module

    real = case_module.run_case

    def run_then_plant_a_folder(case, **kwargs):
        out = real(case, **kwargs)
        (tmp_path / "ts.csv").mkdir()
        return out

    monkeypatch.setattr(case_module, "run_case", run_then_plant_a_folder)
    (tmp_path / "elsewhere").mkdir()  # the snapshot's folder: the outputs' own changes by the planted folder
    line = assert_refused(capsys, tmp_path / "elsewhere", ["ride", "simulate", "--road-class", "D", "--duration-s", "0.2",
                                             "--out", tmp_path / "ts.csv", "--json-out", tmp_path / "m.json",
                                             "--plot", tmp_path / "p.png"], "ts.csv", "is a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["elsewhere", "ts.csv"] and not any((tmp_path / "ts.csv").iterdir())
    assert "nothing was written" in line


def test_a_full_disk_is_named_with_the_output_and_nothing_is_left(capsys, tmp_path, monkeypatch):
    import errno

    import pandas as pd

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(pd.DataFrame, "to_csv", full)
    assert_refused(capsys, tmp_path, ["ride", "simulate", "--road-class", "D", "--duration-s", "0.2",
                                      "--out", tmp_path / "ts.csv", "--json-out", tmp_path / "m.json"],
                   "ts.csv", "No space left on device")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("entry", ["summary.json", "report.html", "figures"])
def test_reproduce_into_a_folder_that_cannot_take_its_outputs_is_refused_before_any_work(capsys, tmp_path, entry):
    import time

    out = tmp_path / "out"
    out.mkdir()
    (out / "report.html").write_text("an old report\n") if entry != "report.html" else None
    (out / entry).mkdir() if entry != "figures" else (out / entry).write_text("not a folder\n")
    t0 = time.perf_counter()
    assert_refused(capsys, tmp_path, ["reproduce", "--quick", "--out", out], entry)
    assert time.perf_counter() - t0 < 5.0


def test_a_design_that_slicot_cannot_make_is_one_line_naming_the_law_and_period(capsys, tmp_path):
    """``lqr --control-period-s 5``: SLICOT's multi-line SlycotArithmeticError was an internal error."""
    assert_refused(capsys, tmp_path, ["ride", "simulate", "--controller", "lqr", "--control-period-s", "5",
                                      "--road-class", "D", "--duration-s", "10", "--json-out", tmp_path / "m.json"],
                   "sampled LQR (5000 ms", "Riccati", code=1)


@pytest.mark.parametrize("latency", ["0.00037", "0.0015"])
def test_a_latency_that_is_not_whole_steps_is_refused_not_rounded(capsys, tmp_path, latency):
    """0.00037 s ran as 0 and 0.0015 s as 0.002 s at a 1 ms step, without a word."""
    assert_refused(capsys, tmp_path, ["ride", "simulate", "--controller", "skyhook", "--road-class", "D", "--duration-s", "0.2",
                                      "--latency-s", latency, "--json-out", tmp_path / "m.json"],
                   "--latency-s", "whole number of time steps")


def test_a_speed_beyond_any_road_vehicle_is_refused_at_once(tmp_path, capsys, monkeypatch):
    # --speed-kmh 1e12 asked for a road 3e11 km long: "internal error: MemoryError ... 5.72 TiB"
    monkeypatch.chdir(tmp_path)
    line = assert_refused(capsys, tmp_path, ["ride", "simulate", "--road-class", "C", "--speed-kmh", "1e12",
                                             "--out", tmp_path / "s.csv"], "--speed-kmh", "600 km/h")
    assert "1e+12 km/h" in line
    assert main(["ride", "simulate", "--road-class", "C", "--speed-kmh", "250", "--duration-s", "0.5", "--json"]) == 0
