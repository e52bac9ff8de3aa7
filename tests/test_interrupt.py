"""Ctrl-C in a terminal: every long command stops with exit 130 and one line, leaves no partial output,
and a sweep keeps its finished parts and resumes to the same rows as a run never stopped.

Each command runs in a pseudo-terminal (its own session, the terminal's foreground group, as in a shell)
and gets the terminal's interrupt character, so that SIGINT reaches every process of the group: the
command and whatever it started (Dask workers, design workers), as a user's Ctrl-C does.
"""

from __future__ import annotations

import os
import select
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pty = pytest.importorskip("pty")

CHASSISKIT = [sys.executable, "-m", "chassiskit"]
#: Longest wait for a command to reach the state the test interrupts, and then for it to stop [s].
START_TIMEOUT_S = 120.0
STOP_TIMEOUT_S = 60.0


def interrupted(argv, cwd: Path, ready) -> tuple[int, str]:
    """Run ``argv`` in a pseudo-terminal, send Ctrl-C once ``ready()`` is true (polled), and return its exit
    status and everything it printed (stdout and stderr share the terminal)."""
    pid, fd = pty.fork()
    if pid == 0:  # the child: a new session whose controlling terminal is the pty
        try:
            os.chdir(cwd)
            os.execv(argv[0], argv)
        finally:
            os._exit(127)
    out = bytearray()
    sent_at = None
    deadline = time.monotonic() + START_TIMEOUT_S
    while True:
        if sent_at is None and ready():
            os.write(fd, b"\x03")  # the terminal's INTR character: SIGINT to the foreground group
            sent_at = time.monotonic()
            deadline = sent_at + STOP_TIMEOUT_S
        if time.monotonic() > deadline:
            os.kill(pid, 9)
            os.waitpid(pid, 0)
            pytest.fail(f"{'never ready' if sent_at is None else 'did not stop'}: {out.decode(errors='replace')[-2000:]}")
        r, _, _ = select.select([fd], [], [], 0.05)
        if r:
            try:
                chunk = os.read(fd, 65536)
            except OSError:  # EIO: the child closed the terminal
                chunk = b""
            if not chunk:
                break
            out += chunk
    _, status = os.waitpid(pid, 0)
    os.close(fd)
    assert sent_at is not None, "the command ended before it was interrupted: make it longer"
    return os.waitstatus_to_exitcode(status), out.decode(errors="replace")


def assert_one_line_stop(code: int, text: str) -> None:
    assert code == 130, text[-2000:]
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, text[-4000:]
    assert "Error" not in text and "WARNING" not in text, text[-4000:]
    assert text.rstrip().endswith("chassiskit: interrupted"), text[-2000:]


def entries(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def after(seconds: float):
    t0 = time.monotonic()
    return lambda: time.monotonic() - t0 > seconds


def test_ride_simulate_stops_and_writes_nothing(tmp_path):
    # 2000 s at 1 ms: some 10 s of work; interrupted 3 s in, while the road is made or the car is stepped
    argv = CHASSISKIT + ["ride", "simulate", "--road-class", "C", "--duration-s", "2000", "--out", "series.csv",
                         "--json-out", "metrics.json", "--plot", "fig.png"]
    code, text = interrupted(argv, tmp_path, after(3.0))
    assert_one_line_stop(code, text)
    assert entries(tmp_path) == []


def test_kingpin_solve_stops_and_writes_nothing(tmp_path):
    from chassiskit.kingpin import AxisGeometry, synthesize, write_steer_test

    geom = AxisGeometry.from_parameters(caster_deg=6.0, kpi_deg=12.0, scrub_radius_mm=15.0, caster_trail_mm=20.0,
                                        loaded_radius_mm=300.0)
    write_steer_test(synthesize(geom, np.linspace(-25, 25, 2001)), tmp_path / "test.csv")
    # 100000 bootstrap replicates of 500 rows: tens of seconds; interrupted 4 s in
    argv = CHASSISKIT + ["kingpin", "solve", "test.csv", "--bootstrap", "100000", "--json-out", "result.json",
                         "--plot", "result.png"]
    code, text = interrupted(argv, tmp_path, after(4.0))
    assert_one_line_stop(code, text)
    assert entries(tmp_path) == ["test.csv"]


def test_reproduce_stops_and_writes_nothing(tmp_path):
    argv = CHASSISKIT + ["reproduce", "--quick", "--out", "out", "--cache-dir", str(tmp_path / "cache")]
    code, text = interrupted(argv, tmp_path, after(6.0))
    assert_one_line_stop(code, text)
    assert not (tmp_path / "out").exists()
    assert [p for p in entries(tmp_path) if not p.startswith("cache")] == []


SPEC = """vehicle = "wu2014"
controller = "passive"
road_class = "D"
duration_s = 30
dt_s = 0.001

[grid]
seed = [{seeds}]
speed_kmh = [40, 80]
"""


def _rows(folder: Path):
    import pandas as pd

    df = pd.read_parquet(folder / "results.parquet")
    # how a case ran (its wall time, batched or alone: the batched kernel gives the same bits) is not a result
    keep = [c for c in df.columns if c not in ("wall_s", "control_cycle_ns", "synthesis_s", "plant_step_ns", "batched")]
    return df[keep].sort_values("case_id").reset_index(drop=True)


def test_a_sweep_stops_keeps_its_parts_and_resumes_to_the_rows_of_a_clean_run(tmp_path, monkeypatch):
    (tmp_path / "spec.toml").write_text(SPEC.format(seeds=", ".join(str(s) for s in range(1, 301))))
    parts = tmp_path / "out" / "parts"
    argv = CHASSISKIT + ["sweep", "spec.toml", "--out", "out", "--workers", "2", "--batch-size", "4", "--no-progress"]
    code, text = interrupted(argv, tmp_path, lambda: parts.is_dir() and len(list(parts.glob("part-*.parquet"))) >= 2)
    assert_one_line_stop(code, text)
    import pandas as pd
    import pyarrow.parquet as pq

    kept = [pq.read_table(p).to_pandas() for p in sorted((tmp_path / "out").rglob("*.parquet"))]
    kept = pd.concat(kept) if kept else pd.DataFrame({"status": []})
    assert len(kept) >= 8 and (kept["status"] == "ok").all(), kept  # the two parts seen, at least, and whole
    assert not [p for p in entries(tmp_path) if ".tmp" in p or p.endswith(".part")], entries(tmp_path)

    from chassiskit.cli import main

    monkeypatch.chdir(tmp_path)

    assert main(["sweep", "spec.toml", "--out", "out", "--resume", "--workers", "2", "--no-progress"]) == 0
    assert main(["sweep", "spec.toml", "--out", "clean", "--workers", "2", "--no-progress"]) == 0
    resumed, clean = _rows(tmp_path / "out"), _rows(tmp_path / "clean")
    assert len(clean) == 600 and (clean["status"] == "ok").all()
    pd.testing.assert_frame_equal(resumed, clean, check_exact=True)


def test_a_sweep_stopped_by_sigterm_says_one_line_and_keeps_its_parts(tmp_path):
    import signal
    import subprocess

    (tmp_path / "spec.toml").write_text(SPEC.format(seeds=", ".join(str(s) for s in range(1, 301))))
    parts = tmp_path / "out" / "parts"
    p = subprocess.Popen(CHASSISKIT + ["sweep", "spec.toml", "--out", "out", "--workers", "2", "--batch-size", "4",
                                       "--no-progress"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    deadline = time.monotonic() + START_TIMEOUT_S
    while not (parts.is_dir() and len(list(parts.glob("part-*.parquet"))) >= 2):
        assert p.poll() is None and time.monotonic() < deadline, p.communicate()
        time.sleep(0.05)
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=STOP_TIMEOUT_S)
    assert p.returncode == 143, err
    assert err == "chassiskit: terminated\n", err  # no worker's or Dask's log lines
    assert len(list(parts.glob("part-*.parquet"))) >= 2 or (tmp_path / "out" / "results.parquet").exists()
