"""Generate ``docs/reproduction.md``, its figures and README's "Reproducing the thesis" block.

Every number is computed here, from runs this script makes (nothing is copied from a previous
run), so regenerating after an engine change updates the whole report::

    python scripts/make_reproduction.py            # rewrite the report, figures and README block
    python scripts/make_reproduction.py --check    # exit 1 if the report or README block is stale

``tests/test_reproduction.py`` runs :func:`render` and compares it with the files (slow).
All runs use the full assumed duration (10 s at 1 kHz); no window is shortened.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from scara_pin.control.controllers import FuzzyComputedTorque, FuzzyPD
from scara_pin.report.assumptions import DEFAULT_DURATION, REGISTRY
from scara_pin.report.reproduction import (
    CONTROLLER_NAMES,
    REALISTIC_MISMATCH,
    SENSOR_NOISE,
    THESIS_BOUND,
    Case,
    Outcome,
    SensitivityMap,
    fis_linearity,
    headline_rows,
    mismatched,
    other_scenarios,
    plot_sensitivity,
    run_cases,
    sensitivity_maps,
    visited_linearity,
)
from scara_pin.sim.metrics import REFERENCE_ERRORS, STEADY_FROM
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ThesisTrajectory
from scara_pin.thesis.parameters import ScaraParameters

REPO = Path(__file__).resolve().parents[1]
REPORT = REPO / "docs" / "reproduction.md"
FIGURES = {
    0: REPO / "docs" / "reproduction" / "sensitivity_joint1.png",
    1: REPO / "docs" / "reproduction" / "sensitivity_joint2.png",
    2: REPO / "docs" / "reproduction" / "sensitivity_joint3.png",
}
UNITS = ("rad", "rad", "m")
_P = ScaraParameters()
STROKE = _P.position_upper[2] - _P.position_lower[2]
"""Travel of the prismatic joint [m]."""
BLOCK = "reproduction"


def e(x: float) -> str:
    """Format a number for the report: 3 significant digits, exponent form."""
    if not np.isfinite(x):
        return "∞"
    return f"{x:.2e}"


def joints(values: Any) -> str:
    """Per-joint values with units: 'j1 [rad] / j2 [rad] / j3 [m]' style."""
    return " / ".join(f"{e(v)} {u}" for v, u in zip(values, UNITS, strict=True))


def verdict(o: Outcome) -> str:
    """Return "yes" if ``o`` keeps every joint within the thesis bound, else a bold "no"."""
    return "yes" if o.holds() else "**no**"


def headline_table(out: dict[tuple[str, str], Outcome], cases: Sequence[Case]) -> str:
    """Return the Markdown headline table: one row per case and controller."""
    head = (
        "| case | controller | max\\|e\\| whole run: j1 [rad], j2 [rad], j3 [m] | max\\|e\\| t ≥ 1 s: j1, "
        "j2, j3 "
        "| max\\|ė1\\| [rad/s] | max\\|τ\\|/limit | ≤ 0.012 whole run |\n|---|---|---|---|---:|---:|---|\n"
    )
    rows = []
    for c in cases:
        for name in CONTROLLER_NAMES:
            o = out[(c.label, name)]
            rows.append(
                f"| {c.label} | `{name}` | {', '.join(map(e, o.whole))} | {', '.join(map(e, o.steady))} "
                f"| {e(o.velocity[0])} | {o.effort:.2f} | {verdict(o)} |"
            )
    return head + "\n".join(rows) + "\n"


def map_table(m: SensitivityMap) -> str:
    """Return the Markdown table of one sensitivity map (every joint, both windows)."""
    head = (
        f"| {m.axis.label} | fuzzy-ct whole: j1 [rad], j2 [rad], j3 [m] | fuzzy-ct t ≥ 1 s: j1, j2, j3 "
        "| ct-pd whole: j1, j2, j3 | ct-pd t ≥ 1 s: j1, j2, j3 | ≤ 0.012 (fuzzy-ct / ct-pd) "
        "| Δ whole, worst joint |\n|---:|---|---|---|---|---|---:|\n"
    )
    ok_f, ok_c = m.holds("fuzzy-ct"), m.holds("ct-pd")
    rows = []
    for i, x in enumerate(m.axis.values):
        cells = [", ".join(map(e, a[c, i])) for c in range(2) for a in (m.whole, m.steady)]
        mark = f"{'yes' if ok_f[i] else '**no**'} / {'yes' if ok_c[i] else '**no**'}"
        r, j = worst_difference(m.whole[0, i], m.whole[1, i])
        delta = f"{100 * r:.0f} % (j{j + 1})" if np.isfinite(r) else "∞"
        rows.append(f"| {x:g} | " + " | ".join(cells) + f" | {mark} | {delta} |")
    return head + "\n".join(rows) + "\n"


def region(m: SensitivityMap, controller: str = "fuzzy-ct") -> str:
    """Describe the grid values of ``m`` where ``controller`` keeps every joint ≤ 0.012."""
    ok = m.holds(controller)
    found = re.search(r"\[([^\]]+)\]$", m.axis.label)
    unit = f" {found.group(1)}" if found and found.group(1) != "-" else ""
    vals = [f"{x:g}" for x, good in zip(m.axis.values, ok, strict=True) if good]
    bad = [f"{x:g}" for x, good in zip(m.axis.values, ok, strict=True) if not good]
    if not bad:
        return f"holds at every grid value ({', '.join(vals)}{unit})"
    if not vals:
        return f"fails at every grid value ({', '.join(bad)}{unit})"
    return f"holds at {', '.join(vals)}{unit}; fails at {', '.join(bad)}{unit}"


def response_time(result: Any, joint: int = 0, level: float = 1e-3) -> float:
    """First time after which |e| stays below ``level`` [s]."""
    err = np.abs(result.q_d[:, joint] - result.q[:, joint])
    above = np.nonzero(err >= level)[0]
    return float(result.t[above[-1] + 1]) if above.size else 0.0


def differences() -> tuple[dict[tuple[str, str], Outcome], tuple[Case, ...]]:
    """Run the fuzzy loops and their linear twins where they may differ."""
    nominal = ScaraParameters()
    noisy = np.array(SENSOR_NOISE) * 10
    cases = (
        Case("nominal, at rest", nominal),
        Case("nominal, on the trajectory", nominal, on_trajectory=True),
        Case(
            "initial error 0.2 rad, 0.2 rad, 0.02 m", nominal, on_trajectory=True, q_offset=(0.2, 0.2, 0.02)
        ),
        Case("payload +4 kg (TSK saturates)", nominal.with_payload(4.0)),
        Case("realistic mismatch, noise ×10", mismatched(nominal), noise=noisy),
    )
    return run_cases(cases, ("fuzzy-ct", "ct-pd", "fuzzy-pd", "pd twin of fuzzy-pd")), cases


MEASURABLE = 0.05
"""Relative difference above which two runs count as measurably different."""


def differs(a: Outcome, b: Outcome) -> bool:
    """Return True if a joint's max |e| (whole run or t ≥ 1 s) differs by more than :data:`MEASURABLE`."""
    for x, y in ((a.whole, b.whole), (a.steady, b.steady)):
        big = (np.abs(x) > 1e-9) | (np.abs(y) > 1e-9)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.abs(x - y) / np.maximum(np.abs(y), 1e-300)
        if np.any(big & ~(r <= MEASURABLE)):
            return True
    return False


def worst_difference(f: Any, c: Any) -> tuple[float, int]:
    """Largest relative difference of ``f`` from ``c`` over the joints (values above 1e-9) and its joint."""
    best, joint = 0.0, 0
    for j in range(3):
        if max(f[j], c[j]) > 1e-9:
            r = abs(f[j] - c[j]) / c[j] if c[j] > 0 and np.isfinite(f[j] - c[j]) else np.inf
            if r > best:
                best, joint = r, j
    return best, joint


def map_differences(maps: dict[str, SensitivityMap]) -> str:
    """Summarise where fuzzy-ct and ct-pd differ by more than :data:`MEASURABLE` (whole run)."""
    points = [(m, i) for m in maps.values() for i in range(len(m.axis.values))]
    diffs = [(worst_difference(m.whole[0, i], m.whole[1, i]), m, i) for m, i in points]
    over = [d for d in diffs if d[0][0] > MEASURABLE]
    if not over:
        return f"none of the {len(points)} grid points"
    (r, j), m, i = max(over, key=lambda d: d[0][0])
    return (
        f"{len(over)} of {len(points)} grid points; the largest, {100 * r:.0f} %, at "
        f"{m.axis.label} = {m.axis.values[i]:g} (joint {j + 1}: {e(m.whole[0, i, j])} vs "
        f"{e(m.whole[1, i, j])} {UNITS[j]})"
    )


def rel(a: float, b: float) -> str:
    """Format the relative difference of ``a`` from ``b``, or "-" if undefined."""
    if not (np.isfinite(a) and np.isfinite(b)) or b == 0:
        return "-"
    return f"{100 * (a - b) / b:+.1f} %"


def render() -> tuple[str, str, dict[str, SensitivityMap]]:
    """Run everything; return the report, the README block and the maps (for the figures)."""
    traj = ThesisTrajectory()
    cases = headline_rows()
    out = run_cases(cases, CONTROLLER_NAMES)
    maps = sensitivity_maps()
    nominal = out[("nominal plant, at rest", "fuzzy-ct")]
    nominal_ct = out[("nominal plant, at rest", "ct-pd")]
    on_traj = out[("nominal plant, on the trajectory", "fuzzy-ct")]
    real = out[("realistic mismatch, at rest", "fuzzy-ct")]

    from scara_pin import load_robot

    robot = load_robot()
    controller = FuzzyComputedTorque(robot)
    full = simulate(robot, controller, traj, DEFAULT_DURATION)
    t_resp = response_time(full)
    lin_u = fis_linearity()
    lin_run = visited_linearity(full, controller.gains)
    big = simulate(
        robot,
        FuzzyComputedTorque(robot),
        traj,
        DEFAULT_DURATION,
        q0=traj(0.0)[0] + (0.2, 0.2, 0.02),
        v0=traj(0.0)[1],
    )
    lin_big = visited_linearity(big, controller.gains)
    pd_run = simulate(robot, FuzzyPD(gravity_nominal=robot), traj, DEFAULT_DURATION)
    lin_pd = visited_linearity(pd_run, FuzzyPD().gains)
    others = other_scenarios()
    diff, diff_cases = differences()

    fuzzy_max = max(float(m.whole[0].max()) for m in maps.values())
    worst = max(maps.values(), key=lambda m: float(m.whole[0].max()))
    r1, r4 = REFERENCE_ERRORS["ref. [1] ANNIT2FL"][0], REFERENCE_ERRORS["ref. [4] fuzzy position control"]
    over_r1 = [
        f"{m.axis.label} = {x:g}"
        for m in maps.values()
        for i, x in enumerate(m.axis.values)
        if m.whole[0, i].max() > r1
    ]
    mis = ", ".join(f"{k.replace('_', ' ')} ×{v:g}" for k, v in REALISTIC_MISMATCH.items())

    L: list[str] = []
    L += [
        "# Reproducing the thesis: what holds, where, and on which assumptions",
        "",
        "*Generated by `python scripts/make_reproduction.py` from runs it makes on the Pinocchio plant "
        "(nothing is copied from earlier runs); `tests/test_reproduction.py` keeps this file in sync. "
        f"Every run lasts the assumed {DEFAULT_DURATION:g} s at 1 kHz; no window is shortened.*",
        "",
        'The thesis reports one number: the tracking error is "0.012" at most (§4.3), with no unit, joint, '
        "time window, initial state, trajectory amplitude or frequency, duration, sample rate, gains, "
        "membership shapes or plant parameters. Every value this package needs beyond the thesis is an "
        "assumption, listed at the end (`scara_pin.report.assumptions.REGISTRY`; "
        "`scara-pin track --json` prints it). "
        "Errors are per joint in rad, rad, m; whole-run maxima always stand next to the t ≥ "
        f"{STEADY_FROM:g} s ones.",
        "",
        "## The thesis's claims",
        "",
        "| what the thesis claims | command | our value | depends on | holds? |",
        "|---|---|---|---|---|",
        f'| error "0.012" at most (§4.3) | `scara-pin track` | whole run {joints(nominal.whole)}; '
        f"t ≥ 1 s {joints(nominal.steady)} | `start_state`, `gains.fuzzy-ct.bandwidth`, "
        "`scenario.amplitude`, "
        f"`scenario.frequency`, `plant` | {'yes' if nominal.holds() else 'no'} on the nominal plant at rest; "
        f"with realistic mismatch whole run {joints(real.whole)} ({'yes' if real.holds() else 'no'}); "
        "see the maps below for where it breaks |",
    ]
    for j in range(3):
        L.append(
            f'| Fig. 4.{4 + 2 * j}/4.{5 + 2 * j}: joint {j + 1} position tracks "accurately, with very small '
            'tracking error" | `scara-pin track --plot thesis_tracking.png` | max\\|e\\| whole run '
            f"{e(nominal.whole[j])} {UNITS[j]}, t ≥ 1 s {e(nominal.steady[j])} {UNITS[j]} | `start_state`, "
            f"`scenario.*`, `gains.fuzzy-ct` | {'yes' if nominal.whole[j] <= THESIS_BOUND else 'no'} "
            "(≤ 0.012); the whole-run maximum is the start-up transient |"
        )
    for j in range(3):
        ok = nominal.velocity[j] <= r4[1]
        L.append(
            f'| Fig. 4.{10 + 2 * j}/4.{11 + 2 * j}: joint {j + 1} velocity error "very small" | same | '
            f"max\\|ė\\| whole run {e(nominal.velocity[j])} {UNITS[j]}/s; on the trajectory "
            f"{e(on_traj.velocity[j])} {UNITS[j]}/s | `start_state` | "
            + f"≤ 0.1 (ref. [4]'s velocity error as yardstick): at rest {'yes' if ok else 'no'}, "
            "on the trajectory "
            f"{'yes' if on_traj.velocity[j] <= r4[1] else 'no'}; at rest the maximum is q̇_d(0), the robot "
            "starts still |"
        )
    L += [
        f'| "fast response and small errors for different desired trajectory functions" (ch. 5) | '
        f"`scara-pin track --scenario circle`, `--scenario p2p` | joint 1 within 1e-3 rad after {t_resp:.3f} "
        "s; "
        f"circle whole run {joints(others['circle'].whole)}; p2p {joints(others['p2p'].whole)} | "
        "`gains.fuzzy-ct` | "
        f"{'yes' if others['circle'].holds() and others['p2p'].holds() else 'partly'} (≤ 0.012 on both) |",
        "| better than ref. [1] (ANNIT2FL, error 0.1) | `scara-pin track --compare` | largest fuzzy-ct "
        "whole-run "
        f"error over every map point {e(fuzzy_max)} ({worst.axis.label}) | all of the above | "
        + ("yes at every map point |" if not over_r1 else f"not at {'; '.join(over_r1)} |"),
        f"| better than ref. [4] (position 0.2, velocity 0.1) | `scara-pin track --compare` | position "
        f"{e(nominal.whole.max())}; velocity {e(nominal.velocity.max())} at rest, "
        f"{e(on_traj.velocity.max())} on "
        f"the trajectory | `start_state` | position {'yes' if nominal.whole.max() <= r4[0] else 'no'}; "
        f"velocity at rest {'yes' if nominal.velocity.max() <= r4[1] else 'no (the start-up step)'}, "
        f"on the trajectory {'yes' if on_traj.velocity.max() <= r4[1] else 'no'} |",
        '| ref. [5]\'s NFC error "unacceptable" | - | - | - | not testable: the thesis gives no number |',
        "",
        "## Headline table: nominal and mismatched plants, every controller and reading",
        "",
        f"The controller's model is always the nominal arm. *Realistic mismatch* (an assumption, "
        f"`scara_pin.report.reproduction.REALISTIC_MISMATCH`): {mis}. Sensor noise (std): positions "
        f"{SENSOR_NOISE[0]} rad, rad, m, velocities {SENSOR_NOISE[1]} rad/s, rad/s, m/s. The readings "
        "`fuzzy-ct velocity`, `fuzzy-ct position`, `fuzzy-ct degrees` take the FLC output as a velocity or "
        "position correction, or its inputs in degrees (§3.3.6.2(a); `scara_pin.control.readings`), with the "
        "same small-signal dynamics as `fuzzy-ct`. `pd twin of fuzzy-pd` is a PD with `fuzzy-pd`'s "
        "small-signal "
        "gains.",
        "",
        headline_table(out, cases),
        "## How far the claim holds: sensitivity maps",
        "",
        "One assumption varied at a time, the others at their defaults; robots start at rest at q_d(0) "
        "except on the start-state axis; the plant axes change the plant only. One figure per joint "
        "(`docs/reproduction/sensitivity_joint{1,2,3}.png`): solid whole run, dashed t ≥ 1 s; green where "
        "fuzzy-ct keeps that joint ≤ 0.012 over the whole run (the tables mark where every joint does).",
        "",
        *(
            f"![max |e{j + 1}| against each assumption](reproduction/{path.name})\n"
            for j, path in FIGURES.items()
        ),
    ]
    for m in maps.values():
        L += [
            f"### {m.axis.label}",
            "",
            f"fuzzy-ct: {region(m)}; ct-pd: {region(m, 'ct-pd')}.",
            "",
            map_table(m),
        ]
        if np.any(m.whole[:, :, 2] > STROKE):
            L += [
                f"Joint-3 errors above its {STROKE:g} m travel mean the quill fell: the saturated fuzzy "
                "correction "
                "cannot hold the extra weight, and today's plant has no end stops.",
                "",
            ]
    L += [
        "## What the fuzzy part buys",
        "",
        "The thesis FIS (Table 3.1, evenly spaced terms, assumed consequents) against its least-squares "
        "plane u ≈ a x1 + b x2 + c (inputs in universe units):",
        "",
        "| points | max \\|surface - plane\\| | RMS | max \\|u\\| | max residual / max \\|u\\| | inputs at "
        "the universe edge |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for label, lin in (
        ("whole universe [-90, 90]², 181 × 181 grid", lin_u),
        ("visited by fuzzy-ct, nominal run at rest (joints 1-2)", lin_run),
        ("visited by fuzzy-ct, initial error 0.2 rad", lin_big),
        ("visited by fuzzy-pd, nominal run at rest", lin_pd),
    ):
        L.append(
            f"| {label} | {e(lin.max_residual)} | {e(lin.rms_residual)} | {e(lin.output_range)} | "
            f"{100 * lin.relative_max:.1f} % | {100 * lin.saturated_fraction:.2f} % |"
        )
    L += [
        "",
        "Runs where the fuzzy loops and their linear twins (same small-signal gains) may differ; "
        "max |e| of joints 1 [rad] and 3 [m], whole run and t ≥ 1 s; Δ: relative difference of the fuzzy "
        "loop from its twin, joint 1 (`-` where both are below 1e-9):",
        "",
    ]
    measurable: dict[str, list[str]] = {"fuzzy-ct": [], "fuzzy-pd": []}
    for fuzzy, twin in (("fuzzy-ct", "ct-pd"), ("fuzzy-pd", "pd twin of fuzzy-pd")):
        L += [
            f"| case | `{fuzzy}` whole | `{fuzzy}` t ≥ 1 s | `{twin}` whole | `{twin}` t ≥ 1 s | Δ whole | Δ "
            "t ≥ 1 s |",
            "|---|---|---|---|---|---:|---:|",
        ]
        for c in diff_cases:
            a, b = diff[(c.label, fuzzy)], diff[(c.label, twin)]
            L.append(
                f"| {c.label} | {e(a.whole[0])}, {e(a.whole[2])} | {e(a.steady[0])}, {e(a.steady[2])} | "
                f"{e(b.whole[0])}, {e(b.whole[2])} | {e(b.steady[0])}, {e(b.steady[2])} | "
                f"{rel(a.whole[0], b.whole[0])} | {rel(a.steady[0], b.steady[0])} |"
            )
            if differs(a, b):
                measurable[fuzzy].append(c.label)
        L.append("")
    d_nom = abs(nominal.whole[0] - nominal_ct.whole[0]) / nominal_ct.whole[0]
    same = [c.label for c in diff_cases if c.label not in measurable["fuzzy-ct"]]
    L += [
        f"**Finding.** Over the universe the thesis FIS departs from its best plane by up to "
        f"{100 * lin_u.relative_max:.0f} % of its output range; over the region a nominal `fuzzy-ct` run "
        "visits, "
        f"by {100 * lin_run.relative_max:.0f} % (RMS {e(lin_run.rms_residual)} of "
        f"{e(lin_run.output_range)}). "
        f"On the nominal run `fuzzy-ct` and `ct-pd` differ by {100 * d_nom:.1f} % in the whole-run maximum "
        "and "
        f"by {rel(nominal.steady[0], nominal_ct.steady[0])} after t = 1 s. Differences above "
        f"{100 * MEASURABLE:.0f} % on any joint and window (either value above 1e-9): `fuzzy-ct` vs `ct-pd` "
        "in "
        f"{'; '.join(measurable['fuzzy-ct']) or 'none of these runs'}; they coincide within that in "
        f"{'; '.join(same) or 'none'}. `fuzzy-pd` vs its PD twin: "
        f"{'; '.join(measurable['fuzzy-pd']) or 'none of these runs'}. In the sensitivity maps the "
        f"whole-run maxima of `fuzzy-ct` and `ct-pd` differ by more than {100 * MEASURABLE:.0f} % on some "
        f"joint at {map_differences(maps)} (column Δ of the map tables).",
        "",
        "## Assumptions",
        "",
        REGISTRY.markdown(),
    ]
    report = "\n".join(L)

    R = [
        "Generated by `python scripts/make_reproduction.py` (full report: "
        "[`docs/reproduction.md`](docs/reproduction.md)).",
        "",
        "- **Reproduced**: the thesis loop (TSK correction inside computed torque, Table 3.1) tracking the "
        "thesis's kind of motion (sinusoids on joints 1-2, a ramp on joint 3) on a Pinocchio plant; "
        f"nominal plant, robot at rest: max |e| {joints(nominal.whole)} over the whole run, "
        f"{joints(nominal.steady)} for t ≥ 1 s (`scara-pin track`).",
        "- **Assumed** (the thesis gives none of it): amplitude, frequency, ramp rate, duration, start "
        "state, sample rate, G1-G9 (bandwidth 25 rad/s, ζ = 1), membership shapes, consequents other than "
        "PS, the plant's masses, drives, friction and limits — `scara_pin.report.assumptions`, "
        "`scara-pin track --json`.",
        f"- **Holds** (≤ 0.012 on every joint, whole run): nominal plant {verdict(nominal)}; realistic "
        f"mismatch {verdict(real)} ({joints(real.whole)}); bandwidth ω: {region(maps['omega'])}.",
        f"- **Breaks**: amplitude: {region(maps['amplitude'])}; frequency: {region(maps['frequency'])}; "
        f"payload: {region(maps['payload'])}; friction scale: {region(maps['friction_scale'])}. "
        "The whole-run maximum is the start-up transient: starting on the trajectory gives "
        f"{joints(on_traj.whole)}.",
        f"- **The fuzzy part**: the thesis FIS is {100 * lin_run.relative_max:.0f} % (of its output) away "
        "from "
        f"a plane where a nominal run operates ({100 * lin_u.relative_max:.0f} % over the whole universe); "
        f"`fuzzy-ct` and its linear twin `ct-pd` differ by {100 * d_nom:.1f} % (whole run, joint 1) and "
        f"{rel(nominal.steady[0], nominal_ct.steady[0])} after 1 s; by more than {100 * MEASURABLE:.0f} % "
        "in: "
        f"{'; '.join(measurable['fuzzy-ct']) or 'none of the runs tried'} (any joint or window).",
        "",
    ]
    return report, "\n".join(R), maps


def replace_block(text: str, name: str, body: str) -> str:
    """Replace the body of the ``<!-- BEGIN name -->`` ... ``<!-- END name -->`` block."""
    pattern = re.compile(rf"(<!-- BEGIN {name} -->\n).*?(<!-- END {name} -->)", re.DOTALL)
    if not pattern.search(text):
        raise SystemExit(f"README.md has no <!-- BEGIN {name} --> ... <!-- END {name} --> block")
    return pattern.sub(lambda m: m.group(1) + body + m.group(2), text)


def main(argv: Sequence[str] | None = None) -> int:
    """Write (or with ``--check`` compare) the report, the figures and the README block."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the files are stale, write nothing")
    args = parser.parse_args(argv)
    report, block, maps = render()
    readme_path = REPO / "README.md"
    readme = readme_path.read_text(encoding="utf-8")
    new_readme = replace_block(readme, BLOCK, block)
    if args.check:
        stale = REPORT.read_text(encoding="utf-8") != report or new_readme != readme
        print("stale: run python scripts/make_reproduction.py" if stale else "up to date")
        return 1 if stale else 0
    from scara_pin.report.plotting import save_figure

    REPORT.write_text(report, encoding="utf-8")
    readme_path.write_text(new_readme, encoding="utf-8")
    for joint, path in FIGURES.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        save_figure(plot_sensitivity(maps, joint), path, dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main())
