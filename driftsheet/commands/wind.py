"""``driftsheet wind BOOK``: fill the F214 Input area from a forecast model, a sounding or a
CSV table, and keep where the winds came from in the book.

The winds of the first hour become the F214 rows; every hour asked for, and the ensemble's
members, go on the "Forecast" and "Ensemble Winds" sheets, so that a run, an ensemble run
or a launch window later needs no network. Like every command, it changes only what it
writes, saves atomically and leaves the book untouched on any failure.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import re
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from .. import utc
from ..errors import DriftsheetError, ForecastProblem, InputError
from ..excel.xlsm import drop_macros
from ..model.atmosphere import sea_level_from_site
from ..model.geo import distance_words
from ..model.inputs import SPEC_BY_KEY, Inputs
from ..model.profiles import MIN_ROWS, f214_rows
from ..model.wording import counted, were
from ..units import FT
from ..utc import UTC, NotWholeHour, hour_text, parse_hour, parse_utc, past_note
from ..winds import files as wfiles
from ..winds import openmeteo as om
from ..workbook import layout as L
from ..workbook.forecast_sheets import (
    FLIGHT_TOP_FACT,
    SITE_ALT_FACT,
    SITE_FACT,
    STATION_FACT,
    Provenance,
    forecast_sheet,
    marked_stale,
    read_stored,
    stale_note,
    station_phrase,
)
from ..workbook.ownership import owned_sheet_names
from ..xlsx.package import Package
from ..workbook.reader import Locator
from ..workbook.safe_io import (
    BookLock,
    check_writable,
    copy_note,
    digest,
    read_workbook_bytes,
    real_target,
    save_atomic,
)
from ..workbook.stale import mark_stale
from ..workbook.targets import output_target
from ..workbook.template import write_inputs
from ..workbook.writer import stamp_copy, write_owned_sheets
from ..workbook.reader import read_book_inputs
from .arguments import book_parser

MAX_HOURS = 72
ENSEMBLE_TITLE = "The ensemble's members: the deep forecast error of error_model forecast or ensemble"
#: The Forecast sheet's fact of the density model that --atmosphere set, and what a later
#: fetch without it adds when it carries the fact on (the values are still in the book).
ATMOSPHERE_FACT = "Atmosphere set from the forecast"
KEPT = "; kept since by a fetch without --atmosphere: not of the winds below"


@dataclass
class WindOutcome:
    rows: list[list]
    source: str
    times: list[str]
    members: int = 0
    notes: list[str] = field(default_factory=list)
    atmosphere: dict | None = None
    output: Path | None = None


def parse_time(text: str | None, now: _dt.datetime | None = None, option: str = "--time") -> _dt.datetime:
    """The time given to ``option`` as an aware UTC datetime on a whole hour; default the
    next whole hour."""
    now = (now or utc.now()).astimezone(UTC)
    if not text:
        return now.replace(minute=0, second=0, microsecond=0) + _dt.timedelta(hours=1)
    try:
        return parse_hour(text)
    except NotWholeHour:
        raise DriftsheetError(f"{option} is {text!r}; the forecast is hourly: give a whole hour, such as "
                              f"{hour_text(parse_utc(text))}") from None
    except ValueError:
        raise DriftsheetError(f"{option} is {text!r}; expected an ISO 8601 time in UTC, such as "
                              f"{hour_text(now)}") from None


def _input(values: dict, loc: Locator, key: str, book: str) -> Any:
    spec = SPEC_BY_KEY[key]
    try:
        raw = values.get(key)
        if raw is None or (isinstance(raw, str) and not raw.strip()):
            return spec.default if not spec.required else None
        return spec.rule.convert(key, raw, spec.unit)
    except InputError as e:
        raise DriftsheetError(f"{book}: {loc.describe(e)}") from None


def file_hours(profiles: list, time: str | None, hours: int | None, name: str, now=None) -> list:
    """The profiles of a file source that were asked for: from ``time`` (an ISO 8601 hour;
    every one the file holds must be there) for ``hours`` hours, or the file's first
    ``hours``, or all of them. A table without times holds one profile, valid at ``time``
    when given."""
    timed = [p for p in profiles if p.valid_time]
    if not timed:
        if hours not in (None, 1):
            raise DriftsheetError(f"--hours is {hours}, but {name} holds one profile without a time; expected "
                                  f"--hours 1, or a table with a time column (one profile an hour)")
        if time:
            t = hour_text(parse_time(time, now))
            return [replace(p, valid_time=t) for p in profiles]
        return profiles
    have = {p.valid_time: p for p in timed}
    if time:
        start = parse_time(time, now)
        asked = [hour_text(start + _dt.timedelta(hours=i)) for i in range(hours or 1)]
    else:
        asked = [p.valid_time for p in timed][:hours] if hours else [p.valid_time for p in timed]
    missing = [t for t in asked if t not in have]
    if missing:
        held = f"{timed[0].valid_time} to {timed[-1].valid_time}" if len(timed) > 1 else timed[0].valid_time
        raise DriftsheetError(f"{name} holds no profile for {', '.join(missing[:4])}"
                              + (f" (and {len(missing) - 4} more)" if len(missing) > 4 else "")
                              + f"; it holds {counted(len(timed), 'hour')}, {held}. Give a --time and --hours inside them")
    return [have[t] for t in asked]


#: What only the forecast can do: these options are refused with a file source.
FORECAST_ONLY = (("lat", "--lat"), ("lon", "--lon"), ("model", "--model"), ("ensemble", "--ensemble"),
                 ("atmosphere", "--atmosphere"))


def fetch_winds(book: Path | str, out: Path | str | None = None, *, lat: float | None = None,
                lon: float | None = None, time: str | None = None, hours: int | None = None,
                model: str | None = None, ensemble: str | None = None, sounding: Path | None = None,
                csv: Path | None = None, atmosphere: bool = False, heights_agl: bool = False,
                now: _dt.datetime | None = None, opener=None) -> WindOutcome:
    """Fill the F214 Input area of ``book`` (or of a copy ``out``) and keep the source."""
    book = Path(book)
    target, keep_vba = output_target(book, Path(out) if out else None)
    model = check_sources(hours, sounding, csv, lat=lat, lon=lon, model=model, ensemble=ensemble,
                          atmosphere=atmosphere, heights_agl=heights_agl)
    with BookLock(target):
        data = read_workbook_bytes(real_target(book))
        check_writable(real_target(target))
        inputs = read_book_inputs(book, data)
        values, loc = inputs.values, inputs.locator
        site_ft = _input(values, loc, "launch_alt_ft", book.name)
        if site_ft is None:
            raise DriftsheetError(f"{book.name}: {loc.place('launch_alt_ft')} is blank; the winds are put above the "
                                  f"launch site, so its altitude (ft AMSL) is needed first")
        notes: list[str] = list(inputs.notes)
        busy = copy_note(real_target(book)) if out else None
        if busy:
            notes.append(busy)
        if sounding or csv:
            got = file_winds(Path(sounding or csv), bool(sounding), time, hours, heights_agl, site_ft, values, loc,
                             book.name, notes, now)
        else:
            got = forecast_winds(lat, lon, time, hours, model, ensemble, atmosphere, site_ft, values, loc, book.name,
                                 notes, now, opener)
        made = f214_of(got, values, loc, site_ft, notes)
        if not got.atmos:
            keep_atmosphere(got, book, data, values, loc, notes)
        got.prov.append(("F214 rows written", f"{len(made.rows)} (levels above the site, and the 10 m wind at the "
                                              f"site's altitude)" if got.profiles[0].surface else f"{len(made.rows)}"))
        if notes:
            got.prov.append(("Notes", "; ".join(notes)))
        pkg = Package.from_bytes(data)
        notes += write_winds(pkg, got, made, book, data, bool(ensemble))
        if book.suffix.lower() == ".xlsm" and not keep_vba:
            drop_macros(pkg)
        if out:
            stamp_copy(pkg, book)
        save_atomic(pkg.write, target, expect=None if out else digest(data))
    return WindOutcome(made.rows, got.kind + (f" {got.model_name}" if got.model_name else ""), got.times,
                       got.members, notes, got.atmos, target)


@dataclass
class WindsGot:
    """The winds read from a file or fetched, before their F214 rows are made: the source's
    kind and model (or station), every hour's profile, the Forecast sheet's rows and facts,
    and what the forecast brings besides (the density model's inputs, the ensemble's sheet,
    the launch site a book without one keeps)."""

    kind: str
    model_name: str | None
    source_name: str        # what names the source where too few levels remain: the file, or the model
    times: list[str]
    profiles: list          # each hour's (first) profile: the first hour's gives the F214 rows
    forecast_rows: list     # each hour's profiles, for the Forecast sheet
    prov: list[tuple[str, Any]]
    from_file: bool
    atmos: dict | None = None
    members: int = 0
    sheets: list = field(default_factory=list)
    site_values: dict[str, float] = field(default_factory=dict)


def check_sources(hours: int | None, sounding: Path | None, csv: Path | None, *, lat, lon, model, ensemble,
                  atmosphere: bool, heights_agl: bool) -> str:
    """The options checked together before the book is read: one source, options only the
    forecast has refused with a file, the hours a source can hold. Returns the forecast model."""
    if hours is not None and not 1 <= hours <= MAX_HOURS:
        raise DriftsheetError(f"--hours is {hours}; expected 1 to {MAX_HOURS} hourly profiles")
    if sounding is not None and csv is not None:
        raise DriftsheetError("give one source: the forecast (with or without --ensemble), --sounding FILE or "
                              "--csv FILE")
    if sounding or csv:
        given = dict(lat=lat is not None, lon=lon is not None, model=model is not None, ensemble=bool(ensemble),
                     atmosphere=atmosphere)
        for key, option in FORECAST_ONLY:
            if given[key]:
                raise DriftsheetError(f"{option} applies to the forecast, and the winds come from "
                                      f"{'--sounding' if sounding else '--csv'} {Path(sounding or csv).name}; leave "
                                      f"{option} out (a file carries its own levels, and no surface pressure)")
    elif heights_agl:
        raise DriftsheetError("--heights-agl applies to a --csv table whose heights are above the launch site; the "
                              "forecast's heights are AMSL already")
    if sounding and hours not in (None, 1):
        raise DriftsheetError(f"--hours is {hours}, but a sounding holds one time; expected --hours 1")
    if ensemble:
        om.check_ensemble_model(ensemble)  # before any request
    return model or om.DEFAULT_MODEL


def file_winds(path: Path, is_sounding: bool, time: str | None, hours: int | None, heights_agl: bool,
               site_ft: float, values: dict, loc: Locator, book: str, notes: list[str], now) -> WindsGot:
    """The winds of a University of Wyoming sounding (one time, over its station) or of a CSV
    table (the hours asked for), with their Forecast sheet facts; what to know goes to ``notes``."""
    text = wfiles.read_text(path, wfiles.SOUNDING if is_sounding else wfiles.TABLE)
    said = None
    if is_sounding:
        profile, meta = wfiles.parse_wyoming(text, path.name)
        if time and profile.valid_time and hour_text(parse_time(time, now)) != profile.valid_time:
            raise DriftsheetError(f"--time is {time}, but {path.name} is the sounding of "
                                  f"{profile.valid_time}; leave --time out, or give the sounding of that hour")
        profiles = file_hours([profile], time, 1, path.name, now)
        profile = profiles[0]
        kind = "University of Wyoming sounding"
        if meta.get("skipped"):
            notes.append(f"{counted(meta['skipped'], 'level')} of {path.name} without a height, direction or "
                         f"speed {were(meta['skipped'])} left out")
        where, said = station_words(meta, _input(values, loc, "launch_lat_deg", book),
                                    _input(values, loc, "launch_lon_deg", book))
        prov = [("Source", kind), ("File", str(path)), ("Station", meta.get("station", ""))] + where + [
                ("Valid time (UTC)", profile.valid_time)]
    else:
        profiles = file_hours(wfiles.parse_csv(text, path.name, site_ft if heights_agl else None), time,
                              hours, path.name, now)
        kind = "CSV table"
        prov = [("Source", kind), ("File", str(path)), ("Valid time (UTC)", profiles[0].valid_time)]
        if len(profiles) > 1:
            prov.append(("Hours stored", hours_words([p.valid_time for p in profiles])))
        if heights_agl:
            prov.append(("Heights", f"AGL in the file, the launch site's {site_ft:,.0f} ft AMSL added"))
    prov.append((SITE_ALT_FACT, f"{site_ft:g}"))   # the rows are those above it
    return WindsGot(kind, said, path.name, [p.valid_time for p in profiles], profiles, [[p] for p in profiles], prov,
                    from_file=True)


def forecast_winds(lat: float | None, lon: float | None, time: str | None, hours: int | None, model: str,
                   ensemble: str | None, atmosphere: bool, site_ft: float, values: dict, loc: Locator, book: str,
                   notes: list[str], now, opener) -> WindsGot:
    """The Open-Meteo forecast for the launch site (the book's, or --lat and --lon), with its
    Forecast sheet facts, the density model's inputs (``atmosphere``) and the ensemble's members
    on a sheet of their own (``ensemble``); what to know goes to ``notes``."""
    book_site = (_input(values, loc, "launch_lat_deg", book), _input(values, loc, "launch_lon_deg", book))
    site_values = {}
    if None in book_site and lat is not None and lon is not None:
        # a book without a launch site keeps the one the winds were fetched for: a run's map needs it
        site_values = dict(launch_lat_deg=lat, launch_lon_deg=lon)
        notes.append(f"the book had no launch site: {loc.place('launch_lat_deg')} and "
                     f"{loc.place('launch_lon_deg')} now hold --lat {lat:g} and --lon {lon:g}, the site these "
                     f"winds were fetched for")
    lat = lat if lat is not None else book_site[0]
    lon = lon if lon is not None else book_site[1]
    if lat is None or lon is None:
        raise DriftsheetError(f"{book}: {loc.place('launch_lat_deg')} is blank; the forecast is fetched "
                              f"for the launch site: give its latitude and longitude in the book, or "
                              f"--lat and --lon")
    start = parse_time(time, now)
    hours = hours or 1
    site_m = site_ft * FT
    fc = om.get("forecast", lat, lon, start, hours, model, atmosphere, now, opener, elevation_m=site_m)
    notes += [f"{model}: {s}" for s in fc.skipped] + ground_notes(fc, site_m)
    past = past_note(fc.times, now or utc.now(), "leave --time out for the coming hour, unless this "
                                                  "replays a past day")   # asked for a past hour
    if past:
        notes.append(past)
    kind = "Open-Meteo forecast"
    prov = [("Source", kind), ("Model", model), ("Request", fc.request.public_url()),
            ("Fetched (UTC)", fc.fetched), ("Valid time (UTC)", fc.times[0]),
            ("Hours stored", hours_words(fc.times))] + grid_facts(fc, lat, lon) + [
            (SITE_FACT, f"{lat:.5f}, {lon:.5f}, {site_ft:g}")]
    got = WindsGot(kind, model, model, fc.times, [row[0] for row in fc.profiles], fc.profiles, prov,
                   from_file=False, site_values=site_values)
    if atmosphere:
        got.atmos = _atmosphere(fc.surface[0], values, loc, book, site_ft)
        prov.append((ATMOSPHERE_FACT, atmosphere_words(got.atmos, got.times)))
    if ensemble:
        ens = om.get("ensemble", lat, lon, start, hours, ensemble, False, now, opener, elevation_m=site_m)
        notes += [f"{ensemble}: {s}" for s in ens.skipped] + [f"{ensemble}: {n}" for n in ground_notes(ens, site_m)]
        got.members = ens.members
        eprov = Provenance([("Source", "Open-Meteo ensemble"), ("Model", ensemble),
                            ("Request", ens.request.public_url()), ("Fetched (UTC)", ens.fetched),
                            ("Valid time (UTC)", ens.times[0]), ("Members", ens.members),
                            ("Hours stored", hours_words(ens.times))] + grid_facts(ens, lat, lon))
        got.sheets.append(forecast_sheet(L.ENSEMBLE_SHEET, ENSEMBLE_TITLE, eprov, ens.profiles))
        prov.append(("Ensemble", f"{ensemble}, {ens.members} members (sheet '{L.ENSEMBLE_SHEET}')"))
    return got


def grid_facts(fc: om.Forecast, lat: float, lon: float) -> list[tuple[str, Any]]:
    """Where a forecast's (or an ensemble's) grid point is, and the heights it answered for."""
    return [("Grid point (lat, lon)", f"{fc.latitude:.4f}, {fc.longitude:.4f}"),
            ("Grid point from the launch site", distance_words(lat, lon, fc.latitude, fc.longitude)),
            ("Surface values for (m AMSL)", fc.elevation_m),
            ("Model grid cell's ground (m AMSL)", fc.grid_elevation_m)]


def f214_of(got: WindsGot, values: dict, loc: Locator, site_ft: float, notes: list[str]):
    """The F214 rows of the first hour's profile, up to the flight's top and as many as the
    book's area holds; every level left out or thinned is said in ``notes``."""
    profile = got.profiles[0]
    apogee_ft = _apogee(values)
    room = loc.room(L.F214_AREA.key)   # the book's own: one made before the area grew keeps fewer
    made = f214_rows(profile, site_ft, room, site_ft + apogee_ft if apogee_ft else None)
    got.prov.append((FLIGHT_TOP_FACT, f"{made.flight_top_ft:g}"))
    if made.below_ground:
        notes.append(f"{counted(len(made.below_ground), 'level')} below the launch site ({site_ft:,.0f} ft AMSL) "
                     f"{were(len(made.below_ground))} "
                     f"left out: {level_names(made.below_ground)}")
    if made.site_level is not None:
        lv = made.site_level
        notes.append(f"the lowest level ({lv.height_m:,.0f} m AMSL, {lv.height_m / FT:,.0f} ft) is taken as the "
                     f"wind at the launch site ({site_ft:,.0f} ft AMSL)")
    if made.above_top:
        notes.append(f"{counted(len(made.above_top), 'level')} above 60,000 ft {were(len(made.above_top))} left out")
    top_words = (f"the apogee, {made.flight_top_ft:,.0f} ft AMSL" if apogee_ft else
                 f"the F214 chart's top, {made.flight_top_ft:,.0f} ft AMSL: the book has no apogee")
    above = [lv for lv in made.thinned if not any(lv is x for x in made.lost)]
    if above:
        notes.append(f"{counted(len(above), 'level')} above the flight ({top_words}) {were(len(above))} thinned out "
                     f"to fit the F214 Input area's {room} rows, the most closely spaced first, then the "
                     f"highest" + ("" if made.lost else "; every level up to it is kept") + f": {level_span(above)}"
                     + ("" if made.lost else older_area(room)))
    if made.lost:
        notes.append(f"the F214 Input area's {room} rows cannot hold every level up to {top_words}: "
                     f"{counted(len(made.lost), 'level')} inside the flight {were(len(made.lost))} thinned out, the "
                     f"most closely spaced first (never a standard pressure level or the surface): "
                     + ", ".join(f"{lv.height_m / FT:,.0f} ft AMSL" + (f" ({lv.pressure_hpa:g} hPa)"
                                                                        if lv.pressure_hpa else "")
                                 for lv in sorted(made.lost, key=lambda x: x.height_m))
                     + "; " + lost_drift(values, profile, site_ft, made)
                     + older_area(room))
    if len(made.rows) < MIN_ROWS:
        when = f" for {profile.valid_time}" if profile.valid_time else ""
        raise ForecastProblem(f"{got.source_name}: only {counted(len(made.rows), 'usable level')} remain above the "
                              f"launch site ({site_ft:,.0f} ft AMSL){when}; expected at least {MIN_ROWS}. Nothing was "
                              f"changed")
    return made


def keep_atmosphere(got: WindsGot, book: Path, data: bytes, values: dict, loc: Locator, notes: list[str]) -> None:
    """Winds without --atmosphere leave the density model an earlier fetch set as it is: its
    fact is carried to the new Forecast sheet, so that the next fetch can say it too, and said
    where it is of another hour than these winds."""
    kept = kept_atmosphere(book, data, values, loc)
    if not kept:
        return
    words, fact, hour = kept
    if hour != got.times[0]:
        notes.append(words + (": add --atmosphere to set it from this forecast, or type it" if not got.from_file
                              else ": type it for these winds' day"))
    got.prov.append((ATMOSPHERE_FACT, fact if KEPT in fact else f"{fact}{KEPT}"))


def write_winds(pkg: Package, got: WindsGot, made, book: Path, data: bytes, ensemble: bool) -> list[str]:
    """The F214 rows (and the density model, the launch site) into the book's inputs, the
    Forecast sheet (and the ensemble's), an ensemble of an earlier fetch marked stale, and the
    book's results of other winds marked so. Returns what to say."""
    notes = []
    sheets = [forecast_sheet(L.FORECAST_SHEET, "Where the winds came from (driftsheet wind)", Provenance(got.prov),
                             got.forecast_rows)] + got.sheets
    if not ensemble:  # an ensemble left from an earlier fetch no longer goes with these rows
        old = read_stored(book, data, L.ENSEMBLE_SHEET, owned_sheet_names(pkg))
        if old is not None and old.times and not stale_note(old):
            fetched = dict(got.prov).get("Fetched (UTC)") or "now"
            sheets.append(marked_stale(old, f"the F214 rows were fetched again ({got.kind}, {got.times[0]}, "
                                            f"fetched {fetched}) without --ensemble; these members are of "
                                            f"{old.times[0]}" + (f" to {old.times[-1]}" if len(old.times) > 1
                                                                 else ""), ENSEMBLE_TITLE))
            notes.append(f"the '{L.ENSEMBLE_SHEET}' sheet from an earlier fetch is marked stale: fetch the "
                         f"ensemble again with these winds to fly its members")
    new_values = {L.F214_AREA.key: made.rows[::-1]}  # highest first, as the F214 prints it
    if got.atmos:
        new_values.update(got.atmos)
    new_values.update(got.site_values)
    write_inputs(pkg, new_values)
    notes += mark_stale(pkg, f"the F214 rows were {'read' if got.from_file else 'fetched'} again "
                             f"({got.kind}{' ' + got.model_name if got.model_name else ''}, valid {got.times[0]})")
    notes += write_owned_sheets(pkg, sheets, book.name)
    return notes


#: A model grid cell whose ground differs from the site's by more than this (m) is said so.
GRID_MISMATCH_M = 50.0


def ground_notes(fc: om.Forecast, site_m: float) -> list[str]:
    """What the user should know about the heights a forecast answered for: levels under the
    model's own ground, a grid cell far above or below the site, surface values for another
    height than the site's."""
    out = []
    grid = fc.grid_elevation_m
    if fc.under_model_ground:
        out.append(f"{counted(len(fc.under_model_ground), 'level')} under the model's own ground (its grid cell "
                   f"averages {grid:,.0f} m AMSL) {were(len(fc.under_model_ground))} left out, being its extrapolation below the terrain: "
                   f"{level_names(fc.under_model_ground)}")
    if grid is not None and abs(grid - site_m) > GRID_MISMATCH_M:
        out.append(f"the model's grid cell averages {grid:,.0f} m AMSL, the launch site is at {site_m:,.0f} m "
                   f"({abs(grid - site_m):,.0f} m {'lower' if site_m < grid else 'higher'}): its winds near the ground "
                   f"are for a smoothed terrain; its 10 m wind and 2 m temperature are downscaled to the site")
    if abs(fc.elevation_m - site_m) > 1.0:
        out.append(f"Open-Meteo answered for an elevation of {fc.elevation_m:,.0f} m, not the launch site's "
                   f"{site_m:,.0f} m: its 10 m wind and 2 m temperature are for that height")
    return out


def hours_words(times: list[str]) -> str:
    """The hours a sheet stores: '6: 2026-12-16T19:00Z to 2026-12-17T00:00Z', or '1: 2026-12-16T19:00Z'."""
    return f"{len(times)}: {times[0]}" + (f" to {times[-1]}" if len(times) > 1 else "")


def station_words(meta: dict, lat: float | None, lon: float | None) -> tuple[list[tuple[str, str]], str | None]:
    """Where a sounding's balloon went up, from its station information, and how far that is
    from the launch site (WGS84 geodesic): the Forecast sheet's rows, and the words the
    console adds to the source ('of 03354 Nottingham Watnall (8.7 km, bearing 310° true from
    the launch site)'). A sounding is the winds over its station, not over the site."""
    slat, slon, elev = (meta.get(f"station_{k}") for k in ("latitude", "longitude", "elevation"))
    name = meta.get("station") or "its station"
    if slat is None or slon is None:
        return [], f"of {name}" if meta.get("station") else None
    rows = [(STATION_FACT, f"{slat:.5f}, {slon:.5f}" + (f", {elev:,.0f}" if elev is not None else ""))]
    if lat is None or lon is None:
        rows.append(("Station from the launch site", "not known: the book has no launch site latitude and longitude"))
        return rows, f"of {name} (how far from the launch site is not known: the book has no launch site)"
    far = distance_words(lat, lon, slat, slon)
    rows.append(("Station from the launch site", far))
    return rows, station_phrase(name, far)


def _apogee(values: dict) -> float | None:
    """The book's apogee (ft AGL), or None where it is blank or not a number (the rows are
    then kept up to the F214 chart's top; the run itself names a bad apogee)."""
    try:
        x = float(values.get("apogee_ft"))
    except (TypeError, ValueError):
        return None
    return x if x > 0 else None


def older_area(room: int) -> str:
    """Where the book's F214 Input area is smaller than a new template's, in words (else nothing):
    a book made before the area grew keeps its own rows."""
    if room >= L.F214_AREA.rows:
        return ""
    return (f" (this book's F214 Input area was made with {room} rows; a template made now by `driftsheet new` has "
            f"{L.F214_AREA.rows})")


def lost_drift(values: dict, profile, site_ft: float, made) -> str:
    """How far the mean pass's landing moves for the levels the area could not hold, in words:
    the book flown on these rows against the same book on every level."""
    from ..model.descent import mean_pass
    full = f214_rows(profile, site_ft, 10 ** 6, made.flight_top_ft).rows
    try:
        a, b = (mean_pass(Inputs.from_dict(dict(values, f214_input=rows))) for rows in (made.rows, full))
    except InputError as e:
        return (f"how far that moves the landing is not known: the book's {e.key} {e.problem}, so its mean pass "
                f"cannot be flown")
    import math
    moved = math.hypot(a.landing_east_m - b.landing_east_m, a.landing_north_m - b.landing_north_m)
    drift = math.hypot(b.landing_east_m, b.landing_north_m)
    return (f"the book's mean pass lands {moved:,.0f} m from where it lands on every level ("
            + (f"{100 * moved / drift:.1f} % of its {drift:,.0f} m drift)" if drift > 0 else "its drift is 0)"))


#: Up to this many levels are named one by one where only their span matters (above the flight).
NAMED_LEVELS = 12


def level_span(levels) -> str:
    """Levels in words, lowest first: each (:func:`level_names`) where there are a few, else
    their span, ``from 24,900 to 60,000 ft AMSL`` (the heights above a flight, which its
    descent does not fly through: a dense table's hundreds are no line to read)."""
    levels = sorted(levels, key=lambda lv: lv.height_m)
    if len(levels) <= NAMED_LEVELS:
        return level_names(levels)
    return f"from {levels[0].height_m / FT:,.0f} to {levels[-1].height_m / FT:,.0f} ft AMSL"


def level_names(levels) -> str:
    """Levels in words: their pressure, or their height (AMSL, in metres and feet) where they
    have none, as a table gives them."""
    return ", ".join(f"{lv.pressure_hpa:g} hPa" if lv.pressure_hpa else
                     f"{lv.height_m:,.0f} m AMSL ({lv.height_m / FT:,.0f} ft)" for lv in levels)


def kept_atmosphere(book: Path, data: bytes, values: dict, loc: Locator) -> tuple[str, str, str | None] | None:
    """Where the book's density model still holds what an earlier `wind --atmosphere` set
    (every value as the Forecast sheet says it set them), which new winds without
    --atmosphere leave as they are: the words that say of which hour they are, the fact as
    the sheet holds it, and that hour; else None."""
    old = read_stored(book, data, L.FORECAST_SHEET)
    text = str(old.provenance.get(ATMOSPHERE_FACT) or "") if old else ""
    pairs = dict(re.findall(r"(\w+) = (-?[\d.]+)", text.split(" (sea level)")[0]))
    if not pairs:
        return None
    for key, value in pairs.items():
        try:
            have = _input(values, loc, key, book.name)
        except DriftsheetError:
            return None
        if have is None or abs(float(have) - float(value)) > 1e-9 * max(1.0, abs(float(value))):
            return None   # typed again since: the user's own
    valid = re.search(r"valid (\d{4}-\d\d-\d\dT\d\d:\d\dZ)", text)
    hour = valid.group(1) if valid else None
    return (f"the Atmospheric Density Model still holds the P₀, T₀ and ρ₀ that --atmosphere set from the forecast "
            f"valid {hour or 'at an earlier fetch'}, not from these winds' hour"), text, hour


def atmosphere_words(atmos: dict, times: list[str]) -> str:
    """The density model's inputs set from the forecast, with their units and the hour they
    are of (the console and the Forecast sheet say the same)."""
    units = {k: SPEC_BY_KEY[k].unit for k in atmos}
    return (", ".join(f"{k} = {v:g} {units[k]}" for k, v in atmos.items())
            + f" (sea level), from the mean-sea-level pressure and 2 m temperature valid {times[0]}"
            + (" (a window's later hours fly it too)" if len(times) > 1 else ""))


def _atmosphere(surface: dict, values: dict, loc: Locator, book: str, site_ft: float) -> dict:
    msl, t2 = surface.get("pressure_msl"), surface.get("temperature_2m")
    if msl is None or t2 is None:
        raise ForecastProblem("the forecast gave no mean-sea-level pressure or 2 m temperature for --atmosphere")
    lapse = _input(values, loc, "lapse_k_per_km", book)
    r = _input(values, loc, "gas_constant", book)
    p0, t0, rho0 = sea_level_from_site(float(t2) + 273.15, float(msl), site_ft * FT, lapse, r)
    return dict(pressure_mb=round(p0, 2), temp0_k=round(t0, 2), density0=round(rho0, 4))


def parser() -> argparse.ArgumentParser:
    from ..winds.openmeteo import DEFAULT_MODEL
    p = book_parser("wind", "Fill the F214 Input area from the Open-Meteo forecast for the launch site "
                      "(the Met Office's model by default), a University of Wyoming sounding or a CSV table, and keep "
                      "where the winds came from on a 'Forecast' sheet. Needs a network unless --sounding or --csv "
                      "is given. The forecast and ensemble services' base URLs may be moved with the environment "
                      "variables DRIFTSHEET_FORECAST_URL and DRIFTSHEET_ENSEMBLE_URL (a mirror, or a test server).",
                      "the driftsheet workbook (.xlsx/.xlsm)")
    p.add_argument("--lat", type=float, help="latitude of the launch site (default: the book's)")
    p.add_argument("--lon", type=float, help="longitude of the launch site, east positive (default: the book's)")
    p.add_argument("--time", help="valid time, ISO 8601 in UTC, a whole hour (default: the next whole hour)")
    p.add_argument("--hours", type=int, help="hourly profiles to store from --time, for a launch window (default 1; "
                                             "with --csv, every hour the table holds)")
    p.add_argument("--model", help=f"forecast model (default {DEFAULT_MODEL}; also best_match, ecmwf_ifs025, "
                                   "gfs_seamless, icon_seamless...)")
    p.add_argument("--ensemble", metavar="MODEL", help="also fetch this ensemble's members (ecmwf_ifs025, gfs05)")
    p.add_argument("--sounding", type=Path, metavar="FILE", help="a University of Wyoming TEXT:LIST sounding")
    p.add_argument("--csv", type=Path, metavar="FILE", help="a CSV table: height (ft or m AMSL), direction, speed")
    p.add_argument("--atmosphere", action="store_true", help="also set the density model's sea-level pressure, "
                                                             "temperature and density from the forecast")
    p.add_argument("--heights-agl", action="store_true", help="the --csv table's heights are above the launch site "
                                                              "(AGL): add the book's launch-site altitude")
    return p


def run(a) -> int:
    from ..workbook.targets import Target, book_targets, check_targets
    reads = [Target(f"--{k}", v, written=False) for k, v in (("sounding", a.sounding), ("csv", a.csv)) if v]
    check_targets(book_targets(a.book, a.output) + reads, a.force)
    o = fetch_winds(a.book, a.output, lat=a.lat, lon=a.lon, time=a.time, hours=a.hours, model=a.model,
                    ensemble=a.ensemble, sounding=a.sounding, csv=a.csv, atmosphere=a.atmosphere,
                    heights_agl=a.heights_agl)
    for n in o.notes:
        print(f"driftsheet: warning: {n}", file=sys.stderr)
    when = f" for {o.times[0]}" if o.times and o.times[0] else " (no valid time: the table gives none)"
    print(f"Winds from {o.source}{when}" + (f" ({len(o.times)} hours stored)" if len(o.times) > 1 else "")
          + (f", with {o.members} ensemble members" if o.members else "") + f": {len(o.rows)} F214 rows written "
          f"to {o.output}")
    if o.atmosphere:
        print("Atmosphere set from the forecast: " + atmosphere_words(o.atmosphere, o.times))
    print(f"Now run `driftsheet {o.output}`" + (" (with error_model forecast, the members of the F214's hour are its deep error)" if o.members else ""))
    return 0
