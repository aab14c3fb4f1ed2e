"""Worksheet XML: a sheet written whole, and single cells changed on a sheet that belongs
to the user.

A sheet written whole (a :class:`~driftsheet.workbook.cells.Sheet`, say: loose cells, tables
of columns, a print setup) has its rows streamed: runs of rows of the same shape (the same
tables present in full, no loose cells) are formatted a chunk at a time with one template,
so a million rows take seconds. On a user's sheet only the cells asked for are replaced or
removed; every other row and cell keeps its exact text.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from itertools import chain
from typing import Any, Callable, Iterable, Iterator, Sequence

import numpy as np

from . import a1
from .described import CellLike, PrintSetupLike, SheetLike, ValidationLike
from .fastrows import fits, numeric_rows, whole_numbers
from .numfmt import is_date_format
from .wrap import DEFAULT_WIDTH, merges
from .xmltext import XML_DECL, esc, found, num

StyleOf = Callable[..., int]     # (tag, number format[, alignment]) -> the cell format's index
MAIN_NS = "http://schemas.openxmlformats.org/spreadsheetml/2006/main"
R_NS = "http://schemas.openxmlformats.org/officeDocument/2006/relationships"
#: Significant digits of the numbers in a table's columns (relative error < 5e-10); a date's
#: serial is written to 15, a loose cell's number (:func:`cell_xml`) exact unless asked.
DATA_DIGITS = 10


def cell_xml(ref: str, value, style: int, exact: bool = True, fmt: str = "General") -> str:
    """One ``<c>``: text inline, numbers exact (or to :data:`DATA_DIGITS`), booleans, or an
    empty styled cell for None. A number that is not finite is written as an empty cell."""
    s = f' s="{style}"' if style else ""
    if value is None:
        return f'<c r="{ref}"{s}/>'
    if isinstance(value, (bool, np.bool_)):
        return f'<c r="{ref}"{s} t="b"><v>{int(bool(value))}</v></c>'
    if isinstance(value, str):
        space = ' xml:space="preserve"' if value != value.strip() else ""
        return f'<c r="{ref}"{s} t="inlineStr"><is><t{space}>{esc(value, quote=False)}</t></is></c>'
    x = float(value)
    if not math.isfinite(x):
        return f'<c r="{ref}"{s}/>'
    return f'<c r="{ref}"{s}><v>{num(value, None if exact else DATA_DIGITS)}</v></c>'


# ---------------------------------------------------------------------- streaming rows
def _number_spec(values, fmt: str) -> str:
    """How a column's numbers are written: whole numbers exactly, dates and times to every
    digit, other numbers to :data:`DATA_DIGITS` significant digits (never truncated to the
    digits the format shows)."""
    if isinstance(values, np.ndarray) and values.dtype.kind in "iub":
        return "%d"
    return "%.15g" if is_date_format(fmt) else f"%.{DATA_DIGITS}g"   # a date's serial: 10 digits lose a second


def as_written(value: float, fmt: str) -> float:
    """``value`` as a data column of number format ``fmt`` writes it, read back (a date to
    15 significant digits, another number to :data:`DATA_DIGITS`): a chart's axis bound in
    the cells' own rounding, so that a bound taken from a cell's value holds that cell (a
    bound written to 17 digits, 46550.333333333336, lay a hair inside the cell's
    46550.3333333333, and the point fell off the axis)."""
    return float(_number_spec(np.array([float(value)]), fmt) % value)


def _template(letter: str | None, st: int, text: bool, spec: str) -> str:
    r = f' r="{letter}%d"' if letter else ""
    s = f' s="{st}"' if st else ""
    if text:
        return f'<c{r}{s} t="inlineStr"><is><t>%s</t></is></c>'
    return f'<c{r}{s}><v>{spec}</v></c>'


def _column(values, fmt: str) -> tuple[list, bool, bool]:
    """(values as text-ready Python values, is text, every value present and finite)."""
    if isinstance(values, np.ndarray) and values.dtype != object:
        arr = values.astype(float) if values.dtype.kind in "iub" else values
        ok = bool(np.all(np.isfinite(arr))) if arr.dtype.kind == "f" else True
        vals = values.tolist()
        if not ok:
            vals = [v if math.isfinite(v) else None for v in vals]
        return vals, False, ok
    vals = list(values)
    text = fmt == "@" or bool(vals and isinstance(vals[0], str))
    if text:
        return [None if v is None else esc(str(v), quote=False) for v in vals], True, all(v is not None for v in vals)
    clean = [v if v is not None and math.isfinite(float(v)) else None for v in vals]
    return clean, False, all(v is not None for v in clean)


def check_cells(sheet: SheetLike) -> None:
    """Refuse a sheet that would write one cell twice: two tables over each other, or a loose
    cell on a table or on another loose cell. Excel repairs such a file, deleting what it
    cannot place; a bug in a layout must stop the run instead."""
    boxes = []
    for t in sheet.tables:
        boxes.append((t.row, t.col, t.first_data_row + max(t.nrows, 1) - 1, t.col + len(t.columns) - 1, t.header))
    for i, (r0, c0, r1, c1, h) in enumerate(boxes):
        for (s0, d0, s1, d1, g) in boxes[:i]:
            if r0 <= s1 and s0 <= r1 and c0 <= d1 and d0 <= c1:
                raise ValueError(f"sheet '{sheet.name}': the tables headed {h[0]!r} and {g[0]!r} overlap "
                                 f"({a1.column_letters(max(c0, d0))}{max(r0, s0)})")
    covered = {(r, c): (r, c0) for r, c0, c1 in merges(sheet.cells) for c in range(c0 + 1, c1 + 1)}
    for c in sheet.cells:
        if (c.row, c.col) in covered and c.value is not None:
            raise ValueError(f"sheet '{sheet.name}': cell {a1.column_letters(c.col)}{c.row} lies under the merged cell "
                             f"{a1.ref(*covered[(c.row, c.col)])}")
    seen: set[tuple[int, int]] = set()
    for c in sheet.cells:
        at = (c.row, c.col)
        if at in seen:
            raise ValueError(f"sheet '{sheet.name}': cell {a1.column_letters(c.col)}{c.row} is written twice")
        seen.add(at)
        for r0, c0, r1, c1, h in boxes:
            if r0 <= c.row <= r1 and c0 <= c.col <= c1:
                raise ValueError(f"sheet '{sheet.name}': cell {a1.column_letters(c.col)}{c.row} lies on the table headed "
                                 f"{h[0]!r}")


@dataclass(frozen=True)
class _Col:
    """One column of a table, ready to be written: where its data start, its values, and how
    each is formatted; ``full`` where every value is present and finite."""

    first: int
    col: int
    letter: str
    style: int
    values: list
    text: bool
    spec: str
    full: bool
    raw: np.ndarray | None = None   # the numpy array the values came from, where numpy may format them


def rows_xml(sheet: SheetLike, style_of: StyleOf) -> Iterator[bytes]:
    """The ``<row>`` elements of a sheet written whole: its loose cells and its tables' header,
    units and data rows, in order (:func:`check_cells` first). The rows are cut where a
    column starts or ends or a loose cell sits; between the cuts, where every column that
    is there is full, rows are formatted a chunk at a time with one template (a million
    landings' rows in seconds); elsewhere one at a time."""
    check_cells(sheet)
    heights = sheet.row_heights()
    loose: dict[int, list] = {}
    for cell in sheet.cells:
        align = "wrap" if cell.wrap else "top" if cell.row in heights else None
        loose.setdefault(cell.row, []).append((cell.col, cell.value, style_of(cell.style, cell.fmt, align)))
    columns: list[_Col] = []
    for t in sheet.tables:   # a heading on a row made taller wraps in its column
        head, unit = ("wrap" if t.row in heights else None), ("wrap" if t.row + 1 in heights else None)
        for j, (h, u) in enumerate(zip(t.header, t.units)):
            loose.setdefault(t.row, []).append((t.col + j, h, style_of("header", "General", head)))
            loose.setdefault(t.row + 1, []).append((t.col + j, u or None, style_of("unit", "General", unit)))
        for j, (values, fmt) in enumerate(zip(t.columns, t.formats)):
            fast = fits(values) and not is_date_format(fmt)
            vals, text, ok = (values, False, True) if fast else _column(values, fmt)
            columns.append(_Col(t.first_data_row, t.col + j, a1.column_letters(t.col + j), style_of("value", fmt), vals,
                                text, _number_spec(values, fmt), ok, values if fast else None))
    last = max([c.first + len(c.values) - 1 for c in columns] + list(loose) + [0])
    cuts = {1, last + 1}
    for c in columns:
        cuts |= {c.first, c.first + len(c.values)}
    for r in loose:
        cuts |= {r, r + 1}
    edges = sorted(c for c in cuts if 1 <= c <= last + 1)
    for lo, hi in zip(edges, edges[1:]):
        present = sorted((c for c in columns if c.first <= lo < c.first + len(c.values)), key=lambda c: c.col)
        if lo in loose or not all(c.full for c in present):
            for r in range(lo, hi):
                row = _one_row(r, present, loose.get(r, ()), heights.get(r))
                if row:
                    yield row.encode()
        elif present and all(c.raw is not None for c in present):
            contiguous = [c.col for c in present] == list(range(1, len(present) + 1))
            yield from numeric_rows(lo, hi - lo, [(None if contiguous else c.letter, c.style, c.raw[lo - c.first:hi - c.first],
                                              whole_numbers(c.raw)) for c in present if c.raw is not None], DATA_DIGITS)
        elif present:
            for chunk in _row_chunks(lo, hi, present):
                yield chunk.encode()


def _row_chunks(lo: int, hi: int, cols: list[_Col], chunk: int = 4096) -> Iterator[str]:
    cols = [c if c.raw is None else replace(c, values=c.raw.tolist()) for c in cols]
    contiguous = [c.col for c in cols] == list(range(1, len(cols) + 1))
    tpl = '<row r="%d">' + "".join(_template(None if contiguous else c.letter, c.style, c.text, c.spec)
                                   for c in cols) + "</row>"
    for a in range(lo, hi, chunk):
        b = min(a + chunk, hi)
        rs = range(a, b)
        seqs: list[Sequence[Any]] = [rs]
        for c in cols:
            i0 = a - c.first
            if not contiguous:
                seqs.append(rs)
            seqs.append(c.values[i0:i0 + (b - a)])
        yield (tpl * (b - a)) % tuple(chain.from_iterable(zip(*seqs)))


def row_attrs(height: float | None) -> str:
    """A row's height, where it is not the default: Excel and LibreOffice keep a custom one."""
    return f' ht="{height:g}" customHeight="1"' if height else ""


def _one_row(r: int, cols: list[_Col], loose, height: float | None = None) -> str:
    parts: list[tuple[int, str]] = []
    for c in cols:
        i = r - c.first
        if 0 <= i < len(c.values) and c.values[i] is not None:
            parts.append((c.col, _template(c.letter, c.style, c.text, c.spec) % (r, c.values[i])))
    for col, value, st in loose:
        parts.append((col, cell_xml(f"{a1.column_letters(col)}{r}", value, st)))
    if not parts:
        return ""
    parts.sort(key=lambda p: p[0])
    return f'<row r="{r}"{row_attrs(height)}>' + "".join(p[1] for p in parts) + "</row>"


# ---------------------------------------------------------------------- a whole sheet
def extent(sheet: SheetLike) -> tuple[int, int]:
    """The last row and column a plan Sheet's cells and tables reach."""
    rows = [t.first_data_row + t.nrows - 1 for t in sheet.tables] + [t.row + 1 for t in sheet.tables]
    rows += [c.row for c in sheet.cells]
    cols = [t.col + len(t.columns) - 1 for t in sheet.tables] + [c.col for c in sheet.cells]
    return max(rows + [1]), max(cols + [1])


#: Excel's default row height (pixels at 96 dpi: 15 pt).
ROW_PX = 20


def print_extent(sheet: SheetLike) -> tuple[int, int]:
    """The last row and column a plan Sheet prints: its cells and tables, and the rows and
    columns each chart and picture covers from its anchor (Excel's 7-pixel digit, 20-pixel
    rows). Not a long text's run into the empty columns beyond: LibreOffice widens the page
    for that, and shrinks every other line to fit."""
    from .drawing import png_size
    last_row, last_col = extent(sheet)
    widths = sheet.column_widths()
    shapes = [(ch.anchor, ch.size_cm[0] / 2.54 * 96, ch.size_cm[1] / 2.54 * 96) for ch in sheet.charts]
    shapes += [(anchor, *png_size(png)) for anchor, png in sheet.images]
    for anchor, w_px, h_px in shapes:
        r0, c0 = a1.rc(anchor)
        col, px = c0, 0.0
        while px < w_px:
            px += 7 * widths.get(col, DEFAULT_WIDTH)
            col += 1
        last_row = max(last_row, r0 + math.ceil(h_px / ROW_PX) - 1)
        last_col = max(last_col, col - 1)
    return last_row, last_col


def page_setup_xml(setup: PrintSetupLike | None) -> tuple[str, str]:
    """(the sheetPr's pageSetUpPr, the pageMargins/pageSetup/headerFooter elements)."""
    if setup is None:
        return "", ""
    fit = '<pageSetUpPr fitToPage="1"/>' if setup.fit_width or setup.fit_height else ""
    orient = "landscape" if setup.landscape else "portrait"
    fit_attrs = f' fitToWidth="{setup.fit_width}" fitToHeight="{setup.fit_height}"' if fit else ""
    margins = " ".join(f'{k}="{v:g}"' for k, v in zip(("left", "right", "top", "bottom", "header", "footer"),
                                                     setup.margins))
    tail = (f'<pageMargins {margins}/>'
            f'<pageSetup paperSize="{setup.paper}" orientation="{orient}"{fit_attrs}/>'
            '<headerFooter><oddFooter>&amp;L&amp;A&amp;RPage &amp;P of &amp;N</oddFooter></headerFooter>')
    if setup.breaks_after:   # manual page breaks: a break's id is the last row of the page before it
        n = len(setup.breaks_after)
        tail += (f'<rowBreaks count="{n}" manualBreakCount="{n}">'
                 + "".join(f'<brk id="{r}" max="16383" man="1"/>' for r in setup.breaks_after) + "</rowBreaks>")
    return fit, tail


def merges_xml(cells: Sequence[CellLike]) -> str:
    """The ``<mergeCells>`` of the wrapped cells that span columns (none: nothing)."""
    spans = [f'<mergeCell ref="{a1.ref(r, c0)}:{a1.ref(r, c1)}"/>' for r, c0, c1 in merges(cells)]
    return f'<mergeCells count="{len(spans)}">' + "".join(spans) + "</mergeCells>" if spans else ""


def validations_xml(validations: Sequence[ValidationLike]) -> str:
    if not validations:
        return ""
    out = []
    for v in validations:
        a = f' type="{v.kind}"' + (f' operator="{v.operator}"' if v.operator else "")
        a += f' allowBlank="{1 if v.allow_blank else 0}"'
        if v.prompt:
            a += ' showInputMessage="1"'
        if v.kind != "none":
            a += f' showErrorMessage="1" errorTitle="{esc(v.title)}" error="{esc(v.error)}"'
        if v.prompt:
            a += f' promptTitle="{esc(v.prompt_title)}" prompt="{esc(v.prompt)}"'
        a += f' sqref="{v.sqref}"'
        f = f"<formula1>{esc(v.formula1, quote=False)}</formula1>" if v.formula1 is not None else ""
        f += f"<formula2>{esc(v.formula2, quote=False)}</formula2>" if v.formula2 is not None else ""
        out.append(f"<dataValidation{a}>{f}</dataValidation>")
    return f'<dataValidations count="{len(out)}">' + "".join(out) + "</dataValidations>"


def worksheet_xml(sheet: SheetLike, style_of: StyleOf, drawing_rid: str | None = None,
                  legacy_rid: str | None = None) -> Iterator[bytes]:
    """A whole worksheet part for ``sheet`` (a plan Sheet), as chunks of bytes."""
    code_name = sheet.code_name
    last_row, last_col = extent(sheet)
    fit, tail = page_setup_xml(sheet.print_setup)
    code = f' codeName="{code_name}"' if code_name else ""
    pr = f"<sheetPr{code}>{fit}</sheetPr>" if fit else (f"<sheetPr{code}/>" if code else "")
    freeze = ""
    if sheet.freeze_rows:
        top = f"A{sheet.freeze_rows + 1}"
        freeze = (f'<pane ySplit="{sheet.freeze_rows}" topLeftCell="{top}" activePane="bottomLeft" state="frozen"/>'
                  f'<selection pane="bottomLeft" activeCell="{top}" sqref="{top}"/>')
    view = f'<sheetViews><sheetView workbookViewId="0">{freeze}</sheetView></sheetViews>'
    cols = "".join(f'<col min="{c}" max="{c}" width="{w:g}" customWidth="1"/>' for c, w in sorted(sheet.column_widths().items()))
    head = (f'{XML_DECL.decode()}<worksheet xmlns="{MAIN_NS}" xmlns:r="{R_NS}">{pr}'
            f'<dimension ref="A1:{a1.column_letters(last_col)}{last_row}"/>{view}<sheetFormatPr defaultRowHeight="15"/>'
            + (f"<cols>{cols}</cols>" if cols else "") + "<sheetData>")
    yield head.encode()
    yield from rows_xml(sheet, style_of)
    end = "</sheetData>" + merges_xml(sheet.cells) + validations_xml(getattr(sheet, "validations", ())) + tail
    if drawing_rid:
        end += f'<drawing r:id="{drawing_rid}"/>'
    if legacy_rid:
        end += f'<legacyDrawing r:id="{legacy_rid}"/>'
    yield (end + "</worksheet>").encode()


# ---------------------------------------------------------------------- a user's sheet
_ROW = re.compile(rb"<((?:[\w.-]+:)?)row\b([^>]*?)(/>|>(.*?)</(?:[\w.-]+:)?row>)", re.S)
_CELL = re.compile(rb"<((?:[\w.-]+:)?)c\b([^>]*?)(?:/>|>.*?</(?:[\w.-]+:)?c>)", re.S)
_R = re.compile(rb'\br="([A-Z]+)(\d+)"')


def read_cells(xml: bytes, rows: set[int] | None = None) -> dict[tuple[int, int], bytes]:
    """The ``<c>`` elements of a sheet (of ``rows`` only, if given) by (row, column)."""
    out = {}
    for m in _ROW.finditer(xml):
        rm = re.search(rb'\br="(\d+)"', m.group(2))
        if not rm:
            continue
        r = int(rm.group(1))
        if rows is not None and r not in rows:
            continue
        col = 0
        for c in _CELL.finditer(m.group(4) or b""):
            cm = _R.search(c.group(2))
            col = a1.column_number(cm.group(1).decode()) if cm else col + 1
            out[(r, col)] = c.group(0)
    return out


def replaces_formula(xml: bytes, cells: Iterable[tuple[int, int]]) -> bool:
    """Does any of ``cells`` of the sheet hold a formula now (which a patch would remove)?"""
    cells = set(cells)
    if not cells or b"<f" not in xml and b":f" not in xml:
        return False
    found = read_cells(xml, {r for r, _ in cells})
    return any(re.search(rb"<(?:[\w.-]+:)?f[\s/>]", found[c]) for c in cells if c in found)


def patch_cells(xml: bytes, writes: dict[tuple[int, int], str], clears: Iterable[tuple[int, int]] = (),
                heights: dict[int, float] | None = None) -> bytes:
    """``xml`` with the cells of ``writes`` replaced (or added) and those of ``clears``
    removed, and each row of ``heights`` made at least that tall (pt: a row the user or the
    template made taller keeps its height, and no row is made shorter); every other row and
    cell keeps its exact text."""
    clears = set(clears) - set(writes)
    heights = heights or {}
    by_row: dict[int, dict[int, str | None]] = {r: {} for r in heights}
    for (r, c), x in writes.items():
        by_row.setdefault(r, {})[c] = x
    for (r, c) in clears:
        by_row.setdefault(r, {})[c] = None
    if not by_row:
        return xml
    start = found(re.search(rb"<(?:[\w.-]+:)?sheetData\b[^>]*?(/?)>", xml), "<sheetData>")
    prefix = found(re.match(rb"<([\w.-]+:)?", xml[start.start():]), "<sheetData>").group(1) or b""
    if start.group(1):  # <sheetData/>
        xml = xml[:start.start()] + b"<" + prefix + b"sheetData></" + prefix + b"sheetData>" + xml[start.end():]
        start = found(re.search(rb"<(?:[\w.-]+:)?sheetData\b[^>]*?>", xml), "<sheetData>")
    end = xml.index(b"</" + prefix + b"sheetData>", start.end())
    body = xml[start.end():end]
    out, pos = [], 0
    pending = sorted(by_row)
    for m in _ROW.finditer(body):
        rm = re.search(rb'\br="(\d+)"', m.group(2))
        at = int(rm.group(1)) if rm else None
        while pending and at is not None and pending[0] < at:
            out.append(body[pos:m.start()])
            pos = m.start()
            out.append(_new_row(pending.pop(0), by_row, prefix, heights))
        if at is not None and pending and pending[0] == at:
            out.append(body[pos:m.start()])
            out.append(_patched_row(m, by_row[pending.pop(0)], prefix, heights.get(at)))
            pos = m.end()
    out.append(body[pos:])
    for r in pending:
        out.append(_new_row(r, by_row, prefix, heights))
    new_body = b"".join(out)
    xml = xml[:start.end()] + new_body + xml[end:]
    return _grow_dimension(xml, writes)


def _new_row(r: int, by_row, prefix: bytes, heights=None) -> bytes:
    cells = [x for c, x in sorted(by_row[r].items()) if x is not None]
    if not cells:
        return b""
    body = "".join(cells)
    if prefix:
        body = body.replace("<c ", f"<{prefix.decode()}c ").replace("</c>", f"</{prefix.decode()}c>")
    attrs = row_attrs((heights or {}).get(r))
    return b"<" + prefix + f'row r="{r}"{attrs}>'.encode() + body.encode() + b"</" + prefix + b"row>"


def _with_height(attrs: bytes, height: float | None) -> bytes:
    """A row's attributes with its height raised to ``height`` pt where its own (a custom
    height) is less, or as they are (``height`` None, or a custom height at least as tall)."""
    if height is None:
        return attrs
    have = re.search(rb'\sht="([0-9.eE+-]+)"', attrs)
    if have and re.search(rb'\scustomHeight="(1|true)"', attrs) and float(have.group(1)) >= height - 1e-9:
        return attrs
    attrs = re.sub(rb'\s(ht|customHeight)="[^"]*"', b"", attrs)
    return attrs + row_attrs(height).encode()


def _patched_row(m: re.Match, changes: dict[int, str | None], prefix: bytes, height: float | None = None) -> bytes:
    cells = []
    col = 0
    for cell in _CELL.finditer(m.group(4) or b""):
        cm = _R.search(cell.group(2))
        col = a1.column_number(cm.group(1).decode()) if cm else col + 1
        cells.append((col, cell.group(0)))
    existing = dict(cells)
    for c, x in changes.items():
        if x is None:
            existing.pop(c, None)
        else:
            xb = x.encode()
            if prefix:
                xb = xb.replace(b"<c ", b"<" + prefix + b"c ").replace(b"</c>", b"</" + prefix + b"c>")
            existing[c] = xb
    attrs = _with_height(re.sub(rb'\sspans="[^"]*"', b"", m.group(2)), height)  # the spans hint would be stale
    inner = b"".join(x for _, x in sorted(existing.items()))
    return b"<" + prefix + b"row" + attrs + b">" + inner + b"</" + prefix + b"row>"


def _grow_dimension(xml: bytes, writes) -> bytes:
    m = re.search(rb'<(?:[\w.-]+:)?dimension\b[^>]*\bref="([A-Z]+)(\d+)(?::([A-Z]+)(\d+))?"', xml)
    if not m or not writes:
        return xml
    r0, c0 = int(m.group(2)), a1.column_number(m.group(1).decode())
    r1, c1 = (int(m.group(4)), a1.column_number(m.group(3).decode())) if m.group(3) else (r0, c0)
    rs = [r for r, _ in writes] + [r0, r1]
    cs = [c for _, c in writes] + [c0, c1]
    ref = f"{a1.column_letters(min(cs))}{min(rs)}:{a1.column_letters(max(cs))}{max(rs)}".encode()
    return xml[:m.start(1)] + ref + xml[m.end(4) if m.group(3) else m.end(2):]


_COL = re.compile(rb'<(?:[\w.-]+:)?col\b([^>]*?)/?>')
_DEFAULT_COL = re.compile(rb'<(?:[\w.-]+:)?sheetFormatPr\b[^>]*?\bdefaultColWidth="([0-9.eE+-]+)"')


def column_widths(xml: bytes, default: float) -> tuple[dict[int, float], float]:
    """A worksheet's column widths (characters, as ``<col>`` gives them: the user may have
    widened or narrowed any) and its default width (``default`` where it gives none)."""
    out: dict[int, float] = {}
    for m in _COL.finditer(xml):
        attrs = dict(re.findall(rb'\b(min|max|width)="([^"]*)"', m.group(1)))
        if b"min" in attrs and b"max" in attrs and b"width" in attrs:
            lo, hi = int(attrs[b"min"]), min(int(attrs[b"max"]), a1.MAX_COLUMNS)
            if hi - lo < 1000:      # a block of the whole sheet's columns: the default, in effect
                out.update({c: float(attrs[b"width"]) for c in range(lo, hi + 1)})
    d = _DEFAULT_COL.search(xml)
    return out, float(d.group(1)) if d else default


#: The fit to two pages tall the template of driftsheet 0.4 and before gave the main sheet:
#: with its rows grown to hold wrapped results, it would shrink the type under 7 pt.
_PAGE_SETUP = re.compile(rb'<(?:[\w.-]+:)?pageSetup\b[^>]*>')


def as_many_pages_tall(xml: bytes) -> bytes:
    """``xml`` with the old template's fit to one page wide and two tall made one page wide and
    as many tall as the rows take (any other page setup, the user's, as it is)."""
    m = _PAGE_SETUP.search(xml)
    if not m:
        return xml
    tag = m.group(0)
    wide = re.search(rb'\sfitToWidth="(\d+)"', tag)
    if not re.search(rb'\sfitToHeight="2"', tag) or (wide and wide.group(1) != b"1"):
        return xml
    return xml[:m.start()] + re.sub(rb'(\sfitToHeight=")2"', rb'\g<1>0"', tag) + xml[m.end():]


_MERGES = re.compile(rb"<((?:[\w.-]+:)?)mergeCells\b[^>]*?(?:/>|>(.*?)</(?:[\w.-]+:)?mergeCells>)", re.S)
_MERGE = re.compile(rb'<(?:[\w.-]+:)?mergeCell\b[^>]*?\bref="([A-Z]+)(\d+)(?::[A-Z]+\d+)?"[^>]*/>')
#: What follows ``<mergeCells>`` in a worksheet (ECMA-376 CT_Worksheet), the first of which
#: present it goes before.
_AFTER_MERGES = ("phoneticPr", "conditionalFormatting", "dataValidations", "hyperlinks", "printOptions",
                 "pageMargins", "pageSetup", "headerFooter", "rowBreaks", "colBreaks", "customProperties",
                 "cellWatches", "ignoredErrors", "smartTags", "drawing", "legacyDrawing", "legacyDrawingHF",
                 "drawingHF", "picture", "oleObjects", "controls", "webPublishItems", "tableParts", "extLst")


def patch_merges(xml: bytes, ours: Iterable[tuple[int, int]], add: Iterable[tuple[int, int, int]]) -> bytes:
    """``xml`` with every merged range whose top-left cell is one of ``ours`` (cells the caller
    writes or clears) taken out, and a merged range (row, first column, last column) for each
    of ``add``; the user's other merges stay as they are."""
    ours, add = set(ours), list(add)
    m = _MERGES.search(xml)
    kept = []
    if m:
        kept = [x.group(0) for x in _MERGE.finditer(m.group(2) or b"")
                if (int(x.group(2)), a1.column_number(x.group(1).decode())) not in ours]
        if len(kept) == len(_MERGE.findall(m.group(2) or b"")) and not add:
            return xml
    elif not add:
        return xml
    p = m.group(1) if m else (found(re.search(rb"<([\w.-]+:)?worksheet\b", xml), "<worksheet>").group(1) or b"")
    kept += [b"<" + p + f'mergeCell ref="{a1.ref(r, c0)}:{a1.ref(r, c1)}"/>'.encode() for r, c0, c1 in add]
    block = (b"<" + p + f'mergeCells count="{len(kept)}">'.encode() + b"".join(kept) + b"</" + p + b"mergeCells>"
             if kept else b"")
    if m:
        return xml[:m.start()] + block + xml[m.end():]
    after = re.search(rb"<(?:[\w.-]+:)?(" + b"|".join(x.encode() for x in _AFTER_MERGES) + rb")[\s/>]", xml)
    at = after.start() if after else xml.rindex(b"</")
    return xml[:at] + block + xml[at:]


#: The worksheet elements that follow each element driftsheet may add (ECMA-376 CT_Worksheet).
_AFTER = {"drawing": ("legacyDrawing", "legacyDrawingHF", "drawingHF", "picture", "oleObjects", "controls",
                      "webPublishItems", "tableParts", "extLst"),
          "legacyDrawing": ("legacyDrawingHF", "drawingHF", "picture", "oleObjects", "controls", "webPublishItems",
                            "tableParts", "extLst")}


def ensure_ref(xml: bytes, name: str, rid: str) -> bytes:
    """``xml`` with a ``<drawing r:id=...>`` (or ``legacyDrawing``) element where the schema
    puts it; unchanged if the sheet has one already."""
    if re.search(rb"<(?:[\w.-]+:)?" + name.encode() + rb"[\s/>]", xml):
        return xml
    head = xml[:xml.index(b">", xml.index(b"worksheet")) + 1]
    rp = re.search(rb'xmlns:([\w.-]+)="' + re.escape(R_NS.encode()) + rb'"', head)
    p = (found(re.search(rb"<([\w.-]+:)?worksheet\b", xml), "<worksheet>").group(1) or b"")
    if rp:
        el = b"<" + p + name.encode() + b" " + rp.group(1) + f':id="{rid}"/>'.encode()
    else:
        el = b"<" + p + name.encode() + f' xmlns:r="{R_NS}" r:id="{rid}"/>'.encode()
    after = re.search(rb"<(?:[\w.-]+:)?(" + b"|".join(x.encode() for x in _AFTER[name]) + rb")[\s/>]", xml)
    at = after.start() if after else xml.rindex(b"</")
    return xml[:at] + el + xml[at:]
