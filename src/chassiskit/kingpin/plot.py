"""Figures: the wheel's angles and displacements versus steer (paper B's Figs. 4-7) and the
fitted parameters versus steer. Each function takes a Figure, Axes or a path."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import InputError


def figure_axes(target, n_axes: int, figsize=(11.0, 7.5)):
    """(figure, axes list, path or None) for a target: None, Figure, Axes (list) or a path."""
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    path = None
    if target is None or isinstance(target, (str, os.PathLike)):
        path = None if target is None else Path(target)
        fig = Figure(figsize=figsize, layout="constrained")
        axes = _grid(fig, n_axes)
    elif isinstance(target, Figure):
        fig = target
        fig.clear()
        axes = _grid(fig, n_axes)
    elif isinstance(target, Axes):
        fig, axes = target.figure, [target]
    else:
        axes = list(np.ravel(target))
        if not axes or not all(isinstance(a, Axes) for a in axes):
            raise InputError("expected a Figure, an Axes, a list of Axes or a file path", where="target")
        fig = axes[0].figure
    if len(axes) < n_axes:
        raise InputError(f"needs {n_axes} axes, got {len(axes)}", where="target")
    return fig, axes[:n_axes], path


def _grid(fig, n):
    nr, nc = (1, n) if n <= 2 else (2, (n + 1) // 2)
    return list(np.atleast_1d(fig.subplots(nr, nc)).ravel())


def save_figure(fig, path):
    """Save ``fig`` as a PNG at ``path`` (the path :func:`figure_axes` returned) unless it is None;
    returns ``fig``."""
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def plot_sweep(test, target=None):
    """The steering test's angles and displacements versus steer (paper B Figs. 4-7).

    Parameters
    ----------
    test : SteerTest
        Data in the left-wheel frame.
    target : Figure, Axes pair, str or path, optional
        Where to draw (two axes); a path saves a PNG there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (a1, a2), path = figure_axes(target, 2, figsize=(11.0, 4.5))
    o = np.argsort(test.steer_deg, kind="stable")
    s = test.steer_deg[o]
    a1.plot(s, test.camber_deg[o], ".-", label="camber gamma")
    a1.plot(s, test.spin_deg[o], ".-", label="wheel rotation (spin) theta_c")
    a1.set(xlabel="steer delta [deg]", ylabel="angle [deg]", title="wheel angles (paper B Figs. 4, 6)")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    for c, lab in (("wc_x_mm", "W_x"), ("wc_y_mm", "W_y"), ("wc_z_mm", "W_z"), ("contact_x_mm", "C_x"),
                   ("contact_y_mm", "C_y")):
        a2.plot(s, getattr(test, c)[o], ".-", label=f"{lab} ({c})")
    a2.plot(s, test.loaded_radius_mm[o] - np.median(test.loaded_radius_mm), ".-", label="R - median(R)")
    a2.set(xlabel="steer delta [deg]", ylabel="displacement [mm]", title="wheel displacements (paper B Figs. 5, 7)")
    a2.legend(fontsize=8)
    a2.grid(alpha=0.3)
    return save_figure(fig, path)


_ANGLES = ("caster_deg", "kpi_deg")
_LENGTHS = ("scrub_radius_mm", "caster_trail_mm", "kingpin_offset_wc_mm", "caster_offset_wc_mm")


def plot_parameters_vs_steer(result, target=None, data=None):
    """The fitted parameters versus steer.

    ``virtual``: every window's parameters with their 95 % bands; ``symmetric_difference``: each pair's
    parameters at the pair's left steer; ``axis``: the fitted constants (dashed) over the
    sliding-window instantaneous axis of ``data`` when given (else over the rows'
    wheel-centre residuals).

    Parameters
    ----------
    result : KingpinResult
    target : Figure, Axes pair, str or path, optional
        Where to draw (two axes).
    data : SteerTest, optional
        The data (left-wheel frame), for the axis method's curves.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (a1, a2), path = figure_axes(target, 2, figsize=(11.0, 4.5))
    constants = False
    if result.vs_steer:
        rows = result.vs_steer
        x = np.array([r["steer_deg"] for r in rows])
        label = "window centre steer [deg]"
    elif result.per_pair:
        rows = result.per_pair
        x = np.array([r["steer_left_deg"] for r in rows])
        label = "pair steer delta_l [deg]"
    else:
        constants, rows, x, label = True, None, None, "steer [deg]"
        if data is not None:
            from .virtual import virtual_axis

            try:
                rows = virtual_axis(data).vs_steer
                x = np.array([r["steer_deg"] for r in rows])
                label = "steer [deg] (curves: sliding-window instantaneous axis)"
            except InputError:
                rows = None
    for ax, keys in ((a1, _ANGLES), (a2, _LENGTHS)):
        for i, k in enumerate(keys):
            color = f"C{i}"
            if rows is not None:
                y = np.array([r[k] for r in rows])
                ax.plot(x, y, ".-", color=color, label=k)
                if "ci95" in rows[0]:
                    lo = np.array([r["ci95"][k][0] for r in rows])
                    hi = np.array([r["ci95"][k][1] for r in rows])
                    ax.fill_between(x, lo, hi, color=color, alpha=0.2, linewidth=0)
            if constants:
                ax.axhline(result.parameters[k], color=color, ls="--", lw=1,
                           label=f"{k} = {result.parameters[k]:.3f} (fixed axis)")
        ax.set(xlabel=label, ylabel="[deg]" if keys is _ANGLES else "[mm]")
        ax.grid(alpha=0.3)
    if constants and rows is None and result.row_steer_deg is not None:
        a1.set_xlim(float(np.min(result.row_steer_deg)), float(np.max(result.row_steer_deg)))
        ax2 = a2.twinx()
        ax2.plot(result.row_steer_deg, result.row_residual_mm, "k.", ms=3, label="residual |dW| [mm]")
        ax2.set_ylabel("wheel-centre residual [mm]")
        ax2.legend(loc="lower right", fontsize=8)
    a1.set_title(f"steering-axis angles ({result.method})")
    a2.set_title(f"offsets ({result.method})")
    a1.legend(fontsize=8)
    a2.legend(fontsize=8, loc="best")
    return save_figure(fig, path)


def plot_result(result, data=None, target=None):
    """The sweep (top row, needs ``data``) and the fitted parameters versus steer.

    Parameters
    ----------
    result : KingpinResult
    data : SteerTest, optional
        The data in the left-wheel frame; without it only the parameter panels are drawn.
    target : Figure, four Axes, str or path, optional
        Where to draw.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if data is None:
        return plot_parameters_vs_steer(result, target)
    fig, axes, path = figure_axes(target, 4)
    plot_sweep(data, axes[:2])
    plot_parameters_vs_steer(result, axes[2:], data=data)
    fig.suptitle(f"{result.source}: steering axis, method {result.method}, {result.side} wheel")
    return save_figure(fig, path)
