"""The planner in a process of its own (sessions whose device lives in this process)."""

import logging
import os
import signal
import time

import numpy as np
import pytest

from hpp_irrt import RRT, InteractiveSession, IterationLimit, load_problem, replay
from hpp_irrt.devices import Device, DeviceSample
from hpp_irrt.errors import PlanningError
from hpp_irrt.planner_process import problem_recipe
from hpp_irrt.problem import Query
from hpp_irrt.session import SessionError
from hpp_irrt.session_record import SessionRecord
from tests.conftest import hole_problem


class Widgetlike(Device):
    """A device that must live in this process (like a notebook's widget): it slides from
    the start to the goal in 3 s, or holds the start when ``still``."""

    name = "widgetlike"
    in_process = True

    def __init__(self, problem, still=False):
        super().__init__(problem.space.nq)
        self.space, self.still = problem.space, still
        self.q_start, self.q_goal = problem.q_start, problem.q_goal

    def read(self, t):
        u = 0.0 if self.still else min(t / 3.0, 1.0)
        return DeviceSample(t, self.space.interpolate(self.q_start, self.q_goal, u))


@pytest.fixture
def hole():
    return load_problem("hole", {"hole_size": 0.3})


def test_an_idle_user_gives_rrt_s_tree_in_a_process_as_in_a_thread(hole):
    """Activity 0: IRRT draws RRT's samples, wherever it runs — the same tree, exactly."""
    limit = IterationLimit(960)
    trees = {}
    for in_process in (True, False):
        session = InteractiveSession(
            hole, Widgetlike(hole, still=True), seed=5, planner_process=in_process
        )
        result = session.run(termination=limit, stop_on_solution=False, shortcut=False)
        assert (session._runner is not None) == in_process
        trees[in_process] = result.solution.trees[0]
        assert result.solution.stats.iterations == 960
        assert result.planner.forces is not None and len(result.planner.events) > 0
    rrt = RRT(hole, seed=5).solve(limit, stop_on_solution=False)
    np.testing.assert_array_equal(trees[True].nodes, rrt.trees[0].nodes)
    np.testing.assert_array_equal(trees[False].nodes, rrt.trees[0].nodes)


def test_a_guided_session_in_a_process_is_followed_live_stopped_and_replays_exactly(
    tmp_path,
):
    narrow = load_problem("hole", {"hole_size": 0.22})
    session = InteractiveSession(narrow, Widgetlike(narrow), seed=3)
    session.start(time_limit=60, stop_on_solution=False)
    assert session._runner is not None  # the default for a device living in this process
    assert session.status().state == "planner starting"
    deadline = time.monotonic() + 60
    while session.user_state() is None and time.monotonic() < deadline:
        time.sleep(0.05)  # the child imports, rebuilds the problem, reports
    steps = []
    while len(steps) < 4:
        time.sleep(0.3)
        steps.append(session.status().steps)
    assert steps[0] < steps[-1] and session.status().activity > 0
    session.stop()
    result = session.wait(timeout=30)
    assert result.solution.stats.termination == "stopped"
    events = result.planner.events
    assert len(events) == result.solution.stats.steps and events[-1].state.activity > 0
    assert result.device_stats["samples"] > 100
    record = SessionRecord.load(result.record.save(tmp_path / "r.json"))
    solution, _, same = replay(record)
    assert same and solution.stats.nodes == result.solution.stats.nodes


def test_a_problem_built_in_code_keeps_the_planner_in_a_thread(tmp_path, caplog):
    problem = hole_problem(tmp_path)
    assert problem_recipe(problem) is None
    with caplog.at_level(logging.WARNING):
        session = InteractiveSession(problem, Widgetlike(problem, still=True), seed=0)
        session.run(termination=IterationLimit(64), shortcut=False)
    assert session._runner is None
    assert "the planner runs in a thread" in caplog.text and "built in code" in caplog.text
    forced = InteractiveSession(problem, Widgetlike(problem), planner_process=True)
    with pytest.raises(SessionError, match="cannot run in a process of its own: the problem"):
        forced.start(time_limit=1)


def test_a_problem_changed_after_loading_is_refused_by_the_planner_process(hole):
    hole.query = Query(hole.q_start, hole.check_query([0.7, -0.4, -0.5, 0, 0, 0, 1], "goal"))
    session = InteractiveSession(hole, Widgetlike(hole, still=True), planner_process=True)
    with pytest.raises(PlanningError, match="rebuilt 'hole' .* differs from .*q_goal"):
        session.run(time_limit=10)


def test_a_killed_planner_process_is_a_clear_error(hole):
    narrow = load_problem("hole", {"hole_size": 0.22})
    session = InteractiveSession(narrow, Widgetlike(narrow), seed=0)
    session.start(time_limit=60, stop_on_solution=False)
    while session.status().steps == 0:
        time.sleep(0.05)
    os.kill(session._runner._child.pid, signal.SIGKILL)
    with pytest.raises(PlanningError, match="the planner process died: killed by signal SIGKILL"):
        session.wait(timeout=30)
    assert not session.running and session.status().state == "failed"
