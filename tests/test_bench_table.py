"""benchmarks/table.py: a bench script's rows go to a results file, and the page is one table of them."""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "table.py"


@pytest.fixture
def table(tmp_path, monkeypatch):
    spec = importlib.util.spec_from_file_location("bench_table", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    monkeypatch.setattr(mod, "RESULTS", tmp_path / "results")
    return mod


def test_hardware_names_the_cpu_and_its_cores(table):
    assert re.fullmatch(r".+, \d+ cores?", table.hardware())


def test_record_then_page(table, tmp_path):
    table.record("/x/benchmarks/bench_demo.py", [table.row("one thing", "2 ms", "other 50 ms", 25.0)])
    table.record("/x/benchmarks/bench_alpha.py", [table.row("a", "1 s", "b 3 s", 3.0), table.row("c", "1 s", "d 2 s", 2.0)])
    stored = json.loads((tmp_path / "results" / "bench_demo.json").read_text())
    assert stored["script"] == "benchmarks/bench_demo.py" and re.fullmatch(r"\d{4}-\d\d-\d\d", stored["date"])
    assert stored["rows"] == [{"name": "one thing", "ours": "2 ms", "contender": "other 50 ms", "ratio": 25.0}]
    # a second run of one script replaces its rows and keeps the other scripts'
    table.record("/x/benchmarks/bench_demo.py", [table.row("one thing", "2 ms", "other 40 ms", 20.0)])
    out = tmp_path / "benchmarks.md"
    assert table.main([str(out)]) == 0
    rows = [line for line in out.read_text().splitlines() if line.startswith("| `benchmarks/")]
    assert [r.split(" | ")[0] for r in rows] == ["| `benchmarks/bench_alpha.py`"] * 2 + ["| `benchmarks/bench_demo.py`"]
    assert rows[2].split(" | ")[3:5] == ["other 40 ms", "20.0x"] and rows[0].split(" | ")[4] == "3.00x"


def test_no_results_is_refused(table, tmp_path, capsys):
    assert table.main([str(tmp_path / "benchmarks.md")]) == 2
    assert not (tmp_path / "benchmarks.md").exists() and "no results" in capsys.readouterr().err
