"""Vectorised Takagi-Sugeno-Kang (TSK) fuzzy inference for numpy, and the thesis controller.

The thesis controller (§3.3.6.2, Table 3.1, App. B) is a two-input, one-output TSK system:
the position error ``e`` and its change ``de``, already scaled into the universe [-90, 90]
by the controller gains (kept elsewhere), five terms per input, 25 rules, AND = min and
weighted-average defuzzification (§3.3.3.3, §3.3.4).

Semantics of :meth:`TSKFis.evaluate`, identical to fuzzylite with ``lock-range: true``:

1. each input is clipped to its universe ("locked range"): shoulders saturate, Gaussian
   families never fire all-zero, and the output is constant outside the universe;
2. rule ``(i, j)`` fires with ``w_ij = AND(mu_i(x1), mu_j(x2))``, AND = min or product;
3. ``u = sum(w_ij z_ij) / sum(w_ij)``, ``z_ij`` the consequent of output term ``rules[i, j]``:
   a constant (zero order) or ``p x1 + q x2 + r`` in clipped universe units (first order).

Construction checks that every point of each universe has a membership >= 1e-6, so the total
firing is positive and ``u`` finite everywhere.

Two evaluation paths agree to ~1e-15. The *general* path works for any terms with
``(n1 * n2, N)`` firing arrays. The *fast* path is used automatically when both inputs are
Ruspini partitions of triangles and shoulders with breakpoints at the term peaks (the thesis
case): it finds each point's knot cell and evaluates only the 2 x 2 rules that can fire,
from precomputed corner tables. Batches larger than ``_BLOCK`` points are processed block by
block (a loop over blocks, not samples) so that the temporaries stay in cache.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal, TypeVar, cast, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .exceptions import ParameterError, StateError

__all__ = [
    "THESIS_OUTPUT_CONSTANTS",
    "THESIS_TERM_NAMES",
    "THESIS_UNIVERSE",
    "AndMethod",
    "EvalPath",
    "FuzzyInput",
    "Gaussian",
    "MembershipFunction",
    "TSKFis",
    "TSKOutput",
    "Trapezoid",
    "Triangle",
    "thesis_fis",
]

FloatArray = NDArray[np.float64]
AndMethod = Literal["min", "product"]
EvalPath = Literal["auto", "fast", "general"]
_A = TypeVar("_A", bound=np.ndarray)
_Kernel = Callable[[FloatArray, FloatArray, tuple[int, ...]], FloatArray]

_BLOCK = 4096  # points per block: the measured optimum, temporaries stay in L2 (2.5x one pass)
_COVERAGE_FLOOR = 1e-6  # required max_k mu_k(x) at every point of a universe
_COVERAGE_GRID = 2001  # grid points of the coverage check, plus every breakpoint
_EVEN_RTOL = 1e-14  # knots this close to an even grid use the affine cell lookup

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


def _readonly(a: _A) -> _A:
    a.setflags(write=False)
    return a


class _Term:
    """Shared behaviour of the membership functions (frozen dataclasses below)."""

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:  # type: ignore[attr-defined]
            value = float(getattr(self, name))
            if math.isnan(value):
                raise ParameterError(f"{type(self).__name__}.{name} is NaN; give a number")
            object.__setattr__(self, name, value)

    def __call__(self, x: ArrayLike) -> FloatArray:
        """Membership of raw ``x`` (no range lock); same shape as ``x``."""
        a = np.asarray(x, dtype=np.float64)
        _require_finite(a, "x")
        family = _Family.build((cast(MembershipFunction, self),))[0]
        return family(a.reshape(-1)).reshape(a.shape)


@dataclass(frozen=True)
class Triangle(_Term):
    """Triangle: 0 at ``a``, 1 at the peak ``b``, 0 at ``c``; finite ``a < b < c``.

    For a flat edge at a universe boundary use a :class:`Trapezoid` shoulder.
    """

    a: float
    b: float
    c: float

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (math.isfinite(self.a) and math.isfinite(self.c) and self.a < self.b < self.c):
            raise ParameterError(f"{self}: need finite a < b < c")

    @property
    def peak(self) -> float:
        """Abscissa of membership 1; orders the terms of a variable."""
        return self.b

    @property
    def edges(self) -> tuple[float, float, float, float]:
        """Trapezoid form ``(a, b, b, c)``."""
        return (self.a, self.b, self.b, self.c)


@dataclass(frozen=True)
class Trapezoid(_Term):
    """Trapezoid: rises on ``[a, b]``, 1 on ``[b, c]``, falls on ``[c, d]``.

    Finite ``a < b <= c < d``, or a shoulder (the fuzzylite convention): ``a = b = -inf`` is
    1 for every ``x <= c``, ``c = d = +inf`` is 1 for every ``x >= b``.
    """

    a: float
    b: float
    c: float
    d: float

    @classmethod
    def left_shoulder(cls, top: float, foot: float) -> Trapezoid:
        """1 for ``x <= top``, falling linearly to 0 at ``foot`` (thesis NL)."""
        return cls(-math.inf, -math.inf, top, foot)

    @classmethod
    def right_shoulder(cls, foot: float, top: float) -> Trapezoid:
        """0 at ``foot``, rising linearly to 1 at ``top`` and beyond (thesis PL)."""
        return cls(foot, top, math.inf, math.inf)

    def __post_init__(self) -> None:
        super().__post_init__()
        a, b, c, d = self.edges
        rise_ok = a == b == -math.inf or (math.isfinite(a) and a < b)
        fall_ok = c == d == math.inf or (math.isfinite(d) and c < d)
        core_ok = b <= c and b < math.inf and c > -math.inf and (b, c) != (-math.inf, math.inf)
        if not (rise_ok and fall_ok and core_ok):
            raise ParameterError(
                f"{self}: need finite a < b <= c < d, or one shoulder a = b = -inf or c = d = +inf"
            )

    @property
    def peak(self) -> float:
        """Core midpoint, or the finite core end of a shoulder; orders the terms."""
        if self.a == -math.inf:
            return self.c
        return self.b if self.d == math.inf else 0.5 * (self.b + self.c)

    @property
    def edges(self) -> tuple[float, float, float, float]:
        """``(a, b, c, d)``."""
        return (self.a, self.b, self.c, self.d)


@dataclass(frozen=True)
class Gaussian(_Term):
    """Gaussian ``exp(-(x - mean)^2 / (2 sigma^2))``, finite ``mean``, finite ``sigma > 0``."""

    mean: float
    sigma: float

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (math.isfinite(self.mean) and 0.0 < self.sigma < math.inf):
            raise ParameterError(f"{self}: need a finite mean and 0 < sigma < inf")

    @property
    def peak(self) -> float:
        """The mean; orders the terms."""
        return self.mean


MembershipFunction = Triangle | Trapezoid | Gaussian


def _family_row(t: MembershipFunction) -> tuple[float, ...]:
    """``(mean, sigma)`` or ``(b, b - a, c, d - c)``; a shoulder edge gets origin 0, width inf."""
    if isinstance(t, Gaussian):
        return (t.mean, t.sigma)
    a, b, c, d = t.edges
    rise = (0.0, math.inf) if a == -math.inf else (b, b - a)
    fall = (0.0, math.inf) if d == math.inf else (c, d - c)
    return (*rise, *fall)


@dataclass(frozen=True)
class _Family:
    """Terms of one family evaluated together, sample axis last."""

    index: NDArray[np.intp]  # positions of these terms in their variable
    params: FloatArray  # (4, m, 1) rows b, b - a, c, d - c  |  (2, m, 1) rows mean, sigma
    gaussian: bool

    @classmethod
    def build(cls, terms: tuple[MembershipFunction, ...]) -> tuple[_Family, ...]:
        out = []
        for gaussian in (False, True):
            idx = [k for k, t in enumerate(terms) if isinstance(t, Gaussian) == gaussian]
            if idx:
                rows = np.array([_family_row(terms[k]) for k in idx], dtype=np.float64)
                params = _readonly(np.ascontiguousarray(rows.T[:, :, None]))
                out.append(cls(_readonly(np.array(idx, dtype=np.intp)), params, gaussian))
        return tuple(out)

    def __call__(self, x: FloatArray) -> FloatArray:
        """Memberships ``(m, n)`` at the finite points ``x`` of shape ``(n,)``."""
        if self.gaussian:
            z: FloatArray = (x - self.params[0]) / self.params[1]
            return np.exp(-0.5 * z * z)
        b, rise, c, fall = self.params
        mu: FloatArray = x - b
        mu /= rise
        mu += 1.0  # 1 + (x - b)/(b - a): exactly 0 at a and 1 at b; 1 for a shoulder
        down = c - x
        down /= fall
        down += 1.0
        np.minimum(mu, down, out=mu)
        np.minimum(mu, 1.0, out=mu)  # max/min: np.clip costs 4x more on small inputs
        np.maximum(mu, 0.0, out=mu)
        return mu


def _require_finite(a: FloatArray, label: str) -> None:
    if not np.isfinite(a).all():
        raise StateError(
            f"{label} has {a.size - np.count_nonzero(np.isfinite(a))} non-finite value(s) "
            f"(NaN or inf) among {a.size}; fuzzy inference needs finite inputs"
        )


def _check_names(where: str, name: str, names: tuple[str, ...], n: int) -> None:
    if not all(isinstance(s, str) and s.isidentifier() for s in (name, *names)):
        raise ParameterError(f"{where}: names must be identifiers (for FLL/.fis), got {names}")
    if n == 0 or len(names) != n or len(set(names)) != n:
        raise ParameterError(f"{where}: need {n} distinct term names, got {names}")


@dataclass(frozen=True, eq=False)
class FuzzyInput:
    """An input variable: universe ``(lo, hi)`` and its named terms (fuzzylite InputVariable).

    Validated: finite ``lo < hi``; strictly increasing term peaks; a left shoulder only first,
    a right shoulder only last; coverage, ``max_k mu_k(x) >= 1e-6`` on a dense grid of
    ``[lo, hi]`` plus every breakpoint (exact for piecewise-linear terms).
    """

    name: str
    universe: tuple[float, float]
    terms: tuple[MembershipFunction, ...]
    term_names: tuple[str, ...]
    _families: tuple[_Family, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        lo, hi = (float(v) for v in self.universe)
        terms, names = tuple(self.terms), tuple(self.term_names)
        for attr, value in (("universe", (lo, hi)), ("terms", terms), ("term_names", names)):
            object.__setattr__(self, attr, value)
        where = f"input {self.name!r}"
        _check_names(where, self.name, names, len(terms))
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ParameterError(f"{where}: universe {self.universe} needs finite lo < hi")
        if not all(isinstance(t, Triangle | Trapezoid | Gaussian) for t in terms):
            raise ParameterError(f"{where}: terms must be Triangle, Trapezoid or Gaussian")
        peaks = [t.peak for t in terms]
        if any(p >= q for p, q in itertools.pairwise(peaks)):
            raise ParameterError(f"{where}: term peaks {peaks} must strictly increase")
        edges = np.array([t.edges for t in terms if not isinstance(t, Gaussian)]).reshape(-1, 4)
        left = [isinstance(t, Trapezoid) and t.a == -math.inf for t in terms]
        right = [isinstance(t, Trapezoid) and t.d == math.inf for t in terms]
        if any(left[1:]) or any(right[:-1]):
            raise ParameterError(f"{where}: only the first/last term may be a left/right shoulder")
        object.__setattr__(self, "_families", _Family.build(terms))
        grid = np.union1d(np.linspace(lo, hi, _COVERAGE_GRID), edges[np.isfinite(edges)])
        grid = grid[(grid >= lo) & (grid <= hi)]
        top = self._rows(grid).max(axis=0)
        if top.min() < _COVERAGE_FLOOR:
            raise ParameterError(
                f"{where}: no term covers x = {float(grid[top.argmin()])!r} (max membership "
                f"{top.min():.3g} < {_COVERAGE_FLOOR}); widen or add terms to cover {self.universe}"
            )

    def _rows(self, x: FloatArray) -> FloatArray:
        """Memberships ``(n_terms, n)`` at the finite points ``x`` of shape ``(n,)``."""
        if len(self._families) == 1:
            return self._families[0](x)
        out = np.empty((len(self.terms), x.size))
        for family in self._families:  # two: piecewise linear and Gaussian
            out[family.index] = family(x)
        return out

    def _ruspini_knots(self) -> FloatArray | None:
        """Return the term peaks if the terms are a Ruspini partition with knots there, else None.

        On ``[lo, hi]`` at most two adjacent terms are nonzero, linear between consecutive
        peaks ``lo <= p[0] < ... < p[-1] <= hi`` and summing to 1: triangles
        ``(p[k-1], p[k], p[k+1])`` inside, a first term with core ``[<= lo, p[0]]`` reaching
        0 at ``p[1]``, the mirror image last.
        """
        edges = [t.edges for t in self.terms if not isinstance(t, Gaussian)]
        if len(edges) < 2 or len(edges) < len(self.terms):
            return None
        a, b, c, d = np.array(edges).T
        knots = np.concatenate(([c[0]], b[1:]))
        lo, hi = self.universe
        ok = (
            b[0] <= lo <= knots[0]  # inside [lo, hi], clipping to the knots = locking the range
            and knots[-1] <= hi <= c[-1]
            and np.array_equal(b[1:-1], c[1:-1])
            and np.array_equal(a[1:], knots[:-1])
            and np.array_equal(d[:-1], knots[1:])
        )
        return knots if ok else None


@dataclass(frozen=True, eq=False)
class TSKOutput:
    """The output terms: ``z_k = slopes[k, 0] x1 + slopes[k, 1] x2 + constants[k]``.

    ``slopes=None`` is zero order (constants only, the thesis §3.3.3.3); ``x1``, ``x2`` are
    the inputs clipped to their universes. Arrays are stored read-only.
    """

    name: str
    term_names: tuple[str, ...]
    constants: FloatArray
    slopes: FloatArray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "term_names", tuple(self.term_names))
        n = len(self.term_names)
        _check_names(f"output {self.name!r}", self.name, self.term_names, n)
        for attr, shape in (("constants", (n,)), ("slopes", (n, 2))):
            if getattr(self, attr) is None:
                continue
            arr = np.array(getattr(self, attr), dtype=np.float64)
            if arr.shape != shape or not np.isfinite(arr).all():
                raise ParameterError(
                    f"output {self.name!r}: {attr} must be finite with shape {shape} (a row "
                    f"per term name), got shape {arr.shape}"
                )
            object.__setattr__(self, attr, _readonly(arr))

    @property
    def order(self) -> int:
        """0 for constant consequents, 1 for linear ones."""
        return 0 if self.slopes is None else 1

    def coefficients(self) -> FloatArray:
        """``(n_terms, 3)`` array of ``(p, q, r)`` per output term."""
        pq = np.zeros((len(self.constants), 2)) if self.slopes is None else self.slopes
        return np.column_stack((pq, self.constants))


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
    """

    inputs: tuple[FuzzyInput, FuzzyInput]
    output: TSKOutput
    rules: NDArray[np.intp]
    and_method: AndMethod = "min"
    name: str = "tsk"
    _and: np.ufunc = field(init=False, repr=False)
    _rule_coef: FloatArray = field(init=False, repr=False)  # (3, n1 n2): p, q, r per rule
    _fast: _FastTables | None = field(init=False, repr=False)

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
        rules = _readonly(r.astype(np.intp))
        coef = _readonly(np.ascontiguousarray(self.output.coefficients()[rules.reshape(-1)].T))
        for attr, value in (("inputs", tuple(self.inputs)), ("rules", rules), ("_rule_coef", coef)):
            object.__setattr__(self, attr, value)
        object.__setattr__(self, "_and", np.minimum if self.and_method == "min" else np.multiply)
        object.__setattr__(self, "_fast", self._fast_tables())

    def _fast_tables(self) -> _FastTables | None:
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
        )

    @property
    def has_fast_path(self) -> bool:
        """True if both inputs are Ruspini triangle/shoulder partitions (see module doc)."""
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
        a1, a2, shape = _as_inputs(x1, x2)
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
        return w.reshape(-1, x.shape[1])

    def _general_kernel(self, a1: FloatArray, a2: FloatArray, shape: tuple[int, ...]) -> FloatArray:
        x = self._locked(a1, a2, shape)
        w = self._weights(x)
        if self.output.order == 0:
            num = self._rule_coef[2] @ w
        else:
            p, q, r = self._rule_coef @ w  # sum_r w_r z_r = (sum w p) x1 + (sum w q) x2 + ...
            num = p * x[0] + q * x[1] + r
        u: FloatArray = num / w.sum(axis=0)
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
        if not math.isfinite(np.vdot(s, s)):  # NaN or inf, or a huge finite input overflowing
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
        c = np.dot(f.stride, cell).astype(np.intp)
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

        ``evaluate`` equals ``sum(rule_firing * z)`` with ``z`` the rule consequents
        (MATLAB ruleview; thesis Fig. 3.16).
        """
        a1, a2, shape = _as_inputs(x1, x2)
        w = self._weights(self._locked(a1, a2, shape))
        w /= w.sum(axis=0)
        return np.moveaxis(w, 0, -1).reshape(*shape, *self.rules.shape)

    def control_surface(self, n: int = 61) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Grids ``(X1, X2, U)`` of shape ``(n, n)`` over the universes (MATLAB gensurf).

        ``indexing="ij"``: ``X1`` varies along the rows, like the rule table.
        """
        if not (isinstance(n, int) and n >= 2):
            raise ParameterError(f"control_surface needs an integer n >= 2, got {n!r}")
        X1, X2 = np.meshgrid(*(np.linspace(*v.universe, n) for v in self.inputs), indexing="ij")
        return X1, X2, self.evaluate(X1, X2)

    def _output_range(self) -> tuple[float, float]:
        corners = np.array(np.meshgrid(*(v.universe for v in self.inputs))).reshape(2, 4)
        z = self.output.coefficients() @ np.vstack((corners, np.ones(4)))
        return float(z.min()), float(z.max())

    def to_fll(self) -> str:
        """FuzzyLite Language text that fuzzylite evaluates exactly like :meth:`evaluate`.

        Inputs lock their range; conjunction Minimum or AlgebraicProduct; no implication, no
        aggregation (every rule adds ``w_r z_r``); ``WeightedAverage TakagiSugeno``.
        Numbers use ``repr`` (full precision, ``inf``/``-inf`` for shoulders).
        """
        lines = [f"Engine: {self.name}"]
        for v in self.inputs:
            lo, hi = v.universe
            lines += [f"InputVariable: {v.name}", "  enabled: true", f"  range: {_fll(lo, hi)}"]
            lines.append("  lock-range: true")
            for term_name, t in zip(v.term_names, v.terms, strict=True):
                kind, params = _term_params(t)
                lines.append(f"  term: {term_name} {kind} {_fll(*params)}")
        lo, hi = self._output_range()
        lines.append(
            f"OutputVariable: {self.output.name}\n  enabled: true\n  range: {_fll(lo, hi)}\n"
            "  lock-range: false\n  aggregation: none\n"
            "  defuzzifier: WeightedAverage TakagiSugeno\n  default: nan\n  lock-previous: false"
        )
        for term_name, (p, q, r) in zip(self.output.term_names, self.output.coefficients(), strict=True):
            term = f"Constant {_fll(r)}" if self.output.order == 0 else f"Linear {_fll(p, q, r)}"
            lines.append(f"  term: {term_name} {term}")
        conjunction = "Minimum" if self.and_method == "min" else "AlgebraicProduct"
        lines.append(
            f"RuleBlock: rules\n  enabled: true\n  conjunction: {conjunction}\n"
            "  disjunction: none\n  implication: none\n  activation: General"
        )
        (v1, v2), out = self.inputs, self.output
        lines += [
            f"  rule: if {v1.name} is {v1.term_names[i]} and {v2.name} is {v2.term_names[j]} "
            f"then {out.name} is {out.term_names[k]}"
            for (i, j), k in np.ndenumerate(self.rules)
        ]
        return "\n".join(lines) + "\n"

    def to_fis(self) -> str:
        """MATLAB Fuzzy Logic Toolbox ``.fis`` text (``Type='sugeno'``, ``'wtaver'``).

        Numbers use ``repr`` (full precision), shoulders ``-Inf``/``Inf``. MATLAB does not
        lock the input range: clip the inputs to ``Range`` to reproduce :meth:`evaluate`.
        """
        and_or = ("min", "max") if self.and_method == "min" else ("prod", "probor")
        lines = [
            f"[System]\nName='{self.name}'\nType='sugeno'\nVersion=2.0\nNumInputs=2\n"
            f"NumOutputs=1\nNumRules={self.rules.size}\nAndMethod='{and_or[0]}'\n"
            f"OrMethod='{and_or[1]}'\nImpMethod='prod'\nAggMethod='sum'\nDefuzzMethod='wtaver'"
        ]
        mf_kinds = {"Triangle": "trimf", "Trapezoid": "trapmf", "Gaussian": "gaussmf"}
        for k, v in enumerate(self.inputs, start=1):
            lines.append(f"\n[Input{k}]\nName='{v.name}'\nRange={_mat(v.universe)}")
            lines.append(f"NumMFs={len(v.terms)}")
            for m, (term_name, t) in enumerate(zip(v.term_names, v.terms, strict=True), start=1):
                kind, params = _term_params(t)
                params = params[::-1] if kind == "Gaussian" else params  # gaussmf: [sigma mean]
                lines.append(f"MF{m}='{term_name}':'{mf_kinds[kind]}',{_mat(params)}")
        out = self.output
        lines.append(f"\n[Output1]\nName='{out.name}'\nRange={_mat(self._output_range())}")
        lines.append(f"NumMFs={len(out.term_names)}")
        for m, (term_name, pqr) in enumerate(zip(out.term_names, out.coefficients(), strict=True), 1):
            kind, params = ("constant", pqr[2:]) if out.order == 0 else ("linear", pqr)
            lines.append(f"MF{m}='{term_name}':'{kind}',{_mat(tuple(params))}")
        lines.append("\n[Rules]")
        lines += [f"{i + 1} {j + 1}, {k + 1} (1) : 1" for (i, j), k in np.ndenumerate(self.rules)]
        return "\n".join(lines) + "\n"


def _as_inputs(x1: ArrayLike, x2: ArrayLike) -> tuple[FloatArray, FloatArray, tuple[int, ...]]:
    try:
        a1 = np.asarray(x1, dtype=np.float64)
        a2 = np.asarray(x2, dtype=np.float64)
        shape = a1.shape if a1.shape == a2.shape else np.broadcast_shapes(a1.shape, a2.shape)
    except (TypeError, ValueError) as exc:
        raise StateError(f"x1, x2 must be real arrays of broadcastable shapes: {exc}") from exc
    return a1, a2, shape


def _term_params(t: MembershipFunction) -> tuple[str, tuple[float, ...]]:
    if isinstance(t, Gaussian):
        return "Gaussian", (t.mean, t.sigma)
    return ("Triangle", (t.a, t.b, t.c)) if isinstance(t, Triangle) else ("Trapezoid", t.edges)


def _fll(*values: float) -> str:
    """Format numbers for FLL at full precision (``repr``; shoulders give ``inf``/``-inf``)."""
    return " ".join(repr(float(v)) for v in values)


def _mat(values: tuple[float, ...]) -> str:
    """Format a MATLAB row vector: full-precision numbers, ``Inf``/``-Inf``."""
    words = [repr(float(v)) if math.isfinite(v) else ("Inf" if v > 0 else "-Inf") for v in values]
    return "[" + " ".join(words) + "]"


def thesis_fis(and_method: AndMethod = "min") -> TSKFis:
    """Build the thesis controller: Table 3.1 / App. B.2 rules, 5 terms per input, AND = min.

    Both inputs (error, d-error) live on [-90, 90] (§3.3.6.2(a)) with evenly spaced terms
    (Fig. 3.13/3.14; App. B.1 is empty in the source, so the shapes are an assumption):
    NL left shoulder (1 at <= -90, 0 at -45), NS (-90, -45, 0), ZE (-45, 0, 45), PS (0, 45, 90),
    PL right shoulder (0 at 45, 1 at >= 90). Output constants: :data:`THESIS_OUTPUT_CONSTANTS`.
    The rule table is ``clip(i + j - 2, 0, 4)``, tested against the printed Table 3.1.
    """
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
