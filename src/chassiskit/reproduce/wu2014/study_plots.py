"""Figures of paper A's period study and Pareto fronts (:mod:`chassiskit.reproduce.wu2014.periods`,
:mod:`chassiskit.reproduce.wu2014.pareto`)."""

from __future__ import annotations

import numpy as np

from ...report.figures import pyplot, save

_COLOURS = {"hinf": "C0", "hierarchical": "C1"}
_LABELS = {"hinf": "centralized", "hierarchical": "hierarchical"}


def period_study(rows: list, channels: list, metrics: dict, path, paper_periods_s: dict | None = None) -> None:
    """Each metric against the control period, both schemes, latency 0 (solid) and = period (dashed).

    Parameters
    ----------
    rows : list of dict
        :func:`chassiskit.reproduce.wu2014.periods.run` rows (a row without a design is a gap).
    channels : list of (str, str)
        ``(channel, label)`` of the std panels.
    metrics : dict of str -> str
        Further row fields and their axis labels.
    path : path-like
        PNG to write.
    paper_periods_s : dict, optional
        Scheme -> paper A's period [s], marked by a vertical line.
    """
    plt = pyplot()
    panels = [(ch, f"std {label}", lambda r, ch=ch: r["std"][ch]) for ch, label in channels]
    panels += [(k, label, lambda r, k=k: r[k]) for k, label in metrics.items()]
    ncol = 4
    nrow = int(np.ceil(len(panels) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(12.0, 2.6 * nrow), sharex=True)
    axes = np.atleast_1d(axes).ravel()
    for ax, (key, label, get) in zip(axes, panels):
        for scheme in _COLOURS:
            for zero, ls in ((True, "-"), (False, "--")):
                rs = sorted((r for r in rows if r["scheme"] == scheme and (r["latency_s"] == 0.0) == zero),
                            key=lambda r: r["control_period_s"])
                if not rs:
                    continue
                x = np.array([1e3 * r["control_period_s"] for r in rs])
                y = np.array([np.nan if r["std"] is None else get(r) for r in rs], dtype=float)
                ax.plot(x, y, ls, marker="o", ms=3, color=_COLOURS[scheme],
                        label=f"{_LABELS[scheme]}, latency {'0' if zero else '= period'}")
        if paper_periods_s:
            for scheme, P in paper_periods_s.items():
                ax.axvline(1e3 * P, color=_COLOURS[scheme], lw=0.6, alpha=0.5)
        if key == "closed_loop_spectral_radius":
            ax.axhline(1.0, color="k", lw=0.6)
        ax.set_xscale("log")
        ax.set_title(label, fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes[len(panels):]:
        ax.axis("off")
    for ax in axes[max(0, len(panels) - ncol):len(panels)]:
        ax.set_xlabel("control period [ms]", fontsize=8)
    axes[0].legend(fontsize=6)
    fig.tight_layout()
    save(fig, path)


def pareto(rows: list, path, saturation_max: float) -> None:
    """Seat a_w against suspension-travel rms (left) and tyre-deflection rms (right), one front per
    scheme, points labelled with their weight scale; open markers: saturation at or over ``saturation_max``."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.8), sharey=True)
    for ax, (x, xlabel) in zip(axes, (("susp_travel_rms_m", "suspension travel rms [mm]"),
                                      ("tire_defl_rms_m", "tyre deflection rms [mm]"))):
        for scheme, c in _COLOURS.items():
            rs = sorted((r for r in rows if r["scheme"] == scheme and r["seat_z_aw"] is not None),
                        key=lambda r: r["weight"])  # a weight without a verified design is a gap
            if not rs:
                continue
            xs = np.array([1e3 * r[x] for r in rs])
            ys = np.array([r["seat_z_aw"] for r in rs])
            ok = np.array([r["force_saturated_frac"] < saturation_max for r in rs])
            ax.plot(xs, ys, "-", color=c, lw=0.8, label=_LABELS[scheme])
            ax.scatter(xs[ok], ys[ok], color=c, s=18, zorder=3)
            ax.scatter(xs[~ok], ys[~ok], facecolors="none", edgecolors=c, s=18, zorder=3)
            for r, xi, yi in zip(rs, xs, ys):
                ax.annotate(f"{r['weight']:g}", (xi, yi), textcoords="offset points", xytext=(3, 3), fontsize=6, color=c)
        ax.set_xlabel(xlabel, fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].set_ylabel("seat a_w (ISO 2631-1 Wk) [m/s^2]", fontsize=8)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    save(fig, path)
