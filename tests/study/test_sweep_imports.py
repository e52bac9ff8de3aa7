"""What each process of a local sweep imports (its start-up cost): the command that plans the cases and
writes the results loads neither numba nor SciPy nor pandas; the workers' preload loads no pydantic.
Reference: ``sys.modules`` of a fresh interpreter after exactly those steps."""

import json
import subprocess
import sys
import textwrap

import pytest

from chassiskit.ride.engine import kernels as kernel, prepare as simulate


def _loaded(code: str, names=("numba", "scipy", "pandas", "pydantic", "matplotlib")) -> list[str]:
    code = textwrap.dedent(code) + f"\nimport json, sys\nprint(json.dumps([m for m in {list(names)!r} if m in sys.modules]))\n"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_kernel_names_are_the_kernels():
    assert simulate.KERNEL_NAMES == tuple(kernel.KERNELS)


def test_planning_a_sweep_loads_no_numba_or_scipy(tmp_path):
    """Load and check the spec (every case group made into a Case: vehicle, road, controller checks), the
    results schema and the task plan, as the command does before its cluster starts (0.45 s of imports less
    than when the case code loaded numba and SciPy's FFTs, on the 2-core reference machine)."""
    spec = tmp_path / "s.toml"
    spec.write_text('controller = "skyhook"\nduration_s = 1\n[grid]\nseed = [1, 2]\nspeed_kmh = [40, 80]\n')
    got = _loaded(f"""
        from chassiskit.cli import main  # the command line's own imports
        from chassiskit.study.sweep import load_spec, plan_batches
        from chassiskit.study.sweep.spec import check_cases
        from chassiskit.study.sweep.storage import column_types, results_schema
        spec = load_spec({str(spec)!r}); cases = spec.cases(); check_cases(cases, "s.toml")
        results_schema(column_types(cases)); plan_batches(cases)
    """)
    assert got == ["pydantic"]  # the spec's models


def test_the_workers_case_code_loads_no_pydantic():
    """What the fork server preloads for the workers (distributed's worker, the case code) and what a task
    unpickles (CaseSpec, now in chassiskit.study.sweep.cases): not the spec's parsing."""
    got = _loaded("""
        import pickle
        import distributed.worker
        from chassiskit.ride.warmup import compile_kernels  # what chassiskit.study.worker_preload runs
        from chassiskit.study.sweep import execute
        from chassiskit.study.sweep.cases import CaseSpec
        compile_kernels()
        pickle.loads(pickle.dumps(CaseSpec("id", "g", {}, {}, {}, {})))
    """, names=("pydantic", "chassiskit.study.sweep.spec", "chassiskit.study.sweep.run"))
    assert got == []


def test_a_local_sweep_leaves_pandas_unimported_in_its_own_process(tmp_path):
    """distributed's first use of the forkserver method would import pandas here to name it as a preload
    (0.3 s; kept off by forkserver.keep_preload), and pyarrow's pa.array / read_table would (storage.arrow_array)."""
    pytest.importorskip("distributed")
    from chassiskit.study import forkserver

    if not forkserver.available():
        pytest.skip("no forkserver start method here")
    got = _loaded(f"""
        from chassiskit.study.sweep import parse_spec, run_sweep
        report = run_sweep(parse_spec({{"duration_s": 0.5, "grid": {{"seed": [1, 2, 3]}}}}), {str(tmp_path / "out")!r},
                           workers=1, progress=False)
        assert report.n_ok == 3, report
    """, names=("pandas",))
    assert got == []
