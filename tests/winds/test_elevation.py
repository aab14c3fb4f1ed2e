"""The launch site's altitude goes to Open-Meteo as ``elevation`` (issue 18, item 5): the 10 m
wind and the 2 m temperature are downscaled to the site, levels under the model's own ground
are left out, and a grid cell far from the site's height is said so."""
import openpyxl
import pytest

import synthetic
from driftsheet.model.inputs import Inputs
from driftsheet.units import FT
from driftsheet.workbook import layout as L
from driftsheet.workbook.forecast_sheets import read_stored
from driftsheet.workbook.reader import read_book_inputs

from helpers import cli
from test_forecast import TIME, book


def test_a_low_site_under_a_higher_grid_cell(tmp_path, capsys, open_meteo):
    site_ft = 50.0                       # 15 m AMSL, under the synthetic grid cell's 120 m
    path = book(tmp_path, launch_alt_ft=site_ft)
    rc, out, err = cli("wind", path, "--time", TIME, "--atmosphere", capsys=capsys)
    assert rc == 0, err
    (_, q), (_, grid) = open_meteo.requests
    assert q["elevation"] == f"{site_ft * FT:.1f}" and grid["elevation"] == "nan"
    # 1000 hPa (111 m) lies above the site but under the model's 120 m ground: not a row
    assert synthetic.height_m(1000) > site_ft * FT and synthetic.height_m(1000) < synthetic.ELEVATION
    assert "1 level under the model's own ground (its grid cell averages 120 m AMSL) was left out" in err
    assert "1000 hPa" in err
    inp = Inputs.from_dict(read_book_inputs(path, path.read_bytes()).values)
    rows = sorted(inp.f214_input, key=lambda r: r.alt_kft)
    assert all(r.alt_kft * 1000 * FT >= synthetic.ELEVATION for r in rows[1:])
    # the site's row is the 10 m wind downscaled to the site, not to the grid cell
    speed, direction = synthetic.wind(round(site_ft * FT, 1) + 10.0)
    assert (rows[0].alt_kft, rows[0].heading_deg, rows[0].speed_kt) == (0.05, round(direction, 1), round(speed, 1))
    assert "the model's grid cell averages 120 m AMSL, the launch site is at 15 m (105 m lower)" in err
    # the 2 m temperature at the site, carried down to sea level by the lapse rate
    t_site = round(9.5 - 0.0065 * (round(site_ft * FT, 1) - synthetic.ELEVATION), 2)
    assert inp.temp0_k == pytest.approx(t_site + 273.15 + 0.008 * site_ft * FT, abs=0.006)
    prov = read_stored(path, path.read_bytes(), L.FORECAST_SHEET).provenance
    assert prov.get("Surface values for (m AMSL)") == round(site_ft * FT, 1)
    assert prov.get("Model grid cell's ground (m AMSL)") == synthetic.ELEVATION


def test_a_site_near_the_grid_cells_height_gets_no_note(tmp_path, capsys, open_meteo):
    path = book(tmp_path, launch_alt_ft=120 / FT + 60)   # 138 m: 18 m above the grid cell
    rc, out, err = cli("wind", path, "--time", TIME, capsys=capsys)
    assert rc == 0 and "grid cell averages" not in err and "under the model's own ground" not in err
    ws = openpyxl.load_workbook(path)[L.FORECAST_SHEET]
    assert ws["A1"].value.startswith("Where the winds came from")
