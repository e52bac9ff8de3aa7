"""Summaries of a sweep's results: means and spreads by group, and a metric against a swept parameter."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

from ...errors import InputError
from .execute import INFO_COLUMNS, metric_columns
from .spec import closest_hint
from .storage import read_results

#: Metrics summarised when none are named: comfort (ISO 2631 a_w) and the limit fractions.
DEFAULT_METRICS = ("aw_seat_z", "aw_body_z", "aw_body_y", "susp_travel_exceed_frac", "tire_defl_exceed_frac",
                   "force_saturated_frac")
_NOT_GROUPS = {"seed"}  # Monte Carlo axis: spread over it, never group by it


def metric_unit(name: str) -> str:
    """The unit of a metric column (``"-"`` for fractions)."""
    from ...ride.fullcar import OUTPUT_UNITS

    if name.startswith("std_"):
        return OUTPUT_UNITS.get(name[4:], "?")
    if name.startswith("aw_"):
        return "m/s^2"
    if name.startswith("vdv_"):
        return "m/s^1.75"
    if name.endswith("_frac"):
        return "-"
    return {"control_cycle_ns": "ns", "law_period_s": "s", "wall_s": "s"}.get(name, "?")


def parameter_columns(df) -> list[str]:
    """The columns of a results table that hold case parameters (spec names)."""
    skip = set(INFO_COLUMNS) | set(metric_columns())
    return [c for c in df.columns if c not in skip]


def swept_parameters(df) -> list[str]:
    """Parameter columns that take more than one value in ``df``."""
    return [c for c in parameter_columns(df) if df[c].nunique(dropna=False) > 1]


def _check_columns(names: Sequence[str], pool: Sequence[str], where: str) -> list[str]:
    out = []
    for n in names:
        n = n.strip()
        if not n:
            continue
        if n not in pool:
            hint = closest_hint(n, pool) or f"; columns: {', '.join(pool)}"
            raise InputError(f"unknown column '{n}'{hint}", where=where)
        out.append(n)
    return out


def summarize(results, by: Sequence[str] | None = None, metrics: Sequence[str] | None = None):
    """Mean and standard deviation of metrics per group of cases.

    Parameters
    ----------
    results : DataFrame or path
        A results table (:func:`chassiskit.study.sweep.read_results`) or a sweep folder.
    by : sequence of str, optional
        Parameter columns to group by; default: every swept parameter except ``seed``.
    metrics : sequence of str, optional
        Metric columns; default :data:`DEFAULT_METRICS`.

    Returns
    -------
    DataFrame
        One row per group: ``n_ok``, ``n_error``, then ``<metric>_mean`` and ``<metric>_std``
        (sample standard deviation over the group's ``ok`` cases, NaN for one case), in the
        metrics' units.

    Raises
    ------
    InputError
        Unknown column (with the closest name).
    """
    import pandas as pd

    df = read_results(results) if isinstance(results, (str, os.PathLike)) else results
    params = parameter_columns(df)
    by = [c for c in swept_parameters(df) if c not in _NOT_GROUPS] if by is None else _check_columns(by, params, "--by")
    metrics = list(DEFAULT_METRICS) if metrics is None else _check_columns(metrics, metric_columns(), "--metrics")
    rows = []
    groups = df.groupby(by, dropna=False, sort=True) if by else [((), df)]
    for key, g in groups:
        key = key if isinstance(key, tuple) else (key,)
        gok = g[g["status"] == "ok"]
        row = dict(zip(by, key))
        row["n_ok"] = int(len(gok))
        row["n_error"] = int(len(g) - len(gok))
        for m in metrics:
            row[f"{m}_mean"] = float(gok[m].mean()) if len(gok) else float("nan")
            row[f"{m}_std"] = float(gok[m].std(ddof=1)) if len(gok) > 1 else float("nan")
        rows.append(row)
    return pd.DataFrame(rows)


def plot_metric(results, x: str | None = None, metric: str = "aw_seat_z", by: Sequence[str] | None = None,
                path: str | os.PathLike | None = None):
    """Plot a metric's mean (error bars: one standard deviation over seeds) against a swept parameter.

    Parameters
    ----------
    results : DataFrame or path
        A results table or a sweep folder.
    x : str, optional
        The parameter on the horizontal axis; default: the first swept numeric parameter other than ``seed``.
    metric : str
        The metric on the vertical axis.
    by : sequence of str, optional
        One line per combination of these parameters; default: the other swept parameters except ``seed``.
    path : path, optional
        Write the figure there (PNG).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import pandas as pd

    df = read_results(results) if isinstance(results, (str, os.PathLike)) else results
    params = parameter_columns(df)
    swept = [c for c in swept_parameters(df) if c not in _NOT_GROUPS]
    if x is None:
        numeric = [c for c in swept if pd.api.types.is_numeric_dtype(df[c])]
        if not numeric:
            raise InputError("no swept numeric parameter to plot against; name one with --x", where="--plot")
        x = numeric[0]
    else:
        x = _check_columns([x], params, "--x")[0]
    metric = _check_columns([metric], metric_columns(), "--metric")[0]
    by = [c for c in swept if c != x] if by is None else [c for c in _check_columns(by, params, "--by") if c != x]
    table = summarize(df, by=[*by, x], metrics=[metric])
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    lines = table.groupby(by, dropna=False, sort=True) if by else [((), table)]
    for key, g in lines:
        key = key if isinstance(key, tuple) else (key,)
        g = g.sort_values(x)
        label = ", ".join(f"{k}={v}" for k, v in zip(by, key)) or None
        ax.errorbar(g[x], g[f"{metric}_mean"], yerr=g[f"{metric}_std"].fillna(0.0), marker="o", capsize=3, label=label)
    ax.set_xlabel(x)
    ax.set_ylabel(f"{metric} [{metric_unit(metric)}] (mean ± std)")
    ax.grid(True, alpha=0.3)
    if by:
        ax.legend(fontsize="small")
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, format=Path(path).suffix[1:].lower() or "png", dpi=110, bbox_inches="tight")
    return fig
