"""The ``driftsheet`` command.

    driftsheet BOOK.xlsx [-o OUT] [--points N] [--seed S] [--json] [--quiet]
    driftsheet INPUTS.json [-o OUT.xlsx] ...
    driftsheet new PATH.xlsx

Exit codes: 0 ok, 1 input or file error, 2 usage.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import __version__
from .errors import DriftsheetError, option_expected
from .model.wording import pct_band as band, level_pct, counted, pct_interval
from .commands.console import Progress, jsonable
from .workbook.safe_io import Signals, Terminated

USAGE_EXIT, ERROR_EXIT = 2, 1
BROKEN_PIPE_EXIT = 141   # 128 + SIGPIPE, as a shell reports a command whose reader closed the pipe
def _new(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="driftsheet new", description="Write a fresh driftsheet template workbook.")
    p.add_argument("path", type=Path, help="where to write it (.xlsx, or .xlsm with the Press to Run button)")
    p.add_argument("--force", action="store_true", help="replace an existing file")
    p.add_argument("--flights", action="store_true", help="write the layout for recorded flights (calibration)")
    p.add_argument("--example", metavar="NAME", help="write a bundled example instead: paper, cpr, motor-ejection or "
                                                     "launch-window")
    p.add_argument("--from", dest="design", type=Path, metavar="DESIGN",
                   help="fill the rocket from an OpenRocket (.ork) or RockSim (.rkt) design, as `driftsheet import` does")
    p.add_argument("--simulation", metavar="NAME", help="with --from: the design's stored simulation to take the apogee "
                                                        "and mass from (where it has several)")
    p.add_argument("--lat", help="the launch site's latitude, decimal degrees north (for `driftsheet wind` and maps)")
    p.add_argument("--lon", help="the launch site's longitude, decimal degrees east")
    p.add_argument("--alt-ft", help="the launch site's altitude, ft AMSL")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but warnings and errors")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    from .workbook.safe_io import BookLock
    from .workbook.targets import Target, check_targets
    reads = [Target("--from", a.design, written=False)] if a.design is not None else []
    check_targets([Target("the new book", a.path, "xlsx" if a.flights or a.example else "book",
                          elsewhere="give a name in a writable folder")] + reads)
    if a.path.exists() and not a.force:
        raise DriftsheetError(f"{a.path}: already exists; it was left as it is (use --force to replace it)")
    site = {k: _option(f"--{o}", v, k) for k, o, v in (("launch_lat_deg", "lat", a.lat),
                                                      ("launch_lon_deg", "lon", a.lon),
                                                      ("launch_alt_ft", "alt-ft", a.alt_ft)) if v is not None}
    if (a.lat is None) != (a.lon is None):
        raise DriftsheetError("option --lat and --lon go together: give both, or neither")
    if site and (a.flights or a.example):
        raise DriftsheetError("option --lat/--lon/--alt-ft set a new template's launch site; an example or a flights "
                              "layout has its own")
    if a.lat is not None and a.alt_ft is None:   # a real site with the paper's altitude would cut the winds wrongly
        from .model.inputs import paper_example
        from .workbook.layout import input_cell, input_sheet
        print(f"driftsheet: warning: the launch site's altitude is the paper example's "
              f"{paper_example()['launch_alt_ft']:g} ft AMSL: give --alt-ft, or type yours into sheet "
              f"'{input_sheet('launch_alt_ft')}' cell {input_cell('launch_alt_ft')} before `driftsheet wind`",
              file=sys.stderr)
    with BookLock(a.path):   # as every command that writes a book: never beside another's run on it
        return _new_book(a, site)


def _new_book(a, site: dict) -> int:
    """What `new` writes, built whole in memory and saved once, atomically: a failure (a
    design that cannot be imported) leaves the path exactly as it was."""
    from .workbook.safe_io import save_atomic
    from .workbook.template import template_bytes
    suffix = a.path.suffix.lower()
    if a.example:
        from .commands.examples import write_example
        write_example(a.example, a.path)
        if not a.quiet:
            print(f"Wrote the '{a.example}' example {a.path}: run `driftsheet {a.path}`"
                  + (f", or `driftsheet window {a.path}` for its twelve hours" if a.example == "launch-window" else ""))
        return 0
    if a.flights:
        from .workbook.flights import flights_template_bytes
        data = flights_template_bytes()
    elif suffix == ".xlsm":
        from .excel.xlsm import xlsm_template_bytes
        data = xlsm_template_bytes(inp=_site_inputs(site))
    else:
        data = template_bytes(_site_inputs(site))
    if a.design is not None and a.flights:
        raise DriftsheetError("option --from fills a new book's rocket; a flights layout has one rocket a row")
    if a.simulation is not None and a.design is None:
        raise DriftsheetError("option --simulation chooses the design's simulation: give it with --from DESIGN")
    if a.design is not None:
        _design_exists(a.design)
        from .commands.import_design import import_into
        pkg, imp = import_into(a.design, data, a.path, a.simulation)
        save_atomic(pkg.write, a.path)
        for n in imp.notes:
            print(f"driftsheet: warning: {n}", file=sys.stderr)
    else:
        save_atomic(data, a.path)
    if a.quiet:
        return 0
    if a.design is not None:
        print(f"Wrote {a.path} with the rocket from {a.design.name}: check the 'Design' sheet, then run "
              f"`driftsheet {a.path}`")
        return 0
    if a.flights:
        print(f"Wrote the flights layout {a.path}: one row per flight on 'Flights', their F214 rows on "
              f"'Flight F214', then run `driftsheet calibrate {a.path}`")
    else:
        print(f"Wrote the driftsheet template {a.path}: fill in the yellow cells, then run `driftsheet {a.path}`"
              + ("" if site else "; give --lat and --lon (or type the launch site) before `driftsheet wind`"))
    return 0


def _site_inputs(site: dict):
    """The paper's example with the launch site given on the command line (None: the
    template as committed)."""
    if not site:
        return None
    from .model.inputs import Inputs, paper_example
    return Inputs.from_dict(dict(paper_example(), **site))


def _flights_command(a, copy_name: str, work, save, summary, sheet: str) -> int:
    """What calibrate and verify share: the flights book (or JSON) ``a.flights``, its
    targets checked before the work, the result ``work(flights)`` saved into the book (or
    the ``-o`` copy) by ``save`` and printed as JSON or by ``summary``."""
    from .workbook.flights import read_flights
    from .workbook.targets import Target, check_targets
    book = a.flights.suffix.lower() == ".xlsx"
    if a.no_save:
        if a.output:
            raise DriftsheetError(NO_SAVE_WITH_O)
        targets, book = [Target("the flights", a.flights, written=False)], False
    elif a.output:
        targets = [Target("the flights", a.flights, written=False), Target("-o", a.output, "xlsx", source=a.flights)]
    elif book:
        targets = [Target("the flights book", a.flights, "xlsx", elsewhere=f"write a copy with -o {copy_name}")]
    else:
        targets = []
    check_targets(targets, a.force)  # say so now, not after the work
    target = a.output or (a.flights if book else None)
    from contextlib import nullcontext
    from .errors import InputError
    from .workbook.safe_io import BookLock
    with BookLock(target) if target else nullcontext():   # as every command that writes a book
        flights = read_flights(a.flights)
        try:
            res = work(flights)
        except InputError as e:   # about the flights as a whole (too few of them): name the file
            raise DriftsheetError(f"{a.flights.name}: {e.problem}; expected {e.expected}") from None
        if target:   # the book's other sheet, of other flights, is marked and said
            for note in save(res, a.flights if book else None, target, flights, a.flights if a.output else None):
                print(f"driftsheet: warning: {note}", file=sys.stderr)
    if a.json:
        d = res.to_dict()
        d["output"] = str(target) if target else None
        print(json.dumps(jsonable(d), indent=1))
    else:
        print(summary(res))
        if target:
            print(f"Written to the '{sheet}' sheet of {target}")
    return 0


def _flights_parser(command: str, description: str, sheet: str, verb: str) -> argparse.ArgumentParser:
    """What calibrate and verify take first: the flights, -o and --no-save."""
    p = argparse.ArgumentParser(prog=f"driftsheet {command}", description=description)
    p.add_argument("flights", type=Path, help="flights workbook (from `driftsheet flight` or `new --flights`) or JSON")
    p.add_argument("-o", "--output", type=Path, help=f"write the {sheet} sheet into a copy here")
    _force_option(p)
    p.add_argument("--no-save", action="store_true", help=f"{verb} and print, but write nothing into the flights book")
    return p


def _json_and_quiet(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--json", action="store_true", help=f"print {what} as JSON")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but warnings and errors")


def _calibrate(argv: list[str]) -> int:
    p = _flights_parser("calibrate", "Fit the error model to recorded flights: the forecast model's sigma_deep_ms "
                                     "and sigma_local_ms (and local_length_ft), or the paper's k_random and "
                                     "k_variability (and lambda).", "Calibration", "fit")
    p.add_argument("--model", choices=("forecast", "paper"), default="forecast",
                   help="the error model to fit (default forecast)")
    p.add_argument("--fit-correlation", action="store_true",
                   help="fit the length too: L of the forecast model's local part, or the paper's lambda")
    p.add_argument("--correlation-ft", default="0", help="lambda to hold fixed when not fitted (default 0)")
    p.add_argument("--tails", choices=("fit", "gaussian"), default="fit",
                   help="the forecast model's tails: fit their ν (the default), or gaussian (no tail parameter)")
    _json_and_quiet(p, "the fit")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    from .model.calibrate import fit, fit_forecast
    from .workbook.flights import save_calibration, summary
    lam = _option("--correlation-ft", a.correlation_ft, "correlation_ft")

    def work(flights):
        return (fit_forecast(flights, fit_length=a.fit_correlation, tails=a.tails) if a.model == "forecast"
                else fit(flights, fit_correlation=a.fit_correlation, correlation_ft=lam))
    return _flights_command(a, "calibrated.xlsx", work, save_calibration, summary, "Calibration")


def _option(option: str, text: str, key: str):
    """A command-line option's value, checked by the rule of the input ``key``: an error
    names the option, what it is and what would be right."""
    from .errors import InputError
    from .model.inputs import SPEC_BY_KEY
    spec = SPEC_BY_KEY[key]
    try:
        return spec.rule.convert(key, text, spec.unit)
    except InputError as e:
        raise DriftsheetError(f"option {option} {e.problem}; expected {option_expected(e.expected)}") from None


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="driftsheet",
        usage="driftsheet BOOK [options]\n       driftsheet {new,import,wind,window,limits,flight,verify,calibrate,macros} ... "
              "(each with --help)",
        description="Predict where a high-power rocket lands after apogee (Monte-Carlo descent through 100 ft "
                    "slices, driven by the Met Office F214). Results are written back into the workbook.",
        epilog="Other commands: `driftsheet new PATH` writes a template (`--flights` for recorded flights); "
               "`driftsheet flight TRACK... -o FLIGHTS.xlsx` reads recorded GPS tracks into one; `driftsheet verify "
               "FLIGHTS.xlsx` judges every error model on them; `driftsheet calibrate FLIGHTS.xlsx` fits the model "
               "to them; `driftsheet macros "
               "BOOK.xlsm` puts back the VBA project and the Press to Run button; `driftsheet wind BOOK` fetches the "
               "forecast winds; `driftsheet window BOOK` finds the safest hour of a launch window; `driftsheet limits BOOK` "
               "the highest apogee and the best pad; `driftsheet import DESIGN BOOK` the rocket from an OpenRocket "
               "or RockSim design. Exit codes: 0 ok, 1 input or file "
               "error, 2 usage.")
    p.add_argument("book", type=Path, help="the workbook (.xlsx/.xlsm) or a JSON file of inputs")
    p.add_argument("-o", "--output", type=Path, help="write the results here and leave BOOK untouched")
    _force_option(p)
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
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but warnings and errors")
    p.add_argument("--version", action="version", version=f"driftsheet {__version__}")
    return p


def advice_line(result) -> str | None:
    """The advice with the figure that decides it: the model, P(outside) with its interval,
    and the threshold (or the surface wind over its limit)."""
    from .model.decision import WIND_NO_GO_HEAD, advice_head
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
    d = result.decision
    if d:
        lines.append("By model    " + "; ".join(f"{r.model.short} {band(r.p, r.ci_low, r.ci_high, d.places)}"
                                              + (f", calibration {pct_interval(r.calibration.low, r.calibration.high, d.places)}"
                                                 if r.calibration else "")
                                              for r in d.risks))
        counts = [r.member_count_text(d.places) for r in d.risks if r.member_count is not None]
        if counts:
            lines.append(f"Members     {counts[0]}")
    lines.append(f"Sub-apogee  the paper's figures, from the point under apogee: touchdown {td.range_m:,.0f} m at "
                 f"{td.bearing_deg:.0f}° true; landings {sc.range_m.mean:,.0f} m, σ {sc.range_m.sd:,.0f} m "
                 f"(±3σ {sc.range_m.band_text()}), bearing {sc.bearing_deg.mean:.1f}°, σ {sc.bearing_deg.sd:.1f}°, "
                 f"every landing {sc.bearing_deg.arc_text()}")
    if output:
        lines.append(f"Results written to {output}")
    return "\n".join(lines)


def _macros(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="driftsheet macros",
                                description="Put back driftsheet's VBA project, code names and Press to Run button "
                                            "in an .xlsm (after LibreOffice rebuilt them), keeping every input and "
                                            "every sheet.")
    p.add_argument("book", type=Path, help="the .xlsm workbook")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but warnings and errors")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    from .excel.xlsm import macro_problems, repair_macros
    from .workbook.package import Package
    from .workbook.safe_io import BookLock, digest, read_workbook_bytes, real_target, save_atomic
    from .workbook.targets import Target, check_targets
    if a.book.suffix.lower() != ".xlsm":
        raise DriftsheetError(f"{a.book}: only an .xlsm carries macros; start from `driftsheet new book.xlsm`")
    check_targets([Target("the book", a.book, "book", elsewhere="copy it to a writable folder first")])
    with BookLock(a.book):
        data = read_workbook_bytes(real_target(a.book))
        pkg = Package.from_bytes(data)
        problems = macro_problems(pkg)
        if not problems:
            print(f"{a.book}: the VBA project, its code names and the Press to Run button are in place; nothing to do")
            return 0
        try:
            repair_macros(pkg)
        except DriftsheetError as e:
            raise DriftsheetError(f"{a.book}: {e}") from None
        save_atomic(pkg.write, a.book, expect=digest(data))
    print(f"{a.book}: put back driftsheet's VBA project, the code names and the Press to Run button "
          f"(it had: {'; '.join(problems)}). Open it in Excel and enable macros")
    return 0


def _book_command(prog: str, description: str, book_help: str, no_save: bool = False) -> argparse.ArgumentParser:
    """A subcommand that works on one book, in place or into a copy (-o), or (``no_save``)
    with --no-save writing nothing."""
    p = argparse.ArgumentParser(prog=prog, description=description)
    p.add_argument("book", type=Path, help=book_help)
    p.add_argument("-o", "--output", type=Path, help="write into a copy here and leave BOOK untouched")
    _force_option(p)
    if no_save:
        p.add_argument("--no-save", action="store_true", help=NO_SAVE_HELP)
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but warnings and errors")
    return p


NO_SAVE_WITH_O = "option --no-save writes nothing, and -o writes a copy: give one of them"
FORCE_HELP = "let an output (-o, and --report, --plot, --kml or --geojson where the command has them) replace an " \
             "existing file that driftsheet did not write from BOOK"


def _force_option(p: argparse.ArgumentParser) -> None:
    """--force: -o and the output options may replace a file driftsheet did not write from the book."""
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
NO_SAVE_HELP = "run and print, but write nothing into BOOK (for scripts)"


def _book_or_nothing(a) -> list:
    """The targets of a command that writes into its book, a copy (-o), or nothing (--no-save)."""
    from .workbook.targets import Target, book_targets
    if getattr(a, "no_save", False):
        if a.output:
            raise DriftsheetError(NO_SAVE_WITH_O)
        return [Target("the inputs", a.book, written=False)]
    return book_targets(a.book, a.output)


def _flight(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="driftsheet flight",
                                description="Read recorded GPS tracks (radiosondy.info exports or CSV) into a flights "
                                            "workbook for `driftsheet verify` and `driftsheet calibrate`.")
    p.add_argument("tracks", type=Path, nargs="+", help="track files, one flight each")
    p.add_argument("-o", "--output", type=Path, required=True, help="the flights workbook to write (.xlsx)")
    p.add_argument("--top-ft", default=None, help="where the predicted descent starts, ft AMSL (default 24,000)")
    p.add_argument("--time-zone", default=None,
                   help="the zone of a track's local times (eosstracker's packettime): an IANA name such as "
                        "America/Denver, or an offset such as -07:00")
    p.add_argument("--force", action="store_true", help="replace an existing output")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but warnings and errors")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    from .commands.flight import read_tracks, summary
    from .model.tracks import TOP_FT
    from .workbook.flights import flights_template_bytes
    from .workbook.safe_io import save_atomic
    from .workbook.targets import Target, check_targets
    top = TOP_FT
    if a.top_ft is not None:
        from .errors import InputError
        from .model.rules import between
        try:
            top = between(1_000, 60_000).convert("top_ft", a.top_ft, "ft AMSL")
        except InputError as e:
            raise DriftsheetError(f"option --top-ft {e.problem}; expected {option_expected(e.expected)}") from None
    check_targets([Target("the tracks", t, written=False) for t in a.tracks] + [Target("-o", a.output, "xlsx")])
    if a.output.exists() and not a.force:
        raise DriftsheetError(f"{a.output}: already exists; it was left as it is (use --force to replace it)")
    from .workbook.safe_io import BookLock
    with BookLock(a.output):   # as every command that writes a book
        read = read_tracks(a.tracks, top, a.time_zone)
        if not read.flights:
            raise DriftsheetError("no track is a usable flight: " + "; ".join(f"{n}: {w}" for n, w in read.refused))
        levels = [[f.name, *row] for f in read.flights for row in f.f214]
        save_atomic(flights_template_bytes([f.record for f in read.flights], levels), a.output)
    print(summary(read, a.output))
    print(f"Next: `driftsheet verify {a.output}` judges every error model on them")
    return 0


def _verify(argv: list[str]) -> int:
    p = _flights_parser("verify", "Judge every error model on recorded flights: misses, Mahalanobis distances and "
                                  "the share of real landings inside each ellipse.", "Verification", "judge")
    _json_and_quiet(p, "the verification")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    from .model.verify import verify
    from .workbook.verification_sheet import save_verification, verification_summary
    return _flights_command(a, "verified.xlsx", verify, save_verification, verification_summary, "Verification")


def _design_exists(design: Path) -> None:
    from .commands.import_design import DESIGN
    from .input_files import check_input
    check_input(design, DESIGN + (", or a RASP .eng motor file" if design.suffix.lower() == ".eng" else ""))


def _import(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="driftsheet import",
                                description="Fill the book's rocket and descent inputs from an OpenRocket (.ork) or "
                                            "RockSim (.rkt) design: the body, the fins, the chutes and their "
                                            "deployment, and from a stored simulation the apogee (and, from "
                                            "OpenRocket, the mass at apogee, the apogee's offset and the ascent's "
                                            "tables on an 'Ascent' sheet). A RASP .eng motor file writes the Ascent "
                                            "sheet alone.")
    p.add_argument("design", type=Path, help="the design: OpenRocket .ork (a zip, a gzip or plain XML) or RockSim .rkt; "
                                             "or a RASP .eng motor file, for the ascent")
    p.add_argument("book", type=Path, help="the driftsheet workbook to fill (.xlsx/.xlsm)")
    p.add_argument("-o", "--output", type=Path, help="write into a copy here and leave BOOK untouched")
    _force_option(p)
    p.add_argument("--simulation", metavar="NAME", help="the stored simulation to take the apogee and mass from")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but warnings and errors")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    from .commands.import_design import PLACES, import_design
    from .workbook.targets import Target, book_targets, check_targets
    if a.book.suffix.lower() in (".ork", ".rkt") and a.design.suffix.lower() in (".xlsx", ".xlsm"):
        raise DriftsheetError(f"{a.book.name} is the design and {a.design.name} the book: give the design first, "
                              f"`driftsheet import {a.book} {a.design}`; nothing was changed")
    check_targets([Target("the design", a.design, written=False)] + book_targets(a.book, a.output), a.force)
    _design_exists(a.design)
    if a.design.suffix.lower() == ".eng":
        from .commands.import_design import import_motor
        m, notes = import_motor(a.design, a.book, a.output)
        for n in notes:
            print(f"driftsheet: warning: {n}", file=sys.stderr)
        print(f"Motor from {a.design.name}: {m.name} ({m.maker}), {m.total_impulse_ns:,.0f} N s over {m.burn_s:.2f} s, "
              f"propellant {m.propellant_kg:g} kg")
        print(f"Written into {a.output or a.book}: an 'Ascent' sheet (the rest of the book as it was); the ascent "
              f"flies it with the book's mass and ascent_cd where ascent is yes")
        return 0
    imp = import_design(a.design, a.book, a.output, a.simulation)
    for n in imp.notes:
        print(f"driftsheet: warning: {n}", file=sys.stderr)
    d = imp.design
    print(f"Rocket from {a.design.name} ({d.creator}" + (f", simulation {imp.simulation!r})" if imp.simulation else ")")
          + f": {d.name}")
    for k, v in imp.values.items():
        print(f"  {k:<26} {v:>12,.{PLACES.get(k, 3)}f}   {imp.sources.get(k, '')}")
    if imp.check:
        print(f"Check       {imp.check}")
    print(f"Written into {a.output or a.book} (the rest of the book as it was; a 'Design' sheet says where each "
          f"value came from)")
    return 0


def _ascent(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="driftsheet ascent",
                                description="The ascent on its own: apogee flown in the book's winds from its Ascent "
                                            "sheet; with --as-simulated (and always for an OpenRocket design) flown "
                                            "in the stored simulation's own conditions beside that simulation's "
                                            "apogee, with the differences. Writes nothing.")
    p.add_argument("path", type=Path, help="the driftsheet workbook (.xlsx/.xlsm) with an Ascent sheet, or an "
                                           "OpenRocket design (.ork)")
    p.add_argument("--as-simulated", action="store_true",
                   help="fly the stored simulation's wind, rod and site (ISA air) and compare with its apogee")
    p.add_argument("--simulation", metavar="NAME", help="of a design: only this simulation")
    p.add_argument("--weathercock", choices=("dynamic", "instant"), default="dynamic",
                   help="as simulated: the body's own pitch dynamics (the default) or along the airspeed at once "
                        "(a book's run follows its weathercock input)")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but warnings and errors")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    from .commands.ascent import DESIGN_SUFFIXES, book_apogee, comparison_lines, comparisons, summary_line
    from .workbook.targets import Target, check_targets
    check_targets([Target("the book" if a.path.suffix.lower() not in DESIGN_SUFFIXES else "the design", a.path,
                          written=False)])
    from .input_files import check_input
    check_input(a.path, "a driftsheet workbook or an OpenRocket design")
    if a.as_simulated or a.path.suffix.lower() in DESIGN_SUFFIXES:
        cs = comparisons(a.path, a.simulation, a.weathercock)
        if a.json:
            print(json.dumps(jsonable(dict(comparisons=[c.to_dict() for c in cs], summary=summary_line(cs))),
                             indent=1, allow_nan=False))
            return 0
        for c in cs:
            print("\n".join(comparison_lines(c)))
        if len(cs) > 1:
            print(summary_line(cs))
        return 0
    point, warnings = book_apogee(a.path)
    for w in warnings:
        print(f"driftsheet: warning: {w}", file=sys.stderr)
    if a.json:
        print(json.dumps(jsonable(dict(apogee=point.to_dict(), warnings=warnings)), indent=1, allow_nan=False))
    else:
        print(f"Apogee      {point.describe()}")
        print(f"            {point.time_s:.1f} s after ignition; off the rod at {point.rod_exit_ms:.1f} m/s, "
              f"{point.rod_exit_aoa_deg:.0f}° of angle of attack")
    return 0


def _tilt(argv: list[str]) -> int:
    p = _book_command("driftsheet tilt", "Which way and how far to tilt the rod, up to the safety code's maximum "
                      "(tilt_max_deg), to keep the landings on the range: the tilt with the lowest P(outside), the "
                      "vertical rod's for comparison, and the tilt that centres the landings. The ascent is flown "
                      "from the book's Ascent sheet. Writes a 'Tilt' sheet.",
                      "the driftsheet workbook (.xlsx/.xlsm) with an Ascent sheet and a range boundary", no_save=True)
    p.add_argument("--points", help="passes a tilt run in full (default the book's)")
    p.add_argument("--seed", help="random seed, the same for every tilt (overrides the workbook)")
    p.add_argument("--json", action="store_true", help="print the search as JSON")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    from .commands.tilt import tilt_book
    from .workbook.tilt_sheet import lines
    from .workbook.targets import check_targets
    check_targets(_book_or_nothing(a), a.force)
    found, notes, target = tilt_book(a.book, a.output, points=a.points, seed=a.seed, write=not a.no_save)
    for n in notes:
        print(f"driftsheet: warning: {n}", file=sys.stderr)
    if a.json:
        print(json.dumps(jsonable(found.to_dict()), indent=1, allow_nan=False))
        return 0
    print("\n".join(lines(found)))
    if target:
        from .workbook.layout import TILT_SHEET
        print(f"Written into {target}: a '{TILT_SHEET}' sheet with every rod tried (the rest of the book as it was)")
    return 0


def _limits(argv: list[str]) -> int:
    p = _book_command("driftsheet limits", "The highest apogee whose P(outside) stays under the threshold in today's "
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
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    from .errors import InputError
    from .commands.limits import run_limits
    from .workbook.targets import check_targets, outputs, written_stamp
    check_targets(_book_or_nothing(a) + outputs(a.book, kml=a.kml, geojson=a.geojson, report=a.report), a.force)
    from .model.rules import between
    try:
        step = between(100, 10_000).convert("step_ft", a.step_ft, "ft")
        radius = None if a.area_radius is None else between(1, 100_000).convert("area_radius", a.area_radius, "m")
    except InputError as e:
        raise DriftsheetError(f"option --{e.key.replace('_', '-')} {e.problem}; "
                              f"expected {option_expected(e.expected)}") from None
    progress = Progress(enabled=not a.quiet, unit="hours")
    o = run_limits(a.book, a.output, hours=a.hours, start=a.start, end=a.end, points=a.points, seed=a.seed,
                   area_radius_m=radius, step_ft=step, write=not a.no_save, progress=progress,
                   need_area="/".join(o for o, v in (("--kml", a.kml), ("--geojson", a.geojson)) if v) or None)
    progress.finish()
    for n in o.notes:
        print(f"driftsheet: warning: {n}", file=sys.stderr)
    if a.kml or a.geojson:   # a launch area is there: run_limits refused before the search without one
        from .outputs import maps
        from .workbook.safe_io import save_atomic
        if a.kml:
            save_atomic(maps.kml(o.result, a.book.stem, o.best, o.area, written_stamp(a.book)).encode("utf-8"), a.kml)
        if a.geojson:
            save_atomic(maps.geojson(o.result, o.best, o.area, written_stamp(a.book)).encode("utf-8"), a.geojson)
    if a.report:
        from .outputs.limits_page import save_limits_pdf
        from .workbook.safe_io import save_atomic
        save_atomic(lambda f: save_limits_pdf(o, o.about, f, a.book.name, written_stamp(a.book)), a.report)
    if a.json:
        print(json.dumps(jsonable(o.to_dict()), indent=1))
        return 0
    from .model.limits import BOOK_WINDS
    from .model.window import JUDGED_LABELS
    about = dict(o.about)
    models = list(dict.fromkeys(t.model for _, lim in o.rows for t in lim.trials))
    print(f"driftsheet {__version__}: apogee limits, seed {o.seed}, "
          + (f"{models[0]} model" if len(models) == 1 else
             f"the {' or '.join(models)} model, the most cautious in each trial (advice_rule cautious)" if models
             else "no trial flown"))
    for key in ("Winds", "Error model", "Forecast age", *JUDGED_LABELS[:2], "Search"):
        if about.get(key):
            print(f"{key:<18} {about[key]}")
    lines = [(t, lim.describe(), f" ({lim.why_undecided()})" if lim.undecided else "") for t, lim in o.rows]
    whys = [w for _, _, w in lines if w]
    # a reason many hours share is said once, below them, each hour naming it by its number
    shared = {w: i for i, w in enumerate(dict.fromkeys(w for w in whys if whys.count(w) > 1), start=1)}
    one = len(shared) == 1 and len(set(whys)) == 1
    for t, text, why in lines:
        if why in shared:
            text = text.replace(why, "" if one else f" (reason {shared[why]})")
        print(f"{t or BOOK_WINDS:<18} {text}")
    for why, i in shared.items():
        print(f"{'Undecided' if one else f'Reason {i}':<18} {why.strip(' ()')}"
              + (", at every hour undecided above" if one else ""))
    if about.get("Verdict"):
        print(about["Verdict"])
    uncertain = about.get("Limit's uncertainty")
    if uncertain:
        print(f"The limit's uncertainty: {uncertain}")
    if o.best:
        print(f"Best pad           {o.best.describe()}{o.best_limit.there()}")
    if o.output:
        print(f"Written to the 'Limits' sheet of {o.output}")
    return 0


def _wind(argv: list[str]) -> int:
    from .winds.openmeteo import DEFAULT_MODEL
    p = _book_command("driftsheet wind", "Fill the F214 Input area from the Open-Meteo forecast for the launch site "
                      "(the Met Office's model by default), a University of Wyoming sounding or a CSV table, and keep "
                      "where the winds came from on a 'Forecast' sheet. Needs a network unless --sounding or --csv "
                      "is given. The forecast and ensemble services' base URLs may be moved with the environment "
                      "variables DRIFTSHEET_FORECAST_URL and DRIFTSHEET_ENSEMBLE_URL (a mirror, or a test server).",
                      "the driftsheet workbook (.xlsx/.xlsm)")
    p.add_argument("--lat", type=float, help="latitude of the launch site (default: the book's)")
    p.add_argument("--lon", type=float, help="longitude of the launch site, east positive (default: the book's)")
    p.add_argument("--time", help="valid time, ISO 8601 in UTC, a whole hour (default: the next whole hour)")
    p.add_argument("--hours", type=int, help="hourly profiles to store from --time, for a launch window (default 1; "
                                             "with --csv, every hour the table holds)")
    p.add_argument("--model", help=f"forecast model (default {DEFAULT_MODEL}; also best_match, ecmwf_ifs025, "
                                   "gfs_seamless, icon_seamless...)")
    p.add_argument("--ensemble", metavar="MODEL", help="also fetch this ensemble's members (ecmwf_ifs025, gfs05)")
    p.add_argument("--sounding", type=Path, metavar="FILE", help="a University of Wyoming TEXT:LIST sounding")
    p.add_argument("--csv", type=Path, metavar="FILE", help="a CSV table: height (ft or m AMSL), direction, speed")
    p.add_argument("--atmosphere", action="store_true", help="also set the density model's sea-level pressure, "
                                                             "temperature and density from the forecast")
    p.add_argument("--heights-agl", action="store_true", help="the --csv table's heights are above the launch site "
                                                              "(AGL): add the book's launch-site altitude")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    from .commands.wind import atmosphere_words, fetch_winds
    from .workbook.targets import Target, book_targets, check_targets
    reads = [Target(f"--{k}", v, written=False) for k, v in (("sounding", a.sounding), ("csv", a.csv)) if v]
    check_targets(book_targets(a.book, a.output) + reads, a.force)
    o = fetch_winds(a.book, a.output, lat=a.lat, lon=a.lon, time=a.time, hours=a.hours, model=a.model,
                    ensemble=a.ensemble, sounding=a.sounding, csv=a.csv, atmosphere=a.atmosphere,
                    heights_agl=a.heights_agl)
    for n in o.notes:
        print(f"driftsheet: warning: {n}", file=sys.stderr)
    when = f" for {o.times[0]}" if o.times and o.times[0] else " (no valid time: the table gives none)"
    print(f"Winds from {o.source}{when}" + (f" ({len(o.times)} hours stored)" if len(o.times) > 1 else "")
          + (f", with {o.members} ensemble members" if o.members else "") + f": {len(o.rows)} F214 rows written "
          f"to {o.output}")
    if o.atmosphere:
        print("Atmosphere set from the forecast: " + atmosphere_words(o.atmosphere, o.times))
    print(f"Now run `driftsheet {o.output}`" + (" (with error_model forecast, the members of the F214's hour are its deep error)" if o.members else ""))
    return 0


def _window(argv: list[str]) -> int:
    p = _book_command("driftsheet window", "Fly the book's flight in every hour that `driftsheet wind --hours` stored "
                      "on its 'Forecast' sheet, and mark the safest hour. Writes a 'Launch Window' sheet; the F214 "
                      "Input and Results areas stay as they are.",
                      "the driftsheet workbook (.xlsx/.xlsm) with a Forecast sheet", no_save=True)
    p.add_argument("--from", dest="start", metavar="TIME", help="first hour, ISO 8601 UTC (default: the first stored)")
    p.add_argument("--to", dest="end", metavar="TIME", help="last hour, ISO 8601 UTC (default: the last stored)")
    p.add_argument("--points", help="randomised passes each hour, or auto (overrides the workbook)")
    p.add_argument("--seed", help="random seed, the same every hour (overrides the workbook)")
    p.add_argument("--report", type=Path, metavar="PDF", help="also save the launch-window page")
    p.add_argument("--json", action="store_true", help="print the window as JSON on stdout")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    from .commands.window import run_window
    from .workbook.safe_io import save_atomic
    from .workbook.targets import check_targets, outputs, written_stamp
    check_targets(_book_or_nothing(a) + outputs(a.book, report=a.report), a.force)
    progress = Progress(enabled=not a.quiet, unit="hours")
    o = run_window(a.book, a.output, start=a.start, end=a.end, points=a.points, seed=a.seed, progress=progress,
                   write=not a.no_save)
    progress.finish()
    for n in o.notes:
        print(f"driftsheet: warning: {n}", file=sys.stderr)
    if a.report:
        from .outputs.window_page import save_window_pdf
        save_atomic(lambda f: save_window_pdf(o.window, o.about, f, a.book.name, written_stamp(a.book)), a.report)
    if a.json:
        print(json.dumps(jsonable(o.to_dict()), indent=1, allow_nan=False))
    elif not a.quiet:
        print(window_summary(o))
    return 0


def window_summary(o) -> str:
    """The window as a table for the terminal."""
    from .workbook.layout import WINDOW_SHEET
    from .model.wording import passes_words
    from .model.window import JUDGED_LABELS
    from .commands.window import flown_passes
    from .model.window import NOMINAL_DESCENT, p_descent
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



class Saved:
    """What this run has saved so far, so that every message after a save says so (each
    save is journalled by ``save_atomic`` the moment its file is in place)."""

    @property
    def paths(self) -> list[Path]:
        from .workbook import safe_io
        return safe_io.SAVED

    def sentence(self) -> str:
        if not self.paths:
            return "the workbook is unchanged"
        return "already saved: " + ", ".join(str(p) for p in self.paths) + "; nothing else was written"


SAVED = Saved()


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    _safe_console()
    SAVED.paths.clear()
    try:
        with Signals():
            return _dispatch(argv)
    except DriftsheetError as e:
        tail = f" ({SAVED.sentence()})" if SAVED.paths else ""
        print(f"driftsheet: error: {_one_line(e)}{tail}", file=sys.stderr)
        return ERROR_EXIT
    except (KeyboardInterrupt, Terminated):
        print(f"driftsheet: interrupted; {SAVED.sentence()}", file=sys.stderr)
        return 130
    except BrokenPipeError:   # the reader of our output went away (`driftsheet ... | head -1`): end quietly
        _drop_stdout()
        return BROKEN_PIPE_EXIT
    except MemoryError:
        print(f"driftsheet: error: out of memory; try fewer points ({SAVED.sentence()})", file=sys.stderr)
        return ERROR_EXIT
    except Exception as e:  # never a traceback for a user; the file is untouched (atomic save)  # noqa: BLE001
        words = _xml_words(e)
        if words:
            print(f"driftsheet: error: {words} ({SAVED.sentence()})", file=sys.stderr)
            return ERROR_EXIT
        print(f"driftsheet: error: unexpected {type(e).__name__}: {_one_line(e)}; {SAVED.sentence()}. "
              f"Please report this with the workbook attached.", file=sys.stderr)
        return ERROR_EXIT


def _xml_words(e: BaseException) -> str | None:
    """A hostile or broken XML part that got past the checks made as a file is read (a DTD
    after 64 KB of comments, a part damaged in its middle), in words; None for anything else."""
    from xml.etree.ElementTree import ParseError
    if type(e).__module__.startswith("defusedxml"):
        return ("a part of the file declares entities or a DTD, the way an 'XML bomb' does; Excel never writes that, "
                "so driftsheet refuses to read it")
    if isinstance(e, ParseError):
        return (f"a part of the file is not well-formed XML ({_one_line(e)}): open it in Excel or LibreOffice and save "
                f"it again, or use a backup copy")
    return None


def _dispatch(argv: list[str]) -> int:
    """The command ``argv`` names (heavy modules are imported here, inside main's guard)."""
    commands = {"new": _new, "calibrate": _calibrate, "macros": _macros, "wind": _wind, "window": _window,
                "flight": _flight, "verify": _verify, "limits": _limits, "import": _import, "ascent": _ascent, "tilt": _tilt}
    if argv and argv[0] == "help":
        argv = ["--help"]
    if argv and argv[0] in commands:
        rest = argv[1:]
        if any(x in ("-q", "--quiet") for x in rest) and "--json" not in rest and not any(
                x in ("-h", "--help") for x in rest):
            import contextlib
            import io
            with contextlib.redirect_stdout(io.StringIO()):   # -q: nothing but warnings and errors
                return commands[argv[0]](rest)
        return commands[argv[0]](rest)
    try:
        a = _parser().parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT
    return _run(a)


def _drop_stdout() -> None:
    """Send what is left of stdout nowhere, so that Python's flush at exit does not fail on
    the closed pipe again (and print a traceback after our quiet exit)."""
    import os
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):   # a stdout without a descriptor (a test's, an IDE's)
        pass


def _safe_console() -> None:
    """Printing never fails on the console's encoding (a cp1252 Windows console cannot show
    σ or ±): what it cannot show is written as an escape."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.reconfigure(errors="backslashreplace")
        except (AttributeError, ValueError):  # a stream that is not a text file, or already detached
            pass


def _one_line(e: BaseException) -> str:
    return " ".join(str(e).split())


def _check_outputs(a) -> None:
    """Every file the run will write can be written and is a file of its own: say so
    before the passes, not after the save."""
    from .workbook.targets import Target, check_targets, outputs
    if a.book.suffix.lower() == ".json":
        book = [Target("the inputs", a.book, written=False)] + ([Target("-o", a.output, "xlsx", source=a.book)]
                                                                 if a.output else [])
    else:
        book = _book_or_nothing(a)    # with --no-save the book is only read: it may be read-only
    read = []
    if a.basemap:   # the picture and its world file are read: no output may be either
        from .outputs.basemap_file import world_file_names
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
    from .outputs.basemap_file import place_picture, read_picture
    picture, placed = read_picture(a.basemap), {}

    def place(inp) -> None:
        placed["basemap"] = place_picture(picture, inp.launch_lat_deg, inp.launch_lon_deg)
    return place, placed


def _run(a) -> int:
    from .workbook.safe_io import save_atomic
    from .workbook.targets import written_stamp
    _check_outputs(a)
    site_check, placed = _basemap(a)
    progress = Progress(enabled=not a.quiet)
    kw = dict(points=a.points, seed=a.seed, progress=progress, allow_many_points=a.allow_many_points,
              need_site=bool(a.kml or a.geojson or a.basemap), site_check=site_check)
    if a.book.suffix.lower() == ".json":
        from .commands.run import run_json
        outcome = run_json(a.book, a.output, **kw)
    else:
        from .commands.run import run_book
        outcome = run_book(a.book, a.output, write=not a.no_save, **kw)
    progress.finish()
    result = outcome.result
    for w in result.warnings + outcome.notes:
        print(f"driftsheet: warning: {w}", file=sys.stderr)
    if a.plot:
        from .outputs.figures import overview_figure, plt
        fig = overview_figure(result)
        try:
            save_atomic(lambda f: fig.savefig(f, format="png", dpi=110, metadata={"Comment": written_stamp(a.book)}),
                        a.plot)
        finally:
            plt.close(fig)
    if a.report:
        from .outputs.rso_page import save_report_pdf
        save_atomic(lambda f: save_report_pdf(result, outcome.run.at, f, a.book.name, placed.get("basemap"),
                                              written_stamp(a.book)), a.report)
    for path, kind in ((a.kml, "kml"), (a.geojson, "geojson")):
        if path:
            from .outputs import maps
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


if __name__ == "__main__":
    sys.exit(main())
