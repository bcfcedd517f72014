"""Worker processes that end with their parent: no orphans after SIGINT, SIGTERM or SIGKILL.

:func:`end_with_parent` is the initializer of the ``ProcessPoolExecutor`` workers started by
``scara-pin sweep --workers N`` and ``scara-pin tune --workers N``. In each worker it

- asks Linux to send SIGKILL when the parent dies (``prctl(PR_SET_PDEATHSIG)``, via ctypes);
- starts a watchdog thread that exits the worker when its parent process changes (the parent
  died and the worker was re-parented), for systems without ``prctl`` and as a second guard;
- ignores SIGINT: a Ctrl-C reaches the whole foreground process group, and the parent, which
  handles it, stops the workers itself (:func:`stop_workers`).

With the workers gone, multiprocessing's resource tracker (whose pipe the workers share) sees
end-of-file and exits too.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor

__all__ = ["WATCHDOG_PERIOD", "end_with_parent", "stop_workers"]

WATCHDOG_PERIOD = 0.5
"""How often a worker's watchdog checks that its parent lives, in [s]."""

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def _watch(parent_pid: int) -> None:
    while True:
        if os.getppid() != parent_pid:
            os._exit(1)  # the parent is gone: leave at once, without cleanup of the parent's state
        time.sleep(WATCHDOG_PERIOD)


def end_with_parent(parent_pid: int) -> None:
    """Make this (worker) process end when process ``parent_pid`` ends; see the module docstring."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)
    threading.Thread(target=_watch, args=(parent_pid,), name="end-with-parent", daemon=True).start()


def stop_workers(pool: ProcessPoolExecutor) -> None:
    """Stop a process pool now: cancel queued work and terminate this process's worker children.

    For an interrupted command: ``shutdown(wait=True)`` would wait for the running chunks.
    Terminates every live ``multiprocessing`` child of this process (in the CLI, the pool's).
    """
    pool.shutdown(wait=False, cancel_futures=True)
    for child in multiprocessing.active_children():
        child.terminate()
    for child in multiprocessing.active_children():
        child.join(timeout=5.0)
