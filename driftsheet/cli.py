"""The ``driftsheet`` command: which command ``argv`` names, and its errors as one line and an
exit code. Each command (its arguments, its work, its words) is a module of
:mod:`driftsheet.commands`, imported only when it is named.

    driftsheet BOOK.xlsx [-o OUT] [--points N] [--seed S] [--json] [--quiet]
    driftsheet INPUTS.json [-o OUT.xlsx] ...
    driftsheet new PATH.xlsx

Exit codes: 0 ok, 1 input or file error, 2 usage.
"""
from __future__ import annotations

import sys
from pathlib import Path

from .commands import SUBCOMMANDS
from .errors import DriftsheetError
from .workbook.safe_io import Signals, Terminated

ERROR_EXIT = 1
BROKEN_PIPE_EXIT = 141   # 128 + SIGPIPE, as a shell reports a command whose reader closed the pipe
COMMANDS = SUBCOMMANDS   # the subcommands and the module of driftsheet.commands that holds each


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
    """The command ``argv`` names, its arguments parsed and run (its modules, the heavy ones
    among them, are imported here, inside main's guard)."""
    if argv and argv[0] == "help":
        argv = ["--help"]
    if argv and argv[0] in COMMANDS:
        rest = argv[1:]
        if any(x in ("-q", "--quiet") for x in rest) and "--json" not in rest and not any(
                x in ("-h", "--help") for x in rest):
            import contextlib
            import io
            with contextlib.redirect_stdout(io.StringIO()):   # -q: nothing but warnings and errors
                return _command(COMMANDS[argv[0]], rest)
        return _command(COMMANDS[argv[0]], rest)
    return _command("run", argv)


def _command(module: str, argv: list[str]) -> int:
    """The command of ``driftsheet.commands.<module>``: its parser's arguments, then its run."""
    from importlib import import_module

    from .commands.arguments import parse
    command = import_module(f".commands.{module}", __package__)
    a = parse(command.parser(), argv)
    return a if isinstance(a, int) else command.run(a)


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


if __name__ == "__main__":
    sys.exit(main())
