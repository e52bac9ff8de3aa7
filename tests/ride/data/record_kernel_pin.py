"""How tests/ride/data/kernel_pin.npz (the inputs of tests/ride/test_kernel_pin.py) was made.

    python tests/ride/data/record_kernel_pin.py tests/ride/data/kernel_pin.npz

Builds the laws with the registry and stores them with the roads (a law's road feedforward as its
parameter vector); prints the sha256 of (y, u, saturated) of each run. Re-record only from a tree
whose simulation path is known unchanged; then record_kernel_pin_outputs.py.
"""
import hashlib, json, sys, time
import numpy as np
from chassiskit.vehicle import preset
from chassiskit.ride import fullcar, road
from chassiskit.ride.control.registry import BUILDERS
from chassiskit.ride.law import DiscreteLaw
from chassiskit.ride.simulation import simulate
from chassiskit.ride.batch import simulate_batch

car = preset("wu2014")
model = fullcar.state_space(car)
dt = 0.001
roads = [road.generate(road.RoadSpec(road_class="D", duration_s=0.5, dt_s=dt, seed=s), car.wheelbase) for s in (3, 4)]
laws = {}
for name, opts in [("skyhook", {}), ("lqr", {"control_period_s": 0.002, "latency_s": 0.001}), ("hierarchical", {}), ("hierarchical_paper", {"upper_level": "printed_equations"})]:
    t0 = time.time()
    laws[name] = BUILDERS[name.split("_")[0]](model, car, dt, dict(opts))
    print(name, "built in", time.time() - t0, file=sys.stderr)
    laws[name].info  # noqa
h = lambda *a: hashlib.sha256(b"".join(np.ascontiguousarray(x).tobytes() for x in a)).hexdigest()
out = {}
kw = dict(force_limit=600.0, latency_s=0.002)
for name, law in laws.items():
    for kernel in ("numba", "numpy"):
        r = simulate(model, roads[0], law, kernel=kernel, **kw)
        out[f"single/{name}/{kernel}"] = h(r.y, r.u, r.saturated)
        b = simulate_batch(model, roads, law, kernel=kernel, **kw)
        out[f"batch/{name}/{kernel}"] = [h(x.y, x.u, x.saturated) for x in b]
        out[f"sample/{name}/{kernel}"] = [float(r.y[-1, 0]).hex(), float(r.u[-1, 0]).hex(), int(r.saturated.sum())]
for kernel in ("numba", "numpy"):
    r = simulate(model, roads[0], None, kernel=kernel)
    out[f"single/passive/{kernel}"] = h(r.y, r.u, r.saturated)
# inputs, so the pin does not depend on design code others are editing
np.savez(sys.argv[1], road_t=roads[0].t, road_zr=roads[0].zr, road_yr=roads[0].yr,
         road2_zr=roads[1].zr, road2_yr=roads[1].yr,
         **{f"{n}__{f}": (np.asarray(getattr(l, f)) if getattr(l, f) is not None else np.array([]))
            for n, l in laws.items() for f in ("Ac", "Bc", "Cc", "Dc", "allocation")},
         **{f"{n}__feedforward": (l.feedforward.params if l.feedforward is not None else np.array([])) for n, l in laws.items()},
         **{f"{n}__meta": np.array(json.dumps(dict(name=l.name, measurements=l.measurements, period_s=l.period_s,
             semi_active=l.semi_active, vrel=l.vrel, carry_error=l.carry_error,
             has_ff=l.feedforward is not None, has_alloc=l.allocation is not None))) for n, l in laws.items()})
print(json.dumps(out, indent=1))
