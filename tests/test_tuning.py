"""Gain tuning: the acceptance criteria under doubled payload, the cost, budgets, executors."""

from __future__ import annotations

import importlib
import math
import multiprocessing
import os
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from scara_pin import ScaraParameters, load_robot
from scara_pin.control.controllers import FuzzyComputedTorque, FuzzyGains
from scara_pin.core.exceptions import ParameterError
from scara_pin.sim.metrics import BatchMetrics, tracking_metrics
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import JointSinusoid, ThesisTrajectory
from scara_pin.sweep.tuning import GainBounds, TrackingCost, TuningResult, evaluate_gains, tune_gains


def _require(name: str) -> Any:
    """Import ``name``; in CI, which installs the test extra, a missing module fails instead of skipping."""
    return importlib.import_module(name) if os.environ.get("CI") == "true" else pytest.importorskip(name)


DOUBLED = [ScaraParameters().with_payload(1.0)]
"""The plant with its payload doubled: m3 = 1 kg → 2 kg (the controller's model stays nominal)."""


@pytest.fixture(scope="module")
def tuned() -> TuningResult:
    """Tuned on the thesis scenario with doubled payload, 2 s horizon, 900 rollouts (≈ 8 s)."""
    _require("scipy")
    return tune_gains("thesis", plants=DOUBLED, budget=900, duration=2.0, seed=0)


@pytest.fixture(scope="module")
def process_pool() -> Iterator[Executor]:
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        yield pool


@pytest.mark.slow  # the `tuned` fixture: 900 rollouts, ≈ 17 s
def test_tuned_gains_beat_the_hand_set_gains_and_meet_the_acceptance(tuned: TuningResult) -> None:
    assert tuned.after.cost < 0.25 * tuned.before.cost  # on the tuning horizon
    hand, new = (
        evaluate_gains(g, plants=DOUBLED, duration=10.0) for g in (FuzzyGains.from_bandwidth(), tuned.gains)
    )
    assert new.cost < 0.25 * hand.cost  # and on the full 10 s thesis run
    assert hand.steady_max_abs_position_error > 3e-3  # the prismatic offset of the hand-set gains
    assert new.steady_max_abs_position_error <= 1e-3
    assert new.within_limits
    for j in new.metrics[0].joints:
        assert j.max_abs_torque < j.effort_limit


@pytest.mark.slow  # the `tuned` fixture
def test_history_and_budget(tuned: TuningResult) -> None:
    assert tuned.rollouts == 900  # 45 candidates x (1 + 19 generations)
    assert tuned.history.size == 20 and np.all(np.diff(tuned.history) <= 0)
    assert tuned.history[0] <= tuned.before.cost  # the hand-set gains are in the first population
    # the population is one batch, the check one robot: the cost is the same to the bit
    assert tuned.history[-1] == tuned.after.cost
    lo, hi = np.exp(GainBounds().log_box()).T
    point = np.concatenate([tuned.omega, tuned.zeta, tuned.error_range])
    assert np.all((lo <= point) & (point <= hi))
    ref = FuzzyGains.from_bandwidth(omega=tuned.omega, zeta=tuned.zeta, error_range=tuned.error_range)
    assert all(np.array_equal(getattr(ref, f), getattr(tuned.gains, f)) for f in ("error", "rate", "output"))


def test_populations_on_a_process_pool_give_the_same_result(process_pool: Executor) -> None:
    _require("scipy")
    kw: dict[str, Any] = {
        "plants": [*DOUBLED, ScaraParameters()],
        "budget": 54,
        "popsize": 1,
        "duration": 0.5,
    }
    here = tune_gains("thesis", **kw)
    there = tune_gains("thesis", **kw, executor=process_pool, chunk_size=4)
    assert np.array_equal(here.history, there.history) and here.rollouts == there.rollouts == 54
    assert all(
        np.array_equal(getattr(here.gains, f), getattr(there.gains, f)) for f in ("error", "rate", "output")
    )


def test_hand_set_gains_reproduce_the_thesis_run() -> None:
    """The tuning rollouts (metrics only, per-robot gains) give the numbers of the thesis run."""
    ev = evaluate_gains(FuzzyGains.from_bandwidth(), "thesis", duration=10.0)
    m = ev.metrics[0]
    robot = load_robot()
    run = tracking_metrics(simulate(load_robot(), FuzzyComputedTorque(robot), ThesisTrajectory(), 10.0))
    for a, b in zip(m.joints, run.joints, strict=True):
        assert a.max_abs_position_error == pytest.approx(b.max_abs_position_error, rel=1e-9)
        assert a.steady_max_abs_position_error == pytest.approx(b.steady_max_abs_position_error, rel=1e-9)
    assert ev.within_limits and ev.costs.shape == (1,)


def test_cost_is_the_documented_formula() -> None:
    z = np.zeros((2, 3))
    m = BatchMetrics(
        max_abs_position_error=z,
        rms_position_error=np.array([[1e-3, 2e-3, 0.0], [0.0, 0.0, 0.0]]),
        steady_max_abs_position_error=np.array([[0.0, 0.0, 3e-3], [0.0, 0.0, 0.0]]),
        max_abs_velocity_error=z,
        rms_velocity_error=z,
        max_abs_torque=np.array([[0.0, 0.0, 0.0], [95.0, 75.0, 0.0]]),
        diverged=np.array([False, False]),
        steady_samples=np.array([9001, 9001]),
    )
    limits = np.array([[100.0, 75.0, 400.0]] * 2)
    J = TrackingCost()(m, limits)
    assert J[0] == pytest.approx(1.0 + 2.0 + 3.0)
    r = np.array([0.95, 1.0])  # joint 2 at its limit: saturated
    assert J[1] == pytest.approx(0.1 * r.sum() + 1000 * ((r - 0.9) ** 2).sum() + 100)
    dead = replace(m, diverged=np.array([True, False]))
    assert TrackingCost()(dead, limits)[0] == 1e6
    assert TrackingCost(aggregate="mean").combine(np.array([[1.0, 3.0]])).tolist() == [2.0]
    assert TrackingCost().combine(np.array([[1.0, 3.0]])).tolist() == [3.0]


def test_bounds_that_exclude_the_hand_set_gains_start_inside_them() -> None:
    _require("scipy")
    res = tune_gains(bounds=GainBounds(omega=(30.0, 100.0)), budget=18, popsize=1, duration=0.01)
    assert np.all((res.omega >= 30.0) & (res.omega <= 100.0))  # the hand-set ω = 25 is outside


def test_bad_arguments_are_refused() -> None:
    _require("scipy")
    with pytest.raises(ParameterError, match="budget 50 rollouts buys less than two generations"):
        tune_gains(budget=50)
    with pytest.raises(ParameterError, match=r"GainBounds\.omega needs 0 < lo < hi"):
        tune_gains(bounds=GainBounds(omega=(50.0, 10.0)))
    with pytest.raises(ParameterError, match="aggregate"):
        TrackingCost(aggregate="median")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="popsize"):
        tune_gains(popsize=0)
    for bad in ({"steady_weight": math.nan}, {"torque_weight": -1.0}, {"error_scale": (1e-3, math.inf, 0.1)}):
        with pytest.raises(ParameterError, match="TrackingCost"):
            TrackingCost(**bad)
    with pytest.raises(ParameterError, match="error_scale has 2 values; the thesis arm has 3 joints"):
        tune_gains(cost=TrackingCost(error_scale=(1e-3, 1e-3)), budget=100, popsize=1, duration=0.01)
    for seed in (-1, "x", 1.5):
        with pytest.raises(ParameterError, match=r"seed must be an integer in \[0, 2\*\*32\)"):
            tune_gains(seed=seed, budget=100, popsize=1, duration=0.01)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="duration must be a positive number"):
        tune_gains(budget=100, popsize=1, duration=0.0)
    # an error found by the rollouts, inside SciPy's optimiser, comes back as it is (not a RuntimeError)
    with pytest.raises(ParameterError, match="this arm has 3 joints"):
        tune_gains(JointSinusoid.around(np.zeros(7), 0.2, 1.0), budget=100, popsize=1, duration=0.2)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [  # each was a raw AttributeError, or SciPy's RuntimeError, or silently ignored (threads=0)
        ({"bounds": (1, 2)}, r"bounds must be a GainBounds, e\.g\. GainBounds\(omega="),
        ({"cost": "x"}, "cost must be a TrackingCost"),
        ({"executor": "x"}, "executor must be None .* or a concurrent.futures.Executor"),
        ({"threads": 0}, "threads must be an integer >= 1, got 0"),
        ({"threads": 1.5}, "threads must be an integer >= 1, got 1.5"),
        ({"plants": []}, "plants is empty: give at least one plant"),
        ({"plants": [3]}, "plants of the thesis arm are ScaraParameters"),
    ],
)
def test_wrong_types_are_refused_before_the_optimiser_runs(kwargs: dict[str, Any], message: str) -> None:
    _require("scipy")
    with pytest.raises(ParameterError, match=message):
        tune_gains(**kwargs, budget=100, popsize=1, duration=0.01)


def test_evaluate_gains_refuses_what_is_not_gains_or_a_cost() -> None:
    with pytest.raises(
        ParameterError, match=r"gains must be a FuzzyGains \(e\.g\. FuzzyGains\.from_bandwidth"
    ):
        evaluate_gains("x", duration=0.01)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="cost must be a TrackingCost"):
        evaluate_gains(FuzzyGains.from_bandwidth(), duration=0.01, cost=(1, 2))  # type: ignore[arg-type]
