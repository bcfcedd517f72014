"""Tracking metrics of a run and the comparison with the thesis and its references.

The thesis (ch. 4) reports a maximum tracking error of 0.012 for its TSK controller, against
0.1 for ref. [1] (ANNIT2FL, Shahin et al. 2011) and 0.2 (position) / 0.1 (velocity) for
ref. [4] (St. Joseph's 2005). It does not state units; for the revolute joints they read as
[rad], for the prismatic joint as [m].
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .result import SimulationResult

__all__ = [
    "REFERENCE_ERRORS",
    "STEADY_FROM",
    "JointMetrics",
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


@dataclass(frozen=True)
class JointMetrics:
    """Per-joint tracking metrics (SI units: rad or m, rad/s or m/s, N·m or N)."""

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

    @property
    def max_abs_position_error(self) -> float:
        """Largest position error over joints and the whole run."""
        return max(j.max_abs_position_error for j in self.joints)

    @property
    def steady_max_abs_position_error(self) -> float:
        """Largest position error over joints for t ≥ ``steady_from``."""
        return max(j.steady_max_abs_position_error for j in self.joints)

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
            "steady_max_abs_position_error": [j.steady_max_abs_position_error for j in self.joints],
        }


def tracking_metrics(
    result: SimulationResult, *, effort_limit: ArrayLike | None = None, steady_from: float = STEADY_FROM
) -> TrackingMetrics:
    """Compute per-joint metrics of ``result``.

    Parameters
    ----------
    result : SimulationResult
        The run.
    effort_limit : array_like, optional
        Effort limits [N·m, N·m, N]; defaults to the plant's, from the result's metadata.
    steady_from : float
        Start of the steady window in [s].
    """
    e = result.q_d - result.q
    de = result.v_d - result.v
    steady = result.t >= steady_from
    if effort_limit is None:
        effort_limit = result.metadata.get("plant", {}).get("effort_limit", [np.inf] * 3)
    lim = np.broadcast_to(np.asarray(effort_limit, dtype=np.float64), (3,))
    joints = tuple(
        JointMetrics(
            name=name,
            max_abs_position_error=float(np.abs(e[:, i]).max()),
            rms_position_error=float(np.sqrt(np.mean(e[:, i] ** 2))),
            max_abs_velocity_error=float(np.abs(de[:, i]).max()),
            rms_velocity_error=float(np.sqrt(np.mean(de[:, i] ** 2))),
            steady_max_abs_position_error=float(np.abs(e[steady, i]).max()) if steady.any() else float("nan"),
            max_abs_torque=float(np.abs(result.tau[:, i]).max()),
            effort_limit=float(lim[i]),
        )
        for i, name in enumerate(result.joint_names)
    )
    meta = result.metadata
    return TrackingMetrics(
        scenario=str(meta.get("scenario", "?")),
        controller=str(meta.get("controller", {}).get("kind", "?")),
        joints=joints,
        steady_from=steady_from,
    )
