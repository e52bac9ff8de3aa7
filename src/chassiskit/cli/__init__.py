"""The ``chassiskit`` command line: parses, calls the layers below, writes files. No physics here.

Exit status: 0 success; 2 bad input or usage (one line on stderr naming the file, row,
column or field); 1 internal error; 130 stopped by Ctrl-C; 143 stopped by SIGTERM.
"""

from __future__ import annotations

import os
import sys

import typer

from ..errors import ChassiskitError, InputError

app = typer.Typer(
    name="chassiskit",
    help="Suspension and chassis engineering: ride dynamics, active suspension control, steering-axis identification.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


_REGISTERED = False

#: Exit status of a command stopped by Ctrl-C (128 + SIGINT, as a shell reports it).
INTERRUPTED = 130
#: Exit status of a command stopped by SIGTERM (128 + 15).
TERMINATED = 143


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that every ``finally`` runs (temporaries removed)."""


def _on_sigterm(signum, frame):
    raise Terminated

#: Longest error line [characters]; longer ones keep their start (where) and end.
MAX_LINE = 400


def one_line(text: str) -> str:
    """``text`` as one printable line: control characters (a newline in a quoted CSV header, a
    TOML key, a library's multi-line message) escaped, and cut to :data:`MAX_LINE` characters."""
    out = "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in str(text))
    if len(out) > MAX_LINE:
        cut = len(out) - MAX_LINE + 40
        out = f"{out[:MAX_LINE - 140]} ... [{cut} characters left out] ... {out[-100:]}"
    return out


def _say(text: str) -> None:
    sys.stderr.write(one_line(text) + "\n")


def _register() -> None:
    """Attach the sub-commands once per process (main() may be called many times, e.g. by tests)."""
    global _REGISTERED
    if _REGISTERED:
        return
    _REGISTERED = True
    from . import kingpin, reproduce, ride, road, sweep  # noqa: F401  (each adds its sub-app)

    for mod in (ride, road, kingpin, sweep):
        app.add_typer(mod.app, name=mod.NAME)
    app.command(reproduce.NAME)(reproduce.reproduce)


def _is_help(exc: typer.TyperException) -> bool:
    """Whether ``exc`` is the usage error of a group called bare (``no_args_is_help``). Its message is the
    group's help text, or empty where typer has printed that help with rich already; a usage error
    proper says what is wrong."""
    message = exc.format_message()
    return getattr(exc, "ctx", None) is not None and (not message.strip() or message.lstrip().startswith("Usage:"))


def script() -> int:
    """The console script ``chassiskit`` and ``python -m chassiskit``: :func:`main`, then Ctrl-C ignored while
    the interpreter exits.

    A Ctrl-C that lands after the command has reported (while its status is returned, or the interpreter
    shuts down) made Python exit by SIGINT (status -2 to a parent, no longer 130) instead of with the
    status already printed: once the command is over, an interrupt changes nothing. Only here, in the
    process's own entry point; :func:`main`, called from a script or a test, leaves the caller's handler.
    """
    import signal

    try:
        status = main()
    except KeyboardInterrupt:  # between main's last line and its return
        status = INTERRUPTED
    for _ in range(2):  # signal.signal runs a pending handler first: the second call cannot meet one
        try:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            break
        except KeyboardInterrupt:
            status = INTERRUPTED
    return status


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``chassiskit`` script (``python -m chassiskit`` too).

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the command name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: 0 success, 1 failure or internal error, 2 bad input or usage,
        130 stopped by Ctrl-C, 143 stopped by SIGTERM.
    """
    import signal
    import threading

    from ..threads import limit_blas_threads

    limit_blas_threads()  # one BLAS thread here and in the workers started: see chassiskit.threads
    _register()
    debug = bool(os.environ.get("CHASSISKIT_DEBUG"))
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if main_thread else None
    try:
        status = _run(argv, debug)
    except Terminated:
        _say("chassiskit: terminated")
        status = TERMINATED
    except KeyboardInterrupt:  # one arriving after the command's own handling (while it reported)
        status = INTERRUPTED
    if main_thread:
        try:
            signal.signal(signal.SIGTERM, previous)
        except KeyboardInterrupt:  # signal.signal runs pending handlers: a Ctrl-C now changes nothing more
            status = status if status == INTERRUPTED else INTERRUPTED
    return status


def _run(argv, debug: bool) -> int:
    """``main`` without the signal set-up: the command, its errors as one line and exit status."""
    try:
        # Outside standalone mode typer returns the status of --help and of typer.Exit (130 for a
        # KeyboardInterrupt), else the command's own return value (None here).
        status = app(args=argv, standalone_mode=False)
    except typer.Exit as exc:  # raised outside typer's own handling
        return int(getattr(exc, "exit_code", 0) or 0)
    except typer.TyperException as exc:  # usage errors (typer's click exceptions derive from it)
        if _is_help(exc):  # a group called bare: its help is the answer
            sys.stderr.write(exc.format_message() + "\n")  # our own help text: several lines on purpose
            return 2
        _say(f"chassiskit: error: {exc.format_message()}")
        code = getattr(exc, "exit_code", 2)
        return code if isinstance(code, int) and code else 2
    except typer.Abort:
        _say("chassiskit: aborted")
        return 1
    except KeyboardInterrupt:  # where typer does not turn it into Exit(130) itself
        _say("chassiskit: interrupted")
        return INTERRUPTED
    except InputError as exc:
        if debug:
            raise
        _say(f"chassiskit: error: {exc}")
        return 2
    except ChassiskitError as exc:
        if debug:
            raise
        _say(f"chassiskit: failed: {exc}")
        return 1
    except Exception as exc:  # internal error: one line, the traceback with CHASSISKIT_DEBUG=1
        if debug:
            raise
        _say(f"chassiskit: internal error: {type(exc).__name__}: {exc} (set CHASSISKIT_DEBUG=1 for the traceback)")
        return 1
    if isinstance(status, int) and not isinstance(status, bool):
        if status == INTERRUPTED:
            _say("chassiskit: interrupted")
        return status
    return 0
