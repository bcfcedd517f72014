"""The package layout: every module in a declared layer, imports only downwards, no cycles.

Every module under ``src/scara_pin`` is parsed with ``ast``; every import of a package module
counts, wherever it stands (module level, inside a function, under ``TYPE_CHECKING``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = "scara_pin"
SRC = Path(__file__).resolve().parents[1] / "src" / PACKAGE
LAYERS = ("core", "model", "thesis", "fuzzy", "control", "sim", "sweep", "report", "viz", "cli")
"""The layers, lowest first (README, Architecture); a module imports only from its layer or below."""
FACE = len(LAYERS)
"""Rank of the public face ``scara_pin/__init__.py`` and of ``python -m scara_pin``: above all."""


def modules(src: Path) -> dict[str, Path]:
    """Dotted name -> file of every module of the package at ``src``."""
    out = {}
    for path in sorted(src.rglob("*.py")):
        parts = [src.name, *path.relative_to(src).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def rank(name: str) -> int | None:
    """Layer index of a module, ``FACE`` for the face, ``None`` if it is in no declared layer."""
    parts = name.split(".")
    if parts[1:] in ([], ["__main__"]):
        return FACE
    return LAYERS.index(parts[1]) if parts[1] in LAYERS and len(parts) >= 2 else None


def imports(name: str, path: Path, known: dict[str, Path]) -> set[str]:
    """The package modules that module ``name`` imports, anywhere in its body."""
    is_package = path.name == "__init__.py"
    base = name.split(".") if is_package else name.split(".")[:-1]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == base[0])
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                stem = base[: len(base) - node.level + 1]
                target = ".".join(stem + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != base[0]:
                continue
            for alias in node.names:  # from pkg import submodule, or from module import name
                sub = f"{target}.{alias.name}"
                out.add(sub if sub in known else target)
    out.discard(name)
    return out


def violations(src: Path) -> list[str]:
    """Every module outside the layers, upward import and import cycle of the package at ``src``."""
    known = modules(src)
    graph = {name: imports(name, path, known) for name, path in known.items()}
    problems = [f"{name}: in no layer of {LAYERS}" for name in graph if rank(name) is None]
    for name, targets in graph.items():
        for target in sorted(targets):
            low, high = rank(name), rank(target)
            if low is not None and high is not None and high > low:
                problems.append(f"{name} imports {target} from a higher layer")
    state: dict[str, int] = {}  # 1 on the current path, 2 done

    def visit(name: str, path: list[str]) -> None:
        state[name] = 1
        for target in sorted(graph[name]):
            if state.get(target) == 1:
                cycle = [*path[path.index(target) :], target]
                problems.append("import cycle: " + " -> ".join(cycle))
            elif target in graph and target not in state:
                visit(target, [*path, target])
        state[name] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [name])
    return problems


def test_every_module_sits_in_a_layer_and_imports_only_downwards_without_cycles() -> None:
    assert len(modules(SRC)) > 40
    assert violations(SRC) == []


def test_every_layer_is_a_subpackage_with_modules() -> None:
    for layer in LAYERS:
        assert (SRC / layer / "__init__.py").is_file(), layer
        assert len(list((SRC / layer).glob("*.py"))) >= 2, layer


@pytest.mark.parametrize(
    ("files", "expected"),
    [
        ({"core/a.py": "from ..sim import b\n", "sim/b.py": ""}, "scara_pin.core.a imports scara_pin.sim.b"),
        ({"core/a.py": "def f():\n    from ..cli.c import x\n", "cli/c.py": ""}, "from a higher layer"),
        ({"core/a.py": "from .b import x\n", "core/b.py": "from . import a\n"}, "import cycle"),
        ({"thesis/a.py": "from scara_pin import load_robot\n"}, "scara_pin.thesis.a imports scara_pin "),
        ({"extra.py": ""}, "scara_pin.extra: in no layer"),
        (
            {"sim/a.py": "from ..core.b import x\nimport scara_pin.sim.c\n", "core/b.py": "", "sim/c.py": ""},
            None,
        ),
    ],
)
def test_the_checker_finds_each_kind_of_violation(
    tmp_path: Path, files: dict[str, str], expected: str | None
) -> None:
    src = tmp_path / PACKAGE
    for rel, text in {"__init__.py": "", **files}.items():
        path = src / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        (path.parent / "__init__.py").touch()
        path.write_text(text, encoding="utf-8")
    found = violations(src)
    if expected is None:
        assert found == []
    else:
        assert any(expected in problem for problem in found), found
