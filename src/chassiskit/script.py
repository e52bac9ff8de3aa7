"""The ``chassiskit`` command (its console-script entry point): a local sweep's worker server started
before anything else is imported, then the command line (:mod:`chassiskit.cli`).

The server (:mod:`chassiskit.study.forkserver`) loads the case code for the workers in 1.1-1.45 s; started
here, before the command line imports typer, it overlaps 0.05 s more of this process's own start.
"""

from __future__ import annotations

import sys


def local_sweep(args: list[str]) -> bool:
    """Whether ``chassiskit ARGS`` runs a sweep on a local cluster: ``sweep [run] ...`` without
    ``--scheduler`` and without ``--help`` (``sweep summarize`` runs none)."""
    if len(args) < 2 or args[0] != "sweep" or args[1] in ("summarize", "--help", "-h"):
        return False
    return not any(a == "--scheduler" or a.startswith("--scheduler=") or a in ("--help", "-h") for a in args)


def start_sweep_workers(args: list[str]) -> None:
    """Start the fork server of a local sweep's workers when ``args`` run one (:func:`local_sweep`)."""
    if local_sweep(args):
        from .study import forkserver

        forkserver.start()


def main() -> None:  # pragma: no cover - the installed script
    from .threads import limit_blas_threads

    limit_blas_threads()  # first, so the server's environment is the one the command line then has
    start_sweep_workers(sys.argv[1:])
    from .cli import main as command_line

    status = command_line()
    # The process ends here: nothing needs collecting. Freezing the heap spares the interpreter's final
    # collections a walk over every object the numerical stack made (0.27 s of 2.4 s after a small sweep,
    # 0.05 s frozen: measured on the 2-core reference machine). Output is flushed as at any exit.
    import gc

    gc.freeze()
    sys.exit(status)
