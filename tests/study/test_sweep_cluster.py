"""The local cluster's worker environment (chassiskit.study.sweep.cluster.worker_environ)."""

import pytest

pytest.importorskip("distributed")

import dask  # noqa: E402
import distributed  # noqa: E402,F401  (loads Dask's distributed defaults)

from chassiskit.study.sweep.cluster import DASK_DEFAULT_TRIM, worker_environ  # noqa: E402


def test_dask_default_trim_threshold_is_dropped_and_the_rest_kept():
    # Dask's own default (distributed.yaml): the value this module knows it by
    assert dask.config.get("distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_") == DASK_DEFAULT_TRIM
    env = worker_environ()
    assert "MALLOC_TRIM_THRESHOLD_" not in env
    assert env["OMP_NUM_THREADS"] == 1  # the BLAS pinning Dask sets stays


def test_a_users_own_trim_threshold_is_kept():
    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": 1 << 20}):
        assert worker_environ()["MALLOC_TRIM_THRESHOLD_"] == 1 << 20
