"""No orphans: `scara-pin sweep --workers 2` pool workers and the resource tracker end with their parent.

Real processes: the CLI runs in its own session, the test finds its children in /proc, signals
the parent and waits for every child to end.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

SPEC = """
[sweep]
scenario = "thesis"
duration = 10.0
chunk_size = 1
[grid]
payload = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1]
"""


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")  # a zombie has ended; only its exit status is left


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_sweep_workers_end_with_their_parent(tmp_path: Path, sig: signal.Signals) -> None:
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    exe = Path(sys.executable).with_name("scara-pin")
    cmd = [str(exe), "sweep", str(spec), "--workers", "2", "--no-progress", "--out", str(tmp_path / "t.csv")]
    parent = subprocess.Popen(cmd, start_new_session=True, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        kids: list[int] = []
        while time.monotonic() < deadline and len(kids) < 3:  # 2 workers + the resource tracker
            time.sleep(0.2)
            kids = _children(parent.pid)
        assert len(kids) >= 3, f"expected 2 workers and a resource tracker, found {kids}"
        time.sleep(1.0)  # let the workers start their chunks
        os.kill(parent.pid, sig)
        parent.wait(timeout=30)
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.1)
        left = [k for k in kids if _alive(k)]
        assert not left, f"orphans after {sig.name}: {left}"
        if sig == signal.SIGINT:
            assert parent.returncode == 130
            assert parent.stderr is not None and "Traceback" not in parent.stderr.read()
        else:
            assert parent.returncode == -sig
    finally:
        with contextlib.suppress(ProcessLookupError):  # the session this test started, if anything is left
            os.killpg(parent.pid, signal.SIGKILL)
        parent.wait()
