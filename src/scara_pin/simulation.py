"""Closed-loop simulation of the Pinocchio plant: fixed step, zero-order-hold control.

The plant is Pinocchio's ABA with friction (thesis eq. 2.51, friction A.45 corrected) on the
plant's own :class:`~scara_pin.robot.Robot`, which may differ from the controller's model
(payload, mass error). Each step of length ``dt``:

1. every ``controller.period`` the controller reads the (optionally noisy) state and returns
   τ, saturated at the plant's effort limits and held until the next sample;
2. the state advances by semi-implicit ("symplectic") Euler, v ← v + a dt, q ← q + v dt, with
   a = ABA(q, v, τ - f(v)) (``integrator="euler"``, one ABA per step), or by classical RK4
   with τ held (``integrator="rk4"``, four ABA per step);
3. a non-finite or runaway state raises :class:`~scara_pin.exceptions.SimulationDivergedError`.
"""

from __future__ import annotations

import math
from importlib.metadata import version
from typing import Any, Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .arrays import as_joint_array
from .control import Controller
from .exceptions import ParameterError, SimulationDivergedError
from .limits import check_steps
from .result import SimulationResult
from .robot import WORLD, Robot
from .trajectory import Trajectory

__all__ = ["simulate"]

Array = NDArray[np.float64]
Integrator = Literal["euler", "rk4"]

RUNAWAY_SPEED_FACTOR = 50.0
"""A joint faster than this multiple of its speed limit counts as diverged."""


def _steps(duration: float, dt: float, period: float) -> tuple[int, int]:
    if not (math.isfinite(duration) and duration > 0.0):
        raise ParameterError(f"duration must be a positive number of seconds, got {duration!r}")
    if not (math.isfinite(dt) and dt > 0.0):
        raise ParameterError(f"dt must be a positive number of seconds, got {dt!r}")
    check_steps(duration / dt, f"a run of {duration:g} s at dt = {dt:g} s")
    n = round(duration / dt)
    hold = round(period / dt)
    if hold < 1 or abs(hold * dt - period) > 1e-9 * period:
        raise ParameterError(f"the controller period {period} s must be a whole multiple of dt = {dt} s")
    if abs(n * dt - duration) > 1e-9 * duration:
        raise ParameterError(f"duration {duration} s must be a whole multiple of dt = {dt} s")
    return n, hold


def _noise(noise_std: ArrayLike | None) -> tuple[Array, Array] | None:
    """Position and velocity noise levels from a scalar, ``(3,)`` (positions) or ``(2, 3)``."""
    if noise_std is None:
        return None
    arr = np.asarray(noise_std, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.stack([np.full(3, float(arr)), np.zeros(3)])
    elif arr.shape == (3,):
        arr = np.stack([arr, np.zeros(3)])
    if arr.shape != (2, 3) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ParameterError(
            "noise_std must be finite, >= 0, and a scalar, (3,) or (2, 3); "
            f"got {np.asarray(noise_std).tolist()}"
        )
    return arr[0].copy(), arr[1].copy()


def metadata(robot: Robot, controller: Controller, trajectory: Trajectory, **extra: Any) -> dict[str, Any]:
    """Describe a run: plant parameters, controller, trajectory, versions and options."""
    p = robot.params
    return {
        "plant": {k: getattr(p, k) for k in p.__dataclass_fields__},
        "controller": controller.describe(),
        "trajectory": trajectory.describe(),
        "scenario": trajectory.name,
        "versions": {pkg: version(pkg) for pkg in ("scara-pin", "pin", "numpy")},
        **extra,
    }


def simulate(
    robot: Robot,
    controller: Controller,
    trajectory: Trajectory,
    duration: float,
    dt: float = 1e-3,
    *,
    q0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    noise_std: ArrayLike | None = None,
    seed: int = 0,
    integrator: Integrator = "euler",
) -> SimulationResult:
    """Run one closed loop and record it at every step.

    Parameters
    ----------
    robot : Robot
        The plant (its parameters may differ from the controller's model).
    controller : Controller
        Control law, sampled every ``controller.period`` seconds (a multiple of ``dt``).
    trajectory : Trajectory
        Desired motion; q_d, q̇_d, q̈_d are evaluated analytically at the sample times.
    duration : float
        Simulated time in [s], a multiple of ``dt``.
    dt : float
        Integration step in [s].
    q0, v0 : array_like, optional
        Initial state; defaults to rest at the desired start, q = q_d(0), q̇ = 0 (thesis).
    noise_std : array_like, optional
        Standard deviation of zero-mean Gaussian sensor noise: ``(3,)`` on positions only, or
        ``(2, 3)`` for positions [rad, rad, m] and velocities [rad/s, rad/s, m/s].
    seed : int
        Seed of the noise generator.
    integrator : {"euler", "rk4"}
        Semi-implicit Euler (one ABA per step) or RK4 with the torque held.

    Returns
    -------
    SimulationResult
        Samples at t = 0, dt, ..., duration (N + 1 of them).

    Raises
    ------
    ParameterError
        Bad duration, step, period or noise.
    SimulationDivergedError
        When the state becomes non-finite or runs away (speed above
        :data:`RUNAWAY_SPEED_FACTOR` × the speed limit).
    """
    if integrator not in ("euler", "rk4"):
        raise ParameterError(f"integrator must be 'euler' or 'rk4', got {integrator!r}")
    n, hold = _steps(duration, dt, controller.period)
    t = np.arange(n + 1, dtype=np.float64) * dt
    q_d, v_d, a_d = trajectory(t)
    noise = _noise(noise_std)
    rng = np.random.default_rng(seed)
    model, data = robot.model, robot.data
    fv, fc = robot.friction_coefficients
    limit = robot.effort_limit
    neg_limit = -limit
    vmax = RUNAWAY_SPEED_FACTOR * robot.velocity_limit
    # one cheap test per step (a dot product, NaN-safe); the per-joint test runs only when it trips
    trip = float(np.min(vmax)) ** 2

    def accel(qq: Array, vv: Array, tt: Array) -> Array:
        return np.asarray(pin.aba(model, data, qq, vv, tt - fv * vv - fc * np.sign(vv), WORLD))

    X, TAU, U = np.empty((n + 1, 6)), np.empty((n + 1, 3)), np.empty((n + 1, 3))
    x = np.empty(6)  # the state (q, v); q and v are views, updated in place
    q, v = x[:3], x[3:]
    q[:] = q_d[0] if q0 is None else as_joint_array(q0, "q0", max_ndim=1)
    v[:] = 0.0 if v0 is None else as_joint_array(v0, "v0", max_ndim=1)
    compute = controller.compute
    controller.reset()
    tau = u = np.zeros(3)
    for k in range(n + 1):
        X[k] = x
        if k % hold == 0:
            if noise is None:
                tau_cmd, u = compute(q, v, q_d[k], v_d[k], a_d[k])
            else:
                tau_cmd, u = compute(
                    q + rng.normal(0.0, noise[0]), v + rng.normal(0.0, noise[1]), q_d[k], v_d[k], a_d[k]
                )
            tau = np.minimum(np.maximum(tau_cmd, neg_limit), limit)
        TAU[k], U[k] = tau, u
        if k == n:
            break
        if integrator == "euler":
            a = accel(q, v, tau)
            a *= dt
            v += a
            q += v * dt
        else:
            k1v = accel(q, v, tau)
            v2 = v + 0.5 * dt * k1v
            k2v = accel(q + 0.5 * dt * v, v2, tau)
            v3 = v + 0.5 * dt * k2v
            k3v = accel(q + 0.5 * dt * v2, v3, tau)
            v4 = v + dt * k3v
            k4v = accel(q + dt * v3, v4, tau)
            q += dt / 6.0 * (v + 2 * v2 + 2 * v3 + v4)
            v += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if not x.dot(x) < trip and not (np.all(np.abs(v) < vmax) and np.all(np.isfinite(q))):
            raise SimulationDivergedError(
                f"simulation diverged at t = {t[k + 1]:.4g} s: q = {q.tolist()}, q̇ = {v.tolist()} "
                f"(speed limit × {RUNAWAY_SPEED_FACTOR:g} = {vmax.tolist()}); lower the gains, "
                "check the controller's model, or reduce dt"
            )
    meta = metadata(
        robot,
        controller,
        trajectory,
        dt=dt,
        duration=duration,
        integrator=integrator,
        noise_std=None if noise is None else [noise[0].tolist(), noise[1].tolist()],
        seed=seed,
    )
    return SimulationResult(
        t, X[:, :3], X[:, 3:], q_d, v_d, TAU, U, joint_names=robot.joint_names, metadata=meta
    )
