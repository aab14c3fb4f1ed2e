"""One command's hold on a workbook: checked, locked and read once, with its inputs, and saved
atomically (:class:`BookRun`, :func:`open_run`); every command that works on a book holds it so.

The user's file is only replaced, atomically, once the command has succeeded; any error
leaves it byte-identical.
"""
from __future__ import annotations

import time
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

from ..errors import DriftsheetError, InputError
from ..model.inputs import Inputs, legacy_error_model
from ..model.wording import counted
from ..workbook.ownership import owned_sheet_names
from ..xlsx.package import Package
from ..workbook.reader import check_inputs
from ..workbook.safe_io import (
    BookLock,
    check_readable,
    check_writable,
    copy_note,
    digest,
    hard_link_note,
    read_workbook_bytes,
    real_target,
    remove_stale_temps,
    save_atomic,
)
from ..workbook.targets import output_target
from ..workbook.writer import stamp_copy
from ..workbook.reader import BookInputs, read_book_inputs
from .outcome import option_problem, with_overrides

#: How long (s) a run waits for another run of the same book to finish before it stops.
LOCK_WAIT_S = 0.0
@dataclass
class BookRun:
    """One command's hold on a book: checked, locked and read once, with its inputs; saved
    atomically by :meth:`save`, or left as it was."""

    path: Path
    out: Path | None
    target: Path
    keep_vba: bool
    write: bool
    data: bytes
    book: BookInputs
    pkg: Package
    inp: Inputs
    overrides: dict[str, Any]
    notes: list[str]
    _owned: set[str] | None = None

    @property
    def sheet_names(self) -> set[str]:
        return {s.name for s in self.pkg.sheets()}

    @property
    def owned_sheets(self) -> set[str]:
        """The book's sheets that are driftsheet's own (in its record, with its marker)."""
        if self._owned is None:
            self._owned = owned_sheet_names(self.pkg)
        return self._owned

    def error(self, e: InputError) -> DriftsheetError:
        """The model's complaint about an input, naming the option or the cell it came from."""
        where = option_problem(e) if e.key in self.overrides else self.book.locator.describe(e)
        return DriftsheetError(f"{self.path.name}: {where}")

    def save(self) -> None:
        """Save the package over the book (or as -o), atomically, unless only reading."""
        if self.path.suffix.lower() == ".xlsm" and not self.keep_vba:
            from ..excel.xlsm import drop_macros
            drop_macros(self.pkg)
        if not self.write:
            return
        if self.out:
            stamp_copy(self.pkg, self.path)
        note = hard_link_note(real_target(self.target)) if not self.out else None
        save_atomic(self.pkg.write, self.target, expect=None if self.out else digest(self.data))
        if note:
            self.notes.append(note)


@contextmanager
def open_run(path: Path | str, out: Path | str | None = None, *, points: int | str | None = None,
             seed: int | str | None = None, write: bool = True, lock_wait_s: float | None = None) -> Iterator[BookRun]:
    """Check, lock and read the book ``path`` once for a command that writes into it (or
    into ``out``): what is wrong with the file comes first, then whether the output can be
    written, then the inputs (with the command line's ``points`` and ``seed``)."""
    path = Path(path)
    out = Path(out) if out else None
    check_readable(real_target(path))
    target, keep_vba = output_target(path, out)
    lock = BookLock(target, LOCK_WAIT_S if lock_wait_s is None else lock_wait_s) if write else nullcontext()
    with lock:
        started = time.time()
        data = read_workbook_bytes(real_target(path))
        notes: list[str] = []
        busy = copy_note(real_target(path)) if out else None
        if busy:   # the book is only read: a copy of it as last saved
            notes.append(busy)
        if write:
            check_writable(real_target(target))  # say so now, not after the passes
            removed = remove_stale_temps(real_target(target), started)
            if removed:
                notes.append(f"removed {counted(len(removed), 'temporary file')} left beside {target.name} by a run that was "
                             f"killed while saving")
        pkg = Package.from_bytes(data)
        book = read_book_inputs(path, pkg)   # the one unpacking of the book's parts
        notes += book.notes
        if path.suffix.lower() == ".xlsm":
            from ..excel.xlsm import macro_problems  # only a macro book needs the VBA project's reader
            problems = macro_problems(pkg)
            if problems and keep_vba:
                notes.append(f"{path.name}: {'; '.join(problems)} (LibreOffice rebuilds the VBA project when it saves "
                             f"an .xlsm), so Press to Run will not work in Excel. Run `driftsheet macros {path.name}` "
                             f"to put driftsheet's project and button back")
        _, legacy = legacy_error_model(book.values)
        if legacy:
            notes.append(f"{path.name}: {legacy}")
        overrides = {k: v for k, v in (("points", points), ("seed", seed)) if v is not None}
        inp = with_overrides(check_inputs(book.values, book.locator, path.name), overrides, path.name)
        yield BookRun(path, out, target, keep_vba, write, data, book, pkg, inp, overrides, notes)


def book_ascent(run: BookRun):
    """The book's Ascent sheet (what `driftsheet import` stored) where ``ascent`` is yes, else None."""
    if not run.inp.ascent:
        return None
    from ..workbook.ascent_sheet import read_ascent
    return read_ascent(run.path, run.data, run.owned_sheets)
