"""The kernels' disk cache: numba's own, flushed when a file whose compiled code a kernel runs changes."""

import numba
import numpy as np

from chassiskit.ride import batch, kernel


def test_the_files_each_kernel_runs_code_from_are_found():
    name = lambda fn: [p.rsplit("/", 1)[-1] for p in kernel._compiled_sources(fn)]
    assert name(kernel.run) == ["kernel.py", "allocation.py"]  # paper A's upper level, through kernel.feedforward
    assert name(batch.run_batch) == ["batch.py", "kernel.py", "allocation.py"]
    assert name(kernel.gemv) == ["kernel.py"]


def test_a_changed_dependency_flushes_the_cache(tmp_path, monkeypatch):
    """batch._limit_loops runs kernel.py's actuator rules: a stamp that is not the sources' digest
    (as after an edit of kernel.py) empties numba's cache of it, so the next call compiles afresh."""
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    fn = batch._limit_loops
    args = (np.ones((8, 2)), np.zeros((8, 2)), np.zeros((8, 2)), np.zeros(8, dtype=np.bool_), np.zeros(8, dtype=np.int64),
            np.full(8, 0.5), True, np.zeros((8, 2)), np.zeros(2, dtype=np.uint8))
    first = kernel.cached(fn)
    first(*args)
    assert sum(first.stats.cache_misses.values()) == 1
    stamps = list(tmp_path.rglob("*.sources.sha256"))
    assert len(stamps) == 1 and stamps[0].read_text() == kernel.sources_digest(fn)
    again = kernel.cached(fn)  # sources unchanged: numba's cache is used
    again(*args)
    assert sum(again.stats.cache_hits.values()) == 1
    stamps[0].write_text("the digest before an edit")
    fresh = kernel.cached(fn)
    fresh(*args)
    assert sum(fresh.stats.cache_hits.values()) == 0 and sum(fresh.stats.cache_misses.values()) == 1
    assert stamps[0].read_text() == kernel.sources_digest(fn)
