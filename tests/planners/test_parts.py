"""Planners with pluggable parts: queries (goal optional), steering methods, distances."""

import numpy as np
import pytest

from hpp_irrt import IRRT, RRT, PlanningError, RandomShortcut, RRTConnect, load_problem
from hpp_irrt.steering import Path
from tests.conftest import assert_path_collision_free


@pytest.fixture(scope="module")
def walker():
    return load_problem("apartment", steering="bezier", distance="forward")


def test_a_planner_that_needs_a_goal_says_so(hole):
    query = hole.make_query(hole.q_start)  # no goal
    for planner in (RRT, RRTConnect):
        with pytest.raises(PlanningError, match="needs a goal"):
            planner(hole, query=query)


@pytest.mark.parametrize("seed", [1.5, -1, True, "3"])
def test_bad_seeds_are_refused(hole, seed):
    with pytest.raises(PlanningError, match="seed must be a non-negative integer"):
        RRT(hole, seed=seed)
    with pytest.raises(PlanningError, match="seed must be a non-negative integer"):
        RandomShortcut(hole, seed=seed)


def test_shortcut_of_nothing_is_a_clear_error(hole):
    with pytest.raises(PlanningError, match="did the planner solve"):
        RandomShortcut(hole).optimize(None)


def test_a_free_direct_path_is_returned_at_once(hole):
    query = hole.make_query(hole.q_start, [-0.7, 0.6, 0.6, 0, 0, 0, 1])
    solution = RRTConnect(hole, query=query).solve(time_limit=5)
    assert solution.solved and solution.stats.steps == 1 and solution.stats.nodes == 2
    assert len(solution.path) == 2


def test_path_parameter_must_be_finite(hole):
    path = Path(hole.space, np.array([hole.q_start, hole.q_goal]))
    with pytest.raises(ValueError, match="finite"):
        path.eval(float("nan"))


@pytest.mark.parametrize("planner", [RRTConnect, IRRT])
def test_bezier_paths_are_collision_free_and_shortcut_stays_bezier(walker, planner):
    solution = planner(walker, seed=2).solve(time_limit=120)
    assert solution.solved and solution.path.kind == "bezier"
    assert_path_collision_free(walker, solution.path)
    shorter = RandomShortcut(walker, seed=0).optimize(solution.path)
    assert shorter.kind == "bezier" and shorter.length <= solution.path.length + 1e-9
    assert_path_collision_free(walker, shorter)
    # forward walking: the goal tree's curves run forward once read toward the goal
    local = shorter.local_paths
    assert np.sum(local.length[local.direction < 0]) < 0.5 * shorter.length
