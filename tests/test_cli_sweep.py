"""``scara-pin sweep`` and ``scara-pin tune`` as a user runs them: real subprocesses.

The resume test kills a running sweep with SIGKILL mid-way, reruns the same command and
compares the table with an uninterrupted in-process run: equal, every row once.
"""

from __future__ import annotations

import csv
import importlib
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from scara_pin.sweep.runner import load_spec, run_sweep

SPEC = """
[sweep]
duration = 0.6
chunk_size = 2

[grid]
payload = [0.0, 0.5, 1.0, 1.5, 2.0]
mass_error = [-0.1, 0.0, 0.1]
gains = ["default", "stiff"]

[sample]
n = 2
seed = 5
G9 = { uniform = [60.0, 120.0] }

[gains.stiff]
omega = [25.0, 25.0, 60.0]
"""


def _require(name: str) -> Any:
    """Import ``name``; in CI, which installs the test extra, a missing module fails instead of skipping."""
    return importlib.import_module(name) if os.environ.get("CI") == "true" else pytest.importorskip(name)


def _cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "scara_pin", *args], capture_output=True, text=True, timeout=timeout
    )


@pytest.fixture
def spec_file(tmp_path: Path) -> Path:
    path = tmp_path / "spec.toml"
    path.write_text(SPEC)
    return path


def test_killed_sweep_resumes_to_the_uninterrupted_table(tmp_path: Path, spec_file: Path) -> None:
    spec = load_spec(spec_file)
    assert spec.n_rows == 60 and len(spec.chunks(spec.inputs())) == 30
    out, store = tmp_path / "out.csv", tmp_path / "out.csv.store"
    cmd = [sys.executable, "-m", "scara_pin", "sweep", str(spec_file), "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while len(list(store.glob("chunk-*.npz"))) < 4 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL, "the sweep ended before it was killed"
    finished = len(list(store.glob("chunk-*.npz")))
    assert 4 <= finished < 30 and not out.exists()

    again = _cli("sweep", str(spec_file), "--out", str(out))
    assert again.returncode == 0, again.stderr
    assert "60 rollouts" in again.stdout and "diverged: 0 rows" in again.stdout
    assert out.read_text() == run_sweep(spec, progress=False).to_csv()
    rows = [int(r["row"]) for r in csv.DictReader(io.StringIO(out.read_text()))]
    assert rows == list(range(60))  # complete, no duplicates
    assert len(list(store.glob("chunk-*.npz"))) == 30 and not list(store.glob(".*.tmp"))


@pytest.mark.slow  # ≈ 15 s: a local Dask cluster of worker processes
def test_workers_and_a_local_dask_cluster_give_the_same_table(tmp_path: Path, spec_file: Path) -> None:
    _require("distributed")
    pq = _require("pyarrow.parquet")
    expected = run_sweep(load_spec(spec_file), progress=False)
    pooled = _cli("sweep", str(spec_file), "--workers", "2", "--out", str(tmp_path / "t.parquet"))
    assert pooled.returncode == 0, pooled.stderr
    table = pq.read_table(tmp_path / "t.parquet").to_pydict()
    assert list(table) == list(expected.names)
    for k in expected.names:  # NaN == NaN here: a 0.3 s rollout has no t >= 1 s window
        np.testing.assert_array_equal(np.asarray(table[k]), expected[k], err_msg=k)
    dask = _cli("sweep", str(spec_file), "--scheduler", "local", "--workers", "2")
    assert dask.returncode == 0, dask.stderr
    assert dask.stdout == expected.to_csv()  # no --out: the CSV on stdout, no store


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["sweep", "missing.toml"], "cannot read the sweep spec"),
        (
            ["sweep", "{tmp}/bad.toml"],
            "bad.toml': grid: unknown variable 'mass' (did you mean 'mass_error'?)",
        ),
        (["sweep", "{spec}", "--out", "{tmp}/t.xlsx"], "give a .csv or .parquet file name"),
        (["sweep", "{spec}", "--workers", "0"], "--workers must be an integer >= 1"),
        (["tune", "--budget", "10"], "buys less than two generations"),
        (["tune", "--payload", "-1"], "--payload -1: every payload must be >= 0 kg"),
        (["tune", "--payload", "nan"], "--payload nan: every payload must be >= 0 kg"),
        # a bad horizon used to surface inside SciPy as an internal error (exit 3)
        (["tune", "--duration", "0", "--budget", "300"], "duration must be a positive number of seconds"),
        (["tune", "--duration", "nan", "--budget", "300"], "got nan"),
        (["tune", "--duration", "0.0005", "--budget", "300"], "multiple of the controller period 0.001 s"),
    ],
)
def test_bad_input_exits_two_without_traceback(
    tmp_path: Path, spec_file: Path, args: list[str], message: str
) -> None:
    (tmp_path / "bad.toml").write_text("[grid]\npayload = [1.0]\nmass = [0.1]\n")
    out = _cli(*(a.format(spec=spec_file, tmp=tmp_path) for a in args))
    assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr, out.stderr


def test_tune_prints_a_gain_set_that_a_sweep_spec_accepts(tmp_path: Path) -> None:
    _require("scipy")
    args = ["tune", "--payload", "1.0", "--budget", "27", "--popsize", "1", "--duration", "0.5"]
    text = _cli(*args)
    assert text.returncode == 0, text.stderr
    assert "hand-set" in text.stdout and "tuned" in text.stdout
    snippet = text.stdout[text.stdout.index("[gains.tuned]") :]
    spec = tmp_path / "tuned.toml"
    spec.write_text(
        f"[sweep]\nduration = 0.5\n[grid]\npayload = [1.0]\ngains = ['default', 'tuned']\n{snippet}"
    )
    table = run_sweep(spec, progress=False)
    assert table["gains"].tolist() == ["default", "tuned"]

    out = _cli(*args, "--json")
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    assert res["rollouts"] == 27 and len(res["history"]) == 3
    assert res["after"]["cost"] <= res["before"]["cost"]
    assert res["plants"] == [{"payload": 1.0, "mass_error": 0.0}]
    assert res["units"]["omega"] == "rad/s" and res["units"]["error_range"] == ["rad", "rad", "m"]
    assert res["after"]["steady_max_abs_position_error_units"] == ["rad", "rad", "m"]
    assert [j["units"]["position"] for j in res["after"]["metrics"][0]["joints"]] == ["rad", "rad", "m"]
    tuned = table.row(1)
    assert [tuned[g] for g in ("G1", "G3", "G5")] == res["gains"]["error"]
    after = max(j["max_abs_position_error"] for j in res["after"]["metrics"][0]["joints"])
    assert table["max_error"][1] == after  # the sweep reruns the tuned rollout to the bit


@pytest.mark.parametrize("option", ["--out", "--store"])
def test_sweep_outputs_need_an_existing_folder_as_track_s(
    tmp_path: Path, spec_file: Path, option: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from scara_pin.cli.main import main

    missing = tmp_path / "missing"
    path = missing / ("t.csv" if option == "--out" else "store")
    assert main(["sweep", str(spec_file), option, str(path), "--no-progress"]) == 2
    assert f"{option} {path}: folder '{missing}' does not exist; create it first" in capsys.readouterr().err
    assert not missing.exists()  # nothing was created, nothing ran
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    assert "(.csv or .parquet; its folder must exist)" in " ".join(capsys.readouterr().out.split())


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ("[grid]\npayload = [0.5, -0.5]", "grid.payload: payload must be a mass [kg] >= 0, got -0.5"),
        ("[grid]\nmass_error = [-1.0]", "grid.mass_error: mass_error must be > -1"),
        ("[sample]\nn = 4\npayload = {uniform = [-0.5, 1.0]}", "sample.payload: payload must be a mass"),
        ("[sample]\nn = 50\npayload = {normal = [0.2, 0.2]}", "sample.payload: normal(0.2, 0.2) draws"),
    ],
)
def test_sweep_refuses_a_negative_payload_or_a_mass_error_of_minus_one(
    tmp_path: Path, table: str, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from scara_pin.cli.main import main

    spec = tmp_path / "spec.toml"
    spec.write_text(f"[sweep]\nduration = 0.05\n{table}\n")
    assert main(["sweep", str(spec), "--no-progress"]) == 2
    assert message in capsys.readouterr().err
