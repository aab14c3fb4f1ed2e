"""Small pieces of XML text, written and read without a DOM.

The parts of a user's workbook are edited at the level of their text, so that every byte
the writer does not change stays as it was: these helpers escape what it writes, find
elements in what it reads, and compare elements whatever their prefixes or attribute order.
"""
from __future__ import annotations

import math
import re
from collections.abc import Iterator
from typing import Any
from xml.etree import ElementTree as ET

from defusedxml import ElementTree as DET

XML_DECL = b'<?xml version="1.0" encoding="UTF-8" standalone="yes"?>\n'
NS = {"m": "http://schemas.openxmlformats.org/spreadsheetml/2006/main",
      "r": "http://schemas.openxmlformats.org/officeDocument/2006/relationships",
      "rel": "http://schemas.openxmlformats.org/package/2006/relationships",
      "ct": "http://schemas.openxmlformats.org/package/2006/content-types",
      "a": "http://schemas.openxmlformats.org/drawingml/2006/main",
      "c": "http://schemas.openxmlformats.org/drawingml/2006/chart",
      "xdr": "http://schemas.openxmlformats.org/drawingml/2006/spreadsheetDrawing"}
# characters XML 1.0 cannot carry at all
_ILLEGAL = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


def found(m: re.Match[bytes] | None, what: str) -> re.Match[bytes]:
    """``m``, a search for an element the part must hold; a ValueError naming ``what`` where
    the part has none (a part that is not what it says)."""
    if m is None:
        raise ValueError(f"the part has no {what}")
    return m


def spanned(span: tuple[int, int] | None, what: str) -> tuple[int, int]:
    """``span``, an element's span (:func:`element_span`) the part must hold; a ValueError
    naming ``what`` where it has none."""
    if span is None:
        raise ValueError(f"the part has no {what}")
    return span


def esc(text: str, quote: bool = True) -> str:
    """``text`` escaped for element content or a double-quoted attribute; characters XML
    cannot hold are dropped."""
    t = _ILLEGAL.sub("", str(text)).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return t.replace('"', "&quot;") if quote else t


_NAMED = {"quot": '"', "apos": "'", "lt": "<", "gt": ">", "amp": "&"}
_ENTITY = re.compile(r"&(#[0-9]+|#x[0-9a-fA-F]+|quot|apos|lt|gt|amp);")


def _entity(m: re.Match) -> str:
    e = m.group(1)
    if e.startswith("#x"):
        return chr(int(e[2:], 16))
    if e.startswith("#"):
        return chr(int(e[1:]))
    return _NAMED[e]


def unesc(text: str) -> str:
    """XML text with its entity and character references read (in one pass: "&amp;lt;" is
    "&lt;"): the five named entities and numeric ones such as openpyxl's "&#177;"."""
    return _ENTITY.sub(_entity, text)


def num(x: float | int, digits: int | None = None) -> str:
    """A number as a cell's ``<v>`` holds it: whole numbers as such, others exactly (the
    shortest text that reads back to the same float) or to ``digits`` significant digits.
    A number that is not finite is a bug upstream and raises ValueError: no sheet ever
    gets 'inf' or 'nan'."""
    if isinstance(x, bool):
        return "1" if x else "0"
    if isinstance(x, int):
        return str(x)
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"refusing to write the non-finite number {x!r} into a sheet")
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return f"{x:.{digits}g}" if digits else repr(x)


def attrs(**kw) -> str:
    """' a="1" b="x"' from keyword arguments (None left out; a trailing _ is dropped)."""
    return "".join(f' {k.rstrip("_").replace("__", ":")}="{esc(v)}"' for k, v in kw.items() if v is not None)


_UTF8_DECL = re.compile(rb"""<\?xml[^>]*?encoding\s*=\s*["'](?:utf-8|us-ascii|ascii)["']""", re.I)


def _no_doctype(data: bytes | str) -> bool:
    """Does ``data`` certainly hold no document type declaration? Without one an XML document
    can declare no entity and refer to nothing outside itself, which is all that defusedxml
    refuses, so expat's C parser (about twice as fast as defusedxml's Python one, the largest
    cost of reading a book) reads it to the same tree. Certain only for text, or bytes in
    UTF-8 or ASCII (declared so, or with no encoding declared and no BOM but UTF-8's),
    where "<!DOCTYPE" would be those very bytes."""
    if isinstance(data, str):
        return "<!DOCTYPE" not in data
    if not data.startswith((b"<", b"\xef\xbb\xbf<")):
        return False
    body = data[3:] if data[:1] == b"\xef" else data
    if b"\x00" in body[:4]:         # "<\0?\0": UTF-16 without a BOM, as expat detects it
        return False
    if body.startswith(b"<?xml") and b"encoding" in body[:body.find(b"?>")] and not _UTF8_DECL.match(body):
        return False
    return b"<!DOCTYPE" not in data


def parse(data: bytes | str) -> ET.Element:
    """A part parsed safely (no entities, no DTDs): by expat's C parser where it can hold no
    DTD (:func:`_no_doctype`), else by defusedxml, which refuses one that declares entities."""
    return ET.fromstring(data) if _no_doctype(data) else DET.fromstring(data)


def first_inside(data: bytes, name: str, inside: str) -> ET.Element | None:
    """The first element of local name ``name`` inside one of local name ``inside``, parsed
    safely and only as far as its end: the first row of a million-row sheet without parsing
    the million (None where there is none). Read 4 KB at a time at first, doubling, where
    expat's C parser may read it (:func:`_no_doctype`): a sheet's first row ends within its
    first two kilobytes, and parsing 16 KB to find it was most of the cost of asking which
    sheets are driftsheet's."""
    import io
    if not _no_doctype(data):
        events = DET.iterparse(io.BytesIO(data), events=("start", "end"))
    else:
        events = _pulled(data)
    within = 0
    try:
        for event, el in events:
            tag = local(el.tag)
            if tag == inside:
                within += 1 if event == "start" else -1
                if event == "end":
                    return None
            elif within and tag == name and event == "end":
                return el
    except ET.ParseError:   # cut short: a row that is not well-formed is no row a writer wrote
        return None
    return None


def _pulled(data: bytes, first: int = 4096, most: int = 1 << 16) -> Iterator[Any]:
    """(event, element) of ``data`` for "start" and "end", fed to expat's C parser in chunks
    of ``first`` bytes, doubling up to ``most``."""
    parser: ET.XMLPullParser[ET.Element] = ET.XMLPullParser(events=("start", "end"))
    pos, size = 0, first
    while pos < len(data):
        parser.feed(data[pos:pos + size])
        pos += size
        size = min(2 * size, most)
        yield from parser.read_events()
    parser.close()
    yield from parser.read_events()


def local(tag: str) -> str:
    """'{ns}name' -> 'name'."""
    return tag.rsplit("}", 1)[-1]


def signature(el: ET.Element) -> tuple:
    """An element as a comparable value: local names, attributes by local name in any
    order, children in order; whitespace-only text ignored. Two elements with the same
    signature mean the same thing whichever prefixes or attribute order they were written with."""
    text = (el.text or "").strip()
    return (local(el.tag), tuple(sorted((local(k), v) for k, v in el.attrib.items())), text,
            tuple(signature(c) for c in el))


def root_prefix(xml: bytes) -> str:
    """The prefix of the root element ('' for the default namespace), e.g. 'x:'."""
    m = re.search(rb"<(?!\?|!)([A-Za-z_][\w.-]*:)?[A-Za-z_][\w.-]*[\s>/]", xml)
    return m.group(1).decode() if m and m.group(1) else ""


def element_span(xml: bytes, name: str, start: int = 0) -> tuple[int, int] | None:
    """(start, end) byte offsets of the first element ``name`` (any prefix) from ``start``,
    self-closing or with content (not nested in itself)."""
    pat = re.compile(rb"<(?:[\w.-]+:)?" + re.escape(name.encode()) + rb"(?=[\s/>])")
    m = pat.search(xml, start)
    if not m:
        return None
    gt = xml.index(b">", m.end())
    if xml[gt - 1:gt] == b"/":
        return m.start(), gt + 1
    prefix = xml[m.start() + 1:m.end()][:-len(name)]
    close = b"</" + prefix + name.encode() + b">"
    end = xml.index(close, gt)
    return m.start(), end + len(close)
