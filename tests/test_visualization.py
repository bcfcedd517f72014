"""Meshcat playback without a browser: HTML export contents, the loopback server, cleanup."""

from __future__ import annotations

import base64
import gc
import ipaddress
import json
import math
import os
import re
import signal
import socket
import subprocess
import sys
import time
import zlib
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import meshcat
import numpy as np
import pytest
import umsgpack

import scara_pin
from scara_pin.core.exceptions import (
    OutputPathError,
    ParameterError,
    ResultFileError,
    ResultNotFoundError,
    StateError,
    ViewerError,
)
from scara_pin.model.urdf_io import pinocchio_visual_model
from scara_pin.sim.result import SimulationResult
from scara_pin.thesis import closed_form
from scara_pin.viz.meshcat_server import LoopbackServer
from scara_pin.viz.visualization import (
    ACTUAL_PATH_COLOR,
    DESIRED_PATH_COLOR,
    Viewer,
    export_html,
    playback_cell,
    playback_html,
)


def embedded_commands(page: str) -> list[dict[str, Any]]:
    """Decode the msgpack commands a page built by ``playback_html`` replays."""
    match = re.search(r"Promise\.all\((\[.*\])\.map\(inflate\)\)", page)
    assert match is not None
    return [umsgpack.unpackb(zlib.decompress(base64.b64decode(c))) for c in json.loads(match.group(1))]


# --- standalone HTML -------------------------------------------------------------------------


def test_core_import_does_not_load_meshcat() -> None:
    code = (
        "import sys, scara_pin; print('meshcat' in sys.modules, 'scara_pin.viz.visualization' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_html_needs_no_network_and_inlines_the_viewer(short_result: SimulationResult, tmp_path: Path) -> None:
    path = export_html(short_result, tmp_path / "run.html")
    page = path.read_text(encoding="utf-8")
    assert path == tmp_path / "run.html"
    assert "new MeshCat.Viewer(" in page and "viewer.connect(" not in page
    assert re.search(r"<(script|link|img|iframe)[^>]+(src|href)=", page) is None
    # The only URL in meshcat's bundle is the XHTML namespace name, never fetched.
    assert set(re.findall(r"(?:https?|wss?)://[\w./-]+", page)) <= {"http://www.w3.org/1999/xhtml"}
    assert [p.name for p in tmp_path.iterdir()] == ["run.html"]


def test_html_animation_follows_the_result(short_result: SimulationResult, robot: scara_pin.Robot) -> None:
    fps = 30.0
    commands = embedded_commands(playback_html(short_result, fps=fps, robot=robot))
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    visuals = {p for p in objects if p.startswith("/meshcat/scara/visuals/")}
    n_visuals = pinocchio_visual_model(robot.model, robot.urdf_text).ngeoms
    assert len(visuals) == n_visuals and {"/meshcat/paths/desired", "/meshcat/paths/actual"} <= objects
    (anim,) = [c for c in commands if c["type"] == "set_animation"]
    assert anim["options"] == {"play": True, "repetitions": math.inf}
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    assert set(clips) == visuals
    # The tool sphere (link3's second visual) sits at the end-effector point.
    tracks = {t["name"]: t["keys"] for t in clips["/meshcat/scara/visuals/link3_1"]["tracks"]}
    times = (
        np.array([k["time"] for k in tracks[".position"]]) / clips["/meshcat/scara/visuals/link3_1"]["fps"]
    )
    assert len(times) == math.ceil(short_result.duration * fps) + 1
    assert times[-1] == pytest.approx(short_result.duration, rel=1e-7)
    np.testing.assert_allclose(np.diff(times), 1.0 / fps, rtol=1e-6)
    q = np.stack([np.interp(times, short_result.t, short_result.q[:, j]) for j in range(3)], axis=1)
    expected = closed_form.end_effector_position(q, robot.params)
    positions = np.array([k["value"] for k in tracks[".position"]])
    np.testing.assert_allclose(positions, expected, atol=1e-6)  # float32 keyframes


def test_html_paths_are_the_end_effector_paths(
    short_result: SimulationResult, robot: scara_pin.Robot
) -> None:
    commands = {c["path"]: c for c in embedded_commands(playback_html(short_result, robot=robot))}
    colors = set()
    for name, q in (("desired", short_result.q_d), ("actual", short_result.q)):
        obj = commands[f"/meshcat/paths/{name}"]["object"]
        attr = obj["geometries"][0]["data"]["attributes"]["position"]["array"]
        drawn = np.frombuffer(attr.data, dtype=np.float32).reshape(-1, 3)
        path = closed_form.end_effector_position(q, robot.params)
        assert 2 <= len(drawn) <= 2000  # long runs are decimated
        np.testing.assert_allclose(drawn[[0, -1]], path[[0, -1]], atol=1e-6)
        gap = np.linalg.norm(drawn[:, None, :] - path[None, :, :], axis=2).min(axis=1)
        assert gap.max() < 1e-6  # every vertex is a sample of the path
        if name == "desired":  # dots, coloured per vertex (the material is white)
            assert obj["object"]["type"] == "Points"
            rgb = obj["geometries"][0]["data"]["attributes"]["color"]["array"]
            rgb = np.unique(np.frombuffer(rgb.data, dtype=np.float32).reshape(-1, 3), axis=0)
            assert rgb.shape == (1, 3)
            colors.add(int((np.round(rgb[0] * 255).astype(int) * [1 << 16, 1 << 8, 1]).sum()))
        else:  # a line, thickened by a trail of small dots of the same colour
            assert obj["object"]["type"] == "Line"
            assert commands["/meshcat/paths/actual/trail"]["object"]["object"]["type"] == "Points"
            colors.add(obj["materials"][0]["color"])
    assert colors == {DESIRED_PATH_COLOR, ACTUAL_PATH_COLOR}


def test_html_play_once_and_fps(short_result: SimulationResult, robot: scara_pin.Robot) -> None:
    commands = embedded_commands(playback_html(short_result, fps=7.0, loop=False, robot=robot))
    (anim,) = [c for c in commands if c["type"] == "set_animation"]
    assert anim["options"]["repetitions"] == 1
    frames = [k["time"] for k in anim["animations"][0]["clip"]["tracks"][0]["keys"]]
    last = short_result.duration * 7.0  # in frames of 1/7 s
    assert frames[:-1] == list(range(math.ceil(last - 1e-9)))
    assert frames[-1] == pytest.approx(last, rel=1e-7)


def test_thesis_run_html_size(
    thesis_result: SimulationResult, tmp_path: Path, robot: scara_pin.Robot
) -> None:
    """The 10 s thesis run at 1 kHz (10,001 samples) exported at fps=30 stays near 1.2 MB."""
    size = export_html(thesis_result, tmp_path / "thesis.html", robot=robot).stat().st_size
    viewer_js = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    assert size - viewer_js.stat().st_size < 500_000
    assert size < 1_500_000


@pytest.mark.parametrize("fps", [0.0, -30.0, math.nan, math.inf])
def test_bad_fps_raises(short_result: SimulationResult, fps: float, tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="fps"):
        export_html(short_result, tmp_path / "x.html", fps=fps)
    assert not list(tmp_path.iterdir())


def other_robots_result(names: tuple[str, ...]) -> SimulationResult:
    t = np.linspace(0.0, 1.0, 11)
    x = np.zeros((11, len(names)))
    return SimulationResult(t=t, q=x, v=x, q_d=x, v_d=x, tau=x, u=x, joint_names=names)


@pytest.mark.parametrize("names", [("j1", "j2", "j3"), ("joint1", "joint2")], ids=["names", "count"])
def test_result_of_another_robot_is_refused(names: tuple[str, ...], tmp_path: Path) -> None:
    old = tmp_path / "old.html"
    old.write_text("previous export")
    with pytest.raises(ResultFileError, match="joints"):
        export_html(other_robots_result(names), old)
    assert old.read_text() == "previous export"
    assert [p.name for p in tmp_path.iterdir()] == ["old.html"]


def test_bad_result_files_raise_scara_pin_errors(short_result: SimulationResult, tmp_path: Path) -> None:
    with pytest.raises(ResultNotFoundError):
        SimulationResult.load(tmp_path / "missing.npz")
    good = short_result.save(tmp_path / "good.npz")
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    with pytest.raises(ResultFileError, match="truncated"):
        SimulationResult.load(truncated)
    q = np.array(short_result.q)
    q[5, 1] = np.nan
    with np.load(good) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["q"] = q
    np.savez(tmp_path / "nan.npz", **arrays)
    with pytest.raises(ResultFileError, match="non-finite"):
        SimulationResult.load(tmp_path / "nan.npz")


def test_playback_cell_embeds_the_page(short_result: SimulationResult, robot: scara_pin.Robot) -> None:
    cell = playback_cell(short_result, robot=robot, height=300)
    assert '<iframe srcdoc="' in cell.data and "height: 300px" in cell.data
    assert "new MeshCat.Viewer(" in cell.data.replace("&quot;", '"')


# --- live viewer -----------------------------------------------------------------------------


def listening_addresses(pid: int) -> set[tuple[str, int]]:
    """(address, port) of the TCP sockets process ``pid`` listens on, as the kernel reports them."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:  # closed meanwhile
            continue
        if target.startswith("socket:["):
            inodes.add(target[len("socket:[") : -1])
    found = set()
    for table in ("tcp", "tcp6"):
        for line in Path(f"/proc/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state == "0A" and inode in inodes:  # 0A: TCP_LISTEN
                hex_address, hex_port = local.split(":")
                words = bytes.fromhex(hex_address)
                raw = b"".join(words[i : i + 4][::-1] for i in range(0, len(words), 4))
                found.add((str(ipaddress.ip_address(raw)), int(hex_port, 16)))
    return found


def running(pid: int) -> bool:
    """Whether ``pid`` is alive: a zombie counts as gone once its last thread has exited."""
    try:
        status = dict(line.split(":", 1) for line in Path(f"/proc/{pid}/status").read_text().splitlines())
    except FileNotFoundError:
        return False
    return not (status["State"].split()[0] == "Z" and status["Threads"].strip() == "1")


def gone_within(pid: int, seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while running(pid):
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


@pytest.fixture
def viewer(robot: scara_pin.Robot) -> Any:
    with Viewer(robot) as v:
        yield v


linux_only = pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="reads Linux's /proc")


@linux_only
def test_server_listens_on_loopback_only(viewer: Viewer) -> None:
    web_port = urlsplit(viewer.url).port
    zmq_port = urlsplit(viewer.zmq_url).port
    served = listening_addresses(viewer.server_pid)
    assert {("127.0.0.1", web_port), ("127.0.0.1", zmq_port)} <= served
    for pid in (viewer.server_pid, os.getpid()):
        assert all(ipaddress.ip_address(a).is_loopback for a, _ in listening_addresses(pid))


def test_requested_port_in_use_is_a_clear_error(robot: scara_pin.Robot) -> None:
    with socket.socket() as blocker:
        blocker.bind(("127.0.0.1", 0))
        blocker.listen()
        port = blocker.getsockname()[1]
        with pytest.raises(ViewerError, match=rf"port {port} .*in use.*port=None"):
            Viewer(robot, port=port)


def test_invalid_port_is_a_clear_error(robot: scara_pin.Robot) -> None:
    with pytest.raises(ViewerError, match=r"in 1\.\.65535 or None"):
        Viewer(robot, port=70000)


def test_missing_meshcat_says_how_to_install() -> None:
    code = (
        "import sys\n"
        "sys.modules['meshcat'] = None  # as if meshcat were not installed\n"
        "from scara_pin.core.exceptions import MissingDependencyError\n"
        "from scara_pin.viz.visualization import Viewer\n"
        "try:\n"
        "    Viewer()\n"
        "except MissingDependencyError as e:\n"
        "    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "pip install 'scara-pin[viz]'" in out.stdout


def test_default_port_moves_on_and_says_so(robot: scara_pin.Robot) -> None:
    with socket.socket() as blocker:
        blocker.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as tornado: TIME_WAIT is fine
        try:
            blocker.bind(("127.0.0.1", 7000))
            blocker.listen()
        except OSError:  # another program listens on 7000: the same situation
            pass
        with Viewer(robot) as v:
            port = urlsplit(v.url).port
            assert port is not None and port > 7000
            assert f"port 7000 was in use; serving on {port}" in v.notice


def test_display_and_play(viewer: Viewer, short_result: SimulationResult) -> None:
    viewer.display([0.1, -0.2, 0.05])
    np.testing.assert_array_equal(viewer.q, [0.1, -0.2, 0.05])
    with pytest.raises(StateError):
        viewer.display([0.1, np.nan, 0.0])
    with pytest.raises(StateError):
        viewer.display([0.1, 0.2])
    start = time.perf_counter()
    viewer.play(short_result, speed=4.0)
    wall = time.perf_counter() - start
    assert short_result.duration / 4.0 <= wall < short_result.duration / 4.0 + 1.0  # real time, 4x
    np.testing.assert_array_equal(viewer.q, short_result.q[-1])
    with pytest.raises(ParameterError, match="speed"):
        viewer.play(short_result, speed=0.0)
    with pytest.raises(ResultFileError):
        viewer.play(other_robots_result(("a", "b", "c")))
    assert "<iframe" in viewer.jupyter_cell().data and viewer.url in viewer.jupyter_cell().data


def test_close_stops_the_server(robot: scara_pin.Robot) -> None:
    v = Viewer(robot)
    pid = v.server_pid
    v.close()
    assert not running(pid)
    v.close()
    with pytest.raises(ViewerError, match="closed"):
        v.display([0.0, 0.0, 0.0])


def test_garbage_collected_viewer_stops_the_server(robot: scara_pin.Robot) -> None:
    v = Viewer(robot)
    pid = v.server_pid
    del v
    gc.collect()
    assert gone_within(pid, 5.0)


def test_dead_server_is_reported(viewer: Viewer) -> None:
    os.kill(viewer.server_pid, signal.SIGKILL)
    assert gone_within(viewer.server_pid, 5.0)
    with pytest.raises(ViewerError, match="has exited"):
        viewer.display([0.0, 0.0, 0.0])


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL], ids=lambda s: s.name)
def test_interrupted_process_leaves_no_server(sig: signal.Signals) -> None:
    code = (
        "import signal, time\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal\n"
        "from scara_pin.viz.visualization import Viewer\n"
        "v = Viewer()\n"
        "print(f'server_pid={v.server_pid}', flush=True)\n"
        "time.sleep(60)\n"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True
    )
    try:
        assert child.stdout is not None
        lines = [child.stdout.readline() for _ in range(2)]
        pid = int(next(line for line in lines if line.startswith("server_pid=")).split("=")[1])
        assert running(pid)
        child.send_signal(sig)
        child.wait(timeout=20)
    finally:
        child.kill()
        child.wait()
    assert gone_within(pid, 5.0), f"meshcat server {pid} survived {sig.name} of its parent"


# --- inputs refused up front ------------------------------------------------------------------


@pytest.mark.parametrize(
    ("path", "message"),
    [
        (None, "an output path must be a str or path-like, got NoneType"),
        (3, "an output path must be a str or path-like, got int"),
        (b"run.html", "an output path must be a str or path-like, got bytes"),
        ("run.png", r"a playback page is a \.html/\.htm file, not '\.png'; name it e\.g\. 'run\.html'"),
        ("a\x00b.html", "a path cannot hold a NUL character"),
        ("a" * 300 + ".html", "File name too long"),
        (".", "it is a directory; give a file name"),
    ],
)
def test_export_path_is_refused_before_the_page_is_built(
    short_result: SimulationResult, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, path: Any, message: str
) -> None:
    """v0.1: TypeError from pathlib for None / 3 / bytes, ValueError for a NUL, OSError for a long
    name, an HTML page named .png, and a directory found only after the whole page was built."""
    import scara_pin.viz.visualization as visualization

    def never(*args: object, **kwargs: object) -> str:
        raise AssertionError("the page was built before the path was checked")

    monkeypatch.setattr(visualization, "playback_html", never)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(OutputPathError, match=message):
        export_html(short_result, path)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("height", ["tall", -5, 0, math.inf, 300.5])
def test_playback_cell_height_must_be_a_pixel_count(short_result: SimulationResult, height: Any) -> None:
    """v0.1: ValueError / OverflowError from int(), and a negative height was written into the page."""
    with pytest.raises(
        ParameterError, match=f"height must be an integer >= 1, got {re.escape(repr(height))}"
    ):
        playback_cell(short_result, height=height)


def test_title_must_be_a_str(short_result: SimulationResult) -> None:
    """v0.1: AttributeError ('int' object has no attribute 'replace')."""
    with pytest.raises(ParameterError, match="title must be a str, got int"):
        playback_html(short_result, title=3)  # type: ignore[arg-type]


@pytest.mark.parametrize("port", ["7000", 7000.0, True])
def test_port_of_another_type_is_refused_before_a_server_starts(
    port: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    """v0.1: TypeError for "7000"; 7000.0 and True started a server that exited with status 2."""

    def no_process(*args: object, **kwargs: object) -> None:
        raise AssertionError("a server process was started")

    monkeypatch.setattr(subprocess, "Popen", no_process)
    with pytest.raises(
        ViewerError, match=rf"port must be an integer in 1\.\.65535 or None .*got {re.escape(repr(port))}"
    ):
        LoopbackServer(port)


@pytest.mark.parametrize("timeout", ["30", math.nan, 0.0, -1.0])
def test_server_timeout_must_be_a_positive_time(timeout: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    """v0.1: TypeError ("x"), select's ValueError (NaN) after the server process had started."""

    def no_process(*args: object, **kwargs: object) -> None:
        raise AssertionError("a server process was started")

    monkeypatch.setattr(subprocess, "Popen", no_process)
    with pytest.raises(ParameterError, match="timeout must be a finite number of seconds > 0"):
        LoopbackServer(timeout=timeout)


def test_viewer_refuses_bad_inputs_and_a_slow_fps_ends_on_time(
    viewer: Viewer, short_result: SimulationResult
) -> None:
    """v0.1: AttributeError for a non-result; fps=1e-300 raised OverflowError from time.sleep, and
    fps=0.1 slept 10 s past the end of the run."""
    with pytest.raises(ParameterError, match=r"result must be a SimulationResult .*got str"):
        viewer.play("run.npz")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"result must be a SimulationResult .*got NoneType"):
        viewer.show_paths(None)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="height must be an integer >= 1, got 'tall'"):
        viewer.jupyter_cell(height="tall")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="would replay for ever"):
        viewer.play(short_result, speed=1e-320)
    for fps in (0.1, 1e-300):
        start = time.perf_counter()
        viewer.play(short_result, speed=8.0, fps=fps)
        wall = time.perf_counter() - start
        assert short_result.duration / 8.0 <= wall < short_result.duration / 8.0 + 1.0
        np.testing.assert_array_equal(viewer.q, short_result.q[-1])
