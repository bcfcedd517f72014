"""scara_pin: the thesis SCARA arm in Pinocchio, its closed form, errata, TSK control and playback.

Quick start::

    import scara_pin
    robot = scara_pin.load_robot()          # the shipped URDF, scara_pin.URDF_PATH
    report = scara_pin.cross_check()        # closed form vs Pinocchio vs yourdfpy
    panda = scara_pin.load_robot("panda")   # any example-robot-data arm by name (an Arm)
    arm = scara_pin.load_arm("my_arm.urdf") # or any fixed-base URDF

    # a tracking run: the thesis loop on the thesis trajectory, 2 s
    loop = scara_pin.FuzzyComputedTorque(robot)
    run = scara_pin.simulate(robot, loop, scara_pin.ThesisTrajectory(), 2.0)
    print(scara_pin.tracking_metrics(run))

This module is the public face; the layers below it (``core``, ``model``, ``thesis``, ``fuzzy``,
``control``, ``sim``, ``sweep``, ``report``, ``viz``, ``cli``) import only downwards.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from .control.adaptive import AdaptiveFuzzyComputedTorque, IntegralFuzzyComputedTorque, IntegralFuzzyPD
from .control.controllers import PID, ComputedTorquePD, Controller, FuzzyComputedTorque, FuzzyGains, FuzzyPD
from .control.factory import ARM_CONTROLLERS, CONTROLLERS, make_controller
from .core.exceptions import (
    FISFormatError,
    FISUnsupportedError,
    LimitExceededError,
    MissingDependencyError,
    ModelStructureError,
    OutputPathError,
    ParameterError,
    ResultFileError,
    ResultNotFoundError,
    ScaraPinError,
    SimulationDivergedError,
    StateError,
    SweepError,
    SweepSpecError,
    SweepStoreError,
    URDFError,
    URDFNotFoundError,
    ViewerError,
    WorkspaceError,
)
from .fuzzy.tsk import TSKFis, thesis_fis
from .model.arm import Arm
from .model.arms import ROBOTS, load_arm, with_mass_scale, with_payload
from .model.model_checks import ModelCheckReport, check_model
from .sim.batch import BatchResult, simulate_batch
from .sim.metrics import TrackingMetrics, tracking_metrics
from .sim.result import SimulationResult
from .sim.simulation import simulate
from .sim.trajectory import (
    ArmCircle,
    CircleTrajectory,
    JointSinusoid,
    QuinticTrajectory,
    ThesisTrajectory,
    Trajectory,
    scenario,
)
from .thesis.errata import ERRATA, Erratum
from .thesis.parameters import THESIS_G0, URDF_PATH, ScaraParameters
from .thesis.robot import Robot, load_robot
from .thesis.validation import CrossCheckReport, cross_check

try:
    __version__ = version("scara-pin")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"


__all__ = [
    "ARM_CONTROLLERS",
    "CONTROLLERS",
    "ERRATA",
    "PID",
    "ROBOTS",
    "THESIS_G0",
    "URDF_PATH",
    "AdaptiveFuzzyComputedTorque",
    "Arm",
    "ArmCircle",
    "BatchResult",
    "CircleTrajectory",
    "ComputedTorquePD",
    "Controller",
    "CrossCheckReport",
    "Erratum",
    "FISFormatError",
    "FISUnsupportedError",
    "FuzzyComputedTorque",
    "FuzzyGains",
    "FuzzyPD",
    "IntegralFuzzyComputedTorque",
    "IntegralFuzzyPD",
    "JointSinusoid",
    "LimitExceededError",
    "MissingDependencyError",
    "ModelCheckReport",
    "ModelStructureError",
    "OutputPathError",
    "ParameterError",
    "QuinticTrajectory",
    "ResultFileError",
    "ResultNotFoundError",
    "Robot",
    "ScaraParameters",
    "ScaraPinError",
    "SimulationDivergedError",
    "SimulationResult",
    "StateError",
    "SweepError",
    "SweepSpecError",
    "SweepStoreError",
    "TSKFis",
    "ThesisTrajectory",
    "TrackingMetrics",
    "Trajectory",
    "URDFError",
    "URDFNotFoundError",
    "ViewerError",
    "WorkspaceError",
    "__version__",
    "check_model",
    "cross_check",
    "load_arm",
    "load_robot",
    "make_controller",
    "scenario",
    "simulate",
    "simulate_batch",
    "thesis_fis",
    "tracking_metrics",
    "with_mass_scale",
    "with_payload",
]
