"""Rebuild the sample workbooks from the template (run from the repository root):

    python samples/make_samples.py

Each sample holds inputs only; run driftsheet on it to fill in the results.
"""
from __future__ import annotations

from pathlib import Path

from driftsheet.commands.examples import EXAMPLES, SAMPLE_FILES, WINDOW_WINDS, write_example
from driftsheet.model.inputs import Inputs, paper_example
from driftsheet.workbook import layout as L
from driftsheet.workbook.safe_io import save_atomic
from driftsheet.workbook.template import template_bytes

HERE = Path(__file__).resolve().parent
#: The samples, from the package's declarations (driftsheet/commands/examples.py).
SAMPLES = {SAMPLE_FILES[k]: v for k, v in EXAMPLES.items() if k != "launch-window"}
WINDOW_SAMPLE = SAMPLE_FILES["launch-window"]


def synthetic_flights_workbook(path: Path, n: int = 24, k_r: float = 1.5, k_v: float = 0.8, seed: int = 7) -> None:
    """SYNTHETIC recorded flights (no real flight data is bundled): each landing is one pass of
    the model with k_random = 1.5 and k_variability = 0.8, so calibration should find them."""
    import numpy as np

    from driftsheet.model.descent import mean_pass
    from driftsheet.model.montecarlo import landing_points, slice_sigmas
    from driftsheet.workbook.flights import flights_template_bytes
    rng = np.random.default_rng(seed)
    flights, levels = [], []
    for i in range(n):
        rows = [[alt, round(float(rng.uniform(0, 360))), 0, round(float(rng.uniform(3, 25)))] for alt in (0, 1, 2, 5, 10, 18)]
        if rng.random() < 0.6:
            rows[int(rng.integers(1, 4))][2] = 1
        d = paper_example()
        d.update(f214_input=rows, apogee_ft=float(round(rng.uniform(3000, 15000), -2)), main_ft=800.0,
                 launch_alt_ft=float(round(rng.uniform(0, 1200), -1)), k_random=k_r, k_variability=k_v)
        inp = Inputs.from_dict(d)
        prof = mean_pass(inp)
        e, nn = landing_points(prof, slice_sigmas(inp, prof), 1, int(rng.integers(1 << 30)))
        name = f"S{i + 1:02d}"
        flights.append(dict(flight=name, landed_east_m=round(float(e[0]), 1), landed_north_m=round(float(nn[0]), 1),
                            **{k: d[k] for k in L.FLIGHT_INPUT_KEYS}))
        levels += [[name, *r] for r in rows]
    save_atomic(flights_template_bytes(flights, levels), path)


def window_sample() -> None:
    write_example("launch-window", HERE / WINDOW_SAMPLE, winds_dir=HERE)
    print("wrote", HERE / WINDOW_WINDS, "and", HERE / WINDOW_SAMPLE)


#: A dual-deploy design in OpenRocket's format, written here from the format's documentation (not
#: copied from any example file): a 4 in rocket, a 24 in drogue at apogee, a 60 in main at 250 m,
#: and one stored simulation whose data are SYNTHETIC (made here, not by OpenRocket).
DESIGN = "dual-deploy.ork"


def design_xml() -> str:
    rows = []
    apogee_m, t_apogee, t_ground, mass = 1850.0, 16.5, 190.0, 5.6
    for i in range(81):
        t = t_ground * i / 80
        alt = (apogee_m * (1 - (1 - t / t_apogee) ** 2) if t <= t_apogee
               else apogee_m * (1 - ((t - t_apogee) / (t_ground - t_apogee)) ** 1.15))
        rows.append(f"<datapoint>{t:.3f},{max(alt, 0.0):.2f},{mass + (0.9 if t < 2.5 else 0.0):.3f},"
                    f"{95.0 * min(t / t_apogee, 1.0):.2f},{40.0 * min(t / t_apogee, 1.0):.2f}</datapoint>")
    sim = ("<simulation status='loaded'><name>Synthetic, 4 m/s</name><conditions><windaverage>4.0</windaverage>"
           "</conditions><flightdata><databranch name='Sustainer' types='Time,Altitude,Mass,Position East of launch,"
           f"Position North of launch'><event time='{t_apogee}' type='apogee'/><event time='{t_ground}' "
           "type='groundhit'/>" + "".join(rows) + "</databranch></flightdata></simulation>")
    return ("<?xml version='1.0' encoding='utf-8'?>\n<openrocket version='1.9' creator='OpenRocket 23.09'><rocket>"
            "<name>Dual deploy 4in</name><subcomponents><stage><name>Sustainer</name><subcomponents>"
            "<nosecone><name>Nose</name><length>0.40</length><aftradius>0.0508</aftradius></nosecone>"
            "<bodytube><name>Upper</name><length>0.70</length><radius>auto 0.0508</radius><subcomponents>"
            "<parachute><name>Main 60in</name><cd>2.0</cd><deployevent>altitude</deployevent>"
            "<deployaltitude>250.0</deployaltitude><diameter>1.524</diameter></parachute></subcomponents></bodytube>"
            "<bodytube><name>Booster</name><length>0.90</length><radius>0.0508</radius><subcomponents>"
            "<trapezoidfinset><name>Fins</name><fincount>3</fincount><rootchord>0.20</rootchord><tipchord>0.08"
            "</tipchord><sweeplength>0.10</sweeplength><height>0.11</height></trapezoidfinset>"
            "<parachute><name>Drogue 24in</name><cd>1.5</cd><deployevent>apogee</deployevent>"
            "<diameter>0.6096</diameter></parachute></subcomponents></bodytube>"
            "</subcomponents></stage></subcomponents></rocket><simulations>" + sim + "</simulations></openrocket>\n")


#: The same rocket as a RockSim design, in RockSim's millimetres (written here from OpenRocket's
#: RockSim reader, not copied from any example file): Stage3Parts is the sustainer, and the
#: chutes open on the SimulationEvents of their SerialNo. The stored result is SYNTHETIC too.
RKT = "dual-deploy.rkt"


def rocksim_xml() -> str:
    return ("<?xml version='1.0' encoding='utf-8'?>\n<RockSimDocument><FileVersion>4</FileVersion><DesignInformation>"
            "<RocketDesign><Name>Dual deploy 4in</Name><StageCount>1</StageCount><SimulationEventList>"
            "<SimulationEvent><PartSerialNo>21</PartSerialNo><Type>4</Type></SimulationEvent>"
            "<SimulationEvent><PartSerialNo>22</PartSerialNo><Type>5</Type><DeployAltitude>250.0</DeployAltitude>"
            "</SimulationEvent></SimulationEventList><Stage3Parts>"
            "<NoseCone><Name>Nose</Name><Len>400</Len><BaseDia>101.6</BaseDia></NoseCone>"
            "<BodyTube><Name>Upper</Name><Len>700</Len><OD>101.6</OD><AttachedParts><Parachute><Name>Main 60in</Name>"
            "<SerialNo>22</SerialNo><Dia>1524</Dia><SideCount>0</SideCount><DragCoefficient>2.0</DragCoefficient>"
            "</Parachute></AttachedParts></BodyTube>"
            "<BodyTube><Name>Booster</Name><Len>900</Len><OD>101.6</OD><AttachedParts><FinSet><Name>Fins</Name>"
            "<ShapeCode>0</ShapeCode><FinCount>3</FinCount><RootChord>200</RootChord><TipChord>80</TipChord>"
            "<SemiSpan>110</SemiSpan><SweepDistance>100</SweepDistance></FinSet><Parachute><Name>Drogue 24in</Name>"
            "<SerialNo>21</SerialNo><Dia>609.6</Dia><SideCount>0</SideCount><DragCoefficient>1.5</DragCoefficient>"
            "</Parachute></AttachedParts></BodyTube></Stage3Parts></RocketDesign></DesignInformation>"
            "<SimulationResultsList><SimulationResults><SimulationName>Synthetic, 4 m/s</SimulationName>"
            "<MaxAltitude>1850</MaxAltitude><TimeToApogee>16.5</TimeToApogee><LaunchWindLowSpeed>4"
            "</LaunchWindLowSpeed><LaunchWindHighSpeed>4</LaunchWindHighSpeed></SimulationResults>"
            "</SimulationResultsList></RockSimDocument>\n")


def design_sample() -> None:
    import io
    import zipfile
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        info = zipfile.ZipInfo("rocket.ork", date_time=(2026, 1, 1, 0, 0, 0))
        z.writestr(info, design_xml())
    save_atomic(buf.getvalue(), HERE / DESIGN)
    print("wrote", HERE / DESIGN)
    save_atomic(rocksim_xml().encode(), HERE / RKT)
    print("wrote", HERE / RKT)


def main() -> None:
    for name, changes in SAMPLES.items():
        d = paper_example()
        d.update(changes)
        save_atomic(template_bytes(Inputs.from_dict(d)), HERE / name)
        print("wrote", HERE / name)
    window_sample()
    design_sample()
    synthetic_flights_workbook(HERE / "flights-synthetic.xlsx")
    print("wrote", HERE / "flights-synthetic.xlsx")
    readme_pictures()


def book_inputs(path: Path) -> Inputs:
    """The inputs of the bundled book at ``path``, as a run of it reads them: the pictures are
    drawn from the book the README tells the reader to run, never from a second copy of its
    inputs (a book holds its own values of every default, so a copy made from today's
    defaults drew 11.96 % where the committed book gave 10.71 %)."""
    from driftsheet.workbook.reader import read_book_inputs
    book = read_book_inputs(path, path.read_bytes())
    return Inputs.from_dict(book.values)


def readme_pictures() -> None:
    """The README's pictures, each from the bundled book it shows (run as the README runs it):
    the paper example's scatter and wind profile, its one-page RSO report, the same flight
    under the three wind-error models, and the launch-window sample's window and limits
    pages."""
    from driftsheet import simulate
    from driftsheet.outputs.figures import error_models_figure, overview_figure, plt
    from driftsheet.outputs.rso_page import report_figure
    inputs = book_inputs(HERE / "paper-example.xlsx")
    result = simulate(inputs, points=10_000, seed=1)
    for name, fig, dpi in (("paper-example.png", overview_figure(result), 110),
                           ("paper-example-report.png", report_figure(result, "2026-01-01 00:00:00",
                                                                     "paper-example.xlsx"), 90),
                           ("error-models.png", error_models_figure(inputs), 80)):
        fig.savefig(HERE / name, format="png", dpi=dpi)
        plt.close(fig)
        print("wrote", HERE / name)
    from driftsheet.outputs.window_page import window_figure
    from driftsheet.commands.window import run_window
    o = run_window(HERE / WINDOW_SAMPLE, points=5000, write=False)
    fig = window_figure(o.window, o.about, WINDOW_SAMPLE)
    fig.savefig(HERE / "launch-window.png", format="png", dpi=80)
    plt.close(fig)
    print("wrote", HERE / "launch-window.png")
    from driftsheet.commands.limits import run_limits
    from driftsheet.outputs.limits_page import limits_figure
    o = run_limits(HERE / WINDOW_SAMPLE, hours=True, area_radius_m=500.0, write=False)
    fig = limits_figure(o, o.about, WINDOW_SAMPLE)
    fig.savefig(HERE / "limits.png", format="png", dpi=80)
    plt.close(fig)
    print("wrote", HERE / "limits.png")


if __name__ == "__main__":
    main()
