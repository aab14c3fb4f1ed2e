"""``driftsheet BOOK``: one run on a workbook (read, simulate, write back, save), or on a JSON
file of input keys (the workbook's defined names): simulate, and with ``-o`` a results
workbook made from the template.

A run whose only output is JSON builds no sheet and draws nothing: the workbook modules are
imported only when a workbook is written. The user's file is only replaced, atomically, once
the run has succeeded; any error leaves it byte-identical.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Callable

from .. import __version__
from . import SUBCOMMANDS
from ..errors import DriftsheetError, FileProblem, InputError
from ..model.inputs import Inputs, legacy_error_model, upgrade_keys
from ..model.simulate import simulate
from ..model.wording import level_pct, pct_interval
from ..model.wording import pct_band as band
from ..workbook.design_sheet import read_design, rocket_source
from ..workbook.forecast_sheets import foreign_sheet_notes, winds_of_book
from ..workbook.layout import run_info
from ..workbook.plan import build_plan
from ..workbook.reader import passes_source
from ..workbook.stale import mark_changed_inputs
from ..workbook.tilt_sheet import read_tilt
from ..workbook.writer import ownership_notes, write_plan
from .arguments import NO_SAVE_HELP, book_or_nothing, force_option, quiet_option
from .book import book_ascent, open_run
from .console import Progress, jsonable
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


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="driftsheet",
        usage="driftsheet BOOK [options]\n       driftsheet {" + ",".join(SUBCOMMANDS) + "} ... (each with --help)",
        description="Predict where a high-power rocket lands after apogee (Monte-Carlo descent through 100 ft "
                    "slices, driven by the Met Office F214). Results are written back into the workbook.",
        epilog="Other commands: `driftsheet new PATH` writes a template (`--flights` for recorded flights); "
               "`driftsheet flight TRACK... -o FLIGHTS.xlsx` reads recorded GPS tracks into one; `driftsheet verify "
               "FLIGHTS.xlsx` judges every error model on them; `driftsheet calibrate FLIGHTS.xlsx` fits the model "
               "to them; `driftsheet macros "
               "BOOK.xlsm` puts back the VBA project and the Press to Run button; `driftsheet wind BOOK` fetches the "
               "forecast winds; `driftsheet window BOOK` finds the safest hour of a launch window; `driftsheet limits BOOK` "
               "the highest apogee and the best pad; `driftsheet import DESIGN BOOK` the rocket from an OpenRocket "
               "or RockSim design (or a RASP .eng motor for the ascent); `driftsheet ascent BOOK` flies the ascent in the "
               "book's winds; `driftsheet tilt BOOK` finds the rod tilt that keeps the landings in the range. Exit codes: 0 ok, 1 input or file "
               "error, 2 usage.")
    p.add_argument("book", type=Path, help="the workbook (.xlsx/.xlsm) or a JSON file of inputs")
    p.add_argument("-o", "--output", type=Path, help="write the results here and leave BOOK untouched")
    force_option(p)
    p.add_argument("--points", help="number of randomised passes, or auto (overrides the workbook)")
    p.add_argument("--seed", help="random seed, a whole number 0 or more (overrides the workbook)")
    p.add_argument("--allow-many-points", action="store_true", help="allow more than 10,000,000 points")
    p.add_argument("--json", action="store_true", help="print the results as JSON on stdout")
    p.add_argument("--no-save", action="store_true", help=NO_SAVE_HELP)
    p.add_argument("--plot", type=Path, metavar="PNG", help="also save a picture of the scatter and wind profile")
    p.add_argument("--report", type=Path, metavar="PDF", help="also save the one-page RSO report")
    p.add_argument("--basemap", type=Path, metavar="PICTURE",
                   help="draw the report's map over this local PNG or JPEG, placed by its world file beside it "
                        "(.pgw, .jgw or .wld, in WGS84 degrees); needs --report and the launch site; never fetched")
    p.add_argument("--kml", type=Path, metavar="FILE", help="also save a KML map (needs the launch site lat/lon)")
    p.add_argument("--geojson", type=Path, metavar="FILE", help="also save a GeoJSON map (needs the launch site)")
    quiet_option(p)
    p.add_argument("--version", action="version", version=f"driftsheet {__version__}")
    return p


def run(a) -> int:
    from ..workbook.safe_io import save_atomic
    from ..workbook.targets import written_stamp
    _check_outputs(a)
    site_check, placed = _basemap(a)
    progress = Progress(enabled=not a.quiet)
    kw = dict(points=a.points, seed=a.seed, progress=progress, allow_many_points=a.allow_many_points,
              need_site=bool(a.kml or a.geojson or a.basemap), site_check=site_check)
    if a.book.suffix.lower() == ".json":
        outcome = run_json(a.book, a.output, **kw)
    else:
        outcome = run_book(a.book, a.output, write=not a.no_save, **kw)
    progress.finish()
    result = outcome.result
    for w in result.warnings + outcome.notes:
        print(f"driftsheet: warning: {w}", file=sys.stderr)
    if a.plot:
        from ..outputs.figures import overview_figure, plt
        fig = overview_figure(result)
        try:
            save_atomic(lambda f: fig.savefig(f, format="png", dpi=110, metadata={"Comment": written_stamp(a.book)}),
                        a.plot)
        finally:
            plt.close(fig)
    if a.report:
        from ..outputs.rso_page import save_report_pdf
        save_atomic(lambda f: save_report_pdf(result, outcome.run.at, f, a.book.name, placed.get("basemap"),
                                              written_stamp(a.book)), a.report)
    for path, kind in ((a.kml, "kml"), (a.geojson, "geojson")):
        if path:
            from ..outputs import maps
            stamp = written_stamp(a.book)
            text = maps.kml(result, a.book.stem, stamp=stamp) if kind == "kml" else maps.geojson(result, stamp=stamp)
            save_atomic(text.encode("utf-8"), path)
    if a.json:
        d = outcome.data()
        d["output"] = str(outcome.output) if outcome.output else None
        print(json.dumps(jsonable(d), indent=1, allow_nan=False))
    elif not a.quiet:
        print(summary(result, outcome.output))
    return 0


def advice_line(result) -> str | None:
    """The advice with the figure that decides it: the model, P(outside) with its interval,
    and the threshold (or the surface wind over its limit)."""
    from ..model.decision import WIND_NO_GO_HEAD, advice_head
    d = result.decision
    if not d:
        return None
    r = d.driver
    rule = (f"the most cautious of {len(d.risks)} models, as advice_rule is cautious" if d.rule == "cautious"
            else "the book's error model")
    what = "of all descents, weighted by their chances," if r.combined else "of landings"
    figure = (f"{band(r.p, r.ci_low, r.ci_high, d.places)} {what} outside under {r.model.short} ({rule}), threshold "
              f"{level_pct(d.threshold)}")
    if r.calibration is not None:   # the interval decided on, and the range the calibration allows beside it
        figure += (f"; decided on that Monte-Carlo interval, the calibration allowing "
                   f"{r.calibration.text(d.places)}")
    if d.wind_over_limit:
        return (f"Advice      {WIND_NO_GO_HEAD}: the surface wind, {d.surface.mph_text(d.surface_wind_limit_mph)} "
                f"mph, is over the {d.surface_wind_limit_mph:g} mph limit; besides, {figure}; advice, not a guarantee")
    unchecked = "" if d.surface.known else "; no surface wind is known: measure it at the pad"
    return (f"Advice      {advice_head(d.verdict, d.surface, d.surface_wind_limit_mph)}: {figure}{unchecked}; advice, "
            f"not a guarantee")


def summary(result, output) -> str:
    """The run in a few lines for the terminal: the advice and its deciding figure first,
    then every distance the RSO reads from the pad; the paper's sub-apogee figures on a line
    of their own."""
    td, sc, rso = result.touchdown, result.scatter, result.rso
    ps = rso.pad_stats
    el = ps.ellipses[-1]
    lines = [f"driftsheet {__version__}: {sc.points:,} passes, seed {result.seed}, {result.model}",
             f"Winds       {result.wind_source.describe()}"]
    if result.apogee_point.flown:
        lines.append(f"Apogee      {result.apogee_point.describe()}")
    advice = advice_line(result)
    if advice:
        lines.append(advice)
    note = result.decision.figures_note("the figures below") if result.decision else ""
    if note:
        lines.append(f"            {note} ('By model' gives each)")
    whose = "the nominal descent (every chute opens): " if result.failures_set else ""
    lines += [
        f"From pad    {whose}touchdown {rso.touchdown_range_m:,.0f} m at {rso.touchdown_bearing_deg:.0f}° true (mean pass); "
        f"landings {ps.range_m.mean:,.0f} m, σ {ps.range_m.sd:,.0f} m; 99.7 % ellipse {el.semi_major_m:,.0f} × "
        f"{el.semi_minor_m:,.0f} m (semi-axes), {el.axis_words()}",
        f"            99.7 % of landings within {rso.radii[0.997]:,.0f} m of the pad; descent {td.descent_time_s:.0f} s; "
        f"landing {td.landing_speed_ms:.2f} m/s",
    ]
    if rso.outside is None:
        lines.append("            no range boundary: P(outside) not computed")
    sw, limit = result.surface, result.inputs.surface_wind_limit_mph
    wind = (f"surface wind {sw.describe(limit)}; limit {limit:g} mph" if sw.known else
            f"surface wind not known ({sw.source}): the {limit:g} mph limit was not checked")
    lines.append(f"For the RSO {wind}")
    lines.append(f"            landing energy {rso.energy_advice}")
    lines += failure_mode_lines(result) + model_lines(result)
    lines.append(f"Sub-apogee  the paper's figures, from the point under apogee: touchdown {td.range_m:,.0f} m at "
                 f"{td.bearing_deg:.0f}° true; landings {sc.range_m.mean:,.0f} m, σ {sc.range_m.sd:,.0f} m "
                 f"(±3σ {sc.range_m.band_text()}), bearing {sc.bearing_deg.mean:.1f}°, σ {sc.bearing_deg.sd:.1f}°, "
                 f"every landing {sc.bearing_deg.arc_text()}")
    if output:
        lines.append(f"Results written to {output}")
    return "\n".join(lines)


def failure_mode_lines(result) -> list[str]:
    """Each failure mode flown: its chance, where its mean pass lands and its P(outside); the
    nominal descent's own risk where the lines above it are the nominal's; the combined P(outside)."""
    lines = []
    nominal = result.modes[0]
    if result.combined and nominal.outside:   # the lines above are the nominal descent's: its own chance and risk
        n = nominal.outside
        lines.append(f"If all opens (the nominal descent), {nominal.mode.chance}: P(outside) "
                     f"{band(n.p, n.ci_low, n.ci_high, result.p_places)}")
    for o in result.modes[1:]:
        risk = ""
        if o.outside:
            risk = f"; P(outside) {band(o.outside.p, o.outside.ci_low, o.outside.ci_high, result.p_places)}"
        lines.append(f"If {o.mode.describe().lower()}, {o.mode.chance}: touchdown {o.pad_range_m:,.0f} m at "
                     f"{o.pad_bearing_deg:.0f}° true from the pad, {o.touchdown.descent_time_s:.0f} s, "
                     f"{o.touchdown.landing_speed_ms:.1f} m/s, {o.energy.mean_pass_j:,.0f} J{risk}")
    if result.combined:
        c = result.combined
        lines.append(f"Combined    P(outside) of all descents, weighted by their chances: "
                     f"{band(c.p, c.ci_low, c.ci_high, result.p_places)}" + (f"; {c.left_out}" if c.left_out else ""))
    return lines


def model_lines(result) -> list[str]:
    """P(outside) under each error model judged, with the calibration's range beside it, and
    the ensemble members' count."""
    lines = []
    d = result.decision
    if d:
        lines.append("By model    " + "; ".join(f"{r.model.short} {band(r.p, r.ci_low, r.ci_high, d.places)}"
                                              + (f", calibration {pct_interval(r.calibration.low, r.calibration.high, d.places)}"
                                                 if r.calibration else "")
                                              for r in d.risks))
        counts = [r.member_count_text(d.places) for r in d.risks if r.member_count is not None]
        if counts:
            lines.append(f"Members     {counts[0]}")
    return lines


def _check_outputs(a) -> None:
    """Every file the run will write can be written and is a file of its own: say so
    before the passes, not after the save."""
    from ..workbook.targets import Target, check_targets, outputs
    if a.book.suffix.lower() == ".json":
        book = [Target("the inputs", a.book, written=False)] + ([Target("-o", a.output, "xlsx", source=a.book)]
                                                                 if a.output else [])
    else:
        book = book_or_nothing(a)    # with --no-save the book is only read: it may be read-only
    read = []
    if a.basemap:   # the picture and its world file are read: no output may be either
        from ..outputs.basemap_file import world_file_names
        read = [Target("--basemap", a.basemap, written=False)] + [
            Target("--basemap's world file", w, written=False) for w in world_file_names(a.basemap) if w.exists()]
    check_targets(book + read + outputs(a.book, plot=a.plot, report=a.report, kml=a.kml, geojson=a.geojson), a.force)


def _basemap(a):
    """The --basemap picture read and checked before the run, and the check that places it
    round the book's pad (before anything is written): (the check, the placed basemap's holder)."""
    if not a.basemap:
        return None, {}
    if not a.report:
        raise DriftsheetError(f"{a.basemap}: --basemap draws under the report's map: give --report PDF too. "
                              f"Nothing was written")
    from ..outputs.basemap_file import place_picture, read_picture
    picture, placed = read_picture(a.basemap), {}

    def place(inp) -> None:
        placed["basemap"] = place_picture(picture, inp.launch_lat_deg, inp.launch_lon_deg)
    return place, placed
