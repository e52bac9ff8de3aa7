"""What each process of a local sweep imports: the command that plans the cases loads neither numba nor
SciPy nor pandas; the case code a worker runs loads no pydantic (the spec's parsing stays in the command).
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
    """What a worker loads for its tasks (distributed's worker, the case code, its kernels) and what a task
    unpickles (CaseSpec, in chassiskit.study.sweep.cases): not the spec's parsing."""
    got = _loaded("""
        import pickle
        import distributed.worker
        from chassiskit.ride.warmup import compile_kernels
        from chassiskit.study.sweep import execute
        from chassiskit.study.sweep.cases import CaseSpec
        compile_kernels()
        pickle.loads(pickle.dumps(CaseSpec("id", "g", {}, {}, {}, {})))
    """, names=("pydantic", "chassiskit.study.sweep.spec", "chassiskit.study.sweep.run"))
    assert got == []
