"""``driftsheet window BOOK``: the same flight in every stored hour of the forecast, and the
safest hour, on a "Launch Window" sheet (docs/MODEL.md "The launch window").

The book is read once; each hour is one run of the model on the inputs with that hour's
F214 rows (and its ensemble members when error_model is ensemble). Hours with no stored profile
are reported as missing. Only the Launch Window sheet is written: the F214 Input area and
the Results area stay as they were.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from .. import __version__, utc
from ..errors import DriftsheetError, InputError
from ..model.decision import configured_model
from ..model.failures import any_failure, failure_modes, left_out_words
from ..model.geo import to_east_north
from ..model.inputs import SPEC_BY_KEY, Inputs
from ..model.montecarlo import new_seed
from ..model.profiles import MIN_ROWS, Ensemble, WindSource, f214_rows
from ..model.rso import boundary_from_inputs
from ..model.simulate import simulate
from ..model.window import JUDGED_LABELS, Hour, Window, window
from ..model.wording import counted, passes_words
from ..model.wording import pct_band as band
from ..utc import hour_text, parse_utc, past_note
from ..workbook import layout as L
from ..workbook.flown import HOURLY_KEYS, flown_inputs
from ..workbook.forecast_sheets import (
    Stored,
    edited_words,
    f214_as_stored,
    foreign_sheet_notes,
    read_stored,
    site_note,
    stale_note,
    station_detail,
)
from ..workbook.stale import mark_changed_inputs
from ..workbook.window_sheet import window_sheet
from ..workbook.writer import write_owned_sheets
from .arguments import book_or_nothing, book_parser
from .book import book_ascent, open_run
from .console import Progress, jsonable
from .wind import parse_time

HOUR = _dt.timedelta(hours=1)
MAX_WINDOW_HOURS = 168


@dataclass
class WindowOutcome:
    window: Window
    output: Path | None
    seed: int
    points: int | str
    notes: list[str] = field(default_factory=list)
    about: list[tuple[str, object]] = field(default_factory=list)

    def to_dict(self) -> dict:
        d = self.window.to_dict()
        d.update(seed=self.seed, points=self.points, output=str(self.output) if self.output else None,
                 warnings=list(self.notes), about={k: v for k, v in self.about})
        return d


def flown_passes(hours: list[Hour]) -> list[int]:
    """The passes each flown hour's run took (under points = auto, each its own)."""
    return [h.result.scatter.points for h in hours if h.ok]


def stored_hours(run, flies: str) -> tuple[Stored, Stored | None]:
    """The book's stored hourly profiles and, unless stale, their ensemble members (the
    window and the limits by hour fly them; ``flies`` names which, for the notes). A missing
    Forecast sheet is refused with the command that stores one; a user's own sheet of that
    name, a stale ensemble, or F214 rows edited by hand (which these do not fly) are said in
    the run's notes."""
    name = run.path.name
    run.notes += foreign_sheet_notes(run.sheet_names, run.owned_sheets)
    forecast = read_stored(run.path, run.data, L.FORECAST_SHEET, run.owned_sheets)
    if forecast is None or not forecast.times:
        raise DriftsheetError(f"{name}: has no '{L.FORECAST_SHEET}' sheet of driftsheet's with hourly profiles; store "
                              f"the hours first with `driftsheet wind {name} --time START --hours N`")
    if not all(forecast.times):   # a table read without a time column: one profile, of no hour
        raise DriftsheetError(f"{name}: its '{L.FORECAST_SHEET}' sheet holds winds without a valid time (a table "
                              f"without a time column), and {flies} hourly profiles; give the table a time column "
                              f"(ISO 8601 UTC) and read it again, or store the forecast's hours with `driftsheet wind "
                              f"{name} --time START --hours N`")
    ensemble = read_stored(run.path, run.data, L.ENSEMBLE_SHEET, run.owned_sheets)
    stale = stale_note(ensemble)
    if stale:
        run.notes.append(f"the '{L.ENSEMBLE_SHEET}' sheet is stale ({stale}); its members are not flown")
        ensemble = None
    hour, same = f214_as_stored(forecast, run.inp, run.book.locator.room(L.F214_AREA.key))
    if same is False:
        run.notes.append(f"{edited_words(hour)}: {flies} each hour's stored profile, not the edited rows")
    elsewhere = site_note(forecast, run.inp, name)
    if elsewhere:
        run.notes.append(elsewhere)
    return forecast, ensemble


def hours_asked(stored: Stored, start: str | None, end: str | None, now=None, name: str = "BOOK") -> list[str]:
    """Every whole hour from ``start`` (default: the first stored) to ``end`` (default: the
    last stored), as stored valid times. A window that runs backwards, or that holds none of
    the stored hours (nothing could be flown), is refused, naming the hours the sheet holds."""
    have = sorted(parse_utc(t) for t in stored.times)
    first = parse_time(start, now, "--from") if start else have[0]
    last = parse_time(end, now, "--to") if end else have[-1]
    held = (f"{name}'s '{L.FORECAST_SHEET}' sheet holds {hour_text(have[0])} to {hour_text(have[-1])}" if len(have) > 1
            else f"{name}'s '{L.FORECAST_SHEET}' sheet holds {hour_text(have[0])} only")
    if last < first:
        to = f"--to {hour_text(last)}" if end else f"the last stored hour, {hour_text(last)},"
        fro = f"--from {hour_text(first)}" if start else f"the first stored hour, {hour_text(first)}"
        raise DriftsheetError(f"{to} is before {fro}; expected a window that runs forward in time ({held})")
    count = int((last - first) / HOUR) + 1
    if count > MAX_WINDOW_HOURS:
        raise DriftsheetError(f"the window {hour_text(first)} to {hour_text(last)} is {count} hours; expected at "
                              f"most {MAX_WINDOW_HOURS} (narrow it with --from and --to)")
    if not any(first <= t <= last for t in have):
        raise DriftsheetError(f"no hour from {hour_text(first)} to {hour_text(last)} is stored: {held}; choose hours "
                              f"among them, or store these with `driftsheet wind {name} --time {hour_text(first)} "
                              f"--hours {count}`")
    return [hour_text(first + i * HOUR) for i in range(count)]


def _by_hour(stored: Stored | None) -> dict[str, str]:
    """Stored valid times by their normalised hour text."""
    if stored is None:
        return {}
    return {hour_text(parse_utc(t)): t for t in stored.times}


@dataclass(frozen=True)
class PlannedHour:
    """One hour of the window before it is flown: its inputs, ensemble and wind source, or
    why it cannot be flown."""

    hour: str
    inputs: Inputs | None = None
    ensemble: Ensemble | None = None
    source: WindSource | None = None
    missing: str = ""


#: The forecast age's input (its rule's upper bound stops the window's later hours too).
AGE_SPEC = SPEC_BY_KEY["forecast_age_h"]


def book_forecast_hour(forecast: Stored) -> str:
    """The hour of the book's own F214 rows (``driftsheet wind`` fills them with the first hour
    it stores): the hour the book's ``forecast_age_h`` is typed for."""
    try:
        return hour_text(parse_utc(str(forecast.provenance.get("Valid time (UTC)") or forecast.times[0])))
    except ValueError:
        return hour_text(parse_utc(forecast.times[0]))


def age_words(inp: Inputs, forecast: Stored, ensemble: Stored | None = None) -> str:
    """How old each hour's forecast is taken to be, for a window's or the limits' facts; and,
    where the book's error model is not the forecast model (the ensemble's members, or the
    paper's model), that only the forecast model's figures use it."""
    out = age_at_launch(inp, f"at {book_forecast_hour(forecast)} (the book's hour), an hour more for each hour after it")
    return out + unused_age(configured_model(inp, ensemble is not None).key)


def age_at_launch(inp: Inputs, when: str = "at launch (forecast_age_h)") -> str:
    return f"{inp.forecast_age_h:g} h {when}"


def unused_age(key: str) -> str:
    """Under any model but the forecast error's, the forecast age changes none of its figures."""
    if key == "forecast":
        return ""
    which = "the ensemble's members carry the deep error" if key == "ensemble" else "the paper's model has no age"
    return f"; only the forecast model's figures use it ({which})"


def hour_age(book_age_h: float, book_hour: str, hour: str) -> float:
    """The forecast's age (h) at a launch in ``hour``: the book's age at its own hour, and the
    hours from that hour to this one (a later launch is further from the forecast's issue;
    an earlier one nearer, down to 0)."""
    return max(0.0, book_age_h + (parse_utc(hour) - parse_utc(book_hour)).total_seconds() / 3600.0)


def plan_hours(inp: Inputs, forecast: Stored, ensemble: Stored | None, asked: list[str],
               room: int) -> list[PlannedHour]:
    """Each hour asked, with the inputs that fly it: the hour's F214 rows, as `driftsheet wind`
    would write them into the book's ``room`` rows (so the book's own hour flies its rows), or
    why it is missing."""
    fc, ens = _by_hour(forecast), _by_hour(ensemble)
    model = forecast.provenance.get("Model")
    kind = str(forecast.provenance.get("Source") or "forecast")
    station = station_detail(forecast.provenance, inp)   # a sounding's, the same every hour
    fetched = forecast.provenance.get("Fetched (UTC)")
    book_hour = book_forecast_hour(forecast)
    out = []
    for h in asked:
        if h not in fc:
            out.append(PlannedHour(h, missing=f"no profile stored on the '{L.FORECAST_SHEET}' sheet for this hour"))
            continue
        t = fc[h]
        made = f214_rows(forecast.profiles[t][0], inp.launch_alt_ft, room,
                         inp.launch_alt_ft + inp.apogee_ft)   # every level inside this rocket's flight kept
        if len(made.rows) < MIN_ROWS:
            out.append(PlannedHour(h, missing=f"only {counted(len(made.rows), 'usable level')} above the launch site"))
            continue
        members = None
        if ensemble is not None and h in ens:
            try:
                members = Ensemble.from_profiles(str(ensemble.provenance.get("Model") or "ensemble"), ens[h],
                                                 ensemble.profiles[ens[h]], inp.launch_alt_ft)
            except InputError as e:
                if inp.error_model == "ensemble":
                    out.append(PlannedHour(h, missing=f"its ensemble members cannot be flown ({e})"))
                    continue
        if inp.error_model == "ensemble" and members is None:
            out.append(PlannedHour(h, missing=f"error_model is ensemble, but the '{L.ENSEMBLE_SHEET}' sheet has no "
                                              f"members for this hour"))
            continue
        age = hour_age(inp.forecast_age_h, book_hour, h)
        if age > AGE_SPEC.rule.hi:
            out.append(PlannedHour(h, missing=f"its forecast age, {age:g} h ({inp.forecast_age_h:g} h at {book_hour}, "
                                              f"the book's hour, and the hours since), is over {AGE_SPEC.rule.hi:g} h"))
            continue
        try:  # a wind typed at the pad is of the book's own hour, not of this one's
            hour_inp = inp.replace(f214_input=made.rows[::-1], surface_wind_kt=None, surface_wind_from_deg=None,
                                   forecast_age_h=age)
        except InputError as e:
            out.append(PlannedHour(h, missing=f"its profile does not make valid F214 rows ({e})"))
            continue
        out.append(PlannedHour(h, hour_inp, members, WindSource(kind, model, t, fetched, detail=station)))
    return out


def hour_warnings(hours: list[Hour]) -> list[str]:
    """The warnings of the hours' runs, each once (see :func:`said_once`)."""
    return said_once([(h.valid_time, h.result.warnings) for h in hours if h.ok])


#: Where P(outside) is combined over the failure modes, or not, as a fact.
FAILURE_FACT = {True: "set: P(outside) is of all descents, weighted by their chances",
                False: "none set (a blank chance is not given, never 0): P(outside) is of the nominal descent"}


def failure_fact(inp: Inputs) -> str:
    """The failure modes as a fact: set or not, and the descents left out, their chance not given."""
    left = left_out_words(failure_modes(inp)) if any_failure(inp) else ""
    return FAILURE_FACT[any_failure(inp)] + (f" ({left})" if left else "")


def judged_facts(inp: Inputs) -> list[tuple[str, str]]:
    """What a window's or the limits' verdicts are judged against, as facts: the threshold,
    the range boundary, the surface-wind limit and the failure modes. The verdicts follow
    from them, so a sheet or page read on its own names them, each with its input."""
    boundary = boundary_from_inputs(inp, to_east_north)
    where = {"radius": "range_radius_m", "polygon": "range_polygon"}.get(
        boundary.kind, "range_radius_m and range_polygon are blank: no P(outside), and no advice on the range")
    return list(zip(JUDGED_LABELS, (
        f"{inp.outside_threshold_pct:g} % of landings outside (outside_threshold_pct): GO where the whole 95 % "
        f"interval of P(outside) lies below it, NO-GO where it lies above",
        f"{boundary.describe()} ({where})",
        f"{inp.surface_wind_limit_mph:g} mph at the pad (surface_wind_limit_mph): no launch above it",
        failure_fact(inp))))


def said_facts(about: list[tuple[str, object]]) -> list[tuple[str, object]]:
    """A sheet's (label, value) facts without those that have nothing to say."""
    return [(k, v) for k, v in about if v not in ("", None)]


def said_once(warned: list[tuple[str | None, list[str]]]) -> list[str]:
    """Warnings given by several hours' runs, each once: one that every hour gives as it is,
    one that only some give with those hours named. ``warned`` pairs an hour (None: the
    book's F214) with its runs' warnings."""
    by_text: dict[str, list[str | None]] = {}
    for hour, warnings in warned:
        for w in dict.fromkeys(warnings):
            by_text.setdefault(w, []).append(hour)
    return [w if len(hours) == len(warned) or None in hours else f"{', '.join(hours)}: {w}"
            for w, hours in by_text.items()]


def run_window(path: Path | str, out: Path | str | None = None, *, start: str | None = None, end: str | None = None,
               points: int | str | None = None, seed: int | str | None = None,
               progress: Callable[[int, int], None] | None = None, write: bool = True, now=None,
               lock_wait_s: float | None = None) -> WindowOutcome:
    """Fly the book's flight in every hour of the window and write the Launch Window sheet
    into the book (or into ``out``)."""
    with open_run(path, out, points=points, seed=seed, write=write, lock_wait_s=lock_wait_s) as run:
        name = run.path.name
        forecast, ensemble = stored_hours(run, "the window flies")
        run_seed = run.inp.seed if run.inp.seed is not None else new_seed()
        inp = run.inp.replace(seed=run_seed)
        planned = plan_hours(inp, forecast, ensemble, hours_asked(forecast, start, end, now, name),
                             run.book.locator.room(L.F214_AREA.key))
        past = past_note([p.hour for p in planned], now or utc.now(), source=forecast.provenance.get("Source"))
        if past:
            run.notes.append(past)
        if inp.surface_wind_kt is not None:
            run.notes.append(f"the surface wind typed at the pad ({inp.surface_wind_kt:g} kt) is of the book's own "
                             f"hour: each hour of the window takes its own forecast's surface wind instead")
        hours = []
        ascent = book_ascent(run)   # each hour flies its ascent in its own winds
        for i, p in enumerate(planned):
            if p.inputs is None:
                hours.append(Hour(p.hour, missing=p.missing))
            else:
                try:
                    # the other models are flown only where the advice may follow them (advice_rule cautious)
                    hours.append(Hour(p.hour, simulate(p.inputs, ensemble=p.ensemble, wind_source=p.source,
                                                       compare_models=inp.advice_rule == "cautious", ascent=ascent)))
                except InputError as e:
                    raise run.error(e) from None
            if progress:
                progress(i + 1, len(planned))
        run.notes += hour_warnings(hours)
        win = window(hours)
        about = [("Book", name), ("Winds", WindSource(forecast.provenance.get("Source") or "forecast",
                                                      forecast.provenance.get("Model"),
                                                      detail=station_detail(forecast.provenance, inp)).name),
                 ("Fetched (UTC)", forecast.provenance.get("Fetched (UTC)") or ""),
                 ("Passes an hour, seed", f"{passes_words(inp.points, flown_passes(hours))}, seed {run_seed} "
                                          f"(the same every hour)"),
                 ("Error model (the first hour's)", next((h.result.model for h in hours if h.ok), "")),
                 ("Forecast age", age_words(inp, forecast, ensemble)),
                 *judged_facts(inp)]
        if run.notes:
            about.append(("Notes", "; ".join(run.notes)))
        about = said_facts(about)   # a table's winds were read, not fetched: no empty "Fetched"
        run.notes += write_owned_sheets(run.pkg, [window_sheet(win, about)], name,
                                        flown={L.WINDOW_SHEET: flown_inputs(inp, HOURLY_KEYS)})
        run.notes += mark_changed_inputs(run.pkg, inp, run.write)   # Results, a window, limits of other inputs
        run.save()
    return WindowOutcome(win, run.target if write else None, run_seed, inp.points, run.notes, about)


def parser() -> argparse.ArgumentParser:
    p = book_parser("window", "Fly the book's flight in every hour that `driftsheet wind --hours` stored "
                      "on its 'Forecast' sheet, and mark the safest hour. Writes a 'Launch Window' sheet; the F214 "
                      "Input and Results areas stay as they are.",
                      "the driftsheet workbook (.xlsx/.xlsm) with a Forecast sheet", no_save=True)
    p.add_argument("--from", dest="start", metavar="TIME", help="first hour, ISO 8601 UTC (default: the first stored)")
    p.add_argument("--to", dest="end", metavar="TIME", help="last hour, ISO 8601 UTC (default: the last stored)")
    p.add_argument("--points", help="randomised passes each hour, or auto (overrides the workbook)")
    p.add_argument("--seed", help="random seed, the same every hour (overrides the workbook)")
    p.add_argument("--report", type=Path, metavar="PDF", help="also save the launch-window page")
    p.add_argument("--json", action="store_true", help="print the window as JSON on stdout")
    return p


def run(a) -> int:
    from ..workbook.safe_io import save_atomic
    from ..workbook.targets import check_targets, outputs, written_stamp
    check_targets(book_or_nothing(a) + outputs(a.book, report=a.report), a.force)
    progress = Progress(enabled=not a.quiet, unit="hours")
    o = run_window(a.book, a.output, start=a.start, end=a.end, points=a.points, seed=a.seed, progress=progress,
                   write=not a.no_save)
    progress.finish()
    for n in o.notes:
        print(f"driftsheet: warning: {n}", file=sys.stderr)
    if a.report:
        from ..outputs.window_page import save_window_pdf
        save_atomic(lambda f: save_window_pdf(o.window, o.about, f, a.book.name, written_stamp(a.book)), a.report)
    if a.json:
        print(json.dumps(jsonable(o.to_dict()), indent=1, allow_nan=False))
    elif not a.quiet:
        print(window_summary(o))
    return 0


def window_summary(o) -> str:
    """The window as a table for the terminal."""
    from ..model.window import JUDGED_LABELS, NOMINAL_DESCENT, p_descent
    from ..model.wording import passes_words
    from ..workbook.layout import WINDOW_SHEET
    combined = o.window.combined
    lines = [f"driftsheet {__version__}: launch window of {counted(len(o.window.hours), 'hour')}, "
             f"{passes_words(o.points, flown_passes(o.window.hours))} an hour, "
             f"seed {o.seed}" + ("; P(outside) of all descents, weighted by the failure modes' chances" if combined
                                 else "")]
    about = dict(o.about)
    lines += [f"{key:<18} {about[key]}" for key in JUDGED_LABELS[:3] if about.get(key)]   # the modes: in the line above
    # each figure names its descent: the touchdown and the radius the nominal's, P(outside) perhaps all descents'
    lines += [f"{'':<27} {'-- ' + NOMINAL_DESCENT + ' --':>21} {p_descent(combined):>31}",
              f"{'Valid time (UTC)':<18} {'wind mph':>8} {'touchdown m':>11} {'99.7 % m':>9} "
              f"{'P(outside) (95 % interval)':>31} {'model':>8}  advice"]
    for h in o.window.hours:
        if not h.ok:
            lines.append(f"{h.valid_time:<18} missing: {h.missing}")
            continue
        r = h.risk
        p = band(r.p, r.ci_low, r.ci_high, h.result.p_places) if r else "—"
        mark = "  <- best" if h is o.window.best else ("  <- least bad, not GO" if h is o.window.least_bad else "")
        wind = h.wind_text(8)
        star = "*" if h in o.window.beyond_radius else " "
        lines.append(f"{h.valid_time:<18} {wind} {h.touchdown_range_m:>11,.0f} "
                     f"{h.radius_997_m:>8,.0f}{star} {p:>31} {h.model:>8}  "
                     f"{h.verdict_text if h.verdict else '—'}{mark}")
    if any(h.ok for h in o.window.hours) and not any(h.risk for h in o.window.hours if h.ok):
        lines.append("(no range boundary: no P(outside) in any hour; the 99.7 % radius is round the pad)")
    if o.window.beyond_radius_note():
        lines.append(o.window.beyond_radius_note())
    lines.append(f"Best hour   {o.window.best.valid_time if o.window.best else 'none'}: {o.window.why}")
    if o.output:
        lines.append(f"Written to the '{WINDOW_SHEET}' sheet of {o.output}")
    return "\n".join(lines)
