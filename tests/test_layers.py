"""The package's layers are its folders, and every import points down them.

    common < core < simulator < clubs < planning < lab < sweeps < plot < animation < study < cli < flexswing

(``flexswing`` itself, its ``__init__`` and ``__main__``, is the public face on top.) A module
may import its own folder's modules and those of any folder below, never one above; no two
modules import each other, directly or round a longer circle; no module imports another's
private name; and no module is longer than 800 lines, except ``core/kernels.py`` (numba caches
compiled code per source file, and the scalar and batched loops share its routines). Every
import is read from the source, the lazy ones inside functions included.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parent.parent / "src" / "flexswing"

LAYERS = ("common", "core", "simulator", "clubs", "planning", "lab", "sweeps", "plot", "animation", "study", "cli")
LONG_MODULES = {"flexswing.core.kernels"}
MAX_LINES = 800


def _module_name(path: Path) -> str:
    parts = path.relative_to(PKG.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = sorted(PKG.rglob("*.py"))
NAMES = {_module_name(p) for p in MODULES}


def _imports(path: Path) -> list[tuple[str, str | None]]:
    """(module, imported name or None) for every flexswing import in the file; a name that is a module counts as one."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found += [(a.name, None) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            for a in node.names:
                full = f"{mod}.{a.name}"
                found.append((full, None) if full in NAMES else (mod, a.name))
    return [(m, n) for m, n in found if m == "flexswing" or m.startswith("flexswing.")]


def layer(module: str) -> int:
    """The module's layer: its folder's place in LAYERS (plot.py and animation.py are layers of their own); the package root is on top."""
    parts = module.split(".")
    if len(parts) == 1 or parts[1] == "__main__":
        return len(LAYERS)
    return LAYERS.index(parts[1])


GRAPH = {_module_name(p): {m for m, _ in _imports(p) if m != _module_name(p)} for p in MODULES}


def test_every_module_sits_in_a_layer_folder():
    loose = sorted(m for m in NAMES if m.count(".") == 1 and m.split(".")[1] not in LAYERS + ("__main__",))
    assert not loose, f"modules outside the layer folders: {loose}"


@pytest.mark.parametrize("path", MODULES, ids=[_module_name(p) for p in MODULES])
def test_no_module_imports_a_higher_layer(path):
    here = _module_name(path)
    unknown = sorted(m for m, _ in _imports(path) if m not in NAMES)
    assert not unknown, f"{here} imports {unknown}, which is no module of the package (an old path?)"
    higher = sorted(m for m, _ in _imports(path) if layer(m) > layer(here))
    assert not higher, f"{here} imports {higher}"


@pytest.mark.parametrize("path", MODULES, ids=[_module_name(p) for p in MODULES])
def test_no_private_name_crosses_modules(path):
    here = _module_name(path)
    private = sorted(f"{m}.{n}" for m, n in _imports(path)
                     if n is not None and n.startswith("_") and m != here and n != "__version__")
    assert not private, f"{here} imports private names {private}"


def _circles() -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, on_stack, stack, out = {}, {}, set(), [], []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    return out


def test_no_import_circles():
    assert _circles() == []


def test_the_circle_finder_finds_a_circle():
    GRAPH["flexswing.core.specs"].add("flexswing.core.torque")
    GRAPH["flexswing.core.torque"].add("flexswing.core.specs")
    try:
        assert ["flexswing.core.specs", "flexswing.core.torque"] in _circles()
    finally:
        GRAPH["flexswing.core.specs"].discard("flexswing.core.torque")


@pytest.mark.parametrize("path", MODULES, ids=[_module_name(p) for p in MODULES])
def test_no_module_is_too_long(path):
    if _module_name(path) not in LONG_MODULES:
        assert len(path.read_text().splitlines()) <= MAX_LINES


def test_the_core_is_numpy_on_specs():
    """kinematics needs only the specs and the modes; numerics and kernels import nothing of the package."""
    assert {m for m, _ in _imports(PKG / "core" / "kinematics.py")} <= {"flexswing.core.modes", "flexswing.core.specs"}
    assert _imports(PKG / "common" / "numerics.py") == []
    assert _imports(PKG / "core" / "kernels.py") == []


def test_old_module_paths_are_the_moved_modules():
    import importlib

    import flexswing
    for old, new in flexswing.MOVED_MODULES.items():
        assert importlib.import_module(f"flexswing.{old}") is importlib.import_module(f"flexswing.{new}")
def test_old_module_attributes():
    import flexswing
    from flexswing.core import kernels
    assert flexswing.kernels is kernels
