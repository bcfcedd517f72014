"""The notebooks in ``notebooks/`` run top to bottom, headless, and are stored clean.

Each notebook is executed with nbclient in a fresh ``python3`` kernel (ipykernel, this
interpreter), in an empty temporary working directory; any cell that raises fails the test.
The notebooks assert their own results (thesis reproduction, errata sizes, FLL agreement, the
meshcat server being gone after ``close()``), so this is also an integration test.

Time budget: CELL_TIMEOUT per cell and NOTEBOOK_BUDGET per notebook, room for a slow CI runner
(``pytest --durations=0 tests/test_notebooks.py`` gives each notebook's time; 06, with its
tuning run and Dask sweep, and 07, the symbolic audit, are the longest). The executions are
marked ``slow`` (``pytest -m "not slow"`` skips them; the checks of the stored notebooks still run).

Needs the test extra: nbclient, nbformat, ipykernel, pyfuzzylite for notebooks 02 and 09, dask and
scipy for notebook 06, sympy for notebook 07.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import os
import re
import sys
import time
from pathlib import Path
from typing import Any

import pytest


def _require(name: str) -> Any:
    """Import ``name``; in CI, which installs the test extra, a missing module fails instead of skipping."""
    return importlib.import_module(name) if os.environ.get("CI") == "true" else pytest.importorskip(name)


nbformat = _require("nbformat")
nbclient = _require("nbclient")

REPO = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))
EXPECTED = [
    "01_model_and_errata",
    "02_tsk_controller",
    "03_thesis_reproduction",
    "04_robustness",
    "05_playback",
    "06_tuning_and_sweeps",
    "07_symbolic_audit",
    "08_any_robot",
    "09_adaptive_and_fis",
    "10_reproduction",
]
FIGURES = {
    "01_model_and_errata": 2,
    "02_tsk_controller": 4,
    "03_thesis_reproduction": 3,
    "04_robustness": 5,
    "06_tuning_and_sweeps": 2,
    "08_any_robot": 3,
    "09_adaptive_and_fis": 2,
    "10_reproduction": 2,
}
"""Figures (``image/png`` outputs) each notebook must display."""

CONCLUDED = ("03_thesis_reproduction", "04_robustness")
"""Notebooks whose every section ends with a computed conclusion (a printed f-string)."""

CELL_TIMEOUT = 180
"""Seconds one cell may run before the test fails."""
NOTEBOOK_BUDGET = 120.0
"""Seconds one notebook may take, kernel start included (about 4x the slowest measured)."""

IDS = [p.stem for p in NOTEBOOKS]


def read(path: Path) -> Any:
    return nbformat.read(path, as_version=4)


def code_of(cell: Any) -> str:
    """Source of a code cell with IPython magics (``%...``, ``!...``) commented out."""
    return "\n".join(
        "# " + line if line.lstrip().startswith(("%", "!")) else line for line in cell.source.splitlines()
    )


def test_the_kernel_runs_this_interpreter() -> None:
    """jupyter_client replaces a bare ``python`` / ``python3`` in the kernel spec by sys.executable."""
    spec = _require("jupyter_client.kernelspec").KernelSpecManager().get_kernel_spec("python3")
    assert spec.argv[0] in {"python", "python3", f"python{sys.version_info[0]}", sys.executable}, spec.argv


def test_the_notebooks_are_there() -> None:
    assert [p.stem for p in NOTEBOOKS] == EXPECTED
    assert not (REPO / "notebooks" / ".gitkeep").exists()


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_stored_without_outputs(path: Path) -> None:
    nb = read(path)
    nbformat.validate(nb)
    for i, cell in enumerate(nb.cells):
        assert "execution" not in cell.metadata, f"cell {i} keeps execution timings"
        if cell.cell_type == "code":
            assert cell.outputs == [], f"cell {i} has stored outputs"
            assert cell.execution_count is None, f"cell {i} has an execution count"
    assert set(nb.metadata) <= {"kernelspec", "language_info"}
    assert nb.metadata["kernelspec"]["name"] == "python3"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_first_cell_states_what_it_shows(path: Path) -> None:
    first = read(path).cells[0]
    assert first.cell_type == "markdown"
    assert re.match(rf"# {path.stem[:2]} — \S", first.source), first.source[:80]
    assert "**What this notebook shows.**" in first.source


def sections(nb: Any) -> list[list[Any]]:
    """The cells of each ``## `` section (from its heading to the next)."""
    out: list[list[Any]] = []
    for cell in nb.cells:
        if cell.cell_type == "markdown" and cell.source.startswith("## "):
            out.append([])
        if out:
            out[-1].append(cell)
    return out


@pytest.mark.parametrize("name", CONCLUDED)
def test_every_section_ends_with_a_computed_conclusion(name: str) -> None:
    """The last code cell of each section prints 'Conclusion: ...' from an f-string (no fixed number)."""
    found = sections(read(REPO / "notebooks" / f"{name}.ipynb"))
    assert len(found) >= 3
    for cells in found:
        last = [c for c in cells if c.cell_type == "code"][-1]
        calls = [
            n
            for n in ast.walk(ast.parse(code_of(last)))
            if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "print"
        ]
        texts = [ast.unparse(n.args[0]) for n in calls if n.args]
        assert any(t.startswith("f'Conclusion: ") or t.startswith('f"Conclusion: ') for t in texts), cells[
            0
        ].source
        fixed = re.findall(r"(?<![{\w.])\d+\.\d+e-?\d+|(?<![{\w.])0\.0\d+", " ".join(texts))
        assert fixed == [], f"numbers written into the conclusion: {fixed}"


def _is_submodule(module: str, name: str) -> bool:
    if module.split(".")[0] != "scara_pin" or not hasattr(importlib.import_module(module), "__path__"):
        return False  # only a package has submodules
    return importlib.util.find_spec(f"{module}.{name}") is not None


def _check_public(module: str, name: str) -> None:
    """Fail unless ``module.name`` is public: no ``_`` parts, listed in ``__all__`` or a submodule."""
    assert not any(part.startswith("_") for part in (*module.split("."), name)), f"{module}.{name}"
    public = set(getattr(importlib.import_module(module), "__all__", ()))
    assert name in public or _is_submodule(module, name), f"{module}.{name} is not in {module}.__all__"


def _module_bindings(tree: ast.AST) -> dict[str, str]:
    """Names bound to scara_pin modules by the imports in ``tree``; every import is checked public."""
    bound: dict[str, str] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "scara_pin":
                    if "." in alias.name:
                        _check_public(*alias.name.rsplit(".", 1))
                    bound[alias.asname or "scara_pin"] = alias.name if alias.asname else "scara_pin"
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "scara_pin":
            for alias in node.names:
                _check_public(node.module or "", alias.name)
                if _is_submodule(node.module or "", alias.name):
                    bound[alias.asname or alias.name] = f"{node.module}.{alias.name}"
    return bound


def check_public_api(tree: ast.AST) -> None:
    """Fail on a use of scara_pin beyond its public API (``__all__``), or of any ``._private`` name."""
    modules = _module_bindings(tree)
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            assert not (node.attr.startswith("_") and not node.attr.endswith("__")), f"private .{node.attr}"
            if isinstance(node.value, ast.Name) and node.value.id in modules:
                _check_public(modules[node.value.id], node.attr)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_only_the_public_api_is_used(path: Path) -> None:
    cells = [c for c in read(path).cells if c.cell_type == "code"]
    tree = ast.parse("\n\n".join(code_of(c) for c in cells))
    imports = [n for n in ast.walk(tree) if isinstance(n, ast.Import | ast.ImportFrom)]
    assert any("scara_pin" in ast.unparse(n) for n in imports), "the notebook does not use scara_pin"
    check_public_api(tree)


@pytest.mark.parametrize(
    "code",
    [
        "from scara_pin.fuzzy.tsk import _FastTables",
        "from scara_pin.thesis.validation import DIFFER_ATOL",  # public-looking, but not in __all__
        "import scara_pin.sim.simulation as sim\nsim.metadata",
        "from scara_pin import closed_form as cf\ncf._trig",
        "import scara_pin\nscara_pin.load_robot()._pool",
    ],
)
def test_the_public_api_check_catches_private_use(code: str) -> None:
    with pytest.raises(AssertionError):
        check_public_api(ast.parse(code))


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_notebook_executes(path: Path, tmp_path: Path) -> None:
    nb = read(path)
    client = nbclient.NotebookClient(
        nb, timeout=CELL_TIMEOUT, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    start = time.perf_counter()
    client.execute()  # raises CellExecutionError on the first failing cell
    elapsed = time.perf_counter() - start
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    figures = sum("image/png" in o.get("data", {}) for o in outputs)
    assert figures == FIGURES.get(path.stem, 0), f"{figures} figures displayed"
    if path.stem in CONCLUDED:
        said = [o.text for o in outputs if o.output_type == "stream" and o.text.startswith("Conclusion: ")]
        assert len(said) == len(sections(nb)), said
    assert list(tmp_path.iterdir()) == [], "a notebook left files in its working directory"
    assert elapsed < NOTEBOOK_BUDGET, f"{path.name} took {elapsed:.0f} s"
    if os.environ.get("SCARA_PIN_EXECUTED_NOTEBOOKS"):  # the docs build renders these outputs
        nbformat.write(nb, Path(os.environ["SCARA_PIN_EXECUTED_NOTEBOOKS"]) / path.name)


def test_the_notebooks_extra_installs_jupyterlab() -> None:
    tomllib = importlib.import_module("tomllib") if sys.version_info >= (3, 11) else _require("tomli")
    extras = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"][
        "optional-dependencies"
    ]
    names = {re.split(r"[<>=\[;! ]", req, maxsplit=1)[0] for req in extras["notebooks"]}
    assert {"jupyterlab", "ipykernel", "matplotlib"} <= names


def test_the_noise_section_compares_the_steady_window() -> None:
    """Notebook 04's noise section sets noisy runs beside noise-free ones over t ≥ STEADY_FROM."""
    noise = next(
        s for s in sections(read(REPO / "notebooks" / "04_robustness.ipynb")) if "noise" in s[0].source
    )
    code = "\n".join(code_of(c) for c in noise if c.cell_type == "code")
    assert "STEADY_FROM" in code and "noise_std=" in code and "clean" in code
