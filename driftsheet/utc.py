"""Times in UTC as driftsheet writes and reads them: "2026-12-14T10:00Z", whole hours."""
from __future__ import annotations

import datetime as _dt

UTC = _dt.timezone.utc


def parse_utc(text: str) -> _dt.datetime:
    """An ISO 8601 time ("2026-12-14T10:00Z", "2026-12-14 10:00", with or without an offset)
    as an aware UTC datetime; a time without a zone is UTC. ValueError if it is not one."""
    t = text.strip().replace(" ", "T")
    if t.endswith(("Z", "z")):
        t = t[:-1] + "+00:00"
    value = _dt.datetime.fromisoformat(t)
    return value.replace(tzinfo=UTC) if value.tzinfo is None else value.astimezone(UTC)


class NotWholeHour(ValueError):
    """A time that is not on a whole hour (the forecasts are hourly)."""


def parse_hour(text: str) -> _dt.datetime:
    """:func:`parse_utc` of a time on a whole hour: ValueError if ``text`` is not a time,
    :class:`NotWholeHour` (a ValueError too) if it is one between hours."""
    value = parse_utc(text)
    if value.minute or value.second or value.microsecond:
        raise NotWholeHour(text)
    return value


def hour_text(t: _dt.datetime) -> str:
    """A whole hour as driftsheet writes valid times: 2026-12-14T10:00Z."""
    return t.astimezone(UTC).strftime("%Y-%m-%dT%H:00Z")


def now() -> _dt.datetime:
    """The time now, aware UTC: the clock a command reads when it is not given one (tests
    set it, so no test depends on the day it runs)."""
    return _dt.datetime.now(UTC)


#: A valid time more than this many hours before the run is said to be past: a run at 10:40
#: for the 10:00 hour is a launch in that hour, one at 12:00 is not.
PAST_SLACK_H = 1.0


#: What winds of a past hour are, by their source (the Forecast sheet's "Source"): a sounding
#: is an observation of its hour, not a forecast of it; a table may be either.
PAST_WORDS = {"forecast": ("a forecast of a past hour", "forecasts of past hours"),
              "sounding": ("a sounding (an observation) of a past hour", "soundings of past hours"),
              "table": ("a table's winds of a past hour", "a table's winds of past hours")}


def past_kind(source: str | None) -> str:
    """The key of :data:`PAST_WORDS` for a source's name ("University of Wyoming sounding",
    "CSV table", "Open-Meteo forecast"): forecast where it names neither of the others."""
    words = (source or "").lower()
    return "sounding" if "sounding" in words else "table" if "table" in words else "forecast"


def past_note(times: list[str], at: _dt.datetime, fix: str | None = None, source: str | None = None) -> str | None:
    """Why winds valid at ``times`` (UTC) are not a forecast for a launch at ``at``: the
    hours that lie more than :data:`PAST_SLACK_H` before it; or None. ``fix``: what to do
    instead (by default, fetch the winds again); ``source``: where the winds came from, which
    names what they are (see :func:`past_kind`)."""
    past = sorted(t for t in times if (at - parse_utc(t)).total_seconds() > PAST_SLACK_H * 3600.0)
    if not past:
        return None
    one, many = PAST_WORDS[past_kind(source)]
    ago = (at - parse_utc(past[-1])).total_seconds() / 3600.0
    when = at.astimezone(UTC).strftime("%Y-%m-%dT%H:%MZ")
    fix = fix or "fetch the winds again with `driftsheet wind`, unless this replays a past day"
    if len(times) == 1:
        return f"the winds are valid at {past[0]}, {ago:,.1f} h before this run ({when}): {one}, not of a launch now; {fix}"
    span = past[0] + (f" to {past[-1]}" if len(past) > 1 else "")
    return (f"{len(past)} of the {len(times)} hours ({span}) lie {ago:,.1f} h or more before this run ({when}): "
            f"{many}, not of a launch now; {fix}")
