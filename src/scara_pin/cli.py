"""The ``scara-pin`` command.

Exit codes (the contract, also in the README):

- 0: success (every check passed);
- 1: a check failed (``validate`` found a disagreement);
- 2: bad input: any :class:`~scara_pin.exceptions.ScaraPinError`, a path that cannot be read
  or written, or a bad command line; one line ``scara-pin: error: ...`` on stderr;
- 3: an internal error (a bug): one line naming the exception and where to report it;
- 130: interrupted (Ctrl-C), the shell convention.

No traceback is shown unless ``--debug`` is given. ``--json`` output is strict JSON: a value
that is not a finite number is written as ``null`` and listed under ``non_finite_values``.
"""

from __future__ import annotations

import argparse
import math
import sys
import traceback
from collections.abc import Sequence
from typing import Any

from .cli_audit import add_command as add_audit_command
from .cli_sweep import add_commands
from .control import CONTROLLERS, FUZZY_CONTROLLERS
from .control_readings import READINGS
from .exceptions import ParameterError, ScaraPinError, ViewerError
from .json_output import finite_json

__all__ = ["EXIT_BAD_INPUT", "EXIT_FAILED", "EXIT_INTERNAL", "EXIT_OK", "REPORT_TO", "main"]

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
"""Exit codes: pass, a check failed, bad input, internal error."""

REPORT_TO = "the scara_pin issue tracker (README, Development)"
"""Where internal errors are to be reported, named in their one-line message."""


def _validate(args: argparse.Namespace) -> int:
    from . import URDF_PATH
    from .model_checks import check_model
    from .validation import cross_check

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
                }
            )
        )
    else:
        print(f"URDF: {path}\n")
        print("Thesis closed form (corrected | printed) vs Pinocchio, max abs error:")
        print(report.table())
        print("\nGeneric physics checks (relative errors):")
        for name, err in physics.errors.items():
            print(f"  {name:<28}{err:>12.3e}")
        print("PASSED" if physics.passed else f"FAILED: {physics.failures}")
    return 0 if passed else 1


def _track_one(name: str, args: argparse.Namespace) -> tuple[Any, Any]:
    make_controller = _controller_factory(args)
    from .metrics import tracking_metrics
    from .parameters import ScaraParameters
    from .robot import load_robot
    from .simulation import simulate
    from .trajectory import scenario

    params = ScaraParameters()
    nominal = load_robot(params=params)  # the controller's model
    # the plant is always its own Robot: plant and controller never share a pinocchio.Data
    plant = load_robot(params=params.with_payload(args.payload).with_mass_error(args.mass_error))
    controller = make_controller(name, nominal)
    result = simulate(
        plant,
        controller,
        scenario(args.scenario, params),
        args.duration,
        args.dt,
        noise_std=args.noise if args.noise > 0 else None,
        seed=args.seed,
    )
    return result, tracking_metrics(result)


def _controller_factory(args: argparse.Namespace) -> Any:
    """Return the controller factory: ``--reading`` names, and ``--fis FILE`` for the fuzzy loops."""
    from .control import make_controller
    from .control_readings import make_track_controller

    if args.fis is None:
        return make_track_controller
    from .fis_import import load_fis

    fis = load_fis(args.fis)
    return lambda name, model: make_controller(name, model, fis=fis if name in FUZZY_CONTROLLERS else None)


def _track(args: argparse.Namespace) -> int:
    from .metrics import comparison_table, metric_table

    if args.payload < 0 or args.mass_error <= -1 or args.noise < 0:
        raise ParameterError("need --payload >= 0 kg, --mass-error > -1 and --noise >= 0")
    if args.fis is not None and args.controller not in FUZZY_CONTROLLERS:
        raise ParameterError(f"--fis needs a fuzzy --controller ({', '.join(FUZZY_CONTROLLERS)})")
    if args.fis is not None and args.reading != "acceleration":
        raise ParameterError("--reading applies to the thesis FIS; drop it with --fis FILE")
    names = [args.controller] + ([c for c in CONTROLLERS if c != args.controller] if args.compare else [])
    if args.reading != "acceleration":  # fuzzy-ct under another reading of its FLC
        names = [f"{n} {args.reading}" if n == "fuzzy-ct" else n for n in names]
    runs = [_track_one(name, args) for name in names]
    result, metrics = runs[0]
    if args.save:
        path = result.save(args.save)
        print(f"saved {path}", file=sys.stderr)
    if args.plot:
        from .plotting import plot_tracking, save_figure

        save_figure(plot_tracking(result), args.plot)
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.html:
        from .visualization import export_html

        export_html(result, args.html)
        print(f"wrote {args.html}", file=sys.stderr)
    from .assumptions import REGISTRY

    if args.json:
        out = metrics.to_dict()
        if args.compare:
            out["comparison"] = [m.to_dict() for _, m in runs[1:]]
        out["assumptions"] = REGISTRY.to_dict()
        print(finite_json(out))
    else:
        print(REGISTRY.summary(args.scenario, args.duration))
        print(metric_table(metrics))
        print()
        print(comparison_table([m for _, m in runs]))
    return 0


def _play(args: argparse.Namespace) -> int:
    from .result import SimulationResult
    from .robot import load_robot
    from .visualization import Viewer, export_html

    if not (math.isfinite(args.wait) and args.wait >= 0.0):
        raise ParameterError(f"--wait must be a finite number of seconds >= 0, got {args.wait}")
    if not (math.isfinite(args.speed) and args.speed > 0.0):
        raise ParameterError(f"--speed must be a finite factor > 0, got {args.speed}")
    result = SimulationResult.load(args.result)
    robot = load_robot(args.urdf) if args.urdf else load_robot()
    result.check_joint_names(robot.joint_names)
    if args.html:
        export_html(result, args.html, robot=robot)
        print(f"wrote {args.html}", file=sys.stderr)
        return 0
    with Viewer(robot, port=args.port) as viewer:
        if not viewer.wait_for_browser(timeout=args.wait):
            raise ViewerError(
                f"no browser connected to {viewer.url} within {args.wait:g} s; open it and retry"
            )
        viewer.play(result, speed=args.speed)
    return 0


def _errata(args: argparse.Namespace) -> int:
    from .errata import ERRATA, errata_markdown

    if args.markdown:
        print(errata_markdown(), end="")
        return 0
    for e in ERRATA:
        print(f"{e.id:<22} eq. {e.equation:<28} {e.kind:<11} {e.quantity}")
        print(f"{'':<22} printed:   {e.printed}\n{'':<22} corrected: {e.corrected}")
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="scara-pin",
        description="The thesis SCARA arm in Pinocchio: validation, errata, tracking, playback, "
        "sweeps, tuning.",
    )
    parser.add_argument(
        "--debug", action="store_true", help="show the full traceback of an error (for bug reports)"
    )
    sub = parser.add_subparsers(dest="command", required=True)

    val = sub.add_parser("validate", help="cross-check the thesis closed form against Pinocchio and yourdfpy")
    val.add_argument("--urdf", metavar="PATH", help="RRP SCARA URDF (default: the shipped thesis arm)")
    val.add_argument("--json", action="store_true", help="print one JSON object instead of tables")
    val.add_argument("--samples", type=int, default=1000, help="random states (default 1000)")
    val.add_argument("--seed", type=int, default=0, help="seed of the random states (default 0)")
    val.set_defaults(func=_validate)

    trk = sub.add_parser("track", help="simulate a closed-loop tracking run and report its errors")
    trk.add_argument(
        "--controller", choices=CONTROLLERS, default="fuzzy-ct", help="control law (default fuzzy-ct)"
    )
    trk.add_argument(
        "--scenario", choices=("thesis", "circle", "p2p"), default="thesis", help="desired motion"
    )
    trk.add_argument(
        "--fis",
        metavar="FILE",
        help="run the fuzzy controller with this TSK system (MATLAB .fis or fuzzylite .fll)",
    )
    trk.add_argument(
        "--payload", type=float, default=0.0, metavar="KG", help="extra plant payload on m3 [kg]"
    )
    trk.add_argument(
        "--mass-error",
        type=float,
        default=0.0,
        metavar="FRAC",
        help="plant link masses m1, m2 scaled by 1 + FRAC (the controller's model is nominal)",
    )
    trk.add_argument(
        "--noise", type=float, default=0.0, metavar="STD", help="position sensor noise std [rad, m]"
    )
    trk.add_argument(
        "--duration", type=float, default=10.0, metavar="S", help="simulated time [s] (default 10)"
    )
    trk.add_argument(
        "--dt", type=float, default=1e-3, metavar="S", help="integration step [s] (default 0.001)"
    )
    trk.add_argument(
        "--reading",
        choices=READINGS,
        default="acceleration",
        help="how fuzzy-ct reads the FLC output / inputs (scara_pin.control_readings; default acceleration)",
    )
    trk.add_argument("--seed", type=int, default=0, help="noise seed")
    trk.add_argument("--compare", action="store_true", help="also run the other controllers, side by side")
    trk.add_argument("--json", action="store_true", help="print one JSON object")
    trk.add_argument("--save", metavar="OUT.npz", help="save the result (atomic)")
    trk.add_argument(
        "--plot", metavar="OUT.png", help="write the thesis Fig. 4.4-4.15 grid (needs matplotlib)"
    )
    trk.add_argument("--html", metavar="OUT.html", help="write a standalone meshcat animation")
    trk.set_defaults(func=_track)

    ply = sub.add_parser(
        "play", help="play a saved result in the browser (live meshcat) or write standalone HTML"
    )
    ply.add_argument("result", metavar="RESULT.npz", help="a result saved by `scara-pin track --save`")
    ply.add_argument(
        "--html", metavar="OUT.html", help="write a standalone animation instead of serving it live"
    )
    ply.add_argument("--speed", type=float, default=1.0, help="playback speed factor (default 1)")
    ply.add_argument(
        "--port", type=int, default=None, help="HTTP port on 127.0.0.1 (default: first free from 7000)"
    )
    ply.add_argument(
        "--wait", type=float, default=120.0, metavar="S", help="seconds to wait for a browser (default 120)"
    )
    ply.add_argument(
        "--urdf", metavar="PATH", help="URDF the result was produced with (default: shipped arm)"
    )
    ply.set_defaults(func=_play)

    add_commands(sub)  # sweep, tune

    err = sub.add_parser("errata", help="list the thesis errata")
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
