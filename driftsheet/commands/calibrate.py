"""``driftsheet calibrate FLIGHTS``: the error model fitted to recorded flights, written to
the flights book's Calibration sheet."""
from __future__ import annotations

import argparse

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
    from ..workbook.flights import save_calibration, summary
    lam = option_value("--correlation-ft", a.correlation_ft, "correlation_ft")

    def work(flights):
        return (fit_forecast(flights, fit_length=a.fit_correlation, tails=a.tails) if a.model == "forecast"
                else fit(flights, fit_correlation=a.fit_correlation, correlation_ft=lam))
    return flights_command(a, "calibrated.xlsx", work, save_calibration, summary, "Calibration")
