"""``scara-pin robots`` and ``scara-pin track --robot NAME | --urdf PATH``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from scara_pin import URDF_PATH
from scara_pin.cli.main import main
from scara_pin.model.arms import ROBOTS, load_arm
from scara_pin.model.model_checks import example_robot_urdf
from scara_pin.sim.result import SimulationResult
from scara_pin.viz.visualization import export_html

FIS = Path(__file__).parent / "data" / "servo_gauss2_bell.fis"


def test_robots_lists_every_arm_with_its_status(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["robots", "--json", "--samples", "5"]) == 0
    rows = {r["name"]: r["status"] for r in json.loads(capsys.readouterr().out)["robots"]}
    assert set(rows) == set(ROBOTS)
    assert rows["panda"] == rows["ur5"] == "available"
    assert rows["so100"] == "available"


def test_track_panda_meets_the_acceptance_from_the_cli(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["track", "--robot", "panda", "--mass-error", "0.1", "--omega", "80", "--duration", "3", "--json"]
    args += ["--payload", "0.5", "--frame", "panda_hand"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["run"]["robot"] == "panda" and len(out["joints"]) == 7
    assert out["run"]["plant"]["payload"] == [{"frame": "panda_hand", "mass": 0.5, "unit": "kg"}]
    assert all(e <= 1e-3 for e in out["steady_max_abs_position_error"])
    assert all(j["max_abs_torque"] < 0.9 * j["effort_limit"] for j in out["joints"])  # never saturated


def test_track_any_urdf_and_the_controllers_side_by_side(capsys: pytest.CaptureFixture[str]) -> None:
    ur5 = str(example_robot_urdf(ROBOTS["ur5"].urdf))
    assert main(["track", "--urdf", ur5, "--duration", "1", "--compare", "--motion", "p2p"]) == 0
    text = capsys.readouterr().out
    assert "shoulder_pan_joint" in text and "ct-pd (this run)" in text
    # the thesis's published errors are about its own arm and trajectory: not printed beside a UR5
    assert "(published)" not in text and "0.012" not in text
    # the columns line up under their headings whatever the joint names' length
    lines = text.splitlines()
    for head in (i for i, line in enumerate(lines) if line.startswith(("joint ", "controller / source"))):
        end = lines[head].index("max|e|") + len("max|e|")
        rows = [r for r in lines[head + 1 :] if "_joint" in r][:6]
        assert len(rows) == 6
        assert all(r[end - 1].isdigit() and r[end] == " " for r in rows)  # a number ends there
    circle = ["track", "--robot", "ur5", "--motion", "circle", "--frame", "tool0", "--amplitude", "0.05"]
    assert main([*circle, "--duration", "0.5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    run = out["run"]
    assert run["trajectory"]["kind"] == "ArmCircle" and run["trajectory"]["ik_error"] < 1e-8
    assert "thesis_unit_note" not in out and all("thesis_comparison" not in j for j in out["joints"])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--robot", "panda", "--reading", "degrees"], "--reading is a thesis-arm option"),
        (["--robot", "panda", "--payload", "1", "--frame", "nope"], "no frame 'nope'"),
        (["--robot", "so101", "--payload", "50"], "the arm cannot hold this load"),
        (["--robot", "panda", "--controller", "fuzzy-ct-i"], "is for the thesis arm"),
        (["--robot", "panda", "--plot", "x.png"], "--plot shows the thesis arm"),
        (["--robot", "panda", "--amplitude", "3"], "leaves the joint limits"),
        (["--robot", "ur5", "--urdf", "x.urdf"], "not both"),
        # options the run would not use (they were silently ignored)
        (["--robot", "panda", "--scenario", "thesis"], "--scenario is a thesis-arm option"),
        (
            ["--robot", "ur5", "--motion", "p2p", "--frequency", "2"],
            "--frequency applies to --motion sinusoid",
        ),
        (["--robot", "ur5", "--frame", "tool0"], "--frame names the frame of --motion circle, of --payload"),
        # --omega with a controller without a bandwidth: refused before the run, not after its first
        (["--robot", "ur5", "--omega", "50", "--compare"], "fuzzy-pd, pid have none: drop --omega, or drop"),
        (["--robot", "ur5", "--omega", "50", "--controller", "pid"], "pid has none"),
        (["--robot", "ur5", "--motion", "circle", "--amplitude", "-0.1"], "--amplitude -0.1 is the radius"),
        (["--robot", "ur5", "--controller", "pid", "--fis", str(FIS)], "--fis needs a fuzzy --controller"),
        (["--urdf", str(example_robot_urdf(ROBOTS["panda"].urdf))], "mimics 'panda_finger_joint1'"),
    ],
)
def test_track_arm_bad_input_exits_two(
    args: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["track", *args, "--duration", "0.01"]) == 2
    assert message in capsys.readouterr().err


def test_robots_bad_samples_exits_two(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["robots", "--samples", "0"]) == 2
    assert "--samples must be an integer >= 1" in capsys.readouterr().err


def test_play_a_saved_arm_result_as_html(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    saved, page = tmp_path / "ur5.npz", tmp_path / "ur5.html"
    assert main(["track", "--robot", "ur5", "--duration", "0.5", "--save", str(saved)]) == 0
    capsys.readouterr()
    assert main(["play", str(saved), "--robot", "ur5", "--frame", "tool0", "--html", str(page)]) == 0
    same = tmp_path / "api" / "ur5.html"  # the CLI writes what the API writes for that arm and frame
    same.parent.mkdir()
    export_html(SimulationResult.load(saved), same, robot=load_arm("ur5"), frame="tool0")
    cli, api = page.stat().st_size, same.stat().st_size  # equal but for meshcat's random object ids
    assert abs(cli - api) <= 1e-4 * api and cli > 3_000_000  # the UR5 meshes are embedded (deflated: 3.6 MB)
    # without --robot, the arm its metadata names is drawn
    auto = tmp_path / "auto.html"
    assert main(["play", str(saved), "--frame", "tool0", "--html", str(auto)]) == 0
    assert "the result is of the arm 'ur5' (its metadata)" in capsys.readouterr().err
    assert abs(auto.stat().st_size - api) <= 1e-4 * api
    # the thesis arm named explicitly: refused, with the hint
    thesis = ["--urdf", str(URDF_PATH), "--html", str(tmp_path / "thesis.html")]
    assert main(["play", str(saved), *thesis]) == 2
    assert "--robot NAME" in capsys.readouterr().err
    assert main(["play", str(saved), "--urdf", str(URDF_PATH), "--frame", "tool0", "--html", str(page)]) == 2


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("--omega", "80"),
        ("--amplitude", "0.3"),
        ("--frequency", "2"),
        ("--motion", "sinusoid"),
        ("--frame", "x"),
    ],
)
def test_thesis_track_refuses_the_options_of_other_arms(
    option: str, value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["track", option, value, "--duration", "0.01"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"scara-pin: error: {option} ") and "thesis arm" in err
    assert ("scara-pin tune" if option == "--omega" else "--robot NAME or --urdf PATH") in err


def test_scenario_thesis_for_an_arm_is_refused_by_track_as_by_tune(
    capsys: pytest.CaptureFixture[str],
) -> None:
    for command in ("track", "tune"):
        assert main([command, "--robot", "panda", "--scenario", "thesis", "--duration", "0.01"]) == 2
        err = capsys.readouterr().err
        assert "--scenario" in err and "thesis" in err and "sinusoid, p2p, circle" in err


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        (
            "--frequency",
            "nan",
            "argument --frequency: nan is out of range: the motion frequency must be finite",
        ),
        ("--amplitude", "inf", "argument --amplitude: inf is out of range"),
        ("--omega", "nan", "argument --omega: nan is out of range: the closed-loop bandwidth must be > 0"),
        ("--omega", "0", "argument --omega: 0 is out of range"),
    ],
)
def test_arm_numbers_are_refused_naming_the_option(
    option: str, value: str, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as bad:
        main(["track", "--robot", "ur5", "--motion", "circle", option, value, "--duration", "0.01"])
    assert bad.value.code == 2
    error = capsys.readouterr().err.splitlines()[-1]  # after the usage
    assert message in error and (option == "--omega" or "omega" not in error)


def test_track_arm_fis_with_compare_runs_every_controller(capsys: pytest.CaptureFixture[str]) -> None:
    """The FIS goes to the fuzzy loops only: pid and ct-pd used to refuse it after the fuzzy runs."""
    args = ["track", "--robot", "ur5", "--fis", str(FIS), "--compare", "--duration", "0.05", "--json"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["controller"] == "fuzzy-ct"
    assert [c["controller"] for c in out["comparison"]] == ["fuzzy-pd", "pid", "ct-pd"]


def test_play_refuses_another_named_arm_than_the_result_s(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A UR3 result has the UR5's joint names: only its metadata tells the arms apart."""
    saved, page = tmp_path / "ur3.npz", tmp_path / "ur3.html"
    assert main(["track", "--robot", "ur3", "--duration", "0.05", "--save", str(saved)]) == 0
    capsys.readouterr()
    assert main(["play", str(saved), "--robot", "ur5", "--html", str(page)]) == 2
    err = capsys.readouterr().err
    assert "--robot ur5: the result is of the arm 'ur3'" in err and "give --robot ur3" in err
    assert not page.exists()
    assert main(["play", str(saved), "--robot", "ur3", "--html", str(page)]) == 0 and page.is_file()
