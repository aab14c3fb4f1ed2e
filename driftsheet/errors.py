"""Errors raised by the driftsheet core and shells.

The core knows inputs only by their *key* (the workbook's defined name). A shell that
knows where a key lives (sheet, cell, label) turns an :class:`InputError` into a message
that names the cell, with :meth:`InputError.describe`.
"""
from __future__ import annotations

import re


class DriftsheetError(Exception):
    """Base class: anything the user can fix. Shells print it and exit 1."""


class InputError(DriftsheetError, ValueError):
    """A bad or missing input.

    Attributes
    ----------
    key : the input key (defined name), e.g. ``"mass_kg"`` or ``"f214_input"``.
    problem : what is wrong, e.g. ``"is -3"``.
    expected : what would be right, e.g. ``"a number greater than 0"``.
    row, col : for table inputs (``f214_input``), the 0-based row and column in the table as
        the user gave it (before blank rows are dropped or rows sorted).
    """

    def __init__(self, key: str, problem: str, expected: str = "",
                 row: int | None = None, col: int | None = None):
        self.key, self.problem, self.expected, self.row, self.col = key, problem, expected, row, col
        super().__init__(self.describe())

    def describe(self, where: str | None = None) -> str:
        """The message, with ``where`` (e.g. "sheet 'Input & Output' cell C12 (Rocket dry
        mass)") in place of the bare key when a shell knows it."""
        place = where or _default_place(self.key, self.row, self.col)
        msg = f"{place}: {self.problem}"
        if self.expected:
            msg += f"; expected {self.expected}"
        return msg


def cell_place(sheet: str, cell: str, label: str | None = None) -> str:
    """The one wording of where something is in a workbook: "sheet 'S' cell C5 (label)"."""
    return f"sheet '{sheet}' cell {cell}" + (f" ({label})" if label else "")


class FileProblem(DriftsheetError):
    """A workbook or file that cannot be read or written (missing, damaged, locked...)."""


def _default_place(key: str, row: int | None, col: int | None) -> str:
    if row is None:
        return f"input '{key}'"
    cols = ("altitude", "heading", "variable", "speed")
    c = f", {cols[col]}" if col is not None and col < len(cols) else ""
    return f"input '{key}' row {row + 1}{c}"


class ForecastProblem(DriftsheetError):
    """A forecast, sounding or wind table that cannot be had or read (network, the service's
    own refusal, a file that does not parse)."""


def option_expected(expected: str) -> str:
    """What a command-line option takes, in an input rule's words without their ", or blank"
    (a cell may be left blank; an option is either given or not)."""
    return re.sub(r",? or blank\b.*$", "", expected)
