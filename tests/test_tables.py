"""Tables and JSON objects of scara_pin.report.tables: units from the joint types, no cross-unit maxima."""

from __future__ import annotations

import dataclasses
import json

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
from scara_pin.sim.metrics import REFERENCE_ERRORS, TrackingMetrics, tracking_metrics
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
