"""Processes a study starts (Dask workers, design workers): Ctrl-C reaches the command, not them.

A terminal sends Ctrl-C's SIGINT to every process of its foreground group, so each worker a command
had started printed its own KeyboardInterrupt traceback (some 70 lines for a sweep) while the command
was stopping it. Each worker now ignores SIGINT as its first act (:func:`ignore_interrupts`: a Dask
worker through the preload :mod:`chassiskit.study.sweep.worker_setup`, a design worker through
:func:`run_ignoring_interrupts`); the command, which stops its workers when it stops, prints one line.

That leaves the worker's own start (its imports, up to a second), where a Ctrl-C could still print a
traceback from it. A signal ignored at fork and exec stays ignored, so a design worker is also started
inside :func:`ignoring_interrupts` (``Process.start`` takes 7-8 ms: a Ctrl-C in those is not seen, press
it again), which closes that window. A Dask cluster's start is no such moment (the command waits a
second or two for its workers), so a Ctrl-C in a sweep's first seconds may still show a worker's
traceback; the sweep stops all the same. (Blocking the signal instead of ignoring it does not carry
over: the standard library's process start unblocks SIGINT in the thread that starts the worker.)
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager


def ignore_interrupts() -> None:
    """Ignore SIGINT in this process from now on (in its main thread, where handlers are set; elsewhere
    nothing changes). For worker processes, whose parent handles Ctrl-C and stops them."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_ignoring_interrupts(target, *args):
    """``target(*args)`` after :func:`ignore_interrupts`: the target of a worker process."""
    ignore_interrupts()
    return target(*args)


@contextmanager
def ignoring_interrupts():
    """SIGINT ignored in this process for the block, the previous handler back after it: for the few
    milliseconds of starting a process, which then never sees Ctrl-C. Off the main thread nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    try:  # set inside the try: signal.signal raises a KeyboardInterrupt already pending, and the finally still runs
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


__all__ = ["ignore_interrupts", "ignoring_interrupts", "run_ignoring_interrupts"]
