from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from scara_pin import ScaraParameters
from scara_pin.cli import main


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "scara_pin", *args], capture_output=True, text=True, timeout=300
    )


def test_validate_json_exits_zero_on_the_shipped_urdf() -> None:
    out = _run("validate", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["passed"] is True
    assert report["cross_check"]["unexplained"] == []
    assert max(report["cross_check"]["corrected_max_abs_error"].values()) <= 1e-10


def test_validate_table(capsys: object) -> None:
    assert main(["validate", "--samples", "50"]) == 0
    text = capsys.readouterr().out  # type: ignore[attr-defined]
    assert "mass_matrix" in text and "PASSED" in text


def test_bad_input_exits_two_without_traceback(tmp_path: Path) -> None:
    out = _run("validate", "--urdf", str(tmp_path / "missing.urdf"))
    assert out.returncode == 2
    assert "URDF file not found" in out.stderr and "Traceback" not in out.stderr
    bad = tmp_path / "rr.urdf"
    bad.write_text(ScaraParameters().to_urdf().replace('type="prismatic"', 'type="revolute"'))
    out = _run("validate", "--urdf", str(bad))
    assert out.returncode == 2
    assert "not the thesis RRP SCARA chain" in out.stderr and "Traceback" not in out.stderr


def test_errata_command(capsys: object) -> None:
    assert main(["errata"]) == 0
    assert "A.38-h" in capsys.readouterr().out  # type: ignore[attr-defined]
