"""Cycle timing, on request only: how long one control cycle of a law takes as generated code, in the
simulation kernel, and as C; how long forming its measurements takes.

Nothing else in chassiskit times anything: a simulation's results never depend on how busy the
machine is. The timing loops here are compiled when first asked for in a process (not cached on
disk: they run the kernels' helpers, whose file is another, and a stale cache would time old code).
"""

from __future__ import annotations

import functools
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from .codegen.compiler import CompilerError, compile_with
from .codegen.c import CCode
from .engine.prepare import law_arrays
from .law import DiscreteLaw
from .metrics import DEFAULT_FORCE_LIMIT_N

N_ACT = 8


@functools.lru_cache(maxsize=None)
def _loops():
    """The compiled loops: ``n`` kernel law cycles back to back, and ``n`` measurement formations."""
    import numba

    from .engine.kernels import law_cycle, measure

    @numba.njit
    def law_cycles(n, meas, nc, B, TT, u_max, passive_mask, vrel_index, carry_error, guard_index, guard_par, AwT):
        nu = u_max.shape[0]
        xc = np.zeros(nc)
        o = np.zeros(nu + nc)
        t = np.zeros(B[1].shape[0])
        w = np.zeros(B[1].shape[0] + nc + meas.shape[0])
        t8 = np.zeros(nu)
        cmd = np.zeros(nu)
        FF = np.zeros((0, nu))
        err = np.zeros(nu)
        out = np.zeros(nu)
        s = 0
        for _ in range(n):
            s += law_cycle(xc, meas, t, w, o, t8, cmd, FF, 0, err, out, B, TT, u_max, passive_mask, vrel_index,
                           carry_error, guard_index, guard_par, AwT)
        return s

    @numba.njit
    def measure_cycles(n, x, wk, u, nm, CmT, DmuT, DmwT):
        meas = np.zeros(nm)
        acc = 0.0
        for _ in range(n):
            measure(x, wk, u, meas, CmT, DmuT, DmwT)
            acc += meas[0]
            x[0] += 1e-300
        return acc

    return law_cycles, measure_cycles


def _law_setup(law: DiscreteLaw, model):
    nx = model.A.shape[0]
    la = law_arrays(model, law, law.period_s, np.zeros((nx, 8)))
    rng = np.random.default_rng(0)
    return la, rng.normal(size=nx) * 1e-3, rng.normal(size=8) * 1e-2


def _median_ns(fn, n: int, repeats: int) -> float:
    fn(1)  # compile
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        fn(n)
        times.append((time.perf_counter_ns() - t0) / n)
    return float(np.median(times))


def control_cycle_ns(law: DiscreteLaw, model, force_limit: float = DEFAULT_FORCE_LIMIT_N, n: int = 2000, repeats: int = 15) -> float:
    """Median time of one cycle of ``law`` itself [ns]: measurements in, commands out, compiled on its own.

    The law is generated as code with its coefficients in it (:mod:`chassiskit.ride.codegen.lawgen`: small
    blocks written out term by term, a large dense block as a vectorised loop; the commands equal
    the simulation kernel's bit for bit), then the allocation, paper A's upper level when the law
    has one, the carried error, the semi-active rule and the limit, as an ECU's generated code
    would run them. ``n`` cycles back to back on fixed non-zero measurements and road sample,
    median over ``repeats`` batches, divided by ``n``. Forming the measurements from the plant's
    state is the plant's share (:func:`plant_step_ns`); the simulation kernel's own cost per cycle
    is :func:`kernel_cycle_ns`. The first call for a law compiles it (0.2-4 s; cached on disk).
    """
    from .codegen.lawgen import law_module

    la, x, wk = _law_setup(law, model)
    mod, g = law_module(law)
    meas = np.resize(x, la["CmT"].shape[1])
    xc = np.zeros(law.Ac.shape[0])
    ffP = np.zeros(1) if law.feedforward is None else np.ascontiguousarray(law.feedforward.params, dtype=float)
    args = (wk, xc, meas, np.full(N_ACT, force_limit), la["passive_mask"], la["vrel_index"], ffP, la["carry_error"],
            mod.DIMS)
    return _median_ns(lambda k: mod.cycles(k, *args), n, repeats)


def kernel_cycle_ns(law: DiscreteLaw, model, force_limit: float = DEFAULT_FORCE_LIMIT_N, n: int = 2000, repeats: int = 15) -> float:
    """Median time of one cycle of ``law`` as the simulation kernel runs it [ns] (its generic block
    product, :func:`chassiskit.ride.engine.kernels.law_cycle`): what a simulation step spends on the law.
    A road feedforward is evaluated before a run, not per cycle, and is not included."""
    la, x, wk = _law_setup(law, model)
    meas = np.resize(x, la["CmT"].shape[1])
    u_max = np.full(N_ACT, force_limit)
    args = (meas, law.Ac.shape[0], la["B"], la["TT"], u_max, la["passive_mask"],
            la["vrel_index"], la["carry_error"], la["guard_index"], la["guard_par"], la["AwT"])
    return _median_ns(lambda k: _loops()[0](k, *args), n, repeats)


def plant_step_ns(law: DiscreteLaw, model, n: int = 2000, repeats: int = 15) -> float:
    """Median time of forming the law's measurements from the plant state once [ns] (the plant's
    bookkeeping in a control cycle, common to every law in proportion to its measurement count)."""
    la, x, wk = _law_setup(law, model)
    u = np.zeros(N_ACT)
    args = (x, wk, u, la["CmT"].shape[1], la["CmT"], la["DmuT"], la["DmwT"])
    return _median_ns(lambda k: _loops()[1](k, *args), n, repeats)


_TIME_MAIN = """#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "{p}.h"
/* n steps back to back on fixed non-zero measurements, repeated; prints ns per step of each batch */
int main(int argc, char **argv)
{{
    long n, r, reps, k;
    int i;
    {p}_meas in;
    {p}_cmd out;
    struct timespec a, b;
    volatile double sink = 0.0;
    if (argc != 3) return 2;
    n = atol(argv[1]);
    reps = atol(argv[2]);
    for (i = 0; i < {nm1}; ++i) in.m[i] = ({p}_real)(1e-3 * ((i * 7919) % 13 - 6));
    {p}_init();
    for (k = 0; k < n; ++k) {{ {p}_step(&in, &out); sink += out.force[0]; }}  /* warm-up */
    for (r = 0; r < reps; ++r) {{
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (k = 0; k < n; ++k) {{ {p}_step(&in, &out); sink += out.force[k % {p_upper}_N_CMD]; }}
        clock_gettime(CLOCK_MONOTONIC, &b);
        printf("%.6f\\n", ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / (double)n);
    }}
    return sink == 12345.678 ? 1 : 0;
}}
"""


class CTimer:
    """A law's step compiled once with a timing driver; call :meth:`ns` for the median ns per step.

    Use as a context manager (the executable lives in a temporary folder until it closes).
    """

    def __init__(self, code: CCode):
        self.code = code
        self._dir = tempfile.TemporaryDirectory(prefix="chassiskit-c-")
        main = _TIME_MAIN.format(p=code.prefix, p_upper=code.prefix.upper(), nm1=max(len(code.measurements), 1))
        self.exe = compile_with(code, main, Path(self._dir.name))

    def times(self, n: int = 20000, repeats: int = 15) -> np.ndarray:
        """ns per step of each of ``repeats`` batches of ``n`` steps."""
        r = subprocess.run([str(self.exe), str(int(n)), str(int(repeats))], capture_output=True, text=True)
        if r.returncode != 0:
            raise CompilerError(f"the timing driver exited with status {r.returncode}")
        return np.array([float(v) for v in r.stdout.split()])

    def ns(self, n: int = 20000, repeats: int = 15) -> float:
        return float(np.median(self.times(n, repeats)))

    def close(self) -> None:
        self._dir.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def c_step_ns(law: DiscreteLaw | None, model=None, precision: str = "double", n: int = 20000, repeats: int = 15,
              force_limit: float = DEFAULT_FORCE_LIMIT_N) -> float:
    """Median time of one step of ``law`` exported to C and compiled with ``cc -O2 -std=c99`` [ns].

    The law's C code (:func:`chassiskit.ride.codegen.c.c_code`) is compiled with a small timing driver in a temporary
    folder (the step in its own translation unit, called once per cycle as an ECU's scheduler
    would), run ``repeats`` batches of ``n`` steps back to back on fixed non-zero measurements
    after one warm-up batch, and the median of the batches' ns per step returned. ``model`` is
    accepted for symmetry with :func:`control_cycle_ns` and unused
    (the step's cost does not depend on the plant). Compiling takes 0.1-1 s.

    Raises
    ------
    CompilerError
        No C compiler, or it failed.
    """
    from .codegen.c import c_code

    with CTimer(c_code(law, precision=precision, force_limit=force_limit)) as t:
        return t.ns(n, repeats)



#: What :func:`cycle_ns` timed: the law exported to C and compiled, or generated as numba code.
C_STEP, GENERATED_LAW = "C step", "generated law"


#: The choices of :func:`cycle_ns`'s ``source``.
CYCLE_SOURCES = ("auto", C_STEP, GENERATED_LAW)


def cycle_ns(law: DiscreteLaw, model, force_limit: float = DEFAULT_FORCE_LIMIT_N, source: str = "auto") -> tuple[float, str]:
    """One control cycle of ``law`` as an ECU would run it [ns], and what was timed.

    ``source="auto"``: the C step (:func:`c_step_ns`: the law exported to C99, compiled with
    ``cc -O2``) where a C compiler exists and the law can be exported (not a law with a road
    feedforward, nor an unlimited force), otherwise the law generated as numba code
    (:func:`control_cycle_ns`). ``C_STEP`` times the C step or raises; ``GENERATED_LAW`` times the
    generated law in any case (several laws compared on one footing). Returns ``(ns, C_STEP)`` or
    ``(ns, GENERATED_LAW)``.

    Raises
    ------
    InputError
        An unknown ``source``, or ``C_STEP`` for a law the C export does not write.
    CompilerError
        ``C_STEP`` and no C compiler, or it failed.
    """
    import math

    from ..errors import InputError
    from .codegen.compiler import find_compiler

    if source not in CYCLE_SOURCES:
        raise InputError(f"must be one of {', '.join(CYCLE_SOURCES)}, got {source!r}", where="cycle source")
    exportable = law.feedforward is None and math.isfinite(force_limit)
    if source == C_STEP:
        if not exportable:
            raise InputError("the C export writes no road feedforward and no unlimited force", where="cycle source")
        return c_step_ns(law, model, force_limit=force_limit), C_STEP
    if source == "auto" and exportable and find_compiler() is not None:
        try:
            return c_step_ns(law, model, force_limit=force_limit), C_STEP
        except (CompilerError, OSError):
            pass  # a compiler or a driver that fails: the generated law is timed instead
    return control_cycle_ns(law, model, force_limit), GENERATED_LAW
