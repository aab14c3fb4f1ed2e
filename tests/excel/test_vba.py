"""The VBA project writer, the macro-enabled template and keeping macros through runs."""
import io
import json
import os
import random
import shutil
import zipfile
from pathlib import Path

import olefile
import pytest
from oletools.olevba import VBA_Parser

from driftsheet.excel import ovba
from driftsheet.excel.cfb import write as write_cfb
from driftsheet.excel.vba_project import (DOC_SHEET, MACRO, XLWINGS_REFERENCE, Module, bas_source, dir_stream,
                                          driftsheet_modules, vba_project_bin)
from driftsheet.excel.xlsm import xlsm_template_bytes
from driftsheet.workbook import layout as L

from helpers import cli, committed_template_path, xlsm_template

TEXT = (b"Public Sub PressToRun()\r\n    RunPython \"import driftsheet.excel; driftsheet.excel.press_to_run()\"\r\n"
        b"End Sub\r\n' comment line with some repetition repetition repetition\r\n")


def text_of(n: int) -> bytes:
    return (TEXT * (n // len(TEXT) + 1))[:n]


def random_of(n: int) -> bytes:
    return random.Random(n).randbytes(n)


@pytest.mark.parametrize("n", [0, 1, 2, 3, 100, 4095, 4096, 4097, 8192, 100_000])
@pytest.mark.parametrize("kind", [text_of, random_of])
def test_compression_round_trips(n, kind):
    data = kind(n)
    packed = ovba.compress(data)
    out = ovba.decompress(packed)
    if kind is random_of and 3640 < n % 4096:
        # MS-OVBA 2.4.1.3.10: an incompressible last chunk is stored raw, which is always
        # 4096 bytes, padded with zeros. Real VBA source always compresses.
        assert out == data + b"\x00" * (4096 - n % 4096)
    else:
        assert out == data
    if kind is text_of and n > 1000:
        assert len(packed) < n / 3  # the repetitive text really compresses


def test_compression_matches_an_independent_decoder():
    from oletools.olevba import decompress_stream
    for n in (1, 4095, 4096, 4097, 100_000):
        for data in (text_of(n), random_of(n)):
            if data is not None and not (3640 < n % 4096 and data == random_of(n)):
                assert bytes(decompress_stream(bytearray(ovba.compress(data)))) == data


def test_decompress_rejects_garbage():
    with pytest.raises(ValueError):
        ovba.decompress(b"\x02abc")


def test_compound_file_reads_back_with_olefile():
    tree = {"VBA": {"dir": b"x" * 5000, "small": b"abc", "empty": b""}, "PROJECT": b"p" * 70,
            **{f"S{i}": bytes([i]) * (i * 300) for i in range(1, 20)}}
    ole = olefile.OleFileIO(io.BytesIO(write_cfb(tree)))
    assert ole.openstream("VBA/dir").read() == b"x" * 5000
    assert ole.openstream("VBA/small").read() == b"abc"
    assert ole.openstream("VBA/empty").read() == b""
    for i in range(1, 20):
        assert ole.openstream(f"S{i}").read() == bytes([i]) * (i * 300)


def test_olevba_decodes_exactly_our_bas_source():
    parser = VBA_Parser("vbaProject.bin", data=vba_project_bin(driftsheet_modules()))
    macros = {name: code for (_, _, name, code) in parser.extract_macros()}
    assert macros["driftsheet.bas"] == bas_source()
    assert bas_source().startswith('Attribute VB_Name = "driftsheet"\r\n')
    assert f"Public Sub {MACRO}()" in bas_source()
    assert 'RunPython DRIFTSHEET_COMMAND' in bas_source()
    assert set(macros) == {"ThisWorkbook.cls", "Sheet1.cls", "Sheet2.cls", "Sheet3.cls", "Sheet4.cls", "driftsheet.bas"}


def test_project_is_source_only():
    ole = olefile.OleFileIO(io.BytesIO(vba_project_bin(driftsheet_modules())))
    assert ole.openstream("VBA/_VBA_PROJECT").read() == bytes.fromhex("cc61ffff000100")
    project = ole.openstream("PROJECT").read().decode("cp1252")
    assert "Module=driftsheet" in project and "Document=ThisWorkbook/&H00000000" in project
    d = ovba.decompress(ole.openstream("VBA/dir").read())
    assert d == dir_stream(driftsheet_modules(), [XLWINGS_REFERENCE])
    assert b"xlwings" in d and b"xlwings.xlam" in d


def test_committed_xlsm_template_is_what_the_code_generates():
    assert committed_template_path(".xlsm").read_bytes() == xlsm_template_bytes()


def test_new_xlsm_has_button_vba_and_conf_sheet(tmp_path, capsys):
    book = tmp_path / "book.xlsm"
    assert cli("new", book, capsys=capsys)[0] == 0
    with zipfile.ZipFile(book) as z:
        names = z.namelist()
        assert "xl/vbaProject.bin" in names
        vml = z.read("xl/drawings/vmlDrawing1.vml").decode()
        assert "<x:FmlaMacro>[0]!PressToRun</x:FmlaMacro>" in vml and "Press to Run" in vml
        assert "macroEnabled.main+xml" in z.read("[Content_Types].xml").decode()
    import openpyxl
    wb = openpyxl.load_workbook(book, keep_vba=True)
    assert [s for s in wb.sheetnames if wb[s].sheet_state == "visible"] == [*L.INPUT_SHEETS, "xlwings.conf"]
    from driftsheet.excel.xlsm import CODE_NAMES
    assert [wb[s].sheet_properties.codeName for s in CODE_NAMES] == ["Sheet1", "Sheet2", "Sheet3", "Sheet4"]
    from driftsheet.excel.vba_project import TEMPLATE_SHEETS
    assert len(CODE_NAMES) == TEMPLATE_SHEETS     # a document module in the VBA project for each sheet
    assert wb["_driftsheet"].sheet_state == "veryHidden"  # the record of what driftsheet owns
    assert wb["xlwings.conf"]["A1"].value == "Interpreter_Win" and wb["xlwings.conf"]["A3"].value is None


def test_code_names_keep_a_0_3_books_numbers():
    """0.3's template had two sheets (Sheet1, Sheet2) and numbered the rest from Sheet3; a 0.3
    book repaired now keeps those numbers (its VBA may say Sheet3), a new one numbers on."""
    from driftsheet.excel.xlsm import CONF_SHEET, code_names
    old = [L.MAIN_SHEET, CONF_SHEET, L.WIND_SHEET, "Club data"]
    assert list(code_names(old).values()) == ["Sheet1", "Sheet2", "Sheet3", "Sheet4"]
    new = [*L.INPUT_SHEETS, CONF_SHEET, L.WIND_SHEET, "Club data"]
    assert list(code_names(new).values()) == ["Sheet1", "Sheet3", "Sheet4", "Sheet2", "Sheet5", "Sheet6"]


def macro_parts(path: Path):
    with zipfile.ZipFile(path) as z:
        vml = [z.read(n).decode() for n in z.namelist() if n.endswith(".vml")]
        return z.read("xl/vbaProject.bin"), vml


def test_the_command_line_keeps_the_macros_after_one_and_two_runs(tmp_path, capsys):
    book = tmp_path / "book.xlsm"
    book.write_bytes(xlsm_template())
    vba0, _ = macro_parts(book)
    for run in (1, 2):
        rc, out, err = cli(book, "--points", 300, "--seed", run, "-q", capsys=capsys)
        assert rc == 0, err
        vba, vml = macro_parts(book)
        assert vba == vba0
        assert len(vml) == 1 and "<x:FmlaMacro>[0]!PressToRun</x:FmlaMacro>" in vml[0]
        with zipfile.ZipFile(book) as z:
            sheet = z.read("xl/worksheets/sheet1.xml").decode()
            assert "<legacyDrawing" in sheet and "macroEnabled" in z.read("[Content_Types].xml").decode()


def test_xlsm_to_xlsx_output_drops_macros_cleanly(tmp_path, capsys):
    book = tmp_path / "book.xlsm"
    book.write_bytes(xlsm_template())
    out = tmp_path / "plain.xlsx"
    assert cli(book, "-o", out, "--points", 200, "--seed", 1, "-q", capsys=capsys)[0] == 0
    with zipfile.ZipFile(out) as z:
        assert "xl/vbaProject.bin" not in z.namelist()
        assert "macroEnabled" not in z.read("[Content_Types].xml").decode()


STAND_IN = ('Attribute VB_Name = "StandIn"\r\n'
            "Public Sub RunPython(PythonCommand As String)\r\n"
            '    ThisWorkbook.Worksheets("xlwings.conf").Range("F1").Value = PythonCommand\r\n'
            "End Sub\r\n")


def uno(book: Path, tmp_path: Path, *run):
    import session_office   # the session's one LibreOffice
    assert os.path.exists("/usr/bin/python3") and shutil.which("soffice"), \
        "needs LibreOffice and python3-uno (apt-get install libreoffice-calc-nogui python3-uno; .ci/run does)"
    p = session_office.run_script(Path(__file__).with_name("uno_probe.py"), book, tmp_path / "profile", *run)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


@pytest.mark.libreoffice
def test_libreoffice_sees_our_module_and_the_bound_button(tmp_path):
    book = tmp_path / "book.xlsm"
    book.write_bytes(xlsm_template())
    d = uno(book, tmp_path)
    code = d["libraries"]["VBAProject"]["driftsheet"]
    assert "Public Sub PressToRun()" in code and "driftsheet.excel.press_to_run()" in code
    [button] = d["buttons"]
    assert button["label"] == "Press to Run" and button["sheet"] == "Input & Output"
    assert ["Script", "vnd.sun.star.script:VBAProject.driftsheet.PressToRun?language=Basic&location=document"] \
        in button["events"]


@pytest.mark.libreoffice
def test_pressing_the_button_calls_runpython_with_the_driftsheet_command(tmp_path):
    book = tmp_path / "standin.xlsm"
    book.write_bytes(xlsm_template_bytes([Module("StandIn", STAND_IN)]))
    d = uno(book, tmp_path, "vnd.sun.star.script:VBAProject.driftsheet.PressToRun?language=Basic&location=document",
            "xlwings.conf", "F1")
    assert d["cell"] == "import driftsheet.excel; driftsheet.excel.press_to_run()"


def test_document_module_attributes():
    m = driftsheet_modules()[1]
    assert m.kind == "document" and f'VB_Base = "{DOC_SHEET}"' in m.source


# ---------------------------------------------------------------------- the user's own modules survive a repair
USER_MODULE = ('Attribute VB_Name = "MyImportantMacro"\r\nOption Explicit\r\n\r\n'
               'Public Sub ClubChecklist()\r\n    MsgBox "Check the range with the RSO"\r\nEnd Sub\r\n')
USER_CLASS = ('Attribute VB_Name = "Counter"\r\nAttribute VB_GlobalNameSpace = False\r\nAttribute VB_Creatable = False\r\n'
              'Attribute VB_PredeclaredId = False\r\nAttribute VB_Exposed = False\r\nOption Explicit\r\n'
              'Private n As Long\r\nPublic Sub Add()\r\n    n = n + 1\r\nEnd Sub\r\n')
SHEET_CODE = "Private Sub Worksheet_Change(ByVal Target As Range)\r\n    Application.StatusBar = \"edited\"\r\nEnd Sub"
BOOK_CODE = "Private Sub Workbook_Open()\r\n    Application.StatusBar = \"welcome\"\r\nEnd Sub"


def users_xlsm(path, modules=None):
    """The macro-enabled template with the user's own standard and class modules and code in
    the main sheet's and the workbook's document modules."""
    from driftsheet.excel.vba_project import DOC_WORKBOOK, document_module
    from driftsheet.excel.xlsm import add_macros, build_xlsm, button_vml
    from driftsheet.workbook.template import package_bytes
    if modules is None:
        base = driftsheet_modules()
        book, sheet = document_module("ThisWorkbook", DOC_WORKBOOK), document_module("Sheet1", DOC_SHEET)
        base[0] = Module("ThisWorkbook", book.source + BOOK_CODE + "\r\n", "document")
        base[1] = Module("Sheet1", sheet.source + SHEET_CODE + "\r\n", "document")
        modules = base + [Module("MyImportantMacro", USER_MODULE), Module("Counter", USER_CLASS, "class")]
    pkg = build_xlsm()
    add_macros(pkg, vba_project_bin(modules), button_vml())
    path.write_bytes(package_bytes(pkg))
    return path


def code_of(path):
    return {name: code for _, _, name, code in VBA_Parser(str(path)).extract_macros()}


@pytest.mark.libreoffice
def test_macros_carries_the_users_own_modules_through_a_repair(tmp_path, capsys):
    from helpers import soffice
    book = users_xlsm(tmp_path / "book.xlsm")
    p = soffice("--convert-to", "xlsm", "--outdir", str(tmp_path / "lo"), str(book), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    lo = tmp_path / "lo" / "book.xlsm"
    before = code_of(lo)
    assert "MyImportantMacro" in before["MyImportantMacro.bas"] and SHEET_CODE in before["Sheet1.cls"]
    rc, out, err = cli("macros", lo, capsys=capsys)
    assert rc == 0, err
    after = code_of(lo)
    assert after["MyImportantMacro.bas"] == before["MyImportantMacro.bas"]
    assert USER_MODULE.rstrip() in after["MyImportantMacro.bas"]
    # LibreOffice leaves the class module out of its PROJECT stream (olevba then calls it
    # .vba); the repaired project lists it as a class again, with the same code
    assert after["Counter.cls"] == before.get("Counter.cls", before.get("Counter.vba"))
    assert USER_CLASS.split("Option Explicit")[1].strip() in after["Counter.cls"]
    assert SHEET_CODE in after["Sheet1.cls"] and BOOK_CODE in after["ThisWorkbook.cls"]
    assert after["driftsheet.bas"] == bas_source()
    from driftsheet.excel.xlsm import macro_problems
    from driftsheet.xlsx.package import Package
    assert macro_problems(Package.from_bytes(lo.read_bytes())) == []


def test_macros_refuses_what_it_cannot_carry_and_names_it(tmp_path, capsys):
    """A UserForm (it needs its designer's storage) and code in a document module of no
    sheet are refused by name, the book unchanged."""
    from driftsheet.excel.vba_project import document_module
    from driftsheet.excel.xlsm import FORM_BASE
    from driftsheet.xlsx.package import Package
    from driftsheet.workbook.template import package_bytes
    from helpers import digest
    form = Module("FlightForm", f'Attribute VB_Name = "FlightForm"\r\nAttribute VB_Base = "{FORM_BASE}"\r\n'
                                'Option Explicit\r\n', "class")
    lost = Module("Sheet9", document_module("Sheet9", DOC_SHEET).source + SHEET_CODE, "document")
    for extra, words in ((form, "holds the UserForm 'FlightForm'"), (lost, "code in the document module 'Sheet9'")):
        book = users_xlsm(tmp_path / "book.xlsm", driftsheet_modules() + [extra])
        pkg = Package.from_bytes(book.read_bytes())
        wb = pkg.workbook_part   # the workbook lost its code name, as LibreOffice leaves it: a repair to do
        pkg.set(wb, pkg.get(wb).replace(b' codeName="ThisWorkbook"', b""))
        book.write_bytes(package_bytes(pkg))
        before = digest(book)
        rc, out, err = cli("macros", book, capsys=capsys)
        assert rc == 1 and words in err and "nothing was changed" in err and err.count("\n") == 1, err
        assert digest(book) == before
