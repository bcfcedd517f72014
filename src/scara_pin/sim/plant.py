"""The simulated plant: B Pinocchio robots, their joint friction and its set-valued dry part.

One definition of the plant's acceleration for every integrator and for the reference
solver (:mod:`scara_pin.sim.reference`). The equation of motion is thesis eq. (2.51),

    (D(q) + N²J) q̈ + C(q, q̇) q̇ + F_v q̇ + φ + g(q) = τ,

evaluated by Pinocchio's ABA, with friction from :func:`scara_pin.core.friction.joint_friction`.
The dry part φ is set-valued at q̇_j = 0 (thesis eq. A.45 read as Coulomb's law): a slipping
joint feels φ_j = F_c,j s_j (s_j = ±1 its direction of motion); a *stuck* joint (q̇_j = 0,
q̈_j = 0) feels whatever holding force φ_j keeps it at rest, as long as |φ_j| ≤ F_c,j, and
breaks free in the direction of sign(φ_j) when the holding force would exceed that level.
The holding forces of the stuck set S solve (M⁻¹)_SS φ_S = a0_S, where a0 is the ABA
acceleration with φ_S = 0 (``pinocchio.computeMinverse`` gives M⁻¹).

Plants that share parameters are advanced by one ``pinocchio.abaInParallel`` call; its thread
count adapts to the machine's load (:class:`~scara_pin.model.arm.ThreadChoice`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, cast

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..core.exceptions import ParameterError
from ..model.arm import WORLD, Arm, ThreadChoice, parallel_dynamics

__all__ = ["MAX_JOINTS", "MIN_PARALLEL", "Plant"]

Array = NDArray[np.float64]
Rows = NDArray[np.intp]

MIN_PARALLEL = 8
"""Smallest group of identical plants advanced by one ``abaInParallel`` call (measured: a
pool call costs more than a few plain ``pinocchio.aba`` calls)."""

MAX_JOINTS = 62
"""Most joints a plant may have: a set of stuck joints is coded as the bits of one int64."""


def _net_effort(tau_dry: Array, viscous: Array, v: Array) -> Array:
    """τ - F_c s - F_v q̇ [N·m, N]: the effort ABA integrates, from ``tau_dry`` = τ - F_c s.

    The one place the plant applies the friction law's viscous part (thesis eq. A.45): every
    path (:meth:`Plant.acceleration`, :meth:`Plant.free_acceleration`) calls it, and so gives
    the same bits.
    """
    out: Array = tau_dry - viscous * v
    return out


class _Group:
    """Identical plants advanced by one parallel call (rows of the batch)."""

    def __init__(self, robot: Arm, rows: Rows, max_threads: int) -> None:
        self.robot = robot
        self.rows = rows
        self.contiguous = bool(rows.size and np.all(np.diff(rows) == 1))
        self.index: slice | Rows = slice(int(rows[0]), int(rows[-1]) + 1) if self.contiguous else rows
        # one measured thread count for the whole group, another for its subsets (events):
        # their costs per sample differ, and must not be mixed
        self.threads, self.subset_threads = ThreadChoice(max_threads), ThreadChoice(max_threads)
        self.pool = pin.ModelPool(robot.model, max(self.threads.candidates))
        self.out = np.empty((rows.size, robot.model.nv))


class Plant:
    """B simulated robots with set-valued dry friction (see the module docstring).

    Parameters
    ----------
    robots : sequence of Arm
        One plant per row of the batch; robots with equal parameters share one parallel call.
    max_threads : int, optional
        Largest thread count of ``abaInParallel`` (default: the smallest ``Robot.threads`` of
        the robots, the CPU count unless set lower, e.g. 1 per sweep worker).

    Attributes
    ----------
    viscous, coulomb : ndarray, shape (B, n)
        Arm-side friction coefficients F_v [N·m·s/rad, N·s/m] and F_c [N·m, N].
    dry : ndarray of bool, shape (B, n)
        Joints with dry friction (F_c > 0): the only ones that stick. Without it the friction
        is F_v q̇, smooth at q̇ = 0, and a velocity reversal is no event.
    effort_limit, velocity_limit : ndarray, shape (B, n)
        Joint limits from the URDFs [N·m, N] and [rad/s, m/s].
    position_lower, position_upper : ndarray, shape (B, n)
        Joint position limits [rad, m] (the end stops of the stepping engine).
    """

    def __init__(self, robots: Sequence[Arm], *, max_threads: int | None = None) -> None:
        self.robots = list(robots)
        self.batch = len(self.robots)
        self.nv = int(self.robots[0].model.nv)
        if self.nv > MAX_JOINTS:
            raise ParameterError(f"the plant supports at most {MAX_JOINTS} joints, got {self.nv}")
        self.viscous = np.stack([r.friction_coefficients[0] for r in self.robots])
        self.coulomb = np.stack([r.friction_coefficients[1] for r in self.robots])
        self.dry = self.coulomb > 0.0
        self.effort_limit = np.stack([r.effort_limit for r in self.robots])
        self.velocity_limit = np.stack([r.velocity_limit for r in self.robots])
        for what, attr, bound in (
            ("effort", "effort", self.effort_limit),
            ("speed", "velocity", self.velocity_limit),
        ):
            bad = ~(bound > 0.0)  # NaN too
            if bad.any():
                i, j = (int(x) for x in np.argwhere(bad)[0])
                raise ParameterError(
                    f"joint {self.robots[i].joint_names[j]!r} has the {what} limit {bound[i, j]:g} "
                    f"(URDF <limit {attr}=...>, 0 where absent): a plant saturates efforts at the effort "
                    "limit and detects divergence beyond the speed limit, so both must be > 0; set them "
                    "in the URDF"
                )
        limits = [r.position_limits for r in self.robots]
        self.position_lower = np.stack([lo for lo, _ in limits])
        self.position_upper = np.stack([hi for _, hi in limits])
        threads = max_threads or min(r.threads for r in self.robots)
        by_params: dict[Any, list[int]] = {}
        for i, r in enumerate(self.robots):
            by_params.setdefault(r.params, []).append(i)
        self._singles: list[int] = []
        self._groups: list[_Group] = []
        for rows in by_params.values():
            if len(rows) < MIN_PARALLEL:
                self._singles += rows
            else:
                self._groups.append(_Group(self.robots[rows[0]], np.asarray(rows, dtype=np.intp), threads))
        self._single_robot = self.robots[0] if self.batch == 1 else None
        self._group_of = np.full(self.batch, -1, dtype=np.intp)
        for gi, g in enumerate(self._groups):
            self._group_of[g.rows] = gi

    def friction_modes(self, v: Array) -> tuple[NDArray[np.bool_], Array]:
        """Friction modes of the states ``v`` ``(B, n)``: the stuck joints and the slip directions s.

        A joint with dry friction (:attr:`dry`) at rest is stuck (s = 0; :meth:`settle` decides
        whether it breaks free); a moving one slips, s = sign(q̇). A joint without dry friction
        never sticks: its s is 0, since F_c s = 0 whatever the direction.
        """
        stuck = (v == 0.0) & self.dry
        return stuck, np.where(self.dry & ~stuck, np.sign(v), 0.0)

    def free_acceleration(self, tau_dry: Array) -> Callable[[Array, Array], Array]:
        """Return f(q, q̇) = ABA(q, q̇, tau_dry - F_v q̇) of every row (no joint stuck).

        The smooth path of the stepping engine. ``tau_dry`` = τ - F_c s (:meth:`dry_adjusted`)
        is read at each call, so the caller may update it in place; the effort is
        :func:`_net_effort`'s, as in :meth:`acceleration`.
        """
        viscous = self.viscous
        if self.batch > 1:
            return lambda q, v: self.aba(q, v, _net_effort(tau_dry, viscous, v))
        r, visc, tau = self.robots[0], viscous[0], tau_dry[0]
        model, data, aba = r.model, r.data, pin.aba

        def free(q: Array, v: Array) -> Array:
            v0 = v[0]
            return cast(Array, aba(model, data, q[0], v0, _net_effort(tau, visc, v0), WORLD)[None])

        return free

    def aba(self, q: Array, v: Array, tau: Array, rows: Rows | None = None) -> Array:
        """ABA accelerations [rad/s², m/s²] of all rows, or of ``rows`` (``q`` etc. then hold those rows)."""
        if self._single_robot is not None:
            r = self._single_robot
            return cast(Array, pin.aba(r.model, r.data, q[0], v[0], tau[0], WORLD)[None])
        out = np.empty_like(q)
        if rows is not None:  # a subset: groups of it still share one parallel call
            single = np.ones(rows.size, dtype=bool)
            gid = self._group_of[rows]
            for gi in np.unique(gid[gid >= 0]).tolist():
                sel = np.flatnonzero(gid == gi)
                if sel.size >= MIN_PARALLEL:
                    g = self._groups[gi]
                    arrays = [np.ascontiguousarray(x[sel]) for x in (q, v, tau)]
                    buf = np.empty((sel.size, self.nv))
                    out[sel] = parallel_dynamics(pin.abaInParallel, g.pool, g.subset_threads, arrays, buf)
                    single[sel] = False
            for k in np.flatnonzero(single).tolist():
                r = self.robots[int(rows[k])]
                out[k] = pin.aba(r.model, r.data, q[k], v[k], tau[k], WORLD)
            return out
        for i in self._singles:
            r = self.robots[i]
            out[i] = pin.aba(r.model, r.data, q[i], v[i], tau[i], WORLD)
        for g in self._groups:
            arrays = [x[g.index] for x in (q, v, tau)]
            out[g.index] = parallel_dynamics(pin.abaInParallel, g.pool, g.threads, arrays, g.out)
        return out

    def dry_adjusted(self, tau: Array, direction: Array, rows: Rows | None = None) -> Array:
        """τ - F_c s: the applied efforts less the dry friction of the slip directions s.

        The plant evaluates the friction law f = F_v q̇ + F_c s of
        :func:`~scara_pin.core.friction.joint_friction` (with the slip directions s) in two parts,
        always in the same order so that every path gives the same bits: this one, constant
        while the friction modes and τ are, and F_v q̇ at each evaluation (:meth:`acceleration`).
        ``tests/test_stepping.py`` checks the split against :func:`~scara_pin.core.friction.joint_friction`.
        """
        coulomb = self.coulomb if rows is None else self.coulomb[rows]
        return tau - coulomb * direction

    def acceleration(
        self, q: Array, v: Array, tau_dry: Array, stuck: NDArray[np.bool_] | None, rows: Rows | None = None
    ) -> tuple[Array, Array | None]:
        """Accelerations and holding forces under the current friction modes.

        Parameters
        ----------
        q, v : ndarray, shape (R, n)
            States of the rows [rad, m; rad/s, m/s].
        tau_dry : ndarray, shape (R, n)
            τ - F_c s (:meth:`dry_adjusted`) [N·m, N], s = 0 at stuck joints.
        stuck : ndarray of bool, shape (R, n), or None
            Joints held at rest by dry friction (their q̇_j must be 0); None: none is.
        rows : ndarray of int, optional
            Batch rows the arrays belong to (default: all rows, in order).

        Returns
        -------
        a : ndarray, shape (R, n)
            q̈, exactly 0 at stuck joints.
        hold : ndarray, shape (R, n), or None
            Holding forces φ_j of stuck joints [N·m, N] (0 elsewhere); None without stuck joints.
        """
        viscous = self.viscous if rows is None else self.viscous[rows]
        tau_net = _net_effort(tau_dry, viscous, v)
        a = self.aba(q, v, tau_net, rows)
        if stuck is None:
            return a, None
        hold = np.zeros_like(a)
        R = np.flatnonzero(stuck.any(axis=1))
        if R.size == 0:
            return a, hold
        # Columns of M⁻¹ for the stuck joints, from ABA itself (linear in τ): one batched call
        # per joint, M⁻¹ e_j = ABA(q, q̇, τ + e_j) - ABA(q, q̇, τ), with e_j = 1 N·m or N
        qR, vR, tR, aR = q[R], v[R], tau_net[R], a[R]
        sub_rows = R if rows is None else rows[R]
        cols: dict[int, Array] = {}
        for j in np.flatnonzero(stuck[R].any(axis=0)).tolist():
            pushed = tR.copy()
            pushed[:, j] += 1.0
            cols[j] = self.aba(qR, vR, pushed, sub_rows) - aR
        # rows with the same stuck set S share one solve; a set is coded as the integer Σ 2^j
        codes = stuck[R].astype(np.int64) @ (np.int64(1) << np.arange(self.nv, dtype=np.int64))
        if R.size == 1:
            patterns, which = codes, np.zeros(1, dtype=np.intp)
        else:
            patterns, which = np.unique(codes, return_inverse=True)
        for p, code in enumerate(patterns.tolist()):
            K = np.flatnonzero(which.reshape(-1) == p)
            S = [j for j in range(self.nv) if code >> j & 1]
            M_SS = np.stack([np.stack([cols[b][K, a_] for b in S], axis=-1) for a_ in S], axis=1)
            phi = np.linalg.solve(M_SS, aR[K][:, S, None])[..., 0]
            corrected = aR[K] - sum(cols[b][K] * phi[:, [m]] for m, b in enumerate(S))
            corrected[:, S] = 0.0
            a[R[K]] = corrected
            hold[R[K][:, None], S] = phi
        return a, hold

    def settle(
        self,
        q: Array,
        v: Array,
        tau: Array,
        direction: Array,
        stuck: NDArray[np.bool_],
        at_stop: Array | None = None,
        rows: Rows | None = None,
    ) -> tuple[Array, Array]:
        """Release stuck joints whose holding force exceeds F_c; return q̈ and τ - F_c s.

        ``direction`` and ``stuck`` are updated in place: a released joint slips in the
        direction of its holding force (the direction it is pushed; 0 for a joint without dry
        friction, see :meth:`friction_modes`). One joint per row is
        released at a time (the largest excess first) and the holding forces recomputed, so
        that the released joint's motion is taken into account for the others. A joint at an
        end stop (``at_stop`` +1 upper, -1 lower) pushed into the stop stays: the stop takes
        any force in that direction.
        """
        coulomb = self.coulomb if rows is None else self.coulomb[rows]
        while True:
            tau_dry = self.dry_adjusted(tau, direction, rows)
            a, hold = self.acceleration(q, v, tau_dry, stuck, rows)
            if hold is None or not stuck.any():
                return a, tau_dry
            excess = np.where(stuck, np.abs(hold) - coulomb, 0.0)
            if at_stop is not None:
                excess[at_stop * hold > 0.0] = -np.inf  # pushed into its stop
            over = ~(excess <= 0.0)  # NaN (a non-finite effort) too: the run then diverges, not holds
            if not over.any():
                return a, tau_dry
            for k in np.flatnonzero(over.any(axis=1)).tolist():
                j = int(np.argmax(excess[k]))
                stuck[k, j] = False
                # without dry friction (a joint released from an end stop) the direction is 0
                direction[k, j] = (1.0 if hold[k, j] > 0 else -1.0) if coulomb[k, j] > 0.0 else 0.0
