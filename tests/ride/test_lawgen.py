"""The generated law (what control_cycle_ns times) against the simulation kernel's law cycle: the same commands, bit for bit."""

import numpy as np
import pytest

import numba

from chassiskit.ride import fullcar
from chassiskit.ride.codegen import lawgen
from chassiskit.ride.engine import kernels
from chassiskit.ride.control import centralized, hierarchical, semiactive
from chassiskit.ride.engine.prepare import law_arrays

LAWS = {
    "hierarchical": lambda car: hierarchical.law(car, 0.001),
    "hierarchical, lateral skyhook": lambda car: hierarchical.law(car, 0.001, strategy="hinf,hinf,hinf,hinf,skyhook,skyhook,skyhook,skyhook"),
    "hierarchical, paper's upper level": lambda car: hierarchical.law(car, 0.001, upper_level="printed_equations"),
    "hierarchical, reference body": lambda car: hierarchical.law(car, 0.001, upper_level="reference"),
    "centralized": lambda car: centralized.law(car, 0.001),
    "skyhook": lambda car: semiactive.skyhook(0.001),
}


#: The engine's law cycle compiled on its own (inside the kernels it is inlined).
law_cycle_compiled = numba.njit(kernels.law_cycle)


@pytest.mark.parametrize("name", list(LAWS))
def test_generated_law_equals_the_kernel(car, name, rng):
    law = LAWS[name](car)
    model = fullcar.state_space(car)
    la = law_arrays(model, law, law.period_s, np.zeros((model.A.shape[0], 8)))
    mod, g = lawgen.law_module(law)
    nc, nm, nu = law.Ac.shape[0], la["CmT"].shape[1], 8
    u_max = np.full(nu, 300.0)  # low enough to clip: the carry and the limit are exercised
    ws = lambda n: np.zeros(n)
    k = dict(xc=ws(nc), o=ws(nu + nc), t=ws(la["B"][1].size + 1), w=ws(la["B"][1].size + nc + nm), t8=ws(nu),
             cmd=ws(nu), ff=ws(nu), err=ws(nu), out=ws(nu))
    gsv = dict(xc=ws(nc), o=ws(nu + nc), t=ws(nu + nc), t8=ws(nu), cmd=ws(nu), ff=ws(nu), err=ws(nu), out=ws(nu))
    ffP = np.zeros(1) if law.feedforward is None else law.feedforward.params
    clipped = 0
    for _ in range(300):
        meas = rng.normal(size=nm) * rng.choice([1e-3, 1e-1])
        wk = rng.normal(size=8) * 1e-2
        FF = np.zeros((0, nu)) if law.feedforward is None else law.feedforward.forces(wk[None])
        s1 = law_cycle_compiled(k["xc"], meas, k["t"], k["w"], k["o"], k["t8"], k["cmd"], FF, 0, k["err"], k["out"],
                                la["B"], la["TT"], u_max, la["passive_mask"], la["vrel_index"],
                                la["carry_error"], la["guard_index"], la["guard_par"], la["AwT"])
        s2 = mod.cycle(wk, gsv["xc"], meas, gsv["o"], gsv["t"], gsv["t8"], gsv["cmd"], gsv["ff"], gsv["err"], gsv["out"],
                       u_max, la["passive_mask"], la["vrel_index"], ffP, la["carry_error"], mod.DIMS)
        assert s1 == s2
        np.testing.assert_array_equal(gsv["out"], k["out"])
        np.testing.assert_array_equal(gsv["xc"], k["xc"])
        clipped += s1
    assert clipped > 0 and np.any(k["out"] != 0)


def test_generated_module_is_cached_by_its_text(car, tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    law = semiactive.skyhook(0.002, c_sky=1234.5)
    mod, _ = lawgen.law_module(law)
    files = list((tmp_path / "chassiskit" / "laws").glob("law_*.py"))
    assert len(files) == 1 and files[0].read_text() == lawgen.law_source(law)
    assert lawgen.law_module(law)[0] is mod  # loaded once per process


def test_a_generated_law_names_the_sources_it_calls_into(car):
    """numba's cache of the generated file checks no other file: the text names the digests of the kernels'
    file and of the feedforward's, so an edit of either makes a new generated file."""
    from chassiskit.ride.control import printed_upper_level

    law = hierarchical.law(car, 0.001, strategy="passive", upper_level="printed_equations")
    text = lawgen.law_source(law)
    assert lawgen.kernel_digest() in text and lawgen.source_digest(printed_upper_level.upper_level) in text
    assert lawgen.source_digest(printed_upper_level.upper_level) not in lawgen.law_source(semiactive.skyhook(0.001))
