"""Sweeps and tuning of a generic arm (``scara-pin sweep/tune --robot NAME | --urdf PATH``).

Every row is checked against a rollout built here from the primitives (``with_mass_scale``,
``with_payload``, ``JointSinusoid.around`` the home configuration, the controller's default
gains) and run by ``simulate_batch`` directly; stores of one arm are never resumed by another.
"""

from __future__ import annotations

import csv
import importlib
import io
import json
import multiprocessing
import os
import pickle
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from scara_pin.cli.main import main
from scara_pin.control.controllers import FuzzyComputedTorque, FuzzyGains
from scara_pin.core.exceptions import ParameterError, SweepSpecError, SweepStoreError
from scara_pin.model.arms import ROBOTS, arm_variant, load_arm, with_mass_scale, with_payload
from scara_pin.model.model_checks import example_robot_urdf
from scara_pin.sim.batch import simulate_batch
from scara_pin.sim.trajectory import JointSinusoid
from scara_pin.sweep.rollout import METRICS, output_columns, rollouts, row_arm_plant
from scara_pin.sweep.runner import SweepSpec, load_spec, read_store, run_sweep
from scara_pin.sweep.store import SweepStore
from scara_pin.sweep.tuning import TrackingCost, evaluate_gains, tune_gains

UR5_URDF = example_robot_urdf(ROBOTS["ur5"].urdf)

SPEC = """
[sweep]
duration = 1.2
chunk_size = 2

[grid]
payload = [0.0, 1.5]
mass_error = [0.0, 0.2]
"""
"""4 rows of 1.2 s (past the steady window's start, 1 s) in 2 chunks; the arm comes from --robot."""


def _require(name: str) -> Any:
    """Import ``name``; in CI, which installs the test extra, a missing module fails instead of skipping."""
    return importlib.import_module(name) if os.environ.get("CI") == "true" else pytest.importorskip(name)


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "scara_pin", *args], capture_output=True, text=True, timeout=300
    )


def _direct(arm_name: str, payload: float, mass_error: float, duration: float) -> Any:
    """The metrics of one row, built from the primitives and run by simulate_batch."""
    nominal = load_arm(arm_name)
    plant = with_mass_scale(nominal, 1.0 + mass_error)
    if payload > 0.0:
        plant = with_payload(plant, payload)
    motion = JointSinusoid.around(nominal.params.home, 0.2, 1.0)  # the default of track --robot
    controller = FuzzyComputedTorque(nominal)  # its default gains
    return simulate_batch([plant], controller, motion, duration, record="metrics").metrics


@pytest.fixture
def spec_file(tmp_path: Path) -> Path:
    path = tmp_path / "spec.toml"
    path.write_text(SPEC)
    return path


def test_ur5_sweep_from_the_cli_equals_each_row_run_directly(tmp_path: Path, spec_file: Path) -> None:
    out = tmp_path / "ur5.csv"
    run = _cli("sweep", str(spec_file), "--robot", "ur5", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert "4 rollouts of ur5" in run.stdout and "rad" in run.stdout
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert len(rows) == 4
    names = list(rows[0])
    for m in METRICS:
        assert [c for c in names if c.startswith(f"{m}_")] == [f"{m}_{j}" for j in range(1, 7)]
    assert "G1" not in names and "error_gain_6" in names and "error_gain_7" not in names
    hand = FuzzyGains.from_bandwidth(joints=6)
    for row in rows:
        payload, mass_error = float(row["payload"]), float(row["mass_error"])
        m = _direct("ur5", payload, mass_error, 1.2)
        for metric in METRICS:
            got = np.array([float(row[f"{metric}_{j}"]) for j in range(1, 7)])
            assert np.all(np.isfinite(got)) and np.all(got >= 0.0)
            assert np.array_equal(got, getattr(m, metric)[0]), (metric, payload, mass_error)  # to the bit
        assert [float(row[f"output_gain_{j}"]) for j in range(1, 7)] == hand.output.tolist()
        assert row["diverged"] == "False"
    # heavier plants track worse with the nominal model: the sweep resolves its variables
    worst = {(r["payload"], r["mass_error"]): float(r["max_error"]) for r in rows}
    assert worst[("1.5", "0.2")] > worst[("0.0", "0.0")]
    assert read_store(f"{out}.store") == run_sweep(load_spec(spec_file, robot="ur5"), progress=False)


def test_a_default_row_equals_track_robot(capsys: pytest.CaptureFixture[str]) -> None:
    table = run_sweep(SweepSpec({"payload": [0.0]}, robot="panda", duration=0.3), progress=False)
    assert main(["track", "--robot", "panda", "--duration", "0.3", "--json"]) == 0
    track = json.loads(capsys.readouterr().out)
    for j, joint in enumerate(track["joints"], start=1):
        for metric in ("max_abs_position_error", "rms_position_error", "max_abs_torque"):
            assert table[f"{metric}_{j}"][0] == pytest.approx(joint[metric], rel=1e-12, abs=1e-15)


def test_the_motion_keys_set_the_arms_sinusoid(tmp_path: Path) -> None:
    spec = tmp_path / "motion.toml"
    spec.write_text(
        '[sweep]\nrobot = "ur5"\nduration = 0.3\namplitude = 0.1\nfrequency = 3\n[grid]\npayload = [0.0]\n'
    )
    loaded = load_spec(spec)
    assert loaded.motion == (0.1, 3.0) and loaded.to_dict()["sweep"]["frequency"] == 3.0
    table = run_sweep(loaded, progress=False)
    nominal = load_arm("ur5")
    motion = JointSinusoid.around(nominal.params.home, 0.1, 3.0)
    m = simulate_batch([nominal], FuzzyComputedTorque(nominal), motion, 0.3, record="metrics").metrics
    for j in range(6):
        assert table[f"max_abs_position_error_{j + 1}"][0] == m.max_abs_position_error[0, j]  # to the bit
    # unset, the defaults of track --robot, and the canonical form (the store's hash) does not change
    plain = SweepSpec({"payload": [0.0]}, robot="ur5", duration=0.3)
    assert plain.motion == (0.2, 1.0) and "amplitude" not in plain.to_dict()["sweep"]
    assert SweepSpec.from_dict(plain.to_dict()).spec_hash == plain.spec_hash
    assert SweepSpec.from_dict(loaded.to_dict()).spec_hash == loaded.spec_hash != plain.spec_hash


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"amplitude": 0.1}, "sets a generic arm's motion"),  # the thesis arm
        ({"robot": "ur5", "amplitude": -0.1}, "must be a finite number > 0"),
        ({"robot": "ur5", "frequency": float("nan")}, "must be a finite number > 0"),
        ({"robot": "ur5", "frequency": True}, "must be a finite number > 0"),
        ({"robot": "ur5", "amplitude": 5.0}, "leaves the joint limits"),
    ],
)
def test_bad_motion_keys_are_refused(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(SweepSpecError, match=message):
        SweepSpec({"payload": [0.0]}, duration=0.3, **kwargs)


def test_per_joint_gains_friction_and_the_urdf_key(tmp_path: Path) -> None:
    urdf = tmp_path / "arm" / "ur5_friction.urdf"
    urdf.parent.mkdir()
    urdf.write_text(
        UR5_URDF.read_text().replace('damping="0.0" friction="0.0"', 'damping="0.5" friction="1.0"')
    )
    spec = tmp_path / "spec.toml"
    spec.write_text(
        '[sweep]\nurdf = "arm/ur5_friction.urdf"\nduration = 0.2\n'
        "[grid]\nviscous_scale = [0.0, 2.0]\nomega6 = [40.0]\nerror_range2 = [0.02]\n"
        "[gains.soft]\nomega = 10.0\n"
    )
    loaded = load_spec(spec)
    assert loaded.urdf == str(urdf.resolve()) and loaded.joints == 6  # relative to the spec file
    assert (
        loaded.scenario == "sinusoid" and SweepSpec.from_dict(loaded.to_dict()).spec_hash == loaded.spec_hash
    )
    table = run_sweep(loaded, progress=False)
    expected = FuzzyGains.from_bandwidth(
        omega=[25.0] * 5 + [40.0], error_range=[0.04, 0.02, 0.04, 0.04, 0.04, 0.04], joints=6
    )
    for j in range(6):
        assert table[f"error_gain_{j + 1}"][0] == expected.error[j]
        assert table[f"output_gain_{j + 1}"][1] == expected.output[j]
    assert table["rms_position_error_1"][0] != table["rms_position_error_1"][1]  # friction matters
    plant = row_arm_plant({"viscous_scale": 2.0, "coulomb_scale": 0.5}, load_arm(urdf))
    assert plant.friction_coefficients[0].tolist() == [1.0] * 6
    assert plant.friction_coefficients[1].tolist() == [0.5] * 6


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ("m1 = [1.0]", "m1: the masses m1-m3 and gains G1-G9 are the thesis arm's"),
        ("G9 = [80.0]", "G9: the masses m1-m3 and gains G1-G9 are the thesis arm's"),
        ("omega7 = [30.0]", "omega7: the arm 'ur5' has 6 joints"),
        ("omega = [30.0]\nomega6 = [60.0]", "give omega (all joints) or omega1..omega6"),
        ("scenario = ['thesis']", "unknown motion 'thesis' of an arm"),
    ],
)
def test_thesis_variables_on_an_arm_exit_two(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], grid: str, message: str
) -> None:
    spec = tmp_path / "spec.toml"
    spec.write_text(f"[sweep]\nduration = 0.2\n[grid]\n{grid}\n")
    assert main(["sweep", str(spec), "--robot", "ur5"]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_the_arm_given_twice_or_in_disagreement_exits_two(
    tmp_path: Path, spec_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["sweep", str(spec_file), "--robot", "ur5", "--urdf", str(UR5_URDF)]) == 2
    assert "not both" in capsys.readouterr().err
    named = tmp_path / "named.toml"
    named.write_text('[sweep]\nrobot = "ur5"\nurdf = "x.urdf"\n[grid]\npayload = [0.0]\n')
    with pytest.raises(SweepSpecError, match="give one arm, not both"):
        load_spec(named)
    named.write_text('[sweep]\nrobot = "ur5"\n[grid]\npayload = [0.0]\n')
    assert main(["sweep", str(named), "--robot", "panda"]) == 2
    assert "the spec names robot = 'ur5' but --robot panda was given" in capsys.readouterr().err
    assert load_spec(named, robot="ur5").robot == "ur5"  # agreeing is fine


def test_a_store_is_never_resumed_with_another_arm(tmp_path: Path, spec_file: Path) -> None:
    out = tmp_path / "t.csv"
    store = tmp_path / "t.csv.store"
    assert _cli("sweep", str(spec_file), "--robot", "ur5", "--out", str(out)).returncode == 0
    saved = {f.name: f.read_bytes() for f in store.iterdir() if f.name != ".sweep.lock"}
    other = _cli("sweep", str(spec_file), "--robot", "panda", "--out", str(out))
    assert other.returncode == 2 and "Traceback" not in other.stderr
    assert "holds rows of another arm (ur5" in other.stderr and "not of panda" in other.stderr
    thesis = _cli("sweep", str(spec_file), "--out", str(out))
    assert thesis.returncode == 2 and "not of thesis SCARA" in thesis.stderr
    assert {f.name: f.read_bytes() for f in store.iterdir() if f.name != ".sweep.lock"} == saved  # kept

    # the same path with another URDF text is another arm too
    urdf = tmp_path / "ur5.urdf"
    urdf.write_text(UR5_URDF.read_text())
    spec = load_spec(spec_file, urdf=urdf)
    run_sweep(spec, store=tmp_path / "s", progress=False)
    urdf.write_text(UR5_URDF.read_text().replace('<mass value="3.7"/>', '<mass value="3.75"/>', 1))
    changed = load_spec(spec_file, urdf=urdf)
    assert changed.spec_hash == spec.spec_hash  # the spec alone cannot tell
    with pytest.raises(SweepStoreError, match="holds rows of another arm"):
        SweepStore.open(tmp_path / "s", changed, changed.inputs())


def _urdf_spec_folder(folder: Path, urdf: str, extra: str = "") -> Path:
    """A folder holding the UR5's URDF as ``urdf`` and a two-row payload sweep ``spec.toml`` of it."""
    folder.mkdir()
    (folder / urdf).write_text(UR5_URDF.read_text())
    (folder / "spec.toml").write_text(
        f'[sweep]\nurdf = "{urdf}"\nduration = 0.05\n{extra}[grid]\npayload = [0.0, 0.5]\n'
    )
    return folder


def test_a_store_moved_with_its_files_or_read_elsewhere_resumes(tmp_path: Path) -> None:
    """The arm is identified by its URDF text, not its path: a folder of spec, URDF and store
    moved elsewhere resumes (no row runs again); a registered arm's store written in another
    environment (another example-robot-data path) resumes too."""
    first = _urdf_spec_folder(tmp_path / "first", "arm.urdf", "chunk_size = 2\n")
    done = run_sweep(load_spec(first / "spec.toml"), store=first / "store", progress=False)
    moved = tmp_path / "moved"
    first.rename(moved)
    spec = load_spec(moved / "spec.toml")
    with SweepStore.open(moved / "store", spec, spec.inputs()) as store:
        assert sorted(store.finished()) == [0]  # the chunk is found, not run again
    again = run_sweep(spec, store=moved / "store", progress=False)
    assert again == done

    named = tmp_path / "named.toml"
    named.write_text('[sweep]\nrobot = "ur5"\nduration = 0.05\n[grid]\npayload = [0.0]\n')
    spec = load_spec(named)
    run_sweep(spec, store=tmp_path / "named.store", progress=False)
    manifest = tmp_path / "named.store" / "sweep.json"
    held = json.loads(manifest.read_text())
    held["robot"]["urdf"] = "/elsewhere/site-packages/ur5_robot.urdf"
    manifest.write_text(json.dumps(held))
    SweepStore.open(tmp_path / "named.store", spec, spec.inputs()).close()  # resumes


def test_a_store_of_a_urdf_arm_reads_without_the_urdf_it_was_swept_from(tmp_path: Path) -> None:
    """The store keeps the URDF text it swept (``arm.urdf``): moved alone to another folder, with
    the original URDF gone, it still reads; a changed copy is refused, not silently used."""
    source = _urdf_spec_folder(tmp_path / "source", "my_ur5.urdf")
    done = run_sweep(load_spec(source / "spec.toml"), store=source / "store", progress=False)
    assert (source / "store" / "arm.urdf").read_text() == UR5_URDF.read_text()
    (source / "store").rename(tmp_path / "elsewhere")
    for f in source.iterdir():
        f.unlink()
    source.rmdir()
    assert read_store(tmp_path / "elsewhere") == done
    copy = tmp_path / "elsewhere" / "arm.urdf"
    copy.write_text(copy.read_text().replace('<mass value="3.7"/>', '<mass value="3.75"/>', 1))
    with pytest.raises(SweepStoreError, match="not the URDF this store was swept with"):
        read_store(tmp_path / "elsewhere")


def test_arm_plants_need_an_arm_nominal_and_arms_pickle() -> None:
    arm = load_arm("ur5")
    plant = arm_variant(arm, 0.1, 1.0)
    copy = pickle.loads(pickle.dumps(plant))
    q, v, tau = np.asarray(arm.params.home), np.full(6, 0.3), np.ones(6)
    assert copy.params == plant.params
    assert np.array_equal(copy.forward_dynamics(q, v, tau), plant.forward_dynamics(q, v, tau))
    assert not copy.friction_coefficients[0].flags.writeable
    motion = JointSinusoid.around(arm.params.home)
    with pytest.raises(ParameterError, match="every plant must be an Arm of its 6 joints"):
        rollouts([load_arm("panda")], FuzzyGains.from_bandwidth(joints=6), motion, 0.1, nominal=arm)
    with pytest.raises(ParameterError, match="plants of the thesis arm are ScaraParameters"):
        rollouts([plant], FuzzyGains.from_bandwidth(), motion, 0.1)
    assert output_columns(6)[:2] == ("error_gain_1", "error_gain_2") and len(output_columns(6)) == 18 + 30 + 4


def test_tune_ur5_from_the_cli(tmp_path: Path) -> None:
    _require("scipy")
    args = ["tune", "--robot", "ur5", "--payload", "1.0", "--budget", "54", "--popsize", "1"]
    args += ["--duration", "0.3"]
    run = _cli(*args, "--json")
    assert run.returncode == 0, run.stderr
    res = json.loads(run.stdout)
    # 1 × 18 candidates per generation (3 × 6 joints), 54 // 18 - 1 = 2 generations after the first
    assert res["rollouts"] == 54 and len(res["history"]) == 3 and len(res["omega"]) == 6
    assert res["robot"]["name"] == "ur5" and len(res["robot"]["joints"]) == 6
    assert res["units"]["error_range"] == ["rad"] * 6
    assert res["after"]["steady_max_abs_position_error_units"] == ["rad"] * 6
    # after is the best point DE evaluated (its cost is the history's last entry); the start point
    # is the hand-set gains up to the exp(log(x)) round trip of the log-space search (~1 ulp)
    assert np.all(np.diff(res["history"]) <= 0.0)
    assert res["after"]["cost"] == pytest.approx(res["history"][-1], rel=1e-12)
    assert res["after"]["cost"] <= res["before"]["cost"] * (1 + 1e-9)
    assert res["before"]["cost"] == pytest.approx(
        evaluate_gains(
            FuzzyGains.from_bandwidth(joints=6),
            plants=[arm_variant(load_arm("ur5"), payload=1.0)],
            nominal=load_arm("ur5"),
            duration=0.3,
        ).cost,
        rel=1e-12,
    )

    text = _cli(*args)
    assert text.returncode == 0, text.stderr
    assert "fuzzy-ct gains of ur5 (6 joints)" in text.stdout
    rows = [line.split() for line in text.stdout.splitlines()]
    cells = {r[0]: r[1:] for r in rows if r and r[0] in load_arm("ur5").joint_names}
    assert len(cells) == 6 and all(r[0] == "rad" and len(r) == 8 for r in cells.values())  # a row per joint
    snippet = text.stdout[text.stdout.index("[gains.tuned]") :]
    spec = tmp_path / "tuned.toml"
    spec.write_text(
        f"[sweep]\nduration = 0.3\n[grid]\npayload = [1.0]\ngains = ['default', 'tuned']\n{snippet}"
    )
    table = run_sweep(load_spec(spec, robot="ur5"), progress=False)
    after = max(j["max_abs_position_error"] for j in res["after"]["metrics"][0]["joints"])
    assert table["max_error"][1] == pytest.approx(after, rel=1e-12)  # the sweep reruns the tuned rollout


def test_tune_gains_of_an_arm_on_a_process_pool_equals_in_process() -> None:
    _require("scipy")
    arm = load_arm("ur5")
    kw: dict[str, Any] = {
        "nominal": arm,
        "plants": [arm_variant(arm, 0.1), arm_variant(arm, payload=2.0)],
        "budget": 72,
        "popsize": 1,
        "duration": 0.2,
        "seed": 3,
    }
    here = tune_gains(**kw)
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        there = tune_gains(**kw, executor=pool, chunk_size=8)
    assert np.array_equal(here.omega, there.omega) and np.array_equal(here.history, there.history)
    assert here.after.cost == there.after.cost and here.gains.joints == 6
    with pytest.raises(ParameterError, match="error_scale has 3 values; the arm has 6 joints"):
        tune_gains(nominal=arm, cost=TrackingCost(), budget=72, popsize=1, duration=0.1)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--robot", "ur5", "--urdf", "x.urdf"], "give --robot NAME or --urdf PATH, not both"),
        (["--robot", "ur5", "--scenario", "thesis"], "--scenario thesis is the thesis arm's"),
        (["--scenario", "sinusoid"], "--scenario sinusoid is for an arm"),
        (["--robot", "ur5", "--budget", "20"], "buys less than two generations of 90 candidates"),
    ],
)
def test_tune_arm_bad_input_exits_two(
    capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    _require("scipy")
    assert main(["tune", "--duration", "0.1", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_an_arm_sweep_on_worker_processes_equals_in_process(spec_file: Path) -> None:
    spec = load_spec(spec_file, robot="panda")
    here = run_sweep(spec, progress=False)
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        assert run_sweep(spec, executor=pool, progress=False) == here  # the workers load the arm
    assert here.names[-4:] == ("max_error", "steady_max_error", "saturated", "diverged")
    assert "max_abs_torque_7" in here.names and "max_abs_torque_8" not in here.names
