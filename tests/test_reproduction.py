"""Sensitivity maps, controller banks, the FIS-vs-plane test and the generated report."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from scara_pin import Robot
from scara_pin.control.controllers import ComputedTorquePD, FuzzyComputedTorque, FuzzyPD
from scara_pin.core.exceptions import ParameterError
from scara_pin.fuzzy.tsk import thesis_fis
from scara_pin.report.reproduction import (
    ControllerBank,
    MapAxis,
    fis_linearity,
    matched_pd,
    mismatched,
    plot_sensitivity,
    sensitivity_maps,
    visited_linearity,
)
from scara_pin.sim.batch import simulate_batch
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ThesisTrajectory
from scara_pin.thesis.parameters import ScaraParameters

REPO = Path(__file__).resolve().parents[1]


def test_bank_equals_separate_batches(robot: Robot) -> None:
    traj = ThesisTrajectory()
    bank = ControllerBank([(FuzzyComputedTorque(robot), 2), (ComputedTorquePD(robot), 1)])
    both = simulate_batch(robot, bank, traj, 0.5, batch=3, record="metrics").metrics
    alone_f = simulate_batch(robot, FuzzyComputedTorque(robot), traj, 0.5, batch=2, record="metrics").metrics
    alone_c = simulate_batch(robot, ComputedTorquePD(robot), traj, 0.5, batch=1, record="metrics").metrics
    expected = np.concatenate([alone_f.max_abs_position_error, alone_c.max_abs_position_error])
    np.testing.assert_allclose(both.max_abs_position_error, expected, rtol=1e-12, atol=0)
    assert bank.describe()["parts"][0]["rows"] == 2


def test_bank_refuses_mixed_periods_and_wrong_batches(robot: Robot) -> None:
    with pytest.raises(ParameterError, match="one period"):
        ControllerBank([(FuzzyComputedTorque(robot), 1), (ComputedTorquePD(robot, period=2e-3), 1)])
    bank = ControllerBank([(FuzzyComputedTorque(robot), 2)])
    with pytest.raises(ParameterError, match="drives 2 robots"):
        bank.reset(3)


def test_matched_pd_is_fuzzy_pds_small_signal_twin(robot: Robot) -> None:
    fuzzy = FuzzyPD(gravity_nominal=robot)
    twin = matched_pd(fuzzy, robot)
    q = v = np.zeros(3)
    for e, de in ((np.full(3, 1e-7), np.zeros(3)), (np.zeros(3), np.full(3, 1e-6))):
        assert np.allclose(fuzzy.compute(q, v, e, de, q)[1], twin.compute(q, v, e, de, q)[1], rtol=1e-6)


def test_mismatch_changes_the_stated_parameters_only() -> None:
    p = ScaraParameters()
    m = mismatched(p)
    assert m.m1 == pytest.approx(1.1 * p.m1) and m.m3 == pytest.approx(1.2 * p.m3)
    assert m.coulomb_friction == pytest.approx(tuple(2 * x for x in p.coulomb_friction))
    assert m.rotor_inertia == pytest.approx(tuple(1.15 * x for x in p.rotor_inertia))
    assert (m.l1, m.l2, m.g0, m.effort_limit) == (p.l1, p.l2, p.g0, p.effort_limit)


def test_thesis_fis_is_not_a_plane_but_close_to_one_near_the_origin(robot: Robot) -> None:
    whole = fis_linearity()
    a, b, c = whole.plane
    assert a > 0 and b > 0 and abs(c) < 1e-12  # odd-symmetric surface
    assert 0.2 < whole.relative_max < 1.0  # saturation and min-AND kinks
    run = simulate(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 1.5)
    visited = visited_linearity(run, FuzzyComputedTorque(robot).gains)
    assert visited.points == 2 * run.t.size
    assert visited.max_residual < whole.max_residual
    small = visited_linearity(run, FuzzyComputedTorque(robot).gains, thesis_fis("product"))
    assert small.output_range > 0


@pytest.fixture(scope="module")
def small_maps() -> Any:
    axes = (
        MapAxis("omega", "bandwidth ω [rad/s]", (12.0, 25.0)),
        MapAxis("start", "start state [-]", (0.0, 1.0)),
        MapAxis("payload", "payload [kg]", (0.0, 1.0)),
    )
    return sensitivity_maps(axes, duration=1.5)


def test_maps_show_the_transient_and_the_bandwidth(small_maps: Any) -> None:
    om, start = small_maps["omega"], small_maps["start"]
    assert om.whole.shape == (2, 2, 3) and om.effort.shape == (2, 2)
    assert np.all(om.whole[:, 0, 0] > om.whole[:, 1, 0])  # a slower loop errs more
    assert np.all(start.whole[:, 1, 0] < 1e-2 * start.whole[:, 0, 0])  # starting on the trajectory
    assert np.all(om.steady <= om.whole)
    assert om.holds("fuzzy-ct").tolist() == np.all(om.whole[0] <= 0.012, axis=1).tolist()


def test_unknown_axis_is_refused() -> None:
    with pytest.raises(ParameterError, match="unknown sensitivity axis"):
        sensitivity_maps((MapAxis("colour", "colour [-]", (1.0,)),), duration=0.1)


def test_sensitivity_figure_content(small_maps: Any) -> None:
    pytest.importorskip("matplotlib")
    for joint, unit in ((0, "[rad]"), (2, "[m]")):
        fig = plot_sensitivity(small_maps, joint)
        axes = [ax for ax in fig.axes if ax.lines]
        assert len(axes) == len(small_maps)
        for ax, m in zip(axes, small_maps.values(), strict=True):
            assert ax.get_xlabel() == m.axis.label and "[" in ax.get_xlabel()
            assert ax.get_ylabel() == f"max |e{joint + 1}| {unit}"
            whole = [ln for ln in ax.lines if ln.get_label().endswith("whole run")]
            assert [ln.get_label() for ln in whole] == ["fuzzy-ct, whole run", "ct-pd, whole run"]
            for c, ln in enumerate(whole):
                assert np.array_equal(ln.get_xdata(), m.axis.values)
                assert np.array_equal(ln.get_ydata(), m.whole[c, :, joint])
            bound = [ln for ln in ax.lines if ln.get_label().startswith("thesis bound")]
            assert bound and bound[0].get_ydata()[0] == 0.012
            shaded = len(ax.patches)
            assert shaded == int(np.sum(m.whole[0, :, joint] <= 0.012))


def _script() -> Any:
    spec = importlib.util.spec_from_file_location(
        "make_reproduction", REPO / "scripts" / "make_reproduction.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["make_reproduction"] = module
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_report_and_readme_are_in_sync() -> None:
    """Re-runs the generator (about a minute) and compares with the committed files."""
    script = _script()
    report, block, maps = script.render()
    assert (REPO / "docs" / "reproduction.md").read_text(encoding="utf-8") == report, (
        "docs/reproduction.md is stale: run python scripts/make_reproduction.py"
    )
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    assert script.replace_block(readme, script.BLOCK, block) == readme, "README reproduction block is stale"
    for path in script.FIGURES.values():
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert set(maps) >= {
        "omega",
        "start",
        "amplitude",
        "frequency",
        "payload",
        "mass_error",
        "friction_scale",
    }
    assert "0.012" in report and "| `fuzzy-ct degrees` |" in report
