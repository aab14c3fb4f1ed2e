"""A workbook as an OPC package: its parts, content types, relationships, sheet list and
defined names, edited in place.

Every part is kept as it came (its bytes, time stamp and attributes) unless the caller
changes it, and the workbook-level parts (``[Content_Types].xml``, the relationships,
``xl/workbook.xml``) are edited element by element, so the entries the caller does not
change keep their exact text.
"""
from __future__ import annotations

import posixpath
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from .ooxml import FIXED_DATE, Body, Part, read_parts, write_zip
from .xmltext import NS, attrs, element_span, esc, found, parse, spanned, unesc

CT_PART = "[Content_Types].xml"
REL = "http://schemas.openxmlformats.org/officeDocument/2006/relationships"
REL_WORKSHEET = f"{REL}/worksheet"
REL_DRAWING = f"{REL}/drawing"
REL_CHART = f"{REL}/chart"
REL_IMAGE = f"{REL}/image"
REL_OFFICE_DOCUMENT = f"{REL}/officeDocument"
REL_CALC_CHAIN = f"{REL}/calcChain"
CT = {
    "worksheet": "application/vnd.openxmlformats-officedocument.spreadsheetml.worksheet+xml",
    "drawing": "application/vnd.openxmlformats-officedocument.drawing+xml",
    "chart": "application/vnd.openxmlformats-officedocument.drawingml.chart+xml",
    "styles": "application/vnd.openxmlformats-officedocument.spreadsheetml.styles+xml",
    "workbook": "application/vnd.openxmlformats-officedocument.spreadsheetml.sheet.main+xml",
    "workbook_macro": "application/vnd.ms-excel.sheet.macroEnabled.main+xml",
    "theme": "application/vnd.openxmlformats-officedocument.theme+xml",
    "core": "application/vnd.openxmlformats-package.core-properties+xml",
    "app": "application/vnd.openxmlformats-officedocument.extended-properties+xml",
    "png": "image/png",
    "rels": "application/vnd.openxmlformats-package.relationships+xml",
    "xml": "application/xml",
    "vml": "application/vnd.openxmlformats-officedocument.vmlDrawing",
    "bin": "application/vnd.ms-office.vbaProject",
}


@dataclass(frozen=True)
class Rel:
    """A relationship: its Id, type, and the part it points to (or an external target)."""

    id: str
    type: str
    target: str
    external: bool = False


@dataclass(frozen=True)
class SheetEntry:
    name: str
    sheet_id: int
    rid: str
    part: str | None
    state: str = "visible"


@dataclass(frozen=True)
class DefinedName:
    """A workbook defined name: its name, the sheet index it is local to (None: the whole
    workbook), its formula text (unescaped) and whether it is hidden."""

    name: str
    local_sheet_id: int | None
    text: str
    hidden: bool = False

    def xml(self) -> str:
        return (f"<definedName{attrs(name=self.name, localSheetId=self.local_sheet_id, hidden='1' if self.hidden else None)}>"
                f"{esc(self.text, quote=False)}</definedName>")


def rels_part(part: str) -> str:
    """'xl/workbook.xml' -> 'xl/_rels/workbook.xml.rels'; '' (the package) -> '_rels/.rels'."""
    folder, name = posixpath.split(part)
    return posixpath.join(folder, "_rels", f"{name}.rels")


def relative(source: str, target: str) -> str:
    """The relationship Target of part ``target`` seen from part ``source``."""
    return posixpath.relpath(target, posixpath.dirname(source) or ".")


class Package:
    """The parts of a package, in order; edits keep the order and every untouched part."""

    def __init__(self, parts: Iterable[Part]):
        self.parts: dict[str, Part] = {p.name: p for p in parts}
        self.changed: set[str] = set()
        self._trees: dict[object, tuple[bytes, Any]] = {}   # a part name, or ("names", part)

    def tree(self, name: str) -> Any:
        """The parsed XML of part ``name``, parsed once while its bytes stay the same."""
        data = self.xml(name)
        cached = self._trees.get(name)
        if cached is not None and cached[0] is data:
            return cached[1]
        root = parse(data)
        self._trees[name] = (data, root)
        return root

    @classmethod
    def from_bytes(cls, data: bytes) -> "Package":
        return cls(read_parts(data))

    # ------------------------------------------------------------------ parts
    def __contains__(self, name: str) -> bool:
        return name in self.parts

    def get(self, name: str) -> bytes | None:
        p = self.parts.get(name)
        if p is None:
            return None
        if not isinstance(p.body, (bytes, bytearray)):
            p.body = b"".join(p.body)
        return p.body

    def xml(self, name: str) -> bytes:
        """The bytes of the part ``name``, which must be there (KeyError where it is not)."""
        data = self.get(name)
        if data is None:
            raise KeyError(f"the package has no part {name}")
        return data

    def set(self, name: str, body: Body, content_type: str | None = None) -> None:
        """Add or replace the part ``name`` (a stream of chunks is fine for big sheets)."""
        if name in self.parts:
            p = self.parts[name]
            p.body = body
        else:
            self.parts[name] = Part(name, body, FIXED_DATE)
        self.changed.add(name)
        if content_type:
            self.set_override(name, content_type)

    def delete(self, name: str) -> None:
        if name in self.parts:
            del self.parts[name]
            self.changed.add(name)
            self.remove_override(name)
            rels = rels_part(name)
            if rels in self.parts:
                del self.parts[rels]
                self.changed.add(rels)

    def unused_name(self, pattern: str) -> str:
        """The first part name 'xl/charts/chart{}.xml' -> chart1, chart2 ... not yet in use."""
        taken = {n.lower() for n in self.parts}
        i = 1
        while pattern.format(i).lower() in taken:
            i += 1
        return pattern.format(i)

    def write(self, f) -> None:
        write_zip(self.parts.values(), f)

    # ------------------------------------------------------------------ content types
    def _ct(self) -> bytes:
        return self.get(CT_PART) or b""

    def content_type(self, name: str) -> str | None:
        root = self.tree(CT_PART)
        for o in root.findall("ct:Override", NS):
            if o.get("PartName", "").lstrip("/").lower() == name.lower():
                return o.get("ContentType")
        ext = name.rsplit(".", 1)[-1].lower()
        for d in root.findall("ct:Default", NS):
            if d.get("Extension", "").lower() == ext:
                return d.get("ContentType")
        return None

    def set_override(self, name: str, content_type: str) -> None:
        ct = self._ct()
        pat = re.compile(rb'<Override\b[^>]*PartName="/?' + re.escape(name.encode()) + rb'"[^>]*/>', re.I)
        new = f'<Override PartName="/{esc(name)}" ContentType="{esc(content_type)}"/>'.encode()
        m = pat.search(ct)
        if m:
            if m.group(0) == new or f'ContentType="{content_type}"'.encode() in m.group(0):
                return
            ct = ct[:m.start()] + new + ct[m.end():]
        else:
            end = ct.rindex(b"</Types>")
            ct = ct[:end] + new + ct[end:]
        self.set(CT_PART, ct)

    def remove_override(self, name: str) -> None:
        ct = self._ct()
        if not ct:
            return
        pat = re.compile(rb'<Override\b[^>]*PartName="/?' + re.escape(name.encode()) + rb'"[^>]*/>', re.I)
        new = pat.sub(b"", ct)
        if new != ct:
            self.set(CT_PART, new)

    def ensure_default(self, ext: str, content_type: str) -> None:
        ct = self._ct()
        if re.search(rb'<Default\b[^>]*Extension="' + re.escape(ext.encode()) + rb'"', ct, re.I):
            return
        start = found(re.search(rb"<Types\b[^>]*>", ct), "<Types>").end()
        self.set(CT_PART, ct[:start] + f'<Default Extension="{ext}" ContentType="{content_type}"/>'.encode()
                 + ct[start:])

    # ------------------------------------------------------------------ relationships
    def rels(self, part: str) -> list[Rel]:
        data = self.get(rels_part(part))
        if not data:
            return []
        out = []
        for r in self.tree(rels_part(part)).findall("rel:Relationship", NS):
            target, external = r.get("Target", ""), r.get("TargetMode") == "External"
            if not external:
                target = target.lstrip("/") if target.startswith("/") else posixpath.normpath(
                    posixpath.join(posixpath.dirname(part), target))
            out.append(Rel(r.get("Id"), r.get("Type"), target, external))
        return out

    def add_rel(self, part: str, rel_type: str, target: str) -> str:
        """A new relationship from ``part`` to ``target``; returns its Id."""
        name = rels_part(part)
        data = self.get(name) or (b'<?xml version="1.0" encoding="UTF-8" standalone="yes"?>\n<Relationships '
                                  b'xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
                                  b'</Relationships>')
        taken = {r.id for r in self.rels(part)} if name in self.parts else set()
        i = 1
        while f"rId{i}" in taken:
            i += 1
        rid = f"rId{i}"
        end = data.rindex(b"</Relationships>") if b"</Relationships>" in data else None
        if end is None:  # <Relationships .../>
            data = re.sub(rb"<Relationships([^>]*)/>", rb"<Relationships\1></Relationships>", data)
            end = data.rindex(b"</Relationships>")
        el = f'<Relationship Id="{rid}" Type="{esc(rel_type)}" Target="{esc(relative(part, target))}"/>'.encode()
        self.set(name, data[:end] + el + data[end:], None)
        return rid

    def remove_rel(self, part: str, rid: str) -> None:
        name = rels_part(part)
        data = self.get(name)
        if not data:
            return
        new = re.sub(rb'<Relationship\b[^>]*\bId="' + re.escape(rid.encode()) + rb'"[^>]*/>', b"", data)
        if new != data:
            self.set(name, new)

    def rel_by_id(self, part: str, rid: str) -> Rel | None:
        return next((r for r in self.rels(part) if r.id == rid), None)

    # ------------------------------------------------------------------ workbook
    @property
    def workbook_part(self) -> str:
        for r in self.rels(""):
            if r.type == REL_OFFICE_DOCUMENT:
                return r.target
        return "xl/workbook.xml"

    def _r_prefix(self, xml: bytes) -> str:
        """The prefix the root element binds to the relationships namespace ('' if none)."""
        root = found(re.search(rb"<(?!\?)[^>]*>", xml), "root element").group(0)
        m = re.search(rb'xmlns:([\w.-]+)="' + re.escape(NS["r"].encode()) + rb'"', root)
        return m.group(1).decode() if m else ""

    def sheets(self) -> list[SheetEntry]:
        wb = self.workbook_part
        root = self.tree(wb)
        rels = {r.id: r for r in self.rels(wb)}
        out = []
        for s in root.findall("m:sheets/m:sheet", NS):
            rid = s.get(f"{{{NS['r']}}}id")
            rel = rels.get(rid)
            out.append(SheetEntry(s.get("name"), int(s.get("sheetId")), rid,
                                  rel.target if rel and not rel.external else None, s.get("state") or "visible"))
        return out

    def sheet_part(self, name: str) -> str | None:
        return next((s.part for s in self.sheets() if s.name == name), None)

    def add_sheet(self, name: str, part: str, state: str | None = None) -> SheetEntry:
        """Append a sheet called ``name`` whose worksheet part is ``part`` (already set)."""
        wb = self.workbook_part
        rid = self.add_rel(wb, REL_WORKSHEET, part)
        xml = self.xml(wb)
        sid = max([s.sheet_id for s in self.sheets()] + [0]) + 1
        rp = self._r_prefix(xml)
        rattr = f'{rp}:id="{rid}"' if rp else f'xmlns:r="{NS["r"]}" r:id="{rid}"'
        prefix = _main_prefix(xml)
        el = f'<{prefix}sheet name="{esc(name)}" sheetId="{sid}"{attrs(state=state)} {rattr}/>'.encode()
        span = spanned(element_span(xml, "sheets"), "<sheets>")
        body = xml[span[0]:span[1]]
        if body.endswith(b"/>"):
            body = body[:-2] + b">" + el + f"</{prefix}sheets>".encode()
        else:
            close = body.rindex(b"</")
            body = body[:close] + el + body[close:]
        self.set(wb, xml[:span[0]] + body + xml[span[1]:])
        return SheetEntry(name, sid, rid, part, state or "visible")

    def set_sheet_state(self, name: str, state: str | None) -> None:
        wb = self.workbook_part
        xml = self.xml(wb)
        m = re.search(rb'<(?:[\w.-]+:)?sheet\b[^>]*\bname="' + re.escape(esc(name).encode()) + rb'"[^>]*/>', xml)
        if not m:
            return
        el = re.sub(rb'\sstate="[^"]*"', b"", m.group(0))
        if state and state != "visible":
            el = re.sub(rb'(\bname="[^"]*")', lambda x: x.group(1) + f' state="{state}"'.encode(), el, count=1)
        if el != m.group(0):
            self.set(wb, xml[:m.start()] + el + xml[m.end():])

    # ------------------------------------------------------------------ what Excel recalculates and shows
    def drop_calc_chain(self) -> None:
        """Remove the calculation chain, its relationship and its override: Excel rebuilds
        it, but repairs a book whose chain lists a cell that no longer holds a formula."""
        wb = self.workbook_part
        for r in self.rels(wb):
            if r.type == REL_CALC_CHAIN:
                self.remove_rel(wb, r.id)
                self.delete(r.target)

    def recalculate_on_load(self) -> None:
        """``<calcPr fullCalcOnLoad="1">``: the user's formulas that read the cells written
        are recalculated when the book opens, instead of showing stale values."""
        wb = self.workbook_part
        xml = self.xml(wb)
        m = re.search(rb"<((?:[\w.-]+:)?)calcPr\b([^>]*?)(/?)>", xml)
        if m:
            if re.search(rb'\bfullCalcOnLoad="(1|true)"', m.group(2)):
                return
            rest = re.sub(rb'\sfullCalcOnLoad="[^"]*"', b"", m.group(2))
            el = b"<" + m.group(1) + b"calcPr" + rest + b' fullCalcOnLoad="1"' + m.group(3) + b">"
            self.set(wb, xml[:m.start()] + el + xml[m.end():])
            return
        prefix = _main_prefix(xml)
        at = None
        for before in ("oleSize", "customWorkbookViews", "pivotCaches", "smartTagPr", "smartTagTypes",
                       "webPublishing", "fileRecoveryPr", "webPublishObjects", "extLst"):
            m = re.search(rb"<(?:[\w.-]+:)?" + before.encode() + rb"[\s/>]", xml)
            if m:
                at = m.start()
                break
        at = xml.rindex(b"</") if at is None else at
        self.set(wb, xml[:at] + f'<{prefix}calcPr fullCalcOnLoad="1"/>'.encode() + xml[at:])

    def show_visible_sheets(self) -> None:
        """Every workbook view's ``activeTab`` and ``firstSheet`` on a visible sheet: Excel
        shows a hidden sheet that is the active tab."""
        wb = self.workbook_part
        xml = self.xml(wb)
        states = [s.state for s in self.sheets()]
        visible = [i for i, st in enumerate(states) if st == "visible"]
        if not visible:
            return

        def fix(m: re.Match) -> bytes:
            el = m.group(0)
            for attr in (b"activeTab", b"firstSheet"):
                a = re.search(rb"\b" + attr + rb'="(\d+)"', el)
                if a and (int(a.group(1)) >= len(states) or states[int(a.group(1))] != "visible"):
                    el = el[:a.start(1)] + str(visible[0]).encode() + el[a.end(1):]
            return el
        new = re.sub(rb"<(?:[\w.-]+:)?workbookView\b[^>]*>", fix, xml)
        if new != xml:
            self.set(wb, new)

    def defined_names(self) -> list[DefinedName]:
        """The workbook's defined names, read once while its bytes stay the same."""
        xml = self.xml(self.workbook_part)
        cached = self._trees.get(("names", self.workbook_part))
        if cached is None or cached[0] is not xml:
            cached = self._trees[("names", self.workbook_part)] = (xml, [d for d, _raw in _names(xml)])
        return list(cached[1])

    def set_defined_names(self, new: dict[tuple[str, int | None], DefinedName | None]) -> None:
        """Replace, add (where the value is a name) or remove (where it is None) the defined
        names keyed by (name, localSheetId), comparing names without regard to case; every
        other name keeps its exact text."""
        wb = self.workbook_part
        xml = self.xml(wb)
        todo = {(k[0].lower(), k[1]): v for k, v in new.items()}
        span = element_span(xml, "definedNames")
        kept: list[bytes] = []
        if span:
            for d, raw in _names(xml):
                key = (d.name.lower(), d.local_sheet_id)
                if key in todo:
                    v = todo.pop(key)
                    if v is not None:
                        kept.append(v.xml().encode() if v != d else raw)
                else:
                    kept.append(raw)
        kept += [v.xml().encode() for v in todo.values() if v is not None]
        prefix = _main_prefix(xml)
        block = (f"<{prefix}definedNames>".encode() + b"".join(kept) + f"</{prefix}definedNames>".encode()
                 if kept else b"")
        if span:
            out = xml[:span[0]] + block + xml[span[1]:]
        else:
            at = None
            for after in ("externalReferences", "functionGroups", "sheets"):
                sp = element_span(xml, after)
                if sp:
                    at = sp[1]
                    break
            out = xml[:at] + block + xml[at:]
        if out != xml:
            self.set(wb, out)


_NAME = re.compile(rb"<(?:[\w.-]+:)?definedName\b([^>]*)>(.*?)</(?:[\w.-]+:)?definedName>", re.S)
_ATTR = re.compile(rb'([\w:.-]+)="([^"]*)"')


def _names(xml: bytes) -> list[tuple[DefinedName, bytes]]:
    span = element_span(xml, "definedNames")
    if not span:
        return []
    out = []
    for m in _NAME.finditer(xml, span[0], span[1]):
        a = {k.decode(): unesc(v.decode()) for k, v in _ATTR.findall(m.group(1))}
        lid = a.get("localSheetId")
        out.append((DefinedName(a.get("name", ""), int(lid) if lid is not None else None,
                                unesc(m.group(2).decode("utf-8")), a.get("hidden") in ("1", "true")), m.group(0)))
    return out


def _main_prefix(xml: bytes) -> str:
    m = re.search(rb"<([\w.-]+:)?workbook\b", xml)
    return m.group(1).decode() if m and m.group(1) else ""


#: Office's default theme, the very text openpyxl writes (openpyxl, MIT licence), kept beside
#: this module so that a new book needs no openpyxl import; a test checks it is still the same.
THEME = Path(__file__).with_name("theme1.xml")


def new_package(creator: str, stylesheet: bytes) -> Package:
    """An empty workbook package (no sheets yet) made by ``creator`` (its core and app
    properties), its styles ``stylesheet``, with fixed time stamps so that what is built from
    it is byte-reproducible."""
    theme = THEME.read_bytes()

    decl = '<?xml version="1.0" encoding="UTF-8" standalone="yes"?>\n'
    ct = (decl + '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
          f'<Default Extension="rels" ContentType="{CT["rels"]}"/><Default Extension="xml" ContentType="{CT["xml"]}"/>'
          f'<Override PartName="/xl/workbook.xml" ContentType="{CT["workbook"]}"/>'
          f'<Override PartName="/xl/styles.xml" ContentType="{CT["styles"]}"/>'
          f'<Override PartName="/xl/theme/theme1.xml" ContentType="{CT["theme"]}"/>'
          f'<Override PartName="/docProps/core.xml" ContentType="{CT["core"]}"/>'
          f'<Override PartName="/docProps/app.xml" ContentType="{CT["app"]}"/></Types>')
    root_rels = (decl + '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
                 f'<Relationship Id="rId1" Type="{REL_OFFICE_DOCUMENT}" Target="xl/workbook.xml"/>'
                 '<Relationship Id="rId2" Type="http://schemas.openxmlformats.org/package/2006/relationships/metadata/'
                 'core-properties" Target="docProps/core.xml"/>'
                 f'<Relationship Id="rId3" Type="{REL}/extended-properties" Target="docProps/app.xml"/>'
                 '</Relationships>')
    core = (decl + '<cp:coreProperties xmlns:cp="http://schemas.openxmlformats.org/package/2006/metadata/core-properties" '
            'xmlns:dc="http://purl.org/dc/elements/1.1/" xmlns:dcterms="http://purl.org/dc/terms/" '
            'xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">'
            f'<dc:creator>{esc(creator)}</dc:creator>'
            '<dcterms:created xsi:type="dcterms:W3CDTF">2026-01-01T00:00:00Z</dcterms:created>'
            '<dcterms:modified xsi:type="dcterms:W3CDTF">2026-01-01T00:00:00Z</dcterms:modified></cp:coreProperties>')
    app = (decl + '<Properties xmlns="http://schemas.openxmlformats.org/officeDocument/2006/extended-properties">'
           f'<Application>{esc(creator)}</Application></Properties>')
    wb = (decl + f'<workbook xmlns="{NS["m"]}" xmlns:r="{NS["r"]}"><workbookPr/><bookViews>'
          '<workbookView activeTab="0"/></bookViews><sheets/><calcPr calcId="191029"/></workbook>')
    wb_rels = (decl + '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
               f'<Relationship Id="rId1" Type="{REL}/styles" Target="styles.xml"/>'
               f'<Relationship Id="rId2" Type="{REL}/theme" Target="theme/theme1.xml"/></Relationships>')
    parts = [Part(CT_PART, ct.encode()), Part("_rels/.rels", root_rels.encode()),
             Part("docProps/core.xml", core.encode()), Part("docProps/app.xml", app.encode()),
             Part("xl/workbook.xml", wb.encode()), Part("xl/_rels/workbook.xml.rels", wb_rels.encode()),
             Part("xl/styles.xml", stylesheet), Part("xl/theme/theme1.xml", theme)]
    return Package(parts)
