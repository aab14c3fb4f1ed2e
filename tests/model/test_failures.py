"""Failure modes (docs/MODEL.md "Failure modes"): each mode is the ordinary flight with the
failed chutes removed, so each is checked against the model that is already tested."""
import math

import numpy as np
import pytest

from driftsheet import InputError, Inputs, simulate
from driftsheet.model.descent import air_density, mean_pass
from driftsheet.model.drag import DragModel, terminal_velocity
from driftsheet.model.failures import STREAM, failure_modes, mixture_interval
from driftsheet.model.inputs import paper_example
from driftsheet.model.montecarlo import landing_points, slice_sigmas
from driftsheet.model.rso import wilson_interval
from driftsheet.model.wind import WindProfile

#: Which chutes each mode removes: (drogue diameter 0, main diameter 0).
REMOVED = {"nominal": (False, False), "main_fails": (False, True), "drogue_fails": (True, False),
           "nothing_opens": (True, True)}


def dual_deploy(**changes):
    """The paper's flight with a 24 in drogue (so all four modes differ) and a boundary."""
    d = dict(paper_example(), error_model="paper")
    d.update(drogue_diameter_in=24.0, drogue_cd=1.5, range_radius_m=3000.0, apogee_offset_m=200.0,
             apogee_offset_bearing_deg=60.0, points=4000, seed=11)
    d.update(changes)
    return d


def ordinary(d, key):
    """The same flight flown as an ordinary one with the mode's chutes removed."""
    d = dict(d, p_main_fails_pct=0.0, p_drogue_fails_pct=0.0, p_nothing_opens_pct=0.0)
    no_drogue, no_main = REMOVED[key]
    if no_drogue:
        d["drogue_diameter_in"] = 0.0
    if no_main:
        d["main_diameter_in"] = 0.0
    return Inputs.from_dict(d)


FAILING = dict(p_main_fails_pct=3.0, p_drogue_fails_pct=2.0, p_nothing_opens_pct=1.0)


@pytest.mark.parametrize("key", list(REMOVED))
def test_each_modes_mean_pass_is_the_ordinary_flight_with_those_chutes_removed(key):
    d = dual_deploy(**FAILING)
    r = simulate(d)
    o = next(m for m in r.modes if m.key == key)
    inp = ordinary(d, key)
    want = mean_pass(inp, WindProfile.from_rows(inp.f214_input))
    for name in ("time_s", "velocity_ms", "east_m", "north_m", "phase", "density"):
        np.testing.assert_array_equal(getattr(o.mean_pass, name), getattr(want, name), err_msg=name)
    assert o.touchdown.descent_time_s == want.descent_time_s
    assert o.touchdown.landing_speed_ms == want.landing_speed_ms
    assert o.energy.mean_pass_j == want.landing_energy_j == 0.5 * inp.mass_kg * want.landing_speed_ms ** 2
    # the mode's passes are the ordinary flight's passes on the mode's own stream
    e, n = landing_points(want, slice_sigmas(inp, want), r.points, r.seed, inp.correlation_ft, stream=STREAM[key])
    np.testing.assert_array_equal(o.east_m, e)
    np.testing.assert_array_equal(o.north_m, n)
    # ... and its scatter is the ordinary flight's, within the sampling error of 4,000 passes
    plain = simulate(inp)
    se = plain.scatter.sd_east_m / math.sqrt(plain.points)
    assert abs(o.scatter.mean_east_m - plain.scatter.mean_east_m) < 5 * math.sqrt(2) * se
    assert o.scatter.sd_east_m == pytest.approx(plain.scatter.sd_east_m, rel=0.08)


def test_the_body_alone_falls_at_the_appendix_1_speed_of_body_and_fins():
    # v = sqrt(2 m g / (rho (A_body + A_fins))) at the ground, Cd 1 for both (Appendix 1)
    d = dual_deploy(**FAILING)
    r = simulate(d)
    o = next(m for m in r.modes if m.key == "nothing_opens")
    inp = Inputs.from_dict(d)
    drag = DragModel.from_inputs(inp)
    rho = float(air_density(inp, inp.launch_alt_ft))
    v = math.sqrt(2 * inp.mass_kg * inp.gravity / (rho * (drag.body_m2 + drag.fins_m2)))
    assert o.touchdown.landing_speed_ms == pytest.approx(v, rel=1e-12)
    assert o.touchdown.deployment == "body alone from apogee to the ground (no chute)"
    # a failure can only shorten the descent and harden the landing
    nominal = r.modes[0]
    for m in r.modes[1:]:
        assert m.touchdown.descent_time_s < nominal.touchdown.descent_time_s
        assert m.touchdown.landing_energy_j >= nominal.touchdown.landing_energy_j - 1e-9


def test_main_fails_lands_on_the_drogue_at_its_own_equilibrium_speed():
    r = simulate(dual_deploy(**FAILING))
    o = next(m for m in r.modes if m.key == "main_fails")
    inp = Inputs.from_dict(dual_deploy())
    drag = DragModel.from_inputs(inp)
    rho = float(air_density(inp, inp.launch_alt_ft))
    assert o.touchdown.landing_speed_ms == pytest.approx(
        float(terminal_velocity(inp.mass_kg, inp.gravity, rho, drag.phase1_m2)), rel=1e-12)
    assert set(np.unique(o.mean_pass.velocity_ms > 0)) == {True}


def test_the_combined_probability_is_the_weighted_sum_of_the_modes():
    # a boundary tight enough that every mode lands partly outside
    d = dual_deploy(range_radius_m=2000.0, correlation_ft="profile", **FAILING)
    r = simulate(d)
    weights = {"nominal": 0.94, "main_fails": 0.03, "drogue_fails": 0.02, "nothing_opens": 0.01}
    total = sum(weights[o.key] * o.outside.p for o in r.modes)
    assert r.combined.p == pytest.approx(total, abs=1e-15)
    assert 0 < r.combined.p < 1
    # MOVER: P -/+ sqrt(sum (w (P_m - l_m))²), sqrt(sum (w (u_m - P_m))²) from each mode's Wilson interval
    lo = total - math.sqrt(sum((weights[o.key] * (o.outside.p - o.outside.ci_low)) ** 2 for o in r.modes))
    hi = total + math.sqrt(sum((weights[o.key] * (o.outside.ci_high - o.outside.p)) ** 2 for o in r.modes))
    assert (r.combined.ci_low, r.combined.ci_high) == (pytest.approx(lo, abs=1e-15), pytest.approx(hi, abs=1e-15))
    for o in r.modes:  # each mode's own interval is the Wilson interval of its count
        assert (o.outside.ci_low, o.outside.ci_high) == wilson_interval(o.outside.outside, o.outside.points)
    # and the combined P drives the advice
    risk = r.decision.risks[0]
    assert risk.combined and risk.p == r.combined.p


def test_the_mixture_interval_of_one_mode_is_its_wilson_interval():
    lo, hi = wilson_interval(37, 5000)
    assert mixture_interval([(1.0, 37 / 5000, lo, hi)]) == (pytest.approx(37 / 5000), pytest.approx(lo),
                                                            pytest.approx(hi))


def test_modes_that_share_the_ensembles_members_add_their_half_widths():
    """Independent modes add in quadrature; modes whose intervals come from the same members
    add linearly, so the combination is never narrower than each mode's member floor (0 of 11
    members: 25.88 %); it was 25.37 %, under the floor the advice's warning states."""
    from driftsheet.model.rso import proportion_interval
    floor = proportion_interval(0.0, 11)[1]
    terms = [(0.98, 0.0, 0.0, floor), (0.02, 0.0, 0.0, floor)]
    assert mixture_interval(terms)[2] == pytest.approx(floor * math.hypot(0.98, 0.02))
    assert mixture_interval(terms, shared=True) == (0.0, 0.0, pytest.approx(floor))
    lo, hi = (0.01, 0.03), (0.05, 0.09)
    p, low, high = mixture_interval([(0.7, 0.02, lo[0], lo[1]), (0.3, 0.07, hi[0], hi[1])], shared=True)
    assert p == pytest.approx(0.7 * 0.02 + 0.3 * 0.07)
    assert (low, high) == (pytest.approx(0.7 * lo[0] + 0.3 * hi[0]), pytest.approx(0.7 * lo[1] + 0.3 * hi[1]))


def test_with_every_failure_probability_zero_the_results_are_todays():
    d = dual_deploy()
    with_modes = simulate(d)
    assert with_modes.combined is None
    # the nominal passes are exactly those of the kernel's own stream, as driftsheet 0.1 drew them
    inp = Inputs.from_dict(d)
    prof = mean_pass(inp, WindProfile.from_rows(inp.f214_input))
    e, n = landing_points(prof, slice_sigmas(inp, prof), inp.points, inp.seed, inp.correlation_ft)
    np.testing.assert_array_equal(with_modes.east_m, e)
    np.testing.assert_array_equal(with_modes.north_m, n)
    # no failure mode flies passes, and the advice rests on the nominal P(outside) of each model
    assert not any(o.flown for o in with_modes.modes[1:])
    assert with_modes.decision.risks[0].p == with_modes.rso.outside.p
    assert with_modes.decision.risks[0].ci_high == with_modes.rso.outside.ci_high


def test_modes_that_fly_the_same_descent_are_one_mode_with_the_probabilities_added():
    # the paper's rocket has no drogue: drogue fails = nominal, main fails = nothing opens
    d = paper_example()
    d.update(p_main_fails_pct=2.0, p_drogue_fails_pct=5.0, p_nothing_opens_pct=1.0)
    modes = failure_modes(Inputs.from_dict(d))
    assert [(m.key, m.same_as) for m in modes] == [("nominal", ("drogue_fails",)), ("main_fails", ("nothing_opens",))]
    assert [m.probability for m in modes] == [pytest.approx(0.92 + 0.05), pytest.approx(0.03)]
    # motor ejection without a drogue: the main from apogee, or the body alone
    d.update(main_ft=d["apogee_ft"])
    modes = failure_modes(Inputs.from_dict(d))
    assert [m.key for m in modes] == ["nominal", "main_fails"]
    r = simulate(d, points=500, seed=1)
    assert r.modes[0].touchdown.deployment == "motor ejection: main from apogee"
    assert r.modes[1].touchdown.deployment == "body alone from apogee to the ground (no chute)"


def test_failure_probabilities_over_100_percent_are_refused():
    with pytest.raises(InputError) as e:
        Inputs.from_dict(dual_deploy(p_main_fails_pct=60, p_drogue_fails_pct=30, p_nothing_opens_pct=20))
    assert e.value.key == "p_nothing_opens_pct" and "110 %" in e.value.problem


def test_the_json_carries_every_mode_and_the_combined_probability():
    r = simulate(dual_deploy(**FAILING))
    d = r.to_dict()
    assert [m["mode"] for m in d["failure_modes"]] == ["nominal", "main_fails", "drogue_fails", "nothing_opens"]
    for m, o in zip(d["failure_modes"], r.modes):
        assert set(m) >= {"mode", "probability", "mean_pass", "scatter", "probability_outside", "landing_energy_j"}
        assert m["probability"] == pytest.approx(o.mode.probability)
        assert m["mean_pass"]["pad_range_m"] == o.pad_range_m
        assert m["probability_outside"]["p"] == o.outside.p
        assert m["scatter"]["ellipses"][-1]["semi_major_m"] == o.scatter.ellipses[-1].semi_major_m
        assert m["landing_energy_j"]["threshold"] == 20.0
    c = d["combined_probability_outside"]
    assert (c["p"], c["ci_low"], c["ci_high"]) == (r.combined.p, r.combined.ci_low, r.combined.ci_high)


def test_a_book_run_by_driftsheet_0_1_runs_to_the_same_landings_with_no_failures_set():
    # tests/data/v0_1-results.xlsx: the paper sample, 300 points, seed 2, as driftsheet 0.1 ran it.
    # 0.3 draws its per-slice normals by Box-Muller (docs/MODEL.md "Randomness and
    # variability"), so a seed no longer repeats 0.1's landings draw for draw: the same model
    # must give the same distribution of landings, and 0.1's statistics within their errors.
    from pathlib import Path

    import openpyxl
    from scipy import stats as sps

    from driftsheet.workbook.reader import check_inputs
    from driftsheet.workbook.reader import read_book_inputs
    path = Path(__file__).resolve().parent.parent / "data" / "v0_1-results.xlsx"
    book = read_book_inputs(path, path.read_bytes())
    inp = check_inputs(book.values, book.locator, path.name)
    assert not any(inp.failure_probabilities.values())
    r = simulate(inp, points=20_000, seed=2)
    ws = openpyxl.load_workbook(path, read_only=True)["Landing Points"]
    rows = list(ws.iter_rows(min_row=3, max_col=3, values_only=True))
    old_e = np.array([row[1] for row in rows], dtype=float)
    old_n = np.array([row[2] for row in rows], dtype=float)
    assert old_e.size == 300
    for new, old in ((r.east_m, old_e), (r.north_m, old_n), (np.hypot(r.east_m, r.north_m), np.hypot(old_e, old_n))):
        assert sps.ks_2samp(new, old).pvalue > 1e-3
    main = openpyxl.load_workbook(path, read_only=True)["Input & Output"]
    old_mean, old_sd = main["I5"].value, main["J5"].value           # 0.1's range mean and SD, m
    assert abs(r.scatter.range_m.mean - old_mean) < 4 * old_sd / np.sqrt(300)
    assert abs(r.scatter.range_m.sd / old_sd - 1) < 4 / np.sqrt(2 * 300)   # SE of an SD: sd / sqrt(2n)


def test_a_blank_chance_is_not_given_never_zero(tmp_path, capsys):
    """Issue 36: a chance the user never typed printed as "a chance of 0 %" (a 5,129 J ballistic
    landing was listed that way). Blank is not 0: the descent says "chance not given", still
    shows where it lands and with what energy (the body alone, v = sqrt(2 m g / (ρ Σ A Cd)) at
    the ground: ½ m v² = m² g / (ρ Σ A Cd)), and it is left out of the combined P(outside),
    which says so; a chance typed as 0 stays "a chance of 0 %"."""
    import json

    from helpers import cli
    d = dual_deploy(correlation_ft="profile", range_radius_m=2000.0, p_main_fails_pct=3.0)
    for k in ("p_drogue_fails_pct", "p_nothing_opens_pct"):
        d.pop(k, None)                                     # never typed
    inp = Inputs.from_dict(d)
    assert (inp.p_drogue_fails_pct, inp.p_nothing_opens_pct) == (None, None)
    r = simulate(inp)
    modes = {o.key: o for o in r.modes}
    both = modes["nothing_opens"]
    assert both.mode.chance == "chance not given" and not both.flown
    drag = DragModel.from_inputs(inp)
    rho = float(air_density(inp, inp.launch_alt_ft))
    assert both.energy.mean_pass_j == pytest.approx(inp.mass_kg ** 2 * inp.gravity / (rho * (drag.body_m2 +
                                                                                              drag.fins_m2)), rel=1e-12)
    # the combined P(outside) is the typed modes' alone, and says what it leaves out
    total = 0.97 * modes["nominal"].outside.p + 0.03 * modes["main_fails"].outside.p
    assert r.combined.p == pytest.approx(total, abs=1e-15)
    assert r.combined.left_out == "drogue only fails and both fail left out: their chance not given"
    assert "all descents weighted by their chances (drogue only fails and both fail left out: their chance not " \
           "given)" in r.advice
    src = tmp_path / "blank.json"
    src.write_text(json.dumps(d))
    rc, out, err = cli(src, "--no-save", capsys=capsys)
    assert rc == 0, err
    line = next(x for x in out.splitlines() if x.startswith("If both fail"))
    assert line.startswith(f"If both fail (nothing opens), chance not given: touchdown {both.pad_range_m:,.0f} m at ")
    assert line.endswith(f", {both.energy.mean_pass_j:,.0f} J") and "0 %" not in line
    assert next(x for x in out.splitlines() if x.startswith("Combined")).endswith(
        "; drogue only fails and both fail left out: their chance not given")
    rc, out, err = cli(src, "--no-save", "--json", capsys=capsys)
    by = {m["mode"]: m for m in json.loads(out)["failure_modes"]}
    assert by["nothing_opens"]["probability"] is None and by["nothing_opens"]["chance"] == "chance not given"
    # typed as 0, it is given: a chance of 0 %
    zero = simulate(dict(d, p_nothing_opens_pct=0.0))
    assert next(o for o in zero.modes if o.key == "nothing_opens").mode.chance == "a chance of 0 %"
    # the book's Failure modes area reads a blank cell as not given, and its table says so
    from driftsheet.workbook.template import template_bytes
    from helpers import named_value, read_book
    book = tmp_path / "blank.xlsx"
    book.write_bytes(template_bytes(inp))
    assert cli(book, "-q", capsys=capsys)[0] == 0
    wb = read_book(book)
    assert named_value(wb, "p_nothing_opens_pct") is None
    from driftsheet.workbook import layout as L
    r0, c0 = L.RESULTS.mode_cell(0, L.MODE_KEYS.index("nothing_opens"))
    assert wb[L.MAIN_SHEET].cell(r0, c0).value == "not given"
    r1, c1 = L.RESULTS.mode_cell(0, L.MODE_KEYS.index("main_fails"))
    assert wb[L.MAIN_SHEET].cell(r1, c1).value == pytest.approx(0.03)
