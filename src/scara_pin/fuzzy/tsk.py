"""Vectorised Takagi-Sugeno-Kang (TSK) fuzzy inference for numpy, and the thesis controller.

The thesis controller (§3.3.6.2, Table 3.1, App. B) is a two-input, one-output TSK system:
the position error ``e`` and its change ``de``, already scaled into the universe [-90, 90]
by the controller gains (kept elsewhere), five terms per input, 25 rules, AND = min and
weighted-average defuzzification (§3.3.3.3, §3.3.4).

Semantics of :meth:`TSKFis.evaluate`, identical to fuzzylite with ``lock-range: true``:

1. each input is clipped to its universe ("locked range"): shoulders saturate, Gaussian
   families never fire all-zero, and the output is constant outside the universe;
2. rule ``(i, j)`` fires with ``w_ij = c_ij AND(mu_i(x1), mu_j(x2))``, AND = min or product,
   ``c_ij`` the rule weight (1 unless given; 0 drops the rule);
3. ``u = sum(w_ij z_ij) / sum(w_ij)`` (weighted average, ``wtaver``) or ``sum(w_ij z_ij)``
   (weighted sum, ``wtsum``), ``z_ij`` the consequent of output term ``rules[i, j]``:
   a constant (zero order) or ``p x1 + q x2 + r`` in clipped universe units (first order).

Construction checks that every point of each universe has a membership >= 1e-6, and, when
some rule weights are 0 under ``wtaver``, that the weighted firing stays positive on a grid of
the input plane, so ``u`` is finite everywhere.

Two evaluation paths agree to rounding (tested to 1e-12 of the output's size). The *general*
path works for any terms, weights and defuzzifier, with ``(n1 * n2, N)`` firing arrays. The
*fast* path is used automatically when both inputs are Ruspini partitions of triangles and
shoulders with breakpoints at the term peaks, all rule weights 1 and ``wtaver`` (the thesis
case): it finds each point's knot cell and evaluates only the 2 x 2 rules that can fire, from
precomputed corner tables. Batches larger than ``_BLOCK`` points are processed block by block
(a loop over blocks, not samples) so that the temporaries stay in cache. Inputs of at most
``_POINTWISE`` points (one robot's three joints in a 1 kHz loop) take the same fast-path
arithmetic in Python floats: numpy's per-call cost (~0.4 µs per ufunc) would otherwise dominate
(measured: 4.1 µs instead of 23 µs a call for three points, on a shared 2-core machine).

:func:`to_fll` and :func:`to_fis` (also :meth:`TSKFis.to_fll`, :meth:`TSKFis.to_fis`) write a system
as fuzzylite (FLL) or MATLAB (.fis) text: numbers with ``repr`` (full precision), shoulders as
infinities; fuzzylite evaluates the FLL exactly like :meth:`TSKFis.evaluate` (checked against
pyfuzzylite in the tests).
"""

from __future__ import annotations

import bisect
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal, cast, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.exceptions import ParameterError, StateError
from ..core.limits import check_limit
from .fuzzy_sets import (
    Bell,
    FuzzyInput,
    Gaussian,
    Gaussian2,
    MembershipFunction,
    Trapezoid,
    Triangle,
    TSKOutput,
    _readonly,
    _require_finite,
)

__all__ = [
    "THESIS_OUTPUT_CONSTANTS",
    "THESIS_TERM_NAMES",
    "THESIS_UNIVERSE",
    "AndMethod",
    "Bell",
    "Defuzzifier",
    "EvalPath",
    "FuzzyInput",
    "Gaussian",
    "Gaussian2",
    "MembershipFunction",
    "TSKFis",
    "TSKOutput",
    "Trapezoid",
    "Triangle",
    "thesis_fis",
    "to_fis",
    "to_fll",
]

FloatArray = NDArray[np.float64]
AndMethod = Literal["min", "product"]
"""AND of a rule's two antecedent memberships: ``"min"`` (the thesis) or ``"product"``."""
Defuzzifier = Literal["wtaver", "wtsum"]
"""How rule outputs combine: ``"wtaver"`` (weighted average, the thesis) or ``"wtsum"`` (weighted sum)."""
EvalPath = Literal["auto", "fast", "general"]
"""Inference path of :meth:`TSKFis.evaluate`: ``"auto"`` (fast when available), ``"fast"``, ``"general"``."""
_Kernel = Callable[[FloatArray, FloatArray, tuple[int, ...]], FloatArray]

_POINTWISE = 4  # up to this many points, Python floats beat numpy's per-call cost (measured)
_BLOCK = 16384  # points per block: the measured optimum (13-18 ns a point, against 17-24 at 4096)
_EVEN_RTOL = 1e-14  # knots this close to an even grid use the affine cell lookup
_FIRING_GRID = 401  # points per input of the total-firing check when rule weights hold zeros
_FIRING_FLOOR = 1e-12  # required total weighted firing on that grid (wtaver)
_FLOAT_MAX = float(np.finfo(np.float64).max)

THESIS_UNIVERSE: tuple[float, float] = (-90.0, 90.0)
"""Universe of both inputs (§3.3.6.2(a): "scaled to some numbers in the interval [-90 90]")."""

THESIS_TERM_NAMES: tuple[str, ...] = ("NL", "NS", "ZE", "PS", "PL")
"""Term labels of the inputs and the output (§3.3.6.2(a) prints PS as "PL", a typo)."""

THESIS_OUTPUT_CONSTANTS: tuple[float, ...] = (-0.0862, -0.0431, 0.0, 0.0431, 0.0862)
"""Zero-order consequents of NL, NS, ZE, PS, PL.

Only PS = 0.0431 is printed (§3.3.6.2(b): "If (Error is PS) and (D-Error is ZE) then
(Position = 0.0431)"). The others are a documented assumption, symmetric and evenly spaced:
NS = -PS, ZE = 0, PL = -NL = 2 PS (Fig. 3.15 is not reproduced in the source).
"""


@dataclass(frozen=True)
class _FastTables:
    """Precomputed data of the 2 x 2 fast path."""

    p1: float  # first knot of input 1
    p2: float  # first knot of input 2
    h: float | FloatArray | None  # knot spacing, (2, 1) if it differs; None: uneven knots
    smax: float | FloatArray  # n_k - 1, the largest cell coordinate
    knots: tuple[FloatArray, FloatArray]  # knots - p0, for np.interp when uneven
    ranks: tuple[FloatArray, FloatArray]  # 0, 1, ..., n_k - 1
    stride: FloatArray  # (n2, 1): flat cell index i * n2 + j
    r: FloatArray  # (4, n1 n2): r at the corners (i, j), (i, j+1), (i+1, j), (i+1, j+1)
    pq: tuple[FloatArray, FloatArray] | None  # p and q likewise; None for zero order
    cells: tuple[tuple[float, ...], ...]  # per flat cell: the 4 r (and 4 p, 4 q) as Python floats
    knot_lists: tuple[tuple[float, ...], tuple[float, ...]]  # knots - p0, for the point path
    steps: tuple[float | None, float | None]  # even knot spacings for the point path, None if uneven


def _pair(v1: float, v2: float) -> float | FloatArray:
    """Return a float when both inputs share the value (faster ufunc calls), else a (2, 1) array."""
    return v1 if v1 == v2 else np.array([[v1], [v2]])


@dataclass(frozen=True, eq=False)
class TSKFis:
    """A two-input, one-output TSK fuzzy inference system (thesis §3.3, Table 3.1).

    Parameters
    ----------
    inputs
        ``(input 1, input 2)``; the thesis uses (error, change of error).
    output
        The output terms and their consequents.
    rules
        Integer ``(n1, n2)`` table: ``rules[i, j]`` is the output term of "if x1 is term i and
        x2 is term j" (Table 3.1: rows = error, columns = d-error). Stored read-only.
    and_method
        ``"min"`` (the thesis) or ``"product"``.
    name
        Engine name used by the exports.
    rule_weights
        Optional ``(n1, n2)`` weights in [0, 1] multiplying each rule's firing (MATLAB rule
        weight, fuzzylite ``with``); default all 1. Stored read-only.
    defuzzifier
        ``"wtaver"`` (weighted average, the thesis) or ``"wtsum"`` (weighted sum).
    """

    inputs: tuple[FuzzyInput, FuzzyInput]
    output: TSKOutput
    rules: NDArray[np.intp]
    and_method: AndMethod = "min"
    name: str = "tsk"
    rule_weights: FloatArray | None = None
    defuzzifier: Defuzzifier = "wtaver"
    _and: np.ufunc = field(init=False, repr=False)
    _rule_coef: FloatArray = field(init=False, repr=False)  # (3, n1 n2): p, q, r per rule
    _fast: _FastTables | None = field(init=False, repr=False)
    _point: Callable[[float, float], float] | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if len(self.inputs) != 2 or not all(isinstance(v, FuzzyInput) for v in self.inputs):
            raise ParameterError(f"inputs must be a pair of FuzzyInput, got {self.inputs!r}")
        if self.and_method not in ("min", "product"):
            raise ParameterError(f"and_method must be 'min' or 'product', got {self.and_method!r}")
        (n1, n2), n_out = (len(v.terms) for v in self.inputs), len(self.output.term_names)
        try:
            r = np.asarray(self.rules)
        except ValueError as exc:
            raise ParameterError(f"rules must be a rectangular integer table: {exc}") from exc
        if r.dtype.kind not in "iu" or r.shape != (n1, n2) or r.min() < 0 or r.max() >= n_out:
            raise ParameterError(
                f"rules must be an integer ({n1}, {n2}) table (input-1 terms x input-2 terms) "
                f"of output term indices 0..{n_out - 1}, got dtype {r.dtype}, shape {r.shape}"
            )
        if self.defuzzifier not in ("wtaver", "wtsum"):
            raise ParameterError(f"defuzzifier must be 'wtaver' or 'wtsum', got {self.defuzzifier!r}")
        rules = _readonly(r.astype(np.intp))
        coef = _readonly(np.ascontiguousarray(self.output.coefficients()[rules.reshape(-1)].T))
        self._check_output_sums(coef)
        weights = np.ones((n1, n2)) if self.rule_weights is None else np.array(self.rule_weights, dtype=float)
        if weights.shape != (n1, n2) or not np.all((weights >= 0.0) & (weights <= 1.0)):
            raise ParameterError(
                f"rule_weights must be a ({n1}, {n2}) table of numbers in [0, 1], got shape {weights.shape}"
            )
        for attr, value in (
            ("inputs", tuple(self.inputs)),
            ("rules", rules),
            ("_rule_coef", coef),
            ("rule_weights", _readonly(weights)),
        ):
            object.__setattr__(self, attr, value)
        object.__setattr__(self, "_and", np.minimum if self.and_method == "min" else np.multiply)
        fast = self._fast_tables()
        object.__setattr__(self, "_fast", fast)
        universes = tuple(v.universe for v in self.inputs)
        point = None if fast is None else _point_function(fast, self.and_method == "min", universes)
        object.__setattr__(self, "_point", point)
        if self.defuzzifier == "wtaver" and not np.all(weights > 0.0):
            grids = [np.linspace(*v.universe, _FIRING_GRID) for v in self.inputs]
            x = np.array([g.ravel() for g in np.meshgrid(*grids, indexing="ij")])
            total = self._weights(x).sum(axis=0)
            if total.min() < _FIRING_FLOOR:
                k = int(total.argmin())
                raise ParameterError(
                    f"no rule with a positive weight fires at ({x[0, k]!r}, {x[1, k]!r}); the weighted "
                    "average would be 0/0 there: give those rules a weight > 0 or add rules"
                )

    def _check_output_sums(self, coef: FloatArray) -> None:
        """Refuse consequents whose weighted sums over the rules can overflow float64.

        Every sum the evaluation forms (``sum(w_r z_r)``, ``sum(w_r p_r) x1``, ...) is at most
        ``n_rules (max|p| X1 + max|q| X2 + max|r|)``, X_i the largest ``|x_i|`` of universe i
        (inputs are clipped to it) and ``w_r <= 1``.
        """
        scale = np.array([max(abs(lo), abs(hi)) for lo, hi in (v.universe for v in self.inputs)] + [1.0])
        n = coef.shape[1]
        with np.errstate(over="ignore"):
            per_rule = float(np.abs(coef).max(axis=1) @ scale)
        if not per_rule <= _FLOAT_MAX / n:
            raise ParameterError(
                f"output {self.output.name!r}: consequents up to {per_rule:.3g} (max|p| |x1| + max|q| |x2| "
                f"+ max|r| over the input universes), summed over the {n} rules, overflow float64 "
                f"(1.8e308): keep that below {_FLOAT_MAX / n:.3g}"
            )

    def _fast_tables(self) -> _FastTables | None:
        if self.defuzzifier != "wtaver" or not np.all(cast(FloatArray, self.rule_weights) == 1.0):
            return None
        k1, k2 = (v._ruspini_knots() for v in self.inputs)
        if k1 is None or k2 is None:
            return None
        (n1, n2), steps = (len(k1), len(k2)), [(k[-1] - k[0]) / (len(k) - 1) for k in (k1, k2)]
        even = all(
            np.abs(k - k[0] - h * np.arange(len(k))).max() <= _EVEN_RTOL * h
            for k, h in zip((k1, k2), steps, strict=True)
        )
        # Zero padding: at the last knot (cell n - 1, t = 0) the corner i + 1 has weight 0.
        z = np.zeros((3, n1 + 1, n2 + 1))
        z[:, :n1, :n2] = self.output.coefficients()[self.rules].transpose(2, 0, 1)
        corner = np.stack([z[:, :-1, :-1], z[:, :-1, 1:], z[:, 1:, :-1], z[:, 1:, 1:]], axis=1)
        p, q, r = _readonly(np.ascontiguousarray(corner.reshape(3, 4, n1 * n2)))
        return _FastTables(
            p1=float(k1[0]),
            p2=float(k2[0]),
            h=_pair(*steps) if even else None,
            smax=_pair(n1 - 1.0, n2 - 1.0),
            knots=(_readonly(k1 - k1[0]), _readonly(k2 - k2[0])),
            ranks=(_readonly(np.arange(n1, dtype=np.float64)), _readonly(np.arange(n2, dtype=np.float64))),
            stride=_readonly(np.array([n2, 1.0])),
            r=r,
            pq=None if self.output.order == 0 else (p, q),
            cells=tuple(tuple(float(x) for x in col) for col in np.concatenate((r, p, q)).T),
            knot_lists=(tuple(map(float, k1 - k1[0])), tuple(map(float, k2 - k2[0]))),
            steps=(float(steps[0]), float(steps[1])) if even else (None, None),
        )

    @property
    def has_fast_path(self) -> bool:
        """True for Ruspini triangle/shoulder inputs, unit weights and ``wtaver`` (module doc)."""
        return self._fast is not None

    @overload
    def evaluate(self, x1: float, x2: float, *, path: EvalPath = "auto") -> np.float64: ...
    @overload
    def evaluate(self, x1: ArrayLike, x2: ArrayLike, *, path: EvalPath = "auto") -> FloatArray: ...
    def evaluate(self, x1: ArrayLike, x2: ArrayLike, *, path: EvalPath = "auto") -> np.float64 | FloatArray:
        """Crisp output ``u(x1, x2)``, inputs in universe units (thesis §3.3.3.3, §3.3.4).

        Parameters
        ----------
        x1, x2
            Inputs of broadcast-compatible shapes, e.g. ``(B, 3)`` for B robots x 3 joints.
        path
            ``"auto"`` (the fast path when available), ``"fast"`` or ``"general"``.

        Returns
        -------
        numpy.ndarray or numpy.float64
            An array of the broadcast shape; the 0-d shape (two floats) gives ``np.float64``.

        Raises
        ------
        StateError
            Non-finite or non-numeric inputs, or shapes that do not broadcast.
        ParameterError
            ``path="fast"`` without a fast path, or an unknown ``path``.
        """
        if (  # one robot in a control loop: two float64 vectors of a few points
            path == "auto"
            and self._point is not None
            and type(x1) is np.ndarray
            and type(x2) is np.ndarray
            and x1.ndim == 1
            and x1.shape == x2.shape
            and x1.shape[0] <= _POINTWISE
            and x1.dtype == x2.dtype == np.float64
        ):
            vector: FloatArray = np.array(list(map(self._point, x1.tolist(), x2.tolist())))
            return vector
        a1, a2, shape = _as_inputs(x1, x2)
        point = self._point
        if path == "auto" and point is not None and a1.shape == a2.shape and a1.size <= _POINTWISE:
            if not shape:
                scalar: np.float64 = np.float64(point(float(a1), float(a2)))
                return scalar
            points: FloatArray = np.array(list(map(point, a1.ravel().tolist(), a2.ravel().tolist())))
            shaped: FloatArray = points.reshape(shape)
            return shaped
        if path == "general" or (path == "auto" and self._fast is None):
            kernel: _Kernel = self._general_kernel
        elif path in ("auto", "fast") and self._fast is not None:
            kernel = self._fast_kernel
        else:
            raise ParameterError(f"path {path!r} is unavailable (has_fast_path={self.has_fast_path})")
        n = math.prod(shape)
        if n <= _BLOCK:
            u = kernel(a1, a2, shape)
        else:
            b1, b2 = (np.broadcast_to(a, shape).reshape(-1) for a in (a1, a2))
            u = np.empty(n)
            for start in range(0, n, _BLOCK):
                part = slice(start, start + _BLOCK)
                u[part] = kernel(b1[part], b2[part], b1[part].shape)
        return u[0] if not shape else u.reshape(shape)

    @property
    def point(self) -> Callable[[float, float], float] | None:
        """The fast path for one point, ``u = point(x1, x2)`` in Python floats, or ``None``.

        For control loops of one robot, where numpy's per-call cost dominates: the arithmetic
        of :meth:`evaluate`'s fast path without numpy. ``None`` without a fast path
        (:attr:`has_fast_path`). Non-finite inputs raise :class:`StateError`.
        """
        return self._point

    def _locked(self, a1: FloatArray, a2: FloatArray, shape: tuple[int, ...]) -> FloatArray:
        """Broadcast the inputs to ``(2, n)`` and clip them to the universes (lock-range)."""
        x = np.empty((2, math.prod(shape)))
        for row, a, v in zip(x, (a1, a2), self.inputs, strict=True):
            _require_finite(a, f"input {v.name!r}")
            np.maximum(a, v.universe[0], out=row.reshape(shape))
            np.minimum(row, v.universe[1], out=row)
        return x

    def _weights(self, x: FloatArray) -> FloatArray:
        """Unnormalised firing strengths ``(n1 n2, n)`` at the locked inputs ``x`` (2, n)."""
        m1, m2 = self.inputs[0]._rows(x[0]), self.inputs[1]._rows(x[1])
        w: FloatArray = self._and(m1[:, None, :], m2[None, :, :])
        w *= cast(FloatArray, self.rule_weights)[:, :, None]
        return w.reshape(-1, x.shape[1])

    def _general_kernel(self, a1: FloatArray, a2: FloatArray, shape: tuple[int, ...]) -> FloatArray:
        x = self._locked(a1, a2, shape)
        w = self._weights(x)
        if self.output.order == 0:
            num = self._rule_coef[2] @ w
        else:
            p, q, r = self._rule_coef @ w  # sum_r w_r z_r = (sum w p) x1 + (sum w q) x2 + ...
            num = p * x[0] + q * x[1] + r
        u: FloatArray = num if self.defuzzifier == "wtsum" else num / w.sum(axis=0)
        return u

    def _fast_kernel(self, a1: FloatArray, a2: FloatArray, shape: tuple[int, ...]) -> FloatArray:
        # Few numpy calls (each costs ~0.5 us on small inputs), sample axis last, in place.
        f = cast(_FastTables, self._fast)
        n = math.prod(shape)
        mu = np.empty((2, 2, n))  # mu[1, k] = t_k, the position in the knot cell; mu[0] = 1 - t
        s = mu[1]
        o = s if len(shape) == 1 else s.reshape(2, *shape)  # the inputs broadcast into s
        np.subtract(a1, f.p1, out=o[0, ...])
        np.subtract(a2, f.p2, out=o[1, ...])
        # No BLAS call here or below (np.vdot, np.dot): OpenBLAS runs a dot product of more than
        # 10 000 values on its own threads, which then spin for a while on the core that
        # Pinocchio's OpenMP threads need next (measured: Panda B = 1000, 3.1 ms a step against
        # 1.8 ms without them). NaN and ±inf show in the extremes; huge finite inputs are clipped.
        top, bottom = np.maximum.reduce(s, None, initial=0.0), np.minimum.reduce(s, None, initial=0.0)
        if not (math.isfinite(top) and math.isfinite(bottom)):
            x = self._locked(a1, a2, shape)  # raises StateError unless the inputs are finite
            return self._fast_kernel(x[0], x[1], (n,))
        if f.h is None:
            s[0] = np.interp(s[0], f.knots[0], f.ranks[0])  # clips to [0, n1 - 1]
            s[1] = np.interp(s[1], f.knots[1], f.ranks[1])
        else:
            s /= f.h
            np.maximum(s, 0.0, out=s)
            np.minimum(s, f.smax, out=s)
        cell = np.floor(s)  # np.modf would be one call, but is 6x slower on large blocks
        s -= cell
        flat = cell[0] * f.stride[0]  # i n2 + j: whole numbers, exact
        flat += cell[1]
        c = flat.astype(np.intp)
        np.subtract(1.0, s, out=mu[0])
        w: FloatArray = self._and(mu[:, 0, None], mu[None, :, 1]).reshape(4, n)  # corners
        z = f.r.take(c, axis=1)  # the method is 2x faster than np.take on small inputs
        if f.pq is not None:
            x = self._locked(a1, a2, shape)
            z += f.pq[0].take(c, axis=1) * x[0]
            z += f.pq[1].take(c, axis=1) * x[1]
        z *= w
        u: FloatArray = np.add.reduce(z)
        u /= np.add.reduce(w)
        return u

    def rule_firing(self, x1: ArrayLike, x2: ArrayLike) -> FloatArray:
        """Normalised firing strengths ``(..., n1, n2)``, summing to 1 over the last two axes.

        With ``wtaver``, ``evaluate`` equals ``sum(rule_firing * z)`` with ``z`` the rule
        consequents (MATLAB ruleview; thesis Fig. 3.16). Rule weights are included.
        """
        a1, a2, shape = _as_inputs(x1, x2)
        check_limit("fis_points", math.prod(shape) * self.rules.size, f"rule firings of {shape} points")
        w = self._weights(self._locked(a1, a2, shape))
        w /= w.sum(axis=0)
        return np.moveaxis(w, 0, -1).reshape(*shape, *self.rules.shape)

    def control_surface(self, n: int = 61) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Grids ``(X1, X2, U)`` of shape ``(n, n)`` over the universes (MATLAB gensurf).

        ``indexing="ij"``: ``X1`` varies along the rows, like the rule table.
        """
        if not (isinstance(n, int) and n >= 2):
            raise ParameterError(f"control_surface needs an integer n >= 2, got {n!r}")
        check_limit("fis_points", n * n, f"a control surface of {n} × {n} points")
        X1, X2 = np.meshgrid(*(np.linspace(*v.universe, n) for v in self.inputs), indexing="ij")
        return X1, X2, self.evaluate(X1, X2)

    def to_fll(self) -> str:
        """FuzzyLite Language text that fuzzylite evaluates exactly like :meth:`evaluate`.

        See :func:`to_fll`.
        """
        return to_fll(self)

    def to_fis(self) -> str:
        """MATLAB Fuzzy Logic Toolbox ``.fis`` text; see :func:`to_fis`."""
        return to_fis(self)


def _point_function(
    f: _FastTables, and_min: bool, universes: tuple[tuple[float, float], ...]
) -> Callable[[float, float], float]:
    """Return the fast path for one point in Python floats (same arithmetic as ``_fast_kernel``).

    Every constant is bound in the closure, so one call costs a few hundred nanoseconds.
    """
    h1, h2 = f.steps
    k1, k2 = f.knot_lists
    p1, p2, cells, stride = f.p1, f.p2, f.cells, len(k2)
    n1, n2 = len(k1) - 1.0, len(k2) - 1.0
    even = h1 is not None and h2 is not None
    first_order = f.pq is not None
    (l1, hi1), (l2, hi2) = universes
    isfinite = math.isfinite

    def point(x1: float, x2: float) -> float:
        if not (isfinite(x1) and isfinite(x2)):
            raise StateError(
                f"inputs must be finite, got ({x1!r}, {x2!r}); fuzzy inference needs finite inputs"
            )
        if even:  # the cell coordinate is affine
            s1, s2 = (x1 - p1) / h1, (x2 - p2) / h2  # type: ignore[operator]
            s1 = 0.0 if s1 < 0.0 else (n1 if s1 > n1 else s1)
            s2 = 0.0 if s2 < 0.0 else (n2 if s2 > n2 else s2)
            i, j = int(s1), int(s2)  # floor, as s >= 0
            t1, t2 = s1 - i, s2 - j
        else:
            t1, i = _cell(x1 - p1, k1)
            t2, j = _cell(x2 - p2, k2)
        u1, u2 = 1.0 - t1, 1.0 - t2
        if and_min:
            w0 = u1 if u1 < u2 else u2
            w1 = u1 if u1 < t2 else t2
            w2 = t1 if t1 < u2 else u2
            w3 = t1 if t1 < t2 else t2
        else:
            w0, w1, w2, w3 = u1 * u2, u1 * t2, t1 * u2, t1 * t2
        z = cells[i * stride + j]
        if first_order:
            y1 = l1 if x1 < l1 else (hi1 if x1 > hi1 else x1)
            y2 = l2 if x2 < l2 else (hi2 if x2 > hi2 else x2)
            num = (
                (z[0] + z[4] * y1 + z[8] * y2) * w0
                + (z[1] + z[5] * y1 + z[9] * y2) * w1
                + (z[2] + z[6] * y1 + z[10] * y2) * w2
                + (z[3] + z[7] * y1 + z[11] * y2) * w3
            )
        else:
            num = z[0] * w0 + z[1] * w1 + z[2] * w2 + z[3] * w3
        return num / (w0 + w1 + w2 + w3)

    return point


def _cell(s: float, knots: tuple[float, ...]) -> tuple[float, int]:
    """Fraction and index of the cell of ``s`` among uneven knots (relative to the first)."""
    n = len(knots) - 1
    if s <= 0.0:
        s = 0.0
    elif s >= knots[-1]:
        s = float(n)
    else:  # the rank of s among the knots, as np.interp computes it
        j = bisect.bisect_right(knots, s) - 1
        s = (s - knots[j]) / (knots[j + 1] - knots[j]) + j
    cell = math.floor(s)
    return s - cell, cell


def _as_inputs(x1: ArrayLike, x2: ArrayLike) -> tuple[FloatArray, FloatArray, tuple[int, ...]]:
    try:
        a1 = np.asarray(x1, dtype=np.float64)
        a2 = np.asarray(x2, dtype=np.float64)
        shape = a1.shape if a1.shape == a2.shape else np.broadcast_shapes(a1.shape, a2.shape)
    except (TypeError, ValueError) as exc:
        raise StateError(f"x1, x2 must be real arrays of broadcastable shapes: {exc}") from exc
    check_limit("fis_points", math.prod(shape), f"a fuzzy evaluation of inputs {a1.shape} and {a2.shape}")
    return a1, a2, shape


def thesis_fis(and_method: AndMethod = "min") -> TSKFis:
    """Return the thesis controller: Table 3.1 / App. B.2 rules, 5 terms per input, AND = min.

    Built once per ``and_method`` and shared (a :class:`TSKFis` is immutable).

    Both inputs (error, d-error) live on [-90, 90] (§3.3.6.2(a)) with evenly spaced terms
    (Fig. 3.13/3.14; App. B.1 is empty in the source, so the shapes are an assumption):
    NL left shoulder (1 at <= -90, 0 at -45), NS (-90, -45, 0), ZE (-45, 0, 45), PS (0, 45, 90),
    PL right shoulder (0 at 45, 1 at >= 90). Output constants: :data:`THESIS_OUTPUT_CONSTANTS`.
    The rule table is ``clip(i + j - 2, 0, 4)``, tested against the printed Table 3.1.
    """
    return _thesis_fis(and_method)


@functools.cache
def _thesis_fis(and_method: AndMethod) -> TSKFis:
    lo, hi = THESIS_UNIVERSE
    h = (hi - lo) / 4
    terms: tuple[MembershipFunction, ...] = (
        Trapezoid.left_shoulder(lo, lo + h),
        *(Triangle(lo + k * h, lo + (k + 1) * h, lo + (k + 2) * h) for k in range(3)),
        Trapezoid.right_shoulder(hi - h, hi),
    )
    k = np.arange(5)
    return TSKFis(
        inputs=(
            FuzzyInput("error", THESIS_UNIVERSE, terms, THESIS_TERM_NAMES),
            FuzzyInput("d_error", THESIS_UNIVERSE, terms, THESIS_TERM_NAMES),
        ),
        output=TSKOutput("position", THESIS_TERM_NAMES, np.array(THESIS_OUTPUT_CONSTANTS)),
        rules=np.clip(k[:, None] + k[None, :] - 2, 0, 4),
        and_method=and_method,
        name="thesis_tsk",
    )


def _output_range(fis: TSKFis) -> tuple[float, float]:
    """Range of the consequents over the corners of the input universes."""
    corners = np.array(np.meshgrid(*(v.universe for v in fis.inputs))).reshape(2, 4)
    z = fis.output.coefficients() @ np.vstack((corners, np.ones(4)))
    return float(z.min()), float(z.max())


def to_fll(fis: TSKFis) -> str:
    """FuzzyLite Language text that fuzzylite evaluates exactly like :meth:`TSKFis.evaluate`.

    Inputs lock their range; conjunction Minimum or AlgebraicProduct; no implication, no
    aggregation (every rule adds ``w_r z_r``); ``WeightedAverage TakagiSugeno`` (or
    ``WeightedSum`` for ``wtsum``); rule weights other than 1 as ``with w``.
    Numbers use ``repr`` (full precision, ``inf``/``-inf`` for shoulders).
    """
    lines = [f"Engine: {fis.name}"]
    for v in fis.inputs:
        lo, hi = v.universe
        lines += [f"InputVariable: {v.name}", "  enabled: true", f"  range: {_fll(lo, hi)}"]
        lines.append("  lock-range: true")
        for term_name, t in zip(v.term_names, v.terms, strict=True):
            kind, params = _term_params(t)
            lines.append(f"  term: {term_name} {kind} {_fll(*params)}")
    lo, hi = _output_range(fis)
    lines.append(
        f"OutputVariable: {fis.output.name}\n  enabled: true\n  range: {_fll(lo, hi)}\n"
        "  lock-range: false\n  aggregation: none\n"
        f"  defuzzifier: {_FLL_DEFUZZIFIERS[fis.defuzzifier]} TakagiSugeno\n  default: nan\n"
        "  lock-previous: false"
    )
    for term_name, (p, q, r) in zip(fis.output.term_names, fis.output.coefficients(), strict=True):
        term = f"Constant {_fll(r)}" if fis.output.order == 0 else f"Linear {_fll(p, q, r)}"
        lines.append(f"  term: {term_name} {term}")
    conjunction = "Minimum" if fis.and_method == "min" else "AlgebraicProduct"
    lines.append(
        f"RuleBlock: rules\n  enabled: true\n  conjunction: {conjunction}\n"
        "  disjunction: none\n  implication: none\n  activation: General"
    )
    (v1, v2), out = fis.inputs, fis.output
    weights = np.ones(fis.rules.shape) if fis.rule_weights is None else fis.rule_weights
    lines += [
        f"  rule: if {v1.name} is {v1.term_names[i]} and {v2.name} is {v2.term_names[j]} "
        f"then {out.name} is {out.term_names[k]}"
        + ("" if weights[i, j] == 1.0 else f" with {_fll(weights[i, j])}")
        for (i, j), k in np.ndenumerate(fis.rules)
    ]
    return "\n".join(lines) + "\n"


def to_fis(fis: TSKFis) -> str:
    """MATLAB Fuzzy Logic Toolbox ``.fis`` text (``Type='sugeno'``, ``'wtaver'``).

    Numbers use ``repr`` (full precision), shoulders ``-Inf``/``Inf``. MATLAB does not
    lock the input range: clip the inputs to ``Range`` to reproduce :meth:`TSKFis.evaluate`.
    """
    and_or = ("min", "max") if fis.and_method == "min" else ("prod", "probor")
    lines = [
        f"[System]\nName='{fis.name}'\nType='sugeno'\nVersion=2.0\nNumInputs=2\n"
        f"NumOutputs=1\nNumRules={fis.rules.size}\nAndMethod='{and_or[0]}'\n"
        f"OrMethod='{and_or[1]}'\nImpMethod='prod'\nAggMethod='sum'\nDefuzzMethod='{fis.defuzzifier}'"
    ]
    for k, v in enumerate(fis.inputs, start=1):
        lines.append(f"\n[Input{k}]\nName='{v.name}'\nRange={_mat(v.universe)}")
        lines.append(f"NumMFs={len(v.terms)}")
        for m, (term_name, t) in enumerate(zip(v.term_names, v.terms, strict=True), start=1):
            kind, params = _matlab_params(t)
            lines.append(f"MF{m}='{term_name}':'{kind}',{_mat(params)}")
    out = fis.output
    lines.append(f"\n[Output1]\nName='{out.name}'\nRange={_mat(_output_range(fis))}")
    lines.append(f"NumMFs={len(out.term_names)}")
    for m, (term_name, pqr) in enumerate(zip(out.term_names, out.coefficients(), strict=True), 1):
        kind, params = ("constant", pqr[2:]) if out.order == 0 else ("linear", pqr)
        lines.append(f"MF{m}='{term_name}':'{kind}',{_mat(tuple(params))}")
    lines.append("\n[Rules]")
    weights = np.ones(fis.rules.shape) if fis.rule_weights is None else fis.rule_weights
    lines += [
        f"{i + 1} {j + 1}, {k + 1} ({'1' if weights[i, j] == 1.0 else _mat_number(weights[i, j])}) : 1"
        for (i, j), k in np.ndenumerate(fis.rules)
    ]
    return "\n".join(lines) + "\n"


_FLL_DEFUZZIFIERS = {"wtaver": "WeightedAverage", "wtsum": "WeightedSum"}


def _term_params(t: MembershipFunction) -> tuple[str, tuple[float, ...]]:
    """Term kind and parameters in fuzzylite's order."""
    if isinstance(t, Gaussian):
        return "Gaussian", (t.mean, t.sigma)
    if isinstance(t, Gaussian2):
        return "GaussianProduct", (t.mean_a, t.sigma_a, t.mean_b, t.sigma_b)
    if isinstance(t, Bell):
        return "Bell", (t.center, t.width, t.slope)
    return ("Triangle", (t.a, t.b, t.c)) if isinstance(t, Triangle) else ("Trapezoid", t.edges)


def _matlab_params(t: MembershipFunction) -> tuple[str, tuple[float, ...]]:
    """MATLAB MF type and parameters (gaussmf [sigma c], gauss2mf [s1 c1 s2 c2], gbellmf [a b c])."""
    if isinstance(t, Gaussian):
        return "gaussmf", (t.sigma, t.mean)
    if isinstance(t, Gaussian2):
        return "gauss2mf", (t.sigma_a, t.mean_a, t.sigma_b, t.mean_b)
    if isinstance(t, Bell):
        return "gbellmf", (t.width, t.slope, t.center)
    return ("trimf", (t.a, t.b, t.c)) if isinstance(t, Triangle) else ("trapmf", t.edges)


def _fll(*values: float) -> str:
    """Format numbers for FLL at full precision (``repr``; shoulders give ``inf``/``-inf``)."""
    return " ".join(repr(float(v)) for v in values)


def _mat(values: tuple[float, ...]) -> str:
    """Format a MATLAB row vector: full-precision numbers, ``Inf``/``-Inf``."""
    return "[" + " ".join(_mat_number(v) for v in values) + "]"


def _mat_number(v: float) -> str:
    """One MATLAB number at full precision, ``Inf``/``-Inf`` for infinities."""
    return repr(float(v)) if math.isfinite(v) else ("Inf" if v > 0 else "-Inf")
