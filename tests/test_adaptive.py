"""Integral and adaptive TSK loops: state handling, anti-windup, projection, batches, acceptance."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from scara_pin import ParameterError, Robot, ScaraParameters, StateError, load_robot
from scara_pin.control.adaptive import (
    AdaptiveFuzzyComputedTorque,
    IntegralFuzzyComputedTorque,
    IntegralFuzzyPD,
    default_integral_gains,
)
from scara_pin.control.controllers import Controller, FuzzyComputedTorque
from scara_pin.control.factory import CONTROLLERS, make_controller
from scara_pin.fuzzy.fis_import import parse_fll
from scara_pin.sim.batch import simulate_batch
from scara_pin.sim.simulation import simulate
from scara_pin.sim.stepping import Integrator
from scara_pin.sim.trajectory import ThesisTrajectory

STEADY_BOUND = 1e-4  # acceptance: steady max |e| (t >= 1 s) per joint, payload doubled, masses 20 % off
NOISY_BOUND = 1e-3  # the same with 1e-5 position noise


@pytest.fixture(scope="module")
def off_plant() -> Robot:
    """The acceptance plant: payload doubled (m3 = 1 + 1 kg) and link masses +20 %."""
    return load_robot(params=ScaraParameters().with_payload(1.0).with_mass_error(0.2))


def test_default_integral_gains_place_a_triple_pole() -> None:
    gains, ki = default_integral_gains(20.0)
    fis_slope = 0.0431 / 45  # thesis FIS: PS over a 45-wide triangle
    stiffness = gains.output * fis_slope * gains.error  # ω²
    damping = gains.output * fis_slope * gains.rate  # 2ζω
    np.testing.assert_allclose(stiffness, 3 * 20.0**2, rtol=1e-9)  # slopes by finite differences
    np.testing.assert_allclose(damping, 3 * 20.0, rtol=1e-9)
    assert ki == 20.0**3
    with pytest.raises(ParameterError, match="pole"):
        default_integral_gains(0.0)


@pytest.mark.parametrize("make", [IntegralFuzzyComputedTorque, IntegralFuzzyPD])
def test_integral_state_and_conditional_integration(robot: Robot, make: type) -> None:
    limit = np.array([10.0, 5.0, 20.0])  # small, so that a large error saturates every joint
    ctrl = make(robot, limit) if make is IntegralFuzzyComputedTorque else make(limit)
    q, zero = np.zeros(3), np.zeros(3)
    e = np.array([1e-4, -2e-4, 5e-5])
    ctrl.reset()
    u = [ctrl(q, zero, e, zero, zero)[1] for _ in range(4)]
    fuzzy = u[0]  # the first sample: integral still 0
    np.testing.assert_allclose(u[3] - fuzzy, ctrl.integral.ki * 3 * ctrl.period * e, rtol=1e-12)
    big = np.array([0.05, -0.05, 0.02])
    ctrl.reset(2)
    for _ in range(5):  # saturated where e pushes τ further out: that joint must not wind up
        tau, _ = ctrl(np.zeros((2, 3)), np.zeros((2, 3)), big, zero, zero)
    assert np.all(np.abs(tau) >= limit)
    winding = np.sign(tau) == np.sign(big)  # CT: joint 2's τ follows joint 1's coupling, not e_2
    assert winding[:, [0, 2]].all()
    np.testing.assert_array_equal(ctrl.integral.state, np.where(winding, 0.0, 5 * ctrl.period * big))
    frozen = np.array(ctrl.integral.state)
    ctrl(np.zeros((2, 3)), np.zeros((2, 3)), e, zero, zero)  # back inside the limits: integrates
    np.testing.assert_allclose(
        np.array(ctrl.integral.state) - frozen, np.tile(e * ctrl.period, (2, 1)), rtol=1e-9
    )
    with pytest.raises(StateError, match=r"call reset\(None\)"):
        ctrl(q, zero, e, zero, zero)  # a batch state met a single robot
    ctrl.reset()
    ctrl(q, zero, e, zero, zero)
    np.testing.assert_allclose(np.array(ctrl.integral.state), e * ctrl.period, rtol=1e-15)
    assert json.dumps(ctrl.describe())


def test_adaptive_basis_is_a_partition_that_reproduces_affine_errors(robot: Robot) -> None:
    ctrl = AdaptiveFuzzyComputedTorque(robot, robot.effort_limit, terms=4)
    rng = np.random.default_rng(5)
    a, v = rng.uniform(-12.0, 12.0, (50, 3)), rng.uniform(-3.5, 3.5, (50, 3))  # also beyond ±1
    xi = ctrl.basis(a, v)
    assert xi.shape == (50, 3, 16) and np.all(xi >= 0)
    np.testing.assert_allclose(xi.sum(axis=-1), 1.0, rtol=0, atol=1e-15)
    # θ at the rule centres of an affine function reproduces it exactly inside the scales
    centres = np.linspace(-1.0, 1.0, 4)
    ca, cv = np.meshgrid(centres, centres, indexing="ij")
    theta = (2.0 + 0.7 * ca - 1.3 * cv).ravel()
    za, zv = np.clip(a / ctrl.a_scale, -1, 1), np.clip(v / ctrl.v_scale, -1, 1)
    np.testing.assert_allclose(xi @ theta, 2.0 + 0.7 * za - 1.3 * zv, rtol=0, atol=1e-13)


def test_adaptation_law_projection_and_leakage(robot: Robot) -> None:
    bound = np.array([0.5, 0.2, 1.0])
    ctrl = AdaptiveFuzzyComputedTorque(robot, robot.effort_limit, bound=bound, leakage=0.0)
    q, zero = np.zeros(3), np.zeros(3)
    e = np.array([1e-3, -1e-3, 2e-3])
    ctrl.reset()
    ctrl(q, zero, e, zero, zero)
    xi = ctrl.basis(zero, zero)
    s = ctrl.omega * e
    np.testing.assert_allclose(ctrl.parameters, ctrl.period * ctrl.adaptation_rate[:, None] * xi * s[:, None])
    for _ in range(3000):  # a persistent error: θ grows until the projection holds it
        ctrl(q, zero, e, zero, zero)
    lo, hi = ctrl.parameter_range
    assert np.all(hi <= bound[:, None]) and np.all(lo >= -bound[:, None])
    np.testing.assert_allclose(np.abs(ctrl.parameters).max(axis=1), bound)
    leaky = AdaptiveFuzzyComputedTorque(robot, robot.effort_limit, leakage=2.0)
    leaky.reset()
    leaky(q, zero, e, zero, zero)
    first = leaky.parameters
    for _ in range(500):  # s = 0 now: σ-modification decays θ by (1 - T σ) per sample
        leaky(q, zero, q, zero, zero)
    np.testing.assert_allclose(leaky.parameters, first * (1 - 2.0 * leaky.period) ** 500, rtol=1e-12)
    with pytest.raises(ParameterError, match="leakage"):
        AdaptiveFuzzyComputedTorque(robot, robot.effort_limit, leakage=1e3)
    with pytest.raises(StateError, match="reset"):
        leaky(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)), zero, zero)
    with pytest.raises(ParameterError, match="terms"):
        AdaptiveFuzzyComputedTorque(robot, robot.effort_limit, terms=1)
    with pytest.raises(ParameterError, match="effort_limit"):
        AdaptiveFuzzyComputedTorque(robot, (1.0, 0.0, 1.0))


def test_make_controller_knows_the_new_names(robot: Robot) -> None:
    kinds = {make_controller(name, robot).describe()["kind"] for name in CONTROLLERS}
    assert {"fuzzy-ct-i", "fuzzy-pd-i", "fuzzy-ct-adaptive"} <= kinds
    fis = parse_fll(make_controller("fuzzy-ct", robot).describe()["fis"]["fll"])
    ctrl = make_controller("fuzzy-ct-adaptive", robot, fis=fis)
    assert isinstance(ctrl, FuzzyComputedTorque) and ctrl.fis is fis
    with pytest.raises(ParameterError, match="no fuzzy system"):
        make_controller("pid", robot, fis=fis)


class SensorNoise(Controller):
    """Adds ``noise[k]`` to the measured q at sample k: (N, B, 3) for a batch, (N, 3) for one."""

    def __init__(self, inner: Controller, noise: NDArray[np.float64]) -> None:
        self.inner, self.noise, self.k = inner, noise, 0
        self.period = inner.period

    def reset(self, batch: int | None = None) -> None:
        self.inner.reset(batch)
        self.k = 0

    def compute(
        self, q: NDArray[np.float64], v: NDArray[np.float64], q_d: Any, v_d: Any, a_d: Any
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        self.k += 1
        return self.inner.compute(q + self.noise[self.k - 1], v, q_d, v_d, a_d)

    def describe(self) -> dict[str, Any]:
        return self.inner.describe()


@pytest.mark.parametrize("name", ["fuzzy-ct-i", "fuzzy-pd-i", "fuzzy-ct-adaptive"])
def test_batched_loops_equal_their_single_robot_runs(robot: Robot, off_plant: Robot, name: str) -> None:
    """simulate_batch rows = simulate to 1e-12, state per robot (two different plants, noisy q)."""
    plants, trajectory = [robot, off_plant], ThesisTrajectory()
    noise = np.random.default_rng(3).normal(0.0, 1e-5, (2001, 2, 3))  # one draw per sample and robot
    batch = simulate_batch(plants, SensorNoise(make_controller(name, robot), noise), trajectory, 2.0)
    assert batch.q is not None and batch.tau is not None
    for i, plant in enumerate(plants):
        single = simulate(plant, SensorNoise(make_controller(name, robot), noise[:, i]), trajectory, 2.0)
        np.testing.assert_allclose(batch.q[i], single.q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(batch.tau[i], single.tau, rtol=0, atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["euler", "rk4"])
@pytest.mark.parametrize("name", ["fuzzy-ct-i", "fuzzy-ct-adaptive"])
def test_acceptance_payload_doubled_masses_off(
    robot: Robot, off_plant: Robot, name: str, integrator: Integrator
) -> None:
    """Steady max |e| ≤ 1e-4 per joint, no saturation, parameters inside their box; noisy ≤ 1e-3."""
    for noise, bound in ((None, STEADY_BOUND), (1e-5, NOISY_BOUND)):
        ctrl = make_controller(name, robot)
        run = simulate(off_plant, ctrl, ThesisTrajectory(), 10.0, noise_std=noise, integrator=integrator)
        steady = np.abs(run.q_d - run.q)[run.t >= 1.0].max(axis=0)
        assert np.all(steady <= bound), (name, integrator, noise, steady)
        assert np.all(np.abs(run.tau).max(axis=0) < off_plant.effort_limit)
        if isinstance(ctrl, AdaptiveFuzzyComputedTorque):
            lo, hi = ctrl.parameter_range
            assert np.all(np.maximum(-lo, hi).max(axis=-1) <= ctrl.bound)  # the projection held
            assert np.abs(hi).max() > 1.0  # it did adapt (the payload weight alone is 9.8 N)
    hand_set = simulate(
        off_plant, make_controller("fuzzy-ct", robot), ThesisTrajectory(), 10.0, integrator=integrator
    )
    assert np.abs(hand_set.q_d - hand_set.q)[hand_set.t >= 1.0, 2].max() > 10 * STEADY_BOUND


@pytest.mark.parametrize("name", ["fuzzy-ct-i", "fuzzy-pd-i", "fuzzy-ct-adaptive"])
def test_one_robot_as_3_or_1x3_gives_the_same_law(robot: Robot, name: str) -> None:
    rng = np.random.default_rng(9)
    flat, row = make_controller(name, robot), make_controller(name, robot)
    flat.reset()
    row.reset(1)
    for _ in range(20):
        q, v, qd, vd, ad = rng.normal(scale=0.05, size=(5, 3))
        tau, u = flat(q, v, qd, vd, ad)
        tau_row, u_row = row(q[None], v[None], qd, vd, ad)
        assert tau.shape == (3,) and tau_row.shape == (1, 3)
        np.testing.assert_allclose(tau_row[0], tau, rtol=1e-13, atol=1e-12)  # closed form vs RNEA
        np.testing.assert_allclose(u_row[0], u, rtol=1e-13, atol=1e-13)
