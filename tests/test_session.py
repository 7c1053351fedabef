"""Interactive sessions: the parallel loops, the three regimes, faults, record and replay."""

import threading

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
from hpp_irrt.session_record import SessionRecord, SessionRecordError
from tests.conftest import assert_path_collision_free


class Scripted(Device):
    """A device following a function of time; ``fault(t)`` may return a bad sample or raise."""

    name = "scripted"

    def __init__(self, problem, fault=None, stop_after=None):
        super().__init__(problem.space.nq)
        self.problem, self.fault, self.stop_after = problem, fault, stop_after

    def read(self, t):
        if self.stop_after is not None and t > self.stop_after:
            return None
        if self.fault is not None:
            bad = self.fault(t)
            if bad is not None:
                return DeviceSample(t, bad)
        u = min(t / 3.0, 1.0)
        return DeviceSample(
            t, self.problem.space.interpolate(self.problem.q_start, self.problem.q_goal, u)
        )


class Still(Device):
    name = "still"

    def __init__(self, q):
        super().__init__(len(q))
        self.q = np.asarray(q)

    def read(self, t):
        return DeviceSample(t, self.q.copy())


@pytest.fixture
def hole():
    return load_problem("hole", {"hole_size": 0.3})


def test_simulated_user_session_solves_and_reports(hole, tmp_path):
    device = make_device("simulated", hole, "expert", seed=0)
    result = InteractiveSession(hole, device, seed=0).run(time_limit=60)
    assert result.solution.solved
    assert_path_collision_free(hole, result.solution.path.waypoints)
    assert_path_collision_free(hole, result.path.waypoints)
    stats = result.device_stats
    assert stats["samples"] > 100 and stats["rejected"] == 0 and not stats["disconnected"]
    assert stats["loop_rate_hz"] > 0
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


def test_bad_samples_are_rejected_counted_and_the_run_goes_on(hole):
    def fault(t):
        k = int(t * 1000) % 50
        if k == 0:
            return np.full(7, np.nan)
        if k == 1:
            return np.array([50.0, 0, 0, 0, 0, 0, 1])  # wildly out of range
        if k == 2:
            return np.zeros(3)  # wrong size
        return None

    result = InteractiveSession(hole, Scripted(hole, fault), seed=0).run(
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
    def fault(t):
        if t > 0.3:
            raise DeviceDisconnected("unplugged")
        return None

    result = InteractiveSession(hole, Scripted(hole, fault), seed=0).run(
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
    class Broken(Still):
        name = "broken"

        def start(self):
            raise RuntimeError("no such device on /dev/hidraw0")

    with pytest.raises(
        DeviceError, match="device 'broken' could not start: RuntimeError: no such device"
    ):
        InteractiveSession(hole, Broken(hole.q_start)).run(time_limit=5)
