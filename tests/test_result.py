from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from scara_pin.core.exceptions import ResultFileError, ResultNotFoundError
from scara_pin.sim.result import SimulationResult


def _result(n: int = 501, seed: int = 0) -> SimulationResult:
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 0.5, n)
    arrays = {k: rng.normal(size=(n, 3)) for k in ("q", "v", "q_d", "v_d", "tau", "u")}
    meta = {"scenario": "thesis", "plant": {"m3": 1.0, "effort_limit": [150.0, 75.0, 400.0]}, "x": 0.1 + 0.2}
    return SimulationResult(t, joint_names=("joint1", "joint2", "joint3"), metadata=meta, **arrays)


def test_save_load_is_bit_identical(tmp_path: Path) -> None:
    r = _result()
    path = r.save(tmp_path / "sub" / "run.npz")
    back = SimulationResult.load(path)
    assert back == r
    for k in ("t", "q", "v", "q_d", "v_d", "tau", "u"):
        assert getattr(back, k).tobytes() == getattr(r, k).tobytes()
    assert back.metadata["x"] == 0.1 + 0.2
    assert not back.q.flags.writeable
    assert [p.name for p in path.parent.iterdir()] == ["run.npz"]  # no temporary left behind


def test_killed_save_never_leaves_a_truncated_file(tmp_path: Path) -> None:
    """A process killed (SIGKILL) in the middle of writing leaves the previous file intact."""
    final = tmp_path / "run.npz"
    old = _result(seed=1)
    old.save(final)
    script = textwrap.dedent(f"""
        import os, signal, numpy as np
        from scara_pin.sim.result import SimulationResult
        t = np.linspace(0, 1, 200001)
        z = np.zeros((t.size, 3))
        r = SimulationResult(t, z, z, z, z, z, z)
        real = np.savez
        def dying_savez(fh, **arrays):
            fh.write(b"PK\\x03\\x04 partial zip data")
            fh.flush()
            os.kill(os.getpid(), signal.SIGKILL)
        np.savez = dying_savez
        r.save({str(final)!r})
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=120)
    assert proc.returncode == -9, proc.stderr.decode()
    assert SimulationResult.load(final) == old
    leftovers = [p for p in tmp_path.iterdir() if p.name != "run.npz"]
    assert all(p.name.startswith(".run.npz.") and p.suffix == ".tmp" for p in leftovers)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ResultNotFoundError, match="not found") as info:
        SimulationResult.load(tmp_path / "none.npz")
    assert isinstance(info.value, FileNotFoundError)


def test_truncated_file(tmp_path: Path) -> None:
    path = _result().save(tmp_path / "run.npz")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ResultFileError, match="truncated or not a scara_pin result"):
        SimulationResult.load(path)


def test_not_a_result(tmp_path: Path) -> None:
    path = tmp_path / "other.npz"
    np.savez(path, a=np.zeros(3))
    with pytest.raises(ResultFileError, match="missing"):
        SimulationResult.load(path)
    text = tmp_path / "text.npz"
    text.write_text("hello")
    with pytest.raises(ResultFileError):
        SimulationResult.load(text)


def test_non_finite_samples_are_rejected(tmp_path: Path) -> None:
    r = _result()
    q = np.array(r.q)
    q[10, 1] = np.nan
    with pytest.raises(ResultFileError, match=r"q has a non-finite sample at index \(10, 1\)"):
        SimulationResult(r.t, q, r.v, r.q_d, r.v_d, r.tau, r.u)
    path = tmp_path / "nan.npz"
    arrays = {k: getattr(r, k) for k in ("t", "v", "q_d", "v_d", "tau", "u")}
    np.savez(
        path,
        q=q,
        format_version=np.array(1),
        joint_names=np.array(r.joint_names),
        metadata=np.array(json.dumps(r.metadata)),
        **arrays,
    )
    with pytest.raises(ResultFileError, match="non-finite"):
        SimulationResult.load(path)


def test_inconsistent_shapes_and_times() -> None:
    r = _result()
    with pytest.raises(ResultFileError, match="expected"):
        SimulationResult(r.t, r.q[:-1], r.v, r.q_d, r.v_d, r.tau, r.u)
    with pytest.raises(ResultFileError, match="strictly increasing"):
        SimulationResult(r.t[::-1], r.q, r.v, r.q_d, r.v_d, r.tau, r.u)


def test_joint_names_from_another_robot() -> None:
    r = _result()
    r.check_joint_names(("joint1", "joint2", "joint3"))
    with pytest.raises(ResultFileError, match="from a robot with joints"):
        r.check_joint_names(("shoulder", "elbow", "wrist"))


def test_saved_files_get_normal_permissions(tmp_path: Path) -> None:
    """Atomic writes go through mkstemp (0600); the final file must look like open() made it."""
    import os

    mask = os.umask(0o022)
    os.umask(mask)
    path = _result().save(tmp_path / "run.npz")
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask
    path.chmod(0o640)
    _result(seed=2).save(path)  # replacing keeps the existing file's mode
    assert path.stat().st_mode & 0o777 == 0o640
