"""Sweep specifications: which rollouts a sweep runs, as a grid and/or a seeded random sample.

A :class:`SweepSpec` names *variables* and their values. Every row of the sweep is one rollout
of the thesis loop (:class:`~scara_pin.control.controllers.FuzzyComputedTorque`, controller model the
nominal :class:`~scara_pin.thesis.parameters.ScaraParameters`) on a plant and with gains set by the
row's variables. Rows are the Cartesian product of the grid axes (in declaration order, the
last axis varying fastest) times the random sample (inner loop: every grid point sees the same
samples, i.e. common random numbers). Variables not in a row keep their defaults.

The variables, their units and the random distributions: :mod:`scara_pin.sweep.variables`.
"""

from __future__ import annotations

import hashlib
import importlib
import itertools
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..control.controllers import FuzzyComputedTorque, FuzzyGains
from ..core.exceptions import MissingDependencyError, ParameterError
from ..core.limits import check_limit, check_steps
from ..sim.trajectory import scenario as make_scenario
from .variables import (
    BANDWIDTH_DEFAULTS,
    BANDWIDTH_VARIABLES,
    CATEGORICAL_VARIABLES,
    PLANT_VARIABLES,
    Columns,
    Sample,
    SweepSpecError,
    Value,
    check_int,
    check_name,
    check_value,
)

__all__ = ["SweepSpec", "load_spec"]

_SWEEP_KEYS = ("scenario", "duration", "dt", "chunk_size")
_PERIOD = FuzzyComputedTorque.period
"""Sampling period of the thesis loop in [s] (1 kHz): dt must divide it."""


def _gain_set(name: str, d: object) -> FuzzyGains:
    where = f"gains.{name}"
    if isinstance(d, FuzzyGains):
        if any(np.shape(getattr(d, f)) != (3,) for f in ("error", "rate", "output")):
            raise SweepSpecError(f"{where}: a gain set has one gain per joint, shape (3,), not a batch")
        return d
    if not isinstance(d, Mapping) or not d:
        raise SweepSpecError(f"{where}: give error/rate/output or omega/zeta/error_range, got {d!r}")
    keys = set(d)
    try:
        if keys == {"error", "rate", "output"}:
            return FuzzyGains(d["error"], d["rate"], d["output"])
        if keys <= set(BANDWIDTH_DEFAULTS):
            kw: dict[str, Any] = {k: np.asarray(v, dtype=np.float64) for k, v in d.items()}
            return FuzzyGains.from_bandwidth(**kw)
    except (ParameterError, TypeError, ValueError) as e:
        raise SweepSpecError(f"{where}: {e}") from e
    raise SweepSpecError(
        f"{where}: keys {sorted(keys)}; give all of error, rate, output (G1-G9) "
        "or some of omega, zeta, error_range (FuzzyGains.from_bandwidth)"
    )


@dataclass(frozen=True, init=False, eq=False)
class SweepSpec:
    """What a sweep runs: variables on a grid and/or sampled, and the run settings.

    Parameters
    ----------
    grid : mapping, optional
        Variable name → list of values (a scalar is a one-value axis).
    sample : Sample, optional
        Seeded random variables, crossed with the grid.
    gain_sets : mapping, optional
        Name → :class:`FuzzyGains` (or its TOML form), selectable with the ``gains`` variable.
    scenario : str
        Trajectory of rows without a ``scenario`` variable.
    duration, dt : float
        Simulated time and step of every rollout in [s].
    chunk_size : int
        Rows per chunk; a chunk is one unit of work (one :func:`simulate_batch` per scenario).
    """

    grid: tuple[tuple[str, tuple[Value, ...]], ...]
    sample: Sample | None
    gain_sets: tuple[tuple[str, FuzzyGains], ...]
    scenario: str
    duration: float
    dt: float
    chunk_size: int

    def __init__(
        self,
        grid: Mapping[str, object] | None = None,
        sample: Sample | None = None,
        gain_sets: Mapping[str, object] | None = None,
        *,
        scenario: str = "thesis",
        duration: float = 10.0,
        dt: float = 1e-3,
        chunk_size: int = 250,
    ) -> None:
        axes = []
        for k, vals in (grid or {}).items():
            seq = vals if isinstance(vals, (list, tuple)) else [vals]
            if not seq:
                raise SweepSpecError(f"grid.{k}: empty list of values; give at least one or drop the axis")
            axes.append((check_name(k, "grid"), tuple(check_value(k, v, f"grid.{k}") for v in seq)))
        sets = tuple((str(k), _gain_set(str(k), v)) for k, v in (gain_sets or {}).items())
        if any(k == "default" for k, _ in sets):
            raise SweepSpecError("gains.default is built in (the hand-set gains); name your set otherwise")
        for field, value in (("grid", axes), ("gain_sets", sets)):
            object.__setattr__(self, field, tuple(value))
        if sample is not None and not isinstance(sample, Sample):
            raise SweepSpecError(f"sample must be a Sample(n, seed, distributions), got {sample!r}")
        object.__setattr__(self, "sample", sample)
        for k, v in {"scenario": scenario, "duration": duration, "dt": dt, "chunk_size": chunk_size}.items():
            object.__setattr__(self, k, v)
        self._check()

    def _declared(self) -> list[tuple[str, tuple[Value, ...]]]:
        """(variable, values or distribution parameters), grid first, in declaration order."""
        sampled = [(k, p) for k, _, p in self.sample.distributions] if self.sample else []
        return list(self.grid) + sampled

    def _check(self) -> None:
        names = [k for k, _ in self._declared()]
        if not names:
            raise SweepSpecError("an empty sweep: give a [grid] axis or a [sample]")
        twice = sorted({k for k in names if names.count(k) > 1})
        if twice:
            raise SweepSpecError(f"variables given twice (grid and sample?): {', '.join(twice)}")
        for a in ("omega", "zeta"):
            if a in names and any(f"{a}{j}" in names for j in (1, 2, 3)):
                raise SweepSpecError(f"give {a} (all joints) or {a}1..{a}3, not both")
        if "gains" in names and set(names) & set(BANDWIDTH_VARIABLES):
            raise SweepSpecError(
                "the gains variable (a named set) cannot be combined with omega/zeta/error_range"
            )
        known = {"default"} | {k for k, _ in self.gain_sets}
        for name, values in self._declared():
            for v in values if name in CATEGORICAL_VARIABLES else ():
                if name == "gains" and v not in known:
                    raise SweepSpecError(f"gain set {v!r} is not defined; known: {', '.join(sorted(known))}")
                if name == "scenario":
                    self._scenario_checked(str(v))
        self._scenario_checked(self.scenario)
        for k in ("duration", "dt"):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                raise SweepSpecError(f"sweep.{k} must be a positive number of seconds, got {v!r}")
            object.__setattr__(self, k, float(v))
        for what, t in (("sweep.duration", self.duration), ("the controller period", _PERIOD)):
            if not (round(t / self.dt) >= 1 and abs(round(t / self.dt) * self.dt - t) <= 1e-9 * t):
                raise SweepSpecError(f"{what} {t} s must be a multiple of dt = {self.dt} s")
        check_int(self.chunk_size, "sweep.chunk_size", 1)
        check_limit("chunk_rows", self.chunk_size, f"sweep.chunk_size = {self.chunk_size}")
        if self.sample is not None:
            check_limit("sample_size", self.sample.n, f"sample.n = {self.sample.n}")
        sizes = " × ".join(str(len(v)) for _, v in self.grid) or "1"
        check_limit(
            "sweep_rows",
            self.n_rows,
            f"the sweep (grid {sizes} × sample {self.sample.n if self.sample else 1})",
        )
        steps = self.duration / self.dt
        check_steps(steps, f"sweep.duration {self.duration:g} s at dt = {self.dt:g} s")

    @staticmethod
    def _scenario_checked(name: str) -> None:
        try:
            make_scenario(name)
        except ParameterError as e:
            raise SweepSpecError(f"sweep scenario: {e}") from e

    @property
    def variables(self) -> tuple[str, ...]:
        """Swept variable names, grid axes first, in declaration order."""
        return tuple(k for k, _ in self._declared())

    @property
    def n_rows(self) -> int:
        """Number of rollouts: the grid size times the sample size."""
        return math.prod(len(v) for _, v in self.grid) * (self.sample.n if self.sample else 1)

    def inputs(self) -> Columns:
        """Return the input columns: ``row`` (int64) then every variable, ``(n_rows,)`` each."""
        points = list(itertools.product(*(v for _, v in self.grid)))
        drawn = self.sample.draw() if self.sample else {}
        n_sample = self.sample.n if self.sample else 1
        cols: Columns = {"row": np.arange(len(points) * n_sample, dtype=np.int64)}
        for i, (k, _) in enumerate(self.grid):
            cols[k] = np.repeat(np.asarray([p[i] for p in points]), n_sample)
        for k, v in drawn.items():
            cols[k] = np.tile(v, len(points))
        return cols

    def chunks(self, inputs: Columns) -> list[NDArray[np.int64]]:
        """Cut the rows into chunks of ``chunk_size``, rows of the same plant and scenario together.

        Rows are ordered by the first appearance of their (scenario, plant variables), then by
        row number, so that a chunk holds few distinct plants (each costs one dynamics call per
        step in :func:`~scara_pin.sim.batch.simulate_batch`). The plan depends on the spec only.
        """
        keys = [k for k in ("scenario", *PLANT_VARIABLES) if k in inputs]
        order = np.asarray(inputs["row"], dtype=np.int64)
        if keys:
            groups: dict[tuple[Value, ...], list[int]] = {}
            for r, key in enumerate(zip(*(inputs[k].tolist() for k in keys), strict=True)):
                groups.setdefault(key, []).append(r)
            order = np.asarray([r for g in groups.values() for r in g], dtype=np.int64)
        return [order[i : i + self.chunk_size] for i in range(0, order.size, self.chunk_size)]

    def to_dict(self) -> dict[str, Any]:
        """JSON/TOML-ready canonical form (gain sets as G1-G9 lists); ``from_dict`` inverts it."""
        out: dict[str, Any] = {
            "sweep": {k: getattr(self, k) for k in _SWEEP_KEYS},
            "grid": {k: list(v) for k, v in self.grid},
        }
        if self.sample is not None:
            dist = {k: {kind: list(p)} for k, kind, p in self.sample.distributions}
            out["sample"] = {"n": self.sample.n, "seed": self.sample.seed} | dist
        out["gains"] = {
            k: {f: np.asarray(getattr(g, f)).tolist() for f in ("error", "rate", "output")}
            for k, g in self.gain_sets
        }
        return out

    @property
    def spec_hash(self) -> str:
        """SHA-256 of the canonical form: equal hashes mean the same rows, chunks and settings."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SweepSpec:
        """Build a spec from its TOML layout: ``[sweep]``, ``[grid]``, ``[sample]``, ``[gains.NAME]``."""
        unknown = set(d) - {"sweep", "grid", "sample", "gains"}
        if unknown:
            raise SweepSpecError(
                f"unknown table(s) {sorted(unknown)}; a spec has [sweep], [grid], [sample], [gains.*]"
            )
        tables = {k: d.get(k, {}) for k in ("sweep", "grid", "sample", "gains")}
        for k, t in tables.items():
            if not isinstance(t, Mapping):
                raise SweepSpecError(f"[{k}] must be a table, got {t!r}")
        bad = set(tables["sweep"]) - set(_SWEEP_KEYS)
        if bad:
            raise SweepSpecError(f"unknown [sweep] key(s) {sorted(bad)}; valid: {', '.join(_SWEEP_KEYS)}")
        sample = None
        if tables["sample"]:
            s = dict(tables["sample"])
            if "n" not in s:
                raise SweepSpecError("[sample] needs n, the number of samples")
            sample = Sample(s.pop("n"), s.pop("seed", 0), s)
        return cls(tables["grid"], sample, tables["gains"], **tables["sweep"])


def _toml(text: str, source: str) -> dict[str, Any]:
    for module in ("tomllib", "tomli"):  # tomllib from Python 3.11, tomli before
        try:
            toml = importlib.import_module(module)
        except ModuleNotFoundError:
            continue
        try:
            out: dict[str, Any] = toml.loads(text)
        except toml.TOMLDecodeError as e:
            raise SweepSpecError(f"{source} is not valid TOML: {e}") from e
        except RecursionError as e:
            raise SweepSpecError(f"{source} nests arrays or tables too deeply to be a sweep spec") from e
        return out
    raise MissingDependencyError("reading TOML on Python 3.10 needs tomli: pip install 'scara-pin[sweep]'")


def load_spec(path: str | PathLike[str]) -> SweepSpec:
    """Read a sweep spec from a TOML file (layout: :meth:`SweepSpec.from_dict`).

    Raises
    ------
    SweepSpecError
        Missing file, a directory, a binary (not UTF-8) file, invalid or too deeply nested TOML,
        or an invalid spec (the message names the key).
    LimitExceededError
        If the file exceeds ``spec_bytes``, or the spec ``sweep_rows``, ``sample_size``,
        ``chunk_rows`` or ``steps`` (:mod:`scara_pin.core.limits`).
    """
    if not isinstance(path, (str, PathLike)):
        raise SweepSpecError(f"a sweep spec path must be a str or path-like, got {type(path).__name__}")
    p = Path(path)
    try:
        if p.is_dir():
            raise SweepSpecError(f"the sweep spec '{p}' is a directory; give a .toml file")
        check_limit("spec_bytes", p.stat().st_size, f"the sweep spec '{p}'")
        text = p.read_bytes().decode("utf-8")
    except OSError as e:
        raise SweepSpecError(f"cannot read the sweep spec '{p}': {e.strerror or e}") from e
    except UnicodeDecodeError as e:
        raise SweepSpecError(
            f"the sweep spec '{p}' is not UTF-8 text ({e.reason} at byte {e.start}); a spec is a "
            "TOML file (see examples/payload_sweep.toml)"
        ) from e
    try:
        return SweepSpec.from_dict(_toml(text, f"'{p}'"))
    except SweepSpecError as e:
        raise SweepSpecError(f"'{p}': {e}") from e
