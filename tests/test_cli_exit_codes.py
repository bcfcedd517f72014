"""The CLI exit-code contract (issue 16): 0 pass, 1 a check failed, 2 bad input, 3 internal error."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from scara_pin.cli import main as cli
from scara_pin.cli.main import REPORT_TO, main
from scara_pin.core.json_output import NON_FINITE_KEY, finite_json
from scara_pin.sim.result import SimulationResult


def _strict(text: str) -> object:
    def refuse(name: str) -> object:
        raise AssertionError(f"JSON holds {name}")

    return json.loads(text, parse_constant=refuse)


def test_internal_error_is_one_line_and_exit_3(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def bug(args: object) -> int:
        table: dict[str, int] = {}
        return table["missing"]  # a genuine KeyError, as a bug would raise

    monkeypatch.setattr(cli, "_errata", bug)
    assert main(["errata"]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "internal error (KeyError" in err and REPORT_TO in err and "--debug" in err
    assert main(["errata", "--debug"]) == 3
    err = capsys.readouterr().err
    assert "Traceback" in err and "KeyError" in err


def test_bad_input_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["play", str(tmp_path / "missing.npz"), "--html", str(tmp_path / "x.html")]) == 2
    assert main(["validate", "--urdf", str(tmp_path)]) == 2  # a directory
    with pytest.raises(SystemExit) as bad_line:  # an option out of range: argparse, exit 2
        main(["validate", "--samples", "0"])
    assert bad_line.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("scara-pin: error:") == 2
    assert "scara-pin validate: error: argument --samples: 0 is out of range: --samples must be >= 1" in err
    with pytest.raises(SystemExit) as info:
        main(["track", "--controller", "nope"])
    assert info.value.code == 2


@pytest.mark.parametrize(
    ("args", "message"),
    [  # each was an internal error (exit 3) or ran without bound
        (["track", "--seed", "-5", "--noise", "0.001", "--duration", "0.05"], "seed must be an integer >= 0"),
        (["sweep", "{spec}", "--workers", "99999999999999999999"], "above the limit workers = 256"),
        (["tune", "--duration", "0.05", "--budget", "99999999999999999999"], "above the limit sweep_rows"),
    ],
)
def test_user_mistakes_are_bad_input_not_internal_errors(
    args: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = str(Path(__file__).parents[1] / "examples" / "payload_sweep.toml")
    assert main([a.format(spec=spec) for a in args]) == 2
    err = capsys.readouterr().err
    assert message in err and "internal error" not in err


def test_an_unwritable_output_fails_before_the_run_and_keeps_the_saved_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    keep = tmp_path / "keep.npz"
    keep.write_bytes(b"precious")
    # /proc passes the folder checks (it exists; root may write there) but takes no new file
    for bad in (["--html", "/proc/x.html"], ["--plot", "/proc/x.png"]):
        assert main(["track", "--duration", "0.05", "--save", str(keep), *bad]) == 2
        err = capsys.readouterr().err
        assert "cannot write in '/proc'" in err or "not writable" in err  # as root, or not
        assert keep.read_bytes() == b"precious"  # the run never started: nothing was replaced


def test_save_to_a_directory_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["track", "--duration", "0.01", "--save", str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_play_wait_nan_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """v0.1: `play --wait nan` never returned."""
    t = np.linspace(0.0, 0.01, 11)
    z = np.zeros((11, 3))
    path = SimulationResult(t, z, z, z, z, z, z).save(tmp_path / "run.npz")
    for flag, value in (("--wait", "nan"), ("--wait", "-1"), ("--speed", "nan"), ("--speed", "0")):
        proc = subprocess.run(
            [sys.executable, "-m", "scara_pin", "play", str(path), flag, value],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert proc.returncode == 2, proc.stderr
        assert flag in proc.stderr and "Traceback" not in proc.stderr


def test_validate_passes_with_exit_0_and_strict_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", "--json", "--samples", "20"]) == 0
    out = _strict(capsys.readouterr().out)
    assert isinstance(out, dict) and out["passed"] is True


def test_non_finite_values_become_null_with_an_explanation() -> None:
    text = finite_json(
        {"a": math.nan, "b": [1.0, math.inf, np.float64(-np.inf)], "c": {"d": np.array([np.nan])}}
    )
    out = _strict(text)
    assert isinstance(out, dict)
    assert out["a"] is None and out["b"] == [1.0, None, None] and out["c"] == {"d": [None]}
    assert out[NON_FINITE_KEY] == {
        "meaning": "these values were not finite numbers and are written as null",
        "$.a": "NaN",
        "$.b[1]": "Infinity",
        "$.b[2]": "-Infinity",
        "$.c.d[0]": "NaN",
    }
    assert NON_FINITE_KEY not in _strict(finite_json({"a": 1.0}))  # type: ignore[operator]
