"""The tidy table of a sweep and the on-disk store that makes sweeps resumable.

Store layout (a directory)::

    sweep.json            manifest: format, version, spec (canonical), spec hash, inputs hash
    chunk-000000.npz      one file per finished chunk: its row numbers and output columns
    chunk-000003.npz      ...

Each chunk file is written atomically (temporary file, fsync, rename:
:func:`scara_pin.result.atomic_write_bytes`) as soon as its chunk finishes, so a killed sweep
leaves only whole chunks. Reopening a store checks the manifest: another spec (hash) or other
sampled inputs (e.g. another NumPy) is refused with :class:`SweepStoreError`; finished chunks are
loaded and not run again. Inputs are not stored per chunk: the spec regenerates them, and the
inputs hash proves they are the same. One process writes a store at a time.
"""

from __future__ import annotations

import csv
import hashlib
import importlib
import io
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .exceptions import MissingDependencyError, ParameterError
from .result import atomic_write_bytes
from .sweep_rollout import OUTPUT_COLUMNS, empty_outputs
from .sweep_spec import SweepSpec
from .sweep_variables import Columns, SweepStoreError, Value

__all__ = ["STORE_VERSION", "SweepStore", "SweepTable", "assemble", "inputs_hash", "read_store"]

STORE_VERSION = 1
"""Version of the store layout written by :class:`SweepStore`."""
_FORMAT = "scara-pin-sweep-store"
_MANIFEST = "sweep.json"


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


def assemble(inputs: Columns, finished: Mapping[int, Mapping[str, NDArray[Any]]]) -> SweepTable:
    """Return the table of the finished chunks' rows, in row order (inputs then outputs)."""
    parts = [finished[k] for k in sorted(finished)] or [
        {"rows": np.zeros(0, dtype=np.int64)} | empty_outputs(0)
    ]
    rows = np.concatenate([p["rows"] for p in parts])
    order = np.argsort(rows, kind="stable")
    cols = {k: v[rows[order]] for k, v in inputs.items()}
    cols |= {c: np.concatenate([p[c] for p in parts])[order] for c in OUTPUT_COLUMNS}
    return SweepTable(cols)


class SweepStore:
    """A directory of the finished chunks of one sweep (layout in the module docstring).

    Build it with :meth:`open`.
    """

    def __init__(self, path: Path, chunks: Sequence[NDArray[np.int64]]) -> None:
        self.path = path
        self.chunks = list(chunks)

    @classmethod
    def open(cls, path: str | PathLike[str], spec: SweepSpec, inputs: Columns) -> SweepStore:
        """Create the store, or reopen it for the same spec and inputs.

        Raises
        ------
        SweepStoreError
            If ``path`` is a file, a non-empty directory without a manifest, or the store of
            another sweep.
        """
        p = Path(path)
        manifest: dict[str, Any] = {
            "format": _FORMAT,
            "version": STORE_VERSION,
            "spec_hash": spec.spec_hash,
            "inputs_hash": inputs_hash(inputs),
            "rows": spec.n_rows,
            "spec": spec.to_dict(),
        }
        if p.exists() and not p.is_dir():
            raise SweepStoreError(f"sweep store '{p}' is a file; give a directory path")
        if (p / _MANIFEST).is_file():
            old = _manifest(p)
            for key, what in (("spec_hash", "spec"), ("inputs_hash", "sampled inputs (another NumPy?)")):
                if old.get(key) != manifest[key]:
                    raise SweepStoreError(
                        f"sweep store '{p}' holds another sweep (its {what} differ: {key} "
                        f"{str(old.get(key))[:12]}… ≠ {manifest[key][:12]}…); a changed spec cannot "
                        f"resume it: give another store path or delete '{p}'"
                    )
        elif p.is_dir() and any(p.iterdir()):
            raise SweepStoreError(f"'{p}' is not empty and holds no {_MANIFEST}: not a sweep store")
        else:
            text = json.dumps(manifest, indent=1, allow_nan=False).encode()
            atomic_write_bytes(p / _MANIFEST, lambda fh: fh.write(text))
        for stale in p.glob(".chunk-*.tmp"):  # left by a process killed mid-write
            stale.unlink(missing_ok=True)
        return cls(p, spec.chunks(inputs))

    def _file(self, index: int) -> Path:
        return self.path / f"chunk-{index:06d}.npz"

    def finished(self) -> dict[int, dict[str, NDArray[Any]]]:
        """Load every finished chunk: chunk number → ``rows`` and output columns.

        Raises
        ------
        SweepStoreError
            If a chunk file is unreadable or does not hold its chunk's rows.
        """
        out: dict[int, dict[str, NDArray[Any]]] = {}
        for k, rows in enumerate(self.chunks):
            f = self._file(k)
            if not f.is_file():
                continue
            try:
                with np.load(f, allow_pickle=False) as z:
                    data = {c: z[c] for c in ("rows", *OUTPUT_COLUMNS)}
            except (OSError, ValueError, KeyError, EOFError) as e:
                raise SweepStoreError(
                    f"chunk file '{f}' is unreadable ({e}); delete it to recompute it"
                ) from e
            if not np.array_equal(data["rows"], rows) or any(v.shape != rows.shape for v in data.values()):
                raise SweepStoreError(
                    f"chunk file '{f}' does not hold chunk {k}'s rows; delete it to recompute it"
                )
            out[k] = data
        return out

    def write(self, index: int, outputs: Mapping[str, NDArray[Any]]) -> None:
        """Store a finished chunk atomically."""
        arrays: dict[str, Any] = {"rows": self.chunks[index], **{c: outputs[c] for c in OUTPUT_COLUMNS}}
        atomic_write_bytes(self._file(index), lambda fh: np.savez(fh, **arrays))


def _manifest(p: Path) -> dict[str, Any]:
    try:
        old: dict[str, Any] = json.loads((p / _MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise SweepStoreError(f"'{p / _MANIFEST}' is unreadable ({e}): not a sweep store") from e
    if old.get("format") != _FORMAT or old.get("version") != STORE_VERSION:
        raise SweepStoreError(
            f"'{p}' is not a version-{STORE_VERSION} sweep store (format {old.get('format')!r}, "
            f"version {old.get('version')!r})"
        )
    return old


def read_store(path: str | PathLike[str]) -> SweepTable:
    """Return the table of the rows a store has finished (all of them once the sweep is done).

    Raises
    ------
    SweepStoreError
        If ``path`` is not a readable sweep store.
    """
    p = Path(path)
    if not (p / _MANIFEST).is_file():
        raise SweepStoreError(f"'{p}' is not a sweep store (no {_MANIFEST})")
    spec = SweepSpec.from_dict(_manifest(p)["spec"])
    inputs = spec.inputs()
    return assemble(inputs, SweepStore.open(p, spec, inputs).finished())
