from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from scara_pin import ParameterError, Robot
from scara_pin.control.controllers import (
    PID,
    ComputedTorquePD,
    FuzzyComputedTorque,
    FuzzyGains,
    FuzzyPD,
)
from scara_pin.control.factory import make_controller
from scara_pin.fuzzy.tsk import thesis_fis


def test_small_signal_gains_match_the_bandwidth() -> None:
    """Along each input axis the thesis FIS is linear near 0: u = ω² e, u = 2ζω ė."""
    g = FuzzyGains.from_bandwidth(
        omega=(20.0, 30.0, 40.0), zeta=(1.0, 0.7, 0.5), error_range=(0.04, 0.04, 0.01)
    )
    fis = thesis_fis()
    e = np.array([1e-4, -2e-4, 3e-5])
    u_e = g.output * fis.evaluate(g.error * e, 0.0 * e)
    np.testing.assert_allclose(u_e, np.array([400.0, 900.0, 1600.0]) * e, rtol=1e-9)
    de = np.array([-1e-3, 2e-3, 1e-4])
    u_de = g.output * fis.evaluate(0.0 * de, g.rate * de)
    np.testing.assert_allclose(
        u_de, 2 * np.array([1.0, 0.7, 0.5]) * np.array([20.0, 30.0, 40.0]) * de, rtol=1e-9
    )


def test_fuzzy_computed_torque_is_inverse_dynamics_at_zero_error(robot: Robot) -> None:
    ctrl = FuzzyComputedTorque(robot)
    q, v, a = np.array([0.3, -0.4, 0.05]), np.array([0.2, 0.1, -0.01]), np.array([1.0, -2.0, 0.3])
    tau, u = ctrl(q, v, q, v, a)
    np.testing.assert_array_equal(u, 0.0)
    np.testing.assert_allclose(tau, robot.inverse_dynamics(q, v, a), rtol=0, atol=1e-12)


def test_one_robot_in_python_floats_equals_the_array_path(robot: Robot) -> None:
    """One robot's fuzzy-ct step runs in Python floats; it must give the array path's bits."""
    gains = FuzzyGains.from_bandwidth(omega=(20.0, 30.0, 40.0), error_range=(0.04, 0.04, 0.01))
    rng = np.random.default_rng(7)
    for ctrl in (FuzzyComputedTorque(robot), FuzzyComputedTorque(robot, gains, thesis_fis("product"))):
        for _ in range(500):
            q, v, q_d, v_d, a_d = (rng.normal(size=3) * s for s in (0.5, 1.0, 0.5, 1.0, 2.0))
            v[rng.integers(3)] = 0.0  # friction at rest: sign(0) = 0
            tau, u = ctrl.compute(q, v, q_d, v_d, a_d)
            u_array = ctrl.correction(q_d - q, v_d - v)
            np.testing.assert_array_equal(u, u_array)
            np.testing.assert_array_equal(tau, ctrl.torque(q, v, a_d + u_array))


def test_controllers_accept_batches_and_per_robot_gains(robot: Robot) -> None:
    rng = np.random.default_rng(4)
    q, v = rng.normal(scale=0.1, size=(5, 3)), rng.normal(scale=0.1, size=(5, 3))
    qd, vd, ad = rng.normal(scale=0.1, size=(3, 3))
    base = FuzzyGains.from_bandwidth()
    scale = np.linspace(0.5, 1.5, 5)[:, None]
    gains = FuzzyGains(
        error=base.error * np.ones((5, 1)), rate=base.rate * np.ones((5, 1)), output=base.output * scale
    )
    ctrl = FuzzyComputedTorque(robot, gains=gains)
    tau, u = ctrl(q, v, qd, vd, ad)
    assert tau.shape == u.shape == (5, 3)
    for i in range(5):
        single = FuzzyComputedTorque(robot, gains=FuzzyGains(base.error, base.rate, base.output * scale[i]))
        ti, ui = single(q[i], v[i], qd, vd, ad)
        np.testing.assert_allclose(tau[i], ti, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(u[i], ui, rtol=1e-15, atol=0)
    for c in (FuzzyPD(gravity_nominal=robot), PID(gravity_nominal=robot), ComputedTorquePD(robot)):
        c.reset(5)
        assert c(q, v, qd, vd, ad)[0].shape == (5, 3)


def test_batch_gains_follow_the_batch_size_and_reassigned_gains(robot: Robot) -> None:
    """Batches use full-size (B, n) copies of (n,) gains and friction coefficients (numpy is
    6x slower on an (n,) operand broadcast over (B, n)); the copies follow B and the gains."""
    rng = np.random.default_rng(5)
    ctrl = ComputedTorquePD(robot)
    for B in (4, 2, 4):
        q, v = rng.normal(scale=0.1, size=(2, B, 3))
        qd, vd, ad = rng.normal(scale=0.1, size=(3, 3))
        tau, u = ctrl(q, v, qd, vd, ad)
        assert tau.shape == (B, 3)
        np.testing.assert_array_equal(u, ctrl.kp * (qd - q) + ctrl.kd * (vd - v))
        np.testing.assert_allclose(tau, robot.inverse_dynamics(q, v, ad + u), rtol=1e-12, atol=1e-12)
        ctrl.kp = ctrl.kp * 2.0  # a new gain array: the next call must use it
    pid = PID()
    q, v = rng.normal(scale=0.1, size=(2, 3, 3))
    for kd in (pid.kd, np.zeros(3)):
        pid.kd = kd
        pid.reset(3)
        e = -q
        expected = pid.kp * e + pid.ki * (e * pid.period) + kd * -v
        np.testing.assert_array_equal(pid(q, v, np.zeros(3), np.zeros(3), np.zeros(3))[1], expected)


def test_pid_integrates_the_error() -> None:
    pid = PID(kp=1.0, ki=10.0, kd=0.0, period=0.01)
    pid.reset()
    e = np.array([0.1, 0.0, -0.2])
    for _ in range(3):
        tau, _ = pid(np.zeros(3), np.zeros(3), e, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(tau, e + 10.0 * 3 * 0.01 * e, rtol=1e-14)


def test_gravity_compensation_of_model_free_loops(robot: Robot) -> None:
    q = np.array([0.1, 0.2, 0.05])
    tau, u = FuzzyPD(gravity_nominal=robot)(q, np.zeros(3), q, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(tau - u, robot.gravity(q), rtol=1e-15)
    assert tau[2] == pytest.approx(robot.params.m3 * robot.params.g0)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: FuzzyGains(error=(1.0, 0.0, 1.0), rate=1.0, output=1.0), "> 0"),
        (
            lambda: FuzzyGains(error=1.0, rate=(1.0, np.nan, 1.0), output=1.0),
            r"rate must be finite, got \[1.0, nan",
        ),
        (lambda: FuzzyGains(error=(1.0, 2.0), rate=(1.0, 2.0, 3.0), output=1.0), "one size per joint"),
        (lambda: FuzzyGains(error="a", rate=1.0, output=1.0), "FuzzyGains.error must be numbers"),  # was raw
        (lambda: FuzzyGains(error=1.0, rate={}, output=1.0), "FuzzyGains.rate must be numbers"),  # type: ignore[arg-type]
        (lambda: PID(kp="x"), "kp must be numbers"),
        (lambda: PID(kp=-1.0), ">= 0|> 0"),
        (lambda: PID(period=0.0), "period"),
    ],
)
def test_bad_gains_raise(make: Callable[[], object], message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        make()


def test_make_controller(robot: Robot) -> None:
    kinds = {
        name: make_controller(name, robot).describe()["kind"]
        for name in ("fuzzy-ct", "fuzzy-pd", "pid", "ct-pd")
    }
    assert kinds == {"fuzzy-ct": "fuzzy-ct", "fuzzy-pd": "fuzzy-pd", "pid": "pid", "ct-pd": "ct-pd"}
    with pytest.raises(ParameterError, match="unknown controller"):
        make_controller("lqr", robot)


@pytest.mark.parametrize("make", [FuzzyComputedTorque, ComputedTorquePD])
def test_batched_closed_form_model_equals_pinocchio(robot: Robot, make: type) -> None:
    """Batches evaluate the controller's model with the closed form: same τ as Pinocchio's RNEA."""
    rng = np.random.default_rng(8)
    q, v = rng.normal(scale=0.5, size=(200, 3)), rng.normal(scale=0.5, size=(200, 3))
    qd, vd, ad = q + rng.normal(scale=0.01, size=(200, 3)), v + rng.normal(scale=0.1, size=(200, 3)), v
    fast, _ = make(robot)(q, v, qd, vd, ad)
    pinocchio, _ = make(robot, batch_dynamics="pinocchio")(q, v, qd, vd, ad)
    np.testing.assert_allclose(fast, pinocchio, rtol=0, atol=1e-11)
    single = np.stack([make(robot)(q[i], v[i], qd[i], vd[i], ad[i])[0] for i in range(200)])
    np.testing.assert_allclose(fast, single, rtol=0, atol=1e-11)
    with pytest.raises(ParameterError, match="batch_dynamics"):
        make(robot, batch_dynamics="numba")


def test_calling_a_controller_validates_its_inputs(robot: Robot) -> None:
    from scara_pin import StateError

    ctrl = FuzzyComputedTorque(robot)
    z = np.zeros(3)
    with pytest.raises(StateError, match="q must be finite"):
        ctrl([0.0, np.nan, 0.0], z, z, z, z)
    with pytest.raises(StateError, match="same shape"):
        ctrl(np.zeros((2, 3)), z, z, z, z)
    with pytest.raises(StateError, match="q_d has 5 rows for 4 robots"):
        ctrl(np.zeros((4, 3)), np.zeros((4, 3)), np.zeros((5, 3)), z, z)  # was a numpy broadcast error
    # finite inputs far outside the arm's range give an infinite effort: refused, not returned
    for make in (lambda: ctrl, lambda: ComputedTorquePD(robot)):
        with pytest.raises(StateError, match=r"effort is not finite at this state .* q̇ = \[1e\+200"):
            make()(z, [1e200, 0.0, 0.0], z, z, z)
    with pytest.raises(StateError, match=r"\(robot 1\)"):
        ctrl(np.zeros((2, 3)), [[0.0, 0.0, 0.0], [1e200, 0.0, 0.0]], z, z, z)


@pytest.mark.filterwarnings("error::RuntimeWarning")
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [  # each was a numpy overflow warning, then FuzzyGains' "must be finite, got [inf, ...]"
        ({"omega": 1e300}, r"omega \[1e\+300, 1e\+300, 1e\+300\] rad/s, .* give gains beyond float64"),
        ({"zeta": 1e308}, "give a smaller omega or zeta, or a larger error_range"),
        ({"error_range": 1e-320}, "give gains beyond float64"),
        ({"omega": -25.0}, r"from_bandwidth: omega must be > 0 per joint, got \[-25.0"),
        ({"zeta": np.nan}, "from_bandwidth: zeta must be finite"),
    ],
)
def test_from_bandwidth_refuses_values_that_overflow_or_make_no_sense(
    kwargs: dict[str, float], message: str
) -> None:
    with pytest.raises(ParameterError, match=message):
        FuzzyGains.from_bandwidth(**kwargs)  # type: ignore[arg-type]


def test_controllers_refuse_what_is_not_an_arm_or_gains(robot: Robot) -> None:
    # each was a raw AttributeError ('str' object has no attribute 'nv' / 'shape') or TypeError
    with pytest.raises(ParameterError, match=r"nominal must be an Arm, e\.g\. scara_pin\.load_robot\(\)"):
        FuzzyComputedTorque("x")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="nominal must be an Arm"):
        ComputedTorquePD("x")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="gravity_nominal must be an Arm"):
        PID(gravity_nominal="x")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="gravity_nominal must be an Arm"):
        FuzzyPD(gravity_nominal="x")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"the gains must be a FuzzyGains .*, got str"):
        FuzzyComputedTorque(robot, "x")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="period must be a positive number of seconds, got '1'"):
        FuzzyComputedTorque(robot, period="1")  # type: ignore[arg-type]
