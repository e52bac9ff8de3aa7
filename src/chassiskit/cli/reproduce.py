"""`chassiskit reproduce`: redo both source papers' experiments into one report page."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

NAME = "reproduce"


def reproduce(
    out: Path = typer.Option(Path("out"), "--out", help="Output folder: report.html, figures/, summary.json."),
    quick: bool = typer.Option(False, "--quick", help="Short run: 6 s road and 100 bootstraps (full: 20 s, 400)."),
    cache_dir: Optional[Path] = typer.Option(
        None, "--cache-dir", help="Cache of verified H-infinity designs [default: $XDG_CACHE_HOME/chassiskit/designs]."),
    no_cache: bool = typer.Option(False, "--no-cache", help="Synthesize every design in this run."),
    json_: bool = typer.Option(False, "--json", help="Print summary.json's content on stdout."),
) -> None:
    """Redo paper A (4WIV hierarchical ride control) and paper B (kingpin parameters from a
    steering test): paper numbers beside ours, figures redrawn, a verdict per comparison."""
    from rich.console import Console

    from ..reproduce import run as _r
    from .common import print_json

    console = Console(stderr=True)
    total = len(_r.STEPS)
    if console.is_terminal:
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        with Progress(TextColumn("[bold]{task.description:<68}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                      TimeElapsedColumn(), console=console, transient=False) as bar:
            task = bar.add_task("reproduce", total=total)

            def progress(i, n, label):
                bar.update(task, completed=i, description=label)

            summ = _r.reproduce(out, quick=quick, cache_dir=cache_dir, use_cache=not no_cache, progress=progress)
            bar.update(task, completed=total, description="done")
    else:
        def progress(i, n, label):
            console.print(f"[{i + 1}/{n}] {label}", highlight=False)

        summ = _r.reproduce(out, quick=quick, cache_dir=cache_dir, use_cache=not no_cache, progress=progress)
    c = summ["verdict_counts"]
    console.print(f"verdicts: {c['agrees']} agree, {c['differs']} differ, {c['note']} notes; "
                  f"{summ['timings_s']['total']:.1f} s", highlight=False)
    console.print(f"report: {summ['paths']['report']}", highlight=False)
    if json_:
        print_json({k: v for k, v in summ.items() if k != "paths"})
