"""What every CLI command shares: output checks, JSON printing, the design cache; the atomic
output helpers and JSON text live in :mod:`chassiskit.files` (re-exported here for the commands)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import InputError
from ..files import atomic_outputs, atomic_path, dumps, is_stream, remove_stale_temporaries, write_json

__all__ = ["FIELD_FLAGS", "PLOT_FORMATS", "atomic_outputs", "atomic_path", "check_outputs", "design_cache", "dumps",
           "field_flags", "flag_of", "print_json", "remove_stale_temporaries", "write_json"]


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
        if is_stream(p):  # /dev/stdout, a FIFO: written directly once the output is complete (files.atomic_path)
            if opt in plots:
                raise InputError("a plot goes to a file whose extension sets the format, not to a stream", where=where)
            key = os.path.realpath(p)
            if key in seen:
                raise InputError(f"the same stream as {seen[key]}", where=where)
            seen[key] = opt
            continue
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


def print_json(obj) -> None:
    sys.stdout.write(dumps(obj) + "\n")


def design_cache():
    """The design provider of a command: the on-disk cache of verified H-infinity designs
    (:class:`chassiskit.study.design_cache.DesignCache`: a design made once is loaded and
    re-verified, about 40 ms, instead of synthesized again, 0.1-6 s), or ``None`` (every design
    synthesized in the command) when ``CHASSISKIT_DESIGN_CACHE`` is ``off``; another value names
    the cache folder. Pass it on as ``designs=``."""
    from ..study.design_cache import DesignCache

    where = os.environ.get("CHASSISKIT_DESIGN_CACHE", "")
    return None if where == "off" else DesignCache(where or None)


#: The case model's fields (:class:`chassiskit.study.case.Case`, its road :class:`chassiskit.ride.road.RoadSpec`,
#: the law's options) and the flag that sets each: errors name the field, the CLI shows the flag.
FIELD_FLAGS = {
    "controller": "--controller", "force_limit": "--force-limit-n", "latency_s": "--latency-s",
    "control_period_s": "--control-period-s", "ecu_cycle_s": "--ecu-cycle-s", "actuators": "--actuators",
    "sensors": "--sensors", "sensor_noise": "--sensor-noise",
    "road_class": "--road-class", "lateral_class": "--lateral-class", "speed_kmh": "--speed-kmh",
    "duration_s": "--duration-s", "dt_s": "--dt-s", "seed": "--seed", "sample_s": "--road-sample-s",
    "gd0": "--gd0", "track_coherence": "--track-coherence",
    "controller_options.design": "--design", "controller_options.strategy": "--strategy",
    "controller_options.upper_level": "--upper-level", "controller_options.local_design": "--local-design",
    "controller_options.travel_guard": "--travel-guard", "controller_options.comfort_weight": "--comfort-weight",
    # the laws name their own options bare (ride.control.hierarchical: where="upper_level")
    "design": "--design", "strategy": "--strategy", "upper_level": "--upper-level", "local_design": "--local-design",
    "travel_guard": "--travel-guard",
}


def flag_of(where: str | None, flags: dict | None = None) -> str | None:
    """``where`` with field names as flags (:data:`FIELD_FLAGS`, ``flags`` overriding entries):
    a whole field name, or ``A with B``; anything else (a file, a row) unchanged."""
    if where is None:
        return None
    table = {**FIELD_FLAGS, **(flags or {})}
    parts = where.split(" with ")
    if all(p in table for p in parts):
        return " with ".join(table[p] for p in parts)
    return where


def field_flags(fn=None, *, flags: dict | None = None):
    """Decorate a command: an :class:`InputError` naming a field of the case model names its flag instead."""
    import functools

    def decorate(f):
        @functools.wraps(f)
        def wrapper(*args, **kwargs):
            try:
                return f(*args, **kwargs)
            except InputError as exc:
                where = flag_of(exc.where, flags)
                if where == exc.where:
                    raise
                raise InputError(exc.detail, where=where) from None

        return wrapper

    return decorate(fn) if fn is not None else decorate
