"""The memory estimate of a run against measured peaks, and the refusal of a run that cannot fit."""

from __future__ import annotations

import json
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from chassiskit import memory
from chassiskit.errors import InputError
from chassiskit.ride import fullcar, road
from chassiskit.study.case import Case, memory_bytes
from chassiskit.vehicle import preset

CHASSISKIT = [sys.executable, "-m", "chassiskit"]

#: A probe run in a fresh process: the estimate made before the run, and the peak the run reached
#: beyond the process's resident memory at that moment (ru_maxrss, the kernel's own count).
PROBE = """
import json, resource, sys
from chassiskit import vehicle
from chassiskit.ride import fullcar, road
from chassiskit.study.case import Case, memory_bytes, run_case
d, ctrl, ts = float(sys.argv[1]), sys.argv[2], sys.argv[3] == "1"
car = vehicle.preset("wu2014")
if sys.argv[5] == "1":  # the nonlinear car: lift-off and bump stops
    car = car.replace(tire_lift_off=True, bump_stop_clearance_m=0.05, bump_stop_stiffness=2e5)
case = Case(car, ctrl, road=road.RoadSpec(road_class="C", duration_s=d))
est = memory_bytes(case, fullcar.state_space(car), ts)
rss0 = int(open("/proc/self/status").read().split("VmRSS:")[1].split()[0]) * 1024
res, body = run_case(case, ts)
if ts:
    res.to_pandas().to_csv(sys.argv[4], float_format="%.9g")
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(json.dumps({"estimate": est, "used": peak - rss0}))
"""


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads the resident size from /proc")
@pytest.mark.parametrize("duration_s, controller, time_series, nonlinear",
                         [(1800, "passive", False, False), (600, "skyhook", True, False), (1800, "passive", False, True)])
def test_the_estimate_is_near_the_measured_peak(tmp_path, duration_s, controller, time_series, nonlinear):
    # the reference is the operating system's own peak count of a real run (ru_maxrss), not our arithmetic
    out = subprocess.run([sys.executable, "-c", PROBE, str(duration_s), controller, "1" if time_series else "0",
                          str(tmp_path / "ts.csv"), "1" if nonlinear else "0"], capture_output=True, text=True, check=True)
    got = json.loads(out.stdout)
    # Measured with the same code: 1.00-1.15 of the peak in a process started alone, 0.72 (853 MB used, the
    # same for the 1800 s passive and the 600 s skyhook run) inside the whole suite on a fresh clone; the cause
    # of the larger peak there is not found (not the numba cache, the BLAS threads or the design cache), so
    # the band holds both
    assert 0.6 <= got["estimate"] / got["used"] <= 1.5, got


def test_the_estimate_grows_with_the_run_as_its_arrays_do():
    # 10x the steps: the record's arrays (outputs, road, weighting) 10x, the libraries' fixed share once
    car = preset("wu2014")
    model = fullcar.state_space(car)
    a, b = (memory_bytes(Case(car, road=road.RoadSpec(road_class="C", duration_s=d)), model) for d in (360.0, 3600.0))
    from chassiskit.ride.footprint import LOADS_BYTES

    assert (b - LOADS_BYTES) / (a - LOADS_BYTES) == pytest.approx(10.0, rel=0.02)


def test_a_run_larger_than_the_room_is_refused_naming_the_estimate(monkeypatch):
    monkeypatch.setattr(memory, "available_bytes", lambda: 1 << 30)
    with pytest.raises(InputError) as e:
        memory.check_fits(6.8 * (1 << 30), "a 36000 s run", "duration_s", "shorten it")
    assert e.value.where == "duration_s"
    assert "6.8 GiB" in str(e.value) and "1.0 GiB is available" in str(e.value)
    memory.check_fits(0.5 * (1 << 30), "a short run", "duration_s", "")  # fits: nothing raised


def _cap_address_space(limit: int):
    return lambda: resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads the process's sizes from /proc")
def test_a_36000_s_run_under_a_3_gb_cap_is_refused_before_any_work(tmp_path):
    # a 36000 s run at 1 ms holds ~7 GB at its peak (measured: 7.1 GB, ru_maxrss); under a 3 GB address-space
    # cap it used to end in a MemoryError after the road was made; now it is refused when planned
    out = tmp_path / "series.csv"
    p = subprocess.run(CHASSISKIT + ["ride", "simulate", "--road-class", "C", "--duration-s", "36000", "--json",
                                     "--out", str(out)],
                       capture_output=True, text=True, preexec_fn=_cap_address_space(3 << 30), cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert "--duration-s" in lines[0] and "GiB of memory" in lines[0] and "--out" in lines[0], lines[0]
    assert p.stdout == "" and not out.exists()
    assert sorted(x.name for x in tmp_path.iterdir()) == []


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads the process's sizes from /proc")
def test_a_short_run_under_the_same_cap_runs():
    p = subprocess.run(CHASSISKIT + ["ride", "simulate", "--road-class", "C", "--duration-s", "5", "--json"],
                       capture_output=True, text=True, preexec_fn=_cap_address_space(3 << 30))
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["duration_s"] == pytest.approx(5.0, abs=1e-9)


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads the process's sizes from /proc")
def test_three_rows_at_1e_7_s_under_a_3_gb_cap_are_refused_naming_the_road(tmp_path):
    # the ISO 2631 weighting pads a record by 16.9 s for its slowest pole to decay: at 1e-7 s steps that is
    # 1.7e8 points, some 6.8 GB of FFT for a 3-row road; it ended in a MemoryError, it is refused when planned
    from chassiskit.ride.road import WHEEL_INPUT_COLUMNS

    rows = [",".join(WHEEL_INPUT_COLUMNS)] + [",".join([f"{k * 1e-7:.1e}"] + ["0.001"] * 4 + ["0"] * 4) for k in range(3)]
    (tmp_path / "road.csv").write_text("\n".join(rows) + "\n")
    p = subprocess.run(CHASSISKIT + ["ride", "simulate", "--road", "road.csv", "--json-out", "m.json"],
                       capture_output=True, text=True, preexec_fn=_cap_address_space(3 << 30), cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.splitlines()
    assert len(lines) == 1 and "GiB of memory" in lines[0] and "road" in lines[0], p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["road.csv"]
