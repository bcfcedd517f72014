"""scara_pin benchmarks: one command, one table, the acceptance ratios measured in the same run.

    python benchmarks/run.py [--quick | --smoke] [--json] [--update-readme]

Sections: TSK throughput (this package vs pyfuzzylite, simpful and a plain numpy (B, 5, 5)
baseline), one closed-loop thesis run (vs a naive fuzzylite + ``pin.aba`` loop; its
instructions per control step by callgrind, a count that does not drift with the machine),
``simulate_batch`` (vs sequential ``simulate`` and bare ``abaInParallel``, with the peak memory
of a metrics-only batch), a batch of a generic arm (the Panda) vs bare ``abaInParallel``, and
Pinocchio dynamics per call and batched vs the numpy closed form.
Every time is the median of repeats. Install the peers with ``pip install -e '.[bench]'``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))
import baselines

from scara_pin import load_robot
from scara_pin.control.controllers import FuzzyComputedTorque
from scara_pin.fuzzy.tsk import thesis_fis
from scara_pin.sim.batch import DEFAULT_DT, DEFAULT_INTEGRATOR, simulate_batch
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ThesisTrajectory
from scara_pin.thesis import closed_form

REPO = Path(__file__).resolve().parents[1]


@dataclass
class Row:
    """One line of the table: what was timed, its rate, and the ratio to a reference."""

    section: str
    case: str
    value: float
    unit: str
    ratio: float | None = None
    note: str = ""


@dataclass
class Report:
    """All rows, the acceptance checks and the machine they were measured on."""

    rows: list[Row] = field(default_factory=list)
    checks: list[tuple[str, bool, str]] = field(default_factory=list)
    machine: dict[str, str] = field(default_factory=dict)

    def add(self, *args: Any, **kwargs: Any) -> Row:
        row = Row(*args, **kwargs)
        self.rows.append(row)
        return row

    def check(self, name: str, ok: bool, detail: str) -> None:
        self.checks.append((name, ok, detail))


def median_time(fn: Callable[[], object], *, repeat: int, number: int = 1) -> float:
    """Median over ``repeat`` runs of the time of ``number`` calls, per call, in seconds."""
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def _version(pkg: str) -> str:
    try:
        return version(pkg)
    except PackageNotFoundError:
        return "not installed"


def machine() -> dict[str, str]:
    """What the numbers were measured on."""
    cpu = platform.processor() or platform.machine()
    with contextlib.suppress(OSError):
        text = Path("/proc/cpuinfo").read_text()
        found = re.search(r"model name\s*:\s*(.+)", text)
        cpu = found.group(1).strip() if found else cpu
    return {
        "cpu": cpu,
        "cores": str(os.cpu_count()),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pin": _version("pin"),
        "pyfuzzylite": _version("pyfuzzylite"),
        "simpful": _version("simpful"),
        "scara-pin": _version("scara-pin"),
    }


def simpful_system() -> Any:
    """The thesis FIS in simpful (trapezoid shoulders, 25 rules, Sugeno), or None."""
    try:
        from simpful import FuzzySet, FuzzySystem, LinguisticVariable, Trapezoidal_MF, Triangular_MF
    except ImportError:
        return None
    fis = thesis_fis()
    names = fis.inputs[0].term_names
    fs = FuzzySystem(show_banner=False, verbose=False)
    for var in ("error", "derror"):
        sets = [
            FuzzySet(function=Trapezoidal_MF(-90, -90, -90, -45), term="NL"),
            *(
                FuzzySet(function=Triangular_MF(c - 45, c, c + 45), term=t)
                for c, t in zip((-45, 0, 45), names[1:4], strict=True)
            ),
            FuzzySet(function=Trapezoidal_MF(45, 90, 90, 90), term="PL"),
        ]
        fs.add_linguistic_variable(var, LinguisticVariable(sets, universe_of_discourse=[-90, 90]))
    for name, c in zip(names, fis.output.constants, strict=True):
        fs.set_crisp_output_value(name, float(c))
    fs.add_rules(
        [
            f"IF (error IS {names[i]}) AND (derror IS {names[j]}) THEN (position IS {names[fis.rules[i, j]]})"
            for i in range(5)
            for j in range(5)
        ]
    )
    return fs


def bench_tsk(rep: Report, sizes: list[int], repeat: int) -> None:
    """TSK evaluations per second at each batch size, for every engine available."""
    fis = thesis_fis()
    rng = np.random.default_rng(0)
    try:
        engine = baselines.fuzzylite_engines(1)[0]
    except ImportError:
        engine = None
    with contextlib.redirect_stdout(io.StringIO()):  # simpful announces itself on stdout
        sf = simpful_system()
    for n in sizes:
        x1, x2 = rng.uniform(-100, 100, n), rng.uniform(-100, 100, n)
        number = max(1, 20_000 // n)
        ours = median_time(lambda x1=x1, x2=x2: fis.evaluate(x1, x2), repeat=repeat, number=number)
        rate = n / ours
        base = median_time(lambda x1=x1, x2=x2: baselines.numpy_tsk(x1, x2), repeat=repeat, number=number)
        np.testing.assert_allclose(fis.evaluate(x1, x2), baselines.numpy_tsk(x1, x2), rtol=0, atol=1e-15)
        rep.add(
            "TSK", f"scara_pin, batch {n:g}", rate, "evals/s", rate * base / n, f"{ours * 1e6:.2f} µs/call"
        )
        rep.add(
            "TSK",
            f"numpy (B,5,5) baseline, batch {n:g}",
            n / base,
            "evals/s",
            1.0,
            f"{base * 1e6:.2f} µs/call",
        )
        if n == 3:
            rep.check("TSK one robot (3 joints) per call <= 10 µs", ours <= 10e-6, f"{ours * 1e6:.2f} µs")
        if n >= 1_000_000:
            rep.check("TSK batch 1e6 >= 2e7 evals/s", rate >= 2e7, f"{rate:.3g} evals/s")
            rep.check("TSK batch 1e6 >= 5x numpy baseline", rate * base / n >= 5, f"{rate * base / n:.1f}x")
    k = 300  # the peers evaluate one point per call: time k points, report per evaluation
    pts = rng.uniform(-89, 89, (k, 2))
    if engine is not None:
        t = median_time(lambda: [baselines.fuzzylite_eval(engine, a, b) for a, b in pts], repeat=3) / k
        ours1 = median_time(lambda: fis.evaluate(1.0, 2.0), repeat=repeat, number=2000)
        rep.add(
            "TSK",
            f"pyfuzzylite {_version('pyfuzzylite')}, per point",
            1 / t,
            "evals/s",
            t / ours1,
            f"{t * 1e6:.0f} µs/call (ratio: vs ours per point)",
        )
    if sf is not None:

        def simpful_points() -> None:  # simpful prints its model type on stdout
            for a, b in pts[:100]:
                sf.set_variable("error", a)
                sf.set_variable("derror", b)
                sf.Sugeno_inference(["position"])

        with contextlib.redirect_stdout(io.StringIO()):
            t = median_time(simpful_points, repeat=3) / 100
        ours1 = median_time(lambda: fis.evaluate(1.0, 2.0), repeat=repeat, number=2000)
        rep.add(
            "TSK",
            f"simpful {_version('simpful')}, per point",
            1 / t,
            "evals/s",
            t / ours1,
            f"{t * 1e6:.0f} µs/call (ratio: vs ours per point)",
        )


def bench_rollout(rep: Report, duration: float, repeat: int) -> None:
    """One closed-loop thesis run (fuzzy-ct, default engine) vs the naive fuzzylite + pin.aba loop."""
    robot, nominal = load_robot(), load_robot()
    ctrl = FuzzyComputedTorque(nominal)
    t_ours = median_time(lambda: simulate(robot, ctrl, ThesisTrajectory(), duration), repeat=repeat)
    rt = duration / t_ours
    rep.add(
        "rollout",
        f"simulate fuzzy-ct, {duration:g} s at 1 kHz ({DEFAULT_INTEGRATOR}, dt {DEFAULT_DT * 1e3:g} ms)",
        rt,
        "x real time",
        None,
        f"{t_ours * 1e3:.0f} ms, {t_ours / (duration * 1e3) * 1e6:.1f} µs/step",
    )
    try:
        t_naive = median_time(lambda: baselines.naive_thesis_run(robot, duration), repeat=1)
    except ImportError:
        rep.check("thesis run >= 10x the naive loop", False, "pyfuzzylite missing: pip install -e '.[bench]'")
    else:
        rep.add(
            "rollout",
            "naive loop (fuzzylite per joint + pin.rnea + pin.aba, Euler, no friction events)",
            duration / t_naive,
            "x real time",
            t_naive / t_ours,
            f"{t_naive * 1e3:.0f} ms",
        )
        rep.check("thesis run >= 10x the naive loop", t_naive / t_ours >= 10, f"{t_naive / t_ours:.1f}x")
    rep.check("simulate thesis run >= 60x real time", rt >= 60, f"{rt:.1f}x")


ROLLOUT_SCRIPT = """
import sys
from scara_pin import load_robot
from scara_pin.control.controllers import FuzzyComputedTorque
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ThesisTrajectory
simulate(load_robot(), FuzzyComputedTorque(load_robot()), ThesisTrajectory(), float(sys.argv[1]))
"""


def bench_instructions(rep: Report, short: float = 0.5, long: float = 2.5) -> None:
    """Instructions per control step of one thesis rollout, counted by callgrind.

    Unlike a time, the count does not move with the machine's speed or load: the difference
    between a ``long`` and a ``short`` run, over the control steps between them (start-up
    cancels). Skipped, with a row that says so, where valgrind is not installed.
    """
    valgrind = shutil.which("valgrind")
    case = f"one control step of simulate fuzzy-ct ({DEFAULT_INTEGRATOR}), callgrind"
    if valgrind is None:
        rep.add("rollout", case, float("nan"), "instructions", None, "valgrind not installed: not measured")
        return
    counts = []
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    with tempfile.TemporaryDirectory() as tmp:
        for duration in (short, long):
            command = [valgrind, "--tool=callgrind", f"--callgrind-out-file={tmp}/cg.out", sys.executable]
            out = subprocess.run(
                [*command, "-c", ROLLOUT_SCRIPT, str(duration)],
                capture_output=True,
                text=True,
                check=True,
                env=env,
            )
            counts.append(int(re.findall(r"Collected : (\d+)", out.stderr)[-1]))
    steps = round((long - short) / DEFAULT_DT)
    rep.add(
        "rollout",
        case,
        (counts[1] - counts[0]) / steps,
        "instructions",
        None,
        f"({long:g} s run − {short:g} s run) / {steps} steps; does not drift with the machine",
    )


def bench_end_to_end(rep: Report, repeat: int) -> None:
    """``scara-pin track --json`` (10 s thesis run) as a user runs it, less the start-up of the CLI."""
    exe = [sys.executable, "-m", "scara_pin"]

    def run(*args: str) -> None:
        subprocess.run([*exe, *args], check=True, capture_output=True)

    def timed(*args: str) -> float:
        t0 = time.perf_counter()
        run(*args)
        return time.perf_counter() - t0

    run("track", "--json")  # warm-up (file caches)
    # pairs, each `track --json` right after a `track --help`: the difference of two medians
    # taken minutes apart moved by 2x on this machine, whose speed drifts
    pairs = [(timed("track", "--help"), timed("track", "--json")) for _ in range(repeat)]
    startup = statistics.median(h for h, _ in pairs)
    whole = statistics.median(w for _, w in pairs)
    rt = 10.0 / statistics.median(w - h for h, w in pairs)
    rep.add(
        "rollout",
        "scara-pin track --json (10 s), whole process less `track --help`",
        rt,
        "x real time",
        None,
        f"{whole * 1e3:.0f} ms − {startup * 1e3:.0f} ms start-up (medians; ratio from paired runs)",
    )
    rep.check("track --json end to end >= 50x real time", rt >= 50, f"{rt:.1f}x")


def _peak_rss_mb(code: str) -> float:
    """Peak resident memory [MB] of a fresh Python process running ``code``.

    Read from ``VmHWM`` in /proc/self/status: ``ru_maxrss`` would include the pages of the
    forked parent (it is not reset by exec).
    """
    script = (
        f"{code}\nimport re; from pathlib import Path\n"
        "print(re.search(r'VmHWM:\\s*(\\d+)', Path('/proc/self/status').read_text()).group(1))"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    return int(out.stdout.split()[-1]) / 1024.0


@contextlib.contextmanager
def cpu_load() -> Iterator[None]:
    """One CPU-bound process beside the benchmark (a busy loop), as on a user's busy laptop."""
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.5)
        yield
    finally:
        hog.kill()
        hog.wait()


def paired_load(run: Callable[[], object], *, repeat: int) -> tuple[float, float, float]:
    """Median idle and loaded times of ``run`` [s], and the median over pairs of idle / loaded.

    Each loaded run (beside one CPU-bound process, :func:`cpu_load`) follows an idle run, so the
    two of a pair see the same machine speed (it drifts by tens of per cent within minutes).
    """
    run()  # warm-up
    idle, busy = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run()
        idle.append(time.perf_counter() - t0)
        with cpu_load():
            t0 = time.perf_counter()
            run()
            busy.append(time.perf_counter() - t0)
    ratios = [i / b for i, b in zip(idle, busy, strict=True)]
    return statistics.median(idle), statistics.median(busy), statistics.median(ratios)


def bare_aba(robot: Any, B: int) -> tuple[float, int, Callable[[], object]]:
    """Bare ``abaInParallel`` samples/s on B states at its best thread count, that count, and the call.

    The states are laid out as the engine passes them (C-ordered ``(B, n)`` arrays, i.e.
    column-major ``(n, B)`` matrices that Eigen reads in place): a C-ordered ``(n, B)`` array
    would make every call copy its inputs, a slower baseline that flatters the engine's share
    (measured: 413 µs against 347 µs per call for the thesis arm at B = 1000, 2 threads).
    """
    n = robot.model.nv
    q = np.random.default_rng(B).uniform(-1.0, 1.0, (B, n)).T
    out = np.empty((B, n)).T
    best: tuple[float, int, Callable[[], object]] = (0.0, 1, lambda: None)
    for threads in sorted({1, robot.threads}):
        pool = pin.ModelPool(robot.model, threads)

        def call(threads: int = threads, pool: Any = pool) -> object:
            return pin.abaInParallel(threads, pool, q, q, q, out)

        t = median_time(call, repeat=5, number=100)
        if B / t > best[0]:
            best = (B / t, threads, call)
    return best


def paired_share(
    run: Callable[[], object], bare: Callable[[], object], *, repeat: int
) -> tuple[float, float]:
    """Median time of ``run`` [s] and the median over pairs of (bare per-call time / run time).

    Each run is paired with a bare measurement taken just before it, so that the ratio compares
    the two at the same machine speed (this machine's speed drifts by tens of per cent within
    minutes).
    """
    run()  # warm-up
    times, ratios = [], []
    for _ in range(repeat):
        t_bare = median_time(bare, repeat=3, number=30)
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
        ratios.append(t_bare / times[-1])
    return statistics.median(times), statistics.median(ratios)


def bench_batch(
    rep: Report, sizes: list[int], duration: float, memory_duration: float, *, loaded: bool
) -> None:
    """simulate_batch throughput vs sequential simulate and bare abaInParallel; idle and loaded.

    A robot-step costs ``evals`` plant evaluations (ABA calls: 1 for the default ``const-accel``
    scheme, 2 for ``midpoint``), so the like-for-like ratio to bare ``abaInParallel`` is plant evaluations
    per second over bare samples per second (the share of the time spent in Pinocchio); the
    midpoint scheme (2 evaluations per step) is measured too.
    """
    robot = load_robot()
    ctrl = FuzzyComputedTorque(robot)
    samples = round(duration / 1e-3) + 1
    single = median_time(lambda: simulate(robot, ctrl, ThesisTrajectory(), duration), repeat=3)
    seq_rate = samples / single
    evals = {"const-accel": 1, "euler": 1, "midpoint": 2, "rk4": 4}
    for B in sizes:
        bare_rate, threads, bare = bare_aba(robot, B)
        rep.add(
            "batch",
            f"bare abaInParallel B={B}, best of 1/{robot.threads} threads",
            bare_rate,
            "samples/s",
            1.0,
            f"{threads} threads",
        )
        idle: dict[str, float] = {}
        for integrator in (DEFAULT_INTEGRATOR, "midpoint"):
            t, per_bare = paired_share(
                lambda B=B, integrator=integrator: simulate_batch(
                    robot,
                    ctrl,
                    ThesisTrajectory(),
                    duration,
                    batch=B,
                    record="metrics",
                    integrator=integrator,
                ),
                bare,
                repeat=3,
            )
            rate = B * samples / t
            idle[integrator] = rate
            share = evals[integrator] * samples * per_bare  # plant evaluations/s over bare samples/s
            rep.add(
                "batch",
                f"simulate_batch B={B}, metrics only, {integrator}",
                rate,
                "robot-steps/s",
                share,
                f"{t:.2f} s; ratio: {evals[integrator]} ABA/step × rate / bare abaInParallel, paired runs",
            )
            if B >= 1000:
                rep.check(
                    f"simulate_batch B={B} ({integrator}) plant evaluations >= 60% of bare abaInParallel",
                    share >= 0.6,
                    f"{share:.1%} (median of 3 runs, each against a bare measurement just before it)",
                )
        rep.add(
            "batch",
            f"B={B} sequential simulate calls",
            seq_rate,
            "robot-steps/s",
            seq_rate / idle[DEFAULT_INTEGRATOR],
            "ratio: sequential / batched",
        )
        if loaded:
            _, t, ratio = paired_load(
                lambda B=B: simulate_batch(
                    robot, ctrl, ThesisTrajectory(), duration, batch=B, record="metrics"
                ),
                repeat=3,
            )
            rep.add(
                "batch",
                f"simulate_batch B={B}, beside one CPU-bound process",
                B * samples / t,
                "robot-steps/s",
                ratio,
                "ratio: loaded / idle throughput, paired runs",
            )
            rep.check(
                f"simulate_batch B={B} keeps >= 40% of its idle throughput under load",
                ratio >= 0.4,
                f"{ratio:.1%} (median of 3 pairs: an idle run, then one beside the busy process)",
            )
    B = max(sizes)
    code = (
        "from scara_pin import load_robot\nfrom scara_pin.sim.batch import simulate_batch\n"
        "from scara_pin.control.controllers import FuzzyComputedTorque\n"
        "from scara_pin.sim.trajectory import ThesisTrajectory\n"
        "r = load_robot()\n"
        f"simulate_batch(r, FuzzyComputedTorque(r), ThesisTrajectory(), {{d}}, batch={B}, record='metrics')"
    )
    base = _peak_rss_mb(code.split("simulate_batch(r")[0])
    duration = memory_duration
    short, full = (_peak_rss_mb(code.replace("{d}", str(d))) for d in (duration / 4, duration))
    rep.add(
        "batch",
        f"peak memory, B={B} metrics only, {duration:g} s",
        full,
        "MB",
        None,
        f"{duration / 4:g} s: {short:.0f} MB; imports alone {base:.0f} MB",
    )
    rep.check(
        "metrics-only peak memory <= 500 MB and flat in steps",
        full <= 500 and full - short < 20,
        f"{full:.0f} MB ({duration:g} s) vs {short:.0f} MB ({duration / 4:g} s)",
    )


def bench_arm(rep: Report, name: str, B: int, duration: float) -> None:
    """simulate_batch of a generic arm (fuzzy-ct, metrics only) vs bare abaInParallel, same run.

    Gains ω = 80 rad/s per joint (the any-arm acceptance test's), q_d = home + 0.2 sin t rad.
    """
    from scara_pin import load_arm
    from scara_pin.control.controllers import FuzzyGains
    from scara_pin.sim.trajectory import JointSinusoid

    arm = load_arm(name)
    ctrl = FuzzyComputedTorque(arm, FuzzyGains.from_bandwidth(omega=80.0, joints=arm.nv))
    traj = JointSinusoid.around(arm.params.home, 0.2, 1.0)
    bare_rate, threads, bare = bare_aba(arm, B)
    rep.add("arm", f"{name}: bare abaInParallel B={B}", bare_rate, "samples/s", 1.0, f"{threads} threads")
    samples = round(duration / 1e-3) + 1
    t, per_bare = paired_share(
        lambda: simulate_batch(arm, ctrl, traj, duration, batch=B, record="metrics"), bare, repeat=3
    )
    rate = B * samples / t
    share = samples * per_bare
    rep.add(
        "arm",
        f"{name}: simulate_batch B={B}, fuzzy-ct, metrics only ({DEFAULT_INTEGRATOR})",
        rate,
        "robot-steps/s",
        share,
        f"{t:.2f} s for {duration:g} s; ratio: 1 ABA/step × rate / bare abaInParallel, paired runs",
    )
    rep.check(
        f"simulate_batch {name} B={B} >= 50% of bare abaInParallel",
        share >= 0.5,
        f"{share:.1%} (median of 3 runs, each against a bare measurement just before it)",
    )


def bench_tune(rep: Report, budget: int, duration: float) -> None:
    """``tune_gains`` (doubled payload) idle and beside one CPU-bound process."""
    from scara_pin.sweep.tuning import tune_gains
    from scara_pin.thesis.parameters import ScaraParameters

    p = ScaraParameters()
    plants = [p.with_payload(p.m3)]

    def tune() -> None:
        tune_gains("thesis", plants=plants, budget=budget, duration=duration, seed=0)

    idle, busy, ratio = paired_load(tune, repeat=3)
    rep.add("tune", f"tune_gains, budget {budget}, {duration:g} s rollouts", idle, "s", None, "idle")
    rep.add(
        "tune",
        "the same beside one CPU-bound process",
        busy,
        "s",
        ratio,
        "ratio: idle / loaded time, paired runs",
    )
    rep.check(
        "tune keeps >= 40% of its idle throughput under load",
        ratio >= 0.4,
        f"{ratio:.1%} (median of 3 pairs: an idle run, then one beside the busy process)",
    )


def bench_dynamics(rep: Report, B: int) -> None:
    """Pinocchio per call and batched, vs the numpy closed form (reference numbers)."""
    robot = load_robot()
    m, d, p = robot.model, robot.data, robot.params
    q1 = np.array([0.3, 0.5, 0.05])
    for name, fn in (
        ("pin.aba", lambda: pin.aba(m, d, q1, q1, q1)),
        ("pin.rnea", lambda: pin.rnea(m, d, q1, q1, q1)),
        ("pin.crba", lambda: pin.crba(m, d, q1)),
    ):
        t = median_time(fn, repeat=5, number=20_000)
        rep.add("dynamics", f"{name}, one call", t * 1e6, "µs/call")
    rng = np.random.default_rng(1)
    q, v, a = (rng.normal(size=(B, 3)) for _ in range(3))
    pool = pin.ModelPool(m, robot.threads)
    qT, vT, aT = (x.T for x in (q, v, a))  # column-major (3, B), read in place (see bare_aba)
    out = np.empty((B, 3)).T
    t_pin = median_time(lambda: pin.rneaInParallel(robot.threads, pool, qT, vT, aT, out), repeat=5, number=50)
    t_cf = median_time(lambda: closed_form.inverse_dynamics(q, v, a, p), repeat=5, number=50)
    t_aba = median_time(lambda: pin.abaInParallel(robot.threads, pool, qT, vT, aT, out), repeat=5, number=50)
    t_m = median_time(lambda: closed_form.mass_matrix(q, p), repeat=5, number=50)
    rep.add("dynamics", f"rneaInParallel B={B}", B / t_pin, "samples/s", 1.0)
    rep.add(
        "dynamics",
        f"closed-form inverse dynamics B={B}",
        B / t_cf,
        "samples/s",
        t_pin / t_cf,
        "vs rneaInParallel",
    )
    rep.add("dynamics", f"abaInParallel B={B}", B / t_aba, "samples/s", None)
    rep.add("dynamics", f"closed-form D(q) B={B}", B / t_m, "samples/s", None)


def table(rep: Report) -> str:
    """The report as a Markdown table, with the machine and the acceptance checks."""
    lines = ["| section | case | value | unit | ratio | note |", "|---|---|---:|---|---:|---|"]
    for r in rep.rows:
        ratio = f"{r.ratio:.2f}" if r.ratio is not None else ""
        lines.append(f"| {r.section} | {r.case} | {r.value:.4g} | {r.unit} | {ratio} | {r.note} |")
    lines.append("")
    lines.append("Machine: " + ", ".join(f"{k} {v}" for k, v in rep.machine.items()))
    lines.append("")
    lines += [f"- {'PASS' if ok else 'FAIL'}: {name} — {detail}" for name, ok, detail in rep.checks]
    return "\n".join(lines) + "\n"


def update_readme(text: str) -> None:
    """Replace README's ``benchmarks`` block with ``text``."""
    readme = REPO / "README.md"
    body = readme.read_text(encoding="utf-8")
    pattern = re.compile(r"(<!-- BEGIN benchmarks -->\n).*?(<!-- END benchmarks -->)", re.DOTALL)
    readme.write_text(pattern.sub(lambda m: m.group(1) + text + m.group(2), body), encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    """Run the benchmarks and print the table (or JSON); exit 1 if an acceptance check fails."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    size = parser.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true", help="smaller sizes (about a minute)")
    size.add_argument("--smoke", action="store_true", help="tiny sizes: checks the harness, not the speed")
    parser.add_argument("--json", action="store_true", help="print JSON instead of the table")
    parser.add_argument("--no-load", action="store_true", help="skip the cases beside a CPU-bound process")
    parser.add_argument("--update-readme", action="store_true", help="write the table into README.md")
    args = parser.parse_args(argv)
    rep = Report(machine=machine())
    if args.smoke:
        bench_tsk(rep, [1, 3, 1000], repeat=3)
        bench_rollout(rep, 0.2, repeat=1)
        bench_batch(rep, [10], 0.2, 0.2, loaded=not args.no_load)
        bench_tune(rep, 90, 0.2)
        bench_arm(rep, "panda", 10, 0.05)
        bench_dynamics(rep, 100)
    else:
        quick = args.quick
        bench_tsk(rep, [1, 3, 1_000, 10_000] + ([] if quick else [1_000_000]), repeat=5 if quick else 9)
        bench_rollout(rep, 2.0 if quick else 10.0, repeat=3 if quick else 5)
        bench_end_to_end(rep, repeat=3 if quick else 5)
        if not quick:
            bench_instructions(rep)
        bench_batch(
            rep, [50] if quick else [10, 50, 1000], 1.0 if quick else 2.0, 10.0, loaded=not args.no_load
        )
        if not args.no_load:
            bench_tune(rep, 90 if quick else 270, 1.0 if quick else 3.0)
        bench_arm(rep, "panda", 1000, 0.2 if quick else 1.0)
        bench_dynamics(rep, 1000)
    if args.json:
        print(
            json.dumps(
                {
                    "machine": rep.machine,
                    "rows": [r.__dict__ for r in rep.rows],
                    "checks": [{"name": n, "passed": ok, "detail": d} for n, ok, d in rep.checks],
                },
                indent=2,
            )
        )
    else:
        print(table(rep), end="")
    if args.update_readme:
        update_readme(table(rep))
    return 0 if args.smoke or all(ok for _, ok, _ in rep.checks) else 1


if __name__ == "__main__":
    raise SystemExit(main())
