"""The exception hierarchy of scara_pin.

Every error the package raises on bad input is a :class:`ScaraPinError`. Each subclass
also inherits the natural built-in exception, so ``except ValueError`` keeps working for
callers who do not know this package. Messages say what was received, what is valid and
how to fix it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

__all__ = [
    "FISFormatError",
    "FISUnsupportedError",
    "LimitExceededError",
    "MissingDependencyError",
    "ModelStructureError",
    "OutputPathError",
    "ParameterError",
    "ResultFileError",
    "ResultNotFoundError",
    "ScaraPinError",
    "SimulationDivergedError",
    "StateError",
    "SweepError",
    "SweepSpecError",
    "SweepStoreError",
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


class FISFormatError(ScaraPinError, ValueError):
    """A MATLAB ``.fis`` or fuzzylite ``.fll`` file is malformed (message names the line)."""


class FISUnsupportedError(FISFormatError):
    """A fuzzy-system file uses a feature the TSK engine lacks (Mamdani, OR rules, hedges, ...)."""


class LimitExceededError(ScaraPinError, ValueError):
    """An input would need more memory or time than a named limit allows (:mod:`scara_pin.core.limits`).

    Attributes
    ----------
    limit : str
        The limit's name.
    value : float
        What was requested.
    maximum : int
        The limit's current value.
    """

    def __init__(self, message: str, limit: str = "", value: float = 0.0, maximum: int = 0) -> None:
        super().__init__(message, limit, value, maximum)
        self.limit, self.value, self.maximum = limit, value, maximum

    def __str__(self) -> str:
        return str(self.args[0])


class OutputPathError(ScaraPinError, OSError):
    """An output path cannot be written (a directory, or no permission)."""

    def __str__(self) -> str:
        return str(self.args[0])


class SweepSpecError(ParameterError):
    """A sweep specification is malformed: unknown variable, empty grid, bad TOML, ..."""


class SweepStoreError(ScaraPinError, ValueError):
    """A sweep store belongs to another sweep, or one of its files is unreadable."""


class SweepError(ScaraPinError, RuntimeError):
    """Rows of a sweep failed; finished rows are kept in the store.

    The rows, inputs and reasons travel in ``args`` so that the error survives pickling
    between processes and Dask workers.

    Attributes
    ----------
    rows : tuple of int
        Row numbers of the failing rollouts.
    inputs : tuple of dict
        Their variables (as in the table's input columns).
    reasons : tuple of str
        Why each failed (the exception type and message).
    """

    def __init__(
        self,
        message: str,
        rows: Sequence[int] = (),
        inputs: Sequence[Mapping[str, float | str]] = (),
        reasons: Sequence[str] = (),
    ) -> None:
        rows_, inputs_ = tuple(int(r) for r in rows), tuple(dict(i) for i in inputs)
        super().__init__(message, rows_, inputs_, tuple(reasons))
        self.rows: tuple[int, ...] = rows_
        self.inputs: tuple[dict[str, float | str], ...] = inputs_
        self.reasons: tuple[str, ...] = tuple(reasons)

    def __str__(self) -> str:
        return str(self.args[0])
