"""``driftsheet calibrate FLIGHTS``: the error model fitted to recorded flights, written to
the flights book's Calibration sheet, and the fit for the terminal: each estimate with its
interval, the flights' goodness of fit, and what to type into the book (or why nothing)."""
from __future__ import annotations

import argparse
import math

from ..model.calibrate import FitResult
from ..model.inputs import SPEC_BY_KEY
from ..workbook.flights import FIT_COLUMNS, FIT_COLUMNS_TAILS, share_text, typed, value_text, where_to_type
from .arguments import json_and_quiet, option_value
from .flights import flights_command, flights_parser


def parser() -> argparse.ArgumentParser:
    p = flights_parser("calibrate", "Fit the error model to recorded flights: the forecast model's sigma_deep_ms "
                                     "and sigma_local_ms (and local_length_ft), or the paper's k_random and "
                                     "k_variability (and lambda).", "Calibration", "fit")
    p.add_argument("--model", choices=("forecast", "paper"), default="forecast",
                   help="the error model to fit (default forecast)")
    p.add_argument("--fit-correlation", action="store_true",
                   help="fit the length too: L of the forecast model's local part, or the paper's lambda")
    p.add_argument("--correlation-ft", default="0", help="lambda to hold fixed when not fitted (default 0)")
    p.add_argument("--tails", choices=("fit", "gaussian"), default="fit",
                   help="the forecast model's tails: fit their ν (the default), or gaussian (no tail parameter)")
    json_and_quiet(p, "the fit")
    return p


def run(a) -> int:
    from ..model.calibrate import fit, fit_forecast
    from ..workbook.flights import save_calibration
    lam = option_value("--correlation-ft", a.correlation_ft, "correlation_ft")

    def work(flights):
        return (fit_forecast(flights, fit_length=a.fit_correlation, tails=a.tails) if a.model == "forecast"
                else fit(flights, fit_correlation=a.fit_correlation, correlation_ft=lam))
    return flights_command(a, "calibrated.xlsx", work, save_calibration, summary, "Calibration")


def interval_text(key: str, lo: float, hi: float, at: tuple[bool, bool] = (False, False)) -> str:
    """A 95 % interval, each end that is the parameter's bound said so."""
    ends = [(value_text(key, v) if math.isfinite(v) or key == "tail_dof" else "infinity") + (" (its bound)" if b else "")
            for v, b in zip((lo, hi), at)]
    return f"{ends[0]} to {ends[1]}"


def setting_text(setting: dict) -> str:
    """A complete setting as the inputs to type: key = value, ..."""
    return ", ".join(f"{k} = {typed(v)}" for k, v in setting.items())


def advice_lines(res: FitResult) -> list[str]:
    """What to type, or why nothing: a fit judged out of sample offers its complete setting
    only where its cross-validated log score beats the current setting's (both printed)."""
    if res.recommended is None:
        return ["Type into the book: " + "; ".join(
            f"{title} area: " + ", ".join(f"{k} = {typed(v)}" for k, v in pairs)
            for title, pairs in where_to_type(res.model_tuning()))]
    sc = res.scores
    scores = (f"log score out of sample (each flight predicted by the fit of the others) {sc['cross_validated']:,.1f}, "
              f"the current setting's {sc['current']:,.1f} (nats; higher predicts better): a gain of {sc['gain']:,.1f} "
              f"(standard error {sc['gain_standard_error']:,.1f}), recommended only over 1.645 standard errors")
    if res.recommended:
        return [f"Recommended, as a whole ({scores}): type into the book: " + "; ".join(
            f"{title} area: " + ", ".join(f"{k} = {typed(v)}" for k, v in pairs)
            for title, pairs in where_to_type(res.model_tuning()))]
    return [f"Not recommended: keep the book's setting ({setting_text(res.current)}). The fit predicts these flights "
            f"no better out of sample: {scores}"]


def summary(res: FitResult) -> str:
    if res.recommended is None:
        return _summary_with_errors(res)
    lines = [f"Calibration of the forecast error on {len(res.flights):,} flights (maximum likelihood, each at its own age, "
             f"{res.tails}; {res.evaluations:,} evaluations). Each 95 % interval is a profile-likelihood one, which runs "
             f"to the parameter's bound where the likelihood there is within 1.92 of its maximum:"]
    for key, value in res.estimates.items():
        lo, hi = res.intervals[key]
        unit = SPEC_BY_KEY[key].unit
        lines.append(f"  {key:<22} {value_text(key, value):>10}  (95 %: {interval_text(key, lo, hi, res.at_bound.get(key, (False, False)))})"
                     + (f"  {unit}" if unit else ""))
    for key, value in res.fixed.items():
        text = f"{value:,g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else str(value)
        lines.append(f"  {key:<22} {text:>10}  (held)")
    rd = res.ridge
    if rd:
        lo, hi = rd["sigma_total_ms"]
        flo, fhi = rd["deep_share"]
        lines.append(f"  the total per-level error σ_total = √(σ_deep² + σ_local²): 95 % {lo:.2f} to {hi:.2f} m/s; its "
                     f"deep share σ_deep²/σ_total²: 95 % {share_text(flo)} to {share_text(fhi)}"
                     + (" (a ridge: the flights hardly tell the deep part from the local)" if rd["is_ridge"] else ""))
        lines.append("    deep share   σ_deep   σ_local   likelihood below the maximum (allowed up to 1.92)")
        for c in rd["combinations"]:
            lines.append(f"    {share_text(c['deep_share']):>10} {c['sigma_deep_ms']:8.2f} {c['sigma_local_ms']:9.2f}   "
                         f"{max(c['delta_nll'], 0.0):5.2f}" + ("" if c["delta_nll"] <= 1.92 else "  (outside the 95 % region)"))
    if res.scale_range:
        lo, hi = res.scale_range
        which = "the recommended setting" if res.recommended else "the current setting"
        lines.append(f"  the error's scale: these flights allow {lo:.2f} to {hi:.2f} times both σ of {which} (95 %)")
    lines += [f"  note: {n}" for n in res.notes]
    lines.append("  flight           miss m  σ m (RMS)      z      P")
    for f in res.flights:
        lines.append(f"  {f['flight']:<14} {f['miss_m']:8.1f} {f['sd_m']:10.1f} {f['z']:6.2f} {f['p_value']:6.3f}")
    lines.append(f"  ({FIT_COLUMNS_TAILS})")
    lines += advice_lines(res)
    return "\n".join(lines)


def _summary_with_errors(res: FitResult) -> str:
    lines = [f"Calibration (maximum likelihood over {len(res.flights):,} flights, {res.evaluations:,} evaluations; "
             f"each estimate ± its standard error, then its 95 % interval, in the input's unit):"]
    for key, value in res.estimates.items():
        lo, hi = res.intervals[key]
        se = res.standard_errors[key]
        se_text = f"± {se:.3f}" if math.isfinite(se) else "± not determined"
        unit = SPEC_BY_KEY[key].unit
        lines.append(f"  {key:<22} {value:10.3f}  {se_text}  (95 %: {lo:.3f} to {hi:.3f})" + (f"  {unit}" if unit else ""))
    for key, value in res.fixed.items():
        text = f"{value:,g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else str(value)
        lines.append(f"  {key:<22} {text:>10}  (fixed)")
    lines += [f"  note: {n}" for n in res.notes]
    lines.append("  flight           miss m  σ m (RMS)      z      P")
    for f in res.flights:
        lines.append(f"  {f['flight']:<14} {f['miss_m']:8.1f} {f['sd_m']:10.1f} {f['z']:6.2f} {f['p_value']:6.3f}")
    lines.append(f"  ({FIT_COLUMNS})")
    lines += advice_lines(res)
    return "\n".join(lines)
