"""Marking a book's results stale when a driftsheet command changes its inputs.

``driftsheet wind`` and ``driftsheet import`` write new inputs (the F214 rows, the rocket)
into a book that may hold the results of an earlier run. Those results, its Report sheet
included, are then of other inputs: an RSO handed the book before a rerun would read the old
advice as today's. So the Results area's title and its advice, and the first line of the
Report, Launch Window and Limits sheets, say that they are stale, from which run and why,
until the command that writes them runs again.

A run, a launch window and limits record the inputs they were made from
(:mod:`driftsheet.workbook.flown`); the next of these commands on inputs edited by hand (in
Excel, say) marks the others stale too, naming the inputs that changed.

Only cells driftsheet wrote and nobody has changed since are touched (the record's
fingerprints, :mod:`driftsheet.workbook.ownership`), and the record learns what they hold
now, so the next run replaces them as its own. A book with no run in it is left alone.
"""
from __future__ import annotations

import json

from . import layout as L
from ..xlsx import a1
from ..xlsx.a1 import BadReference, cell_block, reference
from .ownership import owns_sheet
from ..xlsx.package import Package
from .flown import changed_flights, flown_inputs
from .record import fingerprint, first_row, read_record
from .sheet_notes import digest
from ..xlsx.sheetxml import cell_xml
from .writer import StylesPart, patch_sheet, write_record
from ..xlsx.cell_reader import part_values
from .reader import file_problem

#: What every stale mark starts with, so that a second mark replaces the first.
STALE = "STALE"


def _cell_of(pkg: Package, name: str) -> tuple[str, int, int] | None:
    """The sheet, row and column a workbook-level defined name points at (its first cell)."""
    d = next((d for d in pkg.defined_names() if d.name == name and d.local_sheet_id is None), None)
    try:
        sheet, rng = reference(d.text if d else "")
        row, col, _, _ = cell_block(rng)
    except BadReference:
        return None
    return sheet, row, col


#: How a mark's reasons are joined, oldest first.
AND_BEFORE = ", and before "
_TITLE_END = ". Run driftsheet on this book again before relying on them"


#: How the Results area's title starts while its results are stale.
STALE_TITLE = f"Results ±3σ — {STALE}"


def title_words(run_at: str, why: str) -> str:
    """The Results area's title while its results are stale (``why``: every change since)."""
    return f"{STALE_TITLE}: of the run at {run_at} UTC, before {why}{_TITLE_END}"


def _subject(why: str) -> str:
    """What a reason says changed ("the F214 rows", "the rocket"): a later change of the same
    thing replaces the earlier one's reason."""
    cut = [i for i in (why.find(" were "), why.find(" was ")) if i > 0]
    return why[:min(cut)] if cut else why


def reasons(old: object, head: str, tail: str, why: str) -> str:
    """The reasons of a mark that replaces ``old`` (the cell's text now): those of an earlier
    mark (``head`` ... ``tail`` around them) for other things, then ``why``. Wind fetched,
    then a rocket imported: both are said; winds fetched twice: the later fetch only."""
    text = str(old or "")
    if not (text.startswith(head) and text.endswith(tail)):
        return why
    kept = [w for w in text[len(head):len(text) - len(tail)].split(AND_BEFORE) if _subject(w) != _subject(why)]
    return AND_BEFORE.join(kept + [why])


#: driftsheet's sheets of a book's inputs besides the Results area: what each holds, and the
#: command that writes it again. Each has its title in A1.
SHEETS = ((L.WINDOW_SHEET, "this launch window was flown", "driftsheet window"),
          (L.LIMITS_SHEET, "these limits were found", "driftsheet limits"),
          (L.TILT_SHEET, "these tilts were flown", "driftsheet tilt"))


def _mark_results(pkg: Package, why: str, styles: StylesPart, unless_stale: bool = False) -> str | None:
    """Mark the Results area's title and advice stale; the run's time, or None where the
    book holds no run's results (or the cells are the user's now). ``unless_stale``: leave a
    title already marked as it is (and return None)."""
    where = {n: _cell_of(pkg, n) for n in (L.RESULTS_NAME, "result_advice", "result_run_at")}
    if None in where.values() or {w[0] for w in where.values()} != {L.MAIN_SHEET}:
        return None
    part = pkg.sheet_part(L.MAIN_SHEET)
    if part is None or pkg.sheet_part(L.RECORD_SHEET) is None:
        return None
    record = read_record(pkg, where["results"][1:])
    claimed = record.claimed(L.MAIN_SHEET)
    values = part_values(pkg, part, rows={w[1] for w in where.values()}, problem=file_problem)
    run_at = values.get(where["result_run_at"][1:])
    if not run_at:
        return None
    title_at, advice_at = where["results"][1:], where["result_advice"][1:]
    if unless_stale and str(values.get(title_at) or "").startswith(STALE_TITLE):
        return None
    advice = str(values.get(advice_at) or "")
    if advice.startswith(STALE):
        advice = advice.split(": ", 1)[1] if ": " in advice else ""
    writes = {}
    head = title_words(str(run_at), "")[:-len(_TITLE_END)]
    title = title_words(str(run_at), reasons(values.get(title_at), head, _TITLE_END, why))
    for (r, c), text in {title_at: title, advice_at: f"{STALE} (see the title): {advice}"}.items():
        if claimed.get((r, c)) != fingerprint(values.get((r, c))):
            continue    # the user's now: left as it is
        writes[(r, c)] = cell_xml(a1.ref(r, c), text, styles.xf("warning", "@"))
        record.cells[L.MAIN_SHEET][(r, c)] = fingerprint(text)
    if not writes:
        return None
    patch_sheet(pkg, part, writes)
    write_record(pkg, record, styles)
    return str(run_at)


def stale_line(old: object, what: str, command: str, why: str) -> str:
    """The first line of one of driftsheet's sheets marked stale because of ``why``, keeping
    the reasons of an earlier mark in ``old`` for other things (:func:`reasons`)."""
    head, tail = f"{STALE}: {what} before ", f"; run {command} on this book again"
    return head + reasons(old, head, tail, why) + tail


def _mark_sheet(pkg: Package, name: str, what: str, command: str, why: str, styles: StylesPart) -> str | None:
    """Mark the first line of one of driftsheet's sheets stale, where it still holds what
    driftsheet wrote there (or an earlier mark): the record learns what it holds now. A first
    cell the user typed over is left as it is: returns the note that says so."""
    part = pkg.sheet_part(name)
    record = read_record(pkg, a1.rc(L.RESULTS.anchor))
    written = record.written.get(name)
    old = (first_row(pkg, name) or (None,))[0]
    if written is not None and not written.holds((1, 1), old):
        return (f"the '{name}' sheet's first cell (A1) holds text of yours, so it was not marked stale, although "
                f"{what.rstrip(',')} before {why}; run {command} on the book again")
    text = stale_line(old, what, command, why)
    untouched = written is not None and written.digest == digest(pkg.get(part) or b"")
    patch_sheet(pkg, part, {(1, 1): cell_xml("A1", text, styles.xf("warning", "@"))})
    if written is not None:
        written.cells[(1, 1)] = fingerprint(text)
        if untouched:   # as driftsheet wrote it, but for this mark: its digest is made again
            written.digest = ""
        write_record(pkg, record, styles)
    return None


def mark_stale(pkg: Package, why: str) -> list[str]:
    """Mark what ``pkg`` holds of its earlier inputs stale because of ``why`` ("the F214 rows
    were fetched again ..."): the Results area and the Report of a run, a launch window, the
    limits. Returns a note for the user of each."""
    record = read_record(pkg, a1.rc(L.RESULTS.anchor))
    styles = StylesPart(pkg)
    notes = []
    run_at = _mark_run(pkg, why, styles, record, notes)
    if run_at:
        notes.append(f"the results in the book are of the run at {run_at} UTC and are marked stale: run driftsheet "
                     f"on it again")
    for name, what, command in SHEETS:
        part = pkg.sheet_part(name)
        if part is None or not owns_sheet(pkg, name, record):
            continue
        left = _mark_sheet(pkg, name, what, command, why, styles)
        if left:
            notes.append(left)
        elif name != L.REPORT_SHEET:
            notes.append(f"the '{name}' sheet is marked stale: run {command} on the book again")
    styles.save()
    return notes


def _mark_run(pkg: Package, why: str, styles: StylesPart, record, notes: list[str],
              unless_stale: bool = False) -> str | None:
    """Mark a run's Results area (:func:`_mark_results`) and its Report sheet stale; the
    run's time, or None where nothing was marked (a Report whose first cell is the user's is
    said in ``notes``)."""
    run_at = _mark_results(pkg, why, styles, unless_stale)
    part = pkg.sheet_part(L.REPORT_SHEET)
    if run_at and part is not None and owns_sheet(pkg, L.REPORT_SHEET, record):
        left = _mark_sheet(pkg, L.REPORT_SHEET, f"this report is of the run at {run_at} UTC,", "driftsheet", why,
                           styles)
        notes += [left] if left else []
    return run_at


def changed_inputs(recorded: str, inp) -> list[str]:
    """The input keys whose values differ between a sheet's recorded inputs and ``inp``
    (none where the record is not the object of inputs driftsheet writes: damaged, or nested
    too deep to read, as a hostile record may be)."""
    try:
        then = json.loads(recorded)
    except (ValueError, RecursionError):
        return []
    if not isinstance(then, dict):
        return []
    now = json.loads(flown_inputs(inp))
    return [k for k in sorted(then) if k in now and then[k] != now[k]]


#: The Results area of a run, as :func:`changed_sheets` names it beside :data:`SHEETS`.
RESULTS = (L.MAIN_SHEET, "the results of a run were found", "driftsheet")


def changed_sheets(record, inp, results: bool = True) -> list[tuple[str, str, str, str]]:
    """The Results area (``results``) and the sheets of :data:`SHEETS` whose recorded inputs
    differ from ``inp``: (sheet, what it holds, the command that makes it again, the inputs
    that changed in words)."""
    out = []
    for name, what, command in ((RESULTS,) if results else ()) + SHEETS:
        text = record.flown.get(name)
        keys = changed_inputs(text, inp) if text else []
        if keys:
            out.append((name, what, command, ", ".join(keys[:6]) + (f" and {len(keys) - 6} more" if len(keys) > 6
                                                                      else "")))
    return out


def changed_note(name: str, command: str, shown: str, marked: bool = True, run_at: str | None = None) -> str:
    """What a command says of a sheet of other inputs (``marked``: and marked it, in what it
    saves); of the Results area, the run's time ``run_at``."""
    what, verb = ((f"the results in the book (of the run at {run_at} UTC) were found", "are") if name == L.MAIN_SHEET
                  else (f"the '{name}' sheet was made", "is"))
    return f"{what} before {shown} changed" + (f", and {verb} marked stale" if marked else "") + \
        f": run {command} on the book again"


def mark_changed_inputs(pkg: Package, inp, saved: bool = True) -> list[str]:
    """After a command on ``inp`` (a run, a window, the limits) has written its own: mark
    stale what else the book holds of other inputs (Results found, or a launch window or
    limits made, before an input was edited by hand), naming the inputs that changed.
    Results already marked stale keep their mark. Returns a note for the user of each
    (``saved``: the marks will be saved; with --no-save they are only said)."""
    record = read_record(pkg, a1.rc(L.RESULTS.anchor))
    changed = changed_sheets(record, inp)
    if not changed:
        return []
    notes = []
    styles = StylesPart(pkg)
    for name, what, command, shown in changed:
        if name == L.MAIN_SHEET:
            run_at = _mark_run(pkg, changed_why(shown), styles, record, notes, unless_stale=True)
            if run_at:
                notes.append(changed_note(name, command, shown, saved, run_at))
            continue
        part = pkg.sheet_part(name)
        if part is None or not owns_sheet(pkg, name, record):
            continue
        left = _mark_sheet(pkg, name, what, command, changed_why(shown), styles)
        notes.append(left or changed_note(name, command, shown, saved))
    styles.save()
    return notes


def changed_why(shown: str) -> str:
    return f"inputs were changed ({shown})"


#: driftsheet's sheets of a flights book: what each holds, and the command that writes it again.
FLIGHT_SHEETS = ((L.CALIBRATION_SHEET, "this calibration was fitted", "driftsheet calibrate"),
                 (L.VERIFICATION_SHEET, "this verification was made", "driftsheet verify"))


def mark_changed_flights(pkg: Package, flights: str, written: str) -> list[str]:
    """After calibrate or verify wrote the sheet ``written`` from ``flights`` (the record's
    text, :func:`~driftsheet.workbook.flown.flights_flown`): mark the flights book's other
    sheet stale where it was made from other flights (a row edited, added or taken out
    since), naming them. Returns a note for the user of each."""
    record = read_record(pkg, a1.rc(L.RESULTS.anchor))
    styles = StylesPart(pkg)
    notes = []
    for name, what, command in FLIGHT_SHEETS:
        then = record.flown.get(name)
        part = pkg.sheet_part(name)
        if name == written or not then or part is None or not owns_sheet(pkg, name, record):
            continue
        names = changed_flights(then, flights)
        if names:
            shown = ", ".join(names[:6]) + (f" and {len(names) - 6} more" if len(names) > 6 else "")
            left = _mark_sheet(pkg, name, what, command, f"the flights changed ({shown})", styles)
            which = f"flight {shown}" if len(names) == 1 else f"flights {shown}"
            notes.append(left or f"the '{name}' sheet was made before {which} changed, and is marked stale: run "
                         f"{command} on the book again")
    styles.save()
    return notes
