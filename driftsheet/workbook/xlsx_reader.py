"""Reading a workbook's inputs with openpyxl, read-only.

Only the sheets that hold inputs are parsed, each in one pass; a formula is read through the
value its program last saved. Reading never changes the file: writing is
:mod:`driftsheet.workbook.writer`'s, on the package's parts.
"""
from __future__ import annotations

import datetime as _dt
import io
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import openpyxl

from ..errors import DriftsheetError, FileProblem, cell_place
from ..model.inputs import LEGACY_KEYS
from . import layout as L
from . import reader
from .names import BadReference, reference
from .reader import FormulaWithoutValue, Locator


class OpenpyxlSource:
    """A :class:`~driftsheet.workbook.reader.CellSource` over a read-only openpyxl workbook.
    The values of the sheets that defined names point into are read once, in one pass."""

    def __init__(self, wb, cached: dict[tuple[str, str], Any] | None = None):
        self.wb, self.cached = wb, cached
        self._names: dict[str, tuple[str, str]] = {}
        self._problems: dict[str, str] = {}
        for name in wb.defined_names:
            try:
                dest = _destination(wb, name)
            except BadReference as e:
                self._problems[name] = str(e)
                continue
            if dest:
                self._names[name] = dest
        self._values: dict[str, dict[tuple[int, int], Any]] = {}
        self._formulas: dict[str, set[tuple[int, int]]] = {}

    def destination(self, name: str) -> tuple[str, str] | None:
        return self._names.get(name)

    def problem(self, name: str) -> str | None:
        """Why the defined name ``name`` points at no usable cells, in words, or None."""
        return self._problems.get(name)

    def _load(self, sheet: str) -> None:
        spans = [L.span(rng) for s, rng in self._names.values() if s == sheet]
        spans.append(L.span("A1"))
        r0 = min(s[0] for s in spans)
        r1 = max(s[2] for s in spans)
        c1 = max(s[3] for s in spans)
        values, formulas = {}, set()
        for row in self.wb[sheet].iter_rows(min_row=r0, max_row=r1, min_col=1, max_col=c1):
            for c in row:
                if getattr(c, "value", None) is None:
                    continue
                key = (c.row, c.column)
                v = c.value
                if c.data_type == "f" or (isinstance(v, str) and v.startswith("=")) or \
                        type(v).__name__ in ("ArrayFormula", "DataTableFormula"):
                    formulas.add(key)
                values[key] = v
        self._values[sheet], self._formulas[sheet] = values, formulas

    def value(self, sheet: str, cell: str) -> Any:
        if sheet not in self._values:
            self._load(sheet)
        key = L.rc(cell)
        v = self._values[sheet].get(key)
        if key in self._formulas[sheet]:
            v = None if self.cached is None else self.cached.get((sheet, cell))
            if v is None:
                raise FormulaWithoutValue
        if isinstance(v, (_dt.datetime, _dt.date, _dt.time)):
            return f"the date/time {v}"
        return v


def _destination(wb, name: str) -> tuple[str, str] | None:
    """(sheet title, range) of a workbook-scope defined name; None where there is no such
    name; :class:`BadReference` where it points at no usable block of cells."""
    dn = wb.defined_names.get(name)
    if dn is None:
        return None
    sheet, rng = reference(dn.attr_text or "")
    if sheet not in wb.sheetnames:
        raise BadReference(f"points to the sheet '{sheet}', which the book does not have")
    return sheet, rng


def open_book(path: Path, data: bytes, data_only: bool = False):
    """A read-only openpyxl workbook of ``data`` (the checked bytes of ``path``)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # openpyxl's notes on extensions it does not read
            return openpyxl.load_workbook(io.BytesIO(data), read_only=True, data_only=data_only, keep_links=False)
    except DriftsheetError:
        raise
    except Exception as e:  # anything openpyxl cannot parse  # noqa: BLE001
        chain, x = [], e
        while x is not None and len(chain) < 10:
            chain.append(x)
            x = x.__cause__ or x.__context__
        if any(type(x).__module__.startswith("defusedxml") for x in chain):
            raise FileProblem(f"{path}: contains XML that declares entities or a DTD ({type(e).__name__}), the "
                              f"way an 'XML bomb' does; Excel never writes that, so driftsheet refuses to read "
                              f"it") from None
        raise FileProblem(f"{path}: could not be read as a workbook ({type(e).__name__}: {e}). Open it in Excel "
                          f"or LibreOffice and save it again as .xlsx") from None


class _Aliased:
    """A source that answers for each input key under its 0.1 name where the book has only that."""

    def __init__(self, src: OpenpyxlSource, aliases: dict[str, str]):
        self.src, self.aliases = src, aliases

    def destination(self, name: str):
        return self.src.destination(self.aliases.get(name, name))

    def problem(self, name: str):
        return self.src.problem(self.aliases.get(name, name))

    def value(self, sheet: str, cell: str):
        return self.src.value(sheet, cell)


@dataclass
class BookInputs:
    """What a book holds for a run: raw input values by key, where each came from, where
    its Results area starts, and notes for the user (a driftsheet 0.1 book read through its
    old names)."""

    values: dict[str, Any]
    locator: Locator
    results_anchor: tuple[int, int]
    notes: list[str]


def read_book_inputs(path: Path, data: bytes) -> BookInputs:
    """The inputs of the book ``path`` (whose checked bytes are ``data``). Formula cells are
    read through their saved values."""
    wb = open_book(path, data)
    try:
        if L.MAIN_SHEET not in wb.sheetnames:
            raise DriftsheetError(f"{path.name}: has no sheet '{L.MAIN_SHEET}'; this does not look like a driftsheet "
                                  f"workbook. Run `driftsheet new book.xlsx` for a template")
        src = OpenpyxlSource(wb)
        aliases = {new: old for old, new in LEGACY_KEYS.items()
                   if src.destination(new) is None and src.destination(old) is not None}
        notes = [f"{path.name} was written by driftsheet 0.1: its defined name '{old}' (which Excel takes for the "
                 f"cell {old.upper()} and removes) was read as '{new}'; a run that writes into this book renames it"
                 for new, old in aliases.items()]
        source = _Aliased(src, aliases)
        values, loc, formulas = reader.read_inputs(source, path.name)
        anchor = reader.results_anchor(src, path.name)
    finally:
        wb.close()
    if formulas:
        cached_wb = open_book(path, data, data_only=True)
        try:
            cached = {}
            for s, c in formulas:
                cached[(s, c)] = cached_wb[s][c].value
        finally:
            cached_wb.close()
        missing = [cell_place(s, c) for (s, c), v in cached.items() if v is None]
        if missing:
            raise DriftsheetError(f"{path.name}: {missing[0]} holds a formula whose result was never saved. Open "
                                  f"and save the workbook in Excel or LibreOffice first, so its value is stored")
        wb = open_book(path, data)
        try:
            values, loc, _ = reader.read_inputs(_Aliased(OpenpyxlSource(wb, cached), aliases), path.name)
        finally:
            wb.close()
    return BookInputs(values, loc, anchor, notes)
