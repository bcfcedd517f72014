"""The ``scara-pin`` command.

Exit codes (the contract, also in the README):

- 0: success (every check passed);
- 1: a check failed (``validate`` found a disagreement);
- 2: bad input: any :class:`~scara_pin.core.exceptions.ScaraPinError`, a path that cannot be read
  or written, or a bad command line; one line ``scara-pin: error: ...`` on stderr;
- 3: an internal error (a bug): one line naming the exception and where to report it;
- 130: interrupted (Ctrl-C), the shell convention.

No traceback is shown unless ``--debug`` is given. ``--json`` output is strict JSON: a value
that is not a finite number is written as ``null`` and listed under ``non_finite_values``.
Every subcommand's ``--help`` states its defaults, units and exit codes.
"""

from __future__ import annotations

import argparse
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..control.factory import CONTROLLERS, FUZZY_CONTROLLERS
from ..control.readings import READINGS
from ..core.exceptions import ParameterError, ScaraPinError, ViewerError
from ..core.json_output import finite_json
from .arm import add_commands as add_arm_commands
from .arm import add_track_options, track_arm
from .audit import add_command as add_audit_command
from .checks import _check_static_load, _Given, _integer, _number, _output, _refuse
from .sweep import add_commands

__all__ = ["EXIT_BAD_INPUT", "EXIT_FAILED", "EXIT_INTERNAL", "EXIT_OK", "REPORT_TO", "main"]

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
"""Exit codes: pass, a check failed, bad input, internal error."""

REPORT_TO = "the scara_pin issue tracker (README, Development)"
"""Where internal errors are to be reported, named in their one-line message."""


EXIT_CODES = "exit codes: 0 passed, 1 a check failed, 2 bad input (message on stderr), 3 internal error"


class _Formatter(argparse.ArgumentDefaultsHelpFormatter):
    """Help with every default shown (not None/False, not already in the text)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if action.default is None or action.default is False or "default" in text:
            return text
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose help shows defaults and ends with the exit codes."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", _Formatter)
        kwargs.setdefault("epilog", EXIT_CODES)
        super().__init__(*args, **kwargs)
        for name in (None, "store"):  # every stored option records whether it was typed
            self.register("action", name, _Given)


def _validate(args: argparse.Namespace) -> int:
    from ..model.model_checks import check_model
    from ..report.tables import cross_check_table, cross_check_units, model_check_table
    from ..thesis.parameters import URDF_PATH
    from ..thesis.validation import cross_check

    path = args.urdf if args.urdf is not None else str(URDF_PATH)
    report = cross_check(urdf=path, samples=args.samples, seed=args.seed)
    physics = check_model(path, samples=min(args.samples, 100), seed=args.seed)
    passed = report.passed and physics.passed
    if args.json:
        print(
            finite_json(
                {
                    "urdf": path,
                    "passed": passed,
                    "cross_check": report.to_dict(),
                    "check_model": physics.to_dict(),
                    "units": {
                        "cross_check": cross_check_units(),
                        "check_model": "relative error [-]; mass_matrix_min_eigenvalue: min/max ratio [-]",
                        "entries": "printed_deviations are 0-based indices; tables and errata are 1-based",
                    },
                }
            )
        )
    else:
        print(f"URDF: {path}\n")
        print("Thesis closed form (corrected | printed) vs Pinocchio, max abs error:")
        print(cross_check_table(report))
        print("\nGeneric physics checks:")
        print(model_check_table(physics))
        print("PASSED" if physics.passed else f"FAILED: {physics.failures}")
    return 0 if passed else 1


def _plant(args: argparse.Namespace) -> tuple[Any, Any]:
    """Load the nominal arm (the controller's model) and the plant of ``args`` (payload, mass error)."""
    from ..thesis.parameters import ScaraParameters
    from ..thesis.robot import load_robot

    params = ScaraParameters()
    nominal = load_robot(params=params)
    # the plant is always its own Robot: plant and controller never share a pinocchio.Data
    plant = load_robot(params=params.with_payload(args.payload).with_mass_error(args.mass_error))
    return nominal, plant


def _header(args: argparse.Namespace, plant: Any) -> dict[str, Any]:
    """Describe the run: controller, scenario, timing and the plant, every number with its unit."""
    from ..report.tables import joint_units

    viscous, coulomb = plant.friction_coefficients
    units = joint_units(plant)
    return {
        "controller": args.controller,
        # how fuzzy-ct (the run's, or the compared one) reads its FLC; "acceleration" is the thesis's
        "reading": None if args.fis is not None else args.reading,
        "scenario": args.scenario,
        "duration": {"value": args.duration, "unit": "s"},
        "dt": {"value": args.dt, "unit": "s"},
        "plant": {
            "payload": {"value": args.payload, "unit": "kg", "on": "m3"},
            "mass_error": {"value": args.mass_error, "unit": "-", "on": "m1, m2 (scaled by 1 + value)"},
            "viscous_friction": {
                "value": viscous.tolist(),
                "unit": [f"{u.effort}·s/{u.position}" for u in units],
            },
            "coulomb_friction": {"value": coulomb.tolist(), "unit": [u.effort for u in units]},
            "noise_std": {"value": args.noise, "unit": [u.position for u in units], "seed": args.seed},
        },
        "nominal": "controller model: the nominal arm (no payload, exact masses)",
        "assumptions": "assumed values: masses, friction, limits (README 'The thesis arm and the assumed "
        "values'); the thesis gives only l1, l2, d3 and g0; every assumption: scara_pin.report.assumptions",
    }


def _header_text(h: dict[str, Any]) -> str:
    p = h["plant"]
    fv, fc = p["viscous_friction"], p["coulomb_friction"]

    def vec(x: dict[str, Any]) -> str:
        return ", ".join(f"{v:.3g} {u}" for v, u in zip(x["value"], x["unit"], strict=True))

    noise = p["noise_std"]["value"]
    noise_text = (
        f"{noise:g} [{', '.join(p['noise_std']['unit'])}] (seed {p['noise_std']['seed']})"
        if noise
        else "none"
    )
    reading = ""  # the thesis's reading (acceleration) goes without saying
    if h["controller"] == "fuzzy-ct" and h["reading"] not in (None, "acceleration"):
        reading = (
            " (FLC inputs in degrees / mm)"
            if h["reading"] == "degrees"
            else f" (FLC output read as a {h['reading']} correction)"
        )
    return (
        f"{h['controller']}{reading} on the {h['scenario']} scenario, {h['duration']['value']:g} s at "
        f"dt = {h['dt']['value']:g} s\n"
        f"plant: payload {p['payload']['value']:g} kg on m3, link mass error {p['mass_error']['value']:+g} "
        f"(m1, m2 × {1 + p['mass_error']['value']:g}), sensor noise std {noise_text}\n"
        f"plant friction (arm side): viscous {vec(fv)}; dry {vec(fc)}\n"
        f"{h['nominal']}\n{h['assumptions']}"
    )


def _controller_factory(args: argparse.Namespace) -> Any:
    """Return the controller factory: ``--reading`` names, and ``--fis FILE`` for the fuzzy loops."""
    from ..control.factory import make_controller
    from ..control.readings import make_track_controller

    if args.fis is None:
        return make_track_controller
    from ..fuzzy.fis_import import load_fis

    fis = load_fis(args.fis)
    return lambda name, nominal: make_controller(
        name, nominal, fis=fis if name in FUZZY_CONTROLLERS else None
    )


def _track(args: argparse.Namespace) -> int:
    from ..report.assumptions import REGISTRY
    from ..report.tables import comparison_table, joint_units, metric_table, metrics_json
    from ..sim.metrics import tracking_metrics
    from ..sim.simulation import simulate
    from ..sim.trajectory import scenario

    if args.robot or args.urdf:
        return track_arm(args)
    _refuse(
        args,
        ("--motion", "--amplitude", "--frequency", "--frame"),
        "is an option of a --robot/--urdf arm (its motion around home); the thesis arm follows "
        "--scenario thesis, circle or p2p: drop it, or give --robot NAME or --urdf PATH",
    )
    _refuse(
        args,
        ("--omega",),
        "sets the bandwidth of a --robot/--urdf arm's loop; the thesis arm runs its hand-set gains "
        "G1-G9: drop it (to change them: `scara-pin tune`, or omega in a sweep spec)",
    )
    if args.plot:
        from ..report.plotting import figure_formats

        _output("--plot", args.plot, figure_formats(), "a figure")
    if args.html:
        _output("--html", args.html, (".html", ".htm"), "the animation")
    if args.save:
        _output("--save", args.save, (".npz",), "a result")
    if args.fis is not None and args.controller not in FUZZY_CONTROLLERS:
        raise ParameterError(f"--fis needs a fuzzy --controller ({', '.join(FUZZY_CONTROLLERS)})")
    if args.fis is not None:
        _refuse(args, ("--reading",), "applies to the thesis FIS; drop it with --fis FILE")
    if args.controller != "fuzzy-ct" and not args.compare:
        _refuse(
            args,
            ("--reading",),
            f"is how fuzzy-ct reads its FLC; --controller {args.controller} has no such reading: drop "
            "it, or use --controller fuzzy-ct (or --compare, whose fuzzy-ct run takes it)",
        )
    make_controller = _controller_factory(args)
    nominal, plant = _plant(args)
    trajectory = scenario(args.scenario, nominal.params)
    _check_static_load(plant, trajectory, args)
    names = [args.controller] + ([c for c in CONTROLLERS if c != args.controller] if args.compare else [])
    if args.reading != "acceleration":  # fuzzy-ct under another reading of its FLC
        names = [f"{n} {args.reading}" if n == "fuzzy-ct" else n for n in names]
    runs = []
    for name in names:
        result = simulate(
            plant,
            make_controller(name, nominal),
            trajectory,
            args.duration,
            args.dt,
            noise_std=args.noise if args.noise > 0 else None,
            seed=args.seed,
        )
        runs.append((result, tracking_metrics(result)))
    result, metrics = runs[0]
    units = joint_units(plant)
    if args.save:
        path = result.save(args.save)
        print(f"saved {path}", file=sys.stderr)
    if args.plot:
        from ..report.plotting import plot_tracking, save_figure

        save_figure(plot_tracking(result, robot=plant), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.html:
        from ..viz.visualization import export_html

        export_html(result, args.html)
        print(f"wrote {args.html}", file=sys.stderr)
    header = _header(args, plant)
    if args.json:
        out = {"run": header, **metrics_json(metrics, units)}
        if args.compare:
            out["comparison"] = [metrics_json(m, units) for _, m in runs[1:]]
        out["assumptions"] = REGISTRY.to_dict()
        print(finite_json(out))
    else:
        print(_header_text(header))
        print(REGISTRY.summary(args.scenario, args.duration))
        print()
        print(metric_table(metrics, units))
        print()
        print(comparison_table([m for _, m in runs], units))
    return 0


def _play(args: argparse.Namespace) -> int:
    from ..model.arms import ROBOTS, load_arm
    from ..sim.result import SimulationResult
    from ..thesis.robot import load_robot
    from ..viz.visualization import Viewer, export_html

    if Path(args.result).is_file():
        with open(args.result, "rb") as fh:
            if fh.read(4) != b"PK\x03\x04":
                raise ParameterError(
                    f"RESULT {args.result}: not a result file (an .npz archive saved by "
                    "`scara-pin track --save OUT.npz`)"
                )
    if args.html:
        _output("--html", args.html, (".html", ".htm"), "the animation")
        _refuse(
            args,
            ("--speed",),
            "sets the rate of live playback; the --html page plays at 1x (change it in the page: Open "
            "Controls > Animations > timeScale): drop --speed, or drop --html to play live",
        )
        _refuse(
            args,
            ("--port", "--wait"),
            "applies to live playback (a server on 127.0.0.1); --html writes a file: drop it, or drop --html",
        )
    result = SimulationResult.load(args.result)
    arm = args.robot or args.arm_urdf
    plant = result.metadata.get("plant")
    stored = plant.get("name") if isinstance(plant, dict) else None
    named = stored if isinstance(stored, str) and stored in ROBOTS else None  # a result of a named arm
    if args.robot and named and args.robot != named:  # the same joint names (ur3, ur5, ur10) pass below
        raise ParameterError(
            f"--robot {args.robot}: the result is of the arm '{named}' (its metadata); give --robot "
            f"{named}, or drop --robot to draw the arm the result names"
        )
    if arm is None and args.urdf is None and named:  # it says which arm (never its stored path)
        arm = named
        print(f"the result is of the arm '{named}' (its metadata): drawing that arm", file=sys.stderr)
    if arm is not None:
        robot = load_arm(arm)
    else:
        if args.frame:
            raise ParameterError("--frame applies to a generic arm: give --robot NAME or --arm-urdf PATH")
        robot = load_robot(args.urdf) if args.urdf else load_robot()
    result.check_joint_names(robot.joint_names)
    if args.html:
        export_html(result, args.html, robot=robot, frame=args.frame)
        print(f"wrote {args.html}", file=sys.stderr)
        return 0
    with Viewer(robot, port=args.port) as viewer:
        if not viewer.wait_for_browser(timeout=args.wait):
            raise ViewerError(
                f"no browser connected to {viewer.url} within {args.wait:g} s; open it and retry"
            )
        viewer.play(result, speed=args.speed, frame=args.frame)
    return 0


def _errata(args: argparse.Namespace) -> int:
    from ..thesis.errata import ERRATA, errata_markdown

    if args.markdown:
        print(errata_markdown(), end="")
        return 0
    for e in ERRATA:
        print(f"{e.id:<22} eq. {e.equation:<28} {e.kind:<11} {e.quantity}")
        print(f"{'':<22} printed:   {e.printed}\n{'':<22} corrected: {e.corrected}")
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="scara-pin",
        description="The thesis SCARA arm in Pinocchio: validation, errata, tracking, playback, "
        "sweeps, tuning. Units: SI; joints 1-2 are revolute [rad, rad/s, N·m], joint 3 prismatic "
        "[m, m/s, N]. `scara-pin COMMAND --help` describes each command.",
    )
    parser.add_argument(
        "--debug", action="store_true", help="show the full traceback of an error (for bug reports)"
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    val = sub.add_parser(
        "validate",
        help="cross-check the thesis closed form against Pinocchio and yourdfpy",
        description="Evaluate the thesis closed form (DH kinematics, IK, D(q), h(q, q̇), g), "
        "corrected and as printed, against Pinocchio at seeded random states, check that the "
        "printed form deviates exactly at the entries the errata list (1-based, as in "
        "docs/errata.md), and run the generic physics checks (relative errors [-]) on the URDF.",
    )
    val.add_argument("--urdf", metavar="PATH", help="RRP SCARA URDF (default: the shipped thesis arm)")
    val.add_argument("--json", action="store_true", help="print one JSON object (with units), not tables")
    val.add_argument("--samples", type=_integer("--samples", 1), default=1000, help="random states [-]")
    val.add_argument("--seed", type=int, default=0, help="seed of the random states")
    val.set_defaults(func=_validate)

    trk = sub.add_parser(
        "track",
        help="simulate a closed-loop tracking run and report its errors",
        description="Simulate the arm (Pinocchio plant, dry and viscous friction) following a "
        "desired motion under a control law, then print the per-joint errors with their units "
        "beside the thesis's 0.012 (a number without unit in the thesis; compared per joint in "
        "rad or m). --payload and --mass-error change the plant only; the controller keeps the "
        "nominal model. Outputs (--plot, --html, --save) are checked before the run (their folder must "
        "exist: none is created); a plant whose "
        "gravity load exceeds an effort limit is refused before the run (exit 2).",
    )
    trk.add_argument("--controller", choices=CONTROLLERS, default="fuzzy-ct", help="control law")
    trk.add_argument(
        "--fis",
        metavar="FILE",
        help="run the fuzzy controller with this TSK system (MATLAB .fis or fuzzylite .fll)",
    )
    trk.add_argument(
        "--reading",
        choices=READINGS,
        default="acceleration",
        help="how fuzzy-ct reads the FLC output / inputs (scara_pin.control.readings); fuzzy-ct only "
        "(with --compare: its run), not with --fis",
    )
    trk.add_argument(
        "--scenario", choices=("thesis", "circle", "p2p"), default="thesis", help="desired motion"
    )
    trk.add_argument(
        "--payload",
        type=_number("the extra plant payload on m3", "kg", low=0.0),
        default=0.0,
        metavar="KG",
        help="extra plant payload on m3 [kg], >= 0",
    )
    trk.add_argument(
        "--mass-error",
        type=_number("the link mass error", "-", low=-1.0, strict=True),
        default=0.0,
        metavar="FRAC",
        help="plant link masses m1, m2 scaled by 1 + FRAC [-], FRAC > -1 (the controller's model is nominal)",
    )
    trk.add_argument(
        "--noise",
        type=_number("the sensor noise std", "rad, rad, m", low=0.0),
        default=0.0,
        metavar="STD",
        help="position sensor noise std [rad, rad, m], >= 0 (0: none)",
    )
    trk.add_argument(
        "--duration",
        type=_number("the simulated time", "s", low=0.0, strict=True),
        default=10.0,
        metavar="S",
        help="simulated time [s], > 0, a multiple of the 1 ms control period",
    )
    trk.add_argument(
        "--dt",
        type=_number("the integration step", "s", low=0.0, strict=True),
        default=1e-3,
        metavar="S",
        help="integration substep of the plant [s], > 0; the 1 ms control period must be a whole multiple",
    )
    trk.add_argument("--seed", type=int, default=0, help="noise seed")
    trk.add_argument("--compare", action="store_true", help="also run the other controllers, side by side")
    trk.add_argument("--json", action="store_true", help="print one JSON object (with units)")
    trk.add_argument("--save", metavar="OUT.npz", help="save the result (atomic)")
    trk.add_argument(
        "--plot",
        metavar="OUT.png",
        help="write the thesis Fig. 4.4-4.15 grid plus a log |e| row; any suffix matplotlib writes "
        "(.png, .pdf, .svg, ...; needs matplotlib)",
    )
    trk.add_argument("--html", metavar="OUT.html", help="write a standalone meshcat animation (.html)")
    add_track_options(trk)
    trk.set_defaults(func=_track)

    add_arm_commands(sub)
    ply = sub.add_parser(
        "play",
        help="play a saved result in the browser (live meshcat) or write standalone HTML",
        description="Replay a result saved by `scara-pin track --save OUT.npz`: live in a "
        "browser on this machine (a meshcat server on 127.0.0.1) or, with --html, as one "
        "self-contained page that plays offline.",
    )
    ply.add_argument("result", metavar="RESULT.npz", help="a result saved by `scara-pin track --save`")
    ply.add_argument(
        "--html",
        metavar="OUT.html",
        help="write a standalone animation instead of serving it live (plays at 1x; its folder must exist)",
    )
    ply.add_argument(
        "--speed",
        type=_number("the playback speed", "-", low=0.0, strict=True),
        default=1.0,
        help="live playback speed factor [-], > 0 (not with --html)",
    )
    ply.add_argument(
        "--port",
        type=_integer("--port", 1, 65535),
        default=None,
        help="HTTP port on 127.0.0.1, 1-65535 (default: first free from 7000; not with --html)",
    )
    ply.add_argument(
        "--wait",
        type=_number("the wait for a browser", "s", low=0.0),
        default=120.0,
        metavar="S",
        help="seconds to wait for a browser [s], >= 0 (not with --html)",
    )
    from ..model.arms import ROBOTS

    arm = ply.add_mutually_exclusive_group()
    arm.add_argument(
        "--urdf", metavar="PATH", help="thesis-arm URDF the result was produced with (default: shipped arm)"
    )
    arm.add_argument(
        "--robot",
        choices=tuple(ROBOTS),
        help="the named arm a `track --robot` result is of (default: the one its metadata names)",
    )
    arm.add_argument("--arm-urdf", metavar="PATH", help="the URDF of the generic arm the result is of")
    ply.add_argument("--frame", help="frame whose path is drawn for a generic arm (default: its last link)")
    ply.set_defaults(func=_play)

    add_commands(sub)  # sweep, tune

    err = sub.add_parser(
        "errata",
        help="list the thesis errata",
        description="List every erratum of the thesis: id, equation, kind, printed and corrected form.",
    )
    err.add_argument("--markdown", action="store_true", help="print the full Markdown document")
    err.set_defaults(func=_errata)
    add_audit_command(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code (0 pass, 1 failed, 2 bad input, 3 internal)."""
    words = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in words  # accepted anywhere on the line
    args = _parser().parse_args([w for w in words if w != "--debug"])  # exits 2 on a bad line
    args.debug = debug
    try:
        code: int = args.func(args)
    except KeyboardInterrupt:
        print("scara-pin: interrupted", file=sys.stderr)
        return 130
    except (ScaraPinError, OSError) as e:  # bad input, or a path that cannot be read or written
        if args.debug:
            traceback.print_exc()
        print(f"scara-pin: error: {_one_line(e)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as e:  # a bug: never a raw traceback, unless --debug
        if args.debug:
            traceback.print_exc()
        print(
            f"scara-pin: internal error ({type(e).__name__}: {' '.join(_one_line(e).split())}); "
            f"this is a bug, please report it to {REPORT_TO} with the output of the command run with --debug",
            file=sys.stderr,
        )
        return EXIT_INTERNAL
    return code


def _one_line(e: BaseException) -> str:
    """Return the message of ``e`` (an OSError as 'what: path', without its errno prefix)."""
    if isinstance(e, OSError) and not isinstance(e, ScaraPinError) and e.strerror:
        where = f" '{e.filename}'" if e.filename is not None else ""
        return f"{e.strerror}{where}"
    return str(e) or type(e).__name__


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
