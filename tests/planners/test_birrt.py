"""The bidirectional IRRT: RRT-Connect when the user is idle, guided where the user is."""

import numpy as np
import pytest

from hpp_irrt import IterationLimit, RRTConnect, StaticUser
from hpp_irrt.planners import BiIRRT
from tests.conftest import assert_path_collision_free


@pytest.mark.parametrize("user", ["none", "idle"])
def test_idle_user_builds_rrt_connect_trees(hole, user):
    source = None if user == "none" else StaticUser(hole.q_start, activity=0.0)
    a = BiIRRT(hole, seed=4, user=source).solve(IterationLimit(960), stop_on_solution=False)
    b = RRTConnect(hole, seed=4).solve(IterationLimit(960), stop_on_solution=False)
    for ta, tb in zip(a.trees, b.trees, strict=True):
        np.testing.assert_array_equal(ta.nodes, tb.nodes)
        np.testing.assert_array_equal(ta.parents, tb.parents)


def test_the_tree_nearer_to_the_user_is_guided(hole):
    near_goal = hole.q_goal.copy()
    near_goal[0] -= 0.1
    planner = BiIRRT(hole, seed=0, user=StaticUser(near_goal, activity=1.0))
    planner.start_solve()
    planner.step()
    assert planner.guided == 1
    assert planner.forces is not None and len(planner.events) == 1
    # Fa points from the user toward the goal tree's labelled nodes (the goal itself here)
    assert np.dot(planner.forces.fa[:3], hole.q_goal[:3] - near_goal[:3]) > 0


def test_guided_bidirectional_paths_are_collision_free(hole):
    middle = np.array([0.0, 0.0, 0.0, 0, 0, 0, 1.0])  # in the hole
    solution = BiIRRT(hole, seed=1, user=StaticUser(middle, activity=1.0)).solve(time_limit=60)
    assert solution.solved
    assert_path_collision_free(hole, solution.path)
