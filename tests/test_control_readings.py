"""Readings of the FLC output (velocity, position correction) and inputs in degrees."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scara_pin import ParameterError, Robot
from scara_pin.control.controllers import ComputedTorquePD, FuzzyComputedTorque
from scara_pin.control.readings import (
    READINGS,
    FuzzyPositionCorrection,
    FuzzyVelocityCorrection,
    degree_gains,
    make_reading,
)
from scara_pin.sim.metrics import tracking_metrics
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ThesisTrajectory


@pytest.mark.parametrize("axis", ["error", "rate"])
@pytest.mark.parametrize("name", READINGS)
def test_small_signal_equals_computed_torque_pd(robot: Robot, name: str, axis: str) -> None:
    """Tiny errors along one input axis: every reading commands ct-pd's torque (ω = 25 rad/s, ζ = 1).

    (Along the diagonal min-AND makes the TSK steeper than its axis slopes: not a plane.)
    """
    rng = np.random.default_rng(7)
    q, v = rng.uniform(-0.5, 0.5, (20, 3)), rng.uniform(-0.5, 0.5, (20, 3))
    small = rng.uniform(-1e-6, 1e-6, (20, 3))
    e, de = (small, 0 * small) if axis == "error" else (0 * small, 10 * small)
    a_d = rng.uniform(-1, 1, (20, 3))
    reading, linear = make_reading(name, robot), ComputedTorquePD(robot)
    tau_r, _ = reading.compute(q, v, q + e, v + de, a_d)
    tau_l, _ = linear.compute(q, v, q + e, v + de, a_d)
    base = robot.inverse_dynamics(q, v, a_d)
    assert np.allclose(tau_r - base, tau_l - base, rtol=2e-3, atol=1e-12)


def test_readings_differ_where_the_tsk_saturates(robot: Robot) -> None:
    q = v = np.zeros(3)
    q_d, v_d, a_d = np.full(3, 0.1), np.zeros(3), np.zeros(3)  # 0.1 rad: beyond the 0.04 rad range
    u = {n: make_reading(n, robot).compute(q, v, q_d, v_d, a_d)[0] for n in READINGS}
    ctpd = ComputedTorquePD(robot).compute(q, v, q_d, v_d, a_d)[0]
    # saturated acceleration reading: far less than ct-pd's 625 * 0.1; the position reading keeps Kp e
    assert abs(u["acceleration"][0]) < 0.5 * abs(ctpd[0])
    assert abs(u["acceleration"][0]) < abs(u["position"][0]) < abs(ctpd[0])
    assert u["degrees"][0] == pytest.approx(ctpd[0], rel=0.05)  # 0.1 rad = 5.7°, the interior


def test_degree_gains_scale_errors_in_degrees_and_millimetres() -> None:
    g = degree_gains()
    assert g.error.tolist() == pytest.approx([180 / math.pi, 180 / math.pi, 1000.0])


def test_batched_equals_single(robot: Robot) -> None:
    rng = np.random.default_rng(3)
    args = [rng.uniform(-0.2, 0.2, (4, 3)) for _ in range(5)]
    for ctrl in (FuzzyVelocityCorrection(robot), FuzzyPositionCorrection(robot)):
        tau, u = ctrl.compute(*args)
        for i in range(4):
            t1, u1 = ctrl.compute(*(a[i] for a in args))
            assert np.allclose(tau[i], t1, rtol=1e-10, atol=1e-10) and np.allclose(u[i], u1)


def test_bad_readings_are_refused(robot: Robot) -> None:
    with pytest.raises(ParameterError, match=r"zeta > 0\.5"):
        FuzzyVelocityCorrection(robot, zeta=0.5)
    with pytest.raises(ParameterError, match="omega must be"):
        FuzzyPositionCorrection(robot, omega=-1.0)
    with pytest.raises(ParameterError, match="unknown reading"):
        make_reading("jerk", robot)


@pytest.mark.parametrize("name", ["velocity", "position", "degrees"])
def test_reading_tracks_and_describes_itself(robot: Robot, name: str) -> None:
    ctrl = make_reading(name, robot)
    assert isinstance(ctrl, FuzzyComputedTorque) and ctrl.describe()["reading"] == name
    m = tracking_metrics(simulate(robot, ctrl, ThesisTrajectory(), 1.5))
    assert 1e-4 < m.max_abs_position_error < 0.012  # the start-up transient, as for fuzzy-ct
    assert m.steady_max_abs_position_error < 1e-3
