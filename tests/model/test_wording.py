"""One way of writing a probability in words, everywhere."""
import math

from driftsheet.model.rso import advise
from driftsheet.model.wording import level_pct, pct, pct_band, pct_band_short, pct_interval


def test_a_probability_is_a_per_cent_to_two_decimals_with_a_space():
    assert pct(0.1557) == "15.57 %"
    assert pct(0.0004) == "0.04 %"          # a typed 0.04 % shows as typed, not as 0.0 %
    assert pct(1.0) == "100.00 %" and pct(0.0) == "0.00 %"
    assert pct(0.99737, 1) == "99.7 %"
    assert pct_band(0.1557, 0.1487, 0.1629) == "15.57 % (14.87 % to 16.29 %)"
    assert pct_band_short(0.1557, 0.1487, 0.1629) == "15.57 % (14.87–16.29 %)"   # a table's cell
    assert pct_interval(0.342, 1.0, 0) == "34 % to 100 %"
    assert level_pct(0.01) == "1 %" and level_pct(0.005) == "0.5 %"


def test_the_advice_text_writes_its_figure_and_threshold_the_same_way():
    """3 of 1,000 outside: the Wilson interval by hand is 0.102 % to 0.878 %, under the 1 %
    threshold, so GO is supported."""
    z = 1.959963984540054
    k, n = 3, 1000
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    lo, hi = centre - half, centre + half
    assert round(100 * lo, 2) == 0.10 and round(100 * hi, 2) == 0.88
    out = advise(k, n, 0.01)
    assert out.verdict == "go"
    assert ("0.30 % of landings fall outside the range (95 % interval 0.10 % to 0.88 %), below the 1 % threshold"
            in out.advice)


def test_a_bound_beside_the_threshold_gets_the_digits_that_tell_them_apart():
    """The verdict compares the interval's bounds with the threshold: 0.996 % beside 1 % is
    '0.996 %', never '1.00 %'; a bound that is the threshold, or far from it, keeps two."""
    from driftsheet.model.wording import band_places, percent_format
    assert band_places(0.01, (0.005, 0.02)) == 2
    assert band_places(0.01, (0.0061, 0.00996)) == 3 and pct(0.00996, 3) == "0.996 %"
    assert band_places(0.01, (0.01004,)) == 3 and pct(0.01004, 3) == "1.004 %"
    assert band_places(0.01, (0.0100004,)) == 4                   # as far as it goes: four decimals
    assert band_places(0.01, (0.01,)) == 2                        # exactly at it: nothing to tell apart
    assert band_places(0.001, (0.000996,)) == 4 and pct(0.000996, 4) == "0.0996 %"
    assert percent_format(2) == "0.00%" and percent_format(3) == "0.000%" and percent_format(0) == "0%"


def test_a_run_whose_bound_sits_by_the_threshold_says_it_true_everywhere(tmp_path, capsys):
    """The threshold set to the 95 % upper bound rounded to two decimals (a borderline day):
    the console's advice, the advice text and the Results area's cells show the digits that
    tell the bound from the threshold."""
    import json

    from helpers import ROOT, cli, named_value, read_book, set_cell
    book = tmp_path / "b.xlsx"
    book.write_bytes((ROOT / "samples" / "motor-ejection-3000ft.xlsx").read_bytes())
    set_cell(book, "error_model", "paper")
    rc, out, err = cli(book, "--points", 20_000, "--seed", 3, "--no-save", "--json", capsys=capsys)
    hi = json.loads(out)["probability_outside"]["ci_high"]
    typed = round(100 * hi, 2)
    assert not math.isclose(typed, 100 * hi) and 0 < typed < 100
    set_cell(book, "outside_threshold_pct", typed)
    rc, out, err = cli(book, "--points", 20_000, "--seed", 3, capsys=capsys)
    assert rc == 0, err
    advice = next(line for line in out.splitlines() if line.startswith("Advice"))
    shown = f"{100 * hi:.3f} %"
    assert float(shown[:-2]) != typed and shown in advice and f"threshold {typed:g} %" in advice
    wb = read_book(book)    # read-only: the 20,000 rows of Landing Points are not built
    assert shown in named_value(wb, "result_advice")
    ws_cell = wb.defined_names["result_p_outside_ci_high"].destinations
    sheet, ref = next(iter(ws_cell))
    assert wb[sheet][ref.replace("$", "")].number_format == "0.000%"


def test_a_landing_energy_beside_its_threshold_shows_the_digits_that_put_it_over():
    """20.4 J against a 20 J threshold is '20.4 J ... ABOVE', never '20 J, above the 20 J';
    exactly at it is 'at'; far from it, whole joules with their thousands."""
    from driftsheet.model.rso import LandingEnergy
    assert LandingEnergy(20.4, 20.0).verdict == "20.4 J at touchdown, ABOVE the 20 J threshold"
    assert LandingEnergy(19.96, 20.0).verdict == "19.96 J at touchdown, below the 20 J threshold"
    assert LandingEnergy(20.0, 20.0).verdict == "20 J at touchdown, at the 20 J threshold"
    assert LandingEnergy(4780.2, 20.0).text == "4,780" and LandingEnergy(139.4, 20.0).side == "ABOVE"


def test_the_window_sheet_writes_p_outside_to_the_hours_decimals(tmp_path, capsys):
    """Its P(outside) columns take the decimals of the hours' runs (more than two beside a
    threshold that a bound rounds to), never a fixed 0.00 %."""
    import json

    import openpyxl

    from driftsheet.workbook import layout as L
    from helpers import ROOT, cli, set_cell
    book = tmp_path / "w.xlsx"
    book.write_bytes((ROOT / "samples" / "launch-window.xlsx").read_bytes())
    hours = ("--from", "2027-06-12T12:00Z", "--to", "2027-06-12T12:00Z")
    rc, out, err = cli("window", book, *hours, "--points", 20_000, "--no-save", "--json", capsys=capsys)
    hi = json.loads(out)["window"][0]["probability_outside"]["ci_high"]
    typed = round(100 * hi, 2)
    assert not math.isclose(typed, 100 * hi)
    set_cell(book, "outside_threshold_pct", typed)
    assert cli("window", book, *hours, "--points", 20_000, "-q", capsys=capsys)[0] == 0
    ws = openpyxl.load_workbook(book)[L.WINDOW_SHEET]
    head = [c.value for c in ws[L.WINDOW_TABLE_ROW]]
    row = L.WINDOW_TABLE_ROW + 2
    formats = {ws.cell(row, head.index(name) + 1).number_format for name in ("P(outside) (model)", "95 % low",
                                                                           "95 % high")}
    assert len(formats) == 1
    fmt = formats.pop()
    places = len(fmt.split(".")[1]) - 1 if "." in fmt else 0     # '0.0000%' -> 4
    assert places > 2 and float(f"{100 * hi:.{places}f}") != typed     # the upper bound shown is not the threshold


def test_a_sentence_never_turns_sigma_into_a_sum():
    from driftsheet.model.wording import sentence
    assert sentence("σ m: the RMS") == "σ m: the RMS" and sentence("λ = 0") == "λ = 0"
    assert sentence("miss: from the mean pass") == "Miss: from the mean pass" and sentence("") == ""
    assert sentence("99.7 % of landings") == "99.7 % of landings"


def test_a_count_takes_the_singular_only_for_one():
    from driftsheet.model.wording import counted, were
    assert [counted(n, "hour") for n in (0, 1, 2, 12_000)] == ["0 hours", "1 hour", "2 hours", "12,000 hours"]
    assert counted(1, "GO hour") == "1 GO hour" and counted(3, "analysis", "analyses") == "3 analyses"
    assert (were(1), were(0), were(2)) == ("was", "were", "were")
