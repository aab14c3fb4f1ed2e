"""The command line as a user meets it: entry points, flags, JSON, exit codes."""
import io
import json

import openpyxl
import pytest

from driftsheet.xlsx import a1
from driftsheet import Inputs, __version__, simulate
from driftsheet.model.inputs import paper_example

from helpers import ROOT, cli, cli_process, digest, named_value, new_book
from helpers import read_book


def test_version_and_module_entry_point(tmp_path):
    p = cli_process("--version")
    assert p.returncode == 0 and p.stdout.strip() == f"driftsheet {__version__}"


def test_usage_error_exits_2():
    p = cli_process("--points")
    assert p.returncode == 2 and "usage" in p.stderr


def test_new_writes_a_template_and_refuses_to_overwrite(tmp_path):
    p = cli_process("new", tmp_path / "a.xlsx")
    assert p.returncode == 0 and (tmp_path / "a.xlsx").exists()
    before = digest(tmp_path / "a.xlsx")
    p = cli_process("new", tmp_path / "a.xlsx")
    assert p.returncode == 1 and "already exists" in p.stderr and digest(tmp_path / "a.xlsx") == before
    p = cli_process("new", tmp_path / "a.ods")
    assert p.returncode == 1 and ".xlsx" in p.stderr


def test_run_as_a_user_would(tmp_path):
    book = new_book(tmp_path)
    p = cli_process(book, "--points", "2000", "--seed", "11")
    assert p.returncode == 0, p.stderr
    assert "From pad" in p.stdout and "Results written to" in p.stdout
    assert "warning: Apogee is 24,750 ft AMSL" in p.stderr  # warnings go to stderr
    wb = read_book(book)
    assert named_value(wb, "result_points") == 2000 and named_value(wb, "result_seed") == 11


def test_the_console_leads_with_the_deciding_figure_and_reads_every_distance_from_the_pad(tmp_path, capsys):
    """Issue 21: one frame, the deciding figure up front, labels that say what a number is."""
    from helpers import ROOT
    src = ROOT / "samples" / "launch-window.xlsx"
    rc, out, err = cli(src, "-o", tmp_path / "day.xlsx", capsys=capsys)
    assert rc == 0, err
    lines = out.splitlines()
    from driftsheet.workbook.reader import read_book_inputs
    inp = Inputs.from_dict(read_book_inputs(src, src.read_bytes()).values)
    r = simulate(inp)
    d = r.decision
    assert lines[0].startswith(f"driftsheet {__version__}: {r.points:,} passes, seed {r.seed}, forecast error")
    # the advice comes first, with its model, P(outside) and interval, and the threshold
    c = d.driver.calibration
    assert lines[2] == (f"Advice      NO-GO: {100 * d.driver.p:.2f} % ({100 * d.driver.ci_low:.2f} % to "
                        f"{100 * d.driver.ci_high:.2f} %) of all descents, weighted by their chances, outside under "
                        f"forecast (the book's error model), threshold 1 %; decided on that Monte-Carlo interval, the "
                        f"calibration allowing {100 * c.low:.2f} % to {100 * c.high:.2f} % (both σ × {c.scale_low:g} to {c.scale_high:g}); "
                        f"advice, not a guarantee")
    # every distance of the RSO's lines is from the pad, and the modes' with the nominal's
    pad = next(x for x in lines if x.startswith("From pad"))
    assert pad.startswith(f"From pad    the nominal descent (every chute opens): touchdown "
                          f"{r.rso.touchdown_range_m:,.0f} m at {r.rso.touchdown_bearing_deg:.0f}° true (mean pass)")
    for o in r.modes[1:]:
        line = next(x for x in lines if x.startswith(f"If {o.mode.describe().lower()}"))
        assert f"touchdown {o.pad_range_m:,.0f} m at {o.pad_bearing_deg:.0f}° true from the pad" in line
        assert f"a chance of {o.mode.probability * 100:g} %" in line
    # the paper's sub-apogee figures have their own line, labelled
    sub = next(x for x in lines if x.startswith("Sub-apogee"))
    assert "from the point under apogee" in sub and f"touchdown {r.touchdown.range_m:,.0f} m" in sub
    assert not any("sub-apogee point" in x for x in lines if not x.startswith("Sub-apogee"))
    # the nominal descent's own chance and risk, and the combined figure the chances' weighted sum of the modes'
    nom = r.modes[0]
    assert (f"If all opens (the nominal descent), a chance of {nom.mode.probability * 100:g} %: P(outside) "
            f"{100 * nom.outside.p:.2f} % ({100 * nom.outside.ci_low:.2f} % to {100 * nom.outside.ci_high:.2f} %)") in lines
    assert r.combined.p == pytest.approx(sum(o.mode.probability * o.outside.p for o in r.modes if o.outside), abs=1e-12)
    # the combined figure says what it weights, and the energy line what it means for the advice
    assert any(x.startswith("Combined    P(outside) of all descents, weighted by their chances") for x in lines)
    # energy over the threshold reads beside what to do: keep people beyond the 99.7 % circle (issue 39)
    assert (f"            landing energy {r.rso.energy.text} J, above the 20 J threshold: keep people outside "
            f"{r.rso.radii[0.997]:,.0f} m of the pad (the 99.7 % circle) until it lands") in lines
    assert not any("larger chute" in x for x in lines)
    # no line of the RSO's nests one bracket in another
    assert not [x for x in lines if "((" in x or "))" in x or _nested(x)]


def _nested(text: str) -> bool:
    depth = 0
    for ch in text:
        depth += (ch == "(") - (ch == ")")
        if depth > 1:
            return True
    return False


def test_the_cautious_rule_is_said_without_nested_brackets(tmp_path, capsys):
    from helpers import ROOT, set_cell
    import shutil
    book = tmp_path / "c.xlsx"
    shutil.copy(ROOT / "samples" / "paper-example.xlsx", book)
    set_cell(book, "advice_rule", "cautious")
    rc, out, err = cli(book, "--points", 2000, "--seed", 1, "--no-save", capsys=capsys)
    advice = next(x for x in out.splitlines() if x.startswith("Advice"))
    assert "the most cautious of 3 models, as advice_rule is cautious" in advice and not _nested(advice)
    # every figure is the advice's model's where the book's (forecast) is the most cautious, else said so
    driver = advice.split(" outside under ")[1].split(" (")[0]
    assert ("the figures below are" not in out) == (driver == "forecast")


def test_when_the_advice_follows_another_model_the_book_models_figures_say_so(tmp_path, capsys):
    """Under advice_rule cautious with the paper's model in the book, the advice follows the
    forecast model, while the spread, ellipse and radii printed below it are the paper's: a
    99.7 % ellipse of about 140 m beside a NO-GO at 16 % read as if they were one model's."""
    from helpers import ROOT, set_cell
    import shutil
    from driftsheet.outputs.report import report
    from driftsheet import simulate
    book = tmp_path / "c.xlsx"
    shutil.copy(ROOT / "samples" / "paper-example.xlsx", book)
    set_cell(book, "advice_rule", "cautious")
    set_cell(book, "error_model", "paper")
    rc, out, err = cli(book, "--points", 2000, "--seed", 1, "--no-save", "--json", capsys=capsys)
    d = json.loads(out)
    driver = next(m for m in d["advice_by_error_model"] if m["drives_advice"])
    assert driver["model"] in ("forecast", "profile") and d["advice_by_error_model"][0]["model"] == "paper"
    other = driver["model"]
    rc, out, err = cli(book, "--points", 2000, "--seed", 1, "--no-save", capsys=capsys)
    lines = out.splitlines()
    at = next(i for i, x in enumerate(lines) if x.startswith("Advice"))
    assert lines[at + 1] == ("            the figures below are the paper model's, the book's; the advice is the "
                             f"{other} model's ('By model' gives each)")
    # the Results area's RSO section says so in its title
    rc, out, err = cli(book, "--points", 2000, "--seed", 1, "-o", tmp_path / "o.xlsx", "-q", capsys=capsys)
    from driftsheet.workbook import layout as L
    r, c = L.RESULTS._at(L.ResultsLayout.RSO_AT, 0)
    assert read_book(tmp_path / "o.xlsx")[L.MAIN_SHEET].cell(r, c).value == (
        "For the RSO: around the pad and the range (the figures are the paper model's, the book's; the advice is "
        f"the {other} model's)")
    assert f"σ {d['pad_frame']['scatter']['range_m']['sd']:,.0f} m;" in lines[at + 2]   # the paper's own spread
    # the report's nominal figure names its model too
    from driftsheet.model.inputs import Inputs
    r = simulate(Inputs.from_dict(d["inputs"]), points=2000, seed=1)
    fact = report(r, "x").results[0]
    assert fact.label == "P(outside), nominal (paper)" and r.rso.outside.p == d["probability_outside"]["p"]


def test_a_wind_just_over_the_limit_shows_the_digits_that_put_it_over(tmp_path, capsys):
    """Issue 21, item 3: 17.38 kt is 20.0005 mph (1 kt = 1.150779 mph), over a 20 mph limit.
    '20.0 mph is over the 20 mph limit' would read as false: every line shows 20.001, and the
    advice says both reasons without nesting one bracket in another."""
    from helpers import ROOT, set_cell
    import shutil
    book = tmp_path / "w.xlsx"
    shutil.copy(ROOT / "samples" / "paper-example.xlsx", book)
    set_cell(book, "surface_wind_kt", 17.38)
    assert 17.38 * 1852 / 1609.344 == pytest.approx(20.0005, abs=1e-4)
    rc, out, err = cli(book, "--points", 2000, "--seed", 1, "--no-save", capsys=capsys)
    assert rc == 0, err
    said = [x for x in (out + err).splitlines() if "mph" in x]
    assert len(said) == 3 and all("20.001 mph" in x and "20.0 mph" not in x for x in said), said
    advice = next(x for x in said if x.startswith("Advice"))
    assert advice.startswith("Advice      NO-GO by the surface-wind limit: the surface wind, 20.001 mph, is over the 20 mph "
                             "limit; besides, ")
    assert not _nested(advice)
    assert "(17.38 kt)" in next(x for x in said if x.startswith("For the RSO"))
    # the Results area's cell holds the wind to every digit and shows it to the same three
    rc, out, err = cli(book, "--points", 500, "--seed", 1, "-o", tmp_path / "out.xlsx", "-q", capsys=capsys)
    wb = openpyxl.load_workbook(tmp_path / "out.xlsx")
    sheet, ref = next(iter(wb.defined_names["result_surface_wind_mph"].destinations))
    cell = wb[sheet][ref.replace("$", "")]
    assert cell.value == pytest.approx(17.38 * 1852 / 1609.344, rel=1e-12) and cell.number_format == "0.000"
    # the limits say the same, to the same digits
    rc, out, err = cli("limits", book, "--points", 500, "--no-save", capsys=capsys)
    assert rc == 0 and "The surface wind, 20.001 mph (the typed value" in out and "NO-GO at any apogee" in out


def test_the_figure_beside_a_limit_takes_the_digits_that_tell_them_apart():
    from driftsheet.model.wording import against
    assert [against(v, 20.0) for v in (20.6, 20.04, 20.0004, 20.0, 19.96, 19.99999)] == [
        "20.6", "20.04", "20.0004", "20.0", "19.96", "19.99999"]


def test_a_typed_chance_is_shown_as_typed(tmp_path, capsys):
    d = dict(paper_example(), drogue_diameter_in=24.0, p_nothing_opens_pct=0.04, range_radius_m=5000.0, points=500,
             seed=1)
    path = tmp_path / "f.json"
    path.write_text(json.dumps(d))
    rc, out, err = cli(path, capsys=capsys)
    assert rc == 0, err
    assert "If both fail (nothing opens), a chance of 0.04 %:" in out


def test_json_output_is_result_to_dict_plus_output(tmp_path, capsys):
    book = new_book(tmp_path)
    rc, out, err = cli(book, "--points", 400, "--seed", 2, "--json", capsys=capsys)
    assert rc == 0
    d = json.loads(out)
    want = simulate(paper_example(), points=400, seed=2).to_dict()
    assert d["output"] == str(book)
    assert d["scatter"] == json.loads(json.dumps(want["scatter"]))
    assert d["mean_pass"] == json.loads(json.dumps(want["mean_pass"]))
    assert d["model"] == want["model"] and d["warnings"] == want["warnings"]


def test_quiet_prints_nothing_on_stdout(tmp_path, capsys):
    book = new_book(tmp_path)
    rc, out, err = cli(book, "--points", 100, "--seed", 2, "-q", capsys=capsys)
    assert rc == 0 and out == ""


def test_json_inputs_file_runs_and_writes_a_results_workbook(tmp_path, capsys):
    src = tmp_path / "flight.json"
    d = paper_example()
    d.update(apogee_ft=12000, seed=5, points=700)
    src.write_text(json.dumps(d))
    out = tmp_path / "flight-results.xlsx"
    rc, stdout, err = cli(src, "-o", out, "--json", capsys=capsys)
    assert rc == 0, err
    res = json.loads(stdout)
    assert res["scatter"]["points"] == 700 and res["inputs"]["apogee_ft"] == 12000
    wb = read_book(out)
    assert named_value(wb, "apogee_ft") == 12000
    assert named_value(wb, "result_range_mean") == res["scatter"]["range_m"]["mean"]
    # and that workbook runs again to the same numbers
    rc, stdout, err = cli(out, "--json", capsys=capsys)
    assert json.loads(stdout)["scatter"]["range_m"] == res["scatter"]["range_m"]


def test_bad_json_key_is_named(tmp_path, capsys):
    src = tmp_path / "bad.json"
    d = paper_example()
    d["mass"] = 3
    src.write_text(json.dumps(d))
    rc, out, err = cli(src, capsys=capsys)
    assert rc == 1 and "'mass'" in err


class FakeClock:
    """A clock the test moves by hand: no test depends on the machine's speed."""

    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


class Terminal(io.StringIO):
    """A stream that says it is a terminal, as a console's stderr does."""

    def isatty(self):
        return True


def test_progress_bar_waits_its_delay_then_throttles_and_always_shows_the_end():
    from driftsheet.commands.console import Progress
    clock, out = FakeClock(), Terminal()
    bar = Progress(True, out, delay_s=1.0, clock=clock)
    bar(10, 100)
    assert out.getvalue() == ""                      # a quick run shows nothing
    clock.t += 1.0
    bar(20, 100)
    assert out.getvalue().count("passes [") == 1 and "20/100" in out.getvalue()
    clock.t += 0.1
    bar(30, 100)                                     # too soon for another line
    assert out.getvalue().count("passes [") == 1
    bar(100, 100)                                    # ... but the end always shows
    assert out.getvalue().count("passes [") == 2 and "100%" in out.getvalue()
    clock.t += 0.3
    bar(50, 100)
    assert out.getvalue().count("passes [") == 3 and "\n" not in out.getvalue()   # redrawn in place
    bar.finish()
    assert out.getvalue().endswith("\n")
    quiet = Terminal()
    Progress(False, quiet, delay_s=0.0, clock=clock)(1, 1)
    assert quiet.getvalue() == ""


def test_progress_goes_to_a_terminal_only():
    """A log, a pipe or a captured stream gets no progress bar: it filled logs line by line."""
    from driftsheet.commands.console import Progress
    clock = FakeClock()
    for stream in (io.StringIO(), Closed()):
        bar = Progress(True, stream, delay_s=0.0, clock=clock)
        bar(50, 100)
        bar(100, 100)
        bar.finish()
        assert not bar.shown
    assert Progress(True, io.StringIO()).terminal is False


class Closed(io.StringIO):
    def isatty(self):
        raise ValueError("I/O operation on closed file")


def test_progress_bar_shows_on_a_run_in_a_terminal_and_not_in_a_log(tmp_path, capsys, monkeypatch):
    import sys

    from driftsheet.commands import console
    monkeypatch.setattr(console, "PROGRESS_DELAY_S", 0.0)  # as if the run were long
    book = new_book(tmp_path)
    rc, out, err = cli(book, "--points", 2_000, "--seed", 1, capsys=capsys)
    assert rc == 0 and "passes [" not in err                        # captured: not a terminal
    tty = Terminal()
    monkeypatch.setattr(sys, "stderr", tty)
    assert cli(book, "--points", 2_000, "--seed", 1, "--no-save")[0] == 0
    assert "passes [" in tty.getvalue() and "100%" in tty.getvalue() and "2,000/2,000" in tty.getvalue()


def test_calibrate_checks_its_options_as_a_run_does(tmp_path, capsys):
    """Junk options are refused by name before any fit, and nothing is written."""
    import shutil
    from helpers import ROOT
    flights = tmp_path / "flights.xlsx"
    shutil.copy(ROOT / "samples" / "flights-synthetic.xlsx", flights)
    before = digest(flights)
    for args, words in ((("--correlation-ft", "lots"), "option --correlation-ft is the text 'lots', not a number"),
                        (("--correlation-ft", "nan"), "option --correlation-ft is 'nan', not a finite number"),
                        (("--correlation-ft", "-5"), "option --correlation-ft is -5; expected 0 (the paper)"),
                        (("-o", tmp_path / "fit.csv"), "-o writes a workbook: give a name ending .xlsx"),
                        (("-o", tmp_path / "fit.xlsm"), "-o writes a workbook: give a name ending .xlsx")):
        rc, out, err = cli("calibrate", flights, *args, capsys=capsys)
        assert rc == 1 and words in err and err.count("\n") == 1, (args, err)
        assert "RuntimeWarning" not in err and digest(flights) == before
    assert not (tmp_path / "fit.csv").exists()


# ---------------------------------------------------------------------- issue 17, the smaller things
def test_new_over_a_book_open_elsewhere_does_not_suggest_an_option_it_lacks(tmp_path, capsys):
    book = tmp_path / "locked.xlsx"
    assert cli("new", book, capsys=capsys)[0] == 0
    (tmp_path / ".~lock.locked.xlsx#").write_text("someone,host,2026")
    rc, out, err = cli("new", book, "--force", capsys=capsys)
    assert rc == 1 and "is open in another program" in err and " -o " not in err


def test_starting_the_command_line_loads_nothing_heavy():
    import subprocess
    import sys
    code = ("import sys, driftsheet, driftsheet.cli; "
            "print(sorted(m for m in ('numpy', 'openpyxl', 'matplotlib', 'scipy', 'pyproj', 'xlwings') "
            "if m in sys.modules))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and p.stdout.strip() == "[]", p.stdout + p.stderr


def test_ctrl_c_while_the_heavy_modules_load_is_a_message_not_a_traceback(tmp_path, capsys, monkeypatch):
    import importlib
    book = new_book(tmp_path)
    before = digest(book)
    real = importlib.import_module

    def interrupted(name, package=None):
        if name == ".commands.run":   # the run's module, with numpy and the model, is loading
            raise KeyboardInterrupt
        return real(name, package)
    monkeypatch.setattr(importlib, "import_module", interrupted)
    rc, out, err = cli(book, "--points", 200, capsys=capsys)
    assert rc == 130 and err == "driftsheet: interrupted; the workbook is unchanged\n" and digest(book) == before


def test_a_signal_just_after_the_save_still_says_what_was_saved(tmp_path, capsys, monkeypatch):
    import os
    import signal
    from driftsheet.commands import book as held
    book = new_book(tmp_path)
    real = held.save_atomic

    def then_killed(*a, **k):
        real(*a, **k)
        os.kill(os.getpid(), signal.SIGTERM)
    monkeypatch.setattr(held, "save_atomic", then_killed)
    rc, out, err = cli(book, "--points", 200, "--report", tmp_path / "r.pdf", capsys=capsys)
    assert rc == 130 and f"interrupted; already saved: {book}; nothing else was written" in err
    assert not (tmp_path / "r.pdf").exists()


def test_a_sigterm_during_the_run_leaves_no_lock_file(tmp_path, capsys, monkeypatch):
    """Issue 18, item 20: the lock beside the book goes, as the temporary files do."""
    import os
    import signal
    from driftsheet.commands import run
    book = new_book(tmp_path)
    before = digest(book)
    real = run.simulate

    def killed(*a, **k):
        assert (tmp_path / f".{book.name}.driftsheet-lock").exists()   # held during the run
        os.kill(os.getpid(), signal.SIGTERM)
        return real(*a, **k)
    monkeypatch.setattr(run, "simulate", killed)
    rc, out, err = cli(book, "--points", 200, capsys=capsys)
    assert rc == 130 and "interrupted; the workbook is unchanged" in err and digest(book) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [book.name]


def test_wind_writes_f214_cells_as_a_user_would_type_them(tmp_path, capsys):
    import openpyxl
    from driftsheet.workbook import layout as L
    src = tmp_path / "w.csv"
    # 7.2022... m/s is 14 kt to the last digit of a float: 13.999999999999998 before rounding
    src.write_text("height_m,direction_deg,speed_ms\n300,90,7.202222222222222\n1524.0001,100,10.288888888888888\n"
                   "6096,110,20.5\n")
    book = new_book(tmp_path)
    assert cli("wind", book, "--csv", src, capsys=capsys)[0] == 0
    ws = openpyxl.load_workbook(book)[L.MAIN_SHEET]
    r0, c0, r1, c1 = a1.span(L.F214_AREA.data_range())
    cells = [[ws.cell(r, c).value for c in range(c0, c1 + 1)] for r in range(r0, r1 + 1) if ws.cell(r, c0).value]
    assert cells == [[20.0, 110.0, 0, 39.8], [5.0, 100.0, 0, 20.0], [0.984, 90.0, 0, 14.0]]


def test_a_huge_value_is_quoted_short(tmp_path, capsys):
    from helpers import set_cell
    book = new_book(tmp_path)
    set_cell(book, "mass_kg", "x" * 100_000)
    rc, out, err = cli(book, capsys=capsys)
    # openpyxl keeps Excel's 32,767 characters a cell
    assert rc == 1 and len(err) < 500 and "... (32,767 characters)" in err and "Rocket dry mass" in err


def test_a_landing_far_too_fast_for_the_model_is_warned_of(tmp_path, capsys):
    from helpers import set_cell
    book = new_book(tmp_path)
    for key, value in (("mass_kg", 10_000), ("main_diameter_in", 0), ("body_diameter_in", 0.1),
                       ("body_length_in", 1), ("fin_area_sqin", 0)):
        set_cell(book, key, value)
    rc, out, err = cli(book, "--points", 200, "-q", capsys=capsys)
    # the body alone: 0.7071 l d with Cd 1, at the site's density (750 ft, the paper's law)
    import math
    from driftsheet.units import FT, INCH
    rho = 1.225 * ((288.15 - 0.008 * 750 * FT) / 288.15) ** (9.80665 / (0.008 * 287.04) - 1)
    v = math.sqrt(2 * 10_000 * 9.80665 / (rho * 0.7071 * 1 * INCH * 0.1 * INCH))
    assert rc == 0 and f"the mean pass lands at {v:,.0f} m/s, far above the 100 m/s" in err
    rc, out, err = cli(new_book(tmp_path, "ok.xlsx"), "--points", 200, "-q", capsys=capsys)
    assert "far above the 100 m/s" not in err   # the paper's rocket lands at 6 m/s


# ---------------------------------------------------------------------- issue 20: nothing loaded or built that nothing uses
def test_a_whole_run_loads_no_plotting_library_and_no_excel(tmp_path):
    """After importing the run command, and after a whole run of a book (its Report sheet
    included, now cells and a native chart), neither matplotlib nor xlwings is loaded, nor
    openpyxl: the book is read and written straight from its XML."""
    import shutil
    import subprocess
    import sys
    from helpers import ROOT
    book = tmp_path / "book.xlsx"
    shutil.copy(ROOT / "samples" / "paper-example.xlsx", book)
    heavy = "('matplotlib', 'xlwings', 'openpyxl')"
    code = (f"import sys\nimport driftsheet.commands.run\nafter_import = sorted(m for m in {heavy} "
            "if m in sys.modules)\nfrom driftsheet.cli import main\n"
            f"rc = main([{str(book)!r}, '--points', '2000', '-q'])\n"
            f"print(rc, after_import, sorted(m for m in {heavy} if m in sys.modules))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stdout.split() == ["0", "[]", "[]"], p.stdout + p.stderr


def test_a_json_run_whose_only_output_is_json_builds_no_sheet(tmp_path, capsys, monkeypatch):
    from driftsheet.workbook import plan, report_sheet
    d = paper_example()
    d.update(points=2000, seed=3)
    src = tmp_path / "flight.json"
    src.write_text(json.dumps(d))

    def never(*a, **k):
        raise AssertionError("a sheet was built for a JSON-only run")
    monkeypatch.setattr(plan, "build_plan", never)
    monkeypatch.setattr(report_sheet, "report_sheet", never)
    rc, out, err = cli(src, "--json", capsys=capsys)
    assert rc == 0, err
    res = json.loads(out)
    assert res["scatter"] == json.loads(json.dumps(simulate(d).to_dict()["scatter"]))
    assert res["run"]["version"] == __version__ and res["output"] is None


# ---------------------------------------------------------------------- issue 21, first steps
def test_new_takes_the_launch_site_and_writes_any_bundled_example(tmp_path, capsys):
    import filecmp

    from driftsheet.workbook.reader import read_book_inputs
    book = tmp_path / "site.xlsx"
    assert cli("new", book, "--lat", "53.1", "--lon", "-1.2", "--alt-ft", "420", capsys=capsys)[0] == 0
    inp = Inputs.from_dict(read_book_inputs(book, book.read_bytes()).values)
    assert (inp.launch_lat_deg, inp.launch_lon_deg, inp.launch_alt_ft) == (53.1, -1.2, 420.0)
    assert inp.points == 10_000                          # no "use 10,000 or more" warning from its own default
    rc, out, err = cli("new", tmp_path / "x.xlsx", "--lat", "53", capsys=capsys)
    assert rc == 1 and "--lat and --lon go together" in err and not (tmp_path / "x.xlsx").exists()
    from helpers import ROOT
    for name, sample in (("paper", "paper-example.xlsx"), ("cpr", "cpr-18000ft-drogue.xlsx"),
                         ("motor-ejection", "motor-ejection-3000ft.xlsx")):
        out_path = tmp_path / f"{name}.xlsx"
        assert cli("new", out_path, "--example", name, capsys=capsys)[0] == 0
        assert filecmp.cmp(out_path, ROOT / "samples" / sample, shallow=False), name   # the repository's copy
    w = tmp_path / "w.xlsx"
    assert cli("new", w, "--example", "launch-window", capsys=capsys)[0] == 0
    # the wind table its Forecast sheet cites is written beside it, as the repository's sample has it
    assert (tmp_path / "launch-window-winds.csv").read_bytes() == (ROOT / "samples" / "launch-window-winds.csv").read_bytes()
    rc, out, err = cli("window", w, "--points", 500, capsys=capsys)
    assert rc == 0 and "launch window of 12 hours" in out
    rc, out, err = cli("new", tmp_path / "n.xlsx", "--example", "nope", capsys=capsys)
    assert rc == 1 and "expected one of paper, cpr, motor-ejection, launch-window" in err


def test_no_save_prints_the_results_and_writes_nothing(tmp_path, capsys):
    book = new_book(tmp_path)
    before = digest(book)
    rc, out, err = cli(book, "--no-save", "--json", "--points", 500, "--seed", 1, capsys=capsys)
    assert rc == 0 and json.loads(out)["output"] is None and digest(book) == before
    rc, out, err = cli(book, "--no-save", "-o", tmp_path / "o.xlsx", capsys=capsys)
    assert rc == 1 and "--no-save" in err and not (tmp_path / "o.xlsx").exists()


@pytest.mark.parametrize("command", ["new", "import", "calibrate", "verify", "macros", "wind", "window", "flight",
                                     "limits", "ascent", "tilt"])
def test_every_command_takes_q_and_help_lists_them(command, capsys):
    rc, out, err = cli(command, "--help", capsys=capsys)
    assert rc == 0 and "-q, --quiet" in out
    rc, out, err = cli("help", capsys=capsys)
    assert rc == 0 and "{new,import,wind,window,limits,flight,verify,calibrate,macros,ascent,tilt}" in out and "driftsheet new help" not in err


def test_q_silences_a_subcommand_but_not_its_errors(tmp_path, capsys):
    rc, out, err = cli("new", tmp_path / "q.xlsx", "-q", capsys=capsys)
    assert rc == 0 and out == "" and (tmp_path / "q.xlsx").exists()
    rc, out, err = cli("new", tmp_path / "q.xlsx", "-q", capsys=capsys)
    assert rc == 1 and "already exists" in err


def test_an_example_leaves_a_file_of_the_users_beside_it_alone(tmp_path, capsys):
    """The launch-window example writes its wind table beside the book only where nothing is:
    not through a link, not over a folder or another file of that name."""
    import os
    mine = tmp_path / "elsewhere.csv"
    mine.write_text("my own notes")
    os.symlink(mine, tmp_path / "launch-window-winds.csv")
    assert cli("new", tmp_path / "w.xlsx", "--example", "launch-window", capsys=capsys)[0] == 0
    assert mine.read_text() == "my own notes"
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "launch-window-winds.csv").mkdir()
    assert cli("new", tmp_path / "d" / "w.xlsx", "--example", "launch-window", capsys=capsys)[0] == 0
    assert (tmp_path / "d" / "launch-window-winds.csv").is_dir()


def test_the_results_say_where_the_points_and_seed_came_from(tmp_path, capsys):
    """Issue 21, item 13: a run with --points and --seed says so beside the Run section's
    points and seed, naming the input cells and what they hold; a run as typed says that."""
    import json

    from helpers import named_value, new_book, set_cell
    from driftsheet.workbook import layout as L
    book = new_book(tmp_path)
    points_cell, seed_cell = L.input_cell("points"), L.input_cell("seed")
    rc, out, err = cli(book, "--points", 700, "--seed", 3, capsys=capsys)
    assert rc == 0, err
    wb = read_book(book)
    typed = wb[L.MAIN_SHEET][points_cell].value
    assert named_value(wb, "result_points") == 700 and named_value(wb, "result_seed") == 3
    assert named_value(wb, "result_passes_source") == (
        f"--points 700 on the command line, where sheet '{L.MAIN_SHEET}' cell {points_cell} (Number of points) holds "
        f"{typed:,}; --seed 3 on the command line, where sheet '{L.MAIN_SHEET}' cell {seed_cell} (Random seed) is blank")
    set_cell(book, "seed", 5)
    rc, out, err = cli(book, "--json", "--no-save", capsys=capsys)
    assert json.loads(out)["passes_source"] == "the inputs as typed"
    set_cell(book, "seed", None)
    rc, out, err = cli(book, "--json", "--no-save", capsys=capsys)
    assert json.loads(out)["passes_source"].startswith(f"seed drawn for this run, as sheet '{L.MAIN_SHEET}' cell "
                                                      f"{seed_cell} (Random seed) is blank")


def test_a_touchdown_beyond_the_997_radius_is_explained_once_with_its_hours(tmp_path, capsys):
    """Issue 21, item 10: under the paper's model the scatter is not centred on the mean pass,
    so at 19Z the touchdown (from the pad) lies beyond the 99.7 % radius (from the pad). The
    console, the JSON, the sheet and the page say why, naming exactly those hours."""
    import json
    import shutil

    from helpers import ROOT, set_cell
    from driftsheet.workbook import layout as L
    book = tmp_path / "lw.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    set_cell(book, "error_model", "paper")
    rc, out, err = cli("window", book, "--points", 4000, "--seed", 1, "--json", "-o", tmp_path / "o.xlsx",
                       capsys=capsys)
    assert rc == 0, err
    d = json.loads(out)
    far = [h for h in d["window"] if h["status"] == "ok" and h["touchdown_range_m"] > h["radius_997_m"]]
    assert far, "the sample's windy evening puts a touchdown beyond the paper model's radius"
    note = d["beyond_radius_note"]
    for h in far:
        assert f"{h['valid_time'][11:16]}Z ({h['touchdown_range_m']:,.0f} m against {h['radius_997_m']:,.0f} m" in note
    assert note.count("Z (") == len(far) and "measured from the pad" in note
    rc, out, err = cli("window", book, "--points", 4000, "--seed", 1, "-o", tmp_path / "o.xlsx", capsys=capsys)
    starred = [line for line in out.splitlines() if line[:4] == "2027" and "*" in line]
    assert [line[:17] for line in starred] == [h["valid_time"] for h in far]
    assert out.count("* The mean-pass touchdown lies beyond") == 1
    ws = read_book(tmp_path / "o.xlsx")[L.WINDOW_SHEET]
    labels = {ws.cell(r, 1).value: ws.cell(r, 2).value for r in range(2, L.WINDOW_TABLE_ROW)}
    assert labels["Touchdown beyond 99.7 %"] == note[2:]


@pytest.mark.parametrize("command", ["window", "limits"])
def test_window_and_limits_with_no_save_print_and_write_nothing(tmp_path, capsys, command):
    from helpers import ROOT
    import shutil
    book = tmp_path / "day.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    before = digest(book)
    rc, out, err = cli(command, book, "--from", "2027-06-12T11:00Z", "--to", "2027-06-12T12:00Z", "--points", 500,
                       "--no-save", capsys=capsys)
    assert rc == 0, err
    assert "2027-06-12T12:00Z" in out and "Written to" not in out
    assert digest(book) == before and sorted(p.name for p in tmp_path.iterdir()) == ["day.xlsx"]
    rc, out, err = cli(command, book, "--no-save", "-o", tmp_path / "copy.xlsx", capsys=capsys)
    assert rc == 1 and err == "driftsheet: error: option --no-save writes nothing, and -o writes a copy: give one of them\n"


def test_window_and_limits_run_with_points_auto(tmp_path, capsys):
    """`--points auto` crashed both ('Cannot specify , with s'): the window runs each hour to
    the tolerances and says so; a limit's trial starts at 10,000 passes and doubles."""
    import json
    from helpers import ROOT
    book = ROOT / "samples" / "launch-window.xlsx"
    window = ("window", book, "--from", "2027-06-12T11:00Z", "--to", "2027-06-12T12:00Z", "--points", "auto",
              "--no-save")
    rc, out, err = cli(*window, "--json", capsys=capsys)
    assert rc == 0, err
    flown = [h["points"] for h in json.loads(out)["window"]]
    assert len(set(flown)) == 2    # each hour runs to its own tolerances
    said = f"auto passes (as many as the tolerances need: {min(flown):,} to {max(flown):,} flown)"
    assert json.loads(out)["about"]["Passes an hour, seed"] == f"{said}, seed 1 (the same every hour)"
    rc, out, err = cli(*window, capsys=capsys)
    assert rc == 0, err
    assert f"launch window of 2 hours, {said} an hour, seed 1" in out
    rc, out, err = cli("limits", book, "--points", "auto", "--no-save", "--json", capsys=capsys)
    assert rc == 0, err
    d = json.loads(out)
    assert d["about"]["Passes, seed"] == ("10,000 passes a trial to start, as points is auto (doubled until it decides), "
                                          "seed 1")
    assert min(t["points"] for t in d["limits"][0]["trials"]) == 10_000


def test_a_new_book_at_a_site_without_its_altitude_says_whose_altitude_it_has(tmp_path, capsys):
    """--lat/--lon without --alt-ft leave the paper's 750 ft: the winds would be cut at the
    wrong height, so the command says so, naming the cell; with --alt-ft it is quiet."""
    from driftsheet.workbook import layout as L
    rc, out, err = cli("new", tmp_path / "a.xlsx", "--lat", 53, "--lon", -1, capsys=capsys)
    assert rc == 0 and err == (f"driftsheet: warning: the launch site's altitude is the paper example's 750 ft AMSL: "
                               f"give --alt-ft, or type yours into sheet '{L.MAIN_SHEET}' cell "
                               f"{L.input_cell('launch_alt_ft')} before `driftsheet wind`\n")
    rc, out, err = cli("new", tmp_path / "b.xlsx", "--lat", 53, "--lon", -1, "--alt-ft", 300, capsys=capsys)
    assert rc == 0 and err == ""
    assert named_value(read_book(tmp_path / "b.xlsx"), "launch_alt_ft") == 300


@pytest.mark.parametrize("command", [[], ["window", "--from", "2027-06-12T12:00Z", "--to", "2027-06-12T12:00Z"],
                                     ["limits"]])
def test_no_save_reads_a_read_only_book(tmp_path, capsys, command):
    """--no-save writes nothing, so a book the user may only read is run, not refused; without
    it the same book is refused before the passes."""
    import os
    import shutil
    import stat

    from helpers import ROOT
    book = tmp_path / "day.xlsx"
    shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
    os.chmod(book, stat.S_IREAD)
    try:
        args = command[:1] + [book] + command[1:] + ["--points", 300]
        rc, out, err = cli(*args, "--no-save", capsys=capsys)
        assert rc == 0, err
        rc, out, err = cli(*args, capsys=capsys)
        assert rc == 1 and "is read-only" in err
    finally:
        os.chmod(book, stat.S_IREAD | stat.S_IWRITE)


@pytest.mark.parametrize("command, sheet", [("verify", "Verification"), ("calibrate", "Calibration")])
def test_verify_and_calibrate_with_no_save_print_and_write_nothing(tmp_path, capsys, command, sheet):
    from helpers import ROOT
    import shutil
    book = tmp_path / "flights.xlsx"
    shutil.copy(ROOT / "samples" / "flights-synthetic.xlsx", book)
    before = digest(book)
    rc, out, err = cli(command, book, "--no-save", capsys=capsys)
    assert rc == 0, err
    assert "24 " in out.splitlines()[0] and "Written to" not in out
    rc, out, err = cli(command, book, "--no-save", "--json", capsys=capsys)
    assert rc == 0 and json.loads(out)["output"] is None
    assert digest(book) == before and sorted(p.name for p in tmp_path.iterdir()) == ["flights.xlsx"]
    rc, out, err = cli(command, book, "--no-save", "-o", tmp_path / "copy.xlsx", capsys=capsys)
    assert rc == 1 and err == "driftsheet: error: option --no-save writes nothing, and -o writes a copy: give one of them\n"
    assert not (tmp_path / "copy.xlsx").exists()
    # without it, the flights book gets the sheet
    rc, out, err = cli(command, book, "-q", capsys=capsys)
    assert rc == 0 and sheet in read_book(book).sheetnames


def test_the_json_is_strict_json_whatever_numpy_scalar_holds_a_value():
    """A non-finite value is null in any of numpy's float types (float32's inf went out as
    Infinity, which no strict JSON parser reads)."""
    import numpy as np

    from driftsheet.commands.console import jsonable
    d = jsonable({"a": np.float32("inf"), "b": [np.int64(3), np.float64("nan"), float("-inf")], "c": np.float32(1.5)})
    assert d == {"a": None, "b": [3, None, None], "c": 1.5}
    json.loads(json.dumps(d), parse_constant=lambda c: pytest.fail(f"{c} in the JSON"))


@pytest.mark.parametrize("args,message", [
    (("new", "{tmp}/x.xlsx", "--lat", "95", "--lon", "0"),
     "driftsheet: error: option --lat is 95; expected a latitude from -90 to 90 degrees (north positive)"),
    (("{paper}", "--seed", "-4", "--no-save"),
     "driftsheet: error: paper-example.xlsx: option --seed is -4; expected a whole number from 0 to 2^53"),
])
def test_an_option_is_never_told_it_may_be_blank(tmp_path, capsys, args, message):
    """A cell may be left blank; an option is given or not: its message keeps the rule's words
    without their ', or blank'."""
    args = [a.format(tmp=tmp_path, paper=ROOT / "samples" / "paper-example.xlsx") for a in args]
    rc, out, err = cli(*args, capsys=capsys)
    assert rc == 1 and err.strip() == message


def test_a_closed_pipe_ends_the_command_quietly_with_its_own_exit_code(tmp_path, capsys, monkeypatch):
    """`driftsheet import ... | head -1`: failing first, it ended in 'unexpected BrokenPipeError
    ... Please report this'."""
    import io
    import sys
    from driftsheet.cli import BROKEN_PIPE_EXIT, main

    class Closed(io.StringIO):
        def write(self, s):
            raise BrokenPipeError(32, "Broken pipe")

    err = io.StringIO()
    monkeypatch.setattr(sys, "stdout", Closed())
    monkeypatch.setattr(sys, "stderr", err)
    assert main(["new", str(tmp_path / "b.xlsx")]) == BROKEN_PIPE_EXIT == 141
    assert err.getvalue() == ""
    assert (tmp_path / "b.xlsx").is_file()        # what was done before the print stays done
