"""Fixtures of the study tests: the reference car, short roads, a small dynamic control law."""

import numpy as np
import pytest

from chassiskit.ride import road
from chassiskit.ride.law import DiscreteLaw
from chassiskit.vehicle import preset


@pytest.fixture(scope="session")
def wu2014():
    """Paper A Table 1 vehicle (the bundled preset)."""
    return preset("wu2014")


@pytest.fixture(scope="session")
def short_roads(wu2014):
    """Five 2 s class-D roads at dt 0.005 s, seeds 1..5 (the test budget's size)."""
    return [road.generate(road.RoadSpec(duration_s=2.0, dt_s=0.005, seed=s), wu2014.wheelbase) for s in range(1, 6)]


@pytest.fixture(scope="session")
def dynamic_law():
    """A stable dynamic law with every kernel feature: 3 controller states, feed-through, semi-active
    actuators 1-2 (sign rule on their own extension velocity), updated every 2 steps of 0.005 s.

    The gains are arbitrary (seeded); large enough that the 300 N limit clips most commands.
    """
    rng = np.random.default_rng(20141204)
    meas = ("susp_vel_1", "susp_vel_2", "susp_vel_3", "susp_vel_4", "zc_dot")
    Ac = np.diag([0.9, 0.5, 0.1])
    Bc = rng.normal(size=(3, len(meas)))
    Cc = 100.0 * rng.normal(size=(8, 3))
    Dc = np.zeros((8, len(meas)))
    Dc[np.arange(4), np.arange(4)] = 1500.0
    semi = (True, True) + (False,) * 6
    vrel = ("susp_vel_1", "susp_vel_2") + (None,) * 6
    return DiscreteLaw("dyn", meas, Ac, Bc, Cc, Dc, period_s=0.01, semi_active=semi, vrel=vrel)


@pytest.fixture(scope="session")
def upper_level_law(wu2014, dynamic_law):
    """The dynamic law plus paper A's upper level: road feedforward (prediction 0.05 s) and carried errors."""
    from dataclasses import replace

    from chassiskit.ride.control.printed_upper_level import feedforward

    return replace(dynamic_law, name="dyn+ff", feedforward=feedforward(wu2014, 0.05, 1.0), carry_error=True)
