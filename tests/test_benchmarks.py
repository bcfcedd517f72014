"""The benchmark harness runs (tiny sizes): it checks the harness, not the speed."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

RUN = Path(__file__).resolve().parents[1] / "benchmarks" / "run.py"


@pytest.mark.slow  # ≈ 17 s: every section of the harness
@pytest.mark.skipif(not RUN.exists(), reason="source tree not present")
def test_benchmark_smoke_run_reports_every_section() -> None:
    out = subprocess.run(
        [sys.executable, str(RUN), "--smoke", "--json"], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    sections = {row["section"] for row in report["rows"]}
    assert sections == {"TSK", "rollout", "batch", "tune", "arm", "dynamics"}
    assert all(row["value"] > 0 for row in report["rows"])
    names = {c["name"] for c in report["checks"]}
    assert "TSK one robot (3 joints) per call <= 10 µs" in names
    assert "simulate_batch panda B=10 >= 50% of bare abaInParallel" in names
    assert report["machine"]["cores"]
