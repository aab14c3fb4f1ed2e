"""Reading a workbook's inputs, read-only, straight from its XML (no openpyxl on the way).

:class:`Book` gives what openpyxl's read-only mode gave, for the sheets driftsheet reads:
sheet names, the workbook's defined names, and a sheet's rows of values. Each part is parsed
with defusedxml, so a DTD or an entity (an "XML bomb") is refused, and a part that is not
well-formed is an error, never half read. Cell values follow the file format: shared and
inline strings, numbers (an integer where the text has no point or exponent, as openpyxl
gave), booleans, error values as their text, and a number in a date format as a date. A
formula cell is read through the value its program last saved.

Only the sheets that hold inputs are parsed, each in one pass. Reading never changes the
file: writing is :mod:`driftsheet.workbook.writer`'s, on the package's parts.
"""
from __future__ import annotations

import datetime as _dt
import functools
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

from ..errors import DriftsheetError, FileProblem, cell_place
from ..model.inputs import LEGACY_KEYS
from . import layout as L
from ..xlsx import a1
from . import reader
from ..xlsx.a1 import BadReference, column_number, reference
from ..xlsx.numfmt import DATE_FORMAT_IDS, PERCENT_FORMAT_IDS, is_date_format, is_percent_format
from ..xlsx.ooxml import NS
from ..xlsx.package import Package
from .reader import FormulaWithoutValue, Locator
from ..xlsx.xmltext import first_inside, local

M = "{" + NS["m"] + "}"
_CELL_REF = re.compile(r"([A-Z]+)(\d+)$")


def excel_date(serial: float, date1904: bool = False) -> _dt.datetime:
    """The date of an Excel serial number (1900 system, with its phantom 29 February 1900,
    or the 1904 system)."""
    if date1904:
        base = _dt.datetime(1904, 1, 1)
    else:
        base = _dt.datetime(1899, 12, 31) if serial < 60 else _dt.datetime(1899, 12, 30)
    return base + _dt.timedelta(days=serial)


@dataclass(frozen=True)
class CellValue:
    """One cell: its value (a formula's saved one), and whether it holds a formula (and its text)."""

    value: Any
    formula: str | None = None
    percent: bool = False    # a number shown in a percent format: 0.01 shows as 1%


class Sheet:
    """A worksheet's cells by (row, column), parsed once."""

    def __init__(self, book: "Book", name: str, part: str, dates: bool = True, rows: set[int] | None = None):
        self.book, self.name = book, name
        root = book.parsed(part)
        self.cells: dict[tuple[int, int], CellValue] = {}
        data = root.find(f"{M}sheetData")
        row_no = 0
        for row in (data if data is not None else ()):
            row_no = int(row.get("r") or row_no + 1)
            if rows is not None and row_no not in rows:
                continue
            self.cells.update(((row_no, col), cell) for col, cell in row_cells(book, row, dates))
        self.max_row = max((r for r, _ in self.cells), default=0)
        self.max_column = max((c for _, c in self.cells), default=0)

    def value(self, row: int, col: int) -> Any:
        """The cell's value; a formula's, the value last saved (None where none was)."""
        c = self.cells.get((row, col))
        return None if c is None else c.value

    def iter_rows(self, min_row: int = 1, max_row: int | None = None, min_col: int = 1,
                  max_col: int | None = None) -> Iterator[tuple]:
        """Rows of values from ``min_row`` to ``max_row`` (default the last that holds a
        value), each from ``min_col`` to ``max_col`` (default the last column that holds
        one), blanks as None; a formula as its saved value."""
        max_row = self.max_row if max_row is None else max_row
        max_col = self.max_column if max_col is None else max_col
        for r in range(min_row, max_row + 1):
            yield tuple(self.value(r, c) for c in range(min_col, max_col + 1))


def row_cells(book: "Book", row, dates: bool = True) -> Iterator[tuple[int, CellValue]]:
    """(column, cell) of each cell of a parsed ``<row>`` that holds something."""
    col = 0
    for c in row:
        if local(c.tag) != "c":
            continue
        m = _CELL_REF.match(c.get("r") or "")
        col = column_number(m.group(1)) if m else col + 1
        cell = book.decode(c, dates)
        if cell is not None:
            yield col, cell


def first_row_values(pkg: Package, part: str) -> dict[int, Any]:
    """The values of row 1 of a worksheet part by column, reading its XML only as far as
    the end of its first row (a Landing Points sheet of a million rows is never parsed for
    its first row's sake)."""
    row = first_inside(pkg.get(part) or b"", "row", "sheetData")
    if row is None or (row.get("r") or "1") != "1":
        return {}
    return {col: c.value for col, c in row_cells(Book(pkg), row, dates=False) if c.value is not None}


class Book:
    """A workbook read from its bytes: sheet names, workbook-scope defined names, sheets.
    A part that declares entities or a DTD, or is not well-formed XML, is a
    :class:`~driftsheet.errors.FileProblem` naming the file and the part."""

    def __init__(self, data: bytes | Package, path: Path | str = "the workbook"):
        self.path = path
        self.pkg = data if isinstance(data, Package) else Package.from_bytes(data)
        entries = [s for s in self.pkg.sheets() if s.part]
        self._parts = {s.name: s.part for s in entries}
        self.sheetnames = [s.name for s in entries]
        wb = self.parsed(self.pkg.workbook_part)
        pr = wb.find(f"{M}workbookPr")
        self.date1904 = pr is not None and pr.get("date1904") in ("1", "true")
        self._sst: list[str] | None = None
        self._formats: list[tuple[bool, bool]] | None = None
        self._sheets: dict[str, Sheet] = {}

    @functools.cached_property
    def defined_names(self) -> dict[str, str]:
        """The workbook-scope defined names and their texts (read when first asked for)."""
        return {d.name: d.text for d in self.pkg.defined_names() if d.local_sheet_id is None}

    def parsed(self, part: str):
        data = self.pkg.get(part)
        if data is None:
            raise FileProblem(f"{self.path}: is damaged: its part {part} is missing. Open it in Excel or LibreOffice "
                              f"and save it again, or use a backup copy")
        try:
            return self.pkg.tree(part)   # parsed once while the part's bytes stay the same
        except Exception as e:  # noqa: BLE001  defusedxml refusing entity tricks, or XML that is not well-formed
            if type(e).__module__.startswith("defusedxml"):
                raise FileProblem(f"{self.path}: contains XML that declares entities or a DTD ({type(e).__name__}), "
                                  f"the way an 'XML bomb' does; Excel never writes that, so driftsheet refuses to "
                                  f"read it") from None
            raise FileProblem(f"{self.path}: is damaged: its {part} is not well-formed XML ({e}). Open it in Excel "
                              f"or LibreOffice and save it again, or use a backup copy") from None

    def __getitem__(self, name: str) -> Sheet:
        if name not in self._sheets:
            self._sheets[name] = Sheet(self, name, self._parts[name])
        return self._sheets[name]

    def close(self) -> None:
        self._sheets.clear()

    # ------------------------------------------------------------------ values
    def _related(self, kind: str) -> str | None:
        wb = self.pkg.workbook_part
        return next((r.target for r in self.pkg.rels(wb) if r.type.endswith("/" + kind) and not r.external), None)

    def shared_strings(self) -> list[str]:
        if self._sst is None:
            part = self._related("sharedStrings")
            root = self.parsed(part) if part and part in self.pkg else None
            self._sst = [] if root is None else [_text(si) for si in root if local(si.tag) == "si"]
        return self._sst

    def cell_formats(self) -> list[tuple[bool, bool]]:
        """For each cell format (a cell's s="i"): whether it shows a date or a time, and
        whether it shows a percentage."""
        if self._formats is None:
            part = self._related("styles")
            root = self.parsed(part) if part and part in self.pkg else None
            if root is None:
                self._formats = []
            else:
                custom = {int(f.get("numFmtId")): f.get("formatCode") or ""
                          for f in root.iter(f"{M}numFmt") if (f.get("numFmtId") or "").isdigit()}
                xfs = root.find(f"{M}cellXfs")
                ids = [int(x.get("numFmtId") or 0) for x in (xfs if xfs is not None else ())]
                self._formats = [(i in DATE_FORMAT_IDS or (i in custom and is_date_format(custom[i])),
                                  i in PERCENT_FORMAT_IDS or (i in custom and is_percent_format(custom[i])))
                                 for i in ids]
        return self._formats

    def decode(self, c, dates: bool = True) -> CellValue | None:
        """A ``<c>`` element's value, None for an empty cell; with ``dates``, a number in a
        date format as its date (else as the serial the file holds)."""
        kind = c.get("t") or "n"
        f = c.find(f"{M}f")
        v = c.find(f"{M}v")
        formula = None if f is None else (f.text or "")
        if kind == "inlineStr":
            is_ = c.find(f"{M}is")
            return CellValue(_text(is_) if is_ is not None else "", formula)
        if v is None or v.text is None:
            return CellValue(None, formula) if formula is not None else None
        text = v.text
        if kind == "s":
            sst = self.shared_strings()
            return CellValue(sst[int(text)] if text.strip().isdigit() and int(text) < len(sst) else None, formula)
        if kind in ("str", "e"):
            return CellValue(text, formula)
        if kind == "b":
            return CellValue(text.strip() in ("1", "true"), formula)
        if kind == "d":
            try:
                return CellValue(_dt.datetime.fromisoformat(text.strip().rstrip("Z")), formula)
            except ValueError:
                return CellValue(text, formula)
        t = text.strip()
        try:
            number = float(t) if ("." in t or "e" in t or "E" in t) else int(t)
        except ValueError:
            return CellValue(text, formula)
        style = int(c.get("s") or 0)
        styles = self.cell_formats()
        is_date, percent = styles[style] if style < len(styles) else (False, False)
        if dates and is_date:
            try:
                return CellValue(excel_date(float(number), self.date1904), formula)
            except (OverflowError, ValueError):
                pass
        return CellValue(number, formula, percent)


def _text(el) -> str:
    """The text of a string item: its runs' ``<t>``, phonetic readings (``<rPh>``) left out."""
    out = []
    for node in el:
        name = local(node.tag)
        if name == "t":
            out.append(node.text or "")
        elif name == "r":
            out += [t.text or "" for t in node if local(t.tag) == "t"]
    return "".join(out)


def part_values(pkg: Package, part: str, rows: set[int] | None = None) -> dict[tuple[int, int], Any]:
    """The values of a worksheet part's cells (of ``rows`` only, if given) as the file holds
    them, a date as its serial number: what driftsheet's record compares with what it wrote."""
    cells = Sheet(Book(pkg), "", part, dates=False, rows=rows).cells
    return {k: c.value for k, c in cells.items() if c.value is not None}


class BookSource:
    """A :class:`~driftsheet.workbook.reader.CellSource` over a :class:`Book`: each cell by
    sheet and reference; a formula cell gives its saved value, or raises
    :class:`~driftsheet.workbook.reader.FormulaWithoutValue` where none was saved."""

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


def open_book(path: Path, data: bytes | Package) -> Book:
    """The workbook of ``data`` (the checked bytes of ``path``), read-only."""
    try:
        return Book(data, path)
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
        values, loc, formulas = reader.read_inputs(_Aliased(src, aliases), path.name)
        anchor = reader.results_anchor(src, path.name)
    finally:
        wb.close()
    if formulas:
        raise DriftsheetError(f"{path.name}: {cell_place(*formulas[0])} holds a formula whose result was never "
                              f"saved. Open and save the workbook in Excel or LibreOffice first, so its value is "
                              f"stored")
    return BookInputs(values, loc, anchor, notes)
