"""Terminal tables and JSON objects of tracking runs and model checks, every number with its unit.

Units come from the robot's joint types (a revolute joint moves in [rad], takes [N·m]; a
prismatic one in [m], takes [N]), never from joint positions in a list. No value is a
maximum over joints of different units: each joint has its row.

The thesis (ch. 4) reports its TSK controller's maximum tracking error as 0.012 and its
references' as 0.1 and 0.2, **without a unit**. These tables compare each joint with that
number read in the joint's own unit ([rad] for joints 1-2, [m] for joint 3): a reading, an
assumption of this package, said so in every comparison table.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.arrays import as_joint_array
from ..core.exceptions import ParameterError, StateError
from ..sim.metrics import REFERENCE_ERRORS, TrackingMetrics

if TYPE_CHECKING:
    from ..model.arm import Arm
    from ..model.model_checks import ModelCheckReport
    from ..thesis.validation import CrossCheckReport

__all__ = [
    "PRISMATIC",
    "REVOLUTE",
    "THESIS_UNIT_NOTE",
    "JointUnits",
    "comparison_table",
    "cross_check_table",
    "cross_check_units",
    "joint_units",
    "metric_table",
    "metrics_json",
    "model_check_table",
    "tuning_table",
]

THESIS_UNIT_NOTE = (
    "the thesis states no unit for 0.012, 0.1, 0.2: each joint is compared in its own unit "
    "(rad for revolute, m for prismatic joints), an assumed reading"
)
"""The caveat printed under every comparison with the published errors."""

_THESIS_ERROR = REFERENCE_ERRORS["thesis TSK (ch. 4)"][0]


@dataclass(frozen=True)
class JointUnits:
    """SI units of one joint's position, velocity and effort (e.g. ``rad``, ``rad/s``, ``N·m``)."""

    position: str
    velocity: str
    effort: str

    def to_dict(self) -> dict[str, str]:
        """``{"position": ..., "velocity": ..., "effort": ...}``."""
        return {"position": self.position, "velocity": self.velocity, "effort": self.effort}


REVOLUTE = JointUnits("rad", "rad/s", "N·m")
"""Units of a revolute joint."""

PRISMATIC = JointUnits("m", "m/s", "N")
"""Units of a prismatic joint."""


def joint_units(robot: Arm) -> tuple[JointUnits, ...]:
    """Units of each joint of ``robot``, from the Pinocchio joint types.

    Revolute joints (``JointModelR*``, ``RevoluteUnaligned``, unbounded ``RUB*``) give
    [rad, rad/s, N·m], prismatic ones (``JointModelP*``, ``PrismaticUnaligned``) [m, m/s, N].

    Raises
    ------
    ParameterError
        For a joint that is neither (spherical, free-flyer, ...): its unit is not one number.
    """
    from ..model.arm import Arm

    if not isinstance(robot, Arm):
        raise ParameterError(
            f"robot must be an Arm (load_robot() or load_arm(...)), got {type(robot).__name__}"
        )
    out = []
    for name, joint in zip(robot.joint_names, list(robot.model.joints)[1:], strict=True):
        kind = joint.shortname().removeprefix("JointModel")
        if kind.startswith(("R", "Revolute")) and joint.nv == 1:
            out.append(REVOLUTE)
        elif kind.startswith(("P", "Prismatic")) and joint.nv == 1:
            out.append(PRISMATIC)
        else:
            raise ParameterError(
                f"joint {name!r} is a {kind} joint: tables need revolute or prismatic joints"
            )
    return tuple(out)


def _check(m: object, units: object) -> None:
    """Refuse arguments that are not one run's metrics and one :class:`JointUnits` per joint."""
    if not isinstance(m, TrackingMetrics):
        raise ParameterError(
            f"need the TrackingMetrics of a run (tracking_metrics(result)), got {type(m).__name__}"
        )
    if not isinstance(units, Sequence) or not all(isinstance(u, JointUnits) for u in units):
        raise ParameterError(f"units must be a sequence of JointUnits (joint_units(robot)), got {units!r}")
    if len(units) != len(m.joints):
        raise ParameterError(f"need one JointUnits per joint ({len(m.joints)}), got {len(units)}")


def _name_width(m: TrackingMetrics) -> int:
    """Width of the joint column: the longest joint name plus two spaces, at least 8."""
    return max(8, *(len(j.name) + 2 for j in m.joints))


def _steady(x: float, width: int) -> str:
    """Format a steady-window error: ``n/a`` where the window holds no sample (NaN), never ``nan``.

    A diverged run's ``inf`` stays ``inf``, as in the other columns.
    """
    return f"{'n/a':>{width}}" if math.isnan(x) else f"{x:>{width}.3e}"


def _steady_note(runs: Sequence[TrackingMetrics]) -> list[str]:
    """Return the lines explaining ``n/a`` and ``inf`` under a table that shows them, or none."""
    values = [
        x
        for m in runs
        for j in m.joints
        for x in (j.max_abs_position_error, j.steady_max_abs_position_error, j.max_abs_velocity_error)
    ]
    notes = []
    if any(math.isnan(x) for x in values):
        steady_from = runs[0].steady_from
        notes.append(f"n/a: the run ends before its steady window (t ≥ {steady_from:g} s) holds a sample")
    if any(math.isinf(x) for x in values):
        notes.append("inf: the run diverged (its state ran away; simulate_batch(..., on_divergence='mark'))")
    return notes


def metric_table(m: TrackingMetrics, units: Sequence[JointUnits]) -> str:
    """Per-joint table of one run, each joint's values in its own units.

    Columns: max |e| and RMS e over the run and max |e| for t ≥ ``m.steady_from`` in the
    position unit, max |ė| in the velocity unit, max |τ| and the effort limit in the effort unit.
    The joint column is as wide as the longest joint name (UR5's ``shoulder_lift_joint``).
    """
    _check(m, units)
    ss = f"t≥{m.steady_from:g}s"
    w = _name_width(m)
    head = (
        f"{'joint':<{w}}{'max|e|':>11}{'rms e':>11}{f'max|e| {ss}':>14}  {'unit':<5}"
        f"{'max|ė|':>11}  {'unit':<6}{'max|τ|':>9}{'limit':>8}  unit"
    )
    rows = [head]
    for j, u in zip(m.joints, units, strict=True):
        rows.append(
            f"{j.name:<{w}}{j.max_abs_position_error:>11.3e}{j.rms_position_error:>11.3e}"
            f"{_steady(j.steady_max_abs_position_error, 14)}  {u.position:<5}"
            f"{j.max_abs_velocity_error:>11.3e}  {u.velocity:<6}"
            f"{j.max_abs_torque:>9.3g}{j.effort_limit:>8.3g}  {u.effort}"
        )
    return "\n".join(rows + _steady_note([m]))


def comparison_table(
    runs: Sequence[TrackingMetrics], units: Sequence[JointUnits], *, published: bool = True
) -> str:
    """Tabulate runs side by side, per joint, beside the published errors of the thesis and its references.

    One row per run and joint (never a maximum across joints of different units; runs of
    several scenarios are labelled with theirs) with a
    ``≤ 0.012`` verdict against the thesis; the published rows carry no unit because the
    thesis gives none (:data:`THESIS_UNIT_NOTE` is printed under the table).
    ``published=False`` leaves the thesis's figures out (for any arm other than the thesis
    arm, whose runs they do not describe): the runs alone, no verdict.
    """
    if not runs:
        raise ParameterError("comparison_table needs at least one run")
    for m in runs:
        _check(m, units)
    ss = f"t≥{runs[0].steady_from:g}s"
    w = max(_name_width(m) for m in runs)
    verdict_head = f"  ≤ {_THESIS_ERROR:g}?" if published else ""
    rows = [
        f"{'controller / source':<46}{'joint':<{w}}{'max|e|':>11}{f'max|e| {ss}':>14}  {'unit':<9}"
        f"{'max|ė|':>11}  {'unit':<9}{verdict_head}".rstrip()
    ]
    several = len({m.scenario for m in runs}) > 1
    for m in runs:
        label = f"{m.controller}{f' on {m.scenario}' if several else ''} (this run)"
        for j, u in zip(m.joints, units, strict=True):
            verdict = ("  yes" if j.max_abs_position_error <= _THESIS_ERROR else "  no") if published else ""
            rows.append(
                f"{label:<46}{j.name:<{w}}{j.max_abs_position_error:>11.3e}"
                f"{_steady(j.steady_max_abs_position_error, 14)}  {u.position:<9}"
                f"{j.max_abs_velocity_error:>11.3e}  {u.velocity:<9}{verdict}".rstrip()
            )
    if not published:
        return "\n".join(rows + _steady_note(runs))
    for name, (pos, vel) in REFERENCE_ERRORS.items():
        rows.append(
            f"{name + ' (published)':<46}{'all':<{w}}{pos:>11.3g}{'-':>14}  {'unstated':<9}"
            f"{(f'{vel:.3g}' if vel else '-'):>11}  {'unstated' if vel else '':<9}".rstrip()
        )
    rows.append(f"unit: {THESIS_UNIT_NOTE}")
    return "\n".join(rows + _steady_note(runs))


def tuning_table(
    before: Sequence[TrackingMetrics],
    after: Sequence[TrackingMetrics],
    units: Sequence[JointUnits],
    *,
    omega: ArrayLike,
    zeta: ArrayLike,
    error_range: ArrayLike,
) -> str:
    """Per-joint table of hand-set against tuned gains: one row per joint, for any number of joints.

    ``before`` and ``after`` hold the metrics of each plant the gains were tuned on; each joint
    shows its worst plant. Columns: max |e| for t ≥ ``steady_from`` in the position unit
    (``n/a`` where the runs end before that window, said under the table), max |τ| over the
    effort limit [-], then the tuned design values per joint: ω [rad/s], ζ [-] and the error
    range in the position unit (:meth:`~scara_pin.control.controllers.FuzzyGains.from_bandwidth`).
    """
    runs = (*before, *after)
    if not before or not after:
        raise ParameterError("tuning_table needs the metrics of at least one plant before and after")
    for m in runs:
        _check(m, units)
    design = {}
    for name, values in (("omega", omega), ("zeta", zeta), ("error_range", error_range)):
        try:
            design[name] = as_joint_array(values, name, n=len(units), max_ndim=1)
        except StateError as e:
            raise ParameterError(f"tuning_table: {e}") from e
    w = max(_name_width(m) for m in runs)

    def worst(ms: Sequence[TrackingMetrics], value: Any) -> Any:
        return np.max([[value(j) for j in m.joints] for m in ms], axis=0)

    steady = [worst(ms, lambda j: j.steady_max_abs_position_error) for ms in (before, after)]
    ratio = [worst(ms, lambda j: j.max_abs_torque / j.effort_limit) for ms in (before, after)]
    ss = f"t≥{before[0].steady_from:g}s"

    rows = [
        f"{'':<{w}}{'':<6}{f'max|e| {ss} (worst plant)':^24}  {'max|τ|/limit [-]':^18}  tuned design values",
        f"{'joint':<{w}}{'unit':<6}{'hand-set':>12}{'tuned':>12}  {'hand-set':>9}{'tuned':>9}"
        f"  {'ω [rad/s]':>9}{'ζ [-]':>8}{'error range':>13}",
    ]
    for k, (j, u) in enumerate(zip(before[0].joints, units, strict=True)):
        rows.append(
            f"{j.name:<{w}}{u.position:<6}{_steady(steady[0][k], 12)}{_steady(steady[1][k], 12)}"
            f"  {ratio[0][k]:>9.3f}{ratio[1][k]:>9.3f}"
            f"  {design['omega'][k]:>9.2f}{design['zeta'][k]:>8.3f}{design['error_range'][k]:>13.4g}"
        )
    if any(np.isnan(s).any() for s in steady):
        rows.append(f"n/a: the runs end before the steady window ({ss}); tune with --duration above it")
    if any(np.isinf(s).any() for s in steady):
        rows.append("inf: a run diverged (its state ran away)")
    return "\n".join(rows)


def metrics_json(
    m: TrackingMetrics, units: Sequence[JointUnits], *, published: bool = True
) -> dict[str, Any]:
    """``m.to_dict()`` with units: each joint object gets ``units`` and the thesis comparison.

    Every number carries a unit: per joint ``units`` (position, velocity, effort) and
    ``thesis_comparison`` (the published 0.012, its unit ``null`` as in the thesis, the reading
    used, and whether the joint's max |e| is within it); at the top level ``steady_from_unit``
    and ``steady_max_abs_position_error_units``, one per joint. ``published=False`` (any arm
    other than the thesis arm) leaves out ``thesis_comparison`` and ``thesis_unit_note``.
    """
    _check(m, units)
    out = m.to_dict()
    for joint, u in zip(out["joints"], units, strict=True):
        joint["units"] = u.to_dict()
    out["steady_from_unit"] = "s"
    out["steady_max_abs_position_error_units"] = [u.position for u in units]
    if not published:
        return out
    for joint, metrics, u in zip(out["joints"], m.joints, units, strict=True):
        joint["thesis_comparison"] = {
            "published_max_abs_position_error": _THESIS_ERROR,
            "published_unit": None,
            "read_as": u.position,
            "within": metrics.max_abs_position_error <= _THESIS_ERROR,
        }
    out["thesis_unit_note"] = THESIS_UNIT_NOTE
    return out


_CROSS_CHECK_UNITS = {
    "link_transforms": "- (rotation), m (translation)",
    "frame_transforms": "- (rotation), m (translation)",
    "forward_kinematics": "- (rotation), m (translation)",
    "end_effector_position": "m",
    "end_effector_rotation": "-",
    "link_mass_matrix": "kg·m², kg·m, kg",
    "mass_matrix": "kg·m², kg·m, kg",
    "coriolis_centrifugal": "N·m, N",
    "gravity": "N·m, N",
    "inverse_kinematics": "rad, m",
    "yourdfpy_fk": "- (rotation), m (translation)",
}
"""Units of the entries of each cross-checked quantity (revolute entries first)."""


def cross_check_units() -> dict[str, str]:
    """Units of the entries of each quantity of :func:`~scara_pin.thesis.validation.cross_check`."""
    return dict(_CROSS_CHECK_UNITS)


def cross_check_table(report: CrossCheckReport) -> str:
    """Tabulate the closed form (corrected | printed) vs Pinocchio: max abs errors with units.

    Deviating entries are 1-based, as the thesis and ``docs/errata.md`` number them
    (``(1, 2)`` is D12); the JSON report keeps Python's 0-based indices.
    """
    lines = [
        f"{'quantity':<24}{'corrected':>12}{'printed':>12}  {'unit':<31}deviating entries (printed, 1-based)"
    ]
    for name, err in report.corrected.items():
        pr = report.printed.get(name)
        dev = ", ".join(
            "(" + ", ".join(str(i + 1) for i in entry) + ")"
            for entry in report.printed_deviations.get(name, [])
        )
        unit = _CROSS_CHECK_UNITS.get(name, "SI")
        lines.append(f"{name:<24}{err:>12.3e}{(f'{pr:.3e}' if pr is not None else '-'):>12}  {unit:<31}{dev}")
    lines.append(
        f"tolerance {report.tolerance:.1e} (SI unit per entry); {report.samples} states, seed {report.seed}"
    )
    lines += [f"UNEXPLAINED: {u}" for u in report.unexplained]
    lines.append("PASSED" if report.passed else "FAILED")
    return "\n".join(lines)


def model_check_table(physics: ModelCheckReport) -> str:
    """Tabulate the generic physics checks: relative errors [-] vs tolerances, then the eigenvalue ratio."""
    from ..model.model_checks import TOLERANCES

    lines = [f"{'check (relative error [-])':<30}{'error':>12}{'tolerance':>12}"]
    for name, tol in TOLERANCES.items():
        lines.append(f"  {name:<28}{physics.errors[name]:>12.3e}{tol:>12.1e}")
    ratio = physics.errors["mass_matrix_min_eigenvalue"]
    lines.append(f"{'min / max eigenvalue of M [-]':<30}{ratio:>12.3e}{'> 0':>12}")
    return "\n".join(lines)
