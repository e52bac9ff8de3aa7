"""The kernels' disk cache is numba's own, which checks a compiled function against its own source file only.

So every function the compiled kernels run must be defined in ``chassiskit/ride/engine/kernels.py``
itself: code called from another chassiskit file could be stale in the cache after an edit of that
file. This walks the calls of the compiled kernels (through the twins' compiled bodies) and fails on
any chassiskit function defined elsewhere.
"""

import inspect

from chassiskit.ride.control import printed_upper_level
from chassiskit.ride.control.printed_upper_level import upper_level
from chassiskit.ride.engine import kernels


def _compiled_sources(fn) -> list:
    """The source files of every chassiskit function compiled ``fn`` runs, ``fn``'s own first."""
    seen, files, todo = set(), [], [fn]
    while todo:
        f = todo.pop()
        f = getattr(f, "py_func", f)  # a numba dispatcher: its Python function
        if f in seen or not inspect.isfunction(f) or not f.__module__.startswith("chassiskit."):
            continue
        seen.add(f)
        path = inspect.getfile(f)
        if path not in files:
            files.append(path)
        todo += [f.__globals__[n] for n in f.__code__.co_names if n in f.__globals__]
        if f in kernels.COMPILED_AS:
            todo.append(kernels.COMPILED_AS[f])
    return files


def test_the_walk_follows_twins_and_calls():
    # run -> law_cycle -> blocks_mv, whose compiled body is _blocks_mv_loops: all found, in one file
    assert kernels._blocks_mv_loops in kernels.COMPILED_AS.values()
    assert _compiled_sources(kernels.run) == [kernels.__file__]


def test_every_compiled_kernel_runs_code_of_its_own_file_only():
    for name, fn in {**{f"single/{k}": v for k, v in kernels.KERNELS.items()},
                     **{f"batch/{k}": v for k, v in kernels.BATCH_KERNELS.items()}}.items():
        assert _compiled_sources(fn) == [kernels.__file__], name


def test_the_walk_sees_another_file():
    """A function calling code of another chassiskit file is reported (the check can fail)."""
    assert _compiled_sources(_calls_elsewhere) == [__file__, printed_upper_level.__file__]


def _calls_elsewhere(r, P, ff):
    upper_level(r, P, ff)


_calls_elsewhere.__module__ = "chassiskit.tests"  # the walk follows chassiskit functions only
