"""The lock-guarded shared block between the device loop and the planner."""

import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from hpp_irrt.device_channel import STOP, SharedState

NQ, NV = 7, 6

#: A writer in another process, at ~10 kHz (ten times the loop's rate): publishes states
#: whose every value is its counter k, checks that every Fa it reads is uniform too, prints
#: how many torn ones it saw.
WRITER = """
import sys, time
import numpy as np
from hpp_irrt.device_channel import SharedState
shared = SharedState.attach(sys.argv[1], 7, 6, 0.05)
torn = reads = k = 0
while True:
    k += 1
    q = np.full(7, float(k))
    reply = shared.exchange(float(k), q, q, float(k), False, (k, k, k))
    time.sleep(1e-4)
    if reply is None:
        continue
    stop, seq, fa = reply
    reads += 1
    torn += int(np.ptp(fa) != 0.0)
    if stop:
        break
print(torn, reads, k)
"""

#: Holds the block's lock until killed.
HOLDER = """
import fcntl, os, sys, time
fd = os.open(sys.argv[1], os.O_RDWR)
fcntl.flock(fd, fcntl.LOCK_EX)
print("held", flush=True)
time.sleep(600)
"""


@pytest.fixture
def shared():
    state = SharedState.create(NQ, NV, lock_timeout=0.05)
    yield state
    state.close(unlink=True)


def test_reads_across_processes_are_never_torn(shared):
    writer = subprocess.Popen(
        [sys.executable, "-c", WRITER, shared.path], stdout=subprocess.PIPE, text=True
    )
    try:
        seen, j = set(), 0
        deadline = time.monotonic() + 60.0  # the writer's imports, then 1.5 s of racing
        while time.monotonic() < deadline:
            if len(seen) == 1:
                deadline = time.monotonic() + 1.5
            j += 1
            assert shared.write_force(np.full(NV, float(j)))
            reading = shared.read_user()
            if reading is None:
                continue
            t, q, q_before, activity, _, _ = reading
            values = np.concatenate([[t, activity], q, q_before])
            assert np.ptp(values) == 0.0, f"a torn read: {values}"
            seen.add(t)
        shared.set(STOP, 1.0)
        torn, reads, writes = map(int, writer.communicate(timeout=30)[0].split())
    finally:
        writer.kill()
    assert len(seen) > 100 and writes > 1000  # both sides really raced
    assert reads > 1000 and torn == 0
    assert shared.give_ups == 0


def test_a_lock_held_too_long_is_a_counted_give_up_and_a_dead_holder_frees_it(shared):
    assert shared.read_user() is None  # nothing published yet: not a give-up
    assert shared.give_ups == 0
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLDER, shared.path], stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        begun = time.monotonic()
        assert shared.get(STOP) is None and not shared.write_force(np.zeros(NV))
        assert shared.give_ups == 2
        assert time.monotonic() - begun < 1.0  # each waited lock_timeout, then gave up
    finally:
        holder.kill()  # a holder that dies mid-access: the kernel releases its lock
        holder.wait()
    assert shared.write_force(np.ones(NV)) and shared.get(STOP) == 0.0
    assert shared.give_ups == 2


def test_threads_of_one_process_share_a_block_without_a_file():
    state = SharedState(NQ, NV, lock_timeout=0.05)
    assert state.path is None
    q = np.arange(NQ, dtype=float)
    stop, seq, fa = state.exchange(1.5, q, q + 1, 0.5, False, (1, 0, 1))
    assert not stop and seq == 0.0 and not fa.any()
    t, q_read, q_before, activity, stale, connected = state.read_user()
    assert t == 1.5 and activity == 0.5 and not stale and connected
    np.testing.assert_array_equal(q_read, q)
    np.testing.assert_array_equal(q_before, q + 1)
    holder = threading.Thread(target=lambda: (state._thread_lock.acquire(), time.sleep(0.3)))
    holder.start()
    time.sleep(0.05)
    assert state.read_user() is None and state.give_ups == 1
    holder.join()
