"""Books that carry user content of every kind we can make here, and a view of a book that
leaves out exactly what driftsheet owns, so that tests can say "nothing else changed"."""
from __future__ import annotations

import io
import re
import zipfile
from pathlib import Path

import openpyxl

from driftsheet.workbook import layout as L
from driftsheet.xlsx import a1
from driftsheet.xlsx.package import CT, REL_DRAWING, Package
from driftsheet.workbook.record import read_record
from driftsheet.xlsx.sheetxml import read_cells
from driftsheet.workbook.template import package_bytes
from driftsheet.workbook.writer import subparts

from helpers import template

X14 = "http://schemas.microsoft.com/office/spreadsheetml/2009/9/main"
SPARKLINES = (f'<extLst><ext uri="{{05C60535-1F16-4fd2-B633-F4F36F0B64E0}}" xmlns:x14="{X14}">'
              '<x14:sparklineGroups xmlns:xm="http://schemas.microsoft.com/office/excel/2006/main">'
              '<x14:sparklineGroup displayEmptyCellsAs="gap"><x14:colorSeries rgb="FF376092"/>'
              '<x14:sparklines><x14:sparkline><xm:f>\'My notes\'!A5:E5</xm:f><xm:sqref>F5</xm:sqref></x14:sparkline>'
              '</x14:sparklines></x14:sparklineGroup></x14:sparklineGroups></ext></extLst>')
TEXT_BOX = ('<xdr:twoCellAnchor xmlns:xdr="http://schemas.openxmlformats.org/drawingml/2006/spreadsheetDrawing" '
            'xmlns:a="http://schemas.openxmlformats.org/drawingml/2006/main"><xdr:from><xdr:col>6</xdr:col>'
            '<xdr:colOff>0</xdr:colOff><xdr:row>{row}</xdr:row><xdr:rowOff>0</xdr:rowOff></xdr:from><xdr:to>'
            '<xdr:col>9</xdr:col><xdr:colOff>0</xdr:colOff><xdr:row>{row2}</xdr:row><xdr:rowOff>0</xdr:rowOff>'
            '</xdr:to><xdr:sp macro="" textlink=""><xdr:nvSpPr><xdr:cNvPr id="{id}" name="RSO note {id}"/>'
            '<xdr:cNvSpPr txBox="1"/></xdr:nvSpPr><xdr:spPr><a:xfrm><a:off x="0" y="0"/><a:ext cx="1800000" '
            'cy="600000"/></a:xfrm><a:prstGeom prst="rect"><a:avLst/></a:prstGeom></xdr:spPr><xdr:txBody>'
            '<a:bodyPr/><a:lstStyle/><a:p><a:r><a:t>Range boundary agreed with the landowner</a:t></a:r></a:p>'
            '</xdr:txBody></xdr:sp><xdr:clientData/></xdr:twoCellAnchor>')
CUSTOM_XML = b'<?xml version="1.0" encoding="UTF-8"?><flightcard xmlns="urn:example:club">L3 42</flightcard>'


def openpyxl_book(path: Path) -> Path:
    """A template with user content openpyxl makes: a sheet with formulas, a comment, a
    picture and a chart of the user's own, a defined name, a note on the main sheet."""
    path.write_bytes(template())
    wb = openpyxl.load_workbook(path)
    notes = wb.create_sheet("My notes")
    notes["A1"] = "Launch window 10:00-16:00"
    for j in range(1, 6):
        notes.cell(5, j, j * j)
    notes["B2"] = "=SUM(A5:E5)"
    from openpyxl.chart import BarChart, Reference
    from openpyxl.comments import Comment
    from openpyxl.workbook.defined_name import DefinedName
    notes["A1"].comment = Comment("checked with the RSO", "me")
    bar = BarChart()
    bar.add_data(Reference(notes, min_col=1, max_col=5, min_row=5))
    notes.add_chart(bar, "H2")
    wb.defined_names["my_window"] = DefinedName("my_window", attr_text="'My notes'!$A$1")
    wb[L.MAIN_SHEET][f"B{L.INPUTS_LAST_ROW + 5}"] = "Flight card 42"
    wb.save(path)
    return path


def with_xml_content(path: Path) -> Path:
    """Hand-written parts openpyxl would drop: a text box on the main sheet (in a drawing
    driftsheet's chart must then share), sparklines on the main sheet and on a user sheet,
    and a custom XML part."""
    pkg = Package.from_bytes(path.read_bytes())
    main = pkg.sheet_part(L.MAIN_SHEET)
    dpart = pkg.unused_name("xl/drawings/drawing{}.xml")
    drawing = ('<?xml version="1.0" encoding="UTF-8" standalone="yes"?>\n<xdr:wsDr '
               'xmlns:xdr="http://schemas.openxmlformats.org/drawingml/2006/spreadsheetDrawing" '
               'xmlns:a="http://schemas.openxmlformats.org/drawingml/2006/main">'
               + TEXT_BOX.format(row=L.INPUTS_LAST_ROW + 6, row2=L.INPUTS_LAST_ROW + 10, id=2) + "</xdr:wsDr>")
    pkg.set(dpart, drawing.encode(), CT["drawing"])
    rid = pkg.add_rel(main, REL_DRAWING, dpart)
    xml = pkg.get(main)
    xml = xml.replace(b"</worksheet>", f'<drawing r:id="{rid}"/>'.encode() + SPARKLINES.encode() + b"</worksheet>")
    if b'xmlns:r="' not in xml[:600]:
        xml = xml.replace(b"<worksheet ", b'<worksheet xmlns:r="http://schemas.openxmlformats.org/officeDocument/'
                                          b'2006/relationships" ', 1)
    pkg.set(main, xml)
    notes = pkg.sheet_part("My notes")
    if notes:
        x = pkg.get(notes)
        pkg.set(notes, x.replace(b"</worksheet>", SPARKLINES.encode() + b"</worksheet>"))
    pkg.set("customXml/item1.xml", CUSTOM_XML)
    path.write_bytes(package_bytes(pkg))
    return path


def parts(path: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as z:
        return {n: z.read(n) for n in z.namelist()}


def owned_parts(path: Path) -> set[str]:
    """The parts driftsheet owns in the book at ``path`` after a run: its sheets and what
    hangs from them, its chart parts, and the workbook-level parts it edits."""
    pkg = Package.from_bytes(path.read_bytes())
    rec = read_record(pkg, L.RESULTS.title())
    out = {"[Content_Types].xml", "xl/workbook.xml", "xl/_rels/workbook.xml.rels", "xl/styles.xml"}
    for name in rec.sheets:
        part = pkg.sheet_part(name)
        if part:
            out |= {part, part.replace("worksheets/", "worksheets/_rels/") + ".rels"} | subparts(pkg, part)
    main = pkg.sheet_part(L.MAIN_SHEET)
    out |= {main, main.replace("worksheets/", "worksheets/_rels/") + ".rels"}
    for r in pkg.rels(main):
        if r.type == REL_DRAWING:
            out |= {r.target, r.target.replace("drawings/", "drawings/_rels/") + ".rels"}
            out |= {p for p in subparts(pkg, r.target) if p.startswith("xl/charts/")}
    return out


def main_sheet_without(path: Path, cells: set[tuple[int, int]]) -> bytes:
    """The main sheet's XML with the given cells taken out (and rows left empty by that,
    the merged ranges that start at one of them, the rows' heights, which driftsheet may
    raise for a wrapped result (:func:`row_heights` checks them), and the dimension, which
    driftsheet may widen)."""
    pkg = Package.from_bytes(path.read_bytes())
    xml = pkg.get(pkg.sheet_part(L.MAIN_SHEET))
    found = read_cells(xml)
    for rc in cells:
        if rc in found:
            xml = xml.replace(found[rc], b"", 1)
    for m in list(re.finditer(rb'<mergeCell ref="([A-Z]+\d+):[A-Z]+\d+"/>', xml)):
        if a1.rc(m.group(1).decode()) in cells:
            xml = xml.replace(m.group(0), b"", 1)
    xml = re.sub(rb'<mergeCells count="\d+">(</mergeCells>)?', b"<mergeCells>", xml)
    xml = re.sub(rb'<mergeCells></mergeCells>', b"", xml)
    xml = re.sub(rb'(<row r="\d+"[^>]*?)\s(?:ht|customHeight)="[^"]*"', rb"\1", xml)
    xml = re.sub(rb'(<row r="\d+"[^>]*?)\s(?:ht|customHeight)="[^"]*"', rb"\1", xml)
    xml = re.sub(rb'<row r="\d+"[^>]*></row>|<row r="\d+"[^>]*/>', b"", xml)
    xml = re.sub(rb'<dimension ref="[^"]*"/>', b"", xml)
    return re.sub(rb'\sspans="[^"]*"', b"", xml)


def row_heights(path: Path) -> dict[int, float]:
    """The custom height (pt) of each row of the main sheet that has one."""
    pkg = Package.from_bytes(path.read_bytes())
    xml = pkg.get(pkg.sheet_part(L.MAIN_SHEET))
    out = {}
    for m in re.finditer(rb'<row r="(\d+)"([^>]*)>', xml):
        ht = re.search(rb'\sht="([^"]+)"', m.group(2))
        if ht and re.search(rb'customHeight="(1|true)"', m.group(2)):
            out[int(m.group(1))] = float(ht.group(1))
    return out


def drawing_without_ours(path: Path) -> bytes | None:
    """The main sheet's drawing with driftsheet's anchors taken out."""
    pkg = Package.from_bytes(path.read_bytes())
    main = pkg.sheet_part(L.MAIN_SHEET)
    d = next((r.target for r in pkg.rels(main) if r.type == REL_DRAWING), None)
    if d is None:
        return None
    return re.sub(rb'<xdr:oneCellAnchor xmlns:xdr=.*?name="driftsheet: .*?</xdr:oneCellAnchor>', b"", pkg.get(d),
                  flags=re.S)


def owned_cells(path: Path) -> set[tuple[int, int]]:
    pkg = Package.from_bytes(path.read_bytes())
    return set(read_record(pkg, L.RESULTS.title()).claimed(L.MAIN_SHEET))


def zip_io(data: bytes) -> zipfile.ZipFile:
    return zipfile.ZipFile(io.BytesIO(data))
