"""Rows of numbers as worksheet XML, formatted by numpy a block at a time: the Landing Points
sheet of a million passes in about a second, where formatting each number in Python takes
several.

A block of rows is laid out as a byte matrix, one row of the sheet a row of the matrix: the
fixed text (``<row r="``, ``"><c s="5"><v>``, ...) written down its columns, each number's
characters looked up four digits at a time, and the unused places of shorter numbers marked
with a zero byte, which is dropped when the block is joined. Numbers are written as
:mod:`sheetxml` promises: whole numbers exactly, others to
:data:`~driftsheet.xlsx.sheetxml.DATA_DIGITS` significant digits each, in fixed notation
with trailing zeros dropped.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

#: Rows formatted together (the matrix of a block stays a few tens of MB).
BLOCK_ROWS = 1 << 16
#: The byte that marks an unused place; dropped when a block is joined.
SENTINEL = 0
_POW10 = 10 ** np.arange(19, dtype=np.int64)
#: The four ASCII digits of 0000 to 9999, one row each.
_QUADS = (48 + (np.arange(10_000)[:, None] // np.array([1000, 100, 10, 1]) % 10)).astype(np.uint8)
#: The same four bytes of each as one 32-bit word (the memory is the same whatever the byte order).
_QUAD_WORDS = _QUADS.view(np.uint32).ravel()
_MINUS, _DOT = 45, 46
#: Decimals at most (a number's decimals times 10 must stay inside an int64); columns with
#: smaller non-zero numbers go the slow way (:func:`fits`).
MAX_DECIMALS = 18
#: The smallest non-zero magnitude :func:`fits` lets through: ``DATA_DIGITS`` significant
#: digits of it need MAX_DECIMALS decimals.
SMALLEST = 1e-8


def _width(v: np.ndarray) -> int:
    """Places for the largest of the non-negative integers ``v``."""
    return max(1, len(str(int(v.max())))) if v.size else 1


def _digits(v: np.ndarray, width: int) -> np.ndarray:
    """The decimal digits of non-negative integers ``v`` as ASCII in ``width`` places, with
    leading zeros (blanked by :func:`_drop_leading` where wanted). Four digits are looked up
    and stored at a time, as one 32-bit word of the table's four bytes."""
    quads = -(-width // 4)
    out = np.empty((v.size, quads), np.uint32)
    rem = v
    for j in range(quads - 1, -1, -1):
        rem, r = np.divmod(rem, 10_000)
        out[:, j] = _QUAD_WORDS[r]
    return out.view(np.uint8).reshape(v.size, 4 * quads)[:, 4 * quads - width:]


def _drop_leading(d: np.ndarray, v: np.ndarray) -> None:
    """Blank the leading zeros of ``d``, the digits of ``v`` (0 keeps its one digit)."""
    count = np.searchsorted(_POW10[1:], v, side="right") + 1
    d[np.arange(d.shape[1])[None, :] < (d.shape[1] - count)[:, None]] = SENTINEL


def number_field(x: np.ndarray, whole: bool, digits: int) -> np.ndarray:
    """The characters of ``x`` (one row each) as a byte matrix with :data:`SENTINEL` where a
    shorter number leaves a place empty: whole numbers exactly, others rounded to ``digits``
    significant digits each (as ``%.{digits}g`` would, in fixed notation)."""
    n = x.size
    if whole:
        ip, fp, k_row, K = np.abs(x.astype(np.int64)), None, None, 0
        scaled = ip
    else:
        ax = np.abs(x)
        with np.errstate(divide="ignore"):
            e = np.floor(np.log10(np.where(ax > 0, ax, 1.0))).astype(np.int64)
        e -= ax < 10.0 ** e                       # log10 can be one out next to a power of ten
        e += ax >= 10.0 ** (e + 1)
        k_row = np.clip(digits - 1 - e, 0, MAX_DECIMALS)  # decimals of each number
        K = int(k_row.max()) if n else 0
        scaled = np.rint(ax * 10.0 ** k_row).astype(np.int64)    # at most `digits` digits
        ip, fp = np.divmod(scaled, _POW10[k_row])
    wi = _width(ip)
    out = np.empty((n, 1 + wi + (K + 1 if K else 0)), np.uint8)
    nonzero = scaled != 0                 # -0.0000001, written 0, takes no minus sign
    out[:, 0] = np.where((x < 0) & nonzero, _MINUS, SENTINEL)
    body = _digits(ip, wi)
    _drop_leading(body, ip)
    out[:, 1:1 + wi] = body
    if K and fp is not None and k_row is not None:   # (K > 0 only where the numbers are not whole)
        frac = _digits(fp * _POW10[K - k_row], K)   # each number's decimals, left-aligned in K places
        tail = np.flip(frac != 48, 1)
        last = np.where(tail.any(1), K - 1 - tail.argmax(1), -1)   # the last digit kept
        frac[np.arange(K)[None, :] > last[:, None]] = SENTINEL
        out[:, 1 + wi] = np.where(last >= 0, _DOT, SENTINEL)
        out[:, 2 + wi:] = frac
    return out


def numeric_rows(first_row: int, rows: int, cols, digits: int, workers: int = 2) -> Iterator[bytes]:
    """The ``<row>`` elements of ``rows`` rows from ``first_row``, every cell a number, a block
    of :data:`BLOCK_ROWS` rows at a time, in order: ``cols`` are (column letter, or None where
    the columns are A, B, C... without gaps; style index; values array; whole numbers?).
    ``workers`` threads format the blocks, a few ahead of the reader (numpy releases the
    GIL), so a million rows take about half the time on two cores."""
    starts = range(0, rows, BLOCK_ROWS)
    if len(starts) < 2 or workers < 2:
        for a in starts:
            yield _block(first_row, a, min(a + BLOCK_ROWS, rows), cols, digits)
        return
    from collections import deque
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(workers, thread_name_prefix="xlsx-format") as pool:
        pending: deque = deque()
        try:
            for a in starts:
                pending.append(pool.submit(_block, first_row, a, min(a + BLOCK_ROWS, rows), cols, digits))
                if len(pending) > workers:
                    yield pending.popleft().result()
            while pending:
                yield pending.popleft().result()
        finally:
            for f in pending:
                f.cancel()


def _block(first_row: int, a: int, b: int, cols, digits: int) -> bytes:
    """Rows ``first_row + a`` to ``first_row + b - 1`` (the values ``[a:b]`` of each column)."""
    r = np.arange(first_row + a, first_row + b, dtype=np.int64)
    row_no = _digits(r, _width(r))
    _drop_leading(row_no, r)
    pieces: list = [b'<row r="', row_no, b'">']
    for letter, style, values, whole in cols:
        s = f' s="{style}"' if style else ""
        if letter:
            pieces += [f'<c r="{letter}'.encode(), row_no, f'"{s}><v>'.encode()]
        else:
            pieces.append(f"<c{s}><v>".encode())
        pieces += [number_field(np.asarray(values[a:b]), whole, digits), b"</v></c>"]
    pieces.append(b"</row>")
    m = np.empty((b - a, sum(len(p) if isinstance(p, bytes) else p.shape[1] for p in pieces)), np.uint8)
    at = 0
    for p in pieces:
        w = len(p) if isinstance(p, bytes) else p.shape[1]
        m[:, at:at + w] = np.frombuffer(p, np.uint8) if isinstance(p, bytes) else p
        at += w
    flat = m.ravel()
    return flat[flat != SENTINEL].tobytes()


def fits(values) -> bool:
    """Can a column go through :func:`numeric_rows`: a numpy array of finite numbers below
    1e15 (where a float's every whole digit is exact) and, but for zeros, at least
    :data:`SMALLEST`."""
    if not isinstance(values, np.ndarray) or values.dtype.kind not in "iuf":
        return False
    if values.dtype.kind != "f" or not values.size:
        return True
    ax = np.abs(values)
    return bool(np.isfinite(values).all()) and float(ax.max()) < 1e15 and not bool(((ax > 0) & (ax < SMALLEST)).any())


def whole_numbers(values: np.ndarray) -> bool:
    """Are ``values`` written exactly as integers (an integer dtype)."""
    return values.dtype.kind in "iu"
