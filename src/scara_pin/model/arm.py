"""Arms as Pinocchio models, with motor inertia, friction and batched dynamics.

:class:`Arm` is the generic kind (any fixed-base URDF, n joints; loaded by
:func:`scara_pin.model.arms.load_arm`); :class:`Robot` is the thesis SCARA arm, one arm of that kind
with the thesis layer (:class:`ScaraParameters`, closed form, cross-checks) on top.

Pinocchio's CRBA / RNEA / ABA include ``model.armature``, set here to N²J (thesis eq.
A.43); URDF cannot express it. Pinocchio ignores URDF ``<dynamics>`` friction, so friction
(eq. A.45, corrected) is added to RNEA's torque and subtracted before ABA. The equation of
motion is thesis eq. (2.51): (D(q) + J) q̈ + C(q, q̇) q̇ + f(q̇) + g(q) = τ.
"""

from __future__ import annotations

import os
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any, cast

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ..core.arrays import BatchRows, as_joint_array
from ..core.exceptions import ParameterError, StateError
from ..core.friction import joint_friction

__all__ = ["WORLD", "Arm", "ThreadChoice", "parallel_dynamics"]

Array = NDArray[np.float64]

WORLD = pin.Convention.WORLD
"""ABA convention of every single-robot call: ``abaInParallel`` uses it, so one robot and a
batch give bit-identical accelerations (the default LOCAL convention differs in the last bits)."""


PROBE = 4
"""Consecutive calls a thread count gets each time it is measured. The first call after a
change of count is not counted: OpenMP threads that fell asleep wake up during it, a cost the
count does not pay in a steady run."""

WINDOW = 8
"""Most recent calls per thread count whose median is its cost (one slow call, such as a
preemption, does not move a median)."""

SWITCH_GAIN = 0.8
"""A thread count replaces the current one when it costs less than this fraction of it."""

ABORT_RATIO = 1.5
"""A measurement of another count stops at its first counted call when that call costs more
than this multiple of the current count's (it is losing, e.g. 2 threads beside a busy process)."""

MAX_BACKOFF = 16
"""Measurements that keep the current count stretch the interval between them, up to this
multiple of ``explore`` (each one costs slow calls on a busy machine)."""


class ThreadChoice:
    """Thread count of one ``abaInParallel`` call site, chosen by measuring, not by guessing.

    On a shared machine OpenMP threads that wait for each other at every call lose a scheduler
    slice whenever another process holds a core (measured on 2 cores: 2 threads take 5× to
    70× longer than idle beside one CPU-bound process, 1 thread is unaffected). Each candidate
    count is timed per sample in bursts of :data:`PROBE` consecutive calls, first all in turn,
    then another one every ``explore`` calls; the count whose median cost over its latest
    calls is lowest by a clear margin (:data:`SWITCH_GAIN`) is used, so the choice follows the
    load as it changes. A burst that is clearly losing stops early (:data:`ABORT_RATIO`), and
    bursts that keep the choice come less often (up to :data:`MAX_BACKOFF` times).

    A measurement of a count is taken in the rhythm of the caller and never from the first call
    after a change of count: a count measured only by single calls after long pauses (its
    threads asleep) looks slower than it is, and would never be chosen again (measured before
    this rule: a 1000-robot batch kept 1 thread at 620 µs a call where 2 threads took 383 µs).

    Parameters
    ----------
    max_threads : int
        Largest thread count tried (default: the number of CPUs, at most 8).
    explore : int
        Calls between two measurements of the other candidates, at first (at least
        ``2 PROBE``).
    """

    def __init__(self, max_threads: int | None = None, explore: int = 256) -> None:
        top = max(1, min(max_threads or os.cpu_count() or 1, 8))
        self.candidates = sorted({1, top})
        self.explore = max(explore, 2 * PROBE)
        self.current = top
        self._recent: dict[int, deque[float]] = {c: deque(maxlen=WINDOW) for c in self.candidates}
        self._warm_up = list(self.candidates)  # counts still to measure before the first choice
        self._warming = True
        self._probe = 0  # count being measured (0: none)
        self._left = 0  # calls left in its burst
        self._interval = self.explore
        self._until = 0  # calls until the next burst
        self._bursts = 0
        self._previous = 0  # thread count of the previous call (0: none yet)
        self._changed = True

    def pick(self) -> int:
        """Thread count for the next call."""
        if self._left == 0:
            others = [c for c in self.candidates if c != self.current]
            if self._warm_up:
                self._start(self._warm_up.pop(0))
            elif others and self._until <= 0:
                self._start(others[self._bursts % len(others)])
                self._bursts += 1
        if self._left > 0:
            n = self._probe
            self._left -= 1
            if self._left == 0:
                self._until = self._interval
        else:
            n = self.current
            self._until -= 1
        self._changed = n != self._previous
        self._previous = n
        return n

    def _start(self, n: int) -> None:
        self._probe, self._left = n, PROBE
        if n != self.current:
            self._recent[n].clear()

    def record(self, threads: int, seconds: float, samples: int) -> None:
        """Record the duration of a call with ``threads`` threads over ``samples`` samples."""
        if self._changed:  # the first call after a change of count (see the class docstring)
            return
        per = seconds / max(samples, 1)
        self._recent[threads].append(per)
        if self._warming:  # no choice before every count has had its burst
            if self._warm_up or self._left:
                return
            self._warming = False
        cost = {c: sorted(r)[len(r) // 2] for c, r in self._recent.items() if len(r) >= PROBE - 1}
        mine = cost.get(self.current, np.inf)
        probing = threads != self.current
        if probing and self._left and per > ABORT_RATIO * mine:  # losing: stop the burst early
            self._left, self._until = 0, self._interval
            self._interval = min(self._interval * 2, MAX_BACKOFF * self.explore)
            return
        best = min(cost, key=cost.__getitem__)
        if best != self.current and cost[best] < SWITCH_GAIN * mine:
            self.current = best
            self._interval = self.explore
        elif probing and not self._left:  # a full burst that kept the choice
            self._interval = min(self._interval * 2, MAX_BACKOFF * self.explore)


def parallel_dynamics(fn: Any, pool: Any, threads: ThreadChoice, arrays: list[Array], out: Array) -> Array:
    """Run ``pinocchio.abaInParallel`` / ``rneaInParallel`` on ``(B, n)`` arrays into ``out``.

    The one place that calls Pinocchio's thread pools: a C-ordered ``(B, n)`` array is a
    column-major ``(n, B)`` matrix, so Eigen reads the transposes in place (no copies), and the
    thread count comes from ``threads``, which times each call.
    """
    n = threads.pick()
    t0 = time.perf_counter()
    fn(n, pool, *(np.ascontiguousarray(a).T for a in arrays), out.T)
    threads.record(n, time.perf_counter() - t0, out.shape[0])
    return out


class Arm:
    """Pinocchio model and workspace of a fixed-base arm with n one-coordinate joints.

    The generic kind of robot: every dynamics method accepts one state of shape ``(n,)`` or a
    batch ``(B, n)`` and returns the matching shape. The equation of motion is
    (M(q) + J) q̈ + C(q, q̇) q̇ + F_v q̇ + F_c sign(q̇) + g(q) = τ (thesis eq. 2.51 for any n),
    with M, C, g from Pinocchio, the armature J in ``model.armature``, and the friction added to
    RNEA's torque and subtracted before ABA (Pinocchio ignores URDF ``<dynamics>``). Build one
    with :func:`scara_pin.model.arms.load_arm` (any URDF or a registered name) or, for the thesis
    arm, :func:`load_robot`.

    Attributes
    ----------
    model : pinocchio.Model
        Immutable description (armature, gravity); nq = nv = n.
    data : pinocchio.Data
        Mutable workspace of ``model``; methods overwrite it.
    params : frozen dataclass
        What the arm was built from (hashable: plants with equal ``params`` share one parallel
        call): :class:`~scara_pin.thesis.parameters.ScaraParameters` for the thesis arm,
        :class:`~scara_pin.model.arms.ArmParameters` otherwise.
    urdf_text : str
        The URDF the model was built from.
    urdf_path : pathlib.Path or None
        The file it was read from, or ``None``.
    joint_names : tuple of str
        The n joints, in Pinocchio's order.
    """

    def __init__(
        self,
        model: Any,
        params: Any,
        urdf_text: str,
        urdf_path: Path | None,
        friction: tuple[Array, Array],
        visual_model: Callable[[], Any] | None = None,
    ) -> None:
        if model.nq != model.nv:
            raise ParameterError(
                f"an Arm needs one coordinate per joint, got nq = {model.nq}, nv = {model.nv}"
            )
        self.model = model
        self.data = model.createData()
        self.params = params
        self.urdf_text = urdf_text
        self.urdf_path = urdf_path
        self.joint_names: tuple[str, ...] = tuple(model.names[1:])
        self.threads = max(1, min(os.cpu_count() or 1, 8))
        self._pool: Any = None
        self._choice: ThreadChoice | None = None
        viscous, coulomb = (np.array(x, dtype=np.float64) for x in friction)
        for what, values in (("viscous friction (URDF damping)", viscous), ("dry friction", coulomb)):
            bad = ~(np.isfinite(values) & (values >= 0.0)) if values.shape == (model.nv,) else None
            if bad is None or bad.any():
                j = 0 if bad is None else int(np.argmax(bad))
                raise ParameterError(
                    f"the {what} of joint {self.joint_names[j]!r} must be a finite number >= 0, got "
                    f"{values.tolist()}: friction that feeds energy into the arm is not physical"
                )
        viscous.setflags(write=False)
        coulomb.setflags(write=False)
        self._viscous, self._coulomb = viscous, coulomb
        self._friction_rows = BatchRows()
        self._visual_builder = visual_model
        self._visual: Any = None

    def __getstate__(self) -> dict[str, Any]:
        """Return the picklable state (for sweep and tuning workers).

        The workspace, the thread pool and the visual model are left out and rebuilt on demand
        (the visual model from ``urdf_text``).
        """
        transient = ("data", "_pool", "_choice", "_visual_builder", "_visual", "_friction_rows")
        return {k: v for k, v in self.__dict__.items() if k not in transient}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.data = self.model.createData()
        self._pool = self._choice = self._visual_builder = self._visual = None
        self._friction_rows = BatchRows()
        for coefficients in (self._viscous, self._coulomb):
            coefficients.setflags(write=False)

    def __repr__(self) -> str:
        src = str(self.urdf_path) if self.urdf_path is not None else type(self.params).__name__
        return f"{type(self).__name__}(nq={self.model.nq}, joints={list(self.joint_names)}, source={src!r})"

    @property
    def nv(self) -> int:
        """Number of joints n."""
        return int(self.model.nv)

    @property
    def visual_model(self) -> Any:
        """The visual ``pinocchio.GeometryModel`` (built on first use; meshes found via package dirs)."""
        if self._visual is None:
            from .urdf_io import pinocchio_visual_model

            build = self._visual_builder or (lambda: pinocchio_visual_model(self.model, self.urdf_text))
            self._visual = build()
        return self._visual

    @property
    def friction_coefficients(self) -> tuple[Array, Array]:
        """Arm-side friction coefficients (viscous F_v, dry F_c) per joint; read-only arrays.

        Viscous in [N·m·s/rad] (revolute) or [N·s/m] (prismatic), dry in [N·m] or [N].
        """
        return self._viscous, self._coulomb

    @property
    def effort_limit(self) -> Array:
        """Joint effort limits in [N·m] (revolute) or [N] (prismatic), from the URDF."""
        return np.array(self.model.effortLimit, dtype=np.float64)

    @property
    def velocity_limit(self) -> Array:
        """Joint speed limits in [rad/s] or [m/s], from the URDF."""
        return np.array(self.model.velocityLimit, dtype=np.float64)

    @property
    def position_limits(self) -> tuple[Array, Array]:
        """Lower and upper joint position limits in [rad] or [m]."""
        return (
            np.asarray(self.model.lowerPositionLimit, dtype=np.float64).copy(),
            np.asarray(self.model.upperPositionLimit, dtype=np.float64).copy(),
        )

    def _joint_array(self, x: ArrayLike, name: str) -> Array:
        return as_joint_array(x, name, n=self.nv, max_ndim=2)

    def _each(self, fn: Callable[..., Array], *arrays: ArrayLike, names: tuple[str, ...]) -> Array:
        checked = [self._joint_array(a, n) for a, n in zip(arrays, names, strict=True)]
        shapes = {a.shape for a in checked}
        if len(shapes) != 1:
            raise StateError(f"{', '.join(names)} must have the same shape, got {[a.shape for a in checked]}")
        if checked[0].ndim == 1:
            single: Array = fn(*checked)
            return _finite(single, checked, names)
        return _finite(np.stack([fn(*row) for row in zip(*checked, strict=True)]), checked, names)

    def mass_matrix(self, q: ArrayLike) -> Array:
        """Joint-space inertia M(q) + J (CRBA, full symmetric), ``(n, n)`` or ``(B, n, n)``."""

        def one(qi: Array) -> Array:
            M = pin.crba(self.model, self.data, qi)
            out: Array = np.triu(M) + np.triu(M, 1).T
            return out

        return self._each(one, q, names=("q",))

    def bias_forces(self, q: ArrayLike, v: ArrayLike) -> Array:
        """C(q, q̇) q̇ + g(q) in [N·m] or [N] (Pinocchio ``nonLinearEffects``)."""
        return self._each(
            lambda qi, vi: np.array(pin.nonLinearEffects(self.model, self.data, qi, vi)),
            q,
            v,
            names=("q", "v"),
        )

    def gravity(self, q: ArrayLike, *, check: bool = True) -> Array:
        """Generalised gravity g(q) in [N·m] or [N] (Pinocchio ``computeGeneralizedGravity``).

        ``check=False`` skips input validation (for trusted float64 arrays in inner loops).
        """
        if not check and np.ndim(q) == 1:
            return np.array(pin.computeGeneralizedGravity(self.model, self.data, q))
        return self._each(
            lambda qi: np.array(pin.computeGeneralizedGravity(self.model, self.data, qi)),
            q,
            names=("q",),
        )

    def friction(self, v: ArrayLike, *, check: bool = True) -> Array:
        """Joint friction F_v q̇ + F_c sign(q̇) in [N·m] or [N] (the thesis arm: eq. A.45, corrected).

        ``check=False`` skips input validation (for trusted float64 arrays in inner loops).
        """
        va = self._joint_array(v, "v") if check else cast(Array, v)
        viscous, coulomb = self._viscous, self._coulomb
        if va.ndim == 2:  # a batch: full-size coefficients (see BatchRows)
            viscous, coulomb = self._friction_rows(va.shape[0], viscous, coulomb)
        return joint_friction(va, viscous, coulomb)

    def _parallel(self, fn: Any, arrays: list[Array]) -> Array:
        """Batched RNEA/ABA on ``self.threads`` threads (``pin.*InParallel``), else one call."""
        if arrays[0].ndim == 1:
            if fn is pin.rneaInParallel:
                return np.array(pin.rnea(self.model, self.data, *arrays), dtype=np.float64)
            return np.array(pin.aba(self.model, self.data, *arrays, WORLD), dtype=np.float64)
        if self._pool is None or self._choice is None or max(self._choice.candidates) != self.threads:
            self._choice = ThreadChoice(self.threads)
            self._pool = pin.ModelPool(self.model, self.threads)
        return parallel_dynamics(
            fn, self._pool, self._choice, arrays, np.empty((arrays[0].shape[0], self.model.nv))
        )

    def _checked(self, arrays: tuple[ArrayLike, ...], names: tuple[str, ...]) -> list[Array]:
        out = [self._joint_array(a, n) for a, n in zip(arrays, names, strict=True)]
        if len({a.shape for a in out}) != 1:
            raise StateError(f"{', '.join(names)} must have the same shape, got {[a.shape for a in out]}")
        return out

    def inverse_dynamics(self, q: ArrayLike, v: ArrayLike, a: ArrayLike, *, check: bool = True) -> Array:
        """Torque τ = RNEA(q, q̇, q̈) + f(q̇) producing acceleration ``a`` [rad/s², m/s²].

        Batches run on ``self.threads`` threads with ``pinocchio.rneaInParallel``.
        ``check=False`` skips input validation (trusted float64 arrays of equal shape).
        """
        if not check and isinstance(q, np.ndarray) and q.ndim == 1:  # the 1 kHz loop: no copy
            va = cast(Array, v)
            tau: Array = pin.rnea(self.model, self.data, q, va, a) + joint_friction(
                va, self._viscous, self._coulomb
            )
            return tau
        if not check:
            arrays = cast(list[Array], [q, v, a])
            return self._parallel(pin.rneaInParallel, arrays) + self.friction(arrays[1], check=False)
        arrays = self._checked((q, v, a), ("q", "v", "a"))
        out = self._parallel(pin.rneaInParallel, arrays) + self.friction(arrays[1], check=False)
        return _finite(out, arrays, ("q", "v", "a"))

    def forward_dynamics(self, q: ArrayLike, v: ArrayLike, tau: ArrayLike, *, check: bool = True) -> Array:
        """Acceleration q̈ = ABA(q, q̇, τ - f(q̇)) in [rad/s²] or [m/s²].

        Batches run on ``self.threads`` threads with ``pinocchio.abaInParallel``.
        ``check=False`` skips input validation (trusted float64 arrays of equal shape).
        """
        if not check:
            qa, va, ta = cast(list[Array], [q, v, tau])
            return self._parallel(pin.abaInParallel, [qa, va, ta - self.friction(va, check=False)])
        qa, va, ta = self._checked((q, v, tau), ("q", "v", "tau"))
        out = self._parallel(pin.abaInParallel, [qa, va, ta - self.friction(va, check=False)])
        return _finite(out, [qa, va, ta], ("q", "v", "tau"))

    def frame_position(self, q: ArrayLike, frame: str) -> Array:
        """Position of the origin of ``frame`` (a link or joint of the URDF) in the base frame [m].

        Raises
        ------
        ParameterError
            If the model has no frame of that name.
        """
        if not (isinstance(frame, str) and self.model.existFrame(frame)):
            raise ParameterError(f"no frame {frame!r} in this arm; its links: {_link_names(self.model)}")
        fid = self.model.getFrameId(frame)

        def one(qi: Array) -> Array:
            pin.framesForwardKinematics(self.model, self.data, qi)
            return np.array(self.data.oMf[fid].translation)

        return self._each(one, q, names=("q",))


def _link_names(model: Any) -> list[str]:
    return [f.name for f in model.frames if f.type == pin.FrameType.BODY]


def _finite(out: Array, inputs: list[Array], names: tuple[str, ...]) -> Array:
    """Return ``out``, or raise StateError if finite inputs gave non-finite dynamics (overflow)."""
    if np.all(np.isfinite(out)):
        return out
    largest = ", ".join(
        f"max |{n}| = {float(np.abs(a).max()):.3g}" for n, a in zip(names, inputs, strict=True)
    )
    raise StateError(
        f"the dynamics overflow for this state ({largest}): the result is not finite. Give "
        "physically meaningful values (speeds within a few times the joint speed limits)"
    )
