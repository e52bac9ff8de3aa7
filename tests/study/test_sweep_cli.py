"""`chassiskit sweep`: the command shapes, exit statuses and outputs (the sub-app registered here as cli/__init__ will)."""

import json
import textwrap

import pandas as pd
import pytest

from chassiskit import cli
from chassiskit.cli import sweep as sweep_cli
from chassiskit.study.sweep import RESULTS_FILE


@pytest.fixture(scope="module")
def main():
    if sweep_cli.NAME not in [g.name for g in cli.app.registered_groups]:
        cli.app.add_typer(sweep_cli.app, name=sweep_cli.NAME)
    return cli.main


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("cli") / "spec.toml"
    p.write_text(textwrap.dedent("""
        duration_s = 2
        dt_s = 0.005
        [grid]
        speed_kmh = [40, 80]
        seed = [1, 2]
        """))
    return p


@pytest.fixture(scope="module")
def finished(main, spec_file, tmp_path_factory):
    """`chassiskit sweep SPEC --out DIR` (the short form), one local worker."""
    out = tmp_path_factory.mktemp("cli") / "out"
    status = main(["sweep", str(spec_file), "--out", str(out), "--workers", "1", "--no-progress", "--json"])
    return status, out


def test_short_form_runs_the_sweep(finished, capsys):
    status, out = finished
    assert status == 0
    df = pd.read_parquet(out / RESULTS_FILE)
    assert len(df) == 4 and (df["status"] == "ok").all()
    assert (out / "spec.toml").read_text().startswith("\nduration_s = 2")  # the spec kept beside its results


def test_run_form_resumes_and_prints_json(main, finished, spec_file, capsys):
    _, out = finished
    capsys.readouterr()
    assert main(["sweep", "run", str(spec_file), "--out", str(out), "--resume", "--workers", "1",
                 "--no-progress", "--json"]) == 0
    body = json.loads(capsys.readouterr().out)
    assert (body["cases"], body["skipped"], body["run"], body["ok"], body["error"]) == (4, 4, 0, 0, 0)
    assert body["results"] == str(out / RESULTS_FILE)


def test_summarize_table_json_and_plot(main, finished, tmp_path, capsys):
    _, out = finished
    capsys.readouterr()
    assert main(["sweep", "summarize", str(out)]) == 0
    text = capsys.readouterr().out
    assert "speed_kmh" in text and "aw_seat_z" in text and "±" in text
    assert main(["sweep", "summarize", str(out), "--by", "speed_kmh", "--metrics", "aw_body_z", "--json",
                 "--plot", str(tmp_path / "fig.png"), "--metric", "aw_body_z"]) == 0
    rows = json.loads(capsys.readouterr().out)
    df = pd.read_parquet(out / RESULTS_FILE)
    assert [r["speed_kmh"] for r in rows] == [40.0, 80.0]
    assert rows[1]["aw_body_z_mean"] == pytest.approx(df[df.speed_kmh == 80.0]["aw_body_z"].mean(), rel=1e-15)
    assert (tmp_path / "fig.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args, message", [
    (["summarize", "{tmp}", "--by", "speed"], "--by: unknown column 'speed'; did you mean 'speed_kmh'?"),
    (["summarize", "{tmp}/none"], "no such folder"),
    (["{spec}", "--out", "{tmp}/o", "--scheduler", "tcp://127.0.0.1:1", "--workers", "2"], "--workers"),
    (["{bad}", "--out", "{tmp}/o"], "unknown key 'sped_kmh'; did you mean 'speed_kmh'?"),
    (["{spec}", "--out", "{out}"], "already holds sweep results; pass --resume"),
])
def test_bad_input_exits_2_with_one_line(main, finished, spec_file, tmp_path, capsys, args, message):
    _, out = finished
    bad = tmp_path / "bad.toml"
    bad.write_text("sped_kmh = 50\n")
    fill = {"tmp": tmp_path, "spec": spec_file, "bad": bad, "out": out}
    capsys.readouterr()
    argv = ["sweep"] + [a.format(**fill) for a in args]
    if "summarize" in args and "--by" in args:
        argv[2] = str(out)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("chassiskit: error: ")
    assert message in err


@pytest.mark.parametrize("body, names", [
    ('controller = "lqr"\necu_cycle_s = 0.002\ncontrol_period_s = 0.002\n[grid]\nseed = [1, 2]\n',
     "ecu_cycle_s with control_period_s"),
    ('[vehicle_overrides]\nsprung_mass = 1e300\n[grid]\nspeed_kmh = [40, 60]\n', "sprung_mass"),
], ids=["contradictory-timing", "implausible-override"])
def test_a_case_the_model_refuses_fails_the_sweep_at_load(main, tmp_path, capsys, body, names):
    """A spec none of whose cases the model accepts fails before any work (nothing written, no cluster
    started): exit 2, one line naming the spec, the case and the field; before, every case became an
    error row and the sweep exited 0 (a grid that only partly leaves the model's range still runs the
    rest: test_sweep_run)."""
    spec = tmp_path / "bad.toml"
    spec.write_text("duration_s = 1\n" + body)
    out = tmp_path / "out"
    status = main(["sweep", str(spec), "--out", str(out), "--workers", "1", "--no-progress"])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert "bad.toml: case " in err and names in err and "every case of the spec is refused" in err
    assert not out.exists()


@pytest.mark.parametrize("absent", ["pydantic", "distributed", "pyarrow"])
def test_without_the_study_extra_a_sweep_exits_2_naming_it(main, spec_file, tmp_path, capsys, monkeypatch, absent):
    """`make demo` installs chassiskit without the study extra (Dask, pyarrow, pydantic): a sweep then says
    what to install, in one line, before touching its folder."""
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == absent else real(name, *a))
    out = tmp_path / "never"
    assert main(["sweep", str(spec_file), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and absent in err[0] and "chassiskit[study]" in err[0]
    assert not out.exists()
