"""Hardening: every bad input and every damaged or hostile file gets a clear one-line error
and exit 1, with the user's file byte-identical; saves never lose data."""
import io
import os
import struct
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import openpyxl
import pytest

from driftsheet.workbook import layout as L
from driftsheet.excel.cfb import write as write_cfb
from driftsheet.model.inputs import SPEC_BY_KEY

from helpers import ROOT, cli, digest, named_value, new_book, set_cell
from helpers import read_book


def run_bad(tmp_path, capsys, *args, book=None):
    """Run on ``book`` (a fresh template by default); return (rc, stderr, unchanged?)."""
    book = book or new_book(tmp_path)
    before = digest(book) if book.exists() and book.is_file() else None
    rc, out, err = cli(book, *args, capsys=capsys)
    same = before is None or digest(book) == before
    return rc, err, same


def cell_of(key):
    return L.input_cell(key)


# ---------------------------------------------------------------------- input validation
SINGLE = [
    ("mass_kg", "eight", "not a number"),
    ("apogee_ft", None, "missing (blank)"),
    ("mass_kg", 0, "from 0.001 to 10,000 (kg)"),
    ("body_diameter_in", -3, "from 0.1 to 200 (in)"),
    ("body_length_in", 0, "from 0.1 to 5,000 (in)"),
    ("main_diameter_in", -1, "from 0 to 5,000 (in)"),
    ("main_cd", 0, "from 0.01 to 10"),
    ("fin_area_sqin", -1, "from 0 to 100,000 (sq in)"),
    ("points", 2.5, "not a whole number"),
    ("points", -5, "whole number of passes"),
    ("points", 0, "whole number of passes"),
    ("points", "many", "not a number"),
    ("points", 20_000_000, "at most 10,000,000"),
    ("slice_ft", 0, "from 1 to 100,000 (ft)"),
    ("slice_ft", 30_000, "more than the whole descent"),
    ("lapse_k_per_km", 40, "T0 - L*h above 0 K over the descent: under "),
    ("density0", "inf", "not a finite number"),
    ("temp0_k", "nan", "not a finite number"),
    ("seed", "abc", "not a number"),
    ("correlation_ft", -100, "0 (the paper)"),
    ("range_radius_m", -10, "at most 10,000,000 (m), or blank"),      # the unit cell's "(blank = none)" not nested
    ("surface_wind_kt", 500, "from 0 to 200, or blank"),
]


@pytest.mark.parametrize("key,value,words", SINGLE)
def test_bad_single_inputs_name_sheet_cell_and_label(tmp_path, capsys, key, value, words):
    book = new_book(tmp_path)
    set_cell(book, key, value)
    rc, err, same = run_bad(tmp_path, capsys, book=book)
    label = SPEC_BY_KEY[key].label
    assert rc == 1 and same
    assert f"sheet '{L.input_sheet(key)}' cell {cell_of(key)} ({label})" in err and words in err
    assert err.count("\n") == 1  # one line


def test_drogue_cd_must_be_positive_with_a_drogue(tmp_path, capsys):
    book = new_book(tmp_path)
    set_cell(book, "drogue_diameter_in", 24)
    set_cell(book, "drogue_cd", 0)
    rc, err, same = run_bad(tmp_path, capsys, book=book)
    assert rc == 1 and same and f"cell {cell_of('drogue_cd')} (Drogue Cd)" in err


F214 = [  # (cell, value, words); the paper rows fill B6:E12, highest first
    ("C6", 400, "heading is 400"),
    ("C7", "NNE", "not a number"),
    ("E8", -5, "speed is -5"),
    ("D9", 3, "variable flag is 3"),
    ("B10", 24, "appears twice"),
]


@pytest.mark.parametrize("cell,value,words", F214)
def test_bad_f214_rows_name_their_cell(tmp_path, capsys, cell, value, words):
    book = new_book(tmp_path)
    wb = openpyxl.load_workbook(book)
    wb[L.MAIN_SHEET][cell] = value
    wb.save(book)
    rc, err, same = run_bad(tmp_path, capsys, book=book)
    assert rc == 1 and same and f"cell {cell} (F214 Input row" in err and words in err


def test_no_usable_f214_row(tmp_path, capsys):
    book = new_book(tmp_path)
    wb = openpyxl.load_workbook(book)
    for row in wb[L.MAIN_SHEET]["B6:E25"]:
        for c in row:
            c.value = None
    wb.save(book)
    rc, err, same = run_bad(tmp_path, capsys, book=book)
    assert rc == 1 and same and "no usable rows" in err


def test_unsorted_f214_rows_are_sorted_and_vrb_accepted(tmp_path, capsys):
    book = new_book(tmp_path)
    wb = openpyxl.load_workbook(book)
    ws = wb[L.MAIN_SHEET]
    rows = [[5, 90, 0, 20], [0, 120, 0, 4], [24, 50, 0, 25], [2, "VRB", 0, 5], [18, 50, 0, 20]]
    for i in range(20):
        for j in range(4):
            ws.cell(6 + i, 2 + j).value = rows[i][j] if i < len(rows) else None
    wb.save(book)
    rc, out, err = cli(book, "--points", 200, "--seed", 1, "-q", capsys=capsys)
    assert rc == 0, err
    w = read_book(book)[L.WIND_SHEET]
    assert [w.cell(3 + i, 1).value for i in range(5)] == [0, 2, 5, 18, 24]
    assert w.cell(4, 4).value == 1  # the VRB row is flagged variable


def test_main_above_apogee_is_motor_ejection_not_an_error(tmp_path, capsys):
    book = new_book(tmp_path)
    set_cell(book, "main_ft", 30_000)
    rc, out, err = cli(book, "--points", 200, "--seed", 1, "-q", capsys=capsys)
    assert rc == 0 and "treated as motor ejection" in err
    wb = read_book(book)
    assert named_value(wb, "result_deployment").startswith("motor ejection")


def test_apogee_above_the_wind_data_is_a_warning(tmp_path, capsys):
    rc, out, err = cli(new_book(tmp_path), "--points", 200, "--seed", 1, "-q", capsys=capsys)
    assert rc == 0 and "above the top of the wind data" in err


# ---------------------------------------------------------------------- damaged and hostile files
def valid_bytes(tmp_path):
    return new_book(tmp_path, "valid.xlsx").read_bytes()


def zip_of(members: dict) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return buf.getvalue()


def patch_sizes(data: bytes, name: bytes, new_size: int) -> bytes:
    """Rewrite the uncompressed size a zip declares for ``name`` (local and central headers)."""
    b = bytearray(data)
    # (signature, offset of the name length, offset of the name, offset of the uncompressed size)
    for sig, len_at, name_at, size_at in ((b"PK\x03\x04", 26, 30, 22), (b"PK\x01\x02", 28, 46, 24)):
        i = 0
        while (i := b.find(sig, i)) >= 0:
            n = struct.unpack_from("<H", b, i + len_at)[0]
            if b[i + name_at:i + name_at + n] == name:
                struct.pack_into("<I", b, i + size_at, new_size)
            i += 4
    return bytes(b)


BILLION_LAUGHS = (b'<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
                  + b"".join(b'<!ENTITY lol%d "%s">' % (i, (b"&lol%d;" % (i - 1) if i > 1 else b"&lol;") * 10)
                             for i in range(1, 10))
                  + b']><worksheet xmlns="http://schemas.openxmlformats.org/spreadsheetml/2006/main"><sheetData>'
                    b'<row r="1"><c r="A1" t="inlineStr"><is><t>&lol9;</t></is></c></row></sheetData></worksheet>')


def hostile(kind: str, tmp_path: Path) -> tuple[str, bytes]:
    good = valid_bytes(tmp_path)
    if kind == "not a zip":
        return "book.xlsx", os.urandom(5000)
    if kind == "truncated":
        return "book.xlsx", good[: len(good) // 2]
    if kind == "xls renamed":
        return "book.xlsx", write_cfb({"Workbook": b"\x09\x08" + bytes(5000), "\x05SummaryInformation": bytes(200)})
    if kind == "xls":
        return "book.xls", write_cfb({"Workbook": b"\x09\x08" + bytes(5000)})
    if kind == "encrypted":
        return "book.xlsx", write_cfb({"EncryptionInfo": bytes(400), "EncryptedPackage": os.urandom(9000)})
    if kind == "ods renamed":
        return "book.xlsx", zip_of({"mimetype": b"application/vnd.oasis.opendocument.spreadsheet",
                                    "content.xml": b"<office:document-content/>"})
    if kind == "csv renamed":
        return "book.xlsx", b"alt,heading,variable,speed\n24,50,0,25\n18,50,0,20\n"
    if kind == "zip bomb (declared)":
        return "book.xlsx", patch_sizes(good, b"xl/styles.xml", 3_000_000_000)
    if kind == "zip bomb (lying)":
        big = zip_of({"[Content_Types].xml": b"<Types/>", "xl/workbook.xml": b"<workbook/>",
                      "xl/worksheets/sheet1.xml": bytes(50_000_000)})
        return "book.xlsx", patch_sizes(big, b"xl/worksheets/sheet1.xml", 1000)
    if kind == "xml bomb":
        with zipfile.ZipFile(io.BytesIO(good)) as z:
            parts = {i.filename: z.read(i.filename) for i in z.infolist()}
        parts["xl/worksheets/sheet1.xml"] = BILLION_LAUGHS
        return "book.xlsx", zip_of(parts)
    raise AssertionError(kind)


HOSTILE = [
    ("not a zip", "not an .xlsx/.xlsm workbook"),
    ("truncated", "damaged or truncated"),
    ("xls renamed", "old Excel 97-2003"),
    ("xls", "old Excel 97-2003"),
    ("encrypted", "password-protected"),
    ("ods renamed", "not an Excel workbook"),
    ("csv renamed", "CSV or text file"),
    ("zip bomb (declared)", "zip bomb"),
    ("zip bomb (lying)", "damaged"),
    ("xml bomb", "XML bomb"),
]


@pytest.mark.parametrize("kind,words", HOSTILE)
def test_damaged_and_hostile_files(tmp_path, capsys, kind, words):
    name, data = hostile(kind, tmp_path)
    book = tmp_path / name
    book.write_bytes(data)
    t0 = time.perf_counter()
    rc, err, same = run_bad(tmp_path, capsys, book=book)
    assert time.perf_counter() - t0 < 30
    assert rc == 1 and same and words in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith("valid")) == [name]


@pytest.fixture(scope="module")
def run_book_bytes(tmp_path_factory):
    """A book after a run (driftsheet's own sheets, their drawings and rels in it)."""
    folder = tmp_path_factory.mktemp("ran")
    book = new_book(folder)
    assert cli(book, "--points", 100, "-q")[0] == 0
    return book.read_bytes()


def with_part(data: bytes, name: str, change) -> bytes:
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        parts = {i.filename: z.read(i.filename) for i in z.infolist()}
    parts[name] = change(parts[name])
    return zip_of(parts)


DTD = b'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaaaaaaaa">]>'


def part_named(data: bytes, part: str) -> str:
    """``part``, or for "sheet:NAME" (and "rels:NAME") that sheet's part (its relationships)."""
    from driftsheet.xlsx.package import Package, rels_part
    kind, _, name = part.partition(":")
    if kind not in ("sheet", "rels"):
        return part
    sheet = Package.from_bytes(data).sheet_part(name)
    return sheet if kind == "sheet" else rels_part(sheet)


@pytest.mark.parametrize("part,change,words", [
    (f"sheet:{L.POINTS_SHEET}", "dtd", "declares entities or a DTD, the way an 'XML bomb' does"),
    (f"rels:{L.POINTS_SHEET}", "dtd", "declares entities or a DTD"),
    ("xl/drawings/_rels/drawing1.xml.rels", "dtd", "declares entities or a DTD"),
    ("docProps/app.xml", "dtd", "declares entities or a DTD"),
    (f"rels:{L.POINTS_SHEET}", "cut", "is not well-formed XML"),
    ("xl/drawings/_rels/drawing1.xml.rels", "cut", "not well-formed XML"),
    ("_rels/.rels", "cut", "its _rels/.rels is not well-formed XML"),
    ("[Content_Types].xml", "cut", "its [Content_Types].xml is not well-formed XML"),
    (f"sheet:{L.REPORT_SHEET}", "cut", "is cut short (it does not end with the closing tag of the element it starts)"),
])
def test_a_hostile_or_broken_part_anywhere_in_the_book_is_one_clear_line(tmp_path, capsys, run_book_bytes, part,
                                                                          change, words):
    """An entity declaration in one of driftsheet's own sheets or in a relationships part,
    and a relationships, content-types or own sheet's part cut short, ended in "unexpected
    EntitiesForbidden", "unexpected ParseError" or "unexpected ValueError: subsection not
    found" (a run, wind, import): the book is refused in one line naming it and the part,
    and left as it was."""
    book = tmp_path / "book.xlsx"
    name = part_named(run_book_bytes, part)
    book.write_bytes(with_part(run_book_bytes, name, (lambda d: DTD + d) if change == "dtd" else
                               (lambda d: d[:len(d) // 2])))
    for line in ([book, "--points", 100, "-q"], ["wind", book, "--csv", ROOT / "samples" / "launch-window-winds.csv"]):
        before = digest(book)
        rc, out, err = cli(*line, capsys=capsys)
        assert rc == 1 and digest(book) == before and f"{book}: " in err and name in err and words in err, err
        assert err.count("\n") == 1 and "unexpected" not in err


def test_defusedxml_is_in_force():
    import openpyxl.xml
    assert openpyxl.xml.DEFUSEDXML is True


def test_missing_names_say_run_driftsheet_new(tmp_path, capsys):
    wb = openpyxl.Workbook()
    wb.active.title = L.MAIN_SHEET
    book = tmp_path / "other.xlsx"
    wb.save(book)
    rc, err, same = run_bad(tmp_path, capsys, book=book)
    assert rc == 1 and same and "driftsheet new" in err


def test_missing_path_and_directory(tmp_path, capsys):
    rc, err, _ = run_bad(tmp_path, capsys, book=tmp_path / "nope.xlsx")
    assert rc == 1 and "no such file" in err
    (tmp_path / "folder.xlsx").mkdir()
    rc, err, _ = run_bad(tmp_path, capsys, book=tmp_path / "folder.xlsx")
    assert rc == 1 and "is a folder" in err


def test_read_only_workbook_and_folder(tmp_path, capsys):
    book = new_book(tmp_path)
    os.chmod(book, 0o444)
    try:
        rc, err, same = run_bad(tmp_path, capsys, book=book)
        assert rc == 1 and same and "read-only" in err and "-o" in err
        # and -o elsewhere still works
        assert cli(book, "-o", tmp_path / "copy.xlsx", "--points", 100, "-q", capsys=capsys)[0] == 0
    finally:
        os.chmod(book, 0o644)
    folder = tmp_path / "ro"
    folder.mkdir()
    inside = new_book(folder)
    os.chmod(folder, 0o555)
    try:
        rc, err, same = run_bad(tmp_path, capsys, book=inside)
        assert rc == 1 and same and "folder" in err and "read-only" in err
    finally:
        os.chmod(folder, 0o755)


def test_file_open_in_another_program(tmp_path, capsys):
    book = new_book(tmp_path)
    lock = tmp_path / f".~lock.{book.name}#"
    lock.write_text("someone,host,1;")
    rc, err, same = run_bad(tmp_path, capsys, book=book)
    assert rc == 1 and same and "open in another program" in err
    lock.unlink()
    holder = subprocess.Popen([sys.executable, "-c",
                               "import fcntl,sys,time; f=open(sys.argv[1],'r+b'); fcntl.lockf(f, fcntl.LOCK_EX); "
                               "print('locked', flush=True); time.sleep(60)", str(book)], stdout=subprocess.PIPE,
                              text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        rc, err, same = run_bad(tmp_path, capsys, book=book)
        assert rc == 1 and same and "locked by another program" in err
    finally:
        holder.kill()
        holder.wait()


def test_output_into_a_missing_folder(tmp_path, capsys):
    book = new_book(tmp_path)
    rc, err, same = run_bad(tmp_path, capsys, "-o", tmp_path / "no" / "out.xlsx", book=book)
    assert rc == 1 and same and "does not exist" in err


# ---------------------------------------------------------------------- no data loss
def test_a_full_disk_while_writing_leaves_the_original_and_no_temp_files(tmp_path, capsys, monkeypatch):
    book = new_book(tmp_path)
    before = digest(book)
    real_fdopen = os.fdopen

    class Full:
        """A temporary file on a disk that fills up half way through the book."""

        def __init__(self, f):
            self.f = f

        def write(self, data):
            self.f.write(data[:len(data) // 2])
            raise OSError(28, "No space left on device")

        def __getattr__(self, name):
            return getattr(self.f, name)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.f.close()

    monkeypatch.setattr(os, "fdopen", lambda fd, mode="r", *a, **k: Full(real_fdopen(fd, mode, *a, **k)))
    rc, out, err = cli(book, "--points", 200, capsys=capsys)
    assert rc == 1 and "No space left" in err and digest(book) == before
    assert [p.name for p in tmp_path.iterdir()] == [book.name]


def test_the_original_is_replaced_atomically_never_written_in_place(tmp_path, capsys):
    book = new_book(tmp_path)
    inode = book.stat().st_ino
    assert cli(book, "--points", 200, "--seed", 1, "-q", capsys=capsys)[0] == 0
    assert book.stat().st_ino != inode  # a new file took its place
    assert [p.name for p in tmp_path.iterdir()] == [book.name]


@pytest.mark.parametrize("command", ["verify", "calibrate"])
def test_a_missing_flights_book_is_told_how_to_make_one_not_a_template(tmp_path, capsys, command):
    """verify and calibrate read a flights workbook: a missing one is told the two commands that
    make one, never `driftsheet new NAME`, whose template they could not read."""
    from helpers import cli
    book = tmp_path / "flights.xlsx"
    rc, out, err = cli(command, book, capsys=capsys)
    assert rc == 1 and not book.exists()
    assert ("flights.xlsx: no such file. Check the name, or make a flights workbook with `driftsheet new --flights "
            "flights.xlsx`, or read recorded tracks into one with `driftsheet flight TRACK.csv -o flights.xlsx`") in err
    rc, out, err = cli(command, tmp_path / "flights.json", capsys=capsys)
    assert rc == 1 and "flights.json: no such file. Check the name" in err


@pytest.mark.parametrize("error", ["parse", "entities"])
def test_a_broken_part_met_past_the_checks_at_reading_is_still_one_clear_line(capsys, monkeypatch, error):
    """Where a part damaged in its middle, or a DTD after 64 KB of comments, is only met
    while the command runs, it is still named for what it is, never "unexpected"."""
    from xml.etree.ElementTree import ParseError
    from defusedxml import EntitiesForbidden
    from driftsheet import cli as command
    from driftsheet.cli import main

    def fails(argv):
        raise ParseError("mismatched tag: line 1, column 40") if error == "parse" else EntitiesForbidden("a", "x", None,
                                                                                                        None, None, None)
    monkeypatch.setattr(command, "_dispatch", fails)
    assert main(["book.xlsx"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unexpected" not in err
    assert ("is not well-formed XML (mismatched tag" if error == "parse" else "declares entities or a DTD") in err
