"""The Dask side of a sweep: the optional dependencies, the local cluster's options checked before
anything starts, and the client (a running scheduler, or a loopback ``LocalCluster``).
"""

from __future__ import annotations

import os
from contextlib import contextmanager

from ...errors import InputError

#: Dask's own default of ``MALLOC_TRIM_THRESHOLD_`` for the worker processes it spawns [bytes].
DASK_DEFAULT_TRIM = 65536
#: Longest wait for the workers to silence their logs when a sweep is interrupted [s].
SILENCE_TIMEOUT_S = 2.0
#: Dask's configuration key of the modules each worker runs as it starts.
PRELOAD_KEY = "distributed.worker.preload"
#: The local cluster's own preload (:mod:`chassiskit.study.sweep.worker_setup`).
WORKER_SETUP = "chassiskit.study.sweep.worker_setup"
#: Dask's configuration key of the environment its nannies give the workers they start.
ENVIRON_KEY = "distributed.nanny.pre-spawn-environ"


def worker_environ() -> dict:
    """The environment Dask's nannies give the local workers, without Dask's default ``MALLOC_TRIM_THRESHOLD_``.

    Setting that variable (to any value) turns off glibc's dynamic mmap threshold, so every array above
    128 KiB is a fresh mapping whose pages fault in anew: a sweep case of 10 s took 20-21 ms instead of
    13-14 ms with it (one process, the same 96 cases; thresholds from 64 KiB to 128 MiB alike). The
    price: memory freed by a task stays with the worker's allocator for the next task instead of going
    back to the system, so Dask may report it as unmanaged memory. A value other than Dask's default
    (the user's own configuration) is kept.
    """
    import dask
    import distributed  # noqa: F401  (loads distributed's configuration defaults)

    environ = dict(dask.config.get(ENVIRON_KEY, default={}) or {})
    if str(environ.get("MALLOC_TRIM_THRESHOLD_")) == str(DASK_DEFAULT_TRIM):
        del environ["MALLOC_TRIM_THRESHOLD_"]
    return environ


def _preloads() -> list:
    """The user's configured worker preloads, and ours."""
    import dask

    mine = dask.config.get(PRELOAD_KEY, default=[]) or []
    mine = [mine] if isinstance(mine, str) else list(mine)
    return mine if WORKER_SETUP in mine else mine + [WORKER_SETUP]


def check_start(workers: int | None, dashboard_address: str | None) -> bool:
    """Options of the local cluster checked before the folder is touched (and the ``study`` extra:
    :func:`require_study_extra`); True when the dashboard would listen beyond the local host (the
    caller says so: it is unauthenticated)."""
    require_study_extra()
    if workers is not None and workers < 1:
        raise InputError(f"must be >= 1, got {workers}", where="--workers")
    if dashboard_address is None:
        return False
    host, sep, port = dashboard_address.rpartition(":")
    if not sep or not port.isdigit() or not 0 <= int(port) <= 65535:
        raise InputError(f"expected HOST:PORT (e.g. 127.0.0.1:8787), got {dashboard_address!r}", where="--dashboard")
    return host.strip("[]") not in ("127.0.0.1", "localhost", "::1") and not host.startswith("127.")


def require_study_extra() -> None:
    """Dask, pyarrow and pydantic (the spec's parsing) are the optional ``study`` extra: say so
    instead of failing on an import."""
    import importlib.util

    missing = [m for m in ("distributed", "pyarrow", "pydantic") if importlib.util.find_spec(m) is None]
    if missing:
        raise InputError(f"sweeps need {' and '.join(missing)}: pip install 'chassiskit[study]'", where="chassiskit sweep")


def _probe(address: str, timeout_s: float) -> None:
    """Connect to ``address`` and complete Dask's handshake within ``timeout_s``, or raise an
    InputError naming the address: a listener that accepts and never answers would otherwise keep
    ``Client`` waiting however short its own timeout (its handshake wait is not bounded)."""
    import asyncio

    from distributed.comm import connect

    async def handshake():
        comm = await asyncio.wait_for(connect(address, timeout=timeout_s), timeout_s)
        await comm.close()

    try:
        asyncio.run(handshake())
    except (asyncio.TimeoutError, TimeoutError):
        raise InputError(f"no answer from a Dask scheduler within {timeout_s:g} s (is a Dask scheduler listening there?)",
                         where=f"--scheduler {address}") from None
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot reach the Dask scheduler: {exc}", where=f"--scheduler {address}") from None


#: Deadline to connect to a --scheduler and complete the handshake [s] (a closed port fails at once).
CONNECT_TIMEOUT_S = 20.0


@contextmanager
def connected(scheduler: str | None, workers: int | None, processes: bool, dashboard_address: str | None):
    """The client of a running ``scheduler``, or of a loopback LocalCluster started here; both closed on exit.

    The local cluster's workers get :func:`worker_environ` (Dask's configuration, set for as long as the
    cluster lives: a nanny reads it again when it restarts its worker) and are started as Dask starts
    them (``distributed.worker.multiprocessing-method``, spawn by default).
    """
    import dask
    from distributed import Client

    if scheduler is not None:
        _probe(scheduler, CONNECT_TIMEOUT_S)
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach the Dask scheduler: {exc}", where=f"--scheduler {scheduler}") from None
        with client:
            yield client
        return
    n = workers if workers is not None else (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)
    if n < 1:
        raise InputError(f"must be >= 1, got {n}", where="--workers")
    # the workers ignore Ctrl-C (this process stops them: study.children) and get worker_environ()
    with dask.config.set({ENVIRON_KEY: worker_environ(), PRELOAD_KEY: _preloads()}):
        cluster = _local_cluster(n, processes, dashboard_address)
        client = None
        try:
            client = Client(cluster)
            yield client
        except BaseException as exc:
            if not isinstance(exc, (Exception, GeneratorExit)):  # a stop asked for: Ctrl-C, SIGTERM
                _silence_close(client)
            raise
        finally:
            _close(client, cluster)


def silence_logs() -> None:
    """Dask's loggers in this process at CRITICAL: a cluster stopped mid-task, on purpose, logs every
    task it cancels ("Async instruction ... ended with CancelledError") and every heartbeat it misses."""
    import logging

    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL)


def _silence_close(client) -> None:
    """Before a sweep stopped by Ctrl-C or SIGTERM closes its local cluster: the workers' and this process's Dask logs
    silenced (:func:`silence_logs`), so that the stop prints one line. The workers are asked through
    their event loops (which answer while a task runs), for at most :data:`SILENCE_TIMEOUT_S`."""
    silence_logs()
    if client is None:
        return
    import threading

    def ask():
        try:
            client.run(silence_logs, on_error="ignore")
        except Exception:  # noqa: BLE001 - a worker that cannot be reached logs nothing more anyway
            pass

    t = threading.Thread(target=ask, daemon=True)
    t.start()
    t.join(SILENCE_TIMEOUT_S)


def _close(client, cluster) -> None:
    for thing in (client, cluster):
        if thing is not None:
            try:
                thing.close()
            except Exception:  # noqa: BLE001 - closing what failed to start: nothing more to do
                pass


def _local_cluster(n: int, processes: bool, dashboard_address: str | None):
    from distributed import LocalCluster

    # Loopback only: the scheduler, the workers and their HTTP endpoints listen on 127.0.0.1. Without a dashboard
    # the scheduler still serves /health and /metrics, by default on port 8787 of every interface (and the in-process
    # transport would bind the workers' to the machine's address), hence tcp on 127.0.0.1 and a random loopback port.
    kw = {} if dashboard_address else {"scheduler_kwargs": {"dashboard": False, "dashboard_address": "127.0.0.1:0"}}
    return LocalCluster(n_workers=n, threads_per_worker=1, processes=processes, host="127.0.0.1", protocol="tcp://",
                        dashboard_address=dashboard_address, **kw)
