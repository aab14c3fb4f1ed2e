"""What driftsheet may replace in a book: the record checked against the book as it is now.

The record (:mod:`driftsheet.workbook.record`) is a claim, not a licence:

* **Sheets.** A sheet counts as driftsheet's only where the record lists it *and* its first
  row carries driftsheet's marker (for a record older than the marker, the first row that
  driftsheet wrote). A sheet of the user's that has one of driftsheet's names is never
  replaced: the command stops and names it.
* **The Results area.** driftsheet clears a cell only inside its own declared layout (the
  Results area as the layout places it where it was written, wherever the user's edits
  have moved its parts since), never a cell an input's defined name points at, and only
  while the cell still holds what driftsheet wrote there (its fingerprint). Where the user
  cut and pasted the area or inserted rows through it, Excel moved the result cells' defined
  names with them: the names' moves tell where each part of the old area is now. A cell
  that no longer holds what driftsheet wrote is the user's.

Both backends (the package writer and Excel through xlwings) apply what :func:`results_claim`
decides, so they cannot differ.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Iterable

from ..errors import DriftsheetError
from ..model.inputs import LEGACY_KEYS, SPECS
from . import layout as L
from ..xlsx import a1
from .cells import Cell, Sheet
from ..xlsx.a1 import BadReference, reference
from ..xlsx.package import Package
from .record import TITLE, Record, declared_results_cells, fingerprint, first_row, read_record, signature_matches
from ..model.wording import counted

Pos = tuple[int, int]
#: At most this many different moves of the result names are followed (an insert of rows
#: gives two: above and below it; a cut and paste one).
MAX_SHIFTS = 8


def marker(name: str) -> str:
    """The text that marks a sheet as driftsheet's own (in its first row)."""
    return (f"driftsheet writes this sheet ('{name}') and replaces it whole on every run: what you type on it is "
            f"kept in the Notes column below")


def legacy_marker(name: str) -> str:
    """The marker of driftsheet 0.4 and before, which had no Notes column."""
    return f"driftsheet writes this sheet ('{name}') and replaces it whole on every run: keep nothing of yours here"


def marked(sheet: Sheet, notes: list | tuple = ()) -> Sheet:
    """``sheet`` with driftsheet's marker in its first row and its Notes column under it
    (:mod:`driftsheet.workbook.sheet_notes`), two columns right of everything it holds,
    draws and prints; ``notes`` are the user's, carried over."""
    from .sheet_notes import notes_column, with_notes
    col = notes_column(sheet)
    sheet = with_notes(sheet, col, list(notes))
    return replace(sheet, cells=list(sheet.cells) + [Cell(1, col, marker(sheet.name), "@", "note")])


def is_ours(name: str, record: Record, first: tuple) -> bool:
    """Is the book's sheet ``name``, whose first row holds ``first`` (from column A),
    driftsheet's own?"""
    if name == L.RECORD_SHEET:
        return bool(first) and first[0] == TITLE
    if name not in record.sheets or name not in L.OWNED_SHEETS:
        return False
    texts = [v for v in first if isinstance(v, str)]
    if marker(name) in texts or legacy_marker(name) in texts:
        return True
    return name not in record.marked and signature_matches(name, first)


def owns_sheet(pkg: Package, name: str, record: Record | None = None) -> bool:
    """Is the sheet ``name`` driftsheet's own (in the record and marked)? Reads that sheet's
    first row only: never a million-row Landing Points sheet for another's sake."""
    record = record or read_record(pkg, a1.rc(L.RESULTS.anchor))
    return pkg.sheet_part(name) is not None and is_ours(name, record, first_row(pkg, name))


def owned_sheet_names(pkg: Package) -> set[str]:
    """The sheets of the book that are driftsheet's own: in the record and marked."""
    record = read_record(pkg, a1.rc(L.RESULTS.anchor))
    return {s.name for s in pkg.sheets() if is_ours(s.name, record, first_row(pkg, s.name))}


def not_ours(book: str, name: str, again: str = "run again") -> DriftsheetError:
    return DriftsheetError(
        f"{book}: has a sheet '{name}' that driftsheet did not create, and driftsheet writes its results on a sheet "
        f"of that name. Rename your sheet (right-click its tab > Rename) and {again}; nothing was changed")


def check_sheets(existing: Iterable[str], names: Iterable[str], record: Record, first_row: Callable[[str], tuple],
                 book: str, again: str = "run again") -> None:
    """Stop, changing nothing, where a sheet driftsheet would write is one of the user's."""
    have = set(existing)
    for name in names:
        if name in have and not is_ours(name, record, first_row(name)):
            raise not_ours(book, name, again)


@dataclass
class ResultsClaim:
    """What a run may do to the Results area: the cells to clear, the cells it would write
    that hold the user's entries, and the record's claims it ignored (in words)."""

    clear: set[Pos] = field(default_factory=set)
    taken: list[Pos] = field(default_factory=list)
    on_inputs: list[Pos] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def shifts_of(record: Record, anchor: Pos, name_at: Callable[[str], Pos | None]) -> list[Pos]:
    """How the parts of the Results area written from the recorded anchor have moved: the
    moves of its result names (Excel moves a name with its cell), most common first."""
    old = record.results_anchor()
    counts: dict[Pos, int] = {(0, 0): 1 << 30, (anchor[0] - old[0], anchor[1] - old[1]): 1 << 29}
    for name, (r, c) in L.ResultsLayout(a1.ref(*old)).names().items():
        now = name_at(name)
        if now is not None:
            s = (now[0] - r, now[1] - c)
            counts[s] = counts.get(s, 0) + 1
    return sorted(counts, key=lambda s: -counts[s])[:MAX_SHIFTS]


def main_sheet_names(names: Iterable[tuple[str, str]]) -> tuple[dict[str, Pos], dict[Pos, str]]:
    """From the book's workbook-scope defined names (name, the text it refers to): where
    each points on the main sheet (the name in lower case -> its first cell; broken names
    and other sheets left out), and the main-sheet cells the inputs' names cover."""
    keys = {s.key.lower() for s in SPECS} | set(LEGACY_KEYS)
    at: dict[str, Pos] = {}
    inputs: dict[Pos, str] = {}
    for name, text in names:
        try:
            sheet, rng = reference(text)
        except BadReference:
            continue
        if sheet != L.MAIN_SHEET:
            continue
        r0, c0, r1, c1 = a1.span(rng)
        at[name.lower()] = (r0, c0)
        if name.lower() in keys:  # a table is at most the F214's 40 rows and 4 columns, and some room
            inputs.update({(r, c): name for r in range(r0, min(r1, r0 + 1000) + 1)
                           for c in range(c0, min(c1, c0 + 16) + 1)})
    return at, inputs


def rows_to_read(record: Record, writes: Iterable[Pos], shifts: list[Pos]) -> set[int]:
    """The rows of the main sheet whose cells :func:`results_claim` looks at."""
    rows = {r for r, _ in writes}
    for r, _ in record.claimed(L.MAIN_SHEET):
        rows.update(r + dr for dr, _ in shifts)
    return {r for r in rows if 1 <= r <= a1.MAX_ROWS}


def _blank(v) -> bool:
    return v is None or (isinstance(v, str) and not v.strip())


def results_claim(record: Record, writes: Iterable[Pos], current: dict[Pos, object], inputs: set[Pos],
                  shifts: list[Pos]) -> ResultsClaim:
    """Decide which cells of the main sheet a run clears, and which cells it would write
    hold the user's entries. ``current`` holds the main sheet's values (of the rows of
    :func:`rows_to_read`), ``inputs`` every cell an input's defined name points at."""
    out = ResultsClaim()
    writes = set(writes)
    declared = declared_results_cells(record.results_anchor())
    ours: set[Pos] = set()
    outside, on_inputs = [], []
    for p, fp in sorted(record.claimed(L.MAIN_SHEET).items()):
        if p not in declared:
            (on_inputs if p in inputs else outside).append(p)
            continue
        for dr, dc in shifts:
            q = (p[0] + dr, p[1] + dc)
            if not (1 <= q[0] <= a1.MAX_ROWS and 1 <= q[1] <= a1.MAX_COLUMNS):
                continue
            if q in inputs:
                if (dr, dc) == (0, 0):
                    on_inputs.append(q)
                continue
            here = current.get(q)
            if fp is None:  # what was written is not known (an older record): trust the place
                if (dr, dc) == (0, 0) or not _blank(here):
                    ours.add(q)
            elif fingerprint(here) == fp and (fp or (dr, dc) == (0, 0)):
                ours.add(q)
    out.clear = {q for q in ours if q not in writes}
    out.taken = sorted(q for q in writes if not _blank(current.get(q)) and q not in ours and q not in inputs)
    out.on_inputs = sorted(q for q in writes if q in inputs)
    if outside:
        out.notes.append(f"the record of what driftsheet owns claims {counted(len(outside), 'cell')} of '{L.MAIN_SHEET}' "
                         f"outside driftsheet's Results area (such as {', '.join(a1.ref(*p) for p in outside[:3])}); "
                         f"the claim was ignored and those cells left as they are")
    if on_inputs:
        out.notes.append(f"the record of what driftsheet owns claims {counted(len(on_inputs), 'input cell')} (such as "
                         f"{', '.join(a1.ref(*p) for p in on_inputs[:3])}); driftsheet never clears an input, so they "
                         f"were left as they are")
    return out


def claim_problem(claim: ResultsClaim, current: dict[Pos, object], book: str, input_name: Callable[[Pos], str],
                  again: str = "run again") -> str | None:
    """Why the run must stop rather than write its Results area, or None."""
    if claim.on_inputs:
        r, c = claim.on_inputs[0]
        return (f"{book}: the Results area, from its defined name '{L.RESULTS_NAME}', would cover the input cell "
                f"'{L.MAIN_SHEET}'!{a1.ref(r, c)} ({input_name((r, c))}); point '{L.RESULTS_NAME}' at a free cell "
                f"(Formulas > Name Manager) and {again}; nothing was changed")
    if claim.taken:
        r, c = claim.taken[0]
        more = f" (and {counted(len(claim.taken) - 1, 'more cell')} near it)" if len(claim.taken) > 1 else ""
        value = current[(r, c)]
        text = repr(value if not isinstance(value, str) or len(value) <= 60 else value[:60] + "...")
        return (f"{book}: cell '{L.MAIN_SHEET}'!{a1.ref(r, c)} holds {text}{more}, which is not what driftsheet "
                f"wrote there, and the Results area is written over it. Move your entry to another cell and "
                f"{again}; nothing was changed")
    return None


def record_written(record: Record, anchor: Pos, cells: list[Cell], flown: str = "") -> None:
    """The record after a run: the cells it wrote on the main sheet, each with what it wrote,
    where the Results area was written from, and the inputs it flew (``flown``), by which a
    later command tells whether the Results are of the inputs the book holds then."""
    record.cells[L.MAIN_SHEET] = {(c.row, c.col): fingerprint(c.value) for c in cells}
    if flown:
        record.flown[L.MAIN_SHEET] = flown
    else:
        record.flown.pop(L.MAIN_SHEET, None)
    record.anchor = anchor
    record.legacy = False
    record.version = 2
