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

    assert callable(simulate) and simulate.__module__ == "chassiskit.ride.simulate"
    assert FullCar is chassiskit.vehicle.FullCar
    assert ride.CONTROLLERS["skyhook"] is chassiskit.ride.control.registry.skyhook


def test_simulate_stays_the_function_after_its_module_is_imported():
    """The submodule chassiskit.ride.simulate loading (here through batch) does not replace the export."""
    code = "import chassiskit.ride.batch; from chassiskit.ride import simulate; print(type(simulate).__name__)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.split() == ["function"]
