"""The peak memory of a simulation and its metrics, from its sizes alone (before any work).

A run holds, at its peak, the largest of three phases; each array counted at 8 bytes a value:

* the road being generated (:func:`chassiskit.ride.road.generation_bytes`): its spatial profiles and
  their synthesis, then the wheel inputs, ``n x 8``;
* the simulation: the wheel inputs, the outputs the kernel writes (``n x n_out``; the passive car's
  force channels are pages never touched), the applied forces and the command history
  (``n x n_act`` each, with a law), the saturation flags (``n`` bytes);
* the metrics: the outputs, the weighted seat record kept for its VDV (``n``), and one ISO 2631
  weighting at a time, an FFT of the record padded by the filter's decay (its real input copy, the
  half spectrum, the inverse and the cut copy: 5 values a point).

A road file is already in memory when the run is planned, so its inputs count in the simulation's
phase only. ``time_series`` adds what writing every channel takes (a DataFrame of them and a CSV
buffer). Checked against measured peaks of ``ride simulate`` in ``tests/ride/test_footprint.py``.
"""

from __future__ import annotations

import math

#: Bytes a value.
_F8 = 8
#: Values a point of one ISO 2631 weighting's FFT holds at its peak (module docstring).
_WEIGHTING_VALUES = 5
#: Values a step the nonlinear kernel holds beyond the linear one's (its element forces, held inputs and
#: event flags: about 170 bytes a step).
NONLINEAR_VALUES = 22
#: Libraries a run loads after it is planned (SciPy's FFT, the compiled kernels), with margin [bytes].
LOADS_BYTES = 250 * (1 << 20)


def run_bytes(n_steps: int, n_outputs: int, n_actuators: int, fs_hz: float, weighting_pad_s: float, *,
              road_bytes: float = 0.0, road_in_memory: bool = False, time_series: bool = False,
              nonlinear: bool = False) -> float:
    """Peak memory of one run beyond what the process holds when it is planned [bytes].

    Parameters
    ----------
    n_steps : int
        Time samples of the run.
    n_outputs : int
        Output channels the kernel writes (resident).
    n_actuators : int
        Actuator forces of the law (0 for the passive car).
    fs_hz : float
        Sampling rate of the record [Hz] (sets the weightings' padding).
    weighting_pad_s : float
        Time the slowest ISO 2631 weighting's response is padded by [s]
        (:func:`chassiskit.ride.iso2631.padding_s`).
    road_bytes : float
        Peak of generating the road [bytes] (0 for a road already read).
    road_in_memory : bool
        Whether the wheel inputs are already held (a road file): they are not counted again.
    time_series : bool
        Whether every channel is also written out (``ride simulate --out``).
    nonlinear : bool
        Whether the car has nonlinear elements: their forces and events are held per step too
        (:data:`NONLINEAR_VALUES` a step).
    """
    n = float(n_steps)
    wheels = 0.0 if road_in_memory else n * 8 * _F8
    simulation = wheels + n * n_outputs * _F8 + 2 * n * n_actuators * _F8 + n
    if nonlinear:
        simulation += n * NONLINEAR_VALUES * _F8
    n_fft = n + math.ceil(weighting_pad_s * fs_hz)
    metrics = n * n_outputs * _F8 + n * _F8 + _WEIGHTING_VALUES * n_fft * _F8
    writing = n * (n_outputs + 1) * _F8 * 2 if time_series else 0.0  # the DataFrame and the text it becomes
    return LOADS_BYTES + max(road_bytes, simulation, metrics + writing)


__all__ = ["LOADS_BYTES", "NONLINEAR_VALUES", "run_bytes"]
