"""Cell styles added to a workbook's ``styles.xml``.

A style is a tag (a name the caller gives a :class:`Look`: its font, fill and border) and a
number format. Its font, fill, border and number format are added to the workbook's
stylesheet only where an identical one is not there already, so the user's styles keep
their indices and a second run adds nothing. A new workbook starts from
:data:`BASE_STYLESHEET` (Excel's Normal style alone), through the same code.

Fonts are written with their children in the order the Open XML SDK validates (b, i, ...,
sz, color, name, family, scheme).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Mapping

from .xmltext import XML_DECL, element_span, esc, found, parse, root_prefix, signature, spanned

#: Excel's built-in number formats a style may name, by format code (ECMA-376 Part 1, 18.8.30).
BUILTIN_FORMATS = {"General": 0, "0": 1, "0.00": 2, "#,##0": 3, "#,##0.00": 4, "0%": 9, "0.00%": 10,
                   "0.00E+00": 11, "@": 49}
FIRST_CUSTOM_FORMAT = 164
GREY_BORDER = "A6A6A6"


@dataclass(frozen=True)
class Look:
    """A tag's font (bold, italic, size in pt, RGB colour), fill colour and border."""

    bold: bool = False
    italic: bool = False
    size: float = 11
    colour: str | None = None
    fill: str | None = None
    border: bool = False


BASE_STYLESHEET = (
    XML_DECL.decode() +
    '<styleSheet xmlns="http://schemas.openxmlformats.org/spreadsheetml/2006/main">'
    '<fonts count="1"><font><sz val="11"/><color theme="1"/><name val="Calibri"/><family val="2"/>'
    '<scheme val="minor"/></font></fonts>'
    '<fills count="2"><fill><patternFill patternType="none"/></fill><fill><patternFill patternType="gray125"/>'
    '</fill></fills>'
    '<borders count="1"><border><left/><right/><top/><bottom/><diagonal/></border></borders>'
    '<cellStyleXfs count="1"><xf numFmtId="0" fontId="0" fillId="0" borderId="0"/></cellStyleXfs>'
    '<cellXfs count="1"><xf numFmtId="0" fontId="0" fillId="0" borderId="0" xfId="0"/></cellXfs>'
    '<cellStyles count="1"><cellStyle name="Normal" xfId="0" builtinId="0"/></cellStyles>'
    '<dxfs count="0"/><tableStyles count="0" defaultTableStyle="TableStyleMedium9" '
    'defaultPivotStyle="PivotStyleLight16"/></styleSheet>').encode()


def _font(look: Look, p: str) -> str:
    parts = (f"<{p}b/>" if look.bold else "") + (f"<{p}i/>" if look.italic else "")
    colour = f'<{p}color rgb="FF{look.colour}"/>' if look.colour else f'<{p}color theme="1"/>'
    return (f"<{p}font>{parts}<{p}sz val=\"{look.size:g}\"/>{colour}<{p}name val=\"Calibri\"/>"
            f"<{p}family val=\"2\"/><{p}scheme val=\"minor\"/></{p}font>")


def _fill(look: Look, p: str) -> str:
    return (f'<{p}fill><{p}patternFill patternType="solid"><{p}fgColor rgb="FF{look.fill}"/>'
            f'<{p}bgColor indexed="64"/></{p}patternFill></{p}fill>')


def _border(p: str) -> str:
    side = lambda s: f'<{p}{s} style="thin"><{p}color rgb="FF{GREY_BORDER}"/></{p}{s}>'
    return f"<{p}border>{side('left')}{side('right')}{side('top')}{side('bottom')}<{p}diagonal/></{p}border>"


class Styles:
    """An editable ``styles.xml``: :meth:`xf` gives the cell-format index of a style (a tag
    of ``looks``), adding what is missing; :attr:`xml` is the (possibly) updated part."""

    def __init__(self, xml: bytes | None, looks: Mapping[str, Look]):
        self.looks = looks
        self.xml = xml or BASE_STYLESHEET
        self.p = root_prefix(self.xml)
        self.changed = False
        self._cache: dict[tuple[str, str, str | None], int] = {}
        self._kids: dict[str, tuple[bytes, list, list]] = {}
        self._wanted: dict[str, tuple] = {}

    # -------------------------------------------------------------- one collection
    def _children(self, name: str) -> list:
        return self._parsed(name)[0]

    def _parsed(self, name: str) -> tuple[list, list]:
        """The collection's children and their signatures, parsed again only once its bytes
        change (a run asks for a few styles hundreds of times)."""
        span = element_span(self.xml, name)
        if not span:
            return [], []
        frag = self.xml[span[0]:span[1]]
        hit = self._kids.get(name)
        if hit is None or hit[0] != frag:
            kids = list(parse(self._with_ns(frag)))
            hit = self._kids[name] = (frag, kids, [signature(k) for k in kids])
        return hit[1], hit[2]

    def _with_ns(self, fragment: bytes) -> bytes:
        """A fragment of the stylesheet made parseable on its own (the root's namespaces)."""
        decls = b" ".join(re.findall(rb'xmlns(?::[\w.-]+)?="[^"]*"', self.xml[:self.xml.index(b">", self.xml.index(
            b"styleSheet")) + 1]))
        m = found(re.match(rb"<([\w.:-]+)", fragment), "element")
        return fragment[:m.end()] + b" " + decls + fragment[m.end():]

    def _index(self, collection: str, snippet: str, before: tuple[str, ...] = ()) -> int:
        """The index of ``snippet`` in ``collection`` (fonts, fills, ...), appending it if absent."""
        want = self._wanted.get(snippet)
        if want is None:
            want = self._wanted[snippet] = signature(parse(self._with_ns(snippet.encode())))
        kids, sigs = self._parsed(collection)
        for i, sig in enumerate(sigs):
            if sig == want:
                return i
        self._append(collection, snippet, len(kids) + 1, before)
        # the collection as _parsed would find it again, without parsing it again (a run adds
        # dozens of formats to a user's hundreds: each reparse of cellXfs was most of a run's styling)
        span = spanned(element_span(self.xml, collection), collection)
        self._kids[collection] = (self.xml[span[0]:span[1]], kids + [parse(self._with_ns(snippet.encode()))],
                                  sigs + [want])
        return len(kids)

    def _append(self, collection: str, snippet: str, count: int, before: tuple[str, ...]) -> None:
        span = element_span(self.xml, collection)
        p = self.p
        if span is None:  # create the collection before the first of ``before`` that exists
            at = next((s[0] for s in (element_span(self.xml, b) for b in before) if s), None)
            if at is None:
                at = self.xml.rindex(b"</")
            block = f'<{p}{collection} count="{count}">{snippet}</{p}{collection}>'.encode()
            self.xml = self.xml[:at] + block + self.xml[at:]
        else:
            body = self.xml[span[0]:span[1]]
            if body.endswith(b"/>"):
                body = body[:-2] + f">{snippet}</{p}{collection}>".encode()
            else:
                close = body.rindex(b"</")
                body = body[:close] + snippet.encode() + body[close:]
            body = re.sub(rb'\scount="\d+"', f' count="{count}"'.encode(), body, count=1)
            if b' count="' not in body[:body.index(b">")]:
                body = re.sub(rb"^(<[\w.:-]+)", lambda m: m.group(1) + f' count="{count}"'.encode(), body)
            self.xml = self.xml[:span[0]] + body + self.xml[span[1]:]
        self.changed = True

    # -------------------------------------------------------------- number formats
    def num_fmt(self, code: str) -> int:
        if code in BUILTIN_FORMATS:
            return BUILTIN_FORMATS[code]
        kids = self._children("numFmts")
        for k in kids:
            if k.get("formatCode") == code:
                return int(k.get("numFmtId"))
        nid = max([FIRST_CUSTOM_FORMAT - 1] + [int(k.get("numFmtId")) for k in kids]) + 1
        snippet = f'<{self.p}numFmt numFmtId="{nid}" formatCode="{esc(code)}"/>'
        self._append("numFmts", snippet, len(kids) + 1, ("fonts",))
        return nid

    # -------------------------------------------------------------- cell formats
    def xf(self, tag: str, fmt: str = "General", align: str | None = None) -> int:
        """The cellXfs index of style ``tag`` with number format ``fmt``, aligned ``align``:
        None (Excel's default), "top", or "wrap" (wrapped, at the top of its row)."""
        key = (tag, fmt, align)
        if key in self._cache:
            return self._cache[key]
        look, p = self.looks[tag], self.p
        nf = self.num_fmt(fmt)
        font = self._index("fonts", _font(look, p), ("fills",))
        fill = self._index("fills", _fill(look, p), ("borders",)) if look.fill else 0
        border = self._index("borders", _border(p), ("cellStyleXfs", "cellXfs")) if look.border else 0
        a = [f'numFmtId="{nf}"', f'fontId="{font}"', f'fillId="{fill}"', f'borderId="{border}"', 'xfId="0"']
        if nf:
            a.append('applyNumberFormat="1"')
        a.append('applyFont="1"')
        if fill:
            a.append('applyFill="1"')
        if border:
            a.append('applyBorder="1"')
        if align:
            a.append('applyAlignment="1"')
            wrap = ' wrapText="1"' if align == "wrap" else ""
            xf = f'<{p}xf {" ".join(a)}><{p}alignment vertical="top"{wrap}/></{p}xf>'
        else:
            xf = f"<{p}xf {' '.join(a)}/>"
        i = self._index("cellXfs", xf, ("cellStyles", "dxfs"))
        self._cache[key] = i
        return i
