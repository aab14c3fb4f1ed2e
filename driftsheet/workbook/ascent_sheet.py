"""The Ascent sheet: the ascent's tables as `driftsheet import` stored them (a simulation's data
branch, or a motor file), with where they came from; written, and read back for every run that
flies the ascent (docs/MODEL.md "The ascent's data")."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import DriftsheetError
from ..model.ascent_source import MOTOR, NONE, SIMULATION, AscentSource
from ..model.databranch import AscentTable, FlownConditions
from ..model.motor import Motor
from . import layout as L
from .cells import Cell, Sheet, Table
from .reader import open_book

TITLE = "The ascent's tables (driftsheet import): flown where ascent is yes"
#: The rows above the tables: (key, label). Numbers are kept as numbers.
ABOUT = (("kind", "Kind"), ("file", "File"), ("digest", "SHA-256"), ("source", "Tables from"),
         ("columns", "Columns read"), ("reason", "No tables, because"))
CONDITIONS = (("rod_length_m", "Its rod length (m)"), ("rod_angle_deg", "Its rod angle from vertical (°)"),
              ("rod_direction_deg", "Its rod direction (° true)"), ("wind_ms", "Its average wind (m/s)"),
              ("wind_from_deg", "Its wind from (° true)"), ("launch_alt_m", "Its launch altitude (m AMSL)"),
              ("apogee_m", "Its apogee (m above the site)"), ("east_m", "Its apogee east of the pad (m)"),
              ("north_m", "Its apogee north of the pad (m)"), ("lateral_m", "Its apogee from the pad (m)"),
              ("extensions", "Its simulation extensions"), ("length_m", "Its rocket's length at launch (m)"))
MOTOR_ROWS = (("name", "Motor"), ("maker", "Maker"), ("diameter_mm", "Diameter (mm)"), ("length_mm", "Length (mm)"),
              ("delays", "Delays"), ("propellant_kg", "Propellant (kg)"), ("total_kg", "Motor's total mass (kg)"))
#: The simulation's table: (AscentTable field, header, unit, number format), in the sheet's order.
#: The first seven are what every Ascent sheet holds; the rest came with the body's pitch, and a
#: sheet written before them is read without them.
SIM_COLUMNS = (("time_s", "Time", "s", "0.000"), ("thrust_n", "Thrust", "N", "0.000"),
               ("mass_kg", "Mass", "kg", "0.0000"), ("mach", "Mach", "", "0.000"), ("cd", "Cd", "", "0.000"),
               ("area_m2", "Reference area", "m²", "0.000000"), ("aoa_rad", "Angle of attack", "rad", "0.0000"),
               ("drag_n", "Drag force", "N", "0.000"), ("density_kgm3", "Air density", "kg/m³", "0.0000"),
               ("pressure_pa", "Air pressure", "Pa", "0"), ("temperature_k", "Air temperature", "K", "0.00"),
               ("sound_ms", "Speed of sound", "m/s", "0.0"), ("speed_ms", "Total velocity", "m/s", "0.00"),
               ("vz_ms", "Vertical velocity", "m/s", "0.00"), ("cn", "Normal force coefficient", "", "0.000"),
               ("cp_m", "CP location", "m", "0.0000"), ("cg_m", "CG location", "m", "0.0000"),
               ("inertia_kgm2", "Longitudinal moment of inertia", "kg·m²", "0.0000"),
               ("wind_ms", "Wind velocity", "m/s", "0.00"), ("wind_from_rad", "Wind direction", "rad", "0.000"),
               ("roll_rate", "Roll rate", "rad/s", "0.00"))
SIM_HEADER = tuple(h for _, h, _, _ in SIM_COLUMNS)
MOTOR_HEADER = ("Time", "Thrust")
MOTOR_UNITS = ("s", "N")
EVENT_HEADER = ("Event", "Time")
LABELS = {label: key for key, label in ABOUT + CONDITIONS + MOTOR_ROWS}


def ascent_sheet(src: AscentSource) -> Sheet:
    """The sheet of ``src``: where its tables came from, a simulation's conditions, its table
    (and a simulation's events beside it)."""
    cells = [Cell(1, 1, TITLE, style="title")]
    rows: list[tuple[str, object]] = [("Kind", src.kind), ("File", src.origin), ("SHA-256", src.digest)]
    if src.kind == SIMULATION:
        t = src.table
        rows += [("Tables from", t.source), ("Columns read", ", ".join(t.columns))]
        c = src.conditions
        rows += [(label, getattr(c, key)) for key, label in CONDITIONS if getattr(c, key) is not None]
        table = Table(0, 1, list(SIM_HEADER), [u for _, _, u, _ in SIM_COLUMNS],
                      [getattr(t, f) if getattr(t, f) is not None else np.full(t.time_s.size, np.nan)
                       for f, _, _, _ in SIM_COLUMNS], [fmt for _, _, _, fmt in SIM_COLUMNS])
    elif src.kind == NONE:
        rows.append(("No tables, because", src.reason))
        table = None
    else:
        m = src.motor
        rows += [(label, getattr(m, key)) for key, label in MOTOR_ROWS]
        table = Table(0, 1, list(MOTOR_HEADER), list(MOTOR_UNITS), [m.time_s, m.thrust_n], ["0.000", "0.000"])
    for i, (label, value) in enumerate(rows, start=2):
        cells += [Cell(i, 1, label, style="label"),
                  Cell(i, 2, value, "General" if isinstance(value, (int, float)) else "@")]
    top = len(rows) + 3
    tables = []
    if table is not None:
        table.row = top
        tables.append(table)
    if src.kind == SIMULATION:
        ev = src.table.events
        tables.append(Table(top, len(SIM_HEADER) + 2, list(EVENT_HEADER), ["", "s"],
                            [np.array([k for k, _ in ev], dtype=object), np.array([t for _, t in ev])],
                            ["@", "0.000"]))
    return Sheet(L.ASCENT_SHEET, cells, tables, widths={1: 30, 2: 14}, freeze_rows=0,
                 print_setup=L.PrintSetup(False, 1, 0))


def _nan(v):
    return float(v) if isinstance(v, (int, float)) else math.nan


def read_ascent(path: Path, data: bytes, owned: set[str]) -> AscentSource | None:
    """The Ascent sheet's tables, or None where the book has no Ascent sheet of driftsheet's."""
    if L.ASCENT_SHEET not in owned:
        return None
    wb = open_book(path, data)
    try:
        if L.ASCENT_SHEET not in wb.sheetnames:
            return None
        rows = [tuple(r) + (None,) * 40 for r in wb[L.ASCENT_SHEET].iter_rows()]
    finally:
        wb.close()
    about: dict = {}
    head = None
    for i, row in enumerate(rows):
        if tuple(row[:2]) == ("Time", "Thrust"):
            head = i
            break
        if isinstance(row[0], str) and row[0] in LABELS:
            about[LABELS[row[0]]] = row[1]
    kind = about.get("kind")
    if kind == NONE:
        return AscentSource(NONE, str(about.get("file") or ""), str(about.get("digest") or ""),
                            reason=str(about.get("reason") or ""))
    if head is None or kind not in (SIMULATION, MOTOR):
        raise DriftsheetError(f"{path.name}: the sheet '{L.ASCENT_SHEET}' has no table of the ascent (a header "
                              f"'Time', 'Thrust' and a Kind of {SIMULATION} or {MOTOR}); run driftsheet import again")
    body = [r for r in rows[head + 2:] if isinstance(r[0], (int, float))]
    if len(body) < 2:
        raise DriftsheetError(f"{path.name}: the sheet '{L.ASCENT_SHEET}' holds fewer than two rows of the ascent's "
                              f"table; run driftsheet import again")
    col = lambda j: np.array([_nan(r[j]) for r in body])
    origin, digest = str(about.get("file") or ""), str(about.get("digest") or "")
    if kind == MOTOR:
        m = Motor(str(about.get("name")), _nan(about.get("diameter_mm")), _nan(about.get("length_mm")),
                  str(about.get("delays")), _nan(about.get("propellant_kg")), _nan(about.get("total_kg")),
                  str(about.get("maker")), col(0), col(1))
        return AscentSource(MOTOR, origin, digest, motor=m)
    header: dict[str, int] = {}
    for j, h in enumerate(rows[head]):   # the first of each name: the events' own 'Time' comes after
        if isinstance(h, str):
            header.setdefault(h, j)
    if "Event" not in header:
        raise DriftsheetError(f"{path.name}: the sheet '{L.ASCENT_SHEET}' has no table of the simulation's events (a "
                              f"header 'Event', 'Time' beside its table); run driftsheet import again")
    ev = header["Event"]
    events = [(str(r[ev]), float(r[ev + 1])) for r in rows[head + 2:]
              if isinstance(r[ev], str) and isinstance(r[ev + 1], (int, float))]
    fields = {}
    for f, h, _, _ in SIM_COLUMNS:   # a sheet of an older import holds the first seven
        x = col(header[h]) if h in header and header[h] < ev else None
        fields[f] = None if x is None or np.all(np.isnan(x)) else x
    missing = [h for f, h, _, _ in SIM_COLUMNS[:6] if fields[f] is None]
    if missing:
        raise DriftsheetError(f"{path.name}: the sheet '{L.ASCENT_SHEET}' has no numbers in its column(s) "
                              + ", ".join(repr(m) for m in missing) + "; run driftsheet import again")
    table = AscentTable(**fields, events=tuple(events), source=str(about.get("source") or origin),
                        columns=tuple(str(about.get("columns") or "").split(", ")))
    num = lambda k: None if about.get(k) is None else float(about[k])
    cond = FlownConditions(num("rod_length_m"), num("rod_angle_deg"), num("rod_direction_deg"), num("wind_ms"),
                           num("wind_from_deg"), num("launch_alt_m") or 0.0, num("apogee_m"), num("east_m"),
                           num("north_m"), num("lateral_m"), extensions=int(num("extensions") or 0),
                           length_m=num("length_m"))
    return AscentSource(SIMULATION, origin, digest, table=table, conditions=cond)
