"""The device loop: filtering, re-anchoring, its process (Ctrl-C, death, stalls, start)."""

import logging
import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest

from hpp_irrt.device_channel import READY
from hpp_irrt.device_loop import DeviceLoop, DeviceLoopOptions
from hpp_irrt.devices import Device, DeviceError, DeviceSample
from hpp_irrt.session import SharedUserSource
from tests.devices.conftest import se3, space_of

JUMP_AT = 0.3


class Sliding(Device):
    """Slides along x at 0.1 m/s; ``jump`` (m) is added from ``JUMP_AT`` s on (a clutch),
    or only to the sample at ``JUMP_AT`` (a lone outlier) when ``lone``."""

    name = "sliding"

    def __init__(self, jump=0.0, lone=False, freeze_at=None):
        super().__init__(7)
        self.jump, self.lone, self.freeze_at = jump, lone, freeze_at
        self.outlier_sent = False

    def read(self, t):
        if self.freeze_at is not None and t > self.freeze_at:
            self.freeze_at = None
            time.sleep(1.5)  # a driver call that blocks
        x = 0.1 * t
        if t >= JUMP_AT and not (self.lone and self.outlier_sent):
            x += self.jump
            self.outlier_sent = self.lone
        return DeviceSample(t, se3([x - 0.5, 0.0, 0.0]))


def run_loop(device, seconds, **options):
    loop = DeviceLoop(device, space_of("freeflyer"), DeviceLoopOptions(**options))
    loop.start()
    assert loop.wait_started()
    time.sleep(seconds)
    return loop, loop.stop()


def test_a_jump_the_device_stays_at_reanchors_instead_of_locking_it_out(caplog):
    with caplog.at_level(logging.WARNING):
        loop, log = run_loop(Sliding(jump=0.8), 0.8, process=False, reanchor_samples=5)
    assert log.reanchors == 1 and log.reasons == {"jump": 4}  # 4 refused, the 5th re-anchors
    t = np.array(log.t)
    accepted = np.array(log.accepted)
    assert accepted[t > JUMP_AT + 0.05].all()  # the device is followed again after the jump
    last = np.array(log.q)[-1]
    assert last[0] == pytest.approx(0.1 * t[-1] + 0.8 - 0.5)
    assert "re-anchored" in caplog.text and "jumped 0.8" in caplog.text
    assert log.summary()["reanchors"] == 1


def test_the_horizon_restarts_at_a_reanchor(caplog):
    """Right after a re-anchor, q_before is on the new side: the jump is not user motion."""
    loop = DeviceLoop(Sliding(jump=0.8), space_of("freeflyer"), DeviceLoopOptions(process=False))
    loop.start()
    try:
        while loop.log.reanchors == 0:
            time.sleep(0.005)
        _, q, q_before, _, _, _ = loop.shared.read_user()
    finally:
        loop.stop()
    assert abs(q[0] - q_before[0]) < 0.1  # (the 0.5 s horizon would span the 0.8 m jump)


def test_a_lone_outlier_is_rejected_and_does_not_move_the_anchor():
    loop, log = run_loop(Sliding(jump=0.8, lone=True), 0.6, process=False)
    assert log.reasons == {"jump": 1} and log.reanchors == 0
    last = np.array(log.q)[-1]
    assert last[0] == pytest.approx(0.1 * log.t[-1] - 0.5)


def test_the_loop_process_ignores_ctrl_c_and_reports_normally():
    loop = DeviceLoop(Sliding(), space_of("freeflyer"))
    assert loop.process
    loop.start()
    try:
        assert loop.wait_started(timeout=10)
        os.kill(loop.pid, signal.SIGINT)  # a terminal sends it to the whole process group
        time.sleep(0.5)
        assert loop.running and loop.lost is None
    finally:
        log = loop.stop()
    assert not log.error and not log.disconnected and log.rate() > 0
    assert log.duration > 0.5 and len(log.t) > 100


def test_a_killed_loop_process_is_noticed_fast_and_keeps_what_it_streamed():
    loop = DeviceLoop(Sliding(), space_of("freeflyer"))
    loop.start()
    assert loop.wait_started(timeout=10)
    time.sleep(0.5)
    os.kill(loop.pid, signal.SIGKILL)
    killed = time.monotonic()
    while loop.lost is None and time.monotonic() - killed < 5:
        time.sleep(0.005)
    assert time.monotonic() - killed < 0.5
    assert "process died: killed by signal SIGKILL" in loop.lost and not loop.running
    log = loop.stop()
    assert log.disconnected and "SIGKILL" in log.error
    assert len(log.t) > 200  # 0.5 s at 1 kHz, less at most one 0.1 s chunk
    assert not os.path.exists(loop.shared.path)  # the block's file is removed


def test_a_loop_that_stops_ticking_is_stalled_and_the_planner_sees_no_user(caplog):
    loop = DeviceLoop(Sliding(freeze_at=0.3), space_of("freeflyer"), DeviceLoopOptions())
    source = SharedUserSource(loop.shared)
    loop.start()
    try:
        assert loop.wait_started(timeout=10)
        with caplog.at_level(logging.WARNING):
            begun = time.monotonic()
            while not loop.stalled and time.monotonic() - begun < 5:
                time.sleep(0.01)
            assert loop.stalled
            state = source.user_state(0)
            assert state.activity == 0.0 and not state.connected
            while loop.stalled and time.monotonic() - begun < 10:
                time.sleep(0.01)
        assert not loop.stalled and "ticking again" in caplog.text
    finally:
        loop.stop()


class MadeInMain(Sliding):
    name = "made-in-main"


MadeInMain.__module__ = "__main__"  # as a class defined in a script or a notebook cell


class HoldsALambda(Sliding):
    name = "holds-a-lambda"

    def __init__(self):
        super().__init__()
        self.shape = lambda t: t


@pytest.mark.parametrize(
    ("device", "why"),
    [(MadeInMain(), "defined in the main program"), (HoldsALambda(), "cannot be pickled")],
)
def test_a_device_that_cannot_go_to_a_process_is_polled_in_a_thread(device, why, caplog):
    with caplog.at_level(logging.WARNING):
        loop = DeviceLoop(device, space_of("freeflyer"))
    assert not loop.process and why in caplog.text and "polled in a thread" in caplog.text
    with pytest.raises(DeviceError, match=f"cannot be sent to the device-loop process: .*{why}"):
        DeviceLoop(device, space_of("freeflyer"), DeviceLoopOptions(process=True))


def test_the_loop_process_is_a_fresh_interpreter_not_a_fork():
    loop = DeviceLoop(Sliding(), space_of("freeflyer"))
    loop.start()
    try:
        while not loop.shared.get(READY):
            time.sleep(0.01)
        cmdline = Path(f"/proc/{loop.pid}/cmdline").read_bytes().split(b"\0")
        assert cmdline[1] == b"-c" and cmdline[4] == b"hpp_irrt.device_loop:_child_main"
        assert os.getsid(loop.pid) == loop.pid != os.getsid(0)  # its own session
    finally:
        loop.stop()


def test_thresholds_are_relative_to_the_problem_scale():
    from hpp_irrt.device_loop import _Filter

    centimetre = space_of("freeflyer", bound=100.0, weight=20.0)
    loop = DeviceLoop(Sliding(), centimetre, DeviceLoopOptions(process=False), scale=100.0)
    options = loop.options
    assert (options.idle_speed, options.max_jump, options.bounds_margin) == pytest.approx(
        (2.0, 50.0, 50.0)
    )
    loop.shared.close(unlink=True)
    assert DeviceLoopOptions().at_scale(1.0).max_jump == 0.5  # a metre problem: as before
    filt = _Filter(centimetre, options)
    filt.accept(0.0, se3([0.0, 0.0, 0.0]))
    assert filt.verdict(se3([40.0, 0.0, 0.0])) == ""  # 0.4 scale: a fast hand, accepted
    assert filt.verdict(se3([60.0, 0.0, 0.0])) == "jump"  # 0.6 scale: an outlier
    filt.accept(0.1, se3([0.0, 0.5, 0.0]))
    assert filt.last_motion == -np.inf  # 0.5 cm over the 0.5 s horizon: 1 cm/s, idle
    filt.accept(0.2, se3([0.0, 2.0, 0.0]))
    assert filt.last_motion == 0.2  # 2 cm: 4 cm/s > 0.02 scale/s, moving
    filt.history.clear()  # (no previous sample: no jump)
    assert filt.verdict(se3([0.0, 0.0, 140.0])) == ""  # within the 50 cm margin
    assert filt.verdict(se3([0.0, 0.0, 160.0])) == "out of range"
    # explicit values are absolute
    assert DeviceLoopOptions(idle_speed=0.5).at_scale(100.0).idle_speed == 0.5


@pytest.mark.parametrize(
    "key, value", [("max_jump", -1.0), ("idle_speed", "slow"), ("bounds_margin", np.nan)]
)
def test_bad_thresholds_are_refused(key, value):
    with pytest.raises(ValueError, match=f"DeviceLoopOptions.{key} must be"):
        DeviceLoopOptions(**{key: value})


def test_only_a_device_that_needs_steady_ticks_makes_the_loop_spin():
    from hpp_irrt.device_loop import loop_spins
    from hpp_irrt.devices.haptic_device import VirtualHapticDevice

    sliding = Sliding()
    haptic = VirtualHapticDevice(space_of("freeflyer"), lambda t: se3([0, 0, 0]))
    assert not loop_spins(sliding, DeviceLoopOptions(), in_thread=False)  # sleeps only
    assert loop_spins(haptic, DeviceLoopOptions(), in_thread=False)  # force rendering
    assert loop_spins(sliding, DeviceLoopOptions(spin=True), in_thread=False)
    assert not loop_spins(haptic, DeviceLoopOptions(spin=False), in_thread=False)
    # in a thread, spinning would hold the GIL: never
    assert not loop_spins(haptic, DeviceLoopOptions(spin=True), in_thread=True)


@pytest.mark.parametrize("process", [True, False])
def test_the_log_reports_the_loops_own_cpu_share(process):
    """The loop's CPU time (its thread's) over its duration: a fraction of one core, not 0
    (a loop that polls at 1 kHz works), not the whole process's time (a thread's share)."""
    _, log = run_loop(Sliding(), 0.6, process=process)
    assert log.duration > 0.5 and log.cpu_seconds > 0.0
    assert 0.0 < log.cpu_share() <= 1.0
    assert log.summary()["loop_cpu_share"] == log.cpu_share()
