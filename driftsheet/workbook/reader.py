"""Reading inputs by defined name, for any backend (a book's file, or xlwings).

A backend supplies a :class:`CellSource`: where a defined name points and what a cell
holds. This module walks the input declaration, skips a header row inside the F214 name,
and records where each input lives so an error can name its sheet, cell and label. A book's
file is read through :mod:`driftsheet.xlsx.cell_reader` (:func:`read_book_inputs`), a part it
cannot read worded as a :class:`~driftsheet.errors.FileProblem`.
"""
from __future__ import annotations

import datetime as _dt
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Protocol

from ..errors import DriftsheetError, FileProblem, InputError, cell_place
from ..model.inputs import LEGACY_KEYS, SPEC_BY_KEY, SPECS, Inputs
from . import layout as L
from ..xlsx import a1
from ..xlsx.a1 import BadReference, reference
from ..xlsx.cell_reader import BadPart, Book
from ..xlsx.package import Package


class FormulaWithoutValue(Exception):
    """An input cell holds a formula whose result was never saved."""


class CellSource(Protocol):
    def destination(self, name: str) -> tuple[str, str] | None:
        """(sheet, 'C5' or 'B6:E25') of a workbook defined name, or None."""

    def value(self, sheet: str, cell: str) -> Any:
        """A cell's value (a formula's saved result); may raise FormulaWithoutValue."""

    def problem(self, name: str) -> str | None:
        """Why the defined name points at no usable cells ("points to a deleted cell
        (#REF!)"), or None where it is fine or missing."""

    def shows_percent(self, sheet: str, cell: str) -> bool:
        """Does the cell show its number in a percent format (0.01 as 1%)?"""


@dataclass(frozen=True)
class Place:
    sheet: str
    cell: str
    label: str

    def __str__(self) -> str:
        return cell_place(self.sheet, self.cell, self.label)


class Locator:
    """Where each input lives in this workbook, for error messages."""

    def __init__(self):
        self.cells: dict[str, Place] = {}
        self.tables: dict[str, tuple[str, int, int]] = {}  # key -> sheet, first row, first col
        self.rows: dict[str, int] = {}                     # key -> the rows the table's defined name covers

    def room(self, key: str) -> int:
        """The rows this book's table ``key`` holds: its defined name's (a book made before
        the area grew keeps its own: 40 F214 rows up to 0.4.0, 20 in 0.1's first templates),
        else the layout's."""
        return self.rows.get(key, L.TABLE_AREAS[key].rows)

    def place(self, key: str, row: int | None = None, col: int | None = None) -> str:
        if key in self.tables:
            sheet, r0, c0 = self.tables[key]
            area = L.TABLE_AREAS[key]
            title = area.title.split(" (")[0]
            if row is None:   # the table as a whole: its first cell, and its name
                return str(Place(sheet, a1.ref(r0, c0), f"{title}, the table from here"))
            heading = f", {area.columns[col]}" if col is not None else ""   # a whole row: its first cell
            return str(Place(sheet, a1.ref(r0 + row, c0 + (col or 0)), f"{title} row {row + 1}{heading}"))
        if key in self.cells:
            return str(self.cells[key])
        return f"defined name '{key}'"

    def describe(self, e: InputError) -> str:
        return e.describe(self.place(e.key, e.row, e.col))


def passes_source(overrides: dict, typed: dict, locator: Locator) -> str:
    """Where the run's passes and seed came from, beside the inputs' cells: the command
    line's ``--points``/``--seed`` (``overrides``) and what the cells hold (``typed``), so a
    book whose inputs say 200 and blank never hides a run of 10,000 with seed 1."""
    parts = []
    for key, flag in (("points", "--points"), ("seed", "--seed")):
        cell = locator.place(key)
        held = typed.get(key)
        blank = held is None or (isinstance(held, str) and not held.strip())
        shown = f"{held:,}" if isinstance(held, int) and key == "points" else f"{held}"
        # the cell's place has brackets of its own ("cell C62 (Number of points)"): none around it
        if key in overrides:
            parts.append(f"{flag} {overrides[key]} on the command line, where {cell} " + ("is blank" if blank else
                                                                                           f"holds {shown}"))
        elif key == "seed" and blank:
            parts.append(f"seed drawn for this run, as {cell} is blank: type the seed used there to repeat the run")
    return "; ".join(parts) if parts else "the inputs as typed"


def results_anchor(src: CellSource, book: str = "the workbook") -> tuple[int, int]:
    """(row, col) of the Results area: the defined name ``results`` where the user moved it,
    else the layout's place. An error where the name is broken or the area would not fit
    on the sheet from there."""
    problem = name_problem(src, L.RESULTS_NAME)
    if problem:
        raise DriftsheetError(f"{book}: the defined name '{L.RESULTS_NAME}' (the top-left cell of the Results area) "
                              f"{problem}; expected a cell on '{L.MAIN_SHEET}' with room for the area below and "
                              f"right of it. Point it at a free cell in Formulas > Name Manager, or delete the name "
                              f"to put the area back at {L.RESULTS.anchor}")
    dest = src.destination(L.RESULTS_NAME)
    anchor = a1.span(dest[1])[:2] if dest and dest[0] == L.MAIN_SHEET else a1.rc(L.RESULTS.anchor)
    rows, cols = L.RESULTS_EXTENT
    if anchor[0] + rows - 1 > a1.MAX_ROWS or anchor[1] + cols - 1 > a1.MAX_COLUMNS:
        raise DriftsheetError(f"{book}: the defined name '{L.RESULTS_NAME}' points at {a1.ref(*anchor)}, where the "
                              f"Results area ({rows} rows by {cols} columns) does not fit on the sheet; "
                              f"expected a cell with room for it, up to {a1.MAX_ROWS - rows + 1} "
                              f"rows down and column {a1.column_letters(a1.MAX_COLUMNS - cols + 1)}")
    return anchor


def missing_name(book: str, key: str, label: str, problem: str | None = None) -> DriftsheetError:
    if problem:
        what = (f"a block of cells such as {a1.qualified(L.input_sheet(key), L.TABLE_AREAS[key].data_range())}"
                if key in L.TABLE_AREAS else
                f"a single cell such as {a1.qualified(L.input_sheet(key), L.input_cell(key))}" if key in L.AREA_OF_KEY
                else f"a single cell such as {a1.qualified(L.MAIN_SHEET, L.input_cell('mass_kg'))}")
        spec = SPEC_BY_KEY.get(key)
        default = spec.default if spec is not None else None
        optional = spec is not None and not spec.required and key != L.F214_AREA.key
        shown = "none" if default in (None, (), "") else f"{default:g}" if isinstance(default, float) else f"{default}"
        return DriftsheetError(f"{book}: the defined name '{key}' ({label}) {problem}; expected {what}. Point it at "
                               f"the input's cell in Formulas > Name Manager"
                               + (f", or delete the name to take the default ({shown})" if optional else ""))
    return DriftsheetError(
        f"{book}: the defined name '{key}' ({label}) is missing or does not point to a cell; this does not look "
        f"like a driftsheet workbook. Run `driftsheet new book.xlsx` for a template and copy your values into it")


def name_problem(src: CellSource, name: str) -> str | None:
    """What is wrong with a defined name, where the source can tell."""
    problem = getattr(src, "problem", None)
    return problem(name) if problem else None


def read_inputs(src: CellSource, book: str = "the workbook") -> tuple[dict[str, Any], Locator, list[tuple[str, str]]]:
    """Raw input values by defined name, a :class:`Locator`, and the formula cells that had
    no saved value (their inputs are left out)."""
    loc = Locator()
    values: dict[str, Any] = {}
    formulas: list[tuple[str, str]] = []

    def get(sheet: str, cell: str) -> Any:
        try:
            return src.value(sheet, cell)
        except FormulaWithoutValue:
            formulas.append((sheet, cell))
            return None

    for spec in SPECS:
        dest = src.destination(spec.key)
        if dest is None:
            problem = name_problem(src, spec.key)
            if spec.required or spec.key == L.F214_AREA.key or problem:
                raise missing_name(book, spec.key, spec.label, problem)
            continue  # an optional input: its default applies
        sheet, rng = dest
        r0, c0, r1, _ = a1.span(rng)
        first = a1.ref(r0, c0)
        if spec.key in L.TABLE_AREAS:
            area = L.TABLE_AREAS[spec.key]
            width = len(area.columns)
            loc.tables[spec.key] = (sheet, r0, c0)
            loc.rows[spec.key] = r1 - r0 + 1
            rows = [[get(sheet, a1.ref(r, c0 + j)) for j in range(width)] for r in range(r0, r1 + 1)]
            if rows and isinstance(rows[0][0], str) and rows[0][0].strip() == area.columns[0]:
                rows[0] = [None] * width  # a header row inside the named range
            values[spec.key] = rows
            continue
        label = src.value(sheet, a1.ref(r0, c0 - 1)) if c0 > 1 else None
        label = label[:60] if isinstance(label, str) and label.strip() else spec.label
        loc.cells[spec.key] = Place(sheet, first, label)
        v = get(sheet, first)
        if (sheet, first) not in formulas:
            shows = getattr(src, "shows_percent", None)
            values[spec.key] = as_shown(spec, v, lambda shows=shows, sheet=sheet, first=first: bool(shows and shows(sheet, first)))
    return values, loc, formulas


def as_shown(spec, value: Any, shows_percent: Callable[[], bool]) -> Any:
    """A percent input as the cell shows it: typed as 1% into Excel, it holds 0.01 in a
    percent format, and means 1 (the input's unit is %). Any other value as it is."""
    if spec.in_percent and isinstance(value, (int, float)) and not isinstance(value, bool) and shows_percent():
        return value * 100
    return value


def check_inputs(values: dict, loc: Locator, book: str, **overrides) -> Inputs:
    """The model's inputs from raw values read by :func:`read_inputs`; an error names the
    cell it came from."""
    try:
        inp = Inputs.from_dict(values)
        return inp.replace(**overrides) if overrides else inp
    except InputError as e:
        raise DriftsheetError(f"{book}: {loc.describe(e)}") from None


# ---------------------------------------------------------------------- a book's file
class BookSource:
    """A :class:`CellSource` over a :class:`~driftsheet.xlsx.cell_reader.Book`: each cell by
    sheet and reference; a formula cell gives its saved value, or raises
    :class:`FormulaWithoutValue` where none was saved; a date as its words."""

    def __init__(self, book: Book):
        self.book = book
        self._names: dict[str, tuple[str, str]] = {}
        self._problems: dict[str, str] = {}
        for name, text in book.defined_names.items():
            try:
                sheet, rng = reference(text or "")
                if sheet not in book.sheetnames:
                    raise BadReference(f"points to the sheet '{sheet}', which the book does not have")
            except BadReference as e:
                self._problems[name] = str(e)
                continue
            self._names[name] = (sheet, rng)

    def destination(self, name: str) -> tuple[str, str] | None:
        return self._names.get(name)

    def problem(self, name: str) -> str | None:
        """Why the defined name ``name`` points at no usable cells, in words, or None."""
        return self._problems.get(name)

    def value(self, sheet: str, cell: str) -> Any:
        c = self.book[sheet].cells.get(a1.rc(cell))
        if c is None:
            return None
        v = c.value
        if c.formula is not None and v is None:
            raise FormulaWithoutValue
        if isinstance(v, (_dt.datetime, _dt.date, _dt.time)):
            return f"the date/time {v}"
        return v

    def shows_percent(self, sheet: str, cell: str) -> bool:
        c = self.book[sheet].cells.get(a1.rc(cell))
        return c is not None and c.percent


def file_problem(e: BadPart) -> FileProblem:
    """A part of a book that cannot be read, in the words a user acts on."""
    if e.kind == BadPart.ENTITIES:
        return FileProblem(f"{e.path}: contains XML that declares entities or a DTD ({e.detail}), the way an 'XML "
                           f"bomb' does; Excel never writes that, so driftsheet refuses to read it")
    what = f"part {e.part} is missing" if e.kind == BadPart.MISSING else f"{e.part} is not well-formed XML ({e.detail})"
    return FileProblem(f"{e.path}: is damaged: its {what}. Open it in Excel or LibreOffice and save it again, or use "
                       f"a backup copy")


def open_book(path: Path | str, data: bytes | Package) -> Book:
    """The workbook of ``data`` (the checked bytes of ``path``), read-only; a part it cannot
    read is a :class:`~driftsheet.errors.FileProblem` (:func:`file_problem`)."""
    try:
        return Book(data, path, problem=file_problem)
    except DriftsheetError:
        raise
    except (zipfile.BadZipFile, KeyError, ValueError, AttributeError) as e:   # not a workbook's parts
        raise FileProblem(f"{path}: could not be read as a workbook ({type(e).__name__}: {e}). Open it in Excel "
                          f"or LibreOffice and save it again as .xlsx") from None


class _Aliased:
    """A source that answers for each input key under its 0.1 name where the book has only that."""

    def __init__(self, src: BookSource, aliases: dict[str, str]):
        self.src, self.aliases = src, aliases

    def destination(self, name: str):
        return self.src.destination(self.aliases.get(name, name))

    def problem(self, name: str):
        return self.src.problem(self.aliases.get(name, name))

    def value(self, sheet: str, cell: str):
        return self.src.value(sheet, cell)

    def shows_percent(self, sheet: str, cell: str) -> bool:
        return self.src.shows_percent(sheet, cell)


@dataclass
class BookInputs:
    """What a book holds for a run: raw input values by key, where each came from, where
    its Results area starts, and notes for the user (a driftsheet 0.1 book read through its
    old names)."""

    values: dict[str, Any]
    locator: Locator
    results_anchor: tuple[int, int]
    notes: list[str]


def read_book_inputs(path: Path, data: bytes | Package) -> BookInputs:
    """The inputs of the book ``path`` (whose checked bytes, or their package, are ``data``).
    Formula cells are read through their saved values."""
    wb = open_book(path, data)
    try:
        if L.MAIN_SHEET not in wb.sheetnames:
            raise DriftsheetError(f"{path.name}: has no sheet '{L.MAIN_SHEET}'; this does not look like a driftsheet "
                                  f"workbook. Run `driftsheet new book.xlsx` for a template")
        src = BookSource(wb)
        aliases = {new: old for old, new in LEGACY_KEYS.items()
                   if src.destination(new) is None and src.destination(old) is not None}
        notes = [f"{path.name} was written by driftsheet 0.1: its defined name '{old}' (which Excel takes for the "
                 f"cell {old.upper()} and removes) was read as '{new}'; a run that writes into this book renames it"
                 for new, old in aliases.items()]
        values, loc, formulas = read_inputs(_Aliased(src, aliases), path.name)
        anchor = results_anchor(src, path.name)
    finally:
        wb.close()
    if formulas:
        raise DriftsheetError(f"{path.name}: {cell_place(*formulas[0])} holds a formula whose result was never "
                              f"saved. Open and save the workbook in Excel or LibreOffice first, so its value is "
                              f"stored")
    return BookInputs(values, loc, anchor, notes)
