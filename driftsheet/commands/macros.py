"""``driftsheet macros BOOK.xlsm``: driftsheet's VBA project, code names and Press to Run
button put back after LibreOffice rebuilt them, every input and sheet kept."""
from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import DriftsheetError
from .arguments import command_parser, quiet_option


def parser() -> argparse.ArgumentParser:
    p = command_parser("macros", "Put back driftsheet's VBA project, code names and Press to Run button "
                                 "in an .xlsm (after LibreOffice rebuilt them), keeping every input and "
                                 "every sheet.")
    p.add_argument("book", type=Path, help="the .xlsm workbook")
    quiet_option(p)
    return p


def run(a) -> int:
    from ..excel.xlsm import macro_problems, repair_macros
    from ..xlsx.package import Package
    from ..workbook.safe_io import BookLock, digest, read_workbook_bytes, real_target, save_atomic
    from ..workbook.targets import Target, check_targets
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
