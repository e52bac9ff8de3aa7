"""`chassiskit reproduce --quick` end to end, its summary's structure and values, the verdicts'
wiring, the verified design cache, and nothing partial on failure.

Reference values: paper A Table 2 and Sec. 4 (Wu 2014; chassiskit.reproduce.wu2014.table2.PAPER_TABLE2,
PAPER_CYCLE_MS), paper B Table 2 (Guo, Li & Jing 2011; chassiskit.reproduce.guo2011.runs.PAPER_B_TABLE2),
both as printed in the papers (see /work/shared/notes/seed-digest.md).
"""

from __future__ import annotations

import html as _html
import json
import math
import re

import numpy as np
import pytest

from chassiskit.cli import main
from chassiskit.reproduce import run as R
from chassiskit.reproduce import verdicts as V
from chassiskit.reproduce.guo2011.runs import PAPER_B_TABLE2
from chassiskit.reproduce.guo2011.verdicts import PAPER_B_TOL
from chassiskit.reproduce.wu2014.signals import std_standard_error
from chassiskit.reproduce.wu2014.table2 import PAPER_CYCLE_MS, PAPER_TABLE2
from chassiskit.reproduce.wu2014.verdicts import REDUCTION_TOL_PP
from chassiskit.study import design_cache as dc

FIGURES = {"a_fig05_cycle_time.png", "a_fig06_seat_z_acc.png", "a_fig07_body_z_acc.png", "a_fig08_body_y_acc.png",
           "a_fig09_body_pitch_acc.png", "a_fig10_body_roll_acc.png", "a_fig11_body_yaw_acc.png", "a_road_psd.png",
           "a_road_to_seat.png", "a_table2_reductions.png", "a_period_study.png", "a_pareto.png", "b_fig04_07_sweep.png", "b_moving_axis.png",
           "b_rig_intervals.png", "b_rig_sweep.png", "b_table2_errors.png", "b_table2_noisy_intervals.png",
           "b_table2_noisy_sweep.png"}


def design_cache_dir(request, tmp_path_factory):
    """A design cache that persists across pytest runs (pytest's cache folder) when available."""
    cache = getattr(request.config, "cache", None)
    return cache.mkdir("chassiskit-designs") if cache is not None else tmp_path_factory.mktemp("designs")


@pytest.fixture(scope="module")
def quick_run(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "out"
    cache = design_cache_dir(request, tmp_path_factory)
    status = main(["reproduce", "--out", str(out), "--quick", "--cache-dir", str(cache)])
    summary = json.loads((out / "summary.json").read_text())
    return {"status": status, "out": out, "summary": summary, "cache": cache}


def test_files_written(quick_run):
    out = quick_run["out"]
    assert quick_run["status"] == 0
    assert (out / "report.html").stat().st_size > 10_000
    names = {p.name for p in (out / "figures").glob("*.png")}
    assert names == FIGURES
    from PIL import Image

    for n in FIGURES:
        with Image.open(out / "figures" / n) as im:
            w, h = im.size
            assert im.format == "PNG" and w >= 400 and h >= 200, n
    # Nothing left over from the temporary folder.
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]


def test_summary_paper_a_structure_and_values(quick_run):
    s = quick_run["summary"]
    assert s["settings"]["quick"] is True
    assert s["settings"]["duration_s"] == pytest.approx(6.0, abs=0)
    rows = s["paper_a"]["table2"]
    assert [r["channel"] for r in rows] == [p[0] for p in PAPER_TABLE2]
    for r, (ch, label, full, hier, red) in zip(rows, PAPER_TABLE2):
        assert set(r) >= {"channel", "paper_full", "paper_hier", "ours_passive", "ours_hinf", "ours_hierarchical"}
        assert (r["paper_full"], r["paper_hier"], r["paper_reduction_pct"]) == (full, hier, red)
        # The paper's reduction column is its own arithmetic to 0.1 points.
        assert 100 * (1 - hier / full) == pytest.approx(red, abs=0.06)
        for k in ("ours_passive", "ours_hinf", "ours_hierarchical", "ours_hierarchical_variant", "stationary_passive"):
            assert math.isfinite(r[k]) and r[k] > 0, (ch, k)
        assert r["ours_reduction_pct"] == pytest.approx(100 * (1 - r["ours_hierarchical"] / r["ours_hinf"]), rel=1e-12)
        assert r["ours_variant_reduction_pct"] == pytest.approx(
            100 * (1 - r["ours_hierarchical_variant"] / r["ours_hinf"]), rel=1e-12)
        # Passive std of a 6 s run against the exact stationary std: within 3 standard errors.
        assert r["ours_passive"] == pytest.approx(r["stationary_passive"], rel=3 * r["passive_std_rel_se"])
    cyc = s["paper_a"]["control_cycle_ns"]
    for k in ("hinf", "hierarchical", "hierarchical_variant", "paper_upper_level_only"):
        assert 10.0 < cyc[k] < 1e6, k  # between 10 ns and 1 ms per cycle in the compiled kernel
    assert s["paper_a"]["paper_cycle_ms"] == PAPER_CYCLE_MS
    ratio = s["paper_a"]["cycle_ratio_hier_over_hinf"]
    assert ratio["paper"] == pytest.approx(11.63 / 39.52, rel=1e-12)
    assert ratio["ours"] == pytest.approx(cyc["hierarchical"] / cyc["hinf"], rel=1e-12)
    # the same laws exported to C99 and timed (ride export-c; the compare-to-Python checks are
    # tests/ride/test_export_c.py); CI installs a compiler, so the C times are there
    c_ns = s["paper_a"]["c_cycle_ns"]
    assert set(c_ns) == {"hinf", "hierarchical"} and all(1.0 < v < 1e6 for v in c_ns.values())
    assert ratio["ours_c"] == pytest.approx(c_ns["hierarchical"] / c_ns["hinf"], rel=1e-12)
    agree = abs(ratio["ours_c"] / ratio["paper"] - 1) <= 0.1  # the rule of relative_verdict, as for a.fig5.ratio
    assert _v(s, "a.fig5.c")["status"] == ("agrees" if agree else "differs")
    sch = s["paper_a"]["schemes"]
    assert set(sch) == {"passive", "hinf", "hierarchical", "hierarchical_variant"}
    for k, v in sch.items():
        assert 0.0 <= v["limits"]["force_saturated_frac"] <= 1.0
        assert v["iso2631"]["seat_z_aw"] > 0
    assert sch["passive"]["limits"]["force_saturated_frac"] == 0.0
    # Both hierarchical runs (ours) are stable; the paper-literal local designs are not, at wu2014's yaw inertia.
    assert sch["hierarchical"]["closed_loop_spectral_radius"] < 1.0
    assert sch["hierarchical_variant"]["closed_loop_spectral_radius"] < 1.0
    rad = s["paper_a"]["spectral_radius_by_mix"]
    assert max(rad["robust"].values()) < 1.0 and rad["paper"]["hinf x8"] > 1.0
    sweep = s["paper_a"]["yaw_inertia_sweep"]
    assert all(v["robust"] < 1.0 for v in sweep.values()) and sweep["615"]["paper"] > 1.0
    abl = s["paper_a"]["ablation"]
    assert len(abl) == 8 and "end-stop guard off (the linear law alone)" in abl and all(math.isfinite(v["closed_loop_spectral_radius"]) for v in abl.values())
    # the ablation's default row is the hierarchical run itself (same road, same law)
    assert next(iter(abl.values()))["std"]["seat_z_acc"] == pytest.approx(sch["hierarchical"]["std"]["seat_z_acc"], rel=1e-12)
    assert sch["hinf"]["closed_loop_spectral_radius"] < 1.0
    assert sch["hinf"]["gamma"] > 0
    # Road: the driven stretch fits its ISO 8608 class.
    road = s["paper_a"]["road"]
    assert road["vertical"]["class"] == "D" and road["lateral"]["class"] == "A"
    assert road["vertical"]["class_gd0"] == pytest.approx(1024e-6, rel=1e-12)  # 16e-6 * 4^3, ISO 8608
    assert road["vertical"]["length_m"] == pytest.approx(6.0 * 60 / 3.6, rel=1e-3)
    modes = s["paper_a"]["modes"]
    assert len(modes) >= 14 and all(m["frequency_hz"] > 0 for m in modes)


def test_summary_paper_b_values(quick_run):
    rows = quick_run["summary"]["paper_b"]["table2"]
    assert [r["parameter"] for r in rows] == list(PAPER_B_TABLE2)
    for r in rows:
        sym, design, paper = PAPER_B_TABLE2[r["parameter"]]
        assert set(r) >= {"parameter", "design", "paper", "ours_axis", "ours_paper_method"}
        assert (r["design"], r["paper"], r["symbol"]) == (design, paper, sym)
        # The exact fit recovers the noise-free synthesized design; the paper's method within its stated accuracy.
        assert r["ours_axis"] == pytest.approx(design, abs=1e-6)
        tol = 0.05 if r["parameter"].endswith("_deg") else 0.5
        assert abs(r["ours_paper_method"] - design) <= tol
    nz = quick_run["summary"]["paper_b"]["table2_noisy"]
    for k, (lo, hi) in nz["axis_ci95"].items():
        assert lo < nz["axis"][k] < hi
        assert nz["covered"]["axis"][k] == (lo <= nz["truth"][k] <= hi)
    for k, (sym, design, paper) in PAPER_B_TABLE2.items():
        assert nz["truth"][k] == pytest.approx(design, abs=1e-9)
        # with 0.02 deg / 0.2 mm noise the exact fit stays within a few noise levels of the design
        assert nz["axis"][k] == pytest.approx(design, abs=0.1 if k.endswith("_deg") else 1.0)
    rl = quick_run["summary"]["paper_b"]["rig_like"]
    for k, (lo, hi) in rl["axis_ci95"].items():
        assert lo < rl["axis"][k] < hi
        assert rl["covered"][k] == (lo <= rl["truth"][k] <= hi)
    mv = quick_run["summary"]["paper_b"]["moving_axis"]
    assert max(mv["virtual_max_abs_error"].values()) < 0.1
    assert max(mv["fixed_axis_max_abs_error"]["axis"].values()) > 1.0


def _v(summary, vid):
    return next(v for v in summary["verdicts"] if v["id"] == vid)


def test_verdicts_follow_the_numbers(quick_run):
    s = quick_run["summary"]
    rows = s["paper_a"]["table2"]
    assert all(v["status"] in ("agrees", "differs", "note") for v in s["verdicts"])
    assert s["verdict_counts"]["agrees"] + s["verdict_counts"]["differs"] + s["verdict_counts"]["note"] == len(s["verdicts"])
    for r in rows:
        dev = 100 * (r["ours_hinf"] / r["paper_full"] - 1)
        assert _v(s, f"a.table2.hinf.{r['channel']}")["status"] == ("agrees" if abs(dev) <= V.MATCH_TOL_PCT else "differs")
    within = all(abs(r["ours_reduction_pct"] - r["paper_reduction_pct"]) <= REDUCTION_TOL_PP for r in rows)
    v = _v(s, "a.reduction.ours")
    assert v["status"] == ("agrees" if within else "differs")
    assert ("NOT reproduced" in v["text"]) == (not within)
    rad = s["paper_a"]["spectral_radius_by_mix"]
    v = _v(s, "a.stability")
    assert v["status"] == ("agrees" if max(rad["robust"].values()) < 1 else "differs")
    assert f"{rad['paper']['hinf x8']:.4f}" in v["text"] and "unstable" in v["text"]
    assert _v(s, "a.upper_level")["status"] == "note"
    r = s["paper_a"]["cycle_ratio_hier_over_hinf"]
    assert _v(s, "a.fig5.ratio")["status"] == ("agrees" if abs(r["ours"] / r["paper"] - 1) <= 0.1 else "differs")
    for row in s["paper_b"]["table2"]:
        tol = PAPER_B_TOL["deg" if row["parameter"].endswith("_deg") else "mm"]
        ok = abs(row["ours_paper_method"] - row["paper"]) <= tol
        assert _v(s, f"b.table2.vs_paper.{row['parameter']}")["status"] == ("agrees" if ok else "differs")


def test_report_page(quick_run):
    html = (quick_run["out"] / "report.html").read_text(encoding="utf-8")
    assert html.count("<img ") == len(FIGURES)
    assert html.count('src="data:image/png;base64,') == len(FIGURES)
    assert not re.search(r'(src|href)="(https?:)?//', html)  # nothing fetched from the network
    for text in ("11.63", "39.52", "0.37", "5.51", "26.3", "5.06", "12.68", "81.46", "Table 2", "Fig. 5", "Fig. 11",
                 "moving axis", "ISO 2631", "paper-literal scheme", "Ablation"):
        assert text in html, text
    for v in quick_run["summary"]["verdicts"]:
        assert _html.escape(v["text"], quote=True) in html, v["id"]
    if quick_run["summary"]["paper_a"]["schemes"]["hierarchical"]["closed_loop_spectral_radius"] > 1:
        assert "is NOT reproduced" in html


def test_relative_verdict_wording():
    v = V.relative_verdict("x", "s", "seat", 0.3767, 0.37, ("r",))
    assert v["status"] == "agrees" and "within 1.8 %" in v["text"]
    v = V.relative_verdict("x", "s", "body", 1.802, 5.51, ("units not printed",))
    assert v["status"] == "differs" and "-67.3 %" in v["text"] and "units not printed" in v["text"]
    assert V.relative_verdict("x", "s", "nan", float("nan"), 1.0)["status"] == "differs"


def test_std_standard_error_white_noise(rng):
    # White noise of variance s^2: G = 2 s^2 / fs on [0, fs/2], so Var(s^2) = (1/T) int G^2 df = 2 s^4 / n
    # and SE(s)/s = sqrt(2 / n) / 2 = 1 / sqrt(2 n).
    n = 200_000
    y = rng.normal(size=n)
    assert std_standard_error(y, 1e-3, 1024) == pytest.approx(1.0 / math.sqrt(2 * n), rel=0.05)


def test_design_cache_reverifies_and_rejects(quick_run, car):
    from chassiskit.ride.control import hierarchical
    from chassiskit.ride.quartercar import split

    cache = dc.DesignCache(quick_run["cache"])
    qc = hierarchical.design_quarter_car(split(car)[0][0], "robust")  # the one vertical design
    w = hierarchical.HierarchicalOptions.body_acc_weight
    plant = hierarchical.quarter_car_plant(qc, w, "robust")
    key = cache.key("quarter_car", (qc, w, "robust", 1.0), {}, plant)
    assert cache.has(key)  # stored by the quick run
    d, seconds = cache.load(key, plant)
    assert seconds > 0
    fresh = hierarchical.quarter_car_design_timed.__wrapped__(qc, w, "robust", 1.0)[0]  # the uncached synthesis
    assert d.gamma_verified == pytest.approx(fresh.gamma_verified, rel=dc.GAMMA_RTOL)
    assert np.max(np.linalg.eigvals(np.asarray(d.closed_loop.A)).real) < 0
    # A tampered file (gamma changed by 1 %) is rejected and deleted.
    tmp = dc.DesignCache(quick_run["cache"] / "tampered")
    tmp.store(key, d, seconds)
    p = tmp.path(key)
    with np.load(p) as z:
        arrays = {k: np.array(z[k]) for k in z.files}
    meta = json.loads(str(arrays["meta"]))
    meta["gamma_verified"] *= 1.01
    arrays["meta"] = np.array(json.dumps(meta))
    np.savez(p, **arrays)
    assert tmp.load(key, plant) is None and not p.exists()
    assert tmp.stats.rejected == 1
    # An unstable controller is rejected too.
    tmp.store(key, d, seconds)
    with np.load(p) as z:
        arrays = {k: np.array(z[k]) for k in z.files}
    arrays["A"] = -arrays["A"]
    np.savez(p, **arrays)
    assert tmp.load(key, plant) is None


def test_sampled_design_cache_reverifies_in_discrete_time_and_rejects(tmp_path, car):
    """A design for a control period comes back from the cache with the same controller and
    discrete-time norm (re-measured by AB13DD on the zero-order-hold plant); a stored norm 1 %
    off, or a controller that misses the body-mass range it was made for, is rejected and deleted."""
    from chassiskit.ride.control import hierarchical, quarter_car_designs as qcd
    from chassiskit.ride.quartercar import split

    lat_qc = hierarchical.design_quarter_car(split(car)[1][0], "robust")
    args = (lat_qc, 0.012, 0.012, hierarchical.HierarchicalOptions.body_acc_weight, "robust", qcd.sampled_mass_range(car, "y"))
    cache = dc.DesignCache(tmp_path)
    d1, s1 = cache.quarter_car_sampled(*args)
    assert cache.stats.misses == 1 and len(list(tmp_path.glob("*.npz"))) == 1
    fresh = dc.DesignCache(tmp_path)
    d2, s2 = fresh.quarter_car_sampled(*args)
    assert fresh.stats.hits == 1 and fresh.stats.misses == 0 and s2 == pytest.approx(s1)
    np.testing.assert_array_equal(np.asarray(d2.controller.A), np.asarray(d1.controller.A))
    assert d2.controller.dt == pytest.approx(0.012)
    assert d2.check.norm == pytest.approx(d1.check.norm, rel=dc.GAMMA_RTOL)
    assert d2.check.spectral_radius == pytest.approx(d1.check.spectral_radius, rel=1e-9)
    (p,) = tmp_path.glob("*.npz")
    with np.load(p) as z:
        good = {k: np.array(z[k]) for k in z.files}
    plant = hierarchical.quarter_car_plant(lat_qc, args[3], "robust")
    key = p.stem
    meta = json.loads(str(good["meta"]))
    meta["norm"] *= 1.01
    np.savez(p, **{**good, "meta": np.array(json.dumps(meta))})
    assert fresh.load_sampled(key, plant, 2, 1, 0.012, 0.012) is None and not p.exists()
    # the same controller checked against a wider body-mass range than it was made for (15 kg: below
    # the 43 kg yaw mode, where no design for 12 ms is stable, see quarter_car_designs)
    np.savez(p, **good)
    too_wide = lambda K: qcd.robust_margin(K, lat_qc, "robust", latency_s=0.012, mass_range_kg=(15.0, 5000.0)) < 0
    assert fresh.load_sampled(key, plant, 2, 1, 0.012, 0.012, too_wide) is None and not p.exists()


def test_design_cache_is_passed_not_installed(tmp_path, monkeypatch):
    """The reproduction passes its cache as the laws' design provider: no control-module function is
    replaced during the run (their ids are the same at every step) and the cache is the one asked."""
    from chassiskit.ride.control import centralized, hierarchical

    names = [(centralized, "design_timed"), (centralized, "sampled_design_timed"),
             (hierarchical, "quarter_car_design_timed"), (hierarchical, "quarter_car_sampled_design_timed")]
    before = [id(getattr(m, n)) for m, n in names]
    seen = []

    def boom(s, step, background, designs=None):
        seen.append(designs)
        assert [id(getattr(m, n)) for m, n in names] == before
        raise RuntimeError("stop after the set-up")

    monkeypatch.setattr(R, "run_paper_b", lambda s: None)
    monkeypatch.setattr(R, "run_paper_a", boom)
    with pytest.raises(RuntimeError):
        R.reproduce(tmp_path / "out", quick=True, cache_dir=tmp_path / "designs", background=False)
    assert isinstance(seen[0], dc.DesignCache) and seen[0].directory == tmp_path / "designs"
    assert [id(getattr(m, n)) for m, n in names] == before


def test_failure_leaves_nothing(tmp_path, monkeypatch):
    def boom(s):
        raise RuntimeError("simulated failure")

    monkeypatch.setattr(R, "run_paper_b", boom)
    out = tmp_path / "out"
    with pytest.raises(RuntimeError):
        R.reproduce(out, quick=True, cache_dir=tmp_path / "designs", background=False)
    assert list(tmp_path.iterdir()) == []


def test_out_is_a_file_exit_2(tmp_path, capsys):
    f = tmp_path / "taken"
    f.write_text("x")
    assert main(["reproduce", "--out", str(f), "--quick", "--no-cache"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a folder" in err[0]


def test_failure_stops_the_background_synthesis(tmp_path, monkeypatch):
    import time

    def boom(s):
        raise RuntimeError("simulated failure")

    started = []

    class Recorded(dc.Background):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            started.append(self)

    monkeypatch.setattr(R, "run_paper_b", boom)
    monkeypatch.setattr(dc, "Background", Recorded)
    t0 = time.perf_counter()
    with pytest.raises(RuntimeError):
        R.reproduce(tmp_path / "out", quick=True, cache_dir=tmp_path / "designs")  # cold cache: a worker starts
    assert time.perf_counter() - t0 < 30.0  # it did not wait for the synthesis
    assert len(started) == 2  # the centralized design, and the studies' centralized designs
    for job in started:
        assert not job.process.is_alive() and job.process.exitcode != 0  # terminated
    assert not (tmp_path / "out").exists()
    assert not list(tmp_path.glob("designs/*.npz"))


def test_summary_paper_experiment_contract(quick_run):
    """paper_a.paper_experiment and paper_a.seeds (keys as docs/report.md lists them); numbers re-derived from a run
    through the API with the same flags (independent of the summary code)."""
    from chassiskit import vehicle
    from chassiskit.ride import road
    from chassiskit.study.case import Case, run_case
    from chassiskit.reproduce.wu2014.experiment import interval

    s = quick_run["summary"]["paper_a"]
    pe = s["paper_experiment"]
    assert pe["control_period_s"] == {"hinf": pytest.approx(0.040), "hierarchical": pytest.approx(0.012)}
    chans = ["seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc"]
    assert [r["channel"] for r in pe["table2"]] == chans
    assert set(pe["table2"][0]) == {"channel", "paper_full", "paper_hier", "ours_hinf", "ours_hierarchical",
                                    "ours_reduction_pct"}
    assert pe["table2"][0]["paper_full"] == 0.37 and pe["table2"][0]["paper_hier"] == 0.31
    seeds = s["seeds"]
    assert seeds["seeds"] == [1, 2, 3] == pe["seeds"]
    # seat row re-run: centralized at 40 ms and hierarchical at 12 ms, latency = period, 0.02 s road
    car = vehicle.preset("wu2014")
    red = []
    for seed in seeds["seeds"]:
        spec = road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60, duration_s=6.0, seed=seed, sample_s=0.02)
        h = run_case(Case(car, "hinf", road=spec, control_period_s=0.04, latency_s=0.04))[1]
        g = run_case(Case(car, "hierarchical", road=spec, control_period_s=0.012, latency_s=0.012))[1]
        assert h["closed_loop_spectral_radius"] < 1 and g["closed_loop_spectral_radius"] < 1
        red.append(100 * (1 - g["std"]["seat_z_acc"] / h["std"]["seat_z_acc"]))
    m, lo, hi = interval(red)
    row = seeds["table2"][0]
    assert row["ours_reduction_pct_mean"] == pytest.approx(m, rel=1e-6)
    assert row["ours_reduction_pct_ci95"] == [pytest.approx(lo, rel=1e-6), pytest.approx(hi, rel=1e-6)]
    # a verdict per channel, "agrees" only when the paper's value is in the interval or within 5 pp
    v = {x["id"]: x for x in quick_run["summary"]["verdicts"] if x["id"].startswith("a.experiment.")}
    assert len(v) == 6
    for r in seeds["table2"]:
        lo, hi = r["ours_reduction_pct_ci95"]
        ok = lo <= r["paper_reduction_pct"] <= hi or abs(r["ours_reduction_pct_mean"] - r["paper_reduction_pct"]) <= 5.0
        assert (v[f"a.experiment.{r['channel']}"]["status"] == "agrees") == ok


def test_summary_period_study_contract_and_a_row_equals_ride_simulate(quick_run, tmp_path):
    """paper_a.period_study (as docs/report.md describes it): both schemes at 1, 2, 5, 10, 12, 20, 40 ms, latency 0
    and = period; every design present is stable; a row equals `ride simulate` with the same flags
    (relative 1e-6)."""
    rows = quick_run["summary"]["paper_a"]["period_study"]
    keys = {"scheme", "control_period_s", "latency_s", "std", "seat_z_aw", "susp_travel_rms_m", "tire_defl_rms_m",
            "force_saturated_frac", "closed_loop_spectral_radius"}
    assert all(keys <= set(r) for r in rows)
    grid = sorted({round(r["control_period_s"] * 1e3, 6) for r in rows})
    assert grid == [1, 2, 5, 10, 12, 20, 40]
    assert len(rows) == 2 * 7 * 2
    for r in rows:
        assert r["latency_s"] in (0.0, r["control_period_s"])
        if r["std"] is not None:
            assert r["closed_loop_spectral_radius"] < 1.0
    # the centralized scheme has a design at every period and latency
    assert all(r["std"] is not None for r in rows if r["scheme"] == "hinf")
    row = next(r for r in rows if r["scheme"] == "hierarchical" and r["control_period_s"] == pytest.approx(0.005)
               and r["latency_s"] > 0)
    out = tmp_path / "row.json"
    assert main(["ride", "simulate", "--controller", "hierarchical", "--road-class", "D", "--lateral-class", "A",
                 "--speed-kmh", "60", "--duration-s", "6", "--seed", "1", "--control-period-s", "0.005",
                 "--latency-s", "0.005", "--json-out", str(out)]) == 0
    body = json.loads(out.read_text())
    for ch, v in row["std"].items():
        assert body["std"][ch] == pytest.approx(v, rel=1e-6)
    assert body["iso2631"]["seat_z_aw"] == pytest.approx(row["seat_z_aw"], rel=1e-6)
    travel = math.sqrt(sum(body["rms"][f"susp_travel_{i}"] ** 2 for i in range(1, 5)) / 4)
    assert travel == pytest.approx(row["susp_travel_rms_m"], rel=1e-6)
    assert body["closed_loop_spectral_radius"] == pytest.approx(row["closed_loop_spectral_radius"], rel=1e-9)


def test_summary_pareto_contract_and_default_designs(quick_run):
    """paper_a.pareto (as docs/report.md describes it): every weight of pareto.WEIGHT_SCALES has a verified design
    in each scheme; the weight-1 designs are the default ones, so their seat a_w equals the equal-period table's
    (computed on another path); the centralized front is swept until its force saturation reaches 1 %."""
    from chassiskit.reproduce.wu2014 import pareto as pa

    s = quick_run["summary"]["paper_a"]
    rows = s["pareto"]
    assert all({"scheme", "weight", "seat_z_aw", "susp_travel_rms_m", "tire_defl_rms_m", "force_saturated_frac"}
               <= set(r) for r in rows)
    for scheme in ("hinf", "hierarchical"):
        mine = [r for r in rows if r["scheme"] == scheme]
        assert sorted(r["weight"] for r in mine) == sorted(pa.WEIGHT_SCALES)
        default = next(r for r in mine if r["weight"] == 1.0)
        assert default["seat_z_aw"] == pytest.approx(s["schemes"][scheme]["iso2631"]["seat_z_aw"], rel=1e-9)
        # every weight has a design (hierarchical x3 and above: their designs for 1 ms on a heavier design
        # body, quarter_car_designs.SAMPLED_DESIGN_MASSES_KG); a larger comfort weight buys comfort
        assert all(r["seat_z_aw"] is not None for r in mine), [r.get("design_error") for r in mine]
        lo, hi = min(mine, key=lambda r: r["weight"]), max(mine, key=lambda r: r["weight"])
        assert hi["seat_z_aw"] < 0.8 * lo["seat_z_aw"]
    hinf = sorted((r for r in rows if r["scheme"] == "hinf"), key=lambda r: r["weight"])
    assert hinf[-1]["force_saturated_frac"] >= pa.SATURATION_MAX > hinf[0]["force_saturated_frac"]
    ids = {v["id"] for v in quick_run["summary"]["verdicts"]}
    assert {"a.pareto.susp_travel_rms_m", "a.pareto.tire_defl_rms_m", "a.pareto.both", "a.pareto.reverse.susp_travel_rms_m",
            "a.pareto.reverse.tire_defl_rms_m", "a.pareto.reverse.both", "a.period.stable"} <= ids


def test_pareto_weight_without_a_design_is_a_gap():
    """A weight whose design cannot be verified is a row without metrics: left out of the fronts
    and the matched comparison, counted in the verdict (hand-made rows)."""
    from chassiskit.reproduce.wu2014 import pareto as pa

    mk = lambda scheme, k, aw, tv: {"scheme": scheme, "weight": k, "weight_value": k, "seat_z_aw": aw,
                                    "susp_travel_rms_m": tv, "tire_defl_rms_m": tv / 2, "force_saturated_frac": 0.0}
    gap = {"scheme": "hierarchical", "weight": 3.0, "weight_value": 3.0, "design_error": "no design", "seat_z_aw": None,
           "susp_travel_rms_m": None, "tire_defl_rms_m": None, "force_saturated_frac": None}
    rows = [mk("hinf", 1.0, 0.2, 0.015), mk("hierarchical", 0.5, 0.25, 0.010), mk("hierarchical", 1.0, 0.21, 0.020), gap]
    xs, ys = pa.front(rows, "hierarchical", "susp_travel_rms_m")
    assert list(xs) == [0.010, 0.020] and list(ys) == [0.25, 0.21]
    m = pa.matched(rows)["susp_travel_rms_m"]
    assert m["other_seat_z_aw"] == pytest.approx(0.23)  # halfway along the front, linear
    texts = [v[3] for v in pa.verdicts(rows, lambda *a: a)]
    assert any("1 weights without a verified design" in t for t in texts)


def test_pareto_front_is_the_non_dominated_designs():
    """front() keeps a design only if no design with less or equal x rides better; matched_both() takes the
    best design within both constraints (hand-made rows; the values follow from the definitions)."""
    from chassiskit.reproduce.wu2014 import pareto as pa

    mk = lambda k, aw, tv, ty, sat=0.0: {"scheme": "hierarchical", "weight": k, "weight_value": k, "seat_z_aw": aw,
                                         "susp_travel_rms_m": tv, "tire_defl_rms_m": ty, "force_saturated_frac": sat}
    ref = {"scheme": "hinf", "weight": 1.0, "weight_value": 3.0, "seat_z_aw": 0.20, "susp_travel_rms_m": 0.016,
           "tire_defl_rms_m": 0.0072, "force_saturated_frac": 0.0}
    rows = [ref, mk(0.5, 0.25, 0.010, 0.0070), mk(1.0, 0.26, 0.012, 0.0071),  # x1 dominated by x0.5
            mk(2.0, 0.18, 0.015, 0.0075), mk(4.0, 0.12, 0.018, 0.0069, sat=0.02)]  # x4 saturates: out
    xs, ys = pa.front(rows, "hierarchical", "susp_travel_rms_m")
    assert list(xs) == [0.010, 0.015] and list(ys) == [0.25, 0.18]
    xs, ys = pa.front(rows, "hierarchical", "tire_defl_rms_m")
    assert list(xs) == [0.0070, 0.0075] and list(ys) == [0.25, 0.18]
    both = pa.matched_both(rows)
    assert both["other_weight"] == 0.5 and both["ratio"] == pytest.approx(0.25 / 0.20)
    rows[1]["tire_defl_rms_m"] = rows[2]["tire_defl_rms_m"] = 0.0080
    assert pa.matched_both(rows)["other_seat_z_aw"] is None


def test_period_effects_split_is_multiplicative():
    """effects(): (1 - total) = (1 - sample rate)(1 - architecture), from hand-made rows."""
    from chassiskit.reproduce.wu2014 import periods as pp

    mk = lambda scheme, P, v: {"scheme": scheme, "control_period_s": P, "latency_s": P, "std": {"seat_z_acc": v}}
    rows = [mk("hinf", 0.04, 0.5), mk("hinf", 0.012, 0.4), mk("hierarchical", 0.012, 0.3)]
    e = pp.effects(rows, {"hinf": 0.04, "hierarchical": 0.012})
    assert e["sample_rate_pct"] == pytest.approx(20.0) and e["architecture_pct"] == pytest.approx(25.0)
    assert e["total_pct"] == pytest.approx(40.0)
    assert pp.effects(rows[:2], {"hinf": 0.04, "hierarchical": 0.012}) is None


def test_student_t_interval_closed_form():
    """Mean +- t_(0.975, n-1) s / sqrt(n); t_(0.975, 2) = 4.302653 (tables)."""
    from chassiskit.reproduce.wu2014.experiment import interval

    m, lo, hi = interval([1.0, 2.0, 3.0])
    assert m == 2.0 and hi - m == pytest.approx(4.302653 * 1.0 / np.sqrt(3), rel=1e-6) and m - lo == pytest.approx(hi - m)


def test_verdict_table_rows(quick_run):
    """chassiskit.reproduce.claims: every verdict in exactly one row; a row's status is ``differs`` when
    one of its verdicts differs, ``note`` when all are notes, else ``agrees``; paper A's experiment as
    the paper ran it comes before the equal-period row; the rows are in the page with their verdict ids."""
    from chassiskit.reproduce.claims import claims

    s = quick_run["summary"]
    rows = claims(s)
    ids = [i for c in rows for i in c.verdict_ids]
    assert sorted(ids) == sorted(v["id"] for v in s["verdicts"])
    by = {v["id"]: v["status"] for v in s["verdicts"]}
    for c in rows:
        st = {by[i] for i in c.verdict_ids}
        assert c.status == ("differs" if "differs" in st else "note" if st == {"note"} else "agrees"), c
    first = [c.verdict_ids[0] for c in rows]
    assert first.index("a.experiment.seat_z_acc") < first.index("a.reduction.ours")
    assert [c.paper for c in rows] == sorted(c.paper for c in rows)  # paper A's rows, then paper B's
    exp = next(c for c in rows if "a.experiment.seat_z_acc" in c.verdict_ids)
    means = [r["ours_reduction_pct_mean"] for r in s["paper_a"]["seeds"]["table2"]]
    assert f"{min(means):+.1f} to {max(means):+.1f} %" in exp.ours and "95 %" in exp.ours
    html = (quick_run["out"] / "report.html").read_text(encoding="utf-8")
    assert html.index('id="verdicts"') < html.index("<nav>") < html.index('id="a-experiment"') < html.index('id="a-table2"')
    for c in rows:
        assert f'data-verdicts="{" ".join(c.verdict_ids)}"' in html
    # a verdict no claim names gets a row of its own
    extra = dict(s, verdicts=s["verdicts"] + [{"id": "a.new.thing", "section": "somewhere", "status": "note",
                                                "text": "A new verdict."}])
    assert claims(extra)[-1].verdict_ids == ("a.new.thing",)


def test_the_nonlinear_car_section(quick_run):
    """The schemes on the car with stops, lift-off and a 10 Hz actuator: their linear side is the equal-period
    comparison's own std, every scheme and Table 2 channel is a row, and the page shows them."""
    pa = quick_run["summary"]["paper_a"]
    rows = pa["nonlinear_car"]
    channels = [r["channel"] for r in pa["table2"]]
    assert [(r["scheme"], r["channel"]) for r in rows] == [(k, ch) for k in ("passive", "hinf", "hierarchical")
                                                           for ch in channels]
    for r in rows:
        assert r["linear_std"] == pa["schemes"][r["scheme"]]["std"][r["channel"]]
        assert r["change_pct"] == pytest.approx(100.0 * (r["nonlinear_std"] / r["linear_std"] - 1.0), rel=1e-12)
        assert 0.0 < r["lift_off_frac"] < 1.0  # paper A's road lifts the Table 1 car's wheels
    from chassiskit.reproduce.wu2014.nonlinear_car import ABLATION_SCHEMES, ABLATIONS

    abl = pa["nonlinear_ablation"]
    assert [(r["ablation"], r["scheme"]) for r in abl] == [(k, s) for k in ABLATIONS for s in ABLATION_SCHEMES]
    html = (quick_run["out"] / "report.html").read_text(encoding="utf-8")
    assert 'id="a-nonlinear"' in html and "10 Hz actuator" in html and "the actuator lag alone" in html
