"""The rocket from its OpenRocket design (issue 23): design files made here from the format's
own documentation (docs of OpenRocket's .ork), never copied from example files."""
import gzip
import io
import math
import zipfile

import openpyxl
import pytest

from driftsheet import Inputs
from driftsheet.errors import DriftsheetError
from driftsheet.model.inputs import SPEC_BY_KEY
from driftsheet.units import FT, INCH
from driftsheet.workbook import layout as L
from driftsheet.workbook.reader import read_book_inputs
from helpers import ROOT, cli, digest, new_book


def chute(name, diameter, cd="1.2", event="altitude", altitude=200.0):
    return (f"<parachute><name>{name}</name><cd>{cd}</cd><deployevent>{event}</deployevent>"
            f"<deployaltitude>{altitude}</deployaltitude><diameter>{diameter}</diameter></parachute>")


def simulation(name, apogee_m=1500.0, mass=4.2, east=120.0, north=-50.0, t_apogee=14.0, t_ground=140.0):
    rows = []
    for i in range(61):
        t = t_ground * i / 60
        alt = apogee_m * (1 - ((t - t_apogee) / (t_ground - t_apogee)) ** 2 if t > t_apogee else 1 - (1 - t / t_apogee) ** 2)
        rows.append(f"<datapoint>{t},{max(alt, 0.0)},{mass + (0.5 if t < 3 else 0.0)},{east * min(t / t_apogee, 1.5)},"
                    f"{north * min(t / t_apogee, 1.5)}</datapoint>")
    return (f"<simulation status='loaded'><name>{name}</name><conditions><windaverage>3.0</windaverage>"
            f"</conditions><flightdata maxaltitude='{apogee_m}'><databranch name='Sustainer' "
            f"types='Time,Altitude,Mass,Position East of launch,Position North of launch'>"
            f"<event time='{t_apogee}' type='apogee'/><event time='{t_ground}' type='groundhit'/>"
            + "".join(rows) + "</databranch></flightdata></simulation>")


def design(chutes, sims="", fins="<trapezoidfinset><name>Fins</name><fincount>3</fincount><rootchord>0.15</rootchord>"
           "<tipchord>0.05</tipchord><height>0.08</height></trapezoidfinset>", extra=""):
    return (f"<?xml version='1.0' encoding='utf-8'?><openrocket version='1.9' creator='OpenRocket 23.09'>"
            f"<rocket><name>Test rocket</name><subcomponents><stage><name>Sustainer</name><subcomponents>"
            f"<nosecone><length>0.30</length><aftradius>0.0508</aftradius></nosecone>"
            f"<bodytube><length>1.20</length><radius>auto</radius><subcomponents>{fins}{chutes}</subcomponents>"
            f"</bodytube><bodytube><length>0.50</length><radius>0.0508</radius></bodytube>{extra}"
            f"</subcomponents></stage></subcomponents></rocket><simulations>{sims}</simulations></openrocket>")


def as_zip(xml: str) -> bytes:
    b = io.BytesIO()
    with zipfile.ZipFile(b, "w") as z:
        z.writestr("rocket.ork", xml)
    return b.getvalue()


# --- RockSim (.rkt): plain XML in millimetres and grams, stages numbered from the top (Stage3Parts is the
# sustainer), deployments as SimulationEvents keyed by the part's SerialNo (OpenRocket's RockSim reader).

def rkt_chute(name, serial, dia_mm, cd="1.5", extra=""):
    return (f"<Parachute><Name>{name}</Name><SerialNo>{serial}</SerialNo><Dia>{dia_mm}</Dia>"
            f"<DragCoefficient>{cd}</DragCoefficient>{extra}</Parachute>")


def rkt_event(serial, kind, altitude_m=None):
    return (f"<SimulationEvent><PartSerialNo>{serial}</PartSerialNo><Type>{kind}</Type>"
            + (f"<DeployAltitude>{altitude_m}</DeployAltitude>" if altitude_m is not None else "") + "</SimulationEvent>")


def rkt(chutes, events="", sims="", fins="<FinSet><Name>Fins</Name><ShapeCode>0</ShapeCode><RootChord>150</RootChord>"
        "<TipChord>50</TipChord><SemiSpan>80</SemiSpan></FinSet>", boosters="", stages=1, extra=""):
    return (f"<?xml version='1.0'?><RockSimDocument><FileVersion>4</FileVersion><DesignInformation><RocketDesign>"
            f"<Name>Test rkt</Name><StageCount>{stages}</StageCount><SimulationEventList>{events}</SimulationEventList>"
            f"<Stage3Parts><NoseCone><Name>Nose</Name><Len>300</Len><BaseDia>98</BaseDia></NoseCone>"
            f"<BodyTube><Name>Body</Name><Len>1200</Len><OD>102</OD><AttachedParts>{fins}{chutes}{extra}"
            f"</AttachedParts></BodyTube><Transition><Name>Tail</Name><Len>100</Len><FrontDia>102</FrontDia>"
            f"<RearDia>80</RearDia></Transition></Stage3Parts>{boosters}</RocketDesign></DesignInformation>"
            f"<SimulationResultsList>{sims}</SimulationResultsList></RockSimDocument>").encode()


def rkt_sim(name, apogee_mm, events=""):
    """A stored simulation: its results in metres, as RockSim writes them (``apogee_mm`` / 1000)."""
    return (f"<SimulationResults><SimulationName>{name}</SimulationName><MaxAltitude>{apogee_mm / 1000:g}</MaxAltitude>"
            f"<SimulationEvents>{events}</SimulationEvents></SimulationResults>")


def run_import(tmp_path, capsys, data: bytes, *args, name="design.ork"):
    src = tmp_path / name
    src.write_bytes(data)
    book = new_book(tmp_path)
    rc, out, err = cli("import", src, book, *args, capsys=capsys)
    return rc, out, err, book


def book_inputs(book):
    return Inputs.from_dict(read_book_inputs(book, book.read_bytes()).values)


@pytest.mark.parametrize("wrap", [as_zip, lambda x: gzip.compress(x.encode()), lambda x: x.encode()],
                         ids=["zip", "gzip", "plain"])
def test_a_dual_deploy_design_with_a_simulation(tmp_path, capsys, wrap):
    xml = design(chute("Drogue", 0.45, "1.5", "apogee") + chute("Main", 1.5, "2.2", "altitude", 250.0),
                 simulation("Sim 1"))
    rc, out, err, book = run_import(tmp_path, capsys, wrap(xml))
    assert rc == 0, err
    inp = book_inputs(book)
    assert inp.body_length_in == pytest.approx(2.0 / INCH, abs=1e-3)         # 0.30 + 1.20 + 0.50 m
    assert inp.body_diameter_in == pytest.approx(0.1016 / INCH, abs=1e-3)
    assert inp.fin_area_sqin == pytest.approx(0.5 * (0.15 + 0.05) * 0.08 / INCH ** 2, abs=0.01)
    assert (inp.drogue_diameter_in, inp.drogue_cd) == (pytest.approx(0.45 / INCH, abs=1e-3), 1.5)
    assert (inp.main_diameter_in, inp.main_cd) == (pytest.approx(1.5 / INCH, abs=1e-3), 2.2)
    assert inp.main_ft == round(250.0 / FT)
    assert inp.apogee_ft == round(1500.0 / FT) and inp.mass_kg == pytest.approx(4.2)   # at APOGEE, burnt motor
    assert inp.apogee_offset_m == pytest.approx(math.hypot(120, -50), abs=0.05)
    assert inp.apogee_offset_bearing_deg == pytest.approx(math.degrees(math.atan2(120, -50)) % 360, abs=0.05)
    assert "simulation 'Sim 1'" in out and "Check" in out
    ws = openpyxl.load_workbook(book)[L.DESIGN_SHEET]
    cells = {ws.cell(r, 1).value: ws.cell(r, 5).value for r in range(1, ws.max_row + 1)}
    assert "Mass at the APOGEE event" in cells["mass_kg"] and "<deployaltitude>" in cells["main_ft"]
    assert (ws["A4"].value, ws["B4"].value) == ("Written by", "OpenRocket 23.09")
    assert ws["B3"].value == __import__("hashlib").sha256((tmp_path / "design.ork").read_bytes()).hexdigest()


def test_motor_ejection_auto_cd_elliptical_fins_and_no_simulation(tmp_path, capsys):
    fins = "<ellipticalfinset><name>E</name><rootchord>0.1</rootchord><height>0.06</height></ellipticalfinset>"
    rc, out, err, book = run_import(tmp_path, capsys, as_zip(design(chute("Chute", 0.9, "auto", "ejection"),
                                                                   fins=fins)))
    assert rc == 0, err
    inp = book_inputs(book)
    assert inp.drogue_diameter_in == 0 and inp.main_cd == 0.8                  # OpenRocket's auto Cd
    assert inp.fin_area_sqin == pytest.approx(math.pi / 4 * 0.1 * 0.06 / INCH ** 2, abs=0.01)
    assert "Cd 'auto' read as OpenRocket's 0.8" in err and "no simulation with data" in err
    assert inp.apogee_ft == 24000                                              # left as the book had it


def test_a_free_form_fin_is_its_polygons_area(tmp_path, capsys):
    fins = ("<freeformfinset><finpoints><point x='0' y='0'/><point x='0.05' y='0.08'/><point x='0.12' y='0.08'/>"
            "<point x='0.15' y='0'/></finpoints></freeformfinset>")
    rc, out, err, book = run_import(tmp_path, capsys, as_zip(design(chute("M", 1.0), fins=fins)))
    assert rc == 0, err
    assert book_inputs(book).fin_area_sqin == pytest.approx(0.5 * (0.15 + 0.07) * 0.08 / INCH ** 2, abs=0.01)


def test_several_simulations_need_one_chosen(tmp_path, capsys):
    xml = design(chute("D", 0.4, "1.5", "apogee") + chute("M", 1.2), simulation("A") + simulation("B", apogee_m=2000))
    rc, out, err, book = run_import(tmp_path, capsys, as_zip(xml))
    assert rc == 1 and "choose one with --simulation NAME" in err and "'A', 'B'" in err
    rc, out, err, book = run_import(tmp_path, capsys, as_zip(xml), "--simulation", "B")
    assert rc == 0 and book_inputs(book).apogee_ft == round(2000 / FT)


def test_the_imported_descent_time_is_checked_against_the_simulation(tmp_path, capsys):
    xml = design(chute("D", 0.4, "1.5", "apogee") + chute("M", 1.2), simulation("A"))
    rc, out, err, book = run_import(tmp_path, capsys, as_zip(xml))
    line = next(x for x in out.splitlines() if x.startswith("Check"))
    assert "the simulation took 126 s from apogee to the ground" in line


@pytest.mark.parametrize("data,words", [
    (b"not a design at all", "is not an OpenRocket or RockSim design"),
    (b"PK\x03\x04garbage", "is a damaged zip"),
    (("<?xml version='1.0'?><!DOCTYPE b [<!ENTITY a 'aaaa'><!ENTITY b '&a;&a;&a;'>]><openrocket>&b;</openrocket>"
      ).encode(), "uses a DTD or entities"),
    (design("").encode(), "has no parachute"),
    (design(chute("M", 1.0), extra="<podset><name>Pods</name></podset>").encode(), "has pods"),
    (design(chute("A", 1.0) + chute("B", 1.0)).encode(), "opens 2 parachutes at an altitude: 'A' ('altitude' at "
                                                          "200.0 m) and 'B'"),
    (rkt(""), "has no parachute"),
    (rkt(rkt_chute("M", 1, 1000, extra="<ChuteCount>3</ChuteCount>")), "a cluster of parachutes ('M' x3)"),
    (rkt("<Parachute><Name>M</Name><SerialNo>1</SerialNo><Dia>900</Dia></Parachute>"), "no <DragCoefficient>"),
    (rkt(rkt_chute("M", 1, 1000), rkt_event(1, 3)), "deploys parachute 'M' on 'time after apogee'"),
    (rkt(rkt_chute("M", 1, 1000), rkt_event(1, 5)), "at an altitude without a <DeployAltitude>"),
    (rkt(rkt_chute("M", 1, 1000), extra="<PodSet><Name>Pods</Name></PodSet>"), "has pods"),
    (rkt(rkt_chute("M", 1, "1,2")), "gives <Dia> as '1,2' in <Parachute> 'M'"),
    (rkt(rkt_chute("M", 1, 1000), rkt_event(1, 5, 150_000)), "deploys parachute 'M' at 150,000 m"),
    (rkt(rkt_chute("M", 1, 1000), rkt_event(1, 5, 400.0), rkt_sim("S", 300_000)),
     "has no parachute that deploys: parachute 'M' deploys at 400 m, above the simulation's apogee of 300 m"),
], ids=["text", "damaged-zip", "xml-bomb", "no-chute", "pods", "cluster", "rkt-no-chute", "rkt-cluster", "no-cd",
        "timed", "no-altitude", "rkt-pods", "comma", "in-mm?", "above-apogee"])
def test_refusals_are_one_line_and_leave_the_book_alone(tmp_path, capsys, data, words):
    src = tmp_path / "bad.ork"
    src.write_bytes(data)
    book = new_book(tmp_path)
    before = digest(book)
    rc, out, err = cli("import", src, book, capsys=capsys)
    assert rc == 1 and words in err and err.count("\n") == 1 and digest(book) == before, err


def test_an_encrypted_zip_and_a_rocksim_file_are_refused_by_name(tmp_path, capsys):
    b = io.BytesIO()
    with zipfile.ZipFile(b, "w") as z:
        info = zipfile.ZipInfo("rocket.ork")
        z.writestr(info, "x")
    raw = bytearray(b.getvalue())
    raw[6] |= 0x01                       # the local header's "encrypted" flag
    cd = raw.rfind(b"PK\x01\x02")
    raw[cd + 8] |= 0x01                  # and the central directory's
    rc, out, err, book = run_import(tmp_path, capsys, bytes(raw))
    assert rc == 1 and "encrypted zip" in err
    rc, out, err, book = run_import(tmp_path, capsys, b"<RockSimDocument/>", name="r.rkt")
    assert rc == 1 and "has no <DesignInformation><RocketDesign>" in err and err.count("\n") == 1


def test_column_names_in_another_language_are_refused_not_guessed(tmp_path, capsys):
    german = simulation("Sim").replace("Time,Altitude,Mass", "Zeit,H\u00f6he,Masse")
    rc, out, err, book = run_import(tmp_path, capsys, as_zip(design(chute("M", 1.2), german)))
    assert rc == 1 and "'Zeit', 'H\u00f6he', 'Masse'" in err and "another language" in err and err.count("\n") == 1


def test_new_from_a_design(tmp_path, capsys):
    src = tmp_path / "d.ork"
    src.write_bytes(as_zip(design(chute("D", 0.4, "1.5", "apogee") + chute("M", 1.2), simulation("A"))))
    rc, out, err = cli("new", tmp_path / "b.xlsx", "--from", src, capsys=capsys)
    assert rc == 0, err
    assert book_inputs(tmp_path / "b.xlsx").main_diameter_in == pytest.approx(1.2 / INCH, abs=1e-3)
    bad = tmp_path / "bad.ork"
    bad.write_bytes(as_zip(design("")))
    rc, out, err = cli("new", tmp_path / "c.xlsx", "--from", bad, capsys=capsys)
    assert rc == 1 and "has no parachute" in err and not (tmp_path / "c.xlsx").exists()


def test_the_design_import_pages_import_is_what_the_sample_gives(tmp_path, capsys, monkeypatch):
    from helpers import ROOT
    page = (ROOT / "docs" / "design-import.md").read_text()
    after = page.split("    driftsheet import samples/dual-deploy.ork book.xlsx\n\n", 1)[1].split("\n\n", 1)[0]
    shown = [line[4:] for line in after.splitlines()]
    monkeypatch.chdir(tmp_path)
    assert cli("new", "book.xlsx", "-q", capsys=capsys)[0] == 0
    rc, out, err = cli("import", ROOT / "samples" / "dual-deploy.ork", "book.xlsx", capsys=capsys)
    assert rc == 0 and out.splitlines() == shown


def test_a_run_says_where_the_rocket_came_from_and_which_cells_were_typed_since(tmp_path, capsys):
    import json

    from helpers import ROOT, named_value, set_cell
    book = tmp_path / "b.xlsx"
    assert cli("new", book, "--from", ROOT / "samples" / "dual-deploy.ork", "-q", capsys=capsys)[0] == 0
    rc, out, err = cli(book, "--points", 500, "--seed", 1, "--json", capsys=capsys)
    assert rc == 0, err
    want = "from dual-deploy.ork (OpenRocket 23.09, simulation 'Synthetic, 4 m/s')"
    assert json.loads(out)["rocket_source"] == want
    assert named_value(openpyxl.load_workbook(book), "result_rocket_source") == want
    set_cell(book, "mass_kg", 6.1)             # the user weighs the real rocket
    rc, out, err = cli(book, "--points", 500, "--seed", 1, "--json", capsys=capsys)
    assert json.loads(out)["rocket_source"] == want + "; typed since: mass_kg"
    # a book never imported into says typed
    plain = new_book(tmp_path)
    rc, out, err = cli(plain, "--points", 500, "--seed", 1, "--json", capsys=capsys)
    assert json.loads(out)["rocket_source"] == "typed"


def test_press_to_run_says_where_the_rocket_came_from_too(tmp_path, capsys):
    from types import SimpleNamespace

    from driftsheet.excel.xlwings_book import saved_rocket_source
    from helpers import ROOT
    book = tmp_path / "b.xlsx"
    assert cli("new", book, "--from", ROOT / "samples" / "dual-deploy.ork", "-q", capsys=capsys)[0] == 0
    inp = book_inputs(book)
    assert saved_rocket_source(SimpleNamespace(fullname=str(book)), inp).startswith("from dual-deploy.ork")
    assert saved_rocket_source(SimpleNamespace(fullname="Book1"), inp) == "typed"


def test_a_chute_without_a_diameter_or_a_height_is_refused_not_zeroed(tmp_path, capsys):
    no_diameter = "<parachute><name>M</name><cd>1.5</cd><deployevent>apogee</deployevent></parachute>"
    rc, out, err, book = run_import(tmp_path, capsys, as_zip(design(no_diameter)))
    assert rc == 1 and "gives parachute 'M' no diameter" in err
    no_height = ("<parachute><name>M</name><cd>1.5</cd><deployevent>altitude</deployevent>"
                 "<diameter>1.0</diameter></parachute>")
    rc, out, err, book = run_import(tmp_path, capsys, as_zip(design(no_height)))
    assert rc == 1 and "without a <deployaltitude>" in err


def test_a_rocksim_dual_deploy_design_from_millimetres(tmp_path, capsys):
    data = rkt(rkt_chute("Drogue", 11, 450, "1.5") + rkt_chute("Main", 12, 1500, "2.2"),
               rkt_event(11, 4) + rkt_event(12, 5, 150.0), rkt_sim("J350", 1_500_000))
    rc, out, err, book = run_import(tmp_path, capsys, data, name="d.rkt")
    assert rc == 0, err
    inp = book_inputs(book)
    assert inp.body_length_in == pytest.approx(1.6 / INCH, abs=1e-3)           # 300 + 1200 + 100 mm
    assert inp.body_diameter_in == pytest.approx(0.102 / INCH, abs=1e-3)       # the largest of 98, 102, 80 mm
    assert inp.fin_area_sqin == pytest.approx(0.5 * (0.15 + 0.05) * 0.08 / INCH ** 2, abs=0.01)
    assert (inp.drogue_diameter_in, inp.drogue_cd) == (pytest.approx(0.45 / INCH, abs=1e-3), 1.5)
    assert (inp.main_diameter_in, inp.main_cd) == (pytest.approx(1.5 / INCH, abs=1e-3), 2.2)
    assert inp.main_ft == round(150.0 / FT) and inp.apogee_ft == round(1500.0 / FT)
    (tmp_path / "fresh").mkdir()
    assert inp.mass_kg == book_inputs(new_book(tmp_path / "fresh")).mass_kg    # RockSim stores no mass at apogee
    assert "holds no mass at apogee" in err and "no position at apogee" in err and "not checked" in err
    assert "parachute 'Main' has no <SideCount>: read as a round canopy" in err and "17 % less area" in err
    assert "RockSim file version 4, simulation 'J350'" in out
    ws = openpyxl.load_workbook(book)[L.DESIGN_SHEET]
    cells = {ws.cell(r, 1).value: ws.cell(r, 5).value for r in range(1, ws.max_row + 1)}
    assert "<DeployAltitude>" in cells["main_ft"] and "<MaxAltitude>" in cells["apogee_ft"]


def test_a_rocksim_chute_without_an_event_opens_at_the_motors_charge(tmp_path, capsys):
    rc, out, err, book = run_import(tmp_path, capsys, rkt(rkt_chute("Chute", 1, 900, "0.75")), name="m.rkt")
    assert rc == 0, err
    inp = book_inputs(book)
    assert inp.drogue_diameter_in == 0 and inp.main_cd == 0.75                 # motor ejection: the main at apogee
    assert inp.main_diameter_in == pytest.approx(0.9 / INCH, abs=1e-3)


def test_a_rocksim_polygon_canopy_with_a_spill_hole_is_a_round_one_of_its_area(tmp_path, capsys):
    hexagon = "<SideCount>6</SideCount><SpillHoleDia>100</SpillHoleDia>"
    rc, out, err, book = run_import(tmp_path, capsys, rkt(rkt_chute("Hex", 1, 1000, "1.5", hexagon)), name="h.rkt")
    assert rc == 0, err
    area = 0.5 * 6 * 0.5 ** 2 * math.sin(2 * math.pi / 6) - math.pi * 0.05 ** 2
    assert book_inputs(book).main_diameter_in == pytest.approx(2 * math.sqrt(area / math.pi) / INCH, abs=1e-3)
    assert "read as a round canopy of the same area" in err


def test_a_rocksim_custom_fin_and_the_sustainer_is_the_top_stage(tmp_path, capsys):
    fins = "<CustomFinSet><Name>Swept</Name><PointList>0,0|50,80|120,80|150,0|</PointList></CustomFinSet>"
    booster = ("<Stage2Parts><BodyTube><Name>Booster</Name><Len>900</Len><OD>150</OD><AttachedParts>"
               + rkt_chute("Booster chute", 9, 2000) + "</AttachedParts></BodyTube></Stage2Parts>")
    rc, out, err, book = run_import(tmp_path, capsys, rkt(rkt_chute("Main", 1, 1200), fins=fins, boosters=booster,
                                                          stages=2), name="s.rkt")
    assert rc == 0, err
    inp = book_inputs(book)
    assert inp.fin_area_sqin == pytest.approx(0.5 * (0.15 + 0.07) * 0.08 / INCH ** 2, abs=0.01)
    assert inp.body_length_in == pytest.approx(1.6 / INCH, abs=1e-3)           # the booster's 900 mm not added
    assert inp.main_diameter_in == pytest.approx(1.2 / INCH, abs=1e-3)         # the booster's chute not read
    assert "the sustainer (RockSim's Stage3Parts, the top one) is read" in err


def test_each_rocksim_simulation_deploys_the_chutes_its_own_way(tmp_path, capsys):
    chutes = rkt_chute("Drogue", 11, 450) + rkt_chute("Main", 12, 1500, "2.2")
    sims = (rkt_sim("Dual", 1_200_000, rkt_event(11, 4) + rkt_event(12, 5, 200.0))
            + rkt_sim("High main", 1_300_000, rkt_event(11, 4) + rkt_event(12, 5, 300.0)))
    rc, out, err, book = run_import(tmp_path, capsys, rkt(chutes, sims=sims), name="two.rkt")
    assert rc == 1 and "choose one with --simulation NAME" in err
    rc, out, err, book = run_import(tmp_path, capsys, rkt(chutes, sims=sims), "--simulation", "High main",
                                    name="two.rkt")
    assert rc == 0, err
    inp = book_inputs(book)
    assert (inp.main_ft, inp.apogee_ft) == (round(300.0 / FT), round(1300.0 / FT))


def test_the_rocksim_sample_is_the_openrocket_samples_rocket(tmp_path, capsys):
    from helpers import ROOT
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    ork = run_import(tmp_path / "a", capsys, (ROOT / "samples" / "dual-deploy.ork").read_bytes())
    rkt_ = run_import(tmp_path / "b", capsys, (ROOT / "samples" / "dual-deploy.rkt").read_bytes(), name="d.rkt")
    assert ork[0] == 0 and rkt_[0] == 0, rkt_[2]
    a, b = book_inputs(ork[3]), book_inputs(rkt_[3])
    for key in ("body_length_in", "body_diameter_in", "fin_area_sqin", "main_diameter_in", "main_cd", "main_ft",
                "drogue_diameter_in", "drogue_cd"):
        assert getattr(a, key) == pytest.approx(getattr(b, key), abs=1e-3), key
    assert b.apogee_ft == round(1850.0 / FT)                  # <MaxAltitude>1850</MaxAltitude>, in metres
    # RockSim stores no mass and no position at apogee: the book's values stay, said with their cells
    assert "not in the design, so left as the book has them" not in ork[2]
    kept = next(line for line in rkt_[2].splitlines() if "not in the design, so left as the book has them" in line)
    for key in ("mass_kg", "apogee_offset_m", "apogee_offset_bearing_deg"):
        cell = L.input_cell(key)
        assert f"{key} = {getattr(b, key):,g} {SPEC_BY_KEY[key].unit} in sheet '{L.MAIN_SHEET}' cell {cell} (" in kept
    assert b.mass_kg == 8.0 != a.mass_kg and "mass_kg = 8 kg" in kept   # the template's paper example, not the rocket's


def test_no_drogue_falls_free_to_the_main_and_a_streamer_is_reported_with_its_drag_area(tmp_path, capsys):
    streamer = ("<streamer><name>Tracer</name><striplength>2.0</striplength><stripwidth>0.1</stripwidth>"
                "<cd>0.6</cd></streamer>")
    rc, out, err, book = run_import(tmp_path, capsys, as_zip(design(chute("Main", 1.2, "1.8", "altitude", 300.0)
                                                                   + streamer)))
    assert rc == 0, err
    inp = book_inputs(book)
    assert inp.drogue_diameter_in == 0 and inp.main_ft == round(300.0 / FT) and inp.main_cd == 1.8
    assert "no parachute opens at apogee" in out
    assert "Tracer (drag area 0.120 m²)" in err                  # 0.6 x 2.0 m x 0.1 m


def test_the_book_given_first_is_said_so_in_one_line(tmp_path, capsys):
    """`driftsheet import book.xlsx design.rkt`: the design goes first; nothing is read or
    changed, and the line gives the command the right way round."""
    import shutil
    book = tmp_path / "b.xlsx"
    assert cli("new", book, capsys=capsys)[0] == 0
    before = book.read_bytes()
    rkt = tmp_path / "d.rkt"
    shutil.copy(ROOT / "samples" / "dual-deploy.rkt", rkt)
    rc, out, err = cli("import", book, rkt, capsys=capsys)
    assert rc == 1 and err.count("\n") == 1 and "give the design first" in err
    assert f"`driftsheet import {rkt} {book}`" in err and book.read_bytes() == before


# ---------------------------------------------------------------------- issue 37: designs as the programs write them
def conditioned(sim_xml: str, conditions: str, status: str = "uptodate") -> str:
    """``sim_xml`` (from :func:`simulation`) with more <conditions> and its status."""
    return sim_xml.replace("<conditions>", "<conditions>" + conditions, 1).replace(
        "status='loaded'", f"status='{status}'", 1)


def test_an_auto_radius_with_its_resolved_value_is_that_value(tmp_path, capsys):
    """OpenRocket 22.02 and later write <radius>auto 0.06985</radius>; failing first: refused
    as 'expected a number'."""
    xml = design(chute("Main", 1.5, "auto", "apogee")).replace("<radius>auto</radius>", "<radius>auto 0.06985</radius>")
    rc, out, err, book = run_import(tmp_path, capsys, xml.encode())
    assert rc == 0, err
    inp = book_inputs(book)
    assert inp.body_diameter_in == pytest.approx(2 * 0.06985 / INCH, abs=1e-3)     # the largest radius, resolved
    assert inp.main_cd == 0.8 and "Cd 'auto' read as OpenRocket's 0.8" in err


def test_deployment_per_flight_configuration_is_the_simulations_own(tmp_path, capsys):
    """Each chute's default <deployevent> is 'ejection'; the simulation's configuration opens the
    drogue at apogee and the main at 152.4 m. Failing first: 'a cluster of parachutes'."""
    def configured(name, diameter, cd, event, altitude=200.0):
        base = chute(name, diameter, cd, "ejection", 200.0)
        over = (f"<deploymentconfiguration configid='C1'><deployevent>{event}</deployevent>"
                f"<deployaltitude>{altitude}</deployaltitude><deploydelay>0.0</deploydelay></deploymentconfiguration>")
        return base.replace("</parachute>", over + "</parachute>")
    sim = conditioned(simulation("Flight 1"), "<configid>C1</configid>")
    xml = design(configured("Drogue", 0.45, "1.5", "apogee") + configured("Main", 1.5, "2.2", "altitude", 152.4), sim)
    rc, out, err, book = run_import(tmp_path, capsys, xml.encode())
    assert rc == 0, err
    inp = book_inputs(book)
    assert inp.drogue_diameter_in == pytest.approx(0.45 / INCH, abs=1e-3)
    assert (inp.main_diameter_in, inp.main_ft) == (pytest.approx(1.5 / INCH, abs=1e-3), round(152.4 / FT))
    assert ("parachute 'Main' deploys in simulation 'Flight 1''s flight configuration on 'altitude' at 152.4 m (its "
            "default: the motor's ejection charge)") in err
    # another configuration's override is not this simulation's: the defaults fly (and are refused as a cluster)
    (tmp_path / "x").mkdir()
    other = xml.replace("<configid>C1</configid>", "<configid>C2</configid>")
    rc, _, err, _ = run_import(tmp_path / "x", capsys, other.encode())
    assert rc == 1 and "opens 2 parachutes at apogee (or on the ejection charge): 'Drogue'" in err


def test_delays_outdated_runs_tube_fins_and_the_launch_are_said(tmp_path, capsys):
    sim = conditioned(simulation("Old"), "<launchrodangle>6.0</launchrodangle><launchroddirection>90.0"
                      "</launchroddirection><launchintowind>false</launchintowind><launchaltitude>1400.0"
                      "</launchaltitude>", status="outdated")
    main = chute("Main", 1.5, "2.2", "apogee").replace("</parachute>", "<deploydelay>2.0</deploydelay></parachute>")
    tube = "<tubefinset><name>Tubes</name><length>0.1</length></tubefinset>"
    rc, out, err, book = run_import(tmp_path, capsys, design(main, sim, fins=tube).encode())
    assert rc == 0, err
    assert "simulation 'Old' is marked outdated in the file" in err
    assert "parachute 'Main' opens 2 s after apogee (its deploydelay), about 18 m below it" in err
    assert "tube fins ('Tubes'): a tube's area is not a flat fin's" in err and book_inputs(book).fin_area_sqin == 0
    ws = openpyxl.load_workbook(book)[L.DESIGN_SHEET]
    source = next(ws.cell(r, 5).value for r in range(1, ws.max_row + 1) if ws.cell(r, 1).value == "apogee_offset_m")
    assert "its launch rod 6° from vertical toward 90°, a launch site 1,400 m above sea level" in source


def test_a_summary_without_data_gives_the_apogee_and_leaves_the_mass(tmp_path, capsys):
    """<flightdata maxaltitude=...> without a data branch; failing first: the template's apogee kept."""
    sim = ("<simulation status='uptodate'><name>Summary</name><conditions><windaverage>2.0</windaverage></conditions>"
           "<flightdata maxaltitude='1234.5' timetoapogee='14.0' flighttime='134.0'/></simulation>")
    rc, out, err, book = run_import(tmp_path, capsys, design(chute("Main", 1.5, "2.2", "apogee"), sim).encode())
    assert rc == 0, err
    inp = book_inputs(book)
    assert inp.apogee_ft == round(1234.5 / FT) and inp.mass_kg == 8.0      # the template's, said so
    assert "was saved without its data, only its summary" in err and "mass_kg = 8 kg" in err
    assert "the simulation took 120 s from apogee to the ground" in out


def test_a_main_above_the_apogee_never_opens_as_in_openrocket(tmp_path, capsys):
    xml = design(chute("Drogue", 0.9, "1.5", "apogee") + chute("Main", 1.5, "2.2", "altitude", 2000.0),
                 simulation("S", apogee_m=1500.0))
    rc, out, err, book = run_import(tmp_path, capsys, xml.encode())
    assert rc == 0, err
    assert "parachute 'Main' deploys at 2,000 m, above the simulation's apogee of 1,500 m" in err
    assert book_inputs(book).main_diameter_in == pytest.approx(0.9 / INCH, abs=1e-3)   # the drogue flies alone


def test_rocksim_results_are_in_metres_and_its_landing_time_is_checked(tmp_path, capsys):
    """Failing first: <MaxAltitude>445.129 read as 0.445 m ('apogee_ft is 0')."""
    sim = ("<SimulationResults><SimulationName>S</SimulationName><MaxAltitude>445.129</MaxAltitude>"
           "<TimeToApogee>10.8263</TimeToApogee><TimeToLanding>62.4787</TimeToLanding></SimulationResults>")
    rc, out, err, book = run_import(tmp_path, capsys, rkt(rkt_chute("M", 1, 1200), sims=sim), name="r.rkt")
    assert rc == 0, err
    assert book_inputs(book).apogee_ft == round(445.129 / FT)
    assert "the simulation took 52 s from apogee to the ground" in out


def test_the_descent_check_flags_a_difference_and_names_the_body_drag():
    from driftsheet.model.design import DescentCheck
    c = DescentCheck(ours_s=66.0, theirs_s=55.0, bare_s=54.0)
    assert c.flagged and c.body_drag_is_the_cause
    assert c.words().endswith("(+20 %): more than 15 % apart, from the paper's body and fin drag (Appendix 1), "
                              "which the design's simulation does not add under a chute: without it the descent "
                              "takes 54 s (-2 %). A model difference, not a wrong import")
    assert not DescentCheck(62.0, 55.0, 54.0).flagged                       # +13 %: not flagged
    assert "not from the body and fin drag" in DescentCheck(80.0, 55.0, 75.0).words()


def test_a_real_dual_deploy_design_is_flagged_with_its_cause(tmp_path, capsys):
    """OpenRocket's own Dual_parachute_deployment.ork: driftsheet's descent is 20 % slower, all
    of it the body and fin drag; the check says so in the output and in the warnings."""
    from helpers import ROOT
    data = (ROOT.parent / "shared" / "designs" / "openrocket--Dual_parachute_deployment.ork").read_bytes()
    rc, out, err, book = run_import(tmp_path, capsys, data, "--simulation", "Simulation 1")
    assert rc == 0, err
    assert "(+20 %): more than 15 % apart, from the paper's body and fin drag" in out
    assert "driftsheet: warning: the descent time: " in err


def understated_zip(xml_size: int, declared: int) -> bytes:
    """A zip whose rocket.ork unpacks to ``xml_size`` bytes while its headers declare ``declared``."""
    import struct
    b = io.BytesIO()
    with zipfile.ZipFile(b, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("rocket.ork", b"<openrocket>" + b" " * (xml_size - 12))
    data = bytearray(b.getvalue())
    local = data.find(b"PK\x03\x04")
    central = data.find(b"PK\x01\x02")
    struct.pack_into("<I", data, local + 22, declared)     # uncompressed size, local header
    struct.pack_into("<I", data, central + 24, declared)   # and the central directory's
    return bytes(data)


def test_a_zip_is_bounded_by_what_it_unpacks_not_by_its_header(tmp_path, capsys):
    """Failing first: a header that understates the size got past the cap, and the entry was
    unpacked in one piece (2.1 GB of memory before the CRC failed). Now it is unpacked a
    megabyte at a time, and refused in one line when it holds more than its header says."""
    import tracemalloc
    import driftsheet.commands.import_design as ic
    data = understated_zip(40_000_000, 1_000_000)
    path = tmp_path / "design.ork"
    tracemalloc.start()
    try:
        with pytest.raises(DriftsheetError, match=r"design.ork: its rocket.ork holds more \(or other\) data than its "
                                                  r"header's 1,000,000 bytes .*a damaged or crafted zip"):
            ic.design_xml(path, data)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 8_000_000          # never the 40 MB it holds (nor the 2 GB a crafted one would)


def test_new_from_a_design_takes_its_simulation(tmp_path, capsys):
    """Failing first: `new --from` had no --simulation, though its error told the user to give one."""
    src = tmp_path / "two.ork"
    src.write_text(design(chute("Main", 1.5, "2.2", "apogee"), simulation("A", apogee_m=900.0)
                          + simulation("B", apogee_m=1200.0)))
    book = tmp_path / "b.xlsx"
    rc, out, err = cli("new", book, "--from", src, capsys=capsys)
    assert rc == 1 and "choose one with --simulation NAME" in err
    rc, out, err = cli("new", book, "--from", src, "--simulation", "B", capsys=capsys)
    assert rc == 0, err
    assert book_inputs(book).apogee_ft == round(1200.0 / FT)
    rc, out, err = cli("new", tmp_path / "c.xlsx", "--simulation", "B", capsys=capsys)
    assert rc == 1 and "option --simulation chooses the design's simulation: give it with --from DESIGN" in err
