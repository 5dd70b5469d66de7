"""The package's layers: specs and the core never import the study, the plots or the command line.

Data flows specs -> core (modes, kernels, dynamics, swing, result, planner, numerics,
kinematics) -> plot (generic drawing) -> study (figures, claims, report) -> cli. Every
import, also the lazy ones inside functions, is read from the source.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parent.parent / "src" / "flexswing"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PKG.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Every flexswing module the file imports (``from a import b`` counts as a and a.b)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            found.add(mod)
            found |= {f"{mod}.{a.name}" for a in node.names}
    return {m for m in found if m == "flexswing" or m.startswith("flexswing.")}


def _layer(module: str) -> int:
    if module in ("flexswing.cli", "flexswing.cli_clubs", "flexswing.cli_identify", "flexswing.cli_sweep",
                  "flexswing.__main__"):
        return 3
    if module == "flexswing.study" or module.startswith("flexswing.study."):
        return 2
    if module == "flexswing.plot":
        return 1
    return 0


MODULES = sorted(PKG.rglob("*.py"))


@pytest.mark.parametrize("path", MODULES, ids=[_module_name(p) for p in MODULES])
def test_no_module_imports_a_higher_layer(path):
    here = _module_name(path)
    higher = sorted(m for m in _imports(path) if _layer(m) > _layer(here))
    assert not higher, f"{here} imports {higher}"


def test_kinematics_is_pure_numpy_on_the_specs_and_modes():
    assert _imports(PKG / "kinematics.py") <= {"flexswing", "flexswing.modes", "flexswing.specs",
                                                "flexswing.modes.ShaftModes", "flexswing.modes.uniform_shaft_modes",
                                                "flexswing.specs.Club", "flexswing.specs.Robot", "flexswing.specs.ShaftModel"}
    assert _imports(PKG / "numerics.py") == set()
