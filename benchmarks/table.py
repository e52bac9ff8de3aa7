"""The benchmark table: each bench script records its figures here, and ``docs/benchmarks.md`` is written from them.

A bench script calls :func:`record` once at its end with its rows; each row names what is timed,
chassiskit's figure, the contender's (what a user would pick instead) and the ratio, the date and
the hardware. The rows go to ``benchmarks/results/<script>.json`` (one file per script, replaced
on each run), so running one script refreshes its own rows and keeps the others'.
``python benchmarks/table.py`` (the last step of ``make bench``) writes ``docs/benchmarks.md``.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
TABLE = HERE.parent / "docs" / "benchmarks.md"


def hardware() -> str:
    """The CPU model and its number of logical cores, e.g. ``"AMD EPYC 7B13, 2 cores"``.

    Read from ``/proc/cpuinfo`` where it exists (Linux), else from :mod:`platform`.
    """
    model, cores = "", 0
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            key = key.strip()
            if key == "processor":
                cores += 1
            elif key == "model name" and not model:
                model = value.strip()
    except OSError:
        pass
    model = model or platform.processor() or platform.machine() or "unknown CPU"
    cores = cores or os.cpu_count() or 1
    return f"{model}, {cores} core{'s' if cores != 1 else ''}"


def row(name: str, ours: str, contender: str, ratio: float) -> dict:
    """One table row.

    Parameters
    ----------
    name : str
        What is timed, e.g. ``"passive 14-DOF, 60 000 steps of 1 ms"``.
    ours : str
        chassiskit's figure with its unit, e.g. ``"28 ms"``.
    contender : str
        The contender and its figure, e.g. ``"scipy.signal.lsim 410 ms"``.
    ratio : float
        Contender's time over chassiskit's (> 1: chassiskit is faster) [-].
    """
    return {"name": name, "ours": ours, "contender": contender, "ratio": float(ratio)}


def record(script: str, rows: list[dict]) -> Path:
    """Store a bench script's rows, with today's date and the hardware, in ``results/<script>.json``.

    Parameters
    ----------
    script : str
        The bench script's file name or path (``__file__``); its stem names the results file.
    rows : list of dict
        Rows made by :func:`row`.

    Returns
    -------
    pathlib.Path
        The results file written.
    """
    stem = Path(script).stem
    RESULTS.mkdir(exist_ok=True)
    payload = {
        "script": f"benchmarks/{stem}.py",
        "date": datetime.date.today().isoformat(),
        "hardware": hardware(),
        "python": platform.python_version(),
        "rows": rows,
    }
    path = RESULTS / f"{stem}.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(payload, indent=1) + "\n")
    tmp.replace(path)
    return path


def _ratio(x: float) -> str:
    return f"{x:.2f}x" if x < 10 else f"{x:.1f}x"


def markdown(results: list[dict]) -> str:
    """The page: one table of every recorded row, ordered by script."""
    lines = [
        "# Benchmarks",
        "",
        "Each benchmark times chassiskit against what a user would pick instead, on the same inputs",
        "and in the same run; *ratio* is the contender's time over chassiskit's (above 1: chassiskit",
        "is faster). Times vary with the CPU and its load: compare ratios measured in one run, not",
        "times across rows of different dates or hardware. How each figure is measured (best of",
        "several rounds, alternated, what is included) is in the docstring of its script.",
        "",
        "`make bench` runs every script and rewrites this page from `benchmarks/results/*.json`",
        "(`python benchmarks/table.py` rewrites it from the files there).",
        "",
        "| script | what | chassiskit | contender | ratio | date | hardware |",
        "|---|---|---|---|---:|---|---|",
    ]
    for res in results:
        for r in res["rows"]:
            lines.append(f"| `{res['script']}` | {r['name']} | {r['ours']} | {r['contender']} | "
                         f"{_ratio(r['ratio'])} | {res['date']} | {res['hardware']} |")
    return "\n".join(lines) + "\n"


def load(results_dir: Path | None = None) -> list[dict]:
    """Every results file in ``results_dir`` (default :data:`RESULTS`), ordered by script name."""
    return [json.loads(p.read_text()) for p in sorted((results_dir or RESULTS).glob("*.json"))]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else TABLE
    results = load()
    if not results:
        print(f"no results in {RESULTS}: run a benchmark first", file=sys.stderr)
        return 2
    out.write_text(markdown(results))
    print(f"wrote {out} ({sum(len(r['rows']) for r in results)} rows from {len(results)} scripts)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
