"""Wrapped text on a sheet: how many lines a text takes in a cell of a given width, and the
row height that shows them all.

Excel and LibreOffice wrap a cell's text themselves, but neither grows a row to hold it when a
file sets the row's height, and Excel does not size a row of merged cells at all: a book that
is to print whole says each row's height (``ht`` with ``customHeight``). The lines are counted
here with Calibri's advance widths (those of Carlito, metric-compatible with it; the bold
ones, the wider, for every style) and a column's width in pixels as Excel works it out, so a
row is never too short; at worst a line too tall.
"""
from __future__ import annotations

import math
from typing import Iterable

from .described import CellLike

#: Characters whose advance widths are known (Carlito Bold 1.103, units of 1/2048 em), and
#: the width taken for any other.
CHARS = (" !\"#$%&'()*+,-./0123456789:;<=>?@ABCDEFGHIJKLMNOPQRSTUVWXYZ[\\]^_`abcdefghijklmnopqrstuvwxyz{|}~"
         "°σ±−–—½²³◀λχνµé×·…’‘“”≥≤√Δ")
ADVANCES = (463, 667, 898, 1020, 1038, 1493, 1443, 478, 638, 638, 1020, 1020, 528, 627, 547, 880, 1038, 1038, 1038,
            1038, 1038, 1038, 1038, 1038, 1038, 1038, 565, 565, 1020, 1020, 1020, 949, 1840, 1241, 1148, 1084, 1291,
            999, 940, 1305, 1292, 546, 678, 1120, 866, 1790, 1349, 1385, 1090, 1405, 1153, 968, 1014, 1337, 1211,
            1856, 1128, 1064, 979, 665, 880, 665, 1020, 1020, 615, 1011, 1099, 857, 1099, 1031, 648, 971, 1099, 503,
            523, 983, 503, 1666, 1099, 1101, 1099, 1099, 728, 817, 710, 1099, 969, 1526, 941, 970, 814, 704, 973, 704,
            1020, 701, 1115, 1020, 1020, 1020, 1854, 1415, 692, 688, 1038, 996, 923, 965, 1154, 1031, 1020, 548, 1457,
            528, 528, 891, 891, 1020, 1020, 1020, 1183)
OTHER = 1400
_ADVANCE = dict(zip(CHARS, ADVANCES))
#: Excel's widest digit in Calibri 11 at 96 dpi (px), the unit of a column's width.
DIGIT_PX = 7
#: The room a cell leaves round its text (px): Excel's padding, and a pixel to spare.
PADDING_PX = 7
#: Excel's width of a column no one set (characters).
DEFAULT_WIDTH = 8.43
#: A line of Calibri 11 (pt): Excel's default row height.
LINE_PT = 15.0
SIZE_PT = 11.0


def text_px(text: str, size_pt: float = SIZE_PT) -> float:
    """The width of ``text`` in Calibri at ``size_pt`` (px at 96 dpi)."""
    return sum(_ADVANCE.get(ch, OTHER) for ch in text) / 2048 * size_pt * 96 / 72


def column_px(width: float) -> int:
    """A column of ``width`` (the file's width, in characters) in pixels, as Excel counts it."""
    return math.trunc((256 * width + math.trunc(128 / DIGIT_PX)) / 256 * DIGIT_PX)


def lines_of(text: str, width_px: float, size_pt: float = SIZE_PT) -> int:
    """The lines ``text`` wraps to in a cell ``width_px`` wide: at spaces, a word longer than a
    line broken where it must be, each of its own line breaks kept."""
    room = max(width_px - PADDING_PX, 1.0)
    space = text_px(" ", size_pt)
    n = 0
    for para in str(text).split("\n"):
        n += 1
        used = 0.0
        for word in para.split(" "):
            w = text_px(word, size_pt)
            if used and used + space + w > room:
                n += 1
                used = 0.0
            elif used:
                used += space
            while w > room:      # a word wider than the cell: broken across lines
                n += 1
                w -= room
            used += w
    return n


def row_height(lines: int, size_pt: float = SIZE_PT) -> float:
    """The height (pt) of a row that shows ``lines`` lines of type ``size_pt``."""
    return LINE_PT * size_pt / SIZE_PT * max(lines, 1)


def span_px(widths: dict[int, float], col: int, span: int, default: float) -> int:
    """The pixels of ``span`` columns from ``col`` (``widths`` by column, ``default`` for others)."""
    return sum(column_px(widths.get(c, default)) for c in range(col, col + span))


def row_heights(cells: Iterable[CellLike], widths: dict[int, float], default_width: float) -> dict[int, float]:
    """The height (pt) of each row that holds a wrapped cell (``Cell.wrap`` columns wide), made
    to show its longest; rows of one line keep the default height (absent)."""
    out: dict[int, float] = {}
    for c in cells:
        if not c.wrap or c.value is None:
            continue
        lines = lines_of(str(c.value), span_px(widths, c.col, c.wrap, default_width))
        if lines > 1:
            out[c.row] = max(out.get(c.row, 0.0), row_height(lines))
    return out


def merges(cells: Iterable[CellLike]) -> list[tuple[int, int, int]]:
    """(row, first column, last column) of each wrapped cell that spans more than its own column."""
    return [(c.row, c.col, c.col + c.wrap - 1) for c in cells if c.wrap and c.wrap > 1]

