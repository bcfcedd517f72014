"""Batch rollouts: B robots advanced together, one vectorised controller call per step.

:func:`simulate_batch` runs the same loop as :func:`scara_pin.simulation.simulate` (same
zero-order hold, saturation, semi-implicit Euler step) for B robots at once: the controller
sees ``(B, 3)`` arrays (gains may differ per robot, ``(B, 3)``), plants that share parameters
are advanced by one ``pinocchio.abaInParallel`` call, and metrics are accumulated online so
that ``record="metrics"`` keeps memory independent of the number of steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .control import Controller
from .exceptions import ParameterError, SimulationDivergedError
from .metrics import STEADY_FROM
from .result import SimulationResult
from .robot import WORLD, Robot
from .simulation import RUNAWAY_SPEED_FACTOR, _noise, _steps, metadata
from .trajectory import Trajectory

__all__ = ["BatchMetrics", "BatchResult", "simulate_batch"]

Array = NDArray[np.float64]
Record = Literal["full", "decimated", "metrics"]


@dataclass(frozen=True)
class BatchMetrics:
    """Per-robot, per-joint tracking metrics of a batch, each ``(B, 3)`` (SI units).

    ``diverged`` is ``(B,)``: robots whose state ran away (only with
    ``on_divergence="mark"``); their metrics are ``inf``.
    """

    max_abs_position_error: Array
    rms_position_error: Array
    steady_max_abs_position_error: Array
    max_abs_velocity_error: Array
    max_abs_torque: Array
    diverged: Array


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Outcome of :func:`simulate_batch`.

    Attributes
    ----------
    t : ndarray, shape (M,)
        Recorded times in [s] (all steps, every ``decimate``-th, or none for metrics only).
    q, v, tau, u : ndarray, shape (B, M, 3), or None
        Recorded states, efforts and corrections (``None`` with ``record="metrics"``).
    q_d, v_d : ndarray, shape (M, 3), or None
        Desired motion at the recorded times (shared by all robots).
    metrics : BatchMetrics
        Accumulated over every step, whatever is recorded.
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
            If the batch kept metrics only.
        """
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


_MIN_PARALLEL = 8
"""Smallest group of identical plants advanced by one ``abaInParallel`` call (measured)."""


def _groups(plants: Sequence[Robot]) -> list[tuple[Robot, int | slice | NDArray[np.intp]]]:
    """Robots sharing parameters, so that one abaInParallel call advances each group.

    A group is indexed by an ``int`` (one robot: a plain ``pin.aba`` call, no pool; groups
    smaller than :data:`_MIN_PARALLEL` are split into such), a ``slice`` (contiguous robots:
    views, no copies) or an index array.
    """
    index: dict[Any, list[int]] = {}
    first: dict[Any, Robot] = {}
    for i, r in enumerate(plants):
        index.setdefault(r.params, []).append(i)
        first.setdefault(r.params, r)
    out: list[tuple[Robot, int | slice | NDArray[np.intp]]] = []
    for key, rows in index.items():
        if len(rows) < _MIN_PARALLEL:  # a pool call costs more than a few plain ones
            out += [(first[key], i) for i in rows]
        elif rows == list(range(rows[0], rows[-1] + 1)):
            out.append((first[key], slice(rows[0], rows[-1] + 1)))
        else:
            out.append((first[key], np.asarray(rows, dtype=np.intp)))
    return out


def simulate_batch(
    plants: Robot | Sequence[Robot],
    controller: Controller,
    trajectory: Trajectory,
    duration: float,
    dt: float = 1e-3,
    *,
    batch: int | None = None,
    noise_std: ArrayLike | None = None,
    seed: int = 0,
    record: Record = "full",
    decimate: int = 10,
    on_divergence: Literal["raise", "mark"] = "raise",
) -> BatchResult:
    """Run B closed loops in lockstep.

    Parameters
    ----------
    plants : Robot or sequence of Robot
        One plant shared by all robots, or one per robot (different payloads, masses, ...).
    controller : Controller
        Called once per sample with ``(B, 3)`` arrays; its gains may be ``(B, 3)``.
    trajectory : Trajectory
        Desired motion (the same for every robot). Robots start at rest at q_d(0).
    duration, dt : float
        Simulated time and integration step in [s].
    batch : int, optional
        B when ``plants`` is a single robot (default 1).
    noise_std, seed
        Sensor noise as in :func:`~scara_pin.simulation.simulate`, independent per robot.
    record : {"full", "decimated", "metrics"}
        Keep every step, every ``decimate``-th step, or only the metrics (memory then does
        not grow with the number of steps).
    decimate : int
        Recording stride for ``record="decimated"``.
    on_divergence : {"raise", "mark"}
        Raise :class:`SimulationDivergedError`, or freeze the diverged robot and flag it.
    """
    if isinstance(plants, Robot):
        group = [plants] * (batch if batch is not None else 1)
    else:
        group = list(plants)
        if batch is not None and batch != len(group):
            raise ParameterError(f"batch={batch} but {len(group)} plants were given")
    B = len(group)
    if B < 1:
        raise ParameterError("simulate_batch needs at least one robot")
    if record not in ("full", "decimated", "metrics") or on_divergence not in ("raise", "mark"):
        raise ParameterError("record must be full|decimated|metrics and on_divergence raise|mark")
    if int(decimate) < 1:
        raise ParameterError(f"decimate must be >= 1, got {decimate!r}")
    stride = {"full": 1, "decimated": int(decimate), "metrics": 0}[record]
    n, hold = _steps(duration, dt, controller.period)
    t = np.arange(n + 1, dtype=np.float64) * dt
    q_d, v_d, a_d = trajectory(t)
    noise = _noise(noise_std)
    rng = np.random.default_rng(seed)
    groups = _groups(group)
    limit = np.stack([r.effort_limit for r in group])
    vmax = RUNAWAY_SPEED_FACTOR * np.stack([r.velocity_limit for r in group])

    kept = np.arange(0, n + 1, stride) if stride else np.arange(0)
    rec = {k: np.empty((B, kept.size, 3)) for k in ("q", "v", "tau", "u")} if stride else {}
    e_max, e_sq, e_steady, de_max, tau_max = (np.zeros((B, 3)) for _ in range(5))
    alive = np.ones(B, dtype=bool)
    any_dead = False
    q = np.tile(q_d[0], (B, 1))
    v = np.zeros((B, 3))
    tau = u = np.zeros((B, 3))
    err, acc = np.empty((B, 3)), np.empty((B, 3))
    neg_limit, trip = -limit, float(vmax.min())
    single = groups[0][0] if len(groups) == 1 and not isinstance(groups[0][1], int) else None
    pools = {id(p): pin.ModelPool(p.model, p.threads) for p, i in groups if not isinstance(i, int)}
    out = {
        id(p): np.empty((len(range(B)[i]) if isinstance(i, slice) else len(i), 3))
        for p, i in groups
        if not isinstance(i, int)
    }
    viscous, coulomb = (np.stack(c) for c in zip(*(r.friction_coefficients for r in group), strict=True))
    compute = controller.compute
    controller.reset(B)
    steady = t >= STEADY_FROM
    for k in range(n + 1):
        if k % hold == 0:
            if noise is None:
                tau_cmd, u = compute(q, v, q_d[k], v_d[k], a_d[k])
            else:
                qm, vm = q + rng.normal(0.0, noise[0], (B, 3)), v + rng.normal(0.0, noise[1], (B, 3))
                tau_cmd, u = compute(qm, vm, q_d[k], v_d[k], a_d[k])
            tau = np.minimum(np.maximum(tau_cmd, neg_limit), limit)
            if any_dead:
                tau[~alive] = 0.0
        np.subtract(q_d[k], q, out=err)
        np.abs(err, out=err)
        np.maximum(e_max, err, out=e_max)
        if steady[k]:
            np.maximum(e_steady, err, out=e_steady)
        err *= err
        e_sq += err
        np.subtract(v_d[k], v, out=err)
        np.abs(err, out=err)
        np.maximum(de_max, err, out=de_max)
        np.abs(tau, out=err)
        np.maximum(tau_max, err, out=tau_max)
        if stride and k % stride == 0:
            j = k // stride
            rec["q"][:, j], rec["v"][:, j], rec["tau"][:, j], rec["u"][:, j] = q, v, tau, u
        if k == n:
            break
        if single is not None:
            a = single.forward_dynamics(q, v, tau, check=False)
        else:  # several plants: friction for all at once, then one ABA call per group
            tau_net = tau - (viscous * v + coulomb * np.sign(v))
            a = acc
            for plant, idx in groups:
                if isinstance(idx, int):
                    a[idx] = pin.aba(plant.model, plant.data, q[idx], v[idx], tau_net[idx], WORLD)
                else:
                    qg, vg, tg = (np.ascontiguousarray(x[idx]).T for x in (q, v, tau_net))
                    pin.abaInParallel(plant.threads, pools[id(plant)], qg, vg, tg, out[id(plant)].T)
                    a[idx] = out[id(plant)]
        if any_dead:
            a[~alive] = 0.0
        a *= dt
        v += a
        np.multiply(v, dt, out=err)
        q += err
        if not np.abs(v).max() < trip:  # cheap, NaN-safe; the per-robot test only when it trips
            bad = alive & ~(np.all(np.abs(v) < vmax, axis=1) & np.all(np.isfinite(q), axis=1))
            if bad.any():
                i = int(np.argmax(bad))
                if on_divergence == "raise":
                    raise SimulationDivergedError(
                        f"robot {i} of the batch diverged at t = {t[k + 1]:.4g} s: q = {q[i].tolist()}, "
                        f"q̇ = {v[i].tolist()}; lower the gains or pass on_divergence='mark'"
                    )
                alive &= ~bad
                any_dead = True
                q[bad], v[bad] = np.nan_to_num(q[bad]), 0.0
    dead = ~alive
    metrics = BatchMetrics(
        max_abs_position_error=np.where(dead[:, None], np.inf, e_max),
        rms_position_error=np.where(dead[:, None], np.inf, np.sqrt(e_sq / (n + 1))),
        steady_max_abs_position_error=np.where(dead[:, None], np.inf, e_steady),
        max_abs_velocity_error=np.where(dead[:, None], np.inf, de_max),
        max_abs_torque=tau_max,
        diverged=dead,
    )
    base = metadata(
        group[0],
        controller,
        trajectory,
        dt=dt,
        duration=duration,
        integrator="euler",
        seed=seed,
        noise_std=None if noise is None else [noise[0].tolist(), noise[1].tolist()],
    )
    metas = [
        base | {"plant": {f: getattr(r.params, f) for f in r.params.__dataclass_fields__}, "batch_index": i}
        for i, r in enumerate(group)
    ]
    return BatchResult(
        t=t[kept],
        q=rec.get("q"),
        v=rec.get("v"),
        tau=rec.get("tau"),
        u=rec.get("u"),
        q_d=q_d[kept] if stride else None,
        v_d=v_d[kept] if stride else None,
        metrics=metrics,
        joint_names=group[0].joint_names,
        metadata=metas,
    )
