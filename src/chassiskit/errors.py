"""The error classes of chassiskit, in one place."""

from __future__ import annotations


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
