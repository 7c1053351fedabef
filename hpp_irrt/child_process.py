"""Fresh Python processes for the session's loops, and the pipe that brings their reports back.

The device loop (and, for a notebook's widget devices, the planner) run in processes of
their own. They are started the way ``multiprocessing``'s ``spawn`` starts one — a fresh
interpreter, never ``fork``, which copies a parent's locks mid-use when the parent runs
threads (Jupyter, meshcat's zmq, the session's own) — but without re-running the parent's
main program, so scripts need no ``if __name__ == "__main__":`` guard and sessions start
from notebooks, REPLs and ``python -`` alike. What a child needs comes pickled on its stdin
(the parent's ``sys.path`` first, so that it imports the same modules); it reports through
a pipe of length-prefixed pickles (:class:`Messages`). The child runs in a session of its
own and ignores SIGINT: a terminal's Ctrl-C goes to the parent, which stops its children.
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import subprocess
import sys
from typing import Any

#: The child's first lines: ignore Ctrl-C, read the request, import the target, run it.
_BOOT = """\
import signal; signal.signal(signal.SIGINT, signal.SIG_IGN)
import importlib, pickle, sys
header, payload = pickle.loads(sys.stdin.buffer.read())
sys.path[:] = header["sys_path"]
module, _, name = header["target"].partition(":")
getattr(importlib.import_module(module), name)(header, payload, int(sys.argv[1]))
"""


class Messages:
    """Length-prefixed pickles over a pipe (one end in each process)."""

    def __init__(self, fd: int) -> None:
        self.fd = fd
        self._buffer = bytearray()

    def send(self, message: Any) -> None:
        """Write one message (raises BrokenPipeError once the reader is gone)."""
        data = pickle.dumps(message)
        view = memoryview(len(data).to_bytes(8, "little") + data)
        while view:
            view = view[os.write(self.fd, view) :]

    def receive(self, timeout: float) -> list[Any]:
        """The messages that arrived within ``timeout`` s (raises EOFError once closed)."""
        ready, _, _ = select.select([self.fd], [], [], timeout)
        if ready:
            data = os.read(self.fd, 1 << 20)
            if not data:
                raise EOFError("the child's pipe closed")
            self._buffer += data
        messages = []
        while len(self._buffer) >= 8:
            size = int.from_bytes(self._buffer[:8], "little")
            if len(self._buffer) < 8 + size:
                break
            messages.append(pickle.loads(self._buffer[8 : 8 + size]))
            del self._buffer[: 8 + size]
        return messages

    def close(self) -> None:
        os.close(self.fd)


def start_child(target: str, header: dict[str, Any], payload: bytes) -> tuple[Any, Messages]:
    """Start ``target`` (``"module:function"``, called as ``function(header, payload, fd)``
    with ``fd`` the write end of the report pipe) in a fresh interpreter; return the process
    and the read end of its pipe."""
    read, write = os.pipe()
    try:
        child = subprocess.Popen(
            [sys.executable, "-c", _BOOT, str(write), target],  # (the target shows in ps)
            stdin=subprocess.PIPE,
            pass_fds=(write,),
            start_new_session=True,  # a terminal's Ctrl-C is the parent's to handle
        )
    except BaseException:
        os.close(read)
        raise
    finally:
        os.close(write)  # the child holds the only writer: its death is an EOF here
    try:
        request = {**header, "target": target, "sys_path": sys.path}
        child.stdin.write(pickle.dumps((request, payload)))
        child.stdin.close()
    except BrokenPipeError:  # it died at once: its exit code tells why
        pass
    return child, Messages(read)


def exit_reason(returncode: int | None) -> str:
    """How a child ended, for people: ``killed by signal SIGKILL``, ``exit code 1``."""
    if returncode is None:
        return "it stopped responding"
    if returncode < 0:
        try:
            return f"killed by signal {signal.Signals(-returncode).name}"
        except ValueError:
            return f"killed by signal {-returncode}"
    return f"exit code {returncode}"
