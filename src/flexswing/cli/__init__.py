"""The command line: ``flexswing`` and its sub-commands (``main`` is the console script's entry point)."""

from flexswing.cli.main import main  # noqa: F401
