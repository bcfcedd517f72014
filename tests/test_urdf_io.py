from __future__ import annotations

from pathlib import Path

import pytest

from scara_pin import ScaraParameters, URDFError, URDFNotFoundError, check_model, load_robot
from scara_pin.model.urdf_io import parse_xml, pinocchio_model, read_urdf


def test_missing_file_is_a_file_not_found_error(tmp_path: Path) -> None:
    missing = tmp_path / "nope.urdf"
    with pytest.raises(URDFNotFoundError, match="not found") as info:
        load_robot(missing)
    assert isinstance(info.value, FileNotFoundError)
    with pytest.raises(URDFNotFoundError):
        ScaraParameters.from_urdf(missing)


def test_malformed_xml_is_rejected_not_recovered(tmp_path: Path) -> None:
    """yourdfpy alone would 'recover' this into a robot with no joints."""
    broken = ScaraParameters().to_urdf().replace("</robot>", "")
    path = tmp_path / "broken.urdf"
    path.write_text(broken)
    for load in (ScaraParameters.from_urdf, load_robot, check_model):
        with pytest.raises(URDFError, match="not well-formed XML"):
            load(path)


def test_external_entity_is_never_resolved(tmp_path: Path) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET-TOKEN-42")
    text = (
        ScaraParameters()
        .to_urdf()
        .replace(
            "<?xml version='1.0' encoding='utf-8'?>",
            f'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY leak SYSTEM "file://{secret}">]>',
        )
        .replace('name="scara_pin_thesis_arm"', 'name="&leak;"')
    )
    path = tmp_path / "xxe.urdf"
    path.write_text(text)
    for load in (ScaraParameters.from_urdf, load_robot, check_model):
        with pytest.raises(URDFError, match="DOCTYPE or an entity") as info:
            load(path)
        assert "TOP-SECRET" not in str(info.value)


def test_internal_entity_declaration_is_rejected_too() -> None:
    with pytest.raises(URDFError, match="DOCTYPE"):
        parse_xml('<!DOCTYPE r [<!ENTITY a "x">]><robot name="&a;"/>')


def test_root_must_be_robot() -> None:
    with pytest.raises(URDFError, match="root element <sdf>"):
        parse_xml("<sdf/>")


def test_non_utf8_file(tmp_path: Path) -> None:
    path = tmp_path / "latin1.urdf"
    path.write_bytes('<robot name="caf\xe9"/>'.encode("latin-1"))
    with pytest.raises(URDFError, match="not UTF-8"):
        read_urdf(path)


def test_pinocchio_parser_detail_is_included() -> None:
    """Well-formed XML that urdfdom rejects: its stderr explanation ends up in the message."""
    text = (
        '<robot name="r"><link name="a"/><joint name="j" type="revolute">'
        '<parent link="a"/><child link="b"/></joint></robot>'
    )
    with pytest.raises(URDFError) as info:
        pinocchio_model(text, source="dangling.urdf")
    msg = str(info.value)
    assert "dangling.urdf" in msg
    assert "parser said:" in msg
    assert "b" in msg.split("parser said:")[1]
