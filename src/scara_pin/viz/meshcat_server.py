"""A meshcat server that listens on the loopback interface only, run as a child process.

meshcat 0.3.2's own server (``meshcat.servers.zmqserver``) binds its HTTP/WebSocket side
to **all** interfaces. This module reuses its ``ZMQWebSocketBridge`` (scene tree, WebSocket
fan-out, static viewer files) but binds both sides, HTTP/WebSocket and ZeroMQ, to
127.0.0.1.

Parent side: :class:`LoopbackServer` starts ``python -m scara_pin.viz.meshcat_server`` and
reads the two URLs it prints. The child ends when

- :meth:`LoopbackServer.stop` terminates it (also called by ``weakref.finalize`` when the
  owner is garbage-collected, and at interpreter exit, so after a KeyboardInterrupt too);
- the parent dies in any other way (even SIGKILL): the child watches its stdin, a pipe whose
  only writer is the parent, and exits on end-of-file.

The child runs in its own session, so a Ctrl-C in the parent's terminal reaches the parent
only, which then cleans up, rather than killing the server under a running notebook.
"""

from __future__ import annotations

import argparse
import io
import os
import select
import subprocess
import sys
import threading
import time
import weakref
from collections.abc import Iterator
from contextlib import contextmanager, redirect_stdout
from pathlib import Path
from typing import IO, Any, cast
from urllib.parse import urlsplit

import numpy as np

from ..core.arrays import is_finite_number
from ..core.exceptions import ParameterError, ViewerError

__all__ = ["CLIENTS_COMMAND", "FIRST_WEB_PORT", "LOOPBACK", "REPLY_TIMEOUT_MS", "LoopbackServer", "main"]

LOOPBACK = "127.0.0.1"
"""The only address the server listens on."""

FIRST_WEB_PORT = 7000
"""First HTTP port tried when none is requested (meshcat's default); later ones follow."""

CLIENTS_COMMAND = b"num_clients"
"""Extra ZeroMQ request: the server answers with the number of connected browsers."""

REPLY_TIMEOUT_MS = 10_000
"""How long a client waits for the server's reply to one command, in [ms]."""


def _make_bridge(port: int | None) -> Any:
    """Build meshcat's bridge with every socket on :data:`LOOPBACK` (child side)."""
    import tornado.web
    from meshcat.servers import zmqserver

    class LoopbackApplication(tornado.web.Application):
        def listen(self, port: int, address: str | None = None, **kwargs: Any) -> Any:
            return super().listen(port, address=LOOPBACK, **kwargs)

    class LoopbackBridge(zmqserver.ZMQWebSocketBridge):  # type: ignore[misc]
        def make_app(self) -> tornado.web.Application:
            return LoopbackApplication(
                [
                    (
                        r"/static/(.*)",
                        zmqserver.StaticFileHandlerNoCache,
                        {"path": zmqserver.VIEWER_ROOT, "default_filename": zmqserver.VIEWER_HTML},
                    ),
                    (r"/", zmqserver.WebSocketHandler, {"bridge": self}),
                ]
            )

        def handle_zmq(self, frames: list[bytes]) -> None:
            if frames[0] == CLIENTS_COMMAND:
                self.zmq_socket.send(str(len(self.websocket_pool)).encode("ascii"))
            else:
                super().handle_zmq(frames)

    # zmq_url=None: meshcat binds tcp://{host}:6000 or the next free port, host = loopback.
    return LoopbackBridge(zmq_url=None, host=LOOPBACK, port=port)


def _exit_when_parent_is_gone() -> None:
    """Block until stdin reaches end-of-file (the parent closed it or died), then exit."""
    sys.stdin.buffer.read()
    os._exit(0)


def main(argv: list[str] | None = None) -> int:
    """Run the loopback server (child side); prints ``zmq_url=...`` and ``web_url=...``.

    Parameters
    ----------
    argv : list of str, optional
        ``[--port PORT]``: serve HTTP/WebSocket on exactly this port; without it the first
        free port from :data:`FIRST_WEB_PORT` upwards. Startup failures are printed as one
        ``error=...`` line, with exit status 1.
    """
    parser = argparse.ArgumentParser(description="meshcat server listening on 127.0.0.1 only")
    parser.add_argument("--port", type=int, default=None)
    args = parser.parse_args(argv)
    try:
        bridge = _make_bridge(args.port)
    except Exception as e:  # report any startup failure to the parent, which raises it
        print(f"error={type(e).__name__}: {e}", flush=True)
        return 1
    print(f"zmq_url={bridge.zmq_url}\nweb_url={bridge.web_url}", flush=True)
    # Nobody reads our output from now on: a full pipe must never block the server.
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    threading.Thread(target=_exit_when_parent_is_gone, daemon=True).start()
    bridge.run()
    return 0


def _terminate(process: subprocess.Popen[bytes], sockets: list[Any]) -> None:
    """Close the client sockets, stop the child process and reap it (idempotent)."""
    for socket in sockets:
        socket.close(linger=0)
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    for pipe in (process.stdin, process.stdout):
        if pipe is not None:
            pipe.close()


class LoopbackServer:
    """A running loopback-only meshcat server child process (parent side).

    Parameters
    ----------
    port : int, optional
        HTTP/WebSocket port. ``None`` (default) takes the first free port from
        :data:`FIRST_WEB_PORT` upwards and says so in :attr:`notice` when it is not the first.
        An explicit port that is already in use raises :class:`ViewerError`.
    timeout : float
        How long to wait for the server to come up, in [s].

    Attributes
    ----------
    process : subprocess.Popen
        The server process.
    zmq_url : str
        ``tcp://127.0.0.1:PORT`` for ``meshcat.Visualizer(zmq_url=...)``.
    web_url : str
        ``http://127.0.0.1:PORT/static/``, the page to open in a browser.
    port : int
        The HTTP/WebSocket port in use.
    notice : str
        Where the viewer is, and why on another port than asked for, if so.

    Raises
    ------
    ViewerError
        If the port is in use or invalid (not an integer in 1..65535), or the server does not
        start within ``timeout``.
    ParameterError
        If ``timeout`` is not a finite number of seconds > 0.
    """

    def __init__(self, port: int | None = None, *, timeout: float = 30.0) -> None:
        if port is not None and (
            isinstance(port, bool) or not isinstance(port, (int, np.integer)) or not 0 < port < 65536
        ):
            raise ViewerError(f"port must be an integer in 1..65535 or None (next free port), got {port!r}")
        if not (is_finite_number(timeout) and timeout > 0):
            raise ParameterError(f"timeout must be a finite number of seconds > 0, got {timeout!r}")
        args = [sys.executable, "-u", "-m", __name__] + ([] if port is None else ["--port", str(port)])
        package_root = str(Path(__file__).resolve().parent.parent)
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
        self.process = subprocess.Popen(
            args,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            env=env,
            start_new_session=True,
        )
        self._sockets: list[Any] = []
        self._finalizer = weakref.finalize(self, _terminate, self.process, self._sockets)
        try:
            lines = self._read_handshake(timeout, port)
        except BaseException:
            self.stop()
            raise
        self.zmq_url = lines["zmq_url"]
        self.web_url = lines["web_url"]
        self.port = int(urlsplit(self.web_url).port or 0)
        self.notice = f"meshcat viewer (loopback only): {self.web_url}"
        if port is None and self.port != FIRST_WEB_PORT:
            self.notice += f" (port {FIRST_WEB_PORT} was in use; serving on {self.port})"

    def _read_handshake(self, timeout: float, port: int | None) -> dict[str, str]:
        """Read the child's ``key=value`` startup lines from its stdout pipe."""
        fd = cast("IO[bytes]", self.process.stdout).fileno()
        received = b""
        deadline = time.monotonic() + timeout
        while received.count(b"\n") < 2 and not received.startswith(b"error="):
            remaining = deadline - time.monotonic()
            if remaining <= 0 or not select.select([fd], [], [], remaining)[0]:
                raise ViewerError(f"the meshcat server did not start within {timeout:g} s")
            chunk = os.read(fd, 4096)
            if not chunk:
                break
            received += chunk
        text = received.decode("utf-8", errors="replace")
        if text.startswith("error="):
            hint = (
                f"port {port} on {LOOPBACK} is not available (in use by another program, or not "
                f"allowed); pass port=None for the next free port from {FIRST_WEB_PORT}, or "
                "choose another port "
                if port is not None
                else ""
            )
            raise ViewerError(f"the meshcat server could not start: {hint}({text[6:].strip()})")
        lines = dict(line.partition("=")[::2] for line in text.splitlines())
        if "zmq_url" not in lines or "web_url" not in lines:
            code = self.process.wait()
            raise ViewerError(f"the meshcat server exited during startup with status {code}")
        return lines

    @property
    def pid(self) -> int:
        """Process id of the server."""
        return self.process.pid

    def connect(self) -> Any:
        """Return a ``meshcat.Visualizer`` driving this server; :meth:`stop` disconnects it.

        Each command waits at most :data:`REPLY_TIMEOUT_MS` for the server's reply.
        """
        import meshcat
        import zmq

        with redirect_stdout(io.StringIO()):  # meshcat prints the URL; our owner says more
            vis = meshcat.Visualizer(zmq_url=self.zmq_url)
        socket = vis.window.zmq_socket
        socket.setsockopt(zmq.RCVTIMEO, REPLY_TIMEOUT_MS)
        socket.setsockopt(zmq.SNDTIMEO, REPLY_TIMEOUT_MS)
        self._sockets.append(socket)
        return vis

    @contextmanager
    def talking(self) -> Iterator[None]:
        """Raise :class:`ViewerError` if the server is stopped or has exited, or fails to answer.

        Wrap every exchange with the server in this context: ZeroMQ errors inside it become
        a ``ViewerError`` that says whether the process is gone.
        """
        import zmq

        if not self._finalizer.alive:
            raise ViewerError("this viewer is closed; create a new one")
        if self.process.poll() is not None:
            raise ViewerError(
                f"the meshcat server (pid {self.pid}) has exited with status {self.process.returncode}; "
                "create a new viewer"
            )
        try:
            yield
        except zmq.ZMQError as e:
            state = "has exited" if self.process.poll() is not None else "did not answer"
            raise ViewerError(
                f"the meshcat server (pid {self.pid}) {state} ({e}); create a new viewer"
            ) from e

    def browsers(self) -> int:
        """Return the number of browser tabs connected to the server now."""
        import zmq

        socket: zmq.Socket[bytes] = zmq.Context.instance().socket(zmq.REQ)
        socket.setsockopt(zmq.RCVTIMEO, REPLY_TIMEOUT_MS)
        try:
            with self.talking():
                socket.connect(self.zmq_url)
                socket.send(CLIENTS_COMMAND)
                return int(socket.recv())
        finally:
            socket.close(linger=0)

    def wait_for_browser(self, timeout: float | None = None) -> bool:
        """Block until a browser tab is connected, at most ``timeout`` s; return whether one is.

        Raises
        ------
        ParameterError
            If ``timeout`` is not ``None`` or a finite number of seconds >= 0.
        """
        if timeout is not None and not (is_finite_number(timeout) and timeout >= 0):
            raise ParameterError(f"timeout must be None or a finite number of seconds >= 0, got {timeout!r}")
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.browsers() == 0:
            if deadline is not None and time.monotonic() >= deadline:
                return False
            time.sleep(0.05)
        return True

    def stop(self) -> None:
        """Disconnect the clients, terminate the server process and wait for it (idempotent)."""
        self._finalizer()


if __name__ == "__main__":
    sys.exit(main())
