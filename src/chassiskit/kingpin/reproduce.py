"""Compatibility module: paper B's reproduction moved to :mod:`chassiskit.reproduce.paper_b`
(the kingpin package is physics; the papers' reproductions sit side by side in
:mod:`chassiskit.reproduce`). ``chassiskit.kingpin`` still re-exports
:func:`reproduce_paper_b`, :class:`PaperBReproduction` and :func:`paper_b_geometry` from here;
remove this module when that re-export goes.
"""

from ..reproduce.paper_b import (MOVING_RATES, PAPER_B_TABLE2, PAPER_B_TABLE3, RIG_NOISE_DEG, RIG_NOISE_MM,  # noqa: F401
                                 TABLE2_STEER_MAX_DEG, TABLE2_STEPS, TABLE3_NOTE, PaperBReproduction, paper_b_geometry,
                                 reproduce_paper_b, table3_geometry)

__all__ = ["MOVING_RATES", "PAPER_B_TABLE2", "PAPER_B_TABLE3", "RIG_NOISE_DEG", "RIG_NOISE_MM", "TABLE2_STEER_MAX_DEG",
           "TABLE2_STEPS", "TABLE3_NOTE", "PaperBReproduction", "paper_b_geometry", "reproduce_paper_b", "table3_geometry"]
