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


@pytest.mark.filterwarnings("error::RuntimeWarning")
@pytest.mark.parametrize(
    ("make", "message"),
    [  # each gave numpy overflow warnings and inf/NaN, or a raw OverflowError (the circle)
        (lambda: JointSinusoid.around([0.0, 0.0], omega=1e300), r"give \|omega\| <= 1\.34e\+154 rad/s"),
        (lambda: JointSinusoid.around([0.0], amplitude=1e300, omega=1e10), r"give \|omega\| <= 1\.34e\+04"),
        (
            lambda: ThesisTrajectory(omega=(1.0, 1e300, 1.0)),
            "omega 1e\\+300 rad/s with the amplitude of joint 2",
        ),
        (lambda: CircleTrajectory(omega=1e160), "omega 1e\\+160 rad/s with radius"),
        (lambda: QuinticTrajectory(move_time=1e-300), "give a longer move_time or a shorter move"),
        (lambda: QuinticTrajectory(start=(-1e308, 0.0, 0.0), goal=(1e308, 0.0, 0.0)), "beyond float64"),
    ],
)
def test_motions_that_overflow_float64_are_refused_at_construction(
    make: Callable[[], object], message: str
) -> None:
    with pytest.raises(ParameterError, match=message):
        make()


@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_an_overflow_at_evaluation_is_a_parameter_error_not_inf() -> None:
    ramp = ThesisTrajectory(rate=(0.0, 0.0, 1e300))
    assert np.isfinite(ramp(1.0)[0]).all()
    with pytest.raises(
        ParameterError, match=r"'thesis' overflows float64 at t = 1e\+10 s \(desired positions"
    ):
        ramp(np.array([0.0, 1e10]))
    fast = JointSinusoid.around([0.0], amplitude=1e300, omega=1e4)
    with pytest.raises(ParameterError, match="'sinusoid' overflows float64 at t = 1e\\+305 s"):
        fast(1e305)


def test_an_arm_circle_out_of_reach_is_refused_before_the_ik_runs() -> None:
    import time

    import scara_pin
    from scara_pin.sim.trajectory import ArmCircle

    ur5 = scara_pin.load_robot("ur5")
    start = time.perf_counter()
    for radius in (1e6, 1e300):  # 1e6 ran the whole IK, then blamed the joint limits; 1e300 overflowed
        with pytest.raises(
            ParameterError, match=r"out of the arm's reach: frame 'tool0' .* never more than 1\.24 m"
        ):
            ArmCircle(ur5, "tool0", radius=radius)
    assert time.perf_counter() - start < 0.05  # refused up front: 10 000 CLIK steps take about 1 s
    with pytest.raises(ParameterError, match=r"no circle of radius above 0\.92\d m can be followed"):
        ArmCircle(ur5, "tool0", radius=1.0)  # a full turn: 2 r must be within the reach of the start
    with pytest.raises(ParameterError, match=r"turns the circle by more than π per step .* <= 3142 rad/s"):
        ArmCircle(ur5, "tool0", omega=1e300, duration=0.1)
    with pytest.raises(ParameterError, match=r"gain 1e\+300 1/s times step 0\.001 s exceeds 2\.78"):
        ArmCircle(ur5, "tool0", gain=1e300, duration=0.1)
