"""The engine: a model and a control law prepared once, stepped by a compiled kernel (or its NumPy twin).

- :mod:`.prepare`: :func:`~.prepare.prepare` -> :class:`~.prepare.Prepared` (exact discretisation,
  shifted state, step coordinates, the law's arrays, limits and latency);
- :mod:`.coordinates`: the real modal (or Schur) coordinates the kernels step in;
- :mod:`.arrays`: the named tuples of arrays the kernels take;
- :mod:`.kernels`: the single-run and batched kernels, compiled by numba, and their twins.

The engine runs any :class:`chassiskit.ride.law.DiscreteLaw`, designs none, and times nothing.
"""
