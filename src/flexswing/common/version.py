"""The package's version, read from its installed metadata (pyproject.toml is its one source)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("flexswing")
except PackageNotFoundError:   # run from a source tree that was never installed
    __version__ = "unknown"
