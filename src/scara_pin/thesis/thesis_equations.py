"""The equations of thesis chapter 2 and Appendix A, entered as printed (data only, no SymPy).

Each :class:`PrintedEquation` holds one printed object in a small notation that
:mod:`scara_pin.thesis.audit` parses with SymPy and compares with :mod:`scara_pin.thesis.symbolic`'s
derivation of the thesis arm (or of one generic DH link for chapter 2's general forms):

- ``kind="matrix"``: entries separated by ``,``, rows by ``;``, in the thesis shorthands
  C1 = cos θ1, S12 = sin(θ1 + θ2), l1, m2, d3 (= d3_offset + Δd3), dth1 = θ̇1, N1, J1
  (rotor inertia), f1-f6 (friction, A.45), sgn(·); for the generic link Cth = cos θ_i,
  Sal = sin α_{i-1}, a, d. Symbols the OCR of the source garbled are entered as printed
  and read by :data:`OCR_READINGS` (each reading is named in the coverage table).
  A product of printed matrices is written with ``||`` between the factors.
- ``kind="formula"``: a product of T(a, b) = T_b^a and Q(k) (eqs. 2.27-2.33), evaluated
  on the thesis arm; ``cases`` formulas read ``condition: product | condition: product``.
- ``kind="identity"``: a relation between derived quantities whose printed form is coded
  in :mod:`scara_pin.thesis.audit` under the same number (sums over indices, Lagrangians).

``errata`` maps an entry (1-based; ``"*"`` = every differing entry) to the
:data:`scara_pin.ERRATA` id that explains it; ``corrected`` gives the corrected entries.
The audit asserts that exactly the listed entries differ and that every corrected entry
equals the derivation. :data:`COVERAGE` says, for every equation number of chapter 2 and
Appendix A found in the source, what was checked or why it cannot be.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

__all__ = [
    "COVERAGE",
    "EQUATIONS",
    "NOTATION_ERRATA",
    "NOT_CHECKABLE",
    "OCR_READINGS",
    "SOURCE_TAGS",
    "Coverage",
    "PrintedEquation",
]

Entry = tuple[int, ...] | str


@dataclass(frozen=True)
class PrintedEquation:
    """One printed object of the thesis (see the module docstring for the notation).

    Attributes
    ----------
    number : str
        Equation number as in the thesis, e.g. ``"A.18"``.
    label : str
        What it is, e.g. ``"U_11"``.
    kind : {"matrix", "formula", "cases", "identity"}
        How :mod:`scara_pin.thesis.audit` reads ``printed``.
    derived : str
        The derived counterpart: ``T[i]`` (T_i^{i-1}), ``T0[i]``, ``Tinv[i]``, ``R0``, ``P0``,
        ``U[i,j]``, ``U3[i,j,k]``, ``J[i]``, ``D``, ``DJ`` (D + N²J), ``MJ`` (N²J), ``h``,
        ``g``, ``f``, ``c`` (Christoffel symbols), ``U``/``U3`` (all, for cases), the generic
        link's ``link``, ``dlink/dth``, ``dlink/dd``, ``link_mod``, ``pseudo``.
    printed : str
        The object as printed.
    corrected : mapping
        Corrected entries (same notation), or ``{"*": formula}`` for formulas.
    errata : mapping
        Entry -> erratum id.
    context : {"thesis", "link"}
        Symbols of the thesis arm or of one generic DH link.
    note : str
        Reading notes (OCR readings, which convention).
    """

    number: str
    label: str
    kind: Literal["matrix", "formula", "cases", "identity"]
    derived: str
    printed: str
    corrected: Mapping[Entry, str] = field(default_factory=dict)
    errata: Mapping[Entry, str] = field(default_factory=dict)
    context: Literal["thesis", "link"] = "thesis"
    note: str = ""


OCR_READINGS: Mapping[str, str] = {
    "m_l": "m1",
    "l_l": "l1",
}
"""Symbols garbled by the source's OCR, read as the thesis means them: A.42 prints m_l l1²/3
and m2 l_l l2 C2 for m1 l1²/3 and m2 l1 l2 C2. Deliberate-looking slips (l12 in A.21, l in
A.14) are kept as printed and reported with the equality that hides them."""

_Z4 = "0,0,0,0; 0,0,0,0; 0,0,0,0; 0,0,0,0"
_B = "1/2*m2*l1*l2*S2 + m3*l1*l2*S2"  # the Christoffel magnitude (½ m2 + m3) l1 l2 S2

EQUATIONS: tuple[PrintedEquation, ...] = (
    # ---- chapter 2: one generic link (θ, d, a, α); the standard DH form is the reference.
    PrintedEquation(
        "2.1",
        "Rx(α) Dx(a) Rz(θ) Dz(d), the four printed factors multiplied",
        "matrix",
        "link_mod",
        "1, 0, 0, 0; 0, Cal, -Sal, 0; 0, Sal, Cal, 0; 0, 0, 0, 1"
        " || 1, 0, 0, a; 0, 1, 0, 0; 0, 0, 1, 0; 0, 0, 0, 1"
        " || Cth, -Sth, 0, 0; Sth, Cth, 0, 0; 0, 0, 1, 0; 0, 0, 0, 1"
        " || 1, 0, 0, 0; 0, 1, 0, 0; 0, 0, 1, d; 0, 0, 0, 1",
        context="link",
        note="'||' separates the printed factors, multiplied in order; the product is (2.2) (modified DH)",
    ),
    PrintedEquation(
        "2.2",
        "T_i^{i-1} (modified DH)",
        "matrix",
        "link_mod",
        "Cth, -Sth, 0, a; Sth*Cal, Cth*Cal, -Sal, -Sal*d; Sth*Sal, Cth*Sal, Cal, Cal*d; 0, 0, 0, 1",
        context="link",
        note="a correct product of (2.1); the convention differs from Table 2.1 (2.1-convention)",
    ),
    PrintedEquation(
        "2.2",
        "T_3^0 of Table 2.1 chained through (2.2)",
        "formula",
        "T0[3]",
        "modified-chain",
        corrected={"*": "T(0,3)"},
        errata={"*": "2.1-convention"},
        note="Table 2.1's rows read as (a_{i-1}, α_{i-1}) of eq. (2.2)",
    ),
    PrintedEquation(
        "2.18",
        "T_i^{i-1}, revolute joint",
        "matrix",
        "link",
        "Cth, -Sth*Cal, Sth*Sal, a; Sth*Cal, Cth*Cal, -Sal, -Sal*d; Sth*Sal, Cth*Sal, Cal, Cal*d; 0, 0, 0, 1",
        corrected={
            (1, 4): "a*Cth",
            (2, 1): "Sth",
            (2, 3): "-Cth*Sal",
            (2, 4): "a*Sth",
            (3, 1): "0",
            (3, 2): "Sal",
            (3, 4): "d",
        },
        errata={e: "2.18-revolute" for e in ((1, 4), (2, 1), (2, 3), (2, 4), (3, 1), (3, 2), (3, 4))},
        context="link",
        note="row 1 of the standard form, rows 2-3 of the modified (2.2)",
    ),
    PrintedEquation(
        "2.19",
        "T_i^{i-1}, prismatic joint",
        "matrix",
        "link",
        "Cth, -Sth*Cal, Sth*Sal, 0; Sth*Cal, Cth*Cal, -Sal, 0; 0, Cth*Sal, Cal, d; 0, 0, 0, 1",
        corrected={(1, 4): "a*Cth", (2, 1): "Sth", (2, 3): "-Cth*Sal", (2, 4): "a*Sth", (3, 2): "Sal"},
        errata={e: "2.19-prismatic" for e in ((1, 4), (2, 1), (2, 3), (2, 4), (3, 2))},
        context="link",
    ),
    PrintedEquation(
        "2.23",
        "T_i^{i-1} under ∂/∂θ_i (a copy of 2.18)",
        "matrix",
        "link",
        "Cth, -Sth*Cal, Sth*Sal, a; Sth*Cal, Cth*Cal, -Sal, -Sal*d; Sth*Sal, Cth*Sal, Cal, Cal*d; 0, 0, 0, 1",
        corrected={
            (1, 4): "a*Cth",
            (2, 1): "Sth",
            (2, 3): "-Cth*Sal",
            (2, 4): "a*Sth",
            (3, 1): "0",
            (3, 2): "Sal",
            (3, 4): "d",
        },
        errata={e: "2.18-revolute" for e in ((1, 4), (2, 1), (2, 3), (2, 4), (3, 1), (3, 2), (3, 4))},
        context="link",
    ),
    PrintedEquation(
        "2.24",
        "∂T_i^{i-1}/∂θ_i",
        "matrix",
        "dlink/dth",
        "-Sth, -Cth*Cal, Cth*Sal, -a*Sth; Cth, -Sth*Cal, Sth*Sal, a*Cth; 0, 0, 0, 0; 0, 0, 0, 1",
        corrected={(2, 2): "-Sth*Cal", (2, 3): "Sth*Sal", (4, 4): "0"},
        errata={(4, 4): "2.24-derivative"},
        context="link",
        note="right for the standard form except the constant 1 differentiated to 1",
    ),
    PrintedEquation(
        "2.25",
        "Q_i (2.18): the premultiplication (tag missing in the source)",
        "formula",
        "dlink/dth",
        "Qr*2.18",
        corrected={"*": "Qr*link"},
        errata={"*": "2.18-revolute"},
        context="link",
        note="∂T/∂θ = Q T holds for the standard form; it fails only through (2.18)'s entries",
    ),
    PrintedEquation(
        "2.30",
        "T_i^{i-1} under ∂/∂d_i (a copy of 2.19)",
        "matrix",
        "link",
        "Cth, -Sth*Cal, Sth*Sal, 0; Sth*Cal, Cth*Cal, -Sal, 0; 0, Cth*Sal, Cal, d; 0, 0, 0, 1",
        corrected={(1, 4): "a*Cth", (2, 1): "Sth", (2, 3): "-Cth*Sal", (2, 4): "a*Sth", (3, 2): "Sal"},
        errata={e: "2.19-prismatic" for e in ((1, 4), (2, 1), (2, 3), (2, 4), (3, 2))},
        context="link",
    ),
    PrintedEquation(
        "2.31", "∂T_i^{i-1}/∂d_i", "matrix", "dlink/dd", "0,0,0,0; 0,0,0,0; 0,0,0,1; 0,0,0,0", context="link"
    ),
    PrintedEquation("2.32", "Q_i (2.30)", "formula", "dlink/dd", "Qp*2.30", context="link"),
    PrintedEquation(
        "2.38",
        "pseudo-inertia J_i",
        "matrix",
        "pseudo",
        "(-Ixx+Iyy+Izz)/2, -Ixx, -Ixz, -m*xb; -Ixy, (Ixx-Iyy+Izz)/2, -Iyz, -m*yb; "
        "-Ixz, -Iyz, (Ixx+Iyy-Izz)/2, -m*zb; -m*xb, -m*yb, -m*zb, m",
        corrected={
            (1, 2): "-Ixy",
            (1, 4): "m*xb",
            (2, 4): "m*yb",
            (3, 4): "m*zb",
            (4, 1): "m*xb",
            (4, 2): "m*yb",
            (4, 3): "m*zb",
        },
        errata={e: "2.38-pseudo-inertia" for e in ((1, 2), (1, 4), (2, 4), (3, 4), (4, 1), (4, 2), (4, 3))},
        context="link",
        note="I_xx.. about the frame origin with (2.37)'s sign (I_xy = -∫xy dm); J = ∫ r rᵀ dm",
    ),
    # ---- chapter 2 on the thesis arm: general formulas evaluated for i, j, k = 1..3.
    PrintedEquation(
        "2.27",
        "∂T_i^0/∂q_j",
        "cases",
        "U",
        "j <= i: T(0,j-1) Q(j) T(j-1,i) | j >= 0: 0",
        corrected={"*": "j <= i: T(0,j-1) Q(j) T(j-1,i) | j > i: 0"},
        errata={"*": "2.27-cases"},
        note="the product read with the ellipsis its layout implies, Q_j T_j^{j-1} ... T_i^{i-1}",
    ),
    PrintedEquation(
        "2.28",
        "U_ij",
        "cases",
        "U",
        "j <= i: T(0,j) Q(j) T(j-1,i) | j >= i: 0",
        corrected={"*": "j <= i: T(0,j-1) Q(j) T(j-1,i) | j > i: 0"},
        errata={"*": "2.28-U"},
    ),
    PrintedEquation(
        "2.33",
        "U_ijk",
        "cases",
        "U3",
        "i >= k >= j: T(0,j-1) Q(j) T(j-1,k-1) T(k-1,i) | i >= j >= k: T(0,k-1) Q(k) T(k-1,j-1) Q(j) T(j-1,i)"
        " | i <= k or i <= k: 0",
        corrected={
            "*": "i >= k >= j: T(0,j-1) Q(j) T(j-1,k-1) Q(k) T(k-1,i) "
            "| i >= j >= k: T(0,k-1) Q(k) T(k-1,j-1) Q(j) T(j-1,i) | i < k or i < j: 0"
        },
        errata={"*": "2.33-Uijk"},
    ),
    PrintedEquation(
        "2.8",
        "H = [R 0; 0 1] with R = R_3^0(q)",
        "matrix",
        "T0[3]",
        "C12, -S12, 0, 0; S12, C12, 0, 0; 0, 0, 1, 0; 0, 0, 0, 1",
        corrected={(1, 4): "l1*C1 + l2*C12", (2, 4): "l1*S1 + l2*S12", (3, 4): "d3"},
        errata={(1, 4): "2.8-H", (2, 4): "2.8-H", (3, 4): "2.8-H"},
        note="a pose H the arm reaches, R from (A.5); the printed H has no position column",
    ),
    # ---- Appendix A: the thesis arm.
    PrintedEquation(
        "A.1",
        "T_1^0",
        "matrix",
        "T[1]",
        "C1, -S1, 0, l1*C1; S1, C1, 0, l1*C1; 0, 0, 1, 0; 0, 0, 0, 1",
        corrected={(2, 4): "l1*S1"},
        errata={(2, 4): "A.1-Py"},
    ),
    PrintedEquation(
        "A.2",
        "T_3^2",
        "matrix",
        "T[3]",
        "C1, -S1, 0, l1*C1; S1, C1, 0, l1*C1; 0, 0, 1, 0; 0, 0, 0, 1",
        corrected={
            (1, 1): "1",
            (1, 2): "0",
            (1, 4): "0",
            (2, 1): "0",
            (2, 2): "1",
            (2, 4): "0",
            (3, 4): "d3",
        },
        errata={e: "A.2-T32" for e in ((1, 1), (1, 2), (1, 4), (2, 1), (2, 2), (2, 4), (3, 4))},
    ),
    PrintedEquation(
        "A.3",
        "T_2^1",
        "matrix",
        "T[2]",
        "C2, -S2, 0, l2*C2; S2, C1, 0, l2*C2; 0, 0, 1, 0; 0, 0, 0, 1",
        corrected={(2, 2): "C2", (2, 4): "l2*S2"},
        errata={(2, 2): "A.3-T21", (2, 4): "A.3-T21"},
    ),
    PrintedEquation(
        "A.4",
        "H_2^0",
        "matrix",
        "T0[2]",
        "C12, -S12, 0, l1*C1 + l2*C12; S12, C12, 0, l1*C1 + l2*C12; 0, 0, 1, 0; 0, 0, 0, 1",
        corrected={(2, 4): "l1*S1 + l2*S12"},
        errata={(2, 4): "A.4-Py"},
    ),
    PrintedEquation(
        "A.5",
        "H_3^0",
        "matrix",
        "T0[3]",
        "C12, -S12, 0, l1*C1 + l2*C12; S12, C12, 0, l1*C1 + l2*C12; 0, 0, 1, d3; 0, 0, 0, 0",
        corrected={(2, 4): "l1*S1 + l2*S12", (4, 4): "1"},
        errata={(2, 4): "A.5-Py", (4, 4): "A.5-row4"},
    ),
    PrintedEquation(
        "A.6",
        "r_ij",
        "matrix",
        "R0",
        "C12, -S12, 0; S12, C12, 0; S12, C12, 1",
        corrected={(3, 1): "0", (3, 2): "0"},
        errata={(3, 1): "A.6-r3", (3, 2): "A.6-r3"},
    ),
    PrintedEquation(
        "A.6",
        "P_x, P_y, P_z",
        "matrix",
        "P0",
        "l2*C12 + l1*C1; l2*C12 + l1*S1; d3",
        corrected={(2, 1): "l2*S12 + l1*S1"},
        errata={(2, 1): "A.6-Py"},
    ),
    PrintedEquation(
        "A.9",
        "(A_1^0)^-1",
        "matrix",
        "Tinv[1]",
        "C1, S1, 0, -C1*l1*(C1 + S1); -S1, C1, 0, -C1*l1*(C1 - S1); 0, 0, 1, 0; 0, 0, 0, 1",
        corrected={(1, 4): "-l1", (2, 4): "0"},
        errata={(1, 4): "A.9-inverse", (2, 4): "A.9-inverse"},
    ),
    PrintedEquation(
        "A.9",
        "(A_2^1)^-1",
        "matrix",
        "Tinv[2]",
        "C2, -S2, 0, C2*l2; S2, C1, 0, C2*l2; 0, 0, 1, 0; 0, 0, 0, 1",
        corrected={(1, 2): "S2", (1, 4): "-l2", (2, 1): "-S2", (2, 2): "C2", (2, 4): "0"},
        errata={e: "A.9-inverse" for e in ((1, 2), (1, 4), (2, 1), (2, 2), (2, 4))},
    ),
    PrintedEquation("A.9", "(A_3^2)^-1", "matrix", "Tinv[3]", "1,0,0,0; 0,1,0,0; 0,0,1,-d3; 0,0,0,1"),
    PrintedEquation(
        "A.18", "U_11", "matrix", "U[1,1]", "-S1, -C1, 0, -l1*S1; C1, -S1, 0, l1*C1; 0,0,0,0; 0,0,0,0"
    ),
    PrintedEquation(
        "A.19", "U_22", "matrix", "U[2,2]", "-S12, -C12, 0, -l2*S12; C12, -S12, 0, l2*C12; 0,0,0,0; 0,0,0,0"
    ),
    PrintedEquation("A.20", "U_33", "matrix", "U[3,3]", "0,0,0,0; 0,0,0,0; 0,0,0,1; 0,0,0,0"),
    PrintedEquation(
        "A.21",
        "U_21",
        "matrix",
        "U[2,1]",
        "-S12, -C12, 0, -l12*C12 - l1*S1; C12, S12, 0, l12*C12 + l1*C1; 0,0,0,0; 0,0,0,0",
        corrected={(1, 4): "-l2*S12 - l1*S1", (2, 2): "-S12", (2, 4): "l2*C12 + l1*C1"},
        errata={(1, 4): "A.21-U21", (2, 2): "A.21-U21", (2, 4): "A.21-U21"},
        note="l12 kept as printed: the audit reports that l12 = l2 hides entry (2,4)",
    ),
    PrintedEquation(
        "A.21",
        "U_12 (printed = U_21)",
        "matrix",
        "U[1,2]",
        "-S12, -C12, 0, -l12*C12 - l1*S1; C12, S12, 0, l12*C12 + l1*C1; 0,0,0,0; 0,0,0,0",
        corrected={(r, c): "0" for r in (1, 2) for c in (1, 2, 4)},
        errata={(r, c): "A.21-symmetry" for r in (1, 2) for c in (1, 2, 4)},
    ),
    PrintedEquation(
        "A.22",
        "U_31",
        "matrix",
        "U[3,1]",
        "-S12, -C12, 0, -l2*S12 - l1*S1; C12, -S12, 0, l2*C12 + l1*C1; 0,0,0,0; 0,0,0,0",
    ),
    PrintedEquation(
        "A.22",
        "U_13 (printed = U_31)",
        "matrix",
        "U[1,3]",
        "-S12, -C12, 0, -l2*S12 - l1*S1; C12, -S12, 0, l2*C12 + l1*C1; 0,0,0,0; 0,0,0,0",
        corrected={(r, c): "0" for r in (1, 2) for c in (1, 2, 4)},
        errata={(r, c): "A.21-symmetry" for r in (1, 2) for c in (1, 2, 4)},
    ),
    PrintedEquation(
        "A.23", "U_32", "matrix", "U[3,2]", "-S12, -C12, 0, -l2*S12; C12, -S12, 0, l2*C12; 0,0,0,0; 0,0,0,0"
    ),
    PrintedEquation(
        "A.23",
        "U_23 (printed = U_32)",
        "matrix",
        "U[2,3]",
        "-S12, -C12, 0, -l2*S12; C12, -S12, 0, l2*C12; 0,0,0,0; 0,0,0,0",
        corrected={(r, c): "0" for r in (1, 2) for c in (1, 2, 4)},
        errata={(r, c): "A.21-symmetry" for r in (1, 2) for c in (1, 2, 4)},
    ),
    PrintedEquation(
        "A.24",
        "U_111",
        "matrix",
        "U3[1,1,1]",
        "-C1, S1, 0, -l1*C1; -S1, C1, 0, -l1*S1; 0,0,0,0; 0,0,0,0",
        corrected={(2, 2): "-C1"},
        errata={(2, 2): "A.24-U111"},
    ),
    PrintedEquation("A.24", "U_111 = Q1 Q1 T_1^0", "formula", "U3[1,1,1]", "Q(1) Q(1) T(0,1)"),
    PrintedEquation(
        "A.25",
        "U_211",
        "matrix",
        "U3[2,1,1]",
        "-C12, S12, 0, -l1*C1 - l2*C12; -S12, -C12, 0, -l1*S1 - l2*S12; 0,0,0,0; 0,0,0,0",
    ),
    PrintedEquation("A.25", "U_211 = Q1 Q1 T_2^0", "formula", "U3[2,1,1]", "Q(1) Q(1) T(0,2)"),
    PrintedEquation(
        "A.26",
        "U_311",
        "matrix",
        "U3[3,1,1]",
        "-C12, S12, 0, -l1*C1 - l2*C12; -S12, -C12, 0, -l1*S1 - l2*S12; 0,0,0,0; 0,0,0,0",
    ),
    PrintedEquation("A.26", "U_311 = Q1 Q1 T_3^0", "formula", "U3[3,1,1]", "Q(1) Q(1) T(0,3)"),
    PrintedEquation(
        "A.27",
        "U_212",
        "matrix",
        "U3[2,1,2]",
        "-C12, S12, 0, -l2*C12; -S12, -C12, 0, -l2*S12; 0,0,0,0; 0,0,0,0",
    ),
    PrintedEquation("A.27", "U_212 = Q1 T_1^0 Q2 T_2^1", "formula", "U3[2,1,2]", "Q(1) T(0,1) Q(2) T(1,2)"),
    PrintedEquation(
        "A.28",
        "U_222",
        "matrix",
        "U3[2,2,2]",
        "-C12, S12, 0, -l2*C12; -S12, -C12, 0, -l2*S12; 0,0,0,0; 0,0,0,0",
    ),
    PrintedEquation(
        "A.28",
        "U_222 = T_1^0 Q1 Q2 T_2^1",
        "formula",
        "U3[2,2,2]",
        "T(0,1) Q(1) Q(2) T(1,2)",
        note="Q1 for Q2 (notation erratum A.28-index): both joints revolute, Q1 = Q2, so it has no value",
    ),
    PrintedEquation(
        "A.29",
        "U_312",
        "matrix",
        "U3[3,1,2]",
        "-C12, S12, 0, -l2*C12; -S12, -C12, 0, -l2*S12; 0,0,0,0; 0,0,0,0",
    ),
    PrintedEquation(
        "A.29",
        "U_312 = Q1 T_2^0 Q2 T_3^1",
        "formula",
        "U3[3,1,2]",
        "Q(1) T(0,2) Q(2) T(1,3)",
        corrected={"*": "Q(1) T(0,1) Q(2) T(1,3)"},
        errata={"*": "A.29-U312"},
    ),
    PrintedEquation(
        "A.30",
        "U_313",
        "matrix",
        "U3[3,1,3]",
        _Z4,
        note="the printed first row has three zeros (OCR); read as four",
    ),
    PrintedEquation(
        "A.30",
        "U_313 = Q1 T_2^0 Q3 T_3^2",
        "formula",
        "U3[3,1,3]",
        "Q(1) T(0,2) Q(3) T(2,3)",
    ),
    PrintedEquation(
        "A.31",
        "U_323",
        "matrix",
        "U3[3,2,3]",
        "-C12, S12, 0, -l2*C12; -S12, -C12, 0, -l2*S12; 0,0,0,0; 0,0,0,0",
        corrected={(r, c): "0" for r in (1, 2) for c in (1, 2, 4)},
        errata={(r, c): "A.31-U323" for r in (1, 2) for c in (1, 2, 4)},
    ),
    PrintedEquation(
        "A.31",
        "U_323 = T_1^0 Q2 T_2^1 Q3 T_3^2",
        "formula",
        "U3[3,2,3]",
        "T(0,1) Q(2) T(1,2) Q(3) T(2,3)",
    ),
    PrintedEquation(
        "A.31",
        "U_323 = T_1^0 Q2 Q2 T_3^2 (second form)",
        "formula",
        "U3[3,2,3]",
        "T(0,1) Q(2) Q(2) T(2,3)",
        corrected={"*": "T(0,1) Q(2) T(1,2) Q(3) T(2,3)"},
        errata={"*": "A.31-U323"},
    ),
    PrintedEquation("A.33", "U_333 (tagged (2.33) in the source)", "matrix", "U3[3,3,3]", _Z4),
    PrintedEquation("A.33", "U_333 = T_2^0 Q3 Q3 T_3^2", "formula", "U3[3,3,3]", "T(0,2) Q(3) Q(3) T(2,3)"),
    PrintedEquation(
        "A.34",
        "c_1jk (tagged (2.34) in the source)",
        "matrix",
        "c[1]",
        f"0, -({_B}), 0; -({_B}), -({_B}), 0; 0, 0, 0",
        corrected={(1, 2): _B, (2, 2): "0"},
        errata={(1, 2): "A.34-index", (2, 2): "A.34-index"},
        note="row j, column k of c_1jk; the printed c_ijk are (2.48)'s c_jki",
    ),
    PrintedEquation(
        "A.35",
        "c_2jk (tagged (2.35) in the source)",
        "matrix",
        "c[2]",
        f"{_B}, 0, 0; 0, 0, 0; 0, 0, 0",
        corrected={(1, 1): f"-({_B})", (2, 1): f"-({_B})"},
        errata={(1, 1): "A.34-index", (2, 1): "A.34-index"},
    ),
    PrintedEquation("A.36", "c_3jk (untagged in the source)", "matrix", "c[3]", "0,0,0; 0,0,0; 0,0,0"),
    PrintedEquation(
        "A.37",
        "h_11, h_21, h_31",
        "matrix",
        "h",
        "(-2*m3*l1*l2*S2 - m2*l1*l2*S2)*dth1*dth2 - (1/2*m2*l1*l2*S2 - m3*l1*l2*S2)*dth2**2; "
        "(1/2*m2*l1*l2*S2 - m3*l1*l2*S2)*dth1**2; 0",
        corrected={
            (1, 1): "(-2*m3*l1*l2*S2 - m2*l1*l2*S2)*dth1*dth2 - (1/2*m2*l1*l2*S2 + m3*l1*l2*S2)*dth2**2",
            (2, 1): "(1/2*m2*l1*l2*S2 + m3*l1*l2*S2)*dth1**2",
        },
        errata={(1, 1): "A.38-h", (2, 1): "A.38-h"},
    ),
    PrintedEquation(
        "A.38",
        "h",
        "matrix",
        "h",
        "(-2*m3*l1*l2*S2 - m2*l1*l2*S2)*dth1*dth2 - (1/2*m2*l1*l2*S2 - m3*l1*l2*S2)*dth2**2; "
        "(1/2*m2*l1*l2*S2 - m3*l1*l2*S2)*dth1**2; 0",
        corrected={
            (1, 1): "(-2*m3*l1*l2*S2 - m2*l1*l2*S2)*dth1*dth2 - (1/2*m2*l1*l2*S2 + m3*l1*l2*S2)*dth2**2",
            (2, 1): "(1/2*m2*l1*l2*S2 + m3*l1*l2*S2)*dth1**2",
        },
        errata={(1, 1): "A.38-h", (2, 1): "A.38-h"},
    ),
    PrintedEquation(
        "A.39",
        "J_1",
        "matrix",
        "J[1]",
        "1/3*m1*l1**2, 0, 0, -1/2*m1*l1; 0,0,0,0; 0,0,0,0; -1/2*m1*l1, 0, 0, m1",
    ),
    PrintedEquation(
        "A.40",
        "J_2",
        "matrix",
        "J[2]",
        "1/3*m2*l2**2, 0, 0, -1/2*m2*l2; 0,0,0,0; 0,0,0,0; -1/2*m2*l2, 0, 0, m2",
    ),
    PrintedEquation("A.41", "J_3", "matrix", "J[3]", "0,0,0,0; 0,0,0,0; 0,0,0,0; 0,0,0,m3"),
    PrintedEquation(
        "A.42",
        "D(q)",
        "matrix",
        "D",
        "1/3*m_l*l1**2 + 1/3*m2*l2**2 + m2*l1**2 + m2*l1*l2*C2 + m2*l2**2 + 2*m3*l1*l2*C2 + m3*l1**2, "
        "1/3*m2*l2**2 + 1/2*m2*l2*l2*C2 + m3*l2**2 + m3*l2*l2, 0; "
        "1/3*m2*l2**2 + 1/2*m2*l_l*l2*C2 + m3*l2**2 + m3*l_l*l2*C2, 1/3*m2*l2**2 + m3*l2**2, 0; "
        "0, 0, m3",
        corrected={
            (
                1,
                1,
            ): "1/3*m1*l1**2 + 1/3*m2*l2**2 + m2*l1**2 + m2*l1*l2*C2 + m3*l2**2 + 2*m3*l1*l2*C2 + m3*l1**2",
            (1, 2): "1/3*m2*l2**2 + 1/2*m2*l1*l2*C2 + m3*l2**2 + m3*l1*l2*C2",
        },
        errata={(1, 1): "A.42-D11", (1, 2): "A.42-D12"},
        note="m_l and l_l read as m1 and l1 (OCR)",
    ),
    PrintedEquation(
        "A.43",
        "motor inertia J = diag(J1, J2, J3)",
        "matrix",
        "MJ",
        "J1, 0, 0; 0, J2, 0; 0, 0, J3",
        corrected={(1, 1): "N1**2*J1", (2, 2): "N2**2*J2", (3, 3): "N3**2*J3"},
        errata={(1, 1): "A.43-symbols", (2, 2): "A.43-symbols", (3, 3): "A.43-symbols"},
        note="the first member of the printed chain of equalities; the second, diag(N_i² J_i), is right",
    ),
    PrintedEquation(
        "A.43",
        "motor inertia diag(N_i² J_i)",
        "matrix",
        "MJ",
        "N1**2*J1, 0, 0; 0, N2**2*J2, 0; 0, 0, N3**2*J3",
    ),
    PrintedEquation(
        "A.44",
        "D(q) + J",
        "matrix",
        "DJ",
        "1/3*m1*l1**2 + 1/3*m2*l2**2 + m2*l1**2 + m2*l1*l2*C2 + m2*l2**2 + 2*m3*l1*l2*C2 + m3*l1**2 "
        "+ N1**2*J1, "
        "1/3*m2*l2**2 + 1/2*m2*l1*l2*C2 + m3*l2**2 + m3*l1*l2*C2, 0; "
        "1/3*m2*l2**2 + 1/2*m2*l1*l2*C2 + m3*l2**2 + m3*l2*l2*C2, 1/3*m2*l2**2 + m3*l2**2 + N2**2*J2, 0; "
        "0, 0, m3 + N3**2*J3",
        corrected={
            (
                1,
                1,
            ): "1/3*m1*l1**2 + 1/3*m2*l2**2 + m2*l1**2 + m2*l1*l2*C2 + m3*l2**2 + 2*m3*l1*l2*C2 + m3*l1**2 "
            "+ N1**2*J1",
            (2, 1): "1/3*m2*l2**2 + 1/2*m2*l1*l2*C2 + m3*l2**2 + m3*l1*l2*C2",
        },
        errata={(1, 1): "A.44-D11", (2, 1): "A.44-D21"},
    ),
    PrintedEquation(
        "A.45",
        "f(q̇)",
        "matrix",
        "f",
        "N1**2*(f1*dth1 + f4*sgn(dth1)); N2**2*(f2*dth2 + f5*sgn(dth2)); N3**2*(f3*dd3 + f6*sgn(dd3))",
        corrected={
            (1, 1): "N1**2*f1*dth1 + N1*f4*sgn(dth1)",
            (2, 1): "N2**2*f2*dth2 + N2*f5*sgn(dth2)",
            (3, 1): "N3**2*f3*dd3 + N3*f6*sgn(dd3)",
        },
        errata={(1, 1): "A.45-coulomb", (2, 1): "A.45-coulomb", (3, 1): "A.45-coulomb"},
    ),
    PrintedEquation(
        "A.46",
        "g",
        "matrix",
        "g",
        "0; 0; -9.8062",
        corrected={(3, 1): "m3*g0"},
        errata={(3, 1): "A.46-g"},
    ),
    # ---- relations coded in scara_pin.thesis.audit (printed sums over indices, Lagrangians).
    PrintedEquation("2.3", "T_3^0 = T_1^0 T_2^1 T_3^2", "identity", "T0[3]", "product"),
    PrintedEquation("2.4", "bottom row (0, 0, 0, 1), R orthonormal", "identity", "T0[3]", "pose"),
    PrintedEquation("2.7", "as (2.3)-(2.4)", "identity", "T0[3]", "pose"),
    PrintedEquation("2.12", "m ÿ = f - m g", "identity", "1-D", "newton"),
    PrintedEquation("2.14", "∂L/∂ẏ = ∂K/∂ẏ, ∂L/∂y = -∂P/∂y", "identity", "1-D", "partials"),
    PrintedEquation("2.15", "d/dt ∂L/∂ẏ - ∂L/∂y = f", "identity", "1-D", "newton"),
    PrintedEquation("2.16", "d/dt ∂L/∂q̇_i - ∂L/∂q_i = Γ", "identity", "tau", "euler-lagrange"),
    PrintedEquation(
        "2.20",
        "V_i = d/dt (T_i^{i-1} r_i^i)",
        "identity",
        "V",
        "velocity-of-link-transform",
        errata={"*": "2.20-chain"},
    ),
    PrintedEquation("2.21", "product rule, ṙ = 0", "identity", "V", "velocity"),
    PrintedEquation("2.22", "V_i = Σ_j ∂T_i^0/∂q_j q̇_j r_i^i", "identity", "V", "velocity"),
    PrintedEquation(
        "2.26", "∂T_i^0/∂q_j = T_1^0 ... ∂T_j^{j-1}/∂q_j ... T_i^{i-1}", "identity", "U", "chain"
    ),
    PrintedEquation("2.29", "V_i = Σ_j U_ij q̇_j r_i^i", "identity", "V", "velocity"),
    PrintedEquation("2.34", "K = ½ m vᵀv + ½ ωᵀ I ω per link", "identity", "D", "jacobian"),
    PrintedEquation("2.39", "K = ½ q̇ᵀ Σ (m J_vᵀ J_v + J_ωᵀ R I Rᵀ J_ω) q̇", "identity", "D", "jacobian"),
    PrintedEquation("2.40", "K = ½ q̇ᵀ D q̇ with D from U_ij, J_i", "identity", "D", "jacobian"),
    PrintedEquation("2.41", "P_i = gᵀ r_ci m_i", "identity", "P", "potential", errata={"*": "2.41-sign"}),
    PrintedEquation("2.42", "P = Σ gᵀ r_ci m_i", "identity", "P", "potential", errata={"*": "2.41-sign"}),
    PrintedEquation("2.43", "L = ½ Σ d_ij q̇_i q̇_j - P", "identity", "tau", "euler-lagrange"),
    PrintedEquation("2.44", "∂L/∂q̇_k = Σ_j d_kj q̇_j", "identity", "tau", "dL/dqd"),
    PrintedEquation("2.45", "∂L/∂q_k = ½ Σ ∂d_ij/∂q_k q̇_i q̇_j - ∂P/∂q_k", "identity", "tau", "dL/dq"),
    PrintedEquation(
        "2.46",
        "Σ d_kj q̈_j + Σ {∂d_kj/∂q_i - ½ ∂d_ij/∂q_k} q̇_i q̇_j - ∂P/∂q_k = Γ_k",
        "identity",
        "tau",
        "lagrange-2.46",
        errata={"*": "2.46-sign"},
    ),
    PrintedEquation("2.47", "symmetrised Coriolis sum (1/𝒟 read as 1/2)", "identity", "h", "symmetrise"),
    PrintedEquation("2.48", "c_ijk", "identity", "h", "christoffel"),
    PrintedEquation("2.49", "Σ_j c_kj q̇_j with c_kj = Σ_i c_ijk q̇_i", "identity", "h", "coriolis-matrix"),
    PrintedEquation(
        "2.50", "Σ d_kj q̈_j + Σ c_ijk q̇_i q̇_j + ∂P/∂q_k = Γ_k", "identity", "tau", "lagrange-2.50"
    ),
    PrintedEquation("2.51", "[D + J] q̈ + C q̇ + f + g = Γ", "identity", "tau", "motion"),
    PrintedEquation("A.12", "x² + y² = l1² + l2² - 2 l1 l2 cos(180° - θ2)", "identity", "P0", "cosine-law"),
    PrintedEquation(
        "A.13",
        "x² + y² = l1² + l2² - 2 l1 l2 cos θ2",
        "identity",
        "P0",
        "cosine-law-printed",
        errata={"*": "A.13-sign"},
    ),
    PrintedEquation(
        "A.14",
        "θ2 = acos((x² + y² - l1² - l2²)/(2 l l2))",
        "identity",
        "P0",
        "theta2",
        errata={"*": "A.14-subscript"},
    ),
    PrintedEquation("A.15", "sin β / l2 = sin γ / √(x² + y²)", "identity", "P0", "sine-law"),
    PrintedEquation(
        "A.17",
        "θ1 = asin(l2 S2 / √(x² + y²)) + atan(y / x)",
        "identity",
        "P0",
        "theta1",
        errata={"*": "A.17-theta1"},
    ),
)
"""Every printed object of chapter 2 and Appendix A that has mathematical content."""


@dataclass(frozen=True)
class Coverage:
    """One row of the coverage table: an equation number and what became of it."""

    number: str
    where: str
    status: str
    detail: str


NOTATION_ERRATA: Mapping[str, str] = {
    "2.10": "2.10-argument",
    "2.49": "2.49-velocity",
    "A.28": "A.28-index",
}
"""Numbers whose erratum is typographic (no symbolic content), by erratum id."""

NOT_CHECKABLE: Mapping[str, str] = {
    "2.5": "definition: names the blocks R and P of (2.4)",
    "2.6": "prose: θ_k = f(x, y, z, α, γ, φ) states that an inverse exists, no formula",
    "2.9": "problem statement: T_i^0(q) = H is solved in (A.12)-(A.17)",
    "2.11": "problem statement: the twelve entry equations of (2.9)",
    "2.13": "definition: L = K - P",
    "2.17": "definition of the homogeneous point r_i^i (printed as a row vector) and r_i^0 = T_i^0 r_i^i",
    "2.35": "definition: the symmetric inertia tensor, used in the (2.38) check",
    "2.36": "definition: the moments of inertia, used in the (2.38) check (tests integrate a box)",
    "2.37": "definition: the products of inertia with their minus sign, used in the (2.38) check",
    "A.7": "number not printed: the three inverses of (A.9) carry one tag (source layout)",
    "A.8": "number not printed: see A.7",
    "A.10": "definition: a general 3x3 matrix A",
    "A.11": "OCR artefact: the cofactor layout of A⁻¹ is scrambled beyond reading",
    "A.16": "definition of β = asin(l2 S2 / √(x² + y²)) (from (A.15), checked); its use in (A.17) is "
    "audited, erratum A.17-theta1",
    "A.32": "OCR artefact: a zero matrix whose label and layout were lost (tagged (2.32) in the source); "
    "U_331 = U_332 = 0 in the derivation, consistent with either",
}
"""Numbers with no mathematical content to check, and why."""

SOURCE_TAGS: tuple[tuple[str, str], ...] = (
    *((f"2.{k}", "chapter 2") for k in range(1, 52) if k != 25),
    *(
        (f"A.{k}", "appendix A")
        for k in (1, 2, 3, 4, 5, 6, 9, *range(10, 32), 37, 38, 39, 40, 41, 42, 43, 44, 45, 46)
    ),
    ("2.32", "appendix A"),
    ("2.33", "appendix A"),
    ("2.34", "appendix A"),
    ("2.35", "appendix A"),
)
"""Every equation tag in chapter 2 and Appendix A of the source (``\\tag{..}`` and the inline
"(A.44)"), in its section. The source misses (2.25), (A.7), (A.8), (A.36) and tags A.32-A.35
as (2.32)-(2.35); :data:`COVERAGE` lists those too."""

_APPENDIX_RETAGS = {"2.32": "A.32", "2.33": "A.33", "2.34": "A.34", "2.35": "A.35"}


def _coverage() -> tuple[Coverage, ...]:
    numbers = [f"2.{k}" for k in range(1, 52)] + [f"A.{k}" for k in range(1, 47)]
    checked: dict[str, list[PrintedEquation]] = {}
    for eq in EQUATIONS:
        checked.setdefault(eq.number, []).append(eq)
    rows = []
    for number in numbers:
        where = "chapter 2" if number.startswith("2.") else "appendix A"
        if number in ("2.25", "A.36"):
            where += " (number not printed: identified by position)"
        if number in _APPENDIX_RETAGS.values():
            where += f" (tagged ({next(k for k, v in _APPENDIX_RETAGS.items() if v == number)}))"
        eqs = checked.get(number, [])
        ids = sorted(
            {i for e in eqs for i in e.errata.values()} | set(NOTATION_ERRATA.get(number, "").split())
        )
        if number in NOT_CHECKABLE:
            status, detail = "not checkable", NOT_CHECKABLE[number]
        elif ids:
            status, detail = "erratum", ", ".join(f"`{i}`" for i in ids)
        elif eqs:
            status, detail = "checked, correct", "; ".join(e.label for e in eqs)
        else:
            raise AssertionError(f"equation ({number}) has neither a printed entry nor a reason")
        rows.append(Coverage(number, where, status, detail))
    return tuple(rows)


COVERAGE: tuple[Coverage, ...] = _coverage()
"""One row per equation number of chapter 2 (2.1-2.51) and Appendix A (A.1-A.46)."""
