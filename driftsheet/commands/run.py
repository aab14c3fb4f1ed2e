"""``driftsheet BOOK``: one run on a workbook (read, simulate, write back, save), or on a JSON
file of input keys (the workbook's defined names): simulate, and with ``-o`` a results
workbook made from the template.

A run whose only output is JSON builds no sheet and draws nothing: the workbook modules are
imported only when a workbook is written. The user's file is only replaced, atomically, once
the run has succeeded; any error leaves it byte-identical.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

from ..errors import DriftsheetError, FileProblem, InputError
from ..model.inputs import Inputs, legacy_error_model, upgrade_keys
from ..model.simulate import simulate
from ..workbook.design_sheet import read_design, rocket_source
from ..workbook.forecast_sheets import foreign_sheet_notes, winds_of_book
from ..workbook.layout import run_info
from ..workbook.plan import build_plan
from ..workbook.reader import passes_source
from ..workbook.stale import mark_changed_inputs
from ..workbook.tilt_sheet import read_tilt
from ..workbook.writer import ownership_notes, write_plan
from .book import book_ascent, open_run
from .outcome import Outcome, require_site, with_overrides

#: The largest JSON file of inputs driftsheet reads (the inputs and the F214 are a few KB).
MAX_INPUTS_JSON = 16 * 1024 * 1024


def run_book(path: Path | str, out: Path | str | None = None, *, points: int | str | None = None,
             seed: int | str | None = None, progress: Callable[[int, int], None] | None = None,
             allow_many_points: bool = False, write: bool = True, need_site: bool = False,
             lock_wait_s: float | None = None, now=None, site_check=None) -> Outcome:
    """Run the model on workbook ``path`` and write the results into it (or into ``out``).

    Only what driftsheet owns in the book changes (see :mod:`driftsheet.workbook.writer`).
    ``need_site`` (for a map) makes a missing launch site an error before anything runs, and
    ``site_check(inputs)`` (a basemap placed round the pad) may refuse the site then too."""
    with open_run(path, out, points=points, seed=seed, write=write, lock_wait_s=lock_wait_s) as run:
        if need_site:
            require_site(run.inp, run.path.name, run.book.locator)
        if site_check is not None:
            site_check(run.inp)
        source, ensemble, wind_notes = winds_of_book(run.path, run.data, run.inp, run.book.locator, run.owned_sheets,
                                                     at=now)
        notes = (run.notes + foreign_sheet_notes(run.sheet_names, run.owned_sheets) + wind_notes
                 + ownership_notes(run.pkg, run.book.results_anchor, run.path.name))
        try:
            result = simulate(run.inp, progress=progress, allow_many_points=allow_many_points, ensemble=ensemble,
                              wind_source=source, ascent=book_ascent(run))
        except InputError as e:
            raise run.error(e) from None
        result.warnings[:0] = notes   # about the book and its winds: in the results too, first
        result.rocket_source = rocket_source(read_design(run.path, run.data, run.owned_sheets), run.inp)
        result.rod_tilt = read_tilt(run.pkg, run.inp)   # before this run marks a Tilt sheet of other inputs stale
        result.passes_source = passes_source(run.overrides, run.book.values, run.book.locator)
        run.notes = []
        plan = build_plan(result, run.book.results_anchor)
        run.notes += [n for n in write_plan(run.pkg, plan, run.path.name) if n not in result.warnings]   # moved notes
        run.notes += mark_changed_inputs(run.pkg, run.inp, run.write)   # a window or limits of other inputs say so
        run.save()
    return Outcome(result, plan, run.target if write else None, run.notes, plan.run)


def run_json(path: Path | str, out: Path | str | None = None, *, points: int | str | None = None,
             seed: int | str | None = None, progress=None, allow_many_points: bool = False,
             need_site: bool = False, site_check=None) -> Outcome:
    """Run the model from a JSON file of input keys; with ``out``, write a results workbook
    made from the template. ``need_site`` and ``site_check`` as :func:`run_book`'s."""
    from ..input_files import read_json
    path = Path(path)
    d = read_json(path, "a JSON file of inputs (the workbook's defined names as keys)", MAX_INPUTS_JSON)
    notes = []
    if isinstance(d, dict):
        d, renamed = upgrade_keys(d)
        notes = [f"{path.name}: the input '{old}' of driftsheet 0.1 was read as '{new}'; rename it in the file"
                 for old, new in renamed]
        d, legacy = legacy_error_model(d)
        if legacy:
            notes.append(f"{path.name}: {legacy.replace('this book', 'this file').replace(' (`driftsheet new` writes a template that has it)', '')}")
    target = Path(out) if out else None
    if target is not None:
        from ..workbook.safe_io import check_writable, real_target
        if target.suffix.lower() != ".xlsx":
            raise FileProblem(f"{target}: a results workbook from JSON must end .xlsx")
        check_writable(real_target(target))
    if target is None:   # JSON in, JSON out: no sheet is built, no picture drawn, no lock needed
        return _run(path, d, notes, None, points, seed, progress, allow_many_points, need_site, site_check)
    from ..workbook.safe_io import BookLock
    with BookLock(target):   # as every command that writes a book
        return _run(path, d, notes, target, points, seed, progress, allow_many_points, need_site, site_check)


def _run(path: Path, d, notes: list[str], target: Path | None, points, seed, progress, allow_many_points: bool,
         need_site: bool, site_check=None) -> Outcome:
    """The run of :func:`run_json` on the inputs ``d`` of ``path``, saved to ``target``."""
    overrides = {k: v for k, v in (("points", points), ("seed", seed)) if v is not None}
    try:
        inp = with_overrides(Inputs.from_dict(d), overrides, path.name)
        if inp.ascent:   # the ascent's tables live on a book's Ascent sheet, which a JSON file has not
            raise DriftsheetError(f"{path.name}: ascent is yes, but a JSON file of inputs has no Ascent sheet to fly "
                                  f"the ascent from; set ascent to no (the typed apogee and offset), or fly it from a "
                                  f"workbook: driftsheet import DESIGN.ork BOOK (or MOTOR.eng), then driftsheet BOOK")
        if need_site:
            require_site(inp, path.name)
        if site_check is not None:
            site_check(inp)
        result = simulate(inp, progress=progress, allow_many_points=allow_many_points)
    except InputError as e:
        raise DriftsheetError(f"{path.name}: {e}") from None
    result.warnings[:0] = notes
    if target is None:   # JSON in, JSON out: no sheet is built, no picture drawn
        return Outcome(result, None, None, [], run_info(result.points, failures=result.failures_flown))
    from ..workbook.plan import build_plan
    from ..workbook.safe_io import save_atomic
    from ..workbook.template import build_template, fill_inputs
    from ..workbook.writer import stamp_copy, write_plan
    plan = build_plan(result)
    pkg = build_template()
    fill_inputs(pkg, result.inputs)
    write_plan(pkg, plan, target.name)
    stamp_copy(pkg, path)
    save_atomic(pkg.write, target)
    return Outcome(result, plan, target, [], plan.run)
