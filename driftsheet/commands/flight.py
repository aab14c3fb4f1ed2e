"""`driftsheet flight`: recorded GPS tracks into the flights workbook that `calibrate` and
`verify` read (docs/MODEL.md "Verification on recorded descents").

Each track is read (:mod:`driftsheet.winds.tracks`), cleaned and judged
(:mod:`driftsheet.model.tracks`). A track that is not a usable parachute descent is named
with the reason and left out, never guessed; the others become one row each on 'Flights'
and their ascent's winds their rows on 'Flight F214'.
"""
from __future__ import annotations

import argparse
import datetime as _dt
from dataclasses import dataclass
from pathlib import Path

from ..errors import DriftsheetError, InputError, option_expected
from ..model.tracks import TOP_FT, RecordedFlight, clean_track, recorded_flight
from ..model.wording import counted
from ..winds.tracks import read_track
from .arguments import command_parser, quiet_option


@dataclass(frozen=True)
class FlightsRead:
    flights: list[RecordedFlight]
    refused: list[tuple[str, str]]     # (file, why it was left out)
    cleaning: list[str]                # what cleaning did, per file


def read_tracks(paths: list[Path], top_ft: float = TOP_FT, time_zone: str | None = None) -> FlightsRead:
    """Every track of ``paths`` as a flight, or refused with why; ``time_zone``: the zone of
    a track's local times (:func:`driftsheet.winds.tracks.read_track`)."""
    flights, refused, cleaning = [], [], []
    for path in paths:
        name, t, lat, lon, alt = read_track(path, time_zone)
        try:
            track = clean_track(t, lat, lon, alt)
            done = ([f"{counted(track.merged, 'fix', 'fixes')} reported within a second of another merged"]
                    if track.merged else []) + (
                [f"{counted(track.outliers, 'outlier fix', 'outlier fixes')} dropped (a jump no balloon makes)"] if track.outliers else [])
            if done:
                cleaning.append(f"{Path(path).name}: " + ", ".join(done))
            flights.append(recorded_flight(name, track, top_ft))
        except InputError as e:
            refused.append((Path(path).name, f"{e.problem}" + (f"; expected {e.expected}" if e.expected else "")))
    names = [f.name for f in flights]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise DriftsheetError(f"the tracks hold flight {', '.join(twice)} more than once; give each flight once")
    return FlightsRead(flights, refused, cleaning)


def summary(read: FlightsRead, out: Path) -> str:
    lines = [f"{counted(len(read.flights), 'recorded flight')} into {out}; each descent from its first fix under the top, "
             f"its winds from its own ascent:",
             "  flight        top ft AMSL  descent s  rate×√(ρ/ρ0) m/s (5/50/95 %)  observed drift m  age h  "
             "F214 rows"]
    for f in read.flights:
        r = f.record
        top = r["apogee_ft"] + r["launch_alt_ft"]
        at = _dt.datetime.fromtimestamp(f.top_time_s, _dt.timezone.utc).strftime("%Y-%m-%dT%H:%MZ")
        lines.append(f"  {f.name:<12} {top:11,.0f} {f.descent_s:10,.0f}  {f.steadiness[0]:5.2f} {f.steadiness[1]:5.2f} "
                     f"{f.steadiness[2]:5.2f}            {f.drift_m:17,.0f} {r['forecast_age_h']:6.2f}  "
                     f"{len(f.f214):3d}   (descent from {at})")
        lines += [f"    note: {n}" for n in f.notes]
    lines.append("  (age h: how much older the ascent's winds are than the descent, kept as the flight's "
                 "forecast_age_h)")
    lines += [f"  {c}" for c in read.cleaning]
    lines += [f"  left out: {name}: {why}" for name, why in read.refused]
    return "\n".join(lines)


def parser() -> argparse.ArgumentParser:
    p = command_parser("flight", "Read recorded GPS tracks (radiosondy.info exports or CSV) into a flights "
                                 "workbook for `driftsheet verify` and `driftsheet calibrate`.")
    p.add_argument("tracks", type=Path, nargs="+", help="track files, one flight each")
    p.add_argument("-o", "--output", type=Path, required=True, help="the flights workbook to write (.xlsx)")
    p.add_argument("--top-ft", default=None, help="where the predicted descent starts, ft AMSL (default 24,000)")
    p.add_argument("--time-zone", default=None,
                   help="the zone of a track's local times (eosstracker's packettime): an IANA name such as "
                        "America/Denver, or an offset such as -07:00")
    p.add_argument("--force", action="store_true", help="replace an existing output")
    quiet_option(p)
    return p


def run(a) -> int:
    from ..model.tracks import TOP_FT
    from ..workbook.flights import flights_template_bytes
    from ..workbook.safe_io import save_atomic
    from ..workbook.targets import Target, check_targets
    top = TOP_FT
    if a.top_ft is not None:
        from ..errors import InputError
        from ..model.rules import between
        try:
            top = between(1_000, 60_000).convert("top_ft", a.top_ft, "ft AMSL")
        except InputError as e:
            raise DriftsheetError(f"option --top-ft {e.problem}; expected {option_expected(e.expected)}") from None
    check_targets([Target("the tracks", t, written=False) for t in a.tracks] + [Target("-o", a.output, "xlsx")])
    if a.output.exists() and not a.force:
        raise DriftsheetError(f"{a.output}: already exists; it was left as it is (use --force to replace it)")
    from ..workbook.safe_io import BookLock
    with BookLock(a.output):   # as every command that writes a book
        read = read_tracks(a.tracks, top, a.time_zone)
        if not read.flights:
            raise DriftsheetError("no track is a usable flight: " + "; ".join(f"{n}: {w}" for n, w in read.refused))
        levels = [[f.name, *row] for f in read.flights for row in f.f214]
        save_atomic(flights_template_bytes([f.record for f in read.flights], levels), a.output)
    print(summary(read, a.output))
    print(f"Next: `driftsheet verify {a.output}` judges every error model on them")
    return 0
