"""How high it may fly today, and where the pad should go (issue 22)."""
import numpy as np
import pytest

from driftsheet.xlsx import a1
from driftsheet import Inputs, simulate
from driftsheet.model.limits import apogee_limit, at_apogee, best_pad, pad_risk, risk_of
from driftsheet.model.rso import Boundary
from driftsheet.model.inputs import paper_example
from driftsheet.model.rso import verdict_of


def flight(**kw):
    """A dual-deploy flight in a steady 15 kt westerly, inside a 1,500 m circle."""
    d = paper_example()
    d.update(f214_input=[[30, 270, 0, 15], [10, 270, 0, 15], [0, 270, 0, 15]], main_ft=800.0, drogue_diameter_in=24.0,
             range_radius_m=1500.0, points=4000, seed=3, surface_wind_limit_mph=25.0)
    d.update(kw)
    return Inputs.from_dict(d)


def fly(i):
    return simulate(i, compare_models=False, keep_passes=True)


def test_the_limit_is_go_and_one_step_above_it_is_not():
    """Direct runs (as the paper's models fly their limits): every step, every change bisected."""
    inp = flight(points=2000)
    lim = apogee_limit(inp, fly, 29_000.0, step_ft=2000.0)
    assert lim.limit_ft is not None and lim.nogo_ft is not None and lim.limit_ft % 100 == 0
    trials = {t.apogee_ft: t for t in lim.trials}
    a = trials[lim.limit_ft]
    # a direct run at A (same seed, the passes the trial needed) is GO ...
    r = fly(at_apogee(inp, lim.limit_ft).replace(points=a.points))
    p, lo, hi, _ = risk_of(r)
    assert (p, lo, hi) == (a.p, a.ci_low, a.ci_high) and verdict_of(lo, hi, 0.01) == "go" and hi < 0.01
    # ... and one resolution step above it is not
    above = trials.get(lim.limit_ft + 100.0)
    assert above is not None and above.verdict != "go"
    assert lim.nogo_ft <= lim.limit_ft + 100.0 or lim.undecided


def test_an_apogee_above_the_winds_is_not_tried():
    inp = flight(range_radius_m=50_000.0)
    lim = apogee_limit(inp, fly, 3_000.0, step_ft=1000.0)
    assert lim.nogo_ft is None and "(the winds stop at 3,000 ft AGL: no higher apogee was tried)" in lim.describe()
    assert max(t.apogee_ft for t in lim.trials) == 3000.0 and lim.limit_ft == 3000.0


def test_a_calm_day_allows_a_higher_apogee_than_a_windy_one():
    calm, _ = swept(flight(f214_input=[[30, 270, 0, 6], [0, 270, 0, 6]]), 29_000.0)
    windy, _ = swept(flight(f214_input=[[30, 270, 0, 25], [0, 270, 0, 25]]), 29_000.0)
    assert calm.limit_ft > windy.limit_ft


def test_a_motor_ejection_flight_keeps_its_main_at_apogee():
    inp = flight(main_ft=3000.0, apogee_ft=3000.0)
    assert at_apogee(inp, 5000.0).main_ft == 5000.0
    assert at_apogee(flight(), 5000.0).main_ft == 800.0
    # a trial below the main's height opens it at apogee, as the altimeter would: no warning
    low = at_apogee(flight(), 500.0)
    assert (low.main_ft, low.motor_ejection) == (500.0, True)
    assert not [w for w in fly(low).warnings if "motor ejection" in w]


def test_the_best_pad_is_a_direct_run_with_the_pad_moved_there():
    # the wind carries the landings east, out of a square range: the best pad is upwind
    square = [[-1500, -1500], [1500, -1500], [1500, 1500], [-1500, 1500]]
    inp = flight(range_radius_m=None, range_polygon=square, apogee_ft=10_000.0, points=20_000)
    r = fly(inp)
    best = best_pad(r, Boundary("radius", radius_m=800.0))
    assert best.east_m < -100 and best.p < best.here_p
    # a direct run with the pad moved: the range's vertices are metres from the pad, so they move the other way
    moved = inp.replace(range_polygon=[[e - best.east_m, n - best.north_m] for e, n in square])
    direct = fly(moved)
    p, lo, hi, _ = risk_of(direct)
    assert p == pytest.approx(best.p, abs=1e-12) and hi == pytest.approx(best.ci_high, abs=1e-12)
    # no point of a grid over the launch area is better by more than the Monte-Carlo error
    se = np.sqrt(max(best.p * (1 - best.p), 1e-6) / r.points)
    for e in np.linspace(-800, 800, 9):
        for n in np.linspace(-800, 800, 9):
            if e * e + n * n <= 800.0 ** 2:
                assert risk_of(r, e, n)[0] >= best.p - 3 * se


def test_limits_on_the_launch_window_sample_by_hour(tmp_path, capsys):
    """The sample's calm midday allows a higher apogee than its windy morning; the 19Z hour's
    surface wind is over the limit at any apogee; the Limits sheet holds the JSON's numbers."""
    import json

    import openpyxl

    from driftsheet.workbook import layout as L
    from helpers import ROOT, cli
    out = tmp_path / "limits.xlsx"
    rc, stdout, err = cli("limits", ROOT / "samples" / "launch-window.xlsx", "--from", "2027-06-12T08:00Z", "--to",
                          "2027-06-12T12:00Z", "--points", 4000, "--area-radius", 400, "-o", out, "--json",
                          capsys=capsys)
    assert rc == 0, err
    d = json.loads(stdout)
    by = {x["valid_time"]: x for x in d["limits"]}
    assert by["2027-06-12T12:00Z"]["limit_ft"] > by["2027-06-12T08:00Z"]["limit_ft"]
    assert d["best_pad"]["p"] <= d["best_pad"]["here_p"] and d["best_pad_limit"]["limit_ft"] is not None
    ws = openpyxl.load_workbook(out)[L.LIMITS_SHEET]
    from driftsheet.workbook.limits_sheet import TABLE_ROW
    got = [ws.cell(TABLE_ROW + 2 + i, 2).value for i in range(len(d["limits"]))]
    assert got == [x["limit_ft"] for x in d["limits"]]
    # the limit-by-hour chart ticks on whole hours, from the first hour to the last
    import re
    import zipfile
    from driftsheet.workbook.window_sheet import excel_time
    with zipfile.ZipFile(out) as z:
        charts = [z.read(n).decode() for n in z.namelist() if n.startswith("xl/charts/chart")]
    hourly = next(c for c in charts if "Apogee limit by hour" in c)
    x_axis = hourly[:hourly.index("</c:valAx>")]
    val = {k: float(v) for k, v in re.findall(r'<c:(min|max|majorUnit) val="([^"]*)"/>', x_axis)}
    # an hour's tick before the first hour and after the last: both inside the axis
    assert val == pytest.approx(dict(min=excel_time("2027-06-12T07:00Z"), max=excel_time("2027-06-12T13:00Z"),
                                     majorUnit=1 / 24), abs=1e-9)
    assert ws.column_dimensions["D"].width >= 15               # "Undecided from" shows whole
    rc, stdout, err = cli("limits", ROOT / "samples" / "launch-window.xlsx", "--from", "2027-06-12T19:00Z",
                          "--points", 2000, "-o", tmp_path / "l19.xlsx", capsys=capsys)
    assert rc == 0 and "is over the 20 mph limit: NO-GO at any apogee" in stdout


def test_the_maps_draw_the_launch_area_and_the_best_pad(tmp_path, capsys):
    import json

    from driftsheet.model.geo import to_latlon
    from helpers import ROOT, cli
    gj, km = tmp_path / "limits.geojson", tmp_path / "limits.kml"
    rc, out, err = cli("limits", ROOT / "samples" / "launch-window.xlsx", "--points", 4000, "--area-radius", 400,
                       "-o", tmp_path / "l.xlsx", "--geojson", gj, "--kml", km, "--json", capsys=capsys)
    assert rc == 0, err
    best = json.loads(out)["best_pad"]
    feats = {f["properties"]["kind"]: f for f in json.loads(gj.read_text())["features"]}
    lat, lon = to_latlon(53.0, -1.0, [best["east_m"]], [best["north_m"]])
    assert feats["best_pad"]["geometry"]["coordinates"] == pytest.approx([float(lon[0]), float(lat[0])], abs=1e-7)
    assert feats["launch_area"]["geometry"]["type"] == "Polygon"
    # the map names the figures as the console does: the model, and today's pad
    assert feats["best_pad"]["properties"]["name"] == (
        f"Best pad: P(outside) {100 * best['p']:.2f} % ({100 * best['ci_low']:.2f} % to {100 * best['ci_high']:.2f} %) "
        f"under the {best['model']} model, against {100 * best['here_p']:.2f} % at today's pad")
    assert "<styleUrl>#best_pad</styleUrl>" in km.read_text() and "Launch area (circle of 400 m radius around the pad)" in km.read_text()
    # issue 39: on the Limits sheet the best pad is in rows of its own (in one cell of 700
    # characters it printed cut, "Limit at the best pad: GO up to 8"), each value wrapped in one
    # cell merged across the tables' width, its row tall enough (tests/workbook/test_libreoffice.py
    # prints it)
    from driftsheet.workbook import layout as L
    from driftsheet.workbook.limits_sheet import FACT_SPAN
    import openpyxl
    ws = openpyxl.load_workbook(tmp_path / "l.xlsx")[L.LIMITS_SHEET]   # styles and merges
    facts = {ws.cell(r, 1).value: r for r in range(2, 25) if ws.cell(r, 1).value}
    rows = [facts[k] for k in ("Best pad", "  latitude, longitude", "  judged by", "  P(outside)",
                               "Limit at the best pad")]
    assert rows == sorted(rows) and len(set(rows)) == 5
    assert f"{100 * best['p']:.2f} %" in ws.cell(facts["  P(outside)"], 2).value
    assert f"{100 * best['here_p']:.2f} % at today's pad" in ws.cell(facts["  P(outside)"], 2).value
    assert all(len(ws.cell(r, 2).value) < 200 for r in rows)
    merged = {str(m) for m in ws.merged_cells.ranges}
    room = sum(ws.column_dimensions[a1.column_letters(c)].width for c in range(2, 2 + FACT_SPAN))
    for r in facts.values():   # Calibri's characters average under 0.9 of a digit's width
        value = str(ws.cell(r, 2).value)
        assert ws.cell(r, 2).alignment.wrap_text and f"B{r}:{a1.ref(r, 1 + FACT_SPAN)}" in merged, (r, value)
        assert (ws.row_dimensions[r].height or 15.0) >= 15.0 * -(-0.9 * len(value) // room), (r, value)
    # the same file twice is refused before anything runs
    rc, out, err = cli("limits", ROOT / "samples" / "launch-window.xlsx", "-o", tmp_path / "m.xlsx", "--kml",
                       tmp_path / "m.xlsx", capsys=capsys)
    assert rc == 1 and not (tmp_path / "m.xlsx").exists()


def test_a_polygon_launch_area_keeps_the_best_pad_inside_it():
    """A launch area east of today's pad (which stands outside it): the best pad is the area's
    best point, inside it, and equals a direct run with the pad moved there."""
    square = [[-1500, -1500], [1500, -1500], [1500, 1500], [-1500, 1500]]
    inp = flight(range_radius_m=None, range_polygon=square, apogee_ft=10_000.0, points=20_000)
    r = fly(inp)
    strip = Boundary("polygon", polygon_m=np.array([[100.0, -300.0], [600.0, -300.0], [600.0, 300.0],
                                                    [100.0, 300.0]]))
    best = best_pad(r, strip)
    assert not best.here_in_area and strip.inside(np.array([best.east_m]), np.array([best.north_m]))[0]
    moved = inp.replace(range_polygon=[[e - best.east_m, n - best.north_m] for e, n in square])
    assert risk_of(fly(moved))[0] == pytest.approx(best.p, abs=1e-12)
    for e in np.linspace(100, 600, 11):    # no pad of the strip (a brute-force grid, edges included) judges better
        for n in np.linspace(-300, 300, 13):
            rk = risk_of(r, e, n)
            assert (best.ci_high, best.p) <= (rk.ci_high, rk.p)
    # the wind carries the landings east: the best of an eastern strip is its western edge
    assert best.east_m < 200


def test_a_launch_area_no_pad_fits_in_is_an_input_error_naming_the_table():
    from driftsheet.errors import InputError
    r = fly(flight(points=2000))
    line = Boundary("polygon", polygon_m=np.array([[0.0, 0.0], [100.0, 0.0], [200.0, 0.0]]))   # no area at all
    with pytest.raises(InputError) as e:
        best_pad(r, line)
    assert e.value.key == "launch_area_polygon" and "has no area: its vertices lie on a line" in e.value.problem
    # an area wholly outside the range boundary holds no pad inside it: the line says so
    far = Boundary("polygon", polygon_m=np.array([[5000.0, 0.0], [5100.0, 0.0], [5100.0, 100.0], [5000.0, 100.0]]))
    with pytest.raises(InputError) as e:
        best_pad(r, far)
    assert "lies wholly outside the range boundary (circle of 1,500 m radius around the pad)" in e.value.problem


def _banded(undecided_from: float, nogo_from: float):
    """A stand-in flight whose trials are GO below ``undecided_from``, undecided up to
    ``nogo_from`` (the interval straddles 1 % at any passes) and NO-GO from there."""
    from types import SimpleNamespace

    def fly(i):
        return SimpleNamespace(apogee_ft=i.apogee_ft, points=i.points, decision=None)

    def risk(r):
        if r.apogee_ft < undecided_from:
            return 0.001, 0.0005, 0.002
        if r.apogee_ft < nogo_from:   # P on the threshold: the interval narrows as 1/√passes, and straddles it
            half = 0.002 * (4000 / r.points) ** 0.5
            return 0.01, 0.01 - half, 0.01 + half
        return 0.05, 0.04, 0.06
    return fly, risk


@pytest.mark.parametrize("band, limit, undecided, nogo", [
    ((8_650, 8_850), 8_600, (8_700, 8_800), 8_900),       # the first step above the limit is NO-GO (9,000)
    ((10_950, 11_250), 10_900, (11_000, 11_200), 11_300),  # the first step above it is undecided (11,000)
])
def test_an_undecided_trial_does_not_hide_the_apogees_above_it(band, limit, undecided, nogo):
    """The limit lies between the highest GO and the highest apogee below the first NO-GO, both
    to the 100 ft resolution: the apogees above an undecided trial are tried, not assumed."""
    fly, risk = _banded(*band)
    lim = apogee_limit(flight(), fly, 29_000.0, risk=risk)
    assert (lim.limit_ft, lim.undecided, lim.nogo_ft) == (limit, undecided, nogo)
    verdict = {t.apogee_ft: t.verdict for t in lim.trials}
    assert (verdict[limit], verdict[limit + 100], verdict[nogo - 100], verdict[nogo]) == (
        "go", "undecided", "undecided", "no-go")
    assert lim.describe() == (f"GO up to {limit:,} ft AGL; undecided from {undecided[0]:,} to {undecided[1]:,} ft "
                              f"(the interval straddles the threshold even at 16× the passes), so the limit lies "
                              f"between {limit:,} and {undecided[1]:,} ft; NO-GO from {nogo:,} ft")


def test_the_limits_say_whose_winds_and_which_error_model_at_its_age(tmp_path, capsys):
    """Without --hours the limit flies the F214 Input: the console names its winds (the
    sample's first stored hour), and the forecast model with its σ deep at the book's age,
    σ deep + growth × age, worked out here from the book's inputs."""
    import json
    from types import SimpleNamespace

    from helpers import ROOT, cli
    book = ROOT / "samples" / "launch-window.xlsx"
    rc, out, err = cli(book, "--points", 100, "--no-save", "--json", capsys=capsys)
    inp = SimpleNamespace(**json.loads(out)["inputs"])
    rc, out, err = cli("limits", book, "--points", 2000, "-o", tmp_path / "l.xlsx", capsys=capsys)
    assert rc == 0, err
    lines = out.splitlines()
    deep = inp.sigma_deep_ms + inp.sigma_growth_ms_per_h * inp.forecast_age_h
    assert lines[1] == "Winds              CSV table, valid 2027-06-12T08:00Z"
    assert lines[2].startswith(f"Error model        forecast error (RMS vector σ deep {deep:.2f} m/s, σ local "
                               f"{inp.sigma_local_ms:.2f} m/s")
    assert lines[3] == f"Forecast age       {inp.forecast_age_h:g} h at launch (forecast_age_h)"
    assert lines[4].startswith("Threshold          1 % of landings outside (outside_threshold_pct): GO where the "
                               "whole 95 % interval of P(outside) lies below it")
    assert lines[5] == "Range boundary     circle of 2,000 m radius around the pad (range_radius_m)"
    assert lines[6] == ("Search             every 100 ft (and every 500 ft step) up to the top of the winds, flown "
                        "at once from the same draws")
    assert lines[7].startswith("the book's winds   GO up to ")
    # the JSON carries the same facts
    rc, out, err = cli("limits", book, "--points", 2000, "--no-save", "--json", capsys=capsys)
    about = json.loads(out)["about"]
    assert (about["Winds"], about["Forecast age"]) == ("CSV table, valid 2027-06-12T08:00Z",
                                                       f"{inp.forecast_age_h:g} h at launch (forecast_age_h)")
    assert about["Error model"] == lines[2].split(None, 2)[2]


def test_a_flight_not_go_at_any_apogee_says_the_lowest_it_tried():
    """Undecided everywhere (as under a small ensemble): the search bisects below its first
    step, and the line names the lowest apogee tried, not the first."""
    fly, risk = _banded(0.0, 1e9)
    lim = apogee_limit(flight(), fly, 5_000.0, risk=risk)
    lowest = min(t.apogee_ft for t in lim.trials)
    assert lowest == 100.0 and lim.limit_ft is None
    assert lim.describe().startswith("undecided from 100 to 5,000 ft AGL (the interval straddles")
    assert max(t.apogee_ft for t in lim.trials) == 5_000.0      # the top of the winds is tried too


def _ensemble():
    from driftsheet.model.profiles import Ensemble
    from driftsheet.model.rules import F214_TABLE
    members = tuple(F214_TABLE.convert("ensemble", [[30, 270 + k, 0, 15 + k], [0, 270 + k, 0, 15 + k]])
                    for k in (-6, -4, -2, 0, 2, 4, 6, 8))
    return Ensemble("test_ens", "2026-12-14T12:00Z", members)


@pytest.mark.parametrize("case", ["cautious", "ensemble"])
def test_every_pad_is_judged_as_the_run_judges_its_own(case):
    """A moved pad's figure is a direct run with the pad moved there, under the same rule: the
    most cautious model under advice_rule cautious (with failure modes), the members' fitted
    interval under the ensemble. Today's pad was judged by the deciding model and the moved
    ones by the book's model alone, with Wilson intervals a small ensemble cannot support."""
    square = [[-1500, -1500], [1500, -1500], [1500, 1500], [-1500, 1500]]
    kw = dict(range_radius_m=None, range_polygon=square, apogee_ft=10_000.0, points=4000)
    if case == "cautious":
        inp, ens = flight(**kw, advice_rule="cautious", p_main_fails_pct=5.0), None
    else:
        inp, ens = flight(**kw, error_model="ensemble"), _ensemble()

    def run(i):
        return simulate(i, ensemble=ens, compare_models=case == "cautious", keep_passes=True)
    r = run(inp)
    # unmoved, the pads' judge is the run's own advice
    here = pad_risk(r)
    assert (here.p, here.ci_low, here.ci_high, here.model) == (r.decision.driver.p, r.decision.driver.ci_low,
                                                                r.decision.driver.ci_high, r.decision.driver.model)
    for e, n in ((-400.0, 0.0), (-700.0, 250.0)):
        moved = run(inp.replace(range_polygon=[[x - e, y - n] for x, y in square]))
        got, want = risk_of(r, e, n), moved.decision.driver
        assert got[:3] == pytest.approx((want.p, want.ci_low, want.ci_high), abs=1e-12)
        assert got.model == want.model.short
    best = best_pad(r, Boundary("radius", radius_m=800.0))
    moved = run(inp.replace(range_polygon=[[x - best.east_m, y - best.north_m] for x, y in square]))
    assert (best.p, best.ci_high) == pytest.approx((moved.decision.driver.p, moved.decision.driver.ci_high), abs=1e-12)
    assert best.model == moved.decision.driver.model.short and best.here_model == r.decision.driver.model.short
    # the search's bounds hold under both rules: no pad of a coarse brute-force grid judges better
    grid = [risk_of(r, e, n) for e in np.arange(-800.0, 801.0, 200.0) for n in np.arange(-800.0, 801.0, 200.0)
            if math.hypot(e, n) <= 800.0]
    assert (best.ci_high, best.p) <= min((g.ci_high, g.p) for g in grid)
    if case == "ensemble":   # 8 members' sampling uncertainty widens every pad's interval far past the passes' own
        from driftsheet.model.rso import wilson_interval
        lo, hi = wilson_interval(round(best.p * 4000), 4000)
        assert best.ci_high - best.ci_low > 5 * (hi - lo)


def test_a_pad_no_move_betters_is_said_to_stay():
    """P(outside) is 0 % wherever the pad stands in a 50 km range: the tie goes to the pad that
    puts the landings' mean deepest inside the range. With the launch area all downwind of
    today's pad (and across), every move brings the landings nearer the edge: today's pad stays."""
    import numpy as np
    r = fly(flight(range_radius_m=50_000.0, points=2000))
    me, mn = r.scatter.mean_east_m + r.rso.offset_e, r.scatter.mean_north_m + r.rso.offset_n
    d = np.array([me, mn]) / np.hypot(me, mn)
    across = np.array([-d[1], d[0]])
    area = Boundary("polygon", polygon_m=np.array([[0.0, 0.0], 300 * d, 300 * (d + across), 300 * across]))
    best = best_pad(r, area)
    assert best.stays and (best.east_m, best.north_m) == (0.0, 0.0)
    assert best.clearance_m == pytest.approx(50_000.0 - np.hypot(me, mn), abs=1e-6)
    assert best.describe() == (f"today's pad itself: no pad in the launch area (polygon of 4 vertices) inside the "
                               f"range boundary has a lower P(outside), nor as low a one with its landings deeper "
                               f"inside the range, at the book's apogee, 24,000 ft AGL, in the book's winds (searched "
                               f"to {best.spacing_m:,.0f} m); P(outside) 0.00 % (0.00 % to {100 * best.ci_high:.2f} %) "
                               f"under the forecast model; the landings' mean lies {best.clearance_m:,.0f} m inside the "
                               f"range boundary")


def test_with_p_outside_tied_the_best_pad_is_the_one_with_the_most_margin():
    """In a circle of 300 m round the pad the most margin is 300 m straight upwind: the
    landings' mean lies 300 m deeper inside a circular range centred on the pad (its
    clearance is the radius less the mean's distance from the pad), to within the search's
    fine grid."""
    import numpy as np
    r = fly(flight(range_radius_m=50_000.0, points=2000))
    best = best_pad(r, Boundary("radius", radius_m=300.0))
    assert not best.stays and best.tied and best.p == best.here_p == 0.0
    gain = best.clearance_m - best.here_clearance_m
    assert 300.0 - 2 * best.spacing_m <= gain <= 300.0 + 1e-6
    me, mn = r.scatter.mean_east_m + r.rso.offset_e, r.scatter.mean_north_m + r.rso.offset_n
    cos = -(best.east_m * me + best.north_m * mn) / (np.hypot(best.east_m, best.north_m) * np.hypot(me, mn))
    assert cos > 0.99                                      # against the drift
    assert ", as at today's pad; the landings' mean lies " in best.describe()
    assert f"against {best.here_clearance_m:,.0f} m from today's pad" in best.describe()
    # with failure modes set, the mean is the nominal descent's landings' (P(outside) is of all descents)
    modes = best_pad(fly(flight(range_radius_m=50_000.0, points=2000, p_main_fails_pct=1.0)),
                     Boundary("radius", radius_m=300.0))
    assert modes.nominal and "; the nominal descent's landings' mean lies " in modes.describe()
    assert not best.nominal


def test_a_surface_wind_over_the_limit_rules_the_hour_out_and_no_pad_is_searched_in_it(tmp_path, capsys):
    """Issue 36: at 19Z the sample's surface wind is over the limit: NO-GO at any apogee, shown
    as ruled out (no empty trials table, no chart of no trials), and no best pad is searched
    in an hour that no pad can fly; the banner, judged at the book's apogee, is NO-GO."""
    import json

    from driftsheet.workbook import layout as L
    from driftsheet.workbook.limits_sheet import HOUR_HEADER, TABLE_ROW
    from helpers import ROOT, cli
    out_book = tmp_path / "l19.xlsx"
    rc, out, err = cli("limits", ROOT / "samples" / "launch-window.xlsx", "--from", "2027-06-12T19:00Z",
                       "--area-radius", 500, "--points", 2000, "-o", out_book, "--json", capsys=capsys)
    assert rc == 0, err
    d = json.loads(out)
    assert d["best_pad"] is None and d["best_pad_limit"] is None
    assert any("every hour is over the surface-wind limit: no pad of the launch area is GO" in w for w in d["warnings"])
    assert d["limits"][0]["trials"] == [] and d["limits"][0]["stopped"].endswith("NO-GO at any apogee")
    assert d["about"]["Verdict"] == "At the book's apogee, 10,000 ft AGL: NO-GO by the surface-wind limit, at any apogee"
    # one hour, no trial: no "each later hour", and no blank error model
    assert d["about"]["Winds"] == "CSV table, valid 2027-06-12T19:00Z"
    assert d["about"]["Error model"] == "none: no trial was flown (the surface wind is over the limit in every hour)"
    from helpers import read_book
    ws = read_book(out_book)[L.LIMITS_SHEET]
    row = {h: ws.cell(TABLE_ROW + 2, i + 1).value for i, h in enumerate(HOUR_HEADER)}
    assert row["Book's apogee"] == "NO-GO" and row["Note"].startswith("ruled out: surface wind 20.6 mph")
    title = ws.cell(TABLE_ROW + 2 + 1 + 1, 1).value
    assert title == "No trial: the surface wind rules out any apogee"
    import zipfile
    with zipfile.ZipFile(out_book) as z:
        charts = [z.read(n).decode() for n in z.namelist() if n.startswith("xl/charts/chart")]
    assert not any("P(outside) against apogee" in c for c in charts)


def test_an_undecided_trial_reports_the_passes_it_flew_and_stops_when_passes_do_not_help():
    """An undecided trial said it had flown 32× the book's passes after flying 16×; and one whose
    interval passes cannot narrow (an ensemble members' sampling bounds it) was flown at 16× for nothing."""
    from types import SimpleNamespace

    from driftsheet.model.limits import MAX_MULTIPLE, trial
    flown = []

    def fly(i):
        flown.append(i.points)
        return SimpleNamespace(apogee_ft=i.apogee_ft, points=i.points, decision=None)

    def narrowing(r):   # on the threshold, narrowing as 1/√passes: undecided at every count
        half = 0.002 * (1000 / r.points) ** 0.5
        return 0.01, 0.01 - half, 0.01 + half
    t = trial(flight(points=1000), 5_000.0, fly, 0.01, risk=narrowing)
    assert flown == [1000 * 2 ** k for k in range(5)] and t.points == 1000 * MAX_MULTIPLE and not t.saturated
    flown.clear()
    t = trial(flight(points=1000), 5_000.0, fly, 0.01, risk=lambda r: (0.0, 0.0, 0.2588, "ensemble"))
    assert flown == [1000, 2000] and t.points == 2000 and t.saturated and t.verdict == "undecided"
    lim = apogee_limit(flight(points=1000), fly, 1_000.0, risk=lambda r: (0.0, 0.0, 0.2588, "ensemble"))
    assert "(the interval straddles the threshold, and more passes do not narrow it: the ensemble members' own " \
           "sampling uncertainty bounds it)" in lim.describe()


def test_limits_without_a_range_boundary_name_the_cells_to_type(tmp_path, capsys):
    """No radius and no polygon: one line naming both places, exit 1, the book untouched."""
    from helpers import cli, digest, new_book
    from driftsheet.workbook import layout as L
    path = new_book(tmp_path)
    before = digest(path)
    rc, out, err = cli("limits", path, capsys=capsys)
    radius = L.input_cell("range_radius_m")
    table = a1.span(L.RANGE_AREA.data_range())
    assert rc == 1 and len(err.strip().splitlines()) == 1, err
    assert (f"cell {radius} (Range radius around the pad) is blank and so is the sheet '{L.RANGE_SHEET}' cell "
            f"{a1.ref(table[0], table[1])} (Range boundary polygon, the table from here)") in err
    assert err.rstrip().endswith("Nothing was written") and digest(path) == before


def test_where_the_margin_ties_too_the_best_pad_is_the_shortest_move():
    """A westerly and a range whose east edge is the nearest everywhere: every pad on a
    north-south line has the same margin, so the best pad is straight upwind (west), not a
    corner of the search's grid with a step north or south that gains nothing."""
    square = [[-50_000, -50_000], [20_000, -50_000], [20_000, 50_000], [-50_000, 50_000]]
    r = fly(flight(range_radius_m=None, range_polygon=square, points=2000))
    import numpy as np
    area = Boundary("polygon", polygon_m=np.array([[-300.0, -300.0], [300.0, -300.0], [300.0, 300.0], [-300.0, 300.0]]))
    best = best_pad(r, area)                      # its whole west side is as far from the east edge
    assert best.tied and best.east_m == pytest.approx(-300.0, abs=best.spacing_m)
    assert abs(best.north_m) <= best.spacing_m
    assert best.clearance_m - best.here_clearance_m == pytest.approx(-best.east_m, abs=1e-6)   # every metre west


# ---------------------------------------------------------------------- issue 36: limits an RSO can act on
from driftsheet.model.limits import Limit, first_apogees, sweep_apogees, trial  # noqa: E402
from driftsheet.model.sweep import Sweep  # noqa: E402
from driftsheet.model.wind import WindProfile  # noqa: E402


def turning(**kw):
    """Winds from 270° below 3,500 ft and from 90° above 4,500 ft, a 600 m range: the lower
    winds carry the landings east, the upper ones bring a higher flight back over the pad.
    A small forecast error (σ 0.4 m/s) makes the bands plain."""
    rows = [[30, 90, 0, 30], [4.5, 90, 0, 30], [3.5, 270, 0, 14], [0.75, 270, 0, 14]]
    return flight(f214_input=rows, range_radius_m=600.0, points=2000, sigma_deep_ms=0.4, sigma_growth_ms_per_h=0.0,
                  sigma_local_ms=0.4, tail_dof="gaussian", **kw)


def swept(inp, top_ft, ensemble=None, step_ft=500.0):
    sw = Sweep(inp, WindProfile.from_rows(inp.f214_input), ensemble, sweep_apogees(top_ft, step_ft, 100.0,
                                                                                  inp.apogee_ft))
    return apogee_limit(inp, None, top_ft, step_ft=step_ft, sweep=sw, book_ft=inp.apogee_ft), sw


def direct(inp, a, ensemble=None):
    """A direct run of the model at apogee ``a``, its passes doubled until it decides."""
    return trial(inp, a, lambda i: simulate(i, ensemble=ensemble, compare_models=False), 0.01)


def test_every_go_band_is_found_where_p_outside_does_not_rise_with_the_apogee():
    """Issue 36: P(outside) falls again above 3,900 ft as the upper easterlies bring the landings
    back: a search that stopped at its first NO-GO said "GO up to 2,300 ft" and never saw the
    GO band above. Every band is found, and every band's edges are direct runs' verdicts: GO at
    each band's ends, not GO one resolution step outside them."""
    inp = turning()
    lim, _ = swept(inp, 29_250.0)
    assert [(r.lo_ft, r.hi_ft) for r in lim.bands] == [(100.0, 2300.0), (4000.0, 7300.0)]
    assert lim.limit_ft == 2300.0 and lim.nogo_ft == 2500.0
    assert lim.describe().startswith("GO up to 2,300 ft AGL; undecided at 2,400 ft")
    assert "; NO-GO from 2,500 to 3,900 ft; GO from 4,000 to 7,300 ft; NO-GO from 7,400 ft" in lim.describe()
    got = {t.apogee_ft: t for t in lim.trials}
    for a, verdict in ((2300.0, "go"), (2500.0, "no-go"), (3900.0, "no-go"), (4000.0, "go"), (5500.0, "go"),
                       (7300.0, "go"), (7400.0, "no-go")):
        d = direct(inp, a)
        assert d.verdict == verdict and (d.p, d.ci_low, d.ci_high, d.points) == (got[a].p, got[a].ci_low,
                                                                                  got[a].ci_high, got[a].points)
    assert bands_words(lim) == "100–2,300, 4,000–7,300"
    assert [b for b in lim.to_dict()["go_bands"]] == [[100.0, 2300.0], [4000.0, 7300.0]]


def test_the_sweep_is_a_direct_run_at_every_apogee_with_failure_modes_and_under_the_ensemble():
    """The sweep's figures are a direct run's to the last bit (the same draws, the same sums):
    with failure modes set (each mode its own stream, combined), at an apogee below the main's
    height (the main at apogee), off the 100 ft grid, above the top of the winds; and under the
    ensemble (each pass a member, the members' interval)."""
    inp = flight(p_main_fails_pct=2.0, p_nothing_opens_pct=1.0, points=1500, range_radius_m=900.0)
    apogees = [500.0, 750.0, 3000.0, 4250.0, 6100.0, 33_000.0]
    sw = Sweep(inp, WindProfile.from_rows(inp.f214_input), None, apogees)
    for t in sw.trials(start_points=10_000):
        d = direct(inp, t.apogee_ft)
        assert (t.p, t.ci_low, t.ci_high, t.verdict, t.points) == (d.p, d.ci_low, d.ci_high, d.verdict, d.points)
    ens = _ensemble()
    inp = flight(error_model="ensemble", points=1000, range_radius_m=1200.0)
    sw = Sweep(inp, WindProfile.from_rows(inp.f214_input), ens, [1000.0, 4000.0])
    for t in sw.trials():
        d = direct(inp, t.apogee_ft, ens)
        assert (t.p, t.ci_low, t.ci_high, t.verdict, t.model) == (d.p, d.ci_low, d.ci_high, d.verdict, "ensemble")


def test_the_top_of_the_winds_is_flown_and_any_step_keeps_the_100_ft_grid():
    """Issue 36: the top of the winds (19,700 ft AGL here) was never flown ("GO up to 19,500 ft
    (the winds stop at 19,700 ft)"); with --step-ft 150 the bisection's grid started at the
    step's multiples ("GO up to 6,450 ft; NO-GO from 6,600" where 6,500 is GO)."""
    rows = [[20, 270, 0, 5], [10, 270, 0, 5], [0.3, 270, 0, 5]]
    inp = flight(f214_input=rows, launch_alt_ft=300.0, range_radius_m=50_000.0, points=500)
    lim, _ = swept(inp, 19_700.0)
    assert lim.limit_ft == 19_700.0 and max(t.apogee_ft for t in lim.trials) == 19_700.0
    assert first_apogees(19_700.0, 500.0, 100.0, False)[-2:] == [19_500.0, 19_700.0]
    assert lim.describe() == "GO up to 19,700 ft AGL (the winds stop at 19,700 ft AGL: no higher apogee was tried)"
    fly, risk = _banded(6_550.0, 6_550.0)           # GO below 6,550 ft, NO-GO from there
    lim = apogee_limit(flight(), fly, 29_000.0, step_ft=150.0, risk=risk)
    assert (lim.limit_ft, lim.nogo_ft) == (6_500.0, 6_600.0)
    assert lim.describe() == "GO up to 6,500 ft AGL; NO-GO from 6,600 ft"


def test_the_limits_uncertainty_says_its_step_and_the_interval_it_rests_on():
    inp = flight(points=2000)
    lim, _ = swept(inp, 29_000.0)
    at = next(t for t in lim.trials if t.apogee_ft == lim.limit_ft)
    cross = next(t.apogee_ft for t in lim.trials if t.apogee_ft > lim.limit_ft and t.p >= 0.01)
    text = lim.uncertainty()
    assert text.startswith(f"to 100 ft (the step between the apogees tried); at the limit P(outside) is "
                           f"{pct_band(at.p, at.ci_low, at.ci_high, lim.places)} from {at.points:,} passes and one seed")
    assert f"the estimate itself reaches 1 % at {cross:,.0f} ft" in text and "another seed can move it" in text
    assert at.ci_high < 0.01 and lim.to_dict()["uncertainty"] == text


def _brute(r, range_m, area_m, spacing):
    """Every pad of a grid inside both circles (round today's pad), each judged from the run's
    own passes moved there, counted here with np.hypot: (upper bound, P, margin, e, n)."""
    from driftsheet.model.rso import wilson_interval
    (_, f), = r.kept[0]
    e0, n0 = f.east + r.rso.offset_e, f.north + r.rso.offset_n
    me, mn = r.scatter.mean_east_m + r.rso.offset_e, r.scatter.mean_north_m + r.rso.offset_n
    out = []
    g = np.arange(-range_m, range_m + 1e-9, spacing)
    for e in g:
        for n in g:
            if math.hypot(e, n) <= min(range_m, area_m):
                k = int(np.count_nonzero(np.hypot(e0 + e, n0 + n) > range_m))
                out.append((wilson_interval(k, f.east.size)[1], k / f.east.size, range_m - math.hypot(me + e, mn + n),
                            e, n))
    return out


import math  # noqa: E402

from driftsheet.model.limits import bands_words  # noqa: E402
from driftsheet.model.wording import pct_band  # noqa: E402


@pytest.fixture(scope="module")
def window_day():
    """The launch-window sample's first hour at its 10,000 ft apogee, without failure modes (one
    descent, so the brute force counts it alone), at 2,000 passes, its passes kept."""
    from driftsheet.workbook.reader import read_book_inputs
    from helpers import ROOT
    path = ROOT / "samples" / "launch-window.xlsx"
    # under the calibrated defaults (their tails): a coarse grid refined round its best cell missed a pad of
    # the brute-force grid here (0.28 % against 0.19 % upper bound), where the branch and bound does not
    inp = Inputs.from_dict(read_book_inputs(path, path.read_bytes()).values).replace(
        points=2000, seed=1, p_main_fails_pct=0.0, p_drogue_fails_pct=0.0, p_nothing_opens_pct=0.0)
    return simulate(inp, compare_models=False, keep_passes=True)


def test_the_best_pad_stands_inside_the_range_and_beats_a_brute_force_grid(window_day):
    """Issue 36: --area-radius 3000 on the launch-window example put the pad 2,264 m from today's,
    outside the 2,000 m range (P(outside) 0.00 %, no warning). The pad stands inside both the
    area and the range; no pad of a 50 m brute-force grid over both does better, on the whole
    key (upper bound, P, margin, move); in a 500 m area it is the 10 m brute-force grid's own
    pad (under the calibrated defaults a search refined round its coarse best cell missed it,
    0.28 % against 0.19 %); and its margin is at most the closed form's: the landings' mean is
    |mean| from the pad, so the most any pad within the range's R can put it inside is
    R - (|mean| - R), straight upwind on the range's edge."""
    r = window_day
    best = best_pad(r, Boundary("radius", radius_m=3000.0))
    assert math.hypot(best.east_m, best.north_m) <= 2000.0 + 1e-6 and best.spacing_m <= 10.0

    def key(g):   # as the search ranks pads: the upper bound, P, the most margin, the shortest move
        return g[0], g[1], -g[2], math.hypot(g[3], g[4])
    found = (best.ci_high, best.p, -best.clearance_m, math.hypot(best.east_m, best.north_m))
    grid = _brute(r, 2000.0, 3000.0, 50.0)    # a 50 m grid is every fifth pad of the search's 10 m lattice
    low = min(g[0] for g in grid)
    assert best.ci_high <= low + 1e-15 and found <= min(map(key, grid))
    # where the area is small enough to brute-force every pad of the lattice, the answer is the grid's own
    small = best_pad(r, Boundary("radius", radius_m=500.0))
    brute = min(_brute(r, 2000.0, 500.0, 10.0), key=key)
    assert (small.east_m, small.north_m, small.ci_high, small.p) == (brute[3], brute[4], brute[0], brute[1])
    tied = [g for g in grid if g[0] == low and g[1] == min(x[1] for x in grid if x[0] == low)]
    assert best.clearance_m >= max(g[2] for g in tied) - 1e-9
    me, mn = r.scatter.mean_east_m + r.rso.offset_e, r.scatter.mean_north_m + r.rso.offset_n
    reach = math.hypot(me, mn)
    assert reach > 2000.0        # the old answer moved the pad out of the range to centre the landings
    assert best.clearance_m <= 2000.0 - (reach - 2000.0) + 1e-6   # no pad in the range puts the mean deeper
    # "in seconds", and its answer does not get worse as the area grows: 200 km finds the same pad as 5 km
    big, small = (best_pad(r, Boundary("radius", radius_m=m)) for m in (200_000.0, 5_000.0))
    assert (big.east_m, big.north_m, big.p, big.ci_high) == (small.east_m, small.north_m, small.p, small.ci_high)
    assert big.ci_high <= low + 1e-15 and big.spacing_m <= 10.0
    assert best.apogee_ft == 10_000.0 and "at the book's apogee, 10,000 ft AGL, in the book's winds (searched to" \
        in best.describe() and best.to_dict()["apogee_ft"] == 10_000.0


def test_a_launch_areas_vertices_and_edges_are_in_it():
    """Issue 36: a pad on a vertex of the launch area was reported as outside it. Today's pad on
    a corner of the area is in it; the best pad of an area east of the drift is on its west edge."""
    r = fly(flight(range_radius_m=2500.0, apogee_ft=6000.0, points=2000))
    corner = Boundary("polygon", polygon_m=np.array([[0.0, 0.0], [400.0, 0.0], [400.0, 400.0], [0.0, 400.0]]))
    best = best_pad(r, corner)
    assert best.here_in_area and "outside the launch area" not in best.describe()
    strip = Boundary("polygon", polygon_m=np.array([[100.0, -300.0], [600.0, -300.0], [600.0, 300.0],
                                                    [100.0, 300.0]]))
    best = best_pad(r, strip)       # the landings drift east: the best pad of a strip east of the pad is its west edge
    assert not best.here_in_area and best.east_m == 100.0
    assert strip.holds(np.array([best.east_m]), np.array([best.north_m]))[0]


def _limit(verdicts: dict[float, str], book: str | None = None, stopped: str = "") -> Limit:
    from driftsheet.model.limits import Trial
    trials = [Trial(a, 0.001 if v == "go" else 0.5, 0.0, 0.002 if v == "go" else 0.6, v, 1000, "forecast")
              for a, v in verdicts.items()]
    at = Trial(10_000.0, 0.3, 0.2, 0.4, book, 1000, "forecast") if book else None
    return Limit(trials, 0.01, 12_000.0, stopped=stopped, at_book=at)


def test_the_banner_is_judged_at_the_books_own_apogee():
    """Issue 36: limits of 5,300 to 8,100 ft made a green banner for a 10,000 ft flight that is
    NO-GO in every hour. The banner is the book's apogee's verdict: red where it is NO-GO in
    every hour (or ruled out), amber where only some hours are GO, green only where all are."""
    from driftsheet.model.limits import headline
    nogo = [("2027-06-12T10:00Z", _limit({5300.0: "go", 5400.0: "no-go"}, "no-go")),
            ("2027-06-12T11:00Z", _limit({8100.0: "go", 8200.0: "no-go"}, "no-go")),
            ("2027-06-12T12:00Z", _limit({}, stopped="the surface wind, 21 mph, is over the 20 mph limit"))]
    assert headline(nogo, 10_000.0) == ("no-go", "At the book's apogee, 10,000 ft AGL: NO-GO in every hour; limits "
                                                 "5,300 to 8,100 ft AGL")
    some = nogo[:1] + [("2027-06-12T11:00Z", _limit({12_000.0: "go"}, "go"))]
    assert headline(some, 10_000.0) == ("undecided", "At the book's apogee, 10,000 ft AGL: GO in 1 of 2 hours "
                                                     "(11:00Z); limits 5,300 to 12,000 ft AGL")
    one = [(None, _limit({100.0: "go", 2300.0: "go", 2400.0: "no-go", 4000.0: "go", 4100.0: "no-go"}, "no-go"))]
    assert headline(one, 10_000.0) == ("no-go", "At the book's apogee, 10,000 ft AGL: NO-GO (P(outside) 30.00 %); GO "
                                                "at 100–2,300, 4,000 ft AGL")


def test_the_error_model_fact_names_the_hour_its_sigma_is_of():
    """Issue 36: "σ deep 2.20 m/s" beside the 10Z forecast age was 11Z's (10Z, ruled out, was
    never flown): the fact names the hour whose σ it is."""
    from driftsheet.commands.limits import _model_fact
    rows = [("2027-06-12T10:00Z", _limit({}, stopped="wind")), ("2027-06-12T11:00Z", _limit({100.0: "go"}))]
    fact = _model_fact([("2027-06-12T11:00Z", "forecast", "forecast error (RMS vector σ deep 2.20 m/s)")], rows,
                       True, False)
    assert fact == ("forecast error (RMS vector σ deep 2.20 m/s), in 2027-06-12T11:00Z, the first hour flown (its σ "
                    "deep grows with each later hour's age)")


def test_limits_by_hour_report_progress_and_name_the_best_pads_apogee(tmp_path):
    """A progress bar's updates after each hour and the best pad (the command line shows them
    on a terminal only); the best pad names its apogee, the book's, and its hour."""
    from driftsheet.commands.limits import run_limits
    from helpers import ROOT
    seen = []
    o = run_limits(ROOT / "samples" / "launch-window.xlsx", start="2027-06-12T11:00Z", end="2027-06-12T12:00Z",
                   points=500, area_radius_m=300.0, write=False, progress=lambda d, t: seen.append((d, t)))
    assert seen == [(1, 3), (2, 3), (3, 3)]
    assert o.best.apogee_ft == o.apogee_ft == 10_000.0 and o.best.winds == "the winds of 2027-06-12T11:00Z"
    assert "at the book's apogee, 10,000 ft AGL, in the winds of 2027-06-12T11:00Z" in o.best.describe()
    assert [lim.at_book.apogee_ft for _, lim in o.rows] == [10_000.0, 10_000.0]


def test_a_best_pad_above_the_winds_is_warned_of_as_a_direct_run_is(tmp_path, capsys):
    """Issue 36: the best pad is searched at the book's apogee, 12,000 ft here, above the winds'
    top row (8,000 ft AMSL): the limits warn, as a run does, that the top row's wind is held."""
    import json

    from driftsheet.workbook.template import template_bytes
    from helpers import cli
    d = paper_example()
    d.update(f214_input=[[8, 270, 0, 10], [3, 270, 0, 8], [0.75, 270, 0, 6]], main_ft=800.0, drogue_diameter_in=24.0,
             apogee_ft=12_000.0, range_radius_m=3000.0, launch_area_radius_m=300.0, points=500, seed=2)
    book = tmp_path / "high.xlsx"
    book.write_bytes(template_bytes(Inputs.from_dict(d)))
    rc, out, err = cli("limits", book, "--no-save", "--json", capsys=capsys)
    assert rc == 0, err
    o = json.loads(out)
    held = [w for w in o["warnings"] if "above the top of the wind data at 8,000 ft: the top row's wind is held" in w]
    assert held and o["best_pad"]["apogee_ft"] == 12_000.0
    assert o["limits"][0]["top_of_winds_ft"] == 7_250.0 and o["limits"][0]["at_book_apogee"]["apogee_ft"] == 12_000.0


def test_limits_under_51_agreeing_members_find_go_apogees():
    """Issue 38: 51 members that agree (a westerly within 1.25° and 0.6 kt of each other) had
    no GO apogee at all (the member count's 7 % floor); fitted, they are GO up to a limit, and
    the limit's own apogee is GO in a direct run, to the bit."""
    from driftsheet.model.profiles import Ensemble
    from driftsheet.model.rules import F214_TABLE
    members = tuple(F214_TABLE.convert("ensemble", [[30, 270 + d, 0, 15 + d / 2], [0, 270 + d, 0, 15 + d / 2]])
                    for d in (0.05 * (k - 25) for k in range(51)))
    ens = Ensemble("test_ens", "2026-12-14T12:00Z", members)
    inp = flight(error_model="ensemble", points=1000, sigma_local_ms=1.68)   # the local part it was written for
    lim, _ = swept(inp, 29_000.0, ens)
    assert lim.limit_ft == 6_600.0 and lim.nogo_ft == 6_800.0
    d = direct(inp, lim.limit_ft, ens)
    got = {t.apogee_ft: t for t in lim.trials}[lim.limit_ft]
    assert d.verdict == "go" and (d.p, d.ci_low, d.ci_high) == (got.p, got.ci_low, got.ci_high)


def test_an_unknown_surface_wind_never_makes_the_limits_banner_green():
    """Review of issue 36: with no surface wind known (the lowest wind row 3,000 ft above the
    site, none typed) a run's advice says the surface-wind check could not run, but the limits'
    banner was green: "At the book's apogee, 5,000 ft AGL: GO". Judged at the book's apogee it
    is GO on the landings only, amber, alone and among hours, and each such limit says why."""
    from driftsheet.model.limits import headline
    inp = flight(f214_input=[[30, 270, 0, 10], [10, 270, 0, 10], [3, 270, 0, 10]], range_radius_m=50_000.0,
                 apogee_ft=5000.0, points=500)
    lim, _ = swept(inp, 29_000.0, step_ft=5000.0)
    assert lim.at_book.verdict == "go" and lim.unchecked.startswith("the lowest wind row is 3,000 ft AMSL")
    colour, words = headline([(None, lim)], 5000.0)
    assert colour == "undecided" and words.startswith(
        "At the book's apogee, 5,000 ft AGL: GO on the landings only: the surface-wind check could not run")
    colour, words = headline([("2027-06-12T10:00Z", lim), ("2027-06-12T11:00Z", lim)], 5000.0)
    assert colour == "undecided" and "the surface-wind check could not run in 10:00Z, 11:00Z" in words
    from driftsheet.workbook.limits_sheet import HOUR_HEADER, limits_sheet
    table = next(t for t in limits_sheet([(None, lim)], []).tables if t.header == HOUR_HEADER)
    row = {h: c[0] for h, c in zip(HOUR_HEADER, table.columns)}
    assert row["Book's apogee"] == "GO (wind ?)" and row["Note"] == "surface wind not known: its limit not checked"
    known, _ = swept(flight(range_radius_m=50_000.0, apogee_ft=5000.0, points=500), 29_000.0, step_ft=5000.0)
    assert known.unchecked == "" and headline([(None, known)], 5000.0)[0] == "go"
    table = next(t for t in limits_sheet([(None, known)], []).tables if t.header == HOUR_HEADER)
    assert table.columns[HOUR_HEADER.index("Book's apogee")][0] == "GO"
