"""``scara-pin audit``: the symbolic audit of every thesis equation (needs SymPy).

Exit codes: 0 when every printed object differs from the derivation exactly where its
erratum record says and every corrected form equals it; 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

__all__ = ["add_command"]


def _audit(args: argparse.Namespace) -> int:
    start = time.perf_counter()
    from ..thesis.audit import audit, record_evidence

    report = audit()
    elapsed = time.perf_counter() - start
    evidence = record_evidence(report)
    failed = [i for i in report.items if not i.passed]
    if args.json:
        out = report.to_dict() | {"seconds": round(elapsed, 3)}
        print(json.dumps(out, indent=2, ensure_ascii=False))
    elif args.markdown:
        print(report.markdown(), end="")
    else:
        errata = sum(not i.comparison.equal for i in report.items)
        print(
            f"symbolic audit of thesis chapter 2 and Appendix A: {len(report.items)} printed objects, "
            f"{errata} with errata, {len(evidence)} records evidenced, {elapsed:.1f} s"
        )
        for rid, ok in evidence.items():
            print(f"  {'ok ' if ok else 'BAD'} {rid}")
    for item in failed:
        eq = item.equation
        print(f"scara-pin audit: ({eq.number}) {eq.label}: printed and derived disagree with the record")
    return 0 if report.passed and all(evidence.values()) else 1


def add_command(sub: Any) -> None:
    """Register ``audit`` on the ``scara-pin`` subcommand parser ``sub``."""
    cmd = sub.add_parser(
        "audit",
        help="audit every equation of thesis chapter 2 and Appendix A symbolically (needs SymPy)",
    )
    fmt = cmd.add_mutually_exclusive_group()
    fmt.add_argument("--markdown", action="store_true", help="print the per-equation Markdown table")
    fmt.add_argument("--json", action="store_true", help="print one JSON object")
    cmd.set_defaults(func=_audit)
