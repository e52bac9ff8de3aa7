"""Paper B reproduced: Table 2 from its design geometry, a rig-like noisy sweep in place of
Table 3 (whose data are not public), and a moving axis the paper cannot handle.

Source: Guo Konghui, Li Ning, Jing Lixin, "Calculation of vehicle kingpin positional
parameters based on steering test", Trans. CSAM 42(10), 2011, Tables 2 and 3.

:func:`reproduce_paper_b` is the reproduction ``chassiskit kingpin reproduce`` prints;
:func:`run_paper_b` is what ``chassiskit reproduce`` runs (that, and the Table 2 sweep with rig
noise).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ...kingpin.geometry import RESULT_KEYS
from ...kingpin.pipeline import solve
from ...kingpin.plot import figure_axes, save_figure
from ...kingpin.rig import steer_sweep, synthesize
from ...kingpin.synth import AxisGeometry, MovingAxisGeometry

if TYPE_CHECKING:
    from ..settings import Settings

#: Paper B Table 2 (Adams model): key -> (symbol, design value, value the paper solved).
PAPER_B_TABLE2 = {
    "caster_deg": ("tau", 5.06, 5.01),
    "kpi_deg": ("sigma", 12.68, 12.71),
    "kingpin_offset_wc_mm": ("r_a", 81.46, 81.71),
    "caster_offset_wc_mm": ("n_tau", 13.22, 12.96),
    "scrub_radius_mm": ("r_sigma", 16.30, 16.17),
    "caster_trail_mm": ("r_tau", 13.26, 13.12),
}

#: Paper B Table 3 (ABD SPMM 4000 rig): key -> (symbol, rig report or None, paper's method).
PAPER_B_TABLE3 = {
    "caster_deg": ("tau", 2.40, 2.40),
    "kpi_deg": ("sigma", 8.65, 8.66),
    "kingpin_offset_wc_mm": ("r_a", None, 70.32),
    "caster_offset_wc_mm": ("n_tau", None, -2.35),
    "scrub_radius_mm": ("r_sigma", 24.44, 24.66),
    "caster_trail_mm": ("r_tau", 13.73, 14.14),
}

#: The Table 2 sweep: wheel steer from -20 to +20 deg in 1 deg steps (the paper does not
#: print its range; its Figs. 4-5 show a symmetric steering sweep).
TABLE2_STEER_MAX_DEG = 20.0
TABLE2_STEPS = 41

#: Noise of the rig-like sweep (1 sigma), of the order of a K&C rig's wheel-motion
#: measurement: 0.02 deg on angles, 0.2 mm on displacements and the loaded radius.
RIG_NOISE_DEG = 0.02
RIG_NOISE_MM = 0.2

#: The moving axis: rates per degree of rotation about the axis, of a multi-link's size.
MOVING_RATES = {"caster_deg": 0.03, "kpi_deg": -0.08, "scrub_radius_mm": 0.6, "caster_trail_mm": -0.25}

TABLE3_NOTE = (
    "Paper B's Table 3 comes from an ABD SPMM 4000 rig test whose data are not published, so it cannot be "
    "re-run; instead a rig-like up-and-down sweep is synthesised with the geometry the paper's method reported "
    "for that rig (loaded radius and static camber placed so that its r_a and n_tau hold) and realistic noise."
)


def paper_b_geometry() -> AxisGeometry:
    """The Adams design geometry of Table 2 (loaded radius and camber from its offsets).

    :meth:`AxisGeometry.from_offsets` places W0 so that all six design values hold
    exactly: loaded radius 299.06 mm, static camber -0.017 deg.
    """
    d = {k: v[1] for k, v in PAPER_B_TABLE2.items()}
    return AxisGeometry.from_offsets(d["caster_deg"], d["kpi_deg"], d["scrub_radius_mm"], d["caster_trail_mm"],
                                     d["kingpin_offset_wc_mm"], d["caster_offset_wc_mm"])


def table3_geometry() -> AxisGeometry:
    """A geometry with the parameters paper B's method reported for its rig (Table 3)."""
    d = {k: v[2] for k, v in PAPER_B_TABLE3.items()}
    return AxisGeometry.from_offsets(d["caster_deg"], d["kpi_deg"], d["scrub_radius_mm"], d["caster_trail_mm"],
                                     d["kingpin_offset_wc_mm"], d["caster_offset_wc_mm"])


@dataclass
class PaperBReproduction:
    """Everything :func:`reproduce_paper_b` computes.

    Attributes
    ----------
    table2 : list of dict
        Per parameter: ``parameter, symbol, design, paper, synth_truth, ours_axis,
        ours_paper_method`` [deg or mm].
    table2_setup : dict
        Sweep and geometry of the Table 2 case.
    rig_like : dict
        The noisy up-down sweep: ``truth``, ``axis`` and ``paper`` results (their
        :meth:`KingpinResult.to_dict`), ``covered`` (truth inside each ci95), setup.
    moving_axis : dict
        Truth and ``virtual`` results versus steer, and what ``axis`` and ``paper`` make
        of the same data.
    notes : list of str
    """

    table2: list
    table2_setup: dict
    rig_like: dict
    moving_axis: dict
    notes: list = field(default_factory=list)
    _data: dict = field(default_factory=dict, repr=False)

    @property
    def data(self) -> dict:
        """The synthesised steering tests behind the cases: ``table2``, ``rig_like``,
        ``moving_axis`` (:class:`SteerTest`, left-wheel frame)."""
        return self._data

    def to_dict(self) -> dict:
        """JSON form."""
        return {"table2": self.table2, "table2_setup": self.table2_setup, "rig_like": self.rig_like,
                "moving_axis": self.moving_axis, "notes": self.notes}

    def table(self) -> str:
        """Plain-text Table 2 and the summaries of the other two cases."""
        out = ["Paper B (Guo, Li & Jing 2011) Table 2: design vs paper-reported vs ours "
               f"(synthesised, steer +-{self.table2_setup['steer_max_deg']:g} deg, {self.table2_setup['steps']} steps)"]
        head = f"{'parameter':<28} {'symbol':>6} {'design':>9} {'paper':>9} {'ours axis':>10} {'ours paper':>11}"
        out += [head, "-" * len(head)]
        for r in self.table2:
            out.append(f"{r['parameter']:<28} {r['symbol']:>6} {r['design']:9.2f} {r['paper']:9.2f} "
                       f"{r['ours_axis']:10.3f} {r['ours_paper_method']:11.3f}")
        rl = self.rig_like
        out += ["", "Table 3: " + TABLE3_NOTE, f"rig-like sweep ({rl['setup']['rows']} rows, noise "
                f"{rl['setup']['noise_deg']} deg / {rl['setup']['noise_mm']} mm):"]
        head = f"{'parameter':<32} {'truth':>8} {'axis':>9} {'axis 95% interval':>22} {'paper method':>13}"
        out += [head, "-" * len(head)]
        for k in RESULT_KEYS:
            lo, hi = rl["axis"]["ci95"][k]
            out.append(f"{k:<32} {rl['truth'][k]:8.3f} {rl['axis'][k]:9.3f} [{lo:9.3f}, {hi:9.3f}] "
                       f"{rl['paper'][k]:13.3f}")
        mv = self.moving_axis
        out += ["", f"moving axis (rates {mv['rates']}), solved with virtual (window {mv['window_deg']:g} deg):",
                f"  largest error vs the instantaneous truth: " + ", ".join(
                    f"{k} {v:.3f}" for k, v in mv["virtual_max_abs_error"].items()),
                f"  one fixed axis leaves {mv['axis']['residual_rms_mm']:.3f} mm RMS; axis ground point travels "
                f"{mv['virtual']['axis_motion']['ground_point_travel_mm']:.2f} mm over the sweep"]
        out += [f"note: {n}" for n in self.notes if n != TABLE3_NOTE]
        return "\n".join(out)

    def plot(self, target=None):
        """The moving-axis case: virtual parameters vs steer against the truth."""
        fig, (a1, a2), path = figure_axes(target, 2, figsize=(11.0, 4.5))
        mv = self.moving_axis
        x = np.array([r["steer_deg"] for r in mv["virtual"]["vs_steer"]])
        for ax, keys in ((a1, ("caster_deg", "kpi_deg")), (a2, ("scrub_radius_mm", "caster_trail_mm",
                                                               "kingpin_offset_wc_mm", "caster_offset_wc_mm"))):
            for i, k in enumerate(keys):
                ax.plot(x, [r[k] for r in mv["virtual"]["vs_steer"]], ".", color=f"C{i}", label=f"{k} virtual")
                ax.plot(x, mv["truth_vs_steer"][k], "-", color=f"C{i}", lw=1, label=f"{k} truth")
                ax.axhline(mv["axis"][k], color=f"C{i}", ls=":", lw=1)
            ax.set(xlabel="steer [deg]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        a1.set(ylabel="[deg]", title="moving axis: instantaneous angles (dotted: one fixed axis)")
        a2.set(ylabel="[mm]", title="moving axis: instantaneous offsets")
        return save_figure(fig, path)


def reproduce_paper_b(noise_seed: int = 0, n_boot: int = 400) -> PaperBReproduction:
    """Reproduce paper B: Table 2, a rig-like sweep for Table 3, and a moving axis.

    Parameters
    ----------
    noise_seed : int
        Seed of the rig-like sweep's noise (and of the bootstraps).
    n_boot : int
        Bootstrap replicates for the intervals.

    Returns
    -------
    PaperBReproduction
    """

    notes = []
    # Table 2: noise-free sweep of the design geometry, both methods.
    g2 = paper_b_geometry()
    s2, _ = steer_sweep(TABLE2_STEER_MAX_DEG, TABLE2_STEPS)
    t2 = synthesize(g2, s2, source="paper B Table 2 geometry (synthesised)")
    ax2 = solve(t2, "axis", n_boot=0)
    pp2 = solve(t2, "symmetric_difference", n_boot=0)
    truth2 = g2.parameters()
    table2 = [
        {"parameter": k, "symbol": sym, "design": design, "paper": paper, "synth_truth": truth2[k],
         "ours_axis": ax2.parameters[k], "ours_paper_method": pp2.parameters[k]}
        for k, (sym, design, paper) in PAPER_B_TABLE2.items()
    ]
    setup2 = {"steer_max_deg": TABLE2_STEER_MAX_DEG, "steps": TABLE2_STEPS,
              "loaded_radius_mm": g2.loaded_radius_mm, "static_camber_deg": g2.static_camber_deg,
              "axis_residual_rms_mm": ax2.residual_rms_mm}

    # Table 3 stand-in: rig-like up-down sweep with noise, Table 3's reported geometry.
    g3 = table3_geometry()
    s3, d3 = steer_sweep(20.0, 41, "updown")
    t3 = synthesize(g3, s3, direction=d3, noise_deg=RIG_NOISE_DEG, noise_mm=RIG_NOISE_MM, seed=noise_seed,
                    source="rig-like sweep (synthesised)")
    ax3 = solve(t3, "axis", n_boot=n_boot, seed=noise_seed)
    pp3 = solve(t3, "symmetric_difference", n_boot=n_boot, seed=noise_seed)
    truth3 = g3.parameters()
    covered = {k: bool(ax3.ci95[k][0] <= truth3[k] <= ax3.ci95[k][1]) for k in RESULT_KEYS}
    rig = {"truth": {k: truth3[k] for k in RESULT_KEYS}, "axis": ax3.to_dict(), "paper": pp3.to_dict(),
           "covered": covered,
           "setup": {"rows": t3.n_rows, "steer_max_deg": 20.0, "sweep": "updown", "noise_deg": RIG_NOISE_DEG,
                     "noise_mm": RIG_NOISE_MM, "seed": noise_seed, "loaded_radius_mm": g3.loaded_radius_mm,
                     "static_camber_deg": g3.static_camber_deg,
                     "table3": {k: {"symbol": v[0], "rig_report": v[1], "paper_method": v[2]}
                                for k, v in PAPER_B_TABLE3.items()}}}
    notes.append(TABLE3_NOTE)

    # Moving axis (multi-link): virtual against the instantaneous truth.
    mg = MovingAxisGeometry(g2, MOVING_RATES)
    sm = np.linspace(-25.0, 25.0, 51)
    tm = synthesize(mg, sm, source="moving axis (synthesised)")
    vm = solve(tm, "virtual", n_boot=0)
    axm = solve(tm, "axis", n_boot=0)
    ppm = solve(tm, "symmetric_difference", n_boot=0)
    centres = np.array([r["steer_deg"] for r in vm.vs_steer])
    truth_v = mg.parameters_at(mg.theta_for_steer(centres))
    err = {k: float(np.max(np.abs(np.array([r[k] for r in vm.vs_steer]) - truth_v[k]))) for k in RESULT_KEYS}
    moving = {"rates": dict(MOVING_RATES), "window_deg": vm.diagnostics["window_deg"],
              "truth_vs_steer": {k: truth_v[k].tolist() for k in RESULT_KEYS},
              "virtual": vm.to_dict(), "virtual_max_abs_error": err,
              "axis": axm.to_dict(), "paper": ppm.to_dict(), "truth_straight_ahead": mg.parameters()}
    notes.append(
        "Design r_a and n_tau are reproduced by construction (the loaded radius is not printed; it is placed "
        "so the design offsets hold); ours_axis recovers the design to rounding; the paper method's residual "
        "bias is its small-angle approximation."
    )
    return PaperBReproduction(table2, setup2, rig, moving, notes,
                              _data={"table2": t2, "rig_like": t3, "moving_axis": tm})


#: Seed of the synthesized rig noise and of the bootstraps (paper B's runs).
NOISE_SEED = 0


def run_paper_b(s: Settings) -> dict:
    """Paper B's reproduction (:func:`reproduce_paper_b`: Table 2,
    the Table 3 stand-in, the moving axis) and, in addition, the Table 2 sweep itself with
    realistic rig noise, solved by the axis and paper methods with 95 % intervals.

    Returns
    -------
    dict
        ``repro`` (the :class:`PaperBReproduction`), ``dict`` (its JSON form), ``noisy_table2``
        (truth, both methods' results as dicts, coverage), ``noisy_table2_test`` (the data).
    """

    r = reproduce_paper_b(noise_seed=NOISE_SEED, n_boot=s.n_boot)
    g = paper_b_geometry()
    steer, _ = steer_sweep(TABLE2_STEER_MAX_DEG, TABLE2_STEPS)
    test = synthesize(g, steer, noise_deg=RIG_NOISE_DEG, noise_mm=RIG_NOISE_MM, seed=NOISE_SEED,
                      source="paper B Table 2 geometry with rig noise (synthesised)")
    ax = solve(test, "axis", n_boot=s.n_boot, seed=NOISE_SEED).to_dict()
    pp = solve(test, "symmetric_difference", n_boot=s.n_boot, seed=NOISE_SEED).to_dict()
    truth = {k: float(v) for k, v in g.parameters().items() if k in RESULT_KEYS}
    cover = {m: {k: bool(res["ci95"][k][0] <= truth[k] <= res["ci95"][k][1]) for k in RESULT_KEYS if k in (res.get("ci95") or {})}
             for m, res in (("axis", ax), ("paper", pp))}
    noisy = {"truth": truth, "axis": ax, "paper": pp, "covered": cover, "rows": test.n_rows,
             "noise_deg": RIG_NOISE_DEG, "noise_mm": RIG_NOISE_MM, "steer_max_deg": TABLE2_STEER_MAX_DEG,
             "steps": TABLE2_STEPS, "seed": NOISE_SEED}
    return {"repro": r, "dict": r.to_dict(), "noisy_table2": noisy, "noisy_table2_test": test}
