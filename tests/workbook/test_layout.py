"""The layout declaration: every result line reads a real field of a real result."""
import math

import pytest

from driftsheet import simulate
from driftsheet.model.inputs import paper_example
from driftsheet.workbook import layout as L
from driftsheet.workbook.layout import run_info as _run_info


def run_info(result):
    return _run_info(result.points)


@pytest.fixture(scope="module")
def results():
    with_boundary = dict(paper_example(), range_radius_m=1500.0)
    return [simulate(paper_example(), points=500, seed=3), simulate(with_boundary, points="auto", seed=3,
                                                                    auto_max_points=20_000)]


def test_every_result_line_resolves_against_a_real_result(results):
    for r in results:
        run = run_info(r)
        for _at, _col, _title, lines in L.RESULTS.SECTIONS:
            for line in lines:
                v = line.value(r, run)  # a renamed field raises here, not at a user's run
                assert v is None or isinstance(v, (int, float, str)), line.name
                if isinstance(v, float):
                    assert math.isfinite(v), line.name
        for _stem, _label, _unit, summary_of in L.STATS_ROWS:
            s = summary_of(r)
            for col, _ in L.STATS_COLUMNS:
                assert math.isfinite(getattr(s, col))
        for el in r.scatter.ellipses:
            for col, _, _ in L.ELLIPSE_COLUMNS:
                assert math.isfinite(getattr(el, col))


def test_p_outside_lines_are_blank_without_a_boundary_and_set_with_one(results):
    no_boundary, boundary = results
    line = next(x for x in L.RSO_LINES if x.name == "result_p_outside")
    assert line.value(no_boundary, run_info(no_boundary)) is None
    assert line.value(boundary, run_info(boundary)) == boundary.rso.outside.p


def test_every_result_name_is_unique_and_a_cell_of_the_area():
    names = L.RESULTS.names()
    cells = list(names.values())
    assert len(set(cells)) == len(cells)
    r0, c0 = L.RESULTS.title()
    for r, c in cells:
        assert r0 <= r <= r0 + L.ResultsLayout.HEIGHT and c0 <= c <= c0 + L.ResultsLayout.WIDTH


def test_the_chart_note_says_whose_landings_the_sheet_lists():
    """Landing Points lists the nominal descent's landings, and beside them only each failure
    mode's plotted ones: with modes flown, 'every landing is on Landing Points' was untrue."""
    assert _run_info(5000).chart_note == "2,000 of 5,000 landings plotted (columns A to G list every landing)"
    assert _run_info(5000, failures=True).chart_note == (
        "2,000 of 5,000 nominal landings plotted (columns A to G list every nominal landing); each failure "
        "mode's first 2,000 beside them")
    assert _run_info(1000, failures=True).chart_note == (
        "all 1,000 nominal landings plotted; each failure mode's 1,000 beside them")
