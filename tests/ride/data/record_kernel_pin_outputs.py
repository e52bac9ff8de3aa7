"""Record the single runs' outputs into kernel_pin_outputs.npz, the reference of tests/ride/test_kernel_pin.py.

    python tests/ride/data/record_kernel_pin_outputs.py

The inputs (laws, roads) are kernel_pin.npz's (record_kernel_pin.py). Run it only from a tree whose
simulation path is known unchanged, never to make a change of that path pass.
"""
import importlib.util
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
spec = importlib.util.spec_from_file_location("test_kernel_pin", HERE.parent / "test_kernel_pin.py")
pin = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pin)

setup = pin.inputs()
outputs = {}
for name in pin.LAWS + ("passive",):
    single, _ = pin.runs(*setup, name, "numba")
    outputs.update({f"{name}__y": np.asarray(single.y), f"{name}__u": np.asarray(single.u),
                    f"{name}__saturated": np.asarray(single.saturated)})
np.savez_compressed(HERE / "kernel_pin_outputs.npz", **outputs)
print(f"recorded {len(outputs) // 3} runs")
