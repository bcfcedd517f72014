"""Machine-checked audit of the thesis equations: printed (data) vs symbolic derivation.

:func:`audit` parses every :data:`scara_pin.thesis.thesis_equations.EQUATIONS` entry, derives its
counterpart with :mod:`scara_pin.thesis.symbolic` (the thesis arm, or one generic DH link for the
general forms of chapter 2), and compares them entry by entry with
:func:`scara_pin.thesis.symbolic.compare`. An item passes when exactly the entries its ``errata``
map lists differ and every corrected entry equals the derivation. :func:`record_evidence`
says, per :data:`scara_pin.ERRATA` record, whether its symbolic evidence holds. Needs SymPy.
"""

from __future__ import annotations

import ast
import itertools
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any, cast

import sympy as sp

from ..core.exceptions import ParameterError
from .errata import ERRATA, EVIDENCE_Q, EVIDENCE_V
from .parameters import GENERIC_PARAMETERS
from .symbolic import (
    Q_PRISMATIC,
    Q_REVOLUTE,
    Comparison,
    Derivation,
    EntryComparison,
    LinkInertia,
    compare,
    derive,
    dh_matrix,
    parse,
    simplify,
    thesis_chain,
    thesis_symbols,
)
from .thesis_equations import EQUATIONS, OCR_READINGS, PrintedEquation

__all__ = [
    "EVIDENCE_LINK",
    "EVIDENCE_POINT",
    "AuditItem",
    "AuditReport",
    "audit",
    "erratum_size",
    "evidence_values",
    "record_evidence",
    "thesis_derivation",
]

EVIDENCE_LINK = {"th": 0.4, "d": 0.27, "a": 0.45, "al": 0.3}
"""Generic DH link (θ [rad], d [m], a [m], α [rad]) at which link-context errata are sized."""


@cache
def thesis_derivation() -> Derivation:
    """Return the symbolic model of the thesis arm (:func:`~.symbolic.thesis_chain`), cached."""
    return derive(thesis_chain())


EVIDENCE_POINT = (0.1, 0.05, 0.02)
"""Point r_i^i = (x_c, y_c, z_c) [m] of each link at which the velocity errata are sized."""


def _point() -> tuple[Any, ...]:
    return tuple(sp.symbols("xc yc zc", real=True))


@cache
def _link() -> dict[str, Any]:
    th = sp.Symbol("th", real=True)
    d, a, al = sp.Symbol("d", real=True), sp.Symbol("a", real=True), sp.Symbol("al", real=True)
    std = sp.ImmutableMatrix(dh_matrix(th, d, a, al))
    m = sp.Symbol("m", positive=True)
    xb, yb, zb = sp.symbols("xb yb zb", real=True)
    ixx, iyy, izz, ixy, ixz, iyz = sp.symbols("Ixx Iyy Izz Ixy Ixz Iyz", real=True)
    origin = sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    c = sp.Matrix([xb, yb, zb])
    about_com = origin - m * ((c.T * c)[0, 0] * sp.eye(3) - c * c.T)
    names: dict[str, Any] = {
        "th": th,
        "d": d,
        "a": a,
        "al": al,
        "Cth": sp.cos(th),
        "Sth": sp.sin(th),
        "Cal": sp.cos(al),
        "Sal": sp.sin(al),
        "m": m,
        "xb": xb,
        "yb": yb,
        "zb": zb,
        "Ixx": ixx,
        "Iyy": iyy,
        "Izz": izz,
        "Ixy": ixy,
        "Ixz": ixz,
        "Iyz": iyz,
    }
    derived = {
        "link": std,
        "link_mod": sp.ImmutableMatrix(dh_matrix(th, d, a, al, "modified")),
        "dlink/dth": std.diff(th),
        "dlink/dd": std.diff(d),
        "pseudo": LinkInertia(m, c, about_com).pseudo_inertia.applyfunc(sp.expand),
    }
    return {"names": names, "derived": derived, "variables": {th}}


@cache
def _thesis_names() -> dict[str, Any]:
    d = thesis_derivation()
    s = thesis_symbols()
    q1, q2, q3 = d.q
    names: dict[str, Any] = dict(s)
    names.update(
        {
            "C1": sp.cos(q1),
            "S1": sp.sin(q1),
            "C2": sp.cos(q2),
            "S2": sp.sin(q2),
            "C12": sp.cos(q1 + q2),
            "S12": sp.sin(q1 + q2),
            "d3": s["d3_offset"] + q3,
            "dth1": d.qd[0],
            "dth2": d.qd[1],
            "dd3": d.qd[2],
            "sgn": sp.sign,
            "l12": sp.Symbol("l12", positive=True),
            "l": sp.Symbol("l", positive=True),
        }
    )
    for i, name in enumerate(("f1", "f2", "f3")):
        names[name] = s[f"fv{i + 1}"]
    for i, name in enumerate(("f4", "f5", "f6")):
        names[name] = s[f"fc{i + 1}"]
    for ocr, reading in OCR_READINGS.items():
        names[ocr] = names[reading]
    return names


def _parse(text: str, names: dict[str, Any]) -> Any:
    if "||" in text:
        out = sp.eye(4)
        for factor in text.split("||"):
            out = out * _parse(factor, names)
        return out
    rows = [[parse(e, names, what="a printed entry") for e in row.split(",")] for row in text.split(";")]
    if len(rows) == 1 and len(rows[0]) == 1:
        return rows[0][0]
    return sp.Matrix(rows)


def _thesis_derived(key: str) -> Any:
    d = thesis_derivation()
    m = re.fullmatch(r"(\w+)\[([\d,]+)\]", key)
    if m:
        name, idx = m.group(1), tuple(int(x) for x in m.group(2).split(","))
        if name == "T":
            return d.link_transforms[idx[0] - 1]
        if name == "T0":
            return d.transforms[idx[0] - 1]
        if name == "Tinv":
            return d.link_transforms[idx[0] - 1].inv().applyfunc(simplify)
        if name == "J":
            return d.pseudo_inertia[idx[0] - 1]
        if name == "U":
            return d.U[cast(tuple[int, int], idx)]
        if name == "U3":
            return d.U3[cast(tuple[int, int, int], idx)]
        if name == "c":
            return sp.Matrix(3, 3, lambda j, k: d.christoffel[idx[0], j + 1, k + 1])
    table: dict[str, Callable[[], Any]] = {
        "R0": lambda: d.transforms[2][:3, :3],
        "P0": lambda: d.transforms[2][:3, 3],
        "D": lambda: d.D,
        "DJ": lambda: (d.D + d.motor_inertia).applyfunc(simplify),
        "MJ": lambda: d.motor_inertia,
        "h": lambda: d.h,
        "g": lambda: d.g,
        "f": lambda: d.friction,
    }
    if key not in table:
        raise ParameterError(f"unknown derived quantity {key!r}")
    return table[key]()


_ALLOWED: tuple[type[ast.AST], ...] = (
    *(ast.Expression, ast.Compare, ast.BoolOp, ast.Name, ast.Constant, ast.Load, ast.Or, ast.And),
    *(ast.LtE, ast.GtE, ast.Lt, ast.Gt, ast.Eq, ast.BinOp, ast.Sub, ast.Add),
)


def _index_tree(text: str, what: str) -> ast.Expression:
    """Return the syntax tree of a condition or index of i, j, k (comparisons, + and -, integers)."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as e:
        raise ParameterError(f"{what} {text[:80]!r} is not readable: {e}") from e
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    consts = [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)]
    if (
        not all(isinstance(n, _ALLOWED) for n in ast.walk(tree))
        or not names <= {"i", "j", "k"}
        or not all(type(c) is int and abs(c) < 1000 for c in consts)
    ):
        raise ParameterError(
            f"{what} {text[:80]!r} uses more than comparisons and sums of i, j, k and integers"
        )
    return tree


def _condition(text: str, values: dict[str, int]) -> bool:
    tree = _index_tree(text, "condition")
    try:
        return bool(eval(compile(tree, "<condition>", "eval"), {"__builtins__": {}}, values))
    except NameError as e:
        raise ParameterError(f"condition {text!r} names an index this quantity lacks: {e}") from e


def _product(text: str, values: dict[str, int]) -> Any:
    """Evaluate a product of T(a,b) and Q(k) factors on the thesis arm (0 for '0')."""
    d = thesis_derivation()
    if text.strip() == "0":
        return sp.zeros(4, 4)
    out = sp.eye(4)
    for name, args in re.findall(r"([TQ])\(([^)]*)\)", text):
        nums = [int(_eval_index(a, values)) for a in args.split(",")]
        if name == "T":
            if nums[0] > nums[1]:
                raise ParameterError(f"T({nums[0]},{nums[1]}) is not a forward chain")
            out = out * d.transform(*nums)
        else:
            out = out * d.premultiplier(nums[0])
    return out.applyfunc(simplify)


def _eval_index(text: str, values: dict[str, int]) -> int:
    tree = _index_tree(text, "index")
    try:
        return int(eval(compile(tree, "<index>", "eval"), {"__builtins__": {}}, values))
    except NameError as e:
        raise ParameterError(f"index {text!r} names an index this quantity lacks: {e}") from e


def _matrix_entry(index: tuple[int, ...], printed: Any, derived: Any) -> EntryComparison:
    diff = (sp.Matrix(printed) - sp.Matrix(derived)).applyfunc(simplify)
    return EntryComparison(index, printed, derived, diff, all(x == 0 for x in diff))


def _cases(text: str, derived: dict[Any, Any]) -> Comparison:
    cases = [c.split(":", 1) for c in text.split("|")]
    entries = []
    for idx in sorted(derived):
        values = dict(zip("ijk", idx, strict=False))
        for number, (cond, formula) in enumerate(cases, 1):
            if _condition(cond, values):
                entries.append(_matrix_entry((*idx, number), _product(formula, values), derived[idx]))
    return Comparison(tuple(entries))


@dataclass(frozen=True)
class AuditItem:
    """The audit of one printed object.

    Attributes
    ----------
    equation : PrintedEquation
        The data entry.
    comparison : Comparison
        Printed vs derived, per entry (per index tuple and case for ``cases`` formulas).
    corrected : Comparison or None
        Corrected vs derived, when the entry has corrections.
    """

    equation: PrintedEquation
    comparison: Comparison
    corrected: Comparison | None

    @property
    def expected(self) -> set[Any]:
        """Entries the data says differ (``{"*"}`` for any)."""
        return set(self.equation.errata)

    @property
    def passed(self) -> bool:
        """Exactly the listed entries differ (any, for ``"*"``) and the corrected form holds."""
        found = set(self.comparison.differing)
        ok = bool(found) if "*" in self.expected else found == self.expected
        return ok and (self.corrected is None or self.corrected.equal)


def _identity(eq: PrintedEquation) -> tuple[Comparison, Comparison | None]:
    d = thesis_derivation()
    s = thesis_symbols()
    q, qd, qdd = sp.Matrix(d.q), sp.Matrix(d.qd), sp.Matrix(d.qdd)
    n = d.n
    D, P = d.D, d.potential
    el = d.euler_lagrange()
    x, y = d.transforms[2][0, 3], d.transforms[2][1, 3]
    r2 = simplify(x**2 + y**2)
    l1, l2 = s["l1"], s["l2"]
    key = eq.printed
    corrected: Any = None

    def dsum(fn: Callable[[int, int, int], Any], k: int) -> Any:
        return sum((fn(i, j, k) * qd[i] * qd[j] for i in range(n) for j in range(n)), sp.Integer(0))

    if key == "product":
        printed, derived = d.transform(0, 1) * d.transform(1, 2) * d.transform(2, 3), d.transforms[2]
    elif key == "pose":
        T = d.transforms[2]
        R = T[:3, :3]
        printed = sp.Matrix([0, 0, 0, 1, *sp.eye(3)])
        derived = sp.Matrix([*T[3, :], *(R.T * R)])
    elif key in ("newton", "partials"):
        yy, yd, ydd, m, g, f = sp.symbols("y yd ydd m g0 f", real=True)
        tt = sp.Symbol("t", real=True)
        if key == "newton":
            L = m * yd**2 / 2 - m * g * yy
            Y = sp.Function("Y")(tt)
            lhs = L.diff(yd).subs(yd, Y.diff(tt)).diff(tt).subs(Y.diff(tt, 2), ydd) - L.diff(yy)
            printed, derived = sp.Matrix([m * ydd - (f - m * g)]), sp.Matrix([lhs - f])
        else:
            K, Pf = sp.Function("K"), sp.Function("P")
            L = K(yd) - Pf(yy)
            printed = sp.Matrix([K(yd).diff(yd), -Pf(yy).diff(yy)])
            derived = sp.Matrix([L.diff(yd), L.diff(yy)])
    elif key == "euler-lagrange":
        printed, derived = el, D * qdd + d.h + d.g
    elif key in ("velocity-of-link-transform", "velocity"):
        r = sp.Matrix([*_point(), 1])
        tt = sp.Symbol("t", real=True)
        fq = [sp.Function(f"x{i}")(tt) for i in range(1, n + 1)]
        back = {f.diff(tt): v for f, v in zip(fq, d.qd, strict=True)}
        back_q = dict(zip(fq, d.q, strict=True))

        def rate(T: Any) -> Any:
            return (T * r).xreplace(dict(zip(d.q, fq, strict=True))).diff(tt).subs(back).xreplace(back_q)

        derived = sp.Matrix.hstack(
            *(sum((d.U[i, j] * qd[j - 1] for j in range(1, i + 1)), sp.zeros(4, 4)) * r for i in (1, 2, 3))
        )
        if key == "velocity":
            printed = sp.Matrix.hstack(*(rate(T) for T in d.transforms))
        else:
            printed = sp.Matrix.hstack(*(rate(T) for T in d.link_transforms))
            corrected = sp.Matrix.hstack(*(rate(T) for T in d.transforms))
    elif key == "chain":
        cols, ders = [], []
        for i, j in itertools.product(range(1, n + 1), repeat=2):
            if j <= i:
                cols.append(
                    d.transform(0, j - 1) * d.link_transforms[j - 1].diff(d.q[j - 1]) * d.transform(j, i)
                )
                ders.append(d.U[i, j])
        printed, derived = sp.Matrix.hstack(*cols), sp.Matrix.hstack(*ders)
    elif key == "jacobian":
        printed, derived = d.D_jacobian, D
    elif key == "potential":
        g = sp.Matrix(d.chain.gravity)
        terms = [link.mass * (g.T * p)[0, 0] for link, p in zip(d.chain.links, d.com_positions, strict=True)]
        printed, derived, corrected = sum(terms), P, -sum(terms)
    elif key == "dL/dqd":
        L = (qd.T * D * qd)[0, 0] / 2 - P
        printed = sp.Matrix([sum(D[k, j] * qd[j] for j in range(n)) for k in range(n)])
        derived = sp.Matrix([L.diff(v) for v in d.qd])
    elif key == "dL/dq":
        L = (qd.T * D * qd)[0, 0] / 2 - P
        printed = sp.Matrix(
            [dsum(lambda i, j, k: D[i, j].diff(q[k]) / 2, k) - P.diff(q[k]) for k in range(n)]
        )
        derived = sp.Matrix([L.diff(v) for v in d.q])
    elif key in ("lagrange-2.46", "lagrange-2.50"):
        inertial = D * qdd
        if key == "lagrange-2.46":
            vel = [dsum(lambda i, j, k: D[k, j].diff(q[i]) - D[i, j].diff(q[k]) / 2, k) for k in range(n)]
            printed = sp.Matrix([inertial[k] + vel[k] - P.diff(q[k]) for k in range(n)])
            corrected = sp.Matrix([inertial[k] + vel[k] + P.diff(q[k]) for k in range(n)])
        else:
            c = d.christoffel
            printed = sp.Matrix(
                [
                    inertial[k] + dsum(lambda i, j, k: c[i + 1, j + 1, k + 1], k) + P.diff(q[k])
                    for k in range(n)
                ]
            )
        derived = el
    elif key == "symmetrise":
        printed = sp.Matrix([dsum(lambda i, j, k: D[k, j].diff(q[i]), k) for k in range(n)])
        derived = sp.Matrix(
            [dsum(lambda i, j, k: (D[k, j].diff(q[i]) + D[k, i].diff(q[j])) / 2, k) for k in range(n)]
        )
    elif key == "christoffel":
        printed, derived = d.h, el - D * qdd - d.g
    elif key == "coriolis-matrix":
        c = d.christoffel
        ckj = sp.Matrix(n, n, lambda k, j: sum(c[i + 1, j + 1, k + 1] * qd[i] for i in range(n)))
        printed, derived = ckj * qd, d.h
    elif key == "motion":
        printed = (D + d.motor_inertia) * qdd + d.h + d.friction + d.g
        derived = el + d.motor_inertia * qdd + d.friction
    elif key == "cosine-law":
        printed, derived = l1**2 + l2**2 - 2 * l1 * l2 * sp.cos(sp.pi - d.q[1]), r2
    elif key == "cosine-law-printed":
        printed, derived = l1**2 + l2**2 - 2 * l1 * l2 * sp.cos(d.q[1]), r2
        corrected = l1**2 + l2**2 + 2 * l1 * l2 * sp.cos(d.q[1])
    elif key == "theta2":
        lsym = _thesis_names()["l"]
        printed, derived = (r2 - l1**2 - l2**2) / (2 * lsym * l2), sp.cos(d.q[1])
        corrected = (r2 - l1**2 - l2**2) / (2 * l1 * l2)
    elif key == "sine-law":
        s2, c2 = sp.sin(d.q[1]), sp.cos(d.q[1])
        printed = sp.Matrix([(l1 + l2 * c2) ** 2 + (l2 * s2) ** 2, sp.sin(sp.pi - d.q[1])])
        derived = sp.Matrix([r2, s2])
    elif key == "theta1":
        s2, c2 = sp.sin(d.q[1]), sp.cos(d.q[1])
        th1 = sp.asin(l2 * s2 / sp.sqrt(r2)) + sp.atan(y / x)
        th1c = sp.atan2(y, x) - sp.atan2(l2 * s2, l1 + l2 * c2)
        printed = sp.Matrix([sp.expand_trig(sp.cos(th1)), sp.expand_trig(sp.sin(th1))])
        corrected = sp.Matrix([sp.expand_trig(sp.cos(th1c)), sp.expand_trig(sp.sin(th1c))])
        derived = sp.Matrix([sp.cos(d.q[0]), sp.sin(d.q[0])])
    else:
        raise ParameterError(f"no identity check named {key!r}")
    cmp = compare(printed, derived)
    return cmp, (None if corrected is None else compare(corrected, derived))


def _audit_item(eq: PrintedEquation) -> AuditItem:
    if eq.kind == "identity":
        return AuditItem(eq, *_identity(eq))
    if eq.context == "link":
        ctx = _link()
        names, derived = ctx["names"], ctx["derived"][eq.derived]
        if eq.kind == "formula":
            left, ref = eq.printed.split("*")
            qm = Q_REVOLUTE if left == "Qr" else Q_PRISMATIC
            src = next(e for e in EQUATIONS if e.number == ref and e.kind == "matrix")
            printed = qm * _parse(src.printed, names)
            corr = eq.corrected.get("*")
            corrected = None if corr is None else compare(qm * ctx["derived"][corr.split("*")[1]], derived)
            return AuditItem(eq, compare(printed, derived, variables=ctx["variables"]), corrected)
    else:
        names = _thesis_names()
        if eq.kind == "cases":
            d = thesis_derivation()
            full = d.U if eq.derived == "U" else d.U3
            corr = eq.corrected.get("*")
            return AuditItem(eq, _cases(eq.printed, full), None if corr is None else _cases(corr, full))
        derived = _thesis_derived(eq.derived)
        if eq.kind == "formula":
            if eq.printed == "modified-chain":
                modified = derive(_modified(thesis_chain()))
                printed = modified.transforms[2]
            else:
                printed = _product(eq.printed, {})
            corr = eq.corrected.get("*")
            corrected = None if corr is None else compare(_product(corr, {}), derived)
            return AuditItem(eq, compare(printed, derived), corrected)
    printed = _parse(eq.printed, names)
    variables = ctx["variables"] if eq.context == "link" else set()
    cmp = compare(printed, derived, variables=variables, ones=_ones())
    corrected = None
    if eq.corrected:
        fixed = sp.Matrix(printed) if isinstance(printed, sp.MatrixBase) else printed
        for key, text in eq.corrected.items():
            r, c = cast(tuple[int, int], key)
            fixed[r - 1, c - 1] = parse(text, names, what=f"corrected entry {key}")
        corrected = compare(fixed, derived, variables=variables)
    return AuditItem(eq, cmp, corrected)


def _ones() -> set[Any]:
    s = thesis_symbols()
    return {s[f"N{i}"] for i in (1, 2, 3)}


def _modified(chain: Any) -> Any:
    from dataclasses import replace

    return replace(chain, convention="modified")


@dataclass(frozen=True)
class AuditReport:
    """Result of :func:`audit`: one :class:`AuditItem` per printed object."""

    items: tuple[AuditItem, ...]

    @property
    def passed(self) -> bool:
        """True if every item passed (see :attr:`AuditItem.passed`)."""
        return all(i.passed for i in self.items)

    def for_erratum(self, erratum_id: str) -> list[AuditItem]:
        """Items whose data names ``erratum_id``."""
        return [i for i in self.items if erratum_id in i.equation.errata.values()]

    def markdown(self) -> str:
        """Markdown table: equation, object, verdict, differing entries and what hides them."""
        rows = [
            "| eq. | object | verdict | differing entries (printed − derived; hidden when) |",
            "|---|---|---|---|",
        ]
        for item in self.items:
            eq = item.equation
            parts = []
            for e in item.comparison.entries:
                if not e.zero:
                    diff = e.difference if not isinstance(e.difference, sp.MatrixBase) else "matrix ≠ 0"
                    hid = f"; hidden when {' or '.join(e.hidden_when)}" if e.hidden_when else ""
                    parts.append(f"{list(e.index)}: `{sp.sstr(diff)}`{hid}".replace("|", "\\|"))
            ids = ", ".join(sorted({f"`{i}`" for i in eq.errata.values()}))
            verdict = ("erratum " + ids if parts else "correct") + ("" if item.passed else " — **MISMATCH**")
            rows.append(f"| ({eq.number}) | {eq.label} | {verdict} | {'<br>'.join(parts)} |")
        return "\n".join(rows) + "\n"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: per item the verdict and differing entries."""
        return {
            "passed": self.passed,
            "items": [
                {
                    "equation": i.equation.number,
                    "label": i.equation.label,
                    "passed": i.passed,
                    "errata": sorted(set(i.equation.errata.values())),
                    "differing": [
                        {
                            "index": list(e.index),
                            "difference": sp.sstr(e.difference),
                            "hidden_when": list(e.hidden_when),
                        }
                        for e in i.comparison.entries
                        if not e.zero
                    ],
                    "corrected_equal": None if i.corrected is None else i.corrected.equal,
                }
                for i in self.items
            ],
            "records": record_evidence(self),
        }


def audit(equations: tuple[PrintedEquation, ...] | None = None) -> AuditReport:
    """Audit printed equations against the derivation (see the module docstring).

    Parameters
    ----------
    equations : tuple of PrintedEquation, optional
        Default: every printed object of chapter 2 and Appendix A,
        :data:`scara_pin.thesis.thesis_equations.EQUATIONS` (that report is cached: the data and
        the derivation are immutable). Pass your own entries to audit them the same way.
    """
    if equations is None:
        return _thesis_audit()
    if not isinstance(equations, tuple | list):
        raise ParameterError(f"equations must be a tuple of PrintedEquation, got {type(equations).__name__}")
    for eq in equations:
        _check_equation(eq)
    return AuditReport(tuple(_audit_item(eq) for eq in equations))


def _check_equation(eq: Any) -> None:
    """Refuse a user's :class:`PrintedEquation` of the wrong kind, context or field types."""
    if not isinstance(eq, PrintedEquation):
        raise ParameterError(f"equations must hold PrintedEquation entries, got {type(eq).__name__}")
    what = f"PrintedEquation {eq.number!r}"
    if eq.kind not in ("matrix", "formula", "cases", "identity"):
        raise ParameterError(f"{what}: kind must be matrix, formula, cases or identity, got {eq.kind!r}")
    if eq.context not in ("thesis", "link"):
        raise ParameterError(f"{what}: context must be 'thesis' or 'link', got {eq.context!r}")
    if not isinstance(eq.printed, str) or not isinstance(eq.derived, str):
        raise ParameterError(
            f"{what}: printed and derived must be text, got {eq.printed!r:.80}, {eq.derived!r:.80}"
        )
    if not isinstance(eq.corrected, Mapping) or not isinstance(eq.errata, Mapping):
        raise ParameterError(f"{what}: corrected and errata must be mappings (entry -> text)")
    if eq.context == "link" and eq.derived not in _link()["derived"]:
        raise ParameterError(
            f"{what}: derived must be one of {sorted(_link()['derived'])} for context 'link'"
        )
    if eq.kind == "matrix" and not all(
        isinstance(v, str)
        and isinstance(k, tuple)
        and len(k) == 2
        and all(isinstance(x, int) and not isinstance(x, bool) and x >= 1 for x in k)
        for k, v in eq.corrected.items()
    ):
        raise ParameterError(f"{what}: corrected must map 1-based (row, column) entries to text")


@cache
def _thesis_audit() -> AuditReport:
    return AuditReport(tuple(_audit_item(eq) for eq in EQUATIONS))


def record_evidence(report: AuditReport) -> dict[str, bool]:
    """Per erratum id with symbolic evidence: True if every item naming it passed."""
    out = {}
    for e in ERRATA:
        items = report.for_erratum(e.id)
        if items:
            out[e.id] = all(i.passed for i in items)
    return out


def evidence_values() -> dict[Any, float]:
    """Numeric values of the thesis symbols at the errata evidence state (generic parameters)."""
    d = thesis_derivation()
    p = GENERIC_PARAMETERS
    s = thesis_symbols()
    values: dict[Any, float] = {
        s[k]: float(getattr(p, k)) for k in ("l1", "l2", "d3_offset", "m1", "m2", "m3", "g0")
    }
    for i in range(3):
        values[s[f"N{i + 1}"]] = p.gear_ratio[i]
        values[s[f"J{i + 1}"]] = p.rotor_inertia[i]
        values[s[f"fv{i + 1}"]] = p.viscous_friction[i]
        values[s[f"fc{i + 1}"]] = p.coulomb_friction[i]
    values.update(dict(zip(d.q, EVIDENCE_Q, strict=True)))
    values.update(dict(zip(d.qd, EVIDENCE_V, strict=True)))
    values.update({a: 0.0 for a in d.qdd})
    link = _link()["names"]
    values.update({link[k]: v for k, v in EVIDENCE_LINK.items()})
    # link 1 of GENERIC_PARAMETERS as the generic body of (2.38): a rod on [-l1, 0] along x
    values.update({link["m"]: p.m1, link["xb"]: -p.l1 / 2, link["yb"]: 0.0, link["zb"]: 0.0})
    values.update({link[k]: 0.0 for k in ("Ixx", "Ixy", "Ixz", "Iyz")})
    values.update({link["Iyy"]: p.m1 * p.l1**2 / 3, link["Izz"]: p.m1 * p.l1**2 / 3})
    values.update(dict(zip(_point(), EVIDENCE_POINT, strict=True)))
    names = _thesis_names()
    values.update({names["l12"]: p.l2, names["l"]: p.l1})  # the readings the records state
    return values


def erratum_size(erratum_id: str, report: AuditReport) -> float:
    """Largest |printed - derived| at the evidence state over the items naming ``erratum_id``."""
    values = evidence_values()
    worst = 0.0
    for item in report.for_erratum(erratum_id):
        mine = {k for k, v in item.equation.errata.items() if v == erratum_id}
        for e in item.comparison.entries:
            if e.zero or not ("*" in mine or e.index in mine):
                continue
            diffs = e.difference if isinstance(e.difference, sp.MatrixBase) else [e.difference]
            for x in diffs:
                val = complex(sp.sympify(x).subs(values).evalf())
                worst = max(worst, abs(val))
    return worst
