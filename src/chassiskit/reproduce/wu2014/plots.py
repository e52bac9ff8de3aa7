"""Paper A's figures redrawn from our runs: the time histories of Figs. 6-11, Fig. 5's cycle times,
Table 2's reductions, the road PSD and the road-to-seat responses. Matplotlib is imported inside
each function; every function saves a PNG to ``path`` and closes its figure."""

from __future__ import annotations

import numpy as np

from ...report.figures import plot_time_histories, pyplot, save

#: Paper A's figure number and title per channel (Figs. 6-11).
PAPER_A_FIGURES = {
    "seat_z_acc": (6, "driver + seat vertical acceleration"),
    "body_z_acc": (7, "body vertical acceleration at the CG"),
    "body_y_acc": (8, "body lateral acceleration at the CG"),
    "body_pitch_acc": (9, "body pitch angular acceleration"),
    "body_roll_acc": (10, "body roll angular acceleration"),
    "body_yaw_acc": (11, "body yaw angular acceleration"),
}


def paper_a_time_history(results: dict, channel: str, path, t_max: float | None = None, ylim=None) -> None:
    """One of paper A's Figs. 6-11: ``channel`` of every run in ``results`` overlaid.

    Parameters
    ----------
    results : dict of str -> SimulationResult
        Runs by label, drawn in this order.
    channel : str
        A key of :data:`PAPER_A_FIGURES`.
    path : path-like
        PNG to write.
    t_max : float, optional
        Show only ``t <= t_max`` [s].
    ylim : (float, float), optional
        Vertical axis limits [channel unit]; a run that leaves them is marked in the legend.
    """
    fig = plot_time_histories(results, channels=[channel], t_max=t_max)
    fig.set_size_inches(8.0, 3.0)
    ax = fig.axes[0]
    num, title = PAPER_A_FIGURES[channel]
    ax.set_title(f"Fig. {num} redrawn: {title}", fontsize=9)
    if ylim is not None:
        ax.set_ylim(*ylim)
        for line in ax.get_lines():
            y = np.asarray(line.get_ydata(), dtype=float)
            if y.size and (np.nanmax(y) > ylim[1] or np.nanmin(y) < ylim[0]):
                # drawn faint and underneath, so the runs within the axis stay visible
                line.set(alpha=0.35, zorder=1,
                         label=f"{line.get_label()} (leaves the axis: max |a| = {np.nanmax(np.abs(y)):.3g})")
        ax.legend(fontsize=7, ncol=2, loc="upper right")
    fig.tight_layout()
    save(fig, path)


def control_cycle_times(ours_ns: dict, paper_ms: dict, path, c_ns: dict | None = None) -> None:
    """Paper A Fig. 5 beside ours: time of one control cycle per scheme, and the ratio
    hierarchical / centralized that the two can be compared by.

    Parameters
    ----------
    ours_ns : dict of str -> float
        Our compiled-kernel cycle time per scheme label [ns]; must hold ``"hinf"`` and
        ``"hierarchical"`` (other labels are drawn too).
    paper_ms : dict of str -> float
        The paper's per-cycle time [ms] (Matlab 6.5, 1 GHz), keys ``"hinf"``, ``"hierarchical"``.
    path : path-like
        PNG to write.
    c_ns : dict of str -> float, optional
        The same laws exported to C99 and compiled (``ride export-c``) [ns], keys ``"hinf"`` and
        ``"hierarchical"``: drawn beside ours, with their ratio.
    """
    plt = pyplot()
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(11.0, 3.4))
    names = list(ours_ns)
    a1.bar(names, [ours_ns[n] / 1e3 for n in names], color=[f"C{i + 1}" for i in range(len(names))],
           label="numba (generated code)")
    if c_ns:
        a1.bar([f"{n}\n(C99)" for n in c_ns], [c_ns[n] / 1e3 for n in c_ns], color="C9", label="C99, cc -O2")
        a1.legend(fontsize=7)
    a1.set_ylabel("ours: one cycle [µs]\n(host that ran the report)")
    a1.set_title("ours", fontsize=9)
    a2.bar(list(paper_ms), list(paper_ms.values()), color=["C1", "C2"])
    a2.set_ylabel("paper: one cycle [ms]\n(Matlab 6.5, 1 GHz CPU)")
    a2.set_title("paper A Fig. 5 (100 cycles / 100)", fontsize=9)
    ratios = {"paper": paper_ms["hierarchical"] / paper_ms["hinf"]}
    for n in names:
        if n != "hinf":
            ratios[f"ours {n}"] = ours_ns[n] / ours_ns["hinf"]
    if c_ns:
        ratios["ours hierarchical, C99"] = c_ns["hierarchical"] / c_ns["hinf"]
    a3.bar(list(ratios), list(ratios.values()), color=["C7"] + [f"C{i + 2}" for i in range(len(ratios) - 1)])
    a3.axhline(1.0, color="k", lw=0.8, ls=":")
    a3.set_yscale("log")
    a3.set_ylabel("cycle time hierarchical / centralized [-]")
    a3.set_title("the comparable quantity", fontsize=9)
    for a in (a1, a2, a3):
        a.grid(alpha=0.3, axis="y", which="both")
        a.tick_params(axis="x", labelsize=7, rotation=15)
    for i, v in enumerate(ratios.values()):
        a3.annotate(f"{v:.3g}", (i, v), ha="center", va="bottom", fontsize=8)
    fig.tight_layout()
    save(fig, path)


def reductions(rows: list, series: dict, path, clip_pct: float = 100.0) -> None:
    """Std reduction of a hierarchical scheme against the centralized one per channel [%], each
    series with its 95 % interval where it has one (error bars).

    Parameters
    ----------
    rows : list of dict
        Paper A Table 2 rows (``label`` per channel).
    series : dict of str -> (sequence of float, sequence of (low, high) or None)
        Reduction [%] per channel by label (positive: the hierarchical scheme is better) and its
        95 % interval per channel [%] (None: no interval).
    path : path-like
        PNG to write.
    clip_pct : float
        Bars are drawn clipped to ``+-clip_pct`` [%]; clipped bars are labelled with their value.
    """
    plt = pyplot()
    fig, a = plt.subplots(figsize=(10.0, 3.3))
    labels = [r["label"] for r in rows]
    x = np.arange(len(labels))
    w = 0.8 / max(1, len(series))
    reach = [abs(float(v)) for vals, ci in series.values() for v in vals]
    reach += [abs(float(b)) for vals, ci in series.values() for c in (ci or ()) for b in c if np.isfinite(b)]
    span = min(clip_pct, max(10.0, 1.15 * max(reach, default=clip_pct)))  # the axis the values need, at most the clip
    for k, (name, (vals, ci)) in enumerate(series.items()):
        v = np.asarray(vals, dtype=float)
        shown = np.clip(v, -clip_pct, clip_pct)
        pos = x - 0.4 + w * (k + 0.5)
        a.bar(pos, shown, w, label=name, color=f"C{k}")
        if ci is not None:
            lo, hi = (np.clip(np.asarray([c[i] for c in ci], dtype=float), -clip_pct, clip_pct) for i in (0, 1))
            a.errorbar(pos, shown, yerr=[np.maximum(shown - lo, 0.0), np.maximum(hi - shown, 0.0)], fmt="none",
                       ecolor="k", elinewidth=1, capsize=3)
        for xi, vi, si in zip(pos, v, shown):
            if vi != si:
                a.annotate(f"{vi:.0f} %", (xi, si * 0.97), ha="center", va="top" if si > 0 else "bottom", fontsize=7,
                           rotation=90, color="white")
    a.axhline(0.0, color="k", lw=0.8)
    a.set_xticks(x, labels, fontsize=8)
    a.set_ylabel("std reduction vs centralized [%]")
    a.set_ylim(-span * 1.1, span * 1.6)  # room above for the legend
    a.grid(alpha=0.3, axis="y")
    a.legend(fontsize=8, ncol=2)
    a.set_title("paper A Table 2, 'reduction' column: hierarchical against full-car control (bars: 95 % intervals "
                "over the seeds)", fontsize=9)
    fig.tight_layout()
    save(fig, path)


def road_psd_classes(profiles: dict, classes: dict, path, band=None) -> None:
    """The road's tracks' Welch PSD against their ISO 8608 class (with the class band).

    Parameters
    ----------
    profiles : dict of str -> (n [cycles/m], G [m^3], fitted Gd(n0) [m^3], fitted waviness [-])
        Per panel title.
    classes : dict of str -> (class letter, Gd(n0) [m^3])
        The nominal class per panel title (same keys).
    path : path-like
        PNG to write.
    band : (float, float), optional
        Spatial band the profiles were generated in [cycles/m]; only it is drawn.
    """
    from ...ride.road import N0, psd

    plt = pyplot()
    fig, axes = plt.subplots(1, len(profiles), figsize=(5.2 * len(profiles), 3.8), squeeze=False)
    for a, (title, (n, G, gd0_fit, w_fit)) in zip(axes[0], profiles.items()):
        letter, gd0 = classes[title]
        sel = (n > 0) if band is None else (n >= band[0]) & (n <= band[1])
        a.loglog(n[sel], G[sel], lw=0.7, color="C0", label="generated track (Welch)")
        nn = n[sel]
        a.loglog(nn, psd(nn, gd0), "k--", lw=1, label=f"ISO 8608 class {letter} mean")
        a.fill_between(nn, psd(nn, gd0 / 2), psd(nn, gd0 * 2), color="k", alpha=0.08,
                       label=f"class {letter} band (x0.5..x2)")
        a.loglog(nn, gd0_fit * (nn / N0) ** (-w_fit), color="C3", lw=1,
                 label=f"fit: Gd(n0) = {gd0_fit:.3g} m³, w = {w_fit:.2f}")
        a.set_xlabel("spatial frequency n [cycles/m]")
        a.set_ylabel("Gd(n) [m³]")
        a.set_title(title, fontsize=9)
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=7)
    fig.tight_layout()
    save(fig, path)


def road_to_seat(f_hz: np.ndarray, analytic: dict, estimated: tuple, path) -> None:
    """Road-to-seat frequency responses: the passive car's analytic ones, and each run's
    response estimated from its time histories.

    Parameters
    ----------
    f_hz : ndarray
        Frequencies of ``analytic`` [Hz].
    analytic : dict of str -> ndarray
        Magnitudes [m/s² per m] by label (left panel).
    estimated : (ndarray, dict of str -> ndarray, dict of str -> ndarray)
        Frequencies [Hz], estimated magnitudes by run [m/s² per m], and analytic curves to
        overlay on them (same frequencies as ``f_hz``) by label (right panel).
    path : path-like
        PNG to write.
    """
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11.0, 3.9))
    for i, (label, h) in enumerate(analytic.items()):
        a1.loglog(f_hz, h, lw=1, color=f"C{i}", label=label)
    a1.set_title("passive car, one wheel input at a time (analytic)", fontsize=9)
    fe, est, overlay = estimated
    for i, (label, h) in enumerate(est.items()):
        a2.loglog(fe, h, lw=0.9, color=f"C{i}", label=label)
    for label, h in overlay.items():
        a2.loglog(f_hz, h, "k--", lw=1, label=label)
    ref = np.concatenate([np.asarray(h, float) for h in analytic.values()])
    a1.set_ylim(ref.min() / 3.0, ref.max() * 3.0)
    a2.set_ylim(ref.min() / 10.0, ref.max() * 30.0)  # a run far outside (unstable) is cut, not rescaled to
    a2.set_title("from the runs: sqrt(PSD seat acc. / mean PSD of the two tracks)", fontsize=9)
    for a in (a1, a2):
        a.set_xlabel("frequency [Hz]")
        a.set_ylabel("seat vertical acc. per road height [m/s² / m]")
        a.set_xlim(0.3, 30.0)
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=7)
    fig.tight_layout()
    save(fig, path)


__all__ = ["PAPER_A_FIGURES", "control_cycle_times", "paper_a_time_history", "reductions", "road_psd_classes",
           "road_to_seat"]
