"""The thesis closed form of the RRP SCARA arm, exactly as printed and corrected.

Every function takes ``printed``: ``True`` evaluates the thesis equation exactly as printed,
typos included (see :data:`scara_pin.ERRATA`); ``False`` (the default) is the corrected
physics, which agrees with Pinocchio to machine precision. All functions are vectorised over
leading batch axes: ``q`` of shape ``(..., 3)`` gives ``(..., 3)``, ``(..., 3, 3)`` or
``(..., 4, 4)`` results.

Joint variables q = (θ1 [rad], θ2 [rad], Δd3 [m]) and d3 = d3_offset + Δd3 (Table 4.1).
Shorthands as in the thesis: C1 = cos θ1, S12 = sin(θ1 + θ2), ...
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.arrays import BatchRows, as_joint_array
from ..core.exceptions import ParameterError, StateError, WorkspaceError
from ..core.friction import arm_side_coefficients, joint_friction
from .parameters import THESIS_G0, ScaraParameters

__all__ = [
    "IKSolution",
    "coriolis_centrifugal",
    "dh_transform",
    "end_effector_position",
    "end_effector_rotation",
    "forward_kinematics",
    "frame_transforms",
    "friction",
    "gravity",
    "inverse_dynamics",
    "inverse_kinematics",
    "link_mass_matrix",
    "link_transforms",
    "mass_matrix",
]

Array = NDArray[np.float64]


def _check_params(params: object) -> None:
    if not isinstance(params, ScaraParameters):
        raise ParameterError(
            f"params must be a ScaraParameters (e.g. ScaraParameters()), got {type(params).__name__}"
        )


def _trig(q: ArrayLike, params: object) -> tuple[Array, Array, Array, Array, Array, Array, Array]:
    """Return (C1, S1, C2, S2, C12, S12, q3) of validated joint positions (params checked too)."""
    _check_params(params)
    qa = as_joint_array(q, "q")
    t1, t2, q3 = qa[..., 0], qa[..., 1], qa[..., 2]
    return np.cos(t1), np.sin(t1), np.cos(t2), np.sin(t2), np.cos(t1 + t2), np.sin(t1 + t2), q3


def _matrix(rows: Sequence[Sequence[Any]], like: Array) -> Array:
    """Stack scalar/array entries into an array of shape ``like.shape + (n, m)``."""
    return np.stack(
        [np.stack([np.broadcast_to(e, like.shape) for e in row], axis=-1) for row in rows], axis=-2
    )


def dh_transform(
    theta: ArrayLike, d: ArrayLike, a: ArrayLike, alpha: ArrayLike, *, modified: bool = False
) -> Array:
    """Homogeneous transform of one Denavit-Hartenberg link, shape ``(..., 4, 4)``.

    Parameters
    ----------
    theta : array_like
        Joint angle θ_i in [rad].
    d : array_like
        Link offset d_i in [m].
    a : array_like
        Link length in [m]: a_i (standard) or a_{i-1} (modified).
    alpha : array_like
        Link twist in [rad]: α_i (standard) or α_{i-1} (modified).
    modified : bool
        ``False``: standard (distal) DH, T = Rz(θ_i) Dz(d_i) Dx(a_i) Rx(α_i), the convention
        of Table 2.1 and eqs. (A.1)-(A.3). ``True``: thesis eq. (2.1)/(2.2), Craig's
        modified DH, T = Rx(α_{i-1}) Dx(a_{i-1}) Rz(θ_i) Dz(d_i) (erratum ``2.1-convention``).
    """
    values = []
    for name, x in (("theta", theta), ("d", d), ("a", a), ("alpha", alpha)):
        try:
            arr = np.asarray(x, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise StateError(f"dh_transform: {name} must be real numbers, got {type(x).__name__}: {e}") from e
        if not np.all(np.isfinite(arr)):
            raise StateError(f"dh_transform: {name} must be finite, got {x!r:.80}")
        values.append(arr)
    try:
        th, dd, aa, al = np.broadcast_arrays(*values)
    except ValueError as e:
        shapes = [v.shape for v in values]
        raise StateError(
            f"dh_transform: theta, d, a, alpha must broadcast together, got shapes {shapes}"
        ) from e
    ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
    zero, one = np.zeros_like(th), np.ones_like(th)
    if modified:  # eq. (2.2)
        rows = [
            [ct, -st, zero, aa],
            [st * ca, ct * ca, -sa, -sa * dd],
            [st * sa, ct * sa, ca, ca * dd],
            [zero, zero, zero, one],
        ]
    else:
        rows = [
            [ct, -st * ca, st * sa, aa * ct],
            [st, ct * ca, -ct * sa, aa * st],
            [zero, sa, ca, dd],
            [zero, zero, zero, one],
        ]
    return _matrix(rows, th)


def link_transforms(q: ArrayLike, params: ScaraParameters, *, printed: bool = False) -> Array:
    """Link transforms T_1^0, T_2^1, T_3^2 stacked, shape ``(..., 3, 4, 4)``.

    Corrected: standard DH over Table 2.1 rows (θ1, 0, l1, 0), (θ2, 0, l2, 0), (0, d3, 0, 0).
    Printed: eq. (A.1) T_1^0 with P_y = l1 C1; eq. (A.3) T_2^1 with entry (2,2) = C1 and
    P_y = l2 C2; eq. (A.2) "T_3^2" printed as a copy of T_1^0.
    """
    c1, s1, c2, s2, _, _, q3 = _trig(q, params)
    p = params
    z, o = np.zeros_like(c1), np.ones_like(c1)
    d3 = p.d3_offset + q3
    if printed:
        t10 = [[c1, -s1, z, p.l1 * c1], [s1, c1, z, p.l1 * c1], [z, z, o, z], [z, z, z, o]]
        t21 = [[c2, -s2, z, p.l2 * c2], [s2, c1, z, p.l2 * c2], [z, z, o, z], [z, z, z, o]]
        t32 = t10
    else:
        t10 = [[c1, -s1, z, p.l1 * c1], [s1, c1, z, p.l1 * s1], [z, z, o, z], [z, z, z, o]]
        t21 = [[c2, -s2, z, p.l2 * c2], [s2, c2, z, p.l2 * s2], [z, z, o, z], [z, z, z, o]]
        t32 = [[o, z, z, z], [z, o, z, z], [z, z, o, d3], [z, z, z, o]]
    return np.stack([_matrix(t, c1) for t in (t10, t21, t32)], axis=-3)


def frame_transforms(q: ArrayLike, params: ScaraParameters, *, printed: bool = False) -> Array:
    """Frames of links 1-3 in the base frame, T_1^0, T_2^0, T_3^0, shape ``(..., 3, 4, 4)``.

    Thesis eq. (2.3): T_i^0 = T_1^0 ... T_i^{i-1}. Printed: (A.1), (A.4) H_2^0 and (A.5)
    H_3^0, whose P_y reads l1 C1 + l2 C12 and whose bottom row of (A.5) is 0 0 0 0.
    """
    if not printed:
        T = link_transforms(q, params)
        t20 = T[..., 0, :, :] @ T[..., 1, :, :]
        return np.stack([T[..., 0, :, :], t20, t20 @ T[..., 2, :, :]], axis=-3)
    c1, _, _, _, c12, s12, q3 = _trig(q, params)
    p = params
    z, o = np.zeros_like(c1), np.ones_like(c1)
    px = p.l1 * c1 + p.l2 * c12
    h10 = link_transforms(q, params, printed=True)[..., 0, :, :]
    h20 = [[c12, -s12, z, px], [s12, c12, z, px], [z, z, o, z], [z, z, z, o]]
    h30 = [[c12, -s12, z, px], [s12, c12, z, px], [z, z, o, p.d3_offset + q3], [z, z, z, z]]
    return np.stack([h10, _matrix(h20, c1), _matrix(h30, c1)], axis=-3)


def forward_kinematics(q: ArrayLike, params: ScaraParameters, *, printed: bool = False) -> Array:
    """End-effector pose T_3^0 in the base frame, shape ``(..., 4, 4)`` (thesis eq. A.5).

    Corrected: rotation Rz(θ1 + θ2), position (l1 C1 + l2 C12, l1 S1 + l2 S12, d3).
    """
    return frame_transforms(q, params, printed=printed)[..., 2, :, :]


def end_effector_position(q: ArrayLike, params: ScaraParameters, *, printed: bool = False) -> Array:
    """End-effector position (P_x, P_y, P_z) in [m], shape ``(..., 3)`` (thesis eq. A.6).

    Corrected: P_x = l1 C1 + l2 C12, P_y = l1 S1 + l2 S12, P_z = d3 = d3_offset + Δd3.
    Printed (A.6): P_y = l2 C12 + l1 S1.
    """
    c1, s1, _, _, c12, s12, q3 = _trig(q, params)
    p = params
    py = p.l2 * c12 + p.l1 * s1 if printed else p.l1 * s1 + p.l2 * s12
    return np.stack([p.l1 * c1 + p.l2 * c12, py, p.d3_offset + q3], axis=-1)


def end_effector_rotation(q: ArrayLike, params: ScaraParameters, *, printed: bool = False) -> Array:
    """End-effector orientation (r_ij) in the base frame, shape ``(..., 3, 3)`` (eq. A.6).

    Corrected: Rz(θ1 + θ2). Printed (A.6): third row r31 = S12, r32 = C12, r33 = 1.
    """
    _, _, _, _, c12, s12, _ = _trig(q, params)
    z, o = np.zeros_like(c12), np.ones_like(c12)
    third = [s12, c12, o] if printed else [z, z, o]
    return _matrix([[c12, -s12, z], [s12, c12, z], third], c12)


def link_mass_matrix(q: ArrayLike, params: ScaraParameters, *, printed: bool = False) -> Array:
    """Link inertia matrix D(q) without motor inertia in [kg·m², kg·m, kg], ``(..., 3, 3)``.

    Thesis eq. (A.42). Links 1-2 uniform rods (I_zz = m l²/3 about the joint), link 3 a point
    mass. Corrected::

        D11 = m1 l1²/3 + m2 (l1² + l2²/3 + l1 l2 C2) + m3 (l1² + l2² + 2 l1 l2 C2)
        D12 = D21 = m2 (l2²/3 + l1 l2 C2 / 2) + m3 (l2² + l1 l2 C2)
        D22 = m2 l2²/3 + m3 l2²,   D33 = m3,   D13 = D23 = 0

    Printed: D11 has m2 l2² where m3 l2² belongs; D12 reads
    m2 l2²/3 + ½ m2 l2 l2 C2 + m3 l2² + m3 l2 l2 (no C2).
    """
    _, _, c2, _, _, _, q3 = _trig(q, params)
    p = params
    l1, l2, m1, m2, m3 = p.l1, p.l2, p.m1, p.m2, p.m3
    z = np.zeros_like(c2)
    if printed:
        d11 = (
            m1 * l1**2 / 3
            + m2 * l2**2 / 3
            + m2 * l1**2
            + m2 * l1 * l2 * c2
            + m2 * l2**2
            + 2 * m3 * l1 * l2 * c2
            + m3 * l1**2
        )
        d12 = m2 * l2**2 / 3 + 0.5 * m2 * l2 * l2 * c2 + m3 * l2**2 + m3 * l2 * l2 + z
        d21 = m2 * l2**2 / 3 + 0.5 * m2 * l1 * l2 * c2 + m3 * l2**2 + m3 * l1 * l2 * c2
    else:
        d11 = (
            m1 * l1**2 / 3 + m2 * (l1**2 + l2**2 / 3 + l1 * l2 * c2) + m3 * (l1**2 + l2**2 + 2 * l1 * l2 * c2)
        )
        d12 = d21 = m2 * (l2**2 / 3 + 0.5 * l1 * l2 * c2) + m3 * (l2**2 + l1 * l2 * c2)
    d22 = m2 * l2**2 / 3 + m3 * l2**2 + z
    return _matrix([[d11, d12, z], [d21, d22, z], [z, z, m3 + z]], q3)


def mass_matrix(q: ArrayLike, params: ScaraParameters, *, printed: bool = False) -> Array:
    """Joint-space inertia matrix D(q) + J, ``(..., 3, 3)`` (thesis eqs. A.43-A.44, 2.51).

    Corrected: :func:`link_mass_matrix` plus diag(N1² J1, N2² J2, N3² J3). Printed (A.44):
    D11 keeps the m2 l2² slip of (A.42), D12 is right, D21 reads m3 l2 l2 C2 for m3 l1 l2 C2.
    """
    if not printed:
        return link_mass_matrix(q, params) + np.diag(params.armature)
    _, _, c2, _, _, _, _ = _trig(q, params)
    p = params
    D = link_mass_matrix(q, params, printed=True) + np.diag(p.armature)  # D11: A.42's + N1² J1
    D[..., 0, 1] = D[..., 1, 0]  # (A.44) prints for D12 what (A.42) prints for D21
    D[..., 1, 0] = (
        p.m2 * p.l2**2 / 3 + 0.5 * p.m2 * p.l1 * p.l2 * c2 + p.m3 * p.l2**2 + p.m3 * p.l2 * p.l2 * c2
    )
    return D


def coriolis_centrifugal(
    q: ArrayLike, v: ArrayLike, params: ScaraParameters, *, printed: bool = False
) -> Array:
    """Centrifugal and Coriolis vector h = C(q, q̇) q̇ in [N·m, N·m, N], ``(..., 3)``.

    Thesis eqs. (A.37)/(A.38), from the Christoffel symbols (2.48). With
    H = (m2/2 + m3) l1 l2 S2, corrected::

        h1 = -H (2 q̇1 q̇2 + q̇2²),   h2 = H q̇1²,   h3 = 0

    Printed: the q̇2² term of h1 and the q̇1² term of h2 carry (½ m2 - m3) instead of
    (½ m2 + m3); the Christoffel symbols (2.34)-(2.35) themselves are right.
    """
    _, _, _, s2, _, _, _ = _trig(q, params)
    va = as_joint_array(v, "v")
    p = params
    w1, w2 = va[..., 0], va[..., 1]
    k = p.l1 * p.l2 * s2
    if printed:
        h1 = (-2 * p.m3 * k - p.m2 * k) * w1 * w2 - (0.5 * p.m2 * k - p.m3 * k) * w2**2
        h2 = (0.5 * p.m2 * k - p.m3 * k) * w1**2
    else:
        H = (0.5 * p.m2 + p.m3) * k
        h1 = -H * (2.0 * w1 * w2 + w2**2)
        h2 = H * w1**2
    return np.stack(np.broadcast_arrays(h1, h2, np.zeros_like(h1)), axis=-1)


def gravity(q: ArrayLike, params: ScaraParameters, *, printed: bool = False) -> Array:
    """Generalised gravity force g(q) = ∂P/∂q in [N·m, N·m, N], ``(..., 3)`` (thesis eq. A.46).

    Corrected: (0, 0, m3 g0): z is up, so holding the quill takes +m3 g0 on joint 3; the
    revolute axes are vertical and feel no gravity. Printed: (0, 0, -9.8062), an acceleration
    in [m/s²] with the sign of the gravity vector, not a generalised force.
    """
    _, _, _, _, _, _, q3 = _trig(q, params)
    value = -THESIS_G0 if printed else params.m3 * params.g0
    z = np.zeros_like(q3)
    return np.stack([z, z, z + value], axis=-1)


_BATCH_FRICTION = BatchRows()
"""The friction coefficients of the last thesis-arm batch, ``(B, 3)`` (:func:`inverse_dynamics`)."""


@lru_cache(maxsize=64)
def _friction_coefficients(params: ScaraParameters, printed: bool) -> tuple[Array, Array]:
    return arm_side_coefficients(
        params.gear_ratio, params.viscous_friction, params.coulomb_friction, printed=printed
    )


def friction(v: ArrayLike, params: ScaraParameters, *, printed: bool = False) -> Array:
    """Joint friction f(q̇) in [N·m, N·m, N], ``(..., 3)`` (thesis eq. A.45).

    Motor-side viscous f_v = (f1, f2, f3) and dry f_c = (f4, f5, f6) seen through the drive
    of ratio N. Corrected: f_i = N_i² f_v,i q̇_i + N_i f_c,i sign(q̇_i) (a torque is
    multiplied by N once, a velocity-proportional one twice). Printed:
    f_i = N_i² (f_v,i q̇_i + f_c,i sign(q̇_i)). sign(0) = 0: no dry friction at rest.
    """
    _check_params(params)
    return joint_friction(as_joint_array(v, "v"), *_friction_coefficients(params, printed))


def inverse_dynamics(
    q: ArrayLike, v: ArrayLike, a: ArrayLike, params: ScaraParameters, *, check: bool = True
) -> Array:
    """Joint efforts τ = (D(q) + J) q̈ + h(q, q̇) + f(q̇) + g(q), ``(..., 3)`` (thesis eq. 2.51).

    The corrected closed form (eqs. A.38, A.44, A.45, A.46) evaluated entry by entry, without
    forming D: the vectorised twin of Pinocchio's RNEA plus friction, used by the controllers
    for batches of robots (it agrees with Pinocchio to ~1e-13, tested). ``check=False`` skips
    the validation of trusted float64 arrays of equal shape (inner loops).
    """
    if check:
        _check_params(params)
        qa, va, aa = as_joint_array(q, "q"), as_joint_array(v, "v"), as_joint_array(a, "a")
        try:
            qa, va, aa = np.broadcast_arrays(qa, va, aa)
        except ValueError as e:
            raise StateError(
                f"q, v and a must broadcast together, got shapes {qa.shape}, {va.shape}, {aa.shape}"
            ) from e
    else:
        qa, va, aa = cast(Array, q), cast(Array, v), cast(Array, a)
    p = params
    l1, l2, m2, m3 = p.l1, p.l2, p.m2, p.m3
    j1, j2, j3 = p.armature
    k = l1 * l2
    c2, s2 = np.cos(qa[..., 1]), np.sin(qa[..., 1])
    d11 = (p.m1 * l1**2 / 3 + m2 * (l1**2 + l2**2 / 3) + m3 * (l1**2 + l2**2) + j1) + ((m2 + 2 * m3) * k) * c2
    d12 = (m2 * l2**2 / 3 + m3 * l2**2) + ((0.5 * m2 + m3) * k) * c2
    d22 = m2 * l2**2 / 3 + m3 * l2**2 + j2
    H = ((0.5 * m2 + m3) * k) * s2
    w1, w2, a1, a2 = va[..., 0], va[..., 1], aa[..., 0], aa[..., 1]
    viscous, coulomb = _friction_coefficients(p, False)
    if va.ndim == 2:  # a batch: full-size coefficients (see BatchRows)
        viscous, coulomb = _BATCH_FRICTION(va.shape[0], viscous, coulomb)
    tau = joint_friction(va, viscous, coulomb)
    tau[..., 0] += d11 * a1 + d12 * a2 - H * (2.0 * w1 * w2 + w2 * w2)
    tau[..., 1] += d12 * a1 + d22 * a2 + H * (w1 * w1)
    tau[..., 2] += (m3 + j3) * aa[..., 2] + m3 * p.g0
    if check and not np.all(np.isfinite(tau)):
        raise StateError(
            f"the efforts overflow for this state (max |v| = {np.abs(va).max():.3g}, "
            f"max |a| = {np.abs(aa).max():.3g}): give physically meaningful values"
        )
    return tau


@dataclass(frozen=True)
class IKSolution:
    """Both elbow solutions of the SCARA inverse kinematics.

    Attributes
    ----------
    positive : ndarray, shape (..., 3)
        Joint positions with θ2 ≥ 0 (θ2 = +acos, thesis eq. A.14).
    negative : ndarray, shape (..., 3)
        Joint positions with θ2 ≤ 0 (θ2 = -acos).
    """

    positive: Array
    negative: Array


def inverse_kinematics(position: ArrayLike, params: ScaraParameters, *, printed: bool = False) -> IKSolution:
    """Joint positions reaching an end-effector position, both elbows (thesis A.12-A.17).

    Parameters
    ----------
    position : array_like, shape (..., 3)
        Target (x, y, z) in [m], base frame.
    params : ScaraParameters
        Arm parameters; ``z`` maps to Δd3 = z - d3_offset.
    printed : bool
        ``False``: θ2 = ±acos((x² + y² - l1² - l2²) / (2 l1 l2)) (A.14) and
        θ1 = atan2(y, x) - atan2(l2 S2, l1 + l2 C2), wrapped to (-π, π].
        ``True``: eqs. (A.16)-(A.17) as printed, θ1 = asin(l2 S2 / √(x² + y²)) + atan(y / x),
        used with both signs of θ2.

    Returns
    -------
    IKSolution
        ``positive`` (θ2 ≥ 0) and ``negative`` (θ2 ≤ 0) solutions, each ``(..., 3)``.

    Raises
    ------
    WorkspaceError
        If a target is out of reach: √(x² + y²) outside [|l1 - l2|, l1 + l2], or
        z - d3_offset outside the prismatic joint's limits (thesis §2.2, step 8).
    """
    _check_params(params)
    pos = as_joint_array(position, "position")
    p = params
    x, y, zc = pos[..., 0], pos[..., 1], pos[..., 2]
    r2 = x**2 + y**2
    cos2 = (r2 - p.l1**2 - p.l2**2) / (2.0 * p.l1 * p.l2)
    bad = np.abs(cos2) > 1.0 + 1e-12
    q3 = zc - p.d3_offset
    lo, hi = p.position_lower[2], p.position_upper[2]
    bad_z = (q3 < lo - 1e-12) | (q3 > hi + 1e-12)
    mask = bad | bad_z
    if np.any(mask):
        idx = tuple(int(i) for i in np.argwhere(mask)[0])
        raise WorkspaceError(
            f"target {pos[idx].tolist()} (batch index {idx}) is outside the workspace: planar reach "
            f"√(x²+y²) = {float(np.sqrt(r2[idx])):.6g} m must lie in [{abs(p.l1 - p.l2):.6g}, "
            f"{p.l1 + p.l2:.6g}] m and z in [{p.d3_offset + lo:.6g}, {p.d3_offset + hi:.6g}] m "
            "(thesis §2.2, step 8: no solution means the target is outside the workspace)"
        )
    t2 = np.arccos(np.clip(cos2, -1.0, 1.0))
    sols = []
    for th2 in (t2, -t2):
        if printed:
            r = np.sqrt(r2)
            if np.any(r == 0.0):
                raise StateError("printed eq. (A.17) divides by √(x² + y²), undefined at x = y = 0")
            with np.errstate(divide="ignore"):
                th1 = np.arcsin(np.clip(p.l2 * np.sin(th2) / r, -1.0, 1.0)) + np.arctan(y / x)
        else:
            th1 = np.arctan2(y, x) - np.arctan2(p.l2 * np.sin(th2), p.l1 + p.l2 * np.cos(th2))
            th1 = np.pi - np.mod(np.pi - th1, 2.0 * np.pi)
        sols.append(np.stack([th1, th2, q3], axis=-1))
    return IKSolution(positive=sols[0], negative=sols[1])
