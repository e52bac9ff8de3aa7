"""Every controller exported to C, compiled with the system compiler and driven with the measurements its
Python law saw in a simulation: the same commands, within 1e-12 (double) and 1e-5 (float).

Relative difference (:func:`chassiskit.ride.codegen.replay.relative_difference`): ``max |c - p| / max |p|``
over every actuator and control cycle of the run, ``c`` the C law's forces, ``p`` the Python/numba
law's (the generated law of :mod:`chassiskit.ride.codegen.lawgen`, bit-equal to the kernel's). The scale is
the run's largest force rather than each force's own, because a force that crosses zero has no
meaningful relative error; it is the accuracy a force actuator sees.

Why 1e-5 in float: float32 rounds each coefficient, measurement, state and
product by up to 2^-24 = 6e-8. A static law (skyhook, groundhook, LQR) sums a few dozen such terms:
measured 0.6-2.2e-7 of the largest force (this run and seeds 1, 2). A dynamic law carries its
rounding in its state, whose slowest poles at 1 ms sit at |z| = 0.998-0.999, and the hierarchical
law's allocation multiplies the local laws' errors (the warp pattern by 3): measured, centralized
H-infinity 2.6-2.9e-6, hierarchical 4.2-5.8e-6. Rounding only the hierarchical law's measurements
to float32, in double otherwise, already gives 2.5e-6, only its coefficients 2.5e-6: that is
float32's own floor for the law, so 1e-5 is about twice what it reaches, no more. The hierarchical
law is compared at a 1000 N limit (it clips on 2 % of the cycles); at 500 N it clips on 40 %, the
largest applied force (the denominator) halves while the internal signals whose rounding makes the
error do not, and the measure is 9.7e-6: at the edge.

The double code sums in the kernel's order, without fused multiply-adds: agreement to rounding
(measured <= 1.2e-14).

Skipped, with the reason, only where no C compiler exists (CI installs one).
"""

from __future__ import annotations

import numpy as np
import pytest

from chassiskit.cli import main
from chassiskit.errors import InputError
from chassiskit.ride import fullcar, timing
from chassiskit.ride.codegen import c as export_c, compiler, replay
from chassiskit.ride import road as _road
from chassiskit.ride.simulation import simulate
from chassiskit.study.case import build_law
from chassiskit.vehicle import preset

needs_cc = pytest.mark.skipif(compiler.find_compiler() is None,
                              reason="no C compiler (cc or $CC) on the host: the C export cannot be compiled here")

DT = 0.001
#: force limit of the comparison runs [N]: low enough that every active law clips in part of the run
#: (the limit, and the hierarchical law's step-6 carry, are exercised), high enough that not always
FORCE_LIMIT = 500.0
#: the LQR's forces on this road peak at 447 N: a lower limit; the hierarchical law: see the module docstring
FORCE_LIMITS = {"lqr": 250.0, "hierarchical": 1000.0}
#: controller -> control period [s]; skyhook at 2 ms so a law that runs every other step is in the set
PERIODS = {"passive": DT, "skyhook": 0.002, "groundhook": DT, "lqr": DT, "hinf": DT, "hierarchical": DT}
TOLERANCE = {"double": 1e-12, "float": 1e-5}


@pytest.fixture(scope="module")
def setting():
    car = preset("wu2014")
    model = fullcar.state_space(car)
    spec = _road.RoadSpec(road_class="D", lateral_class="A", speed_kmh=60.0, duration_s=1.5, dt_s=DT, seed=3)
    return car, model, _road.generate(spec, car.wheelbase)


_RUNS: dict = {}


def run_of(setting, controller):
    """(law, recorded measurements, Python forces, Python saturation flags, simulation) of one controller, once."""
    if controller not in _RUNS:
        car, model, w = setting
        law = build_law(controller, model, car, DT, {"control_period_s": PERIODS[controller], "latency_s": 0.0})
        limit = FORCE_LIMITS.get(controller, FORCE_LIMIT)
        res = simulate(model, w, law, force_limit=limit)
        if law is None:
            meas = np.zeros((w.t.size, 0))
        else:
            meas = replay.recorded_measurements(model, w, law, res.u)
        p, ps = replay.python_commands(law, meas, limit)
        _RUNS[controller] = law, meas, p, ps, res
    return _RUNS[controller]


@needs_cc
@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("controller", list(PERIODS))
def test_c_law_equals_the_python_law(setting, controller, precision):
    law, meas, p, ps, res = run_of(setting, controller)
    every = int(round(PERIODS[controller] / DT))
    # the recorded measurements are what the law saw: on them the Python law gives the simulation's commands
    assert replay.relative_difference(p, res.u[::every]) <= 1e-9
    code = export_c.c_code(law, precision=precision, force_limit=FORCE_LIMITS.get(controller, FORCE_LIMIT))
    assert compiler.compile_warnings(code) == ""
    c, cs = compiler.run_c(code, meas)
    assert replay.relative_difference(c, p) <= TOLERANCE[precision]
    if precision == "double":
        assert np.array_equal(cs, ps)  # clipped on the same cycles
    if controller != "passive":
        assert 0.0 < np.mean(ps) < 1.0, "the force limit should clip in part of the run"


def test_the_set_exercises_every_path(setting):
    """Semi-active, allocation (the upper level) and the step-6 carry are each in the compared set."""
    car, model, _ = setting
    sky = build_law("skyhook", model, car, DT, {"control_period_s": 0.002})
    hier = build_law("hierarchical", model, car, DT, {"control_period_s": DT, "latency_s": 0.0})
    assert any(sky.semi_active)
    assert hier.carry_error and hier.allocation is not None and hier.Ac.shape[0] > 0


def test_code_shape():
    from chassiskit.ride.control import semiactive

    code = export_c.c_code(semiactive.skyhook(0.002), precision="float", force_limit=1234.0)
    for text in (code.header, code.source):
        assert "malloc" not in text and "<math.h>" not in text and "double" not in text.replace("(double)", "")
    assert "void ck_skyhook_step(const ck_skyhook_meas *in, ck_skyhook_cmd *out);" in code.header
    assert "ck_skyhook_init" in code.header and "ck_skyhook_reset" in code.header
    assert "1234.0f" in code.source and "0.002" in code.readme and "susp_vel_1" in code.readme
    assert set(code.files()) == {"ck_skyhook.h", "ck_skyhook.c", "README"}


def test_feedforward_and_bad_precision_are_input_errors():
    from dataclasses import replace

    from chassiskit.ride.control import semiactive

    law = semiactive.skyhook(DT)
    with pytest.raises(InputError, match="--precision"):
        export_c.c_code(law, precision="half")
    from chassiskit.ride.control.printed_upper_level import feedforward

    with pytest.raises(InputError, match="road feedforward"):
        export_c.c_code(replace(law, feedforward=feedforward(preset("wu2014"), 0.05)))


@needs_cc
def test_reset_restarts_the_law(setting):
    """After reset the step gives what it gave from init: the static state (the law's and the carry's) is all its memory."""
    law, meas, p, _, _ = run_of(setting, "hierarchical")
    c, _ = compiler.run_c(export_c.c_code(law, force_limit=FORCE_LIMITS["hierarchical"]), np.vstack([meas[:300], meas[:300]]),
                          reset_every=300)
    np.testing.assert_allclose(c[300:], c[:300], rtol=0, atol=0)
    assert replay.relative_difference(c[:300], p[:300]) <= TOLERANCE["double"]


@needs_cc
def test_c_step_ns_times_the_step(setting):
    law = run_of(setting, "skyhook")[0]
    ns = timing.c_step_ns(law, setting[1], n=2000, repeats=3)
    assert 0.0 < ns < 1e5


def test_cli_export_c(capsys, tmp_path):
    out = tmp_path / "c"
    assert main(["ride", "export-c", "--controller", "skyhook", "--precision", "float", "--control-period-s", "0.002",
                 "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["README", "ck_skyhook.c", "ck_skyhook.h"]
    assert "0.002 s" in (out / "README").read_text() and "float" in (out / "ck_skyhook.h").read_text()
    capsys.readouterr()


@pytest.mark.parametrize("args, match", [
    (["--precision", "half"], "--precision"),
    (["--control-period-s", "-1"], "--control-period-s"),
    (["--controller", "skyhok"], "did you mean 'skyhook'"),
    (["--force-limit-n", "-5"], "--force-limit-n"),
])
def test_cli_export_c_bad_input_exit_2_nothing_written(capsys, tmp_path, args, match):
    out = tmp_path / "c"
    opts = {"--controller": "skyhook", "--out": str(out), **dict(zip(args[::2], args[1::2]))}
    argv = ["ride", "export-c", *[x for kv in opts.items() for x in kv]]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1
    assert not out.exists()


def test_cli_export_c_out_is_a_file(capsys, tmp_path):
    f = tmp_path / "taken"
    f.write_text("x")
    assert main(["ride", "export-c", "--controller", "skyhook", "--out", str(f)]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and err.count("\n") == 1 and f.read_text() == "x"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken"]


def test_doctests():
    import doctest

    assert doctest.testmod(export_c).failed == 0
