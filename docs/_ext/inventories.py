"""Intersphinx inventories for Python, NumPy, SciPy and matplotlib, written without network.

CI and many build machines reach package registries only, so the ``objects.inv`` files of the
four projects cannot be downloaded at build time. This module writes equivalent inventories
from the *installed* packages instead: every public name that the project's own Sphinx site
documents at a regular address is listed with that address, in the project's URL layout:

- Python: built-in functions and types, exceptions, constants, and the public names of the
  standard-library modules that ``scara_pin`` imports (``library/<module>.html#<name>``);
- NumPy: the ``numpy`` namespace (``reference/generated/numpy.<name>.html``; scalar types on
  ``reference/arrays.scalars.html``), ``numpy.typing`` and ``numpy.random``'s generator page;
- SciPy: the functions and classes of its public subpackages that ``scara_pin`` uses
  (``reference/generated/scipy.<sub>.<name>.html``);
- matplotlib: ``Figure``, ``Axes`` and ``Line2D`` and the ``pyplot`` functions
  (``api/_as_gen/<name>.html``).

Links point at the projects' online documentation; resolving them needs no network, following
them does. A package that is not installed gets no inventory (its names stay plain text).
"""

from __future__ import annotations

import ast
import builtins
import importlib
import inspect
import sys
import zlib
from collections.abc import Iterable, Iterator
from pathlib import Path
from types import ModuleType

Entry = tuple[str, str, str]
"""(name, ``domain:role``, URI relative to the project's base URL)."""

BASES = {
    "python": ("Python", "https://docs.python.org/3/"),
    "numpy": ("NumPy", "https://numpy.org/doc/stable/"),
    "scipy": ("SciPy", "https://docs.scipy.org/doc/scipy/"),
    "matplotlib": ("Matplotlib", "https://matplotlib.org/stable/"),
}

# Built-in types documented in stdtypes.html rather than functions.html (Python docs layout).
_STDTYPES = {"bytes", "dict", "frozenset", "list", "memoryview", "range", "set", "str", "tuple"}
_CONSTANTS = {"None", "True", "False", "Ellipsis", "NotImplemented"}
_SCIPY_SUBPACKAGES = ("scipy.optimize", "scipy.integrate", "scipy.stats", "scipy.interpolate", "scipy.linalg")


def _public(module: ModuleType) -> Iterator[tuple[str, object]]:
    names = getattr(module, "__all__", None) or [n for n in vars(module) if not n.startswith("_")]
    for name in names:
        try:
            yield name, getattr(module, name)
        except AttributeError:
            continue


def _role(obj: object) -> str:
    if inspect.isclass(obj):
        return "py:exception" if issubclass(obj, BaseException) else "py:class"
    if inspect.ismodule(obj):
        return "py:module"
    if callable(obj):
        return "py:function"
    return "py:data"


def stdlib_imports(package_dir: Path) -> set[str]:
    """Standard-library modules imported anywhere in the package's sources."""
    modules: set[str] = set()
    for path in package_dir.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                modules.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                modules.add(node.module)
    return {m for m in modules if m.split(".")[0] in sys.stdlib_module_names and m != "__future__"}


def python_entries(modules: Iterable[str]) -> Iterator[Entry]:
    """Built-ins and the public names of ``modules``, at their python.org addresses."""
    for name, obj in vars(builtins).items():
        if name.startswith("_"):
            continue
        if name in _CONSTANTS:
            yield name, "py:data", f"library/constants.html#{name}"
        elif inspect.isclass(obj) and issubclass(obj, BaseException):
            yield name, "py:exception", f"library/exceptions.html#{name}"
        elif inspect.isclass(obj):
            page = "stdtypes" if name in _STDTYPES else "functions"
            yield name, "py:class", f"library/{page}.html#{name}"
        elif callable(obj):
            yield name, "py:function", f"library/functions.html#{name}"
    for module_name in sorted(modules):
        module = importlib.import_module(module_name)
        page = f"library/{module_name.lower()}.html"
        yield module_name, "py:module", f"{page}#module-{module_name}"
        for name, obj in _public(module):
            foreign = inspect.ismodule(obj) or getattr(obj, "__module__", module_name) not in {
                module_name,
                None,
            }
            if foreign and not (module_name == "typing" or module_name.startswith("collections")):
                continue  # re-exported from elsewhere (e.g. os.path's names in os): documented there
            full = f"{module_name}.{name}"
            yield full, _role(obj), f"{page}#{full}"
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if not attr.startswith("_") and callable(member):
                        yield f"{full}.{attr}", "py:method", f"{page}#{full}.{attr}"


def numpy_entries() -> Iterator[Entry]:
    """List the ``numpy`` namespace, ``numpy.typing`` and the random generator, at numpy.org."""
    import numpy as np
    import numpy.random
    import numpy.typing

    yield "numpy", "py:module", "reference/index.html#module-numpy"
    for name, obj in _public(np):
        full = f"numpy.{name}"
        if inspect.isclass(obj) and issubclass(obj, np.generic):
            yield full, "py:class", f"reference/arrays.scalars.html#{full}"
        elif inspect.isclass(obj) or callable(obj):
            yield full, _role(obj), f"reference/generated/{full}.html#{full}"
    for name in numpy.typing.__all__:
        yield f"numpy.typing.{name}", "py:data", f"reference/typing.html#numpy.typing.{name}"
    yield "numpy.random.Generator", "py:class", "reference/random/generator.html#numpy.random.Generator"
    rng = "numpy.random.default_rng"
    yield rng, "py:function", f"reference/random/generator.html#{rng}"
    for name, obj in vars(numpy.random.Generator).items():
        if not name.startswith("_") and callable(obj):
            full = f"numpy.random.Generator.{name}"
            yield full, "py:method", f"reference/random/generated/{full}.html#{full}"


def scipy_entries() -> Iterator[Entry]:
    """Functions and classes of SciPy's public subpackages, at docs.scipy.org."""
    for sub in _SCIPY_SUBPACKAGES:
        module = importlib.import_module(sub)
        yield sub, "py:module", f"reference/{sub.split('.')[1]}.html#module-{sub}"
        for name, obj in _public(module):
            if inspect.isclass(obj) or inspect.isfunction(obj):
                full = f"{sub}.{name}"
                yield full, _role(obj), f"reference/generated/{full}.html#{full}"


def matplotlib_entries() -> Iterator[Entry]:
    """List the figure, axes and line classes and the pyplot functions, at matplotlib.org."""
    import matplotlib.pyplot as plt

    for full in ("matplotlib.figure.Figure", "matplotlib.axes.Axes", "matplotlib.lines.Line2D"):
        yield full, "py:class", f"api/_as_gen/{full}.html#{full}"
    for name, obj in _public(plt):
        if inspect.isfunction(obj) and obj.__module__ == "matplotlib.pyplot":
            full = f"matplotlib.pyplot.{name}"
            yield full, "py:function", f"api/_as_gen/{full}.html#{full}"


def write_inventory(path: Path, project: str, version: str, entries: Iterable[Entry]) -> int:
    """Write ``entries`` as a Sphinx version-2 ``objects.inv``; returns the number of entries."""
    unique = sorted(set(entries))
    lines = "".join(f"{name} {role} 1 {uri} -\n" for name, role, uri in unique)
    header = (
        "# Sphinx inventory version 2\n"
        f"# Project: {project}\n"
        f"# Version: {version}\n"
        "# The remainder of this file is compressed using zlib.\n"
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(header.encode() + zlib.compress(lines.encode()))
    return len(unique)


def build_inventories(directory: Path, package_dir: Path) -> dict[str, tuple[str, str]]:
    """Write the inventories of the installed projects; the ``intersphinx_mapping`` for them."""
    producers = {
        "python": lambda: python_entries(stdlib_imports(package_dir)),
        "numpy": numpy_entries,
        "scipy": scipy_entries,
        "matplotlib": matplotlib_entries,
    }
    mapping: dict[str, tuple[str, str]] = {}
    for key, produce in producers.items():
        project, base = BASES[key]
        try:
            version = sys.version.split()[0] if key == "python" else importlib.import_module(key).__version__
            entries = list(produce())
        except ImportError:
            continue
        path = directory / f"{key}.inv"
        write_inventory(path, project, version, entries)
        mapping[key] = (base, str(path))
    return mapping
