"""The steering-test data set in canonical form, its checks and the right-wheel mirror."""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .geometry import pose_from_angles, wheel_centre_from_contact
from .ground import ground_rows, straight_ahead_centre, value_at_straight_ahead

#: Canonical CSV columns, in the order they are written [deg or mm].
CANONICAL_COLUMNS = (
    "steer_deg",
    "camber_deg",
    "spin_deg",
    "wc_x_mm",
    "wc_y_mm",
    "wc_z_mm",
    "contact_x_mm",
    "contact_y_mm",
    "loaded_radius_mm",
)

#: Columns whose sign flips when a right wheel's vehicle-frame data are mirrored.
MIRRORED_COLUMNS = ("steer_deg", "wc_y_mm", "contact_y_mm")

#: A sweep must span at least this much steer [deg] ...
MIN_SPAN_DEG = 1.0
#: ... and reach at least this far on each side of straight-ahead [deg].
MIN_SIDE_DEG = 0.5
#: Fewest rows a solve accepts.
MIN_ROWS = 3
#: Largest steer a steering test reaches [deg]: K&C rigs sweep +-20-40 deg (paper B: +-25); a wheel's
#: lock is under 50. Beyond it the column is in another unit or not steer.
MAX_STEER_DEG = 60.0
#: Smallest loaded radius of a road wheel [mm] (a 10-inch wheel's tyre is over 200 mm); below it the
#: column is in m or cm.
MIN_RADIUS_MM = 100.0
#: A steering test spanning less steer than this [deg] is warned about: rigs sweep +-20 deg or more, and a
#: +-45 deg sweep given in radians spans 1.6 "deg".
NARROW_SPAN_DEG = 5.0


def unit_warnings(test: "SteerTest") -> list[str]:
    """Doubts about the units of a valid test: a steer span narrower than :data:`NARROW_SPAN_DEG`."""
    span = float(np.max(test.steer_deg) - np.min(test.steer_deg))
    if span < NARROW_SPAN_DEG:
        return [f"the steer spans only {span:.3g} deg, where rigs sweep +-20 deg or more; if the angles are in "
                f"radians, declare the unit in the column map (see --columns)"]
    return []


@dataclass(frozen=True)
class SteerTest:
    """One wheel's steering test in the canonical form (one entry per steer step).

    Parameters
    ----------
    steer_deg : ndarray
        Wheel steer ``atan2(-m_x, m_y)``, positive turning left [deg].
    camber_deg : ndarray
        Camber ``asin(-m_z)``, positive top outboard [deg].
    spin_deg : ndarray
        Wheel rotation ``asin(n_z)``, positive when the forward line tilts up [deg].
    wc_x_mm, wc_y_mm, wc_z_mm : ndarray
        Wheel-centre displacement from its straight-ahead position [mm].
    contact_x_mm, contact_y_mm : ndarray
        Contact-patch-centre displacement from C0 [mm].
    loaded_radius_mm : ndarray
        Wheel centre to contact-patch centre [mm], positive.
    source : str
        Where the data came from (a file name), used in messages.
    rows : ndarray of int, optional
        The 1-based data-row number of each entry in ``source`` (for messages).
    lines : ndarray of int, optional
        The 1-based line number of each entry in ``source`` (for messages).

    A right wheel's data are stored as the rig reports them (vehicle frame, y left);
    the solvers mirror them with :meth:`mirrored` first.
    """

    steer_deg: np.ndarray
    camber_deg: np.ndarray
    spin_deg: np.ndarray
    wc_x_mm: np.ndarray
    wc_y_mm: np.ndarray
    wc_z_mm: np.ndarray
    contact_x_mm: np.ndarray
    contact_y_mm: np.ndarray
    loaded_radius_mm: np.ndarray
    source: str = "<data>"
    rows: np.ndarray | None = field(default=None, repr=False)
    lines: np.ndarray | None = field(default=None, repr=False)

    @classmethod
    def from_columns(cls, columns, source="<data>", rows=None, lines=None):
        """Build from a mapping (dict or DataFrame) holding the canonical columns.

        Parameters
        ----------
        columns : mapping of str to array_like
            Must hold every name in :data:`CANONICAL_COLUMNS`.
        source : str
            Name used in messages.
        rows, lines : array_like of int, optional
            Data-row and line numbers of the entries.

        Raises
        ------
        InputError
            A column is missing or the columns differ in length.
        """
        missing = [c for c in CANONICAL_COLUMNS if c not in columns]
        if missing:
            raise InputError(f"missing column(s) {', '.join(missing)}", where=source)
        arrays = {c: np.array(columns[c], dtype=float).reshape(-1) for c in CANONICAL_COLUMNS}
        lengths = {len(a) for a in arrays.values()}
        if len(lengths) != 1:
            raise InputError("columns differ in length", where=source)
        n = lengths.pop()
        rows = np.arange(1, n + 1) if rows is None else np.asarray(rows, dtype=int)
        lines = rows + 1 if lines is None else np.asarray(lines, dtype=int)
        return cls(**arrays, source=source, rows=rows, lines=lines)

    @property
    def n_rows(self) -> int:
        """Number of steer steps."""
        return int(self.steer_deg.shape[0])

    def columns(self) -> dict:
        """The canonical columns as a dict of arrays."""
        return {c: getattr(self, c) for c in CANONICAL_COLUMNS}

    def to_pandas(self):
        """The canonical columns as a :class:`pandas.DataFrame`."""
        import pandas as pd

        return pd.DataFrame(self.columns())

    def subset(self, index) -> "SteerTest":
        """The entries selected by ``index`` (boolean mask or integer indices)."""
        kw = {c: getattr(self, c)[index] for c in CANONICAL_COLUMNS}
        return dataclasses.replace(self, **kw, rows=self.rows[index], lines=self.lines[index])

    def mirrored(self) -> "SteerTest":
        """Mirror in the vehicle's x-z plane: negate steer, ``wc_y_mm`` and ``contact_y_mm``.

        Turns a right wheel's vehicle-frame data (y left) into the left-wheel frame, and
        back (the mirror is its own inverse). Camber (top outboard) and spin (forward line
        up) keep their signs on both sides.
        """
        kw = {c: -getattr(self, c) for c in MIRRORED_COLUMNS}
        return dataclasses.replace(self, **kw)

    def poses(self):
        """Wheel orientations, shape (n, 3, 3); see :func:`geometry.pose_from_angles`."""
        return self._poses

    @functools.cached_property
    def _poses(self):
        return pose_from_angles(self.steer_deg, self.camber_deg, self.spin_deg)

    def wheel_centre_displacement(self):
        """Wheel-centre displacements, shape (n, 3) [mm]."""
        return np.stack([self.wc_x_mm, self.wc_y_mm, self.wc_z_mm], -1)

    def straight_ahead_centre_per_row(self):
        """One estimate of the straight-ahead wheel centre W0 per row, shape (n, 3) [mm].

        Each row's absolute wheel centre (contact patch plus loaded radius along the
        wheel plane) minus that row's wheel-centre displacement. Horizontally exact on
        any rig; vertically ``W0_z`` minus the row's pad height above the straight-ahead
        ground, which is 0 only on a rig that keeps its pad fixed (see
        :mod:`chassiskit.kingpin.ground`).
        """
        return self._w0_rows

    def straight_ahead_centre(self):
        """The straight-ahead wheel centre W0 on the straight-ahead ground plane, shape (3,) [mm].

        See :func:`chassiskit.kingpin.ground.straight_ahead_centre`.
        """
        return self._w0.copy()

    @functools.cached_property
    def _w0(self):
        return straight_ahead_centre(self.steer_deg, self._w0_rows, self._ground)

    def straight_ahead_camber_deg(self) -> float:
        """Camber at steer 0 by the ground polynomial (:func:`ground.value_at_straight_ahead`) [deg]."""
        return self._camber0

    @functools.cached_property
    def _camber0(self):
        return value_at_straight_ahead(self.steer_deg, self.camber_deg, self._ground)

    def ground_rows(self):
        """The rows that set the straight-ahead ground height (:func:`ground.ground_rows`)."""
        return self._ground

    @functools.cached_property
    def _ground(self):
        return ground_rows(self.steer_deg)

    @functools.cached_property
    def _w0_rows(self):
        w = wheel_centre_from_contact(self.contact_x_mm, self.contact_y_mm, self.loaded_radius_mm, self.poses())
        return w - self.wheel_centre_displacement()

    def where(self, i: int | None = None, column: str | None = None) -> str:
        """A location string for messages: file, row (line), column."""
        parts = [self.source]
        if i is not None:
            parts.append(f"row {int(self.rows[i])} (line {int(self.lines[i])})")
        if column is not None:
            parts.append(f"column {column}")
        return ", ".join(parts)


def validate(test: SteerTest, *, two_sided: bool = True) -> SteerTest:
    """Check a steering test where it enters the solvers; return it unchanged.

    Parameters
    ----------
    test : SteerTest
        Data in the left-wheel frame.
    two_sided : bool
        Require steer on both sides of straight-ahead (every method here does).

    Raises
    ------
    InputError
        Too few rows, a non-finite value, a non-positive loaded radius, an angle out of
        range or an impossible pose, a sweep that does not move or is one-sided. The
        message names the file, the row and the column.
    """
    if test.n_rows < MIN_ROWS:
        raise InputError(f"{test.n_rows} data row(s); need at least {MIN_ROWS} steer steps", where=test.where())
    for c in CANONICAL_COLUMNS:
        a = getattr(test, c)
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise InputError(f"not a finite number: {a[bad[0]]!r}", where=test.where(bad[0], c))
    r = test.loaded_radius_mm
    bad = np.flatnonzero(r <= 0)
    if bad.size:
        raise InputError(f"loaded radius must be > 0 mm, got {r[bad[0]]:g}", where=test.where(bad[0], "loaded_radius_mm"))
    bad = np.flatnonzero(r < MIN_RADIUS_MM)
    if bad.size:
        raise InputError(f"a loaded radius of {r[bad[0]]:g} mm is below any road wheel's ({MIN_RADIUS_MM:g} mm); "
                         "is the column in m rather than mm (see --columns)?", where=test.where(bad[0], "loaded_radius_mm"))
    for c, lim in (("steer_deg", MAX_STEER_DEG), ("camber_deg", 45.0), ("spin_deg", 45.0)):
        a = getattr(test, c)
        bad = np.flatnonzero(np.abs(a) > lim if c == "steer_deg" else np.abs(a) >= lim)
        if bad.size:
            raise InputError(
                f"{a[bad[0]]:g} deg is outside [-{lim:g}, {lim:g}]" + (" (beyond any rig's steering test)" if c == "steer_deg" else "")
                + "; are the units deg (see --columns)?",
                where=test.where(bad[0], c),
            )
    s = test.steer_deg
    lo, hi = float(np.min(s)), float(np.max(s))
    if hi - lo < MIN_SPAN_DEG:
        raise InputError(
            f"the sweep does not move: steer spans {hi - lo:.3g} deg (need at least {MIN_SPAN_DEG:g} deg)",
            where=test.where(column="steer_deg"),
        )
    if two_sided and (lo > -MIN_SIDE_DEG or hi < MIN_SIDE_DEG):
        raise InputError(
            f"the sweep is one-sided: steer runs from {lo:g} to {hi:g} deg; a steering test needs steps "
            f"beyond {MIN_SIDE_DEG:g} deg on both sides of straight-ahead",
            where=test.where(column="steer_deg"),
        )
    return test
