"""The ``scara-pin sweep`` and ``scara-pin tune`` subcommands (registered by :mod:`scara_pin.cli.main`).

Both run in-process by default, on N spawned local processes with ``--workers N``, or on Dask
with ``--scheduler ADDRESS`` (a running scheduler, e.g. ``tcp://10.0.0.5:8786``) or
``--scheduler local`` (a :class:`distributed.LocalCluster` of ``--workers`` processes on
127.0.0.1, started and stopped by the command). Dask is needed only for ``--scheduler``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import multiprocessing
import os
import sys
import time
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from ..core.exceptions import MissingDependencyError, ParameterError
from ..core.json_output import finite_json
from ..core.limits import check_count
from ..core.process_guard import end_with_parent, stop_workers
from .checks import _folder, _output

__all__ = ["add_commands"]

_POSITION_UNITS = ("rad", "rad", "m")
"""Position units of the thesis arm's joints (RRP)."""


def _position_units(arm: Any) -> tuple[str, ...]:
    """Position units per joint: the thesis arm's (``arm`` None), or from a generic arm's joints."""
    if arm is None:
        return _POSITION_UNITS
    from ..report.tables import joint_units

    return tuple(u.position for u in joint_units(arm))


@contextmanager
def _executor(scheduler: str | None, workers: int | None) -> Iterator[Executor | None]:
    """In-process (neither option), N spawned processes (--workers), or Dask (--scheduler)."""
    if workers is not None:
        check_count("--workers", workers, limit="workers")
    if scheduler is None:
        if workers is None:
            yield None
        else:
            with ProcessPoolExecutor(
                workers,
                mp_context=multiprocessing.get_context("spawn"),
                initializer=end_with_parent,  # no orphans, whatever kills this process
                initargs=(os.getpid(),),
            ) as pool:
                try:
                    yield pool
                except BaseException:
                    stop_workers(pool)  # an interrupt or error: do not wait for running chunks
                    raise
        return
    try:
        distributed = importlib.import_module("distributed")
    except ImportError as e:
        raise MissingDependencyError("--scheduler needs Dask: pip install 'scara-pin[sweep]'") from e
    if scheduler == "local":
        kw = {"threads_per_worker": 1, "processes": True, "host": "127.0.0.1", "dashboard_address": None}
        n = workers or os.cpu_count() or 1
        with distributed.LocalCluster(n_workers=n, **kw) as cluster, distributed.Client(cluster) as client:
            yield client.get_executor()
        return
    if workers is not None:
        raise ParameterError("--workers starts local processes; with --scheduler ADDRESS the cluster's run")
    try:
        client = distributed.Client(scheduler, timeout="20s")
    except (OSError, ValueError) as e:
        raise ParameterError(
            f"cannot reach the Dask scheduler {scheduler!r} ({e}); or use --scheduler local"
        ) from e
    with client:
        yield client.get_executor()


def _sweep(args: argparse.Namespace) -> int:
    from ..sweep.runner import load_spec, run_sweep

    spec = load_spec(args.spec, robot=args.robot, urdf=args.urdf)
    if args.out:
        if Path(args.out).suffix not in (".csv", ".parquet"):
            raise ParameterError(f"--out {args.out}: give a .csv or .parquet file name")
        _output("--out", args.out, (".csv", ".parquet"), "the table")
    if args.store:
        _folder("--store", args.store)  # the store folder itself is created, in an existing folder
    store = args.store or (f"{args.out}.store" if args.out else None)
    start = time.perf_counter()
    with _executor(args.scheduler, args.workers) as executor:
        table = run_sweep(spec, executor=executor, progress=not args.no_progress, store=store)
    if not args.out:
        sys.stdout.write(table.to_csv())
        return 0
    table.save(args.out)
    arm = "" if spec.source is None else f" of {spec.source}"
    print(
        f"{len(table)} rollouts{arm} ({spec.scenario}, {spec.duration:g} s each) in "
        f"{time.perf_counter() - start:.1f} s; wrote {args.out} (chunks kept in {store})"
    )
    print(f"{'metric':<22}{'joint':<7}{'unit':<6}{'median':>11}{'worst':>11}  row")
    units = _position_units(None if spec.source is None else spec.nominal())
    for col, label in (
        ("max_abs_position_error", "max |e|"),
        ("steady_max_abs_position_error", "max |e| t ≥ 1 s"),
    ):
        for j, unit in enumerate(units, start=1):
            v = table[f"{col}_{j}"]
            if np.isnan(v).all():  # an empty window is undefined, not 0
                print(f"{label:<22}{j:<7}{unit:<6} n/a: no rollout reaches t ≥ 1 s ({spec.duration:g} s)")
                continue
            worst = int(np.nanargmax(v))
            print(
                f"{label:<22}{j:<7}{unit:<6}{np.nanmedian(v):>11.3e}{v[worst]:>11.3e}  {table['row'][worst]}"
            )
    print(f"saturated: {int(table['saturated'].sum())} rows; diverged: {int(table['diverged'].sum())} rows")
    return 0


def _joint_units(arm: Any) -> tuple[Any, ...]:
    """Units per joint: the thesis arm's (``arm`` None: RRP), or from a generic arm's joints."""
    from ..report.tables import PRISMATIC, REVOLUTE, joint_units

    return (REVOLUTE, REVOLUTE, PRISMATIC) if arm is None else joint_units(arm)


def _evaluation(ev: Any, units: tuple[Any, ...], published: bool) -> dict[str, Any]:
    """JSON of one gain set's evaluation; ``published``: beside the thesis's figures (its arm only)."""
    from ..report.tables import metrics_json

    steady = np.max([[j.steady_max_abs_position_error for j in m.joints] for m in ev.metrics], axis=0)
    return {
        "cost": ev.cost,
        "costs": ev.costs.tolist(),
        "steady_max_abs_position_error": steady.tolist(),  # per joint, worst plant
        "steady_max_abs_position_error_units": [u.position for u in units],
        "within_limits": ev.within_limits,
        "metrics": [metrics_json(m, units, published=published) for m in ev.metrics],
    }


def _tune(args: argparse.Namespace) -> int:
    from ..report.tables import tuning_table
    from ..sweep.tuning import tune_gains
    from ..thesis.parameters import ScaraParameters

    if args.robot and args.urdf:
        raise ParameterError("give --robot NAME or --urdf PATH, not both")
    for payload in args.payload:
        if not (math.isfinite(payload) and payload >= 0):
            raise ParameterError(f"--payload {payload:g}: every payload must be >= 0 kg")
    for error in args.mass_error:
        if not (math.isfinite(error) and error > -1):
            raise ParameterError(f"--mass-error {error:g}: every mass error must be > -1")
    variants = [(p, e) for p in args.payload for e in args.mass_error]
    nominal: Any = None
    if args.robot or args.urdf:
        from ..model.arms import arm_variant, load_arm
        from ..sim.trajectory import ARM_MOTIONS

        scenario = args.scenario or "sinusoid"
        if scenario not in ARM_MOTIONS:
            raise ParameterError(
                f"--scenario {scenario} is the thesis arm's; for an arm: {', '.join(ARM_MOTIONS)}"
            )
        nominal = load_arm(args.robot or args.urdf)
        plants: Any = [arm_variant(nominal, e, p) for p, e in variants]
    else:
        scenario = args.scenario or "thesis"
        if scenario == "sinusoid":
            raise ParameterError(
                "--scenario sinusoid is for an arm (--robot/--urdf); the thesis arm: thesis, circle, p2p"
            )
        plants = [ScaraParameters().with_payload(p).with_mass_error(e) for p, e in variants]
    units = _joint_units(nominal)
    position = [u.position for u in units]
    with _executor(args.scheduler, args.workers) as executor:
        res = tune_gains(
            scenario,
            plants=plants,
            nominal=nominal,
            budget=args.budget,
            duration=args.duration,
            seed=args.seed,
            popsize=args.popsize,
            executor=executor,
        )
    gains = {f: np.asarray(getattr(res.gains, f)).tolist() for f in ("error", "rate", "output")}
    if args.json:
        point = {k: getattr(res, k).tolist() for k in ("omega", "zeta", "error_range")}
        out = {
            "scenario": scenario,
            **({} if nominal is None else {"robot": _robot_json(nominal)}),
            "plants": [{"payload": p, "mass_error": e} for p, e in variants],
            "duration": args.duration,
            "rollouts": res.rollouts,
            "history": res.history.tolist(),
            "gains": gains,
            **point,
            "before": _evaluation(res.before, units, nominal is None),
            "after": _evaluation(res.after, units, nominal is None),
            "units": {
                "payload": "kg",
                "mass_error": "-",
                "duration": "s",
                "cost": "-",
                "omega": "rad/s",
                "zeta": "-",
                "error_range": position,
                "gains": (
                    "G1-G6 scale errors in the joints' units to the universe [-]; G7-G9 the output"
                    if nominal is None
                    else "error and rate scale errors in the joints' units to the universe [-]; output "
                    "scales the TSK output to the correction u [rad/s² or m/s² per joint]"
                ),
            },
        }
        if nominal is not None:
            out["assumptions"] = {
                "payload": "a point mass at the arm's last link",
                "mass_error": "scales every link's mass and rotational inertia by 1 + value",
                "error_scale": "1e-3 per joint in its unit (rad or m): the error that costs 1",
            }
        print(finite_json(out))
        return 0
    arm = "" if nominal is None else f" of {nominal.params.name} ({nominal.nv} joints)"
    on = "; ".join(f"payload {p:g} kg, mass error {e:g}" for p, e in variants)
    head = f"fuzzy-ct gains{arm} tuned on {scenario} ({args.duration:g} s), {res.rollouts} rollouts"
    print(f"{head}; plants: {on}\n")
    print(f"cost [-]: hand-set {res.before.cost:.4g}, tuned {res.after.cost:.4g}\n")
    print(
        tuning_table(
            res.before.metrics,
            res.after.metrics,
            units,
            omega=res.omega,
            zeta=res.zeta,
            error_range=res.error_range,
        )
    )
    if nominal is None:
        print("\n# for a sweep spec (error = G1, G3, G5; rate = G2, G4, G6; output = G7-G9)\n[gains.tuned]")
    else:
        print(
            f"\n# for a sweep spec of {nominal.params.name} (error, rate, output per joint 1..{nominal.nv})"
        )
        print("[gains.tuned]")
    for f, v in gains.items():
        print(f"{f} = {json.dumps(v)}")
    return 0


def _robot_json(arm: Any) -> dict[str, Any]:
    return {"name": arm.params.name, "urdf": arm.params.urdf, "joints": list(arm.joint_names)}


def add_commands(sub: Any) -> None:
    """Add ``sweep`` and ``tune`` to the ``scara-pin`` subparsers ``sub``."""

    def arm_options(p: argparse.ArgumentParser) -> None:
        from ..model.arms import ROBOTS

        p.add_argument("--robot", choices=tuple(ROBOTS), help="a named arm instead of the thesis arm")
        p.add_argument("--urdf", metavar="PATH", help="any fixed-base arm's URDF instead of the thesis arm")

    def executors(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--scheduler", metavar="ADDRESS", help="run on Dask: a scheduler address, or 'local' (loopback)"
        )
        p.add_argument(
            "--workers", type=int, metavar="N", help="N local worker processes (or LocalCluster workers)"
        )

    swp = sub.add_parser(
        "sweep",
        help="run a sweep spec (grid / random sample) and write its tidy table",
        description="Run every rollout of a sweep spec (TOML: a grid and/or a seeded sample over "
        "payload [kg], mass error [-], friction, gains G1-G9, scenarios) in chunks of batched "
        "rollouts, in-process, on local processes or on Dask; finished chunks are kept so a "
        "killed sweep resumes. Errors in the table are per joint in [rad, rad, m]; with --robot or "
        "--urdf (or robot/urdf in the spec's [sweep]) the rows are of that arm: its fuzzy-ct loop, "
        "the joint sinusoid of `track --robot`, columns per joint 1..n in rad or m.",
    )
    swp.add_argument("spec", metavar="SPEC.toml", help="the sweep spec (see examples/payload_sweep.toml)")
    arm_options(swp)
    executors(swp)
    swp.add_argument(
        "--out",
        metavar="FILE",
        help="write the table (.csv or .parquet; its folder must exist); default: CSV on stdout",
    )
    swp.add_argument(
        "--store",
        metavar="DIR",
        help="keep finished chunks to resume (default FILE.store with --out); created in an existing folder",
    )
    swp.add_argument("--no-progress", action="store_true", help="no progress bar (shown on a TTY only)")
    swp.set_defaults(func=_sweep)

    tun = sub.add_parser(
        "tune",
        help="tune the gains G1-G9 of the thesis loop, or of any arm's (differential evolution)",
        description="Search bandwidth ω [rad/s], damping ζ [-] and error range [rad, rad, m] per "
        "joint (a one-to-one map onto G1-G9) by seeded differential evolution over the plant "
        "variants (every --payload × every --mass-error), minimising the error for t ≥ 1 s plus "
        "an effort penalty; prints hand-set vs tuned and a [gains.tuned] block for sweep specs. "
        "With --robot NAME or --urdf PATH the arm's fuzzy-ct loop is tuned: 3n variables for n "
        "joints, error ranges in rad or m per joint.",
    )
    arm_options(tun)
    tun.add_argument(
        "--scenario",
        choices=("thesis", "circle", "p2p", "sinusoid"),
        default=None,
        help="desired motion (default thesis; for --robot/--urdf sinusoid, the motion of `track --robot`)",
    )
    tun.add_argument(
        "--payload",
        type=float,
        nargs="+",
        default=[0.0],
        metavar="KG",
        help="plant payload(s) [kg], >= 0 (on m3; an arm: at its last link)",
    )
    tun.add_argument(
        "--mass-error",
        type=float,
        nargs="+",
        default=[0.0],
        metavar="FRAC",
        help="link mass error(s) [-] (m1, m2; an arm: every link's mass and inertia)",
    )
    tun.add_argument("--budget", type=int, default=2000, metavar="N", help="most rollouts to spend [-]")
    tun.add_argument("--duration", type=float, default=10.0, metavar="S", help="tuning horizon [s]")
    tun.add_argument("--popsize", type=int, default=5, help="candidates per generation / 3n [-] (n joints)")
    tun.add_argument("--seed", type=int, default=0, help="optimiser seed")
    executors(tun)
    tun.add_argument("--json", action="store_true", help="print one JSON object")
    tun.set_defaults(func=_tune)
