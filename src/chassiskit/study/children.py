"""Processes a study starts (Dask workers, design workers): Ctrl-C reaches the command, not them.

A terminal sends Ctrl-C's SIGINT to every process of its foreground group, so each worker a command had
started printed its own KeyboardInterrupt traceback (some 70 lines for a sweep) while the command was
stopping it. A signal ignored when a process is started stays ignored in it (through fork and exec;
Python installs its KeyboardInterrupt handler, and asyncio its own, only over the default action), so a
worker started inside :func:`interrupts_to_this_process` never sees Ctrl-C, and the command, which
stops its workers when it stops, prints one line. (Blocking the signal instead would keep an interrupt
pending for the command, but the standard library's process start unblocks it in the thread that starts
the worker.)
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager


@contextmanager
def interrupts_to_this_process():
    """Ignore SIGINT in this process while processes are started inside the block (they keep ignoring it);
    the previous handler is back at the end. A Ctrl-C during the block (a worker's start: a second or
    less) is not seen: press it again. Off the main thread, where handlers cannot be set, nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


__all__ = ["interrupts_to_this_process"]
