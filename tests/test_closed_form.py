from __future__ import annotations

import numpy as np
import pytest

from scara_pin import ParameterError, Robot, ScaraParameters, StateError, WorkspaceError, load_robot
from scara_pin.thesis import closed_form as cf
from scara_pin.thesis.parameters import GENERIC_PARAMETERS, THESIS_G0
from scara_pin.thesis.validation import random_states

TOL = 1e-10  # acceptance: corrected closed form vs Pinocchio


@pytest.fixture(scope="module", params=["thesis", "generic"])
def pair(request: pytest.FixtureRequest) -> tuple[ScaraParameters, Robot]:
    params = ScaraParameters() if request.param == "thesis" else GENERIC_PARAMETERS
    return params, load_robot(params=params)


def test_corrected_dynamics_match_pinocchio(pair: tuple[ScaraParameters, Robot]) -> None:
    params, robot = pair
    q, v = random_states(params, 1000, seed=7)
    np.testing.assert_allclose(cf.mass_matrix(q, params), robot.mass_matrix(q), rtol=0, atol=TOL)
    g = robot.gravity(q)
    np.testing.assert_allclose(cf.gravity(q, params), g, rtol=0, atol=TOL)
    np.testing.assert_allclose(
        cf.coriolis_centrifugal(q, v, params), robot.bias_forces(q, v) - g, rtol=0, atol=TOL
    )


def test_corrected_kinematics_match_pinocchio(pair: tuple[ScaraParameters, Robot]) -> None:
    params, robot = pair
    q, _ = random_states(params, 1000, seed=8)
    x = robot.end_effector_position(q)
    np.testing.assert_allclose(cf.end_effector_position(q, params), x, rtol=0, atol=TOL)
    T = cf.forward_kinematics(q, params)
    np.testing.assert_allclose(T[:, :3, 3], x, rtol=0, atol=TOL)
    np.testing.assert_allclose(T[:, 3], np.tile([0, 0, 0, 1.0], (len(q), 1)), rtol=0, atol=0)
    yaw = q[:, 0] + q[:, 1]
    np.testing.assert_allclose(T[:, :3, :3], cf.end_effector_rotation(q, params), rtol=0, atol=1e-15)
    np.testing.assert_allclose(T[:, 0, 0], np.cos(yaw), rtol=0, atol=1e-15)


def test_link_transforms_compose_to_forward_kinematics(pair: tuple[ScaraParameters, Robot]) -> None:
    params, _ = pair
    q, _ = random_states(params, 200, seed=9)
    L = cf.link_transforms(q, params)
    np.testing.assert_allclose(
        L[:, 0] @ L[:, 1] @ L[:, 2], cf.forward_kinematics(q, params), rtol=0, atol=1e-15
    )


def test_link_transforms_are_standard_dh_of_table_2_1() -> None:
    p = GENERIC_PARAMETERS
    q = np.array([0.3, -1.2, 0.07])
    rows = [(q[0], 0.0, p.l1, 0.0), (q[1], 0.0, p.l2, 0.0), (0.0, p.d3_offset + q[2], 0.0, 0.0)]
    L = cf.link_transforms(q, p)
    for i, row in enumerate(rows):
        np.testing.assert_allclose(L[i], cf.dh_transform(*row), rtol=0, atol=1e-15)


def test_modified_dh_is_eq_2_2() -> None:
    """Eq. (2.2) entry by entry for a twisted link."""
    th, d, a, al = 0.7, 0.2, 0.4, 0.3
    T = cf.dh_transform(th, d, a, al, modified=True)
    ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
    expect = [
        [ct, -st, 0, a],
        [st * ca, ct * ca, -sa, -sa * d],
        [st * sa, ct * sa, ca, ca * d],
        [0, 0, 0, 1],
    ]
    np.testing.assert_allclose(T, expect, rtol=0, atol=1e-15)


def test_batched_equals_stacked_and_leading_axes() -> None:
    p = GENERIC_PARAMETERS
    q, v = random_states(p, 12, seed=3)
    Mb = cf.mass_matrix(q, p)
    assert Mb.shape == (12, 3, 3)
    for k in range(12):
        np.testing.assert_array_equal(cf.mass_matrix(q[k], p), Mb[k])
        np.testing.assert_array_equal(
            cf.coriolis_centrifugal(q[k], v[k], p), cf.coriolis_centrifugal(q, v, p)[k]
        )
    q3d = q.reshape(3, 4, 3)
    assert cf.mass_matrix(q3d, p).shape == (3, 4, 3, 3)
    assert cf.forward_kinematics(q3d, p).shape == (3, 4, 4, 4)
    assert cf.gravity(q3d, p).shape == (3, 4, 3)
    assert cf.mass_matrix(q[0], p).shape == (3, 3)


def test_printed_forms_are_the_printed_expressions() -> None:
    """Spot values of the printed equations, computed by hand from the thesis text."""
    p = GENERIC_PARAMETERS
    q = np.array([0.4, 1.1, 0.05])
    c1, s1, c2 = np.cos(0.4), np.sin(0.4), np.cos(1.1)
    np.testing.assert_array_equal(cf.gravity(q, p, printed=True), [0.0, 0.0, -THESIS_G0])  # (A.46)
    T = cf.forward_kinematics(q, p, printed=True)  # (A.5)
    assert T[1, 3] == pytest.approx(p.l1 * c1 + p.l2 * np.cos(1.5), abs=1e-15)
    assert T[3, 3] == 0.0
    D = cf.mass_matrix(q, p, printed=True)  # (A.44): not symmetric when l1 != l2
    assert D[1, 0] - D[0, 1] == pytest.approx(p.m3 * (p.l2 - p.l1) * p.l2 * c2, abs=1e-15)
    assert cf.link_transforms(q, p, printed=True)[1, 1, 1] == pytest.approx(c1, abs=0)  # (A.3): C1 for C2
    assert cf.end_effector_position(q, p, printed=True)[1] == pytest.approx(p.l2 * np.cos(1.5) + p.l1 * s1)


def test_friction_reflection_and_sign() -> None:
    p = ScaraParameters()
    n, fv, fc = (np.asarray(x) for x in (p.gear_ratio, p.viscous_friction, p.coulomb_friction))
    v = np.array([0.2, -0.3, 0.0])
    np.testing.assert_allclose(cf.friction(v, p), n**2 * fv * v + n * fc * np.sign(v), rtol=1e-15)
    np.testing.assert_allclose(cf.friction(v, p, printed=True), n**2 * (fv * v + fc * np.sign(v)), rtol=1e-15)
    assert cf.friction(v, p)[2] == 0.0  # no dry friction at rest


@pytest.mark.parametrize("params", [ScaraParameters(), GENERIC_PARAMETERS])
def test_inverse_kinematics_both_elbows_reach_the_target(params: ScaraParameters) -> None:
    q, _ = random_states(params, 1000, seed=11)
    x = cf.end_effector_position(q, params)
    sol = cf.inverse_kinematics(x, params)
    for s in (sol.positive, sol.negative):
        np.testing.assert_allclose(cf.end_effector_position(s, params), x, rtol=0, atol=1e-10)
    assert np.all(sol.positive[:, 1] >= 0) and np.all(sol.negative[:, 1] <= 0)
    assert np.all(np.abs(sol.positive[:, 0]) <= np.pi)
    # the configuration that produced x is one of the two solutions
    pos = q[:, 1] >= 0
    np.testing.assert_allclose(sol.positive[pos, 1], q[pos, 1], atol=1e-7)
    wrapped = np.angle(np.exp(1j * (sol.positive[pos, 0] - q[pos, 0])))
    np.testing.assert_allclose(wrapped, 0.0, atol=1e-7)


def test_printed_inverse_kinematics_misses_but_elbow_mirror_is_the_slip() -> None:
    """(A.17) pairs θ1 = α + β with θ2 = +acos: that is the θ2 ≤ 0 elbow's θ1 (erratum A.17-theta1)."""
    p = GENERIC_PARAMETERS
    target = cf.end_effector_position([0.3, 0.9, 0.0], p)
    printed = cf.inverse_kinematics(target, p, printed=True).positive
    corrected = cf.inverse_kinematics(target, p)
    assert np.linalg.norm(cf.end_effector_position(printed, p) - target) > 0.1
    assert printed[0] == pytest.approx(corrected.negative[0], abs=1e-12)


@pytest.mark.parametrize(
    "target",
    [
        [1.0, 0.0, 0.3],
        [0.0, 0.05, 0.3],
        [0.5, 0.3, 0.9],
        [0.5, 0.3, 0.0],
        [[0.5, 0.3, 0.3], [2.0, 0.0, 0.3]],
    ],
)
def test_unreachable_targets_raise_workspace_error(target: list[float]) -> None:
    with pytest.raises(WorkspaceError, match="outside the workspace"):
        cf.inverse_kinematics(target, GENERIC_PARAMETERS)


def test_workspace_boundary_is_reachable() -> None:
    p = GENERIC_PARAMETERS
    sol = cf.inverse_kinematics([p.l1 + p.l2, 0.0, p.d3_offset], p)
    np.testing.assert_allclose(sol.positive, [0.0, 0.0, 0.0], atol=1e-7)


@pytest.mark.parametrize("bad", [[0.0, np.nan, 0.0], [0.0, 0.0], [[0.0, 0.0, np.inf]], "abc"])
def test_bad_joint_arrays_raise_state_error(bad: object) -> None:
    with pytest.raises(StateError):
        cf.mass_matrix(bad, ScaraParameters())  # type: ignore[arg-type]


def test_wrong_params_shapes_and_overflow_raise_typed_errors() -> None:
    q = np.zeros(3)
    for call in (
        lambda: cf.forward_kinematics(q, None),  # type: ignore[arg-type]
        lambda: cf.mass_matrix(q, {"l1": 1.0}),  # type: ignore[arg-type]
        lambda: cf.friction(q, "params"),  # type: ignore[arg-type]
        lambda: cf.inverse_kinematics([0.5, 0.2, 0.3], None),  # type: ignore[arg-type]
        lambda: cf.inverse_dynamics(q, q, q, None),  # type: ignore[arg-type]
    ):
        with pytest.raises(ParameterError, match="params must be a ScaraParameters"):
            call()
    with pytest.raises(StateError, match="theta must be finite"):
        cf.dh_transform(np.nan, 0, 0, 0)
    with pytest.raises(StateError, match="alpha must be real numbers"):
        cf.dh_transform(0, 0, 0, "a")
    with pytest.raises(StateError, match=r"broadcast together, got shapes \[\(2,\), \(3,\)"):
        cf.dh_transform(np.zeros(2), np.zeros(3), 0, 0)
    with pytest.raises(StateError, match="must broadcast together"):
        cf.inverse_dynamics(np.zeros((2, 3)), np.zeros((3, 3)), q, ScaraParameters())
    with np.errstate(over="ignore", invalid="ignore"), pytest.raises(StateError, match="overflow"):
        cf.inverse_dynamics([0.0, 1.0, 0.0], [1e200, 1e200, 0.0], q, ScaraParameters())
