"""The actuator set of a run (``actuators``: all eight, or the four vertical ones) for every law."""

import numpy as np
import pytest

from chassiskit.errors import InputError
from chassiskit.ride import fullcar, road
from chassiskit.ride.control.laws import spectral_radius
from chassiskit.ride.control.options import actuator_indices
from chassiskit.study.case import Case, run_case
from chassiskit.vehicle import preset

CAR = preset("wu2014")
MODEL = fullcar.state_space(CAR)
DT = 1e-3
LATERAL = slice(4, 8)


def _law(controller, actuators, **options):
    return Case(CAR, controller, controller_options=options, actuators=actuators).law(MODEL, DT)[0]


def _rows(law):
    law = law.composed()
    return np.hstack([law.Cc, law.Dc])


def test_actuator_sets():
    assert actuator_indices("all") == tuple(range(8))
    assert actuator_indices("vertical") == (0, 1, 2, 3)
    with pytest.raises(InputError) as e:
        Case(CAR, "skyhook", actuators="vertcal")
    assert e.value.where == "actuators" and "vertical" in str(e.value)


def test_default_is_all_eight_and_unchanged():
    """``actuators`` left at ``all`` adds nothing to the law's options (its designs' cache keys stay)."""
    assert "actuators" not in Case(CAR, "hinf").law_options()
    assert Case(CAR, "hinf", actuators="vertical").law_options()["actuators"] == "vertical"
    for name in ("skyhook", "lqr"):
        a, b = _law(name, "all"), Case(CAR, name).law(MODEL, DT)[0]
        np.testing.assert_array_equal(_rows(a), _rows(b))
        assert np.any(_rows(a)[LATERAL])  # paper A's laws drive the lateral actuators


@pytest.mark.parametrize("name", ["skyhook", "groundhook"])
def test_semiactive_vertical_is_the_vertical_half(name):
    """A semi-active law on the vertical actuators: the same vertical dampers, no lateral command,
    no lateral signal read."""
    a, v = _law(name, "all"), _law(name, "vertical")
    assert not any("_y_" in m or m.startswith("yu_") for m in v.measurements)
    assert v.semi_active == (True,) * 4 + (False,) * 4
    cols = [a.measurements.index(m) for m in v.measurements]
    np.testing.assert_array_equal(v.Dc[:4], a.Dc[:4, cols])
    assert not np.any(v.Dc[LATERAL])


def test_lqr_vertical_is_the_lqr_of_four_actuators():
    """The vertical LQR: four nonzero command rows, a stable loop, and, by optimality, a cost no
    lower than the eight-actuator LQR's (fewer controls cannot do better: trace of the Riccati
    solutions compared, both from control.care on the same cost)."""
    import control

    from chassiskit.ride.control import lqr

    v = _law("lqr", "vertical", design="continuous")
    assert not np.any(_rows(v)[LATERAL]) and np.all(np.any(_rows(v)[:4] != 0, axis=1))
    assert spectral_radius(v, MODEL) < 1.0
    traces = {}
    for acts in ("all", "vertical"):
        A, Bu, Cz, Dz, wz = lqr._fullcar_problem(CAR, 3.0, 0.1, 0.02, acts)
        Q, R, N = lqr._cost(Cz, Dz, wz, 100.0)
        X, _, K = control.care(A, Bu, Q, R, N)
        traces[acts] = float(np.trace(X))
        if acts == "vertical":
            np.testing.assert_allclose(np.asarray(K), lqr.fullcar_gain(CAR, actuators="vertical"), rtol=1e-9, atol=1e-9)
    assert traces["vertical"] > traces["all"]


def test_lqr_sampled_vertical():
    v = _law("lqr", "vertical", design="sampled")
    v = Case(CAR, "lqr", controller_options={"design": "sampled"}, actuators="vertical", latency_s=0.002,
             control_period_s=0.002).law(MODEL, DT)[0]
    assert not np.any(_rows(v)[LATERAL])
    assert spectral_radius(v, MODEL, 0.002) < 1.0


def test_hierarchical_vertical_has_passive_lateral_laws():
    v = _law("hierarchical", "vertical")
    a = _law("hierarchical", "all")
    assert v.info["strategies"] == ("hinf",) * 4 + ("passive",) * 4
    assert not np.any(_rows(v)[LATERAL])
    assert not any("_y_" in m for m in v.measurements)
    assert spectral_radius(v, MODEL) < 1.0
    # the vertical local laws and their allocation are those of the eight-actuator law
    va, vv = a.composed(), v.composed()
    cols = [a.measurements.index(m) for m in v.measurements]
    np.testing.assert_array_equal(vv.Dc[:4], va.Dc[:4, cols])
    with pytest.raises(InputError) as e:
        _law("hierarchical", "vertical", strategy="hinf,hinf,hinf,hinf,skyhook,passive,passive,passive")
    assert e.value.where == "controller_options.strategy" or e.value.where == "strategy"


def test_hinf_vertical_is_verified_on_four_controls():
    from chassiskit.ride.control.registry import hinf_designs

    ((label, G, d),) = hinf_designs("hinf", CAR, {"actuators": "vertical"})
    from chassiskit.ride import sensors

    assert d.controller.noutputs == 4 and d.controller.ninputs == 8  # the vertical velocities alone
    assert _law("hinf", "vertical").measurements == sensors.signals("velocities", lateral=False)
    assert np.isfinite(d.gamma_verified)
    v = _law("hinf", "vertical")
    assert v.info["gamma"] == d.gamma_verified
    assert not np.any(_rows(v)[LATERAL])
    assert spectral_radius(v, MODEL) < 1.0


def test_vertical_run_applies_no_lateral_force():
    spec = road.RoadSpec(road_class="C", lateral_class="A", speed_kmh=60.0, duration_s=1.0, seed=3)
    res, body = run_case(Case(CAR, "lqr", road=spec, actuators="vertical"))
    df = res.to_pandas()
    assert np.all(df[[f"force_y_{i}" for i in range(1, 5)]].to_numpy() == 0.0)
    assert np.max(np.abs(df["force_z_1"].to_numpy())) > 1.0
    assert body["closed_loop_spectral_radius"] < 1.0


def _cli(capsys, *args):
    from chassiskit.cli import main

    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_actuators(capsys, tmp_path, monkeypatch):
    import json

    monkeypatch.setenv("CHASSISKIT_DESIGN_CACHE", str(tmp_path / "cache"))
    code, out, _ = _cli(capsys, "ride", "simulate", "--road-class", "C", "--duration-s", "0.5", "--controller", "skyhook",
                        "--actuators", "vertical", "--json")
    assert code == 0
    body = json.loads(out)
    assert all(body["max_abs"][f"force_y_{i}"] == 0.0 for i in range(1, 5))
    assert body["max_abs"]["force_z_1"] > 0.0
    code, _, err = _cli(capsys, "ride", "simulate", "--road-class", "C", "--duration-s", "0.5", "--controller", "lqr",
                        "--actuators", "lateral")
    assert code == 2 and "--actuators" in err and "all, vertical" in err and len(err.strip().splitlines()) == 1
    code, out, _ = _cli(capsys, "ride", "design", "--controller", "hierarchical", "--actuators", "vertical", "--json")
    assert code == 0
    assert [e["name"] for e in json.loads(out)["controllers"]] == ["quarter_car_vertical"]
    code, out, _ = _cli(capsys, "ride", "export-c", "--controller", "groundhook", "--actuators", "vertical",
                        "--out", str(tmp_path / "c"))
    assert code == 0 and "8 measurements" in out  # four wheel velocities and four extension velocities
    code, out, _ = _cli(capsys, "ride", "export-c", "--controller", "lqg", "--actuators", "vertical", "--sensors", "ecu",
                        "--out", str(tmp_path / "lqg"))
    assert code == 0 and "12 measurements" in out
    assert "body_z_acc_1" in (tmp_path / "lqg" / "README").read_text()
    code, _, err = _cli(capsys, "ride", "export-fmu", "--plant", "--actuators", "vertical", "--out", str(tmp_path / "p.fmu"))
    assert code == 2 and "--actuators" in err


def test_sweep_key_actuators(tmp_path):
    from chassiskit.study.sweep import load_spec

    def spec(text):
        (tmp_path / "spec.toml").write_text(text)
        return load_spec(tmp_path / "spec.toml")

    plain = spec('controller = "lqr"\nduration_s = 1\n').cases()[0]
    both = spec('controller = "lqr"\nduration_s = 1\n[grid]\nactuators = ["all", "vertical"]\n').cases()
    assert [c.to_case().actuators for c in both] == ["all", "vertical"]
    assert both[0].case_id == plain.case_id  # a key added later enters the id only off its default
    assert both[1].case_id != plain.case_id
    with pytest.raises(InputError) as e:
        spec('controller = "lqr"\nactuators = "lateral"\n')
    assert "actuators" in e.value.where and "all, vertical" in str(e.value)
    ecu = spec('controller = "lqg"\nduration_s = 1\nactuators = "vertical"\nsensors = "ecu"\n').cases()[0]
    assert ecu.to_case().sensors == "ecu" and ecu.params["sensors"] == "ecu"
    assert plain.params["sensors"] is None
    with pytest.raises(InputError) as e:
        spec('controller = "lqg"\nsensors = "eccu"\n')
    assert "sensors" in e.value.where
