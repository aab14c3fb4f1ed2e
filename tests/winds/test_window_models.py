"""The launch window's figures from one model each hour, and a best hour only when it is GO
(issue 18, items 13 and 14)."""
import json

import pytest


from driftsheet import simulate
from driftsheet.model.window import Hour, window
from driftsheet.commands.window import plan_hours, run_window
from driftsheet.workbook import layout as L
from driftsheet.workbook.forecast_sheets import read_stored
from driftsheet.workbook.reader import read_book_inputs
from driftsheet.model.inputs import Inputs

from helpers import ROOT, cli

SAMPLE = ROOT / "samples" / "launch-window.xlsx"


def test_every_figure_of_an_hour_is_a_single_run_under_the_model_it_names(tmp_path):
    o = run_window(SAMPLE, points=3000, write=False)
    inp = Inputs.from_dict(read_book_inputs(SAMPLE, SAMPLE.read_bytes()).values).replace(seed=o.seed)
    stored = read_stored(SAMPLE, SAMPLE.read_bytes(), L.FORECAST_SHEET)
    planned = {p.hour: p for p in plan_hours(inp.replace(points=3000), stored, None, stored.times, L.F214_AREA.rows)}
    models = set()
    for h in o.window.hours:
        risk = h.risk
        models.add(risk.model.key)
        as_book = {"forecast": dict(error_model="forecast"), "paper": dict(error_model="paper", correlation_ft=0.0),
                   "profile": dict(error_model="paper", correlation_ft="profile")}[risk.model.key]
        alone = simulate(planned[h.valid_time].inputs.replace(**as_book), compare_models=False)
        # the touchdown is the mean pass; the radius and P(outside) are that model's own run
        assert h.touchdown_range_m == alone.rso.touchdown_range_m
        assert h.radius_997_m == alone.rso.radii[0.997], h.valid_time
        assert (risk.p, risk.ci_low, risk.ci_high) == (alone.combined.p, alone.combined.ci_low, alone.combined.ci_high)
        assert h.model == risk.model.short
    assert models == {"forecast"}   # the sample's book names no model: the default, forecast, decides


def test_the_table_names_the_model_of_each_row(tmp_path, capsys):
    rc, out, err = cli("window", SAMPLE, "--points", 2000, "-o", tmp_path / "w.xlsx", capsys=capsys)
    assert rc == 0, err
    head, *rows = [line for line in out.splitlines() if line.startswith(("Valid", "2027"))]
    assert "model" in head
    assert len(rows) == 12 and all(" forecast " in line for line in rows)
    import openpyxl
    ws = openpyxl.load_workbook(tmp_path / "w.xlsx")[L.WINDOW_SHEET]
    header = [c.value for c in ws[L.WINDOW_TABLE_ROW]]
    assert "99.7 % radius (model)" in header and "P(outside) (model)" in header and "Model" in header


def fake_hour(t, verdict, wind_ok=True, p_high=0.5, radius=900.0):
    """An hour with a result whose verdict and wind are as given (for the ranking alone)."""
    from types import SimpleNamespace as NS
    from driftsheet.model.decision import ErrorModel
    from driftsheet.model.surface import SurfaceWind
    risk = NS(p=p_high / 2, ci_low=0.0, ci_high=p_high, model=ErrorModel("paper", 0.0, False), radius_997_m=radius,
              combined=False)
    surface = SurfaceWind(None if wind_ok is None else 10.0 if wind_ok else 30.0, 90.0, "test")
    res = NS(decision=NS(driver=risk), verdict=verdict, surface=surface, wind_over_limit=wind_ok is False,
             surface_wind_mph=surface.mph, inputs=NS(surface_wind_limit_mph=20.0, energy_threshold_j=20.0),
             rso=NS(touchdown_range_m=700.0, touchdown_bearing_deg=45.0, radii={0.997: radius}), model="paper",
             touchdown=NS(landing_energy_j=70.0), advice=f"Advice: {verdict}", points=1000, seed=1,
             wind_source=NS(to_dict=lambda: {}), p_places=2)
    return Hour(t, res)


def test_no_best_hour_when_no_hour_is_go():
    w = window([fake_hour("2027-06-12T08:00Z", "no-go", p_high=0.9),
                fake_hour("2027-06-12T09:00Z", "undecided", p_high=0.2)])
    assert w.best is None and w.least_bad.valid_time == "2027-06-12T09:00Z"
    assert w.why.startswith("no hour is GO. The least bad is 2027-06-12T09:00Z: undecided")
    d = w.to_dict()
    assert d["best_hour"] is None and d["least_bad_hour"] == "2027-06-12T09:00Z"
    assert not any(h["best"] for h in d["window"])


def test_every_hour_over_the_wind_limit_is_said_so_not_least_wind_risk():
    w = window([fake_hour("2027-06-12T08:00Z", "no-go", wind_ok=False),
                fake_hour("2027-06-12T09:00Z", "go", wind_ok=False, p_high=0.001)])
    assert w.best is None
    assert "every hour is over the 20 mph surface-wind limit" in w.why and "least wind risk" not in w.why


@pytest.mark.parametrize("verdict", ["go", "undecided"])
def test_hours_that_share_the_bound_are_told_apart_by_the_radius_and_the_line_says_so(verdict):
    """Three hours with one upper bound (as under an ensemble's few members): the smallest 99.7 %
    radius chooses, best or least bad, and the reason says the bound alone did not."""
    hours = [fake_hour(f"2027-06-12T0{h}:00Z", verdict, p_high=0.2588, radius=r)
             for h, r in ((7, 1260.0), (8, 1152.0), (9, 1356.0))]
    w = window(hours + [fake_hour("2027-06-12T06:00Z", verdict, p_high=0.3, radius=800.0)])
    chosen = w.best if verdict == "go" else w.least_bad
    assert chosen.valid_time == "2027-06-12T08:00Z"
    assert "; 3 hours share that bound, and this one has the smallest 99.7 % radius." in w.why
    alone = window(hours[1:2] + [fake_hour("2027-06-12T06:00Z", verdict, p_high=0.3, radius=800.0)])
    assert "share that bound" not in alone.why


def test_an_hour_go_on_its_landings_with_no_surface_wind_known_is_never_a_plain_go():
    """Review of issue 36: hours whose surface wind is not known (their lowest wind row far
    above the site) were "GO" in the table beside a wind of "?", and the window said "no hour
    is GO. The least bad is 12:00Z: GO". Such an hour is GO on its landings only, in every
    table and in the reason; an hour whose wind was checked is a plain GO."""
    from driftsheet.outputs.window_page import hours_table
    blind = fake_hour("2027-06-12T12:00Z", "go", wind_ok=None, p_high=0.0019)
    w = window([fake_hour("2027-06-12T11:00Z", "go", wind_ok=None, p_high=0.0031), blind])
    assert w.best is None and w.least_bad is blind
    assert w.why.startswith("no hour is GO. The least bad is 2027-06-12T12:00Z: GO on its landings only (no surface "
                            "wind known, so the surface-wind limit was not checked), with the lowest upper bound")
    assert blind.verdict_text == "GO (wind ?)" and fake_hour("2027-06-12T12:00Z", "go").verdict_text == "GO"
    assert [row[-1] for row in hours_table(w).rows] == ["GO (wind ?)", "GO (wind ?)"]
    assert blind.colour == "undecided" and fake_hour("2027-06-12T12:00Z", "go").colour == "go"   # the banner's


def test_a_go_hour_is_best():
    w = window([fake_hour("2027-06-12T08:00Z", "no-go"), fake_hour("2027-06-12T09:00Z", "go", p_high=0.004)])
    assert w.best.valid_time == "2027-06-12T09:00Z" and w.least_bad is None
    assert json.loads(json.dumps(w.to_dict()))["best_hour"] == "2027-06-12T09:00Z"
    # one GO hour is the only one, not "the lowest ... of the 1 GO hour"
    assert w.why.startswith("GO, the only GO hour: the upper bound of its P(outside) is 0.40 % (")
    two = window([fake_hour("2027-06-12T08:00Z", "go", p_high=0.006), fake_hour("2027-06-12T09:00Z", "go", p_high=0.004)])
    assert two.why.startswith("GO, with the lowest upper bound of P(outside), 0.40 % (") and "of the 2 GO hours" in two.why


def test_the_window_charts_tick_on_whole_hours_and_never_run_past_100_percent(tmp_path, capsys):
    """Issue 21, item 9: the native charts' x axis from the first hour to the last, a tick
    every hour; P(outside) zoomed to its highest interval, never above 100 %."""
    import re
    import zipfile

    from driftsheet.workbook.window_sheet import excel_time
    out = tmp_path / "w.xlsx"
    rc, _, err = cli("window", SAMPLE, "--points", 1000, "-q", "-o", out, capsys=capsys)
    assert rc == 0, err
    with zipfile.ZipFile(out) as z:
        charts = [z.read(n).decode() for n in sorted(z.namelist()) if n.startswith("xl/charts/chart")]
    p_chart = next(c for c in charts if "P(landing outside the range) by hour" in c)
    x_axis, y_axis = re.findall(r"<c:valAx>.*?</c:valAx>", p_chart)
    assert re.search(r'<c:majorUnit val="0.04166666', x_axis)
    lo, hi = (float(v) for v in re.findall(r'<c:(?:min|max) val="([0-9.]+)"', x_axis)[::-1])
    assert lo == pytest.approx(excel_time("2027-06-12T08:00Z")) and hi == pytest.approx(excel_time("2027-06-12T19:00Z"))
    y_max = float(re.search(r'<c:max val="([0-9.]+)"', y_axis).group(1))
    assert 0.9 < y_max <= 1.0   # the sample's worst hour is near 100 %


def test_the_hours_warnings_are_said_once_naming_the_hours_that_give_them():
    """A warning every hour gives is said once as it is; one only some hours give names them."""
    from types import SimpleNamespace

    from driftsheet.model.window import Hour
    from driftsheet.commands.window import hour_warnings

    def hour(t, *warnings):
        return Hour(t, SimpleNamespace(warnings=list(warnings)))
    hours = [hour("2027-06-12T08:00Z", "top of the winds", "gusty"), hour("2027-06-12T09:00Z", "top of the winds"),
             Hour("2027-06-12T10:00Z", missing="no profile"), hour("2027-06-12T11:00Z", "top of the winds", "gusty")]
    assert hour_warnings(hours) == ["top of the winds", "2027-06-12T08:00Z, 2027-06-12T11:00Z: gusty"]


def test_the_forecast_age_is_said_to_change_nothing_under_a_model_that_has_no_age():
    """The window's and the limits' 'Forecast age' fact: the forecast model's σ deep grows with
    it; the ensemble's members and the paper's model do not use it, and the fact says so."""
    from driftsheet import Inputs
    from driftsheet.model.inputs import paper_example
    from driftsheet.commands.window import age_at_launch, unused_age
    inp = Inputs.from_dict(paper_example())
    assert age_at_launch(inp) + unused_age("forecast") == "6 h at launch (forecast_age_h)"
    assert unused_age("ensemble") == "; only the forecast model's figures use it (the ensemble's members carry the deep error)"
    assert unused_age("paper") == "; only the forecast model's figures use it (the paper's model has no age)"
