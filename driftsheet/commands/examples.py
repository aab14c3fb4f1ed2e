"""The bundled example books, built from code so that an installed wheel has them too
(`driftsheet new BOOK --example NAME`); ``samples/make_samples.py`` writes the repository's
copies from the same declarations."""
from __future__ import annotations

import datetime
import math
import os
import tempfile
from pathlib import Path

from ..errors import DriftsheetError
from ..model.inputs import Inputs, paper_example

#: Each example's inputs, as changes to the paper's example.
EXAMPLES: dict[str, dict] = {
    # The paper's Figures 7-11, with rho0 = 1.225 kg/m3 (docs/MODEL.md "Density law"), placed at
    # an illustrative site (not a real range) with apogee 150 m west of the pad and a six-sided
    # range boundary.
    "paper": dict(
        apogee_offset_m=150.0, apogee_offset_bearing_deg=270.0, launch_lat_deg=53.0, launch_lon_deg=-1.0,
        range_polygon=[[-2000, -1500], [-1200, -2200], [1500, -1800], [2200, 500], [800, 1800], [-1600, 1400]]),
    # A CPR flight to 18,000 ft AGL from a 1,000 ft site: drogue from apogee, main at 800 ft,
    # on a brisk westerly day (F214 winds veer and strengthen with height).
    "cpr": dict(
        f214_input=[[24, 270, 0, 55], [18, 265, 0, 45], [10, 255, 0, 32], [5, 245, 0, 22], [2, 235, 0, 16],
                    [1, 225, 0, 12], [0, 215, 0, 8]],
        apogee_ft=18000, main_ft=800, mass_kg=12.5, body_diameter_in=4.0, body_length_in=96.0, fin_area_sqin=40.0,
        drogue_diameter_in=24.0, drogue_cd=1.5, main_diameter_in=84.0, main_cd=2.2, launch_alt_ft=1000.0,
        points=10000, seed=1, range_radius_m=3000.0),
    # A motor-ejection flight to 3,000 ft: the main opens at apogee; light winds with a
    # variable (VRB) layer near 2,000 ft, as the F214 often shows under a ridge.
    "motor-ejection": dict(
        f214_input=[[10, 300, 0, 18], [5, 300, 0, 10], [2, "VRB", 1, 5], [1, 310, 0, 8], [0, 320, 0, 5]],
        apogee_ft=3000, main_ft=3000, mass_kg=2.4, body_diameter_in=2.6, body_length_in=48.0, fin_area_sqin=12.0,
        drogue_diameter_in=0.0, drogue_cd=1.5, main_diameter_in=36.0, main_cd=1.8, launch_alt_ft=250.0,
        points=10000, seed=1, range_radius_m=600.0),
    # A club launch day: a 10,000 ft dual-deploy flight with failure probabilities set, and
    # twelve hourly profiles (08Z to 19Z) from a CSV table: a morning breeze that drops to near
    # calm around midday, then a front that brings a strengthening south-westerly.
    "launch-window": dict(
        apogee_ft=10000, main_ft=700, mass_kg=6.0, body_diameter_in=4.0, body_length_in=80.0, fin_area_sqin=30.0,
        drogue_diameter_in=18.0, drogue_cd=1.5, main_diameter_in=60.0, main_cd=2.0, launch_alt_ft=300.0,
        points=20000, seed=1, range_radius_m=2000.0, launch_lat_deg=53.0, launch_lon_deg=-1.0,
        apogee_offset_m=100.0, apogee_offset_bearing_deg=250.0,
        p_main_fails_pct=2.0, p_drogue_fails_pct=1.0, p_nothing_opens_pct=0.5),
}
#: The repository's file of each example.
SAMPLE_FILES = {"paper": "paper-example.xlsx", "cpr": "cpr-18000ft-drogue.xlsx",
                "motor-ejection": "motor-ejection-3000ft.xlsx", "launch-window": "launch-window.xlsx"}
WINDOW_WINDS = "launch-window-winds.csv"
WINDOW_HEIGHTS_FT = (330, 1000, 2000, 3000, 5000, 7000, 10000, 14000)


def example_inputs(name: str) -> Inputs:
    if name not in EXAMPLES:
        raise DriftsheetError(f"--example is {name!r}; expected one of {', '.join(EXAMPLES)}")
    d = paper_example()
    d.update(EXAMPLES[name])
    return Inputs.from_dict(d)


def window_winds_csv(hours: int = 12) -> str:
    """The hourly wind table of the launch-window example from 08Z: time, height, direction,
    speed. Beyond its twelve hours (for a benchmark) the day repeats."""
    start = datetime.datetime(2027, 6, 12, 8, tzinfo=datetime.timezone.utc)
    lines = ["time,height_ft,direction_deg,speed_kt"]
    for h in range(hours):
        d = h % 12
        surface = 3.0 + 9.0 * math.cos(math.pi * d / 8.0) ** 2 if d < 8 else 3.0 + 3.5 * (d - 7)
        veer = 200.0 + 6.0 * d
        t = (start + datetime.timedelta(hours=h)).strftime("%Y-%m-%dT%H:00Z")
        for z in WINDOW_HEIGHTS_FT:
            speed = surface * (1.0 + z / 6000.0)
            lines.append(f"{t},{z},{(veer + z / 400.0) % 360:.0f},{speed:.1f}")
    return "\n".join(lines) + "\n"


def _free_or_same(path: Path, text: str) -> bool:
    """May ``path`` hold the wind table: nothing there (not even a dangling link), or a
    regular file, not a link, that holds it already. Anything else of the user's is left."""
    if not os.path.lexists(path):
        return True
    if path.is_symlink() or not path.is_file():
        return False
    try:
        return path.read_bytes() == text.encode("utf-8")
    except OSError:
        return False


def write_example(name: str, path: Path, winds_dir: Path | None = None) -> None:
    """Write example ``name`` to ``path`` (atomically). The launch-window example then stores
    its twelve hours from its wind table, written into ``winds_dir`` (default: beside the book,
    so the file the Forecast sheet cites is there; a temporary folder if a different file of
    that name is there already) under the name the Forecast sheet cites."""
    from ..workbook.safe_io import save_atomic, write_new
    from ..workbook.template import template_bytes
    data = template_bytes(example_inputs(name))
    if name != "launch-window":
        save_atomic(data, path)
        return
    from .wind import fetch_winds
    real = Path(path).resolve()
    target = Path(os.path.abspath(path))
    table = window_winds_csv()
    beside = real.parent / WINDOW_WINDS   # the table the Forecast sheet cites, beside the book
    if winds_dir is None and _free_or_same(beside, table):
        winds_dir = real.parent
    with tempfile.TemporaryDirectory() as tmp:
        where = Path(winds_dir or tmp)
        made = not os.path.lexists(where / WINDOW_WINDS)
        if made:
            write_new(where / WINDOW_WINDS, table.encode("utf-8"))
        book = Path(tmp) / "book" / real.name   # the example is made whole here, then saved once in its place
        book.parent.mkdir()
        book.write_bytes(data)
        here = os.getcwd()
        os.chdir(where)  # the Forecast sheet names the table as the user would see it, beside the book
        try:
            fetch_winds(book, csv=Path(WINDOW_WINDS))
            save_atomic(book.read_bytes(), target)   # by its absolute name: the folder here may be the temporary one
        except BaseException:
            if made:    # a failed example leaves nothing of its own behind
                os.unlink(where / WINDOW_WINDS)
            raise
        finally:
            os.chdir(here)
