"""Where a local sweep's worker processes come from: a fork server with the case code already loaded.

A spawned Dask worker starts a fresh interpreter and imports distributed, NumPy, SciPy, numba and the
case code, then loads each compiled kernel from numba's cache before its first case: about 1.8 s per
worker on a 2-core machine, on the critical path of every sweep (a sweep of 200 cases of 10 s computes
in about a second). Python's ``forkserver`` start method does that work once, in a single-threaded
server process started early (the CLI starts it before its own imports, so the two overlap); each
worker is then a fork of it and starts in milliseconds, with the kernels in memory (copy-on-write).

Not ``fork``: the client runs Dask's event loop in threads, and forking a threaded process can leave
a lock held forever in the child. The server is spawned fresh, imports :mod:`.worker_preload` and
forks nothing but workers. Dask supports the method (``distributed.worker.multiprocessing-method``,
set while the sweep's cluster lives): a worker that dies is forked again by its nanny.

The environment Dask sets before spawning a worker (``distributed.nanny.pre-spawn-environ``,
:func:`worker_environ`) is set by the server itself, first thing, before it imports NumPy (a forked
worker inherits the server's environment, not the client's). The client does not compute it before
starting the server (that needs Dask: 0.1 s the server would start later); it asks the workers
instead once they run (:func:`server_environ`), and spawns them when it differs (Dask's configuration
of it, or those variables in this process, changed meanwhile). Variables glibc reads at process start (``MALLOC_*``: a user's own
trim threshold) cannot be set that late: with one of them the workers are spawned.

What the workers get is a snapshot: the environment and chassiskit's code as they were when the server
started (the first local sweep of the process). A program that changes other variables, or reloads
chassiskit, between sweeps gets the old ones in the workers; ``CHASSISKIT_SWEEP_WORKERS=spawn`` turns
the server off (workers spawned, as Dask does by default). Only on Linux; elsewhere, or where the
server cannot start (no AF_UNIX socket), :func:`start` returns False and the workers are spawned.
"""

from __future__ import annotations

import os

#: The module the fork server imports once (the case code, its kernels loaded).
PRELOAD = "chassiskit.study.worker_preload"
METHOD = "forkserver"
#: Dask's own default of ``MALLOC_TRIM_THRESHOLD_`` for the worker processes it spawns [bytes].
DASK_DEFAULT_TRIM = 65536


KEY = "distributed.nanny.pre-spawn-environ"


def worker_environ() -> dict:
    """The environment Dask's nannies give the local workers, without Dask's default ``MALLOC_TRIM_THRESHOLD_``.

    Setting that variable (to any value) turns off glibc's dynamic mmap threshold, so every array above
    128 KiB is a fresh mapping whose pages fault in anew: a sweep case of 10 s took 20-21 ms instead of
    13-14 ms with it (one process, the same 96 cases, this 2-core VM; thresholds from 64 KiB to 128 MiB
    alike). The price: memory freed by a task stays with the worker's allocator for the next task
    instead of going back to the system, so Dask may report it as unmanaged memory. A value other than
    Dask's default (the user's own configuration) is kept.
    """
    environ = pre_spawn_environ()
    if str(environ.get("MALLOC_TRIM_THRESHOLD_")) == str(DASK_DEFAULT_TRIM):
        del environ["MALLOC_TRIM_THRESHOLD_"]
    return environ


def pre_spawn_environ() -> dict:
    """Dask's ``distributed.nanny.pre-spawn-environ``: the user's configuration over distributed's defaults.

    Read without importing distributed, which imports NumPy: the fork server sets this environment
    before NumPy loads its BLAS (which reads its thread count then). From the defaults file distributed
    itself loads at import (``distributed/distributed.yaml``), merged under the user's configuration as
    Dask merges defaults (tested equal to distributed's value); once distributed is imported, its own value.
    """
    import sys

    import dask

    if "distributed" not in sys.modules:
        try:
            defaults = _distributed_defaults()
        except Exception:  # noqa: BLE001 - a layout this does not know: ask distributed itself
            defaults = None
        if defaults is not None:
            return {**defaults, **(dask.config.get(KEY, default={}) or {})}
        import distributed  # noqa: F401  (loads distributed's configuration defaults)
    return dict(dask.config.get(KEY, default={}) or {})


def _distributed_defaults() -> dict | None:
    import importlib.util
    from pathlib import Path

    import yaml

    spec = importlib.util.find_spec("distributed")
    if spec is None or spec.origin is None:
        return None
    with open(Path(spec.origin).parent / "distributed.yaml", encoding="utf-8") as f:
        # libyaml's safe loader where PyYAML has it (3 ms instead of 26 ms on the server's critical path;
        # the same document: tested against distributed's own value)
        node = yaml.load(f, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    for part in KEY.split("."):
        node = node[part]
    return dict(node)


#: Set to ``spawn`` to have local workers spawned as Dask does by default (no fork server).
OPT_OUT = "CHASSISKIT_SWEEP_WORKERS"
#: The variable :func:`start` gives the server only: the client's pid (the preload acts only with it).
PARENT = "CHASSISKIT_FORKSERVER_PARENT"


def available() -> bool:
    """Whether local workers may come from the fork server: on Linux (forking after NumPy's BLAS has
    run is not known to be safe with macOS's Accelerate, and is untested there), with distributed
    installed, and unless ``CHASSISKIT_SWEEP_WORKERS=spawn``."""
    import importlib.util
    import multiprocessing
    import sys

    return (sys.platform.startswith("linux") and os.environ.get(OPT_OUT, "").strip().lower() != "spawn"
            and METHOD in multiprocessing.get_all_start_methods() and importlib.util.find_spec("distributed") is not None)


def start() -> bool:
    """Start the fork server in the background, once per process (returns at once; a server already
    running is kept). False where it is not :func:`available` or cannot start. The first worker forked
    waits for the server to finish importing :mod:`.worker_preload`.

    The server's preload list is process-wide: a program of its own using ``forkserver`` gets it too.
    """
    if not available():
        return False
    from multiprocessing import forkserver

    keep_preload()
    saved = os.environ.get(PARENT)
    os.environ[PARENT] = str(os.getpid())  # seen by a server started now (it removes it), then restored here
    try:
        forkserver.ensure_running()
    except Exception:  # noqa: BLE001 - e.g. no AF_UNIX socket here (a too long TMPDIR): spawned workers, as before
        return False
    finally:
        if saved is None:
            os.environ.pop(PARENT, None)
        else:
            os.environ[PARENT] = saved
    return True


def keep_preload() -> None:
    """Name :mod:`.worker_preload` as the server's preload, and keep distributed from replacing it.

    distributed's first use of the method (``distributed.utils.get_mp_context``, when a nanny starts its
    worker) imports every package it reports versions of, pandas among them, in this process (0.3 s of the
    sweep's critical path on the 2-core reference machine, in the event loop that starts the workers), to
    name them as the server's preload, replacing this list process-wide. The server our list started has
    them loaded already (distributed's worker, NumPy); what this process would import is never used here.
    So its private flag ``_forkserver_preload_set`` is set first: a workaround of a library detail, used
    only where that module has the flag (else distributed does as it did, and the list is named again
    after it, by :func:`chassiskit.study.sweep.cluster.connected`).
    """
    import multiprocessing
    import sys

    multiprocessing.get_context(METHOD).set_forkserver_preload([PRELOAD])
    utils = sys.modules.get("distributed.utils")
    if utils is not None and isinstance(getattr(utils, "_forkserver_preload_set", None), bool):
        utils._forkserver_preload_set = True


def usable(env: dict) -> bool:
    """Whether workers forked from the server can have the environment ``env``: not when it holds a
    variable read at process start (``MALLOC_*``), which the server sets too late."""
    return not any(k.startswith("MALLOC_") for k in env)


def applied(env: dict) -> dict:
    """The variables of ``env`` a worker gets, as Dask's nanny gives them to a spawned one (a variable
    already in this process's environment keeps its value there; strings), but for ``MALLOC_*``."""
    return {k: os.environ.get(k, str(v)) for k, v in env.items() if v is not None and not k.startswith("MALLOC_")}


def server_environ() -> dict | None:
    """Run on a worker: the environment the fork server had when it imported NumPy (:func:`applied`
    of its configuration), or None when this worker was not forked from a preloaded server."""
    import sys

    return getattr(sys.modules.get(PRELOAD), "START_ENV", None)
