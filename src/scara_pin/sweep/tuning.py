"""Automatic tuning of the nine gains G1-G9 of the thesis loop.

The thesis prints no values of G1-G9 and does not say how they were chosen (the hand-set gains
of this package, :meth:`~scara_pin.control.controllers.FuzzyGains.from_bandwidth`, are an assumption); its
ch. 5 recommends "the tuning of fuzzy controller using adaptive techniques to improve the
performance".
:func:`tune_gains` tunes them with a global optimiser.

Search space
    Per joint j the bandwidth ω_j [rad/s], damping ratio ζ_j [-] and error range e_j [rad,
    rad, m] of :meth:`FuzzyGains.from_bandwidth`, which maps them one-to-one onto the joint's
    (G_e, G_de, G_out) = (G1, G2, G7), (G3, G4, G8), (G5, G6, G9) for the fixed thesis FIS:
    nine dimensions, like G1-G9, but with physical bounds (:class:`GainBounds`), searched in
    log space. The hand-set gains (ω = 25 rad/s, ζ = 1, e = (0.04, 0.04, 0.01)) start the search.

Cost (:class:`TrackingCost`)
    Per rollout on plant p, with r_j = max|τ_j| / τmax_j the peak applied effort over the
    plant's effort limit (τ is saturated at τmax, so r_j = 1 means the limit was hit)::

        J_p = Σ_j (rms e_j + w_s · max_{t ≥ t_s} |e_j|) / s_j            tracking
            + w_τ Σ_j r_j + w_l Σ_j max(0, r_j - h)² + w_sat · #{j : r_j ≥ 1}    effort

    rms e_j = √((1/T) ∫ e_j² dt) is the integral-square-error criterion and t_s = 1 s
    (:data:`~scara_pin.sim.metrics.STEADY_FROM`); a diverged rollout costs ``divergence_cost``.
    Over several plant variants J = max_p J_p (robust; or the mean). All terms come from
    :class:`~scara_pin.sim.batch.BatchMetrics`, accumulated online at every step (memory flat).

Optimiser
    SciPy's ``differential_evolution(vectorized=True, updating="deferred", polish=False)``,
    seeded: each generation (``popsize`` × 9 candidates × the plant variants) is evaluated as one
    batched rollout, or in chunks on an executor (same as :func:`scara_pin.sweep.runner.run_sweep`).
    ``budget`` bounds the rollouts the optimiser spends (plus 2 per variant for before/after).

Any arm
    With ``nominal`` a generic :class:`~scara_pin.model.arm.Arm` of n joints (and plants arms of
    its joints, e.g. :func:`scara_pin.model.arms.arm_variant`), the search space is ω, ζ, e per
    joint (3n dimensions, started at ω = 25 rad/s, ζ = 1, e =
    :data:`~scara_pin.control.controllers.ARM_ERROR_RANGE`, e bounded to [0.1, 10] × that), the
    cost the same sums over n joints with s_j = 1e-3 rad or m per joint (an assumption, as for
    the thesis arm), the motion one of :func:`scara_pin.sim.trajectory.arm_motion` (default
    the joint sinusoid of ``scara-pin track --robot``), and a generation popsize × 3n candidates.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..control.controllers import ARM_ERROR_RANGE, Controller, FuzzyGains
from ..core.arrays import is_finite_number
from ..core.exceptions import MissingDependencyError, ParameterError, ScaraPinError
from ..core.limits import check_limit
from ..model.arm import Arm
from ..sim.metrics import STEADY_FROM, BatchMetrics, TrackingMetrics
from ..sim.stepping import control_samples
from ..sim.trajectory import Trajectory, arm_motion
from ..sim.trajectory import scenario as make_scenario
from ..thesis.parameters import ScaraParameters
from .rollout import check_executor, check_plants, check_threads, rollouts, stack_gains
from .variables import BANDWIDTH_DEFAULTS

__all__ = ["GainBounds", "GainEvaluation", "TrackingCost", "TuningResult", "evaluate_gains", "tune_gains"]

Array = NDArray[np.float64]
Plants = Sequence[ScaraParameters] | Sequence[Arm]


@dataclass(frozen=True)
class TrackingCost:
    """The documented tuning cost (module docstring), per rollout; lower is better.

    Attributes
    ----------
    error_scale : tuple of float
        s_j, the error that costs 1, per joint in [rad, rad, m] (thesis arm) or [rad or m]
        (one per joint of a generic arm; :func:`tune_gains` defaults it to 1e-3 per joint).
    steady_weight : float
        w_s on the steady max error (t ≥ ``steady_from``); the term is left out of the cost of
        runs that end before ``steady_from`` (an empty window has no steady error).
    torque_weight : float
        w_τ on the peak effort ratios r_j.
    headroom : float
        h: effort ratios above it pay ``limit_weight`` (r_j - h)².
    limit_weight : float
        w_l.
    saturation_cost : float
        w_sat, per joint that reached its effort limit.
    divergence_cost : float
        Cost of a rollout that diverged.
    aggregate : {"max", "mean"}
        How the costs of several plant variants combine.
    """

    error_scale: tuple[float, ...] = (1e-3, 1e-3, 1e-3)
    steady_weight: float = 1.0
    torque_weight: float = 0.1
    headroom: float = 0.9
    limit_weight: float = 1000.0
    saturation_cost: float = 100.0
    divergence_cost: float = 1e6
    aggregate: Literal["max", "mean"] = "max"

    def __post_init__(self) -> None:
        if self.aggregate not in ("max", "mean"):
            raise ParameterError(f"TrackingCost.aggregate must be 'max' or 'mean', got {self.aggregate!r}")
        scale = np.asarray(self.error_scale, dtype=object)
        if scale.ndim != 1 or scale.size == 0 or not all(is_finite_number(x) and x > 0 for x in scale):
            raise ParameterError(
                f"TrackingCost.error_scale must be numbers > 0, one per joint, got {self.error_scale!r}"
            )
        for name in (
            "steady_weight",
            "torque_weight",
            "headroom",
            "limit_weight",
            "saturation_cost",
            "divergence_cost",
        ):
            value = getattr(self, name)
            if not (is_finite_number(value) and value >= 0):
                raise ParameterError(f"TrackingCost.{name} must be a finite number >= 0, got {value!r}")

    def __call__(self, metrics: BatchMetrics, effort_limit: ArrayLike) -> Array:
        """Return J_p of each rollout, ``(B,)``, from its metrics and effort limits ``(B, 3)``."""
        s = np.asarray(self.error_scale)
        r = metrics.max_abs_torque / np.asarray(effort_limit, dtype=np.float64)
        # a run shorter than steady_from has no steady window: the term is dropped, not read as 0 error
        steady = np.where(metrics.steady_samples[:, None] > 0, metrics.steady_max_abs_position_error, 0.0)
        track = (metrics.rms_position_error + self.steady_weight * steady) / s
        effort = self.torque_weight * r + self.limit_weight * np.maximum(0.0, r - self.headroom) ** 2
        J: Array = track.sum(axis=1) + effort.sum(axis=1) + self.saturation_cost * (r >= 1.0).sum(axis=1)
        return np.where(metrics.diverged, self.divergence_cost, J)

    def combine(self, J: Array) -> Array:
        """Combine per-variant costs ``(S, V)`` into one cost per candidate ``(S,)``."""
        out: Array = J.max(axis=1) if self.aggregate == "max" else J.mean(axis=1)
        return out


def _pairs(x: ArrayLike, name: str, joints: int) -> Array:
    try:
        a = np.array(np.broadcast_to(np.asarray(x, dtype=np.float64), (joints, 2)))
    except ValueError as e:
        raise ParameterError(
            f"GainBounds.{name} needs a (lo, hi) pair or {joints} pairs (one per joint), "
            f"got {np.asarray(x).tolist()}"
        ) from e
    if not (np.all(np.isfinite(a)) and np.all(a[:, 0] > 0) and np.all(a[:, 0] < a[:, 1])):
        raise ParameterError(
            f"GainBounds.{name} needs 0 < lo < hi (a pair, or one per joint), got {a.tolist()}"
        )
    return a


@dataclass(frozen=True)
class GainBounds:
    """Search box of the tuner: a (lo, hi) pair for all joints, or one pair per joint.

    Attributes
    ----------
    omega : pair(s) of float
        Bandwidth ω in [rad/s].
    zeta : pair(s) of float
        Damping ratio ζ.
    error_range : pair(s) of float
        Error that saturates the TSK universe, in [rad, rad, m] (the default: the thesis arm's;
        :func:`tune_gains` of a generic arm defaults to [0.1, 10] × its hand-set 0.04 per joint).
    """

    omega: ArrayLike = (5.0, 200.0)
    zeta: ArrayLike = (0.5, 2.0)
    error_range: ArrayLike = ((0.004, 0.4), (0.004, 0.4), (0.001, 0.1))

    def log_box(self, joints: int = 3) -> Array:
        """Return the ``(3n, 2)`` box in log space: ω1-n, ζ1-n, e1-n (n = ``joints``)."""
        box: Array = np.log(
            np.concatenate([_pairs(getattr(self, k), k, joints) for k in ("omega", "zeta", "error_range")])
        )
        return box


def _gains_of(x: Array, arm: bool = False) -> FuzzyGains:
    """Gains of one search point x (3n,): log ω, log ζ, log e per joint (``arm``: a generic arm)."""
    n = x.size // 3
    w, z, e = np.exp(x[0:n]), np.exp(x[n : 2 * n]), np.exp(x[2 * n : 3 * n])
    if arm:
        return FuzzyGains.from_bandwidth(omega=w, zeta=z, error_range=e, joints=n)
    return FuzzyGains.from_bandwidth(omega=w, zeta=z, error_range=e)


@dataclass(frozen=True)
class _Setup:
    """The arm a tuning runs on: its plant variants, motion, joints and cost."""

    variants: tuple[Any, ...]
    trajectory: Trajectory
    joints: int
    cost: TrackingCost
    arm: bool

    def hand_set(self) -> FuzzyGains:
        """Return the hand-set gains: the controller's default (the thesis arm's, or for n joints)."""
        return FuzzyGains.from_bandwidth(joints=self.joints) if self.arm else FuzzyGains.from_bandwidth()


def _setup(
    scenario: str | Trajectory | None,
    plants: Plants | None,
    nominal: ScaraParameters | Arm | None,
    duration: float,
    cost: TrackingCost | None,
) -> _Setup:
    """Resolve the plants, motion and cost of the thesis arm or of a generic ``nominal`` arm."""
    if cost is not None and not isinstance(cost, TrackingCost):
        raise ParameterError(
            f"cost must be a TrackingCost (e.g. TrackingCost(torque_weight=0.2)) or None for the "
            f"documented default, got {type(cost).__name__}"
        )
    variants: tuple[Any, ...]
    if isinstance(nominal, Arm):
        n, arm, label = nominal.nv, True, "the arm"
        variants = (nominal,) if plants is None else check_plants(plants, nominal)
        if isinstance(scenario, Trajectory):
            traj = scenario
        else:
            traj = arm_motion(nominal, scenario or "sinusoid", duration=duration)
    else:
        n, arm, label = 3, False, "the thesis arm"
        variants = (ScaraParameters(),) if plants is None else check_plants(plants, nominal)
        traj = make_scenario(scenario or "thesis") if not isinstance(scenario, Trajectory) else scenario
    cost = cost or TrackingCost(error_scale=(1e-3,) * n)
    if len(cost.error_scale) != n:
        raise ParameterError(
            f"TrackingCost.error_scale has {len(cost.error_scale)} values; {label} has {n} joints"
        )
    return _Setup(variants, traj, n, cost, arm=arm)


@dataclass(frozen=True)
class GainEvaluation:
    """Gains evaluated on each plant variant (the tuning scenario and horizon).

    Attributes
    ----------
    cost : float
        Combined cost J.
    costs : ndarray, shape (V,)
        J_p per plant variant.
    metrics : tuple of TrackingMetrics
        Per-joint metrics per variant (:func:`~scara_pin.sim.metrics.tracking_metrics`).
    saturated : ndarray of bool, shape (V,)
        Whether some joint reached its effort limit on that variant.
    """

    cost: float
    costs: Array
    metrics: tuple[TrackingMetrics, ...]
    saturated: NDArray[np.bool_]

    @property
    def steady_max_abs_position_error(self) -> float:
        """Largest error for t ≥ 1 s over joints and variants, in [rad] or [m]."""
        return max(m.steady_max_abs_position_error for m in self.metrics)

    @property
    def within_limits(self) -> bool:
        """True if no joint reached its effort limit on any variant (τ never saturated)."""
        return not bool(self.saturated.any())


def evaluate_gains(
    gains: FuzzyGains,
    scenario: str | Trajectory | None = None,
    *,
    plants: Plants | None = None,
    nominal: ScaraParameters | Arm | None = None,
    duration: float = 10.0,
    dt: float = 1e-3,
    cost: TrackingCost | None = None,
) -> GainEvaluation:
    """Run ``gains`` ``(n,)`` on every plant variant and return costs and metrics.

    ``plants`` defaults to the nominal plant, ``nominal`` (the controller's model) to the
    thesis arm; with a generic arm as ``nominal`` see the module docstring (scenario default
    ``"sinusoid"``, else ``"thesis"``).

    Raises
    ------
    ParameterError
        If ``gains`` is not a :class:`FuzzyGains`, ``cost`` not a :class:`TrackingCost`, or
        ``plants`` is empty or not of the nominal arm.
    """
    if not isinstance(gains, FuzzyGains):
        raise ParameterError(
            f"gains must be a FuzzyGains (e.g. FuzzyGains.from_bandwidth()), got {type(gains).__name__}"
        )
    setup = _setup(scenario, plants, nominal, duration, cost)
    cost, traj, variants = setup.cost, setup.trajectory, list(setup.variants)
    batch = rollouts(
        variants, stack_gains([gains] * len(variants)), traj, duration, dt, nominal=nominal, record="metrics"
    )
    limits = np.array([p.effort_limit for p in variants])
    J = cost(batch.metrics, limits)
    controller = batch.metadata[0]["controller"]["kind"]
    return GainEvaluation(
        cost=float(cost.combine(J[None, :])[0]),
        costs=J,
        metrics=tuple(
            TrackingMetrics.from_batch(
                batch.metrics,
                i,
                joint_names=batch.joint_names,
                effort_limit=limits[i],
                scenario=traj.name,
                controller=controller,
                steady_from=STEADY_FROM,
            )
            for i in range(len(variants))
        ),
        saturated=np.any(batch.metrics.max_abs_torque >= limits, axis=1),
    )


@dataclass(frozen=True)
class _Rollouts:
    """A picklable block of rollouts for an executor (candidates × variants, flattened)."""

    plants: tuple[Any, ...]
    gains: FuzzyGains
    trajectory: Trajectory
    duration: float
    dt: float
    nominal: ScaraParameters | Arm | None
    threads: int | None


def _run(task: _Rollouts) -> BatchMetrics:
    return rollouts(
        task.plants,
        task.gains,
        task.trajectory,
        task.duration,
        task.dt,
        nominal=task.nominal,
        threads=task.threads,
    ).metrics


@dataclass(frozen=True)
class TuningResult:
    """Outcome of :func:`tune_gains`.

    Attributes
    ----------
    gains : FuzzyGains
        The tuned G1-G9, ``(3,)`` each (a generic arm's gains, ``(n,)`` each).
    omega, zeta, error_range : ndarray, shape (n,)
        The tuned point of the search space, in [rad/s], [-], [rad, rad, m] (a generic arm:
        [rad or m] per joint).
    before, after : GainEvaluation
        The hand-set gains and the tuned gains on the tuning scenario, horizon and plants.
    history : ndarray
        Best cost so far after each generation (entry 0: the initial population).
    rollouts : int
        Rollouts spent by the optimiser.
    message : str
        SciPy's termination message.
    """

    gains: FuzzyGains
    omega: Array
    zeta: Array
    error_range: Array
    before: GainEvaluation
    after: GainEvaluation
    history: Array
    rollouts: int
    message: str = ""


def tune_gains(
    scenario: str | Trajectory | None = None,
    *,
    cost: TrackingCost | None = None,
    bounds: GainBounds | None = None,
    seed: int = 0,
    plants: Plants | None = None,
    nominal: ScaraParameters | Arm | None = None,
    budget: int = 2000,
    duration: float = 10.0,
    dt: float = 1e-3,
    popsize: int = 5,
    executor: Executor | None = None,
    chunk_size: int = 128,
    threads: int | None = None,
) -> TuningResult:
    """Find G1-G9 of the thesis loop minimising ``cost`` over one or several plant variants.

    Parameters
    ----------
    scenario : str or Trajectory, optional
        Tuning scenario (``"thesis"`` (default), ``"circle"``, ``"p2p"`` or a trajectory; for a
        generic arm ``"sinusoid"`` (default), ``"p2p"`` or ``"circle"`` of
        :func:`~scara_pin.sim.trajectory.arm_motion`).
    cost : TrackingCost, optional
        The cost (defaults documented in the module docstring).
    bounds : GainBounds, optional
        The search box (default ω ∈ [5, 200] rad/s, ζ ∈ [0.5, 2], e ∈ [0.1, 10] × hand-set).
    seed : int
        Seed of the optimiser; the result is a function of the arguments only.
    plants : sequence of ScaraParameters, or of Arm, optional
        Plant variants (default: the nominal plant), e.g. ``[ScaraParameters().with_payload(1.0)]``,
        or arms of ``nominal``'s joints (``[arm_variant(arm, payload=1.0)]``).
    nominal : ScaraParameters or Arm, optional
        The controller's model of the arm (default: the nominal thesis arm); a generic
        :class:`~scara_pin.model.arm.Arm` tunes that arm (module docstring, "Any arm").
    budget : int
        Most rollouts the optimiser may spend; it runs ``budget // (popsize · 3n · V) - 1``
        generations (at least 1; n = 3 for the thesis arm).
    duration, dt : float
        Tuning horizon and step in [s].
    popsize : int
        SciPy's population multiplier: popsize · 3n candidates per generation.
    executor : concurrent.futures.Executor, optional
        Evaluate each population in chunks of ``chunk_size`` rollouts there (results equal
        the in-process ones).
    threads : int, optional
        Pinocchio threads per dynamics call (default 1 with an executor).

    Raises
    ------
    ParameterError
        If the budget buys less than two generations, for ``bounds`` that are not a
        :class:`GainBounds` or hold invalid pairs, a ``cost`` that is not a :class:`TrackingCost`,
        an invalid popsize, chunk_size, seed or threads, an ``executor`` that is not a
        :class:`concurrent.futures.Executor`, no plants or plants that are not of the nominal
        arm, or a ``duration`` that is not a positive whole number of 1 ms control periods
        (``dt`` dividing the period). All are checked before the optimiser runs.
    MissingDependencyError
        Without SciPy.
    """
    try:
        optimize = importlib.import_module("scipy.optimize")
    except ImportError as e:
        raise MissingDependencyError("tune_gains needs SciPy: pip install 'scara-pin[tune]'") from e
    control_samples(duration, dt, Controller.period)  # a bad horizon fails here, not inside SciPy
    executor, threads = check_executor(executor), check_threads(threads)
    if bounds is not None and not isinstance(bounds, GainBounds):
        raise ParameterError(
            "bounds must be a GainBounds, e.g. GainBounds(omega=(10.0, 100.0), zeta=(0.7, 1.5)), "
            f"or None for the default box; got {bounds!r}"
        )
    setup = _setup(scenario, plants, nominal, duration, cost)
    cost, traj, variants, n = setup.cost, setup.trajectory, setup.variants, setup.joints
    if bounds is None:
        arm_range = (0.1 * ARM_ERROR_RANGE, 10.0 * ARM_ERROR_RANGE)  # as the thesis arm's default
        bounds = GainBounds(error_range=arm_range) if setup.arm else GainBounds()
    for name, value in (("popsize", popsize), ("budget", budget), ("chunk_size", chunk_size)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ParameterError(f"{name} must be an integer >= 1, got {value!r}")
    check_limit("sweep_rows", budget, f"a tuning budget of {budget} rollouts")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        raise ParameterError(f"seed must be an integer in [0, 2**32), got {seed!r}")
    per_generation = popsize * 3 * n * len(variants)
    generations = budget // per_generation - 1
    if generations < 1:
        raise ParameterError(
            f"budget {budget} rollouts buys less than two generations of {popsize * 3 * n} candidates × "
            f"{len(variants)} plant(s) = {per_generation} rollouts each; give at least {2 * per_generation}"
        )
    box = bounds.log_box(n)
    limits = np.array([p.effort_limit for p in variants])
    per_chunk = threads if threads is not None else (None if executor is None else 1)
    history: list[float] = []
    spent = [0]

    def population_cost(x: Array) -> Array:  # x (3n, S): one column per candidate
        S, V = x.shape[1], len(variants)
        gains = [g for g in (_gains_of(x[:, s], setup.arm) for s in range(S)) for _ in range(V)]
        every = variants * S
        step = S * V if executor is None else chunk_size
        tasks = [
            _Rollouts(
                every[i : i + step], stack_gains(gains[i : i + step]), traj, duration, dt, nominal, per_chunk
            )
            for i in range(0, S * V, step)
        ]
        if executor is None:
            parts = [_run(t) for t in tasks]
        else:
            futures = [executor.submit(_run, t) for t in tasks]
            parts = [f.result() for f in futures]  # in submission order: independent of scheduling
        metrics = BatchMetrics(
            *(np.concatenate([getattr(m, f) for m in parts]) for f in BatchMetrics.__dataclass_fields__)
        )
        J = cost.combine(cost(metrics, np.tile(limits, (S, 1))).reshape(S, V))
        history.append(min(float(J.min()), history[-1] if history else np.inf))
        spent[0] += S * V
        return J

    hand = BANDWIDTH_DEFAULTS | ({"error_range": ARM_ERROR_RANGE} if setup.arm else {})
    defaults = [
        np.broadcast_to(np.asarray(hand[k], dtype=np.float64), (n,)) for k in ("omega", "zeta", "error_range")
    ]
    start = np.log(np.concatenate(defaults))  # the hand-set gains
    # bounds that exclude them start from the nearest point strictly inside (SciPy refuses a
    # start on the boundary after its rounding)
    inside = box + np.array([1e-9, -1e-9]) * (box[:, 1:] - box[:, :1])
    try:
        res = optimize.differential_evolution(
            population_cost,
            [tuple(b) for b in box],
            maxiter=generations,
            popsize=popsize,
            tol=0.0,
            seed=seed,
            polish=False,
            x0=np.clip(start, *inside.T),
            updating="deferred",
            vectorized=True,
        )
    except RuntimeError as e:  # SciPy wraps a ValueError of the cost function: give back ours
        if isinstance(e.__cause__, ScaraPinError):
            raise e.__cause__ from None
        raise
    best = _gains_of(np.asarray(res.x), setup.arm)
    kw: dict[str, Any] = {
        "plants": variants,
        "nominal": nominal,
        "duration": duration,
        "dt": dt,
        "cost": cost,
    }
    return TuningResult(
        gains=best,
        omega=np.exp(res.x[0:n]),
        zeta=np.exp(res.x[n : 2 * n]),
        error_range=np.exp(res.x[2 * n : 3 * n]),
        before=evaluate_gains(setup.hand_set(), traj, **kw),
        after=evaluate_gains(best, traj, **kw),
        history=np.asarray(history),
        rollouts=spent[0],
        message=str(res.message),
    )
