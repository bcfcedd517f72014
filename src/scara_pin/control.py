"""Control laws with one small interface: ``controller(q, v, q_d, v_d, a_d) -> (tau, u)``.

All controllers accept one robot, arrays of shape ``(3,)``, or a batch ``(B, 3)``; gains may
be ``(3,)`` or ``(B, 3)`` (one row per robot). Calling a controller validates its inputs;
simulators call :meth:`Controller.compute` directly with arrays they own. ``tau`` is the
commanded joint effort in [N·m, N·m, N] before saturation; ``u`` is the controller's correction
signal (documented per class). Errors are e = q_d - q and ė = q̇_d - q̇.

- :class:`FuzzyComputedTorque` — the thesis structure (§3.3.6, Fig. 4.2-4.3): a TSK fuzzy
  controller per joint maps (G_e e, G_de ė) to an acceleration correction u inside a
  nonlinear-feedback (computed-torque) loop, τ = D(q)(q̈_d + u) + h(q, q̇) + f(q̇) + g(q),
  evaluated with Pinocchio's RNEA on the controller's own model;
- :class:`FuzzyPD` — model-free decentralised TSK, τ = G_out · TSK(...) (+ g(q) optionally);
- baselines :class:`PID` and :class:`ComputedTorquePD`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import closed_form
from .arrays import as_joint_array
from .exceptions import ParameterError, StateError
from .robot import Robot
from .tsk import TSKFis, thesis_fis

__all__ = [
    "PID",
    "ComputedTorquePD",
    "Controller",
    "FuzzyComputedTorque",
    "FuzzyGains",
    "FuzzyPD",
    "make_controller",
]

Array = NDArray[np.float64]


def _gain(x: ArrayLike, name: str, *, positive: bool = True) -> Array:
    arr = np.array(x, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape[-1:] != (3,) or arr.ndim > 2 or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite with shape (3,) or (B, 3), got {arr.shape}")
    if np.any(arr < 0) or (positive and np.any(arr == 0)):
        raise ParameterError(f"{name} must be {'> 0' if positive else '>= 0'} per joint, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


class Controller(ABC):
    """A control law sampled every ``period`` seconds (zero-order hold in between)."""

    period: float = 1e-3

    def reset(self, batch: int | None = None) -> None:  # noqa: B027 - stateless controllers keep the default
        """Clear internal state before a run (``batch``: number of robots, or None for one)."""

    def __call__(
        self, q: ArrayLike, v: ArrayLike, q_d: ArrayLike, v_d: ArrayLike, a_d: ArrayLike
    ) -> tuple[Array, Array]:
        """Return the commanded effort ``tau`` and the correction signal ``u``.

        Raises
        ------
        StateError
            If an input is not ``(3,)`` or ``(B, 3)``, holds NaN/inf, or ``q`` and ``v`` differ
            in shape.
        """
        qa, va = as_joint_array(q, "q", max_ndim=2), as_joint_array(v, "v", max_ndim=2)
        if qa.shape != va.shape:
            raise StateError(f"q and v must have the same shape, got {qa.shape} and {va.shape}")
        desired = [as_joint_array(x, n, max_ndim=2) for x, n in ((q_d, "q_d"), (v_d, "v_d"), (a_d, "a_d"))]
        return self.compute(qa, va, *desired)

    @abstractmethod
    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Unchecked :meth:`__call__`: trusted float64 arrays, ``q``/``v`` of equal shape."""

    @abstractmethod
    def describe(self) -> dict[str, Any]:
        """JSON-ready definition (kind, gains, model) for result metadata."""


@dataclass(frozen=True, init=False)
class FuzzyGains:
    """The nine gains of the thesis block diagram (Fig. 4.3), per joint.

    Attributes
    ----------
    error : ndarray, shape (3,) or (B, 3)
        G1, G3, G5: error e → universe units, in [1/rad, 1/rad, 1/m].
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
        for name, value in (("error", error), ("rate", rate), ("output", output)):
            object.__setattr__(self, name, _gain(value, f"FuzzyGains.{name}"))

    @classmethod
    def from_bandwidth(
        cls,
        omega: ArrayLike = 25.0,
        zeta: ArrayLike = 1.0,
        error_range: ArrayLike = (0.04, 0.04, 0.01),
        fis: TSKFis | None = None,
        output_scale: ArrayLike = 1.0,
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
            Error that saturates the universe, in [rad, rad, m].
        fis : TSKFis, optional
            The FIS (default :func:`thesis_fis`); its universe half-width and the slope of
            its output at the origin set the scaling.
        output_scale : float or array
            Extra factor on G_out (``output_scale * ω²`` is then the small-signal stiffness
            per unit of the correction's effect, e.g. an inertia for :class:`FuzzyPD`).
        """
        fis = fis or thesis_fis()
        (lo1, hi1), (lo2, hi2) = fis.inputs[0].universe, fis.inputs[1].universe
        half, h1, h2 = 0.5 * (hi1 - lo1), 1e-6 * (hi1 - lo1), 1e-6 * (hi2 - lo2)
        k1 = float(fis.evaluate(h1, 0.0) - fis.evaluate(-h1, 0.0)) / (2 * h1)
        k2 = float(fis.evaluate(0.0, h2) - fis.evaluate(0.0, -h2)) / (2 * h2)
        if not (k1 > 0 and k2 > 0):
            raise ParameterError(f"the FIS output must increase with both inputs at 0, slopes {k1}, {k2}")
        w, z, er = (
            np.broadcast_to(np.asarray(x, dtype=np.float64), (3,)) for x in (omega, zeta, error_range)
        )
        ge = half / er
        out = np.asarray(output_scale) * w**2 / (k1 * ge)
        return cls(error=ge, rate=np.asarray(output_scale) * 2 * z * w / (k2 * out), output=out)

    def as_thesis_dict(self) -> dict[str, Any]:
        """Return the gains under the thesis's names G1-G9 (Fig. 4.3)."""
        e, r, o = (np.asarray(x).tolist() for x in (self.error, self.rate, self.output))
        return {"G1,G3,G5 (error)": e, "G2,G4,G6 (rate)": r, "G7,G8,G9 (output)": o}


BatchDynamics = Literal["closed-form", "pinocchio"]


def _check_backend(name: str) -> BatchDynamics:
    if name not in ("closed-form", "pinocchio"):
        raise ParameterError(f"batch_dynamics must be 'closed-form' or 'pinocchio', got {name!r}")
    return name  # type: ignore[return-value]


def _inverse_dynamics(model: Robot, backend: BatchDynamics, q: Array, v: Array, a: Array) -> Array:
    """Return the model's τ = RNEA(q, q̇, a) + f(q̇): Pinocchio for one robot, else ``backend``."""
    if q.ndim < a.ndim:  # one robot with per-robot gains (1, 3): a batch of one
        q, v = q[None], v[None]
    if q.ndim == 2 and backend == "closed-form":
        return closed_form.inverse_dynamics(q, v, a, model.params, check=False)
    return model.inverse_dynamics(q, v, a, check=False)


def _gravity(model: Robot, q: Array) -> Array:
    """Return the model's g(q): Pinocchio for one robot, the (exact) closed form for batches."""
    return closed_form.gravity(q, model.params) if q.ndim == 2 else model.gravity(q, check=False)


def _fis_dict(fis: TSKFis) -> dict[str, Any]:
    return {"name": fis.name, "and_method": fis.and_method, "fll": fis.to_fll()}


def _fuzzy_u(fis: TSKFis, gains: FuzzyGains, e: Array, de: Array) -> Array:
    out: Array = gains.output * np.asarray(fis.evaluate(gains.error * e, gains.rate * de))
    return out


class FuzzyComputedTorque(Controller):
    """The thesis loop: TSK acceleration correction inside computed torque (Fig. 4.2-4.3).

    τ = RNEA_model(q, q̇, q̈_d + u) + f_model(q̇) = D(q)(q̈_d + u) + h + f + g (thesis eq.
    2.51) with u = G_out · TSK(G_e e, G_de ė) in [rad/s², rad/s², m/s²].

    Parameters
    ----------
    model : Robot
        The controller's model of the arm (it may differ from the simulated plant).
    gains : FuzzyGains, optional
        Defaults to :meth:`FuzzyGains.from_bandwidth` (ω = 25 rad/s, ζ = 1).
    fis : TSKFis, optional
        Defaults to :func:`scara_pin.tsk.thesis_fis`.
    period : float
        Sampling period in [s].
    batch_dynamics : {"closed-form", "pinocchio"}
        How a batch ``(B, 3)`` evaluates the model: the corrected closed form
        (:func:`scara_pin.closed_form.inverse_dynamics`, equal to Pinocchio's RNEA to ~1e-13
        and about twice as fast as ``rneaInParallel``) or Pinocchio. One robot always uses
        Pinocchio's RNEA.
    """

    def __init__(
        self,
        model: Robot,
        gains: FuzzyGains | None = None,
        fis: TSKFis | None = None,
        period: float = 1e-3,
        batch_dynamics: BatchDynamics = "closed-form",
    ) -> None:
        self.model = model
        self.fis = fis or thesis_fis()
        self.gains = gains or FuzzyGains.from_bandwidth(fis=self.fis)
        self.period = _period(period)
        self.batch_dynamics = _check_backend(batch_dynamics)

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the acceleration correction u."""
        point, g = self.fis.point, self.gains
        if q.ndim == 1 and point is not None and g.error.ndim == 1:
            # one robot: the same operations as below, in Python floats (numpy's per-call cost
            # dominates at 3 joints); tests check both paths give the same bits
            ge, gr, go = g.error.tolist(), g.rate.tolist(), g.output.tolist()
            ul = [
                o * point(a * (x_d - x), b * (y_d - y))
                for o, a, b, x_d, x, y_d, y in zip(
                    go, ge, gr, q_d.tolist(), q.tolist(), v_d.tolist(), v.tolist(), strict=True
                )
            ]
            a_cmd = np.array([x + y for x, y in zip(a_d.tolist(), ul, strict=True)])
            return self.model.inverse_dynamics(q, v, a_cmd, check=False), np.array(ul)
        u = self.correction(q_d - q, v_d - v)
        return self.torque(q, v, a_d + u), u

    def correction(self, e: Array, de: Array) -> Array:
        """Return the scaled TSK output G_out · TSK(G_e e, G_de ė), ``(3,)`` or ``(B, 3)``."""
        return _fuzzy_u(self.fis, self.gains, e, de)

    def torque(self, q: Array, v: Array, a_cmd: Array) -> Array:
        """Return the model's τ = D(q) a_cmd + h(q, q̇) + f(q̇) + g(q) for a commanded acceleration."""
        return _inverse_dynamics(self.model, self.batch_dynamics, q, v, a_cmd)

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition."""
        return {
            "kind": "fuzzy-ct",
            "period": self.period,
            "batch_dynamics": self.batch_dynamics,
            "gains": self.gains.as_thesis_dict(),
            "model": _params_dict(self.model),
            "fis": _fis_dict(self.fis),
        }


class FuzzyPD(Controller):
    """Model-free decentralised TSK: τ = G_out · TSK(G_e e, G_de ė) (+ g_model(q)).

    ``u`` is the fuzzy effort in [N·m, N·m, N]. With ``gravity_model`` the controller adds
    that model's gravity g(q) (thesis eq. A.46, corrected) to it.
    """

    def __init__(
        self,
        gains: FuzzyGains | None = None,
        fis: TSKFis | None = None,
        gravity_model: Robot | None = None,
        period: float = 1e-3,
    ) -> None:
        self.fis = fis or thesis_fis()
        # output_scale: a rough diagonal of D + N²J [kg m², kg m², kg] of the default arm, with
        # margin on joint 2 for the coupling it feels from joint 1
        self.gains = gains or FuzzyGains.from_bandwidth(
            omega=15.0, error_range=(0.04, 0.04, 0.03), fis=self.fis, output_scale=(3.0, 1.5, 5.0)
        )
        self.gravity_model = gravity_model
        self.period = _period(period)

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the fuzzy effort u."""
        u = _fuzzy_u(self.fis, self.gains, q_d - q, v_d - v)
        tau = u + _gravity(self.gravity_model, q) if self.gravity_model is not None else u
        return tau, u

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition."""
        return {
            "kind": "fuzzy-pd",
            "period": self.period,
            "gains": self.gains.as_thesis_dict(),
            "gravity_model": None if self.gravity_model is None else _params_dict(self.gravity_model),
            "fis": _fis_dict(self.fis),
        }


class PID(Controller):
    """Decentralised PID, τ = Kp e + Ki ∫e dt + Kd ė (+ g_model(q)); ``u`` is τ without gravity.

    Parameters
    ----------
    kp, ki, kd : float or array
        Gains in [N·m/rad, N·m/(rad·s), N·m·s/rad] (N/m, ... for joint 3).
    gravity_model : Robot, optional
        Adds this model's gravity g(q).
    period : float
        Sampling period in [s]; the integral advances by e · period per call.
    """

    def __init__(
        self,
        kp: ArrayLike = (1800.0, 360.0, 3000.0),
        ki: ArrayLike = (6000.0, 1200.0, 10000.0),
        kd: ArrayLike = (150.0, 30.0, 250.0),
        gravity_model: Robot | None = None,
        period: float = 1e-3,
    ) -> None:
        self.kp, self.ki, self.kd = (
            _gain(kp, "kp"),
            _gain(ki, "ki", positive=False),
            _gain(kd, "kd", positive=False),
        )
        self.gravity_model = gravity_model
        self.period = _period(period)
        self._integral: Array = np.zeros(3)

    def reset(self, batch: int | None = None) -> None:
        """Zero the integrator."""
        self._integral = np.zeros(3) if batch is None else np.zeros((batch, 3))

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the PID effort u."""
        e = q_d - q
        self._integral = self._integral + e * self.period
        u = self.kp * e + self.ki * self._integral + self.kd * (v_d - v)
        tau = u + _gravity(self.gravity_model, q) if self.gravity_model is not None else u
        return tau, u

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition."""
        return {
            "kind": "pid",
            "period": self.period,
            "kp": self.kp.tolist(),
            "ki": self.ki.tolist(),
            "kd": self.kd.tolist(),
            "gravity_model": None if self.gravity_model is None else _params_dict(self.gravity_model),
        }


class ComputedTorquePD(Controller):
    """Classical computed torque, τ = RNEA_model(q, q̇, q̈_d + Kp e + Kd ė) + f_model(q̇).

    ``u`` = Kp e + Kd ė is the acceleration correction in [rad/s², rad/s², m/s²];
    defaults give critically damped error dynamics at ω = 25 rad/s. ``batch_dynamics`` as
    for :class:`FuzzyComputedTorque`.
    """

    def __init__(
        self,
        model: Robot,
        kp: ArrayLike = 625.0,
        kd: ArrayLike = 50.0,
        period: float = 1e-3,
        batch_dynamics: BatchDynamics = "closed-form",
    ) -> None:
        self.model = model
        self.batch_dynamics = _check_backend(batch_dynamics)
        self.kp, self.kd = _gain(kp, "kp"), _gain(kd, "kd", positive=False)
        self.period = _period(period)

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the acceleration correction u."""
        u = self.kp * (q_d - q) + self.kd * (v_d - v)
        return _inverse_dynamics(self.model, self.batch_dynamics, q, v, a_d + u), u

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition."""
        return {
            "kind": "ct-pd",
            "period": self.period,
            "batch_dynamics": self.batch_dynamics,
            "kp": self.kp.tolist(),
            "kd": self.kd.tolist(),
            "model": _params_dict(self.model),
        }


def _period(period: float) -> float:
    if not (math.isfinite(period) and period > 0.0):
        raise ParameterError(f"period must be a positive number of seconds, got {period!r}")
    return float(period)


def _params_dict(robot: Robot) -> dict[str, Any]:
    p = robot.params
    return {k: getattr(p, k) for k in p.__dataclass_fields__}


CONTROLLERS = ("fuzzy-ct", "fuzzy-pd", "pid", "ct-pd", "fuzzy-ct-i", "fuzzy-pd-i", "fuzzy-ct-adaptive")
"""Names accepted by :func:`make_controller` and ``scara-pin track --controller``.

The last three are in :mod:`scara_pin.adaptive`: integral action and adaptive TSK."""

FUZZY_CONTROLLERS = ("fuzzy-ct", "fuzzy-pd", "fuzzy-ct-i", "fuzzy-pd-i", "fuzzy-ct-adaptive")
"""The names whose law contains a TSK system (``fis`` of :func:`make_controller`)."""


def make_controller(
    name: str, model: Robot, *, fis: TSKFis | None = None, effort_limit: ArrayLike | None = None
) -> Controller:
    """Build a controller by name with its default gains, using ``model`` where it needs one.

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLERS`.
    model : Robot
        The controller's model of the arm.
    fis : TSKFis, optional
        The TSK system of a fuzzy controller (default: the thesis FIS), e.g. one read by
        :func:`scara_pin.fis_import.load_fis`; the gains are scaled to its slope at 0.
    effort_limit : array_like, optional
        Actuator limits [N·m, N·m, N] for the anti-windup of the integral and adaptive loops;
        default ``model.effort_limit``.

    Raises
    ------
    ParameterError
        For an unknown name, or a ``fis`` given to a controller without one.
    """
    if fis is not None and name not in FUZZY_CONTROLLERS:
        raise ParameterError(
            f"controller {name!r} has no fuzzy system; a FIS needs one of {FUZZY_CONTROLLERS}"
        )
    limit = model.effort_limit if effort_limit is None else effort_limit
    if name in ("fuzzy-ct-i", "fuzzy-pd-i", "fuzzy-ct-adaptive"):
        from .adaptive import AdaptiveFuzzyComputedTorque, IntegralFuzzyComputedTorque, IntegralFuzzyPD

        if name == "fuzzy-ct-i":
            return IntegralFuzzyComputedTorque(model, limit, fis=fis)
        if name == "fuzzy-pd-i":
            return IntegralFuzzyPD(limit, fis=fis, gravity_model=model)
        return AdaptiveFuzzyComputedTorque(model, limit, fis=fis)
    if name == "fuzzy-ct":
        return FuzzyComputedTorque(model, fis=fis)
    if name == "fuzzy-pd":
        return FuzzyPD(fis=fis, gravity_model=model)
    if name == "pid":
        return PID(gravity_model=model)
    if name == "ct-pd":
        return ComputedTorquePD(model)
    raise ParameterError(f"unknown controller {name!r}; choose one of {', '.join(CONTROLLERS)}")
