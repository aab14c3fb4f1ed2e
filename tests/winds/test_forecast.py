"""Winds from the forecast models: Open-Meteo served from the loopback address, ensembles as
the forecast error, soundings and CSV tables, and failures that explain themselves."""
import datetime as _dt
import json
import math
import urllib.parse

import numpy as np
import openpyxl
import pytest

import synthetic
from driftsheet import simulate
from driftsheet.model.descent import mean_pass
from driftsheet.model.inputs import Inputs
from driftsheet.units import FT
from driftsheet.winds import openmeteo as om
from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet.workbook.forecast_sheets import read_stored
from driftsheet.workbook.reader import read_book_inputs

from helpers import book_bytes, cli, digest, named_value, set_cell
from helpers import read_book

TIME = "2026-12-14T10:00Z"
SITE = dict(launch_lat_deg=53.0, launch_lon_deg=-1.0, launch_alt_ft=750.0)


def book(tmp_path, name="book.xlsx", **changes):
    from driftsheet.model.inputs import paper_example
    d = paper_example()
    d.update(SITE, range_radius_m=3000.0, **changes)
    path = tmp_path / name
    path.write_bytes(book_bytes(Inputs.from_dict(d)))
    return path


def f214_of(path):
    b = read_book_inputs(path, path.read_bytes())
    return Inputs.from_dict(b.values).f214_input


def expected_rows(hour=0, member=0, site_ft=750.0):
    """The F214 rows the synthetic forecast should give: every served level above the site,
    and the 10 m wind at the site's altitude, rounded as a user types them (to the foot and
    a tenth of a degree and knot: model.profiles.ROW_DIGITS)."""
    ground = site_ft * FT
    # the 10 m wind downscaled to the site's elevation, which the request sends
    rows = [(site_ft / 1000.0,) + synthetic.wind(round(ground, 1) + 10.0, hour, member)[::-1]]
    for p in om.LEVELS_HPA:
        if p in synthetic.NOT_SERVED:
            continue
        z = round(synthetic.height_m(p), 1)
        if z <= ground + 10.0 or z < synthetic.ELEVATION:   # under the site, or under the model's ground
            continue
        speed, direction = synthetic.wind(synthetic.height_m(p), hour, member)
        rows.append((z / FT / 1000.0, direction, speed))
    return sorted((round(a, 3), round(d, 1) % 360.0, round(sp, 1)) for a, d, sp in rows)


# ---------------------------------------------------------------------- the forecast
def test_the_f214_rows_are_the_served_levels(tmp_path, capsys, open_meteo):
    path = book(tmp_path)
    rc, out, err = cli("wind", path, "--time", TIME, capsys=capsys)
    assert rc == 0, err
    got = [(r.alt_kft, r.heading_deg, r.speed_kt) for r in f214_of(path)]
    want = expected_rows()
    assert len(got) == len(want) and len(got) >= 10
    np.testing.assert_allclose(np.array(got), np.array(want), rtol=0, atol=1e-9)
    assert "1000 hPa" in err and "below the launch site" in err       # under the ground: left out
    assert "375, 325, 275 hPa" in err                                  # levels the model does not serve


def test_winds_asked_for_a_past_hour_are_said_to_be_past_when_fetched(tmp_path, capsys, open_meteo):
    """The tests' clock reads 2026-12-14T09:00Z. Open-Meteo serves recent past hours too; winds
    of yesterday are not a forecast of a launch now, and `wind` says so as it fetches them."""
    path = book(tmp_path)
    rc, out, err = cli("wind", path, "--time", TIME, capsys=capsys)
    assert rc == 0 and "past hour" not in err
    rc, out, err = cli("wind", path, "--time", "2026-12-13T10:00Z", capsys=capsys)
    assert rc == 0, err
    assert ("driftsheet: warning: the winds are valid at 2026-12-13T10:00Z, 23.0 h before this run "
            "(2026-12-14T09:00Z): a forecast of a past hour, not of a launch now; leave --time out for the coming "
            "hour, unless this replays a past day") in err


def test_the_request_asks_for_every_level_in_knots_and_utc(tmp_path, capsys, open_meteo):
    path = book(tmp_path)
    assert cli("wind", path, "--time", TIME, "--hours", 3, capsys=capsys)[0] == 0
    (where, q), (where2, q2) = open_meteo.requests
    assert where == where2 == "/v1/forecast"
    # the site's elevation for the surface values; then the grid cell's own ground (elevation=nan)
    assert q["elevation"] == f"{750 * FT:.1f}" and q2["elevation"] == "nan" and q2["start_hour"] == q2["end_hour"]
    assert q["latitude"] == "53.00000" and q["longitude"] == "-1.00000" and q["models"] == "ukmo_seamless"
    assert q["wind_speed_unit"] == "kn" and q["timezone"] == "GMT"
    assert q["start_hour"] == "2026-12-14T10:00" and q["end_hour"] == "2026-12-14T12:00"
    asked = q["hourly"].split(",")
    for p in (1000, 925, 850, 700, 500, 300):
        assert {f"wind_speed_{p}hPa", f"wind_direction_{p}hPa", f"geopotential_height_{p}hPa"} <= set(asked)
    assert {"wind_speed_10m", "wind_direction_10m"} <= set(asked)
    assert min(int(v.split("_")[-1][:-3]) for v in asked if v.endswith("hPa")) <= 300


def test_the_mean_pass_equals_the_one_from_typing_the_same_rows(tmp_path, capsys, open_meteo):
    fetched = book(tmp_path)
    assert cli("wind", fetched, "--time", TIME, capsys=capsys)[0] == 0
    rows = [[a, h, 0, s] for a, h, s in expected_rows()]
    typed = book(tmp_path, "typed.xlsx", f214_input=rows[::-1])
    a = json.loads(cli(fetched, "--points", 300, "--seed", 2, "--json", capsys=capsys)[1])
    b = json.loads(cli(typed, "--points", 300, "--seed", 2, "--json", capsys=capsys)[1])
    assert a["mean_pass"] == b["mean_pass"] and a["scatter"] == b["scatter"]
    assert a["wind_source"]["kind"] == "Open-Meteo forecast" and a["wind_source"]["model"] == "ukmo_seamless"
    assert a["wind_source"]["valid_time"] == TIME and a["wind_source"]["fetched"]
    assert b["wind_source"]["kind"] == "F214, typed"


def test_the_forecast_sheet_keeps_where_the_winds_came_from(tmp_path, capsys, open_meteo):
    path = book(tmp_path)
    assert cli("wind", path, "--time", TIME, "--hours", 4, capsys=capsys)[0] == 0
    stored = read_stored(path, path.read_bytes(), L.FORECAST_SHEET)
    prov = stored.provenance
    assert prov.get("Source") == "Open-Meteo forecast" and prov.get("Model") == "ukmo_seamless"
    assert prov.get("Valid time (UTC)") == TIME and prov.get("Fetched (UTC)").endswith("Z")
    assert prov.get("Request").startswith(open_meteo.url + "/v1/forecast?latitude=53.00000")
    assert prov.get("Grid point (lat, lon)") == "53.0123, -0.9877" and prov.get("Surface values for (m AMSL)") == 228.6
    assert prov.get("Model grid cell's ground (m AMSL)") == synthetic.ELEVATION
    # the grid point the model answered for, 0.0123° north and east of the site: 1.6 km at 31° on a flat earth
    import math
    north, east = 0.0123 * math.pi / 180 * 6_371_000, 0.0123 * math.pi / 180 * 6_371_000 * math.cos(math.radians(53))
    assert prov.get("Grid point from the launch site") == (f"{math.hypot(east, north) / 1000:.1f} km, bearing "
                                                           f"{math.degrees(math.atan2(east, north)):.0f}° true")
    assert prov.get("Hours stored") == "4: 2026-12-14T10:00Z to 2026-12-14T13:00Z"
    assert stored.times == ["2026-12-14T10:00Z", "2026-12-14T11:00Z", "2026-12-14T12:00Z", "2026-12-14T13:00Z"]
    # the table of levels as received, hour by hour
    p = stored.profiles["2026-12-14T12:00Z"][0]
    lv = next(x for x in p.levels if x.pressure_hpa == 500)
    assert lv.height_m == round(synthetic.height_m(500), 1)
    assert (lv.speed_kt, lv.from_deg) == synthetic.wind(synthetic.height_m(500), 2)[:2][::-1][::-1]
    # the F214 Input area takes the first hour
    got = [(r.alt_kft, r.heading_deg, r.speed_kt) for r in f214_of(path)]
    np.testing.assert_allclose(np.array(got), np.array(expected_rows(0)), atol=1e-9)
    # the Results area, the report and the JSON state the source
    rc, out, err = cli(path, "--points", 200, "--seed", 1, "--json", "--report", tmp_path / "r.pdf", capsys=capsys)
    assert rc == 0
    wb = read_book(path)
    assert named_value(wb, "result_wind_source").startswith("Open-Meteo forecast ukmo_seamless, valid " + TIME)


def test_a_book_typed_by_hand_says_so_and_an_edited_forecast_too(tmp_path, capsys, open_meteo):
    path = book(tmp_path)
    rc, out, err = cli(path, "--points", 200, "--seed", 1, "-q", capsys=capsys)
    # the template's rows, untouched: the paper's Figure 7, which nobody typed for this launch
    assert named_value(read_book(path), "result_wind_source") == (
        "F214, the template's example (the paper's Figure 7)")
    wb = openpyxl.load_workbook(path)
    r0 = a1.span(L.F214_AREA.data_range())[0]
    wb[L.MAIN_SHEET].cell(r0, 5, 7)       # a surface speed typed from today's chart
    wb.save(path)
    rc, out, err = cli(path, "--points", 200, "--seed", 1, "-q", capsys=capsys)
    assert named_value(read_book(path), "result_wind_source") == "F214, typed"
    assert cli("wind", path, "--time", TIME, capsys=capsys)[0] == 0
    wb = openpyxl.load_workbook(path)
    r0 = a1.span(L.F214_AREA.data_range())[0]
    wb[L.MAIN_SHEET].cell(r0, 5, 99)      # the user edits a speed
    wb.save(path)
    rc, out, err = cli(path, "--points", 200, "--seed", 1, "-q", capsys=capsys)
    assert rc == 0 and "edited by hand" in err
    assert named_value(read_book(path), "result_wind_source") == "F214, typed"


def test_atmosphere_sets_the_density_model_and_says_so(tmp_path, capsys, open_meteo):
    path = book(tmp_path)
    rc, out, err = cli("wind", path, "--time", TIME, "--atmosphere", capsys=capsys)
    assert rc == 0 and "Atmosphere set from the forecast" in out
    line = next(x for x in out.splitlines() if "Atmosphere set from the forecast" in x)
    assert f"(sea level), from the mean-sea-level pressure and 2 m temperature valid {TIME}" in line
    (where, q), _grid = open_meteo.requests
    assert {"pressure_msl", "temperature_2m"} <= set(q["hourly"].split(","))
    inp = Inputs.from_dict(read_book_inputs(path, path.read_bytes()).values)
    # the 2 m temperature at the site (the served one, downscaled to the elevation sent),
    # carried down to sea level by the book's lapse rate
    t_site = round(9.5 - 0.0065 * (round(750 * FT, 1) - synthetic.ELEVATION), 2)
    t0 = t_site + 273.15 + 8.0 / 1000 * 750 * FT
    assert inp.pressure_mb == 1021.3 and inp.temp0_k == pytest.approx(t0, abs=0.006)
    assert inp.density0 == pytest.approx(1021.3 * 100 / (287.04 * t0), abs=6e-5)


def test_the_default_time_is_the_next_whole_hour():
    from driftsheet.commands.wind import parse_time
    now = _dt.datetime(2026, 12, 14, 9, 41, 7, tzinfo=_dt.timezone.utc)
    assert parse_time(None, now) == _dt.datetime(2026, 12, 14, 10, 0, tzinfo=_dt.timezone.utc)
    assert parse_time("2026-12-15T06:00", now).hour == 6 and parse_time("2026-12-15 06:00+01:00", now).hour == 5


# ---------------------------------------------------------------------- ensembles
def ensemble_book(tmp_path, capsys, open_meteo, **changes):
    path = book(tmp_path, **changes)
    rc, out, err = cli("wind", path, "--time", TIME, "--ensemble", "ecmwf_ifs025", capsys=capsys)
    assert rc == 0, err
    set_cell(path, "error_model", "ensemble")
    return path


def test_identical_members_and_no_randomness_collapse_the_scatter_to_the_mean_pass(tmp_path, capsys, open_meteo):
    open_meteo.same_members = True
    path = ensemble_book(tmp_path, capsys, open_meteo)
    set_cell(path, "sigma_local_ms", 0)
    d = json.loads(cli(path, "--points", 2000, "--seed", 4, "--json", capsys=capsys)[1])
    sc, mp = d["scatter"], d["mean_pass"]
    assert sc["sd_east_m"] < 1e-6 and sc["sd_north_m"] < 1e-6
    # every pass lands on the mean pass's touchdown, to the millimetre of the float32 trigonometry
    assert sc["mean_east_m"] == pytest.approx(mp["east_m"], abs=1e-3)
    assert sc["mean_north_m"] == pytest.approx(mp["north_m"], abs=1e-3)
    assert d["wind_source"]["members"] == 51 and "51 members of ecmwf_ifs025" in d["model"]


def test_the_scatter_of_spread_members_has_the_covariance_of_their_fitted_touchdowns(tmp_path, capsys, open_meteo):
    path = ensemble_book(tmp_path, capsys, open_meteo)
    set_cell(path, "sigma_local_ms", 0)
    n = 40_000
    d = json.loads(cli(path, "--points", n, "--seed", 7, "--json", capsys=capsys)[1])
    # each member flown as an ordinary book: its own mean-pass touchdown
    stored = read_stored(path, path.read_bytes(), L.ENSEMBLE_SHEET)
    from driftsheet.model.profiles import f214_rows
    inp = Inputs.from_dict(read_book_inputs(path, path.read_bytes()).values)
    pts = []
    for prof in stored.profiles[TIME]:
        rows = f214_rows(prof, inp.launch_alt_ft).rows
        mp = mean_pass(inp.replace(f214_input=rows, error_model="forecast"))
        pts.append((mp.landing_east_m, mp.landing_north_m))
    pts = np.array(pts)
    assert len(pts) == 51
    mu = pts.mean(0)
    m = len(pts)
    # the members fitted (issue 38): their predictive Student-t, of covariance S (M − 1)(M + 1)/(M (M − 4))
    cov = np.cov(pts.T) * (m - 1) * (m + 1) / (m * (m - 4))
    got = np.array(d["scatter"]["cov_m2"])
    for i in range(2):
        for j in range(2):   # the sample covariance's standard error, × 1.1 for the t's tails (49 dof)
            se = np.sqrt(1.1 * (cov[i, i] * cov[j, j] + cov[i, j] ** 2) / n)
            assert abs(got[i, j] - cov[i, j]) < 4 * se + 1e-9, (i, j, got[i, j], cov[i, j], se)
    assert np.all(np.abs(np.array([d["scatter"]["mean_east_m"], d["scatter"]["mean_north_m"]]) - mu)
                  < 4 * np.sqrt(np.diag(cov) / n))


def test_ensemble_passes_are_reproducible_at_any_thread_count():
    from driftsheet.model.inputs import paper_example
    from driftsheet.model.profiles import Ensemble, Level, Profile
    profiles = []
    for m in range(8):
        levels = tuple(Level(z, 200 + 5 * m + z / 500, 10 + m + z / 300, None) for z in (500.0, 2000.0, 6000.0, 9000.0))
        profiles.append(Profile(TIME, levels, Level(239.0, 190.0, 5.0)))
    ens = Ensemble.from_profiles("test", TIME, profiles, 750.0)
    d = dict(paper_example(), error_model="ensemble")
    a = simulate(d, points=6000, seed=3, workers=1, ensemble=ens)
    b = simulate(d, points=6000, seed=3, workers=2, ensemble=ens)
    assert np.array_equal(a.east_m, b.east_m) and np.array_equal(a.north_m, b.north_m)
    c = simulate(d, points=6000, seed=4, workers=2, ensemble=ens)
    assert not np.array_equal(a.east_m, c.east_m)


def test_an_ensemble_model_without_pressure_levels_is_refused(tmp_path, capsys, open_meteo):
    path = book(tmp_path)
    before = digest(path)
    rc, out, err = cli("wind", path, "--time", TIME, "--ensemble", "ukmo_global_ensemble_20km", capsys=capsys)
    assert rc == 1 and "serves no winds or geopotential on pressure levels" in err and "ecmwf_ifs025" in err
    assert digest(path) == before and open_meteo.requests == []


def test_error_model_ensemble_without_members_names_the_cell(tmp_path, capsys):
    path = book(tmp_path)
    cell = set_cell(path, "error_model", "ensemble")
    rc, out, err = cli(path, "--points", 100, capsys=capsys)
    assert rc == 1 and f"cell {cell} (Error model" in err and "--ensemble" in err


def test_the_ensemble_request_and_its_members_sheet(tmp_path, capsys, open_meteo):
    path = ensemble_book(tmp_path, capsys, open_meteo)
    where = [w for w, _ in open_meteo.requests]
    assert where == ["/v1/forecast", "/v1/forecast", "/v1/ensemble", "/v1/ensemble"]
    q = open_meteo.requests[2][1]
    assert q["models"] == "ecmwf_ifs025" and q["wind_speed_unit"] == "kn"
    stored = read_stored(path, path.read_bytes(), L.ENSEMBLE_SHEET)
    assert stored.provenance.get("Members") == 51 and len(stored.profiles[TIME]) == 51


# ---------------------------------------------------------------------- files
def test_a_wyoming_sounding_gives_the_rows_it_holds(tmp_path, capsys):
    src = tmp_path / "sounding.txt"
    src.write_text(synthetic.SOUNDING)
    path = book(tmp_path, launch_alt_ft=0.0)
    rc, out, err = cli("wind", path, "--sounding", src, capsys=capsys)
    assert rc == 0, err
    got = [(r.alt_kft, r.heading_deg, r.speed_kt) for r in f214_of(path)]
    assert got == [(round(h / FT / 1000, 3), float(d), float(s)) for h, d, s in synthetic.SOUNDING_LEVELS]
    assert "without a height, direction or speed" in err   # the 1000 hPa and 900 hPa lines
    prov = read_stored(path, path.read_bytes(), L.FORECAST_SHEET).provenance
    assert prov.get("Source") == "University of Wyoming sounding" and prov.get("Station") == "03354 Nottingham Watnall"
    assert prov.get("Valid time (UTC)") == "2026-12-14T12:00Z"


def test_a_sounding_says_where_its_station_is_and_how_far_from_the_launch_site(tmp_path, capsys):
    """A sounding is the winds over its station. Its station information gives where the
    balloon went up; the Forecast sheet, the console and a run's Winds line say which station,
    and how far it is from the site: here checked against a flat-earth estimate at 53° N
    (0.05° of latitude and 0.10° of longitude, within 0.5 %)."""
    import math
    src = tmp_path / "sounding.txt"
    src.write_text(synthetic.SOUNDING)
    path = book(tmp_path, launch_alt_ft=0.0, launch_lat_deg=52.95, launch_lon_deg=-1.15)
    rc, out, err = cli("wind", path, "--sounding", src, capsys=capsys)
    assert rc == 0, err
    prov = read_stored(path, path.read_bytes(), L.FORECAST_SHEET).provenance
    assert prov.get("Station (lat, lon, m AMSL)") == "53.00000, -1.25000, 117"
    north = 0.05 * math.pi / 180 * 6_371_000
    east = -0.10 * math.pi / 180 * 6_371_000 * math.cos(math.radians(52.975))
    km, bearing = prov.get("Station from the launch site").split(" km, bearing ")
    assert float(km) == pytest.approx(math.hypot(east, north) / 1000, rel=5e-3)
    assert bearing == f"{math.degrees(math.atan2(east, north)) % 360:.0f}° true"
    assert f"sounding of 03354 Nottingham Watnall ({km} km, bearing {bearing} from the launch site) for" in out
    rc, out, err = cli(path, "--points", 200, "--seed", 1, "--no-save", capsys=capsys)
    assert ("Winds       University of Wyoming sounding of 03354 Nottingham Watnall (8.7 km, bearing 310° true from "
            "the launch site), valid 2026-12-14T12:00Z") in out
    rc, out, err = cli("window", path, "--points", 200, "--no-save", "--json", capsys=capsys)   # the window too
    assert rc == 0 and json.loads(out)["about"]["Winds"] == ("University of Wyoming sounding of 03354 Nottingham "
                                                              "Watnall (8.7 km, bearing 310° true from the launch site)")
    # the distance is the book's site's as it is now: a site typed again is measured from again
    set_cell(path, "launch_lat_deg", 53.0)
    set_cell(path, "launch_lon_deg", -1.25)
    rc, out, err = cli(path, "--points", 200, "--seed", 1, "--no-save", capsys=capsys)
    assert "sounding of 03354 Nottingham Watnall (less than 0.1 km from the launch site), valid" in out
    # without a launch site the distance is said to be unknown; without station information nothing is guessed
    from driftsheet.commands.wind import station_words
    meta = dict(station="03354 X", station_latitude=53.0, station_longitude=-1.25)
    assert station_words(meta, None, None) == ([("Station (lat, lon, m AMSL)", "53.00000, -1.25000"),
                                                ("Station from the launch site", "not known: the book has no launch "
                                                 "site latitude and longitude")],
                                               "of 03354 X (how far from the launch site is not known: the book has "
                                               "no launch site)")
    assert station_words(dict(station="2963"), 53.0, -1.0) == ([], "of 2963")
    from driftsheet.commands.wind import hours_words
    assert hours_words(["2026-12-14T10:00Z"]) == "1: 2026-12-14T10:00Z"      # not "from 10:00Z to 10:00Z"


def test_a_csv_table_gives_the_rows_it_holds(tmp_path, capsys):
    src = tmp_path / "winds.csv"
    src.write_text(synthetic.CSV_TABLE)
    path = book(tmp_path, launch_alt_ft=0.0)
    assert cli("wind", path, "--csv", src, capsys=capsys)[0] == 0
    got = [(round(r.alt_kft * 1000, 6), r.heading_deg, r.speed_kt) for r in f214_of(path)]
    assert got == [(0.0, 180.0, 6.0), (1000.0, 190.0, 9.0), (2000.0, 200.0, 12.0), (5000.0, 215.0, 18.0),
                   (10000.0, 230.0, 26.0), (18000.0, 245.0, 40.0), (24000.0, 250.0, 47.0)]


def test_a_csv_in_metres_and_metres_per_second_is_converted(tmp_path, capsys):
    src = tmp_path / "winds.csv"
    src.write_text("Height (m AMSL),Direction (deg FROM),Speed (m/s)\n0,90,5\n3048,100,10\n6096,110,20\n")
    path = book(tmp_path, launch_alt_ft=0.0)
    assert cli("wind", path, "--csv", src, capsys=capsys)[0] == 0
    got = [(r.alt_kft, r.heading_deg, r.speed_kt) for r in f214_of(path)]
    np.testing.assert_allclose(got, [(0, 90, 5 / 0.514444), (10, 100, 10 / 0.514444), (20, 110, 20 / 0.514444)],
                               atol=0.05)   # speeds to a tenth of a knot, as typed
    assert [s for _, _, s in got] == [9.7, 19.4, 38.9]


# ---------------------------------------------------------------------- failures that explain themselves
def fails(tmp_path, capsys, *args, path=None):
    path = path or book(tmp_path)
    before = digest(path)
    rc, out, err = cli("wind", path, *args, capsys=capsys)
    assert rc == 1, err
    assert digest(path) == before and len(err.strip().splitlines()) == 1
    return err


def test_no_network_names_the_url_and_suggests_typing_or_a_sounding(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("DRIFTSHEET_FORECAST_URL", "http://127.0.0.1:9/v1/forecast")  # nothing listens there
    err = fails(tmp_path, capsys, "--time", TIME)
    assert "could not reach http://127.0.0.1:9/v1/forecast" in err and "--sounding" in err and "by hand" in err


def test_an_http_error_or_open_meteos_own_error_shows_the_reason(tmp_path, capsys, open_meteo):
    open_meteo.override = (400, {"error": True, "reason": "Cannot initialize WeatherVariable from invalid String"})
    err = fails(tmp_path, capsys, "--time", TIME)
    assert "Open-Meteo refused the request (400): Cannot initialize WeatherVariable" in err
    open_meteo.override = (500, b"<html>Internal error</html>")
    err = fails(tmp_path, capsys, "--time", TIME)
    assert "(500)" in err
    open_meteo.override = (200, {"error": True, "reason": "Latitude must be in range of -90 to 90°."})
    err = fails(tmp_path, capsys, "--time", TIME)
    assert "Latitude must be in range" in err


def test_an_answer_nested_too_deep_to_parse_is_one_clear_line(tmp_path, capsys, open_meteo):
    """A forecast service (or a mirror) answering JSON nested 200,000 deep ended in
    "unexpected RecursionError"; an error answer so nested too."""
    deep = b'{"hourly": ' + b"[" * 200_000 + b"]" * 200_000 + b"}"
    open_meteo.override = (200, deep)
    err = fails(tmp_path, capsys, "--time", TIME)
    assert "is not JSON (it nests its brackets too deep to read)" in err and "unexpected" not in err, err
    open_meteo.override = (400, deep)
    err = fails(tmp_path, capsys, "--time", TIME)
    assert "Open-Meteo refused the request (400): Bad Request" in err and "unexpected" not in err, err


def test_a_time_outside_what_the_model_covers(tmp_path, capsys, open_meteo):
    open_meteo.override = (400, {"error": True, "reason": "Parameter 'start_hour' is out of allowed range from "
                                                         "2026-09-15 to 2026-12-22"})
    err = fails(tmp_path, capsys, "--time", "2027-03-01T12:00Z")
    assert "out of allowed range" in err
    answer = synthetic.answer("forecast", dict(start_hour="2027-03-01T12:00", end_hour="2027-03-01T12:00",
                                               hourly=",".join(om.level_variables() + om.SURFACE_VARIABLES)))
    for k in answer["hourly"]:
        if k != "time":
            answer["hourly"][k] = [None]
    open_meteo.override = (200, answer)
    err = fails(tmp_path, capsys, "--time", "2027-03-01T12:00Z")
    assert "served no winds on pressure levels for 2027-03-01T12:00Z" in err


def test_too_few_levels_left_is_an_error(tmp_path, capsys, open_meteo, monkeypatch):
    monkeypatch.setattr(synthetic, "NOT_SERVED", set(om.LEVELS_HPA) - {500})
    err = fails(tmp_path, capsys, "--time", TIME)
    assert "only 2 usable levels remain" in err


@pytest.mark.parametrize("args,words", [(("--lat", "91", "--lon", "0"), "latitude 91 is out of range"),
                                        (("--lat", "50", "--lon", "-181"), "longitude -181 is out of range"),
                                        (("--time", "2026-12-14T10:30Z"), "give a whole hour"),
                                        (("--time", "tomorrow"), "expected an ISO 8601 time"),
                                        (("--hours", "0"), "--hours is 0")])
def test_bad_arguments_are_explained(tmp_path, capsys, open_meteo, args, words):
    assert words in fails(tmp_path, capsys, *args)


def test_no_launch_site_says_what_to_give(tmp_path, capsys, open_meteo):
    path = book(tmp_path, launch_lat_deg=None, launch_lon_deg=None)
    assert "--lat and --lon" in fails(tmp_path, capsys, "--time", TIME, path=path)


@pytest.mark.parametrize("text,words", [
    ("no table here\n", "has no line of column names"),
    (synthetic.SOUNDING.replace(" 5430  -25.3", " 54x0  -25.3"), "line 17: HGHT is '54x0'"),
])
def test_a_sounding_that_does_not_parse_names_the_line(tmp_path, capsys, text, words):
    src = tmp_path / "s.txt"
    src.write_text(text)
    assert words in fails(tmp_path, capsys, "--sounding", src)


@pytest.mark.parametrize("text,words", [
    ("height,direction_deg,speed_kt\n0,1,2\n", "names no unit"),
    ("height_ft,direction_deg,speed_kt\n0,180,6\n1000,x,9\n", "line 3"),
    ("height_ft,speed_kt\n0,6\n", "no direction column"),
    ("height_ft,direction_deg,speed_kt\n0,180,999\n", "line 2: speed is 999 kt"),
])
def test_a_csv_that_does_not_parse_names_the_line(tmp_path, capsys, text, words):
    src = tmp_path / "w.csv"
    src.write_text(text)
    assert words in fails(tmp_path, capsys, "--csv", src)


def test_the_request_url_is_kept_without_secrets():
    req = om.Request("forecast", "https://user:secret@customer-api.open-meteo.com/v1/forecast",
                     (("latitude", "1"), ("apikey", "s3cr3t"), ("models", "ukmo_seamless")))
    assert req.public_url() == "https://customer-api.open-meteo.com/v1/forecast?latitude=1&models=ukmo_seamless"
    assert "s3cr3t" in req.url() and "secret" not in req.public_url()
    assert urllib.parse.urlsplit(req.url()).query.count("apikey") == 1


def test_wind_into_a_copy_follows_the_same_output_rules_as_a_run(tmp_path, capsys):
    # an .xlsm written as .xlsx loses its macros (an .xlsx may not carry them); -o the book itself is refused
    import zipfile

    from driftsheet.excel.xlsm import xlsm_template_bytes
    src = tmp_path / "book.xlsm"
    src.write_bytes(xlsm_template_bytes())
    table = tmp_path / "winds.csv"
    table.write_text(synthetic.CSV_TABLE)
    out = tmp_path / "copy.xlsx"
    rc, _, err = cli("wind", src, "--csv", table, "-o", out, capsys=capsys)
    assert rc == 0, err
    with zipfile.ZipFile(out) as z:
        assert not any("vbaProject" in n for n in z.namelist())
        assert b"macroEnabled" not in z.read("[Content_Types].xml")
    before = digest(src)
    rc, _, err = cli("wind", src, "--csv", table, "-o", src, capsys=capsys)
    assert rc == 1 and "-o names the book itself" in err and digest(src) == before


def test_the_readmes_everyday_use_runs_as_written(tmp_path, open_meteo, capsys, monkeypatch):
    """Issue 21: the README's first steps, exactly as written, from a new book to a window."""
    import shlex

    from helpers import ROOT
    readme = (ROOT / "README.md").read_text()
    block = readme.split("## Everyday use\n\n", 1)[1].split("\n\n", 1)[0]
    commands = [shlex.split(line.split("#")[0].strip()) for line in block.splitlines()
                if line.strip().startswith("driftsheet")]
    assert [c[1] for c in commands] == ["new", "wind", "book.xlsx", "window"]
    monkeypatch.chdir(tmp_path)
    for c in commands:
        rc, out, err = cli(*c[1:], capsys=capsys)
        assert rc == 0, (c, err)
    assert "launch window of 6 hours" in out


def test_wind_stores_the_site_it_was_given_in_a_book_without_one(tmp_path, open_meteo, capsys, monkeypatch):
    """Issue 36: docs/winds.md's sequence, as written: a new book has no launch site; `wind --lat
    --lon` fetches for that site and stores it, says so, and the run's map then has it."""
    import shlex

    from helpers import ROOT
    page = (ROOT / "docs" / "winds.md").read_text()
    block = page.split("writes the paper's example with no launch site", 1)[1].split("\n\n", 2)[1]
    commands = [shlex.split(line.strip()) for line in block.splitlines() if line.strip().startswith("driftsheet")]
    assert [c[1] for c in commands] == ["new", "wind", "day.xlsx"] and "--kml" in commands[2]
    monkeypatch.chdir(tmp_path)
    for c in commands:
        rc, out, err = cli(*c[1:], capsys=capsys)
        assert rc == 0, (c, err)
        if c[1] == "wind":
            assert "the book had no launch site" in err and "now hold --lat 53 and --lon -1" in err
    def site(path):
        values = read_book_inputs(path, path.read_bytes()).values
        return values["launch_lat_deg"], values["launch_lon_deg"]
    assert site(tmp_path / "day.xlsx") == (53.0, -1.0)
    assert float(open_meteo.requests[0][1]["latitude"]) == 53.0 and float(open_meteo.requests[0][1]["longitude"]) == -1.0
    kml = (tmp_path / "day.kml").read_text()
    assert "<name>Pad</name>" in kml and "-1.0,53.0,0" in kml
    # a book with a site keeps it: --lat/--lon only choose where this fetch is for
    rc, out, err = cli("wind", tmp_path / "day.xlsx", "--lat", "54", "--lon", "-2", capsys=capsys)
    assert rc == 0 and "no launch site" not in err
    assert site(tmp_path / "day.xlsx") == (53.0, -1.0)


def test_winds_fetched_a_day_ahead_make_the_run_say_the_age_is_too_short(tmp_path, open_meteo, capsys):
    """Fetched now for 30 h from now: the book's default forecast_age_h of 6 h is at least a day
    short, and the run's warnings (console and Results area) say so with the age to type;
    typing 31 h silences it."""
    book = tmp_path / "b.xlsx"
    assert cli("new", book, "--lat", "53.0", "--lon", "-1.0", "--alt-ft", "300", "-q", capsys=capsys)[0] == 0
    from driftsheet import utc
    later = (utc.now().replace(minute=0, second=0, microsecond=0)      # the tests' clock, as the fetch reads it
             + _dt.timedelta(hours=31)).strftime("%Y-%m-%dT%H:00Z")
    assert cli("wind", book, "--time", later, "-q", capsys=capsys)[0] == 0
    rc, out, err = cli(book, "--points", 500, "--seed", 1, capsys=capsys)
    assert rc == 0, err
    note = [x for x in err.splitlines() if f"a forecast for {later}, fetched" in x]
    assert len(note) == 1 and "but the forecast age (forecast_age_h) is 6 h" in note[0]
    import re
    lead = float(re.search(r"([\d.]+) h ahead", note[0]).group(1))
    least = int(re.search(r"at least (\d+) h", note[0]).group(1))
    assert 29.9 <= lead <= 31.0 and least in (math.ceil(lead), math.ceil(lead) + 1)   # the lead is shown to 0.1 h
    wb = read_book(book)
    assert any(f"a forecast for {later}" in str(v) for v in _warning_cells(wb))
    set_cell(book, "forecast_age_h", 31)
    rc, out, err = cli(book, "--points", 500, "--seed", 1, capsys=capsys)
    assert rc == 0 and "fetched" not in err


def _warning_cells(wb):
    r, c = a1.rc(L.RESULTS.anchor)
    ws = wb[L.MAIN_SHEET]
    w0 = r + L.ResultsLayout.WARN_AT + 1
    return [ws.cell(w0 + i, c).value for i in range(L.WARNING_ROWS)]


def test_winds_fetched_for_another_launch_site_are_said_to_be_another_places(tmp_path, capsys, open_meteo):
    """The Forecast sheet keeps the site the winds were fetched for. A site typed again since
    (another field, or a typo mended) would fly the old place's winds under the forecast's
    name: a run and the window say so, with how far the sites lie apart; the same site
    (to its five written decimals) says nothing."""
    path = book(tmp_path)
    assert cli("wind", path, "--time", TIME, "--hours", 2, "-q", capsys=capsys)[0] == 0
    rc, out, err = cli(path, "--points", 300, "--seed", 1, "--no-save", capsys=capsys)
    assert rc == 0 and "another place's winds" not in err
    set_cell(path, "launch_lat_deg", 53.1)
    rc, out, err = cli(path, "--points", 300, "--seed", 1, "--no-save", capsys=capsys)
    # 0.1° of latitude at 53° N: 11.13 km on WGS84 (111.25 km a degree there), due north
    assert ("the 'Forecast' sheet's winds were fetched for the launch site at 53.00000, -1.00000, 750 ft AMSL; the "
            "book's site is now 53.10000, -1.00000, 750 ft AMSL (11.1 km, bearing 0° true from it): they are another "
            "place's winds. Fetch them again with `driftsheet wind book.xlsx`") in err
    rc, out, err = cli("window", path, "--points", 300, "--no-save", capsys=capsys)
    assert rc == 0 and "another place's winds" in err
    set_cell(path, "launch_lat_deg", 53.0)
    set_cell(path, "launch_alt_ft", 900.0)
    rc, out, err = cli(path, "--points", 300, "--seed", 1, "--no-save", capsys=capsys)
    assert "the book's site is now 53.00000, -1.00000, 900 ft AMSL: they are another place's winds" in err
    assert "edited by hand" not in err     # the rows are as written, for the site of then


def test_every_fact_of_a_forecast_sheet_fits_above_its_table(tmp_path, capsys, open_meteo):
    """With --atmosphere and --ensemble the Forecast sheet states more facts than the rows
    above FORECAST_TABLE_ROW hold: the table moves down below them (it stopped the command
    with 'cell A16 lies on the table'), and reads back whole, as a sheet whose table is at the
    old row still does."""
    from driftsheet.workbook.forecast_sheets import table_row
    assert [table_row(n) for n in (0, 13, 14, 15, 20)] == [L.FORECAST_TABLE_ROW] * 3 + [17, 22]
    path = book(tmp_path)
    rc, out, err = cli("wind", path, "--time", TIME, "--hours", 2, "--atmosphere", "--ensemble", "ecmwf_ifs025",
                       capsys=capsys)
    assert rc == 0, err
    stored = read_stored(path, path.read_bytes(), L.FORECAST_SHEET)
    labels = [k for k, _ in stored.provenance.items]
    assert {"Atmosphere set from the forecast", "Ensemble", "Grid point from the launch site", "Notes"} <= set(labels)
    assert stored.times == ["2026-12-14T10:00Z", "2026-12-14T11:00Z"]
    ws = read_book(path)[L.FORECAST_SHEET]
    head = table_row(len(labels))
    assert head > L.FORECAST_TABLE_ROW and [ws.cell(head, c).value for c in (1, 2)] == ["Valid time", "Member"]
    assert [ws.cell(r, 1).value for r in range(2, 2 + len(labels))] == labels      # every fact, above the table
    rc, out, err = cli(path, "--points", 300, "--seed", 1, "--no-save", capsys=capsys)
    assert rc == 0 and "Open-Meteo forecast ukmo_seamless, valid 2026-12-14T10:00Z" in out


def test_density_values_of_an_earlier_forecasts_hour_are_said_to_be_kept(tmp_path, capsys, open_meteo):
    """`wind --atmosphere` sets P0, T0 and rho0 from one hour's forecast. New winds fetched
    without it (another hour, or a sounding) leave those cells as they are: the command says
    from which hour they are, and the new Forecast sheet carries the fact on, so a later fetch
    says it too. The same hour again, or values typed since, say nothing."""
    from driftsheet.commands.wind import ATMOSPHERE_FACT, KEPT
    path = book(tmp_path)
    assert cli("wind", path, "--time", TIME, "--atmosphere", "-q", capsys=capsys)[0] == 0
    rc, out, err = cli("wind", path, "--time", TIME, "-q", capsys=capsys)          # the same hour: nothing to say
    assert rc == 0 and "still holds" not in err
    fact = read_stored(path, path.read_bytes(), L.FORECAST_SHEET).provenance.get(ATMOSPHERE_FACT)
    assert fact.endswith(KEPT) and f"valid {TIME}" in fact
    rc, out, err = cli("wind", path, "--time", "2026-12-14T12:00Z", "-q", capsys=capsys)
    assert ("the Atmospheric Density Model still holds the P₀, T₀ and ρ₀ that --atmosphere set from the forecast "
            f"valid {TIME}, not from these winds' hour: add --atmosphere to set it from this forecast, or type it") in err
    src = tmp_path / "sounding.txt"
    src.write_text(synthetic.SOUNDING)
    rc, out, err = cli("wind", path, "--sounding", src, "-q", capsys=capsys)        # carried on through a file
    assert f"forecast valid {TIME}, not from these winds' hour: type it for these winds' day" in err
    set_cell(path, "pressure_mb", 1005.0)                                            # typed since: the user's
    rc, out, err = cli("wind", path, "--time", TIME, "-q", capsys=capsys)
    assert rc == 0 and "still holds" not in err
    assert read_stored(path, path.read_bytes(), L.FORECAST_SHEET).provenance.get(ATMOSPHERE_FACT) is None
