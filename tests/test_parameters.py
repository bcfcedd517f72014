from __future__ import annotations

import dataclasses
import io
import math
from pathlib import Path

import numpy as np
import pytest
import yourdfpy

from scara_pin import URDF_PATH, ParameterError, ScaraParameters
from scara_pin.thesis.parameters import ASSUMPTIONS, GENERIC_PARAMETERS, THESIS_G0, assumptions_markdown

REPO = Path(__file__).resolve().parents[1]


def test_thesis_values_are_the_defaults() -> None:
    p = ScaraParameters()
    assert (p.l1, p.l2, p.d3_offset) == (0.5, 0.5, 0.3)  # Table 4.1 / A.1
    assert p.g0 == THESIS_G0 == 9.8062  # eq. (A.46)


def test_parameters_are_frozen_and_armature_read_only() -> None:
    p = ScaraParameters()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.m1 = 2.0  # type: ignore[misc]
    arm = p.armature
    assert not arm.flags.writeable
    np.testing.assert_allclose(arm, np.square(p.gear_ratio) * np.asarray(p.rotor_inertia), rtol=0)


def test_ints_and_lists_are_normalised_to_floats() -> None:
    p = ScaraParameters(m1=4, gear_ratio=[50, 50, 600])  # type: ignore[arg-type]
    assert isinstance(p.m1, float)
    assert p.gear_ratio == (50.0, 50.0, 600.0)
    assert hash(p) == hash(ScaraParameters(m1=4.0, gear_ratio=(50.0, 50.0, 600.0)))


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("m1", 0.0, "m1 must be > 0"),
        ("m3", -1.0, "m3 must be > 0"),
        ("l2", 0.0, "l2 must be > 0"),
        ("l1", math.nan, "must be finite"),
        ("g0", math.inf, "must be finite"),
        ("g0", -9.81, "g0 must be >= 0"),
        ("gear_ratio", (50.0, 0.0, 1.0), "gear_ratio must be > 0"),
        ("rotor_inertia", (1e-5, -1e-5, 0.0), "rotor_inertia must be >= 0"),
        ("coulomb_friction", (0.0, 0.0, -1.0), "coulomb_friction must be >= 0"),
        ("effort_limit", (1.0, 1.0, 0.0), "effort_limit must be > 0"),
        ("position_lower", (0.0, 0.0, 0.5), "must be below position_upper"),
        ("m2", "heavy", "must be a real number"),
        ("velocity_limit", (1.0, 2.0), "must be a real number"),
        ("l1", "0.5", "must be a real number"),  # float() would read it
        ("m3", True, "must be a real number"),  # float() would read it as 1 kg
        ("gear_ratio", ("50", 50.0, 600.0), "must be a real number"),
    ],
)
def test_bad_values_raise_parameter_error(field: str, value: object, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        ScaraParameters(**{field: value})  # type: ignore[arg-type]


def test_parameter_error_is_a_value_error() -> None:
    with pytest.raises(ValueError):  # noqa: PT011 - the built-in is the point
        ScaraParameters(m1=-1.0)


def test_payload_and_mass_error_helpers() -> None:
    p = ScaraParameters()
    assert p.with_payload(1.0).m3 == p.m3 + 1.0
    q = p.with_mass_error(0.2)
    assert (q.m1, q.m2, q.m3) == pytest.approx((1.2 * p.m1, 1.2 * p.m2, p.m3), rel=1e-15)


def test_shipped_urdf_equals_default_parameters() -> None:
    """The file and the defaults never drift (read independently with yourdfpy)."""
    assert URDF_PATH.is_file()
    assert ScaraParameters.from_urdf(URDF_PATH) == ScaraParameters()
    shipped = yourdfpy.URDF.load(str(URDF_PATH), load_meshes=False, build_scene_graph=False)
    generated = yourdfpy.URDF.load(
        io.BytesIO(ScaraParameters().to_urdf().encode()), load_meshes=False, build_scene_graph=False
    )
    assert shipped.robot == generated.robot  # links, joints, inertials, visuals, materials, limits


def test_repo_level_urdf_is_the_packaged_file() -> None:
    repo_copy = REPO / "urdf" / "scara.urdf"
    if not repo_copy.exists():  # installed from a wheel, no source tree
        pytest.skip("source tree not present")
    assert repo_copy.read_bytes() == URDF_PATH.read_bytes()


@pytest.mark.parametrize(
    "params",
    [
        ScaraParameters(),
        GENERIC_PARAMETERS,
        ScaraParameters(m3=2.5, rotor_inertia=(0.0, 0.0, 0.0), coulomb_friction=(0.0, 0.3, 0.0)),
    ],
)
def test_urdf_round_trip_is_exact(params: ScaraParameters, tmp_path: Path) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(params.to_urdf())
    assert ScaraParameters.from_urdf(path) == params


def test_assumptions_cover_every_field_and_readme_shows_them() -> None:
    fields_named = " ".join(a.field for a in ASSUMPTIONS)
    for f in dataclasses.fields(ScaraParameters):
        assert f.name in fields_named, f"{f.name} has no row in ASSUMPTIONS"
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    assert assumptions_markdown() in readme, "README's assumptions table is stale: run scripts/update_docs.py"


def test_payload_and_mass_error_refuse_non_numbers() -> None:
    p = ScaraParameters()
    for bad in ("x", None, True, float("nan")):
        with pytest.raises(ParameterError, match="with_payload: mass must be a finite number"):
            p.with_payload(bad)  # type: ignore[arg-type]
        with pytest.raises(ParameterError, match="with_mass_error: fraction must be a finite number"):
            p.with_mass_error(bad)  # type: ignore[arg-type]
    assert p.with_payload(0.5).m3 == p.m3 + 0.5
