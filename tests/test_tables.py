"""Tables and JSON objects of scara_pin.report.tables: units from the joint types, no cross-unit maxima."""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import numpy as np
import pytest

from scara_pin import ParameterError, Robot, load_robot
from scara_pin.report.tables import (
    PRISMATIC,
    REVOLUTE,
    THESIS_UNIT_NOTE,
    comparison_table,
    joint_units,
    metric_table,
    metrics_json,
    tuning_table,
)
from scara_pin.sim.metrics import REFERENCE_ERRORS, BatchMetrics, TrackingMetrics, tracking_metrics
from scara_pin.sim.result import SimulationResult


def test_units_follow_the_joint_types(robot: Robot) -> None:
    assert joint_units(robot) == (REVOLUTE, REVOLUTE, PRISMATIC)
    assert (PRISMATIC.position, PRISMATIC.velocity, PRISMATIC.effort) == ("m", "m/s", "N")


def test_a_joint_without_one_unit_is_refused() -> None:
    import pinocchio as pin

    free = load_robot()
    model = pin.Model()
    model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    free.model, free.joint_names = model, ("ball",)
    with pytest.raises(ParameterError, match="'ball' is a Spherical joint"):
        joint_units(free)


def test_tables_put_each_joint_in_its_own_unit(short_result: SimulationResult, robot: Robot) -> None:
    m = tracking_metrics(short_result)
    units = joint_units(robot)
    table = metric_table(m, units).splitlines()
    for line, j, u in zip(table[1:], m.joints, units, strict=True):
        cells = line.split()
        assert cells[0] == j.name and float(cells[1]) == pytest.approx(j.max_abs_position_error, rel=1e-3)
        assert [cells[4], cells[6], cells[-1]] == [u.position, u.velocity, u.effort]
    cmp = comparison_table([m, m], units)
    assert cmp.count(" (this run)") == 6 and THESIS_UNIT_NOTE in cmp
    assert all(f"{name} (published)" in cmp for name in REFERENCE_ERRORS)
    with pytest.raises(ParameterError, match="one JointUnits per joint"):
        metric_table(m, units[:2])


def test_json_gives_every_number_a_unit(short_result: SimulationResult, robot: Robot) -> None:
    m = tracking_metrics(short_result)
    out = json.loads(json.dumps(metrics_json(m, joint_units(robot))))
    assert [j["units"]["effort"] for j in out["joints"]] == ["N·m", "N·m", "N"]
    assert out["steady_max_abs_position_error_units"] == ["rad", "rad", "m"]
    assert all(j["thesis_comparison"]["published_unit"] is None for j in out["joints"])


def test_the_tuning_table_has_a_row_per_joint_and_shows_each_joints_worst_plant(
    short_result: SimulationResult, robot: Robot
) -> None:
    m = tracking_metrics(short_result)
    units = joint_units(robot)

    def plant(scale: tuple[float, ...], steady: float) -> TrackingMetrics:
        joints = tuple(
            dataclasses.replace(j, max_abs_torque=k * j.effort_limit, steady_max_abs_position_error=steady)
            for j, k in zip(m.joints, scale, strict=True)
        )
        return dataclasses.replace(m, joints=joints)

    before = [plant((0.1, 0.7, 0.2), 2e-3), plant((0.5, 0.3, 0.2), 4e-3)]  # the worst differs per joint
    after = [plant((0.2, 0.2, 0.2), 1e-4), plant((0.3, 0.1, 0.4), np.nan)]
    text = tuning_table(
        before, after, units, omega=[10, 20, 30], zeta=[1, 1, 0.5], error_range=[0.04, 0.04, 0.01]
    )
    rows = {r.split()[0]: r.split()[1:] for r in text.splitlines()[2:5]}
    assert list(rows) == [j.name for j in m.joints]
    for (name, cells), u, worst_before, worst_after, w in zip(
        rows.items(), units, (0.5, 0.7, 0.2), (0.3, 0.2, 0.4), (10, 20, 30), strict=True
    ):
        assert cells[0] == u.position, name
        assert float(cells[1]) == pytest.approx(4e-3) and cells[2] == "n/a"  # NaN is the worst, not skipped
        assert [float(x) for x in cells[3:6]] == pytest.approx([worst_before, worst_after, w])
    assert "n/a: the runs end before the steady window (t≥1s)" in text
    with pytest.raises(ParameterError, match="at least one plant"):
        tuning_table([], after, units, omega=1, zeta=1, error_range=1)


def test_an_empty_steady_window_reads_n_a_with_its_reason_never_nan(
    short_result: SimulationResult, robot: Robot
) -> None:
    m = tracking_metrics(short_result, steady_from=100.0)  # the run ends before the window
    assert m.steady_samples == 0
    units = joint_units(robot)
    alone = comparison_table([m], units, published=False)
    tables = (metric_table(m, units), comparison_table([m], units), alone)
    for text in tables:
        assert "nan" not in text.lower().replace("annit2fl", "")
        assert text.count(" n/a ") >= 3 and text.splitlines()[-1].startswith("n/a: the run ends before")
        assert "(t ≥ 100 s)" in text
    full = tracking_metrics(short_result)
    assert "n/a" not in metric_table(full, units)


def _diverged_metrics(robot: Robot) -> TrackingMetrics:
    """The metrics of a row that simulate_batch(..., on_divergence="mark") flagged: errors inf."""
    rows = np.array([[1e-3, 2e-3, 3e-4], [np.inf, np.inf, np.inf]])
    metrics = BatchMetrics(rows, rows, rows, rows, rows, rows, np.array([False, True]), np.array([900, 900]))
    return TrackingMetrics.from_batch(
        metrics,
        1,
        joint_names=robot.joint_names,
        effort_limit=robot.effort_limit,
        scenario="thesis",
        controller="pid",
        steady_from=1.0,
    )


def test_a_diverged_run_reads_inf_and_says_it_diverged_not_n_a(robot: Robot) -> None:
    """v0.1: a diverged row's inf steady error read "n/a: the run ends before its steady window"."""
    m = _diverged_metrics(robot)
    units = joint_units(robot)
    for text in (
        metric_table(m, units),
        comparison_table([m], units),
        comparison_table([m], units, published=False),
    ):
        assert "n/a" not in text
        assert (
            text.splitlines()[-1]
            == "inf: the run diverged (its state ran away; simulate_batch(..., on_divergence='mark'))"
        )
        first = next(line for line in text.splitlines() if "joint1" in line)
        assert first.split().count("inf") >= 3  # max|e|, steady max|e|, max|ė|
    tuned = tuning_table([m], [m], units, omega=[1.0, 2.0, 3.0], zeta=[1.0] * 3, error_range=[0.1] * 3)
    assert "n/a" not in tuned and tuned.splitlines()[-1] == "inf: a run diverged (its state ran away)"


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda u: metric_table("run", u), "need the TrackingMetrics of a run .*got str"),  # type: ignore[arg-type]
        (lambda u: comparison_table(["run"], u), "need the TrackingMetrics of a run .*got str"),  # type: ignore[list-item]
        (lambda u: metrics_json(None, u), "need the TrackingMetrics of a run .*got NoneType"),  # type: ignore[arg-type]
        (
            lambda u: joint_units("scara"),  # type: ignore[arg-type]
            r"robot must be an Arm \(load_robot\(\) or load_arm\(...\)\), got str",
        ),
    ],
)
def test_wrong_argument_types_are_parameter_errors(robot: Robot, call: Any, message: str) -> None:
    """v0.1: AttributeError ('str' object has no attribute 'joints')."""
    with pytest.raises(ParameterError, match=message):
        call(joint_units(robot))


def test_units_must_be_joint_units(short_result: SimulationResult, robot: Robot) -> None:
    m = tracking_metrics(short_result)
    for units in ("rad", ["rad", "rad", "m"], 3):
        with pytest.raises(
            ParameterError, match=r"units must be a sequence of JointUnits \(joint_units\(robot\)\)"
        ):
            metric_table(m, units)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("omega", "message"),
    [
        ([1.0], r"omega must have shape \(..., 3\) \(one value per joint\), got shape \(1,\)"),
        ("fast", "omega must be an array of real numbers, got str"),
        ([1.0, np.nan, 2.0], "omega must be finite, found nan at index"),
    ],
)
def test_tuning_table_refuses_design_values_not_one_per_joint(
    short_result: SimulationResult, robot: Robot, omega: Any, message: str
) -> None:
    """v0.1: IndexError for one omega, ValueError "Unknown format code 'f'" for a str."""
    m = tracking_metrics(short_result)
    with pytest.raises(ParameterError, match="tuning_table: " + message):
        tuning_table([m], [m], joint_units(robot), omega=omega, zeta=[1.0] * 3, error_range=[0.1] * 3)
