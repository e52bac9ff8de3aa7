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

The guard is a feature of the law type (:class:`chassiskit.ride.law.TravelGuard`, with
:func:`chassiskit.ride.law.guard_arrays`), which every simulator and code generator runs; this
module holds the reasons for its defaults.
"""

from __future__ import annotations

from ..law import TravelGuard, guard_arrays  # noqa: F401  (importable from here too)

__all__: list[str] = []  # the names are chassiskit.ride.law's, documented there
