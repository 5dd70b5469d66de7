"""flexswing.common.version: the version is the installed metadata's, which pyproject.toml sets."""

from __future__ import annotations

import importlib
import importlib.metadata
import tomllib
from pathlib import Path

import flexswing
from flexswing.common import version

ROOT = Path(__file__).resolve().parent.parent


def test_the_version_is_the_installed_metadata_and_pyprojects():
    installed = importlib.metadata.version("flexswing")
    assert version.__version__ == installed == flexswing.__version__
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["version"] == installed


def test_a_source_tree_never_installed_says_unknown(monkeypatch):
    def not_installed(name):
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "version", not_installed)
    try:
        assert importlib.reload(version).__version__ == "unknown"
    finally:
        monkeypatch.undo()
        importlib.reload(version)
    assert version.__version__ == importlib.metadata.version("flexswing")
