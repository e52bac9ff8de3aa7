"""What every CLI command shares: error handling, atomic outputs, JSON printing."""

from __future__ import annotations

import contextlib
import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Iterator

import numpy as np


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it to ``path`` only on success.

    Nothing is left at ``path`` (nor the temporary) when the body raises, so a failed
    command never leaves a partial output that looks valid.
    """
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{final.name}.", suffix=final.suffix or ".tmp", dir=final.parent)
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
