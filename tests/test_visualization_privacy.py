"""Privacy of the viewer and the HTML export: only mesh files the URDF may share are embedded."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from scara_pin import URDF_PATH, load_robot
from scara_pin.core.exceptions import LimitExceededError, ParameterError, URDFError
from scara_pin.sim.result import SimulationResult
from scara_pin.viz.visualization import export_html, playback_html

STL = b"""solid t
facet normal 0 0 1
outer loop
vertex 0 0 0
vertex 0.05 0 0
vertex 0 0.05 0
endloop
endfacet
endsolid t
"""


def _result(duration: float = 0.1) -> SimulationResult:
    t = np.linspace(0.0, duration, 11)
    z = np.zeros((11, 3))
    return SimulationResult(t, z, z, z, z, z, z)


@pytest.fixture
def layout(tmp_path: Path) -> Path:
    """pkg/urdf/ARM.urdf with pkg/meshes/tool.stl, and outside/secret.stl next to pkg."""
    (tmp_path / "pkg" / "urdf").mkdir(parents=True)
    (tmp_path / "pkg" / "meshes").mkdir()
    (tmp_path / "outside").mkdir()
    (tmp_path / "pkg" / "meshes" / "tool.stl").write_bytes(STL)
    (tmp_path / "pkg" / "urdf" / "tool.stl").write_bytes(STL)
    (tmp_path / "outside" / "secret.stl").write_bytes(STL.replace(b"solid t", b"solid SECRET"))
    (tmp_path / "pkg" / "urdf" / "link.stl").symlink_to(tmp_path / "outside" / "secret.stl")
    return tmp_path


def _arm(layout: Path, mesh: str) -> Path:
    text = URDF_PATH.read_text().replace('<sphere radius="0.025"/>', f'<mesh filename="{mesh}"/>', 1)
    path = layout / "pkg" / "urdf" / f"arm{abs(hash(mesh))}.urdf"
    path.write_text(text)
    return path


@pytest.mark.parametrize("mesh", ["tool.stl", "package://pkg/meshes/tool.stl"])
def test_meshes_under_the_urdf_or_its_package_are_embedded(layout: Path, mesh: str) -> None:
    robot = load_robot(_arm(layout, mesh))
    page = playback_html(_result(), robot=robot)
    assert len(page) > 100_000


@pytest.mark.parametrize(
    "mesh",
    [
        "{root}/outside/secret.stl",
        "file://{root}/outside/secret.stl",
        "../../outside/secret.stl",
        "link.stl",  # a symbolic link inside the URDF's directory, to a file outside it
        "package://pkg/../outside/secret.stl",
    ],
)
def test_other_meshes_are_refused_unless_allowed(layout: Path, mesh: str, tmp_path: Path) -> None:
    robot = load_robot(_arm(layout, mesh.format(root=layout)))
    out = tmp_path / "page.html"
    with pytest.raises(URDFError, match=r"outside the URDF's directory|climbs out"):
        export_html(_result(), out, robot=robot)
    assert not out.exists()
    if "package://" not in mesh:
        export_html(_result(), out, robot=robot, mesh_dirs=[layout / "outside"])
        assert out.stat().st_size > 100_000


def test_keyframes_are_limited_before_recording() -> None:
    """v0.1: export_html(fps=1e9) tried to record 10¹⁰ keyframes."""
    with pytest.raises(LimitExceededError, match="keyframes"):
        playback_html(_result(10.0), fps=1e9)


@pytest.mark.parametrize(
    "kwargs",
    [{"fps": "30"}, {"fps": float("nan")}, {"robot": "arm"}, {"mesh_dirs": "/tmp"}, {"mesh_dirs": [3]}],
)
def test_arguments_are_type_checked(kwargs: dict[str, object]) -> None:
    with pytest.raises(ParameterError):
        playback_html(_result(), **kwargs)  # type: ignore[arg-type]
