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
    """The folder's lock file, opened without following a link and without truncating anything;
    returns the file and whether this call created it."""
    flags = os.O_WRONLY | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        try:
            return os.fdopen(os.open(out / ".lock", flags | os.O_EXCL, 0o644), "w"), True
        except FileExistsError:
            return os.fdopen(os.open(out / ".lock", flags, 0o644), "w"), False
    except OSError as exc:
        raise InputError(f"cannot open the lock file: {exc.strerror}", where=f"--out {out / '.lock'}") from None


@contextlib.contextmanager
def folder_lock(out: Path):
    """One sweep at a time per folder (released by the OS if the process dies). Yields whether this
    process created the lock file. A sweep that does not get the lock changes nothing in the folder."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover (Windows: no lock)
        yield False
        return
    fh, created = open_lock(out)
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise InputError("another sweep is writing to this folder", where=str(out)) from None
        yield created
    finally:
        fh.close()


def make_folder(out: Path) -> set[str]:
    """Create the results folder and its ``parts/`` where missing; returns what this call created
    (``"."``, ``"parts"``), so that a start that fails removes that and nothing else."""
    created = set()
    try:
        out.mkdir(parents=True)
        created.add(".")
    except FileExistsError:
        pass
    try:
        (out / "parts").mkdir()
        created.add("parts")
    except FileExistsError:
        pass
    return created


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
def undo_failed_start(out: Path, created: set[str]):
    """Under the folder's lock: when what follows fails before this sweep wrote any result, remove
    what it created (``created``: of ``"."``, ``"parts"``, ``".lock"``, ``"spec.toml"``) and put back
    the ``spec.toml`` the folder had. Nothing another process made is touched: a sweep that did not
    get the lock never comes here."""
    out = Path(out)
    spec = out / "spec.toml"
    old_spec = spec.read_bytes() if spec.is_file() and not spec.is_symlink() else None
    had_results = (out / "results.parquet").exists()
    try:
        yield
    except BaseException:
        parts = out / "parts"
        wrote = (out / "results.parquet").exists() != had_results or (
            parts.is_dir() and not parts.is_symlink() and any(parts.glob("part-*.parquet")))
        if not wrote:
            with contextlib.suppress(OSError):
                if old_spec is not None:
                    if spec.read_bytes() != old_spec:
                        write_spec_copy(out, old_spec.decode("utf-8"))
                else:  # no spec before this start: the one there now is this run's
                    spec.unlink(missing_ok=True)
                if "parts" in created:
                    for tmp in parts.glob(".part-*"):
                        tmp.unlink()
                    parts.rmdir()
                if ".lock" in created:
                    (out / ".lock").unlink(missing_ok=True)
                if "." in created:
                    out.rmdir()
        raise
