"""What one row of a sweep means physically, and one chunk of rows run as batched rollouts.

:func:`run_chunk` is the unit of work a sweep hands to an executor (in-process, a process
pool, a Dask worker): it turns each row's variables into a plant and gains G1-G9
(:func:`row_plant`, :func:`row_gains`), runs one :func:`~scara_pin.sim.batch.simulate_batch` per
scenario in the chunk with ``record="metrics"`` (memory flat in the number of steps), and
returns the output columns in the chunk's row order. Metrics are per robot and bit-identical
whatever the batch size or the Pinocchio thread count (tested), so a row's result does not
depend on which chunk or worker ran it. :func:`rollouts` is the same batch run for explicit
plants and gains (used by :mod:`scara_pin.sweep.tuning`).

A spec of a generic arm (``robot`` / ``urdf``) runs the same loop with that arm as the
controller's model, plants from :func:`scara_pin.model.arms.arm_variant`, gains for its n
joints, and returns :func:`output_columns` of n joints.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from ..control.controllers import ARM_ERROR_RANGE, FuzzyComputedTorque, FuzzyGains
from ..core.exceptions import ParameterError, ScaraPinError, SweepError
from ..core.limits import check_count
from ..model.arm import Arm
from ..model.arms import arm_variant
from ..sim.batch import BatchResult, Record, simulate_batch
from ..sim.trajectory import Trajectory, arm_motion, scenario
from ..thesis.parameters import ScaraParameters
from ..thesis.robot import Robot, load_robot
from .spec import SweepSpec
from .variables import BANDWIDTH_DEFAULTS, DIRECT_GAINS, PLANT_VARIABLES, Value, bandwidth_variables

__all__ = [
    "METRICS",
    "OUTPUT_COLUMNS",
    "ChunkTask",
    "SweepError",
    "check_executor",
    "check_plants",
    "check_threads",
    "describe_row",
    "empty_outputs",
    "output_columns",
    "rollouts",
    "row_arm_plant",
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
"""Columns a chunk of the thesis arm returns: the gains G1-G9 used, per-joint metrics (SI units),
and summaries: ``max_error`` / ``steady_max_error`` (largest over joints, whole run / t ≥ 1 s),
``saturated`` (some joint reached its effort limit), ``diverged``."""

_GAIN_FIELDS = ("error", "rate", "output")


def output_columns(joints: int | None = None) -> tuple[str, ...]:
    """Return the output columns of an arm of ``joints`` joints (``None``: the thesis arm's).

    A generic arm's are ``error_gain_K``, ``rate_gain_K``, ``output_gain_K`` (the
    :class:`FuzzyGains` used, per joint K = 1..n), ``<metric>_K`` and the summaries of
    :data:`OUTPUT_COLUMNS`.
    """
    if joints is None:
        return OUTPUT_COLUMNS
    ks = range(1, joints + 1)
    return (
        *(f"{f}_gain_{j}" for f in _GAIN_FIELDS for j in ks),
        *(f"{m}_{j}" for m in METRICS for j in ks),
        *OUTPUT_COLUMNS[-4:],
    )


def empty_outputs(n: int, joints: int | None = None) -> dict[str, NDArray[Any]]:
    """Return zeroed :func:`output_columns` for ``n`` rows (bool flags, float64 otherwise)."""
    return {
        c: np.zeros(n, dtype=bool if c in ("saturated", "diverged") else np.float64)
        for c in output_columns(joints)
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


def row_arm_plant(row: Mapping[str, Value], nominal: Arm) -> Arm:
    """Return the plant of one row of a generic arm (:func:`~scara_pin.model.arms.arm_variant`).

    Raises
    ------
    ParameterError
        For values giving an invalid plant (e.g. a mass error <= -1 or a negative payload).
    """
    return arm_variant(
        nominal,
        float(row.get("mass_error", 0.0)),
        float(row.get("payload", 0.0)),
        viscous_scale=float(row.get("viscous_scale", 1.0)),
        coulomb_scale=float(row.get("coulomb_scale", 1.0)),
    )


def _bandwidth(joints: int | None, **kw: Any) -> FuzzyGains:
    """Return :meth:`FuzzyGains.from_bandwidth` for the thesis arm (``None``) or ``joints`` joints."""
    return (
        FuzzyGains.from_bandwidth(**kw) if joints is None else FuzzyGains.from_bandwidth(**kw, joints=joints)
    )


def row_gains(
    row: Mapping[str, Value], gain_sets: Mapping[str, FuzzyGains], joints: int | None = None
) -> FuzzyGains:
    """Return the gains of one row, ``(n,)`` each (G1-G9 for the thesis arm, ``joints=None``).

    A named set (``gains``), else :meth:`FuzzyGains.from_bandwidth` of the bandwidth
    variables (defaults for unset joints: ω = 25 rad/s, ζ = 1, the thesis arm's error range or
    :data:`~scara_pin.control.controllers.ARM_ERROR_RANGE` per joint of a generic arm); then
    ``G1``..``G9`` override single gains (thesis arm).

    Raises
    ------
    ParameterError
        For values giving invalid gains (e.g. a negative bandwidth).
    """
    n = 3 if joints is None else joints
    defaults = BANDWIDTH_DEFAULTS if joints is None else BANDWIDTH_DEFAULTS | {"error_range": ARM_ERROR_RANGE}
    if any(k in row for k in bandwidth_variables(joints)):
        kw: dict[str, Any] = {}
        for v in ("omega", "zeta", "error_range"):
            per = np.array(np.broadcast_to(np.asarray(defaults[v], dtype=np.float64), (n,)))
            if v in row:
                per[:] = float(row[v])
            for j in range(n):
                per[j] = float(row.get(f"{v}{j + 1}", per[j]))
            kw[v] = per
        base = _bandwidth(joints, **kw)
    else:
        name = str(row.get("gains", "default"))
        base = _bandwidth(joints) if name == "default" else gain_sets[name]
    parts = {f: np.array(getattr(base, f), dtype=np.float64) for f in _GAIN_FIELDS}
    for g, (f, j) in DIRECT_GAINS.items():
        if g in row:
            parts[f][j] = float(row[g])
    return FuzzyGains(**parts)


def stack_gains(gains: Sequence[FuzzyGains]) -> FuzzyGains:
    """Return per-robot gains ``(B, n)`` from B gain sets ``(n,)``."""
    return FuzzyGains(*(np.stack([getattr(g, f) for g in gains]) for f in _GAIN_FIELDS))


def check_threads(threads: object) -> int | None:
    """Return ``threads``, Pinocchio threads per dynamics call: ``None`` (the default) or an integer >= 1.

    Raises
    ------
    ParameterError
        For anything else (0, a negative number, a float, a bool, a string).
    """
    return None if threads is None else check_count("threads", threads)


def check_executor(executor: object) -> Executor | None:
    """Return ``executor`` if it is ``None`` (run in this process) or a :class:`concurrent.futures.Executor`.

    Raises
    ------
    ParameterError
        For anything else, e.g. a ``distributed.Client`` itself (give ``client.get_executor()``).
    """
    if executor is not None and not isinstance(executor, Executor):
        raise ParameterError(
            f"executor must be None (run in this process) or a concurrent.futures.Executor, e.g. "
            f"ProcessPoolExecutor() or distributed.Client(...).get_executor(); got {type(executor).__name__}"
        )
    return executor


def check_plants(plants: object, nominal: ScaraParameters | Arm | None) -> tuple[Any, ...]:
    """Return ``plants`` as a tuple: one or more plants of the arm ``nominal`` models.

    Raises
    ------
    ParameterError
        If ``plants`` is empty or not a sequence, or if ``nominal`` is an arm and a plant is
        not an arm of its joints, or ``nominal`` is not an arm and a plant is not a
        :class:`~scara_pin.thesis.parameters.ScaraParameters`.
    """
    if isinstance(plants, str | bytes) or not isinstance(plants, Sequence):
        raise ParameterError(f"plants must be a sequence of plants, got {type(plants).__name__}")
    if not plants:
        raise ParameterError("plants is empty: give at least one plant")
    if isinstance(nominal, Arm):
        if not all(isinstance(p, Arm) and p.nv == nominal.nv for p in plants):
            raise ParameterError(
                f"with an arm as nominal, every plant must be an Arm of its {nominal.nv} joints "
                "(e.g. scara_pin.model.arms.arm_variant(nominal, payload=1.0))"
            )
    elif not all(isinstance(p, ScaraParameters) for p in plants):
        raise ParameterError(
            "plants of the thesis arm are ScaraParameters; for arm plants give nominal=the arm"
        )
    return tuple(plants)


def rollouts(
    plants: Sequence[ScaraParameters] | Sequence[Arm],
    gains: FuzzyGains,
    trajectory: Trajectory,
    duration: float,
    dt: float = 1e-3,
    *,
    nominal: ScaraParameters | Arm | None = None,
    threads: int | None = None,
    record: Record = "metrics",
) -> BatchResult:
    """Run the thesis loop for B plants with per-robot gains in lockstep (diverged robots marked).

    Parameters
    ----------
    plants : sequence of ScaraParameters, or of Arm
        One plant per robot (equal parameters share one Pinocchio model and dynamics call):
        thesis-arm parameters, or arms of ``nominal``'s joints when ``nominal`` is an arm.
    gains : FuzzyGains
        ``(B, n)`` (or ``(n,)``, shared) gains of :class:`FuzzyComputedTorque` (G1-G9 for the
        thesis arm).
    trajectory : Trajectory
        Desired motion.
    duration, dt : float
        Simulated time and step in [s].
    nominal : ScaraParameters or Arm, optional
        The controller's model of the arm (default: ``ScaraParameters()``, the thesis arm).
    threads : int, optional
        Pinocchio threads per batched dynamics call (default: the :class:`Robot` default; for
        arm plants it is set on them); 1 in worker processes avoids oversubscribing the
        cores. Results do not depend on it.
    record : {"metrics", "decimated", "full"}
        What :func:`~scara_pin.sim.batch.simulate_batch` keeps besides the metrics.

    Raises
    ------
    ParameterError
        For no plants, if ``nominal`` is an arm and a plant is not an arm of its joints, or the
        reverse, or for ``threads`` other than ``None`` or an integer >= 1.
    """
    every = check_plants(plants, nominal)
    threads = check_threads(threads)
    if isinstance(nominal, Arm):
        arms: list[Arm] = list(every)
        for arm in arms:
            arm.threads = threads or arm.threads
        controller = FuzzyComputedTorque(nominal, gains)
        return simulate_batch(arms, controller, trajectory, duration, dt, record=record, on_divergence="mark")
    params: list[ScaraParameters] = list(every)
    robots: dict[ScaraParameters, Robot] = {}
    for p in params:
        if p not in robots:
            robots[p] = load_robot(params=p)
            robots[p].threads = threads or robots[p].threads
    controller = FuzzyComputedTorque(load_robot(params=nominal or ScaraParameters()), gains)
    return simulate_batch(
        [robots[p] for p in params], controller, trajectory, duration, dt, record=record, on_divergence="mark"
    )


@dataclass(frozen=True)
class ChunkTask:
    """One chunk of a sweep: its row numbers, their input columns (same order) and the spec."""

    rows: NDArray[np.int64]
    inputs: dict[str, NDArray[Any]]
    spec: SweepSpec
    threads: int | None = None


def run_chunk(task: ChunkTask) -> dict[str, NDArray[Any]]:
    """Run one chunk; return ``rows`` (its row numbers) and :func:`output_columns`, in chunk order.

    Raises
    ------
    SweepError
        Naming every row of the chunk that gives an invalid plant or gains. Rollouts that
        diverge are not errors: their errors are ``inf`` and ``diverged`` is True.
    """
    spec, n = task.spec, task.rows.size
    joints = spec.joints
    nominal = None if joints is None else spec.nominal()
    rows = [{k: v[i].item() for k, v in task.inputs.items()} for i in range(n)]
    sets = dict(spec.gain_sets)
    arm_plants: dict[tuple[Value | None, ...], Arm] = {}  # rows of one plant share one arm

    def plant_of(row: Mapping[str, Value]) -> ScaraParameters | Arm:
        if nominal is None:
            return row_plant(row)
        key = tuple(row.get(k) for k in PLANT_VARIABLES)
        if key not in arm_plants:
            arm_plants[key] = row_arm_plant(row, nominal)
        return arm_plants[key]

    plants, gains, failed = [], [], []
    for r, row in zip(task.rows.tolist(), rows, strict=True):
        try:
            plants.append(plant_of(row))
            gains.append(row_gains(row, sets, joints))
        except ScaraPinError as e:
            failed.append((r, row, f"{type(e).__name__}: {e}"))
    if failed:
        numbers, inputs, reasons = zip(*failed, strict=True)
        text = "; ".join(f"{describe_row(r, row)}: {why}" for r, row, why in failed)
        raise SweepError(text, numbers, inputs, reasons)
    out = {"rows": task.rows} | empty_outputs(n, joints)
    if joints is None:
        for g, (f, j) in DIRECT_GAINS.items():
            out[g] = np.array([getattr(x, f)[j] for x in gains])
    else:
        for f in _GAIN_FIELDS:
            for j in range(joints):
                out[f"{f}_gain_{j + 1}"] = np.array([getattr(x, f)[j] for x in gains])
    names = [str(row.get("scenario", spec.scenario)) for row in rows]
    for name in dict.fromkeys(names):
        idx = np.array([i for i, s in enumerate(names) if s == name], dtype=np.intp)
        if nominal is None:
            trajectory = scenario(name, ScaraParameters())
        else:
            trajectory = arm_motion(nominal, name, *spec.motion, duration=spec.duration)
        m = rollouts(
            cast(Any, [plants[i] for i in idx]),
            stack_gains([gains[i] for i in idx]),
            trajectory,
            spec.duration,
            spec.dt,
            nominal=nominal,
            threads=task.threads,
        ).metrics
        for metric in METRICS:
            for j in range(joints or 3):
                out[f"{metric}_{j + 1}"][idx] = getattr(m, metric)[:, j]
        out["max_error"][idx] = m.max_abs_position_error.max(axis=1)
        out["steady_max_error"][idx] = m.steady_max_abs_position_error.max(axis=1)
        limits = np.array([plants[i].effort_limit for i in idx])
        out["saturated"][idx] = np.any(m.max_abs_torque >= limits, axis=1)
        out["diverged"][idx] = m.diverged
    return out
