from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from scara_pin import URDF_PATH, ParameterError, Robot, ScaraParameters, StateError, load_robot
from scara_pin.thesis import closed_form as cf
from scara_pin.thesis.parameters import GENERIC_PARAMETERS
from scara_pin.thesis.validation import random_states


def test_model_has_armature_gravity_and_limits(robot: Robot) -> None:
    p = robot.params
    np.testing.assert_array_equal(robot.model.armature, p.armature)
    np.testing.assert_array_equal(robot.model.gravity.linear, [0.0, 0.0, -p.g0])
    np.testing.assert_array_equal(robot.effort_limit, p.effort_limit)
    np.testing.assert_array_equal(robot.velocity_limit, p.velocity_limit)
    lo, hi = robot.position_limits
    np.testing.assert_array_equal(lo, p.position_lower)
    np.testing.assert_array_equal(hi, p.position_upper)
    assert robot.joint_names == ("joint1", "joint2", "joint3")
    assert robot.urdf_path == URDF_PATH


def test_shapes_single_and_batched(robot: Robot) -> None:
    q, v = random_states(robot.params, 5, seed=1)
    assert robot.mass_matrix(q[0]).shape == (3, 3)
    assert robot.mass_matrix(q).shape == (5, 3, 3)
    calls: list[tuple[Callable[..., np.ndarray], tuple[np.ndarray, ...]]] = [
        (robot.bias_forces, (q, v)),
        (robot.inverse_dynamics, (q, v, v)),
        (robot.forward_dynamics, (q, v, v)),
    ]
    for fn, args in calls:
        out = fn(*args)
        assert out.shape == (5, 3)
        # batches go through pinocchio.*InParallel: equal to single calls up to rounding
        np.testing.assert_allclose(out[2], fn(*(a[2] for a in args)), rtol=1e-14, atol=1e-14)
    assert robot.gravity(q).shape == (5, 3)
    assert robot.end_effector_position(q[0]).shape == (3,)
    assert robot.friction(v).shape == (5, 3)


def test_mass_matrix_is_symmetric_positive_definite(generic_robot: Robot) -> None:
    q, _ = random_states(generic_robot.params, 500, seed=2)
    M = generic_robot.mass_matrix(q)
    np.testing.assert_array_equal(M, np.swapaxes(M, 1, 2))
    assert np.linalg.eigvalsh(M).min() > 0.0


def test_forward_dynamics_inverts_inverse_dynamics_with_friction(generic_robot: Robot) -> None:
    rng = np.random.default_rng(3)
    q, v = random_states(generic_robot.params, 500, seed=3)
    a = rng.normal(scale=5.0, size=(500, 3))
    tau = generic_robot.inverse_dynamics(q, v, a)
    np.testing.assert_allclose(generic_robot.forward_dynamics(q, v, tau), a, rtol=0, atol=1e-9)
    p = generic_robot.params
    # thesis eq. (2.51): τ = (D + J) q̈ + C q̇ + f + g, all from the corrected closed form
    rhs = (
        np.einsum("bij,bj->bi", cf.mass_matrix(q, p), a)
        + cf.coriolis_centrifugal(q, v, p)
        + cf.gravity(q, p)
        + cf.friction(v, p)
    )
    np.testing.assert_allclose(tau, rhs, rtol=0, atol=1e-9)


def test_energy_is_conserved_without_torque_or_friction() -> None:
    """Free motion (τ = 0, no friction) keeps E = ½ q̇ᵀ(D + J)q̇ + m3 g0 d3; RK4 at 0.1 ms for 1 s."""
    p = ScaraParameters(
        viscous_friction=(0.0, 0.0, 0.0),
        coulomb_friction=(0.0, 0.0, 0.0),
        **{k: getattr(GENERIC_PARAMETERS, k) for k in ("l1", "l2", "d3_offset", "m1", "m2", "m3")},
    )
    r = load_robot(params=p)

    def energy(q: np.ndarray, v: np.ndarray) -> float:
        return float(0.5 * v @ cf.mass_matrix(q, p) @ v + p.m3 * p.g0 * (p.d3_offset + q[2]))

    def f(x: np.ndarray) -> np.ndarray:
        return np.concatenate([x[3:], r.forward_dynamics(x[:3], x[3:], np.zeros(3))])

    x = np.array([0.2, -0.5, 0.1, 2.0, -3.0, 0.4])
    e0 = energy(x[:3], x[3:])
    h = 1e-4
    for _ in range(10_000):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert abs(energy(x[:3], x[3:]) - e0) < 1e-9 * abs(e0)
    assert abs(x[2] - 0.1) > 0.01  # it actually moved (falls under gravity)


def test_load_robot_arguments() -> None:
    with pytest.raises(ParameterError, match="not both"):
        load_robot(URDF_PATH, params=ScaraParameters())
    r = load_robot(params=GENERIC_PARAMETERS)
    assert r.urdf_path is None and r.params == GENERIC_PARAMETERS
    assert "ScaraParameters" in repr(r)


@pytest.mark.parametrize(
    ("q", "v"),
    [
        ([0.0, 0.0], [0.0, 0.0, 0.0]),
        ([0.0, np.nan, 0.0], [0.0, 0.0, 0.0]),
        (np.zeros((2, 2, 3)), np.zeros((2, 2, 3))),
        (np.zeros((4, 3)), np.zeros((5, 3))),
    ],
)
def test_bad_states_raise_state_error(robot: Robot, q: object, v: object) -> None:
    with pytest.raises(StateError):
        robot.bias_forces(q, v)  # type: ignore[arg-type]


def test_non_finite_torque_is_rejected(robot: Robot) -> None:
    with pytest.raises(StateError, match="tau must be finite"):
        robot.forward_dynamics(np.zeros(3), np.zeros(3), [0.0, np.inf, 0.0])
