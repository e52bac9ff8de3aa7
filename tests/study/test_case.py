"""The typed case model (chassiskit.study.case.Case): checks name its fields for a Python caller,
the CLI shows the flags (chassiskit.cli.common.FIELD_FLAGS), defaults live in the model."""

import math

import pytest

from chassiskit.cli.common import FIELD_FLAGS, flag_of
from chassiskit.errors import InputError
from chassiskit.ride.road import RoadSpec
from chassiskit.study.case import Case, run_case
from chassiskit.vehicle import preset


@pytest.fixture(scope="module")
def car():
    return preset("wu2014")


@pytest.mark.parametrize("kwargs, where", [
    ({"control_period_s": -1.0}, "control_period_s"),
    ({"control_period_s": math.nan}, "control_period_s"),
    ({"ecu_cycle_s": 0.0}, "ecu_cycle_s"),
    ({"ecu_cycle_s": 0.002, "control_period_s": 0.01}, "ecu_cycle_s with control_period_s"),
    ({"time_cycle": 1}, "time_cycle"),
    ({"controller": "lqr", "controller_options": {"acc_weight": "high"}}, "controller_options.acc_weight"),
    ({"controller": "lqr", "controller_options": {"tire_limit": 0.0}}, "controller_options.tire_limit"),
    ({"controller": "hierarchical", "controller_options": {"strategy": "hinf,lqr"}}, "controller_options.strategy"),
    ({"controller": "hierarchical", "controller_options": {"upper_level": "top"}}, "controller_options.upper_level"),
    ({"latency_s": -1.0}, "latency_s"),
    ({"force_limit": math.nan}, "force_limit"),
    ({"controller": "pasive"}, "controller"),
    ({"controller": "lqr", "controller_options": {"strategy": "hinf"}}, "controller_options.strategy"),
    ({"controller": "skyhook", "controller_options": {"c_skyy": 1.0}}, "controller_options.c_skyy"),
])
def test_a_python_caller_sees_field_names(car, kwargs, where):
    with pytest.raises(InputError) as e:
        Case(car, **kwargs)
    assert e.value.where == where and "--" not in str(e.value)


@pytest.mark.parametrize("kwargs, where", [
    ({"dt_s": 1.0, "duration_s": 0.5}, "dt_s"), ({"seed": -1}, "seed"), ({"speed_kmh": -5.0}, "speed_kmh"),
    ({"sample_s": 1e-4}, "sample_s"), ({"lateral_class": "Q"}, "lateral_class"), ({"road_class": "Q"}, "road_class"),
])
def test_the_road_part_names_its_fields(kwargs, where):
    with pytest.raises(InputError) as e:
        RoadSpec(**kwargs)
    assert e.value.where == where


def test_the_period_that_is_not_a_multiple_of_the_step_names_the_field(car):
    case = Case(car, "skyhook", road=RoadSpec(duration_s=0.2), control_period_s=0.0015, time_cycle=False)
    with pytest.raises(InputError) as e:
        run_case(case)
    assert e.value.where == "control_period_s"


def test_the_cli_translates_fields_to_flags():
    assert flag_of("control_period_s") == "--control-period-s"
    assert flag_of("ecu_cycle_s with control_period_s") == "--ecu-cycle-s with --control-period-s"
    assert flag_of("controller_options.travel_guard") == "--travel-guard"
    assert flag_of("road_class", {"road_class": "--class"}) == "--class"
    assert flag_of("spec.toml: seed") == "spec.toml: seed" and flag_of(None) is None


def test_every_flag_in_the_table_is_a_flag_of_ride_simulate_or_road_generate():
    import typer.main

    from chassiskit.cli import ride, road

    flags = set()
    for app in (ride.app, road.app):
        cmd = typer.main.get_command(app)  # a one-command app is that command
        for c in (cmd.commands.values() if hasattr(cmd, "commands") else [cmd]):
            for p in c.params:
                flags.update(p.opts)
    assert set(FIELD_FLAGS.values()) <= flags


def test_defaults_are_the_models(car):
    from chassiskit.ride.metrics import DEFAULT_FORCE_LIMIT_N
    from chassiskit.study.sweep import BaseCase

    d = Case.defaults()
    assert d["force_limit"] == DEFAULT_FORCE_LIMIT_N and d["control_period_s"] is None and d["controller"] == "passive"
    base, road = BaseCase(), RoadSpec()
    assert base.force_limit_n == d["force_limit"] and base.latency_s == d["latency_s"]
    assert (base.speed_kmh, base.duration_s, base.dt_s, base.seed) == (road.speed_kmh, road.duration_s, road.dt_s, road.seed)


def test_the_case_is_frozen_and_owns_its_options(car):
    opts = {"c_sky": 1000.0}
    case = Case(car, "skyhook", controller_options=opts)
    opts["c_sky"] = 0.0
    assert case.controller_options == {"c_sky": 1000.0}
    with pytest.raises(AttributeError):
        case.latency_s = 1.0  # type: ignore[misc]
    assert case.law_options(0.004) == {"c_sky": 1000.0, "control_period_s": 0.004, "latency_s": 0.0}


def test_a_law_options_object_of_another_controller_is_refused(car):
    from chassiskit.ride.control.options import LqrOptions

    with pytest.raises(InputError, match="not the options of controller 'hinf'"):
        Case(car, "hinf", controller_options=LqrOptions(acc_weight=10))
    assert Case(car, "lqr", controller_options=LqrOptions(acc_weight=10)).controller_options == {"acc_weight": 10.0}


def test_a_run_whose_metrics_are_doubtful_says_why(car):
    """A 3-row road (std of 3 samples), a period longer than the run, a latency longer than the run:
    the run goes on, with one warning each in the body."""
    import numpy as np

    from chassiskit.ride.road import WheelInput

    t = np.array([0.0, 0.001, 0.002])
    w = WheelInput(t, np.zeros((3, 4)), np.zeros((3, 4)))
    body = run_case(Case(car, "skyhook", wheel_input=w, control_period_s=0.002, latency_s=0.01))[1]
    text = " | ".join(body["warnings"])
    assert "3 samples" in text and "the law acts once" not in text and "no command is ever applied" in text
    w = WheelInput(np.arange(200) * 0.001, np.zeros((200, 4)), np.zeros((200, 4)))
    body = run_case(Case(car, "skyhook", wheel_input=w, control_period_s=0.5))[1]
    assert body["warnings"] == ["the control period 0.5 s is longer than the run (0.199 s): the law acts once"]
    assert "warnings" not in run_case(Case(car, "skyhook", wheel_input=w))[1]
