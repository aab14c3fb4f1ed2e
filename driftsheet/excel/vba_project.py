"""Our own VBA project writer: the streams of ``xl/vbaProject.bin``.

The project is written from ``driftsheet.bas`` in this package. It holds the MS-OVBA
``dir``, ``PROJECT``, ``PROJECTwm`` and module streams inside an OLE compound file
(:mod:`driftsheet.excel.cfb`). It is *source only*: the ``_VBA_PROJECT`` stream is the 7
bytes cc 61 ff ff 00 01 00 and there is no compiled cache, so Office compiles the source
when it opens the file, as xlwings' ``quickstart_standalone.xlsm`` does. The project refers
to the xlwings add-in's project (``xlwings``), the way ``xlwings quickstart`` workbooks do,
so ``RunPython`` resolves to the add-in; none of xlwings' own VBA is copied in.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass
from importlib import resources

from . import cfb
from .ovba import compress

PROJECT_ID = "{6D0D7C4B-2D3A-4E55-9A61-3B5D2F1E7C09}"   # fixed, so the template is reproducible
CODEPAGE = 1252
SOURCE_ONLY_VBA_PROJECT = bytes.fromhex("cc61ffff000100")
DOC_WORKBOOK = "0{00020819-0000-0000-C000-000000000046}"
DOC_SHEET = "0{00020820-0000-0000-C000-000000000046}"
MACRO = "PressToRun"


@dataclass(frozen=True)
class Module:
    """A VBA module: its name, source text and kind ("standard", "class" or "document")."""

    name: str
    source: str
    kind: str = "standard"


@dataclass(frozen=True)
class ProjectReference:
    """A reference to another VBA project (an add-in), as REFERENCEPROJECT records it."""

    name: str
    libid_absolute: str
    libid_relative: str
    major: int
    minor: int


#: The xlwings add-in's project, referred to the way xlwings' own quickstart.xlsm does.
XLWINGS_REFERENCE = ProjectReference("xlwings", r"*\Cxlwings.xlam", r"*\Cxlwings.xlam", 0x68FE4C3D, 0x000C)


def bas_source() -> str:
    """driftsheet.bas as VBA stores it (CRLF line ends)."""
    text = resources.files("driftsheet.excel").joinpath("driftsheet.bas").read_text(encoding="ascii")
    return text.replace("\r\n", "\n").replace("\n", "\r\n")


def document_module(name: str, base: str) -> Module:
    attrs = [f'Attribute VB_Name = "{name}"', f'Attribute VB_Base = "{base}"',
             "Attribute VB_GlobalNameSpace = False", "Attribute VB_Creatable = False",
             "Attribute VB_PredeclaredId = True", "Attribute VB_Exposed = True",
             "Attribute VB_TemplateDerived = False", "Attribute VB_Customizable = True"]
    return Module(name, "\r\n".join(attrs) + "\r\n", "document")


# ---------------------------------------------------------------------- dir stream
def _rec(rid: int, data: bytes) -> bytes:
    return struct.pack("<HI", rid, len(data)) + data


def _mbcs(s: str) -> bytes:
    return s.encode("cp1252")


def _utf16(s: str) -> bytes:
    return s.encode("utf-16-le")


def dir_stream(modules: list[Module], references: list[ProjectReference]) -> bytes:
    """The decompressed ``dir`` stream (MS-OVBA 2.3.4.2)."""
    out = bytearray()
    out += _rec(0x0001, struct.pack("<I", 1))              # SysKind: 32-bit Windows
    out += _rec(0x0002, struct.pack("<I", 0x0409))         # LCID
    out += _rec(0x0014, struct.pack("<I", 0x0409))         # LCID invoke
    out += _rec(0x0003, struct.pack("<H", CODEPAGE))
    out += _rec(0x0004, _mbcs("VBAProject"))
    out += _rec(0x0005, b"") + _rec(0x0040, b"")            # doc string (MBCS, Unicode)
    out += _rec(0x0006, b"") + _rec(0x003D, b"")            # help file
    out += _rec(0x0007, struct.pack("<I", 0))               # help context
    out += _rec(0x0008, struct.pack("<I", 0))               # lib flags
    out += struct.pack("<HIIH", 0x0009, 4, 1, 0)            # version: Reserved=4, major, minor
    out += _rec(0x000C, b"") + _rec(0x003C, b"")            # constants
    for ref in references:
        out += _rec(0x0016, _mbcs(ref.name)) + _rec(0x003E, _utf16(ref.name))
        absolute, relative = _mbcs(ref.libid_absolute), _mbcs(ref.libid_relative)
        body = (struct.pack("<I", len(absolute)) + absolute + struct.pack("<I", len(relative)) + relative
                + struct.pack("<IH", ref.major, ref.minor))
        out += _rec(0x000E, body)
    out += _rec(0x000F, struct.pack("<H", len(modules)))
    out += _rec(0x0013, struct.pack("<H", 0xFFFF))          # project cookie
    for m in modules:
        out += _rec(0x0019, _mbcs(m.name)) + _rec(0x0047, _utf16(m.name))
        out += _rec(0x001A, _mbcs(m.name)) + _rec(0x0032, _utf16(m.name))   # stream name
        out += _rec(0x001C, b"") + _rec(0x0048, b"")        # doc string
        out += _rec(0x0031, struct.pack("<I", 0))           # source at offset 0: no cache
        out += _rec(0x001E, struct.pack("<I", 0))           # help context
        out += _rec(0x002C, struct.pack("<H", 0xFFFF))      # cookie
        out += _rec(0x0021 if m.kind == "standard" else 0x0022, b"")
        out += _rec(0x002B, b"")                            # module terminator
    out += _rec(0x0010, b"")                                # dir terminator
    return bytes(out)


# ---------------------------------------------------------------------- PROJECT stream
def _encrypt(data: bytes, project_id: str, seed: int) -> str:
    """MS-OVBA 2.4.3.2 data encryption, as hex: how CMG, DPB and GC are stored."""
    version = 2
    proj_key = sum(_mbcs(project_id)) & 0xFF
    out = bytearray([seed, seed ^ version, seed ^ proj_key])
    ub1, eb1, eb2 = proj_key, seed ^ proj_key, seed ^ version
    ignored = bytes([0] * ((seed & 6) // 2))
    for b in ignored + struct.pack("<I", len(data)) + data:
        enc = b ^ ((eb2 + ub1) & 0xFF)
        out.append(enc)
        eb2, eb1, ub1 = eb1, enc, b
    return out.hex().upper()


def project_stream(modules: list[Module], project_id: str = PROJECT_ID) -> bytes:
    """The ``PROJECT`` stream (MS-OVBA 2.3.1): module list, name and an unprotected state."""
    cmg = _encrypt(bytes(4), project_id, 0x41)      # protection state: none
    dpb = _encrypt(bytes(1), project_id, 0x43)      # password: none
    gc = _encrypt(bytes([0xFF]), project_id, 0x45)  # visibility: visible
    lines = [f'ID="{project_id}"']
    for m in modules:
        lines.append({"document": f"Document={m.name}/&H00000000", "class": f"Class={m.name}"}.get(
            m.kind, f"Module={m.name}"))
    lines += ['Name="VBAProject"', 'HelpContextID="0"', 'VersionCompatible32="393222000"',
              f'CMG="{cmg}"', f'DPB="{dpb}"', f'GC="{gc}"',
              "", "[Host Extender Info]", "&H00000001={3832D640-CF90-11CF-8E43-00A0C911005A};VBE;&H00000000",
              "", "[Workspace]"]
    lines += [f"{m.name}=0, 0, 0, 0, C" for m in modules]
    return _mbcs("\r\n".join(lines) + "\r\n")


def projectwm_stream(modules: list[Module]) -> bytes:
    out = bytearray()
    for m in modules:
        out += _mbcs(m.name) + b"\x00" + _utf16(m.name) + b"\x00\x00"
    return bytes(out + b"\x00\x00")


def vba_project_bin(modules: list[Module], references: list[ProjectReference] = (XLWINGS_REFERENCE,),
                    project_id: str = PROJECT_ID) -> bytes:
    """A source-only VBA project as an OLE compound file (the bytes of vbaProject.bin)."""
    vba = {"_VBA_PROJECT": SOURCE_ONLY_VBA_PROJECT, "dir": compress(dir_stream(modules, list(references)))}
    for m in modules:
        vba[m.name] = compress(_mbcs(m.source))
    return cfb.write({"VBA": vba, "PROJECT": project_stream(modules, project_id),
                      "PROJECTwm": projectwm_stream(modules)})


#: The template's sheets' code names (excel.xlsm.CODE_NAMES gives each its sheet): the three
#: input sheets and xlwings.conf.
TEMPLATE_SHEETS = 4


def driftsheet_modules(extra: list[Module] = ()) -> list[Module]:
    """ThisWorkbook, one document module a template sheet, and the driftsheet module."""
    return [document_module("ThisWorkbook", DOC_WORKBOOK),
            *(document_module(f"Sheet{i}", DOC_SHEET) for i in range(1, TEMPLATE_SHEETS + 1)),
            Module("driftsheet", bas_source()), *extra]
