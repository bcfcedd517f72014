"""The outcome of a closed-loop run, :class:`SimulationResult`, and its ``.npz`` file format.

Files are written atomically (a temporary file in the same directory, flushed, fsynced and
renamed over the final name), so a killed save never leaves a truncated file under the final
name. Loading validates everything: a missing, truncated or inconsistent file, or one with
non-finite samples, raises a :class:`~scara_pin.core.exceptions.ScaraPinError`.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import zipfile
import zlib
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core.exceptions import OutputPathError, ResultFileError, ResultNotFoundError, ScaraPinError
from ..core.limits import check_limit

__all__ = [
    "FORMAT_VERSION",
    "SimulationResult",
    "atomic_write_bytes",
    "check_output_path",
    "read_npz",
    "remove_stale_temps",
]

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


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def remove_stale_temps(directory: Path) -> None:
    """Remove the temporary files of :func:`atomic_write_bytes` left by dead processes.

    A temporary file is named ``.NAME.PID.RANDOM.tmp``; it is removed only when process PID no
    longer exists, so a save running concurrently in another process is never disturbed.
    """
    try:
        candidates = list(directory.glob(".*.tmp"))
    except OSError:
        return
    for f in candidates:
        parts = f.name.split(".")
        if len(parts) >= 5 and parts[-3].isdigit() and not _pid_alive(int(parts[-3])):
            f.unlink(missing_ok=True)


_TEMP_NAME_CHARS = 48
"""Characters of the destination's name kept in a temporary file's name: the temporary name
(``.NAME.PID.RANDOM.tmp``, 4 bytes a character at most) stays within the 255 bytes of a file name
for any destination name that fits itself."""


def check_output_path(path: object, suffixes: tuple[str, ...] = (), what: str = "an output file") -> Path:
    """Return ``path`` as a :class:`~pathlib.Path` if a file can be written there, before any work.

    Parameters
    ----------
    path : object
        The destination; must be a str or path-like.
    suffixes : tuple of str
        The accepted suffixes, lower case with their dot (``(".npz",)``); empty accepts any.
    what : str
        What the file is, for the messages (``"a result"``).

    Raises
    ------
    OutputPathError
        If ``path`` is not a str or path-like, holds a NUL character, is a directory, is too
        long for the file system, or has another suffix than ``suffixes``.
    """
    if not isinstance(path, (str, PathLike)):
        raise OutputPathError(f"an output path must be a str or path-like, got {type(path).__name__}")
    dest = Path(path)
    if "\x00" in str(dest):
        raise OutputPathError(f"cannot write {str(dest)!r}: a path cannot hold a NUL character")
    try:
        is_dir = dest.is_dir()
    except OSError as e:  # ENAMETOOLONG, EACCES on a parent, ...
        raise OutputPathError(f"cannot write '{dest}': {e.strerror or e}") from e
    if is_dir:
        raise OutputPathError(f"cannot write '{dest}': it is a directory; give a file name")
    if suffixes and dest.suffix.lower() not in suffixes:
        raise OutputPathError(
            f"cannot write '{dest}': {what} is a {'/'.join(suffixes)} file, not "
            f"'{dest.suffix}'; name it e.g. '{dest.with_suffix(suffixes[0]).name}'"
        )
    return dest


def atomic_write_bytes(path: str | PathLike[str], write: Any) -> Path:
    """Write a file atomically: ``write(fileobj)`` fills a temporary file renamed to ``path``.

    The temporary file (``.NAME.PID.RANDOM.tmp``, NAME the first characters of the file's name)
    lives in the destination directory (so the rename is atomic on POSIX) and is removed if
    ``write`` raises; those of killed processes are removed by the next save in that directory
    (:func:`remove_stale_temps`). The file gets the permissions of the file it replaces, or
    those ``open()`` gives a new file under the process umask.

    Raises
    ------
    OutputPathError
        If ``path`` is not a path (:func:`check_output_path`), or its directory cannot be
        created or written.
    """
    dest = check_output_path(path)
    try:
        dest.parent.mkdir(parents=True, exist_ok=True)
        mode = dest.stat().st_mode & 0o777 if dest.exists() else _FILE_MODE
        remove_stale_temps(dest.parent)
        fd, tmp = tempfile.mkstemp(
            prefix=f".{dest.name[:_TEMP_NAME_CHARS]}.{os.getpid()}.", suffix=".tmp", dir=dest.parent
        )
    except OSError as e:
        raise OutputPathError(f"cannot write '{dest}': {e.strerror or e}") from e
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


_DECODE_ERRORS = (
    OSError,
    ValueError,
    EOFError,
    KeyError,
    zipfile.BadZipFile,
    zlib.error,
    NotImplementedError,  # an unsupported zip compression
    RuntimeError,  # an encrypted zip member
    OverflowError,
)
"""What reading untrusted .npz bytes can raise (wrapped into the caller's typed error)."""


def _npy_hint(p: Path) -> str:
    try:
        with p.open("rb") as fh:
            return " (it is a single .npy array, not an .npz archive)" if fh.read(6) == b"\x93NUMPY" else ""
    except OSError:
        return ""


def read_npz(
    path: str | PathLike[str],
    names: tuple[str, ...],
    error: type[ScaraPinError] = ResultFileError,
    what: str = "scara_pin result file",
) -> dict[str, NDArray[Any]]:
    """Read the arrays ``names`` of a ``.npz`` file, checking every header before allocating.

    Every member must be a ``.npy`` array without Python objects (no pickles); the sum of the
    members' declared sizes is bounded by the limit ``npz_bytes``, each header's shape by
    ``npz_array_elements``, and a header may not claim more data than its member holds (zip
    readers never decompress past the declared size, so a zip bomb stops at the limit).

    Raises
    ------
    error (ResultFileError by default)
        If the file is not a zip of ``.npy`` arrays (e.g. a ``.npy`` named ``.npz``), is
        truncated or corrupt, lacks one of ``names``, or holds objects.
    LimitExceededError
        If a declared size or shape exceeds a limit.
    """
    p = Path(path)
    try:
        with zipfile.ZipFile(p) as zf:
            members = {i.filename.removesuffix(".npy"): i for i in zf.infolist()}
            check_limit("npz_bytes", sum(i.file_size for i in members.values()), f"'{p}' (decompressed)")
            missing = [k for k in names if k not in members]
            if missing:
                raise error(f"'{p}' is not a scara_pin file of this kind: missing arrays {missing}")
            out = {}
            for k in names:
                with zf.open(members[k]) as fh:
                    version = np.lib.format.read_magic(fh)
                    header = (
                        np.lib.format.read_array_header_1_0
                        if version == (1, 0)
                        else np.lib.format.read_array_header_2_0
                    )
                    shape, _, dtype = header(fh)
                    if dtype.hasobject:
                        raise error(f"'{p}': array {k!r} holds Python objects; scara_pin never unpickles")
                    count = math.prod(shape)
                    check_limit("npz_array_elements", count, f"array {k!r} of '{p}' (header shape {shape})")
                    if count * dtype.itemsize > members[k].file_size:
                        raise error(
                            f"'{p}': array {k!r} claims shape {shape} ({count * dtype.itemsize} bytes) "
                            f"but its member holds {members[k].file_size} bytes: the file is corrupt"
                        )
                with zf.open(members[k]) as fh:
                    out[k] = np.lib.format.read_array(fh, allow_pickle=False)
            return out
    except ScaraPinError:
        raise
    except _DECODE_ERRORS as e:
        raise error(f"'{p}' is truncated or not a {what}{_npy_hint(p)}: {type(e).__name__}: {e}") from e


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
            try:
                raw = np.asarray(getattr(self, name))
                if raw.dtype.kind not in "iuf":  # strings, complex, structured, objects, dates
                    raise TypeError(f"its dtype is {raw.dtype}")
                arr = np.array(raw, dtype=np.float64)
            except (TypeError, ValueError) as e:
                raise ResultFileError(f"{name} must be an array of real numbers: {e}") from e
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        names: Any = self.joint_names  # users pass lists, or a str by mistake
        if isinstance(names, str) or not all(isinstance(n, str) for n in names):
            raise ResultFileError(f"joint_names must be a sequence of str, got {names!r}")
        if any("\x00" in n for n in names):  # a saved name would lose its trailing NULs
            raise ResultFileError(f"joint names must not hold NUL characters, got {names!r}")
        object.__setattr__(self, "joint_names", tuple(str(n) for n in names))
        if not isinstance(self.metadata, dict):
            raise ResultFileError(f"metadata must be a dict, got {type(self.metadata).__name__}")
        try:  # store metadata in its JSON form, so that a saved result reloads equal
            meta = json.loads(json.dumps(self.metadata, allow_nan=False))
        except (TypeError, ValueError, RecursionError) as e:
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
        elif not problems and not math.isfinite(float(self.t[-1]) - float(self.t[0])):
            problems.append(f"t spans {self.t[0]:g} .. {self.t[-1]:g} s: the duration overflows float64")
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
        """Write the result to ``path`` (``.npz``) atomically and return the path.

        Raises
        ------
        OutputPathError
            If ``path`` does not end in ``.npz``, is a directory or cannot be written.
        """
        check_output_path(path, (".npz",), "a result")
        meta = json.dumps(self.metadata, sort_keys=True, allow_nan=False)
        payload = {k: getattr(self, k) for k in _ARRAYS}

        def write(fh: Any) -> None:
            np.savez(
                fh,
                format_version=np.array(FORMAT_VERSION),
                joint_names=np.array(self.joint_names, dtype=str),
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
            If the file is truncated or corrupt, not an ``.npz`` archive, lacks arrays, has
            inconsistent shapes, non-finite samples, unreadable (or too deeply nested)
            metadata, or an unknown format version.
        LimitExceededError
            If its headers claim more than the ``npz_bytes`` / ``npz_array_elements`` limits.
        """
        if not isinstance(path, (str, PathLike)):
            raise ResultNotFoundError(f"a result path must be a str or path-like, got {type(path).__name__}")
        p = Path(path)
        try:
            is_dir, is_file = p.is_dir(), p.is_file()
        except OSError as e:  # ENAMETOOLONG, EACCES on a parent, ...
            raise ResultNotFoundError(f"cannot read the result file '{p}': {e.strerror or e}") from e
        if is_dir:
            raise ResultFileError(f"'{p}' is a directory, not a result file: give the .npz file's path")
        if not is_file:
            raise ResultNotFoundError(
                f"result file not found: '{p}'. Save one with `scara-pin track --save {p.name}`."
            )
        z = read_npz(p, (*_ARRAYS, "format_version", "joint_names", "metadata"))
        kinds = {"format_version": ("iu", 0), "joint_names": ("U", 1), "metadata": ("U", 0)}
        for k, (kind, ndim) in kinds.items():  # as save writes them: an int, str names, a JSON str
            if z[k].dtype.kind not in kind or z[k].ndim != ndim:
                raise ResultFileError(
                    f"'{p}' is not a scara_pin result file: its {k!r} is a {z[k].ndim}-D "
                    f"{z[k].dtype} array, not a {ndim}-D array of {'integers' if kind == 'iu' else 'str'}"
                )
        try:
            version = int(z["format_version"])
            if version != FORMAT_VERSION:
                raise ResultFileError(
                    f"'{p}' has format version {version}; this scara_pin reads {FORMAT_VERSION}"
                )
            arrays = {k: z[k] for k in _ARRAYS}
            names = tuple(str(n) for n in z["joint_names"])
            meta = json.loads(str(z["metadata"]))
            if not isinstance(meta, dict):
                raise ResultFileError(f"'{p}': its metadata is a JSON {type(meta).__name__}, not an object")
        except ResultFileError:
            raise
        except (TypeError, ValueError, OverflowError, RecursionError) as e:
            raise ResultFileError(f"'{p}' is not a scara_pin result file ({type(e).__name__}: {e})") from e
        try:
            return cls(**arrays, joint_names=names, metadata=meta)
        except ResultFileError as e:
            raise ResultFileError(f"'{p}': {e}") from e

    def check_joint_names(self, names: tuple[str, ...] | list[str]) -> None:
        """Raise :class:`ResultFileError` unless the result's joints are ``names``."""
        if tuple(names) != self.joint_names:
            raise ResultFileError(
                f"result is from a robot with joints {list(self.joint_names)}, not {list(names)}: "
                "load the robot that produced it (a generic arm: `scara-pin play --robot NAME` or "
                "--arm-urdf PATH)"
            )
