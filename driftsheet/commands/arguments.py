"""What the commands' parsers share: the one parser factory (each command declares its own
arguments on it), one parse of the arguments (a usage error is exit code 2, as argparse says
it), the book, -o, --force, --no-save, --json and -q declared once, and an option's value
checked by the rule of the input it sets."""
from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import DriftsheetError, option_expected

#: The exit code of a usage error (argparse's own).
USAGE_EXIT = 2
NO_SAVE_WITH_O = "option --no-save writes nothing, and -o writes a copy: give one of them"
NO_SAVE_HELP = "run and print, but write nothing into BOOK (for scripts)"
FORCE_HELP = "let an output (-o, and --report, --plot, --kml or --geojson where the command has them) replace an " \
             "existing file that driftsheet did not write from BOOK"
QUIET_HELP = "print nothing but warnings and errors"


def command_parser(command: str, description: str) -> argparse.ArgumentParser:
    """The parser of ``driftsheet <command>``, on which the command declares its arguments."""
    return argparse.ArgumentParser(prog=f"driftsheet {command}", description=description)


def parse(p: argparse.ArgumentParser, argv: list[str]) -> argparse.Namespace | int:
    """``argv`` parsed by the command's parser ``p``; or the exit code where argparse has said
    all there is to say (--help: 0; a usage error: 2, its message on stderr)."""
    try:
        return p.parse_args(argv)
    except SystemExit as e:
        return int(e.code) if isinstance(e.code, int) else USAGE_EXIT


def book_parser(command: str, description: str, book_help: str, no_save: bool = False) -> argparse.ArgumentParser:
    """A subcommand that works on one book, in place or into a copy (-o), or (``no_save``)
    with --no-save writing nothing."""
    p = command_parser(command, description)
    p.add_argument("book", type=Path, help=book_help)
    p.add_argument("-o", "--output", type=Path, help="write into a copy here and leave BOOK untouched")
    force_option(p)
    if no_save:
        p.add_argument("--no-save", action="store_true", help=NO_SAVE_HELP)
    quiet_option(p)
    return p


def force_option(p: argparse.ArgumentParser) -> None:
    """--force: -o and the output options may replace a file driftsheet did not write from the book."""
    p.add_argument("--force", action="store_true", help=FORCE_HELP)


def quiet_option(p: argparse.ArgumentParser) -> None:
    """-q: nothing but warnings and errors (the dispatch sends the command's stdout nowhere)."""
    p.add_argument("-q", "--quiet", action="store_true", help=QUIET_HELP)


def json_and_quiet(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--json", action="store_true", help=f"print {what} as JSON")
    quiet_option(p)


def option_value(option: str, text: str, key: str):
    """A command-line option's value, checked by the rule of the input ``key``: an error
    names the option, what it is and what would be right."""
    from ..errors import InputError
    from ..model.inputs import SPEC_BY_KEY
    spec = SPEC_BY_KEY[key]
    try:
        return spec.rule.convert(key, text, spec.unit)
    except InputError as e:
        raise DriftsheetError(f"option {option} {e.problem}; expected {option_expected(e.expected)}") from None


def book_or_nothing(a) -> list:
    """The targets of a command that writes into its book, a copy (-o), or nothing (--no-save)."""
    from ..workbook.targets import Target, book_targets
    if getattr(a, "no_save", False):
        if a.output:
            raise DriftsheetError(NO_SAVE_WITH_O)
        return [Target("the inputs", a.book, written=False)]
    return book_targets(a.book, a.output)
