"""Benchmark of a launch window against the same runs made one by one, in the same run.

A book with 24 hourly profiles stored (the launch-window sample's flight, its day of winds
repeated to 24 hours) is timed, best of ``--repeat``:
  baseline  24 x driftsheet.simulate, one for each hour's inputs at ``--points`` passes (the
            hours' inputs prepared beforehand, so this is the model alone; the other error
            models compared only where the window compares them, under advice_rule cautious);
  window    run_window on a copy of the book: check and read the file once, set up and fly
            each hour, write the Launch Window sheet and its charts, save.
It prints both and the ratio window/baseline; the issue asks for at most 1.2.

    python benchmarks/bench_window.py [--points 100000] [--hours 24] [--repeat 2] [--failures]
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import driftsheet
from driftsheet.model.inputs import Inputs, paper_example
from driftsheet.commands.wind import fetch_winds
from driftsheet.commands.window import hours_asked, plan_hours, run_window
from driftsheet.workbook import layout as L
from driftsheet.workbook.forecast_sheets import read_stored
from driftsheet.workbook.template import template_bytes

ROOT = Path(__file__).resolve().parent.parent
from driftsheet.commands.examples import EXAMPLES, window_winds_csv  # noqa: E402
sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import best  # noqa: E402


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--points", type=int, default=100_000)
    p.add_argument("--hours", type=int, default=24)
    p.add_argument("--repeat", type=int, default=2)
    p.add_argument("--failures", action="store_true", help="keep the sample's failure probabilities")
    a = p.parse_args()
    flight = dict(EXAMPLES["launch-window"])
    if not a.failures:
        flight.update(p_main_fails_pct=0.0, p_drogue_fails_pct=0.0, p_nothing_opens_pct=0.0)
    d = paper_example()
    d.update(flight, points=a.points, seed=1)
    with tempfile.TemporaryDirectory() as tmp:
        master, book, csv = Path(tmp) / "master.xlsx", Path(tmp) / "book.xlsx", Path(tmp) / "winds.csv"
        master.write_bytes(template_bytes(Inputs.from_dict(d)))
        csv.write_text(window_winds_csv(a.hours))  # the sample's day, repeated
        fetch_winds(master, csv=csv)
        data = master.read_bytes()
        stored = read_stored(master, data, L.FORECAST_SHEET)
        inp = Inputs.from_dict(d)
        planned = plan_hours(inp, stored, None, hours_asked(stored, None, None))
        assert len(planned) == a.hours and all(p.inputs is not None for p in planned)

        def baseline():   # as the window flies each hour: the other models only under advice_rule cautious
            for p in planned:
                driftsheet.simulate(p.inputs, wind_source=p.source, compare_models=inp.advice_rule == "cautious")

        def window():
            shutil.copy(master, book)
            run_window(book)

        window()  # warm up
        t_base = best(baseline, a.repeat)
        t_win = best(window, a.repeat)
    print(f"driftsheet {driftsheet.__version__}: {a.hours} hours x {a.points:,} passes"
          f"{' with failure modes' if a.failures else ''}, best of {a.repeat}")
    print(f"  {a.hours} x simulate      {t_base:7.2f} s")
    print(f"  window              {t_win:7.2f} s   ({t_win / t_base:.3f} x the {a.hours} runs; target at most 1.2)")


if __name__ == "__main__":
    main()
