"""Record this machine's pins for tests/ride/test_kernel_pin.py: the sha256 of every run into
kernel_pin_machines.json under :func:`machine`'s fingerprint and, with ``--outputs``, the single runs'
outputs into kernel_pin_outputs.npz (the to-rounding reference of every machine).

    python tests/ride/data/record_kernel_pin_machine.py [--outputs]

Run it only from a tree whose simulation path is known unchanged (the set for znver2/Haswell: commit
6b947b9, on 2026-12-22), never to make a refactor pass: the inputs (laws, roads) are
kernel_pin.npz's, written at 773d7c6 by record_kernel_pin.py.
"""
import datetime
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
spec = importlib.util.spec_from_file_location("test_kernel_pin", HERE.parent / "test_kernel_pin.py")
pin = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pin)

import chassiskit  # noqa: E402  (the tree that runs: PYTHONPATH may name another checkout's src)

setup = pin.inputs()
here = pin.machine()
src = Path(chassiskit.__file__).parent
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=src).stdout.strip()
dirty = subprocess.run(["git", "status", "--porcelain", "--", "."], capture_output=True, text=True, cwd=src).stdout.strip()
pins, outputs = {}, {}
for name, kernel in pin.CASES:
    single, batched = pin.runs(*setup, name, kernel)
    entry = {"single": pin._digest(single)}
    if name != "passive":
        entry["batch"] = [pin._digest(r) for r in batched]
        entry["sample"] = [float(single.y[-1, 0]).hex(), float(single.u[-1, 0]).hex(), int(single.saturated.sum())]
    pins[f"{name}/{kernel}"] = entry
    if kernel == "numba":
        outputs.update({f"{name}__y": np.asarray(single.y), f"{name}__u": np.asarray(single.u),
                        f"{name}__saturated": np.asarray(single.saturated)})
machines = json.loads((HERE / "kernel_pin_machines.json").read_text())
machines[here] = {"recorded": f"{datetime.date.today()} at {commit}{' (src modified)' if dirty else ''} by "
                              "record_kernel_pin_machine.py", "pins": pins}
(HERE / "kernel_pin_machines.json").write_text(json.dumps(machines, indent=1) + "\n")
if "--outputs" in sys.argv:
    np.savez_compressed(HERE / "kernel_pin_outputs.npz", **outputs)
print(f"recorded {here}: {len(pins)} runs")
