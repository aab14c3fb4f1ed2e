"""``driftsheet ascent BOOK|DESIGN``: the ascent on its own. Of a book, apogee flown in the book's
winds from its Ascent sheet; with ``--as-simulated`` (and always of an OpenRocket design), flown in
the stored simulation's own conditions beside that simulation's apogee, with the differences
(docs/MODEL.md "The ascent against OpenRocket"). It writes nothing."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..errors import DriftsheetError, InputError
from ..model.ascent import DYNAMIC, INSTANT
from ..model.ascent_check import ALT_TOL, POS_FLOOR_M, POS_TOL, Comparison, as_simulated
from ..model.ascent_source import SIMULATION, AscentSource
from ..model.wording import pct
from .arguments import command_parser, quiet_option
from .console import jsonable

DESIGN_SUFFIXES = (".ork",)


def design_sources(path: Path, simulation: str | None = None, first: bool = False) -> list[AscentSource]:
    """Every simulation of an OpenRocket design whose data branch holds thrust (or the one named;
    or, ``first``, the first)."""
    from ..model.databranch import ascent_table, flown_conditions, has_thrust
    from ..model.design import launch_length_m
    from ..workbook.safe_io import digest
    from .import_design import design_bytes, design_root
    raw = design_bytes(path)   # read once: a regular file, at most a design's size
    root = design_root(path, raw)
    if root.tag != "openrocket":
        raise DriftsheetError(f"{path.name}: is not an OpenRocket design; only OpenRocket stores a simulation's "
                              f"thrust and drag against time")
    sims = list(root.iter("simulation"))
    if simulation is not None:
        sims = [s for s in sims if (s.findtext("name") or "") == simulation]
        if not sims:
            raise DriftsheetError(f"{path.name}: has no simulation {simulation!r}")
    sha = digest(raw)
    out = []
    for el in sims:
        if has_thrust(el):
            try:
                out.append(AscentSource(SIMULATION, path.name, sha, table=ascent_table(el, path.name),
                                        conditions=flown_conditions(el, launch_length_m(root))))
                if first:
                    break
            except InputError as e:
                raise DriftsheetError(f"{path.name}: {e.problem}; expected {e.expected}") from None
    if not out:
        raise DriftsheetError(f"{path.name}: has no simulation with a data branch holding thrust; run it in "
                              f"OpenRocket and save the design with its data")
    return out


def book_sheet(path: Path) -> tuple:
    """(the book's checked inputs, its Ascent sheet) of a book, read only."""
    from ..workbook.ascent_sheet import read_ascent
    from .book import open_run
    with open_run(path, write=False) as run:
        src = read_ascent(run.path, run.data, run.owned_sheets)
        if src is None:
            raise DriftsheetError(f"{run.path.name}: has no Ascent sheet: driftsheet import DESIGN.ork {run.path.name} "
                                  f"(a simulation with its data) or driftsheet import MOTOR.eng {run.path.name} first")
        return run.inp, src, run


def comparisons(path: Path, simulation: str | None = None, weathercock: str = DYNAMIC) -> list[Comparison]:
    """The as-simulated comparisons of a design file, or of a book's Ascent sheet."""
    if path.suffix.lower() in DESIGN_SUFFIXES:
        return [as_simulated(s, weathercock) for s in design_sources(path, simulation)]
    _inp, src, _run = book_sheet(path)
    if src.kind != SIMULATION:
        raise DriftsheetError(f"{path.name}: its Ascent sheet holds {src.describe()}, not a simulation: there is no "
                              f"stored flight to compare with")
    return [as_simulated(src, weathercock)]


def book_apogee(path: Path):
    """The apogee point of a book's ascent in its own winds (its Ascent sheet, its rod), and what
    a run flying it would warn of."""
    from ..model.ascent_run import ascent_warnings, fly_book
    from ..model.wind import WindProfile
    inp, src, run = book_sheet(path)
    try:
        _flown, ascent, point = fly_book(inp, src, WindProfile.from_rows(inp.f214_input))
    except InputError as e:
        raise run.error(e) from None
    return point, ascent_warnings(ascent)


ACCEPTANCE = (f"the acceptance: height within {100 * ALT_TOL:g} % of OpenRocket's, position within "
              f"{100 * POS_TOL:g} % of its offset from the pad or {POS_FLOOR_M:g} m, whichever is larger")


def comparison_lines(c: Comparison) -> list[str]:
    """One comparison for the terminal."""
    east = lambda v: "—" if v is None else f"{v:,.1f}"
    lines = [f"{c.source}, flown in its own conditions ({c.conditions}):",
             f"  {'':18}{'driftsheet':>12}{'OpenRocket':>12}",
             f"  {'apogee height m':18}{c.altitude_m:>12,.1f}{c.or_altitude_m:>12,.1f}   {100 * c.altitude_diff:+.1f} %",
             f"  {'east of the pad m':18}{c.east_m:>12,.1f}{east(c.or_east_m):>12}",
             f"  {'north of the pad m':18}{c.north_m:>12,.1f}{east(c.or_north_m):>12}",
             f"  {'from the pad m':18}{c.offset_m:>12,.1f}{c.or_offset_m:>12,.1f}   apogees {c.position_miss_m:,.1f} m "
             f"apart (allowed {c.allowed_m:,.0f} m)"]
    if c.not_judged:
        lines.append(f"  not judged: {c.not_judged}, so its apogee is not a free ascent's")
    else:
        lines.append(f"  {c.verdict} {ACCEPTANCE} (height {'within' if c.altitude_ok else 'outside'}, position "
                     f"{'within' if c.position_ok else 'outside'})")
    if c.note:
        lines.append(f"  note: {c.note}")
    return lines


def markdown_row(design: str, c: Comparison) -> str:
    """One row of docs/ASCENT.md's table."""
    sim = c.source.split(": ", 1)[-1].split(", data branch")[0].removeprefix("simulation ")
    east = "—" if c.or_east_m is None else f"{c.or_east_m:,.0f}, {c.or_north_m:,.0f}"
    verdict = c.verdict if not c.not_judged else "not judged: " + c.not_judged
    return (f"| {design} | {sim} | {c.altitude_m:,.0f} | {c.or_altitude_m:,.0f} | {100 * c.altitude_diff:+.1f} % | "
            f"{c.east_m:,.0f}, {c.north_m:,.0f} | {east} | {c.or_offset_m:,.0f} | {c.position_miss_m:,.0f} | "
            f"{c.allowed_m:,.0f} | {verdict}{' (' + c.note + ')' if c.note else ''} |")


MARKDOWN_HEADER = ("| design | simulation | apogee m | OpenRocket m | height | apogee E, N m | OpenRocket E, N m | "
                   "OpenRocket offset m | apart m | allowed m | verdict |\n"
                   "|---|---|---|---|---|---|---|---|---|---|---|")


def summary_line(cs: list[Comparison]) -> str:
    judged = [c for c in cs if not c.not_judged]
    ok = [c for c in judged if c.verdict == "within"]
    return (f"{len(ok)} of {len(judged)} judged within {ACCEPTANCE}"
            + (f"; {len(cs) - len(judged)} not judged" if len(judged) < len(cs) else "")
            + f"; heights within 5 %: {sum(c.altitude_ok for c in judged)} of {len(judged)} "
              f"({pct(sum(c.altitude_ok for c in judged) / max(len(judged), 1))})")


def docs_table(folder: Path) -> tuple[str, list[Comparison]]:
    """docs/ASCENT.md's table: the first simulation with thrust of every OpenRocket design in
    ``folder``, flown in its own conditions with dynamic weathercocking, its summary line, and
    the same summary of the instant weathercocking."""
    rows, cs, instant = [], [], []
    for path in sorted(folder.glob("*.ork")):
        try:
            src = design_sources(path, first=True)[0]
        except DriftsheetError:   # no simulation with thrust (or not a design it can read)
            continue
        c = as_simulated(src, DYNAMIC)
        cs.append(c)
        instant.append(as_simulated(src, INSTANT))
        rows.append(markdown_row(path.name, c))
    return ("\n".join([MARKDOWN_HEADER, *rows]) + "\n\n" + summary_line(cs) + ".\n\nWith instant weathercocking "
            "(weathercock = instant): " + summary_line(instant) + ".\n", cs)


def parser() -> argparse.ArgumentParser:
    p = command_parser("ascent", "The ascent on its own: apogee flown in the book's winds from its Ascent "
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
    quiet_option(p)
    return p


def run(a) -> int:
    from ..workbook.targets import Target, check_targets
    check_targets([Target("the book" if a.path.suffix.lower() not in DESIGN_SUFFIXES else "the design", a.path,
                          written=False)])
    from ..input_files import check_input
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
