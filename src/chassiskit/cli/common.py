"""What every CLI command shares: error handling, atomic outputs, JSON printing."""

from __future__ import annotations

import contextlib
import json
import os
import re
import sys
import tempfile
from pathlib import Path
from typing import Iterator

import numpy as np

from ..errors import InputError


#: Figure formats ``--plot`` accepts, chosen by the file's extension (matplotlib's writers).
PLOT_FORMATS = ("png", "pdf", "svg", "svgz", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp")


def check_outputs(outputs: dict, inputs: dict | None = None, plots: tuple = ("--plot",)) -> None:
    """Refuse, before any work, outputs that cannot be written or would clobber something.

    ``outputs`` and ``inputs`` map an option name to a path (or ``None``). Refused, with exit 2
    naming the option: a folder, a dangling symbolic link, something other than a regular
    file, a place that cannot be created or written, two options naming one file, an output
    naming an input, and for the options in ``plots`` an extension not in :data:`PLOT_FORMATS`.
    """
    seen = {}
    for opt, path in outputs.items():
        if path is None:
            continue
        p = Path(path)
        where = f"{opt} {p}"
        if p.is_symlink() and not p.exists():
            raise InputError("a symbolic link to nothing", where=where)
        if p.is_dir():
            raise InputError("is a folder; give a file name", where=where)
        if p.exists() and not p.is_file():
            raise InputError("exists and is not a regular file", where=where)
        up = p.absolute().parent
        while not up.exists() and not up.is_symlink():
            up = up.parent
        if not up.is_dir():
            raise InputError(f"cannot create it: {up} is not a folder", where=where)
        if not os.access(up, os.W_OK | os.X_OK):
            raise InputError(f"cannot write in {up}", where=where)
        if opt in plots:
            ext = p.suffix[1:].lower()
            if ext not in PLOT_FORMATS:
                got = f"'.{ext}'" if ext else "none"
                raise InputError(f"the extension sets the format; one of {', '.join(PLOT_FORMATS)}, got {got}", where=where)
        key = os.path.realpath(p)
        if key in seen:
            raise InputError(f"the same file as {seen[key]}", where=where)
        seen[key] = opt
    for opt, path in (inputs or {}).items():
        if path is not None and os.path.realpath(path) in seen:
            out = seen[os.path.realpath(path)]
            raise InputError(f"would overwrite the input {opt}", where=f"{out} {outputs[out]}")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it to ``path`` only on success.

    Nothing is left at ``path`` (nor the temporary) when the body raises, so a failed
    command never leaves a partial output that looks valid.
    """
    final = Path(path)
    suffix = final.suffix or ".tmp"
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(final, suffix)
        fd, tmp = tempfile.mkstemp(prefix=f".{final.name}.{os.getpid()}.", suffix=suffix, dir=final.parent)
    except OSError as exc:
        raise InputError(f"cannot write: {exc.strerror}", where=str(final)) from None
    os.close(fd)
    tmp_path = Path(tmp)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)  # mkstemp makes 0600; an output should get the usual permissions
    try:
        yield tmp_path
        os.replace(tmp_path, final)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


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
    """Like :func:`atomic_path` for several outputs at once: all are renamed into place only if the
    body succeeds, none otherwise. ``None`` entries are passed through as ``None``."""
    with contextlib.ExitStack() as stack:
        yield [None if p is None else stack.enter_context(atomic_path(p)) for p in paths]


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating,)):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def dumps(obj) -> str:
    """JSON text of ``obj`` (numpy arrays and scalars converted, non-finite as null)."""
    return json.dumps(_jsonable(obj), indent=2, allow_nan=False)


def print_json(obj) -> None:
    sys.stdout.write(dumps(obj) + "\n")


def write_json(obj, path: str | os.PathLike) -> None:
    """Write ``obj`` as JSON atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(dumps(obj) + "\n")


def design_cached(fn):
    """Run a command with the on-disk cache of verified H-infinity designs in place
    (:mod:`chassiskit.study.design_cache`: a design made once is loaded and re-verified, about
    40 ms, instead of synthesized again, 0.1-6 s). ``CHASSISKIT_DESIGN_CACHE`` names another
    folder, or ``off`` to synthesize every design in the command."""
    import functools

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from ..study.design_cache import DesignCache, installed

        where = os.environ.get("CHASSISKIT_DESIGN_CACHE", "")
        with installed(None if where == "off" else DesignCache(where or None)):
            return fn(*args, **kwargs)

    return wrapper
