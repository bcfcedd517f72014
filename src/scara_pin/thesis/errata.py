"""Machine-readable errata of the thesis equations.

Each :class:`Erratum` names the printed equation, what it prints, the corrected form, how the
slip was found, and its size at a stated state. ``kind`` says how the record is evidenced:

- ``"numeric"``: :mod:`scara_pin.thesis.closed_form` implements the printed form (``printed=True``);
  ``checks`` lists the (function, entry) pairs where it deviates from Pinocchio, and
  :func:`scara_pin.cross_check` verifies that the printed forms deviate there and nowhere else;
- ``"derivation"``: an intermediate line of a derivation, evaluated by the formula in
  ``found_by`` (the final equations do not inherit it);
- ``"notation"``: a typographic slip with no numeric content;
- ``"symbolic"``: found by the symbolic audit (:mod:`scara_pin.thesis.audit`, SymPy): the printed
  entries minus the derivation simplify to non-zero, the corrected ones to zero.

Any record can carry symbolic evidence besides its kind (:attr:`Erratum.evidence`): the
printed objects of :data:`scara_pin.thesis.thesis_equations.EQUATIONS` that name it.

``error`` is the largest |printed - corrected| over ``checks`` at :data:`EVIDENCE_Q`,
:data:`EVIDENCE_V` with :data:`scara_pin.thesis.parameters.GENERIC_PARAMETERS` (the IK entries are
positions reached by the printed solution, in metres); for ``"symbolic"`` records it is the
largest |printed - derived| over the audited entries at the same state
(:func:`scara_pin.thesis.audit.erratum_size`; generic DH link values
:data:`scara_pin.thesis.audit.EVIDENCE_LINK` for chapter 2's general forms). ``hidden_when`` lists
parameter equalities under which the slip vanishes numerically, e.g. the thesis's l1 = l2; the
audit finds them symbolically (:func:`scara_pin.thesis.symbolic.compare`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .parameters import ScaraParameters
from .thesis_equations import EQUATIONS

__all__ = [
    "ERRATA",
    "EVIDENCE_Q",
    "EVIDENCE_V",
    "Erratum",
    "errata_markdown",
    "errata_summary_markdown",
]

EVIDENCE_Q = (0.4, 1.1, 0.05)
"""Joint positions (θ1 [rad], θ2 [rad], Δd3 [m]) at which ``Erratum.error`` is stated."""
EVIDENCE_V = (0.8, -0.6, 0.1)
"""Joint velocities [rad/s, rad/s, m/s] at which ``Erratum.error`` is stated."""


@dataclass(frozen=True)
class Erratum:
    """One slip in the thesis equations.

    Attributes
    ----------
    id : str
        Stable identifier, cited in code, docs and tests (e.g. ``"A.38-h"``).
    equation : str
        Thesis equation number(s).
    quantity : str
        What the equation gives, and which entry is wrong.
    printed, corrected : str
        The expression as printed and as it should read.
    found_by : str
        How the slip was found and, for ``"derivation"`` records, how ``error`` is computed.
    kind : {"numeric", "derivation", "notation", "symbolic"}
        How the record was found and is evidenced (module docstring).
    checks : tuple of (str, tuple of int)
        Closed-form function and output entry (batch axes removed) that deviate as printed.
    hidden_when : tuple of (str, str)
        Pairs of :class:`ScaraParameters` fields whose equality hides the slip.
    error : float or None
        Size of the slip at the evidence state, in ``unit``; ``None`` for notation.
    unit : str
        Unit of ``error``.
    """

    id: str
    equation: str
    quantity: str
    printed: str
    corrected: str
    found_by: str
    kind: Literal["numeric", "derivation", "notation", "symbolic"]
    checks: tuple[tuple[str, tuple[int, ...]], ...] = ()
    hidden_when: tuple[tuple[str, str], ...] = ()
    error: float | None = None
    unit: str = ""

    @property
    def symbolic(self) -> tuple[str, ...]:
        """Printed objects audited symbolically for this record: "(number) label" each."""
        return tuple(f"({e.number}) {e.label}" for e in EQUATIONS if self.id in e.errata.values())

    @property
    def evidence(self) -> tuple[str, ...]:
        """Evidence kinds: the record's ``kind`` and ``"symbolic"`` when audited symbolically."""
        extra = ("symbolic",) if self.symbolic and self.kind != "symbolic" else ()
        return (self.kind, *extra)

    def hidden_for(self, params: ScaraParameters) -> bool:
        """Return True if ``params`` satisfy an equality that makes this slip vanish."""
        return any(getattr(params, a) == getattr(params, b) for a, b in self.hidden_when)


_PIN = "printed=True vs Pinocchio at random states with generic parameters (scara_pin.cross_check)"

ERRATA: tuple[Erratum, ...] = (
    Erratum(
        "2.1-convention",
        "(2.1), (2.2) vs Table 2.1, (A.1)-(A.3)",
        "DH link transform convention",
        "T_i^{i-1} = Rx(α_{i-1}) Dx(a_{i-1}) Rz(θ_i) Dz(d_i) (Craig's modified DH) with Table 2.1's a_i",
        "T_i^{i-1} = Rz(θ_i) Dz(d_i) Dx(a_i) Rx(α_i) (standard DH), which (A.1)-(A.3) actually use",
        "Reading Table 2.1 row i into eq. (2.2) (closed_form.dh_transform(modified=True)) and "
        "chaining gives P = (l1 + l2 C1, l2 S1, d3); error = |P - P_true| at the evidence state",
        "derivation",
        error=0.3880650795422841,
        unit="m",
    ),
    Erratum(
        "2.46-sign",
        "(2.46)",
        "Euler-Lagrange equation, potential term",
        "... - ∂P/∂q_k = Γ_k",
        "... + ∂P/∂q_k = Γ_k (as (2.50) has it)",
        "d/dt ∂L/∂q̇ - ∂L/∂q with L = K - P gives +∂P/∂q; (2.45) and (2.50) agree. "
        "error = 2 |∂P/∂q3| = 2 m3 g0 on τ3",
        "derivation",
        error=25.49612,
        unit="N",
    ),
    Erratum(
        "2.49-velocity",
        "(2.49)",
        "Coriolis matrix entry c_kj",
        "c_kj = Σ_i c_ijk q̇_i = ½ {∂d_kj/∂q_i + ∂d_ki/∂q_j - ∂d_ij/∂q_k}",
        "c_kj = Σ_i ½ {∂d_kj/∂q_i + ∂d_ki/∂q_j - ∂d_ij/∂q_k} q̇_i",
        "inspection: the right-hand side drops the sum and q̇_i",
        "notation",
    ),
    Erratum(
        "2.8-H",
        "(2.8)",
        "desired pose H of the inverse problem",
        "H = [[R, 0], [0, 1]]",
        "H = [[R, P], [0, 1]] (the pose of (2.4), with the position P)",
        "symbolic: (2.8) with R = R_3^0(q) vs T_3^0(q) of the thesis arm; the position column differs",
        "symbolic",
        error=0.5243614993503117,
        unit="m",
    ),
    Erratum(
        "2.10-argument",
        "(2.10)",
        "chain of link transforms",
        "T_1^0(q_1) ... T_i^{i-1}(q_2)",
        "T_1^0(q_1) ... T_i^{i-1}(q_i)",
        "inspection",
        "notation",
    ),
    Erratum(
        "2.18-revolute",
        "(2.18), (2.23), (2.25)",
        "general link transform T_i^{i-1}, revolute joint",
        "[[Cθ, -Sθ Cα, Sθ Sα, a], [Sθ Cα, Cθ Cα, -Sα, -Sα d], [Sθ Sα, Cθ Sα, Cα, Cα d], [0, 0, 0, 1]] "
        "(row 1 of the standard form, rows 2-3 of the modified (2.2))",
        "standard DH [[Cθ, -Sθ Cα, Sθ Sα, a Cθ], [Sθ, Cθ Cα, -Cθ Sα, a Sθ], [0, Sα, Cα, d], [0, 0, 0, 1]], "
        "the form the premultiplication ∂T/∂θ = Q T of (2.25) needs",
        "symbolic: entry by entry vs Rz(θ) Dz(d) Dx(a) Rx(α); (1,4) hidden when a = 0, (2,1), (2,3), (3,1), "
        "(3,2) when α = 0; error at scara_pin.thesis.audit.EVIDENCE_LINK "
        "(θ = 0.4, d = 0.27 m, a = 0.45 m, α = 0.3)",
        "symbolic",
        error=0.2550287098374544,
        unit="m",
    ),
    Erratum(
        "2.19-prismatic",
        "(2.19), (2.30)",
        "general link transform T_i^{i-1}, prismatic joint",
        "[[Cθ, -Sθ Cα, Sθ Sα, 0], [Sθ Cα, Cθ Cα, -Sα, 0], [0, Cθ Sα, Cα, d], [0, 0, 0, 1]]",
        "standard DH [[Cθ, -Sθ Cα, Sθ Sα, a Cθ], [Sθ, Cθ Cα, -Cθ Sα, a Sθ], [0, Sα, Cα, d], [0, 0, 0, 1]]",
        "symbolic: as 2.18-revolute; (1,4), (2,4) hidden when a = 0, the rest when α = 0. The derivative "
        "(2.31) and the premultiplication (2.32) are right",
        "symbolic",
        error=0.4144774473012983,
        unit="m",
    ),
    Erratum(
        "2.20-chain",
        "(2.20)",
        "velocity of a point of link i",
        "V_i^0 = d/dt (T_i^{i-1} r_i^i) (called an angular velocity)",
        "V_i^0 = d/dt (T_i^0 r_i^i), a linear velocity, as (2.21) expands it",
        "symbolic: d/dt of T_i^{i-1}(q(t)) r vs Σ_j U_ij q̇_j r on the thesis arm, i = 1..3; error at the "
        "point r = scara_pin.thesis.audit.EVIDENCE_POINT of every link",
        "symbolic",
        error=0.484906394901511,
        unit="m/s",
    ),
    Erratum(
        "2.24-derivative",
        "(2.24)",
        "∂T_i^{i-1}/∂θ_i, entry (4,4)",
        "1",
        "0 (the derivative of the constant 1)",
        "symbolic: vs ∂/∂θ of the standard DH link; (2.24)'s other entries are the standard form's "
        "derivative, not that of the (2.23) it differentiates",
        "symbolic",
        error=1.0,
        unit="-",
    ),
    Erratum(
        "2.27-cases",
        "(2.27)",
        "∂T_i^0/∂q_j, left-hand side and zero case",
        "∂T_1^0/∂q_j = ... for j ≤ i; 0 for j ≥ 0",
        "∂T_i^0/∂q_j = T_1^0 ... T_{j-1}^{j-2} Q_j T_j^{j-1} ... T_i^{i-1} for j ≤ i; 0 for j > i",
        "symbolic: both cases evaluated on the thesis arm for i, j = 1..3 vs ∂T_i^0/∂q_j; 'j ≥ 0' "
        "holds for every j and zeroes every U_ij",
        "symbolic",
        error=1.0,
        unit="-",
    ),
    Erratum(
        "2.28-U",
        "(2.28)",
        "movement-effect matrices U_ij",
        "U_ij ≡ ∂T_i^0/∂q_i = T_j^0 Q_j T_i^{j-1} for j ≤ i; 0 for j ≥ i",
        "U_ij ≡ ∂T_i^0/∂q_j = T_{j-1}^0 Q_j T_i^{j-1} for j ≤ i; 0 for j > i",
        "symbolic: evaluated on the thesis arm for i, j = 1..3 vs ∂T_i^0/∂q_j; T_j^0 for T_{j-1}^0 is "
        "wrong for every revolute joint (right for U_33 only), and 'j ≥ i' also zeroes U_ii",
        "symbolic",
        error=1.0,
        unit="-",
    ),
    Erratum(
        "2.33-Uijk",
        "(2.33)",
        "velocity-effect matrices U_ijk",
        "T_{j-1}^0 Q_j T_{k-1}^{j-1} T_i^{k-1} for i ≥ k ≥ j; ...; 0 for i ≤ k or i ≤ k",
        "T_{j-1}^0 Q_j T_{k-1}^{j-1} Q_k T_i^{k-1} for i ≥ k ≥ j; "
        "T_{k-1}^0 Q_k T_{j-1}^{k-1} Q_j T_i^{j-1} for i ≥ j ≥ k; 0 for i < k or i < j",
        "symbolic: every case evaluated on the thesis arm for i, j, k = 1..3 vs ∂²T_i^0/∂q_j∂q_k; the "
        "first case lacks Q_k, and 'i ≤ k' also zeroes U_iji",
        "symbolic",
        error=1.3104793363115357,
        unit="m",
    ),
    Erratum(
        "2.41-sign",
        "(2.41), (2.42)",
        "potential energy",
        "P_i = gᵀ r_ci m_i",
        "P_i = -m_i gᵀ r_ci (g = (0, 0, -g0) points down, so P = Σ m_i g0 z_ci)",
        "symbolic: the printed P of the thesis arm is -Σ m_i g0 z_ci; its gradient has the sign (A.46) "
        "prints. error = |printed - derived| P at the evidence state",
        "symbolic",
        error=8.158758400000002,
        unit="J",
    ),
    Erratum(
        "2.38-pseudo-inertia",
        "(2.38)",
        "pseudo-inertia matrix J_i, entry (1,2) and last column",
        "J_i[1,2] = -I_xx; J_i[1:3,4] = -m_i x̄_i, -m_i ȳ_i, -m_i z̄_i",
        "J_i[1,2] = -I_xy; J_i[1:3,4] = +m_i x̄_i, +m_i ȳ_i, +m_i z̄_i (J_i = ∫ r rᵀ dm)",
        "Integrating r rᵀ dm over a rod; (A.39)-(A.40) use the right sign (their -½ m l is +m x̄ with "
        "x̄ = -l/2 in the distal DH frame). error = 2 m1 |x̄1| = m1 l1 on J_1[1,4]",
        "derivation",
        error=1.665,
        unit="kg·m",
    ),
    Erratum(
        "A.1-Py",
        "(A.1)",
        "T_1^0, entry (2,4) (P_y of frame 1)",
        "l1 C1",
        "l1 S1",
        _PIN,
        "numeric",
        checks=(("link_transforms", (0, 1, 3)), ("frame_transforms", (0, 1, 3))),
        error=0.2392391932624056,
        unit="m",
    ),
    Erratum(
        "A.2-T32",
        "(A.2)",
        "T_3^2 (prismatic link)",
        "a copy of T_1^0: [[C1, -S1, 0, l1 C1], [S1, C1, 0, l1 C1], [0, 0, 1, 0], [0, 0, 0, 1]]",
        "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, d3], [0, 0, 0, 1]]",
        _PIN,
        "numeric",
        checks=tuple(
            ("link_transforms", (2, r, c))
            for r, c in ((0, 0), (0, 1), (0, 3), (1, 0), (1, 1), (1, 3), (2, 3))
        ),
        error=0.4144774473012983,
        unit="m",
    ),
    Erratum(
        "A.3-T21",
        "(A.3)",
        "T_2^1, entries (2,2) and (2,4)",
        "(2,2) = C1; (2,4) = l2 C2",
        "(2,2) = C2; (2,4) = l2 S2",
        _PIN,
        "numeric",
        checks=(("link_transforms", (1, 1, 1)), ("link_transforms", (1, 1, 3))),
        error=0.4674648725773078,
        unit="m",
    ),
    Erratum(
        "A.4-Py",
        "(A.4)",
        "H_2^0, entry (2,4) (P_y of frame 2)",
        "l1 C1 + l2 C12",
        "l1 S1 + l2 S12",
        _PIN,
        "numeric",
        checks=(("frame_transforms", (1, 1, 3)),),
        error=0.08512603146531739,
        unit="m",
    ),
    Erratum(
        "A.5-Py",
        "(A.5)",
        "H_3^0, entry (2,4) (end-effector P_y)",
        "l1 C1 + l2 C12",
        "l1 S1 + l2 S12",
        _PIN,
        "numeric",
        checks=(("frame_transforms", (2, 1, 3)), ("forward_kinematics", (1, 3))),
        error=0.08512603146531739,
        unit="m",
    ),
    Erratum(
        "A.5-row4",
        "(A.5)",
        "H_3^0, bottom row",
        "0 0 0 0",
        "0 0 0 1 (a homogeneous transform)",
        _PIN,
        "numeric",
        checks=(("frame_transforms", (2, 3, 3)), ("forward_kinematics", (3, 3))),
        error=1.0,
        unit="-",
    ),
    Erratum(
        "A.6-Py",
        "(A.6)",
        "end-effector position P_y",
        "l2 C12 + l1 S1",
        "l2 S12 + l1 S1",
        _PIN,
        "numeric",
        checks=(("end_effector_position", (1,)),),
        error=0.324365224727723,
        unit="m",
    ),
    Erratum(
        "A.6-r3",
        "(A.6)",
        "end-effector rotation, third row",
        "r31 = S12, r32 = C12",
        "r31 = 0, r32 = 0",
        _PIN,
        "numeric",
        checks=(("end_effector_rotation", (2, 0)), ("end_effector_rotation", (2, 1))),
        error=0.9974949866040544,
        unit="-",
    ),
    Erratum(
        "A.9-inverse",
        "(A.9)",
        "inverses of the link transforms",
        "(A_1^0)^-1 translation (-C1 l1 (C1 + S1), -C1 l1 (C1 - S1)); (A_2^1)^-1 printed equal to T_2^1",
        "(A_1^0)^-1 translation (-l1, 0); "
        "(A_2^1)^-1 = [[C2, S2, 0, -l2], [-S2, C2, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
        "Inverting (A.1) with its P_y typo reproduces the printed translation; error = |printed - true| "
        "of the (A_1^0)^-1 translation",
        "derivation",
        error=0.2203538891507196,
        unit="m",
    ),
    Erratum(
        "A.13-sign",
        "(A.13)",
        "law of cosines for θ2",
        "x² + y² = l1² + l2² - 2 l1 l2 cos θ2",
        "x² + y² = l1² + l2² + 2 l1 l2 cos θ2 (as (A.14) uses)",
        "cos(180° - θ2) = -cos θ2 turns (A.12)'s minus into a plus; error = 4 l1 l2 |C2| in x² + y²",
        "derivation",
        error=0.2857655564981137,
        unit="m²",
    ),
    Erratum(
        "A.14-subscript",
        "(A.14)",
        "denominator of θ2",
        "2 l l2",
        "2 l1 l2",
        "inspection",
        "notation",
    ),
    Erratum(
        "A.17-theta1",
        "(A.16), (A.17)",
        "inverse kinematics θ1",
        "θ1 = asin(l2 S2 / √(x² + y²)) + atan(y / x)",
        "θ1 = atan2(y, x) - atan2(l2 S2, l1 + l2 C2) (α - β for θ2 ≥ 0; atan2 for x < 0; "
        "atan2 instead of asin when l1 + l2 C2 < 0)",
        "printed IK solutions mapped through Pinocchio's FK miss the target; error = largest "
        "miss of the θ2 ≥ 0 / θ2 ≤ 0 solutions in the plane",
        "numeric",
        checks=(
            ("inverse_kinematics", (0, 0)),
            ("inverse_kinematics", (0, 1)),
            ("inverse_kinematics", (1, 0)),
            ("inverse_kinematics", (1, 1)),
        ),
        error=0.6082908158096849,
        unit="m",
    ),
    Erratum(
        "A.21-U21",
        "(A.21)",
        "U_21, entries (1,4), (2,2), (2,4)",
        "(1,4) = -l12 C12 - l1 S1; (2,2) = S12; (2,4) = l12 C12 + l1 C1",
        "(1,4) = -l2 S12 - l1 S1; (2,2) = -S12; (2,4) = l2 C12 + l1 C1",
        "symbolic: vs ∂T_2^0/∂θ1; (2,4) is right when l12 is read as l2 (the audit reports 'l12 = l2'), "
        "(1,4) and (2,2) are not; error with l12 = l2",
        "symbolic",
        error=1.994989973208109,
        unit="m",
    ),
    Erratum(
        "A.21-symmetry",
        "(A.21)-(A.23)",
        "U_12, U_13, U_23",
        "U_12 = U_21, U_13 = U_31, U_23 = U_32",
        "U_12 = U_13 = U_23 = 0 (∂T_i^0/∂q_j = 0 for j > i, (2.28)); "
        "the printed matrices are U_21, U_31, U_32",
        "symbolic: the printed matrices vs ∂T_1^0/∂θ2, ∂T_1^0/∂d3, ∂T_2^0/∂d3 of the thesis arm",
        "symbolic",
        error=0.9974949866040544,
        unit="-",
    ),
    Erratum(
        "A.24-U111",
        "(A.24)",
        "U_111, entry (2,2)",
        "C1",
        "-C1 (U_111 = Q1 Q1 T_1^0, as (A.24) itself states)",
        "symbolic: vs ∂²T_1^0/∂θ1²; the printed product Q1 Q1 T_1^0 is right",
        "symbolic",
        error=1.8421219880057702,
        unit="-",
    ),
    Erratum(
        "A.28-index",
        "(A.28)",
        "U_222 as a product",
        "U_222 = T_1^0 Q1 Q2 T_2^1",
        "U_222 = T_1^0 Q2 Q2 T_2^1 (equal in value: Q1 = Q2 for two revolute joints)",
        "inspection; the audit confirms the printed product has the derived value",
        "notation",
    ),
    Erratum(
        "A.29-U312",
        "(A.29)",
        "U_312 as a product",
        "U_312 = Q1 T_2^0 Q2 T_3^1",
        "U_312 = Q1 T_1^0 Q2 T_3^1 (the printed matrix is right)",
        "symbolic: the printed product evaluated on the thesis arm vs ∂²T_3^0/∂θ1∂θ2",
        "symbolic",
        error=0.9276259550366502,
        unit="m",
    ),
    Erratum(
        "A.31-U323",
        "(A.31)",
        "U_323",
        "[[-C12, S12, 0, -l2 C12], [-S12, -C12, 0, -l2 S12], [0, 0, 0, 0], [0, 0, 0, 0]] = T_1^0 Q2 Q2 T_3^2",
        "0: Q2 T_2^1 Q3 = 0 (the quill's stroke does not change how θ2 moves the frame); the first printed "
        "product T_1^0 Q2 T_2^1 Q3 T_3^2 is right",
        "symbolic: the printed matrix and second product vs ∂²T_3^0/∂θ2∂d3 = 0",
        "symbolic",
        error=0.9974949866040544,
        unit="-",
    ),
    Erratum(
        "A.34-index",
        "(A.34), (A.35) (tagged (2.34), (2.35) in the source)",
        "Christoffel symbols c_112, c_122, c_211, c_221",
        "c_112 = c_121 = c_122 = -(½ m2 + m3) l1 l2 S2; c_211 = (½ m2 + m3) l1 l2 S2; the others 0",
        "by (2.48): c_112 = (½ m2 + m3) l1 l2 S2; c_121 = c_211 = c_221 = -(½ m2 + m3) l1 l2 S2; c_122 = 0. "
        "The printed values are (2.48)'s c_jki: the appendix puts the output index k first",
        "symbolic: each printed c_ijk vs ½ (∂d_kj/∂q_i + ∂d_ki/∂q_j - ∂d_ij/∂q_k) of the derived D; "
        "relabelled c_kij -> c_ijk, all 27 agree",
        "symbolic",
        error=0.6597162482854776,
        unit="kg·m²",
    ),
    Erratum(
        "A.42-D11",
        "(A.42)",
        "D(q) entry (1,1)",
        "m1 l1²/3 + m2 l2²/3 + m2 l1² + m2 l1 l2 C2 + m2 l2² + 2 m3 l1 l2 C2 + m3 l1²",
        "m1 l1²/3 + m2 l2²/3 + m2 l1² + m2 l1 l2 C2 + m3 l2² + 2 m3 l1 l2 C2 + m3 l1²",
        _PIN,
        "numeric",
        checks=(("link_mass_matrix", (0, 0)),),
        hidden_when=(("m2", "m3"),),
        error=0.09799999999999986,
        unit="kg·m²",
    ),
    Erratum(
        "A.42-D12",
        "(A.42)",
        "D(q) entry (1,2)",
        "m2 l2²/3 + ½ m2 l2 l2 C2 + m3 l2² + m3 l2 l2",
        "m2 l2²/3 + ½ m2 l1 l2 C2 + m3 l2² + m3 l1 l2 C2 (= D21)",
        _PIN,
        "numeric",
        checks=(("link_mass_matrix", (0, 1)),),
        error=0.049706536675723,
        unit="kg·m²",
    ),
    Erratum(
        "A.43-symbols",
        "(A.43)",
        "motor inertia",
        "J = diag(J1, J2, J3) = diag(N1² J1, N2² J2, N3² J3)",
        "J = diag(N1² Jm1, N2² Jm2, N3² Jm3), Jm_i the rotor inertias "
        "(J_i is also the pseudo-inertia of (A.39)-(A.41))",
        "inspection: the identity holds only for N = 1",
        "notation",
    ),
    Erratum(
        "A.44-D11",
        "(A.44)",
        "D(q) + J entry (1,1)",
        "as (A.42) D11 + N1² J1, with m2 l2² for m3 l2²",
        "m1 l1²/3 + m2 l2²/3 + m2 l1² + m2 l1 l2 C2 + m3 l2² + 2 m3 l1 l2 C2 + m3 l1² + N1² J1",
        _PIN,
        "numeric",
        checks=(("mass_matrix", (0, 0)),),
        hidden_when=(("m2", "m3"),),
        error=0.09799999999999986,
        unit="kg·m²",
    ),
    Erratum(
        "A.44-D21",
        "(A.44)",
        "D(q) + J entry (2,1)",
        "m2 l2²/3 + ½ m2 l1 l2 C2 + m3 l2² + m3 l2 l2 C2",
        "m2 l2²/3 + ½ m2 l1 l2 C2 + m3 l2² + m3 l1 l2 C2 (= D12)",
        _PIN,
        "numeric",
        checks=(("mass_matrix", (1, 0)),),
        hidden_when=(("l1", "l2"),),
        error=0.020638623524863786,
        unit="kg·m²",
    ),
    Erratum(
        "A.38-h",
        "(A.37), (A.38)",
        "centrifugal terms of h1 (q̇2²) and h2 (q̇1²)",
        "h1 = (-2 m3 - m2) l1 l2 S2 q̇1 q̇2 - (½ m2 - m3) l1 l2 S2 q̇2²;  h2 = (½ m2 - m3) l1 l2 S2 q̇1²",
        "h1 = -(2 m3 + m2) l1 l2 S2 q̇1 q̇2 - (½ m2 + m3) l1 l2 S2 q̇2²;  h2 = (½ m2 + m3) l1 l2 S2 q̇1²",
        _PIN + "; the Christoffel symbols (2.34)-(2.35) carry +m3, the sign flips in (A.37)",
        "numeric",
        checks=(("coriolis_centrifugal", (0,)), ("coriolis_centrifugal", (1,))),
        error=0.23356762492490105,
        unit="N·m",
    ),
    Erratum(
        "A.45-coulomb",
        "(A.45)",
        "dry friction seen at the joint",
        "f_i = N_i² (f_v,i q̇_i + f_c,i sign(q̇_i))",
        "f_i = N_i² f_v,i q̇_i + N_i f_c,i sign(q̇_i)",
        "Reflecting motor-side friction through a reduction N: a torque is multiplied by N, a "
        "velocity-proportional torque by N² (the motor turns N times faster). Pinocchio has no "
        "friction model: checked printed vs corrected closed form",
        "numeric",
        checks=(("friction", (0,)), ("friction", (1,)), ("friction", (2,))),
        error=1970.779287564282,
        unit="N (joint 3)",
    ),
    Erratum(
        "A.46-g",
        "(A.46)",
        "gravity vector, entry 3",
        "-9.8062 (an acceleration, m/s²)",
        "m3 g0 (a generalised force, N; +: z up, holding the quill takes an upward force)",
        _PIN,
        "numeric",
        checks=(("gravity", (2,)),),
        error=22.55426,
        unit="N",
    ),
    Erratum(
        "3.3.6-labels",
        "§3.3.6.2",
        "linguistic term labels",
        'Positive Small "PL"',
        'Positive Small "PS" (as Table 3.1 and B.2 use)',
        "inspection",
        "notation",
    ),
)
"""Every known erratum of the thesis, in order of appearance."""


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _coverage_table() -> list[str]:
    from .thesis_equations import COVERAGE

    rows = ["| eq. | where | status | detail |", "|---|---|---|---|"]
    rows += [f"| ({c.number}) | {c.where} | {c.status} | {_cell(c.detail)} |" for c in COVERAGE]
    return rows


def errata_summary_markdown() -> str:
    """Short table of :data:`ERRATA` (id, equation, printed → corrected), embedded in README."""
    kinds = ", ".join(
        f"{sum(e.kind == k for e in ERRATA)} {k}" for k in ("numeric", "symbolic", "derivation", "notation")
    )
    rows = [
        f"{len(ERRATA)} errata ({kinds}); {sum('symbolic' in e.evidence for e in ERRATA)} of them "
        "audited symbolically (`scara-pin audit`).",
        "",
        "| id | eq. | quantity | printed | corrected | evidence |",
        "|---|---|---|---|---|---|",
    ]
    rows += [
        f"| `{e.id}` | {e.equation} | {_cell(e.quantity)} | {_cell(e.printed)} | {_cell(e.corrected)} "
        f"| {', '.join(e.evidence)} |"
        for e in ERRATA
    ]
    return "\n".join(rows) + "\n"


def errata_markdown() -> str:
    """Return the full errata document, ``docs/errata.md``, generated from :data:`ERRATA`."""
    out = [
        "# Errata of the thesis equations",
        "",
        "Generated from `scara_pin.ERRATA` by `python scripts/update_docs.py`; "
        "a test keeps this file in sync.",
        f"Errors are stated at q = {EVIDENCE_Q} (rad, rad, m), q̇ = {EVIDENCE_V} with "
        "`scara_pin.thesis.parameters.GENERIC_PARAMETERS` (l1 = 0.45 m, l2 = 0.35 m, m1 = 3.7 kg, "
        "m2 = 2.1 kg, m3 = 1.3 kg, other values the defaults).",
        "",
        "Kinds: **numeric** — `scara_pin.thesis.closed_form` implements the printed form "
        "(`printed=True`) and "
        "`scara_pin.cross_check` verifies it deviates from Pinocchio exactly at the listed entries; "
        "**derivation** — an intermediate line, evaluated by the stated formula; "
        "**notation** — no numeric content; **symbolic** — found by the symbolic audit "
        "(`scara-pin audit`, `scara_pin.thesis.audit`): printed − derived simplifies to non-zero, "
        "corrected − "
        "derived to zero. Records of any kind list the printed objects audited symbolically.",
        "",
        f"{len(ERRATA)} records; {sum(bool(e.symbolic) for e in ERRATA)} with symbolic evidence.",
        "",
        "## Coverage of chapter 2 and Appendix A",
        "",
        "Every equation number of chapter 2 (2.1-2.51) and Appendix A (A.1-A.46). *checked, correct*: "
        "the printed object equals the SymPy derivation of the thesis arm (or of one generic DH link); "
        "*erratum*: it differs, the record explains; *not checkable*: why.",
        "",
        *_coverage_table(),
        "",
    ]
    for e in ERRATA:
        out += [
            f"## `{e.id}` — eq. {e.equation}",
            "",
            f"- **quantity**: {e.quantity}",
            f"- **printed**: {e.printed}",
            f"- **corrected**: {e.corrected}",
            f"- **kind**: {e.kind}"
            + (f" (evidence: {', '.join(e.evidence)})" if len(e.evidence) > 1 else ""),
            f"- **found by**: {e.found_by}",
        ]
        if e.symbolic:
            out.append("- **audited symbolically**: " + "; ".join(e.symbolic))
        if e.checks:
            out.append("- **checked entries**: " + ", ".join(f"`{fn}{list(idx)}`" for fn, idx in e.checks))
        if e.hidden_when:
            out.append("- **invisible when**: " + ", ".join(f"{a} = {b}" for a, b in e.hidden_when))
        if e.error is not None:
            out.append(f"- **size at the evidence state**: {e.error:.6g} {e.unit}")
        out.append("")
    return "\n".join(out)
