"""The API reference, generated from the package itself, and the check that it is documented.

Every public module of ``scara_pin`` (found by walking the package, so modules that other
engineers add appear by themselves) gets a page; every name in a module's ``__all__`` gets a
page of its own through autosummary, once, under the module that defines it (a name that a
module only re-exports, such as ``scara_pin.load_robot``, links to that page). A public name
without a docstring, or a public method or property of a public class without one, is a build
warning, so ``sphinx -W`` fails.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

from sphinx.errors import PycodeError
from sphinx.pycode import ModuleAnalyzer

PACKAGE = "scara_pin"


@dataclass
class ModuleEntry:
    """One public module: the names it defines and the names it re-exports."""

    name: str
    module: ModuleType
    defined: list[str] = field(default_factory=list)
    reexported: dict[str, str] = field(default_factory=dict)  # name -> canonical full name


def public_modules(package: str = PACKAGE) -> list[ModuleType]:
    """Return the package and every module under it with no ``_``-prefixed part, in dotted order."""
    root = importlib.import_module(package)
    modules = [root]
    for info in pkgutil.walk_packages(root.__path__, f"{package}."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            modules.append(importlib.import_module(info.name))
    return sorted(modules, key=lambda m: m.__name__)


def exported(module: ModuleType) -> list[str]:
    """Return the module's public names: its ``__all__``, without dunders (``__version__``)."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [
            n
            for n, obj in vars(module).items()
            if not n.startswith("_") and getattr(obj, "__module__", None) == module.__name__
        ]
    return [n for n in names if not (n.startswith("__") and n.endswith("__"))]


def catalogue(package: str = PACKAGE) -> list[ModuleEntry]:
    """Each public module with its names, every object assigned one canonical home module.

    The home of a class or function is its ``__module__`` when that module exports it;
    otherwise (data, or a name defined in a private module) the most specific public module
    that exports it.
    """
    entries = [ModuleEntry(m.__name__, m) for m in public_modules(package)]
    exporters: dict[tuple[int, str], tuple[object, list[str]]] = {}
    for entry in entries:
        for name in exported(entry.module):
            obj = getattr(entry.module, name)
            exporters.setdefault((id(obj), name), (obj, []))[1].append(entry.name)
    homes: dict[tuple[int, str], str] = {}
    for key, (obj, modules) in exporters.items():
        owner = getattr(obj, "__module__", None)
        if owner not in modules:  # data: the module that assigns it, else the most specific
            assigning = [m for m in modules if key[1] in _assigned(m)]
            owner = max(assigning or modules, key=lambda m: (m.count("."), m))
        homes[key] = owner
    for entry in entries:
        for name in exported(entry.module):
            home = homes[(id(getattr(entry.module, name)), name)]
            if home == entry.name:
                entry.defined.append(name)
            else:
                entry.reexported[name] = f"{home}.{name}"
    return entries


def _assigned(module_name: str) -> set[str]:
    """Names bound by top-level assignments in the module's source."""
    tree = ast.parse(inspect.getsource(importlib.import_module(module_name)))
    names: set[str] = set()
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else [getattr(node, "target", None)]
        names.update(t.id for t in targets if isinstance(t, ast.Name))
    return names


def _title(text: str) -> str:
    return f"{text}\n{'=' * len(text)}\n"


def _relative(full: str, module: str) -> str:
    """``full`` as autosummary wants it on ``module``'s page (relative below that module)."""
    return full[len(module) + 1 :] if full.startswith(f"{module}.") else full


def module_page(entry: ModuleEntry) -> str:
    """Return the reST of one module's page: its docstring, then the table of its names."""
    lines = [
        _title(f"``{entry.name}``"),
        f".. automodule:: {entry.name}\n   :no-members:\n",
    ]
    if entry.defined:
        lines.append(".. autosummary::\n   :toctree: generated\n   :nosignatures:\n")
        lines += [f"   {name}" for name in entry.defined]
        lines.append("")
    if entry.reexported:
        lines.append("Also available here (documented where they are defined):\n")
        lines.append(".. autosummary::\n   :nosignatures:\n")
        lines += [f"   {_relative(full, entry.name)}" for full in entry.reexported.values()]
        lines.append("")
    return "\n".join(lines) + "\n"


def index_page(entries: list[ModuleEntry]) -> str:
    """Return the reST of the API reference's index: one line per module with its summary."""
    lines = [
        _title("API reference"),
        "Generated from the docstrings of every public module of ``scara_pin``; each name in a",
        "module's ``__all__`` has a page. The package's own face (``import scara_pin``) is the",
        "first entry.\n",
        ".. autosummary::\n   :nosignatures:\n",
    ]
    lines += [f"   {e.name}" for e in entries]
    lines += ["", ".. toctree::", "   :hidden:", ""]
    lines += [f"   {e.name}" for e in entries]
    return "\n".join(lines) + "\n"


def write_api_pages(directory: Path, package: str = PACKAGE) -> list[ModuleEntry]:
    """(Re)write ``directory`` with the index and one page per public module."""
    entries = catalogue(package)
    directory.mkdir(parents=True, exist_ok=True)
    wanted = {"index.rst": index_page(entries)}
    wanted.update({f"{e.name}.rst": module_page(e) for e in entries})
    for stale in directory.glob("*.rst"):
        if stale.name not in wanted:
            stale.unlink()
    pages = {f"{e.name}.{name}.rst" for e in entries for name in e.defined}
    for stale in (directory / "generated").glob("*.rst"):
        if stale.name not in pages:  # a name that was renamed or removed: autosummary keeps it
            stale.unlink()
    for name, text in wanted.items():
        path = directory / name
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")  # untouched files keep Sphinx's cache valid
    return entries


def _has_doc(obj: object) -> bool:
    doc = obj.__doc__ if inspect.isclass(obj) else inspect.getdoc(obj)
    if inspect.isclass(obj):
        doc = vars(obj).get("__doc__")
        if doc and doc.startswith(f"{obj.__name__}("):  # the signature dataclasses fill in
            doc = None
    return bool(doc and doc.strip())


def _attribute_docs(module_name: str) -> set[str]:
    try:
        analyzer = ModuleAnalyzer.for_module(module_name)
    except PycodeError:
        return set()
    return {name for (scope, name) in analyzer.find_attr_docs() if scope == ""}


def undocumented(entries: list[ModuleEntry]) -> list[str]:
    """Public names (and public members of public classes) that have no docstring."""
    missing: list[str] = []
    for entry in entries:
        if not (entry.module.__doc__ or "").strip():
            missing.append(f"{entry.name} (module)")
        attribute_docs = _attribute_docs(entry.name)
        for name in entry.defined:
            obj = getattr(entry.module, name)
            full = f"{entry.name}.{name}"
            if inspect.isclass(obj) or inspect.isroutine(obj):
                if not _has_doc(obj):
                    missing.append(full)
            elif name not in attribute_docs:
                missing.append(f"{full} (add a docstring below the assignment)")
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    target = member.fget if isinstance(member, property) else member
                    if isinstance(target, staticmethod | classmethod):
                        target = target.__func__
                    if inspect.isfunction(target) and not _has_doc(target):
                        missing.append(f"{full}.{attr}")
    return missing
