"""The design provider seam: laws take their H-infinity designs from ``designs=``, and no module
function is replaced to route them (chassiskit.ride.control.design_source, study.design_cache)."""

from __future__ import annotations

import numpy as np

from chassiskit.ride import fullcar
from chassiskit.ride.control import centralized, hierarchical
from chassiskit.ride.control.registry import BUILDERS
from chassiskit.study import design_cache as dc
from chassiskit.study.case import Case

DT = 0.001
_FUNCTIONS = [(centralized, "design_timed"), (centralized, "sampled_design_timed"),
              (hierarchical, "quarter_car_design_timed"), (hierarchical, "quarter_car_sampled_design_timed")]


def _ids():
    return [id(getattr(m, n)) for m, n in _FUNCTIONS]


def _calls():
    """How often each in-process design function was called (hits + misses of its lru_cache)."""
    return [getattr(m, n).cache_info().hits + getattr(m, n).cache_info().misses for m, n in _FUNCTIONS]


class Recording:
    """A provider that synthesizes without the module functions (their uncached ``__wrapped__``)."""

    def __init__(self):
        self.calls: list[tuple] = []
        self._made: dict = {}

    def quarter_car(self, qc, *args):
        self.calls.append(("quarter_car", qc, args))
        key = (qc, args)
        if key not in self._made:
            self._made[key] = hierarchical.quarter_car_design_timed.__wrapped__(qc, *args)
        return self._made[key]

    def quarter_car_sampled(self, qc, period_s, latency_s=0.0, *args):
        raise AssertionError("not asked for a continuous design")

    def centralized(self, car, **options):
        raise AssertionError("not asked for by the hierarchical law")

    centralized_sampled = centralized


def test_a_law_built_with_a_provider_asks_it_and_not_the_module_functions(car):
    model = fullcar.state_space(car)
    ids, calls = _ids(), _calls()
    rec = Recording()
    law = BUILDERS["hierarchical"](model, car, DT, {"designs": rec, "design": "continuous"})
    assert {c[1].direction for c in rec.calls} == {"z", "y"}  # the two robust designs, one per direction
    assert len(rec.calls) >= 8  # one per local controller (and the yaw-gain choice)
    assert _calls() == calls, "a module design function was called"
    assert _ids() == ids, "a module function was replaced"
    # the same law as with the default (in-process) designs
    default = BUILDERS["hierarchical"](model, car, DT, {"design": "continuous"})
    for name in ("Ac", "Bc", "Cc", "Dc"):
        np.testing.assert_array_equal(getattr(law, name), getattr(default, name))


def test_design_cache_as_the_case_provider_stores_then_loads_the_same_law(car, tmp_path):
    model = fullcar.state_space(car)
    ids = _ids()
    first = dc.DesignCache(tmp_path)
    law1 = Case(car, "hierarchical", designs=first, time_cycle=False).law(model, DT)[0]
    assert first.stats.misses == 2 and len(list(tmp_path.glob("*.npz"))) == 2
    again = dc.DesignCache(tmp_path)
    law2 = Case(car, "hierarchical", designs=again, time_cycle=False).law(model, DT)[0]
    assert again.stats.hits == 2 and again.stats.misses == 0
    plain = Case(car, "hierarchical", time_cycle=False).law(model, DT)[0]
    for name in ("Ac", "Bc", "Cc", "Dc"):
        np.testing.assert_array_equal(getattr(law2, name), getattr(law1, name))
        np.testing.assert_array_equal(getattr(law1, name), getattr(plain, name))
    assert _ids() == ids
    # the provider is not part of what the case is
    assert Case(car, "hierarchical", designs=first) == Case(car, "hierarchical")


def test_entries_planted_as_links_or_fifos_are_replaced_never_followed(tmp_path):
    """A cache entry linked to a file (or to /dev/stdout) is not written through, and a FIFO at an entry's
    name is neither waited on when read nor when written: both are replaced by the new entry."""
    import os
    import signal

    import numpy as np

    from chassiskit.study.design_cache import DesignCache

    cache = DesignCache(tmp_path / "cache")
    (tmp_path / "cache").mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    os.symlink(victim, cache.path("linked"))
    os.mkfifo(cache.path("fifo"))
    signal.signal(signal.SIGALRM, lambda *a: (_ for _ in ()).throw(TimeoutError("waited on a FIFO")))
    signal.alarm(10)
    try:
        ok = lambda z, meta: float(z["A"][0])  # noqa: E731  (a 'verification' that accepts what it reads)
        for key in ("linked", "fifo"):
            assert not cache.has(key) and cache._load(key, ok) is None
            cache._write(key, {"A": np.array([1.5]), "meta": np.array('{"synthesis_s": 0.25}')})
            p = cache.path(key)
            assert p.is_file() and not p.is_symlink() and cache.has(key)
            assert cache._load(key, ok) == (1.5, 0.25)
    finally:
        signal.alarm(0)
    assert victim.read_text() == "precious\n"
