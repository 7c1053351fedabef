import numpy as np
import pytest

from hpp_irrt import IterationLimit, RandomShortcut, RRTConnect, load_problem
from tests.conftest import assert_path_collision_free


@pytest.mark.parametrize("name", ["easy", "hole"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rrtconnect_solves_and_shortcut_keeps_path_valid(name, seed):
    problem = load_problem(name)
    solution = RRTConnect(problem, seed=seed).solve(time_limit=60)
    assert solution.solved
    assert_path_collision_free(problem, solution.path.waypoints)
    shorter = RandomShortcut(problem, seed=seed).optimize(solution.path)
    assert shorter.length <= solution.path.length + 1e-12
    assert_path_collision_free(problem, shorter.waypoints)


def test_same_seed_same_trees(hole):
    a = RRTConnect(hole, seed=3).solve(IterationLimit(640), stop_on_solution=False)
    b = RRTConnect(hole, seed=3).solve(IterationLimit(640), stop_on_solution=False)
    for ta, tb in zip(a.trees, b.trees, strict=True):
        np.testing.assert_array_equal(ta.nodes, tb.nodes)


def test_planar_problem(tmp_path):
    problem = load_problem("apartment")
    solution = RRTConnect(problem, seed=0).solve(time_limit=60)
    assert solution.solved
    assert_path_collision_free(problem, solution.path.waypoints)
