"""BLAS threads: one. chassiskit's linear algebra is small (2-250 rows), where a threaded BLAS only costs.

OpenBLAS (numpy's and scipy's BLAS) starts one thread per core for every product, solve and
eigenvalue problem, however small. On matrices of a few dozen rows the threads' start-up and
synchronisation cost more than the arithmetic, and on a machine whose cores are busy (a Dask
sweep's workers, a second job) they wait for each other. On a 2-core VM (OpenBLAS 0.3.31, other
processes keeping the load near 8), one verified centralized design for 5 ms / 5 ms takes 282 s with
OpenBLAS's default threads and 16 s with one; the norm of its 62-state closed loop 9.9 s against 0.6 s.

:func:`limit_blas_threads` sets one thread for this process (``threadpoolctl``) and for the
processes it starts (``OPENBLAS_NUM_THREADS``, ``MKL_NUM_THREADS``), unless the user set them
(then their count is kept, here and around the routines below);
the command line calls it first thing. :func:`single_blas_thread` does the same around one call
(the synthesis and norm routines), for scripts and notebooks that never call the first.
``CHASSISKIT_BLAS_THREADS=N`` chooses another count for both.
"""

from __future__ import annotations

import functools
import os

_VARS = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
#: The user's own BLAS thread count, if the environment had one when chassiskit was imported.
_USER = next((os.environ[v] for v in _VARS if v in os.environ), None)


def _count() -> int:
    """``CHASSISKIT_BLAS_THREADS``, else the user's ``OPENBLAS_NUM_THREADS`` / ``MKL_NUM_THREADS``,
    else 1 (a value that is not a positive integer counts as 1)."""
    for v in (os.environ.get("CHASSISKIT_BLAS_THREADS"), _USER):
        if v is not None:
            try:
                return max(1, int(v))
            except ValueError:
                return 1
    return 1


def limit_blas_threads() -> None:
    """One BLAS thread (or ``CHASSISKIT_BLAS_THREADS``) for this process and the ones it starts,
    where the user has not chosen a count in the environment."""
    n = str(_count())
    for v in _VARS:
        os.environ.setdefault(v, n)
    if _USER is None:
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=int(n), user_api="blas")


def single_blas_thread(fn):
    """Run ``fn`` with one BLAS thread (or ``CHASSISKIT_BLAS_THREADS``); about 0.6 ms per call."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=_count(), user_api="blas"):
            return fn(*args, **kwargs)

    return wrapper
