"""Winds from files: a University of Wyoming sounding (TEXT:LIST) and a CSV table.

A Wyoming TEXT:LIST sounding is fixed-width columns under a header ``PRES HGHT TEMP DWPT
RELH MIXR DRCT SKNT ...`` and a units line (hPa, m, C, ..., deg, knot), each field right
aligned in seven characters, blank where a value is missing. Levels without a height, a
direction or a speed are left out. The page may come wrapped in HTML.

A CSV table names its units in its header: a height column in ft or m AMSL (``height_ft``,
``Height (m AMSL)``, ``alt_m``), a direction column in degrees the wind blows FROM
(``direction_deg``, ``dir``), a speed column in kt or m/s (``speed_kt``, ``Speed (m/s)``),
and optionally a time column (ISO 8601, UTC or with its offset) that makes one profile an
hour. Only those units are read: a name that says km, mph or AGL is refused, never guessed
(AGL only with the launch site's altitude given to convert it).

Every problem names the line of the file.
"""
from __future__ import annotations

import csv
import io
import re
from pathlib import Path

from ..errors import ForecastProblem
from ..model.profiles import Level, Profile, check_levels
from ..units import FT, KNOT
from ..utc import NotWholeHour, hour_text, parse_hour, parse_utc
from ..model.wording import counted

_MONTHS = {m: i for i, m in enumerate(("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov",
                                       "Dec"), start=1)}


#: What each file source is, in the words of a refusal.
SOUNDING = "a University of Wyoming sounding (TEXT:LIST)"
TABLE = "a CSV wind table (height, direction, speed)"
#: The largest wind table, sounding or track driftsheet reads (a day of 1 s fixes is 10 MB).
MAX_TEXT_BYTES = 64 * 1024 * 1024


def read_text(path: Path, what: str = "a text file") -> str:
    """The text of the input file ``path`` (``what`` it should be, in words): read as a
    regular file of at most MAX_TEXT_BYTES, in UTF-8 or else Windows-1252; a file of binary
    bytes (control characters other than tab, line ends and form feed) is refused, naming
    the first, so that no message ever echoes them."""
    from ..input_files import read_input
    raw = read_input(path, what, MAX_TEXT_BYTES)
    for enc in ("utf-8-sig", "cp1252"):
        try:
            text = raw.decode(enc)
            break
        except UnicodeDecodeError:
            continue
    else:
        raise ForecastProblem(f"{path}: is not a text file; expected {what}")
    bad = _BINARY.search(text)
    if bad:
        line = text.count("\n", 0, bad.start()) + 1
        raise ForecastProblem(f"{path} line {line}: holds the binary byte 0x{ord(bad.group(0)):02x}, so it is not a "
                              f"text file; expected {what}")
    return text


#: Characters no text file holds: the control characters but tab, line feed, form feed and
#: carriage return.
_BINARY = re.compile("[\x00-\x08\x0b\x0e-\x1f\x7f]")


def parse_wyoming(text: str, name: str = "the sounding") -> tuple[Profile, dict]:
    """The profile of a Wyoming TEXT:LIST sounding, and what its header says (station, time)."""
    lines = [re.sub(r"<[^>]*>", "", line.rstrip("\r\n")) for line in text.splitlines()]
    head = next((i for i, line in enumerate(lines) if "PRES" in line and "HGHT" in line and "SKNT" in line), None)
    if head is None:
        raise ForecastProblem(f"{name}: has no line of column names (PRES HGHT TEMP ... DRCT SKNT); expected a "
                              f"University of Wyoming sounding in TEXT:LIST form")
    ends = {m.group(0): m.end() for m in re.finditer(r"[A-Z]+", lines[head])}
    for col in ("HGHT", "DRCT", "SKNT"):
        if col not in ends:
            raise ForecastProblem(f"{name} line {head + 1}: has no column {col}")
    units = lines[head + 1] if head + 1 < len(lines) else ""
    if "m" not in units.split() or "knot" not in units:
        raise ForecastProblem(f"{name} line {head + 2}: the units line should give HGHT in m and SKNT in knot "
                              f"(found {units.strip()!r})")
    first = head + 2
    while first < len(lines) and set(lines[first].strip()) <= {"-"}:
        first += 1
    levels, skipped = [], 0
    column_ends = set(ends.values())
    ended = False
    for i in range(first, len(lines)):
        line = lines[i]
        if not line.strip():
            continue
        if not re.match(r"^\s*[-\d.]", line):
            ended = True
            break  # "Station information ..." (or the end of the <PRE> block) ends the table
        if len(line.rstrip()) not in column_ends and len(line.rstrip()) < max(column_ends):
            raise ForecastProblem(f"{name} line {i + 1}: ends in the middle of a column ({line.strip()!r}): the file "
                                  f"looks cut short; fetch the sounding again")
        pres, hght, drct, sknt = (_field(line, ends, col, f"{name} line {i + 1}") for col in
                                  ("PRES", "HGHT", "DRCT", "SKNT"))
        if hght is None or drct is None or sknt is None:
            skipped += 1
            continue
        try:
            check_levels([Level(hght, drct, sknt, pres)])
        except ValueError as e:
            raise ForecastProblem(f"{name} line {i + 1}: {e}") from None
        levels.append(Level(hght, drct % 360.0, sknt, pres))
    if not ended:
        raise ForecastProblem(f"{name} line {len(lines)}: the table of levels never ends (no 'Station information' "
                              f"section or end of the page after it): the file looks cut short; fetch the sounding "
                              f"again")
    if len(levels) < 2:
        raise ForecastProblem(f"{name}: holds {counted(len(levels), 'level')} with a height, direction and speed; expected "
                              f"the sounding's table of levels")
    meta = {"skipped": skipped}
    title = next((line for line in lines[:head] if "Observations at" in line), "")
    m = re.search(r"^\s*(\S+)(?:\s+(.*?))?\s+Observations at\s+(\d{2})Z\s+(\d{1,2})\s+(\w{3})\s+(\d{4})", title)
    valid = ""
    if m:  # the station's name is optional: "2963 Observations at 12Z 10 Apr 2006"
        meta["station"] = f"{m.group(1)} {m.group(2) or ''}".strip()
        valid = f"{m.group(6)}-{_MONTHS.get(m.group(5), 1):02d}-{int(m.group(4)):02d}T{m.group(3)}:00Z"
    meta["valid_time"] = valid
    for line in lines[i:]:   # the station information after the table: where the balloon went up
        m = re.match(r"^\s*Station (latitude|longitude|elevation):\s*(-?\d+(?:\.\d*)?)\s*$", line)
        if m:
            meta[f"station_{m.group(1)}"] = float(m.group(2))
    return Profile(valid, tuple(levels), None), meta


def _field(line: str, ends: dict, col: str, where: str) -> float | None:
    """The number in the seven characters that end under column ``col`` (None if blank)."""
    text = line[max(0, ends[col] - 7):ends[col]].strip() if col in ends else ""
    if not text:
        return None
    try:
        return float(text)
    except ValueError:
        raise ForecastProblem(f"{where}: {col} is {text!r}, not a number") from None


def _tokens(header: str) -> list[str]:
    """A column name's words, lower case: 'Height (m AMSL)' -> ['height', 'm', 'amsl']."""
    return [t for t in re.split(r"[\s_()\[\],;:]+", header.lower().replace("m/s", " m/s ")) if t]


#: The column names a CSV wind table may use (docs/winds.md lists them): the quantity's word
#: first, then its unit, and for heights the datum (AMSL when none is given).
HEIGHT_WORDS, DIRECTION_WORDS, SPEED_WORDS = ("height", "alt", "altitude", "hght"), ("direction", "dir", "drct",
                                                                                   "wdir"), ("speed", "spd", "sknt")
HEIGHT_UNITS = {"ft": "ft", "feet": "ft", "m": "m", "metres": "m", "meters": "m"}
SPEED_UNITS = {"kt": "kt", "kts": "kt", "knot": "kt", "knots": "kt", "kn": "kt", "m/s": "m/s", "ms": "m/s",
               "mps": "m/s"}
TIME_NAMES = ("time", "valid_time", "valid time", "time (utc)", "time_utc", "valid time (utc)")
LISTED = "height_ft or height_m (AMSL, or Height (m AMSL)), direction_deg (FROM), speed_kt or speed_ms"


def _unit(header: str, words: tuple, units: dict, what: str, where: str) -> tuple[str, str]:
    """(unit, datum) of a column: its unit word and, for heights, AMSL or AGL. Any other word
    for a unit is refused, naming the header."""
    toks = _tokens(header)
    rest = toks[1:] if toks and toks[0] in words else toks
    datum = "agl" if "agl" in rest else "amsl"
    rest = [t for t in rest if t not in ("amsl", "msl", "agl", "from", "deg", "degrees", "true")]
    found = [units[t] for t in rest if t in units]
    other = [t for t in rest if t not in units]
    if other or len(set(found)) != 1:
        said = f"is in {' '.join(other)}" if other else ("names no unit" if not found else "names two units")
        raise ForecastProblem(f"{where}: the {what} column '{header}' {said}; expected one of the units the "
                              f"docs/winds.md lists ({', '.join(sorted(set(units.values())))}), as in {LISTED}")
    return found[0], datum


def parse_csv(text: str, name: str = "the table", site_ft: float | None = None) -> list[Profile]:
    """The profiles of a CSV wind table, one a valid time (sorted by time) where a time column
    is given. Heights are AMSL; a column marked AGL is refused unless ``site_ft`` (the launch
    site's altitude, ft AMSL) is given to convert it."""
    rows = list(csv.reader(io.StringIO(text)))
    first = 0
    while first < len(rows) and not any(c.strip() for c in rows[first]):
        first += 1
    if first == len(rows):
        raise ForecastProblem(f"{name}: is empty; expected a header line naming height, direction and speed")
    header = [c.strip() for c in rows[first]]
    low = [h.lower() for h in header]
    other = next((d for d in (";", "\t") if len(header) == 1 and d in header[0]), None)
    if other:
        said = "semicolons" if other == ";" else "tabs"
        raise ForecastProblem(f"{name} line {first + 1}: the fields are separated by {said}, not commas; expected a "
                              f"comma-separated table (save it as CSV with commas, and '.' as the decimal point)")

    def column(words, what):
        idx = [i for i, h in enumerate(header) if _tokens(h) and _tokens(h)[0] in words]
        if len(idx) != 1:
            raise ForecastProblem(f"{name} line {first + 1}: {'no' if not idx else 'more than one'} {what} column in "
                                  f"{', '.join(header)}; expected a header such as {LISTED}")
        return idx[0]
    hi, di, si = column(HEIGHT_WORDS, "height"), column(DIRECTION_WORDS, "direction"), column(SPEED_WORDS, "speed")
    ti = next((i for i, h in enumerate(low) if h in TIME_NAMES), None)
    h_unit, datum = _unit(header[hi], HEIGHT_WORDS, HEIGHT_UNITS, "height", f"{name} line {first + 1}")
    s_unit, _ = _unit(header[si], SPEED_WORDS, SPEED_UNITS, "speed", f"{name} line {first + 1}")
    if "to" in _tokens(header[di]):
        raise ForecastProblem(f"{name} line {first + 1}: the direction column '{header[di]}' is where the wind blows "
                              f"TO; expected the direction it blows FROM (direction_deg), as forecasts give it")
    if datum == "agl" and site_ft is None:
        raise ForecastProblem(f"{name} line {first + 1}: the height column '{header[hi]}' is above the ground (AGL); "
                              f"expected heights AMSL, or give --heights-agl to add the launch site's altitude")
    offset_m = site_ft * FT if datum == "agl" else 0.0
    by_time: dict[str, list[tuple[Level, int]]] = {}
    for n, row in enumerate(rows[first + 1:], start=first + 2):
        if not any(c.strip() for c in row):
            continue
        try:
            h, d, sp = (float(row[i].strip()) for i in (hi, di, si))
        except (ValueError, IndexError):
            raise ForecastProblem(f"{name} line {n}: {','.join(row)!r} does not hold a number in each of "
                                  f"{header[hi]}, {header[di]}, {header[si]}") from None
        lv = Level((h * FT if h_unit == "ft" else h) + offset_m, d % 360.0 if 0 <= d <= 360 else d,
                   sp if s_unit == "kt" else sp / KNOT)
        try:
            check_levels([lv])
        except ValueError as e:
            raise ForecastProblem(f"{name} line {n}: {e}") from None
        t = ""
        if ti is not None:
            raw = row[ti].strip() if ti < len(row) else ""
            try:
                t = hour_text(parse_hour(raw))
            except NotWholeHour:
                raise ForecastProblem(f"{name} line {n}: the time {raw!r} is not on a whole hour; expected one "
                                      f"profile an hour, such as {hour_text(parse_utc(raw))}") from None
            except ValueError:
                raise ForecastProblem(f"{name} line {n}: the time {raw!r} is not a time; expected ISO 8601 in UTC, "
                                      f"such as 2027-06-12T08:00Z (or with its offset, as 2027-06-12T09:00+01:00)") from None
        for other, at in by_time.get(t, []):
            if abs(other.height_m - lv.height_m) < 0.05:
                raise ForecastProblem(f"{name} lines {at} and {n}: the height {h:g} {h_unit} appears twice"
                                      + (f" for {t}" if t else "") + "; expected each height once")
        by_time.setdefault(t, []).append((lv, n))
    if not by_time:
        raise ForecastProblem(f"{name}: has a header but no rows of winds")
    return [Profile(t, tuple(lv for lv, _ in by_time[t]), None) for t in sorted(by_time)]
