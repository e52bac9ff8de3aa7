"""How much more memory this process may take: the least of the machine's free memory, the control
group's limit and the process's address-space limit.

A run that will not fit is refused before any work (:func:`check_fits`), with the estimate and the
option that sets it, instead of a ``MemoryError`` after minutes or the machine swapping. The sources,
each read only where it exists (Linux):

* ``MemAvailable`` of ``/proc/meminfo``: what the kernel can give without swapping;
* the memory limit of the process's cgroup (v2 ``memory.max`` less ``memory.current``; v1
  ``memory.limit_in_bytes`` less ``memory.usage_in_bytes``): a container's or a job scheduler's cap;
* ``RLIMIT_AS`` less the process's virtual size, and ``RLIMIT_DATA`` less its data size
  (``ulimit -v`` / ``ulimit -d``).

Where none can be read (another system), nothing is refused.
"""

from __future__ import annotations

import math
from pathlib import Path

from .errors import InputError

_GIB = float(1 << 30)


def _read_int(path: Path) -> int | None:
    try:
        text = path.read_text().strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None  # "max" (no limit) and anything else: none


def _kib_field(path: str, field: str) -> int | None:
    """A ``Field:  N kB`` line of a /proc file as bytes (``/proc/meminfo``, ``/proc/self/status``), or None."""
    try:
        for line in Path(path).read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _meminfo_available() -> int | None:
    return _kib_field("/proc/meminfo", "MemAvailable")


def _cgroup_room() -> int | None:
    try:
        lines = Path("/proc/self/cgroup").read_text().splitlines()
    except OSError:
        return None
    rooms = []
    for line in lines:
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        _, controllers, rel = parts
        rel = rel.lstrip("/")
        if controllers == "":  # v2: one unified hierarchy
            base = Path("/sys/fs/cgroup") / rel
            limit, used = _read_int(base / "memory.max"), _read_int(base / "memory.current")
        elif "memory" in controllers.split(","):
            base = Path("/sys/fs/cgroup/memory") / rel
            limit, used = _read_int(base / "memory.limit_in_bytes"), _read_int(base / "memory.usage_in_bytes")
            if limit is not None and limit >= 1 << 60:  # v1 writes "no limit" as a huge number
                limit = None
        else:
            continue
        if limit is not None:
            rooms.append(max(limit - (used or 0), 0))
    return min(rooms) if rooms else None


def _status_kb(field: str) -> int | None:
    return _kib_field("/proc/self/status", field)


def _rlimit_room() -> int | None:
    try:
        import resource
    except ImportError:  # not a POSIX system
        return None
    rooms = []
    for which, field in ((resource.RLIMIT_AS, "VmSize"), (resource.RLIMIT_DATA, "VmData")):
        soft, _ = resource.getrlimit(which)
        if soft != resource.RLIM_INFINITY:
            rooms.append(max(soft - (_status_kb(field) or 0), 0))
    return min(rooms) if rooms else None


def available_bytes() -> int | None:
    """Bytes this process may still allocate: the least of the free memory, the cgroup's room and the
    address-space room (module docstring); ``None`` where none of them can be read."""
    rooms = [r for r in (_meminfo_available(), _cgroup_room(), _rlimit_room()) if r is not None]
    return min(rooms) if rooms else None


def gib(n_bytes: float) -> str:
    """``n_bytes`` as text in GiB (``"6.7 GiB"``), or MiB under one GiB."""
    return f"{n_bytes / _GIB:.1f} GiB" if n_bytes >= _GIB else f"{n_bytes / (1 << 20):.0f} MiB"


def check_fits(estimate_bytes: float, what: str, where: str, advice: str) -> None:
    """Refuse (:class:`~chassiskit.errors.InputError`) a job whose memory estimate exceeds what this process
    may still take (:func:`available_bytes`).

    Parameters
    ----------
    estimate_bytes : float
        The job's estimated peak memory beyond what the process holds now [bytes].
    what : str
        The job, for the message (``"a 36000 s run at 0.001 s steps"``).
    where : str
        The option that sets the size (the error's ``where``: ``"duration_s"``).
    advice : str
        What to change (``"shorten the run or lengthen the step"``).
    """
    room = available_bytes()
    if room is not None and math.isfinite(estimate_bytes) and estimate_bytes > room:
        raise InputError(f"{what} needs about {gib(estimate_bytes)} of memory, and {gib(room)} is available; "
                         f"{advice}", where=where)


__all__ = ["available_bytes", "check_fits", "gib"]
