"""The exception hierarchy of scara_pin.

Every error the package raises on bad input is a :class:`ScaraPinError`. Each subclass
also inherits the natural built-in exception, so ``except ValueError`` keeps working for
callers who do not know this package. Messages say what was received, what is valid and
how to fix it.
"""

from __future__ import annotations

__all__ = [
    "MissingDependencyError",
    "ModelStructureError",
    "ParameterError",
    "ResultFileError",
    "ResultNotFoundError",
    "ScaraPinError",
    "SimulationDivergedError",
    "StateError",
    "URDFError",
    "URDFNotFoundError",
    "ViewerError",
    "WorkspaceError",
]


class ScaraPinError(Exception):
    """Base class of every error raised by scara_pin."""


class URDFNotFoundError(ScaraPinError, FileNotFoundError):
    """A URDF path does not name a readable file."""


class URDFError(ScaraPinError, ValueError):
    """A URDF is malformed, unsafe (DOCTYPE / entities) or rejected by a parser."""


class ModelStructureError(ScaraPinError, ValueError):
    """A URDF parses but is not the RRP SCARA chain the closed form describes."""


class ParameterError(ScaraPinError, ValueError):
    """A physical parameter is out of its valid range (e.g. a zero mass)."""


class StateError(ScaraPinError, ValueError):
    """A joint state (q, v, a or tau) has the wrong shape or non-finite entries."""


class WorkspaceError(ScaraPinError, ValueError):
    """An inverse-kinematics target lies outside the arm's workspace (thesis §2.2, step 8)."""


class MissingDependencyError(ScaraPinError, ImportError):
    """An optional dependency is needed for this feature and is not installed."""


class SimulationDivergedError(ScaraPinError, RuntimeError):
    """A closed-loop simulation produced a non-finite or runaway state."""


class ResultNotFoundError(ScaraPinError, FileNotFoundError):
    """A saved simulation result file does not exist."""


class ResultFileError(ScaraPinError, ValueError):
    """A simulation result file is truncated, corrupt, inconsistent or from another robot."""


class ViewerError(ScaraPinError, RuntimeError):
    """The meshcat viewer could not start or serve (e.g. no free port)."""
