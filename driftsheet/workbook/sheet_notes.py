"""What a user types on one of driftsheet's own sheets is never dropped: it is kept in the
sheet's Notes column.

driftsheet replaces its sheets (Report, Landing Points, Design, Forecast...) whole on every
run. A user may still type on them: "RSO signed off: J. Smith" under the report, a mark
beside a landing, a number on the Design sheet, a comment on a cell. So:

* every sheet driftsheet writes carries a **Notes** column, right of everything it writes,
  under its marker: what the user types there is carried to the next sheet as typed;
* the record (:mod:`driftsheet.workbook.record`) keeps what driftsheet wrote on each of its
  sheets (:class:`Written`): each single cell's fingerprint, each table column as a block
  of numbers (or of the texts it held), the Notes column, and a digest of the sheet's XML;
* before a sheet is rewritten, what it holds now is read (:func:`found_on`). A cell that
  does not hold what driftsheet wrote there, and every comment, is the user's: it is moved
  to the Notes column ("F40: RSO signed off"), and the run says which cells moved.

A sheet whose XML is still byte for byte what driftsheet wrote holds nothing of the user's,
and is not read. A sheet larger than :data:`LARGE` (a Landing Points sheet of tens of
thousands of landings) is scanned for its text, booleans, errors, formulas, and every cell
outside its tables' rows and columns, not parsed whole: it finds what parsing it would find.
On any sheet a number typed inside a table's rows, over one of its numbers, is taken for the
table's (the record keeps no table's numbers). A sheet written before the record kept any of
this (driftsheet 0.4 and earlier) cannot be told apart from the user's text, and is replaced
as before.
"""
from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass, field, replace
from typing import Any, Iterable

from ..xlsx import a1
from .cells import Cell, Sheet
from .record import ANY_TEXT, NUMBER, Written, fingerprint, is_number

Pos = tuple[int, int]
#: The Notes column's heading, in row 2 under the marker.
NOTES_TITLE = ("Notes: yours. driftsheet keeps what you type in this column, and moves here what you type elsewhere "
               "on this sheet")
NOTES_ROW = 3          # the first note; the heading is in row 2, the marker in row 1
NOTES_WIDTH = 60.0     # characters: a note reads whole
#: Above this many bytes a sheet's XML is scanned for the user's cells, not parsed whole.
LARGE = 2 * 1024 * 1024
#: A table column of more distinct texts than this records none of them (any text there is
#: taken for the table's): no driftsheet table holds so many.
MAX_TEXTS = 2_000


def digest(xml: bytes) -> str:
    """The digest of a sheet's XML, in 16 hex digits."""
    return hashlib.sha256(xml).hexdigest()[:16]


def notes_column(sheet: Sheet) -> int:
    """The Notes column of ``sheet`` (and its marker's): two right of everything it writes
    and prints, its charts and its print area included."""
    from ..xlsx.sheetxml import print_extent
    _, last = print_extent(sheet)
    area = sheet.print_setup.area if sheet.print_setup else None
    if area:
        last = max(last, a1.span(area)[3])
    return last + 2


def with_notes(sheet: Sheet, col: int, notes: list[Any]) -> Sheet:
    """``sheet`` with its Notes column at ``col``: the heading, then ``notes`` one a row."""
    cells = [Cell(2, col, NOTES_TITLE, "@", "header")]
    cells += [Cell(NOTES_ROW + i, col, v, "@" if isinstance(v, str) else "General", "label")
              for i, v in enumerate(notes)]
    widths = dict(sheet.widths)
    widths[col] = max(widths.get(col, 0.0), NOTES_WIDTH)
    return replace(sheet, cells=list(sheet.cells) + cells, widths=widths)


def written_of(sheet: Sheet) -> Written:
    """What driftsheet writes of the (marked) ``sheet``: its cells, its tables' header and
    units rows one by one, their columns as blocks, and its Notes column."""
    w = Written()
    notes_col = next((c.col for c in sheet.cells if c.row == 2 and c.value == NOTES_TITLE), None)
    for c in sheet.cells:
        if notes_col is not None and c.col == notes_col and c.row >= NOTES_ROW:
            continue
        w.cells[(c.row, c.col)] = fingerprint(c.value)
    for t in sheet.tables:
        for j, (head, unit) in enumerate(zip(t.header, t.units)):
            w.cells[(t.row, t.col + j)] = fingerprint(head)
            w.cells[(t.row + 1, t.col + j)] = fingerprint(unit)
        for j, col in enumerate(t.columns):
            if not len(col):
                continue
            block = (t.first_data_row, t.col + j, t.first_data_row + len(col) - 1, t.col + j)
            w.blocks.append((block, _allowed(col)))
    w.blocks = _merged(w.blocks)
    if notes_col is not None:
        w.notes_at = (NOTES_ROW, notes_col)
    return w


def _allowed(col) -> frozenset[str]:
    """What a table column may hold: any number where it is numbers, else its texts."""
    import numpy as np
    if isinstance(col, np.ndarray) and col.dtype.kind in "iuf":
        return frozenset({NUMBER})
    out, texts = {NUMBER}, set()
    for v in (col.tolist() if isinstance(col, np.ndarray) else col):
        if v is None or is_number(v):
            continue
        texts.add(fingerprint(v))
        if len(texts) > MAX_TEXTS:
            return frozenset({NUMBER, ANY_TEXT})
    return frozenset(out | texts)


def _merged(blocks):
    """Side-by-side blocks of the same rows and what they may hold, as one."""
    out: list = []
    for (r0, c0, r1, c1), allowed in sorted(blocks, key=lambda b: (b[0][0], b[0][2], b[0][1])):
        if out:
            (pr0, pc0, pr1, pc1), pallowed = out[-1]
            if (pr0, pr1) == (r0, r1) and pc1 + 1 == c0 and pallowed == allowed:
                out[-1] = ((pr0, pc0, pr1, c1), allowed)
                continue
        out.append(((r0, c0, r1, c1), allowed))
    return out


@dataclass
class Found:
    """What the user has on one of driftsheet's sheets: the notes to carry over (kept as
    typed in the Notes column, then the moved ones as "F40: ..."), and the cells moved."""

    notes: list[Any] = field(default_factory=list)
    moved: list[str] = field(default_factory=list)

    def said(self, sheet: str, col: int) -> str | None:
        """The run's note on what it moved, or None."""
        if not self.moved:
            return None
        n = len(self.moved)
        cells = ", ".join(self.moved[:6]) + (f" and {n - 6:,} more" if n > 6 else "")
        return (f"the '{sheet}' sheet held {n:,} entr{'y' if n == 1 else 'ies'} of yours outside its Notes column "
                f"({cells}): driftsheet rewrites that sheet whole, so {'it was' if n == 1 else 'they were'} moved "
                f"to its Notes column {a1.column_letters(col)}, which it keeps")


def found_in(values: dict[Pos, Any], written: Written, formulas: dict[Pos, str] | None = None,
             comments: Iterable[tuple[str, str, str]] = ()) -> Found:
    """The user's entries among a sheet's ``values`` (and their ``formulas``), and its
    ``comments`` (cell, author, text), against what driftsheet ``written`` there."""
    formulas = formulas or {}
    out = Found()
    kept = sorted((p, v) for p, v in values.items() if written.in_notes(p) and not _blank(v))
    out.notes += [v for _, v in kept]
    for p in sorted(values, key=lambda p: (p[0], p[1])):
        v = values[p]
        if written.in_notes(p) or (_blank(v) and p not in formulas) or (p not in formulas and written.holds(p, v)):
            continue
        ref = a1.ref(*p)
        shown = f"={formulas[p]} (a formula, whose last result was {_text(v)})" if p in formulas else _text(v)
        out.notes.append(f"{ref}: {shown}")
        out.moved.append(ref)
    for ref, author, text in comments:
        out.notes.append(f"{ref} (a comment{' by ' + author if author else ''}): {text}")
        out.moved.append(f"the comment on {ref}")
    return out


def _blank(v: Any) -> bool:
    return v is None or (isinstance(v, str) and not v.strip())


def _text(v: Any) -> str:
    if isinstance(v, float) and math.isfinite(v) and v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return str(v)


# ---------------------------------------------------------------------- reading a sheet of a package
#: The cells a large sheet's scan looks at: any with a type other than a number, and any with
#: a formula (an Excel or LibreOffice sheet writes no prefix on its cells).
_CELL = re.compile(rb'<c r="([A-Z]{1,3})([0-9]{1,7})"([^>]*?)(/>|>(.*?)</c>)', re.S)
_TYPED = re.compile(rb'<c r="[A-Z]{1,3}[0-9]{1,7}"[^>]*?\st="(?!n")')
_ROW = re.compile(rb'<row r="([0-9]{1,7})"')


def found_on(pkg, name: str, written: Written | None) -> Found:
    """The user's entries on the package's sheet ``name`` (Found() where driftsheet never
    recorded what it wrote there, or its XML is as driftsheet wrote it)."""
    part = pkg.sheet_part(name)
    if written is None or part is None or part not in pkg:
        return Found()
    xml = pkg.get(part) or b""
    comments = sheet_comments(pkg, part)
    if written.digest and written.digest == digest(xml) and not comments:   # only the notes it carried
        if written.notes_at is None:
            return Found()
        letters = a1.column_letters(written.notes_at[1]).encode()
        starts = {m.start() for m in re.finditer(rb'<c r="' + letters + rb'[0-9]', xml)}
        return found_in(_decoded(pkg, xml, starts)[0], written)
    if len(xml) > LARGE and b"<sheetData" in xml:
        values, formulas = _scanned(pkg, xml, written)
    else:
        values, formulas = _parsed(pkg, part)
    return found_in(values, written, formulas, comments)


def _parsed(pkg, part: str) -> tuple[dict, dict]:
    from ..xlsx.cell_reader import Book, Sheet as ReadSheet
    from .reader import file_problem
    cells = ReadSheet(Book(pkg, problem=file_problem), "", part, dates=False).cells
    return ({p: c.value for p, c in cells.items() if c.value is not None or c.formula is not None},
            {p: c.formula for p, c in cells.items() if c.formula is not None})


def _scanned(pkg, xml: bytes, written: Written) -> tuple[dict, dict]:
    """The cells of a large sheet that may be the user's, each parsed alone: typed ones
    (text, booleans, errors), formulas, the rows above its tables and below them, and every
    cell of a table's column that lies outside that column's tables (a number over a
    heading, or beside a longer table). Only a number inside a table's rows is not looked
    at: the table's column holds any number (:meth:`Written.holds`)."""
    from ..xlsx.a1 import column_number
    cover: dict[int, list[tuple[int, int]]] = {}
    for (r0, c0, r1, c1), _ in written.blocks:
        for c in range(c0, c1 + 1):
            cover.setdefault(c, []).append((r0, r1))
    first = min((r0 for (r0, c0, r1, c1), _ in written.blocks), default=0)
    last = max((r1 for (r0, c0, r1, c1), _ in written.blocks), default=0)
    full = {c for c, spans in cover.items() if _spans_all(spans, first, last)}
    starts = {m.start() for m in _TYPED.finditer(xml)}
    pos = 0
    while True:   # formulas
        i = xml.find(b"<f", pos)
        if i < 0:
            break
        j = xml.rfind(b"<c ", 0, i)
        if j >= 0:
            starts.add(j)
        pos = i + 2
    # every cell of a column no table fills whole: kept unless inside one of its column's tables
    letters = {a1.column_letters(c).encode() for c in full}
    other = re.compile(rb'<c r="(?!(?:' + b"|".join(sorted(letters, key=len, reverse=True)) + rb')[0-9])'
                       rb'([A-Z]{1,3})([0-9]{1,7})"' if letters else rb'<c r="([A-Z]{1,3})([0-9]{1,7})"')
    for m in other.finditer(xml):
        spans = cover.get(column_number(m.group(1).decode()))
        if spans is None or not any(r0 <= int(m.group(2)) <= r1 for r0, r1 in spans):
            starts.add(m.start())
    rows = lambda: ((int(m.group(1)), m.start()) for m in _ROW.finditer(xml))
    above = next((at for r, at in rows() if r >= first), len(xml)) if last else 0   # the headings, above every table
    below = next((at for r, at in rows() if r > last), None) if last else None
    starts |= {m.start() for m in _CELL.finditer(xml, 0, above)}
    if below is not None:
        starts |= {m.start() for m in _CELL.finditer(xml, below)}
    return _decoded(pkg, xml, starts)


def _spans_all(spans: list[tuple[int, int]], first: int, last: int) -> bool:
    """Do the row ``spans`` (r0, r1) cover every row from ``first`` to ``last``?"""
    reach = first - 1
    for r0, r1 in sorted(spans):
        if r0 > reach + 1:
            return False
        reach = max(reach, r1)
    return reach >= last


def _decoded(pkg, xml: bytes, starts: set[int]) -> tuple[dict, dict]:
    """The values and formulas of the cells whose ``<c`` starts at ``starts`` in ``xml``,
    each parsed alone."""
    from ..xlsx.a1 import column_number
    values, formulas = {}, {}
    book = None
    for s in sorted(starts):
        m = _CELL.match(xml, s)
        if m is None:
            continue
        book = book or _book(pkg)
        cell = _decode(book, m.group(0))
        if cell is None:
            continue
        p = (int(m.group(2)), column_number(m.group(1).decode()))
        values[p] = cell.value
        if cell.formula is not None:
            formulas[p] = cell.formula
    return values, formulas


def _book(pkg):
    from ..xlsx.cell_reader import Book
    from .reader import file_problem
    return Book(pkg, problem=file_problem)


def _decode(book, cell_xml: bytes):
    from ..xlsx.xmltext import NS, parse
    root = parse(b'<row xmlns="' + NS["m"].encode() + b'">' + cell_xml + b"</row>")
    return next((c for c in (book.decode(el, False) for el in root)), None)


REL_COMMENTS = "http://schemas.openxmlformats.org/officeDocument/2006/relationships/comments"


def sheet_comments(pkg, part: str) -> list[tuple[str, str, str]]:
    """(cell, author, text) of each comment (a "note" in Excel 365) on the sheet ``part``."""
    from ..xlsx.xmltext import local, parse
    out = []
    for rel in pkg.rels(part):
        if rel.type != REL_COMMENTS or rel.external or rel.target not in pkg:
            continue
        root = parse(pkg.get(rel.target))
        authors = [("".join(a.itertext())).strip() for el in root if local(el.tag) == "authors" for a in el]
        for el in root.iter():
            if local(el.tag) != "comment":
                continue
            i = el.get("authorId")
            author = authors[int(i)] if i is not None and i.isdigit() and int(i) < len(authors) else ""
            text = " ".join("".join(t.itertext()) for t in el if local(t.tag) == "text").strip()
            out.append((el.get("ref") or "", author, " ".join(text.split())))
    return out
