"""The process's meshcat server: started once, on first use, and killed on close or exit.

meshcat's zmq server is a subprocess started in a new session; if nobody kills it, it
survives its parent as an orphan holding ports 7000/6000. This module keeps at most one
per process (the one piece of process-wide state in hpp-irrt, because the server *is* a
process-wide resource) and kills its whole process group on :func:`close_server` and at
interpreter exit.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import logging
import os
import signal
import threading

import meshcat

log = logging.getLogger(__name__)

_lock = threading.Lock()
_visualizer: meshcat.Visualizer | None = None


def shared_visualizer() -> meshcat.Visualizer:
    """The process's meshcat visualizer, starting its server on first call."""
    global _visualizer
    with _lock:
        if _visualizer is None or _visualizer.window.server_proc.poll() is not None:
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL
                _visualizer = meshcat.Visualizer()
            log.info("meshcat server started: %s", _visualizer.url())
        return _visualizer


def close_server() -> None:
    """Kill the process's meshcat server (and its process group), if one runs."""
    global _visualizer
    with _lock:
        vis, _visualizer = _visualizer, None
    if vis is None:
        return
    proc = vis.window.server_proc
    if proc is not None and proc.poll() is None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=5)
        except Exception:  # noqa: BLE001 - last resort at shutdown
            with contextlib.suppress(ProcessLookupError):
                proc.kill()
    with contextlib.suppress(Exception):
        vis.window.zmq_socket.close(linger=0)


atexit.register(close_server)
