"""The xlwings backend: "Press to Run" inside Excel.

The button's VBA macro calls ``RunPython("import driftsheet.excel;
driftsheet.excel.press_to_run()")`` through the xlwings add-in. :func:`press_to_run`
reads the open workbook by the same defined names as the command line, runs the model and
applies the same :class:`~driftsheet.workbook.plan.WritePlan`. Only the writing differs: cell values
and number formats through xlwings, native charts under desktop Excel on Windows, and the
same charts as pictures where the engine has no native charts (xlwings' remote client).
Errors are shown in a message box and in the Results area, never as a traceback.
"""
from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

from ..errors import DriftsheetError
from ..model.inputs import legacy_error_model
from ..model.profiles import TYPED
from ..model.simulate import simulate
from ..outputs.figures import chart_figure, plt
from ..outputs.style import LINE_WIDTH_PT, MARKER_SIZE
from ..progress import Throttle
from ..workbook import layout as L
from ..xlsx import a1
from ..workbook import reader
from ..workbook.cells import Cell, Chart
from ..workbook.plan import WritePlan, build_plan
from ..workbook.forecast_sheets import winds_of_book
from ..xlsx.a1 import BadReference, reference
from ..workbook.writer import print_setup_of
from ..xlsx.numfmt import is_percent_format
from ..workbook.ownership import (check_sheets, claim_problem, is_ours, main_sheet_names, marked, record_written,
                                  results_claim, rows_to_read, shifts_of)
from ..workbook.record import Record, legacy_record, record_from_values
from ..workbook.safe_io import read_workbook_bytes
from ..workbook.sheet_notes import Found, found_in, written_of
from ..workbook.stale import changed_note, changed_sheets, changed_why, stale_line

TITLE = "driftsheet"
XL_XY_SCATTER, XL_XY_SCATTER_LINES_NO_MARKERS = -4169, 75
XL_CATEGORY, XL_VALUE = 1, 2
XL_SCALE_LOGARITHMIC = -4133
MARKER_CIRCLE, MARKER_DIAMOND = 8, 2
MSO_LINE_DASH = 4      # MsoLineDashStyle msoLineDash



class XlwingsSource:
    """A :class:`~driftsheet.reader.CellSource` over an xlwings book (Excel evaluates
    formulas, so a cell's value is its result)."""

    def __init__(self, book):
        self.book = book
        self._sheets: dict[str, Any] = {}

    def _name(self, name: str) -> tuple[tuple[str, str] | None, str | None]:
        """(sheet, range) of a defined name, or why it points at no usable cells."""
        if name not in self.book.names:
            return None, None
        try:
            text = str(self.book.names[name].refers_to)
        except (AttributeError, KeyError, ValueError, OSError) as e:
            return None, f"cannot be read through Excel ({type(e).__name__})"
        try:
            return reference(text), None
        except BadReference as e:
            return None, str(e)

    def destination(self, name: str) -> tuple[str, str] | None:
        return self._name(name)[0]

    def problem(self, name: str) -> str | None:
        return self._name(name)[1]

    def _range(self, sheet: str, cell: str):
        if sheet not in self._sheets:
            self._sheets[sheet] = self.book.sheets[sheet]
        return self._sheets[sheet].range(cell)

    def value(self, sheet: str, cell: str) -> Any:
        return self._range(sheet, cell).value

    def shows_percent(self, sheet: str, cell: str) -> bool:
        """Is the cell's number format a percent one (Excel's own format string, as "0%")?"""
        try:
            return is_percent_format(str(self._range(sheet, cell).number_format or ""))
        except Exception:   # noqa: BLE001 - an engine without number formats: read the value as it is
            return False


def _say(text: str) -> None:
    """A line on stderr, which xlwings shows when the Python side fails (never a traceback)."""
    print(f"driftsheet: {text}", file=sys.stderr)


class _Excel:
    """What this engine can do: status bar, native charts, message boxes. Progress goes to
    the status bar after half a second, at most four times a second."""

    def __init__(self, book, clock: Callable[[], float] | None = None):
        self.book = book
        self.engine = getattr(getattr(book.app, "engine", None), "name", "")
        self.native_charts = self.engine == "excel" and sys.platform.startswith("win")
        self.throttle = Throttle(0.5, 0.25, clock or time.monotonic)

    def status(self, text: str | None) -> None:
        if self.engine != "excel":
            return  # the status bar belongs to desktop Excel
        try:
            self.book.app.status_bar = text if text else False
        except (AttributeError, OSError) as e:  # COM refused: the run goes on without it
            _say(f"could not set Excel's status bar ({type(e).__name__}: {e})")

    def progress(self, done: int, total: int) -> None:
        if self.throttle.due(done, total):
            self.status(f"driftsheet: {done:,} of {total:,} passes ({done / total:.0%})")

    def alert(self, text: str, mode: str = "critical") -> None:
        try:
            self.book.app.alert(text, title=TITLE, mode=mode)
        except (AttributeError, NotImplementedError, OSError) as e:  # no message boxes on this engine
            _say(f"{text} (no message box: {type(e).__name__})")


def results_anchor(book) -> tuple[int, int]:
    return reader.results_anchor(XlwingsSource(book))


def _runs(cells, key):
    """Group cells of one row into runs of adjacent columns with the same ``key``."""
    out = []
    for c in sorted(cells, key=lambda c: (c.row, c.col)):
        if out and out[-1][-1].row == c.row and out[-1][-1].col == c.col - 1 and key(out[-1][-1]) == key(c):
            out[-1].append(c)
        else:
            out.append([c])
    return out


def _values(ws, rows: int | None = None) -> dict[tuple[int, int], Any]:
    """The values of a sheet (its first ``rows`` rows, or all it uses) by (row, column)."""
    used = ws.used_range
    rng = ws.range((1, 1), (rows, used.column + used.columns.count - 1)) if rows else used
    return _block(rng)


def _block(rng) -> dict[tuple[int, int], Any]:
    grid = rng.options(ndim=2).value or []
    r0, c0 = rng.row, rng.column
    return {(r0 + i, c0 + j): v for i, row in enumerate(grid) for j, v in enumerate(row) if v is not None}


def _first_row(book, name: str) -> tuple:
    if name not in [s.name for s in book.sheets]:
        return ()
    row = _values(book.sheets[name], 1)
    last = max((c for _, c in row), default=0)
    return tuple(row.get((1, c)) for c in range(1, last + 1))


def read_record(book, anchor: tuple[int, int]) -> Record:
    """The book's record of what driftsheet owns, read through Excel."""
    names = [s.name for s in book.sheets]
    if L.RECORD_SHEET in names:
        return record_from_values(_values(book.sheets[L.RECORD_SHEET]))
    return legacy_record({name: _first_row(book, name) for name in L.OUTPUT_SHEETS if name in names}, anchor)


def _names(book):
    """(name, the text it refers to) of the book's defined names, read through Excel."""
    for n in book.names:
        try:
            yield n.name, str(n.refers_to)
        except (AttributeError, OSError):  # a name Excel cannot show: it points at nothing of ours
            continue


def _current(main, cells: set[tuple[int, int]]) -> dict[tuple[int, int], Any]:
    """The values of ``cells`` of the main sheet, read a block of rows at a time."""
    out: dict[tuple[int, int], Any] = {}
    rows = sorted({r for r, _ in cells})
    cols = [c for _, c in cells]
    if not rows:
        return out
    c0, c1 = min(cols), max(cols)
    start = prev = rows[0]
    for r in rows[1:] + [None]:
        if r is not None and r <= prev + 20:
            prev = r
            continue
        out.update(_block(main.range((start, c0), (prev, c1))))
        if r is not None:
            start = prev = r
    return out


def _write_cells(ws, cells: list[tuple[int, int, Any]]) -> None:
    """Values into runs of adjacent cells, one write a run."""
    for run in _runs([Cell(r, c, v) for r, c, v in cells], key=lambda c: True):
        ws.range((run[0].row, run[0].col), (run[-1].row, run[-1].col)).value = [[c.value for c in run]]


#: Rows of a table Excel fits its columns to (a million landings' column needs no more).
AUTOFIT_ROWS = 200


def write_plan(book, rep: WritePlan, native_charts: bool = False) -> list[str]:
    """Apply ``rep`` to an open xlwings book, changing only what driftsheet owns (the same
    decisions as the package writer: :mod:`driftsheet.workbook.ownership`). Returns notes on
    the record's claims that were ignored."""
    record = read_record(book, rep.results_anchor)
    check_sheets([s.name for s in book.sheets], [s.name for s in rep.sheets], record,
                 lambda n: _first_row(book, n), book.name, "press again")
    main = book.sheets[L.MAIN_SHEET]
    at, inputs = main_sheet_names(_names(book))
    written = {(c.row, c.col) for c in rep.results_cells}
    shifts = shifts_of(record, rep.results_anchor, lambda n: at.get(n.lower()))
    rows = rows_to_read(record, written, shifts)
    look = {(r + dr, c + dc) for r, c in record.claimed(L.MAIN_SHEET) for dr, dc in shifts} | written
    current = _current(main, {p for p in look if p[0] in rows and 1 <= p[1] <= a1.MAX_COLUMNS})
    claim = results_claim(record, written, current, set(inputs), shifts)
    problem = claim_problem(claim, current, book.name, lambda p: f"the input '{inputs[p]}'", "press again")
    if problem:
        raise DriftsheetError(problem)
    _write_cells(main, [(r, c, None) for r, c in sorted(claim.clear)])
    _write_cells(main, [(c.row, c.col, c.value) for c in rep.results_cells])
    for run in _runs([c for c in rep.results_cells if c.fmt not in ("General", "@") and c.value is not None],
                     key=lambda c: c.fmt):
        main.range((run[0].row, run[0].col), (run[-1].row, run[-1].col)).number_format = run[0].fmt
    record_written(record, rep.results_anchor, rep.results_cells, rep.flown)

    last = book.sheets[-1]
    kept = []
    for sheet in rep.sheets:
        found = Found()
        if sheet.name in [s.name for s in book.sheets] and sheet.name in record.written:   # the user's entries
            found = found_in(_values(book.sheets[sheet.name]), record.written[sheet.name])
        sheet = marked(sheet, found.notes)
        record.written[sheet.name] = written = written_of(sheet)
        said = found.said(sheet.name, written.notes_at[1])
        kept += [said] if said else []
        if sheet.name in [s.name for s in book.sheets]:
            book.sheets[sheet.name].delete()
            last = book.sheets[-1]
        ws = book.sheets.add(sheet.name, after=last)
        last = ws
        for t in sheet.tables:
            rows = [t.header, t.units] + [list(r) for r in t.rows()]
            ws.range((t.row, t.col)).value = rows
            for j, fmt in enumerate(t.formats):
                if t.nrows and fmt not in ("General", "@"):
                    ws.range((t.first_data_row, t.col + j), (t.first_data_row + t.nrows - 1, t.col + j)).number_format = fmt
        for c in sheet.cells:
            ws.range((c.row, c.col)).value = c.value
        for t in sheet.tables:   # headings and numbers whole: fitted to the heading and the first rows
            bottom = t.first_data_row + min(t.nrows, AUTOFIT_ROWS) - 1 if t.nrows else t.row + 1
            ws.range((t.row, t.col), (bottom, t.col + len(t.header) - 1)).columns.autofit()
        _charts(book, rep, ws, sheet.charts, native_charts)
        if native_charts:   # desktop Excel: the page setup through its object model, as the file writer's
            _page_setup(ws, print_setup_of(sheet))
        for i, (anchor, png) in enumerate(sheet.images):
            _picture(ws, png, f"driftsheet {sheet.name} {i + 1}", anchor)
        record.sheets.add(sheet.name)
        record.marked.add(sheet.name)
    _drop_named(main, _chart_name(L.SCATTER_TITLE), native_charts)   # driftsheet 0.3's, now on Landing Points
    for name, (sheet, r, c) in rep.names.items():
        book.names.add(name, f"={a1.qualified(sheet, a1.ref(r, c))}")
    _write_record(book, record)
    return list(record.problems) + claim.notes + kept


def _write_record(book, record: Record) -> None:
    sheet = record.to_sheet()
    if L.RECORD_SHEET in [s.name for s in book.sheets]:
        ws = book.sheets[L.RECORD_SHEET]
        ws.clear_contents()
    else:
        ws = book.sheets.add(L.RECORD_SHEET, after=book.sheets[-1])
    _write_cells(ws, [(c.row, c.col, c.value) for c in sheet.cells])
    if getattr(getattr(book.app, "engine", None), "name", "") == "excel":
        try:
            ws.api.Visible = 2  # xlSheetVeryHidden (desktop Excel's object model)
        except (AttributeError, OSError) as e:
            _say(f"could not hide the record sheet ({type(e).__name__}: {e})")


#: Excel's XlPageOrientation.
XL_PORTRAIT, XL_LANDSCAPE = 1, 2


def _page_setup(ws, setup: "L.PrintSetup | None") -> None:
    """Set a sheet's page setup through Excel's object model (PageSetup, HPageBreaks), as
    :func:`driftsheet.xlsx.sheetxml.page_setup_xml` writes it into a file: orientation,
    fit to pages (False: as many as it takes), print area and titles, margins (points), the
    manual page breaks."""
    if setup is None:
        return
    ps = ws.api.PageSetup
    ps.Orientation = XL_LANDSCAPE if setup.landscape else XL_PORTRAIT
    ps.PaperSize = setup.paper
    if setup.fit_width or setup.fit_height:
        ps.Zoom = False
        ps.FitToPagesWide = setup.fit_width or False
        ps.FitToPagesTall = setup.fit_height or False
    if setup.area:
        ps.PrintArea = a1.absolute(setup.area)
    ps.PrintTitleRows = a1.absolute(setup.title_rows) if setup.title_rows else ""
    ps.PrintTitleColumns = a1.absolute(setup.title_cols) if setup.title_cols else ""
    for attr, inches in zip(("LeftMargin", "RightMargin", "TopMargin", "BottomMargin", "HeaderMargin",
                             "FooterMargin"), setup.margins):
        setattr(ps, attr, inches * 72)
    for r in setup.breaks_after:
        ws.api.HPageBreaks.Add(ws.api.Range(f"A{r + 1}"))


def _chart_name(title: str) -> str:
    """The name of driftsheet's chart (or its picture) of ``title`` on a sheet."""
    return f"driftsheet {title}"[:60]


def _drop_named(ws, name: str, native: bool) -> None:
    """Delete the picture (and, under desktop Excel, the chart) called ``name`` from ``ws``."""
    for shape in list(ws.pictures) + (list(ws.charts) if native else []):
        if shape.name == name:
            shape.delete()


def _charts(book, rep: WritePlan, ws, charts: list[Chart], native: bool) -> None:
    for spec in charts:
        name = _chart_name(spec.title)
        if native:
            _native_chart(book, ws, spec, name)
        else:
            fig = chart_figure(spec, [(s, *rep.series_values(s)) for s in spec.series])
            ws.pictures.add(fig, name=name, update=True, anchor=ws.range(spec.anchor))
            plt.close(fig)


def _picture(ws, png: bytes, name: str, anchor: str) -> None:
    fd, path = tempfile.mkstemp(suffix=".png")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(png)
        ws.pictures.add(path, name=name, update=True, anchor=ws.range(anchor))
    finally:
        os.unlink(path)


def _native_chart(book, ws, spec: Chart, name: str) -> None:
    """A native XY scatter through Excel's object model (desktop Excel on Windows)."""
    for ch in list(ws.charts):
        if ch.name == name:
            ch.delete()
    anchor = ws.range(spec.anchor)
    chart = ws.charts.add(anchor.left, anchor.top, spec.size_cm[0] * 28.35, spec.size_cm[1] * 28.35)
    chart.name = name
    chart.chart_type = "xy_scatter"
    c = chart.api[1]
    while c.SeriesCollection().Count:
        c.SeriesCollection(1).Delete()
    for s in spec.series:
        src = book.sheets[s.sheet]
        ser = c.SeriesCollection().NewSeries()
        ser.Name = s.title
        ser.XValues = src.range((s.first_row, s.x_col), (s.last_row, s.x_col)).api
        ser.Values = src.range((s.first_row, s.y_col), (s.last_row, s.y_col)).api
        colour = int(s.colour[4:6] + s.colour[2:4] + s.colour[0:2], 16)  # BGR
        if s.style in ("line", "held"):
            ser.ChartType = XL_XY_SCATTER_LINES_NO_MARKERS
            ser.Format.Line.ForeColor.RGB = colour
            ser.Format.Line.Weight = LINE_WIDTH_PT
            if s.style == "held":
                ser.Format.Line.DashStyle = MSO_LINE_DASH
        else:
            ser.ChartType = XL_XY_SCATTER
            ser.MarkerStyle = MARKER_CIRCLE if s.style == "markers" else MARKER_DIAMOND
            ser.MarkerSize = MARKER_SIZE[s.style]
            ser.MarkerBackgroundColor = colour
            ser.MarkerForegroundColor = colour
    c.HasTitle = True
    c.ChartTitle.Text = spec.title
    for i in sorted(spec.hidden_legend, reverse=True):   # a series drawn twice is named once
        c.Legend.LegendEntries(i + 1).Delete()
    if spec.y_log:   # before its bounds, which are then powers of ten
        c.Axes(XL_VALUE).ScaleType = XL_SCALE_LOGARITHMIC
    for axis, title, lim, major in ((XL_CATEGORY, spec.x_title, spec.x_lim, spec.x_major),
                                    (XL_VALUE, spec.y_title, spec.y_lim, spec.y_major)):
        ax = c.Axes(axis)
        ax.HasTitle = True
        ax.AxisTitle.Text = title
        if lim:
            ax.MinimumScale, ax.MaximumScale = lim
        if major:
            ax.MajorUnit = major


def _show_error(book, ui: _Excel, message: str) -> None:
    """The message in a message box and in the Results area's warnings."""
    ui.alert(message)
    try:
        cell = book.sheets[L.MAIN_SHEET].range(L.ResultsLayout(a1.ref(*results_anchor(book))).warning_cell(0))
        cell.value = f"driftsheet could not run: {message}"
    except (KeyError, ValueError, AttributeError, OSError) as e:  # no main sheet: the message box has said it
        _say(f"could not write the error into the Results area ({type(e).__name__}: {e})")


def saved_winds(book, inp, loc):
    """The wind source and ensemble members from the Forecast and Ensemble Winds sheets of
    the book as last saved (``driftsheet wind`` writes them; Excel does not change them)."""
    path = Path(getattr(book, "fullname", "") or "")
    if not path.is_file():
        if inp.error_model == "ensemble":
            raise DriftsheetError(f"{book.name}: error_model is ensemble, but the book is not saved, so its "
                                  f"'{L.ENSEMBLE_SHEET}' sheet cannot be read; save it and press again")
        return TYPED, None, []
    return winds_of_book(path, read_workbook_bytes(path), inp, loc)


def saved_rocket_source(book, inp) -> str:
    """Where the rocket came from, from the Design sheet of the book as last saved
    (`driftsheet import` writes it; Excel does not change it): "typed" for an unsaved book."""
    from ..workbook.design_sheet import read_design, rocket_source
    from ..workbook.ownership import owned_sheet_names
    from ..xlsx.package import Package
    path = Path(getattr(book, "fullname", "") or "")
    if not path.is_file():
        return "typed"
    data = read_workbook_bytes(path)
    return rocket_source(read_design(path, data, owned_sheet_names(Package.from_bytes(data))), inp)


def saved_tilt(book, inp):
    """The answer of the Tilt sheet of the book as last saved (`driftsheet tilt` writes it), or None."""
    from ..xlsx.package import Package
    from ..workbook.tilt_sheet import read_tilt
    path = Path(getattr(book, "fullname", "") or "")
    return read_tilt(Package.from_bytes(read_workbook_bytes(path)), inp) if path.is_file() else None


def saved_ascent(book, inp):
    """The Ascent sheet of the book as last saved, where ``ascent`` is yes (else None); an
    unsaved book has none to read."""
    if not inp.ascent:
        return None
    from ..workbook.ascent_sheet import read_ascent
    from ..workbook.ownership import owned_sheet_names
    from ..xlsx.package import Package
    path = Path(getattr(book, "fullname", "") or "")
    if not path.is_file():
        raise DriftsheetError(f"{book.name}: ascent is yes, but the book is not saved, so its '{L.ASCENT_SHEET}' "
                              f"sheet cannot be read; save it and press again")
    data = read_workbook_bytes(path)
    return read_ascent(path, data, owned_sheet_names(Package.from_bytes(data)))


def run(book) -> WritePlan:
    """Read, simulate and write back into ``book`` (an xlwings Book). Raises
    :class:`DriftsheetError` for anything the user can fix."""
    ui = _Excel(book)
    src = XlwingsSource(book)
    if L.MAIN_SHEET not in [s.name for s in book.sheets]:
        raise DriftsheetError(f"{book.name}: has no sheet '{L.MAIN_SHEET}'; create the workbook with "
                              f"`driftsheet new book.xlsm`")
    values, loc, _ = reader.read_inputs(src, book.name)
    inp = reader.check_inputs(values, loc, book.name)
    source, ensemble, notes = saved_winds(book, inp, loc)
    legacy = legacy_error_model(values)[1]
    if legacy:
        notes.insert(0, f"{book.name}: {legacy}")
    ui.status("driftsheet: running the passes...")
    result = simulate(inp, progress=ui.progress, ensemble=ensemble, wind_source=source, ascent=saved_ascent(book, inp))
    result.warnings += notes
    result.rocket_source = saved_rocket_source(book, inp)
    result.rod_tilt = saved_tilt(book, inp)
    result.passes_source = reader.passes_source({}, values, loc)
    plan = build_plan(result, results_anchor(book))
    ui.status("driftsheet: writing the results...")
    for note in write_plan(book, plan, native_charts=ui.native_charts) + _mark_changed_inputs(book, inp):
        _say(f"warning: {note}")
    return plan


def _mark_changed_inputs(book, inp) -> list[str]:
    """A launch window or limits of other inputs than this run's are marked stale, through
    Excel, as a run from the command line marks them (:mod:`driftsheet.workbook.stale`)."""
    record = read_record(book, results_anchor(book))
    names = [s.name for s in book.sheets]
    notes = []
    for name, what, command, shown in changed_sheets(record, inp, results=False):   # the Results: this run's
        if name not in names or not is_ours(name, record, _first_row(book, name)):
            continue
        cell = book.sheets[name].range("A1")
        cell.value = stale_line(cell.value, what, command, changed_why(shown))
        notes.append(changed_note(name, command, shown))
    return notes


def press_to_run(book=None) -> None:
    """Entry point of the "Press to Run" button (``xw.Book.caller()`` when no book is given)."""
    import xlwings as xw
    book = book or xw.Book.caller()
    ui = _Excel(book)
    try:
        run(book)  # warnings are written into the Results area
    except DriftsheetError as e:
        _show_error(book, ui, str(e))
    except Exception as e:  # noqa: BLE001 - never a bare traceback in Excel
        _show_error(book, ui, f"unexpected {type(e).__name__}: {e}. Please report this with the workbook.")
    finally:
        ui.status(None)
