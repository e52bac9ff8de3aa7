"""Figures: frequency responses, road PSD; time histories from :mod:`chassiskit.ride.plot` (re-exported here);
the report's PNG format (:func:`pyplot`, :func:`save`).

Matplotlib is imported inside each function.
"""

from __future__ import annotations

import numpy as np

from ..ride.plot import PAPER_A_CHANNELS, figure, finish, plot_time_histories

__all__ = ["PAPER_A_CHANNELS", "REPORT_DPI", "plot_frequency_response", "plot_road_psd", "plot_time_histories",
           "pyplot", "save"]

#: Resolution of the report's PNG figures [dots per inch].
REPORT_DPI = 100


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend (unless one is chosen already)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def save(fig, path) -> None:
    """Save ``fig`` as the report's PNG at ``path`` (folder made, :data:`REPORT_DPI`, tight box) and close it."""
    from pathlib import Path

    plt = pyplot()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=REPORT_DPI, bbox_inches="tight")
    plt.close(fig)


def plot_frequency_response(f_hz: np.ndarray, H: dict, path=None, ylabel="|H|"):
    """Magnitude of frequency responses on log axes; ``H`` maps label -> complex array."""
    fig, grid = figure(1, 1, figsize=(7, 4))
    a = grid[0, 0]
    for label, h in H.items():
        a.loglog(f_hz, np.abs(h), label=label, lw=1)
    a.set_xlabel("frequency [Hz]")
    a.set_ylabel(ylabel)
    a.grid(alpha=0.3, which="both")
    a.legend(fontsize=8)
    fig.tight_layout()
    return finish(fig, path)


def plot_road_psd(n: np.ndarray, G: np.ndarray, gd0_class: dict, path=None):
    """A profile's Welch PSD against ISO 8608 class lines ``gd0_class`` (label -> Gd(n0) [m^3])."""
    from ..ride.road import psd

    fig, grid = figure(1, 1, figsize=(7, 4))
    a = grid[0, 0]
    sel = n > 0
    a.loglog(n[sel], G[sel], lw=0.8, label="generated profile (Welch)")
    for label, gd0 in gd0_class.items():
        a.loglog(n[sel], psd(n[sel], gd0), "--", lw=1, label=label)
    a.set_xlabel("spatial frequency n [cycles/m]")
    a.set_ylabel("Gd(n) [m³]")
    a.grid(alpha=0.3, which="both")
    a.legend(fontsize=8)
    fig.tight_layout()
    return finish(fig, path)
