"""The public API: ``chassiskit.ride`` exports what a script uses, loaded lazily (``import chassiskit`` stays cheap)."""

import subprocess
import sys


def _loaded_after(code: str) -> list[str]:
    probe = ("import sys; " + code + "; print(' '.join(m for m in ('scipy', 'scipy.signal', 'numba', 'dask', "
             "'matplotlib', 'control') if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return r.stdout.split()


def test_import_chassiskit_loads_no_science_libraries():
    assert _loaded_after("import chassiskit") == []
    assert _loaded_after("import chassiskit; chassiskit.ride") == []  # the package alone, names not yet used


def test_every_ride_export_resolves():
    import chassiskit

    ride = chassiskit.ride
    for name in ride.__all__:
        assert getattr(ride, name) is not None, name
        assert name in dir(ride)
    from chassiskit.kingpin import solve  # noqa: F401 (the issue's acceptance line)
    from chassiskit.ride import FullCar, simulate

    assert callable(simulate) and simulate is ride.simulate
    assert FullCar is chassiskit.vehicle.FullCar
    assert ride.CONTROLLERS["skyhook"] is chassiskit.ride.control.registry.skyhook


def test_simulate_is_the_module_and_calls_as_the_function(car):
    """``chassiskit.ride.simulate`` was the module before the package exported names; it still is (code
    that imported it as one keeps working) and calling it runs simulate.simulate."""
    import importlib
    import inspect

    import numpy as np

    from chassiskit.ride import road, simulate

    module = importlib.import_module("chassiskit.ride.simulate")
    assert simulate is module and simulate.DiscreteLaw is module.DiscreteLaw
    assert inspect.signature(simulate) == inspect.signature(module.simulate)
    w = road.generate(road.RoadSpec(duration_s=0.2), car.wheelbase)
    np.testing.assert_array_equal(simulate(car, w).y, module.simulate(car, w).y)
