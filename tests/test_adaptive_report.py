"""docs/adaptive.md and docs/adaptive.png are what scripts/make_adaptive_report.py writes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "scripts" / "make_adaptive_report.py"


def _png_size(data: bytes) -> tuple[int, int]:
    assert data.startswith(b"\x89PNG\r\n\x1a\n")
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_tuned_gains_input_is_complete() -> None:
    record = json.loads((REPO / "docs" / "adaptive_tuned_gains.json").read_text())
    assert all(len(record[k]) == 3 for k in ("omega", "zeta", "error_range"))
    assert record["call"]["seed"] == 0 and record["call"]["budget"] > 0


@pytest.mark.slow
def test_adaptive_report_is_in_sync(tmp_path: Path) -> None:
    """Regenerate the report (≈ 15 s of CPU) and compare it with the committed one."""
    subprocess.run([sys.executable, str(SCRIPT), "--out-dir", str(tmp_path)], check=True, capture_output=True)
    fresh = (tmp_path / "adaptive.md").read_text()
    committed = (REPO / "docs" / "adaptive.md").read_text()
    assert fresh == committed, "docs/adaptive.md is stale: run python scripts/make_adaptive_report.py"
    assert "| integral (fuzzy-ct-i) |" in fresh and fresh.count("| yes |") >= 2
    png, old = (tmp_path / "adaptive.png").read_bytes(), (REPO / "docs" / "adaptive.png").read_bytes()
    assert _png_size(png) == _png_size(old) and len(old) < 300_000
    assert abs(len(png) - len(old)) < 0.05 * len(old)
