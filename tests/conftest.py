"""Shared fixtures: the shipped robot, a generic robot (l1 ≠ l2, m2 ≠ m3) and seeded states."""

from __future__ import annotations

import os
import sys

# Before Pinocchio loads libgomp: idle OpenMP threads (abaInParallel) sleep instead of spinning.
# Spinning doubled the CPU time of the batch tests on a shared 2-core machine (test_tuning.py:
# 49.5 s -> 24.9 s of user time) and took that time from every other process; results are equal.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import numpy as np
import pytest
from numpy.typing import NDArray

from scara_pin import Robot, ScaraParameters, load_robot
from scara_pin.control.controllers import FuzzyComputedTorque
from scara_pin.sim.result import SimulationResult
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ThesisTrajectory
from scara_pin.thesis.parameters import GENERIC_PARAMETERS
from scara_pin.thesis.validation import random_states


@pytest.fixture(scope="session")
def robot() -> Robot:
    return load_robot()


@pytest.fixture(scope="session")
def generic_robot() -> Robot:
    return load_robot(params=GENERIC_PARAMETERS)


@pytest.fixture(scope="session", params=["thesis", "generic"])
def any_params(request: pytest.FixtureRequest) -> ScaraParameters:
    return ScaraParameters() if request.param == "thesis" else GENERIC_PARAMETERS


@pytest.fixture
def states() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """1000 seeded (q, v) pairs within the default limits."""
    return random_states(ScaraParameters(), 1000, seed=12345)


@pytest.fixture(scope="session")
def thesis_result(robot: Robot) -> SimulationResult:
    """The thesis reproduction: fuzzy computed torque, thesis scenario, 10 s at 1 kHz."""
    return simulate(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 10.0)


@pytest.fixture(scope="session")
def short_result(robot: Robot) -> SimulationResult:
    """A short real closed-loop run: the thesis scenario for 2 s at 1 kHz."""
    return simulate(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 2.0)


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    """Report how many inputs the fuzz suite (tests/test_fuzz.py) tried, when it ran."""
    fuzz = sys.modules.get("test_fuzz")
    tried = getattr(fuzz, "TRIED", None)
    if tried:
        parts = ", ".join(f"{k} {n}" for k, n in sorted(tried.items()))
        terminalreporter.write_line(f"fuzz suite: {sum(tried.values())} inputs tried ({parts})")
