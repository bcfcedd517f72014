"""Every loader wraps every failure; headers are checked before allocation; killed saves leave no temps."""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from scara_pin.core.exceptions import (
    LimitExceededError,
    OutputPathError,
    ResultFileError,
    ResultNotFoundError,
)
from scara_pin.core.limits import raised_limits
from scara_pin.sim.result import SimulationResult, atomic_write_bytes


def _result(n: int = 11) -> SimulationResult:
    t = np.linspace(0.0, 0.01, n)
    z = np.zeros((n, 3))
    return SimulationResult(t, z, z, z, z, z, z, metadata={"scenario": "test"})


def _members(path: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as zf:
        return {n: zf.read(n) for n in zf.namelist()}


def _rezip(path: Path, members: dict[str, bytes], compression: int = zipfile.ZIP_STORED) -> None:
    with zipfile.ZipFile(path, "w", compression=compression) as zf:
        for name, data in members.items():
            zf.writestr(name, data)


def _npy_header(shape: tuple[int, ...], descr: str = "<f8") -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": descr, "fortran_order": False, "shape": shape})
    return buf.getvalue()


def test_header_claiming_1e11_rows_is_refused_before_allocating(tmp_path: Path) -> None:
    """v0.1: an 8.8 kB file whose header claims 10¹¹ rows asked for 2 TiB."""
    path = _result().save(tmp_path / "run.npz")
    members = _members(path)
    members["q.npy"] = _npy_header((10**11, 3)) + bytes(8000)
    _rezip(path, members)
    assert path.stat().st_size < 20_000
    start = time.perf_counter()
    with pytest.raises(LimitExceededError, match="npz_array_elements"):
        SimulationResult.load(path)
    assert time.perf_counter() - start < 1.0


def test_header_claiming_more_than_its_data_is_corrupt(tmp_path: Path) -> None:
    path = _result().save(tmp_path / "run.npz")
    members = _members(path)
    members["q.npy"] = _npy_header((1000, 3)) + bytes(80)
    _rezip(path, members)
    with pytest.raises(ResultFileError, match="claims shape"):
        SimulationResult.load(path)


def test_zip_bomb_stops_at_the_decompressed_size_limit(tmp_path: Path) -> None:
    path = _result().save(tmp_path / "run.npz")
    members = _members(path)
    members["padding.npy"] = _npy_header((2_000_000,)) + bytes(16_000_000)
    _rezip(path, members, zipfile.ZIP_DEFLATED)
    assert path.stat().st_size < 100_000  # 16 MB of zeros deflate to about 16 kB
    with raised_limits(npz_bytes=10_000_000), pytest.raises(LimitExceededError, match="npz_bytes"):
        SimulationResult.load(path)


def test_npy_named_npz(tmp_path: Path) -> None:
    path = tmp_path / "array.npz"
    np.save(tmp_path / "array.npy", np.zeros((3, 3)))
    (tmp_path / "array.npy").rename(path)
    with pytest.raises(ResultFileError, match=r"single \.npy array"):
        SimulationResult.load(path)


def test_object_arrays_are_never_unpickled(tmp_path: Path) -> None:
    path = _result().save(tmp_path / "run.npz")
    members = _members(path)
    buf = io.BytesIO()
    np.save(buf, np.array([{"x": 1}], dtype=object), allow_pickle=True)
    members["joint_names.npy"] = buf.getvalue()
    _rezip(path, members)
    with pytest.raises(ResultFileError, match="never unpickles"):
        SimulationResult.load(path)


@pytest.mark.parametrize("metadata", ["[" * 100_000, "[1, 2]", "{not json"])
def test_bad_metadata_json(tmp_path: Path, metadata: str) -> None:
    path = _result().save(tmp_path / "run.npz")
    members = _members(path)
    buf = io.BytesIO()
    np.save(buf, np.array(metadata))
    members["metadata.npy"] = buf.getvalue()
    _rezip(path, members)
    with pytest.raises(ResultFileError, match=r"metadata|not a scara_pin result"):
        SimulationResult.load(path)


@pytest.mark.parametrize(
    ("member", "value", "message"),
    [
        ("q.npy", np.full((11, 3), "abc"), "q must be an array of real numbers: its dtype is <U3"),
        ("q.npy", np.zeros((11, 3), dtype=[("a", "f8")]), "q must be an array of real numbers"),
        ("q.npy", np.zeros((11, 3), dtype=complex), "its dtype is complex128"),  # was cast, dropping a part
        (
            "format_version.npy",
            np.array(np.inf),
            "format_version. is a 0-D float64 array, not a 0-D array of integers",
        ),
        # v0.1: a version 1.7 or True read as 1, bytes joint names loaded as "b'joint1'"
        (
            "joint_names.npy",
            np.array([b"joint1", b"joint2", b"joint3"]),
            r"'joint_names' is a 1-D \|S6 array",
        ),
        (
            "joint_names.npy",
            np.array([1, 2, 3]),
            "'joint_names' is a 1-D int64 array, not a 1-D array of str",
        ),
        ("format_version.npy", np.array(1.7), "'format_version' is a 0-D float64 array"),
        ("format_version.npy", np.array(True), "'format_version' is a 0-D bool array"),
        ("format_version.npy", np.array("1"), "'format_version' is a 0-D <U1 array"),
        ("metadata.npy", np.array(b"{}"), r"'metadata' is a 0-D \|S2 array, not a 0-D array of str"),
    ],
)
def test_foreign_arrays_are_a_result_file_error(
    tmp_path: Path, member: str, value: NDArray[Any], message: str
) -> None:
    path = _result().save(tmp_path / "run.npz")
    members = _members(path)
    buf = io.BytesIO()
    np.save(buf, value)
    members[member] = buf.getvalue()
    _rezip(path, members)
    with pytest.raises(ResultFileError, match=message):
        SimulationResult.load(path)


def test_a_result_that_could_not_reload_is_refused_when_built(tmp_path: Path) -> None:
    good = _result()
    arrays = {k: getattr(good, k) for k in ("t", "q", "v", "q_d", "v_d", "tau", "u")}
    cases: list[tuple[dict[str, object], str]] = [
        ({"metadata": [1, 2]}, "metadata must be a dict, got list"),  # saved, then refused by load
        ({"joint_names": ("a\x00", "b", "c")}, "must not hold NUL characters"),  # reloaded as "a"
        ({"joint_names": "abc"}, "joint_names must be a sequence of str"),
    ]
    for extra, message in cases:
        with pytest.raises(ResultFileError, match=message):
            SimulationResult(**arrays, **extra)  # type: ignore[arg-type]
    deep: object = []
    for _ in range(5000):
        deep = [deep]
    refused = ""
    try:  # Python 3.10-3.12's json gives up at this depth (a RecursionError, raw before)
        built = SimulationResult(**arrays, metadata={"d": deep})
    except ResultFileError as e:
        refused = str(e)
    else:  # 3.13's goes deeper: then the result must reload equal
        assert SimulationResult.load(built.save(tmp_path / "deep.npz")) == built
    assert not refused or "metadata must be JSON-serialisable" in refused


def test_truncated_member_data(tmp_path: Path) -> None:
    path = _result(2000).save(tmp_path / "run.npz")
    data = path.read_bytes()
    for cut in (100, len(data) // 3, len(data) - 30):
        path.write_bytes(data[:cut])
        with pytest.raises(ResultFileError):
            SimulationResult.load(path)


def test_output_path_that_is_a_directory(tmp_path: Path) -> None:
    with pytest.raises(OutputPathError, match="is a directory"):
        _result().save(tmp_path)
    with pytest.raises(OutputPathError, match="str or path-like"):
        _result().save(3)  # type: ignore[arg-type]


_SLOW_SAVE = """
import sys, time
from scara_pin.sim.result import atomic_write_bytes
def write(fh):
    fh.write(b"partial")
    fh.flush()
    print("writing", flush=True)
    time.sleep(60)
atomic_write_bytes(sys.argv[1], write)
"""


def test_killed_save_leaves_no_temp_after_the_next_save(tmp_path: Path) -> None:
    target = tmp_path / "run.npz"
    proc = subprocess.Popen(
        [sys.executable, "-c", _SLOW_SAVE, str(target)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "writing"
        temps = list(tmp_path.glob(".run.npz.*.tmp"))
        assert len(temps) == 1 and f".{proc.pid}." in temps[0].name
        # A concurrent save (the writer is alive) leaves its temporary file alone.
        _result().save(tmp_path / "other.npz")
        assert temps[0].exists()
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait()
    assert temps[0].exists() and not target.exists()
    atomic_write_bytes(tmp_path / "third.bin", lambda fh: fh.write(b"x"))
    assert not list(tmp_path.glob(".*.tmp"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.npz", "third.bin"]


@pytest.mark.parametrize("name", ["run.txt", "run", "run.npz.png"])
def test_save_refuses_another_suffix_than_npz(tmp_path: Path, name: str) -> None:
    """v0.1: save("run.txt") wrote a zip archive named run.txt (the command line refuses it)."""
    with pytest.raises(
        OutputPathError, match=r"a result is a \.npz file, not '.*'; name it e.g. 'run.*\.npz'"
    ):
        _result().save(tmp_path / name)
    assert list(tmp_path.iterdir()) == []


def test_unusable_paths_are_output_path_errors(tmp_path: Path) -> None:
    """v0.1: a NUL character raised numpy's ValueError, an over-long name an OSError from pathlib."""
    with pytest.raises(OutputPathError, match="cannot hold a NUL character"):
        _result().save(f"{tmp_path}/a\x00b.npz")
    with pytest.raises(OutputPathError, match="File name too long"):
        _result().save(tmp_path / ("a" * 300 + ".npz"))
    with pytest.raises(ResultNotFoundError, match=r"cannot read the result file .*File name too long"):
        SimulationResult.load(tmp_path / ("a" * 300 + ".npz"))
    assert list(tmp_path.iterdir()) == []


def test_a_long_valid_name_is_written(tmp_path: Path) -> None:
    """v0.1: the temporary file's name added about 25 bytes to the final one: 240-byte names failed."""
    name = "é" * 120 + ".npz"  # 244 bytes: a valid name on every usual file system
    path = _result().save(tmp_path / name)
    assert SimulationResult.load(path) == _result()
    assert [p.name for p in tmp_path.iterdir()] == [name]


def test_a_duration_that_overflows_is_refused() -> None:
    """v0.1: t from -1e308 to 1.7e308 s gave duration inf, and Viewer.play looped for ever."""
    z = np.zeros((3, 3))
    with pytest.raises(ResultFileError, match="duration overflows float64"):
        SimulationResult(np.array([-1e308, 0.0, 1.7e308]), z, z, z, z, z, z)
