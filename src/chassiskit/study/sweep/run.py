"""A sweep from start to end: the folder checked and locked, the cases not yet done submitted to
Dask, each task's rows written as a part as it finishes (with a progress bar), the parts
consolidated, and a report of what ran.
"""

from __future__ import annotations

import math
import os
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Sequence

from ...errors import InputError
from .cluster import connected, require_study_extra
from .execute import error_text, plan_batches, result_row, run_task
from .folder import (check_no_links, check_same_study, folder_lock, make_folder, stale_temporaries, undo_failed_start,
                     write_spec_copy)
from .spec import SweepSpec, check_cases, load_spec
from .storage import (PARTS_DIR, RESULTS_FILE, check_resumable, column_types, consolidate, merged_table, part_files,
                      results_schema, rows_table, write_table)


@dataclass
class SweepProgress:
    """What a progress callback sees after each finished task."""

    total: int
    done: int
    failed: int
    elapsed_s: float

    @property
    def rate(self) -> float:
        """Cases per second so far [1/s]."""
        return self.done / self.elapsed_s if self.elapsed_s > 0 else 0.0


@dataclass
class SweepReport:
    """What a sweep did.

    Attributes
    ----------
    n_cases : int
        Cases in the spec (distinct ids).
    n_skipped : int
        Cases already ``ok`` in the folder (``resume``), not run again.
    n_run, n_ok, n_error : int
        Cases run now, and how they ended.
    results : Path
        The consolidated ``results.parquet``.
    wall_s : float
        Wall time of the sweep [s].
    scheduler : str
        Address of the scheduler the cases ran on (empty when nothing needed running).
    """

    n_cases: int
    n_skipped: int
    n_run: int = 0
    n_ok: int = 0
    n_error: int = 0
    results: Optional[Path] = None
    wall_s: float = 0.0
    scheduler: str = ""


def run_sweep(spec: SweepSpec | str | os.PathLike, out: str | os.PathLike, *, scheduler: str | None = None,
              workers: int | None = None, resume: bool = False, batch_size: int = 32, progress: bool = True,
              on_progress: Callable[[SweepProgress], None] | None = None, processes: bool = True,
              dashboard_address: str | None = None) -> SweepReport:
    """Run every case of a sweep on Dask and write ``out/results.parquet``.

    Parameters
    ----------
    spec : SweepSpec or path
        The sweep (a spec file is read with :func:`load_spec`).
    out : path
        Results folder: ``results.parquet``, ``parts/`` while running, a copy of the spec.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://HOST:PORT``); default: a ``LocalCluster``.
    workers : int, optional
        Worker processes of the local cluster (default: the usable cores), one thread each.
    resume : bool
        Continue in a folder that already holds results: cases with an ``ok`` row are skipped.
        Without it such a folder is refused.
    batch_size : int
        Most seeds stepped together by the batched kernel in one task.
    progress : bool
        Show a progress bar (cases done / failed / rate / ETA) on stderr.
    on_progress : callable, optional
        Called with a :class:`SweepProgress` after each finished task (after its rows are on disk).
    processes : bool
        Local cluster with worker processes (default) or threads in this process.
    dashboard_address : str, optional
        Serve the Dask dashboard of the local cluster there (e.g. ``127.0.0.1:8787``); off by default.

    Returns
    -------
    SweepReport

    Raises
    ------
    InputError
        Bad spec, folder already holding results without ``resume``, folder in use, scheduler unreachable.
    """
    t_start = time.perf_counter()
    require_study_extra()
    if scheduler is not None and workers is not None:
        raise InputError("--workers sizes the local cluster; with --scheduler the cluster's own workers run the cases",
                         where="--workers")
    if batch_size < 1:
        raise InputError(f"must be >= 1, got {batch_size}", where="--batch-size")
    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    cases = spec.cases()
    check_cases(cases, spec.source)
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", where=f"--out {out}")
    check_no_links(out)
    created = make_folder(out)
    order = [cs.case_id for cs in cases]
    report = SweepReport(n_cases=len(cases), n_skipped=0)
    plan = column_types(cases)
    schema = results_schema(plan)
    # A sweep that does not get the lock (another one is writing here) changes nothing in the folder.
    with folder_lock(out) as lock_created:
        with undo_failed_start(out, created | ({".lock"} if lock_created else set())):
            for stale in stale_temporaries(out):  # half-written by a killed sweep: never renamed, never read
                stale.unlink(missing_ok=True)
            existing = (out / RESULTS_FILE).exists() or bool(part_files(out))
            done: set[str] = set()
            if existing:
                if not resume:
                    raise InputError("already holds sweep results; pass --resume to finish them, or choose another --out",
                                     where=str(out))
                check_same_study(out, spec.text)
                table, _ = merged_table(out, order)  # read, checked, and only then merged on disk
                check_resumable(table, cases, plan, where=f"--out {out}")
                done = {cid for cid, st in zip(table.column("case_id").to_pylist(), table.column("status").to_pylist())
                        if st == "ok"}
            todo = [cs for cs in cases if cs.case_id not in done]
            report.n_skipped = len(cases) - len(todo)
            if todo:
                tasks = plan_batches(todo, batch_size)
                with connected(scheduler, workers, processes, dashboard_address) as client:
                    report.scheduler = client.scheduler.address
                    if existing:
                        consolidate(out, order)
                    if spec.text is not None:  # the start has succeeded: the folder is this spec's
                        write_spec_copy(out, spec.text)
                    _execute(client, tasks, out, plan, schema, report, progress, on_progress, order)
            elif spec.text is not None:
                write_spec_copy(out, spec.text)
            report.results = consolidate(out, order)
    report.wall_s = time.perf_counter() - t_start
    return report


CONSOLIDATE_EVERY = 256  # parts: merged into results.parquet along the way, so a long sweep never piles up files


def _execute(client, tasks, out: Path, plan, schema, report: SweepReport, show: bool, on_progress,
             order: Sequence[str] = ()) -> None:
    from distributed import as_completed
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    total = sum(len(t) for t in tasks)
    tag = uuid.uuid4().hex[:8]
    futures = {}
    for i, batch in enumerate(tasks):
        f = client.submit(run_task, batch, key=f"chassiskit-sweep-{tag}-{i}", pure=False)
        futures[f.key] = (f, batch)
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("failed {task.fields[failed]}"), TextColumn("{task.fields[rate]}"),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    t0 = time.perf_counter()
    done = failed = n_parts = 0
    with Progress(*columns, console=Console(stderr=True), disable=not show, transient=False) as bar:
        task_id = bar.add_task("cases", total=total, failed=0, rate="")
        for fut in as_completed([f for f, _ in futures.values()]):
            batch = futures.pop(fut.key)[1]
            try:
                rows = fut.result()
            except Exception as exc:  # the task itself failed (e.g. its workers kept dying): error rows, go on
                rows = [result_row(cs, "error", f"task failed: {error_text(exc)}", None, False, math.nan) for cs in batch]
            fut.release()
            part = out / PARTS_DIR / f"part-{time.time_ns():020d}-{uuid.uuid4().hex[:8]}.parquet"
            write_table(rows_table(rows, plan, schema), part)
            n_parts += 1
            if n_parts % CONSOLIDATE_EVERY == 0:
                consolidate(out, order)
            n_err = sum(r["status"] != "ok" for r in rows)
            done += len(rows)
            failed += n_err
            report.n_run += len(rows)
            report.n_error += n_err
            report.n_ok += len(rows) - n_err
            elapsed = time.perf_counter() - t0
            bar.update(task_id, advance=len(rows), failed=failed, rate=f"{done / elapsed:.2f} cases/s")
            if on_progress is not None:
                on_progress(SweepProgress(total, done, failed, elapsed))
