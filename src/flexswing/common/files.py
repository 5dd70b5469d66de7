"""File helpers shared by the layers that read and write: located errors, text and CSV
reading that names the file and line of any fault (binary, UTF-16, a line or field too long),
and atomic writes, so no half-written file is left."""

from __future__ import annotations

import codecs
import csv
import os
import re
import stat
import tempfile
from pathlib import Path


class LocatedFileError(ValueError):
    """A file that cannot be read: the message names the file, and the line and column where known."""

    def __init__(self, path, message: str, line: int | None = None, column: str | None = None):
        self.path, self.line, self.column = str(path), line, column
        where = self.path + (f", line {line}" if line is not None else "") + (
            f", column '{column}'" if column is not None else "")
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
    with open(path, "rb") as fh:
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
