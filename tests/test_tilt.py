"""`driftsheet tilt` (issue 41): on a book with a strong westerly, a rod tilted west lowers
P(outside) below the vertical rod's; no tilt beyond the maximum is tried; without ascent data
the command refuses and says why."""
from __future__ import annotations

import json

import openpyxl
import pytest

from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from helpers import ROOT, cli, new_book, set_cell

MOTOR = ROOT / "tests" / "data" / "motors" / "AeroTech_K400C.eng"
WESTERLY = [[0, 270, 0, 15], [1, 270, 0, 25], [2, 270, 0, 30], [5, 270, 0, 40], [10, 270, 0, 50]]


def westerly_book(tmp_path, capsys, **inputs):
    book = new_book(tmp_path)
    assert cli("import", MOTOR, book, capsys=capsys)[0] == 0
    wb = openpyxl.load_workbook(book)
    r0, c0 = a1.rc(L.F214_AREA.anchor)
    ws = wb[L.F214_AREA.sheet]
    for i in range(L.F214_AREA.rows):
        for j in range(4):
            ws.cell(r0 + 3 + i, c0 + j).value = WESTERLY[i][j] if i < len(WESTERLY) else None
    # the descent drifts 14 km east in this westerly: a 12 km range holds it only from a rod tilted west
    values = dict(ascent_cd=0.5, range_radius_m=12000, mass_kg=2.0, body_diameter_in=2.6, apogee_ft=3000,
                  main_ft=5000, main_diameter_in=48, main_cd=1.5, points=2000, seed=3)
    values.update(inputs)
    for k, v in values.items():
        wb[L.input_sheet(k)][L.input_cell(k)] = v
    wb.save(book)
    return book


def test_a_westerly_is_met_by_a_rod_tilted_west_and_never_beyond_the_maximum(tmp_path, capsys, monkeypatch):
    import driftsheet.model.tilt as T
    monkeypatch.setattr(T, "TILT_STEPS", 3)          # a coarser grid than a launch day's: 5°, 10°, 15°
    monkeypatch.setattr(T, "BEARING_STEP_DEG", 45.0)
    monkeypatch.setattr(T, "FULL_RUNS", 3)
    book = westerly_book(tmp_path, capsys, tilt_max_deg=15)
    rc, out, err = cli("tilt", book, "--json", capsys=capsys)
    assert rc == 0, err
    d = json.loads(out)
    best, vertical = d["best"], d["vertical"]
    assert vertical["tilt_deg"] == 0 and vertical["p"] > 0.9          # the drift carries a vertical rod's landings off
    assert 0 < best["tilt_deg"] <= 15 and 225 <= best["bearing_deg"] <= 315   # toward the west, into the wind
    assert best["ci_high"] < vertical["ci_low"]                       # lower, beyond both intervals
    assert max(t["tilt_deg"] for t in d["trials"]) == 15
    assert d["centred"]["centre_miss_m"] <= vertical["centre_miss_m"]
    wb = openpyxl.load_workbook(book, read_only=True)
    lines = [r[0] for r in wb[L.TILT_SHEET].iter_rows(min_row=2, max_row=5, values_only=True)]   # as the terminal's
    assert lines[1].startswith(f"  best       {best['tilt_deg']:g}° toward {best['bearing_deg']:03.0f}°: P(outside)")
    # the book's run, its rod set to the tilt found: its report gives the Tilt sheet's answer (not stale: the
    # search does not depend on the book's own rod), and its JSON the same rods
    from driftsheet.outputs.report import report
    from driftsheet.commands.run import run_book
    for k, v in (("ascent", "yes"), ("rod_tilt_deg", best["tilt_deg"]), ("rod_bearing_deg", best["bearing_deg"])):
        set_cell(book, k, v)
    result = run_book(book, points=500, write=False).result
    answer = result.to_dict()["rod_tilt"]
    assert answer["stale"] is None
    for got, want in ((answer["best"], best), (answer["vertical"], vertical)):   # as the sheet's cells hold them
        assert got["verdict"] == want["verdict"] and got["points"] == want["points"]
        assert {k: got[k] for k in want if k not in ("verdict", "points")} == \
            pytest.approx({k: want[k] for k in want if k not in ("verdict", "points")}, rel=1e-9)
    fact = next(f for f in report(result, "now").inputs if f.label == "Rod tilt, best")
    assert fact.text == (f"{best['tilt_deg']:g}° toward {best['bearing_deg']:03.0f}°: {100 * best['p']:.2f} % "
                         f"(vertical {100 * vertical['p']:.2f} %)")
    assert result.apogee_point.flown and f"{best['tilt_deg']:g}° toward" in result.apogee_point.rod


def test_tilt_refuses_without_ascent_data_or_a_range(tmp_path, capsys):
    book = new_book(tmp_path)
    rc, _out, err = cli("tilt", book, capsys=capsys)
    assert rc == 1 and "no Ascent sheet" in err
    book = westerly_book(tmp_path, capsys)    # the same book, now with a motor
    set_cell(book, "range_radius_m", None)
    rc, _out, err = cli("tilt", book, capsys=capsys)
    assert rc == 1 and "no range boundary" in err


def test_a_tilt_sheet_is_marked_stale_when_the_winds_change(tmp_path, capsys, monkeypatch):
    import driftsheet.model.tilt as T
    monkeypatch.setattr(T, "TILT_STEPS", 1)
    monkeypatch.setattr(T, "BEARING_STEP_DEG", 90.0)
    monkeypatch.setattr(T, "FULL_RUNS", 1)
    book = westerly_book(tmp_path, capsys, points=500)
    assert cli("tilt", book, capsys=capsys)[0] == 0
    set_cell(book, "rod_length_m", 3.0)
    rc, _out, err = cli(book, "-q", capsys=capsys)
    assert rc == 0 and "the 'Tilt' sheet was made before rod_length_m changed" in err, err
    wb = openpyxl.load_workbook(book, read_only=True)
    title = next(wb[L.TILT_SHEET].iter_rows(max_row=1, values_only=True))[0]
    assert title.startswith("STALE: these tilts were flown before inputs were changed (rod_length_m)"), title
    from driftsheet.outputs.report import report
    from driftsheet.commands.run import run_book
    result = run_book(book, points=200, write=False).result
    assert result.rod_tilt.stale == "marked stale"
    assert next(f.text for f in report(result, "now").inputs if f.label == "Rod tilt, best") == \
        "the Tilt sheet is stale: run driftsheet tilt"
