"""Playback of generic arms without a browser: meshes embedded, frame paths, size, privacy."""

from __future__ import annotations

import math
import zlib
from pathlib import Path

import meshcat
import numpy as np
import pinocchio as pin
import pytest

from scara_pin import load_robot
from scara_pin.control.factory import make_controller
from scara_pin.core.exceptions import LimitExceededError, ParameterError, StateError, URDFError
from scara_pin.core.limits import raised_limits
from scara_pin.model.arm import Arm
from scara_pin.model.arms import load_arm
from scara_pin.sim.result import SimulationResult
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import JointSinusoid
from scara_pin.viz.visualization import Viewer, export_html, playback_html
from test_visualization import embedded_commands

MIB = 2**20


@pytest.fixture(scope="session")
def panda() -> Arm:
    return load_robot("panda")


@pytest.fixture(scope="session")
def panda_run(panda: Arm) -> SimulationResult:
    """Panda (7 joints, fingers locked): fuzzy-ct tracking home + 0.2 sin(t) rad, 10 s at 1 kHz."""
    trajectory = JointSinusoid.around(np.asarray(panda.params.home), 0.2, 1.0)
    return simulate(panda, make_controller("fuzzy-ct", panda), trajectory, 10.0, 1e-3)


def _held(arm: Arm, duration: float = 1.0) -> SimulationResult:
    """A result that holds ``arm`` at its home configuration (no simulation needed)."""
    t = np.linspace(0.0, duration, 11)
    q = np.tile(np.asarray(arm.params.home), (11, 1))
    zero = np.zeros_like(q)
    return SimulationResult(t, q, zero, q, zero, zero, zero, joint_names=arm.joint_names)


def test_panda_page_embeds_each_mesh_once_and_animates_the_visuals(
    panda: Arm, panda_run: SimulationResult, tmp_path: Path
) -> None:
    path = export_html(panda_run, tmp_path / "panda.html", robot=panda)
    commands = embedded_commands(path.read_text(encoding="utf-8"))
    visual = panda.visual_model
    meshes = {
        c["path"]: c["object"]["object"]
        for c in commands
        if c["type"] == "set_object" and c["object"]["object"]["type"] == "_meshfile_object"
    }
    assert set(meshes) == {f"/meshcat/arm/visuals/{g.name}" for g in visual.geometryObjects}
    for g in visual.geometryObjects:  # the URDF's Collada files, as they are
        mesh = meshes[f"/meshcat/arm/visuals/{g.name}"]
        assert mesh["format"] == "dae"
        assert mesh["data"] == Path(g.meshPath).read_text()

    # size: every mesh once, deflated (base64: 4/3), the viewer, and a small rest
    deflated = sum(len(zlib.compress(Path(g.meshPath).read_bytes(), 6)) for g in visual.geometryObjects)
    viewer_js = (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").stat().st_size
    size = path.stat().st_size
    assert size <= 8 * MIB  # the 10.6 MB of Collada text deflate to about 3.6 MiB
    assert size - viewer_js - 4 / 3 * deflated < 0.5 * MIB

    # the hand's keyframes are its placement by Pinocchio's kinematics at the keyframe times
    (anim,) = [c for c in commands if c["type"] == "set_animation"]
    clip = {a["path"]: a["clip"] for a in anim["animations"]}["/meshcat/arm/visuals/panda_hand_0"]
    tracks = {t["name"]: t["keys"] for t in clip["tracks"]}
    times = np.array([k["time"] for k in tracks[".position"]]) / clip["fps"]
    assert len(times) == math.ceil(panda_run.duration * 30) + 1
    data, geometry_data = panda.model.createData(), visual.createData()
    hand = visual.getGeometryId("panda_hand_0")
    expected = []
    for t in times:
        q = [np.interp(t, panda_run.t, panda_run.q[:, j]) for j in range(panda.nv)]
        pin.forwardKinematics(panda.model, data, np.array(q))
        pin.updateGeometryPlacements(panda.model, data, visual, geometry_data)
        expected.append(geometry_data.oMg[hand].translation.copy())
    np.testing.assert_allclose([k["value"] for k in tracks[".position"]], expected, atol=1e-6)
    assert np.ptp(np.array(expected), axis=0).max() > 0.05  # the hand does move


@pytest.mark.parametrize("frame", [None, "panda_link4"])
def test_generic_arm_paths_follow_a_frame(panda: Arm, panda_run: SimulationResult, frame: str | None) -> None:
    page = playback_html(panda_run, robot=panda, frame=frame)
    commands = {c["path"]: c for c in embedded_commands(page)}
    name = frame or "panda_hand_tcp"  # default: the last link of the chain
    for drawn_path, q in (("desired", panda_run.q_d), ("actual", panda_run.q)):
        attr = commands[f"/meshcat/paths/{drawn_path}"]["object"]["geometries"][0]["data"]["attributes"]
        drawn = np.frombuffer(attr["position"]["array"].data, dtype=np.float32).reshape(-1, 3)
        path = panda.frame_position(q, name)
        np.testing.assert_allclose(drawn[[0, -1]], path[[0, -1]], atol=1e-6)
        gap = np.linalg.norm(drawn[:, None, :] - path[None, ::10, :], axis=2).min(axis=1)
        assert gap.max() < 0.005  # each vertex on the path (within the 10-sample comparison grid)
        assert np.ptp(drawn, axis=0).max() > 0.05
    assert f"path of {name}" in page


def test_unknown_frame_is_refused(panda: Arm) -> None:
    with pytest.raises(ParameterError, match="no frame 'tool99'"):
        playback_html(_held(panda), robot=panda, frame="tool99")


def test_stl_arm_embeds_its_binary_meshes() -> None:
    arm = load_robot("xarm7")
    commands = embedded_commands(playback_html(_held(arm), robot=arm))
    by_path = {c["path"]: c for c in commands if c["type"] == "set_object"}
    for g in arm.visual_model.geometryObjects:
        geometry = by_path[f"/meshcat/arm/visuals/{g.name}"]["object"]["geometries"][0]
        assert geometry["format"] == "stl"
        assert geometry["data"].data == Path(g.meshPath).read_bytes()


OBJ = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nf 1 2 3\n"
STL = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.05 0 0\nvertex 0 0.05 0\nendloop\nendfacet\nendsolid t\n"  # noqa: E501
DAE = """<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit meter="1"/><up_axis>Z_UP</up_axis></asset>
<library_images><image id="skin"><init_from>{texture}</init_from></image></library_images>
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="9">0 0 0 0.05 0 0 0 0.05 0</float_array>
<technique_common><accessor source="#pa" count="3" stride="3"><param name="X" type="float"/>
<param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node>
</visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""


def _arm_urdf(root: Path, base_mesh: str, tip_mesh: str) -> Path:
    """root/pkg/urdf/arm.urdf: a one-joint arm whose two links show the given meshes."""
    inertia = 'ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"'
    inertial = f'<inertial><mass value="1"/><inertia {inertia}/></inertial>'
    text = f"""<robot name="two_meshes">
<link name="base">{inertial}<visual><geometry><mesh filename="{base_mesh}"/></geometry></visual></link>
<link name="tip">{inertial}<visual><geometry><mesh filename="{tip_mesh}"/></geometry></visual></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="tip"/><origin xyz="0 0 0.3"/>
<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
</robot>"""
    path = root / "pkg" / "urdf" / "arm.urdf"
    path.write_text(text)
    return path


@pytest.fixture
def layout(tmp_path: Path) -> Path:
    """pkg/urdf/, pkg/meshes/{base.obj, tip.stl, inside.dae}, outside/{secret.stl, secret.png}."""
    (tmp_path / "pkg" / "urdf").mkdir(parents=True)
    meshes = tmp_path / "pkg" / "meshes"
    meshes.mkdir()
    (tmp_path / "outside").mkdir()
    (meshes / "base.obj").write_text(OBJ)
    (meshes / "tip.stl").write_bytes(STL)
    (meshes / "skin.png").write_bytes(b"\x89PNG inside")
    (meshes / "inside.dae").write_text(DAE.format(texture="skin.png"))
    (meshes / "leaky.dae").write_text(DAE.format(texture="../../outside/secret.png"))
    (tmp_path / "outside" / "secret.stl").write_bytes(STL)
    (tmp_path / "outside" / "secret.png").write_bytes(b"\x89PNG SECRET")
    return tmp_path


def test_any_urdf_arm_shows_obj_and_stl_meshes_of_its_package(layout: Path) -> None:
    arm = load_arm(_arm_urdf(layout, "package://pkg/meshes/base.obj", "../meshes/tip.stl"))
    commands = embedded_commands(playback_html(_held(arm), robot=arm))
    by_path = {c["path"]: c for c in commands if c["type"] == "set_object"}
    formats = {
        p.rsplit("/", 1)[1]: c["object"]["geometries"][0]["format"]
        for p, c in by_path.items()
        if p.startswith("/meshcat/arm/visuals/")
    }
    assert formats == {"base_0": "obj", "tip_0": "stl"}
    assert by_path["/meshcat/arm/visuals/base_0"]["object"]["geometries"][0]["data"] == OBJ


@pytest.mark.parametrize(
    ("tip", "allow"),
    [
        ("{root}/outside/secret.stl", "outside"),  # a mesh outside the package
        ("package://pkg/meshes/leaky.dae", "outside"),  # a texture outside the package
    ],
)
def test_any_urdf_arm_refuses_other_files_unless_allowed(
    layout: Path, tip: str, allow: str, tmp_path: Path
) -> None:
    arm = load_arm(_arm_urdf(layout, "package://pkg/meshes/inside.dae", tip.format(root=layout)))
    out = tmp_path / "page.html"
    with pytest.raises(URDFError, match=r"outside the URDF's directory"):
        export_html(_held(arm), out, robot=arm)
    assert not out.exists()
    export_html(_held(arm), out, robot=arm, mesh_dirs=[layout / allow])
    assert out.stat().st_size > 100_000


def test_live_viewer_shows_a_generic_arm(panda: Arm, panda_run: SimulationResult) -> None:
    with Viewer(panda) as viewer:
        np.testing.assert_array_equal(viewer.q, panda.params.home)  # a generic arm starts at home
        viewer.display(panda_run.q[500])
        viewer.show_paths(panda_run, frame="panda_link7")
        np.testing.assert_array_equal(viewer.q, panda_run.q[500])
        with pytest.raises(StateError, match=r"shape \(\.\.\., 7\)"):
            viewer.display(np.zeros(3))


def test_cli_track_of_an_arm_writes_its_html(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from scara_pin.cli.main import main

    out = tmp_path / "ur5.html"
    args = ["track", "--robot", "ur5", "--duration", "0.5", "--motion", "circle", "--amplitude", "0.05"]
    assert main([*args, "--frame", "wrist_3_link", "--html", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().err
    page = out.read_text(encoding="utf-8")
    assert "path of wrist_3_link" in page
    paths = {c["path"] for c in embedded_commands(page) if c["type"] == "set_object"}
    assert {f"/meshcat/arm/visuals/{g.name}" for g in load_robot("ur5").visual_model.geometryObjects} <= paths
    assert main([*args, "--html", str(tmp_path / "ur5.png")]) == 2  # checked before the run
    assert "the animation is a .html/.htm file, not '.png'" in capsys.readouterr().err
    assert not (tmp_path / "ur5.png").exists()


def test_huge_mesh_is_refused_before_pinocchio_reads_it(layout: Path) -> None:
    huge = layout / "pkg" / "meshes" / "huge.stl"
    with huge.open("wb") as f:  # a sparse 300 MiB file: its size, not its bytes, is what counts
        f.truncate(300 * 2**20)
    arm = load_arm(_arm_urdf(layout, "package://pkg/meshes/huge.stl", "../meshes/tip.stl"))
    match = r"2 mesh files .* 3\.14\d*e\+08 bytes, above the limit mesh_bytes"
    with pytest.raises(LimitExceededError, match=match):
        arm.visual_model  # noqa: B018 - the lazy property reads the meshes


def test_textures_count_towards_the_mesh_bytes_of_a_page(layout: Path, tmp_path: Path) -> None:
    meshes = layout / "pkg" / "meshes"
    arm = load_arm(_arm_urdf(layout, "package://pkg/meshes/inside.dae", "../meshes/tip.stl"))
    files = sum((meshes / f).stat().st_size for f in ("inside.dae", "tip.stl"))
    out = tmp_path / "page.html"
    with (  # the meshes fit, their texture does not
        raised_limits(mesh_bytes=files),
        pytest.raises(LimitExceededError, match=r"3 mesh and texture files of the scene"),
    ):
        export_html(_held(arm), out, robot=arm)
    assert not out.exists()
    limit = files + (meshes / "skin.png").stat().st_size
    with raised_limits(mesh_bytes=limit):
        export_html(_held(arm), out, robot=arm)
    assert out.stat().st_size > 100_000
