"""``driftsheet import DESIGN BOOK``: the rocket and descent inputs from an OpenRocket design
(:mod:`driftsheet.model.design`) or a RockSim one (:mod:`driftsheet.model.rocksim`), and a
"Design" sheet saying where each came from. Everything else in the book is left as it was.

An OpenRocket file may be a zip holding ``rocket.ork`` (OpenRocket's own), a gzip, or plain
XML; a RockSim ``.rkt`` is plain XML. Which it is follows from the XML's root element, not the
file's name. It is parsed with defusedxml: no DTD, no entities (an XML bomb is refused).
"""
from __future__ import annotations

import argparse
import gzip
import io
import sys
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import DriftsheetError, InputError
from ..model.design import DescentCheck, Design, deploy_delays, descent_check, design_inputs, read_design
from ..model.inputs import SPEC_BY_KEY, Inputs
from ..model.rocksim import read_rocksim
from ..workbook.design_sheet import design_sheet
from .arguments import command_parser, force_option, quiet_option

#: Decimal places of each imported input as the book's cell holds it (a user's precision).
PLACES = {"apogee_ft": 0, "main_ft": 0, "fin_area_sqin": 2, "apogee_offset_m": 1, "apogee_offset_bearing_deg": 1,
          "apogee_deploy_delay_s": 1}
MAX_XML_BYTES = 200_000_000   # an .ork's XML (with its simulations' data) is a few MB
#: What a design file is, in the words of a refusal.
DESIGN = "an OpenRocket (.ork) or RockSim (.rkt) design"


def design_bytes(path: Path) -> bytes:
    """The design file's bytes, read once (a regular file, at most MAX_XML_BYTES)."""
    from ..input_files import read_input
    return read_input(path, DESIGN, MAX_XML_BYTES)


def design_xml(path: Path, raw: bytes | None = None) -> bytes:
    """The XML of a design file (of its bytes ``raw``, read here if not given): from its
    zip, its gzip, or the file itself."""
    raw = design_bytes(path) if raw is None else raw
    if raw[:2] == b"PK":
        try:
            with zipfile.ZipFile(io.BytesIO(raw)) as z:
                info = next((i for i in z.infolist() if i.filename.endswith(".ork") or i.filename.endswith(".xml")),
                            None)
                if info is None:
                    raise DriftsheetError(f"{path.name}: is a zip without rocket.ork in it; expected an OpenRocket "
                                          f"design (.ork)")
                if info.flag_bits & 0x1:
                    raise DriftsheetError(f"{path.name}: is an encrypted zip; save the design again in OpenRocket "
                                          f"without a password")
                if info.file_size > MAX_XML_BYTES:
                    raise DriftsheetError(f"{path.name}: its {info.filename} would unpack to {info.file_size:,} bytes; "
                                          f"expected a design of a few MB")
                return _bounded(z.open(info), path, info.filename, info.file_size)
        except (zipfile.BadZipFile, EOFError, OSError, RuntimeError) as e:
            raise DriftsheetError(f"{path.name}: is a damaged zip ({e}); expected an OpenRocket design (.ork)") from None
    if raw[:2] == b"\x1f\x8b":
        try:
            with gzip.GzipFile(fileobj=io.BytesIO(raw)) as g:
                data = g.read(MAX_XML_BYTES + 1)
        except (OSError, EOFError) as e:
            raise DriftsheetError(f"{path.name}: is a damaged gzip ({e}); expected an OpenRocket design") from None
        if len(data) > MAX_XML_BYTES:
            raise DriftsheetError(f"{path.name}: unpacks to more than {MAX_XML_BYTES:,} bytes; expected a design")
        return data
    return raw


def _bounded(stream, path: Path, member: str, declared: int) -> bytes:
    """What ``stream`` unpacks to, read a megabyte at a time and refused past
    :data:`MAX_XML_BYTES` by what it returns, not by what its header declares (a header that
    understates the size would otherwise unpack gigabytes before its CRC fails)."""
    chunks, total = [], 0
    with stream:
        while True:
            try:
                chunk = stream.read(1 << 20)
            except zipfile.BadZipFile as e:   # zipfile stops at the declared size, and the CRC then fails
                raise DriftsheetError(f"{path.name}: its {member} holds more (or other) data than its header's "
                                      f"{declared:,} bytes ({e}): a damaged or crafted zip; expected an OpenRocket "
                                      f"design (.ork) saved again") from None
            if not chunk:
                return b"".join(chunks)
            total += len(chunk)
            if total > MAX_XML_BYTES:
                raise DriftsheetError(f"{path.name}: its {member} unpacks to more than {MAX_XML_BYTES:,} bytes (its "
                                      f"header says less); expected a design of a few MB")
            chunks.append(chunk)


def design_root(path: Path, raw: bytes | None = None):
    """The root element of a design file's XML (of its bytes ``raw``, read here if not given)."""
    from xml.etree.ElementTree import ParseError

    from defusedxml import DefusedXmlException
    from defusedxml import ElementTree as DET
    data = design_xml(path, raw)
    try:
        return DET.fromstring(data, forbid_dtd=True)
    except DefusedXmlException as e:
        raise DriftsheetError(f"{path.name}: its XML uses a DTD or entities ({type(e).__name__}), which a design "
                              f"never needs; refused") from None
    except ParseError as e:
        raise DriftsheetError(f"{path.name}: is not an OpenRocket or RockSim design (not XML: {e})") from None


def parse_design(path: Path, root=None) -> Design:
    root = design_root(path) if root is None else root
    try:
        if root.tag == "RockSimDocument":
            return read_rocksim(root)
        return read_design(root)
    except InputError as e:
        raise DriftsheetError(f"{path.name}: {e.problem}; expected {e.expected}") from None


@dataclass
class Imported:
    design: Design
    simulation: str | None
    values: dict
    sources: dict
    notes: list[str] = field(default_factory=list)
    check: str = ""
    descent: DescentCheck | None = None


def choose_simulation(d: Design, name: str | None, path: Path):
    with_data = [s for s in d.simulations if s.has_data]
    if name is not None:
        sim = next((s for s in d.simulations if s.name == name), None)
        if sim is None:
            raise DriftsheetError(f"{path.name}: has no simulation {name!r}; it has "
                                  + (", ".join(repr(s.name) for s in d.simulations) or "none"))
        return sim
    if len(with_data) > 1:
        raise DriftsheetError(f"{path.name}: has {len(with_data)} simulations with data ("
                              + ", ".join(repr(s.name) for s in with_data) + "); choose one with --simulation NAME")
    return with_data[0] if with_data else None


#: The inputs a design's simulation gives (the rest come from its parts).
FROM_SIMULATION = ("apogee_ft", "mass_kg", "apogee_offset_m", "apogee_offset_bearing_deg")


def kept_words(inp: Inputs, loc, keys: list[str]) -> str:
    """The inputs the design does not give, as the book holds them and where, so that a
    template's example values (the paper's 8 kg) are not taken for the rocket's; or ""."""
    if not keys:
        return ""
    said = "; ".join(f"{k} = {getattr(inp, k):,g} {SPEC_BY_KEY[k].unit} in {loc.place(k)}" for k in keys)
    return f"not in the design, so left as the book has them (type the rocket's own where they differ): {said}"


def import_design(design: Path, book: Path, out: Path | None = None, simulation: str | None = None) -> Imported:
    """Fill ``book`` (or a copy ``out``) from the design: read under the book's lock, filled
    in memory (:func:`import_into`), saved once, atomically."""
    from ..workbook.safe_io import BookLock, copy_note, read_workbook_bytes, real_target, save_atomic
    from ..workbook.targets import output_target
    from ..workbook.writer import stamp_copy
    design, book = Path(design), Path(book)
    target, keep_vba = output_target(book, out)
    with BookLock(target):
        data = read_workbook_bytes(real_target(book))
        pkg, imp = import_into(design, data, book, simulation, keep_vba)
        busy = copy_note(real_target(book)) if out else None
        if busy:
            imp.notes.append(busy)
        if out:
            stamp_copy(pkg, book)
        save_atomic(pkg.write, target)
    return imp


def flown_inputs(d: Design, sim, values: dict, sources: dict, book_values: dict, name: str):
    """The design's ``values`` as a book holding ``book_values`` takes them: rounded as a user
    types them (:data:`PLACES`), over the book's own, and each chute's deploy delay applied on
    that book's drag and air (:func:`deploy_delays`, its sources added to ``sources``).
    Returns (the values written, the Inputs the book then flies, notes); the descent check
    and the docs' table of the real designs are made from these Inputs."""
    values = {k: round(v, PLACES.get(k, 3)) for k, v in values.items()}   # as a user would type them
    merged = dict(book_values)
    merged.update(values)
    try:
        inp = Inputs.from_dict(merged)
        delayed, delay_sources, notes = deploy_delays(inp, d, sim)
        if delayed:
            values.update({k: round(v, PLACES.get(k, 3)) for k, v in delayed.items()})
            sources.update(delay_sources)
            merged.update(values)
            inp = Inputs.from_dict(merged)
    except InputError as e:
        raise DriftsheetError(f"{name}: the imported {e.key} {e.problem}; expected {e.expected}") from None
    return values, inp, notes


def import_into(design: Path, data: bytes, book: Path, simulation: str | None = None, keep_vba: bool = True):
    """The package of the book ``data`` (named ``book``) with the rocket of ``design`` in its
    inputs and its Design and Ascent sheets, made in memory: nothing is written, so a design
    that cannot be imported leaves every file as it was. Returns (the package, :class:`Imported`)."""
    from ..workbook.ascent_sheet import ascent_sheet
    from ..xlsx.package import Package
    from ..workbook.safe_io import digest as sha
    from ..workbook.template import write_inputs
    from ..workbook.writer import write_owned_sheets
    from ..workbook.reader import read_book_inputs
    design, book = Path(design), Path(book)
    raw = design_bytes(design)
    root = design_root(design, raw)
    d = parse_design(design, root)
    sim = choose_simulation(d, simulation, design)
    try:
        values, sources, notes = design_inputs(d, sim)
        ascent, ascent_notes = design_ascent(root, d, sim, design, raw)
    except InputError as e:
        raise DriftsheetError(f"{design.name}: {e.problem}; expected {e.expected}") from None
    notes += ascent_notes
    if ascent.conditions is not None:
        values["rod_length_m"] = ascent.conditions.rod_length_m
        sources["rod_length_m"] = f"simulation {sim.name!r}: <launchrodlength>"
    read = read_book_inputs(book, data)
    values, inp, delay_notes = flown_inputs(d, sim, values, sources, read.values, design.name)
    notes += delay_notes
    imp = Imported(d, sim.name if sim else None, values, sources, notes)
    kept = kept_words(inp, read.locator, [k for k in FROM_SIMULATION if k not in values])
    if kept:
        imp.notes.append(kept)
    if sim is not None and sim.descent_s:
        imp.descent = descent_check(inp, sim.descent_s)
        imp.check = imp.descent.words()
        if imp.descent.flagged:
            imp.notes.append(f"the descent time: {imp.check}")
    elif sim is not None and sim.has_data:
        imp.notes.append(f"simulation {sim.name!r} holds no time of ground hit: the descent time is not checked")
    pkg = Package.from_bytes(data)
    for key in write_inputs(pkg, values):   # a book made before the input was: said, never dropped unsaid
        if values[key] != SPEC_BY_KEY[key].default:
            imp.notes.append(f"{book.name} has no cell named {key} ({SPEC_BY_KEY[key].label}), being made before "
                             f"driftsheet had it: the design's {values[key]:g} is not written, and the book flies "
                             f"without it; a template made now by `driftsheet new` has the cell")
    from ..workbook.stale import mark_stale
    imp.notes += mark_stale(pkg, f"the rocket was imported from {design.name}")
    about = dict(file=design.name, digest=sha(raw), creator=d.creator, rocket=d.name,
                 simulation=imp.simulation, check=imp.check)
    imp.notes += write_owned_sheets(pkg, [design_sheet(about, values, sources, imp.notes, PLACES),
                                          ascent_sheet(ascent)], book.name)
    if book.suffix.lower() == ".xlsm" and not keep_vba:
        from ..excel.xlsm import drop_macros
        drop_macros(pkg)
    return pkg, imp


def design_ascent(root, d: Design, sim, path: Path, raw: bytes):
    """The Ascent sheet's tables from the chosen simulation's data branch, and notes; a sheet
    of no tables (saying why) where the simulation holds no thrust, so that an Ascent sheet of
    an earlier import never stays beside another rocket."""
    from ..model.ascent_check import roll_warning
    from ..model.ascent_source import NONE, SIMULATION, AscentSource
    from ..model.databranch import ascent_table, flown_conditions, has_thrust
    from ..model.design import launch_length_m
    from ..workbook.safe_io import digest as sha
    digest = sha(raw)
    elements = list(root.iter("simulation")) if root.tag == "openrocket" else []
    el = elements[d.simulations.index(sim)] if sim is not None and len(elements) == len(d.simulations) else None
    if el is None or not has_thrust(el):
        why = ("a RockSim design stores no thrust or drag against time" if root.tag != "openrocket" else
               "no simulation with data was used" if sim is None else
               f"simulation {sim.name!r} holds no data branch with thrust")
        return (AscentSource(NONE, path.name, digest, reason=why),
                [f"the ascent cannot be flown from {path.name}: {why} (ascent stays as typed; a RASP .eng motor "
                 f"file is the other way in: driftsheet import MOTOR.eng BOOK)"])
    table = ascent_table(el, path.name)
    cond = flown_conditions(el, launch_length_m(root))
    notes = list(cond.notes) + [f"the Ascent sheet holds the thrust, mass and Cd(Mach) up to apogee of {table.source}: "
                                f"set ascent to yes to fly apogee in the book's winds"]
    source = AscentSource(SIMULATION, path.name, digest, table=table, conditions=cond)
    rolls = roll_warning(source)
    return source, notes + ([rolls] if rolls else [])


#: The largest motor file read (a RASP file is a few kB).
MAX_ENG_BYTES = 1_000_000


def import_motor(motor: Path, book: Path, out: Path | None = None):
    """Write the Ascent sheet of a RASP ``.eng`` motor into ``book`` (or ``out``): the
    ascent flies it with the book's mass and ascent_cd. Returns (the motor, notes)."""
    from ..model.ascent_source import MOTOR, AscentSource
    from ..model.motor import read_eng
    from ..workbook.ascent_sheet import ascent_sheet
    from ..xlsx.package import Package
    from ..workbook.safe_io import BookLock, read_workbook_bytes, real_target, save_atomic
    from ..workbook.safe_io import digest as sha
    from ..workbook.stale import mark_stale
    from ..workbook.targets import output_target
    from ..workbook.writer import stamp_copy, write_owned_sheets
    from ..workbook.reader import read_book_inputs
    motor, book = Path(motor), Path(book)
    from ..input_files import read_input
    raw = read_input(motor, "a RASP .eng motor file of a few kB", MAX_ENG_BYTES)
    try:
        m = read_eng(raw.decode("utf-8-sig", errors="replace"))   # a byte-order mark (Windows' Notepad) dropped
    except InputError as e:
        raise DriftsheetError(f"{motor.name}: {e.problem}; expected {e.expected}") from None
    target, keep_vba = output_target(book, out)
    notes = [f"{motor.name}: {m.cut_off_words()}"] if m.cut_off_words() else []
    if m.others:
        notes.append(f"{motor.name} holds {len(m.others) + 1} motors: the first, {m.name}, is read (not "
                     + ", ".join(m.others) + ")")
    with BookLock(target):
        data = read_workbook_bytes(real_target(book))
        inp = read_book_inputs(book, data)
        if inp.values.get("ascent_cd") in (None, ""):
            notes.append("ascent_cd is blank: type the rocket's Cd in the ascent before setting ascent to yes")
        pkg = Package.from_bytes(data)
        notes += mark_stale(pkg, f"the motor was imported from {motor.name}")
        notes += write_owned_sheets(pkg, [ascent_sheet(AscentSource(MOTOR, motor.name, sha(raw), motor=m))], book.name)
        if book.suffix.lower() == ".xlsm" and not keep_vba:
            from ..excel.xlsm import drop_macros
            drop_macros(pkg)
        if out:
            stamp_copy(pkg, book)
        save_atomic(pkg.write, target)
    return m, notes


def parser() -> argparse.ArgumentParser:
    p = command_parser("import", "Fill the book's rocket and descent inputs from an OpenRocket (.ork) or "
                                 "RockSim (.rkt) design: the body, the fins, the chutes and their "
                                 "deployment, and from a stored simulation the apogee (and, from "
                                 "OpenRocket, the mass at apogee, the apogee's offset and the ascent's "
                                 "tables on an 'Ascent' sheet). A RASP .eng motor file writes the Ascent "
                                 "sheet alone.")
    p.add_argument("design", type=Path, help="the design: OpenRocket .ork (a zip, a gzip or plain XML) or RockSim .rkt; "
                                             "or a RASP .eng motor file, for the ascent")
    p.add_argument("book", type=Path, help="the driftsheet workbook to fill (.xlsx/.xlsm)")
    p.add_argument("-o", "--output", type=Path, help="write into a copy here and leave BOOK untouched")
    force_option(p)
    p.add_argument("--simulation", metavar="NAME", help="the stored simulation to take the apogee and mass from")
    quiet_option(p)
    return p


def run(a) -> int:
    from ..workbook.targets import Target, book_targets, check_targets
    if a.book.suffix.lower() in (".ork", ".rkt") and a.design.suffix.lower() in (".xlsx", ".xlsm"):
        raise DriftsheetError(f"{a.book.name} is the design and {a.design.name} the book: give the design first, "
                              f"`driftsheet import {a.book} {a.design}`; nothing was changed")
    check_targets([Target("the design", a.design, written=False)] + book_targets(a.book, a.output), a.force)
    design_exists(a.design)
    if a.design.suffix.lower() == ".eng":
        m, notes = import_motor(a.design, a.book, a.output)
        for n in notes:
            print(f"driftsheet: warning: {n}", file=sys.stderr)
        print(f"Motor from {a.design.name}: {m.name} ({m.maker}), {m.total_impulse_ns:,.0f} N s over {m.burn_s:.2f} s, "
              f"propellant {m.propellant_kg:g} kg")
        print(f"Written into {a.output or a.book}: an 'Ascent' sheet (the rest of the book as it was); the ascent "
              f"flies it with the book's mass and ascent_cd where ascent is yes")
        return 0
    imp = import_design(a.design, a.book, a.output, a.simulation)
    for n in imp.notes:
        print(f"driftsheet: warning: {n}", file=sys.stderr)
    d = imp.design
    print(f"Rocket from {a.design.name} ({d.creator}" + (f", simulation {imp.simulation!r})" if imp.simulation else ")")
          + f": {d.name}")
    for k, v in imp.values.items():
        print(f"  {k:<26} {v:>12,.{PLACES.get(k, 3)}f}   {imp.sources.get(k, '')}")
    if imp.check:
        print(f"Check       {imp.check}")
    print(f"Written into {a.output or a.book} (the rest of the book as it was; a 'Design' sheet says where each "
          f"value came from)")
    return 0


def design_exists(design: Path) -> None:
    from ..input_files import check_input
    check_input(design, DESIGN + (", or a RASP .eng motor file" if design.suffix.lower() == ".eng" else ""))
