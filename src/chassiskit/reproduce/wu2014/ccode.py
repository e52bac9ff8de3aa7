"""Paper A's Fig. 5 on the code an ECU would run: each scheme's law exported to C99, compiled, timed.

:func:`c_cycle_times` exports the report's centralized and hierarchical laws
(:func:`chassiskit.ride.codegen.c.c_code`, double precision, the kernel's force limit), compiles each
once with ``cc -O2 -std=c99`` and times them alternately, round by round, keeping each one's best
round (the least disturbed by the machine's other work): the hierarchical / centralized ratio of the
C step is then a ratio measured side by side, as ``benchmarks/bench_c.py`` does for every controller.
Without a C compiler the result is ``None`` with the reason, and the report says so.

:func:`law_cycle_times` times the same laws generated as code and compiled by numba (what
``control_cycle_ns`` reports per run) the same way, side by side, once the report's designs are made:
each run's own figure is one measurement taken while the background designs still run (on a 2-vCPU
AMD EPYC VM: 324 ns centralized, 339 ns hierarchical, a ratio of 1.05, where measured side by side
the laws take 317 and 172 ns, 0.54).
"""

from __future__ import annotations

#: Alternated rounds, and steps per batch / batches per round of the timing driver.
ROUNDS, N_STEPS, REPEATS = 5, 20000, 5


def c_cycle_times(laws: dict, force_limit: float, precision: str = "double") -> dict:
    """``{"ns": {label: ns per step}, "ratio": hierarchical / hinf, "compiler": path}`` for ``laws``
    (label -> DiscreteLaw, with ``"hinf"`` and ``"hierarchical"``), or ``{"ns": None, "reason": text}``."""
    from ...ride import timing
    from ...ride.codegen import c as export_c, compiler

    cc = compiler.find_compiler()
    if cc is None:
        return {"ns": None, "reason": "no C compiler (cc or $CC) on the host that ran the report"}
    timers = {}
    try:
        for k, law in laws.items():
            timers[k] = timing.CTimer(export_c.c_code(law, precision=precision, force_limit=force_limit))
        best = best_alternated({k: (lambda t=t: t.ns(N_STEPS, REPEATS)) for k, t in timers.items()}, ROUNDS)
    except compiler.CompilerError as exc:  # a compiler that fails is a note in the report, not a failed run
        return {"ns": None, "reason": f"the C compiler failed: {' '.join(str(exc).split())[:300]}"}
    finally:
        for t in timers.values():
            t.close()
    return {"ns": best, "ratio": best["hierarchical"] / best["hinf"], "compiler": cc,
            "flags": " ".join(export_c.CFLAGS), "precision": precision}


def law_cycle_times(laws: dict, model, force_limit: float, rounds: int = ROUNDS) -> dict:
    """``{label: ns}``: one cycle of each law (label -> DiscreteLaw) generated as code and compiled
    (:func:`chassiskit.ride.timing.control_cycle_ns`, batches of 2000 cycles, the median of 5), timed
    alternately round by round, each law's best round kept."""
    from ...ride.timing import control_cycle_ns

    for law in laws.values():  # compiled (or loaded from the disk cache) before any timing
        control_cycle_ns(law, model, force_limit, n=1, repeats=1)
    return best_alternated({k: (lambda law=law: control_cycle_ns(law, model, force_limit, n=2000, repeats=5))
                            for k, law in laws.items()}, rounds)


def best_alternated(timings: dict, rounds: int) -> dict:
    """``{label: best}`` of ``timings`` (label -> a call returning a time), called in turn round by round."""
    best = {k: float("inf") for k in timings}
    for _ in range(rounds):
        for k, timing in timings.items():
            best[k] = min(best[k], timing())
    return best
