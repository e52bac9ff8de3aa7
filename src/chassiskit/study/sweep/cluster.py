"""The Dask side of a sweep: the optional dependencies, the local cluster's options checked before
anything starts, and the client (a running scheduler, or a loopback ``LocalCluster``).
"""

from __future__ import annotations

import os
from contextlib import contextmanager

from ...errors import InputError
from .. import forkserver
from ..forkserver import DASK_DEFAULT_TRIM, worker_environ  # noqa: F401  (re-exported: the sweep's Dask side)


def check_start(workers: int | None, dashboard_address: str | None) -> bool:
    """Options of the local cluster checked before the folder is touched; True when the dashboard
    would listen beyond this machine (the caller says so: it is unauthenticated)."""
    if workers is not None and workers < 1:
        raise InputError(f"must be >= 1, got {workers}", where="--workers")
    if dashboard_address is None:
        return False
    host, sep, port = dashboard_address.rpartition(":")
    if not sep or not port.isdigit() or not 0 <= int(port) <= 65535:
        raise InputError(f"expected HOST:PORT (e.g. 127.0.0.1:8787), got {dashboard_address!r}", where="--dashboard")
    return host.strip("[]") not in ("127.0.0.1", "localhost", "::1") and not host.startswith("127.")


def require_study_extra() -> None:
    """Dask and pyarrow are the optional ``study`` extra: say so instead of failing on an import."""
    import importlib.util

    missing = [m for m in ("distributed", "pyarrow") if importlib.util.find_spec(m) is None]
    if missing:
        raise InputError(f"sweeps need {' and '.join(missing)}: pip install 'chassiskit[study]'", where="chassiskit sweep")


@contextmanager
def connected(scheduler: str | None, workers: int | None, processes: bool, dashboard_address: str | None):
    """The client of a running ``scheduler``, or of a loopback LocalCluster started here; both closed on exit.

    A local cluster of processes forks its workers from :mod:`chassiskit.study.forkserver`'s server
    (started now unless it runs already), for as long as it lives: a worker its nanny restarts is forked
    too. They are spawned where that method is missing, when Dask's configuration holds a variable read
    at process start (``MALLOC_*``), or when the forked workers turn out not to have this configuration's
    environment (asked of each).
    """
    import dask
    from distributed import Client

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach the Dask scheduler: {exc}", where=f"--scheduler {scheduler}") from None
        with client:
            yield client
        return
    n = workers if workers is not None else (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)
    if n < 1:
        raise InputError(f"must be >= 1, got {n}", where="--workers")
    env = worker_environ()
    fork = processes and forkserver.usable(env) and forkserver.start()
    for forked in ((True, False) if fork else (False,)):
        config = dask.config.set(_cluster_config(env, forked))  # for the cluster's life: nannies read it at restarts
        config.__enter__()
        client = cluster = None
        try:
            if forked:
                forkserver.keep_preload()  # before the nannies' first use of the method (distributed is imported now)
            cluster = _local_cluster(n, processes, dashboard_address)
            if forked:
                forkserver.keep_preload()
            client = Client(cluster)
            if forked and not _workers_have(client, env):  # the server's environment is not this configuration's
                raise RuntimeError("forked workers without the configured environment")
            break
        except Exception:
            _close(client, cluster)
            config.__exit__(None, None, None)
            if not forked:
                raise
            # a server that died, a check that failed: the workers are spawned instead
    try:
        yield client
    finally:
        _close(client, cluster)
        config.__exit__(None, None, None)


def _cluster_config(env: dict, forked: bool) -> dict:
    """Dask's configuration while a local cluster lives: the workers' environment, and their start method
    (the fork server, or the user's own unless that is the fork server; spawn by default). Process-wide,
    as Dask's configuration is."""
    import dask

    method = dask.config.get("distributed.worker.multiprocessing-method", default="spawn")
    if forked:
        method = forkserver.METHOD
    elif method == forkserver.METHOD:
        method = "spawn"
    return {"distributed.nanny.pre-spawn-environ": env, "distributed.worker.multiprocessing-method": method}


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


def _workers_have(client, env: dict) -> bool:
    """Whether every worker of ``client``'s cluster comes from a server that set ``env`` as Dask's nanny
    would now (:func:`~chassiskit.study.forkserver.applied`) before it imported NumPy."""
    want = forkserver.applied(env)
    seen = client.run(forkserver.server_environ)
    return bool(seen) and all(got == want for got in seen.values())
