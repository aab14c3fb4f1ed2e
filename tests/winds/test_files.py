"""Winds from files, read as strictly as the forecast: the hours asked for from a CSV table,
only the units docs/winds.md lists, times through the one UTC parser, no height twice, and
soundings that were cut short refused by line."""
from pathlib import Path

import openpyxl
import pytest

import synthetic
from driftsheet.model.inputs import Inputs
from driftsheet.units import FT
from driftsheet.winds.files import parse_wyoming
from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet.workbook.forecast_sheets import read_stored
from driftsheet.workbook.reader import read_book_inputs

from helpers import ROOT, cli, digest, named_value, new_book, set_cell
from helpers import read_book

WINDOW_CSV = ROOT / "samples" / "launch-window-winds.csv"


def f214(path):
    return Inputs.from_dict(read_book_inputs(path, path.read_bytes()).values).f214_input


def csv_rows(hour):
    """(alt_kft, heading, speed) of the sample table's rows for ``hour``, with the site row."""
    out = []
    for line in WINDOW_CSV.read_text().splitlines()[1:]:
        t, h, d, s = line.split(",")
        if t == hour and float(h) >= 750:  # levels above the paper's site (750 ft AMSL)
            out.append((float(h) / 1000.0, float(d), float(s)))
    return sorted(out)


def fails(capsys, *args, book=None):
    before = digest(book) if book else None
    rc, out, err = cli(*args, capsys=capsys)
    assert rc == 1 and err.count("\n") == 1, err
    if book:
        assert digest(book) == before
    return err


# ---------------------------------------------------------------------- 17.8: the hours asked for
def test_a_csv_table_gives_the_hour_asked_for(tmp_path, capsys):
    book = new_book(tmp_path)
    rc, out, err = cli("wind", book, "--csv", WINDOW_CSV, "--time", "2027-06-12T12:00Z", "--hours", 1, capsys=capsys)
    assert rc == 0, err
    rows = sorted((r.alt_kft, r.heading_deg, r.speed_kt) for r in f214(book))
    assert [r[1:] for r in rows] == [r[1:] for r in csv_rows("2027-06-12T12:00Z")]
    assert csv_rows("2027-06-12T12:00Z") != csv_rows("2027-06-12T08:00Z")
    stored = read_stored(book, book.read_bytes(), L.FORECAST_SHEET)
    assert stored.times == ["2027-06-12T12:00Z"]
    rc, out, err = cli("wind", book, "--csv", WINDOW_CSV, "--time", "2027-06-12T10:00Z", "--hours", 3, capsys=capsys)
    assert rc == 0 and read_stored(book, book.read_bytes(), L.FORECAST_SHEET).times == [
        "2027-06-12T10:00Z", "2027-06-12T11:00Z", "2027-06-12T12:00Z"]


@pytest.mark.parametrize("args,words", [
    (("--time", "2027-06-13T12:00Z"), "holds no profile for 2027-06-13T12:00Z; it holds 12 hours, "
                                      "2027-06-12T08:00Z to 2027-06-12T19:00Z"),
    (("--time", "2027-06-12T18:00Z", "--hours", 3), "holds no profile for 2027-06-12T20:00Z"),
    (("--atmosphere",), "--atmosphere applies to the forecast"),
    (("--model", "gfs_seamless"), "--model applies to the forecast"),
    (("--lat", "52", "--lon", "-1"), "--lat applies to the forecast"),
])
def test_a_csv_table_refuses_a_time_it_does_not_hold_and_forecast_options(tmp_path, capsys, args, words):
    book = new_book(tmp_path)
    assert words in fails(capsys, "wind", book, "--csv", WINDOW_CSV, *args, book=book)


def test_a_sounding_has_one_time(tmp_path, capsys):
    src = tmp_path / "s.txt"
    src.write_text(synthetic.SOUNDING)
    book = new_book(tmp_path)
    assert "--hours is 3, but a sounding holds one time" in fails(capsys, "wind", book, "--sounding", src, "--hours",
                                                                   3, book=book)
    assert "is the sounding of 2026-12-14T12:00Z" in fails(capsys, "wind", book, "--sounding", src, "--time",
                                                          "2026-12-15T12:00Z", book=book)
    assert cli("wind", book, "--sounding", src, "--time", "2026-12-14T12:00Z", capsys=capsys)[0] == 0


# ---------------------------------------------------------------------- 18.7: units as listed, never guessed
@pytest.mark.parametrize("header,words", [
    ("height_km,direction_deg,speed_kt", "the height column 'height_km' is in km"),
    ("alt_kft,direction_deg,speed_kt", "the height column 'alt_kft' is in kft"),
    ("height_ft,direction_deg,speed_mph", "the speed column 'speed_mph' is in mph"),
    ("height_ft,direction_deg,speed_kmh", "the speed column 'speed_kmh' is in kmh"),
    ("alt_ft_agl,direction_deg,speed_kt", "the height column 'alt_ft_agl' is above the ground (AGL)"),
    ("Height (m AGL),Direction,Speed (kt)", "is above the ground (AGL)"),
    ("height_ft,direction_to_deg,speed_kt", "is where the wind blows TO"),
    ("height_ft;direction_deg;speed_kt", "w.csv line 1: the fields are separated by semicolons, not commas"),
    ("height_ft\tdirection_deg\tspeed_kt", "w.csv line 1: the fields are separated by tabs, not commas"),
])
def test_a_csv_unit_that_the_readme_does_not_list_is_refused_by_name(tmp_path, capsys, header, words):
    src = tmp_path / "w.csv"
    src.write_text(header + "\n0,180,6\n3000,190,9\n10000,200,12\n")
    book = new_book(tmp_path)
    assert words in fails(capsys, "wind", book, "--csv", src, book=book)


def test_agl_heights_are_converted_with_the_site_altitude_when_asked(tmp_path, capsys):
    src = tmp_path / "w.csv"
    src.write_text("alt_ft_agl,direction_deg,speed_kt\n0,180,6\n3000,190,9\n10000,200,12\n")
    book = new_book(tmp_path)   # the paper's site, 750 ft AMSL
    rc, out, err = cli("wind", book, "--csv", src, "--heights-agl", capsys=capsys)
    assert rc == 0, err
    assert sorted(r.alt_kft for r in f214(book)) == pytest.approx([0.75, 3.75, 10.75], abs=1e-9)
    stored = read_stored(book, book.read_bytes(), L.FORECAST_SHEET)
    assert "750 ft AMSL added" in stored.provenance.get("Heights")
    assert sorted(lv.height_m for lv in stored.profiles[""][0].levels) == pytest.approx(
        [750 * FT, 3750 * FT, 10750 * FT])


def test_a_table_without_times_and_its_level_under_the_site_are_said_in_the_tables_units(tmp_path, capsys):
    """A table without a time column has no valid time (the console says so, not "for :");
    a level under the site is named by its height AMSL in metres and in the table's feet."""
    src = tmp_path / "w.csv"
    src.write_text("height_ft,direction_deg,speed_kt\n500,200,10\n1000,210,12\n2000,220,15\n5000,230,20\n")
    book = new_book(tmp_path)   # the paper's site, 750 ft AMSL
    rc, out, err = cli("wind", book, "--csv", src, capsys=capsys)
    assert rc == 0, err
    assert out.splitlines()[0] == "Winds from CSV table (no valid time: the table gives none): 3 F214 rows written " \
                                  f"to {book}"
    assert (f"driftsheet: warning: 1 level below the launch site (750 ft AMSL) was left out: {500 * FT:,.0f} m AMSL "
            "(500 ft)") in err
    # a window, or limits by hour, of winds of no hour: one line, the book untouched (it was a ValueError)
    set_cell(book, "range_radius_m", 2000.0)
    for command, flies in (("window", "the window flies"), ("limits", "the limits by hour fly")):
        args = (command, book) + (("--hours",) if command == "limits" else ())
        err = fails(capsys, *args, book=book)
        assert (f"its 'Forecast' sheet holds winds without a valid time (a table without a time column), and "
                f"{flies} hourly profiles; give the table a time column") in err


# ---------------------------------------------------------------------- 18.8, 18.9: times and repeats
def test_csv_times_go_through_the_utc_parser_and_sort(tmp_path, capsys):
    src = tmp_path / "w.csv"
    src.write_text("time,height_ft,direction_deg,speed_kt\n"
                   "2026-12-20T11:00+01:00,1000,90,4\n2026-12-20T11:00+01:00,5000,95,9\n2026-12-20T11:00+01:00,20000,100,20\n"
                   "2026-12-20T09:00Z,1000,270,14\n2026-12-20T09:00Z,5000,275,19\n2026-12-20T09:00Z,20000,280,30\n")
    book = new_book(tmp_path)
    rc, out, err = cli("wind", book, "--csv", src, capsys=capsys)
    assert rc == 0, err
    stored = read_stored(book, book.read_bytes(), L.FORECAST_SHEET)
    assert stored.times == ["2026-12-20T09:00Z", "2026-12-20T10:00Z"]
    # the F214 takes the earliest hour, not the first in the file
    assert sorted(r.heading_deg for r in f214(book)) == [270, 275, 280]
    rc, out, err = cli("window", book, "--points", 300, "-q", capsys=capsys)
    assert rc == 0 and "unexpected" not in err, err
    ws = read_book(book)[L.WINDOW_SHEET]
    assert ws.cell(L.WINDOW_TABLE_ROW + 3, 1).value.strftime("%H:%M") == "10:00"


@pytest.mark.parametrize("rows,words", [
    ("tomorrow,0,90,4\n", "line 2: the time 'tomorrow' is not a time"),
    ("2026-12-20T09:30Z,0,90,4\n", "line 2: the time '2026-12-20T09:30Z' is not on a whole hour"),
    ("2026-12-20T09:00Z,0,90,4\n2026-12-20T09:00Z,5000,95,9\n2026-12-20T09:00Z,5000,99,11\n",
     "lines 3 and 4: the height 5000 ft appears twice for 2026-12-20T09:00Z"),
])
def test_bad_csv_times_and_repeated_heights_are_named(tmp_path, capsys, rows, words):
    src = tmp_path / "w.csv"
    src.write_text("time,height_ft,direction_deg,speed_kt\n" + rows)
    book = new_book(tmp_path)
    assert words in fails(capsys, "wind", book, "--csv", src, book=book)


# ---------------------------------------------------------------------- 18.4, 18.19: soundings
def test_a_sounding_cut_short_is_refused_by_line(tmp_path, capsys):
    book = new_book(tmp_path)
    lines = synthetic.SOUNDING.splitlines()
    top = next(i for i, line in enumerate(lines) if line.startswith("  300.0"))
    cut_mid_line = "\n".join(lines[:top] + [lines[top][:-2]]) + "\n"
    never_ends = "\n".join(lines[:top + 1]) + "\n"
    for text, words in ((cut_mid_line, f"line {top + 1}: ends in the middle of a column"),
                        (never_ends, "the table of levels never ends")):
        src = tmp_path / "s.txt"
        src.write_text(text)
        assert words in fails(capsys, "wind", book, "--sounding", src, book=book)


def test_a_sounding_without_a_station_name_keeps_its_time_and_source(tmp_path, capsys):
    src = tmp_path / "s.txt"
    src.write_text(synthetic.SOUNDING.replace("03354 Nottingham Watnall Observations at 12Z 14 Dec 2026",
                                              "2963 Observations at 12Z 10 Apr 2006"))
    book = new_book(tmp_path)
    assert cli("wind", book, "--sounding", src, capsys=capsys)[0] == 0
    stored = read_stored(book, book.read_bytes(), L.FORECAST_SHEET)
    assert stored.times == ["2006-04-10T12:00Z"] and stored.provenance.get("Station") == "2963"
    assert cli(book, "--points", 300, "-q", capsys=capsys)[0] == 0
    source = named_value(read_book(book), "result_wind_source")
    assert source.startswith("University of Wyoming sounding") and "valid 2006-04-10T12:00Z" in source


# ---------------------------------------------------------------------- 18.3, 18.6: which levels become rows
def sounding_text(levels):
    """A Wyoming TEXT:LIST page with ``levels`` (hPa, m, deg, kt), fixed-width as Wyoming's."""
    head = synthetic.SOUNDING.split("-----------------------------------------------------------------------------\n")
    rows = "".join(f"{p:7.1f}{h:7.0f}{5.0:7.1f}{1.0:7.1f}{80:7d}{4.0:7.2f}{d:7.0f}{s:7.0f}{280.0:7.1f}"
                   f"{290.0:7.1f}{281.0:7.1f}\n" for p, h, d, s in levels)
    return head[0] + "-" * 77 + "\n" + head[1] + "-" * 77 + "\n" + rows + "</PRE><H3>Station information</H3>\n"


def test_thinning_keeps_the_standard_levels_and_drops_the_closest_pairs(tmp_path, capsys):
    """A real sounding's many significant levels: pairs 12 m apart, and the standard levels
    850 and 700 hPa (the profile's wind minimum at 700) between them."""
    levels, h, p = [], 60.0, 1010.0
    for i in range(L.F214_AREA.rows + 16):     # more than the F214 Input area holds
        p -= 7.0
        h += 100.0 if i % 2 else 12.0          # pairs of levels 12 m apart
        levels.append((p, h, 200 + i, 30 + (i % 7)))
    levels += [(850.0, 1450.0, 240, 9), (700.0, 3010.0, 250, 4)]  # 700 hPa: the lightest wind
    levels.sort(key=lambda x: x[1])
    src = tmp_path / "s.txt"
    src.write_text(sounding_text(levels))
    book = new_book(tmp_path)
    rc, out, err = cli("wind", book, "--sounding", src, capsys=capsys)
    assert rc == 0, err
    rows = sorted((round(r.alt_kft * 1000 * FT), r.speed_kt) for r in f214(book))
    assert len(rows) == L.F214_AREA.rows and "thinned out" in err and "most closely spaced first" in err
    heights = [h for h, _ in rows]
    assert any(abs(x - 1450) < 1 for x in heights)                      # 850 hPa kept
    assert [s for x, s in rows if abs(x - 3010) < 1] == [4.0]           # 700 hPa kept, with its wind minimum
    assert heights[-1] == pytest.approx(max(h for _, h, _, _ in levels), abs=1)   # the top stays
    # only members of the 12 m pairs were thinned out, and only as many as the room needs
    from driftsheet.model.profiles import SURFACE_TOLERANCE_M
    above = [h for _, h, _, _ in levels if h >= 750 * FT - SURFACE_TOLERANCE_M]
    site = min(above)   # the lowest level near the ground is the site's row, at the site's altitude
    gone = [h for h in above if h != site and min(abs(h - x) for x in heights) > 0.5]   # rows are to the foot
    close = {h for i, h in enumerate(above) if min(abs(h - o) for o in above[:i] + above[i + 1:]) < 13}
    assert gone and set(gone) <= close and len(gone) == len(above) - L.F214_AREA.rows


def test_a_sounding_surface_a_metre_below_the_site_is_its_surface_wind(tmp_path, capsys):
    site_m = 750 * FT   # the paper's site, typed in feet: 228.6 m
    levels = [(990.0, site_m - 1.0, 175, 7), (950.0, 560, 200, 15), (925.0, 780, 210, 18), (850.0, 1450, 230, 25),
              (700.0, 3010, 250, 30)]
    src = tmp_path / "s.txt"
    src.write_text(sounding_text(levels))
    book = new_book(tmp_path)
    rc, out, err = cli("wind", book, "--sounding", src, capsys=capsys)
    assert rc == 0, err
    rows = sorted((r.alt_kft, r.heading_deg, r.speed_kt) for r in f214(book))
    assert rows[0] == (0.75, 175.0, 7.0)
    assert "is taken as the wind at the launch site" in err and "below the launch site" not in err


def test_an_edited_vrb_flag_is_an_edit(tmp_path, capsys):
    """Issue 18, item 10: every column is compared, the variable flag too."""
    book = new_book(tmp_path)
    assert cli("wind", book, "--csv", WINDOW_CSV, "--time", "2027-06-12T12:00Z", capsys=capsys)[0] == 0
    assert cli(book, "--points", 300, "-q", capsys=capsys)[0] == 0
    assert named_value(read_book(book), "result_wind_source").startswith("CSV table")
    wb = openpyxl.load_workbook(book)
    r0, c0 = a1.span(L.F214_AREA.data_range())[:2]
    wb[L.MAIN_SHEET].cell(r0 + 2, c0 + 2, 1)     # a row marked variable, nothing else changed
    wb.save(book)
    rc, out, err = cli(book, "--points", 300, "-q", capsys=capsys)
    assert rc == 0 and "edited by hand" in err
    assert named_value(read_book(book), "result_wind_source") == "F214, typed"


def test_winds_of_a_past_hour_are_said_to_be_past(tmp_path, capsys):
    """The clock reads 2026-12-14T09:00Z (tests/conftest.py). Winds valid at 07:00Z are 2.0 h
    before it: a forecast of a past hour, said on stderr and in the Results area; winds valid
    at 08:00Z, an hour before, are the launch hour's and pass. The window says how many of
    its hours are past."""
    from driftsheet import utc
    from driftsheet.utc import past_note, parse_utc
    TODAY = utc.now()
    assert TODAY == parse_utc("2026-12-14T09:00Z")
    assert past_note(["2026-12-14T08:30Z"], TODAY) is None and past_note(["2026-12-14T08:00Z"], TODAY) is None
    assert past_note(["2026-12-14T07:00Z"], TODAY).startswith(
        "the winds are valid at 2026-12-14T07:00Z, 2.0 h before this run (2026-12-14T09:00Z): a forecast of a past hour")
    csv = tmp_path / "w.csv"
    csv.write_text("time,height_ft,direction_deg,speed_kt\n" + "".join(
        f"2026-12-14T{h:02d}:00Z,{z},270,{10 + z / 1000:.1f}\n" for h in (6, 7, 8, 9, 10) for z in (760, 3000, 10000, 30000)))
    book = new_book(tmp_path)
    assert cli("wind", book, "--csv", csv, "-q", capsys=capsys)[0] == 0    # every hour; the F214 takes 06:00Z
    rc, out, err = cli(book, "--points", 500, "--seed", 1, capsys=capsys)
    assert rc == 0, err
    note = ("the winds are valid at 2026-12-14T06:00Z, 3.0 h before this run (2026-12-14T09:00Z): a table's winds "
            "of a past hour")    # a table may hold observations: not called a forecast
    assert note in err
    assert any(note in str(c.value) for row in read_book(book)["Input & Output"].iter_rows()
               for c in row if c.value)
    rc, out, err = cli("window", book, "--points", 300, "--no-save", capsys=capsys)
    assert rc == 0 and ("2 of the 5 hours (2026-12-14T06:00Z to 2026-12-14T07:00Z) lie 2.0 h or more before this "
                        "run (2026-12-14T09:00Z): a table's winds of past hours") in err
    # a sounding is an observation of its hour, and is said to be one
    assert past_note(["2026-12-14T00:00Z"], TODAY, source="University of Wyoming sounding").startswith(
        "the winds are valid at 2026-12-14T00:00Z, 9.0 h before this run (2026-12-14T09:00Z): a sounding (an "
        "observation) of a past hour, not of a launch now")


def test_too_few_levels_name_the_file_and_the_site_not_an_empty_hour(tmp_path, capsys):
    """A table without a time column has no valid time: the line names the file and the site,
    never 'for ;'."""
    src = tmp_path / "w.csv"
    src.write_text("height_ft,direction_deg,speed_kt\n1000,180,6\n3000,190,9\n")
    book = new_book(tmp_path)
    err = fails(capsys, "wind", book, "--csv", src, book=book)
    assert "w.csv: only 2 usable levels remain above the launch site (750 ft AMSL); expected at least 3" in err


def test_a_tables_winds_read_for_another_site_altitude_say_so_not_edited(tmp_path, capsys):
    """A file's rows are the levels above the site it was read for, with its surface row
    there. A site altitude typed again since is said, and the rows are not called edited."""
    csv = tmp_path / "w.csv"
    csv.write_text("height_ft,direction_deg,speed_kt\n760,270,8\n3000,270,12\n10000,280,20\n30000,285,40\n")
    book = new_book(tmp_path)
    assert cli("wind", book, "--csv", csv, "-q", capsys=capsys)[0] == 0
    rc, out, err = cli(book, "--points", 300, "--seed", 1, "--no-save", capsys=capsys)
    assert rc == 0 and "were read for a launch site" not in err and "edited by hand" not in err
    set_cell(book, "launch_alt_ft", 500.0)
    rc, out, err = cli(book, "--points", 300, "--seed", 1, "--no-save", capsys=capsys)
    assert ("the 'Forecast' sheet's winds were read for a launch site at 750 ft AMSL; the book's site is now at "
            "500 ft AMSL, so the F214 rows (the levels above the site and its surface row) are of the old site. Read "
            "them again with `driftsheet wind book.xlsx`") in err
    assert "edited by hand" not in err


# ---------------------------------------------------------------------- issue 37: every level inside the flight
BOI = Path(__file__).resolve().parents[1] / "data" / "wyoming-72681-BOI-2010-12-09T12Z.html"


def boi_book(tmp_path, capsys):
    """A new book at Boise's station (874 m, 2,867 ft AMSL) with the sounding read in."""
    book = tmp_path / "b.xlsx"
    assert cli("new", book, "--lat", "43.56", "--lon", "-116.21", "--alt-ft", "2867", capsys=capsys)[0] == 0
    rc, out, err = cli("wind", book, "--sounding", BOI, capsys=capsys)
    assert rc == 0, err
    from driftsheet.workbook.reader import read_book_inputs
    values = read_book_inputs(book, book.read_bytes()).values
    return Inputs.from_dict(values), err


def sounding_heights_kft(top_ft):
    """The real sounding's levels above the site and up to ``top_ft`` (ft AMSL), as row altitudes."""
    profile, _ = parse_wyoming(BOI.read_text(), BOI.name)
    return {round(lv.height_m / FT / 1000, 3) for lv in profile.levels if 2867 + 100 < lv.height_m / FT <= top_ft}


def test_a_real_sounding_keeps_every_level_under_the_apogee(tmp_path, capsys):
    """Boise, 12Z 9 Dec 2010 (University of Wyoming, a TEXT:LIST page): 81 levels above the
    site up to the F214's 60,000 ft, counted on the file. A new book's F214 Input area holds
    them all, with room to spare. Failing first: its 40 rows thinned the levels at 3,999,
    12,001 and 13,980 ft, inside the template's 24,000 ft flight."""
    inp, err = boi_book(tmp_path, capsys)                # the template's apogee, 24,000 ft
    every = sounding_heights_kft(60_000) | {2.867}       # and the lowest level as the site's row
    assert len(every) == 81 and L.F214_AREA.rows >= 100
    assert {r.alt_kft for r in inp.f214_input} == every  # not one level thinned, below the apogee or above it
    assert "thinned" not in err and "cannot hold" not in err
    # the rows stay the Forecast sheet's for a run after the apogee is changed
    book = tmp_path / "b.xlsx"
    set_cell(book, "apogee_ft", 40_000)
    rc, out, err = cli(book, "--points", 300, capsys=capsys)
    assert rc == 0 and "differ from what the 'Forecast' sheet holds" not in err and "F214, typed" not in out


def test_a_book_made_with_40_rows_gets_what_its_area_holds_and_says_what_it_lost(tmp_path, capsys):
    """A results book of driftsheet 0.3 (tests/data/v0_3-results.xlsx: its F214 Input area
    40 rows, B6:E45, then its other inputs) read at Boise under its 24,000 ft flight: 42 levels
    up to the 26,867 ft AMSL apogee and the first above it cannot fit. The wind is written into
    the book's 40 rows, not the new template's 100 (nothing below them is touched): those above
    all go, the flight's most closely spaced are thinned, and the run says which, how far the
    mean pass's landing moves (checked here against the same book flown on every level), and
    that a new template has more rows. A run of the book then takes its rows as the Forecast
    sheet's, not as edited."""
    from driftsheet.model.descent import mean_pass
    from driftsheet.model.profiles import f214_rows
    import math
    import re
    import shutil
    book = tmp_path / "old.xlsx"
    shutil.copyfile(ROOT / "tests" / "data" / "v0_3-results.xlsx", book)
    set_cell(book, "launch_alt_ft", 2867)
    below = {k: named_value(read_book(book), k) for k in ("main_ft", "mass_kg", "launch_alt_ft")}
    rc, out, err = cli("wind", book, "--sounding", BOI, capsys=capsys)
    assert rc == 0, err
    got = read_book_inputs(book, book.read_bytes())
    assert got.locator.room("f214_input") == 40 and len(got.values["f214_input"]) == 40
    assert {k: named_value(read_book(book), k) for k in below} == below
    inp = Inputs.from_dict(got.values)
    top = 2867 + 24_000
    rows = {r.alt_kft for r in inp.f214_input}
    assert len(rows) == 40 and max(rows) * 1000 > top and sorted(rows)[-2] * 1000 <= top  # nothing above but one
    lost = sounding_heights_kft(top) - rows
    assert 0 < len(lost) <= 3
    m = re.search(r"the F214 Input area's 40 rows cannot hold every level up to the apogee, 26,867 ft AMSL: (\d+) "
                  r"levels? inside the flight (?:was|were) thinned out.*the book's mean pass lands ([\d,]+) m from "
                  r"where it lands on every level.*this book's F214 Input area was made with 40 rows; a template "
                  r"made now by `driftsheet new` has 100", err)
    assert m and int(m.group(1)) == len(lost)
    profile, _ = parse_wyoming(BOI.read_text(), BOI.name)
    full = f214_rows(profile, 2867, 10 ** 6, top).rows
    a, b = mean_pass(inp), mean_pass(inp.replace(f214_input=full))
    moved = math.hypot(a.landing_east_m - b.landing_east_m, a.landing_north_m - b.landing_north_m)
    assert int(m.group(2).replace(",", "")) == round(moved)
    rc, out, err = cli(book, "--points", 300, "--no-save", capsys=capsys)
    assert rc == 0 and "differ from what the 'Forecast' sheet holds" not in err and "F214, typed" not in out
    # and the window and the limits fly the book's own hour on the rows it holds
    from driftsheet.commands.window import plan_hours
    stored = read_stored(book, book.read_bytes(), L.FORECAST_SHEET)
    hour, = plan_hours(inp, stored, None, stored.times, got.locator.room("f214_input"))
    assert hour.inputs.f214_input == inp.f214_input


def test_a_driftsheet_0_1_book_gets_the_winds_in_its_20_rows_under_its_old_name(tmp_path, capsys):
    """driftsheet 0.1's template (tests/data/v0_1-template.xlsx: 20 F214 rows named 'f214',
    read as f214_input). Failing first: `wind` said "40 F214 rows written" and wrote none, the
    book keeping the paper's 7 rows, as no cell is named f214_input there."""
    import shutil
    from driftsheet.model.profiles import f214_rows
    book = tmp_path / "old.xlsx"
    shutil.copyfile(ROOT / "tests" / "data" / "v0_1-template.xlsx", book)
    rc, out, err = cli("wind", book, "--sounding", BOI, capsys=capsys)
    assert rc == 0 and "20 F214 rows written" in out, err
    assert "the F214 Input area's 20 rows cannot hold every level up to the apogee, 24,750 ft AMSL" in err
    assert "this book's F214 Input area was made with 20 rows" in err
    profile, _ = parse_wyoming(BOI.read_text(), BOI.name)
    want = f214_rows(profile, 750, 20, 750 + 24_000).rows
    assert [[r.alt_kft, r.heading_deg, int(r.variable), r.speed_kt] for r in sorted(f214(book), key=lambda r: r.alt_kft)
            ] == want and len(want) == 20


def test_no_level_inside_the_flight_is_thinned_while_one_above_is_kept():
    """The rule itself, on 60 random profiles of 20 to 150 levels and random apogees."""
    import numpy as np
    from driftsheet.model.profiles import Level, Profile, f214_rows
    rng = np.random.default_rng(37)
    for _ in range(60):
        n = int(rng.integers(20, 150))
        heights = np.sort(rng.uniform(100.0, 19_000.0, n))
        pressures = rng.choice([None, 850.0, 700.0, 500.0, 300.0], n, p=[0.9, 0.025, 0.025, 0.025, 0.025])
        levels = tuple(Level(float(h), float(rng.uniform(0, 360)), float(rng.uniform(0, 80)), p)
                       for h, p in zip(heights, pressures))
        top_ft = float(rng.uniform(1_000, 62_000))
        profile = Profile("", levels, Level(10.0, 0.0, 5.0))
        made = f214_rows(profile, 0.0, 40, top_ft)
        every = {r[0] for r in f214_rows(profile, 0.0, 10 ** 6, top_ft).rows}   # no thinning (a foot apart: one row)
        kept = {r[0] for r in made.rows}
        assert len(made.rows) <= 40 and kept <= every
        missing = {a for a in every - kept if a * 1000 <= top_ft}
        assert missing == {round(lv.alt_kft, 3) for lv in made.lost}
        if missing:   # then nothing above the flight's first level over its top is kept
            over = sorted(r[0] for r in made.rows if r[0] * 1000 > top_ft)
            assert len(over) <= 1


def test_a_tall_dense_table_says_its_levels_in_a_line_an_rso_can_read(tmp_path, capsys):
    """Failing first: a table every 100 ft to 60,000 ft (601 levels) under the template's
    24,000 ft flight wrote one warning of 352 heights above the flight (20 kB) and one of the
    142 inside it in the order they were thinned. Above the flight the levels are counted with
    their span; inside it each height is still named, lowest first, with the drift it costs."""
    import math
    import re
    src = tmp_path / "tall.csv"
    src.write_text("height_ft,direction_deg,speed_kt\n" + "".join(
        f"{h},{(250 + 30 * math.sin(h / 7000)) % 360:.1f},{10 + 60 * h / 40000 + 5 * math.sin(h / 1300):.1f}\n"
        for h in range(0, 60_001, 100)))
    book = new_book(tmp_path)
    rc, out, err = cli("wind", book, "--csv", src, capsys=capsys)
    assert rc == 0, err
    above = next(ln for ln in err.splitlines() if "above the flight" in ln)
    assert len(above) < 400 and "352 levels above the flight" in above
    assert above.endswith("from 24,900 to 60,000 ft AMSL"), above
    lost = next(ln for ln in err.splitlines() if "cannot hold every level" in ln)
    named = [int(x.replace(",", "")) for x in re.findall(r"([\d,]+) ft AMSL(?=[,;])", lost.split("thinned out")[1])]
    assert len(named) == 142 and named == sorted(named), named[:5]
