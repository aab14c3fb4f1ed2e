"""Reading a workbook's cells, read-only, straight from its XML (no openpyxl on the way).

:class:`Book` gives what openpyxl's read-only mode gave: sheet names, the workbook's defined
names, and a sheet's rows of values. Each part that holds a DTD is parsed
with defusedxml (:func:`.xmltext.parse`), so an entity (an "XML bomb") is refused, and a part that is not
well-formed is an error, never half read. Cell values follow the file format: shared and
inline strings, numbers (an integer where the text has no point or exponent, as openpyxl
gave), booleans, error values as their text, and a number in a date format as a date. A
formula cell is read through the value its program last saved.

Only the sheets asked for are parsed, each in one pass. Reading never changes the file. A
part that cannot be read is a :class:`BadPart`, saying which and why, which the caller may
turn into its own error (``problem``).
"""
from __future__ import annotations

import datetime as _dt
import functools
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

from .a1 import column_number
from .numfmt import DATE_FORMAT_IDS, PERCENT_FORMAT_IDS, excel_date, is_date_format, is_percent_format
from .ooxml import NS
from .package import Package
from .xmltext import first_inside, local

M = "{" + NS["m"] + "}"
_CELL_REF = re.compile(r"([A-Z]+)(\d+)$")


class BadPart(ValueError):
    """A part of a book that cannot be read: ``kind`` is :data:`MISSING`, :data:`ENTITIES` (it
    declares entities or a DTD, as an "XML bomb" does: ``detail`` names defusedxml's refusal)
    or :data:`NOT_WELL_FORMED` (``detail`` the parser's words)."""

    MISSING, ENTITIES, NOT_WELL_FORMED = "missing", "declares entities or a DTD", "not well-formed XML"

    def __init__(self, path: Path | str, part: str, kind: str, detail: str = ""):
        self.path, self.part, self.kind, self.detail = path, part, kind, detail
        super().__init__(f"{path}: its part {part} is {kind}" + (f" ({detail})" if detail else ""))


#: What a reader raises for a part it cannot read: the :class:`BadPart` itself, or the caller's
#: own error made from it.
Problem = Callable[[BadPart], Exception]


def _as_is(e: BadPart) -> Exception:
    return e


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


def first_row_values(pkg: Package, part: str, problem: Problem = _as_is) -> dict[int, Any]:
    """The values of row 1 of a worksheet part by column, reading its XML only as far as
    the end of its first row (a sheet of a million rows is never parsed for its first row's
    sake)."""
    row = first_inside(pkg.get(part) or b"", "row", "sheetData")
    if row is None or (row.get("r") or "1") != "1":
        return {}
    return {col: c.value for col, c in row_cells(Book(pkg, problem=problem), row, dates=False) if c.value is not None}


class Book:
    """A workbook read from its bytes: sheet names, workbook-scope defined names, sheets.
    A part that is missing, declares entities or a DTD, or is not well-formed XML raises
    ``problem`` of its :class:`BadPart` (naming the file, ``path``, and the part)."""

    def __init__(self, data: bytes | Package, path: Path | str = "the workbook", problem: Problem = _as_is):
        self.path, self.problem = path, problem
        self.pkg = data if isinstance(data, Package) else Package.from_bytes(data)
        self._parts = {s.name: s.part for s in self.pkg.sheets() if s.part}
        self.sheetnames = list(self._parts)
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
            raise self.problem(BadPart(self.path, part, BadPart.MISSING))
        try:
            return self.pkg.tree(part)   # parsed once while the part's bytes stay the same
        except Exception as e:  # noqa: BLE001  defusedxml refusing entity tricks, or XML that is not well-formed
            if type(e).__module__.startswith("defusedxml"):
                raise self.problem(BadPart(self.path, part, BadPart.ENTITIES, type(e).__name__)) from None
            raise self.problem(BadPart(self.path, part, BadPart.NOT_WELL_FORMED, str(e))) from None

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


def part_values(pkg: Package, part: str, rows: set[int] | None = None,
                problem: Problem = _as_is) -> dict[tuple[int, int], Any]:
    """The values of a worksheet part's cells (of ``rows`` only, if given) as the file holds
    them, a date as its serial number (what a writer compares with what it wrote)."""
    cells = Sheet(Book(pkg, problem=problem), "", part, dates=False, rows=rows).cells
    return {k: c.value for k, c in cells.items() if c.value is not None}


