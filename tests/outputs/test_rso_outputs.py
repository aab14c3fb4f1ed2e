"""What the RSO is handed: the results cells, the one-page report, and the maps."""
import json
import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from driftsheet.workbook import layout as L
from driftsheet import simulate
from driftsheet.model.geo import to_east_north
from driftsheet.model.inputs import Inputs, paper_example
from driftsheet.workbook.template import template_bytes

from helpers import cli, named_value
from helpers import read_book

SITE = (53.0, -1.0)
POLYGON = [[-2000, -1500], [-1200, -2200], [1500, -1800], [2200, 500], [800, 1800], [-1600, 1400]]


def rso_inputs(**changes):
    d = paper_example()
    d.update(apogee_offset_m=150.0, apogee_offset_bearing_deg=270.0, launch_lat_deg=SITE[0],
             launch_lon_deg=SITE[1], range_polygon=POLYGON, points=3000, seed=6)
    d.update(changes)
    return d


def rso_book(tmp_path, **changes):
    path = tmp_path / "rso.xlsx"
    path.write_bytes(template_bytes(Inputs.from_dict(rso_inputs(**changes))))
    return path


def test_rso_result_cells_equal_the_model(tmp_path, capsys):
    rule = dict(error_model="paper", advice_rule="cautious")
    path = rso_book(tmp_path, **rule)
    assert cli(path, "-q", capsys=capsys)[0] == 0
    wb = read_book(path)
    r = simulate(rso_inputs(**rule))
    d = r.to_dict()
    for line in L.RSO_LINES:
        want = line.value(r, None)
        got = named_value(wb, line.name)
        assert got == (pytest.approx(want, rel=1e-12) if isinstance(want, float) else want), line.name
    for col, _ in L.STATS_COLUMNS:
        assert named_value(wb, f"result_pad_range_{col}") == pytest.approx(d["pad_frame"]["scatter"]["range_m"][col])
    # the configured (paper) model clears this boundary; the forecast and the fully correlated
    # profile models do not, and with advice_rule cautious the advice follows the most cautious
    # (docs/MODEL.md "Advice by error model")
    risks = {x["model"]: x for x in d["advice_by_error_model"]}
    assert risks["paper"]["verdict"] == "go" and risks["profile"]["verdict"] == "no-go"
    assert named_value(wb, "result_error_model1") == "paper (the book's model)"
    assert named_value(wb, "result_error_model1_verdict") == "GO"
    assert [named_value(wb, f"result_error_model{i}") for i in (2, 3)] == ["forecast", "profile"]
    driver = r.decision.driver.model.key
    i = {"forecast": 2, "profile": 3}[driver]
    assert named_value(wb, f"result_error_model{i}_p") == pytest.approx(risks[driver]["p"], rel=1e-12)
    assert named_value(wb, f"result_error_model{i}_driver") == "yes"
    advice = named_value(wb, "result_advice")
    assert advice.startswith("Advice: NO-GO.") and f"Under the {driver} model, the most cautious" in advice
    # the Report sheet carries the one-page report as cells and a native chart, no picture
    with zipfile.ZipFile(path) as z:
        assert not any(n.startswith("xl/media/") for n in z.namelist())
    assert L.REPORT_SHEET in wb.sheetnames
    ws = wb[L.REPORT_SHEET]
    head = next(c for row in ws.iter_rows() for c in row if c.value == "NO-GO advised by the model")
    assert head.column == 1 and advice.startswith(ws.cell(head.row + 1, 1).value)


def test_boundary_and_pad_are_drawn_on_the_scatter_chart(tmp_path, capsys):
    path = rso_book(tmp_path)
    assert cli(path, "-q", capsys=capsys)[0] == 0
    wb = read_book(path)
    pts = wb[L.POINTS_SHEET]
    heads = [pts.cell(1, c).value for c in range(9, 20)]
    assert "Boundary east" in heads
    c = 9 + heads.index("Boundary east")
    be = [pts.cell(3 + i, c).value for i in range(len(POLYGON) + 1)]
    # the chart is in the sub-apogee frame: the boundary is shifted by the apogee offset (150 m west)
    np.testing.assert_allclose(be, [p[0] + 150.0 for p in POLYGON + POLYGON[:1]], atol=1e-6)


def test_report_pdf_is_two_readable_pages(tmp_path, capsys):
    """The decision on page 1, the tables that would not fit at 7 pt on page 2."""
    path = rso_book(tmp_path)
    pdf = tmp_path / "report.pdf"
    rc, out, err = cli(path, "--report", pdf, "-q", capsys=capsys)
    assert rc == 0, err
    assert shutil.which("pdftoppm"), "needs poppler-utils (apt-get install poppler-utils; .ci/run does)"
    subprocess.run(["pdftoppm", "-png", "-r", "40", str(pdf), str(tmp_path / "page")], check=True, timeout=120)
    pages = sorted(tmp_path.glob("page*.png"))
    assert len(pages) == 2
    from PIL import Image
    for page in pages:
        img = np.asarray(Image.open(page).convert("L"), dtype=float)
        assert img.std() > 20 and (img < 128).mean() > 0.01  # ink on the page, not blank


def test_kml_is_kml_2_2_in_lon_lat_order(tmp_path, capsys):
    path = rso_book(tmp_path)
    kml = tmp_path / "map.kml"
    assert cli(path, "--kml", kml, "-q", capsys=capsys)[0] == 0
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    root = ET.parse(kml).getroot()
    assert root.tag == "{http://www.opengis.net/kml/2.2}kml"
    marks = {pm.find("k:name", ns).text: pm for pm in root.iter("{http://www.opengis.net/kml/2.2}Placemark")}
    lon, lat, _ = map(float, marks["Pad"].find(".//k:coordinates", ns).text.split(","))
    assert (lon, lat) == (pytest.approx(SITE[1], abs=1e-7), pytest.approx(SITE[0], abs=1e-7))
    r = simulate(rso_inputs())
    lon, lat, _ = map(float, marks["Mean-pass touchdown"].find(".//k:coordinates", ns).text.split(","))
    e, n = to_east_north(SITE[0], SITE[1], lat, lon)
    assert e[0] == pytest.approx(r.rso.mean_pass_e, abs=0.1) and n[0] == pytest.approx(r.rso.mean_pass_n, abs=0.1)
    ring = [tuple(map(float, c.split(","))) for c in
            next(v for k, v in marks.items() if k.startswith("Range boundary")).find(".//k:coordinates", ns).text.split()]
    assert ring[0] == ring[-1] and len(ring) == len(POLYGON) + 1


def test_geojson_places_the_boundary_where_it_was_given(tmp_path, capsys):
    path = rso_book(tmp_path)
    gj = tmp_path / "map.geojson"
    assert cli(path, "--geojson", gj, "-q", capsys=capsys)[0] == 0
    d = json.loads(gj.read_text())
    assert d["type"] == "FeatureCollection"
    by = {f["properties"]["kind"]: f for f in d["features"]}
    assert by["pad"]["geometry"]["coordinates"] == [pytest.approx(SITE[1]), pytest.approx(SITE[0])]
    ring = np.array(by["boundary"]["geometry"]["coordinates"][0])
    e, n = to_east_north(SITE[0], SITE[1], ring[:, 1], ring[:, 0])
    np.testing.assert_allclose(np.column_stack([e, n])[:-1], POLYGON, atol=0.1)
    assert len(by["landings"]["geometry"]["coordinates"]) == 3000
    assert {f["properties"]["kind"] for f in d["features"]} >= {"ellipse", "circle", "mean_pass", "origin"}


def test_a_map_says_which_run_it_is_of(tmp_path, capsys):
    """A map opened on its own states the run's advice, the error model whose ellipses it
    draws, the winds, the passes and seed and its frame, as the run printed them."""
    import xml.etree.ElementTree as ET
    path = rso_book(tmp_path)
    gj, km = tmp_path / "map.geojson", tmp_path / "map.kml"
    rc, out, err = cli(path, "--geojson", gj, "--kml", km, "--json", "--no-save", "--seed", 4, capsys=capsys)
    assert rc == 0, err
    run = json.loads(out)
    facts = json.loads(gj.read_text())["driftsheet"]
    assert facts["Error model"] == run["model"]
    assert facts["Winds"] == "F214, the template's example (the paper's Figure 7)" and facts["Passes"] == f"{run['scatter']['points']:,}, seed 4"
    assert "ellipses are around the scatter mean" in facts["Frame"]
    about = ET.parse(km).getroot().find("{http://www.opengis.net/kml/2.2}Document/"
                                        "{http://www.opengis.net/kml/2.2}description").text
    assert f"Advice: {run['advice'].removeprefix('Advice: ')}" in about and f"Error model: {run['model']}" in about
    assert about.count("Advice:") == 1 and "Advice: Advice:" not in about    # issue 36: said once
    assert facts["Advice"] == run["advice"].removeprefix("Advice: ")


def _shoelace(ring) -> float:
    return sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(ring, ring[1:])) / 2


def test_every_map_polygon_is_a_closed_counterclockwise_ring(tmp_path, capsys):
    """RFC 7946 3.1.6: an exterior ring MUST run counterclockwise. The ellipses and circles
    are drawn by bearing (clockwise), and a range polygon may be typed either way: each is
    written counterclockwise, in the GeoJSON and the KML alike, holding the same vertices."""
    path = rso_book(tmp_path, range_polygon=POLYGON[::-1], p_main_fails_pct=2.0, drogue_diameter_in=24.0)
    gj, km = tmp_path / "map.geojson", tmp_path / "map.kml"
    assert cli(path, "--geojson", gj, "--kml", km, "-q", capsys=capsys)[0] == 0
    rings = {f["properties"]["name"]: f["geometry"]["coordinates"][0]
             for f in json.loads(gj.read_text())["features"] if f["geometry"]["type"] == "Polygon"}
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    kml_rings = {pm.find("k:name", ns).text: [tuple(map(float, c.split(",")))[:2] for c in
                                               pm.find(".//k:LinearRing/k:coordinates", ns).text.split()]
                 for pm in ET.parse(km).getroot().iter("{http://www.opengis.net/kml/2.2}Placemark")
                 if pm.find(".//k:LinearRing", ns) is not None}
    assert len(rings) >= 10 and set(rings) == set(kml_rings)
    for name, ring in list(rings.items()) + list(kml_rings.items()):
        assert tuple(ring[0]) == tuple(ring[-1]) and _shoelace(ring) > 0, name
    boundary = np.array(next(v for k, v in rings.items() if k.startswith("Range boundary")))
    e, n = to_east_north(SITE[0], SITE[1], boundary[:, 1], boundary[:, 0])
    got = {(round(a), round(b)) for a, b in zip(e, n)}
    assert got == {tuple(v) for v in POLYGON}


def test_map_without_a_launch_site_is_a_clear_error(tmp_path, capsys):
    path = rso_book(tmp_path, launch_lat_deg=None, launch_lon_deg=None, range_polygon=None, range_radius_m=2000)
    before = path.read_bytes()
    rc, out, err = cli(path, "--kml", tmp_path / "x.kml", "-q", capsys=capsys)
    assert rc == 1 and "latitude and longitude" in err and f"cell {L.input_cell('launch_lat_deg')}" in err
    assert path.read_bytes() == before and not (tmp_path / "x.kml").exists()


# ---------------------------------------------------------------------- failure modes (docs/MODEL.md "Failure modes")
FAILING = dict(drogue_diameter_in=24.0, drogue_cd=1.5, p_main_fails_pct=3.0, p_drogue_fails_pct=2.0,
               p_nothing_opens_pct=1.0)


def test_the_failure_mode_table_holds_each_modes_numbers(tmp_path, capsys):
    from driftsheet.workbook.plan import mode_values
    path = rso_book(tmp_path, **FAILING)
    rc, out, err = cli(path, capsys=capsys)
    assert rc == 0, err
    assert "If main only fails (drogue works), a chance of 3 %:" in out and "Combined    P(outside)" in out
    wb = read_book(path)
    r = simulate(rso_inputs(**FAILING))
    for key in L.MODE_KEYS:
        want = mode_values(r, key)
        for stem, *_ in L.MODE_ROWS:
            got = named_value(wb, f"result_{key}_{stem}")
            w = want.get(stem)
            assert got == (pytest.approx(w, rel=1e-12) if isinstance(w, float) else w), (key, stem)
    o = next(m for m in r.modes if m.key == "nothing_opens")
    assert named_value(wb, "result_nothing_opens_landing_energy_j") == pytest.approx(o.energy.mean_pass_j)
    # above the threshold, what to do (issue 39, item 2: it said only "ABOVE 20 J"): the radius
    # round the pad holding 99.7 % of that mode's landings, numpy's own quantile of their ranges
    keep = np.quantile(np.hypot(o.rso.pad_east_m, o.rso.pad_north_m), 0.997)
    assert named_value(wb, "result_nothing_opens_energy_verdict") == (
        f"{o.energy.text} J > 20 J: keep {keep:,.0f} m clear")
    nominal = named_value(wb, "result_energy_verdict")      # the Results' line: the nominal descent's
    assert r.rso.energy.above and nominal == (
        f"{r.rso.energy.text} J, above the 20 J threshold: keep people outside "
        f"{np.quantile(np.hypot(r.rso.pad_east_m, r.rso.pad_north_m), 0.997):,.0f} m of the pad "
        "(the 99.7 % circle) until it lands")
    assert named_value(wb, "result_combined_p_outside") == pytest.approx(r.combined.p, rel=1e-12, abs=1e-15)
    assert named_value(wb, "result_combined_p_outside_ci_high") == pytest.approx(r.combined.ci_high, rel=1e-12)
    # the RSO lines above the table (radii, touchdown, P(outside)) say they are the nominal descent's
    row, col = L.RESULTS._at(L.ResultsLayout.RSO_AT, 0)
    assert wb[L.MAIN_SHEET].cell(row, col).value == (
        "For the RSO: around the pad and the range (the nominal descent's, every chute opening; each failure "
        "mode's is in the failure-mode table)")
    # each mode's landings are their own series, in their own colour, on the scatter chart
    with zipfile.ZipFile(path) as z:
        chart = next(z.read(n).decode() for n in z.namelist() if n.startswith("xl/charts/")
                     and "Landing scatter" in z.read(n).decode())
    from driftsheet.outputs.style import COLOURS
    for label, key in (("Main only fails (drogue works), a chance of 3 %", "main_fails"),
                       ("Drogue only fails (main works), a chance of 2 %", "drogue_fails"),
                       ("Both fail (nothing opens), a chance of 1 %", "nothing_opens")):
        i = chart.index(f"<c:v>{label}</c:v>")
        assert f'srgbClr val="{COLOURS[key]}"' in chart[i:chart.index("</c:ser>", i)]
    assert "Nominal landings" in chart


def test_the_jsons_probability_outside_is_labelled_and_never_worded_as_an_advice_it_is_not():
    """``probability_outside`` is the nominal descent's share under the book's model. Alone it
    is the advice's figure; with failure modes the advice follows the combined figure, so it
    carries no advice of its own (a script could take its verdict for the run's)."""
    r = simulate(rso_inputs(points=1000))
    alone = r.to_dict()
    po = alone["probability_outside"]
    assert (po["descent"], po["model"], po["decides"], po["advice"]) == ("nominal", "forecast", True,
                                                                         r.rso.outside.advice)
    assert po["verdict"] == alone["verdict"] and "note" not in po
    r = simulate(rso_inputs(points=1000, **FAILING))
    d = r.to_dict()
    po = d["probability_outside"]
    assert (po["decides"], po["advice"]) == (False, None)
    assert po["p"] == r.rso.outside.p and po["p"] != d["combined_probability_outside"]["p"]
    assert po["note"].endswith("follow combined_probability_outside (all descents, weighted by their chances)")
    # a small forecast error: the paper's one-error-a-column model is the more cautious, and decides
    cautious = simulate(rso_inputs(points=1000, advice_rule="cautious", sigma_deep_ms=0.3, sigma_local_ms=0.3),
                        compare_models=True).to_dict()
    driver = next(m for m in cautious["advice_by_error_model"] if m["drives_advice"])
    po = cautious["probability_outside"]
    assert driver["model"] == "profile" and (po["decides"], po["advice"]) == (False, None)
    assert po["note"].endswith("follow the profile model (advice_rule cautious: advice_by_error_model)")


def test_with_no_failure_probabilities_the_table_says_so(tmp_path, capsys):
    path = rso_book(tmp_path)
    assert cli(path, "-q", capsys=capsys)[0] == 0
    wb = read_book(path)
    # a new book's chances are blank: not given, never 0 (issue 36)
    assert named_value(wb, "result_main_fails_p_outside") == "not flown: chance not given"
    assert named_value(wb, "result_combined_probability") == "no failure chances"
    assert named_value(wb, "result_main_fails_probability") == "not given"


def test_each_modes_ellipses_are_on_the_maps(tmp_path, capsys):
    path = rso_book(tmp_path, **FAILING)
    gj, kml = tmp_path / "map.geojson", tmp_path / "map.kml"
    assert cli(path, "--geojson", gj, "--kml", kml, "-q", capsys=capsys)[0] == 0
    feats = json.loads(gj.read_text())["features"]
    r = simulate(rso_inputs(**FAILING))
    for o in r.modes[1:]:
        rings = [f for f in feats if f["properties"]["kind"] == o.key and f["geometry"]["type"] == "Polygon"]
        assert len(rings) == 3
        # the 99.7 % ellipse's ring lies at the model's distance from the mode's scatter mean
        ring = np.array(rings[-1]["geometry"]["coordinates"][0])
        e, n = to_east_north(SITE[0], SITE[1], ring[:, 1], ring[:, 0])
        st = o.rso.pad_stats
        d = np.hypot(e - st.mean_east_m, n - st.mean_north_m)
        el = st.ellipses[-1]
        assert d.max() == pytest.approx(el.semi_major_m, rel=1e-3) and d.min() == pytest.approx(el.semi_minor_m,
                                                                                                rel=1e-2)
    names = [pm.find("{http://www.opengis.net/kml/2.2}name").text
             for pm in ET.parse(kml).getroot().iter("{http://www.opengis.net/kml/2.2}Placemark")]
    assert "Both fail (nothing opens): 99.7 % ellipse" in names
    assert "Main only fails (drogue works): mean-pass touchdown" in names


@pytest.mark.parametrize("sample", ["launch-window.xlsx", "paper-example.xlsx"])
def test_the_reports_legend_covers_no_landing(sample):
    """Issue 21, item 5: the legend sits where no landing is, the failure modes in strong
    colours, and with a boundary the containment ellipses, not pad-centred circles."""
    import numpy as np

    from driftsheet.outputs.figures import plt
    from driftsheet.outputs.rso_page import _points_in, report_figure
    from driftsheet.workbook.reader import read_book_inputs
    from helpers import ROOT
    path = ROOT / "samples" / sample
    r = simulate(Inputs.from_dict(read_book_inputs(path, path.read_bytes()).values), points=4000, seed=1)
    fig = report_figure(r, "2026-01-01 00:00:00", sample)
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        ax = next(a for a in fig.axes if a.get_title().startswith("Where it lands"))
        legend = ax.get_legend()
        points = np.concatenate([c.get_offsets() for c in ax.collections])
        assert _points_in(legend.get_window_extent(renderer), ax.transData.transform(points)) == 0
        assert all(c.get_alpha() >= 0.8 for c in ax.collections)
        assert "ellipses holding" in ax.get_title()
        # the one circle round the pad is the 99.7 % radius, named as the "how far" figure
        circles = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
        assert len(circles) == 1 and circles[0].get_label().startswith("how far: 99.7 % within")
        assert np.hypot(*circles[0].get_xydata().T) == pytest.approx(r.rso.radii[0.997], rel=1e-9)
        # the legend is below the map, clear of the axes (over no data at all)
        assert not legend.get_window_extent(renderer).overlaps(ax.get_window_extent(renderer))
        # failure modes beneath the nominal landings
        clouds = {c.get_label(): c.get_zorder() for c in ax.collections}
        nominal = next(z for k, z in clouds.items() if "landings (" in k)
        assert all(z < nominal for k, z in clouds.items() if "landings (" not in k)
    finally:
        plt.close(fig)


def test_the_zoomed_inset_has_axes_and_the_map_a_north_arrow_and_a_scale_bar():
    """Issue 39: the inset had no axis labels; the map had no north arrow and no scale. On a
    long drift (the landings small against the map) the inset has its own labelled axes, and
    it, the scale bar and the north arrow sit in corners free of landings and of each other."""
    from matplotlib.offsetbox import AnchoredOffsetbox

    from driftsheet.outputs.figures import plt
    from driftsheet.outputs.map_marks import nice_length, points_in
    from driftsheet.outputs.rso_page import report_figure
    from driftsheet.model.inputs import paper_example
    d = paper_example()   # a strong westerly: the landings far east, small against the circle
    d.update(f214_input=[[0.75, 250, 0, 30], [10, 250, 0, 45], [24, 260, 0, 60]], launch_alt_ft=750.0)
    r = simulate(Inputs.from_dict(d), points=2000, seed=1)
    fig = report_figure(r, "2026-01-01 00:00:00", "far.xlsx")
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        ax = next(a for a in fig.axes if a.get_title().startswith("Where it lands"))
        insets = list(ax.child_axes)
        assert len(insets) == 1, "the landings are small against the axes: an inset is drawn"
        inset = insets[0]
        assert (inset.get_xlabel(), inset.get_ylabel()) == ("east (m)", "north (m)")
        bars = [a for a in ax.artists if isinstance(a, AnchoredOffsetbox)]
        assert len(bars) == 1
        x0, x1 = ax.get_xlim()
        assert bars[0].get_children()[0].get_children()[0].get_children()[0].get_width() == nice_length(x1 - x0)
        arrow = next(t for t in ax.texts if t.get_text() == "N")
        xy = ax.transData.transform(np.column_stack([r.rso.pad_east_m[:2000], r.rso.pad_north_m[:2000]]))
        for box in (inset.get_tightbbox(renderer), bars[0].get_window_extent(renderer),
                    arrow.get_window_extent(renderer)):
            assert points_in(box, xy) == 0
        assert not inset.get_tightbbox(renderer).overlaps(bars[0].get_window_extent(renderer))
    finally:
        plt.close(fig)


def test_the_scale_bar_is_a_round_length_near_a_fifth_of_the_map():
    from driftsheet.outputs.map_marks import nice_length
    assert [nice_length(s) for s in (7000.0, 5000.0, 2400.0, 90.0, 3.0)] == [1000.0, 1000.0, 200.0, 10.0, 1.0]
