"""The first run on a fresh machine: ``make demo`` on a new clone with an empty home folder.

    .venv/bin/python benchmarks/bench_first_run.py [--repo .]

A new clone of ``--repo`` (its committed HEAD) in a temporary folder, with ``HOME`` and
``XDG_CACHE_HOME`` pointing at an empty folder: no pip cache (every package downloaded), no numba
cache, no design cache. Times, as a whole: ``make demo`` (install, warm-up and ``chassiskit reproduce``),
then, in the same clone, ``chassiskit reproduce`` again with an empty design cache (the law code and
the kernels now compiled). The contender is the time asked of a first run (180 s for ``make demo``,
60 s for ``reproduce`` with an empty design cache): *ratio* above 1 is inside it. One round each (a
first run happens once); run it on an idle machine.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from table import record, row

DEMO_TARGET_S = 180.0
REPRODUCE_TARGET_S = 60.0


def timed(cmd: list[str], cwd: Path, env: dict) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=cwd, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repo", default=str(Path(__file__).resolve().parents[1]))
    a = ap.parse_args()
    root = Path(tempfile.mkdtemp(prefix="chassiskit-first-run-"))
    try:
        subprocess.run(["git", "clone", "-q", a.repo, str(root / "clone")], check=True)
        home = root / "home"
        home.mkdir()
        env = {k: v for k, v in os.environ.items() if not k.startswith(("PIP_", "VIRTUAL_ENV", "CHASSISKIT_"))}
        env.update(HOME=str(home), XDG_CACHE_HOME=str(home / ".cache"))
        load = os.getloadavg()[0]
        demo = timed(["make", "demo"], root / "clone", env)
        shutil.rmtree(home / ".cache" / "chassiskit" / "designs", ignore_errors=True)
        rep = timed([str(root / "clone" / ".venv" / "bin" / "chassiskit"), "reproduce", "--out", str(root / "out2")],
                    root / "clone", env)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    print(f"fresh clone, empty HOME (load {load:.1f} at the start): make demo {demo:.0f} s (asked: "
          f"{DEMO_TARGET_S:.0f} s); reproduce with an empty design cache {rep:.0f} s (asked: {REPRODUCE_TARGET_S:.0f} s)")
    record(__file__, [
        row("make demo on a fresh clone, empty HOME (downloads, install, warm-up, reproduce)", f"{demo:.0f} s",
            f"the time asked {DEMO_TARGET_S:.0f} s", DEMO_TARGET_S / demo),
        row("chassiskit reproduce, empty design cache (after make demo)", f"{rep:.0f} s",
            f"the time asked {REPRODUCE_TARGET_S:.0f} s", REPRODUCE_TARGET_S / rep),
    ])


if __name__ == "__main__":
    main()
