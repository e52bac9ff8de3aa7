"""End-stop guard: a local, nonlinear travel protection added to a vertical corner's command.

The linear local designs of the hierarchical scheme (:mod:`.quarter_car_designs`) keep the
suspension travel within its +-0.1 m limit on every road of the study but the roughest: at
100 km/h on class D, front travel went beyond it 0.017-0.043 % of the time on two seeds out of
five (centralized design: never). Every linear change of the local weights that removed those
excursions raised the body vertical acceleration at 40 km/h beyond 1.05 x passive or the tyre
deflection beyond the centralized design's (travel weight's corner 0.7 -> 0.85, 1.0, 1.3 Hz,
its gain 200 -> 300, the comfort band 2-12 -> 1-12 or 2-20 Hz, per-axle travel weights; measured
on wu2014, class D/A, seeds 2 and 4 at 40 and 100 km/h): the excursions are rare, single
events, and a linear law pays for them on every road.

What production active suspensions do instead is an end-stop (bump-stop) controller that acts
only near the limit. Here, for corner ``i`` with measured travel ``x`` [m] (extension positive,
:mod:`chassiskit.conventions`) and extension velocity ``v`` [m/s]:

``p = x + lead_s v``,  ``e = |p| - threshold_m``,  ``u_i -= sign(p) stiffness_n_per_m e`` if ``e > 0``

so the command is the linear law's, unchanged to the bit, while the projected travel stays
inside ``threshold_m`` (the law's spectral radius, its verified designs and every small-signal
figure are untouched), and beyond it a stiff spring with damping ``stiffness * lead``
pushes the corner back (a positive force extends the suspension, so an extended corner gets a
negative one). It is evaluated before the carried error and the force limit, like the rest of
the command. Defaults: threshold 0.09 m (90 % of paper A's limit), stiffness 1e5 N/m (the
default 2000 N force limit at 0.02 m beyond the threshold), lead 0.02 s. On wu2014 (class D/A,
30-120 km/h, five seeds) it is active 0-0.16 % of the time and removes every excursion beyond
0.1 m.

The kernels evaluate it with :func:`chassiskit.ride.kernel.travel_guard`; the law carries it
as ``DiscreteLaw.travel_guard`` (:func:`arrays`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import InputError


@dataclass(frozen=True)
class TravelGuard:
    """End-stop guard parameters (see the module).

    Attributes
    ----------
    threshold_m : float
        Projected travel magnitude [m] beyond which the guard acts.
    stiffness_n_per_m : float
        Force per metre of projected travel beyond the threshold [N/m].
    lead_s : float
        Projection time [s]: the travel used is ``x + lead_s * v``.
    corners : tuple of int
        Corners (1-4) whose vertical actuator is guarded.
    """

    threshold_m: float = 0.09
    stiffness_n_per_m: float = 1.0e5
    lead_s: float = 0.02
    corners: tuple[int, ...] = (1, 2, 3, 4)

    def __post_init__(self):
        for name, least, strict in (("threshold_m", 0.0, True), ("stiffness_n_per_m", 0.0, True), ("lead_s", 0.0, False)):
            v = getattr(self, name)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v) and (v > least if strict else v >= least)
            if not ok:
                raise InputError(f"must be a finite number {'>' if strict else '>='} {least:g}, got {v!r}",
                                 where=f"travel_guard.{name}")
        if not self.corners or any(c not in (1, 2, 3, 4) for c in self.corners) or len(set(self.corners)) != len(self.corners):
            raise InputError(f"must be distinct corners among 1-4, got {self.corners!r}", where="travel_guard.corners")

    def signals(self) -> tuple[str, ...]:
        """The measurements the guard needs: travel and extension velocity of each guarded corner."""
        return tuple(s for c in self.corners for s in (f"susp_travel_{c}", f"susp_vel_{c}"))

    def force(self, travel, velocity) -> np.ndarray:
        """The guard's force [N] for travel [m] and extension velocity [m/s] (arrays of one shape):
        the module's formula, written with NumPy (the kernels' scalar form is
        :func:`chassiskit.ride.kernel.travel_guard`)."""
        p = np.asarray(travel, float) + self.lead_s * np.asarray(velocity, float)
        e = np.maximum(np.abs(p) - self.threshold_m, 0.0)
        return -np.sign(p) * self.stiffness_n_per_m * e


def arrays(guard: TravelGuard | None, measurements, n_actuators: int) -> tuple[np.ndarray, np.ndarray]:
    """The guard as the kernels take it: ``index`` (n_actuators, 2) int, the travel and velocity
    positions among ``measurements``; ``par`` (n_actuators, 3) float, ``[threshold, stiffness,
    lead]`` per actuator, stiffness 0 where unguarded (corner ``c`` is actuator ``c - 1``).

    Raises
    ------
    InputError
        A signal the guard needs is not among the law's measurements.
    """
    index = np.zeros((n_actuators, 2), dtype=np.int64)
    par = np.zeros((n_actuators, 3))
    if guard is None:
        return index, par
    meas = list(measurements)
    for c in guard.corners:
        for j, name in enumerate((f"susp_travel_{c}", f"susp_vel_{c}")):
            if name not in meas:
                raise InputError(f"the travel guard needs '{name}' among the law's measurements", where="travel_guard")
            index[c - 1, j] = meas.index(name)
        par[c - 1] = (guard.threshold_m, guard.stiffness_n_per_m, guard.lead_s)
    return index, par
