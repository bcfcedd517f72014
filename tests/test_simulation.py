from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import ArrayLike, NDArray

from scara_pin import ParameterError, Robot, ScaraParameters, load_arm, load_robot
from scara_pin.control.controllers import PID, Controller, FuzzyComputedTorque, FuzzyGains
from scara_pin.control.factory import make_controller
from scara_pin.core.exceptions import SimulationDivergedError
from scara_pin.report.plotting import plot_tracking
from scara_pin.report.tables import comparison_table, joint_units
from scara_pin.sim.batch import simulate_batch
from scara_pin.sim.metrics import REFERENCE_ERRORS, MetricAccumulator, tracking_metrics
from scara_pin.sim.reference import simulate_reference
from scara_pin.sim.result import SimulationResult
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import JointSinusoid, ThesisTrajectory, Trajectory

THESIS_BOUND = 0.012  # thesis ch. 4: max tracking error of its TSK controller


def test_thesis_reproduction_nominal(thesis_result: SimulationResult, robot: Robot) -> None:
    """Acceptance: every joint ≤ 0.012 over the run, ≤ 1e-3 for t ≥ 1 s, torques never saturated."""
    m = tracking_metrics(thesis_result)
    assert thesis_result.t[-1] == pytest.approx(10.0) and len(thesis_result.t) == 10_001
    for j in m.joints:
        assert j.max_abs_position_error <= THESIS_BOUND, j
        assert j.steady_max_abs_position_error <= 1e-3, j
        assert j.max_abs_torque < j.effort_limit, j  # strictly: the limit was never reached
    assert m.max_abs_position_error < 0.75 * THESIS_BOUND  # beats the thesis by a clear margin


@pytest.mark.parametrize("mass_error", [0.2, -0.2])
def test_thesis_reproduction_with_model_mismatch(robot: Robot, mass_error: float) -> None:
    """Acceptance: plant payload m3 doubled and link masses 20 % off, controller model nominal."""
    p = robot.params
    plant = load_robot(params=p.with_payload(p.m3).with_mass_error(mass_error))
    r = simulate(plant, FuzzyComputedTorque(robot), ThesisTrajectory(), 10.0)
    m = tracking_metrics(r)
    assert m.steady_max_abs_position_error <= THESIS_BOUND, m
    assert m.within_effort_limits


def test_model_based_loop_beats_model_free_ones(robot: Robot, thesis_result: SimulationResult) -> None:
    runs = [tracking_metrics(thesis_result)] + [
        tracking_metrics(simulate(robot, make_controller(name, robot), ThesisTrajectory(), 10.0))
        for name in ("fuzzy-pd", "pid")
    ]
    assert [m.controller for m in runs] == ["fuzzy-ct", "fuzzy-pd", "pid"]
    steady = [m.steady_max_abs_position_error for m in runs]
    assert steady[0] < 0.5 * min(steady[1:])
    table = comparison_table(runs, joint_units(robot))
    for name in [*REFERENCE_ERRORS, "fuzzy-pd", "pid"]:
        assert name in table


def test_zero_order_hold_and_saturation(robot: Robot) -> None:
    weak = load_robot(params=ScaraParameters(effort_limit=(5.0, 5.0, 400.0)))
    r = simulate(weak, FuzzyComputedTorque(robot, period=4e-3), ThesisTrajectory(), 0.2)
    np.testing.assert_allclose(np.diff(r.t), 4e-3)  # recorded at the control samples, 4 substeps each
    assert len(r.t) == 51
    assert np.abs(r.tau[:, :2]).max() == 5.0  # saturated at the plant's limit
    assert r.metadata["controller"]["period"] == 4e-3
    # four substeps of the held effort per period: the same as one 4 ms step, to integration
    # accuracy (rk4, so that the comparison is about the hold, not the scheme's error)
    ctrl = FuzzyComputedTorque(robot, period=4e-3)
    fine = simulate(weak, ctrl, ThesisTrajectory(), 0.2, dt=1e-3, integrator="rk4")
    coarse = simulate(weak, ctrl, ThesisTrajectory(), 0.2, dt=4e-3, integrator="rk4")
    np.testing.assert_allclose(coarse.q, fine.q, rtol=0, atol=1e-6)


def test_noise_is_seeded(robot: Robot) -> None:
    args = (robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 0.5)
    a = simulate(*args, noise_std=1e-4, seed=1)
    b = simulate(*args, noise_std=1e-4, seed=1)
    c = simulate(*args, noise_std=1e-4, seed=2)
    assert a == b
    assert not np.array_equal(a.q, c.q)
    clean = simulate(*args)
    assert 0 < np.abs(a.q - clean.q).max() < 1e-3


@pytest.fixture(scope="module")
def strong_plant() -> Robot:
    """Effort limits so large that saturation cannot tame an unstable loop."""
    return load_robot(params=ScaraParameters(effort_limit=(1e12, 1e12, 1e12)))


def test_divergence_raises_instead_of_nan(strong_plant: Robot) -> None:
    wild = PID(kp=1e7, ki=0.0, kd=0.0)  # ω·dt > 2: semi-implicit Euler is unstable
    with pytest.raises(SimulationDivergedError, match="diverged at t ="):
        simulate(strong_plant, wild, ThesisTrajectory(), 1.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"duration": -1.0}, "duration"),
        ({"dt": 0.0}, "dt"),
        ({"duration": 1.0005}, "multiple of the controller period"),
        ({"noise_std": [-1.0, 0.0, 0.0]}, "noise_std"),
        ({"integrator": "leapfrog"}, "integrator"),
    ],
)
def test_bad_arguments(robot: Robot, kwargs: dict[str, object], match: str) -> None:
    args: dict[str, object] = {"duration": 1.0} | kwargs
    with pytest.raises(ParameterError, match=match):
        simulate(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), **args)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="whole multiple of dt"):
        simulate(robot, FuzzyComputedTorque(robot, period=1.5e-3), ThesisTrajectory(), 1.0)


@dataclass(frozen=True)
class _Gap(Trajectory):
    """The thesis motion with a hole: NaN desired velocities from t = 0.2 s (a user's bug)."""

    name: str = "gap"

    def __call__(self, t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        q, v, a = ThesisTrajectory()(t)
        return q, np.where(np.asarray(t)[:, None] >= 0.2, np.nan, v), a


def test_a_trajectory_for_another_arm_or_with_nan_is_refused(robot: Robot) -> None:
    seven = JointSinusoid.around(np.zeros(7), 0.2, 1.0)
    ctrl = FuzzyComputedTorque(robot)
    for run in (
        lambda traj: simulate(robot, ctrl, traj, 0.5),
        lambda traj: simulate_batch(robot, ctrl, traj, 0.5, batch=4),
        lambda traj: simulate_reference(robot, ctrl, traj, 0.5),
    ):
        with pytest.raises(ParameterError, match=r"shape \(\d+, 7\) at \d+ instants; this arm has 3 joints"):
            run(seven)
        with pytest.raises(ParameterError, match=r"'gap' gives non-finite desired velocities at t = 0\.2 s"):
            run(_Gap())
        with pytest.raises(ParameterError, match="returned 2 arrays; a trajectory returns three"):
            run(_Plain(lambda t: ThesisTrajectory()(t)[:2]))
        with pytest.raises(ParameterError, match="must return arrays of numbers"):
            run(_Plain(lambda t: ("q", "v", "a")))


class _Plain(Trajectory):
    """A trajectory class that is no dataclass (the natural way to extend the abstract class)."""

    name = "plain"

    def __init__(self, motion: Callable[[NDArray[np.float64]], Any]) -> None:
        self.motion = motion

    def __call__(self, t: ArrayLike) -> Any:
        return self.motion(np.asarray(t))


def test_what_would_fail_during_or_after_a_run_is_refused_before_it(robot: Robot) -> None:
    ur5 = load_arm("ur5")
    ctrl = FuzzyComputedTorque(robot)
    plain = simulate(robot, ctrl, _Plain(ThesisTrajectory()), 0.05)  # no dataclass: its kind only
    assert plain.metadata["trajectory"] == {"kind": "_Plain"}
    cases: list[tuple[Callable[[], object], str]] = [
        (lambda: simulate(robot, FuzzyComputedTorque(ur5), ThesisTrajectory(), 0.05), "takes 6 joints but"),
        (lambda: simulate_batch([robot, ur5], ctrl, ThesisTrajectory(), 0.05), "must have the same joints"),
        (lambda: simulate(robot, None, ThesisTrajectory(), 0.05), "must be a Controller"),  # type: ignore[arg-type]
        (lambda: simulate(robot, ctrl, None, 0.05), "must be a Trajectory"),  # type: ignore[arg-type]
        (lambda: simulate("robot", ctrl, ThesisTrajectory(), 0.05), "a plant must be an arm"),  # type: ignore[arg-type]
        (lambda: simulate(robot, ctrl, ThesisTrajectory(), 0.05, steady_from=math.nan), "steady_from"),
        (lambda: simulate_reference(robot, ctrl, ThesisTrajectory(), 0.05, steady_from=-1.0), "steady_from"),
    ]
    for call, message in cases:
        with pytest.raises(ParameterError, match=message):
            call()


class _NaNEffort(Controller):
    """A controller whose effort is NaN (e.g. its inputs far outside the arm's range)."""

    def compute(self, q: Any, v: Any, q_d: Any, v_d: Any, a_d: Any) -> tuple[Any, Any]:
        return np.full_like(q, np.nan), np.zeros_like(q)

    def describe(self) -> dict[str, Any]:
        return {"kind": "nan"}


def test_a_non_finite_effort_diverges_and_says_so(robot: Robot) -> None:
    # at rest every joint is stuck: a NaN holding force used to keep the arm stuck for ever, and
    # the run ended with "invalid simulation result" instead
    with pytest.raises(SimulationDivergedError, match=r"t = 0.001 s.*commanded the non-finite effort \[nan"):
        simulate(robot, _NaNEffort(), ThesisTrajectory(), 0.1)


def test_saved_run_reloads_bit_identical(thesis_result: SimulationResult, tmp_path: Path) -> None:
    back = SimulationResult.load(thesis_result.save(tmp_path / "thesis.npz"))
    assert back == thesis_result
    assert back.metadata["controller"]["kind"] == "fuzzy-ct"
    assert back.metadata["versions"]["pin"]


def test_result_saved_before_the_nominal_rename_still_loads(robot: Robot, tmp_path: Path) -> None:
    """A run saved by 0.2.0 before the rename ("model" / "gravity_model" keys) loads and plots."""
    runs = {
        "fuzzy-ct": simulate(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 0.05),
        "pid": simulate(robot, PID(gravity_nominal=robot), ThesisTrajectory(), 0.05),
    }
    assert runs["fuzzy-ct"].metadata["controller"]["nominal"]["m3"] == robot.params.m3
    assert runs["pid"].metadata["controller"]["gravity_nominal"]["m3"] == robot.params.m3
    old_keys = {"nominal": "model", "gravity_nominal": "gravity_model"}
    for kind, run in runs.items():
        meta = run.metadata
        controller = {old_keys.get(k, k): v for k, v in meta["controller"].items()}
        assert {"model", "gravity_model"} & set(controller)
        path = tmp_path / f"{kind}.npz"
        np.savez(  # the layout of SimulationResult.save in 0.2.0, written by hand
            path,
            format_version=np.array(1),
            joint_names=np.array(run.joint_names),
            metadata=np.array(json.dumps(meta | {"controller": controller}, sort_keys=True)),
            **{k: getattr(run, k) for k in ("t", "q", "v", "q_d", "v_d", "tau", "u")},
        )
        back = SimulationResult.load(path)
        assert back.metadata["controller"] == controller  # kept as written: nothing reads the old key
        assert all(np.array_equal(getattr(back, k), getattr(run, k)) for k in ("t", "q", "tau", "u"))
        metrics = tracking_metrics(back, steady_from=0.02)
        assert metrics.controller == kind
        assert metrics.to_dict() == tracking_metrics(run, steady_from=0.02).to_dict()
        assert plot_tracking(back).get_suptitle().startswith(f"{kind} tracking")


@pytest.mark.parametrize(("cls", "old"), [(FuzzyComputedTorque, "model"), (PID, "gravity_model")])
def test_the_old_keywords_are_gone(robot: Robot, cls: Any, old: str) -> None:
    """0.2.0 renamed them before its release: no alias, Python's own TypeError names the keyword."""
    with pytest.raises(TypeError, match=f"unexpected keyword argument '{old}'"):
        cls(**{old: robot})


def test_batch_of_one_equals_simulate(robot: Robot) -> None:
    ctrl = FuzzyComputedTorque(robot)
    single = simulate(robot, ctrl, ThesisTrajectory(), 1.0)
    batch = simulate_batch(robot, ctrl, ThesisTrajectory(), 1.0, batch=1)
    assert batch.q is not None
    np.testing.assert_allclose(batch.q[0], single.q, rtol=0, atol=1e-12)
    m = tracking_metrics(single)
    np.testing.assert_allclose(
        batch.metrics.max_abs_position_error[0], [j.max_abs_position_error for j in m.joints], rtol=1e-9
    )
    np.testing.assert_allclose(
        batch.metrics.rms_position_error[0], [j.rms_position_error for j in m.joints], rtol=1e-9
    )


def test_batch_with_different_plants_and_gains(robot: Robot) -> None:
    p = robot.params
    plants = [robot, load_robot(params=p.with_payload(1.0)), robot, load_robot(params=p.with_mass_error(0.2))]
    base = FuzzyGains.from_bandwidth()
    scale = np.array([[1.0], [1.0], [0.5], [2.0]])
    gains = FuzzyGains(base.error * np.ones((4, 1)), base.rate * np.ones((4, 1)), base.output * scale)
    batch = simulate_batch(
        plants,
        FuzzyComputedTorque(robot, gains=gains),
        ThesisTrajectory(),
        1.0,
        record="decimated",
        decimate=10,
    )
    assert batch.q is not None and batch.q.shape == (4, 101, 3)
    for i in range(4):
        one = simulate(
            plants[i],
            FuzzyComputedTorque(robot, gains=FuzzyGains(base.error, base.rate, base.output * scale[i])),
            ThesisTrajectory(),
            1.0,
        )
        np.testing.assert_allclose(batch.q[i], one.q[::10], rtol=0, atol=1e-10)
        assert batch.result(i).metadata["plant"]["m3"] == plants[i].params.m3


def test_batch_metrics_only_matches_full(robot: Robot) -> None:
    args = (robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 1.0)
    full = simulate_batch(*args, batch=3)
    lean = simulate_batch(*args, batch=3, record="metrics")
    assert lean.q is None and lean.t.size == 0
    for k in (
        "max_abs_position_error",
        "steady_max_abs_position_error",
        "rms_position_error",
        "max_abs_torque",
    ):
        np.testing.assert_array_equal(getattr(lean.metrics, k), getattr(full.metrics, k))
    with pytest.raises(ParameterError, match="metrics only"):
        lean.result(0)


def test_metrics_do_not_depend_on_blocks_or_batch_size() -> None:
    """The accumulators give the same bits however samples are split into blocks or robots."""
    rng = np.random.default_rng(3)
    data = rng.normal(size=(3, 900, 5, 3))
    e, de, tau = data[0], data[1], data[2]
    t = 0.5 + 1e-3 * np.arange(900, dtype=np.float64)
    results = []
    for block in (1, 8, 37, 512, 900):
        acc = MetricAccumulator(5, 3, steady_from=1.0)
        for k in range(0, 900, block):
            acc.update(t[k : k + block], e[k : k + block], de[k : k + block], tau[k : k + block])
        results.append(acc.result())
    alone = MetricAccumulator(1, 3, steady_from=1.0)
    alone.update(t, e[:, 2:3], de[:, 2:3], tau[:, 2:3])
    for name in (
        "rms_position_error",
        "rms_velocity_error",
        "max_abs_position_error",
        "steady_max_abs_position_error",
    ):
        for other in results[1:]:
            np.testing.assert_array_equal(getattr(other, name), getattr(results[0], name))
        np.testing.assert_array_equal(getattr(alone.result(), name)[0], getattr(results[0], name)[2])
    np.testing.assert_allclose(results[0].rms_position_error, np.sqrt((e * e).mean(axis=0)), rtol=1e-14)


def test_batch_divergence_mark_or_raise(strong_plant: Robot) -> None:
    ctrl = PID(kp=np.array([[1800.0, 360.0, 3000.0], [1e7, 1e7, 1e7]]), ki=0.0, kd=(150.0, 30.0, 250.0))
    with pytest.raises(SimulationDivergedError, match="robot 1 of the batch"):
        simulate_batch(strong_plant, ctrl, ThesisTrajectory(), 0.5, batch=2)
    out = simulate_batch(strong_plant, ctrl, ThesisTrajectory(), 0.5, batch=2, on_divergence="mark")
    assert out.metrics.diverged.tolist() == [False, True]
    assert np.isinf(out.metrics.max_abs_position_error[1]).all()
    assert np.isfinite(out.metrics.max_abs_position_error[0]).all()


def test_batch_result_index_must_be_one_of_its_robots(robot: Robot) -> None:
    """v0.1: numpy's IndexError for result(5) or result("a") of a batch of 2."""
    out = simulate_batch(robot, PID(), ThesisTrajectory(), 0.01, batch=2)
    assert out.result(-1) == out.result(1)
    for i in (2, -3, "a", 1.0, True):
        with pytest.raises(ParameterError, match=r"robot index must be an integer in 0\.\.1 \(or -2\.\.-1\)"):
            out.result(i)  # type: ignore[arg-type]
