"""The report's pages as a reader sees them (issue 21, item 6; issue 22, item 3): no two text
boxes overlap and none runs off the page, on the RSO report, the launch-window page and the
limits page; the limits page's map puts the best pad where the search found it. The pages
are drawn once a session (tests/outputs/pages.py) and shared with the type-size tests."""
import numpy as np
import pytest

from driftsheet import simulate
from driftsheet.outputs.figures import plt
from helpers import overlapping_texts
import pages
from pages import SAMPLES, sample_inputs


def check(fig):
    try:
        assert overlapping_texts(fig) == []
    finally:
        plt.close(fig)


def check_shared(fig):
    """A shared page (tests/outputs/pages.py): checked, and left open for the other tests."""
    assert overlapping_texts(fig) == []


def test_the_overlap_check_sees_overlapping_text():
    fig = plt.figure(figsize=(4, 3))
    fig.text(0.1, 0.5, "P(landing outside), as configured")
    fig.text(0.3, 0.5, "100.00%")
    fig.text(0.95, 0.1, "runs off the page")
    found = overlapping_texts(fig)
    plt.close(fig)
    assert ("P(landing outside), as configured", "100.00%") in found and ("runs off the page", "page") in found


@pytest.mark.parametrize("sample", SAMPLES)
def test_the_rso_report_has_no_overlapping_text(sample):
    for fig in pages.report(sample):
        check_shared(fig)


@pytest.mark.parametrize("sample", SAMPLES)
def test_the_wind_profiles_labels_cover_no_wind(sample):
    """Issue 39, item 4: the ground and apogee are labelled beside their lines and clear of the
    data: on the CPR example, "ground 1,000 ft AMSL" printed over the direction FROM of the
    F214's 0 ft row. Each label is where no speed or direction, line or marker, lies under it,
    or (nowhere clear) named in the legend."""
    from helpers import texts_over_data
    fig = pages.report(sample)[0]
    assert texts_over_data(fig, ("ground ", "apogee ")) == []
    ax = next(a for a in fig.axes if a.get_ylabel() == "altitude (ft AMSL)")
    named = [t.get_text() for t in ax.texts] + [t.get_text() for t in ax.get_legend().get_texts()]
    inp = sample_inputs(sample)
    for what, ft in (("ground", inp.launch_alt_ft), ("apogee", inp.top_amsl_ft)):
        assert sum(n.startswith(f"{what} {ft:,.0f} ft") for n in named) == 1, (what, named)


@pytest.mark.parametrize("model", ["forecast", "paper", "no-go"])
def test_the_launch_window_page_has_no_overlapping_text(model):
    """Under the paper's model the page carries the note on a touchdown beyond the 99.7 % radius
    too; with no hour GO the least bad is marked (its mark ran into the wind column). Every
    time axis is ticked on whole hours."""
    o = pages.window(model)
    assert (o.window.beyond_radius_note() is not None) == (model == "paper")
    assert (o.window.best is None) == (model == "no-go")
    (fig,) = pages.window_pages(model)
    if model == "paper":
        assert any(t.get_text().startswith("* The mean-pass touchdown") for a in fig.axes for t in a.texts)
    fig.canvas.draw()
    for ax in fig.axes[:3]:
        labels = [t.get_text() for t in ax.get_xticklabels() if t.get_text()]
        assert labels == [f"{h:02d}:00" for h in range(8, 20)], labels
    assert fig.axes[2].get_xlabel() == "valid time (UTC), 12 Jun 2027"
    check_shared(fig)


@pytest.mark.parametrize("hours", [False, True], ids=["the-book", "by-hour"])
def test_the_limits_page_has_no_overlapping_text_and_draws_the_best_pad_where_it_is(hours):
    from driftsheet.outputs.limits_page import BEST_PAD_LABEL
    o = pages.limits(hours)
    (fig,) = pages.limits_pages(hours)
    ax = next(a for a in fig.axes if a.get_title().startswith("Landings at the book's apogee"))
    star = next(line for line in ax.get_lines() if line.get_label() == BEST_PAD_LABEL)
    assert (star.get_xdata()[0], star.get_ydata()[0]) == (o.best.east_m, o.best.north_m)
    area = next(p for p in ax.patches if p.get_label().startswith("launch area"))
    r = np.hypot(*area.get_xy().T)
    assert r.max() == pytest.approx(500.0, rel=1e-9)         # the 500 m circle round today's pad
    # the landings moved to the best pad are the landings shifted by the move
    moved = next(c for c in ax.collections if c.get_label() == "landings from the best pad").get_offsets()
    from_pad = next(c for c in ax.collections if c.get_label().startswith("landings from today's pad")).get_offsets()
    assert np.allclose(moved - from_pad, [o.best.east_m, o.best.north_m])
    check_shared(fig)


def test_a_limits_table_too_long_for_its_page_goes_on_to_the_next_pages_whole():
    """The limits page cut its table at 13 hours ("... and n more hours on the 'Limits'
    sheet"): a week of hours goes on to pages of their own, every row once, at 7 pt."""
    from dataclasses import replace

    from driftsheet.outputs.limits_page import TABLE_ROWS, limits_figures
    from driftsheet.outputs.style import MIN_TYPE_PT
    from driftsheet.outputs.table_pages import PAGE_ROWS
    o = pages.limits(True)
    week = replace(o, rows=[(f"2027-06-{12 + i // 24:02d}T{i % 24:02d}:00Z", o.rows[i % len(o.rows)][1])
                            for i in range(168)])
    figs = limits_figures(week, o.about, "launch-window.xlsx")
    try:
        assert len(figs) == 1 + -(-(168 - (TABLE_ROWS - 1)) // PAGE_ROWS) == 4
        tables = [figs[0].axes[-1]] + [f.axes[0] for f in figs[1:]]
        cells = [t for ax in tables for t in ax.texts]
        assert [t.get_text() for t in cells if t.get_text()[:4] == "2027"] == [t for t, _ in week.rows]
        assert f"... the other {168 - TABLE_ROWS + 1} hours continue on page 2" in [t.get_text() for t in cells]
        assert {t.get_fontsize() for t in cells} == {MIN_TYPE_PT}
        assert [[t.get_text() for t in f.texts if t.get_text().startswith("page ")] for f in figs] == [
            [f"page {i} of 4"] for i in range(1, 5)]
        for f in figs:
            assert overlapping_texts(f) == []
    finally:
        for f in figs:
            plt.close(f)


def test_the_limits_page_without_a_launch_area_still_maps_the_landings_and_the_range():
    """No launch area: no best pad, but the map of the book's landings and the range boundary
    fills the page's middle (it was left blank), its landings those of the run itself."""
    from driftsheet.outputs.limits_page import BEST_PAD_LABEL
    o = pages.limits(False, area=False)
    assert o.best is None and o.area is None
    (fig,) = pages.limits_pages(False, area=False)
    ax = next(a for a in fig.axes if a.get_title().startswith("Landings at the book's apogee"))
    pts = next(c for c in ax.collections if c.get_label().startswith("landings from today's pad")).get_offsets()
    n = len(pts)
    assert np.array_equal(pts[:, 0], o.result.rso.pad_east_m[:n]) and np.array_equal(pts[:, 1],
                                                                                     o.result.rso.pad_north_m[:n])
    labels = [line.get_label() for line in ax.get_lines()] + [p.get_label() for p in ax.patches]
    assert "range boundary (circle of 2,000 m radius around the pad)" in labels and BEST_PAD_LABEL not in labels
    assert not any(str(x).startswith("launch area") for x in labels)
    # the footer names what the limits are judged against, the surface wind's limit among them
    footer = " ".join(next(t.get_text() for t in fig.texts if t.get_text().startswith("Winds: ")).split())
    assert all(f"{k}: {v}" in footer for k, v in o.about if k in ("Threshold", "Range boundary",
                                                                   "Surface wind limit", "Failure modes"))
    assert "Surface wind limit: 20 mph at the pad" in footer
    check_shared(fig)


def test_the_report_map_names_the_ellipses_it_draws():
    """The title says what share the drawn ellipses hold: the scatter's own probabilities
    (the paper's 68.2, 95.4 and 99.7 %), as their legend does."""
    from driftsheet.model.stats import PROBABILITIES
    r = pages.sample_result("paper-example.xlsx")
    assert [el.probability for el in r.rso.pad_stats.ellipses] == list(PROBABILITIES) == [0.682, 0.954, 0.997]
    fig = pages.report("paper-example.xlsx")[0]
    ax = next(a for a in fig.axes if a.get_title().startswith("Where it lands"))
    assert ax.get_title().endswith("(ellipses holding 68.2, 95.4, 99.7 %; dashed: 99.7 % round the pad)")
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert [x for x in legend if x.endswith("ellipse")] == ["68.2 % ellipse", "95.4 % ellipse", "99.7 % ellipse"]


def test_the_overview_picture_keeps_its_legends_off_the_data_and_its_markers_inside():
    """The README's picture (and --plot): no legend box over a landing or over the wind
    profile's lowest rows, and the sub-apogee point inside the axes, not on their edge."""
    from driftsheet.outputs.figures import overview_figure
    r = simulate(sample_inputs("paper-example.xlsx"), points=10_000, seed=1)   # as the README picture
    fig = overview_figure(r)
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        scatter_ax, wind_ax = fig.axes[0], fig.axes[1]
        for ax in (scatter_ax, wind_ax):
            box = ax.get_legend().get_window_extent(renderer)
            assert not box.overlaps(ax.get_window_extent(renderer)), ax.get_title()
        (x0, x1), (y0, y1) = scatter_ax.get_xlim(), scatter_ax.get_ylim()
        for e, n in [(0.0, 0.0), (r.mean_pass.landing_east_m, r.mean_pass.landing_north_m)]:
            assert x0 + 0.03 * (x1 - x0) < e < x1 - 0.03 * (x1 - x0) and y0 + 0.03 * (y1 - y0) < n < y1 - 0.03 * (y1 - y0)
        assert overlapping_texts(fig) == []
        # tick labels apart by at least a third of their type's height, never run into one
        # another ("-6000-5000-4000" on a wide scatter)
        for axis in (scatter_ax.xaxis, scatter_ax.yaxis):
            boxes = sorted((t.label1.get_window_extent(renderer) for t in axis._update_ticks() if t.label1.get_text()),
                           key=lambda b: b.x0 if axis is scatter_ax.xaxis else b.y0)
            gaps = [(b.x0 - a.x1) if axis is scatter_ax.xaxis else (b.y0 - a.y1) for a, b in zip(boxes, boxes[1:])]
            assert min(gaps) > boxes[0].height / 3, (axis.axis_name, gaps)
        # the title says the frame of its distance, the error model and whose winds of which hour
        top, second = fig._suptitle.get_text().split("\n")
        assert top.startswith(f"10,000 passes, seed 1: mean-pass touchdown "
                              f"{np.hypot(r.mean_pass.landing_east_m, r.mean_pass.landing_north_m):,.0f} m from the "
                              f"sub-apogee point")
        assert second == "error model: forecast error; winds: F214, the template's example (the paper's Figure 7)"
        fig.canvas.draw()
        assert fig._suptitle.get_window_extent(renderer).width < fig.bbox.width     # not cut at the edges
    finally:
        plt.close(fig)


def test_the_overview_titles_name_an_ensemble_and_a_forecasts_hour():
    from driftsheet.model.profiles import WindSource
    from driftsheet.outputs.figures import model_words, winds_words
    r = simulate(sample_inputs("paper-example.xlsx"), points=200, seed=1)
    ws = WindSource("Open-Meteo forecast", "ukmo_seamless", "2026-12-16T19:00Z", "2026-12-16T18:52:15Z", 11,
                    ensemble_model="ecmwf_ifs025")
    r.model, r.wind_source = "ensemble: the 11 members of ecmwf_ifs025 ... fitted as the deep error ...", ws
    assert model_words(r) == "ensemble (11 members of ecmwf_ifs025)"
    assert winds_words(ws) == "Open-Meteo forecast ukmo_seamless, valid 2026-12-16T19:00Z"


def test_with_failure_modes_drawn_the_ellipses_say_they_are_the_nominal_landings():
    fig = pages.report("launch-window.xlsx")[0]
    ax = next(a for a in fig.axes if a.get_title().startswith("Where it lands"))
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert [x for x in legend if "ellipse" in x] == [f"{p} % ellipse of the nominal landings"
                                                     for p in ("68.2", "95.4", "99.7")]


def test_the_longest_advice_and_wind_source_stay_in_their_box_and_on_the_page():
    """The advice ran out of its box and the fetched winds' line off the page's edge."""
    from driftsheet.outputs.rso_page import ADVICE_BOX
    r = pages.longest_advice_result()
    fig = pages.report("longest")[0]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    advice = next(t for t in fig.texts if t.get_text().startswith("Advice:"))
    from driftsheet.model.rso import TAIL
    # the advice whole, but for its closing words on what advice is: the footer says them, once
    assert advice.get_text().replace("\n", " ") == r.advice.replace(TAIL, "").strip() and advice.get_fontsize() >= 7
    assert sum(t.get_text().replace("\n", " ").count(TAIL) for t in fig.texts) == 1
    box = advice.get_window_extent(renderer).transformed(fig.transFigure.inverted())
    x0, y0, w, h = ADVICE_BOX
    assert x0 < box.x0 and box.x1 < x0 + w and y0 < box.y0 and box.y1 < y0 + h
    winds = next(t for t in fig.texts if t.get_text().startswith("Winds:"))
    assert winds.get_text().replace("\n", " ") == "Winds: " + r.wind_source.describe()   # wrapped, never cut
    for page in pages.report("longest"):
        check_shared(page)


def test_the_report_sheet_holds_the_whole_advice():
    """The banner held four lines of the advice and dropped the rest: the disclaimer too."""
    from driftsheet.workbook.report_sheet import LINE_WIDTH, report_sheet
    r = pages.longest_advice_result()
    sheet = report_sheet(r, "2026-01-01 00:00:00", "b.xlsx")
    texts = {(c.row, c.col): c.value for c in sheet.cells}
    banner = []
    row = 6
    while texts.get((row, 1)):
        banner.append(texts[(row, 1)])
        row += 1
    from driftsheet.model.rso import TAIL
    # the advice whole but for its closing words on what advice is, which the footer says once
    assert " ".join(banner) == r.advice.replace(TAIL, "").strip() and all(len(b) <= LINE_WIDTH for b in banner)
    assert len(banner) >= 5
    assert sum(str(c.value).count(TAIL[:40]) for c in sheet.cells if c.value) == 1
    assert texts[(row + 1, 1)] == "Key inputs"     # what follows the banner moved down with it


def test_the_report_page_says_how_many_warnings_it_had_no_room_for():
    from driftsheet.outputs.rso_page import PAGE_WARNINGS, report_figure
    r = simulate(sample_inputs("paper-example.xlsx"), points=500, seed=1)
    r.warnings[:] = [f"warning {i}" for i in range(7)]
    fig = report_figure(r, "2026-01-01 00:00:00", "p.xlsx")
    text = next(t.get_text() for t in fig.texts if t.get_text().startswith("• warning 0"))
    assert text.splitlines()[:PAGE_WARNINGS - 1] == [f"• warning {i}" for i in range(PAGE_WARNINGS - 1)]
    assert text.splitlines()[PAGE_WARNINGS - 1] == (f"• ... and {7 - PAGE_WARNINGS + 1} more: every warning is on "
                                                    "page 2, in the book's Results area and in --json")
    from driftsheet.outputs.rso_page import details_figure
    page2 = details_figure(r, "2026-01-01 00:00:00", "p.xlsx")     # every one of them on page 2
    assert any(all(f"• warning {i}" in t.get_text() for i in range(7)) for t in page2.texts)
    check(page2)
    check(fig)
