"""One cell of a workbook typed over, as Excel saves it: the cell's value replaced in its sheet's
XML (text as a shared string, a number, a boolean, or nothing), its style kept, and every other
part and every other cell of the file left byte for byte as it was.

It is the tests' hand on a book (helpers.set_cell), written here from the file format, apart
from driftsheet's own writer: the openpyxl load and save it replaces rewrote every part of the
book for one cell, a quarter of a second for a results book, the largest cost of many tests."""
from __future__ import annotations

import io
import math
import re
import zipfile
from xml.etree import ElementTree as ET
from xml.sax.saxutils import escape

MAIN = "http://schemas.openxmlformats.org/spreadsheetml/2006/main"
REL = "http://schemas.openxmlformats.org/officeDocument/2006/relationships"
PKG_REL = "http://schemas.openxmlformats.org/package/2006/relationships"
SST_TYPE = "http://schemas.openxmlformats.org/officeDocument/2006/relationships/sharedStrings"
SST_CT = "application/vnd.openxmlformats-officedocument.spreadsheetml.sharedStrings+xml"
EXCEL_CELL_CHARACTERS = 32_767   # Excel's "Total number of characters that a cell can contain"
_ROW = re.compile(rb'<row\b[^>]*?\br="(\d+)"[^>]*?(?:/>|>.*?</row>)', re.S)
_CELL = re.compile(rb'<c\b([^>]*?)(?:/>|>(.*?)</c>)', re.S)
_REF = re.compile(rb'\br="([A-Z]+)(\d+)"')


def column_number(letters: str) -> int:
    n = 0
    for ch in letters:
        n = n * 26 + ord(ch) - 64
    return n


def _target(base: str, target: str) -> str:
    """A relationship's target as a part name (relative to the folder of ``base``)."""
    if target.startswith("/"):
        return target[1:]
    parts = base.split("/")[:-1]
    for seg in target.split("/"):
        if seg == "..":
            parts.pop()
        elif seg != ".":
            parts.append(seg)
    return "/".join(parts)


def _destination(parts: dict[str, bytes], name: str) -> tuple[str, str, str]:
    """(sheet name, its part, the first cell) of the workbook-scope defined name ``name``."""
    wb = ET.fromstring(parts["xl/workbook.xml"])
    text = next(d.text for d in wb.iter(f"{{{MAIN}}}definedName")
                if d.get("name") == name and d.get("localSheetId") is None)
    sheet, _, ref = text.rpartition("!")
    if sheet.startswith("'"):
        sheet = sheet[1:-1].replace("''", "'")
    cell = ref.replace("$", "").split(":")[0]
    rid = next(s.get(f"{{{REL}}}id") for s in wb.iter(f"{{{MAIN}}}sheet") if s.get("name") == sheet)
    rels = ET.fromstring(parts["xl/_rels/workbook.xml.rels"])
    target = next(r.get("Target") for r in rels if r.get("Id") == rid)
    return sheet, _target("xl/workbook.xml", target), cell


def _shared_string(parts: dict[str, bytes], text: str) -> int:
    """The index of ``text`` appended to the book's shared strings (the part made if it has none)."""
    si = f'<si><t xml:space="preserve">{escape(text)}</t></si>'.encode()
    rels_name = "xl/_rels/workbook.xml.rels"
    rels = parts[rels_name]
    m = re.search(rb'<Relationship\b[^>]*Type="' + re.escape(SST_TYPE.encode()) + rb'"[^>]*>', rels)
    if m is None:
        part = "xl/sharedStrings.xml"
        parts[part] = (f'<?xml version="1.0" encoding="UTF-8" standalone="yes"?>\n<sst xmlns="{MAIN}" count="1" '
                       f'uniqueCount="1">').encode() + si + b"</sst>"
        ids = {int(i) for i in re.findall(rb'Id="rId(\d+)"', rels)}
        new = (f'<Relationship Id="rId{max(ids, default=0) + 1}" Type="{SST_TYPE}" '
               f'Target="sharedStrings.xml"/>').encode()
        parts[rels_name] = rels.replace(b"</Relationships>", new + b"</Relationships>")
        ct = parts["[Content_Types].xml"]
        parts["[Content_Types].xml"] = ct.replace(
            b"</Types>", f'<Override PartName="/{part}" ContentType="{SST_CT}"/>'.encode() + b"</Types>")
        return 0
    part = _target("xl/workbook.xml", re.search(rb'Target="([^"]+)"', m.group(0)).group(1).decode())
    xml = parts[part]
    index = len(ET.fromstring(xml).findall(f"{{{MAIN}}}si"))
    if xml.rstrip().endswith(b"/>"):       # <sst .../>: no strings yet
        xml = re.sub(rb"/>\s*$", b">" + si + b"</sst>", xml.rstrip())
    else:
        xml = xml.replace(b"</sst>", si + b"</sst>")
    xml = re.sub(rb'(<sst\b[^>]*?\buniqueCount=")(\d+)"', lambda g: g.group(1) + str(int(g.group(2)) + 1).encode()
                 + b'"', xml, count=1)
    xml = re.sub(rb'(<sst\b[^>]*?\bcount=")(\d+)"', lambda g: g.group(1) + str(int(g.group(2)) + 1).encode() + b'"',
                 xml, count=1)
    parts[part] = xml
    return index


def _cell_xml(ref: str, style: bytes | None, value, parts: dict[str, bytes]) -> bytes:
    s = b' s="' + style + b'"' if style is not None else b""
    r = ref.encode()
    if value is None:
        return b'<c r="' + r + b'"' + s + b"/>"
    if isinstance(value, bool):
        return b'<c r="' + r + b'"' + s + b' t="b"><v>' + (b"1" if value else b"0") + b"</v></c>"
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise ValueError(f"a cell holds no {value!r}")
        text = repr(value) if isinstance(value, float) else str(int(value))
        return b'<c r="' + r + b'"' + s + b"><v>" + text.encode() + b"</v></c>"
    if isinstance(value, str):   # a cell holds at most Excel's 32,767 characters (as openpyxl keeps too)
        value = value[:EXCEL_CELL_CHARACTERS]
        return b'<c r="' + r + b'"' + s + b' t="s"><v>' + str(_shared_string(parts, value)).encode() + b"</v></c>"
    raise TypeError(f"set_cell types text, numbers, booleans or nothing, not {type(value).__name__}")


def _widen_spans(row_open: bytes, col: int) -> bytes:
    """A row's spans="a:b" (an optional hint of its first and last column) widened to ``col``."""
    m = re.search(rb'\bspans="(\d+):(\d+)"', row_open)
    if not m:
        return row_open
    lo, hi = min(int(m.group(1)), col), max(int(m.group(2)), col)
    return row_open[:m.start()] + f'spans="{lo}:{hi}"'.encode() + row_open[m.end():]


def set_cell_value(data: bytes, name: str, value) -> tuple[bytes, str]:
    """The workbook ``data`` with ``value`` typed into the first cell of the defined name
    ``name``, as Excel would save it; and that cell's address."""
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        infos = z.infolist()
        parts = {i.filename: z.read(i) for i in infos}
    _, part, ref = _destination(parts, name)
    m = re.fullmatch(r"([A-Z]+)(\d+)", ref)
    col, row = column_number(m.group(1)), int(m.group(2))
    xml = parts[part]
    if re.search(rb"<\w+:sheetData\b", xml):
        raise ValueError(f"{part}: a prefixed SpreadsheetML sheet, which this edit does not write")
    data_start = xml.index(b"<sheetData")
    if xml[data_start:].startswith(b"<sheetData/>"):
        xml = xml[:data_start] + b"<sheetData></sheetData>" + xml[data_start + len(b"<sheetData/>"):]
    head_end = xml.index(b">", data_start) + 1
    data_end = xml.index(b"</sheetData>", head_end)
    body = xml[head_end:data_end]
    rows = list(_ROW.finditer(body))
    at = next((r for r in rows if int(r.group(1)) == row), None)
    if at is None:                              # a new row, in its place among the others
        after = next((r for r in rows if int(r.group(1)) > row), None)
        pos = after.start() if after else len(body)
        new_row = f'<row r="{row}">'.encode() + _cell_xml(ref, None, value, parts) + b"</row>"
        body = body[:pos] + new_row + body[pos:]
    else:
        text = at.group(0)
        open_end = text.index(b">") + 1
        self_closing = text[open_end - 2:open_end] == b"/>"
        row_open = text[:open_end - 2] + b">" if self_closing else text[:open_end]
        inner = b"" if self_closing else text[open_end:-len(b"</row>")]
        cells = list(_CELL.finditer(inner))
        old = None
        for c in cells:
            cm = _REF.search(c.group(1))
            if cm is None:
                raise ValueError(f"{part}: a cell without its reference in row {row}")
            if column_number(cm.group(1).decode()) == col:
                old = c
        style = None
        if old is not None:
            sm = re.search(rb'\bs="(\d+)"', old.group(1))
            style = sm.group(1) if sm else None
            new_cell = _cell_xml(ref, style, value, parts)
            inner = inner[:old.start()] + new_cell + inner[old.end():]
        else:
            after = next((c for c in cells if column_number(_REF.search(c.group(1)).group(1).decode()) > col), None)
            sm = re.search(rb'\bs="(\d+)"', row_open) if b'customFormat="1"' in row_open else None
            new_cell = _cell_xml(ref, sm.group(1) if sm else None, value, parts)
            pos = after.start() if after else len(inner)
            inner = inner[:pos] + new_cell + inner[pos:]
        row_open = _widen_spans(row_open, col)
        body = body[:at.start()] + row_open + inner + b"</row>" + body[at.end():]
    xml = xml[:head_end] + body + xml[data_end:]
    dim = re.search(rb'<dimension ref="([A-Z]+)(\d+)(?::([A-Z]+)(\d+))?"', xml)
    if dim:
        c0, r0 = column_number(dim.group(1).decode()), int(dim.group(2))
        c1, r1 = (column_number(dim.group(3).decode()), int(dim.group(4))) if dim.group(3) else (c0, r0)
        if not (c0 <= col <= c1 and r0 <= row <= r1):
            lo_c, lo_r, hi_c, hi_r = min(c0, col), min(r0, row), max(c1, col), max(r1, row)
            xml = xml[:dim.start()] + f'<dimension ref="{letters(lo_c)}{lo_r}:{letters(hi_c)}{hi_r}"'.encode() + \
                xml[dim.end():]
    parts[part] = xml
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        names = {i.filename for i in infos}
        for i in infos:
            z.writestr(i, parts[i.filename], compress_type=i.compress_type)
        for extra in parts.keys() - names:      # a shared-strings part made for the text
            z.writestr(extra, parts[extra])
    return out.getvalue(), ref


def letters(col: int) -> str:
    out = ""
    while col:
        col, r = divmod(col - 1, 26)
        out = chr(65 + r) + out
    return out
