from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from scara_pin import URDF_PATH, ModelCheckReport, ScaraParameters, check_model, cross_check, load_robot
from scara_pin.core.exceptions import LimitExceededError, ParameterError
from scara_pin.model.model_checks import TOLERANCES, example_robot_urdf
from scara_pin.thesis.parameters import GENERIC_PARAMETERS
from scara_pin.thesis.validation import closed_form_value, random_states

EXAMPLE_ROBOTS = [
    "double_pendulum_description/urdf/double_pendulum.urdf",
    "double_pendulum_description/urdf/double_pendulum_continuous.urdf",
    "ur_description/urdf/ur5_robot.urdf",
    "panda_description/urdf/panda.urdf",  # a mimic finger joint
]


@pytest.mark.parametrize("params", [ScaraParameters(), GENERIC_PARAMETERS], ids=["thesis", "generic"])
def test_cross_check_acceptance(params: ScaraParameters) -> None:
    """Issue acceptance: corrected closed form ≤ 1e-10 vs Pinocchio over 1000 seeded states."""
    report = cross_check(params, samples=1000, seed=0)
    assert report.passed, report.table()
    assert max(report.corrected.values()) <= 1e-10
    assert set(report.corrected) >= {
        "mass_matrix",
        "coriolis_centrifugal",
        "gravity",
        "forward_kinematics",
        "yourdfpy_fk",
    }
    assert min(report.printed.values()) > 1e-3  # every printed quantity has at least one slip
    json.dumps(report.to_dict())


def test_cross_check_is_deterministic() -> None:
    a = cross_check(GENERIC_PARAMETERS, samples=50, seed=3)
    b = cross_check(GENERIC_PARAMETERS, samples=50, seed=3)
    assert a.corrected == b.corrected and a.printed == b.printed


@pytest.mark.parametrize("urdf", ["shipped", *EXAMPLE_ROBOTS])
def test_check_model_passes_on_real_robots(urdf: str) -> None:
    path = URDF_PATH if urdf == "shipped" else example_robot_urdf(urdf)
    report = check_model(path, samples=30, seed=1)
    assert report.passed, report.to_dict()
    assert report.errors["mass_matrix_min_eigenvalue"] > 0
    assert report.nv >= 2


def test_report_flags_failures() -> None:
    errors = dict.fromkeys(TOLERANCES, 0.0) | {"mass_matrix_min_eigenvalue": 0.1}
    good = ModelCheckReport(Path("x.urdf"), "x", 2, 2, 1, 0, errors)
    assert good.passed
    bad = ModelCheckReport(Path("x.urdf"), "x", 2, 2, 1, 0, errors | {"energy_balance": 1e-3})
    assert bad.failures == ["energy_balance"]
    indefinite = ModelCheckReport(
        Path("x.urdf"), "x", 2, 2, 1, 0, errors | {"mass_matrix_min_eigenvalue": -1e-3}
    )
    assert indefinite.failures == ["mass_matrix_min_eigenvalue"]


def test_unknown_example_robot() -> None:
    from scara_pin import URDFNotFoundError

    with pytest.raises(URDFNotFoundError, match=r"no robots/nope\.urdf"):
        example_robot_urdf("nope.urdf")


def test_helpers_refuse_unknown_quantities_and_bad_sample_counts() -> None:
    robot = load_robot()
    q = np.zeros((1, 3))
    for name in ("dh_transform", "__init__", "nope"):
        with pytest.raises(ParameterError, match=f"unknown quantity '{re.escape(name)}'"):
            closed_form_value(robot, name, q, q, printed=False)
    for bad in (-1, "10", 2.5):
        with pytest.raises(ParameterError, match="samples must be an integer"):
            random_states(ScaraParameters(), bad, 0)  # type: ignore[arg-type]
    with pytest.raises(LimitExceededError, match="limit check_states"):
        random_states(ScaraParameters(), 10**12, 0)
