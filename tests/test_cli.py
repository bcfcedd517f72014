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


def test_track_json_schema_and_save(tmp_path: Path) -> None:
    out = _run(
        "track",
        "--duration",
        "2",
        "--json",
        "--save",
        str(tmp_path / "run.npz"),
        "--plot",
        str(tmp_path / "run.png"),
    )
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["scenario"] == "thesis" and report["controller"] == "fuzzy-ct"
    assert [j["name"] for j in report["joints"]] == ["joint1", "joint2", "joint3"]
    for j in report["joints"]:
        assert set(j) == {
            "name",
            "max_abs_position_error",
            "rms_position_error",
            "max_abs_velocity_error",
            "rms_velocity_error",
            "max_abs_torque",
            "effort_limit",
        }
        assert 0 < j["max_abs_position_error"] <= 0.012
    assert len(report["steady_max_abs_position_error"]) == 3
    from scara_pin.result import SimulationResult

    saved = SimulationResult.load(tmp_path / "run.npz")
    assert saved.metadata["controller"]["kind"] == "fuzzy-ct"
    assert (tmp_path / "run.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_track_compare_table(capsys: object) -> None:
    assert main(["track", "--duration", "1", "--compare", "--payload", "1.0", "--mass-error", "0.2"]) == 0
    text = capsys.readouterr().out  # type: ignore[attr-defined]
    for name in (
        "fuzzy-ct (this run)",
        "fuzzy-pd (this run)",
        "pid (this run)",
        "ct-pd (this run)",
        "thesis TSK (ch. 4) (published)",
        "ref. [1] ANNIT2FL",
        "ref. [4]",
    ):
        assert name in text


def test_track_bad_input_exits_two() -> None:
    out = _run("track", "--payload", "-1")
    assert out.returncode == 2 and "payload" in out.stderr
    out = _run("track", "--duration", "0.0005")
    assert out.returncode == 2 and "multiple of the controller period" in out.stderr


def test_play_writes_standalone_html(tmp_path: Path, short_result: object) -> None:
    from scara_pin.result import SimulationResult

    assert isinstance(short_result, SimulationResult)
    saved = short_result.save(tmp_path / "run.npz")
    assert main(["play", str(saved), "--html", str(tmp_path / "run.html")]) == 0
    page = (tmp_path / "run.html").read_text(encoding="utf-8")
    assert "MeshCat" in page and "<script src=" not in page


def test_play_bad_inputs_exit_two(tmp_path: Path, capsys: object) -> None:
    assert main(["play", str(tmp_path / "missing.npz"), "--html", str(tmp_path / "x.html")]) == 2
    (tmp_path / "junk.npz").write_bytes(b"PK\x03\x04 not really")
    assert main(["play", str(tmp_path / "junk.npz"), "--html", str(tmp_path / "x.html")]) == 2
    err = capsys.readouterr().err  # type: ignore[attr-defined]
    assert "result file not found" in err and "truncated" in err
    assert not (tmp_path / "x.html").exists()
