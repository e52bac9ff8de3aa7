"""The command line and the files (references: the forward model; the bad inputs listed in docs/kingpin.md)."""

import json
from pathlib import Path

import numpy as np
import pytest

from chassiskit.cli import main
from chassiskit.kingpin import AxisGeometry, RESULT_KEYS, read_steer_test, solve, synthesize, write_steer_test
from chassiskit.kingpin.io import format_csv, load_column_map

DATA = Path(__file__).parent / "data"
GOOD = dict(caster_deg=6.0, kpi_deg=12.0, scrub_radius_mm=15.0, caster_trail_mm=20.0, loaded_radius_mm=300.0)
HEADER = "steer_deg,camber_deg,spin_deg,wc_x_mm,wc_y_mm,wc_z_mm,contact_x_mm,contact_y_mm,loaded_radius_mm"


@pytest.fixture
def good_csv(tmp_path):
    p = tmp_path / "good.csv"
    write_steer_test(synthesize(AxisGeometry.from_parameters(**GOOD), np.linspace(-20, 20, 21)), p)
    return p


def _run(capsys, *argv):
    code = main(["kingpin", *map(str, argv)])
    out, err = capsys.readouterr()
    return code, out, err


def _lines(tmp_path, good_csv, edit):
    lines = good_csv.read_text().splitlines()
    lines = edit(lines)
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(lines) + ("\n" if lines else ""))
    return p


def _set_cell(lines, row, col, value):
    fields = lines[row].split(",")
    fields[col] = value
    lines[row] = ",".join(fields)
    return lines


BAD = {
    # name: (edit of the good file's lines, words the one-line message must contain)
    "empty file": (lambda L: [], ["empty file"]),
    "header only": (lambda L: L[:1], ["no data rows"]),
    "missing column": (lambda L: [",".join(x.split(",")[:-1]) for x in L], ["missing column", "loaded_radius_mm"]),
    "unknown column": (lambda L: [L[0].replace("spin_deg", "wheel_rot")] + L[1:], ["unknown column", "wheel_rot",
                                                                                   "spin_deg"]),
    "NaN in a cell": (lambda L: _set_cell(L, 4, 1, "nan"), ["row 4", "line 5", "camber_deg", "nan"]),
    "text in a cell": (lambda L: _set_cell(L, 7, 3, "abc"), ["row 7", "line 8", "wc_x_mm", "abc"]),
    "empty cell": (lambda L: _set_cell(L, 2, 8, ""), ["row 2", "loaded_radius_mm", "empty cell"]),
    "ragged row": (lambda L: L[:5] + [L[5] + ",1.0"] + L[6:], ["row 5", "line 6", "10 field", "header has 9"]),
    "wrong delimiter": (lambda L: [x.replace(",", ";") for x in L], ["one column", "';'"]),
    "non-positive radius": (lambda L: _set_cell(L, 3, 8, "-2.5"), ["row 3", "loaded_radius_mm", "> 0"]),
    "one-sided sweep": (lambda L: [L[0]] + [x for x in L[1:] if float(x.split(",")[0]) >= 0],
                        ["one-sided", "steer_deg"]),
    "does not move": (lambda L: [L[0]] + [_set_cell([x], 0, 0, "0.1")[0] for x in L[1:]],
                      ["does not move", "steer_deg"]),
    "degrees given in radians": (lambda L: _set_cell(L, 6, 0, "91"), ["row 6", "steer_deg", "outside"]),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_input_exits_2_with_one_line(name, tmp_path, good_csv, capsys):
    edit, words = BAD[name]
    p = _lines(tmp_path, good_csv, edit)
    for method in ("axis", "symmetric_difference", "virtual"):
        code, out, err = _run(capsys, "solve", p, "--method", method)
        assert code == 2, (name, err)
        assert err.count("\n") == 1 and err.startswith("chassiskit: error: "), err
        assert str(p) in err
        for w in words:
            assert w in err, (name, w, err)
        assert out == ""


def test_missing_file(tmp_path, capsys):
    code, out, err = _run(capsys, "solve", tmp_path / "nope.csv")
    assert code == 2 and err.count("\n") == 1 and "nope.csv: no such file" in err


@pytest.mark.parametrize("argv, words", [
    (["--method", "magic"], ["unknown method", "magic"]),
    (["--method", "paper"], ["'paper' is now called 'symmetric_difference'"]),
    (["--side", "middle"], ["unknown side", "middle"]),
    (["--columns", "missing_map.toml"], ["missing_map.toml", "no such file"]),
    (["--window-deg", "60", "--method", "virtual"], ["window"]),
])
def test_bad_options(argv, words, good_csv, capsys, tmp_path):
    code, out, err = _run(capsys, "solve", good_csv, *[a.replace("missing_map.toml", str(tmp_path / a)) for a in argv])
    assert code == 2 and err.count("\n") == 1, err
    for w in words:
        assert w in err


@pytest.mark.parametrize("toml, words", [
    ('[columns]\nsteer = "Steer"\n', ["unknown canonical column", "steer_deg"]),
    ('[columns]\nsteer_deg = { name = "Steer", unit = "mm" }\n', ["[columns.steer_deg]", "unit 'mm'"]),
    ('[columns]\nwc_x_mm = { name = "X", sign = 2 }\n', ["[columns.wc_x_mm]", "sign"]),
    ('delimeter = ";"\n', ["unknown key", "delimiter"]),
    ('[columns\n', ["map.toml, line 1: not valid TOML"]),
    ('[columns]\nsteer_deg = { name = "No Such Channel" }\n', ["missing column 'No Such Channel'", "steer_deg"]),
])
def test_bad_column_map(toml, words, tmp_path, good_csv, capsys):
    m = tmp_path / "map.toml"
    m.write_text(toml)
    code, out, err = _run(capsys, "solve", good_csv, "--columns", m)
    assert code == 2 and err.count("\n") == 1, err
    for w in words:
        assert w in err, (w, err)


def test_rig_export_through_a_column_map(capsys):
    # data/README.md: the export was written from this geometry by the forward model
    geom = AxisGeometry.from_parameters(caster_deg=4.2, kpi_deg=11.5, scrub_radius_mm=21.0, caster_trail_mm=17.5,
                                        loaded_radius_mm=305.0, static_camber_deg=-0.6)
    t = read_steer_test(DATA / "rig_export_example.csv", DATA / "rig_export_example_map.toml")
    np.testing.assert_allclose(t.steer_deg, np.linspace(-15, 15, 13), atol=1e-9)
    assert t.lines[0] == 5 and t.rows[0] == 1
    code, out, err = _run(capsys, "solve", DATA / "rig_export_example.csv", "--columns",
                          DATA / "rig_export_example_map.toml", "--json", "--bootstrap", "0")
    assert code == 0, err
    d = json.loads(out)
    for k, v in geom.parameters().items():
        if k in RESULT_KEYS:
            np.testing.assert_allclose(d[k], v, atol=1e-8, err_msg=k)
    m = load_column_map(DATA / "rig_export_example_map.toml")
    assert m.delimiter == ";" and m.skip_rows == 3 and m.columns["steer_deg"].factor == pytest.approx(-180 / np.pi)


def test_json_schema_and_values(good_csv, capsys):
    code, out, err = _run(capsys, "solve", good_csv, "--json", "--bootstrap", "50")
    assert code == 0, err
    d = json.loads(out)
    required = {"method", "side", "residual_rms_mm", "ci95", *RESULT_KEYS}
    assert required <= set(d)
    assert set(d["ci95"]) == set(RESULT_KEYS) and all(len(v) == 2 for v in d["ci95"].values())
    truth = AxisGeometry.from_parameters(**GOOD).parameters()
    for k in RESULT_KEYS:
        np.testing.assert_allclose(d[k], truth[k], atol=1e-8, err_msg=k)
    code, out, err = _run(capsys, "solve", good_csv, "--json", "--method", "virtual", "--bootstrap", "0",
                          "--window-deg", "12")
    d = json.loads(out)
    assert d["method"] == "virtual" and {"steer_deg", *RESULT_KEYS} <= set(d["vs_steer"][0])
    code, out, err = _run(capsys, "solve", good_csv, "--method", "symmetric_difference")
    assert code == 0 and "scrub_radius_mm" in out and "95% interval" in out


@pytest.mark.parametrize("side", ["left", "right"])
def test_synth_then_solve_round_trip(side, tmp_path, capsys):
    p = tmp_path / f"{side}.csv"
    code, out, err = _run(capsys, "synth", "--out", p, "--caster-deg", 3.5, "--kpi-deg", 9.0, "--scrub-mm", -8.0,
                          "--trail-mm", 31.0, "--loaded-radius-mm", 330.0, "--static-camber-deg", -1.0,
                          "--steer-max-deg", 28, "--steps", 29, "--side", side)
    assert code == 0 and out == "", err
    t = read_steer_test(p)
    if side == "right":  # the file is in the vehicle frame: a right wheel's contact swings the other way
        assert np.sign(t.contact_y_mm[-1]) != np.sign(read_steer_test(p).mirrored().contact_y_mm[-1])
    code, out, err = _run(capsys, "solve", p, "--side", side, "--json", "--bootstrap", "0")
    d = json.loads(out)
    truth = AxisGeometry.from_parameters(3.5, 9.0, -8.0, 31.0, 330.0, -1.0).parameters()
    for k in RESULT_KEYS:
        np.testing.assert_allclose(d[k], truth[k], atol=1e-8, err_msg=k)


def test_synth_from_hardpoints(tmp_path, capsys):
    # independent computation: the axis through the two ball joints, C0 below the wheel centre
    lbj, ubj, wc = np.array([10.0, 700.0, 120.0]), np.array([-25.0, 620.0, 480.0]), np.array([0.0, 760.0, 300.0])
    p = tmp_path / "hp.csv"
    code, out, err = _run(capsys, "synth", "--out", p, "--lower-ball-joint", "10,700,120", "--upper-ball-joint",
                          "-25,620,480", "--wheel-centre", "0,760,300", "--loaded-radius-mm", 300)
    assert code == 0, err
    d = json.loads(_run(capsys, "solve", p, "--json", "--bootstrap", "0")[1])
    axis = ubj - lbj
    np.testing.assert_allclose(d["caster_deg"], np.degrees(np.arctan2(-axis[0], axis[2])), atol=1e-8)
    np.testing.assert_allclose(d["kpi_deg"], np.degrees(np.arctan2(-axis[1], axis[2])), atol=1e-8)
    g = lbj + (0.0 - lbj[2]) / axis[2] * axis  # ground point (C0 is at z = 0, y = 760)
    np.testing.assert_allclose(d["scrub_radius_mm"], 760.0 - g[1], atol=1e-8)
    np.testing.assert_allclose(d["caster_trail_mm"], g[0] - 0.0, atol=1e-8)


@pytest.mark.parametrize("argv, words", [
    (["--lower-ball-joint", "1,2,3"], ["--lower-ball-joint", "--wheel-centre"]),
    (["--lower-ball-joint", "1,2", "--upper-ball-joint", "1,2,3", "--wheel-centre", "1,2,3"], ["three numbers"]),
    (["--loaded-radius-mm", "-5"], ["loaded_radius_mm", "> 0"]),
    (["--sweep", "zigzag"], ["unknown sweep"]),
    (["--axis-rate", "caster_deg"], ["KEY=VALUE"]),
    (["--axis-rate", "camber_deg=0.1"], ["unknown rate"]),
])
def test_synth_bad_options(argv, words, tmp_path, capsys):
    out_path = tmp_path / "x.csv"
    code, out, err = _run(capsys, "synth", "--out", out_path, *argv)
    assert code == 2 and err.count("\n") == 1, err
    for w in words:
        assert w in err, (w, err)
    assert not out_path.exists()


def test_plot_is_written_and_atomic(good_csv, tmp_path, capsys):
    png = tmp_path / "fig.png"
    code, out, err = _run(capsys, "solve", good_csv, "--plot", png, "--bootstrap", "0")
    assert code == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    png2 = tmp_path / "fig2.png"
    code, out, err = _run(capsys, "solve", tmp_path / "missing.csv", "--plot", png2)
    assert code == 2 and not png2.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".fig")]


def test_up_down_sweeps_are_reported(tmp_path, capsys):
    # forward model with a 2 mm inboard shift of the axis on the down sweep: the split must find it
    p = tmp_path / "hyst.csv"
    code, out, err = _run(capsys, "synth", "--out", p, "--sweep", "updown", "--hysteresis-mm", 2.0, "--steps", 21)
    assert code == 0, err
    d = json.loads(_run(capsys, "solve", p, "--json", "--bootstrap", "0")[1])
    sw = d["sweeps"]
    kpi = np.radians(sw["up"]["kpi_deg"])
    np.testing.assert_allclose(sw["down_minus_up"]["scrub_radius_mm"], 2.0, atol=1e-8)
    np.testing.assert_allclose(sw["down_minus_up"]["kingpin_offset_wc_horizontal_mm"], 2.0, atol=1e-8)
    np.testing.assert_allclose(sw["down_minus_up"]["kingpin_offset_wc_mm"], 2.0 * np.cos(kpi), atol=1e-8)
    np.testing.assert_allclose(sw["down_minus_up"]["caster_deg"], 0.0, atol=1e-8)
    up = AxisGeometry.from_parameters(5.06, 12.68, 16.30, 13.26, 300.0).parameters()
    for k in RESULT_KEYS:
        np.testing.assert_allclose(sw["up"][k], up[k], atol=1e-8, err_msg=k)
    # the combined fit sits between the two
    assert sw["up"]["scrub_radius_mm"] < d["scrub_radius_mm"] < sw["down"]["scrub_radius_mm"]
    code, out, err = _run(capsys, "solve", p, "--bootstrap", "0")
    assert " up " in out and " down" in out


def test_unordered_rows_are_one_sweep(tmp_path):
    t = synthesize(AxisGeometry.from_parameters(**GOOD), np.random.default_rng(0).permutation(np.linspace(-20, 20, 41)))
    assert solve(t, n_boot=0).sweeps is None


def test_large_file_fast_reader_equals_checking_reader(tmp_path):
    t = synthesize(AxisGeometry.from_parameters(**GOOD), np.linspace(-20, 20, 2500), noise_deg=0.01, seed=1)
    p = tmp_path / "big.csv"
    write_steer_test(t, p)
    fast = read_steer_test(p)
    np.testing.assert_allclose(fast.camber_deg, t.camber_deg, rtol=1e-14)
    assert fast.lines[-1] == 2501
    lines = p.read_text().splitlines()
    lines[1700] = lines[1700].replace(",", ",x", 1)  # text in row 1700, column camber_deg
    p.write_text("\n".join(lines) + "\n")
    from chassiskit.errors import InputError

    with pytest.raises(InputError, match=r"row 1700 \(line 1701\), column camber_deg"):
        read_steer_test(p)


def test_csv_round_trip_precision():
    t = synthesize(AxisGeometry.from_parameters(**GOOD), np.linspace(-20, 20, 7), noise_deg=0.01, seed=2)
    from chassiskit.kingpin.io import parse_steer_test

    back = parse_steer_test(format_csv(t))
    for c in t.columns():
        np.testing.assert_allclose(getattr(back, c), getattr(t, c), rtol=1e-14, atol=1e-12)


def test_reproduce_command(capsys):
    code, out, err = _run(capsys, "reproduce", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert [r["parameter"] for r in d["table2"]] == ["caster_deg", "kpi_deg", "kingpin_offset_wc_mm",
                                                     "caster_offset_wc_mm", "scrub_radius_mm", "caster_trail_mm"]
    assert "not published" in d["notes"][0]


@pytest.mark.parametrize("variant", ["crlf_bom", "trailing_delimiter", "quoted_header", "blank_lines", "shuffled_columns"])
def test_tolerated_file_variants(variant, tmp_path, good_csv):
    lines = good_csv.read_text().splitlines()
    if variant == "crlf_bom":
        text = "\ufeff" + "\r\n".join(lines) + "\r\n\r\n"
    elif variant == "trailing_delimiter":
        text = "\n".join(x + "," for x in lines) + "\n"
    elif variant == "quoted_header":
        text = ", ".join(f'"{h}"' for h in lines[0].split(",")) + "\n" + "\n".join(lines[1:]) + "\n"
    elif variant == "blank_lines":
        text = "\n\n" + lines[0] + "\n" + "\n\n".join(lines[1:]) + "\n\n"
    else:
        order = [8, 0, 3, 1, 2, 7, 4, 6, 5]
        text = "\n".join(",".join(x.split(",")[j] for j in order) for x in lines) + "\n"
    p = tmp_path / "v.csv"
    p.write_text(text, encoding="utf-8", newline="")
    got = read_steer_test(p)
    ref = read_steer_test(good_csv)
    for c in ref.columns():
        np.testing.assert_array_equal(getattr(got, c), getattr(ref, c))


def test_right_wheel_hardpoints(tmp_path, capsys):
    # the right wheel's hardpoints are the left's with y negated (mirror): same results
    p = tmp_path / "hp_right.csv"
    code, out, err = _run(capsys, "synth", "--out", p, "--side", "right", "--lower-ball-joint", "10,-700,120",
                          "--upper-ball-joint", "-25,-620,480", "--wheel-centre", "0,-760,300",
                          "--loaded-radius-mm", 300)
    assert code == 0, err
    right = json.loads(_run(capsys, "solve", p, "--side", "right", "--json", "--bootstrap", "0")[1])
    left = AxisGeometry.from_hardpoints([10, 700, 120], [-25, 620, 480], [0, 760, 300], 300.0).parameters()
    for k in RESULT_KEYS:
        np.testing.assert_allclose(right[k], left[k], atol=1e-8, err_msg=k)


def test_a_number_with_digit_separators_is_refused(capsys, tmp_path):
    """``float("1_5")`` is 15.0: a steering-test cell must be a plain decimal or scientific number."""
    p = tmp_path / "s.csv"
    assert main(["kingpin", "synth", "--out", str(p)]) == 0
    lines = p.read_text().splitlines()
    k = next(i for i, line in enumerate(lines) if line and line[0] in "-0123456789")  # the first data line
    cells = lines[k].split(",")
    cells[1] = "1_5"
    lines[k] = ",".join(cells)
    p.write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    assert main(["kingpin", "solve", str(p), "--json"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "'1_5'" in err and "plain decimal" in err and f"line {k + 1}" in err


def test_solve_writes_its_plot_and_json_together_or_neither(capsys, tmp_path, monkeypatch):
    """A full disk while writing the JSON: exit 2 naming it, and no plot left beside it."""
    import errno

    from chassiskit import files

    s = tmp_path / "s.csv"
    assert main(["kingpin", "synth", "--out", str(s)]) == 0
    real = files.dumps

    def full(obj):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr("chassiskit.cli.kingpin.dumps", full)
    capsys.readouterr()
    code = main(["kingpin", "solve", str(s), "--plot", str(tmp_path / "p.png"), "--json-out", str(tmp_path / "r.json")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "No space left on device" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv"]
    assert real is files.dumps


# Units and sizes no rig produces: refused (or warned) naming the likely unit, before any work.

def test_steer_beyond_60_deg_is_refused_naming_the_unit(tmp_path, capsys):
    # the same test with its steer given in another unit: x 1.5 puts the +-20 deg sweep at +-30 "deg" (accepted),
    # x 3.5 at +-70 "deg", beyond the +-60 deg any rig sweeps (K&C rigs +-20-40 deg; paper B +-25 deg)
    p = tmp_path / "wide.csv"
    write_steer_test(synthesize(AxisGeometry.from_parameters(**GOOD), np.linspace(-70, 70, 29)), p)
    code, out, err = _run(capsys, "solve", p, "--bootstrap", 0)
    assert code == 2 and len(err.splitlines()) == 1, err
    assert "steer_deg" in err and "-70 deg" in err and "units deg" in err and "--columns" in err, err


def test_a_radius_in_metres_is_refused_naming_the_unit(tmp_path, capsys, good_csv):
    lines = good_csv.read_text().splitlines()
    col = lines[0].split(",").index("loaded_radius_mm")
    bad = [lines[0]] + [",".join(f if i != col else f"{float(f) / 1000:g}" for i, f in enumerate(x.split(",")))
                        for x in lines[1:]]
    p = tmp_path / "metres.csv"
    p.write_text("\n".join(bad) + "\n")
    code, out, err = _run(capsys, "solve", p, "--bootstrap", 0)
    assert code == 2 and len(err.splitlines()) == 1, err
    assert "loaded_radius_mm" in err and "of 0.3" in err and "in m rather than mm" in err, err


def test_a_sweep_given_in_radians_is_warned_about(tmp_path, capsys):
    # +-45 deg written in radians: +-0.785 "deg", a sweep that passes every check and gave a scrub radius of
    # metres; the solve now carries a warning naming the unit
    p = tmp_path / "radians.csv"
    write_steer_test(synthesize(AxisGeometry.from_parameters(**GOOD), np.linspace(-45, 45, 19)), p)
    lines = p.read_text().splitlines()
    bad = [lines[0]] + [",".join([f"{np.radians(float(x.split(',')[0])):.9g}"] + x.split(",")[1:]) for x in lines[1:]]
    p.write_text("\n".join(bad) + "\n")
    code, out, err = _run(capsys, "solve", p, "--bootstrap", 0, "--json", "--force")
    assert code == 0, err
    warnings = json.loads(out)["warnings"]
    assert any("radians" in w and "1.57 deg" in w for w in warnings), warnings


def test_a_bootstrap_of_1e8_replicates_is_refused_at_once(capsys, good_csv):
    # 1e8 replicates of 21 rows took 5.7 TiB of indices (a MemoryError); refused naming the option and the cap
    code, out, err = _run(capsys, "solve", good_csv, "--bootstrap", 100_000_000)
    assert code == 2 and len(err.splitlines()) == 1, err
    assert "--bootstrap" in err and "at most 100000" in err, err
    assert _run(capsys, "solve", good_csv, "--bootstrap", 2000)[0] == 0
