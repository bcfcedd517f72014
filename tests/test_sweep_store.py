"""A store that tolerates readers and concurrent writers (issue 16): a lock, read-only readers."""

from __future__ import annotations

import io
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from scara_pin.cli.main import main
from scara_pin.core.exceptions import SweepSpecError, SweepStoreError
from scara_pin.sim.result import atomic_write_bytes
from scara_pin.sweep.rollout import empty_outputs
from scara_pin.sweep.runner import SweepSpec, load_spec, read_store, run_sweep
from scara_pin.sweep.store import SweepStore

SPEC = SweepSpec({"payload": [0.0, 0.5, 1.0]}, duration=0.1, chunk_size=1)


def _outputs(n: int) -> dict[str, np.ndarray]:
    out = empty_outputs(n)
    out["max_error"][:] = 0.25
    return out


def test_reading_a_store_never_deletes_a_chunk_being_written(tmp_path: Path) -> None:
    """v0.1: opening a store deleted every temp chunk, including one being written (5 of 5 tries)."""
    store = tmp_path / "s"
    inputs = SPEC.inputs()
    writer = SweepStore.open(store, SPEC, inputs)
    try:
        writer.write(0, _outputs(1))
        started, release = threading.Event(), threading.Event()

        def slow(fh: object) -> None:
            np.savez(fh, rows=writer.chunks[1], **_outputs(1))  # type: ignore[arg-type]
            started.set()
            release.wait(10)

        t = threading.Thread(target=atomic_write_bytes, args=(writer._file(1), slow))
        t.start()
        assert started.wait(10)
        temps = list(store.glob(".chunk-000001.npz.*.tmp"))
        assert len(temps) == 1
        for _ in range(5):
            table = read_store(store)
            assert temps[0].exists()
            assert table["row"].tolist() == [0] and table["max_error"].tolist() == [0.25]
        release.set()
        t.join()
        assert read_store(store)["row"].tolist() == [0, 1]
    finally:
        writer.close()


def test_two_writers_are_refused_same_spec_or_not(tmp_path: Path) -> None:
    store = tmp_path / "s"
    with SweepStore.open(store, SPEC, SPEC.inputs()):
        with pytest.raises(SweepStoreError, match="being written by another process"):
            SweepStore.open(store, SPEC, SPEC.inputs())
        other = SweepSpec({"payload": [2.0]}, duration=0.1)
        with pytest.raises(SweepStoreError, match=r"being written|another sweep"):
            run_sweep(other, store=store, progress=False)
    # Released on close: the same spec may write again, another spec is refused by the manifest.
    SweepStore.open(store, SPEC, SPEC.inputs()).close()
    with pytest.raises(SweepStoreError, match="another sweep"):
        SweepStore.open(
            store, SweepSpec({"payload": [2.0]}, duration=0.1), SweepSpec({"payload": [2.0]}).inputs()
        )


_HOLD = """
import sys, time
from scara_pin.sweep.runner import SweepSpec
from scara_pin.sweep.store import SweepStore
spec = SweepSpec({"payload": [0.0, 0.5, 1.0]}, duration=0.1, chunk_size=1)
store = SweepStore.open(sys.argv[1], spec, spec.inputs())
print("locked", flush=True)
time.sleep(60)
"""


def test_writer_in_another_process_is_refused_and_its_death_releases_the_lock(tmp_path: Path) -> None:
    store = tmp_path / "s"
    proc = subprocess.Popen([sys.executable, "-c", _HOLD, str(store)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "locked"
        with pytest.raises(SweepStoreError, match=f"pid {proc.pid}"):
            SweepStore.open(store, SPEC, SPEC.inputs())
        assert read_store(store)["row"].size == 0  # reading is fine meanwhile
    finally:
        proc.kill()
        proc.wait()
    SweepStore.open(store, SPEC, SPEC.inputs()).close()  # the system released the dead writer's lock


def test_only_the_lock_holder_removes_stale_temps(tmp_path: Path) -> None:
    store = tmp_path / "s"
    SweepStore.open(store, SPEC, SPEC.inputs()).close()
    stale = store / ".chunk-000002.npz.999999999.abcd.tmp"
    stale.write_bytes(b"left by a killed writer")
    read_store(store)
    assert stale.exists()
    SweepStore.open(store, SPEC, SPEC.inputs()).close()
    assert not stale.exists()


def test_read_only_store_cannot_write(tmp_path: Path) -> None:
    store = tmp_path / "s"
    SweepStore.open(store, SPEC, SPEC.inputs()).close()
    _, _, reader = SweepStore.reader(store)
    with pytest.raises(SweepStoreError, match="not open for writing"):
        reader.write(0, _outputs(1))


def _npy_bytes() -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.zeros(3))
    return buf.getvalue()


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda f: f.write_bytes(f.read_bytes()[:60]), "truncated"),
        (lambda f: f.write_bytes(_npy_bytes()), r"single \.npy"),
        (lambda f: f.write_bytes(b""), "truncated"),
    ],
)
def test_damaged_chunks_are_typed_errors(tmp_path: Path, damage: object, message: str) -> None:
    store = tmp_path / "s"
    with SweepStore.open(store, SPEC, SPEC.inputs()) as w:
        w.write(0, _outputs(1))
    damage(store / "chunk-000000.npz")  # type: ignore[operator]
    with pytest.raises(SweepStoreError, match=message):
        read_store(store)


@pytest.mark.parametrize(
    "manifest", ["[" * 100_000, "[]", "{broken", '{"format": "scara-pin-sweep-store", "version": 1}']
)
def test_damaged_manifests_are_typed_errors(tmp_path: Path, manifest: str) -> None:
    store = tmp_path / "s"
    store.mkdir()
    (store / "sweep.json").write_text(manifest)
    with pytest.raises(SweepStoreError):
        read_store(store)


def test_binary_and_directory_spec_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    binary = tmp_path / "spec.toml"
    binary.write_bytes(bytes(range(256)))
    with pytest.raises(SweepSpecError, match="not UTF-8"):
        load_spec(binary)
    with pytest.raises(SweepSpecError, match="is a directory"):
        load_spec(tmp_path)
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 50_000 + "]" * 50_000 + "\n")
    with pytest.raises(SweepSpecError):
        load_spec(deep)
    for spec in (binary, tmp_path, deep):
        assert main(["sweep", str(spec), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("scara-pin: error:") == 3
