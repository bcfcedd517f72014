"""Matplotlib figures of the thesis (imported lazily; ``pip install 'scara-pin[plot]'``).

Every function returns a :class:`matplotlib.figure.Figure` with labelled axes in SI units
and a title citing the thesis figure it reproduces. Nothing is shown or saved implicitly.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from .exceptions import MissingDependencyError
from .result import SimulationResult, atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_tracking", "save_figure"]

_POS_UNITS = ("rad", "rad", "m")
_VEL_UNITS = ("rad/s", "rad/s", "m/s")


def _figure(**kwargs: Any) -> Figure:
    try:
        from matplotlib.figure import Figure
    except ImportError as e:  # pragma: no cover - exercised only without matplotlib
        raise MissingDependencyError("plotting needs matplotlib: pip install 'scara-pin[plot]'") from e
    return Figure(**kwargs)


def plot_tracking(result: SimulationResult, *, title: str | None = None) -> Figure:
    """Desired vs actual position and velocity, and their errors, for the three joints.

    The grid of thesis Fig. 4.4-4.15: rows are position tracking (Fig. 4.4, 4.6, 4.8),
    position error (4.5, 4.7, 4.9), velocity tracking (4.10, 4.12, 4.14) and velocity error
    (4.11, 4.13, 4.15); columns are joints 1-3. Desired curves are blue and actual red, as in
    the thesis.
    """
    fig = _figure(figsize=(13, 10), layout="constrained")
    axes = fig.subplots(4, 3, sharex=True)
    t = result.t
    rows = (
        ("position", result.q_d, result.q, _POS_UNITS),
        ("position error", None, result.q_d - result.q, _POS_UNITS),
        ("velocity", result.v_d, result.v, _VEL_UNITS),
        ("velocity error", None, result.v_d - result.v, _VEL_UNITS),
    )
    for r, (label, desired, actual, units) in enumerate(rows):
        for j in range(3):
            ax = axes[r, j]
            if desired is not None:
                ax.plot(t, desired[:, j], color="tab:blue", lw=1.5, label="desired")
                ax.plot(t, actual[:, j], color="tab:red", lw=1.0, ls="--", label="actual")
                ax.legend(loc="upper left", fontsize="small")
            else:
                ax.plot(t, actual[:, j], color="tab:red", lw=1.0)
                ax.axhline(0.0, color="0.6", lw=0.5)
            ax.set_ylabel(f"{label} [{units[j]}]")
            ax.grid(True, alpha=0.3)
            if r == 0:
                ax.set_title(result.joint_names[j])
            if r == 3:
                ax.set_xlabel("time [s]")
    meta = result.metadata
    ctrl = meta.get("controller", {}).get("kind", "?")
    scen = meta.get("scenario", "?")
    fig.suptitle(title or f"{ctrl} tracking, {scen} scenario (thesis Fig. 4.4-4.15)")
    return fig


def save_figure(fig: Figure, path: str | Path, *, dpi: int = 120) -> None:
    """Write ``fig`` to ``path`` atomically (format from the suffix)."""
    fmt = Path(path).suffix.lstrip(".") or "png"
    atomic_write_bytes(path, lambda fh: fig.savefig(fh, format=fmt, dpi=dpi))
