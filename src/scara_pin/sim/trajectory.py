"""Desired joint trajectories with analytic q_d, q̇_d, q̈_d, vectorised in time.

Every trajectory is a frozen dataclass called as ``traj(t)`` with ``t`` a float or an array of
shape ``(N,)``; it returns ``(q_d, v_d, a_d)``, each ``(n,)`` or ``(N, n)`` (time-major) for
an arm of n joints (n = 3 for the thesis arm, in [rad, rad, m]), and their first and second
time derivatives.

- :class:`ThesisTrajectory` — the kind of motion of thesis §1.5 / Fig. 4.4-4.15: sinusoids for
  the two revolute joints, a ramp for the prismatic joint. The thesis gives no amplitude,
  frequency or slope; the defaults (q1d = q2d = 0.5 sin t rad, q3d = 0.02 t m) are
  assumptions (:data:`scara_pin.report.assumptions.REGISTRY`, ``scenario.*``);
- :class:`CircleTrajectory` — a Cartesian circle of the end effector through the closed-form
  IK (as in the thesis's ref. [1]);
- :class:`QuinticTrajectory` — a rest-to-rest quintic point-to-point move (any n);
- :class:`JointSinusoid` — q_i = c_i + A_i sin(ω_i t) for any n (a generic arm's default);
- :class:`ArmCircle` — a Cartesian circle of any arm's frame through Pinocchio closed-loop
  differential IK (CLIK);
- :func:`arm_motion` — the desired motions of a generic arm by name (:data:`ARM_MOTIONS`, the
  ones of ``scara-pin track --robot`` and of sweeps of a generic arm).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, is_dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.arrays import is_finite_number
from ..core.exceptions import ParameterError, StateError
from ..core.limits import check_steps
from ..model.arm import Arm
from ..thesis import closed_form as cf
from ..thesis.parameters import ScaraParameters

__all__ = [
    "ARM_AMPLITUDE",
    "ARM_FREQUENCY",
    "ARM_MOTIONS",
    "ArmCircle",
    "CircleTrajectory",
    "JointSinusoid",
    "QuinticTrajectory",
    "ThesisTrajectory",
    "Trajectory",
    "arm_motion",
    "desired_motion",
    "scenario",
]

Array = NDArray[np.float64]
Triple = tuple[float, float, float]


def _times(t: ArrayLike) -> Array:
    ta = np.asarray(t, dtype=np.float64)
    if ta.ndim > 1 or not np.all(np.isfinite(ta)):
        raise StateError(f"t must be a finite scalar or 1-D array of times in [s], got shape {ta.shape}")
    return ta


_FLOAT_MAX = float(np.finfo(np.float64).max)


def _finite_motion(
    name: str, ta: Array, motion: Callable[[], tuple[Array, Array, Array]]
) -> tuple[Array, Array, Array]:
    """Return ``motion()`` of the trajectory ``name`` at times ``ta``, refusing a float64 overflow.

    Raises
    ------
    ParameterError
        If a desired position, velocity or acceleration overflows (e.g. a ramp rate times a
        huge time), instead of numpy's RuntimeWarning and inf or NaN.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        out = motion()
    for what, x in zip(("positions", "velocities", "accelerations"), out, strict=True):
        if not np.isfinite(x).all():
            k = np.argwhere(~np.isfinite(np.atleast_2d(x)))[0, 0]
            at = float(np.atleast_1d(ta)[k])
            raise ParameterError(
                f"the trajectory {name!r} overflows float64 at t = {at:.6g} s (desired {what} "
                "beyond 1.8e308): give smaller amplitudes, rates or frequencies, or earlier times"
            )
    return out


def _peak_frequency(kind: str, what: str, amplitude: float, omega: float) -> None:
    """Refuse a sinusoid A sin(ω t) whose ω² or peak acceleration |A| ω² overflows float64."""
    bound = float(np.sqrt(_FLOAT_MAX / max(abs(amplitude), 1.0)))
    if abs(omega) > bound:
        raise ParameterError(
            f"{kind}: omega {omega:g} rad/s with {what} {amplitude:g} gives desired accelerations "
            f"|A| ω² beyond float64 (1.8e308): give |omega| <= {bound:.3g} rad/s"
        )


def _sinusoid_peaks(traj: Trajectory, amplitude: tuple[float, ...], omega: tuple[float, ...]) -> None:
    """:func:`_peak_frequency` of every joint's sinusoid."""
    for j, (A, w) in enumerate(zip(amplitude, omega, strict=True)):
        _peak_frequency(type(traj).__name__, f"the amplitude of joint {j + 1}", A, w)


class Trajectory(ABC):
    """A desired joint trajectory; ``traj(t)`` returns ``(q_d, v_d, a_d)``."""

    name: str = "trajectory"

    @abstractmethod
    def __call__(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """Desired positions, velocities and accelerations at times ``t`` [s]."""

    def describe(self) -> dict[str, Any]:
        """JSON-ready description (kind and parameters) for result metadata.

        The kind, and for a dataclass its fields; a subclass that is no dataclass gives its
        kind only (override this to record its parameters).
        """
        fields: dict[str, Any] = asdict(self) if is_dataclass(self) else {}
        return {"kind": type(self).__name__, **fields}


def desired_motion(trajectory: Trajectory, t: Array, joints: int) -> tuple[Array, Array, Array]:
    """``trajectory(t)`` checked for a run of an arm of ``joints`` joints.

    Returns
    -------
    q_d, v_d, a_d : ndarray, shape (len(t), joints)
        Desired positions, velocities and accelerations [rad, m; rad/s, m/s; rad/s², m/s²].

    Raises
    ------
    ParameterError
        If the trajectory does not return three arrays of numbers, gives another shape (a
        motion for another number of joints) or NaN or inf (e.g. a user's trajectory class).
    """
    label = getattr(trajectory, "name", type(trajectory).__name__)
    values = trajectory(t)
    try:
        out = tuple(np.asarray(x, dtype=np.float64) for x in values)
    except (TypeError, ValueError) as e:
        raise ParameterError(f"the trajectory {label!r} must return arrays of numbers: {e}") from e
    if len(out) != 3:
        raise ParameterError(
            f"the trajectory {label!r} returned {len(out)} arrays; a trajectory returns three: q_d, v_d, a_d"
        )
    for name, x in zip(("positions", "velocities", "accelerations"), out, strict=True):
        if x.shape != (t.size, joints):
            raise ParameterError(
                f"the trajectory {label!r} gives desired {name} of shape {x.shape} at "
                f"{t.size} instants; this arm has {joints} joints, so ({t.size}, {joints}) is needed: "
                "give a trajectory for this arm (e.g. JointSinusoid.around(arm.params.home, ...))"
            )
        if not np.isfinite(x).all():
            k = int(np.argwhere(~np.isfinite(x))[0, 0])
            raise ParameterError(
                f"the trajectory {label!r} gives non-finite desired {name} at t = {t[k]:.6g} s"
            )
    q_d, v_d, a_d = out
    return q_d, v_d, a_d


@dataclass(frozen=True)
class ThesisTrajectory(Trajectory):
    """The thesis's kind of motion (§1.5, Fig. 4.4-4.15): q_i = A_i sin(ω_i t) + b_i t + c_i.

    The thesis says only "sinusoidal for the two revolute joints, and linear function for the
    prismatic joint" (§1.5), the same sinusoid on joints 1 and 2 (Fig. 4.6). Every default
    below is an assumption (``scenario.*`` in :data:`scara_pin.report.assumptions.REGISTRY`).

    Parameters
    ----------
    amplitude : tuple of 3 float
        Sinusoid amplitudes A_i in [rad, rad, m]; assumed default (0.5, 0.5, 0).
    omega : tuple of 3 float
        Angular frequencies ω_i in [rad/s]; assumed default 1 rad/s.
    rate : tuple of 3 float
        Ramp slopes b_i in [rad/s, rad/s, m/s]; assumed default (0, 0, 0.02): q3d = 0.02 t m.
    offset : tuple of 3 float
        Constants c_i in [rad, rad, m]; assumed default 0, so q_d(0) = 0.
    """

    amplitude: Triple = (0.5, 0.5, 0.0)
    omega: Triple = (1.0, 1.0, 1.0)
    rate: Triple = (0.0, 0.0, 0.02)
    offset: Triple = (0.0, 0.0, 0.0)
    name: str = field(default="thesis", init=False)

    def __post_init__(self) -> None:
        _joint_tuples(self, "amplitude", "omega", "rate", "offset")
        if len(self.amplitude) != 3:
            raise ParameterError(
                f"a ThesisTrajectory has 3 joints, got {len(self.amplitude)} values per field"
            )
        _sinusoid_peaks(self, self.amplitude, self.omega)

    def __call__(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """Desired positions, velocities and accelerations at times ``t`` [s].

        Raises
        ------
        ParameterError
            If a desired value overflows float64 (huge amplitudes, rates or times).
        """
        ta = _times(t)
        A, w, b, c = (np.asarray(x) for x in (self.amplitude, self.omega, self.rate, self.offset))

        def motion() -> tuple[Array, Array, Array]:
            tc = ta[..., None]
            s, co = np.sin(w * tc), np.cos(w * tc)
            return A * s + b * tc + c, A * w * co + b + 0.0 * tc, -A * w**2 * s

        return _finite_motion(self.name, ta, motion)


@dataclass(frozen=True)
class QuinticTrajectory(Trajectory):
    """Rest-to-rest move q_d = q0 + (q1 - q0) s(τ), s = 10τ³ - 15τ⁴ + 6τ⁵, τ = t / T.

    Holds ``start`` before t = 0 and ``goal`` after t = ``move_time``.

    Parameters
    ----------
    start, goal : tuple of n float
        Joint positions in [rad] or [m] (the defaults are for the thesis arm, [rad, rad, m]).
    move_time : float
        Duration T of the move in [s].
    """

    start: tuple[float, ...] = (0.0, 0.0, 0.0)
    goal: tuple[float, ...] = (1.2, -0.9, 0.15)
    move_time: float = 2.0
    name: str = field(default="p2p", init=False)

    def __post_init__(self) -> None:
        if not _positive(self.move_time):
            raise ParameterError(f"move_time must be a finite number > 0 s, got {self.move_time!r}")
        _joint_tuples(self, "start", "goal")
        T = float(self.move_time)
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            scale = 6.0 / T / T  # the peak acceleration is 5.77 |goal - start| / T²
            peak = np.abs(np.subtract(self.goal, self.start)) * scale
        if not (np.isfinite(scale) and np.isfinite(peak).all()):
            raise ParameterError(
                f"QuinticTrajectory: a move of goal - start over move_time {T:g} s gives desired "
                "accelerations beyond float64 (1.8e308): give a longer move_time or a shorter move"
            )

    def __call__(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """Desired positions, velocities and accelerations at times ``t`` [s]."""
        T = self.move_time
        tau = np.clip(_times(t) / T, 0.0, 1.0)[..., None]
        s = tau**3 * (10 - 15 * tau + 6 * tau**2)
        ds = 30 * tau**2 * (1 - tau) ** 2 / T
        dds = 60 * tau * (1 - tau) * (1 - 2 * tau) / T**2
        q0, dq = np.asarray(self.start), np.asarray(self.goal) - np.asarray(self.start)
        return q0 + dq * s, dq * ds, dq * dds


def _positive(x: object) -> bool:
    """Return whether ``x`` is a finite real number > 0."""
    return is_finite_number(x) and float(x) > 0.0  # type: ignore[arg-type]


def _joint_tuples(traj: Trajectory, *names: str) -> None:
    """Store the fields ``names`` of a frozen trajectory as float tuples of one common length n >= 1."""
    sizes = set()
    for name in names:
        try:
            value = tuple(float(x) for x in getattr(traj, name))
        except (TypeError, ValueError) as e:
            raise ParameterError(f"{name} must be a sequence of numbers, one per joint: {e}") from e
        if not all(np.isfinite(value)):
            raise ParameterError(f"{name} must be finite, got {value}")
        object.__setattr__(traj, name, value)
        sizes.add(len(value))
    if len(sizes) != 1 or 0 in sizes:
        raise ParameterError(
            f"{', '.join(names)} must have one value per joint, all the same length, got "
            f"{[len(getattr(traj, n)) for n in names]}"
        )


@dataclass(frozen=True)
class JointSinusoid(Trajectory):
    """Joint-space sinusoids for an arm of n joints: q_i = c_i + A_i sin(ω_i t).

    Parameters
    ----------
    center : tuple of n float
        Centre c_i in [rad] or [m], e.g. :attr:`scara_pin.model.arms.ArmParameters.home`.
    amplitude : tuple of n float
        Amplitude A_i in [rad] or [m].
    omega : tuple of n float
        Angular frequency ω_i in [rad/s].
    """

    center: tuple[float, ...]
    amplitude: tuple[float, ...]
    omega: tuple[float, ...]
    name: str = field(default="sinusoid", init=False)

    def __post_init__(self) -> None:
        _joint_tuples(self, "center", "amplitude", "omega")
        _sinusoid_peaks(self, self.amplitude, self.omega)

    @classmethod
    def around(cls, center: ArrayLike, amplitude: float = 0.2, omega: float = 1.0) -> JointSinusoid:
        """Return sinusoids of one amplitude [rad or m] and frequency [rad/s] around ``center``."""
        try:
            c = np.atleast_1d(np.asarray(center, dtype=np.float64))
            if c.ndim != 1:
                raise ValueError(f"center has shape {c.shape}")
            A, w = float(amplitude), float(omega)
        except (TypeError, ValueError) as e:
            raise ParameterError(
                f"JointSinusoid.around needs n numbers as center and numbers as amplitude and omega: {e}"
            ) from e
        return cls(center=tuple(c.tolist()), amplitude=(A,) * c.size, omega=(w,) * c.size)

    def __call__(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """Desired positions, velocities and accelerations at times ``t`` [s].

        Raises
        ------
        ParameterError
            If a desired value overflows float64 (huge amplitudes, rates or times).
        """
        ta = _times(t)
        c, A, w = (np.asarray(x) for x in (self.center, self.amplitude, self.omega))

        def motion() -> tuple[Array, Array, Array]:
            tc = ta[..., None]
            s = np.sin(w * tc)
            return c + A * s, A * w * np.cos(w * tc), -A * w**2 * s

        return _finite_motion(self.name, ta, motion)


@dataclass(frozen=True)
class CircleTrajectory(Trajectory):
    """End-effector circle in a horizontal plane, mapped to joints by the closed-form IK.

    x = c_x + r cos(ω t), y = c_y + r sin(ω t), z = c_z. Joint velocities and accelerations
    are exact: q̇ = J⁻¹ ẋ and q̈ = J⁻¹ (ẍ - J̇ q̇) with the planar Jacobian J of (A.5).

    Parameters
    ----------
    params : ScaraParameters
        Arm whose IK is used.
    center : tuple of 3 float
        Circle centre in [m], base frame.
    radius : float
        Radius r in [m].
    omega : float
        Angular rate ω in [rad/s].
    elbow : {"positive", "negative"}
        Which IK branch (sign of θ2) to follow.
    """

    params: ScaraParameters = field(default_factory=ScaraParameters)
    center: Triple = (0.55, 0.0, 0.35)
    radius: float = 0.15
    omega: float = 1.0
    elbow: Literal["positive", "negative"] = "positive"
    name: str = field(default="circle", init=False)

    def __post_init__(self) -> None:
        if not _positive(self.radius):
            raise ParameterError(f"radius must be a finite number > 0 m, got {self.radius!r}")
        if not (is_finite_number(self.omega) and self.omega != 0):
            raise ParameterError(f"omega must be a finite non-zero number of rad/s, got {self.omega!r}")
        _peak_frequency("CircleTrajectory", "radius [m]", float(self.radius), float(self.omega))
        _joint_tuples(self, "center")
        if len(self.center) != 3:
            raise ParameterError(f"center must be (x, y, z) in m, got {self.center!r}")
        if self.elbow not in ("positive", "negative"):
            raise ParameterError(f"elbow must be 'positive' or 'negative', got {self.elbow!r}")
        cf.inverse_kinematics(
            self._path(np.linspace(0.0, 2 * np.pi / abs(self.omega or 1.0), 73))[0], self.params
        )

    def _path(self, t: Array) -> tuple[Array, Array, Array]:
        ta = t[..., None]
        c, s = np.cos(self.omega * ta), np.sin(self.omega * ta)
        z0 = np.zeros_like(ta)
        r, w = self.radius, self.omega
        x = np.concatenate([self.center[0] + r * c, self.center[1] + r * s, self.center[2] + z0], axis=-1)
        dx = np.concatenate([-r * w * s, r * w * c, z0], axis=-1)
        ddx = np.concatenate([-r * w**2 * c, -r * w**2 * s, z0], axis=-1)
        return x, dx, ddx

    def __call__(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """Desired positions, velocities and accelerations at times ``t`` [s].

        Raises
        ------
        ParameterError
            If the circle passes through a singular configuration, or a value overflows
            float64 (huge times).
        """
        ta = _times(t)
        return _finite_motion(self.name, ta, lambda: self._joints(ta))

    def _joints(self, ta: Array) -> tuple[Array, Array, Array]:
        """Joint motion at times ``ta`` [s] (:meth:`__call__`)."""
        x, dx, ddx = self._path(ta)
        sol = cf.inverse_kinematics(x, self.params)
        q = sol.positive if self.elbow == "positive" else sol.negative
        l1, l2 = self.params.l1, self.params.l2
        t1, t12 = q[..., 0], q[..., 0] + q[..., 1]
        j11, j12 = -l1 * np.sin(t1) - l2 * np.sin(t12), -l2 * np.sin(t12)
        j21, j22 = l1 * np.cos(t1) + l2 * np.cos(t12), l2 * np.cos(t12)
        det = j11 * j22 - j12 * j21  # = l1 l2 sin θ2
        if np.any(np.abs(det) < 1e-9):
            raise ParameterError("the circle passes through a singular arm configuration (θ2 = 0 or π)")

        def solve(bx: Array, by: Array) -> tuple[Array, Array]:
            return (j22 * bx - j12 * by) / det, (-j21 * bx + j11 * by) / det

        w1, w2 = solve(dx[..., 0], dx[..., 1])
        w12 = w1 + w2
        # J̇ q̇ for the planar two-link arm
        jdx = -l1 * np.cos(t1) * w1**2 - l2 * np.cos(t12) * w12**2
        jdy = -l1 * np.sin(t1) * w1**2 - l2 * np.sin(t12) * w12**2
        a1, a2 = solve(ddx[..., 0] - jdx, ddx[..., 1] - jdy)
        v = np.stack([w1, w2, dx[..., 2]], axis=-1)
        a = np.stack([a1, a2, ddx[..., 2]], axis=-1)
        return q, v, a

    def describe(self) -> dict[str, Any]:
        """JSON-ready description (parameters by value)."""
        d = asdict(self)
        return {"kind": type(self).__name__, **d}


def scenario(name: str, params: ScaraParameters | None = None) -> Trajectory:
    """Return the named scenario: ``"thesis"``, ``"circle"`` or ``"p2p"``.

    ``"thesis"`` is :class:`ThesisTrajectory` with its assumed defaults (the thesis gives the
    shape of the motion, not its values).

    Raises
    ------
    ParameterError
        For an unknown name.
    """
    if name == "thesis":
        return ThesisTrajectory()
    if name == "circle":
        return CircleTrajectory(params=params or ScaraParameters())
    if name == "p2p":
        return QuinticTrajectory()
    raise ParameterError(f"unknown scenario {name!r}; choose thesis, circle or p2p")


_RK4_STABLE = 2.78
"""Largest K h for which RK4 integrates ė = -K e without growing (2.785 to 4 digits)."""


def _reach(model: Any, frame_id: int) -> tuple[Array, float]:
    """Return a fixed point of the arm and the farthest its frame ``frame_id`` can be from it [m].

    The point is the origin of the first joint of the frame's chain (fixed for a revolute
    joint); the distance is the sum of the link offsets from there to the frame
    (``jointPlacements`` and the frame's placement) plus the travel of its prismatic joints.
    An upper bound, cheap to compute; ``inf`` for joints that are neither revolute nor prismatic,
    or a prismatic joint without limits.
    """
    frame = model.frames[frame_id]
    chain = []
    j = int(frame.parentJoint)
    while j > 0:
        chain.append(j)
        j = int(model.parents[j])
    if not chain:  # a frame on the base does not move
        return np.array(frame.placement.translation), 0.0
    chain.reverse()
    reach = float(np.linalg.norm(frame.placement.translation))
    reach += sum(float(np.linalg.norm(model.jointPlacements[i].translation)) for i in chain[1:])
    for i in chain:
        kind = model.joints[i].shortname()
        if kind in ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"):
            k = model.idx_qs[i]
            reach += max(abs(model.lowerPositionLimit[k]), abs(model.upperPositionLimit[k]))
        elif not kind.startswith(("JointModelR", "JointModelSpherical")):
            return np.zeros(3), np.inf
    return np.array(model.jointPlacements[chain[0]].translation), reach


@dataclass(frozen=True, eq=False)
class ArmCircle(Trajectory):
    """A horizontal circle of an arm's frame, mapped to joints by closed-loop differential IK.

    The frame starts at its position x0 at the home configuration and runs the circle
    x_d(t) = x0 + r (cos ωt - 1, sin ωt, 0) (centre x0 - r e_x, in the base frame). The joint
    motion integrates the CLIK law (Pinocchio's frame Jacobian J, position rows, in the
    base-aligned frame)

        q̇ = J⁺ (ẋ_d + K (x_d - x(q))) + (I - J⁺ J) K_0 (q_home - q),

    with the damped pseudo-inverse J⁺ = Jᵀ (J Jᵀ + λ I)⁻¹ and the null-space term pulling a
    redundant arm towards its home posture, by RK4 at ``step``; q̇_d is the law itself at the
    stored states and q̈_d its central difference. ``traj(t)`` interpolates (cubic Hermite for
    q_d, linear for q̇_d and q̈_d); the simulation samples fall on the stored grid. Pinocchio's
    CLIK, not ``pin-pink``: the circle needs no inequality constraints, so a QP solver (pink's
    qpsolvers back end) would add a dependency and nothing else.

    Parameters
    ----------
    arm : Arm
        The arm (its model is read, not changed).
    frame : str
        A link or joint frame of the arm, e.g. ``"panda_hand"`` or ``"tool0"``.
    radius : float
        Radius r in [m].
    omega : float
        Angular rate ω in [rad/s].
    duration : float
        Time span of the stored motion in [s] (a simulation must not run longer).
    step : float
        Integration step of the CLIK law in [s] (the control period by default).
    gain : float
        K, the position feedback of CLIK, in [1/s].
    posture_gain : float
        K_0, the null-space pull towards home, in [1/s].
    damping : float
        λ of the damped pseudo-inverse in [m²].

    Attributes
    ----------
    ik_error : float
        Largest |x(q_d) - x_d| over the stored motion in [m] (how well the joints follow the
        circle).
    """

    arm: Arm
    frame: str
    radius: float = 0.05
    omega: float = 1.0
    duration: float = 10.0
    step: float = 1e-3
    gain: float = 50.0
    posture_gain: float = 1.0
    damping: float = 1e-8
    name: str = field(default="arm-circle", init=False)
    ik_error: float = field(default=0.0, init=False)
    _table: tuple[Array, Array, Array] = field(default=(), init=False, repr=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        import pinocchio as pin

        positive = (
            ("radius", self.radius),
            ("duration", self.duration),
            ("step", self.step),
            ("gain", self.gain),
            ("posture_gain", self.posture_gain),
            ("damping", self.damping),  # 0 leaves J Jᵀ + λ I singular at a singularity
        )
        for what, value in positive:
            if not _positive(value):
                raise ParameterError(f"{what} must be a finite number > 0, got {value!r}")
        if not is_finite_number(self.omega):
            raise ParameterError(f"omega must be a finite number of rad/s, got {self.omega!r}")
        if self.step > self.duration:
            raise ParameterError(f"step {self.step:g} s must not exceed duration {self.duration:g} s")
        if not isinstance(self.frame, str):
            raise ParameterError(f"frame must be a frame name (str), got {self.frame!r}")
        if not self.arm.model.existFrame(self.frame):
            raise ParameterError(f"the arm has no frame {self.frame!r}")
        for what, value in (("gain", self.gain), ("posture_gain", self.posture_gain)):
            if value * self.step > _RK4_STABLE:
                raise ParameterError(
                    f"{what} {value:g} 1/s times step {self.step:g} s exceeds {_RK4_STABLE} (the stability "
                    f"limit of RK4): give {what} <= {_RK4_STABLE / self.step:.4g} 1/s or a smaller step"
                )
        if abs(self.omega) * self.step > np.pi:
            raise ParameterError(
                f"omega {self.omega:g} rad/s turns the circle by more than π per step of {self.step:g} s, "
                f"which the CLIK integration cannot follow: give |omega| <= {np.pi / self.step:.4g} rad/s "
                "or a smaller step"
            )
        check_steps(self.duration / self.step, f"an ArmCircle of {self.duration:g} s at step {self.step:g} s")
        steps = round(self.duration / self.step)
        model = self.arm.model
        data = model.createData()
        fid = model.getFrameId(self.frame)
        home = np.asarray(getattr(self.arm.params, "home", ()) or np.zeros(model.nv), dtype=np.float64)
        pin.framesForwardKinematics(model, data, home)
        x0 = np.array(data.oMf[fid].translation)
        r, w = float(self.radius), float(self.omega)
        anchor, reach = _reach(model, fid)
        # the circle's farthest point from x0 is 2 r |sin(ωt / 2)| away, ωt over [0, ω duration]
        span = 2.0 * float(np.sin(min(abs(w) * self.duration, np.pi) / 2.0))
        farthest = reach + float(np.linalg.norm(x0 - anchor))  # x0 is within reach of the anchor
        if r * span > farthest:
            raise ParameterError(
                f"the circle of radius {r:g} m is out of the arm's reach: frame {self.frame!r} starts "
                f"{farthest - reach:.3g} m from the arm's first joint and is never more than {reach:.3g} m "
                f"from it (the sum of its link offsets), so no circle of radius above "
                f"{farthest / span:.3g} m can be followed: make it smaller"
            )

        def target(t: float) -> tuple[Array, Array]:
            c, s = np.cos(w * t), np.sin(w * t)
            return x0 + r * np.array([c - 1.0, s, 0.0]), r * w * np.array([-s, c, 0.0])

        def law(t: float, q: Array) -> tuple[Array, float]:
            J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            x = data.oMf[fid].translation
            xd, dxd = target(t)
            pinv = J.T @ np.linalg.inv(J @ J.T + self.damping * np.eye(3))
            qd = pinv @ (dxd + self.gain * (xd - x)) + (np.eye(model.nv) - pinv @ J) @ (
                self.posture_gain * (home - q)
            )
            return qd, float(np.linalg.norm(xd - x))

        h = float(self.step)
        qs, vs = np.empty((steps + 1, model.nv)), np.empty((steps + 1, model.nv))
        q, worst = home.copy(), 0.0
        with np.errstate(over="ignore", invalid="ignore"):  # a diverging integration is refused below
            for k in range(steps + 1):
                t = k * h
                vs[k], err = law(t, q)
                qs[k] = q
                worst = max(worst, err)
                if k == steps:
                    break
                k2 = law(t + h / 2, q + h / 2 * vs[k])[0]
                k3 = law(t + h / 2, q + h / 2 * k2)[0]
                k4 = law(t + h, q + h * k3)[0]
                q = q + h / 6 * (vs[k] + 2 * k2 + 2 * k3 + k4)
            accs = np.gradient(vs, h, axis=0)
        if not (np.isfinite(qs).all() and np.isfinite(vs).all() and np.isfinite(accs).all()):
            raise ParameterError(
                f"the CLIK integration of the circle diverged (gain {self.gain:g} 1/s, posture_gain "
                f"{self.posture_gain:g} 1/s at step {h:g} s): lower the gains or the step"
            )
        lo, hi = self.arm.position_limits
        if np.any(qs < lo) or np.any(qs > hi):
            raise ParameterError(
                f"the circle of radius {r:g} m takes the arm past its joint limits: make it smaller"
            )
        object.__setattr__(self, "_table", (qs, vs, accs))
        object.__setattr__(self, "ik_error", worst)

    def __call__(self, t: ArrayLike) -> tuple[Array, Array, Array]:
        """Desired positions, velocities and accelerations at times ``t`` [s] (0 <= t <= duration)."""
        ta = _times(t)
        qs, vs, accs = self._table
        h, last = float(self.step), qs.shape[0] - 1
        if np.any(ta < 0.0) or np.any(ta > last * h * (1 + 1e-12)):
            raise StateError(f"ArmCircle holds t in [0, {last * h:g}] s; build it with a longer duration")
        x = np.clip(ta / h, 0.0, last)
        k = np.minimum(np.floor(x).astype(np.intp), max(last - 1, 0))
        f = (x - k)[..., None]
        k1 = np.minimum(k + 1, last)
        f2, f3 = f * f, f * f * f
        q = (
            (2 * f3 - 3 * f2 + 1) * qs[k]
            + (f3 - 2 * f2 + f) * h * vs[k]
            + (-2 * f3 + 3 * f2) * qs[k1]
            + (f3 - f2) * h * vs[k1]
        )
        return q, (1 - f) * vs[k] + f * vs[k1], (1 - f) * accs[k] + f * accs[k1]

    def describe(self) -> dict[str, Any]:
        """JSON-ready description (the arm by name, the IK's accuracy)."""
        return {
            "kind": type(self).__name__,
            "arm": getattr(self.arm.params, "name", type(self.arm).__name__),
            "frame": self.frame,
            "radius": self.radius,
            "omega": self.omega,
            "duration": self.duration,
            "step": self.step,
            "gain": self.gain,
            "posture_gain": self.posture_gain,
            "damping": self.damping,
            "ik_error": self.ik_error,
        }


ARM_MOTIONS = ("sinusoid", "p2p", "circle")
"""Desired motions of a generic arm (:func:`arm_motion`)."""
ARM_AMPLITUDE = 0.2
"""Default amplitude of :func:`arm_motion` [rad or m per joint; circle radius in m] (an assumption)."""
ARM_FREQUENCY = 1.0
"""Default frequency of :func:`arm_motion` [rad/s] (an assumption)."""


def arm_motion(
    arm: Arm,
    motion: str = "sinusoid",
    amplitude: float = ARM_AMPLITUDE,
    frequency: float = ARM_FREQUENCY,
    *,
    frame: str | None = None,
    duration: float = 10.0,
) -> Trajectory:
    """Return a desired motion of a generic arm around its home configuration.

    ``"sinusoid"``: :meth:`JointSinusoid.around` the home configuration (amplitude in [rad or
    m] per joint, ``frequency`` in [rad/s]); ``"p2p"``: a :class:`QuinticTrajectory` from home
    to home + ``amplitude`` per joint (2 s move); ``"circle"``: an :class:`ArmCircle` of
    ``frame`` (default: the arm's last link) of radius ``amplitude`` [m] and rate
    ``frequency``, stored for ``duration`` [s]. The home configuration is
    ``arm.params.home`` (an assumption of the registry, or the middle of the joint limits).

    Raises
    ------
    ParameterError
        For an unknown motion, or a sinusoid or move that leaves the joint limits.
    """
    import pinocchio as pin

    if motion not in ARM_MOTIONS:
        raise ParameterError(f"unknown motion {motion!r} of an arm; choose {', '.join(ARM_MOTIONS)}")
    home = np.asarray(getattr(arm.params, "home", ()) or np.zeros(arm.nv), dtype=np.float64)
    if motion == "circle":
        link = frame or [f.name for f in arm.model.frames if f.type == pin.FrameType.BODY][-1]
        return ArmCircle(arm, link, radius=amplitude, omega=frequency, duration=duration)
    lo, hi = arm.position_limits
    reach = np.stack([home - abs(amplitude), home + abs(amplitude)])  # the motion's extremes
    if np.any(reach < lo) or np.any(reach > hi):
        name = getattr(arm.params, "name", "the arm")
        raise ParameterError(
            f"the desired motion leaves the joint limits of {name}: lower the amplitude {amplitude:g}"
        )
    if motion == "sinusoid":
        return JointSinusoid.around(home, amplitude, frequency)
    return QuinticTrajectory(start=tuple(home), goal=tuple(home + amplitude), move_time=2.0)
