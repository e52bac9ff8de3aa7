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


def _law_arrays(law):
    return [np.asarray(getattr(law, name)) for name in ("Ac", "Bc", "Cc", "Dc")]


def test_shipped_designs_are_reverified_and_a_failing_one_is_synthesized_again(car, tmp_path):
    """Designs in the shipped folder are loaded and re-verified (nothing written to the cache folder);
    one corrupted on purpose (controller output matrix doubled, or the file cut short) is rejected,
    left in place, synthesized again and stored in the cache folder, and the law and its run's
    numbers are those of a fresh synthesis."""
    import shutil

    from chassiskit.ride import road
    from chassiskit.study.case import run_case

    model = fullcar.state_space(car)
    made = dc.DesignCache(tmp_path / "made", shipped=False)
    law0 = Case(car, "hierarchical", designs=made, time_cycle=False).law(model, DT)[0]
    assert made.stats.misses == 2
    shipped = tmp_path / "shipped"
    shutil.copytree(tmp_path / "made", shipped)

    user = dc.DesignCache(tmp_path / "user", shipped=shipped)
    law1 = Case(car, "hierarchical", designs=user, time_cycle=False).law(model, DT)[0]
    assert (user.stats.hits, user.stats.shipped, user.stats.misses, user.stats.rejected) == (2, 2, 0, 0)
    assert not (tmp_path / "user").exists()
    for a, b in zip(_law_arrays(law1), _law_arrays(law0)):
        np.testing.assert_array_equal(a, b)

    spec = road.RoadSpec(road_class="D", lateral_class="A", duration_s=1.0, seed=3)
    clean = run_case(Case(car, "hierarchical", road=spec, designs=made, time_cycle=False))[1]
    victims = sorted(shipped.glob("*.npz"))
    with np.load(victims[0]) as z:
        arrays = {k: np.array(z[k]) for k in z.files}
    arrays["C"] = 2.0 * arrays["C"]
    np.savez(victims[0], **arrays)
    victims[1].write_bytes(victims[1].read_bytes()[:200])
    again = dc.DesignCache(tmp_path / "again", shipped=shipped)
    law2 = Case(car, "hierarchical", designs=again, time_cycle=False).law(model, DT)[0]
    assert (again.stats.rejected, again.stats.misses, again.stats.shipped) == (2, 2, 0)
    assert all(v.exists() for v in victims)  # the shipped folder is never written
    assert len(list((tmp_path / "again").glob("*.npz"))) == 2  # made again, stored in the cache folder
    for a, b in zip(_law_arrays(law2), _law_arrays(law0)):
        np.testing.assert_array_equal(a, b)
    body = run_case(Case(car, "hierarchical", road=spec, designs=again, time_cycle=False))[1]
    assert body["std"] == clean["std"] and body["rms"] == clean["rms"]


def test_a_failure_recorded_in_the_shipped_folder_is_raised_at_once(tmp_path):
    """A ``<key>.failed.json`` of the shipped folder stands for a synthesis that fails: the wrapped
    function raises SynthesisError with its text without synthesizing; a record for another key, of
    another layout, or in the cache folder is ignored; a failure in this process is not attempted twice."""
    import json

    import pytest

    from chassiskit.errors import SynthesisError

    calls = []

    def synthesize(x):
        calls.append(x)
        raise SynthesisError(f"no design for {x}")

    shipped = tmp_path / "shipped"
    shipped.mkdir()
    cache = dc.DesignCache(tmp_path / "user", shipped=shipped)
    fn = cache.wrap("toy", synthesize, lambda x: type("P", (), {"A": [[x]], "B": [[0.0]], "C": [[0.0]], "D": [[0.0]]}))
    k1 = cache.key("toy", (1.0,), {}, type("P", (), {"A": [[1.0]], "B": [[0.0]], "C": [[0.0]], "D": [[0.0]]}))
    (shipped / f"{k1}.failed.json").write_text(json.dumps({"format": dc.FORMAT, "key": k1, "error": "recorded"}))
    with pytest.raises(SynthesisError, match="^recorded$"):
        fn(1.0)
    assert calls == [] and cache.stats.known_failures == 1
    for x in (2.0, 2.0):  # no record: synthesized once, then the same failure at once
        with pytest.raises(SynthesisError, match="no design for 2.0"):
            fn(x)
    assert calls == [2.0] and cache.stats.known_failures == 2 and cache.stats.misses == 1
    k3 = cache.key("toy", (3.0,), {}, type("P", (), {"A": [[3.0]], "B": [[0.0]], "C": [[0.0]], "D": [[0.0]]}))
    (shipped / f"{k3}.failed.json").write_text(json.dumps({"format": dc.FORMAT + 1, "key": k3, "error": "old"}))
    (tmp_path / "user").mkdir()
    (tmp_path / "user" / f"{k3}.failed.json").write_text(json.dumps({"format": dc.FORMAT, "key": k3, "error": "planted"}))
    with pytest.raises(SynthesisError, match="no design for 3.0"):
        fn(3.0)
    assert calls == [2.0, 3.0]


def test_the_shipped_designs_are_this_codes(car, tmp_path):
    """The shipped folder holds the centralized design of the wu2014 preset under this code's key and it
    passes re-verification. Failing here means the design code changed since `make designs` last ran:
    run it (every design is otherwise synthesized again on a first `chassiskit reproduce`)."""
    cache = dc.DesignCache(tmp_path, shipped=dc.SHIPPED_DIR)
    key = cache.centralized_key(car)
    assert cache.has_shipped(key), "the shipped designs are stale: run `make designs`"
    cache.centralized(car)
    assert (cache.stats.hits, cache.stats.shipped, cache.stats.misses) == (1, 1, 0)
