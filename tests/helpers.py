"""Helpers shared by the workbook tests."""
from __future__ import annotations

import datetime as dt
import functools
import hashlib
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import openpyxl

from driftsheet.cli import main
from driftsheet.xlsx.package import Package
from driftsheet.workbook.template import package_bytes, template_bytes

ROOT = Path(__file__).resolve().parent.parent

class FakeMsvcrt:
    """msvcrt as Windows has it: a byte-range lock per file, refused while another holds it."""

    LK_NBLCK, LK_UNLCK = 2, 0
    held: dict = {}

    @classmethod
    def locking(cls, fd, mode, nbytes):
        key = os.fstat(fd).st_ino
        if mode == cls.LK_NBLCK:
            if key in cls.held and cls.held[key] != fd:
                raise OSError(36, "Resource deadlock avoided")
            cls.held[key] = fd
        else:
            cls.held.pop(key, None)

    real_read = staticmethod(os.read)

    @classmethod
    def read(cls, fd, n):
        """os.read as Windows does it: the locked bytes of a file cannot be read through
        another handle than the one that locked them."""
        key = os.fstat(fd).st_ino
        if key in cls.held and cls.held[key] != fd:
            raise PermissionError(13, "The process cannot access the file because another process has locked a "
                                      "portion of the file")
        return cls.real_read(fd, n)


def committed_template_path(suffix: str = ".xlsx") -> Path:
    """The template committed under templates/ (what `driftsheet new` writes)."""
    return ROOT / "templates" / f"driftsheet-template{suffix}"


@functools.cache
def template() -> bytes:
    """The template's bytes (template_bytes(): the same on every build), built once a
    process: building it cost a test more than many of them do with the book. The build
    itself is checked against the committed template in tests/workbook/test_workbook.py."""
    return template_bytes()


@functools.lru_cache(maxsize=32)
def book_bytes(inp) -> bytes:
    """template_bytes(inp): a book holding the Inputs ``inp``, built once a process for
    equal inputs (the build depends on nothing else)."""
    return template_bytes(inp)


@functools.cache
def xlsm_template() -> bytes:
    """The macro-enabled template's bytes (xlsm_template_bytes()), built once a process; the
    build is checked against the committed one in tests/excel/test_vba.py."""
    from driftsheet.excel.xlsm import xlsm_template_bytes
    return xlsm_template_bytes()


def new_book(folder: Path, name: str = "book.xlsx") -> Path:
    p = folder / name
    p.write_bytes(template())
    return p


_RAN: dict[tuple[str, ...], bytes] = {}


def ran_template(folder: Path, *args, name: str = "book.xlsx", source: Path | None = None) -> Path:
    """The template (or the book ``source``) after the run ``driftsheet BOOK *args``, which must
    succeed, in ``folder``: the run made once a process for the same book and arguments and its
    book copied, for the tests that start from it (a run of the same bytes with the same
    arguments writes the same bytes, its name and folder aside: the tests' clock is fixed,
    conftest.py). Its output is not printed."""
    import contextlib
    import io
    import tempfile
    key = (str(source), *map(str, args))
    if key not in _RAN:
        with tempfile.TemporaryDirectory() as d, contextlib.redirect_stdout(io.StringIO()) as out, \
                contextlib.redirect_stderr(io.StringIO()) as err:
            book = Path(d) / (source.name if source else "book.xlsx")
            book.write_bytes(source.read_bytes() if source else template())
            assert main([str(book), *key[1:]]) == 0, out.getvalue() + err.getvalue()
            _RAN[key] = book.read_bytes()
    path = folder / name
    path.write_bytes(_RAN[key])
    return path


def digest(p: Path) -> str:
    return hashlib.sha256(Path(p).read_bytes()).hexdigest()


def cli(*args, capsys=None) -> tuple[int, str, str]:
    """Run the command in-process; returns (exit code, stdout, stderr)."""
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr() if capsys else ("", "")
    return rc, out, err


def cli_process(*args, cwd=None, timeout=120) -> subprocess.CompletedProcess:
    """Run ``python -m driftsheet`` as a new process, as a user would."""
    return subprocess.run([sys.executable, "-m", "driftsheet", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout)


def set_cell(path: Path, name: str, value) -> str:
    """Type ``value`` into the (first) cell of the defined name ``name``, as Excel saves it:
    that cell's value replaced, every other part and cell byte for byte (tests/cell_edit.py;
    an openpyxl load and save rewrote the whole book, and its floats to 16 digits); returns
    the cell's address."""
    from cell_edit import set_cell_value
    data, cell = set_cell_value(Path(path).read_bytes(), name, value)
    Path(path).write_bytes(data)
    return cell


def read_book(path: Path, data_only: bool = False):
    """The workbook at ``path`` for reading its values: openpyxl's read-only mode, which parses
    a sheet's rows only as they are asked for, where a full load builds every cell of every
    sheet (the Landing Points' thousands of rows too), most of a workbook test's CPU. Read from
    memory, so that no file stays open. It has no styles' objects, comments, column widths or
    exact ws.max_row, and each ws.cell() parses the sheet up to that row: for those, and to
    edit and save, use openpyxl.load_workbook. A sheet's iter_rows() reads every row and cell
    it holds, whatever its <dimension> says, as a full load does."""
    import io
    wb = openpyxl.load_workbook(io.BytesIO(Path(path).read_bytes()), read_only=True, data_only=data_only)
    for ws in wb.worksheets:
        ws.reset_dimensions()
    return wb


def named_value(wb, name: str):
    sheet, cell = list(wb.defined_names[name].destinations)[0]
    return wb[sheet][cell.replace("$", "")].value


def rewrite(data: bytes, changes: dict) -> bytes:
    """The package ``data`` with the named parts passed through their functions."""
    pkg = Package.from_bytes(data)
    for name, f in changes.items():
        pkg.set(name, f(pkg.get(name)))
    return package_bytes(pkg)


#: Every kind of value a cell holds, as openpyxl writes it.
VALUES = [5, -12, 2.5, 1e-9, 123456789012, "text", " 7 ", "VRB", True, False, "#N/A", "#REF!",
          dt.datetime(2026, 1, 2, 3, 4, 5), dt.datetime(1900, 1, 15), None]


def every_kind_of_cell_book(date1904=False):
    """A book of every kind of cell (:data:`VALUES` down column A; rich text, a formula with no
    saved result, dates and formats that are not dates in column B), as openpyxl writes it."""
    import io

    from openpyxl.cell.rich_text import CellRichText, TextBlock
    from openpyxl.cell.text import InlineFont
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "S"
    for i, v in enumerate(VALUES, start=1):
        ws.cell(i, 1, v)
    ws.cell(1, 2, CellRichText(["bold ", TextBlock(InlineFont(b=True), "part")]))
    ws.cell(2, 2, "=1+1")                     # openpyxl saves no result: none was ever computed
    ws.cell(3, 2, 44000).number_format = "dd/mm/yyyy"
    ws.cell(4, 2, 0.5).number_format = "[Red]0.00"   # a colour, not a date
    ws.cell(5, 2, 45000).number_format = '"day "0'   # quoted text, not a date
    ws.cell(20, 3, "far")
    if date1904:
        wb.epoch = openpyxl.utils.datetime.CALENDAR_MAC_1904
    buf = io.BytesIO()
    wb.save(buf)
    return buf.getvalue()


#: A sheet's XML that declares an entity (an "XML bomb"'s way), and one cut short.
ENTITIES = b'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaa">]><worksheet>&a;</worksheet>'
BROKEN = b"<worksheet><sheetData><row>"


#: The export filter `soffice --convert-to EXT` picks for a spreadsheet, by extension.
CONVERT_FILTERS = {"pdf": "calc_pdf_Export", "xlsx": "Calc MS Excel 2007 XML", "xlsm": "Calc MS Excel 2007 VBA XML"}


def soffice(*args, cwd: Path, timeout=300):
    """Run headless LibreOffice with a profile of its own in ``cwd``. A conversion
    (``"--convert-to", "EXT[:filter]", "--outdir", DIR, FILE...``) is done as the command does
    it, by the session's one office (tests/session_office.py), not a new LibreOffice."""
    if len(args) >= 5 and args[0] == "--convert-to" and args[2] == "--outdir":
        ext, _, name = str(args[1]).partition(":")
        outdir = Path(cwd, args[3])
        return lo_convert([(Path(cwd, f), [(outdir / f"{Path(f).stem}.{ext}", name or CONVERT_FILTERS[ext])])
                           for f in args[4:]], timeout=timeout)
    exe = shutil.which("soffice") or shutil.which("libreoffice")
    assert exe, "LibreOffice is needed for this test: apt-get install libreoffice-calc-nogui (.ci/run does)"
    profile = cwd / "lo-profile"
    env = dict(os.environ, HOME=str(cwd))
    return subprocess.run([exe, f"-env:UserInstallation=file://{profile}", "--headless", *args], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=timeout)


def lo_convert(jobs, timeout=300) -> subprocess.CompletedProcess:
    """Convert each (document, [(output path, export filter), ...]) in the session's office,
    every document loaded once for all of its outputs (tests/uno_convert.py)."""
    import json
    import tempfile

    import session_office
    spec = [{"in": str(src), "out": [[str(out), f] for out, f in outs]} for src, outs in jobs]
    for _, outs in jobs:
        for out, _ in outs:
            Path(out).parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(spec, f)
    try:
        return session_office.run_script("uno_convert.py", "unused-profile", f.name, timeout=timeout)
    finally:
        os.unlink(f.name)


def pdf_font_sizes(pdf: bytes) -> list[list[float]]:
    """The size (pt) of every run of text on each page of a PDF as LibreOffice writes one: the
    pages in the order of the page tree's /Kids, each page's /Contents a Flate stream whose
    text is set with ``/F n size Tf`` and no scaling matrix."""
    import re
    import zlib
    objs = {int(m.group(1)): m.group(2) for m in re.finditer(rb"(\d+) 0 obj(.*?)endobj", pdf, re.S)}
    kids = re.search(rb"/Type\s*/Pages[^>]*?/Kids\s*\[([^\]]*)\]", pdf).group(1)
    out = []
    for num in map(int, re.findall(rb"(\d+) 0 R", kids)):
        sizes = []
        for c in map(int, re.findall(rb"(\d+) 0 R", re.search(rb"/Contents\s*(\[[^\]]*\]|\d+ 0 R)",
                                                            objs[num]).group(1))):
            body = objs[c]
            stream = re.search(rb"stream\r?\n(.*)endstream", body, re.S).group(1)
            text = zlib.decompress(stream) if b"FlateDecode" in body else stream
            sizes += [float(v) for v in re.findall(rb"([\d.]+) Tf", text)]
        out.append(sizes)
    return out


def calibri_metrics() -> bool:
    """Does this machine draw Calibri with Calibri's metrics (Calibri, or Carlito in its place)?"""
    fc = shutil.which("fc-match")
    name = subprocess.run([fc, "Calibri"], capture_output=True, text=True).stdout if fc else ""
    return '"Calibri"' in name or '"Carlito"' in name


def overlapping_texts(fig, pad_px: float = 0.5) -> list[tuple[str, str]]:
    """Every pair of drawn text boxes on ``fig`` that overlap (by more than ``pad_px`` pixels
    each way), and every text that runs off the page, as ("text", "other text" or "page")."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    texts = [t for t in fig.texts]
    axes = list(fig.axes)
    axes += [child for ax in fig.axes for child in ax.child_axes]   # an inset's ticks and labels too
    for ax in axes:
        texts += list(ax.texts)
        texts += [ax.title, ax._left_title, ax._right_title]
        if ax.axison:
            for axis in (ax.xaxis, ax.yaxis):
                if not axis.get_visible():
                    continue
                texts.append(axis.label)
                for tick in axis._update_ticks():      # the ticks drawn: those inside the view
                    texts += [lab for lab in (tick.label1, tick.label2) if lab.get_visible()]
        legend = ax.get_legend()
        if legend is not None:
            texts += list(legend.get_texts())
    boxes = [(t.get_text().strip(), t.get_window_extent(r)) for t in texts if t.get_visible() and t.get_text().strip()]
    page = fig.bbox
    out = [(s, "page") for s, b in boxes
           if b.x0 < page.x0 - pad_px or b.x1 > page.x1 + pad_px or b.y0 < page.y0 - pad_px or b.y1 > page.y1 + pad_px]
    for i, (s1, b1) in enumerate(boxes):
        for s2, b2 in boxes[i + 1:]:
            if (min(b1.x1, b2.x1) - max(b1.x0, b2.x0) > pad_px and min(b1.y1, b2.y1) - max(b1.y0, b2.y0) > pad_px):
                out.append((s1[:60], s2[:60]))
    return out


def texts_over_data(fig, starts: tuple[str, ...]) -> list[tuple[str, tuple[float, float]]]:
    """Every drawn text of an axes that starts with one of ``starts`` and covers a data point:
    a marker (its radius round its centre) or a point of a line (its half width round the
    line, drawn between every two finite points, 1 px at a time) of that axes or of an axes
    sharing its y axis (a twin), inside the axes, as (text, the point in pixels). A line of two
    points and no marker (an axhline, the line a label names) and a legend's empty proxy are
    not data. (Text extents need a renderer, not a drawing: the axes are placed by hand.)"""
    import numpy as np
    r = fig.canvas.get_renderer()
    px = fig.dpi / 72.0
    out = []
    for ax in fig.axes:
        labels = [t for t in ax.texts if t.get_visible() and t.get_text().startswith(starts)]
        if not labels:
            continue
        points = [np.zeros((0, 3))]   # (x, y, pad) in pixels
        for a in ax.get_shared_y_axes().get_siblings(ax):
            for line in a.get_lines():
                xy = np.asarray(line.get_xydata(), dtype=float)
                marker = line.get_marker() not in (None, "None", "", " ")
                if len(xy) == 0 or (len(xy) <= 2 and not marker) or not line.get_visible():
                    continue
                d = line.get_transform().transform(xy)
                ok = np.isfinite(d).all(axis=1)
                if marker:
                    points.append(np.column_stack([d[ok], np.full(ok.sum(), line.get_markersize() / 2 * px)]))
                if line.get_linestyle() not in ("None", "", " ") and len(d) > 1:
                    good = ok[:-1] & ok[1:]
                    p0, p1 = d[:-1][good], d[1:][good]
                    k = np.linspace(0.0, 1.0, int(np.abs(p1 - p0).max(initial=0.0)) + 2)[:, None, None]
                    along = (p0 + (p1 - p0) * k).reshape(-1, 2)     # every segment, at most a pixel a step
                    points.append(np.column_stack([along, np.full(len(along), line.get_linewidth() / 2 * px)]))
        pts = np.concatenate(points)
        box = ax.bbox
        pts = pts[(pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1)]
        for t in labels:
            b = t.get_window_extent(r)
            hit = pts[(pts[:, 0] > b.x0 - pts[:, 2]) & (pts[:, 0] < b.x1 + pts[:, 2])
                      & (pts[:, 1] > b.y0 - pts[:, 2]) & (pts[:, 1] < b.y1 + pts[:, 2])]
            if len(hit):
                out.append((t.get_text(), (round(float(hit[0, 0]), 1), round(float(hit[0, 1]), 1))))
    return out


def pdf_chars(pdf) -> list[list[tuple[str, float, float, tuple[float, float]]]]:
    """Every character a PDF (a path or its bytes) draws, page by page, as (character, drawn
    size in pt, angle in degrees, origin in pt), read with PDFium (pypdfium2, pdfplumber's
    renderer) in C: the size is the font's size set (Tf) times the scale of the character's
    whole matrix (text matrix and CTM), so text shrunk by a transform is seen at its drawn
    size, turned text too. The spaces and line breaks PDFium makes up are left out. (pdfminer
    took 5 s a report page, parsing every path of the scatter.)"""
    import ctypes

    import pypdfium2 as pdfium
    import pypdfium2.raw as raw
    doc = pdfium.PdfDocument(pdf)
    out = []
    try:
        for page in doc:
            tp = page.get_textpage()
            m, x, y = raw.FS_MATRIX(), ctypes.c_double(), ctypes.c_double()
            chars = []
            for i in range(tp.count_chars()):
                if raw.FPDFText_IsGenerated(tp.raw, i):
                    continue
                raw.FPDFText_GetMatrix(tp.raw, i, ctypes.byref(m))
                raw.FPDFText_GetCharOrigin(tp.raw, i, ctypes.byref(x), ctypes.byref(y))
                size = raw.FPDFText_GetFontSize(tp.raw, i) * abs(m.a * m.d - m.b * m.c) ** 0.5
                angle = math.degrees(math.atan2(m.b, m.a))
                chars.append((chr(raw.FPDFText_GetUnicode(tp.raw, i)), size, angle, (x.value, y.value)))
            out.append(chars)
            tp.close()
            page.close()
    finally:
        doc.close()
    return out


def small_text(pdf, floor: float = 7.0) -> list[tuple[int, float, str]]:
    """Every run of text under ``floor`` pt on a PDF (a path or its bytes), as (page from 1,
    size, text): the characters of a line (its baseline, upright or turned) at one size."""
    out = []
    for i, chars in enumerate(pdf_chars(pdf), start=1):
        runs: dict[tuple, list[str]] = {}
        for ch, size, angle, (x, y) in chars:
            if size < floor - 0.05 and ch.strip():
                line = round(y) if abs(angle) < 45 else -round(x)     # a turned line: its x
                runs.setdefault((line, round(angle), round(size, 1)), []).append(ch)
        out += [(i, size, "".join(c)) for (_, _, size), c in runs.items()]
    return out
