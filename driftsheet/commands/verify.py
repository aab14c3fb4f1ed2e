"""``driftsheet verify FLIGHTS``: every error model judged on recorded flights, written to
the flights book's Verification sheet."""
from __future__ import annotations

import argparse

from .arguments import json_and_quiet
from .flights import flights_command, flights_parser


def parser() -> argparse.ArgumentParser:
    p = flights_parser("verify", "Judge every error model on recorded flights: misses, Mahalanobis distances and "
                                  "the share of real landings inside each ellipse.", "Verification", "judge")
    json_and_quiet(p, "the verification")
    return p


def run(a) -> int:
    from ..model.verify import verify
    from ..workbook.verification_sheet import save_verification, verification_summary
    return flights_command(a, "verified.xlsx", verify, save_verification, verification_summary, "Verification")
