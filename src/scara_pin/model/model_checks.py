"""Generic physics checks for any fixed-base URDF, independent of the thesis arm.

Each check compares two routes that do not share code:

- ``mass_matrix_crba_vs_rnea``: CRBA's M(q) against M built column by column from RNEA
  (M e_j = RNEA(q, 0, e_j) - RNEA(q, 0, 0));
- ``mass_matrix_asymmetry``: asymmetry of the RNEA-built M (symmetric in exact arithmetic);
- ``mass_matrix_min_eigenvalue``: smallest eigenvalue of M, relative to the largest (> 0);
- ``aba_rnea_identity``: |ABA(q, q̇, RNEA(q, q̇, q̈)) - q̈|;
- ``energy_balance``: dE/dt from central differences of E = T + V along (q̇, q̈) against the
  power q̇ᵀτ, the energy balance of an unforced-by-friction rigid system;
- ``yourdfpy_fk``: every link frame from yourdfpy against Pinocchio's frame of that link.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..core.exceptions import ModelStructureError, URDFNotFoundError
from ..core.limits import check_count
from .urdf_io import checked_models, read_urdf

__all__ = ["TOLERANCES", "ModelCheckReport", "check_model", "example_robot_urdf"]

Array = NDArray[np.float64]

TOLERANCES = {
    "mass_matrix_crba_vs_rnea": 1e-9,
    "mass_matrix_asymmetry": 1e-9,
    "aba_rnea_identity": 1e-7,
    "energy_balance": 1e-6,
    "yourdfpy_fk": 1e-9,
}
"""Relative tolerances of the checks (scaled by the magnitude of the compared quantities)."""


@dataclass(frozen=True)
class ModelCheckReport:
    """Outcome of :func:`check_model`.

    Attributes
    ----------
    urdf_path : pathlib.Path
        The URDF checked.
    robot_name : str
        Its ``<robot name>``.
    nq, nv : int
        Pinocchio configuration and velocity sizes.
    samples, seed : int
        Number of random states and their seed.
    errors : dict of str to float
        Worst relative error of each check (``mass_matrix_min_eigenvalue``: smallest
        eigenvalue over largest, which must be positive).
    """

    urdf_path: Path
    robot_name: str
    nq: int
    nv: int
    samples: int
    seed: int
    errors: dict[str, float]

    @property
    def failures(self) -> list[str]:
        """Names of the checks that failed."""
        bad = [k for k, tol in TOLERANCES.items() if not self.errors[k] <= tol]
        if not self.errors["mass_matrix_min_eigenvalue"] > 0.0:
            bad.append("mass_matrix_min_eigenvalue")
        return bad

    @property
    def passed(self) -> bool:
        """True when every check is within its tolerance."""
        return not self.failures

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary of the report."""
        return {
            "urdf": str(self.urdf_path),
            "robot": self.robot_name,
            "nq": self.nq,
            "nv": self.nv,
            "samples": self.samples,
            "seed": self.seed,
            "errors": self.errors,
            "tolerances": TOLERANCES,
            "passed": self.passed,
        }


def example_robot_urdf(relative_path: str) -> Path:
    """Path of a URDF shipped by the ``example-robot-data`` package.

    Parameters
    ----------
    relative_path : str
        Path below its ``robots/`` folder, e.g. ``"ur_description/urdf/ur5_robot.urdf"``.

    Raises
    ------
    URDFNotFoundError
        If example-robot-data is not installed or has no such file.
    """
    from importlib.metadata import PackageNotFoundError, distribution

    try:
        dist = distribution("example-robot-data")
    except PackageNotFoundError as e:
        raise URDFNotFoundError("example-robot-data is not installed: pip install example-robot-data") from e
    suffix = "example-robot-data/robots/" + relative_path.lstrip("/")
    for f in dist.files or []:
        if str(f).endswith(suffix):
            return Path(str(dist.locate_file(f)))
    raise URDFNotFoundError(f"example-robot-data has no robots/{relative_path}")


def _angles_to_q(model: Any, names: list[str], angles: Array) -> Array:
    """Pinocchio configuration from one scalar per joint (continuous joints as cos/sin)."""
    q = np.zeros(model.nq)
    for name, value in zip(names, angles, strict=True):
        j = model.joints[model.getJointId(name)]
        if j.nq == 1:
            q[j.idx_q] = value
        else:
            q[j.idx_q : j.idx_q + 2] = (np.cos(value), np.sin(value))
    return q


def check_model(urdf_path: str | PathLike[str], *, samples: int = 50, seed: int = 0) -> ModelCheckReport:
    """Run generic rigid-body physics checks on any fixed-base URDF.

    Parameters
    ----------
    urdf_path : str or path-like
        The URDF. Meshes are not loaded; only kinematics and inertias matter.
    samples : int
        Number of seeded random states (q within finite limits, else [-π, π] or [-1, 1] m).
    seed : int
        Seed of ``numpy.random.default_rng``.

    Raises
    ------
    URDFNotFoundError, URDFError
        Missing, malformed or unsafe file; a diagnostic of Pinocchio's parser; a disagreement
        between Pinocchio's model and yourdfpy's reading of the file; an inertia that is not
        physical (:func:`scara_pin.model.urdf_io.check_parsers_agree`).
    ParameterError
        If ``samples`` or ``seed`` is not a non-negative integer (``samples`` >= 1).
    LimitExceededError
        If ``samples`` exceeds the limit ``check_states``.
    ModelStructureError
        A joint type the checks do not handle (floating, planar). Mimic joints follow their
        master in the forward-kinematics check and are free joints in Pinocchio's dynamics.
    """
    if not isinstance(urdf_path, (str, PathLike)):
        raise URDFNotFoundError(f"urdf_path must be a str or path-like, got {type(urdf_path).__name__}")
    samples = check_count("samples", samples, limit="check_states")
    seed = check_count("seed", seed, minimum=0)
    path = Path(urdf_path)
    text = read_urdf(path)
    model, ydf = checked_models(text, source=str(path))
    data = model.createData()
    moving = [j for j in ydf.robot.joints if j.type != "fixed"]
    unsupported = [
        f"{j.name} ({j.type})" for j in moving if j.type not in ("revolute", "continuous", "prismatic")
    ]
    if unsupported:
        raise ModelStructureError(
            f"check_model handles revolute, continuous and prismatic joints; '{path}' has {unsupported}"
        )
    actuated = [j for j in moving if j.mimic is None]
    index = {j.name: k for k, j in enumerate(actuated)}
    rng = np.random.default_rng(seed)
    errors = dict.fromkeys(TOLERANCES, 0.0)
    errors["mass_matrix_min_eigenvalue"] = np.inf

    def worse(name: str, value: float, *, lower: bool = False) -> None:
        """Keep the worst value of check ``name``; NaN is the worst of all (Python's max drops it)."""
        old = errors[name]
        if not math.isnan(old) and (math.isnan(value) or (value < old if lower else value > old)):
            errors[name] = value

    for _ in range(samples):
        angles = np.empty(len(actuated))
        for k, j in enumerate(actuated):
            lim = j.limit
            if (
                j.type != "continuous"
                and lim is not None
                and lim.lower is not None
                and lim.upper is not None
                and lim.lower < lim.upper
                and math.isfinite(lim.upper - lim.lower)  # limits of ±1e308: as if there were none
            ):
                angles[k] = rng.uniform(lim.lower, lim.upper)
            else:
                angles[k] = rng.uniform(-np.pi, np.pi) if j.type != "prismatic" else rng.uniform(-1.0, 1.0)
        values = [
            angles[index[j.name]]
            if j.mimic is None
            else (j.mimic.multiplier or 1.0) * angles[index[j.mimic.joint]] + (j.mimic.offset or 0.0)
            for j in moving
        ]
        q = _angles_to_q(model, [j.name for j in moving], np.asarray(values))
        v = rng.normal(size=model.nv)
        a = rng.normal(size=model.nv)

        M_crba = np.triu(pin.crba(model, data, q))
        b = pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv)).copy()
        M = np.column_stack([pin.rnea(model, data, q, np.zeros(model.nv), e) - b for e in np.eye(model.nv)])
        scale = max(1.0, float(np.abs(M).max()))
        worse("mass_matrix_crba_vs_rnea", float(np.abs(np.triu(M) - M_crba).max()) / scale)
        worse("mass_matrix_asymmetry", float(np.abs(M - M.T).max()) / scale)
        eig = np.linalg.eigvalsh(0.5 * (M + M.T)) if np.isfinite(M).all() else np.full(model.nv, np.nan)
        # a massless chain (M = 0: a link without <inertial>) has no positive eigenvalue: ratio 0
        ratio = float(eig[0] / eig[-1]) if eig[-1] > 0.0 else (0.0 if eig[-1] == 0.0 else math.nan)
        worse("mass_matrix_min_eigenvalue", ratio, lower=True)

        tau = pin.rnea(model, data, q, v, a).copy()
        a_back = pin.aba(model, data, q, v, tau)
        worse("aba_rnea_identity", float(np.abs(a_back - a).max()) / (1.0 + float(np.abs(a).max())))

        h = 1e-5

        def energy(qq: Array, vv: Array) -> float:
            return float(
                pin.computeKineticEnergy(model, data, qq, vv) + pin.computePotentialEnergy(model, data, qq)
            )

        e_plus = energy(pin.integrate(model, q, h * v), v + h * a)
        e_minus = energy(pin.integrate(model, q, -h * v), v - h * a)
        power = float(v @ tau)
        err = abs((e_plus - e_minus) / (2 * h) - power) / (1.0 + abs(power) + abs(energy(q, v)))
        worse("energy_balance", err)

        ydf.update_cfg(angles)
        pin.framesForwardKinematics(model, data, q)
        for link in ydf.link_map:
            if not model.existFrame(link, pin.FrameType.BODY):
                continue
            T = np.asarray(ydf.get_transform(link, ydf.base_link))
            ref = data.oMf[model.getFrameId(link, pin.FrameType.BODY)].homogeneous
            worse("yourdfpy_fk", float(np.abs(T - ref).max()) / (1.0 + float(np.abs(ref[:3, 3]).max())))
    return ModelCheckReport(path, str(ydf.robot.name), int(model.nq), int(model.nv), samples, seed, errors)
