"""Inputs.from_dict: names, defaults and clear errors."""
import json

import pytest

from driftsheet.xlsx import a1
from driftsheet import InputError, Inputs, simulate
from driftsheet.model.inputs import SPECS, paper_example


def test_paper_defaults(paper):
    inp = Inputs.from_dict(paper)
    assert inp.density0 == 1.225 and inp.lapse_k_per_km == 8 and inp.slice_ft == 100
    assert inp.k_random == 1 and inp.correlation_ft == 0 and inp.points == 10_000  # the paper ran 200; driftsheet's template 10,000
    assert [r.alt_kft for r in inp.f214_input] == [0, 1, 2, 5, 10, 18, 24]  # sorted


def test_unknown_key_is_named(paper):
    paper["mass"] = 3
    with pytest.raises(InputError) as e:
        Inputs.from_dict(paper)
    assert e.value.key == "mass" and "not a driftsheet input" in str(e.value)


@pytest.mark.parametrize("key", [s.key for s in SPECS if s.required])
def test_missing_required_key_is_named(paper, key):
    del paper[key]
    with pytest.raises(InputError) as e:
        Inputs.from_dict(paper)
    assert e.value.key == key and "missing" in str(e.value)


def test_numeric_text_is_accepted(paper):
    paper.update(mass_kg=" 8.5 ", points="300", f214_input=[["1", "090", "0", "12"]])
    inp = Inputs.from_dict(paper)
    assert inp.mass_kg == 8.5 and inp.points == 300 and inp.f214_input[0].heading_deg == 90
    # a longitude copied from a web page carries the typeset minus sign, U+2212
    paper.update(launch_lat_deg="53.0", launch_lon_deg="\u22121.5")
    assert Inputs.from_dict(paper).launch_lon_deg == -1.5


@pytest.mark.parametrize("key,value,words", [
    ("mass_kg", "eight", "not a number"), ("mass_kg", 0, "from 0.001 to 10,000 (kg)"), ("main_cd", -1, "from 0.01 to 10"),
    ("points", 2.5, "whole number"), ("points", 0, "whole number"), ("seed", -1, "from 0 to 2^53"),
    ("slice_ft", 0, "from 1 to 100,000 (ft)"), ("slice_ft", 30000, "more than the whole descent"),
    ("density0", float("nan"), "finite"), ("correlation_ft", "soon", "not a number"),
])
def test_bad_values_name_the_key(paper, key, value, words):
    paper[key] = value
    with pytest.raises(InputError) as e:
        Inputs.from_dict(paper)
    assert e.value.key == key and words in str(e.value)


@pytest.mark.parametrize("rows,col,words", [
    ([[1, 400, 0, 5]], 1, "heading is 400"), ([[1, 40, 0, -5]], 3, "speed is -5"),
    ([[1, 40, 2, 5]], 2, "variable flag is 2"), ([[1, 40, 0, 5], [1, 50, 0, 6]], 0, "appears twice"),
    ([[None, 40, 0, 5]], 1, "has 40 under heading in a row without an altitude"), ([[1, "NNE", 0, 5]], 1, "not a number"),
])
def test_bad_f214_rows_name_row_and_column(paper, rows, col, words):
    paper["f214_input"] = rows
    with pytest.raises(InputError) as e:
        Inputs.from_dict(paper)
    assert e.value.key == "f214_input" and e.value.col == col and words in str(e.value)


def test_blank_f214_rows_are_ignored_but_none_usable_is_an_error(paper):
    paper["f214_input"] = [[None, None, None, None], [2, 90, 0, 10], ["", "", "", ""]]
    assert len(Inputs.from_dict(paper).f214_input) == 1
    paper["f214_input"] = [[None] * 4]
    with pytest.raises(InputError, match="no usable rows"):
        Inputs.from_dict(paper)


def test_simulate_keywords_override_inputs(paper):
    r = simulate(paper, points=77, seed=5, k_random=0.0, k_variability=0.0)
    assert r.points == 77 and r.seed == 5
    # with no randomness every pass lands on the mean-pass touchdown
    assert abs(r.east_m - r.mean_pass.landing_east_m).max() < 1e-3


def test_correlation_accepts_profile(paper):
    paper["correlation_ft"] = "Profile"
    assert Inputs.from_dict(paper).correlation_ft == "profile"


def test_to_dict_round_trips(paper):
    paper["f214_input"][4][1] = "VRB"
    inp = Inputs.from_dict(paper)
    assert Inputs.from_dict(inp.to_dict()) == inp


# ---------------------------------------------------------------------- issue 19: error_model replaces the old keys
def test_books_before_error_model_keep_the_model_they_ran_and_say_so():
    from driftsheet.model.inputs import legacy_error_model
    old = {k: v for k, v in paper_example().items() if k not in ("error_model",)}
    d, note = legacy_error_model(dict(old, correlation_ft=3000.0))
    assert d["error_model"] == "paper" and "correlation_ft = 3000.0 is read as error_model = paper" in note
    assert Inputs.from_dict(dict(old, correlation_ft=3000.0)).error_model == "paper"
    d, note = legacy_error_model(dict(old, use_ensemble="yes"))
    assert d["error_model"] == "ensemble" and "use_ensemble = yes is read as error_model = ensemble" in note
    # a book that names its model, or names none of the old keys, is read as it is
    assert legacy_error_model(dict(old, error_model="forecast", correlation_ft=0.0)) == (
        dict(old, error_model="forecast", correlation_ft=0.0), None)
    bare = {k: v for k, v in old.items() if k not in ("correlation_ft", "use_ensemble")}
    assert legacy_error_model(bare) == (bare, None) and Inputs.from_dict(bare).error_model == "forecast"


def test_an_old_book_without_error_model_runs_its_model_and_warns(tmp_path, capsys):
    import openpyxl

    from helpers import cli, new_book
    path = new_book(tmp_path)
    wb = openpyxl.load_workbook(path)
    del wb.defined_names["error_model"]
    wb.save(path)
    rc, out, err = cli(path, "--points", 500, "--seed", 1, "--json", capsys=capsys)
    assert rc == 0, err
    d = json.loads(out)
    assert d["inputs"]["error_model"] == "paper" and "independent slices" in d["model"]
    assert any("predates driftsheet 0.3" in w and "read as error_model = paper" in w for w in d["warnings"])


def test_the_inputs_as_written_out_hold_no_legacy_key_and_read_back_the_same():
    """`--json` and the window's record list the inputs a run flew: error_model says which
    model, and the 0.2 books' use_ensemble (False beside an ensemble run) is not among them."""
    from driftsheet.model.inputs import LEGACY_INPUTS, SPEC_BY_KEY
    inp = Inputs.from_dict(dict(paper_example(), error_model="ensemble"))
    d = inp.to_dict()
    assert not LEGACY_INPUTS & set(d) and set(d) == set(SPEC_BY_KEY) - LEGACY_INPUTS
    assert Inputs.from_dict(d) == inp and d["error_model"] == "ensemble"


# ---------------------------------------------------------------------- a boundary is a simple polygon
SQUARE = [[-3000, -3000, None, None], [3000, -3000, None, None], [3000, 3000, None, None], [-3000, 3000, None, None]]


def _polygon_error(rows, key="range_polygon", base=None):
    with pytest.raises(InputError) as e:
        Inputs.from_dict(dict(base or paper_example(), **{key: rows}))
    return e.value


def test_a_polygon_with_two_corners_swapped_is_refused_naming_the_crossing_edges():
    """A bow-tie (corners 3 and 4 swapped) would be read as two triangles by the even-odd
    rule: a point in its middle 'outside'. It is refused, naming the edges as typed (blank
    rows between corners counted, as the user sees them)."""
    bow = [SQUARE[0], SQUARE[1], SQUARE[3], [None] * 4, SQUARE[2]]
    e = _polygon_error(bow)
    assert e.problem == "has edges that cross: the edge from row 2 to row 3 meets the edge from row 5 to row 1"
    assert e.row == 4 and "corners in order round the boundary" in e.expected
    # the message names the row's first cell and the row, not a column called "row"
    from driftsheet.workbook import layout as L
    from driftsheet.workbook.reader import Locator
    loc = Locator()
    r0, c0 = a1.rc(L.RANGE_AREA.data_range().split(":")[0])
    loc.tables["range_polygon"] = (L.MAIN_SHEET, r0, c0)
    assert loc.place(e.key, e.row, e.col) == (f"sheet '{L.MAIN_SHEET}' cell {a1.ref(r0 + 4, c0)} "
                                              f"(Range boundary polygon row 5)")
    # the same corners in order, and a concave outline, are kept
    assert len(Inputs.from_dict(dict(paper_example(), range_polygon=SQUARE)).range_polygon) == 4
    arrow = [[0, 3000], [3000, -3000], [0, -1000], [-3000, -3000]]
    assert len(Inputs.from_dict(dict(paper_example(), range_polygon=[r + [None, None] for r in arrow])).range_polygon) == 4


def test_a_polygon_on_one_line_or_with_a_corner_twice_is_refused():
    line = [[0, 0, None, None], [1000, 1000, None, None], [2000, 2000, None, None]]
    assert _polygon_error(line).problem == "encloses no area (its corners lie on one line)"
    twice = [SQUARE[0], SQUARE[1], SQUARE[1], SQUARE[2]]
    assert _polygon_error(twice, "launch_area_polygon").problem == "row 3 repeats the corner of row 2"
    # a closed ring, its first corner typed again as its last (as KML and GeoJSON write one), is kept
    closed = SQUARE + [SQUARE[0]]
    assert len(Inputs.from_dict(dict(paper_example(), range_polygon=closed)).range_polygon) == 5
    assert "has edges that cross" in _polygon_error([SQUARE[0], SQUARE[2], SQUARE[1], SQUARE[3], SQUARE[0]]).problem


def test_a_latitude_longitude_polygon_is_checked_in_its_own_plane():
    """At 53° N a degree of longitude is 0.6 of a degree of latitude: the crossing test
    scales it, so a thin quadrilateral whose order is right in metres is kept."""
    ok = [[None, None, 53.00, -1.00], [None, None, 53.00, -0.99], [None, None, 53.01, -0.99], [None, None, 53.01, -1.00]]
    d = dict(paper_example(), launch_lat_deg=53.0, launch_lon_deg=-1.0)
    assert len(Inputs.from_dict(dict(d, range_polygon=ok)).range_polygon) == 4
    swapped = [ok[0], ok[2], ok[1], ok[3]]
    assert _polygon_error(swapped, base=d).problem == ("has edges that cross: the edge from row 1 to row 2 meets "
                                                       "the edge from row 3 to row 4")


def test_a_lapse_rate_that_freezes_the_air_below_0_k_names_the_rate_that_would_not():
    """T0 - L h > 0 up to apogee: the largest lapse rate is T0 / h_top, said to a tenth and
    checked here both sides of it."""
    d = paper_example()
    top_m = (d["launch_alt_ft"] + d["apogee_ft"]) * 0.3048
    most = d["temp0_k"] / top_m * 1000.0          # K/km
    with pytest.raises(InputError) as e:
        Inputs.from_dict({**d, "lapse_k_per_km": most + 0.5})
    assert e.value.expected.endswith(f": under {most:.1f} K/km (the paper's is 8 K/km)")
    assert f"at {d['launch_alt_ft'] + d['apogee_ft']:,.0f} ft AMSL" in e.value.problem
    Inputs.from_dict({**d, "lapse_k_per_km": most - 0.5})


def test_a_misspelt_input_name_is_told_the_name_it_is_nearest():
    """A JSON of inputs with 'mass_kgg' is refused, naming mass_kg; the list of names leaves
    out the 0.2 key that is only read for old books."""
    with pytest.raises(InputError) as e:
        Inputs.from_dict(dict(paper_example(), mass_kgg=3.0))
    assert e.value.key == "mass_kgg" and e.value.problem == "is not a driftsheet input (did you mean mass_kg?)"
    assert "use_ensemble" not in e.value.expected and ", mass_kg," in e.value.expected
    with pytest.raises(InputError) as e:
        Inputs.from_dict(dict(paper_example(), zzzz=1))
    assert e.value.problem == "is not a driftsheet input"
