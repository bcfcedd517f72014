"""Fuzzy sets for the TSK engine: membership functions, input variables, output terms.

Triangle, trapezoid (with fuzzylite-style shoulders), Gaussian, two-sided Gaussian and
generalised bell terms (thesis §3.2.2, App. B.1; MATLAB trimf, trapmf, gaussmf, gauss2mf,
gbellmf), an input variable with its universe and validated coverage, and the TSK output
terms with zero- or first-order consequents (§3.3.3.3). All are frozen; arrays read-only.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import TypeVar, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.exceptions import ParameterError, StateError

__all__ = [
    "Bell",
    "FuzzyInput",
    "Gaussian",
    "Gaussian2",
    "MembershipFunction",
    "TSKOutput",
    "Trapezoid",
    "Triangle",
]

FloatArray = NDArray[np.float64]
_A = TypeVar("_A", bound=np.ndarray)

_COVERAGE_FLOOR = 1e-6  # required max_k mu_k(x) at every point of a universe
_COVERAGE_GRID = 2001  # grid points of the coverage check, plus every breakpoint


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


@dataclass(frozen=True)
class Gaussian2(_Term):
    """Two-sided Gaussian (MATLAB ``gauss2mf``, fuzzylite ``GaussianProduct``).

    ``f_a(x) f_b(x)`` with ``f_a = exp(-(x - mean_a)^2 / (2 sigma_a^2))`` for ``x < mean_a``,
    else 1, and ``f_b = exp(-(x - mean_b)^2 / (2 sigma_b^2))`` for ``x > mean_b``, else 1:
    flat at 1 on ``[mean_a, mean_b]``. Finite means, finite sigmas > 0.
    """

    mean_a: float
    sigma_a: float
    mean_b: float
    sigma_b: float

    def __post_init__(self) -> None:
        super().__post_init__()
        finite = all(math.isfinite(v) for v in (self.mean_a, self.mean_b))
        if not (finite and 0.0 < self.sigma_a < math.inf and 0.0 < self.sigma_b < math.inf):
            raise ParameterError(f"{self}: need finite means and 0 < sigma < inf on both sides")

    @property
    def peak(self) -> float:
        """Midpoint of the two means; orders the terms."""
        return 0.5 * (self.mean_a + self.mean_b)


@dataclass(frozen=True)
class Bell(_Term):
    """Generalised bell ``1 / (1 + |(x - center) / width|^(2 slope))`` (MATLAB ``gbellmf``).

    fuzzylite ``Bell center width slope``; MATLAB ``gbellmf [width slope center]``. Finite
    ``center``, finite ``width > 0``, finite ``slope > 0``.
    """

    center: float
    width: float
    slope: float

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (math.isfinite(self.center) and 0.0 < self.width < math.inf and 0.0 < self.slope < math.inf):
            raise ParameterError(f"{self}: need a finite center, 0 < width < inf and 0 < slope < inf")

    @property
    def peak(self) -> float:
        """The center; orders the terms."""
        return self.center


MembershipFunction = Triangle | Trapezoid | Gaussian | Gaussian2 | Bell
"""Any membership function of an input term: a :class:`Triangle`, :class:`Trapezoid`,
:class:`Gaussian`, :class:`Gaussian2` or :class:`Bell`."""
_SMOOTH = (Gaussian, Gaussian2, Bell)  # no breakpoints; evaluated by their own families
_KINDS = {Gaussian: "gaussian", Gaussian2: "gaussian2", Bell: "bell"}


def _kind(t: MembershipFunction) -> str:
    return _KINDS.get(type(t), "linear")


def _family_row(t: MembershipFunction) -> tuple[float, ...]:
    """Parameters of ``t`` in its family's row layout.

    ``(mean, sigma)``, ``(mean_a, sigma_a, mean_b, sigma_b)``, ``(center, width, slope)`` or
    ``(b, b - a, c, d - c)``; a shoulder edge gets origin 0, width inf.
    """
    if isinstance(t, Gaussian):
        return (t.mean, t.sigma)
    if isinstance(t, Gaussian2):
        return (t.mean_a, t.sigma_a, t.mean_b, t.sigma_b)
    if isinstance(t, Bell):
        return (t.center, t.width, t.slope)
    a, b, c, d = t.edges
    rise = (0.0, math.inf) if a == -math.inf else (b, b - a)
    fall = (0.0, math.inf) if d == math.inf else (c, d - c)
    return (*rise, *fall)


@dataclass(frozen=True)
class _Family:
    """Terms of one family evaluated together, sample axis last."""

    index: NDArray[np.intp]  # positions of these terms in their variable
    params: FloatArray  # (k, m, 1): the rows of _family_row, one column per term
    kind: str  # "linear" (triangles, trapezoids), "gaussian", "gaussian2" or "bell"
    quiet: bool = False  # no floating-point error anywhere on the points it is evaluated at

    @classmethod
    def build(
        cls, terms: tuple[MembershipFunction, ...], universe: tuple[float, float] | None = None
    ) -> tuple[_Family, ...]:
        """Return the families of ``terms``.

        Given the ``universe`` their inputs are locked to, each smooth family is probed once
        for floating-point errors there (:meth:`__call__`).
        """
        out = []
        for kind in ("linear", "gaussian", "gaussian2", "bell"):
            idx = [k for k, t in enumerate(terms) if _kind(t) == kind]
            if idx:
                rows = np.array([_family_row(terms[k]) for k in idx], dtype=np.float64)
                params = _readonly(np.ascontiguousarray(rows.T[:, :, None]))
                family = cls(_readonly(np.array(idx, dtype=np.intp)), params, kind, kind == "linear")
                out.append(family if universe is None else family._probed(universe))
        return tuple(out)

    def _probed(self, universe: tuple[float, float]) -> _Family:
        """Return the family, ``quiet`` if it raises no floating-point error on ``universe``.

        A smooth membership's intermediate values grow with the distance to its centre (or are
        0/0 at it): the extremes on [lo, hi] are at the ends and at the centres inside.
        """
        if self.quiet:
            return self
        lo, hi = universe
        centres = np.clip(self.params[0 if self.kind != "gaussian2" else slice(0, 3, 2)].ravel(), lo, hi)
        try:
            with np.errstate(over="raise", divide="raise", invalid="raise"):
                self._smooth(np.concatenate(([lo, hi], centres)))
        except FloatingPointError:
            return self
        return _Family(self.index, self.params, self.kind, True)

    def __call__(self, x: FloatArray) -> FloatArray:
        """Memberships ``(m, n)`` at the finite points ``x`` of shape ``(n,)``."""
        if self.kind != "linear":
            if self.quiet:  # probed on the universe the inputs are locked to
                return self._smooth(x)
            # far from a narrow term the exponent overflows to inf and the membership is its
            # limit, 0 (exp(-inf), 1 / inf): no RuntimeWarning for it; gaussian2's unused
            # branch of np.where may be 0/0
            with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
                return self._smooth(x)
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

    def _smooth(self, x: FloatArray) -> FloatArray:
        """Memberships of a Gaussian, two-sided Gaussian or bell family (:meth:`__call__`)."""
        if self.kind == "gaussian":
            z: FloatArray = (x - self.params[0]) / self.params[1]
            return np.exp(-0.5 * z * z)
        if self.kind == "gaussian2":  # fuzzylite's expression, term by term
            ma, sa, mb, sb = self.params
            left = np.where(x < ma, np.exp(-(x - ma) * (x - ma) / (2.0 * sa * sa)), 1.0)
            right = np.where(x > mb, np.exp(-(x - mb) * (x - mb) / (2.0 * sb * sb)), 1.0)
            both: FloatArray = left * right
            return both
        c, w, slope = self.params
        bell: FloatArray = 1.0 / (1.0 + np.abs((x - c) / w) ** (2.0 * slope))
        return bell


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
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi and math.isfinite(hi - lo)):
            raise ParameterError(
                f"{where}: universe {self.universe} needs finite lo < hi with a finite width hi - lo "
                "(at most 1.8e308)"
            )
        if not all(isinstance(t, Triangle | Trapezoid | Gaussian | Gaussian2 | Bell) for t in terms):
            raise ParameterError(f"{where}: terms must be Triangle, Trapezoid, Gaussian, Gaussian2 or Bell")
        peaks = [t.peak for t in terms]
        if any(p >= q for p, q in itertools.pairwise(peaks)):
            raise ParameterError(f"{where}: term peaks {peaks} must strictly increase")
        edges = np.array([t.edges for t in terms if not isinstance(t, _SMOOTH)]).reshape(-1, 4)
        left = [isinstance(t, Trapezoid) and t.a == -math.inf for t in terms]
        right = [isinstance(t, Trapezoid) and t.d == math.inf for t in terms]
        if any(left[1:]) or any(right[:-1]):
            raise ParameterError(f"{where}: only the first/last term may be a left/right shoulder")
        object.__setattr__(self, "_families", _Family.build(terms, (lo, hi)))
        grid = np.sort(np.concatenate((np.linspace(lo, hi, _COVERAGE_GRID), edges[np.isfinite(edges)])))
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
        for family in self._families:  # piecewise linear, Gaussian, two-sided Gaussian, bell
            out[family.index] = family(x)
        return out

    def _ruspini_knots(self) -> FloatArray | None:
        """Return the term peaks if the terms are a Ruspini partition with knots there, else None.

        On ``[lo, hi]`` at most two adjacent terms are nonzero, linear between consecutive
        peaks ``lo <= p[0] < ... < p[-1] <= hi`` and summing to 1: triangles
        ``(p[k-1], p[k], p[k+1])`` inside, a first term with core ``[<= lo, p[0]]`` reaching
        0 at ``p[1]``, the mirror image last.
        """
        edges = [t.edges for t in self.terms if not isinstance(t, _SMOOTH)]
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
