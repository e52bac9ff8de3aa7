"""BLAS threads (chassiskit.threads): one by default, the user's count when they chose one.

Reference: threadpoolctl's own report of the loaded BLAS's thread count, read inside and after
the calls, in fresh interpreters with controlled environments."""

import os
import subprocess
import sys

import pytest

CODE = """
import numpy, threadpoolctl
from chassiskit.threads import limit_blas_threads, single_blas_thread
blas = lambda: [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
inside = single_blas_thread(blas)()
limit_blas_threads()
print(inside[0], blas()[0], __import__("os").environ["OPENBLAS_NUM_THREADS"])
"""


def run(env_extra):
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "CHASSISKIT_BLAS_THREADS", "OMP_NUM_THREADS")}
    env.update(env_extra)
    r = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, env=env, check=True)
    return r.stdout.split()


def test_one_thread_by_default_and_for_child_processes():
    inside, after, child = run({})
    assert (inside, after, child) == ("1", "1", "1")


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs 2 cores for a count above 1 to show")
def test_the_users_count_is_kept():
    inside, after, child = run({"OPENBLAS_NUM_THREADS": "2"})
    assert (inside, after, child) == ("2", "2", "2")
    inside, _, child = run({"CHASSISKIT_BLAS_THREADS": "2"})
    assert (inside, child) == ("2", "2")
