"""What one row of a sweep means physically, and one chunk of rows run as batched rollouts.

:func:`run_chunk` is the unit of work a sweep hands to an executor (in-process, a process
pool, a Dask worker): it turns each row's variables into a plant and gains G1-G9
(:func:`row_plant`, :func:`row_gains`), runs one :func:`~scara_pin.sim.batch.simulate_batch` per
scenario in the chunk with ``record="metrics"`` (memory flat in the number of steps), and
returns the output columns in the chunk's row order. Metrics are per robot and bit-identical
whatever the batch size or the Pinocchio thread count (tested), so a row's result does not
depend on which chunk or worker ran it. :func:`rollouts` is the same batch run for explicit
plants and gains (used by :mod:`scara_pin.sweep.tuning`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..control.controllers import FuzzyComputedTorque, FuzzyGains
from ..core.exceptions import ScaraPinError, SweepError
from ..sim.batch import BatchResult, Record, simulate_batch
from ..sim.trajectory import Trajectory, scenario
from ..thesis.parameters import ScaraParameters
from ..thesis.robot import Robot, load_robot
from .spec import SweepSpec
from .variables import BANDWIDTH_DEFAULTS, BANDWIDTH_VARIABLES, DIRECT_GAINS, Value

__all__ = [
    "METRICS",
    "OUTPUT_COLUMNS",
    "ChunkTask",
    "SweepError",
    "describe_row",
    "empty_outputs",
    "rollouts",
    "row_gains",
    "row_plant",
    "run_chunk",
    "stack_gains",
]

METRICS = (
    "max_abs_position_error",
    "rms_position_error",
    "steady_max_abs_position_error",
    "max_abs_velocity_error",
    "max_abs_torque",
)
"""Per-joint metrics of :class:`~scara_pin.sim.batch.BatchMetrics`, columns ``<metric>_1`` .. ``_3``."""

OUTPUT_COLUMNS: tuple[str, ...] = (
    *sorted(DIRECT_GAINS),
    *(f"{m}_{j}" for m in METRICS for j in (1, 2, 3)),
    "max_error",
    "steady_max_error",
    "saturated",
    "diverged",
)
"""Columns a chunk returns: the gains G1-G9 used, per-joint metrics (SI units), and summaries:
``max_error`` / ``steady_max_error`` (largest over joints, whole run / t ≥ 1 s), ``saturated``
(some joint reached its effort limit), ``diverged``."""


def empty_outputs(n: int) -> dict[str, NDArray[Any]]:
    """Return zeroed :data:`OUTPUT_COLUMNS` for ``n`` rows (bool flags, float64 otherwise)."""
    return {
        c: np.zeros(n, dtype=bool if c in ("saturated", "diverged") else np.float64) for c in OUTPUT_COLUMNS
    }


def describe_row(row: int, inputs: Mapping[str, Value]) -> str:
    """Return ``"row 17 (payload=1.0, gains='tuned')"``."""
    return f"row {row} ({', '.join(f'{k}={v!r}' for k, v in inputs.items())})"


def row_plant(row: Mapping[str, Value]) -> ScaraParameters:
    """Return the plant parameters of one row (order: :mod:`scara_pin.sweep.variables`).

    Raises
    ------
    ParameterError
        For values giving an invalid plant (e.g. a non-positive mass).
    """
    masses: dict[str, Any] = {k: float(row[k]) for k in ("m1", "m2", "m3") if k in row}
    p = replace(ScaraParameters(), **masses)
    p = p.with_mass_error(float(row.get("mass_error", 0.0))).with_payload(float(row.get("payload", 0.0)))
    scaled = {"viscous_scale": "viscous_friction", "coulomb_scale": "coulomb_friction"}
    friction: dict[str, Any] = {
        f: tuple(float(row[k]) * x for x in getattr(p, f)) for k, f in scaled.items() if k in row
    }
    return replace(p, **friction)


def row_gains(row: Mapping[str, Value], gain_sets: Mapping[str, FuzzyGains]) -> FuzzyGains:
    """Return the gains G1-G9 of one row, ``(3,)`` each.

    A named set (``gains``), else :meth:`FuzzyGains.from_bandwidth` of the bandwidth
    variables (defaults for unset joints); then ``G1``..``G9`` override single gains.

    Raises
    ------
    ParameterError
        For values giving invalid gains (e.g. a negative bandwidth).
    """
    if any(k in row for k in BANDWIDTH_VARIABLES):
        kw: dict[str, Any] = {}
        for v in ("omega", "zeta", "error_range"):
            per = np.array(np.broadcast_to(np.asarray(BANDWIDTH_DEFAULTS[v], dtype=np.float64), (3,)))
            if v in row:
                per[:] = float(row[v])
            for j in range(3):
                per[j] = float(row.get(f"{v}{j + 1}", per[j]))
            kw[v] = per
        base = FuzzyGains.from_bandwidth(**kw)
    else:
        name = str(row.get("gains", "default"))
        base = FuzzyGains.from_bandwidth() if name == "default" else gain_sets[name]
    parts = {f: np.array(getattr(base, f), dtype=np.float64) for f in ("error", "rate", "output")}
    for g, (f, j) in DIRECT_GAINS.items():
        if g in row:
            parts[f][j] = float(row[g])
    return FuzzyGains(**parts)


def stack_gains(gains: Sequence[FuzzyGains]) -> FuzzyGains:
    """Return per-robot gains ``(B, 3)`` from B gain sets ``(3,)``."""
    return FuzzyGains(*(np.stack([getattr(g, f) for g in gains]) for f in ("error", "rate", "output")))


def rollouts(
    plants: Sequence[ScaraParameters],
    gains: FuzzyGains,
    trajectory: Trajectory,
    duration: float,
    dt: float = 1e-3,
    *,
    nominal: ScaraParameters | None = None,
    threads: int | None = None,
    record: Record = "metrics",
) -> BatchResult:
    """Run the thesis loop for B plants with per-robot gains in lockstep (diverged robots marked).

    Parameters
    ----------
    plants : sequence of ScaraParameters
        One plant per robot (equal parameters share one Pinocchio model and dynamics call).
    gains : FuzzyGains
        ``(B, 3)`` (or ``(3,)``, shared) gains G1-G9 of :class:`FuzzyComputedTorque`.
    trajectory : Trajectory
        Desired motion.
    duration, dt : float
        Simulated time and step in [s].
    nominal : ScaraParameters, optional
        The controller's model of the arm (default: ``ScaraParameters()``).
    threads : int, optional
        Pinocchio threads per batched dynamics call (default: the :class:`Robot` default); 1
        in worker processes avoids oversubscribing the cores. Results do not depend on it.
    record : {"metrics", "decimated", "full"}
        What :func:`~scara_pin.sim.batch.simulate_batch` keeps besides the metrics.
    """
    robots: dict[ScaraParameters, Robot] = {}
    for p in plants:
        if p not in robots:
            robots[p] = load_robot(params=p)
            robots[p].threads = threads or robots[p].threads
    controller = FuzzyComputedTorque(load_robot(params=nominal or ScaraParameters()), gains)
    return simulate_batch(
        [robots[p] for p in plants], controller, trajectory, duration, dt, record=record, on_divergence="mark"
    )


@dataclass(frozen=True)
class ChunkTask:
    """One chunk of a sweep: its row numbers, their input columns (same order) and the spec."""

    rows: NDArray[np.int64]
    inputs: dict[str, NDArray[Any]]
    spec: SweepSpec
    threads: int | None = None


def run_chunk(task: ChunkTask) -> dict[str, NDArray[Any]]:
    """Run one chunk; return ``rows`` (its row numbers) and :data:`OUTPUT_COLUMNS`, in chunk order.

    Raises
    ------
    SweepError
        Naming every row of the chunk that gives an invalid plant or gains. Rollouts that
        diverge are not errors: their errors are ``inf`` and ``diverged`` is True.
    """
    spec, n = task.spec, task.rows.size
    rows = [{k: v[i].item() for k, v in task.inputs.items()} for i in range(n)]
    sets = dict(spec.gain_sets)
    plants, gains, failed = [], [], []
    for r, row in zip(task.rows.tolist(), rows, strict=True):
        try:
            plants.append(row_plant(row))
            gains.append(row_gains(row, sets))
        except ScaraPinError as e:
            failed.append((r, row, f"{type(e).__name__}: {e}"))
    if failed:
        numbers, inputs, reasons = zip(*failed, strict=True)
        text = "; ".join(f"{describe_row(r, row)}: {why}" for r, row, why in failed)
        raise SweepError(text, numbers, inputs, reasons)
    out = {"rows": task.rows} | empty_outputs(n)
    for g, (f, j) in DIRECT_GAINS.items():
        out[g] = np.array([getattr(x, f)[j] for x in gains])
    names = [str(row.get("scenario", spec.scenario)) for row in rows]
    for name in dict.fromkeys(names):
        idx = np.array([i for i, s in enumerate(names) if s == name], dtype=np.intp)
        trajectory = scenario(name, ScaraParameters())
        m = rollouts(
            [plants[i] for i in idx],
            stack_gains([gains[i] for i in idx]),
            trajectory,
            spec.duration,
            spec.dt,
            threads=task.threads,
        ).metrics
        for metric in METRICS:
            for j in range(3):
                out[f"{metric}_{j + 1}"][idx] = getattr(m, metric)[:, j]
        out["max_error"][idx] = m.max_abs_position_error.max(axis=1)
        out["steady_max_error"][idx] = m.steady_max_abs_position_error.max(axis=1)
        limits = np.array([plants[i].effort_limit for i in idx])
        out["saturated"][idx] = np.any(m.max_abs_torque >= limits, axis=1)
        out["diverged"][idx] = m.diverged
    return out
