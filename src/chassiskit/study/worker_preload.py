"""Imported once by the fork server local sweep workers are forked from (see :mod:`.forkserver`).

Importing it loads what a worker's first case needs: distributed's worker, the case code, and every
compiled kernel a run or a batched sweep group calls, from numba's on-disk cache
(:func:`chassiskit.ride.warmup.compile_kernels` on 0.2 s roads): 1.1 s on the 2-core machine of
session 9; 1.25-1.45 s on this session's (AMD EPYC, 2026-12-22): Dask's configuration 0.2, distributed
0.3, the kernels with the numba and SciPy they import 0.8 (numba's own start 0.25 of it). Nothing here may stop the server: a failure only leaves the work to
each worker, as with spawned ones. When the command that started the server has ended in the
meantime (it refused its input), the server stops between steps instead of loading on. It acts only
in a server :func:`chassiskit.study.forkserver.start` started (which names its pid in
``CHASSISKIT_FORKSERVER_PARENT`` for the server alone): imported anywhere else it does nothing.
"""

from __future__ import annotations

#: The environment Dask's configuration gives workers, as this server set it before importing NumPy.
START_ENV: dict | None = None


def _load() -> None:
    import os
    import sys

    from .forkserver import PARENT

    parent = os.environ.pop(PARENT, None)
    if parent is None:  # imported elsewhere than in a server chassiskit.study.forkserver.start started: nothing
        return
    global START_ENV
    try:  # first thing, before NumPy: the environment Dask gives its workers (the client checks it on them)
        from .forkserver import applied, worker_environ

        env = applied(worker_environ())
        if "numpy" not in sys.modules:  # else too late for the BLAS thread counts: no START_ENV, workers spawned
            os.environ.update(env)
            START_ENV = env
    except Exception:  # noqa: BLE001 - no START_ENV: the client spawns the workers instead
        pass

    def orphaned() -> None:  # the command ended meanwhile (a bad spec): stop, do not hold its output open
        if str(os.getppid()) != parent:
            os._exit(0)

    try:
        orphaned()
        import distributed.nanny  # noqa: F401  (the worker process's entry point)
        import distributed.worker  # noqa: F401

        orphaned()
        from ..ride.warmup import compile_kernels
        from .sweep import execute  # noqa: F401

        compile_kernels(between=orphaned)
    except Exception:  # noqa: BLE001 - the server must start regardless; workers import what is missing
        pass
    import platform

    platform.processor()  # cached for every worker forked (distributed asks at start; it runs `uname -p`)
    # What is loaded now lives as long as each worker: out of the collector's reach, its pages stay shared
    # with the server instead of being written by every full collection in every worker (gc.freeze's purpose).
    import gc

    gc.freeze()


_load()
