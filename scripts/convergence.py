"""Step-halving table and reference comparison of the stepping engine (thesis scenario).

    python scripts/convergence.py [--quick]

For ``fuzzy-ct`` it prints max |e| and max |e| for t ≥ 1 s per joint for each integrator at
dt = 1, 0.5, 0.25 ms (the controller at 1 kHz), on the thesis scenario and on the
point-to-point move (whose steady errors sit on the dry-friction stiction floor, the hardest
case for a low-order scheme), next to the reference of :func:`scara_pin.sim.reference.simulate_reference`
(SciPy DOP853, rtol 1e-10, the same zero-order hold and friction events); then, for every
controller, the default settings against the reference with the 2 % criterion. Exit 1 when a
default run is not converged.
"""

from __future__ import annotations

import argparse
import sys
import time

from scara_pin import load_robot
from scara_pin.control.factory import CONTROLLERS, make_controller
from scara_pin.sim.batch import DEFAULT_DT, DEFAULT_INTEGRATOR
from scara_pin.sim.metrics import tracking_metrics
from scara_pin.sim.reference import CONVERGED_REL, agreement, simulate_reference
from scara_pin.sim.simulation import simulate
from scara_pin.sim.stepping import INTEGRATORS
from scara_pin.sim.trajectory import scenario

UNITS = ("rad", "rad", "m")


def row(label: str, metrics, reference=None) -> str:  # type: ignore[no-untyped-def]
    """One table row: max |e| and t ≥ 1 s per joint, with the relative deviation from ``reference``."""
    cells = []
    for i, j in enumerate(metrics.joints):
        for value, ref in (
            (
                j.max_abs_position_error,
                None if reference is None else reference.joints[i].max_abs_position_error,
            ),
            (
                j.steady_max_abs_position_error,
                None if reference is None else reference.joints[i].steady_max_abs_position_error,
            ),
        ):
            dev = "" if ref is None else f" ({(value - ref) / ref:+.1e})"
            cells.append(f"{value:.4e}{dev}")
    return f"{label:<22}" + "  ".join(f"{c:>22}" for c in cells)


def main() -> int:
    """Print the tables; return 1 if a default run misses the 2 % criterion."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="2 s runs instead of 10 s")
    args = ap.parse_args()
    duration = 2.0 if args.quick else 10.0
    plant, nominal = load_robot(), load_robot()
    head = "".join(f"{f'{m} j{i + 1} [{u}]':>24}" for i, u in enumerate(UNITS) for m in ("max|e|", "t≥1s"))
    for name in ("thesis", "p2p"):
        traj = scenario(name)
        print(
            f"fuzzy-ct, {name} scenario, {duration:g} s, controller at 1 kHz; "
            "(relative deviation from the reference)"
        )
        print(f"{'integration':<22}{head}")
        t0 = time.perf_counter()
        ref = tracking_metrics(
            simulate_reference(plant, make_controller("fuzzy-ct", nominal), traj, duration)
        )
        print(row(f"reference DOP853 ({time.perf_counter() - t0:.0f} s)", ref))
        for integrator in INTEGRATORS:
            for dt in (1e-3, 5e-4, 2.5e-4):
                run = simulate(
                    plant, make_controller("fuzzy-ct", nominal), traj, duration, dt, integrator=integrator
                )  # type: ignore[arg-type]
                print(row(f"{integrator} dt={dt * 1e3:g} ms", tracking_metrics(run), ref))
        print()
    traj = scenario("thesis")
    print(
        f"default ({DEFAULT_INTEGRATOR}, dt = {DEFAULT_DT * 1e3:g} ms) vs reference, every controller: "
        f"converged = within {CONVERGED_REL:.0%} or 1e-7 absolute"
    )
    failed = 0
    for name in CONTROLLERS:
        ctrl_ref = tracking_metrics(simulate_reference(plant, make_controller(name, nominal), traj, duration))
        run = tracking_metrics(simulate(plant, make_controller(name, nominal), traj, duration))
        checks = agreement(run, ctrl_ref)
        worst = max(checks, key=lambda c: c.deviation / max(abs(c.reference), 1e-300))
        ok = all(c.converged for c in checks)
        failed += not ok
        print(
            f"  {name:<10} {'converged' if ok else 'NOT CONVERGED':<14} worst: {worst.joint} {worst.metric} "
            f"{worst.value:.6e} vs {worst.reference:.6e} "
            f"({(worst.value - worst.reference) / worst.reference:+.2e})"
        )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
