"""Physical parameters of the thesis SCARA arm (RRP), in SI units.

The thesis (Table 4.1 / A.1) gives the kinematics only: l1 = l2 = 0.5 m and the prismatic
offset d3 = 0.3 m + Δd3, and gravity g0 = 9.8062 m/s² (eq. A.46). Every other value here
(masses, motor inertias J, reductions N, friction f1-f6, joint limits) is a documented
assumption, listed with its reason in :data:`ASSUMPTIONS` and in the README.

Joint variables are q = (θ1 [rad], θ2 [rad], Δd3 [m]); the end effector sits at height
d3 = d3_offset + Δd3 above the arm plane (Table 4.1).

The thesis arm as URDF: :func:`urdf_from_parameters` writes it from :class:`ScaraParameters`,
:func:`parameters_from_urdf` reads it back with yourdfpy; :data:`URDF_PATH` is the shipped file.

Frames (all joint axes +z of the base, z up, gravity along -z):

- ``joint1`` (revolute) at the base origin; ``link1`` a uniform rod along its x axis;
- ``joint2`` (revolute) at (l1, 0, 0) of link1; ``link2`` a uniform rod along x;
- ``joint3`` (prismatic) at (l2, 0, d3_offset) of link2; ``link3`` a point mass m3 at its
  origin, the end-effector point, at height d3 = d3_offset + Δd3 (thesis Table 4.1).

Drives are stored twice, consistently: standard ``<transmission>`` (N) and ``<dynamics>``
(arm-side damping N² f_v and dry friction N f_c) for other tools, and one
``<scara_pin:drive>`` element per joint carrying the thesis symbols exactly (J, N, f1-f6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from os import PathLike
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from lxml import etree
from numpy.typing import NDArray

from ..core.arrays import is_finite_number
from ..core.exceptions import ModelStructureError, ParameterError
from ..model.urdf_io import parse_xml, read_urdf, yourdfpy_robot

__all__ = [
    "ASSUMPTIONS",
    "END_EFFECTOR_LINK",
    "GENERIC_PARAMETERS",
    "JOINT_NAMES",
    "LINK_NAMES",
    "THESIS_G0",
    "URDF_PATH",
    "Assumption",
    "ScaraParameters",
    "assumptions_markdown",
    "parameters_from_urdf",
    "urdf_from_parameters",
]

THESIS_G0 = 9.8062
"""Gravitational acceleration used by the thesis, eq. (A.46), in [m/s²]."""

URDF_PATH: Path = Path(__file__).resolve().parent.parent / "urdf" / "scara.urdf"
"""The shipped URDF of the thesis arm (equal to ``ScaraParameters().to_urdf()``)."""

Triple = tuple[float, float, float]


def _real(value: Any) -> float:
    """``value`` as a float; text and bools are refused (``float("0.5")``, ``float(True)`` pass)."""
    if isinstance(value, str | bytes | bool | np.bool_):
        raise TypeError(f"a number, not {type(value).__name__}")
    return float(value)


def _triple(values: Any) -> Triple:
    a, b, c = values
    return (_real(a), _real(b), _real(c))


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
                    _triple(value) if isinstance(value, (tuple, list, np.ndarray)) else _real(value)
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
        if not is_finite_number(mass):
            raise ParameterError(f"with_payload: mass must be a finite number of kg, got {mass!r}")
        return replace(self, m3=self.m3 + float(mass))

    def with_mass_error(self, fraction: float) -> ScaraParameters:
        """Return a copy with the link masses m1, m2 scaled by ``1 + fraction``."""
        if not is_finite_number(fraction):
            raise ParameterError(
                f"with_mass_error: fraction must be a finite number (0.1 = +10 %), got {fraction!r}"
            )
        return replace(self, m1=self.m1 * (1.0 + fraction), m2=self.m2 * (1.0 + fraction))

    @classmethod
    def from_urdf(cls, path: str | PathLike[str], *, g0: float = THESIS_G0) -> ScaraParameters:
        """Read the parameters of an RRP SCARA URDF with yourdfpy.

        Parameters
        ----------
        path : str or path-like
            URDF file. It must describe the thesis chain: revolute z, revolute z, prismatic z
            (see :func:`parameters_from_urdf` for the exact checks).
        g0 : float
            Gravity in [m/s²]; URDF cannot carry it. Defaults to the thesis value (A.46).

        Raises
        ------
        URDFNotFoundError, URDFError, ModelStructureError
            Missing, malformed or unsafe file, or a chain of another shape.
        """
        return parameters_from_urdf(path, g0=g0)

    def to_urdf(self) -> str:
        """Return the URDF text of this arm (primitive visuals, limits, drives)."""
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


JOINT_NAMES = ("joint1", "joint2", "joint3")
"""Joint names of the generated URDF, in chain order."""
LINK_NAMES = ("base_link", "link1", "link2", "link3")
"""Link names of the generated URDF, base first."""
END_EFFECTOR_LINK = "link3"
"""The link whose origin is the end-effector point (thesis P = (Px, Py, Pz), eq. A.5)."""

_NS = "urn:scara-pin:urdf-extension:1"
_DRIVE = f"{{{_NS}}}drive"
_GEOMETRY_TOL = 1e-9  # [m] on origins and centres of mass
_INERTIA_RTOL = 1e-9  # relative, on I_zz
_DRIVE_RTOL = 1e-9  # relative, <dynamics>/<transmission> vs <scara_pin:drive>

_COLOURS = {
    "base_grey": "0.35 0.37 0.40 1",
    "arm_orange": "0.95 0.55 0.10 1",
    "forearm_blue": "0.15 0.45 0.80 1",
    "quill_steel": "0.75 0.75 0.78 1",
    "tool_red": "0.85 0.15 0.15 1",
}


def _num(x: float) -> str:
    return repr(float(x))


def _vec(*xs: float) -> str:
    return " ".join(_num(x) for x in xs)


def _sub(parent: Any, tag: str, **attrib: str) -> Any:
    return etree.SubElement(parent, tag, attrib)


def _visual(
    link: Any, xyz: tuple[float, float, float], shape: str, material: str, **dims: float | tuple[float, ...]
) -> None:
    visual = _sub(link, "visual")
    _sub(visual, "origin", xyz=_vec(*xyz), rpy="0.0 0.0 0.0")
    geometry = _sub(visual, "geometry")
    _sub(
        geometry,
        shape,
        **{k: (_vec(*v) if isinstance(v, tuple) else _num(v)) for k, v in dims.items()},
    )
    _sub(visual, "material", name=material)


def _inertial(link: Any, mass: float, com_x: float, izz: float) -> None:
    inertial = _sub(link, "inertial")
    _sub(inertial, "origin", xyz=_vec(com_x, 0.0, 0.0), rpy="0.0 0.0 0.0")
    _sub(inertial, "mass", value=_num(mass))
    # A slender rod along x: I_xx = 0, I_yy = I_zz; only I_zz enters the planar dynamics.
    _sub(
        inertial,
        "inertia",
        ixx="0.0",
        ixy="0.0",
        ixz="0.0",
        iyy=_num(izz),
        iyz="0.0",
        izz=_num(izz),
    )


def urdf_from_parameters(params: ScaraParameters) -> str:
    """Return the URDF text of the arm described by ``params``.

    Visual geometry uses primitives only (boxes, cylinders, spheres) with named colours, so
    meshcat renders it without mesh files. Floats are written with ``repr`` (full precision).

    Raises
    ------
    ParameterError
        If a link's inertia m l²/12 overflows.
    """
    p = params
    for name, m, length in (("1", p.m1, p.l1), ("2", p.m2, p.l2)):
        if not math.isfinite(m * length * length / 12.0):
            raise ParameterError(
                f"link {name}: m{name} = {m:.3g} kg and l{name} = {length:.3g} m give a non-finite "
                "inertia m l^2/12: use physically meaningful values"
            )
    robot = etree.Element("robot", {"name": "scara_pin_thesis_arm"}, nsmap={"scara_pin": _NS})
    robot.append(etree.Comment(" Generated by scara_pin from ScaraParameters; SI units. "))
    for name, rgba in _COLOURS.items():
        _sub(_sub(robot, "material", name=name), "color", rgba=rgba)

    base = _sub(robot, "link", name=LINK_NAMES[0])
    _visual(base, (0.0, 0.0, -0.2), "cylinder", "base_grey", radius=0.08, length=0.4)
    _visual(base, (0.0, 0.0, -0.41), "box", "base_grey", size=(0.3, 0.3, 0.02))

    link1 = _sub(robot, "link", name=LINK_NAMES[1])
    _inertial(link1, p.m1, p.l1 / 2.0, p.m1 * p.l1**2 / 12.0)
    _visual(link1, (p.l1 / 2.0, 0.0, 0.0), "box", "arm_orange", size=(p.l1, 0.07, 0.05))
    _visual(link1, (0.0, 0.0, 0.0), "cylinder", "arm_orange", radius=0.06, length=0.07)

    link2 = _sub(robot, "link", name=LINK_NAMES[2])
    _inertial(link2, p.m2, p.l2 / 2.0, p.m2 * p.l2**2 / 12.0)
    _visual(link2, (p.l2 / 2.0, 0.0, 0.06), "box", "forearm_blue", size=(p.l2, 0.06, 0.04))
    _visual(link2, (0.0, 0.0, 0.06), "cylinder", "forearm_blue", radius=0.05, length=0.06)
    _visual(link2, (p.l2, 0.0, 0.06), "cylinder", "forearm_blue", radius=0.035, length=0.1)

    link3 = _sub(robot, "link", name=LINK_NAMES[3])
    inertial = _sub(link3, "inertial")
    _sub(inertial, "origin", xyz="0.0 0.0 0.0", rpy="0.0 0.0 0.0")
    _sub(inertial, "mass", value=_num(p.m3))
    _sub(inertial, "inertia", ixx="0.0", ixy="0.0", ixz="0.0", iyy="0.0", iyz="0.0", izz="0.0")
    _visual(link3, (0.0, 0.0, -0.25), "cylinder", "quill_steel", radius=0.015, length=0.5)
    _visual(link3, (0.0, 0.0, 0.0), "sphere", "tool_red", radius=0.025)

    origins = ((0.0, 0.0, 0.0), (p.l1, 0.0, 0.0), (p.l2, 0.0, p.d3_offset))
    kinds = ("revolute", "revolute", "prismatic")
    for i, name in enumerate(JOINT_NAMES):
        joint = _sub(robot, "joint", name=name, type=kinds[i])
        _sub(joint, "parent", link=LINK_NAMES[i])
        _sub(joint, "child", link=LINK_NAMES[i + 1])
        _sub(joint, "origin", xyz=_vec(*origins[i]), rpy="0.0 0.0 0.0")
        _sub(joint, "axis", xyz="0.0 0.0 1.0")
        _sub(
            joint,
            "limit",
            lower=_num(p.position_lower[i]),
            upper=_num(p.position_upper[i]),
            velocity=_num(p.velocity_limit[i]),
            effort=_num(p.effort_limit[i]),
        )
        n = p.gear_ratio[i]
        _sub(
            joint,
            "dynamics",
            damping=_num(n**2 * p.viscous_friction[i]),
            friction=_num(n * p.coulomb_friction[i]),
        )
    for i, name in enumerate(JOINT_NAMES):
        tr = _sub(robot, "transmission", name=f"{name}_transmission")
        etree.SubElement(tr, "type").text = "transmission_interface/SimpleTransmission"
        tj = _sub(tr, "joint", name=name)
        etree.SubElement(tj, "hardwareInterface").text = "hardware_interface/EffortJointInterface"
        act = _sub(tr, "actuator", name=f"motor{i + 1}")
        etree.SubElement(act, "mechanicalReduction").text = _num(p.gear_ratio[i])
    robot.append(
        etree.Comment(
            " Motor-side drive parameters (thesis eqs. A.43, A.45): "
            "J [kg m^2], N, f_v [N m s/rad], f_c [N m]. "
        )
    )
    for i, name in enumerate(JOINT_NAMES):
        etree.SubElement(
            robot,
            _DRIVE,
            {
                "joint": name,
                "gear_ratio": _num(p.gear_ratio[i]),
                "rotor_inertia": _num(p.rotor_inertia[i]),
                "viscous_friction": _num(p.viscous_friction[i]),
                "coulomb_friction": _num(p.coulomb_friction[i]),
            },
        )
    text: str = etree.tostring(robot, pretty_print=True, xml_declaration=True, encoding="utf-8").decode(
        "utf-8"
    )
    return text


def _chain(robot: Any, problems: list[str]) -> list[Any]:
    """Joints from the root link outwards; records a problem if the tree is not one chain."""
    children = {j.child for j in robot.joints}
    roots = [lk.name for lk in robot.links if lk.name not in children]
    if len(roots) != 1:
        problems.append(f"expected one root link, found {roots}")
        return []
    chain, link = [], roots[0]
    by_parent: dict[str, list[Any]] = {}
    for j in robot.joints:
        by_parent.setdefault(j.parent, []).append(j)
    while link in by_parent:
        nxt = by_parent[link]
        if len(nxt) != 1:
            problems.append(
                f"link '{link}' branches into joints {[j.name for j in nxt]}; expected a serial chain"
            )
            return []
        chain.append(nxt[0])
        link = nxt[0].child
    return chain


def _number(value: Any, what: str, problems: list[str]) -> float:
    """``value`` (as yourdfpy read it: a float, or the raw text it could not convert) as a float."""
    try:
        return float(value)
    except (TypeError, ValueError):
        problems.append(f"{what} is not a number: {value!r}")
        return math.nan


def _close(a: float, b: float, tol: float = _GEOMETRY_TOL) -> bool:
    return abs(a - b) <= tol


def parameters_from_urdf(path: str | PathLike[str], *, g0: float = THESIS_G0) -> ScaraParameters:
    """Read :class:`ScaraParameters` from an RRP SCARA URDF, using yourdfpy.

    The URDF must be the thesis chain (Table 2.1): exactly three joints in series, revolute,
    revolute, prismatic, every axis +z; joint 1 at the base origin, joint 2 at (l1, 0, 0),
    joint 3 at (l2, 0, d3_offset), no rotations; links 1-2 uniform rods (centre of mass at
    (l/2, 0, 0), I_zz = m l²/12); link 3 a point mass (centre at its origin, I_zz = 0); every
    joint with position, velocity and effort limits.

    Drives come from ``<scara_pin:drive>`` when present (and must then agree with
    ``<transmission>``/``<dynamics>``); otherwise N from ``<transmission>`` (default 1),
    J = 0, and friction from ``<dynamics>`` (arm side, converted with N).

    Raises
    ------
    URDFNotFoundError, URDFError
        Missing, malformed or unsafe file.
    ModelStructureError
        The chain is of another shape; the message lists every mismatch found.
    """
    text = read_urdf(path)
    root = parse_xml(text, source=str(path))
    robot = yourdfpy_robot(text).robot
    problems: list[str] = []
    chain = _chain(robot, problems)
    types = [j.type for j in chain]
    if types != ["revolute", "revolute", "prismatic"]:
        problems.append(
            f"joint chain is {[(j.name, j.type) for j in chain]}; the thesis arm needs exactly "
            "revolute, revolute, prismatic (Table 2.1) and no other joints"
        )
        raise ModelStructureError(_report(path, problems))

    origins = [np.asarray(j.origin if j.origin is not None else np.eye(4), dtype=float) for j in chain]
    for j, T in zip(chain, origins, strict=True):
        axis = np.asarray(j.axis, dtype=float)
        if not np.allclose(axis, (0.0, 0.0, 1.0), atol=_GEOMETRY_TOL):
            problems.append(f"joint '{j.name}' axis is {axis.tolist()}; every axis must be +z (0 0 1)")
        if not np.allclose(T[:3, :3], np.eye(3), atol=_GEOMETRY_TOL):
            problems.append(
                f"joint '{j.name}' origin has a rotation (rpy); the thesis frames are all parallel"
            )
        if j.limit is None or None in (
            j.limit.lower,
            j.limit.upper,
            j.limit.velocity,
            j.limit.effort,
        ):
            problems.append(f"joint '{j.name}' needs <limit lower upper velocity effort>")
        else:
            for name in ("lower", "upper", "velocity", "effort"):
                _number(getattr(j.limit, name), f"joint '{j.name}' <limit {name}>", problems)
    if not np.allclose(origins[0][:3, 3], 0.0, atol=_GEOMETRY_TOL):
        problems.append(
            f"joint '{chain[0].name}' must sit at the base origin, found xyz {origins[0][:3, 3].tolist()}"
        )
    l1, y2, z2 = origins[1][:3, 3]
    l2, y3, d3_offset = origins[2][:3, 3]
    if not (_close(y2, 0.0) and _close(z2, 0.0)):
        problems.append(f"joint '{chain[1].name}' origin must be (l1, 0, 0), found {[l1, y2, z2]}")
    if not _close(y3, 0.0):
        problems.append(
            f"joint '{chain[2].name}' origin must be (l2, 0, d3_offset), found {[l2, y3, d3_offset]}"
        )

    links = {lk.name: lk for lk in robot.links}
    masses = []
    for k, (j, length) in enumerate(zip(chain, (l1, l2, 0.0), strict=True)):
        inertial = links[j.child].inertial
        if inertial is None or inertial.mass is None:
            problems.append(f"link '{j.child}' has no <inertial> mass")
            masses.append(math.nan)
            continue
        m = _number(inertial.mass, f"link '{j.child}' <mass value>", problems)
        masses.append(m)
        T = np.asarray(inertial.origin if inertial.origin is not None else np.eye(4), dtype=float)
        izz = float(np.asarray(inertial.inertia, dtype=float)[2, 2]) if inertial.inertia is not None else 0.0
        com = T[:3, 3]
        if not np.allclose(com, (length / 2.0, 0.0, 0.0), atol=_GEOMETRY_TOL):
            what = "a uniform rod, centre of mass at (l/2, 0, 0)" if k < 2 else "a point mass at its origin"
            problems.append(
                f"link '{j.child}' centre of mass is {com.tolist()}; the closed form needs {what}"
            )
        want = m * length**2 / 12.0
        if abs(izz - want) > _INERTIA_RTOL * max(abs(want), 1e-12):
            problems.append(
                f"link '{j.child}' I_zz = {izz!r} kg m^2; the closed form needs m l^2/12 = {want!r}"
            )
    if problems:
        raise ModelStructureError(_report(path, problems))

    drive = _drives(root, chain, problems)
    if problems:
        raise ModelStructureError(_report(path, problems))
    lim = [j.limit for j in chain]
    return ScaraParameters(
        l1=float(l1),
        l2=float(l2),
        d3_offset=float(d3_offset),
        m1=masses[0],
        m2=masses[1],
        m3=masses[2],
        rotor_inertia=drive["rotor_inertia"],
        gear_ratio=drive["gear_ratio"],
        viscous_friction=drive["viscous_friction"],
        coulomb_friction=drive["coulomb_friction"],
        position_lower=tuple(float(x.lower) for x in lim),  # type: ignore[arg-type]
        position_upper=tuple(float(x.upper) for x in lim),  # type: ignore[arg-type]
        velocity_limit=tuple(float(x.velocity) for x in lim),  # type: ignore[arg-type]
        effort_limit=tuple(float(x.effort) for x in lim),  # type: ignore[arg-type]
        g0=g0,
    )


def _drives(root: Any, chain: list[Any], problems: list[str]) -> dict[str, tuple[float, float, float]]:
    """Per-joint drive parameters, from ``<scara_pin:drive>`` or the standard elements."""
    ext = {el.get("joint"): el for el in root.iter(_DRIVE)}
    # yourdfpy 0.0.60 does not parse <transmission>; read it from the checked lxml tree.
    reduction = {}
    for tr in root.iter("transmission"):
        text = tr.findtext("actuator/mechanicalReduction")
        for tj in tr.iter("joint"):
            if text is not None:
                try:
                    reduction[tj.get("name")] = float(text)
                except ValueError:
                    problems.append(
                        f"transmission '{tr.get('name')}' has a non-numeric mechanicalReduction {text!r}"
                    )
    out: dict[str, list[float]] = {
        k: [] for k in ("gear_ratio", "rotor_inertia", "viscous_friction", "coulomb_friction")
    }
    for j in chain:
        dyn = j.dynamics
        where = f"joint '{j.name}' <dynamics"
        damping = _number(dyn.damping or 0.0, f"{where} damping>", problems) if dyn is not None else 0.0
        friction = _number(dyn.friction or 0.0, f"{where} friction>", problems) if dyn is not None else 0.0
        el = ext.get(j.name)
        if el is None:
            n = reduction.get(j.name, 1.0)
            if not (math.isfinite(n) and n > 0.0):
                problems.append(
                    f"joint '{j.name}': the gear ratio (mechanicalReduction) must be > 0, got {n!r}"
                )
                continue
            values = {
                "gear_ratio": n,
                "rotor_inertia": 0.0,
                "viscous_friction": damping / (n * n),
                "coulomb_friction": friction / n,
            }
        else:
            try:
                values = {k: float(el.get(k, "nan")) for k in out}
            except ValueError:
                problems.append(f"<scara_pin:drive joint='{j.name}'> has a non-numeric attribute")
                continue
            n = values["gear_ratio"]
            checks = {
                "<transmission> mechanicalReduction": (reduction.get(j.name, n), n),
                "<dynamics damping> (= N^2 f_v)": (damping, n * n * values["viscous_friction"])
                if j.dynamics is not None
                else (0.0, 0.0),
                "<dynamics friction> (= N f_c)": (friction, n * values["coulomb_friction"])
                if j.dynamics is not None
                else (0.0, 0.0),
            }
            for what, (found, want) in checks.items():
                if not math.isclose(found, want, rel_tol=_DRIVE_RTOL, abs_tol=1e-15):
                    problems.append(
                        f"joint '{j.name}': {what} is {found!r} but <scara_pin:drive> implies "
                        f"{want!r}; edit both or remove one"
                    )
        for k in out:
            out[k].append(values[k])
    return {k: (v[0], v[1], v[2]) for k, v in out.items() if len(v) == 3}


def _report(path: str | PathLike[str], problems: list[str]) -> str:
    lines = "\n".join(f"  - {p}" for p in problems)
    return f"URDF '{path}' is not the thesis RRP SCARA chain:\n{lines}"
