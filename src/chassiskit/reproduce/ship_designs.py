"""Regenerate the designs shipped with chassiskit (``make designs``, or
``python -m chassiskit.reproduce.ship_designs`` in a source checkout): every H-infinity design
``chassiskit reproduce`` makes, synthesized afresh with this code and verified, and a record of
each design whose synthesis fails, written into :data:`chassiskit.study.design_cache.SHIPPED_DIR`
(replacing what is there).

Run it after any change to the code a design key covers (the modules of
``design_cache._SOURCE_MODULES``, the version, the presets): until then the shipped files no
longer match any key and every design is synthesized again on first use.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from pathlib import Path


def regenerate(target=None) -> dict:
    """Synthesize every design of the reproduction into a fresh folder, then move them into
    ``target`` (default :data:`~chassiskit.study.design_cache.SHIPPED_DIR`) in one rename.

    Returns
    -------
    dict
        ``designs`` and ``failures`` (how many of each were written) and ``seconds``.
    """
    from ..study.design_cache import FORMAT, SHIPPED_DIR, DesignCache
    from .settings import Settings
    from .wu2014.runs import run_paper_a

    target = Path(target) if target is not None else SHIPPED_DIR
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="chassiskit-designs-") as tmp:
        cache = DesignCache(tmp, shipped=False)
        # the quick settings make the same designs as the full run: a design depends on the car,
        # the period, the latency and the options, not on the road's length or seed
        run_paper_a(Settings.for_mode(True), designs=cache)
        staging = target.with_name(f".{target.name}.new")
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir(parents=True)
        files = sorted(Path(tmp).glob("*.npz"))
        for f in files:
            shutil.copyfile(f, staging / f.name)
        for key, error in sorted(cache.failures.items()):
            (staging / f"{key}.failed.json").write_text(json.dumps({"format": FORMAT, "key": key, "error": error},
                                                                   indent=1) + "\n")
        old = target.with_name(f".{target.name}.old")
        shutil.rmtree(old, ignore_errors=True)
        if target.exists():
            os.replace(target, old)
        os.replace(staging, target)
        shutil.rmtree(old, ignore_errors=True)
    return {"designs": len(files), "failures": len(cache.failures), "seconds": time.perf_counter() - t0}


if __name__ == "__main__":
    from ..threads import limit_blas_threads

    limit_blas_threads()  # before NumPy loads its BLAS
    r = regenerate()
    from ..study.design_cache import SHIPPED_DIR

    print(f"chassiskit: {r['designs']} designs and {r['failures']} failure records written to {SHIPPED_DIR} "
          f"({r['seconds']:.0f} s)")
