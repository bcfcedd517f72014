"""scara_pin: the thesis SCARA arm in Pinocchio, its closed form, errata, TSK control and playback.

Quick start::

    import scara_pin
    robot = scara_pin.load_robot()          # the shipped URDF, scara_pin.URDF_PATH
    report = scara_pin.cross_check()        # closed form vs Pinocchio vs yourdfpy
    panda = scara_pin.load_robot("panda")   # any example-robot-data arm by name (an Arm)
    arm = scara_pin.load_arm("my_arm.urdf") # or any fixed-base URDF
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from .arms import load_arm
from .errata import ERRATA, Erratum
from .exceptions import (
    MissingDependencyError,
    ModelStructureError,
    ParameterError,
    ScaraPinError,
    StateError,
    URDFError,
    URDFNotFoundError,
    WorkspaceError,
)
from .model_checks import ModelCheckReport, check_model
from .parameters import THESIS_G0, ScaraParameters
from .robot import Arm, Robot, load_robot
from .validation import CrossCheckReport, cross_check

try:
    __version__ = version("scara-pin")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"

URDF_PATH: Path = Path(__file__).resolve().parent / "urdf" / "scara.urdf"
"""The shipped URDF of the thesis arm (equal to ``ScaraParameters().to_urdf()``)."""

__all__ = [
    "ERRATA",
    "THESIS_G0",
    "URDF_PATH",
    "Arm",
    "CrossCheckReport",
    "Erratum",
    "MissingDependencyError",
    "ModelCheckReport",
    "ModelStructureError",
    "ParameterError",
    "Robot",
    "ScaraParameters",
    "ScaraPinError",
    "StateError",
    "URDFError",
    "URDFNotFoundError",
    "WorkspaceError",
    "__version__",
    "check_model",
    "cross_check",
    "load_arm",
    "load_robot",
]
