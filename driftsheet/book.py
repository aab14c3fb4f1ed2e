"""One run on a workbook (or a JSON file of inputs): read, simulate, write back, save.

This is the imperative shell the command line and scripts use. The user's file is only
replaced, atomically, once the run has succeeded; any error leaves it byte-identical.
"""
from __future__ import annotations

import io
import json
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import openpyxl

from . import layout as L
from .errors import DriftsheetError, FileProblem, InputError
from .files import check_writable, read_workbook_bytes, save_atomic
from .inputs import Inputs
from .model import Result, simulate
from .ooxml import empty_sheets
from .report import Report, build_report
from .template import build_template
from .xlsx import Locator, name_destination, read_inputs, results_anchor, save, write_report


@dataclass
class Outcome:
    result: Result
    report: Report
    output: Path | None


def load_workbook(path: Path, keep_vba: bool = False, data: bytes | None = None) -> openpyxl.Workbook:
    """openpyxl workbook from a checked file (formulas kept as formulas). driftsheet's own
    output sheets are emptied first: a run replaces them, so their old rows are not parsed."""
    data = data if data is not None else read_workbook_bytes(path)
    try:
        data = empty_sheets(data, L.OUTPUT_SHEETS)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # openpyxl's notes on unsupported extensions
            return openpyxl.load_workbook(io.BytesIO(data), keep_vba=keep_vba, data_only=False)
    except DriftsheetError:
        raise
    except Exception as e:  # anything openpyxl cannot parse
        chain, x = [], e
        while x is not None and len(chain) < 10:
            chain.append(x)
            x = x.__cause__ or x.__context__
        if any(type(x).__module__.startswith("defusedxml") for x in chain):
            raise FileProblem(f"{path}: contains XML that declares entities or a DTD ({type(e).__name__}), the "
                              f"way an 'XML bomb' does; Excel never writes that, so driftsheet refuses to read "
                              f"it") from None
        raise FileProblem(f"{path}: could not be read as a workbook ({type(e).__name__}: {e}). Open it in Excel "
                          f"or LibreOffice and save it again as .xlsx") from None


def _cached(data: bytes, cells: list[tuple[str, str]]) -> dict[tuple[str, str], Any]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        wb = openpyxl.load_workbook(io.BytesIO(data), data_only=True, read_only=True)
    try:
        return {(s, c): wb[s][c].value for s, c in cells}
    finally:
        wb.close()


def inputs_from_workbook(wb: openpyxl.Workbook, data: bytes, path: Path) -> tuple[dict, Locator]:
    """Raw input values by defined name, formula cells through their saved values."""
    values, loc, formulas = read_inputs(wb, None, path.name)
    if formulas:
        cached = _cached(data, formulas)
        missing = [f"sheet '{s}' cell {c}" for (s, c), v in cached.items() if v is None]
        if missing:
            raise DriftsheetError(f"{path.name}: {missing[0]} holds a formula whose result was never saved. Open "
                                  f"and save the workbook in Excel or LibreOffice first, so its value is stored")
        values, loc, _ = read_inputs(wb, cached, path.name)
    return values, loc


def check_inputs(values: dict, loc: Locator, book: str, **overrides) -> Inputs:
    try:
        inp = Inputs.from_dict(values)
        return inp.replace(**overrides) if overrides else inp
    except InputError as e:
        raise DriftsheetError(f"{book}: {loc.describe(e)}") from None


def _output_target(path: Path, out: Path | None) -> tuple[Path, bool]:
    target = Path(out) if out else path
    if target.suffix.lower() not in (".xlsx", ".xlsm"):
        raise FileProblem(f"{target}: the output must end .xlsx (or .xlsm for a macro workbook)")
    keep_vba = path.suffix.lower() == ".xlsm" and target.suffix.lower() == ".xlsm"
    if target.suffix.lower() == ".xlsm" and path.suffix.lower() != ".xlsm":
        raise FileProblem(f"{target}: an .xlsm output needs an .xlsm input (it has no macros to keep); "
                          f"use an .xlsx name, or start from `driftsheet new book.xlsm`")
    return target, keep_vba


def run_book(path: Path | str, out: Path | str | None = None, *, points: int | None = None,
             seed: int | None = None, progress: Callable[[int, int], None] | None = None,
             allow_many_points: bool = False, write: bool = True, need_site: bool = False) -> Outcome:
    """Run the model on workbook ``path`` and write the results into it (or into ``out``).
    ``need_site`` (for a map) makes a missing launch site an error before anything runs."""
    path = Path(path)
    data = read_workbook_bytes(path)  # what is wrong with the file itself comes first
    target, keep_vba = _output_target(path, Path(out) if out else None)
    if write:
        check_writable(target)  # say so now, not after the passes
    wb = load_workbook(path, keep_vba, data)
    if L.MAIN_SHEET not in wb.sheetnames:
        raise DriftsheetError(f"{path.name}: has no sheet '{L.MAIN_SHEET}'; this does not look like a driftsheet "
                              f"workbook. Run `driftsheet new book.xlsx` for a template")
    values, loc = inputs_from_workbook(wb, data, path)
    overrides = {k: v for k, v in (("points", points), ("seed", seed)) if v is not None}
    inp = check_inputs(values, loc, path.name, **overrides)
    if need_site:
        require_site(inp, path.name, loc)
    try:
        result = simulate(inp, progress=progress, allow_many_points=allow_many_points)
    except InputError as e:
        raise DriftsheetError(f"{path.name}: {loc.describe(e)}") from None
    report = build_report(result, results_anchor(wb))
    write_report(wb, report)
    if write:
        save_atomic(lambda f: save(wb, report, f), target)
    return Outcome(result, report, target if write else None)


def require_site(inp: Inputs, book: str, loc: Locator | None = None) -> None:
    if not inp.has_site:
        where = loc.place("launch_lat_deg") if loc else "input 'launch_lat_deg'"
        raise DriftsheetError(f"{book}: {where} is blank: a map (--kml, --geojson) needs the launch site's latitude "
                              f"and longitude in decimal degrees. Nothing was written")


def fill_inputs(wb: openpyxl.Workbook, inp: Inputs) -> None:
    """Write ``inp`` into a template's input cells (found by defined name)."""
    d = inp.to_dict()
    for key, value in d.items():
        dest = name_destination(wb, key)
        if dest is None:
            continue
        sheet, rng = dest
        ws = wb[sheet]
        if key in L.TABLE_AREAS:
            width = len(L.TABLE_AREAS[key].columns)
            r0, c0 = L.rc(rng.split(":")[0])
            r1 = L.rc(rng.split(":")[-1])[0]
            if len(value) > r1 - r0 + 1:
                raise DriftsheetError(f"{key} has {len(value)} rows; the template has room for {r1 - r0 + 1}")
            rows = value[::-1] if key == "f214" else value  # F214 highest first, as the forecast prints it
            for i in range(r1 - r0 + 1):
                row = (list(rows[i]) + [None] * width)[:width] if i < len(rows) else [None] * width
                for j in range(width):
                    ws.cell(r0 + i, c0 + j).value = row[j]
        else:
            ws[rng.split(":")[0]].value = value


def run_json(path: Path | str, out: Path | str | None = None, *, points: int | None = None,
             seed: int | None = None, progress=None, allow_many_points: bool = False,
             need_site: bool = False) -> Outcome:
    """Run the model from a JSON file of input keys; with ``out``, write a results workbook
    made from the template."""
    path = Path(path)
    if not path.exists() or path.is_dir():
        raise FileProblem(f"{path}: no such file")
    try:
        d = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise FileProblem(f"{path}: is not valid JSON ({e})") from None
    try:
        inp = Inputs.from_dict(d)
        if need_site:
            require_site(inp, path.name)
        result = simulate(inp, points=points, seed=seed, progress=progress, allow_many_points=allow_many_points)
    except InputError as e:
        raise DriftsheetError(f"{path.name}: {e}") from None
    report = build_report(result)
    target = None
    if out:
        target = Path(out)
        if target.suffix.lower() != ".xlsx":
            raise FileProblem(f"{target}: a results workbook from JSON must end .xlsx")
        check_writable(target)
        wb = build_template()
        fill_inputs(wb, result.inputs)
        write_report(wb, report)
        save_atomic(lambda f: save(wb, report, f), target)
    return Outcome(result, report, target)
