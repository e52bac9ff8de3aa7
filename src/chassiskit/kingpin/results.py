"""The result of a steering-axis solve: the numbers and the ways to look at them."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .geometry import RESULT_KEYS, RESULT_LABELS, RESULT_UNITS


@dataclass
class KingpinResult:
    """Steering-axis parameters from one steering test.

    Attributes
    ----------
    method : str
        ``"axis"``, ``"symmetric_difference"`` (paper B's method) or ``"virtual"``.
    side : str
        The wheel (``"left"`` or ``"right"``); results have the same signs on both.
    parameters : dict of str to float
        The :data:`~chassiskit.kingpin.geometry.RESULT_KEYS` [deg, mm].
    ci95 : dict of str to (float, float)
        95 % intervals of the parameters (empty without a bootstrap).
    residual_rms_mm : float
        Fit residual RMS [mm] (axis, virtual: wheel-centre position; symmetric_difference: pair
        differences about the aggregate slope).
    n_rows : int
        Rows used.
    source : str
        Where the data came from.
    diagnostics : dict
        Method-specific numbers (rotation residual, pitch, contact consistency, ...).
    per_pair : list of dict, optional
        Paper method: every pair's parameters.
    vs_steer : list of dict, optional
        Virtual method: the parameters of each steer window.
    axis_motion : dict, optional
        Virtual method: how far the axis moves (see :func:`virtual.virtual_axis`).
    sweeps : dict, optional
        Up and down sweeps solved separately, when the file holds both.
    warnings : list of str
        Things the user should look at.
    row_steer_deg, row_residual_mm : ndarray, optional
        Per-row steer and residual distance, for plots.
    """

    method: str
    side: str
    parameters: dict
    ci95: dict
    residual_rms_mm: float
    n_rows: int
    source: str = "<data>"
    diagnostics: dict = field(default_factory=dict)
    per_pair: list | None = None
    vs_steer: list | None = None
    axis_motion: dict | None = None
    sweeps: dict | None = None
    warnings: list = field(default_factory=list)
    row_steer_deg: np.ndarray | None = field(default=None, repr=False)
    row_residual_mm: np.ndarray | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """The JSON form: ``method, side``, the parameters, ``residual_rms_mm``, ``ci95``
        and the extras (``n_rows, source, diagnostics, warnings`` and, where present,
        ``vs_steer, axis_motion, per_pair, sweeps``)."""
        d = {"method": self.method, "side": self.side}
        d.update({k: self.parameters[k] for k in RESULT_KEYS})
        d["residual_rms_mm"] = self.residual_rms_mm
        d["ci95"] = {k: list(self.ci95[k]) for k in RESULT_KEYS if k in self.ci95}
        if self.vs_steer is not None:
            d["vs_steer"] = self.vs_steer
        if self.axis_motion is not None:
            d["axis_motion"] = self.axis_motion
        if self.per_pair is not None:
            d["per_pair"] = self.per_pair
        if self.sweeps is not None:
            d["sweeps"] = self.sweeps
        d["n_rows"] = self.n_rows
        d["source"] = self.source
        d["diagnostics"] = self.diagnostics
        d["warnings"] = list(self.warnings)
        return d

    def to_pandas(self):
        """The parameters as a DataFrame: ``value, ci95_low, ci95_high, unit`` by key."""
        import pandas as pd

        rows = []
        for k in RESULT_KEYS:
            lo, hi = self.ci95.get(k, (np.nan, np.nan))
            rows.append({"parameter": k, "value": self.parameters[k], "ci95_low": lo, "ci95_high": hi,
                         "unit": RESULT_UNITS[k]})
        return pd.DataFrame(rows).set_index("parameter")

    def table(self) -> str:
        """A plain-text table of the results (what ``kingpin solve`` prints)."""
        lines = [f"steering axis, method {self.method}, {self.side} wheel, {self.n_rows} rows from {self.source}"]
        has_sweeps = bool(self.sweeps) and "up" in self.sweeps
        head = f"{'parameter':<44} {'value':>10} {'95% interval':>22}"
        if has_sweeps:
            head += f" {'up':>10} {'down':>10}"
        lines.append(head)
        lines.append("-" * len(head))
        for k in RESULT_KEYS:
            lo, hi = self.ci95.get(k, (np.nan, np.nan))
            ci = f"[{lo:9.3f}, {hi:9.3f}]" if np.isfinite(lo) else ""
            name = f"{k} ({RESULT_LABELS[k]})"
            line = f"{name:<44.44} {self.parameters[k]:10.3f} {ci:>22}"
            if has_sweeps:
                line += f" {self.sweeps['up'][k]:10.3f} {self.sweeps['down'][k]:10.3f}"
            lines.append(line)
        lines.append(f"{'residual_rms_mm':<44} {self.residual_rms_mm:10.4f}")
        for k in ("residual_rot_rms_deg", "pitch_mm_per_deg", "contact_consistency_rms_mm", "n_pairs"):
            if k in self.diagnostics:
                lines.append(f"{k:<44} {self.diagnostics[k]:10.4g}")
        g = self.diagnostics.get("straight_ahead_ground")
        if g:
            lines.append(f"straight-ahead ground: W0_z {g['w0_z_mm']:.3f} mm (sd {g['w0_z_sd_mm']:.3f}) from "
                         f"{g['rows']} rows; pad height {g['pad_height_min_mm']:.2f} to {g['pad_height_max_mm']:.2f} mm")
        if self.axis_motion:
            m = self.axis_motion
            lines.append(
                f"axis motion over the sweep: direction {m['max_direction_change_deg']:.3f} deg, ground point "
                f"{m['ground_point_travel_mm']:.2f} mm, one fixed axis leaves {m['fixed_axis_residual_rms_mm']:.3f} mm RMS"
            )
        if self.vs_steer:
            keys = ("caster_deg", "kpi_deg", "scrub_radius_mm", "caster_trail_mm", "kingpin_offset_wc_mm",
                    "caster_offset_wc_mm")
            lines.append("")
            lines.append(f"{'steer_deg':>9} " + " ".join(f"{k[:-3] if k.endswith('_mm') else k[:-4]:>14.14}" for k in keys))
            for r in self.vs_steer:
                lines.append(f"{r['steer_deg']:9.2f} " + " ".join(f"{r[k]:14.3f}" for k in keys))
        for w in self.warnings:
            lines.append(f"warning: {w}")
        return "\n".join(lines)

    def plot(self, target=None, data=None):
        """Figure of the sweep and the fitted parameters; see :func:`plot.plot_result`."""
        from .plot import plot_result

        return plot_result(self, data, target)
