"""How far the thesis claim holds: sensitivity maps, mismatch rows and the fuzzy-vs-linear test.

Everything here is computed from closed-loop runs on the Pinocchio plant
(:func:`~scara_pin.sim.batch.simulate_batch` with ``record="metrics"`` where the robots of a
sweep share a trajectory and start at rest, :func:`~scara_pin.sim.simulation.simulate` where a
run needs its own initial state). ``scripts/make_reproduction.py`` turns the results into
``docs/reproduction.md``, its figures and the README section; notebook 10 shows them.

Errors are reported per joint in [rad, rad, m], over the whole run and over t ≥ 1 s
(:data:`~scara_pin.sim.metrics.STEADY_FROM`), next to each other. The thesis bound is
:data:`THESIS_BOUND` = 0.012 (§4.3), read in the joint's own unit (an assumption,
``claim.units`` in :mod:`scara_pin.report.assumptions`).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..control.controllers import PID, ComputedTorquePD, Controller, FuzzyComputedTorque, FuzzyGains, FuzzyPD
from ..control.readings import make_track_controller
from ..core.exceptions import MissingDependencyError, ParameterError, SimulationDivergedError
from ..fuzzy.tsk import TSKFis, thesis_fis
from ..sim.batch import simulate_batch
from ..sim.metrics import REFERENCE_ERRORS, STEADY_FROM, tracking_metrics
from ..sim.simulation import simulate
from ..sim.trajectory import CircleTrajectory, QuinticTrajectory, ThesisTrajectory, Trajectory
from ..thesis.parameters import ScaraParameters
from ..thesis.robot import Robot, load_robot
from .assumptions import DEFAULT_DURATION

__all__ = [
    "CONTROLLER_NAMES",
    "DEFAULT_AXES",
    "MAP_CONTROLLERS",
    "REALISTIC_MISMATCH",
    "SENSOR_NOISE",
    "THESIS_BOUND",
    "Case",
    "ControllerBank",
    "FisLinearity",
    "MapAxis",
    "Outcome",
    "SensitivityMap",
    "fis_linearity",
    "headline_rows",
    "make_named_controller",
    "matched_pd",
    "mismatched",
    "other_scenarios",
    "plot_sensitivity",
    "run_cases",
    "sensitivity_maps",
    "visited_linearity",
]

Array = NDArray[np.float64]

THESIS_BOUND = REFERENCE_ERRORS["thesis TSK (ch. 4)"][0]
"""The thesis result, max tracking error "0.012 at most" (§4.3), no unit given."""

CONTROLLER_NAMES = (
    "fuzzy-ct",
    "ct-pd",
    "fuzzy-ct velocity",
    "fuzzy-ct position",
    "fuzzy-ct degrees",
    "fuzzy-pd",
    "pd twin of fuzzy-pd",
    "pid",
)
"""Controllers of the headline table: the package's four, the three readings
(:mod:`scara_pin.control.readings`) and the linear twin of ``fuzzy-pd`` (:func:`matched_pd`)."""

MAP_CONTROLLERS = ("fuzzy-ct", "ct-pd")
"""The pair compared side by side in the sensitivity maps: the thesis loop and its linear twin."""

REALISTIC_MISMATCH: dict[str, float] = {
    "link_mass_scale": 1.10,
    "m3_scale": 1.20,
    "friction_scale": 2.0,
    "rotor_inertia_scale": 1.15,
}
"""The plant's deviation from the controller's model in the mismatch rows (an assumption):
link masses m1, m2 +10 % (CAD vs as-built), m3 +20 % (tool and payload), friction ×2 (viscous
and dry; friction is the least known quantity of a drive), rotor inertias +15 % (catalogue
tolerance plus couplings)."""

SENSOR_NOISE = ((1e-5, 1e-5, 1e-6), (1e-3, 1e-3, 1e-4))
"""Sensor noise std of the noise rows: positions [rad, rad, m], velocities [rad/s, rad/s, m/s]
(an assumption: a 17-bit motor encoder behind a 50:1 drive, velocity by differencing)."""


def _scaled(values: tuple[float, float, float], factor: float) -> tuple[float, float, float]:
    a, b, c = values
    return (factor * a, factor * b, factor * c)


def _load(params: ScaraParameters) -> Robot:
    """Load a plant on one thread: on a shared machine, OpenMP barriers cost milliseconds per call."""
    robot = load_robot(params=params)
    robot.threads = 1
    return robot


def mismatched(params: ScaraParameters, mismatch: dict[str, float] = REALISTIC_MISMATCH) -> ScaraParameters:
    """Return ``params`` with the plant deviations of ``mismatch`` (see :data:`REALISTIC_MISMATCH`)."""
    f, j = mismatch["friction_scale"], mismatch["rotor_inertia_scale"]
    return replace(
        params,
        m1=params.m1 * mismatch["link_mass_scale"],
        m2=params.m2 * mismatch["link_mass_scale"],
        m3=params.m3 * mismatch["m3_scale"],
        viscous_friction=_scaled(params.viscous_friction, f),
        coulomb_friction=_scaled(params.coulomb_friction, f),
        rotor_inertia=_scaled(params.rotor_inertia, j),
    )


def _slopes(fis: TSKFis) -> tuple[float, float]:
    """Slopes k1, k2 of the FIS output at the origin along each input [output / universe unit]."""
    (lo1, hi1), (lo2, hi2) = fis.inputs[0].universe, fis.inputs[1].universe
    h1, h2 = 1e-6 * (hi1 - lo1), 1e-6 * (hi2 - lo2)
    k1 = float(fis.evaluate(h1, 0.0) - fis.evaluate(-h1, 0.0)) / (2 * h1)
    k2 = float(fis.evaluate(0.0, h2) - fis.evaluate(0.0, -h2)) / (2 * h2)
    return k1, k2


def matched_pd(fuzzy: FuzzyPD, gravity_nominal: Robot | None) -> PID:
    """Return the linear twin of a :class:`FuzzyPD`: a PD with its small-signal gains, no integral.

    Kp = G_out k1 G_e, Kd = G_out k2 G_de (k1, k2 the FIS slopes at the origin), plus the same
    gravity feed-forward; the two differ only where the TSK is not linear.
    """
    k1, k2 = _slopes(fuzzy.fis)
    g = fuzzy.gains
    return PID(kp=g.output * k1 * g.error, ki=0.0, kd=g.output * k2 * g.rate, gravity_nominal=gravity_nominal)


def make_named_controller(name: str, nominal: Robot) -> Controller:
    """Build one of :data:`CONTROLLER_NAMES` with its default gains on ``nominal``.

    Raises
    ------
    ParameterError
        For an unknown name.
    """
    if name == "pd twin of fuzzy-pd":
        return matched_pd(FuzzyPD(), nominal)
    if name in CONTROLLER_NAMES:
        return make_track_controller(name, nominal)
    raise ParameterError(f"unknown controller {name!r}; choose one of {', '.join(CONTROLLER_NAMES)}")


class ControllerBank(Controller):
    """Several controllers side by side in one batch: part i drives its own block of rows.

    Lets :func:`~scara_pin.sim.batch.simulate_batch` run, e.g., ``fuzzy-ct`` and ``ct-pd`` in one
    lockstep rollout. Every part must have the same sampling period.

    Parameters
    ----------
    parts : sequence of (Controller, int)
        Each controller and the number of consecutive robots it drives.
    """

    def __init__(self, parts: Sequence[tuple[Controller, int]]) -> None:
        if not parts or any(n < 1 for _, n in parts):
            raise ParameterError("ControllerBank needs at least one (controller, rows >= 1) part")
        periods = {c.period for c, _ in parts}
        if len(periods) != 1:
            raise ParameterError(f"the controllers of a bank must share one period, got {sorted(periods)}")
        self.parts = tuple(parts)
        self.period = periods.pop()
        bounds = np.cumsum([0] + [n for _, n in parts])
        self._slices = [slice(int(a), int(b)) for a, b in itertools.pairwise(bounds)]
        self.rows = int(bounds[-1])

    def reset(self, batch: int | None = None) -> None:
        """Reset every part for its block of rows."""
        if batch != self.rows:
            raise ParameterError(f"this bank drives {self.rows} robots, the batch has {batch}")
        for c, n in self.parts:
            c.reset(n)

    def compute(self, q: Array, v: Array, q_d: Array, v_d: Array, a_d: Array) -> tuple[Array, Array]:
        """Each part's (τ, u) on its rows, stacked."""
        out = [
            c.compute(q[s], v[s], q_d, v_d, a_d) for (c, _), s in zip(self.parts, self._slices, strict=True)
        ]
        return np.concatenate([t for t, _ in out]), np.concatenate([u for _, u in out])

    def describe(self) -> dict[str, Any]:
        """JSON-ready definition: the parts and their row counts."""
        return {"kind": "bank", "parts": [{"rows": n, **c.describe()} for c, n in self.parts]}


@dataclass(frozen=True)
class Outcome:
    """Per-joint metrics of one run (SI units: rad, rad, m and rad/s, rad/s, m/s).

    Attributes
    ----------
    whole, steady : ndarray, shape (3,)
        Max |e| over the whole run and over t ≥ 1 s.
    velocity : ndarray, shape (3,)
        Max |ė| over the whole run.
    effort : float
        Largest max |τ| / effort limit over the joints (1 means the drive saturated).
    """

    whole: Array
    steady: Array
    velocity: Array
    effort: float

    def holds(self, bound: float = THESIS_BOUND) -> bool:
        """Return True if every joint stays within ``bound`` (its own unit) over the whole run."""
        return bool(np.all(self.whole <= bound))


def _from_batch(res: Any, plants: Sequence[Robot]) -> list[Outcome]:
    m = res.metrics
    lim = np.stack([p.effort_limit for p in plants])
    ratio = (m.max_abs_torque / lim).max(axis=1)
    return [
        Outcome(
            m.max_abs_position_error[i],
            m.steady_max_abs_position_error[i],
            m.max_abs_velocity_error[i],
            float(r),
        )
        for i, r in enumerate(ratio)
    ]


def _from_result(result: Any) -> Outcome:
    tm = tracking_metrics(result)
    j = tm.joints
    return Outcome(
        np.array([x.max_abs_position_error for x in j]),
        np.array([x.steady_max_abs_position_error for x in j]),
        np.array([x.max_abs_velocity_error for x in j]),
        max(x.max_abs_torque / x.effort_limit for x in j),
    )


def _run(plant: Robot, controller: Controller, trajectory: Trajectory, duration: float, **kw: Any) -> Outcome:
    """One :func:`simulate` run as an :class:`Outcome`; a diverged run gets infinite errors."""
    try:
        return _from_result(simulate(plant, controller, trajectory, duration, **kw))
    except SimulationDivergedError:
        inf = np.full(3, np.inf)
        return Outcome(inf, inf, inf, np.inf)


@dataclass(frozen=True)
class MapAxis:
    """One axis of the sensitivity maps: name, label with SI unit, and its grid."""

    name: str
    label: str
    values: tuple[float, ...]


@dataclass(frozen=True)
class SensitivityMap:
    """Max |e| of each map controller along one axis.

    Attributes
    ----------
    axis : MapAxis
    controllers : tuple of str
        :data:`MAP_CONTROLLERS`.
    whole, steady : ndarray, shape (C, n, 3)
        Max |e| per controller, grid value and joint over the whole run / t ≥ 1 s, [rad, rad, m].
    effort : ndarray, shape (C, n)
        Largest max |τ| / limit.
    """

    axis: MapAxis
    controllers: tuple[str, ...]
    whole: Array
    steady: Array
    effort: Array

    def holds(self, controller: str, bound: float = THESIS_BOUND) -> NDArray[np.bool_]:
        """Return the grid points where every joint's whole-run max |e| is within ``bound``."""
        c = self.controllers.index(controller)
        ok: NDArray[np.bool_] = np.all(self.whole[c] <= bound, axis=1)
        return ok


DEFAULT_AXES = (
    MapAxis("omega", "bandwidth ω behind G1-G9 / Kp, Kd [rad/s]", (10.0, 15.0, 20.0, 25.0, 35.0, 50.0)),
    MapAxis("start", "start state: 0 = at rest at q_d(0), 1 = on the trajectory [-]", (0.0, 1.0)),
    MapAxis("amplitude", "sinusoid amplitude A1 = A2 [rad]", (0.1, 0.25, 0.5, 1.0, 1.5)),
    MapAxis("frequency", "sinusoid frequency ω1 = ω2 [rad/s]", (0.25, 0.5, 1.0, 2.0, 3.0)),
    MapAxis("payload", "plant payload added to m3 [kg]", (0.0, 0.5, 1.0, 2.0, 4.0)),
    MapAxis("mass_error", "plant link-mass error (m1, m2 × 1 + x) [-]", (-0.3, -0.15, 0.0, 0.15, 0.3)),
    MapAxis("friction_scale", "plant friction scale (viscous and dry) [-]", (0.0, 1.0, 3.0, 10.0, 30.0)),
)
"""The axes swept by :func:`sensitivity_maps` by default (coarse grids, CI budget)."""


def _pair_gains(omegas: Sequence[float]) -> tuple[FuzzyGains, Array, Array]:
    """fuzzy-ct gains and ct-pd (Kp, Kd), one row per bandwidth (ζ = 1)."""
    gs = [FuzzyGains.from_bandwidth(omega=w) for w in omegas]
    fuzzy = FuzzyGains(
        error=np.stack([g.error for g in gs]),
        rate=np.stack([g.rate for g in gs]),
        output=np.stack([g.output for g in gs]),
    )
    w = np.repeat(np.asarray(omegas, dtype=np.float64)[:, None], 3, axis=1)
    return fuzzy, w**2, 2.0 * w


def _bank_run(
    plants: list[Robot],
    nominal: Robot,
    trajectory: Trajectory,
    duration: float,
    omegas: Sequence[float] | None = None,
) -> tuple[list[Outcome], list[Outcome]]:
    """fuzzy-ct and ct-pd on ``plants`` (at rest at q_d(0)), one batch; outcomes per controller."""
    n = len(plants)
    if omegas is None:
        fuzzy: Controller = FuzzyComputedTorque(nominal)
        ctpd: Controller = ComputedTorquePD(nominal)
    else:
        g, kp, kd = _pair_gains(omegas)
        fuzzy, ctpd = FuzzyComputedTorque(nominal, gains=g), ComputedTorquePD(nominal, kp=kp, kd=kd)
    both = plants + plants
    bank = ControllerBank([(fuzzy, n), (ctpd, n)])
    res = simulate_batch(both, bank, trajectory, duration, record="metrics", on_divergence="mark")
    out = _from_batch(res, both)
    return out[:n], out[n:]


def _plant_for(axis: str, x: float, nominal: ScaraParameters) -> ScaraParameters:
    if axis == "payload":
        return nominal.with_payload(x)
    if axis == "mass_error":
        return nominal.with_mass_error(x)
    if axis == "friction_scale":
        return replace(
            nominal,
            viscous_friction=_scaled(nominal.viscous_friction, x),
            coulomb_friction=_scaled(nominal.coulomb_friction, x),
        )
    return nominal


def sensitivity_maps(
    axes: Sequence[MapAxis] = DEFAULT_AXES, duration: float = DEFAULT_DURATION
) -> dict[str, SensitivityMap]:
    """Sweep each axis for ``fuzzy-ct`` and ``ct-pd`` side by side (other values at their defaults).

    Bandwidth and plant axes (``omega``, ``payload``, ``mass_error``, ``friction_scale``) run
    as one batch; ``amplitude`` and ``frequency`` as one batch per trajectory; ``start`` with
    :func:`~scara_pin.sim.simulation.simulate` (the batch starts at rest). Plants differ from the
    nominal arm (the controllers' model of it) only along the plant axes.
    """
    params = ScaraParameters()
    nominal = _load(params)
    robots: dict[ScaraParameters, Robot] = {params: nominal}

    def robot(p: ScaraParameters) -> Robot:
        if p not in robots:
            robots[p] = _load(p)
        return robots[p]

    results: dict[str, tuple[list[Outcome], list[Outcome]]] = {}
    default = ThesisTrajectory()
    batched = [a for a in axes if a.name in ("omega", "payload", "mass_error", "friction_scale")]
    if batched:
        plants = [robot(_plant_for(a.name, x, params)) for a in batched for x in a.values]
        omegas = [x if a.name == "omega" else 25.0 for a in batched for x in a.values]
        f, c = _bank_run(plants, nominal, default, duration, omegas)
        k = 0
        for a in batched:
            n = len(a.values)
            results[a.name] = (f[k : k + n], c[k : k + n])
            k += n
    for a in axes:
        if a.name in ("amplitude", "frequency"):
            f, c = [], []
            for x in a.values:
                if a.name == "amplitude":
                    traj = replace(default, amplitude=(x, x, default.amplitude[2]))
                else:
                    traj = replace(default, omega=(x, x, default.omega[2]))
                fi, ci = _bank_run([nominal], nominal, traj, duration)
                f += fi
                c += ci
            results[a.name] = (f, c)
        elif a.name == "start":
            v_d0 = default(0.0)[1]
            runs = {
                name: [
                    _run(nominal, make_named_controller(name, nominal), default, duration, v0=v_d0 * x)
                    for x in a.values
                ]
                for name in MAP_CONTROLLERS
            }
            results[a.name] = (runs["fuzzy-ct"], runs["ct-pd"])
        elif a.name not in results:
            raise ParameterError(f"unknown sensitivity axis {a.name!r}")
    maps = {}
    for a in axes:
        f, c = results[a.name]
        maps[a.name] = SensitivityMap(
            axis=a,
            controllers=MAP_CONTROLLERS,
            whole=np.stack([[o.whole for o in f], [o.whole for o in c]]),
            steady=np.stack([[o.steady for o in f], [o.steady for o in c]]),
            effort=np.array([[o.effort for o in f], [o.effort for o in c]]),
        )
    return maps


@dataclass(frozen=True)
class Case:
    """A row group of the headline table: plant, start state and sensor noise."""

    label: str
    plant: ScaraParameters
    on_trajectory: bool = False
    noise: Any = None
    q_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


def run_cases(
    cases: Sequence[Case],
    controllers: Sequence[str],
    trajectory: Trajectory | None = None,
    duration: float = DEFAULT_DURATION,
    *,
    nominal: Robot | None = None,
) -> dict[tuple[str, str], Outcome]:
    """Run every controller on every case; the controllers' model of the arm is always ``nominal``.

    ``nominal`` defaults to the thesis arm with :class:`ScaraParameters` defaults.

    Cases that start at rest without an offset share one :func:`simulate_batch` per noise
    setting (a :class:`ControllerBank` of all controllers); the others use
    :func:`simulate`. A run that diverges counts with infinite errors.
    """
    traj = trajectory or ThesisTrajectory()
    nominal = nominal or _load(ScaraParameters())
    out: dict[tuple[str, str], Outcome] = {}
    batched = [c for c in cases if not c.on_trajectory and not any(c.q_offset)]
    for noise in {repr(c.noise): c.noise for c in batched}.values():
        group = [c for c in batched if repr(c.noise) == repr(noise)]
        plants = [nominal if c.plant == nominal.params else _load(c.plant) for c in group]
        bank = ControllerBank([(make_named_controller(n, nominal), len(group)) for n in controllers])
        rows = plants * len(controllers)
        res = simulate_batch(
            rows, bank, traj, duration, record="metrics", noise_std=noise, on_divergence="mark"
        )
        outs = _from_batch(res, rows)
        for i, name in enumerate(controllers):
            for j, c in enumerate(group):
                out[(c.label, name)] = outs[i * len(group) + j]
    for c in cases:
        if c in batched:
            continue
        plant = nominal if c.plant == nominal.params else _load(c.plant)
        q_d0, v_d0, _ = traj(0.0)
        for name in controllers:
            out[(c.label, name)] = _run(
                plant,
                make_named_controller(name, nominal),
                traj,
                duration,
                q0=q_d0 + np.asarray(c.q_offset),
                v0=v_d0 if c.on_trajectory else None,
                noise_std=c.noise,
            )
    return out


def headline_rows() -> tuple[Case, ...]:
    """Return the headline cases: nominal and mismatched plant, at rest and on the trajectory, noise."""
    nominal = ScaraParameters()
    real = mismatched(nominal)
    return (
        Case("nominal plant, at rest", nominal),
        Case("nominal plant, on the trajectory", nominal, on_trajectory=True),
        Case("realistic mismatch, at rest", real),
        Case("realistic mismatch, on the trajectory", real, on_trajectory=True),
        Case("realistic mismatch + sensor noise, at rest", real, noise=np.array(SENSOR_NOISE)),
    )


@dataclass(frozen=True)
class FisLinearity:
    """How far a FIS is from a plane over a set of input points (universe units).

    Attributes
    ----------
    plane : tuple of 3 float
        Least-squares plane u ≈ a x1 + b x2 + c.
    max_residual, rms_residual : float
        Of the surface minus the plane, in output units.
    output_range : float
        Max |u| over the points, for scale.
    saturated_fraction : float
        Share of points with an input at the universe's edge (|x| ≥ 90 for the thesis FIS).
    points : int
        Number of points.
    """

    plane: tuple[float, float, float]
    max_residual: float
    rms_residual: float
    output_range: float
    saturated_fraction: float
    points: int

    @property
    def relative_max(self) -> float:
        """Max residual / output range."""
        return self.max_residual / self.output_range if self.output_range > 0 else 0.0


def _fit(fis: TSKFis, x1: Array, x2: Array) -> FisLinearity:
    (lo, hi) = fis.inputs[0].universe
    x1c, x2c = np.clip(x1, lo, hi), np.clip(x2, *fis.inputs[1].universe)
    u = np.asarray(fis.evaluate(x1c, x2c), dtype=np.float64)
    A = np.stack([x1c, x2c, np.ones_like(x1c)], axis=1)
    coef, *_ = np.linalg.lstsq(A, u, rcond=None)
    r = u - A @ coef
    edge = (np.abs(x1c) >= hi - 1e-9) | (np.abs(x2c) >= fis.inputs[1].universe[1] - 1e-9)
    return FisLinearity(
        plane=(float(coef[0]), float(coef[1]), float(coef[2])),
        max_residual=float(np.abs(r).max()),
        rms_residual=float(np.sqrt(np.mean(r**2))),
        output_range=float(np.abs(u).max()),
        saturated_fraction=float(edge.mean()),
        points=int(u.size),
    )


def fis_linearity(fis: TSKFis | None = None, n: int = 181) -> FisLinearity:
    """Compare the FIS with its least-squares plane over the whole universe (``n`` × ``n`` grid)."""
    fis = fis or thesis_fis()
    (lo, hi) = fis.inputs[0].universe
    g = np.linspace(lo, hi, n)
    x1, x2 = np.meshgrid(g, np.linspace(*fis.inputs[1].universe, n))
    return _fit(fis, x1.ravel(), x2.ravel())


def visited_linearity(
    result: Any, gains: FuzzyGains, fis: TSKFis | None = None, joints: ArrayLike = (0, 1)
) -> FisLinearity:
    """Compare the FIS with its least-squares plane over the inputs (G_e e, G_de ė) a run visited.

    Parameters
    ----------
    result : SimulationResult
        A recorded run of a fuzzy controller with ``gains``.
    joints : sequence of int
        Joints whose samples are pooled (default the revolute joints).
    """
    fis = fis or thesis_fis()
    j = np.asarray(joints)
    ge, gde = np.broadcast_to(gains.error, (3,))[j], np.broadcast_to(gains.rate, (3,))[j]
    x1 = ((result.q_d - result.q)[:, j] * ge).ravel()
    x2 = ((result.v_d - result.v)[:, j] * gde).ravel()
    return _fit(fis, x1, x2)


def other_scenarios(duration: float = DEFAULT_DURATION) -> dict[str, Outcome]:
    """fuzzy-ct on the circle and point-to-point scenarios ("different desired trajectory functions")."""
    robot = _load(ScaraParameters())
    out = {}
    for name, traj in (("circle", CircleTrajectory()), ("p2p", QuinticTrajectory())):
        out[name] = _run(robot, FuzzyComputedTorque(robot), traj, duration)
    return out


_JOINT_UNITS = ("rad", "rad", "m")


def plot_sensitivity(maps: dict[str, SensitivityMap], joint: int = 0, bound: float = THESIS_BOUND) -> Any:
    """Figure of the maps for one joint: max |e| over the whole run (solid) and t ≥ 1 s (dashed).

    The grid points where ``fuzzy-ct`` keeps this joint within ``bound`` over the whole run
    are shaded green; the bound is a dotted line. Needs matplotlib (``pip install 'scara-pin[plot]'``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    try:
        from matplotlib.figure import Figure
    except ImportError as e:
        raise MissingDependencyError("plotting needs matplotlib: pip install 'scara-pin[plot]'") from e
    names = list(maps)
    cols = 4
    rows = -(-len(names) // cols)
    fig = Figure(figsize=(4.0 * cols, 3.2 * rows + 0.8), layout="constrained")
    axs = fig.subplots(rows, cols, squeeze=False)
    unit = _JOINT_UNITS[joint]
    colors = {"fuzzy-ct": "tab:red", "ct-pd": "tab:blue"}
    for ax, name in zip(axs.flat, names, strict=False):
        m = maps[name]
        x = np.asarray(m.axis.values)
        ok = m.whole[m.controllers.index("fuzzy-ct"), :, joint] <= bound
        mid = 0.5 * (x[1:] + x[:-1])
        pad = 0.5 * (x[-1] - x[0]) / max(x.size - 1, 1) if x.size > 1 else 0.5
        edges = np.concatenate([[x[0] - pad], mid, [x[-1] + pad]])
        for i, good in enumerate(ok):
            if good:
                ax.axvspan(edges[i], edges[i + 1], color="tab:green", alpha=0.12, lw=0)
        for c, ctrl in enumerate(m.controllers):
            kw = {"color": colors.get(ctrl), "marker": "o", "ms": 3}
            ax.plot(x, m.whole[c, :, joint], "-", label=f"{ctrl}, whole run", **kw)
            ax.plot(
                x,
                np.maximum(m.steady[c, :, joint], 1e-16),
                "--",
                label=f"{ctrl}, t ≥ {STEADY_FROM:g} s",
                **kw,
            )
        ax.axhline(bound, color="k", ls=":", lw=1, label=f"thesis bound {bound:g}")
        ax.set_yscale("log")
        ax.set_xlabel(m.axis.label)
        ax.set_ylabel(f"max |e{joint + 1}| [{unit}]")
        ax.grid(True, which="major", alpha=0.3)
    for ax in list(axs.flat)[len(names) :]:
        ax.axis("off")
    handles, labels = axs.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=5, fontsize="small")
    fig.suptitle(
        f"Joint {joint + 1}: max |e{joint + 1}| vs one assumption at a time (green: fuzzy-ct's max "
        f"|e{joint + 1}| ≤ {bound:g} {unit} over the whole run)"
    )
    return fig
