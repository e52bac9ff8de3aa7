"""The two source papers' experiments redone, side by side: their numbers beside ours and a
verdict computed from the numbers for every comparison (``chassiskit reproduce``).

One package per paper, each with its runs, studies, verdicts, page sections and figures:
:mod:`.wu2014` (paper A: Wu 2014, ride and the hierarchical 4WIV control) and :mod:`.guo2011`
(paper B: Guo, Li & Jing 2011, kingpin parameters from a steering test). Shared by both:
:mod:`.settings` (what a run uses, its steps), :mod:`.verdicts` (the common rules), :mod:`.page`
(the page assembled), :mod:`.summary` (``summary.json``) and :mod:`.run` (:func:`reproduce`:
everything, written into one folder). The generic page and figure parts are :mod:`chassiskit.report`.

``from chassiskit.reproduce import reproduce`` loads :mod:`.run` on first use, so importing one
paper's module (``from chassiskit.reproduce.guo2011 import runs``) does not import the other's.
"""

__all__ = ["STEPS", "Settings", "reproduce"]


def __getattr__(name):
    if name in __all__:
        from . import run

        return getattr(run, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
