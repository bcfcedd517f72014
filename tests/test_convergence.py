"""The engine's numbers converge: the order of each scheme, and the default against a tight reference."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

from scara_pin import Robot, ScaraParameters, load_robot
from scara_pin.control.controllers import FuzzyComputedTorque
from scara_pin.control.factory import CONTROLLERS, make_controller
from scara_pin.core.exceptions import ParameterError
from scara_pin.sim.metrics import tracking_metrics
from scara_pin.sim.reference import agreement, simulate_reference
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import JointSinusoid, ThesisTrajectory


@pytest.mark.parametrize(
    ("integrator", "order"), [("const-accel", 1), ("euler", 1), ("midpoint", 2), ("rk4", 4)]
)
def test_convergence_order_on_a_smooth_plant(integrator: str, order: int) -> None:
    """No dry friction (a smooth ODE): halving dt divides the change of the solution by 2^order."""
    smooth = load_robot(params=ScaraParameters(coulomb_friction=(0.0, 0.0, 0.0)))
    ctrl = FuzzyComputedTorque(smooth, period=8e-3)
    runs = [
        simulate(smooth, ctrl, ThesisTrajectory(), 1.0, dt=dt, integrator=integrator).q  # type: ignore[arg-type]
        for dt in (8e-3, 4e-3, 2e-3, 1e-3)
    ]
    changes = [np.abs(a - b).max() for a, b in pairwise(runs)]
    observed = [np.log2(a / b) for a, b in pairwise(changes)]
    assert observed == pytest.approx([order, order], abs=0.15), observed


@pytest.mark.slow
@pytest.mark.parametrize("name", CONTROLLERS)
def test_default_engine_agrees_with_the_reference(robot: Robot, name: str) -> None:
    """Thesis scenario, 10 s, real plant (set-valued dry friction): the default settings are
    within 2 % (or 1e-7 absolute) of SciPy's DOP853 at rtol 1e-10 on max |e| and steady max |e|
    of every joint."""
    plant = load_robot()
    ref = tracking_metrics(simulate_reference(plant, make_controller(name, robot), ThesisTrajectory(), 10.0))
    run = tracking_metrics(simulate(plant, make_controller(name, robot), ThesisTrajectory(), 10.0))
    checks = agreement(run, ref)
    assert len(checks) == 6
    bad = [c for c in checks if not c.converged]
    assert not bad, bad
    if name == "fuzzy-ct":  # the stick-slip floor of the thesis loop is really there
        assert ref.joints[1].steady_max_abs_position_error > 1e-4


def test_reference_refuses_a_run_that_leaves_the_stroke(robot: Robot) -> None:
    # joint 3 (prismatic, stroke [-0.1, 0.3] m) asked to reach 0.28 + 0.05 = 0.33 m
    out = JointSinusoid(center=(0.0, 0.0, 0.28), amplitude=(0.0, 0.0, 0.05), omega=(0.0, 0.0, 5.0))
    stroke = r"joint 'joint3' leaves its stroke \[-0\.1, 0\.3\] at t = 0\.0\d* s"
    with pytest.raises(ParameterError, match=stroke):
        simulate_reference(robot, FuzzyComputedTorque(robot), out, 0.3)
    # inside the stroke the same motion runs, and the engine (its end stops never touched) agrees
    inside = JointSinusoid(center=(0.0, 0.0, 0.2), amplitude=(0.0, 0.0, 0.05), omega=(0.0, 0.0, 5.0))
    ref = simulate_reference(robot, FuzzyComputedTorque(robot), inside, 0.3)
    run = simulate(robot, FuzzyComputedTorque(robot), inside, 0.3)
    checks = agreement(tracking_metrics(run), tracking_metrics(ref))
    assert all(c.converged for c in checks if c.metric == "max_abs_position_error"), checks
