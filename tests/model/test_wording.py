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
