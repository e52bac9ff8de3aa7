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

One module each, in pipeline order: :mod:`.spec` (the spec and the cases it resolves to),
:mod:`.cases` (a resolved case: what a worker runs), :mod:`.execute` (cases to result rows,
on a worker), :mod:`.cluster` (Dask), :mod:`.storage` (Parquet parts and results),
:mod:`.folder` (what a sweep may do in its folder), :mod:`.run` (:func:`run_sweep`),
:mod:`.summary` (means and spreads, a plot).
The names below are the public ones, importable from ``chassiskit.study.sweep`` (each on first use).
"""

import importlib

#: Public name -> the submodule that defines it (imported on first use: a sweep's workers import
#: :mod:`.execute` and :mod:`.cases` only, not the spec's parsing, Dask's side or the summaries).
_EXPORTS = {
    "check_start": "cluster",
    "INFO_COLUMNS": "execute",
    "metric_columns": "execute",
    "plan_batches": "execute",
    "run_cases": "execute",
    "FOLDER_ENTRIES": "folder",
    "MAX_CASES": "folder",
    "undo_failed_start": "folder",
    "SweepProgress": "run",
    "SweepReport": "run",
    "run_sweep": "run",
    "MODES": "spec",
    "SCALAR_KEYS": "spec",
    "SPEC_KEYS": "spec",
    "BaseCase": "spec",
    "SweepSpec": "spec",
    "closest_hint": "spec",
    "expand": "spec",
    "load_spec": "spec",
    "parse_spec": "spec",
    "resolve": "spec",
    "CaseSpec": "cases",
    "PARTS_DIR": "storage",
    "RESULTS_FILE": "storage",
    "SPEC_COPY": "storage",
    "consolidate": "storage",
    "read_results": "storage",
    "DEFAULT_METRICS": "summary",
    "metric_unit": "summary",
    "parameter_columns": "summary",
    "plot_metric": "summary",
    "summarize": "summary",
    "swept_parameters": "summary",
}

__all__ = sorted(_EXPORTS)


#: The submodules, attributes of the package once imported (``chassiskit.study.sweep.spec`` after ``import chassiskit.study.sweep``).
_SUBMODULES = frozenset(_EXPORTS.values())


def __getattr__(name: str):
    if name in _SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")  # importing binds it here: asked once
    try:
        module = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # resolved once
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
