"""Paper B's figures redrawn from our runs: Table 2's errors, the bootstrap intervals, and any
drawing of :mod:`chassiskit.kingpin.plot` saved as the report's PNG. Matplotlib is imported inside
each function; every function saves a PNG to ``path``."""

from __future__ import annotations

import numpy as np

from ...report.figures import REPORT_DPI, pyplot, save


def kingpin_table2_errors(rows: list, path) -> None:
    """Paper B Table 2 as errors against the design: the paper's, our axis method's and our
    implementation of the paper's method, per parameter [deg or mm].

    Parameters
    ----------
    rows : list of dict
        ``parameter, design, paper, ours_axis, ours_paper_method`` per parameter.
    path : path-like
        PNG to write.
    """
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 3.6), gridspec_kw={"width_ratios": [2, 4]})
    groups = ([r for r in rows if r["parameter"].endswith("_deg")], [r for r in rows if r["parameter"].endswith("_mm")])
    for a, grp, unit in zip(axes, groups, ("deg", "mm")):
        x = np.arange(len(grp))
        for k, (key, label) in enumerate((("paper", "paper (Adams)"), ("ours_paper_method", "ours, paper's method"),
                                          ("ours_axis", "ours, axis method"))):
            a.bar(x - 0.3 + 0.2 * (k + 0.5), [r[key] - r["design"] for r in grp], 0.2, label=label, color=f"C{k}")
        a.axhline(0.0, color="k", lw=0.8)
        a.set_xticks(x, [r["parameter"] for r in grp], fontsize=7, rotation=10)
        a.set_ylabel(f"solved - design [{unit}]")
        a.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=7)
    fig.suptitle("paper B Table 2: error of each solution against the Adams design values", fontsize=9)
    fig.tight_layout()
    save(fig, path)


def kingpin_intervals(truth: dict, estimates: dict, keys, path) -> None:
    """Estimates minus truth with their 95 % intervals, per parameter and method.

    Parameters
    ----------
    truth : dict of str -> float
        True parameters [deg or mm].
    estimates : dict of str -> dict
        Per method label, a result dict with a value per key and ``ci95`` (key -> [lo, hi]).
    keys : sequence of str
        Parameters to draw.
    path : path-like
        PNG to write.
    """
    plt = pyplot()
    keys = list(keys)
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 3.6), gridspec_kw={"width_ratios": [2, 4]})
    groups = ([k for k in keys if k.endswith("_deg")], [k for k in keys if k.endswith("_mm")])
    for a, grp, unit in zip(axes, groups, ("deg", "mm")):
        x = np.arange(len(grp))
        for m, (label, res) in enumerate(estimates.items()):
            y = np.array([res[k] - truth[k] for k in grp])
            ci = res.get("ci95") or {}
            lo = np.array([res[k] - ci[k][0] if k in ci else 0.0 for k in grp])
            hi = np.array([ci[k][1] - res[k] if k in ci else 0.0 for k in grp])
            a.errorbar(x + 0.15 * (m - 0.5 * (len(estimates) - 1)), y, yerr=[lo, hi], fmt="o", capsize=3,
                       color=f"C{m}", label=label)
        a.axhline(0.0, color="k", lw=0.8)
        a.set_xticks(x, grp, fontsize=7, rotation=10)
        a.set_ylabel(f"estimate - truth [{unit}]")
        a.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=7)
    fig.suptitle("rig-like sweep with noise: estimates and their 95 % intervals against the truth", fontsize=9)
    fig.tight_layout()
    save(fig, path)


def kingpin_figure(draw, path, *args) -> None:
    """Save a kingpin figure: ``draw(*args, target)`` from :mod:`chassiskit.kingpin.plot` (or a
    result's ``plot``) draws on a new Figure, saved to ``path``."""
    from pathlib import Path

    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.0, 4.5), layout="constrained")
    draw(*args, fig)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=REPORT_DPI)


__all__ = ["kingpin_figure", "kingpin_intervals", "kingpin_table2_errors"]
