"""Any fixed-base arm from a URDF, and the example-robot-data arms by name.

:func:`load_arm` builds an :class:`~scara_pin.model.arm.Arm` from any fixed-base URDF with
revolute, prismatic and continuous joints:

- both parsers read the file and must agree (:func:`scara_pin.model.urdf_io.checked_models`);
- a continuous joint becomes a revolute joint without position limits (one unwrapped angle
  per joint, so that q and q̇ have the same size n; Pinocchio would give it two coordinates);
- joints named in ``locked`` (a gripper's fingers, say) are removed at a stated position with
  Pinocchio's ``buildReducedModel``, which merges their links' inertias into their parents'
  (a link named like a joint is then renamed ``<name>_link``: Pinocchio cannot reduce a model
  whose frames share names, its issue #2313);
- a mimic joint must be locked (together with its master, at positions that satisfy the mimic
  relation): otherwise it is refused (:class:`~scara_pin.core.exceptions.ModelStructureError`),
  because Pinocchio's default model would make it a free joint;
- friction per joint comes from the URDF's ``<dynamics damping friction>`` (viscous
  [N·m·s/rad] and dry [N·m]) where present; a value the URDF does not give is an
  *assumption* (0) and :attr:`ArmParameters.friction_source` says which is which. URDF cannot
  express armature (motor inertia): it is an assumption, 0 unless given.

:data:`ROBOTS` names the fixed-base arms of example-robot-data that :func:`load_robot`
accepts by name; :func:`robot_status` says which of them are available here (the file exists,
loads, and passes :func:`scara_pin.model.model_checks.check_model`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cache
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from lxml import etree
from numpy.typing import NDArray

from ..core.exceptions import ModelStructureError, ParameterError, ScaraPinError, URDFNotFoundError
from .arm import Arm
from .urdf_io import checked_models, parse_xml, pinocchio_visual_model, read_urdf

__all__ = [
    "ROBOTS",
    "ArmParameters",
    "RobotEntry",
    "arm_variant",
    "load_arm",
    "robot_status",
    "with_friction_scale",
    "with_mass_scale",
    "with_payload",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class RobotEntry:
    """A named arm of example-robot-data.

    Attributes
    ----------
    urdf : str
        Path below example-robot-data's ``robots/`` folder.
    locked : tuple of (str, float)
        Joints removed at these positions [rad or m] (grippers).
    home : tuple of float
        A configuration [rad] clear of joint limits, the centre of the default joint-space
        trajectory; an assumption of this package (the URDF gives none).
    """

    urdf: str
    locked: tuple[tuple[str, float], ...] = ()
    home: tuple[float, ...] = ()


_HALF_PI = 0.5 * math.pi
ROBOTS: dict[str, RobotEntry] = {
    "ur3": RobotEntry(
        "ur_description/urdf/ur3_robot.urdf", home=(0, -_HALF_PI, _HALF_PI, -_HALF_PI, -_HALF_PI, 0)
    ),
    "ur5": RobotEntry(
        "ur_description/urdf/ur5_robot.urdf", home=(0, -_HALF_PI, _HALF_PI, -_HALF_PI, -_HALF_PI, 0)
    ),
    "ur10": RobotEntry(
        "ur_description/urdf/ur10_robot.urdf", home=(0, -_HALF_PI, _HALF_PI, -_HALF_PI, -_HALF_PI, 0)
    ),
    "panda": RobotEntry(
        "panda_description/urdf/panda.urdf",
        locked=(("panda_finger_joint1", 0.0), ("panda_finger_joint2", 0.0)),
        home=(0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785),
    ),
    "kinova": RobotEntry("kinova_description/robots/kinova.urdf", home=(0.0, 3.14, 3.14, 3.14, 3.14, 0.0)),
    "xarm7": RobotEntry("xarm_description/urdf/xarm7.urdf", home=(0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0)),
    "z1": RobotEntry(
        "z1_description/urdf/z1.urdf", locked=(("jointGripper", 0.0),), home=(0.0, 1.0, -1.0, 0.0, 0.0, 0.0)
    ),
    "so100": RobotEntry(
        "so_arm_description/urdf/so100.urdf", locked=(("gripper", 0.0),), home=(0.0, 1.7, -1.5, -0.6, 0.0)
    ),
    "so101": RobotEntry("so_arm_description/urdf/so101.urdf", locked=(("gripper", 0.0),), home=(0.0,) * 5),
}
"""Fixed-base arms of example-robot-data accepted by name (``load_robot("panda")``).

Grippers are locked closed (finger position 0, at its lower limit). Every ``home`` is an
assumption (Panda's is Franka's usual "ready" pose)."""


@dataclass(frozen=True)
class ArmParameters:
    """What an :class:`~scara_pin.model.arm.Arm` was built from (hashable, JSON-ready by fields).

    Attributes
    ----------
    name : str
        Registered name, or the URDF's ``<robot name>``.
    urdf : str
        The URDF file.
    joint_names : tuple of str
        The n joints, in Pinocchio's order.
    locked : tuple of (str, float)
        Joints removed and their positions [rad or m].
    continuous : tuple of str
        Continuous joints, simulated as revolute joints without position limits.
    masses : tuple of float
        Mass of each body of the (reduced) model [kg], locked links merged.
    mass_scale : float
        Factor every body's mass and rotational inertia carries against the URDF [-].
    armature : tuple of float
        Motor inertia per joint [kg·m² or kg] (an assumption: URDF cannot express it).
    viscous, coulomb : tuple of float
        Friction per joint, viscous [N·m·s/rad or N·s/m] and dry [N·m or N].
    friction_source : tuple of str
        Per joint, where ``viscous`` and ``coulomb`` come from: the URDF's ``<dynamics>`` or an
        assumption (0).
    home : tuple of float
        A configuration [rad or m] clear of the limits (the centre of default trajectories); unless
        given to :func:`load_arm`, an assumption: a URDF has none.
    effort_limit : tuple of float
        Joint effort limits from the URDF [N·m or N].
    payload : tuple of (str, float)
        Point masses added by :func:`with_payload`: (frame, mass [kg]).
    g0 : float
        Gravity [m/s²] along -z (Pinocchio's default 9.81; an assumption).
    """

    name: str
    urdf: str
    joint_names: tuple[str, ...]
    locked: tuple[tuple[str, float], ...]
    continuous: tuple[str, ...]
    masses: tuple[float, ...]
    mass_scale: float
    armature: tuple[float, ...]
    viscous: tuple[float, ...]
    coulomb: tuple[float, ...]
    friction_source: tuple[str, ...]
    home: tuple[float, ...] = field(default=())
    effort_limit: tuple[float, ...] = field(default=())
    payload: tuple[tuple[str, float], ...] = field(default=())
    g0: float = 9.81


def _package_dirs(path: Path) -> list[str]:
    """Folders ``package://`` mesh paths are looked up in: the URDF's folder and its 4 parents.

    example-robot-data writes ``package://example-robot-data/robots/<robot>/meshes/...``, so
    its root is the 4th parent of ``robots/<robot>/urdf/<file>.urdf``.
    """
    return [str(p) for p in [path.parent, *list(path.parents)[1:5]]]


def _unbounded_continuous(text: str, source: str) -> tuple[str, tuple[str, ...]]:
    """Rewrite continuous joints as revolute joints with infinite position limits."""
    root = parse_xml(text, source=source)
    names = []
    for joint in root.iter("joint"):
        if joint.get("type") != "continuous":
            continue
        names.append(str(joint.get("name")))
        joint.set("type", "revolute")
        limit = joint.find("limit")
        if limit is None:
            limit = etree.SubElement(joint, "limit", effort="0", velocity="0")
        limit.set("lower", "-1")  # urdfdom refuses "inf": the model's limits are set after parsing
        limit.set("upper", "1")
    if not names:
        return text, ()
    return etree.tostring(root, encoding="unicode"), tuple(names)


def _distinct_link_names(text: str, source: str) -> str:
    """Rename each link that shares its name with a joint to ``<name>_link``.

    Pinocchio's ``buildReducedModel`` looks frames up by name alone and fails when a link's
    frame and a joint's frame have the same name (Pinocchio issue #2313), as in
    example-robot-data's SO-100 (link and joint ``gripper``). Joints keep their names: they
    are the arm's coordinates. The link's frame, e.g. for :func:`with_payload`, is then
    ``<name>_link``.
    """
    root = parse_xml(text, source=source)
    joints = {str(j.get("name")) for j in root.iter("joint")}
    links = {str(link.get("name")) for link in root.iter("link")}
    renamed: dict[str, str] = {}
    for name in sorted(joints & links):
        new = f"{name}_link"
        while new in links or new in joints:
            new += "_"
        renamed[name] = new
        links.add(new)
    if not renamed:
        return text
    for element in root.iter("link", "parent", "child", "gazebo"):
        attr = {"link": "name", "gazebo": "reference"}.get(str(element.tag), "link")
        value = element.get(attr)
        if value in renamed:
            element.set(attr, renamed[value])
    return str(etree.tostring(root, encoding="unicode"))


def _locked_configuration(
    model: Any, ydf: Any, locked: Mapping[str, float], source: str
) -> tuple[list[int], Array]:
    """Joint ids to lock and the full configuration holding them at their stated positions."""
    q = pin.neutral(model)
    ids = []
    for name, value in locked.items():
        if not model.existJointName(name):
            raise ParameterError(f"cannot lock joint {name!r}: '{source}' has joints {list(model.names[1:])}")
        j = model.getJointId(name)
        lo, hi = model.lowerPositionLimit[model.idx_qs[j]], model.upperPositionLimit[model.idx_qs[j]]
        if not (isinstance(value, int | float) and math.isfinite(value) and lo <= value <= hi):
            raise ParameterError(
                f"joint {name!r} must be locked within its limits [{lo:g}, {hi:g}], got {value!r}"
            )
        q[model.idx_qs[j]] = float(value)
        ids.append(j)
    for joint in ydf.robot.joints:
        if joint.mimic is None:
            continue
        master = joint.mimic.joint
        if joint.name not in locked or master not in locked:
            raise ModelStructureError(
                f"joint {joint.name!r} of '{source}' mimics {master!r}: mimic joints are not simulated; "
                f"lock both, e.g. locked={{{joint.name!r}: 0.0, {master!r}: 0.0}}"
            )
        expected = (joint.mimic.multiplier or 1.0) * locked[master] + (joint.mimic.offset or 0.0)
        if not math.isclose(locked[joint.name], expected, abs_tol=1e-12):
            raise ParameterError(
                f"joint {joint.name!r} mimics {master!r}: lock it at {expected:g}, not {locked[joint.name]:g}"
            )
    return sorted(ids), q


def _require_inertia(model: Any, q: Array, names: Sequence[str], source: str) -> None:
    """Refuse an arm whose joint-space inertia M(q) + armature is not positive definite.

    ABA and computed torque both need M⁻¹: a joint that moves no mass (links without
    ``<inertial>``) would make every simulation step NaN.
    """
    M = pin.crba(model, model.createData(), q)
    M = np.triu(M) + np.triu(M, 1).T
    if np.all(np.isfinite(M)):
        try:
            np.linalg.cholesky(M)
            return
        except np.linalg.LinAlgError:
            pass
    diagonal = np.diag(M)
    light = [name for name, m in zip(names, diagonal.tolist(), strict=True) if not m > 1e-12 * diagonal.max()]
    raise ModelStructureError(
        f"the joint-space inertia M(q) of '{source}' at q = {q.tolist()} is not positive definite"
        + (f": joints {light} move no mass or inertia" if light else "")
        + "; give every moving link an <inertial> (mass and inertia), or give the joints an armature"
    )


def _friction(ydf: Any, names: Sequence[str]) -> tuple[tuple[float, ...], tuple[float, ...], tuple[str, ...]]:
    """Viscous and dry friction per joint from URDF ``<dynamics>``, 0 (an assumption) elsewhere."""
    joints = {j.name: j for j in ydf.robot.joints}
    viscous, coulomb, source = [], [], []
    for name in names:
        dyn = joints[name].dynamics
        damping = None if dyn is None else dyn.damping
        dry = None if dyn is None else dyn.friction
        viscous.append(float(damping or 0.0))
        coulomb.append(float(dry or 0.0))
        given = [w for w, x in (("damping", damping), ("friction", dry)) if x is not None]
        missing = [w for w, x in (("damping", damping), ("friction", dry)) if x is None]
        text = f"URDF <dynamics {' '.join(given)}>" if given else ""
        if missing:
            text += ("; " if text else "") + f"assumption: {' and '.join(missing)} = 0 (not in the URDF)"
        source.append(text)
    return tuple(viscous), tuple(coulomb), tuple(source)


def load_arm(
    urdf: str | PathLike[str],
    *,
    locked: Mapping[str, float] | None = None,
    armature: Sequence[float] | float = 0.0,
    package_dirs: Sequence[str] | None = None,
    home: Sequence[float] | None = None,
    g0: float = 9.81,
) -> Arm:
    """Load any fixed-base arm from a URDF file, or a registered arm by name (:data:`ROBOTS`).

    Parameters
    ----------
    urdf : str or path-like
        A name of :data:`ROBOTS` (``"ur5"``, ``"panda"``, ...), or a URDF file.
    locked : mapping of str to float, optional
        Joints to remove, at these positions [rad or m] (default: the registry's, or none).
    armature : float or sequence of float
        Motor inertia per remaining joint [kg·m² or kg]; default 0, an assumption.
    package_dirs : sequence of str, optional
        Where ``package://`` meshes are found (default: the URDF's folder and its 4 parents).
    home : sequence of float, optional
        A configuration clear of the limits (default: the registry's, else the middle of the
        finite limits and 0 for unbounded joints).
    g0 : float
        Gravity along -z [m/s²]; default Pinocchio's 9.81, an assumption (URDF has none).

    Raises
    ------
    URDFNotFoundError, URDFError
        Missing, malformed or unsafe file, or the two parsers disagree.
    ModelStructureError
        A joint that is not revolute, prismatic, continuous or fixed; an unlocked mimic joint;
        no joint left.
    ParameterError
        A locked joint that does not exist or a position outside its limits; bad armature or
        home.
    """
    if not isinstance(urdf, str | PathLike):
        raise ParameterError(f"urdf must be a robot name or a path, got {type(urdf).__name__}")
    name = str(urdf)
    entry = ROBOTS.get(name)
    if entry is not None:
        from .model_checks import example_robot_urdf

        path = example_robot_urdf(entry.urdf)
        locked = dict(entry.locked) if locked is None else locked
        home = entry.home if home is None else home
    else:
        path = Path(urdf)
        if not path.suffix and not path.exists():
            raise URDFNotFoundError(
                f"no robot named {name!r} and no file '{path}'; robots: {', '.join(ROBOTS)}"
            )
    if locked is not None and not isinstance(locked, Mapping):
        raise ParameterError(
            f"locked must map joint names to positions, e.g. {{'finger_joint': 0.0}}, got {locked!r}"
        )
    locked = dict(locked or {})
    for name_l, value in locked.items():
        if not isinstance(name_l, str) or isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(f"locked must map joint names (str) to positions (numbers), got {locked!r}")
    text = read_urdf(path)
    if locked:
        text = _distinct_link_names(text, str(path))
    text, continuous = _unbounded_continuous(text, str(path))
    full, ydf = checked_models(text, source=str(path))
    bad = [
        f"{j.name} ({j.type})" for j in ydf.robot.joints if j.type not in ("revolute", "prismatic", "fixed")
    ]
    if bad:
        raise ModelStructureError(
            f"an arm has revolute, prismatic, continuous or fixed joints; '{path}' has {bad}"
        )
    ids, q_locked = _locked_configuration(full, ydf, locked, str(path))
    dirs = list(package_dirs) if package_dirs is not None else _package_dirs(path)
    for name_c in continuous:
        j = full.getJointId(name_c)
        full.lowerPositionLimit[full.idx_qs[j]] = -np.inf
        full.upperPositionLimit[full.idx_qs[j]] = np.inf
    try:
        model = pin.buildReducedModel(full, ids, q_locked) if ids else pin.Model(full)
    except (ValueError, RuntimeError) as e:
        raise ModelStructureError(f"Pinocchio could not lock {sorted(locked)} of '{path}': {e}") from e
    if model.nv < 1:
        raise ModelStructureError(f"'{path}' has no joint left to move after locking {sorted(locked)}")
    n = model.nv
    try:
        arm_inertia = np.broadcast_to(np.asarray(armature, dtype=np.float64), (n,)).copy()
    except (TypeError, ValueError) as e:
        raise ParameterError(
            f"armature must be a number or {n} numbers [kg·m² or kg], got {armature!r}"
        ) from e
    if not (np.all(np.isfinite(arm_inertia)) and np.all(arm_inertia >= 0.0)):
        raise ParameterError(f"armature must be finite and >= 0, got {arm_inertia.tolist()}")
    model.armature = arm_inertia
    if not (isinstance(g0, int | float) and math.isfinite(g0) and g0 >= 0.0):
        raise ParameterError(f"g0 must be a finite gravity >= 0 m/s², got {g0!r}")
    model.gravity.linear = np.array([0.0, 0.0, -float(g0)])
    names = tuple(model.names[1:])
    lo, hi = np.asarray(model.lowerPositionLimit), np.asarray(model.upperPositionLimit)
    bounded = np.isfinite(lo) & np.isfinite(hi)
    centre = np.zeros(n)
    centre[bounded] = 0.5 * (lo[bounded] + hi[bounded])
    inverted = np.flatnonzero(lo > hi)
    if inverted.size:
        j = int(inverted[0])
        raise ParameterError(
            f"joint {names[j]!r} of '{path}' has its lower limit {lo[j]:g} above its upper limit {hi[j]:g}: "
            "swap them in the URDF"
        )
    try:
        if isinstance(home, str | bytes):
            raise TypeError("a string")
        home_q = centre if home is None or len(home) == 0 else np.asarray(home, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ParameterError(f"home must be {n} numbers [rad or m], got {home!r}: {e}") from e
    if home_q.shape != (n,) or not np.all((lo <= home_q) & (home_q <= hi)):
        raise ParameterError(
            f"home must be {n} positions within the joint limits, got {np.asarray(home).tolist()}"
        )
    _require_inertia(model, home_q, names, str(path))
    viscous, coulomb, source = _friction(ydf, names)
    params = ArmParameters(
        name=name if entry is not None else str(ydf.robot.name),
        urdf=str(path),
        joint_names=names,
        locked=tuple(sorted(locked.items())),
        continuous=continuous,
        masses=tuple(float(Y.mass) for Y in list(model.inertias)[1:]),
        mass_scale=1.0,
        armature=tuple(arm_inertia.tolist()),
        viscous=viscous,
        coulomb=coulomb,
        friction_source=source,
        home=tuple(float(x) for x in home_q),
        effort_limit=tuple(float(x) for x in model.effortLimit),
        g0=float(-model.gravity.linear[2]),
    )

    def visual() -> Any:
        geom = pinocchio_visual_model(full, text, package_dirs=dirs)
        return pin.buildReducedModel(full, geom, ids, q_locked)[1] if ids else geom

    return Arm(model, params, text, path, (np.array(viscous), np.array(coulomb)), visual_model=visual)


def with_mass_scale(arm: Arm, factor: float) -> Arm:
    """Return a copy of a generic arm whose every body has ``factor`` × its mass and rotational inertia.

    Centres of mass stay; the inertia stays physical. Use it for a plant whose link masses are
    off the controller's model (``factor = 1.1``: 10 % heavier).

    Raises
    ------
    ParameterError
        If ``factor`` is not a positive finite number, or ``arm`` is not a generic arm (the
        thesis arm changes its masses through :meth:`ScaraParameters.with_mass_error`).
    """
    if not isinstance(arm.params, ArmParameters):
        raise ParameterError(
            "with_mass_scale takes a generic arm; for the thesis arm use ScaraParameters.with_mass_error"
        )
    if not (isinstance(factor, int | float) and math.isfinite(factor) and factor > 0.0):
        raise ParameterError(f"the mass factor must be a positive number, got {factor!r}")
    model = pin.Model(arm.model)
    for i in range(1, model.njoints):
        Y = model.inertias[i]
        model.inertias[i] = pin.Inertia(factor * Y.mass, Y.lever, factor * Y.inertia)
    params = replace(
        arm.params,
        masses=tuple(float(Y.mass) for Y in list(model.inertias)[1:]),
        mass_scale=arm.params.mass_scale * float(factor),
    )
    return Arm(
        model, params, arm.urdf_text, arm.urdf_path, arm.friction_coefficients, lambda: arm.visual_model
    )


def arm_variant(
    arm: Arm,
    mass_error: float = 0.0,
    payload: float = 0.0,
    frame: str | None = None,
    *,
    viscous_scale: float = 1.0,
    coulomb_scale: float = 1.0,
) -> Arm:
    """Return a plant off a generic arm: link masses, a payload, friction (in this order).

    Every body's mass and rotational inertia × (1 + ``mass_error``) (:func:`with_mass_scale`),
    then a point mass ``payload`` [kg] at ``frame`` (default: the last link;
    :func:`with_payload`, skipped for 0), then the friction of every joint scaled
    (:func:`with_friction_scale`, skipped for factors 1). The defaults give a copy of ``arm``.
    ``scara-pin track --robot``, sweeps and tuning of a generic arm build their plants here.

    Raises
    ------
    ParameterError
        For a mass factor 1 + ``mass_error`` <= 0, a negative payload or friction factor, an
        unknown frame, or an arm that is not generic.
    """
    plant = with_mass_scale(arm, 1.0 + mass_error)
    if payload != 0.0:
        plant = with_payload(plant, payload, frame)
    if viscous_scale != 1.0 or coulomb_scale != 1.0:
        plant = with_friction_scale(plant, viscous_scale, coulomb_scale)
    return plant


def with_friction_scale(arm: Arm, viscous: float = 1.0, coulomb: float = 1.0) -> Arm:
    """Return a copy of a generic arm with its viscous and dry friction of every joint scaled.

    ``viscous`` multiplies F_v and ``coulomb`` F_c (:attr:`Arm.friction_coefficients`) of every
    joint; 1 keeps them. An arm whose URDF gives no friction has none to scale (0 stays 0).

    Raises
    ------
    ParameterError
        If a factor is not a finite number >= 0, or ``arm`` is not a generic arm (the thesis
        arm's friction is in :class:`ScaraParameters`).
    """
    if not isinstance(arm.params, ArmParameters):
        raise ParameterError(
            "with_friction_scale takes a generic arm; for the thesis arm scale ScaraParameters' friction"
        )
    for what, factor in (("viscous", viscous), ("coulomb", coulomb)):
        if not (isinstance(factor, int | float) and math.isfinite(factor) and factor >= 0.0):
            raise ParameterError(f"the {what} friction factor must be a number >= 0, got {factor!r}")
    fv, fc = (float(f) * x for f, x in zip((viscous, coulomb), arm.friction_coefficients, strict=True))
    params = replace(arm.params, viscous=tuple(fv.tolist()), coulomb=tuple(fc.tolist()))
    return Arm(pin.Model(arm.model), params, arm.urdf_text, arm.urdf_path, (fv, fc), lambda: arm.visual_model)


@cache
def robot_status(name: str, samples: int = 50) -> str:
    """``"available"``, or why the named arm is refused here (missing, invalid, fails checks).

    Available means: the URDF is installed, :func:`load_arm` builds it, it has positive effort
    and speed limits, and :func:`scara_pin.model.model_checks.check_model` passes on its file.

    Raises
    ------
    ParameterError
        For a name not in :data:`ROBOTS`.
    """
    from .model_checks import check_model, example_robot_urdf

    if name not in ROBOTS:
        raise ParameterError(f"unknown robot {name!r}; robots: {', '.join(ROBOTS)}")
    try:
        arm = load_arm(name)
        report = check_model(example_robot_urdf(ROBOTS[name].urdf), samples=samples)
    except ScaraPinError as e:
        return f"refused: {type(e).__name__}: {' '.join(str(e).split())}"
    if not report.passed:
        return f"refused: check_model failed {report.failures}"
    if not (np.all(arm.effort_limit > 0) and np.all(arm.velocity_limit > 0)):
        return "refused: the URDF gives no positive effort or speed limit for every joint"
    return "available"


def with_payload(arm: Arm, mass: float, frame: str | None = None) -> Arm:
    """Return a copy of a generic arm carrying a point mass at the origin of ``frame``.

    The mass [kg] joins the inertia of the link that carries the frame (default: the arm's
    last link frame), e.g. a load in a gripper.

    Raises
    ------
    ParameterError
        If ``mass`` is not a finite number >= 0, the frame does not exist, or ``arm`` is not
        a generic arm (the thesis arm: :meth:`ScaraParameters.with_payload`).
    """
    if not isinstance(arm.params, ArmParameters):
        raise ParameterError(
            "with_payload takes a generic arm; for the thesis arm use ScaraParameters.with_payload"
        )
    if not (isinstance(mass, int | float) and math.isfinite(mass) and mass >= 0.0):
        raise ParameterError(f"the payload must be a mass >= 0 kg, got {mass!r}")
    model = pin.Model(arm.model)
    bodies = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
    name = bodies[-1] if frame is None else frame
    if not (isinstance(name, str) and model.existFrame(name)):
        raise ParameterError(f"no frame {name!r} to carry the payload; links: {bodies}")
    f = model.frames[model.getFrameId(name)]
    point = pin.Inertia(float(mass), np.zeros(3), np.zeros((3, 3)))
    model.inertias[f.parentJoint] = model.inertias[f.parentJoint] + f.placement.act(point)
    params = replace(
        arm.params,
        masses=tuple(float(Y.mass) for Y in list(model.inertias)[1:]),
        payload=(*arm.params.payload, (name, float(mass))),
    )
    return Arm(
        model, params, arm.urdf_text, arm.urdf_path, arm.friction_coefficients, lambda: arm.visual_model
    )
