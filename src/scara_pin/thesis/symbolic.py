"""Symbolic Lagrange-Euler derivation of a serial arm from its Denavit-Hartenberg table (SymPy).

From a DH table (standard or modified convention; entries numbers or SymPy expressions) and
the links' inertial parameters, :func:`derive` returns a :class:`Derivation` whose attributes
are simplified SymPy matrices, each following the thesis chapter 2 (Fu, Gonzalez & Lee's
formulation):

- ``link_transforms`` T_i^{i-1} (eq. 2.1/2.2 or the standard form of Table 2.1) and
  ``transforms`` T_i^0 = T_1^0 ... T_i^{i-1} (eq. 2.3);
- ``U[i, j]`` = ∂T_i^0/∂q_j (eq. 2.28) and ``U3[i, j, k]`` = ∂U_ij/∂q_k (eq. 2.33), 1-based;
- ``pseudo_inertia`` J_i = ∫ r rᵀ dm in link frame i (eq. 2.38 corrected, erratum
  ``2.38-pseudo-inertia``);
- ``D`` by the trace formula D_jk = Σ_{i ≥ max(j,k)} Tr(U_ij J_i U_ikᵀ) and
  ``D_jacobian`` = Σ m_i J_viᵀ J_vi + J_ωiᵀ R_i I_i R_iᵀ J_ωi (eq. 2.39); equal, asserted;
- ``christoffel[i, j, k]`` = ½ (∂d_kj/∂q_i + ∂d_ki/∂q_j - ∂d_ij/∂q_k) (eq. 2.48),
  ``h`` with h_k = Σ_ij c_ijk q̇_i q̇_j, ``g`` = ∂P/∂q with P = -Σ m_i gᵀ r_ci (eq. 2.41
  corrected, erratum ``2.41-sign``);
- ``motor_inertia`` diag(N_i² J_m,i) (eq. A.43), ``friction`` N_i² f_v,i q̇_i + N_i f_c,i
  sign(q̇_i) (eq. A.45 corrected) and ``tau`` = (D + N²J) q̈ + h + f + g (eq. 2.51).

:meth:`Derivation.lambdify` turns any of them into a vectorised NumPy function;
:func:`to_latex` / :func:`to_markdown` export any matrix; :func:`compare` checks a printed or
hand-derived matrix against a derived one entry by entry and names the parameter equalities
that hide each difference. SymPy is an optional dependency (``pip install 'scara-pin[symbolic]'``),
imported when this module is.
"""

from __future__ import annotations

import ast
import itertools
import math
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache, cached_property
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ..core.arrays import as_joint_array, is_finite_number
from ..core.exceptions import MissingDependencyError, ParameterError, ScaraPinError, StateError
from ..core.limits import check_limit

try:
    import sympy as sp
except ImportError as e:  # pragma: no cover - exercised only without the extra
    raise MissingDependencyError(
        "scara_pin.thesis.symbolic needs SymPy >= 1.12: pip install 'scara-pin[symbolic]'"
    ) from e

__all__ = [
    "Q_PRISMATIC",
    "Q_REVOLUTE",
    "Comparison",
    "DHRow",
    "Derivation",
    "EntryComparison",
    "LinkInertia",
    "SerialChain",
    "compare",
    "derive",
    "dh_matrix",
    "is_zero",
    "parse",
    "simplify",
    "thesis_chain",
    "thesis_symbols",
    "to_latex",
    "to_markdown",
    "urdf_from_chain",
]

Array = NDArray[np.float64]
Index = tuple[int, ...]
_VARIABLE = re.compile(r"q(d|dd)?\d+")

Q_REVOLUTE = sp.Matrix([[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]])
"""Premultiplication matrix Q of a revolute joint: ∂T/∂θ = Q T (eq. 2.25, standard DH)."""
Q_PRISMATIC = sp.Matrix([[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1], [0, 0, 0, 0]])
"""Premultiplication matrix Q of a prismatic joint: ∂T/∂d = Q T (eq. 2.32, standard DH)."""


_FUNCTIONS: dict[str, Any] = {
    name: getattr(sp, name)
    for name in ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "exp", "log", "sign", "Abs")
}
_CONSTANTS: dict[str, Any] = {"pi": sp.pi, "E": sp.E, "I": sp.I}
_BINARY: dict[type[ast.operator], Callable[[Any, Any], Any]] = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a**b,
}
_NON_FINITE = (sp.nan, sp.oo, -sp.oo, sp.zoo)


def parse(text: str, names: Mapping[str, Any] | None = None, *, what: str = "expression") -> Any:
    """Read an expression (or nested lists of them) from text, without evaluating any Python.

    ``sympy.sympify`` runs its text through Python's ``eval``: a string from a notebook, a file
    or a user can execute code. This reader walks the syntax tree instead and accepts only
    numbers, names, ``+ - * / **``, calls of ``sin cos tan asin acos atan atan2 sqrt exp log sign
    Abs`` (and of callables in ``names``), ``pi``, ``E``, ``I`` and ``[...]`` lists for matrices.

    Parameters
    ----------
    text : str
        E.g. ``"m2*l1*l2*cos(q2)"`` or ``"[[1, 0], [0, 1]]"``.
    names : mapping, optional
        What a name means (a symbol, an expression or a function); other names become plain
        ``sympy.Symbol`` s, as with ``sympify``.
    what : str
        What the text is, for error messages.

    Returns
    -------
    sympy expression, or nested lists of them for list text

    Raises
    ------
    ParameterError
        For text that is not such an expression (attribute access, keywords, strings, ...) or
        that produces NaN or infinity.
    LimitExceededError
        For text longer than the ``expression_chars`` limit, or whose expansion would exceed
        ``expression_terms``.
    """
    if not isinstance(text, str):
        raise ParameterError(f"{what} must be text (str), got {type(text).__name__}")
    check_limit("expression_chars", len(text), f"{what} ({len(text)} characters)")
    try:
        tree = ast.parse(text.strip(), mode="eval")
        out = _from_ast(tree.body, dict(names or {}), what)
    except ScaraPinError:
        raise
    except (SyntaxError, ValueError, RecursionError, MemoryError) as e:
        raise ParameterError(f"{what} {text[:80]!r} is not a readable expression: {e}") from e
    except (TypeError, ArithmeticError, sp.SympifyError) as e:
        raise ParameterError(f"{what} {text[:80]!r} cannot be evaluated: {type(e).__name__}: {e}") from e
    return out if isinstance(out, list) else _checked(out, what, text)


def _from_ast(node: ast.AST, names: dict[str, Any], what: str) -> Any:
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return sp.Integer(node.value) if isinstance(node.value, int) else sp.Float(node.value)
    if isinstance(node, ast.Name):
        if node.id in names:
            return names[node.id]
        return _CONSTANTS.get(node.id) or _FUNCTIONS.get(node.id) or sp.Symbol(node.id)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        value = _from_ast(node.operand, names, what)
        return -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        left, right = _from_ast(node.left, names, what), _from_ast(node.right, names, what)
        if isinstance(node.op, ast.Pow) and isinstance(right, sp.Integer):
            _check_power(left, right, what)
        return _BINARY[type(node.op)](left, right)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        fn = _from_ast(node.func, names, what)
        if callable(fn) and not isinstance(fn, sp.Basic):
            return fn(*(_from_ast(a, names, what) for a in node.args))
    if isinstance(node, (ast.List, ast.Tuple)):
        return [_from_ast(e, names, what) for e in node.elts]
    raise ParameterError(
        f"{what}: {ast.unparse(node)[:80]!r} is not allowed; use numbers, names, + - * / **, "
        f"calls of {', '.join(_FUNCTIONS)} and [...] lists"
    )


def _check_power(base: Any, exp: Any, what: str) -> None:
    """Refuse an integer power whose exact value or expansion would be enormous."""
    if isinstance(base, sp.Rational) and abs(base) not in (0, 1):  # exact: the digits are computed
        size = max(abs(base.p).bit_length(), base.q.bit_length()) * math.log10(2)
        digits = float(min(abs(int(exp)), 10**300)) * size
        check_limit(
            "expression_chars", digits, f"{what}: the exact power {base}**{exp} ({digits:.3g} digits)"
        )
    elif isinstance(base, sp.Basic) and not isinstance(base, sp.Number):
        check_limit("expression_terms", _terms(base**exp), f"{what}: the power ({base})**{exp} expanded")


def _terms(expr: Any) -> float:
    """Estimated number of terms of ``expr`` once SymPy multiplies it out (an upper bound).

    Sums add, products multiply, an integer power n of k terms has C(k + n - 1, n), sin/cos of
    a sum of k (integer multiples counted) 2^(k-1) times its argument's; a root or denominator
    stays one factor, and its base counts as an expression of its own (the largest counts).
    """
    inner: list[float] = []
    top = _count(expr, inner)
    return max([top, *inner])


def _count(expr: Any, inner: list[float]) -> float:
    cap = 1e300
    if not isinstance(expr, sp.Basic) or not expr.args or isinstance(expr, sp.Number):
        return 1.0
    if isinstance(expr, sp.Add):
        return min(sum(_count(a, inner) for a in expr.args), cap)
    if isinstance(expr, sp.Mul):
        return min(math.prod(_count(a, inner) for a in expr.args), cap)
    if isinstance(expr, sp.Pow):
        base, n = _count(expr.base, inner), expr.exp
        if isinstance(n, sp.Integer) and n > 1:  # multinomial: C(base + n - 1, n) terms
            log_terms = math.lgamma(base + int(n)) - math.lgamma(base) - math.lgamma(int(n) + 1)
            return min(math.exp(min(log_terms, 690.0)), cap)
        if isinstance(n, sp.Integer) and n == 1:
            return base
        inner.append(base)
        return 1.0
    if isinstance(expr, sp.sin | sp.cos | sp.tan):  # expand_trig: sums and integer multiples
        k = 0.0
        for a in sp.Add.make_args(expr.args[0]):
            c = a.as_coeff_Mul()[0]
            k += float(min(abs(c), 1e6)) if isinstance(c, sp.Integer) else 1.0
        return min(2.0 ** min(k - 1.0, 1000.0) * _count(expr.args[0], inner), cap)
    for a in expr.args:
        inner.append(_count(a, inner))
    return 1.0


def _checked(expr: Any, what: str, value: Any) -> Any:
    """``expr`` if it is a finite scalar expression within the ``expression_terms`` limit."""
    if isinstance(expr, sp.MatrixBase | sp.NDimArray) or not isinstance(expr, sp.Expr):
        raise ParameterError(
            f"{what} must be a number or a scalar SymPy expression, got {type(value).__name__}: {value!r:.80}"
        )
    if expr.has(*_NON_FINITE):
        raise ParameterError(f"{what} must be finite, got {expr}: NaN and infinities have no meaning here")
    check_limit("expression_terms", _terms(expr), f"{what} (multiplied out)")
    return expr


def _sym(value: Any, what: str) -> Any:
    """One scalar input as a SymPy expression: text is :func:`parse` d, never ``eval`` uated."""
    if isinstance(value, str):
        return parse(value, what=what)
    if isinstance(value, bool) or value is None:
        raise ParameterError(f"{what} must be a number or a SymPy expression, got {value!r}")
    try:
        expr = sp.sympify(value, strict=True)
    except (sp.SympifyError, TypeError, ValueError) as e:
        raise ParameterError(
            f"{what} must be a number or a SymPy expression, got {type(value).__name__}: {value!r:.80}"
        ) from e
    return _checked(expr, what, value)


def _sym_matrix(value: Any, what: str) -> Any:
    """Return a matrix (or vector) input as an immutable SymPy matrix of checked entries."""
    if isinstance(value, str):
        value = parse(value, what=what)
    if isinstance(value, sp.MatrixBase):
        rows: Any = value.tolist()
    elif isinstance(value, np.ndarray):
        rows = value.tolist()
    elif isinstance(value, list | tuple):
        rows = [list(r) if isinstance(r, list | tuple | np.ndarray | sp.MatrixBase) else [r] for r in value]
    else:
        raise ParameterError(
            f"{what} must be a matrix or a (nested) list of numbers or expressions, "
            f"got {type(value).__name__}: {value!r:.80}"
        )
    if not isinstance(rows, list) or any(not isinstance(r, list) for r in rows):
        rows = [[r] for r in (rows if isinstance(rows, list) else [rows])]
    if len({len(r) for r in rows}) > 1:
        raise ParameterError(f"{what} must be rectangular, got rows of lengths {[len(r) for r in rows]}")
    entries = [[_sym(e, f"{what}[{i + 1},{j + 1}]") for j, e in enumerate(r)] for i, r in enumerate(rows)]
    if not entries or not entries[0]:
        raise ParameterError(f"{what} must have at least one entry, got {value!r:.80}")
    return sp.ImmutableMatrix(entries)


@dataclass(frozen=True)
class DHRow:
    """One row of a Denavit-Hartenberg table; the joint variable is added to θ or d.

    Parameters
    ----------
    joint : {"revolute", "prismatic"}
        Joint type: q_i adds to ``theta`` [rad] (revolute) or to ``d`` [m] (prismatic).
    theta, d, a, alpha : number or sympy expression
        Constant parts of the joint angle θ_i [rad], offset d_i [m], length [m] and twist
        [rad]. Standard convention: a_i, α_i of this row; modified: a_{i-1}, α_{i-1}.
    """

    joint: Literal["revolute", "prismatic"]
    theta: Any = 0
    d: Any = 0
    a: Any = 0
    alpha: Any = 0

    def __post_init__(self) -> None:
        if self.joint not in ("revolute", "prismatic"):
            raise ParameterError(f"DHRow.joint must be 'revolute' or 'prismatic', got {self.joint!r}")
        for name in ("theta", "d", "a", "alpha"):
            object.__setattr__(self, name, _sym(getattr(self, name), f"DHRow.{name}"))


@dataclass(frozen=True)
class LinkInertia:
    """Inertial parameters of one link, expressed in its DH frame i.

    Parameters
    ----------
    mass : number or sympy expression
        Link mass m_i in [kg].
    com : 3 numbers or expressions
        Centre of mass r̄_i in frame i, in [m].
    inertia : 3x3 numbers or expressions
        Inertia tensor about the centre of mass, axes of frame i, in [kg·m²]
        (eq. 2.35-2.37: diagonal moments, off-diagonal entries -∫ xy dm, ...).
    """

    mass: Any
    com: Any = (0, 0, 0)
    inertia: Any = ((0, 0, 0), (0, 0, 0), (0, 0, 0))

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", _sym(self.mass, "LinkInertia.mass"))
        com = _sym_matrix(self.com, "LinkInertia.com")
        inertia = _sym_matrix(self.inertia, "LinkInertia.inertia")
        if com.shape != (3, 1) or inertia.shape != (3, 3):
            raise ParameterError(
                f"LinkInertia needs com of 3 entries and a 3x3 inertia, got {com.shape} and {inertia.shape}"
            )
        if inertia != inertia.T:
            raise ParameterError("LinkInertia.inertia must be symmetric (I_xy = I_yx, ...)")
        object.__setattr__(self, "com", sp.ImmutableMatrix(com))
        object.__setattr__(self, "inertia", sp.ImmutableMatrix(inertia))

    @classmethod
    def rod(cls, mass: Any, length: Any, *, distal: bool = True) -> LinkInertia:
        """Uniform slender rod along x (thesis eqs. A.39-A.40: I_zz = m l²/3 about the joint).

        ``distal=True`` puts the rod on [-l, 0] (frame i at the far end, standard DH),
        ``False`` on [0, l] (frame at the joint, modified DH). I = m l²/12 about y and z.
        """
        m, length = _sym(mass, "mass"), _sym(length, "length")
        x = -length / 2 if distal else length / 2
        i = m * length**2 / 12
        return cls(m, (x, 0, 0), ((0, 0, 0), (0, i, 0), (0, 0, i)))

    @classmethod
    def point(cls, mass: Any, at: Any = (0, 0, 0)) -> LinkInertia:
        """Point mass at ``at`` in frame i (thesis eq. A.41: link 3 of the SCARA arm)."""
        return cls(mass, at)

    @property
    def pseudo_inertia(self) -> Any:
        """J_i = ∫ r rᵀ dm in homogeneous coordinates of frame i, 4x4 (eq. 2.38 corrected).

        Upper block ½ tr(I) 1 - I + m r̄ r̄ᵀ, last column m r̄ (positive sign, erratum
        ``2.38-pseudo-inertia``), corner m.
        """
        m, c, inertia = self.mass, sp.Matrix(self.com), sp.Matrix(self.inertia)
        second = inertia.trace() / 2 * sp.eye(3) - inertia + m * c * c.T
        top = second.row_join(m * c)
        return sp.ImmutableMatrix(top.col_join((m * c.T).row_join(sp.Matrix([[m]]))))


@dataclass(frozen=True)
class SerialChain:
    """A serial arm: DH table, link inertias, gravity and drives.

    Parameters
    ----------
    rows : sequence of DHRow
        One row per joint, base to tip.
    links : sequence of LinkInertia
        Inertial parameters of link i in DH frame i (same length as ``rows``).
    convention : {"standard", "modified"}
        ``"standard"``: T_i^{i-1} = Rz(θ_i) Dz(d_i) Dx(a_i) Rx(α_i) (Table 2.1, eqs. A.1-A.3);
        ``"modified"``: T_i^{i-1} = Rx(α_{i-1}) Dx(a_{i-1}) Rz(θ_i) Dz(d_i) (eqs. 2.1-2.2).
    gravity : 3 numbers or expressions
        Gravitational acceleration in the base frame, [m/s²]; default (0, 0, -g0).
    gear_ratio, rotor_inertia, viscous_friction, coulomb_friction : sequences, optional
        Drives N_i, motor rotor inertias J_m,i [kg·m²], motor-side viscous f_v,i
        [N·m·s/rad] and dry f_c,i [N·m] (eqs. A.43, A.45); omitted: no drive terms.
    """

    rows: Sequence[DHRow]
    links: Sequence[LinkInertia]
    convention: Literal["standard", "modified"] = "standard"
    gravity: Any = None
    gear_ratio: Sequence[Any] | None = None
    rotor_inertia: Sequence[Any] | None = None
    viscous_friction: Sequence[Any] | None = None
    coulomb_friction: Sequence[Any] | None = None

    def __post_init__(self) -> None:
        for name, kind in (("rows", DHRow), ("links", LinkInertia)):
            value = getattr(self, name)
            if not isinstance(value, list | tuple) or not all(isinstance(x, kind) for x in value):
                raise ParameterError(
                    f"SerialChain.{name} must be a list or tuple of {kind.__name__}, got {value!r:.80}"
                )
        n = len(self.rows)
        if n == 0 or len(self.links) != n:
            raise ParameterError(
                f"SerialChain needs one LinkInertia per DHRow, got {n} rows and {len(self.links)} links"
            )
        check_limit("chain_joints", n, f"a SerialChain of {n} joints")
        if self.convention not in ("standard", "modified"):
            raise ParameterError(f"convention must be 'standard' or 'modified', got {self.convention!r}")
        object.__setattr__(self, "rows", tuple(self.rows))
        object.__setattr__(self, "links", tuple(self.links))
        g = (0, 0, -sp.Symbol("g0", positive=True)) if self.gravity is None else self.gravity
        gm = _sym_matrix(g, "gravity")
        if gm.shape != (3, 1):
            raise ParameterError(f"gravity must have 3 entries, got {gm.shape}")
        object.__setattr__(self, "gravity", sp.ImmutableMatrix(gm))
        for name in ("gear_ratio", "rotor_inertia", "viscous_friction", "coulomb_friction"):
            value = getattr(self, name)
            if value is not None:
                if not isinstance(value, list | tuple | np.ndarray) or len(value) != n:
                    got = len(value) if isinstance(value, list | tuple | np.ndarray) else repr(value)
                    raise ParameterError(f"{name} needs {n} entries (one per joint), got {got}")
                object.__setattr__(self, name, tuple(_sym(v, f"{name}[{i}]") for i, v in enumerate(value)))

    @property
    def dof(self) -> int:
        """Number of joints n."""
        return len(self.rows)


# --------------------------------------------------------------------------------------------
# Simplification: one canonical form for zero tests, a readable one for display, both cached.


def _angles(expr: Any) -> set[Any]:
    return {f.args[0] for f in expr.atoms(sp.sin, sp.cos)}


@cache
def _canonical(expr: Any) -> Any:
    """Expand sin/cos of sums and reduce sin² = 1 - cos²: a polynomial normal form."""
    e = sp.expand(sp.expand_trig(sp.sympify(expr)))
    for _ in range(8):
        squares = [p for p in e.atoms(sp.Pow) if isinstance(p.base, sp.sin) and p.exp >= 2]
        if not squares:
            break
        e = sp.expand(
            e.xreplace({p: (1 - sp.cos(p.base.args[0]) ** 2) * p.base ** (p.exp - 2) for p in squares})
        )
    return sp.expand(sp.cancel(e)) if e.has(sp.Pow) and any(p.exp < 0 for p in e.atoms(sp.Pow)) else e


def _numerically_nonzero(expr: Any) -> bool:
    """Return True if ``expr`` is visibly non-zero at a fixed pseudo-random point (a proof of ≠ 0)."""
    free = sorted(expr.free_symbols, key=lambda s: s.name)
    rng = np.random.default_rng(1234)
    point = {s: sp.Float(rng.uniform(0.3, 1.3)) for s in free}
    try:
        value = complex(expr.xreplace(point).evalf(30))
    except (TypeError, ValueError):
        return False
    return bool(abs(value) > 1e-12)


def _polynomial_trig(expr: Any) -> bool:
    return not expr.has(sp.asin, sp.acos, sp.atan, sp.atan2) and not any(
        p.exp.is_Rational and not p.exp.is_Integer for p in expr.atoms(sp.Pow)
    )


def simplify(expr: Any) -> Any:
    """Readable simplified form of an expression or matrix (cached): trig sums folded, factored.

    Parameters
    ----------
    expr : sympy expression or matrix
        sin/cos of the joint angles are folded back into C12, S12 form; expressions with roots
        or inverse trigonometric functions are only expanded. Matrices entry by entry.
    """
    if isinstance(expr, sp.MatrixBase | list | tuple | np.ndarray):
        m = _sym_matrix(expr, "simplify's argument")
        return sp.ImmutableMatrix(m.shape[0], m.shape[1], [_simplify_scalar(x) for x in m])
    return _simplify_scalar(_sym(expr, "simplify's argument"))


@cache
def _simplify_scalar(expr: Any) -> Any:
    if not _polynomial_trig(expr):
        return expr if _numerically_nonzero(expr) else _canonical(expr)
    e = _canonical(expr)
    if e == 0:
        return sp.Integer(0)
    if not _angles(e):
        return sp.factor(e)
    return sp.trigsimp(e)


def is_zero(expr: Any) -> bool:
    """Return True if ``expr`` vanishes identically (canonical trigonometric polynomial form).

    A non-zero value at a fixed random point proves ≠ 0 first (fast path).
    """
    expr = _sym(expr, "is_zero's argument")
    if _numerically_nonzero(expr):
        return False
    return bool(_canonical(expr) == 0)


def _simplify_matrix(m: Any) -> Any:
    return sp.ImmutableMatrix(m.shape[0], m.shape[1], [_simplify_scalar(sp.sympify(x)) for x in m])


def _rz(t: Any) -> Any:
    return sp.Matrix(
        [[sp.cos(t), -sp.sin(t), 0, 0], [sp.sin(t), sp.cos(t), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    )


def _rx(t: Any) -> Any:
    return sp.Matrix(
        [[1, 0, 0, 0], [0, sp.cos(t), -sp.sin(t), 0], [0, sp.sin(t), sp.cos(t), 0], [0, 0, 0, 1]]
    )


def _trans(x: Any = 0, y: Any = 0, z: Any = 0) -> Any:
    return sp.Matrix([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])


def dh_matrix(theta: Any, d: Any, a: Any, alpha: Any, convention: str = "standard") -> Any:
    """T_i^{i-1} of one DH link as a 4x4 SymPy matrix (standard, or modified eq. 2.1-2.2)."""
    if convention == "modified":
        return _rx(alpha) * _trans(x=a) * _rz(theta) * _trans(z=d)
    return _rz(theta) * _trans(z=d) * _trans(x=a) * _rx(alpha)


def _vee(w: Any) -> Any:
    return sp.Matrix([w[2, 1], w[0, 2], w[1, 0]])


class Derivation:
    """The symbolic model of a :class:`SerialChain` (see the module docstring).

    Attributes are computed on first access and kept (each simplified once). Indices of
    ``U``, ``U3`` and ``christoffel`` are 1-based as in the thesis.

    Attributes
    ----------
    chain : SerialChain
        The arm.
    q, qd, qdd : tuple of sympy.Symbol
        Joint positions q1..qn, velocities qd1..qdn, accelerations qdd1..qddn.
    """

    def __init__(self, chain: SerialChain, *, simplified: bool = True) -> None:
        if not isinstance(chain, SerialChain):
            raise ParameterError(
                f"a Derivation needs a SerialChain (e.g. thesis_chain()), got {type(chain).__name__}"
            )
        self.chain = chain
        n = chain.dof
        self.q = tuple(sp.Symbol(f"q{i}", real=True) for i in range(1, n + 1))
        self.qd = tuple(sp.Symbol(f"qd{i}", real=True) for i in range(1, n + 1))
        self.qdd = tuple(sp.Symbol(f"qdd{i}", real=True) for i in range(1, n + 1))
        self._simp: Callable[[Any], Any] = _simplify_matrix if simplified else sp.ImmutableMatrix
        self._scalar: Callable[[Any], Any] = simplify if simplified else sp.sympify

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.chain.dof

    @cached_property
    def link_transforms(self) -> tuple[Any, ...]:
        """T_i^{i-1}, i = 1..n, 4x4 each."""
        out = []
        for row, qi in zip(self.chain.rows, self.q, strict=True):
            theta = row.theta + qi if row.joint == "revolute" else row.theta
            d = row.d + qi if row.joint == "prismatic" else row.d
            out.append(self._simp(dh_matrix(theta, d, row.a, row.alpha, self.chain.convention)))
        return tuple(out)

    @cached_property
    def transforms(self) -> tuple[Any, ...]:
        """T_i^0 = T_1^0 T_2^1 ... T_i^{i-1}, i = 1..n (eq. 2.3)."""
        out, T = [], sp.eye(4)
        for A in self.link_transforms:
            T = self._simp(T * A)
            out.append(T)
        return tuple(out)

    def transform(self, a: int, b: int) -> Any:
        """T_b^a, frame b in frame a (0 ≤ a ≤ b ≤ n): the product of links a+1..b."""
        if (
            not all(isinstance(x, int) and not isinstance(x, bool) for x in (a, b))
            or not 0 <= a <= b <= self.n
        ):
            raise ParameterError(f"T_b^a needs 0 <= a <= b <= {self.n}, got a={a}, b={b}")
        T = sp.eye(4)
        for A in self.link_transforms[a:b]:
            T = T * A
        return self._simp(T)

    def premultiplier(self, j: int) -> Any:
        """Q_j of joint j (eqs. 2.25, 2.32): revolute or prismatic."""
        if isinstance(j, bool) or not isinstance(j, int) or not 1 <= j <= self.n:
            raise ParameterError(f"Q_j needs a joint 1 <= j <= {self.n}, got {j!r}")
        return Q_REVOLUTE if self.chain.rows[j - 1].joint == "revolute" else Q_PRISMATIC

    @cached_property
    def U(self) -> dict[tuple[int, int], Any]:
        """U_ij = ∂T_i^0/∂q_j for 1 ≤ i, j ≤ n (zero for j > i), eq. (2.28)."""
        zero = sp.zeros(4, 4)
        return {
            (i, j): self._simp(self.transforms[i - 1].diff(self.q[j - 1]))
            if j <= i
            else sp.ImmutableMatrix(zero)
            for i in range(1, self.n + 1)
            for j in range(1, self.n + 1)
        }

    @cached_property
    def U3(self) -> dict[tuple[int, int, int], Any]:
        """U_ijk = ∂U_ij/∂q_k for 1 ≤ i, j, k ≤ n, eq. (2.33)."""
        return {
            (i, j, k): self._simp(self.U[i, j].diff(self.q[k - 1]))
            for i, j, k in itertools.product(range(1, self.n + 1), repeat=3)
        }

    @cached_property
    def pseudo_inertia(self) -> tuple[Any, ...]:
        """J_i, 4x4, in link frame i (eq. 2.38 corrected; A.39-A.41 for the thesis arm)."""
        return tuple(self._simp(link.pseudo_inertia) for link in self.chain.links)

    @cached_property
    def D(self) -> Any:
        """Link inertia matrix by the trace formula, D_jk = Σ_{i≥max(j,k)} Tr(U_ij J_i U_ikᵀ)."""
        n = self.n
        D = sp.zeros(n, n)
        for j, k in itertools.product(range(1, n + 1), repeat=2):
            if k < j:
                D[j - 1, k - 1] = D[k - 1, j - 1]
                continue
            D[j - 1, k - 1] = sum(
                (
                    (self.U[i, j] * self.pseudo_inertia[i - 1] * self.U[i, k].T).trace()
                    for i in range(k, n + 1)
                ),
                sp.Integer(0),
            )
        return self._simp(D)

    @cached_property
    def com_positions(self) -> tuple[Any, ...]:
        """Centre of mass of each link in the base frame, r_ci = T_i^0 r̄_i (3x1)."""
        return tuple(
            sp.ImmutableMatrix((T * sp.Matrix(link.com).col_join(sp.Matrix([1])))[:3, 0])
            for T, link in zip(self.transforms, self.chain.links, strict=True)
        )

    @cached_property
    def D_jacobian(self) -> Any:
        """Link inertia matrix by eq. (2.39): Σ m_i J_viᵀ J_vi + J_ωiᵀ R_i I_i R_iᵀ J_ωi."""
        n, q = self.n, sp.Matrix(self.q)
        D = sp.zeros(n, n)
        for T, link, p in zip(self.transforms, self.chain.links, self.com_positions, strict=True):
            R = T[:3, :3]
            Jv = sp.Matrix(p).jacobian(q)
            Jw = sp.Matrix.hstack(*(_vee(R.diff(qj) * R.T) for qj in self.q))
            D += link.mass * Jv.T * Jv + Jw.T * R * sp.Matrix(link.inertia) * R.T * Jw
        return self._simp(D)

    @cached_property
    def christoffel(self) -> dict[tuple[int, int, int], Any]:
        """c_ijk = ½ (∂d_kj/∂q_i + ∂d_ki/∂q_j - ∂d_ij/∂q_k), eq. (2.48), 1-based."""
        D, q = self.D, self.q
        return {
            (i, j, k): self._scalar(
                (
                    D[k - 1, j - 1].diff(q[i - 1])
                    + D[k - 1, i - 1].diff(q[j - 1])
                    - D[i - 1, j - 1].diff(q[k - 1])
                )
                / 2
            )
            for i, j, k in itertools.product(range(1, self.n + 1), repeat=3)
        }

    @cached_property
    def h(self) -> Any:
        """Centrifugal and Coriolis vector, h_k = Σ_ij c_ijk q̇_i q̇_j (eq. 2.50), n x 1."""
        n = self.n
        rng = range(1, n + 1)
        return self._simp(
            sp.Matrix(
                [
                    sum(
                        (
                            self.christoffel[i, j, k] * self.qd[i - 1] * self.qd[j - 1]
                            for i in rng
                            for j in rng
                        ),
                        0,
                    )
                    for k in rng
                ]
            )
        )

    @cached_property
    def potential(self) -> Any:
        """Potential energy P = -Σ m_i gᵀ r_ci (eq. 2.41-2.42 corrected) in [J]."""
        g = sp.Matrix(self.chain.gravity)
        return self._scalar(
            -sum(
                (
                    link.mass * (g.T * p)[0, 0]
                    for link, p in zip(self.chain.links, self.com_positions, strict=True)
                ),
                sp.Integer(0),
            )
        )

    @cached_property
    def g(self) -> Any:
        """Generalised gravity g(q) = ∂P/∂q, n x 1 (eq. 2.50's ∂P/∂q_k)."""
        return self._simp(sp.Matrix([self.potential.diff(qi) for qi in self.q]))

    @cached_property
    def motor_inertia(self) -> Any:
        """diag(N_i² J_m,i) (eq. A.43 corrected, erratum ``A.43-symbols``); zero without drives."""
        c = self.chain
        if c.gear_ratio is None or c.rotor_inertia is None:
            return sp.ImmutableMatrix(sp.zeros(self.n, self.n))
        return sp.ImmutableMatrix(
            sp.diag(*(n**2 * j for n, j in zip(c.gear_ratio, c.rotor_inertia, strict=True)))
        )

    @cached_property
    def friction(self) -> Any:
        """f(q̇) = N_i² f_v,i q̇_i + N_i f_c,i sign(q̇_i) (eq. A.45 corrected), n x 1."""
        c = self.chain
        n_ = c.gear_ratio or (1,) * self.n
        fv = c.viscous_friction or (0,) * self.n
        fc = c.coulomb_friction or (0,) * self.n
        return sp.ImmutableMatrix(
            [N**2 * v * w + N * f * sp.sign(w) for N, v, f, w in zip(n_, fv, fc, self.qd, strict=True)]
        )

    @cached_property
    def tau(self) -> Any:
        """Joint efforts of eq. (2.51): (D + N²J) q̈ + h + f + g, n x 1."""
        return sp.ImmutableMatrix(
            (self.D + self.motor_inertia) * sp.Matrix(self.qdd) + self.h + self.friction + self.g
        )

    def euler_lagrange(self) -> Any:
        """d/dt ∂L/∂q̇ - ∂L/∂q with L = ½ q̇ᵀ D q̇ - P (eqs. 2.43-2.45), n x 1, simplified.

        Equals ``D q̈ + h + g`` (eq. 2.50); computed independently of the Christoffel symbols.
        """
        t = sp.Symbol("t", real=True)
        fq = [sp.Function(f"x{i}")(t) for i in range(1, self.n + 1)]
        to_t = {
            **dict(zip(self.q, fq, strict=True)),
            **{v: f.diff(t) for v, f in zip(self.qd, fq, strict=True)},
        }
        back: dict[Any, Any] = {}
        for qdi, qddi, f in zip(self.qd, self.qdd, fq, strict=True):
            back[f.diff(t, 2)] = qddi
            back[f.diff(t)] = qdi
        qd = sp.Matrix(self.qd)
        L = (qd.T * self.D * qd)[0, 0] / 2 - self.potential
        rows = []
        for qi, qdi in zip(self.q, self.qd, strict=True):
            dt = L.diff(qdi).xreplace(to_t).diff(t)
            rows.append(
                dt.subs(back).xreplace({f: qj for f, qj in zip(fq, self.q, strict=True)}) - L.diff(qi)
            )
        return self._simp(sp.Matrix(rows))

    def symbols(self) -> tuple[Any, ...]:
        """Free parameter symbols of the model (not q, q̇, q̈), sorted by name."""
        exprs = [self.tau, *self.transforms]
        free: set[Any] = set().union(*(e.free_symbols for e in exprs))
        return tuple(sorted(free - set(self.q) - set(self.qd) - set(self.qdd), key=lambda s: s.name))

    def lambdify(self, expr: Any) -> Callable[..., Array]:
        """Vectorised NumPy function of a derived matrix or scalar.

        Parameters
        ----------
        expr : str or sympy expression or matrix
            An attribute name (``"D"``, ``"tau"``, ``"transforms"`` ...) or any expression in
            q, q̇, q̈ and the parameters.

        Returns
        -------
        callable
            ``f(q, qd=None, qdd=None, **params)``: ``q`` of shape ``(..., n)`` (and ``qd``,
            ``qdd`` alike when the expression uses them), parameters by symbol name as floats;
            returns ``(..., r, c)`` for a matrix (``(..., r)`` for a column), ``(...)`` for a
            scalar. Missing parameters raise :class:`ParameterError`.
        """
        if isinstance(expr, str):
            if expr not in _QUANTITIES:
                raise ParameterError(f"lambdify: unknown quantity {expr!r}; choose one of {_QUANTITIES}")
            value = getattr(self, expr)
        elif isinstance(expr, sp.MatrixBase | list | np.ndarray):
            value = _sym_matrix(expr, "lambdify's expression")
        elif isinstance(expr, sp.NDimArray):
            value = expr
        else:
            value = _sym(expr, "lambdify's expression")
        if isinstance(value, tuple):
            value = sp.Array([sp.Array(m.tolist()) for m in value])
        shape = tuple(value.shape) if hasattr(value, "shape") else ()
        column = len(shape) == 2 and shape[1] == 1
        entries = list(sp.Array(value).reshape(int(np.prod(shape)))) if shape else [value]
        free: set[Any] = set().union(*(sp.sympify(e).free_symbols for e in entries))
        params = tuple(sorted(free - set(self.q) - set(self.qd) - set(self.qdd), key=lambda s: s.name))
        fn = sp.lambdify((*self.q, *self.qd, *self.qdd, *params), entries, modules="numpy")
        n = self.n

        def evaluate(q: Any, qd: Any = None, qdd: Any = None, **values: float) -> Array:
            missing = [s.name for s in params if s.name not in values]
            if missing:
                raise ParameterError(f"missing parameter values {missing}; pass them by name, e.g. l1=0.5")
            bad = {k: v for k, v in values.items() if not is_finite_number(v)}
            if bad:
                raise ParameterError(f"parameter values must be finite real numbers, got {bad}")
            qa = _joint_values(q, "q", n)
            va, aa = (
                np.zeros_like(qa) if x is None else _joint_values(x, name, n)
                for x, name in ((qd, "qd"), (qdd, "qdd"))
            )
            try:
                va, aa = np.broadcast_to(va, qa.shape), np.broadcast_to(aa, qa.shape)
            except ValueError as e:
                raise ParameterError(
                    f"qd and qdd must broadcast to q's shape {qa.shape}, got {va.shape} and {aa.shape}"
                ) from e
            args = [*np.moveaxis(qa, -1, 0), *np.moveaxis(va, -1, 0), *np.moveaxis(aa, -1, 0)]
            out = fn(*args, *(float(values[s.name]) for s in params))
            stacked = np.stack(
                [np.broadcast_to(np.asarray(x, dtype=np.float64), qa.shape[:-1]) for x in out], axis=-1
            )
            if not shape:
                return stacked[..., 0]
            full = stacked.reshape((*qa.shape[:-1], *shape))
            return full[..., 0] if column else full

        return evaluate


def _joint_values(x: Any, name: str, n: int) -> Array:
    """``x`` as a finite float array of shape ``(..., n)`` (ParameterError otherwise)."""
    try:
        return as_joint_array(x, name, n=n)
    except StateError as e:
        raise ParameterError(str(e)) from e


_QUANTITIES = (
    "link_transforms",
    "transforms",
    "pseudo_inertia",
    "D",
    "D_jacobian",
    "com_positions",
    "h",
    "potential",
    "g",
    "motor_inertia",
    "friction",
    "tau",
)
"""Attributes of a :class:`Derivation` that :meth:`Derivation.lambdify` takes by name."""


def derive(chain: SerialChain, *, simplified: bool = True) -> Derivation:
    """Return the symbolic model of ``chain`` (attributes computed on first access).

    Parameters
    ----------
    chain : SerialChain
        DH table, link inertias, gravity and drives.
    simplified : bool
        Simplify every entry (cached); ``False`` keeps raw products (faster for numeric
        chains that are only lambdified).
    """
    return Derivation(chain, simplified=simplified)


def thesis_symbols() -> dict[str, Any]:
    """Symbols of the thesis arm by :class:`~scara_pin.ScaraParameters` field name.

    Lengths, masses, gravity, gear ratios and rotor inertias are positive; friction
    coefficients non-negative. Keys: l1, l2, d3_offset, m1, m2, m3, g0, N1-N3, J1-J3
    (rotor inertias), fv1-fv3, fc1-fc3.
    """
    pos = {name: sp.Symbol(name, positive=True) for name in ("l1", "l2", "d3_offset", "m1", "m2", "m3", "g0")}
    for i in (1, 2, 3):
        pos[f"N{i}"] = sp.Symbol(f"N{i}", positive=True)
        pos[f"J{i}"] = sp.Symbol(f"J{i}", positive=True)
        pos[f"fv{i}"] = sp.Symbol(f"fv{i}", nonnegative=True)
        pos[f"fc{i}"] = sp.Symbol(f"fc{i}", nonnegative=True)
    return pos


def thesis_chain() -> SerialChain:
    """Return the thesis RRP SCARA arm with symbolic parameters (Table 2.1, eqs. A.39-A.46).

    Standard DH rows (θ1, 0, l1, 0), (θ2, 0, l2, 0), (0, d3_offset + Δd3, 0, 0); links 1-2
    uniform rods ending at their DH frame, link 3 a point mass at frame 3; gravity -g0 along
    z; drives N_i, J_i, f_v,i, f_c,i.
    """
    s = thesis_symbols()
    rows = (
        DHRow("revolute", a=s["l1"]),
        DHRow("revolute", a=s["l2"]),
        DHRow("prismatic", d=s["d3_offset"]),
    )
    links = (LinkInertia.rod(s["m1"], s["l1"]), LinkInertia.rod(s["m2"], s["l2"]), LinkInertia.point(s["m3"]))
    return SerialChain(
        rows,
        links,
        gravity=(0, 0, -s["g0"]),
        gear_ratio=[s[f"N{i}"] for i in (1, 2, 3)],
        rotor_inertia=[s[f"J{i}"] for i in (1, 2, 3)],
        viscous_friction=[s[f"fv{i}"] for i in (1, 2, 3)],
        coulomb_friction=[s[f"fc{i}"] for i in (1, 2, 3)],
    )


# --------------------------------------------------------------------------------------------
# Comparison of a printed (or hand-derived) matrix with a derived one.


@dataclass(frozen=True)
class EntryComparison:
    """One entry of a :class:`Comparison`.

    Attributes
    ----------
    index : tuple of int
        1-based entry index ((row, column) for a matrix, () for a scalar).
    printed, derived, difference : sympy expression
        The two values and the simplified printed - derived.
    zero : bool
        True if the difference vanishes identically.
    hidden_when : tuple of str
        Parameter equalities under which a non-zero difference vanishes, e.g. ``"m2 = m3"``;
        each item is one sufficient set (``"l1 = l2, alpha = 0"`` for a pair).
    """

    index: Index
    printed: Any
    derived: Any
    difference: Any
    zero: bool
    hidden_when: tuple[str, ...] = ()


@dataclass(frozen=True)
class Comparison:
    """Per-entry report of :func:`compare`."""

    entries: tuple[EntryComparison, ...] = field(default_factory=tuple)

    @property
    def equal(self) -> bool:
        """True if every entry agrees."""
        return all(e.zero for e in self.entries)

    @property
    def differing(self) -> tuple[Index, ...]:
        """1-based indices of the entries that differ."""
        return tuple(e.index for e in self.entries if not e.zero)

    def _rebuild(self, attr: str) -> Any:
        idx = [e.index for e in self.entries]
        if not idx or len(idx[0]) != 2:
            return getattr(self.entries[0], attr) if len(self.entries) == 1 else None
        rows, cols = max(i[0] for i in idx), max(i[1] for i in idx)
        values = {e.index: getattr(e, attr) for e in self.entries}
        return sp.Matrix(rows, cols, lambda r, c: values[r + 1, c + 1])

    @property
    def printed(self) -> Any:
        """The printed matrix (or scalar) rebuilt from the entries."""
        return self._rebuild("printed")

    @property
    def derived(self) -> Any:
        """The derived matrix (or scalar) rebuilt from the entries."""
        return self._rebuild("derived")

    def __getitem__(self, index: Index) -> EntryComparison:
        for e in self.entries:
            if e.index == tuple(index):
                return e
        raise KeyError(index)

    def markdown(self) -> str:
        """Markdown table of the differing entries (or a one-line 'all equal')."""
        if self.equal:
            return f"all {len(self.entries)} entries equal\n"
        rows = ["| entry | printed − derived | hidden when |", "|---|---|---|"]
        for e in self.entries:
            if not e.zero:
                hidden = "; ".join(e.hidden_when) or "never"
                rows.append(f"| {list(e.index)} | `{sp.sstr(e.difference)}` | {hidden} |")
        return "\n".join(rows) + "\n"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict: per differing entry the difference and the hiding equalities."""
        return {
            "equal": self.equal,
            "entries": len(self.entries),
            "differing": [
                {
                    "index": list(e.index),
                    "printed": sp.sstr(e.printed),
                    "derived": sp.sstr(e.derived),
                    "difference": sp.sstr(e.difference),
                    "hidden_when": list(e.hidden_when),
                }
                for e in self.entries
                if not e.zero
            ],
        }


def _hiding_candidates(expr: Any, variables: set[Any], ones: set[Any]) -> list[tuple[str, dict[Any, Any]]]:
    syms = sorted(expr.free_symbols - variables, key=lambda s: s.name)
    out: list[tuple[str, dict[Any, Any]]] = []
    for a, b in itertools.combinations(syms, 2):
        if a.name.rstrip("0123456789") == b.name.rstrip("0123456789"):  # same kind: l1 = l2, m2 = m3
            out.append((f"{a} = {b}", {a: b}))
    for s in syms:
        if not s.is_positive:
            out.append((f"{s} = 0", {s: sp.Integer(0)}))
        if s in ones:
            out.append((f"{s} = 1", {s: sp.Integer(1)}))
    return out


def _hidden_when(diff: Any, variables: set[Any], ones: set[Any], index: Index) -> tuple[str, ...]:
    single = _hiding_candidates(diff, variables, ones)
    tries = len(single) * (len(single) + 1) // 2
    check_limit("hiding_checks", tries, f"compare's search for equalities hiding entry {list(index)}")
    found = tuple(name for name, sub in single if is_zero(diff.xreplace(sub)))
    if found:
        return found
    pairs = []
    for (n1, s1), (n2, s2) in itertools.combinations(single, 2):
        if set(s1) & set(s2) or set(s1.values()) & set(s2) or set(s2.values()) & set(s1):
            continue
        if is_zero(diff.xreplace(s1).xreplace(s2)):
            pairs.append(f"{n1}, {n2}")
    return tuple(pairs)


def _value(value: Any, what: str) -> Any:
    """Return a scalar, matrix or N-dimensional array input, its entries checked (text parsed)."""
    if isinstance(value, str):
        value = parse(value, what=what)
    if isinstance(value, sp.NDimArray):
        for e in sp.flatten(value.tolist()):
            _checked(e, f"an entry of {what}", e)
        return value
    if isinstance(value, sp.MatrixBase | list | tuple | np.ndarray):
        return _sym_matrix(value, what)
    return _sym(value, what)


def _entries(value: Any, what: str) -> list[tuple[Index, Any]]:
    v = _value(value, what)
    if isinstance(v, sp.MatrixBase):
        return [((r + 1, c + 1), v[r, c]) for r in range(v.rows) for c in range(v.cols)]
    if isinstance(v, sp.NDimArray):
        return [
            (tuple(i + 1 for i in idx), v[idx]) for idx in itertools.product(*(range(s) for s in v.shape))
        ]
    return [((), v)]


def compare(
    printed: Any,
    derived: Any,
    *,
    variables: Iterable[Any] = (),
    ones: Iterable[Any] = (),
    substitutions: Mapping[Any, Any] | None = None,
) -> Comparison:
    """Compare a printed (or hand-derived) matrix with a derived one, entry by entry.

    Parameters
    ----------
    printed, derived : sympy matrix, nested list, scalar expression or text
        Same shape. Use the derivation's symbols (q1.., qd1.., parameters) in ``printed``.
        Text is read by :func:`parse` (never evaluated as Python).
    variables : iterable of sympy.Symbol or str
        Symbols (or their names) that are not parameters (joint variables); never used in
        hiding equalities. Symbols named ``q<k>``, ``qd<k>``, ``qdd<k>`` are always variables.
    ones : iterable of sympy.Symbol or str
        Parameters (or their names) for which ``s = 1`` is a meaningful hiding value (e.g. gear
        ratios).
    substitutions : mapping, optional
        Applied to ``printed`` first (e.g. reading an OCR artefact).

    Returns
    -------
    Comparison
        For each entry: zero or not, the simplified difference and the parameter equalities
        hiding it (pairs ``a = b`` of symbols with the same name stem, such as l1 = l2 or
        m2 = m3; ``s = 0`` for symbols not declared positive; ``s = 1`` for ``ones``), a single
        equality when one suffices, else pairs of them.

    Raises
    ------
    ParameterError
        If the shapes differ, or an input is not a finite expression (NaN, infinities, text
        that is not an expression, objects SymPy cannot read).
    LimitExceededError
        If an entry is too large to expand (``expression_terms``) or has too many candidate
        hiding equalities (``hiding_checks``).
    """
    p_entries, d_entries = _entries(printed, "printed"), _entries(derived, "derived")
    if [i for i, _ in p_entries] != [i for i, _ in d_entries]:
        shapes = [
            max(i, default=()) if i else () for i in ([i for i, _ in p_entries], [i for i, _ in d_entries])
        ]
        raise ParameterError(
            f"printed and derived must have the same shape, got {len(p_entries)} and {len(d_entries)} "
            f"entries (last indices {shapes[0]} and {shapes[1]})"
        )
    if substitutions is not None and not isinstance(substitutions, Mapping):
        raise ParameterError(f"substitutions must be a mapping, got {type(substitutions).__name__}")
    sub = {
        _sym(k, "a substitutions key"): _sym(v, f"substitutions[{k}]")
        for k, v in (substitutions or {}).items()
    }
    one_names, variable_names = _names(ones, "ones"), _names(variables, "variables")
    out = []
    for (idx, p), (_, d) in zip(p_entries, d_entries, strict=True):
        p = p.xreplace(sub) if sub else p
        diff = simplify(p - d)
        free = diff.free_symbols
        var = {s for s in free if s.name in variable_names or _VARIABLE.fullmatch(s.name)}
        zero = bool(diff == 0) or is_zero(diff)
        ones_set = {s for s in free if s.name in one_names}
        hidden = () if zero else _hidden_when(diff, var, ones_set, idx)
        out.append(EntryComparison(idx, p, d, diff, zero, hidden))
    return Comparison(tuple(out))


def _names(symbols: Iterable[Any], what: str) -> set[str]:
    """Names of compare's ``variables`` or ``ones``: symbols, or their names as text."""
    if isinstance(symbols, str | sp.Basic):
        symbols = [symbols]
    out = set()
    for s in symbols:
        if isinstance(s, sp.Symbol):
            out.add(s.name)
        elif isinstance(s, str) and s.isidentifier():
            out.add(s)
        else:
            raise ParameterError(
                f"{what} must hold SymPy symbols or their names, got {type(s).__name__}: {s!r:.80}"
            )
    return out


# --------------------------------------------------------------------------------------------
# Export.


def to_latex(value: Any, name: str | None = None) -> str:
    """LaTeX of a derived matrix or expression, ``name = ...`` when a name is given."""
    body = sp.latex(_value(value, "to_latex's value"))
    return f"{name} = {body}" if name else body


def to_markdown(value: Any, name: str | None = None) -> str:
    """Markdown table of a matrix (entries as inline code), or one inline expression."""
    v = _value(value, "to_markdown's value")
    title = f"**{name}**\n\n" if name else ""
    if not isinstance(v, sp.MatrixBase):
        return f"{title}`{sp.sstr(v)}`\n"
    head = "| | " + " | ".join(str(c + 1) for c in range(v.cols)) + " |"
    sep = "|---" * (v.cols + 1) + "|"
    rows = [
        f"| **{r + 1}** | " + " | ".join(f"`{sp.sstr(v[r, c])}`" for c in range(v.cols)) + " |"
        for r in range(v.rows)
    ]
    return title + "\n".join([head, sep, *rows]) + "\n"


# --------------------------------------------------------------------------------------------
# URDF of a chain, for cross-checks against Pinocchio.


def _number(value: Any, values: Mapping[str, float], what: str) -> float:
    expr = _sym(value, what)
    expr = expr.xreplace({s: sp.Float(values[s.name]) for s in expr.free_symbols if s.name in values})
    if expr.free_symbols:
        raise ParameterError(f"{what} = {value} needs values for {sorted(map(str, expr.free_symbols))}")
    if expr.has(*_NON_FINITE):
        raise ParameterError(f"{what} = {value} is not finite at these values ({expr})")
    try:
        x = float(expr)
    except TypeError as e:
        raise ParameterError(f"{what} = {value} is not a real number at these values: {expr}") from e
    if not math.isfinite(x):
        raise ParameterError(f"{what} = {value} is not finite at these values ({x})")
    return x


def _fmt(x: float) -> str:
    return repr(float(x))


def urdf_from_chain(chain: SerialChain, values: Mapping[str, float], *, name: str = "dh_chain") -> str:
    """URDF text of ``chain`` with its symbols set to ``values`` (by symbol name).

    One URDF link per DH link, placed at its joint axis, joint axes +z: for the standard
    convention joint i's origin in link i-1 is Dx(a_{i-1}) Rx(α_{i-1}) Rz(θ_i) Dz(d_i) and link
    i's inertia, given in DH frame i, is moved by Dx(a_i) Rx(α_i); for the modified convention
    link i is DH frame i and joint i's origin is Rx(α_{i-1}) Dx(a_{i-1}) Rz(θ_i) Dz(d_i). Joint
    limits are wide and effort/velocity large: the file is for dynamics cross-checks (drives,
    friction and gravity are not URDF data; set them in the Pinocchio model).

    Raises
    ------
    ParameterError
        If a symbol of the chain has no value, a value is not a finite real number, an entry
        is not finite at these values, or ``name`` is not a plain robot name.
    """
    if not isinstance(chain, SerialChain):
        raise ParameterError(f"urdf_from_chain needs a SerialChain, got {type(chain).__name__}")
    if not isinstance(values, Mapping):
        raise ParameterError(
            f"values must be a mapping of symbol name to number, got {type(values).__name__}"
        )
    bad = {k: v for k, v in values.items() if not isinstance(k, str) or not is_finite_number(v)}
    if bad:
        raise ParameterError(f"values must map symbol names (str) to finite real numbers, got {bad}")
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z_][\w.-]{0,127}", name):
        raise ParameterError(
            f"name must be a robot name of letters, digits, '_', '.', '-' (at most 128), got {name!r:.80}"
        )
    rpy_of = _rpy
    parts = [f'<robot name="{name}">', '  <link name="link0"/>']
    prev = sp.eye(4)  # placement of frame i-1 (DH) in URDF link i-1
    for i, (row, link) in enumerate(zip(chain.rows, chain.links, strict=True), start=1):
        theta, d = _number(row.theta, values, "theta"), _number(row.d, values, "d")
        a, alpha = _number(row.a, values, "a"), _number(row.alpha, values, "alpha")
        if chain.convention == "standard":
            origin = np.asarray(prev * _rz(theta) * _trans(z=d), dtype=float)
            to_dh = np.asarray(_trans(x=a) * _rx(alpha), dtype=float)
            prev = _trans(x=a) * _rx(alpha)
        else:
            origin = np.asarray(_rx(alpha) * _trans(x=a) * _rz(theta) * _trans(z=d), dtype=float)
            to_dh = np.eye(4)
        com = to_dh @ np.array([*(_number(c, values, "com") for c in link.com), 1.0])
        inertia = [[_number(link.inertia[r, c], values, "inertia") for c in range(3)] for r in range(3)]
        kind = "revolute" if row.joint == "revolute" else "prismatic"
        x, y, z = origin[:3, 3]
        parts += [
            f'  <link name="link{i}">',
            "    <inertial>",
            f'      <origin xyz="{_fmt(com[0])} {_fmt(com[1])} {_fmt(com[2])}" '
            f'rpy="{rpy_of(to_dh[:3, :3])}"/>',
            f'      <mass value="{_fmt(_number(link.mass, values, "mass"))}"/>',
            f'      <inertia ixx="{_fmt(inertia[0][0])}" ixy="{_fmt(inertia[0][1])}" '
            f'ixz="{_fmt(inertia[0][2])}" iyy="{_fmt(inertia[1][1])}" iyz="{_fmt(inertia[1][2])}" '
            f'izz="{_fmt(inertia[2][2])}"/>',
            "    </inertial>",
            "  </link>",
            f'  <joint name="joint{i}" type="{kind}">',
            f'    <parent link="link{i - 1}"/>',
            f'    <child link="link{i}"/>',
            f'    <origin xyz="{_fmt(x)} {_fmt(y)} {_fmt(z)}" rpy="{rpy_of(origin[:3, :3])}"/>',
            '    <axis xyz="0 0 1"/>',
            '    <limit lower="-1000" upper="1000" effort="1e9" velocity="1e9"/>',
            "  </joint>",
        ]
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


def _rpy(R: Any) -> str:
    """URDF roll-pitch-yaw (R = Rz(y) Ry(p) Rx(r)) of a rotation matrix."""
    R = np.asarray(R, dtype=float)
    pitch = float(np.arcsin(-np.clip(R[2, 0], -1.0, 1.0)))
    if abs(abs(R[2, 0]) - 1.0) < 1e-12:
        roll, yaw = 0.0, float(np.arctan2(-R[0, 1], R[1, 1]))
    else:
        roll, yaw = float(np.arctan2(R[2, 1], R[2, 2])), float(np.arctan2(R[1, 0], R[0, 0]))
    return f"{_fmt(roll)} {_fmt(pitch)} {_fmt(yaw)}"
