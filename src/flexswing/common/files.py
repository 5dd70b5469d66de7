"""File helpers shared by the layers that write: atomic writes, so no half-written file is left."""

from __future__ import annotations

import os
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
