"""``chassiskit reproduce``: both source papers' experiments redone, their numbers beside ours,
their figures redrawn from our runs, and a verdict computed from the numbers for every comparison.

Paper A: Wu Long, "Hierarchical modeling and control of four-wheel-independent-vibration-
absorbing (4WIV) vehicle", J. Chongqing Univ. 37(4), 2014 (Table 1 vehicle, Table 2, Figs. 5-11).
Paper B: Guo Konghui, Li Ning, Jing Lixin, "Calculation of vehicle kingpin positional parameters
based on steering test", Trans. CSAM 42(10), 2011 (Tables 2-3, Figs. 4-7).

:func:`reproduce` runs everything (:mod:`.wu2014.runs`, :mod:`.guo2011.runs`), decides the verdicts
(:mod:`.wu2014.verdicts`, :mod:`.guo2011.verdicts`), draws the figures (:mod:`.wu2014.figures`,
:mod:`.guo2011.figures`) and the page (:mod:`.page`, rendered by :mod:`chassiskit.report.html`) and writes
``report.html``, ``figures/*.png`` and ``summary.json`` (:mod:`.summary`) into an output folder,
all at once at the end (nothing partial on failure).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import time
from pathlib import Path

from ..errors import InputError
from ..files import dumps, usual_permissions
from .guo2011.runs import run_paper_b
from .guo2011.verdicts import paper_b_verdicts
from .settings import STEPS, Settings
from .summary import summary
from .wu2014 import experiment, pareto, periods
from .wu2014.runs import add_variant, run_paper_a
from .wu2014.verdicts import paper_a_verdicts


def reproduce(out_dir, *, quick: bool = False, cache_dir=None, use_cache: bool = True, progress=None,
              background: bool = True) -> dict:
    """Redo both papers' experiments and write ``report.html``, ``figures/*.png`` and ``summary.json``.

    Parameters
    ----------
    out_dir : path-like
        Output folder (created). Files are written to a temporary folder beside it and moved in
        only when everything succeeded.
    quick : bool
        The short run: a 6 s road and 100 bootstraps instead of 20 s and 400.
    cache_dir : path-like, optional
        Where verified H-infinity designs are cached (default
        :func:`chassiskit.study.design_cache.default_dir`).
    use_cache : bool
        Use the design cache at all (without it every design is synthesized in this process).
    progress : callable, optional
        ``progress(index, total, label)`` at the start of each of :data:`STEPS`.
    background : bool
        Synthesize the centralized design in a worker process while the rest runs (needs the cache).

    Returns
    -------
    dict
        The summary (the content of ``summary.json``), plus ``"paths"``.
    """
    from ..report.html import render
    from .guo2011.figures import draw_figures as draw_b
    from .page import page
    from .wu2014.figures import draw_figures as draw_a
    from ..study import design_cache as dc

    out_dir = Path(out_dir)
    check_out(out_dir)  # before any work: a report, summary or figures/ that cannot be written is refused now
    s = Settings.for_mode(quick)
    t_start = time.perf_counter()
    timings: dict[str, float] = {}
    last = {"i": None, "t": t_start}

    def step(i: int) -> None:
        now = time.perf_counter()
        if last["i"] is not None:
            timings[STEPS[last["i"]]] = timings.get(STEPS[last["i"]], 0.0) + now - last["t"]
        last.update(i=i, t=now)
        if progress is not None:
            progress(i, len(STEPS), STEPS[i])

    cache = dc.DesignCache(cache_dir) if use_cache else None
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.reproduce-", dir=out_dir.parent))
    try:
        with contextlib.ExitStack() as stack:
            step(0)
            if cache is not None and background:
                from ..vehicle import preset

                # The centralized design in a worker while this process runs paper B, compiles the
                # kernel and makes the quarter-car designs; the worker is stopped if this run fails.
                for job in cache.prefetch(preset("wu2014"), {}):
                    stack.callback(job.cancel)
                # the studies' centralized designs (the slow ones) in a second worker
                # (less the ones this process makes first: the experiment's 40 ms and the default design)
                Pc = experiment.paper_periods(s.dt_s)["hinf"]
                own = {(Pc, 0.0), (Pc, Pc), (s.dt_s, 0.0)}
                studies = [c for c in periods.cases(s.dt_s) + pareto.cases() if c[0] == "hinf"
                           and (c[1].get("control_period_s"), c[1].get("latency_s")) not in own
                           and c[1] != pareto.options("hinf", 1.0)[0]]
                if cache.has_shipped(cache.centralized_key(preset("wu2014"))):
                    studies = []  # the shipped designs are this code's: the studies' are there too
                jobs = cache.prefetch_laws(preset("wu2014"), s.dt_s, studies)
                for job in jobs:
                    stack.callback(job.cancel)
            step(1)
            b = run_paper_b(s)
            a = run_paper_a(s, step, jobs if cache is not None and background else (), designs=cache)
        add_variant(a)
        va = paper_a_verdicts(a)
        vb, fixed = paper_b_verdicts(b)
        verdicts = va + vb
        step(10)
        fig_dir = tmp / "figures"
        figs = {**draw_a(a, fig_dir), **draw_b(b, fig_dir)}
        step(11)
        cache_stats = None if cache is None else {**cache.stats.to_dict(), "directory": str(cache.directory),
                                                  "notes": list(cache.notes)}
        now = time.perf_counter()
        timings[STEPS[last["i"]]] = timings.get(STEPS[last["i"]], 0.0) + now - last["t"]
        timings["total"] = now - t_start  # the page and summary are written within milliseconds after
        summ = summary(a, b, verdicts, fixed, s, dict(timings), cache_stats)
        html_text = render(*page(a, b, summ, figs))
        (tmp / "summary.json").write_text(dumps(summ) + "\n")
        (tmp / "report.html").write_text(html_text, encoding="utf-8")
        _move_into(tmp, out_dir)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    summ["paths"] = {"report": str(out_dir / "report.html"), "summary": str(out_dir / "summary.json"),
                     "figures": str(out_dir / "figures")}
    return summ


def check_out(out_dir: Path, figures=()) -> None:
    """Refuse an output folder whose report, summary or figure names cannot take a file (a folder
    there, a file where ``figures/`` goes), before any work and again before anything is moved.

    Raises
    ------
    InputError
        Naming the entry.
    """
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError("exists and is not a folder", where=f"--out {out_dir}")
    for name in ("summary.json", "report.html"):
        if (out_dir / name).is_dir():
            raise InputError("is a folder: nothing was written", where=f"--out {out_dir / name}")
    if (out_dir / "figures").exists() and not (out_dir / "figures").is_dir():
        raise InputError("is not a folder: nothing was written", where=f"--out {out_dir / 'figures'}")
    for name in figures:
        if (out_dir / "figures" / name).is_dir():
            raise InputError("is a folder: nothing was written", where=f"--out {out_dir / 'figures' / name}")


def _move_into(tmp: Path, out_dir: Path) -> None:
    """Move the finished files from ``tmp`` into ``out_dir``: figures first, the page last; every
    name checked first (:func:`check_out`), so that a folder planted meanwhile stops it before anything moves."""
    check_out(out_dir, [f.name for f in (tmp / "figures").iterdir()])
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "figures").mkdir(exist_ok=True)
    for f in sorted((tmp / "figures").iterdir()):
        usual_permissions(f)
        os.replace(f, out_dir / "figures" / f.name)
    for name in ("summary.json", "report.html"):
        usual_permissions(tmp / name)
        os.replace(tmp / name, out_dir / name)
