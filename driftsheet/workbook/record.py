"""The record of what driftsheet owns in a book: its sheets and the cells it wrote on the
user's sheets. It lives on a very hidden sheet, so that a rerun replaces exactly those and
never a sheet or a cell of the user's.

The record is a claim, not a licence (:mod:`driftsheet.workbook.ownership` checks it): each
cell it lists carries a fingerprint of what driftsheet wrote there, so a cell that no longer
holds that is the user's; the top-left cell the Results area was written from is kept, so
an area moved or split by inserted rows is found again; a sheet counts as driftsheet's only
where it also carries driftsheet's marker. Claims that do not parse, or that are larger than
any area driftsheet writes, are left out and said in :attr:`Record.problems`.

A book written by driftsheet 0.1 has no record. Then a sheet counts as driftsheet's only
where it has a name and a first row that driftsheet writes, and the cells of the Results
area as driftsheet's only where the layout puts a result.
"""
from __future__ import annotations

import hashlib
import os
import re
from dataclasses import dataclass, field
from typing import Any

from . import layout as L
from ..xlsx import a1
from ..xlsx.a1 import BadReference, cell_block
from ..xlsx.package import Package
from .plan import Cell, Sheet, blank_results
from ..xlsx.cell_reader import first_row_values, part_values
from .reader import file_problem

TITLE = "driftsheet owns these sheets and cells of this book; a run replaces exactly them. Do not edit."
VERSION = 2
#: The record's row of the book a copy was written from (``-o``).
WRITTEN_FROM = "written from"
#: The record's rows of what driftsheet wrote on its own sheets: single cells, blocks of a
#: table's column, where the Notes column starts, the digest of the sheet's XML.
WROTE, BLOCK, NOTES_AT, PART = "wrote", "block", "notes at", "sheet xml"
#: No record claims more single cells of driftsheet's own sheets than this.
MAX_WROTE_CELLS = 500_000
#: A fingerprint the record does not know (cells recorded by driftsheet 0.2.0, or 0.1).
UNKNOWN = "-"
#: No claim of cells may cover more than this: the Results area is a few hundred cells.
MAX_CLAIM_CELLS = 20_000
#: A cell reference in a claim: A1 to XFD1048576.
_RUN = re.compile(r"^[A-Z]{1,3}[1-9]\d{0,6}(:[A-Z]{1,3}[1-9]\d{0,6})?$")


#: Significant digits a number is compared to: programs that save a book write numbers with
#: 15 to 17 digits (openpyxl drops the 17th), so a number is the same number to 12.
NUMBER_DIGITS = 12


def canonical(value) -> str:
    """A cell's value as one text, the same whether it was just written or read back from
    the file or through Excel: numbers to :data:`NUMBER_DIGITS` significant digits,
    booleans, text as is."""
    if value is None or (isinstance(value, str) and value == ""):
        return ""
    if isinstance(value, bool):
        return "TRUE" if value else "FALSE"
    if isinstance(value, (int, float)) or hasattr(value, "__float__"):
        try:
            return f"{float(value):.{NUMBER_DIGITS}g}"
        except (TypeError, ValueError):
            pass
    return str(value)


def source_key(path) -> str:
    """Which file a copy was written from, in 16 hex digits: the hash of its real path, as
    the system resolves it (the path itself stays on the user's machine, not in a book
    handed on)."""
    real = os.path.normcase(os.path.realpath(path))
    return hashlib.sha256(real.encode("utf-8", "surrogateescape")).hexdigest()[:16]


def fingerprint(value) -> str:
    """What driftsheet wrote in a cell, in 8 hex digits (empty cells have an empty one)."""
    text = canonical(value)
    return hashlib.sha1(text.encode("utf-8")).hexdigest()[:8] if text else ""


Pos = tuple[int, int]
NUMBER = "#"           # in a block's fingerprints: any number is driftsheet's
ANY_TEXT = "*"         # and any text (a column of more texts than a record lists)


def is_number(v: Any) -> bool:
    """A number as a cell holds one (a boolean is not)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool)


@dataclass
class Written:
    """What driftsheet wrote on one of its sheets: the fingerprint of each single cell,
    blocks (r0, c0, r1, c1) of table columns with the fingerprints of what they may hold
    (:data:`NUMBER`: any number), where the Notes column starts, and the digest of the
    sheet's XML as written ("" until it is known, None where it is not)."""

    cells: dict[Pos, str | None] = field(default_factory=dict)
    blocks: list[tuple[tuple[int, int, int, int], frozenset[str]]] = field(default_factory=list)
    notes_at: Pos | None = None
    digest: str | None = ""

    def holds(self, pos: Pos, value: Any) -> bool:
        """Is ``value`` at ``pos`` what driftsheet wrote there?"""
        if pos in self.cells:   # a fingerprint not known (None): the place is driftsheet's
            return self.cells[pos] is None or fingerprint(value) == self.cells[pos]
        r, c = pos
        for (r0, c0, r1, c1), allowed in self.blocks:
            if r0 <= r <= r1 and c0 <= c <= c1:
                return ((NUMBER in allowed and is_number(value)) or (ANY_TEXT in allowed and isinstance(value, str))
                        or fingerprint(value) in allowed)
        return False

    def in_notes(self, pos: Pos) -> bool:
        return self.notes_at is not None and pos[1] == self.notes_at[1] and pos[0] >= self.notes_at[0]


@dataclass
class Record:
    """What driftsheet owns: its sheets, and on the user's sheets each cell it wrote with the
    fingerprint of what it wrote (None where not known), and where the Results area was
    written from."""

    sheets: set[str] = field(default_factory=set)
    marked: set[str] = field(default_factory=set)     # sheets written with driftsheet's marker
    cells: dict[str, dict[tuple[int, int], str | None]] = field(default_factory=dict)
    anchor: tuple[int, int] | None = None
    version: int = VERSION
    legacy: bool = False
    problems: list[str] = field(default_factory=list)
    #: The inputs each input-dependent sheet of driftsheet's (the launch window, the limits)
    #: was made from, as canonical JSON: a later run whose inputs differ marks it stale.
    flown: dict[str, str] = field(default_factory=dict)
    #: Which book this one is a copy of (``-o``): :func:`source_key` of the book it was
    #: written from, so that a later ``-o`` onto it from the same book needs no --force.
    source: str = ""
    #: What driftsheet wrote on each of its own sheets (:mod:`driftsheet.workbook.sheet_notes`):
    #: what the user typed there since is told from it, and kept.
    written: dict[str, Written] = field(default_factory=dict)

    def claimed(self, sheet: str) -> dict[tuple[int, int], str | None]:
        return self.cells.get(sheet, {})

    def results_anchor(self) -> tuple[int, int]:
        """Where the Results area was written from: as recorded, else its top-left cell."""
        if self.anchor is not None:
            return self.anchor
        cells = self.claimed(L.MAIN_SHEET)
        if cells:
            return min(r for r, _ in cells), min(c for _, c in cells)
        return a1.rc(L.RESULTS.anchor)

    def to_sheet(self) -> Sheet:
        """The very hidden sheet that holds the record."""
        cells = [Cell(1, 1, TITLE, style="note"), Cell(2, 1, "kind", style="header"),
                 Cell(2, 2, "sheet", style="header"), Cell(2, 3, "cells", style="header"),
                 Cell(2, 4, "what driftsheet wrote (fingerprints)", style="header"),
                 Cell(3, 1, "version", "@", "label"), Cell(3, 2, str(VERSION), "@", "label")]
        r = 4
        if self.anchor is not None:
            cells += [Cell(r, 1, "results at", "@", "label"), Cell(r, 2, L.MAIN_SHEET, "@", "label"),
                      Cell(r, 3, a1.ref(*self.anchor), "@", "label")]
            r += 1
        if self.source:
            cells += [Cell(r, 1, WRITTEN_FROM, "@", "label"), Cell(r, 2, self.source, "@", "label")]
            r += 1
        for name in sorted(self.sheets):
            cells += [Cell(r, 1, "sheet", "@", "label"), Cell(r, 2, name, "@", "label")]
            if name in self.marked:
                cells.append(Cell(r, 3, "marked", "@", "label"))
            r += 1
        for name, text in sorted(self.flown.items()):
            if name in self.sheets or (name == L.MAIN_SHEET and self.cells.get(L.MAIN_SHEET)):
                cells += [Cell(r, 1, "flown", "@", "label"), Cell(r, 2, name, "@", "label"),
                          Cell(r, 3, text, "@", "label")]
                r += 1
        for kind, claims in (("cells", self.cells), (WROTE, {n: w.cells for n, w in self.written.items()})):
            for name, cs in sorted(claims.items()):
                for runs, prints in _chunks(compress(cs), cs):
                    cells += [Cell(r, 1, kind, "@", "label"), Cell(r, 2, name, "@", "label"),
                              Cell(r, 3, runs, "@", "label"), Cell(r, 4, prints, "@", "label")]
                    r += 1
        for name, w in sorted(self.written.items()):
            rows = [(BLOCK, a1.ref(r0, c0) + ":" + a1.ref(r1, c1), " ".join(sorted(allowed)))
                    for (r0, c0, r1, c1), allowed in w.blocks]
            rows += [(NOTES_AT, a1.ref(*w.notes_at), "")] if w.notes_at else []
            rows += [(PART, w.digest, "")] if w.digest else []
            for kind, third, fourth in rows:
                cells += [Cell(r, 1, kind, "@", "label"), Cell(r, 2, name, "@", "label"),
                          Cell(r, 3, third, "@", "label")] + ([Cell(r, 4, fourth, "@", "label")] if fourth else [])
                r += 1
        return Sheet(L.RECORD_SHEET, cells, freeze_rows=0, state="veryHidden")


def compress(cells) -> str:
    """Cells as space-separated runs of each row: 'H3 I4:N4'."""
    out = []
    by_row: dict[int, list[int]] = {}
    for r, c in cells:
        by_row.setdefault(r, []).append(c)
    for r in sorted(by_row):
        cs = sorted(by_row[r])
        start = prev = cs[0]
        for c in cs[1:] + [None]:
            if c is not None and c == prev + 1:
                prev = c
                continue
            out.append(a1.ref(r, start) if start == prev else f"{a1.ref(r, start)}:{a1.ref(r, prev)}")
            if c is not None:
                start = prev = c
    return " ".join(out)


def run_cells(run: str) -> list[tuple[int, int]]:
    """The cells of one run, row by row; ValueError for anything that is not a run."""
    if not _RUN.match(run):
        raise ValueError(run)
    try:
        r0, c0, r1, c1 = cell_block(run)
    except BadReference:
        raise ValueError(run) from None
    if (r1 - r0 + 1) * (c1 - c0 + 1) > MAX_CLAIM_CELLS:
        raise ValueError(run)
    return [(r, c) for r in range(r0, r1 + 1) for c in range(c0, c1 + 1)]



def _chunks(text: str, prints: dict, size: int = 30_000) -> list[tuple[str, str]]:
    """Runs and their cells' fingerprints, in rows that fit a cell (32,767 characters)."""
    out, cur = [], []
    for run in text.split() + [None]:
        if run is None or (cur and sum(len(x) + 1 for x in cur) + len(run) > size // 3):
            if cur:
                fps = [UNKNOWN if prints.get(c) is None else prints[c] for x in cur for c in run_cells(x)]
                out.append((" ".join(cur), " ".join(fp if fp else "0" for fp in fps)))
            cur = []
        if run is not None:
            cur.append(run)
    return out


# ---------------------------------------------------------------------- reading a sheet
def sheet_values(pkg: Package, part: str, rows: set[int] | None = None) -> dict[tuple[int, int], object]:
    """The values of a sheet's cells (text, numbers, booleans), read straight from its XML
    by the book reader (:func:`driftsheet.xlsx.cell_reader.part_values`)."""
    return part_values(pkg, part, rows, problem=file_problem)


# ---------------------------------------------------------------------- the record in a book
#: How many rows and columns driftsheet 0.1's Results area took from its anchor.
LEGACY_RESULTS_SIZE = (66, 8)
#: How many rows and columns the Results area took from its anchor in the books of driftsheet
#: 0.3.0 and before (the scatter's lines below the mean pass's, the chart below the area):
#: a cell the record claims there is still driftsheet's to clear, where it holds what the
#: record says driftsheet wrote.
EARLIER_RESULTS_SIZE = (98, 8)


def results_cells(anchor: tuple[int, int]) -> set[tuple[int, int]]:
    """Every cell of the layout's Results area (labels, values, warnings) from ``anchor``."""
    lay = L.ResultsLayout(a1.ref(*anchor))
    cells, _ = blank_results(lay)
    return {(c.row, c.col) for c in cells} | {lay.warning_cell(i) for i in range(L.WARNING_ROWS)}


def declared_results_cells(anchor: tuple[int, int]) -> set[tuple[int, int]]:
    """Every cell a Results area written from ``anchor`` may hold, by this layout or by an
    earlier driftsheet's (:data:`EARLIER_RESULTS_SIZE`)."""
    r0, c0 = anchor
    rows, cols = EARLIER_RESULTS_SIZE
    return results_cells(anchor) | {(r, c) for r in range(r0, r0 + rows) for c in range(c0, c0 + cols)}


def legacy_results_cells(anchor: tuple[int, int]) -> set[tuple[int, int]]:
    """Where driftsheet 0.1 wrote results: the cells of the layout's Results area that lie
    within the area 0.1 had (a cell beyond it is new, and may hold the user's text)."""
    out = results_cells(anchor)
    r0, c0 = anchor
    rows, cols = LEGACY_RESULTS_SIZE
    return {(r, c) for r, c in out if r0 <= r < r0 + rows and c0 <= c < c0 + cols}


#: What the first row of each of driftsheet's sheets starts with, for books whose record
#: predates the marker (driftsheet 0.1 and 0.2.0).
LEGACY_FIRST_ROW = {L.WIND_SHEET: ("Alt", "Alt", "Heading FROM"), L.DESCENT_SHEET: ("Top", "Bottom", "Mid"),
                    L.POINTS_SHEET: ("Pass", "East", "North"), L.REPORT_SHEET: ("One-page RSO report",),
                    L.FORECAST_SHEET: ("Where the winds came from",), L.ENSEMBLE_SHEET: ("The ensemble's members",),
                    L.WINDOW_SHEET: ("Launch window: the same flight",),
                    L.CALIBRATION_SHEET: ("Calibration: copy these values",),
                    L.VERIFICATION_SHEET: ("Verification on recorded descents",),
                    L.LIMITS_SHEET: ("Altitude limits",),
                    L.DESIGN_SHEET: ("The rocket from its design (driftsheet import)",)}


def signature_matches(name: str, first: tuple) -> bool:
    """Does a sheet's first row start as driftsheet's sheet ``name`` did before it had a
    marker?"""
    want = LEGACY_FIRST_ROW.get(name)
    if want is None:
        return False
    got = tuple(str(v if v is not None else "") for v in first[:len(want)])
    return got == want or (len(want) == 1 and bool(got) and got[0].startswith(want[0]))


def _where(r: int) -> str:
    return f"the record of what driftsheet owns (sheet '{L.RECORD_SHEET}', row {r})"


def record_from_values(values: dict[tuple[int, int], object]) -> Record:
    """A record from the values of its sheet (read from the XML or through Excel). A row that
    does not parse, claims more cells than driftsheet ever writes, or a sheet that is not one
    of driftsheet's is left out, and said in ``problems``."""
    rec = Record(version=1)
    budget, wrote_budget = MAX_CLAIM_CELLS, MAX_WROTE_CELLS
    for r in sorted({r for r, _ in values if r >= 3}):
        kind, name = values.get((r, 1)), values.get((r, 2))
        kind = str(kind).strip() if kind is not None else ""
        name = str(name) if name is not None else ""
        if not kind and not name:
            continue
        if kind == "version":
            rec.version = int(name) if name.isdigit() else 1
        elif kind == "sheet" and name:
            if name in L.OWNED_SHEETS:
                rec.sheets.add(name)
                if values.get((r, 3)) == "marked":
                    rec.marked.add(name)
            else:
                rec.problems.append(f"{_where(r)} claims the sheet '{name}', which is not one of driftsheet's; the "
                                    f"claim was ignored and the sheet left as it is")
        elif kind == "flown" and (name in L.OWNED_SHEETS or name == L.MAIN_SHEET):   # the Results' own
            rec.flown[name] = str(values.get((r, 3)) or "")
        elif kind == WRITTEN_FROM and re.fullmatch(r"[0-9a-f]{16}", name):
            rec.source = name
        elif kind == "results at" and name == L.MAIN_SHEET:
            try:
                rec.anchor = run_cells(str(values.get((r, 3)) or ""))[0]
            except (ValueError, IndexError):
                rec.problems.append(f"{_where(r)} gives the Results area's place as "
                                    f"{_short(values.get((r, 3)))}, not a cell; it was ignored")
        elif kind in ("cells", WROTE) and name:
            if kind == WROTE and name not in L.OWNED_SHEETS:
                rec.problems.append(f"{_where(r)} claims cells of '{name}', which is not one of driftsheet's sheets; "
                                    f"it was ignored")
                continue
            got = rec.cells.setdefault(name, {}) if kind == "cells" else _written(rec, name).cells
            left = budget if kind == "cells" else wrote_budget
            used = _read_cells(values, r, name, left, got, rec.problems)
            if kind == "cells":
                budget -= used
            else:
                wrote_budget -= used
        elif kind in (BLOCK, NOTES_AT, PART) and name in L.OWNED_SHEETS:
            _read_written(rec, kind, name, values.get((r, 3)), values.get((r, 4)), r)
        else:
            rec.problems.append(f"{_where(r)} holds {_short(kind)}, which driftsheet does not write; it was ignored")
    rec.sheets.add(L.RECORD_SHEET)
    return rec


def _read_cells(values: dict, r: int, name: str, budget: int, got: dict, problems: list[str]) -> int:
    """The cells and fingerprints of the record's row ``r`` into ``got``; how many (0 and a
    problem said for a row that does not parse or claims more than ``budget``)."""
    text = str(values.get((r, 3)) or "")
    prints = str(values.get((r, 4)) or "").split()
    if not text.split():
        problems.append(f"{_where(r)} claims cells of '{name}' but names none; it was ignored")
        return 0
    try:
        cells = [c for run in text.split() for c in run_cells(run)]
    except ValueError as e:
        problems.append(f"{_where(r)} claims {_short(e.args[0])}, which is not a cell or a block of "
                        f"cells of at most {MAX_CLAIM_CELLS:,}; the claim was ignored")
        return 0
    if len(cells) > budget:
        problems.append(f"{_where(r)} claims {len(cells):,} cells, more than driftsheet ever writes; the "
                        f"claim was ignored")
        return 0
    if prints and len(prints) != len(cells):
        prints = []
    for i, c in enumerate(cells):
        fp = prints[i] if prints else UNKNOWN
        got[c] = None if fp == UNKNOWN else ("" if fp == "0" else fp)
    return len(cells)


def _written(rec: Record, name: str) -> Written:
    if name not in rec.written:
        rec.written[name] = Written(digest=None)
    return rec.written[name]


def _read_written(rec: Record, kind: str, name: str, third, fourth, r: int) -> None:
    """A block, the Notes column's start or the XML's digest of one of driftsheet's sheets."""
    text = str(third or "").strip()
    w = _written(rec, name)
    try:
        if kind == BLOCK:
            w.blocks.append((cell_block(text), frozenset(str(fourth or "").split())))
        elif kind == NOTES_AT:
            w.notes_at = cell_block(text)[:2]
        elif re.fullmatch(r"[0-9a-f]{16}", text):
            w.digest = text
        else:
            raise BadReference(text)
    except BadReference:
        rec.problems.append(f"{_where(r)} gives {_short(text)} as the {kind} of '{name}', which it cannot be; it was "
                            f"ignored")


def _short(v, limit: int = 40) -> str:
    text = str(v)
    return repr(text if len(text) <= limit else text[:limit] + "...")


def legacy_record(first_rows: dict[str, tuple], anchor: tuple[int, int]) -> Record:
    """What driftsheet 0.1 evidently wrote, from the first rows of the sheets named like its
    output sheets (sheet -> values of row 1 from column A)."""
    rec = Record(legacy=True, version=0, anchor=anchor)
    for name, first in first_rows.items():
        if name in L.OUTPUT_SHEETS and signature_matches(name, first):
            rec.sheets.add(name)
    rec.cells[L.MAIN_SHEET] = {c: None for c in legacy_results_cells(anchor)}
    return rec


def first_row(pkg: Package, name: str) -> tuple:
    """The values of row 1 of the sheet ``name`` from column A, as far as it goes (() for
    no such sheet)."""
    p = pkg.sheet_part(name)
    if not p or p not in pkg:
        return ()
    row = first_row_values(pkg, p, problem=file_problem)
    last = max(row, default=0)
    return tuple(row.get(c) for c in range(1, last + 1))


def written_from(path) -> str | None:
    """The :func:`source_key` of the book the workbook at ``path`` was written from as a copy
    (-o), or None: no record says so, or it is no workbook driftsheet can read."""
    from ..errors import DriftsheetError
    from .safe_io import read_workbook_bytes
    try:
        pkg = Package.from_bytes(read_workbook_bytes(path))
        return read_record(pkg, a1.rc(L.RESULTS.anchor)).source or None
    except (DriftsheetError, ValueError, KeyError, OSError):
        return None


def read_record(pkg: Package, anchor: tuple[int, int]) -> Record:
    """The book's record; for a book without one, what driftsheet 0.1 evidently wrote."""
    part = pkg.sheet_part(L.RECORD_SHEET)
    if part and part in pkg:
        return record_from_values(sheet_values(pkg, part))
    return legacy_record({name: first_row(pkg, name) for name in L.OUTPUT_SHEETS}, anchor)
