"""Arrows only downward: the import graph of ``chassiskit``, read from the source with ``ast``
(every ``import`` statement, also those inside functions), against the layers

    cli/                         the command line, on top
    reproduce/, report/          the papers redone, and their page and figures
    study/                       single cases, comparisons, the design cache, sweeps
    physics and foundations      vehicle, conventions, errors, files, csvread, threads, ride/, kingpin/

A lower layer imports nothing from a higher one; cycles between modules of the layers above
physics are refused too (two modules that need each other are one idea, or need a third below).
"""

from __future__ import annotations

import ast
from pathlib import Path

import chassiskit

ROOT = Path(chassiskit.__file__).parent

#: Physics and the low-level modules everything may use.
PHYSICS = {"vehicle", "conventions", "errors", "files", "csvread", "threads", "ride", "kingpin"}
#: Top-level names (first part under ``chassiskit``) a layer must not import, by layer.
FORBIDDEN = {
    **{name: {"study", "reproduce", "report", "cli"} for name in PHYSICS},
    "study": {"reproduce", "cli"},
    "reproduce": {"cli"},
    "report": {"cli"},
}
#: Known upward imports, each (importer, imported) exactly, with who removes it. None is left:
#: ride.simulate -> report.figures went with the ride-API change (plotting through ride/plot.py),
#: kingpin.reproduce -> reproduce.paper_b with the compatibility module (paper B's reproduction
#: is imported from chassiskit.reproduce.paper_b).
ALLOWED: set[tuple[str, str]] = set()
#: Layers in which no two modules may import each other, directly or through others.
ACYCLIC = {"study", "reproduce", "report", "files"}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def _targets(module: str, node, is_package: bool) -> list[str]:
    """The chassiskit modules one import statement names (``from pkg import mod`` names ``pkg.mod``)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name == "chassiskit" or a.name.startswith("chassiskit.")]
    if node.level:
        base = module.split(".") if is_package else module.split(".")[:-1]
        base = base[:len(base) - (node.level - 1)]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    if not (target == "chassiskit" or target.startswith("chassiskit.")):
        return []
    return [f"{target}.{a.name}" if f"{target}.{a.name}" in MODULES else target for a in node.names]


def _graph() -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {}
    for module, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target in _targets(module, node, path.name == "__init__.py"):
                    if target != module:
                        edges.setdefault(module, set()).add(target)
    return edges


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "errors"  # the package itself: version only, a foundation


def _upward(edges) -> set[tuple[str, str]]:
    return {(m, t) for m, targets in edges.items() for t in targets
            if _layer(t) in FORBIDDEN.get(_layer(m), set()) and _layer(m) != _layer(t)}


def test_the_graph_is_read():
    edges = _graph()
    assert "chassiskit.study.sweep" in edges["chassiskit.cli.sweep"]  # a lazy import inside a function
    assert "chassiskit.reproduce.paper_a_periods" in edges["chassiskit.reproduce.run"]  # from . import name
    assert "chassiskit.files" in edges["chassiskit.study.sweep.folder"]  # from ...files import name
    fake = {"chassiskit.ride.road": {"chassiskit.report.html", "chassiskit.errors"}, "chassiskit.study.case": {"chassiskit.cli"},
            "chassiskit.report.html": {"chassiskit.reproduce.verdicts"}}
    assert _upward(fake) == {("chassiskit.ride.road", "chassiskit.report.html"), ("chassiskit.study.case", "chassiskit.cli")}


def test_imports_point_only_downward():
    bad = sorted(_upward(_graph()) - ALLOWED)
    assert not bad, "upward imports (importer -> imported):\n" + "\n".join(f"  {m} -> {t}" for m, t in bad)


def test_allowed_exceptions_are_exact():
    for importer, imported in ALLOWED:
        assert importer in MODULES and imported in MODULES, (importer, imported)  # a typo would whitelist nothing
    assert ALLOWED <= _upward(_graph())  # an exception that is no longer used goes


def test_no_exceptions_left():
    assert ALLOWED == set()


def test_no_import_cycles_above_physics():
    edges = _graph()
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles = []

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 and any(_layer(m) in ACYCLIC for m in comp):
                cycles.append(sorted(comp))

    for module in MODULES:
        if module not in index:
            visit(module)
    assert not cycles, f"modules that import each other: {cycles}"


def _private_imports() -> list[str]:
    """``from <chassiskit module> import _name`` anywhere in the package (dunder names aside)."""
    found = []
    for module, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if not isinstance(node, ast.ImportFrom) or node.module == "__future__":
                continue
            if not _targets(module, node, path.name == "__init__.py"):
                continue  # not a chassiskit module
            for a in node.names:
                if a.name.startswith("_") and not (a.name.startswith("__") and a.name.endswith("__")):
                    found.append(f"{module}:{node.lineno} imports {a.name}")
    return found


def test_private_imports_are_found():
    tree = ast.parse("from .kernel import _shortfall, law_cycle\nfrom __future__ import annotations\n"
                     "from numpy import _private\n")
    nodes = [n for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert _targets("chassiskit.ride.simulate", nodes[0], False) == ["chassiskit.ride.kernel"] * 2
    assert _targets("chassiskit.ride.simulate", nodes[2], False) == []  # another package: not ours to judge


def test_no_private_name_imported_across_modules():
    """A name two modules need is public in one of them (documented), not imported under its ``_`` name."""
    assert not _private_imports(), "\n".join(_private_imports())
