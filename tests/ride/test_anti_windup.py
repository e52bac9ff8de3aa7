"""Anti-windup (:attr:`chassiskit.ride.law.DiscreteLaw.anti_windup`, :mod:`chassiskit.ride.control.anti_windup`).

The acceptance run: wu2014, a 0.1 m raised-cosine bump 2 m long under both wheels of each axle at
36 km/h (the rear ``wheelbase / v`` later), then a flat road; the force limit holds the command for
about 0.2 s in total (LQG 150 N, the centralized H-infinity law 300 N). Measured after the last
clipped step: the largest command difference to the same law without a limit, over the actuators,
relative to that run's peak command. Numbers measured at 1 ms (the tests hold them with margin):

================================  =================  ======================  ===================
law                               anti-windup        difference +0.5 s       first below 1 %
================================  =================  ======================  ===================
lqg (vertical actuators)          on / off           0.33 % / 3.1 %          +0.27 s / never (4 s)
hinf, ecu, 10 Hz actuator         on / off           1.9 % / 6.0 %           neither within 4 s
hinf (velocities)                 on / off           0.23 % / 0.38 %         +0.24 s / +0.21 s
================================  =================  ======================  ===================

The LQG's estimate stays the car's; without anti-windup it keeps an offset the filter's slow road
states take seconds to lose. The centralized law on the ECU sensors has a loop gain of 0.99 at zero
frequency: after the bump the car itself returns slowly, with or without the limit, so what remains is
the plant's own response, a third of it with anti-windup. The velocity-feedback law holds no memory
worth the name (its states follow the velocities within a few milliseconds): anti-windup changes little.
"""

from dataclasses import replace

import numpy as np
import pytest

from chassiskit.ride import fullcar
from chassiskit.ride.batch import simulate_batch
from chassiskit.ride.control import anti_windup
from chassiskit.ride.road import WheelInput
from chassiskit.ride.simulation import simulate
from chassiskit.study.case import build_law
from chassiskit.vehicle import preset

DT = 0.001
HUGE = 1e9  # [N]: nothing limits


def bump_road(car, duration_s=3.0, height=0.1, length=2.0, speed=10.0, t0=0.3):
    t = np.arange(int(round(duration_s / DT))) * DT

    def bump(start):
        x = (t - start) * speed
        return np.where((x > 0) & (x < length), 0.5 * height * (1 - np.cos(2 * np.pi * x / length)), 0.0)

    zr = np.zeros((t.size, 4))
    zr[:, 0] = zr[:, 1] = bump(t0)
    zr[:, 2] = zr[:, 3] = bump(t0 + car.wheelbase / speed)
    return WheelInput(t, zr, np.zeros_like(zr))


def law_of(name, car, model, **options):
    return build_law(name, model, car, DT, {"control_period_s": DT, "latency_s": 0.0, **options})


def recovery(model, road, law, law_free, limit):
    """(difference 0.5 s and 1 s after the last clipped step, time after it at which the difference stays below
    1 % [s], clipped steps in the last second, clipped steps): the command difference to ``law_free`` run
    without a limit, relative to that run's peak command."""
    free = simulate(model, road, law_free, force_limit=HUGE)
    r = simulate(model, road, law, force_limit=limit)
    sat = np.flatnonzero(r.saturated)
    end = int(sat[-1])
    d = np.max(np.abs(r.u - free.u), axis=1) / np.max(np.abs(free.u))
    above = np.flatnonzero(d > 0.01)
    settle = (above[-1] + 1 - end) * DT if above.size and above[-1] < d.size - 1 else np.inf
    return d[end + 500], d[min(end + 1000, d.size - 1)], settle, int(r.saturated[-1000:].sum()), sat.size


@pytest.fixture(scope="module")
def setting():
    car = preset("wu2014")
    return car, fullcar.state_space(car), bump_road(car)


def test_nothing_limits_it_identical_to_no_anti_windup(setting):
    """With the limit out of reach ``f - c`` is exactly 0: forces and outputs equal to the bit."""
    car, model, road = setting
    on, off = law_of("lqg", car, model, actuators="vertical"), law_of("lqg", car, model, actuators="vertical",
                                                                       anti_windup=False)
    assert on.anti_windup is not None and off.anti_windup is None
    a, b = simulate(model, road, on, force_limit=HUGE), simulate(model, road, off, force_limit=HUGE)
    assert np.array_equal(a.u, b.u) and np.array_equal(a.y, b.y)


def test_lqg_returns_to_its_unsaturated_response(setting):
    car, model, road = setting
    free = law_of("lqg", car, model, actuators="vertical", anti_windup=False)
    on = recovery(model, road, law_of("lqg", car, model, actuators="vertical"), free, 150.0)
    off = recovery(model, road, free, free, 150.0)
    assert 150 <= on[4] <= 600  # the limit holds the command for 0.15-0.6 s of the run (measured 0.54 s)
    assert on[2] <= 0.4 and on[0] < 0.01 and on[1] < 0.005  # measured +0.27 s, 0.33 %, 0.08 %
    assert off[2] > 1.0 and off[1] > 0.02  # measured: never within the run, 3.1 % still at +1 s
    assert on[3] == 0  # no limit cycle: nothing clips in the last second


def test_hinf_on_ecu_sensors_returns_closer(setting):
    car = replace(setting[0], actuator_bandwidth_hz=10.0)
    model = fullcar.state_space(car)
    opts = dict(actuators="vertical", sensors="ecu")
    on_law, free = law_of("hinf", car, model, **opts), law_of("hinf", car, model, anti_windup=False, **opts)
    assert on_law.info["anti_windup"].startswith("model recovery") and on_law.info["anti_windup_radius"] < 1.0
    on = recovery(model, setting[2], on_law, free, 300.0)
    off = recovery(model, setting[2], free, free, 300.0)
    assert on[0] < 0.5 * off[0] and on[1] < 0.5 * off[1]  # measured 1.9 % / 6.0 % at +0.5 s, 1.7 % / 6.3 % at +1 s
    assert on[3] == 0 and on[4] <= 1.1 * off[4]  # no limit cycle; not held at the limit longer


@pytest.mark.parametrize("name, options", [("lqg", {"actuators": "vertical"}), ("hinf", {}), ("hierarchical", {}),
                                           ("hierarchical", {"upper_level": "reference"})])
def test_the_saturated_law_is_stable(setting, name, options):
    car, model, _ = setting
    law = law_of(name, car, model, **options)
    assert law.anti_windup is not None and law.anti_windup.shape == (law.Ac.shape[0], 8)
    assert anti_windup.saturated_radius(law) < 1.0 and law.info["anti_windup_radius"] < 1.0
    assert law_of(name, car, model, anti_windup=False, **options).anti_windup is None


def test_lqg_gain_is_the_filters_input_map(setting):
    """``Aw = [Gamma; I]``: while the limit holds, the saturated law's dynamics are the filter's error
    dynamics ``Phi (I - M C)`` and zeros (the stored command), so its radius is the estimator's."""
    car, model, _ = setting
    law = law_of("lqg", car, model, actuators="vertical")
    assert law.info["anti_windup_radius"] == pytest.approx(law.info["estimator_spectral_radius"], rel=1e-9)
    assert np.all(law.anti_windup[:, 4:] == 0.0)  # the lateral commands are not driven


@pytest.mark.parametrize("kernel", ["numba", "numpy"])
@pytest.mark.parametrize("bandwidth", [None, 10.0])
def test_every_kernel_runs_it_alike(setting, kernel, bandwidth):
    """Single and batched, linear car and the car with an actuator lag (the nonlinear kernels), compiled
    and NumPy twin: the batch equals the single run bit for bit, the twin the compiled kernel to 1e-9 of
    the peak force (rounding of another order of sums), with the anti-windup acting."""
    car = replace(setting[0], actuator_bandwidth_hz=bandwidth)
    model = fullcar.state_space(car)
    road = bump_road(car, duration_s=1.2)
    law = law_of("lqg", car, model, actuators="vertical")
    single = simulate(model, road, law, force_limit=150.0, kernel=kernel)
    (batched,) = simulate_batch(model, [road], law, force_limit=150.0, kernel=kernel)
    assert single.saturated.sum() > 100
    np.testing.assert_array_equal(batched.u, single.u)
    if kernel == "numpy":
        ref = simulate(model, road, law, force_limit=150.0)
        np.testing.assert_allclose(single.u, ref.u, rtol=0, atol=1e-9 * np.max(np.abs(ref.u)))
    without = simulate(model, road, replace(law, anti_windup=None), force_limit=150.0, kernel=kernel)
    assert np.max(np.abs(without.u - single.u)) > 1.0  # [N]: the back-calculation acts in this run


def test_the_option_is_the_laws_not_the_designs(setting):
    """``anti_windup`` changes the law only: the H-infinity design behind it is the same (``ride design``)."""
    from chassiskit.ride.control.registry import hinf_designs

    car = setting[0]
    ((_, _, on),), ((_, _, off),) = hinf_designs("hinf", car), hinf_designs("hinf", car, {"anti_windup": False})
    assert on.gamma_verified == off.gamma_verified


def test_tuned_lqr_runs_its_own_states_on_the_force_applied():
    """The car-tuned LQR on the sedan (10 Hz actuators) keeps states of its own (the forces behind the
    lag, the cost's weighting filters), propagated by its design model: ``Aw`` is that model's input map,
    so while the limit holds every command the law's own dynamics are the model's open loop (the lag and
    the filters: stable). Measured 1 s after the last clipped step, the command difference to the
    unlimited law at 300 / 500 / 800 N: 0.24 / 0.05 / 0.22 % with anti-windup, 0.40 / 0.26 / 0.32 %
    without (at +0.5 s: 1.9 / 0.75 / 1.2 % against 0.80 / 2.2 / 2.2 %)."""
    car = preset("sedan")
    model = fullcar.state_space(car)
    road = bump_road(car)
    opts = dict(actuators="vertical")
    on_law, free = law_of("lqr", car, model, **opts), law_of("lqr", car, model, anti_windup=False, **opts)
    assert on_law.info["tuning"] == "car" and on_law.Ac.shape[0] > 0 and free.anti_windup is None
    assert on_law.info["anti_windup"].startswith("observer") and on_law.info["anti_windup_radius"] < 1.0
    assert np.all(on_law.anti_windup[:, 4:] == 0.0)
    for limit in (300.0, 500.0, 800.0):
        on = recovery(model, road, on_law, free, limit)
        off = recovery(model, road, free, free, limit)
        assert on[4] >= 400 and on[4] <= 1.05 * off[4]  # the limit acts (clipped steps), not held longer
        assert on[3] == 0 and on[1] < 0.005 and on[1] < off[1]  # no limit cycle; closer at +1 s
