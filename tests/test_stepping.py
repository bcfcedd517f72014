"""The stepping engine: one robot = a batch of one, friction events, metrics windows, threads."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
import threadpoolctl
from numpy.typing import NDArray

from scara_pin import ParameterError, Robot, ScaraParameters, load_robot
from scara_pin.control.controllers import PID, ComputedTorquePD, Controller, FuzzyComputedTorque, FuzzyPD
from scara_pin.core.arrays import TILE_MIN
from scara_pin.core.friction import joint_friction
from scara_pin.model.arm import WORLD, ThreadChoice
from scara_pin.sim.batch import simulate_batch
from scara_pin.sim.metrics import tracking_metrics
from scara_pin.sim.plant import Plant
from scara_pin.sim.reference import simulate_reference
from scara_pin.sim.simulation import simulate
from scara_pin.sim.stepping import INTEGRATORS
from scara_pin.sim.trajectory import ThesisTrajectory

Vec = NDArray[np.float64]


class ConstantEffort(Controller):
    """τ fixed (open loop), to drive the plant with a known effort."""

    def __init__(self, tau: tuple[float, float, float], period: float = 1e-3) -> None:
        self.tau = np.asarray(tau, dtype=np.float64)
        self.period = period

    def compute(self, q, v, q_d, v_d, a_d):  # type: ignore[no-untyped-def]
        tau = np.broadcast_to(self.tau, np.shape(q)).copy()
        return tau, np.zeros_like(tau)

    def describe(self) -> dict[str, object]:
        return {"kind": "constant", "tau": self.tau.tolist()}


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_batch_rows_equal_single_runs(robot: Robot, integrator: str) -> None:
    """Distinct plants, per-row start states, the parallel group path: each row = its own run."""
    p = robot.params
    heavy = load_robot(params=p.with_payload(1.0))
    plants = [robot] * 8 + [heavy, load_robot(params=p.with_mass_error(0.2))]  # 8: one abaInParallel group
    rng = np.random.default_rng(7)
    q0 = ThesisTrajectory()(np.zeros(1))[0][0] + rng.uniform(-0.01, 0.01, (10, 3))
    ctrl = FuzzyComputedTorque(robot, batch_dynamics="pinocchio")
    batch = simulate_batch(plants, ctrl, ThesisTrajectory(), 1.6, q0=q0, integrator=integrator)  # type: ignore[arg-type]
    assert batch.q is not None and batch.v is not None
    assert batch.metadata[0]["engine"]["friction_events"] > 0
    for i in (0, 5, 8, 9):
        one = simulate(plants[i], ctrl, ThesisTrajectory(), 1.6, q0=q0[i], integrator=integrator)  # type: ignore[arg-type]
        np.testing.assert_allclose(batch.q[i], one.q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(batch.v[i], one.v, rtol=0, atol=1e-12)
        expected = [j.max_abs_position_error for j in tracking_metrics(one).joints]
        np.testing.assert_allclose(batch.metrics.max_abs_position_error[i], expected, rtol=0, atol=1e-12)


def test_a_large_batch_equals_single_runs(robot: Robot) -> None:
    """From TILE_MIN robots the desired motion comes as (B, n) rows, the errors are taken per
    sample, and gains and friction coefficients are (B, n) copies: each row is still its run."""
    heavy = load_robot(params=robot.params.with_payload(1.0))
    plants = [heavy] + [robot] * (TILE_MIN - 1)  # row 0 draws the noise stream of simulate's seed
    traj = ThesisTrajectory()
    for ctrl in (FuzzyComputedTorque(robot), PID(gravity_nominal=robot)):
        noisy = simulate_batch(plants, ctrl, traj, 0.6, noise_std=1e-5, seed=2)
        one = simulate(heavy, ctrl, traj, 0.6, noise_std=1e-5, seed=2)
        assert noisy.q is not None and noisy.tau is not None
        np.testing.assert_allclose(noisy.q[0], one.q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(noisy.tau[0], one.tau, rtol=0, atol=1e-9)
        expected = [j.max_abs_position_error for j in tracking_metrics(one).joints]
        np.testing.assert_allclose(noisy.metrics.max_abs_position_error[0], expected, rtol=0, atol=1e-12)
        clean = simulate_batch(plants, ctrl, traj, 0.6, record="metrics")
        alone = [j.max_abs_position_error for j in tracking_metrics(simulate(robot, ctrl, traj, 0.6)).joints]
        np.testing.assert_allclose(
            clean.metrics.max_abs_position_error[1:], np.tile(alone, (TILE_MIN - 1, 1)), rtol=0, atol=1e-12
        )


@pytest.mark.parametrize(
    "make",
    [
        lambda r: FuzzyComputedTorque(r),
        lambda r: ComputedTorquePD(r),
        lambda r: FuzzyPD(gravity_nominal=r),
        lambda r: PID(gravity_nominal=r),
    ],
)
def test_batch_rows_equal_single_runs_every_controller(robot: Robot, make) -> None:  # type: ignore[no-untyped-def]
    """Batched controllers (closed-form model for B > 1, Pinocchio for one robot) agree to 1e-12."""
    batch = simulate_batch(robot, make(robot), ThesisTrajectory(), 1.6, batch=3, noise_std=1e-5, seed=3)
    one = simulate(robot, make(robot), ThesisTrajectory(), 1.6, noise_std=1e-5, seed=3)
    assert batch.q is not None
    np.testing.assert_allclose(batch.q[0], one.q, rtol=0, atol=1e-12)
    assert not np.allclose(batch.q[1], batch.q[0], atol=1e-9)  # each robot has its own noise stream


def test_noise_stream_of_a_row_does_not_depend_on_the_batch_size(robot: Robot) -> None:
    args = (robot, PID(gravity_nominal=robot), ThesisTrajectory(), 0.5)
    small = simulate_batch(*args, batch=2, noise_std=1e-4, seed=11)
    large = simulate_batch(*args, batch=5, noise_std=1e-4, seed=11)
    assert small.q is not None and large.q is not None
    np.testing.assert_array_equal(small.q, large.q[:2])


def test_a_joint_below_breakaway_stays_exactly_at_rest(robot: Robot) -> None:
    """Set-valued dry friction: |τ_1| < F_c holds joint 1 at rest (q̇ = 0 exactly, not chattering)."""
    fc = robot.friction_coefficients[1]
    g3 = robot.gravity(np.zeros(3))[2]
    ctrl = ConstantEffort((0.9 * fc[0], 0.0, g3))  # joint 3 held up by exactly its weight
    r = simulate(robot, ctrl, ThesisTrajectory(), 0.5, q0=np.zeros(3))
    assert np.all(r.v == 0.0) and np.all(r.q == 0.0)


def test_breakaway_and_slip_match_the_analytic_solution(robot: Robot) -> None:
    """Joint 3 (decoupled, constant inertia m3 + N3²J3): from rest under a constant push above
    its weight plus F_c, v(t) = (τ - m3 g0 - F_c)/F_v · (1 - exp(-F_v t / m)), q(t) its integral."""
    p = robot.params
    Fv, Fc = robot.friction_coefficients[0][2], robot.friction_coefficients[1][2]
    m = p.m3 + p.armature[2]
    w = p.m3 * p.g0
    push = w + Fc + 2.0
    ctrl = ConstantEffort((0.0, 0.0, push))
    c, k = (push - w - Fc) / Fv, Fv / m
    for integrator, rtol in (
        ("rk4", 1e-10),
        ("midpoint", 1e-5),
        ("const-accel", 2e-3),
    ):  # order 1, k dt ≈ 1.6e-3
        r = simulate(robot, ctrl, ThesisTrajectory(), 0.2, q0=np.zeros(3), integrator=integrator)  # type: ignore[arg-type]
        t = r.t
        v, q = c * (1 - np.exp(-k * t)), c * (t - (1 - np.exp(-k * t)) / k)
        np.testing.assert_allclose(r.v[:, 2], v, rtol=0, atol=rtol * v.max())
        np.testing.assert_allclose(r.q[:, 2], q, rtol=0, atol=rtol * q.max())
        assert np.all(r.v[:, :2] == 0.0)  # joints 1-2 are not pushed: they stay stuck


def test_reversal_sticks_then_slips_again(robot: Robot) -> None:
    """A decelerating joint stops at q̇ = 0 (located, not stepped over) and sticks while the
    effort is below F_c: the recorded velocity is exactly 0 there."""
    Fc = robot.friction_coefficients[1][0]
    ctrl = ConstantEffort((-0.5 * Fc, 0.0, robot.gravity(np.zeros(3))[2]))
    r = simulate(robot, ctrl, ThesisTrajectory(), 0.3, q0=np.zeros(3), v0=(0.05, 0.0, 0.0))
    moving = r.v[:, 0] > 0
    stop = int(np.argmin(moving))
    assert 0 < stop < len(r.t) - 1 and np.all(r.v[stop:, 0] == 0.0)  # stuck for good after the stop
    assert np.all(np.diff(r.v[:stop, 0]) < 0)  # decelerating until then, never negative


def test_empty_steady_window_is_nan_and_says_so(robot: Robot) -> None:
    """A 0.3 s run has no sample at t >= 1 s: the steady metrics are NaN, never 0."""
    r = simulate(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 0.3)
    m = tracking_metrics(r)
    assert m.steady_samples == 0
    assert all(math.isnan(j.steady_max_abs_position_error) for j in m.joints)
    assert math.isnan(m.steady_max_abs_position_error)
    assert m.steady_window_note is not None and "not 0" in m.steady_window_note
    b = simulate_batch(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 0.3, batch=2, record="metrics")
    assert np.isnan(b.metrics.steady_max_abs_position_error).all() and (b.metrics.steady_samples == 0).all()
    full = tracking_metrics(simulate(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 1.5))
    assert full.steady_samples == 501 and full.steady_window_note is None


def test_thread_choice_follows_the_measured_cost() -> None:
    """The faster thread count wins; a slowdown of the current choice (load) switches it."""
    choice = ThreadChoice(max_threads=2, explore=8)
    assert choice.candidates == [1, 2]
    cost = {1: 1.0, 2: 0.6}  # idle: 2 threads faster per sample
    for _ in range(40):
        n = choice.pick()
        choice.record(n, cost[n] * 1e-6 * 100, 100)
    assert choice.current == 2
    cost = {1: 1.0, 2: 20.0}  # a busy machine: 2 threads wait for each other
    picks = []
    for _ in range(40):
        n = choice.pick()
        picks.append(n)
        choice.record(n, cost[n] * 1e-6 * 100, 100)
    assert choice.current == 1 and picks[-5:].count(1) >= 4


def test_thread_choice_is_not_fooled_by_cold_threads_or_one_slow_call() -> None:
    """2 threads cost 0.6 per sample in a steady run but 1.6 on the first call after 1-thread
    calls (its threads asleep): measured in bursts, 2 threads win and keep winning; one slow
    call (a preemption) does not switch the choice."""
    choice = ThreadChoice(max_threads=2, explore=32)
    previous = 0
    picks = []
    for k in range(400):
        n = choice.pick()
        picks.append(n)
        cost = 1.0 if n == 1 else (0.6 if previous == 2 else 1.6)
        if k == 200:
            cost = 50.0  # one preempted call
        choice.record(n, cost * 1e-6 * 100, 100)
        previous = n
    assert choice.current == 2
    assert picks[8:].count(2) / len(picks[8:]) > 0.85  # 1 thread only in its probes
    assert all(p == 2 for p in picks[201:220])


def test_thread_choice_measures_a_losing_count_rarely() -> None:
    """Beside a busy process 2 threads cost 20x: after the warm-up they get under 0.5 % of the
    calls (bursts stop at their first counted call, and come less and less often)."""
    choice = ThreadChoice(max_threads=2, explore=256)
    picks = []
    for _ in range(20_000):
        n = choice.pick()
        picks.append(n)
        choice.record(n, (1.0 if n == 1 else 20.0) * 1e-4, 100)
    assert choice.current == 1
    assert picks[8:].count(2) < 0.005 * 20_000


def test_plant_groups_identical_robots(robot: Robot) -> None:
    other = load_robot(params=ScaraParameters(m1=5.0))
    plant = Plant([robot] * 9 + [other])
    rng = np.random.default_rng(2)
    q, v, tau = rng.normal(size=(3, 10, 3))
    a = plant.aba(q, v, tau)
    for i, r in enumerate([robot] * 9 + [other]):  # bit-identical to one plain ABA call per robot
        np.testing.assert_array_equal(a[i], pin.aba(r.model, r.data, q[i], v[i], tau[i], WORLD))


def test_plant_friction_split_is_the_friction_law(robot: Robot) -> None:
    """The plant's τ - F_c s - F_v q̇ is τ - joint_friction(q̇, F_v, F_c, s)."""
    plant = Plant([robot] * 4)
    rng = np.random.default_rng(4)
    tau, v = rng.normal(size=(2, 4, 3))
    s = rng.choice([-1.0, 0.0, 1.0], size=(4, 3))
    split = plant.dry_adjusted(tau, s) - plant.viscous * v
    law = tau - joint_friction(v, *robot.friction_coefficients, s)
    np.testing.assert_allclose(split, law, rtol=1e-15, atol=1e-15)


def test_joints_without_dry_friction_never_stick_and_have_no_events() -> None:
    """F_c = 0: the friction F_v q̇ is smooth, so neither the start at rest nor a reversal is a
    stick-slip event (the engine counted one in 2 s, the reference two), and the motion is the
    reference's. With dry friction the same run has events (test_batch_rows_equal_single_runs)."""
    smooth = load_robot(params=ScaraParameters(coulomb_friction=(0.0, 0.0, 0.0)))
    plant = Plant([smooth])
    stuck, direction = plant.friction_modes(np.zeros((1, 3)))
    assert not stuck.any() and not direction.any()
    ctrl = FuzzyComputedTorque(smooth)
    run = simulate(smooth, ctrl, ThesisTrajectory(), 2.0)
    ref = simulate_reference(smooth, ctrl, ThesisTrajectory(), 2.0)
    assert run.metadata["engine"]["friction_events"] == 0
    assert ref.metadata["engine"]["friction_events"] == 0
    ours, theirs = ([j.max_abs_position_error for j in tracking_metrics(r).joints] for r in (run, ref))
    np.testing.assert_allclose(ours, theirs, rtol=2e-3)


def test_end_stop_holds_a_joint_pushed_into_it_and_releases_it(robot: Robot) -> None:
    """Joint 3 pushed up hits its upper stop (0.3 m): it stops there (q̇ = 0) and stays while
    pushed; without stops it would pass through."""
    _, hi = robot.position_limits
    w = robot.gravity(np.zeros(3))[2]
    up = ConstantEffort((0.0, 0.0, w + 50.0))
    r = simulate(robot, up, ThesisTrajectory(), 0.6, q0=(0.0, 0.0, 0.25))
    hit = int(np.argmax(r.q[:, 2] >= hi[2]))
    assert hit > 0 and np.all(r.q[hit:, 2] == hi[2]) and np.all(r.v[hit:, 2] == 0.0)
    assert np.all(r.q[:, 2] <= hi[2]) and r.metadata["engine"]["end_stop_contacts"] == [0, 0, 1]
    free = simulate(robot, up, ThesisTrajectory(), 0.6, q0=(0.0, 0.0, 0.25), end_stops=False)
    assert free.q[-1, 2] > hi[2] + 0.1
    down = ConstantEffort((0.0, 0.0, w - 50.0))  # pulled away from the stop: it leaves at once
    back = simulate(robot, down, ThesisTrajectory(), 0.1, q0=(0.0, 0.0, hi[2]))
    assert back.q[-1, 2] < hi[2] - 0.01


def test_overload_rests_on_the_lower_stop_instead_of_diverging(robot: Robot) -> None:
    """A 100 kg payload (990 N against a 400 N limit) drops joint 3 onto its lower stop."""
    p = robot.params
    plant = load_robot(params=p.with_payload(100.0))
    r = simulate(plant, FuzzyComputedTorque(robot), ThesisTrajectory(), 1.0)
    lo, _ = plant.position_limits
    assert r.q[-1, 2] == lo[2] and r.v[-1, 2] == 0.0
    assert r.metadata["engine"]["end_stop_contacts"][2] >= 1
    assert np.all(np.isfinite(r.q)) and np.abs(r.v).max() < 3.0  # no runaway, no divergence


def test_start_outside_the_stroke_is_refused(robot: Robot) -> None:
    with pytest.raises(ParameterError, match="outside its limits"):
        simulate(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 0.1, q0=(0.0, 0.0, 0.5))


def test_batch_steps_make_no_blas_dot_call(robot: Robot, monkeypatch: pytest.MonkeyPatch) -> None:
    """A batch runs no np.dot / np.vdot per step: OpenBLAS threads large dot products, and its
    spinning threads then slow Pinocchio's OpenMP threads (measured 1.7x on a Panda batch)."""

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("a BLAS dot product in the batch engine")

    monkeypatch.setattr(np, "dot", refuse)
    monkeypatch.setattr(np, "vdot", refuse)
    b = simulate_batch(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 0.05, batch=9, record="metrics")
    assert np.isfinite(b.metrics.max_abs_position_error).all()


def test_blas_is_single_threaded_during_a_batch_and_restored_after(robot: Robot) -> None:
    """Pinocchio's OpenMP threads own the cores during a batch; BLAS gets them back after."""

    def blas_threads() -> list[int]:
        return [int(i["num_threads"]) for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]

    seen: list[list[int]] = []

    class Recording(FuzzyComputedTorque):
        def compute(self, q: Vec, v: Vec, q_d: Vec, v_d: Vec, a_d: Vec) -> tuple[Vec, Vec]:
            if not seen:
                seen.append(blas_threads())
            return super().compute(q, v, q_d, v_d, a_d)

    before = blas_threads()
    simulate_batch(robot, Recording(robot), ThesisTrajectory(), 0.01, batch=9, record="metrics")
    assert seen and seen[0] and all(n == 1 for n in seen[0])
    assert blas_threads() == before
