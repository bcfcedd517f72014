from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from scara_pin import ScaraParameters
from scara_pin.cli.main import main
from scara_pin.control.factory import CONTROLLERS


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
            "units",
            "thesis_comparison",
        }
        assert 0 < j["max_abs_position_error"] <= 0.012
    assert len(report["steady_max_abs_position_error"]) == 3
    from scara_pin.sim.result import SimulationResult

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
        "thesis TSK (ch. 4)",
        "ref. [1] ANNIT2FL",
        "ref. [4]",
    ):
        assert name in text


def test_track_bad_input_exits_two() -> None:
    out = _run("track", "--payload", "-1")
    assert out.returncode == 2 and "--payload" in out.stderr and ">= 0 [kg]" in out.stderr
    assert "--mass-error" not in out.stderr.splitlines()[-1] and "--noise" not in out.stderr.splitlines()[-1]
    out = _run("track", "--duration", "0.0005")
    assert out.returncode == 2 and "multiple of the controller period" in out.stderr


def test_play_writes_standalone_html(tmp_path: Path, short_result: object) -> None:
    from scara_pin.sim.result import SimulationResult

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


# --- units, help, messages (issue 17) ---------------------------------------------------------


def test_track_tables_carry_the_units_of_each_joint_type(capsys: pytest.CaptureFixture[str]) -> None:
    from scara_pin import load_robot
    from scara_pin.report.tables import THESIS_UNIT_NOTE, joint_units

    robot = load_robot()
    units = joint_units(robot)
    assert main(["track", "--duration", "1", "--compare"]) == 0
    text = capsys.readouterr().out
    assert "max|e| (all joints)" not in text  # no maximum across rad and m
    rows = [line.split() for line in text.splitlines()]
    for name, u in zip(robot.joint_names, units, strict=True):
        metric = [r for r in rows if r and r[0] == name]
        assert len(metric) == 1 and {u.position, u.velocity, u.effort} <= set(metric[0])
        compared = [r for r in rows if name in r and "run)" in r]
        assert len(compared) == len(CONTROLLERS)  # one per controller
        for r in compared:
            assert r[r.index(name) + 3] == u.position and r[r.index(name) + 5] == u.velocity
            assert r[-1] in ("yes", "no")
    published = [line for line in text.splitlines() if "(published)" in line]
    assert len(published) == 3 and all("unstated" in line for line in published)
    assert THESIS_UNIT_NOTE in text


def test_track_json_carries_units_and_the_plant(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["track", "--duration", "1", "--json", "--compare", "--payload", "0.5", "--noise", "1e-5"]
    assert main(argv) == 0
    report = json.loads(capsys.readouterr().out)
    want = [("rad", "rad/s", "N·m"), ("rad", "rad/s", "N·m"), ("m", "m/s", "N")]
    for obj in [report, *report["comparison"]]:
        got = [tuple(j["units"][k] for k in ("position", "velocity", "effort")) for j in obj["joints"]]
        assert got == want
        assert obj["steady_max_abs_position_error_units"] == ["rad", "rad", "m"]
        assert obj["steady_from_unit"] == "s"
        for j, (pos, _, _) in zip(obj["joints"], want, strict=True):
            cmp = j["thesis_comparison"]
            assert cmp["published_unit"] is None and cmp["read_as"] == pos
            assert cmp["within"] == (j["max_abs_position_error"] <= cmp["published_max_abs_position_error"])
    plant = report["run"]["plant"]
    assert plant["payload"] == {"value": 0.5, "unit": "kg", "on": "m3"}
    assert plant["noise_std"]["value"] == 1e-5 and plant["noise_std"]["unit"] == ["rad", "rad", "m"]
    assert plant["coulomb_friction"]["unit"] == ["N·m", "N·m", "N"]


def test_track_header_states_the_plant(capsys: pytest.CaptureFixture[str]) -> None:
    from scara_pin import ScaraParameters, load_robot

    argv = ["track", "--duration", "1", "--payload", "0.5", "--mass-error", "0.1", "--noise", "2e-5"]
    assert main(argv) == 0
    head = capsys.readouterr().out.split("\n\n")[0]
    assert head.startswith("fuzzy-ct on the thesis scenario, 1 s at dt = 0.001 s")
    assert "payload 0.5 kg on m3" in head and "mass error +0.1" in head and "noise std 2e-05" in head
    _, coulomb = load_robot(
        params=ScaraParameters().with_payload(0.5).with_mass_error(0.1)
    ).friction_coefficients
    assert f"dry {coulomb[0]:.3g} N·m, {coulomb[1]:.3g} N·m, {coulomb[2]:.3g} N" in head
    assert "assumed values" in head


def test_bad_plot_suffix_fails_before_the_run(tmp_path: Path) -> None:
    out = _run("track", "--plot", str(tmp_path / "out.jpgg"), "--save", str(tmp_path / "run.npz"))
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "--plot" in out.stderr and "'.jpgg'" in out.stderr and ".png" in out.stderr
    assert not (tmp_path / "run.npz").exists() and out.stdout == ""  # nothing was simulated


@pytest.mark.parametrize(
    ("option", "name", "message"),
    [
        ("--html", "run.txt", "'.txt'"),
        ("--save", "run.csv", "'.csv'"),
        ("--plot", "missing/run.png", "does not exist"),
        ("--html", "folder.html", "is a directory"),
    ],
)
def test_outputs_are_checked_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], option: str, name: str, message: str
) -> None:
    (tmp_path / "folder.html").mkdir()
    sentinel = ("--html", "ok.html") if option == "--save" else ("--save", "ok.npz")
    assert main(["track", option, str(tmp_path / name), sentinel[0], str(tmp_path / sentinel[1])]) == 2
    err = capsys.readouterr().err
    assert option in err and message in err
    assert not (tmp_path / sentinel[1]).exists()  # the run never started


def test_a_load_beyond_the_effort_limit_is_reported_as_such(capsys: pytest.CaptureFixture[str]) -> None:
    from scara_pin import ScaraParameters, load_robot

    p = ScaraParameters()
    limit = load_robot().effort_limit[2]
    assert main(["track", "--payload", "100"]) == 2
    err = capsys.readouterr().err
    assert "--payload 100 kg" in err and "effort limit" in err and "lower the gains" not in err
    assert f"joint3 {(p.m3 + 100) * p.g0:.4g} N > limit {limit:.4g} N" in err
    most = limit / p.g0 - p.m3
    assert f"--payload must be < {most:.3g} kg" in err
    assert main(["track", "--duration", "0.5", "--payload", f"{0.9 * most:.3g}"]) == 0  # below: it runs


def test_play_rejects_a_non_result_without_numpy_internals(tmp_path: Path) -> None:
    png = Path(__file__).resolve().parents[1] / "docs" / "thesis_tracking.png"
    out = _run("play", str(png), "--html", str(tmp_path / "x.html"))
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "allow_pickle" not in out.stderr and "not a result file" in out.stderr and "--save" in out.stderr


@pytest.mark.parametrize("command", ["validate", "track", "play", "sweep", "tune", "errata"])
def test_every_subcommand_help_explains_itself(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main([command, "--help"])
    assert stop.value.code == 0
    text = capsys.readouterr().out
    usage, description, *_ = text.split("\n\n")
    assert usage.startswith(f"usage: scara-pin {command}") and len(description.split()) >= 8
    assert "exit codes: 0 passed, 1 a check failed, 2 bad input" in text
    if command != "errata":
        assert "default" in text
    if command in ("track", "tune"):
        assert all(u in text for u in ("[kg]", "[s]", "[-]"))


def test_validate_prints_one_based_entries_and_no_eigenvalue_as_an_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from scara_pin.thesis.errata import ERRATA

    assert main(["validate", "--samples", "20"]) == 0
    text = capsys.readouterr().out
    rows = {line.split()[0]: line for line in text.splitlines() if line.strip()}
    visible = [rec for rec in ERRATA if not rec.hidden_for(ScaraParameters())]
    listed = {(q, e) for rec in visible for q, e in rec.checks if q == "mass_matrix"}
    assert listed and "(0," not in text
    for _, entry in listed:
        one_based = "(" + ", ".join(str(i + 1) for i in entry) + ")"
        assert one_based in rows["mass_matrix"]
    assert "kg·m²" in rows["mass_matrix"] and "N·m, N" in rows["gravity"]
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if "relative error [-]" in line)
    relative = [line for line in lines[start + 1 :] if line.startswith("  ")]
    assert relative and not any("eigenvalue" in line for line in relative)
    assert any(line.startswith("min / max eigenvalue of M [-]") for line in lines)


def test_validate_json_carries_units(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", "--samples", "20", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert set(report["units"]["cross_check"]) == set(report["cross_check"]["corrected_max_abs_error"])
    assert "relative" in report["units"]["check_model"] and "0-based" in report["units"]["entries"]


def test_reading_is_refused_for_a_controller_without_it(capsys: pytest.CaptureFixture[str]) -> None:
    for controller in ("pid", "ct-pd", "fuzzy-pd", "fuzzy-ct-i"):
        assert main(["track", "--controller", controller, "--reading", "degrees", "--duration", "0.01"]) == 2
        err = capsys.readouterr().err
        assert (
            f"--reading is how fuzzy-ct reads its FLC; --controller {controller} has no such reading" in err
        )
    # with --compare it is the compared fuzzy-ct run's
    args = ["track", "--reading", "velocity", "--duration", "0.2", "--json"]
    assert main([*args, "--controller", "pid", "--compare"]) == 0
    compared = json.loads(capsys.readouterr().out)["comparison"][0]
    assert main(args) == 0
    alone = json.loads(capsys.readouterr().out)
    assert main(["track", "--duration", "0.2", "--json"]) == 0
    default = json.loads(capsys.readouterr().out)
    assert compared["controller"] == "fuzzy-ct (velocity reading)" and compared["joints"] == alone["joints"]
    assert alone["joints"] != default["joints"]  # the reading changed the run
    assert (alone["run"]["reading"], default["run"]["reading"]) == ("velocity", "acceleration")
    assert main(["track", "--reading", "degrees", "--duration", "0.01"]) == 0
    assert capsys.readouterr().out.startswith("fuzzy-ct (FLC inputs in degrees / mm) on the thesis scenario")


@pytest.mark.parametrize(("option", "value"), [("--speed", "2"), ("--port", "7001"), ("--wait", "0")])
def test_play_html_refuses_the_live_playback_options(
    tmp_path: Path, short_result: object, option: str, value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from scara_pin.sim.result import SimulationResult

    assert isinstance(short_result, SimulationResult)
    saved, page = short_result.save(tmp_path / "run.npz"), tmp_path / "run.html"
    assert main(["play", str(saved), "--html", str(page), option, value]) == 2
    err = capsys.readouterr().err
    assert f"{option} " in err and "live playback" in err and "drop --html" in err
    assert not page.exists()
