"""Joint-space arrays: checked at the API boundary, and laid out for batch arithmetic.

Inputs are checked for shape ``(..., n)``, finite values and float64 (:func:`as_joint_array`);
per-joint constants (:class:`BatchRows`) and the desired motion of each control sample
(:func:`tile_rows`) are expanded to ``(B, n)`` for batches.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .exceptions import StateError

__all__ = ["TILE_MIN", "BatchRows", "as_joint_array", "is_finite_number", "tile_rows"]


def is_finite_number(x: object) -> bool:
    """Return whether ``x`` is one finite real number: an int or float (numpy's too), not a bool or str."""
    if isinstance(x, bool) or not isinstance(x, int | float | np.integer | np.floating):
        return False
    return bool(np.isfinite(x))


def as_joint_array(
    x: ArrayLike, name: str, *, n: int = 3, max_ndim: int | None = None
) -> NDArray[np.float64]:
    """Return ``x`` as a float64 array whose last axis has length ``n``.

    Parameters
    ----------
    x : array_like
        Joint positions, velocities, accelerations or efforts.
    name : str
        What ``x`` is (``"q"``, ``"v"``, ...), used in error messages.
    n : int
        Required length of the last axis (the number of joints).
    max_ndim : int, optional
        Largest accepted number of dimensions (2 allows ``(n,)`` and ``(B, n)``).

    Raises
    ------
    StateError
        If ``x`` is not numeric, has the wrong shape, or holds NaN/inf.
    """
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise StateError(f"{name} must be an array of real numbers, got {type(x).__name__}: {e}") from e
    if arr.ndim == 0 or arr.shape[-1] != n or (max_ndim is not None and arr.ndim > max_ndim):
        allowed = f"({n},) or (B, {n})" if max_ndim == 2 else f"(..., {n})"
        raise StateError(f"{name} must have shape {allowed} (one value per joint), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise StateError(
            f"{name} must be finite, found {arr[tuple(bad)]} at index {tuple(int(i) for i in bad)}"
        )
    return arr


class BatchRows:
    """Per-joint constants ``(n,)`` as contiguous ``(B, n)`` arrays, for batch arithmetic.

    numpy runs an ``(n,)`` operand broadcast against a ``(B, n)`` array as B inner loops of n
    values: at n = 3 and B = 1000 one product costs 7.6 µs, against 1.2 µs for two ``(B, n)``
    arrays (measured). Gains and friction coefficients used at every control step are therefore
    expanded once and kept for the last batch size and values asked for (compared by identity);
    the arithmetic is elementwise, so the bits are the same. Values that are already ``(B, n)``
    (one row per robot) are returned as they are.
    """

    def __init__(self) -> None:
        self._entry: tuple[tuple[object, ...], tuple[NDArray[np.float64], ...]] = ((), ())

    def __call__(self, batch: int, *values: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Return ``values`` as ``(batch, n)`` arrays (read-only)."""
        entry = self._entry  # one attribute, read and written whole: safe across threads
        key = entry[0]
        if (
            len(key) != len(values) + 1
            or key[0] != batch
            or any(a is not b for a, b in zip(key[1:], values, strict=True))
        ):
            # the key holds the values, so their ids cannot be reused while it is kept
            entry = ((batch, *values), tuple(_expand(v, batch) for v in values))
            self._entry = entry
        return entry[1]


def _expand(value: NDArray[np.float64], batch: int) -> NDArray[np.float64]:
    if value.ndim != 1:
        return value
    out = np.ascontiguousarray(np.broadcast_to(value, (batch, value.shape[0])))
    out.setflags(write=False)
    return out


TILE_MIN = 64
"""Smallest batch for which :func:`tile_rows` pays (measured break-even about 50 robots at 3
joints: below it numpy's broadcast is as fast as the copy)."""


def tile_rows(row: NDArray[np.float64], batch: int) -> NDArray[np.float64]:
    """``row`` ``(n,)`` repeated as ``batch`` rows: a read-only ``(batch, n)`` array.

    The copy repeats the row's bytes in one C-level operation: 0.8 µs for ``(1000, 3)``, against
    7 µs for numpy's own broadcasting copy, which (like any operation of an ``(n,)`` operand over
    ``(B, n)``, see :class:`BatchRows`) runs B inner loops of n values (measured). The values are
    the row's, bit for bit.
    """
    data = np.ascontiguousarray(row, dtype=np.float64).tobytes() * batch
    return np.frombuffer(data, dtype=np.float64).reshape(batch, row.shape[-1])
