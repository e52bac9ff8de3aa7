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
    from chassiskit.kingpin import solve  # noqa: F401 (the public import docs/kingpin.md uses)
    from chassiskit.ride import FullCar, simulate

    assert callable(simulate) and simulate is ride.simulate
    assert FullCar is chassiskit.vehicle.FullCar
    assert ride.CONTROLLERS["skyhook"] is chassiskit.ride.control.registry.skyhook


def test_simulate_is_the_function_and_simulation_its_module(car):
    """``chassiskit.ride.simulate`` is the function, also after its module ``chassiskit.ride.simulation``
    has been imported (a module named as the function it exports would replace it there)."""
    import importlib

    import chassiskit.ride as ride
    from chassiskit.ride import road

    module = importlib.import_module("chassiskit.ride.simulation")
    from chassiskit.ride import simulate

    assert simulate is module.simulate and ride.simulate is module.simulate and callable(simulate)
    w = road.generate(road.RoadSpec(duration_s=0.2), car.wheelbase)
    assert simulate(car, w).outputs.shape == (22, w.t.size)


