"""The Ascent sheet (issue 41): `driftsheet import` stores a real design's data-branch tables, or
a real RASP motor, with where they came from, and a run reads back exactly what was stored."""
from __future__ import annotations

import numpy as np
import pytest

from driftsheet.commands.import_design import design_root
from driftsheet.model.ascent_source import MOTOR, NONE, SIMULATION
from driftsheet.model.databranch import ascent_table, flown_conditions
from driftsheet.model.motor import read_eng
from driftsheet.workbook import layout as L
from driftsheet.workbook.ascent_sheet import SIM_COLUMNS, read_ascent
from driftsheet.workbook.ownership import owned_sheet_names
from driftsheet.xlsx.package import Package
from driftsheet.workbook.reader import read_book_inputs
from helpers import ROOT, cli, new_book

DESIGNS = ROOT.parent / "shared" / "designs"
MOTORS = ROOT / "tests" / "data" / "motors"


def stored(book):
    data = book.read_bytes()
    return read_ascent(book, data, owned_sheet_names(Package.from_bytes(data)))


def test_import_stores_the_simulation_s_tables_and_conditions(tmp_path, capsys):
    design = DESIGNS / "openrocket--asimple.ork"
    book = new_book(tmp_path)
    rc, _out, err = cli("import", design, book, "--simulation", "Simulation 4", capsys=capsys)
    assert rc == 0, err
    assert "set ascent to yes" in err and "roll" not in err   # it does not roll
    src = stored(book)
    el = [s for s in design_root(design).iter("simulation") if s.findtext("name") == "Simulation 4"][0]
    want, cond = ascent_table(el, design.name), flown_conditions(el)
    assert src.kind == SIMULATION and src.origin == design.name and len(src.digest) == 64
    for k, _header, _unit, _fmt in SIM_COLUMNS:   # every column, the body's pitch and the recorded wind too
        if getattr(want, k) is None:
            assert getattr(src.table, k) is None, k
        else:
            np.testing.assert_array_equal(getattr(src.table, k), getattr(want, k), err_msg=k)
    assert src.table.cn is not None and src.table.cg_m is not None and src.table.inertia_kgm2 is not None
    assert src.conditions.length_m == pytest.approx(0.4)   # the nose cone and body tube it launches with
    assert src.table.events == want.events and ("apogee", pytest.approx(7.1334)) in src.table.events
    assert src.table.source == "openrocket--asimple.ork: simulation 'Simulation 4', data branch 'MAIN'"
    assert "Thrust" in src.table.columns and "Drag coefficient" in src.table.columns
    assert src.conditions.apogee_m == pytest.approx(cond.apogee_m) and src.conditions.wind_ms == 2.0
    assert src.conditions.wind_from_deg == 90.0            # OpenRocket's default: a wind from the east
    assert read_book_inputs(book, book.read_bytes()).values["rod_length_m"] == 1.0


def test_a_rolling_rocket_s_import_and_its_run_say_that_the_ascent_flies_no_roll(tmp_path, capsys):
    """Simulation_scripting.ork's canted fins roll it at up to 6.5 rad/s, and OpenRocket's rolling
    flight puts its apogee 14° off its wind's line (51 m across a 213 m offset), which the ascent
    never does: the import says so, and so does every run flying the ascent from that sheet (its
    warnings, model/ascent_run.ascent_warnings, of an ascent that left the rod at 5°)."""
    from driftsheet.model.ascent import Apogee, Rod
    from driftsheet.model.ascent_run import BookAscent, ascent_warnings
    book = new_book(tmp_path)
    rc, _out, err = cli("import", DESIGNS / "openrocket--Simulation_scripting.ork", book, "--simulation",
                        "No controlling", capsys=capsys)
    assert rc == 0, err
    said = ("simulation 'No controlling', data branch 'Primary stage' rolls at up to 6.5 rad/s, and driftsheet flies no roll: OpenRocket's rolling "
            "flight put its apogee 14° off its wind's line (51 m across a 213 m offset)")
    assert said in err
    one = lambda x: np.array([x])
    flown = Apogee(one(2400.0), one(220.0), one(0.0), one(22.0), one(1.0), one(15.4), rod_exit_aoa_deg=one(5.0))
    warnings = ascent_warnings(BookAscent(stored(book), None, Rod(2.5), None, flown))  # type: ignore[arg-type]
    assert warnings == [f"The ascent: the rocket of openrocket--Simulation_scripting.ork: {said}, where the ascent's "
                        f"lies on it (as RocketPy's rolling flights do; docs/MODEL.md \"The ascent\")"]


def test_a_real_motor_file_is_stored_and_read_back(tmp_path, capsys):
    book = new_book(tmp_path)
    rc, out, err = cli("import", MOTORS / "AeroTech_K400C.eng", book, capsys=capsys)
    assert rc == 0, err
    assert "K400C (AT), 1,307 N s" in out and "ascent_cd is blank" in err
    src = stored(book)
    m = read_eng((MOTORS / "AeroTech_K400C.eng").read_text())
    assert src.kind == MOTOR and src.motor.name == "K400C" and src.motor.propellant_kg == 0.493
    np.testing.assert_array_equal(src.motor.thrust_n, m.thrust_n)
    assert src.motor.total_impulse_ns == pytest.approx(m.total_impulse_ns)


def test_a_motor_file_saved_with_a_byte_order_mark_or_ending_above_0_n_is_imported_and_told(tmp_path, capsys):
    """Windows' Notepad saves UTF-8 with a byte-order mark before the first comment; a real curve
    (AeroTech_L2775ST-PS.eng) ends above 0 N: both are read, the second said."""
    marked = tmp_path / "K400C.eng"
    marked.write_bytes(b"\xef\xbb\xbf" + (MOTORS / "AeroTech_K400C.eng").read_bytes())
    book = new_book(tmp_path)
    rc, out, err = cli("import", marked, book, capsys=capsys)
    assert rc == 0, err
    assert "K400C (AT), 1,307 N s" in out
    rc, out, err = cli("import", MOTORS / "AeroTech_L2775ST-PS.eng", book, capsys=capsys)
    assert rc == 0, err
    assert "AeroTech_L2775ST-PS.eng: its curve ends at 14.4 N at 1.189 s, not at 0 N" in err


def test_a_design_without_thrust_leaves_no_earlier_rocket_s_tables(tmp_path, capsys):
    """A RockSim design stores no thrust: an Ascent sheet of an earlier import must not stay
    beside the new rocket."""
    book = new_book(tmp_path)
    assert cli("import", MOTORS / "AeroTech_K400C.eng", book, capsys=capsys)[0] == 0
    rc, _out, err = cli("import", DESIGNS / "openrocket--SubAssemblyTest.rkt", book, capsys=capsys)
    assert rc == 0, err
    src = stored(book)
    assert src.kind == NONE and "RockSim" in src.reason
    assert "the ascent cannot be flown" in err
    assert L.ASCENT_SHEET in owned_sheet_names(Package.from_bytes(book.read_bytes()))
