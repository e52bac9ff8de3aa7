"""The error classes of chassiskit, in one place, and the closest-name hint their messages share."""

from __future__ import annotations

import difflib
from typing import Iterable, Mapping


class ChassiskitError(Exception):
    """Base class of every error chassiskit raises on purpose."""


class InputError(ChassiskitError, ValueError):
    """Bad user input: a file, a field, a flag.

    The message names what is wrong and where (file, row, column or field). The CLI
    prints it as one line on stderr and exits with status 2.

    Parameters
    ----------
    message : str
        What is wrong.
    where : str, optional
        Where it is: ``"road.csv, row 12, column zr_3"``, ``"field 'sprung_mass'"``.
    """

    def __init__(self, message: str, where: str | None = None):
        self.where = where
        self.detail = message
        super().__init__(f"{where}: {message}" if where else message)


class SimulationError(ChassiskitError, RuntimeError):
    """A simulation could not finish (for example its state diverged)."""


class SynthesisError(ChassiskitError, RuntimeError):
    """A controller design failed or could not be verified."""


class FitError(ChassiskitError, RuntimeError):
    """The data do not fit the model within its stated tolerance (for example a steering test
    that is not one rigid rotation of the wheel); the numbers would be meaningless."""


def closest_name(name: str, choices: Iterable[str] | Mapping[str, str], *, cutoff: float = 0.6,
                 prefix: bool = False) -> str | None:
    """The valid name closest to ``name``, or ``None`` when none is close enough.

    Parameters
    ----------
    name : str
        The name that was not found.
    choices : iterable of str, or mapping of str to str
        The valid names; for a mapping, its keys are matched and the value of the match is
        returned (a paper symbol shown as its full name, a lower-cased key as it is spelled).
    cutoff : float
        Least :class:`difflib.SequenceMatcher` ratio of a match [-] (difflib's default 0.6).
    prefix : bool
        Whether a choice that starts with ``name`` wins before any ratio is looked at.
    """
    pool = list(choices)
    close = [p for p in pool if p.startswith(name)] if prefix else []
    close = close or difflib.get_close_matches(name, pool, n=1, cutoff=cutoff)
    if not close:
        return None
    return choices[close[0]] if isinstance(choices, Mapping) else close[0]


def closest_hint(name: str, choices: Iterable[str] | Mapping[str, str], *, cutoff: float = 0.6,
                 prefix: bool = False, form: str = "; did you mean '{}'?", otherwise: str = "") -> str:
    """The tail of an "unknown name" message: ``form`` filled with :func:`closest_name`, or
    ``otherwise`` (for example ``"; available: a, b"``) when no name is close.

    Examples
    --------
    >>> closest_hint("wu2015", ["wu2014", "sedan"])
    "; did you mean 'wu2014'?"
    >>> closest_hint("zzz", ["wu2014"], otherwise="; available: wu2014")
    '; available: wu2014'
    """
    close = closest_name(name, choices, cutoff=cutoff, prefix=prefix)
    return otherwise if close is None else form.format(close)
