"""Build the driftsheet template workbook from the layout declaration.

The "Input & Output" sheet mirrors the paper's Figures 7-11: F214 Input, Descent Input,
Rocket Data, Prog Data, Atmospheric Density Model, plus Model tuning and the Results +/-3
sigma area. Every input cell carries a defined name equal to its key, its unit beside it,
the paper's default, the data validation of its rule and the yellow input style.

The package is written by driftsheet's own XML writer, not by openpyxl, so its bytes do not
depend on which optional libraries are installed, and every part is the same on every build.
"""
from __future__ import annotations

import io
from typing import Any

from .. import __version__
from ..model.inputs import LEGACY_KEYS, SPEC_BY_KEY, Inputs, paper_example
from . import layout as L
from ..xlsx import a1
from ..xlsx.names import check_defined_names
from ..xlsx.package import DefinedName, Package, new_package
from ..xlsx.styles import BASE_STYLESHEET
from .cells import Cell, Sheet
from .input_cells import area_cells, table_cells, table_rows
from .plan import WritePlan, blank_results
from ..xlsx.sheetxml import cell_xml
from .writer import StylesPart, patch_sheet, print_names, write_plan, write_sheet

INSTRUCTIONS = (f"Type into the yellow cells (blank F214 rows are ignored; the range's polygons are on "
                f"'{L.RANGE_SHEET}', the model's tuning on '{L.TUNING_SHEET}'), then run:  driftsheet book.xlsx   — or "
                f"press 'Press to Run' in the .xlsm. The results come back into this workbook.")
#: Column widths (characters) of the main sheet (the layout's).
MAIN_WIDTHS = L.MAIN_WIDTHS
#: The other input sheets': the main sheet's input columns, and on Model tuning a notes column
#: wide enough that each note prints whole.
INPUT_WIDTHS = {L.RANGE_SHEET: {1: 1, 2: 29, 3: 11, 4: 17, 5: 12},
                L.TUNING_SHEET: {1: 1, 2: 34, 3: 11, 4: 26, 5: 70}}


#: The first line of each input sheet besides the main one, after driftsheet's name.
SHEET_TITLES = {L.RANGE_SHEET: f"the range's polygons, where a radius on '{L.MAIN_SHEET}' will not do",
                L.TUNING_SHEET: 'tuning and error model (sources: docs/MODEL.md "Randomness and variability" and '
                                '"The forecast error model")'}


def input_sheet(name: str, defaults: dict[str, Any]) -> tuple[Sheet, dict[str, str]]:
    """The input sheet ``name`` (one of :data:`~driftsheet.workbook.layout.INPUT_SHEETS`)
    with ``defaults`` in its input cells, and the defined names of its inputs (name -> cell
    or range). The main sheet has the book's title and how to run it above its areas."""
    r, c = a1.rc(L.TITLE_CELL)
    title = f"driftsheet {__version__} — "
    cells = ([Cell(r, c, title + "where a high-power rocket lands after apogee", style="title"),
              Cell(r + 1, c, INSTRUCTIONS, style="note")] if name == L.MAIN_SHEET else
             [Cell(r, c, title + SHEET_TITLES[name], style="title")])
    validations: list = []
    names: dict[str, str] = {}
    for area in L.AREAS_OF_SHEET[name]:
        table = isinstance(area, L.TableArea)
        more, checks = table_cells(area, defaults) if table else area_cells(area, defaults)
        cells += more
        validations += checks
        names.update({area.key: area.data_range()} if table else {k: area.cell(k) for k in area.keys})
    return Sheet(name, cells, widths=MAIN_WIDTHS if name == L.MAIN_SHEET else INPUT_WIDTHS[name],
                 print_setup=L.PRINT[name], validations=validations), names


def input_sheets(defaults: dict[str, Any]) -> tuple[list[Sheet], dict[str, tuple[str, str]]]:
    """Every input sheet of the template, and the defined names of all inputs (name ->
    (sheet, cell or range))."""
    sheets, names = [], {}
    for name in L.INPUT_SHEETS:
        sheet, own = input_sheet(name, defaults)
        sheets.append(sheet)
        names.update({k: (name, v) for k, v in own.items()})
    return sheets, names


def book_with_sheets(sheets: list[Sheet], names: dict[str, tuple[str, str]], code_name: str | None = None) -> Package:
    """A new package holding ``sheets`` (the user's: not recorded as driftsheet's), with
    workbook-scope defined names (name -> (sheet, cell or range)) and print names."""
    pkg = new_package("driftsheet", BASE_STYLESHEET)
    styles = StylesPart(pkg)
    defined: dict = {}
    for sheet in sheets:
        write_sheet(pkg, sheet, styles)
        defined.update(print_names(pkg, sheet))
    for name, (sheet, rng) in names.items():
        defined[(name, None)] = DefinedName(name, None, a1.qualified(sheet, rng))
    pkg.set_defined_names(defined)
    styles.save()
    return pkg


def build_template(values: dict[str, Any] | None = None) -> Package:
    """A new driftsheet workbook package holding ``values`` (default: the paper's example)."""
    sheets, names = input_sheets(values if values is not None else paper_example())
    pkg = book_with_sheets(sheets, names)
    cells, result_names = blank_results()
    write_plan(pkg, WritePlan(L.RESULTS.title(), cells, result_names, [], None), "the template")
    check_defined_names([d.name for d in pkg.defined_names()])
    return pkg


def template_values(inp: Inputs) -> dict[str, Any]:
    """The values of ``inp`` as the template's cells hold them: the F214 rows highest
    first, as the forecast prints them."""
    d = inp.to_dict()
    d[L.F214_AREA.key] = d[L.F214_AREA.key][::-1]
    return d


def package_bytes(pkg: Package) -> bytes:
    out = io.BytesIO()
    pkg.write(out)
    return out.getvalue()


def template_bytes(inp: Inputs | None = None) -> bytes:
    """The template (or a book holding ``inp``) as .xlsx bytes, the same on every build."""
    return package_bytes(build_template(template_values(inp) if inp is not None else None))


def fill_inputs(pkg: Package, inp: Inputs) -> None:
    """Write every input of ``inp`` into a driftsheet book's input cells."""
    write_inputs(pkg, template_values(inp))


def write_inputs(pkg: Package, values: dict[str, Any]) -> list[str]:
    """Write ``values`` (input key -> value as the cells hold it; tables as rows) into the
    input cells their defined names point at (a driftsheet 0.1 book's old name where it has
    only that, as it is read), in the input style; a table's rows beyond the values are
    cleared. Returns the keys the book has no cell for (a book made before the input was)."""
    styles = StylesPart(pkg)
    st = styles.xf("input", "General")
    dests = {d.name: d.text for d in pkg.defined_names() if d.local_sheet_id is None}
    old_names = {new: old for old, new in LEGACY_KEYS.items()}
    by_part: dict[str, dict] = {}
    missing = []
    for key, value in values.items():
        text = dests.get(key) or dests.get(old_names.get(key, key))
        if not text or "!" not in text:
            missing.append(key)
            continue
        sheet, rng = text.rsplit("!", 1)
        part = pkg.sheet_part(sheet.strip("'").replace("''", "'"))
        r0, c0, r1, c1 = a1.span(rng)
        writes = by_part.setdefault(part, {})
        if key in L.TABLE_AREAS:
            rows = table_rows(L.TABLE_AREAS[key], value, room=r1 - r0 + 1)
            for i, row in enumerate(rows):
                for j, v in enumerate(row):
                    writes[(r0 + i, c0 + j)] = cell_xml(a1.ref(r0 + i, c0 + j), v, st)
        else:
            writes[(r0, c0)] = cell_xml(a1.ref(r0, c0), SPEC_BY_KEY[key].rule.cell_value(value), st)
    for part, writes in by_part.items():
        patch_sheet(pkg, part, writes)
    styles.save()
    return missing
