"""Steering-axis (kingpin) identification from K&C steering-test data (paper B, Guo 2011).

Frame: ISO 8855 for a LEFT wheel (x forward, y left = outboard, z up), origin at the
straight-ahead contact-patch centre C0 on the ground; a right wheel's vehicle-frame data
are mirrored before solving. See ``docs/kingpin.md``.

Pipeline, one module each: :mod:`.data` (the canonical data set and its checks),
:mod:`.io` (CSV files and column maps), :mod:`.geometry` (poses, frames, the parameter
definitions), :mod:`.synth` (the forward model's kinematics), :mod:`.rig` (rows as a rig
writes them: fixed pad, constant load, drifting pad), :mod:`.ground` (the straight-ahead
ground plane), :mod:`.axis` (the exact fixed screw axis), :mod:`.paper` (paper B's
symmetric differences, signs re-derived) and :mod:`.paper_intervals`, :mod:`.virtual`
(the moving axis), :mod:`.uncertainty` (bootstrap intervals), :mod:`.pipeline` (choose
the method, split up/down sweeps), :mod:`.results`, :mod:`.plot`. Paper B's tables are
reproduced in :mod:`chassiskit.reproduce.guo2011.runs` (orchestration, not physics).

Examples
--------
>>> from chassiskit.kingpin import AxisGeometry, synthesize, solve
>>> geom = AxisGeometry.from_parameters(caster_deg=6.0, kpi_deg=12.0, scrub_radius_mm=10.0,
...                                     caster_trail_mm=20.0, loaded_radius_mm=300.0)
>>> result = solve(synthesize(geom), n_boot=0)
>>> round(result.parameters["kpi_deg"], 9), round(result.parameters["scrub_radius_mm"], 9)
(12.0, 10.0)
"""

from .axis import ScrewAxisFit, fit_screw_axis, fit_steer_test
from .data import CANONICAL_COLUMNS, SteerTest, validate
from .geometry import RESULT_KEYS, axis_parameters, pose_from_angles
from .io import ColumnMap, load_column_map, parse_steer_test, read_steer_test, write_steer_test
from .paper import PaperMethodResult, paper_method
from .plot import plot_parameters_vs_steer, plot_result, plot_sweep
from .results import KingpinResult
from .pipeline import METHODS, solve, split_sweeps
from .rig import RIGS, steer_sweep, synthesize
from .synth import AxisGeometry, MovingAxisGeometry
from .virtual import StraightAheadWindow, VirtualAxisResult, virtual_axis

__all__ = [
    "AxisGeometry",
    "CANONICAL_COLUMNS",
    "ColumnMap",
    "KingpinResult",
    "METHODS",
    "MovingAxisGeometry",
    "PaperMethodResult",
    "RESULT_KEYS",
    "RIGS",
    "ScrewAxisFit",
    "SteerTest",
    "StraightAheadWindow",
    "VirtualAxisResult",
    "axis_parameters",
    "fit_screw_axis",
    "fit_steer_test",
    "load_column_map",
    "paper_method",
    "parse_steer_test",
    "plot_parameters_vs_steer",
    "plot_result",
    "plot_sweep",
    "pose_from_angles",
    "read_steer_test",
    "solve",
    "split_sweeps",
    "steer_sweep",
    "synthesize",
    "validate",
    "virtual_axis",
    "write_steer_test",
]
