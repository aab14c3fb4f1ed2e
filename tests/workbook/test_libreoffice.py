"""Every produced workbook opens in LibreOffice (headless): it converts to PDF, and every
chart comes back with data points, so LibreOffice really parsed its series; and every sheet of
every book driftsheet writes prints whole at its print scale, no type under 7 pt (issue 39)."""
import re
import shutil
import zipfile

import pytest

from driftsheet.outputs.style import COLOURS
from driftsheet.workbook import layout as L
from helpers import CONVERT_FILTERS, ROOT, cli, lo_convert

pytestmark = pytest.mark.libreoffice

SAMPLES = sorted(p for p in (ROOT / "samples").glob("*.xlsx")
                 if not p.name.startswith("flights"))  # flights-*.xlsx are for calibration


WINDOW = "window.xlsx"           # the launch window sheet and its charts
BOTH = "both.xlsx"               # the window and the limits sheets in one book
FLIGHTS = "flights.xlsx"         # recorded flights and their Verification sheet
CUT = "cut.xlsx"                 # a sheet that prints a text cut and small type: the check must see them
ROUND_TRIP = 'xlsx:Calc MS Excel 2007 XML'


@pytest.fixture(scope="module")
def produced(tmp_path_factory):
    """Every sample's results book, the window book and the window-and-limits book, each
    loaded once by the session's LibreOffice and saved from it as PDF (pdf/) and (but the
    window-and-limits book) as .xlsx (roundtrip/). The charts' checks hold at any number of points from ten up; 500 keeps
    LibreOffice's drawing of the scatter short."""
    d = tmp_path_factory.mktemp("lo")
    books = []
    for s in SAMPLES:
        out = d / f"{s.stem}-results.xlsx"
        assert cli(s, "-o", out, "--points", 500, "--seed", 1, "-q") == (0, "", "")
        books.append(out)
    window, both = d / WINDOW, d / BOTH
    assert cli("window", ROOT / "samples" / "launch-window.xlsx", "-o", window, "--points", 500, "-q")[0] == 0
    shutil.copy(window, both)    # the same command's output, byte for byte: flown once
    assert cli("limits", both, "--area-radius", 500, "--points", 500, "-q")[0] == 0
    flights = d / FLIGHTS
    assert cli("verify", ROOT / "samples" / "flights-synthetic.xlsx", "-o", flights, "-q")[0] == 0
    cut = _cut_book(d / CUT)
    # the window-and-limits book is only printed: no test reads its round trip
    p = convert(d, books + [window], ["pdf", ROUND_TRIP], ["pdf", "roundtrip"], pdf_only=[both, flights, cut])
    return d, books, p


#: The Verification sheet's per-flight rows as they printed before c4807f1 (review of issue 39):
#: the model's name in a column 10 wide, unwrapped, a number beside it, so "forecast, Ga";
#: the models' table above held the same name whole, and the page held "Gaussian" after it.
OLD_VERIFICATION_ROWS = [["forecast, Gaussian", 2, 2], ["R3320833", "forecast, Gaussian", 7448.2],
                         ["Gaussian tails", None, None]]


def _cut_book(path):
    """A book of one sheet of driftsheet's making that prints badly: a long text beside a
    filled cell (cut at it), a title in 5 pt type, and the Verification sheet's old rows (a
    name cut by the number beside it)."""
    from driftsheet.workbook.cells import Cell, Sheet
    from driftsheet.xlsx.package import new_package
    from driftsheet.workbook.looks import LOOKS
    from driftsheet.xlsx.styles import BASE_STYLESHEET, Look
    from driftsheet.workbook.template import package_bytes
    from driftsheet.workbook.writer import StylesPart, write_sheet
    LOOKS["tiny"] = Look(size=5)
    try:
        pkg = new_package("driftsheet", BASE_STYLESHEET)
        styles = StylesPart(pkg)
        old = [Cell(4 + i, 1 + j, v, "#,##0" if isinstance(v, float) else "General", "label")
               for i, row in enumerate(OLD_VERIFICATION_ROWS) for j, v in enumerate(row) if v is not None]
        write_sheet(pkg, Sheet("Cut", [Cell(1, 1, "in five-point type", style="tiny"),
                                       Cell(2, 1, "a long line of text that runs into its neighbour", style="note"),
                                       Cell(2, 2, "neighbour")] + old, widths={1: 18, 2: 10, 3: 10},
                               print_setup=L.PrintSetup(False, 1, 1)), styles)
        styles.save()
        path.write_bytes(package_bytes(pkg))
    finally:
        del LOOKS["tiny"]
    return path


def test_there_are_samples():
    names = {p.name for p in SAMPLES}
    assert {"paper-example.xlsx", "cpr-18000ft-drogue.xlsx", "motor-ejection-3000ft.xlsx"} <= names


def convert(d, books, fmts, folders, pdf_only=()):
    """Each book in every format (soffice --convert-to's EXT[:filter]) into its folder of ``d``,
    and each of ``pdf_only`` as PDF into pdf/, in one call to the session's office."""
    jobs = [(b, [(d / folder / f"{b.stem}.{fmt.split(':')[0]}", fmt.split(":", 1)[1] if ":" in fmt
                  else CONVERT_FILTERS[fmt]) for fmt, folder in zip(fmts, folders)]) for b in books]
    jobs += [(b, [(d / "pdf" / f"{b.stem}.pdf", CONVERT_FILTERS["pdf"])]) for b in pdf_only]
    p = lo_convert(jobs)
    assert p.returncode == 0, p.stderr
    return p


def test_workbooks_convert_to_pdf(produced):
    d, books, p = produced
    out = d / "pdf"
    for b in books:
        pdf = out / f"{b.stem}.pdf"
        assert pdf.exists() and pdf.stat().st_size > 10_000, p.stdout + p.stderr
        assert len(re.findall(rb"/Type\s*/Page[^s]", pdf.read_bytes())) >= 4  # at least one page a sheet


def test_charts_are_parsed_with_their_data(produced):
    d, books, _ = produced
    out = d / "roundtrip"
    for b in books:
        with zipfile.ZipFile(out / b.name) as z:
            charts = [z.read(n).decode() for n in z.namelist() if re.match(r"xl/charts/chart\d+\.xml", n)]
        assert len(charts) == 6, b.name  # the scatter, two wind plots, two descent plots, the Report's
        for xml in charts:
            pts = re.findall(r"<c:pt idx=\"\d+\"><c:v>([^<]+)</c:v>", xml)
            assert len(pts) >= 10, (b.name, xml[:300])
        titles = " ".join(re.findall(r"<a:t>([^<]+)</a:t>", " ".join(charts)))
        for t in ("Landing scatter", "Wind speed", "Wind direction", "Descent time", "Descent velocity"):
            assert t in titles


def test_the_wind_profile_charts_show_the_flights_heights(produced):
    """Issue 39, item 3, on the native charts of Plot 1 (the report's profile was scaled, the
    sheet's ran to 30,000 ft for a 10,300 ft flight, and drew the wind held above the table's
    top as the solid "Interpolated" line): each sample's altitude axis runs from the ground,
    rounded down to a tick, to apogee + 10 % of the flight's height, rounded up to one; the
    interpolated line holds only heights between the F214 table's lowest row and its top; the
    held wind, where the axis passes the table, is a grey dashed series named so, meeting the
    line at the table's top; every 100 ft from the ground to the axis's top is on one or the
    other; the F214 rows drawn are those inside the axis; every point is inside the axis (and
    LibreOffice parsed them: the test above)."""
    from helpers import named_value, read_book
    from test_chart_bounds import charts_of, values
    d, books, _ = produced
    held_seen = 0
    for b in books:
        wb = read_book(b)
        ground, apogee = named_value(wb, "launch_alt_ft"), named_value(wb, "apogee_ft") + named_value(wb, "launch_alt_ft")
        ws = wb[L.WIND_SHEET]
        rows = [r for r in ws.iter_rows(min_row=3, max_col=2, values_only=True) if isinstance(r[1], (int, float))]
        table = sorted(float(r[1]) for r in rows)       # the F214 rows' altitudes (ft AMSL), column B
        with zipfile.ZipFile(b) as z:
            xmls = {n: z.read(n).decode() for n in z.namelist() if re.match(r"xl/charts/chart\d+\.xml$", n)}
        wind = [c for c in charts_of(b) if c[0].startswith("Wind ")]
        assert len(wind) == 2, b.name
        for title, series, axes in wind:
            x_axis, y_axis = axes
            y0, y1 = float(y_axis["min"]), float(y_axis["max"])
            xml = next(x for x in xmls.values() if f"<a:t>{title}</a:t>" in x)
            step = float(re.findall(r'<c:majorUnit val="([^"]+)"/>', xml)[-1])
            top = apogee + 0.1 * (apogee - ground)
            assert y0 <= ground < y0 + step and top <= y1 < top + step, (b.name, title, y0, y1, step)
            assert y0 % step == 0 and y1 % step == 0 and 4 <= (y1 - y0) / step <= 12, (b.name, title)
            heights = set()
            for name, xr, yr in series:
                xs, ys = values(wb, xr), values(wb, yr)
                assert all(y0 <= y <= y1 for y in ys), (b.name, title, name)
                if x_axis:
                    assert all(float(x_axis["min"]) <= x <= float(x_axis["max"]) for x in xs), (b.name, title, name)
                ser = re.search(r"<c:ser>(?:(?!</c:ser>).)*?<c:v>" + re.escape(name) + r"</c:v>.*?</c:ser>", xml,
                                re.S).group(0)
                if name == "F214 rows":
                    assert sorted(ys) == [a for a in table if y0 <= a <= y1], (b.name, title)
                    continue
                assert ys == [ys[0] + 100 * i for i in range(len(ys))], (b.name, title, name)   # a run of rows
                heights |= set(ys)
                if name == "Interpolated (100 ft)":
                    assert table[0] <= min(ys) and max(ys) <= table[-1], (b.name, title)
                    assert "prstDash" not in ser
                else:
                    where = "above the table's top" if ys[0] >= table[-1] else "below the lowest row"
                    assert name.startswith(f"Held {where}") and name.endswith("no data"), name
                    assert ys[0] == table[-1] if where.startswith("above") else ys[-1] == min(table[0], y1)
                    assert '<a:prstDash val="dash"/>' in ser and COLOURS["held"] in ser, (b.name, name)
                    held_seen += 1
            first = -(-ground // 100) * 100
            assert heights == {first + 100 * i for i in range(int((y1 - first) // 100) + 1)}, (b.name, title)
    assert held_seen >= 2   # the paper's example flies past its table's top (24,750 ft AMSL): both charts


def test_the_launch_window_sheet_and_its_charts_open(produced):
    d, _, _ = produced
    with zipfile.ZipFile(d / "roundtrip" / WINDOW) as z:
        charts = [z.read(n).decode() for n in z.namelist() if re.match(r"xl/charts/chart\d+\.xml", n)]
    assert len(charts) == 2
    for xml in charts:  # 12 hours, two series each, every value read back from the sheet
        assert len(re.findall(r"<c:pt idx=\"\d+\"><c:v>([^<]+)</c:v>", xml)) >= 2 * 12
    titles = " ".join(re.findall(r"<a:t>([^<]+)</a:t>", " ".join(charts)))
    assert "P(landing outside the range) by hour" in titles and "Touchdown range from the pad by hour" in titles


def test_the_print_check_sees_a_cut_text_and_small_type(produced):
    """The check below is not blind: a text cut by its neighbour and a 5 pt title are seen."""
    from printed import printing_problems
    d, _, _ = produced
    found = printing_problems(d / CUT, d / "pdf" / "cut.pdf")
    # cut by its neighbour: drawn under a clip, or (as here) its hidden end not drawn at all
    assert any("printed cut: 'a long line" in p or "Cut!A2 not printed: 'a long line" in p for p in found), found
    assert any(": 5.0 pt: in" in p for p in found), found
    # beside a number LibreOffice draws "forecast, Ga" with no clip, the name whole a row above
    # and "Gaussian" after it on the page: the cell's room shows the cut (issue 39, item 5)
    assert any(p.startswith("Cut!B5 cut by its neighbour: 'forecast, Gaussian'") for p in found), found
    assert not any("Cut!A4" in p for p in found), found      # the same name whole in its wider column


def test_every_sheet_of_every_book_prints_whole_at_7_pt_or_more(produced):
    """Issue 39, item 1 and 5: each sample's results book (the inputs and Results, the plots,
    Landing Points, the Report sheet), the window's and the limits' sheets and the
    Verification sheet, at their print scales as LibreOffice prints them: no type under 7 pt
    (with Calibri's metrics), no text cut by a neighbour or the page's edge, no '###', every
    text cell of a print area on its sheet's pages (the Limits sheet printed at 5.9 pt with its
    best pad cut; Input & Output cut the advice and the notes; the window's charts and the
    verification table printed at 6.5 and 6 pt). The results books hold every sheet of every
    bundled sample, each one-line text measured against its room too (printed.cut_by_neighbours:
    the Verification sheet printed "forecast, Ga", unseen)."""
    from helpers import calibri_metrics
    from printed import printing_problems, read_printed, sheet_of_pages
    assert calibri_metrics(), "Calibri's metrics are needed: apt-get install fonts-crosextra-carlito (.ci/run does)"
    d, books, _ = produced
    problems = {}
    for b in books + [d / WINDOW, d / BOTH, d / FLIGHTS]:
        problems[b.name] = printing_problems(b, d / "pdf" / f"{b.stem}.pdf")
    assert all(v == [] for v in problems.values()), {k: v[:8] for k, v in problems.items() if v}
    sheets = sheet_of_pages(read_printed(d / "pdf" / BOTH.replace("xlsx", "pdf")).texts)
    assert sheets.count(L.WINDOW_SHEET) == 2                 # the facts and the table, then the charts
    assert L.LIMITS_SHEET in sheets and L.VERIFICATION_SHEET in sheet_of_pages(
        read_printed(d / "pdf" / FLIGHTS.replace("xlsx", "pdf")).texts)


def test_the_paper_examples_results_book_prints_as_docs_excel_md_says(produced):
    """The results book of the paper sample prints on eleven pages, as docs/excel.md says: the input
    sheet one page wide and four tall (its notes and long results wrapped, their rows grown; the
    F214 Input area's 100 rows),
    Range, Model tuning, the two plots and the points' summary with the scatter one page each,
    and the Report on two (issue 39: the Report printed at 6.7 pt on one page; a table that does
    not fit moves to a second page, not to smaller type); the headings of each block printed."""
    import subprocess

    from helpers import calibri_metrics, pdf_font_sizes
    from printed import read_printed, sheet_of_pages
    d, _, _ = produced
    pdf = d / "pdf" / "paper-example-results.pdf"
    sheets = sheet_of_pages(read_printed(pdf).texts)     # by each page's footer
    assert sheets == [L.MAIN_SHEET] * 4 + [L.RANGE_SHEET, L.TUNING_SHEET, L.WIND_SHEET, L.DESCENT_SHEET,
                                           L.POINTS_SHEET, L.REPORT_SHEET, L.REPORT_SHEET], sheets
    assert calibri_metrics(), "Calibri's metrics are needed: apt-get install fonts-crosextra-carlito (.ci/run does)"
    sizes = pdf_font_sizes(pdf.read_bytes())
    assert {i: min(s) for i, s in enumerate(sizes) if min(s) < 7.0} == {}   # cut texts: the test above
    text = [subprocess.run(["pdftotext", "-f", str(i), "-l", str(i), "-layout", str(pdf), "-"], capture_output=True,
                           text=True).stdout for i in range(1, len(sheets) + 1)]
    main = [i for i, s in enumerate(sheets) if s == L.MAIN_SHEET]
    # the last rows of both columns: the Results' Warnings, and the inputs' Failure modes, which run on
    # past the Results (the F214 Input area's 100 rows above them)
    assert any("Warnings" in text[i] for i in main) and "Failure modes" in text[main[-1]]
    f214 = next(t for t in text if "F214 Input" in t)
    assert all(h in f214 for h in ("Alt (k ft)", "Heading", "Variable", "Speed", "kt"))
    results = next(t for t in text if "Results ±3σ" in t)
    assert all(h in results for h in ("Mean", "Mean − 3σ", "Mean + 3σ", "Min", "Max", "unit", "Share inside"))
    assert any("Landing scatter" in t for t in text) and any("RSO report" in t for t in text)
