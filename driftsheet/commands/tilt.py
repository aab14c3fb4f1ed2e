"""``driftsheet tilt BOOK``: which way, and how far, to tilt the rod, up to the safety code's
maximum, with the ascent flown from the book's Ascent sheet. Writes a "Tilt" sheet; the rest of
the book as it was (docs/MODEL.md "Which way to tilt the rod")."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..errors import DriftsheetError, InputError
from ..model.ascent_source import NONE
from ..model.montecarlo import new_seed
from ..model.simulate import simulate
from ..model.tilt import TiltSearch, search
from ..model.wind import WindProfile
from ..workbook import layout as L
from ..workbook.flown import flown_inputs
from ..workbook.forecast_sheets import winds_of_book
from ..workbook.tilt_sheet import FREE_INPUTS, tilt_sheet
from ..workbook.writer import write_owned_sheets
from .arguments import book_or_nothing, book_parser
from .book import open_run
from .console import jsonable


def tilt_book(path: Path | str, out: Path | str | None = None, *, points=None, seed=None, write: bool = True,
              progress=None) -> tuple[TiltSearch, list[str], Path | None]:
    """Search the rod's tilts for the book ``path`` and write the Tilt sheet (or into ``out``)."""
    from ..model.geo import to_east_north
    from ..model.rso import boundary_from_inputs
    from ..workbook.ascent_sheet import read_ascent
    with open_run(path, out, points=points, seed=seed, write=write) as run:
        name = run.path.name
        src = read_ascent(run.path, run.data, run.owned_sheets)
        if src is None:
            raise DriftsheetError(f"{name}: has no Ascent sheet, so no ascent to tilt: driftsheet import DESIGN.ork "
                                  f"{name} (a simulation with its data) or driftsheet import MOTOR.eng {name} first")
        if src.kind == NONE:
            raise DriftsheetError(f"{name}: its Ascent sheet holds no tables ({src.origin}: {src.reason}), so no ascent "
                                  f"to tilt; import a design whose simulation holds thrust, or a RASP .eng motor")
        inp = run.inp.replace(ascent=True, seed=run.inp.seed if run.inp.seed is not None else new_seed())
        boundary = boundary_from_inputs(inp, to_east_north)
        if boundary.kind == "none":
            raise DriftsheetError(f"{name}: has no range boundary (range_radius_m, or a polygon on the "
                                  f"'{L.RANGE_SHEET}' sheet): the tilt minimises P(outside), which needs one")
        source, ensemble, notes = winds_of_book(run.path, run.data, inp, run.book.locator, run.owned_sheets)
        done = [0]

        def risk(i):
            r = simulate(i, ensemble=ensemble, wind_source=source, compare_models=False, ascent=src)
            done[0] += 1
            if progress:
                progress(done[0], 0)
            return r.decision.risks[0]

        try:
            found = search(inp, src, WindProfile.from_rows(inp.f214_input), boundary, risk)
        except InputError as e:
            raise run.error(e) from None
        found.model = inp.error_model
        run.notes += notes
        # marked stale when the inputs it depends on change (not the book's own rod, nor ascent)
        run.notes += write_owned_sheets(run.pkg, [tilt_sheet(found, name)], name,
                                        flown={L.TILT_SHEET: flown_inputs(run.inp, FREE_INPUTS)})
        run.save()
        return found, run.notes, run.target if write else None


def parser() -> argparse.ArgumentParser:
    p = book_parser("tilt", "Which way and how far to tilt the rod, up to the safety code's maximum "
                      "(tilt_max_deg), to keep the landings on the range: the tilt with the lowest P(outside), the "
                      "vertical rod's for comparison, and the tilt that centres the landings. The ascent is flown "
                      "from the book's Ascent sheet. Writes a 'Tilt' sheet.",
                      "the driftsheet workbook (.xlsx/.xlsm) with an Ascent sheet and a range boundary", no_save=True)
    p.add_argument("--points", help="passes a tilt run in full (default the book's)")
    p.add_argument("--seed", help="random seed, the same for every tilt (overrides the workbook)")
    p.add_argument("--json", action="store_true", help="print the search as JSON")
    return p


def run(a) -> int:
    from ..workbook.targets import check_targets
    from ..workbook.tilt_sheet import lines
    check_targets(book_or_nothing(a), a.force)
    found, notes, target = tilt_book(a.book, a.output, points=a.points, seed=a.seed, write=not a.no_save)
    for n in notes:
        print(f"driftsheet: warning: {n}", file=sys.stderr)
    if a.json:
        print(json.dumps(jsonable(found.to_dict()), indent=1, allow_nan=False))
        return 0
    print("\n".join(lines(found)))
    if target:
        from ..workbook.layout import TILT_SHEET
        print(f"Written into {target}: a '{TILT_SHEET}' sheet with every rod tried (the rest of the book as it was)")
    return 0
