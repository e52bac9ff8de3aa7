"""The law and the car as FMI 2.0 co-simulation FMUs, checked with FMPy (the reference importer).

Both FMUs pass ``fmpy.validation.validate_fmu``. A master loop (:func:`cosimulate`: the car and the law
stepped at 1 ms with FMPy's ``FMU2Slave``, coupled by signal names, in the engine's order of
:func:`chassiskit.ride.engine.kernels.run`: measure with the previous force, run the law, apply its command
over the step) reproduces ``ride simulate`` on the same road file. The road file's samples are the FMU's
communication points, so the car FMU's first-order hold of the road is the simulator's: the whole series is
compared. Tolerances: every channel within 1e-6 of its peak (the two step the same discretisation, the
simulator in modal coordinates, the FMU in the model's, so they differ by rounding and by the CSV's printed
digits: measured 4.7e-9 for the LQR, 4.0e-9 for skyhook, 4.5e-9 for H-infinity, 2.5e-9 for the hierarchical
law), the stds of travel, tyre deflection and force within 0.5 % (measured 2e-10). The FMU rebuilt from its
own sources by FMPy (CMake) gives the same series within 1e-9 of the peak. Skipped where no C compiler exists,
the rebuild also where CMake is missing.
"""

from __future__ import annotations

import shutil
import zipfile

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE  # noqa: E402
from fmpy.fmi2 import defaultCallbacks  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from chassiskit.cli import main  # noqa: E402
from chassiskit.ride import fullcar, sensors  # noqa: E402
from chassiskit.ride import road as _road  # noqa: E402
from chassiskit.ride.codegen import compiler, fmu as codegen_fmu  # noqa: E402
from chassiskit.study.case import build_law  # noqa: E402
from chassiskit.vehicle import preset  # noqa: E402

needs_cc = pytest.mark.skipif(compiler.find_compiler() is None,
                              reason="no C compiler (cc or $CC) on the host: the FMU cannot be compiled here")
pytestmark = needs_cc

DT = 0.001
#: the LQR's forces on this road peak near 450 N: at 250 N it clips in part of the run
FORCE_LIMIT = 250.0
#: controller -> control period [s]; skyhook at 2 ms: a law that runs on every other communication step;
#: H-infinity a dynamic law, hierarchical one with an allocation and the carried shortfall
PERIODS = {"lqr": DT, "skyhook": 0.002, "hinf": DT, "hierarchical": DT}


@pytest.fixture(scope="module")
def road_file(tmp_path_factory):
    spec = _road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60.0, duration_s=1.5, dt_s=DT, seed=3)
    path = tmp_path_factory.mktemp("road") / "road.csv"
    _road.generate(spec, preset("wu2014").wheelbase).to_csv(path)
    return path


@pytest.fixture(scope="module")
def car_fmu(tmp_path_factory):
    out = tmp_path_factory.mktemp("car") / "car.fmu"
    assert main(["ride", "export-fmu", "--plant", "--dt-s", str(DT), "--out", str(out)]) == 0
    return out


def law_fmu(tmp_path, controller):
    out = tmp_path / f"{controller}.fmu"
    assert main(["ride", "export-fmu", "--controller", controller, "--control-period-s", str(PERIODS[controller]),
                 "--out", str(out)]) == 0
    return out


def simulated(tmp_path, road_file, controller):
    """``ride simulate``'s channels on the road file: (names, array (n, channels))."""
    out = tmp_path / "sim.csv"
    assert main(["ride", "simulate", "--road", str(road_file), "--controller", controller, "--control-period-s",
                 str(PERIODS[controller]), "--force-limit-n", str(FORCE_LIMIT), "--out", str(out)]) == 0
    names = out.read_text().splitlines()[0].split(",")
    return names, np.loadtxt(out, delimiter=",", skiprows=1)


class Slave:
    """One FMU opened with FMPy: the slave and its value references by name."""

    def __init__(self, path, name, unzipdir=None):
        md = read_model_description(str(path))
        self.unzipdir = unzipdir or extract(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.md = md
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)

    def refs(self, names):
        return [self.vr[n] for n in names]


def cosimulate(car: Slave, law: Slave, W: np.ndarray, outputs, force_limit: float) -> np.ndarray:
    """The master loop: car outputs ``outputs`` at every step of the road samples ``W`` (n, 8)."""
    meas = [v.name for v in law.md.modelVariables if v.causality == "input"]
    driven = [v.name for v in law.md.modelVariables if v.causality == "output" and v.name in fullcar.ACTUATORS]
    road, forces = car.refs(fullcar.ROAD_INPUTS), car.refs(driven)  # the car's other forces stay 0
    meas_car, meas_law, cmd = car.refs(meas), law.refs(meas), law.refs(driven)
    out = car.refs(outputs)
    for s in (car.fmu, law.fmu):
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
    car.fmu.setReal(road, list(W[0]))  # the equilibrium on the first road sample, as ride simulate starts
    law.fmu.setReal(law.refs(["force_limit_n"]), [force_limit])
    for s in (car.fmu, law.fmu):
        s.exitInitializationMode()
    Y = np.zeros((W.shape[0], len(out)))
    for k in range(W.shape[0]):
        t = k * DT
        car.fmu.setReal(road, list(W[k]))
        law.fmu.setReal(meas_law, car.fmu.getReal(meas_car))  # m_k with the force applied over the last step
        law.fmu.doStep(t, DT)
        car.fmu.setReal(forces, law.fmu.getReal(cmd))  # the command of m_k, applied over this step
        Y[k] = car.fmu.getReal(out)
        car.fmu.doStep(t, DT)
    for s in (car.fmu, law.fmu):
        s.terminate()
        s.freeInstance()
    return Y


def test_both_fmus_validate(tmp_path, car_fmu):
    assert validate_fmu(str(car_fmu)) == []
    assert validate_fmu(str(law_fmu(tmp_path, "lqr"))) == []
    with zipfile.ZipFile(car_fmu) as z:
        names = set(z.namelist())
    assert {"modelDescription.xml", "binaries/linux64/ck_car.so", "sources/fmi2_ck_car.c"} <= names


def test_outputs_and_inputs_are_named_as_chassiskit_names_them(tmp_path, car_fmu):
    md = read_model_description(str(car_fmu))
    by = {v.name: v for v in md.modelVariables}
    assert [n for n in by if by[n].causality == "input"] == list(fullcar.ACTUATORS + fullcar.ROAD_INPUTS)
    assert set(fullcar.OUTPUTS) <= {n for n in by if by[n].causality == "output"}
    assert by["body_z_acc"].unit == "m/s^2" and by["zc_dot"].unit == "m/s" and by["body_pitch_acc"].unit == "rad/s^2"
    law = read_model_description(str(law_fmu(tmp_path, "skyhook")))
    lv = {v.name: v for v in law.modelVariables}
    assert [n for n in lv if lv[n].causality == "output"] == list(fullcar.ACTUATORS) + ["saturated", "fault"]
    assert lv["susp_vel_1"].causality == "input" and lv["susp_vel_1"].unit == "m/s"
    assert lv["force_limit_n"].causality == "parameter" and float(lv["force_limit_n"].start) == 2000.0
    # every signal the law reads, the car writes
    assert {n for n in lv if lv[n].causality == "input"} <= {n for n in by if by[n].causality == "output"}


def _compare(Y, names, sim, outputs):
    col = {n: i for i, n in enumerate(names)}
    ref = sim[:, [col[n] for n in outputs]]
    peak = np.max(np.abs(ref), axis=0)
    diff = np.max(np.abs(Y - ref), axis=0)
    err = np.divide(diff, peak, out=diff.copy(), where=peak > 0)  # a channel at 0 throughout (no lateral force): absolute
    return ref, err


@pytest.mark.parametrize("controller", list(PERIODS))
def test_cosimulation_reproduces_ride_simulate(tmp_path, road_file, car_fmu, controller):
    names, sim = simulated(tmp_path, road_file, controller)
    W = _road.read_wheel_input(road_file).r
    outputs = list(fullcar.OUTPUTS)
    Y = cosimulate(Slave(car_fmu, "car"), Slave(law_fmu(tmp_path, controller), "law"), W, outputs, FORCE_LIMIT)
    ref, err = _compare(Y, names, sim, outputs)
    assert np.max(err) <= 1e-6, dict(zip(outputs, err))
    for i, n in enumerate(outputs):
        if n.startswith(("susp_travel", "tire_defl", "force_z")):
            assert np.std(Y[:, i]) == pytest.approx(np.std(ref[:, i]), rel=5e-3), n
    forces = ref[:, [outputs.index(f"force_z_{i}") for i in range(1, 5)]]
    assert np.max(np.abs(forces)) > 0.0
    if controller == "lqr":
        assert np.max(np.abs(forces)) == pytest.approx(FORCE_LIMIT, rel=1e-12), "the limit should clip in the run"


def test_ecu_law_cosimulation_reproduces_ride_simulate(tmp_path, road_file, car_fmu):
    """LQG on the ECU sensors and vertical actuators: 12 inputs named as the car FMU's outputs, 4 force
    outputs and the fault flag; the co-simulation is ride simulate's run."""
    args = ["--controller", "lqg", "--sensors", "ecu", "--actuators", "vertical"]
    fmu = tmp_path / "lqg.fmu"
    assert main(["ride", "export-fmu", *args, "--out", str(fmu)]) == 0
    law = Slave(fmu, "law")
    ins = [v.name for v in law.md.modelVariables if v.causality == "input"]
    outs = [v.name for v in law.md.modelVariables if v.causality == "output"]
    assert ins == list(sensors.signals("ecu", lateral=False)) and ins == list(codegen_fmu.law_inputs(
        build_law("lqg", fullcar.state_space(preset("wu2014")), preset("wu2014"), DT,
                  {"actuators": "vertical", "sensors": "ecu"})))
    assert outs == ["fz_1", "fz_2", "fz_3", "fz_4", "saturated", "fault"]
    out = tmp_path / "sim.csv"
    assert main(["ride", "simulate", "--road", str(road_file), *args, "--force-limit-n", str(FORCE_LIMIT),
                 "--out", str(out)]) == 0
    names = out.read_text().splitlines()[0].split(",")
    sim = np.loadtxt(out, delimiter=",", skiprows=1)
    outputs = list(fullcar.OUTPUTS)
    Y = cosimulate(Slave(car_fmu, "car"), law, _road.read_wheel_input(road_file).r, outputs, FORCE_LIMIT)
    ref, err = _compare(Y, names, sim, outputs)
    assert np.max(err) <= 1e-6, dict(zip(outputs, err))
    assert np.max(np.abs(ref[:, [outputs.index(f"force_z_{i}") for i in range(1, 5)]])) > 0.0


def test_fmu_rebuilt_from_its_sources_behaves_the_same(tmp_path, road_file, car_fmu):
    if shutil.which("cmake") is None:
        pytest.skip("no cmake: FMPy builds source FMUs with CMake")
    from fmpy.build import build_platform_binary

    W = _road.read_wheel_input(road_file).r[:500]
    outputs = list(fullcar.OUTPUTS)
    law_path = law_fmu(tmp_path, "lqr")
    shipped = cosimulate(Slave(car_fmu, "car"), Slave(law_path, "law"), W, outputs, FORCE_LIMIT)
    dirs = {}
    for key, path in (("car", car_fmu), ("law", law_path)):
        d = tmp_path / f"rebuilt_{key}"
        with zipfile.ZipFile(path) as z:
            z.extractall(d)
        shutil.rmtree(d / "binaries")
        build = tmp_path / f"build_{key}"
        build.mkdir()
        build_platform_binary(d, build_dir=build)
        dirs[key] = str(d)
    rebuilt = cosimulate(Slave(car_fmu, "car", dirs["car"]), Slave(law_path, "law", dirs["law"]), W, outputs, FORCE_LIMIT)
    peak = np.max(np.abs(shipped), axis=0)
    assert np.max(np.abs(rebuilt - shipped) / peak) <= 1e-9


def test_car_refuses_another_step_and_says_why(car_fmu):
    messages = []

    def logger(env, name, status, category, message):
        messages.append(message.decode())

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(logger)
    cb.allocateMemory, cb.freeMemory = defaultCallbacks.allocateMemory, defaultCallbacks.freeMemory
    car = Slave(car_fmu, "car")
    car.fmu.instantiate(callbacks=cb)
    car.fmu.setupExperiment(startTime=0.0)
    car.fmu.enterInitializationMode()
    car.fmu.exitInitializationMode()
    car.fmu.doStep(0.0, DT)
    with pytest.raises(Exception, match="fmi2DoStep"):
        car.fmu.doStep(DT, 2 * DT)
    car.fmu.terminate()
    car.fmu.freeInstance()
    assert any("this car steps only at 0.001" in m for m in messages), messages


def test_law_runs_at_its_own_period(tmp_path):
    """skyhook at 2 ms stepped at 1 ms: a cycle at t = 0, 2, 4 ms reads the inputs set then, and the
    command holds in between (inputs changed at odd steps are not read)."""
    law = Slave(law_fmu(tmp_path, "skyhook"), "law")
    ins = [v.name for v in law.md.modelVariables if v.causality == "input"]
    s = law.fmu
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    seen = []
    for k in range(6):
        s.setReal(law.refs(ins), [0.1 * (k + 1)] * len(ins))  # body and extension velocity alike: a damper can
        s.doStep(k * DT, DT)
        seen.append(s.getReal(law.refs(fullcar.ACTUATORS)))
    s.terminate()
    s.freeInstance()
    seen = np.array(seen)
    assert np.any(seen[0] != 0.0)
    for k in (1, 3, 5):
        assert np.array_equal(seen[k], seen[k - 1])
    for k in (2, 4):
        assert not np.array_equal(seen[k], seen[k - 1])


@pytest.mark.parametrize("argv, where", [
    (["--controller", "nope"], "--controller"),
    ([], "--controller"),
    (["--plant", "--controller", "lqr"], "--controller"),
    (["--plant", "--dt-s", "0"], "--dt-s"),
    (["--controller", "lqr", "--dt-s", "0.001"], "--dt-s"),
    (["--controller", "hierarchical", "--law-option", "upper_level=printed_equations"], "road feedforward"),
])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, argv, where):
    out = tmp_path / "x.fmu"
    assert main(["ride", "export-fmu", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and where in err, err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_a_vehicle_that_cannot_be_exported_exits_2(tmp_path, capsys):
    bad = tmp_path / "car.toml"
    bad.write_text("bogus_field = 1\n")
    out = tmp_path / "car.fmu"
    assert main(["ride", "export-fmu", "--plant", "--vehicle-file", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "car.toml" in err
    assert not out.exists()


def test_the_master_loop_in_the_docs_reproduces_ride_simulate(tmp_path, road_file, car_fmu, capsys):
    """docs/fmu.md's script, run on the files it names, prints ride simulate's std of susp_travel_1."""
    import pathlib
    import re
    import runpy

    doc = (pathlib.Path(__file__).parents[2] / "docs" / "fmu.md").read_text()
    script = re.search(r"```python\n(.*?)```", doc, re.S).group(1)
    assert len(script.splitlines()) <= 35
    shutil.copy(car_fmu, tmp_path / "car.fmu")
    shutil.copy(road_file, tmp_path / "road.csv")
    assert main(["ride", "export-fmu", "--controller", "lqr", "--out", str(tmp_path / "lqr.fmu")]) == 0
    names, sim = simulated(tmp_path, road_file, "lqr")
    capsys.readouterr()
    (tmp_path / "loop.py").write_text(script)
    import os

    cwd = os.getcwd()
    try:
        os.chdir(tmp_path)
        runpy.run_path(str(tmp_path / "loop.py"), run_name="__main__")
    finally:
        os.chdir(cwd)
    printed = float(re.search(r"std susp_travel_1 = ([0-9.]+) m", capsys.readouterr().out).group(1))
    assert printed == pytest.approx(np.std(sim[:, names.index("susp_travel_1")]), abs=5e-6)  # 5 decimals printed


@pytest.mark.parametrize("controller", ["passive", "hierarchical"])
def test_sources_compile_without_warnings(tmp_path, car_fmu, controller):
    """The shipped sources under -Wall -Wextra -pedantic: a law reading no measurement (passive), one with
    states, allocation and carry (hierarchical), and the car."""
    import subprocess

    from chassiskit.ride.codegen.c import CFLAGS

    out = tmp_path / f"{controller}.fmu"
    assert main(["ride", "export-fmu", "--controller", controller, "--out", str(out)]) == 0
    assert validate_fmu(str(out)) == []
    for path in (out, car_fmu):
        d = tmp_path / path.stem
        with zipfile.ZipFile(path) as z:
            z.extractall(d)
        r = subprocess.run([compiler.find_compiler(), *CFLAGS, "-shared", "-fPIC", "-o", str(d / "x.so"),
                            *map(str, sorted((d / "sources").glob("*.c")))], capture_output=True, text=True)
        assert r.returncode == 0 and r.stderr == "", r.stderr


def test_car_at_rest_is_ride_simulates_start_at_rest(road_file, car_fmu):
    """start_at_equilibrium = false, no force: simulate(..., start="rest") of the passive car, within 1e-9 of the peak
    (both in double, the same discretisation; measured 1e-13)."""
    from chassiskit.ride.simulation import simulate

    w = _road.read_wheel_input(road_file)
    ref = simulate(fullcar.state_space(preset("wu2014")), w, None, start="rest")
    car = Slave(car_fmu, "car")
    s = car.fmu
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setBoolean(car.refs(["start_at_equilibrium"]), [False])
    s.setReal(car.refs(fullcar.ROAD_INPUTS), list(w.r[0]))
    s.exitInitializationMode()
    n = 400
    Y = np.zeros((n, len(fullcar.OUTPUTS)))
    for k in range(n):
        s.setReal(car.refs(fullcar.ROAD_INPUTS), list(w.r[k]))
        Y[k] = s.getReal(car.refs(fullcar.OUTPUTS))
        s.doStep(k * DT, DT)
    s.terminate()
    s.freeInstance()
    R = ref.outputs[:, :n].T
    moving = np.max(np.abs(R), axis=0) > 0  # the passive car's forces are zero throughout
    assert np.max(np.abs(Y[:, moving] - R[:, moving]) / np.max(np.abs(R[:, moving]), axis=0)) <= 1e-9


def test_law_reset_refusals_and_one_instance(tmp_path):
    """fmi2Reset gives the same commands again; a step longer than the period and a second instance are refused."""
    path = law_fmu(tmp_path, "lqr")
    law = Slave(path, "law")
    ins = [v.name for v in law.md.modelVariables if v.causality == "input"]
    s = law.fmu
    s.instantiate()

    def run():
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        out = []
        for k in range(5):
            s.setReal(law.refs(ins), [0.01 * (k + 1) * (i % 3 - 1) for i in range(len(ins))])
            s.doStep(k * DT, DT)
            out.append(s.getReal(law.refs(fullcar.ACTUATORS)))
        return np.array(out)

    first = run()
    s.reset()
    again = run()
    assert np.any(first != 0.0) and np.array_equal(first, again)
    with pytest.raises(Exception, match="fmi2DoStep"):
        s.doStep(5 * DT, 2 * DT)
    other = Slave(path, "law2", unzipdir=law.unzipdir)  # the same library: its static state is taken
    with pytest.raises(Exception, match="instantiate"):
        other.fmu.instantiate()
    s.terminate()
    s.freeInstance()
