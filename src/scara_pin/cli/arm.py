"""``scara-pin robots`` and ``scara-pin track --robot NAME | --urdf PATH``: any fixed-base arm.

``robots`` lists the arms of :data:`scara_pin.model.arms.ROBOTS` with their status here (available,
or refused and why: :func:`scara_pin.model.arms.robot_status`). ``track --robot`` / ``--urdf`` runs
the closed loop on a generic arm (:func:`scara_pin.model.arms.load_arm`): the controller's model is
the arm as loaded, the plant the same arm with its link masses scaled by 1 + ``--mass-error``
(:func:`scara_pin.model.arms.with_mass_scale`), the desired motion a joint-space sinusoid or a
quintic move around the arm's home configuration.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..core.exceptions import ParameterError
from ..core.json_output import finite_json
from ..sim.trajectory import ARM_AMPLITUDE, ARM_FREQUENCY, ARM_MOTIONS
from .checks import _check_static_load, _number, _output, _refuse

__all__ = ["add_commands", "add_track_options", "track_arm"]

MOTIONS = ARM_MOTIONS
"""Desired motions of ``track --robot`` (:func:`scara_pin.sim.trajectory.arm_motion`):
:class:`~scara_pin.sim.trajectory.JointSinusoid` or :class:`~scara_pin.sim.trajectory.QuinticTrajectory`
around the home configuration, or a Cartesian circle of ``--frame`` (radius ``--amplitude`` in m)
by differential IK (:class:`~scara_pin.sim.trajectory.ArmCircle`)."""


def add_commands(sub: Any) -> None:
    """Add the ``robots`` subcommand to the ``scara-pin`` subparsers ``sub``."""
    rob = sub.add_parser(
        "robots",
        help="list the arms `track --robot NAME` accepts, and whether each is available here",
        description="List the fixed-base arms of example-robot-data known by name, each with its "
        "status: available (the URDF is installed, loads, has positive effort and speed limits, "
        "and passes check_model with --samples random states), or refused with the reason.",
    )
    rob.add_argument("--json", action="store_true", help="print one JSON object")
    rob.add_argument("--samples", type=int, default=50, help="random states of check_model per arm [-]")
    rob.set_defaults(func=_robots)


def add_track_options(trk: argparse.ArgumentParser) -> None:
    """Add the any-arm options of ``track`` (``--robot``, ``--urdf``, ``--motion``, ...)."""
    from ..model.arms import ROBOTS

    group = trk.add_argument_group(
        "any arm",
        "run a generic arm instead of the thesis arm (the thesis options --reading, --scenario and "
        "--plot do not apply; --html writes its playback; --payload KG sits at --frame, default the "
        "arm's last link). These options apply to --robot/--urdf only; --frequency not to --motion "
        "p2p; --frame only with --motion circle, --payload or --html",
    )
    group.add_argument("--robot", choices=tuple(ROBOTS), help="a named arm (see `scara-pin robots`)")
    group.add_argument("--urdf", metavar="PATH", help="any fixed-base arm's URDF")
    group.add_argument("--motion", choices=MOTIONS, default="sinusoid", help="desired joint motion")
    group.add_argument(
        "--amplitude",
        type=_number("the motion amplitude", "rad or m"),
        default=ARM_AMPLITUDE,
        metavar="RAD",
        help="amplitude (or p2p step) per joint [rad or m]; circle radius [m], > 0",
    )
    group.add_argument(
        "--frequency",
        type=_number("the motion frequency", "rad/s"),
        default=ARM_FREQUENCY,
        metavar="RAD/S",
        help="sinusoid or circle frequency [rad/s]",
    )
    group.add_argument("--frame", help="the frame that runs --motion circle (default: the arm's last link)")
    group.add_argument(
        "--omega",
        type=_number("the closed-loop bandwidth", "rad/s", low=0.0, strict=True),
        default=None,
        metavar="RAD/S",
        help="closed-loop bandwidth of fuzzy-ct / ct-pd [rad/s], > 0 (default: the controller's, 25 rad/s)",
    )


def _robots(args: argparse.Namespace) -> int:
    from ..core.limits import check_count
    from ..model.arms import ROBOTS, robot_status

    samples = check_count("--samples", args.samples, limit="check_states")
    rows = {name: robot_status(name, samples) for name in ROBOTS}
    if args.json:
        print(
            finite_json(
                {"robots": [{"name": n, "urdf": ROBOTS[n].urdf, "status": s} for n, s in rows.items()]}
            )
        )
    else:
        for name, status in rows.items():
            print(f"{name:<8} {status}   (example-robot-data robots/{ROBOTS[name].urdf})")
    return 0


_BANDWIDTH_CONTROLLERS = ("fuzzy-ct", "ct-pd")
"""The controllers of an arm whose gains ``--omega`` sets."""


def _arm_controller(name: str, nominal: Any, args: argparse.Namespace, fis: Any) -> Any:
    """Build controller ``name`` of ``nominal`` (``fis`` for the fuzzy ones; ``--omega`` checked before)."""
    from ..control.controllers import ComputedTorquePD, FuzzyComputedTorque, FuzzyGains
    from ..control.factory import FUZZY_CONTROLLERS, make_controller

    fis = fis if name in FUZZY_CONTROLLERS else None  # --compare runs pid and ct-pd too
    if args.omega is None:
        return make_controller(name, nominal, fis=fis)
    if name == "fuzzy-ct":
        gains = FuzzyGains.from_bandwidth(omega=args.omega, fis=fis, joints=nominal.nv)
        return FuzzyComputedTorque(nominal, gains, fis=fis)
    return ComputedTorquePD(nominal, kp=args.omega**2, kd=2.0 * args.omega)  # ct-pd


def track_arm(args: argparse.Namespace) -> int:
    """Run ``scara-pin track --robot NAME | --urdf PATH`` (see the module docstring)."""
    from ..control.factory import ARM_CONTROLLERS, FUZZY_CONTROLLERS
    from ..model.arms import arm_variant, load_arm
    from ..report.tables import comparison_table, joint_units, metric_table, metrics_json
    from ..sim.metrics import tracking_metrics
    from ..sim.simulation import simulate
    from ..sim.trajectory import arm_motion

    if args.robot and args.urdf:
        raise ParameterError("give --robot NAME or --urdf PATH, not both")
    _refuse(
        args,
        ("--reading",),
        "is a thesis-arm option (how its fuzzy-ct reads the thesis FLC); drop it with --robot/--urdf",
    )
    _refuse(
        args,
        ("--scenario",),
        f"is a thesis-arm option (the thesis's motions); with --robot/--urdf use --motion "
        f"({', '.join(MOTIONS)})",
    )
    if args.motion == "p2p":
        _refuse(
            args,
            ("--frequency",),
            "applies to --motion sinusoid and circle; p2p is a 2 s quintic move by --amplitude: drop it",
        )
    if args.motion != "circle" and not args.payload and not args.html:
        _refuse(
            args,
            ("--frame",),
            "names the frame of --motion circle, of --payload and of the --html path; this run has "
            "none of them: drop it",
        )
    if args.motion == "circle" and args.amplitude <= 0.0:
        raise ParameterError(
            f"--amplitude {args.amplitude:g} is the radius of --motion circle: give a radius > 0 [m]"
        )
    if args.controller not in ARM_CONTROLLERS:
        arms = ", ".join(ARM_CONTROLLERS)
        raise ParameterError(f"--controller {args.controller} is for the thesis arm; for an arm use {arms}")
    if args.fis is not None and args.controller not in FUZZY_CONTROLLERS:
        fuzzy = ", ".join(c for c in ARM_CONTROLLERS if c in FUZZY_CONTROLLERS)
        raise ParameterError(f"--fis needs a fuzzy --controller ({fuzzy})")
    names = [args.controller] + ([c for c in ARM_CONTROLLERS if c != args.controller] if args.compare else [])
    others = [n for n in names if n not in _BANDWIDTH_CONTROLLERS]
    if args.omega is not None and others:
        instead = "drop --compare" if args.compare else "use --controller fuzzy-ct or ct-pd"
        raise ParameterError(
            f"--omega sets the bandwidth of {' and '.join(_BANDWIDTH_CONTROLLERS)}; {', '.join(others)} "
            f"{'have' if len(others) > 1 else 'has'} none: drop --omega, or {instead}"
        )
    if args.plot or args.html:
        if args.plot:
            raise ParameterError("--plot shows the thesis arm; for an arm use --save, --json or --html")
        _output("--html", args.html, (".html", ".htm"), "the animation")
    if args.save:
        _output("--save", args.save, (".npz",), "a result")
    fis = None
    if args.fis is not None:
        from ..fuzzy.fis_import import load_fis

        fis = load_fis(args.fis)
    nominal = load_arm(args.robot or args.urdf)
    plant = arm_variant(nominal, args.mass_error, args.payload, args.frame)
    trajectory = arm_motion(
        nominal, args.motion, args.amplitude, args.frequency, frame=args.frame, duration=args.duration
    )
    _check_static_load(plant, trajectory, args)
    runs = []
    for name in names:
        result = simulate(
            plant,
            _arm_controller(name, nominal, args, fis),
            trajectory,
            args.duration,
            args.dt,
            noise_std=args.noise if args.noise > 0 else None,
            seed=args.seed,
        )
        runs.append((result, tracking_metrics(result, effort_limit=plant.effort_limit)))
    result, metrics = runs[0]
    units = joint_units(plant)
    if args.save:
        print(f"saved {result.save(args.save)}", file=sys.stderr)
    if args.html:
        from ..viz.visualization import export_html

        export_html(result, args.html, robot=nominal, frame=args.frame)
        print(f"wrote {args.html}", file=sys.stderr)
    header = {
        "robot": nominal.params.name,
        "urdf": nominal.params.urdf,
        "joints": list(nominal.joint_names),
        "locked": dict(nominal.params.locked),
        "controller": result.metadata["controller"],
        "trajectory": trajectory.describe(),
        "duration": {"value": args.duration, "unit": "s"},
        "dt": {"value": args.dt, "unit": "s"},
        "plant": {
            "mass_scale": 1.0 + args.mass_error,
            "payload": [{"frame": f, "mass": m, "unit": "kg"} for f, m in plant.params.payload],
            "noise_std": args.noise,
            "seed": args.seed,
        },
        "friction_source": list(nominal.params.friction_source),
        "assumptions": "home configuration, armature 0, g0 = 9.81 m/s², friction absent from the URDF = 0",
    }
    if args.json:
        out = {"run": header, **metrics_json(metrics, units, published=False)}
        if args.compare:
            out["comparison"] = [metrics_json(m, units, published=False) for _, m in runs[1:]]
        print(finite_json(out))
    else:
        print(
            f"{args.controller} on {nominal.params.name} ({nominal.nv} joints"
            + (f"; locked {dict(nominal.params.locked)}" if nominal.params.locked else "")
            + f"), {trajectory.describe()['kind']} around home, {args.duration:g} s at dt = {args.dt:g} s\n"
            f"plant: link masses × {1.0 + args.mass_error:g} of the controller's model; "
            f"friction: {sorted(set(nominal.params.friction_source))}\nassumptions: {header['assumptions']}\n"
        )
        print(metric_table(metrics, units))
        if args.compare:
            print()
            print(comparison_table([m for _, m in runs], units, published=False))
    return 0
