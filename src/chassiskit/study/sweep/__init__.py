"""Parameter sweeps and Monte Carlo studies: the spec, its cases, Dask execution, crash-safe Parquet results.

A sweep spec (TOML) holds a base case under the CLI's flag names and a ``[grid]`` of lists
under the same names, combined as a full product or paired (``mode = "zip"``). Each
resolved case gets a stable id (a hash of everything that determines its result), so
results can be resumed, merged and de-duplicated by id.

Cases that differ only in their road seed share a batch (the batched kernel
:func:`chassiskit.ride.batch.simulate_batch`, used only when it reproduces the single run).

Execution is on Dask's distributed scheduler: a ``LocalCluster`` on loopback by default, or
an existing scheduler. Rows are appended as Parquet parts as tasks finish (each part
written whole, then renamed into place) and consolidated into ``results.parquet`` at the
end, so a crash or kill loses nothing already written, and ``resume`` re-runs only the
cases without an ``ok`` row.

One module each, in pipeline order: :mod:`.spec` (the spec and its resolved cases),
:mod:`.execute` (cases to result rows, on a worker), :mod:`.cluster` (Dask),
:mod:`.storage` (Parquet parts and results), :mod:`.folder` (what a sweep may do in its
folder), :mod:`.run` (:func:`run_sweep`), :mod:`.summary` (means and spreads, a plot).
The names below are the public ones, importable from ``chassiskit.study.sweep``.
"""

from .cluster import check_start
from .execute import INFO_COLUMNS, metric_columns, plan_batches, run_cases
from .folder import FOLDER_ENTRIES, MAX_CASES, undo_failed_start
from .run import SweepProgress, SweepReport, run_sweep
from .spec import MODES, SCALAR_KEYS, SPEC_KEYS, BaseCase, CaseSpec, SweepSpec, closest_hint, expand, load_spec, parse_spec, resolve
from .storage import PARTS_DIR, RESULTS_FILE, SPEC_COPY, consolidate, read_results
from .summary import DEFAULT_METRICS, metric_unit, parameter_columns, plot_metric, summarize, swept_parameters

__all__ = [
    "BaseCase", "CaseSpec", "DEFAULT_METRICS", "FOLDER_ENTRIES", "INFO_COLUMNS", "MAX_CASES", "MODES",
    "PARTS_DIR", "RESULTS_FILE", "SCALAR_KEYS", "SPEC_COPY", "SPEC_KEYS", "SweepProgress", "SweepReport", "SweepSpec",
    "check_start", "closest_hint", "consolidate", "expand", "load_spec", "metric_columns", "metric_unit",
    "parameter_columns", "parse_spec", "plan_batches", "plot_metric", "read_results", "resolve", "run_cases",
    "run_sweep", "summarize", "swept_parameters", "undo_failed_start",
]
