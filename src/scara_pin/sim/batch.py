"""Batch rollouts: B robots advanced together, one vectorised controller call per sample.

:func:`simulate_batch` runs the stepping engine of :mod:`scara_pin.sim.stepping` for B robots at
once: the controller sees ``(B, 3)`` arrays (gains may differ per robot, ``(B, 3)``), plants
that share parameters are advanced by one ``pinocchio.abaInParallel`` call
(:class:`~scara_pin.sim.plant.Plant`), and metrics are accumulated online
(:class:`~scara_pin.sim.metrics.MetricAccumulator`), so that ``record="metrics"`` keeps memory
independent of the number of steps. :func:`~scara_pin.sim.simulation.simulate` is the batch of one.
"""

from __future__ import annotations

import contextlib
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib.metadata import version
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from threadpoolctl import threadpool_limits

from ..control.controllers import Controller
from ..core.arrays import as_joint_array, is_finite_number
from ..core.exceptions import ParameterError
from ..core.limits import check_count
from ..model.arm import Arm
from .metrics import STEADY_FROM, BatchMetrics
from .plant import Plant
from .result import SimulationResult
from .stepping import INTEGRATORS, Integrator, LoopOutput, run_loop
from .trajectory import Trajectory, desired_motion

__all__ = ["DEFAULT_DT", "DEFAULT_INTEGRATOR", "BatchResult", "Record", "simulate_batch"]

Array = NDArray[np.float64]
Record = Literal["full", "decimated", "metrics"]
"""What :func:`simulate_batch` records: every control sample, every ``decimate``-th, or metrics only."""

DEFAULT_INTEGRATOR: Integrator = "const-accel"
"""Substep scheme of :func:`simulate_batch` and :func:`~scara_pin.sim.simulation.simulate`. With
the friction events located it is within 0.1 % of the tight reference on max |e| and steady
max |e| of every joint of the thesis scenario at ``dt`` = 1 ms, for every controller (the
criterion is 2 %; ``scripts/convergence.py``, ``tests/test_convergence.py``). Errors that sit
on the dry-friction stiction floor (a few µrad after a point-to-point move) are sensitive to
the scheme: there use ``"rk4"`` (or ``"midpoint"``) and check with the script."""

DEFAULT_DT = 1e-3
"""Default integration substep in [s] (the default control period)."""


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Outcome of :func:`simulate_batch`.

    Attributes
    ----------
    t : ndarray, shape (M,)
        Recorded control-sample times in [s] (all, every ``decimate``-th, or none).
    q, v, tau, u : ndarray, shape (B, M, 3), or None
        Recorded states, efforts and corrections (``None`` with ``record="metrics"``).
    q_d, v_d : ndarray, shape (M, 3), or None
        Desired motion at the recorded times (shared by all robots).
    metrics : BatchMetrics
        Accumulated over every control sample, whatever is recorded.
    joint_names : tuple of str
        Joint names.
    metadata : list of dict
        One metadata dictionary per robot (as in :class:`SimulationResult`).
    """

    t: Array
    q: Array | None
    v: Array | None
    tau: Array | None
    u: Array | None
    q_d: Array | None
    v_d: Array | None
    metrics: BatchMetrics
    joint_names: tuple[str, ...]
    metadata: list[dict[str, Any]] = field(default_factory=list)

    @property
    def batch_size(self) -> int:
        """Number of robots B."""
        return int(self.metrics.max_abs_position_error.shape[0])

    def result(self, i: int) -> SimulationResult:
        """Return the recorded run of robot ``i`` as a :class:`SimulationResult`.

        Raises
        ------
        ParameterError
            If the batch kept metrics only, or ``i`` is not the index of one of its robots.
        """
        B = self.batch_size
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not -B <= i < B:
            raise ParameterError(f"robot index must be an integer in 0..{B - 1} (or -{B}..-1), got {i!r}")
        if self.q is None or self.v is None or self.tau is None or self.u is None:
            raise ParameterError(
                "this batch kept metrics only; run simulate_batch(..., record='full' or 'decimated')"
            )
        assert self.q_d is not None and self.v_d is not None
        return SimulationResult(
            self.t,
            self.q[i],
            self.v[i],
            self.q_d,
            self.v_d,
            self.tau[i],
            self.u[i],
            joint_names=self.joint_names,
            metadata=self.metadata[i],
        )


def noise_levels(noise_std: ArrayLike | None, n: int) -> tuple[Array, Array] | None:
    """Position and velocity noise levels from a scalar, ``(n,)`` (positions) or ``(2, n)``.

    Raises
    ------
    ParameterError
        Negative, non-finite or wrongly shaped levels.
    """
    if noise_std is None:
        return None
    try:
        arr = np.asarray(noise_std, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ParameterError(f"noise_std must be numbers, got {noise_std!r}") from e
    if arr.ndim == 0:
        arr = np.stack([np.full(n, float(arr)), np.zeros(n)])
    elif arr.shape == (n,):
        arr = np.stack([arr, np.zeros(n)])
    if arr.shape != (2, n) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ParameterError(
            f"noise_std must be finite, >= 0, and a scalar, ({n},) or (2, {n}); "
            f"got {np.asarray(noise_std).tolist()}"
        )
    if not arr.any():
        return None
    return arr[0].copy(), arr[1].copy()


def initial_state(
    q0: ArrayLike | None, v0: ArrayLike | None, batch: int, trajectory_start: Array
) -> tuple[Array, Array]:
    """Return initial ``(B, n)`` positions and velocities; default: at rest at q_d(0) (an assumption).

    ``q0``/``v0`` may be ``(n,)`` (shared) or ``(B, n)``.

    Raises
    ------
    StateError, ParameterError
        Bad shapes or non-finite values.
    """
    n = trajectory_start.shape[-1]
    out = []
    for x, name, default in ((q0, "q0", trajectory_start), (v0, "v0", np.zeros(n))):
        arr = default if x is None else as_joint_array(x, name, n=n, max_ndim=2)
        if arr.ndim == 2 and arr.shape[0] != batch:
            raise ParameterError(
                f"{name} has {arr.shape[0]} rows for a batch of {batch}: give ({n},) or ({batch}, {n})"
            )
        out.append(np.array(np.broadcast_to(arr, (batch, n)), dtype=np.float64))
    return out[0], out[1]


def metadata(robot: Arm, controller: Controller, trajectory: Trajectory, **extra: Any) -> dict[str, Any]:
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


def run_metadata(
    plants: Sequence[Arm], controller: Controller, trajectory: Trajectory, out: LoopOutput, **options: Any
) -> list[dict[str, Any]]:
    """One metadata dictionary per robot of a run (the plant's own parameters in each)."""
    base = metadata(plants[0], controller, trajectory, **options, engine=out.stats)
    return [
        base | {"plant": {f: getattr(r.params, f) for f in r.params.__dataclass_fields__}} for r in plants
    ]


def check_run(
    plants: Sequence[Arm], controller: Controller, trajectory: Trajectory, steady_from: float
) -> int:
    """Refuse, before a run, inputs that would fail in it or after it; return the joints n.

    Raises
    ------
    ParameterError
        A plant that is not an :class:`~scara_pin.model.arm.Arm`, plants of different joints, a
        controller that is not a :class:`Controller` or takes another number of joints, a
        trajectory that is not a :class:`Trajectory`, a ``steady_from`` that is not a finite
        time >= 0, or a controller or trajectory whose ``describe()`` (the result's metadata)
        is not finite JSON.
    """
    if not all(isinstance(r, Arm) for r in plants):
        bad = next(r for r in plants if not isinstance(r, Arm))
        raise ParameterError(
            f"a plant must be an arm (load_robot(), load_arm(...)), got {type(bad).__name__}"
        )
    names = plants[0].joint_names
    for r in plants:
        if r.joint_names != names:
            raise ParameterError(
                f"the plants of a batch must have the same joints: {list(names)} and {list(r.joint_names)}"
            )
    n = len(names)
    if not isinstance(controller, Controller):
        raise ParameterError(
            "controller must be a Controller (e.g. make_controller('fuzzy-ct', plant)), "
            f"got {type(controller).__name__}"
        )
    if controller.joints != n:
        raise ParameterError(
            f"the controller takes {controller.joints} joints but the plant has {n}: build it for this arm, "
            "e.g. make_controller('fuzzy-ct', plant) (a Controller subclass sets its `joints` attribute)"
        )
    if not isinstance(trajectory, Trajectory):
        raise ParameterError(
            f"trajectory must be a Trajectory (e.g. ThesisTrajectory(), JointSinusoid.around(...)), "
            f"got {type(trajectory).__name__}"
        )
    if not (is_finite_number(steady_from) and steady_from >= 0.0):
        raise ParameterError(f"steady_from must be a finite time >= 0 s, got {steady_from!r}")
    for what, described in (("controller", controller.describe), ("trajectory", trajectory.describe)):
        try:
            json.dumps(described(), allow_nan=False)
        except (TypeError, ValueError) as e:
            raise ParameterError(
                f"the {what}'s describe() must give finite JSON (it becomes the result's metadata): {e}"
            ) from e
    return n


def check_integrator(integrator: str) -> Integrator:
    """Return ``integrator`` if it names a scheme of :mod:`scara_pin.sim.stepping`."""
    if integrator not in INTEGRATORS:
        raise ParameterError(f"integrator must be one of {', '.join(INTEGRATORS)}, got {integrator!r}")
    return integrator  # type: ignore[return-value]


def simulate_batch(
    plants: Arm | Sequence[Arm],
    controller: Controller,
    trajectory: Trajectory,
    duration: float,
    dt: float = DEFAULT_DT,
    *,
    batch: int | None = None,
    q0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    noise_std: ArrayLike | None = None,
    seed: int = 0,
    integrator: Integrator = DEFAULT_INTEGRATOR,
    record: Record = "full",
    decimate: int = 10,
    on_divergence: Literal["raise", "mark"] = "raise",
    steady_from: float = STEADY_FROM,
    end_stops: bool = True,
) -> BatchResult:
    """Run B closed loops in lockstep.

    Parameters
    ----------
    plants : Arm (e.g. Robot) or sequence of Arm
        One plant shared by all robots, or one per robot (different payloads, masses, ...).
    controller : Controller
        Called once per sample with ``(B, n)`` arrays (``(n,)`` when B = 1); its gains may be
        ``(B, n)``. The desired motion q_d, q̇_d, q̈_d comes as ``(n,)`` rows, or, from 64
        robots (:data:`~scara_pin.core.arrays.TILE_MIN`), as read-only ``(B, n)`` arrays of
        equal rows.
    trajectory : Trajectory
        Desired motion (the same for every robot).
    duration, dt : float
        Simulated time and integration substep in [s].
    batch : int, optional
        B when ``plants`` is a single robot (default 1).
    q0, v0 : array_like, optional
        Initial state, ``(3,)`` for all robots or ``(B, 3)``; default at rest at q_d(0) (an
        assumption: the thesis gives no initial state).
    noise_std, seed
        Sensor noise as in :func:`~scara_pin.sim.simulation.simulate`; robot i has its own stream
        (``SeedSequence(seed, spawn_key=(i,))``), so its noise does not depend on B.
    integrator : {"euler", "rk4"}
        Substep scheme (:mod:`scara_pin.sim.stepping`).
    record : {"full", "decimated", "metrics"}
        Keep every control sample, every ``decimate``-th one, or only the metrics (memory then
        does not grow with the number of steps).
    decimate : int
        Recording stride for ``record="decimated"``.
    on_divergence : {"raise", "mark"}
        Raise :class:`~scara_pin.core.exceptions.SimulationDivergedError`, or freeze the diverged
        robot and flag it.
    steady_from : float
        Start of the steady metrics window in [s].
    end_stops : bool
        Joint end stops at the URDF position limits (default on): a joint reaching a limit
        stops there inelastically (q̇_j = 0) and stays while pushed into the stop; the
        contacts per joint are counted in ``metadata["engine"]["end_stop_contacts"]``. Off,
        joints move through their limits (the thesis has no stops).
    """
    if batch is not None:
        check_count("batch", batch, limit="batch_robots")
    if isinstance(plants, Arm):
        group = [plants] * (batch if batch is not None else 1)
    else:
        group = list(plants)
        if batch is not None and batch != len(group):
            raise ParameterError(f"batch={batch} but {len(group)} plants were given")
    B = len(group)
    if B < 1:
        raise ParameterError("simulate_batch needs at least one robot")
    n = check_run(group, controller, trajectory, steady_from)
    if record not in ("full", "decimated", "metrics"):
        raise ParameterError(f"record must be 'full', 'decimated' or 'metrics', got {record!r}")
    if on_divergence not in ("raise", "mark"):
        raise ParameterError(f"on_divergence must be 'raise' or 'mark', got {on_divergence!r}")
    if not isinstance(decimate, int | np.integer) or int(decimate) < 1:
        raise ParameterError(f"decimate must be an integer >= 1, got {decimate!r}")
    check_integrator(integrator)
    seed = check_count("seed", seed, minimum=0)  # numpy's SeedSequence takes integers >= 0 only
    stride = {"full": 1, "decimated": int(decimate), "metrics": 0}[record]
    start = desired_motion(trajectory, np.zeros(1), n)[0][0]
    q_init, v_init = initial_state(q0, v0, B, start)
    noise = noise_levels(noise_std, q_init.shape[1])
    # A batch's cores belong to Pinocchio's OpenMP threads: a BLAS library on threads of its own
    # (a controller's or an imported FIS's matrix products) would spin beside them and stall them
    # by scheduler ticks (measured 1.7x slower steps), so BLAS runs single-threaded meanwhile.
    with threadpool_limits(limits=1, user_api="blas") if B > 1 else contextlib.nullcontext():
        out = run_loop(
            Plant(group),
            controller,
            trajectory,
            duration,
            dt,
            q0=q_init,
            v0=v_init,
            noise=noise,
            seed=seed,
            integrator=integrator,
            stride=stride,
            on_divergence=on_divergence,
            steady_from=steady_from,
            end_stops=bool(end_stops),
        )
    metas = run_metadata(
        group,
        controller,
        trajectory,
        out,
        dt=dt,
        duration=duration,
        integrator=integrator,
        seed=seed,
        steady_from=steady_from,
        noise_std=None if noise is None else [noise[0].tolist(), noise[1].tolist()],
    )
    if B > 1:
        metas = [m | {"batch_index": i} for i, m in enumerate(metas)]
    q_d, v_d, _ = trajectory(out.t) if stride else (None, None, None)
    return BatchResult(
        t=out.t,
        q=out.q,
        v=out.v,
        tau=out.tau,
        u=out.u,
        q_d=q_d,
        v_d=v_d,
        metrics=out.metrics.result(out.diverged),
        joint_names=group[0].joint_names,
        metadata=metas,
    )
