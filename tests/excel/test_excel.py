"""press_to_run through xlwings' real object model on Linux: the remote engine, fed the
payload xlwings' VBA client would send for our template, returns the actions Excel would
apply. The engine needs XLWINGS_LICENSE_KEY=noncommercial, which these tests set in the
environment of the child process that runs it, not globally."""
import importlib.metadata
import importlib.util
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import openpyxl
import pytest

from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet import simulate
from driftsheet.model.inputs import BOOK_SPECS as SPECS, paper_example
from helpers import xlsm_template

# xlwings itself is imported by the child process only (importing it here cost each worker a second)
REMOTE_BAS = Path(importlib.util.find_spec("xlwings").origin).parent / "addin" / "Remote.bas"
CLIENT_SUBS = set(re.findall(r"^Sub (\w+)\(wb As Workbook, action As Dictionary\)", REMOTE_BAS.read_text(),
                             re.M))


CHILD = Path(__file__).with_name("xlwings_remote.py")
ANSWER = "xlwings_remote: "   # as the child starts its answers
pytestmark = pytest.mark.slow  # each test runs xlwings in a child process


_child: dict = {}


def child() -> subprocess.Popen:
    """The child process that presses the button (xlwings_remote.py --serve), started on the
    module's first press and stopped after its last: a new interpreter importing xlwings,
    matplotlib and driftsheet for each press cost more than the press. It reads each payload
    from its file, as a new process would; one that failed or died is replaced."""
    proc = _child.get("proc")
    if proc is None or proc.poll() is not None:
        env = dict(os.environ, XLWINGS_LICENSE_KEY="noncommercial")
        proc = _child["proc"] = subprocess.Popen([sys.executable, str(CHILD), "--serve"], env=env,
                                                 stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    return proc


@pytest.fixture(scope="module", autouse=True)
def _stop_the_child():
    yield
    proc = _child.pop("proc", None)
    if proc is not None:
        proc.stdin.close()
        proc.wait(60)


def remote(tmp_path, p: dict, *mode) -> dict:
    import threading
    src, out = tmp_path / "payload.json", tmp_path / "actions.json"
    src.write_text(json.dumps(p, default=str))
    proc = child()
    watchdog = threading.Timer(300, proc.kill)
    watchdog.start()
    lines = []
    try:
        proc.stdin.write(json.dumps([str(src), str(out), *mode]) + "\n")
        proc.stdin.flush()
        for line in proc.stdout:
            if line.startswith(ANSWER):
                lines.append(line[len(ANSWER):].rstrip("\n"))
                if lines[0] == "done" or lines[-1] == "end":
                    break
    finally:
        watchdog.cancel()
        if lines[:1] != ["done"]:
            proc.kill()              # the next press gets a new child
            proc.wait()
    assert lines[:1] == ["done"], "\n".join(lines) or f"the child exited with {proc.poll()}"
    d = json.loads(out.read_text())
    assert d["engine"] == "remote"
    return d


def payload(path: Path, changes: dict | None = None) -> dict:
    """What the add-in's VBA client (Remote.bas) sends: book, names, sheets with values."""
    wb = openpyxl.load_workbook(path)
    names = []
    for name, dn in wb.defined_names.items():
        dest = list(dn.destinations)
        if len(dest) != 1:
            continue
        sheet, rng = dest[0]
        names.append(dict(name=name, sheet_index=wb.sheetnames.index(sheet), address=rng.replace("$", ""),
                          book_scope=True, scope_sheet_name=None, scope_sheet_index=None))
    sheets = []
    for ws in wb.worksheets:
        values = [[c.value for c in row] for row in ws.iter_rows(min_row=1, max_row=ws.max_row, min_col=1,
                                                                 max_col=ws.max_column)]
        sheets.append(dict(name=ws.title, values=values or [[]], pictures=[], tables=[], charts=[]))
    p = dict(client="VBA", version=importlib.metadata.version("xlwings"),
             book=dict(name=path.name, active_sheet_index=0, selection="A1"), names=names, sheets=sheets)
    for key, value in (changes or {}).items():
        n = next(n for n in names if n["name"] == key)
        r, c = a1.rc(n["address"])
        sheets[n["sheet_index"]]["values"][r - 1][c - 1] = value
    return p


_pressed: dict = {}
PRESSED = {"points": 1500, "seed": 4}   # the template pressed with these: one press for the tests that read it


def press(tmp_path, changes=None):
    """The actions of a press on the template with ``changes`` typed in; the same payload
    gives the same actions, so each is pressed once a module and handed out as a copy."""
    import copy
    key = json.dumps(changes, sort_keys=True)
    if key not in _pressed:
        path = tmp_path / "book.xlsm"
        path.write_bytes(xlsm_template())
        _pressed[key] = remote(tmp_path, payload(path, changes))["actions"]
    return copy.deepcopy(_pressed[key])


def test_every_action_is_one_the_vba_client_applies(tmp_path):
    assert {"setValues", "namesAdd", "addSheet", "alert"} <= CLIENT_SUBS
    actions = press(tmp_path, PRESSED)
    assert actions
    assert {a["func"] for a in actions} <= CLIENT_SUBS


def grid_value(actions, sheet_pos, row, col):
    """The value the actions leave in a cell (1-based row/col), the last write winning."""
    v = None
    for a in actions:
        if a["func"] != "setValues" or a["sheet_position"] != sheet_pos:
            continue
        r0, c0 = a["start_row"], a["start_column"]
        if r0 <= row - 1 < r0 + a["row_count"] and c0 <= col - 1 < c0 + a["column_count"]:
            v = a["values"][row - 1 - r0][col - 1 - c0]
    return v


def test_results_go_to_the_named_cells(tmp_path):
    actions = press(tmp_path, PRESSED)
    r = simulate(paper_example(), **PRESSED)
    names = {a["args"][0]: a["args"][1] for a in actions if a["func"] == "namesAdd"}
    assert set(L.RESULTS.names()) <= set(names)
    checks = {f"result_{stem}_{col}": getattr(summary_of(r), col)
              for stem, _, _, summary_of in L.STATS_ROWS for col, _ in L.STATS_COLUMNS}
    for line in L.MEAN_PASS_LINES + L.SCATTER_LINES + L.RUN_LINES[:3]:
        checks[line.name] = line.value(r, None)
    for name, want in checks.items():
        m = re.fullmatch(r"='Input & Output'!\$([A-Z]+)\$(\d+)", names[name])
        r, c = a1.rc(m.group(1) + m.group(2))
        got = grid_value(actions, 0, r, c)
        assert got == (pytest.approx(want, rel=1e-12) if isinstance(want, float) else want), name


def test_sheets_and_landing_points_are_written(tmp_path):
    actions = press(tmp_path, PRESSED)     # the press the tests above read
    added = [a["args"][1] for a in actions if a["func"] == "addSheet"]
    assert added == list(L.OUTPUT_SHEETS)
    r = simulate(paper_example(), **PRESSED)
    # after the template's sheets: the input sheets, xlwings.conf and the record
    pos = len(L.INPUT_SHEETS) + 2 + list(L.OUTPUT_SHEETS).index(L.POINTS_SHEET)
    east = np.array([grid_value(actions, pos, 3 + i, 2) for i in range(PRESSED["points"])])
    np.testing.assert_allclose(east, r.east_m, rtol=1e-12)
    # the columns of each table fitted to its headings and its first rows (not all 1,500)
    from driftsheet.excel.xlwings_book import AUTOFIT_ROWS
    fits = [a for a in actions if a["func"] == "setAutofit" and a["sheet_position"] == pos]
    assert fits and all(a["args"] == ["columns"] for a in fits)
    table = max(fits, key=lambda a: a["row_count"])
    assert (table["start_row"], table["row_count"]) == (0, 2 + AUTOFIT_ROWS)
    # without native charts on this engine, the five charts arrive as pictures, and the
    # Report sheet holds the one-page RSO report
    assert sum(a["func"] in ("addPicture", "updatePicture") for a in actions) == 5 + 1


def test_a_0_3_books_scatter_picture_on_the_main_sheet_is_deleted(tmp_path):
    """driftsheet 0.3 put the scatter (a picture under this engine) on Input & Output; it is on
    Landing Points now, so the button's run deletes the main sheet's old one, and only it."""
    path = tmp_path / "book.xlsm"
    path.write_bytes(xlsm_template())
    p = payload(path)
    pic = dict(height=100, width=100, left=0, top=0, lock_aspect_ratio=True)
    p["sheets"][0]["pictures"] = [dict(pic, name="My logo", id=1),
                                  dict(pic, name=f"driftsheet {L.SCATTER_TITLE}", id=2)]
    actions = remote(tmp_path, p)["actions"]
    deleted = [a for a in actions if a["func"] == "deletePicture"]
    assert [(a["sheet_position"], a["args"]) for a in deleted] == [(0, [1])]     # the second picture of sheet 0


def test_a_typo_is_shown_in_excel_not_as_a_traceback(tmp_path):
    actions = press(tmp_path, {"mass_kg": "eight"})
    alerts = [a for a in actions if a["func"] == "alert"]
    assert len(alerts) == 1
    text = alerts[0]["args"][0]
    assert f"cell {L.input_cell('mass_kg')} (Rocket dry mass)" in text and "'eight'" in text
    r, c = L.RESULTS.warning_cell(0)
    assert "could not run" in grid_value(actions, 0, r, c)
    assert {a["func"] for a in actions} <= CLIENT_SUBS


def test_inputs_read_through_xlwings_equal_the_openpyxl_reading(tmp_path):
    path = tmp_path / "book.xlsm"
    path.write_bytes(xlsm_template())
    values = remote(tmp_path, payload(path), "read")["values"]
    from driftsheet import Inputs
    assert Inputs.from_dict(values) == Inputs.from_dict(paper_example())
    assert {s.key for s in SPECS} == set(values)


def test_pressed_after_an_input_was_edited_a_launch_window_of_the_old_inputs_is_marked_stale(tmp_path, capsys):
    """The button marks a launch window of other inputs stale, as a run from the command line
    does (tests/workbook/test_stale.py), through Excel's own cells."""
    import shutil

    from helpers import ROOT, cli
    book = tmp_path / "lw.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    assert cli("window", book, "--from", "2027-06-12T11:00Z", "--to", "2027-06-12T12:00Z", "--points", 500, "-q",
               capsys=capsys)[0] == 0
    pos = openpyxl.load_workbook(book).sheetnames.index(L.WINDOW_SHEET)
    unchanged = remote(tmp_path, payload(book, {"points": 500}))["actions"]
    assert grid_value(unchanged, pos, 1, 1) is None            # the same inputs: the window is left as it is
    actions = remote(tmp_path, payload(book, {"points": 500, "range_radius_m": 2500.0}))["actions"]
    assert grid_value(actions, pos, 1, 1) == ("STALE: this launch window was flown before inputs were changed "
                                             "(range_radius_m); run driftsheet window on this book again")


def test_the_excel_button_reads_a_percent_cell_as_excel_shows_it():
    """Through xlwings a cell's number format is Excel's own string: '0%' shows 0.05 as 5%, and
    the threshold is read as 5; an engine that cannot say (the remote one raises) reads it as
    stored."""
    from types import SimpleNamespace as NS

    from driftsheet.excel.xlwings_book import XlwingsSource
    from driftsheet.model.inputs import SPEC_BY_KEY
    from driftsheet.workbook.reader import as_shown

    class Unknown:
        value = 0.05

        @property
        def number_format(self):
            raise NotImplementedError("Reading the number format synchronously isn't supported on this engine")

    cells = {"C1": NS(value=0.05, number_format="0%"), "C2": NS(value=0.05, number_format="0.00"), "C3": Unknown()}
    src = XlwingsSource(NS(sheets={"S": NS(range=lambda ref: cells[ref])}))
    spec = SPEC_BY_KEY["outside_threshold_pct"]
    shown = [as_shown(spec, src.value("S", c), lambda c=c: src.shows_percent("S", c)) for c in ("C1", "C2", "C3")]
    assert shown == [pytest.approx(5.0), 0.05, 0.05]


def test_under_desktop_excel_a_sheet_gets_the_page_setup_the_file_writer_gives_it():
    """Press to Run under desktop Excel (Windows) sets each sheet's page setup through Excel's
    object model, as the file writer writes it: A4, orientation, fit to pages (False for as
    many as it takes), print area and titles absolute, margins in points, manual breaks. Excel
    itself cannot run here: a stand-in object records what is set."""
    from types import SimpleNamespace

    from driftsheet.excel.xlwings_book import XL_LANDSCAPE, _page_setup
    breaks = []
    ws = SimpleNamespace(api=SimpleNamespace(PageSetup=SimpleNamespace(), Range=lambda a: f"range {a}",
                                             HPageBreaks=SimpleNamespace(Add=breaks.append)))
    setup = L.PrintSetup(True, 1, 0, "A1:M54", "20:21", L.NARROW_MARGINS, (33,), "A:A")
    _page_setup(ws, setup)
    ps = ws.api.PageSetup
    assert (ps.Orientation, ps.PaperSize, ps.Zoom, ps.FitToPagesWide, ps.FitToPagesTall) == (XL_LANDSCAPE, 9, False,
                                                                                          1, False)
    assert (ps.PrintArea, ps.PrintTitleRows, ps.PrintTitleColumns) == ("$A$1:$M$54", "$20:$21", "$A:$A")
    assert (ps.LeftMargin, ps.TopMargin, ps.FooterMargin) == (0.25 * 72, 0.45 * 72, 0.2 * 72)
    assert breaks == ["range A34"]                          # a new page from row 34


def test_text_typed_on_driftsheets_sheet_is_kept_in_its_notes_by_press_to_run(tmp_path):
    """Issue 35: Press to Run, as the command line, moves what the user typed on one of
    driftsheet's sheets to its Notes column before it replaces the sheet."""
    from driftsheet.cli import main
    from driftsheet.workbook.sheet_notes import NOTES_TITLE
    path = tmp_path / "book.xlsm"
    path.write_bytes(xlsm_template())
    assert main([str(path), "--points", "200", "-q"]) == 0      # the record now knows what it wrote there
    p = payload(path)
    report = next(s for s in p["sheets"] if s["name"] == L.REPORT_SHEET)
    width = len(report["values"][0])
    report["values"].append([None, "RSO signed off: J. Smith"] + [None] * (width - 2))
    row = len(report["values"])
    actions = remote(tmp_path, p)["actions"]
    written = [v for a in actions if a["func"] == "setValues" for line in a["values"] for v in line]
    assert f"B{row}: RSO signed off: J. Smith" in written and NOTES_TITLE in written
