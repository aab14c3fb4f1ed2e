"""The zip layer of an .xlsx/.xlsm: the one zip writer, and finding a sheet's part.

Zip64 only where a part needs it. The OPC rule (and Excel's reader) want plain zip headers
unless a part is over 4 GiB or the package holds more than 65,535 parts, and the local and
central headers of every part must agree. Parts are written with their sizes known (even a
streamed sheet is gathered first), so :mod:`zipfile` writes a Zip64 extra only when the
numbers need one; a sheet can never approach 4 GiB (Excel stops at 1,048,576 rows).
"""
from __future__ import annotations

import io
import posixpath
import queue
import threading
import zipfile
from dataclasses import dataclass
from typing import Iterable, Iterator, Union

from defusedxml import ElementTree as DET

NS = {"m": "http://schemas.openxmlformats.org/spreadsheetml/2006/main",
      "r": "http://schemas.openxmlformats.org/officeDocument/2006/relationships",
      "rel": "http://schemas.openxmlformats.org/package/2006/relationships"}
#: The time stamp of every part driftsheet writes into a new package, so that templates
#: and samples are byte-reproducible.
FIXED_DATE = (2026, 1, 1, 0, 0, 0)
FILE_MODE = 0o644 << 16

Body = Union[bytes, Iterable[bytes]]


@dataclass
class Part:
    """One zip member: its name, its bytes (or chunks of them), time stamp and attributes."""

    name: str
    body: Body
    date_time: tuple = FIXED_DATE
    external_attr: int = FILE_MODE


#: Parts larger than this are deflated at the fastest level: a million landings' sheet
#: compresses in a second instead of four, a fifth larger; small parts at the usual level.
FAST_ABOVE = 4 * 1024 * 1024
FAST_LEVEL, USUAL_LEVEL = 1, 6


def write_zip(parts: Iterable[Part], f) -> None:
    """The one zip writer: ``parts`` deflated, in order, into the binary file ``f`` (which
    must be seekable: each part's sizes go into its local header once it is written, so no
    data descriptor and no Zip64 extra are needed). A part given as chunks is streamed, so
    a million landings are never held twice."""
    with zipfile.ZipFile(f, "w", zipfile.ZIP_DEFLATED) as z:
        for p in parts:
            zi = zipfile.ZipInfo(p.name, date_time=p.date_time)
            zi.compress_type = zipfile.ZIP_DEFLATED
            zi.external_attr = p.external_attr
            if isinstance(p.body, (bytes, bytearray)):
                z.writestr(zi, p.body, compresslevel=FAST_LEVEL if len(p.body) > FAST_ABOVE else USUAL_LEVEL)
                continue
            _level(zi, FAST_LEVEL)   # a streamed part is a big sheet
            with z.open(zi, "w") as out:
                for chunk in ahead_when_big(p.body):
                    out.write(chunk)


#: A streamed part's first bytes are made in the writing thread; only past this many does
#: a second thread make the rest ahead (:func:`ahead`). Below it the thread's start and its
#: hand-overs cost more than the overlap gains: a third of the saving of a 10,000-point run.
AHEAD_AFTER = 8 * 1024 * 1024


def ahead_when_big(chunks: Iterable[bytes], after: int | None = None) -> Iterator[bytes]:
    """``chunks`` as they come, until they pass ``after`` bytes (:data:`AHEAD_AFTER`); the
    rest through :func:`ahead`."""
    after = AHEAD_AFTER if after is None else after
    it = iter(chunks)
    size = 0
    for c in it:
        yield c
        size += len(c)
        if size > after:
            yield from ahead(it)
            return


def ahead(chunks: Iterable[bytes], depth: int = 2) -> Iterator[bytes]:
    """``chunks``, made by a second thread up to ``depth`` ahead of the one that deflates
    them: formatting (numpy) and deflating (zlib) both release the GIL, so the two cores
    share a big sheet's work. The producer's exception is raised here; leaving early (an
    interrupt, an error while writing) stops the producer at its next chunk."""
    q: queue.Queue = queue.Queue(depth)
    stop = threading.Event()

    def produce() -> None:
        try:
            for c in chunks:
                while not stop.is_set():
                    try:
                        q.put((c, None), timeout=0.1)
                        break
                    except queue.Full:
                        continue
                if stop.is_set():
                    return
            q.put((None, None))
        except BaseException as e:   # noqa: BLE001 - handed to the consumer, raised there
            q.put((None, e))

    t = threading.Thread(target=produce, name="xlsx-rows", daemon=True)
    t.start()
    try:
        while True:
            c, err = q.get()
            if err is not None:
                raise err
            if c is None:
                return
            yield c
    finally:
        stop.set()
        t.join(timeout=1.0)


def _level(zi: zipfile.ZipInfo, level: int) -> None:
    """The deflate level of a part written through ``ZipFile.open`` (Python 3.13 names the
    attribute ``compress_level``; earlier ones ``_compresslevel``)."""
    for attr in ("compress_level", "_compresslevel"):
        try:
            setattr(zi, attr, level)
        except AttributeError:
            pass


def read_parts(data: bytes) -> list[Part]:
    """Every member of the zip ``data`` as a :class:`Part`, with its own time and attributes."""
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        return [Part(i.filename, z.read(i.filename), i.date_time, i.external_attr) for i in z.infolist()]


def sheet_parts(zf: zipfile.ZipFile) -> dict[str, str]:
    """Sheet name -> zip part name (e.g. 'xl/worksheets/sheet3.xml')."""
    wb = DET.fromstring(zf.read("xl/workbook.xml"))
    rels = DET.fromstring(zf.read("xl/_rels/workbook.xml.rels"))
    target = {r.get("Id"): r.get("Target") for r in rels.findall("rel:Relationship", NS)}
    out = {}
    for s in wb.findall("m:sheets/m:sheet", NS):
        t = target.get(s.get(f"{{{NS['r']}}}id"))
        if t:
            out[s.get("name")] = t.lstrip("/") if t.startswith("/") else posixpath.normpath(posixpath.join("xl", t))
    return out
