"""Sweeps: spec semantics, identical tables on every executor, store and resume, failures.

The executor tests run a real ``ProcessPoolExecutor`` (spawned workers) and a real
``dask.distributed.LocalCluster`` (2 worker processes on 127.0.0.1, started and stopped here).
Without Dask they skip locally and fail in CI (``CI=true``), where the test extra installs it.
"""

from __future__ import annotations

import csv
import fcntl
import importlib
import io
import multiprocessing
import os
import pty
import select
import signal
import struct
import subprocess
import sys
import termios
import threading
import time
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from scara_pin import ParameterError, ScaraParameters, load_robot
from scara_pin.control.controllers import FuzzyComputedTorque, FuzzyGains
from scara_pin.sim.metrics import tracking_metrics
from scara_pin.sim.simulation import simulate
from scara_pin.sim.trajectory import ThesisTrajectory
from scara_pin.sweep.rollout import row_gains, row_plant
from scara_pin.sweep.runner import (
    OUTPUT_COLUMNS,
    VARIABLES,
    Sample,
    SweepError,
    SweepSpec,
    SweepSpecError,
    SweepStoreError,
    SweepTable,
    load_spec,
    read_store,
    run_sweep,
)

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "payload_sweep.toml"


def _require(name: str) -> Any:
    """Import ``name``; in CI, which installs the test extra, a missing module fails instead of skipping."""
    return importlib.import_module(name) if os.environ.get("CI") == "true" else pytest.importorskip(name)


BIG = SweepSpec(
    {"payload": [0.0, 0.5, 1.0, 1.5, 2.0], "mass_error": [-0.2, -0.1, 0.0, 0.1, 0.2]},
    Sample(40, seed=1, distributions={"omega3": ("uniform", 20.0, 80.0), "zeta": ("uniform", 0.7, 1.5)}),
    duration=1.0,
    chunk_size=100,
)
"""1000 rollouts of 1 s: 25 plants x 40 sampled gain sets, 10 chunks."""

SMALL = SweepSpec(
    {"payload": [0.0, 1.0], "gains": ["default", "stiff"]},
    Sample(3, seed=7, distributions={"coulomb_scale": ("uniform", 0.5, 2.0)}),
    {"stiff": {"omega": [25.0, 25.0, 60.0]}},
    duration=1.2,
    chunk_size=5,
)
"""12 rollouts of 1.2 s in 3 chunks."""


@pytest.fixture(scope="module")
def big_table() -> SweepTable:
    return run_sweep(BIG, progress=False)


@pytest.fixture(scope="module")
def small_table() -> SweepTable:
    return run_sweep(SMALL, progress=False)


@pytest.fixture(scope="module")
def process_pool() -> Iterator[Executor]:
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        yield pool


@pytest.fixture(scope="module")
def dask_executor() -> Iterator[Executor]:
    distributed = _require("distributed")
    kw = {"threads_per_worker": 1, "processes": True, "host": "127.0.0.1", "dashboard_address": None}
    with distributed.LocalCluster(n_workers=2, **kw) as cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        yield client.get_executor()


# ---- executors: identical tables ----------------------------------------------------------


def test_1000_rollouts_give_identical_tables_in_process_on_processes_and_on_dask(
    big_table: SweepTable, process_pool: Executor, dask_executor: Executor
) -> None:
    assert len(big_table) == 1000 and big_table["row"].tolist() == list(range(1000))
    assert not big_table["diverged"].any() and np.all(np.isfinite(big_table["max_error"]))
    assert run_sweep(BIG, executor=process_pool, progress=False) == big_table
    assert run_sweep(BIG, executor=dask_executor, progress=False) == big_table


def test_rows_do_not_depend_on_chunking_or_threads(small_table: SweepTable) -> None:
    for chunk_size in (1, 7, 100):
        d = SMALL.to_dict()
        d["sweep"]["chunk_size"] = chunk_size
        assert run_sweep(SweepSpec.from_dict(d), progress=False, threads=1) == small_table


def test_a_row_equals_a_single_simulation(small_table: SweepTable) -> None:
    i = 6  # payload 1 kg, default gains
    row = small_table.row(i)
    assert row["payload"] == 1.0 and row["gains"] == "default"
    nominal = ScaraParameters()
    scale = float(row["coulomb_scale"])
    c = nominal.coulomb_friction
    params = replace(nominal.with_payload(1.0), coulomb_friction=(scale * c[0], scale * c[1], scale * c[2]))
    assert row_plant({"payload": 1.0, "coulomb_scale": scale}) == params
    run = simulate(load_robot(params=params), FuzzyComputedTorque(load_robot()), ThesisTrajectory(), 1.2)
    m = tracking_metrics(run)
    for j, jm in enumerate(m.joints, 1):
        for metric in ("max_abs_position_error", "steady_max_abs_position_error", "max_abs_torque"):
            assert small_table[f"{metric}_{j}"][i] == pytest.approx(getattr(jm, metric), rel=1e-12, abs=1e-15)


# ---- spec semantics -------------------------------------------------------------------------


def test_rows_are_the_grid_product_times_the_sample() -> None:
    cols = SMALL.inputs()
    assert SMALL.n_rows == 12 and list(cols) == ["row", "payload", "gains", "coulomb_scale"]
    assert cols["payload"].tolist() == [0.0] * 6 + [1.0] * 6  # first axis slowest
    assert cols["gains"].tolist() == (["default"] * 3 + ["stiff"] * 3) * 2
    drawn = np.random.default_rng(7).uniform(0.5, 2.0, 3)  # drawn once, in the parent
    assert np.array_equal(cols["coulomb_scale"], np.tile(drawn, 4))  # the same samples at every point


def test_chunks_cover_every_row_once_and_group_plants() -> None:
    chunks = SMALL.chunks(SMALL.inputs())
    assert [c.size for c in chunks] == [5, 5, 2]
    assert sorted(np.concatenate(chunks).tolist()) == list(range(12))
    big = BIG.chunks(BIG.inputs())
    assert len(big) == 10 and all(c.size == 100 for c in big)


def test_row_plant_applies_masses_then_mass_error_then_payload_then_friction() -> None:
    p = row_plant({"m3": 2.0, "mass_error": 0.5, "payload": 1.0, "viscous_scale": 2.0, "m1": 3.0})
    nominal = ScaraParameters()
    assert (p.m1, p.m2, p.m3) == (4.5, nominal.m2 * 1.5, 3.0)
    assert p.viscous_friction == tuple(2.0 * x for x in nominal.viscous_friction)
    assert p.coulomb_friction == nominal.coulomb_friction


def test_row_gains_follow_the_thesis_numbering() -> None:
    hand = FuzzyGains.from_bandwidth()
    g = row_gains({"G1": 11.0, "G2": 12.0, "G5": 15.0, "G6": 16.0, "G8": 18.0}, {})
    assert g.error.tolist() == [11.0, hand.error[1], 15.0]  # G1, G3, G5
    assert g.rate.tolist() == [12.0, hand.rate[1], 16.0]  # G2, G4, G6
    assert g.output.tolist() == [hand.output[0], 18.0, hand.output[2]]  # G7, G8, G9
    bw = row_gains({"omega": 30.0, "omega3": 60.0, "zeta2": 0.8}, {})
    ref = FuzzyGains.from_bandwidth(omega=(30.0, 30.0, 60.0), zeta=(1.0, 0.8, 1.0))
    assert all(np.array_equal(getattr(bw, f), getattr(ref, f)) for f in ("error", "rate", "output"))


def test_spec_round_trips_through_its_canonical_form_and_the_example_loads() -> None:
    again = SweepSpec.from_dict(SMALL.to_dict())
    assert again.to_dict() == SMALL.to_dict() and again.spec_hash == SMALL.spec_hash
    example = load_spec(EXAMPLE)
    assert example.n_rows == 100 and example.variables == ("payload", "mass_error", "gains", "coulomb_scale")
    d = example.to_dict()
    d["sweep"]["duration"] = 0.2  # the example's structure, run briefly
    table = run_sweep(SweepSpec.from_dict(d), progress=False)
    assert len(table) == 100 and set(table["gains"].tolist()) == {"default", "stiff_z"}


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[grid]\npayloads = [1.0]", "unknown variable 'payloads' (did you mean 'payload'?)"),
        ("[grid]\npayload = []", "grid.payload: empty list of values"),
        ("[sweep]\nduration = 2.0", "an empty sweep"),
        ("[grid]\npayload = [1.0", "is not valid TOML"),
        ("[grids]\npayload = [1.0]", "unknown table(s) ['grids']"),
        ("[sweep]\nsteps = 3\n[grid]\npayload = 1.0", "unknown [sweep] key(s) ['steps']"),
        ("[grid]\ngains = ['tuned']", "gain set 'tuned' is not defined"),
        ("[grid]\npayload = ['heavy']", "payload values must be finite numbers"),
        ("[grid]\nscenario = ['spiral']", "unknown scenario 'spiral'"),
        ("[sample]\nn = 3\npayload = {uniform = [1.0, 0.5]}", "uniform(1.0, 0.5) needs lo < hi"),
        ("[sample]\nn = 3\npayload = {beta = [1.0, 2.0]}", "distribution 'beta' is not one of"),
        ("[sample]\npayload = {uniform = [0.0, 1.0]}", "[sample] needs n"),
        ("[sample]\nn = 0\npayload = {uniform = [0.0, 1.0]}", "sample.n must be an integer >= 1"),
        ("[grid]\npayload = 1.0\n[sample]\nn = 2\npayload = {uniform = [0.0, 1.0]}", "given twice"),
        ("[grid]\nomega = 30.0\nomega3 = 60.0", "give omega (all joints) or omega1..omega3"),
        ("[grid]\ngains = ['default']\nzeta = 0.9", "cannot be combined with omega/zeta/error_range"),
        ("[sweep]\nduration = 1.0005\n[grid]\npayload = 0.0", "duration 1.0005 s must be a multiple of dt"),
        (
            "[sweep]\ndt = 0.0003\nduration = 0.3\n[grid]\npayload = 0.0",
            "controller period 0.001 s must be a multiple of dt",
        ),
        ("[gains.x]\nkp = 3.0\n[grid]\ngains = ['x']", "give all of error, rate, output"),
        ("[gains.default]\nomega = 30.0\n[grid]\npayload = 0.0", "gains.default is built in"),
    ],
)
def test_bad_specs_are_refused_with_an_actionable_message(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "spec.toml"
    path.write_text(text)
    with pytest.raises(SweepSpecError, match=r"spec\.toml") as err:
        load_spec(path)
    assert message in str(err.value)


def test_missing_spec_file() -> None:
    with pytest.raises(SweepSpecError, match="cannot read the sweep spec"):
        load_spec("no/such/spec.toml")


def test_a_pipe_or_device_is_refused_without_reading_it(tmp_path: Path) -> None:
    pipe = tmp_path / "pipe.toml"
    os.mkfifo(pipe)  # reading it would block for ever
    for path in (pipe, Path("/dev/zero")):  # /dev/zero: st_size 0, and no end
        with pytest.raises(SweepSpecError, match="is not a regular file"):
            load_spec(path)
    with pytest.raises(SweepSpecError, match="holds a NUL byte"):
        load_spec(str(tmp_path / "a\x00.toml"))


def test_every_variable_is_documented() -> None:
    import scara_pin.sweep.variables as v

    doc = v.__doc__ or ""
    for name in VARIABLES:
        assert f"``{name.rstrip('0123456789')}" in doc, name


# ---- store and resume -------------------------------------------------------------------------


def test_store_resumes_and_runs_only_missing_chunks(tmp_path: Path, small_table: SweepTable) -> None:
    store = tmp_path / "store"
    assert run_sweep(SMALL, store=store, progress=False) == small_table
    files = sorted(store.glob("chunk-*.npz"))
    assert [f.name for f in files] == ["chunk-000000.npz", "chunk-000001.npz", "chunk-000002.npz"]
    stamps = {f.name: f.stat().st_mtime_ns for f in files}
    files[1].unlink()
    assert run_sweep(SMALL, store=store, progress=False) == small_table  # reruns chunk 1 only
    assert {f.name: f.stat().st_mtime_ns for f in files if f.name != files[1].name} == {
        k: v for k, v in stamps.items() if k != files[1].name
    }
    assert read_store(store) == small_table


def test_store_refuses_another_spec_and_foreign_directories(tmp_path: Path) -> None:
    store = tmp_path / "store"
    run_sweep(SweepSpec({"payload": [0.0]}, duration=0.1), store=store, progress=False)
    with pytest.raises(SweepStoreError, match=r"holds another sweep .* delete"):
        run_sweep(SweepSpec({"payload": [0.5]}, duration=0.1), store=store, progress=False)
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("x")
    with pytest.raises(SweepStoreError, match="not a sweep store"):
        run_sweep(SMALL, store=tmp_path / "other", progress=False)
    with pytest.raises(SweepStoreError, match="not a sweep store"):
        read_store(tmp_path / "nothing")


# ---- failures --------------------------------------------------------------------------------

FAILING = SweepSpec({"m3": [1.0, 1.5, -4.0, 2.0]}, duration=0.2, chunk_size=1)
"""Row 2 asks for m3 = -4 kg: the worker raises, the other rows finish."""


@pytest.mark.parametrize("where", ["in-process", "dask"])
def test_a_failing_row_is_named_with_its_inputs_and_finished_rows_are_kept(
    tmp_path: Path, where: str, request: pytest.FixtureRequest
) -> None:
    executor = request.getfixturevalue("dask_executor") if where == "dask" else None
    store = tmp_path / "store"
    with pytest.raises(SweepError) as err:
        run_sweep(FAILING, executor=executor, store=store, progress=False)
    assert err.value.rows == (2,) and err.value.inputs == ({"m3": -4.0},)
    text = str(err.value)
    assert "row 2 (m3=-4.0): ParameterError: ScaraParameters.m3 must be > 0" in text
    assert "3 finished; they are kept in the store" in text
    kept = read_store(store)
    assert kept["row"].tolist() == [0, 1, 3] and kept["m3"].tolist() == [1.0, 1.5, 2.0]


def test_a_lost_worker_is_reported_and_the_sweep_resumes(tmp_path: Path) -> None:
    spec = SweepSpec(
        {"payload": [0.0, 0.5, 1.0, 1.5], "mass_error": [-0.1, 0.0, 0.1, 0.2]}, duration=2.0, chunk_size=1
    )
    store, before = tmp_path / "store", set(multiprocessing.active_children())
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        failed: list[BaseException] = []

        def sweep() -> None:
            try:
                run_sweep(spec, executor=pool, store=store, progress=False)
            except SweepError as e:
                failed.append(e)

        runner = threading.Thread(target=sweep)
        runner.start()
        deadline = time.monotonic() + 120
        while len(list(store.glob("chunk-*.npz"))) < 3 and time.monotonic() < deadline and runner.is_alive():
            time.sleep(0.01)
        workers = set(multiprocessing.active_children()) - before
        assert workers and runner.is_alive(), "the sweep ended before a worker could be killed"
        pid = next(iter(workers)).pid
        assert pid is not None
        os.kill(pid, signal.SIGKILL)
        runner.join(timeout=120)
    assert len(failed) == 1 and isinstance(failed[0], SweepError)
    err = failed[0]
    assert "BrokenProcessPool" in str(err) and "kept in the store" in str(err) and err.rows
    kept = read_store(store)
    assert 3 <= len(kept) < 16 and not set(kept["row"].tolist()) & set(err.rows)
    resumed = run_sweep(spec, store=store, progress=False)  # in-process, only the missing chunks
    assert resumed == run_sweep(spec, progress=False)


# ---- the table --------------------------------------------------------------------------------


def test_table_csv_is_exact_and_parquet_keeps_types(tmp_path: Path, small_table: SweepTable) -> None:
    assert small_table.names[:4] == ("row", "payload", "gains", "coulomb_scale")
    assert small_table.names[4:] == OUTPUT_COLUMNS
    rows = list(csv.DictReader(io.StringIO(small_table.to_csv())))
    assert len(rows) == 12
    for name in ("coulomb_scale", "G9", "rms_position_error_2", "steady_max_error"):
        assert [float(r[name]) for r in rows] == small_table[name].tolist()  # bit-exact
    assert {r["saturated"] for r in rows} <= {"True", "False"}
    small_table.save(tmp_path / "t.csv")
    assert (tmp_path / "t.csv").read_text() == small_table.to_csv()
    pq = _require("pyarrow.parquet")
    small_table.save(tmp_path / "t.parquet")
    back = pq.read_table(tmp_path / "t.parquet").to_pydict()
    assert list(back) == list(small_table.names)
    assert SweepTable({k: np.asarray(v) for k, v in back.items()}) == small_table


def test_pivot_makes_a_heat_map_grid(small_table: SweepTable) -> None:
    first = small_table["coulomb_scale"][0]
    rows, cols, grid = small_table.pivot(
        "payload", "gains", "steady_max_error", where={"coulomb_scale": first}
    )
    assert rows.tolist() == [0.0, 1.0] and cols.tolist() == ["default", "stiff"] and grid.shape == (2, 2)
    assert grid[1, 0] == small_table["steady_max_error"][6]
    with pytest.raises(ValueError, match="several rows per"):
        small_table.pivot("payload", "gains", "steady_max_error")


# ---- optional dependencies and the progress bar ----------------------------------------------------


def test_core_and_sweep_import_and_run_without_dask_tqdm_or_scipy() -> None:
    code = (
        "import sys\n"
        "for m in ('dask', 'distributed', 'tqdm', 'scipy', 'pyarrow'): sys.modules[m] = None\n"
        "import scara_pin, scara_pin.sweep.runner, scara_pin.sweep.tuning\n"
        "from scara_pin.sweep.runner import SweepSpec, run_sweep\n"
        "print(len(run_sweep(SweepSpec({'payload': [0.0, 1.0]}, duration=0.1), progress=True)))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "2"


def test_progress_bar_shows_on_a_tty_only(capfd: pytest.CaptureFixture[str]) -> None:
    _require("tqdm")
    spec = SweepSpec({"payload": [0.0, 0.5, 1.0]}, duration=0.1, chunk_size=1)
    run_sweep(spec, progress=True)  # stderr is not a TTY under pytest
    assert capfd.readouterr().err == ""
    code = (
        "from scara_pin.sweep.runner import SweepSpec, run_sweep\n"
        "run_sweep(SweepSpec({'payload': [0.0, 0.5, 1.0]}, duration=0.1, chunk_size=1), progress=True)\n"
    )
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a new pty is 0 wide
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=slave, stdout=subprocess.DEVNULL)
    os.close(slave)
    seen = b""
    while True:
        ready, _, _ = select.select([master], [], [], 60)
        try:
            chunk = os.read(master, 4096) if ready else b""
        except OSError:  # the child closed the terminal
            chunk = b""
        if not chunk:
            break
        seen += chunk
    assert proc.wait(timeout=60) == 0
    os.close(master)
    assert b"sweep: 100%" in seen and b"3/3" in seen and b"rollout" in seen


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"threads": 0}, "threads must be an integer >= 1, got 0"),
        ({"threads": 1.5}, "threads must be an integer >= 1, got 1.5"),
        (
            {"executor": "x"},
            r"executor must be None \(run in this process\) or a concurrent.futures.Executor",
        ),
    ],
)
def test_bad_threads_or_executor_are_refused_before_anything_runs(
    tmp_path: Path, kwargs: dict[str, Any], message: str
) -> None:
    store = tmp_path / "store"
    with pytest.raises(ParameterError, match=message):
        run_sweep(SMALL, store=store, progress=False, **kwargs)
    assert not store.exists()  # refused before the store was opened or a chunk ran
