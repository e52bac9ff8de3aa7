"""Local sweep workers forked from a preloaded fork server (chassiskit.study.forkserver).

References: Dask's own configuration (the environment as distributed computes it once imported),
the worker's parent process (the server's pid), what the worker has loaded before its first task.
"""

import json
import os
import subprocess
import sys

import pytest

pytest.importorskip("distributed")

from chassiskit.study import forkserver  # noqa: E402
from chassiskit.study.sweep.cluster import connected  # noqa: E402

pytestmark = pytest.mark.skipif(not forkserver.available(), reason="no forkserver start method here")

_ENV_SCRIPT = """
import json, sys
from chassiskit.study import forkserver
before = forkserver.pre_spawn_environ()
loaded = sorted(m for m in ("distributed", "numpy") if m in sys.modules)
import distributed
print(json.dumps({"before": before, "after": forkserver.pre_spawn_environ(), "loaded": loaded}))
"""


@pytest.mark.parametrize("user", [False, True])
def test_pre_spawn_environ_without_distributed_is_distributeds(tmp_path, user):
    """Read before distributed is imported (NumPy neither), it equals what Dask gives once distributed is loaded,
    with a user's configuration file overriding one variable too."""
    env = dict(os.environ)
    if user:
        (tmp_path / "mine.yaml").write_text("distributed:\n  nanny:\n    pre-spawn-environ:\n      OMP_NUM_THREADS: 3\n")
        env["DASK_CONFIG"] = str(tmp_path)
    out = subprocess.run([sys.executable, "-c", _ENV_SCRIPT], env=env, capture_output=True, text=True, check=True,
                         timeout=120).stdout
    got = json.loads(out)
    assert got["loaded"] == []
    assert got["before"] == got["after"]
    assert "MALLOC_TRIM_THRESHOLD_" in got["after"]  # Dask's default is there to be dropped by worker_environ
    if user:
        assert str(got["after"]["OMP_NUM_THREADS"]) == "3"


def _worker_facts():
    import gc
    import os
    import sys

    from chassiskit.study import forkserver

    return {"ppid": os.getppid(), "frozen": gc.get_freeze_count(), "server_env": forkserver.server_environ(),
            "loaded": all(m in sys.modules for m in ("chassiskit.ride.batch", "chassiskit.study.sweep.execute")),
            "trim": os.environ.get("MALLOC_TRIM_THRESHOLD_"), "omp": os.environ.get("OMP_NUM_THREADS")}


def test_local_workers_are_forked_from_the_preloaded_server():
    """Each worker's parent is the server; before any task it has the case code loaded (the preload ran,
    gc frozen after it) and the environment Dask would have given a spawned worker, without Dask's
    default MALLOC_TRIM_THRESHOLD_."""
    from multiprocessing import forkserver as mp_forkserver

    with connected(None, 2, True, None) as client:
        facts = list(client.run(_worker_facts).values())
    server = mp_forkserver._forkserver._forkserver_pid
    assert len(facts) == 2
    for f in facts:
        assert f["ppid"] == server
        assert f["loaded"] and f["frozen"] > 10_000
        assert f["trim"] is None and f["omp"] == "1"
        assert f["server_env"] == forkserver.applied(forkserver.worker_environ())


@pytest.mark.parametrize("extra", [{"CHASSISKIT_TEST_WORKER_VAR": "x"}, {"MALLOC_TRIM_THRESHOLD_": 1 << 20}])
def test_workers_are_spawned_when_the_server_cannot_give_the_environment(monkeypatch, extra):
    """A configuration the server did not start with (changed since: asked of the workers), or a variable
    read at process start (a user's trim threshold): the workers are spawned, and have it."""
    from multiprocessing import forkserver as mp_forkserver

    from chassiskit.study.sweep import cluster

    assert forkserver.start()
    changed = {**forkserver.worker_environ(), **extra}
    monkeypatch.setattr(cluster, "worker_environ", lambda: changed)
    saved = dict(os.environ)  # the nanny writes the spawned workers' variables into this process's environment
    try:
        with connected(None, 1, True, None) as client:
            (f,) = client.run(_worker_facts).values()
            (env,) = client.run(lambda keys: {k: os.environ.get(k) for k in keys}, list(extra)).values()
    finally:
        os.environ.clear()
        os.environ.update(saved)
    assert f["ppid"] != mp_forkserver._forkserver._forkserver_pid
    assert env == {k: str(v) for k, v in extra.items()}


def test_a_server_that_cannot_start_leaves_the_workers_spawned(monkeypatch):
    """No AF_UNIX socket, say (a TMPDIR too long for one): start() says False and the sweep's workers are spawned."""
    from multiprocessing import forkserver as mp_forkserver

    def refuse():
        raise OSError("AF_UNIX path too long")

    monkeypatch.setattr(mp_forkserver, "ensure_running", refuse)
    assert forkserver.start() is False
    with connected(None, 1, True, None) as client:
        (f,) = client.run(_worker_facts).values()
    assert f["server_env"] is None and not f["loaded"]


def test_a_restarted_worker_is_forked_too():
    """The start method holds for the cluster's life: the worker its nanny starts again after it died comes
    from the server as well (its parent the server, its environment the server's)."""
    import time

    from multiprocessing import forkserver as mp_forkserver

    with connected(None, 1, True, None) as client:
        (before,) = client.run(os.getpid).values()
        client.restart()
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and len(client.scheduler_info()["workers"]) < 1:
            time.sleep(0.05)
        (f,) = client.run(_worker_facts).values()
        (after,) = client.run(os.getpid).values()
    assert after != before
    assert f["ppid"] == mp_forkserver._forkserver._forkserver_pid and f["server_env"] is not None


def test_the_preload_does_nothing_outside_a_server():
    """Imported in a process the server was not started for, the preload changes nothing (no environment, no
    frozen heap, no exit): it acts only with the parent's pid the server alone is given."""
    code = ("import gc, os; before = dict(os.environ); import chassiskit.study.worker_preload as w; "
            "print(w.START_ENV is None and dict(os.environ) == before and gc.get_freeze_count() == 0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.strip() == "True"


@pytest.mark.parametrize("argv,starts", [
    (["sweep", "s.toml", "--out", "o"], True),
    (["sweep", "run", "s.toml", "--out", "o"], True),
    (["sweep", "s.toml", "--out", "o", "--scheduler", "tcp://127.0.0.1:1"], False),
    (["sweep", "s.toml", "--scheduler=tcp://127.0.0.1:1"], False),
    (["sweep", "summarize", "o"], False),
    (["sweep", "--help"], False),
    (["sweep", "s.toml", "--help"], False),
    (["sweep"], False),
    (["ride", "simulate"], False),
])
def test_the_command_starts_the_server_only_for_a_local_sweep(monkeypatch, argv, starts):
    from chassiskit import script

    calls = []
    monkeypatch.setattr(forkserver, "start", lambda: calls.append(1) or True)
    script.start_sweep_workers(argv)
    assert script.local_sweep(argv) is starts and bool(calls) is starts


def test_the_installed_command_is_the_entry_point():
    """The console script runs chassiskit.script.main (which starts the server first); it answers --help."""
    out = subprocess.run([os.path.join(os.path.dirname(sys.executable), "chassiskit"), "--help"], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0 and "sweep" in out.stdout
    with open(os.path.join(os.path.dirname(sys.executable), "chassiskit"), encoding="utf-8") as f:
        assert "chassiskit.script" in f.read()
