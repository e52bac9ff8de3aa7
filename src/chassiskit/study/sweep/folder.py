"""What a sweep may do in its results folder and how big it may be: the case limit, a foreign
spec on ``--resume``, symbolic links planted in the folder, one sweep at a time (the lock),
the temporaries of a killed sweep, and undoing a start that failed.

Every check raises :class:`~chassiskit.errors.InputError` before the folder is touched.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Any, Mapping

from ...errors import InputError
from ...files import atomic_path, loads_toml

#: Most cases one sweep spec may expand to; a larger grid is refused before it is expanded
#: (the product of the list lengths is checked, not built). Split a larger study in several specs.
MAX_CASES = 100_000

#: Entries of a results folder that a sweep writes: none may be a symbolic link.
FOLDER_ENTRIES = (".lock", "spec.toml", "parts", "results.parquet")


def check_case_count(n: int, where: str) -> None:
    """Refuse a sweep of more than :data:`MAX_CASES` cases."""
    if n > MAX_CASES:
        raise InputError(f"the grid has {n:.4g} combinations, more than the limit of {MAX_CASES}; "
                         "split the study into several specs", where=f"{where}: [grid]")


def seed_range(start: int, stop: int, step: int, where: str) -> range:
    """A Monte Carlo seed range, refused before it is listed when it is longer than the case limit."""
    r = range(start, stop, step)
    if len(r) > MAX_CASES:
        raise InputError(f"{len(r):.4g} seeds, more than the limit of {MAX_CASES} cases", where=where)
    if r and r[0] < 0:
        raise InputError(f"seeds must be >= 0, got start = {start}", where=where)
    return r


def check_no_links(out: Path) -> None:
    """Refuse a results folder in which an entry the sweep writes is a symbolic link."""
    for name in FOLDER_ENTRIES:
        if (out / name).is_symlink():
            raise InputError("is a symbolic link; a sweep does not write through links", where=f"--out {out / name}")
    parts = out / "parts"
    if parts.is_dir():
        for p in parts.iterdir():
            if p.is_symlink():
                raise InputError("is a symbolic link; a sweep does not write through links", where=f"--out {p}")


def open_lock(out: Path):
    """The folder's lock file, opened without following a link and without truncating anything."""
    flags = os.O_WRONLY | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(out / ".lock", flags, 0o644)
    except OSError as exc:
        raise InputError(f"cannot open the lock file: {exc.strerror}", where=f"--out {out / '.lock'}") from None
    return os.fdopen(fd, "w")


@contextlib.contextmanager
def folder_lock(out: Path):
    """One sweep at a time per folder (released by the OS if the process dies)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover (Windows: no lock)
        yield
        return
    fh = open_lock(out)
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise InputError("another sweep is writing to this folder", where=str(out)) from None
        yield
    finally:
        fh.close()


def stale_temporaries(out: Path) -> list[Path]:
    """Temporaries a killed sweep left (called under the folder's lock, so none is in use):
    half-written parts, results and spec copies, never renamed into place (named by
    :func:`chassiskit.files.atomic_path`, or ``.NAME.XXXXXXXX.tmp`` by older versions)."""
    found = [*(out / "parts").glob(".part-*"), *out.glob(".results.parquet.*"), *out.glob(".spec.toml.*")]
    return [p for p in found if p.is_file() and not p.is_symlink()]


def write_spec_copy(out: Path, text: str) -> None:
    """Write ``spec.toml`` whole, by rename: a link planted at its name is replaced, never followed."""
    with atomic_path(out / "spec.toml") as tmp:
        tmp.write_text(text, encoding="utf-8")


def _shape(doc: Mapping[str, Any]) -> tuple:
    """What makes two specs one study: the base case and the names of the swept parameters."""
    base = {k: v for k, v in doc.items() if k != "grid"}
    grid = dict(doc.get("grid") or {})
    if "mode" in grid:
        base["mode"] = grid.pop("mode")
    names = sorted(f"{k}.{n}" if isinstance(v, dict) and k in ("vehicle_overrides", "controller_options") else k
                   for k, v in grid.items() for n in (v if isinstance(v, dict) else [None]))
    return base, names


def check_same_study(out: Path, spec_text: str | None) -> None:
    """On ``--resume``: refuse a spec whose base case or swept parameters differ from the folder's
    ``spec.toml`` (its results would be merged with another study's). Grid values may change."""
    old = out / "spec.toml"
    if spec_text is None or not old.is_file():
        return
    try:
        before = loads_toml(old.read_text(encoding="utf-8"), str(old))
    except (OSError, ValueError):
        raise InputError("the folder's spec.toml is unreadable: not a sweep folder of this spec", where=f"--out {out}") from None
    (b_base, b_names), (n_base, n_names) = _shape(before), _shape(loads_toml(spec_text, "the spec"))
    if b_base != n_base or b_names != n_names:
        what = "swept parameters" if b_base == n_base else "base case"
        raise InputError(f"holds results of another spec (its {what} differ); --resume continues the same study, "
                         "choose another --out", where=f"--out {out}")


@contextlib.contextmanager
def undo_failed_start(out: Path):
    """Remove what a sweep that failed before writing any result created in ``out`` (the folder,
    ``parts/``, ``.lock``, ``spec.toml``; an earlier ``spec.toml`` is put back)."""
    out = Path(out)
    existed = {name: (out / name).exists() or (out / name).is_symlink() for name in (".", *FOLDER_ENTRIES)}
    spec = out / "spec.toml"
    old_spec = spec.read_bytes() if existed["spec.toml"] and spec.is_file() and not spec.is_symlink() else None
    try:
        yield
    except BaseException:
        parts = out / "parts"
        wrote = (out / "results.parquet").exists() != existed["results.parquet"] or (
            parts.is_dir() and not parts.is_symlink() and any(parts.glob("part-*.parquet")))
        if not wrote:
            with contextlib.suppress(OSError):
                if old_spec is not None:
                    spec.write_bytes(old_spec)
                elif not existed["spec.toml"]:
                    spec.unlink(missing_ok=True)
                if not existed[".lock"]:
                    (out / ".lock").unlink(missing_ok=True)
                if not existed["parts"]:
                    for tmp in parts.glob(".part-*"):
                        tmp.unlink()
                    parts.rmdir()
                if not existed["."]:
                    out.rmdir()
        raise
