"""driftsheet changes only what it owns: its own sheets and charts, the Results cells it
writes, and the workbook-level entries those need. Every other part of the book comes back
byte-identical, and a second run changes nothing more."""
import os
import re
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import openpyxl
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from driftsheet.errors import FileProblem
from driftsheet.commands.run import run_book
from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet.workbook import safe_io
from driftsheet.xlsx.package import Package
from driftsheet.workbook.record import results_cells

from helpers import FakeMsvcrt, cli, digest, named_value, new_book, ran_template, read_book, set_cell
from userbooks import (drawing_without_ours, main_sheet_without, openpyxl_book, owned_cells, owned_parts, parts, row_heights,
                       with_xml_content)

HERE = Path(__file__).resolve().parent


def untouched(before: dict[str, bytes], path: Path, original: Path | None = None) -> list[str]:
    """The parts of ``before`` that changed although driftsheet does not own them."""
    after = parts(path)
    owned = owned_parts(path)
    changed = [n for n in before if n not in owned and before[n] != after.get(n)]
    return changed


def assert_only_ours_changed(before_path_copy: Path, path: Path):
    before = parts(before_path_copy)
    assert untouched(before, path) == []
    cells = owned_cells(path) | results_cells(L.RESULTS.title())
    old, new = main_sheet_without(before_path_copy, cells), main_sheet_without(path, cells)
    if not re.search(rb"<(\w+:)?drawing\b", old):  # driftsheet's chart needed a drawing of its own
        new = re.sub(rb"<(\w+:)?drawing\b[^>]*/>", b"", new, count=1)
    assert new == old
    # a row may be raised to hold a wrapped result, never lowered
    was, now = row_heights(before_path_copy), row_heights(path)
    assert [r for r, h in was.items() if now.get(r, 0.0) < h] == []
    mine = drawing_without_ours(before_path_copy)
    if mine is not None:
        assert drawing_without_ours(path) == mine


RUN = ("--points", 400, "--seed", 3, "-q")   # run_ok's; a template's first run is made once (helpers.ran_template)


def run_ok(path, capsys, *args):
    rc, out, err = cli(path, *RUN, *args, capsys=capsys)
    assert rc == 0, err
    return err


# ---------------------------------------------------------------------- the design change
def test_user_content_of_every_kind_comes_back_byte_identical(tmp_path, capsys):
    path = with_xml_content(openpyxl_book(tmp_path / "book.xlsx"))
    shutil.copy(path, tmp_path / "before.xlsx")
    run_ok(path, capsys)
    assert_only_ours_changed(tmp_path / "before.xlsx", path)
    first = parts(path)
    run_ok(path, capsys)
    second = parts(path)
    owned = owned_parts(path)
    assert [n for n in first if n not in owned and first[n] != second.get(n)] == []
    assert set(first) - set(second) == set() or set(first) - set(second) <= owned
    # the text box is still in the main sheet's drawing, and no chart of driftsheet's beside it
    # (the landing scatter is on Landing Points)
    pkg = Package.from_bytes(path.read_bytes())
    main = pkg.sheet_part(L.MAIN_SHEET)
    drawing = next(r.target for r in pkg.rels(main) if r.type.endswith("/drawing"))
    xml = pkg.get(drawing)
    assert b"Range boundary agreed with the landowner" in xml and xml.count(b'name="driftsheet: ') == 0
    assert b"x14:sparklineGroups" in pkg.get(main) and b"x14:sparklineGroups" in pkg.get(pkg.sheet_part("My notes"))
    assert pkg.get("customXml/item1.xml").endswith(b"L3 42</flightcard>")


@pytest.mark.libreoffice
def test_a_book_saved_by_libreoffice_with_a_pivot_table_a_shape_and_a_formula_input(tmp_path, capsys):
    src = tmp_path / "t.xlsx"
    shutil.copy(new_book(tmp_path, "t0.xlsx"), src)
    path = tmp_path / "lo.xlsx"
    import session_office   # the session's one LibreOffice
    p = session_office.run_script(HERE / "uno_make_book.py", src, path, tmp_path / "profile", L.input_cell("mass_kg"),
                                  timeout=240)
    assert p.returncode == 0 and path.exists(), p.stderr
    assert any("pivotTable" in n for n in parts(path))
    shutil.copy(path, tmp_path / "before.xlsx")
    run_ok(path, capsys)
    assert_only_ours_changed(tmp_path / "before.xlsx", path)
    # the formula's saved result survives, so a second run reads it again (case 5)
    run_ok(path, capsys)
    assert_only_ours_changed(tmp_path / "before.xlsx", path)
    wb = read_book(path, data_only=True)
    assert wb[L.MAIN_SHEET][L.input_cell("mass_kg")].value == 8 and wb["Club data"]["E1"].value == 53000


_STARTING_BOOKS: dict[tuple[bool, bool], bytes] = {}   # (openpyxl content, XML content) -> the book
user_cells = st.lists(st.tuples(st.integers(1, 130), st.integers(1, 20), st.text(
    st.characters(whitelist_categories=("L", "N", "Zs")), min_size=1, max_size=12)), max_size=6)


@pytest.mark.slow
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(st.booleans(), st.booleans(), user_cells, st.sampled_from(["My sheet", "Notes", "Flight card"]))
def test_a_run_changes_only_driftsheets_parts_and_cells_and_a_second_nothing_more(
        tmp_path_factory, capsys, use_openpyxl, use_xml, cells, sheet_name):
    d = tmp_path_factory.mktemp("prop")
    path = d / "book.xlsx"
    key = (use_openpyxl, use_xml)
    if key not in _STARTING_BOOKS:     # each kind of starting book is made once, then copied
        first = openpyxl_book(path) if use_openpyxl else new_book(d)
        if use_xml:
            with_xml_content(first)
        _STARTING_BOOKS[key] = first.read_bytes()
    path.write_bytes(_STARTING_BOOKS[key])
    wb = openpyxl.load_workbook(path)
    ws = wb.create_sheet(sheet_name)
    ours = results_cells(L.RESULTS.title())
    typed = {}
    for r, c, text in cells:
        if (r, c) in ours or c in range(2, 6) and 3 <= r <= L.INPUTS_LAST_ROW:  # not our results, not an input
            continue
        wb[L.MAIN_SHEET].cell(r, c, text)
        ws.cell(r, c, text)
        typed[(r, c)] = text
    wb.save(path)
    shutil.copy(path, d / "before.xlsx")
    run_ok(path, capsys)
    assert_only_ours_changed(d / "before.xlsx", path)
    after_one = parts(path)
    run_ok(path, capsys)
    assert_only_ours_changed(d / "before.xlsx", path)
    owned = owned_parts(path)
    assert [n for n in after_one if n not in owned and after_one[n] != parts(path).get(n)] == []
    wb = read_book(path)
    for (r, c), text in typed.items():
        assert wb[L.MAIN_SHEET].cell(r, c).value == text and wb[sheet_name].cell(r, c).value == text


# ---------------------------------------------------------------------- case 1: comma decimals
@pytest.mark.parametrize("typed", ["8,5", "8_0", "8,50", "1,2,3"])
def test_a_comma_or_underscore_decimal_is_an_error_naming_the_cell(tmp_path, capsys, typed):
    path = new_book(tmp_path)
    cell = set_cell(path, "mass_kg", typed)
    before = digest(path)
    rc, out, err = cli(path, capsys=capsys)
    assert rc == 1 and f"cell {cell} (Rocket dry mass)" in err and repr(typed) in err
    assert "decimal point is '.'" in err and digest(path) == before


def test_thousands_separators_in_groups_of_three_are_read(tmp_path, capsys):
    path = new_book(tmp_path)
    set_cell(path, "apogee_ft", "12,000")
    run_ok(path, capsys)
    assert named_value(read_book(path), "result_points") == 400
    import json
    rc, out, err = cli(path, "--points", 100, "--json", capsys=capsys)
    assert json.loads(out)["inputs"]["apogee_ft"] == 12000


# ---------------------------------------------------------------------- case 2: a sheet named like ours
@pytest.mark.parametrize("name", L.OUTPUT_SHEETS)
def test_a_users_sheet_named_like_ours_is_never_replaced(tmp_path, capsys, name):
    path = new_book(tmp_path)
    wb = openpyxl.load_workbook(path)
    wb.create_sheet(name)["A1"] = "my own sheet"
    wb.save(path)
    before = digest(path)
    rc, out, err = cli(path, "--points", 100, capsys=capsys)
    assert rc == 1 and f"a sheet '{name}' that driftsheet did not create" in err and "Rename" in err
    assert digest(path) == before


def test_our_own_sheets_are_replaced_on_a_rerun(tmp_path, capsys):
    path = ran_template(tmp_path, *RUN)
    run_ok(path, capsys)
    wb = read_book(path)
    assert [s for s in wb.sheetnames if s in L.OUTPUT_SHEETS] == list(L.OUTPUT_SHEETS)


# ---------------------------------------------------------------------- case 3: the book changes during a run
def test_a_second_run_on_the_same_book_stops_with_a_clear_message(tmp_path, capsys):
    path = new_book(tmp_path)
    before = digest(path)
    with safe_io.BookLock(path):
        rc, out, err = cli(path, "--points", 100, capsys=capsys)
    assert rc == 1 and "another driftsheet run is working on this book" in err and digest(path) == before
    run_ok(path, capsys)  # and once the first is done, it runs
    assert not list(tmp_path.glob("*driftsheet-lock"))


def test_a_run_waits_for_the_lock_as_long_as_it_is_told(tmp_path):
    path = new_book(tmp_path)
    clock = [0.0]
    slept = []

    def sleep(s):
        slept.append(s)
        clock[0] += s
    with safe_io.BookLock(path):
        with pytest.raises(FileProblem):
            with safe_io.BookLock(path, wait_s=1.0, sleep=sleep, clock=lambda: clock[0]):
                pass
    assert sum(slept) >= 1.0 and len(slept) == 5


def test_an_edit_saved_while_driftsheet_runs_is_kept_and_nothing_is_saved(tmp_path):
    path = new_book(tmp_path)
    edited = []

    def progress(done, total):  # the user saves the book from Excel while the passes run
        if not edited:
            wb = openpyxl.load_workbook(path)
            wb[L.MAIN_SHEET][f"B{L.INPUTS_LAST_ROW + 5}"] = "edited during the run"
            wb.save(path)
            edited.append(digest(path))
    with pytest.raises(FileProblem, match="changed while driftsheet was running"):
        run_book(path, points=3000, seed=1, progress=progress)
    assert digest(path) == edited[0]
    assert not list(tmp_path.glob("*driftsheet-tmp"))


def test_the_lock_on_windows_uses_msvcrt(tmp_path, monkeypatch):
    monkeypatch.setattr(safe_io, "WINDOWS", True)
    monkeypatch.setitem(sys.modules, "msvcrt", FakeMsvcrt)
    FakeMsvcrt.held.clear()
    path = new_book(tmp_path)
    with safe_io.BookLock(path):
        assert FakeMsvcrt.held
        with pytest.raises(FileProblem, match="another driftsheet run"):
            with safe_io.BookLock(path):
                pass
    assert not FakeMsvcrt.held
    with safe_io.BookLock(path):
        pass


def test_saving_on_windows_skips_chown_and_the_folder_fsync(tmp_path, monkeypatch):
    monkeypatch.setattr(safe_io, "WINDOWS", True)
    calls = []
    monkeypatch.setattr(os, "chown", lambda *a: calls.append("chown"), raising=False)
    real_open = os.open

    def no_dirs(p, flags, *a):
        if os.path.isdir(p):
            calls.append("open folder")
        return real_open(p, flags, *a)
    monkeypatch.setattr(os, "open", no_dirs)
    target = tmp_path / "x.bin"
    target.write_bytes(b"old")
    safe_io.save_atomic(b"new", target)
    assert target.read_bytes() == b"new" and calls == []


# ---------------------------------------------------------------------- case 6: links
def test_a_symlinked_book_is_written_through_to_its_target(tmp_path, capsys):
    real = new_book(tmp_path, "real.xlsx")
    link = tmp_path / "link.xlsx"
    link.symlink_to(real)
    run_ok(link, capsys)
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert named_value(read_book(real), "result_points") == 400


def test_a_lock_file_beside_the_symlinks_target_is_seen(tmp_path, capsys):
    real_dir = tmp_path / "real"
    real_dir.mkdir()
    real = new_book(real_dir, "book.xlsx")
    link = tmp_path / "book.xlsx"
    link.symlink_to(real)
    (real_dir / ".~lock.book.xlsx#").write_text("someone")
    rc, out, err = cli(link, "--points", 100, capsys=capsys)
    assert rc == 1 and "is open in another program" in err


def test_a_book_with_hard_links_says_the_save_splits_them(tmp_path, capsys):
    path = new_book(tmp_path)
    other = tmp_path / "other.xlsx"
    os.link(path, other)
    err = run_ok(path, capsys)
    assert "2 hard links" in err and "so the other link still shows the book as it was" in err
    assert digest(other) != digest(path)


# ---------------------------------------------------------------------- case 7: extreme values
@pytest.mark.parametrize("key,value", [("mass_kg", 1e308), ("mass_kg", 1e-308), ("temp0_k", 1e308),
                                       ("body_diameter_in", 1e308), ("main_diameter_in", 1e308),
                                       ("apogee_offset_m", 1e308), ("sigma_speed_low_ms", 1e308),
                                       ("sigma_dir_deg", 1e308), ("drogue_diameter_in", 1e308),
                                       ("launch_alt_ft", 1e308), ("gravity", 1e-308)])
def test_huge_and_tiny_values_are_errors_naming_the_cell(tmp_path, capsys, key, value):
    path = new_book(tmp_path)
    cell = set_cell(path, key, value)
    before = digest(path)
    rc, out, err = cli(path, capsys=capsys)
    assert rc == 1 and f"cell {cell} (" in err and "unexpected" not in err and "expected a number" in err
    assert digest(path) == before


@pytest.mark.parametrize("col,value", [(0, 1e308), (1, 1e308), (3, 1e308), (0, 24000), (0, -2)])
def test_huge_values_and_feet_in_the_f214_are_errors_naming_the_cell(tmp_path, capsys, col, value):
    path = new_book(tmp_path)
    wb = openpyxl.load_workbook(path)
    cell = a1.ref(8, 2 + col)
    wb[L.MAIN_SHEET][cell] = value
    wb.save(path)
    rc, out, err = cli(path, capsys=capsys)
    assert rc == 1 and f"cell {cell} (F214 Input row 3" in err and "unexpected" not in err
    if col == 0:
        assert "thousands of feet" in err


def test_no_sheet_ever_holds_a_number_that_is_not_finite(tmp_path, capsys):
    path = new_book(tmp_path)
    set_cell(path, "mass_kg", 10_000)           # as heavy as allowed: a very fast, far landing
    set_cell(path, "main_diameter_in", 0.1)
    run_ok(path, capsys)
    for name, data in parts(path).items():
        if name.endswith(".xml"):
            for bad in (b"<v>inf", b"<v>-inf", b"<v>nan", b"<v>NaN"):
                assert bad not in data, name
    openpyxl.load_workbook(path)  # and openpyxl can open it


# ---------------------------------------------------------------------- case 8: truthful messages
def test_ctrl_c_after_the_save_says_what_was_saved(tmp_path, capsys, monkeypatch):
    import driftsheet.outputs.rso_page as page
    path = new_book(tmp_path)
    before = digest(path)

    def interrupted(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(page, "save_report_pdf", interrupted)
    rc, out, err = cli(path, "--points", 200, "--report", tmp_path / "r.pdf", capsys=capsys)
    assert rc == 130 and "already saved" in err and str(path) in err and "unchanged" not in err
    assert digest(path) != before and not (tmp_path / "r.pdf").exists()


def test_an_output_path_in_a_missing_folder_is_refused_before_the_run(tmp_path, capsys):
    path = new_book(tmp_path)
    before = digest(path)
    for opt, ext in (("--plot", "png"), ("--report", "pdf"), ("--kml", "kml"), ("--geojson", "geojson")):
        rc, out, err = cli(path, "--points", 200, opt, tmp_path / "missing" / f"x.{ext}", capsys=capsys)
        assert rc == 1 and "does not exist" in err and digest(path) == before


def test_printing_never_fails_on_a_cp1252_console(tmp_path):
    path = new_book(tmp_path)
    env = dict(os.environ, PYTHONIOENCODING="cp1252")
    p = subprocess.run([sys.executable, "-m", "driftsheet", str(path), "--points", "300", "--seed", "1"],
                       capture_output=True, env=env, timeout=120)
    assert p.returncode == 0, p.stderr
    assert b"UnicodeEncodeError" not in p.stderr and b"From pad" in p.stdout
    p = subprocess.run([sys.executable, "-m", "driftsheet", str(tmp_path / "none.xlsx")], capture_output=True,
                       env=env, timeout=60)
    assert p.returncode == 1 and b"no such file" in p.stderr


# ---------------------------------------------------------------------- case 9: notes in blank result cells
def test_notes_in_blank_cells_of_the_results_block_survive(tmp_path, capsys):
    path = new_book(tmp_path)
    r0, c0 = L.RESULTS.title()
    blank_row = r0 + L.ResultsLayout.MEAN_PASS_AT - 1    # the blank row between two sections
    spots = [(r0, c0 + 8), (r0 + 10, c0 + 8), (blank_row, c0), (blank_row, c0 + 3)]
    wb = openpyxl.load_workbook(path)
    for i, (r, c) in enumerate(spots):
        wb[L.MAIN_SHEET].cell(r, c, f"note {i}")
    wb.save(path)
    run_ok(path, capsys)
    run_ok(path, capsys)
    wb = read_book(path)
    assert [wb[L.MAIN_SHEET].cell(r, c).value for r, c in spots] == [f"note {i}" for i in range(len(spots))]


def test_results_cells_written_last_time_and_not_now_are_cleared(tmp_path, capsys):
    path = ran_template(tmp_path, *RUN)   # 400 points: the "Only 400 points" warning, the F214 top one, the example's three
    wb = read_book(path)
    r, c = L.RESULTS.warning_cell(3)     # the fourth: a run of the example's winds at 12,000 ft gives two
    assert wb[L.MAIN_SHEET].cell(r, c).value
    set_cell(path, "apogee_ft", 12000)
    rc, out, err = cli(path, "--points", 1500, "--seed", 3, "-q", capsys=capsys)
    assert rc == 0
    wb = read_book(path)
    assert wb[L.MAIN_SHEET].cell(r, c).value is None


# ---------------------------------------------------------------------- case 10: stale temp files
def test_stale_temp_files_of_ours_are_removed_at_the_next_run(tmp_path, capsys):
    path = new_book(tmp_path)
    stale = tmp_path / f".{path.name}.x1y2z3w4.driftsheet-tmp"   # mkstemp's 8 random characters
    stale.write_bytes(b"")
    old = time.time() - 3600
    os.utime(stale, (old, old))
    other = tmp_path / ".other.xlsx.x1y2z3w4.driftsheet-tmp"
    other.write_bytes(b"")
    err = run_ok(path, capsys)
    assert not stale.exists() and other.exists() and "temporary file" in err


@pytest.mark.parametrize("sig", [s for s in ("SIGTERM", "SIGHUP") if hasattr(signal, s)])
def test_a_signal_during_the_save_leaves_the_book_and_no_temp_file(tmp_path, capsys, monkeypatch, sig):
    path = new_book(tmp_path)
    before = digest(path)
    real_fsync = os.fsync

    def killed(fd):
        real_fsync(fd)
        os.kill(os.getpid(), getattr(signal, sig))
    monkeypatch.setattr(os, "fsync", killed)
    rc, out, err = cli(path, "--points", 200, capsys=capsys)
    assert rc == 130 and "unchanged" in err and digest(path) == before
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_the_temp_file_is_created_only_when_the_bytes_are_ready(tmp_path, monkeypatch):
    target = tmp_path / "book.xlsx"
    seen = []

    def write(f):
        seen.append(sorted(p.name for p in tmp_path.iterdir()))
        f.write(b"bytes")
    safe_io.save_atomic(write, target)
    assert seen == [[]] and target.read_bytes() == b"bytes"


# ---------------------------------------------------------------------- case 11: the command line's overrides
@pytest.mark.parametrize("args,words", [(("--points", "0"), "option --points is 0"),
                                        (("--seed", "-1"), "option --seed is -1"),
                                        (("--points", "2.5"), "option --points is 2.5")])
def test_command_line_overrides_are_named_as_options(tmp_path, capsys, args, words):
    path = new_book(tmp_path)
    rc, out, err = cli(path, *args, capsys=capsys)
    assert rc == 1 and words in err
    assert f"cell {L.input_cell('points')}" not in err and f"cell {L.input_cell('seed')}" not in err


def test_points_auto_is_accepted_on_the_command_line(tmp_path, capsys):
    path = new_book(tmp_path)
    set_cell(path, "auto_max_points", 20_000)
    rc, out, err = cli(path, "--points", "auto", "--seed", 1, "-q", capsys=capsys)
    assert rc == 0, err
    wb = read_book(path)
    assert named_value(wb, "result_points_mode").startswith("auto")


# ---------------------------------------------------------------------- case 12: smaller ones
def test_an_empty_file_says_it_is_empty(tmp_path, capsys):
    path = tmp_path / "book.xlsx"
    path.write_bytes(b"")
    rc, out, err = cli(path, capsys=capsys)
    assert rc == 1 and "is empty (0 bytes)" in err and "CSV" not in err


def test_a_damaged_workbook_xml_is_called_damaged(tmp_path, capsys):
    from helpers import rewrite
    path = new_book(tmp_path)
    path.write_bytes(rewrite(path.read_bytes(), {"xl/workbook.xml": lambda x: x[:len(x) // 2]}))
    rc, out, err = cli(path, capsys=capsys)
    assert rc == 1 and "is damaged" in err and "not well-formed" in err and "safely" not in err


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs are POSIX")
def test_a_fifo_named_like_a_book_does_not_hang(tmp_path):
    fifo = tmp_path / "book.xlsx"
    os.mkfifo(fifo)
    p = subprocess.run([sys.executable, "-m", "driftsheet", str(fifo)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and "not a regular file" in p.stderr


def test_text_in_a_blank_f214_row_is_reported_against_its_own_cell(tmp_path, capsys):
    path = new_book(tmp_path)
    wb = openpyxl.load_workbook(path)
    wb[L.MAIN_SHEET]["E20"] = "gusty"   # the speed column of a blank row
    wb.save(path)
    rc, out, err = cli(path, capsys=capsys)
    assert rc == 1 and "cell E20 (F214 Input row 15, Speed)" in err and "'gusty'" in err


def test_an_in_place_save_keeps_the_files_mode_and_owner(tmp_path, capsys):
    path = new_book(tmp_path)
    os.chmod(path, 0o640)
    if os.geteuid() == 0:
        os.chown(path, 1234, 4321)
    run_ok(path, capsys)
    st_ = path.stat()
    assert stat.S_IMODE(st_.st_mode) == 0o640
    if os.geteuid() == 0:
        assert (st_.st_uid, st_.st_gid) == (1234, 4321)


def test_minus_o_naming_the_book_itself_is_refused(tmp_path, capsys):
    path = new_book(tmp_path)
    before = digest(path)
    rc, out, err = cli(path, "-o", path, capsys=capsys)
    assert rc == 1 and "-o names the book itself" in err and digest(path) == before
    os.symlink(path, tmp_path / "alias.xlsx")
    rc, out, err = cli(path, "-o", tmp_path / "alias.xlsx", capsys=capsys)
    assert rc == 1 and "-o names the book itself" in err and digest(path) == before


# ---------------------------------------------------------------------- a Results area that has grown
def test_a_grown_results_area_never_writes_over_the_users_text(tmp_path, capsys):
    # driftsheet 0.1's Results area ended 66 rows below its anchor; the failure-mode and
    # error-model tables reach further. A note typed there in a 0.1 book stops the run.
    path = tmp_path / "old.xlsx"
    shutil.copy(Path(__file__).resolve().parent.parent / "data" / "v0_1-results.xlsx", path)
    r0, c0 = L.RESULTS.title()
    row, col = L.RESULTS.warning_cell(0)
    assert row >= r0 + 66   # beyond what 0.1 wrote
    wb = openpyxl.load_workbook(path)
    wb[L.MAIN_SHEET].cell(row, col, "my range notes")
    wb.save(path)
    before = digest(path)
    rc, out, err = cli(path, "-q", capsys=capsys)
    assert rc == 1 and f"cell 'Input & Output'!{a1.ref(row, col)} holds 'my range notes'" in err
    assert "Move your entry to another cell" in err and digest(path) == before
    # moved out of the way, the run goes ahead and the note is kept where it now is
    wb = openpyxl.load_workbook(path)
    wb[L.MAIN_SHEET].cell(row, col).value = None
    wb[L.MAIN_SHEET].cell(row, col + 9, "my range notes")
    wb.save(path)
    rc, out, err = cli(path, "-q", capsys=capsys)
    assert rc == 0, err
    wb = read_book(path)
    assert wb[L.MAIN_SHEET].cell(row, col + 9).value == "my range notes"
    assert wb[L.MAIN_SHEET].cell(row, col).value   # the warnings are there now
