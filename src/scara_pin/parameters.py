"""Physical parameters of the thesis SCARA arm (RRP), in SI units.

The thesis (Table 4.1 / A.1) gives the kinematics only: l1 = l2 = 0.5 m and the prismatic
offset d3 = 0.3 m + Δd3, and gravity g0 = 9.8062 m/s² (eq. A.46). Every other value here
(masses, motor inertias J, reductions N, friction f1-f6, joint limits) is a documented
assumption, listed with its reason in :data:`ASSUMPTIONS` and in the README.

Joint variables are q = (θ1 [rad], θ2 [rad], Δd3 [m]); the end effector sits at height
d3 = d3_offset + Δd3 above the arm plane (Table 4.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from os import PathLike
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from .exceptions import ParameterError

__all__ = [
    "ASSUMPTIONS",
    "GENERIC_PARAMETERS",
    "THESIS_G0",
    "Assumption",
    "ScaraParameters",
    "assumptions_markdown",
]

THESIS_G0 = 9.8062
"""Gravitational acceleration used by the thesis, eq. (A.46), in [m/s²]."""

Triple = tuple[float, float, float]


def _triple(values: Any) -> Triple:
    a, b, c = values
    return (float(a), float(b), float(c))


@dataclass(frozen=True)
class ScaraParameters:
    """Immutable physical description of the RRP SCARA arm (SI units).

    Parameters
    ----------
    l1, l2 : float
        Lengths of links 1 and 2 in [m] (DH a1, a2; Table 4.1). Thesis value 0.5 m each.
    d3_offset : float
        Constant part of the prismatic offset d3 = d3_offset + Δd3 in [m] (Table 4.1: 0.3 m).
    m1, m2 : float
        Masses of links 1 and 2 in [kg], each a uniform rod: centre of mass at mid-length,
        I_zz = m l² / 12 about it (cf. thesis eqs. A.39-A.40).
    m3 : float
        Mass of link 3 in [kg], a point mass at the end effector (eq. A.41), payload included.
    rotor_inertia : tuple of 3 float
        Motor rotor inertias (J1, J2, J3) in [kg·m²] (eq. A.43).
    gear_ratio : tuple of 3 float
        Reductions (N1, N2, N3): motor angle per joint motion, dimensionless for the revolute
        joints and in [rad/m] for the prismatic joint (a ball screw, N3 = 2π / lead).
    viscous_friction : tuple of 3 float
        Motor-side viscous coefficients (f1, f2, f3) in [N·m·s/rad] (eq. A.45).
    coulomb_friction : tuple of 3 float
        Motor-side dry-friction torques (f4, f5, f6) in [N·m] (eq. A.45).
    position_lower, position_upper : tuple of 3 float
        Joint position limits in [rad, rad, m].
    velocity_limit : tuple of 3 float
        Joint speed limits in [rad/s, rad/s, m/s].
    effort_limit : tuple of 3 float
        Joint effort limits in [N·m, N·m, N].
    g0 : float
        Gravitational acceleration in [m/s²], acting along -z of the base (eq. A.46).

    Notes
    -----
    Arm-side effects of the drives: reflected inertia N²J (eq. A.43, Pinocchio's
    ``model.armature``), viscous friction N² f_v and dry friction N f_c (eq. A.45 corrected,
    erratum ``A.45-coulomb``).
    """

    l1: float = 0.5
    l2: float = 0.5
    d3_offset: float = 0.3
    m1: float = 4.0
    m2: float = 3.0
    m3: float = 1.0
    rotor_inertia: Triple = (2.0e-5, 2.0e-5, 1.0e-5)
    gear_ratio: Triple = (50.0, 50.0, 2.0 * math.pi / 0.010)
    viscous_friction: Triple = (1.0e-4, 1.0e-4, 2.0e-5)
    coulomb_friction: Triple = (1.0e-2, 1.0e-2, 5.0e-3)
    position_lower: Triple = (math.radians(-170.0), math.radians(-150.0), -0.1)
    position_upper: Triple = (math.radians(170.0), math.radians(150.0), 0.3)
    velocity_limit: Triple = (3.0, 3.0, 0.5)
    effort_limit: Triple = (150.0, 75.0, 400.0)
    g0: float = field(default=THESIS_G0)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            try:
                converted: float | Triple = (
                    _triple(value) if isinstance(value, (tuple, list, np.ndarray)) else float(value)
                )
            except (TypeError, ValueError) as e:
                raise ParameterError(
                    f"ScaraParameters.{f.name} must be a real number (or 3 of them), got {value!r}"
                ) from e
            object.__setattr__(self, f.name, converted)
            if not np.all(np.isfinite(converted)):
                raise ParameterError(f"ScaraParameters.{f.name} must be finite, got {value!r}")
        for name in ("l1", "l2", "m1", "m2", "m3"):
            if getattr(self, name) <= 0.0:
                raise ParameterError(
                    f"ScaraParameters.{name} must be > 0, got {getattr(self, name)!r}: "
                    "links need positive length and every body a positive mass"
                )
        for name in ("gear_ratio", "velocity_limit", "effort_limit"):
            if min(getattr(self, name)) <= 0.0:
                raise ParameterError(
                    f"ScaraParameters.{name} must be > 0 per joint, got {getattr(self, name)}"
                )
        for name in ("rotor_inertia", "viscous_friction", "coulomb_friction"):
            if min(getattr(self, name)) < 0.0:
                raise ParameterError(
                    f"ScaraParameters.{name} must be >= 0 per joint, got {getattr(self, name)}"
                )
        if self.g0 < 0.0:
            raise ParameterError(f"ScaraParameters.g0 must be >= 0 m/s², got {self.g0!r}")
        if any(lo >= hi for lo, hi in zip(self.position_lower, self.position_upper, strict=True)):
            raise ParameterError(
                f"position_lower {self.position_lower} must be below position_upper "
                f"{self.position_upper} for every joint"
            )

    @property
    def armature(self) -> NDArray[np.float64]:
        """Reflected motor inertia N²J per joint in [kg·m², kg·m², kg] (thesis eq. A.43)."""
        out: NDArray[np.float64] = np.asarray(self.gear_ratio) ** 2 * np.asarray(self.rotor_inertia)
        out.setflags(write=False)
        return out

    def with_payload(self, mass: float) -> ScaraParameters:
        """Return a copy with ``mass`` [kg] added to the end-effector point mass m3."""
        return replace(self, m3=self.m3 + float(mass))

    def with_mass_error(self, fraction: float) -> ScaraParameters:
        """Return a copy with the link masses m1, m2 scaled by ``1 + fraction``."""
        return replace(self, m1=self.m1 * (1.0 + fraction), m2=self.m2 * (1.0 + fraction))

    @classmethod
    def from_urdf(cls, path: str | PathLike[str], *, g0: float = THESIS_G0) -> ScaraParameters:
        """Read the parameters of an RRP SCARA URDF with yourdfpy.

        Parameters
        ----------
        path : str or path-like
            URDF file. It must describe the thesis chain: revolute z, revolute z, prismatic z
            (see :func:`scara_pin.scara_urdf.parameters_from_urdf` for the exact checks).
        g0 : float
            Gravity in [m/s²]; URDF cannot carry it. Defaults to the thesis value (A.46).

        Raises
        ------
        URDFNotFoundError, URDFError, ModelStructureError
            Missing, malformed or unsafe file, or a chain of another shape.
        """
        from .scara_urdf import parameters_from_urdf

        return parameters_from_urdf(path, g0=g0)

    def to_urdf(self) -> str:
        """Return the URDF text of this arm (primitive visuals, limits, drives)."""
        from .scara_urdf import urdf_from_parameters

        return urdf_from_parameters(self)


GENERIC_PARAMETERS = ScaraParameters(l1=0.45, l2=0.35, d3_offset=0.27, m1=3.7, m2=2.1, m3=1.3)
"""Generic values (l1 ≠ l2, m2 ≠ m3, m3 > 0) under which every thesis typo is visible.

With the thesis's l1 = l2 several typos of eqs. (A.42)-(A.44) vanish numerically; cross-checks
and erratum evidence use these values as well as the defaults.
"""


class Assumption(NamedTuple):
    """One row of the parameter table: where a default value comes from."""

    symbol: str
    field: str
    value: str
    unit: str
    source: str


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _build_assumptions() -> tuple[Assumption, ...]:
    p = ScaraParameters()
    j, n, fv, fc = p.rotor_inertia, p.gear_ratio, p.viscous_friction, p.coulomb_friction
    lo, hi = p.position_lower, p.position_upper
    return (
        Assumption("l1, l2", "l1, l2", f"{_fmt(p.l1)}, {_fmt(p.l2)}", "m", "thesis Table 4.1 / A.1"),
        Assumption("d3 offset", "d3_offset", _fmt(p.d3_offset), "m", "thesis Table 4.1 (d3 = 0.3 + Δd3)"),
        Assumption("g0", "g0", _fmt(p.g0), "m/s²", "thesis eq. (A.46); standard gravity is 9.80665"),
        Assumption("m1", "m1", _fmt(p.m1), "kg", "assumed: 0.5 m aluminium arm with motor housing"),
        Assumption(
            "m2",
            "m2",
            _fmt(p.m2),
            "kg",
            "assumed: lighter forearm; m2 ≠ m3 so the A.42/A.44 m2/m3 typo shows",
        ),
        Assumption(
            "m3",
            "m3",
            _fmt(p.m3),
            "kg",
            "assumed: quill + tool + nominal payload, a point mass (A.41)",
        ),
        Assumption(
            "J1, J2, J3",
            "rotor_inertia",
            ", ".join(map(_fmt, j)),
            "kg·m²",
            "assumed: 100-200 W servo rotors",
        ),
        Assumption(
            "N1, N2",
            "gear_ratio[0:2]",
            f"{_fmt(n[0])}, {_fmt(n[1])}",
            "-",
            "assumed: harmonic drives, a common SCARA choice",
        ),
        Assumption(
            "N3",
            "gear_ratio[2]",
            _fmt(n[2]),
            "rad/m",
            "assumed: ball screw of 10 mm lead, N3 = 2π / lead",
        ),
        Assumption(
            "f1, f2, f3",
            "viscous_friction",
            ", ".join(map(_fmt, fv)),
            "N·m·s/rad",
            "assumed: motor side; arm side N² f (A.45)",
        ),
        Assumption(
            "f4, f5, f6",
            "coulomb_friction",
            ", ".join(map(_fmt, fc)),
            "N·m",
            "assumed: motor side; arm side N f (A.45 corrected)",
        ),
        Assumption(
            "q limits",
            "position_lower, position_upper",
            f"±{_fmt(hi[0])}, ±{_fmt(hi[1])}, [{_fmt(lo[2])}, {_fmt(hi[2])}]",
            "rad, rad, m",
            "assumed: ±170°, ±150° (typical SCARA), stroke holds the assumed ramp 0.02 t m over 10 s",
        ),
        Assumption(
            "q̇ limits",
            "velocity_limit",
            ", ".join(map(_fmt, p.velocity_limit)),
            "rad/s, rad/s, m/s",
            "assumed: about 6× the assumed trajectory's peak speed",
        ),
        Assumption(
            "τ limits",
            "effort_limit",
            ", ".join(map(_fmt, p.effort_limit)),
            "N·m, N·m, N",
            "assumed: drive peak torque × N, ample for the assumed scenario",
        ),
    )


ASSUMPTIONS: tuple[Assumption, ...] = _build_assumptions()
"""Every default of :class:`ScaraParameters` with its unit and provenance."""


def assumptions_markdown() -> str:
    """Return :data:`ASSUMPTIONS` as the Markdown table embedded in README."""
    rows = ["| symbol | field | value | unit | source / why |", "|---|---|---|---|---|"]
    rows += [f"| {a.symbol} | `{a.field}` | {a.value} | {a.unit} | {a.source} |" for a in ASSUMPTIONS]
    return "\n".join(rows) + "\n"
