"""Matplotlib figures of the thesis (imported lazily; ``pip install 'scara-pin[plot]'``).

Every function returns a :class:`matplotlib.figure.Figure` (no pyplot state) with labelled
axes in SI units (``[-]`` for the dimensionless universe units of the fuzzy controller) and a
title citing the thesis figure or equations it reproduces. Nothing is shown or saved
implicitly: in Jupyter make the figure the last expression of a cell (after
``%matplotlib inline``), elsewhere use :func:`save_figure`.

Colours follow the thesis: desired blue, actual red. In the errata figure the corrected
closed form is blue, the printed one red (dashed) and Pinocchio black dots.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .arrays import as_joint_array
from .errata import ERRATA, EVIDENCE_Q, EVIDENCE_V
from .exceptions import MissingDependencyError, ParameterError
from .metrics import REFERENCE_ERRORS, tracking_metrics
from .result import SimulationResult, atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .batch import BatchResult
    from .control import FuzzyGains
    from .fuzzy_sets import FuzzyInput
    from .robot import Robot
    from .tsk import TSKFis

__all__ = [
    "plot_comparison",
    "plot_control_surface",
    "plot_errata",
    "plot_error_distribution",
    "plot_memberships",
    "plot_rule_firing",
    "plot_tracking",
    "save_figure",
]

_POS_UNITS = ("rad", "rad", "m")
_VEL_UNITS = ("rad/s", "rad/s", "m/s")
_DESIRED, _ACTUAL = "tab:blue", "tab:red"
_THESIS_ERROR = REFERENCE_ERRORS["thesis TSK (ch. 4)"][0]
_ERROR_FIGS = "thesis ch. 4, Fig. 4.5, 4.7, 4.9"

ErrorMetric = Literal["max_abs_position_error", "steady_max_abs_position_error", "rms_position_error"]
_METRIC_LABELS = {
    "max_abs_position_error": "max |e|",
    "steady_max_abs_position_error": "max |e| for t ≥ 1 s",
    "rms_position_error": "RMS e",
}


def _figure(**kwargs: Any) -> Figure:
    try:
        from matplotlib.figure import Figure
    except ImportError as e:
        raise MissingDependencyError("plotting needs matplotlib: pip install 'scara-pin[plot]'") from e
    return Figure(layout="constrained", **kwargs)


def _joint_gains(gains: FuzzyGains, joint: int) -> tuple[float, float]:
    """Input gains (G_e, G_ė) of ``joint`` (0, 1, 2), for one robot."""
    if joint not in (0, 1, 2) or np.ndim(gains.error) != 1:
        raise ParameterError(f"need one robot's gains, shape (3,), and joint 0, 1 or 2; got joint {joint!r}")
    return float(gains.error[joint]), float(gains.rate[joint])


def _si_axis(ax: Axes, gain: float, label: str, which: Literal["x", "y"] = "x") -> None:
    """Add a secondary axis in SI units: the universe value x is ``gain`` times the SI value."""
    fns = (lambda x: x / gain, lambda s: s * gain)
    if which == "x":
        ax.secondary_xaxis("top", functions=fns).set_xlabel(label)
    else:
        ax.secondary_yaxis("right", functions=fns).set_ylabel(label)


def _draw_terms(ax: Axes, var: FuzzyInput, at: float | None = None) -> None:
    """Draw the memberships of ``var`` over its universe; with ``at``, mark that input value."""
    x = np.linspace(*var.universe, 721)
    for term, name in zip(var.terms, var.term_names, strict=True):
        ax.plot(x, term(x), lw=1.4, label=name if at is None else f"{name} ({float(term(at)):.2f})")
    if at is not None:
        ax.axvline(at, color="k", lw=1.5, ls="--")
    ax.set(xlim=var.universe, ylim=(-0.02, 1.08), ylabel="membership μ [-]")
    ax.set_xlabel(f"{var.name} in universe units [-]")
    ax.legend(loc="center right", fontsize="small")


def plot_tracking(result: SimulationResult, *, title: str | None = None) -> Figure:
    """Desired vs actual position and velocity, and their errors, for the three joints.

    The grid of thesis Fig. 4.4-4.15: rows are position tracking (Fig. 4.4, 4.6, 4.8),
    position error (4.5, 4.7, 4.9), velocity tracking (4.10, 4.12, 4.14) and velocity error
    (4.11, 4.13, 4.15); columns are joints 1-3, in [rad] / [rad/s] for the revolute joints
    and [m] / [m/s] for the prismatic one, over time in [s]. Errors are desired - actual.
    Desired curves are blue and actual red, as in the thesis.
    """
    fig = _figure(figsize=(13, 10))
    axes = fig.subplots(4, 3, sharex=True)
    t = result.t
    rows = (
        ("position", result.q_d, result.q, _POS_UNITS, 4),
        ("position error", None, result.q_d - result.q, _POS_UNITS, 5),
        ("velocity", result.v_d, result.v, _VEL_UNITS, 10),
        ("velocity error", None, result.v_d - result.v, _VEL_UNITS, 11),
    )
    for r, (label, desired, actual, units, first_fig) in enumerate(rows):
        for j in range(3):
            ax = axes[r, j]
            if desired is not None:
                ax.plot(t, desired[:, j], color=_DESIRED, lw=1.5, label="desired")
                ax.plot(t, actual[:, j], color=_ACTUAL, lw=1.0, ls="--", label="actual")
            else:
                ax.plot(t, actual[:, j], color=_ACTUAL, lw=1.0)
                ax.axhline(0.0, color="0.6", lw=0.5)
            ax.set_ylabel(f"{label} [{units[j]}]")
            ax.set_title(f"{result.joint_names[j]} (Fig. 4.{first_fig + 2 * j})", fontsize="medium")
            ax.grid(True, alpha=0.3)
            if r == 3:
                ax.set_xlabel("time [s]")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside upper right", ncols=2)
    meta = result.metadata
    ctrl = meta.get("controller", {}).get("kind", "?")
    scen = meta.get("scenario", "?")
    fig.suptitle(title or f"{ctrl} tracking, {scen} scenario (thesis Fig. 4.4-4.15)")
    return fig


def plot_memberships(fis: TSKFis, *, gains: FuzzyGains | None = None, joint: int = 0) -> Figure:
    """Plot the five terms of each input and the output constants (thesis Fig. 3.13-3.15).

    Three axes: the memberships of input 1 (error, Fig. 3.13) and input 2 (change of error,
    Fig. 3.14) over their universes, and the output terms' constants (Fig. 3.15; zero-order
    TSK consequents are points, drawn as stems). Inputs are in universe units [-], scaled
    by the gains G1-G6 of thesis Fig. 4.3; with ``gains`` a top axis shows the same inputs in
    SI units for ``joint`` (e in [rad] or [m], ė in [rad/s] or [m/s]).
    """
    fig = _figure(figsize=(13, 3.8))
    axes = fig.subplots(1, 3)
    si = _joint_gains(gains, joint) if gains is not None else None
    for k, (ax, var) in enumerate(zip(axes[:2], fis.inputs, strict=True)):
        _draw_terms(ax, var)
        ax.set_title(f"Fig. 3.{13 + k}: input {var.name!r}", fontsize="medium")
        if si is not None:
            unit = (_POS_UNITS if k == 0 else _VEL_UNITS)[joint]
            _si_axis(ax, si[k], f"{'e' if k == 0 else 'ė'} of joint {joint + 1} [{unit}]")
    ax = axes[2]
    z = np.asarray(fis.output.constants)
    ax.stem(z, np.ones_like(z), basefmt=" ")
    ax.set_xticks(z, [f"{zk:.3g}" for zk in z], fontsize="small")
    for zk, name in zip(z, fis.output.term_names, strict=True):
        ax.annotate(name, (zk, 1.0), textcoords="offset points", xytext=(0, 6), ha="center")
    order = "constant" if fis.output.order == 0 else "constant term r of p x1 + q x2 + r"
    ax.set_xlabel(f"output {fis.output.name!r}, {order} [-]")
    ax.set_ylabel("membership μ [-]")
    ax.set_ylim(0.0, 1.25)
    ax.set_title(f"Fig. 3.15: output {fis.output.name!r} (TSK constants)", fontsize="medium")
    fig.suptitle(f"Membership functions of {fis.name!r} (thesis Fig. 3.13-3.15)")
    return fig


def plot_control_surface(
    fis: TSKFis, n: int = 61, *, gains: FuzzyGains | None = None, joint: int = 0
) -> Figure:
    """Plot the control surface u(x1, x2) over both universes, MATLAB's gensurf (thesis Table 3.1).

    Two panels and a colour bar: the 3-D surface, and a map of u with the term peaks as
    grid lines (each grid node is one rule of Table 3.1, whose consequent u takes there).
    Inputs and output are in universe units [-]; with ``gains`` the map gets top and right
    axes in SI units for ``joint``. ``n`` is the number of grid points per input.
    """
    X1, X2, U = fis.control_surface(n)
    (v1, v2), name = fis.inputs, fis.output.name
    peaks1, peaks2 = [t.peak for t in v1.terms], [t.peak for t in v2.terms]
    fig = _figure(figsize=(13, 5.2))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax3.plot_surface(X1, X2, U, cmap="viridis", rstride=1, cstride=1, lw=0.0)
    ax3.set(xlim=v1.universe, ylim=v2.universe, xticks=peaks1, yticks=peaks2, title="gensurf")
    ax3.set(xlabel=f"{v1.name} [-]", ylabel=f"{v2.name} [-]", zlabel=f"{name} u [-]")
    ax = fig.add_subplot(1, 2, 2)
    mesh = ax.pcolormesh(X1, X2, U, cmap="viridis", shading="nearest")
    ax.contour(X1, X2, U, levels=9, colors="k", linewidths=0.5)
    for x in peaks1:
        ax.axvline(x, color="w", lw=0.5, alpha=0.6)
    for y in peaks2:
        ax.axhline(y, color="w", lw=0.5, alpha=0.6)
    ax.set(xlabel=f"{v1.name} [-]", ylabel=f"{v2.name} [-]", title="map (term peaks: white grid)")
    fig.colorbar(mesh, ax=ax, label=f"{name} u [-]")
    if gains is not None:
        g1, g2 = _joint_gains(gains, joint)
        _si_axis(ax, g1, f"e of joint {joint + 1} [{_POS_UNITS[joint]}]")
        _si_axis(ax, g2, f"ė of joint {joint + 1} [{_VEL_UNITS[joint]}]", which="y")
    fig.suptitle(
        f"Control surface of {fis.name!r}: the rules of thesis Table 3.1 over the terms of thesis "
        f"Fig. 3.13-3.14, AND = {fis.and_method}"
    )
    return fig


def plot_rule_firing(fis: TSKFis, e: float, de: float) -> Figure:
    """Which rules fire, and how strongly, at one input point (thesis Fig. 3.16, Fig. 4.3).

    MATLAB's rule viewer, the "Fuzzy Logic Controller with Rule viewer" block of thesis
    Fig. 4.3 and the inference process of Fig. 3.16. ``e`` and ``de`` are the inputs in
    universe units [-] (the gains G1-G6 already applied; clipped to the universes as the
    engine does). Panels: both inputs' memberships with the point; the normalised firing
    strengths of the rule table (rows input 1, columns input 2, as Table 3.1; each cell
    names its consequent); and the firing mass on each output constant (the constant term r
    for first-order consequents) with the crisp output u = Σ w z (weighted average).
    """
    v1, v2 = fis.inputs
    x = (float(np.clip(e, *v1.universe)), float(np.clip(de, *v2.universe)))
    w = fis.rule_firing(x[0], x[1])
    u = float(fis.evaluate(x[0], x[1]))
    fig = _figure(figsize=(12, 8))
    (a1, a2), (ar, ao) = fig.subplots(2, 2)
    for ax, var, xi in ((a1, v1, x[0]), (a2, v2, x[1])):
        _draw_terms(ax, var, at=xi)
        ax.set_title(f"{var.name} = {xi:.4g}", fontsize="medium")
    image = ar.imshow(w, cmap="Reds", vmin=0.0, vmax=max(float(w.max()), 1e-12))
    names = fis.output.term_names
    for (i, j), wij in np.ndenumerate(w):
        text = names[fis.rules[i, j]] + (f"\n{wij:.3f}" if wij > 0 else "")
        color = "w" if wij > 0.6 * w.max() else "k"
        ar.text(j, i, text, ha="center", va="center", fontsize="small", color=color)
    ar.set_xticks(range(len(v2.terms)), v2.term_names)
    ar.set_yticks(range(len(v1.terms)), v1.term_names)
    ar.set_xlabel(f"{v2.name} term [-]")
    ar.set_ylabel(f"{v1.name} term [-]")
    ar.set_title("normalised firing w of the rules (Table 3.1)", fontsize="medium")
    fig.colorbar(image, ax=ar, label="firing strength w [-]")
    z = np.asarray(fis.output.constants)
    mass = np.bincount(fis.rules.reshape(-1), weights=w.reshape(-1), minlength=z.size)
    ao.bar(z, mass, width=0.6 * (float(np.ptp(z)) / max(z.size - 1, 1) or 1.0), color="tab:red", alpha=0.7)
    ao.axvline(u, color="k", lw=1.5, ls="--", label=f"u = Σ w z = {u:.4g}")
    ao.set_xticks(z, [f"{n}\n{zk:.4g}" for n, zk in zip(names, z, strict=True)])
    ao.set_ylim(0.0, 1.05)
    ao.set_xlabel(f"output {fis.output.name!r} constant z [-]")
    ao.set_ylabel("total firing on z [-]")
    ao.set_title("defuzzification (weighted average)", fontsize="medium")
    ao.legend(loc="upper left", fontsize="small")
    fig.suptitle(f"Rule viewer of {fis.name!r} at ({x[0]:.4g}, {x[1]:.4g}) (thesis Fig. 3.16, Fig. 4.3)")
    return fig


_ERRATA_PANELS = (
    ("link_mass_matrix", "(A.42)", "D", ((0, 0), (0, 1), (1, 0)), "kg·m²"),
    ("mass_matrix", "(A.44)", "D + J", ((0, 0), (0, 1), (1, 0)), "kg·m²"),
    ("coriolis_centrifugal", "(A.38)", "h", ((0,), (1,), (2,)), "N·m"),
)


def _erratum_label(quantity: str, entry: tuple[int, ...], robot: Robot) -> str:
    rec = next((e for e in ERRATA if (quantity, entry) in e.checks), None)
    if rec is None:
        return "no erratum"
    hidden = ", ".join(f"{a} = {b}" for a, b in rec.hidden_when)
    return f"{rec.id}, hidden: {hidden}" if rec.hidden_for(robot.params) else f"erratum {rec.id}"


def plot_errata(robot: Robot | None = None, *, v: ArrayLike = EVIDENCE_V, n: int = 181) -> Figure:
    """Plot printed vs corrected D(q) and h(q, q̇) over a sweep of θ2, Pinocchio as the judge.

    Thesis eqs. (A.42) (link inertia D), (A.44) (D plus motor inertia J = N²Jm) and (A.38)
    (h = C(q, q̇) q̇) as functions of θ2 in [-π, π] rad, at θ1, Δd3 of
    :data:`~scara_pin.errata.EVIDENCE_Q` and joint velocities ``v`` [rad/s, rad/s, m/s]. Each
    panel names the erratum of its entry (or says there is none); where an erratum is hidden
    by the parameters (e.g. l1 = l2 for A.44-D21) the curves coincide. D entries are in
    [kg·m²], h in [N·m], θ2 in [rad].

    Parameters
    ----------
    robot : Robot, optional
        The arm; defaults to :data:`~scara_pin.parameters.GENERIC_PARAMETERS`, under which
        every erratum is visible.
    v : array_like, shape (3,)
        Joint velocities of the sweep.
    n : int
        Number of θ2 samples.
    """
    from .parameters import GENERIC_PARAMETERS
    from .robot import load_robot
    from .validation import closed_form_value, pinocchio_value

    if not (isinstance(n, int) and n >= 2):
        raise ParameterError(f"plot_errata needs an integer n >= 2 of θ2 samples, got {n!r}")
    robot = load_robot(params=GENERIC_PARAMETERS) if robot is None else robot
    theta2 = np.linspace(-np.pi, np.pi, n)
    q = np.column_stack([np.full(n, EVIDENCE_Q[0]), theta2, np.full(n, EVIDENCE_Q[2])])
    vv = np.tile(as_joint_array(v, "v", n=3, max_ndim=1), (n, 1))
    marks = np.linspace(0, n - 1, 19).round().astype(int)
    fig = _figure(figsize=(13, 9.5))
    axes = fig.subplots(3, 3, sharex=True)
    for row, (quantity, eq, symbol, entries, unit) in zip(axes, _ERRATA_PANELS, strict=True):
        values = {
            "corrected": closed_form_value(robot, quantity, q, vv, printed=False),
            "printed": closed_form_value(robot, quantity, q, vv, printed=True),
            "Pinocchio": pinocchio_value(robot, quantity, q, vv),
        }
        for ax, entry in zip(row, entries, strict=True):
            sel: tuple[slice | int, ...] = (slice(None), *entry)
            ax.plot(theta2, values["corrected"][sel], color=_DESIRED, lw=1.8, label="corrected")
            ax.plot(theta2, values["printed"][sel], color=_ACTUAL, lw=1.4, ls="--", label="as printed")
            ax.plot(theta2[marks], values["Pinocchio"][sel][marks], "k.", label="Pinocchio")
            sub = "".join(str(i + 1) for i in entry)
            ax.set_title(f"{symbol} {sub}, eq. {eq}: {_erratum_label(quantity, entry, robot)}", size="medium")
            ax.set_ylabel(f"{symbol} {sub} [{unit}]")
            ax.grid(True, alpha=0.3)
    axes[0, 0].legend(loc="best", fontsize="small")
    for ax in axes[2]:
        ax.set_xlabel("θ2 [rad]")
    p = robot.params
    fig.suptitle(
        f"Thesis eqs. (A.42), (A.44), (A.38) as printed vs corrected; l1 = {p.l1:g} m, l2 = {p.l2:g} m, "
        f"m2 = {p.m2:g} kg, m3 = {p.m3:g} kg, q̇ = {tuple(float(x) for x in vv[0])}"
    )
    return fig


def _run_labels(results: Mapping[str, SimulationResult] | Sequence[SimulationResult]) -> list[str]:
    if isinstance(results, Mapping):
        return [str(k) for k in results]
    meta = [r.metadata for r in results]
    return [f"{m.get('controller', {}).get('kind', '?')}\n{m.get('scenario', '?')}" for m in meta]


def plot_comparison(results: Mapping[str, SimulationResult] | Sequence[SimulationResult]) -> Figure:
    """Max and RMS position error per joint of several runs, beside the published errors.

    Reproduces the comparison of thesis ch. 4 (errors of Fig. 4.5, 4.7, 4.9): the thesis
    TSK's 0.012, ref. [1]'s 0.1 and ref. [4]'s 0.2, drawn as lines on the max-error row
    (read as [rad] for joints 1-2 and [m] for joint 3, see :mod:`scara_pin.metrics`). Rows:
    max |e| and RMS e over the whole run; columns: joints; one bar per run, log scale.
    ``results`` is a mapping label -> result, or a sequence labelled by controller and
    scenario.
    """
    labels, runs = _run_labels(results), list(results.values() if isinstance(results, Mapping) else results)
    if not runs:
        raise ParameterError("plot_comparison needs at least one SimulationResult")
    metrics = [tracking_metrics(r) for r in runs]
    fig = _figure(figsize=(13, 7.5))
    axes = fig.subplots(2, 3, sharex=True)
    colors = [f"C{i % 10}" for i in range(len(runs))]
    for j in range(3):
        for r, attr in enumerate(("max_abs_position_error", "rms_position_error")):
            ax, what = axes[r, j], _METRIC_LABELS[attr]
            bars = ax.bar(range(len(runs)), [getattr(m.joints[j], attr) for m in metrics], color=colors)
            ax.bar_label(bars, fmt="%.2g", fontsize="x-small")
            ax.set_yscale("log")
            ax.set_ylabel(f"{what} [{_POS_UNITS[j]}]")
            ax.set_title(f"{metrics[0].joints[j].name}: {what}", fontsize="medium")
            ax.grid(True, axis="y", alpha=0.3)
            if r == 0:
                for (ref, (pos, _)), ls in zip(REFERENCE_ERRORS.items(), ("-", "--", ":"), strict=True):
                    ax.axhline(pos, color="k", lw=1.0, ls=ls, label=f"{ref}: {pos:g}")
        axes[1, j].set_xticks(range(len(runs)), labels, fontsize="small")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center", ncols=3)
    fig.suptitle(f"Tracking error per joint vs the thesis (0.012) and refs. [1], [4] ({_ERROR_FIGS})")
    return fig


def plot_error_distribution(
    batches: Mapping[str, BatchResult], *, metric: ErrorMetric = "max_abs_position_error"
) -> Figure:
    """Distributions of a tracking metric per joint over Monte-Carlo batches, per controller.

    One box plot per batch (label -> :class:`~scara_pin.batch.BatchResult`, e.g. one per
    controller over the same sampled plants) with every robot as a dot, one panel per joint
    ([rad] for joints 1-2, [m] for joint 3), log scale, and the thesis's 0.012 (ch. 4,
    Fig. 4.5, 4.7, 4.9) as a line. ``metric`` names a field of
    :class:`~scara_pin.batch.BatchMetrics`. Diverged robots (``inf``) are left out and counted
    in the tick label.
    """
    if not batches or metric not in _METRIC_LABELS:
        raise ParameterError(f"need at least one BatchResult and a metric of {list(_METRIC_LABELS)}")
    what = _METRIC_LABELS[metric]
    fig = _figure(figsize=(13, 4.8))
    axes = fig.subplots(1, 3, sharex=True)
    dead = {k: int(b.metrics.diverged.sum()) for k, b in batches.items()}
    ticks = [k + (f"\n{dead[k]} of {b.batch_size} diverged" if dead[k] else "") for k, b in batches.items()]
    sizes = "/".join(sorted({str(b.batch_size) for b in batches.values()}))
    for j, ax in enumerate(axes):
        data: list[NDArray[np.float64]] = []
        for b in batches.values():
            col = np.asarray(getattr(b.metrics, metric))[:, j]
            data.append(col[np.isfinite(col)])
        ax.boxplot(data, positions=range(len(data)), widths=0.5, showfliers=False)
        for i, d in enumerate(data):
            spread = i + np.linspace(-0.15, 0.15, d.size)  # deterministic jitter
            ax.plot(spread, d, ".", color=f"C{i % 10}", alpha=0.5)
        ax.axhline(_THESIS_ERROR, color="k", lw=1.0, label=f"thesis TSK: {_THESIS_ERROR:g}")
        ax.set_yscale("log")
        ax.set_ylabel(f"{what} of joint {j + 1} [{_POS_UNITS[j]}]")
        ax.set_xticks(range(len(data)), ticks, fontsize="small")
        ax.grid(True, axis="y", alpha=0.3)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center")
    fig.suptitle(f"{what} over {sizes} sampled plants per controller vs the thesis ({_ERROR_FIGS}: 0.012)")
    return fig


def save_figure(fig: Figure, path: str | Path, *, dpi: int = 120) -> None:
    """Write ``fig`` to ``path`` atomically (format from the suffix, ``dpi`` for rasters)."""
    fmt = Path(path).suffix.lstrip(".") or "png"
    atomic_write_bytes(path, lambda fh: fig.savefig(fh, format=fmt, dpi=dpi))
