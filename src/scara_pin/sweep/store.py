"""The tidy table of a sweep and the on-disk store that makes sweeps resumable.

Store layout (a directory)::

    sweep.json            manifest: format, version, robot, spec (canonical), spec hash, inputs hash
    arm.urdf              a generic arm's URDF text, as swept (``urdf`` specs): the store reads alone
    chunk-000000.npz      one file per finished chunk: its row numbers and output columns
    chunk-000003.npz      ...

    .sweep.lock           held (``flock``) by the one process writing the store

Each chunk file is written atomically (temporary file, fsync, rename:
:func:`scara_pin.sim.result.atomic_write_bytes`) as soon as its chunk finishes, so a killed sweep
leaves only whole chunks. Reopening a store checks the manifest: another spec (hash) or other
sampled inputs (e.g. another NumPy) is refused with :class:`SweepStoreError`; finished chunks are
loaded and not run again. Inputs are not stored per chunk: the spec regenerates them, and the
inputs hash proves they are the same. The manifest's ``robot`` names the arm the rows are of (the
thesis arm, or a generic arm's name, URDF file, SHA-256 of its URDF text and joints; stores
written before it was recorded are of the thesis arm): a store is never resumed for another
arm, nor for the same file changed since. The URDF's path is recorded, not compared: a store
moved with its spec and URDF, or a registered arm's store resumed from another environment,
resumes.

One process writes a store at a time: :meth:`SweepStore.open` takes an exclusive lock on
``.sweep.lock`` (released by :meth:`SweepStore.close`, or by the system when the process dies)
and refuses a second writer, of the same spec or another. Only the lock holder removes the
temporary files of killed writers. Readers (:func:`read_store`, :meth:`SweepStore.reader`) take
no lock and never delete or create anything, so a store can be read while a sweep writes it.
"""

from __future__ import annotations

import csv
import fcntl
import hashlib
import importlib
import io
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core.exceptions import MissingDependencyError, ParameterError, ScaraPinError
from ..core.limits import check_limit
from ..sim.result import atomic_write_bytes, read_npz
from .rollout import empty_outputs, output_columns
from .spec import SweepSpec
from .variables import Columns, SweepStoreError, Value

__all__ = [
    "STORE_VERSION",
    "SweepStore",
    "SweepTable",
    "assemble",
    "inputs_hash",
    "read_store",
    "robot_identity",
]

STORE_VERSION = 1
"""Version of the store layout written by :class:`SweepStore`."""
_FORMAT = "scara-pin-sweep-store"
_MANIFEST = "sweep.json"
_ARM_URDF = "arm.urdf"
_LOCK = ".sweep.lock"
_MANIFEST_BYTES = 16 * 2**20
"""Largest manifest read [bytes]: specs are bounded by the limit ``spec_bytes``, far below."""
_THESIS_ARM = {"name": "thesis SCARA (ScaraParameters)"}
"""The ``robot`` of a store of the thesis arm (and of stores written before it was recorded)."""


@dataclass(frozen=True, eq=False)
class SweepTable:
    """A tidy table: one row per rollout, columns ``row``, the inputs, then the outputs.

    Attributes
    ----------
    columns : dict of str to ndarray
        Equal-length columns (float64, int64 ``row``, bool flags, str names), in order.
    """

    columns: dict[str, NDArray[Any]]

    def __post_init__(self) -> None:
        sizes = {k: len(v) for k, v in self.columns.items()}
        if len(set(sizes.values())) > 1:
            raise ParameterError(f"SweepTable columns must have equal lengths, got {sizes}")

    def __len__(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def __getitem__(self, name: str) -> NDArray[Any]:
        if name not in self.columns:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.columns)}")
        return self.columns[name]

    def __eq__(self, other: object) -> bool:
        """Exact equality: same column names in order, dtypes and values (NaN equals NaN)."""
        if not isinstance(other, SweepTable):
            return NotImplemented
        return list(self.columns) == list(other.columns) and all(
            a.dtype == b.dtype and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
            for a, b in zip(self.columns.values(), other.columns.values(), strict=True)
        )

    __hash__ = None  # type: ignore[assignment]  # mutable arrays inside

    @property
    def names(self) -> tuple[str, ...]:
        """Column names, in order."""
        return tuple(self.columns)

    def row(self, i: int) -> dict[str, Value | int | bool]:
        """Return row ``i`` as a dictionary of Python scalars."""
        out: dict[str, Value | int | bool] = {k: v[i].item() for k, v in self.columns.items()}
        return out

    def pivot(
        self, index: str, columns: str, values: str, where: Mapping[str, Value] | None = None
    ) -> tuple[NDArray[Any], NDArray[Any], NDArray[np.float64]]:
        """Return ``(index values, column values, 2-D array)`` of ``values`` (NaN where missing).

        ``where`` keeps the rows whose columns equal the given values (e.g. ``{"gains":
        "tuned"}``). Index and column values are sorted.

        Raises
        ------
        ParameterError
            If two kept rows fall in the same cell (add a ``where`` condition).
        """
        keep = np.ones(len(self), dtype=bool)
        for k, v in (where or {}).items():
            keep &= self[k] == v
        i_vals, i_pos = np.unique(self[index][keep], return_inverse=True)
        c_vals, c_pos = np.unique(self[columns][keep], return_inverse=True)
        if np.unique(i_pos * c_vals.size + c_pos).size != i_pos.size:
            raise ParameterError(
                f"several rows per ({index}, {columns}) cell; narrow them with where={{...}}"
            )
        grid = np.full((i_vals.size, c_vals.size), np.nan)
        grid[i_pos, c_pos] = self[values][keep]
        return i_vals, c_vals, grid

    def to_csv(self) -> str:
        """Return the table as CSV text (floats written exactly, shortest round-trip form)."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(self.columns)
        cols = [map(repr, v.tolist()) if v.dtype.kind == "f" else v.tolist() for v in self.columns.values()]
        writer.writerows(zip(*cols, strict=True))
        return buf.getvalue()

    def save(self, path: str | PathLike[str]) -> Path:
        """Write the table atomically as ``.csv`` or ``.parquet`` (needs pyarrow); return the path.

        Raises
        ------
        ParameterError
            For another file extension.
        MissingDependencyError
            For ``.parquet`` without pyarrow.
        """
        p = Path(path)
        if p.suffix == ".csv":
            text = self.to_csv().encode()
            return atomic_write_bytes(p, lambda fh: fh.write(text))
        if p.suffix == ".parquet":
            try:
                pa = importlib.import_module("pyarrow")
                pq = importlib.import_module("pyarrow.parquet")
            except ImportError as e:
                raise MissingDependencyError(
                    "writing .parquet needs pyarrow: pip install 'scara-pin[parquet]'"
                ) from e
            table = pa.table(dict(self.columns))
            return atomic_write_bytes(p, lambda fh: pq.write_table(table, fh))
        raise ParameterError(f"cannot write '{p}': give a .csv or .parquet file name")


def inputs_hash(inputs: Columns) -> str:
    """SHA-256 of the input columns (names, dtypes and values)."""
    h = hashlib.sha256()
    for k, v in inputs.items():
        h.update(f"{k}:{v.dtype.str}:".encode())
        h.update(np.ascontiguousarray(v).tobytes())
    return h.hexdigest()


def robot_identity(spec: SweepSpec) -> dict[str, Any]:
    """Return which arm the rows of ``spec`` are of, as the store's manifest records it."""
    if spec.source is None:
        return _THESIS_ARM
    arm = spec.nominal()
    return {
        "name": arm.params.name,
        "urdf": arm.params.urdf,
        "urdf_sha256": hashlib.sha256(arm.urdf_text.encode()).hexdigest(),
        "joints": list(arm.joint_names),
    }


def assemble(
    inputs: Columns, finished: Mapping[int, Mapping[str, NDArray[Any]]], joints: int | None = None
) -> SweepTable:
    """Return the table of the finished chunks' rows, in row order (inputs then outputs).

    ``joints``: the generic arm's n, or ``None`` for the thesis arm (:func:`output_columns`).
    """
    parts = [finished[k] for k in sorted(finished)] or [
        {"rows": np.zeros(0, dtype=np.int64)} | empty_outputs(0, joints)
    ]
    rows = np.concatenate([p["rows"] for p in parts])
    order = np.argsort(rows, kind="stable")
    cols = {k: v[rows[order]] for k, v in inputs.items()}
    cols |= {c: np.concatenate([p[c] for p in parts])[order] for c in output_columns(joints)}
    return SweepTable(cols)


class SweepStore:
    """A directory of the finished chunks of one sweep (layout in the module docstring).

    Build a writer with :meth:`open` (use it as a context manager, or call :meth:`close`), a
    reader with :meth:`reader`.
    """

    def __init__(
        self,
        path: Path,
        chunks: Sequence[NDArray[np.int64]],
        lock: int | None = None,
        columns: Sequence[str] = output_columns(),
    ) -> None:
        self.path = path
        self.chunks = list(chunks)
        self.columns = tuple(columns)
        self._lock = lock

    def __enter__(self) -> SweepStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Release the writer's lock (idempotent; a reader holds none)."""
        if self._lock is not None:
            os.close(self._lock)  # closing the descriptor releases the flock
            self._lock = None

    @classmethod
    def open(cls, path: str | PathLike[str], spec: SweepSpec, inputs: Columns) -> SweepStore:
        """Create the store, or reopen it for the same spec and inputs, as its only writer.

        Takes the store's lock, checks or writes the manifest, then removes the temporary files
        that killed writers left behind.

        Raises
        ------
        SweepStoreError
            If ``path`` is a file, a non-empty directory without a manifest, the store of
            another sweep, or another process is writing it.
        """
        if not isinstance(path, (str, PathLike)):
            raise SweepStoreError(f"a sweep store path must be a str or path-like, got {type(path).__name__}")
        p = Path(path)
        manifest: dict[str, Any] = {
            "format": _FORMAT,
            "version": STORE_VERSION,
            "spec_hash": spec.spec_hash,
            "inputs_hash": inputs_hash(inputs),
            "rows": spec.n_rows,
            "robot": robot_identity(spec),
            "spec": spec.to_dict(),
        }
        if p.exists() and not p.is_dir():
            raise SweepStoreError(f"sweep store '{p}' is a file; give a directory path")
        if p.is_dir() and not (p / _MANIFEST).is_file() and any(f.name != _LOCK for f in p.iterdir()):
            raise SweepStoreError(f"'{p}' is not empty and holds no {_MANIFEST}: not a sweep store")
        try:
            p.mkdir(parents=True, exist_ok=True)
            lock = _acquire(p)
        except OSError as e:
            raise SweepStoreError(f"cannot create the sweep store '{p}': {e.strerror or e}") from e
        store = cls(p, spec.chunks(inputs), lock, output_columns(spec.joints))
        try:
            if (p / _MANIFEST).is_file():
                old = _manifest(p)
                held = old.get("robot", _THESIS_ARM)
                if _same_arm_key(held) != _same_arm_key(manifest["robot"]):
                    raise SweepStoreError(
                        f"sweep store '{p}' holds rows of another arm ({_arm_text(held)}), not of "
                        f"{_arm_text(manifest['robot'])}; rows of two arms never mix: give another "
                        f"store path or delete '{p}'"
                    )
                for key, what in (("spec_hash", "spec"), ("inputs_hash", "sampled inputs (another NumPy?)")):
                    if old.get(key) != manifest[key]:
                        raise SweepStoreError(
                            f"sweep store '{p}' holds another sweep (its {what} differ: {key} "
                            f"{str(old.get(key))[:12]}… ≠ {manifest[key][:12]}…); a changed spec "
                            f"cannot resume it: give another store path or delete '{p}'"
                        )
            else:
                text = json.dumps(manifest, indent=1, allow_nan=False).encode()
                atomic_write_bytes(p / _MANIFEST, lambda fh: fh.write(text))
            if spec.urdf is not None and not (p / _ARM_URDF).is_file():
                urdf = spec.nominal().urdf_text.encode()
                atomic_write_bytes(p / _ARM_URDF, lambda fh: fh.write(urdf))
            for stale in p.glob(".*.tmp"):  # the lock holder is the only writer: all are stale
                stale.unlink(missing_ok=True)
        except BaseException:
            store.close()
            raise
        return store

    @classmethod
    def reader(cls, path: str | PathLike[str]) -> tuple[SweepSpec, Columns, SweepStore]:
        """Open a store read-only: no lock, nothing created or deleted; return (spec, inputs, store).

        Raises
        ------
        SweepStoreError
            If ``path`` is not a readable sweep store.
        """
        if not isinstance(path, (str, PathLike)):
            raise SweepStoreError(f"a sweep store path must be a str or path-like, got {type(path).__name__}")
        p = Path(path)
        if not (p / _MANIFEST).is_file():
            raise SweepStoreError(f"'{p}' is not a sweep store (no {_MANIFEST})")
        old = _manifest(p)
        try:
            spec = SweepSpec.from_dict(_with_stored_urdf(p, old))
        except (KeyError, TypeError, ScaraPinError) as e:
            raise SweepStoreError(f"'{p / _MANIFEST}' holds no valid spec ({e}): not a sweep store") from e
        inputs = spec.inputs()
        if inputs_hash(inputs) != old.get("inputs_hash"):
            raise SweepStoreError(
                f"sweep store '{p}' was sampled with other inputs (another NumPy?); it cannot be read here"
            )
        return spec, inputs, cls(p, spec.chunks(inputs), columns=output_columns(spec.joints))

    def _file(self, index: int) -> Path:
        return self.path / f"chunk-{index:06d}.npz"

    def finished(self) -> dict[int, dict[str, NDArray[Any]]]:
        """Load every finished chunk: chunk number → ``rows`` and output columns.

        Raises
        ------
        SweepStoreError
            If a chunk file is unreadable, truncated, or does not hold its chunk's rows.
        LimitExceededError
            If a chunk's headers claim more than the ``npz_*`` limits.
        """
        out: dict[int, dict[str, NDArray[Any]]] = {}
        for k, rows in enumerate(self.chunks):
            f = self._file(k)
            if not f.is_file():
                continue
            try:
                data = read_npz(f, ("rows", *self.columns), SweepStoreError, "sweep chunk file")
            except SweepStoreError as e:
                raise SweepStoreError(f"{e}; delete it to recompute it") from e
            if not np.array_equal(data["rows"], rows) or any(v.shape != rows.shape for v in data.values()):
                raise SweepStoreError(
                    f"chunk file '{f}' does not hold chunk {k}'s rows; delete it to recompute it"
                )
            out[k] = data
        return out

    def write(self, index: int, outputs: Mapping[str, NDArray[Any]]) -> None:
        """Store a finished chunk atomically (writers only).

        Raises
        ------
        SweepStoreError
            If this store was opened read-only or closed.
        """
        if self._lock is None:
            raise SweepStoreError(f"sweep store '{self.path}' is not open for writing (SweepStore.open)")
        arrays: dict[str, Any] = {"rows": self.chunks[index], **{c: outputs[c] for c in self.columns}}
        atomic_write_bytes(self._file(index), lambda fh: np.savez(fh, **arrays))


def _acquire(p: Path) -> int:
    """Take the store's exclusive lock, or raise SweepStoreError naming the process holding it."""
    fd = os.open(p / _LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError as e:
        holder = os.pread(fd, 32, 0).decode("ascii", errors="replace").strip() or "?"
        os.close(fd)
        raise SweepStoreError(
            f"sweep store '{p}' is being written by another process (pid {holder}); one process "
            "writes a store at a time: wait for it to finish, or give another store path"
        ) from e
    os.ftruncate(fd, 0)
    os.pwrite(fd, str(os.getpid()).encode("ascii"), 0)
    return fd


def _with_stored_urdf(p: Path, manifest: dict[str, Any]) -> Any:
    """Return the manifest's spec, its ``urdf`` pointed at the store's copy when it holds one.

    So a store moved, or copied to another machine, reads without the URDF it was swept from.
    The copy must be the text the manifest's arm identity names (its SHA-256).
    """
    spec = manifest.get("spec")
    copy = p / _ARM_URDF
    if not isinstance(spec, dict):
        return spec
    sweep = spec.get("sweep")
    if not (isinstance(sweep, dict) and sweep.get("urdf") and copy.is_file()):
        return spec
    robot = manifest.get("robot")
    expected = robot.get("urdf_sha256") if isinstance(robot, dict) else None
    try:
        check_limit("urdf_bytes", copy.stat().st_size, f"URDF copy '{copy}'")
        digest = hashlib.sha256(copy.read_bytes()).hexdigest()
    except OSError as e:
        raise SweepStoreError(f"cannot read '{copy}': {e.strerror or e}") from e
    if digest != expected:
        raise SweepStoreError(
            f"'{copy}' is not the URDF this store was swept with (its SHA-256 differs from the "
            f"manifest's); restore it, or delete it to read the URDF at {str(sweep['urdf'])!r}"
        )
    return {**spec, "sweep": {**sweep, "urdf": str(copy)}}


def _same_arm_key(robot: object) -> object:
    """Return what makes two manifests' ``robot`` the same arm: name, URDF text (SHA-256), joints.

    The URDF's path is recorded but not compared: a store moved with its files, or a registered
    arm read from another environment's example-robot-data, is the same arm.
    """
    if isinstance(robot, dict):
        return {k: v for k, v in robot.items() if k != "urdf"}
    return robot


def _arm_text(robot: object) -> str:
    """``"ur5 (…/ur5_robot.urdf, sha256 0123456789ab…)"`` of a manifest's ``robot``."""
    if not isinstance(robot, dict) or "urdf" not in robot:
        return str(robot.get("name") if isinstance(robot, dict) else robot)
    return f"{robot.get('name')} ({robot.get('urdf')}, URDF sha256 {str(robot.get('urdf_sha256'))[:12]}…)"


def _manifest(p: Path) -> dict[str, Any]:
    f = p / _MANIFEST
    try:
        if f.stat().st_size > _MANIFEST_BYTES:
            raise SweepStoreError(f"'{f}' is larger than {_MANIFEST_BYTES} bytes: not a sweep store manifest")
        old = json.loads(f.read_bytes().decode("utf-8"))
    except (OSError, ValueError, RecursionError) as e:
        raise SweepStoreError(f"'{f}' is unreadable ({type(e).__name__}: {e}): not a sweep store") from e
    if not isinstance(old, dict):
        raise SweepStoreError(f"'{f}' holds a JSON {type(old).__name__}, not a manifest: not a sweep store")
    if old.get("format") != _FORMAT or old.get("version") != STORE_VERSION:
        raise SweepStoreError(
            f"'{p}' is not a version-{STORE_VERSION} sweep store (format {old.get('format')!r}, "
            f"version {old.get('version')!r})"
        )
    return old


def read_store(path: str | PathLike[str]) -> SweepTable:
    """Return the table of the rows a store has finished (all of them once the sweep is done).

    Read-only: safe while a sweep is writing the store (no lock taken, nothing deleted).

    Raises
    ------
    SweepStoreError
        If ``path`` is not a readable sweep store.
    """
    spec, inputs, store = SweepStore.reader(path)
    return assemble(inputs, store.finished(), spec.joints)
