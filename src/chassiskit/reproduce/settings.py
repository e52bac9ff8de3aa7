"""What one reproduction run uses (:class:`Settings`) and the steps it goes through (:data:`STEPS`)."""

from __future__ import annotations

from dataclasses import dataclass

STEPS = ("centralized H-infinity design: reuse it, or start synthesizing it in the background",
         "paper B: Table 2, noisy sweeps, moving axis",
         "paper A: passive", "paper A: hierarchical (H-infinity in all 8 local controllers)",
         "paper A: centralized H-infinity", "paper A: hierarchical with lateral skyhook",
         "paper A: stability over yaw inertia, ablation against the paper-literal scheme, the car with stops and lift-off", "paper A: modes, frequency responses, road PSD",
         "paper A: the paper's experiment (periods 40 / 12 ms, road every 0.02 s, designs per period, seeds)",
         "paper A: period study (1-40 ms, latency 0 and = period) and Pareto fronts (comfort weight swept)",
         "figures", "report")


@dataclass(frozen=True)
class Settings:
    """What one reproduction run uses.

    Attributes
    ----------
    quick : bool
        The short run (``--quick``).
    duration_s : float
        Length of paper A's road [s].
    dt_s : float
        Simulation step [s].
    seed : int
        Road seed (the same road for every scheme).
    n_boot : int
        Bootstrap replicates of paper B's intervals.
    """

    quick: bool = False
    duration_s: float = 20.0
    dt_s: float = 0.001
    seed: int = 1
    n_boot: int = 400
    #: Seeds of paper A's experiment as the paper ran it (:mod:`.wu2014.experiment`).
    seeds: tuple = (1, 2, 3, 4, 5)

    @classmethod
    def for_mode(cls, quick: bool) -> "Settings":
        """The full run (20 s road, 400 bootstraps, 5 seeds) or the quick one (6 s, 100, 3 seeds:
        wide intervals)."""
        return cls(quick=True, duration_s=6.0, n_boot=100, seeds=(1, 2, 3)) if quick else cls()
