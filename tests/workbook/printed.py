"""What a book's sheets print, read back from LibreOffice's PDF of it with PDFium: which pages
each sheet took (by the footer driftsheet writes on every page: the sheet's name, "Page n of
N"), the type sizes there, every text drawn cut, and each text cell of a print area found on
its sheet's pages.

A text LibreOffice cannot fit (a value wider than its cell with a neighbour beside it, a line
past the print area's edge) is drawn whole under a clipping path the size of its room, so the
PDF's text holds every character while the paper shows "set to the apog": a text object that
reaches past its clip, or past the page, is a cut text.

Beside a cell that holds a number LibreOffice draws only the characters that fit ("forecast,
Ga"), with no clip, and the text may be whole elsewhere on the page (the Verification sheet's
per-flight table printed so while the models' table above it held the name whole): a one-line
text is also measured against its room, as Excel lays it out (:func:`cut_by_neighbours`)."""
from __future__ import annotations

import ctypes
import re
from dataclasses import dataclass
from pathlib import Path

from helpers import read_book, small_text

from driftsheet.xlsx import a1

FOOTER = re.compile(r"^(.*?) Page\s*\d+\s*of\s*\d+")
#: How far (pt) a text may reach past its clip or the page before it is called cut: a
#: glyph's side bearing.
SLACK_PT = 0.75


@dataclass(frozen=True)
class Printed:
    """A PDF's pages: each page's text (PDFium's, with the spaces and breaks it infers) and
    the texts drawn cut on it (by a clip or the page's edge)."""

    texts: list[str]
    cut: list[list[str]]


def _clip_box(obj) -> tuple[float, float, float, float] | None:
    """The bounding box (left, bottom, right, top; pt) of a page object's clipping path."""
    import pypdfium2.raw as raw
    cp = raw.FPDFPageObj_GetClipPath(obj.raw)
    if not cp:
        return None
    xs, ys = [], []
    x, y = ctypes.c_float(), ctypes.c_float()
    for i in range(raw.FPDFClipPath_CountPaths(cp)):
        for j in range(raw.FPDFClipPath_CountPathSegments(cp, i)):
            raw.FPDFPathSegment_GetPoint(raw.FPDFClipPath_GetPathSegment(cp, i, j), ctypes.byref(x), ctypes.byref(y))
            xs.append(x.value)
            ys.append(y.value)
    return (min(xs), min(ys), max(xs), max(ys)) if xs else None


def _text_of(obj, textpage) -> str:
    import pypdfium2.raw as raw
    n = raw.FPDFTextObj_GetText(obj.raw, textpage.raw, None, 0)
    buf = (ctypes.c_ushort * max(n, 1))()
    raw.FPDFTextObj_GetText(obj.raw, textpage.raw, buf, n * 2)
    return bytes(buf).decode("utf-16-le").rstrip("\x00")


def read_printed(pdf: Path) -> Printed:
    """The text of each page of ``pdf`` and the texts drawn cut there."""
    import pypdfium2 as pdfium
    import pypdfium2.raw as raw
    doc = pdfium.PdfDocument(pdf)
    texts, cut = [], []
    try:
        for page in doc:
            tp = page.get_textpage()
            texts.append(tp.get_text_range())
            width, height = page.get_size()
            here = []
            for obj in page.get_objects(filter=[raw.FPDF_PAGEOBJ_TEXT], max_depth=8):
                l, b, r, t = obj.get_bounds()
                box = _clip_box(obj)
                past_clip = box is not None and (l < box[0] - SLACK_PT or r > box[2] + SLACK_PT)
                past_page = l < -SLACK_PT or r > width + SLACK_PT or b < -SLACK_PT or t > height + SLACK_PT
                if past_clip or past_page:
                    here.append(_text_of(obj, tp))
            cut.append(here)
    finally:
        doc.close()
    return Printed(texts, cut)


def sheet_of_pages(texts: list[str]) -> list[str]:
    """The sheet each page prints, from its footer (drawn first on LibreOffice's pages)."""
    out = []
    for t in texts:
        m = FOOTER.match(" ".join(t.split()))
        out.append(m.group(1) if m else "")
    return out


def _squeeze(text: str) -> str:
    return "".join(text.split())


def _words_in_order(value: str, tokens: list[str]) -> bool:
    """Whether ``value``'s words are all among ``tokens`` (a page's words, in reading order),
    in their order: a text wrapped in its cell is read with the row's other cells between its
    lines. A word may be split over tokens that follow each other (broken at a line's end)."""
    at = 0
    for word in value.split():
        while at < len(tokens):
            j, built = at, ""
            while j < len(tokens) and len(built) < len(word) and word.startswith(built + tokens[j]):
                built += tokens[j]
                j += 1
            at = j if built == word else at + 1
            if built == word:
                break
        else:
            return False
    return True


def print_areas(book: Path) -> dict[str, tuple[int, int, int, int] | None]:
    """Each visible sheet's print area (first row, first column, last row, last column), None
    for a sheet that prints what it holds, from the book's defined names."""
    from driftsheet.xlsx.package import Package
    pkg = Package.from_bytes(Path(book).read_bytes())
    sheets = pkg.sheets()
    areas = {(d.local_sheet_id): d.text for d in pkg.defined_names() if d.name == "_xlnm.Print_Area"}
    out = {}
    for i, sh in enumerate(sheets):
        if sh.state not in (None, "visible"):
            continue
        text = areas.get(i)
        out[sh.name] = a1.span(text.rsplit("!", 1)[1]) if text else None
    return out


def print_area_cells(ws, area) -> list[tuple[str, str]]:
    """(cell, text) of every text cell in ``area`` of the sheet (the whole sheet for None)."""
    from openpyxl.utils import get_column_letter
    r0, c0, r1, c1 = area or (1, 1, None, None)
    out = []
    for r, row in enumerate(ws.iter_rows(min_row=r0, max_row=r1, min_col=c0, max_col=c1, values_only=True), start=r0):
        for c, v in enumerate(row, start=c0):
            if isinstance(v, str) and v.strip():
                out.append((f"{get_column_letter(c)}{r}", v))
    return out


#: The pixels of a column that its text may not use (ECMA-376 Part 1, 18.3.1.13, the column
#: width: "5 pixels of padding", 2 on each side and 1 for the gridline).
CELL_PADDING_PX = 5
_FONTS: dict = {}


def text_width_px(text: str, size_pt: float, bold: bool) -> float:
    """The advance width of ``text`` (px at 96 dpi) in Carlito (Calibri's metrics) at
    ``size_pt``, from the font file itself (PIL's FreeType), independent of driftsheet's own
    table of widths (driftsheet.xlsx.wrap)."""
    from PIL import ImageFont
    key = (size_pt, bold)
    if key not in _FONTS:
        import subprocess
        style = "Carlito:bold" if bold else "Carlito:regular"
        path = subprocess.run(["fc-match", "-f", "%{file}", style], capture_output=True, text=True).stdout
        _FONTS[key] = ImageFont.truetype(path, size_pt * 96 / 72 * 16)   # 16×: sub-pixel advances
    return _FONTS[key].getlength(text) / 16


def _sheet_geometry(pkg, name: str):
    """A sheet's column widths (characters; 0 for a hidden column), its default width, its
    merged ranges and hidden rows, from its XML."""
    xml = pkg.get(pkg.sheet_part(name)).decode("utf-8")
    m = re.search(r'<(?:\w+:)?sheetFormatPr\b[^>]*?\bdefaultColWidth="([\d.]+)"', xml)
    default = float(m.group(1)) if m else 8.43
    widths = {}
    for col in re.finditer(r"<(?:\w+:)?col\b([^>]*)>", xml):
        a = dict(re.findall(r'(\w+)="([^"]*)"', col.group(1)))
        for c in range(int(a["min"]), int(a["max"]) + 1):
            widths[c] = 0.0 if a.get("hidden") in ("1", "true") else float(a.get("width", default))
    merged = [_span(ref) for ref in re.findall(r'<(?:\w+:)?mergeCell\b[^>]*\bref="([^"]+)"', xml)]
    hidden = {int(r) for r in re.findall(r'<(?:\w+:)?row\b[^>]*?\br="(\d+)"[^>]*?\bhidden="(?:1|true)"', xml)}
    return widths, default, merged, hidden


def _span(ref: str) -> tuple[int, int, int, int]:
    return a1.span(ref) if ":" in ref else (*a1.rc(ref), *a1.rc(ref))


def cut_by_neighbours(book: Path, wb=None) -> list[str]:
    """Every one-line text cell of a print area (not wrapped, no line break) wider than its
    room as Excel lays a cell out: its own column (or its merged range) less the padding, and,
    as it overflows, the empty cells beside it (to the right for a text aligned left or not
    aligned, to the left for one aligned right, both ways for one centred), up to the print
    area's edge. A neighbour that holds anything, a number too, stops it: the text prints cut.
    ``wb``: the book as :func:`helpers.read_book` reads it, if read already."""
    from driftsheet.xlsx.package import Package
    pkg = Package.from_bytes(Path(book).read_bytes())
    wb = wb or read_book(book)
    out = []
    for name, area in print_areas(book).items():
        r0, c0, r1, c1 = area or (1, 1, None, None)
        filled = {(c.row, c.column): c for row in wb[name].iter_rows(min_row=r0, max_row=r1, min_col=c0, max_col=c1)
                  for c in row if c.value is not None and c.value != ""}
        out += _SheetRoom(name, filled, *_sheet_geometry(pkg, name), c0, c1).cuts()
    return out


@dataclass
class _SheetRoom:
    """The room each cell's text has on one sheet (:func:`cut_by_neighbours`)."""

    name: str
    filled: dict
    widths: dict
    default: float
    merged: list
    hidden: set
    first_col: int
    last_col: int | None     # the print area's; None: the sheet prints all it holds

    def __post_init__(self):
        self.covered = {(r, c) for a, b, y, z in self.merged for r in range(a, y + 1) for c in range(b, z + 1)}
        self.merges = {(a, b): (b, z) for a, b, y, z in self.merged}
        # past the last filled column there is room (with no print area a text prints whole to
        # the page's edge, where read_printed sees it cut)
        self.edge = self.last_col or max((c for _, c in self.filled), default=self.first_col) + 1

    def px(self, col: int) -> int:
        from driftsheet.xlsx.wrap import column_px
        return column_px(self.widths.get(col, self.default))

    def spill(self, r: int, col: int, step: int, need: float) -> float:
        """The empty cells' room beside (r, col), ``step`` a column at a time, as far as needed."""
        room, k = 0.0, col + step
        while room < need and self.first_col <= k and (r, k) not in self.filled and (r, k) not in self.covered:
            if k > self.edge:
                return room if self.last_col else float("inf")
            room += self.px(k)
            k += step
        return room

    def room(self, r: int, col: int, need: float, align: str | None) -> float | None:
        """The pixels the text of (r, col) may take (None: an alignment not judged here)."""
        own = self.px(col)
        if (r, col) in self.merges:
            first, last = self.merges[(r, col)]
            return sum(self.px(k) for k in range(first, last + 1))
        if align in (None, "general", "left"):
            return own + self.spill(r, col, 1, need - own)
        if align == "right":
            return own + self.spill(r, col, -1, need - own)
        if align == "center":
            half = (need - own) / 2
            return own + 2 * min(self.spill(r, col, 1, half), self.spill(r, col, -1, half))
        return None

    def cuts(self) -> list[str]:
        out = []
        for (r, col), cell in self.filled.items():
            value, al = cell.value, cell.alignment
            if (not isinstance(value, str) or al.wrap_text or al.shrink_to_fit or al.text_rotation
                    or "\n" in value or r in self.hidden or self.px(col) == 0
                    or ((r, col) in self.covered and (r, col) not in self.merges)):
                continue
            need = text_width_px(value, float(cell.font.sz or 11), bool(cell.font.b)) + CELL_PADDING_PX
            room = self.room(r, col, need, al.horizontal)
            if room is not None and need > room:
                out.append(f"{self.name}!{cell.coordinate} cut by its neighbour: {value[:60]!r} is "
                           f"{need - CELL_PADDING_PX:.0f} px in {room - CELL_PADDING_PX:.0f} px")
        return out


def printing_problems(book: Path, pdf: Path, floor: float = 7.0) -> list[str]:
    """Every way ``book``'s sheets fail to print whole at ``floor`` pt or more on ``pdf``: a
    visible sheet with no page, type under the floor, a text drawn cut or wider than its room
    (:func:`cut_by_neighbours`), '###' for a number too
    wide for its column, a text cell of a print area whose text is not on its sheet's pages,
    whole or (wrapped, its lines read between the row's other cells) word by word in order
    (the characters PDFium cannot name, as the glyph ◀ of a fallback font, left out)."""
    printed = read_printed(pdf)
    sheets = sheet_of_pages(printed.texts)
    problems = [f"{sheets[page - 1]} page {page}: {size:.1f} pt: {text[:50]}"
                for page, size, text in small_text(pdf, floor)]
    for i, texts in enumerate(printed.cut):
        problems += [f"{sheets[i]} page {i + 1}: printed cut: {t[:70]!r}" for t in texts]
    wb = read_book(book)
    problems += cut_by_neighbours(book, wb)
    for name, area in print_areas(book).items():
        ws = wb[name]
        mine = [t for t, s in zip(printed.texts, sheets) if s == ws.title]
        if not mine:
            problems.append(f"{ws.title}: no page printed")
            continue
        joined = _squeeze("".join(mine))
        tokens = " ".join(mine).split()
        if "###" in joined:
            problems.append(f"{ws.title}: '###' printed (a number wider than its column)")
        for ref, value in print_area_cells(ws, area):
            parts = value.split("◀")
            if not (all(_squeeze(part) in joined for part in parts)
                    or all(_words_in_order(part, tokens) for part in parts)):
                problems.append(f"{ws.title}!{ref} not printed: {value[:70]!r}")
    return problems
