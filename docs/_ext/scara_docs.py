"""Sphinx extension that assembles the generated parts of the scara_pin site.

At ``config-inited`` (before Sphinx looks for source files):

- the API reference pages under ``docs/api/`` from the package (:mod:`api_pages`), and a
  warning naming every public name without a docstring;
- intersphinx inventories of the installed Python, NumPy, SciPy and matplotlib, written
  offline (:mod:`inventories`) and set as ``intersphinx_mapping``;
- the executed notebooks under ``docs/notebooks/`` (:mod:`notebook_pages`);
- README's main job run for real: its printed table, its figure and its playback page
  (``thesis_tracking.html`` at the site's root).

At ``source-read``, two markers keep the site whole while other engineers add generated
Markdown to ``docs/`` (``errata.md``, ``reproduction.md``, ...), each rendered as its own page
so that its relative images and links work as they do on the repository's web view:

- ``<!-- toctree-if-present: PATH how to make it -->`` becomes a toctree entry for ``PATH``
  (relative to ``docs/``) when the file exists, else a note saying how to generate it;
- ``<!-- reports -->`` becomes a toctree of every other top-level ``docs/*.md``, so a new
  report is on the site (and not an orphan page failing ``-W``) without editing it.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import api_pages
import inventories
import notebook_pages
from sphinx.application import Sphinx
from sphinx.config import Config
from sphinx.errors import ExtensionError
from sphinx.util import logging

LOG = logging.getLogger(__name__)
DOCS = Path(__file__).resolve().parents[1]
REPO = DOCS.parent
PRESENT = re.compile(r"^<!-- toctree-if-present: (?P<path>\S+)(?: (?P<how>.*?))? -->$", re.MULTILINE)
BACKTICKS = re.compile(r"((?::[\w:.+-]+:)?``.*?``|(?::[\w:.+-]+:)?`[^`]*`_{0,2})")
"""Inline literals, roles and interpreted text: kept as written by :func:`escape_bars`."""
REPORTS = re.compile(r"^<!-- reports -->$", re.MULTILINE)
SITE_PAGES = {"index.md", "getting-started.md", "notebooks.md"}
"""The top-level pages of the site itself; any other ``docs/*.md`` is a report page."""
MAIN_JOB = (
    "track",
    "--scenario",
    "thesis",
    "--controller",
    "fuzzy-ct",
    "--compare",
    "--plot",
    "thesis_tracking.png",
    "--html",
    "thesis_tracking.html",
)
"""README's main job, the arguments after ``scara-pin``."""


def _package_dir() -> Path:
    import scara_pin

    return Path(scara_pin.__file__).resolve().parent


def run_main_job(directory: Path) -> None:
    """Run README's main job (``scara-pin track ...``) in ``directory``; keep what it printed.

    Writes ``output.txt`` (stdout, then stderr), ``thesis_tracking.png`` and
    ``thesis_tracking.html``. A failing run fails the build with its output.
    """
    directory.mkdir(parents=True, exist_ok=True)
    run = subprocess.run(
        [sys.executable, "-m", "scara_pin", *MAIN_JOB],
        cwd=directory,
        capture_output=True,
        text=True,
        check=False,
    )
    if run.returncode != 0:
        raise ExtensionError(f"scara-pin {' '.join(MAIN_JOB)} failed ({run.returncode}):\n{run.stderr}")
    (directory / "output.txt").write_text(run.stdout + run.stderr, encoding="utf-8")


def on_config_inited(app: Sphinx, config: Config) -> None:
    """Generate the API pages, inventories, notebooks and the main job's output; check docstrings."""
    generated = DOCS / "_generated"  # not tracked; outside any output directory
    entries = api_pages.write_api_pages(DOCS / "api")
    missing = api_pages.undocumented(entries)
    if missing:
        LOG.warning(
            "public names without a docstring (document them, or make them private):\n  %s",
            "\n  ".join(missing),
            type="scara_docs",
            subtype="undocumented",
        )
    config.intersphinx_mapping = inventories.build_inventories(generated / "inventories", _package_dir())
    notebook_pages.prepare(
        REPO / "notebooks", DOCS / "notebooks", generated / "notebook-cache", _package_dir(), LOG
    )
    run_main_job(generated / "main-job")
    extra = generated / "extra"  # copied to the site's root as they are
    extra.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(generated / "main-job" / "thesis_tracking.html", extra / "thesis_tracking.html")
    config.html_extra_path = [*config.html_extra_path, str(extra)]


def _claimed() -> set[str]:
    """Report pages (``docs/*.md``) that a page's ``toctree-if-present`` marker places."""
    claimed: set[str] = set()
    for page in DOCS.rglob("*.md"):
        if "_build" not in page.parts and "_generated" not in page.parts:
            claimed.update(m["path"] for m in PRESENT.finditer(page.read_text(encoding="utf-8")))
    return claimed


def reports() -> list[str]:
    """Top-level ``docs/*.md`` written by scripts or other engineers, not placed by a marker."""
    return sorted(p.name for p in DOCS.glob("*.md") if p.name not in SITE_PAGES | _claimed())


def on_source_read(app: Sphinx, docname: str, source: list[str]) -> None:
    """Expand the ``toctree-if-present`` and ``reports`` markers (see the module docstring)."""

    def present(match: re.Match[str]) -> str:
        if (DOCS / match["path"]).is_file():
            return f"```{{toctree}}\n:maxdepth: 1\n\n/{Path(match['path']).with_suffix('').as_posix()}\n```"
        how = match["how"] or "it is generated by the scripts in `scripts/`"
        return f"```{{note}}\n`docs/{match['path']}` is not in this tree yet: {how}.\n```"

    def listing(_: re.Match[str]) -> str:
        pages = reports()
        if not pages:
            return ""
        entries = "\n".join(f"/{Path(p).stem}" for p in pages)
        return f"```{{toctree}}\n:maxdepth: 1\n:caption: Reports\n\n{entries}\n```"

    source[0] = REPORTS.sub(listing, PRESENT.sub(present, source[0]))


def escape_bars(text: str) -> str:
    """Escape ``|`` outside backtick spans: ``max |e|`` means an absolute value here.

    reST reads ``|name|`` as a substitution reference, and this project defines none, so in
    docstrings every bar outside ````literals````, ```roles``` and tables is a plain bar.
    Lines that start with ``|`` or ``+`` (line blocks, grid tables) are left as they are.
    """
    if text.lstrip().startswith(("|", "+")):
        return text
    parts = BACKTICKS.split(text)  # odd indices: the backtick spans
    return "".join(part if i % 2 else part.replace("|", r"\|") for i, part in enumerate(parts))


def on_docstring(app: Sphinx, what: str, name: str, obj: object, options: object, lines: list[str]) -> None:
    """Make absolute values such as ``|l1 - l2|`` render (see :func:`escape_bars`)."""
    lines[:] = [escape_bars(line) for line in lines]


def setup(app: Sphinx) -> dict[str, Any]:
    """Register the handlers; runs before intersphinx normalises its mapping."""
    app.connect("config-inited", on_config_inited, priority=400)
    app.connect("source-read", on_source_read)
    app.connect("autodoc-process-docstring", on_docstring, priority=600)  # after napoleon (500)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
