"""The ``scara-pin`` command.

Exit codes: 0 success (all checks passed), 1 a check failed, 2 bad input (a
:class:`~scara_pin.exceptions.ScaraPinError`, reported on stderr without a traceback).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from .exceptions import ScaraPinError

__all__ = ["main"]


def _validate(args: argparse.Namespace) -> int:
    from . import URDF_PATH
    from .model_checks import check_model
    from .parameters import ScaraParameters
    from .validation import cross_check

    path = args.urdf if args.urdf is not None else str(URDF_PATH)
    params = ScaraParameters.from_urdf(path)
    report = cross_check(params, samples=args.samples, seed=args.seed)
    physics = check_model(path, samples=min(args.samples, 100), seed=args.seed)
    passed = report.passed and physics.passed
    if args.json:
        print(
            json.dumps(
                {
                    "urdf": path,
                    "passed": passed,
                    "cross_check": report.to_dict(),
                    "check_model": physics.to_dict(),
                },
                indent=2,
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
        description="The thesis SCARA arm in Pinocchio: validation, errata, tracking, playback.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    val = sub.add_parser("validate", help="cross-check the thesis closed form against Pinocchio and yourdfpy")
    val.add_argument("--urdf", metavar="PATH", help="RRP SCARA URDF (default: the shipped thesis arm)")
    val.add_argument("--json", action="store_true", help="print one JSON object instead of tables")
    val.add_argument("--samples", type=int, default=1000, help="random states (default 1000)")
    val.add_argument("--seed", type=int, default=0, help="seed of the random states (default 0)")
    val.set_defaults(func=_validate)

    err = sub.add_parser("errata", help="list the thesis errata")
    err.add_argument("--markdown", action="store_true", help="print the full Markdown document")
    err.set_defaults(func=_errata)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except ScaraPinError as e:
        print(f"scara-pin: error: {e}", file=sys.stderr)
        return 2
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
