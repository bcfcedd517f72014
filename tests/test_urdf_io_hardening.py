"""Regression tests of issue 16: a validator that cannot be fooled, XML safety by parsing, URDF limits."""

from __future__ import annotations

import contextlib
import os
import re
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from scara_pin import URDF_PATH, load_robot
from scara_pin.cli.main import main
from scara_pin.core.exceptions import LimitExceededError, URDFError
from scara_pin.core.limits import raised_limits
from scara_pin.model.model_checks import check_model, example_robot_urdf
from scara_pin.model.urdf_io import check_parsers_agree, parse_xml, pinocchio_model, read_urdf, yourdfpy_robot

SHIPPED = URDF_PATH.read_text()

# Pinocchio drops each of these <inertial>s (zero mass, or default inertia) and says so on stderr;
# yourdfpy reads them. v0.1's `validate` passed all three.
BROKEN_INERTIALS = {
    "mass with spaces": (
        SHIPPED.replace('<mass value="3.0"/>', '<mass value=" 3.0 "/>', 1),
        "mass \\[ 3.0 \\]",
    ),
    "missing ixx": (re.sub(r'ixx="0.0" ', "", SHIPPED, count=1), "missing ixx"),
    "iyy nan": (re.sub(r'iyy="[0-9.e-]+"', 'iyy="nan"', SHIPPED, count=1), "iyy is not a valid double"),
}


@pytest.mark.parametrize("case", sorted(BROKEN_INERTIALS))
def test_pinocchio_diagnostics_are_errors(
    tmp_path: Path, case: str, capsys: pytest.CaptureFixture[str]
) -> None:
    text, said = BROKEN_INERTIALS[case]
    assert text != SHIPPED
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    for load in (load_robot, check_model):
        with pytest.raises(URDFError, match=said):
            load(path)
    assert main(["validate", "--urdf", str(path), "--samples", "10"]) == 2
    err = capsys.readouterr().err
    assert "reported problems" in err and "PASSED" not in err


def test_validate_checks_the_file_not_its_parameters(tmp_path: Path) -> None:
    """The model must be built from the file: a dropped inertial changes M(q) by m2-sized terms."""
    text, _ = BROKEN_INERTIALS["mass with spaces"]
    # What Pinocchio alone builds from this file (its diagnostics aside): link2 has no mass.
    with open(os.devnull, "w") as sink, contextlib.redirect_stderr(sink):
        dropped = pin.buildModelFromXML(text)
    good = pinocchio_model(SHIPPED)
    q = np.array([0.3, 0.4, 0.05])
    M_dropped = pin.crba(dropped, dropped.createData(), q)
    M_good = pin.crba(good, good.createData(), q)
    assert abs(M_good[0, 0] - M_dropped[0, 0]) > 1.0  # the v0.1 defect: off by about 1.57 kg m^2
    with pytest.raises(URDFError, match="link2"):
        pinocchio_model(text)


def _model_and_ydf() -> tuple[object, object]:
    return pinocchio_model(SHIPPED), yourdfpy_robot(SHIPPED)


def test_parser_disagreement_names_the_field() -> None:
    model, ydf = _model_and_ydf()
    check_parsers_agree(model, ydf)  # the shipped arm: both parsers agree
    cases = []
    m = model.copy()  # type: ignore[attr-defined]
    m.inertias[2] = pin.Inertia(1.5, m.inertias[2].lever, m.inertias[2].inertia)
    cases.append((m, r"joint 'joint2'.*<mass>"))
    m = model.copy()  # type: ignore[attr-defined]
    m.inertias[1] = pin.Inertia(m.inertias[1].mass, np.array([0.2, 0.0, 0.0]), m.inertias[1].inertia)
    cases.append((m, "centre of mass"))
    m = model.copy()  # type: ignore[attr-defined]
    inertia = m.inertias[1].inertia.copy()
    inertia[2, 2] *= 2
    m.inertias[1] = pin.Inertia(m.inertias[1].mass, m.inertias[1].lever, inertia)
    cases.append((m, "<inertia>"))
    m = model.copy()  # type: ignore[attr-defined]
    m.upperPositionLimit[1] = 1.0
    cases.append((m, "joint 'joint2' <limit upper>"))
    m = model.copy()  # type: ignore[attr-defined]
    m.effortLimit[2] = 1.0
    cases.append((m, "joint 'joint3' <limit effort>"))
    m = model.copy()  # type: ignore[attr-defined]
    m.jointPlacements[2] = pin.SE3(np.eye(3), np.array([0.4, 0.0, 0.0]))
    cases.append((m, "link 'link2' placement"))
    for broken, field in cases:
        with pytest.raises(URDFError, match=field):
            check_parsers_agree(broken, ydf)


def test_axis_disagreement_is_named() -> None:
    _, ydf = _model_and_ydf()
    other = pinocchio_model(SHIPPED.replace('<axis xyz="0.0 0.0 1.0"/>', '<axis xyz="0.0 1.0 0.0"/>', 1))
    with pytest.raises(URDFError, match="joint 'joint1' <axis xyz>"):
        check_parsers_agree(other, ydf)


def _inertia(text: str, link: str, **values: str) -> str:
    block = re.search(rf'<link name="{link}">.*?</link>', text, re.S)
    assert block is not None
    new = block.group(0)
    for k, v in values.items():
        new = re.sub(rf'{k}="[^"]*"', f'{k}="{v}"', new, count=1)
    return text.replace(block.group(0), new)


@pytest.mark.parametrize(
    ("values", "said"),
    [
        ({"ixx": "-0.01"}, "not positive"),
        ({"ixx": "0.001", "iyy": "0.001"}, "triangle inequality"),  # I_zz = 0.0833 > I_xx + I_yy
        ({"ixy": "0.5"}, "not positive"),
    ],
)
def test_unphysical_inertias_are_refused(tmp_path: Path, values: dict[str, str], said: str) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(_inertia(SHIPPED, "link1", **values))
    for load in (load_robot, check_model):
        with pytest.raises(URDFError, match=said):
            load(path)


def test_example_robots_still_pass() -> None:
    for rel in ("ur_description/urdf/ur5_robot.urdf", "panda_description/urdf/panda.urdf"):
        text = read_urdf(example_robot_urdf(rel))
        check_parsers_agree(pinocchio_model(text), yourdfpy_robot(text))


def _dtd_document() -> str:
    return '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY name "sneaky">]>\n' + SHIPPED.split("?>", 1)[
        1
    ].replace('name="scara_pin_thesis_arm"', 'name="&name;"', 1)


def test_utf16_file_with_dtd_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "utf16.urdf"
    path.write_bytes(
        _dtd_document()
        .replace('<?xml version="1.0"?>', '<?xml version="1.0" encoding="UTF-16"?>')
        .encode("utf-16")
    )
    with pytest.raises(URDFError, match="declares a DOCTYPE"):
        read_urdf(path)
    plain = tmp_path / "utf16-plain.urdf"
    plain.write_bytes(SHIPPED.replace("utf-8", "UTF-16").encode("utf-16"))
    with pytest.raises(URDFError, match="UTF-16"):
        read_urdf(plain)


def test_utf7_file_with_dtd_is_refused(tmp_path: Path) -> None:
    """UTF-7 hides '<!DOCTYPE' from a byte pattern as '+ADw-!DOCTYPE'; the parsed document shows it."""
    dtd, body = _dtd_document().split("\n", 2)[1:]
    hidden = dtd.replace("<", "+ADw-").replace(">", "+AD4-")  # '<' and '>' in UTF-7's base64 form
    data = f'<?xml version="1.0" encoding="UTF-7"?>\n{hidden}\n{body}'.encode("ascii")
    assert b"<!DOCTYPE" not in data
    path = tmp_path / "utf7.urdf"
    path.write_bytes(data)
    with pytest.raises(URDFError, match="declares a DOCTYPE"):
        read_urdf(path)


def test_doctype_refused_after_parsing(tmp_path: Path) -> None:
    with pytest.raises(URDFError, match="DOCTYPE"):
        parse_xml(_dtd_document())
    with pytest.raises(URDFError, match="DOCTYPE"):
        parse_xml('<?xml version="1.0"?><!DOCTYPE robot SYSTEM "robot.dtd"><robot name="x"/>')


def test_forty_thousand_links_refused_fast(tmp_path: Path) -> None:
    links = "".join(f'<link name="l{i}"/>' for i in range(40_000))
    joints = "".join(
        f'<joint name="j{i}" type="fixed"><parent link="l{i}"/><child link="l{i + 1}"/></joint>'
        for i in range(39_999)
    )
    path = tmp_path / "huge.urdf"
    path.write_text(f'<?xml version="1.0"?><robot name="huge">{links}{joints}</robot>')
    start = time.perf_counter()
    with pytest.raises(LimitExceededError, match="urdf_links") as info:
        load_robot(path)
    assert time.perf_counter() - start < 10.0  # not a hang: v0.1 took minutes (0.3 s on an idle machine)
    assert info.value.limit == "urdf_links" and info.value.value == 40_000


def test_size_and_element_limits(tmp_path: Path) -> None:
    with raised_limits(urdf_bytes=1000), pytest.raises(LimitExceededError, match="urdf_bytes"):
        read_urdf(URDF_PATH)
    with raised_limits(urdf_elements=50), pytest.raises(LimitExceededError, match="urdf_elements"):
        read_urdf(URDF_PATH)
    read_urdf(URDF_PATH)  # the limits are restored after the block


def test_moving_joint_limit_guards_pinocchio_data() -> None:
    """Pinocchio's Data grows as nv³ (513 MB at nv = 200): a long chain is refused before it is built."""
    links = "".join(f'<link name="l{i}"/>' for i in range(201))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>'
        for i in range(200)
    )
    with pytest.raises(LimitExceededError, match="urdf_joints") as info:
        pinocchio_model(f'<robot name="chain">{links}{joints}</robot>')
    assert info.value.value == 200
