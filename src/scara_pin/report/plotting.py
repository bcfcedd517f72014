"""Matplotlib figures of the thesis (imported lazily; ``pip install 'scara-pin[plot]'``).

Every function returns a :class:`matplotlib.figure.Figure` (no pyplot state) with labelled
axes in SI units (``[-]`` for the dimensionless universe units of the fuzzy controller) and a
title citing the thesis figure or equations it reproduces. Nothing is shown or saved
implicitly: in Jupyter make the figure the last expression of a cell (after
``%matplotlib inline``), elsewhere use :func:`save_figure`.

Colours follow the thesis: desired blue, actual red. In the errata figure the corrected
closed form is blue, the printed one red (dashed) and Pinocchio black dots. Comparison and
distribution charts give each controller one colour in every figure
(:data:`CONTROLLER_COLORS`, :func:`controller_color`), draw values as points on clearly
labelled log axes (a bar on a log axis starts at an arbitrary floor, so its length lies),
annotate each value and mark exact zeros, which a log axis cannot show, on its bottom edge.
"""

from __future__ import annotations

import textwrap
import zlib
from collections.abc import Mapping, Sequence
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.arrays import as_joint_array, is_finite_number
from ..core.exceptions import MissingDependencyError, ParameterError, ResultFileError
from ..sim.metrics import REFERENCE_ERRORS, STEADY_FROM, tracking_metrics
from ..sim.result import SimulationResult, atomic_write_bytes, check_output_path
from ..thesis.errata import ERRATA, EVIDENCE_Q, EVIDENCE_V
from .tables import JointUnits, joint_units

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..control.controllers import FuzzyGains
    from ..fuzzy.fuzzy_sets import FuzzyInput
    from ..fuzzy.tsk import TSKFis
    from ..sim.batch import BatchResult
    from ..thesis.robot import Robot

__all__ = [
    "CONTROLLER_COLORS",
    "controller_color",
    "figure_formats",
    "plot_comparison",
    "plot_control_surface",
    "plot_errata",
    "plot_error_distribution",
    "plot_memberships",
    "plot_rule_firing",
    "plot_tracking",
    "save_figure",
]

Array = NDArray[np.float64]

_POS_UNITS = ("rad", "rad", "m")
_VEL_UNITS = ("rad/s", "rad/s", "m/s")
_DESIRED, _ACTUAL = "tab:blue", "tab:red"
_THESIS_ERROR = REFERENCE_ERRORS["thesis TSK (ch. 4)"][0]
_NO_UNIT = "unit not stated by the thesis"

CONTROLLER_COLORS: dict[str, str] = {
    "fuzzy-ct": "tab:blue",
    "fuzzy-pd": "tab:orange",
    "pid": "tab:green",
    "ct-pd": "tab:purple",
    "fuzzy-ct-i": "tab:olive",
    "fuzzy-pd-i": "tab:brown",
    "fuzzy-ct-adaptive": "tab:cyan",
}
"""Colour of each built-in controller in every comparison and distribution figure."""

_OTHER_COLORS = ("tab:pink", "tab:gray", "gold", "navy", "teal")


def controller_color(name: str) -> str:
    """Return the colour of controller ``name`` in every figure (stable for names not built in)."""
    return CONTROLLER_COLORS.get(name) or _OTHER_COLORS[zlib.crc32(name.encode()) % len(_OTHER_COLORS)]


@lru_cache(maxsize=1)
def _shipped() -> tuple[tuple[JointUnits, ...], tuple[str, ...]]:
    """Joint units and names of the shipped arm."""
    from ..thesis.robot import load_robot

    robot = load_robot()
    return joint_units(robot), robot.joint_names


def _units(robot: Robot | None) -> tuple[JointUnits, ...]:
    """Joint units from ``robot``'s joint types (default: the shipped arm's)."""
    return _shipped()[0] if robot is None else joint_units(robot)


def _three_joints(what: str, joint_names: Sequence[str], robot: Robot | None) -> None:
    """Refuse runs that are not of ``robot`` (default: the shipped arm), or not of three joints.

    The figures lay out the three joints of the thesis arm, labelled in ``robot``'s units: a
    run of another arm would be drawn in part, or in the wrong units.
    """
    names = tuple(joint_names)
    if len(names) != 3:
        raise ParameterError(
            f"{what} draws the 3 joints of the thesis arm; this run has {len(names)} ({list(names)})"
        )
    expected = _shipped()[1] if robot is None else tuple(robot.joint_names)
    if names != expected:
        raise ResultFileError(
            f"{what}: the run is from a robot with joints {list(names)}, not {list(expected)} "
            "(robot=...): pass the robot that produced it"
        )


def _check_results(what: str, results: Sequence[object], robot: Robot | None) -> None:
    for r in results:
        if not isinstance(r, SimulationResult):
            raise ParameterError(
                f"{what} needs SimulationResults (simulate(...) or SimulationResult.load), "
                f"got {type(r).__name__}"
            )
        _three_joints(what, r.joint_names, robot)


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


def _log_error_panel(ax: Axes, t: Array, e: Array, unit: str) -> None:
    """|e| on a log axis with the steady window t ≥ STEADY_FROM shaded and its maximum marked."""
    mag = np.abs(e)
    shown = np.where(mag > 0.0, mag, np.nan)  # exact zeros have no place on a log axis
    ax.plot(t, shown, color=_ACTUAL, lw=0.8)
    ax.set_yscale("log")
    steady = t >= STEADY_FROM
    peak = float(mag.max())
    low = float(np.nanmin(shown)) if np.isfinite(shown).any() else _THESIS_ERROR / 1e3
    if steady.any() and t[-1] > STEADY_FROM:
        worst = float(mag[steady].max())
        ax.axvspan(STEADY_FROM, t[-1], color="0.5", alpha=0.08, lw=0)
        if worst > 0.0:
            low = worst / 100.0
            ax.axhline(worst, color="k", lw=0.8, ls="--")
            ax.annotate(
                f"max for t ≥ {STEADY_FROM:g} s: {worst:.2e} {unit}",
                (t[-1], worst),
                xytext=(-4, 3),
                textcoords="offset points",
                ha="right",
                va="bottom",
                fontsize="small",
            )
    ax.axhline(_THESIS_ERROR, color="0.3", lw=0.8, ls=":")
    ax.annotate(
        f"thesis {_THESIS_ERROR:g} ({_NO_UNIT})",
        (t[0], _THESIS_ERROR),
        xytext=(4, 3),
        textcoords="offset points",
        fontsize="x-small",
        color="0.3",
    )
    ax.set_ylim(low, 3.0 * max(peak, _THESIS_ERROR))


def plot_tracking(
    result: SimulationResult, *, title: str | None = None, robot: Robot | None = None
) -> Figure:
    """Desired vs actual position and velocity, and their errors, for the three joints.

    The grid of thesis Fig. 4.4-4.15 with one row added: rows are position tracking (Fig.
    4.4, 4.6, 4.8), position error (4.5, 4.7, 4.9), the same error's magnitude |e| on a log
    axis, velocity tracking (4.10, 4.12, 4.14) and velocity error (4.11, 4.13, 4.15). On a
    linear axis the start-up spike flattens the steady-state error onto 0; the log row shows
    it, with the window t ≥ :data:`~scara_pin.sim.metrics.STEADY_FROM` shaded, its maximum marked
    and annotated, and the thesis's 0.012 (whose unit the thesis does not state) as a dotted
    line. Columns are the joints, in their own units from ``robot``'s joint types ([rad] /
    [rad/s] for revolute, [m] / [m/s] for prismatic; default: the shipped arm), over time in
    [s]. Errors are desired - actual. Desired curves are blue and actual red, as in the thesis.
    """
    units = _units(robot)
    _check_results("plot_tracking", [result], robot)
    fig = _figure(figsize=(13, 12))
    axes = fig.subplots(5, 3, sharex=True)
    t = result.t
    pos, vel = [u.position for u in units], [u.velocity for u in units]
    rows = (
        ("position", result.q_d, result.q, pos, 4),
        ("position error", None, result.q_d - result.q, pos, 5),
        ("|position error|", None, result.q_d - result.q, pos, 5),
        ("velocity", result.v_d, result.v, vel, 10),
        ("velocity error", None, result.v_d - result.v, vel, 11),
    )
    for r, (label, desired, actual, unit, first_fig) in enumerate(rows):
        for j in range(3):
            ax = axes[r, j]
            fig_no = f"Fig. 4.{first_fig + 2 * j}"
            if desired is not None:
                ax.plot(t, desired[:, j], color=_DESIRED, lw=1.5, label="desired")
                ax.plot(t, actual[:, j], color=_ACTUAL, lw=1.0, ls="--", label="actual")
            elif r == 2:
                _log_error_panel(ax, t, actual[:, j], unit[j])
                fig_no += " on a log axis"
            else:
                ax.plot(t, actual[:, j], color=_ACTUAL, lw=1.0)
                ax.axhline(0.0, color="0.6", lw=0.5)
            ax.set_ylabel(f"{label} [{unit[j]}]" + (", log" if r == 2 else ""))
            ax.set_title(f"{result.joint_names[j]} ({fig_no})", fontsize="medium")
            ax.grid(True, alpha=0.3)
            if r == len(rows) - 1:
                ax.set_xlabel("time [s]")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside upper right", ncols=2)
    meta = result.metadata
    ctrl = meta.get("controller", {}).get("kind", "?")
    scen = meta.get("scenario", "?")
    cites = "thesis Fig. 4.4-4.15" if scen == "thesis" else "layout of thesis Fig. 4.4-4.15"
    fig.suptitle(title or f"{ctrl} tracking, {scen} scenario ({cites})")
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
    :data:`~scara_pin.thesis.errata.EVIDENCE_Q` and joint velocities ``v`` [rad/s, rad/s, m/s]. Each
    panel names the erratum of its entry (or says there is none); where an erratum is hidden
    by the parameters (e.g. l1 = l2 for A.44-D21) the curves coincide. D entries are in
    [kg·m²], h in [N·m], θ2 in [rad].

    Parameters
    ----------
    robot : Robot, optional
        The arm; defaults to :data:`~scara_pin.thesis.parameters.GENERIC_PARAMETERS`, under which
        every erratum is visible.
    v : array_like, shape (3,)
        Joint velocities of the sweep.
    n : int
        Number of θ2 samples.
    """
    from ..thesis.parameters import GENERIC_PARAMETERS
    from ..thesis.robot import load_robot
    from ..thesis.validation import closed_form_value, pinocchio_value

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


def _wrap(label: str, width: int = 16) -> str:
    """Break a tick label into lines of at most ``width`` characters (keeping its own breaks)."""
    return "\n".join(textwrap.fill(part, width) for part in label.split("\n"))


def _scenario_title(scenarios: Sequence[str]) -> str:
    """'on the thesis scenario (thesis ch. 4, Fig. 4.5, 4.7, 4.9)' or the scenarios, cited honestly."""
    names = list(dict.fromkeys(scenarios))
    which = f"the {names[0]} scenario" if len(names) == 1 else "the " + ", ".join(names) + " scenarios"
    figs = ", Fig. 4.5, 4.7, 4.9" if names == ["thesis"] else ""
    return f"on {which} vs thesis ch. 4{figs}"


def _points(ax: Axes, values: Sequence[float], colors: Sequence[str]) -> None:
    """Values as annotated points on a log axis; exact zeros as triangles on the bottom edge.

    A value that does not exist (NaN: e.g. no sample at t ≥ 1 s in a shorter run) is written
    "n/a" on the bottom edge.
    """
    x = np.arange(len(values))
    v = np.asarray(values, dtype=np.float64)
    positive = v > 0.0
    shown = [c for c, p in zip(colors, positive, strict=True) if p]
    ax.scatter(x[positive], v[positive], c=shown, s=45, zorder=3)
    for xi, vi in zip(x[positive], v[positive], strict=True):
        ax.annotate(
            f"{vi:.2g}", (xi, vi), xytext=(6, 0), textcoords="offset points", va="center", size="small"
        )
    bottom = ax.get_xaxis_transform()  # x in data, y in axes fraction
    for xi in x[~positive]:
        zero = bool(v[xi] == 0.0)
        if zero:
            ax.plot([xi], [0.0], "v", color=colors[xi], ms=8, transform=bottom, clip_on=False, zorder=3)
        text = "0 (exact)" if zero else "n/a"
        ax.annotate(text, (xi, 0.0), xycoords=bottom, xytext=(6, 4), textcoords="offset points", size="small")


def _log_limits(ax: Axes, values: Sequence[float], extra: Sequence[float] = ()) -> None:
    data = [float(x) for x in (*values, *extra) if x > 0.0 and np.isfinite(x)]
    if data:
        ax.set_ylim(min(data) / 4.0, max(data) * 4.0)


def plot_comparison(
    results: Mapping[str, SimulationResult] | Sequence[SimulationResult], *, robot: Robot | None = None
) -> Figure:
    """Max, steady-window max and RMS position error per joint of several runs, beside the published errors.

    Reproduces the comparison of thesis ch. 4 (errors of Fig. 4.5, 4.7, 4.9 for the thesis
    scenario): the thesis TSK's 0.012, ref. [1]'s 0.1 and ref. [4]'s 0.2 are drawn as lines on
    the max-error row, compared per joint in its own unit because the thesis states none.
    Rows: max |e| over the run, max |e| for t ≥ 1 s and RMS e; columns: joints (units from
    ``robot``'s joint types, default the shipped arm). Each run is one point on a labelled
    log axis, annotated with its value, coloured by its controller (:func:`controller_color`);
    an exact zero is a triangle on the axis's bottom edge. The title names the controllers
    and scenarios. ``results`` is a mapping label -> result, or a sequence labelled by
    controller and scenario.
    """
    if isinstance(results, (str, SimulationResult)) or not isinstance(results, (Mapping, Sequence)):
        raise ParameterError(
            "results must be a mapping label -> SimulationResult or a sequence of them, "
            f"got {type(results).__name__}"
        )
    runs = list(results.values() if isinstance(results, Mapping) else results)
    if not runs:
        raise ParameterError("plot_comparison needs at least one SimulationResult")
    units = _units(robot)
    _check_results("plot_comparison", runs, robot)
    labels = _run_labels(results)
    metrics = [tracking_metrics(r) for r in runs]
    controllers = [m.controller for m in metrics]
    colors = [controller_color(c) for c in controllers]
    attrs: tuple[ErrorMetric, ...] = (
        "max_abs_position_error",
        "steady_max_abs_position_error",
        "rms_position_error",
    )
    fig = _figure(figsize=(13, 10))
    axes = fig.subplots(len(attrs), 3, sharex=True)
    for j in range(3):
        for r, attr in enumerate(attrs):
            ax, what = axes[r, j], _METRIC_LABELS[attr]
            values = [getattr(m.joints[j], attr) for m in metrics]
            ax.set_yscale("log")
            refs = [pos for pos, _ in REFERENCE_ERRORS.values()] if r == 0 else []
            _log_limits(ax, values, refs)
            _points(ax, values, colors)
            for (ref, pos), ls in zip(
                ((k, p) for k, (p, _) in REFERENCE_ERRORS.items()), ("-", "--", ":"), strict=True
            ):
                if r == 0:
                    ax.axhline(pos, color="k", lw=1.0, ls=ls, label=f"{ref}: {pos:g} ({_NO_UNIT})")
            ax.set_ylabel(f"{what} [{units[j].position}], log scale")
            ax.set_title(f"{metrics[0].joints[j].name}: {what}", fontsize="medium")
            ax.grid(True, axis="y", which="both", alpha=0.3)
            ax.set_xlim(-0.5, len(runs) - 0.2)  # room for the last point's label
        # wrapped to the width of one run's slot (a panel holds ~40 small characters)
        width = max(6, 36 // len(runs))
        axes[-1, j].set_xticks(range(len(runs)), [_wrap(lb, width) for lb in labels], fontsize="small")
    handles, names = axes[0, 0].get_legend_handles_labels()
    for c in dict.fromkeys(controllers):
        handles.append(axes[0, 0].scatter([], [], c=controller_color(c), s=45))
        names.append(c)
    fig.legend(handles, names, loc="outside lower center", ncols=4, fontsize="small")
    scenarios = [str(r.metadata.get("scenario", "?")) for r in runs]
    fig.suptitle(
        f"Tracking error per joint: {', '.join(dict.fromkeys(controllers))} "
        f"{_scenario_title(scenarios)} (0.012, {_NO_UNIT})"
    )
    return fig


def plot_error_distribution(
    batches: Mapping[str, BatchResult],
    *,
    metric: ErrorMetric = "max_abs_position_error",
    robot: Robot | None = None,
) -> Figure:
    """Distributions of a tracking metric per joint over Monte-Carlo batches, per controller.

    One box plot per batch (label -> :class:`~scara_pin.sim.batch.BatchResult`, e.g. one per
    controller over the same sampled plants) with every robot as a dot in its controller's
    colour (:func:`controller_color`; the label when the batch has no metadata), one panel per
    joint (units from ``robot``'s joint types, default the shipped arm), labelled log scale,
    and the thesis's 0.012 (ch. 4, unit not stated) as a line. ``metric`` names a field of
    :class:`~scara_pin.sim.batch.BatchMetrics`. Diverged robots (``inf``) and exact zeros (which
    a log axis cannot show) are left out of the boxes; the first are counted in the tick label,
    the second marked by a triangle on the bottom edge with their count.
    """
    from ..sim.batch import BatchResult

    if not isinstance(batches, Mapping) or not batches or metric not in _METRIC_LABELS:
        raise ParameterError(
            f"need a mapping label -> BatchResult (at least one) and a metric of {list(_METRIC_LABELS)}"
        )
    units = _units(robot)
    for b in batches.values():
        if not isinstance(b, BatchResult):
            raise ParameterError(f"batches must map labels to BatchResults, got a {type(b).__name__}")
        _three_joints("plot_error_distribution", b.joint_names, robot)
    what = _METRIC_LABELS[metric]
    fig = _figure(figsize=(13, 4.8))
    axes = fig.subplots(1, 3, sharex=True)

    def kind(label: str, b: BatchResult) -> str:
        return str(b.metadata[0].get("controller", {}).get("kind", label)) if b.metadata else label

    controllers = [kind(k, b) for k, b in batches.items()]
    scenarios = [str(b.metadata[0].get("scenario", "?")) for b in batches.values() if b.metadata]
    dead = {k: int(b.metrics.diverged.sum()) for k, b in batches.items()}
    sizes = "/".join(sorted({str(b.batch_size) for b in batches.values()}))
    for j, ax in enumerate(axes):
        data: list[Array] = []
        zeros: list[int] = []
        for b in batches.values():
            col = np.asarray(getattr(b.metrics, metric))[:, j]
            finite = col[np.isfinite(col)]
            data.append(finite[finite > 0.0])
            zeros.append(int((finite == 0.0).sum()))
        ax.boxplot(data, positions=range(len(data)), widths=0.5, showfliers=False)
        for i, d in enumerate(data):
            spread = i + np.linspace(-0.15, 0.15, d.size)  # deterministic jitter
            ax.plot(spread, d, ".", color=controller_color(controllers[i]), alpha=0.5)
        ax.axhline(_THESIS_ERROR, color="k", lw=1.0, label=f"thesis TSK: {_THESIS_ERROR:g} ({_NO_UNIT})")
        ax.set_yscale("log")
        ax.set_ylabel(f"{what} of joint {j + 1} [{units[j].position}], log scale")
        bottom = ax.get_xaxis_transform()  # x in data, y in axes fraction
        for i, n_zero in enumerate(zeros):
            if n_zero:
                color = controller_color(controllers[i])
                ax.plot([i], [0.0], "v", color=color, ms=8, transform=bottom, clip_on=False, zorder=3)
                ax.annotate(
                    f"{n_zero} × 0 (exact)",
                    (i, 0.0),
                    xycoords=bottom,
                    xytext=(6, 4),
                    textcoords="offset points",
                )
        ticks = [
            k + (f"\n{dead[k]} of {b.batch_size} diverged" if dead[k] else "") for k, b in batches.items()
        ]
        ax.set_xticks(range(len(data)), ticks, fontsize="small")
        ax.grid(True, axis="y", alpha=0.3)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center")
    where = _scenario_title(scenarios) if scenarios else "vs thesis ch. 4"
    fig.suptitle(
        f"{what} over {sizes} sampled plants per controller ({', '.join(dict.fromkeys(controllers))}) {where}"
    )
    return fig


_MAX_FIGURE_PIXELS = 2**27
"""Pixels of a saved figure at most (134 M, 0.5 GiB of RGBA): e.g. 13 × 12 in at 900 dpi."""


def figure_formats() -> tuple[str, ...]:
    """Return the suffixes :func:`save_figure` writes (matplotlib's formats), ``.png`` first.

    Raises
    ------
    MissingDependencyError
        Without matplotlib.
    """
    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError as e:
        raise MissingDependencyError("plotting needs matplotlib: pip install 'scara-pin[plot]'") from e
    return tuple(
        sorted((f".{k}" for k in FigureCanvasBase.get_supported_filetypes()), key=lambda s: (s != ".png", s))
    )


def save_figure(fig: Figure, path: str | Path, *, dpi: float = 120) -> None:
    """Write ``fig`` to ``path`` atomically (format from the suffix, PNG without one).

    ``dpi`` is the resolution in [1/inch]; the figure may have at most 2²⁷ (134 M) pixels at
    that resolution (a 13 × 12 in figure up to 900 dpi), so that a mistyped dpi fails at once
    instead of allocating gigabytes.

    Raises
    ------
    ParameterError
        If ``fig`` is not a matplotlib Figure, or ``dpi`` not a finite number > 0 or so large
        that the image would exceed the pixel bound.
    OutputPathError
        If the suffix is not a format matplotlib writes, or ``path`` is a directory or cannot
        be written (checked before drawing).
    """
    formats = figure_formats()
    try:
        from matplotlib.figure import Figure
    except ImportError as e:
        raise MissingDependencyError("plotting needs matplotlib: pip install 'scara-pin[plot]'") from e
    if not isinstance(fig, Figure):
        raise ParameterError(
            f"fig must be a matplotlib Figure (e.g. plot_tracking(...)), got {type(fig).__name__}"
        )
    if not (is_finite_number(dpi) and dpi > 0):
        raise ParameterError(f"dpi must be a finite number > 0, got {dpi!r}")
    dest = check_output_path(path, formats if Path(str(path)).suffix else (), "a figure")
    fmt = dest.suffix.lstrip(".").lower() or "png"
    width, height = fig.get_size_inches() * dpi
    if width * height > _MAX_FIGURE_PIXELS:
        raise ParameterError(
            f"dpi {dpi:g}: a {width:.0f} × {height:.0f} pixel image exceeds {_MAX_FIGURE_PIXELS} "
            "pixels; lower dpi"
        )
    atomic_write_bytes(dest, lambda fh: fig.savefig(fh, format=fmt, dpi=dpi))
