"""`driftsheet ascent` (issue 41): the ascent flown in an OpenRocket simulation's own conditions
beside that simulation's stored apogee, on every shared design with thrust data, and a book's
apogee flown in its own winds."""
from __future__ import annotations

import json
import math
import re

import pytest

from driftsheet.commands.ascent import design_sources, docs_table
from driftsheet.model.ascent_check import as_simulated
from helpers import ROOT, cli, new_book, set_cell

DESIGNS = ROOT.parent / "shared" / "designs"


def test_every_shared_design_with_thrust_is_flown_as_simulated_and_docs_keep_the_table():
    table, cs = docs_table(DESIGNS)
    assert len(cs) >= 20          # the designs with a data branch holding thrust
    doc = (ROOT / "docs" / "ASCENT.md").read_text()
    assert table in doc, "docs/ASCENT.md's table is not what the code gives now: regenerate it (docs_table)"
    # every apogee upwind of the pad (OpenRocket's wind is from the east), as OpenRocket's own
    assert all(c.east_m > 0 and abs(c.north_m) < 1e-6 for c in cs)
    assert all(c.or_east_m > 0 for c in cs if c.or_east_m is not None)
    # the acceptance (issue 41): every judged design within it but the one that rolls fast (canted fins), which
    # OpenRocket's rolling flight puts 14° off its wind's line; every height within 5 %
    judged = [c for c in cs if not c.not_judged]
    assert len(judged) >= 20 and all(c.altitude_ok for c in judged)
    outside = [c for c in judged if c.verdict != "within"]
    assert len(outside) <= 1 and all("rolls at up to" in c.note for c in outside)
    assert "19 of 20 judged within" in table and "With instant weathercocking" in table
    # held to a 5 m floor instead of 50 m (docs/ASCENT.md "The 50 m floor"): the same 19, and 18 within 10 %
    close = lambda share: sum(c.position_miss_m <= max(share * c.or_offset_m, 5.0) for c in judged)
    assert close(0.2) == 19 and close(0.1) == 18
    assert max(abs(c.altitude_diff) for c in judged) < 0.029


def test_the_command_prints_both_apogees_their_differences_and_json(capsys):
    design = DESIGNS / "openrocket--A_simple_model_rocket.ork"
    rc, out, err = cli("ascent", design, "--simulation", "Simulation 1", "--json", capsys=capsys)
    assert rc == 0, err
    got = json.loads(out)["comparisons"][0]
    want = as_simulated(design_sources(design, "Simulation 1")[0])
    assert got["altitude_m"] == pytest.approx(want.altitude_m) and got["openrocket"]["altitude_m"] == 50.59
    assert got["altitude_diff_pct"] == pytest.approx(100 * (want.altitude_m / 50.59 - 1))
    assert got["position_miss_m"] == pytest.approx(math.hypot(want.east_m - got["openrocket"]["east_m"],
                                                              want.north_m - got["openrocket"]["north_m"]))
    assert got["east_m"] > 0          # OpenRocket's wind from the east: upwind, as OpenRocket's own apogee
    rc, out, _ = cli("ascent", design, capsys=capsys)
    assert "2 m/s from 090°" in out and "not judged: a recovery device opens" in out and "judged within" in out


def test_a_book_s_apogee_is_flown_in_its_winds_and_a_motor_has_nothing_to_compare(tmp_path, capsys):
    book = new_book(tmp_path)
    assert cli("import", ROOT / "tests" / "data" / "motors" / "AeroTech_K400C.eng", book, capsys=capsys)[0] == 0
    rc, _out, err = cli("ascent", book, capsys=capsys)
    assert rc == 1 and "Ascent Cd" in err
    set_cell(book, "ascent_cd", 0.5)
    rc, out, err = cli("ascent", book, capsys=capsys)
    assert rc == 0, err
    assert "flown in these winds from motor K400C" in out and "off the rod at" in out
    assert re.search(r"off the rod at [\d.]+ m/s, \d+° of angle of attack", out), out
    rc, _out, err = cli("ascent", book, "--as-simulated", capsys=capsys)
    assert rc == 1 and "not a simulation" in err


def test_a_json_run_with_the_ascent_on_is_refused_in_one_line_naming_the_file_and_the_way(tmp_path, capsys):
    """A JSON file of inputs has no Ascent sheet: ascent = yes there is refused in one line that
    says so and what to do, and -o writes nothing."""
    from driftsheet.model.inputs import paper_example
    path = tmp_path / "f.json"
    path.write_text(json.dumps(dict(paper_example(), ascent=True, points=200, seed=1)))
    out = tmp_path / "res.xlsx"
    for extra in ((), ("-o", out)):
        rc, _out, err = cli(path, *extra, capsys=capsys)
        assert rc == 1 and len(err.strip().splitlines()) == 1, err
        assert "f.json: ascent is yes, but a JSON file of inputs has no Ascent sheet" in err
        assert "driftsheet import DESIGN.ork BOOK" in err and "ascent to no" in err
    assert not out.exists()
