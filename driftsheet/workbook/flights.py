"""The flights workbook for calibration: read recorded flights, write the fitted values.

"Flights" holds one row per flight. Row 1 has labels, row 2 the input keys (the same words
as the defined names and JSON keys), so columns may be reordered. Its columns are the
flight's descent and rocket inputs and its observed landing, as metres east/north of the
pad or as latitude/longitude; columns of the forecast error's setting
(:data:`~driftsheet.workbook.layout.FLIGHT_OPTIONAL_KEYS`) may be added, and are read where present.
"Flight F214" holds the F214 rows of every flight, keyed by the flight's name. ``driftsheet new --flights`` writes the layout.
"""
from __future__ import annotations

import math
from pathlib import Path

from ..errors import DriftsheetError, InputError, cell_place
from ..model.calibrate import Flight, FitResult
from ..model.geo import to_east_north
from ..model.inputs import SPEC_BY_KEY, Inputs
from ..model.parsing import to_number
from ..model.wording import sentence
from . import layout as L
from ..xlsx import a1
from ..xlsx.package import Package
from .cells import Cell, Sheet
from .flown import flights_flown
from .safe_io import read_workbook_bytes, save_atomic
from .stale import mark_changed_flights
from .template import book_with_sheets, package_bytes
from .writer import stamp_copy, write_owned_sheets
from .reader import open_book

READ_ME = ("One row per recorded flight on 'Flights', from row 3: its inputs and where it landed (east/north "
           "metres of the pad, or latitude/longitude with the launch site's).",
           "Its F214 rows on 'Flight F214', one row per level, with the flight's name in the first column.",
           "Then run:  driftsheet calibrate flights.xlsx   (the forecast model's sigmas; --model paper for the "
           "paper's k_random and k_variability; add --fit-correlation to fit the correlation length too: L, or "
           "lambda with --model paper).",
           "The fitted values (the forecast model's sigma_deep_ms and sigma_local_ms, or with --model paper "
           "k_random, k_variability and correlation_ft) are written to a 'Calibration' sheet, each with the input "
           "area of the book it goes into.")


def flight_columns() -> list[tuple[str, str, str]]:
    """(key, label, unit) of every column of the Flights sheet."""
    return [("flight", "Flight", "name")] + [(k, SPEC_BY_KEY[k].label, SPEC_BY_KEY[k].unit)
                                             for k in L.FLIGHT_INPUT_KEYS] + list(L.FLIGHT_OBSERVED)


def _keyed_sheet(name: str, columns, rows: list[list], width: float) -> Sheet:
    cells = []
    # a unit with a note of its own, '° (east +)', goes in as '(°, east +)': never brackets in brackets
    heads = [f"{label} ({unit.replace(' (', ', ').rstrip(')') if '(' in unit else unit})" if unit else label
             for _, label, unit in columns]
    for j, ((key, _, _), head) in enumerate(zip(columns, heads), start=1):
        cells += [Cell(1, j, head, style="header", wrap=1), Cell(2, j, key, style="unit")]
    for i, row in enumerate(rows):
        for j, v in enumerate(row, start=1):
            if v is not None:
                cells.append(Cell(L.FLIGHT_FIRST_ROW + i, j, v, style="label"))
    # a row a flight and a column an input: at full size across as many pages as the columns
    # take (fitted to one page wide, 35 columns printed at 2.6 pt), the flight's name and the
    # headers on each
    # each column as wide as its key (which cannot wrap), its heading wrapped over it
    return Sheet(name, cells, widths={j: max(width, len(key) + 2) for j, (key, _, _) in enumerate(columns, start=1)},
                 print_setup=L.PrintSetup(True, 0, 0, None, "1:2", title_cols="A:A"))


def flights_package(flights: list[dict] = (), levels: list[list] = ()) -> Package:
    """A flights workbook: ``flights`` (dicts by column key) on 'Flights', their F214
    ``levels`` (rows of flight, alt, heading, variable, speed) on 'Flight F214'."""
    columns = flight_columns()
    rows = [[f.get(k) for k, *_ in columns] for f in flights]
    read_me = Sheet("Read me", [Cell(i, 1, t, style="note") for i, t in enumerate(READ_ME, start=1)], freeze_rows=0,
                    print_setup=L.PrintSetup(True, 1, 1))
    return book_with_sheets([_keyed_sheet(L.FLIGHTS_SHEET, columns, rows, 14),
                             _keyed_sheet(L.FLIGHT_F214_SHEET, L.FLIGHT_F214_COLUMNS, list(levels), 12), read_me], {})


def flights_template_bytes(flights: list[dict] = (), levels: list[list] = ()) -> bytes:
    return package_bytes(flights_package(flights, levels))


def _rows(ws) -> tuple[list[str], list[tuple[int, list]]]:
    head = list(ws.iter_rows(min_row=2, max_row=2))
    keys = [v.strip() if isinstance(v, str) else v for v in (head[0] if head else ())]
    rows = []
    for r, row in enumerate(ws.iter_rows(min_row=L.FLIGHT_FIRST_ROW), start=L.FLIGHT_FIRST_ROW):
        if any(v is not None and str(v).strip() != "" for v in row):
            rows.append((r, list(row)))
    return keys, rows


def read_flights(path: Path) -> list[Flight]:
    """Flights of a flights workbook (.xlsx) or JSON file."""
    path = Path(path)
    if path.suffix.lower() == ".json":
        return flights_from_json(path)
    wb = open_book(path, read_workbook_bytes(path, f"make a flights workbook with `driftsheet new --flights "
                                                   f"{path.name}`, or read recorded tracks into one with "
                                                   f"`driftsheet flight TRACK.csv -o {path.name}`"))
    try:
        for sheet in (L.FLIGHTS_SHEET, L.FLIGHT_F214_SHEET):
            if sheet not in wb.sheetnames:
                raise DriftsheetError(f"{path.name}: has no sheet '{sheet}'. Run `driftsheet new --flights "
                                      f"flights.xlsx` for the layout")
        keys, rows = _rows(wb[L.FLIGHTS_SHEET])
        fkeys, frows = _rows(wb[L.FLIGHT_F214_SHEET])
    finally:
        wb.close()
    need = [k for k, *_ in L.FLIGHT_F214_COLUMNS]
    if fkeys[:len(need)] != need:
        raise DriftsheetError(f"{path.name}: sheet '{L.FLIGHT_F214_SHEET}' row 2 must hold the keys {', '.join(need)}")
    f214: dict[str, list[tuple[int, list]]] = {}
    for r, row in frows:
        f214.setdefault(str(row[0]).strip(), []).append((r, row[1:5]))
    flights = []
    for r, row in rows:
        rec = {k: v for k, v in zip(keys, row) if isinstance(k, str)}
        name = str(rec.get("flight") or f"row {r}").strip()
        def where(key: str, r: int = r, name: str = name) -> str:
            if key in keys:
                return f"{path.name}: {cell_place(L.FLIGHTS_SHEET, a1.ref(r, keys.index(key) + 1), f'flight {name!r}, {key}')}"
            return (f"{path.name}: flight '{name}', {key} (sheet '{L.FLIGHTS_SHEET}' has no column headed '{key}' "
                    f"in row 2)")
        levels = f214.get(name)
        if not levels:
            raise DriftsheetError(f"{where('flight')}: has no rows on sheet '{L.FLIGHT_F214_SHEET}'; expected its "
                                  f"F214 levels with '{name}' in the first column")
        d = {k: rec.get(k) for k in L.FLIGHT_INPUT_KEYS + L.FLIGHT_OPTIONAL_KEYS if k in rec}
        d["f214_input"] = [v for _, v in levels]
        try:
            flights.append(_flight(name, d, rec))
        except InputError as e:
            if e.key == "f214_input" and e.row is not None:
                fr = levels[e.row][0] if e.row < len(levels) else levels[-1][0]
                place = f"{path.name}: {cell_place(L.FLIGHT_F214_SHEET, a1.ref(fr, 2 + (e.col or 0)), f'flight {name!r}')}"
            else:
                place = where(e.key)
            raise DriftsheetError(f"{place}: {e.problem}" + (f"; expected {e.expected}" if e.expected else "")) from None
    if not flights:
        raise DriftsheetError(f"{path.name}: sheet '{L.FLIGHTS_SHEET}' has no flights from row {L.FLIGHT_FIRST_ROW}; "
                              f"expected one row per flight there (the columns named in row 1), its F214 rows on "
                              f"'{L.FLIGHT_F214_SHEET}', or the flights read from recorded tracks with "
                              f"`driftsheet flight TRACK... -o FLIGHTS.xlsx`")
    return flights


def _flight(name: str, d: dict, observed: dict) -> Flight:
    inp = Inputs.from_dict(d)  # optional inputs take their defaults; a missing required one is named
    e, n = observed.get("landed_east_m"), observed.get("landed_north_m")
    lat, lon = observed.get("landed_lat_deg"), observed.get("landed_lon_deg")
    if e not in (None, "") and n not in (None, ""):
        e = to_number("landed_east_m", e, "metres east of the pad")
        n = to_number("landed_north_m", n, "metres north of the pad")
    elif lat not in (None, "") and lon not in (None, ""):
        if not inp.has_site:
            raise InputError("launch_lat_deg", "is blank but the landing is given as latitude/longitude",
                             "the launch site's latitude and longitude")
        ee, nn = to_east_north(inp.launch_lat_deg, inp.launch_lon_deg, float(lat), float(lon))
        e, n = float(ee[0]), float(nn[0])
    else:
        raise InputError("landed_east_m", "is blank (no observed landing)",
                         "east and north metres of the pad, or latitude and longitude")
    return Flight(name, inp, float(e), float(n))


#: The largest JSON file of flights driftsheet reads (a flight is a few hundred bytes).
MAX_FLIGHTS_JSON = 64 * 1024 * 1024


def flights_from_json(path: Path) -> list[Flight]:
    from ..input_files import read_json
    d = read_json(path, 'a JSON file of flights ({"flights": [...]})', MAX_FLIGHTS_JSON)
    out = []
    for i, rec in enumerate(d.get("flights", []) if isinstance(d, dict) else []):
        if not isinstance(rec, dict):
            raise DriftsheetError(f"{path.name}: flight {i + 1} is {type(rec).__name__} {_short(rec)}; expected an "
                                  f"object of input keys and the landing, as {{\"flight\": \"F1\", \"apogee_ft\": "
                                  f"3000, \"landed_east_m\": 120, ...}}")
        name = str(rec.get("flight", f"flight {i + 1}"))
        inputs = {k: v for k, v in rec.items() if k not in ("flight",) and not k.startswith("landed_")}
        try:
            out.append(_flight(name, inputs, rec))
        except InputError as e:
            raise DriftsheetError(f"{path.name}: flight '{name}': {e}") from None
    if not out:
        raise DriftsheetError(f"{path.name}: expected {{\"flights\": [...]}} with at least one flight")
    return out


def _short(value, limit: int = 40) -> str:
    """A value quoted for a message, cut to ``limit`` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def typed(value) -> str:
    """A value as a user types it into an input cell: 2000, not 2000.0 nor 2,000."""
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return str(value)


def where_to_type(tuning: dict) -> list[tuple[str, list[tuple[str, object]]]]:
    """The fitted inputs grouped by the input area of the book that holds them (Error model,
    Model tuning), in the areas' order on the sheet."""
    order = {a.title: i for i, a in enumerate(L.INPUT_AREAS)}
    groups: dict[str, list] = {}
    for key, value in tuning.items():
        groups.setdefault(L.AREA_OF_KEY[key].title, []).append((key, value))
    return sorted(groups.items(), key=lambda g: order[g[0]])


def calibration_sheet(res: FitResult) -> Sheet:
    """The 'Calibration' sheet: the values to type into the book (with the area of each),
    then the per-flight fit."""
    if res.recommended is not None:
        return _judged_calibration_sheet(res)
    areas = " and ".join(f"'{title}'" for title, _ in where_to_type(res.model_tuning()))
    cells = [Cell(1, 1, f"Calibration: type these values into the book's {areas} area"
                        f"{'s' if ' and ' in areas else ''} (column 'Area')", style="title")]
    for j, h in enumerate(("Input", "Label", "Value", "± standard error", "95 % low", "95 % high", "How", "Area"),
                          start=1):
        cells.append(Cell(2, j, h, style="header"))
    r = 3
    tuning = res.model_tuning()
    for key in [*res.fixed, *res.estimates]:
        value = tuning.get(key, "not determined: keep the book's")
        fitted = key in res.estimates
        se = res.standard_errors.get(key)
        row = [key, SPEC_BY_KEY[key].label, value, se if se is None or math.isfinite(se) else "not determined",
               *(res.intervals.get(key) or (None, None)), "fitted" if fitted else "fixed", L.AREA_OF_KEY[key].title]
        cells += [Cell(r, j, v, "0.000" if isinstance(v, float) else "General", "label")
                  for j, v in enumerate(row, start=1) if v is not None]
        r += 1
    for note in res.notes:
        cells.append(Cell(r, 1, note, style="warning"))
        r += 1
    r += 1
    cells.append(Cell(r, 1, "Goodness of fit per flight: each landing distribution the Gaussian with the model's exact "
                            f"mean and covariance. {sentence(FIT_COLUMNS)}", style="title"))
    r += 1
    heads = ("Flight", "Observed east m", "Observed north m", "Predicted east m", "Predicted north m", "Miss m",
             "σ m (RMS)", "z", "P")
    cells += [Cell(r, j, h, style="header") for j, h in enumerate(heads, start=1)]
    for f in res.flights:
        r += 1
        for j, k in enumerate(("flight", "observed_east_m", "observed_north_m", "predicted_east_m",
                               "predicted_north_m", "miss_m", "sd_m", "z", "p_value"), start=1):
            cells.append(Cell(r, j, f[k], "0.000" if k in ("z", "p_value") else "0.0", "label"))
    # the Label column as wide as its longest label (the advice rule's is 40 characters)
    widths = {j: 16 for j in range(1, 10)}
    widths[2] = max([16] + [len(SPEC_BY_KEY[k].label) + 2 for k in [*res.fixed, *res.estimates]])
    return Sheet(L.CALIBRATION_SHEET, cells, widths=widths, freeze_rows=0,
                 print_setup=L.PrintSetup(True, 1, 0))


def _judged_calibration_sheet(res: FitResult) -> Sheet:
    """The Calibration sheet of a fit judged out of sample: the complete setting to type where
    it predicts better than the current one (else the current one, kept), each fitted value's
    profile interval, the ridge, the log scores and the scale's range, then the per-flight fit."""
    head = (f"Calibration: type this complete setting into the book's '{L.AREA_OF_KEY['sigma_deep_ms'].title}' area "
            "(column 'To type')" if res.recommended else
            "Calibration: keep the book's setting (the fit predicts these flights no better out of sample)")
    cells = [Cell(1, 1, head, style="title")]
    for j, h in enumerate(("Input", "Label", "Fitted", "95 % low", "95 % high", "To type", "How", "Area"), start=1):
        cells.append(Cell(2, j, h, style="header"))
    r = 3
    shown = res.setting if res.recommended else res.current
    for key in shown:
        fitted = key in res.estimates
        v = res.estimates.get(key, res.fixed.get(key))
        lo, hi = res.intervals.get(key, (None, None))
        bound = res.at_bound.get(key, (False, False))
        row = [key, SPEC_BY_KEY[key].label, value_text(key, v) if v is not None else None,
               None if lo is None else value_text(key, lo) + (" (bound)" if bound[0] else ""),
               None if hi is None else value_text(key, hi) + (" (bound)" if bound[1] else ""),
               shown[key], "fitted" if fitted else "held", L.AREA_OF_KEY[key].title]
        cells += [Cell(r, j, v, "General", "label") for j, v in enumerate(row, start=1) if v is not None]
        r += 1
    sc = res.scores
    for label, value in (("Log score out of sample (leave one flight out), the fit", sc["cross_validated"]),
                         ("Log score of the current setting on the same flights", sc["current"])):
        cells += [Cell(r, 1, label, style="label"), Cell(r, 3, value, "0.0", "label")]
        r += 1
    if res.scale_range:
        cells += [Cell(r, 1, "The error's scale the flights allow (95 %), × both σ of the setting advised",
                       style="label"), Cell(r, 4, res.scale_range[0], "0.00", "label"),
                  Cell(r, 5, res.scale_range[1], "0.00", "label")]
        r += 1
    rd = res.ridge
    if rd:
        r += 1
        cells.append(Cell(r, 1, f"The ridge: σ_total = √(σ_deep² + σ_local²) 95 % {rd['sigma_total_ms'][0]:.2f} to "
                                f"{rd['sigma_total_ms'][1]:.2f} m/s; deep share 95 % {share_text(rd['deep_share'][0])} to "
                                f"{share_text(rd['deep_share'][1])}", style="title"))
        r += 1
        cells += [Cell(r, j, h, style="header") for j, h in
                  enumerate(("Deep share", "σ_deep m/s", "σ_local m/s", "Below the maximum (≤ 1.92 allowed)"), start=1)]
        for c in rd["combinations"]:
            r += 1
            cells += [Cell(r, j, v, f, "label") for j, (v, f) in enumerate(
                ((c["deep_share"], "0%"), (c["sigma_deep_ms"], "0.00"), (c["sigma_local_ms"], "0.00"),
                 (max(c["delta_nll"], 0.0), "0.00")), start=1)]
    r += 1
    for note in res.notes:
        cells.append(Cell(r, 1, note, style="warning"))
        r += 1
    r += 1
    cells.append(Cell(r, 1, f"Goodness of fit per flight under the fit. {sentence(FIT_COLUMNS_TAILS)}", style="title"))
    r += 1
    heads = ("Flight", "Observed east m", "Observed north m", "Predicted east m", "Predicted north m", "Miss m",
             "σ m (RMS)", "z", "P")
    cells += [Cell(r, j, h, style="header") for j, h in enumerate(heads, start=1)]
    for f in res.flights:
        r += 1
        for j, k in enumerate(("flight", "observed_east_m", "observed_north_m", "predicted_east_m",
                               "predicted_north_m", "miss_m", "sd_m", "z", "p_value"), start=1):
            cells.append(Cell(r, j, f[k], "0.000" if k in ("z", "p_value") else "0.0", "label"))
    widths = {j: 16 for j in range(1, 10)}
    widths[2] = max([16] + [len(SPEC_BY_KEY[k].label) + 2 for k in shown])
    return Sheet(L.CALIBRATION_SHEET, cells, widths=widths, freeze_rows=0, print_setup=L.PrintSetup(True, 1, 0))


def share_text(f: float) -> str:
    """A deep share as a per cent, '36 %'."""
    return f"{100 * f:.0f} %"


def save_calibration(res: FitResult, source: Path | None, target: Path, flights: list[Flight],
                     origin: Path | None = None) -> list[str]:
    """The Calibration sheet into the flights book (:func:`save_flights_sheet`)."""
    return save_flights_sheet(calibration_sheet(res), source, target, flights, origin)


def save_flights_sheet(sheet: Sheet, source: Path | None, target: Path, flights: list[Flight],
                       origin: Path | None = None) -> list[str]:
    """Write one of driftsheet's sheets of a flights book (Calibration, Verification) into a
    copy of the flights workbook ``source`` (or a fresh flights layout when the flights came
    from JSON), saved atomically to ``target``: only that sheet (and what it needs) changes.
    It records the ``flights`` it was made from, and the book's other such sheet, of other
    flights, is marked stale; returns the notes that say so. A copy (-o) records the flights
    file it was written from, ``origin``."""
    pkg = Package.from_bytes(read_workbook_bytes(source)) if source else flights_package()
    flown = flights_flown(flights)
    notes = write_owned_sheets(pkg, [sheet], (source or target).name, flown={sheet.name: flown})
    notes += mark_changed_flights(pkg, flown, sheet.name)
    if origin is not None:
        stamp_copy(pkg, origin)
    save_atomic(pkg.write, target)
    return notes


#: What the per-flight columns of a fit are, in the console and on the Calibration sheet.
FIT_COLUMNS = ("σ m: the RMS of the fitted Gaussian's two axes; z: the observed landing's Mahalanobis distance from "
               "it; P = exp(−z²/2): the share of landings it puts farther out")


def value_text(key: str, value) -> str:
    """A fitted or fixed value as the summary prints it: ν infinite is 'gaussian'."""
    if isinstance(value, str):
        return value
    if key == "tail_dof" and (not math.isfinite(value) or value > 1000):
        return "gaussian"
    return f"{value:,.3f}" if key != "local_length_ft" else f"{value:,.0f}"


#: The per-flight columns of a fit with tails.
FIT_COLUMNS_TAILS = ("σ m: the RMS per component of the fitted distribution; z: the observed landing's Mahalanobis "
                     "distance from it; P: the share of landings it puts farther out (exp(−z²/2) for Gaussian tails)")


