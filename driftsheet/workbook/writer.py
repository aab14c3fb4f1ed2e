"""Writing a :class:`~driftsheet.workbook.plan.WritePlan` into a workbook package, changing
only what driftsheet owns.

* driftsheet's own sheets are written whole (with their drawings, charts and pictures); a
  sheet of that name that driftsheet did not create is never touched: the run stops first;
* on the user's sheets only the Results cells driftsheet writes are replaced, and those it
  wrote last time and writes no more are removed;
* the scatter chart joins the main sheet's drawing as an anchor named "driftsheet: ...";
* the sheet list, defined names, content types, relationships and styles get the entries
  these need, and the record of what driftsheet owns is updated.

Every other part comes back byte-identical.
"""
from __future__ import annotations

from dataclasses import replace

from ..errors import DriftsheetError
from ..outputs.style import LINE_WIDTH_PT, MARKER_SIZE
from . import layout as L
from ..xlsx import a1
from ..xlsx.drawing import (anchor_name, anchor_rids, anchors, chart_anchor, chart_xml, drawing_xml, picture_anchor,
                            replace_anchors)
from ..xlsx.package import CT, REL_CHART, REL_DRAWING, REL_IMAGE, DefinedName, Package
from .cells import Sheet
from .looks import LOOKS
from .plan import WritePlan
from .ownership import (check_sheets, claim_problem, main_sheet_names, marked, record_written, results_claim,
                        rows_to_read, shifts_of)
from .record import Record, first_row, read_record, results_cells, sheet_values, source_key
from .sheet_notes import digest, found_on, written_of
from ..xlsx.sheetxml import (as_many_pages_tall, cell_xml, column_widths, patch_cells, patch_merges, print_extent,
                       replaces_formula, worksheet_xml)
from ..xlsx.styles import Styles
from ..xlsx.wrap import DEFAULT_WIDTH, merges, row_heights

REL_STYLES = "http://schemas.openxmlformats.org/officeDocument/2006/relationships/styles"
#: How every chart and picture driftsheet writes is named ("driftsheet: " and its title), which is
#: how a rerun finds and replaces exactly its own in a drawing of the user's.
OUR_NAME = "driftsheet: "
#: Titles of the charts driftsheet 0.1 put on the main sheet, which had no "driftsheet: " name.
LEGACY_CHART_TITLES = (b"Landing scatter around the sub-apogee point",)


class StylesPart:
    """The package's styles.xml as :class:`Styles`, saved back only if it changed."""

    def __init__(self, pkg: Package):
        self.pkg = pkg
        wb = pkg.workbook_part
        rel = next((r for r in pkg.rels(wb) if r.type == REL_STYLES), None)
        if rel is None:
            self.part = "xl/styles.xml"
            pkg.add_rel(wb, REL_STYLES, self.part)
        else:
            self.part = rel.target
        self.styles = Styles(pkg.get(self.part), LOOKS)

    def xf(self, tag: str, fmt: str = "General", align: str | None = None) -> int:
        return self.styles.xf(tag, fmt, align)

    def save(self) -> None:
        if self.styles.changed or self.part not in self.pkg:
            self.pkg.set(self.part, self.styles.xml, CT["styles"])


def _style_map(sheet: Sheet, styles: StylesPart, tall=()):
    """Every style the sheet uses, added before its rows are streamed: a wrapped cell's and
    (on a row ``tall`` rows) every cell's at the top of its row."""
    cache = {}
    keys = {(c.style, c.fmt, align_of(c, tall)) for c in sheet.cells}
    keys |= {(tag, "General", align) for tag in ("header", "unit") for align in (None, "wrap")}
    for t in sheet.tables:
        keys |= {("value", f, None) for f in t.formats}
    for k in sorted(keys, key=lambda k: (k[0], k[1], k[2] or "")):  # a set's order differs between processes
        cache[k] = styles.xf(*k)
    return lambda tag, fmt, align=None: cache[(tag, fmt, align)]


def align_of(cell, tall=()) -> str | None:
    """How ``cell`` aligns: wrapped at the top of its row, at the top of a row taller than a
    line (beside a wrapped cell), or Excel's default."""
    return "wrap" if cell.wrap else "top" if cell.row in tall else None


def subparts(pkg: Package, part: str) -> set[str]:
    """Every part reachable from ``part`` through relationships (not ``part`` itself)."""
    out, todo = set(), [part]
    while todo:
        p = todo.pop()
        for r in pkg.rels(p):
            if not r.external and r.target not in out and r.target != part and r.target in pkg:
                out.add(r.target)
                todo.append(r.target)
    return out


def delete_tree(pkg: Package, parts: set[str], keep_referenced_from: str | None = None) -> None:
    """Delete ``parts`` unless a part outside them (and outside their owner) refers to one."""
    outside = set()
    for p in list(pkg.parts):
        if p in parts or p == keep_referenced_from or p.endswith(".rels"):
            continue
        outside |= {r.target for r in pkg.rels(p)}
    for p in parts - outside:
        pkg.delete(p)


def write_sheet(pkg: Package, sheet: Sheet, styles: StylesPart) -> str:
    """Write driftsheet's sheet ``sheet`` whole (creating it, or replacing its old content
    and drawing); returns its part name."""
    part = pkg.sheet_part(sheet.name)
    if part:
        old = subparts(pkg, part)
        for r in pkg.rels(part):
            pkg.remove_rel(part, r.id)
        delete_tree(pkg, old, part)
    else:
        part = pkg.unused_name("xl/worksheets/sheet{}.xml")
        pkg.set(part, b"", CT["worksheet"])
        pkg.add_sheet(sheet.name, part, sheet.state)
    drawing_rid = None
    if sheet.charts or sheet.images:
        dpart = pkg.unused_name("xl/drawings/drawing{}.xml")
        pkg.set(dpart, b"", CT["drawing"])
        items = []
        for i, ch in enumerate(sheet.charts):
            cpart = pkg.unused_name("xl/charts/chart{}.xml")
            pkg.set(cpart, chart_xml(ch, MARKER_SIZE, LINE_WIDTH_PT), CT["chart"])
            items.append(chart_anchor(ch.anchor, ch.size_cm, pkg.add_rel(dpart, REL_CHART, cpart), i + 2,
                                      OUR_NAME + ch.title))
        for j, (anchor, png) in enumerate(sheet.images):
            ipart = pkg.unused_name("xl/media/image{}.png")
            pkg.set(ipart, png)
            pkg.ensure_default("png", CT["png"])
            items.append(picture_anchor(anchor, png, pkg.add_rel(dpart, REL_IMAGE, ipart), len(items) + 2,
                                        f"{OUR_NAME}{sheet.name} picture {j + 1}"))
        pkg.set(dpart, drawing_xml(items), CT["drawing"])
        drawing_rid = pkg.add_rel(part, REL_DRAWING, dpart)
    style_of = _style_map(sheet, styles, sheet.row_heights())
    pkg.set(part, worksheet_xml(sheet, style_of, drawing_rid), CT["worksheet"])
    pkg.set_sheet_state(sheet.name, sheet.state)
    return part


def print_setup_of(sheet: Sheet) -> L.PrintSetup | None:
    """How ``sheet`` prints: its declared setup, and on one of driftsheet's own sheets without
    a print area the area of what it wrote, charts included (a sheet the user types into, as
    Flights, keeps none: rows added there print too)."""
    ps = sheet.print_setup
    if ps and not ps.area and sheet.name in L.OWNED_SHEETS:
        ps = replace(ps, area=f"A1:{a1.ref(*print_extent(sheet))}")
    return ps


def print_names(pkg: Package, sheet: Sheet) -> dict:
    """The sheet's print area and print titles as local defined names (None to remove)."""
    names = [s.name for s in pkg.sheets()]
    idx = names.index(sheet.name)
    ps = print_setup_of(sheet)
    area = a1.qualified(sheet.name, ps.area) if ps and ps.area else None
    # Excel writes the columns first: 'Sheet'!$A:$A,'Sheet'!$1:$2
    titles = ",".join(a1.qualified(sheet.name, t) for t in (ps.title_cols, ps.title_rows) if t) if ps else ""
    titles = titles or None
    return {("_xlnm.Print_Area", idx): DefinedName("_xlnm.Print_Area", idx, area) if area else None,
            ("_xlnm.Print_Titles", idx): DefinedName("_xlnm.Print_Titles", idx, titles) if titles else None}


def check_ownership(pkg: Package, names: list[str], record: Record, book: str) -> None:
    """Stop, changing nothing, where a sheet driftsheet would write is one the user made."""
    check_sheets([s.name for s in pkg.sheets()], names, record, lambda n: first_row(pkg, n), book)


def _is_ours(pkg: Package, dpart: str, anchor: bytes) -> bool:
    if anchor_name(anchor).startswith(OUR_NAME):
        return True
    for rid in anchor_rids(anchor):
        rel = pkg.rel_by_id(dpart, rid)
        if rel and rel.type == REL_CHART and any(t in (pkg.get(rel.target) or b"") for t in LEGACY_CHART_TITLES):
            return True
    return False


def remove_main_charts(pkg: Package, main_part: str) -> None:
    """Take driftsheet's charts off the main sheet's drawing (an older driftsheet's scatter:
    it is on Landing Points now), leaving every shape of the user's."""
    drel = next((r for r in pkg.rels(main_part) if r.type == REL_DRAWING), None)
    if drel is None:
        return
    dpart = drel.target
    xml = pkg.get(dpart)
    ours = [a for a in anchors(xml) if _is_ours(pkg, dpart, a.group(0))]
    for a in ours:
        for rid in anchor_rids(a.group(0)):
            rel = pkg.rel_by_id(dpart, rid)
            pkg.remove_rel(dpart, rid)
            if rel and not rel.external:
                delete_tree(pkg, {rel.target} | subparts(pkg, rel.target), dpart)
    pkg.set(dpart, replace_anchors(xml, ours, []))


def write_owned_sheets(pkg: Package, sheets: list[Sheet], book: str = "the workbook",
                       flown: dict[str, str] | None = None) -> list[str]:
    """Write driftsheet's own ``sheets`` (a Calibration sheet, a Forecast sheet ...) into a
    book, never over a sheet of the user's, and record them as driftsheet's (with ``flown``,
    the inputs a sheet was made from, :func:`driftsheet.workbook.stale.flown_inputs`).
    Returns notes on the record's claims that were ignored."""
    record = read_record(pkg, a1.rc(L.RESULTS.anchor))
    check_ownership(pkg, [s.name for s in sheets], record, book)
    styles = StylesPart(pkg)
    names: dict = {}
    kept = []
    for sheet in sheets:
        kept += write_own_sheet(pkg, sheet, record, styles)
        names.update(print_names(pkg, sheet))
    record.flown.update(flown or {})
    write_record(pkg, record, styles)
    pkg.set_defined_names(names)
    styles.save()
    return list(record.problems) + kept


def write_own_sheet(pkg: Package, sheet: Sheet, record: Record, styles: StylesPart) -> list[str]:
    """One of driftsheet's sheets written whole, with its marker and Notes column, and what
    the user typed on the sheet it replaces carried into that column
    (:mod:`driftsheet.workbook.sheet_notes`); the record learns what it wrote. Returns the
    note that says what was moved (none where nothing was)."""
    found = found_on(pkg, sheet.name, record.written.get(sheet.name))
    final = marked(sheet, found.notes)
    write_sheet(pkg, final, styles)
    record.sheets.add(sheet.name)
    record.marked.add(sheet.name)
    record.written[sheet.name] = written = written_of(final)
    said = found.said(sheet.name, written.notes_at[1])
    return [said] if said else []


def _claim(pkg: Package, record: Record, anchor: tuple[int, int], writes_at: set, book: str):
    """What the run may clear on the main sheet, and whether it must stop (see
    :func:`~driftsheet.workbook.ownership.results_claim`)."""
    main_part = pkg.sheet_part(L.MAIN_SHEET)
    if main_part is None:
        raise DriftsheetError(f"{book}: has no sheet '{L.MAIN_SHEET}'")
    at, inputs = main_sheet_names((d.name, d.text) for d in pkg.defined_names() if d.local_sheet_id is None)
    shifts = shifts_of(record, anchor, lambda n: at.get(n.lower()))
    current = sheet_values(pkg, main_part, rows_to_read(record, writes_at, shifts))
    claim = results_claim(record, writes_at, current, set(inputs), shifts)
    problem = claim_problem(claim, current, book, lambda p: f"the input '{inputs[p]}'")
    if problem:
        raise DriftsheetError(problem)
    return main_part, claim


def ownership_notes(pkg: Package, anchor: tuple[int, int], book: str = "the workbook") -> list[str]:
    """Before a run: what the book's record claims that will be ignored, in words (the same
    notes :func:`write_plan` returns), so that they go into the results too."""
    record = read_record(pkg, anchor)
    return list(record.problems) + _claim(pkg, record, anchor, results_cells(anchor), book)[1].notes


def write_plan(pkg: Package, plan: WritePlan, book: str = "the workbook", extra_names: dict | None = None) -> list[str]:
    """Apply ``plan`` to ``pkg``. Returns notes for the user: the record's claims that were
    ignored (see :mod:`driftsheet.workbook.ownership`)."""
    record = read_record(pkg, plan.results_anchor)
    owned_names = [s.name for s in plan.sheets]
    check_ownership(pkg, owned_names, record, book)
    main_part, claim = _claim(pkg, record, plan.results_anchor, {(c.row, c.col) for c in plan.results_cells}, book)
    styles = StylesPart(pkg)
    names: dict = legacy_names(pkg)
    kept = []
    for sheet in plan.sheets:
        kept += write_own_sheet(pkg, sheet, record, styles)
        names.update(print_names(pkg, sheet))

    heights = main_row_heights(plan.results_cells, pkg.get(main_part))
    writes = {}
    for c in plan.results_cells:
        writes[(c.row, c.col)] = cell_xml(a1.ref(c.row, c.col), c.value,
                                          styles.xf(c.style, c.fmt, align_of(c, heights)))
    had = bool(record.claimed(L.MAIN_SHEET))
    patch_sheet(pkg, main_part, writes, claim.clear, heights, merges(plan.results_cells))
    record_written(record, plan.results_anchor, plan.results_cells, plan.flown)
    if record.legacy or had:
        remove_main_charts(pkg, main_part)

    for name, (sheet, r, c) in plan.names.items():
        names[(name, None)] = DefinedName(name, None, a1.qualified(sheet, a1.ref(r, c)))
    names.update(extra_names or {})
    write_record(pkg, record, styles)
    pkg.set_defined_names(names)
    styles.save()
    return list(record.problems) + claim.notes + kept


def legacy_names(pkg: Package) -> dict:
    """driftsheet 0.1's defined names renamed (``f214`` -> ``f214_input``, same cells)."""
    from ..model.inputs import LEGACY_KEYS
    have = {d.name.lower(): d for d in pkg.defined_names() if d.local_sheet_id is None}
    out = {}
    for old, new in LEGACY_KEYS.items():
        if old in have and new not in have:
            out[(old, None)] = None
            out[(new, None)] = DefinedName(new, None, have[old].text)
    return out


def patch_sheet(pkg: Package, part: str, writes: dict, clears=(), heights=None, merged=None) -> None:
    """Replace and remove single cells of a user's sheet (see :func:`sheetxml.patch_cells`),
    set the heights of ``heights``' rows, and (``merged``, a list) replace the merged ranges
    that start at a cell written or cleared with those; where a formula goes, the calculation
    chain goes with it (Excel rebuilds it)."""
    xml = pkg.get(part)
    if replaces_formula(xml, set(writes) | set(clears)):
        pkg.drop_calc_chain()
    xml = patch_cells(xml, writes, clears, heights)
    if merged is not None:
        xml = patch_merges(xml, set(writes) | set(clears), merged)
    if heights:
        xml = as_many_pages_tall(xml)
    pkg.set(part, xml)


def main_row_heights(results_cells, sheet_xml: bytes) -> dict[int, float]:
    """The height (pt) every row of the main sheet that holds a wrapped result of more than one
    line needs to show it whole, in the columns as wide as the sheet has them (a book of an
    older template, or one whose columns the user changed, has other widths than the layout's):
    :func:`sheetxml.patch_cells` raises a row to it, never lowers one (the template's rows
    already hold its wrapped units and notes)."""
    widths, default = column_widths(sheet_xml, DEFAULT_WIDTH)
    return row_heights(list(results_cells), widths, default)


def stamp_copy(pkg: Package, source) -> None:
    """Record in ``pkg``, a copy about to be saved as -o, the book it is written from
    (:func:`~driftsheet.workbook.record.source_key`), so that writing it again from that
    book needs no --force (:func:`driftsheet.workbook.targets.check_targets`)."""
    record = read_record(pkg, a1.rc(L.RESULTS.anchor))
    record.source = source_key(source)
    styles = StylesPart(pkg)
    write_record(pkg, record, styles)
    styles.save()


def write_record(pkg: Package, record: Record, styles: StylesPart) -> None:
    """The record on its very hidden sheet; and what every write into a book needs: the
    user's formulas recalculated on opening, no hidden sheet as the active tab."""
    record.legacy = False
    record.sheets.add(L.RECORD_SHEET)
    for name, w in record.written.items():   # the sheets written now: their XML as it is
        if w.digest == "":
            part = pkg.sheet_part(name)
            w.digest = digest(pkg.get(part)) if part and part in pkg else None
    write_sheet(pkg, record.to_sheet(), styles)
    pkg.recalculate_on_load()
    pkg.show_visible_sheets()
