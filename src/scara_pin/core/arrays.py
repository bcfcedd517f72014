"""Checking joint-space arrays at the API boundary: shape ``(..., 3)``, finite, float64."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .exceptions import StateError

__all__ = ["as_joint_array"]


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
