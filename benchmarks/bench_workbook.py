"""Benchmark of a whole workbook run against the model alone, in the same run.

For the paper sample at 10,000 points (seed 1) it times, best of ``--repeat``:
  model     driftsheet.simulate on the sample's inputs (the passes and their statistics);
  workbook  run_book on a copy of the sample: check and read the file, simulate, build the
            write plan (the Report sheet's picture included), write the results in place.
It prints both, the time outside the model (workbook - model) and the ratio workbook/model.
The issue that introduced writing only driftsheet's own parts asks that the time outside the
model must not grow; run this before and after such a change on the same machine.

    python benchmarks/bench_workbook.py [--points 10000] [--repeat 5] [--sample samples/paper-example.xlsx]
"""
from __future__ import annotations

import argparse
import sys
import shutil
import tempfile
from pathlib import Path

import driftsheet
from driftsheet.commands.run import run_book
sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import best

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--points", type=int, default=10_000)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--sample", type=Path, default=ROOT / "samples" / "paper-example.xlsx")
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as d:
        book = Path(d) / "book.xlsx"
        shutil.copy(a.sample, book)
        outcome = run_book(book, points=a.points, seed=1)  # warm up, and the inputs for the model alone
        inputs = outcome.result.inputs

        def whole():
            shutil.copy(a.sample, book)
            run_book(book, points=a.points, seed=1)

        t_model = best(lambda: driftsheet.simulate(inputs, points=a.points, seed=1), a.repeat)
        t_book = best(whole, a.repeat)
    print(f"driftsheet {driftsheet.__version__}: {a.sample.name}, {a.points:,} points, best of {a.repeat}")
    print(f"  model alone         {t_model:7.3f} s")
    print(f"  workbook run        {t_book:7.3f} s   ({t_book / t_model:.2f} x the model)")
    print(f"  outside the model   {t_book - t_model:7.3f} s")


if __name__ == "__main__":
    main()
