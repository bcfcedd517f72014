"""The documentation site: built with warnings as errors, complete, linked, and offline.

The site is the one of ``SCARA_PIN_SITE`` (a built HTML directory) when that is set, else it
is built here into ``docs/_build/html`` with README's command,
``python -m sphinx -W -b html docs docs/_build/html`` (the ``docs`` extra). The build takes
about 30 s when the notebooks' executed copies are at hand (``SCARA_PIN_EXECUTED_NOTEBOOKS``,
which ``tests/test_notebooks.py`` fills, or the build's own cache) and about 2 min otherwise.
Then:

- every public name of every public module has its page in the API reference;
- the check that fails the build on a public name without a docstring finds them;
- every internal link and anchor of every page resolves, with no network (a parser walk of
  the built HTML), and no page loads anything from the network;
- the index, an API page, the playback page and a page of maths open in Debian's headless Chromium with no
  console error and no request that leaves ``file://``; the playback page's meshcat
  animation runs, and MathJax typesets the maths.
"""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
import textwrap
from collections.abc import Iterator
from html.parser import HTMLParser
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlsplit

import pytest

from test_browser import Tab, browser, require_browser, tab

REPO = Path(__file__).resolve().parents[1]
BUILD = [sys.executable, "-m", "sphinx", "-W", "-b", "html"]

pytestmark = pytest.mark.slow
__all__ = ["browser", "tab"]  # fixtures shared with the playback tests


def _require_sphinx() -> None:
    try:
        importlib.import_module("sphinx")
        importlib.import_module("myst_nb")
    except ImportError:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail("the site tests need the docs extra; CI must run them", pytrace=False)
        pytest.skip("the site tests need the docs extra: pip install -e '.[docs]'")


@pytest.fixture(scope="session")
def site() -> Path:
    """The built site: ``SCARA_PIN_SITE``, or README's build command run now."""
    if os.environ.get("SCARA_PIN_SITE"):
        return Path(os.environ["SCARA_PIN_SITE"]).resolve()
    _require_sphinx()
    out = REPO / "docs" / "_build" / "html"
    run = subprocess.run([*BUILD, "docs", str(out)], cwd=REPO, capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    return out


class _Links(HTMLParser):
    """Collects ids and the URLs of links and loaded resources of one page."""

    def __init__(self) -> None:
        super().__init__()
        self.ids: set[str] = set()
        self.links: list[str] = []
        self.loads: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = {k: v for k, v in attrs if v is not None}
        for key in ("id", "name"):
            if key in values and (key == "id" or tag == "a"):
                self.ids.add(values[key])
        if "href" in values:
            (self.loads if tag == "link" else self.links).append(values["href"])
        if "src" in values:
            self.loads.append(values["src"])


def _parse(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(encoding="utf-8", errors="replace"))
    return parser


def _pages(site: Path) -> list[Path]:
    return sorted(p for p in site.rglob("*.html") if "_static" not in p.parts and ".doctrees" not in p.parts)


def _extension(name: str) -> Any:
    """A module of the site's extension, ``docs/_ext/<name>.py``."""
    sys.path.insert(0, str(REPO / "docs" / "_ext"))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.remove(str(REPO / "docs" / "_ext"))


def _api_pages() -> Any:
    return _extension("api_pages")


def public_names() -> Iterator[str]:
    """``module.name`` for every name in the ``__all__`` of every public scara_pin module."""
    for entry in _api_pages().catalogue():
        yield from (f"{entry.name}.{name}" for name in entry.defined)
        yield from entry.reexported.values()


def test_every_public_name_has_an_api_page(site: Path) -> None:
    import scara_pin

    names = set(public_names())
    assert {n.rsplit(".", 1)[1] for n in names} >= set(scara_pin.__all__) - {"__version__"}
    missing = [n for n in sorted(names) if not (site / "api" / "generated" / f"{n}.html").is_file()]
    assert not missing, missing
    for name in ("scara_pin.thesis.robot.load_robot", "scara_pin.thesis.closed_form.mass_matrix"):
        page = (site / "api" / "generated" / f"{name}.html").read_text(encoding="utf-8")
        assert f'id="{name}"' in page  # the object is documented there, not just listed
    modules = {n.rsplit(".", 1)[0] for n in names}
    assert all((site / "api" / f"{m}.html").is_file() for m in modules)


def test_every_internal_link_resolves_and_nothing_loads_from_the_network(site: Path) -> None:
    pages = _pages(site)
    assert len(pages) > 100
    parsed = {page: _parse(page) for page in pages}
    broken, remote = [], []
    for page, links in parsed.items():
        for url in links.links + links.loads:
            parts = urlsplit(url)
            if parts.scheme in {"http", "https"} or url.startswith("//"):
                if url in links.loads:
                    remote.append(f"{page.relative_to(site)}: {url}")
                continue
            if parts.scheme in {"mailto", "data", "javascript", "about"}:
                continue
            target = (page.parent / unquote(parts.path)).resolve() if parts.path else page
            if target.is_dir():
                target = target / "index.html"
            if not target.is_file():
                broken.append(f"{page.relative_to(site)}: {url}")
            elif parts.fragment and target.suffix == ".html":
                ids = parsed[target].ids if target in parsed else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    broken.append(f"{page.relative_to(site)}: {url} (no such anchor)")
    assert not broken, "\n".join(broken[:50])
    assert not remote, "\n".join(remote[:50])


def test_the_link_check_finds_a_broken_link(tmp_path: Path) -> None:
    (tmp_path / "index.html").write_text('<a href="missing.html">x</a><a href="#nowhere">y</a>')
    links = _parse(tmp_path / "index.html")
    assert links.links == ["missing.html", "#nowhere"] and "nowhere" not in links.ids


def test_the_main_job_output_is_on_the_getting_started_page(site: Path) -> None:
    page = (site / "getting-started.html").read_text(encoding="utf-8")
    assert "fuzzy-ct on the thesis scenario" in page and "thesis TSK (ch. 4)" in page
    assert re.search(r"joint1\s+\d\.\d{3}e-\d\d", page)


def test_notebooks_are_rendered_with_their_outputs(site: Path) -> None:
    stems = sorted(p.stem for p in (REPO / "notebooks").glob("*.ipynb"))
    for stem in stems:
        page = (site / "notebooks" / f"{stem}.html").read_text(encoding="utf-8")
        assert "cell_output" in page, f"{stem} has no outputs"
    figures = (site / "notebooks" / "02_tsk_controller.html").read_text(encoding="utf-8")
    assert figures.count("<img") >= 4  # membership functions, surface, rule viewer, ...
    playback = (site / "notebooks" / "05_playback.html").read_text(encoding="utf-8")
    assert "srcdoc=" in playback  # the offline animation is there, the live viewer's iframe not
    assert not re.search(r"<iframe[^>]*\ssrc=.https?://", playback)


def test_the_docstring_check_names_undocumented_public_names(tmp_path: Path) -> None:
    _require_sphinx()
    api_pages = _api_pages()
    package = tmp_path / "pkg" / "undocumented_pkg"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text(
        textwrap.dedent('''
            """A package with one documented and two undocumented public names."""
            __all__ = ["documented", "bare", "CONSTANT"]
            CONSTANT = 3

            def documented() -> None:
                """Do nothing."""

            def bare() -> None:
                pass
        ''')
    )
    sys.path.insert(0, str(package.parent))
    try:
        missing = api_pages.undocumented(api_pages.catalogue("undocumented_pkg"))
    finally:
        sys.path.remove(str(package.parent))
        sys.modules.pop("undocumented_pkg", None)
    assert missing == [
        "undocumented_pkg.bare",
        "undocumented_pkg.CONSTANT (add a docstring below the assignment)",
    ]


def test_absolute_value_bars_in_docstrings_render() -> None:
    _require_sphinx()
    escape = _extension("scara_docs").escape_bars
    assert escape("outside [|l1 - l2|, l1 + l2]") == r"outside [\|l1 - l2\|, l1 + l2]"
    assert escape("max ``|e|`` and :math:`|x|`") == "max ``|e|`` and :math:`|x|`"
    assert escape("| a line block") == "| a line block"


def test_report_pages_are_placed_or_announced() -> None:
    _require_sphinx()
    docs = _extension("scara_docs")
    source = ["<!-- toctree-if-present: errata.md run it -->\n<!-- toctree-if-present: nothing.md run x -->"]
    docs.on_source_read(None, "guide/x", source)
    assert "```{toctree}\n:maxdepth: 1\n\n/errata\n```" in source[0]
    assert "`docs/nothing.md` is not in this tree yet: run x." in source[0]
    assert "errata.md" not in docs.reports()  # placed by the guide, not listed again
    assert set(docs.reports()) == {p.name for p in (REPO / "docs").glob("*.md")} - docs.SITE_PAGES - {
        "errata.md",
        "reproduction.md",
    }


PAGES = {
    "index": "index.html",
    "api": "api/generated/scara_pin.thesis.robot.Robot.html",
    "playback": "guide/playback.html",
    "maths": "guide/tsk-engine.html",
}


@pytest.mark.browser
@pytest.mark.parametrize("page", list(PAGES), ids=list(PAGES))
def test_page_opens_offline_without_errors(tab: Tab, site: Path, page: str) -> None:
    require_browser()
    opened = tab.open((site / PAGES[page]).as_uri(), allow="file://")
    opened.wait_for_load_state("load")
    if page == "playback":
        frame = next(f for f in opened.frames if f.url.endswith("/thesis_tracking.html"))
        frame.wait_for_function("() => viewer.animator.actions.length > 0")
    if page == "maths":  # MathJax, served from _static, typesets the TSK output equation
        opened.wait_for_selector("mjx-container", timeout=20_000)
    if page == "api":
        assert opened.locator("dt.sig#scara_pin\\.thesis\\.robot\\.Robot").count() == 1
    opened.wait_for_timeout(500)  # late console errors of deferred scripts
    assert tab.errors == []
    assert tab.blocked == []
