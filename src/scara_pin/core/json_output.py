"""JSON that is JSON: non-finite numbers become ``null``, and the document says which ones.

``json.dumps`` writes ``NaN`` and ``Infinity`` by default, which no strict JSON parser accepts.
:func:`finite_json` replaces every non-finite float by ``null`` and adds one top-level key,
:data:`NON_FINITE_KEY`, mapping the JSON path of each replaced value to what it was
(``"NaN"``, ``"Infinity"`` or ``"-Infinity"``), so that a reader can tell a missing value from
a failed computation.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["NON_FINITE_KEY", "finite_json", "finite_values"]

NON_FINITE_KEY = "non_finite_values"
"""Top-level key listing the values written as ``null`` because they were not finite."""


def _name(x: float) -> str:
    return "NaN" if math.isnan(x) else ("Infinity" if x > 0 else "-Infinity")


def finite_values(
    obj: Any, path: str = "$", found: dict[str, str] | None = None
) -> tuple[Any, dict[str, str]]:
    """Return ``(copy of obj with non-finite floats as None, {json path: what it was})``.

    NumPy scalars and arrays are converted to Python numbers and lists.
    """
    found = {} if found is None else found
    if isinstance(obj, np.ndarray):
        obj = obj.tolist()
    elif isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        if math.isfinite(obj):
            return obj, found
        found[path] = _name(obj)
        return None, found
    if isinstance(obj, Mapping):
        return {str(k): finite_values(v, f"{path}.{k}", found)[0] for k, v in obj.items()}, found
    if isinstance(obj, (list, tuple)):
        return [finite_values(v, f"{path}[{i}]", found)[0] for i, v in enumerate(obj)], found
    return obj, found


def finite_json(obj: Any, *, indent: int | None = 2) -> str:
    """Serialise ``obj`` as strict JSON (no NaN/Infinity).

    Non-finite floats are written as ``null``; if there are any and ``obj`` is a mapping, the
    key :data:`NON_FINITE_KEY` lists their paths and values (for other top-level values the
    output is ``{"value": ..., "non_finite_values": ...}``).
    """
    clean, found = finite_values(obj)
    if found:
        note = {"meaning": "these values were not finite numbers and are written as null", **found}
        clean = (
            {**clean, NON_FINITE_KEY: note}
            if isinstance(clean, dict)
            else {"value": clean, NON_FINITE_KEY: note}
        )
    return json.dumps(clean, indent=indent, allow_nan=False)
