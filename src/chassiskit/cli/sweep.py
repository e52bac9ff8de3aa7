"""`chassiskit sweep` commands: run a sweep spec on Dask, summarize a results folder.

``chassiskit sweep SPEC.toml --out DIR`` is ``chassiskit sweep run SPEC.toml --out DIR``:
a first argument that is not a sub-command name is taken as the spec of ``run``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from typer.core import TyperGroup

from .common import atomic_path, check_outputs, print_json

NAME = "sweep"


class _RunByDefault(TyperGroup):
    """A group whose first argument, when it is not a sub-command, goes to ``run``."""

    def parse_args(self, ctx, args):
        if args and args[0] not in self.commands and args[0] not in ("--help", "-h"):
            args = ["run", *args]
        return super().parse_args(ctx, args)


app = typer.Typer(cls=_RunByDefault, no_args_is_help=True,
                  help="Parameter sweeps and Monte Carlo studies on Dask: `sweep SPEC.toml --out DIR`, `sweep summarize DIR`.")


@app.command("run")
def run(
    spec: Path = typer.Argument(..., help="Sweep spec (TOML): base case keys as the ride simulate flags, plus \\[grid]."),
    out: Path = typer.Option(..., "--out", help="Results folder (results.parquet, parts/ while running)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Address of a running Dask scheduler, tcp://HOST:PORT "
                                                                      "(default: a local cluster on 127.0.0.1)."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Worker processes of the local cluster (default: the cores)."),
    resume: bool = typer.Option(False, "--resume", help="Continue in DIR: skip the cases already ok there."),
    batch_size: int = typer.Option(32, "--batch-size", help="Most road seeds stepped together in one task."),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Progress bar on stderr."),
    dashboard: Optional[str] = typer.Option(None, "--dashboard", help="Serve the local cluster's Dask dashboard at this "
                                                                      "address, e.g. 127.0.0.1:8787 (off by default)."),
    json_: bool = typer.Option(False, "--json", help="Print the run's summary as JSON."),
) -> None:
    """Run every case of SPEC and write DIR/results.parquet (one row per case)."""
    from ..study.sweep import check_start, load_spec, run_sweep

    if check_start(workers, dashboard):
        typer.echo(f"chassiskit: warning: the dashboard at {dashboard} is reachable from other machines, without a "
                   "password; 127.0.0.1:PORT keeps it on this one", err=True)
    sweep_spec = load_spec(spec)
    report = run_sweep(sweep_spec, out, scheduler=scheduler, workers=workers, resume=resume, batch_size=batch_size,
                       progress=progress, dashboard_address=dashboard)
    body = {"cases": report.n_cases, "skipped": report.n_skipped, "run": report.n_run, "ok": report.n_ok,
            "error": report.n_error, "results": str(report.results) if report.results else None,
            "wall_s": report.wall_s, "scheduler": report.scheduler}
    if json_:
        print_json(body)
    else:
        typer.echo(f"{report.n_cases} cases: {report.n_ok} ok, {report.n_error} error, {report.n_skipped} already done; "
                   f"{report.wall_s:.1f} s -> {report.results}")


@app.command("summarize")
def summarize(
    folder: Path = typer.Argument(..., help="A sweep results folder."),
    by: Optional[str] = typer.Option(None, "--by", help="Parameters to group by, comma-separated (default: the swept ones but seed)."),
    metrics: Optional[str] = typer.Option(None, "--metrics", help="Metrics to summarize, comma-separated."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write a figure (.png, .pdf, .svg, ...) of --metric against --x (one line per --by group)."),
    x: Optional[str] = typer.Option(None, "--x", help="Parameter on the plot's horizontal axis (default: the first swept)."),
    metric: str = typer.Option("aw_seat_z", "--metric", help="Metric on the plot's vertical axis."),
    json_: bool = typer.Option(False, "--json", help="Print the table as JSON records."),
) -> None:
    """Means and spreads (standard deviation over the group's cases) of the metrics, by group."""
    from ..study.sweep import plot_metric, read_results
    from ..study.sweep import summarize as summary_table

    check_outputs({"--plot": plot}, {"FOLDER": folder / "results.parquet"})
    df = read_results(folder)
    by_list = None if by is None else [b for b in by.split(",") if b.strip()]
    metric_list = None if metrics is None else [m for m in metrics.split(",") if m.strip()]
    table = summary_table(df, by=by_list, metrics=metric_list)
    if plot is not None:
        with atomic_path(plot) as tmp:
            plot_metric(df, x=x, metric=metric, by=by_list, path=tmp)
    if json_:
        print_json(table.to_dict(orient="records"))
        return
    import sys

    from rich.console import Console
    from rich.table import Table

    n_err = int((df["status"] != "ok").sum())
    t = Table(title=f"{folder}: {len(df)} cases ({n_err} error); mean ± std over each group's ok cases")
    keys = [c for c in table.columns if not (c.endswith("_mean") or c.endswith("_std"))]
    names = [c[: -len("_mean")] for c in table.columns if c.endswith("_mean")]
    for c in keys + names:
        t.add_column(c, justify="right")
    for _, row in table.iterrows():
        cells = [f"{int(row[c])}" if c in ("n_ok", "n_error") else str(row[c]) for c in keys]
        cells += [f"{row[m + '_mean']:.4g} ± {row[m + '_std']:.2g}" for m in names]
        t.add_row(*cells)
    Console(width=None if sys.stdout.isatty() else 240).print(t)  # a pipe or file gets the whole table
