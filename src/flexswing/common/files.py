"""File helpers shared by the layers that read and write: located errors, text and CSV
reading that names the file and line of any fault (binary, UTF-16, a line or field too long),
inputs opened only when they are regular files (a FIFO or device would block or never end),
atomic writes, so no half-written file is left, writes inside an output folder that never
follow a link out of it, and the output folder's lock (one writer at a time)."""

from __future__ import annotations

import codecs
import contextlib
import csv
import errno
import io
import json
import os
import re
import socket
import stat
import tempfile
import time
from pathlib import Path


class LocatedFileError(ValueError):
    """A file that cannot be read: the message names the file, and the line and column where known."""

    def __init__(self, path, message: str, line: int | None = None, column: str | None = None):
        self.path, self.line, self.column = str(path), line, column
        # the file's name and the column as a terminal may show them: a header cell's escape
        # sequence is escaped here, once, for every reader that names a column
        where = printable(self.path) + (f", line {line}" if line is not None else "") + (
            f", column '{printable(column)}'" if column is not None else "")
        super().__init__(f"{where}: {message}")


_UTF16_BOMS = (codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)
NOT_UTF8 = "is not UTF-8 text (a binary file, or another encoding): save it as UTF-8"
UTF16 = "is UTF-16 text (a spreadsheet's 'Unicode text' export): save it as UTF-8 (e.g. 'CSV UTF-8')"
BINARY = "holds a NUL byte: a binary file, not text"
CSV_FIELD_CHARS = csv.field_size_limit()         # the csv module's limit on one field (131,072)
CSV_LINE_BYTES = 4 * CSV_FIELD_CHARS             # one line of a CSV file, read at most
_COLUMN_NAME = re.compile(r"[A-Za-z_][\w ]{0,31}\s*\[[^\]\x00-\x1f\x7f]{0,24}\]")


def printable(text: str) -> str:
    """Text as a terminal gets it: every unprintable character (an escape sequence's ESC, a newline,
    a bidi override) escaped as repr writes it (``\\x1b``, ``\\n``, ``\\u202e``), the rest unchanged."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


def shown(text: str, limit: int = 40) -> str:
    """A file's text as an error quotes it: printable (escapes as repr), at most ``limit`` characters."""
    text = str(text)
    return repr(text) if len(text) <= limit else repr(text[:limit]) + f"... ({len(text):,} characters)"


def header_cell(text: str, index: int, names) -> str:
    """What an error names a header cell by: the cell where it reads as a column (one of
    ``names``, or ``name [unit]``), else its position, so that no other text of a file that
    is not this kind of file (a club file's path pointing elsewhere) reaches the message."""
    head = text.split("[", 1)[0].strip().lower()
    if head in names or _COLUMN_NAME.fullmatch(text.strip()):
        return text
    return f"#{index + 1}, not a column name"


def utf8_text(path, raw: bytes, error=LocatedFileError) -> str:
    """The text of a file's bytes, UTF-8 with or without a BOM; ``error(path, message[, line])`` otherwise."""
    if raw.startswith(_UTF16_BOMS):
        raise error(path, UTF16)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise error(path, f"line {line} {NOT_UTF8}") from None
    if "\x00" in text:
        line = text[:text.index("\x00")].count("\n") + 1
        raise error(path, f"line {line} {BINARY}")
    return text


def _text_lines(path, fh, error):
    """The lines of a binary file as text, each checked (UTF-8, no NUL, at most CSV_LINE_BYTES)."""
    number = 0
    while True:
        raw = fh.readline(CSV_LINE_BYTES + 1)
        if not raw:
            return
        number += 1
        if len(raw) > CSV_LINE_BYTES:
            raise error(path, f"a line longer than {CSV_LINE_BYTES:,} bytes: not a table of numbers", number)
        if number == 1:
            if raw.startswith(_UTF16_BOMS):
                raise error(path, UTF16)
            raw = raw.removeprefix(codecs.BOM_UTF8)
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            raise error(path, NOT_UTF8, number) from None
        if "\x00" in text:
            raise error(path, BINARY, number)
        yield text


def csv_rows(path, error=LocatedFileError):
    """(line, cells) for each row of a CSV file, the line 1-based as in the file.

    Any fault of the file is ``error(path, message, line)``: not UTF-8 (UTF-16, binary),
    a NUL byte, a line over CSV_LINE_BYTES or a field over the csv module's
    CSV_FIELD_CHARS characters (which raised ``_csv.Error``), so a reader never ends in a
    codec error or a traceback. The caller bounds the number of rows (it stops reading).
    """
    with open_input(path, error) as fh:
        reader = csv.reader(_text_lines(path, fh, error))
        while True:
            try:
                row = next(reader)
            except StopIteration:
                return
            except csv.Error as exc:
                why = (f"a field longer than {CSV_FIELD_CHARS:,} characters" if "field larger" in str(exc)
                       else f"not a CSV row ({exc})")
                raise error(path, why, reader.line_num) from None
            yield reader.line_num, row


class NotARegularFileError(OSError):
    """The output path is a directory, a device, a FIFO or a socket: only regular files are written."""


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def regular_target(path: str | os.PathLike) -> Path:
    """The regular file that writing ``path`` means: a symlink's target; an error for anything else.

    A path that does not exist yet is fine (its folder must exist). Raises
    NotARegularFileError naming what is there.
    """
    if os.fspath(path) == "":
        raise NotARegularFileError("an empty path is not a file name")
    path = Path(path)
    target = path.resolve() if path.is_symlink() else path
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        return target
    if not stat.S_ISREG(mode):
        link = f" (the symlink {str(path)!r} points to it)" if target != path else ""
        raise NotARegularFileError(f"{str(target)!r} is {_kind(mode)}{link}: only regular files are written")
    return target


def atomic_write(path: str | os.PathLike, data: bytes | str) -> None:
    """Write ``data`` to ``path`` through a uniquely named temporary file in the same folder.

    The temporary ``.<name>.*.partial`` is moved into place with :func:`os.replace`, so a
    reader sees the old file or the new one, never a partial one; it is removed if the
    write fails. A symlink is followed (its target is written, the link stays); a
    directory, device, FIFO or socket is refused (:class:`NotARegularFileError`), never
    replaced.
    """
    path = regular_target(path)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".partial")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


# --- inputs: regular files only -----------------------------------------------------------------
def open_input(path: str | os.PathLike, error=LocatedFileError, *, text: bool = False):
    """An input file opened for reading (binary, or ``text``: UTF-8 with or without a BOM, newlines as
    the csv module wants them); a symlink to a regular file is followed.

    A FIFO, device, socket or directory is ``error(path, message)`` at once, before it is
    opened: a FIFO would block the reader forever and a device never end. The file is opened
    without blocking and checked again, so one swapped in after the check is refused too. A
    missing or unreadable file raises open()'s OSError.
    """
    mode = os.stat(path).st_mode
    if not stat.S_ISREG(mode):
        raise error(path, f"is {_kind(mode)}, not a regular file: give a file")
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise error(path, f"is {_kind(mode)}, not a regular file: give a file")
        os.set_blocking(fd, True)
        fh = os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise
    return io.TextIOWrapper(fh, encoding="utf-8-sig", newline="") if text else fh


# --- outputs inside a folder: never through a link --------------------------------------------------
def _link_text(path: Path) -> str:
    try:
        return f"a symbolic link (to {os.readlink(path)!r})"
    except OSError:
        return "a symbolic link"


def inside(folder: str | os.PathLike, relative: str | os.PathLike, *, directory: bool = False) -> Path:
    """``folder / relative``, checked for writing in place: every part below ``folder`` that exists
    is a real directory (the last: a regular file, or with ``directory`` a directory), never
    a symbolic link, so nothing written there lands outside ``folder`` (``folder`` itself may
    be a link: the user named it). Raises NotARegularFileError naming the part at fault.
    """
    folder = Path(folder)
    parts = Path(relative).parts
    if not parts or Path(relative).is_absolute() or ".." in parts:
        raise ValueError(f"not a path inside a folder: {relative!r}")
    path = folder
    for k, part in enumerate(parts):
        path = path / part
        try:
            mode = os.lstat(path).st_mode
        except FileNotFoundError:
            return folder.joinpath(*parts)
        last = k == len(parts) - 1
        want_dir = directory or not last
        if stat.S_ISLNK(mode):
            why = _link_text(path)
        elif want_dir and not stat.S_ISDIR(mode):
            why = "not a directory" if stat.S_ISREG(mode) else _kind(mode)
        elif not want_dir and not stat.S_ISREG(mode):
            why = _kind(mode)
        else:
            continue
        raise NotARegularFileError(f"{str(path)!r} is {why}: what is written inside {str(folder)!r} is "
                                   "written in place, never through a link or into anything but a "
                                   f"{'folder' if want_dir else 'regular file'}; remove it or choose another folder")
    return path


def write_inside(folder: str | os.PathLike, relative: str | os.PathLike, data: bytes | str) -> Path:
    """Write ``data`` to ``folder / relative`` atomically (a temporary in the same directory, then
    os.replace), creating the directories between, none of them followed through a link
    (:func:`inside`): a link or a FIFO there is refused (NotARegularFileError), and the
    replace puts a file in place of the name, never writes a link's target. Returns the path."""
    path = inside(folder, relative)
    parent = path.parent
    for k in range(len(Path(relative).parts) - 1):   # the directories between, each checked, none a link
        sub = Path(folder).joinpath(*Path(relative).parts[:k + 1])
        if not os.path.lexists(sub):
            with contextlib.suppress(FileExistsError):
                os.mkdir(sub)
            inside(folder, sub.relative_to(folder), directory=True)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=parent, prefix=f".{path.name}.", suffix=".partial")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
        os.chmod(tmp, 0o644)
        inside(folder, relative)   # checked again just before the replace
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return path


def read_inside(folder: str | os.PathLike, relative: str | os.PathLike) -> bytes | None:
    """The bytes of ``folder / relative``, or None when it does not exist; a link or anything but a
    regular file there is NotARegularFileError (:func:`inside`), a FIFO never opened."""
    path = inside(folder, relative)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        return None
    except OSError as exc:
        if exc.errno == errno.ELOOP:   # a link put there since the check
            inside(folder, relative)
        raise
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            inside(folder, relative)
            raise NotARegularFileError(f"{str(path)!r} is not a regular file")
        os.set_blocking(fd, True)
        return fh.read()


def output_folder(path: str | os.PathLike, error=LocatedFileError, *, create: bool = True) -> Path:
    """The output folder ``path``, created with its parents where missing (unless not ``create``: checked only).

    ``error(path, message)`` (one line) for a path that exists and is not a folder, a parent
    that is not one, or a symbolic link (the folder or a parent) to nothing, which os.mkdir
    reports as "[Errno 17] File exists".
    """
    path = Path(path)
    for p in (path, *path.parents):
        if p.is_symlink() and not p.exists():
            which = "is" if p == path else f"lies in {str(p)!r}, which is"
            raise error(path, f"{which} a symbolic link to {os.readlink(p)!r}, a folder that does not exist: "
                              "create it, or give another folder")
        if p.exists():
            if not p.is_dir():
                raise error(path, "exists and is not a directory" if p == path else f"{str(p)!r} is not a directory")
            break
    if create:
        path.mkdir(parents=True, exist_ok=True)
    return path


# --- the output folder's lock: one writer at a time ---------------------------------------------------
LOCK_NAME = ".flexswing.lock"


class FolderInUseError(RuntimeError):
    """The folder is locked by another process (``holder``: its pid, host, start time and task, as its lock file says)."""

    def __init__(self, folder, holder: dict):
        self.folder, self.holder = str(folder), holder
        if holder.get("pid") is not None:
            who = (f"{holder.get('task', 'another flexswing process')} (pid {holder['pid']} on "
                   f"{holder.get('host', 'an unknown host')}, since {holder.get('started', 'an unknown time')})")
        else:
            who = "another flexswing process (its lock file does not name it yet)"
        super().__init__(f"{self.folder} is in use: {who} is writing it; wait for it to end, or choose another folder")


def _holder(fd: int) -> dict:
    """What the lock file says of its holder; the holder writes it just after locking, so wait a little for it."""
    for _ in range(20):
        try:
            data = json.loads(os.pread(fd, 4096, 0).decode("utf-8"))
            if isinstance(data, dict):
                return data
        except (OSError, ValueError):
            pass
        time.sleep(0.025)
    return {}


@contextlib.contextmanager
def folder_lock(folder: str | os.PathLike, task: str = "flexswing"):
    """Hold ``folder``'s exclusive lock (``folder/.flexswing.lock``) for the block; the folder must exist.

    The lock is the kernel's (fcntl.flock on the lock file), so it ends with its holder: a
    lock file left by a killed process is stale and taken over at once. The file holds the
    holder's pid, host, start time and ``task``, for the message of a second writer, which
    gets FolderInUseError at once (it does not wait). The file goes when the block ends.
    """
    import fcntl

    path = Path(folder) / LOCK_NAME
    flags = os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
    for _ in range(10):
        inside(folder, LOCK_NAME)   # not a link, a FIFO, a folder
        fd = os.open(path, flags, 0o644)
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            os.close(fd)
            inside(folder, LOCK_NAME)
            raise NotARegularFileError(f"{str(path)!r} is not a regular file")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            raise FolderInUseError(folder, holder) from None
        try:   # the last holder may have removed the file between our open and our lock: lock the new one
            same = os.stat(path, follow_symlinks=False).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    else:
        raise FolderInUseError(folder, {})
    try:
        info = {"pid": os.getpid(), "host": socket.gethostname(), "task": task,
                "started": time.strftime("%Y-%m-%d %H:%M:%S %z")}
        os.ftruncate(fd, 0)
        os.pwrite(fd, (json.dumps(info) + "\n").encode("utf-8"), 0)
        yield info
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(path)   # while still held: the next writer creates a fresh file
        os.close(fd)
