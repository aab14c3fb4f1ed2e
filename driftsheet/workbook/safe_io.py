"""Opening and saving workbooks without ever losing the user's data.

* Before any of its XML is parsed a file is checked: it exists, is a regular file with something in
  it, is an OOXML zip (not a renamed .xls/.ods/.csv, not a password-protected OLE
  container), is not locked by another program, and its zip is not a bomb (declared and
  actual uncompressed sizes are bounded).
* Every part is parsed through defusedxml (:mod:`driftsheet.workbook.xlsx_reader`), which
  refuses entity expansion bombs; formulas are never evaluated and macros never run.
* A run holds a lock beside the book (:class:`BookLock`), so a second run on the same book
  stops with a clear message instead of racing it.
* Saving puts the finished bytes in a temporary file in the target's folder (created only
  once the bytes are ready), fsyncs it, checks that the book is still what was read, then
  replaces it atomically, keeping its mode and owner; a symlink is followed to its target.
  Any failure, Ctrl-C, SIGTERM or SIGHUP removes the temporary file and leaves the target
  byte-identical; temporary files left by a killed run are removed by the next one.
"""
from __future__ import annotations

import hashlib
import io
import os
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
    """A lock file left by Excel (~$name) or LibreOffice (.~lock.name#) beside ``path``."""
    for name in (f".~lock.{path.name}#", f"~${path.name}", f"~${path.name[2:]}"):
        p = path.with_name(name)
        if p.exists() and p != path:
            return p
    return None


def check_readable(path: Path, create: str | None = None) -> None:
    """Raise :class:`FileProblem` unless ``path`` looks like a workbook we can open; a missing
    one is told how to make it (``create``; default a template)."""
    name = path.name
    if not path.exists():
        raise FileProblem(f"{path}: no such file. Check the name, or "
                          + (create or f"create a template with `driftsheet new {name or 'book.xlsx'}`"))
    if path.is_dir():
        raise FileProblem(f"{path}: is a folder, not a workbook. Give the path of an .xlsx or .xlsm file")
    if not stat.S_ISREG(path.stat().st_mode):
        raise FileProblem(f"{path}: is not a regular file (a pipe, a device or a socket), so it cannot be a workbook. "
                          f"Give the path of an .xlsx or .xlsm file")
    if path.stat().st_size == 0:
        raise FileProblem(f"{path}: is empty (0 bytes), not a workbook: a save was probably interrupted. Use a "
                          f"backup copy, or start again from `driftsheet new {path.name}`")
    if not os.access(path, os.R_OK):
        raise FileProblem(f"{path}: cannot be read (permission denied). Check the file's permissions")
    with open(path, "rb") as f:
        head = f.read(8)
    if head.startswith(OLE_MAGIC):
        with open(path, "rb") as f:
            body = f.read(8 * 1024 * 1024)
        if "EncryptionInfo".encode("utf-16-le") in body or "EncryptedPackage".encode("utf-16-le") in body:
            raise FileProblem(f"{path}: is password-protected (an encrypted workbook). driftsheet cannot read it: "
                              f"open it in Excel, remove the password (File > Info > Protect Workbook > Encrypt "
                              f"with Password, clear it) and save it as .xlsx")
        raise FileProblem(f"{path}: is an old Excel 97-2003 (.xls) workbook, whatever its name says. Open it in "
                          f"Excel or LibreOffice and save it as .xlsx (or .xlsm)")
    if not head.startswith(ZIP_MAGIC):
        kind = "a CSV or text file" if _looks_text(path) else "not an Excel workbook"
        raise FileProblem(f"{path}: is {kind}, not an .xlsx/.xlsm workbook. Start from `driftsheet new book.xlsx`")
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise FileProblem(f"{path}: has the extension '{path.suffix}'; driftsheet reads .xlsx and .xlsm "
                          f"workbooks (an .ods must be saved as .xlsx first)")
    lock = lock_file(path)
    if lock is not None:
        raise FileProblem(f"{path}: is open in another program (lock file {lock.name}). Close it there first, "
                          f"or delete the lock file if that program is no longer running")
    if os_locked(path):
        raise FileProblem(f"{path}: is locked by another program. Close it there first")


def os_locked(path: Path) -> bool:
    """True when another process holds a POSIX lock on ``path`` (always False elsewhere)."""
    try:
        import fcntl
    except ImportError:  # Windows: the lock-file check and the save itself catch it
        return False
    try:
        fd = os.open(path, os.O_RDONLY)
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


def _looks_text(path: Path) -> bool:
    with open(path, "rb") as f:
        chunk = f.read(2048)
    try:
        chunk.decode("utf-8")
        return b"\x00" not in chunk
    except UnicodeDecodeError:
        return False


def read_workbook_bytes(path: Path, create: str | None = None) -> bytes:
    """The file's bytes after checking its zip: members, declared and actual sizes (``create``:
    how to make it, where it is missing)."""
    check_readable(path, create)
    data = path.read_bytes()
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
            try:
                with zf.open(info) as member:
                    size = 0
                    while True:
                        chunk = member.read(1 << 20)
                        if not chunk:
                            break
                        size += len(chunk)
                        if size > info.file_size or total + size > MAX_UNCOMPRESSED:
                            raise FileProblem(f"{path}: part {info.filename} unpacks beyond its declared size; "
                                              f"refusing to open what looks like a zip bomb")
            except (zipfile.BadZipFile, EOFError, OSError, ValueError, NotImplementedError) as e:
                if isinstance(e, FileProblem):
                    raise
                raise FileProblem(f"{path}: is damaged ({info.filename}: {e}). Open it in Excel or LibreOffice and "
                                  f"save it again, or use a backup copy") from None
            total += size
    return data


def _owned_parts(zf: zipfile.ZipFile, path: Path) -> set[str]:
    """Zip parts of driftsheet's own output sheets (replaced on a run, so never parsed)."""
    from . import layout as L
    from .ooxml import sheet_parts
    try:
        parts = sheet_parts(zf)
    except Exception as e:  # noqa: BLE001  a damaged part, or defusedxml refusing entity tricks
        if type(e).__module__.startswith("defusedxml"):
            raise FileProblem(f"{path}: its workbook.xml declares entities or a DTD ({type(e).__name__}), the way an "
                              f"'XML bomb' does; Excel never writes that, so driftsheet refuses to read it") from None
        raise FileProblem(f"{path}: is damaged: its xl/workbook.xml is not well-formed XML ({e}). Open it in Excel "
                          f"or LibreOffice and save it again, or use a backup copy") from None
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
        raise FileProblem(f"{target}: the folder {folder} is read-only, so nothing can be saved there. "
                          f"Make it writable, or {elsewhere} in a writable folder")
    if target.exists():
        lock = lock_file(target)
        if lock is not None:
            raise FileProblem(f"{target}: is open in another program (lock file {lock.name}). Close it first, or "
                              f"{elsewhere}")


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


class BookLock:
    """A lock held for a run beside the (real) book: ``.NAME.driftsheet-lock``.

    The lock is the operating system's (``fcntl.flock`` on POSIX, ``msvcrt.locking`` on
    Windows), so it dies with the process that held it; the file left behind is no lock.
    ``wait_s`` is how long a second run waits for the first, polling with ``sleep``.
    """

    def __init__(self, book: Path, wait_s: float = 0.0, sleep: Callable[[float], None] = time.sleep,
                 clock: Callable[[], float] = time.monotonic):
        self.book = real_target(Path(book))
        self.path = self.book.with_name(f".{self.book.name}.driftsheet-lock")
        self.wait_s, self.sleep, self.clock = wait_s, sleep, clock
        self.fd: int | None = None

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

    def __enter__(self) -> "BookLock":
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError:
            return self  # a read-only folder: nothing will be saved there, so nothing to guard
        deadline = self.clock() + self.wait_s
        while not self._try(fd):
            if self.clock() >= deadline:
                os.close(fd)
                raise FileProblem(f"{self.book}: another driftsheet run is working on this book (lock "
                                  f"{self.path.name}). Wait for it to finish, then run again; nothing was changed")
            self.sleep(0.2)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self.fd = fd
        return self

    def __exit__(self, *exc) -> None:
        if self.fd is None:
            return
        try:
            if WINDOWS:
                import msvcrt
                os.lseek(self.fd, 0, os.SEEK_SET)
                msvcrt.locking(self.fd, msvcrt.LK_UNLCK, 1)
            else:
                import fcntl
                fcntl.flock(self.fd, fcntl.LOCK_UN)
        finally:
            os.close(self.fd)
            self.fd = None
            try:
                os.unlink(self.path)
            except OSError:
                pass


def stale_temps(target: Path, before: float) -> list[Path]:
    """driftsheet's temporary files beside ``target`` last changed before ``before`` (a
    time.time()): left by a killed run, since a live run of this book holds its lock."""
    folder = target.parent if str(target.parent) else Path(".")
    out = []
    for p in folder.glob(f".{target.name}.*{TEMP_SUFFIX}"):
        try:
            if p.is_file() and p.stat().st_mtime < before:
                out.append(p)
        except OSError:
            continue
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
            fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=TEMP_SUFFIX, dir=folder)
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
            os.replace(tmp, target)
            tmp = None
            SAVED.append(target)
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
