"""Sweeps: the case limit, a foreign spec on --resume, links planted in --out, corrupt results.

Each refusal: exit 2, one stderr line naming the spec or folder entry, nothing written anywhere.
"""

import os
import shutil
import textwrap
import time
from pathlib import Path

import pytest

from chassiskit.cli import main
from chassiskit.study.sweep import MAX_CASES

SPEC = textwrap.dedent("""
    duration_s = 1
    dt_s = 0.01
    [grid]
    seed = [1, 2]
    """)


def snapshot(folder) -> dict:
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = Path(root, name)
            out[p] = ("link", os.readlink(p)) if p.is_symlink() else (
                ("file", p.read_bytes()) if p.is_file() else ("dir", None))
    return out


def refused(capsys, folder, args, *names):
    before = snapshot(folder)
    code = main([str(a) for a in args])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for n in names:
        assert str(n) in err, (n, err)
    assert snapshot(folder) == before
    return err


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """One small sweep, run once; tests work on copies of its folder."""
    root = tmp_path_factory.mktemp("sweep")
    (root / "a.toml").write_text(SPEC)
    assert main(["sweep", str(root / "a.toml"), "--out", str(root / "out"), "--workers", "1", "--no-progress"]) == 0
    return root


@pytest.fixture
def study(finished, tmp_path, capsys):
    shutil.copy(finished / "a.toml", tmp_path / "a.toml")
    shutil.copytree(finished / "out", tmp_path / "out", symlinks=True)
    capsys.readouterr()
    return tmp_path


@pytest.mark.parametrize("grid, names", [
    ("speed_kmh = [%s]\nseed = { stop = 1000 }" % ", ".join(str(40 + i % 50) for i in range(1000)), ["combinations"]),
    ("seed = { stop = 1000000000000 }", ["seeds", "limit"]),
    ("seed = { start = 0, stop = %d }" % (MAX_CASES + 1), ["seeds"]),
], ids=["product-1e6", "seed-range-1e12", "one-over"])
def test_grid_over_the_case_limit_refused_fast(capsys, tmp_path, grid, names):
    (tmp_path / "big.toml").write_text(f"duration_s = 1\n[grid]\n{grid}\n")
    t0 = time.perf_counter()
    refused(capsys, tmp_path, ["sweep", tmp_path / "big.toml", "--out", tmp_path / "out"], "big.toml", str(MAX_CASES), *names)
    assert time.perf_counter() - t0 < 1.0
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("text, what", [
    (SPEC.replace("duration_s = 1", "duration_s = 2"), "base case"),
    (SPEC.replace("seed = [1, 2]", "speed_kmh = [40, 80]"), "swept parameters"),
], ids=["other-base", "other-grid"])
def test_resume_over_a_foreign_spec_refused(capsys, study, text, what):
    (study / "b.toml").write_text(text)
    refused(capsys, study, ["sweep", study / "b.toml", "--out", study / "out", "--resume", "--workers", "1", "--no-progress"],
            "another spec", what, study / "out")


def test_resume_with_more_values_of_the_same_grid_runs(capsys, study):
    (study / "a.toml").write_text(SPEC.replace("seed = [1, 2]", "seed = [1, 2, 3]"))
    assert main(["sweep", str(study / "a.toml"), "--out", str(study / "out"), "--resume", "--workers", "1",
                 "--no-progress"]) == 0


@pytest.mark.parametrize("entry, target", [
    ("spec.toml", "victim"), (".lock", "victim"), ("parts", "outside"), ("results.parquet", "victim"),
])
def test_links_planted_in_out_refused(capsys, study, entry, target):
    (study / "victim").write_text("precious\n")
    (study / "outside").mkdir()
    link = study / "out" / entry
    if link.is_dir():
        shutil.rmtree(link)
    elif link.exists():
        link.unlink()
    os.symlink(study / target, link)
    refused(capsys, study, ["sweep", study / "a.toml", "--out", study / "out", "--resume", "--workers", "1", "--no-progress"],
            entry, "symbolic link")
    assert (study / "victim").read_text() == "precious\n" and not any((study / "outside").iterdir())


@pytest.mark.parametrize("command", ["resume", "summarize"])
def test_corrupt_results_refused(capsys, study, command):
    (study / "out" / "results.parquet").write_bytes(b"PAR1 this is not parquet")
    args = (["sweep", "summarize", study / "out"] if command == "summarize" else
            ["sweep", study / "a.toml", "--out", study / "out", "--resume", "--workers", "1", "--no-progress"])
    refused(capsys, study, args, "results.parquet", "Parquet")


@pytest.mark.parametrize("option", [["--workers", "0"], ["--scheduler", "nonsense://x"], ["--dashboard", "nonsense:xx"],
                                    ["--dashboard", "8787"]], ids=["workers-0", "scheduler-scheme", "dashboard-port", "dashboard-no-host"])
def test_failed_start_leaves_nothing(capsys, tmp_path, option):
    (tmp_path / "a.toml").write_text(SPEC)
    refused(capsys, tmp_path, ["sweep", tmp_path / "a.toml", "--out", tmp_path / "out", "--no-progress", *option], option[0])
    assert not (tmp_path / "out").exists()


def test_failed_start_in_a_finished_folder_keeps_it_as_it_was(capsys, study):
    (study / "out" / "spec.toml").write_text(SPEC + "# the copy as it was\n")
    (study / "a.toml").write_text(SPEC.replace("seed = [1, 2]", "seed = [1, 2, 3]"))  # one case to run: needs the scheduler
    refused(capsys, study, ["sweep", study / "a.toml", "--out", study / "out", "--resume", "--scheduler", "nonsense://x",
                            "--no-progress"], "--scheduler")


@pytest.mark.parametrize("text, names", [
    ("seed = " + "1" * 400, ["seed"]),
    ("[vehicle_overrides]\nkz = " + "1" * 400, ["kz", "1e308"]),
    ("controller = 'skyhook'\n[controller_options]\nc_sky = " + "1" * 400, ["c_sky", "64 bits"]),
    ("duration_s = " + "1" * 5000, ["4300 digits"]),
], ids=["seed", "override", "controller-option", "toml-int-limit"])
def test_huge_integers_in_a_spec_refused(capsys, tmp_path, text, names):
    (tmp_path / "s.toml").write_text(text + "\n")
    refused(capsys, tmp_path, ["sweep", tmp_path / "s.toml", "--out", tmp_path / "out"], "s.toml", *names)


def test_temporaries_of_a_killed_sweep_are_removed(capsys, study):
    left = [study / "out" / ".results.parquet.k1ll3d__.tmp", study / "out" / ".spec.toml.k1ll3d__.tmp",
            study / "out" / "parts" / ".part-1-k1ll3d.tmp"]
    (study / "out" / "parts").mkdir(exist_ok=True)
    for p in left:
        p.write_bytes(b"half")
    assert main(["sweep", str(study / "a.toml"), "--out", str(study / "out"), "--resume", "--workers", "1",
                 "--no-progress"]) == 0
    assert not any(p.exists() for p in left)


@pytest.mark.parametrize("plot, names", [("fig", ["--plot", "none"]), ("fig.tmp", ["--plot", "'.tmp'"]),
                                         ("out/results.parquet", ["--plot"])])
def test_summarize_plot_checked_before_any_work(capsys, study, plot, names):
    refused(capsys, study, ["sweep", "summarize", study / "out", "--plot", study / plot], *names)


def test_summarize_plot_format_follows_the_extension(capsys, study):
    assert main(["sweep", "summarize", str(study / "out"), "--plot", str(study / "f.pdf"), "--x", "seed", "--json"]) == 0
    assert (study / "f.pdf").read_bytes().startswith(b"%PDF")


# --- what --resume continues: the same study, and nothing else -------------------------------------

def test_resume_after_the_vehicle_file_changed_is_refused(capsys, tmp_path):
    """The spec's text is the same but the car it names is not (730 -> 1460 kg): the stored rows are
    another car's. Same parameters, another case id: refused, the folder untouched."""
    from importlib.resources import files

    car = files("chassiskit").joinpath("data/wu2014.toml").read_text()
    (tmp_path / "car.toml").write_text(car)
    (tmp_path / "a.toml").write_text('vehicle_file = "car.toml"\n' + SPEC)
    args = ["sweep", str(tmp_path / "a.toml"), "--out", str(tmp_path / "out"), "--workers", "1", "--no-progress"]
    assert main(args) == 0
    capsys.readouterr()
    (tmp_path / "car.toml").write_text(car.replace("sprung_mass = 730.0", "sprung_mass = 1460.0"))
    refused(capsys, tmp_path / "out", [*args, "--resume"], "--resume", "what a case runs changed", "seed=1")


def test_resume_whose_grid_changes_a_value_type_is_refused(capsys, tmp_path):
    """``c_sky = [1000, 2000]`` then ``[1000, "3000"]``: a text value in a number column; refused before
    anything is written (the spec copy too), so the folder still resumes and summarizes."""
    (tmp_path / "a.toml").write_text('controller = "skyhook"\nduration_s = 1\ndt_s = 0.01\n[grid]\n'
                                     '"controller_options.c_sky" = [1000, 2000]\n')
    args = ["sweep", str(tmp_path / "a.toml"), "--out", str(tmp_path / "out"), "--workers", "1", "--no-progress"]
    assert main(args) == 0
    capsys.readouterr()
    (tmp_path / "a.toml").write_text('controller = "skyhook"\nduration_s = 1\ndt_s = 0.01\n[grid]\n'
                                     '"controller_options.c_sky" = [1000, "3000"]\n')
    err = refused(capsys, tmp_path / "out", [*args, "--resume"], "controller_options.c_sky", "another study")
    assert "internal error" not in err
    assert main(["sweep", "summarize", str(tmp_path / "out"), "--json"]) == 0


def test_a_part_without_case_ids_is_named(capsys, study):
    import pyarrow as pa
    import pyarrow.parquet as pq

    part = study / "out" / "parts" / "part-00000000000000000001-deadbeef.parquet"
    pq.write_table(pa.table({"status": ["ok"], "aw_seat_z": [0.1]}), part)
    for args in (["sweep", study / "a.toml", "--out", study / "out", "--resume", "--workers", "1", "--no-progress"],
                 ["sweep", "summarize", study / "out"]):
        err = refused(capsys, study, args, part.name, "case_id")
        assert "internal error" not in err


def test_a_sweep_started_on_a_running_sweeps_folder_changes_nothing(tmp_path):
    """B started on A's folder while A runs (ten repetitions, random offsets): B exits 2 with one line; A
    finishes with every row, its spec copy and its lock (the same file) as A left them."""
    import random
    import subprocess
    import sys

    import pyarrow.parquet as pq

    spec = 'duration_s = 2\ndt_s = 0.005\n[grid]\nseed = { start = 1, stop = 121 }\n'
    rng = random.Random(3)
    for k in range(10):
        root = tmp_path / f"r{k}"
        root.mkdir()
        (root / "a.toml").write_text(spec)
        (root / "b.toml").write_text(spec.replace("duration_s = 2", "duration_s = 1"))
        a = subprocess.Popen([sys.executable, "-m", "chassiskit", "sweep", str(root / "a.toml"), "--out", str(root / "out"),
                              "--workers", "1", "--batch-size", "8", "--no-progress"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        t0 = time.perf_counter()
        while not (root / "out" / ".lock").exists() and time.perf_counter() - t0 < 60:
            time.sleep(0.02)
        lock = (root / "out" / ".lock").stat()
        time.sleep(rng.uniform(0.0, 1.5))
        b = subprocess.run([sys.executable, "-m", "chassiskit", "sweep", str(root / "b.toml"), "--out", str(root / "out"),
                            "--workers", "1", "--no-progress"], capture_output=True, text=True, timeout=120)
        out, err = a.communicate(timeout=300)
        assert b.returncode == 2 and len(b.stderr.splitlines()) == 1, b.stderr
        assert a.returncode == 0, err
        table = pq.read_table(root / "out" / "results.parquet")
        assert table.num_rows == 120 and set(table.column("status").to_pylist()) == {"ok"}
        assert (root / "out" / "spec.toml").read_text() == spec
        after = (root / "out" / ".lock").stat()
        assert (after.st_ino, after.st_dev) == (lock.st_ino, lock.st_dev), "the lock was removed or replaced"


def test_a_scheduler_that_never_answers_is_given_up_within_the_deadline(capsys, tmp_path, monkeypatch):
    """A listener that accepts and never speaks kept the client waiting (over 110 s); now the handshake
    has a deadline (20 s; 1 s here), and the sweep exits 2 naming the address, the folder as it was."""
    import socket
    import threading

    from chassiskit.study.sweep import cluster

    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 1.0)
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(5)
    accepted = []
    stop = threading.Event()

    def accept():
        srv.settimeout(0.2)
        while not stop.is_set():
            try:
                accepted.append(srv.accept()[0])
            except OSError:
                pass

    th = threading.Thread(target=accept, daemon=True)
    th.start()
    try:
        (tmp_path / "a.toml").write_text(SPEC)
        address = f"tcp://127.0.0.1:{srv.getsockname()[1]}"
        t0 = time.perf_counter()
        refused(capsys, tmp_path, ["sweep", tmp_path / "a.toml", "--out", tmp_path / "out", "--scheduler", address,
                                   "--no-progress"], address, "no answer")
        assert time.perf_counter() - t0 < 10 and not (tmp_path / "out").exists()
    finally:
        stop.set()
        th.join(5)
        srv.close()
        for c in accepted:
            c.close()
