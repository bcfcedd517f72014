"""Tracking metrics of a run and the comparison with the thesis and its references.

The thesis (ch. 4) reports a maximum tracking error of 0.012 for its TSK controller, against
0.1 for ref. [1] (ANNIT2FL, Shahin et al. 2011) and 0.2 (position) / 0.1 (velocity) for
ref. [4] (St. Joseph's 2005). It does not state units; for the revolute joints they read as
[rad], for the prismatic joint as [m].
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .result import SimulationResult

__all__ = [
    "REFERENCE_ERRORS",
    "STEADY_FROM",
    "BatchMetrics",
    "JointMetrics",
    "MetricAccumulator",
    "TrackingMetrics",
    "tracking_metrics",
]

STEADY_FROM = 1.0
"""Start of the "steady" window in [s]: metrics over t ≥ 1 s exclude the start-up transient."""

REFERENCE_ERRORS: dict[str, tuple[float, float | None]] = {
    "thesis TSK (ch. 4)": (0.012, None),
    "ref. [1] ANNIT2FL": (0.1, None),
    "ref. [4] fuzzy position control": (0.2, 0.1),
}
"""Published max position error and (where given) max velocity error, thesis ch. 4."""

Array = NDArray[np.float64]


@dataclass(frozen=True)
class BatchMetrics:
    """Per-robot, per-joint tracking metrics over the control samples of a run.

    Each is ``(B, n)`` in SI units (rad or m, rad/s or m/s, N·m or N).

    ``steady_max_abs_position_error`` covers t ≥ ``steady_from``; it is NaN where that window
    holds no sample (``steady_samples`` is then 0), never 0. ``diverged`` is ``(B,)``: robots
    whose state ran away (only with ``on_divergence="mark"``); their error metrics are ``inf``.
    """

    max_abs_position_error: Array
    rms_position_error: Array
    steady_max_abs_position_error: Array
    max_abs_velocity_error: Array
    rms_velocity_error: Array
    max_abs_torque: Array
    diverged: NDArray[np.bool_]
    steady_samples: NDArray[np.intp]


class MetricAccumulator:
    """The one definition of the tracking metrics, accumulated block by block.

    :func:`~scara_pin.sim.batch.simulate_batch` feeds it online (memory flat in the number of
    steps); :func:`tracking_metrics` feeds it a whole recorded run in one block. Both give
    :class:`BatchMetrics`.

    Parameters
    ----------
    batch, joints : int
        Number of robots B and joints n.
    steady_from : float
        Start of the steady window in [s].
    """

    def __init__(self, batch: int, joints: int, steady_from: float = STEADY_FROM) -> None:
        self.steady_from = float(steady_from)
        shape = (batch, joints)
        self._e_max, self._e_sq, self._e_steady = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        self._de_max, self._de_sq, self._tau_max = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        self._block_max = np.empty(shape)
        self._work = np.empty((0, *shape))  # reused between updates: no page faults per block
        self._count = 0
        self._steady = 0

    def update(self, t: Array, e: Array, de: Array, tau: Array) -> None:
        """Add samples at times ``t`` ``(L,)``: errors e = q_d - q, ė and efforts, each ``(L, B, n)``.

        Sums of squares are added sample after sample onto the running totals (a reduction
        over the leading axis adds whole rows in order), so the bits depend neither on the
        number of robots nor on how the samples are split into blocks.
        """
        L = t.size
        if self._work.shape[0] < L + 1:
            self._work = np.empty((L + 1, *self._e_max.shape))
        work = self._work[: L + 1]
        terms, block = work[1:], self._block_max
        steady = t >= self.steady_from
        for x, peak, squares in ((e, self._e_max, self._e_sq), (de, self._de_max, self._de_sq)):
            np.abs(x, out=terms)
            np.max(terms, axis=0, out=block)
            np.maximum(peak, block, out=peak)
            if x is e and steady.any():
                part = block if steady.all() else terms[steady].max(axis=0)
                np.maximum(self._e_steady, part, out=self._e_steady)
            work[0] = squares
            np.multiply(x, x, out=terms)
            np.add.reduce(work, axis=0, out=squares)
        np.abs(tau, out=terms)
        np.maximum(self._tau_max, np.max(terms, axis=0, out=block), out=self._tau_max)
        self._count += L
        self._steady += int(steady.sum())

    def result(self, diverged: NDArray[np.bool_] | None = None) -> BatchMetrics:
        """Return the metrics so far; robots flagged in ``diverged`` get ``inf`` errors."""
        B = self._e_max.shape[0]
        dead = np.zeros(B, dtype=bool) if diverged is None else np.asarray(diverged, dtype=bool)
        n = max(self._count, 1)

        def mark(x: Array) -> Array:
            return np.where(dead[:, None], np.inf, x)

        steady = self._e_steady if self._steady else np.full_like(self._e_steady, np.nan)
        return BatchMetrics(
            max_abs_position_error=mark(self._e_max),
            rms_position_error=mark(np.sqrt(self._e_sq / n)),
            steady_max_abs_position_error=mark(steady),
            max_abs_velocity_error=mark(self._de_max),
            rms_velocity_error=mark(np.sqrt(self._de_sq / n)),
            max_abs_torque=self._tau_max.copy(),
            diverged=dead,
            steady_samples=np.full(B, self._steady, dtype=np.intp),
        )


@dataclass(frozen=True)
class JointMetrics:
    """Per-joint tracking metrics (SI units: rad or m, rad/s or m/s, N·m or N).

    ``steady_max_abs_position_error`` is NaN when the run has no sample at t ≥ ``steady_from``.
    """

    name: str
    max_abs_position_error: float
    rms_position_error: float
    max_abs_velocity_error: float
    rms_velocity_error: float
    steady_max_abs_position_error: float
    max_abs_torque: float
    effort_limit: float


@dataclass(frozen=True)
class TrackingMetrics:
    """Metrics of one run; ``to_dict()`` is the ``scara-pin track --json`` object."""

    scenario: str
    controller: str
    joints: tuple[JointMetrics, ...]
    steady_from: float = STEADY_FROM
    steady_samples: int = 0

    @classmethod
    def from_batch(
        cls,
        metrics: BatchMetrics,
        i: int,
        *,
        joint_names: Sequence[str],
        effort_limit: ArrayLike,
        scenario: str,
        controller: str,
        steady_from: float = STEADY_FROM,
    ) -> TrackingMetrics:
        """Row ``i`` of a :class:`BatchMetrics` (the same numbers, per joint)."""
        lim = np.broadcast_to(np.asarray(effort_limit, dtype=np.float64), (len(joint_names),))
        m = metrics
        joints = tuple(
            JointMetrics(
                name=str(name),
                max_abs_position_error=float(m.max_abs_position_error[i, j]),
                rms_position_error=float(m.rms_position_error[i, j]),
                max_abs_velocity_error=float(m.max_abs_velocity_error[i, j]),
                rms_velocity_error=float(m.rms_velocity_error[i, j]),
                steady_max_abs_position_error=float(m.steady_max_abs_position_error[i, j]),
                max_abs_torque=float(m.max_abs_torque[i, j]),
                effort_limit=float(lim[j]),
            )
            for j, name in enumerate(joint_names)
        )
        return cls(scenario, controller, joints, steady_from, int(m.steady_samples[i]))

    @property
    def steady_window_note(self) -> str | None:
        """Why the steady metrics are NaN, or None when the window holds samples."""
        if self.steady_samples:
            return None
        return (
            f"no sample at t ≥ {self.steady_from:g} s (the run is shorter): the steady-window "
            "metrics are undefined (NaN / null), not 0"
        )

    @property
    def max_abs_position_error(self) -> float:
        """Largest position error over joints and the whole run."""
        return max(j.max_abs_position_error for j in self.joints)

    @property
    def steady_max_abs_position_error(self) -> float:
        """Largest position error over joints for t ≥ ``steady_from`` (NaN: empty window)."""
        return max(j.steady_max_abs_position_error for j in self.joints) if self.steady_samples else math.nan

    @property
    def within_effort_limits(self) -> bool:
        """True if no joint ever commanded more than its effort limit (after saturation)."""
        return all(j.max_abs_torque <= j.effort_limit for j in self.joints)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (the documented ``--json`` schema)."""
        return {
            "scenario": self.scenario,
            "controller": self.controller,
            "joints": [
                {k: v for k, v in asdict(j).items() if k != "steady_max_abs_position_error"}
                for j in self.joints
            ],
            "steady_from": self.steady_from,
            "steady_samples": self.steady_samples,
            "steady_max_abs_position_error": [j.steady_max_abs_position_error for j in self.joints],
            "steady_window_note": self.steady_window_note,
        }


def tracking_metrics(
    result: SimulationResult, *, effort_limit: ArrayLike | None = None, steady_from: float = STEADY_FROM
) -> TrackingMetrics:
    """Compute per-joint metrics of ``result`` (with :class:`MetricAccumulator`).

    Parameters
    ----------
    result : SimulationResult
        The run.
    effort_limit : array_like, optional
        Effort limits [N·m, N·m, N]; defaults to the plant's, from the result's metadata.
    steady_from : float
        Start of the steady window in [s].
    """
    n = len(result.joint_names)
    acc = MetricAccumulator(1, n, steady_from)
    acc.update(
        result.t, (result.q_d - result.q)[:, None], (result.v_d - result.v)[:, None], result.tau[:, None]
    )
    if effort_limit is None:
        effort_limit = result.metadata.get("plant", {}).get("effort_limit", [np.inf] * n)
    meta = result.metadata
    described = meta.get("controller", {})
    reading = described.get("reading")  # fuzzy-ct under another reading of its FLC (control.readings)
    controller = str(described.get("kind", "?")) + (f" ({reading} reading)" if reading else "")
    return TrackingMetrics.from_batch(
        acc.result(),
        0,
        joint_names=result.joint_names,
        effort_limit=effort_limit,
        scenario=str(meta.get("scenario", "?")),
        controller=controller,
        steady_from=steady_from,
    )
