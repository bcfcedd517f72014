"""Numbers that overflow are refused at the boundary; public functions type-check their arguments."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pytest

from scara_pin import ScaraParameters, load_robot
from scara_pin.core.exceptions import ParameterError, ScaraPinError, StateError, URDFNotFoundError
from scara_pin.model.model_checks import check_model
from scara_pin.thesis.validation import cross_check


@pytest.mark.parametrize("speed", [1e200, 1e160])
def test_huge_speeds_give_a_typed_error_not_nan(speed: float) -> None:
    robot = load_robot()
    q, v = np.zeros(3), np.array([speed, 0.0, 0.0])
    calls: list[Callable[[], object]] = [
        lambda: robot.bias_forces(q, v),
        lambda: robot.inverse_dynamics(q, v, np.zeros(3)),
        lambda: robot.forward_dynamics(q, v, np.zeros(3)),
        lambda: robot.forward_dynamics(np.zeros((4, 3)), np.tile(v, (4, 1)), np.zeros((4, 3))),
    ]
    for call in calls:
        with pytest.raises(StateError, match="overflow"):
            call()


def test_finite_extremes_still_work() -> None:
    robot = load_robot()
    assert np.all(np.isfinite(robot.bias_forces(np.zeros(3), [1e3, 1e3, 1e2])))


@pytest.mark.parametrize("field", ["m3", "m1", "l1"])
def test_overflowing_parameters_are_refused(field: str) -> None:
    with pytest.raises(ParameterError, match="non-finite"):
        load_robot(params=replace(ScaraParameters(), **{field: 1e308}))  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "call",
    [
        lambda: load_robot(params="thesis"),  # type: ignore[call-overload]
        lambda: load_robot(42),  # type: ignore[call-overload]
        lambda: cross_check(samples="10"),  # type: ignore[arg-type]
        lambda: cross_check(samples=None),  # type: ignore[arg-type]
        lambda: cross_check(seed=-1),
        lambda: cross_check(tolerance=float("nan")),
        lambda: cross_check(ScaraParameters(), urdf="x.urdf"),
        lambda: check_model(None),  # type: ignore[arg-type]
        lambda: check_model("x.urdf", samples=2.5),  # type: ignore[arg-type]
        lambda: load_robot().mass_matrix("abc"),
        lambda: load_robot().mass_matrix([0.0, 0.0]),
        lambda: load_robot().gravity(None),  # type: ignore[arg-type]
    ],
)
def test_public_functions_type_check(call: object) -> None:
    with pytest.raises(ScaraPinError) as info:
        call()  # type: ignore[operator]
    assert isinstance(info.value, (ParameterError, StateError, URDFNotFoundError))
