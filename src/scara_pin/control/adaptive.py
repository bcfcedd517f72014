"""Integral action and adaptive TSK computed torque: the thesis's future work (ch. 5).

Ch. 5 recommends "adaptive fuzzy controller[s]" and "tuning of fuzzy controller using adaptive
techniques". Three controllers extend the loops of :mod:`scara_pin.control.controllers`, keeping its
interface ``compute(q, v, q_d, v_d, a_d) -> (tau, u)`` for one robot ``(3,)`` / ``(1, 3)`` or
a batch ``(B, 3)``; their state lives in the controller and :meth:`reset` clears it.

- :class:`IntegralFuzzyComputedTorque` — the thesis loop plus K_i ∫e dt inside the computed
  torque, with conditional-integration anti-windup at the effort limits;
- :class:`IntegralFuzzyPD` — the model-free TSK loop plus K_i ∫e dt, same anti-windup;
- :class:`AdaptiveFuzzyComputedTorque` — the thesis loop plus a TSK compensator of the model
  error whose consequents adapt online by a Lyapunov law with projection onto a box.

Dry friction at velocity reversals. The thesis loop compensates the nominal arm's dry friction
with the sign of the *measured* speed. When a joint reverses, the plant sticks (|τ| below the
dry friction) while the measured speed still has the old sign, so the compensation pushes the
wrong way until the feedback has built up the break-away torque (measured with RK4: a 40 ms
stick and 6.6e-4 rad of error on joint 2, nominal plant). The loops here take the sign of the
dry-friction compensation from a reference speed that leads the motion (q̇_d for the integral
loops, Slotine & Li's q̇_r = q̇_d + Λ e for the adaptive one), the usual remedy (e.g.
Slotine & Li 1987, whose regressor evaluates friction at q̇_r).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.exceptions import ParameterError, StateError
from ..fuzzy.tsk import TSKFis
from ..model.arm import Arm
from ..thesis.robot import Robot
from .controllers import BatchDynamics, FuzzyComputedTorque, FuzzyGains, FuzzyPD, _gain

__all__ = [
    "AdaptiveFuzzyComputedTorque",
    "IntegralFuzzyComputedTorque",
    "IntegralFuzzyPD",
    "default_integral_gains",
]

Array = NDArray[np.float64]

INTEGRAL_POLE = 22.0
"""Default triple closed-loop pole p [rad/s] of :class:`IntegralFuzzyComputedTorque`.

A design choice: the largest round p whose start-up kick on the thesis scenario (arm at rest,
q̇_d(0) = 0.5 rad/s, so ė = 0.5 rad/s and u ≈ 3p · 0.5) stays below joint 1's 150 N·m limit
(141 N·m measured); p = 25 saturates it."""


def default_integral_gains(
    pole: float = INTEGRAL_POLE, error_range: ArrayLike = (0.02, 0.02, 0.01), fis: TSKFis | None = None
) -> tuple[FuzzyGains, float]:
    """Fuzzy gains and K_i placing the small-signal error dynamics at a triple pole -p.

    With u = ω² e + 2ζω ė + K_i ∫e (the TSK is linear near 0, see
    :meth:`FuzzyGains.from_bandwidth`) the error obeys e⃛ + 2ζω ë + ω² ė + K_i e = d'(t);
    (s + p)³ gives ω = √3 p, ζ = √3 / 2 and K_i = p³ [1/s³].

    Parameters
    ----------
    pole : float
        p in [rad/s].
    fis : TSKFis, optional
        The FIS whose slope at the origin scales the gains (default: the thesis FIS).

    Returns
    -------
    (FuzzyGains, float)
        The gains and K_i in [1/s³].
    """
    if not (math.isfinite(pole) and pole > 0):
        raise ParameterError(f"pole must be a positive number of rad/s, got {pole!r}")
    gains = FuzzyGains.from_bandwidth(
        omega=math.sqrt(3.0) * pole, zeta=math.sqrt(3.0) / 2.0, error_range=error_range, fis=fis
    )
    return gains, pole**3


def _limits(effort_limit: ArrayLike) -> Array:
    return _gain(effort_limit, "effort_limit")


def _check_state(state: Array | None, like: Array, what: str) -> Array:
    """Return the state (zeros shaped like ``like`` on first use) or raise on a shape change."""
    if state is None:
        return np.zeros(like.shape)
    if state.shape != like.shape:
        raise StateError(
            f"the {what} has shape {state.shape} but the inputs have shape {like.shape}; "
            f"call reset({like.shape[0] if like.ndim == 2 else None}) before a run of this size"
        )
    return state


class _Integral:
    """∫e dt with conditional integration (clamping), shared by the two integral loops.

    The integral z advances by e · T unless the commanded effort of that joint is at or
    beyond its limit *and* e would push it further out (sign(e_j) = sign(τ_j)): integrating
    then only winds up. The integral term acts on joint j's effort with the sign of e_j (the
    diagonal of D(q) is positive), so this test stops exactly the winding direction and lets
    the integral unwind at once when e changes sign (Åström & Hägglund, *Advanced PID
    Control*, 2006, §3.5 "Windup", conditional integration).
    """

    def __init__(self, ki: ArrayLike, effort_limit: ArrayLike, period: float) -> None:
        self.ki = _gain(ki, "ki", positive=False)
        self.effort_limit = _limits(effort_limit)
        self.period = period
        self.state: Array | None = None

    def reset(self, batch: int | None) -> None:
        self.state = None if batch is None else np.zeros((batch, 3))

    def term(self, e: Array) -> Array:
        self.state = _check_state(self.state, e, "integral state")
        out: Array = self.ki * self.state
        return out

    def advance(self, e: Array, tau: Array) -> None:
        state = _check_state(self.state, e, "integral state")
        winding = (np.abs(tau) >= self.effort_limit) & (e * tau > 0.0)
        self.state = np.where(winding, state, state + e * self.period)

    def describe(self) -> dict[str, Any]:
        return {
            "ki": self.ki.tolist(),
            "anti_windup": "conditional integration",
            "effort_limit": self.effort_limit.tolist(),
        }


def _coulomb_correction(nominal: Arm, v: Array, v_ref: Array) -> Array:
    """N f_c (sign(v_ref) - sign(v)): move the dry-friction compensation to ``v_ref``."""
    out: Array = nominal.friction_coefficients[1] * (np.sign(v_ref) - np.sign(v))
    return out


class IntegralFuzzyComputedTorque(FuzzyComputedTorque):
    """The thesis loop with integral action: τ = RNEA_nominal(q, q̇, q̈_d + u) + f_nominal.

    u = G_out · TSK(G_e e, G_de ė) + K_i z in [rad/s², rad/s², m/s²], z = ∫e dt advanced once
    per sample after τ is formed (z_{k+1} = z_k + T e_k), with conditional-integration
    anti-windup at ``effort_limit``: joint j stops integrating while |τ_j| ≥ its limit and
    sign(e_j) = sign(τ_j), the direction in which its integral term acts (D(q) has a positive
    diagonal), and resumes as soon as either changes (Åström & Hägglund, *Advanced PID
    Control*, 2006, §3.5). The dry-friction part of f_nominal
    takes the sign of q̇_d (module docstring). A constant model error, such as an unmodelled
    payload's weight on the prismatic joint, is rejected exactly; the default gains
    (:func:`default_integral_gains`, triple pole at 22 rad/s) attenuate a 1 rad/s disturbance
    ≈ 17 times more than the hand-set thesis loop (|p³ + j 3p²| / |ω² + j 2ω|, ω = 25).

    Parameters
    ----------
    nominal : Robot
        The controller's model of the arm (it may differ from the plant).
    effort_limit : array_like, shape (3,)
        The actuators' saturation [N·m, N·m, N] for the anti-windup (the plant's limits).
    ki : array_like, optional
        K_i per joint in [1/s³]; default from :func:`default_integral_gains`.
    gains : FuzzyGains, optional
        Default from :func:`default_integral_gains`.
    fis, period, batch_dynamics
        As for :class:`~scara_pin.control.controllers.FuzzyComputedTorque`.
    """

    def __init__(
        self,
        nominal: Robot,
        effort_limit: ArrayLike,
        ki: ArrayLike | None = None,
        gains: FuzzyGains | None = None,
        fis: TSKFis | None = None,
        period: float = 1e-3,
        batch_dynamics: BatchDynamics = "closed-form",
    ) -> None:
        default_gains, default_ki = default_integral_gains(fis=fis)
        super().__init__(nominal, gains or default_gains, fis, period, batch_dynamics)
        self.integral = _Integral(default_ki if ki is None else ki, effort_limit, self.period)

    def reset(self, batch: int | None = None) -> None:
        """Zero the integral (shape ``(batch, 3)``, or that of the first call if None)."""
        self.integral.reset(batch)

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the acceleration correction u (fuzzy + integral)."""
        e = q_d - q
        ui = self.integral.term(e)
        tau, u = super().compute(q, v, q_d, v_d, a_d + ui)
        tau = tau + _coulomb_correction(self.nominal, v, np.broadcast_to(v_d, v.shape))
        self.integral.advance(e, tau)
        return tau, u + ui

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition."""
        return super().describe() | {"kind": "fuzzy-ct-i", **self.integral.describe()}


class IntegralFuzzyPD(FuzzyPD):
    """Model-free TSK with integral action: τ = G_out · TSK(G_e e, G_de ė) + K_i z (+ g(q)).

    K_i in [N·m/(rad·s), N·m/(rad·s), N/(m·s)]; z = ∫e dt with the anti-windup of
    :class:`IntegralFuzzyComputedTorque`; ``u`` is τ without gravity.

    Parameters
    ----------
    effort_limit : array_like, shape (3,)
        The actuators' saturation [N·m, N·m, N] for the anti-windup.
    ki : array_like
        Default (3375, 1687.5, 5625): the default :class:`FuzzyPD` stiffness per joint
        (output scale × ω² = (675, 337.5, 1125), ω = 15 rad/s) times ω / 3, an integral
        corner well below the loop bandwidth (a design choice).
    gains, fis, gravity_nominal, period
        As for :class:`~scara_pin.control.controllers.FuzzyPD`.
    """

    def __init__(
        self,
        effort_limit: ArrayLike,
        ki: ArrayLike = (3375.0, 1687.5, 5625.0),
        gains: FuzzyGains | None = None,
        fis: TSKFis | None = None,
        gravity_nominal: Robot | None = None,
        period: float = 1e-3,
    ) -> None:
        super().__init__(gains, fis, gravity_nominal, period)
        self.integral = _Integral(ki, effort_limit, self.period)

    def reset(self, batch: int | None = None) -> None:
        """Zero the integral."""
        self.integral.reset(batch)

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the effort u without gravity (fuzzy + integral)."""
        e = q_d - q
        ui = self.integral.term(e)
        tau, u = super().compute(q, v, q_d, v_d, a_d)
        tau = tau + ui
        self.integral.advance(e, tau)
        return tau, u + ui

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition."""
        return super().describe() | {"kind": "fuzzy-pd-i", **self.integral.describe()}


def _hats(z: Array, n: int) -> Array:
    """Memberships ``(..., n)`` of n evenly spaced Ruspini triangles on [-1, 1] (shoulders at ±1)."""
    centres = np.linspace(-1.0, 1.0, n)
    out: Array = np.maximum(0.0, 1.0 - np.abs(np.clip(z, -1.0, 1.0)[..., None] - centres) * (0.5 * (n - 1)))
    return out


class AdaptiveFuzzyComputedTorque(FuzzyComputedTorque):
    """Thesis loop + an adaptive TSK compensator of the model error (direct adaptive fuzzy CT).

    Control law (τ in [N·m, N·m, N]):

        τ = RNEA_nominal(q, q̇, q̈_d + u) + f_nominal(q̇_r) + ŵ,
        u = G_out · TSK(G_e e, G_de ė)                        (the thesis loop, Fig. 4.3),
        ŵ_j = θ_jᵀ ξ(z_j),  z_j = (q̈_d,j / a_scale_j, q̇_d,j / v_scale_j)   (per joint),

    with Slotine & Li's sliding variable s = ė + Λ e and reference speed q̇_r = q̇_d + Λ e.
    ξ are the normalised firing strengths of a zero-order TSK system with ``terms`` × ``terms``
    rules, product AND and evenly spaced Ruspini triangles on each scaled input (bilinear
    interpolation, so it represents exactly any model error affine in q̈_d and q̇_d: a
    wrong payload weight, inertia or viscous friction). Its consequents θ adapt by

        θ̇_j = Proj_[-θ_max,j, θ_max,j]( γ_j ξ(z_j) s_j - σ θ_j ),

    implemented per sample as θ ← clip(θ + T (γ ξ s - σ θ), -θ_max, θ_max) after τ is formed,
    and frozen per joint while that joint's effort is saturated in the direction s_j would
    push it (as the integral loops' anti-windup).

    Source of the law. With u - Λ ė = ω s in the small-signal region of the TSK (gains from
    :meth:`FuzzyGains.from_bandwidth` with ζ = 1 and Λ = ω), the loop is Slotine & Li's
    adaptive computed torque, τ = D̂ q̈_r + Ĉ q̇ + ĝ + f̂ + K_D s + ŵ with K_D = ω D̂(q)
    (J.-J. E. Slotine and W. Li, "On the adaptive control of robot manipulators", Int. J.
    Robotics Research 6(3):49-59, 1987, eqs. for s, q̇_r and V = ½ sᵀ D s + ½ θ̃ᵀ Γ⁻¹ θ̃),
    with the physical regressor replaced by fuzzy basis functions ξ as in L.-X. Wang,
    "Stable adaptive fuzzy control of nonlinear systems", IEEE Trans. Fuzzy Systems
    1(2):146-155, 1993 (adaptive law θ̇ = γ ξ s, projection onto a constraint set). Along the
    closed loop D ṡ + C s = Δ - K_D s - ŵ + Ĉ s, Δ the model error: V̇ = -sᵀ(K_D - Ĉ) s + sᵀ ε
    (ε the fuzzy approximation error), so s and θ stay bounded and s → O(ε). The omitted
    Ĉ s (RNEA evaluates Ĉ at q̇, not q̇_r) is bounded by |Ĉ| |s|², small next to K_D at the
    arm's speeds. Projection (Ioannou & Sun, *Robust Adaptive Control*, 1996, ch. 8) keeps
    θ in the box whatever the noise; optional σ-modification (leakage, same chapter; its
    Γσ θ is written σ θ here, σ a rate in [1/s]) adds -σ θ. Regressors of the *desired*
    motion (not the measured one) keep sensor noise out of ξ (the desired-compensation idea
    of Sadegh & Horowitz, Int. J. Robotics Research 9(3):74-92, 1990).

    Parameters
    ----------
    nominal : Robot
        The controller's model of the arm.
    effort_limit : array_like, shape (3,)
        Actuator saturation [N·m, N·m, N] (freezes adaptation while saturated).
    omega : float
        Bandwidth ω = Λ in [rad/s] of the fuzzy PD (ζ = 1); default 25, the hand-set loop.
    adaptation_rate : array_like, optional
        γ per joint in [N·m/rad, N·m/rad, N·s/m] (torque per unit of s and second); default
        1000 s⁻² × the nominal arm's diagonal inertia d_j at q = 0 (a design choice). For one active
        rule the small-signal loop is (s + Λ)(s² + ω s + γ/d_j) with Λ = ω: γ/d_j = 1000 s⁻²
        puts the pair at ≈ 32 rad/s with damping ≈ 0.4, well above the trajectory's 1 rad/s.
    bound : array_like, optional
        θ_max per joint [N·m, N·m, N]; default 20 % of ``effort_limit`` (a design choice: the
        compensator may correct at most a fifth of the actuator's range).
    leakage : float
        σ in [1/s], with σ T < 1 (0: projection only).
    terms : int
        Triangles per compensator input (2..15); default 3 (9 rules per joint): coarse cells
        generalise along the trajectory, each rule learning from a longer stretch of it
        (5 terms: a 1.5 times larger steady error measured, payload doubled, masses +20 %).
    a_scale, v_scale : array_like, optional
        Desired acceleration and speed mapped to ±1 [rad/s², m/s²; rad/s, m/s]; defaults
        (10, 10, 2) (an assumed range) and the nominal arm's speed limits.
    fis, period, batch_dynamics
        As for :class:`~scara_pin.control.controllers.FuzzyComputedTorque`.
    """

    def __init__(
        self,
        nominal: Robot,
        effort_limit: ArrayLike,
        omega: float = 25.0,
        adaptation_rate: ArrayLike | None = None,
        bound: ArrayLike | None = None,
        leakage: float = 0.0,
        terms: int = 3,
        a_scale: ArrayLike = (10.0, 10.0, 2.0),
        v_scale: ArrayLike | None = None,
        fis: TSKFis | None = None,
        period: float = 1e-3,
        batch_dynamics: BatchDynamics = "closed-form",
    ) -> None:
        if not (math.isfinite(omega) and omega > 0):
            raise ParameterError(f"omega must be a positive number of rad/s, got {omega!r}")
        if not (math.isfinite(leakage) and 0 <= leakage * period < 1):
            raise ParameterError(f"leakage σ must be >= 0 [1/s] with σ · period < 1, got {leakage!r}")
        if not (isinstance(terms, int) and 2 <= terms <= 15):
            raise ParameterError(f"terms must be an integer in 2..15, got {terms!r}")
        gains = FuzzyGains.from_bandwidth(omega=omega, zeta=1.0, fis=fis)
        super().__init__(nominal, gains, fis, period, batch_dynamics)
        self.effort_limit = _limits(effort_limit)
        self.omega = float(omega)
        if adaptation_rate is None:
            adaptation_rate = 1000.0 * np.diag(nominal.mass_matrix(np.zeros(3)))
        self.adaptation_rate = _gain(adaptation_rate, "adaptation_rate", positive=False)
        self.bound = _gain(0.2 * self.effort_limit if bound is None else bound, "bound")
        self.leakage = float(leakage)
        self.terms = terms
        self.a_scale = _gain(a_scale, "a_scale")
        self.v_scale = _gain(nominal.velocity_limit if v_scale is None else v_scale, "v_scale")
        self._theta: Array | None = None
        self._theta_min: Array | None = None
        self._theta_max: Array | None = None

    def reset(self, batch: int | None = None) -> None:
        """Zero the consequents θ (``(3, R)``, or ``(batch, 3, R)``) and their recorded range."""
        r = self.terms**2
        self._theta = None if batch is None else np.zeros((batch, 3, r))
        self._theta_min = self._theta_max = None

    @property
    def parameters(self) -> Array:
        """Current consequents θ, ``(3, terms²)`` or ``(B, 3, terms²)``, in [N·m, N·m, N]."""
        if self._theta is None:
            raise StateError("no parameters yet: run the controller (or reset(batch)) first")
        theta: Array = self._theta.copy()
        return theta

    @property
    def parameter_range(self) -> tuple[Array, Array]:
        """Elementwise min and max of θ over every sample since :meth:`reset`."""
        if self._theta_min is None or self._theta_max is None:
            raise StateError("no samples yet since reset(): run the controller first")
        return self._theta_min.copy(), self._theta_max.copy()

    def basis(self, a_d: Array, v_d: Array) -> Array:
        """Normalised firing strengths ξ, shape ``(..., 3, terms²)``, of the desired motion."""
        mu_a = _hats(a_d / self.a_scale, self.terms)
        mu_v = _hats(v_d / self.v_scale, self.terms)
        xi: Array = (mu_a[..., :, None] * mu_v[..., None, :]).reshape(*mu_a.shape[:-1], -1)
        return xi

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the acceleration correction u of the fuzzy PD (ŵ is in τ only)."""
        e, de = q_d - q, v_d - v
        s = de + self.omega * e
        shape = (*q.shape, self.terms**2)
        theta = self._theta
        if theta is None:
            theta = np.zeros(shape)
        elif theta.shape != shape:
            raise StateError(
                f"the adaptive parameters have shape {theta.shape} but the inputs need {shape}; "
                f"call reset({q.shape[0] if q.ndim == 2 else None}) before a run of this size"
            )
        xi = self.basis(np.broadcast_to(a_d, q.shape), np.broadcast_to(v_d, q.shape))
        w = np.einsum("...r,...r->...", theta, xi)
        tau, u = super().compute(q, v, q_d, v_d, a_d)
        tau = tau + _coulomb_correction(self.nominal, v, v_d + self.omega * e) + w
        frozen = (np.abs(tau) >= self.effort_limit) & (s * tau > 0.0)
        gain = (self.period * self.adaptation_rate * np.where(frozen, 0.0, 1.0))[..., None]
        step = gain * xi * s[..., None] - (self.period * self.leakage) * theta
        bound = self.bound[..., None]
        self._theta = np.clip(theta + step, -bound, bound)
        lo, hi = self._theta_min, self._theta_max
        self._theta_min = self._theta.copy() if lo is None else np.minimum(lo, self._theta)
        self._theta_max = self._theta.copy() if hi is None else np.maximum(hi, self._theta)
        return tau, u

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition."""
        return super().describe() | {
            "kind": "fuzzy-ct-adaptive",
            "omega": self.omega,
            "adaptation_rate": self.adaptation_rate.tolist(),
            "bound": self.bound.tolist(),
            "leakage": self.leakage,
            "terms": self.terms,
            "a_scale": self.a_scale.tolist(),
            "v_scale": self.v_scale.tolist(),
            "effort_limit": self.effort_limit.tolist(),
        }
