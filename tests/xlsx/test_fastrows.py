"""Rows formatted by numpy say the same numbers as Python's own formatting."""

import re

import numpy as np

from driftsheet.xlsx.fastrows import BLOCK_ROWS, fits, numeric_rows
from driftsheet.xlsx.sheetxml import DATA_DIGITS

NUMBER = re.compile(rb"-?(0|[1-9][0-9]*)(\.[0-9]*[1-9])?")


def cells(chunks):
    rows = re.findall(rb'<row r="([0-9]+)">(.*?)</row>', b"".join(chunks))
    return [(int(r), re.findall(rb'<c(?: r="([A-Z]+)([0-9]+)")?(?: s="[0-9]+")?><v>([^<]*)</v></c>', body))
            for r, body in rows]


def test_every_number_is_its_value_to_ten_significant_digits():
    rng = np.random.default_rng(5)
    n = 20_000
    mags = 10.0 ** rng.uniform(-8, 14, n)
    x = mags * rng.choice([-1.0, 1.0], n)
    x[:50] = 0.0
    x[50:100] = -0.0
    x[100:200] = np.round(x[100:200])          # whole numbers held as floats
    x[200:300] = 10.0 ** rng.integers(-7, 14, 100)   # exact powers of ten, where log10 is borderline
    x[300:400] = np.nextafter(x[200:300], 0)  # just under them
    ints = rng.integers(-10 ** 12, 10 ** 12, n)
    assert fits(x) and fits(ints)
    got = cells(numeric_rows(7, n, [(None, 0, x, False), (None, 5, ints, True)], DATA_DIGITS))
    assert [r for r, _ in got] == list(range(7, 7 + n))
    for i, (_, cs) in enumerate(got):
        (_, _, a), (_, _, b) = cs
        assert NUMBER.fullmatch(a) and NUMBER.fullmatch(b), (a, b)
        assert int(b) == ints[i]
        v = float(a)
        assert abs(v - x[i]) <= 5.000001e-10 * abs(x[i]), (x[i], a)
        # the same number as Python's %.10g, below 1e10; above it every whole digit (more exact)
        assert v == (float(f"%.{DATA_DIGITS}g" % x[i]) if abs(x[i]) < 10 ** DATA_DIGITS else np.rint(x[i])), (x[i], a)


def test_cell_references_and_blocks():
    n = BLOCK_ROWS + 3
    v = np.arange(n, dtype=np.float64) / 8
    chunks = list(numeric_rows(2, n, [("B", 3, v, False), ("D", 0, v, False)], DATA_DIGITS))
    assert len(chunks) == 2
    got = cells(chunks)
    r, cs = got[-1]
    assert r == n + 1 and cs == [(b"B", str(n + 1).encode(), repr(float(v[-1])).encode()),
                                 (b"D", str(n + 1).encode(), repr(float(v[-1])).encode())]
    assert b'<c r="B2" s="3"><v>0</v></c><c r="D2"><v>0</v></c>' in chunks[0]


def test_what_numpy_may_not_format_goes_the_slow_way():
    assert not fits(np.array([1.0, np.nan]))
    assert not fits(np.array([1e15]))
    assert not fits(np.array([1.0, 3e-9]))        # ten digits of it need more than 18 decimals
    assert not fits([1.0, 2.0])
    assert fits(np.array([0.0, 1e-8, -2.5]))


def test_blocks_formatted_in_parallel_come_out_in_order_and_the_same():
    """numeric_rows's worker threads format blocks ahead of the reader: the bytes are those of
    one thread, block by block in order; a reader that stops early stops the workers."""
    n = 4 * BLOCK_ROWS + 11
    rng = np.random.default_rng(2)
    cols = [(None, 3, rng.normal(0, 1e3, n), False), (None, 0, np.arange(n), True)]
    one = list(numeric_rows(5, n, cols, DATA_DIGITS, workers=1))
    two = list(numeric_rows(5, n, cols, DATA_DIGITS, workers=2))
    assert len(one) == 5 and two == one
    gen = numeric_rows(5, n, cols, DATA_DIGITS, workers=2)
    assert next(gen) == one[0]
    gen.close()                               # leaving early: no error, nothing left running
    import threading
    assert not [t for t in threading.enumerate() if t.name.startswith("xlsx-format")]


def test_a_streamed_part_is_made_in_the_writing_thread_until_it_is_big():
    """The zip writer takes a streamed part's chunks itself up to ``after`` bytes (no thread
    for a small sheet); past that, a second thread makes the rest ahead. Every chunk comes
    once, in order, either way."""
    import threading
    from driftsheet.xlsx.ooxml import ahead_when_big
    made_in = []

    def chunks(n):
        for i in range(n):
            made_in.append(threading.current_thread().name)
            yield bytes([65 + i]) * 4

    assert b"".join(ahead_when_big(chunks(10), after=10)) == b"".join(bytes([65 + i]) * 4 for i in range(10))
    assert made_in[:3] == [threading.current_thread().name] * 3          # 4, 8, 12 bytes: past 10 at the third
    assert set(made_in[3:]) == {"xlsx-rows"}
    made_in.clear()
    assert len(list(ahead_when_big(chunks(10), after=1000))) == 10
    assert set(made_in) == {threading.current_thread().name}
