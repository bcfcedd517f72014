"""Cross-checks: thesis closed form vs Pinocchio vs yourdfpy, and physics checks for any URDF.

:func:`cross_check` compares, at seeded random states, the corrected closed form with
Pinocchio (and yourdfpy's forward kinematics with Pinocchio's), and the printed closed form
with Pinocchio, then checks that the printed forms deviate exactly at the entries that
:data:`scara_pin.ERRATA` lists. :func:`check_model` runs generic physics checks on any
fixed-base URDF (see :mod:`scara_pin.model.model_checks`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from os import PathLike
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..core.exceptions import ParameterError
from ..core.limits import check_count
from ..model.model_checks import ModelCheckReport, check_model
from ..model.urdf_io import yourdfpy_robot
from . import closed_form as cf
from .errata import ERRATA
from .parameters import GENERIC_PARAMETERS, ScaraParameters
from .robot import Robot, load_robot

__all__ = [
    "GENERIC_PARAMETERS",
    "QUANTITIES",
    "CrossCheckReport",
    "ModelCheckReport",
    "check_model",
    "closed_form_value",
    "cross_check",
    "differing_entries",
    "expected_entries",
    "pinocchio_value",
    "random_states",
]

Array = NDArray[np.float64]

DIFFER_ATOL = 1e-9
"""An entry 'differs' from Pinocchio when some sample is off by more than this (SI units)."""

QUANTITIES = (
    "link_transforms",
    "frame_transforms",
    "forward_kinematics",
    "end_effector_position",
    "end_effector_rotation",
    "link_mass_matrix",
    "mass_matrix",
    "coriolis_centrifugal",
    "gravity",
    "inverse_kinematics",
)
"""Closed-form functions compared with Pinocchio, by name (friction has no Pinocchio twin)."""


def random_states(params: ScaraParameters, samples: int, seed: int) -> tuple[Array, Array]:
    """Seeded joint positions within the limits and velocities within the speed limits."""
    samples = check_count("samples", samples, limit="check_states")
    rng = np.random.default_rng(check_count("seed", seed, minimum=0))
    lo, hi = np.asarray(params.position_lower), np.asarray(params.position_upper)
    vmax = np.asarray(params.velocity_limit)
    q = rng.uniform(lo, hi, size=(samples, 3))
    v = rng.uniform(-vmax, vmax, size=(samples, 3))
    return q, v


def _pinocchio_frames(robot: Robot, q: Array) -> Array:
    """DH frames of links 1-3 (distal ends) from Pinocchio's joint placements, (B, 3, 4, 4)."""
    m, d = robot.model, robot.data
    out = np.empty((len(q), 3, 4, 4))
    l2_shift = pin.SE3(np.eye(3), np.array([m.jointPlacements[3].translation[0], 0.0, 0.0]))
    for k, qk in enumerate(q):
        pin.forwardKinematics(m, d, qk)
        out[k, 0] = (d.oMi[1] * m.jointPlacements[2]).homogeneous
        out[k, 1] = (d.oMi[2] * l2_shift).homogeneous
        out[k, 2] = d.oMi[3].homogeneous
    return out


def pinocchio_value(robot: Robot, quantity: str, q: Array, v: Array) -> Array:
    """Pinocchio's value of a closed-form quantity on a batch of states.

    For ``inverse_kinematics`` the value is the IK target (the Pinocchio position of ``q``)
    repeated for both elbows, shape ``(B, 2, 3)``, to compare with :func:`closed_form_value`.
    """
    if quantity in (
        "link_transforms",
        "frame_transforms",
        "forward_kinematics",
        "end_effector_position",
        "end_effector_rotation",
        "inverse_kinematics",
    ):
        F = _pinocchio_frames(robot, q)
        if quantity == "frame_transforms":
            return F
        if quantity == "link_transforms":
            inv = np.linalg.inv
            return np.stack([F[:, 0], inv(F[:, 0]) @ F[:, 1], inv(F[:, 1]) @ F[:, 2]], axis=1)
        if quantity == "forward_kinematics":
            return F[:, 2]
        if quantity == "end_effector_rotation":
            return F[:, 2, :3, :3]
        pos = F[:, 2, :3, 3]
        return pos if quantity == "end_effector_position" else np.stack([pos, pos], axis=1)
    if quantity == "mass_matrix":
        return robot.mass_matrix(q)
    if quantity == "link_mass_matrix":
        return robot.mass_matrix(q) - np.diag(robot.params.armature)
    if quantity == "gravity":
        return robot.gravity(q)
    if quantity == "coriolis_centrifugal":
        return robot.bias_forces(q, v) - robot.gravity(q)
    raise KeyError(f"unknown quantity {quantity!r}; choose one of {QUANTITIES}")


def closed_form_value(robot: Robot, quantity: str, q: Array, v: Array, *, printed: bool) -> Array:
    """Evaluate the closed form's ``quantity`` (printed or corrected) on a batch of states.

    ``inverse_kinematics`` is solved for the Pinocchio positions of ``q`` and its two
    solutions are mapped back through Pinocchio's forward kinematics, ``(B, 2, 3)``.
    """
    if quantity not in QUANTITIES:
        raise ParameterError(f"unknown quantity {quantity!r}; choose one of {QUANTITIES}")
    p = robot.params
    if quantity == "coriolis_centrifugal":
        return cf.coriolis_centrifugal(q, v, p, printed=printed)
    if quantity == "inverse_kinematics":
        target = pinocchio_value(robot, "end_effector_position", q, v)
        sol = cf.inverse_kinematics(target, p, printed=printed)
        return np.stack(
            [robot.end_effector_position(sol.positive), robot.end_effector_position(sol.negative)],
            axis=1,
        )
    fn: Callable[..., Array] = getattr(cf, quantity)
    return fn(q, p, printed=printed)


def differing_entries(a: Array, b: Array, atol: float = DIFFER_ATOL) -> set[tuple[int, ...]]:
    """Entry indices (batch axis removed) where ``a`` and ``b`` differ by more than ``atol``."""
    bad = np.any(np.abs(a - b) > atol, axis=0)
    return {tuple(int(i) for i in idx) for idx in np.argwhere(bad)}


def expected_entries(quantity: str, params: ScaraParameters) -> set[tuple[int, ...]]:
    """Entries of ``quantity`` that ERRATA says are wrong as printed, for these parameters.

    Errata hidden by an equality of parameters (e.g. l1 = l2) that holds are left out.
    """
    out: set[tuple[int, ...]] = set()
    for e in ERRATA:
        if e.hidden_for(params):
            continue
        out |= {idx for fn, idx in e.checks if fn == quantity}
    return out


@dataclass(frozen=True)
class CrossCheckReport:
    """Outcome of :func:`cross_check`.

    Attributes
    ----------
    params : ScaraParameters
        The parameters checked.
    samples, seed : int
        Number of random states and the seed that drew them.
    tolerance : float
        Largest accepted corrected-vs-Pinocchio error (SI units).
    corrected : dict of str to float
        Max abs error of each corrected closed-form quantity vs Pinocchio, plus
        ``yourdfpy_fk`` (yourdfpy link frames vs Pinocchio's).
    printed : dict of str to float
        Max abs error of each printed closed-form quantity vs Pinocchio.
    printed_deviations : dict of str to list of tuple
        Entries where the printed form deviates from Pinocchio.
    unexplained : list of str
        Deviations ERRATA does not list, and ERRATA entries that did not deviate.
    """

    params: ScaraParameters
    samples: int
    seed: int
    tolerance: float
    corrected: dict[str, float]
    printed: dict[str, float]
    printed_deviations: dict[str, list[tuple[int, ...]]] = field(default_factory=dict)
    unexplained: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """Corrected forms within tolerance and printed deviations exactly as ERRATA says."""
        return all(err <= self.tolerance for err in self.corrected.values()) and not self.unexplained

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary of the report."""
        return {
            "passed": self.passed,
            "samples": self.samples,
            "seed": self.seed,
            "tolerance": self.tolerance,
            "params": {k: getattr(self.params, k) for k in self.params.__dataclass_fields__},
            "corrected_max_abs_error": self.corrected,
            "printed_max_abs_error": self.printed,
            "printed_deviations": {k: [list(i) for i in v] for k, v in self.printed_deviations.items()},
            "unexplained": self.unexplained,
        }

    def table(self) -> str:
        """Human-readable table of the report."""
        lines = [f"{'quantity':<24}{'corrected':>13}{'printed':>13}  deviating entries (printed)"]
        for name, err in self.corrected.items():
            pr = self.printed.get(name)
            dev = self.printed_deviations.get(name, [])
            lines.append(f"{name:<24}{err:>13.3e}{(f'{pr:.3e}' if pr is not None else '-'):>13}  {dev or ''}")
        lines.append(f"tolerance {self.tolerance:.1e}; {self.samples} states, seed {self.seed}")
        lines += [f"UNEXPLAINED: {u}" for u in self.unexplained]
        lines.append("PASSED" if self.passed else "FAILED")
        return "\n".join(lines)


def _yourdfpy_fk_error(robot: Robot, q: Array) -> float:
    """Max abs difference of the link frames from yourdfpy and from Pinocchio."""
    ydf = yourdfpy_robot(robot.urdf_text)
    links = [j.child for j in ydf.robot.joints]
    worst = 0.0
    for qk in q:
        ydf.update_cfg(np.asarray(qk, dtype=float))
        pin.forwardKinematics(robot.model, robot.data, qk)
        for i, link in enumerate(links, start=1):
            T = np.asarray(ydf.get_transform(link, ydf.base_link))
            worst = max(worst, float(np.abs(T - robot.data.oMi[i].homogeneous).max()))
    return worst


def cross_check(
    params: ScaraParameters | None = None,
    *,
    urdf: str | PathLike[str] | None = None,
    samples: int = 1000,
    seed: int = 0,
    tolerance: float = 1e-10,
) -> CrossCheckReport:
    """Compare the thesis closed form (printed and corrected) with Pinocchio and yourdfpy.

    Parameters
    ----------
    params : ScaraParameters, optional
        Arm to check, built via :meth:`ScaraParameters.to_urdf`; defaults to the shipped URDF's
        values. Use generic values (e.g. :data:`GENERIC_PARAMETERS`, l1 ≠ l2 and m2 ≠ m3) to
        expose every typo.
    urdf : str or path-like, optional
        Check this URDF file itself instead: Pinocchio's model is built from the file (and must
        agree with yourdfpy's reading of it, see :func:`scara_pin.load_robot`), the closed form
        uses the parameters yourdfpy read. Give ``params`` or ``urdf``, not both.
    samples : int
        Number of seeded random states (q within limits, q̇ within speed limits).
    seed : int
        Seed of ``numpy.random.default_rng``.
    tolerance : float
        Largest accepted corrected-vs-Pinocchio error.

    Returns
    -------
    CrossCheckReport
        ``passed`` is true when every corrected quantity is within ``tolerance`` and the
        printed forms deviate exactly where :data:`scara_pin.ERRATA` says.

    Raises
    ------
    ParameterError
        For both ``params`` and ``urdf``, or a bad ``samples``, ``seed`` or ``tolerance``.
    URDFNotFoundError, URDFError, ModelStructureError
        For a ``urdf`` that is missing, unsafe, not the thesis chain, or read differently by
        the two parsers.
    """
    if params is not None and urdf is not None:
        raise ParameterError("cross_check takes params or urdf, not both: drop one of them")
    samples = check_count("samples", samples, limit="check_states")
    seed = check_count("seed", seed, minimum=0)
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not tolerance > 0:
        raise ParameterError(f"tolerance must be a number > 0, got {tolerance!r}")
    if urdf is not None:
        robot = load_robot(urdf)
    else:
        robot = load_robot(params=params if params is not None else ScaraParameters())
    q, v = random_states(robot.params, samples, seed)
    corrected: dict[str, float] = {}
    printed: dict[str, float] = {}
    deviations: dict[str, list[tuple[int, ...]]] = {}
    unexplained: list[str] = []
    for name in QUANTITIES:
        ref = pinocchio_value(robot, name, q, v)
        corrected[name] = float(np.abs(closed_form_value(robot, name, q, v, printed=False) - ref).max())
        pr = closed_form_value(robot, name, q, v, printed=True)
        printed[name] = float(np.abs(pr - ref).max())
        found = differing_entries(pr, ref)
        deviations[name] = sorted(found)
        want = expected_entries(name, robot.params)
        unexplained += [
            f"{name}{list(i)} deviates as printed but no erratum lists it" for i in sorted(found - want)
        ]
        unexplained += [
            f"{name}{list(i)} is listed in ERRATA but agrees with Pinocchio" for i in sorted(want - found)
        ]
    corrected["yourdfpy_fk"] = _yourdfpy_fk_error(robot, q)
    return CrossCheckReport(
        robot.params, samples, seed, tolerance, corrected, printed, deviations, unexplained
    )
