"""Write ``docs/adaptive.md`` and ``docs/adaptive.png``: hand-set, tuned, integral, adaptive.

The thesis's future work (ch. 5) side by side on a payload × link-mass-error grid of the
thesis scenario (10 s at 1 kHz): the hand-set thesis loop (:class:`FuzzyComputedTorque`,
ω = 25 rad/s), the same loop with gains tuned by :func:`scara_pin.sweep.tuning.tune_gains`, the
integral loop (``fuzzy-ct-i``) and the adaptive loop (``fuzzy-ct-adaptive``). Every number is
computed from runs made here; nothing is copied from a previous run.

The tuned gains are an input: ``--retune`` runs the tuner (≈ 40 s) and stores its result in
``docs/adaptive_tuned_gains.json`` with the call that produced it; a plain run reuses them, so
that regenerating the report stays fast (≈ 20 s). ``tests/test_adaptive_report.py`` checks
that the committed Markdown is what this script writes.

Run from anywhere: ``python scripts/make_adaptive_report.py [--out-dir DIR] [--retune]``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import scara_pin
from scara_pin.control.adaptive import AdaptiveFuzzyComputedTorque
from scara_pin.control.controllers import Controller, FuzzyComputedTorque, FuzzyGains
from scara_pin.control.factory import make_controller
from scara_pin.sim.batch import simulate_batch
from scara_pin.sim.metrics import STEADY_FROM
from scara_pin.sim.result import atomic_write_bytes
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ThesisTrajectory
from scara_pin.thesis.parameters import ScaraParameters
from scara_pin.thesis.robot import Robot, load_robot

DOCS = Path(__file__).resolve().parents[1] / "docs"
TUNED = DOCS / "adaptive_tuned_gains.json"
PAYLOADS = (0.0, 0.5, 1.0)  # extra mass on m3 [kg] (m3 = 1 kg nominal: 1.0 doubles it)
MASS_ERRORS = (-0.2, 0.0, 0.2)  # plant m1, m2 scaled by 1 + error
DURATION, NOISE, TARGET, NOISY_TARGET = 10.0, 1e-5, 1e-4, 1e-3
TUNING = {"scenario": "thesis", "budget": 300, "popsize": 3, "duration": 2.0, "seed": 0}
"""The tuner call of ``--retune`` (plants: the acceptance plant, payload 1 kg, masses +20 %)."""
LABELS = {
    "hand-set": "hand-set (fuzzy-ct)",
    "tuned": "tuned (fuzzy-ct, tune_gains)",
    "integral": "integral (fuzzy-ct-i)",
    "adaptive": "adaptive (fuzzy-ct-adaptive)",
}


def acceptance_plant() -> ScaraParameters:
    """Payload doubled (1 kg on the 1 kg m3) and link masses 20 % heavy."""
    return ScaraParameters().with_payload(1.0).with_mass_error(0.2)


def tuned_gains(retune: bool) -> tuple[FuzzyGains, dict[str, Any]]:
    """Return the tuned gains, from ``TUNED`` or (``retune``) from a fresh tuner run."""
    if retune:
        from scara_pin.sweep.tuning import tune_gains

        res = tune_gains(plants=[acceptance_plant()], **TUNING)  # type: ignore[arg-type]
        record = {
            "omega": res.omega.tolist(),
            "zeta": res.zeta.tolist(),
            "error_range": res.error_range.tolist(),
            "call": {**TUNING, "plants": "payload 1 kg, mass error +0.2"},
            "scara_pin": scara_pin.__version__,
        }
        atomic_write_bytes(TUNED, lambda fh: fh.write((json.dumps(record, indent=2) + "\n").encode()))
    record = json.loads(TUNED.read_text())
    gains = FuzzyGains.from_bandwidth(record["omega"], record["zeta"], record["error_range"])
    return gains, record


def factories(tuned: FuzzyGains) -> dict[str, Callable[[Robot], Controller]]:
    """Return the four loops, each built on the nominal arm (the controller's model of it)."""
    return {
        "hand-set": lambda nominal: FuzzyComputedTorque(nominal),
        "tuned": lambda nominal: FuzzyComputedTorque(nominal, gains=tuned),
        "integral": lambda nominal: make_controller("fuzzy-ct-i", nominal),
        "adaptive": lambda nominal: make_controller("fuzzy-ct-adaptive", nominal),
    }


def runs(nominal: Robot, make: dict[str, Callable[[Robot], Controller]]) -> dict[str, dict[str, Any]]:
    """Per loop: the grid clean and with noise (one batch each), and RK4 at the acceptance point.

    Returned per loop: ``steady``/``noisy`` (B, 3) steady max |e|, ``effort``/``noisy_effort``
    (B, 3) peak |τ| over the limit, ``theta``/``noisy_theta`` (B, 3) max |θ| over the bound
    (adaptive loop), ``t`` and ``error`` (N, 3) |e| at the acceptance point, and ``rk4``,
    ``rk4_effort``, ``rk4_theta`` (3,) there.
    """
    params = [ScaraParameters().with_payload(p).with_mass_error(m) for p in PAYLOADS for m in MASS_ERRORS]
    plants = [load_robot(params=p) for p in params]
    limits = np.array([p.effort_limit for p in params])
    at = params.index(acceptance_plant())
    out: dict[str, dict[str, Any]] = {}
    for name, build in make.items():
        row: dict[str, Any] = {}
        for case, kw in (
            ("steady", {"record": "full"}),
            ("noisy", {"record": "metrics", "noise_std": NOISE}),
        ):
            ctrl = build(nominal)
            batch = simulate_batch(plants, ctrl, ThesisTrajectory(), DURATION, **kw)  # type: ignore[arg-type]
            row[case] = batch.metrics.steady_max_abs_position_error
            row["effort" if case == "steady" else "noisy_effort"] = batch.metrics.max_abs_torque / limits
            if case == "steady":
                assert batch.q is not None and batch.q_d is not None
                row["t"], row["error"] = batch.t, np.abs(batch.q_d - batch.q[at])
                row["integrator"] = str(batch.metadata[0]["integrator"])
            if isinstance(ctrl, AdaptiveFuzzyComputedTorque):
                lo, hi = ctrl.parameter_range
                row["theta" if case == "steady" else "noisy_theta"] = (
                    np.maximum(-lo, hi).max(axis=-1) / ctrl.bound
                )
        ctrl = build(nominal)
        plant = plants[at]
        run = simulate(plant, ctrl, ThesisTrajectory(), DURATION, integrator="rk4")
        row["rk4"] = np.abs(run.q_d - run.q)[run.t >= STEADY_FROM].max(axis=0)
        row["rk4_effort"] = np.abs(run.tau).max(axis=0) / plant.effort_limit
        if isinstance(ctrl, AdaptiveFuzzyComputedTorque):
            lo, hi = ctrl.parameter_range
            row["rk4_theta"] = np.maximum(-lo, hi).max(axis=-1) / ctrl.bound
            early = build(nominal)  # the same run stopped at t = STEADY_FROM: where the peak came
            simulate(plant, early, ThesisTrajectory(), STEADY_FROM, integrator="rk4")
            lo, hi = early.parameter_range  # type: ignore[attr-defined]
            row["early_theta"] = np.maximum(-lo, hi).max(axis=-1) / early.bound  # type: ignore[attr-defined]
        out[name] = row
    return out


def _e(x: float) -> str:
    return f"{x:.1e}"


def _joints(v: np.ndarray) -> str:
    return ", ".join(_e(x) for x in v)


def markdown(res: dict[str, dict[str, Any]], tuned: dict[str, Any]) -> str:
    """Return the report text."""
    n = len(PAYLOADS) * len(MASS_ERRORS)
    at = [(p, m) for p in PAYLOADS for m in MASS_ERRORS].index((1.0, 0.2))
    step = f"the default `{res['hand-set']['integrator']}` plant step at 1 ms"
    lines = [
        "# Integral action and adaptive TSK control (the thesis's future work)",
        "",
        "<!-- Generated by scripts/make_adaptive_report.py; do not edit by hand. -->",
        "",
        "Thesis ch. 5 recommends adaptive fuzzy control. Four loops on the thesis scenario "
        f"(§1.5, Fig. 4.4-4.15; {DURATION:g} s, 1 kHz control, {step} unless stated; the "
        "amplitude, frequency, ramp rate, duration and control rate are assumptions, as are the "
        "plant's masses, drives and friction: `scara_pin.report.assumptions`), the controller's "
        "model nominal, the plant off:",
        "",
        "- **hand-set**: the thesis loop, `FuzzyComputedTorque`, ω = 25 rad/s, ζ = 1 "
        "(an assumption: the thesis prints no gains);",
        f"- **tuned**: the same loop with G1-G9 from `tune_gains` (ω = "
        f"{', '.join(f'{w:.3g}' for w in tuned['omega'])} rad/s, ζ = "
        f"{', '.join(f'{z:.3g}' for z in tuned['zeta'])}; call `{json.dumps(tuned['call'])}`);",
        "- **integral**: `fuzzy-ct-i`, + K_i ∫e dt with conditional-integration anti-windup, "
        "triple pole at 22 rad/s (a design choice);",
        "- **adaptive**: `fuzzy-ct-adaptive`, + a 3 × 3-rule TSK compensator per joint on "
        "(q̈_d, q̇_d) whose consequents adapt by θ̇ = Proj(γ ξ s), s = ė + Λ e (Slotine & Li 1987; "
        "Wang 1993), box |θ| ≤ 20 % of the effort limit (a design choice).",
        "",
        "Both new loops take the sign of the dry-friction compensation from a leading reference "
        "speed (q̇_d, resp. q̇_d + Λ e) so that a joint reversing its motion breaks away at "
        "once instead of sticking (see `scara_pin.control.adaptive`).",
        "",
        f"## Payload × link-mass-error grid ({n} plants)",
        "",
        f"Payload {', '.join(f'{p:g}' for p in PAYLOADS)} kg added to the end-effector mass "
        "m3 (1 kg, an assumption); "
        f"link masses m1, m2 × (1 + δ), δ = {', '.join(f'{m:+.0%}' for m in MASS_ERRORS)}. "
        f"Worst case over the grid of the steady max |e| (t ≥ {STEADY_FROM:g} s) per joint "
        f"(joints 1, 2 in rad, joint 3 in m), without and with {NOISE:g} position noise, and of "
        "the peak effort over the limit:",
        "",
        f"| loop | steady max \\|e\\| | with noise {NOISE:g} | peak \\|τ\\| / limit | plants with every "
        f"joint ≤ {TARGET:g} |",
        "|---|---|---|---|---|",
    ]
    for name, r in res.items():
        passed = int(np.all(r["steady"] <= TARGET, axis=1).sum())
        effort = max(r["effort"].max(), r["noisy_effort"].max())
        lines.append(
            f"| {LABELS[name]} | {_joints(r['steady'].max(axis=0))} | {_joints(r['noisy'].max(axis=0))} "
            f"| {effort:.2f} | {passed} of {n} |"
        )
    lines += [
        "",
        "## Acceptance point: payload doubled, link masses +20 %",
        "",
        f"Steady max |e| (t ≥ {STEADY_FROM:g} s) per joint with the default step, with RK4 at 1 ms "
        f"and with {NOISE:g} position noise (default step); target ≤ {TARGET:g} "
        f"({NOISY_TARGET:g} with noise) on every joint, no saturation, adaptive parameters inside "
        "their box:",
        "",
        "| loop | default step | RK4 | noise | peak \\|τ\\| / limit | max \\|θ\\| / bound | meets it |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, r in res.items():
        effort = max(
            float(r["effort"][at].max()), float(r["noisy_effort"][at].max()), float(r["rk4_effort"].max())
        )
        adaptive = "theta" in r
        theta = (
            max(float(r["theta"][at].max()), float(r["noisy_theta"][at].max()), float(r["rk4_theta"].max()))
            if adaptive
            else 0.0
        )
        ok = (
            bool(np.all(r["steady"][at] <= TARGET) and np.all(r["rk4"] <= TARGET))
            and bool(np.all(r["noisy"][at] <= NOISY_TARGET))
            and effort < 1.0
            and theta <= 1.0
        )
        lines.append(
            f"| {LABELS[name]} | {_joints(r['steady'][at])} | {_joints(r['rk4'])} | "
            f"{_joints(r['noisy'][at])} | {effort:.2f} | {f'{theta:.2f}' if adaptive else '-'} | "
            f"{'yes' if ok else 'no'} |"
        )
    early = res["adaptive"]["early_theta"]
    lines += [
        "",
        "The adaptive parameters stay inside their box by construction (projection); the θ "
        "column shows how close they came, 1.00 meaning the projection acted. Over the first "
        f"{STEADY_FROM:g} s of the RK4 run alone max |θ| / bound is already "
        f"{', '.join(f'{x:.2f}' for x in early)} per joint: the peak comes from the start-up "
        "transient, where the arm starts at rest while q̇_d(0) = 0.5 rad/s.",
        "",
        "![Steady error over the grid and error histories at the acceptance point](adaptive.png)",
        "",
        "Regenerate with `python scripts/make_adaptive_report.py` (`--retune` reruns the tuner).",
    ]
    return "\n".join(lines) + "\n"


def figure(res: dict[str, dict[str, Any]], path: Path) -> None:
    """Heat maps of the worst-joint steady error over the grid; |e_2|, |e_3| histories."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    from scara_pin.report.plotting import save_figure

    fig = plt.figure(figsize=(13, 7.5), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=(1.0, 1.1))
    axes = top.subplots(1, len(res))
    norm = LogNorm(1e-6, 1e-2)
    image = None
    for ax, (name, g) in zip(axes, res.items(), strict=True):
        worst = g["steady"].max(axis=1).reshape(len(PAYLOADS), len(MASS_ERRORS))
        image = ax.imshow(worst, norm=norm, cmap="viridis", origin="lower")
        for (i, j), v in np.ndenumerate(worst):
            ax.text(j, i, f"{v:.0e}", ha="center", va="center", color="w" if v < 1e-4 else "k", fontsize=8)
        ax.set_xticks(range(len(MASS_ERRORS)), [f"{m:+.0%}" for m in MASS_ERRORS])
        ax.set_yticks(range(len(PAYLOADS)), [f"{p:g}" for p in PAYLOADS])
        ax.set_xlabel("link-mass error of m1, m2 [-]")
        ax.set_ylabel("payload on m3 [kg]")
        ax.set_title(LABELS[name], fontsize=10)
    top.colorbar(image, ax=axes, label=f"steady max |e| over joints, t ≥ {STEADY_FROM:g} s [rad or m]")
    ax2, ax3 = bottom.subplots(1, 2)
    for name, r in res.items():
        for ax, j in ((ax2, 1), (ax3, 2)):
            ax.semilogy(r["t"], np.maximum(r["error"][:, j], 1e-12), label=LABELS[name], lw=1.0)
    for ax, unit, j in ((ax2, "rad", 2), (ax3, "m", 3)):
        ax.axhline(TARGET, color="k", ls="--", lw=0.8)
        ax.set_ylim(1e-9, 3e-2)
        ax.set_xlabel("time t [s]")
        ax.set_ylabel(f"|e_{j}| [{unit}]")
        ax.set_title(f"joint {j}, payload 1 kg, masses +20 %", fontsize=10)
    ax3.legend(fontsize=8, loc="upper right")
    save_figure(fig, path, dpi=80)
    plt.close(fig)


def main(argv: list[str]) -> int:
    """Run the loops and write the report and its figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", type=Path, default=DOCS, help="where to write adaptive.md/.png")
    parser.add_argument("--retune", action="store_true", help="rerun the tuner and store its gains")
    args = parser.parse_args(argv)
    gains, record = tuned_gains(args.retune)
    nominal = load_robot()
    make = factories(gains)
    res = runs(nominal, make)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    md = args.out_dir / "adaptive.md"
    atomic_write_bytes(md, lambda fh: fh.write(markdown(res, record).encode()))
    figure(res, args.out_dir / "adaptive.png")
    print(f"wrote {md} and {args.out_dir / 'adaptive.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
