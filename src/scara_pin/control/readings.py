"""Readings of the thesis FLC that its text allows, as controller options.

The thesis calls the FLC output "the position" and says its input values "indicate to the
angle of rotation" (§3.3.6.2(a)), while its Simulink loop (Fig. 4.2-4.3) wraps the FLC in a
nonlinear (computed-torque) feedback. The package's default reading
(:class:`~scara_pin.control.controllers.FuzzyComputedTorque`, ``"acceleration"``) takes the scaled TSK
output u = G_out · TSK(G_e e, G_de ė) as an acceleration correction. The others:

- ``"velocity"`` (:class:`FuzzyVelocityCorrection`): u corrects the velocity reference of an
  inner velocity loop, q̈_cmd = q̈_d + K_v (q̇_d + u - q̇);
- ``"position"`` (:class:`FuzzyPositionCorrection`): u corrects the position reference of an
  inner PD, q̈_cmd = q̈_d + K_p (q_d + u - q) + K_d (q̇_d - q̇);
- ``"degrees"`` (:class:`FuzzyDegreeInputs`, :func:`degree_gains`): the acceleration reading
  with the errors entering the universe in degrees (joints 1-2) and millimetres (joint 3),
  G_e = 180/π per rad and 1000 per m, so the universe [-90, 90] saturates at 90° and 90 mm.

Each is then τ = D(q) q̈_cmd + h(q, q̇) + f(q̇) + g(q) on the controller's model. All gains are
set so that the small-signal error dynamics are the same, ë + 2ζω ė + ω² e = 0 (ω = 25 rad/s,
ζ = 1 by default): the readings differ only where the TSK saturates. Every gain here is an
assumption (see :mod:`scara_pin.report.assumptions`).
"""

from __future__ import annotations

import math
from abc import abstractmethod
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.exceptions import ParameterError
from ..fuzzy.tsk import TSKFis, thesis_fis
from ..thesis.robot import Robot
from .controllers import BatchDynamics, Controller, FuzzyComputedTorque, FuzzyGains
from .factory import make_controller

__all__ = [
    "READINGS",
    "FuzzyDegreeInputs",
    "FuzzyPositionCorrection",
    "FuzzyVelocityCorrection",
    "degree_gains",
    "make_reading",
    "make_track_controller",
]

Array = NDArray[np.float64]

READINGS = ("acceleration", "velocity", "position", "degrees")
"""Names accepted by :func:`make_reading` and ``scara-pin track --reading``."""

DEGREE_ERROR_RANGE = (math.pi / 2, math.pi / 2, 0.09)
"""Errors that saturate the universe when they enter it in degrees / mm: 90°, 90°, 90 mm."""


def degree_gains(omega: ArrayLike = 25.0, zeta: ArrayLike = 1.0, fis: TSKFis | None = None) -> FuzzyGains:
    """Gains of the "inputs in degrees" reading: G_e = 180/π per rad (1000 per m for joint 3).

    G_de and G_out follow from ω [rad/s] and ζ as in :meth:`FuzzyGains.from_bandwidth`, so the
    small-signal loop equals the default one; only the saturation point moves (to 90°, 90 mm).
    """
    return FuzzyGains.from_bandwidth(omega=omega, zeta=zeta, error_range=DEGREE_ERROR_RANGE, fis=fis)


class _Reading(FuzzyComputedTorque):
    """Shared constructor of the correction readings: bandwidth, damping, error range."""

    reading = "acceleration"

    def __init__(
        self,
        nominal: Robot,
        omega: ArrayLike = 25.0,
        zeta: ArrayLike = 1.0,
        error_range: ArrayLike = (0.04, 0.04, 0.01),
        fis: TSKFis | None = None,
        period: float = 1e-3,
        batch_dynamics: BatchDynamics = "closed-form",
    ) -> None:
        super().__init__(nominal, fis=fis, period=period, batch_dynamics=batch_dynamics)
        self.design(_positive(omega, "omega"), _positive(zeta, "zeta"), error_range)

    @abstractmethod
    def design(self, w: Array, z: Array, error_range: ArrayLike) -> None:
        """Set the gains for bandwidth ``w`` [rad/s] and damping ``z`` per joint."""

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition, with the reading and its inner-loop gains."""
        inner = {k: getattr(self, k).tolist() for k in ("kv", "kp", "kd") if hasattr(self, k)}
        return super().describe() | {"reading": self.reading, **inner}


class FuzzyVelocityCorrection(_Reading):
    """The TSK output read as a velocity correction: q̈_cmd = q̈_d + K_v (q̇_d + u - q̇).

    u = G_out · TSK(G_e e, G_de ė) in [rad/s, rad/s, m/s]; K_v = ω [1/s]. The gains make
    K_v G_out k_1 G_e = ω² and K_v (1 + G_out k_2 G_de) = 2ζω (k_i: the FIS slopes at the
    origin), so small errors obey ë + 2ζω ė + ω² e = 0; this needs ζ > 0.5.

    Parameters
    ----------
    nominal : Robot
        The controller's model of the arm.
    omega : float or array
        Small-signal bandwidth ω in [rad/s] per joint.
    zeta : float or array
        Damping ratio ζ (> 0.5) per joint.
    error_range : float or array
        Error that saturates the universe in [rad, rad, m].
    fis, period, batch_dynamics
        As for :class:`~scara_pin.control.controllers.FuzzyComputedTorque`.
    """

    reading = "velocity"

    def design(self, w: Array, z: Array, error_range: ArrayLike) -> None:
        """K_v = ω; the TSK supplies ω² e and (2ζ - 1) ω ė through the inner loop."""
        if np.any(z <= 0.5):
            raise ParameterError(
                f"the velocity reading needs zeta > 0.5 (its inner loop damps), got {z.tolist()}"
            )
        self.gains = FuzzyGains.from_bandwidth(
            omega=w, zeta=z - 0.5, error_range=error_range, fis=self.fis, output_scale=1.0 / w
        )
        self.kv = w

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the velocity correction u."""
        u = self.correction(q_d - q, v_d - v)
        return self.torque(q, v, a_d + self.kv * (v_d + u - v)), u


class FuzzyPositionCorrection(_Reading):
    """The TSK output read as a position correction: q̈_cmd = q̈_d + K_p (q_d + u - q) + K_d ė.

    u = G_out · TSK(G_e e, G_de ė) in [rad, rad, m]; K_p = ω²/2 [1/s²], K_d = ζω [1/s]. The
    gains make G_out k_1 G_e = 1 and K_p G_out k_2 G_de = ζω, so small errors obey
    ë + 2ζω ė + ω² e = 0; where the TSK saturates, half the stiffness (K_p e) remains.

    Parameters
    ----------
    As for :class:`FuzzyVelocityCorrection` (any ζ > 0).
    """

    reading = "position"

    def design(self, w: Array, z: Array, error_range: ArrayLike) -> None:
        """K_p = ω²/2, K_d = ζω; the TSK supplies the other half of the stiffness and damping."""
        self.gains = FuzzyGains.from_bandwidth(
            omega=w, zeta=z, error_range=error_range, fis=self.fis, output_scale=1.0 / w**2
        )
        self.kp, self.kd = 0.5 * w**2, z * w

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Return τ and the position correction u."""
        e, de = q_d - q, v_d - v
        u = self.correction(e, de)
        return self.torque(q, v, a_d + self.kp * (e + u) + self.kd * de), u


class FuzzyDegreeInputs(FuzzyComputedTorque):
    """The acceleration reading with the errors entering the universe in degrees and mm.

    The gains are :func:`degree_gains` (ω [rad/s], ζ as for the default loop); ``describe()``
    names the reading.
    """

    reading = "degrees"

    def __init__(
        self,
        nominal: Robot,
        omega: ArrayLike = 25.0,
        zeta: ArrayLike = 1.0,
        fis: TSKFis | None = None,
        period: float = 1e-3,
        batch_dynamics: BatchDynamics = "closed-form",
    ) -> None:
        fis = fis or thesis_fis()
        gains = degree_gains(omega, zeta, fis)
        super().__init__(nominal, gains=gains, fis=fis, period=period, batch_dynamics=batch_dynamics)

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition, with the reading."""
        return super().describe() | {"reading": self.reading}


def _positive(x: ArrayLike, name: str) -> Array:
    arr: Array = np.broadcast_to(np.asarray(x, dtype=np.float64), (3,)).copy()
    if not np.all(np.isfinite(arr) & (arr > 0)):
        raise ParameterError(f"{name} must be finite and > 0 per joint, got {arr.tolist()}")
    return arr


def make_reading(
    name: str, nominal: Robot, omega: ArrayLike = 25.0, zeta: ArrayLike = 1.0
) -> FuzzyComputedTorque:
    """Build the fuzzy computed-torque loop under the named reading of the FLC output.

    Parameters
    ----------
    name : {"acceleration", "velocity", "position", "degrees"}
        See the module docstring.
    nominal : Robot
        The controller's model of the arm.
    omega, zeta
        Small-signal bandwidth [rad/s] and damping, the same for every reading.

    Raises
    ------
    ParameterError
        For an unknown name.
    """
    if name == "acceleration":
        return FuzzyComputedTorque(nominal, gains=FuzzyGains.from_bandwidth(omega=omega, zeta=zeta))
    if name == "velocity":
        return FuzzyVelocityCorrection(nominal, omega=omega, zeta=zeta)
    if name == "position":
        return FuzzyPositionCorrection(nominal, omega=omega, zeta=zeta)
    if name == "degrees":
        return FuzzyDegreeInputs(nominal, omega=omega, zeta=zeta)
    raise ParameterError(f"unknown reading {name!r}; choose one of {', '.join(READINGS)}")


def make_track_controller(name: str, nominal: Robot) -> Controller:
    """:func:`~scara_pin.control.factory.make_controller`, plus ``"fuzzy-ct READING"`` for the readings.

    ``"fuzzy-ct velocity"``, ``"fuzzy-ct position"``, ``"fuzzy-ct degrees"`` (and
    ``"fuzzy-ct acceleration"``, the default loop) build :func:`make_reading`; any other name goes
    to :func:`~scara_pin.control.factory.make_controller`. Used by ``scara-pin track --reading``.

    Raises
    ------
    ParameterError
        For an unknown controller or reading.
    """
    kind, _, reading = name.partition(" ")
    if kind == "fuzzy-ct" and reading:
        return make_reading(reading, nominal)
    return make_controller(name, nominal)
