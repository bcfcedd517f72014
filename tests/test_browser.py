"""Meshcat playback in a real headless browser: Debian's Chromium driven by PyPI playwright.

Nothing is installed here. Locally the tests skip when Chromium or playwright is missing; in
CI (``CI=true``) they fail instead, so they can never be skipped there unnoticed.
"""

from __future__ import annotations

import io
import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pytest
from numpy.typing import NDArray

import scara_pin
from scara_pin.model.arm import Arm
from scara_pin.model.urdf_io import pinocchio_visual_model
from scara_pin.sim.result import SimulationResult
from scara_pin.thesis import closed_form
from scara_pin.viz.visualization import Viewer, export_html
from test_visualization_arms import panda, panda_run  # noqa: F401 (fixtures)

if TYPE_CHECKING:
    from playwright.sync_api import BrowserContext, ConsoleMessage, Page, Route

pytestmark = pytest.mark.browser

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",  # WebGL on the CPU; --use-gl=swiftshader does not work
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
CHANGED = 24
"""A pixel differs when one of its RGB channels moves by more than this (of 255)."""

Image = NDArray[np.int16]


def require_browser() -> None:
    missing = []
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        missing.append("PyPI playwright (pip install playwright; never `playwright install`)")
    if not os.access(CHROMIUM, os.X_OK):
        missing.append(f"Debian's Chromium at {CHROMIUM} (apt-get install -y chromium)")
    if missing:
        reason = "browser tests need " + " and ".join(missing)
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(f"{reason}; CI must run them", pytrace=False)
        pytest.skip(reason)


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[BrowserContext]:
    require_browser()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")),  # a fresh user-data-dir
            executable_path=str(CHROMIUM),
            args=CHROMIUM_FLAGS,
            headless=True,
            viewport={"width": 640, "height": 480},
            service_workers="block",
        )
        yield context
        context.close()


@dataclass
class Tab:
    """A page whose errors and off-limits requests are recorded."""

    page: Page
    errors: list[str] = field(default_factory=list)
    blocked: list[str] = field(default_factory=list)

    def open(self, url: str, *, allow: str) -> Page:
        """Load ``url``; abort and record every request not starting with ``allow``."""

        def gate(route: Route) -> None:
            if route.request.url.startswith(allow):
                route.continue_()
            else:
                self.blocked.append(route.request.url)
                route.abort()

        self.page.route("**/*", gate)
        self.page.goto(url)
        return self.page

    def screenshot(self) -> Image:
        """The page as RGB pixels once two more frames have been drawn."""
        from PIL import Image as PILImage

        self.page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
        png = self.page.screenshot()
        return np.asarray(PILImage.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)

    def set_visible(self, path: str, visible: bool) -> None:
        """Show or hide a meshcat scene node, as a set_property command would."""
        self.page.evaluate(
            "([path, visible]) => viewer.handle_command("
            "{type: 'set_property', path: path, property: 'visible', value: visible})",
            [path, visible],
        )


@pytest.fixture
def tab(browser: BrowserContext) -> Iterator[Tab]:
    page = browser.new_page()
    watched = Tab(page)
    page.on("pageerror", lambda e: watched.errors.append(f"page error: {e}"))

    def on_console(message: ConsoleMessage) -> None:
        # Chromium fetches /favicon.ico by itself; meshcat's server has none (a 404).
        if message.type == "error" and not message.location["url"].endswith("/favicon.ico"):
            watched.errors.append(f"console: {message.text} at {message.location}")

    page.on("console", on_console)
    yield watched
    page.close()


def changed(a: Image, b: Image) -> NDArray[np.bool_]:
    return np.asarray(np.abs(a - b).max(axis=2) > CHANGED)


@pytest.mark.parametrize("result_fixture", ["short_result", "thesis_result"])
def test_exported_html_animates_offline(
    tab: Tab, result_fixture: str, request: pytest.FixtureRequest, tmp_path: Path, robot: scara_pin.Robot
) -> None:
    result: SimulationResult = request.getfixturevalue(result_fixture)
    path = export_html(result, tmp_path / "run.html", robot=robot)
    page = tab.open(path.as_uri(), allow="file://")
    page.wait_for_function("() => viewer.animator.actions.length > 0")
    animator: dict[str, Any] = page.evaluate(
        "({duration: viewer.animator.duration, clips: viewer.animator.actions.length,"
        " timeline: viewer.animator.time_scrubber !== null})"
    )
    clips = pinocchio_visual_model(robot.model, robot.urdf_text).ngeoms  # one per visual
    assert animator == {
        "duration": pytest.approx(result.duration, rel=1e-6),
        "clips": clips,
        "timeline": True,
    }
    page.wait_for_function("() => viewer.animator.time > 0.2")  # it plays by itself
    page.evaluate("viewer.animator.pause()")

    page.evaluate("viewer.animator.seek(0.3)")
    early = tab.screenshot()
    page.evaluate("viewer.animator.seek(1.7)")
    late = tab.screenshot()
    tab.set_visible("/meshcat/scara", False)
    no_arm = tab.screenshot()
    tab.set_visible("/meshcat", False)
    empty = tab.screenshot()

    assert changed(early, empty).mean() > 0.01, "the scene looks like an empty meshcat scene"
    moved = changed(early, late)
    arm = changed(early, no_arm) | changed(late, no_arm)
    assert moved.sum() > 300, "the arm does not move between t = 0.3 s and t = 1.7 s"
    assert (moved & ~arm).sum() <= 0.01 * moved.sum(), "pixels changed away from the arm"
    assert tab.errors == []
    assert tab.blocked == []


def test_live_viewer_updates_the_browser(tab: Tab, robot: scara_pin.Robot) -> None:
    with Viewer(robot) as viewer:
        origin = viewer.url.split("/static/")[0]
        assert origin.startswith("http://127.0.0.1:")
        page = tab.open(viewer.url, allow=origin + "/")
        page.wait_for_function("() => viewer.connection && viewer.connection.readyState === 1")
        assert viewer.wait_for_browser(timeout=5.0)

        def show(q: list[float]) -> Image:
            viewer.display(q)
            x, y, z = closed_form.end_effector_position(np.array(q), robot.params)
            # The tool sphere sits at the end-effector point: wait until the page has it there.
            page.wait_for_function(
                "([x, y, z]) => { const p = viewer.scene_tree.find("
                "['meshcat', 'scara', 'visuals', 'link3_1']).object.position;"
                " return Math.hypot(p.x - x, p.y - y, p.z - z) < 1e-6; }",
                arg=[float(x), float(y), float(z)],
            )
            return tab.screenshot()

        first = show([0.0, 0.0, 0.0])
        second = show([1.2, -1.0, 0.15])
        again = show([0.0, 0.0, 0.0])
    assert changed(first, second).sum() > 300
    assert changed(first, again).sum() <= 0.01 * changed(first, second).sum()
    assert tab.errors == []
    assert tab.blocked == []


def test_exported_html_shows_both_paths_the_floor_and_its_controls(
    tab: Tab, short_result: SimulationResult, tmp_path: Path, robot: scara_pin.Robot
) -> None:
    path = export_html(short_result, tmp_path / "run.html", robot=robot)
    page = tab.open(path.as_uri(), allow="file://")
    page.wait_for_function("() => viewer.animator.actions.length > 0")
    page.click("#scara-pin-play")  # it plays by itself: the button pauses it
    assert page.evaluate("viewer.animator.playing") is False
    assert page.inner_text("#scara-pin-play").endswith("play")
    assert "space: play / pause" in page.inner_text("#scara-pin-hint")

    # desired (dots) and actual (line) paths: each visible on its own
    both = tab.screenshot()
    for name in ("desired", "actual"):
        tab.set_visible(f"/meshcat/paths/{name}", False)
        assert changed(both, tab.screenshot()).sum() > 100, f"the {name} path is hidden"
        tab.set_visible(f"/meshcat/paths/{name}", True)

    # the floor grid lies at the bottom of the base (meshcat's own grid, at the arm plane, hidden)
    visual = pinocchio_visual_model(robot.model, robot.urdf_text)
    base = [g for g in visual.geometryObjects if g.parentJoint == 0]
    bottom = min(
        float(g.placement.translation[2]) - float(g.geometry.halfSide[2])
        for g in base
        if hasattr(g.geometry, "halfSide")
    )
    floor: dict[str, Any] = page.evaluate(
        "() => { const floor = viewer.scene_tree.find(['meshcat', 'floor']).object.children[0];"
        " floor.updateMatrixWorld(true); floor.geometry.computeBoundingBox();"
        " const box = floor.geometry.boundingBox.clone().applyMatrix4(floor.matrixWorld);"
        " return {low: box.min.y, high: box.max.y, span: box.max.x - box.min.x,"
        " grid: viewer.scene_tree.find(['Grid']).object.visible}; }"
    )
    assert floor["low"] == pytest.approx(bottom, abs=1e-6) and floor["high"] == pytest.approx(
        bottom, abs=1e-6
    )
    assert floor["span"] >= 2 * (robot.params.l1 + robot.params.l2) and floor["grid"] is False
    tab.set_visible("/meshcat/floor", False)
    assert changed(both, tab.screenshot()).mean() > 0.01, "no floor grid on the page"
    tab.set_visible("/meshcat/floor", True)

    # scrub with the slider, then play and pause with the space bar
    page.fill("#scara-pin-scrub", "0.2")
    early = tab.screenshot()
    page.fill("#scara-pin-scrub", "1.8")
    late = tab.screenshot()
    assert page.evaluate("viewer.animator.time") == pytest.approx(1.8)
    assert page.inner_text("#scara-pin-time").startswith("1.80 s")
    assert changed(early, late).sum() > 300, "scrubbing does not move the arm"
    page.keyboard.press("Space")
    assert page.evaluate("viewer.animator.playing") is True
    page.wait_for_function("() => viewer.animator.time > 1.85")
    page.keyboard.press("Space")
    assert page.evaluate("viewer.animator.playing") is False
    (tmp_path / "late.png").write_bytes(page.screenshot())  # for a person to look at
    assert tab.errors == []
    assert tab.blocked == []


def test_exported_html_says_so_when_the_browser_cannot_unpack_its_scene(
    tab: Tab, short_result: SimulationResult, tmp_path: Path, robot: scara_pin.Robot
) -> None:
    path = export_html(short_result, tmp_path / "run.html", robot=robot)
    tab.page.add_init_script("delete window.DecompressionStream")  # a browser from before 2023
    page = tab.open(path.as_uri(), allow="file://")
    page.wait_for_function("() => document.getElementById('scara-pin-hint').textContent.includes('16.4')")
    assert "cannot unpack the scene" in page.inner_text("#scara-pin-hint")
    assert page.evaluate("viewer.animator.actions.length") == 0  # no half-built scene
    assert tab.errors == []
    assert tab.blocked == []


@pytest.mark.slow
def test_panda_export_shows_its_meshes_and_animates_offline(
    tab: Tab,
    panda: Arm,  # noqa: F811
    panda_run: SimulationResult,  # noqa: F811
    tmp_path: Path,
) -> None:
    """Issue 13's acceptance: the 10 s Panda run's HTML opens offline, meshes visible, animating."""
    path = export_html(panda_run, tmp_path / "panda.html", robot=panda)
    page = tab.open(path.as_uri(), allow="file://")
    page.wait_for_function("() => viewer.animator.actions.length > 0", timeout=120_000)
    page.evaluate("viewer.animator.pause()")
    names = [g.name for g in panda.visual_model.geometryObjects]
    vertices: list[int] = page.evaluate(
        "(names) => names.map(name => { let n = 0;"
        " viewer.scene_tree.find(['meshcat', 'arm', 'visuals', name]).object.traverse(o => {"
        " if (o.isMesh) n += o.geometry.attributes.position.count; }); return n; })",
        names,
    )
    assert min(vertices) > 100, dict(zip(names, vertices, strict=True))  # every Collada mesh loaded

    def hand_at(t: float) -> tuple[Image, NDArray[np.float64]]:
        page.evaluate(f"viewer.animator.seek({t})")
        image = tab.screenshot()
        position = page.evaluate(
            "() => { const o = viewer.scene_tree.find(['meshcat', 'arm', 'visuals', 'panda_hand_0']).object;"
            " o.updateMatrixWorld(true); const e = o.matrixWorld.elements; return [e[12], e[13], e[14]]; }"
        )
        return image, np.array(position)

    # q_d = home + 0.2 sin(t) rad: at t = 1.5 s and 4.7 s the joints are about 0.4 rad apart
    early, hand_early = hand_at(1.5)
    late, hand_late = hand_at(4.7)
    for t, hand in ((1.5, hand_early), (4.7, hand_late)):
        q = np.array([np.interp(t, panda_run.t, panda_run.q[:, j]) for j in range(panda.nv)])
        expected = panda.frame_position(q, "panda_hand")  # the hand mesh sits at the hand frame
        # three.js is y-up: meshcat's (x, y, z) is three.js' (x, z, -y) in world coordinates
        np.testing.assert_allclose(hand, [expected[0], expected[2], -expected[1]], atol=2e-3)
    assert np.linalg.norm(hand_late - hand_early) > 0.05
    tab.set_visible("/meshcat/arm", False)
    no_arm = tab.screenshot()
    tab.set_visible("/meshcat", False)
    empty = tab.screenshot()
    arm = changed(early, no_arm)
    assert arm.mean() > 0.01, "the Panda's meshes do not show"
    assert changed(early, empty).mean() > arm.mean()
    moved = changed(early, late)
    assert moved.sum() > 300, "the Panda does not move between t = 1.5 s and t = 4.7 s"
    assert (moved & ~(arm | changed(late, no_arm))).sum() <= 0.01 * moved.sum()
    assert tab.errors == []
    assert tab.blocked == []


@pytest.mark.slow
def test_live_viewer_shows_the_panda_meshes(tab: Tab, panda: Arm) -> None:  # noqa: F811
    names = [g.name for g in panda.visual_model.geometryObjects]
    with Viewer(panda) as viewer:
        origin = viewer.url.split("/static/")[0]
        page = tab.open(viewer.url, allow=origin + "/")
        page.wait_for_function(
            "(names) => names.every(name => { let n = 0; const node = viewer.scene_tree.find("
            "['meshcat', 'arm', 'visuals', name]); node.object.traverse(o => {"
            " if (o.isMesh) n += o.geometry.attributes.position.count; }); return n > 100; })",
            arg=names,
            timeout=120_000,
        )
        first = tab.screenshot()
        bent = np.asarray(panda.params.home) + 0.4
        viewer.display(bent)
        x, y, z = panda.frame_position(bent, "panda_hand")
        page.wait_for_function(  # the hand mesh reaches the hand frame (three.js is y-up)
            "([x, y, z]) => { const o = viewer.scene_tree.find("
            "['meshcat', 'arm', 'visuals', 'panda_hand_0']).object; o.updateMatrixWorld(true);"
            " const e = o.matrixWorld.elements; return Math.hypot(e[12] - x, e[13] - z, e[14] + y) < 1e-6; }",
            arg=[float(x), float(y), float(z)],
        )
        second = tab.screenshot()
    assert changed(first, second).sum() > 300
    assert tab.errors == []
    assert tab.blocked == []
