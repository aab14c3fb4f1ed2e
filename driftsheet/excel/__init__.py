"""Excel itself: Press to Run through xlwings, and the macro-enabled workbook (.xlsm) with
our own VBA project.

``driftsheet.excel.press_to_run`` is the entry point named inside every .xlsm driftsheet
has written (``RunPython "import driftsheet.excel; driftsheet.excel.press_to_run()"``), so
it stays here whatever else moves. xlwings (and the plotting it needs for pictures) is
imported only when Excel calls in.
"""

__all__ = ["press_to_run"]


def press_to_run(book=None) -> None:
    """Entry point of the "Press to Run" button (see :func:`driftsheet.excel.xlwings_book.press_to_run`)."""
    from .xlwings_book import press_to_run as run
    run(book)
