"""Opening and saving workbooks without ever losing the user's data.

* Before any of its XML is parsed a file is checked: it exists, is a regular file with something in
  it (read by :func:`driftsheet.input_files.read_input`, never waited on), is an OOXML zip
  (not a renamed .xls/.ods/.csv, not a password-protected OLE container), and its zip is not
  a bomb (declared and actual uncompressed sizes are bounded). A book open in another
  program may be read (copied with -o); only a save into it is refused.
* Every part that holds a DTD is parsed through defusedxml (:func:`driftsheet.xlsx.xmltext.parse`),
  which refuses entity expansion bombs; formulas are never evaluated and macros never run.
* A run holds a lock beside the book (:class:`BookLock`), so a second run on the same book
  stops with a clear message instead of racing it. The lock is made with O_EXCL and never
  opened through a link; anything else at its path is refused, naming what to remove. Its
  name and the temporary files' always fit the folder's name limit (:func:`beside_stem`).
* Saving puts the finished bytes in a temporary file in the target's folder (created only
  once the bytes are ready), fsyncs it, checks that the book is still what was read, then
  replaces it atomically, keeping its mode and owner; a symlink is followed to its target.
  Any failure, Ctrl-C, SIGTERM or SIGHUP removes the temporary file and leaves the target
  byte-identical; temporary files left by a killed run are removed by the next one (its own
  exact names only, regular files only: :func:`stale_temps`).
"""
from __future__ import annotations

import errno
import hashlib
import io
import os
import re
import signal
import stat
import tempfile
import threading
import time
import zipfile
from pathlib import Path
from typing import Callable

from ..errors import FileProblem

#: True on Windows: no fcntl, no chown, no SIGHUP; msvcrt locks; no fsync of a folder.
WINDOWS = os.name == "nt"
TEMP_SUFFIX = ".driftsheet-tmp"

MAX_UNCOMPRESSED = 512 * 1024 * 1024   # bytes, the whole workbook unpacked
MAX_PARSED = 160 * 1024 * 1024         # bytes of parts driftsheet will parse (its own sheets aside)
MAX_MEMBERS = 10_000
OLE_MAGIC = b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1"
ZIP_MAGIC = b"PK\x03\x04"
SUFFIXES = (".xlsx", ".xlsm")


def lock_file(path: Path) -> Path | None:
    """A lock file left by Excel (~$name) or LibreOffice (.~lock.name#) beside ``path``
    (a name too long for the folder is one no program made)."""
    for name in (f".~lock.{path.name}#", f"~${path.name}", f"~${path.name[2:]}"):
        p = path.with_name(name)
        try:
            if os.path.lexists(p) and p != path:
                return p
        except (OSError, ValueError):
            continue
    return None


#: What a workbook is, in the words of a refusal.
WORKBOOK = "an .xlsx or .xlsm workbook"
#: The largest workbook file driftsheet reads (its parts unpack to at most MAX_UNCOMPRESSED).
MAX_FILE = 512 * 1024 * 1024


def check_readable(path: Path, create: str | None = None) -> None:
    """Raise :class:`FileProblem` unless ``path`` looks like a workbook we can open; a missing
    one is told how to make it (``create``; default a template). A book open in another
    program can be read (it is only written where the book is saved: :func:`check_writable`)."""
    from ..input_files import kind_of, read_input
    name = path.name
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise FileProblem(f"{path}: no such file. Check the name, or "
                          + (create or f"create a template with `driftsheet new {name or 'book.xlsx'}`")) from None
    except (OSError, ValueError) as e:
        raise FileProblem(f"{path}: cannot be read ({getattr(e, 'strerror', None) or e}); expected {WORKBOOK}") from None
    if stat.S_ISDIR(st.st_mode):
        raise FileProblem(f"{path}: is a folder, not a workbook. Give the path of an .xlsx or .xlsm file")
    if kind_of(st.st_mode):
        raise FileProblem(f"{path}: is {kind_of(st.st_mode)}, not a regular file, so it cannot be a workbook. "
                          f"Give the path of an .xlsx or .xlsm file")
    if st.st_size == 0:
        raise FileProblem(f"{path}: is empty (0 bytes), not a workbook: a save was probably interrupted. Use a "
                          f"backup copy, or start again from `driftsheet new {path.name}`")
    if not os.access(path, os.R_OK):
        raise FileProblem(f"{path}: cannot be read (permission denied). Check the file's permissions")
    head = read_input(path, WORKBOOK, MAX_FILE, head=2048)
    if head.startswith(OLE_MAGIC):
        body = read_input(path, WORKBOOK, MAX_FILE, head=8 * 1024 * 1024)
        if "EncryptionInfo".encode("utf-16-le") in body or "EncryptedPackage".encode("utf-16-le") in body:
            raise FileProblem(f"{path}: is password-protected (an encrypted workbook). driftsheet cannot read it: "
                              f"open it in Excel, remove the password (File > Info > Protect Workbook > Encrypt "
                              f"with Password, clear it) and save it as .xlsx")
        raise FileProblem(f"{path}: is an old Excel 97-2003 (.xls) workbook, whatever its name says. Open it in "
                          f"Excel or LibreOffice and save it as .xlsx (or .xlsm)")
    if not head.startswith(ZIP_MAGIC):
        kind = "a CSV or text file" if _looks_text(head) else "not an Excel workbook"
        raise FileProblem(f"{path}: is {kind}, not an .xlsx/.xlsm workbook. Start from `driftsheet new book.xlsx`")
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise FileProblem(f"{path}: has the extension '{path.suffix}'; driftsheet reads .xlsx and .xlsm "
                          f"workbooks (an .ods must be saved as .xlsx first)")
    if st.st_size > MAX_FILE:
        raise FileProblem(f"{path}: is {st.st_size / 1e6:,.0f} MB, larger than any workbook driftsheet reads "
                          f"({MAX_FILE / 1e6:,.0f} MB at most)")


def open_elsewhere(path: Path) -> str | None:
    """Why ``path`` is open in another program, in words (its lock file, or the system's
    lock on it), or None."""
    lock = lock_file(path)
    if lock is not None:
        return f"is open in another program (lock file {lock.name})"
    if os_locked(path):
        return "is locked by another program"
    return None


def copy_note(book: Path) -> str | None:
    """What a command that only reads ``book`` (its results go to a copy, -o) says where the
    book is open in another program: the copy is of the book as last saved."""
    busy = open_elsewhere(book)
    if busy is None:
        return None
    return (f"{book.name} {busy}: the copy is made from the book as it was last saved; changes not yet saved there "
            f"are not in it")


def os_locked(path: Path) -> bool:
    """True when another process holds a POSIX lock on ``path`` (always False elsewhere)."""
    try:
        import fcntl
    except ImportError:  # Windows: the lock-file check and the save itself catch it
        return False
    try:
        fd = os.open(path, os.O_RDONLY | O_NONBLOCK)
    except OSError:
        return False
    try:
        fcntl.lockf(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        fcntl.lockf(fd, fcntl.LOCK_UN)
        return False
    except OSError:
        return True
    finally:
        os.close(fd)


def _looks_text(chunk: bytes) -> bool:
    try:
        chunk.decode("utf-8")
        return b"\x00" not in chunk
    except UnicodeDecodeError:
        return False


def read_workbook_bytes(path: Path, create: str | None = None) -> bytes:
    """The file's bytes after checking its zip: members, declared and actual sizes (``create``:
    how to make it, where it is missing)."""
    from ..input_files import read_input
    check_readable(path, create)
    data = read_input(path, WORKBOOK, MAX_FILE)
    try:
        zf = zipfile.ZipFile(io.BytesIO(data))
    except (zipfile.BadZipFile, OSError, ValueError) as e:
        raise FileProblem(f"{path}: is damaged or truncated ({e}). Open it in Excel or LibreOffice and save it "
                          f"again, or use a backup copy") from None
    with zf:
        infos = zf.infolist()
        if len(infos) > MAX_MEMBERS:
            raise FileProblem(f"{path}: holds {len(infos):,} parts, too many for a workbook; refusing to open it")
        declared = sum(i.file_size for i in infos)
        if declared > MAX_UNCOMPRESSED:
            raise FileProblem(f"{path}: would unpack to {declared / 1e6:,.0f} MB (limit "
                              f"{MAX_UNCOMPRESSED / 1e6:,.0f} MB); refusing to open what looks like a zip bomb")
        names = {i.filename for i in infos}
        if "[Content_Types].xml" not in names or "xl/workbook.xml" not in names:
            raise FileProblem(f"{path}: is a zip file but not an Excel workbook (no xl/workbook.xml). "
                              f"An .ods or other file must be saved as .xlsx first")
        owned = _owned_parts(zf, path)
        parsed = sum(i.file_size for i in infos if i.filename not in owned and not i.filename.endswith(".bin")
                     and not i.filename.startswith("xl/media/"))
        if parsed > MAX_PARSED:
            raise FileProblem(f"{path}: its sheets and parts would unpack to {parsed / 1e6:,.0f} MB of XML (limit "
                              f"{MAX_PARSED / 1e6:,.0f} MB); refusing to open what looks like a zip bomb or a "
                              f"workbook far too large for driftsheet")
        total = 0
        for info in infos:
            xml = info.filename.lower().endswith(XML_PARTS)
            kept: list[bytes] = []
            head = tail = b""
            try:
                with zf.open(info) as member:
                    size = 0
                    while True:
                        chunk = member.read(1 << 20)
                        if not chunk:
                            break
                        if xml and not size:
                            head = chunk
                            if declares_dtd(chunk):
                                raise FileProblem(f"{path}: its part {info.filename} declares entities or a DTD, the "
                                                  f"way an 'XML bomb' does; Excel never writes that, so driftsheet "
                                                  f"refuses to read it")
                        if xml:
                            tail = chunk[-4096:] if len(chunk) >= 4096 else (tail + chunk)[-4096:]
                        size += len(chunk)
                        if size > info.file_size or total + size > MAX_UNCOMPRESSED:
                            raise FileProblem(f"{path}: part {info.filename} unpacks beyond its declared size; "
                                              f"refusing to open what looks like a zip bomb")
                        if _structural(info.filename):
                            kept.append(chunk)
            except (zipfile.BadZipFile, EOFError, OSError, ValueError, NotImplementedError) as e:
                if isinstance(e, FileProblem):
                    raise
                raise FileProblem(f"{path}: is damaged ({info.filename}: {e}). Open it in Excel or LibreOffice and "
                                  f"save it again, or use a backup copy") from None
            if kept:
                _check_well_formed(path, info.filename, b"".join(kept))
            if xml and not info.filename.lower().endswith(".vml") and cut_short(head, tail):   # VML: HTML-like
                raise FileProblem(f"{path}: is damaged: its {info.filename} is cut short (it does not end with the "
                                  f"closing tag of the element it starts). Open it in Excel or LibreOffice and save "
                                  f"it again, or use a backup copy")
            total += size
    return data


#: The parts of a package that are XML (a DTD in any of them is refused).
XML_PARTS = (".xml", ".rels", ".vml")
#: The package's own small parts that every command parses (content types, relationships,
#: the workbook): checked whole when the file is read, so that one cut short is named.
MAX_STRUCTURAL = 16 * 1024 * 1024


def _structural(name: str) -> bool:
    return name == "[Content_Types].xml" or name == "xl/workbook.xml" or name.endswith(".rels")


def declares_dtd(head: bytes) -> bool:
    """Does the start of an XML part hold a document type declaration (where entities are
    declared), in UTF-8 or UTF-16? A DTD can stand only before the root element."""
    return any("<!DOCTYPE".encode(enc) in head[:65536] for enc in ("utf-8", "utf-16-le", "utf-16-be"))


_ROOT = re.compile(rb"<(?![?!])([A-Za-z_][\w.:-]*)")
#: What may follow the root element: comments, processing instructions, white space.
_MISC_AT_END = re.compile(rb"(?:\s|<!--.*?-->|<\?.*?\?>)*\Z", re.S)
_LAST_MISC = re.compile(rb"(?:<!--(?:(?!<!--).)*?-->|<\?(?:(?!<\?).)*?\?>)\s*\Z", re.S)


def cut_short(head: bytes, tail: bytes) -> bool:
    """Does an XML part whose first bytes are ``head`` and last ``tail`` stop before the end
    of its root element (a part cut short, the commonest damage)? Only UTF-8 parts, as
    Excel writes them, are judged (a UTF-16 one is left to the parser)."""
    if head.startswith((b"\xff\xfe", b"\xfe\xff")) or b"\x00" in head[:4]:
        return False
    root = _ROOT.search(head)
    if root is None:
        return bool(head.strip())
    closed = re.compile(rb"<" + re.escape(root.group(1)) + rb"\b[^>]*/>").match(head, root.start())
    if closed:   # <Types .../>: the whole document, then nothing but comments and spaces
        return not _MISC_AT_END.match(head, closed.end())
    end = tail.rstrip()
    while (m := _LAST_MISC.search(end)) is not None:
        end = end[:m.start()].rstrip()
    return not end.endswith(b"</" + root.group(1) + b">")


def _check_well_formed(path: Path, name: str, data: bytes) -> None:
    from ..xlsx.cell_reader import BadPart
    from ..xlsx.xmltext import parse
    from .reader import file_problem
    if len(data) > MAX_STRUCTURAL:
        raise FileProblem(f"{path}: its part {name} is {len(data) / 1e6:,.0f} MB, far larger than Excel writes "
                          f"one; refusing to open it")
    try:
        parse(data)
    except Exception as e:  # noqa: BLE001  XML that is not well-formed (or defusedxml refusing a trick)
        raise file_problem(BadPart(path, name, BadPart.NOT_WELL_FORMED, str(e))) from None


def _owned_parts(zf: zipfile.ZipFile, path: Path) -> set[str]:
    """Zip parts of driftsheet's own output sheets (replaced on a run, so never parsed)."""
    from . import layout as L
    from ..xlsx.cell_reader import BadPart
    from ..xlsx.ooxml import sheet_parts
    from .reader import file_problem
    try:
        parts = sheet_parts(zf)
    except Exception as e:  # noqa: BLE001  a damaged part, or defusedxml refusing entity tricks
        if type(e).__module__.startswith("defusedxml"):
            raise FileProblem(f"{path}: its workbook.xml declares entities or a DTD ({type(e).__name__}), the way an "
                              f"'XML bomb' does; Excel never writes that, so driftsheet refuses to read it") from None
        raise file_problem(BadPart(path, "xl/workbook.xml", BadPart.NOT_WELL_FORMED, str(e))) from None
    return {parts[n] for n in L.OUTPUT_SHEETS if n in parts}


#: Where else a workbook can be written, for the messages about a read-only file or folder.
BOOK_ELSEWHERE = "write a copy with -o results.xlsx"


def check_writable(target: Path, elsewhere: str | None = None) -> None:
    """Raise :class:`FileProblem` unless ``target`` (existing or not) can be replaced by a
    regular file. ``elsewhere`` says what else the user can do (default: -o, for a book)."""
    elsewhere = BOOK_ELSEWHERE if elsewhere is None else elsewhere
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.exists():
        raise FileProblem(f"{target}: the folder {folder} does not exist")
    if target.exists() and target.is_dir():
        raise FileProblem(f"{target}: is a folder; give the name of a file")
    if target.exists() and not stat.S_ISREG(target.stat().st_mode):
        raise FileProblem(f"{target}: is not a regular file (a pipe, a device or a socket); driftsheet writes only "
                          f"regular files")
    if target.exists() and not _writable(target):
        raise FileProblem(f"{target}: is read-only, so nothing can be written into it. Make it writable, "
                          f"or {elsewhere}")
    if not (_writable(folder) and os.access(folder, os.X_OK)):
        where = "" if "folder" in elsewhere else " in a writable folder"
        raise FileProblem(f"{target}: the folder {folder} is read-only, so nothing can be saved there. "
                          f"Make it writable, or {elsewhere}{where}")
    if target.exists():
        busy = open_elsewhere(target)
        if busy is not None:
            raise FileProblem(f"{target}: {busy}. Close it there first, or {elsewhere}")


def _writable(p: Path) -> bool:
    """Writable, and not marked read-only: a file or folder with no write bits counts as
    read-only even for root, who could write it anyway."""
    return os.access(p, os.W_OK) and bool(p.stat().st_mode & 0o222)


def real_target(path: Path) -> Path:
    """Where a save of ``path`` must go: through a symlink to the file it points at."""
    return Path(os.path.realpath(path)) if os.path.islink(path) else path


def digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def hard_link_note(target: Path) -> str | None:
    """A warning where ``target`` has other hard links, which an atomic save splits off."""
    try:
        n = target.stat().st_nlink
    except OSError:
        return None
    if n > 1:
        others = "the other link still shows" if n == 2 else f"the other {n - 1:,} links still show"
        return (f"{target.name} has {n} hard links: the results are saved as a new file in its place, so {others} "
                f"the book as it was")
    return None


def name_limit(folder: Path) -> int:
    """The longest file name (bytes) ``folder`` holds: 255 on the file systems driftsheet
    saves to (ext4, APFS, NTFS counts 255 UTF-16 units), or what the system says."""
    if WINDOWS or not hasattr(os, "pathconf"):
        return 255
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return 255


def _name_size(name: str) -> int:
    """A name's length as the strictest file system counts it: UTF-8 bytes or UTF-16 units."""
    raw = name.encode("utf-8", "surrogateescape")
    return max(len(raw), len(name.encode("utf-16-le", "surrogatepass")) // 2)


def beside_stem(target: Path, room: int) -> str:
    """The start of the name of a file driftsheet keeps beside ``target`` (its lock, its
    temporary files): ``.NAME``, or where that and ``room`` more characters would not fit
    the folder's name limit, ``.`` and the start of NAME and ``~`` and 16 hex digits of
    NAME's hash, so that any book that has a name can be run."""
    name = target.name
    stem = f".{name}"
    folder = target.parent if str(target.parent) else Path(".")
    limit = name_limit(folder)
    if _name_size(stem) + room <= limit:
        return stem
    tail = "~" + hashlib.sha256(name.encode("utf-8", "surrogateescape")).hexdigest()[:16]
    keep = name
    while keep and _name_size(f".{keep}{tail}") + room > limit:
        keep = keep[:-1]
    return f".{keep}{tail}"


LOCK_SUFFIX = ".driftsheet-lock"
#: The random part of a temporary file's name, as :func:`tempfile.mkstemp` makes it.
TEMP_RANDOM = r"[a-z0-9_]{8}"


def lock_path(book: Path) -> Path:
    """Where the lock of a run on ``book`` (the real file) lives."""
    return book.with_name(beside_stem(book, len(LOCK_SUFFIX)) + LOCK_SUFFIX)


def temp_prefix(target: Path) -> str:
    """The start of the names of the temporary files a save of ``target`` makes."""
    return beside_stem(target, 1 + 8 + len(TEMP_SUFFIX)) + "."


O_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)   # none on Windows: O_EXCL and the identity checks do
O_NONBLOCK = getattr(os, "O_NONBLOCK", 0)
O_BINARY = getattr(os, "O_BINARY", 0)
O_CLOEXEC = getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOINHERIT", 0)
#: What a lock file of driftsheet's holds: nothing yet, or the process id and a newline.
LOCK_TEXT = re.compile(rb"(\d{1,12}\n)?")
#: errno values that mean the folder cannot hold a lock: nothing can be saved there either
#: (the save says so, naming the folder).
NO_LOCK_HERE = {errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOENT, errno.ENOTDIR}
FULL = {errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC)}


def foreign(st: os.stat_result, lock: bool = True) -> str | None:
    """What a file already at one of driftsheet's own paths (a lock, a temporary file) is,
    in words, where it cannot be one driftsheet left (None where it can: a regular file,
    one name, the user's own and, for a ``lock``, a line at most)."""
    from ..input_files import kind_of
    kind = kind_of(st.st_mode)
    if kind:
        return kind
    if st.st_nlink > 1:
        return f"a file with {st.st_nlink - 1:,} other name{'s' if st.st_nlink > 2 else ''} (a hard link)"
    if not WINDOWS and hasattr(os, "geteuid") and st.st_uid != os.geteuid():
        return "another user's file"
    if lock and st.st_size > 13:
        return f"a file holding {st.st_size:,} bytes of something else (a lock of driftsheet's holds a process id)"
    return None


class BookLock:
    """A lock held for a run beside the (real) book: ``.NAME.driftsheet-lock``.

    The lock is the operating system's (``fcntl.flock`` on POSIX, ``msvcrt.locking`` on
    Windows), so it dies with the process that held it; a file left behind is no lock, and
    the next run takes it over. The file is made with ``O_CREAT|O_EXCL|O_NOFOLLOW``: never
    through a link. A path that is already something else (a link, a hard link, a pipe, a
    device, a folder, another user's file, a file holding more than a process id) is refused
    with what to remove. ``wait_s`` is how long a second run waits for the first, polling
    with ``sleep``.
    """

    def __init__(self, book: Path, wait_s: float = 0.0, sleep: Callable[[float], None] = time.sleep,
                 clock: Callable[[], float] = time.monotonic):
        self.book = real_target(Path(book))
        self.path = lock_path(self.book)
        self.wait_s, self.sleep, self.clock = wait_s, sleep, clock
        self.fd: int | None = None
        self.ident: tuple[int, int] | None = None

    def _try(self, fd: int) -> bool:
        if WINDOWS:
            import msvcrt
            try:
                os.lseek(fd, 0, os.SEEK_SET)
                msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
                return True
            except OSError:
                return False
        import fcntl
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return True
        except OSError:
            return False

    def _refuse(self, what: str) -> FileProblem:
        return FileProblem(f"{self.book}: its lock path {self.path} is {what}, not driftsheet's lock, so driftsheet "
                           f"will not open it; nothing was changed. Remove {self.path.name} (it is not the book) and "
                           f"run again")

    def _open(self) -> tuple[int | None, bool]:
        """The lock file, opened (made anew, or a killed run's taken over), and whether it
        was made now; (None, False) where the folder cannot hold one."""
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_EXCL | O_NOFOLLOW | O_BINARY | O_CLOEXEC, 0o644)
            return fd, True
        except FileExistsError:
            pass
        except OSError as e:
            if e.errno in NO_LOCK_HERE:
                return None, False   # a read-only folder: nothing will be saved there, so nothing to guard
            raise self._cannot(e) from None
        try:
            st = os.lstat(self.path)
        except FileNotFoundError:
            return self._open()      # the run that held it has just removed it
        what = foreign(st)
        if what:
            if stat.S_ISLNK(st.st_mode):
                try:
                    what += f" to {os.readlink(self.path)}"
                except OSError:
                    pass
            raise self._refuse(what)
        try:
            fd = os.open(self.path, os.O_RDWR | O_NOFOLLOW | O_NONBLOCK | O_BINARY | O_CLOEXEC)
        except FileNotFoundError:
            return self._open()
        except OSError as e:
            if e.errno == errno.ELOOP:
                raise self._refuse("a symbolic link") from None
            if e.errno in NO_LOCK_HERE:
                return None, False
            raise self._cannot(e) from None
        opened = os.fstat(fd)
        what = foreign(opened) or (None if _same(opened, st) else "a file that changed while it was opened")
        if not what:
            try:
                held = os.read(fd, 64)
            except OSError:   # Windows: the bytes another run holds locked cannot be read; it is a lock
                held = b""
            if not LOCK_TEXT.fullmatch(held):
                what = f"a file holding {len(held):,} bytes of something else (a lock of driftsheet's holds a process id)"
        if what:
            os.close(fd)
            raise self._refuse(what)
        return fd, False

    def _cannot(self, e: OSError) -> FileProblem:
        if e.errno in FULL:
            return FileProblem(f"{self.book}: the disk is full (no room for the lock file {self.path.name}); free "
                               f"some space and run again; nothing was changed")
        return FileProblem(f"{self.book}: its lock file {self.path.name} cannot be made ({e.strerror or e}); "
                           f"nothing was changed")

    def _still_here(self, fd: int) -> bool:
        """Does the lock path still name the file ``fd`` holds (not removed by the run that
        held it while this one waited)?"""
        try:
            return _same(os.lstat(self.path), os.fstat(fd))
        except OSError:
            return False

    def __enter__(self) -> "BookLock":
        deadline = self.clock() + self.wait_s
        while True:
            fd, made = self._open()
            if fd is None:
                return self
            if self._try(fd):
                if self._still_here(fd):
                    break
                os.close(fd)
                continue
            os.close(fd)
            if self.clock() >= deadline:
                raise FileProblem(f"{self.book}: another driftsheet run is working on this book (lock "
                                  f"{self.path.name}). Wait for it to finish, then run again; nothing was changed")
            self.sleep(0.2)
        self.fd, self.ident = fd, _ident(os.fstat(fd))
        try:
            os.ftruncate(fd, 0)
            os.lseek(fd, 0, os.SEEK_SET)
            os.write(fd, f"{os.getpid()}\n".encode())
        except OSError as e:
            self.__exit__()
            raise self._cannot(e) from None
        return self

    def __exit__(self, *exc) -> None:
        if self.fd is None:
            return
        fd, self.fd = self.fd, None
        try:
            if not WINDOWS:   # removed while still held, so that a run waiting on it sees it gone
                self._unlink_ours(fd)
        finally:
            try:
                if WINDOWS:
                    import msvcrt
                    os.lseek(fd, 0, os.SEEK_SET)
                    msvcrt.locking(fd, msvcrt.LK_UNLCK, 1)
                else:
                    import fcntl
                    fcntl.flock(fd, fcntl.LOCK_UN)
            finally:
                os.close(fd)
                if WINDOWS:   # an open file cannot be removed there
                    self._unlink_ours(None)

    def _unlink_ours(self, fd: int | None) -> None:
        """Remove the lock file, only while the path still names it."""
        try:
            if _ident(os.lstat(self.path)) == self.ident:
                os.unlink(self.path)
        except OSError:
            pass


def _ident(st: os.stat_result) -> tuple[int, int]:
    return st.st_dev, st.st_ino


def _same(a: os.stat_result, b: os.stat_result) -> bool:
    return _ident(a) == _ident(b)


def stale_temps(target: Path, before: float) -> list[Path]:
    """driftsheet's temporary files beside ``target`` last changed before ``before`` (a
    time.time()): left by a killed run, since a live run of this book holds its lock. Only
    names that are exactly a temporary file's of this target (listed and compared, never a
    pattern made of the book's name), and only regular files of the user's with no other
    name: a link planted under such a name is left alone."""
    folder = target.parent if str(target.parent) else Path(".")
    name = re.compile(re.escape(temp_prefix(target)) + TEMP_RANDOM + re.escape(TEMP_SUFFIX))
    out = []
    try:
        entries = [e for e in os.scandir(folder) if name.fullmatch(e.name)]
    except OSError:
        return out
    for e in entries:
        try:
            st = e.stat(follow_symlinks=False)
        except OSError:
            continue
        if foreign(st, lock=False) is None and st.st_mtime < before:
            out.append(Path(e.path))
    return out


def remove_stale_temps(target: Path, before: float) -> list[Path]:
    removed = []
    for p in stale_temps(target, before):
        try:
            p.unlink()
            removed.append(p)
        except OSError:
            pass
    return removed


def write_new(path: Path, data: bytes) -> None:
    """Make the file ``path`` holding ``data``, only where nothing is there yet
    (``O_CREAT|O_EXCL|O_NOFOLLOW``: never through a link, never over a file); on a failure
    nothing is left."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | O_NOFOLLOW | O_BINARY | O_CLOEXEC, 0o666)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
    except BaseException:
        try:
            os.unlink(path)
        except OSError:
            pass
        raise


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived during a save: unwind, removing the temporary file."""


class Signals:
    """While a command runs (and while it saves), SIGTERM, SIGHUP and on Windows SIGBREAK
    unwind like Ctrl-C: the temporary file and the lock are removed on the way out, and the
    command says what it had saved."""

    def __enter__(self):
        self.old = {}
        if threading.current_thread() is not threading.main_thread():
            return self
        for name in ("SIGTERM", "SIGHUP", "SIGBREAK"):
            sig = getattr(signal, name, None)
            if sig is None or (name == "SIGHUP" and WINDOWS):
                continue
            self.old[sig] = signal.signal(sig, self._raise)
        return self

    @staticmethod
    def _raise(signum, frame):
        raise Terminated(signum)

    def __exit__(self, *exc):
        for sig, handler in self.old.items():
            signal.signal(sig, handler)


#: What this process has saved, in order (the command line says so if it is stopped later).
SAVED: list[Path] = []
#: Each output as the command found it when it checked its targets, by its real path: its
#: identity, size and time of change, or None where nothing was there. A save compares the
#: file with it at the last moment, so a file another program made or changed at that name
#: while the run went on is never replaced (:func:`note_checked`).
CHECKED: dict[str, tuple[int, int, int, int] | None] = {}


def _state(path: Path) -> tuple[int, int, int, int] | None:
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return None
    return st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns


def note_checked(target: Path) -> None:
    """Remember ``target`` (an output) as it is now, when the command checks its targets."""
    real = real_target(Path(target))
    CHECKED[str(real)] = _state(real)


def _check_unchanged(target: Path) -> None:
    """Refuse to save over a file that appeared at ``target``, or changed there, since the
    command checked it (nothing is refused where the target was never checked)."""
    key = str(target)
    if key not in CHECKED:
        return
    seen, now = CHECKED[key], _state(target)
    if seen == now:
        return
    what = "appeared" if seen is None else ("was removed" if now is None else "changed")
    if now is None:
        return   # gone: nothing there to keep, and the save makes it anew
    raise FileProblem(f"{target}: a file {what} there while driftsheet was running (made by another program?), so "
                      f"nothing was saved over it, to keep it. Move it away or run driftsheet again")


def _swap_in(tmp: str, target: Path) -> None:
    """Put the temporary file ``tmp`` at ``target``: where nothing was there when the command
    checked, without ever replacing a file that appeared since (a hard link fails on an
    existing name; Windows' rename does); else atomically over the old file."""
    if CHECKED.get(str(target), ()) is None:
        try:
            if WINDOWS:
                os.rename(tmp, target)     # fails where the name exists
                return
            os.link(tmp, target)           # fails where the name exists
        except FileExistsError:
            raise FileProblem(f"{target}: a file appeared there while driftsheet was running (made by another "
                              f"program?), so nothing was saved over it, to keep it. Move it away or run driftsheet "
                              f"again") from None
        except OSError as e:
            if e.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK, errno.ENOSYS):
                raise
            _check_unchanged(target)       # a file system without hard links: the check, then the swap
            os.replace(tmp, target)
            return
        os.unlink(tmp)
        return
    _check_unchanged(target)
    os.replace(tmp, target)


def save_atomic(write: Callable[[io.BufferedWriter], None] | bytes, target: Path, expect: str | None = None) -> None:
    """Save ``write`` (bytes, or a function writing to a binary file) in place of ``target``.

    The bytes are made first, in memory; only then is a temporary file created beside the
    (real) target, written, fsynced and swapped in atomically. With ``expect`` (the digest
    of the bytes read at the start of the run) nothing is saved if the book has changed
    since. On any failure the temporary file is removed and ``target`` is untouched."""
    target = real_target(Path(target))
    check_writable(target)
    if callable(write):
        buf = io.BytesIO()
        write(buf)
        data = buf.getvalue()
    else:
        data = write
    folder = target.parent if str(target.parent) else Path(".")
    tmp = None
    try:
        with Signals():
            fd, tmp = tempfile.mkstemp(prefix=temp_prefix(target), suffix=TEMP_SUFFIX, dir=folder)
            with os.fdopen(fd, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            old = target.stat() if target.exists() else None
            if old is not None:
                os.chmod(tmp, old.st_mode & 0o7777)
                if not WINDOWS and hasattr(os, "chown"):
                    try:
                        os.chown(tmp, old.st_uid, old.st_gid)
                    except OSError:  # only root may give a file away: it stays the user's own
                        pass
            else:
                os.chmod(tmp, 0o666 & ~_umask())
            if expect is not None and (old is None or digest(target.read_bytes()) != expect):
                raise FileProblem(f"{target}: changed while driftsheet was running (saved from Excel or another "
                                  f"program?), so nothing was saved, to keep those changes. Run driftsheet again")
            _swap_in(tmp, target)
            tmp = None
            SAVED.append(target)
            if str(target) in CHECKED:
                CHECKED[str(target)] = _state(target)   # a second save of this run replaces its own file
    except BaseException as e:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
        if isinstance(e, OSError) and not isinstance(e, FileProblem):
            raise FileProblem(f"{target}: could not be saved ({e.strerror or e}); the file is unchanged") from None
        raise
    if not WINDOWS:  # a folder cannot be opened for fsync on Windows
        try:
            dfd = os.open(folder, os.O_RDONLY)
            try:
                os.fsync(dfd)
            finally:
                os.close(dfd)
        except OSError:
            pass


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m
