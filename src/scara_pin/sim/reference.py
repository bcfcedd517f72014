"""A reference for the stepping engine: tight adaptive integration under the same zero-order hold.

:func:`simulate_reference` integrates the same plant (:class:`~scara_pin.sim.plant.Plant`: Pinocchio
ABA, set-valued dry friction) between the same control samples with SciPy's ``solve_ivp``
(DOP853, ``rtol`` 1e-10 by default) and locates every friction event with ``solve_ivp``'s own
event detection: a slipping joint's velocity reaching zero, and a stuck joint's holding force
reaching its dry-friction level F_c. It is slow (one ``solve_ivp`` call per control period and
event) and serves to check that the engine's metrics are converged
(``scripts/convergence.py``, ``tests/test_convergence.py``). Needs SciPy
(``pip install 'scara-pin[tune]'``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..control.controllers import Controller
from ..core.exceptions import MissingDependencyError, ParameterError
from ..thesis.robot import Robot
from .batch import check_run, initial_state, run_metadata
from .metrics import STEADY_FROM, MetricAccumulator, TrackingMetrics
from .plant import Plant
from .result import SimulationResult
from .stepping import LoopOutput, control_samples
from .trajectory import Trajectory, desired_motion

__all__ = ["CONVERGED_ABS", "CONVERGED_REL", "MetricAgreement", "agreement", "simulate_reference"]

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]


def simulate_reference(
    robot: Robot,
    controller: Controller,
    trajectory: Trajectory,
    duration: float,
    *,
    q0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    steady_from: float = STEADY_FROM,
) -> SimulationResult:
    """Run one closed loop with a tight adaptive integrator between the control samples.

    Parameters
    ----------
    robot, controller, trajectory, duration, q0, v0
        As for :func:`~scara_pin.sim.simulation.simulate` (no sensor noise, and no end stops:
        compare runs that stay inside the joints' stroke; one that leaves it is refused).
    rtol, atol : float
        Tolerances of ``solve_ivp`` (DOP853).
    steady_from : float
        Start of the steady metrics window in [s] (recorded in the metadata).

    Returns
    -------
    SimulationResult
        Samples at the control instants, like :func:`~scara_pin.sim.simulation.simulate`.

    Raises
    ------
    ParameterError
        If a joint leaves its position limits: the engine would stop it there (end stops),
        the reference has none, so the two would not be comparable.
    """
    try:
        from scipy.integrate import solve_ivp  # type: ignore[import-untyped]
    except ImportError as e:
        raise MissingDependencyError("simulate_reference needs SciPy: pip install 'scara-pin[tune]'") from e
    n = check_run([robot], controller, trajectory, steady_from)
    T = controller.period
    K, _ = control_samples(duration, T, T)
    t = np.arange(K + 1, dtype=np.float64) * T
    q_d, v_d, a_d = desired_motion(trajectory, t, n)
    plant = Plant([robot])
    q, v = initial_state(q0, v0, 1, q_d[0])
    stuck, d = plant.friction_modes(v)
    limit = plant.effort_limit[0]
    lower, upper = plant.position_lower[0], plant.position_upper[0]
    Q, V, TAU, U = (np.empty((K + 1, n)) for _ in range(4))
    controller.reset(None)
    events = 0
    for k in range(K + 1):
        tau_cmd, u = controller.compute(q[0], v[0], q_d[k], v_d[k], a_d[k])
        tau = np.clip(tau_cmd, -limit, limit)[None]
        Q[k], V[k], TAU[k], U[k] = q[0], v[0], tau[0], u
        if k == K:
            break
        t0, t1 = t[k], t[k + 1]
        while t1 - t0 > 1e-12 * T:
            tau_dry = plant.settle(q, v, tau, d, stuck)[1]

            def rhs(_t: float, x: Array, st: Mask = stuck, tau_dry: Array = tau_dry) -> Array:
                a = plant.acceleration(x[None, :n], x[None, n:], tau_dry, st)[0][0]
                return np.concatenate((x[n:], a))

            fns: list[Any] = []
            kinds: list[tuple[str, int]] = []
            for j in range(n):
                if stuck[0, j]:

                    def excess(
                        _t: float, x: Array, j: int = j, st: Mask = stuck, tau_dry: Array = tau_dry
                    ) -> float:
                        hold = plant.acceleration(x[None, :n], x[None, n:], tau_dry, st)[1]
                        assert hold is not None
                        return float(abs(hold[0, j]) - plant.coulomb[0, j])

                    excess.terminal, excess.direction = True, 1.0  # type: ignore[attr-defined]
                    fns.append(excess)
                    kinds.append(("release", j))
                elif d[0, j] != 0.0:  # slipping with dry friction (none: no velocity event)

                    def speed(_t: float, x: Array, j: int = j) -> float:
                        return float(x[n + j])

                    speed.terminal, speed.direction = True, -float(d[0, j])  # type: ignore[attr-defined]
                    fns.append(speed)
                    kinds.append(("stop", j))
            x0 = np.concatenate((q[0], v[0]))
            sol = solve_ivp(rhs, (t0, t1), x0, method="DOP853", rtol=rtol, atol=atol, events=fns)
            _check_stroke(sol.t, sol.y[:n], lower, upper, robot.joint_names)
            x = sol.y[:, -1]
            q[0], v[0] = x[:n], x[n:]
            t0 = float(sol.t[-1])
            if sol.status == 1:
                events += 1
                which = next(i for i, te in enumerate(sol.t_events) if te.size)
                kind, j = kinds[which]
                if kind == "stop":
                    v[0, j], d[0, j], stuck[0, j] = 0.0, 0.0, True
                else:
                    hold = plant.acceleration(q, v, plant.dry_adjusted(tau, d), stuck)[1]
                    assert hold is not None
                    stuck[0, j], d[0, j] = False, 1.0 if hold[0, j] > 0 else -1.0
    acc = MetricAccumulator(1, n, steady_from)
    out = LoopOutput(
        t=t,
        q=None,
        v=None,
        tau=None,
        u=None,
        kept=np.arange(K + 1),
        metrics=acc,
        diverged=np.zeros(1, dtype=bool),
        stats={"friction_events": events},
    )
    meta = run_metadata(
        [robot],
        controller,
        trajectory,
        out,
        dt=None,
        duration=duration,
        integrator=f"solve_ivp DOP853 rtol={rtol:g} atol={atol:g}",
        seed=None,
        steady_from=steady_from,
        noise_std=None,
    )[0]
    return SimulationResult(t, Q, V, q_d, v_d, TAU, U, joint_names=robot.joint_names, metadata=meta)


def _check_stroke(t: Array, q: Array, lower: Array, upper: Array, names: tuple[str, ...]) -> None:
    """Refuse a reference run whose positions ``q`` (n, samples) leave [``lower``, ``upper``]."""
    outside = (q < lower[:, None]) | (q > upper[:, None])
    if outside.any():
        j, i = (int(x) for x in np.argwhere(outside)[0])
        raise ParameterError(
            f"joint '{names[j]}' leaves its stroke [{lower[j]:.6g}, {upper[j]:.6g}] at t = {t[i]:.6g} s "
            f"(q = {q[j, i]:.6g}): the reference has no end stops, so it is not comparable with the "
            "engine there; compare runs that stay inside the stroke, or the engine with end_stops=False"
        )


CONVERGED_REL = 0.02
"""Relative agreement with the reference that counts as converged (2 %)."""

CONVERGED_ABS = 1e-7
"""Absolute agreement that counts as converged where the metric itself is tiny, in [rad] or [m]."""


@dataclass(frozen=True)
class MetricAgreement:
    """One metric of one joint: the engine's value, the reference's, and whether they agree."""

    joint: str
    metric: str
    value: float
    reference: float

    @property
    def deviation(self) -> float:
        """Absolute difference of the value and the reference, in the metric's unit ([rad] or [m])."""
        return abs(self.value - self.reference)

    @property
    def converged(self) -> bool:
        """Within :data:`CONVERGED_REL` of the reference, or :data:`CONVERGED_ABS` absolute."""
        return self.deviation <= max(CONVERGED_REL * abs(self.reference), CONVERGED_ABS)


def agreement(run: TrackingMetrics, reference: TrackingMetrics) -> list[MetricAgreement]:
    """Compare max |e| and steady max |e| per joint of a run with the reference run's."""
    out = []
    for a, b in zip(run.joints, reference.joints, strict=True):
        for metric in ("max_abs_position_error", "steady_max_abs_position_error"):
            out.append(MetricAgreement(a.name, metric, getattr(a, metric), getattr(b, metric)))
    return out
