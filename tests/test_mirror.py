"""Tests mirror the modules: every module of src/flexswing has its tests/test_<name>.py.

A module is matched on its last name (``flexswing/core/specs.py`` -> ``test_specs.py``), so
moving it into a sub-package keeps its test file; a package's ``__init__.py`` is matched on
the package's name (``study/figures/__init__.py`` -> ``test_figures.py``) and a leading
underscore is dropped (``_calibration.py`` -> ``test_calibration.py``). Two kinds of module
need no file of their own: a **re-export shim**, whose body is a docstring, imports and
``__all__`` only (an old import path kept for one release, a sub-package's ``__init__``:
what it re-exports is tested under the module that defines it), and those in
:data:`EXEMPT`, each with the reason.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "src" / "flexswing"
TESTS = ROOT / "tests"

# last name -> why it has no test file; only re-export shims and __main__ belong here.
EXEMPT = {
    "__main__": "`python -m flexswing`: sys.exit(cli.main()); run in a subprocess by test_cli_main.py",
    "flexswing": "the package's __init__: re-exports the public API and sets __version__ (test_cli_main checks --version)",
    "study": "flexswing.study's __init__: re-exports the study's containers and forwards run_reproduction to "
             "study.runner (test_runner)",
}


def _last_name(path: Path) -> str:
    return path.parent.name if path.name == "__init__.py" else path.stem


def _test_file(path: Path) -> str:
    return f"test_{_last_name(path).lstrip('_')}.py"


def _folder(path: Path) -> str:
    rel = path.relative_to(PACKAGE)
    return rel.parts[0] if len(rel.parts) > 1 and path.name != "__init__.py" else ""


def _accepted(path: Path) -> list[str]:
    """test_<name>.py where the last name is the package's only one, test_<folder>_<name>.py always, and
    the file of the module's flat name before the move into folders (flexswing.MOVED_MODULES)."""
    import flexswing

    name = _last_name(path).lstrip("_")
    out = [f"test_{_folder(path)}_{name}.py"] if _folder(path) else []
    if sum(_last_name(p).lstrip("_") == name for p in MODULES if not _is_reexport_shim(p)) == 1:
        out.append(f"test_{name}.py")
    module = ".".join(path.relative_to(PACKAGE).with_suffix("").parts)
    out += [f"test_{old}.py" for old, new in flexswing.MOVED_MODULES.items() if new == module]
    return out or [f"test_{name}.py"]


@functools.lru_cache(maxsize=None)   # each module parsed once (every module's check asks about every other)
def _is_reexport_shim(path: Path) -> bool:
    """A docstring, imports and ``__all__``: nothing of its own to test."""
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str):
            continue
        if isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if all(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
                continue
        return False
    return True


MODULES = sorted(PACKAGE.rglob("*.py"))


def test_the_package_has_modules_and_the_check_reads_the_sub_packages():
    names = {_last_name(p) for p in MODULES}
    assert {"kernels", "swing", "figures", "fig04", "_calibration"} <= names
    assert _test_file(PACKAGE / "study" / "figures" / "_calibration.py") == "test_calibration.py"
    assert _test_file(PACKAGE / "study" / "figures" / "__init__.py") == "test_figures.py"


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(PACKAGE)) for p in MODULES])
def test_every_module_has_its_test_file(path):
    name = _last_name(path)
    if name in EXEMPT or _is_reexport_shim(path):
        return
    accepted = _accepted(path)
    assert any((TESTS / f).is_file() for f in accepted), (
        f"{path.relative_to(ROOT)} has none of tests/{', '.join(accepted)}: add one with tests of what the module "
        "fixes (a re-export shim needs none; tests/test_mirror.py says which modules are exempt)")


def test_every_exemption_names_a_module_that_is_no_shim():
    """A stale entry (a module gone, or become a plain shim) is taken out of EXEMPT."""
    by_name = {_last_name(p): p for p in MODULES}
    for name in EXEMPT:
        assert name in by_name, f"EXEMPT names {name!r}, which is no module of flexswing"
        assert not _is_reexport_shim(by_name[name]), f"{name!r} is a plain re-export shim: drop it from EXEMPT"
