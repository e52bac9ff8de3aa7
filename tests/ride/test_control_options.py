"""The control laws' options dataclasses: documented fields, checks when made, the registry's use of them."""

import dataclasses
import doctest
import inspect

import pytest

from chassiskit.errors import InputError
from chassiskit.ride.control import options, registry


@pytest.mark.parametrize("name", list(options.OPTIONS))
def test_every_field_is_documented_with_unit_and_default(name):
    cls = options.OPTIONS[name]
    doc = inspect.getdoc(cls)
    for f in dataclasses.fields(cls):
        assert f.metadata["doc"] and "unit" in f.metadata, f.name
        assert f.name in doc, f"{name}: {f.name} missing from the docstring"
    assert registry.options_of(name) == set(cls.names())
    assert len(cls.describe()) == len(dataclasses.fields(cls))


def test_the_module_example_runs():
    finder, runner = doctest.DocTestFinder(), doctest.DocTestRunner()
    for t in finder.find(options):
        runner.run(t)
    assert runner.failures == 0 and runner.tries >= 2


def test_the_laws_defaults_are_the_dataclasses():
    from chassiskit.ride.control import centralized, hierarchical, lqr, semiactive

    assert inspect.signature(semiactive.skyhook).parameters["c_sky"].default == options.SkyhookOptions().c_sky == 2500.0
    assert inspect.signature(semiactive.groundhook).parameters["c_ground_y"].default == 200.0
    assert inspect.signature(lqr.fullcar_gain).parameters["acc_weight"].default == options.LqrOptions().acc_weight == 3.0
    sig = inspect.signature(centralized.centralized_plant).parameters
    assert {k: sig[k].default for k in sig if k not in ("car", "actuators", "sensors")} == {  # fields of the run
        k: v for k, v in options.HinfOptions().to_dict().items()
        if k not in ("design", "anti_windup", "tuning", "comfort_weight")}  # the law's, not the plant's
    # tuning and comfort_weight are resolved into the weights before the plant (ride.control.tuning)
    assert inspect.signature(hierarchical.quarter_car_plant).parameters["body_acc_weight"].default == 0.6


def test_checks_name_the_field():
    with pytest.raises(InputError, match="did you mean 'acc_weight'") as e:
        options.LqrOptions.from_mapping({"acc_wieght": 1.0})
    assert e.value.where == "controller_options.acc_wieght"
    for kwargs, where, match in [({"acc_weight": "3"}, "acc_weight", "finite number"),
                                 ({"acc_weight": True}, "acc_weight", "finite number"),
                                 ({"force_scale": 0.0}, "force_scale", "> 0"),
                                 ({"travel_limit": float("inf")}, "travel_limit", "finite"),
                                 ({"design": "fast"}, "design", "auto, sampled, continuous")]:
        with pytest.raises(InputError, match=match) as e:
            options.LqrOptions(**kwargs)
        assert e.value.where == f"controller_options.{where}"
    with pytest.raises(InputError, match="true or false"):
        options.HinfOptions(measure_travel=1)
    with pytest.raises(InputError, match="eight") as e:
        options.HierarchicalOptions(strategy="hinf,lqr")
    assert e.value.where == "controller_options.strategy"
    with pytest.raises(InputError, match="did you mean 'skyhook'"):
        options.HierarchicalOptions(strategy=["skyhok"] * 8)
    with pytest.raises(InputError, match="travel_guard"):
        options.HierarchicalOptions(travel_guard="sometimes")


def test_values_are_normalised_and_changed_lists_only_what_differs():
    o = options.HierarchicalOptions(warp_gain=2, strategy=["lqr"] * 8, pitch_gain=0.5)
    assert o.warp_gain == 2.0 and isinstance(o.warp_gain, float) and o.strategy == ("lqr",) * 8
    assert o.changed() == {"warp_gain": 2.0, "strategy": ("lqr",) * 8}  # pitch_gain at its default: left out
    assert options.LqrOptions(acc_weight=3).changed() == {}  # 3 == 3.0: the same design, the same call
    hash(o)  # frozen and hashable


@pytest.mark.parametrize("cls, name, text, value", [
    (options.LqrOptions, "acc_weight", "10", 10.0), (options.HinfOptions, "measure_travel", "true", True),
    (options.HierarchicalOptions, "warp_gain", "auto", "auto"), (options.HierarchicalOptions, "warp_gain", "2.5", 2.5),
    (options.HierarchicalOptions, "reference_frequency_hz", "none", None),
    (options.HierarchicalOptions, "travel_guard", '{"threshold_m": 0.08}', {"threshold_m": 0.08}),
    (options.HierarchicalOptions, "strategy", "hinf,hinf,hinf,hinf,lqr,lqr,lqr,lqr", "hinf,hinf,hinf,hinf,lqr,lqr,lqr,lqr"),
])
def test_command_line_text_parses_to_the_field_type(cls, name, text, value):
    v = cls.parse(name, text)
    assert v == value and type(v) is type(value)
    cls(**{name: v})  # and is accepted


def test_registry_refuses_an_option_of_another_law_naming_it():
    with pytest.raises(InputError, match="applies to controller hierarchical only"):
        registry.law_options("lqr", {"upper_level": "off"})
    assert registry.law_options("lqr", {"acc_weight": 5, "control_period_s": 0.01, "latency_s": 0.0}).acc_weight == 5.0
    with pytest.raises(InputError, match="not the options of controller 'hinf'"):
        registry.law_options("hinf", options.LqrOptions())


def test_a_case_takes_an_options_object(car):
    from chassiskit.study.case import Case

    case = Case(car, "lqr", controller_options=options.LqrOptions(acc_weight=10.0))
    assert case.controller_options == {"acc_weight": 10.0}
