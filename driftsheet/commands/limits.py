"""``driftsheet limits BOOK``: the highest apogee this rocket may fly in today's winds, by
hour with ``--hours``, and the best pad in the launch area, on a "Limits" sheet (docs/MODEL.md
"Altitude limits and the best launch point").

The book is read once. Every trial has the book's seed: an hour under the forecast error model
(or the ensemble) is swept, every apogee at once (:mod:`driftsheet.model.sweep`); under the
paper's models each trial is a direct run (:mod:`driftsheet.model.limits`). Only the Limits
sheet is written.
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from .. import __version__, utc
from ..errors import DriftsheetError, InputError, option_expected
from ..model.decision import configured_model
from ..model.geo import to_east_north, to_latlon
from ..model.inputs import Inputs
from ..model.limits import (
    BOOK_WINDS,
    RESOLUTION_FT,
    STEP_FT,
    TRIAL_START_POINTS,
    BestPad,
    Limit,
    apogee_limit,
    best_pad,
    headline,
    risk_of,
    sweep_apogees,
)
from ..model.montecarlo import new_seed
from ..model.rso import Boundary, launch_area_from_inputs
from ..model.simulate import age_warning, check_warnings, simulate
from ..model.surface import over_limit_wind
from ..model.sweep import Draws, Sweep, sweepable
from ..model.wind import WindProfile
from ..utc import past_note
from ..workbook import layout as L
from ..workbook.flown import HOURLY_KEYS, flown_inputs
from ..workbook.forecast_sheets import winds_of_book
from ..workbook.limits_sheet import limits_sheet
from ..workbook.stale import mark_changed_inputs
from ..workbook.writer import write_owned_sheets
from .arguments import book_or_nothing, book_parser
from .book import BookRun, open_run
from .console import Progress, jsonable
from .window import (
    age_at_launch,
    age_words,
    hours_asked,
    judged_facts,
    plan_hours,
    said_facts,
    said_once,
    stored_hours,
    unused_age,
)


@dataclass
class LimitsOutcome:
    rows: list[tuple[str | None, Limit]]
    best: BestPad | None
    best_limit: Limit | None
    output: Path | None
    seed: int
    notes: list[str] = field(default_factory=list)
    result: object = None            # the first hour's run at the book's apogee (the maps; the best pad's search)
    area: Boundary | None = None     # the launch area, metres from today's pad
    about: list = field(default_factory=list)   # the Limits sheet's facts (model, threshold, passes, ...)
    apogee_ft: float = 0.0           # the book's apogee (ft AGL), at which the banner is judged
    result_hour: str | None = None   # whose winds ``result`` flew (None: the book's)

    def to_dict(self) -> dict:
        return dict(limits=[dict(valid_time=t, **lim.to_dict()) for t, lim in self.rows],
                    best_pad=self.best.to_dict() if self.best else None,
                    best_pad_limit=self.best_limit.to_dict() if self.best_limit else None,
                    seed=self.seed, output=str(self.output) if self.output else None, warnings=list(self.notes),
                    about={k: v for k, v in self.about})


def top_agl_ft(inp) -> float:
    """The highest apogee (ft AGL) the winds describe: the F214's top row above the site."""
    return max(r.alt_kft for r in inp.f214_input) * 1000.0 - inp.launch_alt_ft


def run_limits(path: Path | str, out: Path | str | None = None, *, hours: bool = False, start: str | None = None,
               end: str | None = None, points=None, seed=None, area_radius_m: float | None = None,
               step_ft: float = STEP_FT, write: bool = True, now=None, progress=None,
               need_area: str | None = None) -> LimitsOutcome:
    """The apogee bands of the book's flight (by hour with ``hours``, or ``start``/``end``), the
    best pad in its launch area (or a circle of ``area_radius_m``) and the limit there, on the
    Limits sheet; ``progress(done, total)`` after each hour and the best pad. ``need_area``:
    the options that draw the launch area (refused before the search where there is none)."""
    with open_run(path, out, points=points, seed=seed, write=write) as run:
        inp = limits_inputs(run)
        area = launch_area(inp, area_radius_m, need_area)
        hourly = bool(hours or start or end)
        plans, forecast, ensemble = planned_hours(run, inp, hourly, start, end, now)
        cautious = inp.advice_rule == "cautious"
        done = fly_hours(run, plans, cautious, step_ft, progress)
        result = first = best = best_limit = None
        if plans:   # the first hour flown at the book's apogee: the page's map, and the best pad's search
            first = done.flown[0] if done.flown else (0, plans[0], None)
            result = first_hour_run(first, done, cautious, area)
        if area.kind != "none" and done.flown:
            best, best_limit = best_pad_and_limit(run, inp, area, area_radius_m, first, done.rows, result, cautious,
                                                  step_ft)
        elif area.kind != "none":
            run.notes.append("every hour is over the surface-wind limit: no pad of the launch area is GO at any "
                             "apogee, and no best pad was searched")
        if progress:
            progress(len(plans) + 1, len(plans) + 1)
        run.notes += said_once(done.warned)
        about = limits_facts(run, inp, plans, done, hourly, forecast, ensemble, best_limit, cautious)
        run.notes += write_owned_sheets(run.pkg, [limits_sheet(done.rows, about, best)], run.path.name,
                                        flown={L.LIMITS_SHEET: flown_inputs(inp, HOURLY_KEYS if hourly else ())})
        run.notes += mark_changed_inputs(run.pkg, inp, run.write)   # Results, a window, limits of other inputs
        run.save()
    return LimitsOutcome(done.rows, best, best_limit, run.target if write else None, inp.seed, run.notes,
                         result, area if area.kind != "none" else None, about, inp.apogee_ft,
                         first[1][0] if first else None)


#: One hour's plan: its valid time (None: the book's winds), its inputs, its ensemble and its wind source.
Plan = tuple["str | None", Inputs, Any, Any]


@dataclass
class HoursFlown:
    """Every planned hour's limit (or why it has none), in order, and what the facts and the
    best pad's search need of them."""

    rows: list[tuple[str | None, Limit]] = field(default_factory=list)
    models: list[tuple[str | None, str, str]] = field(default_factory=list)  # the first hour flown: hour, model key, name
    warned: list[tuple[str | None, list[str]]] = field(default_factory=list)  # each hour's trials' warnings
    flown: list[tuple[int, Plan, Any]] = field(default_factory=list)  # the hours not ruled out: (row, plan, sweep)


def limits_inputs(run: BookRun) -> Inputs:
    """The book's inputs, its seed drawn now where it has none (every trial flies it), checked
    for what limits need: a typed apogee to raise, and a range to stay inside."""
    if run.inp.ascent:
        raise DriftsheetError(f"{run.path.name}: ascent is yes: the apogee is flown, so there is no typed apogee "
                              f"for limits to raise; set ascent to no for the limits (driftsheet tilt searches the "
                              f"rod instead)")
    inp = run.inp.replace(seed=run.inp.seed if run.inp.seed is not None else new_seed())
    if inp.range_radius_m is None and not inp.range_polygon:
        place = run.book.locator.place
        raise DriftsheetError(f"{run.path.name}: {place('range_radius_m')} is blank and so is the "
                              f"{place('range_polygon')}: the limits are where P(outside) reaches the threshold, "
                              f"so they need the range's radius (m from the pad) or its boundary polygon. "
                              f"Nothing was written")
    return inp


def launch_area(inp: Inputs, area_radius_m: float | None, need_area: str | None) -> Boundary:
    """Where a pad may be: a circle of --area-radius round today's pad, else the book's launch
    area; an option that draws it (``need_area``) is refused where there is none."""
    area = (Boundary("radius", radius_m=area_radius_m) if area_radius_m is not None
            else launch_area_from_inputs(inp, to_east_north))
    if need_area and area.kind == "none":
        raise DriftsheetError(f"option {need_area} draws the best pad: give a launch area (--area-radius, or "
                              f"launch_area_radius_m or the launch area polygon in the book). Nothing was written")
    return area


def planned_hours(run: BookRun, inp: Inputs, hourly: bool, start, end, now) -> tuple[list[Plan], Any, Any]:
    """The hours to fly: every stored hour asked for (``hourly``), each with its own inputs,
    or the book's winds alone; with the stored forecast and ensemble (None without hours)."""
    if not hourly:
        source, ensemble, wind_notes = winds_of_book(run.path, run.data, inp, run.book.locator, run.owned_sheets,
                                                     at=now)
        run.notes += wind_notes
        return [(None, inp, ensemble, source)], None, ensemble
    forecast, ensemble = stored_hours(run, "the limits by hour fly")
    asked = hours_asked(forecast, start, end, now, run.path.name)
    past = past_note(asked, now or utc.now(), source=forecast.provenance.get("Source"))
    if past:
        run.notes.append(past)
    plans = []
    for p in plan_hours(inp, forecast, ensemble, asked, run.book.locator.room(L.F214_AREA.key)):
        if p.inputs is None:
            run.notes.append(f"{p.hour}: {p.missing}; no limit for this hour")
        else:
            plans.append((p.hour, p.inputs, p.ensemble, p.source))
    return plans, forecast, ensemble


def fly_hours(run: BookRun, plans: list[Plan], cautious: bool, step_ft: float, progress) -> HoursFlown:
    """Each hour's apogee limit, the passes' draws the same every hour (the same seed); an hour
    over the surface-wind limit is stopped, not flown."""
    done = HoursFlown()
    draws = Draws()
    total = len(plans) + 1   # each hour, then the best pad
    for k, (hour, hinp, ens, src) in enumerate(plans):
        wind = over_limit_wind(hinp)
        if wind:
            done.rows.append((hour, Limit(stopped=wind, brief=over_limit_wind(hinp, brief=True),
                                          threshold=hinp.outside_threshold_pct / 100)))
        else:
            done.warned.append((hour, []))
            try:
                lim, sw, model = _hour_limit(hinp, ens, src, cautious, step_ft, draws, done.warned[-1][1])
            except InputError as e:
                raise run.error(e) from None
            if not done.models:
                done.models.append((hour, *model))
            done.flown.append((len(done.rows), (hour, hinp, ens, src), sw))
            done.rows.append((hour, lim))
        if progress:
            progress(k + 1, total)
    return done


def first_hour_run(first: tuple[int, Plan, Any], done: HoursFlown, cautious: bool, area: Boundary):
    """The first hour flown (or the first planned) at the book's apogee, its passes kept for the
    best pad's search; its warnings join that hour's, said once with them."""
    _, (hour, hinp, ens, src), _ = first
    result = simulate(hinp, ensemble=ens, wind_source=src, compare_models=cautious, keep_passes=area.kind != "none")
    mine = next((w for h, w in done.warned if h == hour), None)
    if mine is None:
        done.warned.append((hour, list(result.warnings)))
    else:
        mine += [w for w in result.warnings if w not in mine]
    return result


def best_pad_and_limit(run: BookRun, inp: Inputs, area: Boundary, area_radius_m: float | None, first, rows,
                       result, cautious: bool, step_ft: float) -> tuple[BestPad, Limit]:
    """The best pad of the launch area in the first hour flown's winds, placed on the map where
    the book has a site, and the apogee limit there."""
    i, (hour, hinp, ens, src), sw = first
    area_key = "launch_area_radius_m" if inp.launch_area_radius_m is not None else "launch_area_polygon"
    try:
        best = best_pad(result, area, area_key=area_key if area_radius_m is None else "--area-radius")
    except InputError as e:
        raise run.error(e) from None
    best = replace(best, winds=f"the winds of {hour}" if hour else BOOK_WINDS)
    if not best.here_in_area:
        run.notes.append(f"today's pad is outside the launch area ({area.describe()}): the best pad is "
                         f"inside it, and 'here' is today's pad")
    if inp.has_site:
        la, lo = to_latlon(inp.launch_lat_deg, inp.launch_lon_deg, [best.east_m], [best.north_m])
        best = replace(best, lat_deg=float(la[0]), lon_deg=float(lo[0]))
    # the pad's own limit: the hour's where the pad stays, else every trial flown again with the landings
    # shifted there (a moved pad stands in the same wind)
    today = rows[i][1]
    return best, today if best.stays else _limit_at_pad(hinp, ens, src, cautious, best, step_ft, sw)


def limits_facts(run: BookRun, inp: Inputs, plans: list[Plan], done: HoursFlown, hourly: bool, forecast, ensemble,
                 best_limit: Limit | None, cautious: bool) -> list:
    """What the Limits sheet (and the console) says of the search: the winds, the error model,
    the passes and seed, what is held, the verdict, the forecast's age, the notes."""
    rows = done.rows
    about = [("Book", run.path.name),
             ("Winds", plans[0][3].describe() + (", and each later hour's stored profile"
                                                 if hourly and len(plans) > 1 else "")
              if plans else ""),
             ("Error model", _model_fact(done.models, rows, hourly and len(plans) > 1, cautious)),
             *judged_facts(inp),
             ("Passes, seed", (f"{inp.points:,} passes a trial" if isinstance(inp.points, int) else
                               f"{TRIAL_START_POINTS:,} passes a trial to start, as points is {inp.points}")
              + f" (doubled until it decides), seed {inp.seed}"),
             ("Held as typed", f"main at {inp.main_ft:,.0f} ft AGL" + (" (motor ejection: at apogee)"
                                                                      if inp.motor_ejection else
                                                                      " (at apogee in trials below it)")
              + ", the chutes, the winds"),
             ("Search", _search_fact(rows)),
             ("Verdict", headline(rows, inp.apogee_ft)[1] if rows else ""),
             ("Limit's uncertainty", next(((f"{t}: " if t else "") + lim.uncertainty() for t, lim in rows
                                           if lim.uncertainty()), ""))]
    about.append(("Forecast age", age_words(inp, forecast, ensemble) if hourly else
                  age_at_launch(inp) + unused_age(configured_model(inp, ensemble is not None).key)))
    if best_limit is not None:
        about.append(("Limit at the best pad", best_limit.describe()))
    if run.notes:
        about.append(("Notes", "; ".join(run.notes)))
    return said_facts(about)


#: How each error model of a limits table by hour changes from hour to hour.
HOURLY_CHANGE = {"forecast": "its σ deep grows with each later hour's age",
                 "ensemble": "each later hour flies its own hour's members"}


def _model_fact(models: list[tuple[str | None, str, str]], rows, several_hours: bool, cautious: bool) -> str:
    """The limits' error model in words: the first hour flown's deciding model in full, naming
    that hour (its σ deep is of its own age), and how it changes in later hours (the paper's
    model does not), or why there is none (no trial flown)."""
    if not models:
        return ("none: no trial was flown (the surface wind is over the limit in every hour)"
                if rows and all(not lim.trials for _, lim in rows) else "")
    hour, key, name = models[0]
    change = HOURLY_CHANGE.get(key)
    first = f", in {hour}, the first hour flown" if hour and several_hours else ""
    return (name + (first + (f" ({change})" if change else "") if first else "")
            + ("; advice_rule cautious: each trial follows the most cautious of the error models, named with it"
               if cautious else ""))


def _search_fact(rows) -> str:
    """How the apogees were searched: the first hour flown's search, in words."""
    return next((lim.search_words() for _, lim in rows if lim.trials), "")


def _hour_limit(inp, ens, src, cautious: bool, step_ft: float, draws: Draws, warnings: list[str]):
    """One hour's limit: swept where its deciding model allows (every apogee at once), else
    trial by trial in direct runs; its sweep (or None) and its deciding model (key, name)."""
    top = top_agl_ft(inp)
    if sweepable(inp, ens, cautious):
        wind = WindProfile.from_rows(inp.f214_input)
        sw = Sweep(inp, wind, ens, sweep_apogees(top, step_ft, RESOLUTION_FT, inp.apogee_ft), draws=draws)
        warnings += check_warnings(inp, wind)   # as a direct run at the book's apogee warns
        late = age_warning(inp, sw.model, False, src)
        if late:
            warnings.append(late)
        lim = apogee_limit(inp, None, top, step_ft=step_ft, sweep=sw, book_ft=inp.apogee_ft)
        return lim, sw, (sw.model.key, sw.model.name)
    model: list[tuple[str, str]] = []

    def fly(i):
        r = simulate(i, ensemble=ens, wind_source=src, compare_models=cautious)
        if not model:
            model.append((r.decision.driver.model.key, r.decision.driver.model.name) if r.decision else
                         (inp.error_model, r.model))
        warnings.extend(r.warnings)
        return r
    lim = apogee_limit(inp, fly, top, step_ft=step_ft, book_ft=inp.apogee_ft)
    return lim, None, model[0]


def _limit_at_pad(inp, ens, src, cautious, best: BestPad, step_ft: float, sw) -> Limit:
    """The apogee limit with the pad moved to ``best``: every trial's landings shifted (the
    hour's sweep, where it was swept)."""
    shift = (best.east_m, best.north_m)
    top = top_agl_ft(inp)
    if sw is not None:
        return apogee_limit(inp, None, top, step_ft=step_ft, sweep=sw, shift=shift, book_ft=inp.apogee_ft)

    def fly(i):
        return simulate(i, ensemble=ens, wind_source=src, compare_models=cautious, keep_passes=True)
    return apogee_limit(inp, fly, top, step_ft=step_ft, risk=lambda r: risk_of(r, *shift), book_ft=inp.apogee_ft)


def parser() -> argparse.ArgumentParser:
    p = book_parser("limits", "The highest apogee whose P(outside) stays under the threshold in today's "
                      "winds (by hour with --hours), and the best pad in the launch area. Writes a 'Limits' sheet.",
                      "the driftsheet workbook (.xlsx/.xlsm) with a range boundary", no_save=True)
    p.add_argument("--hours", action="store_true", help="a limit for every hour stored on the Forecast sheet")
    p.add_argument("--from", dest="start", metavar="TIME", help="first hour, ISO 8601 UTC (implies --hours)")
    p.add_argument("--to", dest="end", metavar="TIME", help="last hour, ISO 8601 UTC (implies --hours)")
    p.add_argument("--points", help="passes a trial (doubled until it decides; default the book's)")
    p.add_argument("--seed", help="random seed, the same for every trial (overrides the workbook)")
    p.add_argument("--step-ft", default="500", help="apogee steps the user can fly (default 500 ft)")
    p.add_argument("--area-radius", help="the launch area: pads within this many m of today's (default the book's "
                                         "launch_area_radius_m or launch area polygon)")
    p.add_argument("--json", action="store_true", help="print the limits as JSON")
    p.add_argument("--kml", type=Path, metavar="FILE", help="also save a KML map with the launch area and the best pad")
    p.add_argument("--geojson", type=Path, metavar="FILE", help="also save a GeoJSON map of the same")
    p.add_argument("--report", type=Path, metavar="PDF", help="also save the limits page: the limits, the trials, "
                                                              "and the map with the launch area and the best pad")
    return p


def run(a) -> int:
    from ..workbook.targets import check_targets, outputs
    check_targets(book_or_nothing(a) + outputs(a.book, kml=a.kml, geojson=a.geojson, report=a.report), a.force)
    step, radius = search_options(a)
    progress = Progress(enabled=not a.quiet, unit="hours")
    o = run_limits(a.book, a.output, hours=a.hours, start=a.start, end=a.end, points=a.points, seed=a.seed,
                   area_radius_m=radius, step_ft=step, write=not a.no_save, progress=progress,
                   need_area="/".join(o for o, v in (("--kml", a.kml), ("--geojson", a.geojson)) if v) or None)
    progress.finish()
    for n in o.notes:
        print(f"driftsheet: warning: {n}", file=sys.stderr)
    save_maps_and_page(a, o)
    if a.json:
        print(json.dumps(jsonable(o.to_dict()), indent=1))
        return 0
    print("\n".join(limits_lines(o)))
    return 0


def search_options(a) -> tuple[float, float | None]:
    """--step-ft and --area-radius, checked by their rules: (the apogee step in ft, the launch
    area's radius in m or None for the book's)."""
    from ..errors import InputError
    from ..model.rules import between
    try:
        step = between(100, 10_000).convert("step_ft", a.step_ft, "ft")
        radius = None if a.area_radius is None else between(1, 100_000).convert("area_radius", a.area_radius, "m")
    except InputError as e:
        raise DriftsheetError(f"option --{e.key.replace('_', '-')} {e.problem}; "
                              f"expected {option_expected(e.expected)}") from None
    return step, radius


def save_maps_and_page(a, o: LimitsOutcome) -> None:
    """The --kml and --geojson maps (the launch area and the best pad) and the --report page."""
    from ..workbook.safe_io import save_atomic
    from ..workbook.targets import written_stamp
    if a.kml or a.geojson:   # a launch area is there: run_limits refused before the search without one
        from ..outputs import maps
        if a.kml:
            save_atomic(maps.kml(o.result, a.book.stem, o.best, o.area, written_stamp(a.book)).encode("utf-8"), a.kml)
        if a.geojson:
            save_atomic(maps.geojson(o.result, o.best, o.area, written_stamp(a.book)).encode("utf-8"), a.geojson)
    if a.report:
        from ..outputs.limits_page import save_limits_pdf
        save_atomic(lambda f: save_limits_pdf(o, o.about, f, a.book.name, written_stamp(a.book)), a.report)


def limits_lines(o: LimitsOutcome) -> list[str]:
    """The limits for the terminal: the search's facts, a line an hour (a reason many hours
    share said once, below them), the verdict, the best pad."""
    from ..model.window import JUDGED_LABELS
    about = dict(o.about)
    models = list(dict.fromkeys(t.model for _, lim in o.rows for t in lim.trials))
    lines = [f"driftsheet {__version__}: apogee limits, seed {o.seed}, "
             + (f"{models[0]} model" if len(models) == 1 else
                f"the {' or '.join(models)} model, the most cautious in each trial (advice_rule cautious)" if models
                else "no trial flown")]
    lines += [f"{key:<18} {about[key]}" for key in ("Winds", "Error model", "Forecast age", *JUDGED_LABELS[:2], "Search")
              if about.get(key)]
    lines += hour_lines(o.rows)
    if about.get("Verdict"):
        lines.append(about["Verdict"])
    uncertain = about.get("Limit's uncertainty")
    if uncertain:
        lines.append(f"The limit's uncertainty: {uncertain}")
    if o.best:
        lines.append(f"Best pad           {o.best.describe()}{o.best_limit.there()}")
    if o.output:
        lines.append(f"Written to the 'Limits' sheet of {o.output}")
    return lines


def hour_lines(rows: list[tuple[str | None, Limit]]) -> list[str]:
    """A line an hour; a reason many hours share is said once, below them, each hour naming it
    by its number (one reason of every undecided hour: said once, unnumbered)."""
    each = [(t, lim.describe(), f" ({lim.why_undecided()})" if lim.undecided else "") for t, lim in rows]
    whys = [w for _, _, w in each if w]
    shared = {w: i for i, w in enumerate(dict.fromkeys(w for w in whys if whys.count(w) > 1), start=1)}
    one = len(shared) == 1 and len(set(whys)) == 1
    lines = []
    for t, text, why in each:
        if why in shared:
            text = text.replace(why, "" if one else f" (reason {shared[why]})")
        lines.append(f"{t or BOOK_WINDS:<18} {text}")
    for why, i in shared.items():
        lines.append(f"{'Undecided' if one else f'Reason {i}':<18} {why.strip(' ()')}"
                     + (", at every hour undecided above" if one else ""))
    return lines
