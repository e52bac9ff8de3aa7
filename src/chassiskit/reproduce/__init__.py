"""The two source papers' experiments redone, side by side: their numbers beside ours and a
verdict computed from the numbers for every comparison (``chassiskit reproduce``).

One module each: :mod:`.settings` (what a run uses, its steps), :mod:`.paper_a` (paper A's
runs, with its studies in the ``paper_a_*`` modules), :mod:`.paper_b` (paper B's runs),
:mod:`.verdicts` (the rules), :mod:`.summary` (``summary.json``), :mod:`.run`
(:func:`reproduce`: everything, written into one folder). The page and its figures are
:mod:`chassiskit.report`.

``from chassiskit.reproduce import reproduce`` loads :mod:`.run` on first use, so importing one
paper's module (``from chassiskit.reproduce import paper_b``) does not import the other's.
"""

__all__ = ["STEPS", "Settings", "reproduce"]


def __getattr__(name):
    if name in __all__:
        from . import run

        return getattr(run, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
