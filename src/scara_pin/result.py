"""The outcome of a closed-loop run, :class:`SimulationResult`, and its ``.npz`` file format.

Files are written atomically (a temporary file in the same directory, flushed, fsynced and
renamed over the final name), so a killed save never leaves a truncated file under the final
name. Loading validates everything: a missing, truncated or inconsistent file, or one with
non-finite samples, raises a :class:`~scara_pin.exceptions.ScaraPinError`.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .exceptions import ResultFileError, ResultNotFoundError

__all__ = ["FORMAT_VERSION", "SimulationResult", "atomic_write_bytes"]

Array = NDArray[np.float64]

FORMAT_VERSION = 1
"""Version of the ``.npz`` layout written by :meth:`SimulationResult.save`."""

_ARRAYS = ("t", "q", "v", "q_d", "v_d", "tau", "u")


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()
"""Permissions of new files, as ``open()`` would create them (``mkstemp`` makes them 0600)."""


def atomic_write_bytes(path: str | PathLike[str], write: Any) -> Path:
    """Write a file atomically: ``write(fileobj)`` fills a temporary file renamed to ``path``.

    The temporary file lives in the destination directory (so the rename is atomic on POSIX)
    and is removed if ``write`` raises. The file gets the permissions of the file it replaces,
    or those ``open()`` gives a new file under the process umask.
    """
    dest = Path(path)
    dest.parent.mkdir(parents=True, exist_ok=True)
    mode = dest.stat().st_mode & 0o777 if dest.exists() else _FILE_MODE
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=".tmp", dir=dest.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fchmod(fh.fileno(), mode)
            os.fsync(fh.fileno())
        os.replace(tmp, dest)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return dest


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time histories of one closed-loop run, time-major.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times in [s].
    q, v : ndarray, shape (N, 3)
        Actual joint positions [rad, rad, m] and velocities [rad/s, rad/s, m/s].
    q_d, v_d : ndarray, shape (N, 3)
        Desired joint positions and velocities, same units.
    tau : ndarray, shape (N, 3)
        Applied (saturated) joint efforts in [N·m, N·m, N].
    u : ndarray, shape (N, 3)
        The controller's correction signal (for the fuzzy loops the TSK output scaled by
        G7-G9, an acceleration in [rad/s², rad/s², m/s²]).
    joint_names : tuple of str
        Joint names of the robot that produced the run.
    metadata : dict
        JSON-serialisable description: parameters, controller definition, scenario,
        package versions.
    """

    t: Array
    q: Array
    v: Array
    q_d: Array
    v_d: Array
    tau: Array
    u: Array
    joint_names: tuple[str, ...] = ("joint1", "joint2", "joint3")
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in _ARRAYS:
            arr = np.array(getattr(self, name), dtype=np.float64)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "joint_names", tuple(str(n) for n in self.joint_names))
        try:  # store metadata in its JSON form, so that a saved result reloads equal
            meta = json.loads(json.dumps(self.metadata, allow_nan=False))
        except (TypeError, ValueError) as e:
            raise ResultFileError(
                f"metadata must be JSON-serialisable (finite numbers, str keys): {e}"
            ) from e
        object.__setattr__(self, "metadata", meta)
        n = self.t.shape[0] if self.t.ndim == 1 else -1
        problems = [] if n >= 1 else [f"t must be a non-empty 1-D array, got shape {self.t.shape}"]
        for name in _ARRAYS[1:]:
            shape = getattr(self, name).shape
            if shape != (n, len(self.joint_names)):
                problems.append(f"{name} has shape {shape}, expected ({n}, {len(self.joint_names)})")
        if not problems and np.any(np.diff(self.t) <= 0):
            problems.append("t must be strictly increasing")
        for name in _ARRAYS:
            arr = getattr(self, name)
            if arr.size and not np.all(np.isfinite(arr)):
                bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
                problems.append(f"{name} has a non-finite sample at index {bad}")
        if problems:
            raise ResultFileError("invalid simulation result: " + "; ".join(problems))

    @property
    def duration(self) -> float:
        """Time span t[-1] - t[0] in [s]."""
        return float(self.t[-1] - self.t[0])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SimulationResult):
            return NotImplemented
        return (
            all(np.array_equal(getattr(self, k), getattr(other, k)) for k in _ARRAYS)
            and self.joint_names == other.joint_names
            and self.metadata == other.metadata
        )

    def save(self, path: str | PathLike[str]) -> Path:
        """Write the result to ``path`` (``.npz``) atomically and return the path."""
        meta = json.dumps(self.metadata, sort_keys=True, allow_nan=False)
        payload = {k: getattr(self, k) for k in _ARRAYS}

        def write(fh: Any) -> None:
            np.savez(
                fh,
                format_version=np.array(FORMAT_VERSION),
                joint_names=np.array(self.joint_names),
                metadata=np.array(meta),
                **payload,
            )

        return atomic_write_bytes(path, write)

    @classmethod
    def load(cls, path: str | PathLike[str]) -> SimulationResult:
        """Read a result written by :meth:`save`.

        Raises
        ------
        ResultNotFoundError
            If ``path`` does not exist.
        ResultFileError
            If the file is truncated or corrupt, lacks arrays, has inconsistent shapes,
            non-finite samples, or an unknown format version.
        """
        p = Path(path)
        if not p.is_file():
            raise ResultNotFoundError(
                f"result file not found: '{p}'. Save one with `scara-pin track --save {p.name}`."
            )
        try:
            with np.load(p, allow_pickle=False) as z:
                missing = [
                    k for k in (*_ARRAYS, "format_version", "joint_names", "metadata") if k not in z.files
                ]
                if missing:
                    raise ResultFileError(f"'{p}' is not a scara_pin result: missing {missing}")
                version = int(z["format_version"])
                if version != FORMAT_VERSION:
                    raise ResultFileError(
                        f"'{p}' has format version {version}; this scara_pin reads {FORMAT_VERSION}"
                    )
                arrays = {k: z[k] for k in _ARRAYS}
                names = tuple(str(n) for n in z["joint_names"])
                meta = json.loads(str(z["metadata"]))
        except ResultFileError:
            raise
        except (
            OSError,
            ValueError,
            EOFError,
            zipfile.BadZipFile,
            KeyError,
            json.JSONDecodeError,
        ) as e:
            raise ResultFileError(
                f"'{p}' is truncated or not a scara_pin result file ({type(e).__name__}: {e})"
            ) from e
        try:
            return cls(**arrays, joint_names=names, metadata=meta)
        except ResultFileError as e:
            raise ResultFileError(f"'{p}': {e}") from e

    def check_joint_names(self, names: tuple[str, ...] | list[str]) -> None:
        """Raise :class:`ResultFileError` unless the result's joints are ``names``."""
        if tuple(names) != self.joint_names:
            raise ResultFileError(
                f"result is from a robot with joints {list(self.joint_names)}, not {list(names)}: "
                "load the URDF that produced it"
            )
