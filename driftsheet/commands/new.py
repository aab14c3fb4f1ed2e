"""``driftsheet new PATH``: a fresh template (.xlsx, or .xlsm with the Press to Run
button), the flights layout, a bundled example, or a template with the rocket from a design
and the launch site from the command line; written whole in memory and saved once."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import DriftsheetError
from .arguments import command_parser, option_value, quiet_option
from .import_design import design_exists


def parser() -> argparse.ArgumentParser:
    p = command_parser("new", "Write a fresh driftsheet template workbook.")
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
    quiet_option(p)
    return p


def run(a) -> int:
    from ..workbook.safe_io import BookLock
    from ..workbook.targets import Target, check_targets
    reads = [Target("--from", a.design, written=False)] if a.design is not None else []
    check_targets([Target("the new book", a.path, "xlsx" if a.flights or a.example else "book",
                          elsewhere="give a name in a writable folder")] + reads)
    if a.path.exists() and not a.force:
        raise DriftsheetError(f"{a.path}: already exists; it was left as it is (use --force to replace it)")
    site = {k: option_value(f"--{o}", v, k) for k, o, v in (("launch_lat_deg", "lat", a.lat),
                                                      ("launch_lon_deg", "lon", a.lon),
                                                      ("launch_alt_ft", "alt-ft", a.alt_ft)) if v is not None}
    if (a.lat is None) != (a.lon is None):
        raise DriftsheetError("option --lat and --lon go together: give both, or neither")
    if site and (a.flights or a.example):
        raise DriftsheetError("option --lat/--lon/--alt-ft set a new template's launch site; an example or a flights "
                              "layout has its own")
    if a.lat is not None and a.alt_ft is None:   # a real site with the paper's altitude would cut the winds wrongly
        from ..model.inputs import paper_example
        from ..workbook.layout import input_cell, input_sheet
        print(f"driftsheet: warning: the launch site's altitude is the paper example's "
              f"{paper_example()['launch_alt_ft']:g} ft AMSL: give --alt-ft, or type yours into sheet "
              f"'{input_sheet('launch_alt_ft')}' cell {input_cell('launch_alt_ft')} before `driftsheet wind`",
              file=sys.stderr)
    with BookLock(a.path):   # as every command that writes a book: never beside another's run on it
        return _new_book(a, site)


def _new_book(a, site: dict) -> int:
    """What `new` writes, built whole in memory and saved once, atomically: a failure (a
    design that cannot be imported) leaves the path exactly as it was."""
    from ..workbook.safe_io import save_atomic
    from ..workbook.template import template_bytes
    suffix = a.path.suffix.lower()
    if a.example:
        from .examples import write_example
        write_example(a.example, a.path)
        if not a.quiet:
            print(f"Wrote the '{a.example}' example {a.path}: run `driftsheet {a.path}`"
                  + (f", or `driftsheet window {a.path}` for its twelve hours" if a.example == "launch-window" else ""))
        return 0
    if a.flights:
        from ..workbook.flights import flights_template_bytes
        data = flights_template_bytes()
    elif suffix == ".xlsm":
        from ..excel.xlsm import xlsm_template_bytes
        data = xlsm_template_bytes(inp=_site_inputs(site))
    else:
        data = template_bytes(_site_inputs(site))
    if a.design is not None and a.flights:
        raise DriftsheetError("option --from fills a new book's rocket; a flights layout has one rocket a row")
    if a.simulation is not None and a.design is None:
        raise DriftsheetError("option --simulation chooses the design's simulation: give it with --from DESIGN")
    if a.design is not None:
        design_exists(a.design)
        from .import_design import import_into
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
    from ..model.inputs import Inputs, paper_example
    return Inputs.from_dict(dict(paper_example(), **site))
