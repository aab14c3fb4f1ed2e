"""Benchmark of `driftsheet limits` over six hours against `driftsheet window` over the same six
hours of the same book, in the same run (issue 36: limits within 3x window).

The launch-window sample (its default 20,000 passes, failure modes set, the forecast error
model) is copied, and each command runs on the copy as the command line runs it (read the
book, fly, write its sheet, save), best of ``--repeat``:
  window   run_window over the six hours: one run of the model an hour;
  limits   run_limits over the same hours: every apogee from 100 ft to the top of the winds
           in each hour, the best pad in a 500 m launch area, and the limit there.
It prints both and the ratio limits/window; the issue asks for at most 3.

    python benchmarks/bench_limits.py [--hours 6] [--points 20000] [--repeat 3]
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import driftsheet
from driftsheet.commands.limits import run_limits
from driftsheet.commands.window import run_window

ROOT = Path(__file__).resolve().parent.parent
SAMPLE = ROOT / "samples" / "launch-window.xlsx"
sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import best  # noqa: E402

FIRST = "2027-06-12T08:00Z"   # the sample's first stored hour


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--hours", type=int, default=6)
    p.add_argument("--points", type=int, default=None, help="passes (default: the book's)")
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args()
    last = f"2027-06-12T{8 + a.hours - 1:02d}:00Z"
    with tempfile.TemporaryDirectory() as tmp:
        book = Path(tmp) / "book.xlsx"

        def window():
            shutil.copy(SAMPLE, book)
            run_window(book, start=FIRST, end=last, points=a.points)

        def limits():
            shutil.copy(SAMPLE, book)
            run_limits(book, start=FIRST, end=last, points=a.points, area_radius_m=500.0)

        window()   # warm up: imports, the template's parts
        limits()
        t_win = best(window, a.repeat)
        t_lim = best(limits, a.repeat)
    passes = f"{a.points:,}" if a.points else "the book's"
    print(f"driftsheet {driftsheet.__version__}: the launch-window sample, {a.hours} hours from {FIRST}, "
          f"{passes} passes, best of {a.repeat}")
    print(f"  window   {t_win:7.2f} s")
    print(f"  limits   {t_lim:7.2f} s   ({t_lim / t_win:.2f} x the window; target at most 3)")


if __name__ == "__main__":
    main()
