"""Calibration recovers known values from flights simulated with them."""

import json

import numpy as np
import pytest

from driftsheet.xlsx import a1
from driftsheet import Inputs
from driftsheet.model.calibrate import Flight, fit
from driftsheet.model.descent import mean_pass
from driftsheet.model.inputs import paper_example
from driftsheet.model.montecarlo import landing_points, slice_sigmas
from helpers import read_book


def synthetic_flights(n_flights, k_r, k_v, lam, seed, apogees=(4000, 8000), vrb=0.7, slice_ft=100.0):
    """Flights with random F214 profiles (some VRB layers), each 'observed' as one pass of
    the model with the true parameters."""
    rng = np.random.default_rng(seed)
    flights = []
    for i in range(n_flights):
        rows = []
        for alt in (0, 2, 5, 10, 18):
            rows.append([alt, float(rng.uniform(0, 360)), 0, float(rng.uniform(3, 25))])
        if rng.random() < vrb:
            rows[int(rng.integers(0, 3))][2] = 1
        d = paper_example()
        d.update(f214_input=rows, apogee_ft=float(rng.uniform(*apogees)), main_ft=800.0, launch_alt_ft=300.0,
                 k_random=k_r, k_variability=k_v, correlation_ft=lam, slice_ft=slice_ft)
        inp = Inputs.from_dict(d)
        prof = mean_pass(inp)
        e, n = landing_points(prof, slice_sigmas(inp, prof), 1, int(rng.integers(1 << 30)), lam)
        flights.append(Flight(f"F{i + 1}", inp.replace(k_random=1.0, k_variability=1.0), float(e[0]), float(n[0])))
    return flights


@pytest.mark.slow
def test_calibration_recovers_k_r_and_k_v_in_most_seeds():
    truth = dict(k_random=1.8, k_variability=0.6)
    hits = {name: 0 for name in truth}
    seeds = range(1, 7)
    for seed in seeds:
        res = fit(synthetic_flights(24, truth["k_random"], truth["k_variability"], 0.0, seed))
        for name, value in truth.items():
            est, se = res.estimates[name], res.standard_errors[name]
            hits[name] += abs(est - value) < 2 * se
            lo, hi = res.intervals[name]
            assert lo < est < hi and se > 0
        assert len(res.flights) == 24 and all(f["z"] >= 0 for f in res.flights)
        # the observed landings are draws from the fitted model: their z² average about 2
        assert 1.0 < np.mean([f["z"] ** 2 for f in res.flights]) < 3.5
    # within two standard errors should happen in about 95 % of seeds: ask for 5 of 6
    assert all(h >= len(seeds) - 1 for h in hits.values()), hits


@pytest.mark.slow
@pytest.mark.parametrize("seed", [3, 4])
def test_calibration_recovers_lambda_when_asked(seed):
    # lambda is told apart from k_r by how the spread grows with the length of the descent,
    # so the flights span 3,000 to 18,000 ft; its interval stays wide, and honestly so. Its
    # likelihood is skewed in log lambda: on these two sets the Wald interval (estimate ± 1.96
    # standard errors in log lambda) misses the truth, and the profile-likelihood interval holds it
    import math
    flights = synthetic_flights(30, 1.0, 1.0, 2000.0, seed=seed, apogees=(3000, 18000), vrb=0.0, slice_ft=200.0)
    res = fit(flights, fit_correlation=True)
    lo, hi = res.intervals["correlation_ft"]
    assert lo < 2000.0 < hi
    est, se = res.estimates["correlation_ft"], res.standard_errors["correlation_ft"]
    wald = est * math.exp(-1.96 * se / est), est * math.exp(1.96 * se / est)
    assert not wald[0] < 2000.0 < wald[1] and lo < est < hi
    lo, hi = res.intervals["k_random"]
    assert lo < 1.0 < hi
    assert "correlation_ft" in res.model_tuning()


def test_without_vrb_layers_k_v_is_fixed_and_said_so():
    flights = [f for f in synthetic_flights(12, 1.2, 1.0, 0.0, seed=5) if not mean_pass(f.inputs).variable.any()]
    if len(flights) < 3:
        pytest.fail("the synthetic set should hold flights without a VRB layer")
    res = fit(flights)
    assert "k_variability" not in res.estimates and res.fixed["k_variability"] == 1.0
    assert any("cannot be fitted" in n for n in res.notes)


@pytest.mark.slow
def test_calibrate_command_on_the_sample_writes_model_tuning_values(tmp_path, capsys):
    import json
    import shutil

    from driftsheet.workbook import layout as L
    from helpers import ROOT, cli
    sample = ROOT / "samples" / "flights-synthetic.xlsx"
    book = tmp_path / "flights.xlsx"
    shutil.copy(sample, book)
    rc, out, err = cli("calibrate", book, "--model", "paper", "--json", capsys=capsys)
    assert rc == 0, err
    d = json.loads(out)
    # the sample's synthetic flights were made with k_random = 1.5 and k_variability = 0.8
    for key, truth in (("k_random", 1.5), ("k_variability", 0.8)):
        lo, hi = d["intervals_95"][key]
        assert lo < truth < hi
    assert set(d["model_tuning"]) == {"error_model", "k_random", "k_variability", "correlation_ft"}
    ws = read_book(book)[L.CALIBRATION_SHEET]
    rows = {ws.cell(r, 1).value: ws.cell(r, 3).value for r in range(3, 6)}
    assert rows["k_random"] == d["model_tuning"]["k_random"]


def one_flight_book(tmp_path, capsys, changes=None, drop_column=None):
    """A flights workbook from `driftsheet new --flights` with flight 'A' (the paper's rocket)
    typed in, ``changes`` to its cells and the key of ``drop_column`` cleared from row 2.
    Returns the book and the keys of its columns as written."""
    import openpyxl

    from driftsheet.workbook import layout as L
    from helpers import cli
    book = tmp_path / "flights.xlsx"
    assert cli("new", "--flights", book, capsys=capsys)[0] == 0
    wb = openpyxl.load_workbook(book)
    ws, fs = wb[L.FLIGHTS_SHEET], wb[L.FLIGHT_F214_SHEET]
    keys = [c.value for c in ws[2]]
    if drop_column:
        ws.cell(2, keys.index(drop_column) + 1).value = None  # the column is gone
    d = paper_example()
    rec = dict(flight="A", landed_east_m=-1000, landed_north_m=-500, **{k: d[k] for k in L.FLIGHT_INPUT_KEYS})
    rec.update(changes or {})
    for j, k in enumerate(keys, start=1):
        ws.cell(3, j, rec.get(k))
    for i, r in enumerate(d["f214_input"]):
        for j, v in enumerate(["A", *r], start=1):
            fs.cell(3 + i, j, v)
    wb.save(book)
    return book, keys


def test_new_flights_layout_and_a_bad_cell_is_named(tmp_path, capsys):
    from helpers import cli
    book, keys = one_flight_book(tmp_path, capsys, {"mass_kg": "heavy"})
    rc, out, err = cli("calibrate", book, capsys=capsys)
    col = a1.ref(3, keys.index("mass_kg") + 1)
    assert rc == 1 and f"cell {col} (flight 'A', mass_kg)" in err and "'heavy'" in err


def test_a_missing_rocket_column_is_an_error_not_a_default(tmp_path, capsys):
    from helpers import cli
    book, _ = one_flight_book(tmp_path, capsys, drop_column="body_diameter_in")
    rc, out, err = cli("calibrate", book, capsys=capsys)
    assert rc == 1 and "flight 'A'" in err and "body_diameter_in" in err and "missing" in err


def test_the_forecast_fit_gives_no_plus_minus_only_profile_intervals(tmp_path, capsys):
    """The synthetic flights were made with the paper's model: under the forecast model the
    curvature at the maximum means nothing (a σ at its bound of 0), so neither the console nor
    the Calibration sheet gives a standard error; each interval is a profile one, its bound said."""
    import openpyxl
    from helpers import ROOT, cli
    rc, out, err = cli("calibrate", ROOT / "samples" / "flights-synthetic.xlsx", "-o", tmp_path / "cal.xlsx",
                       capsys=capsys)
    assert rc == 0, err
    line = next(x for x in out.splitlines() if x.strip().startswith("sigma_deep_ms"))
    assert "±" not in line and "inf" not in line and "(95 %: " in line
    ws = openpyxl.load_workbook(tmp_path / "cal.xlsx")["Calibration"]
    head = [c.value for c in ws[2]]
    assert "± standard error" not in head and "95 % low" in head


def test_two_flights_cannot_fix_l_so_no_sigma_is_offered_at_another_l(tmp_path, capsys):
    """Two recorded flights cannot fix L as well as both σ: --fit-correlation says so and fits
    at the book's L, as without it; the intervals of both σ run to their bound 0; whatever is
    offered is a complete setting the book accepts, or nothing."""
    import shutil

    from driftsheet.model.inputs import SPEC_BY_KEY
    from helpers import ROOT, cli
    shutil.copytree(ROOT / "samples" / "real-descents", tmp_path / "rd")
    assert cli("flight", *sorted((tmp_path / "rd").glob("*.csv")), "-o", tmp_path / "real.xlsx", "-q",
               capsys=capsys)[0] == 0
    rc, out, err = cli("calibrate", tmp_path / "real.xlsx", "--fit-correlation", "--json", capsys=capsys)
    assert rc == 0, err
    d = json.loads(out)
    assert any(n.startswith("local_length_ft is not determined by these flights") for n in d["notes"])
    assert "local_length_ft" not in d["estimates"] and d["fixed"]["local_length_ft"] == 2000
    rc, out2, err = cli("calibrate", tmp_path / "real.xlsx", "--json", capsys=capsys)
    plain = json.loads(out2)
    assert (d["estimates"], d["intervals_95"], d["model_tuning"]) == (plain["estimates"], plain["intervals_95"],
                                                                      plain["model_tuning"])
    for key in ("sigma_deep_ms", "sigma_local_ms"):
        assert d["intervals_95"][key][0] == 0.0 and d["intervals_reach_bound"][key][0] is True
    assert d["model_tuning"] in ({}, d["setting"])
    for key, value in d["setting"].items():
        SPEC_BY_KEY[key].rule.convert(key, value, SPEC_BY_KEY[key].unit)   # raises if the book would refuse it


def test_too_few_flights_is_one_line_naming_the_file(tmp_path, capsys):
    import shutil

    from helpers import ROOT, cli
    shutil.copy(ROOT / "samples" / "real-descents" / "R3320833.csv", tmp_path / "R3320833.csv")
    assert cli("flight", tmp_path / "R3320833.csv", "-o", tmp_path / "one.xlsx", "-q", capsys=capsys)[0] == 0
    rc, out, err = cli("calibrate", tmp_path / "one.xlsx", "-o", tmp_path / "c.xlsx", capsys=capsys)
    assert (rc, out) == (1, "") and not (tmp_path / "c.xlsx").exists()
    assert err == ("driftsheet: error: one.xlsx: has 1 flight; expected at least 2 recorded flights (20 or more "
                   "for a useful fit)\n")


def test_an_empty_flights_layout_says_what_to_put_in_it(tmp_path, capsys):
    from helpers import cli
    book = tmp_path / "fl.xlsx"
    assert cli("new", "--flights", book, "-q", capsys=capsys)[0] == 0
    for command in ("calibrate", "verify"):
        rc, out, err = cli(command, book, "--no-save", capsys=capsys)
        assert rc == 1 and err == (
            "driftsheet: error: fl.xlsx: sheet 'Flights' has no flights from row 3; expected one row per flight there "
            "(the columns named in row 1), its F214 rows on 'Flight F214', or the flights read from recorded tracks "
            "with `driftsheet flight TRACK... -o FLIGHTS.xlsx`\n")


@pytest.mark.parametrize("model", ["forecast", "paper"])
def test_the_fitted_values_name_the_input_area_that_holds_each(tmp_path, capsys, model):
    """The forecast model's σ live in the Error model area, the paper's k_r and k_v in Model
    tuning: the console line, and the Calibration sheet's Area column, say which, from the
    layout; and the values are written as a user types them (2000, not 2000.0)."""
    import shutil

    import openpyxl

    from driftsheet.workbook import layout as L
    from helpers import ROOT, cli
    book = tmp_path / "flights.xlsx"
    shutil.copy(ROOT / "samples" / "flights-synthetic.xlsx", book)
    # the forecast model's fit is offered only as a complete setting that predicts better out of sample: against
    # a current setting ten times too wide (typed on the flights) the fit does
    if model == "forecast":
        from driftsheet.workbook.flights import flights_template_bytes, read_flights  # noqa: F401
        from openpyxl import load_workbook
        wb = load_workbook(book)
        ws = wb["Flights"]
        for key in ("sigma_deep_ms", "sigma_local_ms"):
            col = ws.max_column + 1
            ws.cell(2, col, key)
            ws.cell(1, col, key)
            for r in range(3, ws.max_row + 1):
                ws.cell(r, col, 20.0)
        wb.save(book)
    rc, out, err = cli("calibrate", book, "--model", model, capsys=capsys)
    assert rc == 0, err
    line = next(x for x in out.splitlines() if "ype into the book: " in x)
    line = line[line.index("ype into the book: ") - 1:]
    assert ".0," not in line + "," and "Paste into Model tuning" not in out
    ws = openpyxl.load_workbook(book)[L.CALIBRATION_SHEET]
    head = [c.value for c in ws[2]]
    rows = [[c.value for c in r] for r in ws.iter_rows(min_row=3) if r[0].value in L.AREA_OF_KEY]
    assert rows
    for row in rows:
        area = row[head.index("Area")]
        assert area == L.AREA_OF_KEY[row[0]].title
        assert f"{area} area: " in line and f"{row[0]} = " in line.split(f"{area} area: ")[1]
    assert L.AREA_OF_KEY["sigma_deep_ms" if model == "forecast" else "k_random"].title in ws.cell(1, 1).value


def test_the_flights_layout_headers_never_stack_brackets(tmp_path, capsys):
    """'Launch site latitude (° (blank = none))' read as two brackets; a unit's own note goes in
    after a comma: '(°, blank = none)'."""

    from driftsheet.workbook import layout as L
    from helpers import cli
    book = tmp_path / "f.xlsx"
    assert cli("new", "--flights", book, "-q", capsys=capsys)[0] == 0
    heads = [c.value for c in read_book(book)[L.FLIGHTS_SHEET][1] if c.value]
    assert heads and all(h.count("(") <= 1 and h.count(")") <= 1 for h in heads), heads
    assert "Launch site latitude (°, blank = none)" in heads and "Launch site longitude (°, east +)" in heads


def test_the_calibration_sheet_keeps_sigma_a_sigma_and_its_labels_whole(tmp_path, capsys):
    """Its per-flight title began 'Σ m: the RMS ...' (σ capitalised is a sum), and its Label
    column cut 'Error model (advice follows it)' at 16 characters."""
    import shutil

    import openpyxl

    from driftsheet.workbook import layout as L
    from helpers import ROOT, cli
    book = tmp_path / "flights.xlsx"
    shutil.copy(ROOT / "samples" / "flights-synthetic.xlsx", book)
    assert cli("calibrate", book, "--model", "paper", "-q", capsys=capsys)[0] == 0
    ws = openpyxl.load_workbook(book)[L.CALIBRATION_SHEET]
    texts = [c.value for row in ws.iter_rows() for c in row if isinstance(c.value, str)]
    assert any("σ m: the RMS" in t for t in texts) and not any("Σ" in t for t in texts)
    labels = [ws.cell(r, 2).value for r in range(3, ws.max_row + 1) if ws.cell(r, 1).value in L.AREA_OF_KEY]
    assert labels and ws.column_dimensions["B"].width >= max(len(x) for x in labels)


def test_the_simplex_starts_wide_enough_to_move_from_a_parameter_at_log_1():
    """SciPy's default simplex steps 0.00025 from a start of 0, inside its own tolerances: from
    log k = 0 (k = 1) it stopped where it began, which left the paper's k_r and k_v at 1.000
    with λ fitted. The calibration's simplex steps 0.5 a log parameter, and restarts once."""
    from scipy.optimize import minimize

    from driftsheet.model.calibrate import _simplex_min
    f = lambda u: 0.5 * ((u[0] - 0.4) ** 2 + (u[1] + 0.3) ** 2)
    stuck = minimize(f, [0.0, 0.0], method="Nelder-Mead", options=dict(xatol=1e-3, fatol=1e-3))
    assert np.allclose(stuck.x, 0.0, atol=1e-3)        # the failure: it never left the start
    assert np.allclose(_simplex_min(f, np.zeros(2), 400).x, [0.4, -0.3], atol=5e-3)


def test_a_profile_intervals_end_is_where_the_profile_likelihood_has_risen_by_its_chi_square_half():
    """The law of a profile interval, checked by an independent profile: at the reported upper
    end of σ_deep on the synthetic flights, the negative log-likelihood minimised over σ_local
    alone (a bounded scalar search, not the fit's simplex) stands χ²₁(0.95)/2 = 1.92 above the
    maximum. The fit's old inner start stayed in a flat corner and put that end at 1.06 m/s,
    where the rise is 22."""
    import math

    from scipy.optimize import minimize_scalar

    from driftsheet.model.calibrate import Z95, _nll_one, _prepare, fit_forecast
    from driftsheet.model.forecast_error import VectorError, component_variance, local_sum
    from driftsheet.workbook.flights import read_flights
    from helpers import ROOT
    flights = read_flights(ROOT / "samples" / "flights-synthetic.xlsx")
    res = fit_forecast(flights, tails="gaussian", cross_validate=False)
    prepared = [_prepare(f) for f in flights]
    length = flights[0].inputs.local_length_ft

    def nll(deep: float, local: float) -> float:
        total = 0.0
        for p in prepared:
            inp = p.flight.inputs
            d = deep + inp.sigma_growth_ms_per_h * inp.forecast_age_h
            var = component_variance(p.prof, VectorError(d, local, length), local_sum(p.prof, length))
            mu = np.array([p.prof.landing_east_m, p.prof.landing_north_m]) + np.asarray(p.offset)
            total += _nll_one(np.array([p.flight.observed_east_m, p.flight.observed_north_m]), mu,
                              np.eye(2) * (var + 1e-6))[0]
        return total

    f0 = -res.log_likelihood
    hi = res.intervals["sigma_deep_ms"][1]
    rise = minimize_scalar(lambda u: nll(hi, math.exp(u)), bounds=(-25.0, 3.0), method="bounded").fun - f0
    assert rise == pytest.approx(0.5 * Z95 ** 2, abs=0.05)
