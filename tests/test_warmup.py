"""chassiskit.ride.warmup (run by make's install step) compiles what a run and a sweep would compile."""

from chassiskit.ride import moments, road, warmup
from chassiskit.ride.engine import kernels
from chassiskit.study.sweep import load_spec
from chassiskit.study.sweep.execute import run_cases


def _signatures():
    dispatchers = [kernels.KERNELS["numba"], kernels.BATCH_KERNELS["numba"], moments.moments, road._periodic_interp_compiled()]
    return [sorted(map(str, d.signatures)) for d in dispatchers]


def test_warmup_leaves_nothing_for_a_run_or_a_sweep_to_compile(tmp_path):
    warmup.compile_kernels()
    before = _signatures()
    spec = tmp_path / "s.toml"
    spec.write_text('controller = "skyhook"\nduration_s = 0.3\n[grid]\nseed = [1, 2, 3]\n')
    rows = run_cases(load_spec(spec).cases())  # one batch of 3: the single-run path, then the batched kernel
    assert [r["status"] for r in rows] == ["ok"] * 3 and sum(r["batched"] for r in rows) == 2
    assert _signatures() == before


def test_single_run_warmup_leaves_nothing_for_a_single_run_to_compile():
    """What `make demo` installs: the single-run paths only; a single run with a law and its metrics then
    compile nothing (the batched kernel is compiled by `make test`'s install or by the first sweep)."""
    from chassiskit.ride import fullcar
    from chassiskit.ride.control import semiactive
    from chassiskit.ride.simulation import simulate
    from chassiskit.vehicle import preset

    warmup.compile_kernels(batch=False)
    single = lambda: [s for i, s in enumerate(_signatures()) if i != 1]  # all but the batched kernel
    before = single()
    car = preset("wu2014")
    w = road.generate(road.RoadSpec(duration_s=0.3, seed=7), car.wheelbase)
    run = simulate(fullcar.state_space(car), w, semiactive.skyhook(w.dt))
    run.metrics()
    run.metrics(drop_s=0.1)
    assert single() == before
