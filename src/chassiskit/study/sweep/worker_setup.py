"""Dask worker preload of the local sweep cluster: the worker ignores Ctrl-C (its sweep stops it;
:mod:`chassiskit.study.children`)."""

from __future__ import annotations

from ..children import ignore_interrupts


def dask_setup(worker) -> None:  # Dask's preload hook, called once in each worker as it starts
    ignore_interrupts()
