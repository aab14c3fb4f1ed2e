"""The launch window (docs/MODEL.md "The launch window"): the hourly profiles stored by
`driftsheet wind --hours`, served from the loopback address, some calm and some windy."""
import datetime
import json
import zipfile

import openpyxl
import pytest

from driftsheet import simulate
from driftsheet.model.inputs import Inputs, paper_example
from driftsheet.model.profiles import f214_rows
from driftsheet.commands.wind import fetch_winds
from driftsheet.commands.window import run_window
from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet.workbook.forecast_sheets import read_stored
from driftsheet.workbook.window_sheet import HEADER, excel_time
from driftsheet.workbook.reader import read_book_inputs

from helpers import book_bytes, cli, digest, template
from helpers import read_book

START = "2026-12-15T09:00Z"
HOURS = ["2026-12-15T%02d:00Z" % h for h in range(9, 15)]
CALM = ("2026-12-15T11:00Z", "2026-12-15T12:00Z")   # hours 2 and 3 of the served forecast


def window_book(tmp_path, open_meteo, name="window.xlsx", ensemble=None, **changes):
    """A 10,000 ft flight whose windy hours carry it out of a 700 m circle and whose calm
    hours do not, with six hours stored from the served forecast."""
    d = paper_example()
    d.update(launch_lat_deg=53.0, launch_lon_deg=-1.0, apogee_ft=10_000.0, main_ft=800.0, range_radius_m=700.0,
             points=3000, seed=4, error_model="paper", correlation_ft="profile")
    d.update(changes)
    path = tmp_path / name
    path.write_bytes(book_bytes(Inputs.from_dict(d)))
    open_meteo.calm_hours = (2, 3)
    fetch_winds(path, time=START, hours=len(HOURS), ensemble=ensemble)
    return path


def book_values(path):
    return read_book_inputs(path, path.read_bytes()).values


def test_calm_hours_rank_safer_and_the_best_is_marked_with_why(tmp_path, open_meteo):
    path = window_book(tmp_path, open_meteo)
    before = book_values(path)
    o = run_window(path)
    hours = {h.valid_time: h for h in o.window.hours}
    assert list(hours) == HOURS and all(h.ok for h in hours.values())
    calm = [hours[t] for t in CALM]
    windy = [h for t, h in hours.items() if t not in CALM]
    # lighter winds: nearer the pad, a smaller scatter, and inside the range
    assert max(h.touchdown_range_m for h in calm) < min(h.touchdown_range_m for h in windy)
    assert max(h.radius_997_m for h in calm) < min(h.radius_997_m for h in windy)
    assert all(h.verdict == "go" for h in calm) and all(h.verdict == "no-go" for h in windy)
    assert max(h.risk.ci_high for h in calm) < min(h.risk.p for h in windy)
    assert o.window.best.valid_time in CALM
    assert o.window.why.startswith("GO") and f"{o.window.best.radius_997_m:,.0f} m" in o.window.why
    # the F214 Input area (and every other input) is left as it was
    assert book_values(path) == before


def test_each_hour_is_the_flight_in_that_hours_winds_with_the_same_seed(tmp_path, open_meteo):
    path = window_book(tmp_path, open_meteo)
    o = run_window(path)
    stored = read_stored(path, path.read_bytes(), L.FORECAST_SHEET)
    inp = Inputs.from_dict(book_values(path))
    said = dict(o.about)["Passes an hour, seed"]
    assert said.endswith(" passes, seed 4 (the same every hour)") and inp.points >= 1000
    assert said.split(" ")[0] == ",".join(f"{inp.points:d}"[::-1][i:i + 3] for i in range(0, len(str(inp.points)), 3))[::-1]
    for h in o.window.hours:
        rows = f214_rows(stored.profiles[h.valid_time][0], inp.launch_alt_ft, L.F214_AREA.rows).rows
        alone = simulate(inp.replace(f214_input=rows[::-1]))
        assert h.result.seed == alone.seed == 4
        # every figure from the model that drives the hour's advice (issue 18, item 13)
        assert h.risk.p == alone.decision.driver.p and h.radius_997_m == alone.decision.driver.radius_997_m
        assert h.result.wind_source.valid_time == h.valid_time


def test_hours_without_a_profile_are_missing_not_guessed(tmp_path, open_meteo, capsys):
    path = window_book(tmp_path, open_meteo)
    rc, out, err = cli("window", path, "--from", "2026-12-15T07:00Z", "--to", "2026-12-15T16:00Z", "--json",
                       capsys=capsys)
    assert rc == 0, err
    d = json.loads(out)
    status = {h["valid_time"]: h["status"] for h in d["window"]}
    assert [t for t, s in status.items() if s == "missing"] == ["2026-12-15T07:00Z", "2026-12-15T08:00Z",
                                                                "2026-12-15T15:00Z", "2026-12-15T16:00Z"]
    assert all(status[t] == "ok" for t in HOURS)
    assert [m["valid_time"] for m in d["missing_hours"]] == ["2026-12-15T07:00Z", "2026-12-15T08:00Z",
                                                             "2026-12-15T15:00Z", "2026-12-15T16:00Z"]
    missing = next(h for h in d["window"] if h["valid_time"] == "2026-12-15T07:00Z")
    assert "no profile stored" in missing["reason"] and "touchdown_range_m" not in missing
    best = [h for h in d["window"] if h["best"]]
    assert len(best) == 1 and best[0]["valid_time"] == d["best_hour"] in CALM
    ok = best[0]
    assert set(ok) >= {"surface_wind_mph", "touchdown_range_m", "radius_997_m", "probability_outside",
                       "landing_energy_j", "verdict", "advice"}
    assert ok["probability_outside"]["ci_high"] >= ok["probability_outside"]["p"] >= ok["probability_outside"]["ci_low"]


def test_the_launch_window_sheet_holds_the_table_and_two_native_charts(tmp_path, open_meteo, capsys):
    path = window_book(tmp_path, open_meteo)
    rc, out, err = cli("window", path, "--to", "2026-12-15T12:00Z", capsys=capsys)
    assert rc == 0, err
    assert "<- best" in out and "Best hour" in out
    o = run_window(path, end="2026-12-15T12:00Z", write=False)  # the same window, computed again
    ws = read_book(path)[L.WINDOW_SHEET]
    head = [c.value for c in ws[L.WINDOW_TABLE_ROW]][:len(HEADER)]
    assert head == HEADER
    col = {h: i + 1 for i, h in enumerate(HEADER)}
    for i, h in enumerate(o.window.hours):
        r = L.WINDOW_TABLE_ROW + 2 + i
        assert ws.cell(r, 1).value.strftime("%Y-%m-%dT%H:00Z") == h.valid_time
        assert ws.cell(r, col["P(outside) (model)"]).value == pytest.approx(h.risk.p, rel=1e-9, abs=1e-12)
        assert ws.cell(r, col["95 % high"]).value == pytest.approx(h.risk.ci_high, rel=1e-9)
        assert ws.cell(r, col["Mean-pass touchdown"]).value == pytest.approx(h.touchdown_range_m, rel=1e-9)
        assert ws.cell(r, col["Best hour"]).value == ("BEST" if h is o.window.best else None)
    assert ws["B2"].value == o.window.best.valid_time
    with zipfile.ZipFile(path) as z:
        charts = [z.read(n).decode() for n in z.namelist() if n.startswith("xl/charts/chart")]
    ours = [c for c in charts if "Launch Window" in c]
    assert len(ours) == 2 and any("P(landing outside the range) by hour" in c for c in ours)
    assert all('formatCode="dd hh:mm"' in c for c in ours)
    from openpyxl.utils.datetime import to_excel
    assert excel_time("2026-12-15T12:00Z") == to_excel(datetime.datetime(2026, 12, 15, 12))
    # the charts side by side below the table, each in the columns it spans, so that the sheet
    # prints one page wide at the table's width (they stood right of it, and the page shrank to 5 pt)
    from driftsheet.xlsx.sheetxml import print_extent
    from driftsheet.workbook.window_sheet import window_sheet
    sheet = window_sheet(o.window, o.about)
    (r1, c1), (r2, c2) = (a1.rc(ch.anchor) for ch in sheet.charts)
    assert r1 == r2 > L.WINDOW_TABLE_ROW + 1 + len(o.window.hours) and (c1, c2) == L.WINDOW_CHART_COLS
    widths = sheet.column_widths()
    spans = [sum(7 * widths[c] for c in range(a, b)) for a, b in ((c1, c2), (c2, len(HEADER) + 1))]
    assert all(s >= ch.size_cm[0] / 2.54 * 96 for s, ch in zip(spans, sheet.charts))
    assert print_extent(sheet)[1] == len(HEADER)


def test_the_window_report_page_and_failure_modes(tmp_path, open_meteo, capsys):
    path = window_book(tmp_path, open_meteo, p_main_fails_pct=5.0)
    pdf = tmp_path / "window.pdf"
    rc, out, err = cli("window", path, "--report", pdf, "--points", "1000", "--json", capsys=capsys)
    assert rc == 0, err
    assert pdf.read_bytes().startswith(b"%PDF")
    d = json.loads(out)
    assert all(h["probability_outside"]["combined_over_failure_modes"] for h in d["window"])
    # issue 36: each column names its descent: the radius is the nominal descent's, P(outside) all descents'
    assert d["units"]["descent"] == dict(touchdown_range_m="nominal descent", radius_997_m="nominal descent",
                                         landing_energy_j="nominal descent",
                                         probability_outside="all descents, weighted")
    ws = read_book(path)[L.WINDOW_SHEET]
    units = {h: ws.cell(L.WINDOW_TABLE_ROW + 1, i + 1).value for i, h in enumerate(HEADER)}
    assert units["99.7 % radius (model)"] == "m round the pad, nominal descent"
    assert units["Mean-pass touchdown"] == "m from the pad, nominal descent"
    assert units["P(outside) (model)"] == "all descents, weighted"
    rc, out, err = cli("window", path, "--points", "1000", "--no-save", capsys=capsys)
    head = next(i for i, line in enumerate(out.splitlines()) if line.startswith("Valid time (UTC)"))
    over = out.splitlines()[head - 1]
    assert "-- nominal descent --" in over and over.rstrip().endswith("all descents, weighted")
    # the nominal descent's name stands over the touchdown and radius columns, all descents' over P(outside)
    line = out.splitlines()[head]
    assert over.index("nominal") < line.index("99.7 % m") and over.index("all descents") > line.index("99.7 % m")
    # and the page's table says whose each column is
    from driftsheet.outputs.figures import plt
    from driftsheet.outputs.window_page import window_figure
    o = run_window(path, points=1000, write=False)
    fig = window_figure(o.window, o.about)
    texts = [line for ax in fig.axes for t in ax.texts for line in t.get_text().splitlines()]
    plt.close(fig)
    assert ("Touchdown and 99.7 % radius: the nominal descent's; P(outside): all descents, weighted by their chances"
            in texts)


def test_a_surface_wind_over_the_limit_makes_the_hour_no_go(tmp_path, open_meteo):
    path = window_book(tmp_path, open_meteo, range_radius_m=50_000.0, surface_wind_limit_mph=5.0)
    o = run_window(path)
    for h in o.window.hours:
        assert h.verdict == ("go" if h.surface_wind_mph <= 5.0 else "no-go")
    assert {h.valid_time for h in o.window.hours if h.verdict == "go"} == set(CALM)


def test_the_window_flies_the_ensemble_of_each_hour_when_error_model_is_ensemble(tmp_path, open_meteo):
    open_meteo.members = 9
    path = window_book(tmp_path, open_meteo, ensemble="ecmwf_ifs025", error_model="ensemble")
    o = run_window(path, end="2026-12-15T10:00Z")
    for h in o.window.hours:
        assert h.result.model.startswith("ensemble: the 9 members of ecmwf_ifs025")
        assert f"(valid {h.valid_time})" in h.result.model


def test_bad_windows_are_refused_and_the_book_is_untouched(tmp_path, open_meteo, capsys):
    path = window_book(tmp_path, open_meteo)
    before = digest(path)
    rc, _, err = cli("window", path, "--from", "2026-12-15T12:00Z", "--to", "2026-12-15T10:00Z", capsys=capsys)
    assert rc == 1 and "before --from" in err
    held = "window.xlsx's 'Forecast' sheet holds 2026-12-15T09:00Z to 2026-12-15T14:00Z"
    # --from alone, after the last stored hour: the default --to is named as what it is
    rc, _, err = cli("window", path, "--from", "2026-12-16T00:00Z", capsys=capsys)
    assert rc == 1 and "the last stored hour, 2026-12-15T14:00Z, is before --from 2026-12-16T00:00Z" in err
    assert held in err
    # a window that holds none of the stored hours has nothing to fly: refused, for the limits too
    for command in ("window", "limits"):
        rc, _, err = cli(command, path, "--from", "2026-12-15T03:00Z", "--to", "2026-12-15T05:00Z", capsys=capsys)
        assert rc == 1 and "no hour from 2026-12-15T03:00Z to 2026-12-15T05:00Z is stored: " + held in err, err
        assert "driftsheet wind window.xlsx --time 2026-12-15T03:00Z --hours 3" in err
    rc, _, err = cli("window", path, "--from", "tomorrow", capsys=capsys)
    assert rc == 1 and "--from is 'tomorrow'; expected an ISO 8601 time" in err
    plain = tmp_path / "plain.xlsx"
    plain.write_bytes(template())
    rc, _, err = cli("window", plain, capsys=capsys)
    assert rc == 1 and "no 'Forecast' sheet" in err and "driftsheet wind" in err
    assert digest(path) == before


def test_press_to_run_flies_the_saved_books_ensemble(tmp_path, open_meteo):
    # the Excel button reads the Forecast and Ensemble Winds sheets from the book as saved
    from types import SimpleNamespace

    from driftsheet.excel.xlwings_book import saved_winds
    from driftsheet.workbook.reader import check_inputs
    open_meteo.members = 7
    path = window_book(tmp_path, open_meteo, ensemble="ecmwf_ifs025", error_model="ensemble")
    book = read_book_inputs(path, path.read_bytes())
    inp = check_inputs(book.values, book.locator, path.name)
    source, ens, notes = saved_winds(SimpleNamespace(name=path.name, fullname=str(path)), inp, book.locator)
    assert ens.model == "ecmwf_ifs025" and len(ens.members) == 7 and ens.valid_time == START
    assert source.kind == "Open-Meteo forecast" and source.valid_time == START and not notes
    unsaved = SimpleNamespace(name="Book1", fullname="Book1")
    with pytest.raises(Exception, match="the book is not saved"):
        saved_winds(unsaved, inp, book.locator)


def test_without_a_boundary_the_table_says_so_once(tmp_path, open_meteo, capsys):
    path = window_book(tmp_path, open_meteo, range_radius_m=None)
    rc, out, err = cli("window", path, "--points", 500, "-o", tmp_path / "w.xlsx", capsys=capsys)
    assert rc == 0, err
    assert out.count("no range boundary") == 1 and "no boundary" not in out.replace("no range boundary", "")


def test_each_hour_is_as_old_a_forecast_as_its_launch_would_be(tmp_path, open_meteo):
    """The book's forecast_age_h is the age at its own hour (the first stored); a launch an
    hour later flies a forecast an hour older, whose deep σ is sigma_growth_ms_per_h larger:
    each hour is the direct run at its own age."""
    path = window_book(tmp_path, open_meteo, error_model="forecast", forecast_age_h=3.0, points=2000)
    o = run_window(path)
    stored = read_stored(path, path.read_bytes(), L.FORECAST_SHEET)
    inp = Inputs.from_dict(book_values(path))
    assert dict(o.about)["Forecast age"].startswith(f"3 h at {HOURS[0]} (the book's hour), an hour more")
    for i, h in enumerate(o.window.hours):
        assert h.result.inputs.forecast_age_h == 3.0 + i and f"forecast age of {3 + i:g} h" in h.result.model
        rows = f214_rows(stored.profiles[h.valid_time][0], inp.launch_alt_ft, L.F214_AREA.rows).rows
        alone = simulate(inp.replace(f214_input=rows[::-1], forecast_age_h=3.0 + i))
        assert h.risk.p == alone.decision.driver.p and h.radius_997_m == alone.decision.driver.radius_997_m
    first, last = o.window.hours[0].result, o.window.hours[-1].result
    deep, g = inp.sigma_deep_ms, inp.sigma_growth_ms_per_h
    assert f"σ deep {deep + 3 * g:.2f} m/s" in first.model and f"σ deep {deep + 8 * g:.2f} m/s" in last.model  # ages 3 and 8 h


def test_the_windows_facts_say_when_the_winds_were_fetched_and_nothing_for_a_table(tmp_path, open_meteo):
    """A CSV table's winds were read, not fetched: no empty 'Fetched (UTC)' row on the sheet."""
    import shutil

    from helpers import ROOT
    fetched = dict(run_window(window_book(tmp_path, open_meteo), end="2026-12-15T10:00Z", write=False).about)
    assert fetched["Fetched (UTC)"].endswith("Z") and fetched["Winds"] == "Open-Meteo forecast ukmo_seamless"
    book = tmp_path / "lw.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    o = run_window(book, start="2027-06-12T12:00Z", end="2027-06-12T12:00Z", points=500)
    assert "Fetched (UTC)" not in dict(o.about) and dict(o.about)["Winds"] == "CSV table"
    ws = read_book(book)[L.WINDOW_SHEET]
    labels = [ws.cell(r, 1).value for r in range(2, L.WINDOW_TABLE_ROW)]
    assert "Fetched (UTC)" not in labels and "Winds" in labels


def test_the_window_names_what_its_verdicts_are_judged_against(tmp_path, open_meteo, capsys):
    """The threshold, the range boundary, the surface-wind limit and the failure modes decide
    every hour's verdict: the sheet, the console and the page name each, with its input."""
    path = window_book(tmp_path, open_meteo, outside_threshold_pct=2.5, surface_wind_limit_mph=15.0)
    rc, out, err = cli("window", path, "--to", "2026-12-15T10:00Z", capsys=capsys)
    assert rc == 0, err
    facts = {"Threshold": "2.5 % of landings outside (outside_threshold_pct): GO where the whole 95 % interval of "
                          "P(outside) lies below it, NO-GO where it lies above",
             "Range boundary": "circle of 700 m radius around the pad (range_radius_m)",
             "Surface wind limit": "15 mph at the pad (surface_wind_limit_mph): no launch above it",
             "Failure modes": "none set (a blank chance is not given, never 0): P(outside) is of the nominal descent"}
    ws = read_book(path)[L.WINDOW_SHEET]
    on_sheet = {ws.cell(r, 1).value: ws.cell(r, 2).value for r in range(2, L.WINDOW_TABLE_ROW)}
    assert {k: on_sheet[k] for k in facts} == facts
    lines = out.splitlines()
    assert [line for line in lines[1:4]] == [f"{k:<18} {facts[k]}" for k in list(facts)[:3]]
    from driftsheet.outputs.figures import plt
    from driftsheet.outputs.window_page import window_figure
    o = run_window(path, end="2026-12-15T10:00Z", write=False)
    fig = window_figure(o.window, o.about, path.name)
    texts = [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text"))]
    plt.close(fig)
    footer = next(t for t in texts if t.startswith("Winds: "))
    assert all(f"{k}: {v}" in " ".join(footer.split()) for k, v in facts.items())
    assert {"threshold 2.5 %", "range radius 700 m", "safety-code limit 15 mph"} <= set(texts)


@pytest.mark.parametrize("rule", ["advisory", "cautious"])
def test_an_hour_flies_the_other_error_models_only_where_its_advice_may_follow_them(tmp_path, rule):
    """Under advice_rule advisory the hour's advice is the book's model's, and the others decide
    nothing and show nowhere on the window: they are not flown. Under cautious they are, and
    the most cautious decides, as in a run."""
    import shutil

    from helpers import ROOT, set_cell
    book = tmp_path / "lw.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    set_cell(book, "advice_rule", rule)
    o = run_window(book, end="2027-06-12T09:00Z", points=500, seed=1, write=False)
    for h in o.window.hours:
        models = [r.model.key for r in h.result.decision.risks]
        assert models == (["forecast"] if rule == "advisory" else ["forecast", "paper", "profile"])
        assert h.risk is h.result.decision.driver
        if rule == "cautious":
            assert h.risk.ci_high == max(r.ci_high for r in h.result.decision.risks)


def test_the_judged_facts_name_a_polygon_or_no_boundary():
    from driftsheet.commands.window import judged_facts
    d = paper_example()
    d.update(range_radius_m=None, range_polygon=((-500.0, -500.0), (500.0, -500.0), (0.0, 800.0)),
             p_main_fails_pct=2.0)
    facts = dict(judged_facts(Inputs.from_dict(d)))
    assert facts["Range boundary"] == "polygon of 3 vertices (range_polygon)"
    assert facts["Failure modes"] == "set: P(outside) is of all descents, weighted by their chances"
    d.update(range_polygon=())
    assert dict(judged_facts(Inputs.from_dict(d)))["Range boundary"] == (
        "none given (range_radius_m and range_polygon are blank: no P(outside), and no advice on the range)")


def test_a_two_day_window_page_ticks_its_hours_and_its_days_and_keeps_its_table_apart(tmp_path, open_meteo):
    """48 hours: the ticks fell every 4 hours as '16 Dec 20:00', twelve of them running into each
    other; the table's 36 rows at 6 pt overlapped and its '... and 12 more' ran into the footer;
    and without a boundary the empty P(outside) chart had a view of its own. The table cut at
    14 hours ('... and 35 more hours on the sheet'): the rest go on to page 2, every hour
    once, at the page's type size."""
    from driftsheet.outputs.figures import plt
    from driftsheet.outputs.style import MIN_TYPE_PT
    from driftsheet.outputs.window_page import TABLE_ROWS, window_figure, window_figures
    from helpers import overlapping_texts
    path = window_book(tmp_path, open_meteo, range_radius_m=None, points=200)
    fetch_winds(path, time=START, hours=48)
    o = run_window(path, write=False)
    assert len(o.window.hours) == 48
    fig = window_figure(o.window, o.about, "window.xlsx")
    try:
        assert overlapping_texts(fig) == []
        labels = [[t.get_text() for t in ax.get_xticklabels() if t.get_text()] for ax in fig.axes[:3]]
        assert labels[0] == labels[1] == labels[2] and len(labels[0]) <= 13
        assert "16 Dec" in labels[0] and all(len(x) == 5 for x in labels[0] if x[0].isdigit() and ":" in x)
        assert fig.axes[0].get_xlim() == fig.axes[2].get_xlim()
        assert fig.axes[2].get_xlabel() == "valid time (UTC), 15 Dec to 17 Dec 2026"
        table = [t.get_text() for t in fig.axes[3].texts]
        assert f"... the other {48 - TABLE_ROWS + 1} hours continue on page 2" in table
    finally:
        plt.close(fig)
    figs = window_figures(o.window, o.about, "window.xlsx")
    try:
        assert len(figs) == 2
        assert [t.get_text() for t in figs[0].texts if t.get_text().startswith("page ")] == ["page 1 of 2"]
        assert "page 2 of 2" in [t.get_text() for t in figs[1].texts]
        cells = [t for f in figs for t in (f.axes[3] if f is figs[0] else f.axes[0]).texts]
        times = [t.get_text().split()[0] for t in cells if t.get_text()[:4] == "2026"]
        assert times == [h.valid_time for h in o.window.hours]                 # every hour, once, in order
        assert {t.get_fontsize() for t in cells} == {MIN_TYPE_PT}
        assert [t.get_text() for t in figs[1].axes[0].texts][:8] == [t.get_text() for t in fig.axes[3].texts][:8]
        assert overlapping_texts(figs[1]) == []
    finally:
        for f in figs:
            plt.close(f)


def test_f214_rows_edited_by_hand_are_said_not_flown_by_the_window_or_the_limits_by_hour(tmp_path, open_meteo, capsys):
    """The window and the limits by hour fly the stored profiles: a hand edit of the F214
    rows (which a run flies, as typed) is said, not silently left out."""
    import json

    from driftsheet.workbook import layout as L
    from helpers import cli
    from test_forecast import TIME, book
    path = book(tmp_path, apogee_ft=5000)
    assert cli("wind", path, "--time", TIME, "--hours", 2, capsys=capsys)[0] == 0
    said = "the F214 rows differ from what the 'Forecast' sheet holds for " + TIME + " (edited by hand?): "
    commands = ((("window",), "the window flies"), (("limits", "--hours"), "the limits by hour fly"))
    for command, _ in commands:   # as fetched: nothing to say
        rc, out, err = cli(*command, path, "--points", 300, "--no-save", "--json", capsys=capsys)
        assert rc == 0 and not any(w.startswith(said) for w in json.loads(out)["warnings"]), err
    wb = openpyxl.load_workbook(path)
    r0, c0 = a1.span(L.F214_AREA.data_range())[:2]
    wb[L.MAIN_SHEET].cell(r0 + 1, c0 + 3).value = 55.0
    wb.save(path)
    for command, flies in commands:
        rc, out, err = cli(*command, path, "--points", 300, "--no-save", "--json", capsys=capsys)
        assert rc == 0, err
        assert said + flies + " each hour's stored profile, not the edited rows" in json.loads(out)["warnings"]
