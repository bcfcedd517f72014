"""The notebooks of ``notebooks/`` as pages with their outputs, never outputs kept in git.

Before the build, each notebook is copied into ``docs/notebooks/`` (not tracked) executed:

1. if ``SCARA_PIN_EXECUTED_NOTEBOOKS`` names a directory holding a copy that the test run
   executed (``tests/test_notebooks.py`` writes one there when the variable is set) and its
   cells' sources equal the notebook's, that copy is used, so CI executes each notebook once;
2. else a copy executed by an earlier build with the same notebook and the same package
   sources (a cache in the doctree directory) is used;
3. else the notebook is executed here, as the tests do: nbclient, a fresh ``python3`` kernel,
   an empty temporary working directory, any failing cell failing the build.

Outputs that only work while the kernel runs — the live meshcat viewer's iframe of its
loopback server — are replaced by a note, so that a page opens with no network request.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import tempfile
import time
from pathlib import Path
from typing import Any

import nbformat

ENV_EXECUTED = "SCARA_PIN_EXECUTED_NOTEBOOKS"
CELL_TIMEOUT = 300
LIVE = re.compile(r"""<iframe[^>]*\ssrc=["']https?://""", re.IGNORECASE)
LIVE_NOTE = (
    "[live viewer: an iframe of the loopback meshcat server, shown while the kernel runs; "
    "the static page keeps the offline animation below]"
)


def _sources(nb: Any) -> list[tuple[str, str]]:
    return [(c.cell_type, c.source) for c in nb.cells]


def _key(path: Path, package_dir: Path) -> str:
    digest = hashlib.sha256(path.read_bytes())
    for source in sorted(package_dir.rglob("*")):
        if source.is_file() and "__pycache__" not in source.parts:
            digest.update(source.relative_to(package_dir).as_posix().encode())
            digest.update(source.read_bytes())
    return digest.hexdigest()[:16]


def _execute(nb: Any) -> Any:
    import nbclient

    with tempfile.TemporaryDirectory() as tmp:
        client = nbclient.NotebookClient(
            nb, timeout=CELL_TIMEOUT, kernel_name="python3", resources={"metadata": {"path": tmp}}
        )
        client.execute()
    return nb


def strip_live_outputs(nb: Any) -> int:
    """Replace outputs that embed a live server (``<iframe src="http...">``); count them."""
    replaced = 0
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        for i, output in enumerate(cell.outputs):
            html = output.get("data", {}).get("text/html", "")
            if LIVE.search("".join(html) if isinstance(html, list) else html):
                cell.outputs[i] = nbformat.v4.new_output("stream", name="stdout", text=LIVE_NOTE + "\n")
                replaced += 1
    return replaced


def prepare(notebooks: Path, target: Path, cache: Path, package_dir: Path, log: Any) -> list[str]:
    """Write each executed notebook into ``target``; the page names (stems), in order."""
    target.mkdir(parents=True, exist_ok=True)
    cache.mkdir(parents=True, exist_ok=True)
    executed_dir = Path(os.environ[ENV_EXECUTED]) if os.environ.get(ENV_EXECUTED) else None
    stems = []
    for path in sorted(notebooks.glob("*.ipynb")):
        source = nbformat.read(path, as_version=4)
        cached = cache / f"{path.stem}-{_key(path, package_dir)}.ipynb"
        from_tests = executed_dir / path.name if executed_dir else None
        tested = from_tests is not None and from_tests.is_file()
        if tested and _sources(nbformat.read(from_tests, 4)) == _sources(source):
            nb, how = nbformat.read(from_tests, as_version=4), f"executed by the tests ({from_tests})"
        elif cached.is_file():
            nb, how = nbformat.read(cached, as_version=4), "cached"
        else:
            start = time.perf_counter()
            nb = _execute(source)
            how = f"executed in {time.perf_counter() - start:.1f} s"
            for stale in cache.glob(f"{path.stem}-*.ipynb"):
                stale.unlink()
            nbformat.write(nb, cached)
        strip_live_outputs(nb)
        text = json.dumps(nb, indent=1, ensure_ascii=False, sort_keys=True) + "\n"
        out = target / path.name
        if not out.is_file() or out.read_text(encoding="utf-8") != text:
            out.write_text(text, encoding="utf-8")
        log.info(f"notebook {path.name}: {how}")
        stems.append(path.stem)
    for stale in target.glob("*.ipynb"):
        if stale.stem not in stems:
            stale.unlink()
    return stems
