"""Build the driftsheet template workbook from the layout declaration.

The "Input & Output" sheet mirrors the paper's Figures 7-11: F214 Input, Descent Input,
Rocket Data, Prog Data, Atmospheric Density Model, plus Model tuning and the Results +/-3
sigma area. Every input cell carries a defined name equal to its key, its unit beside it,
the paper's default, data validation and the yellow input style.
"""
from __future__ import annotations

import datetime as _dt
import io
import zipfile
from pathlib import Path

from openpyxl import Workbook
from openpyxl.worksheet.datavalidation import DataValidation

from . import __version__
from . import layout as L
from .inputs import PAPER_F214, Spec, paper_example
from .report import blank_results
from .xlsx import _set_name, style_cell

FIXED_TIME = _dt.datetime(2026, 1, 1, 0, 0, 0)
INSTRUCTIONS = ("Type your values into the yellow cells (F214 rows from the Met Office forecast; blank rows "
                "are ignored), then run:  driftsheet book.xlsx   — or press 'Press to Run' in the .xlsm. "
                "Results, plots and every landing are written back into this workbook.")


def _validation(spec: Spec, cell: str) -> DataValidation | None:
    """Excel data validation for one input cell, from its rule."""
    kw = dict(showErrorMessage=True, errorTitle=spec.label, allow_blank=not spec.required)
    if spec.rule == "pos":
        return DataValidation(type="decimal", operator="greaterThan", formula1="0",
                              error=f"{spec.label}: a number greater than 0 ({spec.unit})", **kw)
    if spec.rule == "nonneg":
        return DataValidation(type="decimal", operator="greaterThanOrEqual", formula1="0",
                              error=f"{spec.label}: a number, 0 or more ({spec.unit})", **kw)
    if spec.rule == "count":
        return DataValidation(type="whole", operator="greaterThanOrEqual", formula1="1",
                              error="Number of points: a whole number, 1 or more", **kw)
    if spec.rule == "seed":
        return DataValidation(type="whole", operator="greaterThanOrEqual", formula1="0",
                              error="Seed: a whole number 0 or more, or blank for a new one", **kw)
    if spec.rule == "halfwidth":
        return DataValidation(type="decimal", operator="greaterThan", formula1="0",
                              error="Plot half-width: metres greater than 0, or blank to fit", **kw)
    if spec.rule == "correlation":
        return DataValidation(type="custom", formula1=f'OR(LOWER({cell})="profile",AND(ISNUMBER({cell}),{cell}>=0))',
                              error="Wind error correlation: 0 (the paper), a length in ft, or profile", **kw)
    if spec.rule == "finite":
        return DataValidation(type="decimal", operator="between", formula1="-1E+12", formula2="1E+12",
                              error=f"{spec.label}: a number ({spec.unit})", **kw)
    return None


def _table_validations(area: L.TableArea, col) -> list[DataValidation]:
    first = L.rc(area.data_range().split(":")[0])[0]
    kw = dict(allow_blank=True, showErrorMessage=True)
    if area.key == "f214":
        h = f"{col(1)}{first}"
        return [
            DataValidation(type="decimal", operator="greaterThanOrEqual", formula1="0",
                           error="Altitude in thousands of ft AMSL, 0 or more", **kw),
            DataValidation(type="custom", formula1=f'OR(UPPER({h})="VRB",AND(ISNUMBER({h}),{h}>=0,{h}<=360))',
                           error="Heading the wind blows FROM: 0 to 360 degrees true, or VRB", **kw),
            DataValidation(type="list", formula1='"0,1"', error="Variable: 1 for VRB (variable), else 0", **kw),
            DataValidation(type="decimal", operator="greaterThanOrEqual", formula1="0",
                           error="Speed in knots, 0 or more", **kw)]
    return [DataValidation(type="decimal", operator="between", formula1="-1E+7", formula2="1E+7",
                           error="East/north in metres from the pad", **kw) for _ in range(2)] + [
        DataValidation(type="decimal", operator="between", formula1="-90", formula2="90",
                       error="Latitude in degrees, -90 to 90", **kw),
        DataValidation(type="decimal", operator="between", formula1="-180", formula2="180",
                       error="Longitude in degrees east, -180 to 180", **kw)]


def _table_area(wb: Workbook, ws, area: L.TableArea, defaults) -> None:
    ar, ac = L.rc(area.anchor)
    style_cell(ws.cell(ar, ac, area.title), "title")
    for j, (head, unit) in enumerate(zip(area.columns, area.units)):
        style_cell(ws.cell(ar + 1, ac + j, head), "header")
        style_cell(ws.cell(ar + 2, ac + j, unit), "unit")
    first = ar + 3
    for i in range(area.rows):
        row = defaults[i] if i < len(defaults) else (None,) * len(area.columns)
        for j, v in enumerate(row):
            style_cell(ws.cell(first + i, ac + j, v), "input", "General")
    col = lambda j: L.ref(1, ac + j)[:-1]
    for j, dv in enumerate(_table_validations(area, col)):
        ws.add_data_validation(dv)
        dv.add(f"{col(j)}{first}:{col(j)}{first + area.rows - 1}")
    _set_name(wb, area.key, L.MAIN_SHEET, first, ac)
    wb.defined_names[area.key].attr_text = L.qualified(L.MAIN_SHEET, area.data_range())


def build_template() -> Workbook:
    """A new driftsheet workbook holding the paper's example values."""
    wb = Workbook()
    ws = wb.active
    ws.title = L.MAIN_SHEET
    defaults = paper_example()
    r, c = L.rc(L.TITLE_CELL)
    style_cell(ws.cell(r, c, f"driftsheet {__version__} — where a high-power rocket lands after apogee"), "title")
    style_cell(ws.cell(r + 1, c, INSTRUCTIONS), "note")

    # table areas: the F214 rows and the range polygon
    for area in L.TABLE_AREAS.values():
        _table_area(wb, ws, area, PAPER_F214 if area.key == "f214" else ())

    # single-value areas
    for area in L.INPUT_AREAS:
        ar, ac = L.rc(area.anchor)
        style_cell(ws.cell(ar, ac, area.title), "title")
        for i, spec in enumerate(area.specs()):
            r = ar + 1 + i
            style_cell(ws.cell(r, ac, spec.label), "label")
            value = defaults.get(spec.key)
            style_cell(ws.cell(r, ac + 1, value), "input", "General")
            style_cell(ws.cell(r, ac + 2, spec.unit), "unit")
            if spec.note:
                style_cell(ws.cell(r, ac + 3, spec.note), "note")
            cell = L.ref(r, ac + 1)
            dv = _validation(spec, cell)
            if dv is not None:
                ws.add_data_validation(dv)
                dv.add(cell)
            _set_name(wb, spec.key, L.MAIN_SHEET, r, ac + 1)

    # Results area, blank until the first run
    cells, names = blank_results()
    for cl in cells:
        style_cell(ws.cell(cl.row, cl.col, cl.value), cl.style)
    for name, (sheet, r, c) in names.items():
        _set_name(wb, name, sheet, r, c)

    widths = {"A": 2, "B": 30, "C": 11, "D": 17, "E": 10, "F": 2, "G": 2, "H": 34, "O": 9}
    for k, w in widths.items():
        ws.column_dimensions[k].width = w
    for k in "IJKLMN":
        ws.column_dimensions[k].width = 11
    ws.freeze_panes = "A3"
    wb.properties.creator = "driftsheet"
    wb.properties.created = wb.properties.modified = FIXED_TIME
    return wb


def normalized_bytes(wb: Workbook) -> bytes:
    """The workbook as .xlsx bytes with fixed zip timestamps, so a template is reproducible."""
    raw = io.BytesIO()
    wb.save(raw)
    out = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(raw.getvalue())) as zin, \
            zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename == "docProps/core.xml":  # openpyxl stamps the save time here
                import re
                data = re.sub(rb"<dcterms:modified([^>]*)>[^<]*</dcterms:modified>",
                              rb"<dcterms:modified\1>2026-01-01T00:00:00Z</dcterms:modified>", data)
            zi = zipfile.ZipInfo(info.filename, date_time=(2026, 1, 1, 0, 0, 0))
            zi.compress_type = zipfile.ZIP_DEFLATED
            zi.external_attr = 0o644 << 16
            zout.writestr(zi, data)
    return out.getvalue()


def template_bytes() -> bytes:
    return normalized_bytes(build_template())


def committed_template_path(suffix: str = ".xlsx") -> Path:
    return Path(__file__).resolve().parent.parent / "templates" / f"driftsheet-template{suffix}"
