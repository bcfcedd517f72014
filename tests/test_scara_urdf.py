from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from lxml import etree

from scara_pin import ModelStructureError, ScaraParameters
from scara_pin.thesis.parameters import JOINT_NAMES


def _mutated(tmp_path: Path, edit: Callable[[Any], None]) -> Path:
    root = etree.fromstring(ScaraParameters().to_urdf().encode())
    edit(root)
    path = tmp_path / "mutated.urdf"
    path.write_bytes(etree.tostring(root))
    return path


def _joint(root: Any, name: str) -> Any:
    return root.find(f"joint[@name='{name}']")


def _set(xpath: str, **attrib: str) -> Callable[[Any], None]:
    def edit(root: Any) -> None:
        el = root.find(xpath)
        for k, v in attrib.items():
            el.set(k, v)

    return edit


def _drop_joint3(root: Any) -> None:
    root.remove(_joint(root, "joint3"))
    root.remove(root.find("link[@name='link3']"))
    for el in root.iter("transmission", "{urn:scara-pin:urdf-extension:1}drive"):
        if "joint3" in etree.tostring(el).decode():
            el.getparent().remove(el)


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (_drop_joint3, "exactly revolute, revolute, prismatic"),
        (_set("joint[@name='joint3']", type="revolute"), "exactly revolute, revolute, prismatic"),
        (_set("joint[@name='joint2']/axis", xyz="1 0 0"), "joint2' axis is"),
        (_set("joint[@name='joint2']/origin", rpy="0.1 0 0"), "origin has a rotation"),
        (_set("joint[@name='joint1']/origin", xyz="0 0 0.2"), "must sit at the base origin"),
        (_set("joint[@name='joint2']/origin", xyz="0.5 0.1 0"), r"must be \(l1, 0, 0\)"),
        (_set("link[@name='link1']/inertial/inertia", izz="0.2"), "I_zz = 0.2"),
        (_set("link[@name='link2']/inertial/origin", xyz="0.2 0 0"), "centre of mass"),
        (_set("link[@name='link3']/inertial/origin", xyz="0 0 0.05"), "a point mass at its origin"),
        (_set("joint[@name='joint3']/dynamics", damping="1.0"), "edit both or remove one"),
    ],
)
def test_wrong_shapes_are_rejected_with_the_reason(
    tmp_path: Path, edit: Callable[[Any], None], match: str
) -> None:
    with pytest.raises(ModelStructureError, match=match):
        ScaraParameters.from_urdf(_mutated(tmp_path, edit))


def test_every_mismatch_is_listed(tmp_path: Path) -> None:
    def two_problems(root: Any) -> None:
        _set("joint[@name='joint1']/axis", xyz="0 1 0")(root)
        _set("link[@name='link1']/inertial/inertia", izz="1.0")(root)

    with pytest.raises(ModelStructureError) as info:
        ScaraParameters.from_urdf(_mutated(tmp_path, two_problems))
    assert "joint1' axis" in str(info.value)
    assert "link1' I_zz" in str(info.value)


def test_missing_limit_is_rejected(tmp_path: Path) -> None:
    def drop_limit(root: Any) -> None:
        j = _joint(root, "joint3")
        j.remove(j.find("limit"))

    # urdfdom requires limits on prismatic joints too; yourdfpy reads the file, we reject it
    with pytest.raises(ModelStructureError, match="needs <limit"):
        ScaraParameters.from_urdf(_mutated(tmp_path, drop_limit))


def test_foreign_scara_without_drive_extension_gets_ideal_drives(tmp_path: Path) -> None:
    """A third-party RRP URDF without scara_pin's drive element: N from <transmission>, J = 0."""

    def strip_extension(root: Any) -> None:
        for el in list(root.iter("{urn:scara-pin:urdf-extension:1}drive")):
            root.remove(el)
        for j in JOINT_NAMES:
            _joint(root, j).find("dynamics").set("friction", "0.5")

    p = ScaraParameters.from_urdf(_mutated(tmp_path, strip_extension))
    ref = ScaraParameters()
    assert p.gear_ratio == ref.gear_ratio
    assert p.rotor_inertia == (0.0, 0.0, 0.0)
    assert p.coulomb_friction == pytest.approx([0.5 / n for n in ref.gear_ratio], rel=1e-15)
    assert p.viscous_friction == pytest.approx(ref.viscous_friction, rel=1e-12)
    assert (p.l1, p.l2, p.d3_offset, p.m1, p.m2, p.m3) == (
        ref.l1,
        ref.l2,
        ref.d3_offset,
        ref.m1,
        ref.m2,
        ref.m3,
    )


def test_generated_urdf_has_primitive_coloured_visuals_only() -> None:
    root = etree.fromstring(ScaraParameters().to_urdf().encode())
    shapes = [g[0].tag for g in root.iter("geometry")]
    assert shapes and set(shapes) <= {"box", "cylinder", "sphere"}
    assert not list(root.iter("mesh"))
    materials = {m.get("name"): m for m in root.findall("material")}
    for vis in root.iter("visual"):
        assert materials[vis.find("material").get("name")].find("color") is not None
    for j in JOINT_NAMES:
        lim = _joint(root, j).find("limit")
        assert {"lower", "upper", "velocity", "effort"} <= set(lim.keys())
