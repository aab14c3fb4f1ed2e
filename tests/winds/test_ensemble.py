"""The ensemble as the forecast error (issue 18, items 1, 2 and 15; issue 38, item 4): its
members, fitted, replace the VRB variability; members of another hour, or left stale by a
later fetch, are never flown; and P(outside) has the interval the members' sampling allows,
the distribution-free member count kept as information."""
import json
import math
from dataclasses import replace

import pytest

from driftsheet import simulate
from driftsheet.model.profiles import Ensemble, Level, Profile
from driftsheet.model.rso import wilson_interval
from driftsheet.model.stats import Z95
from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet.workbook.forecast_sheets import read_stored

from helpers import cli, digest, set_cell
from helpers import read_book
from test_forecast import TIME, book

LATER = "2026-12-14T15:00Z"


def members(count: int, spread: float = 4.0):
    """``count`` member profiles over a 750 ft site, each a little stronger and veered."""
    out = []
    for m in range(count):
        levels = tuple(Level(z, 200 + spread * m + z / 500, 10 + spread * m / 4 + z / 300, None)
                       for z in (500.0, 2000.0, 6000.0, 9000.0))
        out.append(Profile(TIME, levels, Level(239.0, 190.0, 5.0)))
    return Ensemble.from_profiles("test", TIME, out, 750.0)


def test_the_members_are_fitted_as_the_deep_error_and_the_local_part_is_added_on_top(paper):
    """No local error, a VRB row: the passes are the members' predictive Student-t (centre the
    members' mean landing, covariance S (M − 1)(M + 1)/(M (M − 4)), S their sample
    covariance), neither the VRB row's variability nor the paper's randomness applied; with the
    local error, its closed-form variance is added on top."""
    import numpy as np
    from driftsheet.model.descent import mean_pass
    from driftsheet.model.forecast_error import VectorError, component_variance, member_landings
    from driftsheet.model.simulate import ensemble_members
    assert any(r[2] for r in paper["f214_input"])        # the paper's 2,000 ft row is VRB
    paper.update(error_model="ensemble", sigma_local_ms=0.0, points=100_000, seed=1)
    ens = members(51, spread=1.0)
    r = simulate(paper, ensemble=ens)
    prof = r.mean_pass
    m = np.column_stack(member_landings(prof, ensemble_members(ens, prof)))
    big = len(m)
    cov = np.cov(m.T) * (big - 1) * (big + 1) / (big * (big - 4))
    n = r.east_m.size
    got = np.cov(np.vstack([r.east_m, r.north_m]))
    assert np.allclose([r.east_m.mean(), r.north_m.mean()], m.mean(axis=0), atol=4 * math.sqrt(cov.max() / n))
    # the sample covariance of a t of 49 dof: its standard error is about √(2/n) of the spread, a little more for the tails
    scale = math.sqrt(cov[0, 0] * cov[1, 1])
    assert np.allclose(got, cov, atol=6 * math.sqrt(2 / n) * scale)
    paper.update(sigma_local_ms=2.0)
    r2 = simulate(paper, ensemble=ens)
    local = component_variance(mean_pass(r2.inputs), VectorError(0.0, 2.0, r2.inputs.local_length_ft))
    got2 = np.cov(np.vstack([r2.east_m, r2.north_m]))
    assert np.allclose(got2, cov + np.eye(2) * local, atol=6 * math.sqrt(2 / n) * (scale + local))


def test_too_few_members_to_fit_is_one_line_naming_the_input(paper):
    from driftsheet.errors import InputError
    paper.update(error_model="ensemble", points=1000, seed=1)
    with pytest.raises(InputError, match="is ensemble with 2 members, too few to fit their spread") as e:
        simulate(paper, ensemble=members(2))
    assert e.value.key == "error_model" and "at least 3 members" in e.value.expected


def _landing_ranges(paper, ens):
    """Each member's landing's distance from the pad (the paper's example has no apogee offset)."""
    import numpy as np
    from driftsheet import Inputs
    from driftsheet.model.descent import mean_pass
    from driftsheet.model.forecast_error import member_landings
    from driftsheet.model.simulate import ensemble_members
    prof = mean_pass(Inputs.from_dict(paper))
    e, n = member_landings(prof, ensemble_members(ens, prof))
    return np.hypot(e, n)


def test_51_agreeing_members_far_inside_are_go_at_one_percent_and_the_count_is_kept_as_information(paper, capsys):
    """The members' fitted spread puts P(outside) near 0 and its interval (the passes' and the
    members' sampling uncertainty) under 1 %: GO, where the distribution-free count alone
    could never be (0 of 51 runs to z²/(51 + z²) = 7.00 %). That count stays in the results,
    labelled as information."""
    ens = members(51, spread=0.5)
    radius = 3.0 * float(_landing_ranges(paper, ens).max())
    paper.update(error_model="ensemble", points=20_000, seed=5, range_radius_m=radius)
    r = simulate(paper, ensemble=ens)
    d = r.decision
    assert d.driver.model.key == "ensemble" and d.verdict == "go" and d.driver.ci_high < 0.01
    k, m, lo, hi = d.driver.member_count
    assert (k, m, lo) == (0, 51, 0.0) and hi == pytest.approx(Z95 ** 2 / (51 + Z95 ** 2), rel=1e-12)
    assert hi == pytest.approx(0.0700, abs=5e-5) and wilson_interval(0, 51) == (lo, hi)
    text = d.driver.member_count_text()
    assert text.startswith("0 of 51 members' own landings outside (0.00 % to 7.00 %") and "information, not the decision" in text
    info = r.to_dict()["advice_by_error_model"][0]["member_count_information"]
    assert info["outside"] == 0 and info["members"] == 51 and "information, not the decision" in info["note"]
    assert "fitted as the deep error" in r.model and "sampling uncertainty of 51 members" in r.model
    from driftsheet.commands.run import summary
    (line,) = [x for x in summary(r, None).splitlines() if x.startswith("Members")]
    assert line == "Members     " + text


def test_members_that_straddle_the_boundary_are_never_go(paper):
    """The boundary through the middle of the members' landings: about half land outside, and
    the interval, with the members' sampling uncertainty, is far from GO."""
    import numpy as np
    ens = members(51, spread=2.0)
    radius = float(np.median(_landing_ranges(paper, ens)))
    paper.update(error_model="ensemble", sigma_local_ms=0.0, points=20_000, seed=5, range_radius_m=radius)
    d = simulate(paper, ensemble=ens).decision
    assert d.verdict == "no-go" and 0.25 < d.driver.p < 0.75 and d.driver.ci_low > 0.1
    assert 20 <= d.driver.member_count[0] <= 31
    passes_only = wilson_interval(round(d.driver.p * 20_000), 20_000)
    assert d.driver.ci_high - d.driver.ci_low > 3 * (passes_only[1] - passes_only[0])   # the members' own uncertainty


def test_the_interval_is_the_members_posterior_reweighted_as_a_direct_draw_would_give_it(paper):
    """Each posterior draw's P(outside) from the passes' importance weights equals, within its
    Monte-Carlo error, the share outside of fresh draws of that (μ, Σ) with the local part on
    top: the reweighting is checked against a direct computation."""
    import numpy as np
    from driftsheet import Inputs
    from driftsheet.model.decision import configured_model
    from driftsheet.model.ensemble_fit import member_frame, posterior_shares, posterior_standard
    from driftsheet.model.forecast_error import component_variance, member_landings
    from driftsheet.model.simulate import Setup
    from driftsheet.model.wind import WindProfile
    ens = members(51, spread=2.0)
    radius = float(np.quantile(_landing_ranges(paper, ens), 0.8))
    paper.update(error_model="ensemble", points=20_000, seed=7, range_radius_m=radius)
    inp = Inputs.from_dict(paper)
    setup = Setup(inp, WindProfile.from_rows(inp.f214_input), ens, 7, 1)
    mode = setup.modes[0]
    model = configured_model(inp, True)
    f = setup.fly(mode, model, 20_000)
    got = posterior_shares(setup.outside(f.east, f.north), f.picks, 51, 7)
    prof = setup.profiles[mode.key]
    centre, chol = member_frame(*member_landings(prof, setup.members(mode.key)))
    a, b = posterior_standard(51, 7)
    local = math.sqrt(component_variance(prof, replace(model.vector, sigma_deep_ms=0.0)))
    fresh = np.random.default_rng(99)
    for k in range(0, 400, 50):
        mu = centre[0] + chol[0] @ a[k]
        x = mu[:, None] + np.linalg.cholesky(chol[0] @ b[k] @ chol[0].T) @ fresh.standard_normal((2, 100_000))
        x += local * fresh.standard_normal((2, 100_000))
        direct = float(np.mean(setup.outside(x[0], x[1])))
        assert got[k] == pytest.approx(direct, abs=0.02), k


def ensemble_book(tmp_path, capsys, **changes):
    path = book(tmp_path, **changes)
    assert cli("wind", path, "--time", TIME, "--ensemble", "ecmwf_ifs025", capsys=capsys)[0] == 0
    set_cell(path, "error_model", "ensemble")
    return path


def test_members_of_another_hour_are_never_flown(tmp_path, capsys, open_meteo):
    path = ensemble_book(tmp_path, capsys)
    assert cli(path, "--points", 300, "-q", capsys=capsys)[0] == 0
    # the winds fetched again for a later hour, without the ensemble
    rc, out, err = cli("wind", path, "--time", LATER, capsys=capsys)
    assert rc == 0 and "marked stale" in err
    assert "F214 rows were fetched again" in read_stored(path, path.read_bytes(), L.ENSEMBLE_SHEET).provenance.get(
        "Stale")
    before = digest(path)
    rc, out, err = cli(path, "--points", 300, "-q", capsys=capsys)
    assert rc == 1 and "is stale" in err and f"--time {LATER} --ensemble" in err and digest(path) == before
    # the same hour fetched again: stale too (an older run of the model)
    (tmp_path / "b").mkdir()
    path2 = ensemble_book(tmp_path / "b", capsys)
    assert cli("wind", path2, "--time", TIME, capsys=capsys)[0] == 0
    assert "is stale" in cli(path2, "--points", 300, "-q", capsys=capsys)[2]
    # with error_model forecast, the stale members are not used or compared either
    set_cell(path2, "error_model", "forecast")
    rc, out, err = cli(path2, "--points", 300, "--json", capsys=capsys)
    assert rc == 0 and [m["model"] for m in json.loads(out)["advice_by_error_model"]] == ["forecast", "paper",
                                                                                         "profile"]


def test_a_forecast_hour_without_members_is_an_error_not_another_hours_members(tmp_path, capsys, open_meteo):
    path = book(tmp_path)
    assert cli("wind", path, "--time", TIME, "--hours", 2, "--ensemble", "ecmwf_ifs025", capsys=capsys)[0] == 0
    # the F214 typed by hand: no valid time to match members to
    set_cell(path, "error_model", "ensemble")
    set_cell(path, "apogee_ft", 20000)
    assert cli(path, "--points", 300, "-q", capsys=capsys)[0] == 0
    import openpyxl
    wb = openpyxl.load_workbook(path)
    r0, c0 = a1.span(L.F214_AREA.data_range())[:2]
    wb[L.MAIN_SHEET].cell(r0, c0 + 3, 33.0)
    wb.save(path)
    rc, out, err = cli(path, "--points", 300, "-q", capsys=capsys)
    assert rc == 1 and "the F214 rows are typed (or edited), so they have no valid time" in err


# ---------------------------------------------------------------------- 18.18: every note reaches the results
def test_wind_notes_go_into_the_json_and_the_results_area(tmp_path, capsys, open_meteo):
    import openpyxl
    from helpers import named_value
    path = book(tmp_path)
    assert cli("wind", path, "--time", TIME, capsys=capsys)[0] == 0
    wb = openpyxl.load_workbook(path)
    r0, c0 = a1.span(L.F214_AREA.data_range())[:2]
    wb[L.MAIN_SHEET].cell(r0, c0 + 3, 44.0)
    wb.save(path)
    rc, out, err = cli(path, "--points", 300, "--json", capsys=capsys)
    d = json.loads(out)
    note = next(w for w in d["warnings"] if "the F214 rows differ from what the 'Forecast' sheet holds" in w)
    ws = read_book(path)[L.MAIN_SHEET]
    r, c = L.RESULTS.warning_cell(0)
    area = [ws.cell(r + i, c).value for i in range(L.WARNING_ROWS)]
    assert note in area
    assert named_value(read_book(path), "result_warnings") == area[0]


def test_hours_the_model_does_not_reach_are_one_note(tmp_path, capsys, open_meteo):
    import synthetic
    from driftsheet.winds.openmeteo import SURFACE_VARIABLES, level_variables
    path = book(tmp_path)
    hours = 5
    q = dict(hourly=",".join(level_variables() + SURFACE_VARIABLES), start_hour="2026-12-14T10:00",
             end_hour="2026-12-14T14:00")
    body = synthetic.answer("forecast", q)
    for name, values in body["hourly"].items():
        if name != "time":
            values[2:] = [None] * (hours - 2)           # the model stops after two hours
    body["hourly"]["wind_speed_10m"][1] = None         # and loses its 10 m wind in the second
    open_meteo.override = (200, body)
    rc, out, err = cli("wind", path, "--time", TIME, "--hours", hours, capsys=capsys)
    assert rc == 0, err
    lines = [line for line in err.splitlines() if "warning" in line]
    assert sum("are not in the forecast" in line for line in lines) == 1
    assert "3 of the 5 hours asked for are not in the forecast" in err
    assert "2026-12-14T12:00Z, 2026-12-14T13:00Z, 2026-12-14T14:00Z" in err
    assert not any("came back empty" in line for line in lines)
    assert "the 10 m wind is empty for 2026-12-14T11:00Z" in err
    assert read_stored(path, path.read_bytes(), L.FORECAST_SHEET).times == ["2026-12-14T10:00Z", "2026-12-14T11:00Z"]


def test_the_window_and_the_limits_by_hour_both_say_a_stale_ensemble_is_not_flown(tmp_path, capsys, open_meteo):
    path = book(tmp_path, apogee_ft=5000)
    assert cli("wind", path, "--time", TIME, "--hours", 2, "--ensemble", "ecmwf_ifs025", capsys=capsys)[0] == 0
    assert cli("wind", path, "--time", TIME, "--hours", 2, capsys=capsys)[0] == 0   # fetched again, no members
    said = "the 'Ensemble Winds' sheet is stale (the F214 rows were fetched again ("    # no "yes: " in a sentence
    for command in (("window",), ("limits", "--hours")):
        rc, out, err = cli(*command, path, "--points", 300, "--no-save", "--json", capsys=capsys)
        assert rc == 0, err
        warnings = json.loads(out)["warnings"]
        assert any(w.startswith(said) and w.endswith("its members are not flown") for w in warnings), (command, warnings)


@pytest.mark.parametrize("model, change", [("ensemble", "each later hour flies its own hour's members"),
                                           ("forecast", "its σ deep grows with each later hour's age"),
                                           ("paper", None)])
def test_the_limits_by_hour_say_how_each_error_model_changes_in_later_hours(tmp_path, capsys, open_meteo,
                                                                             model, change):
    """The ensemble has no σ deep: each hour flies its own members; the paper's model is the
    same in every hour. (With members stored, the forecast model takes them as its deep error,
    so its case stores none.)"""
    path = book(tmp_path, apogee_ft=5000, error_model=model)
    members = ("--ensemble", "ecmwf_ifs025") if model == "ensemble" else ()
    assert cli("wind", path, "--time", TIME, "--hours", 2, *members, capsys=capsys)[0] == 0
    rc, out, err = cli("limits", path, "--hours", "--points", 300, "--no-save", "--json", capsys=capsys)
    assert rc == 0, err
    fact = json.loads(out)["about"]["Error model"]
    first = f", in {TIME}, the first hour flown"     # issue 36: the hour whose σ it is
    assert fact.endswith(first + (f" ({change})" if change else "")), fact
    assert fact.startswith({"ensemble": "ensemble", "forecast": "forecast error", "paper": "the paper's model"}[model])


def test_an_answer_in_local_time_is_refused_not_stored_at_the_wrong_hour(tmp_path, capsys, open_meteo):
    """Asked in UTC (timezone=GMT), an answer whose times carry an offset would put each hour's
    winds an hour off (BST): refused in one line, the book unchanged."""
    import synthetic
    from driftsheet.winds.openmeteo import SURFACE_VARIABLES, level_variables
    path = book(tmp_path)
    before = digest(path)
    q = dict(hourly=",".join(level_variables() + SURFACE_VARIABLES), start_hour="2026-12-14T10:00",
             end_hour="2026-12-14T10:00")
    body = synthetic.answer("forecast", q)
    body.update(utc_offset_seconds=3600, timezone="Europe/London", timezone_abbreviation="BST")
    open_meteo.override = (200, body)
    rc, out, err = cli("wind", path, "--time", TIME, capsys=capsys)
    assert rc == 1 and digest(path) == before
    assert "+1 h from UTC (utc_offset_seconds 3600), not in UTC as asked" in err and len(err.strip().splitlines()) == 1
