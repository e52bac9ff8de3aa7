"""chassiskit: suspension and chassis engineering toolkit.

Two sides share this package, each loaded on first use (``import chassiskit`` loads neither):

* ``chassiskit.ride`` -- the 14-DOF full-vehicle ride model, quarter cars, ISO 8608
  roads, the compiled simulation kernel, ride metrics (paper A, Wu 2014); its public
  names are listed in :mod:`chassiskit.ride` (worked example: ``docs/ride.md``).
* ``chassiskit.kingpin`` -- steering-axis identification from K&C steering-test
  data (paper B, Guo 2011).

Conventions (axes, signs, units, corner numbering) are written once, in
``chassiskit.conventions``.
"""

__version__ = "0.1.0"

__all__ = ["__version__", "kingpin", "ride"]


def __getattr__(name: str):
    if name in ("ride", "kingpin"):
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
