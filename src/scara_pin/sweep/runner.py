"""Sweeps over plants, gains and scenarios that scale from a laptop to a Dask cluster.

:func:`run_sweep` takes a :class:`~scara_pin.sweep.spec.SweepSpec` (or a TOML file), cuts its
rows into chunks (:meth:`SweepSpec.chunks`), runs each chunk as batched rollouts
(:func:`~scara_pin.sweep.rollout.run_chunk`) on any :class:`concurrent.futures.Executor` —
none (in-process), a ``ProcessPoolExecutor``, or Dask (``distributed.Client(...).get_executor()``)
— and returns a tidy :class:`~scara_pin.sweep.store.SweepTable`, one row per rollout.

Identical tables whatever the executor: the random rows are drawn once, from the seed, in the
calling process; the chunk plan depends on the spec only; chunks are independent; metrics are
per robot and bit-identical whatever the batch size and thread count; and the table is
reassembled in row order. With ``store=`` every finished chunk is saved at once
(:class:`~scara_pin.sweep.store.SweepStore`), so an interrupted sweep resumes where it stopped.

Needs nothing beyond the core: Dask and tqdm (the progress bar) are optional.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, as_completed
from contextlib import contextmanager
from os import PathLike
from typing import Any

from numpy.typing import NDArray

from .rollout import (
    OUTPUT_COLUMNS,
    ChunkTask,
    SweepError,
    check_executor,
    check_threads,
    describe_row,
    run_chunk,
)
from .spec import SweepSpec, load_spec
from .store import SweepStore, SweepTable, assemble, read_store
from .variables import VARIABLES, Columns, Sample, SweepSpecError, SweepStoreError

__all__ = [
    "OUTPUT_COLUMNS",
    "VARIABLES",
    "Sample",
    "SweepError",
    "SweepSpec",
    "SweepSpecError",
    "SweepStoreError",
    "SweepTable",
    "load_spec",
    "read_store",
    "run_sweep",
]

_SHOWN = 10
"""Failing rows listed in a :class:`SweepError` message (all are in its ``rows``)."""


@contextmanager
def _progress(enabled: bool, total: int, done: int) -> Iterator[Callable[[int], object]]:
    """Yield ``update(n)`` of a tqdm bar on stderr, or a no-op without a TTY, tqdm, or ``enabled``."""
    bar: Any = None
    if enabled and sys.stderr.isatty():
        try:
            bar = importlib.import_module("tqdm").tqdm(
                total=total, initial=done, unit="rollout", desc="sweep"
            )
        except ImportError:
            bar = None
    try:
        yield bar.update if bar is not None else (lambda n: None)
    finally:
        if bar is not None:
            bar.close()


def _failure(
    failures: list[tuple[int, BaseException]],
    chunks: list[NDArray[Any]],
    variables: Columns,
    done: int,
    store: str | PathLike[str] | None,
) -> SweepError:
    """One :class:`SweepError` naming the failing rows and their inputs."""
    rows: list[int] = []
    lines: list[str] = []
    for k, e in sorted(failures, key=lambda f: f[0]):
        if isinstance(e, SweepError):
            rows += e.rows
            lines += [
                f"{describe_row(*x[:2])}: {x[2]}" for x in zip(e.rows, e.inputs, e.reasons, strict=True)
            ]
        else:
            chunk = [int(r) for r in chunks[k]]
            rows += chunk
            first = describe_row(chunk[0], {n: v[chunk[0]].item() for n, v in variables.items()})
            lines.append(f"chunk {k} ({len(chunk)} rows from {first}): {type(e).__name__}: {e}")
    kept = f"; they are kept in the store '{store}'" if store is not None else ""
    more = f"\n  ... and {len(lines) - _SHOWN} more" if len(lines) > _SHOWN else ""
    text = (
        f"{len(rows)} row(s) of the sweep failed, {done} finished{kept}:\n  "
        + "\n  ".join(lines[:_SHOWN])
        + more
    )
    inputs = [{n: v[r].item() for n, v in variables.items()} for r in rows]
    return SweepError(text, rows, inputs)


def run_sweep(
    spec: SweepSpec | str | PathLike[str],
    *,
    executor: Executor | None = None,
    progress: bool = True,
    store: str | PathLike[str] | None = None,
    threads: int | None = None,
) -> SweepTable:
    """Run every row of a sweep and return the table, one row per rollout, in row order.

    Parameters
    ----------
    spec : SweepSpec or path
        The sweep, or a TOML file with one (:func:`~scara_pin.sweep.spec.load_spec`).
    executor : concurrent.futures.Executor, optional
        Where chunks run: ``None`` in this process, one after the other; otherwise submitted
        all at once (a ``ProcessPoolExecutor``, ``distributed.Client(...).get_executor()``,
        ...). The task and its result are picklable; workers need scara_pin installed.
    progress : bool
        Show a tqdm progress bar on stderr (only on a TTY, and only if tqdm is installed).
    store : path, optional
        Directory keeping every finished chunk (:class:`~scara_pin.sweep.store.SweepStore`).
        Rerunning with the same spec and store runs only the missing chunks.
    threads : int, optional
        Pinocchio threads per batched dynamics call; default 1 with an executor (one per
        worker process), the :class:`~scara_pin.thesis.robot.Robot` default in-process.

    Returns
    -------
    SweepTable
        Columns ``row``, the spec's variables, then :data:`OUTPUT_COLUMNS` (a generic arm's:
        :func:`~scara_pin.sweep.rollout.output_columns` of its n joints).

    Raises
    ------
    ParameterError
        For an ``executor`` that is not a :class:`concurrent.futures.Executor`, or ``threads``
        other than ``None`` or an integer >= 1 (checked before anything runs).
    SweepSpecError
        For an invalid spec or spec file.
    SweepStoreError
        If ``store`` belongs to another sweep or another arm, or another process is writing it.
    SweepError
        After every chunk has been tried, if some failed: it names each failing row and its
        inputs (``rows``, ``inputs``); the finished chunks are in the store.
    """
    executor, threads = check_executor(executor), check_threads(threads)
    spec = spec if isinstance(spec, SweepSpec) else load_spec(spec)
    inputs = spec.inputs()
    chunks = spec.chunks(inputs)
    saved = SweepStore.open(store, spec, inputs) if store is not None else None
    try:
        return _run(spec, inputs, chunks, saved, executor, progress, threads, store)
    finally:
        if saved is not None:
            saved.close()


def _run(
    spec: SweepSpec,
    inputs: Columns,
    chunks: list[NDArray[Any]],
    saved: SweepStore | None,
    executor: Executor | None,
    progress: bool,
    threads: int | None,
    store: str | PathLike[str] | None,
) -> SweepTable:
    """Run the pending chunks of a sweep (:func:`run_sweep`, with the store open)."""
    finished = saved.finished() if saved is not None else {}
    variables = {k: v for k, v in inputs.items() if k != "row"}
    per_chunk = threads if threads is not None else (None if executor is None else 1)

    def task(k: int) -> ChunkTask:
        return ChunkTask(chunks[k], {n: v[chunks[k]] for n, v in variables.items()}, spec, per_chunk)

    pending = [k for k in range(len(chunks)) if k not in finished]
    failures: list[tuple[int, BaseException]] = []
    done = sum(chunks[k].size for k in finished)
    with _progress(progress, spec.n_rows, done) as update:

        def finish(k: int, out: dict[str, NDArray[Any]]) -> None:
            if saved is not None:
                saved.write(k, out)
            finished[k] = out
            update(chunks[k].size)

        if executor is None:
            for k in pending:
                try:
                    out = run_chunk(task(k))
                except Exception as e:  # reported with the chunk's rows once all chunks ran
                    failures.append((k, e))
                else:
                    finish(k, out)
        else:
            futures = {executor.submit(run_chunk, task(k)): k for k in pending}
            try:
                for f in as_completed(futures):
                    try:
                        out = f.result()
                    except Exception as e:  # a worker's error, or a lost worker
                        failures.append((futures[f], e))
                    else:
                        finish(futures[f], out)
            finally:  # on an interrupt: do not leave queued chunks behind
                for f in futures:
                    f.cancel()
    if failures:
        n_done = sum(chunks[k].size for k in finished)
        raise _failure(failures, chunks, variables, n_done, store) from failures[0][1]
    return assemble(inputs, finished, spec.joints)
