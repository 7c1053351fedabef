"""Interactive sessions: the parallel loops, the three regimes, faults, record and replay."""

import logging
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from hpp_irrt import (
    RRT,
    DeviceLoopOptions,
    InteractiveSession,
    IterationLimit,
    load_problem,
    make_device,
    replay,
)
from hpp_irrt.devices import Device, DeviceDisconnected, DeviceError, DeviceSample
from hpp_irrt.session import SessionError
from hpp_irrt.session_record import SessionRecord, SessionRecordError
from tests.conftest import assert_path_collision_free


class Scripted(Device):
    """A device following a function of time; ``fault(t)`` may return a bad sample or raise."""

    name = "scripted"

    def __init__(self, problem, fault=None, stop_after=None):
        super().__init__(problem.space.nq)
        self.space, self.fault, self.stop_after = problem.space, fault, stop_after
        self.q_start, self.q_goal = problem.q_start, problem.q_goal

    def read(self, t):
        if self.stop_after is not None and t > self.stop_after:
            return None
        if self.fault is not None:
            bad = self.fault(t)
            if bad is not None:
                return DeviceSample(t, bad)
        u = min(t / 3.0, 1.0)
        return DeviceSample(t, self.space.interpolate(self.q_start, self.q_goal, u))


class Still(Device):
    name = "still"

    def __init__(self, q):
        super().__init__(len(q))
        self.q = np.asarray(q)

    def read(self, t):
        return DeviceSample(t, self.q.copy())


class Broken(Still):
    name = "broken"

    def start(self):
        raise RuntimeError("no such device on /dev/hidraw0")


@pytest.fixture
def hole():
    return load_problem("hole", {"hole_size": 0.3})


@pytest.fixture
def narrow():
    """A passage no session solves in the few seconds these tests give it."""
    return load_problem("hole", {"hole_size": 0.22})


def assert_replays_exactly(result, tmp_path, name="session.json"):
    record = SessionRecord.load(result.record.save(tmp_path / name))
    assert record.steps == result.solution.stats.steps
    solution, planner, same = replay(record)
    assert same, "the replayed tree differs from the recorded one"
    assert solution.stats.nodes == result.solution.stats.nodes
    return record


def test_simulated_user_session_solves_and_reports(hole, tmp_path):
    device = make_device("simulated", hole, "expert", seed=0)
    result = InteractiveSession(hole, device, seed=0).run(time_limit=60)
    assert result.solution.solved
    assert_path_collision_free(hole, result.solution.path.waypoints)
    assert_path_collision_free(hole, result.path.waypoints)
    stats = result.device_stats
    assert stats["samples"] > 100 and stats["rejected"] == 0 and not stats["disconnected"]
    # the loop holds its rate: half its ticks on time (its own measured periods), and the
    # rate it reports is the one those periods give
    target = 1e3 / DeviceLoopOptions().rate  # ms
    assert 0.9 * target <= stats["period_p50_ms"] <= 1.1 * target
    periods = result.device_log.periods
    assert stats["loop_rate_hz"] == pytest.approx(len(periods) / sum(periods), rel=0.05)
    assert stats["loop_rate_hz"] >= 0.5 * DeviceLoopOptions().rate
    assert stats["give_ups"] == 0 and stats["reanchors"] == 0
    assert len(result.planner.events) == result.solution.stats.steps
    # record and replay: the same tree, exactly
    file = result.record.save(tmp_path / "session.json")
    record = SessionRecord.load(file)
    solution, planner, same = replay(record)
    assert same and solution.solved
    assert (
        record.device["samples"] == stats["samples"] and len(record.device["t"]) == stats["samples"]
    )


def test_idle_device_session_is_plain_rrt(hole):
    """A device that never moves: activity 0, IRRT draws RRT's samples — the same tree."""
    session = InteractiveSession(hole, Still(hole.q_start), seed=5)
    result = session.run(termination=IterationLimit(960), stop_on_solution=False, shortcut=False)
    rrt = RRT(hole, seed=5).solve(IterationLimit(960), stop_on_solution=False)
    assert result.solution.stats.iterations == rrt.stats.iterations
    np.testing.assert_array_equal(result.solution.trees[0].nodes, rrt.trees[0].nodes)
    assert result.planner.forces is not None  # Fa is still computed and shown to the user
    assert all(e.state.activity == 0.0 for e in result.planner.events)


def bad_samples(t):
    """Every 50 ms: a NaN, an out-of-range and a wrong-size sample."""
    k = int(t * 1000) % 50
    if k == 0:
        return np.full(7, np.nan)
    if k == 1:
        return np.array([50.0, 0, 0, 0, 0, 0, 1])  # wildly out of range
    if k == 2:
        return np.zeros(3)  # wrong size
    return None


def unplugged_after_300_ms(t):
    if t > 0.3:
        raise DeviceDisconnected("unplugged")


def test_bad_samples_are_rejected_counted_and_the_run_goes_on(hole):
    result = InteractiveSession(hole, Scripted(hole, bad_samples), seed=0).run(
        time_limit=4, stop_on_solution=False
    )
    stats = result.device_stats
    assert stats["rejected"] > 10 and stats["samples"] > 100
    assert {"nan", "out of range", "wrong size"} <= set(stats["rejected_reasons"])
    assert all(
        np.all(np.isfinite(e.state.q)) and e.state.q.shape == (7,) for e in result.planner.events
    )


def test_device_that_stops_sending_becomes_stale_and_planner_goes_on(hole):
    options = DeviceLoopOptions(stale_timeout=0.2)
    result = InteractiveSession(
        hole, Scripted(hole, stop_after=0.3), seed=0, loop_options=options
    ).run(time_limit=2.0, stop_on_solution=False)
    stats = result.device_stats
    assert stats["stale_episodes"] >= 1
    assert (
        result.planner.events[-1].state.activity == 0.0
        and not result.planner.events[-1].state.connected
    )
    assert result.solution.stats.steps > 10


def test_device_disconnecting_mid_run_is_reported(hole):
    result = InteractiveSession(hole, Scripted(hole, unplugged_after_300_ms), seed=0).run(
        time_limit=2.0, stop_on_solution=False
    )
    stats = result.device_stats
    assert stats["disconnected"] and "unplugged" in stats["error"]
    assert stats["disconnected_at_step"] is not None
    assert result.solution.stats.steps > stats["disconnected_at_step"]  # the planner went on


def test_dimension_mismatch_is_refused(hole):
    with pytest.raises(
        DeviceError,
        match="produces configurations of 2 values, but the configuration space has nq = 7",
    ):
        InteractiveSession(hole, Still(np.zeros(2)))


def test_stop_while_a_step_runs_returns_tree_and_log(hole):
    narrow = load_problem("hole", {"hole_size": 0.22})
    session = InteractiveSession(narrow, Still(narrow.q_start), seed=0)
    timer = threading.Timer(0.5, session.stop)
    timer.start()
    result = session.run(time_limit=30)
    timer.join()
    assert result.solution.stats.termination == "stopped"
    assert len(result.solution.trees[0]) > 1 and result.device_stats["samples"] > 0


def test_records_from_another_problem_or_truncated_are_refused(hole, tmp_path):
    result = InteractiveSession(hole, Still(hole.q_start), seed=0).run(
        termination=IterationLimit(64)
    )
    file = result.record.save(tmp_path / "r.json")
    with pytest.raises(SessionRecordError, match="recorded on problem 'hole', not this one"):
        replay(SessionRecord.load(file), load_problem("hole", {"hole_size": 0.32}))
    truncated = tmp_path / "t.json"
    truncated.write_text(file.read_text()[: len(file.read_text()) // 2])
    with pytest.raises(SessionRecordError, match="truncated or corrupt"):
        SessionRecord.load(truncated)
    with pytest.raises(SessionRecordError, match="no such session record"):
        SessionRecord.load(tmp_path / "missing.json")


def test_device_failing_to_start_is_a_clear_error(hole):
    with pytest.raises(
        DeviceError, match="device 'broken' could not start: RuntimeError: no such device"
    ):
        InteractiveSession(hole, Broken(hole.q_start)).run(time_limit=5)


def test_device_made_for_another_problem_is_refused(hole):
    device = make_device("simulated", hole, seed=0)
    other = load_problem("hole", {"hole_size": 0.32})
    with pytest.raises(
        DeviceError,
        match=r"made for problem 'hole' \(hole_size=0.3, .*\), but this session is on problem "
        r"'hole' \(hole_size=0.32, ",
    ):
        InteractiveSession(other, device)
    easy = load_problem("easy")
    with pytest.raises(DeviceError, match=r"made for problem 'hole'.* on problem 'easy'"):
        InteractiveSession(easy, make_device("keyboard", hole, widget=Still(hole.q_start)))
    InteractiveSession(load_problem("hole", {"hole_size": 0.3}), device)  # the same problem


def test_start_returns_at_once_and_stop_from_another_cell(narrow, tmp_path):
    device = make_device("simulated", narrow, "medium", seed=1)
    session = InteractiveSession(narrow, device, seed=1)
    assert session.status().state == "not started" and not session.running
    begun = time.monotonic()
    assert session.start(time_limit=30) is session
    assert time.monotonic() - begun < 5.0  # the device's start, not the planning
    assert session.running
    with pytest.raises(SessionError, match="still running"):
        session.result()
    with pytest.raises(SessionError, match="already running"):
        session.start(time_limit=1)
    steps = []
    while len(steps) < 3:  # the status moves while the planner runs
        time.sleep(0.2)
        steps.append(session.status().steps)
    assert steps[0] < steps[-1] and session.status().state == "running"
    session.stop()
    result = session.wait(timeout=10)
    assert not session.running and session.result() is result
    assert result.solution.stats.termination == "stopped"
    assert session.status().state == "stopped" and session.status().device == "ok"
    assert_replays_exactly(result, tmp_path)


def device_process(session):
    return session.loop._worker


def test_killing_the_device_loop_process_is_noticed_and_the_session_goes_on(
    narrow, tmp_path, caplog
):
    """Fault injection: SIGKILL to the device loop's process while the planner runs."""
    device = make_device("simulated", narrow, "medium", seed=2)
    session = InteractiveSession(narrow, device, seed=2).start(
        time_limit=4.0, stop_on_solution=False
    )
    time.sleep(1.0)
    os.kill(device_process(session).pid, signal.SIGKILL)
    killed = time.monotonic()
    with caplog.at_level(logging.WARNING):
        while session.loop.lost is None and time.monotonic() - killed < 5:
            time.sleep(0.01)
        noticed = time.monotonic() - killed
        result = session.wait(timeout=30)
    assert noticed < 1.0, f"the session noticed the dead device loop after {noticed:.2f} s"
    assert "killed by signal SIGKILL" in caplog.text and "going on as plain RRT" in caplog.text
    assert "device disconnected at planner step" in caplog.text
    stats = result.device_stats
    assert stats["disconnected"] and "SIGKILL" in stats["error"]
    assert stats["samples"] > 500  # the second before the kill, streamed to the session
    lost_at = stats["disconnected_at_step"]
    assert lost_at is not None and result.solution.stats.steps > lost_at + 5  # it went on
    after = [e.state for e in result.planner.events if e.step >= lost_at]
    assert after and all(s.activity == 0.0 and not s.connected for s in after)
    assert result.solution.stats.termination.startswith("time limit")
    assert_replays_exactly(result, tmp_path)


def test_sessions_interrupted_at_random_moments_replay_exactly(narrow, tmp_path):
    """Ten sessions cut at random moments, by stop() or by Ctrl-C (SIGINT to the process and
    to the device loop's child, as a terminal sends it to the process group)."""
    rng = np.random.default_rng(13)
    for k in range(10):
        device = make_device("simulated", narrow, "novice", seed=k)
        session = InteractiveSession(narrow, device, seed=k).start(
            time_limit=60, stop_on_solution=False
        )
        delay = rng.uniform(0.05, 1.0)
        if k % 2:
            child = device_process(session).pid

            def ctrl_c(child=child):
                os.kill(child, signal.SIGINT)
                os.kill(os.getpid(), signal.SIGINT)

            timer = threading.Timer(delay, ctrl_c)
        else:
            timer = threading.Timer(delay, session.stop)
        timer.start()
        result = session.wait()
        timer.join()
        assert result.solution.stats.termination == "stopped"
        stats = result.device_stats
        assert not stats["disconnected"] and stats["loop_rate_hz"] > 0, stats
        record = assert_replays_exactly(result, tmp_path, f"session{k}.json")
        assert all(e["step"] < record.steps for e in record.event_list)


def descendants(pid):
    """(pid, command line) of every process below ``pid`` (Linux /proc)."""
    children = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
                cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append((int(entry.name), cmd))
    found, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            found.append(child)
            todo.append(child[0])
    return found


def running_device_child_of(pid, timeout=60.0):
    """The device loop's process of an ``hpp-irrt`` process, once it runs (its imports done,
    it has mapped the shared block)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for child, cmd in descendants(pid):
            if "hpp_irrt.device_loop" in cmd:
                try:
                    if "hpp-irrt-device-" in Path(f"/proc/{child}/maps").read_text():
                        return child
                except OSError:
                    pass
        time.sleep(0.05)
    raise AssertionError("no device loop process came up")


def hpp_irrt_interactive(tmp_path, *args):
    command = [sys.executable, "-m", "hpp_irrt.cli", "interactive", *args]
    command += ["--json", str(tmp_path / "run.json"), "--record", str(tmp_path / "rec.json")]
    return subprocess.Popen(
        command,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's foreground job
    )


@pytest.mark.timeout(300)
def test_cli_session_whose_device_loop_is_killed_writes_all_its_outputs(tmp_path):
    proc = hpp_irrt_interactive(
        tmp_path, "--problem", "hole", "--param", "hole_size=0.22", "--time-limit", "6"
    )
    try:
        child = running_device_child_of(proc.pid)
        time.sleep(1.0)
        os.kill(child, signal.SIGKILL)
        out, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode in (0, 1), err
    assert "Traceback" not in err and "killed by signal SIGKILL" in err
    assert "DISCONNECTED" in out and "wrote" in out
    record = SessionRecord.load(tmp_path / "rec.json")
    assert record.device["disconnected"] and (tmp_path / "run.json").is_file()
    assert replay(record)[2]


@pytest.mark.timeout(300)
def test_cli_session_interrupted_by_ctrl_c_is_replayable(tmp_path):
    proc = hpp_irrt_interactive(
        tmp_path, "--problem", "hole", "--param", "hole_size=0.22", "--time-limit", "60"
    )
    try:
        running_device_child_of(proc.pid)
        time.sleep(1.5)
        os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C: the whole foreground process group
        out, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode in (0, 1), err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert "loop rate 0 Hz" not in out and "loop rate" in out, out
    replayed = subprocess.run(
        [sys.executable, "-m", "hpp_irrt.cli", "replay", str(tmp_path / "rec.json")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert replayed.returncode == 0, replayed.stdout + replayed.stderr
    assert "same tree as recorded: True" in replayed.stdout
