"""The thesis SCARA arm as an :class:`~scara_pin.model.arm.Arm`, and :func:`load_robot`.

:class:`Robot` is one arm of the generic kind with the thesis layer (:class:`ScaraParameters`,
closed form, cross-checks) on top; :func:`load_robot` loads it, or a named arm of
:data:`scara_pin.model.arms.ROBOTS`.
"""

from __future__ import annotations

import functools
from os import PathLike
from pathlib import Path
from typing import Any, Literal, overload

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..core.exceptions import ParameterError
from ..core.friction import arm_side_coefficients
from ..model.arm import Arm, Array
from ..model.arms import ROBOTS, load_arm
from ..model.urdf_io import checked_models, pinocchio_model, read_urdf
from .parameters import URDF_PATH, ScaraParameters

__all__ = ["Robot", "load_robot"]


class Robot(Arm):
    """Pinocchio model and workspace of the thesis SCARA arm: an :class:`Arm` with n = 3.

    Build it with :func:`load_robot`. It adds the thesis layer to the generic arm: its
    :class:`ScaraParameters` (from which the closed form of :mod:`scara_pin.thesis.closed_form` and the
    cross-checks work), armature N²J (thesis eq. A.43) and friction N² f_v, N f_c (eq. A.45,
    corrected) from those parameters, and the thesis end-effector point (eq. A.5).

    Attributes
    ----------
    model : pinocchio.Model
        Immutable description (armature N²J, gravity -g0 along z).
    data : pinocchio.Data
        Mutable workspace of ``model``; methods overwrite it.
    params : ScaraParameters
        The parameters the model was built from (or read from the URDF with yourdfpy).
    urdf_text : str
        The URDF the model was built from.
    urdf_path : pathlib.Path or None
        The file it was read from, or ``None`` when built from ``params``.
    """

    params: ScaraParameters

    def __init__(self, model: Any, params: ScaraParameters, urdf_text: str, urdf_path: Path | None) -> None:
        friction = arm_side_coefficients(params.gear_ratio, params.viscous_friction, params.coulomb_friction)
        super().__init__(model, params, urdf_text, urdf_path, friction)

    def __repr__(self) -> str:
        src = str(self.urdf_path) if self.urdf_path is not None else "ScaraParameters"
        return f"Robot(nq={self.model.nq}, joints={list(self.joint_names)}, source={src!r})"

    def end_effector_position(self, q: ArrayLike) -> Array:
        """Position of the end-effector point in the base frame in [m].

        The point is the origin of the prismatic joint's child link (``link3``), where the
        thesis puts P = (P_x, P_y, P_z) (eq. A.5).
        """

        def one(qi: Array) -> Array:
            pin.forwardKinematics(self.model, self.data, qi)
            return np.array(self.data.oMi[3].translation)

        return self._each(one, q, names=("q",))


def _check_finite_model(model: Any, params: ScaraParameters) -> None:
    """Refuse parameters whose dynamics overflow: M(q) and g(q) finite, M positive definite."""
    data = model.createData()
    lo, hi = np.asarray(params.position_lower), np.asarray(params.position_upper)
    for q in (0.5 * (lo + hi), lo, hi):
        M = pin.crba(model, data, q)
        g = pin.computeGeneralizedGravity(model, data, q)
        sym = np.triu(M) + np.triu(M, 1).T
        if not (np.all(np.isfinite(sym)) and np.all(np.isfinite(g))) or np.linalg.eigvalsh(sym)[0] <= 0.0:
            raise ParameterError(
                f"the parameters give non-finite or singular dynamics at q = {q.tolist()} "
                f"(m1, m2, m3 = {params.m1:.3g}, {params.m2:.3g}, {params.m3:.3g} kg; "
                f"l1, l2 = {params.l1:.3g}, {params.l2:.3g} m): use physically meaningful values"
            )


RobotName = Literal["ur3", "ur5", "ur10", "panda", "kinova", "xarm7", "z1", "so100", "so101"]
"""The names of :data:`scara_pin.model.arms.ROBOTS` (for type checkers)."""


@overload
def load_robot(urdf_path: RobotName, *, params: None = None) -> Arm: ...  # type: ignore[overload-overlap]


@overload
def load_robot(
    urdf_path: str | PathLike[str] | None = None, *, params: ScaraParameters | None = None
) -> Robot: ...


def load_robot(urdf_path: str | PathLike[str] | None = None, *, params: ScaraParameters | None = None) -> Arm:
    """Load the thesis arm into Pinocchio, or a named arm of :data:`scara_pin.model.arms.ROBOTS`.

    ``load_robot("ur5")``, ``load_robot("panda")``, ... return a generic :class:`Arm`
    (:func:`scara_pin.model.arms.load_arm`); any other argument is the thesis arm (a path is read as
    an RRP SCARA and refused if it is not one: load other URDFs with ``load_arm(path)``).

    A file is read by both parsers, and Pinocchio's model must agree with yourdfpy's reading of
    the same file (:func:`scara_pin.model.urdf_io.check_parsers_agree`): every mass, centre of mass,
    inertia, joint origin, axis and limit.

    Parameters
    ----------
    urdf_path : str or path-like, optional
        URDF of an RRP SCARA; defaults to the shipped :data:`scara_pin.URDF_PATH`. Its
        parameters are read independently with yourdfpy (:meth:`ScaraParameters.from_urdf`).
    params : ScaraParameters, optional
        Build the model for these parameters instead (via :meth:`ScaraParameters.to_urdf`),
        e.g. generic values for cross-checks. Give ``urdf_path`` or ``params``, not both.

    Raises
    ------
    URDFNotFoundError, URDFError, ModelStructureError
        On a missing, malformed, unsafe or wrongly shaped URDF, any diagnostic of Pinocchio's
        parser, a disagreement of the two parsers, or an inertia that is not physical.
    ParameterError
        If both ``urdf_path`` and ``params`` are given, ``params`` is not a
        :class:`ScaraParameters`, or its dynamics are not finite (e.g. m3 = 1e308 kg).
    """
    if urdf_path is not None and params is not None:
        raise ParameterError("load_robot takes urdf_path or params, not both: drop one of them")
    if params is not None and not isinstance(params, ScaraParameters):
        raise ParameterError(f"params must be a ScaraParameters, got {type(params).__name__}")
    if urdf_path is not None and not isinstance(urdf_path, (str, PathLike)):
        raise ParameterError(f"urdf_path must be a str or path-like, got {type(urdf_path).__name__}")
    if (
        isinstance(urdf_path, str)
        and params is None
        and (urdf_path in ROBOTS or not (Path(urdf_path).suffix or Path(urdf_path).exists()))
    ):
        return load_arm(urdf_path)  # a name; one that is not registered: load_arm lists the names
    path: Path | None = None
    if params is None:
        path = Path(urdf_path) if urdf_path is not None else URDF_PATH
        text = read_urdf(path)
        params = ScaraParameters.from_urdf(path)
        model, _ = checked_models(text, source=str(path))
    else:
        model, text = _built(params)
        return Robot(model.copy(), params, text, None)  # its own copy: robots never share a model
    _check_finite_model(model, params)
    model.armature = np.asarray(params.armature, dtype=np.float64)
    model.gravity.linear = np.array([0.0, 0.0, -params.g0])
    return Robot(model, params, text, path)


@functools.lru_cache(maxsize=64)
def _built(params: ScaraParameters) -> tuple[Any, str]:
    """Build the model and URDF of ``params`` once (plant and nominal often share parameters)."""
    text = params.to_urdf()
    model = pinocchio_model(text, source="ScaraParameters.to_urdf()")
    _check_finite_model(model, params)
    model.armature = np.asarray(params.armature, dtype=np.float64)
    model.gravity.linear = np.array([0.0, 0.0, -params.g0])
    return model, text
