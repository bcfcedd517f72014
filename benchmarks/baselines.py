"""Baselines the benchmark compares against, written the straightforward way on purpose.

- :func:`numpy_tsk`: the thesis FIS as a plain numpy ``(B, 5, 5)`` formulation (every rule
  evaluated, min-AND, weighted average), the "straightforward numpy" peer of DESIGN.md;
- :func:`fuzzylite_engines`: one pyfuzzylite engine per joint, loaded from our FLL;
- :func:`naive_thesis_run`: the thesis closed loop written the obvious way: per step, the
  three fuzzylite engines, ``pin.rnea`` for the computed torque and ``pin.aba`` for the plant.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from scara_pin.control.controllers import FuzzyGains
from scara_pin.fuzzy.tsk import THESIS_OUTPUT_CONSTANTS, thesis_fis
from scara_pin.sim.trajectory import ThesisTrajectory
from scara_pin.thesis.robot import Robot

_CENTRES = np.linspace(-90.0, 90.0, 5)
_RULES = np.clip(np.add.outer(np.arange(5), np.arange(5)) - 2, 0, 4)
_Z = np.asarray(THESIS_OUTPUT_CONSTANTS)[_RULES]


def numpy_tsk(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Thesis FIS, all 25 rules: memberships (B, 5), min over (B, 5, 5), weighted average."""
    m1 = np.clip(1.0 - np.abs(np.clip(x1, -90, 90)[:, None] - _CENTRES) / 45.0, 0.0, 1.0)
    m2 = np.clip(1.0 - np.abs(np.clip(x2, -90, 90)[:, None] - _CENTRES) / 45.0, 0.0, 1.0)
    w = np.minimum(m1[:, :, None], m2[:, None, :])
    return (w * _Z).sum(axis=(1, 2)) / w.sum(axis=(1, 2))


def fuzzylite_engines(n: int) -> list[Any]:
    """``n`` pyfuzzylite engines of the thesis FIS, from our FLL export."""
    import fuzzylite as fl

    fl.lib.abs_tolerance = 0.0
    return [fl.FllImporter().from_string(thesis_fis().to_fll()) for _ in range(n)]


def fuzzylite_eval(engine: Any, e: float, de: float) -> float:
    """One evaluation of a pyfuzzylite engine (the documented input/process/output cycle)."""
    engine.input_variable("error").value = e
    engine.input_variable("d_error").value = de
    engine.process()
    return float(engine.output_variable("position").value)


def naive_thesis_run(robot: Robot, duration: float, dt: float = 1e-3) -> np.ndarray:
    """The thesis loop with per-joint fuzzylite engines, ``pin.rnea`` and ``pin.aba`` per step."""
    engines = fuzzylite_engines(3)
    gains = FuzzyGains.from_bandwidth()
    traj = ThesisTrajectory()
    model, data, p = robot.model, robot.data, robot.params
    n = np.square(p.gear_ratio)
    fv, fc = n * np.asarray(p.viscous_friction), np.asarray(p.gear_ratio) * np.asarray(p.coulomb_friction)
    steps = round(duration / dt)
    q, _, _ = traj(0.0)
    q = q.copy()
    v = np.zeros(3)
    limit = np.asarray(p.effort_limit)
    history = np.empty((steps + 1, 3))
    for k in range(steps + 1):
        history[k] = q
        qd, vd, ad = traj(k * dt)
        u = np.empty(3)
        for j in range(3):
            x1 = gains.error[j] * (qd[j] - q[j])
            x2 = gains.rate[j] * (vd[j] - v[j])
            u[j] = gains.output[j] * fuzzylite_eval(engines[j], x1, x2)
        friction = fv * v + fc * np.sign(v)
        tau = np.clip(pin.rnea(model, data, q, v, ad + u) + friction, -limit, limit)
        a = pin.aba(model, data, q, v, tau - friction)
        v = v + a * dt
        q = q + v * dt
    return history
