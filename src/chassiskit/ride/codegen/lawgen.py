"""A control law as generated code with its coefficients in it, compiled on its own by numba.

The simulation kernel evaluates every law through one generic block product
(:func:`chassiskit.ride.engine.kernels.blocks_mv`), whose loops run at about 1 ns per multiply-add on
paper A's 6-10-row local controllers against about 0.2 ns on the centralized law's one dense block
(measured, ``benchmarks/bench_cycle.py``): loop overhead, not arithmetic. An ECU does not run a
generic interpreter of matrices; its code generator (Embedded Coder, say) emits the law with its
coefficients in the code. This module does the same (timed by :mod:`chassiskit.ride.timing`, replayed by
:mod:`.replay`): :func:`law_module` writes the law
as a Python module, compiled by numba and cached on disk by the law's own text, with

* ``products(xc, meas, o)``: ``o = L [xc; meas]`` (``L = [[Cc, Dc], [Ac, Bc]]``), each block of
  ``L`` (:func:`chassiskit.ride.law.law_blocks`) either as straight-line code (blocks up to
  :data:`STRAIGHT_LINE_MAX` nonzeros) or, for a large dense block, as a loop over its columns with
  the coefficients a constant array; every sum in ascending column order, one fused multiply-add
  per term, as the kernel sums it, so the commands equal the kernel's;
* ``cycle(...)``: the rest of the kernel's :func:`chassiskit.ride.engine.kernels.law_cycle` (allocation,
  the law's road feedforward evaluated on the road sample, as an ECU would, carried error,
  semi-active rule, limit, anti-windup), with the kernel's own helpers;
* ``cycles(n, ...)``: ``n`` cycles back to back, for :func:`chassiskit.ride.timing.control_cycle_ns`.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

from ...files import atomic_path
from ..law import block_groups, grouped, guard_arrays, law_matrix

#: Blocks with at most this many nonzeros are written out term by term; larger ones loop.
STRAIGHT_LINE_MAX = 400


def _cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "chassiskit" / "laws"


def _fmt(v: float) -> str:
    return repr(float(v))


def law_source(law) -> str:
    """The module text of ``law`` (see the module docstring)."""
    g = grouped(law)
    M = law_matrix(g)
    nc, nu = g.Ac.shape[0], g.Cc.shape[0]
    src = lambda j: f"xc[{j}]" if j < nc else f"meas[{j - nc}]"
    consts, body, dims = [], [], []
    covered = set()
    for k, group in enumerate(block_groups(g)):
        for b, (rb, cb) in enumerate(group):
            covered.update(int(r) for r in rb)
            B = M[np.ix_(rb, cb)]
            if np.count_nonzero(B) <= STRAIGHT_LINE_MAX:
                for i, r in enumerate(rb):
                    body.append(f"    a = 0.0")
                    for j in np.flatnonzero(B[i]):
                        body.append(f"    a += {_fmt(B[i, j])} * {src(int(cb[j]))}")
                    body.append(f"    o[{int(r)}] = a")
            else:  # a dense block: column by column over a constant array, the rows contiguous
                # unsigned indices, as in the kernel: a signed one stops the inner loop vectorising
                name = f"V{k}_{b}"
                consts.append(f"{name} = np.array({np.ascontiguousarray(B.T).ravel().tolist()!r})")
                consts.append(f"R{k}_{b} = np.array({rb.tolist()!r}, dtype=np.int64)")
                consts.append(f"C{k}_{b} = np.array({cb.tolist()!r}, dtype=np.int64)")
                # the row count read at run time (dims, an argument), so the compiler vectorises the loop
                # rather than unrolling it into scalar operations
                body += [f"    nr = np.uint64(dims[{len(dims)}])",
                         "    for q in range(nr):", "        t[q] = 0.0",
                         f"    for j in range({cb.size}):", f"        c = C{k}_{b}[j]",
                         f"        x = xc[c] if c < {nc} else meas[c - {nc}]",
                         "        base = np.uint64(j) * nr",
                         "        for q in range(nr):", f"            t[q] += {name}[base + q] * x",
                         "    for q in range(nr):", f"        o[R{k}_{b}[q]] = t[q]"]
                dims.append(rb.size)
    for r in sorted(set(range(M.shape[0])) - covered):
        body.append(f"    o[{r}] = 0.0")
    alloc = []
    if g.allocation is not None:
        T = np.asarray(g.allocation, dtype=float)
        for i in range(nu):  # zero coefficients skipped: they add exactly nothing to the kernel's sum either
            alloc.append("        a = 0.0")
            alloc += [f"        a += {_fmt(T[i, j])} * cmd[{j}]" for j in np.flatnonzero(T[i])]
            alloc.append(f"        t8[{i}] = a")
        alloc += [f"        cmd[{i}] = t8[{i}]" for i in range(nu)]
    windup = []
    if g.anti_windup is not None and nc:  # the kernels' back_calculate: d = f - c, xc += Aw d, term by term in ascending d
        Aw = np.asarray(g.anti_windup, dtype=float)
        windup += [f"for i in range({nu}):", "    t8[i] = out[i] - cmd[i]"]
        for j in range(nu):
            rows = np.flatnonzero(Aw[:, j])
            if rows.size:
                windup.append(f"if t8[{j}] != 0.0:")
                windup += [f"    xc[{int(i)}] += {_fmt(Aw[i, j])} * t8[{j}]" for i in rows]
    ff = g.feedforward is not None
    guarded = g.travel_guard is not None
    if guarded:  # the end-stop guard: the kernels' travel_guard (its own flags: not contracted) with this law's constants
        gi, gp = guard_arrays(g.travel_guard, g.measurements, nu)
        consts.append(f"GI = np.array({gi.tolist()!r}, dtype=np.int64)")
        consts.append(f"GP = np.array({gp.tolist()!r})")
    step = ["products(xc, meas, o, t, dims)", *[f"cmd[{i}] = o[{i}]" for i in range(nu)],
            f"for i in range({nc}):", f"    xc[i] = o[{nu} + i]",
            *(["if True:"] + [a[4:] for a in alloc] if alloc else []),
            *([f"feedforward_cycle(wk, ffP, ff)", f"for i in range({nu}):", "    cmd[i] += ff[i]"] if ff else []),
            *(["travel_guard(cmd, meas, GI, GP)"] if guarded else []),
            f"for i in range({nu}):",
            "    c = cmd[i] + err[i] if carry_error else cmd[i]",
            "    c = dissipative(c, passive_mask[i], meas[vrel_index[i]] if passive_mask[i] else 0.0)",
            "    f = clip(c, u_max[i])", "    out[i] = f", "    if f != c:", "        s = 1",
            "    if carry_error:", "        err[i] = shortfall(cmd[i], u_max[i])", *windup]
    indent = lambda k: [" " * k + x for x in step]
    lines = [
        '"""Generated by chassiskit.ride.codegen.lawgen from one control law; do not edit (the file name is its hash)."""',
        # numba's cache of this file does not see edits of the compiled code it calls from the kernel's
        # files: their digest is part of the text, so a new digest is a new file (and a fresh compile)
        f"# compiled against the kernel sources {kernel_digest()}",
        *([f"# and the feedforward's sources {source_digest(g.feedforward.cycle)}"] if ff else []),
        "import numba", "import numpy as np",
        "from chassiskit.ride.engine.kernels import clip, dissipative, shortfall",
        *(["from chassiskit.ride.engine.kernels import travel_guard"] if guarded else []),
        *([f"from {g.feedforward.cycle.__module__} import {g.feedforward.cycle.__name__} as feedforward_cycle"] if ff else []),
        "", *consts, "",
        '@numba.njit(fastmath={"contract"}, cache=True)', "def products(xc, meas, o, t, dims):", *body, "", "",
        '@numba.njit(fastmath={"contract"}, cache=True)  # contracts the allocation only (the rest has no a*b + c)',
        "def cycle(wk, xc, meas, o, t, t8, cmd, ff, err, out, u_max, passive_mask, vrel_index, ffP, carry_error, dims):",
        "    s = 0", *indent(4), "    return s", "", "",
        '@numba.njit(fastmath={"contract"}, cache=True)  # the cycle written into the loop: a call per cycle cost ~130 ns',
        "def cycles(n, wk, xc, meas, u_max, passive_mask, vrel_index, ffP, carry_error, dims):",
        f"    nu = {nu}", f"    o = np.zeros({M.shape[0]})", f"    t = np.zeros({M.shape[0]})", "    t8 = np.zeros(nu)",
        "    cmd = np.zeros(nu)", "    ff = np.zeros(nu)", "    err = np.zeros(nu)", "    out = np.zeros(nu)", "    s = 0",
        "    for _ in range(n):", *indent(8), "    return s", ""]
    lines.append(f"DIMS = np.array({dims + [0]!r}, dtype=np.int64)  # pass as the dims argument")
    return "\n".join(lines)


def source_digest(fn) -> str:
    """Digest of the source file of ``fn`` (a numba dispatcher or a function): a generated law that
    calls it names it, so an edit of that file is a new generated file (numba's cache of the
    generated file does not check the files it calls into)."""
    import inspect

    return hashlib.sha256(Path(inspect.getfile(getattr(fn, "py_func", fn))).read_bytes()).hexdigest()[:20]


def kernel_digest() -> str:
    """Digest of the kernels' source, whose helpers a generated law runs."""
    from ..engine.kernels import source_digest

    return source_digest()[:20]


_LOADED: dict = {}


def law_module(law):
    """The compiled module of ``law`` (written once to the cache folder, named by its text's hash).

    Returns the module (``products``, ``cycle``, ``cycles``) and the law as ordered there
    (:func:`chassiskit.ride.law.grouped`: its measurement order is the module's).
    """

    text = law_source(law)
    digest = hashlib.sha256(text.encode()).hexdigest()[:20]
    if digest in _LOADED:
        return _LOADED[digest], grouped(law)
    folder = _cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:  # no writable cache: a temporary folder for this process
        folder = Path(tempfile.mkdtemp(prefix="chassiskit-laws-"))
    path = folder / f"law_{digest}.py"
    if not path.is_file():
        # each writer has its own temporary (atomic_path: PID and a random part) renamed over the
        # same name, so two processes generating the same law at once both leave the whole text
        with atomic_path(path) as tmp:
            tmp.write_text(text)
    name = f"chassiskit_law_{digest}"
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    _LOADED[digest] = mod
    return mod, grouped(law)
