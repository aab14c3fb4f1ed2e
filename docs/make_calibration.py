"""Rebuild docs/CALIBRATION.md from the calibration flights (run from the repository root):

    python3 docs/make_calibration.py

The flights are the EOSS balloon flights in ../shared/real-descents/eoss-calibration/ (APRS
tracks, with their README), read as a user reads them: `driftsheet flight ... --time-zone
America/Denver` into a flights workbook. Everything below is computed from that workbook by
driftsheet's own fits and judgements; nothing is typed in by hand. The defaults it reports are
the ones driftsheet/model/inputs.py declares (tests/model/test_eoss_calibration.py checks that
they are still what these flights give).
"""
from __future__ import annotations

import contextlib
import io
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
EOSS = ROOT.parent / "shared" / "real-descents" / "eoss-calibration"
OUT = ROOT / "docs" / "CALIBRATION.md"
SPLITS = 300


def read_eoss(folder: Path) -> tuple[list, str]:
    """The flights workbook `driftsheet flight` makes of every track, read back; and what it printed."""
    from driftsheet.cli import main
    from driftsheet.workbook.flights import read_flights
    book = folder / "eoss.xlsx"
    tracks = sorted(p for p in EOSS.glob("eoss-*.csv") if not p.name.endswith("_metadata.csv"))
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["flight", *map(str, tracks), "-o", str(book), "--time-zone", "America/Denver"]) == 0
    return read_flights(book), out.getvalue()


def with_inputs(flights, **changes):
    from driftsheet.model.calibrate import Flight
    return [Flight(f.name, f.inputs.replace(**changes), f.observed_east_m, f.observed_north_m) for f in flights]


def typed_dof(dof: float):
    return "gaussian" if not math.isfinite(dof) else dof


def coverage_rows(flights, settings: dict[str, dict]) -> list[str]:
    """Markdown rows: each setting's forecast model (and profile) judged on the flights."""
    from driftsheet.model.verify import LEVELS, verify
    rows = []
    profile = None
    for label, s in settings.items():
        res = verify(with_inputs(flights, **s))
        c = res.coverage[0]
        profile = next(x for x in res.coverage if x.model == "profile")
        rows.append(_row(label, c, LEVELS))
    paper = next(x for x in res.coverage if x.model == "paper")
    rows.append(_row("the paper's model (independent slices)", paper, LEVELS))
    rows.append(_row("`profile` (one error for the whole column)", profile, LEVELS))
    return rows


def _row(label, c, levels) -> str:
    cells = [f"{c.inside[p]} of {c.flights} (p = {c.binomial_p(p):.3f})" for p in levels]
    return f"| {label} | " + " | ".join(cells) + f" | {c.median_ellipse95_km2:.1f} km² |"


#: The defaults before this calibration (Gaussian, growth 0.1 m/s per hour), which issue 38 judged on
#: 40 flights the project does not have.
EARLIER = dict(sigma_deep_ms=1.5, sigma_local_ms=2.0, tail_dof="gaussian", sigma_growth_ms_per_h=0.1)


def radius_ratios(data, dflt: dict) -> dict[float, tuple[float, float]]:
    """For each region (50, 95, 99.7 %), the median and the largest over the flights, each at its
    own age, of the defaults' region radius over the earlier defaults' (:data:`EARLIER`)."""
    from driftsheet.model.forecast_fit import LocalSums
    from driftsheet.model.tails import dof_of, region_z2
    from driftsheet.model.verify import LEVELS
    s = LocalSums(data)(dflt["local_length_ft"])

    def var(d: dict) -> np.ndarray:
        deep = d["sigma_deep_ms"] + d["sigma_growth_ms_per_h"] * data.age_h
        return 0.5 * data.t2 * deep ** 2 + 0.5 * s * d["sigma_local_ms"] ** 2

    out = {}
    for p in LEVELS:
        r = np.sqrt(var(dflt) / var(EARLIER) * region_z2(p, dof_of(dflt["tail_dof"])) /
                    region_z2(p, dof_of(EARLIER["tail_dof"])))
        out[p] = (float(np.median(r)), float(r.max()))
    return out


def split_test(flights, defaults, rng) -> dict:
    """Half the flights calibrate, the other half judge. The defaults are remade from the
    calibrating half alone (:func:`default_setting`, the defaults' own procedure): the shipped
    defaults were fitted on every flight, the judging half too, and would judge it in sample.
    Counted: how often `calibrate`'s rule on that half, with those defaults as the book's
    setting, leaves the book with a setting (the one it recommends, or the defaults) that
    predicts the other half worse than those defaults; and how often those defaults cover the
    other half as nominal (exact binomial, 5 %)."""
    from driftsheet.model.forecast_fit import (LocalSums, current_setting, default_setting, fit_forecast_setting,
                                               flight_data)
    from driftsheet.model.verify import LEVELS, coverage_of, judge, models_to_verify
    data = flight_data(flights)
    n = len(flights)
    worse = recommended = 0
    consistent = {p: 0 for p in LEVELS}
    for _ in range(SPLITS):
        pick = np.zeros(n, dtype=bool)
        pick[rng.choice(n, n // 2, replace=False)] = True
        test = [f for f, k in zip(flights, pick) if not k]
        tdata = data.subset(~pick)
        s, _ = default_setting([f for f, k in zip(flights, pick) if k], data=data.subset(pick))
        own = dict(sigma_deep_ms=s.sigma_deep_ms, sigma_local_ms=s.sigma_local_ms, tail_dof=typed_dof(s.dof))
        train = with_inputs([f for f, k in zip(flights, pick) if k], **own)
        base = current_setting(train[0].inputs)
        fit = fit_forecast_setting(train, data=data.subset(pick))
        used = fit.setting if fit.recommended else base
        recommended += fit.recommended
        sums = LocalSums(tdata)
        if used.log_densities(tdata, sums).sum() < base.log_densities(tdata, sums).sum() - 1e-9:
            worse += 1
        judged = with_inputs(test, **own)
        c = coverage_of("forecast", "", [judge(models_to_verify(f.inputs)[0][1], f) for f in judged])
        for p in LEVELS:
            consistent[p] += c.consistent(p)
    return dict(worse=worse, recommended=recommended, consistent=consistent, train=n // 2, test=n - n // 2)


def leave_one_out(flights) -> dict:
    """Each flight judged by the defaults' procedure (:func:`default_setting`) fitted on the
    other flights, and by the same with Gaussian tails (σ_total fitted at the held share): the
    coverage of flights each fit has not seen, and the range of the fits' σ_total and ν."""
    from driftsheet.model.forecast_fit import default_setting, fit_at_share, flight_data
    from driftsheet.model.verify import coverage_of, judge, models_to_verify
    data = flight_data(flights)
    judged = {"t": [], "gaussian": []}
    totals, dofs = [], []
    for i, f in enumerate(flights):
        keep = np.ones(len(flights), dtype=bool)
        keep[i] = False
        train = [g for g, k in zip(flights, keep) if k]
        s, _ = default_setting(train, data=data.subset(keep))
        gs, _ = fit_at_share(train, tails="gaussian", data=data.subset(keep))
        totals.append(math.hypot(s.sigma_deep_ms, s.sigma_local_ms))
        dofs.append(s.dof)
        for key, fit in (("t", s), ("gaussian", gs)):
            (one,) = with_inputs([f], sigma_deep_ms=fit.sigma_deep_ms, sigma_local_ms=fit.sigma_local_ms,
                                 tail_dof=typed_dof(fit.dof) if key == "t" else "gaussian")
            judged[key].append(judge(models_to_verify(one.inputs)[0][1], one))
    return dict(t=coverage_of("forecast", "", judged["t"]), gaussian=coverage_of("forecast", "", judged["gaussian"]),
                total=(min(totals), max(totals)), dof=(min(dofs), max(dofs)))


def elsewhere(defaults: dict):
    """The recorded radiosonde descents in ../shared/real-descents/ (Idar-Oberstein), which the
    calibration never saw, judged by the defaults: the flights workbook `driftsheet flight` makes
    of them, and their coverage."""
    from driftsheet.cli import main
    from driftsheet.model.verify import coverage_of, judge, models_to_verify
    from driftsheet.workbook.flights import read_flights
    tracks = sorted(EOSS.parent.glob("*.csv"))
    with tempfile.TemporaryDirectory() as tmp:
        book = Path(tmp) / "sondes.xlsx"
        with contextlib.redirect_stdout(io.StringIO()):
            assert main(["flight", *map(str, tracks), "-o", str(book), "-q"]) == 0
        flights = with_inputs(read_flights(book), **defaults)
    return [f.name for f in flights], coverage_of("forecast", "", [judge(models_to_verify(f.inputs)[0][1], f)
                                                                   for f in flights])


def growth_table(sigma_deep_ms: float) -> list[str]:
    """Markdown: the published scores, their variance rates and the rates each descent gives
    (driftsheet/model/forecast_growth.py), from the default σ_deep."""
    from driftsheet.model.forecast_growth import (DEFAULT_DERIVATION as D, SCORES, Derivation, descent_rate,
                                                  linear_rate, variance_rate)
    regions = list(dict.fromkeys(s.region for s in SCORES))
    out = ["| region | level | RMS vector error at 24 h | at 72 h | k, m²/s² per hour | g at 6 h | g at 24 h |",
           "|---|---|---|---|---|---|---|"]
    for r in regions:
        for p in sorted({s.level_hpa for s in SCORES if s.region == r}, reverse=True):
            a, b = sorted((s for s in SCORES if s.region == r and s.level_hpa == p), key=lambda s: s.lead_h)
            k = variance_rate(r, p)
            out.append(f"| {r} | {p:.0f} hPa | {a.rmsve_ms:.1f} m/s | {b.rmsve_ms:.1f} m/s | {k:.3f} | "
                       f"{linear_rate(k, sigma_deep_ms, 6.0):.3f} | {linear_rate(k, sigma_deep_ms, 24.0):.3f} |")
    out += ["", f"A parachute descent ({D.region}, σ_deep {sigma_deep_ms:g} m/s at age 0), g in m/s per hour:", "",
            "| descent from | g exact at 6 h | g exact at 24 h |", "|---|---|---|"]
    for top in (3_000.0, 10_000.0, 24_000.0, 30_000.0):
        out.append(f"| {top:,.0f} ft | {descent_rate(sigma_deep_ms, Derivation(top_ft=top)):.3f} | "
                   f"{descent_rate(sigma_deep_ms, Derivation(top_ft=top, age_h=24.0)):.3f} |")
    return out


def growth_profile(flights, rates=(0.0, 0.05, 0.1, 0.13, 0.2, 0.3, 0.5)) -> list[tuple[float, float]]:
    """The flights' −log-likelihood at each growth rate (m/s per hour of age), the defaults'
    shape (share, ν) held and σ_total refitted: what the flights say of the growth."""
    from driftsheet.model.forecast_fit import DEFAULT_DEEP_SHARE, Model, current_setting, flight_data
    from driftsheet.model.inputs import SPEC_BY_KEY
    from driftsheet.model.profile_likelihood import minimise
    dof = SPEC_BY_KEY["tail_dof"].default
    xi = 0.0 if dof == "gaussian" else 1.0 / float(dof)
    out = []
    for g in rates:
        data = flight_data(with_inputs(flights, sigma_growth_ms_per_h=g))
        m = Model(data, current_setting(flights[0].inputs), False, True, ridge=True)
        _, f = minimise(lambda y, m=m: m.nll([float(y[0]), DEFAULT_DEEP_SHARE, xi]), [m.params[0]])
        out.append((g, f))
    return out


def main() -> None:
    from driftsheet.model.calibrate import fit_forecast
    from driftsheet.model.forecast_fit import (DEFAULT_DEEP_SHARE, LocalSums, Setting, default_setting, fit_at_share,
                                               flight_data, scale_range)
    from driftsheet.model.inputs import SPEC_BY_KEY
    from driftsheet.commands.calibrate import summary
    with tempfile.TemporaryDirectory() as tmp:
        flights, flight_text = read_eoss(Path(tmp))
    tracks = len([p for p in EOSS.glob("eoss-*.csv") if not p.name.endswith("_metadata.csv")])
    refused = [line.split("left out: ", 1)[1] for line in flight_text.splitlines() if "left out: " in line]
    data = flight_data(flights)
    t_setting, t_iv = fit_at_share(flights, data=data)
    g_setting, g_iv = fit_at_share(flights, tails="gaussian", data=data)
    d_setting, d_info = default_setting(flights, data=data)
    dflt = {k: SPEC_BY_KEY[k].default for k in ("sigma_deep_ms", "sigma_local_ms", "local_length_ft", "tail_dof",
                                                "sigma_growth_ms_per_h")}
    k_lo, k_hi = scale_range(Setting(dflt["sigma_deep_ms"], dflt["sigma_local_ms"], dflt["local_length_ft"],
                                     math.inf if dflt["tail_dof"] == "gaussian" else float(dflt["tail_dof"])),
                             data, LocalSums(data))
    old = dict(EARLIER)
    settings = {f"forecast, the defaults (σ deep {dflt['sigma_deep_ms']:g}, σ local {dflt['sigma_local_ms']:g} m/s, "
                f"ν = {dflt['tail_dof']})": dict(dflt),
                "the same σ with Gaussian tails": dict(dflt, tail_dof="gaussian"),
                "forecast, the earlier Gaussian defaults (σ deep 1.5 + 0.1 m/s per hour, σ local 2 m/s)": dict(old)}
    rows = coverage_rows(flights, settings)
    ratios = radius_ratios(data, dflt)
    from driftsheet.model.verify import verify as _verify
    earlier = _verify(with_inputs(flights, **EARLIER)).coverage[0]
    fit = fit_forecast(flights)
    fit_l = fit_forecast(flights, fit_length=True)
    fit_g = fit_forecast(flights, tails="gaussian")
    split = split_test(flights, dflt, np.random.default_rng(38))
    growth = growth_profile(flights)
    loo = leave_one_out(flights)
    sonde_names, sondes = elsewhere({k: dflt[k] for k in ("sigma_deep_ms", "sigma_local_ms", "local_length_ft",
                                                          "tail_dof", "sigma_growth_ms_per_h")})
    from driftsheet.model.forecast_growth import DEFAULT_DERIVATION, SOURCE, descent_rate
    from driftsheet.model.profile_likelihood import RISE_95
    from driftsheet.model.verify import LEVELS
    derived = descent_rate(dflt["sigma_deep_ms"])
    ages = [f.inputs.forecast_age_h for f in flights]
    best = min(f for _, f in growth)
    lines = [
        "# The forecast error calibrated on the EOSS balloon flights",
        "",
        "Made by `python3 docs/make_calibration.py` from the tracks in `../shared/real-descents/eoss-calibration/` "
        "(EOSS flights 291–353, APRS position reports logged by the EOSS tracking software; their README gives the "
        "source, the licence and how they were extracted). Every number here is computed by driftsheet from the flights "
        "workbook that `driftsheet flight eoss-???.csv -o eoss.xlsx --time-zone America/Denver` writes; the flights are "
        "1–2 h old soundings (each flight's own ascent) predicting its own descent from 24,000 ft.",
        "",
        f"## The flights: {len(flights)} of the {tracks} tracks",
        "",
        f"`driftsheet flight` accepted {len(flights)} tracks and left out {len(refused)}, each with its reason:",
        "",
        *[f"- {r}" for r in refused],
        "",
        "## The defaults these flights give",
        "",
        f"The deep share σ_deep²/(σ_deep² + σ_local²) is held at {DEFAULT_DEEP_SHARE:.2f} (the earlier defaults'; the "
        "flights cannot tell it, below), L at 2,000 ft (the flights cannot tell it either) and the growth at "
        f"{dflt['sigma_growth_ms_per_h']:g} m/s per hour of each flight's own age. The total error and the tails are "
        "fitted by maximum likelihood:",
        "",
        "| tails | σ deep | σ local | σ_total (95 % profile interval) | ν (95 % profile interval) | −log-likelihood |",
        "|---|---|---|---|---|---|",
        f"| Student-t | {t_setting.sigma_deep_ms:.3f} | {t_setting.sigma_local_ms:.3f} | "
        f"{math.hypot(t_setting.sigma_deep_ms, t_setting.sigma_local_ms):.3f} ({t_iv['sigma_total_ms'][0]:.2f} to "
        f"{t_iv['sigma_total_ms'][1]:.2f}) m/s | {t_setting.dof:.2f} ({t_iv['tail_dof'][0]:.2f} to "
        f"{t_iv['tail_dof'][1]:.2f}) | {-t_setting.log_densities(data, LocalSums(data)).sum():.2f} |",
        f"| Gaussian | {g_setting.sigma_deep_ms:.3f} | {g_setting.sigma_local_ms:.3f} | "
        f"{math.hypot(g_setting.sigma_deep_ms, g_setting.sigma_local_ms):.3f} ({g_iv['sigma_total_ms'][0]:.2f} to "
        f"{g_iv['sigma_total_ms'][1]:.2f}) m/s | – | {-g_setting.log_densities(data, LocalSums(data)).sum():.2f} |",
        "",
        f"The tails' maximum is at ν = {'∞ (Gaussian)' if not math.isfinite(t_setting.dof) else f'{t_setting.dof:.2f}'}, "
        f"but the flights allow any ν from {t_iv['tail_dof'][0]:.2f}. The defaults take the heaviest tails the flights "
        f"allow, that lower end, and σ_total refitted there: σ_deep = {d_setting.sigma_deep_ms:.3f}, σ_local = "
        f"{d_setting.sigma_local_ms:.3f} m/s (σ_total {math.hypot(d_setting.sigma_deep_ms, d_setting.sigma_local_ms):.3f}), "
        f"ν = {d_setting.dof:.2f}, {d_info['nll'] - d_info['free_nll']:.2f} below the maximum's log-likelihood (within "
        "the 1.92 of a 95 % interval). Other flights than these have shown misses of up to 4 σ under the earlier defaults "
        "(issue 38), and a Gaussian holds one such miss in 40 flights at most; the cost is a wider 95 % region than the "
        f"Gaussian's of the same fit. The defaults, rounded: σ_deep = {dflt['sigma_deep_ms']:g} m/s, σ_local = "
        f"{dflt['sigma_local_ms']:g} m/s, ν = {dflt['tail_dof']}.",
        "",
        "**Against the earlier defaults, and the flights that judged them.** The earlier defaults were Gaussian, σ_deep "
        "1.5 m/s growing 0.1 m/s per hour, σ_local 2 m/s. Each flight at its own age, the defaults' regions have "
        + ", ".join(f"{ratios[p][0]:.2f} of their radius at {100 * p:g} %" for p in LEVELS)
        + " (medians over these flights; at most "
        + ", ".join(f"{ratios[p][1]:.2f}" for p in LEVELS) + "): "
        + ("narrower for every flight" if ratios[0.5][1] < 1 and ratios[0.95][1] < 1 else "NOT NARROWER FOR EVERY FLIGHT")
        + " at 50 and 95 %. Issue 38 reports the earlier defaults judged on 40 recorded descents the project does not "
        "have: their 95 % region held 35 (p = 0.048, too few), their 50 and 99.7 % regions about their shares. Regions "
        "narrower than theirs hold no more of those flights than theirs did, so on flights like those the defaults' 50 and 95 % regions would likely hold too few. Those flights' errors are larger than these flights': here the earlier "
        f"defaults held {earlier.inside[0.5]} of {earlier.flights} in their 50 % region (p = {earlier.binomial_p(0.5):.3f}) "
        f"and {earlier.inside[0.95]} of {earlier.flights} in their 95 %, and the fit at σ_deep 0 gives σ_local "
        f"{fit.ridge['combinations'][0]['sigma_local_ms']:.2f} m/s where issue 38's fit of 33 other recorded flights gave "
        "4.59. The defaults stand for flights like these 1–2 h old Colorado soundings; no flight here can say how they do "
        f"on the others, and the calibration's range of the scale stops at {k_hi:.2f} times them.",
        "",
        f"**The scale's range.** With the defaults' shape held, a factor k on both σ has the 95 % profile interval "
        f"{k_lo:.2f} to {k_hi:.2f}: the runs carry it into P(outside) as the calibration's range "
        "(`sigma_scale_low`, `sigma_scale_high`).",
        "",
        "## Coverage of the real landings",
        "",
        "Each model judged on the flights (`driftsheet verify`): the real landings inside its 50, 95 and 99.7 % regions, "
        "each count with its exact two-sided binomial test against the region's share (p under 0.05: the model's "
        "spread is wrong at that level), and the median area of its 95 % regions. These are the flights the defaults "
        "were fitted on; the split test below judges on flights the fit has not seen.",
        "",
        "| model | inside 50 % | inside 95 % | inside 99.7 % | median 95 % region |",
        "|---|---|---|---|---|",
        *rows,
        "",
        "### Out of sample: each flight judged by a fit of the others (leave one out)",
        "",
        f"For each of the {len(flights)} flights, the defaults' procedure (the heaviest tails the others allow, "
        "σ_total refitted at the held share) is fitted on the other "
        f"{len(flights) - 1} and judges the one left out; the fits' σ_total ran from {loo['total'][0]:.2f} to "
        f"{loo['total'][1]:.2f} m/s and their ν from {loo['dof'][0]:.2f} to {loo['dof'][1]:.2f}. The same with "
        "Gaussian tails (σ_total fitted with no tail parameter) beside it; each count with its exact two-sided "
        "binomial test:",
        "",
        "| model, fitted without the flight it judges | inside 50 % | inside 95 % | inside 99.7 % | median 95 % region |",
        "|---|---|---|---|---|",
        _row("forecast, Student-t tails (the defaults' procedure)", loo["t"], LEVELS),
        _row("forecast, Gaussian tails", loo["gaussian"], LEVELS),
        "",
        "### Flights from elsewhere",
        "",
        f"The radiosonde descents of `../shared/real-descents/` (Idar-Oberstein, Germany) were never part of the "
        f"calibration; `driftsheet flight` accepts {sondes.flights} of their {len(list(EOSS.parent.glob('*.csv')))} "
        f"tracks ({', '.join(sonde_names)}). Judged by the defaults:",
        "",
        "| model | inside 50 % | inside 95 % | inside 99.7 % | median 95 % region |",
        "|---|---|---|---|---|",
        _row("forecast, the defaults", sondes, LEVELS),
        "",
        f"Two flights can show a gross error, not a calibration: each count is consistent with nominal (p ≥ 0.05) "
        f"{'at every level' if all(sondes.consistent(p) for p in LEVELS) else 'NOT at every level'}.",
        "",
        "## `driftsheet calibrate` on these flights",
        "",
        "```",
        summary(fit),
        "```",
        "",
        f"With `--fit-correlation` L is not identified, and the answer is the same: "
        f"{'the same setting' if fit_l.setting == fit.setting else 'A DIFFERENT SETTING'} "
        f"({'; '.join(n for n in fit_l.notes if n.startswith('local_length_ft'))}). With `--tails gaussian` the fit's "
        f"log score out of sample is {fit_g.scores['cross_validated']:.1f} against the defaults' "
        f"{fit_g.scores['current']:.1f}: {'recommended' if fit_g.recommended else 'not recommended'}.",
        "",
        "## What the flights say of the growth with age",
        "",
        f"The flights' ages (each ascent's start to its descent's) run from {min(ages):.2f} to {max(ages):.2f} h. "
        "With the defaults' shape held and σ_total refitted at each growth rate, the −log-likelihood stands above "
        "its least by:",
        "",
        "| growth, m/s per hour | " + " | ".join(f"{g:g}" for g, _ in growth) + " |",
        "|---|" + "---|" * len(growth),
        "| above the least | " + " | ".join(f"{f - best:.2f}" for _, f in growth) + " |",
        "",
        ("All are within the 1.92 of a 95 % interval: over 1–2 h the flights cannot tell the growth. Its default "
         "rests on the literature alone, below." if max(f - best for _, f in growth) <= RISE_95 else
         "SOME RATES LIE OUTSIDE THE 95 % INTERVAL: the flights constrain the growth."),
        "",
        "## The growth from published verification",
        "",
        f"From {SOURCE} (docs/MODEL.md \"Growth with the forecast's age\" gives the reasoning): the RMS vector "
        "wind errors R at 24 and 72 h; k = (R₇₂² − R₂₄²)/48, the error variance the forecast adds per hour, free of "
        "the radiosondes' own error; g = (√(σ_deep² + k a) − σ_deep)/a, the linear rate of the deep σ that adds "
        "k a by the age a:",
        "",
        *growth_table(dflt["sigma_deep_ms"]),
        "",
        f"The default, {dflt['sigma_growth_ms_per_h']:g} m/s per hour, is the rate for a parachute descent from "
        f"{DEFAULT_DERIVATION.top_ft:,.0f} ft over {DEFAULT_DERIVATION.region}, exact at the default age of "
        f"{DEFAULT_DERIVATION.age_h:g} h: {derived:.3f}.",
        "",
        f"## Split tests ({SPLITS} random halves)",
        "",
        f"Each split calibrates on {split['train']} flights and judges on the other {split['test']}. The defaults are "
        "remade on the calibrating half alone by their own procedure (the heaviest tails the half allows, σ_total "
        "fitted at the held share): the shipped defaults were fitted on every flight, the judging half too. With them "
        f"as the book's setting, `calibrate`'s rule recommended a setting in {split['recommended']} of the {SPLITS} "
        "splits, and the setting it left the book with (the recommended one, or those defaults) predicted the held-out "
        f"half worse than those defaults in {split['worse']} of {SPLITS} ({100 * split['worse'] / SPLITS:.0f} %).",
        "",
        "Those defaults, fitted on one half, hold the other "
        "half's landings in shares consistent with nominal (exact binomial, 5 %) in "
        + ", ".join(f"{split['consistent'][p]} of {SPLITS} splits at {100 * p:g} %" for p in sorted(split['consistent']))
        + ". A correct model passes each test in about 95 % of splits (fewer where the counts are small and the test "
        "is conservative).",
        "",
    ]
    OUT.write_text("\n".join(lines), encoding="utf-8")
    print("wrote", OUT)


if __name__ == "__main__":
    main()
