"""The "Forecast" and "Ensemble Winds" sheets: where the winds came from, and every level as
received, kept in the book so that a run, an ensemble run or a launch window needs no
network later.

Each sheet has its provenance as label/value rows from the top, then from
:data:`~driftsheet.workbook.layout.FORECAST_TABLE_ROW` (or the row after the last fact, where
there are more: :func:`table_row`; a reader finds the header) a table of levels, one row per valid
time, member and level: height (m and kft AMSL), the direction the wind blows FROM and the
speed in knots. The surface row is the 10 m wind.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import DriftsheetError, InputError, cell_place
from ..model.parsing import to_number
from .. import utc
from ..utc import hour_text, parse_utc, past_note
from ..model.inputs import Inputs
from ..model.profiles import TYPED, Ensemble, Level, Profile, WindSource, f214_rows
from ..units import FT
from . import layout as L
from ..xlsx import a1
from .ownership import owned_sheet_names
from ..xlsx.package import Package
from .cells import Cell, Sheet, Table
from .reader import Locator
from .reader import open_book

SURFACE = "10 m"
#: The Level column of a level given by its height alone (a CSV table's rows).
BY_HEIGHT = "height"
HEADER = ["Valid time", "Member", "Level", "Height", "Height", "Direction FROM", "Speed"]
UNITS = ["UTC", "0 = control", "hPa", "m AMSL", "kft AMSL", "° true", "kt"]


@dataclass
class Provenance:
    """Where a set of profiles came from: label -> value, in the order shown."""

    items: list[tuple[str, Any]] = field(default_factory=list)

    def get(self, label: str, default=None):
        return next((v for k, v in self.items if k == label), default)


def forecast_sheet(name: str, title: str, provenance: Provenance, profiles: list[list[Profile]]) -> Sheet:
    """A Forecast (one member) or Ensemble Winds sheet: ``profiles[time][member]``."""
    cells = [Cell(1, 1, title, style="title")]
    for i, (label, value) in enumerate(provenance.items, start=2):
        cells += [Cell(i, 1, label, style="label"), Cell(i, 2, value, "@" if isinstance(value, str) else "General",
                                                         "value")]
    cols: list[list] = [[] for _ in HEADER]
    for row in profiles:
        for m, p in enumerate(row):
            labelled = [(BY_HEIGHT if lv.pressure_hpa is None else f"{lv.pressure_hpa:g}", lv) for lv in p.levels]
            if p.surface is not None:
                labelled.append((SURFACE, p.surface))
            for label, lv in labelled:
                for j, v in enumerate((p.valid_time, m, label, lv.height_m, lv.height_m / FT / 1000.0, lv.from_deg,
                                       lv.speed_kt)):
                    cols[j].append(v)
    at = table_row(len(provenance.items))
    table = Table(at, 1, HEADER, UNITS, cols, ["@", "0", "@", "0.0", "0.000", "0.0", "0.0"])
    return Sheet(name, cells, [table], widths={1: 30, 2: 48, 3: 10, 4: 11, 5: 11, 6: 14, 7: 10},
                 freeze_rows=0, print_setup=L.PrintSetup(True, 1, 0, None, f"{at}:{at + 1}"))


def table_row(facts: int) -> int:
    """The row of the table of levels' header: :data:`~driftsheet.workbook.layout.FORECAST_TABLE_ROW`,
    or, where the facts above it (rows 2 on) need the room, the row after the last."""
    return max(L.FORECAST_TABLE_ROW, 2 + facts)


@dataclass
class Stored:
    """Profiles kept on a Forecast or Ensemble Winds sheet, read back."""

    provenance: Provenance
    times: list[str]
    profiles: dict[str, list[Profile]]     # valid time -> [member]


def _stored_cell(path: Path, sheet: str, r: int, c: int, v, what: str) -> DriftsheetError:
    text = repr(v) if not isinstance(v, str) or len(v) <= 40 else repr(v[:40] + "...")
    return DriftsheetError(f"{path.name}: {cell_place(sheet, a1.ref(r, c), f'{HEADER[c - 1]}, {UNITS[c - 1]}')}: is "
                           f"{text}; expected {what}, as `driftsheet wind` wrote it (fetch the winds again to rebuild "
                           f"the sheet)")


def _number(path, sheet, r, c, v, what, lo, hi) -> float:
    try:
        x = to_number("stored", v, what)
    except InputError:
        raise _stored_cell(path, sheet, r, c, v, what) from None
    if not lo <= x <= hi:
        raise _stored_cell(path, sheet, r, c, v, what)
    return x


def read_stored(path: Path, data: bytes, sheet: str, owned: set[str] | None = None) -> Stored | None:
    """The profiles on driftsheet's sheet ``sheet`` of the book (None where the book has no
    such sheet of driftsheet's: a sheet of the user's of that name is never read). ``owned``
    is the set of the book's sheets that are driftsheet's, where the caller knows it. A cell
    that does not hold what driftsheet wrote is an error naming the cell."""
    if owned is None:
        owned = owned_sheet_names(Package.from_bytes(data))
    if sheet not in owned:
        return None
    wb = open_book(path, data)
    try:
        if sheet not in wb.sheetnames:
            return None
        ws = wb[sheet]
        rows = list(ws.iter_rows())
        # the table's header: at FORECAST_TABLE_ROW, or lower below more facts (table_row)
        head = next((r for r, row in enumerate(rows, start=1) if r >= L.FORECAST_TABLE_ROW and len(row) >= 2
                     and [str(v) for v in row[:2]] == HEADER[:2]), L.FORECAST_TABLE_ROW)
        prov = Provenance()
        levels: dict[str, dict[int, list[Level]]] = {}
        surfaces: dict[tuple[str, int], Level] = {}
        order: list[str] = []
        for r, row in enumerate(rows, start=1):
            if 2 <= r < head and row and row[0]:
                prov.items.append((str(row[0]), row[1] if len(row) > 1 else None))
            elif r >= head + 2 and row and any(v is not None for v in row[:7]):
                t, m, level, h_m, _kft, from_deg, kt = (list(row) + [None] * 7)[:7]
                try:  # a table without times (a CSV of one profile) stores none
                    t = "" if t is None or not str(t).strip() else hour_text(parse_utc(str(t)))
                except ValueError:
                    raise _stored_cell(path, sheet, r, 1, t, "a valid time in UTC such as 2027-06-12T08:00Z") from None
                m = int(_number(path, sheet, r, 2, m if m is not None else 0, "a member number, 0 or more", 0, 10_000))
                by_height = level in (SURFACE, BY_HEIGHT, None, "")
                hpa = None if by_height else _number(path, sheet, r, 3, level, f"a pressure in hPa, '{SURFACE}' or "
                                                     f"'{BY_HEIGHT}'", 1, 1100)
                lv = Level(_number(path, sheet, r, 4, h_m, f"a height in m AMSL, -500 to {MAX_LEVEL_M:,}", -500,
                                   MAX_LEVEL_M),
                           _number(path, sheet, r, 6, from_deg, "a direction FROM in degrees, 0 to 360", 0, 360),
                           _number(path, sheet, r, 7, kt, "a speed in knots, 0 to 400", 0, 400), hpa)
                if t not in levels:
                    levels[t] = {}
                    order.append(t)
                if level == SURFACE:
                    surfaces[(t, m)] = lv
                else:
                    levels[t].setdefault(m, []).append(lv)
        profiles = {}
        for t in order:
            members = sorted(set(levels[t]) | {m for (tt, m) in surfaces if tt == t})
            profiles[t] = [Profile(t, tuple(levels[t].get(m, ())), surfaces.get((t, m))) for m in members]
        return Stored(prov, order, profiles)
    finally:
        wb.close()


def _hour(text, default: str | None) -> str | None:
    """A stored valid time as driftsheet writes it, or ``default`` where it is not a time."""
    try:
        return hour_text(parse_utc(str(text)))
    except ValueError:
        return default


def foreign_sheet_notes(sheets: set[str], owned: set[str]) -> list[str]:
    """Notes for the user's own sheets named like driftsheet's wind sheets (never read)."""
    return [f"the sheet '{n}' is not driftsheet's (it has no driftsheet marker), so it was not read as winds; "
            f"rename it if driftsheet should write its own '{n}' sheet" for n in (L.FORECAST_SHEET, L.ENSEMBLE_SHEET)
            if n in sheets and n not in owned]


#: The Forecast sheet's facts of the launch site the winds were fetched (or read) for: the
#: forecast's (latitude, longitude and altitude), a file's (its altitude: the rows above it).
SITE_FACT = "Launch site (lat, lon, ft AMSL)"
SITE_ALT_FACT = "Launch site altitude (ft AMSL)"
#: A site this far (m) from the one the winds were fetched for, or this much higher or lower
#: (ft), is another site: the five decimals a site is written to are about a metre.
SITE_MOVED_M, SITE_RAISED_FT = 10.0, 1.0


#: The highest level a stored profile may hold (m AMSL): a sounding balloon bursts at 30 to 40 km,
#: and Boise's sounding of 9 Dec 2010 12Z, as Wyoming serves it, reaches 32,485 m.
MAX_LEVEL_M = 50_000
#: The fact of the height (ft AMSL) up to which `driftsheet wind` kept every level first.
FLIGHT_TOP_FACT = "Every level kept up to (ft AMSL)"


def flight_top(stored: "Stored | None") -> float | None:
    """The height (ft AMSL) up to which the stored winds' rows kept every level, or None
    where the sheet does not say (the F214 chart's top, as before it was said)."""
    try:
        return float(stored.provenance.get(FLIGHT_TOP_FACT)) if stored and stored.provenance else None
    except (TypeError, ValueError):
        return None


def stored_site(stored: "Stored | None") -> tuple[float | None, float | None, float | None]:
    """The launch site's latitude, longitude (None for a file's winds) and altitude (ft AMSL)
    that the stored winds were written for; all None where the sheet does not say (a sheet
    of driftsheet 0.3.0 and before, for a file)."""
    prov = stored.provenance if stored else None
    for fact, n in ((SITE_FACT, 3), (SITE_ALT_FACT, 1)):
        text = str(prov.get(fact) or "") if prov else ""
        try:
            values = [float(x) for x in text.split(",")]
        except ValueError:
            continue
        if len(values) == n:
            return (values[0], values[1], values[2]) if n == 3 else (None, None, values[0])
    return None, None, None


def site_note(stored: "Stored | None", inp: Inputs, book: str) -> str | None:
    """Why the stored winds are of another place than the book's launch site (its latitude,
    longitude or altitude typed again since `driftsheet wind` wrote them), or None: the
    forecast's grid point, and the rows above the site, are then the old site's."""
    lat, lon, alt = stored_site(stored)
    if alt is None:
        return None
    moved, away = False, ""
    if lat is not None:
        moved = not inp.has_site
        same = inp.has_site and f"{lat:.5f}, {lon:.5f}" == f"{inp.launch_lat_deg:.5f}, {inp.launch_lon_deg:.5f}"
        if inp.has_site and not same:   # the geodesy (pyproj) only for a site typed again
            from ..model.geo import distance_m, distance_words
            moved = distance_m(lat, lon, inp.launch_lat_deg, inp.launch_lon_deg) > SITE_MOVED_M
            away = f" ({distance_words(lat, lon, inp.launch_lat_deg, inp.launch_lon_deg)} from it)" if moved else ""
    if not moved and abs(alt - inp.launch_alt_ft) <= SITE_RAISED_FT:
        return None
    if lat is None:
        return (f"the '{L.FORECAST_SHEET}' sheet's winds were read for a launch site at {alt:,.0f} ft AMSL; the "
                f"book's site is now at {inp.launch_alt_ft:,.0f} ft AMSL, so the F214 rows (the levels above the site "
                f"and its surface row) are of the old site. Read them again with `driftsheet wind {book}`")
    now = f"{inp.launch_lat_deg:.5f}, {inp.launch_lon_deg:.5f}" if inp.has_site else "blank"
    return (f"the '{L.FORECAST_SHEET}' sheet's winds were fetched for the launch site at {lat:.5f}, {lon:.5f}, "
            f"{alt:,.0f} ft AMSL; the book's site is now {now}, {inp.launch_alt_ft:,.0f} ft AMSL{away}: they are "
            f"another place's winds. Fetch them again with `driftsheet wind {book}`")


#: The Forecast sheet's fact of where a sounding's balloon went up (`driftsheet wind --sounding`).
STATION_FACT = "Station (lat, lon, m AMSL)"


def station_detail(prov: "Provenance", inp: Inputs) -> str:
    """A sounding's station for the results' Winds line, and how far it is from the book's
    launch site as it is now: 'of 03354 Nottingham Watnall (8.7 km, bearing 310° true from the
    launch site)'; "" for winds that are not a sounding's."""
    station = prov.get("Station")
    if not station:
        return ""
    try:
        lat, lon = (float(x) for x in str(prov.get(STATION_FACT) or "").split(",")[:2])
    except ValueError:
        return f"of {station}"
    if not inp.has_site:
        return f"of {station}"
    from ..model.geo import distance_words
    return station_phrase(station, distance_words(inp.launch_lat_deg, inp.launch_lon_deg, lat, lon))


def station_phrase(station: str, far: str) -> str:
    """A sounding's station and how far it is from the site, as every line says it."""
    return f"of {station} ({far} from the launch site)"


def winds_of_book(path: Path, data: bytes, inp: Inputs, loc: Locator,
                  names: set[str] | None = None, at=None) -> tuple[WindSource, Ensemble | None, list]:
    """Where the book's winds came from, and its ensemble members: those error_model ensemble
    flies; otherwise those of the F214's hour, which the forecast model then takes as its
    deep error (and the paper's model compares with).

    The F214 rows count as the forecast's only while they are the rows ``driftsheet wind``
    wrote (compared to a thousandth); once edited, they are "F214, typed". ``names`` are
    the book's sheets that are driftsheet's, where the caller knows them. Winds valid at an
    hour before the run (``at``, default now) are said to be past."""
    notes: list[str] = []
    if names is None:
        names = owned_sheet_names(Package.from_bytes(data))
    stored = read_stored(path, data, L.FORECAST_SHEET, names)
    source = TYPED
    first_time, same = f214_as_stored(stored, inp, loc.room(L.F214_AREA.key))
    elsewhere = site_note(stored, inp, path.name) if same else None   # the rows flown are the forecast's
    if elsewhere:
        notes.append(elsewhere)
    if same:
        prov = stored.provenance
        source = WindSource(str(prov.get("Source") or "forecast"), prov.get("Model"), first_time,
                            prov.get("Fetched (UTC)"), detail=station_detail(prov, inp))
    elif same is False:
        notes.append(f"{edited_words(first_time)}: the wind source is stated as typed")
    ensemble = None
    ens = read_stored(path, data, L.ENSEMBLE_SHEET, names)
    valid = source.valid_time  # the F214's own valid time: None for rows typed or edited by hand
    past = past_note([valid], at or utc.now(), source=source.kind) if valid else None
    if past:
        notes.append(past)
    stale = stale_note(ens)
    t = None
    flies = inp.error_model == "ensemble"
    if flies:
        fix = (f"fetch the members for that time with `driftsheet wind {path.name} --time "
               f"{valid or 'TIME'} --ensemble ecmwf_ifs025`, or set {loc.place('error_model')} to forecast")
        if ens is None or not ens.times:
            raise DriftsheetError(f"{path.name}: {loc.place('error_model')} is ensemble, but the book has no "
                                  f"'{L.ENSEMBLE_SHEET}' sheet; fetch the members with `driftsheet wind {path.name} "
                                  f"--ensemble ecmwf_ifs025`, or set it to forecast")
        if stale:
            raise DriftsheetError(f"{path.name}: the '{L.ENSEMBLE_SHEET}' sheet is stale ({stale}); {fix}")
        if valid is None:
            raise DriftsheetError(f"{path.name}: error_model is ensemble, but the F214 rows are typed (or edited), so "
                                  f"they have no valid time to match the ensemble's members ({_held(ens)}) to; "
                                  f"{fix}")
        if valid not in ens.profiles:
            raise DriftsheetError(f"{path.name}: the F214 rows are valid at {valid}, but the '{L.ENSEMBLE_SHEET}' "
                                  f"sheet holds members for {_held(ens)}, not that hour; {fix}")
        t = valid
    elif ens is not None and valid in ens.profiles and not stale:
        t = valid  # the members of the F214's own hour: the forecast model's deep error
    elif ens is not None and ens.times:
        notes.append(f"the '{L.ENSEMBLE_SHEET}' sheet's members ({_held(ens)}"
                     + (f"; {stale}" if stale else "") + ") are not of the F214's hour"
                     + (f" ({valid})" if valid else " (the rows are typed)") + ", so the advice is compared "
                     "without the ensemble")
    if t is not None:
        try:
            ensemble = Ensemble.from_profiles(str(ens.provenance.get("Model") or "ensemble"), t, ens.profiles[t],
                                              inp.launch_alt_ft)
        except InputError as e:
            if flies:
                raise DriftsheetError(f"{path.name}: the '{L.ENSEMBLE_SHEET}' sheet's members for {t} cannot be "
                                      f"flown: {e}") from None
            notes.append(f"the '{L.ENSEMBLE_SHEET}' sheet's members for {t} cannot be flown ({e}); the advice is "
                         f"compared without the ensemble")
    return source, ensemble, notes


def f214_as_stored(stored: Stored | None, inp: Inputs, room: int) -> tuple[str | None, bool | None]:
    """The book's hour (the first stored) and whether the F214 rows are the ones ``driftsheet
    wind`` wrote for it (compared to a thousandth) into the book's ``room`` rows, above the
    site it wrote them for (a site moved since is :func:`site_note`'s): None where no profile
    is stored for it."""
    if not stored or not stored.times:
        return None, None
    first_time = _hour(stored.provenance.get("Valid time (UTC)"), stored.times[0])
    profile = stored.profiles.get(first_time, [None])[0]
    if profile is None:
        return first_time, None
    alt = stored_site(stored)[2]   # the rows were written above the site of then, every level kept up to its top
    want = f214_rows(profile, inp.launch_alt_ft if alt is None else alt, room, flight_top(stored)).rows
    have = [[r.alt_kft, r.heading_deg, int(r.variable), r.speed_kt] for r in inp.f214_input]
    return first_time, _same_rows(want, have)


def edited_words(hour: str | None) -> str:
    """The F214 rows are not the stored profile of their hour, in words."""
    return f"the F214 rows differ from what the '{L.FORECAST_SHEET}' sheet holds for {hour} (edited by hand?)"


def _held(stored: Stored) -> str:
    """The hours a stored sheet holds, in words."""
    times = [t for t in stored.times if t] or ["no stated time"]
    return times[0] if len(times) == 1 else f"{times[0]} to {times[-1]}"


#: The provenance row that marks an Ensemble Winds sheet as stale.
STALE = "Stale"
#: How that row's value begins: a flag on the sheet, before the reason.
STALE_FLAG = "yes: "


def stale_note(stored: Stored | None) -> str | None:
    """Why a stored ensemble is stale (the F214 rows were fetched again without it), or None:
    the sheet's "Stale" row without its flag ("yes: "), which reads as a flag on the sheet but not
    inside a sentence ("is stale (the F214 rows were fetched again ...)")."""
    if stored is None:
        return None
    why = stored.provenance.get(STALE)
    return str(why).removeprefix(STALE_FLAG) if why else None


def marked_stale(stored: Stored, why: str, title: str) -> Sheet:
    """The stored ensemble's sheet again, with a provenance row that says it is stale, and why."""
    prov = Provenance([item for item in stored.provenance.items if item[0] != STALE] + [(STALE, STALE_FLAG + why)])
    return forecast_sheet(L.ENSEMBLE_SHEET, title, prov, [stored.profiles[t] for t in stored.times])


def _same_rows(a: list[list], b: list[list]) -> bool:
    """Are two sets of F214 rows the same in every column (altitude, heading, the VRB flag,
    speed), to a thousandth?"""
    if len(a) != len(b):
        return False
    return all(len(x) == len(y) and all(abs(float(u) - float(v)) < 1e-3 for u, v in zip(x, y)) for x, y in zip(a, b))
