"""Write ``docs/thesis_tracking.png``, the tracking figure embedded in README.

The thesis reproduction of ``scara-pin track`` (fuzzy computed torque, thesis scenario,
10 s at 1 kHz) drawn as the thesis Fig. 4.4-4.15 grid by :func:`scara_pin.report.plotting.plot_tracking`,
whose log-scale |e| row shows the steady-state error (t ≥ 1 s) the README quotes.
Run from anywhere: ``python scripts/make_readme_figure.py [OUT.png]``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import scara_pin
from scara_pin.control.controllers import FuzzyComputedTorque
from scara_pin.report.plotting import plot_tracking, save_figure
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ThesisTrajectory

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "docs" / "thesis_tracking.png"
DPI = 80
"""Raster resolution: the 13 in x 12 in figure becomes 1040 x 960 px."""


def figure() -> tuple[Any, Any]:
    """Simulate the thesis run; return it and its tracking figure."""
    robot = scara_pin.load_robot()
    result = simulate(robot, FuzzyComputedTorque(robot), ThesisTrajectory(), 10.0)
    return result, plot_tracking(result, robot=robot)


def main(argv: list[str]) -> int:
    """Write the figure to ``argv[0]`` (default ``docs/``)."""
    out = Path(argv[0]) if argv else DEFAULT_OUT
    save_figure(figure()[1], out, dpi=DPI)
    print(f"wrote {out} ({out.stat().st_size / 1024:.0f} KB)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
