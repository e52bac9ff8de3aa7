"""Where the H-infinity designs of the centralized and hierarchical laws come from: the provider seam.

:func:`chassiskit.ride.control.centralized.law`, :func:`chassiskit.ride.control.hierarchical.law`
(and :func:`~chassiskit.ride.control.hierarchical.local_law`) and the registry's builders take
``designs``, an object with the four methods of :class:`InProcess`, each returning ``(design,
synthesis seconds)``. ``None`` means :data:`IN_PROCESS`: the control modules' own in-process
``lru_cache`` functions. :class:`chassiskit.study.design_cache.DesignCache` is the other provider
(verified designs on disk, re-verified on load).
"""

from __future__ import annotations


class InProcess:
    """The designs synthesized in this process, cached per arguments (``functools.lru_cache``).

    Each method passes its arguments on unchanged to the design function named beside it.
    """

    def centralized(self, car, **options):
        """:func:`chassiskit.ride.control.centralized.design_timed`."""
        from . import centralized

        return centralized.design_timed(car, **options)

    def centralized_sampled(self, car, period_s, latency_s=0.0, **options):
        """:func:`chassiskit.ride.control.centralized.sampled_design_timed`."""
        from . import centralized

        return centralized.sampled_design_timed(car, period_s, latency_s, **options)

    def quarter_car(self, qc, *args, **kwargs):
        """:func:`chassiskit.ride.control.hierarchical.quarter_car_design_timed`."""
        from . import hierarchical

        return hierarchical.quarter_car_design_timed(qc, *args, **kwargs)

    def quarter_car_sampled(self, qc, period_s, latency_s=0.0, *args, **kwargs):
        """:func:`chassiskit.ride.control.hierarchical.quarter_car_sampled_design_timed`."""
        from . import hierarchical

        return hierarchical.quarter_car_sampled_design_timed(qc, period_s, latency_s, *args, **kwargs)


#: The default provider (``designs=None``).
IN_PROCESS = InProcess()


def provider(designs):
    """``designs``, or :data:`IN_PROCESS` when it is ``None``."""
    return IN_PROCESS if designs is None else designs
