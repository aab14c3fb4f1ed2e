"""``driftsheet verify FLIGHTS``: every error model judged on recorded flights, written to
the flights book's Verification sheet, and the verdicts and the coverage for the terminal."""
from __future__ import annotations

import argparse

from ..model.verify import LEVELS, Verification
from ..model.wording import counted
from ..workbook.verification_sheet import VERDICT_COLUMNS, area_text
from .arguments import json_and_quiet
from .flights import flights_command, flights_parser


def parser() -> argparse.ArgumentParser:
    p = flights_parser("verify", "Judge every error model on recorded flights: misses, Mahalanobis distances and "
                                  "the share of real landings inside each ellipse.", "Verification", "judge")
    json_and_quiet(p, "the verification")
    return p


def run(a) -> int:
    from ..model.verify import verify
    from ..workbook.verification_sheet import save_verification
    return flights_command(a, "verified.xlsx", verify, save_verification, summary, "Verification")


def summary(res: Verification) -> str:
    """The verification for the terminal: each flight's miss under each model, then each
    model's coverage at 50, 95 and 99.7 % with its binomial test."""
    lines = [f"Verification on {counted(res.coverage[0].flights, 'recorded flight')}; each model's landing distribution "
             f"from its exact mean and covariance (Gaussian, or Student-t where it has tails):",
             "  flight        model               predicted drift m   miss m  miss % of it   along m   cross m      z"]
    for v in res.verdicts:
        lines.append(f"  {v.flight:<12} {v.model:<19} {v.drift_m:17,.0f} {v.miss_m:8,.0f} {v.miss_pct:11.1f} % "
                     f"{v.along_m:9,.0f} {v.cross_m:9,.0f} {v.z:6.2f}")
    lines.append(f"  ({VERDICT_COLUMNS})")
    lines.append("  model               inside 50 %          inside 95 %          inside 99.7 %        median 95 % ellipse")
    for c in res.coverage:
        n = c.flights
        counts = "".join(f"{f'{c.inside[p]} of {n} (p {c.binomial_p(p):.2f})':<21}" for p in LEVELS)
        lines.append(f"  {c.model:<19} {counts}{area_text(c.median_ellipse95_km2)} km²")
    lines.append("  (p: the exact two-sided binomial test of the count against the region's share; under 0.05 the "
                 "model's spread is not right at that level)")
    lines += [f"  {c.model}: {c.name}" for c in res.coverage]
    return "\n".join(lines)
