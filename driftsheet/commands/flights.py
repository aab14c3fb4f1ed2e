"""What calibrate and verify share: the flights book (or JSON) and its targets, checked
before the work; the result saved into the book (or the -o copy) and printed as JSON or as
the command's summary."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..errors import DriftsheetError
from .arguments import NO_SAVE_WITH_O, command_parser, force_option
from .console import jsonable


def flights_command(a, copy_name: str, work, save, summary, sheet: str) -> int:
    """What calibrate and verify share: the flights book (or JSON) ``a.flights``, its
    targets checked before the work, the result ``work(flights)`` saved into the book (or
    the ``-o`` copy) by ``save`` and printed as JSON or by ``summary``."""
    from ..workbook.flights import read_flights
    from ..workbook.targets import Target, check_targets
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

    from ..errors import InputError
    from ..workbook.safe_io import BookLock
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


def flights_parser(command: str, description: str, sheet: str, verb: str) -> argparse.ArgumentParser:
    """What calibrate and verify take first: the flights, -o and --no-save."""
    p = command_parser(command, description)
    p.add_argument("flights", type=Path, help="flights workbook (from `driftsheet flight` or `new --flights`) or JSON")
    p.add_argument("-o", "--output", type=Path, help=f"write the {sheet} sheet into a copy here")
    force_option(p)
    p.add_argument("--no-save", action="store_true", help=f"{verb} and print, but write nothing into the flights book")
    return p
