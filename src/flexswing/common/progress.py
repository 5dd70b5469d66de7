"""Progress on a long wait: a tqdm bar on a terminal, one line per step otherwise, or nothing.

The one helper behind ``sweep``'s chunks, ``compare``'s clubs and ``plan``'s calibration:
:func:`progress_mode` reads a ``progress`` argument ("auto", "bar", "lines", "none", True or
False) and :class:`Progress` shows it, its total known before it starts. Output goes to
stderr only (stdout stays the command's result); tqdm is imported only for a bar.
"""

from __future__ import annotations

import contextlib
import contextvars
import sys
from typing import Callable, Iterator

from flexswing.common.errors import SpecError


def progress_mode(progress) -> str:
    """"bar", "lines" or "none" for a ``progress`` argument: "auto" is a bar on a terminal and nothing
    elsewhere (the Python API's default), True a bar on a terminal and lines elsewhere (the CLI's)."""
    if progress in (None, False, "none"):
        return "none"
    if progress == "auto":
        return "bar" if sys.stderr.isatty() else "none"
    if progress is True:
        return "bar" if sys.stderr.isatty() else "lines"
    if progress in ("bar", "lines"):
        return progress
    raise SpecError("progress", progress, "'auto', 'bar', 'lines', 'none', True or False")


class Progress:
    """``total`` steps shown as a tqdm bar ("bar"), one line per step on stderr ("lines"), or nothing.

    ``intro`` is the line "lines" prints first (what is about to run: the total); each
    :meth:`step` prints its own line there (``line`` a text, or a function of the steps done
    and the total). ``done`` steps count as done already (a resumed sweep's chunks).
    """

    def __init__(self, mode: str, total: int, *, desc: str, unit: str, done: int = 0, intro: str | None = None):
        self.mode, self.total, self.done = progress_mode(mode), int(total), int(done)
        self.bar = None
        if self.mode == "bar":
            from tqdm import tqdm

            self.bar = tqdm(total=self.total, initial=self.done, unit=unit, desc=desc, file=sys.stderr)
        elif self.mode == "lines" and intro:
            self._say(intro)

    def step(self, line: str | Callable[[int, int], str] | None = None) -> None:
        """One step done: the bar moves, or its line is printed."""
        self.done += 1
        if self.bar is not None:
            self.bar.update(1)
        elif self.mode == "lines" and line is not None:
            self._say(line(self.done, self.total) if callable(line) else line)

    @staticmethod
    def _say(text: str) -> None:
        """Print a progress line (on stderr; the one place, so a test can collect them apart)."""
        print(text, file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# --- a long computation's steps, for whoever shows them ------------------------------------------
_LISTENER: contextvars.ContextVar[Callable[[str, int, int], None] | None] = contextvars.ContextVar(
    "flexswing_progress_listener", default=None)


@contextlib.contextmanager
def listening(listener: Callable[[str, int, int], None]) -> Iterator[None]:
    """Within the block, :func:`report` calls ``listener(stage, done, total)`` (the command line's bar);
    outside one, a report costs nothing and shows nothing."""
    token = _LISTENER.set(listener)
    try:
        yield
    finally:
        _LISTENER.reset(token)


def report(stage: str, done: int, total: int) -> None:
    """A computation's progress: ``done`` of ``total`` steps of ``stage`` (0 of total: it starts)."""
    listener = _LISTENER.get()
    if listener is not None:
        listener(stage, done, total)


__all__ = ["Progress", "progress_mode", "listening", "report"]
