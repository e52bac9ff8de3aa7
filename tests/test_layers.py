"""Arrows only downward: the import graph of ``chassiskit``, read from the source with ``ast``
(every ``import`` statement, also those inside functions), against the layers

    cli/                         the command line, on top
    reproduce/                   the papers redone, each in one package (runs, studies, page, figures)
    report/                      the generic parts of an HTML page and its figures (no paper)
    study/                       single cases, the design cache, sweeps
    physics and foundations      vehicle, conventions, errors, files, csvread, csvnumbers, threads, ride/, kingpin/

A lower layer imports nothing from a higher one; cycles between modules of the layers above
physics are refused too (two modules that need each other are one idea, or need a third below).
"""

from __future__ import annotations

import ast
from pathlib import Path

import chassiskit

ROOT = Path(chassiskit.__file__).parent

#: Physics and the low-level modules everything may use.
PHYSICS = {"vehicle", "conventions", "errors", "files", "csvread", "csvnumbers", "threads", "ride", "kingpin"}
#: Top-level names (first part under ``chassiskit``) a layer must not import, by layer.
FORBIDDEN = {
    **{name: {"study", "reproduce", "report", "cli"} for name in PHYSICS},
    "study": {"reproduce", "cli"},
    "reproduce": {"cli"},
    "report": {"reproduce", "cli"},
}
#: Known upward imports, each (importer, imported) exactly. None is left.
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
    assert "chassiskit.reproduce.wu2014.periods" in edges["chassiskit.reproduce.run"]  # from . import name
    assert "chassiskit.files" in edges["chassiskit.study.sweep.folder"]  # from ...files import name
    fake = {"chassiskit.ride.road": {"chassiskit.report.html", "chassiskit.errors"}, "chassiskit.study.case": {"chassiskit.cli"},
            "chassiskit.report.html": {"chassiskit.reproduce.verdicts"}}
    assert _upward(fake) == {("chassiskit.ride.road", "chassiskit.report.html"), ("chassiskit.study.case", "chassiskit.cli"),
                             ("chassiskit.report.html", "chassiskit.reproduce.verdicts")}  # the page parts know no paper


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


# --- inside ride/: the pipeline's parts and which part each may import ---------------------------

#: ride's parts, by module (longest prefix wins); every module of chassiskit.ride is in one.
RIDE_PARTS = {
    "chassiskit.ride.fullcar": "model", "chassiskit.ride.quartercar": "model", "chassiskit.ride.road": "model",
    "chassiskit.ride.profile": "model",
    "chassiskit.ride.discretize": "model", "chassiskit.ride.stationary": "model", "chassiskit.ride.step_check": "model",
    "chassiskit.ride.nonlinear": "model", "chassiskit.ride.sensors": "model",
    "chassiskit.ride.metrics": "metrics", "chassiskit.ride.moments": "metrics", "chassiskit.ride.iso2631": "metrics",
    "chassiskit.ride.law": "law",
    "chassiskit.ride.engine": "engine",
    "chassiskit.ride.simulation": "simulate", "chassiskit.ride.batch": "simulate", "chassiskit.ride.plot": "simulate",
    "chassiskit.ride.footprint": "simulate",
    "chassiskit.ride.control": "control",
    "chassiskit.ride.codegen": "codegen",
    "chassiskit.ride.timing": "timing",
    "chassiskit.ride.warmup": "tools", "chassiskit.ride": "tools",  # the install's warm-up; the package's lazy exports
}
#: Parts that name one module, not a prefix (else every new ride module would fall in "tools").
RIDE_EXACT = {"chassiskit.ride", "chassiskit.ride.warmup"}
#: What each part may import inside ride/ (the model < law < engine < simulate order; control builds laws from the
#: law type and never runs the simulator; the engine runs any law, designs none and times nothing; code
#: generation reads laws; timing, on request only, times generated code and the engine's cycle).
RIDE_MAY_IMPORT = {
    "model": {"model"},
    "metrics": {"model", "metrics"},
    "law": {"law"},
    "engine": {"model", "law", "engine"},
    "simulate": {"model", "metrics", "law", "engine", "simulate"},
    "control": {"model", "metrics", "law", "control"},
    "codegen": {"model", "metrics", "law", "engine", "codegen"},
    "timing": {"model", "metrics", "law", "engine", "codegen", "timing"},
    "tools": set(RIDE_PARTS.values()),
}


def _ride_part(module: str) -> str | None:
    best = None
    for prefix, part in RIDE_PARTS.items():
        under = module == prefix or (prefix not in RIDE_EXACT and module.startswith(prefix + "."))
        if under and (best is None or len(prefix) > len(best[0])):
            best = (prefix, part)
    return None if best is None else best[1]


def _ride_violations(edges) -> list[str]:
    bad = []
    for m, targets in edges.items():
        pm = _ride_part(m)
        if pm is None:
            continue
        for t in targets:
            pt = _ride_part(t)
            if pt is not None and pt not in RIDE_MAY_IMPORT[pm]:
                bad.append(f"{m} ({pm}) -> {t} ({pt})")
    return sorted(bad)


def test_every_ride_module_is_in_a_part():
    assert [m for m in MODULES if m.startswith("chassiskit.ride") and _ride_part(m) is None] == []
    assert _ride_part("chassiskit.ride.newthing") is None and _ride_part("chassiskit.ride.engine.newthing") == "engine"


def test_ride_parts_import_in_pipeline_order():
    bad = _ride_violations(_graph())
    assert not bad, "imports against ride's order:\n" + "\n".join(f"  {b}" for b in bad)


def test_ride_order_is_enforced():
    """The rules catch each arrow they exist for."""
    fake = {"chassiskit.ride.engine.kernels": {"chassiskit.ride.control.printed_upper_level", "chassiskit.ride.timing"},
            "chassiskit.ride.control.lqr": {"chassiskit.ride.simulation", "chassiskit.ride.codegen.lawgen", "chassiskit.ride.law"},
            "chassiskit.ride.simulation": {"chassiskit.ride.control.travel_guard", "chassiskit.ride.engine.prepare"},
            "chassiskit.ride.fullcar": {"chassiskit.ride.engine.prepare"}}
    assert _ride_violations(fake) == sorted([
        "chassiskit.ride.engine.kernels (engine) -> chassiskit.ride.control.printed_upper_level (control)",
        "chassiskit.ride.engine.kernels (engine) -> chassiskit.ride.timing (timing)",
        "chassiskit.ride.control.lqr (control) -> chassiskit.ride.simulation (simulate)",
        "chassiskit.ride.control.lqr (control) -> chassiskit.ride.codegen.lawgen (codegen)",
        "chassiskit.ride.simulation (simulate) -> chassiskit.ride.control.travel_guard (control)",
        "chassiskit.ride.fullcar (model) -> chassiskit.ride.engine.prepare (engine)"])


# --- no private parts of other packages -----------------------------------------------------------

#: Names that start with an underscore yet are documented public API: namedtuple's methods and fields
#: (to avoid clashing with field names) and ``os._exit``.
PUBLIC_UNDERSCORE = {"_fields", "_asdict", "_replace", "_make", "_field_defaults", "_exit"}


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__")) and name not in PUBLIC_UNDERSCORE


def _own_names() -> set[str]:
    """Every private name chassiskit defines itself (functions, classes, assigned names and attributes)."""
    own = set()
    for path in MODULES.values():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                own.add(node.name)
            elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                own.add(node.id)
            elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
                own.add(node.attr)
            elif isinstance(node, ast.arg):
                own.add(node.arg)
            elif isinstance(node, ast.alias):
                own.add(node.asname or node.name.split(".")[0])
    return {n for n in own if _private(n)}


def _third_party_private(source: str, own: set[str], filename: str = "<src>") -> list[str]:
    """Private modules, names or attributes of other packages used in ``source``: ``import x._y``,
    ``from x._y import z``, ``from x import _y``, ``import_module("x._y")`` (x not chassiskit);
    ``obj._name`` and ``getattr(obj, "_name")`` (also set/has/delattr) where ``obj`` is another
    package's module, or where ``_name`` is no name chassiskit defines (``self``/``cls`` aside)."""
    tree = ast.parse(source, filename=filename)
    foreign = set()  # names bound to another package's modules or objects in this file
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            foreign |= {(a.asname or a.name.split(".")[0]) for a in node.names if not a.name.startswith("chassiskit")}
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module and not node.module.startswith("chassiskit"):
            foreign |= {(a.asname or a.name) for a in node.names}

    def root(expr):
        while isinstance(expr, (ast.Attribute, ast.Call, ast.Subscript)):
            expr = expr.func if isinstance(expr, ast.Call) else expr.value
        return expr.id if isinstance(expr, ast.Name) else None

    def bad_attr(obj, name: str) -> bool:
        r = root(obj)
        if not _private(name) or r in ("self", "cls"):
            return False
        return r in foreign or name not in own

    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [f"{filename}:{node.lineno} import {a.name}" for a in node.names
                      if not a.name.startswith("chassiskit") and any(_private(p) for p in a.name.split("."))]
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module and not node.module.startswith("chassiskit"):
            if any(_private(p) for p in node.module.split(".")) or any(_private(a.name) for a in node.names):
                found.append(f"{filename}:{node.lineno} from {node.module} import {', '.join(a.name for a in node.names)}")
        elif isinstance(node, ast.Attribute) and bad_attr(node.value, node.attr):
            found.append(f"{filename}:{node.lineno} .{node.attr}")
        elif isinstance(node, ast.Call) and node.args:
            fn = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", None)
            text = lambda i: node.args[i].value if len(node.args) > i and isinstance(node.args[i], ast.Constant) and isinstance(node.args[i].value, str) else None
            if fn in ("getattr", "setattr", "hasattr", "delattr") and text(1) is not None and bad_attr(node.args[0], text(1)):
                found.append(f"{filename}:{node.lineno} {fn}(..., {text(1)!r})")
            elif fn in ("import_module", "__import__") and text(0) is not None and not text(0).startswith("chassiskit") \
                    and any(_private(p) for p in text(0).split(".")):
                found.append(f"{filename}:{node.lineno} {fn}({text(0)!r})")
    return found


def test_third_party_private_names_are_found():
    src = ("import typer._click\nfrom numba.core import _caching\nfrom distributed.utils import _forkserver_preload_set\n"
           "import numpy as np\nimport importlib\nx = dispatcher._cache\ny = self._mine\nz = np.linalg.norm\n"
           "c = getattr(dispatcher, '_cache', None)\nm = importlib.import_module('typer._click')\n"
           "q = np._core\nok = getattr(self, '_mine')\nmine = thing._mine\n")
    got = [g.split(":", 1)[1] for g in _third_party_private(src, {"_mine", "_core"})]
    assert got == ["1 import typer._click", "2 from numba.core import _caching",
                   "3 from distributed.utils import _forkserver_preload_set", "6 ._cache",
                   "9 getattr(..., '_cache')", "10 import_module('typer._click')", "11 ._core"]


def test_no_private_part_of_another_package_in_src():
    """No private module, name or attribute of numpy, scipy, numba, typer, click, dask, distributed, pyarrow, ...:
    an upgrade of the dependency can change or remove it without notice."""
    own = _own_names()
    found = [f for module, path in MODULES.items()
             for f in _third_party_private(path.read_text(encoding="utf-8"), own, str(path.relative_to(ROOT.parent)))]
    assert not found, "private parts of other packages:\n" + "\n".join(f"  {f}" for f in found)


def test_every_source_folder_is_an_installed_package():
    """A wheel holds the packages setuptools finds (pyproject's ``packages.find``): a folder of modules
    without ``__init__.py`` would be missing from every non-editable install."""
    import setuptools

    found = set(setuptools.find_packages(str(ROOT.parent)))
    folders = {".".join(p.parent.relative_to(ROOT.parent).parts) for p in ROOT.rglob("*.py")}
    assert folders - found == set()
