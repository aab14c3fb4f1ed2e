"""Issue 39, item 4: every native chart of the window and limits sheets shows every hour and
every point. The axis bounds were written to 17 digits (46550.333333333336) while the cells
hold 15 (46550.3333333333): the first and last hours fell outside the axis, and a radius above
an axis Excel chose ran off it. Every P(outside) chart draws its threshold."""
import re
import zipfile

import openpyxl
import pytest

from helpers import ROOT, cli


@pytest.fixture(scope="module")
def book(tmp_path_factory):
    path = tmp_path_factory.mktemp("bounds") / "both.xlsx"
    assert cli("window", ROOT / "samples" / "launch-window.xlsx", "-o", path, "--points", 200, "-q")[0] == 0
    assert cli("limits", path, "--points", 200, "--to", "2027-06-12T10:00Z", "-q")[0] == 0   # 08:00 to 10:00
    return path


def charts_of(path):
    """Each chart part's title, its series (title, x range, y range) and its axes' bounds."""
    out = []
    with zipfile.ZipFile(path) as z:
        for name in sorted(n for n in z.namelist() if re.match(r"xl/charts/chart\d+\.xml$", n)):
            xml = z.read(name).decode()
            title = re.search(r"<a:t>([^<]+)</a:t>", xml).group(1)
            series = re.findall(r"<c:tx><c:v>([^<]*)</c:v></c:tx>.*?<c:xVal><c:numRef><c:f>([^<]+)</c:f>.*?"
                                r"<c:yVal><c:numRef><c:f>([^<]+)</c:f>", xml)
            axes = []
            for ax in re.findall(r"<c:valAx>(.*?)</c:valAx>", xml):
                lim = dict(re.findall(r'<c:(min|max) val="([^"]*)"/>', ax))
                axes.append({k: v for k, v in lim.items()})
            out.append((title, series, axes))
    return out


def values(wb, ref):
    sheet, cells = ref.rsplit("!", 1)
    ws = wb[sheet.strip("'").replace("''", "'")]
    rows = ws[cells.replace("$", "")]
    vals = [c.value for row in rows for c in row]
    from openpyxl.utils.datetime import to_excel
    return [to_excel(v) if hasattr(v, "timestamp") else v for v in vals]


def test_every_point_of_the_window_and_limits_charts_is_inside_its_axes(book):
    wb = openpyxl.load_workbook(book)
    charts = [c for c in charts_of(book) if "hour" in c[0] or "apogee" in c[0]]
    assert {c[0] for c in charts} == {"P(landing outside the range) by hour", "Touchdown range from the pad by hour",
                                      "P(outside) against apogee", "Apogee limit by hour"}
    for title, series, (x_axis, y_axis) in charts:
        assert set(x_axis) == {"min", "max"} and set(y_axis) == {"min", "max"}, title
        for key in ("min", "max"):   # the cells' own rounding: no bound of 16 or 17 digits
            assert len(re.sub(r"[^\d]", "", x_axis[key]).lstrip("0")) <= 15, (title, x_axis)
        x0, x1, y0, y1 = (float(a[k]) for a in (x_axis, y_axis) for k in ("min", "max"))
        for name, xr, yr in series:
            for x, y in zip(values(wb, xr), values(wb, yr)):
                if x is None or y is None:
                    continue
                # a point strictly inside; the threshold's line from one end of the axis to the other
                assert x0 < x < x1 or (name.startswith("Threshold") and x0 - 1e-9 <= x <= x1 + 1e-9), (title, name, x)
                assert y0 <= y <= y1, (title, name, y, y1)


def test_every_hour_is_on_the_time_axes(book):
    """The window's twelve hours from 08:00 to 19:00 (the limits' three to 10:00): the first and
    last inside, an hour's tick clear of each edge (they were the ones missing)."""
    wb = openpyxl.load_workbook(book)
    for title, series, (x_axis, _) in charts_of(book):
        if "hour" not in title:
            continue
        xs = [x for x in values(wb, series[0][1]) if x is not None]
        assert len(xs) == (3 if title.startswith("Apogee") else 12), title
        assert float(x_axis["min"]) == pytest.approx(min(xs) - 1 / 24, abs=1e-9)
        assert float(x_axis["max"]) == pytest.approx(max(xs) + 1 / 24, abs=1e-9)


def test_every_p_outside_chart_draws_its_threshold(book):
    wb = openpyxl.load_workbook(book)
    pct = 1.0   # the sample's outside_threshold_pct
    p_charts = [c for c in charts_of(book) if c[0].startswith("P(")]
    assert len(p_charts) == 2
    for title, series, (x_axis, y_axis) in p_charts:
        line = [s for s in series if s[0] == "Threshold 1 %"]
        assert len(line) == 1, (title, [s[0] for s in series])
        _, xr, yr = line[0]
        assert values(wb, yr) == [pct / 100] * 2
        assert values(wb, xr) == pytest.approx([float(x_axis["min"]), float(x_axis["max"])], abs=1e-9)
        assert float(y_axis["max"]) > pct / 100          # the line is in view


def test_the_threshold_line_reads_clear_of_the_baseline(book):
    """Issue 39, item 3: on a 0 to 100 % linear axis the 1 % threshold lay on the baseline. The
    P(outside) charts' axis is logarithmic from a tenth of the threshold (0.1 %) to the decade
    above the highest 95 % bound: the line stands a third of the way up or more, its ticks
    read 0.1 %, 1 %, 10 %, 100 %. Each point drawn is its cell's value, one under the axis's
    foot (a P(outside) of 0) drawn at the foot, where the log axis can reach it."""
    import math

    from driftsheet.workbook import layout as L
    from driftsheet.workbook.window_sheet import HEADER
    wb = openpyxl.load_workbook(book)
    foot, pct = 0.001, 0.01
    with zipfile.ZipFile(book) as z:
        xmls = [z.read(n).decode() for n in z.namelist() if re.match(r"xl/charts/chart\d+\.xml$", n)]
    p_charts = [c for c in charts_of(book) if c[0].startswith("P(")]
    assert len(p_charts) == 2
    ws = wb[L.WINDOW_SHEET]
    hours = {}    # the window's table: each hour's P(outside) and 95 % high, as the cells hold them
    for row in ws.iter_rows(min_row=L.WINDOW_TABLE_ROW + 2, max_row=L.WINDOW_TABLE_ROW + 13, values_only=True):
        from openpyxl.utils.datetime import to_excel
        hours[round(to_excel(row[0]), 6)] = (row[HEADER.index("P(outside) (model)")], row[HEADER.index("95 % high")])
    for title, series, (_, y_axis) in p_charts:
        xml = next(x for x in xmls if f"<a:t>{title}</a:t>" in x)
        scaling = re.findall(r"<c:scaling>(.*?)</c:scaling>", xml)[1]
        assert '<c:logBase val="10"/>' in scaling, title
        lo, hi = float(y_axis["min"]), float(y_axis["max"])
        assert lo == pytest.approx(foot) and hi == 1.0, (title, lo, hi)    # the sample's hours reach 98 %
        assert (math.log10(pct) - math.log10(lo)) / (math.log10(hi) - math.log10(lo)) >= 1 / 3 - 1e-9
        drawn = {name: (values(wb, xr), values(wb, yr), yr) for name, xr, yr in series}
        assert max(drawn["95 % high"][1]) > 0.5 and min(drawn["P(outside)"][1]) >= foot
        for name, col in (("P(outside)", 0), ("95 % high", 1)):
            xs, ys, yr = drawn[name]
            if title.endswith("by hour"):
                typed = [hours[round(x, 6)][col] for x in xs]
            else:   # the trials' table, row for row: P(outside) in B, the 95 % high in D
                rows = yr.split("!")[1].replace("$", "")
                typed = values(wb, f"Limits!{rows.replace('I', 'B').replace('J', 'D')}")
            assert ys == pytest.approx([max(v, foot) for v in typed], abs=1e-12), (title, name)
            if name == "P(outside)" and not title.endswith("by hour"):    # the low apogees' 0 drawn at the foot
                assert any(v < foot for v in typed), title
