"""Limits checked before allocation: every input that sizes memory or time is bounded first.

Each limit has a name, a documented default and a unit (:data:`LIMITS`). Exceeding one raises
:class:`~scara_pin.core.exceptions.LimitExceededError`, which names the limit and says how to raise
it. A limit is raised (or lowered) three ways, the first that applies winning:

1. in Python, :func:`set_limit` (``set_limit("steps", 10**7)``) or, for a block,
   :func:`raised_limits` (``with raised_limits(steps=10**7): ...``);
2. for the command line, the environment variable ``SCARA_PIN_LIMIT_<NAME>``
   (``SCARA_PIN_LIMIT_STEPS=10000000 scara-pin track --duration 10000``);
3. otherwise the default.

The defaults are generous for the package's uses (a 10 s run at 1 kHz has 10,000 steps; the
largest robots of example-robot-data have about 100 links) and small enough that a hostile or
mistyped input fails in milliseconds instead of exhausting memory.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from .exceptions import LimitExceededError, ParameterError

__all__ = [
    "LIMITS",
    "Limit",
    "check_count",
    "check_limit",
    "check_steps",
    "get_limit",
    "limits_markdown",
    "raised_limits",
    "set_limit",
]


@dataclass(frozen=True)
class Limit:
    """One named limit.

    Attributes
    ----------
    name : str
        Its name (``SCARA_PIN_LIMIT_<NAME>`` in the environment).
    default : int
        The value used when nothing overrides it.
    unit : str
        What is counted.
    what : str
        What the limit bounds, and why the default is what it is.
    """

    name: str
    default: int
    unit: str
    what: str


LIMITS: dict[str, Limit] = {
    lim.name: lim
    for lim in (
        Limit("urdf_bytes", 16 * 2**20, "bytes", "size of a URDF file or text (UR5: 13 kB)"),
        Limit(
            "urdf_elements",
            200_000,
            "XML elements",
            "elements of a URDF document, counted before a model is built",
        ),
        Limit("urdf_links", 1_000, "links", "<link> elements of a URDF (humanoids have about 100)"),
        Limit(
            "urdf_joints",
            100,
            "moving joints",
            "non-fixed joints of a URDF: Pinocchio's Data of a chain takes 5 MB at 50, 36 MB at 100",
        ),
        Limit("spec_bytes", 2**20, "bytes", "size of a sweep spec (TOML) file"),
        Limit(
            "sweep_rows",
            1_000_000,
            "rows",
            "rollouts of one sweep (grid size × sample size) or tuning budget",
        ),
        Limit("sample_size", 1_000_000, "samples", "n of a sweep's random [sample]"),
        Limit(
            "check_states",
            100_000,
            "states",
            "random states of check_model, validate and robots --samples (100 000: about 40 s for the "
            "thesis arm, 2 min for the Panda)",
        ),
        Limit("chunk_rows", 100_000, "rows", "chunk_size of a sweep (rows per unit of work)"),
        Limit("workers", 256, "processes", "local worker processes of --workers N (sweep, tune)"),
        Limit(
            "steps",
            2_000_000,
            "steps",
            "integration steps of one run, duration / dt (the thesis arm at dt 1 ms: 300 MB of records)",
        ),
        Limit(
            "batch_robots",
            1_000_000,
            "robots",
            "robots of one simulate_batch (a sweep runs its rows in chunks of at most chunk_rows)",
        ),
        Limit(
            "record_values",
            100_000_000,
            "values",
            "recorded q, q̇, τ, u of a batch: robots × kept samples × joints × 4 (800 MB)",
        ),
        Limit(
            "fis_points",
            10_000_000,
            "points",
            "input points of one fuzzy evaluation, after broadcasting (1000 robots × 7 joints: 7000)",
        ),
        Limit("keyframes", 100_000, "keyframes", "animation keyframes of an HTML export, duration × fps"),
        Limit(
            "mesh_bytes",
            256 * 2**20,
            "bytes",
            "mesh files and textures a visual model reads and an HTML export embeds (Panda: 10.1 MiB)",
        ),
        Limit(
            "npz_array_elements",
            50_000_000,
            "elements",
            "elements of one array in a .npz file, from its header",
        ),
        Limit("npz_bytes", 2**30, "bytes", "decompressed size of a .npz file (sum of its members)"),
        Limit(
            "expression_chars",
            100_000,
            "characters",
            "text of one expression read by the symbolic layer, or digits of an exact power in it",
        ),
        Limit(
            "expression_terms",
            300,
            "terms",
            "terms of one symbolic expression multiplied out (products, powers and sin/cos of sums), "
            "estimated before SymPy expands it: the thesis audit's largest has 50; compare takes "
            "1 s at 230 terms and 2 min at 860",
        ),
        Limit(
            "chain_joints",
            12,
            "joints",
            "joints of a SerialChain derived with SymPy (its cost grows faster than n⁴; the thesis arm: 3)",
        ),
        Limit(
            "hiding_checks",
            10_000,
            "zero tests",
            "parameter equalities (single and paired) tried on one differing entry of compare",
        ),
    )
}
"""Every limit, by name."""

_overrides: dict[str, int] = {}


def _known(name: str) -> Limit:
    if name not in LIMITS:
        raise ParameterError(f"unknown limit {name!r}; limits: {', '.join(LIMITS)}")
    return LIMITS[name]


def _as_limit_value(name: str, value: object, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ParameterError(f"{where}: limit {name} must be an integer >= 1, got {value!r}")
    return value


def get_limit(name: str) -> int:
    """Return the current value of limit ``name`` (override, environment, or default).

    Raises
    ------
    ParameterError
        For an unknown name, or an environment value that is not an integer >= 1.
    """
    lim = _known(name)
    if name in _overrides:
        return _overrides[name]
    env = f"SCARA_PIN_LIMIT_{name.upper()}"
    raw = os.environ.get(env)
    if raw is None or raw.strip() == "":
        return lim.default
    try:
        value = int(raw.strip().replace("_", ""))
    except ValueError as e:
        raise ParameterError(f"environment variable {env}={raw!r} is not an integer") from e
    return _as_limit_value(name, value, env)


def set_limit(name: str, value: int | None) -> None:
    """Set limit ``name`` to ``value`` for this process; ``None`` restores the default.

    Raises
    ------
    ParameterError
        For an unknown name or a value that is not an integer >= 1.
    """
    _known(name)
    if value is None:
        _overrides.pop(name, None)
    else:
        _overrides[name] = _as_limit_value(name, value, "set_limit")


@contextmanager
def raised_limits(**values: int) -> Iterator[None]:
    """Set limits for the duration of a ``with`` block (``raised_limits(steps=10**7)``)."""
    saved = {k: _overrides.get(k) for k in values}
    try:
        for k, v in values.items():
            set_limit(k, v)
        yield
    finally:
        for k, old in saved.items():
            set_limit(k, old)


def check_limit(name: str, value: int | float, what: str) -> None:
    """Raise :class:`LimitExceededError` if ``value`` exceeds limit ``name``.

    Parameters
    ----------
    name : str
        The limit.
    value : int or float
        The requested amount (e.g. rows, steps, bytes), in the limit's unit.
    what : str
        What was requested, for the message (e.g. ``"--duration 1e6 s at dt 0.001 s"``).
    """
    limit = get_limit(name)
    if not value <= limit:  # NaN counts as exceeding
        lim = LIMITS[name]
        raise LimitExceededError(
            f"{what} needs {value:.6g} {lim.unit}, above the limit {name} = {limit} ({lim.what}). "
            f"If this is intended, raise it: scara_pin.core.limits.set_limit({name!r}, N) in Python, "
            f"or SCARA_PIN_LIMIT_{name.upper()}=N for the command line",
            name,
            value,
            limit,
        )


def check_count(name: str, value: object, *, minimum: int = 1, limit: str | None = None) -> int:
    """Return ``value`` if it is an integer >= ``minimum`` (and within limit ``limit``).

    Raises
    ------
    ParameterError
        If ``value`` is not an integer (bools and floats are refused) or is below ``minimum``.
    LimitExceededError
        If it exceeds the named limit.
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if limit is not None:
        check_limit(limit, int(value), f"{name} = {value}")
    return int(value)


def check_steps(n_steps: int | float, what: str = "the run") -> None:
    """Refuse a run of more than the ``steps`` limit of integration steps (duration / dt)."""
    check_limit("steps", n_steps, what)


def limits_markdown() -> str:
    """Return the Markdown table of every limit and its default (for the README)."""
    rows = [f"| `{lim.name}` | {lim.default:,} {lim.unit} | {lim.what} |" for lim in LIMITS.values()]
    return "\n".join(["| limit | default | bounds |", "|---|---|---|", *rows])
