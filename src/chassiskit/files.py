"""Files in and out: one atomic-write helper, JSON text of numpy data, and the one TOML reader.

Low level on purpose (it imports only :mod:`chassiskit.errors` and, to read text,
:mod:`chassiskit.csvread`): the CLI, the sweeps and the
reproduction all write through it, so an output is never seen half-written, a killed
command's temporaries are cleaned up by the next write, and every output gets the usual
file permissions. Every TOML input (vehicles, column maps, sweep specs) is read by
:func:`read_toml`, whose errors name the file and line.
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import re
import shutil
import stat
import sys
import tempfile
from pathlib import Path
from typing import Iterator

from .csvread import read_text
from .errors import InputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10 (pyproject: tomli for python_version < "3.11")
    import tomli as tomllib

__all__ = ["atomic_outputs", "atomic_path", "dumps", "loads_toml", "read_toml", "remove_stale_temporaries",
           "usual_permissions", "write_json"]


def usual_permissions(path: str | os.PathLike) -> None:
    """Give ``path`` the permissions a plainly created file gets (``0o666`` less the umask):
    ``mkstemp`` and ``mkdtemp`` make their files private (``0o600``)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


#: errno values that are the environment's, not chassiskit's: named with the output, exit 2.
_ENVIRONMENT_ERRNO = {errno.ENOSPC, errno.EROFS, errno.EACCES, errno.EPERM, errno.EDQUOT, errno.EISDIR, errno.ENOTDIR,
                      errno.ENOENT, errno.EEXIST, errno.ENOTEMPTY, errno.EFBIG}


def _about(exc: OSError, staged) -> bool:
    """Whether ``exc`` is the environment refusing one of these outputs (``staged``: (final,
    temporary) pairs): an errno of :data:`_ENVIRONMENT_ERRNO`, about no file or one of theirs."""
    if exc.errno not in _ENVIRONMENT_ERRNO:
        return False
    if exc.filename is None:
        return True
    name = Path(os.fsdecode(exc.filename))
    return any(name in (f, t) or name.parent == f.parent for f, t in staged)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, *, durable: bool = False) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it to ``path`` only on success.

    Nothing is left at ``path`` (nor the temporary) when the body raises, so a failed
    command never leaves a partial output that looks valid. The temporary is named
    ``.NAME.PID.XXXXXXXX.SUFFIX`` (the output's own suffix, so writers that choose the format
    by extension see the right one); those of processes that are gone are removed first.

    Parameters
    ----------
    path : path-like
        The output. Its folder is created if missing.
    durable : bool
        Flush the file to disk (``fsync``) before the rename, so that after a power loss the
        output is either the old file or all of the new one (the sweep's result files).

    Raises
    ------
    InputError
        The temporary cannot be created (naming ``path``).
    """
    final = Path(path)
    if is_stream(final):
        yield from _via_stream(final)
        return
    final, tmp_path = _stage(final)
    try:
        try:
            yield tmp_path
            if durable:
                with open(tmp_path, "rb") as fh:
                    os.fsync(fh.fileno())
            os.replace(tmp_path, final)
        except OSError as exc:  # a full disk, a read-only folder, a name that became a folder: named
            if not _about(exc, [(final, tmp_path)]):
                raise
            raise InputError(f"cannot write: {exc.strerror}", where=str(final)) from None
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def is_stream(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a stream rather than a file to replace: this process's stdout or stderr
    (``/dev/stdout``, even when a regular file is behind it), a FIFO, a character device or a
    socket, or a link through ``/proc/*/fd`` or ``/dev/fd``. A regular file under ``/dev/shm`` is a file."""
    p = Path(path)
    try:
        mode = os.stat(p).st_mode
    except OSError:
        return False
    if stat.S_ISFIFO(mode) or stat.S_ISCHR(mode) or stat.S_ISSOCK(mode) or _own_stream(p) is not None:
        return True
    link, seen = p, 0
    while link.is_symlink() and seen < 40:  # the link chain, not its end: /dev/stdout -> /proc/self/fd/1 -> a file
        target = os.readlink(link)
        if target.startswith(("/proc/", "/dev/fd/")):
            return True
        link, seen = (link.parent / target), seen + 1
    return False


def _own_stream(path: Path):
    """``sys.stdout`` or ``sys.stderr`` when ``path`` is the file behind it, else ``None``."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    for stream in (sys.stdout, sys.stderr):
        try:
            if os.path.samestat(st, os.fstat(stream.fileno())) and hasattr(stream, "buffer"):
                return stream
        except (OSError, ValueError, AttributeError):  # a replaced stream without a descriptor (pytest's capture)
            continue
    return None


def _via_stream(final: Path) -> Iterator[Path]:
    """:func:`atomic_path` for a stream: the output is made in a temporary file and copied to the stream
    (appended: behind ``/dev/stdout`` may be a regular file holding earlier output) only on success.
    Renaming onto ``/dev/stdout`` would replace the device link itself (as root it did)."""
    with tempfile.TemporaryDirectory(prefix="chassiskit-") as d:
        tmp_path = Path(d) / (final.name + (final.suffix or ".tmp"))
        yield tmp_path
        try:
            own = _own_stream(final)
            with open(tmp_path, "rb") as src:
                if own is not None:  # this process's stdout / stderr: through it, in order with what it printed
                    own.flush()
                    shutil.copyfileobj(src, own.buffer)
                    own.flush()
                else:
                    with open(final, "ab") as dst:
                        shutil.copyfileobj(src, dst)
        except OSError as exc:
            raise InputError(f"cannot write: {exc.strerror}", where=str(final)) from None


def remove_stale_temporaries(final: Path, suffix: str) -> None:
    """Remove the temporaries of ``final`` left by a command that was killed (SIGKILL, power
    loss): ``.NAME.PID.XXXXXXXX.SUFFIX`` whose process no longer runs (one was 3.8 GB)."""
    pattern = re.compile(rf"\.{re.escape(final.name)}\.(\d+)\.[A-Za-z0-9_]{{8}}{re.escape(suffix)}")
    with contextlib.suppress(OSError):
        for entry in os.scandir(final.parent):
            m = pattern.fullmatch(entry.name)
            if m is None or not entry.is_file(follow_symlinks=False) or _alive(int(m.group(1))):
                continue
            with contextlib.suppress(FileNotFoundError):
                os.unlink(entry.path)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


@contextlib.contextmanager
def atomic_outputs(*paths) -> Iterator[list]:
    """Like :func:`atomic_path` for several outputs at once, all or nothing: every output is written
    to a temporary first, and only when the body has succeeded and every final name can still be
    replaced (none became a folder meanwhile) are they renamed into place; if a rename fails, the
    outputs already renamed by this call are removed again. ``None`` entries are passed through as
    ``None``; a stream (``/dev/stdout``) gets its output once the files are in place.

    Raises
    ------
    InputError
        An output that cannot be written (a full disk, a read-only folder, a name that became a
        folder), naming it.
    """
    staged: list = []  # (final, temporary) of the files
    with contextlib.ExitStack() as streams:
        temps = []
        try:
            for p in paths:
                if p is None:
                    temps.append(None)
                elif is_stream(p):
                    temps.append(streams.enter_context(atomic_path(p)))
                else:
                    staged.append(_stage(Path(p)))
                    temps.append(staged[-1][1])
            try:
                yield temps
            except OSError as exc:
                if not _about(exc, staged):
                    raise
                final = next((f for f, t in staged if exc.filename and str(t) == str(exc.filename)), None)
                names = str(final) if final is not None else ", ".join(str(f) for f, _ in staged) or "the output"
                raise InputError(f"cannot write: {exc.strerror}", where=names) from None
            for final, _ in staged:  # every name still takes a file: else nothing is renamed
                if final.is_dir() and not final.is_symlink():
                    raise InputError("is a folder: nothing was written", where=str(final))
            done = []
            try:
                for final, tmp in staged:
                    os.replace(tmp, final)
                    done.append(final)
            except OSError as exc:
                for f in done:
                    with contextlib.suppress(OSError):
                        os.unlink(f)
                bad = staged[len(done)][0]
                raise InputError(f"cannot write: {exc.strerror}; nothing was written", where=str(bad)) from None
        finally:
            for _, tmp in staged:
                with contextlib.suppress(FileNotFoundError, OSError):
                    tmp.unlink()


def _stage(final: Path) -> tuple[Path, Path]:
    """``(final, temporary)`` for one output file (:func:`atomic_path`, :func:`atomic_outputs`): the
    temporary ``.NAME.PID.XXXXXXXX.SUFFIX`` beside it, those of processes that are gone removed first;
    a link is written through to the file it names, and kept (renaming onto the link would replace it)."""
    if final.is_symlink():
        final = Path(os.path.realpath(final))
    suffix = final.suffix or ".tmp"
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(final, suffix)
        fd, tmp = tempfile.mkstemp(prefix=f".{final.name}.{os.getpid()}.", suffix=suffix, dir=final.parent)
    except OSError as exc:
        raise InputError(f"cannot write: {exc.strerror}", where=str(final)) from None
    os.close(fd)
    usual_permissions(Path(tmp))
    return final, Path(tmp)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    np = sys.modules.get("numpy")  # no NumPy object exists unless NumPy is loaded (this module does not load it:
    if np is not None:             # 0.1 s of `chassiskit --help`)
        if isinstance(obj, np.ndarray):
            return _jsonable(obj.tolist())
        if isinstance(obj, (np.floating,)):
            return float(obj) if np.isfinite(obj) else None
        if isinstance(obj, (np.integer,)):
            return int(obj)
        if isinstance(obj, (np.bool_,)):
            return bool(obj)
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def dumps(obj) -> str:
    """JSON text of ``obj`` (numpy arrays and scalars converted, non-finite as null)."""
    return json.dumps(_jsonable(obj), indent=2, allow_nan=False)


def write_json(obj, path: str | os.PathLike) -> None:
    """Write ``obj`` as JSON atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(dumps(obj) + "\n")


def loads_toml(text: str, where: str) -> dict:
    """The table of the TOML document ``text``, read from ``where`` (a file name, for messages).

    Raises
    ------
    InputError
        Not valid TOML: the message gives the parser's reason and column, ``where`` the line
        (the last line when the document ends early); an integer of over 4300 digits; tables or
        arrays nested deeper than :data:`MAX_TOML_DEPTH`.
    """
    try:
        data = tomllib.loads(text)
    except RecursionError:  # arrays or inline tables nested thousands deep
        raise InputError(f"not valid TOML here: nested deeper than {MAX_TOML_DEPTH} levels", where=where) from None
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
        if m:
            raise InputError(f"not valid TOML: {msg[: m.start()].strip()} (column {m.group(2)})",
                             where=f"{where}, line {m.group(1)}") from None
        if "end of document" in msg:
            raise InputError(f"not valid TOML: {msg}", where=f"{where}, line {text.count(chr(10)) + 1}") from None
        raise InputError(f"not valid TOML: {msg}", where=where) from None
    except ValueError as exc:  # tomllib on an integer of over 4300 digits
        raise InputError(f"not valid TOML: {exc}", where=where) from None
    if _depth(data) > MAX_TOML_DEPTH:
        raise InputError(f"not valid TOML here: nested deeper than {MAX_TOML_DEPTH} levels", where=where)
    return data


#: Deepest nesting of tables and arrays a TOML input may have (chassiskit's own need two or three).
MAX_TOML_DEPTH = 32


def _depth(value, level: int = 0) -> int:
    """Nesting depth of dicts and lists in ``value`` (stops counting past :data:`MAX_TOML_DEPTH`)."""
    if level > MAX_TOML_DEPTH or not isinstance(value, (dict, list)):
        return level
    items = value.values() if isinstance(value, dict) else value
    return max((_depth(v, level + 1) for v in items), default=level + 1)


def read_toml(path: str | os.PathLike) -> dict:
    """The table of a UTF-8 TOML file (read by :func:`chassiskit.csvread.read_text`, the one
    text-file reader: a byte-order mark is dropped).

    Raises
    ------
    InputError
        No such file, not a file, unreadable, not UTF-8, a NUL byte, not valid TOML
        (:func:`loads_toml`); the message names the file.
    """
    return loads_toml(read_text(path), str(path))
