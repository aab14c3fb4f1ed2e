"""`driftsheet flight`: recorded GPS tracks into the flights workbook that `calibrate` and
`verify` read (docs/MODEL.md "Verification on recorded descents").

Each track is read (:mod:`driftsheet.winds.tracks`), cleaned and judged
(:mod:`driftsheet.model.tracks`). A track that is not a usable parachute descent is named
with the reason and left out, never guessed; the others become one row each on 'Flights'
and their ascent's winds their rows on 'Flight F214'.
"""
from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass
from pathlib import Path

from ..errors import DriftsheetError, InputError
from ..model.tracks import TOP_FT, RecordedFlight, clean_track, recorded_flight
from ..winds.tracks import read_track
from ..model.wording import counted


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
