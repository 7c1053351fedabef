"""The channel between the device loop and the planner: a small lock-guarded shared block.

The paper's two loops share "only a few data": the user's state one way, ``Fa`` the other.
:class:`SharedState` holds them, with the loop's counters and the stop flag, in one float64
block. Every access takes the block's lock and copies in or out, so a reader never sees a
half-written state, and the lock is the memory barrier on every CPU (no reliance on x86's
ordering). Nobody waits long: an access that cannot take the lock within ``lock_timeout``
gives up, is counted (:attr:`SharedState.give_ups`, reported by the session) and that round
goes on without it.

Between threads the block is a numpy array and the lock a ``threading.Lock``. Between
processes (POSIX: Linux, macOS — the platforms of Pinocchio's wheels) the block is a file
mapped by both (in ``/dev/shm`` where there is one, so it lives in memory) and the lock is an
``flock`` on that same file, taken after the process's own ``threading.Lock``. The kernel
releases an ``flock`` when its holder dies, so a device-loop process killed in the middle of
an access cannot lock the planner out.

:class:`SharedUserSource` is the planner's side: a
:class:`~hpp_irrt.interaction.UserSource` reading the block.
"""

from __future__ import annotations

import contextlib
import logging
import mmap
import os
import tempfile
import threading
import time
import weakref

import numpy as np

from .interaction import Feedback, UserState

log = logging.getLogger(__name__)

try:  # POSIX
    import fcntl
except ImportError:  # pragma: no cover - Windows: the loop runs in a thread there
    fcntl = None

# Layout of the block (float64): header, then q, q_before, fa.
(
    SEQ,
    T,
    ACTIVITY,
    CONNECTED,
    STALE,
    SAMPLES,
    REJECTED,
    TICKS,
    STOP,
    FA_SEQ,
    STARTED,
    READY,
    LOST,
    STALLED,
    PLANNER_STOP,
) = range(15)
HEADER = 15  # LOST, STALLED: set by the session's watcher; PLANNER_STOP: by the session

#: What the planner reads: (device time, q, q_before, activity, stale, connected).
UserReading = tuple[float, np.ndarray, np.ndarray, float, bool, bool]


def _remove_file(path: str) -> None:
    with contextlib.suppress(FileNotFoundError):
        os.unlink(path)


def shared_directory() -> str:
    """Where the block's file goes: ``/dev/shm`` (memory) if there is one, else the temp dir."""
    return "/dev/shm" if os.path.isdir("/dev/shm") else tempfile.gettempdir()


class SharedState:
    """The lock-guarded float64 block shared by the device loop and the planner.

    Args:
        nq, nv: sizes of configurations and tangent vectors.
        lock_timeout: seconds an access waits for the lock before giving up.
        path: the block's file, to share it with another process (``None``: this process
            only). :meth:`create` makes one, :meth:`attach` opens it from the other side.

    Attributes:
        give_ups: accesses that gave up, counted on this side of the channel.
    """

    def __init__(self, nq: int, nv: int, lock_timeout: float = 0.05, path: str | None = None):
        self.nq, self.nv, self.lock_timeout, self.path = nq, nv, lock_timeout, path
        self.size = HEADER + 2 * nq + nv
        self._thread_lock = threading.Lock()
        self._fd: int | None = None
        self._map: mmap.mmap | None = None
        if path is None:
            self.block = np.zeros(self.size)
            self.block[CONNECTED] = 1.0
        else:
            if fcntl is None:  # pragma: no cover
                raise OSError("a device loop in its own process needs POSIX file locks")
            self._fd = os.open(path, os.O_RDWR)
            self._map = mmap.mmap(self._fd, 8 * self.size)
            self.block = np.frombuffer(self._map, dtype=np.float64)
        self.give_ups = 0

    @classmethod
    def create(cls, nq: int, nv: int, lock_timeout: float = 0.05) -> SharedState:
        """A block in a new file, for a device loop in another process (which attaches)."""
        fd, path = tempfile.mkstemp(prefix="hpp-irrt-device-", dir=shared_directory())
        try:
            os.ftruncate(fd, 8 * (HEADER + 2 * nq + nv))
        finally:
            os.close(fd)
        state = cls(nq, nv, lock_timeout, path)
        state.block[CONNECTED] = 1.0
        # removed by close(unlink=True), or at the latest when this process exits
        state._remove = weakref.finalize(state, _remove_file, path)
        return state

    @classmethod
    def attach(cls, path: str, nq: int, nv: int, lock_timeout: float) -> SharedState:
        """The other process's side of a block made by :meth:`create`."""
        return cls(nq, nv, lock_timeout, path)

    def close(self, unlink: bool = False) -> None:
        """Release the mapping (and remove the file, on the side that created it)."""
        if self._map is not None:
            self.block = np.zeros(self.size)  # drop the view before closing the map
            self._map.close()
            os.close(self._fd)
            self._map, self._fd = None, None
        if unlink and self.path is not None:
            _remove_file(self.path)

    # -- the lock --------------------------------------------------------------------------
    def _acquire(self) -> bool:
        deadline = time.monotonic() + self.lock_timeout
        if not self._thread_lock.acquire(timeout=self.lock_timeout):
            self.give_ups += 1
            return False
        if self._fd is None:
            return True
        tries = 0
        while True:
            try:
                fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                return True
            except BlockingIOError:
                tries += 1
                if time.monotonic() > deadline:
                    self._thread_lock.release()
                    self.give_ups += 1
                    return False
                if tries > 20:  # held for more than a few microseconds: don't burn the CPU
                    time.sleep(2e-5)

    def _release(self) -> None:
        if self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
        self._thread_lock.release()

    def _q(self) -> slice:
        return slice(HEADER, HEADER + self.nq)

    def _q_before(self) -> slice:
        return slice(HEADER + self.nq, HEADER + 2 * self.nq)

    def _fa(self) -> slice:
        return slice(HEADER + 2 * self.nq, HEADER + 2 * self.nq + self.nv)

    # -- writer side: the device loop ------------------------------------------------------
    def exchange(
        self,
        t: float,
        q: np.ndarray | None,
        q_before: np.ndarray | None,
        activity: float,
        stale: bool,
        counters: tuple[int, int, int],
    ) -> tuple[bool, float, np.ndarray] | None:
        """One tick of the loop: publish the user's state (unless ``q`` is None) and the
        (samples, rejected, ticks) counters; return (stop requested, Fa's sequence number,
        Fa) — ``None`` if the lock could not be taken."""
        if not self._acquire():
            return None
        try:
            b = self.block
            if q is not None:
                b[SEQ] += 1.0
                b[T], b[ACTIVITY], b[STALE] = t, activity, float(stale)
                b[self._q()], b[self._q_before()] = q, q_before
                b[STARTED] = 1.0
            b[SAMPLES], b[REJECTED], b[TICKS] = counters
            return bool(b[STOP]), float(b[FA_SEQ]), b[self._fa()].copy()
        finally:
            self._release()

    # -- reader side: the planner ----------------------------------------------------------
    def read_user(self) -> UserReading | None:
        """The latest user state, or ``None`` before the first sample (or on a give-up);
        a loop the session's watcher found dead reads as disconnected, a stalled one as
        stale."""
        if not self._acquire():
            return None
        try:
            b = self.block
            if not b[STARTED]:
                return None
            return (
                float(b[T]),
                b[self._q()].copy(),
                b[self._q_before()].copy(),
                float(b[ACTIVITY]),
                bool(b[STALE] or b[STALLED]),
                bool(b[CONNECTED] and not b[LOST]),
            )
        finally:
            self._release()

    def write_force(self, fa: np.ndarray) -> bool:
        """Publish ``Fa`` for the device (False if the lock could not be taken)."""
        if not self._acquire():
            return False
        try:
            self.block[self._fa()] = fa
            self.block[FA_SEQ] += 1.0
            return True
        finally:
            self._release()

    # -- header values ---------------------------------------------------------------------
    def get(self, index: int) -> float | None:
        """A header value (``None`` if the lock could not be taken)."""
        if not self._acquire():
            return None
        try:
            return float(self.block[index])
        finally:
            self._release()

    def set(self, index: int, value: float) -> bool:
        """Set a header value (False if the lock could not be taken)."""
        if not self._acquire():
            return False
        try:
            self.block[index] = value
            return True
        finally:
            self._release()


class SharedUserSource:
    """The planner's side of the shared block: a :class:`~hpp_irrt.interaction.UserSource`.

    A device that disconnected or went stale, or whose loop the session's watcher found dead
    or stalled, gives states of activity 0: the planner runs as plain RRT.
    """

    def __init__(self, shared: SharedState) -> None:
        self.shared = shared
        self.feedback: Feedback | None = None
        self.disconnected_at_step: int | None = None
        self.stale_steps = 0
        self.last: UserState | None = None

    def user_state(self, step: int) -> UserState | None:
        state = self.shared.read_user()
        if state is None:
            return None
        t, q, q_before, activity, stale, connected = state
        if not connected and self.disconnected_at_step is None:
            self.disconnected_at_step = step
            log.warning("device disconnected at planner step %d: going on as plain RRT", step)
        self.stale_steps += int(stale)
        live = connected and not stale
        self.last = UserState(t, q, q_before, activity if live else 0.0, live)
        return self.last

    def publish(self, feedback: Feedback) -> None:
        self.feedback = feedback
        self.shared.write_force(feedback.fa)
