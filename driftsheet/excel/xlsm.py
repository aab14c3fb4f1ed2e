"""The macro-enabled workbook (.xlsm): the template plus an ``xlwings.conf`` sheet, our VBA
project (:mod:`driftsheet.excel.vba_project`), a VML form button bound to ``PressToRun``
and the code names that tie the project's document modules to the workbook and its sheets.

It also checks an .xlsm for a project that lost its way (LibreOffice rebuilds the project
when it saves an .xlsm: the xlwings reference and every code name go) and puts ours back.
"""
from __future__ import annotations

import io
import re
import struct

import olefile

from ..errors import DriftsheetError
from ..workbook import layout as L
from ..xlsx import a1
from ..xlsx.package import CT, Package
from ..workbook.cells import Cell, Sheet
from ..workbook.plan import WritePlan, blank_results
from ..xlsx.sheetxml import ensure_ref
from ..workbook.template import book_with_sheets, input_sheets, package_bytes, template_values
from ..workbook.writer import write_plan
from ..model.inputs import paper_example
from .ovba import decompress
from .vba_project import MACRO, XLWINGS_REFERENCE, Module, driftsheet_modules, vba_project_bin

CONF_SHEET = "xlwings.conf"
MODULE = "driftsheet"
CONF_ROWS = (("Interpreter_Win", None, "Full path of the python.exe (or pythonw.exe) that has driftsheet installed; "
                                       "blank = the xlwings add-in's setting"),
             ("Interpreter_Mac", None, "Full path of the python that has driftsheet installed (e.g. "
                                       "/usr/local/bin/python3); blank = the add-in's setting"))


def button_vml(cells: str = L.BUTTON_CELLS, caption: str = "Press to Run", macro: str = MACRO) -> bytes:
    """A VML form button over ``cells`` bound to ``macro`` (what Excel writes for one)."""
    r0, c0, r1, c1 = a1.span(cells)
    anchor = f"{c0 - 1}, 0, {r0 - 1}, 2, {c1}, 0, {r1}, 0"
    return (
        '<xml xmlns:v="urn:schemas-microsoft-com:vml" xmlns:o="urn:schemas-microsoft-com:office:office" '
        'xmlns:x="urn:schemas-microsoft-com:office:excel"><o:shapelayout v:ext="edit"><o:idmap v:ext="edit" '
        'data="1"/></o:shapelayout><v:shapetype id="_x0000_t201" coordsize="21600,21600" o:spt="201" '
        'path="m,l,21600r21600,l21600,xe"><v:stroke joinstyle="miter"/><v:path shadowok="f" o:extrusionok="f" '
        'strokeok="f" fillok="f" o:connecttype="rect"/><o:lock v:ext="edit" shapetype="t"/></v:shapetype>'
        '<v:shape id="_x0000_s1025" type="#_x0000_t201" style="position:absolute;margin-left:0;margin-top:0;'
        'width:150pt;height:28pt;z-index:1;mso-wrap-style:tight" o:button="t" fillcolor="buttonFace [67]" '
        'strokecolor="windowText [64]" o:insetmode="auto"><v:fill color2="buttonFace [67]" '
        'o:detectmouseclick="t"/><o:lock v:ext="edit" rotation="t"/><v:textbox style="mso-direction-alt:auto" '
        'o:singleclick="f"><div style="text-align:center"><font face="Calibri" size="240" color="#000000">'
        f'<b>{caption}</b></font></div></v:textbox><x:ClientData ObjectType="Button"><x:Anchor>{anchor}'
        '</x:Anchor><x:PrintObject>False</x:PrintObject><x:AutoFill>False</x:AutoFill>'
        f'<x:FmlaMacro>[0]!{macro}</x:FmlaMacro><x:TextHAlign>Center</x:TextHAlign>'
        '<x:TextVAlign>Center</x:TextVAlign></x:ClientData></v:shape></xml>').encode()


VML_REL = "http://schemas.openxmlformats.org/officeDocument/2006/relationships/vmlDrawing"
VBA_REL = "http://schemas.microsoft.com/office/2006/relationships/vbaProject"
VBA_PART = "xl/vbaProject.bin"
THEME_REL = "http://schemas.openxmlformats.org/officeDocument/2006/relationships/theme"
#: The code names of the template's sheets: Input & Output and xlwings.conf as driftsheet 0.3's
#: books have them (a user's VBA may name them), then the input sheets added since.
CODE_NAMES = {name: f"Sheet{i}" for i, name in enumerate((L.MAIN_SHEET, CONF_SHEET, *L.INPUT_SHEETS[1:]), start=1)}


def conf_sheet() -> Sheet:
    """The xlwings.conf sheet: keys in column A, values in B (xlwings reads it)."""
    cells = []
    for i, (key, value, note) in enumerate(CONF_ROWS, start=1):
        cells += [Cell(i, 1, key, style="label"), Cell(i, 2, value, style="input"), Cell(i, 4, note, style="note")]
    cells.append(Cell(len(CONF_ROWS) + 2, 4, "xlwings reads this sheet: keys in column A from A1 down, values in "
                                             "column B. Leave column A free of anything else. Install with: pip "
                                             "install driftsheet xlwings, then xlwings addin install.", style="note"))
    return Sheet(CONF_SHEET, cells, widths={1: 18, 2: 48}, freeze_rows=0, code_name=CODE_NAMES[CONF_SHEET],
                 print_setup=L.PrintSetup(True, 1, 1))


def _set_code_name(pkg: Package, part: str, root: str, pr: str, name: str) -> None:
    """Give the ``pr`` element (workbookPr, sheetPr) of ``part`` the VBA code name ``name``,
    creating it as the root's first child where there is none."""
    xml = pkg.get(part)
    m = re.search(rb"<((?:[\w.-]+:)?)" + pr.encode() + rb"\b([^>]*?)(/?)>", xml)
    if m:
        rest = re.sub(rb'\scodeName="[^"]*"', b"", m.group(2))
        el = b"<" + m.group(1) + pr.encode() + f' codeName="{name}"'.encode() + rest + m.group(3) + b">"
        xml = xml[:m.start()] + el + xml[m.end():]
    else:
        p = re.search(rb"<([\w.-]+:)?" + root.encode() + rb"\b[^>]*>", xml)
        xml = xml[:p.end()] + f'<{(p.group(1) or b"").decode()}{pr} codeName="{name}"/>'.encode() + xml[p.end():]
    pkg.set(part, xml)


def _set_workbook_code_name(pkg: Package, name: str = "ThisWorkbook") -> None:
    _set_code_name(pkg, pkg.workbook_part, "workbook", "workbookPr", name)


def _set_sheet_code_name(pkg: Package, sheet: str, name: str) -> None:
    _set_code_name(pkg, pkg.sheet_part(sheet), "worksheet", "sheetPr", name)


def add_macros(pkg: Package, vba_bin: bytes, vml: bytes) -> None:
    """Make ``pkg`` macro-enabled: the VBA project, the button's VML on the main sheet, the
    macro-enabled content type and the workbook's code name."""
    wb = pkg.workbook_part
    # an Override, not a "bin" Default: Excel's books use that Default for printer settings
    pkg.set(VBA_PART, vba_bin, CT["bin"])
    if not any(r.type == VBA_REL for r in pkg.rels(wb)):
        pkg.add_rel(wb, VBA_REL, VBA_PART)
    pkg.set_override(wb, CT["workbook_macro"])
    main = pkg.sheet_part(L.MAIN_SHEET)
    vml_part = pkg.unused_name("xl/drawings/vmlDrawing{}.vml")
    pkg.set(vml_part, vml)
    pkg.ensure_default("vml", CT["vml"])
    rid = pkg.add_rel(main, VML_REL, vml_part)
    pkg.set(main, ensure_ref(pkg.get(main), "legacyDrawing", rid))
    _set_workbook_code_name(pkg)


def build_xlsm(values: dict | None = None) -> Package:
    """The macro-enabled template package (holding ``values``; default the paper's example)."""
    sheets, names = input_sheets(values if values is not None else paper_example())
    for sheet in sheets:
        sheet.code_name = CODE_NAMES[sheet.name]
    pkg = book_with_sheets([*sheets, conf_sheet()], names)
    cells, result_names = blank_results()
    write_plan(pkg, WritePlan(L.RESULTS.title(), cells, result_names, [], None), "the template")
    return pkg


def xlsm_template_bytes(extra_modules: list[Module] = (), inp=None) -> bytes:
    """The macro-enabled template (.xlsm) as bytes, holding ``inp`` (default the paper's
    example); ``extra_modules`` are for tests."""
    pkg = build_xlsm(template_values(inp) if inp is not None else None)
    add_macros(pkg, vba_project_bin(driftsheet_modules(list(extra_modules))), button_vml())
    return package_bytes(pkg)


def drop_macros(pkg: Package) -> None:
    """An .xlsm package turned into a plain .xlsx one: no VBA project, no button, the
    ordinary workbook content type."""
    wb = pkg.workbook_part
    for r in pkg.rels(wb):
        if r.type == VBA_REL:
            pkg.remove_rel(wb, r.id)
            pkg.delete(r.target)
    for s in pkg.sheets():
        if not s.part:
            continue
        for r in pkg.rels(s.part):
            if r.type == VML_REL and MACRO.encode() in (pkg.get(r.target) or b""):
                pkg.remove_rel(s.part, r.id)
                pkg.delete(r.target)
                xml = pkg.get(s.part)
                pkg.set(s.part, re.sub(rb'<(?:[\w.-]+:)?legacyDrawing\b[^>]*\bid="' + r.id.encode() + rb'"[^>]*/>',
                                       b"", xml))
    pkg.set_override(wb, CT["workbook"])


# ---------------------------------------------------------------------- a project that lost its way
def _dir_records(dir_stream: bytes):
    """(id, data) of the records of a decompressed MS-OVBA ``dir`` stream."""
    i = 0
    while i + 6 <= len(dir_stream):
        rid, size = struct.unpack_from("<HI", dir_stream, i)
        if rid == 0x0009:  # PROJECTVERSION: its size field is fixed at 4 but 6 bytes follow
            size = 6
        yield rid, dir_stream[i + 6:i + 6 + size]
        i += 6 + size


def project_facts(vba_bin: bytes) -> dict:
    """What a vbaProject.bin holds: its module names and the projects it refers to."""
    ole = olefile.OleFileIO(io.BytesIO(vba_bin))
    try:
        raw = ole.openstream("VBA/dir").read()
    finally:
        ole.close()
    modules, refs = [], []
    for rid, data in _dir_records(decompress(raw)):
        if rid == 0x0019:      # MODULENAME
            modules.append(data.decode("cp1252", "replace"))
        elif rid == 0x0016:    # REFERENCENAME
            refs.append(data.decode("cp1252", "replace"))
    return dict(modules=modules, references=refs)


#: How the PROJECT stream names each kind of module (MS-OVBA 2.3.1.3 to 2.3.1.6).
_PROJECT_KINDS = {"Module": "standard", "Class": "class", "Document": "document", "BaseClass": "form"}


def project_modules(vba_bin: bytes) -> list[Module]:
    """Every module of a vbaProject.bin with its source, as the project stores it (MS-OVBA:
    the ``dir`` stream names each module's stream and where its source starts; the
    PROJECT stream says whether it is a standard, class or document module or a form)."""
    ole = olefile.OleFileIO(io.BytesIO(vba_bin))
    try:
        records = list(_dir_records(decompress(ole.openstream("VBA/dir").read())))
        kinds = {}
        for line in ole.openstream("PROJECT").read().decode("cp1252", "replace").splitlines():
            key, _, value = line.partition("=")
            if key in _PROJECT_KINDS and value:
                kinds[value.split("/")[0]] = _PROJECT_KINDS[key]
        codepage = 1252
        found, current = [], None
        for rid, data in records:
            if rid == 0x0003 and len(data) >= 2:      # PROJECTCODEPAGE
                codepage = struct.unpack("<H", data[:2])[0]
            elif rid == 0x0019:                       # MODULENAME
                current = {"name": data.decode(f"cp{codepage}", "replace"), "offset": 0}
                found.append(current)
            elif rid == 0x001A and current is not None:  # MODULESTREAMNAME
                current["stream"] = data.decode(f"cp{codepage}", "replace")
            elif rid == 0x0031 and current is not None and len(data) >= 4:  # MODULEOFFSET
                current["offset"] = struct.unpack("<I", data[:4])[0]
            elif rid in (0x0021, 0x0022) and current is not None:  # MODULETYPE: procedural, or not
                current["procedural"] = rid == 0x0021
        out = []
        for m in found:
            raw = ole.openstream(f"VBA/{m.get('stream', m['name'])}").read()
            source = decompress(raw[m["offset"]:]).decode(f"cp{codepage}")
            out.append(Module(m["name"], source, _kind(m, kinds.get(m["name"]), source)))
        return out
    finally:
        ole.close()


#: VB_Base of a UserForm, and of the workbook's and a sheet's document modules.
FORM_BASE = "0{C62A69F0-16DC-11CE-9E98-00AA00574A4F}"
DOCUMENT_BASES = ("0{00020819-0000-0000-C000-000000000046}", "0{00020820-0000-0000-C000-000000000046}")


def _kind(module: dict, listed: str | None, source: str) -> str:
    """A module's kind from its MODULETYPE record, the PROJECT stream's line for it (which
    LibreOffice leaves out for class modules) and its VB_Base attribute."""
    if module.get("procedural", True):
        return "standard"
    if listed in ("document", "form"):
        return listed
    base = re.search(r'^Attribute VB_Base = "([^"]*)"', source, re.M)
    if base and base.group(1).upper() == FORM_BASE:
        return "form"
    if base and base.group(1).upper() in DOCUMENT_BASES:
        return "document"
    return "class"


def _body(source: str) -> str:
    """A module's code without its Attribute lines (which say what kind of module it is)."""
    lines = source.replace("\r\n", "\n").split("\n")
    return "\r\n".join(line for line in lines if not line.startswith("Attribute VB_")).strip("\r\n")


def users_modules(pkg: Package, code_names: set[str]) -> tuple[list[Module], dict[str, str]]:
    """What the user added to the book's VBA project: their own standard and class modules
    as they are, and the code they wrote in a document module (ThisWorkbook, a sheet's), by
    module name. Raises where a module cannot be carried into a rebuilt project."""
    rel = next((r for r in pkg.rels(pkg.workbook_part) if r.type == VBA_REL), None)
    if rel is None or rel.target not in pkg:
        return [], {}
    try:
        modules = project_modules(pkg.get(rel.target))
    except (OSError, ValueError, IndexError, struct.error, UnicodeDecodeError, LookupError) as e:
        raise DriftsheetError(f"its VBA project cannot be read ({type(e).__name__}: {e}), so the modules in it cannot "
                              f"be carried over; nothing was changed. Copy your own modules out of it in Excel "
                              f"(File > Export File) first") from None
    own, code = [], {}
    for m in modules:
        if m.name == MODULE:
            continue
        if m.kind == "form":
            raise DriftsheetError(f"its VBA project holds the UserForm '{m.name}', which driftsheet cannot carry into "
                                  f"a rebuilt project; nothing was changed. Export it in Excel (File > Export "
                                  f"File), run `driftsheet macros` again and import it back")
        try:
            m.source.encode("cp1252")
        except UnicodeEncodeError:
            raise DriftsheetError(f"its VBA module '{m.name}' holds characters outside the Western code page "
                                  f"(cp1252) that driftsheet's project is written in; nothing was changed. Export "
                                  f"it in Excel (File > Export File) first") from None
        if m.kind == "document":
            body = _body(m.source)
            if body.strip() and not all(x.strip().lower().startswith("option ") for x in body.splitlines()
                                        if x.strip()):
                if m.name not in code_names:
                    raise DriftsheetError(f"its VBA project holds code in the document module '{m.name}', which no "
                                          f"sheet of the book has as its code name any longer; nothing was changed. "
                                          f"Copy that code into a module of its own first")
                code[m.name] = body
        else:
            own.append(m)
    return own, code


def macro_problems(pkg: Package) -> list[str]:
    """What keeps Press to Run from working in Excel, in words; [] when all is in place."""
    wb = pkg.workbook_part
    rel = next((r for r in pkg.rels(wb) if r.type == VBA_REL), None)
    if rel is None or rel.target not in pkg:
        return ["it has no VBA project"]
    out = []
    try:
        facts = project_facts(pkg.get(rel.target))
    except (OSError, ValueError, IndexError, struct.error) as e:
        return [f"its VBA project cannot be read ({type(e).__name__})"]
    if MODULE not in facts["modules"]:
        out.append(f"its VBA project has no '{MODULE}' module")
    if XLWINGS_REFERENCE.name not in facts["references"]:
        out.append("its VBA project has lost the reference to the xlwings add-in")
    if not re.search(rb"<(?:[\w.-]+:)?workbookPr\b[^>]*\bcodeName=", pkg.get(wb)):
        out.append("the workbook has lost its VBA code name")
    main = pkg.sheet_part(L.MAIN_SHEET)
    if main and not any(r.type == VML_REL and MACRO.encode() in (pkg.get(r.target) or b"") for r in pkg.rels(main)):
        out.append("the 'Press to Run' button is gone")
    return out


CTRL_PROP_REL = "http://schemas.openxmlformats.org/officeDocument/2006/relationships/ctrlProp"
_CONTROLS = re.compile(rb"<(?:[\w.-]+:)?controls\b.*?</(?:[\w.-]+:)?controls>", re.S)
_CONTROL = re.compile(rb"<(?:[\w.-]+:)?control\b[^>]*>.*?</(?:[\w.-]+:)?control>", re.S)


def _drop_button_controls(pkg: Package, part: str) -> None:
    """Remove the form-control copy of our button that LibreOffice writes (a ``<controls>``
    entry bound to PressToRun and its ctrlProp part); other controls stay."""
    xml = pkg.get(part)
    block = _CONTROLS.search(xml)
    if not block:
        return
    keep, drop = [], []
    for m in _CONTROL.finditer(block.group(0)):
        (drop if MACRO.encode() in m.group(0) else keep).append(m.group(0))
    if not drop:
        return
    for c in drop:
        rid = re.search(rb'\b(?:[\w.-]+:)?id="([^"]+)"', c)
        rel = pkg.rel_by_id(part, rid.group(1).decode()) if rid else None
        if rel is not None and rel.type == CTRL_PROP_REL:
            pkg.remove_rel(part, rel.id)
            pkg.delete(rel.target)
    new = block.group(0)
    if keep:
        for c in drop:
            new = new.replace(c, b"")
    else:
        new = b""
    pkg.set(part, xml[:block.start()] + new + xml[block.end():])


def code_names(sheets: list[str]) -> dict[str, str]:
    """The code name of each sheet of a book, in the order of its sheet list: a template
    sheet's own (:data:`CODE_NAMES`), every other the lowest "SheetN" free. A driftsheet 0.3
    book, which has two template sheets, gets the numbers 0.3 gave: its VBA may name them."""
    used = {CODE_NAMES[s] for s in sheets if s in CODE_NAMES}
    code, n = {}, 1
    for s in sheets:
        if s in CODE_NAMES:
            code[s] = CODE_NAMES[s]
            continue
        while f"Sheet{n}" in used:
            n += 1
        code[s] = f"Sheet{n}"
        used.add(code[s])
    return code


def repair_macros(pkg: Package) -> None:
    """Put back our VBA project, the code names and the button, keeping every input, the
    user's own sheets and every module of the user's with its code unchanged: a document
    module for each sheet, in the order of the sheet list (the code the user wrote in a
    document module goes back into the module of the same name)."""
    sheets = [s for s in pkg.sheets() if s.part]
    code = code_names([s.name for s in sheets])
    own, bodies = users_modules(pkg, {"ThisWorkbook"} | set(code.values()))
    for s in sheets:
        _set_sheet_code_name(pkg, s.name, code[s.name])
    from .vba_project import DOC_SHEET, DOC_WORKBOOK, bas_source, document_module
    modules = [document_module("ThisWorkbook", DOC_WORKBOOK)]
    modules += [document_module(code[s.name], DOC_SHEET) for s in sheets]
    modules = [Module(m.name, m.source + bodies[m.name] + "\r\n", m.kind) if m.name in bodies else m for m in modules]
    modules.append(Module(MODULE, bas_source()))
    modules += own
    main = pkg.sheet_part(L.MAIN_SHEET)
    _drop_button_controls(pkg, main)
    for r in pkg.rels(main):  # the old button, in whatever shape LibreOffice left it
        if r.type == VML_REL and MACRO.encode() in (pkg.get(r.target) or b""):
            pkg.remove_rel(main, r.id)
            pkg.delete(r.target)
            xml = pkg.get(main)
            pkg.set(main, re.sub(rb'<(?:[\w.-]+:)?legacyDrawing\b[^>]*\bid="' + r.id.encode() + rb'"[^>]*/>', b"",
                                 xml))
    if any(r.type == VML_REL for r in pkg.rels(main)):
        raise DriftsheetError(f"the sheet '{L.MAIN_SHEET}' has other form controls or comments in a VML drawing; "
                              f"driftsheet will not merge its button into them")
    add_macros(pkg, vba_project_bin(modules), button_vml())
    ensure_theme(pkg)


def ensure_theme(pkg: Package) -> None:
    """Give the workbook Office's default theme where it has none (LibreOffice writes none,
    and Excel's schema requires one)."""
    from openpyxl.writer.theme import theme_xml
    wb = pkg.workbook_part
    if any(r.type == THEME_REL for r in pkg.rels(wb)):
        return
    part = pkg.unused_name("xl/theme/theme{}.xml")
    pkg.set(part, theme_xml.encode(), CT["theme"])
    pkg.add_rel(wb, THEME_REL, part)
