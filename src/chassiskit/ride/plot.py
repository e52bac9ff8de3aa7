"""Plots of simulation results (time histories); matplotlib is imported inside each function.

The result objects' ``.plot()`` (:meth:`chassiskit.ride.simulation.SimulationResult.plot`) draw
through here, so physics reaches plotting downward only; :mod:`chassiskit.report.figures` builds
the report's other figures on :func:`figure` and :func:`finish`.
"""

from __future__ import annotations

#: Channels of paper A's Figs. 6-11, in the paper's order.
PAPER_A_CHANNELS = ("seat_z_acc", "body_z_acc", "body_y_acc", "body_pitch_acc", "body_roll_acc", "body_yaw_acc")

#: Axis labels of those channels, with units.
CHANNEL_LABELS = {
    "seat_z_acc": "seat vertical acc. [m/s²]",
    "body_z_acc": "body vertical acc. [m/s²]",
    "body_y_acc": "body lateral acc. [m/s²]",
    "body_pitch_acc": "body pitch acc. [rad/s²]",
    "body_roll_acc": "body roll acc. [rad/s²]",
    "body_yaw_acc": "body yaw acc. [rad/s²]",
}


def figure(nrows: int, ncols: int = 1, **kw):
    """``(fig, axes)`` of a new figure, axes always 2-D; the non-interactive Agg backend unless one is chosen."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt.subplots(nrows, ncols, squeeze=False, **kw)


def finish(fig, path):
    """Save ``fig`` to ``path`` (its folder made; format from the extension) when given; return ``fig``."""
    if path is not None:
        from pathlib import Path

        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110, bbox_inches="tight")
    return fig


def _labelled(results) -> dict:
    """``results`` as label -> result: a dict as given; a result or a list labelled by controller."""
    from ..errors import InputError

    if isinstance(results, dict):
        return results
    runs = [results] if hasattr(results, "channel") else list(results)
    if not runs or not all(hasattr(r, "channel") for r in runs):
        raise InputError("give a simulation result, a list of them or a dict label -> result", where="results")
    names = [str(getattr(r, "controller", "run")) for r in runs]
    out = {}
    for k, (name, r) in enumerate(zip(names, runs)):
        out[name if names.count(name) == 1 else f"{name} ({k + 1})"] = r
    return out


def plot_time_histories(results, channels=None, ax=None, path=None, t_max: float | None = None):
    """Overlay time histories of several runs, one panel per channel.

    Parameters
    ----------
    results : SimulationResult, list of SimulationResult, or dict of str -> SimulationResult
        Runs to overlay: by label (a dict), or labelled by their controller (a list; repeated
        names are numbered).
    channels : sequence of str, optional
        Channels (default: paper A Figs. 6-11 channels).
    ax : matplotlib Axes, optional
        Draw the first channel only, on this axes.
    path : path-like, optional
        Save the figure there (PNG).
    t_max : float, optional
        Show only ``t <= t_max`` [s].

    Returns
    -------
    matplotlib.figure.Figure
    """
    results = _labelled(results)
    channels = list(channels or PAPER_A_CHANNELS)
    if ax is not None:
        axes = [ax]
        fig = ax.figure
        channels = channels[:1]
    else:
        fig, grid = figure(len(channels), 1, figsize=(8, 1.9 * len(channels)), sharex=True)
        axes = grid[:, 0]
    for a, ch in zip(axes, channels):
        for label, res in results.items():
            keep = slice(None) if t_max is None else res.t <= t_max
            a.plot(res.t[keep], res.channel(ch)[keep], lw=0.7, label=label)
        a.set_ylabel(CHANNEL_LABELS.get(ch, ch), fontsize=8)
        a.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    if len(results) > 1:
        axes[0].legend(fontsize=8, ncol=len(results))
    fig.tight_layout()
    return finish(fig, path)
