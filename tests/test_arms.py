"""The generic arm: any fixed-base URDF, example-robot-data arms by name, n-joint control."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import scara_pin
from scara_pin.control.controllers import PID, ComputedTorquePD, FuzzyComputedTorque, FuzzyGains, FuzzyPD
from scara_pin.control.factory import make_controller
from scara_pin.core.exceptions import ModelStructureError, ParameterError, StateError, URDFNotFoundError
from scara_pin.model.arm import Arm
from scara_pin.model.arms import ROBOTS, ArmParameters, load_arm, robot_status, with_mass_scale, with_payload
from scara_pin.model.model_checks import check_model, example_robot_urdf
from scara_pin.sim.batch import simulate_batch
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ArmCircle, JointSinusoid, QuinticTrajectory, scenario
from scara_pin.thesis.robot import Robot

PANDA_URDF = "panda_description/urdf/panda.urdf"


@pytest.fixture(scope="module")
def panda() -> Arm:
    return scara_pin.load_robot("panda")


@pytest.fixture(scope="module")
def ur5() -> Arm:
    return scara_pin.load_robot("ur5")


def test_panda_by_name_locks_the_fingers_and_keeps_their_mass(panda: Arm) -> None:
    full = pin.buildModelFromUrdf(str(example_robot_urdf(PANDA_URDF)))
    assert panda.nv == 7 and not isinstance(panda, Robot)
    assert panda.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    # buildReducedModel merges the locked fingers into the hand: the total mass is kept
    total = sum(Y.mass for Y in list(full.inertias)[1:])
    assert sum(panda.params.masses) == pytest.approx(total, rel=1e-12)
    # at the locked finger position, the reduced model's gravity equals the full model's
    q = np.array(panda.params.home)
    g_full = pin.computeGeneralizedGravity(full, full.createData(), np.concatenate([q, [0.0, 0.0]]))
    np.testing.assert_allclose(panda.gravity(q), g_full[:7], rtol=1e-12, atol=1e-12)


def test_friction_and_armature_say_where_they_come_from(panda: Arm) -> None:
    viscous, coulomb = panda.friction_coefficients
    np.testing.assert_array_equal(viscous, np.full(7, 0.003))  # <dynamics damping="0.003">
    np.testing.assert_array_equal(coulomb, np.zeros(7))
    assert all(s == "URDF <dynamics damping friction>" for s in panda.params.friction_source)
    assert panda.params.armature == (0.0,) * 7  # URDF cannot express it: an assumption
    so101 = scara_pin.load_robot("so101")
    assert all("assumption" in s for s in so101.params.friction_source)


def test_an_unlocked_mimic_joint_is_refused() -> None:
    path = example_robot_urdf(PANDA_URDF)
    with pytest.raises(ModelStructureError, match="mimics 'panda_finger_joint1'"):
        load_arm(path, locked={})
    with pytest.raises(ModelStructureError, match="lock both"):
        load_arm(path, locked={"panda_finger_joint1": 0.01})
    with pytest.raises(ParameterError, match=r"lock it at 0\.01"):
        load_arm(path, locked={"panda_finger_joint1": 0.01, "panda_finger_joint2": 0.0})
    with pytest.raises(ParameterError, match="within its limits"):
        load_arm("panda", locked={"panda_finger_joint1": 0.5, "panda_finger_joint2": 0.5})
    with pytest.raises(ParameterError, match="cannot lock joint 'nope'"):
        load_arm("ur5", locked={"nope": 0.0})


def test_continuous_joints_become_unbounded_revolute_joints() -> None:
    kinova = scara_pin.load_robot("kinova")
    path = example_robot_urdf(ROBOTS["kinova"].urdf)
    original = pin.buildModelFromUrdf(str(path))  # continuous joints: (cos, sin) in Pinocchio
    assert original.nq == 9 and kinova.model.nq == kinova.nv == 6
    assert kinova.params.continuous == ("j2s6s200_joint_1", "j2s6s200_joint_4", "j2s6s200_joint_6")
    lo, hi = kinova.position_limits
    assert np.isinf(lo[[0, 3, 5]]).all() and np.isinf(hi[[0, 3, 5]]).all()
    rng = np.random.default_rng(3)
    q = np.array(kinova.params.home) + rng.uniform(-0.3, 0.3, 6)
    v, a = rng.normal(size=6), rng.normal(size=6)
    q_orig = np.concatenate(
        [
            [np.cos(q[0]), np.sin(q[0])],
            q[1:3],
            [np.cos(q[3]), np.sin(q[3])],
            [q[4]],
            [np.cos(q[5]), np.sin(q[5])],
        ]
    )
    tau_orig = pin.rnea(original, original.createData(), q_orig, v, a)
    tau = kinova.inverse_dynamics(q, v, a) - kinova.friction(v)
    np.testing.assert_allclose(tau, tau_orig, rtol=1e-11, atol=1e-11)


def test_registry_status_and_check_model_on_every_available_arm() -> None:
    available = [n for n in ROBOTS if robot_status(n) == "available"]
    assert {"ur5", "panda", "kinova"} <= set(available)
    for name in available:
        assert check_model(example_robot_urdf(ROBOTS[name].urdf)).passed, name
    assert set(available) == set(ROBOTS)  # so100 too: its link and joint "gripper" (see below)
    with pytest.raises(ParameterError, match="unknown robot"):
        robot_status("iiwa")


def test_a_link_named_like_a_locked_joint_is_renamed_so_pinocchio_can_lock_it() -> None:
    """SO-100's link and joint "gripper": Pinocchio's buildReducedModel cannot tell their frames
    apart (its issue #2313); the link becomes "gripper_link", the joint keeps its name."""
    so100 = load_arm("so100")
    frames = {f.name: f.type for f in so100.model.frames}
    assert frames["gripper_link"] == pin.FrameType.BODY and "gripper" in frames
    assert so100.joint_names == ("shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll")
    # the jaw's inertia was merged: the same total mass as the file's links
    text = Path(example_robot_urdf(ROBOTS["so100"].urdf)).read_text()
    full = pin.buildModelFromXML(text)
    assert sum(so100.params.masses) == pytest.approx(sum(Y.mass for Y in list(full.inertias)[1:]), rel=1e-12)
    # "gripper_link" is the file's link "gripper": the same place at the same configuration
    data, full_data = so100.model.createData(), full.createData()
    q = np.array([0.3, 1.2, -1.0, -0.4, 0.7])
    pin.framesForwardKinematics(so100.model, data, q)
    pin.framesForwardKinematics(full, full_data, np.append(q, 0.0))
    link = [i for i, f in enumerate(full.frames) if f.name == "gripper" and f.type == pin.FrameType.BODY]
    placement = data.oMf[so100.model.getFrameId("gripper_link")]
    np.testing.assert_allclose(placement.homogeneous, full_data.oMf[link[0]].homogeneous, atol=1e-12)
    assert with_payload(so100, 0.2, "gripper_link").params.payload == (("gripper_link", 0.2),)
    # what the rename works around: this Pinocchio still refuses the file as it is (when it no
    # longer does, the rename can go)
    with pytest.raises(ValueError, match="Several frames match"):
        pin.buildReducedModel(full, [full.getJointId("gripper")], pin.neutral(full))


def test_an_arm_that_moves_no_mass_is_refused_at_load(tmp_path: Path) -> None:
    """Links without <inertial>: M(q) = 0, and every simulation step would be NaN."""
    joint = '<joint name="j{0}" type="revolute"><parent link="l{1}"/><child link="l{0}"/><axis xyz="0 0 1"/>'
    joint += '<origin xyz="0.3 0 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>'
    body = "".join(f'<link name="l{i}"/>' for i in range(3)) + joint.format(1, 0) + joint.format(2, 1)
    urdf = tmp_path / "massless.urdf"
    urdf.write_text(f'<robot name="massless">{body}</robot>')
    with pytest.raises(
        ModelStructureError, match=r"not positive definite: joints \['j1', 'j2'\] move no mass"
    ):
        load_arm(urdf)
    assert load_arm(urdf, armature=0.01).nv == 2  # motor inertia alone can be simulated


def test_names_paths_and_the_thesis_arm() -> None:
    assert isinstance(scara_pin.load_robot(), Robot)
    assert isinstance(scara_pin.load_robot(scara_pin.URDF_PATH), Robot)
    with pytest.raises(URDFNotFoundError, match="no robot named 'iiwa'"):
        load_arm("iiwa")
    with pytest.raises(URDFNotFoundError, match=r"no robot named .ur5x. .*; robots: ur3, ur5, ur10, panda"):
        scara_pin.load_robot("ur5x")  # a misspelt name: the names it could have been
    with pytest.raises(ParameterError, match="thesis arm"):
        with_mass_scale(scara_pin.load_robot(), 1.1)


def test_arm_dynamics_shapes_and_identities(panda: Arm) -> None:
    rng = np.random.default_rng(0)
    q = np.array(panda.params.home) + rng.uniform(-0.2, 0.2, (5, 7))
    v, a = rng.normal(size=(5, 7)), rng.normal(size=(5, 7))
    tau = panda.inverse_dynamics(q, v, a)
    assert tau.shape == (5, 7) and panda.mass_matrix(q).shape == (5, 7, 7)
    np.testing.assert_allclose(panda.forward_dynamics(q, v, tau), a, atol=1e-9)
    np.testing.assert_allclose(
        np.stack([panda.inverse_dynamics(*x) for x in zip(q, v, a, strict=True)]), tau, atol=1e-12
    )
    with pytest.raises(StateError, match=r"\(7,\) or \(B, 7\)"):
        panda.gravity(np.zeros(3))
    assert panda.frame_position(q[0], "panda_hand").shape == (3,)


def test_mass_scale_scales_gravity_and_inertia(panda: Arm) -> None:
    heavy = with_mass_scale(panda, 1.1)
    q = np.array(panda.params.home)
    np.testing.assert_allclose(heavy.gravity(q), 1.1 * panda.gravity(q), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(heavy.mass_matrix(q), 1.1 * panda.mass_matrix(q), rtol=1e-12)
    assert isinstance(heavy.params, ArmParameters) and heavy.params.mass_scale == pytest.approx(1.1)
    assert heavy.params != panda.params  # a different plant: its own parallel group


def test_the_thesis_arm_as_a_generic_arm_gives_the_thesis_run_bit_for_bit() -> None:
    """The thesis Robot is one arm of the generic kind: the same URDF through load_arm (with the
    thesis armature N²J and g0) runs the thesis loop to the same bits."""
    robot = scara_pin.load_robot()
    arm = load_arm(scara_pin.URDF_PATH, armature=robot.params.armature.tolist(), g0=robot.params.g0)
    np.testing.assert_array_equal(arm.friction_coefficients[0], robot.friction_coefficients[0])
    thesis = FuzzyComputedTorque(robot)
    a = simulate(robot, thesis, scenario("thesis"), 2.0)
    b = simulate(arm, FuzzyComputedTorque(arm, gains=thesis.gains), scenario("thesis"), 2.0)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.tau, b.tau)
    assert (
        thesis.batch_dynamics == "closed-form"
        and FuzzyComputedTorque(arm, gains=thesis.gains).batch_dynamics == "pinocchio"
    )


@pytest.mark.parametrize("name", ["ur5", "panda"])
@pytest.mark.parametrize("mass_scale", [1.1, 0.9])
def test_acceptance_fuzzy_ct_tracks_with_link_masses_10_percent_off(name: str, mass_scale: float) -> None:
    """Issue 13 acceptance: steady max |e| <= 1e-3 rad per joint, torques within the URDF limits.

    Gains: FuzzyGains.from_bandwidth(omega=80 rad/s, zeta=1, error_range=0.04 rad, thesis FIS);
    trajectory: q_d = home + 0.2 sin(t) rad on every joint; 10 s at 1 ms, plant at rest at q_d(0).
    """
    nominal = load_arm(name)
    plant = with_mass_scale(nominal, mass_scale)
    gains = FuzzyGains.from_bandwidth(omega=80.0, joints=nominal.nv)
    result = simulate(
        plant, FuzzyComputedTorque(nominal, gains), JointSinusoid.around(nominal.params.home, 0.2, 1.0), 10.0
    )
    steady = np.abs(result.q_d - result.q)[result.t >= 1.0].max(axis=0)
    assert np.all(steady <= 1e-3), steady
    assert np.all(steady > 1e-6)  # the model error is felt: the check is not vacuous
    # recorded efforts are saturated at the limits: strictly below means the limit was never hit
    assert np.all(np.abs(result.tau).max(axis=0) < 0.9 * nominal.effort_limit)


def test_every_controller_runs_an_n_joint_arm(panda: Arm) -> None:
    plant = with_mass_scale(panda, 1.1)
    traj = QuinticTrajectory(
        start=panda.params.home, goal=tuple(np.array(panda.params.home) + 0.3), move_time=1.0
    )
    for ctrl in (make_controller(n, panda) for n in ("fuzzy-ct", "fuzzy-pd", "pid", "ct-pd")):
        assert ctrl.joints == 7
        r = simulate(plant, ctrl, traj, 2.0)
        final = np.abs(r.q[-1] - np.array(traj.goal)).max()
        assert final < 0.02, (ctrl.describe()["kind"], final)
    with pytest.raises(ParameterError, match="thesis arm"):
        make_controller("fuzzy-ct-i", panda)
    with pytest.raises(ParameterError, match="3 joints but the nominal arm has 7"):
        FuzzyComputedTorque(panda, FuzzyGains.from_bandwidth())
    with pytest.raises(ParameterError, match="closed-form"):
        ComputedTorquePD(panda, batch_dynamics="closed-form")
    with pytest.raises(ParameterError, match=r"kp must have shape \(7,\)"):
        PID(kp=(1.0, 1.0, 1.0), ki=0.0, kd=0.0, gravity_nominal=panda)
    assert FuzzyPD(gravity_nominal=panda).gains.joints == 7


def test_a_batch_of_arms_equals_its_single_runs(panda: Arm) -> None:
    plants = [with_mass_scale(panda, s) for s in (0.9, 1.0, 1.1)]
    ctrl = FuzzyComputedTorque(panda, FuzzyGains.from_bandwidth(omega=40.0, joints=7))
    traj = JointSinusoid.around(panda.params.home, 0.1, 2.0)
    batch = simulate_batch(plants, ctrl, traj, 0.5)
    for i, plant in enumerate(plants):
        single = simulate(plant, ctrl, traj, 0.5)
        np.testing.assert_allclose(batch.result(i).q, single.q, rtol=0, atol=1e-12)
    assert batch.metadata[2]["plant"]["mass_scale"] == pytest.approx(1.1)


def test_joint_sinusoid_is_n_joint_and_checked() -> None:
    traj = JointSinusoid(center=(0.0, 1.0), amplitude=(0.1, 0.2), omega=(1.0, 2.0))
    q, v, a = traj(np.linspace(0.0, 1.0, 11))
    assert q.shape == v.shape == a.shape == (11, 2)
    t, h = 0.3, 1e-6
    np.testing.assert_allclose((traj(t + h)[0] - traj(t - h)[0]) / (2 * h), traj(t)[1], atol=1e-8)
    np.testing.assert_allclose((traj(t + h)[1] - traj(t - h)[1]) / (2 * h), traj(t)[2], atol=1e-8)
    with pytest.raises(ParameterError, match="one value per joint"):
        JointSinusoid(center=(0.0, 1.0), amplitude=(0.1,), omega=(1.0, 2.0))
    with pytest.raises(ParameterError, match="one value per joint"):
        QuinticTrajectory(start=(0.0,) * 7, goal=(1.0,) * 6)


def test_arm_circle_by_clik_follows_the_circle_and_is_tracked(panda: Arm) -> None:
    circle = ArmCircle(panda, "panda_hand", radius=0.1, omega=1.0, duration=3.0)
    t = np.linspace(0.0, 3.0, 61)
    q, v, _ = circle(t)
    x = panda.frame_position(q, "panda_hand")
    x0 = x[0]
    expected = x0 + 0.1 * np.stack([np.cos(t) - 1.0, np.sin(t), 0.0 * t], axis=-1)
    assert circle.ik_error < 1e-8
    np.testing.assert_allclose(x, expected, atol=1e-8)
    # q̇_d is the derivative of q_d (central differences between stored samples)
    h = 1e-3
    fd = (circle(t[1:-1] + h)[0] - circle(t[1:-1] - h)[0]) / (2 * h)
    np.testing.assert_allclose(fd, v[1:-1], atol=1e-6)
    with pytest.raises(StateError, match="longer duration"):
        circle(3.5)
    with pytest.raises(ParameterError, match="no frame"):
        ArmCircle(panda, "nope", duration=0.1)
    loop = FuzzyComputedTorque(panda, FuzzyGains.from_bandwidth(omega=80.0, joints=7))
    run = simulate(with_mass_scale(panda, 1.1), loop, circle, 3.0)
    ee = panda.frame_position(run.q, "panda_hand") - panda.frame_position(run.q_d, "panda_hand")
    assert np.linalg.norm(ee, axis=1)[run.t >= 1.0].max() < 5e-4  # [m]


def test_payload_adds_its_weight_through_the_frame_jacobian(panda: Arm) -> None:
    q = np.array(panda.params.home) + 0.1
    loaded = with_payload(panda, 2.0, "panda_hand")
    data = panda.model.createData()
    J = pin.computeFrameJacobian(
        panda.model, data, q, panda.model.getFrameId("panda_hand"), pin.LOCAL_WORLD_ALIGNED
    )
    expected = J[:3].T @ (2.0 * np.array([0.0, 0.0, 9.81]))  # the point mass's weight, mapped to joints
    np.testing.assert_allclose(loaded.gravity(q) - panda.gravity(q), expected, atol=1e-12)
    assert sum(loaded.params.masses) == pytest.approx(sum(panda.params.masses) + 2.0)
    assert loaded.params.payload == (("panda_hand", 2.0),)
    with pytest.raises(ParameterError, match="no frame"):
        with_payload(panda, 1.0, "nope")
    with pytest.raises(ParameterError, match=">= 0 kg"):
        with_payload(panda, -1.0)


def test_the_typed_names_are_the_registry() -> None:
    from typing import get_args

    from scara_pin.thesis.robot import RobotName

    assert set(get_args(RobotName)) == set(ROBOTS)
    assert (
        len(scara_pin.load_robot("panda").visual_model.geometryObjects) > 0
    )  # meshes found via package dirs


_ONE_JOINT = """<?xml version="1.0"?>
<robot name="one">
  <link name="base"><inertial><mass value="1"/>
    <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l1">{inertial}</link>
  <joint name="j1" type="{kind}"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>{limit}{dynamics}
  </joint>
</robot>
"""
_INERTIAL = '<inertial><mass value="1"/><origin xyz="0.1 0 0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'  # noqa: E501
_LIMIT = '<limit lower="-1" upper="1" effort="10" velocity="1"/>'


def _one_joint(tmp_path: Path, **parts: str) -> Path:
    fields = {"inertial": _INERTIAL, "kind": "revolute", "limit": _LIMIT, "dynamics": ""} | parts
    path = tmp_path / "one.urdf"
    path.write_text(_ONE_JOINT.format(**fields))
    return path


def test_arms_that_cannot_be_simulated_are_caught_before_a_run(tmp_path: Path) -> None:
    # a link without <inertial>: M(q) = 0, whose eigenvalue ratio was NaN and passed (max() drops NaN)
    report = check_model(_one_joint(tmp_path, inertial=""))
    assert not report.passed and "mass_matrix_min_eigenvalue" in report.failures
    assert check_model(_one_joint(tmp_path)).passed
    # limits of ±1e308: sampled as if unbounded (numpy's uniform overflowed)
    assert check_model(
        _one_joint(tmp_path, limit=_LIMIT.replace('"-1"', '"-1e308"').replace('"1"', '"1e308"', 1))
    ).passed
    # no <limit> on a continuous joint: effort and speed limits 0, refused with the fix (it "diverged")
    arm = load_arm(_one_joint(tmp_path, kind="continuous", limit=""))
    with pytest.raises(ParameterError, match=r"joint 'j1' has the effort limit 0 .* set them in the URDF"):
        simulate(arm, make_controller("fuzzy-ct", arm), JointSinusoid.around(arm.params.home, 0.1, 1.0), 0.05)
    # negative damping feeds energy into the arm: refused at load
    with pytest.raises(
        ParameterError, match=r"viscous friction .* of joint 'j1' must be a finite number >= 0"
    ):
        load_arm(_one_joint(tmp_path, dynamics='<dynamics damping="-3"/>'))


def test_load_arm_arguments_and_inverted_limits_are_parameter_errors(tmp_path: Path) -> None:
    path = _one_joint(tmp_path)
    cases: list[tuple[dict[str, object], str]] = [
        ({"home": "a"}, "home must be 1 numbers"),
        ({"home": 0.5}, "home must be 1 numbers"),  # was len() of a float
        ({"locked": "j1"}, "locked must map joint names to positions"),  # was {'j': '1'}
        ({"locked": {5: 0.0}}, r"locked must map joint names \(str\)"),  # was Boost's ArgumentError
    ]
    for kwargs, message in cases:
        with pytest.raises(ParameterError, match=message):
            load_arm(path, **kwargs)  # type: ignore[arg-type]
    inverted = _one_joint(tmp_path, limit='<limit lower="1" upper="-1" effort="10" velocity="1"/>')
    with pytest.raises(ParameterError, match="lower limit 1 above its upper limit -1: swap them"):
        load_arm(inverted)  # the message read "home must be 1 positions ..., got None"
