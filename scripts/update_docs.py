"""Regenerate the documentation that is derived from code.

- ``docs/errata.md`` from ``scara_pin.ERRATA``;
- the README blocks between ``<!-- BEGIN name -->`` and ``<!-- END name -->`` markers:
  ``assumptions`` (parameter table) and ``errata`` (summary table). The ``reproduction``
  block and ``docs/reproduction.md`` come from ``scripts/make_reproduction.py``.

Run from anywhere: ``python scripts/update_docs.py``. Tests fail when these are stale.
"""

from __future__ import annotations

import re
from pathlib import Path

from scara_pin.thesis.errata import errata_markdown, errata_summary_markdown
from scara_pin.thesis.parameters import assumptions_markdown

REPO = Path(__file__).resolve().parents[1]


def replace_block(text: str, name: str, body: str) -> str:
    """Replace the body of the marked block ``name`` in ``text``."""
    pattern = re.compile(rf"(<!-- BEGIN {name} -->\n).*?(<!-- END {name} -->)", re.DOTALL)
    if not pattern.search(text):
        raise SystemExit(f"README.md has no <!-- BEGIN {name} --> ... <!-- END {name} --> block")
    return pattern.sub(lambda m: m.group(1) + body + m.group(2), text)


def main() -> None:
    """Rewrite the generated files in place."""
    (REPO / "docs").mkdir(exist_ok=True)
    (REPO / "docs" / "errata.md").write_text(errata_markdown(), encoding="utf-8")
    readme = REPO / "README.md"
    text = readme.read_text(encoding="utf-8")
    text = replace_block(text, "assumptions", assumptions_markdown())
    text = replace_block(text, "errata", errata_summary_markdown())
    readme.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
