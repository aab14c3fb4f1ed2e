"""Every real design file the project is judged on (../shared/designs/: OpenRocket's own
examples and test files, formats 1.0 to 1.10, and RockSim 3 and 4) imports, or is refused in
one line naming what the design has; and every imported value is the one this test's own code
reads from the file's XML. docs/designs.md holds the table of each file's outcome and its
descent time against the design's own; a test holds the table to what the import says.

The XML is read here with the standard library, independently of driftsheet's readers: the
values compared are the file's own numbers (OpenRocket in SI, RockSim's parts in mm and its
simulation results in metres)."""
from __future__ import annotations

import gzip
import io
import math
import zipfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from driftsheet.errors import DriftsheetError, InputError
from driftsheet.commands.import_design import flown_inputs, parse_design
from driftsheet.model.design import descent_check, design_inputs
from driftsheet.model.inputs import Inputs, paper_example
from driftsheet.units import FT, INCH
from helpers import ROOT

DESIGNS = ROOT.parent / "shared" / "designs"
FILES = sorted(p for p in DESIGNS.iterdir() if p.suffix in (".ork", ".rkt"))


def xml_root(path: Path):
    raw = path.read_bytes()
    if raw[:2] == b"PK":
        with zipfile.ZipFile(io.BytesIO(raw)) as z:
            raw = z.read(next(n for n in z.namelist() if n.endswith(".ork")))
    elif raw[:2] == b"\x1f\x8b":
        raw = gzip.decompress(raw)
    return ET.fromstring(raw)


def number(text):
    """OpenRocket's number, bare or after 'auto' (None for a bare 'auto')."""
    words = (text or "").split()
    words = [w for w in words if w.lower() != "auto"]
    return float(words[0]) if words else None


def shoelace(points):
    x, y = np.array(points, float).T
    return abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))) / 2


def chosen(sims):
    """The simulation the table uses: the first with results that is not outdated (else the first with results)."""
    ok = [s for s in sims if s.has_data]
    return next((s for s in ok if s.status != "outdated"), ok[0] if ok else None)


# ------------------------------------------------------------------ the file's own values, read here
def ork_facts(root, sim_name):
    stage = next(s for s in root.find("rocket/subcomponents") if s.tag == "stage")
    length, radii = 0.0, []
    for c in stage.find("subcomponents"):
        if c.tag in ("nosecone", "bodytube", "transition"):
            length += float(c.findtext("length"))
            radii += [r for r in (number(c.findtext(t)) for t in ("radius", "aftradius", "foreradius")) if r]
    fins = []
    for f in stage.iter():
        if f.tag == "trapezoidfinset":
            fins.append(0.5 * (float(f.findtext("rootchord")) + float(f.findtext("tipchord"))) * float(f.findtext("height")))
        elif f.tag == "ellipticalfinset":
            fins.append(math.pi / 4 * float(f.findtext("rootchord")) * float(f.findtext("height")))
        elif f.tag == "freeformfinset":
            fins.append(shoelace([(float(p.get("x")), float(p.get("y"))) for p in f.iter("point")]))
    sim = next((s for s in root.iter("simulation") if s.findtext("name") == sim_name), None)
    config = sim.findtext("conditions/configid") if sim is not None else None
    chutes = {}
    for p in stage.iter("parachute"):
        over = next((c for c in p.findall("deploymentconfiguration") if c.get("configid") == config), None)
        get = lambda tag, over=over, p=p: (over.findtext(tag) if over is not None and over.find(tag) is not None else p.findtext(tag))
        cd = number(p.findtext("cd"))
        chutes[p.findtext("name")] = (float(p.findtext("diameter")), 0.8 if cd is None else cd,
                                      (get("deployevent") or "ejection").strip(), float(get("deployaltitude") or 0))
    apogee = mass = top = None
    if sim is not None:
        data = sim.find("flightdata")
        top = float(data.get("maxaltitude")) if data is not None and data.get("maxaltitude") else None
        branch = sim.find("flightdata/databranch")
        if branch is not None and branch.find("datapoint") is not None:
            types = branch.get("types").split(",")
            rows = np.array([[float(v) for v in d.text.split(",")] for d in branch.iter("datapoint")])
            t_ap = next(float(e.get("time")) for e in branch.iter("event") if e.get("type") == "apogee")
            apogee = float(np.interp(t_ap, rows[:, types.index("Time")], rows[:, types.index("Altitude")]))
            if "Mass" in types:   # what comes down: the mass at the ground hit, after every separation
                mass = float(rows[-1, types.index("Mass")])
    return dict(length=length, diameter=2 * max(radii), fin=max(fins, default=0.0), chutes=chutes, apogee=apogee,
                mass=mass, top=top)


def rkt_facts(root, sim_name):
    stage = root.find("DesignInformation/RocketDesign/Stage3Parts")
    axis = rkt_axis_as_openrocket_loads_it(stage)
    length = sum(float(p.findtext("Len") or 0) for p in axis) / 1000
    dias = [float(p.findtext(t)) / 1000 for p in axis for t in ("BaseDia", "OD", "FrontDia", "RearDia")
            if p.findtext(t) and float(p.findtext(t)) > 0]
    chutes = {p.findtext("Name").strip(): (float(p.findtext("Dia")) / 1000, float(p.findtext("DragCoefficient")))
              for p in stage.iter("Parachute")}
    sim = next((s for s in root.iter("SimulationResults")
                if (s.findtext("SimulationName") or s.findtext("Comments") or "simulation").strip() == sim_name), None)
    apogee = float(sim.findtext("MaxAltitude")) if sim is not None and sim.findtext("MaxAltitude") else None
    fins = []
    for f in stage.iter():
        shape = int(float(f.findtext("ShapeCode") or 0))
        if f.tag == "FinSet" and shape in (0, 1):
            root, tip, span = (float(f.findtext(k) or 0) / 1000 for k in ("RootChord", "TipChord", "SemiSpan"))
            fins.append(0.5 * (root + tip) * span if shape == 0 else math.pi / 4 * root * span)
        elif f.tag in ("FinSet", "CustomFinSet"):
            pts = [[float(v) / 1000 for v in xy.split(",")[:2]] for xy in (f.findtext("PointList") or "").split("|")
                   if xy.strip()]
            fins.append(shoelace(pts) if len(pts) >= 3 else 0.0)
    return dict(length=length, diameter=max(dias), chutes=chutes, apogee=apogee, fin=max(fins, default=0.0))


# ------------------------------------------------------------------ driftsheet's import of each, once
def imported(path: Path):
    """(design, simulation used, values, sources, notes, check) or the refusal's one line."""
    try:
        d = parse_design(path)
        sim = chosen(d.simulations)
        values, sources, notes = design_inputs(d, sim)
    except (DriftsheetError, InputError) as e:
        return str(e) if isinstance(e, DriftsheetError) else f"{path.name}: {e.problem}; expected {e.expected}"
    check = None
    if sim is not None and sim.descent_s:   # the book `driftsheet import` writes into a new template, and flies
        _, inp, _ = flown_inputs(d, sim, values, dict(sources), paper_example(), path.name)
        check = descent_check(inp, sim.descent_s)
    return d, sim, values, sources, notes, check


@pytest.fixture(scope="module")
def results():
    return {p.name: imported(p) for p in FILES}


def test_there_are_the_34_real_designs():
    assert len(FILES) == 34


def test_each_imported_value_is_the_files_own(results):
    done = 0
    for path in FILES:
        got = results[path.name]
        if isinstance(got, str):
            continue
        d, sim, v, src, notes, _ = got
        root = xml_root(path)
        f = (ork_facts if path.suffix == ".ork" else rkt_facts)(root, sim.name if sim else None)
        assert v["fin_area_sqin"] == pytest.approx(f["fin"] / INCH ** 2, rel=1e-9), path.name
        assert v["body_length_in"] == pytest.approx(f["length"] / INCH, rel=1e-9), path.name
        assert v["body_diameter_in"] == pytest.approx(f["diameter"] / INCH, rel=1e-9), path.name
        flown = sim.chutes if sim and sim.chutes is not None else d.chutes
        main = next(c for c in flown if f"parachute {c.name!r}" in src["main_diameter_in"])
        drogue = next((c for c in flown if f"parachute {c.name!r}" in src.get("drogue_diameter_in", "")), None)
        if drogue is not None:   # the drogue, as the file gives it
            dia, cd = f["chutes"][drogue.name][:2]
            if path.suffix == ".ork":
                assert v["drogue_diameter_in"] == pytest.approx(dia / INCH, rel=1e-9), path.name
                assert f["chutes"][drogue.name][2] in ("apogee", "ejection"), path.name
            assert v["drogue_cd"] == cd, path.name
        else:
            assert v["drogue_diameter_in"] == 0.0, path.name
        if path.suffix == ".ork":
            dia, cd, event, alt = f["chutes"][main.name]
            assert v["main_diameter_in"] == pytest.approx(dia / INCH, rel=1e-9) and v["main_cd"] == cd, path.name
            assert main.event == event, path.name
            if event == "altitude":
                assert v["main_ft"] == pytest.approx(alt / FT, rel=1e-9), path.name
            if f["apogee"] is not None:
                assert v["apogee_ft"] == pytest.approx(f["apogee"] / FT, rel=1e-9), path.name
                assert f["apogee"] == pytest.approx(f["top"], rel=0.01)         # its own summary says so too
            elif f["top"] is not None:
                assert v["apogee_ft"] == pytest.approx(f["top"] / FT, rel=1e-9), path.name   # a summary only
                assert "mass_kg" not in v and any("saved without its data" in n for n in notes)
            if f["mass"] is not None:
                assert v["mass_kg"] == pytest.approx(f["mass"], rel=1e-9), path.name
        else:
            dia, cd = f["chutes"][main.name]
            assert v["main_cd"] == cd and v["main_diameter_in"] <= dia / INCH + 1e-9, path.name   # a round canopy of its area
            if f["apogee"] is not None:
                assert v["apogee_ft"] == pytest.approx(f["apogee"] / FT, rel=1e-9), path.name   # metres, not mm
        done += 1
    assert done >= 18


def docs_table() -> dict:
    text = (ROOT / "docs" / "designs.md").read_text()
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and cells[0].startswith("`") and cells[0].endswith("`"):
            rows[cells[0].strip("`")] = cells[1:]
    return rows


def outcome_words(got) -> tuple[str, str]:
    """(outcome, descent) as the table gives them."""
    if isinstance(got, str):
        return "refused: " + got.split(": ", 1)[1].split("; expected")[0], ""
    d, sim, v, src, notes, check = got
    words = "imported" + (f", simulation '{sim.name}'" if sim else ", no simulation with results")
    if check is None:
        return words, "not stored" if sim else ""
    flag = " (flagged: body and fin drag)" if check.body_drag_is_the_cause else (" (flagged)" if check.flagged else "")
    mass = "" if "mass_kg" in v else f" (the file holds no mass: the book's {paper_example()['mass_kg']:g} kg flown)"
    return words, (f"{check.ours_s:,.0f} s against {check.theirs_s:,.0f} s ({100 * check.ratio:+.0f} %){flag}; "
                   f"{check.bare_s:,.0f} s without body and fin drag{mass}")


def test_the_docs_table_is_what_the_import_says(results):
    table = docs_table()
    assert sorted(table) == [p.name for p in FILES]
    for path in FILES:
        got = results[path.name]
        fmt, outcome, descent = table[path.name][0], table[path.name][1], table[path.name][2]
        assert (outcome, descent) == outcome_words(got), path.name
        if not isinstance(got, str):
            assert fmt == got[0].format_version
    n = sum(not isinstance(g, str) for g in results.values())
    assert f"{n} of the {len(FILES)} import; {len(FILES) - n} are refused" in (ROOT / "docs" / "designs.md").read_text()


def test_every_refusal_names_what_the_design_has(results):
    refused = {n: g for n, g in results.items() if isinstance(g, str)}
    assert refused and all(g.count("\n") == 0 and "; expected " in g for g in refused.values())
    for words in refused.values():
        assert any(k in words for k in ("pods", "parallel boosters", "no parachute", "opens 2 parachutes",
                                        "deploys parachute")), words


# ------------------------------------------------------------------ issue 37, review: reader gaps met on these files
def rkt_axis_as_openrocket_loads_it(stage):
    """The parts on a RockSim stage's axis as OpenRocket's own RockSim loader builds them: the
    stage's nose cones, body tubes and transitions, and those inside a SubAssembly that stands
    on the stage (its loader treats them as external components; one inside a part's
    AttachedParts cannot stand on the axis, and OpenRocket drops it with a warning)."""
    out = []
    for p in stage:
        if p.tag in ("NoseCone", "BodyTube", "Transition"):
            out.append(p)
        elif p.tag == "SubAssembly":
            out += rkt_axis_as_openrocket_loads_it(p.find("AttachedParts") if p.find("AttachedParts") is not None else p)
    return out


def test_a_rocksim_subassembly_standing_on_the_stage_is_on_the_axis():
    """SubAssemblyTest.rkt: 'Subassembly 4' stands on the stage and holds Transition 3 (206 mm,
    102 mm across its front) and Body tube 3; OpenRocket's loader test puts both on the axis
    (five stage children). Failing first: they were left off (267.65 mm long, 78.74 mm across)."""
    path = DESIGNS / "openrocket--SubAssemblyTest.rkt"
    stage = xml_root(path).find("DesignInformation/RocketDesign/Stage3Parts")
    axis = rkt_axis_as_openrocket_loads_it(stage)
    assert [p.findtext("Name") for p in axis] == ["Nose cone 1", "Body tube 2", "Transition 1", "Transition 3",
                                                  "Body tube 3"]   # OpenRocket's RockSimLoaderTest
    length = sum(float(p.findtext("Len")) for p in axis) / 1000
    dia = max(float(p.findtext(t)) for p in axis for t in ("BaseDia", "OD", "FrontDia", "RearDia")
              if p.findtext(t)) / 1000
    d = parse_design(path)
    assert d.body_length_m == pytest.approx(length, rel=1e-12) and length == pytest.approx(0.62605)
    assert d.diameter_m == pytest.approx(dia, rel=1e-12) and dia == pytest.approx(0.102)
    assert any("tube fins ('Tube fins 1')" in n for n in d.notes)   # said, as OpenRocket's tube fins are


def branch_facts(root, sim_name):
    """The first data branch of simulation ``sim_name``: its columns, rows and events, read here."""
    sim = next(s for s in root.iter("simulation") if s.findtext("name") == sim_name)
    branch = sim.find("flightdata/databranch")
    types = branch.get("types").split(",")
    rows = np.array([[float(v) for v in d.text.split(",")] for d in branch.iter("datapoint")])
    events = [(e.get("type"), float(e.get("time"))) for e in branch.iter("event")]
    return types, rows, events


@pytest.mark.parametrize("name, sim_name", [("openrocket--ARC_payload_rocket.ork", "Simulation 1"),
                                             ("openrocket--Deployable_payload.ork", "Simulation 1"),
                                             ("openrocket--Deployable_payload.ork", "Simulation 4")])
def test_a_payload_whose_chute_opens_as_the_booster_separates_is_imported(name, sim_name):
    """The payload's chute opens on the lower stage's separation, which the booster's
    <separationevent> puts at its motor's ejection charge: a motor-ejection descent of the
    payload alone. Failing first: refused ('deploys parachute ... on the lower stage's
    separation'). The mass that comes down is the payload's, after the separation (ARC: 0.125 kg),
    not the stack's at apogee (0.324 kg) where the separation follows the apogee."""
    path = DESIGNS / name
    root = xml_root(path)
    stages = [s for s in root.find("rocket/subcomponents") if s.tag == "stage"]
    assert stages[1].findtext("separationevent") == "ejection"
    chute = next(stages[0].iter("parachute"))
    assert chute.findtext("deployevent") == "lowerstageseparation"
    types, rows, events = branch_facts(root, sim_name)
    t_ap = next(t for k, t in events if k == "apogee")
    t_sep = next(t for k, t in events if k == "stageseparation")
    col = lambda c: rows[:, types.index(c)]
    apogee = float(np.interp(t_ap, col("Time"), col("Altitude")))
    landed = float(col("Mass")[-1])                       # what reaches the ground
    d = parse_design(path)
    sim = next(s for s in d.simulations if s.name == sim_name)
    v, src, notes = design_inputs(d, sim)
    assert v["apogee_ft"] == pytest.approx(apogee / FT, rel=1e-9) and v["main_ft"] == v["apogee_ft"]
    assert v["drogue_diameter_in"] == 0.0 and v["main_diameter_in"] == pytest.approx(float(chute.findtext("diameter")) / INCH)
    assert v["mass_kg"] == pytest.approx(landed, rel=1e-9)
    assert "on the lower stage's separation (on its motor's ejection charge)" in src["drogue_diameter_in"]
    if t_sep > t_ap:    # the stack at apogee is heavier than what comes down, and the import says so
        assert float(np.interp(t_ap, col("Time"), col("Mass"))) > 1.5 * landed
        assert "after" in src["mass_kg"] and f"{t_sep - t_ap:.1f} s after apogee" in src["mass_kg"]


def test_a_payload_chute_on_a_separation_at_burnout_is_refused_by_name():
    """The same payload with its booster separating at burnout would open its chute in the boost:
    refused in one line naming when the separation comes."""
    path = DESIGNS / "openrocket--ARC_payload_rocket.ork"
    root = xml_root(path)
    booster = [s for s in root.find("rocket/subcomponents") if s.tag == "stage"][1]
    booster.find("separationevent").text = "burnout"
    d = parse_design(path, root)
    with pytest.raises(InputError) as e:
        design_inputs(d, d.simulations[0])
    assert "on the lower stage's separation (at its motor's burnout)" in e.value.problem


def edited_design(tmp_path, name, edit) -> Path:
    """A real design with ``edit(root)`` applied, saved as plain XML (as OpenRocket reads it)."""
    root = xml_root(DESIGNS / name)
    edit(root)
    out = tmp_path / name.replace(".ork", "-edited.ork")
    out.write_bytes(ET.tostring(root, encoding="utf-8", xml_declaration=True))
    return out


def test_a_mains_deploy_delay_is_applied_as_the_height_it_opens_at(tmp_path, capsys):
    """Dual_parachute_deployment.ork with its main set to open 2 s after 152.4 m: the rocket
    falls those 2 s under the drogue, so the main opens lower by the drogue's speed × 2 s,
    which is the main's height the book flies. Failing first: the delay was said, not applied
    (main_ft 500 ft). The speed is computed here from Appendix 1's areas and the book's air."""
    from driftsheet.model.descent import air_density
    from helpers import cli, new_book
    from driftsheet.workbook.reader import read_book_inputs

    def delay_main(root):
        main = next(p for p in root.iter("parachute") if p.findtext("deployevent") == "altitude")
        main.find("deploydelay").text = "2.0"
    src = edited_design(tmp_path, "openrocket--Dual_parachute_deployment.ork", delay_main)
    book = new_book(tmp_path)
    rc, out, err = cli("import", src, book, "--simulation", "Simulation 1", capsys=capsys)
    assert rc == 0, err
    inp = Inputs.from_dict(read_book_inputs(book, book.read_bytes()).values)
    root = xml_root(DESIGNS / "openrocket--Dual_parachute_deployment.ork")
    drogue = next(p for p in root.iter("parachute") if p.findtext("deployevent") == "apogee")
    f = ork_facts(root, "Simulation 1")
    cda = (0.7071 * f["length"] * f["diameter"] + 0.7071 * 1.66 * f["fin"]
           + math.pi / 4 * float(drogue.findtext("diameter")) ** 2 * float(drogue.findtext("cd")))
    rho = float(air_density(inp, inp.launch_alt_ft + 152.4 / FT - 50.0))        # the middle of the ~100 ft fall
    speed = math.sqrt(2 * inp.mass_kg * inp.gravity / (rho * cda))
    assert inp.main_ft == pytest.approx(152.4 / FT - 2.0 * speed / FT, abs=1.0)   # the cell holds whole feet
    assert inp.main_ft < 152.4 / FT - 60                                          # ~20 m/s under a 12" drogue
    assert f"opens 2 s after the rocket falls through 152.4 m (its deploydelay): at the book's {speed:.1f} m/s" in err


def test_an_apogee_chutes_deploy_delay_is_said_with_the_fall_in_it(tmp_path, capsys):
    """The same design's drogue set to open 2 s after apogee, without simulations: the rocket
    falls from rest under its body's drag; the fall is checked against a direct integration of
    dv/dt = g (1 - (v / v_t)²) here."""
    from driftsheet.model.descent import air_density
    from helpers import cli, new_book
    from driftsheet.workbook.reader import read_book_inputs

    def delay_drogue(root):
        next(p for p in root.iter("parachute") if p.findtext("deployevent") == "apogee").find("deploydelay").text = "2.0"
        sims = root.find("simulations")
        for s in list(sims):
            sims.remove(s)
    src = edited_design(tmp_path, "openrocket--Dual_parachute_deployment.ork", delay_drogue)
    book = new_book(tmp_path)
    rc, out, err = cli("import", src, book, capsys=capsys)
    assert rc == 0, err
    inp = Inputs.from_dict(read_book_inputs(book, book.read_bytes()).values)
    area = 0.7071 * inp.body_length_in * INCH * inp.body_diameter_in * INCH + 0.7071 * 1.66 * inp.fin_area_sqin * INCH ** 2
    rho = float(air_density(inp, inp.launch_alt_ft + inp.apogee_ft))
    vt2 = 2 * inp.mass_kg * inp.gravity / (rho * area)
    v = h = 0.0
    dt = 1e-4
    for _ in range(20_000):     # 2 s, midpoint steps
        a = inp.gravity * (1 - (v + 0.5 * dt * inp.gravity * (1 - v * v / vt2)) ** 2 / vt2)
        h += (v + 0.5 * a * dt) * dt
        v += a * dt
    assert f"opens 2 s after apogee (its deploydelay), about {h:,.0f} m below it" in err
    assert 17 < h < 19.62      # under ½ g t², the drag slowing it a little
    # and applied (failing first: said, not applied): the book falls those 2 s with nothing open
    assert inp.apogee_deploy_delay_s == 2.0 and "the book's apogee_deploy_delay_s is 2 s, flown from every apogee" in err
    from driftsheet.model.descent import mean_pass
    mp = mean_pass(inp)
    opens = int((mp.phase == 0).sum())
    assert mp.cum_time_s[opens - 1] == pytest.approx(2.0, rel=1e-12)
    assert (inp.apogee_ft - mp.bottom_agl_ft[opens - 1]) * FT == pytest.approx(h, rel=1e-3)   # its air, held
    # a book made before the input existed (driftsheet 0.3's) has no cell for it: said, not dropped unsaid
    import shutil
    old = tmp_path / "old.xlsx"
    shutil.copyfile(Path(__file__).parent / "data" / "v0_3-results.xlsx", old)
    rc, out, err = cli("import", src, old, capsys=capsys)
    assert rc == 0 and ("old.xlsx has no cell named apogee_deploy_delay_s (Deploy delay after apogee), being made "
                        "before driftsheet had it: the design's 2 is not written") in err, err


def test_a_motor_ejection_after_the_apogee_is_said_from_the_simulations_data(tmp_path):
    """Tube_fin_rocket.ork: its chute opens on the motor's ejection charge 2.7 s after the APOGEE
    event (the branch's deployment event), so many metres lower; the import says both."""
    from driftsheet.model.design import deploy_delays
    path = DESIGNS / "openrocket--Tube_fin_rocket.ork"
    types, rows, events = branch_facts(xml_root(path), "Simulation 1")
    t_ap = next(t for k, t in events if k == "apogee")
    t_open = next(t for k, t in events if k == "recoverydevicedeployment")
    col = lambda c: rows[:, types.index(c)]
    drop = float(np.interp(t_ap, col("Time"), col("Altitude")) - np.interp(t_open, col("Time"), col("Altitude")))
    d = parse_design(path)
    sim = d.simulations[0]
    v, _, _ = design_inputs(d, sim)
    inp = Inputs.from_dict(dict(paper_example(), **{k: round(x, 3) for k, x in v.items()}))
    values, sources, notes = deploy_delays(inp, d, sim)
    assert any(f"opened {t_open - t_ap:.1f} s after the APOGEE event, {drop:,.0f} m below it (the motor's ejection "
               f"charge)" in n for n in notes), notes
    # the book's delay is the opening's time after apogee (failing first: said, not applied)
    assert values["apogee_deploy_delay_s"] == round(t_open - t_ap, 1) and 2.5 < t_open - t_ap < 3.0
    assert any(f"the book's apogee_deploy_delay_s is {round(t_open - t_ap, 1):g} s, so the rocket falls from apogee "
               f"with nothing open" in n for n in notes), notes
    assert sources["apogee_deploy_delay_s"].startswith("simulation 'Simulation 1': parachute")


def test_a_simulation_whose_descent_opens_another_stages_chutes_is_refused_by_name():
    """Failing first: in Pods--powered's 'BoosterOnly [Turn off Sustainer]' the sustainer's
    motor is off, so its 12 in chute (on the sustainer's ejection charge) never opens, and the
    stack, never separating, comes down under the booster pods' two 10 in chutes: the data
    branch's deployments name them. The import flew the 12 in chute from apogee and said no
    simulation data told when it opened."""
    path = DESIGNS / "openrocket--Pods--powered_with_recovery_deployment.ork"
    d = parse_design(path)
    sim = next(s for s in d.simulations if s.name == "BoosterOnly [Turn off Sustainer]")
    with pytest.raises(InputError) as e:
        design_inputs(d, sim)
    said = e.value.problem
    assert said.startswith("in simulation 'BoosterOnly [Turn off Sustainer]' the rocket comes down under parachute "
                           "'Parachute, plastic, preassembled, 10 in., PN 2262' of stage 'Booster' (twice)"), said
    assert "parachute 'Parachute kit, plastic, 12 in., PN 2263' never opens" in said, said
    ok = next(s for s in d.simulations if s.name == "Powered Pods with Recovery Devices")
    assert design_inputs(d, ok)[0]["main_diameter_in"] == pytest.approx(12.0)   # the others fly as they did


def test_a_chute_the_simulation_never_opens_is_said():
    """Tube_fin_rocket's simulation with its chute's deployment taken out of the data (a motor
    plugged, say): the chute is flown as the design deploys it, and the import says the
    simulation never opened it, so its descent is not the book's."""
    path = DESIGNS / "openrocket--Tube_fin_rocket.ork"
    root = xml_root(path)
    branch = root.find("simulations/simulation/flightdata/databranch")
    for e in [e for e in branch.findall("event") if e.get("type") == "recoverydevicedeployment"]:
        branch.remove(e)
    d = parse_design(path, root)
    _, _, notes = design_inputs(d, d.simulations[0])
    assert ("in simulation 'Simulation 1' parachute 'Parachute kit, plastic, 12 in., PN 85564' never opens (its data "
            "name no deployment of it, to the ground hit)") in " ".join(notes), notes
    fresh = parse_design(path)
    assert not any("never opens" in n for n in design_inputs(fresh, fresh.simulations[0])[2])


def test_an_offset_flown_in_a_multilevel_wind_names_that_wind():
    """Failing first: OpenRocket 24.12 writes both winds; a simulation set to its multi-level
    one (<windmodeltype>MultiLevel) flew that, and the offset's source named the average's
    2 m/s toward 90°. Dual_parachute_deployment's level is 3.8 m/s from 177° at 0 m."""
    path = DESIGNS / "openrocket--Dual_parachute_deployment.ork"
    root = xml_root(path)
    cond = root.find("simulations/simulation/conditions")
    cond.find("windmodeltype").text = "MultiLevel"
    d = parse_design(path, root)
    src = design_inputs(d, d.simulations[0])[1]["apogee_offset_m"]
    assert "in its multi-level wind (one level, at 0 m AMSL: 3.8 m/s, direction 177° as OpenRocket gives it)" in src, src
    assert "2 m/s" not in src
    plain = parse_design(path)
    assert "in that simulation's wind (2 m/s, direction 90° as OpenRocket gives it)" in design_inputs(
        plain, plain.simulations[0])[1]["apogee_offset_m"]
