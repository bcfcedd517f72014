"""The one stepping engine: one robot is a batch of one.

:func:`~scara_pin.sim.simulation.simulate` and :func:`~scara_pin.sim.batch.simulate_batch` both run
:func:`run_loop`.

Every control period T the controller reads the (optionally noisy) state of all B robots and
returns efforts, saturated at the plant's limits and held until the next sample (zero-order
hold). Between two samples the plant (:class:`~scara_pin.sim.plant.Plant`) is integrated in
substeps of length ``dt`` (T a whole multiple of ``dt``) by

- ``"const-accel"`` (the default): the acceleration at the start of the substep is held and
  the motion integrated exactly for it, q ← q + q̇ h + q̈ h²/2, q̇ ← q̇ + q̈ h (one ABA per
  substep; order 1, with an error constant about 50× smaller than Euler's on the thesis
  loop, because positions — what the tracking metrics measure — are integrated to second
  order);
- ``"euler"``: semi-implicit Euler, q̇ ← q̇ + q̈ h, q ← q + q̇ h (one ABA per substep, order 1);
- ``"midpoint"``: the explicit midpoint rule (two ABA per substep, order 2);
- ``"rk4"``: the classical Runge-Kutta scheme (four ABA per substep, order 4),

with the dry-friction discontinuity handled as an event, not stepped over: inside a substep
each slipping joint keeps its friction direction; when the velocity of a joint with dry
friction reaches zero the substep is cut at that instant (located by the Illinois variant of
regula falsi on the integrator's own solution, exact in one iteration for Euler), the joint
is stopped (q̇_j = 0), and the set-valued friction law decides whether it sticks or slips on
in the other direction (:meth:`~scara_pin.sim.plant.Plant.settle`). A stuck joint is
re-examined at every substep start and breaks free as soon as its holding force exceeds F_c.
Without this, a sign(q̇) plant chatters at every velocity reversal and fixed-step schemes
converge to the physical stick-slip solution only slowly; with it, metrics converge as ``dt``
shrinks to the reference of :mod:`scara_pin.sim.reference` (tight adaptive integration, the
same events). A joint without dry friction (F_c = 0, e.g. the example-robot-data arms) never
sticks, and its reversals are no events: its friction F_v q̇ is smooth.

States are recorded, and metrics accumulated, at the control samples t = kT.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal, cast

import numpy as np
from numpy.typing import NDArray

from ..control.controllers import Controller
from ..core.arrays import TILE_MIN, tile_rows
from ..core.exceptions import ParameterError, SimulationDivergedError
from ..core.limits import check_limit, check_steps
from .metrics import MetricAccumulator
from .plant import Plant, Rows
from .trajectory import Trajectory, desired_motion

__all__ = ["INTEGRATORS", "RUNAWAY_SPEED_FACTOR", "Integrator", "LoopOutput", "control_samples", "run_loop"]

Array = NDArray[np.float64]
Integrator = Literal["const-accel", "euler", "midpoint", "rk4"]
"""Name of a substep scheme (see the module docstring)."""
INTEGRATORS: tuple[str, ...] = ("const-accel", "euler", "midpoint", "rk4")
"""Every substep scheme, the default first."""

RUNAWAY_SPEED_FACTOR = 50.0
"""A joint faster than this multiple of its speed limit counts as diverged."""

MAX_EVENTS = 32
"""Friction events one robot may have inside one substep before the engine gives up locating
them and stops the offending joints where they are (a guard against Zeno sequences)."""

_NOISE_BLOCK = 256
"""Control samples of sensor noise drawn per robot at a time (each robot has its own stream)."""

_BLOCK_VALUES = 24576
_BLOCK_MIN, _BLOCK_MAX = 8, 512
"""Control samples buffered per metrics update: about ``_BLOCK_VALUES`` values per buffer (B n
per sample), so that a block stays in cache (measured at B = 1000: 11 µs per sample at 8
samples a block against 37 µs at 512), within [``_BLOCK_MIN``, ``_BLOCK_MAX``]."""


def control_samples(duration: float, dt: float, period: float) -> tuple[int, int]:
    """Return the number of control periods K in ``duration`` and of substeps per period.

    Raises
    ------
    ParameterError
        If ``duration`` or ``dt`` is not positive and finite, or ``duration`` is not a whole
        multiple of the period, or the period not a whole multiple of ``dt``.
    """
    if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0.0):
        raise ParameterError(f"duration must be a positive number of seconds, got {duration!r}")
    if not (isinstance(dt, int | float) and math.isfinite(dt) and dt > 0.0):
        raise ParameterError(f"dt must be a positive number of seconds, got {dt!r}")
    check_steps(duration / dt, f"a run of {duration:g} s at dt = {dt:g} s")
    hold = round(period / dt)
    if hold < 1 or abs(hold * dt - period) > 1e-9 * period:
        raise ParameterError(
            f"the controller period {period} s must be a whole multiple of dt = {dt} s "
            f"(e.g. dt = {period} or {period / 2:g})"
        )
    k = round(duration / period)
    if k < 1 or abs(k * period - duration) > 1e-9 * duration:
        raise ParameterError(
            f"duration {duration} s must be a whole multiple of the controller period {period} s"
        )
    return k, hold


@dataclass
class LoopOutput:
    """What :func:`run_loop` produced (time-major records per robot, SI units)."""

    t: Array
    q: Array | None
    v: Array | None
    tau: Array | None
    u: Array | None
    kept: NDArray[np.intp]
    metrics: MetricAccumulator
    diverged: NDArray[np.bool_]
    stats: dict[str, Any] = field(default_factory=dict)


Accel = Callable[[Array, Array], Array]
_min = np.minimum.reduce


def _scheme_step(
    scheme: str, f: Accel, q: Array, v: Array, a0: Array, h: Array | float
) -> tuple[Array, Array]:
    """One step of length ``h`` (a float or ``(R, 1)``) of q̈ = f(q, q̇) from (q, q̇), f(q, q̇) = a0."""
    if scheme == "const-accel":  # q + q̇ h + q̈ h²/2 = q + (q̇ + q̇1) h/2
        v1 = v + a0 * h
        return q + (0.5 * h) * (v + v1), v1
    if scheme == "midpoint":
        half = 0.5 * h
        vm = v + half * a0
        return q + h * vm, v + h * f(q + half * v, vm)
    if scheme == "euler":
        v1 = v + a0 * h
        return q + v1 * h, v1
    half = 0.5 * h
    v2 = v + half * a0
    k2 = f(q + half * v, v2)
    v3 = v + half * k2
    k3 = f(q + half * v2, v3)
    v4 = v + h * k3
    k4 = f(q + h * v3, v4)
    sixth = h / 6.0
    return q + sixth * (v + 2.0 * (v2 + v3) + v4), v + sixth * (a0 + 2.0 * (k2 + k3) + k4)


class _State:
    """Positions, velocities and friction modes of B robots, advanced in place.

    ``stuck`` joints are at rest (q̇_j = 0): held by dry friction, or by an end stop
    (``at_stop`` = +1 at the upper, -1 at the lower position limit).
    """

    def __init__(self, plant: Plant, q: Array, v: Array, integrator: Integrator, end_stops: bool) -> None:
        self.plant = plant
        self.q, self.v = q, v
        self.stuck, self.direction = plant.friction_modes(v)
        self.dry = plant.dry
        # joints without dry friction (direction 0) have no velocity event: their gap s q̇ + 1 > 0
        self._no_dry = None if self.dry.all() else np.where(self.dry, 0.0, 1.0)
        self.at_stop = np.zeros_like(q)
        self.lower, self.upper = plant.position_lower, plant.position_upper
        self.stops = bool(end_stops and (np.isfinite(self.lower).any() or np.isfinite(self.upper).any()))
        self.tau = np.zeros_like(q)
        self.scheme = integrator
        self.events = 0
        self.stop_contacts = np.zeros(q.shape[1], dtype=np.intp)
        # event gaps of the smooth path: s q̇, then (end stops) the distances to the upper and
        # lower limits, each block contiguous (an out= of strided rows ran 6x slower at B = 1000)
        self._check = np.empty((3 if self.stops else 1, *q.shape))
        self._gap_v, *limit_gaps = self._check
        self._gap_hi, self._gap_lo = limit_gaps if self.stops else (self._gap_v, self._gap_v)
        self.forced = 0
        # one robot: the smooth path's event test in Python floats (numpy's per-call cost
        # dominates at a few joints); the same comparisons as the array test
        self._single = q.shape[0] == 1
        self._bounds = (
            list(zip(self.lower[0].tolist(), self.upper[0].tolist(), strict=True)) if self.stops else None
        )
        self.modes_changed()

    def modes_changed(self) -> None:
        """Refresh what the smooth path caches after a friction mode changed."""
        self.any_stuck = bool(self.stuck.any())
        self._dry = self.plant.coulomb * self.direction  # F_c s, as Plant.dry_adjusted computes it
        self.tau_dry = self.tau - self._dry
        self._free = self.plant.free_acceleration(self.tau_dry)  # tau_changed updates tau_dry in place
        # one robot: the slipping joints with dry friction and their directions (for _clear)
        self._directions = (
            [(j, d) for j, d in enumerate(self.direction[0].tolist()) if d != 0.0] if self._single else None
        )

    def tau_changed(self) -> None:
        """Refresh τ - F_c s after the held efforts changed (the same bits as ``dry_adjusted``)."""
        np.subtract(self.tau, self._dry, out=self.tau_dry)

    def _clear(self, q1: list[float], v1: list[float]) -> bool:
        """One robot: True if no slipping joint's velocity reaches 0 and no joint its limit (gaps > 0)."""
        for j, d in cast(list[tuple[int, float]], self._directions):
            if not d * v1[j] > 0.0:  # written so that NaN is not clear
                return False
        if self._bounds is not None:
            for (lo, hi), q in zip(self._bounds, q1, strict=True):
                if not (hi - q > 0.0 and q - lo > 0.0):
                    return False
        return True

    def _modes(self, rows: Rows | None, tau_dry: Array, st: NDArray[np.bool_] | None) -> Accel:
        acceleration = self.plant.acceleration
        return lambda q, v: acceleration(q, v, tau_dry, st, rows)[0]

    def _gaps(self, q: Array, v: Array, d: Array, st: NDArray[np.bool_], rows: Rows | None) -> Array:
        """Return the distances to the next event per joint, ``(R, 2n)``.

        First s_j q̇_j of slipping joints, then the distance to the nearer position limit of
        moving joints (end stops); ∞ where there is none.
        """
        gv = np.where(d != 0.0, d * v, np.inf)
        if not self.stops:
            return gv
        lo, hi = (self.lower, self.upper) if rows is None else (self.lower[rows], self.upper[rows])
        gs = np.where(st, np.inf, np.minimum(hi - q, q - lo))
        return np.concatenate((gv, gs), axis=1)

    def substep(self, h: float) -> None:
        """Advance every robot by ``h`` seconds under the held efforts ``self.tau``."""
        q, v, d = self.q, self.v, self.direction
        if not self.any_stuck:  # every joint slipping: the smooth path, no mode bookkeeping
            f = self._free
            q1, v1 = _scheme_step(self.scheme, f, q, v, f(q, v), h)
            if self._directions is not None and self._clear(q1.tolist()[0], v1.tolist()[0]):
                self.q, self.v = q1, v1
                return
            np.multiply(d, v1, out=self._gap_v)
            if self._no_dry is not None:
                self._gap_v += self._no_dry
            if self.stops:
                np.subtract(self.upper, q1, out=self._gap_hi)
                np.subtract(q1, self.lower, out=self._gap_lo)
            if _min(self._check, axis=None) > 0.0:  # no velocity reaches 0, no joint its limit
                self.q, self.v = q1, v1  # the trial arrays become the state (no copy)
                return
            st = self.stuck
        else:
            st = self.stuck
            a0, tau_dry = self.plant.settle(q, v, self.tau, d, st, self.at_stop)
            q1, v1 = _scheme_step(self.scheme, self._modes(None, tau_dry, st), q, v, a0, h)
        hit = (self._gaps(q1, v1, d, st, None) <= 0.0).any(axis=1)
        free_rows = ~hit
        q[free_rows], v[free_rows] = q1[free_rows], v1[free_rows]
        if hit.any():
            self._events(np.flatnonzero(hit), h)
        self.modes_changed()

    def _events(self, rows: Rows, h: float) -> None:
        """Integrate ``rows`` over ``h`` through their events.

        The events: joint velocities reaching zero (dry friction decides: stick or slip on)
        and joints reaching a position limit (an inelastic end stop: q̇_j = 0, held while
        pushed into the stop).
        """
        plant = self.plant
        n = self.q.shape[1]
        rem = np.full(rows.size, h)
        for _ in range(MAX_EVENTS):
            q, v, d, st, tau, at = (
                self.q[rows],
                self.v[rows],
                self.direction[rows],
                self.stuck[rows],
                self.tau[rows],
                self.at_stop[rows],
            )
            a0, tau_dry = plant.settle(q, v, tau, d, st, at, rows)
            at[~st] = 0.0  # released from a stop
            q1, v1 = _scheme_step(self.scheme, self._modes(rows, tau_dry, st), q, v, a0, rem[:, None])
            g0, g1 = self._gaps(q, v, d, st, rows), self._gaps(q1, v1, d, st, rows)
            crossing = (g0 > 0.0) & (g1 <= 0.0)
            wrong_way = (g0 == 0.0) & (g1 < 0.0)  # pushed back at once after breaking free
            wrong_way[:, n:] = False
            done = ~(crossing.any(axis=1) | wrong_way.any(axis=1))
            self.q[rows[done]], self.v[rows[done]] = q1[done], v1[done]
            stop = wrong_way[:, :n] & ~done[:, None]
            if stop.any():  # stop them where they are and let the friction law decide again
                d[stop], st[stop], v[stop] = 0.0, True, 0.0
            cut = ~done & ~stop.any(axis=1)
            if cut.any():
                dc, sc, rc = d[cut], st[cut], rows[cut]

                def gaps(
                    qq: Array, vv: Array, dc: Array = dc, sc: NDArray[np.bool_] = sc, rc: Rows = rc
                ) -> Array:
                    return self._gaps(qq, vv, dc, sc, rc)

                theta, qc, vc = self._locate(
                    q[cut], v[cut], self._modes(rc, tau_dry[cut], sc), a0[cut], rem[cut], gaps, crossing[cut]
                )
                gc = self._gaps(qc, vc, d[cut], st[cut], rows[cut])
                scale = 1e-12 * (
                    1.0
                    + np.abs(v[cut]).max(axis=1, keepdims=True)
                    + np.abs(q[cut]).max(axis=1, keepdims=True)
                )
                reached = crossing[cut] & (gc <= scale)
                halted = reached[:, :n].copy()
                dc, sc, ac = d[cut], st[cut], at[cut]
                if self.stops:
                    blocked = reached[:, n:]
                    lo, hi = self.lower[rows[cut]], self.upper[rows[cut]]
                    upper = blocked & (np.abs(hi - qc) <= np.abs(qc - lo))
                    qc = np.where(blocked, np.where(upper, hi, lo), qc)
                    ac[blocked] = np.where(upper, 1.0, -1.0)[blocked]
                    self.stop_contacts += blocked.sum(axis=0)
                    halted |= blocked
                vc[halted] = 0.0
                dc[halted], sc[halted] = 0.0, True
                q[cut], v[cut], d[cut], st[cut], at[cut] = qc, vc, dc, sc, ac
                rem[cut] *= 1.0 - theta
                self.events += int(cut.sum())
            keep = ~done
            self.q[rows[keep]], self.v[rows[keep]] = q[keep], v[keep]
            self.direction[rows], self.stuck[rows], self.at_stop[rows] = d, st, at
            left = keep & (rem > 1e-12 * h)
            rows, rem = rows[left], rem[left]
            if rows.size == 0:
                return
        # Zeno guard: stop the joints still crossing and finish the substep with them stuck
        self.forced += int(rows.size)
        q, v, d, st, tau = self.q[rows], self.v[rows], self.direction[rows], self.stuck[rows], self.tau[rows]
        st |= (d * v <= 0.0) & self.dry[rows]
        d[st], v[st] = 0.0, 0.0
        f = self._modes(rows, plant.dry_adjusted(tau, d, rows), st)
        self.q[rows], self.v[rows] = _scheme_step(self.scheme, f, q, v, f(q, v), rem[:, None])
        self.direction[rows], self.stuck[rows] = d, st

    def _locate(
        self,
        q: Array,
        v: Array,
        f: Accel,
        a0: Array,
        rem: Array,
        gaps: Callable[[Array, Array], Array],
        crossing: NDArray[np.bool_],
    ) -> tuple[Array, Array, Array]:
        """Earliest θ in (0, 1] at which a crossing event's gap reaches 0, per row.

        The Illinois variant of regula falsi on G(θ) = min over the crossing events of their
        gap (:meth:`_gaps`) after a step of θ h (G(0) > 0 ≥ G(1)), evaluated with the
        integrator itself; exact after one iteration for Euler's velocities, a few otherwise.
        Returns θ and the state there (G ≤ 1e-13 (1 + |q̇|), at or just past the event).
        """
        R = q.shape[0]

        def g(theta: Array) -> tuple[Array, Array, Array]:
            qt, vt = _scheme_step(self.scheme, f, q, v, a0, (theta * rem)[:, None])
            return np.where(crossing, gaps(qt, vt), np.inf).min(axis=1), qt, vt

        lo, hi = np.zeros(R), np.ones(R)
        glo = np.where(crossing, gaps(q, v), np.inf).min(axis=1)
        ghi, qh, vh = g(hi)
        true_hi = ghi.copy()
        tol = 1e-13 * (1.0 + np.abs(v).max(axis=1))
        side = np.zeros(R)
        for _ in range(60):
            active = (true_hi < -tol) & (hi - lo > 1e-15)
            if not active.any():
                break
            theta = np.where(active, np.clip(hi - ghi * (hi - lo) / (ghi - glo), lo, hi), hi)
            gt, qt, vt = g(theta)
            below = active & (gt <= tol)
            above = active & ~below
            # keep G(lo) > 0 >= G(hi); halve the value of an end kept twice in a row (Illinois)
            qh[below], vh[below] = qt[below], vt[below]
            ghi = np.where(below, gt, np.where(above & (side > 0), 0.5 * ghi, ghi))
            glo = np.where(above, gt, np.where(below & (side < 0), 0.5 * glo, glo))
            true_hi = np.where(below, gt, true_hi)
            hi, lo = np.where(below, theta, hi), np.where(above, theta, lo)
            side = np.where(below, -1.0, np.where(above, 1.0, side))
        return hi, qh, vh


def run_loop(
    plant: Plant,
    controller: Controller,
    trajectory: Trajectory,
    duration: float,
    dt: float,
    *,
    q0: Array,
    v0: Array,
    noise: tuple[Array, Array] | None,
    seed: int,
    integrator: Integrator,
    stride: int,
    on_divergence: Literal["raise", "mark"],
    steady_from: float,
    end_stops: bool = True,
) -> LoopOutput:
    """Run B closed loops in lockstep (see the module docstring).

    Parameters
    ----------
    plant : Plant
        The B simulated robots.
    controller : Controller
        Called once per control period with ``(B, n)`` arrays (``(n,)`` when B = 1); the
        desired motion as ``(n,)`` rows, or from :data:`~scara_pin.core.arrays.TILE_MIN` robots
        as read-only ``(B, n)`` rows (equal rows).
    trajectory : Trajectory
        Desired motion, evaluated at the control samples.
    duration, dt : float
        Simulated time and integration substep in [s].
    q0, v0 : ndarray, shape (B, n)
        Initial state [rad, m; rad/s, m/s].
    noise : (ndarray, ndarray) or None
        Standard deviations of the position and velocity sensor noise, shape (n,) each.
    seed : int
        Robot i draws its noise from ``SeedSequence(seed, spawn_key=(i,))``: its stream does not
        depend on the batch it runs in.
    integrator : {"euler", "rk4"}
        Substep scheme.
    stride : int
        Record every ``stride``-th control sample (0: metrics only).
    on_divergence : {"raise", "mark"}
        Raise :class:`SimulationDivergedError`, or freeze the diverged robot and flag it.
    steady_from : float
        Start of the steady metrics window in [s].
    end_stops : bool
        Stop joints inelastically at their position limits (see :class:`_State`).
    """
    if integrator not in INTEGRATORS:
        raise ParameterError(f"integrator must be one of {', '.join(INTEGRATORS)}, got {integrator!r}")
    K, hold = control_samples(duration, dt, controller.period)
    B, n = q0.shape
    T = controller.period
    t = np.arange(K + 1, dtype=np.float64) * T
    q_d, v_d, a_d = desired_motion(trajectory, t, n)
    if end_stops:
        outside = (q0 < plant.position_lower) | (q0 > plant.position_upper)
        if outside.any():
            i, j = (int(x) for x in np.argwhere(outside)[0])
            raise ParameterError(
                f"the initial position of joint {j + 1} (robot {i}), {q0[i, j]:.6g}, is outside its limits "
                f"[{plant.position_lower[i, j]:.6g}, {plant.position_upper[i, j]:.6g}]: start inside the "
                "stroke, or pass end_stops=False"
            )
    state = _State(plant, q0.copy(), v0.copy(), integrator, end_stops)
    limit = plant.effort_limit
    neg_limit = -limit
    vmax = RUNAWAY_SPEED_FACTOR * plant.velocity_limit
    trip2 = float(vmax.min()) ** 2
    alive = np.ones(B, dtype=bool)
    any_dead = False
    frozen = q0.copy()  # where diverged robots are held (their last finite state)
    squares = np.empty_like(q0)

    kept = np.arange(0, K + 1, stride) if stride else np.arange(0)
    check_limit(
        "record_values",
        4 * B * kept.size * n,
        f"recording q, q̇, τ, u of {B} robots × {kept.size} samples × {n} joints "
        "(record='metrics' keeps none, record='decimated' fewer)",
    )
    rec = {k: np.empty((B, kept.size, n)) for k in ("q", "v", "tau", "u")} if stride else {}
    L = min(K + 1, max(_BLOCK_MIN, min(_BLOCK_MAX, _BLOCK_VALUES // (B * n))))
    buf_q, buf_v, buf_tau, err_q, err_v = (np.empty((L, B, n)) for _ in range(5))  # reused, never reallocated
    buf_u = np.empty((L, B, n)) if stride else None
    acc = MetricAccumulator(B, n, steady_from)

    rngs = (
        [np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,))) for i in range(B)]
        if noise
        else []
    )
    noise_buf = np.empty((0, 2, B, n))

    single = B == 1
    compute = controller.compute
    controller.reset(None if single else B)
    qd_rows, vd_rows, ad_rows = list(q_d), list(v_d), list(a_d)
    # a large batch gets sample k's desired motion as (B, n) rows: numpy runs an (n,) operand
    # broadcast over (B, n) as B inner loops of n values, and the errors of the metrics are then
    # taken at once, in full-size operations (see scara_pin.core.arrays.tile_rows)
    tiled = B >= TILE_MIN
    tau = state.tau
    for k in range(K + 1):
        q, v = state.q, state.v  # substeps replace these arrays
        if tiled:
            qd_k, vd_k, ad_k = tile_rows(qd_rows[k], B), tile_rows(vd_rows[k], B), tile_rows(ad_rows[k], B)
        else:
            qd_k, vd_k, ad_k = qd_rows[k], vd_rows[k], ad_rows[k]
        if noise is not None:
            j = k % _NOISE_BLOCK
            if j == 0:
                m = min(_NOISE_BLOCK, K + 1 - k)
                # (m, 2, B, n): each sample's position and velocity noise contiguous (B, n) blocks
                noise_buf = np.stack([r.standard_normal((m, 2, n)) for r in rngs], axis=2)
                noise_buf *= np.stack(noise)[:, None]
            qm, vm = q + noise_buf[j, 0], v + noise_buf[j, 1]
            tau_cmd, u = compute(qm[0] if single else qm, vm[0] if single else vm, qd_k, vd_k, ad_k)
        elif single:
            tau_cmd, u = compute(q[0], v[0], qd_k, vd_k, ad_k)
        else:
            tau_cmd, u = compute(q, v, qd_k, vd_k, ad_k)
        np.maximum(tau_cmd, neg_limit, out=tau)  # saturation, in place
        np.minimum(tau, limit, out=tau)
        if any_dead:
            tau[~alive] = 0.0
        state.tau_changed()
        s = k % L
        if tiled:
            np.subtract(qd_k, q, out=err_q[s])
            np.subtract(vd_k, v, out=err_v[s])
        if stride or not tiled:
            buf_q[s], buf_v[s] = q, v
        buf_tau[s] = tau
        if buf_u is not None:
            buf_u[s] = u
        if s == L - 1 or k == K:
            k0 = k - s
            if not tiled:  # few robots: the errors of the block at once
                np.subtract(q_d[k0 : k + 1, None], buf_q[: s + 1], out=err_q[: s + 1])
                np.subtract(v_d[k0 : k + 1, None], buf_v[: s + 1], out=err_v[: s + 1])
            acc.update(t[k0 : k + 1], err_q[: s + 1], err_v[: s + 1], buf_tau[: s + 1])
            if stride:
                sel = np.arange(k0 + (-k0) % stride, k + 1, stride)
                if sel.size:
                    j0 = sel[0] // stride
                    for name, buf in (("q", buf_q), ("v", buf_v), ("tau", buf_tau), ("u", buf_u)):
                        assert buf is not None
                        rec[name][:, j0 : j0 + sel.size] = buf[sel - k0].transpose(1, 0, 2)
        if k == K:
            break
        for _ in range(hold):
            state.substep(dt)
        q, v = state.q, state.v
        if any_dead:
            q[~alive], v[~alive] = frozen[~alive], 0.0
        # one cheap NaN-safe test, the per-robot test only when it trips; np.vdot (BLAS) for one
        # robot only: OpenBLAS threads large dot products, and its spinning threads then slow
        # Pinocchio's (see scara_pin.fuzzy.tsk)
        speed2 = np.vdot(v, v) if single else np.add.reduce(np.multiply(v, v, out=squares), axis=None)
        if not speed2 < trip2:
            bad = alive & ~(np.all(np.abs(v) < vmax, axis=1) & np.all(np.isfinite(q), axis=1))
            if bad.any():
                i = int(np.argmax(bad))
                if on_divergence == "raise":
                    who = "the robot" if single else f"robot {i} of the batch"
                    cause = (
                        ""
                        if np.isfinite(tau[i]).all()
                        else f"; the controller commanded the non-finite effort {tau[i].tolist()} (inputs, "
                        "e.g. sensor noise, far outside the arm's range?)"
                    )
                    raise SimulationDivergedError(
                        f"{who} diverged at t = {t[k + 1]:.4g} s: q = {q[i].tolist()}, q̇ = {v[i].tolist()} "
                        f"(speed limit × {RUNAWAY_SPEED_FACTOR:g} = {vmax[i].tolist()}){cause}; check that "
                        "the load is within the effort limits and the controller's model, or lower the gains"
                        + ("" if single else "; pass on_divergence='mark' to keep the others")
                    )
                alive &= ~bad
                any_dead = True
                frozen[bad] = np.nan_to_num(q[bad], posinf=0.0, neginf=0.0)
                q[bad], v[bad] = frozen[bad], 0.0
                state.direction[bad], state.stuck[bad] = 0.0, True
    return LoopOutput(
        t=t[kept],
        q=rec.get("q"),
        v=rec.get("v"),
        tau=rec.get("tau"),
        u=rec.get("u"),
        kept=kept,
        metrics=acc,
        diverged=~alive,
        stats={
            "friction_events": state.events,
            "zeno_guards": state.forced,
            "end_stops": end_stops,
            "end_stop_contacts": state.stop_contacts.tolist(),
        },
    )
