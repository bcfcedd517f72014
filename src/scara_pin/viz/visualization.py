"""Meshcat playback of any arm: a live browser viewer and a standalone HTML file.

:class:`Viewer` serves a live viewer on 127.0.0.1 only (server: :mod:`scara_pin.viz.meshcat_server`)
and plays a :class:`~scara_pin.sim.result.SimulationResult` in real time. :func:`export_html` writes
one self-contained page (meshcat's viewer script from the meshcat wheel, inlined, and the recorded
scene and animation) that needs no server and no network; :func:`playback_cell` shows it inline in
Jupyter. Both draw the URDF's visual model (Pinocchio's ``MeshcatVisualizer``: primitives, and
STL / DAE / OBJ mesh files embedded as they are, once per visual), the desired end-effector path as
green dots and the actual one as a magenta line (so neither hides the other where they
coincide), and a floor grid at the bottom of the base, where the arm stands. The thesis arm's
end-effector path is its closed form (thesis eq. A.5); any other :class:`~scara_pin.model.arm.Arm`
traces a frame by Pinocchio's forward kinematics (``frame``; default its last link, e.g.
Panda's ``panda_hand_tcp``, UR5's ``tool0``). The standalone page adds play/pause and
time-scrub controls of its own (space bar: play/pause) that work offline. This module is the
only one importing meshcat, and ``import scara_pin`` does not import it.

Privacy: the viewer receives, and an HTML export embeds, the bytes of every mesh file the URDF
names and of every texture image a DAE mesh names. Only files under the URDF's own directory or
the roots its ``package://`` meshes resolved to (for example-robot-data's arms, its
``example-robot-data`` folder) are accepted (after resolving symbolic links and ``..``); others
are refused with a :class:`~scara_pin.core.exceptions.URDFError` unless the caller lists their
directories in ``mesh_dirs``. Animations are bounded by the limit ``keyframes``, the mesh and
texture bytes a page embeds by ``mesh_bytes`` (:mod:`scara_pin.core.limits`).
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import posixpath
import time
import weakref
import zlib
from collections.abc import Callable, Sequence
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.arrays import as_joint_array
from ..core.exceptions import MissingDependencyError, ParameterError, URDFError
from ..core.limits import check_count, check_limit
from ..model.arm import Arm
from ..model.urdf_io import parse_xml, pinocchio_visual_model
from ..sim.result import SimulationResult, atomic_write_bytes, check_output_path
from ..thesis import closed_form
from ..thesis.robot import Robot, load_robot

__all__ = [
    "ACTUAL_PATH_COLOR",
    "DESIRED_PATH_COLOR",
    "Viewer",
    "check_mesh_paths",
    "export_html",
    "playback_cell",
    "playback_html",
]

Array = NDArray[np.float64]

DESIRED_PATH_COLOR = 0x1A9E1A
"""Colour of the desired end-effector path (green dots), 0xRRGGBB."""

ACTUAL_PATH_COLOR = 0xD400D4
"""Colour of the actual end-effector path (magenta line), 0xRRGGBB."""

_DOT_SPACING = 0.05
"""Path length between desired-path dots in [m]: they read as a path and leave the actual one seen."""

_DOT_SIZE = 0.03
"""Diameter of a desired-path dot in [m] (it scales with distance, like the arm)."""

_TRAIL_SIZE = 0.012
"""Diameter of the dots that thicken the actual path's line, in [m]."""

_MAX_PATH_POINTS = 2000
"""Vertices per drawn path: ample for a smooth curve, bounded for a 1 kHz run."""

_FLOOR_HALF_SIZE = 1.2
"""Half the side of the floor grid in [m]: the 1 m reach of the arm and a margin."""

_FLOOR_CELL = 0.1
"""Side of a floor grid cell in [m]."""

_FLOOR_COLOR = 0x7A7A7A
"""Colour of the floor grid lines (grey), 0xRRGGBB."""

_CAMERA_TARGET = (0.0, 0.0, 0.1)
"""Point the default camera looks at, in the base frame [m] (the arm's mid-height)."""

_CAMERA_OFFSET = (1.1, -1.1, 0.8)
"""Default camera position relative to the target, base frame [m]: the whole 1 m reach."""


def _meshcat() -> Any:
    """Import meshcat, or say how to install it."""
    try:
        import meshcat
        import meshcat.animation
        import meshcat.geometry
    except ImportError as e:
        raise MissingDependencyError(
            f"scara_pin.viz.visualization needs meshcat ({e}): pip install 'scara-pin[viz]' "
            "(or pip install 'meshcat>=0.3.2')"
        ) from e
    return meshcat


def _positive(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{name} must be a number, got {type(value).__name__}: {value!r}")
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ParameterError(f"{name} must be a finite number > 0, got {value!r}")
    return value


def _interpolate(result: SimulationResult, times: Array) -> Array:
    """Actual joint positions at ``times`` [s] (linear in each joint), shape ``(len(times), n)``."""
    return np.stack([np.interp(times, result.t, result.q[:, j]) for j in range(result.q.shape[1])], axis=1)


_PRIMITIVES = ("BOX", "CYLINDER", "SPHERE", "CAPSULE", "CONE", "ELLIPSOID", "PLANE", "HALFSPACE")
"""``meshPath`` of Pinocchio's primitive geometries (no file is read for them)."""


def _checked_args(result: object, robot: object, mesh_dirs: object) -> list[Path]:
    """Type-check the common arguments of the playback functions; return ``mesh_dirs`` as paths."""
    _check_result(result)
    _check_robot(robot)
    return _dirs(mesh_dirs)


def _check_result(result: object) -> None:
    if not isinstance(result, SimulationResult):
        raise ParameterError(
            f"result must be a SimulationResult (simulate(...) or SimulationResult.load), "
            f"got {type(result).__name__}"
        )


def _check_robot(robot: object) -> None:
    if robot is not None and not isinstance(robot, Arm):
        raise ParameterError(
            f"robot must be an Arm (scara_pin.load_robot or load_arm), got {type(robot).__name__}"
        )


def _dirs(mesh_dirs: object) -> list[Path]:
    if isinstance(mesh_dirs, (str, PathLike)) or not isinstance(mesh_dirs, Sequence):
        raise ParameterError(f"mesh_dirs must be a list of directories, got {mesh_dirs!r}")
    if not all(isinstance(d, (str, PathLike)) for d in mesh_dirs):
        raise ParameterError(f"mesh_dirs must be a list of directory paths, got {list(mesh_dirs)}")
    return [Path(d) for d in mesh_dirs]


def _under(path: str, roots: list[str]) -> bool:
    return any(os.path.commonpath([path, root]) == root for root in roots)


def check_mesh_paths(geometry: Any, robot: Arm, mesh_dirs: Sequence[str | PathLike[str]] = ()) -> None:
    """Refuse mesh files outside the URDF's directory, its ``package://`` roots and ``mesh_dirs``.

    Parameters
    ----------
    geometry : pinocchio.GeometryModel
        The visual model built from ``robot.urdf_text``.
    robot : Arm
        The robot; meshes of a robot built from parameters (no file) must be in ``mesh_dirs``.
    mesh_dirs : sequence of path
        Further directories whose files may be embedded, allowed explicitly by the caller.

    Raises
    ------
    URDFError
        Naming the first mesh (or texture image of a DAE mesh) outside every allowed
        directory, or a ``package://`` mesh whose path climbs out of its package with ``..``.
    LimitExceededError
        If the mesh and texture files together exceed the limit ``mesh_bytes``.
    """
    roots = [os.path.realpath(d) for d in _dirs(mesh_dirs)]
    if robot.urdf_path is not None:
        roots.append(os.path.realpath(robot.urdf_path.parent))
    meshes = [o for o in geometry.geometryObjects if o.meshPath and o.meshPath.upper() not in _PRIMITIVES]
    for el in parse_xml(robot.urdf_text).iter("mesh"):
        name = el.get("filename") or ""
        if not name.startswith("package://"):
            continue
        package, _, rest = name[len("package://") :].partition("/")
        if posixpath.normpath(rest).startswith("..") or posixpath.isabs(rest):
            raise URDFError(f"mesh '{name}' climbs out of its package '{package}': scara_pin never embeds it")
        roots += [
            os.path.realpath(o.meshPath[: -len(rest)])
            for o in meshes
            if rest and o.meshPath.endswith(f"{package}/{rest}")
        ]
    embedded: dict[str, int] = {}
    for o in meshes:
        for kind, name in [("mesh file", o.meshPath), *(("texture", t) for t in _dae_images(o.meshPath))]:
            real = os.path.realpath(name)
            if os.path.isfile(real):
                embedded[real] = os.path.getsize(real)
            if not _under(real, roots):
                raise URDFError(
                    f"visual '{o.name}' uses the {kind} '{name}' (really '{real}'), outside the "
                    f"URDF's directory and its package:// roots {sorted(set(roots))}; the viewer and "
                    "an HTML export carry the bytes of every mesh, so other files are refused. If it "
                    f"may be shared, allow its directory: mesh_dirs=['{os.path.dirname(real)}']"
                )
    size = sum(embedded.values())
    check_limit("mesh_bytes", size, f"the {len(embedded)} mesh and texture files of the scene")


def _dae_images(mesh: str) -> list[str]:
    """Files of the texture images a Collada (``.dae``) mesh names, relative to its directory.

    Pinocchio's ``MeshcatVisualizer`` embeds them beside the mesh (as data URLs).
    """
    if not mesh.lower().endswith(".dae"):
        return []
    from lxml import etree

    parser = etree.XMLParser(resolve_entities=False, load_dtd=False, no_network=True, huge_tree=True)
    try:
        root = etree.parse(mesh, parser).getroot()
    except (OSError, etree.XMLSyntaxError) as e:
        raise URDFError(f"cannot read the Collada mesh '{mesh}': {e}") from e
    names = root.xpath("//*[local-name()='library_images']//*[local-name()='init_from']/text()")
    return [os.path.join(os.path.dirname(mesh), str(n).strip()) for n in names]


def _visual_model(robot: Arm, mesh_dirs: Sequence[str | PathLike[str]]) -> Any:
    """Build the visual ``pinocchio.GeometryModel`` of ``robot``.

    A generic arm has its own (:attr:`Arm.visual_model`, locked links included). For the thesis
    arm ``package://NAME/...`` is searched in the URDF's directory and, for the usual
    NAME/urdf/robot.urdf layout, the two above it, then ``mesh_dirs`` (and ROS_PACKAGE_PATH).
    """
    if not isinstance(robot, Robot):
        return robot.visual_model
    here = [robot.urdf_path.parent, *robot.urdf_path.parents[1:3]] if robot.urdf_path is not None else []
    search = [str(d) for d in (*here, *mesh_dirs)]
    return pinocchio_visual_model(robot.model, robot.urdf_text, package_dirs=search)


def _root_node(robot: Arm) -> str:
    """Scene node of the arm's visuals: ``scara`` for the thesis arm, ``arm`` for any other."""
    return "scara" if isinstance(robot, Robot) else "arm"


def _framing(robot: Arm) -> tuple[tuple[float, ...], tuple[float, ...], float]:
    """Camera target [m], camera offset from it [m] and floor half-size [m] for ``robot``.

    The thesis arm keeps its constants. Another arm is framed by its reach R, the sum of the
    distances between successive joints plus the last link's offset (an upper bound of how
    far a link gets from the first joint): the camera looks at the mid-height of its frames at
    the home configuration (zero if it has none), above the base, from R × the thesis offset,
    over a floor of half-size R + 0.2 m (at least the thesis 1.2 m).
    """
    if isinstance(robot, Robot):
        return _CAMERA_TARGET, _CAMERA_OFFSET, _FLOOR_HALF_SIZE
    import pinocchio as pin

    model = robot.model
    reach = sum(float(np.linalg.norm(p.translation)) for p in list(model.jointPlacements)[2:])
    reach = max(reach + float(np.linalg.norm(model.frames[_default_frame(robot)].placement.translation)), 0.1)
    home = getattr(robot.params, "home", ())
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.array(home) if len(home) else np.zeros(model.nq))
    heights = [float(f.translation[2]) for f in data.oMf]
    half = max(_FLOOR_HALF_SIZE, math.ceil((reach + 0.2) / _FLOOR_CELL) * _FLOOR_CELL)
    target = (0.0, 0.0, 0.5 * (min(heights) + max(heights)))
    return target, tuple(reach * c for c in _CAMERA_OFFSET), half


def _default_frame(robot: Arm) -> int:
    """Frame id of a generic arm's last link (the last body frame of its model)."""
    import pinocchio as pin

    return max(i for i, f in enumerate(robot.model.frames) if f.type == pin.FrameType.BODY)


def _load_scene(vis: Any, robot: Arm, mesh_dirs: Sequence[str | PathLike[str]] = ()) -> Any:
    """Load the arm's visual model into ``vis`` and aim the default camera at it."""
    from pinocchio.visualize import MeshcatVisualizer

    visual = _visual_model(robot, mesh_dirs)
    check_mesh_paths(visual, robot, mesh_dirs)
    viz = MeshcatVisualizer(robot.model, None, visual)
    viz.initViewer(viewer=vis)
    viz.loadViewerModel(rootNodeName=_root_node(robot))
    camera, offset, half_size = _framing(robot)
    _draw_floor(vis, _base_bottom(visual), half_size)
    # meshcat 0.3.2's camera helpers fail; set the nodes directly. The camera object sits in
    # a frame rotated from meshcat's z-up to three.js' y-up: (x, y, z) there is (x, z, -y).
    target = np.eye(4)
    target[:3, 3] = camera
    vis["/Cameras/default"].set_transform(target)
    x, y, z = offset
    vis["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])
    return viz


def _base_bottom(visual: Any) -> float:
    """Lowest point [m] of the base's visuals (those fixed to the world) in the base frame; 0 if none.

    ``visual`` is a ``pinocchio.GeometryModel``; each shape's local bounding box is placed by
    its placement and the lowest of its corners taken.
    """
    lowest = 0.0
    for geom in visual.geometryObjects:
        if geom.parentJoint != 0:
            continue
        shape = geom.geometry
        shape.computeLocalAABB()
        box = np.array([shape.aabb_local.min_, shape.aabb_local.max_])
        corners = np.array(np.meshgrid(*box.T, indexing="ij")).reshape(3, -1)
        z = geom.placement.rotation[2] @ corners + geom.placement.translation[2]
        lowest = min(lowest, float(z.min()))
    return lowest


def _draw_floor(vis: Any, z: float, half_size: float = _FLOOR_HALF_SIZE) -> None:
    """Replace meshcat's grid by a floor grid under the base, at height ``z`` [m].

    meshcat's own grid lies at z = 0 (the arm plane, mid-height of this arm) and spans 20 m:
    its lines pass behind the camera, and renderers that drop a line crossing the near plane
    (headless Chromium's SwiftShader) then draw only its far part, near the horizon. This grid
    spans ±``half_size`` [m] (the arm's reach and a margin; :data:`_FLOOR_HALF_SIZE` for the
    thesis arm) in cells of :data:`_FLOOR_CELL`, each line cut into cell-long segments so that
    any one is small.
    """
    geometry = _meshcat().geometry
    ticks = np.arange(-half_size, half_size + 1e-9, _FLOOR_CELL)
    a, b = np.meshgrid(ticks, ticks[:-1], indexing="ij")  # a: the line's offset, b: a segment's start
    a, b = a.ravel(), b.ravel()
    starts = np.concatenate([np.stack([a, b]), np.stack([b, a])], axis=1)  # lines along y, then along x
    ends = starts + np.concatenate(
        [np.tile([[0.0], [_FLOOR_CELL]], a.size), np.tile([[_FLOOR_CELL], [0.0]], a.size)], axis=1
    )
    xy = np.stack([starts, ends], axis=2).reshape(2, -1)  # start, end, start, end, ...
    vertices = np.vstack([xy, np.full(xy.shape[1], z)]).astype(np.float32)
    vis["/Grid"].set_property("visible", False)
    vis["floor"].set_object(
        geometry.LineSegments(
            geometry.PointsGeometry(vertices), geometry.LineBasicMaterial(color=_FLOOR_COLOR)
        )
    )


def _rgb(color: int, n: int) -> Array:
    """``(3, n)`` float32 vertex colours of 0xRRGGBB ``color``."""
    rgb = np.array([(color >> 16) & 0xFF, (color >> 8) & 0xFF, color & 0xFF], dtype=np.float32) / 255.0
    return np.repeat(rgb[:, None], n, axis=1)


def _path_of(robot: Arm, frame: str | None) -> Callable[[Array], Array]:
    """End-effector positions [m], ``(m, 3)``, of joint positions ``(m, n)``.

    The thesis arm's closed form (thesis eq. A.5) unless ``frame`` is named; otherwise the
    origin of ``frame`` (default: a generic arm's last link) by Pinocchio's forward kinematics.
    """
    if frame is None and isinstance(robot, Robot):
        params = robot.params
        return lambda q: closed_form.end_effector_position(q, params)
    name = robot.model.frames[_default_frame(robot)].name if frame is None else frame
    return lambda q: robot.frame_position(q, name)


def _path_name(robot: Arm, frame: str | None) -> str:
    """Name the path drawn by :func:`_path_of`, for the legend."""
    if frame is None and isinstance(robot, Robot):
        return "end-effector path"
    return f"path of {frame or robot.model.frames[_default_frame(robot)].name}"


def _draw_paths(vis: Any, result: SimulationResult, robot: Arm, frame: str | None = None) -> None:
    """Draw the desired end-effector path as large dots and the actual one as a thin trail.

    Where the paths coincide (as they do when tracking is good) the thin magenta trail runs
    through the middle of the green dots, and both stay visible: a second line of another
    colour would hide under the first. ``frame`` is that of :func:`_path_of`.
    """
    geometry = _meshcat().geometry
    position = _path_of(robot, frame)
    n = result.t.shape[0]
    keep = np.unique(np.linspace(0, n - 1, min(n, _MAX_PATH_POINTS)).round().astype(int))
    actual = position(result.q[keep]).T.astype(np.float32)
    vis["paths/actual"].set_object(
        geometry.Line(
            geometry.PointsGeometry(actual),
            geometry.LineBasicMaterial(color=ACTUAL_PATH_COLOR, linewidth=2),
        )
    )
    # WebGL draws lines 1 px wide whatever the linewidth: dense small dots thicken the trail
    vis["paths/actual/trail"].set_object(
        geometry.Points(
            geometry.PointsGeometry(actual, color=_rgb(ACTUAL_PATH_COLOR, actual.shape[1])),
            geometry.PointsMaterial(size=_TRAIL_SIZE),
        )
    )
    path = position(result.q_d[keep])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    dots = np.flatnonzero(np.diff(np.floor(arc / _DOT_SPACING), prepend=-1.0) > 0)  # one per spacing
    dots = np.union1d(dots, [len(path) - 1])  # and the end
    desired = path[dots].T.astype(np.float32)
    vis["paths/desired"].set_object(
        geometry.Points(
            geometry.PointsGeometry(desired, color=_rgb(DESIRED_PATH_COLOR, desired.shape[1])),
            geometry.PointsMaterial(size=_DOT_SIZE),  # white: the vertex colours show
        )
    )


def _animation(viz: Any, vis: Any, result: SimulationResult, fps: float) -> Any:
    """Build the arm's meshcat animation: a keyframe every 1/fps s and one at the end.

    Keyframe times are in frames (meshcat's clip time base is 1/fps): 0, 1, ..., and
    ``duration * fps`` for the last, so the clip lasts exactly ``result.duration``.
    """
    animation = _meshcat().animation.Animation(default_framerate=fps)
    last = result.duration * fps
    frames = np.append(np.arange(math.ceil(last - 1e-9)), last)
    live = viz.viewer
    try:
        for frame, q in zip(frames, _interpolate(result, result.t[0] + frames / fps), strict=True):
            viz.viewer = animation.at_frame(vis, float(frame))
            viz.display(q)
    finally:
        viz.viewer = live
    return animation


class _RecordingWindow:
    """Stands in for meshcat's ``ViewerWindow``: keeps each command as msgpack bytes.

    The animation is packed in single precision (keyframe times and transforms, ample for
    display) to keep the file small; everything else as meshcat itself packs it.
    """

    def __init__(self) -> None:
        self.commands: list[bytes] = []

    def send(self, command: Any) -> None:
        import umsgpack

        lowered = command.lower()
        precision = "single" if lowered["type"] == "set_animation" else "double"
        self.commands.append(umsgpack.packb(lowered, force_float_precision=precision))


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#scara-pin-legend {{ position: absolute; left: 8px; bottom: 8px; font: 13px sans-serif;
  background: rgba(255, 255, 255, 0.85); padding: 4px 8px; border-radius: 4px; }}
#scara-pin-controls {{ display: flex; align-items: center; gap: 6px; margin-top: 4px; }}
#scara-pin-play {{ font: 13px sans-serif; min-width: 5.5em; }}
#scara-pin-scrub {{ width: 14em; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="scara-pin-legend">{legend}
<div id="scara-pin-controls"><button id="scara-pin-play" type="button">pause</button>
<input id="scara-pin-scrub" type="range" min="0" max="{duration}" step="0.01" value="0"
 aria-label="time [s]"><span id="scara-pin-time">0.00 s</span></div>
<div id="scara-pin-hint">space: play / pause; drag the slider to scrub</div></div>
<script>{viewer_js}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  // the scene's commands, each deflated (zlib) then base64-encoded: unpacked in order, then replayed
  var hint = document.getElementById("scara-pin-hint");
  function inflate(b64) {{
    var bin = atob(b64), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Response(stream).arrayBuffer();
  }}
  if (typeof DecompressionStream === "undefined") {{
    hint.textContent = "this browser cannot unpack the scene: it needs DecompressionStream "
      + "(Chrome 80, Firefox 113, Safari 16.4 or later)";
    return;
  }}
  Promise.all({commands}.map(inflate)).then(function (buffers) {{
    buffers.forEach(function (b) {{ viewer.handle_command_bytearray(new Uint8Array(b)); }});
    controls();
  }}).catch(function (e) {{
    hint.textContent = "the scene could not be unpacked: " + e;
    console.error(e);
  }});
}})();
function controls() {{
  var animator = viewer.animator, play = document.getElementById("scara-pin-play");
  var scrub = document.getElementById("scara-pin-scrub"), clock = document.getElementById("scara-pin-time");
  function show() {{
    play.textContent = animator.playing ? "\u275a\u275a pause" : "\u25b6 play";
    clock.textContent = animator.time.toFixed(2) + " s / {duration} s";
  }}
  function toggle() {{
    if (animator.playing) animator.pause(); else animator.play();
    show();
  }}
  play.addEventListener("click", toggle);
  document.addEventListener("keydown", function (e) {{
    var t = e.target, typing = t.tagName === "INPUT" && t.type !== "range";
    // a focused button takes the space bar itself; text fields keep it for typing
    if (e.code === "Space" && t.tagName !== "BUTTON" && !typing) {{ e.preventDefault(); toggle(); }}
  }});
  scrub.addEventListener("input", function () {{
    var t = parseFloat(scrub.value);
    if (animator.playing) animator.pause();
    animator.seek(t);
    animator.display_progress(t);
    show();
  }});
  (function tick() {{
    if (animator.playing) scrub.value = animator.time;
    show();
    requestAnimationFrame(tick);
  }})();
}}
</script>
</body>
</html>
"""


def playback_html(
    result: SimulationResult,
    *,
    fps: float = 30.0,
    loop: bool = True,
    robot: Arm | None = None,
    title: str = "scara_pin",
    mesh_dirs: Sequence[str | PathLike[str]] = (),
    frame: str | None = None,
) -> str:
    """Return the standalone HTML page of :func:`export_html` as a string.

    Parameters are those of :func:`export_html`; ``title`` is the page title.
    """
    meshcat = _meshcat()
    dirs = _checked_args(result, robot, mesh_dirs)
    if not isinstance(title, str):
        raise ParameterError(f"title must be a str, got {type(title).__name__}")
    fps = _positive("fps", fps)
    check_limit(
        "keyframes", result.duration * fps + 1, f"an animation of {result.duration:g} s at {fps:g} fps"
    )
    robot = load_robot() if robot is None else robot
    result.check_joint_names(robot.joint_names)
    viewer_js = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    if not viewer_js.is_file():
        raise MissingDependencyError(f"meshcat's viewer script {viewer_js} is missing: reinstall meshcat")
    window = _RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    viz = _load_scene(vis, robot, dirs)
    _draw_paths(vis, result, robot, frame)
    viz.display(result.q[0])
    vis.set_animation(_animation(viz, vis, result, fps), play=True, repetitions=math.inf if loop else 1)
    legend = (
        f'<span style="color:#{DESIRED_PATH_COLOR:06x}">&#8226;&#8226;&#8226; desired</span> '
        f'<span style="color:#{ACTUAL_PATH_COLOR:06x}">&#9472;&#9472; actual</span> '
        f"{html.escape(_path_name(robot, frame))}; "
        f"{result.duration:g} s, {result.t.shape[0]} samples, played at {fps:g} frames/s"
    )
    return _PAGE.format(
        title=html.escape(title),
        legend=legend,
        duration=f"{result.duration:g}",
        viewer_js=viewer_js.read_text(encoding="utf-8").replace("</script", "<\\/script"),
        commands=json.dumps([base64.b64encode(zlib.compress(c, 6)).decode("ascii") for c in window.commands]),
    )


def export_html(
    result: SimulationResult,
    path: str | PathLike[str],
    *,
    fps: float = 30.0,
    loop: bool = True,
    robot: Arm | None = None,
    mesh_dirs: Sequence[str | PathLike[str]] = (),
    frame: str | None = None,
) -> Path:
    """Write a self-contained HTML file that plays ``result`` in any browser, offline.

    The page holds meshcat's viewer script and the recorded scene: the arm (its URDF visuals,
    mesh files embedded once per visual) on a floor grid under the base, the desired (green dots)
    and actual (magenta line) end-effector paths, and a meshcat animation of the whole run. A
    panel at the bottom left has a play/pause button, a time slider to scrub and the current
    time (the space bar plays and pauses too); meshcat's own controls stay under Open Controls
    → Animations. It needs no server and no network.

    The scene's commands are stored deflated (zlib, level 6) and base64-encoded; the page
    unpacks them with the browser's ``DecompressionStream`` (Chrome 80, Firefox 113, Safari 16.4
    or later; an older browser shows a note instead of the scene). Size (measured, ``fps=30``):
    the 10 s thesis run at 1 kHz gives 0.97 MB, 0.85 MB of it meshcat's viewer. The 10 s Panda
    run at 1 kHz (7 joints, fingers locked, 11 Collada meshes of 10.6 MB) gives 5.9 MiB: the
    meshes 4.9 MiB, the viewer 0.8 MiB (14.7 MiB before the commands were deflated). Other
    arms: UR5 3.6 MiB, Unitree Z1 8.7 MiB, SO-101 9.9 MiB. The meshes do not grow with the run;
    the animation grows with duration × ``fps`` × the number of visuals.

    Parameters
    ----------
    result : SimulationResult
        The run to play; its joint names must be the robot's.
    path : str or path-like
        Output file, written atomically (a killed export leaves no partial file).
    fps : float
        Animation keyframes per second of simulated time, in [1/s]; joint positions are
        linearly interpolated to these instants, the browser interpolates between them.
    loop : bool
        Repeat the animation forever (``True``) or play it once.
    robot : Arm, optional
        The arm to draw: the thesis arm, a named arm (``load_robot("panda")``) or any
        :func:`~scara_pin.model.arms.load_arm`; defaults to :func:`scara_pin.load_robot`.
    mesh_dirs : sequence of path
        Directories whose mesh files may be embedded besides the URDF's own directory and its
        ``package://`` roots (the page carries every mesh's bytes).
    frame : str, optional
        The frame whose path is drawn, by Pinocchio's forward kinematics. Default: the thesis
        arm's end-effector point by its closed form (eq. A.5), a generic arm's last link (the
        last body frame of its model, e.g. ``panda_hand_tcp``, ``tool0``).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ResultFileError
        If ``result`` comes from a robot with other joints.
    ParameterError
        If ``fps`` is not a finite positive number, ``frame`` is not a frame of the arm, or an
        argument has the wrong type.
    LimitExceededError
        If ``result.duration × fps`` exceeds the limit ``keyframes``.
    URDFError
        If the URDF names a mesh file (or a DAE mesh a texture) outside the allowed directories.
    OutputPathError
        If ``path`` does not end in ``.html`` or ``.htm``, is a directory or cannot be written
        (checked before the page is built).
    MissingDependencyError
        If meshcat is not installed.
    """
    dest = check_output_path(path, (".html", ".htm"), "a playback page")
    page = playback_html(
        result,
        fps=fps,
        loop=loop,
        robot=robot,
        title=f"scara_pin: {dest.stem}",
        mesh_dirs=mesh_dirs,
        frame=frame,
    )
    return atomic_write_bytes(dest, lambda fh: fh.write(page.encode("utf-8")))


def playback_cell(
    result: SimulationResult,
    *,
    fps: float = 30.0,
    loop: bool = True,
    robot: Arm | None = None,
    height: int = 400,
    mesh_dirs: Sequence[str | PathLike[str]] = (),
    frame: str | None = None,
) -> Any:
    """Show the :func:`export_html` page inline in Jupyter, ``height`` pixels tall.

    Works with a remote kernel too (no server: the page travels with the notebook output).
    Returns an ``IPython.display.HTML``; make it the last expression of a cell.

    Raises
    ------
    ParameterError
        If ``height`` is not an integer >= 1, or as :func:`export_html`.
    """
    from IPython.display import HTML

    height = check_count("height", height)
    page = playback_html(result, fps=fps, loop=loop, robot=robot, mesh_dirs=mesh_dirs, frame=frame)
    return HTML(  # type: ignore[no-untyped-call]
        f'<div style="height: {height}px; width: 100%">'
        f'<iframe srcdoc="{html.escape(page, quote=True)}" '
        'style="width: 100%; height: 100%; border: none"></iframe></div>'
    )


class Viewer:
    """A live meshcat viewer of the arm, served on 127.0.0.1 only.

    Open :attr:`url` in a browser on this machine (or :meth:`open`, or
    :meth:`jupyter_cell` in a notebook); from a remote machine tunnel the port (``ssh -L``)
    or use :func:`export_html`. The server process ends with :meth:`close`, when the viewer
    is garbage-collected, or when this Python process exits or dies.

    Parameters
    ----------
    robot : Arm, optional
        The arm to show (the thesis arm, ``load_robot("panda")``, any
        :func:`~scara_pin.model.arms.load_arm`); defaults to :func:`scara_pin.load_robot`.
    port : int, optional
        HTTP/WebSocket port; ``None`` takes the first free one from 7000 upwards (and
        :attr:`notice` says so when 7000 was taken). A port in use raises ``ViewerError``.
    mesh_dirs : sequence of path
        Directories whose mesh files may be sent to the browser besides the URDF's own
        directory and its ``package://`` roots.

    Attributes
    ----------
    robot : Arm
        The arm shown.
    notice : str
        Where the viewer is served (printed on start).
    q : ndarray, shape (n,)
        The configuration shown last, [rad] or [m] per joint (at first: zero for the thesis
        arm, the home configuration of a generic arm).

    Raises
    ------
    ViewerError
        If the server cannot start (e.g. the requested port is in use).
    MissingDependencyError
        If meshcat is not installed.
    """

    def __init__(
        self,
        robot: Arm | None = None,
        *,
        port: int | None = None,
        mesh_dirs: Sequence[str | PathLike[str]] = (),
    ) -> None:
        _meshcat()
        from .meshcat_server import LoopbackServer

        _check_robot(robot)
        dirs = _dirs(mesh_dirs)
        self.robot = load_robot() if robot is None else robot
        self._server = LoopbackServer(port)
        self._finalizer = weakref.finalize(self, self._server.stop)
        try:
            with self._server.talking():
                self._vis = self._server.connect()
                self._viz = _load_scene(self._vis, self.robot, dirs)
        except BaseException:
            self.close()
            raise
        self.notice = self._server.notice
        print(self.notice)
        home = getattr(self.robot.params, "home", ())
        self.q: Array = np.array(home, dtype=np.float64) if len(home) else np.zeros(self.robot.model.nq)
        self.display(self.q)

    def __repr__(self) -> str:
        state = self.url if self._finalizer.alive else "closed"
        return f"Viewer({state})"

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def url(self) -> str:
        """The viewer page, ``http://127.0.0.1:PORT/static/``."""
        return str(self._server.web_url)

    @property
    def zmq_url(self) -> str:
        """The server's command socket, for ``meshcat.Visualizer(zmq_url=...)`` to add objects."""
        return str(self._server.zmq_url)

    @property
    def server_pid(self) -> int:
        """Process id of the meshcat server."""
        return self._server.pid

    def display(self, q: ArrayLike) -> None:
        """Show the arm at joint positions ``q``, shape ``(n,)``, [rad] or [m] per joint.

        For the thesis arm q = (θ1 [rad], θ2 [rad], Δd3 [m]).
        """
        q_checked = as_joint_array(q, "q", n=self.robot.model.nq, max_ndim=1)
        with self._server.talking():
            self._viz.display(q_checked)
        self.q = q_checked

    def show_paths(self, result: SimulationResult, *, frame: str | None = None) -> None:
        """Draw the desired (green dots) and actual (magenta line) end-effector paths of ``result``.

        ``frame`` is the frame traced (see :func:`export_html`).

        Raises
        ------
        ParameterError
            If ``result`` is not a :class:`~scara_pin.sim.result.SimulationResult`.
        ResultFileError
            If it comes from a robot with other joints.
        """
        _check_result(result)
        result.check_joint_names(self.robot.joint_names)
        with self._server.talking():
            _draw_paths(self._vis, result, self.robot, frame)

    def play(
        self, result: SimulationResult, *, speed: float = 1.0, fps: float = 30.0, frame: str | None = None
    ) -> None:
        """Replay ``result`` in real time, scaled by ``speed``, after drawing its paths.

        Every ``1 / fps`` s of wall-clock time the arm is shown at the (interpolated) actual
        configuration of simulated time ``t[0] + speed × elapsed``; frames that would come late
        are skipped, so the replay keeps to the clock. It ends on the last sample, after
        ``duration / speed`` s of wall-clock time (however low ``fps`` is).

        Parameters
        ----------
        result : SimulationResult
            The run; its joint names must be the robot's (else ``ResultFileError``).
        speed : float
            Simulated seconds per wall-clock second (2.0 plays twice as fast).
        fps : float
            Display updates per wall-clock second, in [1/s].
        frame : str, optional
            The frame whose path is drawn (see :func:`export_html`).

        Raises
        ------
        ParameterError
            If ``speed`` or ``fps`` is not a finite number > 0, or the replay would last
            longer than a float can count (``duration / speed`` overflows).
        """
        speed, period = _positive("speed", speed), 1.0 / _positive("fps", fps)
        _check_result(result)
        wall = result.duration / speed  # [s] of wall-clock time
        if not math.isfinite(wall):
            raise ParameterError(
                f"speed {speed:g}: a {result.duration:g} s run would replay for ever; raise speed"
            )
        self.show_paths(result, frame=frame)
        start, shown = time.perf_counter(), 0
        while (elapsed := (time.perf_counter() - start) * speed) < result.duration:
            self.display(_interpolate(result, np.array([result.t[0] + elapsed]))[0])
            shown += 1
            time.sleep(max(0.0, min(shown * period, wall) + start - time.perf_counter()))
        self.display(result.q[-1])

    def wait_for_browser(self, timeout: float | None = None) -> bool:
        """Block until a browser tab shows the viewer, at most ``timeout`` s; return whether one does.

        Raises
        ------
        ParameterError
            If ``timeout`` is not ``None`` or a finite number of seconds >= 0.
        """
        return self._server.wait_for_browser(timeout)

    def open(self) -> None:
        """Open :attr:`url` in the system's web browser."""
        import webbrowser

        webbrowser.open(self.url, new=2)

    def jupyter_cell(self, height: int = 400) -> Any:
        """Embed the live viewer in a Jupyter cell (an ``IPython.display.HTML`` iframe).

        The notebook's browser must run on this machine (the server is loopback-only);
        otherwise use :func:`playback_cell`.

        Raises
        ------
        ParameterError
            If ``height`` is not an integer >= 1.
        """
        return self._vis.jupyter_cell(height=check_count("height", height))

    def close(self) -> None:
        """Stop the server and disconnect (idempotent)."""
        self._finalizer()
