from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from scara_pin import ParameterError, StateError, WorkspaceError
from scara_pin.sim.trajectory import (
    CircleTrajectory,
    JointSinusoid,
    QuinticTrajectory,
    ThesisTrajectory,
    Trajectory,
    scenario,
)
from scara_pin.thesis import closed_form as cf
from scara_pin.thesis.parameters import GENERIC_PARAMETERS


def _fd_check(traj: Trajectory, t: np.ndarray, h: float = 1e-5, tol: float = 1e-7) -> None:
    """Velocities and accelerations equal central differences of the positions / velocities."""
    _, v, a = traj(t)
    qp, vp, _ = traj(t + h)
    qm, vm, _ = traj(t - h)
    np.testing.assert_allclose((qp - qm) / (2 * h), v, rtol=0, atol=tol)
    np.testing.assert_allclose((vp - vm) / (2 * h), a, rtol=0, atol=tol)


def test_thesis_scenario_values() -> None:
    q, v, a = ThesisTrajectory()(np.array([0.0, np.pi / 2, 10.0]))
    np.testing.assert_allclose(q[0], [0, 0, 0], atol=0)
    np.testing.assert_allclose(v[0], [0.5, 0.5, 0.02], atol=1e-16)  # the robot starts at rest: ė(0) ≠ 0
    np.testing.assert_allclose(q[1], [0.5, 0.5, 0.02 * np.pi / 2], atol=1e-15)
    np.testing.assert_allclose(q[2, 2], 0.2, atol=1e-15)
    np.testing.assert_allclose(a[1], [-0.5, -0.5, 0.0], atol=1e-15)


@pytest.mark.parametrize(
    "traj", [ThesisTrajectory(), QuinticTrajectory(), CircleTrajectory()], ids=lambda t: t.name
)
def test_derivatives_are_consistent(traj: Trajectory) -> None:
    t = np.random.default_rng(0).uniform(0.01, 9.9, 200)
    t = t[np.abs(t - 2.0) > 1e-3]  # the quintic's second derivative has a kink at the end of the move
    _fd_check(traj, t)


@pytest.mark.parametrize(
    "traj", [ThesisTrajectory(), QuinticTrajectory(), CircleTrajectory()], ids=lambda t: t.name
)
def test_scalar_and_vector_time(traj: Trajectory) -> None:
    t = np.linspace(0, 5, 11)
    qs = np.stack([traj(float(ti))[0] for ti in t])
    assert traj(1.0)[0].shape == (3,)
    assert traj(t)[2].shape == (11, 3)
    np.testing.assert_allclose(traj(t)[0], qs, rtol=0, atol=1e-15)


def test_quintic_is_rest_to_rest() -> None:
    traj = QuinticTrajectory(start=(0.1, 0.2, 0.0), goal=(1.0, -1.0, 0.2), move_time=1.5)
    q, v, a = traj(np.array([-1.0, 0.0, 1.5, 3.0]))
    np.testing.assert_allclose(
        q, [[0.1, 0.2, 0.0], [0.1, 0.2, 0.0], [1.0, -1.0, 0.2], [1.0, -1.0, 0.2]], atol=1e-15
    )
    np.testing.assert_allclose(v, 0.0, atol=1e-15)
    np.testing.assert_allclose(a, 0.0, atol=1e-15)


def test_circle_is_a_circle_in_cartesian_space() -> None:
    traj = CircleTrajectory(params=GENERIC_PARAMETERS, center=(0.5, 0.1, 0.3), radius=0.1, omega=2.0)
    t = np.linspace(0, np.pi, 50)
    x = cf.end_effector_position(traj(t)[0], GENERIC_PARAMETERS)
    np.testing.assert_allclose(np.hypot(x[:, 0] - 0.5, x[:, 1] - 0.1), 0.1, atol=1e-12)
    np.testing.assert_allclose(x[:, 2], 0.3, atol=1e-15)
    np.testing.assert_allclose(np.unwrap(np.arctan2(x[:, 1] - 0.1, x[:, 0] - 0.5)), 2.0 * t, atol=1e-10)


def test_circle_outside_the_workspace_is_rejected() -> None:
    with pytest.raises(WorkspaceError):
        CircleTrajectory(center=(0.95, 0.0, 0.35), radius=0.2)


def test_bad_definitions() -> None:
    with pytest.raises(ParameterError, match="move_time"):
        QuinticTrajectory(move_time=0.0)
    with pytest.raises(ParameterError, match="radius"):
        CircleTrajectory(radius=-0.1)
    with pytest.raises(ParameterError, match="unknown scenario"):
        scenario("figure-eight")
    with pytest.raises(StateError):
        ThesisTrajectory()(np.array([0.0, np.nan]))


@pytest.mark.parametrize(
    ("make", "message"),
    [  # each was a raw numpy / Python error, at construction or in the first call
        (lambda: ThesisTrajectory(amplitude="abc"), "amplitude must be a sequence of numbers"),  # type: ignore[arg-type]
        (lambda: ThesisTrajectory(amplitude=(1.0, 1.0)), "values per joint|one value per joint"),  # type: ignore[arg-type]
        (lambda: QuinticTrajectory(move_time=np.inf), "move_time must be a finite number > 0"),
        (lambda: QuinticTrajectory(move_time="1"), "move_time must be a finite number > 0"),  # type: ignore[arg-type]
        (lambda: CircleTrajectory(center=(0.5, 0.0)), r"center must be \(x, y, z\)"),  # type: ignore[arg-type]
        (lambda: CircleTrajectory(omega=np.nan), "omega must be a finite non-zero number"),
        (lambda: JointSinusoid.around("abc"), "JointSinusoid.around needs n numbers"),
        (lambda: JointSinusoid.around([[0.0, 0.0], [0.0, 0.0]]), "center has shape"),
        (lambda: JointSinusoid.around([0.0], amplitude="x"), "JointSinusoid.around needs"),  # type: ignore[arg-type]
    ],
)
def test_bad_trajectory_arguments_are_parameter_errors(make: Callable[[], object], message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        make()
