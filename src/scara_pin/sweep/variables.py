"""The variables a sweep may vary, their values, and seeded random samples of them.

Plant of the thesis arm (applied in this order to ``ScaraParameters()``):

- ``m1``, ``m2``, ``m3``: absolute masses in [kg];
- ``mass_error`` (> -1): link masses m1, m2 scaled by 1 + value (:meth:`ScaraParameters.with_mass_error`);
- ``payload`` (>= 0): [kg] added to m3 (:meth:`ScaraParameters.with_payload`);
- ``viscous_scale``, ``coulomb_scale``: factors on the viscous / dry friction of every joint.

Plant of a generic arm (a spec with ``robot`` or ``urdf``; :func:`scara_pin.model.arms.arm_variant`,
in this order, on the arm as loaded): ``mass_error`` scales every link's mass and rotational
inertia by 1 + value; ``payload`` [kg] is a point mass at the arm's last link; ``viscous_scale``
and ``coulomb_scale`` scale the friction of every joint (0 where the URDF gives none). ``m1``,
``m2``, ``m3`` (and ``G1``..``G9``, below) name the thesis arm's joints and are refused.

Gains (G1-G9 of the thesis Fig. 4.3, see :class:`~scara_pin.control.controllers.FuzzyGains`):

- ``gains``: the name of a gain set, ``"default"`` (:meth:`FuzzyGains.from_bandwidth` with its
  defaults, the hand-set gains) or one defined in the spec;
- ``omega`` / ``omega1``..``omega3`` [rad/s], ``zeta`` / ``zeta1``..``zeta3`` [-],
  ``error_range1``..``error_range3`` [rad, rad, m]: the gains from
  :meth:`FuzzyGains.from_bandwidth` (``omega`` and ``zeta`` set all joints; unset ones keep
  its defaults); not combinable with ``gains``. A generic arm of n joints has ``omegaK``,
  ``zetaK``, ``error_rangeK`` for K = 1..n [rad/s, -, rad or m] (default error range 0.04 per
  joint, an assumption);
- ``G1``..``G9``: one gain set directly, overriding the above (thesis arm only).

Other: ``scenario``, one of ``thesis``, ``circle``, ``p2p`` (:func:`scara_pin.sim.trajectory.scenario`);
for a generic arm one of ``sinusoid``, ``p2p``, ``circle`` (:func:`scara_pin.sim.trajectory.arm_motion`).

Random distributions: ``("uniform", lo, hi)``, ``("loguniform", lo, hi)``,
``("normal", mean, std)``, ``("choice", v1, v2, ...)`` (in TOML ``{uniform = [lo, hi]}``, ...),
drawn with ``numpy.random.default_rng(seed)`` in declaration order, once, in the parent process.
A ``payload`` or ``mass_error`` out of its range (a grid value, a distribution's bound, a draw of
a normal distribution) is refused when the spec is built, as ``scara-pin track`` refuses it.
"""

from __future__ import annotations

import difflib
import inspect
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..control.controllers import FuzzyGains
from ..core.exceptions import SweepSpecError, SweepStoreError
from ..core.limits import check_limit

__all__ = [
    "BANDWIDTH_DEFAULTS",
    "BANDWIDTH_VARIABLES",
    "CATEGORICAL_VARIABLES",
    "DIRECT_GAINS",
    "PLANT_VARIABLES",
    "THESIS_ONLY",
    "VARIABLES",
    "Columns",
    "Sample",
    "SweepSpecError",
    "SweepStoreError",
    "Value",
    "bandwidth_variables",
    "check_int",
    "check_name",
    "check_value",
]

Value = float | str
"""A variable's value: a number in SI units, or a name."""
Columns = dict[str, NDArray[Any]]
"""Named equal-length columns."""

PLANT_VARIABLES = ("m1", "m2", "m3", "mass_error", "payload", "viscous_scale", "coulomb_scale")
"""Plant variables, in the order they are applied to ``ScaraParameters()``."""
BANDWIDTH_VARIABLES = (
    *(f"{v}{j}" for v in ("omega", "zeta") for j in ("", "1", "2", "3")),
    *(f"error_range{j}" for j in (1, 2, 3)),
)
"""Arguments of :meth:`FuzzyGains.from_bandwidth` (no suffix: all joints; 1-3: one joint)."""
_PER_JOINT = re.compile(r"(omega|zeta|error_range)([1-9][0-9]*)")
"""A per-joint bandwidth variable of a generic arm, ``omegaK``, ``zetaK``, ``error_rangeK``."""
DIRECT_GAINS: dict[str, tuple[str, int]] = {
    **{f"G{2 * j + 1}": ("error", j) for j in range(3)},
    **{f"G{2 * j + 2}": ("rate", j) for j in range(3)},
    **{f"G{7 + j}": ("output", j) for j in range(3)},
}
"""G1-G9 → (:class:`FuzzyGains` field, joint index), thesis Fig. 4.3."""
CATEGORICAL_VARIABLES = ("gains", "scenario")
"""Variables whose values are names: a gain set, a scenario."""
VARIABLES: tuple[str, ...] = (
    *PLANT_VARIABLES,
    *BANDWIDTH_VARIABLES,
    *sorted(DIRECT_GAINS),
    *CATEGORICAL_VARIABLES,
)
"""Every variable name a spec of the thesis arm may sweep (see the module docstring for units and
meaning); a generic arm of n joints has ``omegaK``, ``zetaK``, ``error_rangeK`` for K = 1..n."""
THESIS_ONLY: tuple[str, ...] = ("m1", "m2", "m3", *sorted(DIRECT_GAINS))
"""Variables that name the thesis arm's masses or gains G1-G9, refused for a generic arm."""


def bandwidth_variables(joints: int | None) -> tuple[str, ...]:
    """Bandwidth variables of an arm of ``joints`` joints (``None``: the thesis arm's, 3)."""
    if joints is None:
        return BANDWIDTH_VARIABLES
    ks = [str(k) for k in range(1, joints + 1)]
    return (
        *(f"{v}{j}" for v in ("omega", "zeta") for j in ("", *ks)),
        *(f"error_range{j}" for j in ks),
    )


_DISTRIBUTIONS = ("uniform", "loguniform", "normal", "choice")
BANDWIDTH_DEFAULTS: dict[str, Any] = {
    k: inspect.signature(FuzzyGains.from_bandwidth).parameters[k].default
    for k in ("omega", "zeta", "error_range")
}
"""Defaults of :meth:`FuzzyGains.from_bandwidth` (the hand-set gains), for unset bandwidth variables."""


_RANGES: dict[str, tuple[float, bool, str]] = {
    "payload": (0.0, False, "a mass [kg] >= 0"),
    "mass_error": (-1.0, True, "> -1 (the masses are scaled by 1 + value)"),
}
"""Variables with a range: (bound, strict, rule), as ``scara-pin track --payload / --mass-error``."""


def _out_of_range(name: str, v: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Return where the values ``v`` of variable ``name`` leave its range (:data:`_RANGES`)."""
    if name not in _RANGES:
        return np.zeros(v.shape, dtype=bool)
    low, strict, _ = _RANGES[name]
    return v <= low if strict else v < low


def check_name(name: object, where: str) -> str:
    """Return ``name`` if it is a variable, else raise :class:`SweepSpecError` (with a suggestion).

    Per-joint bandwidth variables are accepted for any joint number K >= 1 here; the spec checks
    K against its arm's joints.
    """
    if not isinstance(name, str) or not (name in VARIABLES or _PER_JOINT.fullmatch(name)):
        near = difflib.get_close_matches(str(name), VARIABLES, n=1, cutoff=0.5)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise SweepSpecError(f"{where}: unknown variable {name!r}{hint}; valid: {', '.join(VARIABLES)}")
    return name


def check_value(name: str, v: object, where: str) -> Value:
    """Return ``v`` as a value of variable ``name``: a finite float in its range, or a string for names."""
    if name in CATEGORICAL_VARIABLES:
        if not isinstance(v, str):
            raise SweepSpecError(f"{where}: {name} values are names (strings), got {v!r}")
        return v
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SweepSpecError(f"{where}: {name} values must be finite numbers, got {v!r}")
    if _out_of_range(name, np.asarray(float(v))):
        raise SweepSpecError(f"{where}: {name} must be {_RANGES[name][2]}, got {v!r}")
    return float(v)


def check_int(v: object, where: str, minimum: int) -> int:
    """Return ``v`` if it is an integer >= ``minimum``, else raise :class:`SweepSpecError`."""
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        raise SweepSpecError(f"{where} must be an integer >= {minimum}, got {v!r}")
    return v


def _distribution(name: str, d: object) -> tuple[str, tuple[Value, ...]]:
    """Normalise ``("kind", *params)`` or ``{kind: [params]}`` to ``(kind, params)``."""
    where = f"sample.{name}"
    if isinstance(d, Mapping) and len(d) == 1:
        kind, raw = next(iter(d.items()))
        params = tuple(raw) if isinstance(raw, (list, tuple)) else (raw,)
    elif isinstance(d, (list, tuple)) and d:
        kind, params = d[0], tuple(d[1:])
    else:
        raise SweepSpecError(f"{where}: give a distribution like {{uniform = [0.0, 1.0]}}, got {d!r}")
    if kind not in _DISTRIBUTIONS or (name in CATEGORICAL_VARIABLES and kind != "choice"):
        allowed = ("choice",) if name in CATEGORICAL_VARIABLES else _DISTRIBUTIONS
        raise SweepSpecError(f"{where}: distribution {kind!r} is not one of {', '.join(allowed)}")
    values = tuple(check_value(name, p, where) for p in params)
    if kind == "choice":
        if not values:
            raise SweepSpecError(f"{where}: choice needs at least one value")
        return kind, values
    if len(values) != 2:
        raise SweepSpecError(f"{where}: {kind} takes exactly two numbers, got {list(params)}")
    a, b = (float(x) for x in values)
    if (kind == "normal" and b < 0) or (kind != "normal" and not (a < b and (kind == "uniform" or a > 0))):
        rule = "std >= 0" if kind == "normal" else "lo < hi" + (" and lo > 0" if kind == "loguniform" else "")
        raise SweepSpecError(f"{where}: {kind}({a}, {b}) needs {rule}")
    return kind, values


@dataclass(frozen=True, init=False)
class Sample:
    """A seeded random sample of ``n`` rows, each variable drawn independently.

    Parameters
    ----------
    n : int
        Number of samples (>= 1).
    seed : int
        Seed of ``numpy.random.default_rng``.
    distributions : mapping
        Variable name → ``("uniform", lo, hi)``, ``("loguniform", lo, hi)``,
        ``("normal", mean, std)`` or ``("choice", v1, v2, ...)`` (or the TOML form
        ``{"uniform": [lo, hi]}``).
    """

    n: int
    seed: int
    distributions: tuple[tuple[str, str, tuple[Value, ...]], ...]

    def __init__(self, n: int, seed: int = 0, distributions: Mapping[str, object] | None = None) -> None:
        if not distributions:
            raise SweepSpecError("sample: give at least one variable with a distribution")
        norm = tuple((check_name(k, "sample"), *_distribution(k, d)) for k, d in distributions.items())
        object.__setattr__(self, "n", check_int(n, "sample.n", 1))
        check_limit("sample_size", self.n, f"sample.n = {self.n}")
        object.__setattr__(self, "seed", check_int(seed, "sample.seed", 0))
        object.__setattr__(self, "distributions", norm)
        unbounded = [(name, p) for name, kind, p in norm if kind == "normal" and name in _RANGES]
        drawn = self.draw() if unbounded else {}  # the draws of a normal distribution must stay in range
        for name, p in unbounded:
            bad = drawn[name][_out_of_range(name, drawn[name])]
            if bad.size:
                raise SweepSpecError(
                    f"sample.{name}: normal({p[0]}, {p[1]}) draws {len(bad)} of {self.n} values out of "
                    f"range, e.g. {bad[0]:g} ({name} must be {_RANGES[name][2]}); narrow it or use uniform"
                )

    def draw(self) -> Columns:
        """Return the sampled columns, each ``(n,)`` (float64, or str for names)."""
        rng = np.random.default_rng(self.seed)
        out: Columns = {}
        for name, kind, p in self.distributions:
            if kind == "choice":
                out[name] = np.asarray(p)[rng.integers(0, len(p), self.n)]
            elif kind == "normal":
                out[name] = rng.normal(float(p[0]), float(p[1]), self.n)
            elif kind == "uniform":
                out[name] = rng.uniform(float(p[0]), float(p[1]), self.n)
            else:
                out[name] = np.exp(rng.uniform(math.log(float(p[0])), math.log(float(p[1])), self.n))
        return out
