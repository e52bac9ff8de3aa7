"""Running cases on a worker: a batch of cases in, one result row per case out (never raising
for a failing case), and the plan of which cases share a batch.

Cases that differ only in their road seed share a batch: the first runs through
:func:`chassiskit.study.case.run_case` (the single-run path, which also measures the law's
cycle time), the rest through the batched kernel :func:`chassiskit.ride.batch.simulate_batch`
with the very law that run built; the first case is in the batch too, and the batch is
used only if it reproduces the single run (else its cases run one by one).
"""

from __future__ import annotations

import math
import time
from typing import Any, Mapping, Sequence

from ...errors import InputError
from ...ride import road as _road
from .cases import CaseSpec

def metric_columns() -> list[str]:
    """The metric columns of a results table, in order."""
    from ...ride.fullcar import OUTPUTS

    return ([f"std_{ch}" for ch in OUTPUTS] + ["aw_seat_z", "aw_body_z", "aw_body_y", "vdv_seat_z",
             "susp_travel_exceed_frac", "tire_defl_exceed_frac", "force_saturated_frac",
             "control_cycle_ns", "law_period_s"])


INFO_COLUMNS = ("case_id", "status", "error", "batched", "wall_s")
_TIMING = {"control_cycle_ns", "wall_s"}  # measured, so they differ between runs of the same case


def _num(v) -> float:
    return math.nan if v is None else float(v)


def _metrics_row(body: Mapping[str, Any]) -> dict:
    """The ``run_case`` body (``ride simulate --json``) as flat result columns."""
    from ...ride.fullcar import OUTPUTS

    std, iso, lim = body.get("std", {}), body.get("iso2631", {}), body.get("limits", {})
    row = {f"std_{ch}": _num(std.get(ch)) for ch in OUTPUTS}
    row.update(aw_seat_z=_num(iso.get("seat_z_aw")), aw_body_z=_num(iso.get("body_z_aw")),
               aw_body_y=_num(iso.get("body_y_aw")), vdv_seat_z=_num(iso.get("seat_z_vdv")))
    for k in ("susp_travel_exceed_frac", "tire_defl_exceed_frac", "force_saturated_frac"):
        row[k] = _num(lim.get(k))
    row["control_cycle_ns"] = _num(body.get("control_cycle_ns"))
    row["law_period_s"] = _num(body.get("control_period_s"))  # the period the law ran at (ecu_cycle_s sets it)
    return row


def result_row(cs: CaseSpec, status: str, error: str | None, metrics: Mapping | None, batched: bool, wall_s: float) -> dict:
    row = {"case_id": cs.case_id, **cs.params, "status": status, "error": error, "batched": batched}
    row.update({k: math.nan for k in metric_columns()})
    if metrics:
        row.update(metrics)
    row["wall_s"] = wall_s
    return row


def error_text(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def _run_single(cs: CaseSpec, wheel_input=None):
    """(row, result) of one case through run_case; a failure is an error row and result None."""
    from ..case import run_case

    t0 = time.perf_counter()
    try:
        res, body = run_case(cs.to_case(wheel_input))
    except Exception as exc:  # a failing case is a result (an error row), never the end of the sweep
        return result_row(cs, "error", error_text(exc), None, False, time.perf_counter() - t0), None
    return result_row(cs, "ok", None, _metrics_row(body), False, time.perf_counter() - t0), res


def _same_metrics(a: Mapping, b: Mapping, rtol: float = 1e-9) -> bool:
    for k in metric_columns():
        if k in _TIMING:
            continue
        x, y = a.get(k, math.nan), b.get(k, math.nan)
        if not (x == y or (math.isnan(x) and math.isnan(y)) or abs(x - y) <= rtol * max(abs(x), abs(y))):
            return False
    return True


def run_cases(cases: Sequence[CaseSpec]) -> list[dict]:
    """Run cases and return their result rows (one per case, in order). Never raises for a failing case.

    Cases of one group (differing only in seed) run batched: the first through
    :func:`~chassiskit.study.case.run_case`, then all of them through
    :func:`~chassiskit.ride.batch.simulate_batch` with that run's law. The batch is used
    only if its first run reproduces the single run (rtol 1e-9); otherwise, when the law
    is not a plain :class:`~chassiskit.ride.law.DiscreteLaw`, or with ``sensor_noise`` (the batched
    kernel has no noise input), every case runs singly.
    Batched rows carry the single run's ``control_cycle_ns`` (the same law) and a share
    of the batch's wall time.
    """
    cases = list(cases)
    groups: dict[str, list[int]] = {}
    for i, cs in enumerate(cases):
        groups.setdefault(cs.group, []).append(i)
    rows: list[dict | None] = [None] * len(cases)
    for idx in groups.values():
        for i, row in zip(idx, _run_group([cases[i] for i in idx])):
            rows[i] = row
    return rows  # type: ignore[return-value]


def _run_group(cases: list[CaseSpec]) -> list[dict]:
    if len(cases) == 1 or cases[0].params.get("sensor_noise"):  # the batched kernel has no noise input
        return [_run_single(cs)[0] for cs in cases]
    from ...ride import fullcar
    from ...ride.batch import simulate_batch
    from ...ride.law import DiscreteLaw

    t0 = time.perf_counter()
    try:
        first = cases[0].to_case()
        wheels = [_road.generate(_road.RoadSpec(**cs.road), first.car.wheelbase) for cs in cases]
    except Exception:  # shared by the whole group (only the seed differs): let each case report it
        return [_run_single(cs)[0] for cs in cases]
    t_road = (time.perf_counter() - t0) / len(cases)

    def singly():
        return [ref_row] + [_run_single(cs, w)[0] for cs, w in zip(cases[1:], wheels[1:])]

    ref_row, ref = _run_single(cases[0], wheels[0])  # the single-run path: its law, its cycle time, its metrics
    ref_row["wall_s"] += t_road
    if ref is None or "law" not in ref.info:
        return singly()
    law = ref.info["law"]
    if law is not None and not isinstance(law, DiscreteLaw):
        return singly()
    case = cases[0].to_case(wheels[0])
    t1 = time.perf_counter()
    try:
        batch = simulate_batch(fullcar.state_space(case.car), wheels, law, force_limit=case.force_limit,
                               latency_s=case.latency_s, kernel=case.kernel, on_error="return")
    except Exception:
        return singly()
    t_batch = (time.perf_counter() - t1) / len(cases)
    same_law = {"control_cycle_ns": ref_row["control_cycle_ns"], "control_period_s": ref_row["law_period_s"]}
    rows = []
    for cs, res in zip(cases, batch):
        t2 = time.perf_counter()
        if isinstance(res, Exception):
            row = result_row(cs, "error", error_text(res), None, True, 0.0)
        else:
            res.controller = case.controller
            row = result_row(cs, "ok", None, _metrics_row({**res.metrics().to_dict(), **same_law}), True, 0.0)
        row["wall_s"] = t_road + t_batch + (time.perf_counter() - t2)
        rows.append(row)
    if rows[0]["status"] != "ok" or not _same_metrics(rows[0], ref_row):  # the batch must reproduce the single run
        return singly()
    return [ref_row] + rows[1:]


def run_task(cases: Sequence[CaseSpec]) -> list[dict]:
    """The Dask task: one batch of cases -> rows (module-level, so workers import it by name)."""
    return run_cases(cases)


def plan_batches(cases: Sequence[CaseSpec], batch_size: int = 32) -> list[list[CaseSpec]]:
    """Tasks: cases of one group (same but for the seed) in runs of up to ``batch_size``; others alone."""
    if batch_size < 1:
        raise InputError(f"must be >= 1, got {batch_size}", where="--batch-size")
    groups: dict[str, list[CaseSpec]] = {}
    for cs in cases:
        groups.setdefault(cs.group, []).append(cs)
    out = []
    for members in groups.values():
        for i in range(0, len(members), batch_size):
            out.append(members[i:i + batch_size])
    return out
