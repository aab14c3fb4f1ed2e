"""Benchmark of the ascent in the Monte-Carlo passes (issue 41).

It times, in the same run, driftsheet.simulate on the paper's example book with a range
boundary (the forecast error model, the other error models compared), 10^6 passes:
  without  ascent = no: the apogee and offset typed as the ascent flew them;
  with     ascent = yes: the apogee flown from a real motor file (tests/data/motors/), every
           pass's apogee answering its own wind errors, the body's pitch from the book's margin;
  design   ascent = yes from a real OpenRocket design's stored simulation (../shared/designs/),
           the body's pitch from its data branch (CNa, CP, CG, inertia: the finest steps);
and prints the ratios to without. Goal (issue 41): with <= 3 x without at 10^6 passes.

    python benchmarks/bench_ascent.py [--points 1000000] [--repeat 3]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import driftsheet
from driftsheet.model.ascent_source import MOTOR, AscentSource
from driftsheet.model.inputs import Inputs, paper_example
from driftsheet.model.motor import read_eng

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import best

MOTOR_FILE = Path(__file__).resolve().parents[1] / "tests" / "data" / "motors" / "Cesaroni_M1670.eng"
DESIGN = Path(__file__).resolve().parents[2] / "shared" / "designs" / "openrocket--Simulation_scripting.ork"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    source = AscentSource(MOTOR, MOTOR_FILE.name, motor=read_eng(MOTOR_FILE.read_text()))
    d = paper_example()
    d.update(ascent_cd=0.5, range_radius_m=3000.0, seed=1)
    inp = Inputs.from_dict(d)
    from driftsheet.commands.ascent import design_sources
    design = design_sources(DESIGN, first=True)[0]
    r = driftsheet.simulate(inp.replace(ascent=True), points=1000, ascent=source)
    rd = driftsheet.simulate(inp.replace(ascent=True), points=1000, ascent=design)
    # each against the same book without the ascent, its apogee and offset typed as the ascent flew them
    typed, typed_d = r.inputs.replace(ascent=False), rd.inputs.replace(ascent=False)
    without = best(lambda: driftsheet.simulate(typed, points=a.points), a.repeat)
    with_ascent = best(lambda: driftsheet.simulate(inp.replace(ascent=True), points=a.points, ascent=source), a.repeat)
    without_d = best(lambda: driftsheet.simulate(typed_d, points=a.points), a.repeat)
    with_design = best(lambda: driftsheet.simulate(inp.replace(ascent=True), points=a.points, ascent=design), a.repeat)
    print(f"driftsheet {driftsheet.__version__}: paper example with a 3 km range, {a.points:,} passes, "
          f"weathercock {inp.weathercock}")
    print(f"  motor:  apogee {r.apogee_point.describe()}")
    print(f"  design: apogee {rd.apogee_point.describe()}")
    print(f"motor:  without the ascent {without:7.3f} s, with it {with_ascent:7.3f} s   "
          f"{with_ascent / without:5.2f} x without (goal <= 3)")
    print(f"design: without the ascent {without_d:7.3f} s, with it {with_design:7.3f} s   "
          f"{with_design / without_d:5.2f} x without (goal <= 3)")


if __name__ == "__main__":
    main()
