"""Running sweeps: rows equal single runs, errors become rows, a real LocalCluster, parts, resume, summaries."""

import contextlib
import math
import os
import shutil

import numpy as np
import pandas as pd
import pytest

from chassiskit.errors import InputError
from chassiskit.study.case import controller_names, run_case
from chassiskit.study.sweep import (PARTS_DIR, RESULTS_FILE, consolidate, metric_columns, parse_spec, plan_batches,
                                    read_results, run_cases, run_sweep)
from chassiskit.study.sweep import summary as summ
from chassiskit.study.sweep.execute import _metrics_row

RTOL = 1e-12  # batched rows against run_case: only the order of sums inside the plant product differs
TIMING = {"control_cycle_ns", "wall_s"}  # measured, not computed


def small_spec(**grid):
    """2 s at dt 0.005 (the test budget), class D / A roads."""
    return parse_spec({"duration_s": 2, "dt_s": 0.005, "grid": grid or {"speed_kmh": [40, 80], "seed": [1, 2, 3]}})


def assert_row_matches_single_run(row, cs):
    _, body = run_case(cs.to_case())
    expected = _metrics_row(body)
    for k in metric_columns():
        if k in TIMING:
            continue
        e, got = expected[k], row[k]
        if isinstance(e, float) and math.isnan(e):
            assert math.isnan(got), k
        else:
            assert got == pytest.approx(e, rel=RTOL, abs=1e-300), k


def test_batched_rows_equal_single_runs():
    cases = small_spec(seed=[1, 2, 3, 4]).cases()
    assert len({c.group for c in cases}) == 1
    rows = run_cases(cases)
    assert [r["case_id"] for r in rows] == [c.case_id for c in cases]
    assert [r["status"] for r in rows] == ["ok"] * 4
    assert [r["batched"] for r in rows] == [False, True, True, True]  # the first is the single-run reference
    for row, cs in zip(rows, cases):
        assert_row_matches_single_run(row, cs)
    assert rows[0]["aw_seat_z"] != pytest.approx(rows[1]["aw_seat_z"], rel=1e-3)  # seeds differ


@pytest.mark.skipif("skyhook" not in controller_names(), reason="needs a semi-active law in the registry")
def test_batched_rows_equal_single_runs_with_a_control_law():
    """A registered law (whatever it builds) through the same path: single reference, then the batch."""
    cases = parse_spec({"duration_s": 2, "dt_s": 0.005, "controller": "skyhook", "grid": {"seed": [1, 2, 3]}}).cases()
    rows = run_cases(cases)
    assert [r["status"] for r in rows] == ["ok"] * 3, [r["error"] for r in rows]
    assert [r["batched"] for r in rows] == [False, True, True]  # the batch reproduced the single run, so it was used
    for row, cs in zip(rows, cases):
        assert_row_matches_single_run(row, cs)
    assert all(math.isnan(r["control_cycle_ns"]) for r in rows)  # a sweep times nothing: rows never depend on host load


def test_a_bad_case_is_an_error_row_and_the_rest_run():
    cases = small_spec(**{"vehicle_overrides.kz": [20000.0, -5.0], "seed": [1, 2]}).cases()
    rows = run_cases(cases)
    assert [r["status"] for r in rows] == ["ok", "ok", "error", "error"]
    assert "susp_stiffness_z" in rows[2]["error"] and "must be > 0" in rows[2]["error"]
    assert rows[2]["error"].startswith("InputError: ")
    assert math.isnan(rows[2]["aw_seat_z"]) and rows[2]["vehicle_overrides.kz"] == -5.0
    assert_row_matches_single_run(rows[1], cases[1])


def test_plan_batches_groups_seeds_only():
    cases = small_spec(speed_kmh=[40, 60], seed=[1, 2, 3, 4, 5]).cases()
    tasks = plan_batches(cases, batch_size=2)
    assert [len(t) for t in tasks] == [2, 2, 1, 2, 2, 1]
    assert all(len({c.group for c in t}) == 1 for t in tasks)
    with pytest.raises(InputError, match="batch-size"):
        plan_batches(cases, batch_size=0)


def listening_sockets() -> set:
    """(IPv4 address, port) of every TCP socket of this process in the LISTEN state (from /proc)."""
    inodes = set()
    for fd in os.listdir("/proc/self/fd"):
        with contextlib.suppress(OSError):
            link = os.readlink(f"/proc/self/fd/{fd}")
            if link.startswith("socket:["):
                inodes.add(link[8:-1])
    out = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with contextlib.suppress(OSError), open(table) as fh:
            for line in fh.readlines()[1:]:
                f = line.split()
                if f[3] == "0A" and f[9] in inodes:  # 0A: LISTEN
                    addr, port = f[1].split(":")
                    ip = ".".join(str(int(addr[i:i + 2], 16)) for i in (6, 4, 2, 0)) if len(addr) == 8 else addr
                    out.add((ip, int(port, 16)))
    return out


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    """One real LocalCluster sweep (2 workers, threads: the 2-core budget) with a failing case."""
    out = tmp_path_factory.mktemp("sweep") / "out"
    spec = parse_spec({"duration_s": 2, "dt_s": 0.005,
                       "grid": {"speed_kmh": [40, 80], "seed": [1, 2, 3], "vehicle_overrides.c_z": [1800.0, -1.0]}})
    seen, sockets = [], set()

    def record(p):
        seen.append(p)
        sockets.update(listening_sockets())  # while the cluster is up

    before = listening_sockets()
    report = run_sweep(spec, out, workers=2, processes=False, progress=False, batch_size=2, on_progress=record)
    return spec, out, report, seen, sockets - before


def test_local_cluster_listens_on_loopback_only(local_sweep):
    sockets = local_sweep[-1]
    assert len(sockets) >= 3  # the scheduler, two workers (and their HTTP endpoints)
    assert {ip for ip, _ in sockets} == {"127.0.0.1"}, sockets
    assert all(port != 8787 for _, port in sockets)  # no fixed dashboard port


def test_local_cluster_sweep_results(local_sweep):
    spec, out, report, seen, _ = local_sweep
    cases = spec.cases()
    assert (report.n_cases, report.n_run, report.n_ok, report.n_error, report.n_skipped) == (12, 12, 6, 6, 0)
    assert report.scheduler.startswith("tcp://127.0.0.1:")
    assert seen[-1].done == 12 and seen[-1].failed == 6 and seen[-1].total == 12
    df = pd.read_parquet(out / RESULTS_FILE)
    assert list(df["case_id"]) == [c.case_id for c in cases]  # one row per case, in spec order
    assert not list((out / PARTS_DIR).glob("*.parquet"))  # consolidated
    assert (out / "spec.toml").exists() is False  # parse_spec has no text to copy
    for c in ["case_id", "vehicle", "controller", "speed_kmh", "seed", "vehicle_overrides.c_z", "status", "error",
              "wall_s", "control_cycle_ns", "aw_seat_z", "aw_body_z", "aw_body_y", "std_seat_z_acc",
              "std_force_y_4", "susp_travel_exceed_frac", "tire_defl_exceed_frac", "force_saturated_frac"]:
        assert c in df.columns, c
    assert df["seed"].dtype == np.int64 and df["speed_kmh"].dtype == np.float64
    bad = df[df["vehicle_overrides.c_z"] < 0]
    assert (bad["status"] == "error").all() and bad["error"].str.contains("susp_damping_z").all()
    ok = df[df["status"] == "ok"]
    assert ok["error"].isna().all() and (ok["wall_s"] > 0).all()
    assert ok["control_cycle_ns"].isna().all()  # passive: no law, no cycle
    by_id = {c.case_id: c for c in cases}
    for _, row in ok.iterrows():  # read back with pandas: every row is the single run of its case
        assert_row_matches_single_run(row, by_id[row["case_id"]])


def test_resume_of_a_finished_sweep_reruns_only_errors(local_sweep, tmp_path):
    spec, out, *_ = local_sweep
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    with pytest.raises(InputError, match="--resume"):
        run_sweep(spec, copy, workers=1, processes=False, progress=False)
    report = run_sweep(spec, copy, workers=1, processes=False, progress=False, resume=True)
    assert (report.n_skipped, report.n_run, report.n_error) == (6, 6, 6)  # the ok ones are not run again
    df = read_results(copy)
    assert len(df) == 12 and df["case_id"].is_unique


def test_interrupted_sweep_keeps_its_parts_and_resume_finishes_only_the_rest(tmp_path):
    spec = small_spec(speed_kmh=[40, 60, 80], seed=[1, 2])
    out = tmp_path / "out"

    def stop_after_two(p):
        if p.done >= 2:
            raise KeyboardInterrupt  # the user's Ctrl-C, two tasks in

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, workers=1, processes=False, progress=False, batch_size=1, on_progress=stop_after_two)
    assert not (out / RESULTS_FILE).exists()
    parts = sorted((out / PARTS_DIR).glob("part-*.parquet"))
    assert len(parts) == 2
    first = read_results(out)  # the parts are readable results already
    assert len(first) == 2 and (first["status"] == "ok").all()
    report = run_sweep(spec, out, workers=1, processes=False, progress=False, batch_size=1, resume=True)
    assert (report.n_skipped, report.n_run, report.n_ok) == (2, 4, 4)
    df = pd.read_parquet(out / RESULTS_FILE)
    assert list(df["case_id"]) == [c.case_id for c in spec.cases()]
    assert (df["status"] == "ok").all()
    # rows of the first run kept as they were (not re-run): same wall time
    kept = df.set_index("case_id").loc[first["case_id"], "wall_s"].to_numpy()
    np.testing.assert_array_equal(kept, first["wall_s"].to_numpy())


def test_consolidation_deduplicates_and_prefers_ok(tmp_path):
    spec = small_spec(seed=[1, 2, 3])
    out = tmp_path / "out"
    run_sweep(spec, out, workers=1, processes=False, progress=False, batch_size=1)
    results = out / RESULTS_FILE
    df = pd.read_parquet(results)
    # a killed consolidation leaves parts that are already in results.parquet; an old error row for an ok case
    (out / PARTS_DIR).mkdir(exist_ok=True)
    shutil.copy(results, out / PARTS_DIR / "part-00000000000000000001-aaaaaaaa.parquet")
    err = df.iloc[:1].copy()
    err["status"], err["error"] = "error", "RuntimeError: older attempt"
    err.to_parquet(out / PARTS_DIR / "part-00000000000000000002-bbbbbbbb.parquet", index=False)
    consolidate(out)
    merged = pd.read_parquet(results)
    assert len(merged) == 3 and merged["case_id"].is_unique and (merged["status"] == "ok").all()
    pd.testing.assert_frame_equal(merged, df)


def test_summaries(local_sweep, tmp_path):
    _, out, *_ = local_sweep
    df = read_results(out)
    table = summ.summarize(df)
    assert list(table["speed_kmh"]) == [40.0, 40.0, 80.0, 80.0]  # default groups: swept parameters but seed
    assert list(table["n_ok"]) == [0, 3, 0, 3] and list(table["n_error"]) == [3, 0, 3, 0]
    ok = df[(df["status"] == "ok") & (df["speed_kmh"] == 80.0)]
    row = table[(table["speed_kmh"] == 80.0) & (table["vehicle_overrides.c_z"] == 1800.0)].iloc[0]
    assert row["aw_seat_z_mean"] == pytest.approx(ok["aw_seat_z"].mean(), rel=1e-15)
    assert row["aw_seat_z_std"] == pytest.approx(ok["aw_seat_z"].std(ddof=1), rel=1e-15)
    by_speed = summ.summarize(df, by=["speed_kmh"], metrics=["std_body_z_acc"])
    assert list(by_speed.columns) == ["speed_kmh", "n_ok", "n_error", "std_body_z_acc_mean", "std_body_z_acc_std"]
    with pytest.raises(InputError, match="did you mean 'speed_kmh'"):
        summ.summarize(df, by=["speed"])
    fig = summ.plot_metric(df, metric="aw_body_z", path=tmp_path / "aw.png")
    assert (tmp_path / "aw.png").stat().st_size > 1000
    ax = fig.axes[0]
    assert ax.get_xlabel() == "speed_kmh" and ax.get_ylabel() == "aw_body_z [m/s^2] (mean ± std)"
    assert len(ax.lines) >= 1


def test_long_sweeps_consolidate_along_the_way(tmp_path, monkeypatch):
    from chassiskit.study.sweep import run

    monkeypatch.setattr(run, "CONSOLIDATE_EVERY", 2)
    out = tmp_path / "out"
    seen = []

    def look(p):
        seen.append(((out / RESULTS_FILE).exists(), len(list((out / PARTS_DIR).glob("part-*.parquet")))))

    spec = small_spec(seed=[1, 2, 3, 4, 5])
    run_sweep(spec, out, workers=1, processes=False, progress=False, batch_size=1, on_progress=look)
    assert seen == [(False, 1), (True, 0), (True, 1), (True, 0), (True, 1)]
    df = pd.read_parquet(out / RESULTS_FILE)
    assert list(df["case_id"]) == [c.case_id for c in spec.cases()] and (df["status"] == "ok").all()
