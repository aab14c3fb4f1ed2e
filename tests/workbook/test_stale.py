"""Results of other inputs say so: after `driftsheet wind` or `driftsheet import` changes a
book's inputs, its Results area and Report sheet are marked stale until the next run."""
import shutil

import openpyxl

from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from helpers import ROOT, cli, named_value, ran_template, read_book, set_cell


def _run_book(tmp_path, capsys):
    """The paper sample after a run (made once: helpers.ran_template), its run's time and advice."""
    book = ran_template(tmp_path, "--points", 500, "--seed", 1, "-q", name="day.xlsx",
                        source=ROOT / "samples" / "paper-example.xlsx")
    wb = read_book(book)
    return book, named_value(wb, "result_run_at"), named_value(wb, "result_advice")


def test_new_winds_mark_the_results_and_the_report_stale_until_the_next_run(tmp_path, capsys):
    book, run_at, advice = _run_book(tmp_path, capsys)
    rc, out, err = cli("wind", book, "--csv", ROOT / "samples" / "launch-window-winds.csv", "--time",
                       "2027-06-12T10:00Z", capsys=capsys)
    assert rc == 0, err
    assert f"the results in the book are of the run at {run_at} UTC and are marked stale" in err
    wb = read_book(book)
    why = "the F214 rows were read again (CSV table, valid 2027-06-12T10:00Z)"
    assert named_value(wb, L.RESULTS_NAME) == (f"Results ±3σ — STALE: of the run at {run_at} UTC, before {why}. Run "
                                               f"driftsheet on this book again before relying on them")
    assert named_value(wb, "result_advice") == f"STALE (see the title): {advice}"
    assert wb[L.REPORT_SHEET]["A1"].value == (f"STALE: this report is of the run at {run_at} UTC, before {why}; run "
                                              f"driftsheet on this book again")
    # a second change marks it once, not twice
    assert cli("wind", book, "--csv", ROOT / "samples" / "launch-window-winds.csv", "--time", "2027-06-12T11:00Z",
               "-q", capsys=capsys)[0] == 0
    wb = read_book(book)
    assert named_value(wb, "result_advice") == f"STALE (see the title): {advice}"
    assert "valid 2027-06-12T11:00Z" in named_value(wb, L.RESULTS_NAME)
    assert "valid 2027-06-12T10:00Z" not in named_value(wb, L.RESULTS_NAME)
    # an imported rocket adds its own reason to the title's, and the Report's
    assert cli("import", ROOT / "samples" / "dual-deploy.ork", book, "-q", capsys=capsys)[0] == 0
    wb = read_book(book)
    both = ("the F214 rows were read again (CSV table, valid 2027-06-12T11:00Z), and before the rocket was imported "
            "from dual-deploy.ork")
    assert named_value(wb, L.RESULTS_NAME) == (f"Results ±3σ — STALE: of the run at {run_at} UTC, before {both}. Run "
                                               f"driftsheet on this book again before relying on them")
    assert named_value(wb, "result_advice") == f"STALE (see the title): {advice}"
    assert wb[L.REPORT_SHEET]["A1"].value == (f"STALE: this report is of the run at {run_at} UTC, before {both}; run "
                                              f"driftsheet on this book again")
    # the next run writes its own results over the marks: they are driftsheet's cells
    rc, out, err = cli(book, "--points", 500, "--seed", 1, "-q", capsys=capsys)
    assert rc == 0, err
    wb = read_book(book)
    assert named_value(wb, L.RESULTS_NAME) == "Results ±3σ — landings relative to the sub-apogee point"
    assert not str(named_value(wb, "result_advice")).startswith("STALE")
    assert wb[L.REPORT_SHEET]["A1"].value == "driftsheet — RSO report"


def test_a_cell_the_user_changed_is_not_marked_and_a_book_without_a_run_is_left_alone(tmp_path, capsys):
    book, run_at, advice = _run_book(tmp_path, capsys)
    set_cell(book, "result_advice", "my own note")
    assert cli("wind", book, "--csv", ROOT / "samples" / "launch-window-winds.csv", "-q", capsys=capsys)[0] == 0
    wb = read_book(book)
    assert named_value(wb, "result_advice") == "my own note"
    assert named_value(wb, L.RESULTS_NAME).startswith("Results ±3σ — STALE: of the run at")
    fresh = tmp_path / "fresh.xlsx"
    assert cli("new", fresh, "-q", capsys=capsys)[0] == 0
    rc, out, err = cli("wind", fresh, "--csv", ROOT / "samples" / "launch-window-winds.csv", capsys=capsys)
    assert rc == 0 and "stale" not in err
    assert named_value(read_book(fresh), L.RESULTS_NAME).startswith("Results ±3σ — landings")


def test_an_imported_rocket_marks_the_results_stale(tmp_path, capsys):
    book, run_at, advice = _run_book(tmp_path, capsys)
    rc, out, err = cli("import", ROOT / "samples" / "dual-deploy.ork", book, capsys=capsys)
    assert rc == 0, err
    wb = read_book(book)
    assert named_value(wb, L.RESULTS_NAME).startswith(f"Results ±3σ — STALE: of the run at {run_at} UTC, before the "
                                                      f"rocket was imported from dual-deploy.ork.")


def test_new_winds_mark_a_launch_window_and_limits_stale(tmp_path, capsys):
    book = tmp_path / "day.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    for command in ("window", "limits"):
        assert cli(command, book, "--from", "2027-06-12T11:00Z", "--to", "2027-06-12T12:00Z", "--points", 500, "-q",
                   capsys=capsys)[0] == 0
    rc, out, err = cli("wind", book, "--csv", ROOT / "samples" / "launch-window-winds.csv", "--time",
                       "2027-06-12T09:00Z", "--hours", 3, capsys=capsys)
    assert rc == 0, err
    wb = read_book(book)
    why = "the F214 rows were read again (CSV table, valid 2027-06-12T09:00Z)"
    assert wb[L.WINDOW_SHEET]["A1"].value == (f"STALE: this launch window was flown before {why}; run driftsheet "
                                              f"window on this book again")
    assert wb[L.LIMITS_SHEET]["A1"].value.startswith(f"STALE: these limits were found before {why}")
    assert "the 'Launch Window' sheet is marked stale: run driftsheet window on the book again" in err
    # a change of another input adds its reason; a second change of the same one replaces its own
    assert cli("import", ROOT / "samples" / "dual-deploy.ork", book, "-q", capsys=capsys)[0] == 0
    rocket = "the rocket was imported from dual-deploy.ork"
    assert read_book(book)[L.WINDOW_SHEET]["A1"].value == (
        f"STALE: this launch window was flown before {why}, and before {rocket}; run driftsheet window on this book "
        f"again")
    assert cli("wind", book, "--csv", ROOT / "samples" / "launch-window-winds.csv", "--time", "2027-06-12T10:00Z",
               "--hours", 3, "-q", capsys=capsys)[0] == 0
    wb = read_book(book)
    later = "the F214 rows were read again (CSV table, valid 2027-06-12T10:00Z)"
    for sheet, what, command in ((L.WINDOW_SHEET, "this launch window was flown", "window"),
                                 (L.LIMITS_SHEET, "these limits were found", "limits")):
        assert wb[sheet]["A1"].value == (f"STALE: {what} before {rocket}, and before {later}; run driftsheet "
                                         f"{command} on this book again")
    assert cli("window", book, "--points", 500, "-q", capsys=capsys)[0] == 0
    assert read_book(book)[L.WINDOW_SHEET]["A1"].value.startswith("Launch window: the same flight")


def test_a_run_on_inputs_edited_by_hand_marks_a_launch_window_and_limits_of_the_old_ones(tmp_path, capsys):
    """The window and the limits record the inputs they were made from. A run after an input was
    edited in Excel left them as they were, of the old range and main: it marks them stale and
    names what changed. Other passes or another seed change nothing; F214 rows typed by hand
    change the limits (which fly the book's rows) and not the window (which flies each stored
    hour's)."""
    book = tmp_path / "day.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    assert cli("window", book, "--from", "2027-06-12T11:00Z", "--to", "2027-06-12T12:00Z", "--points", 500, "-q",
               capsys=capsys)[0] == 0
    assert cli("limits", book, "--points", 500, "-q", capsys=capsys)[0] == 0      # in the book's own F214 rows
    titles = {s: read_book(book)[s]["A1"].value for s in (L.WINDOW_SHEET, L.LIMITS_SHEET)}
    rc, out, err = cli(book, "--points", 700, "--seed", 9, "-q", capsys=capsys)
    assert rc == 0 and "stale" not in err
    assert {s: read_book(book)[s]["A1"].value for s in titles} == titles
    # an F214 row typed by hand: the limits flew the book's rows, the window each hour's own
    wb = openpyxl.load_workbook(book)
    r0, c0, _, _ = a1.span(L.F214_AREA.data_range())
    wb[L.MAIN_SHEET].cell(r0, c0 + 3).value = float(wb[L.MAIN_SHEET].cell(r0, c0 + 3).value) + 5.0
    wb.save(book)
    rc, out, err = cli(book, "--points", 500, "-q", capsys=capsys)
    wb = read_book(book)
    assert wb[L.WINDOW_SHEET]["A1"].value == titles[L.WINDOW_SHEET]
    assert wb[L.LIMITS_SHEET]["A1"].value == ("STALE: these limits were found before inputs were changed (f214_input); "
                                              "run driftsheet limits on this book again")
    set_cell(book, "range_radius_m", 2500.0)
    set_cell(book, "main_ft", 600.0)
    # --no-save says so, and marks nothing (it writes nothing)
    from helpers import digest
    before = digest(book)
    rc, out, err = cli(book, "--points", 500, "--no-save", capsys=capsys)
    assert rc == 0 and digest(book) == before
    assert ("the 'Launch Window' sheet was made before main_ft, range_radius_m changed: run driftsheet window on the "
            "book again") in err
    rc, out, err = cli(book, "--points", 500, capsys=capsys)
    assert rc == 0, err
    assert ("the 'Launch Window' sheet was made before main_ft, range_radius_m changed, and is marked stale: run "
            "driftsheet window on the book again") in err
    wb = read_book(book)
    assert wb[L.WINDOW_SHEET]["A1"].value == ("STALE: this launch window was flown before inputs were changed (main_ft, "
                                              "range_radius_m); run driftsheet window on this book again")
    assert wb[L.LIMITS_SHEET]["A1"].value == ("STALE: these limits were found before inputs were changed (f214_input, "
                                              "main_ft, range_radius_m); run driftsheet limits on this book again")
    # the window flown again is of these inputs, and says so no more
    assert cli("window", book, "--from", "2027-06-12T11:00Z", "--to", "2027-06-12T12:00Z", "--points", 500, "-q",
               capsys=capsys)[0] == 0
    rc, out, err = cli(book, "--points", 500, capsys=capsys)
    assert "'Launch Window' sheet was made before" not in err and "'Limits' sheet was made before" in err
    assert read_book(book)[L.WINDOW_SHEET]["A1"].value == titles[L.WINDOW_SHEET]


def test_a_window_or_limits_on_inputs_edited_by_hand_mark_the_results_of_the_old_ones(tmp_path, capsys):
    """The record keeps the inputs a run flew. A launch window or limits flown after an input
    was edited in Excel would leave beside them Results of the old mass: they mark the Results
    and the Report stale, naming the inputs that changed, and the next run clears the marks.
    Results already marked stale (by new winds) keep their one mark."""
    from helpers import digest
    from driftsheet.xlsx.package import Package
    from driftsheet.workbook.record import read_record
    from driftsheet.workbook.flown import flown_inputs
    from driftsheet import Inputs
    from driftsheet.workbook.reader import read_book_inputs
    book = tmp_path / "day.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    assert cli(book, "--points", 500, "--seed", 1, "-q", capsys=capsys)[0] == 0
    wb = read_book(book)
    run_at, advice = named_value(wb, "result_run_at"), named_value(wb, "result_advice")
    # the record holds what the run flew, the run's own passes and seed left out
    inp = Inputs.from_dict(read_book_inputs(book, book.read_bytes()).values)
    record = read_record(Package.from_bytes(book.read_bytes()), a1.rc(L.RESULTS.anchor))
    assert record.flown[L.MAIN_SHEET] == flown_inputs(inp) and '"points"' not in record.flown[L.MAIN_SHEET]
    # other passes or another seed for the window change nothing
    window = ("window", book, "--from", "2027-06-12T11:00Z", "--to", "2027-06-12T12:00Z", "--points", 300)
    rc, out, err = cli(*window, "--seed", 5, "-q", capsys=capsys)
    assert rc == 0 and "stale" not in err
    assert named_value(read_book(book), L.RESULTS_NAME).startswith("Results ±3σ — landings")
    set_cell(book, "mass_kg", 9.5)
    before = digest(book)
    rc, out, err = cli(*window, "--no-save", capsys=capsys)
    assert rc == 0 and digest(book) == before
    assert (f"the results in the book (of the run at {run_at} UTC) were found before mass_kg changed: run "
            f"driftsheet on the book again") in err
    rc, out, err = cli(*window, capsys=capsys)
    assert rc == 0 and (f"the results in the book (of the run at {run_at} UTC) were found before mass_kg changed, "
                        f"and are marked stale: run driftsheet on the book again") in err
    wb = read_book(book)
    why = "inputs were changed (mass_kg)"
    assert named_value(wb, L.RESULTS_NAME) == (f"Results ±3σ — STALE: of the run at {run_at} UTC, before {why}. Run "
                                               f"driftsheet on this book again before relying on them")
    assert named_value(wb, "result_advice") == f"STALE (see the title): {advice}"
    assert wb[L.REPORT_SHEET]["A1"].value == (f"STALE: this report is of the run at {run_at} UTC, before {why}; run "
                                              f"driftsheet on this book again")
    assert not str(wb[L.WINDOW_SHEET]["A1"].value).startswith("STALE")    # the window is of these inputs
    # the next run is of the book's inputs: no mark
    assert cli(book, "--points", 500, "--seed", 1, "-q", capsys=capsys)[0] == 0
    wb = read_book(book)
    assert named_value(wb, L.RESULTS_NAME) == "Results ±3σ — landings relative to the sub-apogee point"
    # new winds mark the Results; the limits on the edited mass after them add no second reason
    assert cli("wind", book, "--csv", ROOT / "samples" / "launch-window-winds.csv", "--time", "2027-06-12T12:00Z",
               "-q", capsys=capsys)[0] == 0
    marked = named_value(read_book(book), L.RESULTS_NAME)
    set_cell(book, "mass_kg", 9.0)
    rc, out, err = cli("limits", book, "--points", 300, capsys=capsys)
    assert rc == 0 and "were found before" not in err
    assert named_value(read_book(book), L.RESULTS_NAME) == marked


def test_a_damaged_or_hostile_record_of_inputs_is_read_as_no_change_never_unexpected():
    """The record's inputs of a sheet (a very hidden cell a tool may damage) nested 30,000
    deep ended a run in "unexpected RecursionError", and a bare number in "unexpected
    TypeError": what is not driftsheet's object of inputs names no change."""
    import json
    from driftsheet.model.inputs import Inputs, paper_example
    from driftsheet.workbook.stale import changed_inputs, flown_inputs
    inp = Inputs.from_dict(paper_example())
    for text in ("[" * 30_000, "5", "[1, 2, 3]", "{not json", '"text"'):
        assert changed_inputs(text, inp) == []
    recorded = json.loads(flown_inputs(inp))
    recorded["mass_kg"] = recorded["mass_kg"] + 1
    assert changed_inputs(json.dumps(recorded), inp) == ["mass_kg"]
