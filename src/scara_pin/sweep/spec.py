"""Sweep specifications: which rollouts a sweep runs, as a grid and/or a seeded random sample.

A :class:`SweepSpec` names *variables* and their values. Every row of the sweep is one rollout
of the thesis loop (:class:`~scara_pin.control.controllers.FuzzyComputedTorque`, controller model the
nominal :class:`~scara_pin.thesis.parameters.ScaraParameters`) on a plant and with gains set by the
row's variables. A spec may name another arm instead (``robot = "ur5"`` or ``urdf = "arm.urdf"``
in ``[sweep]``, as ``scara-pin sweep --robot`` / ``--urdf`` does): the controller's model is then
that arm as loaded (:func:`scara_pin.model.arms.load_arm`), the plants its variants
(:func:`scara_pin.model.arms.arm_variant`), the motion one of
:func:`scara_pin.sim.trajectory.arm_motion` (default the joint sinusoid of ``track --robot``).
Rows are the Cartesian product of the grid axes (in declaration order, the last axis varying
fastest) times the random sample (inner loop: every grid point sees the same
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
from functools import cache
from os import PathLike
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from ..control.controllers import FuzzyComputedTorque, FuzzyGains
from ..core.exceptions import MissingDependencyError, ParameterError, ScaraPinError
from ..core.limits import check_limit, check_steps, get_limit
from ..model.arm import Arm
from ..model.arms import load_arm, with_mass_scale
from ..sim.trajectory import ARM_AMPLITUDE, ARM_FREQUENCY, ARM_MOTIONS, arm_motion
from ..sim.trajectory import scenario as make_scenario
from .variables import (
    BANDWIDTH_DEFAULTS,
    CATEGORICAL_VARIABLES,
    PLANT_VARIABLES,
    THESIS_ONLY,
    Columns,
    Sample,
    SweepSpecError,
    Value,
    bandwidth_variables,
    check_int,
    check_name,
    check_value,
)

__all__ = ["SweepSpec", "load_spec"]

_SWEEP_KEYS = ("scenario", "duration", "dt", "chunk_size")
_ARM_KEYS = ("robot", "urdf")
"""``[sweep]`` keys naming a generic arm (at most one; absent: the thesis arm)."""
_URDF_BY_TEXT = "(a URDF file, identified by its text)"
"""What :attr:`SweepSpec.spec_hash` hashes for a ``urdf`` path (the path itself may move)."""
_MOTION_KEYS = ("amplitude", "frequency")
"""``[sweep]`` keys of a generic arm's motion (:func:`~scara_pin.sim.trajectory.arm_motion`)."""
_PERIOD = FuzzyComputedTorque.period
"""Sampling period of the thesis loop in [s] (1 kHz): dt must divide it."""


def _loaded(source: str) -> Arm:
    """Return the arm ``source`` (a name of :data:`scara_pin.model.arms.ROBOTS` or a URDF file).

    Loaded once per process and file version: a URDF file changed since (its modification time
    or size) is loaded again.
    """
    try:
        st = Path(source).stat()
        stamp: tuple[int, int] | None = (st.st_mtime_ns, st.st_size)
    except OSError:  # a registered name, or a missing file (load_arm says which)
        stamp = None
    return _load(source, stamp)


@cache
def _load(source: str, stamp: tuple[int, int] | None) -> Arm:
    return load_arm(source)


def _gain_set(name: str, d: object, joints: int | None) -> FuzzyGains:
    where = f"gains.{name}"
    n = 3 if joints is None else joints
    if isinstance(d, FuzzyGains):
        if any(np.shape(getattr(d, f)) != (n,) for f in ("error", "rate", "output")):
            raise SweepSpecError(f"{where}: a gain set has one gain per joint, shape ({n},), not a batch")
        return d
    if not isinstance(d, Mapping) or not d:
        raise SweepSpecError(f"{where}: give error/rate/output or omega/zeta/error_range, got {d!r}")
    keys = set(d)
    try:
        if keys == {"error", "rate", "output"}:
            gains = FuzzyGains(d["error"], d["rate"], d["output"])
            if gains.joints != n:
                raise SweepSpecError(f"{where}: give {n} values per gain (one per joint), got {gains.joints}")
            return gains
        if keys <= set(BANDWIDTH_DEFAULTS):
            kw: dict[str, Any] = {k: np.asarray(v, dtype=np.float64) for k, v in d.items()}
            if joints is None:
                return FuzzyGains.from_bandwidth(**kw)
            return FuzzyGains.from_bandwidth(**kw, joints=joints)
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
    scenario : str, optional
        Trajectory of rows without a ``scenario`` variable (default ``"thesis"``, or
        ``"sinusoid"`` for a generic arm).
    duration, dt : float
        Simulated time and step of every rollout in [s].
    chunk_size : int
        Rows per chunk; a chunk is one unit of work (one :func:`simulate_batch` per scenario).
    robot, urdf : str, optional
        A generic arm instead of the thesis arm: a name of :data:`scara_pin.model.arms.ROBOTS`
        or a URDF file (at most one of them). It is loaded when the spec is built.
    amplitude, frequency : float, optional
        A generic arm's motion (:func:`~scara_pin.sim.trajectory.arm_motion`): amplitude in
        [rad or m] per joint (the radius [m] of ``circle``) and frequency in [rad/s]; unset, the
        defaults of ``scara-pin track --robot`` (0.2, 1.0). Not for the thesis arm, whose
        scenarios are the thesis's.
    """

    grid: tuple[tuple[str, tuple[Value, ...]], ...]
    sample: Sample | None
    gain_sets: tuple[tuple[str, FuzzyGains], ...]
    scenario: str
    duration: float
    dt: float
    chunk_size: int
    robot: str | None
    urdf: str | None
    amplitude: float | None
    frequency: float | None

    def __init__(
        self,
        grid: Mapping[str, object] | None = None,
        sample: Sample | None = None,
        gain_sets: Mapping[str, object] | None = None,
        *,
        scenario: str | None = None,
        duration: float = 10.0,
        dt: float = 1e-3,
        chunk_size: int = 250,
        robot: str | None = None,
        urdf: str | None = None,
        amplitude: float | None = None,
        frequency: float | None = None,
    ) -> None:
        for key, given in (("robot", robot), ("urdf", urdf)):
            if given is not None and not (isinstance(given, str) and given):
                raise SweepSpecError(
                    f"sweep.{key} must be a robot name or a URDF path (a string), got {given!r}"
                )
            object.__setattr__(self, key, given)
        if robot is not None and urdf is not None:
            raise SweepSpecError(
                f"the spec names robot = {robot!r} and urdf = {urdf!r}: give one arm, not both"
            )
        if self.source is not None:
            try:
                _loaded(self.source)
            except ScaraPinError as e:
                raise SweepSpecError(f"sweep.{'robot' if robot else 'urdf'} {self.source!r}: {e}") from e
        motion: tuple[tuple[str, object], ...] = (("amplitude", amplitude), ("frequency", frequency))
        for key, value in motion:
            if value is not None:
                if self.source is None:
                    raise SweepSpecError(
                        f"sweep.{key} sets a generic arm's motion; the thesis arm's scenarios are the "
                        "thesis's (name robot or urdf, or drop the key)"
                    )
                number = isinstance(value, int | float) and not isinstance(value, bool)
                if not (number and math.isfinite(cast(float, value)) and cast(float, value) > 0.0):
                    raise SweepSpecError(f"sweep.{key} must be a finite number > 0, got {value!r}")
                value = float(cast(float, value))
            object.__setattr__(self, key, value)
        if scenario is None:
            scenario = "thesis" if self.source is None else "sinusoid"
        axes = []
        for k, vals in (grid or {}).items():
            seq = vals if isinstance(vals, (list, tuple)) else [vals]
            if not seq:
                raise SweepSpecError(f"grid.{k}: empty list of values; give at least one or drop the axis")
            axes.append((check_name(k, "grid"), tuple(check_value(k, v, f"grid.{k}") for v in seq)))
        sets = tuple((str(k), _gain_set(str(k), v, self.joints)) for k, v in (gain_sets or {}).items())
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
        self._arm_checked(names)
        n = self.joints or 3
        for a in ("omega", "zeta"):
            if a in names and any(f"{a}{j}" in names for j in range(1, n + 1)):
                raise SweepSpecError(f"give {a} (all joints) or {a}1..{a}{n}, not both")
        if "gains" in names and set(names) & set(bandwidth_variables(self.joints)):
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

    def _arm_checked(self, names: list[str]) -> None:
        """Refuse variables the arm does not have: thesis-only ones, joints past its n."""
        arm = "the thesis arm" if self.source is None else f"the arm {self.source!r}"
        if self.source is not None and set(names) & set(THESIS_ONLY):
            bad = ", ".join(k for k in names if k in THESIS_ONLY)
            raise SweepSpecError(
                f"{bad}: the masses m1-m3 and gains G1-G9 are the thesis arm's; for {arm} sweep "
                "mass_error, payload, omega/zeta/error_range per joint, or [gains.NAME] sets"
            )
        allowed = set(bandwidth_variables(self.joints))
        for k in names:
            if k not in allowed and k.rstrip("0123456789") in ("omega", "zeta", "error_range"):
                n = self.joints or 3
                raise SweepSpecError(f"{k}: {arm} has {n} joints, so its per-joint variables end in 1..{n}")

    @property
    def source(self) -> str | None:
        """The generic arm (``robot`` or ``urdf``), or ``None`` for the thesis arm."""
        return self.robot if self.robot is not None else self.urdf

    @property
    def joints(self) -> int | None:
        """Number of joints n of the generic arm, or ``None`` for the thesis arm (3 joints)."""
        return None if self.source is None else _loaded(self.source).nv

    def nominal(self) -> Arm:
        """Return the generic arm as loaded, a fresh copy (the controller's model of every row).

        Raises
        ------
        SweepSpecError
            For a spec of the thesis arm (its rollouts build :class:`ScaraParameters` plants).
        """
        if self.source is None:
            raise SweepSpecError("this spec is of the thesis arm: it names no robot or urdf")
        return with_mass_scale(_loaded(self.source), 1.0)

    def _scenario_checked(self, name: str) -> None:
        if self.source is None:
            try:
                make_scenario(name)
            except ParameterError as e:
                raise SweepSpecError(f"sweep scenario: {e}") from e
            return
        if name not in ARM_MOTIONS:
            raise SweepSpecError(
                f"sweep scenario: unknown motion {name!r} of an arm; choose {', '.join(ARM_MOTIONS)}"
            )
        if name != "circle":  # the circle is built per chunk: its IK runs over the whole duration
            try:
                arm_motion(_loaded(self.source), name, *self.motion)
            except ParameterError as e:
                raise SweepSpecError(f"sweep scenario {name!r}: {e}") from e

    @property
    def motion(self) -> tuple[float, float]:
        """A generic arm's motion amplitude [rad or m] and frequency [rad/s] (the defaults if unset)."""
        return (
            ARM_AMPLITUDE if self.amplitude is None else self.amplitude,
            ARM_FREQUENCY if self.frequency is None else self.frequency,
        )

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
            "sweep": {k: getattr(self, k) for k in _SWEEP_KEYS}
            | {k: getattr(self, k) for k in (*_ARM_KEYS, *_MOTION_KEYS) if getattr(self, k) is not None},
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
        """SHA-256 of the canonical form: equal hashes mean the same rows, chunks and settings.

        A ``urdf`` path is left out: the store identifies that arm by its URDF text
        (:func:`~scara_pin.sweep.store.robot_identity`), so a store moved with its spec and URDF
        still resumes.
        """
        canonical = self.to_dict()
        if self.urdf is not None:
            canonical["sweep"]["urdf"] = _URDF_BY_TEXT
        text = json.dumps(canonical, sort_keys=True, separators=(",", ":"), allow_nan=False)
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
        bad = set(tables["sweep"]) - set(_SWEEP_KEYS) - set(_ARM_KEYS) - set(_MOTION_KEYS)
        if bad:
            valid = ", ".join((*_SWEEP_KEYS, *_ARM_KEYS, *_MOTION_KEYS))
            raise SweepSpecError(f"unknown [sweep] key(s) {sorted(bad)}; valid: {valid}")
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


def _given_arm(d: dict[str, Any], robot: str | None, urdf: str | None) -> None:
    """Put the arm given outside the file (``--robot`` / ``--urdf``) into its ``[sweep]``."""
    if robot is not None and urdf is not None:
        raise SweepSpecError("give a robot name or a URDF path, not both (--robot NAME or --urdf PATH)")
    if robot is None and urdf is None:
        return
    key, value = ("robot", robot) if robot is not None else ("urdf", urdf)
    sweep = d.setdefault("sweep", {})
    if not isinstance(sweep, dict):
        return  # from_dict refuses it
    named = {k: sweep[k] for k in _ARM_KEYS if k in sweep}
    if named and named != {key: value}:
        ((k, v),) = named.items()
        raise SweepSpecError(
            f"the spec names {k} = {v!r} but --{key} {value} was given: drop the option or the spec's {k}"
        )
    sweep[key] = value


def load_spec(
    path: str | PathLike[str], *, robot: str | None = None, urdf: str | PathLike[str] | None = None
) -> SweepSpec:
    """Read a sweep spec from a TOML file (layout: :meth:`SweepSpec.from_dict`).

    A relative ``urdf`` path in ``[sweep]`` is read relative to the spec file's folder.
    ``robot`` or ``urdf`` (relative to the working directory; ``scara-pin sweep --robot`` /
    ``--urdf``) names the arm of a spec that names none, or must agree with the one it names.

    Raises
    ------
    SweepSpecError
        Missing file, a directory, a binary (not UTF-8) file, invalid or too deeply nested TOML,
        or an invalid spec (the message names the key); both ``robot`` and ``urdf``, or an arm
        other than the spec's.
    LimitExceededError
        If the file exceeds ``spec_bytes``, or the spec ``sweep_rows``, ``sample_size``,
        ``chunk_rows`` or ``steps`` (:mod:`scara_pin.core.limits`).
    """
    if not isinstance(path, (str, PathLike)):
        raise SweepSpecError(f"a sweep spec path must be a str or path-like, got {type(path).__name__}")
    p = Path(path)
    if "\x00" in str(p):
        raise SweepSpecError(f"the sweep spec path {str(p)!r} holds a NUL byte; give a .toml file")
    try:
        if p.is_dir():
            raise SweepSpecError(f"the sweep spec '{p}' is a directory; give a .toml file")
        if p.exists() and not p.is_file():  # a pipe would block, a device never end
            raise SweepSpecError(f"the sweep spec '{p}' is not a regular file; give a .toml file")
        limit = get_limit("spec_bytes")
        check_limit("spec_bytes", p.stat().st_size, f"the sweep spec '{p}'")
        with p.open("rb") as f:
            data = f.read(limit + 1)  # bounded even if the file grows meanwhile
        check_limit("spec_bytes", len(data), f"the sweep spec '{p}'")
        text = data.decode("utf-8")
    except OSError as e:
        raise SweepSpecError(f"cannot read the sweep spec '{p}': {e.strerror or e}") from e
    except UnicodeDecodeError as e:
        raise SweepSpecError(
            f"the sweep spec '{p}' is not UTF-8 text ({e.reason} at byte {e.start}); a spec is a "
            "TOML file (see examples/payload_sweep.toml)"
        ) from e
    try:
        d = _toml(text, f"'{p}'")
        sweep = d.get("sweep")
        if isinstance(sweep, dict) and isinstance(sweep.get("urdf"), str) and sweep["urdf"]:
            sweep["urdf"] = str((p.parent / sweep["urdf"]).resolve())  # relative to the spec file
        _given_arm(d, robot, None if urdf is None else str(Path(urdf).resolve()))
        return SweepSpec.from_dict(d)
    except SweepSpecError as e:
        raise SweepSpecError(f"'{p}': {e}") from e
