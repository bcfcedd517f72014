"""Control laws with one small interface: ``controller(q, v, q_d, v_d, a_d) -> (tau, u)``.

All controllers accept one robot, arrays of shape ``(n,)``, or a batch ``(B, n)``, for an arm
of n joints (n = 3 for the thesis arm); gains may be ``(n,)`` or ``(B, n)`` (one row per
robot). Calling a controller validates its inputs; simulators call :meth:`Controller.compute`
directly with arrays they own. ``tau`` is the commanded joint effort in [N·m] (revolute) or
[N] (prismatic) before saturation; ``u`` is the controller's correction signal (documented
per class). Errors are e = q_d - q and ė = q̇_d - q̇.

- :class:`FuzzyComputedTorque` — the thesis structure (§3.3.6, Fig. 4.2-4.3): a TSK fuzzy
  controller per joint maps (G_e e, G_de ė) to an acceleration correction u inside a
  nonlinear-feedback (computed-torque) loop, τ = D(q)(q̈_d + u) + h(q, q̇) + f(q̇) + g(q),
  evaluated with Pinocchio's RNEA on the controller's own model of the arm, ``nominal``;
- :class:`FuzzyPD` — model-free decentralised TSK, τ = G_out · TSK(...) (+ g(q) optionally);
- baselines :class:`PID` and :class:`ComputedTorquePD`.
"""

from __future__ import annotations

import functools
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.arrays import BatchRows, as_joint_array, is_finite_number
from ..core.exceptions import ParameterError, StateError
from ..core.limits import check_limit
from ..fuzzy.tsk import TSKFis, thesis_fis
from ..model.arm import Arm
from ..thesis import closed_form
from ..thesis.robot import Robot

__all__ = [
    "PID",
    "ComputedTorquePD",
    "Controller",
    "FuzzyComputedTorque",
    "FuzzyGains",
    "FuzzyPD",
]

Array = NDArray[np.float64]


def _gain(x: ArrayLike, name: str, *, positive: bool = True, n: int | None = None) -> Array:
    """Gains per joint: a scalar for every joint (n, default 3), ``(n,)`` or ``(B, n)``."""
    try:
        if isinstance(x, str | bytes):  # np.array("1") would give a number
            raise TypeError(f"a {type(x).__name__}")
        arr = np.array(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ParameterError(f"{name} must be numbers (a scalar, (n,) or (B, n)), got {x!r}: {e}") from e
    if arr.ndim == 0:
        arr = np.full(3 if n is None else n, float(arr))
    size = arr.shape[-1] if n is None and arr.ndim else n
    if arr.ndim not in (1, 2) or arr.shape[-1] != size or arr.shape[-1] < 1:
        want = "n" if size is None else size
        raise ParameterError(f"{name} must have shape ({want},) or (B, {want}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite, got {arr.tolist()}")
    if np.any(arr < 0) or (positive and np.any(arr == 0)):
        raise ParameterError(f"{name} must be {'> 0' if positive else '>= 0'} per joint, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


class Controller(ABC):
    """A control law sampled every ``period`` seconds (zero-order hold in between)."""

    period: float = 1e-3
    joints: int = 3
    """Number of joints n of the arrays the controller takes."""

    def reset(self, batch: int | None = None) -> None:  # noqa: B027 - stateless controllers keep the default
        """Clear internal state before a run (``batch``: number of robots, or None for one)."""

    def __call__(
        self, q: ArrayLike, v: ArrayLike, q_d: ArrayLike, v_d: ArrayLike, a_d: ArrayLike
    ) -> tuple[Array, Array]:
        """Return the commanded effort ``tau`` and the correction signal ``u``.

        Raises
        ------
        StateError
            If an input is not ``(n,)`` or ``(B, n)``, holds NaN/inf, ``q`` and ``v`` differ in
            shape, a desired row count is neither 1 nor that of ``q``, or the result is not
            finite (a state far outside the arm's range, e.g. q̇ = 1e200 rad/s).
        """
        n = self.joints
        qa, va = as_joint_array(q, "q", n=n, max_ndim=2), as_joint_array(v, "v", n=n, max_ndim=2)
        if qa.shape != va.shape:
            raise StateError(f"q and v must have the same shape, got {qa.shape} and {va.shape}")
        desired = [
            as_joint_array(x, w, n=n, max_ndim=2) for x, w in ((q_d, "q_d"), (v_d, "v_d"), (a_d, "a_d"))
        ]
        rows = qa.shape[0] if qa.ndim == 2 else 1
        for x, w in zip(desired, ("q_d", "v_d", "a_d"), strict=True):
            if x.ndim == 2 and x.shape[0] not in (1, rows):
                raise StateError(f"{w} has {x.shape[0]} rows for {rows} robots: give ({n},) or ({rows}, {n})")
        with np.errstate(over="ignore", invalid="ignore"):  # a non-finite result is refused below
            tau, u = self.compute(qa, va, *desired)
        finite = np.isfinite(tau) & np.isfinite(u)
        if not finite.all():
            i = int(np.argwhere(~finite.reshape(-1, n))[0, 0])  # the first robot concerned
            q_i, v_i = qa.reshape(-1, n)[i].tolist(), va.reshape(-1, n)[i].tolist()
            raise StateError(
                "the controller's effort is not finite at this state (|q̇| or |q| far outside the arm's "
                f"range?): q = {q_i}, q̇ = {v_i}" + (f" (robot {i})" if qa.ndim == 2 else "")
            )
        return tau, u

    @abstractmethod
    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Unchecked :meth:`__call__`: trusted float64 arrays, ``q``/``v`` of equal shape."""

    @abstractmethod
    def describe(self) -> dict[str, Any]:
        """JSON-ready definition (kind, gains, nominal arm) for result metadata."""


THESIS_ERROR_RANGE = (0.04, 0.04, 0.01)
"""Default error range of :meth:`FuzzyGains.from_bandwidth` for the thesis arm [rad, rad, m]
(an assumption: the thesis gives no gains)."""

ARM_ERROR_RANGE = 0.04
"""Default error range of :meth:`FuzzyGains.from_bandwidth` per joint of any other arm [rad or m]
(an assumption)."""


@dataclass(frozen=True, init=False)
class FuzzyGains:
    """The nine gains of the thesis block diagram (Fig. 4.3), per joint (3n for an arm of n joints).

    A scalar gives every joint the same gain; scalars make 3 joints unless another gain is
    ``(n,)``.

    Attributes
    ----------
    error : ndarray, shape (n,) or (B, n)
        G1, G3, G5: error e → universe units, in [1/rad, 1/rad, 1/m] (thesis arm).
    rate : ndarray
        G2, G4, G6: error rate ė → universe units, in [s/rad, s/rad, s/m].
    output : ndarray
        G7, G8, G9: TSK output → correction u (an acceleration for
        :class:`FuzzyComputedTorque`, an effort for :class:`FuzzyPD`).
    """

    error: Array
    rate: Array
    output: Array

    def __init__(self, error: ArrayLike, rate: ArrayLike, output: ArrayLike) -> None:
        sizes = {np.shape(x)[-1] for x in (error, rate, output) if np.ndim(x) > 0}
        if len(sizes) > 1:
            raise ParameterError(
                f"FuzzyGains error, rate and output must have one size per joint, got {sorted(sizes)}"
            )
        n = sizes.pop() if sizes else 3
        for name, value in (("error", error), ("rate", rate), ("output", output)):
            object.__setattr__(self, name, _gain(value, f"FuzzyGains.{name}", n=n))

    @property
    def joints(self) -> int:
        """Number of joints n."""
        return int(self.error.shape[-1])

    @functools.cached_property
    def lists(self) -> tuple[list[float], list[float], list[float]]:
        """``error``, ``rate`` and ``output`` of one robot ``(n,)`` as lists of floats (the 1 kHz loop)."""
        return self.error.tolist(), self.rate.tolist(), self.output.tolist()

    @functools.cached_property
    def rows(self) -> BatchRows:
        """Cache of ``error``, ``rate`` and ``output`` as ``(B, n)`` arrays (see ``BatchRows``).

        :class:`~scara_pin.core.arrays.BatchRows`: numpy is 6x slower on an ``(n,)`` operand
        broadcast over ``(B, n)`` than on two ``(B, n)`` arrays.
        """
        return BatchRows()

    @classmethod
    def from_bandwidth(
        cls,
        omega: ArrayLike = 25.0,
        zeta: ArrayLike = 1.0,
        error_range: ArrayLike = THESIS_ERROR_RANGE,
        fis: TSKFis | None = None,
        output_scale: ArrayLike = 1.0,
        joints: int | None = None,
    ) -> FuzzyGains:
        """Gains giving the small-signal error dynamics ë + 2ζω ė + ω² e = 0.

        Near the origin the FIS output grows with slope k_1 along the error axis and k_2 along
        the rate axis (for the thesis FIS k = PS / 45 per universe unit: Ruspini triangles 45
        wide, PS = 0.0431). With G_e = (universe half-width) / error_range (an error of
        ``error_range`` saturates the universe), G_out = ω² / (k_1 G_e) and
        G_de = 2ζω / (k_2 G_out), the correction behaves like u = ω² e + 2ζω ė for small
        errors along either axis (min-AND makes the diagonal steeper).

        Parameters
        ----------
        omega : float or array
            Closed-loop bandwidth ω in [rad/s] per joint.
        zeta : float or array
            Damping ratio ζ per joint.
        error_range : float or array
            Error that saturates the universe, in [rad] or [m] per joint; the default
            :data:`THESIS_ERROR_RANGE` is the thesis arm's, and becomes 0.04 per joint when
            ``joints`` is given (both assumptions).
        fis : TSKFis, optional
            The FIS (default :func:`thesis_fis`); its universe half-width and the slope of
            its output at the origin set the scaling.
        output_scale : float or array
            Extra factor on G_out (``output_scale * ω²`` is then the small-signal stiffness
            per unit of the correction's effect, e.g. an inertia for :class:`FuzzyPD`).
        joints : int, optional
            Number of joints n (default 3, the thesis arm); every other argument broadcasts
            to ``(n,)``.
        """
        fis = fis or thesis_fis()
        (lo1, hi1), (lo2, hi2) = fis.inputs[0].universe, fis.inputs[1].universe
        half, h1, h2 = 0.5 * (hi1 - lo1), 1e-6 * (hi1 - lo1), 1e-6 * (hi2 - lo2)
        k1 = float(fis.evaluate(h1, 0.0) - fis.evaluate(-h1, 0.0)) / (2 * h1)
        k2 = float(fis.evaluate(0.0, h2) - fis.evaluate(0.0, -h2)) / (2 * h2)
        if not (k1 > 0 and k2 > 0):
            raise ParameterError(f"the FIS output must increase with both inputs at 0, slopes {k1}, {k2}")
        if joints is not None and error_range is THESIS_ERROR_RANGE:  # the default, for n joints
            error_range = ARM_ERROR_RANGE
        n = 3 if joints is None else joints
        if isinstance(n, bool) or not (isinstance(n, int) and n >= 1):
            raise ParameterError(f"joints must be a positive integer, got {joints!r}")
        check_limit("urdf_joints", n, f"gains for {n} joints")
        try:
            w, z, er, scale = (
                np.broadcast_to(np.asarray(x, dtype=np.float64), (n,))
                for x in (omega, zeta, error_range, output_scale)
            )
        except ValueError as e:
            raise ParameterError(f"from_bandwidth: every argument must be a scalar or {n} values: {e}") from e
        for name, x in (("omega", w), ("zeta", z), ("error_range", er), ("output_scale", scale)):
            _gain(x, f"from_bandwidth: {name}", n=n)  # finite and > 0 per joint
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):  # refused just below
            ge = half / er
            out = scale * w**2 / (k1 * ge)
            rate = scale * 2 * z * w / (k2 * out)
        if not (np.isfinite(ge).all() and np.isfinite(out).all() and np.isfinite(rate).all()):
            raise ParameterError(
                f"from_bandwidth: omega {w.tolist()} rad/s, zeta {z.tolist()} and error_range {er.tolist()} "
                "give gains beyond float64 (G_out ∝ ω² error_range, G_de ∝ ζ / (ω error_range)): "
                "give a smaller omega or zeta, or a larger error_range"
            )
        return cls(error=ge, rate=rate, output=out)

    def as_thesis_dict(self) -> dict[str, Any]:
        """Return the gains under the thesis's names G1-G9 (Fig. 4.3)."""
        e, r, o = (np.asarray(x).tolist() for x in (self.error, self.rate, self.output))
        return {"G1,G3,G5 (error)": e, "G2,G4,G6 (rate)": r, "G7,G8,G9 (output)": o}


BatchDynamics = Literal["closed-form", "pinocchio"]


def _check_backend(name: str | None, nominal: Arm) -> BatchDynamics:
    """Return the batch backend: ``None`` is the closed form for the thesis arm, Pinocchio for any other."""
    if name is None:
        return "closed-form" if isinstance(nominal, Robot) else "pinocchio"
    if name not in ("closed-form", "pinocchio"):
        raise ParameterError(f"batch_dynamics must be 'closed-form' or 'pinocchio', got {name!r}")
    if name == "closed-form" and not isinstance(nominal, Robot):
        raise ParameterError("batch_dynamics='closed-form' exists for the thesis arm only; use 'pinocchio'")
    return name  # type: ignore[return-value]


def _check_arm(nominal: object, what: str) -> None:
    """Refuse a controller's model of the arm that is not an :class:`~scara_pin.model.arm.Arm`."""
    if not isinstance(nominal, Arm):
        raise ParameterError(
            f"{what} must be an Arm, e.g. scara_pin.load_robot() (the thesis arm) or "
            f"scara_pin.load_robot('panda'), got {type(nominal).__name__}"
        )


def _check_joints(gains: Array | FuzzyGains, nominal: Arm | None, what: str) -> int:
    """Return the number of joints of ``gains``, which must match ``nominal``'s."""
    if not isinstance(gains, FuzzyGains | np.ndarray):
        raise ParameterError(
            f"{what} must be a FuzzyGains (e.g. FuzzyGains.from_bandwidth()), got {type(gains).__name__}"
        )
    n = gains.joints if isinstance(gains, FuzzyGains) else int(gains.shape[-1])
    if nominal is not None and n != nominal.nv:
        raise ParameterError(
            f"{what} are for {n} joints but the nominal arm has {nominal.nv}: give one value per joint"
        )
    return n


def _inverse_dynamics(nominal: Arm, backend: BatchDynamics, q: Array, v: Array, a: Array) -> Array:
    """Return the nominal arm's τ = RNEA(q, q̇, a) + f(q̇): Pinocchio for one robot, else ``backend``."""
    if q.ndim < a.ndim:  # one robot with per-robot gains (1, n): a batch of one
        q, v = q[None], v[None]
    if q.ndim == 2 and backend == "closed-form" and isinstance(nominal, Robot):
        return closed_form.inverse_dynamics(q, v, a, nominal.params, check=False)
    return nominal.inverse_dynamics(q, v, a, check=False)


def _gravity(nominal: Arm, q: Array) -> Array:
    """Return the nominal arm's g(q): Pinocchio for one robot, the closed form for thesis batches.

    Batches of any other arm use Pinocchio's RNEA at rest (friction at rest is 0).
    """
    if q.ndim == 1:
        return nominal.gravity(q, check=False)
    if isinstance(nominal, Robot):
        return closed_form.gravity(q, nominal.params)
    zero = np.zeros_like(q)
    return nominal.inverse_dynamics(q, zero, zero, check=False)


def joint_inertia(arm: Arm) -> Array:
    """Diagonal of M(q) + J at the arm's home configuration [kg·m² or kg], for default gains.

    The home configuration is :attr:`ArmParameters.home` for a generic arm (an assumption),
    q = 0 for the thesis arm.
    """
    home = getattr(arm.params, "home", ())
    q = np.asarray(home, dtype=np.float64) if len(home) == arm.nv else np.zeros(arm.nv)
    out: Array = np.diag(arm.mass_matrix(q)).copy()
    return out


def _fis_dict(fis: TSKFis) -> dict[str, Any]:
    return {"name": fis.name, "and_method": fis.and_method, "fll": fis.to_fll()}


def _fuzzy_u(fis: TSKFis, gains: FuzzyGains, e: Array, de: Array) -> Array:
    ge, gr, go = gains.error, gains.rate, gains.output
    if e.ndim == 2:  # a batch: full-size gains (see BatchRows)
        ge, gr, go = gains.rows(e.shape[0], ge, gr, go)
    out: Array = go * np.asarray(fis.evaluate(ge * e, gr * de))
    return out


class FuzzyComputedTorque(Controller):
    """The thesis loop: TSK acceleration correction inside computed torque (Fig. 4.2-4.3).

    τ = RNEA_nominal(q, q̇, q̈_d + u) + f_nominal(q̇) = D(q)(q̈_d + u) + h + f + g (thesis eq.
    2.51) with u = G_out · TSK(G_e e, G_de ė) in [rad/s², rad/s², m/s²].

    Parameters
    ----------
    nominal : Arm
        The controller's model of the arm (it may differ from the simulated plant): the
        thesis :class:`Robot` or any :class:`Arm` of n joints.
    gains : FuzzyGains, optional
        Defaults to :meth:`FuzzyGains.from_bandwidth` (ω = 25 rad/s, ζ = 1, n joints).
    fis : TSKFis, optional
        Defaults to :func:`scara_pin.fuzzy.tsk.thesis_fis`.
    period : float
        Sampling period in [s].
    batch_dynamics : {"closed-form", "pinocchio"}, optional
        How a batch ``(B, n)`` evaluates ``nominal``: the corrected closed form
        (:func:`scara_pin.thesis.closed_form.inverse_dynamics`, equal to Pinocchio's RNEA to ~1e-13
        and about twice as fast as ``rneaInParallel``; the thesis arm only, its default) or
        Pinocchio (``rneaInParallel``; the default for any other arm). One robot always uses
        Pinocchio's RNEA.
    """

    def __init__(
        self,
        nominal: Arm,
        gains: FuzzyGains | None = None,
        fis: TSKFis | None = None,
        period: float = 1e-3,
        batch_dynamics: BatchDynamics | None = None,
    ) -> None:
        _check_arm(nominal, "nominal")
        self.nominal = nominal
        self.fis = fis or thesis_fis()
        self.gains = gains or FuzzyGains.from_bandwidth(fis=self.fis, joints=_joints_or_none(nominal))
        self.joints = _check_joints(self.gains, nominal, "the gains")
        self.period = _period(period)
        self.batch_dynamics = _check_backend(batch_dynamics, nominal)

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the acceleration correction u."""
        point, g = self.fis.point, self.gains
        if q.ndim == 1 and point is not None and g.error.ndim == 1:
            # one robot: the same operations as below, in Python floats (numpy's per-call cost
            # dominates at 3 joints); tests check both paths give the same bits
            ge, gr, go = g.lists
            u = np.array(
                [
                    o * point(a * (x_d - x), b * (y_d - y))
                    for o, a, b, x_d, x, y_d, y in zip(
                        go, ge, gr, q_d.tolist(), q.tolist(), v_d.tolist(), v.tolist(), strict=True
                    )
                ]
            )
            return self.nominal.inverse_dynamics(q, v, a_d + u, check=False), u
        u = self.correction(q_d - q, v_d - v)
        return self.torque(q, v, a_d + u), u

    def correction(self, e: Array, de: Array) -> Array:
        """Return the scaled TSK output G_out · TSK(G_e e, G_de ė), ``(n,)`` or ``(B, n)``."""
        return _fuzzy_u(self.fis, self.gains, e, de)

    def torque(self, q: Array, v: Array, a_cmd: Array) -> Array:
        """Return the nominal arm's τ = D(q) a_cmd + h(q, q̇) + f(q̇) + g(q) for a commanded acceleration."""
        return _inverse_dynamics(self.nominal, self.batch_dynamics, q, v, a_cmd)

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition."""
        return {
            "kind": "fuzzy-ct",
            "period": self.period,
            "batch_dynamics": self.batch_dynamics,
            "gains": self.gains.as_thesis_dict(),
            "nominal": _params_dict(self.nominal),
            "fis": _fis_dict(self.fis),
        }


class FuzzyPD(Controller):
    """Model-free decentralised TSK: τ = G_out · TSK(G_e e, G_de ė) (+ g_nominal(q)).

    ``u`` is the fuzzy effort in [N·m] or [N]. With ``gravity_nominal`` (an arm) the controller adds
    that arm's gravity g(q) (thesis eq. A.46, corrected) to it. Default gains: ω = 15 rad/s
    on an inertia per joint, (3.0, 1.5, 5.0) for the thesis arm (a rough diagonal of
    D + N²J with margin on joint 2), and for any other arm 1.5 × the diagonal of M + J at its
    home configuration (:func:`joint_inertia`; the margin is an assumption).
    """

    def __init__(
        self,
        gains: FuzzyGains | None = None,
        fis: TSKFis | None = None,
        gravity_nominal: Arm | None = None,
        period: float = 1e-3,
    ) -> None:
        if gravity_nominal is not None:
            _check_arm(gravity_nominal, "gravity_nominal")
        self.fis = fis or thesis_fis()
        if gains is None and gravity_nominal is not None and not isinstance(gravity_nominal, Robot):
            gains = FuzzyGains.from_bandwidth(
                omega=15.0,
                fis=self.fis,
                output_scale=1.5 * joint_inertia(gravity_nominal),
                joints=gravity_nominal.nv,
            )
        self.gains = gains or FuzzyGains.from_bandwidth(
            omega=15.0, error_range=(0.04, 0.04, 0.03), fis=self.fis, output_scale=(3.0, 1.5, 5.0)
        )
        self.joints = _check_joints(self.gains, gravity_nominal, "the gains")
        self.gravity_nominal = gravity_nominal
        self.period = _period(period)

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the fuzzy effort u."""
        u = _fuzzy_u(self.fis, self.gains, q_d - q, v_d - v)
        tau = u + _gravity(self.gravity_nominal, q) if self.gravity_nominal is not None else u
        return tau, u

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition."""
        return {
            "kind": "fuzzy-pd",
            "period": self.period,
            "gains": self.gains.as_thesis_dict(),
            "gravity_nominal": None if self.gravity_nominal is None else _params_dict(self.gravity_nominal),
            "fis": _fis_dict(self.fis),
        }


THESIS_PID = ((1800.0, 360.0, 3000.0), (6000.0, 1200.0, 10000.0), (150.0, 30.0, 250.0))
"""Default kp, ki, kd of :class:`PID` for the thesis arm (assumptions; the thesis has no PID)."""


class PID(Controller):
    """Decentralised PID, τ = Kp e + Ki ∫e dt + Kd ė (+ g_nominal(q)); ``u`` is τ without gravity.

    Parameters
    ----------
    kp, ki, kd : float or array, optional
        Gains in [N·m/rad, N·m/(rad·s), N·m·s/rad] (N/m, ... for a prismatic joint). Defaults:
        (1800, 360, 3000), (6000, 1200, 10000), (150, 30, 250) for the thesis arm; for any
        other ``gravity_nominal`` of n joints, with I the diagonal of :func:`joint_inertia` and
        ω = 15 rad/s (an assumption), kp = I ω², kd = 2 I ω, ki = kp ω / 5.
    gravity_nominal : Arm, optional
        The controller's model of the arm whose gravity g(q) is added (none: no gravity
        compensation); it also sets the number of joints and, for an arm other than the
        thesis arm, the default gains.
    period : float
        Sampling period in [s]; the integral advances by e · period per call.
    """

    def __init__(
        self,
        kp: ArrayLike = THESIS_PID[0],
        ki: ArrayLike = THESIS_PID[1],
        kd: ArrayLike = THESIS_PID[2],
        gravity_nominal: Arm | None = None,
        period: float = 1e-3,
    ) -> None:
        if gravity_nominal is not None:
            _check_arm(gravity_nominal, "gravity_nominal")
        if gravity_nominal is not None and not isinstance(gravity_nominal, Robot):  # n-joint defaults
            inertia, omega = joint_inertia(gravity_nominal), 15.0
            arm = (inertia * omega**2, inertia * omega**3 / 5.0, 2.0 * inertia * omega)
            kp, ki, kd = (a if g is t else g for g, t, a in zip((kp, ki, kd), THESIS_PID, arm, strict=True))
        n = None if gravity_nominal is None else gravity_nominal.nv
        self.kp, self.ki, self.kd = (
            _gain(kp, "kp", n=n),
            _gain(ki, "ki", positive=False, n=n),
            _gain(kd, "kd", positive=False, n=n),
        )
        self.joints = _check_joints(self.kp, gravity_nominal, "kp")
        if not (self.ki.shape[-1] == self.kd.shape[-1] == self.joints):
            raise ParameterError(
                f"kp, ki and kd must have one value per joint, got shapes "
                f"{self.kp.shape}, {self.ki.shape}, {self.kd.shape}"
            )
        self.gravity_nominal = gravity_nominal
        self.period = _period(period)
        self._integral: Array = np.zeros(self.joints)
        self._rows = BatchRows()

    def reset(self, batch: int | None = None) -> None:
        """Zero the integrator."""
        n = self.joints
        self._integral = np.zeros(n) if batch is None else np.zeros((batch, n))

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the PID effort u."""
        e = q_d - q
        kp, ki, kd = self.kp, self.ki, self.kd
        if q.ndim == 2:  # a batch: full-size gains (see BatchRows)
            kp, ki, kd = self._rows(q.shape[0], kp, ki, kd)
        self._integral = self._integral + e * self.period
        u = kp * e + ki * self._integral + kd * (v_d - v)
        tau = u + _gravity(self.gravity_nominal, q) if self.gravity_nominal is not None else u
        return tau, u

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition."""
        return {
            "kind": "pid",
            "period": self.period,
            "kp": self.kp.tolist(),
            "ki": self.ki.tolist(),
            "kd": self.kd.tolist(),
            "gravity_nominal": None if self.gravity_nominal is None else _params_dict(self.gravity_nominal),
        }


class ComputedTorquePD(Controller):
    """Classical computed torque, τ = RNEA_nominal(q, q̇, q̈_d + Kp e + Kd ė) + f_nominal(q̇).

    ``u`` = Kp e + Kd ė is the acceleration correction in [rad/s²] or [m/s²] per joint;
    defaults give critically damped error dynamics at ω = 25 rad/s on every joint of
    ``nominal``. ``batch_dynamics`` as for :class:`FuzzyComputedTorque`.
    """

    def __init__(
        self,
        nominal: Arm,
        kp: ArrayLike = 625.0,
        kd: ArrayLike = 50.0,
        period: float = 1e-3,
        batch_dynamics: BatchDynamics | None = None,
    ) -> None:
        _check_arm(nominal, "nominal")
        self.nominal = nominal
        self.batch_dynamics = _check_backend(batch_dynamics, nominal)
        self.kp, self.kd = _gain(kp, "kp", n=nominal.nv), _gain(kd, "kd", positive=False, n=nominal.nv)
        self.joints = _check_joints(self.kp, nominal, "kp")
        self.period = _period(period)
        self._rows = BatchRows()

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the acceleration correction u."""
        kp, kd = self.kp, self.kd
        if q.ndim == 2:  # a batch: full-size gains (see BatchRows)
            kp, kd = self._rows(q.shape[0], kp, kd)
        u = kp * (q_d - q) + kd * (v_d - v)
        return _inverse_dynamics(self.nominal, self.batch_dynamics, q, v, a_d + u), u

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition."""
        return {
            "kind": "ct-pd",
            "period": self.period,
            "batch_dynamics": self.batch_dynamics,
            "kp": self.kp.tolist(),
            "kd": self.kd.tolist(),
            "nominal": _params_dict(self.nominal),
        }


def _period(period: float) -> float:
    if not (is_finite_number(period) and period > 0.0):
        raise ParameterError(f"period must be a positive number of seconds, got {period!r}")
    return float(period)


def _joints_or_none(nominal: Arm) -> int | None:
    """``None`` (the thesis defaults) for the thesis arm, else its number of joints."""
    return None if isinstance(nominal, Robot) else nominal.nv


def _params_dict(robot: Arm) -> dict[str, Any]:
    p = robot.params
    return {k: getattr(p, k) for k in p.__dataclass_fields__}
