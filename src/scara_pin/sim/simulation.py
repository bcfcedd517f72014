"""Closed-loop simulation of one robot on the Pinocchio plant.

:func:`simulate` is :func:`scara_pin.sim.batch.simulate_batch` for a batch of one: both run the
stepping engine of :mod:`scara_pin.sim.stepping` (zero-order hold at the controller's period,
effort saturation, substeps of ``dt`` with the dry-friction stick-slip events located,
sensor noise, divergence detection), so a row of a batch equals the single-robot run.
The plant is Pinocchio's ABA with friction (thesis eq. 2.51, friction A.45 corrected) on the
plant's own :class:`~scara_pin.thesis.robot.Robot`, which may differ from the controller's model
(payload, mass error); see :mod:`scara_pin.sim.plant`.
"""

from __future__ import annotations

from numpy.typing import ArrayLike

from ..control.controllers import Controller
from ..model.arm import Arm
from .batch import DEFAULT_DT, DEFAULT_INTEGRATOR, simulate_batch
from .metrics import STEADY_FROM
from .result import SimulationResult
from .stepping import Integrator
from .trajectory import Trajectory

__all__ = ["simulate"]


def simulate(
    robot: Arm,
    controller: Controller,
    trajectory: Trajectory,
    duration: float,
    dt: float = DEFAULT_DT,
    *,
    q0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    noise_std: ArrayLike | None = None,
    seed: int = 0,
    integrator: Integrator = DEFAULT_INTEGRATOR,
    steady_from: float = STEADY_FROM,
    end_stops: bool = True,
) -> SimulationResult:
    """Run one closed loop and record it at every control sample.

    Parameters
    ----------
    robot : Arm
        The plant (its parameters may differ from the controller's model).
    controller : Controller
        Control law, sampled every ``controller.period`` seconds (a multiple of ``dt``).
    trajectory : Trajectory
        Desired motion; q_d, q̇_d, q̈_d are evaluated analytically at the sample times.
    duration : float
        Simulated time in [s], a multiple of the controller's period.
    dt : float
        Integration substep in [s]; the period must be a whole multiple of it.
    q0, v0 : array_like, optional
        Initial state in [rad, rad, m] and [rad/s, rad/s, m/s]; defaults to rest at the
        desired start, q = q_d(0), q̇ = 0. The thesis gives no initial state: this default is
        an assumption of this package.
    noise_std : array_like, optional
        Standard deviation of zero-mean Gaussian sensor noise: a scalar or ``(3,)`` on
        positions only, or ``(2, 3)`` for positions [rad, rad, m] and velocities
        [rad/s, rad/s, m/s].
    seed : int
        Seed of the noise generator (robot 0's stream of a batch with the same seed).
    integrator : {"euler", "rk4"}
        Substep scheme (see :mod:`scara_pin.sim.stepping`); both locate the friction events.
    steady_from : float
        Start of the steady metrics window in [s] (recorded in the metadata).
    end_stops : bool
        Inelastic joint end stops at the URDF position limits (default on; see
        :func:`~scara_pin.sim.batch.simulate_batch`).

    Returns
    -------
    SimulationResult
        Samples at t = 0, T, ..., duration (T the controller's period).

    Raises
    ------
    ParameterError
        Bad duration, step, period, integrator or noise.
    SimulationDivergedError
        When the state becomes non-finite or runs away (speed above
        :data:`~scara_pin.sim.stepping.RUNAWAY_SPEED_FACTOR` × the speed limit).
    """
    batch = simulate_batch(
        robot,
        controller,
        trajectory,
        duration,
        dt,
        q0=q0,
        v0=v0,
        noise_std=noise_std,
        seed=seed,
        integrator=integrator,
        record="full",
        steady_from=steady_from,
        end_stops=end_stops,
    )
    return batch.result(0)
